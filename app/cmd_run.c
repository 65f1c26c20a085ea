/* tribodyn run: the dynamic response of one model at one operating point. */
#include <math.h>
#include <limits.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "json.h"
#include "td_atomic.h"
#include "td_film_cache.h"
#include "td_pipeline.h"

static void usage(void)
{
    puts("usage: tribodyn run [options]\n"
         "\n"
         "Integrates the gear dynamics (Eq. 7) from rest and reports the steady state.\n"
         "\n"
         "options:\n"
         "  --preset FILE            preset to start from (default: the paper's Table 1)\n"
         "  --set SECTION.KEY=VALUE  override one preset key (repeatable)\n"
         "  --model NAME             conventional | stiffness | normal | tangential | enhanced,\n"
         "                           or all: the five side by side (the paper's Figs 6, 10-13)\n"
         "  --film-stiffness on|off  --normal-damping on|off  --tangential-damping on|off\n"
         "                           the three oil-film switches, one at a time\n"
         "  --periods N              mesh periods to integrate (preset [solver] periods)\n"
         "  --csv FILE               write the sampled history t, x, v, a, k (written atomically)\n"
         "  --json                   print one JSON object instead of the summary\n"
         "  --no-cache               neither read nor write the oil-film table on disk\n"
         "  --help                   this text\n"
         "\n"
         "x is the dynamic transmission error over the half backlash b, t = omega_n * time.\n"
         "Settling: the first time (mesh periods, from rest) after which |x(t) - x(t - pT)| < 0.001\n"
         "stays so to the end, p the period; first overshoot: the first maximum of x.\n"
         "A model with an oil-film term needs the film table (a few seconds the first time;\n"
         "then from the cache in ~/.cache/tribodyn, or $TRIBODYN_CACHE_DIR).");
}

static int set_switch(const td_cli *cli, const char *opt, const char *key, const char *value, td_params *p)
{
    const td_param_key *k = td_param_find("model", key);
    double v;
    td_error err;
    if (td_param_parse(k, value, &v, &err) != TD_OK) {
        cli_error(cli, "--%s %s: %s", opt, value, err.msg);
        return -1;
    }
    td_param_set(p, k, v);
    return 0;
}

/* "a, b, c" of a list key, for the CSV header and the summary */
static const char *list_text(const td_params *p, const char *section, const char *key, char *buf, size_t size)
{
    td_param_list_format(p, td_param_list_find(section, key), buf, size);
    return buf;
}

/* The oscillator's CSV: dimensionless throughout (no backlash, no time in ms, no DTE in um: it has
 * no dimensional scale), the gear pair's keys left out because they did not run. */
static void write_csv_oscillator(FILE *f, const td_model *m, const td_record *rec)
{
    const td_params *p = &m->params;
    char a[TD_OSC_MAX_HARMONICS * 26 + 8], ph[sizeof a], e[sizeof a], eph[sizeof a];
    fprintf(f, "# mode=oscillator (dimensionless Kahraman-Singh form; the gear sections are not used)\n");
    fprintf(f, "# zeta=%.12g\n# f_m=%.12g\n# f_a=%.12g\n# f_e=%.12g\n# omega=%.12g\n", p->osc_zeta, p->osc_f_m,
            p->osc_f_a, p->osc_f_e, p->osc_omega);
    fprintf(f, "# stiffness_harmonics=%s\n# stiffness_phases_deg=%s\n# ste_harmonics=%s\n# ste_phases_deg=%s\n",
            list_text(p, "oscillator", "stiffness_harmonics", a, sizeof a),
            list_text(p, "oscillator", "stiffness_phases_deg", ph, sizeof ph),
            list_text(p, "oscillator", "ste_harmonics", e, sizeof e),
            list_text(p, "oscillator", "ste_phases_deg", eph, sizeof eph));
    fprintf(f, "# rtol=%.3g\n# periods=%d\n# samples_per_period=%d\n", p->rtol, p->periods, p->samples_per_period);
    fprintf(f, "# columns (all dimensionless): t = natural time omega_n t, t_periods = t / T in excitation "
               "periods T = 2 pi / omega, x = displacement over the half clearance, v = dx/dt, a = d2x/dt2, "
               "k = stiffness k(t)\n");
    fprintf(f, "t,t_periods,x,v,a,k\n");
    const double inv_T = 1.0 / rec->period_T;
    for (int i = 0; i < rec->samples; i++)
        fprintf(f, "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", rec->t[i], rec->t[i] * inv_T, rec->x[i], rec->v[i],
                rec->a[i], rec->k[i]);
}

static td_status write_csv(const char *path, const td_model *m, const td_run_result *r,
                           const char *preset_label, td_error *err)
{
    td_atomic_file af;
    td_status st = td_atomic_open(&af, path, err);
    if (st != TD_OK)
        return st;
    FILE *f = af.f;
    const td_params *p = &m->params;
    const td_scaling *sc = &m->scaling;
    fprintf(f, "# tribodyn %s run\n", TD_VERSION);
    fprintf(f, "# preset=%s\n", preset_label);
    fprintf(f, "# model=%s\n", td_model_name(p));
    if (p->osc_enabled) {
        write_csv_oscillator(f, m, &r->rec);
        return td_atomic_commit(&af, err);
    }
    fprintf(f, "# film_stiffness=%s\n# normal_damping=%s\n# tangential_damping=%s\n",
            p->film_stiffness ? "on" : "off", p->normal_damping ? "on" : "off",
            p->tangential_damping ? "on" : "off");
    fprintf(f, "# mesh_stiffness=%s\n", td_stiffness_model_name(p->mesh_stiffness));
    fprintf(f, "# omega_n_rad_s=%.12g\n# omega_e=%.12g\n# f_m=%.12g\n# f_e=%.12g\n", sc->omega_n_rad_s,
            sc->omega_e, sc->f_m, sc->f_e);
    fprintf(f, "# k_ref_n_per_m=%.12g\n# backlash_um=%.12g\n# m_e_kg=%.12g\n", sc->k_ref_n_per_m,
            p->backlash_um, sc->m_e_kg);
    fprintf(f, "# rtol=%.3g\n# periods=%d\n# samples_per_period=%d\n", p->rtol, p->periods,
            p->samples_per_period);
    fprintf(f, "# columns: t = omega_n * time, x = DTE / b, v = dx/dt, a = d2x/dt2, "
               "k = k_m / k_ref (dimensionless); time_ms and dte_um dimensional\n");
    fprintf(f, "t,x,v,a,k,time_ms,dte_um\n");
    const td_record *rec = &r->rec;
    double to_ms = 1e3 / sc->omega_n_rad_s, to_um = p->backlash_um;
    for (int i = 0; i < rec->samples; i++)
        fprintf(f, "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", rec->t[i], rec->x[i], rec->v[i],
                rec->a[i], rec->k[i], rec->t[i] * to_ms, rec->x[i] * to_um);
    return td_atomic_commit(&af, err);
}

/* key: value, or key: null when the quantity does not apply */
static void kv_number_if(td_json *j, const char *key, bool applies, double v)
{
    json_key(j, key);
    if (applies)
        json_number(j, v);
    else
        json_null(j);
}

static void kv_bool_if(td_json *j, const char *key, bool applies, bool v)
{
    json_key(j, key);
    if (applies)
        json_bool(j, v);
    else
        json_null(j);
}

static void json_run_fields(td_json *j, const td_model *m, const td_run_result *r)
{
    const td_params *p = &m->params;
    const td_scaling *sc = &m->scaling;
    const td_steady *s = &r->steady;
    td_iso6336 iso;
    td_iso6336_stiffness(&m->gear, p, &iso);
    /* In oscillator mode the gear pair did not run: its keys stay (the JSON contract lists them) and
     * are null, and "mode" says why (docs/guide.md, tribodyn run). */
    const bool gear = !p->osc_enabled;
    json_kv_string(j, "mode", gear ? "gear" : "oscillator");
    json_kv_string(j, "model", td_model_name(p));
    kv_bool_if(j, "film_stiffness", gear, p->film_stiffness);
    kv_bool_if(j, "normal_damping", gear, p->normal_damping);
    kv_bool_if(j, "tangential_damping", gear, p->tangential_damping);
    json_key(j, "mesh_stiffness");
    if (gear)
        json_string(j, td_stiffness_model_name(p->mesh_stiffness));
    else
        json_null(j);
    kv_number_if(j, "contact_ratio", gear, m->gear.contact_ratio);
    kv_number_if(j, "k_g_mean_n_per_m", gear, m->path.k_mean_n_per_m);
    kv_number_if(j, "k_iso6336_mean_n_per_m", gear, iso.c_gamma_n_per_m);
    kv_number_if(j, "k_ratio_to_iso6336", gear, m->path.k_mean_n_per_m / iso.c_gamma_n_per_m);
    kv_number_if(j, "m_e_kg", gear, sc->m_e_kg);
    kv_number_if(j, "omega_n_rad_s", gear, sc->omega_n_rad_s);
    kv_number_if(j, "mesh_frequency_hz", gear, m->gear.mesh_frequency_hz);
    json_key(j, "oscillator");
    if (gear) {
        json_null(j);
    } else {
        json_begin_object(j);
        json_kv_number(j, "zeta", p->osc_zeta);
        json_kv_number(j, "f_m", p->osc_f_m);
        json_kv_number(j, "f_a", p->osc_f_a);
        json_kv_number(j, "f_e", p->osc_f_e);
        json_kv_number(j, "omega", p->osc_omega);
        json_kv_numbers(j, "stiffness_harmonics", p->osc_stiffness_harmonics, p->osc_harmonics);
        json_kv_numbers(j, "stiffness_phases_deg", p->osc_stiffness_phases_deg, p->osc_phases);
        json_kv_numbers(j, "ste_harmonics", p->osc_ste_harmonics, p->osc_ste_count);
        json_kv_numbers(j, "ste_phases_deg", p->osc_ste_phases_deg, p->osc_ste_phase_count);
        json_end_object(j);
    }
    json_kv_number(j, "omega_e", sc->omega_e);
    json_kv_number(j, "f_m", sc->f_m);
    json_kv_number(j, "f_e", sc->f_e);
    json_kv_int(j, "periods", r->rec.poincare - 1);
    json_kv_int(j, "steady_periods", s->steady_periods);
    json_kv_number(j, "steady_mean_x", s->mean_x);
    json_kv_number(j, "steady_rms_x", s->rms_x);
    json_kv_number(j, "steady_pp_x", s->pp_x);
    json_kv_number(j, "steady_min_x", s->min_x);
    json_kv_number(j, "steady_max_x", s->max_x);
    json_kv_string(j, "regime", td_regime_name(s->regime));
    /* physically possible (docs/model.md, Validity); validity: why not, "" when valid */
    json_kv_bool(j, "valid", r->valid);
    json_kv_string(j, "validity", r->validity);
    json_kv_int(j, "period", s->period);
    /* null when not settled (json_number writes NaN as null) */
    json_kv_number(j, "settling_periods", s->settling_periods);
    json_kv_number(j, "settling_tolerance", TD_SETTLING_TOL);
    json_kv_int(j, "settling_lag_periods", s->settling_lag);
    json_key(j, "settling_poincare_periods");
    if (s->settling_poincare >= 0)
        json_int(j, s->settling_poincare);
    else
        json_null(j);
    json_kv_number(j, "first_peak_x", s->first_peak_x);
    json_kv_number(j, "first_peak_periods", s->first_peak_periods);
    json_key(j, "poincare");
    json_begin_array(j);
    for (int i = r->rec.poincare - s->steady_periods; i < r->rec.poincare; i++) {
        json_begin_array(j);
        json_number(j, r->rec.px[i]);
        json_number(j, r->rec.pv[i]);
        json_end_array(j);
    }
    json_end_array(j);
    json_kv_int(j, "steps", r->rec.stats.steps);
    json_kv_int(j, "rejected_steps", r->rec.stats.error_fails);
    json_kv_int(j, "rhs_evals", r->rec.stats.rhs_evals);
    json_kv_int(j, "contact_events", r->rec.stats.contact_events);
    json_kv_number(j, "h_min", r->rec.stats.h_min);
    json_kv_number(j, "h_max", r->rec.stats.h_max);
    json_kv_number(j, "rtol", p->rtol);
    kv_number_if(j, "k_m_mean_n_per_m", gear, m->cycle.k_mean * sc->k_ref_n_per_m);
    json_key(j, "film_table");
    if (m->has_film) {
        json_begin_object(j);
        json_kv_string(j, "origin", td_film_origin_name(m->film_origin));
        json_kv_number(j, "table_ms", m->film.table_ms);
        json_kv_int(j, "positions", m->film.positions);
        json_kv_int(j, "unconverged", td_film_unconverged(&m->film));
        json_kv_int(j, "invalid", td_film_invalid(&m->film));
        json_kv_number(j, "increment", m->film.increment);
        json_end_object(j);
    } else {
        json_null(j);
    }
    json_kv_number(j, "build_ms", m->build_ms);
    json_kv_number(j, "run_ms", r->rec.run_ms);
}

static void print_json(const td_model *m, const td_run_result *r)
{
    td_json j;
    json_init(&j, stdout);
    json_begin_object(&j);
    json_run_fields(&j, m, r);
    json_end_object(&j);
    json_finish(&j);
}

static void print_summary(const td_model *m, const td_run_result *r, const char *preset_label)
{
    const td_params *p = &m->params;
    const td_gear *g = &m->gear;
    const td_scaling *sc = &m->scaling;
    const td_steady *s = &r->steady;
    td_iso6336 iso;
    td_iso6336_stiffness(g, p, &iso);
    printf("tribodyn run: %s model (%s)\n", td_model_name(p), preset_label);
    if (p->osc_enabled) {
        /* the [oscillator] replaces the gear pair: its lines would describe nothing that ran */
        printf("  oscillator      zeta = %g, %d stiffness harmonic%s, omega = %g (the gear pair is not used)\n",
               p->osc_zeta, p->osc_harmonics, p->osc_harmonics == 1 ? "" : "s", p->osc_omega);
    } else {
        printf("  gear pair       %d/%d teeth, m = %g mm, contact ratio %.4f, mesh %.1f Hz\n", g->teeth[0],
               g->teeth[1], p->module_mm, g->contact_ratio, g->mesh_frequency_hz);
        printf("  mesh stiffness  %s: mean %.4g N/m (ISO 6336 c_gamma_alpha %.4g N/m, ratio %.2f)\n",
               td_stiffness_model_name(p->mesh_stiffness), m->path.k_mean_n_per_m, iso.c_gamma_n_per_m,
               m->path.k_mean_n_per_m / iso.c_gamma_n_per_m);
    }
    if (p->osc_enabled)
        printf("  forcing         F_m = %g, f_a = %g, f_e = %g, %d transmission-error harmonic%s "
               "(dimensionless: x over the half clearance, t = omega_n t)\n",
               p->osc_f_m, p->osc_f_a, p->osc_f_e, p->osc_ste_count, p->osc_ste_count == 1 ? "" : "s");
    else
        printf("  scaling         m_e = %.4g kg, omega_n = %.6g rad/s, omega_e = %.4f, F_m = %.4f, F_e = %.3g\n",
               sc->m_e_kg, sc->omega_n_rad_s, sc->omega_e, sc->f_m, sc->f_e);
    printf("  steady state    last %d periods: mean x %.5f, rms %.5f, p-p %.5f (min %.4f, max %.4f)\n",
           s->steady_periods, s->mean_x, s->rms_x, s->pp_x, s->min_x, s->max_x);
    if (!r->valid)
        printf("  WARNING         not physical: %s\n", r->validity);
    if (s->period > 0)
        printf("  motion          period-%d, %s\n", s->period, td_regime_name(s->regime));
    else
        printf("  motion          no period up to %d found, %s\n", TD_MAX_PERIOD, td_regime_name(s->regime));
    char lag[16] = "T";
    if (s->settling_lag > 1)
        snprintf(lag, sizeof lag, "%d T", s->settling_lag);
    if (isfinite(s->settling_periods))
        printf("  settling        %.2f mesh periods: from then on |x(t) - x(t - %s)| < %g b to the end\n",
               s->settling_periods, lag, TD_SETTLING_TOL);
    else
        printf("  settling        not settled: |x(t) - x(t - %s)| < %g b does not hold over the last %d periods\n",
               lag, TD_SETTLING_TOL, TD_SETTLING_HOLD_PERIODS > 2 * s->settling_lag ? TD_SETTLING_HOLD_PERIODS
                                                                                 : 2 * s->settling_lag);
    if (isfinite(s->first_peak_x))
        printf("  first overshoot x = %.4f at %.3f mesh periods (the first maximum of x)\n", s->first_peak_x,
               s->first_peak_periods);
    else
        printf("  first overshoot none: x never turns down\n");
    printf("  integration     %d mesh periods, %ld steps (%ld rejected), %ld contact events, %.1f ms\n",
           r->rec.poincare - 1, r->rec.stats.steps, r->rec.stats.error_fails,
           r->rec.stats.contact_events, r->rec.run_ms);
    if (m->has_film) {
        printf("  oil film        table of %d positions %s", m->film.positions,
               m->film_origin == TD_FILM_BUILT ? "built" : "read from the cache");
        if (m->film_origin == TD_FILM_BUILT)
            printf(" in %.0f ms", m->film.table_ms);
        else
            printf(" (%s; built in %.0f ms)", td_film_origin_name(m->film_origin), m->film.table_ms);
        printf("; combined mean stiffness %.4g N/m (%.2f %% of k_g)\n", m->cycle.k_mean * sc->k_ref_n_per_m,
               100.0 * m->cycle.k_mean * sc->k_ref_n_per_m / m->path.k_mean_n_per_m);
        int bad = td_film_unconverged(&m->film), invalid = td_film_invalid(&m->film);
        if (bad)
            printf("  warning         %d film positions did not converge (see tribodyn film)\n", bad);
        if (invalid)
            printf("  warning         %d film positions have a non-positive film term, left out there\n", invalid);
    }
}

/* The five models side by side. */
static void print_comparison(const td_model *m, const td_run_result *r, int count, const char *label)
{
    printf("tribodyn run --model all (%s)\n", label);
    printf("  %-13s %6s %8s %8s %7s %9s %9s %9s %9s %-13s %8s\n", "model", "period", "settled", "1st peak",
           "at", "mean x", "rms x", "p-p x", "min x", "regime", "run ms");
    for (int i = 0; i < count; i++) {
        const td_steady *s = &r[i].steady;
        char period[16], settled[16], peak[16], at[16];
        if (s->period > 0)
            snprintf(period, sizeof period, "%d", s->period);
        else
            snprintf(period, sizeof period, "none");
        if (isfinite(s->settling_periods))
            snprintf(settled, sizeof settled, "%.2f", s->settling_periods);
        else
            snprintf(settled, sizeof settled, "no");
        if (isfinite(s->first_peak_x)) {
            snprintf(peak, sizeof peak, "%.4f", s->first_peak_x);
            snprintf(at, sizeof at, "%.3f", s->first_peak_periods);
        } else {
            snprintf(peak, sizeof peak, "none");
            snprintf(at, sizeof at, "-");
        }
        printf("  %-13s %6s %8s %8s %7s %9.5f %9.5f %9.5f %9.5f %-13s %8.1f\n", td_model_name(&m[i].params), period,
               settled, peak, at, s->mean_x, s->rms_x, s->pp_x, s->min_x, td_regime_name(s->regime), r[i].rec.run_ms);
    }
    for (int i = 0; i < count; i++)
        if (!r[i].valid)
            printf("  WARNING %s: not physical: %s\n", td_model_name(&m[i].params), r[i].validity);
    printf("  (settled: mesh periods from rest after which |x(t) - x(t - pT)| < %g b to the end, p the period;\n"
           "   1st peak: the first maximum of x and its time in mesh periods; last %d of %d periods analysed)\n",
           TD_SETTLING_TOL, r[0].steady.steady_periods, r[0].rec.poincare - 1);
}

int cmd_run(int argc, char **argv)
{
    td_cli cli = {.command = "run"};
    const char *model = NULL, *csv = NULL;
    const char *switches[3] = {NULL, NULL, NULL};
    static const char *const switch_opts[3] = {"film-stiffness", "normal-damping", "tangential-damping"};
    static const char *const switch_keys[3] = {"film_stiffness", "normal_damping", "tangential_damping"};
    const char *periods = NULL;
    const cli_option opts[] = {{"model", &model, NULL, CLI_VALUE},
                               {"csv", &csv, NULL, CLI_OUTPUT},
                               {"periods", &periods, NULL, CLI_VALUE},
                               {switch_opts[0], &switches[0], NULL, CLI_VALUE},
                               {switch_opts[1], &switches[1], NULL, CLI_VALUE},
                               {switch_opts[2], &switches[2], NULL, CLI_VALUE},
                               {0}};
    if (cli_parse(&cli, argc, argv, opts) != TD_EXIT_OK)
        return TD_EXIT_USAGE;
    if (cli.help) {
        usage();
        return TD_EXIT_OK;
    }
    td_params p;
    char label[PATH_MAX + 64];
    int rc = cli_load_params(&cli, &p, label, sizeof label);
    if (rc != TD_EXIT_OK)
        return rc;
    td_error err;
    td_error_clear(&err);
    if (model && strcmp(model, "all") != 0 && td_model_select(&p, model, &err) != TD_OK) {
        cli_error(&cli, "--model %s: %s (or all, the five side by side)", model, err.msg);
        return TD_EXIT_USAGE;
    }
    for (int s = 0; s < 3; s++)
        if (switches[s] && set_switch(&cli, switch_opts[s], switch_keys[s], switches[s], &p) != 0)
            return TD_EXIT_USAGE;
    if (model && strcmp(model, "all") == 0 && (switches[0] || switches[1] || switches[2] || csv)) {
        cli_error(&cli, "--model all runs the five models; it cannot be combined with a switch option or --csv");
        return TD_EXIT_USAGE;
    }
    if (p.osc_enabled && (model || switches[0] || switches[1] || switches[2])) {
        cli_error(&cli, "--%s: the preset has [oscillator] enabled = on, one dimensionless model without an oil "
                        "film; --model and the film switches choose between the gear pair's models (set "
                        "oscillator.enabled=off for those)",
                  model ? "model" : switch_opts[switches[0] ? 0 : (switches[1] ? 1 : 2)]);
        return TD_EXIT_USAGE;
    }
    if (periods) {
        int n;
        if (!cli_parse_int(&cli, "--periods", periods, 1, 1000000, &n))
            return TD_EXIT_USAGE;
        p.periods = n;
        if (p.steady_periods > n)
            p.steady_periods = n;
    }

    /* the dynamics refuses a record that cannot be held; asked here too, before a film table is built */
    if (td_dynamics_check_memory(p.periods, p.samples_per_period, "solver.periods or --periods",
                                 "solver.samples_per_period", &err) != TD_OK) {
        cli_error(&cli, "%s", err.msg);
        return TD_EXIT_FAIL;
    }
    cli_progress_state ps = {0};
    td_progress progress = {cli_progress, &ps};
    const bool all = model && strcmp(model, "all") == 0;
    /* --model all shares one table between four models: keep it in memory */
    td_film_cache *cache = cli_film_cache(&cli, all ? 1 : 0, &p);
    if (!cache)
        return TD_EXIT_FAIL;
    const int count = all ? 5 : 1;
    static const char *const names[5] = {"conventional", "stiffness", "normal", "tangential", "enhanced"};
    td_model m[5];
    td_run_result r[5];
    int built = 0, ran = 0;
    rc = TD_EXIT_OK;
    for (int k = 0; k < count && rc == TD_EXIT_OK; k++) {
        td_params pk = p;
        if (all)
            td_model_select(&pk, names[k], NULL);
        if (td_model_build(&m[k], &pk, cache, &progress, &err) != TD_OK) {
            cli_progress_done(&ps);
            cli_error(&cli, "%s", err.msg);
            rc = TD_EXIT_FAIL;
            break;
        }
        built++;
        if (m[k].film_note[0])
            cli_error(&cli, "note: %s", m[k].film_note);
        if (td_model_run(&m[k], &r[k], &progress, &err) != TD_OK) {
            cli_progress_done(&ps);
            cli_error(&cli, "%s", err.msg);
            rc = TD_EXIT_FAIL;
            break;
        }
        ran++;
    }
    cli_progress_done(&ps);
    if (rc == TD_EXIT_OK && csv && !all && write_csv(csv, &m[0], &r[0], label, &err) != TD_OK) {
        cli_error(&cli, "%s", err.msg);
        rc = TD_EXIT_FAIL;
    }
    if (rc == TD_EXIT_OK) {
        if (cli.json && all) {
            td_json j;
            json_init(&j, stdout);
            json_begin_object(&j);
            json_key(&j, "models");
            json_begin_array(&j);
            for (int k = 0; k < count; k++) {
                json_begin_object(&j);
                json_run_fields(&j, &m[k], &r[k]);
                json_end_object(&j);
            }
            json_end_array(&j);
            json_end_object(&j);
            json_finish(&j);
        } else if (cli.json) {
            print_json(&m[0], &r[0]);
        } else if (all) {
            print_comparison(m, r, count, label);
        } else {
            print_summary(&m[0], &r[0], label);
        }
    }
    for (int k = 0; k < ran; k++)
        td_run_result_free(&r[k]);
    for (int k = 0; k < built; k++)
        td_model_free(&m[k]);
    td_film_cache_free(cache);
    return rc;
}
