#include "td_study.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "td_study_cache.h"

static const char *const names[TD_STUDY_MODELS] = {"conventional", "stiffness", "normal", "tangential",
                                                   "enhanced"};

const char *td_study_model_name(int i)
{
    return i >= 0 && i < TD_STUDY_MODELS ? names[i] : "?";
}


void td_study_free(td_study *s)
{
    if (s->has_map) {
        td_map_free(&s->map);
        s->has_map = false;
    }
    if (s->has_compare) {
        td_sweep_free(&s->compare);
        s->has_compare = false;
    }
    if (s->has_analysis) {
        td_sweep_free(&s->sweep);
        td_spectrum_free(&s->spectrum);
        td_basin_free(&s->basin);
        s->has_analysis = false;
    }
    for (int i = 0; i < s->ran; i++)
        td_run_result_free(&s->run[i]);
    for (int i = 0; i < s->built; i++)
        td_model_free(&s->model[i]);
    for (int i = 0; i < s->stiffness_built; i++)
        td_model_free(&s->stiffness[i]);
    s->ran = s->built = s->stiffness_built = 0;
}

/* One piece of the study: build and run model i, or build stiffness model
 * i - TD_STUDY_MODELS (conventional, not run). */
typedef struct {
    td_study *s;
    const td_params *p;
    td_film_cache *cache;
    atomic_int next;
    int count;
    td_status status[TD_STUDY_MODELS + TD_STIFFNESS_MODELS];
    td_error err[TD_STUDY_MODELS + TD_STIFFNESS_MODELS];
    bool built[TD_STUDY_MODELS + TD_STIFFNESS_MODELS], ran[TD_STUDY_MODELS];
} study_work;

static void do_item(study_work *w, int i)
{
    td_params q = *w->p;
    if (i < TD_STUDY_MODELS) {
        td_model_select(&q, names[i], NULL);
        /* figures want smooth orbits: denser samples (the dynamics is the same) */
        if (q.samples_per_period < 256)
            q.samples_per_period = 256;
        if (!w->built[i]) {
            if ((w->status[i] = td_model_build(&w->s->model[i], &q, w->cache, NULL, &w->err[i])) != TD_OK)
                return;
            w->built[i] = true;
        }
        if ((w->status[i] = td_model_run(&w->s->model[i], &w->s->run[i], NULL, &w->err[i])) == TD_OK)
            w->ran[i] = true;
        return;
    }
    int m = i - TD_STUDY_MODELS;
    td_model_select(&q, "conventional", NULL);
    q.mesh_stiffness = (td_stiffness_model)m;
    if ((w->status[i] = td_model_build(&w->s->stiffness[m], &q, NULL, NULL, &w->err[i])) == TD_OK)
        w->built[i] = true;
}

static void *study_thread(void *arg)
{
    study_work *w = arg;
    for (int i; (i = atomic_fetch_add(&w->next, 1)) < w->count;)
        do_item(w, i);
    return NULL;
}

void td_study_sweep_opts(td_sweep_opts *so, const td_params *p)
{
    td_sweep_opts_default(so);
    so->transient_periods = 150;
    so->sampled_periods = 50;
    so->threads = p->threads;
}

/* The key of an omega_e sweep of q over the study's range: NULL when out of memory. */
static char *sweep_key(td_study_part part, const td_params *q, int steps, const td_sweep_opts *so)
{
    char options[512], opts[400];
    td_study_cache_sweep_options(so, opts, sizeof opts);
    snprintf(options, sizeof options, "param=omega_e from=%.17g to=%.17g steps=%d %s", TD_STUDY_SWEEP_FROM,
             TD_STUDY_SWEEP_TO, steps, opts);
    return td_study_cache_key(part, q, options);
}

/* The part's note, if the study has none yet (the first says most). */
static void keep_note(td_study *s, const char *note)
{
    if (note[0] && !s->cache_note[0])
        snprintf(s->cache_note, sizeof s->cache_note, "%s", note);
}

/* An omega_e sweep of q from the cache (disk), else run and stored. */
static td_status cached_sweep(td_study *s, td_study_part part, const td_params *q, int steps, const td_sweep_opts *so,
                              td_film_cache *cache, td_film_cache *disk, td_sweep_result *r, td_film_origin *origin,
                              const td_progress *progress, td_error *err)
{
    char *key = disk ? sweep_key(part, q, steps, so) : NULL;
    char note[sizeof s->cache_note];
    *origin = TD_FILM_DISK;
    if (key && td_study_cache_load_sweep(disk, part, key, r, note, sizeof note)) {
        free(key);
        return TD_OK;
    }
    if (key)
        keep_note(s, note);
    *origin = TD_FILM_BUILT;
    td_status st = td_sweep_run(q, "omega_e", TD_STUDY_SWEEP_FROM, TD_STUDY_SWEEP_TO, steps, so, cache, r, progress,
                                err);
    if (st == TD_OK && key) {
        td_study_cache_store_sweep(disk, part, key, r, note, sizeof note);
        keep_note(s, note);
    }
    free(key);
    return st;
}

/* The sweep, the spectrum and a basin map of the conventional model. */
static td_status analysis(td_study *s, const td_params *p, td_film_cache *disk, td_error *err)
{
    td_params q = *p;
    td_model_select(&q, "conventional", NULL);
    td_sweep_opts so;
    td_study_sweep_opts(&so, p);
    td_status st = cached_sweep(s, TD_STUDY_PART_SWEEP, &q, TD_STUDY_SWEEP_STEPS, &so, NULL, disk, &s->sweep,
                                &s->sweep_origin, NULL, err);
    if (st != TD_OK)
        return st;
    /* the spectrum of the steady window of the paper's run */
    const td_record *rec = &s->run[0].rec;
    if ((st = td_spectrum_of_record(rec, s->run[0].steady.steady_periods, &s->spectrum, err)) != TD_OK) {
        td_sweep_free(&s->sweep);
        return st;
    }
    /* the basin where the two directions disagree most (coexisting
     * attractors), else at the main resonance */
    s->basin_omega_e = 1.0;
    double worst = 0.05;
    for (int i = 0; i < s->sweep.n && s->sweep.has_up && s->sweep.has_down; i++) {
        double a = s->sweep.up.amplitude[i], b = s->sweep.down.amplitude[i], big = fmax(fabs(a), fabs(b));
        if (big > 0.0 && fabs(a - b) / big > worst) {
            worst = fabs(a - b) / big;
            s->basin_omega_e = s->sweep.omega_e[i];
        }
    }
    td_basin_opts bo;
    td_basin_opts_default(&bo);
    bo.nx = 24;
    bo.nv = 16;
    bo.transient_periods = 120;
    bo.sampled_periods = 30;
    bo.threads = p->threads;
    /* the basin's omega_e comes from the sweep: in the key, exactly */
    char options[600];
    snprintf(options, sizeof options,
             "omega_e=%.17g nx=%d nv=%d x=%.17g,%.17g v=%.17g,%.17g transient=%d sampled=%d tolerance=%.17g "
             "threads=%d",
             s->basin_omega_e, bo.nx, bo.nv, bo.x_min, bo.x_max, bo.v_min, bo.v_max, bo.transient_periods,
             bo.sampled_periods, bo.tolerance, bo.threads);
    char *key = disk ? td_study_cache_key(TD_STUDY_PART_BASIN, &q, options) : NULL;
    char note[sizeof s->cache_note];
    s->basin_origin = TD_FILM_DISK;
    if (!key || !td_study_cache_load_basin(disk, key, &s->basin, note, sizeof note)) {
        if (key)
            keep_note(s, note);
        s->basin_origin = TD_FILM_BUILT;
        td_sweep_param sp;
        td_params at;
        if ((st = td_sweep_resolve(&q, "omega_e", &sp, err)) == TD_OK)
            st = td_sweep_params_at(&q, &sp, s->basin_omega_e, &at, err);
        td_model m;
        if (st == TD_OK && (st = td_model_build(&m, &at, NULL, NULL, err)) == TD_OK) {
            st = td_basin_run(&m, &bo, &s->basin, NULL, err);
            td_model_free(&m);
        }
        if (st == TD_OK && key) {
            td_study_cache_store_basin(disk, key, &s->basin, note, sizeof note);
            keep_note(s, note);
        }
    }
    free(key);
    if (st != TD_OK) {
        td_sweep_free(&s->sweep);
        td_spectrum_free(&s->spectrum);
        return st;
    }
    s->has_analysis = true;
    return TD_OK;
}

/* The enhanced model against the conventional over the sweep's range;
 * its film tables from cache, one per value. */
static td_status compare_part(td_study *s, const td_params *p, td_film_cache *cache, td_film_cache *disk,
                              int steps, const td_progress *progress, td_error *err)
{
    td_params q = *p;
    td_model_select(&q, "enhanced", NULL);
    td_sweep_opts so;
    td_study_sweep_opts(&so, p);
    so.compare = TD_SWEEP_COMPARE_CONVENTIONAL;
    td_status st = cached_sweep(s, TD_STUDY_PART_COMPARE, &q, steps > 0 ? steps : TD_STUDY_COMPARE_STEPS, &so, cache,
                                disk, &s->compare, &s->compare_origin, progress, err);
    if (st == TD_OK)
        s->has_compare = true;
    return st;
}

/* The value of a map axis (omega_e, f_m, f_e or a key) at p. */
static td_status axis_value_at(const td_params *p, const char *name, double *v, td_error *err)
{
    td_sweep_param sp;
    td_status st = td_sweep_resolve(p, name, &sp, err);
    if (st == TD_OK)
        *v = td_param_get(p, sp.key) / sp.per_unit;
    return st;
}

/* A coarse map of the conventional model around the operating point. */
static td_status map_part(td_study *s, const td_params *p, td_film_cache *disk, const td_progress *progress,
                          td_error *err)
{
    td_params q = *p;
    td_model_select(&q, "conventional", NULL);
    td_status st = axis_value_at(&q, "omega_e", &s->map_x, err);
    if (st == TD_OK)
        st = axis_value_at(&q, "f_m", &s->map_y, err);
    if (st != TD_OK)
        return st;
    td_map_spec ms;
    td_map_spec_default(&ms);
    snprintf(ms.x_name, sizeof ms.x_name, "omega_e");
    snprintf(ms.y_name, sizeof ms.y_name, "f_m");
    ms.x_from = TD_STUDY_SWEEP_FROM;
    ms.x_to = TD_STUDY_SWEEP_TO;
    ms.y_from = TD_STUDY_MAP_FM_LO * s->map_y;
    ms.y_to = TD_STUDY_MAP_FM_HI * s->map_y;
    ms.nx = TD_STUDY_MAP_NX;
    ms.ny = TD_STUDY_MAP_NY;
    td_study_sweep_opts(&ms.sweep, p);
    ms.sweep.direction = TD_SWEEP_BOTH;
    ms.sweep.continuation = true;
    char options[900], opts[400];
    td_study_cache_sweep_options(&ms.sweep, opts, sizeof opts);
    snprintf(options, sizeof options, "x=%s %.17g,%.17g nx=%d y=%s %.17g,%.17g ny=%d %s", ms.x_name, ms.x_from,
             ms.x_to, ms.nx, ms.y_name, ms.y_from, ms.y_to, ms.ny, opts);
    char *key = disk ? td_study_cache_key(TD_STUDY_PART_MAP, &q, options) : NULL;
    char note[sizeof s->cache_note];
    s->map_origin = TD_FILM_DISK;
    if (key && td_study_cache_load_map(disk, key, &s->map, note, sizeof note)) {
        free(key);
        s->has_map = true;
        return TD_OK;
    }
    if (key)
        keep_note(s, note);
    s->map_origin = TD_FILM_BUILT;
    if ((st = td_map_run(&q, &ms, NULL, &s->map, progress, err)) == TD_OK) {
        s->has_map = true;
        if (key) {
            td_study_cache_store_map(disk, key, &s->map, note, sizeof note);
            keep_note(s, note);
        }
    }
    free(key);
    return st;
}

td_status td_study_run(td_study *s, const td_params *p, td_film_cache *cache, bool with_analysis,
                       const td_progress *progress, td_error *err)
{
    td_study_parts parts = {with_analysis, with_analysis, 0, with_analysis};
    return td_study_run_parts(s, p, cache, &parts, progress, err);
}

td_status td_study_run_parts(td_study *s, const td_params *p, td_film_cache *cache, const td_study_parts *parts,
                             const td_progress *progress, td_error *err)
{
    double t0 = td_now_ms();
    memset(s, 0, sizeof *s);
    s->params = *p;
    /* without a cache the film table would be built four times: keep one */
    td_film_cache *own = NULL;
    /* the parts go to the caller's cache directory; none without a cache */
    td_film_cache *disk = cache && td_film_cache_dir(cache)[0] ? cache : NULL;
    if (!cache && !(cache = own = td_film_cache_create("", 1)))
        return td_fail(err, TD_ERR_NOMEM, "out of memory");
    study_work *w = calloc(1, sizeof *w);
    if (!w) {
        td_film_cache_free(own);
        return td_fail(err, TD_ERR_NOMEM, "out of memory");
    }
    w->s = s;
    w->p = p;
    w->cache = cache;
    w->count = TD_STUDY_MODELS + TD_STIFFNESS_MODELS;
    atomic_init(&w->next, 0);
    /* the first film model fetches (or builds) the table, with progress;
     * then every model finds it in memory, and the runs share both cores */
    td_params q = *p;
    td_model_select(&q, names[1], NULL);
    if (q.samples_per_period < 256)
        q.samples_per_period = 256;
    td_status st = td_model_build(&s->model[1], &q, cache, progress, err);
    w->built[1] = st == TD_OK;
    if (st == TD_OK) {
        pthread_t helper;
        bool threaded = pthread_create(&helper, NULL, study_thread, w) == 0;
        study_thread(w);
        if (threaded)
            pthread_join(helper, NULL);
        for (int i = 0; i < w->count && st == TD_OK; i++)
            if (w->status[i] != TD_OK) {
                st = w->status[i];
                if (err)
                    *err = w->err[i];
            }
    }
    /* td_study_free frees the first `built` models: keep them in order */
    for (int i = 0; i < TD_STUDY_MODELS; i++) {
        if (w->built[i] && i == s->built)
            s->built++;
        if (w->ran[i] && i == s->ran)
            s->ran++;
    }
    for (int m = 0; m < TD_STIFFNESS_MODELS; m++)
        if (w->built[TD_STUDY_MODELS + m] && m == s->stiffness_built)
            s->stiffness_built++;
    if (st != TD_OK) {
        /* free what was made, in or out of order */
        for (int i = 0; i < TD_STUDY_MODELS; i++) {
            if (w->ran[i])
                td_run_result_free(&s->run[i]);
            if (w->built[i])
                td_model_free(&s->model[i]);
        }
        for (int m = 0; m < TD_STIFFNESS_MODELS; m++)
            if (w->built[TD_STUDY_MODELS + m])
                td_model_free(&s->stiffness[m]);
        s->built = s->ran = s->stiffness_built = 0;
    }
    free(w);
    if (st != TD_OK) {
        td_film_cache_free(own);
        return st;
    }
    if (parts->analysis) {
        td_progress_report(progress, 0.9, "sweep and basin");
        if ((st = analysis(s, p, disk, err)) != TD_OK) {
            td_film_cache_free(own);
            td_study_free(s);
            return st;
        }
    }
    if (parts->compare && (st = compare_part(s, p, cache, disk, parts->compare_steps, progress, err)) != TD_OK) {
        td_film_cache_free(own);
        td_study_free(s);
        return st;
    }
    if (parts->map) {
        td_progress_report(progress, 0.95, "map");
        if ((st = map_part(s, p, disk, progress, err)) != TD_OK) {
            td_film_cache_free(own);
            td_study_free(s);
            return st;
        }
    }
    td_film_cache_free(own);
    td_progress_report(progress, 1.0, "the study");
    s->study_ms = td_now_ms() - t0;
    return TD_OK;
}
