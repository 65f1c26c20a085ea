/* A panel's grid and axes (ticks, tick labels, axis labels, the minor
 * ticks of a log axis) and the colour bar beside a map: drawn by
 * td_plot.c's panels from the axes td_plot_layout.c laid out. */
#include "td_plot_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* ---- grid and axes ---- */

void plot_draw_grid(cairo_t *cr, const pstate *s)
{
    cairo_save(cr);
    cairo_set_source_rgb(cr, 0.87, 0.87, 0.87);
    cairo_set_line_width(cr, 0.5);
    for (int i = 0; i < s->x.ticks.n; i++) {
        double u = plot_frac(&s->x, s->x.ticks.v[i]);
        if (u > 0.001 && u < 0.999) {
            cairo_move_to(cr, plot_x(s, u), s->ry);
            cairo_line_to(cr, plot_x(s, u), s->ry + s->rh);
        }
    }
    for (int i = 0; i < s->y.ticks.n; i++) {
        double w = plot_frac(&s->y, s->y.ticks.v[i]);
        if (w > 0.001 && w < 0.999) {
            cairo_move_to(cr, s->rx, plot_y(s, w));
            cairo_line_to(cr, s->rx + s->rw, plot_y(s, w));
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
                cairo_move_to(cr, plot_x(s, f), base);
                cairo_line_to(cr, plot_x(s, f), base + dir * MINOR_LEN);
            } else {
                cairo_move_to(cr, base, plot_y(s, f));
                cairo_line_to(cr, base + dir * MINOR_LEN, plot_y(s, f));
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

void plot_draw_axes(cairo_t *cr, const pstate *s, const double *ylabel_rgb, const double *y2label_rgb)
{
    double bottom = s->ry + s->rh, right = s->rx + s->rw;
    cairo_save(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, TICK_W);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
    /* ticks point outwards: they never hide data */
    for (int i = 0; i < s->x.ticks.n; i++) {
        double xx = plot_x(s, plot_frac(&s->x, s->x.ticks.v[i]));
        cairo_move_to(cr, xx, bottom);
        cairo_line_to(cr, xx, bottom + TICK_LEN);
    }
    log_minor(cr, &s->x, true, s, bottom, 1);
    for (int i = 0; i < s->y.ticks.n; i++) {
        double yy = plot_y(s, plot_frac(&s->y, s->y.ticks.v[i]));
        cairo_move_to(cr, s->rx, yy);
        cairo_line_to(cr, s->rx - TICK_LEN, yy);
    }
    log_minor(cr, &s->y, false, s, s->rx, -1);
    if (s->has_y2) {
        for (int i = 0; i < s->y2.ticks.n; i++) {
            double yy = plot_y(s, plot_frac(&s->y2, s->y2.ticks.v[i]));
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
            td_text_draw(cr, s->x.labels[i], FS_TICK, plot_x(s, plot_frac(&s->x, s->x.ticks.v[i])), base, 0, 0.5,
                         TD_TEXT_BASELINE);
        if (plot_has_text(s->x.text)) {
            double yl = base + s->x.label_desc + LABEL_GAP;
            draw_axis_label(cr, s->x.text, s->rx + s->rw / 2, yl, false, s->cx + PAD / 2, s->cx + s->cw - PAD / 2,
                            TD_TEXT_TOP);
        }
    }
    for (int i = 0; i < s->y.ticks.n; i++)
        td_text_draw(cr, s->y.labels[i], FS_TICK, s->rx - TICK_LEN - TICK_GAP,
                     plot_y(s, plot_frac(&s->y, s->y.ticks.v[i])) + mid, 0, 1, TD_TEXT_BASELINE);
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
                         plot_y(s, plot_frac(&s->y2, s->y2.ticks.v[i])) + mid, 0, 0, TD_TEXT_BASELINE);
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

