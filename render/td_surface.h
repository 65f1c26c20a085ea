/* 3-D surfaces z(x, y) on a rectangular grid (or one whose x differs from row to row): rendered offscreen with
 * OpenGL (td_glctx), shaded and lit, coloured by a perceptual colour map,
 * anti-aliased by supersampling; axes, tick labels, axis labels, title and
 * a colour bar composited with Cairo onto the image. Needs no display. */
#ifndef TD_SURFACE_H
#define TD_SURFACE_H

#include <cairo.h>
#include <stdbool.h>

#include "td_plot.h"
#include "td_status.h"

typedef struct {
    int nx, ny;              /* grid size, both >= 2 */
    const double *x;         /* nx values, ascending (unused when xg is given) */
    const double *xg;        /* NULL, or x of every point, xg[j * nx + i], each row j strictly
                              * ascending: a grid that is rectangular in (i, y) but not in x */
    const double *y;         /* ny values, ascending */
    const double *z;         /* z[j * nx + i] at (x[i], y[j]); NaN cells are not drawn */
    const char *title;       /* markup, as td_plot */
    const char *xlabel, *ylabel, *zlabel; /* markup with units */
    double azimuth_deg;      /* view: rotation about z; 0 = default (-60) */
    double elevation_deg;    /* view: height; 0 = default (30) */
    bool log_color;          /* colour by log z (z > 0) */
    /* the CSV beside a saved surface: lines (separated by '\n') for its
     * opening comment block ("# " each; NULL: the title), and per column
     * (x, y, z) its name and its description with units (NULL: both from
     * the axis label) */
    const char *csv_comment;
    const char *column[3];
    const char *column_text[3];
} td_surface;

/* Renders s into a new ARGB32 image of width x height pixels (the caller
 * destroys it). Fails with a clear message (and no image) when the data
 * are unusable (sizes, no finite z) or the GL context cannot be made.
 * width and height: 32 to 8192. The view is orthographic, as MATLAB's
 * view(az, el); the box is 2 x 2 x 1.56 whatever the data's units. */
td_status td_surface_render(const td_surface *s, int width, int height, cairo_surface_t **out, td_error *err);

/* Where the data point (x, y, z) lands in the image td_surface_render(s,
 * width, height) makes, in pixels from its top left corner (annotations,
 * tests); the same checks of s as td_surface_render. */
td_status td_surface_project(const td_surface *s, int width, int height, double x, double y, double z, double *px,
                             double *py, td_error *err);

/* Renders and writes s to path as a page of width_pt x height_pt points
 * (a journal's figure width, TD_JOURNAL_SINGLE_PT or _DOUBLE_PT) with text
 * of 8-10 pt: PNG of round(width_pt * dpi / 72) x round(height_pt * dpi /
 * 72) pixels carrying dpi in a pHYs chunk, or SVG/PDF at that physical
 * size with the rendered view embedded as an image at dpi (at least 300)
 * and the labels as vector text; atomically; the grid as CSV beside it
 * unless csv is false. The format is fmt, or from the extension when fmt
 * is AUTO; the CSV path is path with its extension replaced by ".csv". The
 * CSV opens with a comment block (csv_comment, then "# name: description"
 * per column), then the header row, then one row per grid point with a
 * finite z (rows without a value are left out, so no field is empty or
 * NaN). Bad data or sizes are reported before any file is opened. */
td_status td_surface_save(const td_surface *s, const char *path, td_format fmt, double width_pt, double height_pt,
                          double dpi, bool csv, td_error *err);

#endif
