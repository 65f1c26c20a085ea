/* tribodyn sweep: frequency-response and bifurcation sweeps of one preset key
 * with continuation, up and down. */
#include <math.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "sweep_job.h"
#include "json.h"
#include "td_film_cache.h"
#include "td_sweep.h"

static void usage(void)
{
    puts("usage: tribodyn sweep --param KEY --from A --to B --steps N [options]\n"
         "\n"
         "Sets KEY to N values from A to B and integrates the dynamics at each, the state\n"
         "continued from one value to the next (up: ascending, down: descending), so that\n"
         "jumps and hysteresis show. Per value: period, mean/rms/peak-to-peak of x, impact\n"
         "regime, Poincare points, first-harmonic amplitude, dynamic factor, separation and\n"
         "back-contact fractions, and the largest Lyapunov exponent with --lyapunov.\n"
         "\n"
         "options:\n"
         "  --param KEY              a numeric preset key as section.key, e.g.\n"
         "                           operating.speed_pinion_rpm, operating.torque_pinion_nm,\n"
         "                           operating.backlash_um, operating.ste_amplitude_um,\n"
         "                           model.mesh_damping_ratio, lubricant.eta0_pa_s, oscillator.omega;\n"
         "                           or omega_e (sets the pinion speed that gives this frequency\n"
         "                           ratio, or oscillator.omega), f_m (the torque, or oscillator.f_m),\n"
         "                           f_e (the STE amplitude f_e * backlash, or oscillator.f_e)\n"
         "  --from A --to B          the range, A < B\n"
         "  --steps N                number of values, at least 2\n"
         "  --direction up|down|both the directions swept (default both: up and down side by side)\n"
         "  --continuation on|off    start each value from the previous one's end state (default on);\n"
         "                           off: every value starts from --x0, --v0 (values run in parallel)\n"
         "  --transient N            mesh periods integrated before the analysed window (default 300)\n"
         "  --sampled N              mesh periods analysed, also the Poincare points per value (default 100)\n"
         "  --samples N              samples per mesh period (default: preset [solver] samples_per_period)\n"
         "  --lyapunov               the largest Lyapunov exponent of each value (per unit omega_n t)\n"
         "  --model NAME             conventional | stiffness | normal | tangential | enhanced\n"
         "  --compare conventional   also sweep the conventional model (no oil film) at the same values\n"
         "                           with the same options, and give the film's effect per value:\n"
         "                           delta p-p in %, delta mean, delta settling, regime changed\n"
         "                           (needs a film model: --model stiffness|normal|tangential|enhanced)\n"
         "  --threads N              threads (default: all cores)\n"
         "  --x0 X --v0 V            start state of the first value (default 0, 0: rest)\n"
         "  --csv FILE               one row per direction and value (written atomically)\n"
         "  --poincare-csv FILE      the Poincare points, one row each (written atomically)\n"
         "  --json                   print one JSON object instead of the table\n"
         "  --preset FILE            preset to start from (default: the paper's Table 1)\n"
         "  --set SECTION.KEY=VALUE  override one preset key (repeatable)\n"
         "  --no-cache               neither read nor write oil-film tables on disk\n"
         "  --help                   this text\n"
         "\n"
         "x is the dynamic transmission error over the half backlash b. The integrator is\n"
         "tribodyn's Dormand-Prince 5(4) (--set solver.integrator=arkode for SUNDIALS ARKODE).");
}

static bool parse_switch(const td_cli *cli, const char *opt, const char *text, bool *out)
{
    if (strcmp(text, "on") == 0)
        *out = true;
    else if (strcmp(text, "off") == 0)
        *out = false;
    else {
        cli_error(cli, "%s %s: expected on or off", opt, text);
        return false;
    }
    return true;
}

static void json_ints(td_json *j, const char *key, const int *v, int n)
{
    json_key(j, key);
    json_begin_array(j);
    for (int i = 0; i < n; i++)
        json_int(j, v[i]);
    json_end_array(j);
}

static void json_settling(td_json *j, const char *key, const int *k, int n)
{
    json_key(j, key);
    json_begin_array(j);
    for (int i = 0; i < n; i++)
        if (k[i] >= 0)
            json_int(j, k[i]);
        else
            json_null(j);
    json_end_array(j);
}

/* The arrays of one branch, without the braces (a compared direction adds
 * the conventional branch and the differences). */
static void json_branch_fields(td_json *j, const td_sweep_result *r, const td_sweep_branch *b)
{
    json_ints(j, "period", b->period, r->n);
    json_kv_numbers(j, "mean_x", b->mean_x, r->n);
    json_kv_numbers(j, "rms_x", b->rms_x, r->n);
    json_kv_numbers(j, "pp_x", b->pp_x, r->n);
    json_kv_numbers(j, "min_x", b->min_x, r->n);
    json_kv_numbers(j, "max_x", b->max_x, r->n);
    json_key(j, "regime");
    json_begin_array(j);
    for (int i = 0; i < r->n; i++)
        json_string(j, td_regime_name(b->regime[i]));
    json_end_array(j);
    json_key(j, "poincare_x");
    json_begin_array(j);
    for (int i = 0; i < r->n; i++) {
        json_begin_array(j);
        for (int k = 0; k < r->points; k++)
            json_number(j, b->poincare_x[(size_t)i * r->points + k]);
        json_end_array(j);
    }
    json_end_array(j);
    if (r->opts.lyapunov)
        json_kv_numbers(j, "lyapunov", b->lyapunov, r->n);
    json_kv_numbers(j, "amplitude_1", b->amplitude, r->n);
    json_kv_numbers(j, "dynamic_factor", b->dynamic_factor, r->n);
    json_kv_numbers(j, "separation_fraction", b->separation_fraction, r->n);
    json_kv_numbers(j, "back_contact_fraction", b->back_contact_fraction, r->n);
    json_kv_numbers(j, "x_start", b->x_start, r->n);
    json_kv_numbers(j, "v_start", b->v_start, r->n);
    json_key(j, "steps");
    json_begin_array(j);
    for (int i = 0; i < r->n; i++)
        json_int(j, b->steps[i]);
    json_end_array(j);
    json_settling(j, "settling_periods", b->settling, r->n);
    /* per value: false when not physical or failed (its numbers then null), with the reason; "" when valid */
    json_key(j, "valid");
    json_begin_array(j);
    for (int i = 0; i < r->n; i++)
        json_bool(j, b->valid[i] > 0);
    json_end_array(j);
    json_key(j, "validity");
    json_begin_array(j);
    for (int i = 0; i < r->n; i++)
        json_string(j, b->validity[i]);
    json_end_array(j);
}

static void json_branch(td_json *j, const td_sweep_result *r, const td_sweep_branch *b, const td_sweep_branch *c,
                        const td_sweep_delta *d)
{
    json_begin_object(j);
    json_branch_fields(j, r, b);
    if (r->has_compare) {
        json_key(j, r->compare_model);
        json_begin_object(j);
        json_branch_fields(j, r, c);
        json_end_object(j);
        json_kv_numbers(j, "delta_pp_x_percent", d->pp_x_percent, r->n);
        json_kv_numbers(j, "delta_mean_x", d->mean_x, r->n);
        json_kv_numbers(j, "delta_settling_periods", d->settling_periods, r->n);
        json_key(j, "regime_changed");
        json_begin_array(j);
        for (int i = 0; i < r->n; i++)
            json_bool(j, d->regime_changed[i]);
        json_end_array(j);
    }
    json_end_object(j);
}

static void print_json(const td_sweep_result *r, const char *label)
{
    td_json j;
    json_init(&j, stdout);
    json_begin_object(&j);
    json_kv_string(&j, "param", r->param.name);
    json_kv_string(&j, "label", r->param.label);
    json_kv_string(&j, "preset", label);
    json_kv_string(&j, "model", r->model);
    json_key(&j, "compare");
    if (r->has_compare)
        json_string(&j, r->compare_model);
    else
        json_null(&j);
    json_kv_number(&j, "settling_tolerance", TD_SETTLING_TOL);
    json_kv_string(&j, "direction", td_sweep_direction_name(r->opts.direction));
    json_kv_bool(&j, "continuation", r->opts.continuation);
    json_kv_int(&j, "transient_periods", r->opts.transient_periods);
    json_kv_int(&j, "sampled_periods", r->opts.sampled_periods);
    json_kv_int(&j, "samples_per_period", r->opts.samples_per_period);
    json_kv_int(&j, "threads", r->opts.threads);
    json_kv_numbers(&j, "values", r->values, r->n);
    json_kv_numbers(&j, "omega_e", r->omega_e, r->n);
    json_kv_numbers(&j, "f_m", r->f_m, r->n);
    json_kv_numbers(&j, "f_e", r->f_e, r->n);
    if (r->has_up) {
        json_key(&j, "up");
        json_branch(&j, r, &r->up, &r->compare_up, &r->delta_up);
    }
    if (r->has_down) {
        json_key(&j, "down");
        json_branch(&j, r, &r->down, &r->compare_down, &r->delta_down);
    }
    double lo, hi;
    json_key(&j, "hysteresis");
    if (td_sweep_hysteresis(r, 0.05, &lo, &hi)) {
        json_begin_object(&j);
        json_kv_number(&j, "from", lo);
        json_kv_number(&j, "to", hi);
        json_end_object(&j);
    } else {
        json_null(&j);
    }
    json_kv_number(&j, "sweep_ms", r->sweep_ms);
    json_end_object(&j);
    json_finish(&j);
}

static void print_cell(const td_sweep_branch *b, int i, bool lyapunov)
{
    if (b->valid[i] < 0) {
        printf("  %6s %-12s %9s %9s", "failed", "-", "-", "-");
        if (lyapunov)
            printf(" %9s", "-");
        return;
    }
    char period[16];
    if (b->period[i] > 0)
        snprintf(period, sizeof period, "%d", b->period[i]);
    else
        snprintf(period, sizeof period, "none");
    printf("  %6s %-12s %9.5f %9.5f", period, td_regime_name(b->regime[i]), b->rms_x[i], b->amplitude[i]);
    if (lyapunov)
        printf(" %9.5f", b->lyapunov[i]);
}

/* One WARNING line per value that is not valid, at most 12 per direction and model. */
static void print_validity(const td_sweep_result *r)
{
    for (int k = 0; k < 4; k++) {
        const bool has = (k % 2 == 0 ? r->has_up : r->has_down) && (k < 2 || r->has_compare);
        const td_sweep_branch *b = k == 0 ? &r->up : k == 1 ? &r->down : k == 2 ? &r->compare_up : &r->compare_down;
        if (!has)
            continue;
        int bad = 0;
        for (int i = 0; i < r->n; i++) {
            if (b->valid[i] > 0)
                continue;
            if (bad++ < 12)
                printf("  WARNING %s%s, %s = %.8g: %s%s\n", k % 2 == 0 ? "up" : "down",
                       k < 2 ? "" : " (conventional)", r->param.name, r->values[i],
                       b->valid[i] < 0 ? "" : "not physical: ", b->validity[i]);
        }
        if (bad > 12)
            printf("  WARNING and %d more values of this direction are not valid (see valid and validity in --json, "
                   "--csv)\n",
                   bad - 12);
    }
}

static void print_table(const td_sweep_result *r, const char *label)
{
    printf("tribodyn sweep: %s from %.8g to %.8g, %d values, %s (%s model, %s)\n", r->param.label, r->values[0],
           r->values[r->n - 1], r->n, td_sweep_direction_name(r->opts.direction), r->model, label);
    printf("  %d transient + %d sampled mesh periods per value, continuation %s, %d threads, %.2f s\n",
           r->opts.transient_periods, r->opts.sampled_periods, r->opts.continuation ? "on" : "off",
           r->opts.threads, r->sweep_ms / 1e3);
    printf("  %12s %9s", "value", "omega_e");
    for (int d = 0; d < 2; d++)
        if (d == 0 ? r->has_up : r->has_down) {
            printf("  %-6s %-12s %9s %9s", d == 0 ? "up" : "down", "regime", "rms x", "ampl 1");
            if (r->opts.lyapunov)
                printf(" %9s", "lyapunov");
        }
    printf("\n");
    for (int i = 0; i < r->n; i++) {
        printf("  %12.6g %9.5f", r->values[i], r->omega_e[i]);
        if (r->has_up)
            print_cell(&r->up, i, r->opts.lyapunov);
        if (r->has_down)
            print_cell(&r->down, i, r->opts.lyapunov);
        printf("\n");
    }
    printf("  (period: of the Poincare sequence, none = not periodic up to %d; ampl 1: first harmonic of x at the "
           "mesh frequency%s)\n",
           TD_MAX_PERIOD, r->opts.lyapunov ? "; lyapunov: largest exponent per unit omega_n t" : "");
    double lo, hi;
    if (r->has_up && r->has_down && !r->opts.continuation)
        printf("  continuation off: every value starts from (x0, v0), so the down sweep is the up sweep\n");
    else if (td_sweep_hysteresis(r, 0.05, &lo, &hi))
        printf("  hysteresis: up and down differ (first-harmonic amplitude > 5 %%) from %.8g to %.8g\n", lo, hi);
    else if (r->has_up && r->has_down)
        printf("  no hysteresis: up and down agree within 5 %%\n");
    print_validity(r);
}

static void period_text(int period, char *buf, size_t size)
{
    if (period > 0)
        snprintf(buf, size, "%d", period);
    else
        snprintf(buf, size, "none");
}

static void settling_text(int k, char *buf, size_t size)
{
    if (k >= 0)
        snprintf(buf, size, "%d", k);
    else
        snprintf(buf, size, "no");
}

/* A compared sweep: per direction, the model, the conventional model and the film's effect side by side. */
static void print_compare_table(const td_sweep_result *r, const char *label)
{
    printf("tribodyn sweep: %s from %.8g to %.8g, %d values, %s (%s model against %s, %s)\n", r->param.label,
           r->values[0], r->values[r->n - 1], r->n, td_sweep_direction_name(r->opts.direction), r->model,
           r->compare_model, label);
    printf("  %d transient + %d sampled mesh periods per value and model, continuation %s, %d threads, %.2f s\n",
           r->opts.transient_periods, r->opts.sampled_periods, r->opts.continuation ? "on" : "off", r->opts.threads,
           r->sweep_ms / 1e3);
    for (int d = 0; d < 2; d++) {
        if (d == 0 ? !r->has_up : !r->has_down)
            continue;
        const td_sweep_branch *b = d == 0 ? &r->up : &r->down, *c = d == 0 ? &r->compare_up : &r->compare_down;
        const td_sweep_delta *dl = d == 0 ? &r->delta_up : &r->delta_down;
        printf("  %-22s %-37s %-37s %s\n", d == 0 ? "up sweep" : "down sweep", r->model,
               r->compare_model, "film effect");
        printf("  %12s %9s %6s %-12s %9s %7s %6s %-12s %9s %7s %9s %10s %7s %s\n", "value", "omega_e", "period",
               "regime", "p-p x", "settled", "period", "regime", "p-p x", "settled", "d p-p %", "d mean x",
               "d settl", "changed");
        for (int i = 0; i < r->n; i++) {
            char pm[16], pc[16], sm[16], sc[16], ds[16];
            period_text(b->period[i], pm, sizeof pm);
            period_text(c->period[i], pc, sizeof pc);
            settling_text(b->settling[i], sm, sizeof sm);
            settling_text(c->settling[i], sc, sizeof sc);
            if (isfinite(dl->settling_periods[i]))
                snprintf(ds, sizeof ds, "%+.0f", dl->settling_periods[i]);
            else
                snprintf(ds, sizeof ds, "-");
            printf("  %12.6g %9.5f %6s %-12s %9.5f %7s %6s %-12s %9.5f %7s %+9.3f %+10.5f %7s %s\n", r->values[i],
                   r->omega_e[i], pm, td_regime_name(b->regime[i]), b->pp_x[i], sm, pc, td_regime_name(c->regime[i]),
                   c->pp_x[i], sc, dl->pp_x_percent[i], dl->mean_x[i], ds, dl->regime_changed[i] ? "yes" : "");
        }
    }
    printf("  (d p-p %%: 100 (p-p / p-p %s - 1); d mean x: the difference of the means; settled: mesh periods from\n"
           "   the value's start state (with continuation the previous value's end state) until |x_k - x_{k-p}| <\n"
           "   %g at every later Poincare point, p the period, no = not settled; changed: the period or the impact\n"
           "   regime differ)\n",
           r->compare_model, TD_SETTLING_TOL);
    for (int d = 0; d < 2; d++) {
        if (d == 0 ? !r->has_up : !r->has_down)
            continue;
        const td_sweep_delta *dl = d == 0 ? &r->delta_up : &r->delta_down;
        int changed = 0;
        for (int i = 0; i < r->n; i++)
            changed += dl->regime_changed[i];
        if (!changed) {
            printf("  %s: no regime change\n", d == 0 ? "up" : "down");
            continue;
        }
        printf("  %s: the regime changes at %d value%s:", d == 0 ? "up" : "down", changed, changed == 1 ? "" : "s");
        for (int i = 0, shown = 0; i < r->n; i++)
            if (dl->regime_changed[i] && shown++ < 12)
                printf(" %.6g", r->values[i]);
        printf("%s\n", changed > 12 ? " ..." : "");
    }
    print_validity(r);
}

int cmd_sweep(int argc, char **argv)
{
    return sweep_command(argc, argv, NULL);
}

bool sweep_run_texts_parse(const td_cli *cli, const sweep_run_texts *t, td_sweep_opts *o)
{
    return (!t->transient || cli_parse_int(cli, "--transient", t->transient, 0, 1000000, &o->transient_periods)) &&
           (!t->sampled || cli_parse_int(cli, "--sampled", t->sampled, 1, 1000000, &o->sampled_periods)) &&
           (!t->samples || cli_parse_int(cli, "--samples", t->samples, 16, 4096, &o->samples_per_period)) &&
           (!t->threads || cli_parse_int(cli, "--threads", t->threads, 1, 1024, &o->threads)) &&
           (!t->x0 || cli_parse_number(cli, "--x0", t->x0, &o->x0)) &&
           (!t->v0 || cli_parse_number(cli, "--v0", t->v0, &o->v0));
}

int sweep_command(int argc, char **argv, sweep_runner *runner)
{
    td_cli cli = {.command = "sweep"};
    const char *param = NULL, *from_s = NULL, *to_s = NULL, *steps_s = NULL, *csv = NULL, *pcsv = NULL,
               *model = NULL, *compare = NULL;
    td_sweep_opts o;
    td_sweep_opts_default(&o);
    const char *direction = NULL, *continuation = NULL, *transient = NULL, *sampled = NULL, *samples = NULL,
               *threads = NULL, *x0 = NULL, *v0 = NULL;
    const cli_option opts[] = {{"param", &param, NULL, CLI_VALUE},
                               {"from", &from_s, NULL, CLI_VALUE},
                               {"to", &to_s, NULL, CLI_VALUE},
                               {"steps", &steps_s, NULL, CLI_VALUE},
                               {"direction", &direction, NULL, CLI_VALUE},
                               {"continuation", &continuation, NULL, CLI_VALUE},
                               {"transient", &transient, NULL, CLI_VALUE},
                               {"sampled", &sampled, NULL, CLI_VALUE},
                               {"samples", &samples, NULL, CLI_VALUE},
                               {"threads", &threads, NULL, CLI_VALUE},
                               {"x0", &x0, NULL, CLI_VALUE},
                               {"v0", &v0, NULL, CLI_VALUE},
                               {"csv", &csv, NULL, CLI_OUTPUT},
                               {"poincare-csv", &pcsv, NULL, CLI_OUTPUT},
                               {"model", &model, NULL, CLI_VALUE},
                               {"compare", &compare, NULL, CLI_VALUE},
                               {"lyapunov", NULL, &o.lyapunov, CLI_VALUE},
                               {0}};
    if (cli_parse(&cli, argc, argv, opts) != TD_EXIT_OK)
        return TD_EXIT_USAGE;
    if (cli.help) {
        if (!runner || !runner->quiet)
            usage();
        return TD_EXIT_OK;
    }
    td_error perr;
    if (direction && td_sweep_direction_parse(direction, &o.direction, &perr) != TD_OK) {
        cli_error(&cli, "--%s", perr.msg);
        return TD_EXIT_USAGE;
    }
    if (compare && td_sweep_compare_parse(compare, &o.compare, &perr) != TD_OK) {
        cli_error(&cli, "--compare %s", perr.msg);
        return TD_EXIT_USAGE;
    }
    const sweep_run_texts run_texts = {transient, sampled, samples, threads, x0, v0};
    if ((continuation && !parse_switch(&cli, "--continuation", continuation, &o.continuation)) ||
        !sweep_run_texts_parse(&cli, &run_texts, &o))
        return TD_EXIT_USAGE;
    if (!param || !from_s || !to_s || !steps_s) {
        cli_error(&cli, "needs --param KEY --from A --to B --steps N (see tribodyn sweep --help)");
        return TD_EXIT_USAGE;
    }
    double from, to;
    int steps;
    if (!cli_parse_number(&cli, "--from", from_s, &from) || !cli_parse_number(&cli, "--to", to_s, &to))
        return TD_EXIT_USAGE;
    if (!cli_parse_int(&cli, "--steps", steps_s, 2, 100000, &steps))
        return TD_EXIT_USAGE;
    if (!(from < to)) {
        cli_error(&cli, "--from %s --to %s: --from must be below --to (the values run upwards; --direction down "
                        "sweeps them downwards)",
                  from_s, to_s);
        return TD_EXIT_USAGE;
    }
    td_params p;
    char label[PATH_MAX + 64];
    int rc = cli_load_params(&cli, &p, label, sizeof label);
    if (rc != TD_EXIT_OK)
        return rc;
    td_error err;
    td_error_clear(&err);
    if (model && td_model_select(&p, model, &err) != TD_OK) {
        cli_error(&cli, "--model %s: %s", model, err.msg);
        return TD_EXIT_USAGE;
    }
    if (compare && p.osc_enabled) {
        cli_error(&cli, "--compare %s: with [oscillator] enabled there are no oil-film terms to compare", compare);
        return TD_EXIT_USAGE;
    }
    if (compare && !p.film_stiffness && !p.normal_damping && !p.tangential_damping) {
        cli_error(&cli,
                  "--compare %s: the model swept is the conventional one already%s; choose a film model with "
                  "--model stiffness, normal, tangential or enhanced",
                  compare, model ? "" : " (the preset's [model] switches are off)");
        return TD_EXIT_USAGE;
    }
    cli_progress_state ps = {0};
    td_progress progress = {cli_progress, &ps};
    td_film_cache *cache = cli_film_cache(&cli, 0, &p);
    if (!cache)
        return TD_EXIT_FAIL;
    td_sweep_result r;
    td_status st = runner ? runner->run(runner, &p, param, from, to, steps, &o, cache, &r, &progress, &err)
                          : td_sweep_run(&p, param, from, to, steps, &o, cache, &r, &progress, &err);
    cli_progress_done(&ps);
    td_film_cache_free(cache);
    if (st != TD_OK) {
        if (!runner || !runner->reported)
            cli_error(&cli, "%s", err.msg);
        return runner && runner->exit_status ? runner->exit_status : TD_EXIT_FAIL;
    }
    /* another rank's share of a distributed sweep: rank 0 writes the whole */
    if (runner && runner->quiet) {
        td_sweep_free(&r);
        return TD_EXIT_OK;
    }
    rc = TD_EXIT_OK;
    if (csv && td_sweep_write_csv(csv, &r, label, &err) != TD_OK) {
        cli_error(&cli, "%s", err.msg);
        rc = TD_EXIT_FAIL;
    }
    if (rc == TD_EXIT_OK && pcsv && td_sweep_write_poincare_csv(pcsv, &r, label, &err) != TD_OK) {
        cli_error(&cli, "%s", err.msg);
        rc = TD_EXIT_FAIL;
    }
    if (rc == TD_EXIT_OK) {
        if (cli.json)
            print_json(&r, label);
        else if (r.has_compare)
            print_compare_table(&r, label);
        else
            print_table(&r, label);
    }
    /* values whose computation failed: the outputs hold them, flagged, and the sweep fails */
    int failed = td_sweep_failed(&r);
    if (failed && rc == TD_EXIT_OK) {
        const td_sweep_branch *bs[4] = {&r.up, &r.down, &r.compare_up, &r.compare_down};
        for (int k = 0, shown = 0; k < 4; k++) {
            if (!(k % 2 == 0 ? r.has_up : r.has_down) || (k >= 2 && !r.has_compare))
                continue;
            for (int i = 0; i < r.n; i++)
                if (bs[k]->valid[i] < 0 && shown++ < 12)
                    cli_error(&cli, "warning: %s sweep%s, %s = %.10g: %s", k % 2 == 0 ? "up" : "down",
                              k < 2 ? "" : " (conventional)", r.param.name, r.values[i], bs[k]->validity[i]);
        }
        cli_error(&cli, "%d of the values swept failed (valid false, their numbers null in --json and empty in "
                        "--csv); the others are complete",
                  failed);
        rc = TD_EXIT_FAIL;
    }
    td_sweep_free(&r);
    return rc;
}
