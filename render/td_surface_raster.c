/* The lit surface rasterised offscreen with fixed-function OpenGL
 * (td_glctx): the grid as a mesh in box units with normals and colours,
 * lights, a wire over the fill, supersampled and box-filtered into a
 * premultiplied Cairo image with a transparent background. */
#include "td_surface_internal.h"

#include <GL/gl.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "td_gl.h"
#include "td_glctx.h"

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
    /* box x of every point (the grid may be curved in x), box y of every row */
    double *bx = malloc(n * sizeof *bx), *by = malloc((size_t)ny * sizeof *by);
    if (!bx || !by) {
        free(bx);
        free(by);
        return td_fail(err, TD_ERR_NOMEM, "surface: out of memory for a %d x %d mesh", nx, ny);
    }
    double b[3];
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            surface_to_box(sc, surface_x(s, i, j), sc->lo[1], sc->lo[2], b);
            bx[(size_t)j * nx + i] = b[0];
        }
    for (int j = 0; j < ny; j++) {
        surface_to_box(sc, sc->lo[0], s->y[j], sc->lo[2], b);
        by[j] = b[1];
    }
#define BX(i, j) bx[(size_t)(j) * nx + (i)]
#define BZ(i, j) (sc->half[2] * (2.0 * (s->z[(size_t)(j) * nx + (i)] - sc->lo[2]) / (sc->hi[2] - sc->lo[2]) - 1.0))
#define OK(i, j) isfinite(s->z[(size_t)(j) * nx + (i)])
    for (int j = 0; j < ny; j++) {
        for (int i = 0; i < nx; i++) {
            size_t k = (size_t)j * nx + i;
            double z = s->z[k];
            (*pos)[3 * k] = (float)BX(i, j);
            (*pos)[3 * k + 1] = (float)by[j];
            (*pos)[3 * k + 2] = isfinite(z) ? (float)BZ(i, j) : 0.0f;
            /* the normal is the cross product of the tangents along i and
             * along j (central differences, one-sided next to NaN); along j
             * x may change too, on a grid curved in x */
            double ti[3] = {1, 0, 0}, tj[3] = {0, 1, 0};
            if (isfinite(z)) {
                int il = i > 0 && OK(i - 1, j) ? i - 1 : i, ir = i < nx - 1 && OK(i + 1, j) ? i + 1 : i;
                if (ir != il) {
                    ti[0] = BX(ir, j) - BX(il, j);
                    ti[2] = BZ(ir, j) - BZ(il, j);
                }
                int jl = j > 0 && OK(i, j - 1) ? j - 1 : j, jr = j < ny - 1 && OK(i, j + 1) ? j + 1 : j;
                if (jr != jl) {
                    tj[0] = BX(i, jr) - BX(i, jl);
                    tj[1] = by[jr] - by[jl];
                    tj[2] = BZ(i, jr) - BZ(i, jl);
                }
            }
            double nv[3] = {ti[1] * tj[2] - ti[2] * tj[1], ti[2] * tj[0] - ti[0] * tj[2], ti[0] * tj[1] - ti[1] * tj[0]};
            double len = sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]);
            if (!(len > 0)) {
                nv[0] = nv[1] = 0;
                nv[2] = len = 1;
            }
            for (int c = 0; c < 3; c++)
                (*nrm)[3 * k + c] = (float)(nv[c] / len);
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
#undef BX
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
td_status surface_raster_render(const scene *sc, double res, raster *out, td_error *err)
{
    out->img = NULL;
    double ext[4] = {INFINITY, INFINITY, -INFINITY, -INFINITY};
    for (int i = 0; i < 8; i++) {
        double c[3] = {i & 1 ? sc->half[0] : -sc->half[0], i & 2 ? sc->half[1] : -sc->half[1],
                       i & 4 ? sc->half[2] : -sc->half[2]};
        double x, y;
        surface_user_xy(sc, c, &x, &y);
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
    /* supersampling (OSMesa has no MSAA): about 450 samples per inch are
     * enough for edges and the wire not to stair-step at print size (3 x 3
     * at 150 dpi, 2 x 2 at 300 dpi, none at 600); and less where a big
     * image would not be affordable. res is in pixels per user unit, a
     * user unit being 1 pt on a page (1/72 in) */
    int ss = (int)fmin(3, fmax(1, ceil(450.0 / (72.0 * res) - 1e-9)));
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
        gl = td_glctx_acquire(gw, gh, err);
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
    td_glctx_release(gl);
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
