/* The figure engine: drawing (series, images, grid, axes, colour bar,
 * panels) and td_plot_draw, which lays the figure out (td_plot_layout.c),
 * draws its panels and their legends (td_plot_legend.c). The files are
 * td_plot_file.c's.
 *
 * All coordinates reach Cairo through plot_frac() and the segment clipper,
 * so NaN, infinities or 1e300 never do: Cairo's 24.8 fixed point would turn
 * them into garbage strokes, not errors. */
#include "td_plot_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- drawing ---- */

double plot_clampd(double v, double lo, double hi)
{
    if (!(v >= lo)) /* NaN too */
        return lo;
    return v > hi ? hi : v;
}

void plot_set_rgb(cairo_t *cr, const double rgb[3])
{
    cairo_set_source_rgb(cr, rgb[0], rgb[1], rgb[2]);
}

static double X(const pstate *s, double u)
{
    return s->rx + u * s->rw;
}

static double Y(const pstate *s, double w)
{
    return s->ry + s->rh - w * s->rh;
}

/* Clips a segment in panel fractions to the panel with a small margin. */
bool plot_clip_segment(double *ax, double *ay, double *bx, double *by, bool *c0, bool *c1)
{
    static const double box[4] = {-0.02, 1.02, -0.02, 1.02};
    return td_clip_segment(box, ax, ay, bx, by, c0, c1);
}

const axis *plot_y_of(const pstate *s, const td_series *se)
{
    return se->axis == 1 ? &s->y2 : &s->y;
}

bool plot_point_ok(const pstate *s, const td_series *se, int i)
{
    return plot_value_ok(se->x[i], s->x.log) && plot_value_ok(se->y[i], plot_y_of(s, se)->log);
}

double plot_series_width(const td_series *se)
{
    if (plot_finite_pos(se->width) && se->width < 50)
        return se->width;
    return se->kind == TD_SERIES_SCATTER ? MARKER_D : se->kind == TD_SERIES_STEM ? STEM_W : LINE_W;
}

td_dash plot_series_dash(const td_series *se)
{
    if (se->dash <= TD_DASH_AUTO || se->dash > TD_DASH_DASHDOT)
        return se->dashed ? TD_DASH_DASHED : TD_DASH_SOLID;
    return se->dash;
}

td_marker plot_series_marker(const td_series *se)
{
    if (se->marker <= TD_MARKER_AUTO || se->marker > TD_MARKER_RING)
        return TD_MARKER_CIRCLE;
    return se->marker;
}

/* the dash lengths for a line of width lw, scaled with it so that a thick
 * line's dashes stay dashes; returns the period (0: solid) */
double plot_dash_pattern(const td_series *se, double lw, double d[4], int *n)
{
    switch (plot_series_dash(se)) {
    case TD_DASH_DASHED:
        d[0] = 3.5 * lw + 1;
        d[1] = 2.2 * lw + 0.8;
        *n = 2;
        break;
    case TD_DASH_DOTTED:
        d[0] = lw;
        d[1] = 1.5 * lw + 0.9;
        *n = 2;
        break;
    case TD_DASH_DASHDOT:
        d[0] = 3.5 * lw + 1;
        d[1] = 1.6 * lw + 0.8;
        d[2] = lw;
        d[3] = 1.6 * lw + 0.8;
        *n = 4;
        break;
    case TD_DASH_AUTO:
    case TD_DASH_SOLID:
    default: *n = 0; return 0;
    }
    double period = 0;
    for (int i = 0; i < *n; i++)
        period += d[i];
    return period;
}

void plot_set_dash(cairo_t *cr, const td_series *se, double lw)
{
    double d[4];
    int n;
    plot_dash_pattern(se, lw, d, &n);
    cairo_set_dash(cr, n > 0 ? d : NULL, n, 0);
}

bool plot_marker_stroked(td_marker m)
{
    return m == TD_MARKER_CROSS || m == TD_MARKER_PLUS || m == TD_MARKER_RING;
}

double plot_marker_line(double d)
{
    return fmax(0.4, 0.2 * d);
}

/* a marker of about the area of a circle of diameter d, centred on (x, y),
 * added to the path (filled, or stroked when plot_marker_stroked) */
void plot_marker_path(cairo_t *cr, td_marker m, double x, double y, double d)
{
    double r = d / 2;
    cairo_new_sub_path(cr);
    switch (m) {
    case TD_MARKER_SQUARE: cairo_rectangle(cr, x - 0.886 * r, y - 0.886 * r, 1.772 * r, 1.772 * r); break;
    case TD_MARKER_TRIANGLE: /* centroid on the point */
        cairo_move_to(cr, x, y - 1.35 * r);
        cairo_line_to(cr, x + 1.17 * r, y + 0.675 * r);
        cairo_line_to(cr, x - 1.17 * r, y + 0.675 * r);
        cairo_close_path(cr);
        break;
    case TD_MARKER_DIAMOND:
        cairo_move_to(cr, x, y - 1.25 * r);
        cairo_line_to(cr, x + 1.25 * r, y);
        cairo_line_to(cr, x, y + 1.25 * r);
        cairo_line_to(cr, x - 1.25 * r, y);
        cairo_close_path(cr);
        break;
    case TD_MARKER_CROSS:
        cairo_move_to(cr, x - r, y - r);
        cairo_line_to(cr, x + r, y + r);
        cairo_move_to(cr, x - r, y + r);
        cairo_line_to(cr, x + r, y - r);
        break;
    case TD_MARKER_PLUS:
        cairo_move_to(cr, x - 1.2 * r, y);
        cairo_line_to(cr, x + 1.2 * r, y);
        cairo_move_to(cr, x, y - 1.2 * r);
        cairo_line_to(cr, x, y + 1.2 * r);
        break;
    case TD_MARKER_RING: /* the same path as a circle: stroked, not filled (marker_paint) */
    case TD_MARKER_AUTO:
    case TD_MARKER_CIRCLE:
    default: cairo_arc(cr, x, y, r, 0, 2 * M_PI); break;
    }
}

static void marker_paint(cairo_t *cr, td_marker m, double d)
{
    if (plot_marker_stroked(m)) {
        cairo_set_dash(cr, NULL, 0, 0);
        cairo_set_line_width(cr, plot_marker_line(d));
        cairo_stroke(cr);
    } else
        cairo_fill(cr);
}

static void draw_line(cairo_t *cr, const pstate *s, const td_series *se, double lw)
{
    const axis *ya = plot_y_of(s, se);
    bool prev = false, pen = false;
    double pu = 0, pw = 0;
    /* isolated points (a single point, or one between NaNs) become dots */
    int dots = 0;
    for (int i = 0; i < se->n; i++) {
        if (!plot_point_ok(s, se, i)) {
            prev = pen = false;
            continue;
        }
        double u = plot_frac(&s->x, se->x[i]), w = plot_frac(ya, se->y[i]);
        if (prev) {
            double au = pu, aw = pw, bu = u, bw = w;
            bool c0, c1;
            if (plot_clip_segment(&au, &aw, &bu, &bw, &c0, &c1)) {
                if (!pen || c0)
                    cairo_move_to(cr, X(s, au), Y(s, aw));
                cairo_line_to(cr, X(s, bu), Y(s, bw));
                pen = !c1;
            } else
                pen = false;
        } else {
            bool next_ok = i + 1 < se->n && plot_point_ok(s, se, i + 1);
            if (!next_ok && u >= 0 && u <= 1 && w >= 0 && w <= 1)
                dots++;
        }
        prev = true;
        pu = u;
        pw = w;
    }
    cairo_stroke(cr);
    if (dots == 0)
        return;
    prev = false;
    for (int i = 0; i < se->n; i++) {
        bool ok = plot_point_ok(s, se, i);
        bool next_ok = i + 1 < se->n && plot_point_ok(s, se, i + 1);
        if (ok && !prev && !next_ok) {
            double u = plot_frac(&s->x, se->x[i]), w = plot_frac(ya, se->y[i]);
            if (u >= 0 && u <= 1 && w >= 0 && w <= 1) {
                cairo_new_sub_path(cr);
                cairo_arc(cr, X(s, u), Y(s, w), fmax(1.2, lw), 0, 2 * M_PI);
            }
        }
        prev = ok;
    }
    cairo_fill(cr);
}

/* markers at the points of a scatter, or at some points of a line that
 * asks for them (every point up to 60, else about 12 along the series) */
static void draw_markers(cairo_t *cr, const pstate *s, const td_series *se, double d, int every)
{
    const axis *ya = plot_y_of(s, se);
    td_marker m = plot_series_marker(se);
    int pending = 0;
    for (int i = 0; i < se->n; i += every) {
        if (!plot_point_ok(s, se, i))
            continue;
        double u = plot_frac(&s->x, se->x[i]), w = plot_frac(ya, se->y[i]);
        if (u < -0.01 || u > 1.01 || w < -0.01 || w > 1.01)
            continue;
        plot_marker_path(cr, m, X(s, u), Y(s, w), d);
        if (++pending == 4096) { /* bounded path size for a Poincare section of a million points */
            marker_paint(cr, m, d);
            pending = 0;
        }
    }
    marker_paint(cr, m, d);
}

static void draw_scatter(cairo_t *cr, const pstate *s, const td_series *se, double d)
{
    draw_markers(cr, s, se, d, 1);
}

static void draw_stems(cairo_t *cr, const pstate *s, const td_series *se, double lw)
{
    const axis *ya = plot_y_of(s, se);
    double base = ya->log ? 0 : plot_clampd(plot_frac(ya, 0), 0, 1);
    int count = 0;
    for (int i = 0; i < se->n; i++) {
        if (!plot_point_ok(s, se, i))
            continue;
        double u = plot_frac(&s->x, se->x[i]), w = plot_clampd(plot_frac(ya, se->y[i]), -0.02, 1.02);
        if (u < 0 || u > 1)
            continue;
        cairo_move_to(cr, X(s, u), Y(s, base));
        cairo_line_to(cr, X(s, u), Y(s, w));
        count++;
    }
    cairo_stroke(cr);
    if (count == 0 || count > 60)
        return; /* heads only where they can be told apart */
    for (int i = 0; i < se->n; i++) {
        if (!plot_point_ok(s, se, i))
            continue;
        double u = plot_frac(&s->x, se->x[i]), w = plot_frac(ya, se->y[i]);
        if (u < 0 || u > 1 || w < 0 || w > 1)
            continue;
        cairo_new_sub_path(cr);
        cairo_arc(cr, X(s, u), Y(s, w), lw + 0.8, 0, 2 * M_PI);
    }
    cairo_fill(cr);
}

/* colour index of each series: explicit ones as given, the rest the next
 * colours of the cycle not taken explicitly in the panel */
int plot_series_color(const td_panel *p, int j)
{
    const td_series *se = &p->series[j];
    int nc = td_plot_color_count();
    if (se->color >= 0)
        return se->color % nc;
    bool used[64] = {false};
    for (int q = 0; q < p->nseries; q++)
        if (p->series[q].color >= 0)
            used[p->series[q].color % nc] = true;
    int auto_index = 0;
    for (int q = 0; q < j; q++)
        if (p->series[q].color < 0)
            auto_index++;
    int free_count = 0;
    for (int c = 0; c < nc; c++)
        free_count += !used[c];
    if (free_count == 0)
        return auto_index % nc;
    int want = auto_index % free_count;
    for (int c = 0; c < nc; c++)
        if (!used[c] && want-- == 0)
            return c;
    return 0;
}

static void draw_series(cairo_t *cr, const pstate *s)
{
    const td_panel *p = s->p;
    for (int j = 0; j < p->nseries; j++) {
        const td_series *se = &p->series[j];
        if (!plot_series_usable(se))
            continue;
        double rgb[3], lw = plot_series_width(se);
        /* lines stop at the frame; a marker on it is drawn whole */
        double m = se->kind == TD_SERIES_SCATTER ? lw / 2 + 1 : 1;
        cairo_save(cr);
        cairo_rectangle(cr, s->rx - m, s->ry - m, s->rw + 2 * m, s->rh + 2 * m);
        cairo_clip(cr);
        cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
        cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
        td_plot_color(plot_series_color(p, j), rgb);
        plot_set_rgb(cr, rgb);
        cairo_set_line_width(cr, lw);
        plot_set_dash(cr, se, lw);
        switch (se->kind) {
        case TD_SERIES_SCATTER: draw_scatter(cr, s, se, lw); break;
        case TD_SERIES_STEM: draw_stems(cr, s, se, lw); break;
        case TD_SERIES_LINE:
        default:
            draw_line(cr, s, se, lw);
            if (se->marker != TD_MARKER_AUTO)
                draw_markers(cr, s, se, fmax(3.2, 2.6 * lw), se->n <= 60 ? 1 : (se->n + 11) / 12);
            break;
        }
        cairo_restore(cr);
    }
}

static void draw_image(cairo_t *cr, cairo_surface_t *img, double x, double y, double w, double h, bool keep_aspect)
{
    if (!img || cairo_surface_status(img) != CAIRO_STATUS_SUCCESS ||
        cairo_surface_get_type(img) != CAIRO_SURFACE_TYPE_IMAGE)
        return;
    int iw = cairo_image_surface_get_width(img), ih = cairo_image_surface_get_height(img);
    if (iw <= 0 || ih <= 0 || w <= 0 || h <= 0)
        return;
    double sx = w / iw, sy = h / ih;
    if (keep_aspect) {
        double sc = fmin(sx, sy);
        x += (w - iw * sc) / 2;
        y += (h - ih * sc) / 2;
        sx = sy = sc;
    }
    /* A map enlarged keeps its cells crisp. SVG and PDF viewers smooth
     * embedded images whatever Cairo's filter says, so the cells are
     * enlarged here, by whole pixels, to about twice the points they cover. */
    cairo_surface_t *big = NULL;
    if (fmin(sx, sy) >= 2) {
        int k = (int)ceil(2 * fmin(sx, sy));
        while (k > 1 && ((long)iw * k > 4096 || (long)ih * k > 4096))
            k--;
        if (k > 1) {
            big = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, iw * k, ih * k);
            if (cairo_surface_status(big) == CAIRO_STATUS_SUCCESS) {
                cairo_t *bc = cairo_create(big);
                cairo_scale(bc, k, k);
                cairo_set_source_surface(bc, img, 0, 0);
                cairo_pattern_set_filter(cairo_get_source(bc), CAIRO_FILTER_NEAREST);
                cairo_paint(bc);
                cairo_destroy(bc);
                sx /= k;
                sy /= k;
                img = big;
            } else {
                cairo_surface_destroy(big);
                big = NULL;
            }
        }
    }
    cairo_save(cr);
    cairo_rectangle(cr, x, y, cairo_image_surface_get_width(img) * sx, cairo_image_surface_get_height(img) * sy);
    cairo_clip(cr);
    cairo_translate(cr, x, y);
    cairo_scale(cr, sx, sy);
    cairo_set_source_surface(cr, img, 0, 0);
    cairo_pattern_set_filter(cairo_get_source(cr), fmin(sx, sy) >= 1 ? CAIRO_FILTER_NEAREST : CAIRO_FILTER_GOOD);
    cairo_paint(cr);
    cairo_restore(cr);
    if (big)
        cairo_surface_destroy(big);
}

static void draw_grid(cairo_t *cr, const pstate *s)
{
    cairo_save(cr);
    cairo_set_source_rgb(cr, 0.87, 0.87, 0.87);
    cairo_set_line_width(cr, 0.5);
    for (int i = 0; i < s->x.ticks.n; i++) {
        double u = plot_frac(&s->x, s->x.ticks.v[i]);
        if (u > 0.001 && u < 0.999) {
            cairo_move_to(cr, X(s, u), s->ry);
            cairo_line_to(cr, X(s, u), s->ry + s->rh);
        }
    }
    for (int i = 0; i < s->y.ticks.n; i++) {
        double w = plot_frac(&s->y, s->y.ticks.v[i]);
        if (w > 0.001 && w < 0.999) {
            cairo_move_to(cr, s->rx, Y(s, w));
            cairo_line_to(cr, s->rx + s->rw, Y(s, w));
        }
    }
    cairo_stroke(cr);
    cairo_restore(cr);
}

/* minor ticks of a log axis: 2..9 within each decade when decades are
 * ticked one by one, else the decades between the ticks */
static void log_minor(cairo_t *cr, const axis *a, bool horizontal, const pstate *s, double base, double dir)
{
    if (!a->log || a->ticks.step < 1 || fabs(a->l1 - a->l0) > 40)
        return;
    bool decades = a->ticks.step > 1;
    if (!decades && fabs(a->l1 - a->l0) > 12)
        return;
    int e0 = (int)floor(fmin(a->l0, a->l1)), e1 = (int)ceil(fmax(a->l0, a->l1));
    for (int e = e0; e <= e1; e++)
        for (int m = decades ? 1 : 2; m <= (decades ? 1 : 9); m++) {
            double v = m * pow(10.0, e);
            if (!plot_axis_has(a, v))
                continue;
            double f = plot_frac(a, v);
            if (horizontal) {
                cairo_move_to(cr, X(s, f), base);
                cairo_line_to(cr, X(s, f), base + dir * MINOR_LEN);
            } else {
                cairo_move_to(cr, base, Y(s, f));
                cairo_line_to(cr, base + dir * MINOR_LEN, Y(s, f));
            }
        }
}

/* the height of a digit: y tick labels are centred on it, so that labels
 * with and without superscripts sit alike */
double plot_digit_mid(cairo_t *cr)
{
    td_text_extent e;
    td_text_measure(cr, "0", FS_TICK, &e);
    return e.ascent / 2;
}

/* an axis label fitted into avail points and centred on c, kept within
 * [lo, hi] along its direction */
static void draw_axis_label(cairo_t *cr, const char *text, double x, double y, bool vertical, double lo, double hi,
                            td_text_valign valign)
{
    plot_fitted ft;
    plot_fit_text(cr, text, FS_LABEL, FS_TITLE_MIN, hi - lo, 1, &ft);
    td_text_extent e;
    td_text_measure(cr, ft.text[0], ft.size, &e);
    double c = vertical ? y : x;
    c = plot_clampd(c, lo + e.width / 2, fmax(lo + e.width / 2, hi - e.width / 2));
    if (vertical)
        td_text_draw(cr, ft.text[0], ft.size, x, c, -M_PI / 2, 0.5, valign);
    else
        td_text_draw(cr, ft.text[0], ft.size, c, y, 0, 0.5, valign);
}

static void draw_axes(cairo_t *cr, const pstate *s, const double *ylabel_rgb, const double *y2label_rgb)
{
    double bottom = s->ry + s->rh, right = s->rx + s->rw;
    cairo_save(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, TICK_W);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
    /* ticks point outwards: they never hide data */
    for (int i = 0; i < s->x.ticks.n; i++) {
        double xx = X(s, plot_frac(&s->x, s->x.ticks.v[i]));
        cairo_move_to(cr, xx, bottom);
        cairo_line_to(cr, xx, bottom + TICK_LEN);
    }
    log_minor(cr, &s->x, true, s, bottom, 1);
    for (int i = 0; i < s->y.ticks.n; i++) {
        double yy = Y(s, plot_frac(&s->y, s->y.ticks.v[i]));
        cairo_move_to(cr, s->rx, yy);
        cairo_line_to(cr, s->rx - TICK_LEN, yy);
    }
    log_minor(cr, &s->y, false, s, s->rx, -1);
    if (s->has_y2) {
        for (int i = 0; i < s->y2.ticks.n; i++) {
            double yy = Y(s, plot_frac(&s->y2, s->y2.ticks.v[i]));
            cairo_move_to(cr, right, yy);
            cairo_line_to(cr, right + TICK_LEN, yy);
        }
        log_minor(cr, &s->y2, false, s, right, 1);
    }
    cairo_stroke(cr);

    cairo_set_line_width(cr, FRAME_W);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_MITER);
    cairo_rectangle(cr, s->rx, s->ry, s->rw, s->rh);
    cairo_stroke(cr);

    double mid = plot_digit_mid(cr);
    if (s->x_labels) {
        double base = bottom + TICK_LEN + TICK_GAP + s->x.label_asc;
        for (int i = 0; i < s->x.ticks.n; i++)
            td_text_draw(cr, s->x.labels[i], FS_TICK, X(s, plot_frac(&s->x, s->x.ticks.v[i])), base, 0, 0.5,
                         TD_TEXT_BASELINE);
        if (plot_has_text(s->x.text)) {
            double yl = base + s->x.label_desc + LABEL_GAP;
            draw_axis_label(cr, s->x.text, s->rx + s->rw / 2, yl, false, s->cx + PAD / 2, s->cx + s->cw - PAD / 2,
                            TD_TEXT_TOP);
        }
    }
    for (int i = 0; i < s->y.ticks.n; i++)
        td_text_draw(cr, s->y.labels[i], FS_TICK, s->rx - TICK_LEN - TICK_GAP,
                     Y(s, plot_frac(&s->y, s->y.ticks.v[i])) + mid, 0, 1, TD_TEXT_BASELINE);
    if (plot_has_text(s->y.text)) {
        double xl = s->rx - TICK_LEN - TICK_GAP - s->y.label_w - LABEL_GAP;
        if (ylabel_rgb)
            plot_set_rgb(cr, ylabel_rgb);
        /* rotated: the ink's "bottom" faces the tick labels */
        /* beside the frame only: the tag is above it, the x label below */
        draw_axis_label(cr, s->y.text, xl, s->ry + s->rh / 2, true, s->ry, s->ry + s->rh, TD_TEXT_BOTTOM);
        cairo_set_source_rgb(cr, 0, 0, 0);
    }
    if (s->has_y2) {
        for (int i = 0; i < s->y2.ticks.n; i++)
            td_text_draw(cr, s->y2.labels[i], FS_TICK, right + TICK_LEN + TICK_GAP,
                         Y(s, plot_frac(&s->y2, s->y2.ticks.v[i])) + mid, 0, 0, TD_TEXT_BASELINE);
        if (plot_has_text(s->y2.text)) {
            double xl = right + TICK_LEN + TICK_GAP + s->y2.label_w + LABEL_GAP;
            if (y2label_rgb)
                plot_set_rgb(cr, y2label_rgb);
            draw_axis_label(cr, s->y2.text, xl, s->ry + s->rh / 2, true, s->ry, s->ry + s->rh, TD_TEXT_TOP);
            cairo_set_source_rgb(cr, 0, 0, 0);
        }
    }
    cairo_restore(cr);
}

/* ---- colour bar ---- */

double td_plot_colorbar(cairo_t *cr, double x, double y, double w, double h, double lo, double hi,
                        const char *label, void (*map)(double t, double rgb[3]), bool draw)
{
    if (!cr || !isfinite(x) || !isfinite(y) || !plot_finite_pos(w) || !plot_finite_pos(h))
        return 0;
    if (!isfinite(lo) && !isfinite(hi)) {
        lo = 0;
        hi = 1;
    } else if (!isfinite(lo))
        lo = hi;
    else if (!isfinite(hi))
        hi = lo;
    if (lo > hi) {
        double t = lo;
        lo = hi;
        hi = t;
    }
    if (plot_degenerate(lo, hi))
        td_ticks_nice_range(&lo, &hi, 4, false);
    axis a;
    memset(&a, 0, sizeof a);
    a.lo = lo;
    a.hi = hi;
    plot_fit_ticks(cr, &a, h, false, label);
    double lab = plot_text_h(cr, a.text, FS_LABEL);
    double total = w + TICK_LEN + TICK_GAP + a.label_w + (lab > 0 ? LABEL_GAP + lab : 0);
    if (!draw)
        return total;
    cairo_save(cr);
    cairo_pattern_t *g = cairo_pattern_create_linear(0, y + h, 0, y);
    for (int i = 0; i <= 64; i++) {
        double rgb[3];
        (map ? map : td_colormap)(i / 64.0, rgb);
        cairo_pattern_add_color_stop_rgb(g, i / 64.0, rgb[0], rgb[1], rgb[2]);
    }
    cairo_rectangle(cr, x, y, w, h);
    cairo_set_source(cr, g);
    cairo_fill(cr);
    cairo_pattern_destroy(g);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 0.6);
    cairo_rectangle(cr, x, y, w, h);
    cairo_stroke(cr);
    cairo_set_line_width(cr, TICK_W);
    double mid = plot_digit_mid(cr);
    for (int i = 0; i < a.ticks.n; i++) {
        double yy = y + h - plot_frac(&a, a.ticks.v[i]) * h;
        cairo_move_to(cr, x + w, yy);
        cairo_line_to(cr, x + w + TICK_LEN, yy);
        cairo_stroke(cr);
        td_text_draw(cr, a.labels[i], FS_TICK, x + w + TICK_LEN + TICK_GAP, yy + mid, 0, 0, TD_TEXT_BASELINE);
    }
    if (lab > 0) /* may reach a little beyond the bar, not far */
        draw_axis_label(cr, a.text, x + w + TICK_LEN + TICK_GAP + a.label_w + LABEL_GAP, y + h / 2, true,
                        y - 2 * PAD, y + h + 2 * PAD, TD_TEXT_TOP);
    cairo_restore(cr);
    return total;
}

/* ---- bands, marks, notes, the header above a panel ---- */

/* a band's ends as fractions of the x axis, ordered and clipped; false when
 * it misses the axis */
static bool band_span(const pstate *s, double lo, double hi, double *u0, double *u1)
{
    if (!plot_value_ok(lo, s->x.log) || !plot_value_ok(hi, s->x.log))
        return false;
    double a = plot_clampd(plot_frac(&s->x, lo), 0, 1), b = plot_clampd(plot_frac(&s->x, hi), 0, 1);
    *u0 = fmin(a, b);
    *u1 = fmax(a, b);
    return *u1 > *u0;
}

static int band_count(const td_panel *p)
{
    return p->nbands < 0 ? 0 : p->nbands > 4 ? 4 : p->nbands;
}

static int mark_count(const td_panel *p)
{
    return p->nmarks < 0 ? 0 : p->nmarks > 8 ? 8 : p->nmarks;
}

/* a band's label: centred on the band, kept inside the data rectangle,
 * ellipsized to its width; its left x and width */
static void band_label(cairo_t *cr, const pstate *s, const char *label, double u0, double u1, plot_fitted *ft,
                       double *x, double *w)
{
    plot_fit_text(cr, label, FS_NOTE, FS_NOTE, s->rw - 4, 1, ft);
    td_text_extent e;
    td_text_measure(cr, ft->text[0], FS_NOTE, &e);
    *w = e.width;
    *x = plot_clampd(X(s, (u0 + u1) / 2) - e.width / 2, s->rx + 2, fmax(s->rx + 2, s->rx + s->rw - 2 - e.width));
}

static void note_fit(cairo_t *cr, const pstate *s, plot_fitted *ft, td_text_extent *e)
{
    plot_fit_text(cr, s->p->note, FS_NOTE, FS_NOTE, s->rw - 2 * NOTE_INSET, 1, ft);
    td_text_measure(cr, ft->text[0], FS_NOTE, e);
}

/* behind the data: the shaded bands and the mark lines */
static void draw_bands_and_marks(cairo_t *cr, const pstate *s)
{
    const td_panel *p = s->p;
    cairo_save(cr);
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    for (int b = 0; b < band_count(p); b++) {
        double u0, u1;
        if (band_span(s, p->band[b].lo, p->band[b].hi, &u0, &u1)) {
            cairo_rectangle(cr, X(s, u0), s->ry, X(s, u1) - X(s, u0), s->rh);
            cairo_fill(cr);
        }
    }
    cairo_set_source_rgb(cr, 0.45, 0.45, 0.45);
    cairo_set_line_width(cr, 0.5);
    for (int m = 0; m < mark_count(p); m++) {
        double x = p->mark[m].x;
        if (!plot_value_ok(x, s->x.log) || !plot_axis_has(&s->x, x))
            continue;
        double xx = X(s, plot_frac(&s->x, x));
        cairo_move_to(cr, xx, s->ry);
        cairo_line_to(cr, xx, s->ry + s->rh);
    }
    cairo_stroke(cr);
    cairo_restore(cr);
}

/* the ink box of mark m's label (x, y, w, h): centred on its line in its
 * row above the frame, or inside at the top right of the line; false when
 * not drawn */
static bool mark_label_box(cairo_t *cr, const pstate *s, int m, double box[4])
{
    const td_panel *p = s->p;
    double x = p->mark[m].x;
    if (!plot_has_text(p->mark[m].label) || s->mark_row[m] < -1 || !plot_value_ok(x, s->x.log) ||
        !plot_axis_has(&s->x, x))
        return false;
    td_text_extent e;
    td_text_measure(cr, p->mark[m].label, FS_MARK, &e);
    double xx = X(s, plot_frac(&s->x, x)), mh = plot_text_h(cr, "A", FS_MARK);
    double h = e.ascent + e.descent;
    if (s->mark_row[m] < 0) {
        box[0] = xx + 1.5;
        box[1] = s->ry + 2;
    } else {
        box[0] = xx - e.width / 2;
        box[1] = s->ry - HEAD_GAP - s->mark_row[m] * (mh + 1.5) - h;
    }
    box[2] = e.width;
    box[3] = h;
    return true;
}

/* over the data: band labels, the note, mark labels */
static void draw_panel_texts(cairo_t *cr, const pstate *s)
{
    const td_panel *p = s->p;
    cairo_save(cr);
    cairo_rectangle(cr, s->rx, s->ry, s->rw, s->rh);
    cairo_clip(cr);
    cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
    for (int b = 0; b < band_count(p); b++) {
        double u0, u1;
        if (plot_has_text(p->band[b].label) && band_span(s, p->band[b].lo, p->band[b].hi, &u0, &u1)) {
            double bx, bw;
            plot_fitted ft;
            band_label(cr, s, p->band[b].label, u0, u1, &ft, &bx, &bw);
            td_text_draw(cr, ft.text[0], FS_NOTE, bx, s->ry + 2.5, 0, 0, TD_TEXT_TOP);
        }
    }
    if (plot_has_text(p->note)) {
        plot_fitted ft;
        td_text_extent e;
        note_fit(cr, s, &ft, &e);
        double x = s->rx + NOTE_INSET, y = s->ry + NOTE_INSET;
        cairo_rectangle(cr, x - 1.5, y - 1.5, e.width + 3, e.ascent + e.descent + 3);
        cairo_set_source_rgba(cr, 1, 1, 1, 0.85);
        cairo_fill(cr);
        cairo_set_source_rgb(cr, 0, 0, 0);
        td_text_draw(cr, ft.text[0], FS_NOTE, x, y, 0, 0, TD_TEXT_TOP);
    }
    cairo_restore(cr);
    cairo_save(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    for (int m = 0; m < mark_count(p); m++) {
        double box[4];
        if (mark_label_box(cr, s, m, box))
            td_text_draw(cr, p->mark[m].label, FS_MARK, box[0], box[1], 0, 0, TD_TEXT_TOP);
    }
    cairo_restore(cr);
}

int plot_inner_text_boxes(cairo_t *cr, const pstate *s, double boxes[][4], int max)
{
    const td_panel *p = s->p;
    int n = 0;
    td_text_extent e;
    if (plot_has_text(p->note) && n < max) {
        plot_fitted ft;
        note_fit(cr, s, &ft, &e);
        double b[4] = {s->rx + NOTE_INSET - 1.5, s->ry + NOTE_INSET - 1.5, e.width + 3, e.ascent + e.descent + 3};
        memcpy(boxes[n++], b, sizeof b);
    }
    for (int k = 0; k < band_count(p) && n < max; k++) {
        double u0, u1;
        if (!plot_has_text(p->band[k].label) || !band_span(s, p->band[k].lo, p->band[k].hi, &u0, &u1))
            continue;
        plot_fitted ft;
        double bx, bw;
        band_label(cr, s, p->band[k].label, u0, u1, &ft, &bx, &bw);
        td_text_measure(cr, ft.text[0], FS_NOTE, &e);
        double b[4] = {bx, s->ry + 2.5, bw, e.ascent + e.descent};
        memcpy(boxes[n++], b, sizeof b);
    }
    for (int m = 0; m < mark_count(p) && n < max; m++)
        if (s->mark_row[m] == -1 && mark_label_box(cr, s, m, boxes[n]))
            n++;
    return n;
}

/* Where the tag and the title lines go, bottoms at y: the tag at the
 * left, the title between the tag's end and the cell's right edge,
 * centred over the data if it can (or above the tag when title_above).
 * Each as its text's left x, baseline and ink box (x, y, w, h). */
typedef struct {
    double tag_x, tag_base, tag_box[4];
    int lines;
    double line_x[2], line_base[2], line_box[2][4];
} header_place;

static void ink_box(double x, double base, const td_text_extent *e, double box[4])
{
    box[0] = x;
    box[1] = base - e->ascent;
    box[2] = e->width;
    box[3] = e->ascent + e->descent;
}

static void header_layout(cairo_t *cr, const pstate *s, double y, header_place *h)
{
    memset(h, 0, sizeof *h);
    double left = s->cx + PAD / 2, right = s->cx + s->cw - PAD / 2;
    td_text_extent e;
    if (s->tag[0]) {
        h->tag_x = left;
        h->tag_base = y - 0.22 * FS_TAG;
        plot_text_measure_bold(cr, s->tag, FS_TAG, &e);
        ink_box(h->tag_x, h->tag_base, &e, h->tag_box);
        if (s->title_above)
            y -= s->tag_h + 1.5;
        else
            left += s->tag_w + 6;
    }
    h->lines = s->title.lines;
    double centre = s->fills ? s->cx + s->cw / 2 : s->rx + s->rw / 2;
    for (int l = 0; l < h->lines; l++) {
        td_text_measure(cr, s->title.text[l], s->title.size, &e);
        double x = centre - e.width / 2;
        if (x + e.width > right)
            x = right - e.width;
        if (x < left)
            x = left;
        h->line_x[l] = x;
        h->line_base[l] = y - 0.22 * s->title.size - (h->lines - 1 - l) * (s->title.line_h + 1.5);
        ink_box(x, h->line_base[l], &e, h->line_box[l]);
    }
}

static void draw_header(cairo_t *cr, const pstate *s, double y)
{
    header_place h;
    header_layout(cr, s, y, &h);
    cairo_save(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    if (s->tag[0])
        plot_text_draw_bold(cr, s->tag, FS_TAG, h.tag_x, h.tag_base, 0, TD_TEXT_BASELINE);
    for (int l = 0; l < h.lines; l++)
        td_text_draw(cr, s->title.text[l], s->title.size, h.line_x[l], h.line_base[l], 0, 0, TD_TEXT_BASELINE);
    cairo_restore(cr);
}

/* the bottom of a legend put above the data: past the mark labels */
double plot_legend_outside_bottom(cairo_t *cr, const pstate *s)
{
    double y = s->ry - HEAD_GAP;
    if (s->mark_rows > 0)
        y -= s->mark_rows * (plot_text_h(cr, "A", FS_MARK) + 1.5) + 1;
    return y;
}

/* the bottom of the header row above the frame: past the mark labels and
 * a legend drawn above the data */
static double header_bottom(cairo_t *cr, const pstate *s)
{
    double y = plot_legend_outside_bottom(cr, s);
    if (s->legend_outside)
        y -= s->legend_out_h + HEAD_GAP;
    return y;
}

/* ---- the figure ---- */

static void no_data_note(cairo_t *cr, const pstate *s)
{
    cairo_save(cr);
    cairo_set_source_rgb(cr, 0.45, 0.45, 0.45);
    td_text_draw(cr, "no data", FS_NOTE, s->rx + s->rw / 2, s->ry + s->rh / 2, 0, 0.5, TD_TEXT_MIDDLE);
    cairo_restore(cr);
}

/* the colour of an axis label in a dual-axis panel: that of its one series */
static bool axis_color(const td_panel *p, int which, double rgb[3])
{
    int found = -1;
    for (int j = 0; j < p->nseries; j++)
        if (p->series[j].axis == which) {
            if (found >= 0)
                return false;
            found = j;
        }
    if (found < 0)
        return false;
    td_plot_color(plot_series_color(p, found), rgb);
    return true;
}

static void draw_panel(cairo_t *cr, const pstate *s)
{
    const td_panel *p = s->p;
    if (s->blank)
        return;
    if (s->fills) {
        double top = s->cy + PAD / 2;
        double head = plot_header_h(s);
        if (head > 0) {
            draw_header(cr, s, top + head);
            top += head + 4;
        }
        draw_image(cr, p->image, s->cx + PAD / 2, top, s->cw - PAD, s->cy + s->ch - PAD / 2 - top, true);
        return;
    }
    draw_image(cr, p->image, s->rx, s->ry, s->rw, s->rh, false);
    draw_bands_and_marks(cr, s);
    if (p->grid)
        draw_grid(cr, s);
    draw_series(cr, s);
    if (!s->has_data && !p->image)
        no_data_note(cr, s);
    draw_panel_texts(cr, s);
    double c0[3], c1[3];
    bool dual = s->has_y2;
    bool k0 = dual && axis_color(p, 0, c0), k1 = dual && axis_color(p, 1, c1);
    draw_axes(cr, s, k0 ? c0 : NULL, k1 ? c1 : NULL);
    draw_header(cr, s, header_bottom(cr, s));
    if (p->legend)
        plot_legend_draw(cr, s);
    if (p->colorbar_label) {
        double x = s->rx + s->rw + CB_GAP;
        if (s->has_y2)
            x += s->mr - PAD - CB_GAP - s->cb_w;
        td_plot_colorbar(cr, x, s->ry, CB_W, s->rh, p->colorbar_lo, p->colorbar_hi, p->colorbar_label,
                         p->colorbar_map, true);
    }
}

td_status plot_cairo_error(cairo_status_t cs, td_error *err)
{
    if (cs == CAIRO_STATUS_NO_MEMORY)
        return td_fail(err, TD_ERR_NOMEM, "out of memory drawing the figure");
    if (cs == CAIRO_STATUS_WRITE_ERROR)
        return td_fail(err, TD_ERR_IO, "cannot write the figure: %s", cairo_status_to_string(cs));
    return td_fail(err, TD_ERR_INVALID, "cairo failed drawing the figure: %s", cairo_status_to_string(cs));
}

/* the lowest drawn panel of its column (blank cells below do not count) */
static bool is_bottom(const td_figure *f, int k, int cols)
{
    for (int q = k + cols; q < f->npanels; q += cols)
        if (!f->panels[q].blank)
            return false;
    return true;
}

/* the panel's tag: its own, else with f->letters "(a)", "(b)", ... by its
 * place among the panels that are not blank */
static void panel_tag(cairo_t *cr, const td_figure *f, int k, int letter, double cell_w, pstate *s)
{
    const td_panel *p = &f->panels[k];
    s->tag[0] = '\0';
    if (plot_has_text(p->tag))
        snprintf(s->tag, sizeof s->tag, "%s", p->tag);
    else if (f->letters) {
        if (letter < 26)
            snprintf(s->tag, sizeof s->tag, "(%c)", 'a' + letter);
        else
            snprintf(s->tag, sizeof s->tag, "(%c%c)", 'a' + letter / 26 - 1, 'a' + letter % 26);
    }
    td_text_extent e;
    plot_text_measure_bold(cr, s->tag, FS_TAG, &e);
    if (e.width > cell_w - PAD) { /* bold runs about a tenth wider than the regular the fitting measures */
        plot_fitted ft;
        plot_fit_text(cr, s->tag, FS_TAG, FS_TAG, (cell_w - PAD) / 1.12, 1, &ft);
        snprintf(s->tag, sizeof s->tag, "%.95s", ft.text[0]);
        plot_text_measure_bold(cr, s->tag, FS_TAG, &e);
    }
    s->tag_w = e.width;
    s->tag_h = plot_text_h(cr, "(Ag)", FS_TAG);
}

static td_status plot_run(cairo_t *cr, const td_figure *f, double width, double height, td_panel_layout *info,
                          td_error *err);

td_status td_plot_draw(cairo_t *cr, const td_figure *f, double width, double height, td_error *err)
{
    return plot_run(cr, f, width, height, NULL, err);
}

/* a recording surface to draw f on, for the measures below */
static td_status measure_run(const td_figure *f, double width, double height, plot_ink *ink, td_panel_layout *info,
                             td_error *err)
{
    cairo_surface_t *rec = cairo_recording_surface_create(CAIRO_CONTENT_COLOR, NULL);
    cairo_t *cr = cairo_create(rec);
    if (ink)
        plot_ink_begin(cr, ink);
    td_status st = plot_run(cr, f, width, height, info, err);
    if (ink)
        plot_ink_end(cr);
    cairo_destroy(cr);
    cairo_surface_destroy(rec);
    return st;
}

td_status td_plot_text_bounds(const td_figure *f, double width, double height, double box[4], td_error *err)
{
    if (!box)
        return td_fail(err, TD_ERR_INVALID, "no box given for the text bounds (NULL)");
    plot_ink ink;
    memset(&ink, 0, sizeof ink);
    td_status st = measure_run(f, width, height, &ink, NULL, err);
    for (int i = 0; i < 4; i++)
        box[i] = st == TD_OK && ink.any ? ink.box[i] : 0;
    return st;
}

td_status td_plot_layout_info(const td_figure *f, double width, double height, td_panel_layout *out,
                              td_error *err)
{
    if (!out)
        return td_fail(err, TD_ERR_INVALID, "no array given for the layout (NULL)");
    return measure_run(f, width, height, NULL, out, err);
}

static void fill_info(cairo_t *cr, const pstate *s, td_panel_layout *o)
{
    memset(o, 0, sizeof *o);
    if (s->blank)
        return;
    double d[4] = {s->rx, s->ry, s->rw, s->rh};
    if (s->fills) {
        d[0] = s->cx;
        d[1] = s->cy;
        d[2] = s->cw;
        d[3] = s->ch;
    }
    memcpy(o->data, d, sizeof d);
    o->x_lo = s->x.lo;
    o->x_hi = s->x.hi;
    o->y_lo = s->y.lo;
    o->y_hi = s->y.hi;
    o->y2_lo = s->y2.lo;
    o->y2_hi = s->y2.hi;
    o->legend_outside = s->legend_outside;
    header_place h;
    header_layout(cr, s, s->fills ? s->cy + PAD / 2 + plot_header_h(s) : header_bottom(cr, s), &h);
    if (s->tag[0])
        memcpy(o->tag_box, h.tag_box, sizeof o->tag_box);
    for (int l = 0; l < h.lines; l++) {
        const double *b = h.line_box[l];
        if (l == 0)
            memcpy(o->title_box, b, sizeof o->title_box);
        else { /* the union of the lines */
            double x0 = fmin(o->title_box[0], b[0]), y0 = fmin(o->title_box[1], b[1]);
            double x1 = fmax(o->title_box[0] + o->title_box[2], b[0] + b[2]);
            double y1 = fmax(o->title_box[1] + o->title_box[3], b[1] + b[3]);
            o->title_box[0] = x0;
            o->title_box[1] = y0;
            o->title_box[2] = x1 - x0;
            o->title_box[3] = y1 - y0;
        }
    }
    for (int m = 0; m < mark_count(s->p) && !s->fills; m++)
        if (mark_label_box(cr, s, m, o->mark_box[o->nmark_boxes]))
            o->nmark_boxes++;
    snprintf(o->x_text, sizeof o->x_text, "%s", s->x.text);
    snprintf(o->y_text, sizeof o->y_text, "%s", s->y.text);
    o->nx_ticks = s->x.ticks.n;
    o->ny_ticks = s->y.ticks.n;
    for (int i = 0; i < s->x.ticks.n; i++)
        snprintf(o->x_tick[i], sizeof o->x_tick[i], "%s", s->x.labels[i]);
    for (int i = 0; i < s->y.ticks.n; i++)
        snprintf(o->y_tick[i], sizeof o->y_tick[i], "%s", s->y.labels[i]);
    if (!s->fills && s->p->legend) {
        double cost;
        if (s->legend_outside)
            plot_legend_outside_box(cr, s, o->legend);
        else if (!plot_legend_box(cr, s, o->legend, &cost))
            memset(o->legend, 0, sizeof o->legend);
    }
}

static td_status plot_run(cairo_t *cr, const td_figure *f, double width, double height, td_panel_layout *info,
                          td_error *err)
{
    if (!cr)
        return td_fail(err, TD_ERR_INVALID, "no cairo context given (NULL)");
    td_status st = plot_validate(f, err);
    if (st != TD_OK)
        return st;
    if (!plot_finite_pos(width) || !plot_finite_pos(height) || width > MAX_PAGE_PT || height > MAX_PAGE_PT)
        return td_fail(err, TD_ERR_INVALID, "the drawing area is %g x %g; give sizes in 1 .. %g pt", width, height,
                       MAX_PAGE_PT);
    if (cairo_status(cr) != CAIRO_STATUS_SUCCESS)
        return plot_cairo_error(cairo_status(cr), err);
    int rows, cols;
    plot_grid_of(f, &rows, &cols);
    pstate *ps = calloc((size_t)f->npanels, sizeof *ps);
    double *lx = malloc(2 * (size_t)f->npanels * sizeof *lx);
    if (!ps || !lx) {
        free(ps);
        free(lx);
        return td_fail(err, TD_ERR_NOMEM, "out of memory laying out %d panels", f->npanels);
    }
    double *ly = lx + f->npanels;

    cairo_save(cr);
    cairo_font_options_t *fo = cairo_font_options_create();
    /* unhinted metrics: the same layout in PNG, SVG and PDF */
    cairo_font_options_set_hint_metrics(fo, CAIRO_HINT_METRICS_OFF);
    cairo_font_options_set_hint_style(fo, CAIRO_HINT_STYLE_NONE);
    cairo_set_font_options(cr, fo);
    cairo_font_options_destroy(fo);
    int letter = 0;
    for (int k = 0; k < f->npanels; k++) {
        pstate *s = &ps[k];
        s->p = &f->panels[k];
        s->row = k / cols;
        s->col = k % cols;
        s->blank = s->p->blank;
        s->fills = !s->blank && s->p->image_fills_panel && s->p->image;
        s->x_labels = !f->share_x || is_bottom(f, k, cols);
        if (!s->blank)
            panel_tag(cr, f, k, letter++, width / cols, s);
    }
    cairo_new_path(cr);
    cairo_rectangle(cr, 0, 0, width, height);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_fill(cr);

    double top = 0;
    plot_fitted ftitle;
    plot_fit_text(cr, f->title, FS_TITLE, FS_TITLE_MIN, width - 2 * PAD, 2, &ftitle);
    if (ftitle.lines > 0)
        top = PAD * 0.75 + ftitle.lines * (ftitle.line_h + 1.5) + 2.5;
    /* first pass on estimated data areas, second on those the first gave */
    for (int k = 0; k < f->npanels; k++) {
        lx[k] = fmax(MIN_RECT, width / cols - 80);
        ly[k] = fmax(MIN_RECT, (height - top) / rows - (ps[k].x_labels ? 60 : 25));
    }
    plot_layout_pass(cr, f, ps, rows, cols, top, width, height, lx, ly);
    for (int k = 0; k < f->npanels; k++) {
        pstate *s = &ps[k];
        lx[k] = s->rw;
        ly[k] = s->rh;
        /* a legend that cannot avoid the data gets room above it, or, when
         * that would take more than a third of the data area or a log
         * axis would have to be raised, goes above the panel */
        if (!s->fills && !s->blank && s->p->legend) {
            s->headroom = plot_legend_headroom(cr, s);
            /* raising a log axis's top adds decades that squash the data */
            bool log = s->p->y.log || (s->has_y2 && s->p->y2.log);
            if (s->headroom > 0.33 || (s->headroom > 0 && log)) {
                s->headroom = 0;
                s->legend_outside = true;
            }
        }
    }
    plot_layout_pass(cr, f, ps, rows, cols, top, width, height, lx, ly);
    /* still on the data (an explicit top, or the room was not enough):
     * above the panel; a new pass changes the rows' heights, so again
     * (a legend only ever moves out: a few rounds at most) */
    for (int round = 0; round < 4; round++) {
        bool again = false;
        for (int k = 0; k < f->npanels; k++) {
            pstate *s = &ps[k];
            double box[4], cost;
            if (!s->fills && !s->blank && s->p->legend && !s->legend_outside &&
                plot_legend_box(cr, s, box, &cost) && cost > 0) {
                s->legend_outside = again = true;
                s->headroom = 0;
            }
            lx[k] = s->rw;
            ly[k] = s->rh;
        }
        if (!again)
            break;
        plot_layout_pass(cr, f, ps, rows, cols, top, width, height, lx, ly);
    }
    for (int k = 0; k < f->npanels; k++) {
        pstate *s = &ps[k];
        if (s->fills || s->blank)
            continue;
        plot_equal_aspect(s);
        /* the ticks were fitted to the first pass's sizes: again where the
         * final size would crowd them (the margins stay) */
        if (s->p->equal_aspect || plot_tick_spacing(&s->x, s->rw) < s->x.label_w + 8)
            plot_fit_ticks(cr, &s->x, s->rw, true, s->p->x.label);
        if (s->p->equal_aspect) {
            plot_fit_ticks(cr, &s->y, s->rh, false, s->p->y.label);
            if (s->has_y2)
                plot_fit_ticks(cr, &s->y2, s->rh, false, s->p->y2.label);
        }
    }

    cairo_set_source_rgb(cr, 0, 0, 0);
    for (int l = 0; l < ftitle.lines; l++)
        td_text_draw(cr, ftitle.text[l], ftitle.size, width / 2,
                     PAD * 0.75 + l * (ftitle.line_h + 1.5) + 0.78 * ftitle.line_h, 0, 0.5, TD_TEXT_BASELINE);
    for (int k = 0; k < f->npanels; k++) {
        pstate *s = &ps[k];
        if (!s->blank && s->tag[0]) { /* the cell is final now */
            td_text_extent e;
            plot_text_measure_bold(cr, s->tag, FS_TAG, &e);
            if (e.width > s->cw - PAD) {
                plot_fitted ft;
                plot_fit_text(cr, s->tag, FS_TAG, FS_TAG, (s->cw - PAD) / 1.12, 1, &ft);
                snprintf(s->tag, sizeof s->tag, "%.95s", ft.text[0]);
                plot_text_measure_bold(cr, s->tag, FS_TAG, &e);
                s->tag_w = e.width;
            }
        }
        if (!s->blank && s->title.lines > 0)
            plot_title_place(cr, s, s->cw, s->title.lines);
        draw_panel(cr, s);
        if (info)
            fill_info(cr, s, &info[k]);
    }
    cairo_restore(cr);
    free(ps);
    free(lx);
    if (cairo_status(cr) != CAIRO_STATUS_SUCCESS)
        return plot_cairo_error(cairo_status(cr), err);
    return TD_OK;
}
