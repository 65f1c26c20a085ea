/* Internals of the figure engine shared by td_plot.c (drawing,
 * td_plot_draw), td_plot_layout.c (validation, ranges, ticks, layout),
 * td_plot_legend.c (the legend) and td_plot_file.c (PNG, SVG, PDF and CSV
 * files). Not part of the library's interface. */
#ifndef TD_PLOT_INTERNAL_H
#define TD_PLOT_INTERNAL_H

#include <cairo.h>
#include <stdbool.h>

#include "td_plot.h"

/* sizes in points: journals want 8-10 pt text at the printed size */
#define FS_TICK 8.0
#define FS_LABEL 9.0
#define FS_PANEL_TITLE 9.0
#define FS_TITLE_MIN 8.0 /* a panel title too wide shrinks to this, then wraps */
#define FS_TITLE 10.0
#define FS_LEGEND 8.0
#define FS_NOTE 8.0
#define FS_TAG 9.0
#define FS_MARK 8.0
#define TICK_LEN 3.0
#define MINOR_LEN 1.8
#define TICK_GAP 2.0  /* tick to its label */
#define LABEL_GAP 3.5 /* tick labels to the axis label */
#define PAD 5.0       /* panel edge to its outermost text */
#define HEAD_GAP 3.0  /* between the rows of text above a frame */
#define SHARED_GAP 6.0
#define FRAME_W 0.7
#define TICK_W 0.6
#define LINE_W 1.0
#define MARKER_D 2.6
#define STEM_W 0.9
#define NOTE_INSET 4.0
#define CB_W 8.0
#define CB_GAP 8.0
#define MIN_RECT 16.0
#define MAX_PAGE_PT 100000.0
#define MAX_GRID 64

typedef struct {
    double lo, hi;  /* the axis runs from lo (left or bottom) to hi; lo > hi is a reversed axis */
    double l0, l1;  /* log10 of lo and hi, for log axes */
    bool log;
    td_ticks ticks;
    char labels[TD_MAX_TICKS][96];
    double label_w, label_asc, label_desc; /* the largest tick label */
    double first_w, last_w;                /* of the labels at the ends (overhang) */
    /* very large or small values: ticks labelled as multiples of 10^factor,
     * which goes into the axis label ("F (10^{9} N)") */
    bool scaled;
    int factor;
    double offset; /* ticks labelled as v - offset (0: none), also in the axis label */
    char text[600]; /* the axis label as drawn */
} axis;

/* text fitted to a width: its size, one or two lines (the last ellipsized
 * when even they do not fit), the height of a line */
typedef struct {
    double size;
    int lines;
    char text[2][600];
    double line_h;
} plot_fitted;

typedef struct {
    const td_panel *p;
    int row, col;
    bool fills;    /* image_fills_panel */
    bool x_labels; /* x tick labels and x label drawn */
    bool has_data, has_y2;
    axis x, y, y2;
    double ml, mr, mt, mb; /* margins wanted around the data rectangle */
    double rx, ry, rw, rh; /* the data rectangle */
    double cx, cy, cw, ch; /* the cell (for panels filled by an image) */
    double cb_w;           /* colour bar width beyond its gap; 0: none */
    double headroom;       /* fraction of the height kept free of data at the top, for the legend */
    bool blank;            /* td_panel.blank: nothing drawn */
    char tag[96];          /* the tag or letter drawn at the top left; "": none */
    double tag_w, tag_h;
    plot_fitted title; /* the panel title as laid out */
    bool title_above;  /* on its own lines above the tag (no room beside it) */
    /* mark labels: row 0 or 1 above the frame, -1 inside the data at the top */
    int mark_row[8];
    int mark_rows;
    /* a legend that finds no free place inside the data goes above it */
    bool legend_outside;
    double legend_out_h;
} pstate;

/* union of the ink of the text drawn, in device space (td_plot_text_bounds) */
typedef struct {
    double box[4]; /* x0, y0, x1, y1 */
    bool any;
} plot_ink;

/* td_plot_layout.c */
bool plot_finite_pos(double v);
bool plot_value_ok(double v, bool log);
double plot_frac(const axis *a, double v);
bool plot_axis_has(const axis *a, double v);
void plot_grid_of(const td_figure *f, int *rows, int *cols);
td_status plot_validate(const td_figure *f, td_error *err);
bool plot_series_usable(const td_series *s);
bool plot_degenerate(double lo, double hi);
double plot_tick_spacing(const axis *a, double length);
void plot_fit_ticks(cairo_t *cr, axis *a, double length, bool horizontal, const char *label);
double plot_text_h(cairo_t *cr, const char *markup, double size);
bool plot_has_text(const char *s);
void plot_equal_aspect(pstate *s);
void plot_title_layout(cairo_t *cr, pstate *s, double avail, int max_lines);
void plot_fit_text(cairo_t *cr, const char *text, double size, double min_size, double avail, int max_lines,
                   plot_fitted *out);
void plot_title_place(cairo_t *cr, pstate *s, double cell_w, int max_lines);
double plot_header_h(const pstate *s);
void plot_layout_pass(cairo_t *cr, const td_figure *f, pstate *ps, int rows, int cols, double top, double width,
                      double height, const double *lx, const double *ly);

/* td_plot_text.c */
void plot_ink_begin(cairo_t *cr, plot_ink *ink);
void plot_ink_end(cairo_t *cr);
void plot_text_measure_bold(cairo_t *cr, const char *markup, double size_pt, td_text_extent *e);
void plot_text_draw_bold(cairo_t *cr, const char *markup, double size_pt, double x, double y, double halign,
                         td_text_valign valign);

/* td_plot.c */
td_dash plot_series_dash(const td_series *se);
td_marker plot_series_marker(const td_series *se);
double plot_dash_pattern(const td_series *se, double lw, double d[4], int *n);
void plot_marker_path(cairo_t *cr, td_marker m, double x, double y, double d);
bool plot_marker_stroked(td_marker m);
double plot_marker_line(double d);
double plot_clampd(double v, double lo, double hi);
void plot_set_rgb(cairo_t *cr, const double rgb[3]);
bool plot_clip_segment(double *ax, double *ay, double *bx, double *by, bool *c0, bool *c1);
const axis *plot_y_of(const pstate *s, const td_series *se);
bool plot_point_ok(const pstate *s, const td_series *se, int i);
double plot_series_width(const td_series *se);
void plot_set_dash(cairo_t *cr, const td_series *se, double lw);
int plot_series_color(const td_panel *p, int j);
double plot_legend_outside_bottom(cairo_t *cr, const pstate *s);

/* A fraction of the data rectangle's width or height in page points. */
static inline double plot_x(const pstate *s, double u) { return s->rx + u * s->rw; }
static inline double plot_y(const pstate *s, double w) { return s->ry + s->rh - w * s->rh; }

/* td_plot_annotate.c: behind the data, the shaded bands and mark lines;
 * over it, their labels and the panel's note; above the panel at y, its
 * tag and title; the bottom of the header when it does not fill the cell;
 * and where all of them went, for td_plot_layout_info. */
void plot_draw_bands_and_marks(cairo_t *cr, const pstate *s);
void plot_draw_panel_texts(cairo_t *cr, const pstate *s);
void plot_draw_header(cairo_t *cr, const pstate *s, double y);
double plot_header_bottom(cairo_t *cr, const pstate *s);
void plot_fill_info(cairo_t *cr, const pstate *s, td_panel_layout *o);

/* td_plot_axes.c: the grid behind the data; the frame, ticks and labels of
 * the axes (the y and y2 labels in the colours given, NULL: black). */
void plot_draw_grid(cairo_t *cr, const pstate *s);
void plot_draw_axes(cairo_t *cr, const pstate *s, const double *ylabel_rgb, const double *y2label_rgb);
double plot_digit_mid(cairo_t *cr);
td_status plot_cairo_error(cairo_status_t cs, td_error *err);

/* td_plot_legend.c, for a panel with a legend: the fraction of the data
 * height to keep free at the top (0 when the legend finds a place clear of
 * the data, 1 when it cannot go inside at all: too wide or too many
 * entries), and the legend drawn (inside, or in rows above the data when
 * legend_outside) */
double plot_legend_headroom(cairo_t *cr, const pstate *s);
void plot_legend_draw(cairo_t *cr, const pstate *s);
/* the legend's box where it will be drawn (x, y, w, h); its data cost: 0 when clear */
bool plot_legend_box(cairo_t *cr, const pstate *s, double box[4], double *cost);
/* a legend above the data: its height laid out in rows w wide, its box,
 * its left edge and the width it may take in a cell cell_w wide */
double plot_legend_outside_height(cairo_t *cr, const pstate *s, double w);
void plot_legend_outside_box(cairo_t *cr, const pstate *s, double box[4]);
double plot_legend_outside_left(const pstate *s);
double plot_legend_outside_width(const pstate *s, double cell_w);
/* the boxes of text inside the data rectangle (note, band labels, mark
 * labels dropped inside) that the legend keeps clear of: x, y, w, h each */
int plot_inner_text_boxes(cairo_t *cr, const pstate *s, double boxes[][4], int max);

#endif
