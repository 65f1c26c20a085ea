#include "map_job.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "json.h"
#include "sweep_job.h"

static void usage(const char *program)
{
    printf("usage: %s map --x KEY --x-from A --x-to B --x-steps N\n"
           "               --y KEY --y-from C --y-to D --y-steps M [options]\n"
           "\n"
           "A map of the motion over two parameters: at each of the M values of the y key, a\n"
           "sweep of the x key over its N values (continued along x when asked). Per cell: period,\n"
           "impact regime, mean, rms and p-p of x, min x, first-harmonic amplitude, dynamic factor,\n"
           "separation and back-contact fractions, the largest Lyapunov exponent with --lyapunov,\n"
           "the validity flag, and the film's effect with --compare conventional.\n"
           "\n"
           "options:\n"
           "  --x KEY, --y KEY         what tribodyn sweep --param takes: omega_e, f_m, f_e or a numeric\n"
           "                           preset key section.key (two different ones)\n"
           "  --x-from A --x-to B --x-steps N, --y-from C --y-to D --y-steps M\n"
           "                           the ranges (from below to) and the values on each axis (at least 2)\n"
           "  --continuation up|down|both|off\n"
           "                           each cell starts from the end state of its left (up) or right\n"
           "                           (down) neighbour; both: both, and the cells where they differ are\n"
           "                           hysteresis; off: every cell from --x0, --v0 (default up)\n"
           "  --transient N --sampled N --samples N --threads N --x0 X --v0 V --lyapunov\n"
           "                           as in tribodyn sweep (default 300 + 100 periods, all cores)\n"
           "  --model NAME             conventional | stiffness | normal | tangential | enhanced\n"
           "  --compare conventional   also the conventional model at every cell, and the differences\n"
           "  --csv FILE               one row per direction and cell (written atomically)\n"
           "  --json                   one JSON object: x_values, y_values, 2-D arrays per direction\n"
           "  --allow-long             run a map estimated to take more than an hour here anyway\n"
           "  --preset FILE, --set SECTION.KEY=VALUE, --no-cache, --help\n"
           "\n"
           "A map estimated to take more than an hour is refused before any work, with the estimate;\n"
           "tribodyn-mpi map takes the same options over MPI ranks (docs/guide.md, on a cluster).\n",
           program);
}

static bool parse_compare(const td_cli *cli, const char *text, td_sweep_opts *o)
{
    td_error e;
    if (td_sweep_compare_parse(text, &o->compare, &e) == TD_OK)
        return true;
    cli_error(cli, "--compare %s", e.msg);
    return false;
}

int map_job_setup(map_job *j, int argc, char **argv, const char *program, int ranks, bool *done)
{
    memset(j, 0, sizeof *j);
    j->ranks = ranks < 1 ? 1 : ranks;
    *done = false;
    j->cli.command = "map";
    td_map_spec_default(&j->spec);
    td_sweep_opts *o = &j->spec.sweep;
    const char *x = NULL, *xf = NULL, *xt = NULL, *xn = NULL, *y = NULL, *yf = NULL, *yt = NULL, *yn = NULL,
               *continuation = NULL, *transient = NULL, *sampled = NULL, *samples = NULL, *threads = NULL,
               *x0 = NULL, *v0 = NULL, *model = NULL, *compare = NULL;
    const cli_option opts[] = {{"x", &x, NULL, CLI_VALUE},
                               {"x-from", &xf, NULL, CLI_VALUE},
                               {"x-to", &xt, NULL, CLI_VALUE},
                               {"x-steps", &xn, NULL, CLI_VALUE},
                               {"y", &y, NULL, CLI_VALUE},
                               {"y-from", &yf, NULL, CLI_VALUE},
                               {"y-to", &yt, NULL, CLI_VALUE},
                               {"y-steps", &yn, NULL, CLI_VALUE},
                               {"continuation", &continuation, NULL, CLI_VALUE},
                               {"transient", &transient, NULL, CLI_VALUE},
                               {"sampled", &sampled, NULL, CLI_VALUE},
                               {"samples", &samples, NULL, CLI_VALUE},
                               {"threads", &threads, NULL, CLI_VALUE},
                               {"x0", &x0, NULL, CLI_VALUE},
                               {"v0", &v0, NULL, CLI_VALUE},
                               {"model", &model, NULL, CLI_VALUE},
                               {"compare", &compare, NULL, CLI_VALUE},
                               {"csv", &j->csv, NULL, CLI_OUTPUT},
                               {"lyapunov", NULL, &o->lyapunov, CLI_VALUE},
                               {"allow-long", NULL, &j->allow_long, CLI_VALUE},
                               {0}};
    if (cli_parse(&j->cli, argc, argv, opts) != TD_EXIT_OK)
        return TD_EXIT_USAGE;
    if (j->cli.help) {
        usage(program);
        *done = true;
        return TD_EXIT_OK;
    }
    td_error e;
    const td_cli *cli = &j->cli;
    if (!x || !xf || !xt || !xn || !y || !yf || !yt || !yn) {
        cli_error(cli, "needs --x KEY --x-from A --x-to B --x-steps N --y KEY --y-from C --y-to D --y-steps M "
                       "(see %s map --help)", program);
        return TD_EXIT_USAGE;
    }
    const sweep_run_texts run_texts = {transient, sampled, samples, threads, x0, v0};
    if (continuation && td_map_continuation_parse(continuation, o, &e) != TD_OK) {
        cli_error(cli, "%s", e.msg);
        return TD_EXIT_USAGE;
    }
    if ((compare && !parse_compare(cli, compare, o)) ||
        !cli_parse_number(cli, "--x-from", xf, &j->spec.x_from) || !cli_parse_number(cli, "--x-to", xt, &j->spec.x_to) ||
        !cli_parse_number(cli, "--y-from", yf, &j->spec.y_from) || !cli_parse_number(cli, "--y-to", yt, &j->spec.y_to) ||
        !cli_parse_int(cli, "--x-steps", xn, 2, 10000, &j->spec.nx) ||
        !cli_parse_int(cli, "--y-steps", yn, 2, 10000, &j->spec.ny) || !sweep_run_texts_parse(cli, &run_texts, o))
        return TD_EXIT_USAGE;
    snprintf(j->spec.x_name, sizeof j->spec.x_name, "%s", x);
    snprintf(j->spec.y_name, sizeof j->spec.y_name, "%s", y);
    if (strlen(x) >= sizeof j->spec.x_name || strlen(y) >= sizeof j->spec.y_name) {
        cli_error(cli, "--x or --y: a key name of at most %zu characters", sizeof j->spec.x_name - 1);
        return TD_EXIT_USAGE;
    }
    int rc = cli_load_params(cli, &j->p, j->label, sizeof j->label);
    if (rc != TD_EXIT_OK)
        return rc;
    if (model && td_model_select(&j->p, model, &e) != TD_OK) {
        cli_error(cli, "--model %s: %s", model, e.msg);
        return TD_EXIT_USAGE;
    }
    if (compare && (j->p.osc_enabled || (!j->p.film_stiffness && !j->p.normal_damping && !j->p.tangential_damping))) {
        cli_error(cli, "--compare %s: the model mapped has no oil-film term to compare; choose one with --model "
                       "stiffness, normal, tangential or enhanced", compare);
        return TD_EXIT_USAGE;
    }
    if (td_map_prepare(&j->p, &j->spec, &j->m, &e) != TD_OK) {
        cli_error(cli, "%s", e.msg);
        return TD_EXIT_FAIL;
    }
    const int workers = j->ranks * j->m.spec.sweep.threads;
    td_film_cache *probe = cli_film_cache(cli, 0, &j->p);
    j->estimate_s = td_map_estimate_s(&j->p, &j->m, workers, probe, &j->tables_s);
    td_film_cache_free(probe);
    if (j->estimate_s > 3600.0 && !j->allow_long) {
        cli_error(cli,
                  "this map of %d x %d cells would take about %.1f hours on %d core%s (%.0f %% of it film tables): "
                  "run it on more machines with mpirun -n RANKS tribodyn-mpi map and the same options (or srun under "
                  "Slurm; docs/guide.md, Running on a cluster), make it coarser (--x-steps, --y-steps, --transient, "
                  "--sampled), or give --allow-long to run it here anyway",
                  j->spec.nx, j->spec.ny, j->estimate_s / 3600.0, workers, workers == 1 ? "" : "s",
                  100.0 * j->tables_s / j->estimate_s);
        td_map_free(&j->m);
        return TD_EXIT_FAIL;
    }
    return TD_EXIT_OK;
}

void map_job_free(map_job *j)
{
    td_map_free(&j->m);
}

static const char *direction_key(const td_map_result *m, td_sweep_direction d)
{
    return m->spec.sweep.continuation ? td_sweep_direction_name(d) : "single";
}

static void json_grid(td_json *js, const td_map_result *m, td_map_quantity q, td_sweep_direction d, const char *key)
{
    json_key(js, key);
    json_begin_array(js);
    for (int iy = 0; iy < m->spec.ny; iy++) {
        json_begin_array(js);
        for (int ix = 0; ix < m->spec.nx; ix++) {
            double v = td_map_cell(m, q, d, iy, ix);
            if (q == TD_MAP_REGIME && isfinite(v))
                json_string(js, td_regime_name((td_regime)(int)v));
            else if ((q == TD_MAP_PERIOD || q == TD_MAP_VALID || q == TD_MAP_REGIME_CHANGED) && isfinite(v))
                json_int(js, (long)v);
            else if (isfinite(v))
                json_number(js, v);
            else
                json_null(js);
        }
        json_end_array(js);
    }
    json_end_array(js);
}

static void print_json(const map_job *j)
{
    const td_map_result *m = &j->m;
    td_json js;
    json_init(&js, stdout);
    json_begin_object(&js);
    json_kv_string(&js, "preset", j->label);
    json_kv_string(&js, "model", m->model);
    json_kv_string(&js, "x_param", m->spec.x_name);
    json_kv_string(&js, "y_param", m->spec.y_name);
    json_kv_string(&js, "x_label", m->x.label);
    json_kv_string(&js, "y_label", m->y.label);
    json_kv_numbers(&js, "x_values", m->xs, m->spec.nx);
    json_kv_numbers(&js, "y_values", m->ys, m->spec.ny);
    json_kv_string(&js, "continuation", td_map_continuation_name(&m->spec.sweep));
    json_kv_int(&js, "transient_periods", m->spec.sweep.transient_periods);
    json_kv_int(&js, "sampled_periods", m->spec.sweep.sampled_periods);
    json_kv_int(&js, "samples_per_period", m->spec.sweep.samples_per_period);
    static const struct {
        td_map_quantity q;
        const char *key;
    } grids[] = {{TD_MAP_PERIOD, "period"},
                 {TD_MAP_REGIME, "regime"},
                 {TD_MAP_MEAN_X, "mean_x"},
                 {TD_MAP_RMS_X, "rms_x"},
                 {TD_MAP_PP_X, "pp_x"},
                 {TD_MAP_MIN_X, "min_x"},
                 {TD_MAP_AMPLITUDE, "ampl_1"},
                 {TD_MAP_DYNAMIC_FACTOR, "dynamic_factor"},
                 {TD_MAP_SEPARATION, "separation_fraction"},
                 {TD_MAP_BACK_CONTACT, "back_contact_fraction"},
                 {TD_MAP_VALID, "valid"}};
    const td_sweep_direction dirs[2] = {TD_SWEEP_UP, TD_SWEEP_DOWN};
    for (int d = 0; d < 2; d++) {
        if (!td_map_branch(m, 0, dirs[d]))
            continue;
        json_key(&js, direction_key(m, dirs[d]));
        json_begin_object(&js);
        for (size_t g = 0; g < sizeof grids / sizeof grids[0]; g++)
            json_grid(&js, m, grids[g].q, dirs[d], grids[g].key);
        if (m->spec.sweep.lyapunov)
            json_grid(&js, m, TD_MAP_LYAPUNOV, dirs[d], "lyapunov");
        if (m->spec.sweep.compare) {
            json_grid(&js, m, TD_MAP_DELTA_PP_PERCENT, dirs[d], "delta_pp_x_percent");
            json_grid(&js, m, TD_MAP_DELTA_MEAN_X, dirs[d], "delta_mean_x");
            json_grid(&js, m, TD_MAP_REGIME_CHANGED, dirs[d], "delta_regime_changed");
        }
        json_end_object(&js);
    }
    json_kv_int(&js, "hysteresis_cells", td_map_hysteresis_cells(m));
    json_kv_number(&js, "estimate_s", j->estimate_s);
    json_kv_number(&js, "map_ms", m->map_ms);
    json_end_object(&js);
    json_finish(&js);
}

/* One character per cell, y upwards: the regime (n no impact, s
 * single-sided, d double-sided; capitals for a period above 1, ? none
 * found), x failed, ! not physical. */
static void print_text(const map_job *j)
{
    const td_map_result *m = &j->m;
    const td_sweep_direction d = td_map_branch(m, 0, TD_SWEEP_UP) ? TD_SWEEP_UP : TD_SWEEP_DOWN;
    printf("tribodyn map: %s model, %d x %d cells (%s)\n", m->model, m->spec.nx, m->spec.ny, j->label);
    printf("  x  %s from %.6g to %.6g\n  y  %s from %.6g to %.6g\n", m->x.label, m->spec.x_from, m->spec.x_to,
           m->y.label, m->spec.y_from, m->spec.y_to);
    char cores[64];
    if (j->ranks > 1)
        snprintf(cores, sizeof cores, "%d ranks x %d thread%s", j->ranks, m->spec.sweep.threads,
                 m->spec.sweep.threads == 1 ? "" : "s");
    else
        snprintf(cores, sizeof cores, "%d threads", m->spec.sweep.threads);
    printf("  %d transient + %d sampled mesh periods per cell, continuation %s, %s, %.2f s (estimated %.2f s)\n",
           m->spec.sweep.transient_periods, m->spec.sweep.sampled_periods, td_map_continuation_name(&m->spec.sweep),
           cores, m->map_ms / 1e3, j->estimate_s);
    int counts[3] = {0, 0, 0}, periodic = 0, failed = 0, invalid = 0;
    for (int iy = 0; iy < m->spec.ny; iy++)
        for (int ix = 0; ix < m->spec.nx; ix++) {
            double valid = td_map_cell(m, TD_MAP_VALID, d, iy, ix);
            if (valid < 0) {
                failed++;
                continue;
            }
            invalid += valid == 0;
            counts[(int)td_map_cell(m, TD_MAP_REGIME, d, iy, ix)]++;
            periodic += td_map_cell(m, TD_MAP_PERIOD, d, iy, ix) > 0;
        }
    printf("  %s: no impact %d, single-sided %d, double-sided %d cells; periodic (up to 16) %d; failed %d; not "
           "physical %d; hysteresis %d\n",
           direction_key(m, d), counts[0], counts[1], counts[2], periodic, failed, invalid,
           td_map_hysteresis_cells(m));
    if (m->spec.nx > 120)
        return;
    printf("  (%s; n no impact, s single-sided, d double-sided, capital: period above 1, ?: no period up to 16, "
           "x failed, !: not physical%s)\n",
           direction_key(m, d), td_map_hysteresis_cells(m) ? ", * hysteresis" : "");
    for (int iy = m->spec.ny - 1; iy >= 0; iy--) {
        printf("  %10.5g |", m->ys[iy]);
        for (int ix = 0; ix < m->spec.nx; ix++) {
            double valid = td_map_cell(m, TD_MAP_VALID, d, iy, ix);
            int period = (int)td_map_cell(m, TD_MAP_PERIOD, d, iy, ix);
            char c = "nsd"[valid < 0 ? 0 : (int)td_map_cell(m, TD_MAP_REGIME, d, iy, ix)];
            if (valid < 0)
                c = 'x';
            else if (td_map_hysteresis(m, iy, ix))
                c = '*';
            else if (valid == 0)
                c = '!';
            else if (period == 0)
                c = '?';
            else if (period > 1)
                c = (char)(c - 'a' + 'A');
            putchar(c);
        }
        putchar('\n');
    }
    printf("  %10s  %-*.6g%.6g\n", "", m->spec.nx > 8 ? m->spec.nx - 6 : 2, m->spec.x_from, m->spec.x_to);
}

int map_job_output(map_job *j)
{
    td_error e;
    if (j->csv && td_map_write_csv(j->csv, &j->m, j->label, &e) != TD_OK) {
        cli_error(&j->cli, "%s", e.msg);
        return TD_EXIT_FAIL;
    }
    if (j->cli.json)
        print_json(j);
    else
        print_text(j);
    return TD_EXIT_OK;
}
