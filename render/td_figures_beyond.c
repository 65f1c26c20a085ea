/* The figures beyond the paper: the bifurcation diagram and frequency
 * response of a sweep, the film's effect on the frequency response, the
 * spectrum, the basins of attraction. */
#include <stdint.h>

#include "td_figures_internal.h"

static const char *const omega_label = "\\omega_{e} = mesh frequency / natural frequency";

/* Poincare x of every value of a branch, with the value repeated */
static int branch_points(builder *b, const td_sweep_result *r, const td_sweep_branch *br, double **x, double **y)
{
    int n = r->n * r->points;
    *x = scratch_alloc(&b->sc, n);
    *y = scratch_alloc(&b->sc, n);
    if (!*x || !*y)
        return 0;
    for (int i = 0; i < r->n; i++)
        for (int j = 0; j < r->points; j++) {
            (*x)[i * r->points + j] = r->omega_e[i];
            (*y)[i * r->points + j] = br->poincare_x[i * r->points + j];
        }
    return n;
}

td_status fig_bifurcation(builder *b)
{
    const td_sweep_result *r = b->sweep;
    int k0 = b->fig.npanels;
    const char *title = "Bifurcation diagram: Poincar\xc3\xa9 points of x, sweeping the speed up and down";
    if (b->model) {
        snprintf(b->title[k0], sizeof b->title[k0],
                 "Bifurcation diagram, %s model: Poincar\xc3\xa9 points of x, speed up and down", b->model);
        title = b->title[k0];
    }
    td_panel *p = add_panel(b, title, omega_label, "x = DTE / b at the Poincar\xc3\xa9 instants");
    const td_sweep_branch *br[2] = {r->has_up ? &r->up : NULL, r->has_down ? &r->down : NULL};
    static const char *const labels[2] = {"speed up", "speed down"};
    static const char *const columns[2] = {"x_up", "x_down"};
    for (int k = 0; k < 2; k++) {
        if (!br[k])
            continue;
        double *x, *y;
        int n = branch_points(b, r, br[k], &x, &y);
        if (!n)
            return TD_ERR_NOMEM;
        td_series *sr =
            add_series(p, labels[k], column_of(b, k0, p->nseries, columns[k], b->tag), x, y, n, TD_SERIES_SCATTER);
        sr->width = k == 0 ? 2.2 : 1.2;
        sr->color = k;
    }
    return TD_OK;
}

td_status fig_frequency_response(builder *b)
{
    const td_sweep_result *r = b->sweep;
    int k0 = b->fig.npanels;
    const char *title = "Frequency response: up and down sweeps (jumps and hysteresis)";
    if (b->model) {
        snprintf(b->title[k0], sizeof b->title[k0], "Frequency response, %s model: up and down sweeps", b->model);
        title = b->title[k0];
    }
    td_panel *p = add_panel(b, title, omega_label, "first-harmonic amplitude of x");
    const td_sweep_branch *br[2] = {r->has_up ? &r->up : NULL, r->has_down ? &r->down : NULL};
    static const char *const labels[2] = {"speed up", "speed down"};
    static const char *const columns[2] = {"amplitude_up", "amplitude_down"};
    for (int k = 0; k < 2; k++) {
        if (!br[k])
            continue;
        td_series *sr = add_series(p, labels[k], column_of(b, k0, p->nseries, columns[k], b->tag), r->omega_e,
                                   br[k]->amplitude, r->n, TD_SERIES_LINE);
        sr->width = 1.4;
        sr->color = k;
        sr->dashed = k == 1;
    }
    return TD_OK;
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
    b->fig.width_pt = 493; /* 174 mm, a double column */
    b->fig.height_pt = 430;
    static const char *const titles[2][2] = {{"(a) speed up", "(b) speed down"},
                                             {"(c) speed up: film effect", "(d) speed down: film effect"}};
    static const char *const pp_cols[2][2] = {{"pp_x_enhanced_up", "pp_x_conventional_up"},
                                              {"pp_x_enhanced_down", "pp_x_conventional_down"}};
    static const char *const d_cols[2] = {"delta_pp_x_percent_enhanced_up", "delta_pp_x_percent_enhanced_down"};
    static const char *const m_cols[2] = {"delta_pp_x_percent_enhanced_up_where_regime_changed",
                                          "delta_pp_x_percent_enhanced_down_where_regime_changed"};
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
        top[d] = add_panel(b, titles[0][d], xlabel, d == 0 ? "peak-to-peak of x = DTE / b" : NULL);
        top[d]->x.lo = x_lo;
        top[d]->x.hi = x_hi;
        top[d]->y.log = true;
        top[d]->legend = d == 0;
        top[d]->grid = true;
        if (!br[d])
            continue;
        td_series *e = add_series(top[d], model_label[ENHANCED], pp_cols[d][0], r->omega_e, br[d]->pp_x, r->n,
                                  TD_SERIES_LINE);
        e->width = 1.3;
        e->color = 1;
        td_series *c = add_series(top[d], model_label[CONVENTIONAL], pp_cols[d][1], r->omega_e, cv[d]->pp_x, r->n,
                                  TD_SERIES_LINE);
        c->width = 1.3;
        c->color = 0;
        c->dashed = true;
        for (int i = 0; i < r->n; i++) {
            lo = fmin(lo, fmin(br[d]->pp_x[i], cv[d]->pp_x[i]));
            hi = fmax(hi, fmax(br[d]->pp_x[i], cv[d]->pp_x[i]));
        }
    }
    /* whole decades, the same in both columns, so that up and down compare at a glance */
    if (lo > 0.0 && hi > lo)
        for (int d = 0; d < 2; d++) {
            top[d]->y.lo = pow(10.0, floor(log10(lo)));
            top[d]->y.hi = pow(10.0, ceil(log10(hi)));
        }
    double dlo = 0.0, dhi = 0.0;
    for (int d = 0; d < 2; d++) {
        bottom[d] = add_panel(b, titles[1][d], xlabel,
                              d == 0 ? "p-p / p-p_{conventional} \\minus 1 (%)" : NULL);
        bottom[d]->x.lo = x_lo;
        bottom[d]->x.hi = x_hi;
        bottom[d]->grid = true;
        /* one legend for the row, in the first panel */
        bottom[d]->legend = d == 0;
        int changed = 0;
        if (dl[d]) {
            td_series *s = add_series(bottom[d], "enhanced vs conventional", d_cols[d], r->omega_e,
                                      dl[d]->pp_x_percent, r->n, TD_SERIES_LINE);
            s->width = 1.3;
            s->color = 6;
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
    }
    /* a common scale with room above the data for the legend */
    double dtop = dhi + 0.3 * (dhi - dlo);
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
    int n = td_spectrum_shown(sp), m = c ? td_spectrum_shown(c) : 0;
    p->x.lo = 0.0;
    p->x.hi = TD_SPECTRUM_MAX_ORDER;
    p->legend = c != NULL;
    if (n > 0)
        add_series(p, c ? b->model : "|X|", column_of(b, 0, 0, "amplitude", b->tag), sp->order + 1,
                   sp->amplitude + 1, n, TD_SERIES_STEM)
            ->width = 1.2;
    if (m < 1)
        return TD_OK;
    /* the other model as markers on its stem tops */
    double *x = scratch_alloc(&b->sc, m), *y = scratch_alloc(&b->sc, m);
    if (!x || !y)
        return TD_ERR_NOMEM;
    int k = td_spectrum_overlay_points(sp, c, x, y);
    td_series *sr = add_series(p, b->cmp_label, column_of(b, 0, 1, "amplitude", b->cmp_tag), x, y, k, TD_SERIES_SCATTER);
    sr->width = 3.0;
    sr->color = 1;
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
    q->x.lo = 0.0;
    q->x.hi = TD_SPECTRUM_MAX_ORDER;
    q->legend = false;
    char delta[96];
    snprintf(delta, sizeof delta, "delta_amplitude_%s", b->tag ? b->tag : "model");
    snprintf(b->column[1][0], sizeof b->column[1][0], "%s", delta);
    add_series(q, NULL, b->column[1][0], sp->order + 1, d, n, TD_SERIES_STEM)->width = 1.2;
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
    static char title[160];
    snprintf(title, sizeof title, "Basins of attraction at \\omega_{e} = %.3f (%d attractors)", b->s->basin_omega_e,
             bs->attractors);
    td_panel *p = add_panel(b, title, "initial x = DTE / b", "initial v = dx/dt");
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
        td_series *sr = add_series(p, labels[k], NULL, x, v, a->points, TD_SERIES_SCATTER);
        sr->width = 5.0;
        sr->color = k;
    }
    return TD_OK;
}
