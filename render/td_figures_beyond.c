/* The figures beyond the paper: the bifurcation diagram and frequency
 * response of a sweep, the film's effect on the frequency response, the
 * spectrum, the basins of attraction (the 2-D map: td_figures_map.c). */
#include <stdint.h>

#include "td_figures_internal.h"

static const char *const omega_label = "\\omega_{e} = mesh frequency / natural frequency";

/* The operating point on the omega_e axis (the study's, or the one a
 * caller's sweep gives), marked where the sweep reaches it. */
static void mark_operating_point(const builder *b, td_panel *p, double lo, double hi)
{
    double w = b->s ? b->s->model[CONVENTIONAL].scaling.omega_e : b->operating_omega_e;
    if (isfinite(w) && w >= lo && w <= hi && p->nmarks < 8) {
        p->mark[p->nmarks].x = w;
        p->mark[p->nmarks++].label = "operating point";
    }
}

/* how a sweep direction is drawn: speed up a filled disc, speed down a
 * larger ring around it, so that where they coincide both stay visible
 * and the colours do not mix into a third */
static const char *const dir_label[2] = {"speed up", "speed down"};
static const td_marker dir_marker[2] = {TD_MARKER_CIRCLE, TD_MARKER_RING};
static const double dir_size[2] = {2.2, 3.8};
static const int dir_color[2] = {0, 3};

static bool value_valid(const td_sweep_branch *br, int i)
{
    return !br->valid || br->valid[i] == 1;
}

/* Values of the branches not physical (valid 0: drawn apart) and failed
 * (valid -1: their numbers are NaN, nothing to draw). */
static void count_invalid(int n, const td_sweep_branch *const br[2], int *unphysical, int *failed)
{
    for (int k = 0; k < 2; k++)
        for (int i = 0; br[k] && br[k]->valid && i < n; i++) {
            *unphysical += br[k]->valid[i] == 0;
            *failed += br[k]->valid[i] < 0;
        }
}

/* The note of a panel whose sweep has failed values: how many were left out. */
static void failed_note(builder *b, td_panel *p, int slot, int failed)
{
    if (failed <= 0)
        return;
    snprintf(b->title[slot], sizeof b->title[slot], "%d value%s failed, not drawn", failed, failed == 1 ? "" : "s");
    p->note = b->title[slot];
}

/* Poincare x of the branches of r in panel p (number `panel`): the valid
 * values up and down, those not physical apart as crosses. */
static td_status bifurcation_series(builder *b, td_panel *p, int panel, const td_sweep_result *r,
                                    const td_sweep_branch *up, const td_sweep_branch *down, const char *tag)
{
    const td_sweep_branch *br[2] = {up, down};
    static const char *const columns[2] = {"x_up", "x_down"};
    const int n = r->n * r->points;
    int bad = 0, failed = 0;
    count_invalid(r->n, br, &bad, &failed);
    double *bx = bad > 0 ? scratch_alloc(&b->sc, bad * r->points) : NULL;
    double *by = bad > 0 ? scratch_alloc(&b->sc, bad * r->points) : NULL;
    if (bad > 0 && (!bx || !by))
        return TD_ERR_NOMEM;
    int nb = 0;
    for (int k = 0; k < 2; k++) {
        if (!br[k])
            continue;
        double *x = scratch_alloc(&b->sc, n), *y = scratch_alloc(&b->sc, n);
        if (!x || !y)
            return TD_ERR_NOMEM;
        for (int i = 0; i < r->n; i++)
            for (int j = 0; j < r->points; j++) {
                int at = i * r->points + j;
                x[at] = r->omega_e[i];
                y[at] = value_valid(br[k], i) ? br[k]->poincare_x[at] : NAN;
                if (bx && by && nb < bad * r->points && !value_valid(br[k], i) && br[k]->valid[i] == 0) {
                    bx[nb] = r->omega_e[i];
                    by[nb++] = br[k]->poincare_x[at];
                }
            }
        td_series *sr = add_series(p, dir_label[k], column_of(b, panel, p->nseries, columns[k], tag), x, y, n,
                                   TD_SERIES_SCATTER);
        sr->marker = dir_marker[k];
        sr->width = dir_size[k];
        sr->color = dir_color[k];
        sr->unit = "x = DTE / b, dimensionless";
    }
    if (nb > 0) {
        td_series *sr = add_series(p, "not physical", column_of(b, panel, p->nseries, "x_not_physical", tag), bx,
                                   by, nb, TD_SERIES_SCATTER);
        sr->marker = TD_MARKER_CROSS;
        sr->width = 3.0;
        sr->color = 6;
        sr->unit = "x = DTE / b, dimensionless";
    }
    failed_note(b, p, BUILDER_PANELS - 1 - panel, failed);
    return TD_OK;
}

/* The bifurcation diagram: the study's conventional sweep, and beside it
 * (below) the enhanced model's where the study has its compare part, on
 * the same axes; a caller's sweep alone, named after its model. */
td_status fig_bifurcation(builder *b)
{
    const td_sweep_result *r = b->sweep;
    if (!r || r->n < 1)
        return TD_ERR_INVALID;
    int k0 = b->fig.npanels;
    const char *title = "Bifurcation diagram: Poincar\xc3\xa9 points of x, sweeping the speed up and down";
    if (b->model) {
        snprintf(b->title[k0], sizeof b->title[k0],
                 "Bifurcation diagram, %s model: Poincar\xc3\xa9 points of x, speed up and down", b->model);
        title = b->title[k0];
    }
    const char *ylabel = "x = DTE / b at the Poincar\xc3\xa9 instants";
    td_panel *p = add_panel(b, title, omega_label, ylabel);
    const double lo = r->omega_e[0], hi = r->omega_e[r->n - 1];
    p->x.lo = lo;
    p->x.hi = hi;
    p->x.column = "omega_e";
    mark_operating_point(b, p, lo, hi);
    const char *tag = b->tag ? b->tag : "conventional";
    td_status st = bifurcation_series(b, p, k0, r, r->has_up ? &r->up : NULL, r->has_down ? &r->down : NULL, tag);
    if (st != TD_OK)
        return st;
    b->fig.width_pt = TD_JOURNAL_DOUBLE_PT;
    b->fig.height_pt = 220;
    const td_sweep_result *c = b->s && b->s->has_compare ? &b->s->compare : NULL;
    if (!c || !c->has_compare || c->n < 2)
        return TD_OK;
    p->tag = "(a) conventional";
    td_panel *q = add_panel(b, "Bifurcation diagram, enhanced model (all three film terms)", omega_label, ylabel);
    q->tag = "(b) enhanced (all three film terms)";
    q->x.lo = lo;
    q->x.hi = hi;
    q->x.column = "omega_e";
    q->legend = false;
    mark_operating_point(b, q, lo, hi);
    st = bifurcation_series(b, q, k0 + 1, c, c->has_up ? &c->up : NULL, c->has_down ? &c->down : NULL, "enhanced");
    b->fig.share_x = true;
    b->fig.rows = 2;
    b->fig.cols = 1;
    b->fig.height_pt = 400;
    /* one x scale and one x = DTE / b scale for both models */
    double ylo = HUGE_VAL, yhi = -HUGE_VAL;
    for (int k = k0; k <= k0 + 1; k++)
        for (int j = 0; j < b->panel[k].nseries; j++)
            for (int i = 0; i < b->panel[k].series[j].n; i++)
                if (isfinite(b->panel[k].series[j].y[i])) {
                    ylo = fmin(ylo, b->panel[k].series[j].y[i]);
                    yhi = fmax(yhi, b->panel[k].series[j].y[i]);
                }
    if (yhi > ylo) {
        double pad = 0.05 * (yhi - ylo);
        ylo -= pad;
        yhi += pad;
        td_ticks_nice_range(&ylo, &yhi, 5, false);
        p->y.lo = q->y.lo = ylo;
        p->y.hi = q->y.hi = yhi;
    }
    return st;
}

/* Amplitude lines of the branches of r (the conventional model's: solid
 * up, dashed down) or markers (the enhanced model's fewer values: disc up,
 * ring down); the values not physical left out (crosses, added by the
 * caller), failed ones counted. who: 0 conventional, 1 enhanced, -1 the
 * caller's model (the title names it). */
static const char *const amp_label[2][2] = {{"conventional, speed up", "conventional, speed down"},
                                            {"enhanced, speed up", "enhanced, speed down"}};

static td_status amplitude_series(builder *b, td_panel *p, int panel, const td_sweep_result *r,
                                  const td_sweep_branch *const br[2], const char *tag, int who, int *failed)
{
    static const char *const columns[2] = {"amplitude_up", "amplitude_down"};
    int unphysical = 0;
    count_invalid(r->n, br, &unphysical, failed);
    for (int k = 0; k < 2; k++) {
        if (!br[k])
            continue;
        double *y = scratch_alloc(&b->sc, r->n);
        if (!y)
            return TD_ERR_NOMEM;
        for (int i = 0; i < r->n; i++)
            y[i] = value_valid(br[k], i) ? br[k]->amplitude[i] : NAN;
        const bool markers = who == 1;
        td_series *sr = add_series(p, who >= 0 ? amp_label[who][k] : dir_label[k],
                                   column_of(b, panel, p->nseries, columns[k], tag), r->omega_e, y, r->n,
                                   markers ? TD_SERIES_SCATTER : TD_SERIES_LINE);
        sr->color = markers ? 1 : 0;
        sr->unit = "first-harmonic amplitude of x = DTE / b, dimensionless";
        if (markers) {
            sr->marker = dir_marker[k];
            sr->width = dir_size[k] + 0.8;
        } else {
            sr->dash = k == 0 ? TD_DASH_SOLID : TD_DASH_DASHED;
            sr->width = 1.3;
        }
    }
    return TD_OK;
}

/* the values not physical of the branches as crosses at their amplitude */
static td_status unphysical_series(builder *b, td_panel *p, int panel, const td_sweep_result *const rs[2],
                                   const td_sweep_branch *const br[2][2], const char *tag)
{
    int bad = 0, failed = 0;
    for (int m = 0; m < 2; m++)
        if (rs[m])
            count_invalid(rs[m]->n, br[m], &bad, &failed);
    if (bad == 0)
        return TD_OK;
    double *x = scratch_alloc(&b->sc, bad), *y = scratch_alloc(&b->sc, bad);
    if (!x || !y)
        return TD_ERR_NOMEM;
    int n = 0;
    for (int m = 0; m < 2; m++)
        for (int k = 0; rs[m] && k < 2; k++)
            for (int i = 0; br[m][k] && br[m][k]->valid && i < rs[m]->n && n < bad; i++)
                if (br[m][k]->valid[i] == 0) {
                    x[n] = rs[m]->omega_e[i];
                    y[n++] = br[m][k]->amplitude[i];
                }
    td_series *sr = add_series(p, "not physical", column_of(b, panel, p->nseries, "amplitude_not_physical", tag), x,
                               y, n, TD_SERIES_SCATTER);
    sr->marker = TD_MARKER_CROSS;
    sr->width = 3.5;
    sr->color = 6;
    sr->unit = "first-harmonic amplitude of x = DTE / b, dimensionless";
    return TD_OK;
}

/* The frequency response: the conventional sweep as lines, the enhanced
 * model's (the study's compare part, when it has one) as markers over
 * them, the operating point marked. */
td_status fig_frequency_response(builder *b)
{
    const td_sweep_result *r = b->sweep;
    if (!r || r->n < 1)
        return TD_ERR_INVALID;
    int k0 = b->fig.npanels;
    const char *title = "Frequency response: up and down sweeps (jumps and hysteresis)";
    if (b->model) {
        snprintf(b->title[k0], sizeof b->title[k0], "Frequency response, %s model: up and down sweeps", b->model);
        title = b->title[k0];
    }
    td_panel *p = add_panel(b, title, omega_label, "first-harmonic amplitude of x");
    const double lo = r->omega_e[0], hi = r->omega_e[r->n - 1];
    p->x.lo = lo;
    p->x.hi = hi;
    p->x.column = "omega_e";
    mark_operating_point(b, p, lo, hi);
    const td_sweep_result *c = b->s && b->s->has_compare && b->s->compare.has_compare ? &b->s->compare : NULL;
    const td_sweep_branch *const br[2][2] = {{r->has_up ? &r->up : NULL, r->has_down ? &r->down : NULL},
                                             {c && c->has_up ? &c->up : NULL, c && c->has_down ? &c->down : NULL}};
    const td_sweep_result *const rs[2] = {r, c};
    int failed = 0;
    td_status st = amplitude_series(b, p, k0, r, br[0], b->tag ? b->tag : "conventional", b->model ? -1 : 0, &failed);
    if (st == TD_OK && c)
        st = amplitude_series(b, p, k0, c, br[1], "enhanced", 1, &failed);
    if (st == TD_OK)
        st = unphysical_series(b, p, k0, rs, br, b->tag ? b->tag : "conventional");
    failed_note(b, p, BUILDER_PANELS - 1 - k0, failed);
    b->fig.width_pt = TD_JOURNAL_DOUBLE_PT;
    b->fig.height_pt = k0 > 0 ? 400 : 220;
    return st;
}

/* The film's effect on the frequency response: peak-to-peak of x of the
 * enhanced and the conventional model (log scale: it spans two decades)
 * above, their difference in % below, one column per sweep direction, all
 * on common scales; the values where the period or the impact regime
 * differ are marked on the difference. */
td_status fig_compare(builder *b)
{
    const td_sweep_result *r = &b->s->compare;
    if (!r->has_compare || r->n < 2)
        return TD_ERR_INVALID;
    b->fig.rows = 2;
    b->fig.cols = 2;
    b->fig.share_x = true;
    b->fig.width_pt = TD_JOURNAL_DOUBLE_PT;
    b->fig.height_pt = 430;
    static const char *const titles[2][2] = {{"(a) speed up", "(b) speed down"},
                                             {"(c) speed up: film effect", "(d) speed down: film effect"}};
    static const char *const pp_cols[2][2] = {{"pp_x_enhanced_up", "pp_x_conventional_up"},
                                              {"pp_x_enhanced_down", "pp_x_conventional_down"}};
    static const char *const d_cols[2] = {"delta_pp_x_percent_enhanced_up", "delta_pp_x_percent_enhanced_down"};
    static const char *const m_cols[2] = {"delta_pp_x_percent_regime_changed_up",
                                          "delta_pp_x_percent_regime_changed_down"};
    static const char *const x_cols[2] = {"pp_x_not_physical_up", "pp_x_not_physical_down"};
    const td_sweep_branch *br[2] = {r->has_up ? &r->up : NULL, r->has_down ? &r->down : NULL};
    const td_sweep_branch *cv[2] = {r->has_up ? &r->compare_up : NULL, r->has_down ? &r->compare_down : NULL};
    const td_sweep_delta *dl[2] = {r->has_up ? &r->delta_up : NULL, r->has_down ? &r->delta_down : NULL};
    const double x_lo = r->omega_e[0], x_hi = r->omega_e[r->n - 1];
    /* the figure's long axis label would crowd two columns */
    static const char *const xlabel = "\\omega_{e} = f_{mesh} / f_{n}";
    /* the panels row by row: the p-p row, then the difference row */
    td_panel *top[2], *bottom[2];
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (int d = 0; d < 2; d++) {
        top[d] = add_panel(b, NULL, xlabel, d == 0 ? "peak-to-peak of x = DTE / b" : NULL);
        top[d]->tag = titles[0][d];
        top[d]->x.lo = x_lo;
        top[d]->x.column = "omega_e";
        top[d]->x.hi = x_hi;
        top[d]->y.log = true;
        top[d]->legend = d == 0;
        top[d]->grid = true;
        mark_operating_point(b, top[d], x_lo, x_hi);
        if (!br[d])
            continue;
        td_series *e = add_series(top[d], model_label[ENHANCED], pp_cols[d][0], r->omega_e, br[d]->pp_x, r->n,
                                  TD_SERIES_LINE);
        e->width = 1.3;
        e->color = 1;
        e->dash = TD_DASH_SOLID;
        e->unit = "peak-to-peak of x = DTE / b, dimensionless";
        td_series *c = add_series(top[d], model_label[CONVENTIONAL], pp_cols[d][1], r->omega_e, cv[d]->pp_x, r->n,
                                  TD_SERIES_LINE);
        c->width = 1.3;
        c->color = 0;
        c->dash = TD_DASH_DASHED;
        c->unit = e->unit;
        int bad = 0, failed = 0;
        const td_sweep_branch *const both[2] = {br[d], cv[d]};
        count_invalid(r->n, both, &bad, &failed);
        for (int i = 0; i < r->n; i++) {
            lo = fmin(lo, fmin(br[d]->pp_x[i], cv[d]->pp_x[i]));
            hi = fmax(hi, fmax(br[d]->pp_x[i], cv[d]->pp_x[i]));
        }
        /* values not physical in either model: crosses on the curve they belong to */
        double *ux = scratch_alloc(&b->sc, bad > 0 ? bad : 1), *uy = scratch_alloc(&b->sc, bad > 0 ? bad : 1);
        if (!ux || !uy)
            return TD_ERR_NOMEM;
        int nu = 0;
        for (int m = 0; m < 2; m++)
            for (int i = 0; both[m]->valid && i < r->n && nu < bad; i++)
                if (both[m]->valid[i] == 0) {
                    ux[nu] = r->omega_e[i];
                    uy[nu++] = both[m]->pp_x[i];
                }
        if (nu > 0) {
            td_series *u = add_series(top[d], "not physical", x_cols[d], ux, uy, nu, TD_SERIES_SCATTER);
            u->marker = TD_MARKER_CROSS;
            u->width = 4.0;
            u->color = 6;
            u->unit = e->unit;
        }
        failed_note(b, top[d], BUILDER_PANELS - 1 - d, failed);
    }
    /* whole decades, the same in both columns, so that up and down compare at a glance */
    if (lo > 0.0 && hi > lo)
        for (int d = 0; d < 2; d++) {
            top[d]->y.lo = pow(10.0, floor(log10(lo)));
            top[d]->y.hi = pow(10.0, ceil(log10(hi)));
        }
    double dlo = 0.0, dhi = 0.0;
    for (int d = 0; d < 2; d++) {
        bottom[d] = add_panel(b, NULL, xlabel, d == 0 ? "p-p / p-p_{conventional} \\minus 1 (%)" : NULL);
        bottom[d]->tag = titles[1][d];
        bottom[d]->x.lo = x_lo;
        bottom[d]->x.column = "omega_e";
        bottom[d]->x.hi = x_hi;
        bottom[d]->grid = true;
        mark_operating_point(b, bottom[d], x_lo, x_hi);
        /* one legend for the row, in the first panel */
        bottom[d]->legend = d == 0;
        int changed = 0;
        if (dl[d]) {
            td_series *s = add_series(bottom[d], "enhanced vs conventional", d_cols[d], r->omega_e,
                                      dl[d]->pp_x_percent, r->n, TD_SERIES_LINE);
            s->width = 1.3;
            s->color = 6;
            s->dash = TD_DASH_SOLID;
            s->unit = "percent";
            for (int i = 0; i < r->n; i++) {
                changed += dl[d]->regime_changed[i];
                if (isfinite(dl[d]->pp_x_percent[i])) {
                    dlo = fmin(dlo, dl[d]->pp_x_percent[i]);
                    dhi = fmax(dhi, dl[d]->pp_x_percent[i]);
                }
            }
        }
        /* the marker series is there even when empty: the legend names it */
        double *x = scratch_alloc(&b->sc, changed > 0 ? changed : 1), *y = scratch_alloc(&b->sc, changed > 0 ? changed : 1);
        if (!x || !y)
            return TD_ERR_NOMEM;
        for (int i = 0, k = 0; dl[d] && i < r->n; i++)
            if (dl[d]->regime_changed[i]) {
                x[k] = r->omega_e[i];
                y[k++] = dl[d]->pp_x_percent[i];
            }
        td_series *m = add_series(bottom[d], "period or regime changed", m_cols[d], x, y, changed,
                                  TD_SERIES_SCATTER);
        m->width = 5.5;
        m->color = 3;
        m->marker = TD_MARKER_DIAMOND;
        m->unit = "percent";
    }
    /* a common scale for both directions (a legend that meets the data
     * goes above the panel) */
    double dtop = dhi + 0.05 * (dhi - dlo);
    td_ticks_nice_range(&dlo, &dtop, 5, false);
    for (int d = 0; d < 2; d++) {
        bottom[d]->y.lo = dlo;
        bottom[d]->y.hi = dtop;
    }
    return TD_OK;
}

td_status fig_spectrum(builder *b)
{
    const td_spectrum *sp = b->spectrum, *c = b->spectrum_cmp;
    snprintf(b->title[0], sizeof b->title[0], "Spectrum of the steady dynamic transmission error (%s model)",
             b->model ? b->model : "conventional");
    td_panel *p = add_panel(b, b->title[0], "mesh order", "amplitude of x");
    b->fig.width_pt = TD_JOURNAL_SINGLE_PT;
    b->fig.height_pt = 180;
    int n = td_spectrum_shown(sp), m = c ? td_spectrum_shown(c) : 0;
    p->x.lo = 0.0;
    p->x.hi = TD_SPECTRUM_MAX_ORDER;
    p->x.column = "mesh_order";
    p->legend = c != NULL;
    if (n > 0) {
        td_series *st = add_series(p, c ? b->model : "|X|", column_of(b, 0, 0, "amplitude", b->tag ? b->tag : "conventional"),
                                   sp->order + 1, sp->amplitude + 1, n, TD_SERIES_STEM);
        st->width = 1.2;
        st->color = 0;
        st->unit = "amplitude of x = DTE / b at the order, dimensionless";
    }
    if (m < 1)
        return TD_OK;
    /* the other model as markers on its stem tops */
    double *x = scratch_alloc(&b->sc, m), *y = scratch_alloc(&b->sc, m);
    if (!x || !y)
        return TD_ERR_NOMEM;
    int k = td_spectrum_overlay_points(sp, c, x, y);
    td_series *sr = add_series(p, b->cmp_label, column_of(b, 0, 1, "amplitude", b->cmp_tag), x, y, k, TD_SERIES_SCATTER);
    sr->width = 4.0;
    sr->color = 1;
    sr->marker = TD_MARKER_RING;
    sr->unit = "amplitude of x = DTE / b at the order, dimensionless";
    /* where the two coincide the markers sit on the stems: the difference
     * shows what the model changes (when both have the same bins) */
    if (c->periods != sp->periods || c->samples_per_period != sp->samples_per_period || m != n)
        return TD_OK;
    double *d = scratch_alloc(&b->sc, n);
    if (!d)
        return TD_ERR_NOMEM;
    for (int i = 0; i < n; i++)
        d[i] = sp->amplitude[i + 1] - c->amplitude[i + 1];
    snprintf(b->title[1], sizeof b->title[1], "Difference: %s minus %s", b->model, b->cmp_label);
    td_panel *q = add_panel(b, b->title[1], "mesh order", "amplitude difference");
    b->fig.rows = 2;
    b->fig.cols = 1;
    b->fig.share_x = true;
    b->fig.height_pt = 300;
    q->x.lo = 0.0;
    q->x.hi = TD_SPECTRUM_MAX_ORDER;
    q->x.column = "mesh_order";
    q->legend = false;
    char delta[96];
    snprintf(delta, sizeof delta, "delta_amplitude_%s", b->tag ? b->tag : "model");
    snprintf(b->column[1][0], sizeof b->column[1][0], "%s", delta);
    td_series *ds = add_series(q, NULL, b->column[1][0], sp->order + 1, d, n, TD_SERIES_STEM);
    ds->width = 1.2;
    ds->color = 2;
    ds->unit = "difference of the amplitudes, dimensionless";
    return TD_OK;
}

td_status fig_basin(builder *b)
{
    const td_basin *bs = &b->s->basin;
    if (bs->nx < 2 || bs->nv < 2)
        return TD_ERR_INVALID;
    /* one cell of the map per initial state, coloured by attractor */
    b->image = cairo_image_surface_create(CAIRO_FORMAT_RGB24, bs->nx, bs->nv);
    if (cairo_surface_status(b->image) != CAIRO_STATUS_SUCCESS)
        return TD_ERR_NOMEM;
    cairo_surface_flush(b->image);
    unsigned char *data = cairo_image_surface_get_data(b->image);
    int stride = cairo_image_surface_get_stride(b->image);
    for (int j = 0; j < bs->nv; j++)
        for (int i = 0; i < bs->nx; i++) {
            double rgb[3];
            td_plot_color(bs->id[j * bs->nx + i], rgb);
            /* lighter than the markers of the attractors drawn on top */
            uint32_t px = ((uint32_t)(255 * (0.45 + 0.55 * rgb[0])) << 16) |
                          ((uint32_t)(255 * (0.45 + 0.55 * rgb[1])) << 8) | (uint32_t)(255 * (0.45 + 0.55 * rgb[2]));
            /* row 0 of the image is the top: the largest v */
            memcpy(data + (size_t)(bs->nv - 1 - j) * stride + 4 * (size_t)i, &px, 4);
        }
    cairo_surface_mark_dirty(b->image);
    snprintf(b->title[0], sizeof b->title[0], "Basins of attraction at \\omega_{e} = %.3f (%d attractors)",
             b->s->basin_omega_e, bs->attractors);
    td_panel *p = add_panel(b, b->title[0], "initial x = DTE / b", "initial v = dx/dt");
    /* where the basins are is part of the figure, titles or not */
    snprintf(b->title[1], sizeof b->title[1], "\\omega_{e} = %.3f", b->s->basin_omega_e);
    p->tag = b->title[1];
    b->fig.width_pt = TD_JOURNAL_SINGLE_PT;
    b->fig.height_pt = 240;
    double dx = (bs->x0[bs->nx - 1] - bs->x0[0]) / (bs->nx - 1), dv = (bs->v0[bs->nv - 1] - bs->v0[0]) / (bs->nv - 1);
    p->x.lo = bs->x0[0] - 0.5 * dx;
    p->x.hi = bs->x0[bs->nx - 1] + 0.5 * dx;
    p->y.lo = bs->v0[0] - 0.5 * dv;
    p->y.hi = bs->v0[bs->nv - 1] + 0.5 * dv;
    p->image = b->image;
    b->basin_csv = true;
    /* the attractors themselves, in their colours: the legend of the map */
    for (int k = 0; k < bs->attractors && k < 6; k++) {
        const td_attractor *a = &bs->attractor[k];
        static char labels[6][64];
        if (a->period > 0)
            snprintf(labels[k], sizeof labels[k], "period-%d (%d states)", a->period, a->cells);
        else
            snprintf(labels[k], sizeof labels[k], "aperiodic (%d states)", a->cells);
        double *x = scratch_alloc(&b->sc, a->points), *v = scratch_alloc(&b->sc, a->points);
        if (!x || !v)
            return TD_ERR_NOMEM;
        memcpy(x, a->px, (size_t)a->points * sizeof *x);
        memcpy(v, a->pv, (size_t)a->points * sizeof *v);
        char *col = b->column[0][k];
        snprintf(col, sizeof b->column[0][k], "v_attractor_%d", k + 1);
        td_series *sr = add_series(p, labels[k], col, x, v, a->points, TD_SERIES_SCATTER);
        /* a shape per attractor: apart in greyscale, where the basins' tints are not */
        static const td_marker shape[6] = {TD_MARKER_CIRCLE, TD_MARKER_SQUARE, TD_MARKER_TRIANGLE,
                                           TD_MARKER_DIAMOND, TD_MARKER_CROSS, TD_MARKER_PLUS};
        sr->width = 5.0;
        sr->color = k;
        sr->marker = shape[k];
        sr->unit = "dimensionless";
    }
    return TD_OK;
}
