#include "td_bench.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "td_figures.h"
#include "td_film.h"
#include "td_film_cache.h"
#include "td_pipeline.h"
#include "td_map.h"
#include "td_sweep.h"


static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* ---- the benchmarks: setup once, time `run`, tear down ---- */

typedef struct {
    td_params p;
    td_model m;
    bool have_model;
    td_ehl *ehl;
    td_ehl_state *base;
    td_ehl_case pitch, next;
    double dt;
    long steps;
    int iterations;
    char cache_dir[128];
    td_film_cache *cache;
    td_study study;
    bool have_study;
    char out_dir[128];
} bench_state;

static td_status setup_model(bench_state *s, td_error *err)
{
    td_params_default(&s->p);
    td_status st = td_model_build(&s->m, &s->p, NULL, NULL, err);
    s->have_model = st == TD_OK;
    return st;
}

static td_status setup_ehl(bench_state *s, int nodes, td_error *err)
{
    td_status st = setup_model(s, err);
    if (st != TD_OK)
        return st;
    s->p.ehl_nodes = nodes;
    td_ehl_opts o;
    td_film_ehl_opts(&s->p, td_film_lightest_moes(&s->m.gear, &s->m.path, &s->p), &o);
    if (!(s->ehl = td_ehl_create(&o, err)))
        return err->code;
    const td_gear *g = &s->m.gear;
    if ((st = td_film_ehl_case(g, &s->m.path, &s->p, g->s_p_m, -1, &s->pitch, err)) != TD_OK)
        return st;
    /* the next of 200 positions along the path, and the time to get there */
    double ds = (g->s_e_m - g->s_a_m) / 200.0;
    s->dt = ds / g->roll_speed_m_s;
    return td_film_ehl_case(g, &s->m.path, &s->p, g->s_p_m + ds, -1, &s->next, err);
}

static td_status setup_ehl_961(bench_state *s, td_error *err) { return setup_ehl(s, 961, err); }
static td_status setup_ehl_241(bench_state *s, td_error *err) { return setup_ehl(s, 241, err); }
static td_status setup_ehl_481(bench_state *s, td_error *err) { return setup_ehl(s, 481, err); }
static td_status setup_ehl_1921(bench_state *s, td_error *err) { return setup_ehl(s, 1921, err); }

static td_status setup_transient(bench_state *s, td_error *err)
{
    td_status st = setup_ehl(s, 961, err);
    td_ehl_result r;
    if (st == TD_OK)
        st = td_ehl_solve(s->ehl, &s->pitch, TD_EHL_START_HERTZ, 0.0, &r, err);
    if (st != TD_OK)
        return st;
    td_ehl_commit(s->ehl);
    if (!(s->base = td_ehl_state_save(s->ehl)))
        return td_fail(err, TD_ERR_NOMEM, "out of memory");
    return TD_OK;
}

static td_status run_conventional(bench_state *s, td_error *err)
{
    td_run_result r;
    td_status st = td_model_run(&s->m, &r, NULL, err);
    if (st == TD_OK) {
        s->steps = r.rec.stats.steps;
        td_run_result_free(&r);
    }
    return st;
}

static td_status run_conventional_arkode(bench_state *s, td_error *err)
{
    td_run_opts o;
    td_run_opts_default(&o, &s->m.params);
    o.integrator = TD_INTEGRATOR_ARKODE;
    td_record rec;
    td_status st = td_dynamics_run(&s->m.cycle, &s->m.scaling, &o, &rec, NULL, err);
    if (st == TD_OK) {
        s->steps = rec.stats.steps;
        td_record_free(&rec);
    }
    return st;
}

static td_status run_build(bench_state *s, td_error *err)
{
    td_model m;
    td_status st = td_model_build(&m, &s->p, NULL, NULL, err);
    if (st == TD_OK)
        td_model_free(&m);
    return st;
}

static td_status run_ehl_steady(bench_state *s, td_error *err)
{
    td_ehl_result r;
    td_status st = td_ehl_solve(s->ehl, &s->pitch, TD_EHL_START_HERTZ, 0.0, &r, err);
    s->iterations = r.cycles;
    return st;
}

static td_status run_ehl_transient(bench_state *s, td_error *err)
{
    td_ehl_state_restore(s->ehl, s->base);
    td_ehl_result r;
    td_status st = td_ehl_solve(s->ehl, &s->next, TD_EHL_START_WARM, s->dt, &r, err);
    s->iterations = r.cycles;
    return st;
}

static td_status setup_film(bench_state *s, int threads, td_error *err)
{
    td_status st = setup_model(s, err);
    s->p.threads = threads;
    return st;
}

static td_status setup_film_1(bench_state *s, td_error *err) { return setup_film(s, 1, err); }
static td_status setup_film_auto(bench_state *s, td_error *err) { return setup_film(s, 0, err); }

static td_status run_film(bench_state *s, td_error *err)
{
    td_film_table t;
    td_status st = td_film_table_build(&t, &s->m.gear, &s->m.path, &s->p, NULL, err);
    if (st == TD_OK)
        td_film_table_free(&t);
    return st;
}

/* A disk cache of its own, filled once: each run is then what
 * `tribodyn run --model enhanced` does with a warm cache, in process. */
static td_status setup_warm_cache(bench_state *s, td_error *err)
{
    td_params_default(&s->p);
    td_model_select(&s->p, "enhanced", NULL);
    snprintf(s->cache_dir, sizeof s->cache_dir, "/tmp/tribodyn-bench-XXXXXX");
    if (!mkdtemp(s->cache_dir)) {
        s->cache_dir[0] = '\0';
        return td_fail(err, TD_ERR_IO, "cannot make a temporary cache directory");
    }
    td_film_cache *c = td_film_cache_create(s->cache_dir, 0);
    if (!c)
        return td_fail(err, TD_ERR_NOMEM, "out of memory");
    td_status st = td_model_build(&s->m, &s->p, c, NULL, err);
    td_film_cache_free(c);
    if (st == TD_OK)
        td_model_free(&s->m);
    return st;
}

static td_status run_enhanced_warm(bench_state *s, td_error *err)
{
    td_film_cache *c = td_film_cache_create(s->cache_dir, 0);
    if (!c)
        return td_fail(err, TD_ERR_NOMEM, "out of memory");
    td_model m;
    td_status st = td_model_build(&m, &s->p, c, NULL, err);
    td_film_cache_free(c);
    if (st != TD_OK)
        return st;
    if (m.film_origin != TD_FILM_DISK)
        st = td_fail(err, TD_ERR_IO, "the warm cache was not used (%s)", m.film_note);
    td_run_result r;
    if (st == TD_OK && (st = td_model_run(&m, &r, NULL, err)) == TD_OK) {
        s->steps = r.rec.stats.steps;
        td_run_result_free(&r);
    }
    td_model_free(&m);
    return st;
}

/* The benchmark: the Table 1 conventional model swept over the
 * pinion speed, 1000 to 6000 rpm (omega_e 0.24 to 1.46, through the main
 * resonance), 200 values up and down with continuation, 300 transient +
 * 100 sampled mesh periods per value: the two directions on two threads. */
/* A sweep of s->p with the default options on `threads` (0: all cores);
 * its steps of both directions go to the detail. */
static td_status sweep_counting_steps(bench_state *s, const char *param, double from, double to, int steps,
                                      int threads, td_error *err)
{
    td_sweep_opts o;
    td_sweep_opts_default(&o);
    o.threads = threads;
    td_sweep_result r;
    td_status st = td_sweep_run(&s->p, param, from, to, steps, &o, NULL, &r, NULL, err);
    if (st == TD_OK) {
        s->steps = 0;
        for (int i = 0; i < r.n; i++)
            s->steps += r.up.steps[i] + r.down.steps[i];
        td_sweep_free(&r);
    }
    return st;
}

static td_status run_sweep(bench_state *s, int threads, td_error *err)
{
    return sweep_counting_steps(s, "operating.speed_pinion_rpm", 1000.0, 6000.0, 200, threads, err);
}

static td_status setup_params(bench_state *s, td_error *err)
{
    (void)err;
    td_params_default(&s->p);
    return TD_OK;
}

/* The film benchmark: the enhanced model over omega_e 0.2 to 1.6,
 * 50 values up and down from a cold cache (no cache at all: every film
 * table is built, once per value, shared by both directions). */
static td_status setup_enhanced(bench_state *s, td_error *err)
{
    (void)err;
    td_params_default(&s->p);
    td_model_select(&s->p, "enhanced", NULL);
    return TD_OK;
}

static td_status run_sweep_enhanced(bench_state *s, td_error *err)
{
    return sweep_counting_steps(s, "omega_e", 0.2, 1.6, 50, 0, err);
}

/* The map benchmarks: the conventional model over omega_e and
 * f_m, continuation up, 300 + 100 mesh periods per cell. */
static td_status map_counting_steps(bench_state *s, int nx, int ny, int threads, td_error *err)
{
    td_map_spec spec;
    td_map_spec_default(&spec);
    snprintf(spec.x_name, sizeof spec.x_name, "omega_e");
    snprintf(spec.y_name, sizeof spec.y_name, "f_m");
    spec.x_from = 0.2;
    spec.x_to = 1.6;
    spec.nx = nx;
    spec.y_from = 0.05;
    spec.y_to = 0.3;
    spec.ny = ny;
    spec.sweep.threads = threads;
    td_map_result m;
    td_status st = td_map_run(&s->p, &spec, NULL, &m, NULL, err);
    if (st == TD_OK) {
        s->steps = 0;
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++)
                s->steps += m.rows[j].up.steps[i];
        td_map_free(&m);
    }
    return st;
}

static td_status run_map_100(bench_state *s, td_error *err) { return map_counting_steps(s, 100, 100, 2, err); }
static td_status run_map_4000_1(bench_state *s, td_error *err) { return map_counting_steps(s, 80, 50, 1, err); }

static td_status run_sweep_2(bench_state *s, td_error *err) { return run_sweep(s, 2, err); }
static td_status run_sweep_1(bench_state *s, td_error *err) { return run_sweep(s, 1, err); }

/* ---- the figure set (issue 15: warm, at most 2 s on two cores) ----
 * A film cache of its own, filled by the setup's study; each run is then
 * `tribodyn figures` with a warm cache, in process: the study (the five
 * models, the sweep, the basin, the compare and map parts) and the default
 * set of PNGs at 150 dpi into a directory of its own. */
static td_status setup_figures(bench_state *s, td_error *err)
{
    td_params_default(&s->p);
    snprintf(s->cache_dir, sizeof s->cache_dir, "/tmp/tribodyn-bench-XXXXXX");
    snprintf(s->out_dir, sizeof s->out_dir, "/tmp/tribodyn-bench-fig-XXXXXX");
    if (!mkdtemp(s->cache_dir)) {
        s->cache_dir[0] = '\0';
        return td_fail(err, TD_ERR_IO, "cannot make a temporary cache directory");
    }
    if (!mkdtemp(s->out_dir)) {
        s->out_dir[0] = '\0';
        return td_fail(err, TD_ERR_IO, "cannot make a temporary figure directory");
    }
    s->cache = td_film_cache_create(s->cache_dir, 0);
    if (!s->cache)
        return td_fail(err, TD_ERR_NOMEM, "out of memory");
    return TD_OK;
}

static td_status study_all(bench_state *s, td_error *err)
{
    if (s->have_study) {
        td_study_free(&s->study);
        s->have_study = false;
    }
    const td_study_parts parts = {true, true, 0, true};
    td_status st = td_study_run_parts(&s->study, &s->p, s->cache, &parts, NULL, err);
    s->have_study = st == TD_OK;
    return st;
}

static td_status draw_set(bench_state *s, const bool *want, td_error *err)
{
    int n = td_figures_count();
    td_figure_done *done = calloc((size_t)n, sizeof *done);
    if (!done)
        return td_fail(err, TD_ERR_NOMEM, "out of memory");
    const td_figure_options opt = {TD_FORMAT_PNG, 150, false, "preset: built-in Table 1 defaults"};
    td_status st = td_figures_write_set(&s->study, want, s->out_dir, &opt, 2, NULL, done, err);
    free(done);
    return st;
}

static td_status run_figures_warm(bench_state *s, td_error *err)
{
    td_status st = study_all(s, err);
    return st == TD_OK ? draw_set(s, NULL, err) : st;
}

/* The two 3-D views alone, from a study made in the setup */
static td_status setup_figures_3d(bench_state *s, td_error *err)
{
    td_status st = setup_figures(s, err);
    return st == TD_OK ? study_all(s, err) : st;
}

static td_status run_figures_3d(bench_state *s, td_error *err)
{
    int n = td_figures_count();
    bool *want = calloc((size_t)n, sizeof *want);
    if (!want)
        return td_fail(err, TD_ERR_NOMEM, "out of memory");
    want[td_figures_find("pressure-surface")] = want[td_figures_find("film-surface")] = true;
    td_status st = draw_set(s, want, err);
    free(want);
    return st;
}

static void teardown(bench_state *s)
{
    if (s->have_study)
        td_study_free(&s->study);
    if (s->cache)
        td_film_cache_free(s->cache);
    const char *dirs[2] = {s->cache_dir, s->out_dir};
    for (int k = 0; k < 2; k++)
        if (dirs[k][0]) {
            char cmd[200];
            snprintf(cmd, sizeof cmd, "rm -rf '%s'", dirs[k]);
            if (system(cmd) != 0) /* NOLINT(cert-env33-c): our own mkdtemp directory, quoted */
                fprintf(stderr, "tribodyn bench: could not remove %s\n", dirs[k]);
        }
    if (s->have_model)
        td_model_free(&s->m);
    td_ehl_state_free(s->base);
    td_ehl_free(s->ehl);
}

typedef struct {
    const char *name;
    const char *what;
    td_status (*setup)(bench_state *, td_error *);
    td_status (*run)(bench_state *, td_error *);
    int max_runs; /* 0: as asked; the slow ones are capped */
    bool no_warmup; /* a cold-cache benchmark: nothing to warm */
} bench;

static const bench benches[] = {
    {"dynamics-conventional", "200 mesh periods of the conventional model, rtol 1e-8, 64 samples/period (DP45)",
     setup_model, run_conventional, 0, false},
    {"dynamics-arkode", "the same 200 mesh periods with SUNDIALS ARKODE (the reference integrator)", setup_model,
     run_conventional_arkode, 0, false},
    {"model-build", "params -> geometry -> Ishikawa path table -> mesh-cycle coefficients", setup_model,
     run_build, 0, false},
    {"ehl-steady-pitch", "steady Ree-Eyring EHL at the Table 1 pitch point, 961 nodes, from a Hertz start",
     setup_ehl_961, run_ehl_steady, 0, false},
    {"ehl-transient-step", "transient EHL step to the next of 200 mesh positions, warm start, 961 nodes",
     setup_transient, run_ehl_transient, 0, false},
    {"ehl-steady-241", "the steady pitch-point solve on 241 nodes", setup_ehl_241, run_ehl_steady, 0, false},
    {"ehl-steady-481", "the steady pitch-point solve on 481 nodes", setup_ehl_481, run_ehl_steady, 0, false},
    {"ehl-steady-1921", "the steady pitch-point solve on 1921 nodes", setup_ehl_1921, run_ehl_steady, 0, false},
    {"film-table-1core",
     "the whole film table, Table 1: 202 positions, 961 nodes (the march, load derivatives, k_o at 23), one thread",
     setup_film_1, run_film, 3, false},
    {"film-table", "the same film table, the march and the derivatives on two threads", setup_film_auto, run_film,
     3, false},
    {"run-enhanced-warm", "enhanced model from a warm disk cache: build (read the table) + 200 mesh periods",
     setup_warm_cache, run_enhanced_warm, 0, false},
    {"sweep-200", "speed sweep 1000-6000 rpm, 200 values up and down, 300 + 100 mesh periods each, two threads",
     setup_params, run_sweep_2, 3, false},
    {"sweep-200-1thread", "the same sweep on one thread", setup_params, run_sweep_1, 3, false},
    {"sweep-enhanced-50", "enhanced model over omega_e 0.2-1.6, 50 values up and down, cold: 50 film tables",
     setup_enhanced, run_sweep_enhanced, 3, true},
    {"map-100x100", "conventional map, omega_e 0.2-1.6 x f_m 0.05-0.3, 100 x 100 cells up, 300 + 100 periods, two "
     "threads", setup_params, run_map_100, 3, true},
    {"figures-warm", "the figure set with a warm film cache: the study (five models, sweep, basin, compare, map) and "
     "the default set of PNGs at 150 dpi, two threads", setup_figures, run_figures_warm, 5, false},
    {"figures-3d", "the two 3-D views (pressure and film surfaces) of a finished study, PNG at 150 dpi",
     setup_figures_3d, run_figures_3d, 0, false},
    {"map-4000-1thread", "the same map at 80 x 50 cells on one thread (the one-rank reference of tribodyn-mpi)",
     setup_params, run_map_4000_1, 3, true},
};

#define NBENCH (sizeof benches / sizeof benches[0])

static const char *names[NBENCH + 1];

const char *const *td_bench_names(void)
{
    for (size_t i = 0; i < NBENCH; i++)
        names[i] = benches[i].name;
    names[NBENCH] = NULL;
    return names;
}

td_status td_bench_run(const char *name, int runs, td_bench_result *out, td_error *err)
{
    size_t b = 0;
    while (b < NBENCH && strcmp(benches[b].name, name) != 0)
        b++;
    if (b == NBENCH)
        return td_fail(err, TD_ERR_INVALID, "unknown benchmark '%s'", name);
    if (runs < 1)
        runs = 1;
    if (benches[b].max_runs && runs > benches[b].max_runs)
        runs = benches[b].max_runs;
    bench_state s;
    memset(&s, 0, sizeof s);
    double *t = malloc((size_t)runs * sizeof *t);
    if (!t)
        return td_fail(err, TD_ERR_NOMEM, "out of memory");
    td_status st = benches[b].setup(&s, err);
    if (st == TD_OK && !benches[b].no_warmup)
        st = benches[b].run(&s, err); /* warm-up */
    for (int i = 0; st == TD_OK && i < runs; i++) {
        double t0 = td_now_ms();
        st = benches[b].run(&s, err);
        t[i] = td_now_ms() - t0;
    }
    if (st == TD_OK) {
        qsort(t, (size_t)runs, sizeof *t, cmp_double);
        out->name = benches[b].name;
        out->what = benches[b].what;
        out->runs = runs;
        out->median_ms = runs % 2 ? t[runs / 2] : 0.5 * (t[runs / 2 - 1] + t[runs / 2]);
        out->min_ms = t[0];
        out->max_ms = t[runs - 1];
        out->detail[0] = '\0';
        if (s.steps)
            snprintf(out->detail, sizeof out->detail, "%ld steps", s.steps);
        else if (s.iterations)
            snprintf(out->detail, sizeof out->detail, "%d Newton iterations", s.iterations);
    }
    free(t);
    teardown(&s);
    return st;
}
