/* A sweep's results as CSV: the summary per value (with the comparison's
 * columns) and the Poincare points. */
#include <math.h>
#include <stdio.h>

#include "td_atomic.h"
#include "td_sweep.h"

static void csv_header(FILE *f, const td_sweep_result *r, const char *what, const char *title)
{
    fprintf(f, "# tribodyn %s sweep %s%s%s\n", TD_VERSION, what, title ? ": " : "", title ? title : "");
    fprintf(f, "# param=%s\n# model=%s\n# direction=%s\n# continuation=%s\n", r->param.name, r->model,
            td_sweep_direction_name(r->opts.direction), r->opts.continuation ? "on" : "off");
    fprintf(f, "# transient_periods=%d\n# sampled_periods=%d\n# samples_per_period=%d\n", r->opts.transient_periods,
            r->opts.sampled_periods, r->opts.samples_per_period);
    if (r->has_compare)
        fprintf(f, "# compare=%s\n", r->compare_model);
}

static void put(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, ",%.10g", v);
    else
        fputs(",", f);
}

/* valid (1, 0 not physical, -1 failed) and the reason, quoted (it holds commas) */
static void put_validity(FILE *f, const td_sweep_branch *b, int i)
{
    fprintf(f, ",%d,\"", b->valid[i]);
    for (const char *c = b->validity[i]; *c; c++) {
        if (*c == '"')
            fputc('"', f);
        fputc(*c, f);
    }
    fputc('"', f);
}

static void put_settling(FILE *f, int k)
{
    if (k >= 0)
        fprintf(f, ",%d", k);
    else
        fputs(",", f);
}

td_status td_sweep_write_csv(const char *path, const td_sweep_result *r, const char *title, td_error *err)
{
    td_atomic_file af;
    td_status st = td_atomic_open(&af, path, err);
    if (st != TD_OK)
        return st;
    FILE *f = af.f;
    csv_header(f, r, "summary", title);
    fprintf(f, "# columns: x = DTE / b; amplitude_1 = first harmonic of x at the mesh frequency; lyapunov per unit "
               "dimensionless time (empty unless asked); settling_periods: mesh periods from the value's start "
               "state until |x_k - x_{k-p}| < %g at every later Poincare point (empty: not settled); valid: 1, 0 "
               "computed but not physical, -1 the computation failed (its numbers empty), validity the reason\n",
            TD_SETTLING_TOL);
    const char *m = r->model;
    if (r->has_compare)
        fprintf(f, "# columns of the comparison: <quantity>_%s of the %s model swept at the same values; "
                   "delta_pp_x_percent_%s = 100 (pp_x / pp_x_%s - 1), delta_mean_x_%s and "
                   "delta_settling_periods_%s the %s model minus the %s, regime_changed_%s 1 where the period or "
                   "the regime differ\n",
                r->compare_model, r->compare_model, m, r->compare_model, m, m, m, r->compare_model, m);
    fprintf(f, "direction,index,value,omega_e,f_m,f_e,period,regime,mean_x,rms_x,pp_x,min_x,max_x,amplitude_1,"
               "dynamic_factor,separation_fraction,back_contact_fraction,lyapunov,x_start,v_start,steps,"
               "settling_periods");
    if (r->has_compare) {
        static const char *const cq[] = {"period", "regime", "mean_x", "rms_x", "pp_x", "min_x", "max_x",
                                         "amplitude_1", "settling_periods"};
        for (size_t k = 0; k < sizeof cq / sizeof cq[0]; k++)
            fprintf(f, ",%s_%s", cq[k], r->compare_model);
        fprintf(f, ",delta_pp_x_percent_%s,delta_mean_x_%s,delta_settling_periods_%s,regime_changed_%s", m, m, m, m);
    }
    fprintf(f, ",valid,validity");
    if (r->has_compare)
        fprintf(f, ",valid_%s,validity_%s", r->compare_model, r->compare_model);
    fputc('\n', f);
    for (int d = 0; d < 2; d++) {
        const td_sweep_branch *b = d == 0 ? &r->up : &r->down;
        const td_sweep_branch *c = d == 0 ? &r->compare_up : &r->compare_down;
        const td_sweep_delta *dl = d == 0 ? &r->delta_up : &r->delta_down;
        if (d == 0 ? !r->has_up : !r->has_down)
            continue;
        for (int q = 0; q < r->n; q++) {
            int i = d == 0 ? q : r->n - 1 - q; /* in the order swept */
            fprintf(f, "%s,%d,%.12g", d == 0 ? "up" : "down", i, r->values[i]);
            put(f, r->omega_e[i]);
            put(f, r->f_m[i]);
            put(f, r->f_e[i]);
            fprintf(f, ",%d,%s", b->period[i], td_regime_name(b->regime[i]));
            put(f, b->mean_x[i]);
            put(f, b->rms_x[i]);
            put(f, b->pp_x[i]);
            put(f, b->min_x[i]);
            put(f, b->max_x[i]);
            put(f, b->amplitude[i]);
            put(f, b->dynamic_factor[i]);
            put(f, b->separation_fraction[i]);
            put(f, b->back_contact_fraction[i]);
            put(f, b->lyapunov[i]);
            put(f, b->x_start[i]);
            put(f, b->v_start[i]);
            fprintf(f, ",%ld", b->steps[i]);
            put_settling(f, b->settling[i]);
            if (r->has_compare) {
                fprintf(f, ",%d,%s", c->period[i], td_regime_name(c->regime[i]));
                put(f, c->mean_x[i]);
                put(f, c->rms_x[i]);
                put(f, c->pp_x[i]);
                put(f, c->min_x[i]);
                put(f, c->max_x[i]);
                put(f, c->amplitude[i]);
                put_settling(f, c->settling[i]);
                put(f, dl->pp_x_percent[i]);
                put(f, dl->mean_x[i]);
                put(f, dl->settling_periods[i]);
                fprintf(f, ",%d", dl->regime_changed[i] ? 1 : 0);
            }
            put_validity(f, b, i);
            if (r->has_compare)
                put_validity(f, c, i);
            fputc('\n', f);
        }
    }
    return td_atomic_commit(&af, err);
}

td_status td_sweep_write_poincare_csv(const char *path, const td_sweep_result *r, const char *title,
                                      td_error *err)
{
    td_atomic_file af;
    td_status st = td_atomic_open(&af, path, err);
    if (st != TD_OK)
        return st;
    FILE *f = af.f;
    csv_header(f, r, "Poincare points", title);
    fprintf(f, "# columns: the state at each of the sampled mesh periods' ends, x = DTE / b, v = dx/dt\n");
    fprintf(f, "direction,index,value,point,x,v\n");
    for (int d = 0; d < 2; d++) {
        const td_sweep_branch *b = d == 0 ? &r->up : &r->down;
        if (d == 0 ? !r->has_up : !r->has_down)
            continue;
        for (int q = 0; q < r->n; q++) {
            int i = d == 0 ? q : r->n - 1 - q;
            for (int j = 0; j < r->points; j++) {
                size_t k = (size_t)i * r->points + j;
                fprintf(f, "%s,%d,%.12g,%d,%.10g,%.10g\n", d == 0 ? "up" : "down", i, r->values[i], j,
                        b->poincare_x[k], b->poincare_v[k]);
            }
        }
    }
    return td_atomic_commit(&af, err);
}
