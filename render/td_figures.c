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
#include "td_surface.h"

/* ---- the data, converted ---- */

/* Histories over the first periods of the run (the transient from rest and
 * the start of the steady state): that is what the paper's Fig. 6 shows. */
#define HISTORY_PERIODS 20

static int history_samples(const td_record *r)
{
    int periods = r->poincare - 1;
    if (periods < 1 || r->samples < 2)
        return r->samples;
    int per = (r->samples - 1) / periods;
    int keep = (periods < HISTORY_PERIODS ? periods : HISTORY_PERIODS) * per + 1;
    return keep < r->samples ? keep : r->samples;
}

/* The steady window starts at this sample / Poincare point. */
static int steady_first_sample(const td_study *s, int model)
{
    const td_record *r = &s->run[model].rec;
    int periods = r->poincare - 1, per = periods > 0 ? (r->samples - 1) / periods : 0;
    return (periods - s->run[model].steady.steady_periods) * per;
}

static int steady_first_point(const td_study *s, int model)
{
    const td_record *r = &s->run[model].rec;
    return r->poincare - s->run[model].steady.steady_periods;
}

/* ---- the figures ---- */

typedef enum { HIST_X, HIST_V, HIST_A } history_kind;

static const double *history_field(const td_record *r, history_kind k)
{
    return k == HIST_X ? r->x : k == HIST_V ? r->v : r->a;
}

static const char *const history_label[] = {"x = DTE / b", "v = dx/dt", "a = d^{2}x/dt^{2}"};
static const char *const history_column[] = {"x", "v", "a"};
static const char *const time_label = "t = \\omega_{n} time";

/* the time axis ends where the shown history ends */
static void history_axis(td_panel *p, const td_record *r)
{
    int n = history_samples(r);
    if (n > 1) {
        p->x.lo = r->t[0];
        p->x.hi = r->t[n - 1];
    }
}

static td_status fig_history(builder *b, int model, history_kind k, const char *title)
{
    const td_record *r = &b->s->run[model].rec;
    td_panel *p = add_panel(b, title, time_label, history_label[k]);
    p->legend = false;
    history_axis(p, r);
    add_series(p, model_label[model], history_column[k], r->t, history_field(r, k), history_samples(r),
               TD_SERIES_LINE)->width = 0.8;
    return TD_OK;
}

static td_status fig_conventional_x(builder *b)
{
    return fig_history(b, CONVENTIONAL, HIST_X, "Conventional model: dynamic transmission error");
}

static td_status fig_conventional_v(builder *b)
{
    return fig_history(b, CONVENTIONAL, HIST_V, "Conventional model: velocity");
}

static td_status fig_conventional_a(builder *b)
{
    return fig_history(b, CONVENTIONAL, HIST_A, "Conventional model: acceleration");
}

/* the whole trajectory thin and light, the steady orbit bold */
static void phase_series(builder *b, td_panel *p, int model, int color, bool with_transient)
{
    const td_record *r = &b->s->run[model].rec;
    int first = steady_first_sample(b->s, model);
    if (with_transient) {
        td_series *t = add_series(p, "from rest", "v_transient", r->x, r->v, first + 1, TD_SERIES_LINE);
        t->width = 0.4;
        t->color = color;
        t->dashed = true;
    }
    td_series *st = add_series(p, with_transient ? "steady state" : model_label[model], "v", r->x + first,
                               r->v + first, r->samples - first, TD_SERIES_LINE);
    st->width = 1.2;
    st->color = color;
}

static td_status fig_conventional_phase(builder *b)
{
    td_panel *p = add_panel(b, "Conventional model: phase plane", "x = DTE / b", "v = dx/dt");
    phase_series(b, p, CONVENTIONAL, 0, true);
    return TD_OK;
}

static void poincare_series(builder *b, td_panel *p, int model, int color, bool with_transient, const char *label)
{
    const td_record *r = &b->s->run[model].rec;
    int first = steady_first_point(b->s, model);
    if (with_transient && first > 1) {
        td_series *t = add_series(p, "transient", "v_transient", r->px + 1, r->pv + 1, first - 1,
                                  TD_SERIES_SCATTER);
        t->width = 1.5;
        t->color = color + 1;
    }
    td_series *st = add_series(p, label, "v", r->px + first, r->pv + first, r->poincare - first,
                               TD_SERIES_SCATTER);
    st->width = 4.0;
    st->color = color;
}

static td_status fig_conventional_poincare(builder *b)
{
    td_panel *p = add_panel(b, "Conventional model: Poincar\xc3\xa9 map (one point per mesh period)", "x = DTE / b",
                            "v = dx/dt");
    poincare_series(b, p, CONVENTIONAL, 0, true, "steady state");
    return TD_OK;
}

/* Figs 10-13: each oil-film case against the conventional model */
static td_status fig_case_histories(builder *b, int model)
{
    b->fig.share_x = true;
    b->fig.rows = 3; /* the paper's panels a, b, c */
    b->fig.cols = 1;
    b->fig.height_pt = 620;
    for (int k = 0; k < 3; k++) {
        td_panel *p = add_panel(b, k == 0 ? model_label[model] : NULL, time_label, history_label[k]);
        history_axis(p, &b->s->run[CONVENTIONAL].rec);
        for (int m = 0; m < 2; m++) {
            int which = m == 0 ? CONVENTIONAL : model;
            const td_record *r = &b->s->run[which].rec;
            td_series *s = add_series(p, model_label[which], m == 0 ? history_column[k] : "film", r->t,
                                      history_field(r, (history_kind)k), history_samples(r), TD_SERIES_LINE);
            s->width = 0.8;
            s->color = m;
            s->dashed = m == 0;
        }
        p->legend = k == 0;
    }
    return TD_OK;
}

static td_status fig_case_phase(builder *b, int model)
{
    td_panel *p = add_panel(b, model_label[model], "x = DTE / b", "v = dx/dt");
    phase_series(b, p, CONVENTIONAL, 0, false);
    p->series[0].dashed = true;
    phase_series(b, p, model, 1, false);
    p->series[0].column = "v_conventional";
    return TD_OK;
}

static td_status fig_case_poincare(builder *b, int model)
{
    td_panel *p = add_panel(b, model_label[model], "x = DTE / b", "v = dx/dt");
    poincare_series(b, p, CONVENTIONAL, 0, false, "conventional");
    p->series[0].width = 7.0;
    p->series[0].column = "v_conventional";
    poincare_series(b, p, model, 1, false, model_label[model]);
    return TD_OK;
}

#define CASE_FIGURES(name, idx)                                                                                  \
    static td_status fig_##name##_histories(builder *b) { return fig_case_histories(b, idx); }                 \
    static td_status fig_##name##_phase(builder *b) { return fig_case_phase(b, idx); }                         \
    static td_status fig_##name##_poincare(builder *b) { return fig_case_poincare(b, idx); }

CASE_FIGURES(stiffness, STIFFNESS)
CASE_FIGURES(normal, NORMAL)
CASE_FIGURES(tangential, TANGENTIAL)
CASE_FIGURES(enhanced, ENHANCED)

/* the film table the film models share */
static const td_model *film_model(const td_study *s)
{
    return &s->model[ENHANCED];
}

/* Fig. 7: pressure (left) and film (right) at A, P and E */
static td_status fig_profiles(builder *b)
{
    const td_model *m = film_model(b->s);
    const td_film_table *t = &m->film;
    int at[3] = {0, 0, t->positions - 1};
    for (int i = 0; i < t->positions; i++)
        if (fabs(t->s_m[i] - m->gear.s_p_m) < fabs(t->s_m[at[1]] - m->gear.s_p_m))
            at[1] = i;
    static const char *const titles[3] = {"approach (A)", "pitch point (P)", "recession (E)"};
    b->fig.rows = 1;
    b->fig.cols = 3;
    b->fig.width_pt = 960;
    b->fig.height_pt = 330;
    b->fig.title = "Pressure and film thickness along the contact";
    /* a flooded grid's long inlet is left out: the paper's window */
    const int j0 = td_film_profile_first(t);
    for (int k = 0; k < 3; k++) {
        int i = at[k], n = t->nodes - j0;
        double *x = scratch_alloc(&b->sc, n), *p = scratch_alloc(&b->sc, n), *h = scratch_alloc(&b->sc, n);
        if (!x || !p || !h)
            return TD_ERR_NOMEM;
        double c = t->half_width_m[i], hscale = c * c / t->radius_m[i];
        for (int j = 0; j < n; j++) {
            x[j] = t->X[j0 + j] * c * 1e6;
            p[j] = t->P[(size_t)i * t->nodes + j0 + j] * t->p_hertz_pa[i] * 1e-9;
            h[j] = t->H[(size_t)i * t->nodes + j0 + j] * hscale * 1e6;
        }
        td_panel *pn = add_panel(b, titles[k], "x (\\mu m)", "p (GPa)");
        pn->y2.label = "h (\\mu m)";
        /* the film in the contact matters; the inlet gap would flatten it */
        double hmax = 0.0;
        for (int j = 0; j < n; j++)
            if (fabs(t->X[j0 + j]) <= 1.0)
                hmax = fmax(hmax, h[j]);
        pn->y2.lo = 0.0;
        pn->y2.hi = 2.0 * hmax;
        pn->legend = k == 0;
        add_series(pn, "pressure", "p_gpa", x, p, n, TD_SERIES_LINE)->width = 1.2;
        td_series *hs = add_series(pn, "film", "h_um", x, h, n, TD_SERIES_LINE);
        hs->axis = 1;
        hs->width = 1.2;
    }
    return TD_OK;
}

static double *loa_values(builder *b, td_pair_quantity q, double **s_mm)
{
    const td_model *m = film_model(b->s);
    int n = m->film.positions;
    double *v = scratch_alloc(&b->sc, n);
    if (!*s_mm)
        *s_mm = scratch_alloc(&b->sc, n);
    if (!v || !*s_mm)
        return NULL;
    td_cycle_pair_along(&m->path, &m->film, q, v, *s_mm);
    return v;
}

static const char *const s_label = "position along the line of action, s (mm from N_{1})";

static td_status loa_figure(builder *b, const char *title, const td_pair_quantity *q, const char *const *labels,
                            const char *const *columns, int nq, const char *ylabel, bool log)
{
    td_panel *p = add_panel(b, title, s_label, ylabel);
    p->y.log = log;
    double *s = NULL;
    for (int k = 0; k < nq; k++) {
        double *v = loa_values(b, q[k], &s);
        if (!v)
            return TD_ERR_NOMEM;
        td_series *sr = add_series(p, labels[k], columns[k], s, v, film_model(b->s)->film.positions,
                                   TD_SERIES_LINE);
        sr->width = 1.2;
        sr->color = k;
    }
    p->legend = nq > 1;
    return TD_OK;
}

static td_status fig_film_stiffness(builder *b)
{
    const td_pair_quantity q[] = {TD_PAIR_K_O};
    const char *const l[] = {"k_{o}"}, *const c[] = {"k_o_n_per_m"};
    return loa_figure(b, "Oil film normal stiffness per tooth pair", q, l, c, 1, "k_{o} (N/m)", false);
}

static td_status fig_film_normal_damping(builder *b)
{
    const td_pair_quantity q[] = {TD_PAIR_C_NO};
    const char *const l[] = {"c_{no}"}, *const c[] = {"c_no_n_s_per_m"};
    return loa_figure(b, "Oil film normal damping per tooth pair (compression time = the step between positions)",
                      q, l, c, 1, "c_{no} (N s/m)", false);
}

static td_status fig_stiffness_loa(builder *b)
{
    const td_pair_quantity q[] = {TD_PAIR_K_G, TD_PAIR_K_O, TD_PAIR_K};
    const char *const l[] = {"teeth, k_{g}", "oil film, k_{o}", "combined, k_{m}"};
    const char *const c[] = {"k_g_n_per_m", "k_o_n_per_m", "k_m_n_per_m"};
    return loa_figure(b, "Mesh, oil film and combined stiffness per tooth pair", q, l, c, 3, "stiffness (N/m)", true);
}

static td_status fig_damping_loa(builder *b)
{
    const td_pair_quantity q[] = {TD_PAIR_C_G, TD_PAIR_C_NO, TD_PAIR_C_M};
    const char *const l[] = {"mesh, c_{g}", "oil film, c_{no}", "combined, c_{m}"};
    const char *const c[] = {"c_g_n_s_per_m", "c_no_n_s_per_m", "c_m_n_s_per_m"};
    return loa_figure(b, "Mesh, oil film and combined normal damping per tooth pair", q, l, c, 3,
                      "damping (N s/m)", true);
}

static td_status fig_tangential_loa(builder *b)
{
    const td_pair_quantity q[] = {TD_PAIR_C_TO};
    const char *const l[] = {"c_{to}"}, *const c[] = {"c_to_n_s_per_m"};
    return loa_figure(b, "Oil film tangential damping per tooth pair", q, l, c, 1, "c_{to} (N s/m)", false);
}

/* the summed mesh stiffness over one mesh cycle, for each stiffness model */
static td_status fig_stiffness_models(builder *b)
{
    td_panel *p = add_panel(b, "Mesh stiffness over one mesh cycle", "mesh cycle phase", "k_{mesh} (N/m)");
    static const char *const labels[] = {"Ishikawa (the paper)", "ISO 6336-1 method B", "potential energy"};
    static const char *const columns[] = {"k_ishikawa_n_per_m", "k_iso6336_n_per_m", "k_potential_n_per_m"};
    for (int m = 0; m < b->s->stiffness_built; m++) {
        const td_model *md = &b->s->stiffness[m];
        const td_cycle *cy = &md->cycle;
        int n = cy->grid.nodes;
        double *k = scratch_alloc(&b->sc, n);
        if (!k)
            return TD_ERR_NOMEM;
        for (int i = 0; i < n; i++)
            k[i] = cy->k[i] * md->scaling.k_ref_n_per_m;
        td_series *s = add_series(p, labels[m], columns[m], cy->grid.x, k, n, TD_SERIES_LINE);
        s->width = 1.2;
        s->color = m;
    }
    return TD_OK;
}

td_status td_film_surface_make(const td_film_table *t, bool pressure, td_film_surface *f, td_error *err)
{
    memset(f, 0, sizeof *f);
    int first = -1, last = -1;
    for (int j = 0; j < t->nodes; j++)
        if (fabs(t->X[j]) <= 1.5) {
            if (first < 0)
                first = j;
            last = j;
        }
    if (first < 0 || t->positions < 2)
        return td_fail(err, TD_ERR_INVALID, "the film table has no contact zone to draw");
    /* about 240 columns are plenty for the eye */
    int stride = (last - first) / 240 + 1, nx = (last - first) / stride + 1, ny = t->positions;
    f->mem = malloc(((size_t)nx + (size_t)ny + (size_t)nx * (size_t)ny) * sizeof *f->mem);
    if (!f->mem)
        return td_fail(err, TD_ERR_NOMEM, "out of memory for the surface");
    double *x = f->mem, *y = x + nx, *z = y + ny;
    for (int i = 0; i < nx; i++)
        x[i] = t->X[first + i * stride];
    for (int j = 0; j < ny; j++) {
        y[j] = t->s_m[j] * 1e3;
        if (j > 0 && y[j] <= y[j - 1])
            y[j] = y[j - 1] + 1e-6;
        double c = t->half_width_m[j], hscale = c * c / t->radius_m[j];
        for (int i = 0; i < nx; i++) {
            size_t k = (size_t)j * t->nodes + first + i * stride;
            z[(size_t)j * nx + i] = pressure ? t->P[k] * t->p_hertz_pa[j] * 1e-9 : t->H[k] * hscale * 1e6;
        }
    }
    f->s = (td_surface){
        .nx = nx,
        .ny = ny,
        .x = x,
        .y = y,
        .z = z,
        .title = pressure ? "Pressure along the mesh cycle" : "Film thickness along the mesh cycle",
        .xlabel = "x / b_{H}",
        .ylabel = "s (mm)",
        .zlabel = pressure ? "p (GPa)" : "h (\\mu m)",
    };
    return TD_OK;
}

void td_film_surface_free(td_film_surface *f)
{
    free(f->mem);
    f->mem = NULL;
}

/* 3-D: p or h over (x/c, s) */
static td_status surface_figure(builder *b, bool pressure)
{
    if (td_film_surface_make(&film_model(b->s)->film, pressure, &b->fsurf, NULL) != TD_OK)
        return TD_ERR_INVALID;
    b->is_surface = true;
    b->surf = b->fsurf.s;
    return TD_OK;
}

static td_status fig_pressure_surface(builder *b) { return surface_figure(b, true); }
static td_status fig_film_surface(builder *b) { return surface_figure(b, false); }

/* ---- the table of figures ---- */

typedef struct {
    td_figure_entry e;
    td_status (*build)(builder *);
} figure_def;

static const figure_def defs[] = {
    {{"conventional-displacement", "conventional model: dynamic transmission error from rest (Fig. 6a)", false, false, false},
     fig_conventional_x},
    {{"conventional-velocity", "conventional model: velocity (Fig. 6b)", false, false, false}, fig_conventional_v},
    {{"conventional-acceleration", "conventional model: acceleration (Fig. 6c)", false, false, false}, fig_conventional_a},
    {{"conventional-phase-plane", "conventional model: phase plane, transient and steady orbit (Fig. 6d)", false, false, false},
     fig_conventional_phase},
    {{"conventional-poincare", "conventional model: Poincare map (Fig. 6e)", false, false, false}, fig_conventional_poincare},
    {{"pressure-film-profiles", "pressure and film thickness at approach, pitch and recession (Fig. 7)", false, false, false},
     fig_profiles},
    {{"oil-film-stiffness-along-loa", "oil film normal stiffness along the line of action (Fig. 8a)", false, false, false},
     fig_film_stiffness},
    {{"oil-film-normal-damping-along-loa", "oil film normal damping along the line of action (Fig. 8b)", false, false, false},
     fig_film_normal_damping},
    {{"stiffness-along-loa", "mesh, oil film and combined stiffness along the line of action (Fig. 9a)", false, false, false},
     fig_stiffness_loa},
    {{"normal-damping-along-loa", "mesh, oil film and combined normal damping (Fig. 9b)", false, false, false}, fig_damping_loa},
    {{"tangential-damping-along-loa", "oil film tangential damping along the line of action (Fig. 9c)", false, false, false},
     fig_tangential_loa},
    {{"stiffness-vs-conventional-histories", "film stiffness vs conventional: x, v and a histories (Fig. 10a-c)", false, false, false},
     fig_stiffness_histories},
    {{"stiffness-vs-conventional-phase-plane", "film stiffness vs conventional: steady orbits (Fig. 10)", false, false, false},
     fig_stiffness_phase},
    {{"stiffness-vs-conventional-poincare", "film stiffness vs conventional: Poincare maps (Fig. 10)", false, false, false},
     fig_stiffness_poincare},
    {{"normal-damping-vs-conventional-histories", "normal damping vs conventional: x, v and a histories (Fig. 11a-c)", false, false, false},
     fig_normal_histories},
    {{"normal-damping-vs-conventional-phase-plane", "normal damping vs conventional: steady orbits (Fig. 11)", false, false, false},
     fig_normal_phase},
    {{"normal-damping-vs-conventional-poincare", "normal damping vs conventional: Poincare maps (Fig. 11)", false, false, false},
     fig_normal_poincare},
    {{"tangential-damping-vs-conventional-histories", "tangential damping vs conventional: x, v and a histories (Fig. 12a-c)", false, false, false},
     fig_tangential_histories},
    {{"tangential-damping-vs-conventional-phase-plane",
      "tangential damping vs conventional: steady orbits (Fig. 12)", false, false, false},
     fig_tangential_phase},
    {{"tangential-damping-vs-conventional-poincare", "tangential damping vs conventional: Poincare maps (Fig. 12)", false, false, false},
     fig_tangential_poincare},
    {{"enhanced-vs-conventional-histories", "enhanced (all three terms) vs conventional: x, v and a histories (Fig. 13a-c)", false, false, false},
     fig_enhanced_histories},
    {{"enhanced-vs-conventional-phase-plane", "enhanced vs conventional: steady orbits (Fig. 13)", false, false, false},
     fig_enhanced_phase},
    {{"enhanced-vs-conventional-poincare", "enhanced vs conventional: Poincare maps (Fig. 13)", false, false, false},
     fig_enhanced_poincare},
    {{"mesh-stiffness-models", "mesh stiffness over one cycle: Ishikawa, ISO 6336, potential energy", false, false, false},
     fig_stiffness_models},
    {{"pressure-surface", "3-D: pressure over the contact and the mesh position", false, false, false}, fig_pressure_surface},
    {{"film-surface", "3-D: film thickness over the contact and the mesh position", false, false, false}, fig_film_surface},
    {{"bifurcation-omega-e", "beyond the paper: Poincare points sweeping the speed up and down", true, false, false},
     fig_bifurcation},
    {{"frequency-response-omega-e", "beyond the paper: first-harmonic amplitude, up and down sweeps", true, false, false},
     fig_frequency_response},
    {{"frequency-response-vs-conventional",
      "beyond the paper: enhanced vs conventional frequency response (p-p of x), up and down, and the difference "
      "in %",
      true, true, false},
     fig_compare},
    {{"spectrum-conventional", "beyond the paper: spectrum of the steady DTE in mesh orders", true, false, false}, fig_spectrum},
    {{"basin-of-attraction", "beyond the paper: basins of attraction where up and down sweeps differ", true, false, false},
     fig_basin},
    {{"map-omega-e-f-m",
      "beyond the paper: impact regime and amplitude over omega_e and f_m (conventional model), the operating point "
      "marked, hysteresis hatched",
      true, false, true},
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

/* Builds b's figure with `build` and writes it to path (and its CSV). */
static td_status build_and_save(builder *b, td_status (*build)(builder *), const char *name, const char *path,
                                td_format fmt, double dpi, td_error *err)
{
    td_status st = build(b);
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
        int w = (int)lround(640.0 * dpi / 72.0), h = (int)lround(480.0 * dpi / 72.0);
        st = td_surface_save(&b->surf, path, fmt, w, h, true, err);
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
                        : td_basin_write_csv(csv, &b->s->basin, "basins of attraction (tribodyn figures)", err);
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
                              td_format fmt, double dpi, char *path, size_t path_size, td_error *err)
{
    if (fmt == TD_FORMAT_AUTO)
        fmt = TD_FORMAT_PNG;
    int n = snprintf(path, path_size, "%s/%s.%s", dir, name, td_format_extension(fmt));
    if (n < 0 || (size_t)n >= path_size)
        return td_fail(err, TD_ERR_IO, "figure %s: the path in %.200s... is too long (%d characters; at most %zu)",
                       name, dir, n, path_size - 1);
    builder *b = calloc(1, sizeof *b);
    if (!b)
        return td_fail(err, TD_ERR_NOMEM, "figure %s: out of memory", name);
    *b = *fill;
    td_status st = build_and_save(b, build, name, path, fmt, dpi, err);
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

td_status td_figures_write(const td_study *s, int i, const char *dir, td_format fmt, double dpi, char *path,
                           size_t path_size, td_error *err)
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
    const builder fill = {.s = s, .sweep = &s->sweep, .spectrum = &s->spectrum, .map = defs[i].e.map ? &s->map : NULL,
                          .mark_x = s->map_x, .mark_y = s->map_y, .mark_label = mark};
    return write_figure(&fill, defs[i].build, defs[i].e.name, dir, fmt, dpi, path, path_size, err);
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
                          .cmp_tag = cmp_tag};
    return write_figure(&fill, fig_spectrum, name, dir, fmt, dpi, path, path_size, err);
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

td_status td_figures_write_sweep(const td_sweep_result *r, const char *model, const char *tag, const char *dir,
                                 td_format fmt, double dpi, char *path, size_t path_size, td_error *err)
{
    if (!plain_tag(tag))
        return td_fail(err, TD_ERR_INVALID, "sweep figure: a model tag must be letters, digits and '-'");
    if (r->param.kind != TD_SWEEP_OMEGA_E)
        return td_fail(err, TD_ERR_INVALID, "sweep figure: the sweep is over %s, not omega_e", r->param.name);
    char name[256];
    snprintf(name, sizeof name, "sweep-omega-e-%s", tag);
    const builder fill = {.sweep = r, .model = model, .tag = tag};
    return write_figure(&fill, fig_sweep_pair, name, dir, fmt, dpi, path, path_size, err);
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
    const builder fill = {.map = m, .mark_x = mark[0], .mark_y = mark[1], .mark_label = "Table 1 operating point"};
    return write_figure(&fill, fig_map, name, dir, fmt, dpi, path, path_size, err);
}

typedef struct {
    const td_study *s;
    const bool *want;
    const char *dir;
    td_format fmt;
    double dpi;
    const atomic_int *cancel; /* set by another thread (Esc) or a signal handler */
    td_figure_done *done;
    atomic_int next, failed;
} set_work;

static void *set_thread(void *arg)
{
    set_work *w = arg;
    for (int i; (i = atomic_fetch_add(&w->next, 1)) < NFIG;) {
        if (w->want && !w->want[i])
            continue;
        if (atomic_load(&w->failed) || (w->cancel && atomic_load(w->cancel)))
            break;
        td_figure_done *d = &w->done[i];
        double t0 = td_now_ms();
        d->status = td_figures_write(w->s, i, w->dir, w->fmt, w->dpi, d->path, sizeof d->path, &d->err);
        d->ms = td_now_ms() - t0;
        d->written = d->status == TD_OK;
        if (d->status != TD_OK)
            atomic_store(&w->failed, 1);
    }
    return NULL;
}

td_status td_figures_write_set(const td_study *s, const bool *want, const char *dir, td_format fmt, double dpi,
                               int threads, const atomic_int *cancel, td_figure_done *done, td_error *err)
{
    set_work w = {.s = s, .want = want, .dir = dir, .fmt = fmt, .dpi = dpi, .cancel = cancel, .done = done};
    atomic_init(&w.next, 0);
    atomic_init(&w.failed, 0);
    memset(done, 0, (size_t)NFIG * sizeof *done);
    if (threads <= 0)
        threads = sysconf(_SC_NPROCESSORS_ONLN) > 1 ? 2 : 1;
    pthread_t helper;
    bool threaded = threads > 1 && pthread_create(&helper, NULL, set_thread, &w) == 0;
    set_thread(&w);
    if (threaded)
        pthread_join(helper, NULL);
    for (int i = 0; i < NFIG; i++)
        if ((!want || want[i]) && done[i].status != TD_OK) {
            if (err)
                *err = done[i].err;
            return done[i].status;
        }
    if (cancel && *cancel)
        return td_fail(err, TD_ERR_CANCELLED, "figures cancelled");
    return TD_OK;
}
