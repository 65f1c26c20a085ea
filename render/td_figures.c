#include "td_figures.h"

#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <pthread.h>
#include <stdatomic.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "td_figures_internal.h"
#include "td_glctx.h"
#include "td_surface.h"

/* ---- the table of figures ---- */

typedef struct {
    td_figure_entry e;
    td_status (*build)(builder *);
} figure_def;

static const figure_def defs[] = {
    {{"conventional-response",
      "conventional model: x, v and a from rest, the phase plane and the Poincare map (Fig. 6a-e)", false, false,
      false, false},
     fig_conventional_response},
    {{"conventional-displacement", "conventional model: dynamic transmission error from rest (Fig. 6a)", false, false, false, true},
     fig_conventional_x},
    {{"conventional-velocity", "conventional model: velocity (Fig. 6b)", false, false, false, true}, fig_conventional_v},
    {{"conventional-acceleration", "conventional model: acceleration (Fig. 6c)", false, false, false, true}, fig_conventional_a},
    {{"conventional-phase-plane", "conventional model: phase plane, transient and steady orbit (Fig. 6d)", false, false, false, true},
     fig_conventional_phase},
    {{"conventional-poincare", "conventional model: Poincare map (Fig. 6e)", false, false, false, true}, fig_conventional_poincare},
    {{"pressure-film-profiles", "pressure (a-c) and film thickness (d-f) at approach, pitch and recession on shared scales (Fig. 7)", false, false, false, false},
     fig_profiles},
    {{"oil-film-stiffness-along-loa", "oil film normal stiffness along the line of action and the pair's load (Fig. 8a)", false, false, false, false},
     fig_film_stiffness},
    {{"oil-film-normal-damping-along-loa", "oil film normal damping along the line of action (Fig. 8b)", false, false, false, false},
     fig_film_normal_damping},
    {{"stiffness-along-loa", "mesh, oil film and combined stiffness along the line of action, and k_m / k_g in % (Fig. 9a)", false, false, false, false},
     fig_stiffness_loa},
    {{"normal-damping-along-loa", "mesh, oil film and combined normal damping, and c_m / c_g in % (Fig. 9b)", false, false, false, false}, fig_damping_loa},
    {{"tangential-damping-along-loa", "oil film tangential damping along the line of action against c_m, and c_to / c_m in % (Fig. 9c)", false, false, false, false},
     fig_tangential_loa},
    {{"stiffness-vs-conventional",
      "film stiffness vs conventional (Fig. 10): a-c x, v, a; d steady orbits; e Poincare map; f-h Delta x, v, a (model minus conventional); i first 5 mesh periods, settling times (conventional, model); j a steady period",
      false, false, false, false},
     fig_stiffness_composite},
    {{"stiffness-vs-conventional-histories", "film stiffness vs conventional: x, v and a histories (Fig. 10a-c)", false, false, false, true},
     fig_stiffness_histories},
    {{"stiffness-vs-conventional-phase-plane", "film stiffness vs conventional: steady orbits (Fig. 10)", false, false, false, true},
     fig_stiffness_phase},
    {{"stiffness-vs-conventional-poincare", "film stiffness vs conventional: Poincare maps (Fig. 10)", false, false, false, true},
     fig_stiffness_poincare},
    {{"normal-damping-vs-conventional",
      "normal damping vs conventional (Fig. 11): a-c x, v, a; d steady orbits; e Poincare map; f-h Delta x, v, a (model minus conventional); i first 5 mesh periods, settling times (conventional, model); j a steady period",
      false, false, false, false},
     fig_normal_composite},
    {{"normal-damping-vs-conventional-histories", "normal damping vs conventional: x, v and a histories (Fig. 11a-c)", false, false, false, true},
     fig_normal_histories},
    {{"normal-damping-vs-conventional-phase-plane", "normal damping vs conventional: steady orbits (Fig. 11)", false, false, false, true},
     fig_normal_phase},
    {{"normal-damping-vs-conventional-poincare", "normal damping vs conventional: Poincare maps (Fig. 11)", false, false, false, true},
     fig_normal_poincare},
    {{"tangential-damping-vs-conventional",
      "tangential damping vs conventional (Fig. 12): a-c x, v, a; d steady orbits; e Poincare map; f-h Delta x, v, a (model minus conventional); i first 5 mesh periods, settling times (conventional, model); j a steady period",
      false, false, false, false},
     fig_tangential_composite},
    {{"tangential-damping-vs-conventional-histories", "tangential damping vs conventional: x, v and a histories (Fig. 12a-c)", false, false, false, true},
     fig_tangential_histories},
    {{"tangential-damping-vs-conventional-phase-plane",
      "tangential damping vs conventional: steady orbits (Fig. 12)", false, false, false, true},
     fig_tangential_phase},
    {{"tangential-damping-vs-conventional-poincare", "tangential damping vs conventional: Poincare maps (Fig. 12)", false, false, false, true},
     fig_tangential_poincare},
    {{"enhanced-vs-conventional",
      "enhanced (all three terms) vs conventional (Fig. 13): a-c x, v, a; d steady orbits; e Poincare map; f-h Delta x, v, a (model minus conventional); i first 5 mesh periods, settling times (conventional, model); j a steady period",
      false, false, false, false},
     fig_enhanced_composite},
    {{"enhanced-vs-conventional-histories", "enhanced (all three terms) vs conventional: x, v and a histories (Fig. 13a-c)", false, false, false, true},
     fig_enhanced_histories},
    {{"enhanced-vs-conventional-phase-plane", "enhanced vs conventional: steady orbits (Fig. 13)", false, false, false, true},
     fig_enhanced_phase},
    {{"enhanced-vs-conventional-poincare", "enhanced vs conventional: Poincare maps (Fig. 13)", false, false, false, true},
     fig_enhanced_poincare},
    {{"mesh-cycle-stiffness-damping",
      "combined stiffness k_m(t) and damping c(t) of the mesh over one mesh cycle as they enter Eq. 4, enhanced vs conventional, and the difference in %", false, false,
      false, false},
     fig_mesh_cycle},
    {{"load-sharing", "load sharing: a tooth pair's share of the load along the line of action and its partners', 100 % together", false, false, false, false},
     fig_load_sharing},
    {{"mesh-stiffness-models", "mesh stiffness over one cycle: Ishikawa, ISO 6336, potential energy", false, false, false, false},
     fig_stiffness_models},
    {{"pressure-surface", "3-D: pressure over the contact and the mesh position", false, false, false, false}, fig_pressure_surface},
    {{"film-surface", "3-D: film thickness over the contact and the mesh position", false, false, false, false}, fig_film_surface},
    {{"bifurcation-omega-e", "beyond the paper: Poincare points sweeping the speed up and down (conventional; enhanced below it when the compare part ran)", true, false, false, false},
     fig_bifurcation},
    {{"frequency-response-omega-e", "beyond the paper: first-harmonic amplitude, up and down sweeps (the enhanced model's as markers when the compare part ran)", true, false, false, false},
     fig_frequency_response},
    {{"frequency-response-vs-conventional",
      "beyond the paper: enhanced vs conventional frequency response (p-p of x), up and down, and the difference "
      "in %",
      true, true, false, false},
     fig_compare},
    {{"spectrum-conventional", "beyond the paper: spectrum of the steady DTE in mesh orders", true, false, false, false}, fig_spectrum},
    {{"basin-of-attraction", "beyond the paper: basins of attraction where up and down sweeps differ", true, false, false, false},
     fig_basin},
    {{"map-omega-e-f-m",
      "beyond the paper: impact regime and amplitude over omega_e and f_m (conventional model), the operating point "
      "marked, hysteresis hatched",
      true, false, true, false},
     fig_map},
};

#define NFIG ((int)(sizeof defs / sizeof defs[0]))

int td_figures_count(void)
{
    return NFIG;
}

const td_figure_entry *td_figures_entry(int i)
{
    return i >= 0 && i < NFIG ? &defs[i].e : NULL;
}

int td_figures_find(const char *name)
{
    for (int i = 0; i < NFIG; i++)
        if (strcmp(defs[i].e.name, name) == 0)
            return i;
    return -1;
}

/* The figures that need the film table need the film models. */
static bool has_everything(const td_study *s)
{
    return s->ran == TD_STUDY_MODELS && s->model[ENHANCED].has_film;
}

/* The comment block that opens the CSV: the figure, its caption, where its
 * parameters came from. */
static void csv_comment(builder *b)
{
    int n = snprintf(b->csv_comment, sizeof b->csv_comment, "tribodyn %s, figure %s%s%s", TD_VERSION, b->name,
                     b->caption ? ": " : "", b->caption ? b->caption : "");
    if (b->opt.provenance && n > 0 && (size_t)n < sizeof b->csv_comment)
        snprintf(b->csv_comment + n, sizeof b->csv_comment - (size_t)n, "\n%s", b->opt.provenance);
    b->fig.csv_comment = b->csv_comment;
}

/* Journal style: titles only when asked for (the caption says what a
 * figure shows); the panels of a figure of several lettered. */
static void apply_style(builder *b)
{
    if (!b->opt.titles) {
        b->fig.title = NULL;
        for (int k = 0; k < b->fig.npanels; k++)
            b->panel[k].title = NULL;
    }
    if (b->fig.npanels > 1)
        b->fig.letters = true;
}

/* Builds b's figure with `build` and writes it to path (and its CSV). */
static td_status build_and_save(builder *b, td_status (*build)(builder *), const char *name, const char *path,
                                td_error *err)
{
    const td_format fmt = b->opt.fmt;
    const double dpi = b->opt.dpi > 0 ? b->opt.dpi : 150.0;
    td_status st = build(b);
    b->name = name;
    csv_comment(b);
    apply_style(b);
    if (st == TD_OK && b->sc.failed)
        st = TD_ERR_NOMEM;
    if (st != TD_OK) {
        scratch_free(&b->sc);
        if (b->image)
            cairo_surface_destroy(b->image);
        if (b->image2)
            cairo_surface_destroy(b->image2);
        return td_fail(err, st, "figure %s: %s", name, st == TD_ERR_NOMEM ? "out of memory" : "no data to draw");
    }
    if (b->is_surface) {
        /* one column of a journal page, 84 x 63 mm: the surface's own layout
         * keeps 8-10 pt text legible at that size */
        b->surf.csv_comment = b->csv_comment;
        if (!b->opt.titles)
            b->surf.title = NULL;
        st = td_surface_save(&b->surf, path, fmt, TD_JOURNAL_SINGLE_PT, 0.75 * TD_JOURNAL_SINGLE_PT, dpi, true, err);
    } else {
        if (!b->fig.rows) {
            b->fig.rows = b->fig.npanels;
            b->fig.cols = 1;
        }
        st = td_plot_save(&b->fig, path, fmt, dpi, !b->basin_csv && !b->map, err);
        if (st == TD_OK && (b->basin_csv || b->map)) {
            char csv[4300];
            const char *dot = strrchr(path, '.');
            snprintf(csv, sizeof csv, "%.*s.csv", dot ? (int)(dot - path) : (int)strlen(path), path);
            st = b->map ? map_write_csv(b, csv, err)
                        : td_basin_write_csv(csv, &b->s->basin, b->csv_comment, err);
        }
    }
    scratch_free(&b->sc);
    td_film_surface_free(&b->fsurf);
    if (b->image)
        cairo_surface_destroy(b->image);
    if (b->image2)
        cairo_surface_destroy(b->image2);
    return st;
}

/* A figure as NAME.EXT in dir: `fill` holds its inputs (a study's, or
 * the caller's data), copied into a builder of its own. */
static td_status write_figure(const builder *fill, td_status (*build)(builder *), const char *name, const char *dir,
                              char *path, size_t path_size, td_error *err)
{
    td_format fmt = fill->opt.fmt == TD_FORMAT_AUTO ? TD_FORMAT_PNG : fill->opt.fmt;
    int n = snprintf(path, path_size, "%s/%s.%s", dir, name, td_format_extension(fmt));
    if (n < 0 || (size_t)n >= path_size)
        return td_fail(err, TD_ERR_IO, "figure %s: the path in %.200s... is too long (%d characters; at most %zu)",
                       name, dir, n, path_size - 1);
    builder *b = calloc(1, sizeof *b);
    if (!b)
        return td_fail(err, TD_ERR_NOMEM, "figure %s: out of memory", name);
    *b = *fill;
    b->opt.fmt = fmt;
    td_status st = build_and_save(b, build, name, path, err);
    free(b);
    return st;
}

/* The paper's Table 1 operating point on two axes (omega_e, f_m, f_e or
 * keys); false when an axis has no value there (an oscillator key). */
static bool table1_point(const char *x_name, const char *y_name, double v[2])
{
    td_params t1;
    td_params_default(&t1);
    const char *axes[2] = {x_name, y_name};
    for (int a = 0; a < 2; a++) {
        td_sweep_param sp;
        if (td_sweep_resolve(&t1, axes[a], &sp, NULL) != TD_OK || sp.per_unit == 0.0)
            return false;
        v[a] = td_param_get(&t1, sp.key) / sp.per_unit;
    }
    return true;
}

/* The inputs of figure i of study s, after checking the study has them. */
static td_status study_fill(const td_study *s, int i, const td_figure_options *opt, builder *fill, td_error *err)
{
    if (i < 0 || i >= NFIG)
        return td_fail(err, TD_ERR_INVALID, "no figure number %d (there are %d)", i, NFIG);
    if (!has_everything(s))
        return td_fail(err, TD_ERR_INVALID, "the study is incomplete (%d of %d models ran)", s->ran,
                       TD_STUDY_MODELS);
    if (defs[i].e.compare && !s->has_compare)
        return td_fail(err, TD_ERR_INVALID,
                       "figure %s needs the study's compare part (the enhanced sweep against the conventional)",
                       defs[i].e.name);
    if (defs[i].e.map && !s->has_map)
        return td_fail(err, TD_ERR_INVALID, "figure %s needs the study's map part (omega_e x f_m)", defs[i].e.name);
    if (defs[i].e.analysis && !defs[i].e.compare && !defs[i].e.map && !s->has_analysis)
        return td_fail(err, TD_ERR_INVALID, "figure %s needs the study's sweep and basin (with_analysis)",
                       defs[i].e.name);
    /* the map's operating point is the paper's when the study's is */
    const char *mark = "operating point";
    double t1[2];
    if (defs[i].e.map && table1_point(s->map.spec.x_name, s->map.spec.y_name, t1) &&
        fabs(s->map_x - t1[0]) <= 1e-9 * fabs(t1[0]) && fabs(s->map_y - t1[1]) <= 1e-9 * fabs(t1[1]))
        mark = "Table 1 operating point";
    *fill = (builder){.s = s, .sweep = &s->sweep, .spectrum = &s->spectrum, .map = defs[i].e.map ? &s->map : NULL,
                      .mark_x = s->map_x, .mark_y = s->map_y, .mark_label = mark, .opt = *opt,
                      .caption = defs[i].e.caption};
    return TD_OK;
}

td_status td_figures_write(const td_study *s, int i, const char *dir, const td_figure_options *opt, char *path,
                           size_t path_size, td_error *err)
{
    builder *fill = malloc(sizeof *fill);
    if (!fill)
        return td_fail(err, TD_ERR_NOMEM, "figure %d: out of memory", i);
    td_status st = study_fill(s, i, opt, fill, err);
    if (st == TD_OK)
        st = write_figure(fill, defs[i].build, defs[i].e.name, dir, path, path_size, err);
    free(fill);
    return st;
}

td_status td_figures_inspect(const td_study *s, int i, const td_figure_options *opt,
                             td_status (*check)(const td_figure *f, const char *name, void *closure), void *closure,
                             td_error *err)
{
    builder *b = malloc(sizeof *b);
    if (!b)
        return td_fail(err, TD_ERR_NOMEM, "figure %d: out of memory", i);
    td_status st = study_fill(s, i, opt, b, err);
    if (st == TD_OK) {
        st = defs[i].build(b);
        b->name = defs[i].e.name;
        csv_comment(b);
        apply_style(b);
        if (st == TD_OK && b->sc.failed)
            st = TD_ERR_NOMEM;
        if (st != TD_OK)
            td_fail(err, st, "figure %s: %s", b->name, st == TD_ERR_NOMEM ? "out of memory" : "no data to draw");
        else if (b->is_surface)
            st = td_fail(err, TD_ERR_INVALID, "figure %s is a 3-D view, not a 2-D figure", b->name);
        else {
            if (!b->fig.rows) {
                b->fig.rows = b->fig.npanels;
                b->fig.cols = 1;
            }
            st = check(&b->fig, b->name, closure);
            if (st != TD_OK)
                td_fail(err, st, "figure %s: the check failed", b->name);
        }
        scratch_free(&b->sc);
        td_film_surface_free(&b->fsurf);
        if (b->image)
            cairo_surface_destroy(b->image);
        if (b->image2)
            cairo_surface_destroy(b->image2);
    }
    free(b);
    return st;
}

/* a tag as a file-name part: letters, digits and '-' */
static bool plain_tag(const char *tag)
{
    if (!tag || !*tag)
        return false;
    for (const char *c = tag; *c; c++)
        if (!((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9') || *c == '-'))
            return false;
    return true;
}

td_status td_figures_write_spectrum(const td_spectrum *sp, const char *model, const char *tag, const td_spectrum *cmp,
                                    const char *cmp_label, const char *cmp_tag, const char *dir, td_format fmt,
                                    double dpi, char *path, size_t path_size, td_error *err)
{
    if (!plain_tag(tag) || (cmp && !plain_tag(cmp_tag)))
        return td_fail(err, TD_ERR_INVALID, "spectrum figure: a model tag must be letters, digits and '-'");
    char name[256];
    if (cmp)
        snprintf(name, sizeof name, "spectrum-%s-vs-%s", tag, cmp_tag);
    else
        snprintf(name, sizeof name, "spectrum-%s", tag);
    const builder fill = {.spectrum = sp, .spectrum_cmp = cmp, .model = model, .tag = tag, .cmp_label = cmp_label,
                          .cmp_tag = cmp_tag, .opt = {fmt, dpi, true, NULL}};
    return write_figure(&fill, fig_spectrum, name, dir, path, path_size, err);
}

/* the two panels of a sweep: Poincare points and first-harmonic amplitude */
static td_status fig_sweep_pair(builder *b)
{
    td_status st = fig_bifurcation(b);
    if (st == TD_OK)
        st = fig_frequency_response(b);
    b->fig.share_x = true;
    return st;
}

td_status td_figures_write_sweep(const td_sweep_result *r, const char *model, const char *tag,
                                 double operating_omega_e, const char *dir, td_format fmt, double dpi, char *path,
                                 size_t path_size, td_error *err)
{
    if (!plain_tag(tag))
        return td_fail(err, TD_ERR_INVALID, "sweep figure: a model tag must be letters, digits and '-'");
    if (r->param.kind != TD_SWEEP_OMEGA_E)
        return td_fail(err, TD_ERR_INVALID, "sweep figure: the sweep is over %s, not omega_e", r->param.name);
    char name[256];
    snprintf(name, sizeof name, "sweep-omega-e-%s", tag);
    const builder fill = {.sweep = r, .operating_omega_e = operating_omega_e, .model = model, .tag = tag,
                          .opt = {fmt, dpi, true, NULL}};
    return write_figure(&fill, fig_sweep_pair, name, dir, path, path_size, err);
}

td_status td_figures_write_map(const td_map_result *m, const char *tag, const char *dir, td_format fmt, double dpi,
                               char *path, size_t path_size, td_error *err)
{
    if (!plain_tag(tag))
        return td_fail(err, TD_ERR_INVALID, "map figure: a tag must be letters, digits and '-'");
    if (!m || m->rows_done != m->spec.ny)
        return td_fail(err, TD_ERR_INVALID, "map figure: the map is not complete");
    char name[256];
    snprintf(name, sizeof name, "map-%s", tag);
    /* the paper's Table 1 point on the map's axes, where they have one there */
    double mark[2];
    if (!table1_point(m->spec.x_name, m->spec.y_name, mark))
        mark[0] = mark[1] = NAN;
    const builder fill = {.map = m, .mark_x = mark[0], .mark_y = mark[1], .mark_label = "Table 1 operating point",
                          .opt = {fmt, dpi, true, NULL}};
    return write_figure(&fill, fig_map, name, dir, path, path_size, err);
}

typedef struct {
    const td_study *s;
    const bool *want;
    const char *dir;
    const td_figure_options *opt;
    const atomic_int *cancel; /* set by another thread (Esc) or a signal handler */
    td_figure_done *done;
    atomic_int next, failed;
    bool lane; /* the 3-D views on the calling thread, one after the other */
} set_work;

static void set_one(set_work *w, int i)
{
    td_figure_done *d = &w->done[i];
    double t0 = td_now_ms();
    d->status = td_figures_write(w->s, i, w->dir, w->opt, d->path, sizeof d->path, &d->err);
    d->ms = td_now_ms() - t0;
    d->written = d->status == TD_OK;
    if (d->status != TD_OK)
        atomic_store(&w->failed, 1);
}

static bool wanted(const set_work *w, int i)
{
    return w->want ? w->want[i] : !defs[i].e.single;
}

static bool stopped(const set_work *w)
{
    return atomic_load(&w->failed) || (w->cancel && atomic_load(w->cancel));
}

/* The 3-D views go one after the other on one thread, so that the second
 * has the first's GL context (td_glctx_acquire: llvmpipe's threads and
 * compiled shaders); the other thread draws 2-D figures meanwhile. */
static bool is_3d(int i)
{
    return defs[i].build == fig_pressure_surface || defs[i].build == fig_film_surface;
}

static void run_set(set_work *w, bool gl_lane)
{
    for (int i = 0; gl_lane && w->lane && i < NFIG && !stopped(w); i++)
        if (is_3d(i) && wanted(w, i))
            set_one(w, i);
    for (int i; (i = atomic_fetch_add(&w->next, 1)) < NFIG;) {
        if ((w->lane && is_3d(i)) || !wanted(w, i))
            continue;
        if (stopped(w))
            break;
        set_one(w, i);
    }
}

static void *set_thread(void *arg)
{
    run_set(arg, false);
    return NULL;
}

td_status td_figures_write_set(const td_study *s, const bool *want, const char *dir, const td_figure_options *opt,
                               int threads, const atomic_int *cancel, td_figure_done *done, td_error *err)
{
    set_work w = {.s = s, .want = want, .dir = dir, .opt = opt, .cancel = cancel, .done = done};
    atomic_init(&w.next, 0);
    atomic_init(&w.failed, 0);
    memset(done, 0, (size_t)NFIG * sizeof *done);
    if (threads <= 0)
        threads = sysconf(_SC_NPROCESSORS_ONLN) > 1 ? 2 : 1;
    pthread_t helper;
    /* the 3-D views on a lane of their own when there are 2-D figures for the other thread */
    for (int i = 0; i < NFIG && !w.lane; i++)
        w.lane = wanted(&w, i) && !is_3d(i);
    bool threaded = threads > 1 && pthread_create(&helper, NULL, set_thread, &w) == 0;
    run_set(&w, true);
    if (threaded)
        pthread_join(helper, NULL);
    td_glctx_drain();
    for (int i = 0; i < NFIG; i++)
        if ((want ? want[i] : !defs[i].e.single) && done[i].status != TD_OK) {
            if (err)
                *err = done[i].err;
            return done[i].status;
        }
    if (cancel && *cancel)
        return td_fail(err, TD_ERR_CANCELLED, "figures cancelled");
    return TD_OK;
}
