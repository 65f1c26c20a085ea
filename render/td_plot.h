/* 2-D figures drawn with Cairo: one drawing code path for PNG, SVG and PDF.
 *
 * A figure is plain data: a grid of panels, each with its series and axes.
 * td_plot_draw renders it into any cairo_t; td_plot_save picks the surface
 * from the format (or the file's extension), writes the file atomically and
 * the CSV of the plotted data beside it.
 *
 * Text (titles, axis labels, legend entries) takes a small markup:
 *   x_{sub}  x^{sup}   (a single character needs no braces: k_g, x^2)
 *   \alpha \beta \gamma \delta \eta \kappa \lambda \mu \nu \omega \Omega
 *   \phi \pi \rho \sigma \tau \theta \xi \zeta \Delta   (Greek letters)
 *   \cdot \times \deg  and  \\ \_ \^ \{ \} for the literal characters.
 * Units go in the label text, e.g. "k_{o} (N/m)" or "time (ms)".
 * A command ends at the first non-letter; the space after a letter command
 * (Greek, \deg) is dropped before a letter ("\mu m" is "μm", "\Delta x" is
 * "Δx") and kept before anything else ("\omega = 3") and after operators
 * (\times \cdot \pm ...: "a \times b"); "\omega{} t" keeps it.
 * Also \epsilon \chi \psi \Gamma \Lambda \Phi \Psi \Sigma \Theta \pm
 * \infty \partial \approx \le \ge \minus. An unknown command is shown as
 * written; invalid UTF-8 bytes as '?'. */
#ifndef TD_PLOT_H
#define TD_PLOT_H

#include <cairo.h>
#include <stdbool.h>
#include <stddef.h>

#include "td_status.h"

typedef enum { TD_SERIES_LINE, TD_SERIES_SCATTER, TD_SERIES_STEM } td_series_kind;

#define TD_MAX_TICKS 32 /* the most ticks an axis gets (td_ticks) */

/* Springer's figure sizes (84 mm single column, 174 mm double column, at
 * most 234 mm high), in points: the figure set is drawn at these sizes. */
#define TD_JOURNAL_SINGLE_PT (84.0 / 25.4 * 72.0)
#define TD_JOURNAL_DOUBLE_PT (174.0 / 25.4 * 72.0)
#define TD_JOURNAL_MAX_HEIGHT_PT (234.0 / 25.4 * 72.0)

/* How a series is told apart without colour (greyscale print): a line's
 * dash pattern, a scatter's marker shape. AUTO rules (the engine never
 * cycles styles by itself: the figure chooses them): a line with dash AUTO
 * is `dashed ? DASHED : SOLID`; a scatter with marker AUTO is a filled
 * circle. A line with a marker other than AUTO also shows it, at every
 * point up to 60 points, else at about 12 along the line. Dashes scale with
 * the line width; the legend's sample shows two periods of the pattern and
 * the marker. */
typedef enum { TD_DASH_AUTO = 0, TD_DASH_SOLID, TD_DASH_DASHED, TD_DASH_DOTTED, TD_DASH_DASHDOT } td_dash;
typedef enum {
    TD_MARKER_AUTO = 0,
    TD_MARKER_CIRCLE,
    TD_MARKER_SQUARE,
    TD_MARKER_TRIANGLE,
    TD_MARKER_DIAMOND,
    TD_MARKER_CROSS,
    TD_MARKER_PLUS,
    TD_MARKER_RING /* an open circle: another model's points over a filled one's */
} td_marker;

typedef struct {
    const char *label;     /* legend entry (markup); NULL: not in the legend */
    const char *column;    /* CSV column name for y (plain text with units, e.g. "k_o_n_per_m");
                            * NULL: derived from label */
    const double *x, *y;   /* n points; NaN or inf points are skipped (a line breaks there) */
    int n;
    td_series_kind kind;
    int axis;              /* 0: left y axis, 1: right y axis (a dual-axis panel) */
    int color;             /* index into the colour-blind-safe cycle; -1: next in the panel */
    double width;          /* line width or marker size in points; 0: default */
    bool dashed;
    td_dash dash;          /* overrides dashed when not AUTO */
    td_marker marker;      /* scatter: the marker's shape; a line: markers on it (not AUTO) */
    const char *x_column;  /* the CSV name of this series' own x column (when its x is not the
                            * previous series'); NULL: the axis's (td_axis.column) */
    const char *unit;      /* the CSV header's description of the y column ("N/m",
                            * "dimensionless"); NULL: the axis label's */
} td_series;

typedef struct {
    double lo, hi;         /* NAN: from the data (with a little margin, nice ends) */
    bool log;              /* logarithmic (data <= 0 is skipped) */
    const char *label;     /* markup */
    const char *column;    /* the CSV name of an x column ("t", "s_mm"); NULL: a short
                            * name from the label */
} td_axis;

typedef struct {
    const char *title;     /* markup; NULL: none */
    td_axis x, y, y2;      /* y2 used when a series has axis = 1 */
    td_series *series;
    int nseries;
    bool legend;           /* draw a legend (placed where it covers the least data) */
    bool equal_aspect;     /* phase planes may want it; default off */
    /* a colour bar beside the panel, for maps drawn as images (basin maps,
     * surfaces): shown when colorbar_label is not NULL */
    const char *colorbar_label;
    double colorbar_lo, colorbar_hi;
    void (*colorbar_map)(double t, double rgb[3]); /* NULL: td_colormap */
    /* an image drawn in the data rectangle (a map or a rendered 3-D view);
     * NULL: none. Not owned. */
    cairo_surface_t *image;
    bool image_fills_panel; /* true: the image takes the whole panel, no axes (3-D views) */
    bool grid;             /* thin light-grey lines at the major ticks; default off */
    /* the panel's letter and a short name, drawn in bold at its top left
     * above the frame whether titles are drawn or not: "(a)", "(a)
     * approach (A)"; NULL: the figure's `letters` decide. A title goes
     * beside it (centred over the data when it can, shrunk to 8 pt, then
     * on two lines, then ellipsized within the cell), or above it when the
     * tag leaves too little room. */
    const char *tag;
    /* x ranges shaded light grey behind the data (the single-tooth zone);
     * the legend keeps clear of their labels */
    struct {
        double lo, hi;
        const char *label; /* markup drawn inside the band at the top; NULL: none */
    } band[4];
    int nbands;
    /* thin grey vertical lines at x with a label above the frame (A, D, P,
     * B, E); labels that would touch go on a second row, then inside the
     * data at the top beside their line */
    struct {
        double x;
        const char *label;
    } mark[8];
    int nmarks;
    const char *note; /* a line of markup inside the data at its top left, on a white box
                       * ("period 1"); the legend keeps clear of it; NULL: none */
    bool blank;       /* an empty cell of the grid: nothing drawn, no letter */
} td_panel;

typedef struct {
    const char *title;     /* figure title (markup); NULL: none */
    td_panel *panels;
    int npanels;
    int rows, cols;        /* panel grid, row-major; 0, 0: one column */
    bool share_x;          /* stacked panels share the x axis: labels and tick labels on the bottom row only */
    double width_pt, height_pt; /* page size; 0: the journal sizes (td_plot_page_size) */
    bool letters;          /* panels without a tag get (a), (b), ...: the letter of a panel is
                            * its place among the panels that are not blank */
    /* lines (separated by '\n') for the comment block that opens the CSV
     * beside the figure: what it is, the preset and its overrides. NULL:
     * the title alone */
    const char *csv_comment;
} td_figure;

/* The page size td_plot_save uses: width_pt / height_pt when set, else a
 * journal's: one column of panels is a single column (TD_JOURNAL_SINGLE_PT,
 * 84 mm), more columns a double column (174 mm); rows of 0.7 times the
 * panel width (within 110 .. 180 pt; stacked panels sharing x a little
 * less), the whole at most TD_JOURNAL_MAX_HEIGHT_PT. Text is 8-10 pt at
 * that size. */
void td_plot_page_size(const td_figure *f, double *width_pt, double *height_pt);

typedef enum { TD_FORMAT_AUTO, TD_FORMAT_PNG, TD_FORMAT_SVG, TD_FORMAT_PDF } td_format;

/* "png", "svg", "pdf" (case-insensitive) -> format; TD_ERR_INVALID otherwise. */
td_status td_format_parse(const char *name, td_format *out, td_error *err);
const char *td_format_extension(td_format f);

/* Draws f into cr over a width x height area (user units = points). Text
 * that does not fit is shrunk to 8 pt, wrapped (titles) or ellipsized, so
 * that it stays inside the page (td_plot_text_bounds measures it). A
 * legend goes where it covers no data (the data range raised a little to
 * make room, when the axis is free), else in rows above the panel. Bad data
 * (no series, empty series, all NaN, all equal values) still gives a sane
 * plot: empty axes with a "no data" note, or a range widened around the
 * single value. Never draws NaN coordinates. */
td_status td_plot_draw(cairo_t *cr, const td_figure *f, double width, double height, td_error *err);

/* Writes f to path (format from the extension when fmt is AUTO; PNG at dpi,
 * 1 pt = dpi/72 pixels, the pixel size rounded, with a pHYs chunk saying
 * dpi; dpi 0: 150; PDF and SVG pages of the page size in points),
 * atomically, and the plotted data to the same path
 * with the extension replaced by ".csv" (see td_plot_write_csv) unless
 * csv is false. */
td_status td_plot_save(const td_figure *f, const char *path, td_format fmt, double dpi, bool csv, td_error *err);

/* The plotted data as CSV. A comment block first: the lines of
 * csv_comment, then the titles (the figure's, else the panels') unless the
 * comment says them already, "tribodyn figure" when there is neither, each
 * prefixed "# "; then "# <column>: <description>" for every column, the
 * description the series' unit if set, else its axis label flattened (the
 * x axis label for x columns). Then the header line and the columns side
 * by side: each panel's x (td_axis.column, else a short name from the
 * label: "t", "s_mm"; prefixed "p<k>_" only when the name was taken) and
 * its series' y (td_series.column, else from the label), series sharing x
 * writing it once. Missing values (NaN, inf, the padding of shorter
 * series) are empty fields. Written atomically. */
td_status td_plot_write_csv(const td_figure *f, const char *path, td_error *err);

/* Where the text of f drawn over width x height lands: the union of the
 * ink extents of every text drawn (tick labels, axis labels, titles,
 * tags, legends, notes, colour bars), in the page's points, rotation
 * included, as box = {x0, y0, x1, y1}. All zeros when nothing is written.
 * Draws onto a recording surface; the figure is validated as td_plot_draw
 * does. */
td_status td_plot_text_bounds(const td_figure *f, double width, double height, double box[4], td_error *err);

/* The layout td_plot_draw gives f over width x height, per panel. */
typedef struct {
    double data[4];       /* the data rectangle: x, y, w, h in points; all 0 for a blank panel */
    double legend[4];     /* the legend's box (inside the data, or above it); w 0: no legend */
    bool legend_outside;  /* above the data: no place inside was clear of them */
    double x_lo, x_hi;    /* the axes' ranges as drawn */
    double y_lo, y_hi, y2_lo, y2_hi;
    /* ink boxes (x, y, w, h; w 0: none) of the tag, the title (its lines
     * together) and the mark labels drawn */
    double tag_box[4], title_box[4];
    int nmark_boxes;
    double mark_box[8][4];
    /* the x and y axes' labels and tick labels as drawn (markup) */
    char x_text[600], y_text[600];
    int nx_ticks, ny_ticks;
    char x_tick[TD_MAX_TICKS][96], y_tick[TD_MAX_TICKS][96];
} td_panel_layout;

/* Fills out[0 .. f->npanels - 1]. */
td_status td_plot_layout_info(const td_figure *f, double width, double height, td_panel_layout *out,
                              td_error *err);

/* Writes an image as PNG to write(closure, ...) with a pHYs chunk saying
 * dpi (pixels per metre, rounded), which Cairo's own writer leaves out. */
td_status td_png_write(cairo_surface_t *img, double dpi, cairo_write_func_t write, void *closure, td_error *err);

/* ---- the tick algorithm (exposed for tests and the terminal plots) ---- */

typedef struct {
    int n;
    double v[TD_MAX_TICKS]; /* tick values, ascending, inside [lo, hi] */
    double step;            /* 1, 2, 2.5 or 5 x 10^k (linear axes); log axes: decades
                             * between ticks, 0 for 1-2-5 ticks within decades */
    int decimals;           /* digits after the point that print every tick exactly
                             * (of the mantissa when exponent) */
    bool exponent;          /* label as m x 10^e (very large or small values) */
    bool log;               /* made by td_ticks_log: a mantissa of 1 prints as 10^e alone */
} td_ticks;

/* Nice ticks for [lo, hi] with about `target` intervals between them, so
 * about target + 1 ticks ([0, 1], 5: 0, 0.2, ..., 1): of the 1-2-2.5-5
 * steps, the one best balancing that count against the ticks covering the
 * range (after Talbot, Lin and Hanrahan's extended Wilkinson). target <= 0
 * means 5. lo > hi is swapped; lo == hi, a span too narrow for doubles or a
 * non-finite end gives a sane range around the value; always 2 ..
 * TD_MAX_TICKS ticks. For a log axis (lo, hi > 0; others are replaced) the
 * ticks are decades, every 1, 2, 5, 10, ... of them, when three decades or
 * more are inside, else the mantissas 1-3, 1-2-5, 1-2-3-5 or 1..9 in each
 * decade, the set whose count is nearest target + 1 among those giving
 * three ticks or more (1-2-5 preferred by one), else linear. */
/* Clips the segment (x0, y0)-(x1, y1) to box = {xmin, xmax, ymin, ymax};
 * false if nothing is left. *cut0, *cut1 (may be NULL): that end moved. */
bool td_clip_segment(const double box[4], double *x0, double *y0, double *x1, double *y1, bool *cut0, bool *cut1);

void td_ticks_linear(double lo, double hi, int target, td_ticks *t);
void td_ticks_log(double lo, double hi, int target, td_ticks *t);

/* Widens [lo, hi] to the outermost ticks (the axis ends on ticks: the
 * ticks td_ticks_linear / td_ticks_log give for the result with the same
 * target start at *lo and end at *hi, except where that would overflow). */
void td_ticks_nice_range(double *lo, double *hi, int target, bool log);

/* A tick label without float noise: 0.3 not 0.30000000000000004, -0 as 0,
 * 1e-7 steps as "1.5×10⁻⁷" style when t->exponent (UTF-8), else plain;
 * for the terminal, with only the digits each value needs ("0 0.5 1"). */
void td_ticks_label(const td_ticks *t, double v, char *buf, size_t size);

/* The label as markup for a figure: "1.5×10^{-7}", a true minus sign
 * (U+2212) for negative values, and on a linear axis t->decimals digits on
 * every label ("0.0 0.5 1.0", "1.00 1.25 1.50"); log axes and t == NULL
 * as td_ticks_label. (The figures label an axis whose span is tiny beside
 * its values as offsets from a round value named in the axis label,
 * "k_o − 1000 (N/m)", and very large or small values with one factor
 * there, "(10^{9} N/m)".) */
void td_ticks_label_markup(const td_ticks *t, double v, char *buf, size_t size);

/* ---- colours ---- */

/* The colour-blind-safe cycle (Okabe and Ito, 2008), index taken mod its length. */
void td_plot_color(int index, double rgb[3]);
int td_plot_color_count(void);

/* A perceptual sequential colour map, t in [0, 1] (clamped; NaN -> grey):
 * Green's cubehelix (2011) with monotonic luminance. */
void td_colormap(double t, double rgb[3]);

/* Viridis (van der Walt and Smith, matplotlib 2.0, 2015), t in [0, 1]
 * (clamped; NaN -> grey): linear in RGB between its ten published steps
 * (#440154 ... #fde725), within a few 1/255 of the full table. */
void td_colormap_viridis(double t, double rgb[3]);

/* ---- markup text, for any Cairo drawing (td_surface's labels too) ----
 * DejaVu Sans through Cairo's toy text API; sizes in user units (points). */

typedef struct {
    double width;   /* advance of the whole text */
    double ascent;  /* ink above the baseline (>= 0) */
    double descent; /* ink below the baseline (>= 0) */
} td_text_extent;

typedef enum { TD_TEXT_BASELINE, TD_TEXT_TOP, TD_TEXT_MIDDLE, TD_TEXT_BOTTOM } td_text_valign;

/* Extent of markup at size_pt; NULL or "" gives zeros. */
void td_text_measure(cairo_t *cr, const char *markup, double size_pt, td_text_extent *e);

/* Draws markup with the current source colour, anchored at (x, y): halign
 * 0 = left, 0.5 = centre, 1 = right edge at x; valign says which of the
 * baseline or the ink's top, middle or bottom is at y. angle_rad rotates
 * about the anchor (-M_PI / 2 reads bottom to top, for y-axis labels). */
void td_text_draw(cairo_t *cr, const char *markup, double size_pt, double x, double y, double angle_rad,
                  double halign, td_text_valign valign);

/* Markup flattened to readable UTF-8 ("k_{o} (N/\mu m)" -> "k_o (N/μm)"),
 * for PDF metadata, CSV comments or a terminal. */
void td_text_utf8(const char *markup, char *buf, size_t size);

/* Markup to a plain ASCII name for a CSV column: letters, digits, '.', '-'
 * and single '_' ("k_{o} (N/m)" -> "k_o_N_per_m", "\omega" -> "omega");
 * "" when nothing is left. */
void td_text_plain(const char *markup, char *buf, size_t size);

/* A vertical colour bar for a map: map (NULL: td_colormap) from lo (bottom) to hi (top)
 * filling the rectangle x, y, w, h, with ticks and tick labels on its right
 * and the label (markup; NULL: none) rotated beyond them. Returns the total
 * width from x (bar, ticks, labels, label); with draw false only measures. */
double td_plot_colorbar(cairo_t *cr, double x, double y, double w, double h, double lo, double hi,
                        const char *label, void (*map)(double t, double rgb[3]), bool draw);

#endif
