/* Basins of attraction: a grid of initial states, each integrated to its
 * steady orbit, the orbits grouped into attractors (docs/model.md 10.6). */
#include "td_sweep.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "td_atomic.h"
#include "td_sweep_internal.h"

void td_basin_opts_default(td_basin_opts *o)
{
    memset(o, 0, sizeof *o);
    o->nx = o->nv = 41;
    o->x_min = -2.0;
    o->x_max = 3.0;
    o->v_min = -1.5;
    o->v_max = 1.5;
    o->transient_periods = 200;
    o->sampled_periods = 40;
    o->tolerance = 1e-3;
}

typedef struct {
    int period;
    double px[TD_BASIN_MAX_ORBIT], pv[TD_BASIN_MAX_ORBIT];
    double x_min, x_max;
} cell_orbit;

void td_basin_free(td_basin *b)
{
    free(b->x0);
    free(b->id);
    free(b->attractor);
    b->x0 = b->v0 = NULL;
    b->id = NULL;
    b->attractor = NULL;
    b->attractors = 0;
}

static td_status basin_cell(const td_model *m, const td_basin_opts *o, double x0, double v0, cell_orbit *c,
                            shared_progress *sh, td_error *err)
{
    td_run_opts ro;
    memset(&ro, 0, sizeof ro);
    ro.rtol = m->params.rtol;
    ro.atol = m->params.atol;
    ro.integrator = sweep_integrator(&m->params);
    ro.periods = o->transient_periods + o->sampled_periods;
    ro.x0 = x0;
    ro.v0 = v0;
    run_progress rp = {sh, ro.periods};
    td_progress pr = {sweep_on_run_progress, &rp};
    td_record rec;
    td_status st = td_dynamics_run(&m->cycle, &m->scaling, &ro, &rec, &pr, err);
    if (st != TD_OK)
        return st;
    sweep_add_done(sh, rp.units);
    const int n = o->sampled_periods + 1, first = rec.poincare - n;
    const double *px = rec.px + first, *pv = rec.pv + first;
    /* dimensionless x and v are of order 1: absolute distances */
    c->period = td_detect_period(px, pv, n, 1.0, 1.0, o->tolerance, TD_MAX_PERIOD);
    int keep = c->period > 0 ? c->period : (n < TD_BASIN_MAX_ORBIT ? n : TD_BASIN_MAX_ORBIT);
    for (int j = 0; j < keep; j++) {
        c->px[j] = px[n - keep + j];
        c->pv[j] = pv[n - keep + j];
    }
    c->x_min = HUGE_VAL;
    c->x_max = -HUGE_VAL;
    for (int j = 0; j < n; j++) {
        c->x_min = fmin(c->x_min, px[j]);
        c->x_max = fmax(c->x_max, px[j]);
    }
    td_record_free(&rec);
    return TD_OK;
}

/* Same periodic attractor: equal periods, and the other orbit passes within
 * match of this one's first point. Ten times the detection tolerance: two
 * runs that each repeat to within tol may still lie a little apart. */
static bool same_orbit(const td_attractor *a, const cell_orbit *c, double match)
{
    if (a->period != c->period)
        return false;
    if (a->period == 0)
        return true;
    for (int j = 0; j < a->period; j++)
        if (hypot(a->px[j] - c->px[0], a->pv[j] - c->pv[0]) <= match)
            return true;
    return false;
}

td_status td_basin_run(const td_model *m, const td_basin_opts *o, td_basin *b, const td_progress *progress,
                       td_error *err)
{
    double t_start = td_now_ms();
    memset(b, 0, sizeof *b);
    if (o->nx < 2 || o->nv < 2 || (long)o->nx * o->nv > 4000000)
        return td_fail(err, TD_ERR_INVALID, "basin grid %d x %d: need at least 2 x 2 and at most 4e6 cells", o->nx,
                       o->nv);
    if (!(o->x_min < o->x_max) || !(o->v_min < o->v_max) || !isfinite(o->x_max - o->x_min) ||
        !isfinite(o->v_max - o->v_min))
        return td_fail(err, TD_ERR_INVALID, "basin ranges x [%g, %g], v [%g, %g]: need finite min < max", o->x_min,
                       o->x_max, o->v_min, o->v_max);
    if (o->transient_periods < 0 || o->sampled_periods < 3 || o->transient_periods > 1000000 ||
        o->sampled_periods > 100000)
        return td_fail(err, TD_ERR_INVALID,
                       "basin: %d transient and %d sampled periods: need >= 0 and >= 3 (2 p + 1 to see period p)",
                       o->transient_periods, o->sampled_periods);
    if (!(o->tolerance > 0.0) || o->threads < 0)
        return td_fail(err, TD_ERR_INVALID, "basin: tolerance %g and %d threads: need > 0 and >= 0", o->tolerance,
                       o->threads);
    const int nx = o->nx, nv = o->nv, cells = nx * nv;
    b->nx = nx;
    b->nv = nv;
    b->x0 = malloc(sizeof *b->x0 * (size_t)(nx + nv));
    b->id = malloc(sizeof *b->id * (size_t)cells);
    cell_orbit *orbit = malloc(sizeof *orbit * (size_t)cells);
    if (!b->x0 || !b->id || !orbit) {
        free(orbit);
        td_basin_free(b);
        return td_fail(err, TD_ERR_NOMEM, "out of memory for a %d x %d basin", nx, nv);
    }
    b->v0 = b->x0 + nx;
    for (int i = 0; i < nx; i++)
        b->x0[i] = o->x_min + (o->x_max - o->x_min) * i / (nx - 1);
    for (int j = 0; j < nv; j++)
        b->v0[j] = o->v_min + (o->v_max - o->v_min) * j / (nv - 1);
    shared_progress sh = {progress, (long)cells * (o->transient_periods + o->sampled_periods), 0, 0, "basin", 0.0,
                          PTHREAD_MUTEX_INITIALIZER};
    /* NOLINTNEXTLINE(clang-analyzer-deadcode.DeadStores): read by the omp pragma, which the analyzer skips */
    int nthreads = o->threads > 0 ? o->threads : sweep_cores();
    td_status first = TD_OK;
    td_error first_err;
    td_error_clear(&first_err);
#pragma omp parallel for num_threads(nthreads) schedule(dynamic, 4)
    for (int c = 0; c < cells; c++) {
        int cancel;
#pragma omp atomic read
        cancel = sh.cancel;
        if (cancel)
            continue;
        td_error e;
        td_status s = basin_cell(m, o, b->x0[c % nx], b->v0[c / nx], &orbit[c], &sh, &e);
        if (s != TD_OK) {
            pthread_mutex_lock(&sh.lock);
            if (first == TD_OK || (first == TD_ERR_CANCELLED && s != TD_ERR_CANCELLED)) {
                first = s;
                first_err = e;
                td_error_prefix(&first_err, "basin cell x0 = %g, v0 = %g", b->x0[c % nx], b->v0[c / nx]);
            }
            pthread_mutex_unlock(&sh.lock);
#pragma omp atomic write
            sh.cancel = 1;
        }
    }
    pthread_mutex_destroy(&sh.lock);
    if (first == TD_OK && sh.cancel)
        first = td_fail(&first_err, TD_ERR_CANCELLED, "basin cancelled");
    if (first != TD_OK) {
        free(orbit);
        td_basin_free(b);
        if (err)
            *err = first_err;
        return first;
    }
    /* classification, serially in grid order: ids do not depend on threads */
    int cap = 8;
    b->attractor = malloc(sizeof *b->attractor * (size_t)cap);
    if (!b->attractor) {
        free(orbit);
        td_basin_free(b);
        return td_fail(err, TD_ERR_NOMEM, "out of memory for the attractors");
    }
    for (int c = 0; c < cells; c++) {
        int id = -1;
        for (int a = 0; a < b->attractors && id < 0; a++)
            if (same_orbit(&b->attractor[a], &orbit[c], 10.0 * o->tolerance))
                id = a;
        if (id < 0) {
            if (b->attractors == cap) {
                td_attractor *na = realloc(b->attractor, sizeof *na * (size_t)cap * 2);
                if (!na) {
                    free(orbit);
                    td_basin_free(b);
                    return td_fail(err, TD_ERR_NOMEM, "out of memory for the attractors");
                }
                b->attractor = na;
                cap *= 2;
            }
            id = b->attractors++;
            td_attractor *a = &b->attractor[id];
            memset(a, 0, sizeof *a);
            a->period = orbit[c].period;
            a->points = a->period > 0 ? a->period : TD_BASIN_MAX_ORBIT;
            if (a->points > o->sampled_periods + 1)
                a->points = o->sampled_periods + 1;
            memcpy(a->px, orbit[c].px, sizeof a->px);
            memcpy(a->pv, orbit[c].pv, sizeof a->pv);
            a->x_min = orbit[c].x_min;
            a->x_max = orbit[c].x_max;
            a->first_cell = c;
        }
        b->id[c] = id;
        b->attractor[id].cells++;
    }
    free(orbit);
    b->basin_ms = td_now_ms() - t_start;
    return TD_OK;
}

/* The comment lines of text ("# " each; NULL or "": the default) */
static void comment_block(FILE *f, const char *text)
{
    if (!text || !*text) {
        fprintf(f, "# tribodyn %s, basins of attraction\n", TD_VERSION);
        return;
    }
    for (const char *line = text; *line;) {
        size_t n = strcspn(line, "\n");
        fprintf(f, "# %.*s\n", (int)n, line);
        line += n;
        if (*line == '\n')
            line++;
    }
}

td_status td_basin_write_csv(const char *path, const td_basin *b, const char *title, td_error *err)
{
    td_atomic_file af;
    td_status st = td_atomic_open(&af, path, err);
    if (st != TD_OK)
        return st;
    FILE *f = af.f;
    /* the style of every figure's CSV: what it is, then a line per column, then the header row */
    comment_block(f, title);
    fprintf(f, "# a grid of %d x %d initial states, each integrated to its attractor; %d attractors:\n", b->nx, b->nv,
            b->attractors);
    for (int a = 0; a < b->attractors; a++) {
        const td_attractor *t = &b->attractor[a];
        fprintf(f, "#   attractor %d: period %d, %d cells, Poincare x in [%.8g, %.8g], point (%.8g, %.8g)\n", a,
                t->period, t->cells, t->x_min, t->x_max, t->px[0], t->pv[0]);
    }
    fputs("# x0: initial displacement at t = 0, x = DTE / b (b: half the backlash), dimensionless\n"
          "# v0: initial velocity dx/dt at t = 0, dimensionless (t = omega_n t_bar)\n"
          "# attractor: id of the attractor the state settles on (the list above)\n"
          "# period: that attractor's period in mesh periods (0: aperiodic)\n"
          "x0,v0,attractor,period\n",
          f);
    for (int j = 0; j < b->nv; j++)
        for (int i = 0; i < b->nx; i++) {
            int id = b->id[j * b->nx + i];
            fprintf(f, "%.10g,%.10g,%d,%d\n", b->x0[i], b->v0[j], id, b->attractor[id].period);
        }
    return td_atomic_commit(&af, err);
}
