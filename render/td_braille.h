/* Plots for the terminal: a canvas of character cells, each a 2 x 4 grid of
 * braille dots (U+2800..U+28FF), with axes, nice ticks, tick labels, axis
 * labels and a legend drawn as text around the data area. Series are
 * coloured by an index that the caller maps to terminal colour pairs.
 * Where the locale is not UTF-8, an ASCII fallback draws with characters
 * ('.', ':', '*', '#' by dot density; 'o' for points).
 *
 * Lines are drawn dot by dot between consecutive finite points (Bresenham,
 * clipped to the data area); TD_MARK_POINTS puts one dot per point. A cell
 * takes the colour of the last series that set a dot in it.
 *
 * The canvas is plain memory: td_canvas_cell gives each cell's text
 * (UTF-8, NUL-terminated) and colour index, so the caller (ncurses, a test)
 * decides how to put it on screen. No terminal I/O here. */
#ifndef TD_BRAILLE_H
#define TD_BRAILLE_H

#include <stdbool.h>
#include <stddef.h>

#include "td_status.h"

typedef struct td_canvas td_canvas;

typedef enum { TD_MARK_LINE, TD_MARK_POINTS } td_mark;

typedef struct {
    const char *label;      /* legend text, plain UTF-8 (Greek allowed); NULL: not in the legend */
    const double *x, *y;    /* n points; NaN/inf are skipped (a line breaks) */
    int n;
    td_mark mark;
    int color;              /* colour index 1..7 for the caller; 0 = default foreground */
} td_canvas_series;

typedef struct {
    const char *title;      /* top line, centred; NULL: none */
    const char *xlabel, *ylabel; /* plain UTF-8 with units; ylabel is written above the y axis */
    double xlo, xhi, ylo, yhi;   /* NAN: from the data, widened to nice ticks */
    bool legend;
    int min_margin;         /* columns left of the frame for the y tick labels at least (0: as they
                             * need), so that plots stacked one above the other line up in x */
} td_canvas_axes;

/* A canvas of cols x rows character cells (at least 20 x 6). utf8 = false
 * selects the ASCII fallback. NULL if out of memory or too small (err says). */
td_canvas *td_canvas_create(int cols, int rows, bool utf8, td_error *err);
void td_canvas_free(td_canvas *c);

/* Clears and draws: the frame, ticks and labels in the margins, the series
 * clipped to the data area, the legend in the corner that covers the
 * fewest dots. Empty or all-NaN data gives empty axes with "no data".
 * Never fails on bad data.
 *
 * Rows from the top: title, y label, frame, data, frame, x tick labels, x
 * label (an absent text takes no row; on a short canvas the label rows go
 * first so that the data keeps two rows). An axis with both ends given uses
 * them as they are (swapped if reversed, widened if of zero width), and the
 * other axis, if from the data, is fitted to the points within them. The
 * frame and all text are in colour 0. */
void td_canvas_plot(td_canvas *c, const td_canvas_axes *axes, const td_canvas_series *series, int nseries);

int td_canvas_cols(const td_canvas *c);
int td_canvas_rows(const td_canvas *c);

/* The cell at (col, row), row 0 at the top: its text (one character, UTF-8,
 * NUL-terminated, " " when empty) and colour index (0 = default). Outside
 * the canvas: "" and colour 0. */
const char *td_canvas_cell(const td_canvas *c, int col, int row, int *color);

/* The data area in cells, and the data range finally used (after nice
 * widening), for callers that draw cursors or read positions. xlo falls on
 * the centre of the leftmost dot column of the data area and xhi on the
 * rightmost (2 * cols dots across); yhi on the top dot row and ylo on the
 * bottom one (4 * rows dots); a point goes to the nearest dot. */
void td_canvas_data_area(const td_canvas *c, int *col0, int *row0, int *cols, int *rows);
void td_canvas_range(const td_canvas *c, double *xlo, double *xhi, double *ylo, double *yhi);

/* The cell in which the last plot drew the data point (x, y), by the same
 * rounding as the series; false when it is outside the data area or not
 * finite (col and row are then left alone). */
bool td_canvas_locate(const td_canvas *c, double x, double y, int *col, int *row);

/* The whole canvas as text, rows separated by '\n' (for tests and for a
 * plain-text dump of a view), trailing spaces of each row trimmed, no '\n'
 * after the last row. The caller frees it; NULL if out of memory. */
char *td_canvas_text(const td_canvas *c);

/* ---- decimated copies for long series ----
 *
 * A canvas is a few hundred dots wide; a long run has millions of samples.
 * These make a copy small enough to draw at once that looks the same. */

/* Min/max decimation of a line whose x does not decrease (a time history):
 * [x[0], x[n-1]] is cut into `bins` equal columns, and each column keeps
 * its lowest and highest point, in the order they come (one when they are
 * the same point). Every column's extremes, and so the series', are those
 * of the original. Non-finite y are left out (x must be finite between
 * its first and last finite value). Writes at most
 * 2 * bins points to ox, oy (n points, copied, when n <= 2 * bins) and
 * returns how many. */
int td_decimate_minmax(const double *x, const double *y, int n, int bins, double *ox, double *oy);

/* A path (the phase plane: x and y both wander) with its repeats dropped:
 * the points fall on a grid x grid lattice over their extents, and a
 * piece between two lattice cells that the path already went along is
 * left out (a NaN point breaks the line there), as are points in the
 * cell of the point before. A periodic orbit run for many periods keeps
 * about one turn. period > 0: the samples of one turn, if the path has
 * one (a mesh period): a repeat of the piece a turn before is found
 * faster; the copy is the same. Writes at most cap points to ox, oy and returns how
 * many; -1 when out of memory or when the copy would need more than cap
 * (a path that does not repeat: draw the original). */
int td_decimate_path(const double *x, const double *y, int n, int grid, int period, double *ox, double *oy, int cap);

#endif
