/* The scene of a 3-D surface: the data checked, the axis and colour
 * limits, the view (MATLAB's view(az, el)) as a model-view rotation
 * computed here in C, and the layout of everything drawn around the box
 * -- tick labels, axis labels, colour bar, title -- at the largest box
 * scale that fits. */
#include "td_surface_internal.h"

#include <math.h>
#include <string.h>

enum { MIN_SIDE = 32, MAX_SIDE = 8192 };

/* ---- colours, ticks and text: td_plot's, so that 2-D and 3-D figures match ---- */

/* The surface takes the colour map without its darkest and lightest ends:
 * near-black faces would lose their shading, near-white summits would melt
 * into the page. The colour bar shows the same part of the map. */
void surface_colour(double t, double rgb[3])
{
    if (isnan(t)) {
        td_colormap(NAN, rgb); /* grey: log_color cells with z <= 0 */
        return;
    }
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    td_colormap(0.08 + 0.84 * t, rgb);
}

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
        /* the labels' digits follow the coarser step (0.5 -> one decimal, 2 -> none) */
        int d = -(int)floor(log10(step) + 1e-9);
        if (!t->exponent)
            t->decimals = d > 0 ? d : 0;
    }
}

/* ---- the scene: data, view and layout ---- */

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Box coordinates of a data point */
void surface_to_box(const scene *sc, double x, double y, double z, double b[3])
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

void surface_user_xy(const scene *sc, const double b[3], double *px, double *py)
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
td_status surface_scene_init(scene *sc, const td_surface *s, double width, double height, td_error *err)
{
    memset(sc, 0, sizeof *sc);
    if (!s)
        return td_fail(err, TD_ERR_INVALID, "surface: no surface given (NULL)");
    if (!(width >= MIN_SIDE && height >= MIN_SIDE && width <= MAX_SIDE && height <= MAX_SIDE))
        return td_fail(err, TD_ERR_INVALID, "surface: image of %g x %g: width and height must be %d to %d", width,
                       height, MIN_SIDE, MAX_SIDE);
    if (s->nx < 2 || s->ny < 2)
        return td_fail(err, TD_ERR_INVALID, "surface: grid of nx = %d by ny = %d points; a surface needs nx >= 2 and "
                       "ny >= 2", s->nx, s->ny);
    if ((double)s->nx * s->ny > 1e8)
        return td_fail(err, TD_ERR_INVALID, "surface: grid of %d x %d points is too large (at most 1e8 points)", s->nx,
                       s->ny);
    td_status st = TD_OK;
    if (s->xg) {
        for (int j = 0; j < s->ny && st == TD_OK; j++)
            for (int i = 0; i < s->nx && st == TD_OK; i++) {
                double v = s->xg[(size_t)j * s->nx + i];
                if (!isfinite(v) || (i > 0 && !(v > s->xg[(size_t)j * s->nx + i - 1])))
                    st = td_fail(err, TD_ERR_INVALID, "surface: x of row %d must be finite and strictly ascending, "
                                 "but x[%d] = %g (its left neighbour %g)", j, i, v,
                                 i > 0 ? s->xg[(size_t)j * s->nx + i - 1] : NAN);
            }
    } else {
        st = check_grid(s->x, s->nx, 'x', err);
    }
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
    sc->lo[0] = INFINITY;
    sc->hi[0] = -INFINITY;
    for (int j = 0; j < (s->xg ? s->ny : 1); j++) {
        sc->lo[0] = fmin(sc->lo[0], surface_x(s, 0, j));
        sc->hi[0] = fmax(sc->hi[0], surface_x(s, s->nx - 1, j));
    }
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
        /* a label longer than the area it stands in could not fit at any scale: it is made smaller */
        double shrink = fmin(1.0, fmin(0.9 * sc->aw / (2 * hw), 0.9 * sc->ah / (2 * hh)));
        if (shrink < 1) {
            label_make(cr, name, sc->fs_label * shrink, &L->name);
            label_half(&L->name, ang, &hw, &hh);
        }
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
void surface_scene_layout(cairo_t *cr, scene *sc)
{
    double base = fmin(sc->W, sc->H * 4.0 / 3.0);
    sc->fs_label = sc->font > 0 ? sc->font : fmax(7.0, 0.028 * base);
    /* on a page the tick labels stay at 8 pt, the smallest a journal takes */
    sc->fs_tick = sc->font > 0 ? fmax(8.0, 0.86 * sc->font) : 0.86 * sc->fs_label;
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
    sc->aw = aw;
    sc->ah = ah;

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
