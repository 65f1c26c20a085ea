/* End-to-end: the tribodyn binary's commands, exit statuses, JSON keys of the
 * contract, CSV output and error messages. */
#include <math.h>
#include <stdbool.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "minijson.h"
#include "spawn.h"

#define ASSERT_HAS(haystack, needle)                                                               \
    do {                                                                                           \
        if (!strstr((haystack), (needle)))                                                         \
            fail_msg("expected \"%s\" in: %s", (needle), (haystack));                              \
    } while (0)

static td_spawn_result run(const char *const *argv)
{
    td_spawn_result r;
    if (td_spawn(argv, NULL, &r) != 0)
        fail_msg("could not start $TD_BINARY");
    return r;
}

static mj_value *parse_or_fail(const char *text)
{
    size_t at = 0;
    mj_value *v = mj_parse(text, &at);
    if (!v)
        fail_msg("invalid JSON at offset %zu: %.200s", at, text + (at > 40 ? at - 40 : 0));
    return v;
}

static void version_and_help(void **state)
{
    (void)state;
    const char *v[] = {"tribodyn", "--version", NULL};
    td_spawn_result r = run(v);
    assert_int_equal(r.status, 0);
    ASSERT_HAS(r.out, "tribodyn ");
    td_spawn_free(&r);
    const char *h[] = {"tribodyn", "run", "--help", NULL};
    r = run(h);
    assert_int_equal(r.status, 0);
    ASSERT_HAS(r.out, "--model");
    ASSERT_HAS(r.out, "--csv");
    td_spawn_free(&r);
    const char *u[] = {"tribodyn", "frobnicate", NULL};
    r = run(u);
    assert_int_equal(r.status, 2);
    ASSERT_HAS(r.err, "unknown command 'frobnicate'");
    td_spawn_free(&r);
}

static void run_json_has_the_contract_keys(void **state)
{
    (void)state;
    const char *a[] = {"tribodyn", "run", "--model", "conventional", "--json", NULL};
    td_spawn_result r = run(a);
    assert_int_equal(r.status, 0);
    mj_value *j = parse_or_fail(r.out);
    const char *keys[] = {"model", "film_stiffness", "normal_damping", "tangential_damping",
                          "omega_n_rad_s", "omega_e", "f_m", "f_e", "periods", "steady_mean_x",
                          "steady_rms_x", "steady_pp_x", "period", "settling_periods", "poincare",
                          "steps", "run_ms", "contact_ratio", "k_g_mean_n_per_m", "settling_tolerance",
                          "settling_lag_periods", "settling_poincare_periods", "first_peak_x",
                          "first_peak_periods"};
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++)
        if (!mj_get(j, keys[i]))
            fail_msg("JSON lacks key '%s'", keys[i]);
    assert_string_equal(mj_str(j, "model"), "conventional");
    assert_true(fabs(mj_num(j, "contact_ratio") - 1.8204) < 1e-4);
    assert_true(mj_num(j, "period") == 1.0);
    assert_true(mj_num(j, "periods") == 200.0);
    assert_true(fabs(mj_num(j, "f_e") - 1.5) < 1e-12); /* e~ / b = 30 / 20 */
    /* F_m = (T_p / r_b,p) / (b k_mean) */
    double fm = 250.0 / (0.0716519 * 20e-6 * mj_num(j, "k_g_mean_n_per_m"));
    assert_true(fabs(mj_num(j, "f_m") - fm) < 1e-4 * fm);
    assert_true(mj_num(j, "steady_mean_x") > 1.0);
    const mj_value *pc = mj_get(j, "poincare");
    assert_int_equal(pc->type, MJ_ARRAY);
    assert_true(pc->count >= 10);
    assert_int_equal(pc->items[0].type, MJ_ARRAY);
    assert_int_equal(pc->items[0].count, 2);
    double ratio = mj_num(j, "k_ratio_to_iso6336");
    assert_true(ratio > 1.0 / 3.0 && ratio < 3.0);
    /* settling: a fractional number of mesh periods past the first lag, the
     * Poincare variant at most its ceiling; the first overshoot from rest
     * lies above the steady band, within the first mesh period */
    assert_true(mj_num(j, "settling_tolerance") == 1e-3);
    assert_true(mj_num(j, "settling_lag_periods") == 1.0);
    double ts = mj_num(j, "settling_periods");
    assert_true(ts >= 1.0 && ts < 150.0 && ts != floor(ts));
    double tk = mj_num(j, "settling_poincare_periods");
    assert_true(tk == floor(tk) && tk >= 1.0 && tk <= ceil(ts));
    assert_true(mj_num(j, "first_peak_x") > mj_num(j, "steady_max_x"));
    assert_true(mj_num(j, "first_peak_periods") > 0.0 && mj_num(j, "first_peak_periods") < 1.0);
    mj_free(j);
    td_spawn_free(&r);
    /* a run too short to show the tolerance held for 10 periods has not settled: null */
    const char *s12[] = {"tribodyn", "run", "--periods", "12", "--json", NULL};
    r = run(s12);
    assert_int_equal(r.status, 0);
    j = parse_or_fail(r.out);
    const mj_value *sp = mj_get(j, "settling_periods");
    assert_non_null(sp);
    assert_int_equal(sp->type, MJ_NULL);
    mj_free(j);
    td_spawn_free(&r);
    const char *txt[] = {"tribodyn", "run", "--periods", "12", NULL};
    r = run(txt);
    assert_int_equal(r.status, 0);
    ASSERT_HAS(r.out, "not settled: |x(t) - x(t - T)| < 0.001 b does not hold over the last 10 periods");
    ASSERT_HAS(r.out, "first overshoot x = 1.67");
    td_spawn_free(&r);
}

static char tmpdir[64];

static int make_tmpdir(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/td_cli_XXXXXX");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int remove_tmpdir(void **state)
{
    (void)state;
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

static void run_csv(void **state)
{
    (void)state;
    char csv[512];
    snprintf(csv, sizeof csv, "%s/run.csv", tmpdir);
    const char *a[] = {"tribodyn", "run", "--periods", "20", "--set", "solver.samples_per_period=32",
                       "--csv", csv, NULL};
    td_spawn_result r = run(a);
    assert_int_equal(r.status, 0);
    ASSERT_HAS(r.out, "conventional model");
    td_spawn_free(&r);
    FILE *f = fopen(csv, "r");
    assert_non_null(f);
    char line[512];
    int comments = 0, rows = 0, header = 0;
    double last_t = -1.0;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#') {
            comments++;
            continue;
        }
        if (!header) {
            assert_string_equal(line, "t,x,v,a,k,time_ms,dte_um\n");
            header = 1;
            continue;
        }
        double t, x, v, acc, k, ms, um;
        assert_int_equal(sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &t, &x, &v, &acc, &k, &ms, &um), 7);
        assert_true(t > last_t);
        assert_true(fabs(um - 20.0 * x) < 1e-6 * (1.0 + fabs(um)));
        last_t = t;
        rows++;
    }
    fclose(f);
    assert_int_equal(rows, 20 * 32 + 1);
    assert_true(comments >= 8); /* preset, model, switches, scaling */
}

static void bad_input_exit_statuses(void **state)
{
    (void)state;
    const char *unknown_opt[] = {"tribodyn", "run", "--frobnicate", NULL};
    td_spawn_result r = run(unknown_opt);
    assert_int_equal(r.status, 2);
    ASSERT_HAS(r.err, "--frobnicate");
    td_spawn_free(&r);

    const char *bad_model[] = {"tribodyn", "run", "--model", "quantum", NULL};
    r = run(bad_model);
    assert_int_equal(r.status, 2);
    ASSERT_HAS(r.err, "conventional, stiffness, normal, tangential or enhanced");
    td_spawn_free(&r);

    const char *bad_set[] = {"tribodyn", "run", "--set", "gear.module_mm=-1", NULL};
    r = run(bad_set);
    assert_int_equal(r.status, 1);
    ASSERT_HAS(r.err, "module_mm");
    ASSERT_HAS(r.err, "(0, 100]");
    assert_string_equal(r.out, "");
    td_spawn_free(&r);

    char ini[512];
    snprintf(ini, sizeof ini, "%s/bad.ini", tmpdir);
    FILE *f = fopen(ini, "w");
    fputs("version = 1\n[operating]\ntorque_pinion_nm = 250\nspeed_pinon_rpm = 10\n", f);
    fclose(f);
    const char *bad_preset[] = {"tribodyn", "run", "--preset", ini, NULL};
    r = run(bad_preset);
    assert_int_equal(r.status, 1);
    ASSERT_HAS(r.err, "bad.ini:4");
    ASSERT_HAS(r.err, "did you mean 'speed_pinion_rpm'");
    td_spawn_free(&r);

    const char *missing[] = {"tribodyn", "run", "--preset", "/nonexistent.ini", NULL};
    r = run(missing);
    assert_int_equal(r.status, 1);
    ASSERT_HAS(r.err, "/nonexistent.ini");
    td_spawn_free(&r);

    /* an unknown model names the valid ones */
    const char *bogus[] = {"tribodyn", "run", "--model", "bogus", NULL};
    r = run(bogus);
    assert_int_equal(r.status, 2);
    ASSERT_HAS(r.err, "conventional, stiffness, normal, tangential or enhanced");
    td_spawn_free(&r);
    const char *all_csv[] = {"tribodyn", "run", "--model", "all", "--csv", "x.csv", NULL};
    r = run(all_csv);
    assert_int_equal(r.status, 2);
    td_spawn_free(&r);

    /* an unwritable CSV target: error, exit 1, nothing left behind */
    char csv[600];
    snprintf(csv, sizeof csv, "%s/no/such/dir/out.csv", tmpdir);
    const char *bad_csv[] = {"tribodyn", "run", "--periods", "5", "--csv", csv, NULL};
    r = run(bad_csv);
    assert_int_equal(r.status, 1);
    ASSERT_HAS(r.err, "out.csv");
    td_spawn_free(&r);
}

static void preset_by_name_and_file(void **state)
{
    (void)state;
    const char *a[] = {"tribodyn", "run", "--preset", "table1", "--periods", "10", "--json", NULL};
    td_spawn_result r = run(a);
    assert_int_equal(r.status, 0);
    mj_value *j = parse_or_fail(r.out);
    assert_true(mj_num(j, "periods") == 10.0);
    mj_free(j);
    td_spawn_free(&r);
}

/* A preset file holding only its version and the periods (5 steady), at dir/name */
static void write_preset(const char *dir, const char *name, int periods)
{
    char cmd[700];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s' && printf 'version = 1\n[solver]\nperiods = %d\nsteady_periods = 5\n' > '%s/%s'", dir,
             periods, dir, name);
    assert_int_equal(system(cmd), 0);
}

/* The periods of `run --preset NAME` with env, and where it found the
 * preset (the summary's first line names the file). */
static int periods_of(const char *name, const char *const *env, char *found, size_t size)
{
    const char *a[] = {"tribodyn", "run", "--preset", name, NULL};
    td_spawn_result r;
    if (td_spawn(a, env, &r) != 0)
        fail_msg("could not start $TD_BINARY");
    if (r.status != 0)
        fail_msg("run --preset %s: exit %d: %s", name, r.status, r.err);
    const char *open = strchr(r.out, '('), *close = open ? strchr(open, ')') : NULL;
    snprintf(found, size, "%.*s", open && close ? (int)(close - open - 1) : 0, open ? open + 1 : "");
    const char *at = strstr(r.out, "integration ");
    int periods = at ? atoi(at + strlen("integration ")) : -1;
    td_spawn_free(&r);
    return periods;
}

/* Presets by name, in the order the guide gives: $TRIBODYN_PRESETS, then
 * $XDG_CONFIG_HOME/tribodyn/presets (a relative XDG_CONFIG_HOME ignored:
 * ~/.config/tribodyn/presets), then the installed (here: the source tree's)
 * presets, then the current directory; a name with a '/' is a path. */
static void preset_search_path(void **state)
{
    (void)state;
    char envdir[100], xdg[100], xdgdir[200], home[100], homedir[200], here[100], found[600], v[6][300];
    snprintf(envdir, sizeof envdir, "%s/env", tmpdir);
    snprintf(xdg, sizeof xdg, "%s/xdg", tmpdir);
    snprintf(xdgdir, sizeof xdgdir, "%s/tribodyn/presets", xdg);
    snprintf(home, sizeof home, "%s/home", tmpdir);
    snprintf(homedir, sizeof homedir, "%s/.config/tribodyn/presets", home);
    snprintf(here, sizeof here, "%s/here", tmpdir);
    write_preset(envdir, "rattle.ini", 11);
    write_preset(xdgdir, "rattle.ini", 12);
    write_preset(homedir, "rattle.ini", 13);
    write_preset(here, "rattle.ini", 14);
    write_preset(here, "only-here.ini", 15);
    snprintf(v[0], sizeof v[0], "TRIBODYN_PRESETS=%s", envdir);
    snprintf(v[1], sizeof v[1], "XDG_CONFIG_HOME=%s", xdg);
    snprintf(v[2], sizeof v[2], "HOME=%s", home);
    snprintf(v[3], sizeof v[3], "TRIBODYN_PRESETS=");
    snprintf(v[4], sizeof v[4], "XDG_CONFIG_HOME=relative/xdg");
    snprintf(v[5], sizeof v[5], "HOME=%s/nobody", tmpdir);
    char cwd[600];
    assert_non_null(getcwd(cwd, sizeof cwd));
    assert_int_equal(chdir(here), 0);
    const char *all[] = {v[0], v[1], v[2], NULL};
    assert_int_equal(periods_of("rattle", all, found, sizeof found), 11);
    const char *no_env[] = {v[3], v[1], v[2], NULL};
    assert_int_equal(periods_of("rattle", no_env, found, sizeof found), 12);
    ASSERT_HAS(found, xdgdir);
    const char *relative_xdg[] = {v[3], v[4], v[2], NULL};
    assert_int_equal(periods_of("rattle.ini", relative_xdg, found, sizeof found), 13);
    /* none of the user's: the tool's own rattle.ini, not the one in "." */
    const char *none[] = {v[3], v[4], v[5], NULL};
    assert_int_not_equal(periods_of("rattle", none, found, sizeof found), 14);
    ASSERT_HAS(found, "presets/rattle.ini");
    /* only in ".": found there; "./rattle.ini" is the file given */
    assert_int_equal(periods_of("only-here", none, found, sizeof found), 15);
    assert_int_equal(periods_of("./rattle.ini", all, found, sizeof found), 14);
    assert_int_equal(chdir(cwd), 0);
}

/* [output] format and dpi are the defaults of figures' --format and --dpi */
static void output_section_sets_the_figure_defaults(void **state)
{
    (void)state;
    char out[400], svg[500], png[500], set_dpi[64];
    snprintf(out, sizeof out, "%s/figs", tmpdir);
    snprintf(svg, sizeof svg, "%s/mesh-stiffness-models.svg", out);
    snprintf(png, sizeof png, "%s/mesh-stiffness-models.png", out);
    const char *a[] = {"tribodyn", "figures", "--set", "output.format=svg", "--only", "mesh-stiffness-models",
                       "--out", out, NULL};
    td_spawn_result r = run(a);
    assert_int_equal(r.status, 0);
    td_spawn_free(&r);
    struct stat st;
    assert_int_equal(stat(svg, &st), 0);
    assert_int_not_equal(stat(png, &st), 0);
    /* the command line wins over the preset */
    const char *b[] = {"tribodyn", "figures", "--set", "output.format=svg", "--format", "png", "--only",
                       "mesh-stiffness-models", "--out", out, NULL};
    r = run(b);
    assert_int_equal(r.status, 0);
    td_spawn_free(&r);
    assert_int_equal(stat(png, &st), 0);
    /* dpi: the PNG's width scales with it (its page size is fixed in points) */
    FILE *f = fopen(png, "rb");
    assert_non_null(f);
    unsigned char h[24];
    assert_int_equal(fread(h, 1, 24, f), 24);
    fclose(f);
    unsigned w150 = (unsigned)h[16] << 24 | (unsigned)h[17] << 16 | (unsigned)h[18] << 8 | h[19];
    snprintf(set_dpi, sizeof set_dpi, "output.dpi=300");
    const char *c[] = {"tribodyn", "figures", "--set", set_dpi, "--only", "mesh-stiffness-models", "--out", out, NULL};
    r = run(c);
    assert_int_equal(r.status, 0);
    td_spawn_free(&r);
    f = fopen(png, "rb");
    assert_non_null(f);
    assert_int_equal(fread(h, 1, 24, f), 24);
    fclose(f);
    unsigned w300 = (unsigned)h[16] << 24 | (unsigned)h[17] << 16 | (unsigned)h[18] << 8 | h[19];
    assert_true(w150 > 100);
    assert_true(w300 >= 2 * w150 - 2 && w300 <= 2 * w150 + 2);
}

static void ehl_command(void **state)
{
    (void)state;
    const char *a[] = {"tribodyn", "ehl", "--at", "pitch", "--json", NULL};
    td_spawn_result r = run(a);
    assert_int_equal(r.status, 0);
    mj_value *j = parse_or_fail(r.out);
    const char *keys[] = {"h_central_um", "h_min_um", "p_max_gpa", "load_n_per_m", "radius_mm",
                          "u_entrain_m_s", "moes_m", "moes_l", "nodes", "iterations", "residual",
                          "load_error", "converged", "solve_ms"};
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++)
        if (!mj_get(j, keys[i]))
            fail_msg("ehl JSON lacks key '%s'", keys[i]);
    /* MODEL-NOTES: pitch point load 116.3 kN/m, R 16.26 mm, u_e 2.731 m/s, M 2.98, L 16.2 */
    assert_true(fabs(mj_num(j, "load_n_per_m") - 116.3e3) < 0.1e3);
    assert_true(fabs(mj_num(j, "radius_mm") - 16.26) < 0.01);
    assert_true(fabs(mj_num(j, "u_entrain_m_s") - 2.731) < 0.001);
    assert_true(fabs(mj_num(j, "moes_m") - 2.98) < 0.01 && fabs(mj_num(j, "moes_l") - 16.2) < 0.1);
    assert_true(mj_num(j, "converged") == 1.0);
    assert_true(mj_num(j, "load_error") < 1e-6);
    assert_true(mj_num(j, "nodes") == 961.0);
    /* a film of about a micrometre, near Pan-Hamrock's 1.16 um */
    assert_true(mj_num(j, "h_central_um") > 1.0 && mj_num(j, "h_central_um") < 1.3);
    assert_true(mj_num(j, "h_min_um") < mj_num(j, "h_central_um"));
    mj_free(j);
    td_spawn_free(&r);

    char csv[512];
    snprintf(csv, sizeof csv, "%s/ehl.csv", tmpdir);
    const char *b[] = {"tribodyn", "ehl", "--at", "s_mm=22.5", "--newtonian", "--nodes", "481", "--csv", csv, NULL};
    r = run(b);
    assert_int_equal(r.status, 0);
    ASSERT_HAS(r.out, "Newtonian");
    td_spawn_free(&r);
    FILE *f = fopen(csv, "r");
    assert_non_null(f);
    char line[512];
    int rows = 0, header = 0;
    double load = 0.0, prev_x = -1e30, integral = 0.0, prev_p = 0.0;
    while (fgets(line, sizeof line, f)) {
        if (strncmp(line, "# load_n_per_m=", 15) == 0)
            load = atof(line + 15);
        if (line[0] == '#')
            continue;
        if (!header) {
            assert_string_equal(line, "x_um,p_pa,h_um,X,P,H,tau_p_pa,tau_g_pa,u_mid_m_s\n");
            header = 1;
            continue;
        }
        double x, p;
        assert_int_equal(sscanf(line, "%lf,%lf", &x, &p), 2);
        assert_true(x > prev_x && p >= 0.0);
        if (rows > 0)
            integral += 0.5 * (p + prev_p) * (x - prev_x) * 1e-6;
        prev_x = x;
        prev_p = p;
        rows++;
    }
    fclose(f);
    assert_int_equal(rows, 481);
    /* the pressure in the file carries the load in the file */
    assert_true(load > 0.0 && fabs(integral / load - 1.0) < 1e-5);

    const char *bad_at[] = {"tribodyn", "ehl", "--at", "middle", NULL};
    r = run(bad_at);
    assert_int_equal(r.status, 2);
    ASSERT_HAS(r.err, "approach, pitch, recession or s_mm=VALUE");
    td_spawn_free(&r);
    const char *outside[] = {"tribodyn", "ehl", "--at", "s_mm=50", NULL};
    r = run(outside);
    assert_int_equal(r.status, 1);
    ASSERT_HAS(r.err, "path of contact runs from A = 19.2389 mm to E = 32.6744 mm");
    td_spawn_free(&r);
    const char *nodes[] = {"tribodyn", "ehl", "--nodes", "20", NULL};
    r = run(nodes);
    assert_int_equal(r.status, 2);
    td_spawn_free(&r);
    const char *visc[] = {"tribodyn", "ehl", "--set", "lubricant.eta0_pa_s=0", NULL};
    r = run(visc);
    assert_int_equal(r.status, 1);
    ASSERT_HAS(r.err, "eta0_pa_s");
    td_spawn_free(&r);
}

static td_spawn_result run_cached(const char *const *argv, const char *cache_env)
{
    const char *env[] = {cache_env, NULL};
    td_spawn_result r;
    if (td_spawn(argv, env, &r) != 0)
        fail_msg("could not start $TD_BINARY");
    return r;
}

static void expect_array(const mj_value *j, const char *key, int n)
{
    const mj_value *a = mj_get(j, key);
    if (!a || a->type != MJ_ARRAY || (int)a->count != n)
        fail_msg("film JSON: '%s' should be an array of %d", key, n);
}

/* film, then the five models from its cache, then a damaged cache */
static void film_and_the_enhanced_models(void **state)
{
    (void)state;
    char cache_env[400], cache_dir[300];
    snprintf(cache_dir, sizeof cache_dir, "%s/cache", tmpdir);
    snprintf(cache_env, sizeof cache_env, "TRIBODYN_CACHE_DIR=%s", cache_dir);
    const char *film[] = {"tribodyn", "film", "--set", "solver.ehl_nodes=241", "--json", NULL};
    td_spawn_result r = run_cached(film, cache_env);
    assert_int_equal(r.status, 0);
    mj_value *j = parse_or_fail(r.out);
    int n = (int)mj_num(j, "positions");
    assert_true(n >= 200);
    const char *arrays[] = {"s_mm", "pairs", "load_n", "k_g", "k_o", "k_m", "c_g", "c_no", "c_m", "c_to", "dt_s"};
    for (size_t i = 0; i < sizeof arrays / sizeof arrays[0]; i++)
        expect_array(j, arrays[i], n);
    const char *keys[] = {"k_g_mean_n_per_m", "k_m_mean_n_per_m", "table_ms"};
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++)
        if (!mj_get(j, keys[i]))
            fail_msg("film JSON lacks key '%s'", keys[i]);
    assert_string_equal(mj_str(j, "cache"), "built");
    const mj_value *kg = mj_get(j, "k_g"), *km = mj_get(j, "k_m"), *ko = mj_get(j, "k_o");
    for (int i = 0; i < n; i++) {
        /* in series: below both, and 1/k_m = 1/k_g + 1/k_o */
        double g = kg->items[i].number, m = km->items[i].number, o = ko->items[i].number;
        assert_true(m < g && m < o);
        assert_true(fabs(1.0 / m - 1.0 / g - 1.0 / o) < 1e-9 / m);
    }
    assert_true(mj_num(j, "k_m_mean_n_per_m") < mj_num(j, "k_g_mean_n_per_m"));
    mj_free(j);
    td_spawn_free(&r);

    char csv[400];
    snprintf(csv, sizeof csv, "%s/film.csv", tmpdir);
    const char *film_csv[] = {"tribodyn", "film", "--set", "solver.ehl_nodes=241", "--csv", csv, NULL};
    r = run_cached(film_csv, cache_env);
    assert_int_equal(r.status, 0);
    ASSERT_HAS(r.out, "from the disk cache");
    td_spawn_free(&r);
    FILE *f = fopen(csv, "r");
    assert_non_null(f);
    char line[1024];
    int rows = 0;
    bool header = false;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#')
            continue;
        if (!header) {
            ASSERT_HAS(line, "s_mm,pairs,load_n,k_g,k_o,k_m,c_g,c_no,c_m,c_to");
            header = true;
        } else {
            rows++;
        }
    }
    fclose(f);
    assert_int_equal(rows, n);

    const char *all[] = {"tribodyn", "run", "--model", "all", "--set", "solver.ehl_nodes=241", "--periods",
                         "40", "--json", NULL};
    r = run_cached(all, cache_env);
    assert_int_equal(r.status, 0);
    j = parse_or_fail(r.out);
    const mj_value *models = mj_get(j, "models");
    assert_non_null(models);
    assert_int_equal(models->count, 5);
    const char *names[] = {"conventional", "stiffness", "normal", "tangential", "enhanced"};
    for (int k = 0; k < 5; k++) {
        const mj_value *m = &models->items[k];
        assert_string_equal(mj_str(m, "model"), names[k]);
        const mj_value *ft = mj_get(m, "film_table");
        assert_non_null(ft);
        if (k == 0) {
            assert_int_equal(ft->type, MJ_NULL);
        } else {
            /* read once from disk, then shared in memory */
            assert_string_equal(mj_str(ft, "origin"), k == 1 ? "disk" : "memory");
        }
    }
    /* the softer mesh deflects more */
    assert_true(mj_num(&models->items[1], "steady_mean_x") > mj_num(&models->items[0], "steady_mean_x"));
    mj_free(j);
    td_spawn_free(&r);

    /* damage the cached table: the run notes it, rebuilds, and succeeds */
    char cmd[800];
    snprintf(cmd, sizeof cmd,
             "f=$(ls %s/film-*.bin | head -1); printf 'XXXX' | dd of=\"$f\" bs=1 seek=5000 conv=notrunc "
             "2>/dev/null",
             cache_dir);
    assert_int_equal(system(cmd), 0);
    const char *stiff[] = {"tribodyn", "run", "--model", "stiffness", "--set", "solver.ehl_nodes=241", "--periods",
                           "20", NULL};
    r = run_cached(stiff, cache_env);
    assert_int_equal(r.status, 0);
    ASSERT_HAS(r.err, "note:");
    ASSERT_HAS(r.err, "checksum");
    ASSERT_HAS(r.out, "built in");
    td_spawn_free(&r);
}

/* each teaching preset shows what its comment says it shows */
/* sweep --compare conventional: the conventional arrays and the deltas in
 * JSON and CSV, the table; what is refused */
static void sweep_compare(void **state)
{
    (void)state;
    char cache_env[400], cache_dir[300], csv[400];
    snprintf(cache_dir, sizeof cache_dir, "%s/cache-compare", tmpdir);
    snprintf(cache_env, sizeof cache_env, "TRIBODYN_CACHE_DIR=%s", cache_dir);
    snprintf(csv, sizeof csv, "%s/compare.csv", tmpdir);
    const char *a[] = {"tribodyn", "sweep", "--param", "omega_e", "--from", "0.9", "--to", "1.1", "--steps", "2",
                       "--model", "enhanced", "--compare", "conventional", "--transient", "30", "--sampled", "6",
                       "--samples", "16", "--set", "solver.ehl_nodes=241", "--json", "--csv", csv, NULL};
    td_spawn_result r = run_cached(a, cache_env);
    if (r.status != 0)
        fail_msg("exit %d: %s", r.status, r.err);
    mj_value *j = parse_or_fail(r.out);
    assert_string_equal(mj_str(j, "model"), "enhanced");
    assert_string_equal(mj_str(j, "compare"), "conventional");
    const char *arrays[] = {"period", "mean_x", "rms_x", "pp_x", "min_x", "max_x", "regime", "settling_periods", NULL};
    for (int d = 0; d < 2; d++) {
        const mj_value *b = mj_get(j, d ? "down" : "up");
        assert_non_null(b);
        const mj_value *c = mj_get(b, "conventional");
        if (!c || c->type != MJ_OBJECT)
            fail_msg("%s.conventional is not an object", d ? "down" : "up");
        for (int k = 0; arrays[k]; k++) {
            const mj_value *v = mj_get(c, arrays[k]);
            if (!v || v->type != MJ_ARRAY || v->count != 2)
                fail_msg("%s.conventional.%s is not an array of 2", d ? "down" : "up", arrays[k]);
        }
        const char *deltas[] = {"delta_pp_x_percent", "delta_mean_x", "delta_settling_periods", "regime_changed"};
        for (int k = 0; k < 4; k++) {
            const mj_value *v = mj_get(b, deltas[k]);
            if (!v || v->type != MJ_ARRAY || v->count != 2)
                fail_msg("%s.%s is not an array of 2", d ? "down" : "up", deltas[k]);
        }
        /* the delta is what the two arrays say */
        for (int i = 0; i < 2; i++) {
            double pm = mj_get(b, "pp_x")->items[i].number, pc = mj_get(c, "pp_x")->items[i].number;
            double dp = mj_get(b, "delta_pp_x_percent")->items[i].number;
            assert_true(fabs(dp - 100.0 * (pm - pc) / pc) < 1e-6 * (1.0 + fabs(dp)));
            double dm = mj_get(b, "delta_mean_x")->items[i].number;
            assert_true(fabs(dm - (mj_get(b, "mean_x")->items[i].number - mj_get(c, "mean_x")->items[i].number)) <
                        1e-9);
            assert_int_equal(mj_get(b, "regime_changed")->items[i].type, MJ_BOOL);
        }
    }
    mj_free(j);
    td_spawn_free(&r);
    /* the CSV: the columns named quantity_model */
    FILE *f = fopen(csv, "r");
    assert_non_null(f);
    char line[4096];
    int rows = 0;
    bool header = false;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#')
            continue;
        if (!header) {
            const char *cols[] = {",settling_periods,", ",pp_x_conventional,", ",mean_x_conventional,",
                                  ",regime_conventional,", ",period_conventional,", ",delta_pp_x_percent_enhanced,",
                                  ",delta_mean_x_enhanced,", ",delta_settling_periods_enhanced,",
                                  ",regime_changed_enhanced,", ",valid,validity,valid_conventional,validity_conventional\n"};
            for (size_t k = 0; k < sizeof cols / sizeof cols[0]; k++)
                ASSERT_HAS(line, cols[k]);
            header = true;
            continue;
        }
        rows++;
    }
    fclose(f);
    assert_int_equal(rows, 4);
    /* the table: both models and the film's effect */
    const char *t[] = {"tribodyn", "sweep", "--param", "omega_e", "--from", "0.9", "--to", "1.1", "--steps", "2",
                       "--model", "enhanced", "--compare", "conventional", "--transient", "30", "--sampled", "6",
                       "--samples", "16", "--set", "solver.ehl_nodes=241", "--direction", "up", NULL};
    r = run_cached(t, cache_env);
    assert_int_equal(r.status, 0);
    ASSERT_HAS(r.out, "enhanced model against conventional");
    ASSERT_HAS(r.out, "d p-p %");
    ASSERT_HAS(r.out, "up: ");
    td_spawn_free(&r);
    /* refusals: exit 2, before any work, naming what is valid */
    static const struct {
        const char *args[8];
        const char *needle;
    } bad[] = {
        {{"--compare", "enhanced", "--model", "enhanced"}, "conventional only"},
        {{"--compare", "conventional", "--model", "conventional"}, "--model stiffness, normal, tangential or enhanced"},
        {{"--compare", "conventional"}, "the preset's [model] switches are off"},
        {{"--compare", "conventional", "--preset", "kahraman-singh"}, "[oscillator] enabled"},
    };
    for (size_t c = 0; c < sizeof bad / sizeof bad[0]; c++) {
        const char *argv[24] = {"tribodyn", "sweep", "--param", "omega_e", "--from", "0.9", "--to", "1.1",
                                "--steps", "2", "--csv", csv};
        int n = 12;
        for (int k = 0; bad[c].args[k]; k++)
            argv[n++] = bad[c].args[k];
        argv[n] = NULL;
        unlink(csv);
        r = run_cached(argv, cache_env);
        if (r.status != 2)
            fail_msg("case %zu: exit %d, expected 2 (%s)", c, r.status, r.err);
        ASSERT_HAS(r.err, bad[c].needle);
        assert_true(r.out[0] == '\0');
        struct stat st;
        assert_true(stat(csv, &st) != 0);
        td_spawn_free(&r);
    }
    const char *h[] = {"tribodyn", "sweep", "--help", NULL};
    r = run(h);
    ASSERT_HAS(r.out, "--compare conventional");
    td_spawn_free(&r);
}

static mj_value *run_preset_json(const char *preset, const char *command)
{
    const char *a[] = {"tribodyn", command, "--preset", preset, "--json", NULL};
    td_spawn_result r = run(a);
    if (r.status != 0)
        fail_msg("tribodyn %s --preset %s: exit %d: %s", command, preset, r.status, r.err);
    mj_value *j = parse_or_fail(r.out);
    td_spawn_free(&r);
    return j;
}

static void teaching_presets(void **state)
{
    (void)state;
    mj_value *j = run_preset_json("rattle", "run");
    assert_string_equal(mj_str(j, "regime"), "double_sided");
    assert_true(mj_num(j, "period") == 1.0);
    assert_true(mj_num(j, "steady_min_x") < -1.0 && mj_num(j, "steady_max_x") > 1.0);
    mj_free(j);
    j = run_preset_json("resonance", "run");
    assert_true(fabs(mj_num(j, "omega_e") - 1.0) < 0.01);
    assert_string_equal(mj_str(j, "regime"), "single_sided");
    assert_true(mj_num(j, "period") == 1.0);
    mj_free(j);
    j = run_preset_json("heavy-load", "ehl");
    /* a distinct second spike: well above the Hertzian peak */
    assert_true(mj_num(j, "spike_p_gpa") > 1.1 * mj_num(j, "p_hertz_gpa"));
    assert_true(mj_num(j, "spike_x_um") > 0.5 * mj_num(j, "half_width_um"));
    mj_free(j);
    j = run_preset_json("heavy-load", "run");
    assert_string_equal(mj_str(j, "regime"), "no_impact");
    mj_free(j);
}

static void bench_json(void **state)
{
    (void)state;
    const char *a[] = {"tribodyn", "bench", "--runs", "1", "--only", "model-build", "--json", NULL};
    td_spawn_result r = run(a);
    assert_int_equal(r.status, 0);
    mj_value *j = parse_or_fail(r.out);
    const mj_value *list = mj_get(j, "benchmarks");
    assert_non_null(list);
    assert_int_equal(list->count, 1);
    assert_string_equal(mj_str(&list->items[0], "name"), "model-build");
    assert_true(mj_num(&list->items[0], "median_ms") > 0.0);
    assert_true(mj_num(&list->items[0], "runs") == 1.0);
    mj_free(j);
    td_spawn_free(&r);
}

/* ---- issue 13: numbers ---- */

/* Without mesh damping (model.mesh_damping_ratio = 0, a legal value) c_g is
 * 0 and the film summary's ratios to it have no value: said in words
 * (before: "c_no/c_g -inf..inf", "c_m/c_g inf..-inf"). And run's JSON carries
 * valid and validity, true and "" for Table 1. */
static void no_inf_in_a_summary_and_valid_in_json(void **state)
{
    (void)state;
    const char *a[] = {"tribodyn", "film", "--set", "solver.ehl_nodes=121", "--set", "solver.path_positions=40",
                       "--set", "model.mesh_damping_ratio=0", NULL};
    td_spawn_result r = run(a);
    assert_int_equal(r.status, 0);
    ASSERT_HAS(r.out, "c_no/c_g none (c_g = 0: model.mesh_damping_ratio is 0)");
    assert_null(strstr(r.out, "inf"));
    assert_null(strstr(r.out, "nan"));
    td_spawn_free(&r);
    const char *b[] = {"tribodyn", "run", "--json", NULL};
    r = run(b);
    assert_int_equal(r.status, 0);
    mj_value *j = parse_or_fail(r.out);
    assert_non_null(mj_get(j, "valid"));
    assert_true(mj_get(j, "valid")->type == MJ_BOOL && mj_get(j, "valid")->number == 1);
    assert_string_equal(mj_str(j, "validity"), "");
    mj_free(j);
    td_spawn_free(&r);
}

/* In oscillator mode run reports only what applies: the gear pair's keys are present and null, "mode"
 * says why; the CSV is dimensionless (no backlash, no ms, no um); --model is refused. */
static void run_in_oscillator_mode_reports_only_what_applies(void **state)
{
    (void)state;
    const char *a[] = {"tribodyn", "run", "--preset", "kahraman-singh", "--periods", "40", "--set",
                       "oscillator.omega=0.8", "--json", NULL};
    td_spawn_result r = run(a);
    assert_int_equal(r.status, 0);
    mj_value *j = parse_or_fail(r.out);
    assert_string_equal(mj_str(j, "mode"), "oscillator");
    assert_string_equal(mj_str(j, "model"), "oscillator");
    const char *gear_keys[] = {"film_stiffness", "normal_damping", "tangential_damping", "mesh_stiffness",
                               "contact_ratio", "k_g_mean_n_per_m", "k_iso6336_mean_n_per_m", "k_ratio_to_iso6336",
                               "m_e_kg", "omega_n_rad_s", "mesh_frequency_hz", "k_m_mean_n_per_m"};
    for (size_t i = 0; i < sizeof gear_keys / sizeof gear_keys[0]; i++) {
        const mj_value *v = mj_get(j, gear_keys[i]);
        if (!v || v->type != MJ_NULL)
            fail_msg("oscillator JSON: '%s' is %s (it stays, null)", gear_keys[i], v ? "not null" : "missing");
    }
    const mj_value *osc = mj_get(j, "oscillator");
    assert_true(osc && osc->type == MJ_OBJECT);
    assert_true(mj_num(osc, "omega") == 0.8 && mj_num(osc, "zeta") == 0.05);
    assert_true(mj_num(j, "omega_e") == 0.8);
    assert_true(mj_num(j, "steady_pp_x") > 0.0);
    mj_free(j);
    td_spawn_free(&r);

    /* the gear pair: "mode" gear, its keys numbers, "oscillator" null */
    const char *g[] = {"tribodyn", "run", "--periods", "20", "--json", NULL};
    r = run(g);
    assert_int_equal(r.status, 0);
    j = parse_or_fail(r.out);
    assert_string_equal(mj_str(j, "mode"), "gear");
    const mj_value *mf = mj_get(j, "mesh_frequency_hz"), *on = mj_get(j, "oscillator");
    assert_true(mf && mf->type == MJ_NUMBER);
    assert_true(on && on->type == MJ_NULL);
    mj_free(j);
    td_spawn_free(&r);

    char csv[512];
    snprintf(csv, sizeof csv, "%s/osc.csv", tmpdir);
    const char *c[] = {"tribodyn", "run", "--preset", "kahraman-singh", "--periods", "10", "--set",
                       "solver.samples_per_period=16", "--csv", csv, NULL};
    r = run(c);
    if (r.status != 0)
        fail_msg("run --csv in oscillator mode: exit %d: %s", r.status, r.err);
    assert_null(strstr(r.out, "kg"));
    assert_null(strstr(r.out, "rad/s"));
    td_spawn_free(&r);
    FILE *f = fopen(csv, "r");
    assert_non_null(f);
    char line[1024];
    int rows = 0, header = 0;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#') {
            if (strstr(line, "backlash") || strstr(line, "_um") || strstr(line, "time_ms") ||
                strstr(line, "m_e_kg") || strstr(line, "mesh_stiffness") || strstr(line, "omega_n_rad_s"))
                fail_msg("oscillator CSV header names a gear quantity: %s", line);
            continue;
        }
        if (!header) {
            assert_string_equal(line, "t,t_periods,x,v,a,k\n");
            header = 1;
            continue;
        }
        double t, tp, x, v, acc, k;
        assert_int_equal(sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf", &t, &tp, &x, &v, &acc, &k), 6);
        assert_true(fabs(tp - t * 0.36 / (2.0 * M_PI)) < 1e-8 * (1.0 + tp)); /* omega = 0.36 in the preset */
        rows++;
    }
    fclose(f);
    assert_int_equal(rows, 10 * 16 + 1);

    /* the gear pair's model choices do not apply */
    const char *m[] = {"tribodyn", "run", "--preset", "kahraman-singh", "--model", "all", NULL};
    r = run(m);
    assert_int_equal(r.status, 2);
    ASSERT_HAS(r.err, "[oscillator] enabled = on");
    td_spawn_free(&r);
    const char *sw[] = {"tribodyn", "run", "--preset", "kahraman-singh", "--film-stiffness", "on", NULL};
    r = run(sw);
    assert_int_equal(r.status, 2);
    ASSERT_HAS(r.err, "--film-stiffness");
    td_spawn_free(&r);

    /* the figure set is the gear pair's: refused before any work, no directory made */
    char out[600];
    snprintf(out, sizeof out, "%s/figs", tmpdir);
    const char *fg[] = {"tribodyn", "figures", "--preset", "kahraman-singh", "--out", out, NULL};
    r = run(fg);
    assert_int_equal(r.status, 1);
    ASSERT_HAS(r.err, "[oscillator] enabled = on");
    ASSERT_HAS(r.err, "oscillator.enabled=off");
    td_spawn_free(&r);
    struct stat st;
    assert_int_not_equal(stat(out, &st), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(version_and_help),
        cmocka_unit_test(run_json_has_the_contract_keys),
        cmocka_unit_test(run_csv),
        cmocka_unit_test(sweep_compare),
        cmocka_unit_test(bad_input_exit_statuses),
        cmocka_unit_test(preset_by_name_and_file),
        cmocka_unit_test(preset_search_path),
        cmocka_unit_test(ehl_command),
        cmocka_unit_test_setup_teardown(film_and_the_enhanced_models, make_tmpdir, remove_tmpdir),
        cmocka_unit_test(teaching_presets),
        cmocka_unit_test_setup_teardown(output_section_sets_the_figure_defaults, make_tmpdir, remove_tmpdir),
        cmocka_unit_test(bench_json),
        cmocka_unit_test(no_inf_in_a_summary_and_valid_in_json),
        cmocka_unit_test_setup_teardown(run_in_oscillator_mode_reports_only_what_applies, make_tmpdir, remove_tmpdir),
    };
    return cmocka_run_group_tests(tests, make_tmpdir, remove_tmpdir);
}
