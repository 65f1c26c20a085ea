/* p: the view on screen as a PNG. The histories, the phase plane, the
 * Poincare map, the profiles and the film quantities along the path are
 * built here from the explorer's own records and film table, with the
 * window, overlay, model and mesh position on screen (the figure set would
 * recompute the paper's study and plot the whole run); the spectrum, the
 * sweep and the map come from the explorer's data through
 * td_figures_write_spectrum, _sweep and _map; the 3-D view is the image on
 * screen (the set's figure when there is none yet). Every PNG gets a name of its own, and
 * an existing file is replaced only after a question (tui_files.c). */
#include <assert.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "td_atomic.h"
#include "td_figures.h"
#include "td_plot.h"
#include "tui.h"
#include "tui_layout.h"

struct tui_png_view {
    td_figure fig;
    td_panel panel, panel2;  /* panel2: the film under the pressure (the profile view) */
    td_series series[2], series2[2];
    double *mem[8];
    char title[256], label[2][64], column[2][96], comment[1400];
    char ylabel[64], xlabel[64];
};

void tui_png_view_free(struct tui_png_view *v)
{
    if (!v)
        return;
    for (int i = 0; i < 8; i++)
        free(v->mem[i]);
    free(v);
}

static bool own_view(tui_view v)
{
    return v == VIEW_PROFILES || v == VIEW_STIFFNESS || v == VIEW_DAMPING || v == VIEW_TANGENTIAL ||
           v == VIEW_DISPLACEMENT || v == VIEW_VELOCITY || v == VIEW_ACCELERATION || v == VIEW_PHASE ||
           v == VIEW_POINCARE;
}

/* the window on screen, in mesh periods (tui_keys.c keeps t_hi <= t_lo for the whole run) */
static void view_window(const tui *t, const td_record *r, double *lo, double *hi)
{
    *lo = t->t_lo;
    *hi = t->t_hi;
    if (*hi <= *lo) {
        *lo = 0.0;
        *hi = r->poincare - 1;
    }
}

/* A short key of what the figure shows: the parameters (p), the window,
 * the overlay and more (a map's axes). The same view of the same run gets
 * the same name (and the question before it is replaced); any other, a
 * name of its own. */
static unsigned long key_of(const tui *t, const td_params *p, const char *more)
{
    uint64_t h = 1469598103934665603ULL;
    size_t n;
    const td_param_key *k = td_param_keys(&n);
    /* the classroom modes change what the figure shows: they are in the key */
    double vals[5] = {t->t_lo, t->t_hi, (double)t->overlay, (double)tui_difference_on(), (double)tui_units_physical(t)};
    for (size_t i = 0; i < n + 5; i++) {
        double v = i < n ? td_param_get(p, &k[i]) : vals[i - n];
        unsigned char b[sizeof v];
        memcpy(b, &v, sizeof v);
        for (size_t j = 0; j < sizeof v; j++) {
            h ^= b[j];
            h *= 1099511628211ULL;
        }
    }
    for (const char *c = more; c && *c; c++) {
        h ^= (unsigned char)*c;
        h *= 1099511628211ULL;
    }
    return (unsigned long)(h & 0xffffffUL);
}

static unsigned long view_key(const tui *t)
{
    return key_of(t, &t->cur.params, NULL);
}

static const char *view_stem(tui_view v)
{
    static const char *const stems[] = {"x-t",      "v-t",       "a-t",     "phase",
                                        "poincare", "profiles", "stiffness", "damping", "c-to"};
    return stems[v - VIEW_DISPLACEMENT];
}

/* The pressure and the film at the mesh position on screen (, and .), as
 * the profile view draws them: the film table's window, x in um. */
static struct tui_png_view *build_profiles(const tui *t, struct tui_png_view *v, char *err, size_t err_size)
{
    const td_film_table *f = &t->film;
    int i = t->profile_at;
    if (i < 0 || i >= f->positions)
        i = f->positions / 2;
    const int j0 = td_film_profile_first(f);
    int n = f->nodes - j0;
    double *x = v->mem[0] = malloc((size_t)(n > 0 ? n : 1) * sizeof *x);
    double *p = v->mem[1] = malloc((size_t)(n > 0 ? n : 1) * sizeof *p);
    double *h = v->mem[2] = malloc((size_t)(n > 0 ? n : 1) * sizeof *h);
    if (!x || !p || !h) {
        tui_png_view_free(v);
        snprintf(err, err_size, "out of memory");
        return NULL;
    }
    double c = f->half_width_m[i], hscale = c * c / f->radius_m[i], hmax = 0.0;
    for (int j = 0; j < n; j++) {
        x[j] = f->X[j0 + j] * c * 1e6;
        p[j] = f->P[(size_t)i * f->nodes + j0 + j] * f->p_hertz_pa[i] * 1e-9;
        h[j] = f->H[(size_t)i * f->nodes + j0 + j] * hscale * 1e6;
        if (fabs(f->X[j0 + j]) <= 1.0)
            hmax = fmax(hmax, h[j]);
    }
    v->series[0] = (td_series){.label = "pressure", .column = "p_gpa", .x = x, .y = p, .n = n, .color = 0};
    v->series2[0] = (td_series){.label = "film", .column = "h_um", .x = x, .y = h, .n = n, .color = 2};
    v->panel = (td_panel){.series = v->series, .nseries = 1};
    v->panel.x = (td_axis){NAN, NAN, false, "x (\\mu m)", "x_um"};
    v->panel.y = (td_axis){NAN, NAN, false, "p (GPa)", NULL};
    v->panel2 = (td_panel){.series = v->series2, .nseries = 1};
    v->panel2.x = v->panel.x;
    /* the film's axis as on screen: up to twice the film in the contact */
    v->panel2.y = (td_axis){0.0, hmax > 0.0 ? 2.0 * hmax : NAN, false, "h (\\mu m)", NULL};
    /* the two panels must be adjacent in the figure's array */
    static_assert(offsetof(struct tui_png_view, panel2) == offsetof(struct tui_png_view, panel) + sizeof(td_panel),
                  "panel2 follows panel");
    v->fig.panels = &v->panel;
    v->fig.npanels = 2;
    v->fig.rows = 2;
    v->fig.cols = 1;
    v->fig.share_x = true;
    snprintf(v->title, sizeof v->title, "pressure and film at s = %.3f mm (position %d of %d)", f->s_m[i] * 1e3, i + 1,
             f->positions);
    v->fig.title = v->title;
    snprintf(v->comment, sizeof v->comment, "tribodyn explorer: the view on screen (%s)\npreset: %.1000s%s",
             v->title, t->preset_label, tui_params_dirty(t) ? " with edits" : "");
    v->fig.csv_comment = v->comment;
    return v;
}

/* the overlay on screen, as the views draw it (tui_views.c run_traces) */
static const tui_result *overlay_of(const tui *t, const td_record **rec, const char **label)
{
    if (t->overlay == OVERLAY_CONVENTIONAL && t->cur.have_conv) {
        *rec = &t->cur.conv_run.rec;
        *label = "conventional";
        return &t->cur;
    }
    if (t->overlay == OVERLAY_PREVIOUS && t->have_prev) {
        *rec = &t->prev.run.rec;
        *label = "previous run";
        return &t->prev;
    }
    return NULL;
}

/* The film quantities along the path of the view on screen (7, 8, 9), as
 * tui_views.c draws them: the oil film's on top, the teeth's and the
 * combined below. */
static struct tui_png_view *build_along(const tui *t, struct tui_png_view *v, char *err, size_t err_size)
{
    static const struct {
        td_pair_quantity top, bottom[2];
        int nb;
        const char *top_label, *top_col, *top_unit, *bottom_label[2], *bottom_col[2], *bottom_unit, *what;
    } defs[] = {
        {TD_PAIR_K_O, {TD_PAIR_K_G, TD_PAIR_K}, 2, "oil film k_{o}", "k_o_n_per_m", "k_{o} (N/m)",
         {"teeth k_{g}", "combined k_{m}"}, {"k_g_n_per_m", "k_m_n_per_m"}, "k (N/m)", "stiffness"},
        {TD_PAIR_C_NO, {TD_PAIR_C_G, TD_PAIR_C_M}, 2, "oil film c_{no}", "c_no_n_s_per_m", "c_{no} (N s/m)",
         {"mesh c_{g}", "combined c_{m}"}, {"c_g_n_s_per_m", "c_m_n_s_per_m"}, "c (N s/m)", "normal damping"},
        {TD_PAIR_C_TO, {TD_PAIR_C_TO, TD_PAIR_C_TO}, 0, "oil film c_{to}", "c_to_n_s_per_m", "c_{to} (N s/m)",
         {NULL, NULL}, {NULL, NULL}, NULL, "tangential damping"},
    };
    const int d = t->view == VIEW_STIFFNESS ? 0 : t->view == VIEW_DAMPING ? 1 : 2;
    const td_model *m = &t->cur.model;
    int n = t->film.positions;
    if (m->path.grid.nodes != n) {
        tui_png_view_free(v);
        snprintf(err, err_size, "the film table does not belong to this path; rerun (F5)");
        return NULL;
    }
    for (int k = 0; k < 2 + defs[d].nb; k++)
        if (!(v->mem[k] = malloc((size_t)(n > 0 ? n : 1) * sizeof(double)))) {
            tui_png_view_free(v);
            snprintf(err, err_size, "out of memory");
            return NULL;
        }
    double *sx = v->mem[0];
    td_cycle_pair_along(&m->path, &t->film, defs[d].top, v->mem[1], sx);
    for (int k = 0; k < defs[d].nb; k++)
        td_cycle_pair_along(&m->path, &t->film, defs[d].bottom[k], v->mem[2 + k], sx);
    v->series[0] = (td_series){.label = defs[d].top_label, .column = defs[d].top_col, .x = sx, .y = v->mem[1],
                               .n = n, .color = 2};
    v->panel = (td_panel){.series = v->series, .nseries = 1, .legend = true};
    v->panel.x = (td_axis){NAN, NAN, false, "s (mm from N_{1})", "s_mm"};
    v->panel.y = (td_axis){NAN, NAN, false, defs[d].top_unit, NULL};
    for (int k = 0; k < defs[d].nb; k++)
        v->series2[k] = (td_series){.label = defs[d].bottom_label[k], .column = defs[d].bottom_col[k], .x = sx,
                                    .y = v->mem[2 + k], .n = n, .color = k, .dash = k ? TD_DASH_DASHED : TD_DASH_SOLID};
    v->panel2 = (td_panel){.series = v->series2, .nseries = defs[d].nb, .legend = true};
    v->panel2.x = v->panel.x;
    v->panel2.y = (td_axis){NAN, NAN, false, defs[d].bottom_unit, NULL};
    v->fig.panels = &v->panel;
    v->fig.npanels = defs[d].nb ? 2 : 1;
    v->fig.rows = v->fig.npanels;
    v->fig.cols = 1;
    v->fig.share_x = defs[d].nb > 0;
    snprintf(v->title, sizeof v->title, "%s along the path of contact, per tooth pair", defs[d].what);
    v->fig.title = v->title;
    snprintf(v->comment, sizeof v->comment, "tribodyn explorer: the view on screen (%s)\npreset: %.1000s%s",
             v->title, t->preset_label, tui_params_dirty(t) ? " with edits" : "");
    v->fig.csv_comment = v->comment;
    return v;
}

static struct tui_png_view *build_data(const tui *t, char *err, size_t err_size)
{
    struct tui_png_view *v = calloc(1, sizeof *v);
    if (!v) {
        snprintf(err, err_size, "out of memory");
        return NULL;
    }
    if (t->view == VIEW_PROFILES)
        return build_profiles(t, v, err, err_size);
    if (t->view == VIEW_STIFFNESS || t->view == VIEW_DAMPING || t->view == VIEW_TANGENTIAL)
        return build_along(t, v, err, err_size);
    const td_record *recs[2] = {&t->cur.run.rec, NULL};
    char model[64];
    tui_model_label(&t->cur.params, model, sizeof model);
    const char *names[2] = {model, NULL};
    int ns = overlay_of(t, &recs[1], &names[1]) ? 2 : 1;
    double lo, hi;
    view_window(t, recs[0], &lo, &hi);
    int which = (int)t->view - VIEW_DISPLACEMENT;
    static const char *const ylabels[] = {"x = DTE/b", "v = dx/dt", "a = d^{2}x/dt^{2}"};
    static const char *const ycols[] = {"x", "v", "a"};
    for (int s = 0; s < ns; s++) {
        const td_record *r = recs[s];
        char tag[64];
        if (s == 0)
            tui_model_tag(&t->cur.params, tag, sizeof tag);
        else
            snprintf(tag, sizeof tag, "%s", t->overlay == OVERLAY_CONVENTIONAL ? "conventional" : "previous");
        td_series *se = &v->series[s];
        snprintf(v->label[s], sizeof v->label[s], "%s", names[s]);
        se->label = v->label[s];
        se->color = s;
        se->dash = s ? TD_DASH_DASHED : TD_DASH_SOLID;
        if (t->view == VIEW_POINCARE) {
            int a = (int)ceil(lo), b = (int)floor(hi);
            if (a < 0)
                a = 0;
            if (b > r->poincare - 1)
                b = r->poincare - 1;
            se->x = r->px + a;
            se->y = r->pv + a;
            se->n = b >= a ? b - a + 1 : 0;
            se->kind = TD_SERIES_SCATTER;
            se->marker = s ? TD_MARKER_RING : TD_MARKER_CIRCLE;
            snprintf(v->column[s], sizeof v->column[s], "v_%.40s", tag);
            se->column = v->column[s];
            continue;
        }
        /* the samples inside the window, by their time in mesh periods */
        int first = -1, count = 0;
        for (int i = 0; i < r->samples; i++) {
            double tp = r->t[i] / r->period_T;
            if (tp >= lo - 1e-9 && tp <= hi + 1e-9) {
                if (first < 0)
                    first = i;
                count++;
            }
        }
        if (first < 0)
            first = 0;
        se->kind = TD_SERIES_LINE;
        se->n = count;
        if (t->view == VIEW_PHASE) {
            se->x = r->x + first;
            se->y = r->v + first;
            snprintf(v->column[s], sizeof v->column[s], "v_%.40s", tag);
        } else {
            double *x = v->mem[s] = malloc((size_t)(count > 0 ? count : 1) * sizeof *x);
            if (!x) {
                tui_png_view_free(v);
                snprintf(err, err_size, "out of memory");
                return NULL;
            }
            for (int i = 0; i < count; i++)
                x[i] = r->t[first + i] / r->period_T;
            se->x = x;
            se->y = (which == 0 ? r->x : which == 1 ? r->v : r->a) + first;
            snprintf(v->column[s], sizeof v->column[s], "%s_%.40s", ycols[which], tag);
        }
        se->column = v->column[s];
    }
    /* the classroom modes as the screen has them: the difference from the
     * conventional run (views 1-3, both runs sampled at the same times),
     * physical units */
    bool phase = t->view == VIEW_PHASE || t->view == VIEW_POINCARE;
    bool diff = !phase && tui_difference_on() && ns == 2 && t->overlay == OVERLAY_CONVENTIONAL &&
                recs[1]->samples == recs[0]->samples;
    if (diff) {
        const double *base = which == 0 ? recs[1]->x : which == 1 ? recs[1]->v : recs[1]->a;
        td_series *se = &v->series[0];
        double *d = v->mem[4] = malloc((size_t)(se->n > 0 ? se->n : 1) * sizeof *d);
        if (!d) {
            tui_png_view_free(v);
            snprintf(err, err_size, "out of memory");
            return NULL;
        }
        ptrdiff_t off = se->y - (which == 0 ? recs[0]->x : which == 1 ? recs[0]->v : recs[0]->a);
        for (int i = 0; i < se->n; i++)
            d[i] = se->y[i] - base[off + i];
        se->y = d;
        snprintf(v->label[0], sizeof v->label[0], "%.40s minus conventional", model);
        char tag[64];
        tui_model_tag(&t->cur.params, tag, sizeof tag);
        snprintf(v->column[0], sizeof v->column[0], "delta_%s_%.40s", ycols[which], tag);
        ns = 1;
    }
    bool physical = tui_units_physical(t);
    if (physical) {
        const double f[3] = {tui_unit_factor(t, 0), tui_unit_factor(t, 1), tui_unit_factor(t, 2)};
        for (int s = 0; s < ns; s++) {
            td_series *se = &v->series[s];
            int n = se->n > 0 ? se->n : 1;
            double *y = v->mem[5 + s] = malloc((size_t)n * sizeof *y), *x = NULL;
            if (y && phase)
                x = v->mem[2 + s] = malloc((size_t)n * sizeof *x);
            if (!y || (phase && !x)) {
                tui_png_view_free(v);
                snprintf(err, err_size, "out of memory");
                return NULL;
            }
            for (int i = 0; i < se->n; i++) {
                y[i] = se->y[i] * (phase ? f[1] : f[which]);
                if (phase)
                    x[i] = se->x[i] * f[0];
            }
            se->y = y;
            if (phase)
                se->x = x;
        }
    }
    static const char *const phys_labels[] = {"DTE (\\mu m)", "DTE rate (\\mu m/s)", "DTE acceleration (\\mu m/s^{2})"};
    const char *yl = phase ? (physical ? phys_labels[1] : "v = dx/dt") : physical ? phys_labels[which] : ylabels[which];
    snprintf(v->ylabel, sizeof v->ylabel, "%s%s", diff ? "\\Delta " : "", yl);
    snprintf(v->xlabel, sizeof v->xlabel, "%s", phase ? (physical ? phys_labels[0] : "x = DTE/b") : "time (mesh periods)");
    td_panel *pa = &v->panel;
    pa->series = v->series;
    pa->nseries = ns;
    pa->legend = ns > 1 || diff;
    if (phase)
        pa->x = (td_axis){NAN, NAN, false, v->xlabel, physical ? "dte_um" : "x"};
    else
        pa->x = (td_axis){lo, hi, false, v->xlabel, "t"};
    pa->y = (td_axis){NAN, NAN, false, v->ylabel, NULL};
    static const char *const what[] = {"displacement", "velocity", "acceleration", "phase plane",
                                       "Poincar\xc3\xa9 map"};
    snprintf(v->title, sizeof v->title, "%s model: %s, mesh periods %.6g to %.6g", model, what[which], lo, hi);
    v->fig.title = v->title;
    v->fig.panels = pa;
    v->fig.npanels = 1;
    snprintf(v->comment, sizeof v->comment,
             "tribodyn explorer: the view on screen (%s)\npreset: %.900s%s\nwindow: mesh periods %.6g to %.6g; "
             "t in mesh periods; %s%s",
             v->title, t->preset_label, tui_params_dirty(t) ? " with edits" : "", lo, hi,
             physical ? "physical units (um, um/s, um/s^2)" : "dimensionless (x = DTE/b, t = omega_n time)",
             diff ? "; the model minus the conventional run" : "");
    v->fig.csv_comment = v->comment;
    return v;
}

/* The view's figure; a stale result is saved as the screen shows it, and
 * its CSV says so (the stale line is not part of the plot). */
static struct tui_png_view *build_view(const tui *t, char *err, size_t err_size)
{
    struct tui_png_view *v = build_data(t, err, err_size);
    char stale[600];
    if (v && tui_stale_reason(t, stale, sizeof stale)) {
        size_t len = strlen(v->comment);
        snprintf(v->comment + len, sizeof v->comment - len, "\n%s", stale);
    }
    return v;
}

/* the figure of the set that shows a film view */
static const char *set_figure(const tui *t)
{
    if (t->view == VIEW_SURFACE)
        return t->surface_pressure ? "pressure-surface" : "film-surface";
    return tui_view_get(t->view)->figure;
}

/* Where p would write the view on screen; false (the message said why) when
 * there is nothing to write. */
static bool png_path(const tui *t, char *path, size_t size, char *why, size_t why_size)
{
    char tag[64];
    if (t->view == VIEW_STIFFNESS || t->view == VIEW_DAMPING || t->view == VIEW_TANGENTIAL) {
        if (!t->have_film || !t->have_cur) {
            snprintf(why, why_size, "no film table yet (r builds it)");
            return false;
        }
        tui_model_tag(&t->params, tag, sizeof tag);
        snprintf(path, size, "figures/%s-%s-%06lx.png", view_stem(t->view), tag, view_key(t));
        return true;
    }
    if (t->view == VIEW_PROFILES) {
        if (!t->have_film) {
            snprintf(why, why_size, "no film table yet (r builds it)");
            return false;
        }
        tui_model_tag(&t->params, tag, sizeof tag);
        snprintf(path, size, "figures/profiles-%s-at-%d-%06lx.png", tag, t->profile_at + 1, view_key(t));
        return true;
    }
    if (own_view(t->view)) {
        if (!t->have_cur) {
            snprintf(why, why_size, "no result to render yet");
            return false;
        }
        tui_model_tag(&t->cur.params, tag, sizeof tag);
        snprintf(path, size, "figures/%s-%s-%06lx.png", view_stem(t->view), tag, view_key(t));
        return true;
    }
    if (t->view == VIEW_SPECTRUM) {
        if (!t->have_cur || !t->have_spectrum) {
            snprintf(why, why_size, "no spectrum for this run");
            return false;
        }
        const char *label, *cmp_tag;
        tui_model_tag(&t->cur.params, tag, sizeof tag);
        if (tui_overlay_spectrum(t, &label, &cmp_tag))
            snprintf(path, size, "figures/spectrum-%s-vs-%s-%06lx.png", tag, cmp_tag, view_key(t));
        else
            snprintf(path, size, "figures/spectrum-%s-%06lx.png", tag, view_key(t));
        return true;
    }
    if (t->view == VIEW_SWEEP) {
        if (!t->have_sweep || !tui_same_params(&t->sweep_params, &t->params)) {
            snprintf(why, why_size, "no sweep of the parameters and model on screen yet: B sweeps them, then p");
            return false;
        }
        tui_model_tag(&t->sweep_params, tag, sizeof tag);
        snprintf(path, size, "figures/sweep-omega-e-%s-%06lx.png", tag, key_of(t, &t->sweep_params, NULL));
        return true;
    }
    if (t->view == VIEW_MAP) {
        if (!t->have_map || !tui_map_current(t)) {
            snprintf(why, why_size, "no map of the parameters and axes on screen yet: M maps them, then p");
            return false;
        }
        tui_model_tag(&t->map_params, tag, sizeof tag);
        char axes[200];
        snprintf(axes, sizeof axes, "%s %s", t->map.spec.x_name, t->map.spec.y_name);
        snprintf(path, size, "figures/map-%s-%06lx.png", tag, key_of(t, &t->map_params, axes));
        return true;
    }
    if (t->view == VIEW_SURFACE && t->surface_img && t->surface_img_pressure == t->surface_pressure) {
        tui_model_tag(&t->params, tag, sizeof tag);
        snprintf(path, size, "figures/%s-3d-%s-%06lx.png", t->surface_pressure ? "pressure" : "film", tag,
                 view_key(t));
        return true;
    }
    const char *name = set_figure(t);
    if (!name || td_figures_find(name) < 0) {
        snprintf(why, why_size, "no figure for this view");
        return false;
    }
    snprintf(path, size, "figures/%s.png", name);
    return true;
}

static void start(tui *t, tui_job_kind kind)
{
    if (!tui_worker_start(&t->worker, kind, &t->params, false))
        tui_set_message(t, true, "cannot start the computation (out of threads)");
}

void tui_render_png_to(tui *t, const char *path)
{
    tui_worker *w = &t->worker;
    if (w->running) {
        tui_set_message(t, true, "busy: render again when the computation is done (or Esc cancels it)");
        return;
    }
    w->png_sweep = NULL;
    w->png_spectrum = w->png_cmp = NULL;
    w->png_map = NULL;
    w->png_image = NULL;
    tui_png_view_free(w->png_view);
    w->png_view = NULL;
    snprintf(w->figure_path, sizeof w->figure_path, "%s", path);
    if (!path[0]) { /* the whole set (P) */
        w->figure = -1;
        start(t, JOB_FIGURES);
        return;
    }
    const td_params *of;
    if (own_view(t->view)) {
        char err[128];
        if (!(w->png_view = build_view(t, err, sizeof err))) {
            tui_set_message(t, true, "p: %s", err);
            return;
        }
        of = &t->cur.params;
    } else if (t->view == VIEW_SPECTRUM) {
        w->png_spectrum = &t->spectrum;
        of = &t->cur.params;
        const char *label, *tag;
        if ((w->png_cmp = tui_overlay_spectrum(t, &label, &tag))) {
            snprintf(w->png_cmp_label, sizeof w->png_cmp_label, "%s", label);
            snprintf(w->png_cmp_tag, sizeof w->png_cmp_tag, "%s", tag);
        }
    } else if (t->view == VIEW_SWEEP) {
        w->png_sweep = &t->sweep;
        w->png_operating_omega_e = tui_sweep_operating_point(t);
        of = &t->sweep_params;
    } else if (t->view == VIEW_MAP) {
        w->png_map = &t->map;
        of = &t->map_params;
    } else if (t->view == VIEW_SURFACE && t->surface_img && t->surface_img_pressure == t->surface_pressure) {
        w->png_image = t->surface_img; /* the image on screen, as rendered */
        of = &t->params;
    } else {
        w->figure = td_figures_find(set_figure(t));
        start(t, JOB_FIGURES);
        return;
    }
    tui_model_label(of, w->png_model, sizeof w->png_model);
    tui_model_tag(of, w->png_tag, sizeof w->png_tag);
    start(t, JOB_PNG);
}

void tui_render_png(tui *t, bool whole_set)
{
    if (t->worker.running) {
        tui_set_message(t, true, "busy: render again when the computation is done (or Esc cancels it)");
        return;
    }
    char path[4200], why[160];
    if (whole_set) {
        /* the set's names are fixed: ask before an earlier set is replaced */
        int n = td_figures_count();
        for (int i = 0; i < n; i++) {
            const td_figure_entry *e = td_figures_entry(i);
            snprintf(path, sizeof path, "figures/%s.png", e->name);
            if (!e->single && !tui_png_request(t, path, true))
                return;
        }
        tui_render_png_to(t, "");
        return;
    }
    if (!png_path(t, path, sizeof path, why, sizeof why)) {
        tui_set_message(t, true, "%s", why);
        return;
    }
    if (tui_png_request(t, path, false))
        tui_render_png_to(t, path);
}

td_status tui_png_view_save(const struct tui_png_view *v, const char *path, double dpi, td_error *err)
{
    return td_plot_save(&v->fig, path, TD_FORMAT_PNG, dpi, true, err);
}

static cairo_status_t write_to(void *closure, const unsigned char *data, unsigned int length)
{
    return fwrite(data, 1, length, closure) == length ? CAIRO_STATUS_SUCCESS : CAIRO_STATUS_WRITE_ERROR;
}

td_status tui_png_image_save(cairo_surface_t *img, const char *path, double dpi, td_error *err)
{
    td_atomic_file af;
    td_status st = td_atomic_open(&af, path, err);
    if (st != TD_OK)
        return st;
    if ((st = td_png_write(img, dpi, write_to, af.f, err)) != TD_OK) {
        td_atomic_abort(&af);
        return st;
    }
    return td_atomic_commit(&af, err);
}
