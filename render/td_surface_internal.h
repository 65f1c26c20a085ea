/* Internals of the 3-D surfaces shared by td_surface_scene.c (the checked
 * data, the view, and the layout of the text around the box),
 * td_surface_raster.c (the lit surface rasterised with GL) and
 * td_surface.c (everything drawn with Cairo, the images and files). Not
 * part of the library's interface. */
#ifndef TD_SURFACE_INTERNAL_H
#define TD_SURFACE_INTERNAL_H

#include <cairo.h>
#include <stdbool.h>

#include "td_plot.h"
#include "td_surface.h"

typedef struct {
    td_text_extent e;
    const char *markup; /* the caller's text, or own */
    char own[64];       /* tick labels are made here */
    double size;
} label;

typedef struct {
    td_ticks t;
    double pos[TD_MAX_TICKS]; /* where each tick sits: its value (log10 of it on a log colour bar) */
    label lab[TD_MAX_TICKS];
    bool shown[TD_MAX_TICKS];
    double lx[TD_MAX_TICKS], ly[TD_MAX_TICKS]; /* label centres, user units */
    int most; /* at most this many ticks */
    bool hidden; /* seen end-on: no ticks, no labels */
    /* the edge that carries the axis, box units, from the low to the high end */
    double p0[3], p1[3];
    double dx, dy;     /* screen direction away from the box, perpendicular to the edge */
    double ex, ey;     /* screen direction of the edge (low to high) */
    label name;        /* axis label */
    bool has_name;
    double name_x, name_y, name_angle;
} axis_layout;

typedef struct {
    const td_surface *s;
    double lo[3], hi[3];  /* axis limits: x, y as the grid, z widened to ticks where that costs little */
    double clo, chi;      /* colour limits (log10 z when log_color) */
    bool cflat;           /* constant colour value: the middle of the map */
    double half[3];       /* half sides of the box the data are mapped to */
    double rot[3][3];     /* box -> camera; rows: screen right, screen up, toward the viewer */
    double eye[3];        /* unit vector toward the viewer */
    double back[3];       /* coordinate of the back plane normal to each axis (box units) */
    double W, H;          /* canvas, user units (points on a page, pixels in td_surface_render) */
    double font;          /* the axis labels' size in user units; 0: in proportion to the canvas */
    double fs_tick, fs_label, fs_title, tick_len, gap, lw;
    double scale, cx, cy; /* box camera (x, y) -> user units: (cx + scale*x, cy - scale*y) */
    double aw, ah;        /* the area the box and its labels must fit, user units */
    axis_layout ax[3];
    bool has_title;
    label title;
    double title_y;
    /* colour bar */
    axis_layout cb;
    double cb_x0, cb_y0, cb_x1, cb_y1;
    label cb_name;
    bool has_cb_name;
    double cb_name_x, cb_name_y;
} scene;

typedef struct {
    cairo_surface_t *img; /* premultiplied ARGB32, transparent where there is no surface */
    double x0, y0;        /* its top left corner, user units */
    double res;           /* its pixels per user unit */
} raster;

/* x of grid point (i, j) */
static inline double surface_x(const td_surface *s, int i, int j)
{
    return s->xg ? s->xg[(size_t)j * (size_t)s->nx + (size_t)i] : s->x[i];
}

/* td_surface_scene.c */
void surface_colour(double t, double rgb[3]);
void surface_to_box(const scene *sc, double x, double y, double z, double b[3]);
void surface_user_xy(const scene *sc, const double b[3], double *px, double *py);
td_status surface_scene_init(scene *sc, const td_surface *s, double width, double height, td_error *err);
void surface_scene_layout(cairo_t *cr, scene *sc);

/* td_surface.c: the whole page of width x height user units into cr (a
 * PDF, an SVG, an image scaled to pixels, a recording surface): axis labels
 * of font user units (0: in proportion to the page), the surface
 * rasterised at res pixels per user unit */
td_status surface_draw_page(cairo_t *cr, const td_surface *s, double width, double height, double font, double res,
                            td_error *err);

/* td_surface_raster.c */
td_status surface_raster_render(const scene *sc, double res, raster *out, td_error *err);

#endif
