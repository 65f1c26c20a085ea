/* The explorer's worker: one computation at a time off the input loop. */
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "td_figures.h"
#include "tui.h"


void tui_result_free(tui_result *r)
{
    td_run_result_free(&r->run);
    td_model_free(&r->model);
    tui_phase_path_free(&r->phase);
    tui_phase_path_free(&r->conv_phase);
    if (r->have_conv) {
        td_run_result_free(&r->conv_run);
        td_model_free(&r->conv);
    }
    memset(r, 0, sizeof *r);
}

/* The progress text is written by the worker (and, from a sweep, by any
 * of its OpenMP threads, one at a time) while the input loop draws it: a
 * copy under a lock, since an unsynchronised read of a string being
 * written is a data race (undefined behaviour), not a harmless glitch.
 * One lock for the process: the explorer has one worker. */
static pthread_mutex_t what_lock = PTHREAD_MUTEX_INITIALIZER;

static void set_what(tui_worker *w, const char *what)
{
    pthread_mutex_lock(&what_lock);
    snprintf(w->what, sizeof w->what, "%s", what);
    pthread_mutex_unlock(&what_lock);
}

void tui_worker_what(const tui_worker *w, char *buf, size_t size)
{
    pthread_mutex_lock(&what_lock);
    snprintf(buf, size, "%s", w->what);
    pthread_mutex_unlock(&what_lock);
}

static int progress(void *user, double fraction, const char *what)
{
    tui_worker *w = user;
    atomic_store(&w->fraction, fraction);
    if (what)
        set_what(w, what);
    return atomic_load(&w->cancel);
}

static td_status run_job(tui_worker *w)
{
    td_progress pr = {progress, w};
    tui_result *r = &w->result;
    memset(r, 0, sizeof *r);
    r->params = w->params;
    td_status st = td_model_build(&r->model, &w->params, w->cache, &pr, &w->err);
    if (st != TD_OK)
        return st;
    if ((st = td_model_run(&r->model, &r->run, &pr, &w->err)) != TD_OK) {
        td_model_free(&r->model);
        return st;
    }
    if (w->want_conv && strcmp(td_model_name(&w->params), "conventional") != 0) {
        td_params c = w->params;
        td_model_select(&c, "conventional", NULL);
        if ((st = td_model_build(&r->conv, &c, NULL, &pr, &w->err)) == TD_OK) {
            if ((st = td_model_run(&r->conv, &r->conv_run, &pr, &w->err)) == TD_OK)
                r->have_conv = true;
            else
                td_model_free(&r->conv);
        }
        if (st != TD_OK) {
            td_run_result_free(&r->run);
            td_model_free(&r->model);
            return st;
        }
    }
    /* here, off the input loop: the first phase plane of a long run would
     * otherwise read all of its samples while a key waits */
    set_what(w, "phase path");
    tui_phase_path_make(&r->phase, &r->run.rec);
    if (r->have_conv)
        tui_phase_path_make(&r->conv_phase, &r->conv_run.rec);
    return TD_OK;
}

static td_status film_job(tui_worker *w)
{
    td_progress pr = {progress, w};
    td_gear g;
    td_path path;
    td_status st = td_params_check_relations(&w->params, &w->err);
    if (st == TD_OK)
        st = td_gear_init(&g, &w->params, &w->err);
    if (st == TD_OK)
        st = td_path_build(&path, &g, &w->params, &w->err);
    if (st != TD_OK)
        return st;
    char note[512];
    st = td_film_cache_get(w->cache, &g, &path, &w->params, &pr, &w->film, &w->film_origin, note, sizeof note,
                           &w->err);
    td_path_free(&path);
    return st;
}

static td_status surface_job(tui_worker *w)
{
    td_film_surface fs;
    atomic_store(&w->fraction, 0.1);
    td_status st = td_film_surface_make(w->surface_of, w->surface_pressure, &fs, &w->err);
    if (st == TD_OK)
        st = td_surface_render(&fs.s, 960, 720, &w->image, &w->err);
    td_film_surface_free(&fs);
    return st;
}

static td_status figures_dir(tui_worker *w)
{
    if (mkdir("figures", 0755) != 0 && errno != EEXIST)
        return td_fail(&w->err, TD_ERR_IO, "cannot create ./figures: %s", strerror(errno));
    return TD_OK;
}

/* The figure set needs the whole study (the five models): off the input
 * loop, like every computation, and cancellable. */
static td_status figures_job(tui_worker *w)
{
    td_progress pr = {progress, w};
    td_study s;
    bool analysis = w->figure < 0 || td_figures_entry(w->figure)->analysis;
    td_status st = td_study_run(&s, &w->params, w->cache, analysis, &pr, &w->err);
    if (st != TD_OK)
        return st;
    if ((st = figures_dir(w)) != TD_OK) {
        td_study_free(&s);
        return st;
    }
    set_what(w, "figures");
    int n = td_figures_count();
    bool *want = calloc((size_t)n, sizeof *want);
    td_figure_done *done = calloc((size_t)n, sizeof *done);
    if (!want || !done) {
        free(want);
        free(done);
        td_study_free(&s);
        return td_fail(&w->err, TD_ERR_NOMEM, "out of memory");
    }
    for (int i = 0; i < n; i++)
        want[i] = w->figure < 0 ? !td_figures_entry(i)->single : i == w->figure;
    const td_figure_options opt = {TD_FORMAT_PNG, w->params.output_dpi, false, "parameters: the explorer's, as on screen"};
    st = td_figures_write_set(&s, want, "figures", &opt, w->params.threads, &w->cancel, done, &w->err);
    w->figures_written = 0;
    for (int i = 0; i < n; i++)
        if (done[i].written) {
            w->figures_written++;
            snprintf(w->figure_path, sizeof w->figure_path, "%s", done[i].path);
        }
    free(want);
    free(done);
    td_study_free(&s);
    return st;
}

/* The sweep takes the figure set's range and periods (TD_STUDY_SWEEP_*,
 * 150 + 50 periods: under a second for the conventional model, 100
 * values). A film model needs a film table per speed, about 0.35 s each
 * from a cold cache (3 MB on disk): it takes the speeds of the set's
 * comparison sweep (TD_STUDY_COMPARE_STEPS, 29: omega_e every 0.05), so a
 * cold sweep takes about 10 s, not the 35 of 100 tables, and its tables
 * are the ones that P and tribodyn figures build (and the other way round). */
int tui_sweep_steps(const td_params *p)
{
    bool film = !p->osc_enabled && (p->film_stiffness || p->normal_damping || p->tangential_damping);
    return film ? TD_STUDY_COMPARE_STEPS : TD_STUDY_SWEEP_STEPS;
}

/* The model the switches select, swept over omega_e; the film tables come
 * from the explorer's cache (shared with the runs and, on disk, with other
 * sessions), and the progress covers them. */
static td_status sweep_job(tui_worker *w)
{
    td_progress pr = {progress, w};
    td_sweep_opts o;
    td_study_sweep_opts(&o, &w->params);
    return td_sweep_run(&w->params, "omega_e", TD_STUDY_SWEEP_FROM, TD_STUDY_SWEEP_TO, tui_sweep_steps(&w->params),
                        &o, w->cache, &w->sweep, &pr, &w->err);
}

/* The map view's map: refused before any work when a film model would
 * need more than TUI_MAP_MAX_S seconds (a film table per operating point:
 * per column when y keeps the load, per cell when it moves it). */
/* The map's progress: the film tables' warm-up (below) as the first share
 * of the bar, the map as the rest; the text set with the estimate stays. */
typedef struct {
    tui_worker *w;
    double from, share;
} map_stage;

static int map_progress(void *user, double fraction, const char *what)
{
    (void)what;
    map_stage *ms = user;
    return progress(ms->w, ms->from + ms->share * fraction, NULL);
}

/* A film model's map whose x axis moves the operating point needs a table
 * per column (when y keeps it, else per cell). td_map_run gives each row
 * to one thread, so the first row on each thread would build every table
 * of the columns, the same tables twice at once: a short sweep along x at
 * the first row's y (2 + 2 periods a value) builds them once, spread over
 * the cores, and the rows find them in the cache. */
static td_status map_warm_tables(tui_worker *w, const td_map_result *m, const td_progress *pr)
{
    td_params row;
    td_status st = td_sweep_params_at(&w->params, &m->y, m->ys[0], &row, &w->err);
    if (st != TD_OK)
        return st;
    td_sweep_opts o;
    td_sweep_opts_default(&o);
    o.direction = TD_SWEEP_UP;
    o.continuation = false;
    o.transient_periods = 2;
    o.sampled_periods = 2;
    o.threads = 0;
    td_sweep_result r;
    st = td_sweep_run(&row, m->spec.x_name, m->spec.x_from, m->spec.x_to, m->spec.nx, &o, w->cache, &r, pr, &w->err);
    if (st == TD_OK)
        td_sweep_free(&r);
    return st;
}

static td_status map_job(tui_worker *w)
{
    td_map_result m;
    td_status st = td_map_prepare(&w->params, &w->map_spec, &m, &w->err);
    if (st != TD_OK)
        return st;
    double tables = 0.0;
    w->map_estimate_s = td_map_estimate_s(&w->params, &m, m.spec.sweep.threads, w->cache, &tables);
    if (w->map_estimate_s > TUI_MAP_MAX_S) {
        td_map_free(&m);
        char model[64];
        tui_model_label(&w->params, model, sizeof model);
        return td_fail(&w->err, TD_ERR_INVALID,
                       "map of the %s model refused: about %.0f s (film tables %.0f s), over %.0f s; e: the "
                       "conventional model, m: a y axis that keeps the load (backlash_um, mesh_damping_ratio)",
                       model, w->map_estimate_s, tables, TUI_MAP_MAX_S);
    }
    char what[64];
    snprintf(what, sizeof what, "map (about %.0f s)", w->map_estimate_s);
    set_what(w, what);
    map_stage ms = {w, 0.0, 0.0};
    td_progress pr = {map_progress, &ms};
    if (tables > 0.1) {
        ms.share = tables / w->map_estimate_s;
        st = map_warm_tables(w, &m, &pr);
        set_what(w, what);
        ms.from = ms.share;
        ms.share = 1.0 - ms.share;
    } else {
        ms.share = 1.0;
    }
    td_map_free(&m);
    if (st != TD_OK)
        return st;
    return td_map_run(&w->params, &w->map_spec, w->cache, &w->map, &pr, &w->err);
}

/* The figures of td_figures_write_spectrum, _sweep and _map take their
 * names from the model; the explorer's name (w->figure_path: with a key of
 * the parameters) is theirs once written, in a directory of the job's own,
 * and renamed into place (atomic, as the writers' own files are). */
static td_status png_rename(tui_worker *w, const char *dir, const char *written)
{
    char from_csv[4300], to_csv[4300];
    const char *dot = strrchr(written, '.'), *to_dot = strrchr(w->figure_path, '.');
    snprintf(from_csv, sizeof from_csv, "%.*s.csv", dot ? (int)(dot - written) : (int)strlen(written), written);
    snprintf(to_csv, sizeof to_csv, "%.*s.csv", to_dot ? (int)(to_dot - w->figure_path) : (int)strlen(w->figure_path),
             w->figure_path);
    td_status st = TD_OK;
    if (rename(written, w->figure_path) != 0)
        st = td_fail(&w->err, TD_ERR_IO, "cannot rename %s to %s: %s", written, w->figure_path, strerror(errno));
    else if (rename(from_csv, to_csv) != 0 && errno != ENOENT)
        st = td_fail(&w->err, TD_ERR_IO, "cannot rename %s to %s: %s", from_csv, to_csv, strerror(errno));
    unlink(written);
    unlink(from_csv);
    rmdir(dir);
    return st;
}

static td_status png_write_named(tui_worker *w)
{
    char dir[64] = "figures/.png-XXXXXX", written[4200];
    if (!mkdtemp(dir))
        return td_fail(&w->err, TD_ERR_IO, "cannot create a directory in ./figures: %s", strerror(errno));
    td_status st;
    if (w->png_map)
        st = td_figures_write_map(w->png_map, w->png_tag, dir, TD_FORMAT_PNG, w->params.output_dpi, written,
                                  sizeof written, &w->err);
    else if (w->png_sweep)
        st = td_figures_write_sweep(w->png_sweep, w->png_model, w->png_tag, w->png_operating_omega_e, dir,
                                    TD_FORMAT_PNG, w->params.output_dpi, written, sizeof written, &w->err);
    else
        st = td_figures_write_spectrum(w->png_spectrum, w->png_model, w->png_tag, w->png_cmp, w->png_cmp_label,
                                       w->png_cmp_tag, dir, TD_FORMAT_PNG, w->params.output_dpi, written,
                                       sizeof written, &w->err);
    if (st != TD_OK) {
        rmdir(dir);
        return st;
    }
    return png_rename(w, dir, written);
}

/* A view's figure from the explorer's own data: nothing to compute, the
 * drawing and the files off the input loop all the same. */
static td_status png_job(tui_worker *w)
{
    atomic_store(&w->fraction, 0.1);
    td_status st = figures_dir(w);
    if (st != TD_OK)
        return st;
    if (w->png_image)
        return tui_png_image_save(w->png_image, w->figure_path, w->params.output_dpi, &w->err);
    if (w->png_view)
        return tui_png_view_save(w->png_view, w->figure_path, w->params.output_dpi, &w->err);
    return png_write_named(w);
}

static void *worker_main(void *arg)
{
    tui_worker *w = arg;
    double t0 = td_now_ms();
    switch (w->kind) {
    case JOB_RUN: w->status = run_job(w); break;
    case JOB_FILM: w->status = film_job(w); break;
    case JOB_SURFACE: w->status = surface_job(w); break;
    case JOB_FIGURES: w->status = figures_job(w); break;
    case JOB_SWEEP: w->status = sweep_job(w); break;
    case JOB_PNG: w->status = png_job(w); break;
    case JOB_MAP: w->status = map_job(w); break;
    }
    w->result.ms = td_now_ms() - t0;
    atomic_store(&w->done, 1);
    return NULL;
}

bool tui_worker_start(tui_worker *w, tui_job_kind kind, const td_params *p, bool want_conv)
{
    if (w->running)
        return false;
    w->kind = kind;
    w->params = *p;
    w->want_conv = want_conv;
    w->status = TD_OK;
    td_error_clear(&w->err);
    atomic_store(&w->cancel, 0);
    atomic_store(&w->done, 0);
    atomic_store(&w->fraction, 0.0);
    static const char *const what[] = {"running", "oil film table", "3-D view", "the five models", "sweep", "PNG", "map"};
    set_what(w, what[kind]);
    w->started_ms = td_now_ms();
    if (pthread_create(&w->thread, NULL, worker_main, w) != 0)
        return false;
    w->running = true;
    return true;
}

bool tui_worker_join(tui_worker *w)
{
    if (!w->running || !atomic_load(&w->done))
        return false;
    pthread_join(w->thread, NULL);
    w->running = false;
    return true;
}
