#include "td_sweep.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "td_lyapunov.h"
#include "td_spectrum.h"
#include "td_sweep_internal.h"



void td_sweep_opts_default(td_sweep_opts *o)
{
    memset(o, 0, sizeof *o);
    o->direction = TD_SWEEP_BOTH;
    o->continuation = true;
    o->transient_periods = 300;
    o->sampled_periods = 100;
}

const char *td_sweep_direction_name(td_sweep_direction d)
{
    switch (d) {
    case TD_SWEEP_UP: return "up";
    case TD_SWEEP_DOWN: return "down";
    case TD_SWEEP_BOTH: return "both";
    }
    return "unknown";
}

td_status td_sweep_direction_parse(const char *text, td_sweep_direction *d, td_error *err)
{
    if (strcmp(text, "up") == 0)
        *d = TD_SWEEP_UP;
    else if (strcmp(text, "down") == 0)
        *d = TD_SWEEP_DOWN;
    else if (strcmp(text, "both") == 0)
        *d = TD_SWEEP_BOTH;
    else
        return td_fail(err, TD_ERR_INVALID, "direction '%s': expected up, down or both", text);
    return TD_OK;
}

/* ---- one value ---- */

/* The Poincare settling of a value: over the transient's points and the
 * sampled window's (which starts where the transient ends), the lag the
 * sampled window's period. */
static td_status value_settling(const td_record *trans, const td_record *rec, int period, int *out, td_error *err)
{
    const int lag = period > 0 ? period : 1;
    if (!trans) {
        *out = td_settling_poincare(rec->px, rec->poincare, lag, TD_SETTLING_TOL);
        return TD_OK;
    }
    const int nt = trans->poincare, n = nt + rec->poincare - 1;
    double *seq = malloc((size_t)n * sizeof *seq);
    if (!seq)
        return td_fail(err, TD_ERR_NOMEM, "out of memory for %d Poincare points", n);
    memcpy(seq, trans->px, (size_t)nt * sizeof *seq);
    memcpy(seq + nt, rec->px + 1, (size_t)(rec->poincare - 1) * sizeof *seq);
    *out = td_settling_poincare(seq, n, lag, TD_SETTLING_TOL);
    free(seq);
    return TD_OK;
}

static td_status run_point(const td_model *m, const td_sweep_opts *o, double *x, double *v, td_sweep_branch *b,
                           int i, int points, shared_progress *sh, td_error *err)
{
    const td_params *p = &m->params;
    td_run_opts ro;
    memset(&ro, 0, sizeof ro);
    ro.rtol = p->rtol;
    ro.atol = p->atol;
    ro.integrator = sweep_integrator(p);
    ro.x0 = *x;
    ro.v0 = *v;
    b->x_start[i] = *x;
    b->v_start[i] = *v;
    const double T = 2.0 * M_PI / m->scaling.omega_e;
    td_record trans, rec;
    bool has_trans = false;
    td_status st;
    long steps = 0;
    run_progress rp = {sh, 0};
    td_progress pr = {sweep_on_run_progress, &rp};
    if (o->transient_periods > 0) {
        ro.periods = o->transient_periods;
        ro.samples_per_period = 0;
        rp.units = ro.periods;
        if ((st = td_dynamics_run(&m->cycle, &m->scaling, &ro, &trans, &pr, err)) != TD_OK)
            return st;
        /* kept until the settling is known: its Poincare points are the transient's part */
        has_trans = true;
        ro.x0 = trans.x_end;
        ro.v0 = trans.v_end;
        steps += trans.stats.steps;
        sweep_add_done(sh, rp.units);
    }
    const double xt = ro.x0, vt = ro.v0;
    ro.t0 = o->transient_periods * T;
    ro.periods = o->sampled_periods;
    ro.samples_per_period = o->samples_per_period;
    rp.units = ro.periods;
    if ((st = td_dynamics_run(&m->cycle, &m->scaling, &ro, &rec, &pr, err)) != TD_OK) {
        if (has_trans)
            td_record_free(&trans);
        return st;
    }
    sweep_add_done(sh, rp.units);
    steps += rec.stats.steps;
    td_steady s;
    td_mesh_force mf;
    if ((st = td_analyse(&rec, o->sampled_periods, &s, err)) != TD_OK ||
        (st = td_mesh_force_compute(&m->cycle, &m->scaling, &rec, o->sampled_periods, false, &mf, err)) != TD_OK ||
        (st = value_settling(has_trans ? &trans : NULL, &rec, s.period, &b->settling[i], err)) != TD_OK) {
        if (has_trans)
            td_record_free(&trans);
        td_record_free(&rec);
        return st;
    }
    if (has_trans)
        td_record_free(&trans);
    b->period[i] = s.period;
    b->regime[i] = s.regime;
    b->mean_x[i] = s.mean_x;
    b->rms_x[i] = s.rms_x;
    b->pp_x[i] = s.pp_x;
    b->min_x[i] = s.min_x;
    b->max_x[i] = s.max_x;
    td_harmonic(rec.x, o->samples_per_period, o->sampled_periods, 1.0, &b->amplitude[i], NULL);
    b->dynamic_factor[i] = mf.dynamic_factor;
    b->separation_fraction[i] = mf.separation_fraction;
    b->back_contact_fraction[i] = mf.back_contact_fraction;
    for (int j = 0; j < points; j++) {
        b->poincare_x[(size_t)i * points + j] = rec.px[1 + j];
        b->poincare_v[(size_t)i * points + j] = rec.pv[1 + j];
    }
    *x = rec.x_end;
    *v = rec.v_end;
    td_record_free(&rec);
    b->lyapunov[i] = NAN;
    if (o->lyapunov) {
        td_lyapunov_opts lo;
        td_lyapunov_opts_default(&lo, p);
        lo.x0 = xt;
        lo.v0 = vt;
        lo.t0 = o->transient_periods * T;
        lo.periods = o->sampled_periods;
        lo.skip_periods = o->sampled_periods / 10;
        lo.exponents = 1;
        rp.units = lo.periods + lo.skip_periods;
        td_lyapunov_result lr;
        if ((st = td_lyapunov(&m->cycle, &m->scaling, &lo, &lr, &pr, err)) != TD_OK)
            return st;
        b->lyapunov[i] = lr.lambda[0];
        steps += lr.stats.steps;
        td_lyapunov_result_free(&lr);
        sweep_add_done(sh, rp.units);
    }
    b->steps[i] = steps;
    b->valid[i] = td_model_validity(m, b->min_x[i], b->max_x[i], b->validity[i], TD_VALIDITY_MAX) ? 1 : 0;
    return TD_OK;
}

/* A value whose computation failed: no numbers, the reason kept. */
static void mark_failed(td_sweep_branch *b, int i, int points, const char *why)
{
    double *f[] = {b->mean_x, b->rms_x, b->pp_x, b->min_x, b->max_x, b->amplitude, b->dynamic_factor,
                   b->separation_fraction, b->back_contact_fraction, b->lyapunov};
    for (size_t q = 0; q < sizeof f / sizeof f[0]; q++)
        f[q][i] = NAN;
    for (int j = 0; j < points; j++)
        b->poincare_x[(size_t)i * points + j] = b->poincare_v[(size_t)i * points + j] = NAN;
    b->period[i] = 0;
    b->settling[i] = -1;
    b->valid[i] = -1;
    snprintf(b->validity[i], TD_VALIDITY_MAX, "failed: %s", why);
}

/* A failure that belongs to one value (the integrator, a result that is not
 * finite) rather than to the sweep (cancelled, out of memory). */
static bool fails_one_value(td_status st)
{
    return st == TD_ERR_SOLVER || st == TD_ERR_NOCONV;
}

/* ---- results ---- */

void sweep_branch_free(td_sweep_branch *b)
{
    free(b->period);
    free(b->regime);
    free(b->mean_x);
    free(b->poincare_x);
    free(b->steps);
    free(b->settling);
    free(b->valid);
    free(b->validity);
    b->valid = NULL;
    b->validity = NULL;
    b->settling = NULL;
    b->period = NULL;
    b->regime = NULL;
    b->steps = NULL;
    b->mean_x = b->rms_x = b->pp_x = b->min_x = b->max_x = b->amplitude = NULL;
    b->dynamic_factor = b->separation_fraction = b->back_contact_fraction = b->lyapunov = NULL;
    b->x_start = b->v_start = b->poincare_x = b->poincare_v = NULL;
}

bool sweep_branch_alloc(td_sweep_branch *b, int n, int points)
{
    memset(b, 0, sizeof *b);
    b->period = calloc((size_t)n, sizeof *b->period);
    b->regime = calloc((size_t)n, sizeof *b->regime);
    b->steps = calloc((size_t)n, sizeof *b->steps);
    b->settling = calloc((size_t)n, sizeof *b->settling);
    b->mean_x = calloc((size_t)n * 12, sizeof *b->mean_x);
    b->poincare_x = calloc((size_t)n * points * 2, sizeof *b->poincare_x);
    b->valid = calloc((size_t)n, sizeof *b->valid);
    b->validity = calloc((size_t)n, sizeof *b->validity);
    if (!b->period || !b->regime || !b->steps || !b->settling || !b->mean_x || !b->poincare_x || !b->valid ||
        !b->validity) {
        sweep_branch_free(b);
        return false;
    }
    double *f = b->mean_x;
    b->rms_x = f + n;
    b->pp_x = f + 2 * n;
    b->min_x = f + 3 * n;
    b->max_x = f + 4 * n;
    b->amplitude = f + 5 * n;
    b->dynamic_factor = f + 6 * n;
    b->separation_fraction = f + 7 * n;
    b->back_contact_fraction = f + 8 * n;
    b->lyapunov = f + 9 * n;
    b->x_start = f + 10 * n;
    b->v_start = f + 11 * n;
    b->poincare_v = b->poincare_x + (size_t)n * points;
    return true;
}

static void branch_copy(td_sweep_branch *dst, const td_sweep_branch *src, int n, int points)
{
    memcpy(dst->period, src->period, (size_t)n * sizeof *dst->period);
    memcpy(dst->regime, src->regime, (size_t)n * sizeof *dst->regime);
    memcpy(dst->steps, src->steps, (size_t)n * sizeof *dst->steps);
    memcpy(dst->settling, src->settling, (size_t)n * sizeof *dst->settling);
    memcpy(dst->mean_x, src->mean_x, (size_t)n * 12 * sizeof *dst->mean_x);
    memcpy(dst->poincare_x, src->poincare_x, (size_t)n * points * 2 * sizeof *dst->poincare_x);
    memcpy(dst->valid, src->valid, (size_t)n * sizeof *dst->valid);
    memcpy(dst->validity, src->validity, (size_t)n * sizeof *dst->validity);
}

int td_sweep_failed(const td_sweep_result *r)
{
    const td_sweep_branch *b[4] = {r->has_up ? &r->up : NULL, r->has_down ? &r->down : NULL,
                                   r->has_compare && r->has_up ? &r->compare_up : NULL,
                                   r->has_compare && r->has_down ? &r->compare_down : NULL};
    int failed = 0;
    for (int k = 0; k < 4; k++)
        for (int i = 0; b[k] && i < r->n; i++)
            failed += b[k]->valid[i] < 0;
    return failed;
}

void td_sweep_free(td_sweep_result *r)
{
    sweep_branch_free(&r->up);
    sweep_branch_free(&r->down);
    sweep_branch_free(&r->compare_up);
    sweep_branch_free(&r->compare_down);
    td_sweep_delta_free(&r->delta_up);
    td_sweep_delta_free(&r->delta_down);
    r->has_compare = false;
    free(r->values);
    r->values = r->omega_e = r->f_m = r->f_e = r->f_a = NULL;
    r->n = 0;
}

static td_status check_opts(const td_sweep_opts *o, td_error *err)
{
    if (o->direction != TD_SWEEP_UP && o->direction != TD_SWEEP_DOWN && o->direction != TD_SWEEP_BOTH)
        return td_fail(err, TD_ERR_INVALID, "sweep direction %d: expected up, down or both", (int)o->direction);
    if (o->transient_periods < 0 || o->transient_periods > 1000000)
        return td_fail(err, TD_ERR_INVALID, "%d transient periods: expected 0 to 1000000", o->transient_periods);
    if (o->sampled_periods < 1 || o->sampled_periods > 1000000)
        return td_fail(err, TD_ERR_INVALID, "%d sampled periods: expected 1 to 1000000", o->sampled_periods);
    /* at least 16, as [solver] samples_per_period: the statistics are taken from the samples */
    if (o->samples_per_period != 0 && (o->samples_per_period < 16 || o->samples_per_period > 4096))
        return td_fail(err, TD_ERR_INVALID, "%d samples per period: expected 16 to 4096", o->samples_per_period);
    if (o->threads < 0 || o->threads > 1024)
        return td_fail(err, TD_ERR_INVALID, "%d threads: expected 0 (all cores) to 1024", o->threads);
    if (!isfinite(o->x0) || !isfinite(o->v0))
        return td_fail(err, TD_ERR_INVALID, "start state (%g, %g) is not finite", o->x0, o->v0);
    if (o->compare != TD_SWEEP_COMPARE_NONE && o->compare != TD_SWEEP_COMPARE_CONVENTIONAL)
        return td_fail(err, TD_ERR_INVALID, "sweep comparison %d: expected none or conventional", (int)o->compare);
    return TD_OK;
}

/* The sweep's progress counts mesh periods of integration; the models'
 * builds are weighed in the same unit so that the fraction covers them
 * too. A film table at the defaults (201 positions, 961 EHL nodes) takes
 * about 0.4 s on two cores, about as long as 20000 mesh periods of
 * integration (0.03 ms each, two at a time); its cost grows about linearly
 * with the EHL nodes and more slowly than the positions (k_o is solved at
 * a few of them and interpolated). A table read from the cache takes
 * milliseconds. Estimates for a progress bar, nothing more. */
static long table_periods(const td_params *p)
{
    return lround(20000.0 * p->ehl_nodes / 961.0 * sqrt(p->path_positions / 201.0));
}

typedef struct {
    const td_progress *user;
    double total;        /* units of the whole sweep */
    double done, units;  /* before this build, and of this build */
    char what[64];
    pthread_mutex_t lock;
} build_progress;

/* A film table reports from its two threads at once; the caller's
 * callback is promised one thread at a time. */
static int on_build_progress(void *user, double fraction, const char *what)
{
    (void)what;
    build_progress *bp = user;
    pthread_mutex_lock(&bp->lock);
    int stop = td_progress_report(bp->user, (bp->done + fraction * bp->units) / bp->total, bp->what);
    pthread_mutex_unlock(&bp->lock);
    return stop;
}

static void free_models(td_model *models, int built)
{
    for (int i = 0; i < built; i++)
        td_model_free(&models[i]);
    free(models);
}

/* The swept values and the parameters at each (into *ps), every value
 * checked before anything is computed. */
static td_status sweep_values(const td_params *p, const char *param, double from, double to, int n,
                              td_sweep_result *r, td_params **ps, td_error *err)
{
    td_status st = td_sweep_resolve(p, param, &r->param, err);
    if (st != TD_OK)
        return st;
    if (r->param.key->type == TD_KEY_INT && (floor(from) != from || fmod(to - from, n - 1) != 0.0))
        return td_fail(err, TD_ERR_INVALID,
                       "--param %s is an integer key: --from, --to and the spacing (to - from)/(steps - 1) must be "
                       "whole numbers",
                       param);
    r->n = n;
    r->values = malloc(sizeof *r->values * (size_t)n * 5);
    *ps = malloc(sizeof **ps * (size_t)n);
    if (!r->values || !*ps)
        return td_fail(err, TD_ERR_NOMEM, "out of memory for %d values", n);
    r->omega_e = r->values + n;
    r->f_m = r->values + 2 * n;
    r->f_e = r->values + 3 * n;
    r->f_a = r->values + 4 * n;
    for (int i = 0; i < n; i++) {
        r->values[i] = i == n - 1 ? to : from + (to - from) * i / (n - 1);
        if ((st = td_sweep_params_at(p, &r->param, r->values[i], &(*ps)[i], err)) != TD_OK)
            return st;
    }
    return TD_OK;
}

/* The models at every value, serially: a film table uses the cores
 * itself, and the cache is not shared between threads. Set 0 is the
 * model's, set 1 (with a comparison) the conventional model's at the same
 * values (the same parameters, film switches off: no table). *built counts
 * the models that exist (to free, whatever the outcome). The builds report
 * progress as the first build_units of run_units more. */
static td_status build_models(const td_params *ps, int nsets, bool film, const long *weight, long build_units,
                              long run_units, td_film_cache *cache, const td_progress *progress,
                              td_sweep_result *r, td_model *models, int *built, td_error *err)
{
    const int n = r->n;
    const long periods = r->opts.transient_periods + r->opts.sampled_periods;
    build_progress bp = {progress, (double)(build_units + run_units), 0.0, 0.0, "", PTHREAD_MUTEX_INITIALIZER};
    td_progress build_pr = {on_build_progress, &bp};
    td_status st = TD_OK;
    for (int k = 0; k < n * nsets && st == TD_OK; k++) {
        const int i = k % n, set = k / n;
        td_params q = ps[i];
        if (set == 1)
            q.film_stiffness = q.normal_damping = q.tangential_damping = false;
        bp.units = set == 0 ? (double)weight[i] : 0.0;
        snprintf(bp.what, sizeof bp.what, film ? "sweep: oil film table %d of %d" : "sweep: models", i + 1, n);
        if ((st = td_model_build(&models[k], &q, cache, progress ? &build_pr : NULL, err)) != TD_OK) {
            td_error_prefix(err, "--param %s = %.10g", r->param.name, r->values[i]);
            break;
        }
        (*built)++;
        /* the dynamics reads only the cycle; a film table is megabytes (3 MB
         * at the defaults): not one kept per value */
        if (models[k].has_film) {
            td_film_table_free(&models[k].film);
            models[k].has_film = false;
        }
        if ((st = td_dynamics_check_work(models[k].scaling.omega_e, periods, err)) != TD_OK) {
            td_error_prefix(err, "--param %s = %.10g", r->param.name, r->values[i]);
            break;
        }
        if (set == 0) {
            r->omega_e[i] = models[k].scaling.omega_e;
            r->f_m[i] = models[k].scaling.f_m;
            r->f_e[i] = models[k].scaling.f_e;
            r->f_a[i] = models[k].scaling.f_a;
        }
        bp.done += bp.units;
        /* a table read from the cache reports nothing itself: a cancel
         * must still get through between values */
        if (film && set == 0 && td_progress_report(progress, bp.done / bp.total, bp.what))
            st = td_fail(err, TD_ERR_CANCELLED, "sweep cancelled");
    }
    pthread_mutex_destroy(&bp.lock);
    return st;
}

/* The runs, spread over the threads. The tasks, for each set of models: a
 * direction each with continuation, a value each without; a task is the
 * same arithmetic whichever thread runs it. */
static td_status run_tasks(const td_model *models, int nsets, long build_units, long run_units,
                           const td_progress *progress, td_sweep_result *r, td_error *err)
{
    const td_sweep_opts *o = &r->opts;
    const int n = r->n;
    const bool chains = o->continuation;
    const int ndirs = chains && o->direction == TD_SWEEP_BOTH ? 2 : 1;
    const int per_set = chains ? ndirs : n;
    const int ntasks = per_set * nsets;
    const char *param = r->param.name;
    /* the runs take the progress on from where the builds left it */
    shared_progress sh = {progress, build_units + run_units, build_units, 0, "sweep", 0.0, PTHREAD_MUTEX_INITIALIZER};
    /* NOLINTNEXTLINE(clang-analyzer-deadcode.DeadStores): read by the omp pragma, which the analyzer skips */
    int nthreads = o->threads < ntasks ? o->threads : ntasks;
    td_status first = TD_OK;
    td_error first_err;
    td_error_clear(&first_err);
#pragma omp parallel for num_threads(nthreads) schedule(dynamic, 1)
    for (int task = 0; task < ntasks; task++) {
        td_error e;
        td_error_clear(&e);
        td_status s = TD_OK;
        const int set = task / per_set, t = task % per_set;
        const td_model *ms = models + (size_t)set * n;
        td_sweep_branch *up = set == 0 ? &r->up : &r->compare_up;
        td_sweep_branch *down = set == 0 ? &r->down : &r->compare_down;
        const char *which = set == 0 ? "" : " (conventional)";
        double x = o->x0, v = o->v0;
        if (chains) {
            /* t 0 is the first direction asked for, t 1 the down sweep of both */
            bool is_down = t == 1 || o->direction == TD_SWEEP_DOWN;
            td_sweep_branch *b = is_down ? down : up;
            for (int q = 0; q < n && s == TD_OK; q++) {
                int i = is_down ? n - 1 - q : q;
                s = run_point(&ms[i], o, &x, &v, b, i, r->points, &sh, &e);
                if (fails_one_value(s)) {
                    /* flagged on the value; the branch goes on from the start state, its end state lost */
                    td_model_blame(&ms[i], &e);
                    mark_failed(b, i, r->points, e.msg);
                    x = o->x0;
                    v = o->v0;
                    s = TD_OK;
                    td_error_clear(&e);
                }
                if (s != TD_OK)
                    td_error_prefix(&e, "%s sweep%s, %s = %.10g", is_down ? "down" : "up", which, param,
                                    r->values[i]);
            }
        } else {
            td_sweep_branch *b = r->has_up ? up : down;
            s = run_point(&ms[t], o, &x, &v, b, t, r->points, &sh, &e);
            if (fails_one_value(s)) {
                td_model_blame(&ms[t], &e);
                mark_failed(b, t, r->points, e.msg);
                s = TD_OK;
            }
            if (s != TD_OK)
                td_error_prefix(&e, "%s = %.10g%s", param, r->values[t], which);
        }
        if (s != TD_OK) {
            pthread_mutex_lock(&sh.lock);
            /* the first real failure wins over the cancellations it causes */
            if (first == TD_OK || (first == TD_ERR_CANCELLED && s != TD_ERR_CANCELLED)) {
                first = s;
                first_err = e;
            }
            pthread_mutex_unlock(&sh.lock);
#pragma omp atomic write
            sh.cancel = 1;
        }
    }
    pthread_mutex_destroy(&sh.lock);
    if (first != TD_OK && err)
        *err = first_err;
    return first;
}

td_status td_sweep_run(const td_params *p, const char *param, double from, double to, int steps,
                       const td_sweep_opts *o, td_film_cache *cache, td_sweep_result *r,
                       const td_progress *progress, td_error *err)
{
    double t_start = td_now_ms();
    memset(r, 0, sizeof *r);
    if (steps < 2 || steps > 100000)
        return td_fail(err, TD_ERR_INVALID, "--steps %d: a sweep needs 2 to 100000 values", steps);
    if (!isfinite(from) || !isfinite(to))
        return td_fail(err, TD_ERR_INVALID, "--from %g --to %g: the range must be finite", from, to);
    if (!(from < to))
        return td_fail(err, TD_ERR_INVALID,
                       "--from %.10g --to %.10g: --from must be below --to (the values run upwards; "
                       "--direction down sweeps them downwards)",
                       from, to);
    td_status st = check_opts(o, err);
    if (st != TD_OK)
        return st;
    const int n = steps;
    r->opts = *o;
    if (r->opts.samples_per_period == 0)
        r->opts.samples_per_period = p->samples_per_period;
    if (r->opts.threads == 0)
        r->opts.threads = sweep_cores();
    r->points = o->sampled_periods;
    /* what the sweep would hold, refused by count before any model is built: a value's record, and the
     * Poincare points of every value in up to four branches */
    if ((st = td_dynamics_check_memory(o->sampled_periods, r->opts.samples_per_period, "--sampled",
                                       "--samples or [solver] samples_per_period", err)) != TD_OK)
        return st;
    const double branches = (o->direction == TD_SWEEP_BOTH ? 2.0 : 1.0) * (o->compare ? 2.0 : 1.0);
    const double poincare_bytes = branches * n * (double)r->points * 2.0 * sizeof(double);
    if (poincare_bytes > TD_RECORD_MAX_BYTES)
        return td_fail(err, TD_ERR_INVALID,
                       "%d values of %d sampled periods keep %.4g Poincare points, %.3g GB, more than the limit of "
                       "%.3g GB: sweep fewer values (--steps) or fewer sampled periods (--sampled)",
                       n, o->sampled_periods, poincare_bytes / 16.0, poincare_bytes / 1e9, TD_RECORD_MAX_BYTES / 1e9);
    td_params *ps = NULL;
    if ((st = sweep_values(p, param, from, to, n, r, &ps, err)) != TD_OK) {
        free(ps);
        td_sweep_free(r);
        return st;
    }
    const int nsets = o->compare == TD_SWEEP_COMPARE_CONVENTIONAL ? 2 : 1;
    /* what each build weighs in the progress: a film table to build, one
     * to read, or nothing (a model without film builds in a millisecond) */
    const bool film = !p->osc_enabled && (p->film_stiffness || p->normal_damping || p->tangential_damping);
    const bool dirs2 = o->continuation && o->direction == TD_SWEEP_BOTH;
    long per_value = o->transient_periods + o->sampled_periods +
                     (o->lyapunov ? o->sampled_periods + o->sampled_periods / 10 : 0);
    long run_units = (long)n * (dirs2 ? 2 : 1) * per_value * nsets, build_units = 0;
    td_model *models = calloc((size_t)n * nsets, sizeof *models);
    long *weight = calloc((size_t)n, sizeof *weight);
    if (!models || !weight) {
        free(weight);
        free(models);
        free(ps);
        td_sweep_free(r);
        return td_fail(err, TD_ERR_NOMEM, "out of memory for %d models", n * nsets);
    }
    for (int i = 0; i < n && film; i++) {
        long cold = table_periods(&ps[i]);
        weight[i] = cache && td_film_cache_holds(cache, &ps[i]) ? cold / 100 + 1 : cold;
        build_units += weight[i];
    }
    int built = 0;
    st = build_models(ps, nsets, film, weight, build_units, run_units, cache, progress, r, models, &built, err);
    free(ps);
    free(weight);
    if (st != TD_OK) {
        free_models(models, built);
        td_sweep_free(r);
        return st;
    }
    snprintf(r->model, sizeof r->model, "%s", td_model_name(&models[0].params));
    r->has_compare = nsets == 2;
    if (r->has_compare)
        snprintf(r->compare_model, sizeof r->compare_model, "%s", td_model_name(&models[n].params));
    r->has_up = o->direction != TD_SWEEP_DOWN;
    r->has_down = o->direction != TD_SWEEP_UP;
    if ((r->has_up && !sweep_branch_alloc(&r->up, n, r->points)) ||
        (r->has_down && !sweep_branch_alloc(&r->down, n, r->points)) ||
        (r->has_compare && r->has_up && !sweep_branch_alloc(&r->compare_up, n, r->points)) ||
        (r->has_compare && r->has_down && !sweep_branch_alloc(&r->compare_down, n, r->points))) {
        free_models(models, built);
        td_sweep_free(r);
        return td_fail(err, TD_ERR_NOMEM, "out of memory for the sweep results");
    }
    st = run_tasks(models, nsets, build_units, run_units, progress, r, err);
    free_models(models, built);
    if (st != TD_OK) {
        td_sweep_free(r);
        return st;
    }
    if (!o->continuation && o->direction == TD_SWEEP_BOTH) {
        branch_copy(&r->down, &r->up, n, r->points);
        if (r->has_compare)
            branch_copy(&r->compare_down, &r->compare_up, n, r->points);
    }
    if (r->has_compare && ((r->has_up && !td_sweep_delta_make(&r->up, &r->compare_up, n, &r->delta_up)) ||
                           (r->has_down && !td_sweep_delta_make(&r->down, &r->compare_down, n, &r->delta_down)))) {
        td_sweep_free(r);
        return td_fail(err, TD_ERR_NOMEM, "out of memory for the sweep comparison");
    }
    td_progress_report(progress, 1.0, "sweep");
    r->sweep_ms = td_now_ms() - t_start;
    return TD_OK;
}

bool td_sweep_hysteresis(const td_sweep_result *r, double rel_tol, double *lo, double *hi)
{
    if (!r->has_up || !r->has_down)
        return false;
    int a = -1, b = -1;
    for (int i = 0; i < r->n; i++) {
        double u = r->up.amplitude[i], d = r->down.amplitude[i];
        if (fabs(u - d) > rel_tol * fmax(fabs(u), fabs(d))) {
            if (a < 0)
                a = i;
            b = i;
        }
    }
    if (a < 0)
        return false;
    *lo = r->values[a];
    *hi = r->values[b];
    return true;
}

/* ---- what sweeps and basins share ---- */

int sweep_cores(void)
{
#ifdef _OPENMP
    return omp_get_num_procs();
#else
    return 1;
#endif
}

td_integrator sweep_integrator(const td_params *p)
{
    return p->integrator == TD_INTEGRATOR_ARKODE ? TD_INTEGRATOR_ARKODE : TD_INTEGRATOR_DP45;
}

int sweep_on_run_progress(void *user, double fraction, const char *what)
{
    (void)what;
    run_progress *rp = user;
    shared_progress *sh = rp->sh;
    int cancel;
#pragma omp atomic read
    cancel = sh->cancel;
    if (cancel)
        return 1;
    if (!sh->user || !sh->user->fn)
        return 0;
    /* the caller's callback need not be thread-safe: one thread at a time
     * (any thread: the one left working must still see a Ctrl-C) */
    long done;
#pragma omp atomic read
    done = sh->done;
    double f = ((double)done + fraction * rp->units) / (double)sh->total;
    int stop;
    /* each thread adds its own run's part to what is done: the fractions
     * of two threads interleave, and a progress bar must not step back */
    pthread_mutex_lock(&sh->lock);
    sh->shown = fmax(sh->shown, f > 1.0 ? 1.0 : f);
    stop = td_progress_report(sh->user, sh->shown, sh->what);
    pthread_mutex_unlock(&sh->lock);
    if (stop) {
#pragma omp atomic write
        sh->cancel = 1;
        return 1;
    }
    return 0;
}

void sweep_add_done(shared_progress *sh, long units)
{
#pragma omp atomic update
    sh->done += units;
}
