/* The response figures: the histories, phase planes and Poincare maps of
 * the conventional model (the paper's Fig. 6) and of each film case
 * against it (Figs 10-13), as composites and as single panels. */
#include "td_figures_internal.h"

/* ---- the data, converted ---- */

/* Histories over the first periods of the run (the transient from rest and
 * the start of the steady state): that is what the paper's Fig. 6 shows. */
#define HISTORY_PERIODS 20
/* where the transients of two models part: the composites' close-up */
#define START_PERIODS 5

static int samples_per_period(const td_record *r)
{
    int periods = r->poincare - 1;
    return periods > 0 && r->samples > 1 ? (r->samples - 1) / periods : 0;
}

static int history_samples(const td_record *r)
{
    int periods = r->poincare - 1, per = samples_per_period(r);
    if (per < 1)
        return r->samples;
    int keep = (periods < HISTORY_PERIODS ? periods : HISTORY_PERIODS) * per + 1;
    return keep < r->samples ? keep : r->samples;
}

/* The steady window starts at this sample / Poincare point. */
static int steady_first_sample(const td_study *s, int model)
{
    const td_record *r = &s->run[model].rec;
    int periods = r->poincare - 1;
    return (periods - s->run[model].steady.steady_periods) * samples_per_period(r);
}

static int steady_first_point(const td_study *s, int model)
{
    const td_record *r = &s->run[model].rec;
    return r->poincare - s->run[model].steady.steady_periods;
}

int response_orbit_samples(const td_study *s, int model)
{
    const td_record *r = &s->run[model].rec;
    int first = steady_first_sample(s, model), left = r->samples - first;
    int p = s->run[model].steady.period, n = p * samples_per_period(r) + 1;
    /* no period found: the whole steady window, which is what there is */
    return p > 0 && n <= left ? n : left;
}

/* ---- how each model is drawn: the same in every figure ---- */

/* CSV names (x_<tag>); the conventional model is the reference */
static const char *const model_tag[] = {"conventional", "stiffness", "normal_damping", "tangential_damping",
                                        "enhanced"};
/* in a panel's tag, beside its letter */
static const char *const model_short[] = {"conventional", "film stiffness", "normal damping", "tangential damping",
                                          "enhanced"};
/* Okabe-Ito indices: black for the reference, a colour of its own per film case */
static const int model_color[] = {6, 0, 1, 2, 3};
#define TRANSIENT_COLOR 5 /* sky blue: light in greyscale too */
#define LINE_WIDTH 0.8

/* The reference solid and black underneath, the film case dashed in
 * colour on top: where the curves coincide the black shows through the
 * gaps of the dashes, so neither hides the other (in greyscale too). */
static void line_style(td_series *se, int model)
{
    se->color = model_color[model];
    se->width = LINE_WIDTH;
    se->dash = model == CONVENTIONAL ? TD_DASH_SOLID : TD_DASH_DASHED;
    se->dashed = model != CONVENTIONAL;
}

typedef enum { HIST_X, HIST_V, HIST_A } history_kind;

static const double *history_field(const td_record *r, history_kind k)
{
    return k == HIST_X ? r->x : k == HIST_V ? r->v : r->a;
}

static const char *const history_label[] = {"x = DTE / b", "v = dx/dt", "a = d^{2}x/dt^{2}"};
static const char *const delta_label[] = {"\\Delta x", "\\Delta v", "\\Delta a"};
static const char *const history_column[] = {"x", "v", "a"};
static const char *const delta_column[] = {"delta_x", "delta_v", "delta_a"};
static const char *const history_unit[] = {"dimensionless: x = DTE / b (b: half the backlash)",
                                           "dimensionless: v = dx/dt (t = omega_n time)",
                                           "dimensionless: a = d2x/dt2 (t = omega_n time)"};
static const char *const delta_unit[] = {"dimensionless: x of the model minus x conventional, sample by sample",
                                         "dimensionless: v of the model minus v conventional, sample by sample",
                                         "dimensionless: a of the model minus a conventional, sample by sample"};
static const char *const time_label = "t = \\omega_{n} time";

/* Where the two records' sample times agree (they do: the same periods and
 * samples per period), the model's samples as they are; otherwise the
 * model's field interpolated linearly onto the conventional model's times
 * (NaN outside its run), and *interpolated says so. */
static const double *on_reference_times(builder *b, int model, history_kind k, bool *interpolated)
{
    const td_record *c = &b->s->run[CONVENTIONAL].rec, *r = &b->s->run[model].rec;
    const double *y = history_field(r, k);
    bool same = r->samples == c->samples;
    for (int i = 0; same && i < c->samples; i++)
        same = fabs(r->t[i] - c->t[i]) <= 1e-12 * (1.0 + fabs(c->t[i]));
    if (same)
        return y;
    *interpolated = true;
    double *out = scratch_alloc(&b->sc, c->samples);
    if (!out)
        return y;
    int j = 0;
    for (int i = 0; i < c->samples; i++) {
        double t = c->t[i];
        while (j + 1 < r->samples && r->t[j + 1] < t)
            j++;
        if (r->samples < 2 || t < r->t[0] || t > r->t[r->samples - 1])
            out[i] = NAN;
        else {
            double h = r->t[j + 1] - r->t[j], u = h > 0 ? (t - r->t[j]) / h : 0.0;
            out[i] = y[j] + u * (y[j + 1] - y[j]);
        }
    }
    return out;
}

/* A number as markup, 3.2×10^{-3} rather than 3.2e-03. */
static void number_markup(double v, char *buf, size_t size)
{
    if (v == 0.0 || !isfinite(v)) {
        snprintf(buf, size, "0");
        return;
    }
    int e = (int)floor(log10(fabs(v)));
    double m = v / pow(10.0, e);
    if (fabs(m) >= 9.95) { /* 9.96 rounds to 10.0 */
        m /= 10;
        e++;
    }
    if (e >= -2 && e <= 2)
        snprintf(buf, size, "%.*f", e >= 1 ? 0 : 1 - e, v);
    else
        snprintf(buf, size, "%.1f\\times{}10^{%d}", m, e);
}

/* ---- panels ---- */

/* the time axis ends where the shown samples end */
static void time_axis(td_panel *p, const td_record *r, int first, int n)
{
    p->x.column = "t";
    if (n > 1) {
        p->x.lo = r->t[first];
        p->x.hi = r->t[first + n - 1];
    }
}

/* x, v or a of the models over samples [first, first + n) of the
 * conventional model's times; quantity names the CSV columns */
static void history_panel(builder *b, td_panel *p, const int *models, int nmodels, history_kind k, int first, int n,
                          const char *quantity, bool *interpolated)
{
    const td_record *c = &b->s->run[CONVENTIONAL].rec;
    time_axis(p, c, first, n);
    int k_panel = (int)(p - b->panel);
    for (int j = 0; j < nmodels; j++) {
        int m = models[j];
        const double *y = m == CONVENTIONAL ? history_field(c, k) : on_reference_times(b, m, k, interpolated);
        /* the conventional model's t for every series: one time column in the CSV */
        td_series *se = add_series(p, model_label[m], column_of(b, k_panel, p->nseries, quantity, model_tag[m]),
                                   c->t + first, y + first, n, TD_SERIES_LINE);
        line_style(se, m);
        se->unit = history_unit[k];
    }
}

/* Model minus conventional, sample by sample, over the history window;
 * the tag says its largest size (a note inside would cover the transient's
 * peaks, which reach the top of the panel). letter: "(f)". The model is
 * the one of the legend in (a); a tag naming it does not fit a cell. */
static void delta_panel(builder *b, td_panel *p, int model, history_kind k, const char *letter, bool *interpolated)
{
    const td_record *c = &b->s->run[CONVENTIONAL].rec;
    int n = history_samples(c);
    time_axis(p, c, 0, n);
    p->legend = false;
    const double *y = on_reference_times(b, model, k, interpolated), *yc = history_field(c, k);
    double *d = scratch_alloc(&b->sc, n);
    if (!d)
        return;
    double big = 0;
    for (int i = 0; i < n; i++) {
        d[i] = y[i] - yc[i];
        if (isfinite(d[i]) && fabs(d[i]) > big)
            big = fabs(d[i]);
    }
    int k_panel = (int)(p - b->panel);
    td_series *se = add_series(p, NULL, column_of(b, k_panel, 0, delta_column[k], model_tag[model]), c->t, d, n,
                               TD_SERIES_LINE);
    se->color = model_color[model];
    se->width = LINE_WIDTH;
    se->dash = TD_DASH_SOLID;
    se->unit = delta_unit[k];
    char num[64];
    number_markup(big, num, sizeof num);
    snprintf(b->title[k_panel], sizeof b->title[k_panel], "%s max |%s| = %s", letter, delta_label[k], num);
    p->tag = b->title[k_panel];
}

/* The transient from rest drawn in a phase plane: the history window's
 * (the first HISTORY_PERIODS mesh periods, by which the orbit has settled
 * onto the steady one at the paper's cases), up to the steady window */
static int transient_samples(const td_study *s, int m)
{
    int steady = steady_first_sample(s, m) + 1, shown = history_samples(&s->run[m].rec);
    return shown < steady ? shown : steady;
}

/* One steady period per model (n mesh periods for a period-n orbit), thin
 * and in the model's style, so that two orbits read apart; the transient
 * from rest, when asked for, thin and light beneath, named as such. */
static void phase_panel(builder *b, td_panel *p, const int *models, int nmodels, bool with_transient)
{
    /* one x column per series (each model has its own x), in the order of the series */
    p->x.column = "x";
    int k_panel = (int)(p - b->panel);
    for (int j = 0; j < nmodels && with_transient; j++) {
        int m = models[j];
        const td_record *r = &b->s->run[m].rec;
        td_series *t = add_series(p, "transient from rest", column_of(b, k_panel, p->nseries, "v_transient",
                                                                      model_tag[m]),
                                  r->x, r->v, transient_samples(b->s, m), TD_SERIES_LINE);
        t->x_column = x_column_of(b, k_panel, p->nseries - 1, "x_transient", model_tag[m]);
        t->width = 0.35;
        t->color = TRANSIENT_COLOR;
        t->dash = TD_DASH_SOLID;
        t->unit = history_unit[HIST_V];
    }
    for (int j = 0; j < nmodels; j++) {
        int m = models[j];
        const td_record *r = &b->s->run[m].rec;
        int first = steady_first_sample(b->s, m);
        td_series *se = add_series(p, with_transient ? "steady orbit" : model_label[m],
                                   column_of(b, k_panel, p->nseries, "v_orbit", model_tag[m]), r->x + first,
                                   r->v + first, response_orbit_samples(b->s, m), TD_SERIES_LINE);
        se->x_column = x_column_of(b, k_panel, p->nseries - 1, "x_orbit", model_tag[m]);
        line_style(se, m);
        se->width = with_transient ? 1.0 : LINE_WIDTH;
        se->unit = history_unit[HIST_V];
    }
}

/* The detected periods in the panel's tag, above the frame where it
 * covers no point: "(e) period 1, both models", "(e) period 1
 * (conventional), 2 (normal damping)", "(d) steady orbit: period 1";
 * letter NULL for a figure of one panel. */
static void period_tag(builder *b, td_panel *p, const int *models, int nmodels, const char *letter, const char *what)
{
    int k_panel = (int)(p - b->panel);
    char *tag = b->title[k_panel];
    size_t size = sizeof b->title[k_panel];
    int first = b->s->run[models[0]].steady.period;
    bool same = true;
    for (int j = 1; j < nmodels; j++)
        same = same && b->s->run[models[j]].steady.period == first;
    int used = snprintf(tag, size, "%s%s%s", letter ? letter : "", letter ? " " : "", what ? what : "");
    if (same) {
        const char *both = nmodels > 1 ? ", both models" : "";
        if (first > 0)
            snprintf(tag + used, size - (size_t)used, "period %d%s", first, both);
        else
            snprintf(tag + used, size - (size_t)used, "no period found%s", both);
    } else
        for (int j = 0; j < nmodels && used >= 0 && (size_t)used < size; j++) {
            int per = b->s->run[models[j]].steady.period, w;
            const char *sep = j ? ", " : "";
            if (per > 0)
                w = snprintf(tag + used, size - (size_t)used, "%s%s%d (%s)", sep, j ? "" : "period ", per,
                             model_short[models[j]]);
            else
                w = snprintf(tag + used, size - (size_t)used, "%sno period found (%s)", sep, model_short[models[j]]);
            used = w < 0 ? -1 : used + w;
        }
    p->tag = tag;
}

/* The limits of a Poincare panel, the same for every model in it: the box
 * of its points, but at least 2 % of the steady orbits' span (or 1e-3 of
 * the values' size), so that a difference of 1e-4 between two models looks
 * like 1e-4 against the motion and not like a spread; widened so that no
 * marker of size up to marker_pt is cut by the frame. */
#define POINCARE_MIN_SPAN 0.02
#define POINCARE_AIR 0.06 /* of the axis, each side: the points clear of the frame */
void response_poincare_limits(builder *b, td_panel *p, const int *models, int nmodels, double marker_pt)
{
    double box[2][2] = {{INFINITY, -INFINITY}, {INFINITY, -INFINITY}};
    double orbit[2][2] = {{INFINITY, -INFINITY}, {INFINITY, -INFINITY}};
    for (int j = 0; j < p->nseries; j++)
        for (int i = 0; i < p->series[j].n; i++) {
            double q[2] = {p->series[j].x[i], p->series[j].y[i]};
            for (int a = 0; a < 2; a++)
                if (isfinite(q[a])) {
                    box[a][0] = fmin(box[a][0], q[a]);
                    box[a][1] = fmax(box[a][1], q[a]);
                }
        }
    for (int j = 0; j < nmodels; j++) {
        const td_record *r = &b->s->run[models[j]].rec;
        for (int i = steady_first_sample(b->s, models[j]); i < r->samples; i++) {
            double q[2] = {r->x[i], r->v[i]};
            for (int a = 0; a < 2; a++)
                if (isfinite(q[a])) {
                    orbit[a][0] = fmin(orbit[a][0], q[a]);
                    orbit[a][1] = fmax(orbit[a][1], q[a]);
                }
        }
    }
    /* the data area of a panel of this grid, roughly: the page cell less its axes */
    double page_w, page_h;
    td_plot_page_size(&b->fig, &page_w, &page_h);
    int rows = b->fig.rows > 0 ? b->fig.rows : 1, cols = b->fig.cols > 0 ? b->fig.cols : 1;
    double area[2] = {fmax(page_w / cols - 60.0, 40.0), fmax(page_h / rows - 45.0, 30.0)};
    td_axis *axis[2] = {&p->x, &p->y};
    for (int a = 0; a < 2; a++) {
        if (!(box[a][0] <= box[a][1]))
            continue; /* no points: the engine's "no data" */
        double span = box[a][1] - box[a][0];
        double orbit_span = orbit[a][0] <= orbit[a][1] ? orbit[a][1] - orbit[a][0] : 0.0;
        double size = fmax(fabs(box[a][0]), fabs(box[a][1]));
        double min_span = fmax(POINCARE_MIN_SPAN * orbit_span, 1e-3 * size);
        if (!(min_span > 0))
            min_span = 1e-3;
        span = fmax(span, min_span);
        /* the markers' half size plus a point of air, as a share of the data area */
        double frac = fmin(0.3, (0.5 * marker_pt + 1.5) / area[a] + POINCARE_AIR);
        double total = span / (1.0 - 2.0 * frac), mid = 0.5 * (box[a][0] + box[a][1]);
        axis[a]->lo = mid - 0.5 * total;
        axis[a]->hi = mid + 0.5 * total;
    }
}

#define MARKER_REFERENCE 5.5
#define MARKER_CASE 3.5
#define MARKER_TRANSIENT 1.6

/* The steady points of each model, the conventional larger and filled
 * underneath, a film case's as rings on top; the transient points, when
 * asked for, small and light. */
static void poincare_panel(builder *b, td_panel *p, const int *models, int nmodels, bool with_transient,
                           const char *letter)
{
    p->x.column = "px";
    int k_panel = (int)(p - b->panel);
    for (int j = 0; j < nmodels && with_transient; j++) {
        int m = models[j];
        const td_record *r = &b->s->run[m].rec;
        int first = steady_first_point(b->s, m);
        if (first > 1) {
            td_series *t = add_series(p, "transient from rest", column_of(b, k_panel, p->nseries, "pv_transient",
                                                                          model_tag[m]),
                                      r->px + 1, r->pv + 1, first - 1, TD_SERIES_SCATTER);
            t->x_column = x_column_of(b, k_panel, p->nseries - 1, "px_transient", model_tag[m]);
            t->width = MARKER_TRANSIENT;
            t->color = TRANSIENT_COLOR;
            t->marker = TD_MARKER_CIRCLE;
            t->unit = history_unit[HIST_V];
        }
    }
    for (int j = 0; j < nmodels; j++) {
        int m = models[j];
        const td_record *r = &b->s->run[m].rec;
        int first = steady_first_point(b->s, m);
        td_series *se = add_series(p, with_transient ? "steady state" : model_label[m],
                                   column_of(b, k_panel, p->nseries, "pv", model_tag[m]), r->px + first,
                                   r->pv + first, r->poincare - first, TD_SERIES_SCATTER);
        se->x_column = x_column_of(b, k_panel, p->nseries - 1, "px", model_tag[m]);
        se->color = model_color[m];
        se->width = m == CONVENTIONAL ? MARKER_REFERENCE : MARKER_CASE;
        se->marker = m == CONVENTIONAL ? TD_MARKER_CIRCLE : TD_MARKER_RING;
        se->unit = history_unit[HIST_V];
    }
    period_tag(b, p, models, nmodels, letter, nmodels > 1 ? NULL : "steady state: ");
    response_poincare_limits(b, p, models, nmodels, MARKER_REFERENCE);
}

/* ---- Fig. 6: the conventional model ---- */

static const int conventional_only[] = {CONVENTIONAL};

static td_status fig_history(builder *b, history_kind k, const char *title)
{
    const td_record *r = &b->s->run[CONVENTIONAL].rec;
    td_panel *p = add_panel(b, title, time_label, history_label[k]);
    p->legend = false;
    bool interpolated = false;
    history_panel(b, p, conventional_only, 1, k, 0, history_samples(r), history_column[k], &interpolated);
    return TD_OK;
}

td_status fig_conventional_x(builder *b)
{
    return fig_history(b, HIST_X, "Conventional model: dynamic transmission error");
}

td_status fig_conventional_v(builder *b)
{
    return fig_history(b, HIST_V, "Conventional model: velocity");
}

td_status fig_conventional_a(builder *b)
{
    return fig_history(b, HIST_A, "Conventional model: acceleration");
}

static td_status conventional_phase(builder *b, const char *letter)
{
    td_panel *p = add_panel(b, "Conventional model: phase plane", "x = DTE / b", "v = dx/dt");
    phase_panel(b, p, conventional_only, 1, true);
    period_tag(b, p, conventional_only, 1, letter, "steady orbit: ");
    return TD_OK;
}

static td_status conventional_poincare(builder *b, const char *letter)
{
    td_panel *p = add_panel(b, "Conventional model: Poincar\xc3\xa9 map (one point per mesh period)", "x = DTE / b",
                            "v = dx/dt");
    poincare_panel(b, p, conventional_only, 1, true, letter);
    return TD_OK;
}

td_status fig_conventional_phase(builder *b)
{
    return conventional_phase(b, NULL);
}

td_status fig_conventional_poincare(builder *b)
{
    return conventional_poincare(b, NULL);
}

/* As the paper's Fig. 6a-e: the histories from rest down the left, the
 * phase plane and the Poincare map on the right, an empty cell below them. */
td_status fig_conventional_response(builder *b)
{
    b->fig.rows = 3;
    b->fig.cols = 2;
    b->fig.width_pt = TD_JOURNAL_DOUBLE_PT;
    b->fig.height_pt = 0.62 * TD_JOURNAL_MAX_HEIGHT_PT;
    b->fig.title = "Conventional model: the response from rest"; /* with --titles */
    /* row-major cells: (a) (d) / (b) (e) / (c) - */
    static const char *const left[] = {"(a)", "(b)", "(c)"};
    for (int row = 0; row < 3; row++) {
        fig_history(b, (history_kind)row, NULL);
        b->panel[b->fig.npanels - 1].tag = left[row];
        if (row == 0)
            conventional_phase(b, "(d)");
        else if (row == 1)
            conventional_poincare(b, "(e)");
        if (row < 2) /* with --titles: the figure's title names the model */
            b->panel[b->fig.npanels - 1].title = row == 0 ? "phase plane" : "Poincar\xc3\xa9 map";
        else {
            td_panel *p = add_panel(b, NULL, NULL, NULL);
            p->blank = true;
            p->legend = false;
        }
    }
    return TD_OK;
}

/* ---- Figs 10-13: each oil-film case against the conventional model ---- */

static td_status fig_case_histories(builder *b, int model)
{
    b->fig.share_x = true;
    b->fig.rows = 3; /* the paper's panels a, b, c */
    b->fig.cols = 1;
    b->fig.height_pt = 0.6 * TD_JOURNAL_MAX_HEIGHT_PT;
    const int models[] = {CONVENTIONAL, model};
    const td_record *c = &b->s->run[CONVENTIONAL].rec;
    bool interpolated = false;
    for (int k = 0; k < 3; k++) {
        td_panel *p = add_panel(b, k == 0 ? model_label[model] : NULL, time_label, history_label[k]);
        history_panel(b, p, models, 2, (history_kind)k, 0, history_samples(c), history_column[k], &interpolated);
        p->legend = k == 0;
    }
    return TD_OK;
}

static void case_phase(builder *b, int model, const char *letter)
{
    td_panel *p = add_panel(b, model_label[model], "x = DTE / b", "v = dx/dt");
    const int models[] = {CONVENTIONAL, model};
    phase_panel(b, p, models, 2, false);
    period_tag(b, p, models, 2, letter, "steady orbits, ");
}

static void case_poincare(builder *b, int model, const char *letter)
{
    td_panel *p = add_panel(b, model_label[model], "x = DTE / b", "v = dx/dt");
    const int models[] = {CONVENTIONAL, model};
    poincare_panel(b, p, models, 2, false, letter);
}

static td_status fig_case_phase(builder *b, int model)
{
    case_phase(b, model, NULL);
    return TD_OK;
}

static td_status fig_case_poincare(builder *b, int model)
{
    case_poincare(b, model, NULL);
    return TD_OK;
}

/* A history panel of x over n samples from `first`, both models. */
static td_panel *case_window(builder *b, int model, int first, int n, const char *quantity, bool *interpolated)
{
    const int models[] = {CONVENTIONAL, model};
    td_panel *p = add_panel(b, NULL, time_label, history_label[HIST_X]);
    history_panel(b, p, models, 2, HIST_X, first, n, quantity, interpolated);
    p->legend = false;
    return p;
}

/* The paper's a-e down the left (x, v, a, phase plane, Poincare map), the
 * issue's additions f-j down the right, each beside what it enlarges:
 * Delta x, Delta v, Delta a beside x, v, a; the first mesh periods, where
 * the transients part, and one steady period (both models). Letters go
 * down the columns, so that a-e mean what they mean in the paper. */
static td_status fig_case_composite(builder *b, int model)
{
    b->fig.rows = 5;
    b->fig.cols = 2;
    b->fig.width_pt = TD_JOURNAL_DOUBLE_PT;
    b->fig.height_pt = TD_JOURNAL_MAX_HEIGHT_PT;
    /* with --titles; the cell after the last panel's */
    snprintf(b->title[BUILDER_PANELS - 1], sizeof b->title[BUILDER_PANELS - 1], "%s vs conventional",
             model_label[model]);
    b->fig.title = b->title[BUILDER_PANELS - 1];
    const int models[] = {CONVENTIONAL, model};
    const td_record *c = &b->s->run[CONVENTIONAL].rec;
    bool interpolated = false;
    static const char *const left[] = {"(a)", "(b)", "(c)"}, *const right[] = {"(f)", "(g)", "(h)"};
    for (int row = 0; row < 3; row++) {
        history_kind k = (history_kind)row;
        td_panel *p = add_panel(b, NULL, time_label, history_label[k]);
        history_panel(b, p, models, 2, k, 0, history_samples(c), history_column[k], &interpolated);
        p->legend = row == 0;
        p->tag = left[row];
        delta_panel(b, add_panel(b, NULL, time_label, delta_label[k]), model, k, right[row], &interpolated);
    }
    case_phase(b, model, "(d)");
    b->panel[b->fig.npanels - 1].legend = false; /* the lines of (a), whose legend says them */
    b->panel[b->fig.npanels - 1].title = NULL;   /* the figure's title names the model */
    int n = START_PERIODS * samples_per_period(c) + 1;
    td_panel *q = case_window(b, model, 0, n < c->samples ? n : c->samples, "x_start", &interpolated);
    /* the settling times, conventional first (td_steady: |x(t) - x(t - pT)| < 1e-3 b from then on) */
    int k_q = (int)(q - b->panel);
    char settle[2][32];
    for (int j = 0; j < 2; j++) {
        double ts = b->s->run[models[j]].steady.settling_periods;
        if (isfinite(ts))
            snprintf(settle[j], sizeof settle[j], "%.2f", ts);
        else
            snprintf(settle[j], sizeof settle[j], "not settled");
    }
    snprintf(b->title[k_q], sizeof b->title[k_q], "(i) first %d mesh periods (settled: %s, %s)", START_PERIODS,
             settle[0], settle[1]);
    q->tag = b->title[k_q];
    case_poincare(b, model, "(e)");
    b->panel[b->fig.npanels - 1].title = NULL;
    /* the steady window's first period(s): as many as the longer orbit has */
    int orbit = response_orbit_samples(b->s, CONVENTIONAL), orbit_m = response_orbit_samples(b->s, model);
    td_panel *st = case_window(b, model, steady_first_sample(b->s, CONVENTIONAL), orbit > orbit_m ? orbit : orbit_m,
                               "x_steady", &interpolated);
    int k_st = (int)(st - b->panel), per = samples_per_period(c), shown = per > 0 ? (st->series[0].n - 1) / per : 0;
    snprintf(b->title[k_st], sizeof b->title[k_st], "(j) steady state, %d mesh period%s", shown, shown == 1 ? "" : "s");
    st->tag = b->title[k_st];
    if (interpolated) /* never so far: the runs share their sample times */
        q->note = "the model interpolated onto the conventional times";
    return TD_OK;
}

#define CASE_FIGURES(name, idx)                                                                                  \
    td_status fig_##name##_histories(builder *b) { return fig_case_histories(b, idx); }                 \
    td_status fig_##name##_phase(builder *b) { return fig_case_phase(b, idx); }                         \
    td_status fig_##name##_poincare(builder *b) { return fig_case_poincare(b, idx); }                   \
    td_status fig_##name##_composite(builder *b) { return fig_case_composite(b, idx); }

CASE_FIGURES(stiffness, STIFFNESS)
CASE_FIGURES(normal, NORMAL)
CASE_FIGURES(tangential, TANGENTIAL)
CASE_FIGURES(enhanced, ENHANCED)
