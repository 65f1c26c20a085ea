#include "td_map.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "td_atomic.h"
#include "td_sweep_internal.h"

void td_map_spec_default(td_map_spec *s)
{
    memset(s, 0, sizeof *s);
    td_sweep_opts_default(&s->sweep);
    s->sweep.direction = TD_SWEEP_UP;
}

td_status td_map_continuation_parse(const char *text, td_sweep_opts *o, td_error *err)
{
    o->continuation = true;
    if (strcmp(text, "off") == 0) {
        o->continuation = false;
        o->direction = TD_SWEEP_UP;
        return TD_OK;
    }
    if (td_sweep_direction_parse(text, &o->direction, NULL) == TD_OK)
        return TD_OK;
    return td_fail(err, TD_ERR_INVALID, "--continuation %s: expected up, down, both or off", text);
}

const char *td_map_continuation_name(const td_sweep_opts *o)
{
    return o->continuation ? td_sweep_direction_name(o->direction) : "off";
}

static double axis_value(double from, double to, int n, int i)
{
    return i == n - 1 ? to : from + (to - from) * i / (n - 1);
}

void td_map_free(td_map_result *m)
{
    if (m->rows)
        for (int j = 0; j < m->spec.ny; j++)
            td_sweep_free(&m->rows[j]);
    free(m->rows);
    free(m->xs);
    free(m->ys);
    memset(m, 0, sizeof *m);
}

td_status td_map_prepare(const td_params *p, const td_map_spec *s, td_map_result *m, td_error *err)
{
    memset(m, 0, sizeof *m);
    m->spec = *s;
    if (s->nx < 2 || s->nx > 10000 || s->ny < 2 || s->ny > 10000)
        return td_fail(err, TD_ERR_INVALID, "--x-steps %d --y-steps %d: a map needs 2 to 10000 values on each axis",
                       s->nx, s->ny);
    td_status st;
    if ((st = td_sweep_resolve(p, s->x_name, &m->x, err)) != TD_OK) {
        td_error_prefix(err, "--x %s", s->x_name);
        return st;
    }
    if ((st = td_sweep_resolve(p, s->y_name, &m->y, err)) != TD_OK) {
        td_error_prefix(err, "--y %s", s->y_name);
        return st;
    }
    if (m->x.key == m->y.key)
        return td_fail(err, TD_ERR_INVALID,
                       "--x %s --y %s: both axes set %s.%s; a map needs two different parameters", s->x_name,
                       s->y_name, m->x.key->section, m->x.key->key);
    const double ranges[2][2] = {{s->x_from, s->x_to}, {s->y_from, s->y_to}};
    for (int a = 0; a < 2; a++)
        if (!isfinite(ranges[a][0]) || !isfinite(ranges[a][1]) || !(ranges[a][0] < ranges[a][1]))
            return td_fail(err, TD_ERR_INVALID, "--%s-from %.10g --%s-to %.10g: expected finite values, from below to",
                           a ? "y" : "x", ranges[a][0], a ? "y" : "x", ranges[a][1]);
    const double cells = (double)s->nx * s->ny;
    const double branches = (s->sweep.direction == TD_SWEEP_BOTH ? 2.0 : 1.0) * (s->sweep.compare ? 2.0 : 1.0);
    const double bytes = cells * branches * s->sweep.sampled_periods * 2.0 * sizeof(double);
    if (bytes > TD_RECORD_MAX_BYTES)
        return td_fail(err, TD_ERR_INVALID,
                       "%d x %d cells of %d sampled periods keep %.3g GB of Poincare points, more than the limit of "
                       "%.3g GB: fewer cells or fewer sampled periods (--sampled)",
                       s->nx, s->ny, s->sweep.sampled_periods, bytes / 1e9, TD_RECORD_MAX_BYTES / 1e9);
    m->xs = malloc((size_t)s->nx * sizeof *m->xs);
    m->ys = malloc((size_t)s->ny * sizeof *m->ys);
    m->rows = calloc((size_t)s->ny, sizeof *m->rows);
    if (!m->xs || !m->ys || !m->rows) {
        td_map_free(m);
        return td_fail(err, TD_ERR_NOMEM, "out of memory for a %d x %d map", s->nx, s->ny);
    }
    for (int i = 0; i < s->nx; i++)
        m->xs[i] = axis_value(s->x_from, s->x_to, s->nx, i);
    for (int j = 0; j < s->ny; j++)
        m->ys[j] = axis_value(s->y_from, s->y_to, s->ny, j);
    /* every cell's parameter set, before any work: a cell refused half an
     * hour into the map would lose the rest */
    for (int j = 0; j < s->ny; j++) {
        td_params row, cell;
        if ((st = td_sweep_params_at(p, &m->y, m->ys[j], &row, err)) != TD_OK) {
            td_error_prefix(err, "--y %s = %.10g", s->y_name, m->ys[j]);
            td_map_free(m);
            return st;
        }
        for (int i = 0; i < s->nx; i++)
            if ((st = td_sweep_params_at(&row, &m->x, m->xs[i], &cell, err)) != TD_OK) {
                td_error_prefix(err, "--x %s = %.10g at --y %s = %.10g", s->x_name, m->xs[i], s->y_name, m->ys[j]);
                td_map_free(m);
                return st;
            }
    }
    snprintf(m->model, sizeof m->model, "%s", td_model_name(p));
    if (m->spec.sweep.threads == 0)
        m->spec.sweep.threads = sweep_cores();
    if (m->spec.sweep.samples_per_period == 0)
        m->spec.sweep.samples_per_period = p->samples_per_period;
    return TD_OK;
}

/* Cost of one mesh period of integration on one core (the conventional
 * model at Table 1, a Release build on this project's 2-core machines:
 * 100 x 100 cells of 400 periods in about a minute), and of a film table
 * at the defaults (about 0.8 s on one core), scaled as the sweep's
 * progress weights are. An estimate for refusing hours of work, nothing more. */
#define TD_MAP_PERIOD_S 30e-6
#define TD_MAP_TABLE_S 0.8

static bool has_film(const td_params *p)
{
    return !p->osc_enabled && (p->film_stiffness || p->normal_damping || p->tangential_damping);
}

double td_map_estimate_s(const td_params *p, const td_map_result *m, int threads, td_film_cache *cache,
                         double *tables_s)
{
    const td_sweep_opts *o = &m->spec.sweep;
    const double dirs = o->continuation && o->direction == TD_SWEEP_BOTH ? 2.0 : 1.0;
    const double per_cell = o->transient_periods + o->sampled_periods +
                            (o->lyapunov ? o->sampled_periods * 1.1 : 0.0);
    const double cells = (double)m->spec.nx * m->spec.ny;
    double run_s = cells * dirs * per_cell * (o->compare ? 2.0 : 1.0) * TD_MAP_PERIOD_S;
    double table_s = 0.0;
    if (has_film(p)) {
        /* a table per distinct operating point: per cell when both axes
         * move it, per row or column when one does, one otherwise */
        char k00[2048], kx[2048], ky[2048];
        td_params c00, cx, cy, row;
        if (td_sweep_params_at(p, &m->y, m->ys[0], &row, NULL) == TD_OK &&
            td_sweep_params_at(&row, &m->x, m->xs[0], &c00, NULL) == TD_OK &&
            td_sweep_params_at(&row, &m->x, m->xs[1], &cx, NULL) == TD_OK &&
            td_sweep_params_at(p, &m->y, m->ys[1], &row, NULL) == TD_OK &&
            td_sweep_params_at(&row, &m->x, m->xs[0], &cy, NULL) == TD_OK) {
            td_film_key(&c00, k00, sizeof k00);
            td_film_key(&cx, kx, sizeof kx);
            td_film_key(&cy, ky, sizeof ky);
            double tables = (strcmp(k00, kx) != 0 ? m->spec.nx : 1.0) * (strcmp(k00, ky) != 0 ? m->spec.ny : 1.0);
            double cold = TD_MAP_TABLE_S * p->ehl_nodes / 961.0 * sqrt(p->path_positions / 201.0);
            table_s = tables * (cache && td_film_cache_holds(cache, &c00) ? 0.01 * cold : cold);
        }
    }
    if (threads < 1)
        threads = 1;
    if (tables_s)
        *tables_s = table_s / threads;
    return (run_s + table_s) / threads;
}

/* A row's progress (its sweep's builds and runs) goes on to the caller's
 * callback, one thread at a time and never stepping back, so that a row of
 * film tables (seconds each) shows progress and stops at a cancel within
 * the row, not only at its end. */
static int on_row_progress(void *user, double fraction, const char *what)
{
    (void)what;
    shared_progress *sh = user;
    if (__atomic_load_n(&sh->cancel, __ATOMIC_RELAXED))
        return 1;
    if (!sh->user || !sh->user->fn)
        return 0;
    pthread_mutex_lock(&sh->lock);
    double f = ((double)sh->done + fraction) / (double)sh->total;
    if (f > 1.0)
        f = 1.0;
    if (f > sh->shown)
        sh->shown = f;
    int stop = td_progress_report(sh->user, sh->shown, "map");
    if (stop)
        __atomic_store_n(&sh->cancel, 1, __ATOMIC_RELAXED);
    pthread_mutex_unlock(&sh->lock);
    return stop;
}

td_status td_map_row(const td_params *p, td_map_result *m, int j, td_film_cache *cache, const td_progress *progress,
                     td_error *err)
{
    td_params row;
    td_status st = td_sweep_params_at(p, &m->y, m->ys[j], &row, err);
    if (st != TD_OK)
        return st;
    td_sweep_opts o = m->spec.sweep;
    o.threads = 1;
    st = td_sweep_run(&row, m->spec.x_name, m->spec.x_from, m->spec.x_to, m->spec.nx, &o, cache, &m->rows[j],
                      progress, err);
    if (st != TD_OK)
        td_error_prefix(err, "row %d (%s = %.10g)", j, m->spec.y_name, m->ys[j]);
    return st;
}

typedef struct {
    shared_progress sh;
    td_status first;
    td_error first_err;
} map_state;

static void run_one_row(const td_params *p, td_map_result *m, int j, td_film_cache *cache,
                        const td_progress *progress, map_state *ms)
{
    if (__atomic_load_n(&ms->sh.cancel, __ATOMIC_RELAXED))
        return;
    const int ny = m->spec.ny;
    td_progress pr = {on_row_progress, &ms->sh};
    td_error e;
    td_error_clear(&e);
    td_status rs = td_map_row(p, m, j, cache, &pr, &e);
    pthread_mutex_lock(&ms->sh.lock);
    if (rs != TD_OK && ms->first == TD_OK) {
        ms->first = rs;
        ms->first_err = e;
    }
    if (rs != TD_OK)
        __atomic_store_n(&ms->sh.cancel, 1, __ATOMIC_RELAXED);
    ms->sh.done++;
    if ((double)ms->sh.done / ny > ms->sh.shown)
        ms->sh.shown = (double)ms->sh.done / ny;
    if (rs == TD_OK && td_progress_report(progress, ms->sh.shown, "map"))
        __atomic_store_n(&ms->sh.cancel, 1, __ATOMIC_RELAXED);
    pthread_mutex_unlock(&ms->sh.lock);
}

td_status td_map_run(const td_params *p, const td_map_spec *s, td_film_cache *cache, td_map_result *m,
                     const td_progress *progress, td_error *err)
{
    double t0 = td_now_ms();
    td_status st = td_map_prepare(p, s, m, err);
    if (st != TD_OK)
        return st;
    map_state ms;
    memset(&ms, 0, sizeof ms);
    ms.sh.user = progress;
    ms.sh.total = m->spec.ny;
    ms.first = TD_OK;
    td_error_clear(&ms.first_err);
    pthread_mutex_init(&ms.sh.lock, NULL);
    const int ny = m->spec.ny;
    /* With a film term, the first row goes alone: when the tables depend
     * on x only (x the speed, y the backlash), every row needs the same nx
     * tables, and rows started together would each build all of them at
     * once; after the first row they come from the cache. */
    const int first_parallel = has_film(p) ? 1 : 0;
    if (first_parallel)
        run_one_row(p, m, 0, cache, progress, &ms);
#pragma omp parallel for schedule(dynamic, 1) num_threads(m->spec.sweep.threads)
    for (int j = first_parallel; j < ny; j++)
        run_one_row(p, m, j, cache, progress, &ms);
    pthread_mutex_destroy(&ms.sh.lock);
    td_status first = ms.first;
    if (first == TD_OK && __atomic_load_n(&ms.sh.cancel, __ATOMIC_RELAXED))
        first = td_fail(&ms.first_err, TD_ERR_CANCELLED, "the map was cancelled");
    if (first != TD_OK) {
        if (err)
            *err = ms.first_err;
        td_map_free(m);
        return first;
    }
    m->rows_done = ny;
    m->map_ms = td_now_ms() - t0;
    return TD_OK;
}

/* ---- cells ---- */

static const char *const quantity_names[TD_MAP_QUANTITIES] = {
    "period",       "regime",        "mean_x",   "rms_x",      "pp_x",
    "min_x",        "amplitude_1",   "dynamic_factor", "separation_fraction", "back_contact_fraction",
    "lyapunov",     "valid",         "delta_pp_x_percent", "delta_mean_x", "regime_changed"};

const char *td_map_quantity_name(td_map_quantity q)
{
    return q >= 0 && q < TD_MAP_QUANTITIES ? quantity_names[q] : "?";
}

const td_sweep_branch *td_map_branch(const td_map_result *m, int j, td_sweep_direction d)
{
    const td_sweep_result *r = &m->rows[j];
    if (d == TD_SWEEP_UP)
        return r->has_up ? &r->up : NULL;
    return r->has_down ? &r->down : NULL;
}

double td_map_cell(const td_map_result *m, td_map_quantity q, td_sweep_direction d, int iy, int ix)
{
    const td_sweep_result *r = &m->rows[iy];
    const td_sweep_branch *b = td_map_branch(m, iy, d);
    if (!b)
        return NAN;
    const bool failed = b->valid[ix] < 0;
    const td_sweep_delta *dl = d == TD_SWEEP_UP ? &r->delta_up : &r->delta_down;
    switch (q) {
    case TD_MAP_PERIOD: return failed ? NAN : b->period[ix];
    case TD_MAP_REGIME: return failed ? NAN : (double)b->regime[ix];
    case TD_MAP_MEAN_X: return b->mean_x[ix];
    case TD_MAP_RMS_X: return b->rms_x[ix];
    case TD_MAP_PP_X: return b->pp_x[ix];
    case TD_MAP_MIN_X: return b->min_x[ix];
    case TD_MAP_AMPLITUDE: return b->amplitude[ix];
    case TD_MAP_DYNAMIC_FACTOR: return b->dynamic_factor[ix];
    case TD_MAP_SEPARATION: return b->separation_fraction[ix];
    case TD_MAP_BACK_CONTACT: return b->back_contact_fraction[ix];
    case TD_MAP_LYAPUNOV: return m->spec.sweep.lyapunov ? b->lyapunov[ix] : NAN;
    case TD_MAP_VALID: return b->valid[ix];
    case TD_MAP_DELTA_PP_PERCENT: return r->has_compare ? dl->pp_x_percent[ix] : NAN;
    case TD_MAP_DELTA_MEAN_X: return r->has_compare ? dl->mean_x[ix] : NAN;
    case TD_MAP_REGIME_CHANGED: return r->has_compare ? (double)dl->regime_changed[ix] : NAN;
    case TD_MAP_QUANTITIES: break;
    }
    return NAN;
}

bool td_map_hysteresis(const td_map_result *m, int iy, int ix)
{
    const td_sweep_result *r = &m->rows[iy];
    if (!m->spec.sweep.continuation || !r->has_up || !r->has_down || r->up.valid[ix] < 0 || r->down.valid[ix] < 0)
        return false;
    if (r->up.period[ix] != r->down.period[ix] || r->up.regime[ix] != r->down.regime[ix])
        return true;
    const double a = r->up.amplitude[ix], b = r->down.amplitude[ix];
    return fabs(a - b) > 0.05 * fmax(fabs(a), fabs(b));
}

int td_map_hysteresis_cells(const td_map_result *m)
{
    int n = 0;
    for (int j = 0; j < m->spec.ny; j++)
        for (int i = 0; i < m->spec.nx; i++)
            n += td_map_hysteresis(m, j, i);
    return n;
}

td_status td_map_write_csv(const char *path, const td_map_result *m, const char *title, td_error *err)
{
    td_atomic_file af;
    td_status st = td_atomic_open(&af, path, err);
    if (st != TD_OK)
        return st;
    FILE *f = af.f;
    const td_map_spec *s = &m->spec;
    fprintf(f, "# tribodyn %s map: %s\n", TD_VERSION, title);
    fprintf(f, "# model=%s\n# x=%s (%s) from %.10g to %.10g, %d values\n# y=%s (%s) from %.10g to %.10g, %d values\n",
            m->model, s->x_name, m->x.label, s->x_from, s->x_to, s->nx, s->y_name, m->y.label, s->y_from, s->y_to,
            s->ny);
    fprintf(f, "# continuation=%s transient_periods=%d sampled_periods=%d samples_per_period=%d lyapunov=%s compare=%s\n",
            td_map_continuation_name(&s->sweep), s->sweep.transient_periods, s->sweep.sampled_periods,
            s->sweep.samples_per_period, s->sweep.lyapunov ? "on" : "off", s->sweep.compare ? "conventional" : "none");
    fprintf(f, "# units: x and y in their keys' units; x statistics in half backlashes b (x = DTE / b); period in mesh "
               "periods (0: none up to 16); regime 0 no impact, 1 single-sided, 2 double-sided; lyapunov per unit "
               "omega_n t; valid 1, 0 not physical, -1 failed; delta_pp_x_percent = 100 (pp / pp_conventional - 1)\n");
    fprintf(f, "direction,ix,iy,x,y");
    for (int q = 0; q < TD_MAP_QUANTITIES; q++)
        fprintf(f, ",%s", quantity_names[q]);
    fprintf(f, ",hysteresis,validity\n");
    const td_sweep_direction dirs[2] = {TD_SWEEP_UP, TD_SWEEP_DOWN};
    for (int d = 0; d < 2; d++) {
        if (!td_map_branch(m, 0, dirs[d]))
            continue;
        for (int j = 0; j < s->ny; j++)
            for (int i = 0; i < s->nx; i++) {
                const td_sweep_branch *b = td_map_branch(m, j, dirs[d]);
                fprintf(f, "%s,%d,%d,%.10g,%.10g", s->sweep.continuation ? td_sweep_direction_name(dirs[d]) : "single", i,
                        j, m->xs[i], m->ys[j]);
                for (int q = 0; q < TD_MAP_QUANTITIES; q++) {
                    double v = td_map_cell(m, (td_map_quantity)q, dirs[d], j, i);
                    if (isfinite(v))
                        fprintf(f, ",%.10g", v);
                    else
                        fputc(',', f);
                }
                fprintf(f, ",%d,\"%s\"\n", td_map_hysteresis(m, j, i) ? 1 : 0, b->validity[i]);
            }
    }
    return td_atomic_commit(&af, err);
}
