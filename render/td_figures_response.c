/* The response figures: the histories, phase planes and Poincare maps of
 * the conventional model (the paper's Fig. 6) and of each film case
 * against it (Figs 10-13). */
#include "td_figures_internal.h"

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

td_status fig_conventional_x(builder *b)
{
    return fig_history(b, CONVENTIONAL, HIST_X, "Conventional model: dynamic transmission error");
}

td_status fig_conventional_v(builder *b)
{
    return fig_history(b, CONVENTIONAL, HIST_V, "Conventional model: velocity");
}

td_status fig_conventional_a(builder *b)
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

td_status fig_conventional_phase(builder *b)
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

td_status fig_conventional_poincare(builder *b)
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
    td_status fig_##name##_histories(builder *b) { return fig_case_histories(b, idx); }                 \
    td_status fig_##name##_phase(builder *b) { return fig_case_phase(b, idx); }                         \
    td_status fig_##name##_poincare(builder *b) { return fig_case_poincare(b, idx); }

CASE_FIGURES(stiffness, STIFFNESS)
CASE_FIGURES(normal, NORMAL)
CASE_FIGURES(tangential, TANGENTIAL)
CASE_FIGURES(enhanced, ENHANCED)

/* TODO(issue 15): the composites; placeholders until they are built */
td_status fig_conventional_response(builder *b) { return fig_conventional_x(b); }
td_status fig_stiffness_composite(builder *b) { return fig_stiffness_histories(b); }
td_status fig_normal_composite(builder *b) { return fig_normal_histories(b); }
td_status fig_tangential_composite(builder *b) { return fig_tangential_histories(b); }
td_status fig_enhanced_composite(builder *b) { return fig_enhanced_histories(b); }
