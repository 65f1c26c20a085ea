/* 3-D surfaces z(x, y): the lit surface is rasterised offscreen with
 * fixed-function OpenGL (supersampled, transparent background), and
 * everything else -- back planes with grid lines, axes, ticks, labels,
 * colour bar, title -- is drawn with Cairo around it, from the same
 * model-view-projection, computed here in C, so every tick lands where the
 * GL surface says it should. The one drawing path serves the ARGB32 image,
 * SVG and PDF (raster surface embedded, text as vector glyphs). Colour map,
 * ticks, markup text and CSV column names are td_plot's, so that 3-D
 * figures read like the 2-D ones beside them. */
#include "td_surface.h"

#include <GL/gl.h>
#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "td_atomic.h"
#include "td_glctx.h"

enum { MIN_SIDE = 32, MAX_SIDE = 8192 };

/* ---- colours, ticks and text: td_plot's, so that 2-D and 3-D figures match ---- */

/* The surface takes the colour map without its darkest and lightest ends:
 * near-black faces would lose their shading, near-white summits would melt
 * into the page. The colour bar shows the same part of the map. */
static void surface_colour(double t, double rgb[3])
{
    if (isnan(t)) {
        td_colormap(NAN, rgb); /* grey: log_color cells with z <= 0 */
        return;
    }
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    td_colormap(0.08 + 0.84 * t, rgb);
}

typedef struct {
    td_text_extent e;
    const char *markup; /* the caller's text, or own */
    char own[64];       /* tick labels are made here */
    double size;
} label;

static void label_make(cairo_t *cr, const char *markup, double size, label *l)
{
    l->markup = markup ? markup : "";
    l->size = size;
    td_text_measure(cr, l->markup, size, &l->e);
}

static void label_tick(cairo_t *cr, const td_ticks *t, double v, double size, label *l)
{
    td_ticks_label_markup(t, v, l->own, sizeof l->own);
    l->markup = l->own;
    l->size = size;
    td_text_measure(cr, l->own, size, &l->e);
}

static double label_height(const label *l)
{
    return l->e.ascent + l->e.descent;
}

/* Draws l with the centre of its ink box at (cx, cy), its baseline turned by angle (radians, Cairo's y-down sense) */
static void label_draw(cairo_t *cr, const label *l, double cx, double cy, double angle)
{
    td_text_draw(cr, l->markup, l->size, cx, cy, angle, 0.5, TD_TEXT_MIDDLE);
}

/* Half extents of l's box, turned by angle, along screen x and y */
static void label_half(const label *l, double angle, double *hw, double *hh)
{
    double c = fabs(cos(angle)), s = fabs(sin(angle)), w = l->e.width / 2, h = label_height(l) / 2;
    *hw = c * w + s * h;
    *hh = s * w + c * h;
}

/* How far l's box, turned by angle, reaches from its centre in the screen direction (dx, dy) */
static double label_support(const label *l, double angle, double dx, double dy)
{
    double c = cos(angle), s = sin(angle);
    return fabs(dx * c + dy * s) * l->e.width / 2 + fabs(-dx * s + dy * c) * label_height(l) / 2;
}

/* td_ticks_linear's ticks, at most `most` of them (a 3-D axis is short and its labels must not touch): a
 * smaller target first, then coarser nice steps (1 -> 2 -> 5 -> 10) */
static void ticks_at_most(double lo, double hi, int most, td_ticks *t)
{
    for (int target = most; target >= 2; target--) {
        td_ticks_linear(lo, hi, target, t);
        if (t->n <= most)
            return;
    }
    for (int pass = 0; pass < 8 && t->n > most && t->step > 0 && isfinite(t->step); pass++) {
        double e = pow(10.0, floor(log10(t->step) + 1e-9)), m = t->step / e;
        double step = (m < 1.5 ? 2 : m < 3 ? 5 : 10) * e, first = ceil(fmin(lo, hi) / step - 1e-9);
        double last = floor(fmax(lo, hi) / step + 1e-9);
        if (last - first + 1 < 2)
            break; /* coarser would leave one tick: keep these */
        t->n = 0;
        /* NOLINTNEXTLINE(cert-flp30-c): whole numbers far below 2^53, and at most TD_MAX_TICKS of them */
        for (double k = first; k <= last && t->n < TD_MAX_TICKS; k++)
            t->v[t->n++] = k == 0 ? 0.0 : k * step;
        t->step = step;
    }
}

/* ---- the scene: data, view and layout ---- */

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
    double W, H;          /* canvas, user units */
    double fs_tick, fs_label, fs_title, tick_len, gap, lw;
    double scale, cx, cy; /* box camera (x, y) -> user units: (cx + scale*x, cy - scale*y) */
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

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Box coordinates of a data point */
static void to_box(const scene *sc, double x, double y, double z, double b[3])
{
    double v[3] = {x, y, z};
    for (int k = 0; k < 3; k++)
        b[k] = sc->half[k] * (2.0 * (v[k] - sc->lo[k]) / (sc->hi[k] - sc->lo[k]) - 1.0);
}

/* Screen position at unit scale around the origin (y down) */
static void unit_xy(const scene *sc, const double b[3], double *ux, double *uy)
{
    *ux = dot3(sc->rot[0], b);
    *uy = -dot3(sc->rot[1], b);
}

static void user_xy(const scene *sc, const double b[3], double *px, double *py)
{
    double ux, uy;
    unit_xy(sc, b, &ux, &uy);
    *px = sc->cx + sc->scale * ux;
    *py = sc->cy + sc->scale * uy;
}

static td_status check_grid(const double *v, int n, char name, td_error *err)
{
    if (!v)
        return td_fail(err, TD_ERR_INVALID, "surface: no %c values (NULL) for the %d grid points", name, n);
    for (int i = 0; i < n; i++) {
        if (!isfinite(v[i]))
            return td_fail(err, TD_ERR_INVALID, "surface: %c[%d] is not finite; the grid must be finite and ascending",
                           name, i);
        if (i > 0 && !(v[i] > v[i - 1]))
            return td_fail(err, TD_ERR_INVALID,
                           "surface: %c must be strictly ascending, but %c[%d] = %g follows %c[%d] = %g", name, name, i,
                           v[i], name, i - 1, v[i - 1]);
    }
    return TD_OK;
}

/* Checks s and sets the data ranges and the view */
static td_status scene_init(scene *sc, const td_surface *s, int width, int height, td_error *err)
{
    memset(sc, 0, sizeof *sc);
    if (!s)
        return td_fail(err, TD_ERR_INVALID, "surface: no surface given (NULL)");
    if (width < MIN_SIDE || height < MIN_SIDE || width > MAX_SIDE || height > MAX_SIDE)
        return td_fail(err, TD_ERR_INVALID, "surface: image of %d x %d: width and height must be %d to %d", width,
                       height, MIN_SIDE, MAX_SIDE);
    if (s->nx < 2 || s->ny < 2)
        return td_fail(err, TD_ERR_INVALID, "surface: grid of nx = %d by ny = %d points; a surface needs nx >= 2 and "
                       "ny >= 2", s->nx, s->ny);
    if ((double)s->nx * s->ny > 1e8)
        return td_fail(err, TD_ERR_INVALID, "surface: grid of %d x %d points is too large (at most 1e8 points)", s->nx,
                       s->ny);
    td_status st = check_grid(s->x, s->nx, 'x', err);
    if (st == TD_OK)
        st = check_grid(s->y, s->ny, 'y', err);
    if (st != TD_OK)
        return st;
    if (!s->z)
        return td_fail(err, TD_ERR_INVALID, "surface: no z values (NULL) for the %d x %d grid", s->nx, s->ny);
    double az = s->azimuth_deg == 0 ? -60 : s->azimuth_deg, el = s->elevation_deg == 0 ? 30 : s->elevation_deg;
    if (!isfinite(az) || !isfinite(el) || fabs(el) > 90)
        return td_fail(err, TD_ERR_INVALID, "surface: view azimuth %g, elevation %g degrees: the elevation must be in "
                       "[-90, 90]", s->azimuth_deg, s->elevation_deg);

    size_t n = (size_t)s->nx * (size_t)s->ny;
    double zmin = INFINITY, zmax = -INFINITY, cmin = INFINITY, cmax = -INFINITY;
    size_t finite = 0;
    for (size_t k = 0; k < n; k++) {
        double z = s->z[k];
        if (!isfinite(z))
            continue;
        finite++;
        zmin = fmin(zmin, z);
        zmax = fmax(zmax, z);
        if (s->log_color) {
            if (z > 0) {
                cmin = fmin(cmin, log10(z));
                cmax = fmax(cmax, log10(z));
            }
        } else {
            cmin = fmin(cmin, z);
            cmax = fmax(cmax, z);
        }
    }
    if (finite == 0)
        return td_fail(err, TD_ERR_INVALID, "surface: none of the %d x %d z values is finite (all NaN or inf)", s->nx,
                       s->ny);
    if (s->log_color && !(cmax >= cmin))
        return td_fail(err, TD_ERR_INVALID, "surface: log_color needs some z > 0, but every finite z is <= 0 "
                       "(largest %g)", zmax + 0.0 /* no "-0" */);

    sc->s = s;
    sc->W = width;
    sc->H = height;
    sc->lo[0] = s->x[0];
    sc->hi[0] = s->x[s->nx - 1];
    sc->lo[1] = s->y[0];
    sc->hi[1] = s->y[s->ny - 1];
    if (!isfinite(sc->hi[0] - sc->lo[0]) || !isfinite(sc->hi[1] - sc->lo[1]) || !isfinite(zmax - zmin))
        return td_fail(err, TD_ERR_INVALID, "surface: the x, y or z range overflows a double (x %g to %g, y %g to %g, "
                       "z %g to %g)", sc->lo[0], sc->hi[0], sc->lo[1], sc->hi[1], zmin, zmax);
    /* z: a constant surface gets a range around its value, then the axis ends on ticks */
    double zlo = zmin, zhi = zmax;
    if (!(zhi - zlo > 1e-12 * fmax(fabs(zlo), fabs(zhi)))) {
        double d = zlo == 0 ? 1.0 : 0.1 * fabs(zlo);
        zlo -= d;
        zhi += d;
    }
    td_ticks zt;
    td_ticks_linear(zlo, zhi, 5, &zt);
    sc->lo[2] = zlo;
    sc->hi[2] = zhi;
    if (zt.step > 0 && isfinite(zt.step)) {
        /* an axis that ends on a tick, unless that would leave much of the box empty */
        double zlo_t = floor(zlo / zt.step + 1e-9) * zt.step, zhi_t = ceil(zhi / zt.step - 1e-9) * zt.step;
        if (zlo - zlo_t <= 0.06 * (zhi - zlo))
            sc->lo[2] = fmin(zlo, zlo_t);
        if (zhi_t - zhi <= 0.06 * (zhi - zlo))
            sc->hi[2] = fmax(zhi, zhi_t);
    }
    sc->clo = cmin;
    sc->chi = cmax;
    if (!(cmax - cmin > 1e-12 * fmax(fabs(cmin), fabs(cmax)))) {
        sc->cflat = true;
        double d = s->log_color ? 0.5 : cmin == 0 ? 1.0 : 0.1 * fabs(cmin);
        sc->clo = cmin - d;
        sc->chi = cmax + d;
    }

    /* a cube-ish box, a little lower than wide, as MATLAB's default 3-D axes */
    sc->half[0] = 1.0;
    sc->half[1] = 1.0;
    sc->half[2] = 0.78;

    /* MATLAB's view(az, el): az counter-clockwise about z from the -y axis */
    double a = az * M_PI / 180, e = el * M_PI / 180;
    double right[3] = {cos(a), sin(a), 0};
    double up[3] = {-sin(a) * sin(e), cos(a) * sin(e), cos(e)};
    double toward[3] = {sin(a) * cos(e), -cos(a) * cos(e), sin(e)};
    memcpy(sc->rot[0], right, sizeof right);
    memcpy(sc->rot[1], up, sizeof up);
    memcpy(sc->rot[2], toward, sizeof toward);
    memcpy(sc->eye, toward, sizeof toward);
    /* the back plane of each pair is the one away from the viewer */
    for (int k = 0; k < 3; k++)
        sc->back[k] = sc->eye[k] > 0 ? -sc->half[k] : sc->half[k];
    return TD_OK;
}

static double colour_value(const scene *sc, double z)
{
    if (!isfinite(z))
        return NAN;
    if (sc->s->log_color) {
        if (!(z > 0))
            return NAN; /* grey */
        z = log10(z);
    }
    if (sc->cflat)
        return 0.5;
    return (z - sc->clo) / (sc->chi - sc->clo);
}

/* ---- layout ---- */

typedef struct {
    double ax, ay; /* anchor at unit scale (moves with the scale) */
    double ox, oy; /* fixed offset, user units */
    double hw, hh; /* half extents */
} item;

enum { MAX_ITEMS = 8 + 3 * (TD_MAX_TICKS + 2) };

static void items_extent(const item *it, int n, double s, double ext[4])
{
    ext[0] = ext[1] = INFINITY;
    ext[2] = ext[3] = -INFINITY;
    for (int i = 0; i < n; i++) {
        double x = s * it[i].ax + it[i].ox, y = s * it[i].ay + it[i].oy;
        ext[0] = fmin(ext[0], x - it[i].hw);
        ext[1] = fmin(ext[1], y - it[i].hh);
        ext[2] = fmax(ext[2], x + it[i].hw);
        ext[3] = fmax(ext[3], y + it[i].hh);
    }
}

/* Support of a box of half extents (hw, hh) in direction (dx, dy) */
static double support(double hw, double hh, double dx, double dy)
{
    return fabs(dx) * hw + fabs(dy) * hh;
}

/* Sets the edges that carry the x, y and z axes (MATLAB's choice: x and y on
 * the front edges of the floor, z on the vertical edge at the leftmost corner) */
static void axis_edges(scene *sc)
{
    const double *h = sc->half;
    double zf = sc->back[2];
    /* x axis: along x, at the front y */
    double yf = -sc->back[1], xf = -sc->back[0];
    double e0[3][3] = {{-h[0], yf, zf}, {xf, -h[1], zf}, {0, 0, -h[2]}};
    double e1[3][3] = {{h[0], yf, zf}, {xf, h[1], zf}, {0, 0, h[2]}};
    /* z: the leftmost floor corner on screen, ties broken toward the back */
    double best = INFINITY;
    for (int i = 0; i < 4; i++) {
        double c[3] = {i & 1 ? h[0] : -h[0], i & 2 ? h[1] : -h[1], 0};
        double key = dot3(sc->rot[0], c) + 1e-6 * dot3(sc->eye, c);
        if (key < best - 1e-12) {
            best = key;
            e0[2][0] = e1[2][0] = c[0];
            e0[2][1] = e1[2][1] = c[1];
        }
    }
    for (int a = 0; a < 3; a++) {
        axis_layout *L = &sc->ax[a];
        memcpy(L->p0, e0[a], sizeof L->p0);
        memcpy(L->p1, e1[a], sizeof L->p1);
        double x0, y0, x1, y1;
        unit_xy(sc, L->p0, &x0, &y0);
        unit_xy(sc, L->p1, &x1, &y1);
        double len = hypot(x1 - x0, y1 - y0);
        /* an edge seen (nearly) end-on cannot carry readable ticks: the axis is left out */
        L->hidden = len < 0.2 * sc->half[a];
        if (len < 1e-9) {
            /* any outward direction will do */
            L->ex = 1;
            L->ey = 0;
        } else {
            L->ex = (x1 - x0) / len;
            L->ey = (y1 - y0) / len;
        }
        double nx = -L->ey, ny = L->ex, mx = (x0 + x1) / 2, my = (y0 + y1) / 2;
        if (nx * mx + ny * my < 0) {
            nx = -nx;
            ny = -ny;
        }
        if (fabs(nx * mx + ny * my) < 1e-9 && ny < 0) {
            nx = -nx;
            ny = -ny;
        }
        L->dx = nx;
        L->dy = ny;
    }
}

static double tick_offset(const scene *sc)
{
    return sc->tick_len + sc->gap;
}

/* Measures the tick labels of axis a and adds them (and the axis label) to it */
static int axis_items(cairo_t *cr, scene *sc, int a, item *it)
{
    axis_layout *L = &sc->ax[a];
    int n = 0;
    double far = 0; /* deepest tick label along the outward direction */
    for (int i = 0; i < L->t.n; i++) {
        label_tick(cr, &L->t, L->t.v[i], sc->fs_tick, &L->lab[i]);
        double hw, hh;
        label_half(&L->lab[i], 0, &hw, &hh);
        double b[3];
        memcpy(b, L->p0, sizeof b);
        double t = (L->pos[i] - sc->lo[a]) / (sc->hi[a] - sc->lo[a]);
        b[a] = sc->half[a] * (2 * t - 1);
        double sup = support(hw, hh, L->dx, L->dy), off = tick_offset(sc) + sup;
        unit_xy(sc, b, &it[n].ax, &it[n].ay);
        it[n].ox = L->dx * off;
        it[n].oy = L->dy * off;
        it[n].hw = hw;
        it[n].hh = hh;
        far = fmax(far, 2 * sup);
        n++;
    }
    double mx, my, b0x, b0y, b1x, b1y;
    unit_xy(sc, L->p0, &b0x, &b0y);
    unit_xy(sc, L->p1, &b1x, &b1y);
    mx = (b0x + b1x) / 2;
    my = (b0y + b1y) / 2;
    const char *name = a == 0 ? sc->s->xlabel : a == 1 ? sc->s->ylabel : sc->s->zlabel;
    L->has_name = name && *name && !L->hidden;
    if (L->has_name) {
        label_make(cr, name, sc->fs_label, &L->name);
        double ang;
        if (a == 2) {
            ang = -M_PI / 2; /* reads bottom to top */
        } else {
            ang = atan2(L->ey, L->ex);
            if (ang > M_PI / 2)
                ang -= M_PI;
            if (ang < -M_PI / 2)
                ang += M_PI;
            if (fabs(ang) > 80 * M_PI / 180)
                ang = -M_PI / 2; /* steep: read bottom to top, as the z label */
        }
        L->name_angle = ang;
        double hw, hh;
        label_half(&L->name, ang, &hw, &hh);
        /* the label clears the tick labels along the outward direction */
        double off = tick_offset(sc) + far + sc->gap + label_support(&L->name, ang, L->dx, L->dy);
        it[n].ax = mx;
        it[n].ay = my;
        it[n].ox = L->dx * off;
        it[n].oy = L->dy * off;
        it[n].hw = hw;
        it[n].hh = hh;
        n++;
    }
    return n;
}

static bool rects_overlap(double ax, double ay, double ahw, double ahh, double bx, double by, double bhw, double bhh,
                          double margin)
{
    return fabs(ax - bx) < ahw + bhw + margin && fabs(ay - by) < ahh + bhh + margin;
}

/* A text box turned by angle about its centre */
typedef struct {
    double x, y, hw, hh, angle;
} obb;

static obb label_obb(const label *l, double x, double y, double angle)
{
    return (obb){x, y, l->e.width / 2, label_height(l) / 2, angle};
}

/* Separating axes: two boxes are apart if and only if their projections on one of the four edge normals are */
static bool obb_overlap(const obb *a, const obb *b, double margin)
{
    const obb *box[2] = {a, b};
    double dx = b->x - a->x, dy = b->y - a->y;
    for (int k = 0; k < 4; k++) {
        double ang = box[k / 2]->angle + (k % 2) * M_PI / 2, ux = cos(ang), uy = sin(ang);
        double r = 0;
        for (int m = 0; m < 2; m++) {
            double c = cos(box[m]->angle), s = sin(box[m]->angle);
            r += fabs(ux * c + uy * s) * box[m]->hw + fabs(-ux * s + uy * c) * box[m]->hh;
        }
        if (fabs(dx * ux + dy * uy) >= r + margin)
            return false;
    }
    return true;
}

/* Colour bar: ticks and labels on the right of a vertical bar, the name rotated beside them */
static void colourbar_layout(cairo_t *cr, scene *sc, double top, double bottom)
{
    axis_layout *L = &sc->cb;
    double len = (bottom - top) * 0.78;
    sc->cb_y0 = top + (bottom - top - len) / 2;
    sc->cb_y1 = sc->cb_y0 + len;
    int target = (int)fmin(8, fmax(3, len / (2.6 * sc->fs_tick)));
    if (sc->s->log_color) {
        /* decades (or 1-2-5 within one), placed at their logarithms */
        td_ticks_log(pow(10.0, sc->clo), pow(10.0, sc->chi), target, &L->t);
        for (int i = 0; i < L->t.n; i++)
            L->pos[i] = L->t.v[i] > 0 ? log10(L->t.v[i]) : -INFINITY;
    } else {
        ticks_at_most(sc->clo, sc->chi, target, &L->t);
        memcpy(L->pos, L->t.v, sizeof L->pos);
    }
    double wmax = 0;
    for (int i = 0; i < L->t.n; i++) {
        label_tick(cr, &L->t, L->t.v[i], sc->fs_tick, &L->lab[i]);
        wmax = fmax(wmax, L->lab[i].e.width);
    }
    const char *name = sc->s->zlabel;
    sc->has_cb_name = name && *name;
    double name_h = 0;
    if (sc->has_cb_name) {
        label_make(cr, name, sc->fs_label, &sc->cb_name);
        /* a long label must not run past the band it stands in */
        if (sc->cb_name.e.width > bottom - top)
            label_make(cr, name, sc->fs_label * (bottom - top) / sc->cb_name.e.width, &sc->cb_name);
        name_h = label_height(&sc->cb_name);
    }
    double bar_w = fmax(6, 0.9 * sc->fs_label);
    double pad = 0.8 * sc->fs_label;
    double right = sc->W - pad;
    if (sc->has_cb_name) {
        sc->cb_name_x = right - name_h / 2;
        right -= name_h + 1.5 * sc->gap;
    }
    sc->cb_x1 = right - wmax - sc->gap - sc->tick_len;
    sc->cb_x0 = sc->cb_x1 - bar_w;
    sc->cb_name_y = (sc->cb_y0 + sc->cb_y1) / 2;
    for (int i = 0; i < L->t.n; i++) {
        double t = (L->pos[i] - sc->clo) / (sc->chi - sc->clo);
        L->lx[i] = sc->cb_x1 + sc->tick_len + sc->gap + L->lab[i].e.width / 2;
        L->ly[i] = sc->cb_y1 - t * (sc->cb_y1 - sc->cb_y0);
        L->shown[i] = t >= -1e-9 && t <= 1 + 1e-9;
    }
    /* neighbours that would touch: the later one goes */
    for (int i = 1; i < L->t.n; i++) {
        int prev = i - 1;
        while (prev >= 0 && !L->shown[prev])
            prev--;
        if (prev >= 0 && L->shown[i] && fabs(L->ly[i] - L->ly[prev]) < 1.15 * sc->fs_tick)
            L->shown[i] = false;
    }
}

/* Places everything: text sizes, title, colour bar, then the largest box
 * scale at which the box, its tick labels and axis labels fit the rest */
static void scene_layout(cairo_t *cr, scene *sc)
{
    double base = fmin(sc->W, sc->H * 4.0 / 3.0);
    sc->fs_label = fmax(7.0, 0.028 * base);
    sc->fs_tick = 0.86 * sc->fs_label;
    sc->fs_title = 1.12 * sc->fs_label;
    sc->tick_len = 0.32 * sc->fs_label;
    sc->gap = 0.28 * sc->fs_label;
    sc->lw = fmax(0.6, sc->fs_label / 13.0);
    double pad = 0.6 * sc->fs_label;

    double top = pad;
    sc->has_title = sc->s->title && *sc->s->title;
    if (sc->has_title) {
        label_make(cr, sc->s->title, sc->fs_title, &sc->title);
        if (sc->title.e.width > sc->W - 2 * pad)
            label_make(cr, sc->s->title, sc->fs_title * (sc->W - 2 * pad) / sc->title.e.width, &sc->title);
        double th = label_height(&sc->title);
        sc->title_y = pad + th / 2;
        top = pad + th + pad;
    }
    colourbar_layout(cr, sc, top, sc->H - pad);
    double ax0 = pad, ay0 = top, aw = sc->cb_x0 - 1.2 * sc->fs_label - pad, ah = sc->H - pad - top;

    axis_edges(sc);
    for (int a = 0; a < 3; a++)
        sc->ax[a].most = 7;

    item it[MAX_ITEMS];
    double spare = 0; /* width the plot leaves unused */
    for (int iter = 0; iter < 8; iter++) {
        int n = 0;
        for (int i = 0; i < 8; i++) {
            double c[3] = {i & 1 ? sc->half[0] : -sc->half[0], i & 2 ? sc->half[1] : -sc->half[1],
                           i & 4 ? sc->half[2] : -sc->half[2]};
            unit_xy(sc, c, &it[n].ax, &it[n].ay);
            it[n].ox = it[n].oy = it[n].hw = it[n].hh = 0;
            n++;
        }
        int first[3];
        for (int a = 0; a < 3; a++) {
            axis_layout *L = &sc->ax[a];
            ticks_at_most(sc->lo[a], sc->hi[a], L->most, &L->t);
            if (L->hidden)
                L->t.n = 0;
            memcpy(L->pos, L->t.v, sizeof L->pos);
            first[a] = n;
            n += axis_items(cr, sc, a, it + n);
        }
        /* the largest scale that fits, by bisection (the extent grows with the scale) */
        double lo = 0, hi = 4 * fmax(sc->W, sc->H), ext[4];
        for (int k = 0; k < 60; k++) {
            double mid = (lo + hi) / 2;
            items_extent(it, n, mid, ext);
            if (ext[2] - ext[0] <= aw && ext[3] - ext[1] <= ah)
                lo = mid;
            else
                hi = mid;
        }
        sc->scale = fmax(lo, 1e-3);
        items_extent(it, n, sc->scale, ext);
        sc->cx = ax0 + (aw - (ext[2] - ext[0])) / 2 - ext[0];
        spare = aw - (ext[2] - ext[0]);
        sc->cy = ay0 + (ah - (ext[3] - ext[1])) / 2 - ext[1];
        bool changed = false;
        for (int a = 0; a < 3; a++) {
            axis_layout *L = &sc->ax[a];
            int k = first[a];
            bool crowded = false;
            for (int i = 0; i < L->t.n; i++, k++) {
                L->lx[i] = sc->cx + sc->scale * it[k].ax + it[k].ox;
                L->ly[i] = sc->cy + sc->scale * it[k].ay + it[k].oy;
                L->shown[i] = true;
                if (i > 0 && rects_overlap(L->lx[i], L->ly[i], it[k].hw, it[k].hh, L->lx[i - 1], L->ly[i - 1],
                                           it[k - 1].hw, it[k - 1].hh, 0.6 * sc->fs_tick))
                    crowded = true;
            }
            if (L->has_name) {
                L->name_x = sc->cx + sc->scale * it[k].ax + it[k].ox;
                L->name_y = sc->cy + sc->scale * it[k].ay + it[k].oy;
            }
            if (crowded && L->most > 2) {
                L->most--;
                changed = true;
            }
        }
        if (!changed)
            break;
    }
    /* a plot limited by the height leaves width unused: the colour bar moves
     * in by half of it: plot and bar stay together, the pair centred */
    if (spare > 0) {
        double dx = -spare / 2;
        sc->cb_x0 += dx;
        sc->cb_x1 += dx;
        sc->cb_name_x += dx;
        for (int i = 0; i < sc->cb.t.n; i++)
            sc->cb.lx[i] += dx;
    }
    /* what still collides (labels of two axes meeting at a corner): the later one goes */
    obb kept[3 * TD_MAX_TICKS + 6];
    int nk = 0;
    for (int a = 0; a < 3; a++) {
        axis_layout *L = &sc->ax[a];
        if (L->has_name)
            kept[nk++] = label_obb(&L->name, L->name_x, L->name_y, L->name_angle);
    }
    for (int a = 0; a < 3; a++) {
        axis_layout *L = &sc->ax[a];
        for (int i = 0; i < L->t.n; i++) {
            obb o = label_obb(&L->lab[i], L->lx[i], L->ly[i], 0);
            for (int k = 0; k < nk && L->shown[i]; k++)
                if (obb_overlap(&o, &kept[k], 0.15 * sc->fs_tick))
                    L->shown[i] = false;
            if (L->shown[i] && nk < (int)(sizeof kept / sizeof kept[0]))
                kept[nk++] = o;
        }
    }
}

/* ---- the GL raster ---- */

typedef struct {
    cairo_surface_t *img; /* premultiplied ARGB32, transparent where there is no surface */
    double x0, y0;        /* its top left corner, user units */
    double res;           /* its pixels per user unit */
} raster;

/* Column-major 4x4 for glLoadMatrixd */
static void gl_matrices(const scene *sc, double res, int rx0, int ry0, int rw, int rh, double proj[16],
                        double mv[16])
{
    memset(proj, 0, 16 * sizeof *proj);
    memset(mv, 0, 16 * sizeof *mv);
    /* raster pixel of camera (X, Y): ((cx + s X) res - rx0, (cy - s Y) res - ry0); NDC from that */
    proj[0] = 2 * res * sc->scale / rw;
    proj[12] = 2 * (sc->cx * res - rx0) / rw - 1;
    proj[5] = 2 * res * sc->scale / rh;
    proj[13] = 1 - 2 * (sc->cy * res - ry0) / rh;
    proj[10] = -1.0 / 3.0; /* camera z toward the viewer; the box fits in |z| < 3 */
    proj[15] = 1;
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            mv[c * 4 + r] = sc->rot[r][c];
    mv[15] = 1;
}

/* Grid vertices in box units, normals from central differences (one-sided next to NaN), colours */
static td_status build_mesh(const scene *sc, float **pos, float **nrm, float **col, float **wire, unsigned **tri,
                            size_t *ntri, unsigned **seg, size_t *nseg, td_error *err)
{
    const td_surface *s = sc->s;
    int nx = s->nx, ny = s->ny;
    size_t n = (size_t)nx * (size_t)ny;
    *pos = malloc(n * 3 * sizeof **pos);
    *nrm = malloc(n * 3 * sizeof **nrm);
    *col = malloc(n * 4 * sizeof **col);
    *wire = malloc(n * 4 * sizeof **wire);
    *tri = malloc((size_t)(nx - 1) * (size_t)(ny - 1) * 6 * sizeof **tri);
    /* wire: about 24 lines each way, whatever the grid */
    int sx = (nx - 1 + 23) / 24, sy = (ny - 1 + 23) / 24;
    size_t maxseg = ((size_t)(ny / sy + 2) * (size_t)nx + (size_t)(nx / sx + 2) * (size_t)ny) * 2;
    *seg = malloc(maxseg * sizeof **seg);
    if (!*pos || !*nrm || !*col || !*wire || !*tri || !*seg)
        return td_fail(err, TD_ERR_NOMEM, "surface: out of memory for a %d x %d mesh", nx, ny);
    double *bx = malloc((size_t)nx * sizeof *bx), *by = malloc((size_t)ny * sizeof *by);
    if (!bx || !by) {
        free(bx);
        free(by);
        return td_fail(err, TD_ERR_NOMEM, "surface: out of memory for a %d x %d mesh", nx, ny);
    }
    double b[3];
    for (int i = 0; i < nx; i++) {
        to_box(sc, s->x[i], sc->lo[1], sc->lo[2], b);
        bx[i] = b[0];
    }
    for (int j = 0; j < ny; j++) {
        to_box(sc, sc->lo[0], s->y[j], sc->lo[2], b);
        by[j] = b[1];
    }
#define BZ(i, j) (sc->half[2] * (2.0 * (s->z[(size_t)(j) * nx + (i)] - sc->lo[2]) / (sc->hi[2] - sc->lo[2]) - 1.0))
#define OK(i, j) isfinite(s->z[(size_t)(j) * nx + (i)])
    for (int j = 0; j < ny; j++) {
        for (int i = 0; i < nx; i++) {
            size_t k = (size_t)j * nx + i;
            double z = s->z[k];
            (*pos)[3 * k] = (float)bx[i];
            (*pos)[3 * k + 1] = (float)by[j];
            (*pos)[3 * k + 2] = isfinite(z) ? (float)BZ(i, j) : 0.0f;
            double gx = 0, gy = 0;
            if (isfinite(z)) {
                int il = i > 0 && OK(i - 1, j) ? i - 1 : i, ir = i < nx - 1 && OK(i + 1, j) ? i + 1 : i;
                if (ir != il)
                    gx = (BZ(ir, j) - BZ(il, j)) / (bx[ir] - bx[il]);
                int jl = j > 0 && OK(i, j - 1) ? j - 1 : j, jr = j < ny - 1 && OK(i, j + 1) ? j + 1 : j;
                if (jr != jl)
                    gy = (BZ(i, jr) - BZ(i, jl)) / (by[jr] - by[jl]);
            }
            double len = sqrt(gx * gx + gy * gy + 1);
            (*nrm)[3 * k] = (float)(-gx / len);
            (*nrm)[3 * k + 1] = (float)(-gy / len);
            (*nrm)[3 * k + 2] = (float)(1 / len);
            double rgb[3];
            surface_colour(colour_value(sc, z), rgb);
            for (int c = 0; c < 3; c++) {
                (*col)[4 * k + c] = (float)rgb[c];
                (*wire)[4 * k + c] = (float)(0.62 * rgb[c]);
            }
            (*col)[4 * k + 3] = (*wire)[4 * k + 3] = 1.0f;
        }
    }
    size_t t = 0;
    for (int j = 0; j + 1 < ny; j++) {
        for (int i = 0; i + 1 < nx; i++) {
            if (!OK(i, j) || !OK(i + 1, j) || !OK(i, j + 1) || !OK(i + 1, j + 1))
                continue;
            unsigned a = (unsigned)(j * nx + i), bb = a + 1, c = a + (unsigned)nx, d = c + 1;
            /* the diagonal along the smaller height difference bends the surface less */
            double zab = fabs(s->z[a] - s->z[d]), zbc = fabs(s->z[bb] - s->z[c]);
            unsigned q[6] = {a, bb, d, a, d, c};
            if (zbc < zab) {
                unsigned q2[6] = {a, bb, c, bb, d, c};
                memcpy(q, q2, sizeof q);
            }
            memcpy(*tri + t, q, sizeof q);
            t += 6;
        }
    }
    *ntri = t;
    size_t m = 0;
    for (int j = 0; j < ny; j++) {
        if (j % sy != 0 && j != ny - 1)
            continue;
        for (int i = 0; i + 1 < nx; i++)
            if (OK(i, j) && OK(i + 1, j) && m + 2 <= maxseg) {
                (*seg)[m++] = (unsigned)(j * nx + i);
                (*seg)[m++] = (unsigned)(j * nx + i + 1);
            }
    }
    for (int i = 0; i < nx; i++) {
        if (i % sx != 0 && i != nx - 1)
            continue;
        for (int j = 0; j + 1 < ny; j++)
            if (OK(i, j) && OK(i, j + 1) && m + 2 <= maxseg) {
                (*seg)[m++] = (unsigned)(j * nx + i);
                (*seg)[m++] = (unsigned)((j + 1) * nx + i);
            }
    }
    *nseg = m;
#undef BZ
#undef OK
    free(bx);
    free(by);
    return TD_OK;
}

static void gl_draw(const double proj[16], const double mv[16], const float *pos, const float *nrm,
                    const float *col, const float *wire, const unsigned *tri, size_t ntri, const unsigned *seg,
                    size_t nseg, double line_px)
{
    glClearColor(0, 0, 0, 0);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    glShadeModel(GL_SMOOTH);
    glMatrixMode(GL_PROJECTION);
    glLoadMatrixd(proj);

    /* lights in eye space (set under an identity model-view): a key light
     * from the upper left front, a weak fill from the right; the ambient
     * keeps the colours of faces turned away readable against the colour bar */
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glEnable(GL_LIGHTING);
    glEnable(GL_NORMALIZE);
    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
    GLfloat ambient[4] = {0.36f, 0.36f, 0.36f, 1};
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
    GLfloat k_pos[4] = {-0.35f, 0.55f, 0.75f, 0}, k_diff[4] = {0.62f, 0.62f, 0.62f, 1};
    GLfloat k_spec[4] = {0.22f, 0.22f, 0.22f, 1};
    GLfloat f_pos[4] = {0.7f, -0.1f, 0.5f, 0}, f_diff[4] = {0.22f, 0.22f, 0.22f, 1}, none[4] = {0, 0, 0, 1};
    glEnable(GL_LIGHT0);
    glLightfv(GL_LIGHT0, GL_POSITION, k_pos);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, k_diff);
    glLightfv(GL_LIGHT0, GL_SPECULAR, k_spec);
    glLightfv(GL_LIGHT0, GL_AMBIENT, none);
    glEnable(GL_LIGHT1);
    glLightfv(GL_LIGHT1, GL_POSITION, f_pos);
    glLightfv(GL_LIGHT1, GL_DIFFUSE, f_diff);
    glLightfv(GL_LIGHT1, GL_SPECULAR, none);
    glLightfv(GL_LIGHT1, GL_AMBIENT, none);
    GLfloat m_spec[4] = {0.5f, 0.5f, 0.5f, 1};
    glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, m_spec);
    glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, 28.0f);
    glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
    glEnable(GL_COLOR_MATERIAL);
    glLoadMatrixd(mv);

    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_NORMAL_ARRAY);
    glEnableClientState(GL_COLOR_ARRAY);
    glVertexPointer(3, GL_FLOAT, 0, pos);
    glNormalPointer(GL_FLOAT, 0, nrm);
    /* the fill sits a little behind, so that the wire on it wins the depth test */
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1.0f, 1.0f);
    glColorPointer(4, GL_FLOAT, 0, col);
    /* in chunks: the count is a GLsizei */
    const size_t chunk = (size_t)1 << 24;
    for (size_t k = 0; k < ntri; k += chunk)
        glDrawElements(GL_TRIANGLES, (GLsizei)(ntri - k < chunk ? ntri - k : chunk), GL_UNSIGNED_INT, tri + k);
    glDisable(GL_POLYGON_OFFSET_FILL);
    if (nseg > 0) {
        glLineWidth((GLfloat)line_px);
        glColorPointer(4, GL_FLOAT, 0, wire);
        for (size_t k = 0; k < nseg; k += chunk)
            glDrawElements(GL_LINES, (GLsizei)(nseg - k < chunk ? nseg - k : chunk), GL_UNSIGNED_INT, seg + k);
    }
    glDisableClientState(GL_VERTEX_ARRAY);
    glDisableClientState(GL_NORMAL_ARRAY);
    glDisableClientState(GL_COLOR_ARRAY);
}

/* Renders the surface at res raster pixels per user unit, over the box's screen rectangle only */
static td_status raster_render(const scene *sc, double res, raster *out, td_error *err)
{
    out->img = NULL;
    double ext[4] = {INFINITY, INFINITY, -INFINITY, -INFINITY};
    for (int i = 0; i < 8; i++) {
        double c[3] = {i & 1 ? sc->half[0] : -sc->half[0], i & 2 ? sc->half[1] : -sc->half[1],
                       i & 4 ? sc->half[2] : -sc->half[2]};
        double x, y;
        user_xy(sc, c, &x, &y);
        ext[0] = fmin(ext[0], x);
        ext[1] = fmin(ext[1], y);
        ext[2] = fmax(ext[2], x);
        ext[3] = fmax(ext[3], y);
    }
    int rx0 = (int)fmax(0, floor(ext[0] * res) - 2), ry0 = (int)fmax(0, floor(ext[1] * res) - 2);
    int rx1 = (int)fmin(ceil(sc->W * res), ceil(ext[2] * res) + 2);
    int ry1 = (int)fmin(ceil(sc->H * res), ceil(ext[3] * res) + 2);
    int rw = rx1 - rx0, rh = ry1 - ry0;
    if (rw < 1 || rh < 1) {
        rw = rh = 1;
    }
    /* supersampling: 3 x 3 where it is affordable, else 2 x 2, else none (OSMesa has no MSAA) */
    int ss = 3;
    while (ss > 1 && ((double)rw * ss > 8192 || (double)rh * ss > 8192 || (double)rw * rh * ss * ss > 24e6))
        ss--;
    int gw = rw * ss, gh = rh * ss;

    float *pos = NULL, *nrm = NULL, *col = NULL, *wire = NULL;
    unsigned *tri = NULL, *seg = NULL;
    unsigned char *px = NULL;
    size_t ntri = 0, nseg = 0;
    td_glctx *gl = NULL;
    td_status st = build_mesh(sc, &pos, &nrm, &col, &wire, &tri, &ntri, &seg, &nseg, err);
    if (st == TD_OK) {
        gl = td_glctx_create(gw, gh, err);
        if (!gl) {
            st = err ? err->code : TD_ERR_IO;
            if (st == TD_OK)
                st = TD_ERR_IO;
        }
    }
    if (st == TD_OK) {
        double proj[16], mv[16];
        gl_matrices(sc, res, rx0, ry0, rw, rh, proj, mv);
        gl_draw(proj, mv, pos, nrm, col, wire, tri, ntri, seg, nseg, fmax(1.0, 0.55 * sc->lw * res * ss));
        px = malloc((size_t)gw * (size_t)gh * 4);
        if (!px)
            st = td_fail(err, TD_ERR_NOMEM, "surface: out of memory reading back %d x %d pixels", gw, gh);
    }
    if (st == TD_OK)
        st = td_glctx_read(gl, px, err);
    td_glctx_free(gl);
    free(pos);
    free(nrm);
    free(col);
    free(wire);
    free(tri);
    free(seg);
    if (st == TD_OK) {
        out->img = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, rw, rh);
        if (cairo_surface_status(out->img) != CAIRO_STATUS_SUCCESS) {
            cairo_surface_destroy(out->img);
            out->img = NULL;
            st = td_fail(err, TD_ERR_NOMEM, "surface: cannot make a %d x %d image", rw, rh);
        }
    }
    if (st == TD_OK) {
        /* box filter over ss x ss samples, to premultiplied native-endian 0xAARRGGBB */
        cairo_surface_flush(out->img);
        unsigned char *dst = cairo_image_surface_get_data(out->img);
        int stride = cairo_image_surface_get_stride(out->img);
        unsigned n = (unsigned)(ss * ss);
        for (int y = 0; y < rh; y++) {
            uint32_t *row = (uint32_t *)(void *)(dst + (size_t)y * stride);
            for (int x = 0; x < rw; x++) {
                unsigned sum[4] = {0, 0, 0, 0};
                for (int v = 0; v < ss; v++) {
                    const unsigned char *p = px + ((size_t)(y * ss + v) * gw + (size_t)x * ss) * 4;
                    for (int u = 0; u < ss; u++, p += 4) {
                        unsigned a = p[3];
                        sum[0] += p[0] * a;
                        sum[1] += p[1] * a;
                        sum[2] += p[2] * a;
                        sum[3] += a;
                    }
                }
                unsigned d = n * 255;
                uint32_t r = (sum[0] + d / 2) / d, g = (sum[1] + d / 2) / d, b = (sum[2] + d / 2) / d,
                         a = (sum[3] + n / 2) / n;
                row[x] = (a << 24) | (r << 16) | (g << 8) | b;
            }
        }
        cairo_surface_mark_dirty(out->img);
        out->x0 = rx0 / res;
        out->y0 = ry0 / res;
        out->res = res;
    }
    free(px);
    return st;
}

/* ---- drawing with Cairo ---- */

static void line3(cairo_t *cr, const scene *sc, const double a[3], const double b[3])
{
    double x0, y0, x1, y1;
    user_xy(sc, a, &x0, &y0);
    user_xy(sc, b, &x1, &y1);
    cairo_move_to(cr, x0, y0);
    cairo_line_to(cr, x1, y1);
}

/* The three planes behind the surface: light grid lines at the ticks, grey outlines */
static void draw_back(cairo_t *cr, const scene *sc)
{
    const double *h = sc->half;
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
    cairo_set_line_width(cr, 0.7 * sc->lw);
    cairo_set_source_rgb(cr, 0.86, 0.86, 0.86);
    for (int p = 0; p < 3; p++) {     /* the plane normal to axis p, at its back */
        for (int a = 0; a < 3; a++) { /* lines at the ticks of axis a, across the plane */
            if (a == p)
                continue;
            int o = 3 - p - a; /* the axis the lines run along */
            const axis_layout *L = &sc->ax[a];
            for (int i = 0; i < L->t.n; i++) {
                double t = (L->pos[i] - sc->lo[a]) / (sc->hi[a] - sc->lo[a]);
                double u[3], v[3];
                u[p] = v[p] = sc->back[p];
                u[a] = v[a] = h[a] * (2 * t - 1);
                u[o] = -h[o];
                v[o] = h[o];
                line3(cr, sc, u, v);
            }
        }
    }
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.62, 0.62, 0.62);
    cairo_set_line_width(cr, 0.8 * sc->lw);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    for (int p = 0; p < 3; p++) {
        int a = (p + 1) % 3, b = (p + 2) % 3;
        double c[4][3];
        for (int k = 0; k < 4; k++) {
            c[k][p] = sc->back[p];
            c[k][a] = (k == 1 || k == 2) ? h[a] : -h[a];
            c[k][b] = k >= 2 ? h[b] : -h[b];
        }
        double x, y;
        user_xy(sc, c[0], &x, &y);
        cairo_move_to(cr, x, y);
        for (int k = 1; k < 4; k++) {
            user_xy(sc, c[k], &x, &y);
            cairo_line_to(cr, x, y);
        }
        cairo_close_path(cr);
    }
    cairo_stroke(cr);
}

static void draw_axes(cairo_t *cr, const scene *sc)
{
    const double ink = 0.12;
    cairo_set_source_rgb(cr, ink, ink, ink);
    cairo_set_line_width(cr, sc->lw);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_SQUARE);
    for (int a = 0; a < 3; a++) {
        const axis_layout *L = &sc->ax[a];
        if (L->hidden)
            continue;
        line3(cr, sc, L->p0, L->p1);
        for (int i = 0; i < L->t.n; i++) {
            double b[3];
            memcpy(b, L->p0, sizeof b);
            b[a] = sc->half[a] * (2 * (L->pos[i] - sc->lo[a]) / (sc->hi[a] - sc->lo[a]) - 1);
            double x, y;
            user_xy(sc, b, &x, &y);
            cairo_move_to(cr, x, y);
            cairo_line_to(cr, x + L->dx * sc->tick_len, y + L->dy * sc->tick_len);
        }
    }
    cairo_stroke(cr);
    for (int a = 0; a < 3; a++) {
        const axis_layout *L = &sc->ax[a];
        for (int i = 0; i < L->t.n; i++)
            if (L->shown[i])
                label_draw(cr, &L->lab[i], L->lx[i], L->ly[i], 0);
        if (L->has_name)
            label_draw(cr, &L->name, L->name_x, L->name_y, L->name_angle);
    }
}

static void draw_colourbar(cairo_t *cr, const scene *sc)
{
    const axis_layout *L = &sc->cb;
    /* a vector gradient with enough stops that no band shows */
    cairo_pattern_t *g = cairo_pattern_create_linear(0, sc->cb_y1, 0, sc->cb_y0);
    for (int k = 0; k <= 64; k++) {
        double rgb[3], t = k / 64.0;
        surface_colour(sc->cflat ? 0.5 : t, rgb);
        cairo_pattern_add_color_stop_rgb(g, t, rgb[0], rgb[1], rgb[2]);
    }
    cairo_rectangle(cr, sc->cb_x0, sc->cb_y0, sc->cb_x1 - sc->cb_x0, sc->cb_y1 - sc->cb_y0);
    cairo_set_source(cr, g);
    cairo_fill_preserve(cr);
    cairo_pattern_destroy(g);
    const double ink = 0.12;
    cairo_set_source_rgb(cr, ink, ink, ink);
    cairo_set_line_width(cr, 0.8 * sc->lw);
    cairo_stroke(cr);
    cairo_set_line_width(cr, sc->lw);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
    for (int i = 0; i < L->t.n; i++) {
        if (!L->shown[i])
            continue;
        cairo_move_to(cr, sc->cb_x1, L->ly[i]);
        cairo_line_to(cr, sc->cb_x1 + sc->tick_len, L->ly[i]);
    }
    cairo_stroke(cr);
    for (int i = 0; i < L->t.n; i++)
        if (L->shown[i])
            label_draw(cr, &L->lab[i], L->lx[i], L->ly[i], 0);
    if (sc->has_cb_name)
        label_draw(cr, &sc->cb_name, sc->cb_name_x, sc->cb_name_y, -M_PI / 2);
}

static void draw_scene(cairo_t *cr, const scene *sc, const raster *r)
{
    cairo_save(cr);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_rectangle(cr, 0, 0, sc->W, sc->H);
    cairo_fill(cr);
    draw_back(cr, sc);
    cairo_save(cr);
    cairo_translate(cr, r->x0, r->y0);
    cairo_scale(cr, 1.0 / r->res, 1.0 / r->res);
    cairo_set_source_surface(cr, r->img, 0, 0);
    cairo_paint(cr);
    cairo_restore(cr);
    draw_axes(cr, sc);
    draw_colourbar(cr, sc);
    if (sc->has_title) {
        cairo_set_source_rgb(cr, 0.05, 0.05, 0.05);
        label_draw(cr, &sc->title, sc->W / 2, sc->title_y, 0);
    }
    cairo_restore(cr);
}

/* Layout needs font metrics, which need a cairo_t; a scratch one does for the image sizes */
static td_status scene_prepare(scene *sc, const td_surface *s, int width, int height, cairo_t *measure,
                               td_error *err)
{
    td_status st = scene_init(sc, s, width, height, err);
    if (st != TD_OK)
        return st;
    scene_layout(measure, sc);
    return TD_OK;
}

static td_status cairo_check(cairo_t *cr, const char *what, td_error *err)
{
    cairo_status_t cs = cairo_status(cr);
    if (cs != CAIRO_STATUS_SUCCESS)
        return td_fail(err, cs == CAIRO_STATUS_NO_MEMORY ? TD_ERR_NOMEM : TD_ERR_IO, "surface: drawing %s: %s", what,
                       cairo_status_to_string(cs));
    return TD_OK;
}

td_status td_surface_render(const td_surface *s, int width, int height, cairo_surface_t **out, td_error *err)
{
    if (!out)
        return td_fail(err, TD_ERR_INVALID, "td_surface_render: no place for the image (out is NULL)");
    *out = NULL;
    scene *sc = malloc(sizeof *sc);
    if (!sc)
        return td_fail(err, TD_ERR_NOMEM, "surface: out of memory");
    cairo_surface_t *img = NULL;
    cairo_t *cr = NULL;
    td_status st = scene_init(sc, s, width, height, err);
    if (st == TD_OK) {
        img = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
        cr = cairo_create(img);
        st = cairo_check(cr, "the image", err);
    }
    raster r = {NULL, 0, 0, 1};
    if (st == TD_OK) {
        scene_layout(cr, sc);
        st = raster_render(sc, 1.0, &r, err);
    }
    if (st == TD_OK) {
        draw_scene(cr, sc, &r);
        st = cairo_check(cr, "the image", err);
    }
    if (r.img)
        cairo_surface_destroy(r.img);
    if (cr)
        cairo_destroy(cr);
    free(sc);
    if (st != TD_OK) {
        if (img)
            cairo_surface_destroy(img);
        return st;
    }
    cairo_surface_flush(img);
    *out = img;
    return TD_OK;
}

td_status td_surface_project(const td_surface *s, int width, int height, double x, double y, double z, double *px,
                             double *py, td_error *err)
{
    scene *sc = malloc(sizeof *sc);
    if (!sc)
        return td_fail(err, TD_ERR_NOMEM, "surface: out of memory");
    cairo_surface_t *img = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 1, 1);
    cairo_t *cr = cairo_create(img);
    td_status st = cairo_check(cr, "a scratch image", err);
    if (st == TD_OK)
        st = scene_prepare(sc, s, width, height, cr, err);
    if (st == TD_OK) {
        double b[3];
        to_box(sc, x, y, z, b);
        user_xy(sc, b, px, py);
    }
    cairo_destroy(cr);
    cairo_surface_destroy(img);
    free(sc);
    return st;
}

/* ---- files ---- */

static cairo_status_t write_stream(void *closure, const unsigned char *data, unsigned int length)
{
    return fwrite(data, 1, length, closure) == length ? CAIRO_STATUS_SUCCESS : CAIRO_STATUS_WRITE_ERROR;
}

static td_status format_from_path(const char *path, td_format *out, td_error *err)
{
    const char *slash = strrchr(path, '/'), *dot = strrchr(path, '.');
    if (dot && (!slash || dot > slash) && td_format_parse(dot + 1, out, NULL) == TD_OK)
        return TD_OK;
    return td_fail(err, TD_ERR_INVALID, "cannot tell the figure format of '%s' from its name: it must end in .png, "
                   ".svg or .pdf (any case)", path);
}

/* path with its extension replaced by .csv (or .csv appended) */
static char *csv_path(const char *path)
{
    const char *slash = strrchr(path, '/'), *dot = strrchr(path, '.');
    size_t stem = dot && (!slash || dot > slash) && dot[1] ? (size_t)(dot - path) : strlen(path);
    char *p = malloc(stem + 5);
    if (p) {
        memcpy(p, path, stem); /* NOLINT(bugprone-not-null-terminated-result): the next copy ends it */
        memcpy(p + stem, ".csv", 5);
    }
    return p;
}

/* A CSV header field: the label as td_plot names its columns ("x (\\mu m)" -> "x_um") */
static void csv_name(FILE *f, const char *markup, const char *fallback)
{
    char buf[128];
    td_text_plain(markup, buf, sizeof buf);
    fputs(buf[0] ? buf : fallback, f);
}

/* The shortest decimal that reads back as the same double */
static void csv_number(FILE *f, double v)
{
    if (!isfinite(v))
        return; /* an empty field */
    char buf[40];
    snprintf(buf, sizeof buf, "%.15g", v);
    if (strtod(buf, NULL) != v)
        snprintf(buf, sizeof buf, "%.17g", v);
    fputs(buf, f);
}

static td_status write_csv(const td_surface *s, const char *path, td_error *err)
{
    td_atomic_file af;
    td_status st = td_atomic_open(&af, path, err);
    if (st != TD_OK)
        return st;
    csv_name(af.f, s->xlabel, "x");
    fputc(',', af.f);
    csv_name(af.f, s->ylabel, "y");
    fputc(',', af.f);
    csv_name(af.f, s->zlabel, "z");
    fputc('\n', af.f);
    for (int j = 0; j < s->ny; j++)
        for (int i = 0; i < s->nx; i++) {
            csv_number(af.f, s->x[i]);
            fputc(',', af.f);
            csv_number(af.f, s->y[j]);
            fputc(',', af.f);
            csv_number(af.f, s->z[(size_t)j * s->nx + i]);
            fputc('\n', af.f);
        }
    return td_atomic_commit(&af, err);
}

static td_status save_vector(const td_surface *s, td_format fmt, int width, int height, FILE *f, td_error *err)
{
    cairo_surface_t *surf = fmt == TD_FORMAT_SVG ? cairo_svg_surface_create_for_stream(write_stream, f, width, height)
                                                 : cairo_pdf_surface_create_for_stream(write_stream, f, width, height);
    cairo_t *cr = cairo_create(surf);
    scene *sc = malloc(sizeof *sc);
    raster r = {NULL, 0, 0, 1};
    td_status st = sc ? cairo_check(cr, "the page", err) : td_fail(err, TD_ERR_NOMEM, "surface: out of memory");
    if (st == TD_OK)
        st = scene_prepare(sc, s, width, height, cr, err);
    /* the raster at up to twice the page's resolution (a 480 x 360 pt page: 960 x 720 pixels, about 300 dpi
     * at print size), but not beyond 3 megapixels: a big page is scaled down when printed, so more pixels would
     * only grow the file and the memory */
    if (st == TD_OK)
        st = raster_render(sc, fmax(1.0, fmin(2.0, sqrt(3e6 / ((double)width * height)))), &r, err);
    if (st == TD_OK) {
        draw_scene(cr, sc, &r);
        st = cairo_check(cr, "the page", err);
    }
    cairo_destroy(cr);
    cairo_surface_finish(surf);
    if (st == TD_OK && cairo_surface_status(surf) != CAIRO_STATUS_SUCCESS)
        st = td_fail(err, TD_ERR_IO, "surface: writing the %s: %s", fmt == TD_FORMAT_SVG ? "SVG" : "PDF",
                     cairo_status_to_string(cairo_surface_status(surf)));
    cairo_surface_destroy(surf);
    if (r.img)
        cairo_surface_destroy(r.img);
    free(sc);
    return st;
}

td_status td_surface_save(const td_surface *s, const char *path, td_format fmt, int width, int height, bool csv,
                          td_error *err)
{
    if (!path || !*path)
        return td_fail(err, TD_ERR_INVALID, "surface: no file name given");
    td_status st = TD_OK;
    if (fmt == TD_FORMAT_AUTO)
        st = format_from_path(path, &fmt, err);
    else if (fmt != TD_FORMAT_PNG && fmt != TD_FORMAT_SVG && fmt != TD_FORMAT_PDF)
        st = td_fail(err, TD_ERR_INVALID, "surface: unknown format %d for '%s'; valid: png, svg, pdf", (int)fmt,
                     path);
    if (st != TD_OK)
        return st;
    /* check the data before any file is opened: bad data leaves nothing behind */
    scene *probe = malloc(sizeof *probe);
    if (!probe)
        return td_fail(err, TD_ERR_NOMEM, "surface: out of memory");
    st = scene_init(probe, s, width, height, err);
    free(probe);
    if (st != TD_OK)
        return st;

    cairo_surface_t *img = NULL;
    if (fmt == TD_FORMAT_PNG) {
        st = td_surface_render(s, width, height, &img, err);
        if (st != TD_OK)
            return st;
    }
    td_atomic_file af;
    st = td_atomic_open(&af, path, err);
    if (st != TD_OK) {
        if (img)
            cairo_surface_destroy(img);
        return st;
    }
    if (fmt == TD_FORMAT_PNG) {
        cairo_status_t cs = cairo_surface_write_to_png_stream(img, write_stream, af.f);
        cairo_surface_destroy(img);
        if (cs != CAIRO_STATUS_SUCCESS)
            st = td_fail(err, TD_ERR_IO, "cannot write '%s': %s", path, cairo_status_to_string(cs));
    } else {
        st = save_vector(s, fmt, width, height, af.f, err);
    }
    if (st != TD_OK) {
        td_atomic_abort(&af);
        return st;
    }
    st = td_atomic_commit(&af, err);
    if (st != TD_OK || !csv)
        return st;
    char *cp = csv_path(path);
    if (!cp)
        return td_fail(err, TD_ERR_NOMEM, "surface: out of memory");
    st = write_csv(s, cp, err);
    free(cp);
    return st;
}
