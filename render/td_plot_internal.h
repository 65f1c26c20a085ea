/* Internals of the figure engine shared by td_plot.c (drawing,
 * td_plot_draw), td_plot_layout.c (validation, ranges, ticks, layout),
 * td_plot_legend.c (the legend) and td_plot_file.c (PNG, SVG, PDF and CSV
 * files). Not part of the library's interface. */
#ifndef TD_PLOT_INTERNAL_H
#define TD_PLOT_INTERNAL_H

#include <cairo.h>
#include <stdbool.h>

#include "td_plot.h"

/* sizes in points */
#define FS_TICK 9.0
#define FS_LABEL 10.0
#define FS_PANEL_TITLE 10.5
#define FS_TITLE 12.0
#define FS_LEGEND 9.0
#define FS_NOTE 10.0
#define TICK_LEN 3.5
#define MINOR_LEN 2.0
#define TICK_GAP 2.5  /* tick to its label */
#define LABEL_GAP 5.0 /* tick labels to the axis label */
#define PAD 8.0       /* panel edge to its outermost text */
#define SHARED_GAP 7.0
#define FRAME_W 0.8
#define TICK_W 0.7
#define LINE_W 1.3
#define MARKER_D 2.8
#define STEM_W 1.0
#define CB_W 10.0
#define CB_GAP 10.0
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
    char text[600]; /* the axis label as drawn */
} axis;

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
} pstate;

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
void plot_layout_pass(cairo_t *cr, const td_figure *f, pstate *ps, int rows, int cols, double top, double width,
                      double height, const double *lx, const double *ly);

/* td_plot.c */
double plot_clampd(double v, double lo, double hi);
void plot_set_rgb(cairo_t *cr, const double rgb[3]);
bool plot_clip_segment(double *ax, double *ay, double *bx, double *by, bool *c0, bool *c1);
const axis *plot_y_of(const pstate *s, const td_series *se);
bool plot_point_ok(const pstate *s, const td_series *se, int i);
double plot_series_width(const td_series *se);
void plot_set_dash(cairo_t *cr, const td_series *se, double lw);
int plot_series_color(const td_panel *p, int j);
double plot_digit_mid(cairo_t *cr);
td_status plot_cairo_error(cairo_status_t cs, td_error *err);

/* td_plot_legend.c, for a panel with a legend: the fraction of the data
 * height to keep free at the top (0 when the legend finds a place clear of
 * the data), and the legend drawn */
double plot_legend_headroom(cairo_t *cr, const pstate *s);
void plot_legend_draw(cairo_t *cr, const pstate *s);

#endif
