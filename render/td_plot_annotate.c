/* The texts and marks of a figure's panels beside the data: shaded bands
 * and mark lines behind the data, their labels and the note inside the
 * frame, the tag and title above a panel, and where each of them went
 * (td_plot_layout_info). Drawn by td_plot.c's panels. */
#include "td_plot_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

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
    *x = plot_clampd(plot_x(s, (u0 + u1) / 2) - e.width / 2, s->rx + 2, fmax(s->rx + 2, s->rx + s->rw - 2 - e.width));
}

static void note_fit(cairo_t *cr, const pstate *s, plot_fitted *ft, td_text_extent *e)
{
    plot_fit_text(cr, s->p->note, FS_NOTE, FS_NOTE, s->rw - 2 * NOTE_INSET, 1, ft);
    td_text_measure(cr, ft->text[0], FS_NOTE, e);
}

/* behind the data: the shaded bands and the mark lines */
void plot_draw_bands_and_marks(cairo_t *cr, const pstate *s)
{
    const td_panel *p = s->p;
    cairo_save(cr);
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    for (int b = 0; b < band_count(p); b++) {
        double u0, u1;
        if (band_span(s, p->band[b].lo, p->band[b].hi, &u0, &u1)) {
            cairo_rectangle(cr, plot_x(s, u0), s->ry, plot_x(s, u1) - plot_x(s, u0), s->rh);
            cairo_fill(cr);
        }
    }
    cairo_set_source_rgb(cr, 0.45, 0.45, 0.45);
    cairo_set_line_width(cr, 0.5);
    for (int m = 0; m < mark_count(p); m++) {
        double x = p->mark[m].x;
        if (!plot_value_ok(x, s->x.log) || !plot_axis_has(&s->x, x))
            continue;
        double xx = plot_x(s, plot_frac(&s->x, x));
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
    double xx = plot_x(s, plot_frac(&s->x, x)), mh = plot_text_h(cr, "A", FS_MARK);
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
void plot_draw_panel_texts(cairo_t *cr, const pstate *s)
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

void plot_draw_header(cairo_t *cr, const pstate *s, double y)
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
double plot_header_bottom(cairo_t *cr, const pstate *s)
{
    double y = plot_legend_outside_bottom(cr, s);
    if (s->legend_outside)
        y -= s->legend_out_h + HEAD_GAP;
    return y;
}

/* ---- where the texts went ---- */

void plot_fill_info(cairo_t *cr, const pstate *s, td_panel_layout *o)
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
    header_layout(cr, s, s->fills ? s->cy + PAD / 2 + plot_header_h(s) : plot_header_bottom(cr, s), &h);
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

