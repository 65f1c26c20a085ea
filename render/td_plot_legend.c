/* The legend of a panel: its entries, a box placed where it covers the
 * least data (an occupancy grid of the series as drawn), and the room it
 * asks above the data when it cannot avoid them. */
#include "td_plot_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* the legend's occupancy grid over the data rectangle */
#define GX 64
#define GY 48

#define LEGEND_MAX 64
#define LG_PAD 4.0
#define LG_SAMPLE 18.0
#define LG_GAP 4.0
#define LG_ROW (FS_LEGEND * 1.4)
#define LG_INSET 4.0
#define LG_SPACING 8.0 /* between entries of a legend laid out in rows */
#define TEXT_WEIGHT 100000 /* an occupancy cell under text: never covered */

/* the sample's length: at least two periods of the longest dash pattern */
static double sample_len(const pstate *s, const int *idx, int n)
{
    double len = LG_SAMPLE;
    for (int k = 0; k < n; k++) {
        const td_series *se = &s->p->series[idx[k]];
        double d[4];
        int nd;
        if (se->kind == TD_SERIES_LINE)
            len = fmax(len, 2 * plot_dash_pattern(se, fmin(plot_series_width(se), 2), d, &nd) + 1);
    }
    return fmin(len, 40);
}

static void legend_sample(cairo_t *cr, const td_series *se, double x, double y, double len)
{
    double lw = plot_series_width(se);
    switch (se->kind) {
    case TD_SERIES_SCATTER: {
        td_marker m = plot_series_marker(se);
        double d = fmax(lw, 3.6);
        plot_marker_path(cr, m, x + len / 2, y, d);
        if (plot_marker_stroked(m)) {
            cairo_set_line_width(cr, plot_marker_line(d));
            cairo_stroke(cr);
        } else
            cairo_fill(cr);
        break;
    }
    case TD_SERIES_STEM:
        cairo_set_line_width(cr, lw);
        cairo_set_dash(cr, NULL, 0, 0);
        cairo_move_to(cr, x + len / 2, y + 3.5);
        cairo_line_to(cr, x + len / 2, y - 2.5);
        cairo_stroke(cr);
        cairo_arc(cr, x + len / 2, y - 2.5, lw + 0.7, 0, 2 * M_PI);
        cairo_fill(cr);
        break;
    case TD_SERIES_LINE:
    default:
        cairo_set_line_width(cr, fmin(lw, 4));
        plot_set_dash(cr, se, fmin(lw, 2));
        cairo_move_to(cr, x, y);
        cairo_line_to(cr, x + len, y);
        cairo_stroke(cr);
        cairo_set_dash(cr, NULL, 0, 0);
        if (se->marker != TD_MARKER_AUTO) {
            td_marker m = plot_series_marker(se);
            double d = fmax(3.2, 2.6 * fmin(lw, 2));
            plot_marker_path(cr, m, x + len / 2, y, d);
            if (plot_marker_stroked(m)) {
                cairo_set_line_width(cr, plot_marker_line(d));
                cairo_stroke(cr);
            } else
                cairo_fill(cr);
        }
        break;
    }
}

/* Where the data are: a coarse grid of counts over the data rectangle, the
 * series traced as they are drawn (lines through every cell they cross). */
typedef struct {
    int *cells; /* GX x GY counts */
} occupancy;

static void occ_mark(occupancy *o, double u, double w)
{
    if (!(u >= 0 && u <= 1 && w >= 0 && w <= 1))
        return;
    int i = (int)(u * GX), j = (int)(w * GY);
    if (i >= GX)
        i = GX - 1;
    if (j >= GY)
        j = GY - 1;
    o->cells[j * GX + i]++;
}

static void occ_segment(occupancy *o, double au, double aw, double bu, double bw)
{
    double steps = ceil(fmax(fabs(bu - au) * GX, fabs(bw - aw) * GY) * 2);
    int n = steps > 4 * (GX + GY) ? 4 * (GX + GY) : (int)steps;
    for (int i = 0; i <= n; i++) {
        double t = n > 0 ? (double)i / n : 0;
        occ_mark(o, au + t * (bu - au), aw + t * (bw - aw));
    }
}

static void occ_build(occupancy *o, const pstate *s)
{
    const td_panel *p = s->p;
    /* an image (a map, a basin) is data over the whole rectangle: a legend
     * inside would hide some of it */
    if (p->image && !s->fills)
        for (int c = 0; c < GX * GY; c++)
            o->cells[c]++;
    for (int j = 0; j < p->nseries; j++) {
        const td_series *se = &p->series[j];
        if (!plot_series_usable(se))
            continue;
        const axis *ya = plot_y_of(s, se);
        double base = ya->log ? 0 : plot_clampd(plot_frac(ya, 0), 0, 1);
        bool prev = false;
        double pu = 0, pw = 0;
        for (int i = 0; i < se->n; i++) {
            if (!plot_point_ok(s, se, i)) {
                prev = false;
                continue;
            }
            double u = plot_frac(&s->x, se->x[i]), w = plot_frac(ya, se->y[i]);
            /* a point of a scatter, and (the last branch) the first point of a line */
            if (se->kind == TD_SERIES_SCATTER)
                occ_mark(o, u, w); /* NOLINT(bugprone-branch-clone) */
            else if (se->kind == TD_SERIES_STEM) {
                if (u >= 0 && u <= 1)
                    occ_segment(o, u, base, u, plot_clampd(w, 0, 1));
            } else if (prev) {
                double au = pu, aw = pw, bu = u, bw = w;
                bool c0, c1;
                if (plot_clip_segment(&au, &aw, &bu, &bw, &c0, &c1))
                    occ_segment(o, au, aw, bu, bw);
            } else
                occ_mark(o, u, w);
            prev = true;
            pu = u;
            pw = w;
        }
    }
}

static void occ_text(occupancy *o, cairo_t *cr, const pstate *s)
{
    double b[16][4];
    int n = plot_inner_text_boxes(cr, s, b, 16);
    for (int k = 0; k < n; k++) {
        double u0 = (b[k][0] - s->rx) / s->rw, u1 = (b[k][0] + b[k][2] - s->rx) / s->rw;
        double w1 = (s->ry + s->rh - b[k][1]) / s->rh, w0 = (s->ry + s->rh - b[k][1] - b[k][3]) / s->rh;
        int i0 = (int)floor(plot_clampd(u0, 0, 1) * GX), i1 = (int)ceil(plot_clampd(u1, 0, 1) * GX);
        int j0 = (int)floor(plot_clampd(w0, 0, 1) * GY), j1 = (int)ceil(plot_clampd(w1, 0, 1) * GY);
        for (int j = j0; j < j1 && j < GY; j++)
            for (int i = i0; i < i1 && i < GX; i++)
                o->cells[j * GX + i] += TEXT_WEIGHT;
    }
}

static double box_cost(const occupancy *o, const pstate *s, double bx, double by, double bw, double bh)
{
    /* the cells under the box, and a rim around it */
    const double rim = 3;
    double u0 = (bx - rim - s->rx) / s->rw, u1 = (bx + bw + rim - s->rx) / s->rw;
    double w0 = (s->ry + s->rh - (by + bh + rim)) / s->rh, w1 = (s->ry + s->rh - (by - rim)) / s->rh;
    int i0 = (int)floor(plot_clampd(u0, 0, 1) * GX), i1 = (int)ceil(plot_clampd(u1, 0, 1) * GX);
    int j0 = (int)floor(plot_clampd(w0, 0, 1) * GY), j1 = (int)ceil(plot_clampd(w1, 0, 1) * GY);
    double cost = 0;
    for (int j = j0; j < j1 && j < GY; j++)
        for (int i = i0; i < i1 && i < GX; i++)
            cost += o->cells[j * GX + i];
    return cost;
}


typedef struct {
    int idx[LEGEND_MAX], n;
    double x, y, w, h;
    double cost; /* data cells under the box where it goes */
    double sample;
    bool fits;
} legend_box;

static int legend_entries(const td_panel *p, int *idx)
{
    int n = 0;
    for (int j = 0; j < p->nseries && n < LEGEND_MAX; j++)
        if (plot_has_text(p->series[j].label))
            idx[n++] = j;
    return n;
}

/* the entries, the box size, and the place among the corners and the top
 * and bottom edges that covers the least data (a tie keeps the earlier) */
static bool legend_place(cairo_t *cr, const pstate *s, const occupancy *o, legend_box *g)
{
    const td_panel *p = s->p;
    double maxw = 0;
    g->n = legend_entries(p, g->idx);
    if (g->n == 0)
        return false;
    g->sample = sample_len(s, g->idx, g->n);
    for (int k = 0; k < g->n; k++) {
        td_text_extent e;
        td_text_measure(cr, p->series[g->idx[k]].label, FS_LEGEND, &e);
        maxw = fmax(maxw, e.width);
    }
    /* only as many entries as fit in the data area; a legend cut short or
     * too wide for it is put above it (g->fits false) */
    int fit = (int)((s->rh - 2 * LG_INSET - 2 * LG_PAD + (LG_ROW - FS_LEGEND)) / LG_ROW);
    if (fit < 1)
        fit = 1;
    g->fits = g->n <= fit && 2 * LG_PAD + g->sample + LG_GAP + maxw <= s->rw - 2 * LG_INSET;
    if (g->n > fit)
        g->n = fit;
    maxw = fmin(maxw, fmax(40, s->rw - 2 * LG_INSET - 2 * LG_PAD - g->sample - LG_GAP));
    g->w = 2 * LG_PAD + g->sample + LG_GAP + maxw;
    g->h = 2 * (LG_PAD - 1.5) + g->n * LG_ROW;
    /* corners first, then along the top and bottom edges, then the sides'
     * middles and the inside (a gap between curves far apart) */
    static const double along[25][2] = {
        {1, 0},      {0, 0},      {1, 1},     {0, 1},      {0.5, 0},    {0.5, 1},    {0.25, 0},
        {0.75, 0},   {0.25, 1},   {0.75, 1},  {1, 0.5},    {0, 0.5},    {1, 0.33},   {0, 0.33},
        {1, 0.67},   {0, 0.67},   {0.5, 0.5}, {0.25, 0.5}, {0.75, 0.5}, {0.5, 0.33}, {0.5, 0.67},
        {0.25, 0.33}, {0.75, 0.33}, {0.25, 0.67}, {0.75, 0.67}};
    double left = s->rx + LG_INSET, span_x = fmax(0, s->rw - 2 * LG_INSET - g->w);
    double top = s->ry + LG_INSET, span_y = fmax(0, s->rh - 2 * LG_INSET - g->h);
    g->x = left + span_x;
    g->y = top;
    g->cost = INFINITY;
    for (int c = 0; c < 25; c++) {
        double cx = left + along[c][0] * span_x, cy = top + along[c][1] * span_y;
        double cost = o->cells ? box_cost(o, s, cx, cy, g->w, g->h) : 0;
        if (cost < g->cost) {
            g->cost = cost;
            g->x = cx;
            g->y = cy;
        }
    }
    return true;
}

static void draw_legend(cairo_t *cr, const pstate *s, const legend_box *g)
{
    const td_panel *p = s->p;
    cairo_save(cr);
    cairo_rectangle(cr, g->x, g->y, g->w, g->h);
    cairo_set_source_rgba(cr, 1, 1, 1, 0.9);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.7, 0.7, 0.7);
    cairo_set_line_width(cr, 0.5);
    cairo_stroke(cr);
    double mid = plot_digit_mid(cr);
    for (int k = 0; k < g->n; k++) {
        const td_series *se = &p->series[g->idx[k]];
        double rgb[3];
        td_plot_color(plot_series_color(p, g->idx[k]), rgb);
        plot_set_rgb(cr, rgb);
        double yc = g->y + LG_PAD - 1.5 + LG_ROW * (k + 0.5);
        legend_sample(cr, se, g->x + LG_PAD, yc, g->sample);
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_save(cr);
        cairo_rectangle(cr, g->x, g->y, g->w - LG_PAD / 2, g->h);
        cairo_clip(cr);
        td_text_draw(cr, se->label, FS_LEGEND, g->x + LG_PAD + g->sample + LG_GAP, yc + mid, 0, 0,
                     TD_TEXT_BASELINE);
        cairo_restore(cr);
    }
    cairo_restore(cr);
}

static void occ_init(occupancy *o, cairo_t *cr, const pstate *s)
{
    o->cells = calloc(GX * GY, sizeof(int));
    if (!o->cells)
        return;
    occ_build(o, s);
    occ_text(o, cr, s);
}

double plot_legend_headroom(cairo_t *cr, const pstate *s)
{
    occupancy o;
    occ_init(&o, cr, s);
    if (!o.cells)
        return 0;
    legend_box g;
    double headroom = 0;
    if (legend_place(cr, s, &o, &g) && !g.fits)
        headroom = 1; /* never inside */
    else if (g.cost > 0)
        headroom = (g.h + LG_INSET + 4) / s->rh;
    free(o.cells);
    return headroom;
}

bool plot_legend_box(cairo_t *cr, const pstate *s, double box[4], double *cost)
{
    occupancy o;
    occ_init(&o, cr, s);
    legend_box g;
    bool ok = legend_place(cr, s, &o, &g);
    if (ok) {
        box[0] = g.x;
        box[1] = g.y;
        box[2] = g.w;
        box[3] = g.h;
        *cost = !g.fits ? INFINITY : o.cells ? g.cost : 0;
    }
    free(o.cells);
    return ok;
}

/* The legend in rows above the data, entries side by side: the entry
 * widths, and the rows they take within w (at least one entry a row). */
static int outside_rows(cairo_t *cr, const pstate *s, double w, const int *idx, int n, double sample, double *ew)
{
    int rows = n > 0 ? 1 : 0;
    double x = 0;
    for (int k = 0; k < n; k++) {
        td_text_extent e;
        td_text_measure(cr, s->p->series[idx[k]].label, FS_LEGEND, &e);
        ew[k] = fmin(sample + LG_GAP + e.width, fmax(w, sample + LG_GAP + 10));
        if (x > 0 && x + ew[k] > w) {
            rows++;
            x = 0;
        }
        x += ew[k] + LG_SPACING;
    }
    return rows;
}

/* a legend above the data starts at the frame's left edge and may take
 * the cell's width from there (a narrow data rectangle between wide
 * margins), or the frame's when that is wider */
double plot_legend_outside_left(const pstate *s)
{
    return s->rx;
}

double plot_legend_outside_width(const pstate *s, double cell_w)
{
    return fmax(s->rw, s->cx + cell_w - PAD / 2 - s->rx);
}

double plot_legend_outside_height(cairo_t *cr, const pstate *s, double w)
{
    int idx[LEGEND_MAX] = {0};
    double ew[LEGEND_MAX];
    int n = legend_entries(s->p, idx);
    int rows = outside_rows(cr, s, w, idx, n, sample_len(s, idx, n), ew);
    return rows * LG_ROW;
}

void plot_legend_outside_box(cairo_t *cr, const pstate *s, double box[4])
{
    int idx[LEGEND_MAX] = {0};
    double ew[LEGEND_MAX];
    int n = legend_entries(s->p, idx);
    double sample = sample_len(s, idx, n);
    double w = plot_legend_outside_width(s, s->cw);
    int rows = outside_rows(cr, s, w, idx, n, sample, ew);
    double widest = 0, x = 0;
    for (int k = 0; k < n; k++) { /* the rows as drawn: the widest one */
        if (x > 0 && x + ew[k] > w)
            x = 0;
        x += ew[k];
        widest = fmax(widest, x);
        x += LG_SPACING;
    }
    double bottom = plot_legend_outside_bottom(cr, s);
    box[0] = plot_legend_outside_left(s);
    box[1] = bottom - rows * LG_ROW;
    box[2] = widest;
    box[3] = rows * LG_ROW;
}

static void draw_outside(cairo_t *cr, const pstate *s)
{
    int idx[LEGEND_MAX] = {0};
    double ew[LEGEND_MAX];
    int n = legend_entries(s->p, idx);
    double sample = sample_len(s, idx, n);
    double w = plot_legend_outside_width(s, s->cw), left = plot_legend_outside_left(s);
    int rows = outside_rows(cr, s, w, idx, n, sample, ew);
    double bottom = plot_legend_outside_bottom(cr, s);
    double top = bottom - rows * LG_ROW, mid = plot_digit_mid(cr);
    double x = 0;
    int row = 0;
    cairo_save(cr);
    for (int k = 0; k < n; k++) {
        if (x > 0 && x + ew[k] > w) {
            row++;
            x = 0;
        }
        const td_series *se = &s->p->series[idx[k]];
        double yc = top + LG_ROW * (row + 0.5), x0 = left + x;
        double rgb[3];
        td_plot_color(plot_series_color(s->p, idx[k]), rgb);
        plot_set_rgb(cr, rgb);
        legend_sample(cr, se, x0, yc, sample);
        cairo_set_source_rgb(cr, 0, 0, 0);
        plot_fitted ft; /* an entry wider than the panel ellipsized */
        plot_fit_text(cr, se->label, FS_LEGEND, FS_LEGEND, ew[k] - sample - LG_GAP, 1, &ft);
        td_text_draw(cr, ft.text[0], FS_LEGEND, x0 + sample + LG_GAP, yc + mid, 0, 0, TD_TEXT_BASELINE);
        x += ew[k] + LG_SPACING;
    }
    cairo_restore(cr);
}

void plot_legend_draw(cairo_t *cr, const pstate *s)
{
    if (s->legend_outside) {
        draw_outside(cr, s);
        return;
    }
    occupancy o;
    occ_init(&o, cr, s); /* without it the legend goes top right */
    legend_box g;
    if (legend_place(cr, s, &o, &g))
        draw_legend(cr, s, &g);
    free(o.cells);
}
