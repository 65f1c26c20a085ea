/* The figure engine: drawing (series, images, panels) and td_plot_draw,
 * which lays the figure out (td_plot_layout.c) and draws its panels: their
 * grid, axes and colour bar (td_plot_axes.c), bands, marks, notes and
 * headers (td_plot_annotate.c) and legends (td_plot_legend.c). The files
 * are td_plot_file.c's.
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
                    cairo_move_to(cr, plot_x(s, au), plot_y(s, aw));
                cairo_line_to(cr, plot_x(s, bu), plot_y(s, bw));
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
                cairo_arc(cr, plot_x(s, u), plot_y(s, w), fmax(1.2, lw), 0, 2 * M_PI);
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
        plot_marker_path(cr, m, plot_x(s, u), plot_y(s, w), d);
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
        cairo_move_to(cr, plot_x(s, u), plot_y(s, base));
        cairo_line_to(cr, plot_x(s, u), plot_y(s, w));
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
        cairo_arc(cr, plot_x(s, u), plot_y(s, w), lw + 0.8, 0, 2 * M_PI);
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
            plot_draw_header(cr, s, top + head);
            top += head + 4;
        }
        draw_image(cr, p->image, s->cx + PAD / 2, top, s->cw - PAD, s->cy + s->ch - PAD / 2 - top, true);
        return;
    }
    draw_image(cr, p->image, s->rx, s->ry, s->rw, s->rh, false);
    plot_draw_bands_and_marks(cr, s);
    if (p->grid)
        plot_draw_grid(cr, s);
    draw_series(cr, s);
    if (!s->has_data && !p->image)
        no_data_note(cr, s);
    plot_draw_panel_texts(cr, s);
    double c0[3], c1[3];
    bool dual = s->has_y2;
    bool k0 = dual && axis_color(p, 0, c0), k1 = dual && axis_color(p, 1, c1);
    plot_draw_axes(cr, s, k0 ? c0 : NULL, k1 ? c1 : NULL);
    plot_draw_header(cr, s, plot_header_bottom(cr, s));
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
            plot_fill_info(cr, s, &info[k]);
    }
    cairo_restore(cr);
    free(ps);
    free(lx);
    if (cairo_status(cr) != CAIRO_STATUS_SUCCESS)
        return plot_cairo_error(cairo_status(cr), err);
    return TD_OK;
}
