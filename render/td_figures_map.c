/* The 2-D parameter map (td_map) as a figure: the impact regime and the
 * first-harmonic amplitude over two parameters, hysteresis hatched, the
 * operating point marked; its CSV holds the cells. */
#include <stdint.h>

#include "td_atomic.h"
#include "td_figures_internal.h"

/* ---- the 2-D parameter map (td_map) ---- */

/* the regimes' colours in the cycle: no impact sky blue, single-sided
 * bluish green, double-sided orange (apart for every colour blindness) */
static const int regime_color[3] = {5, 2, 1};
static const char *const regime_label[3] = {"no impact", "single-sided impact", "double-sided impact"};

/* the branch drawn: up, else the only one */
static td_sweep_direction map_shown(const td_map_result *m)
{
    return td_map_branch(m, 0, TD_SWEEP_UP) ? TD_SWEEP_UP : TD_SWEEP_DOWN;
}

static void put_px(unsigned char *data, int stride, int row, int col, const double rgb[3], double alpha)
{
    /* premultiplied ARGB32 */
    uint32_t a = (uint32_t)lround(255 * alpha);
    uint32_t px = (a << 24) | ((uint32_t)lround(a * rgb[0]) << 16) | ((uint32_t)lround(a * rgb[1]) << 8) |
                  (uint32_t)lround(a * rgb[2]);
    memcpy(data + (size_t)row * stride + 4 * (size_t)col, &px, 4);
}

/* An image of nx x (ny + extra) pixels, row 0 the top; the top `extra`
 * rows transparent (room for the legend above the map). */
static cairo_surface_t *map_image(const td_map_result *m, int extra, bool regime, double lo, double hi)
{
    const int nx = m->spec.nx, ny = m->spec.ny;
    cairo_surface_t *img = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, nx, ny + extra);
    if (cairo_surface_status(img) != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(img);
        return NULL;
    }
    cairo_surface_flush(img);
    unsigned char *data = cairo_image_surface_get_data(img);
    int stride = cairo_image_surface_get_stride(img);
    const double clear[3] = {0, 0, 0}, grey[3] = {0.8, 0.8, 0.8};
    for (int r = 0; r < extra; r++)
        for (int i = 0; i < nx; i++)
            put_px(data, stride, r, i, clear, 0.0);
    const td_sweep_direction d = map_shown(m);
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            double rgb[3];
            if (regime) {
                double g = td_map_cell(m, TD_MAP_REGIME, d, j, i);
                if (isfinite(g) && g >= 0 && g <= 2)
                    td_plot_color(regime_color[(int)g], rgb);
                else
                    memcpy(rgb, grey, sizeof rgb);
            } else {
                double a = td_map_cell(m, TD_MAP_AMPLITUDE, d, j, i);
                td_colormap_viridis(isfinite(a) && hi > lo ? (a - lo) / (hi - lo) : NAN, rgb);
            }
            put_px(data, stride, extra + ny - 1 - j, i, rgb, 1.0);
        }
    cairo_surface_mark_dirty(img);
    return img;
}

/* Three diagonal strokes across each cell in `hatched` (lower left to
 * upper right), as one line series broken by NaN. */
static td_series *hatch_series(builder *b, td_panel *p, const char *label, double dx, double dy, int color)
{
    const td_map_result *m = b->map;
    const int nx = m->spec.nx, ny = m->spec.ny;
    int cells = 0;
    for (int k = 0; k < nx * ny; k++)
        cells += b->hatched[k];
    const int per = 9; /* 3 strokes of 2 points and a break */
    const int room = cells > 0 ? cells * per : 1;
    double *x = scratch_alloc(&b->sc, room), *y = scratch_alloc(&b->sc, room);
    if (!x || !y)
        return NULL;
    int n = 0;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            if (!b->hatched[j * nx + i])
                continue;
            double x0 = m->xs[i] - 0.5 * dx, y0 = m->ys[j] - 0.5 * dy;
            /* the diagonal, and the two strokes half a cell either side of it */
            const double s[3][4] = {{0.0, 0.0, 1.0, 1.0}, {0.5, 0.0, 1.0, 0.5}, {0.0, 0.5, 0.5, 1.0}};
            for (int k = 0; k < 3; k++) {
                x[n] = x0 + s[k][0] * dx;
                y[n++] = y0 + s[k][1] * dy;
                x[n] = x0 + s[k][2] * dx;
                y[n++] = y0 + s[k][3] * dy;
                x[n] = NAN;
                y[n++] = NAN;
            }
        }
    td_series *sr = add_series(p, label, NULL, x, y, n, TD_SERIES_LINE);
    sr->width = 0.7;
    sr->color = color;
    return sr;
}

/* a black dot in a yellow ring: it reads on the regimes' colours and on
 * the dark end of the amplitude's map alike */
static void mark_series(builder *b, td_panel *p, const char *label)
{
    if (!isfinite(b->mark_x) || !isfinite(b->mark_y))
        return;
    td_series *ring = add_series(p, NULL, NULL, &b->mark_x, &b->mark_y, 1, TD_SERIES_SCATTER);
    ring->width = 10.0;
    ring->color = 7;
    td_series *sr = add_series(p, label, NULL, &b->mark_x, &b->mark_y, 1, TD_SERIES_SCATTER);
    sr->width = 6.0;
    sr->color = 6;
}

/* An axis of the map as markup: the derived quantities' symbols, a key's
 * label with its underscores literal. */
static const char *map_axis_label(char *buf, size_t size, const td_sweep_param *sp)
{
    if (sp->kind == TD_SWEEP_OMEGA_E)
        return "\\omega_{e} = mesh frequency / natural frequency";
    if (sp->kind == TD_SWEEP_F_M)
        return "f_{m} = mean force / (b k_{ref})";
    if (sp->kind == TD_SWEEP_F_E)
        return "f_{e} = STE amplitude / b";
    size_t k = 0;
    for (const char *c = sp->label; *c && k + 3 < size; c++) {
        if (*c == '_' || *c == '^' || *c == '{' || *c == '}' || *c == '\\')
            buf[k++] = '\\';
        buf[k++] = *c;
    }
    buf[k] = '\0';
    return buf;
}

td_status fig_map(builder *b)
{
    const td_map_result *m = b->map;
    if (!m || m->rows_done != m->spec.ny || m->spec.nx < 2 || m->spec.ny < 2)
        return TD_ERR_INVALID;
    const int nx = m->spec.nx, ny = m->spec.ny;
    const double dx = (m->xs[nx - 1] - m->xs[0]) / (nx - 1), dy = (m->ys[ny - 1] - m->ys[0]) / (ny - 1);
    /* the marked point only inside the map */
    if (!(b->mark_x >= m->xs[0] - 0.5 * dx && b->mark_x <= m->xs[nx - 1] + 0.5 * dx &&
          b->mark_y >= m->ys[0] - 0.5 * dy && b->mark_y <= m->ys[ny - 1] + 0.5 * dy))
        b->mark_x = b->mark_y = NAN;
    b->hatched = (unsigned char *)scratch_alloc(&b->sc, nx * ny);
    if (!b->hatched)
        return TD_ERR_NOMEM;
    int hyst = 0;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++)
            hyst += b->hatched[j * nx + i] = td_map_hysteresis(m, j, i);
    /* the amplitude's range over the drawn branch */
    const td_sweep_direction d = map_shown(m);
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    bool regimes[3] = {false, false, false};
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            double a = td_map_cell(m, TD_MAP_AMPLITUDE, d, j, i), g = td_map_cell(m, TD_MAP_REGIME, d, j, i);
            if (isfinite(a)) {
                lo = fmin(lo, a);
                hi = fmax(hi, a);
            }
            if (isfinite(g) && g >= 0 && g <= 2)
                regimes[(int)g] = true;
        }
    if (!(hi >= lo)) {
        lo = 0.0;
        hi = 1.0;
    } else if (hi == lo)
        hi = lo + 1.0;
    if (!(b->image = map_image(m, 0, true, lo, hi)) || !(b->image2 = map_image(m, 0, false, lo, hi)))
        return TD_ERR_NOMEM;
    b->fig.rows = 2;
    b->fig.cols = 1;
    b->fig.share_x = true;
    b->fig.width_pt = TD_JOURNAL_DOUBLE_PT;
    b->fig.height_pt = 560;
    const bool both = td_map_branch(m, 0, TD_SWEEP_UP) && td_map_branch(m, 0, TD_SWEEP_DOWN);
    const char *dir = !m->spec.sweep.continuation ? "each cell from rest"
                      : d == TD_SWEEP_UP           ? "speed up"
                                                   : "speed down";
    snprintf(b->title[0], sizeof b->title[0], "(a) impact regime, %s model, %s%s", m->model, dir,
             both ? " (hatched: up and down differ)" : "");
    snprintf(b->title[1], sizeof b->title[1], "(b) first-harmonic amplitude of x, %s", dir);
    const char *xl = map_axis_label(b->axis_label[0], sizeof b->axis_label[0], &m->x),
               *yl = map_axis_label(b->axis_label[1], sizeof b->axis_label[1], &m->y);
    td_panel *p = add_panel(b, b->title[0], xl, yl);
    p->x.lo = m->xs[0] - 0.5 * dx;
    p->x.hi = m->xs[nx - 1] + 0.5 * dx;
    p->y.lo = m->ys[0] - 0.5 * dy;
    p->y.hi = m->ys[ny - 1] + 0.5 * dy;
    p->image = b->image;
    p->tag = "(a) impact regime";
    /* the legend of the colours: an empty marker series per regime present */
    for (int g = 0; g < 3; g++)
        if (regimes[g]) {
            td_series *sr = add_series(p, regime_label[g], NULL, NULL, NULL, 0, TD_SERIES_SCATTER);
            sr->width = 8.0;
            sr->color = regime_color[g];
            sr->marker = TD_MARKER_SQUARE;
        }
    snprintf(b->hatch_label, sizeof b->hatch_label, "hysteresis: up and down differ (%d cells)", hyst);
    if (both && !hatch_series(b, p, b->hatch_label, dx, dy, 6))
        return TD_ERR_NOMEM;
    mark_series(b, p, b->mark_label);
    td_panel *q = add_panel(b, b->title[1], xl, yl);
    q->x.lo = p->x.lo;
    q->x.hi = p->x.hi;
    q->y.lo = m->ys[0] - 0.5 * dy;
    q->y.hi = m->ys[ny - 1] + 0.5 * dy;
    q->image = b->image2;
    q->colorbar_label = "amplitude of x (b)";
    q->colorbar_map = td_colormap_viridis;
    q->colorbar_lo = lo;
    q->colorbar_hi = hi;
    q->legend = false;
    q->tag = "(b) first-harmonic amplitude";
    /* yellow on the amplitude's colours, which start near black */
    if (both && !hatch_series(b, q, NULL, dx, dy, 7))
        return TD_ERR_NOMEM;
    mark_series(b, q, NULL);
    return TD_OK;
}

/* The cells beside the figure: both branches, the hysteresis test and
 * what the figure hatched, the marked point in the header. */
td_status map_write_csv(const builder *b, const char *path, td_error *err)
{
    const td_map_result *m = b->map;
    td_atomic_file af;
    td_status st = td_atomic_open(&af, path, err);
    if (st != TD_OK)
        return st;
    FILE *f = af.f;
    const td_map_spec *s = &m->spec;
    /* the comment block of the other figures' CSVs: the figure, the preset
     * and its overrides, then the map's own lines, then each column's unit */
    const char *c = b->fig.csv_comment;
    if (c && *c)
        for (const char *e; *c; c = *e ? e + 1 : e) {
            e = strchr(c, '\n');
            if (!e)
                e = c + strlen(c);
            fprintf(f, "# %.*s\n", (int)(e - c), c);
        }
    else
        fprintf(f, "# tribodyn %s figure: 2-D map, %s model\n", TD_VERSION, m->model);
    fprintf(f, "# 2-D map, %s model\n", m->model);
    fprintf(f, "# x=%s from %.10g to %.10g, %d values; y=%s from %.10g to %.10g, %d values\n", s->x_name, s->x_from,
            s->x_to, s->nx, s->y_name, s->y_from, s->y_to, s->ny);
    fprintf(f, "# continuation=%s transient_periods=%d sampled_periods=%d\n", td_map_continuation_name(&s->sweep),
            s->sweep.transient_periods, s->sweep.sampled_periods);
    if (isfinite(b->mark_x) && isfinite(b->mark_y))
        fprintf(f, "# marked: %s at x=%.10g y=%.10g\n", b->mark_label ? b->mark_label : "point", b->mark_x,
                b->mark_y);
    else
        fprintf(f, "# marked: none (the point is outside the map)\n");
    fprintf(f, "# drawn: the %s branch; regime 0 no impact, 1 single-sided, 2 double-sided; period in mesh periods "
               "(0: none up to 16); amplitude: first harmonic of x = DTE / b; empty: none (failed or no such branch)\n",
            td_sweep_direction_name(map_shown(m)));
    static const char *const units[12][2] = {
        {"ix", "index of the cell along x, from 0"},
        {"iy", "index of the cell along y, from 0"},
        {"x", NULL},
        {"y", NULL},
        {"period_up", "mesh periods, speed up (0: none up to 16)"},
        {"regime_up", "0 no impact, 1 single-sided, 2 double-sided, speed up"},
        {"amplitude_up", "first harmonic of x = DTE / b, dimensionless, speed up"},
        {"period_down", "mesh periods, speed down"},
        {"regime_down", "as regime_up, speed down"},
        {"amplitude_down", "as amplitude_up, speed down"},
        {"hysteresis", "1 where up and down differ (td_map_hysteresis)"},
        {"hatched", "1 where the figure hatches the cell"},
    };
    for (int k = 0; k < 12; k++)
        fprintf(f, "# %s: %s\n", units[k][0],
                units[k][1] ? units[k][1] : k == 2 ? m->x.label : m->y.label);
    fprintf(f, "ix,iy,x,y,period_up,regime_up,amplitude_up,period_down,regime_down,amplitude_down,hysteresis,hatched\n");
    for (int j = 0; j < s->ny; j++)
        for (int i = 0; i < s->nx; i++) {
            fprintf(f, "%d,%d,%.10g,%.10g", i, j, m->xs[i], m->ys[j]);
            const td_sweep_direction dirs[2] = {TD_SWEEP_UP, TD_SWEEP_DOWN};
            const td_map_quantity qs[3] = {TD_MAP_PERIOD, TD_MAP_REGIME, TD_MAP_AMPLITUDE};
            for (int d = 0; d < 2; d++)
                for (int k = 0; k < 3; k++) {
                    double v = td_map_cell(m, qs[k], dirs[d], j, i);
                    if (isfinite(v))
                        fprintf(f, ",%.10g", v);
                    else
                        fputc(',', f);
                }
            fprintf(f, ",%d,%d\n", td_map_hysteresis(m, j, i) ? 1 : 0, b->hatched ? b->hatched[j * s->nx + i] : 0);
        }
    return td_atomic_commit(&af, err);
}
