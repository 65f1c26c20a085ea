/* The offscreen GL context (clear colour, a flat triangle, the row order of
 * the read-back) and the 3-D surface: a paraboloid rendered and inspected
 * pixel by pixel (size, not blank, colour rising with height where the
 * projection says the points are, the title's ink), the three file formats
 * and the CSV, every kind of bad input (a clear error and no file), and the
 * awkward but valid inputs (constant z, NaN holes, log colour). */
#include <dirent.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include <GL/gl.h>

#include "td_gl.h"
#include "td_glctx.h"
#include "td_figures.h"
#include "td_surface.h"
#include "td_surface_internal.h"

/* ---- helpers ---- */

typedef struct {
    int nx, ny;
    double x[64], y[64], z[64 * 64];
    td_surface s;
} grid;

/* z = x^2 + y^2 on [-2, 2] x [-1.5, 1.5] */
static void paraboloid(grid *g, int nx, int ny)
{
    memset(g, 0, sizeof *g);
    g->nx = nx;
    g->ny = ny;
    for (int i = 0; i < nx; i++)
        g->x[i] = -2 + 4.0 * i / (nx - 1);
    for (int j = 0; j < ny; j++)
        g->y[j] = -1.5 + 3.0 * j / (ny - 1);
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++)
            g->z[j * nx + i] = g->x[i] * g->x[i] + g->y[j] * g->y[j];
    g->s = (td_surface){.nx = nx, .ny = ny, .x = g->x, .y = g->y, .z = g->z, .title = "Paraboloid z = x^2 + y^2",
                        .xlabel = "x (\\mu{}m)", .ylabel = "y (mm)", .zlabel = "z (\\mu{}m^2)"};
}

typedef struct {
    double r, g, b, a;
} px;

static px pixel(cairo_surface_t *img, int x, int y)
{
    cairo_surface_flush(img);
    const unsigned char *d = cairo_image_surface_get_data(img);
    int stride = cairo_image_surface_get_stride(img);
    uint32_t v;
    memcpy(&v, d + (size_t)y * stride + (size_t)x * 4, 4);
    /* the image is opaque, so premultiplied equals straight */
    return (px){((v >> 16) & 255) / 255.0, ((v >> 8) & 255) / 255.0, (v & 255) / 255.0, (v >> 24) / 255.0};
}

static double luma(px p)
{
    return 0.30 * p.r + 0.59 * p.g + 0.11 * p.b;
}

/* Mean luminance of the 5 x 5 patch around (x, y): one pixel could sit on a wire line */
static double patch_luma(cairo_surface_t *img, double x, double y)
{
    int cx = (int)floor(x), cy = (int)floor(y), n = 0;
    double sum = 0;
    for (int v = -2; v <= 2; v++)
        for (int u = -2; u <= 2; u++) {
            int X = cx + u, Y = cy + v;
            if (X < 0 || Y < 0 || X >= cairo_image_surface_get_width(img) || Y >= cairo_image_surface_get_height(img))
                continue;
            sum += luma(pixel(img, X, Y));
            n++;
        }
    return n ? sum / n : NAN;
}

static bool is_white(px p)
{
    return p.r > 0.99 && p.g > 0.99 && p.b > 0.99;
}

static cairo_surface_t *render_ok(const td_surface *s, int w, int h)
{
    td_error err = {0};
    cairo_surface_t *img = NULL;
    td_status st = td_surface_render(s, w, h, &img, &err);
    if (st != TD_OK)
        fail_msg("td_surface_render: %s", err.msg);
    assert_non_null(img);
    return img;
}

static void project_ok(const td_surface *s, int w, int h, double x, double y, double z, double *px_, double *py_)
{
    td_error err = {0};
    if (td_surface_project(s, w, h, x, y, z, px_, py_, &err) != TD_OK)
        fail_msg("td_surface_project: %s", err.msg);
}

static int count_dark(cairo_surface_t *img, int y0, int y1, double below)
{
    int n = 0, w = cairo_image_surface_get_width(img);
    for (int y = y0; y < y1; y++)
        for (int x = 0; x < w; x++)
            if (luma(pixel(img, x, y)) < below)
                n++;
    return n;
}

static char tmpdir_path[256];

static void make_tmpdir(void)
{
    const char *base = getenv("TMPDIR");
    snprintf(tmpdir_path, sizeof tmpdir_path, "%s/td_surface_XXXXXX", base && *base ? base : "/tmp");
    assert_non_null(mkdtemp(tmpdir_path));
}

static int count_entries(const char *dir)
{
    DIR *d = opendir(dir);
    assert_non_null(d);
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL)
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0)
            n++;
    closedir(d);
    return n;
}

static void remove_tmpdir(void)
{
    DIR *d = opendir(tmpdir_path);
    if (!d)
        return;
    struct dirent *e;
    char p[512];
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        snprintf(p, sizeof p, "%s/%s", tmpdir_path, e->d_name);
        unlink(p);
    }
    closedir(d);
    rmdir(tmpdir_path);
}

static char *read_all(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)n + 1);
    assert_non_null(b);
    assert_int_equal(fread(b, 1, (size_t)n, f), (size_t)n);
    b[n] = '\0';
    fclose(f);
    if (len)
        *len = (size_t)n;
    return b;
}

/* ---- the context ---- */

static void test_glctx_colours_and_flip(void **state)
{
    (void)state;
    enum { W = 64, H = 48 };
    td_error err = {0};
    assert_string_equal(td_glctx_backend(), "osmesa");
    td_glctx *c = td_glctx_create(W, H, &err);
    if (!c)
        fail_msg("td_glctx_create: %s", err.msg);
    unsigned char *rgba = malloc(W * H * 4);
    assert_non_null(rgba);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glDisable(GL_LIGHTING);
    glDisable(GL_DEPTH_TEST);

    /* blue clear; a green triangle whose right edge is x = 0 and which covers all of x < 0 */
    glClearColor(0, 0, 1, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glColor3f(0, 1, 0);
    glBegin(GL_TRIANGLES);
    glVertex2f(0, -3);
    glVertex2f(0, 3);
    glVertex2f(-3, 0);
    glEnd();
    assert_int_equal(td_glctx_read(c, rgba, &err), TD_OK);
    for (int y = 0; y < H; y++) {
        const unsigned char *l = rgba + ((size_t)y * W + 10) * 4, *edge = rgba + ((size_t)y * W + W / 2 - 1) * 4;
        const unsigned char *r = rgba + ((size_t)y * W + W / 2) * 4, *far = rgba + ((size_t)y * W + W - 5) * 4;
        assert_true(l[0] == 0 && l[1] == 255 && l[2] == 0 && l[3] == 255);
        assert_true(edge[0] == 0 && edge[1] == 255 && edge[2] == 0);
        assert_true(r[0] == 0 && r[1] == 0 && r[2] == 255 && r[3] == 255);
        assert_true(far[0] == 0 && far[1] == 0 && far[2] == 255);
    }

    /* a red triangle over the top half of the viewport (y > 0): the top rows of the read-back */
    glClear(GL_COLOR_BUFFER_BIT);
    glColor3f(1, 0, 0);
    glBegin(GL_TRIANGLES);
    glVertex2f(-3, 0);
    glVertex2f(3, 0);
    glVertex2f(0, 3);
    glEnd();
    assert_int_equal(td_glctx_read(c, rgba, &err), TD_OK);
    for (int x = 0; x < W; x += 7) {
        const unsigned char *top = rgba + (size_t)x * 4, *last_top = rgba + ((size_t)(H / 2 - 1) * W + x) * 4;
        const unsigned char *first_bottom = rgba + ((size_t)(H / 2) * W + x) * 4;
        const unsigned char *bottom = rgba + ((size_t)(H - 1) * W + x) * 4;
        assert_true(top[0] == 255 && top[1] == 0 && top[2] == 0);
        assert_true(last_top[0] == 255 && last_top[2] == 0);
        assert_true(first_bottom[0] == 0 && first_bottom[2] == 255);
        assert_true(bottom[0] == 0 && bottom[1] == 0 && bottom[2] == 255);
    }
    free(rgba);
    td_glctx_free(c);

    /* a second context after the first is gone works the same */
    c = td_glctx_create(8, 8, &err);
    assert_non_null(c);
    unsigned char small[8 * 8 * 4];
    glClearColor(1, 1, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    assert_int_equal(td_glctx_read(c, small, &err), TD_OK);
    assert_true(small[0] == 255 && small[1] == 255 && small[2] == 0);
    td_glctx_free(c);
}

static void test_glctx_bad_size(void **state)
{
    (void)state;
    td_error err = {0};
    assert_null(td_glctx_create(0, 10, &err));
    assert_int_equal(err.code, TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "0 x 10"));
    assert_null(td_glctx_create(10, 100000, &err));
    assert_int_equal(err.code, TD_ERR_INVALID);
    td_glctx_free(NULL);
}

/* Kept contexts: a released one comes back, at a smaller size inside its
 * larger buffer (the read-back is just the render's rectangle, top row
 * first), and grown for a larger one */
static void check_halves(td_glctx *c, int w, int h)
{
    td_error err = {0};
    unsigned char *rgba = malloc((size_t)w * h * 4);
    assert_non_null(rgba);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glDisable(GL_LIGHTING);
    glDisable(GL_DEPTH_TEST);
    glClearColor(0, 0, 1, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    /* red over the top half of the viewport */
    glColor3f(1, 0, 0);
    glBegin(GL_TRIANGLES);
    glVertex2f(-3, 0);
    glVertex2f(3, 0);
    glVertex2f(0, 3);
    glEnd();
    assert_int_equal(td_glctx_read(c, rgba, &err), TD_OK);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            const unsigned char *p = rgba + ((size_t)y * w + x) * 4;
            if (y < h / 2)
                assert_true(p[0] == 255 && p[1] == 0 && p[2] == 0);
            else
                assert_true(p[0] == 0 && p[1] == 0 && p[2] == 255);
        }
    free(rgba);
}

static void test_glctx_kept(void **state)
{
    (void)state;
    td_error err = {0};
    td_glctx *a = td_glctx_acquire(64, 48, &err);
    if (!a)
        fail_msg("td_glctx_acquire: %s", err.msg);
    check_halves(a, 64, 48);
    td_glctx_release(a);
    td_glctx *b = td_glctx_acquire(30, 20, &err);
    assert_ptr_equal(b, a); /* the kept one */
    check_halves(b, 30, 20);
    /* a second one while the first is in use is another context */
    td_glctx *c2 = td_glctx_acquire(16, 16, &err);
    assert_non_null(c2);
    assert_ptr_not_equal(c2, b);
    td_glctx_release(c2);
    td_glctx_release(b);
    /* larger than the kept buffers: grown, and still read right */
    td_glctx *big = td_glctx_acquire(300, 270, &err);
    assert_non_null(big);
    check_halves(big, 300, 270);
    td_glctx_release(big);
    td_glctx_release(NULL);
    td_glctx_drain();
    /* after the drain a new one is made */
    td_glctx *d = td_glctx_acquire(8, 8, &err);
    assert_non_null(d);
    check_halves(d, 8, 8);
    td_glctx_free(d);
    assert_null(td_glctx_acquire(0, 8, &err));
    assert_int_equal(err.code, TD_ERR_INVALID);
}

/* ---- the surface ---- */

static void test_paraboloid_image(void **state)
{
    (void)state;
    static grid g;
    paraboloid(&g, 41, 31);
    enum { W = 480, H = 360 };
    cairo_surface_t *img = render_ok(&g.s, W, H);
    assert_int_equal(cairo_image_surface_get_format(img), CAIRO_FORMAT_ARGB32);
    assert_int_equal(cairo_image_surface_get_width(img), W);
    assert_int_equal(cairo_image_surface_get_height(img), H);

    /* not blank: a lot of ink and a lot of distinct colours (shading, colour map, anti-aliasing) */
    int nonwhite = 0, ndistinct = 0;
    static unsigned char seen[1 << 18]; /* 6 bits per channel */
    memset(seen, 0, sizeof seen);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            px p = pixel(img, x, y);
            assert_true(p.a > 0.999); /* opaque: a white page, not a transparent one */
            if (!is_white(p))
                nonwhite++;
            unsigned k = ((unsigned)(p.r * 63.99) << 12) | ((unsigned)(p.g * 63.99) << 6) | (unsigned)(p.b * 63.99);
            if (!seen[k]) {
                seen[k] = 1;
                ndistinct++;
            }
        }
    assert_true(nonwhite > W * H / 4);
    assert_true(ndistinct > 800);

    /* the corners of the page are background */
    assert_true(is_white(pixel(img, 0, 0)));
    assert_true(is_white(pixel(img, W - 1, H - 1)));

    /* up the visible back slope of the bowl (toward the corner x = 2, y = 1.5, the maximum) the
     * colour map's luminance rises with z */
    double prev = -1;
    for (int k = 0; k < 4; k++) {
        double t = 0.55 + 0.15 * k, x = 2 * t, y = 1.5 * t, X, Y;
        project_ok(&g.s, W, H, x, y, x * x + y * y, &X, &Y);
        assert_true(X > 0 && X < W && Y > 0 && Y < H);
        double l = patch_luma(img, X, Y);
        print_message("back slope t = %.2f: z = %.2f at (%.0f, %.0f), luminance %.3f\n", t, x * x + y * y, X, Y, l);
        assert_true(l > prev + 0.03);
        prev = l;
    }
    cairo_surface_destroy(img);

    /* seen from high above, the bottom of the bowl is visible: darker than the rims (the map rises with z) */
    g.s.elevation_deg = 70;
    img = render_ok(&g.s, W, H);
    double X, Y;
    project_ok(&g.s, W, H, 0, 0, 0, &X, &Y);
    double bottom = patch_luma(img, X, Y);
    const double cx[4] = {-1.9, 1.9, -1.9, 1.9}, cy[4] = {-1.4, -1.4, 1.4, 1.4};
    for (int k = 0; k < 4; k++) {
        project_ok(&g.s, W, H, cx[k], cy[k], cx[k] * cx[k] + cy[k] * cy[k], &X, &Y);
        double l = patch_luma(img, X, Y);
        print_message("rim (%.1f, %.1f): luminance %.3f (bottom %.3f)\n", cx[k], cy[k], l, bottom);
        assert_true(l > bottom + 0.25);
    }
    cairo_surface_destroy(img);

    /* the title is ink in the top band, above everything else: none there without it */
    g.s.elevation_deg = 0;
    img = render_ok(&g.s, W, H);
    int with_title = count_dark(img, 0, 22, 0.5);
    cairo_surface_destroy(img);
    g.s.title = NULL;
    img = render_ok(&g.s, W, H);
    int without = count_dark(img, 0, 22, 0.5);
    cairo_surface_destroy(img);
    print_message("dark pixels in the top band: %d with the title, %d without\n", with_title, without);
    assert_true(with_title > 150);
    assert_true(without < with_title / 10);
}

/* The PDF's page box: Cairo writes "/MediaBox [ 0 0 W H ]" in clear text */
static bool pdf_media_box(const char *pdf, size_t len, double *w, double *h)
{
    const char *key = "/MediaBox";
    for (size_t i = 0; i + strlen(key) < len; i++)
        if (memcmp(pdf + i, key, strlen(key)) == 0) {
            double x0, y0;
            return sscanf(pdf + i + strlen(key), " [ %lf %lf %lf %lf ]", &x0, &y0, w, h) == 4 && x0 == 0 && y0 == 0;
        }
    return false;
}

static uint32_t be32(const unsigned char *p)
{
    return ((uint32_t)p[0] << 24) | ((uint32_t)p[1] << 16) | ((uint32_t)p[2] << 8) | p[3];
}

/* The pHYs chunk's pixels per metre (x and y) and unit; false when the PNG has none before its image data */
static bool png_phys(const unsigned char *png, size_t len, uint32_t *ppm_x, uint32_t *ppm_y, int *unit)
{
    for (size_t at = 8; at + 12 <= len;) {
        uint32_t n = be32(png + at);
        if (memcmp(png + at + 4, "IDAT", 4) == 0 || at + 12 + n > len)
            return false;
        if (memcmp(png + at + 4, "pHYs", 4) == 0 && n == 9) {
            *ppm_x = be32(png + at + 8);
            *ppm_y = be32(png + at + 12);
            *unit = png[at + 16];
            return true;
        }
        at += 12 + n;
    }
    return false;
}

/* The comment lines at the top of a CSV, and its header row */
static int csv_comment_lines(const char *csv, const char **header)
{
    int n = 0;
    const char *line = csv;
    while (line[0] == '#') {
        n++;
        line = strchr(line, '\n') + 1;
    }
    *header = line;
    return n;
}

static void test_save_formats(void **state)
{
    (void)state;
    static grid g;
    paraboloid(&g, 41, 31);
    g.s.csv_comment = "tribodyn test, a paraboloid\nsecond line of the comment";
    make_tmpdir();
    td_error err = {0};
    char path[512], csv[512];
    const char *names[] = {"fig.png", "fig_v.SVG", "fig_p.pdf"};
    /* a single-column journal page, 84 mm wide, 63 mm high, at 300 dpi */
    const double W = 84 / 25.4 * 72, H = 63 / 25.4 * 72, dpi = 300;
    for (int k = 0; k < 3; k++) {
        snprintf(path, sizeof path, "%s/%s", tmpdir_path, names[k]);
        if (td_surface_save(&g.s, path, TD_FORMAT_AUTO, W, H, dpi, true, &err) != TD_OK)
            fail_msg("td_surface_save %s: %s", names[k], err.msg);
        size_t len = 0;
        char *b = read_all(path, &len);
        assert_non_null(b);
        assert_true(len > 1000);
        if (k == 0) {
            cairo_surface_t *png = cairo_image_surface_create_from_png(path);
            assert_int_equal(cairo_surface_status(png), CAIRO_STATUS_SUCCESS);
            /* 84 mm at 300 dpi: 84 / 25.4 * 300 = 992.1 -> 992 pixels; 63 mm: 744.1 -> 744 */
            assert_int_equal(cairo_image_surface_get_width(png), 992);
            assert_int_equal(cairo_image_surface_get_height(png), 744);
            assert_int_equal(cairo_image_surface_get_width(png), (int)lround(W * dpi / 72));
            cairo_surface_destroy(png);
            uint32_t ppx = 0, ppy = 0;
            int unit = -1;
            assert_true(png_phys((const unsigned char *)b, len, &ppx, &ppy, &unit));
            /* 300 dpi = 300 / 0.0254 = 11811.02 pixels per metre */
            assert_int_equal(ppx, 11811);
            assert_int_equal(ppy, 11811);
            assert_int_equal(unit, 1);
        } else if (k == 1) {
            assert_true(strncmp(b, "<?xml", 5) == 0 || strncmp(b, "<svg", 4) == 0);
            assert_non_null(strstr(b, "<image")); /* the rendered view, embedded */
            const char *wattr = strstr(b, "width=\""), *hattr = strstr(b, "height=\"");
            double sw = 0, sh = 0;
            assert_true(wattr && hattr && sscanf(wattr, "width=\"%lfpt\"", &sw) == 1 &&
                        sscanf(hattr, "height=\"%lfpt\"", &sh) == 1);
            assert_true(fabs(sw - W) < 0.01 && fabs(sh - H) < 0.01);
        } else {
            assert_true(strncmp(b, "%PDF-", 5) == 0);
            double mw = 0, mh = 0;
            assert_true(pdf_media_box(b, len, &mw, &mh));
            print_message("PDF MediaBox %g x %g pt (want %g x %g)\n", mw, mh, W, H);
            /* Cairo writes the box to a few decimals */
            assert_true(fabs(mw - W) < 0.01 && fabs(mh - H) < 0.01);
        }
        free(b);
        /* the CSV beside it: the comment block, the header and one row per grid point */
        snprintf(csv, sizeof csv, "%s/%.*s.csv", tmpdir_path, (int)(strrchr(names[k], '.') - names[k]), names[k]);
        b = read_all(csv, &len);
        assert_non_null(b);
        const char *header = NULL;
        int comments = csv_comment_lines(b, &header);
        assert_true(strncmp(b, "# tribodyn test, a paraboloid\n# second line of the comment\n", 58) == 0);
        assert_true(strncmp(header, "x_um,y_mm,z_um2\n", 16) == 0);
        /* a description line for every column, with the label's unit */
        assert_non_null(strstr(b, "\n# x_um: x (\xce\xbcm)\n"));
        assert_non_null(strstr(b, "\n# y_mm: y (mm)\n"));
        assert_non_null(strstr(b, "\n# z_um2: z (\xce\xbcm\xc2\xb2)\n") ? (void *)1 : strstr(b, "\n# z_um2: "));
        int lines = 0;
        for (const char *c = header; *c; c++)
            lines += *c == '\n';
        assert_int_equal(lines, 41 * 31 + 1);
        assert_true(comments >= 2 + 3);
        /* first row: x[0], y[0], z = 4 + 2.25 */
        assert_non_null(strstr(b, "\n-2,-1.5,6.25\n"));
        free(b);
    }
    /* six files, no temporaries left behind */
    assert_int_equal(count_entries(tmpdir_path), 6);

    /* an explicit format for a name without extension; csv false writes no CSV; 72 dpi: pixels = points */
    snprintf(path, sizeof path, "%s/plain", tmpdir_path);
    assert_int_equal(td_surface_save(&g.s, path, TD_FORMAT_PNG, 200, 150, 72, false, &err), TD_OK);
    cairo_surface_t *png = cairo_image_surface_create_from_png(path);
    assert_int_equal(cairo_surface_status(png), CAIRO_STATUS_SUCCESS);
    assert_int_equal(cairo_image_surface_get_width(png), 200);
    cairo_surface_destroy(png);
    assert_int_equal(count_entries(tmpdir_path), 7);
    remove_tmpdir();
}

static void expect_error(const td_surface *s, const char *path, td_format fmt, td_status code, const char *words)
{
    td_error err = {0};
    td_status st = td_surface_save(s, path, fmt, 320, 240, 72, true, &err);
    print_message("%s -> %s\n", path, err.msg);
    assert_int_equal(st, code);
    assert_int_equal(err.code, code);
    if (!strstr(err.msg, words))
        fail_msg("message '%s' does not say '%s'", err.msg, words);
}

static void test_bad_input(void **state)
{
    (void)state;
    static grid g;
    make_tmpdir();
    char path[512];
    snprintf(path, sizeof path, "%s/bad.png", tmpdir_path);

    paraboloid(&g, 41, 31);
    g.s.nx = 1;
    expect_error(&g.s, path, TD_FORMAT_AUTO, TD_ERR_INVALID, "nx = 1");
    paraboloid(&g, 41, 31);
    g.s.ny = 0;
    expect_error(&g.s, path, TD_FORMAT_AUTO, TD_ERR_INVALID, "ny = 0");

    paraboloid(&g, 41, 31);
    g.s.z = NULL;
    expect_error(&g.s, path, TD_FORMAT_AUTO, TD_ERR_INVALID, "no z values");
    g.s.z = g.z;
    g.s.x = NULL;
    expect_error(&g.s, path, TD_FORMAT_AUTO, TD_ERR_INVALID, "no x values");

    paraboloid(&g, 41, 31);
    for (int k = 0; k < 41 * 31; k++)
        g.z[k] = k % 2 ? NAN : INFINITY;
    expect_error(&g.s, path, TD_FORMAT_AUTO, TD_ERR_INVALID, "finite");

    paraboloid(&g, 41, 31);
    g.x[20] = g.x[19];
    expect_error(&g.s, path, TD_FORMAT_AUTO, TD_ERR_INVALID, "x must be strictly ascending");
    paraboloid(&g, 41, 31);
    g.y[3] = NAN;
    expect_error(&g.s, path, TD_FORMAT_AUTO, TD_ERR_INVALID, "y[3]");

    /* a grid curved in x: each row must ascend */
    static double xg[41 * 31];
    paraboloid(&g, 41, 31);
    for (int j = 0; j < 31; j++)
        for (int i = 0; i < 41; i++)
            xg[j * 41 + i] = (1 + 0.01 * j) * g.x[i];
    xg[7 * 41 + 5] = xg[7 * 41 + 4];
    g.s.xg = xg;
    expect_error(&g.s, path, TD_FORMAT_AUTO, TD_ERR_INVALID, "x of row 7");

    paraboloid(&g, 41, 31);
    for (int k = 0; k < 41 * 31; k++)
        g.z[k] = -g.z[k];
    g.s.log_color = true;
    expect_error(&g.s, path, TD_FORMAT_AUTO, TD_ERR_INVALID, "z > 0");

    paraboloid(&g, 41, 31);
    g.s.elevation_deg = 120;
    expect_error(&g.s, path, TD_FORMAT_AUTO, TD_ERR_INVALID, "elevation");

    paraboloid(&g, 41, 31);
    snprintf(path, sizeof path, "%s/bad.jpg", tmpdir_path);
    expect_error(&g.s, path, TD_FORMAT_AUTO, TD_ERR_INVALID, ".png, .svg or .pdf");
    snprintf(path, sizeof path, "%s/noextension", tmpdir_path);
    expect_error(&g.s, path, TD_FORMAT_AUTO, TD_ERR_INVALID, ".png, .svg or .pdf");

    /* render sizes */
    td_error err = {0};
    cairo_surface_t *img = (cairo_surface_t *)&err; /* must come back NULL */
    assert_int_equal(td_surface_render(&g.s, 10, 240, &img, &err), TD_ERR_INVALID);
    assert_null(img);
    assert_non_null(strstr(err.msg, "10 x 240"));
    assert_int_equal(td_surface_render(NULL, 320, 240, &img, &err), TD_ERR_INVALID);

    /* nothing of the above wrote a file */
    assert_int_equal(count_entries(tmpdir_path), 0);

    /* a directory that does not exist, and one that is a regular file (root may write anywhere
     * else, so permissions cannot be what makes it unwritable) */
    snprintf(path, sizeof path, "%s/no/such/dir/fig.png", tmpdir_path);
    expect_error(&g.s, path, TD_FORMAT_AUTO, TD_ERR_IO, "cannot write");
    char file[512];
    snprintf(file, sizeof file, "%s/a_file", tmpdir_path);
    FILE *f = fopen(file, "w");
    assert_non_null(f);
    fclose(f);
    snprintf(path, sizeof path, "%s/a_file/fig.svg", tmpdir_path);
    expect_error(&g.s, path, TD_FORMAT_AUTO, TD_ERR_IO, "cannot write");
    assert_int_equal(count_entries(tmpdir_path), 1);
    remove_tmpdir();
}

static void test_awkward_but_valid(void **state)
{
    (void)state;
    static grid g;
    enum { W = 320, H = 240 };

    /* constant z: a flat surface, one colour, a colour bar around the value */
    paraboloid(&g, 21, 11);
    for (int k = 0; k < 21 * 11; k++)
        g.z[k] = 3.0;
    cairo_surface_t *img = render_ok(&g.s, W, H);
    double X, Y;
    project_ok(&g.s, W, H, 0, 0, 3.0, &X, &Y);
    px centre = pixel(img, (int)X, (int)Y);
    assert_false(is_white(centre));
    cairo_surface_destroy(img);
    for (int k = 0; k < 21 * 11; k++)
        g.z[k] = 0.0;
    cairo_surface_destroy(render_ok(&g.s, W, H));

    /* NaN cells: a hole in the middle of the bowl shows what is behind it (the light floor) */
    paraboloid(&g, 41, 31);
    for (int j = 0; j < 31; j++)
        for (int i = 0; i < 41; i++)
            if (fabs(g.x[i]) < 0.6 && fabs(g.y[j]) < 0.5)
                g.z[j * 41 + i] = NAN;
    g.s.elevation_deg = 70;
    img = render_ok(&g.s, W, H);
    project_ok(&g.s, W, H, 0, 0, 0, &X, &Y);
    double hole = patch_luma(img, X, Y);
    project_ok(&g.s, W, H, 1.0, 0.9, 1.81, &X, &Y);
    double surface = patch_luma(img, X, Y);
    print_message("NaN hole: luminance %.3f, surface next to it %.3f\n", hole, surface);
    assert_true(hole > 0.8);
    assert_true(surface < hole - 0.1);
    cairo_surface_destroy(img);

    /* log colour with some z <= 0 (grey cells), and a view from below */
    paraboloid(&g, 41, 31);
    g.z[0] = 0;
    g.z[1] = -1;
    g.s.log_color = true;
    g.s.azimuth_deg = 135;
    g.s.elevation_deg = -25;
    cairo_surface_destroy(render_ok(&g.s, W, H));

    /* a top view (the z axis is seen end-on) and tiny/huge coordinates */
    paraboloid(&g, 41, 31);
    for (int i = 0; i < 41; i++)
        g.x[i] *= 1e-6;
    for (int k = 0; k < 41 * 31; k++)
        g.z[k] *= 1e9;
    g.s.elevation_deg = 90;
    cairo_surface_destroy(render_ok(&g.s, W, H));

    /* a 2 x 2 grid is the smallest surface */
    paraboloid(&g, 2, 2);
    cairo_surface_destroy(render_ok(&g.s, W, H));
}

/* Nothing is drawn outside the page: the ink of the whole page, drawn into
 * an unbounded recording surface, stays within its width x height (the
 * white page itself is exactly that), whatever the view, on both journal
 * widths, with long labels and a title */
static void test_ink_inside_page(void **state)
{
    (void)state;
    static grid g;
    const double widths[2] = {84 / 25.4 * 72, 174 / 25.4 * 72};
    const double views[5][2] = {{0, 0}, {30, 20}, {135, -25}, {-60, 90}, {-100, 10}};
    for (int w = 0; w < 2; w++)
        for (int v = 0; v < 5; v++)
            for (int lab = 0; lab < 2; lab++) {
                paraboloid(&g, 41, 31);
                g.s.azimuth_deg = views[v][0];
                g.s.elevation_deg = views[v][1];
                if (lab) {
                    g.s.title = "A long title over the surface that might run past both edges of a narrow page";
                    g.s.xlabel = "distance from the contact centre x (\\mu m)";
                    g.s.ylabel = "position on the line of action s (mm)";
                    g.s.zlabel = "oil film pressure p (GPa) at the position and the distance";
                }
                double W = widths[w], H = 0.75 * W;
                cairo_surface_t *rec = cairo_recording_surface_create(CAIRO_CONTENT_COLOR_ALPHA, NULL);
                cairo_t *cr = cairo_create(rec);
                /* the recording surface rounds its extents out to whole units: tenths of a point here */
                cairo_scale(cr, 10, 10);
                td_error err = {0};
                if (surface_draw_page(cr, &g.s, W, H, 9, 1, &err) != TD_OK)
                    fail_msg("surface_draw_page: %s", err.msg);
                cairo_destroy(cr);
                double x0, y0, iw, ih;
                cairo_recording_surface_ink_extents(rec, &x0, &y0, &iw, &ih);
                cairo_surface_destroy(rec);
                if (x0 < 0 || y0 < 0 || x0 + iw > ceil(10 * W) || y0 + ih > ceil(10 * H))
                    fail_msg("page %.1f x %.1f pt, view (%g, %g)%s: ink from (%.1f, %.1f) to (%.1f, %.1f) pt", W, H,
                             views[v][0], views[v][1], lab ? ", long labels" : "", x0 / 10, y0 / 10, (x0 + iw) / 10,
                             (y0 + ih) / 10);
            }
}

/* ---- the film surfaces over physical x ---- */

static void near_at(double got, double want, double tol, int line)
{
    if (!(fabs(got - want) <= tol))
        fail_msg("line %d: %.17g, want %.17g (within %g)", line, got, want, tol);
}
#define assert_double_equal(got, want, tol) near_at((got), (want), (tol), __LINE__)

/* A film table made by hand: four positions, the middle two on the two sides
 * of a jump of the load (as at D), Hertz pressure P = sqrt(1 - X^2) inside
 * the contact, a flat film H = 2, on a uniform grid X = -4.5 .. 1.5 */
enum { FT_POS = 4, FT_NODES = 61 };

typedef struct {
    td_film_table t;
    double s[FT_POS], b[FT_POS], ph[FT_POS], r[FT_POS];
    double X[FT_NODES], P[FT_POS * FT_NODES], H[FT_POS * FT_NODES];
} hand_table;

static void hand_table_make(hand_table *h)
{
    memset(h, 0, sizeof *h);
    const double s[FT_POS] = {20e-3, 22e-3, 22e-3, 24e-3}, b[FT_POS] = {100e-6, 110e-6, 150e-6, 140e-6};
    const double ph[FT_POS] = {0.5e9, 0.55e9, 0.8e9, 0.7e9};
    for (int j = 0; j < FT_POS; j++) {
        h->s[j] = s[j];
        h->b[j] = b[j];
        h->ph[j] = ph[j];
        h->r[j] = 0.01;
    }
    for (int k = 0; k < FT_NODES; k++)
        h->X[k] = -4.5 + 0.1 * k;
    for (int j = 0; j < FT_POS; j++)
        for (int k = 0; k < FT_NODES; k++) {
            double X = h->X[k];
            h->P[j * FT_NODES + k] = fabs(X) < 1 ? sqrt(1 - X * X) : 0;
            h->H[j * FT_NODES + k] = 2;
        }
    h->t = (td_film_table){.positions = FT_POS, .nodes = FT_NODES, .s_m = h->s, .X = h->X, .P = h->P, .H = h->H,
                           .half_width_m = h->b, .p_hertz_pa = h->ph, .radius_m = h->r};
}

static void test_film_surface_physical_x(void **state)
{
    (void)state;
    static hand_table h;
    hand_table_make(&h);
    td_film_surface fs;
    td_error err = {0};
    if (td_film_surface_make(&h.t, true, &fs, &err) != TD_OK)
        fail_msg("td_film_surface_make: %s", err.msg);
    const td_surface *s = &fs.s;
    int nx = s->nx;
    assert_null(s->xg);
    assert_int_equal(s->ny, FT_POS);
    assert_true(nx % 2 == 1);
    /* one x in um for every row: +-1.5 b_H of the narrowest contact (b = 100 um), +-150 um */
    assert_double_equal(s->x[0], -150, 1e-9);
    assert_double_equal(s->x[nx - 1], 150, 1e-9);
    assert_double_equal(s->x[(nx - 1) / 2], 0, 0);
    for (int i = 1; i < nx; i++)
        assert_true(s->x[i] > s->x[i - 1]);
    for (int j = 0; j < FT_POS; j++) {
        /* the centre column is x = 0, where P = 1: the Hertz pressure of that position, GPa */
        assert_double_equal(s->z[(size_t)j * nx + (nx - 1) / 2], h.ph[j] * 1e-9, 1e-12);
        /* every column: the position's profile at X = x / b_j, read off the
         * hand grid (uniform, 0.1 apart) by linear interpolation */
        for (int i = 0; i < nx; i++) {
            double X = s->x[i] * 1e-6 / h.b[j], u = (X + 4.5) / 0.1;
            int k = (int)floor(u);
            double f = u - k, p0 = h.P[j * FT_NODES + k], p1 = h.P[j * FT_NODES + k + 1];
            assert_double_equal(s->z[(size_t)j * nx + i], (p0 + f * (p1 - p0)) * h.ph[j] * 1e-9, 1e-9);
        }
    }
    /* at the widest contact the window is +-1 b_H: its pressure reaches the
     * window's ends at 0 (P = sqrt(1 - X^2) with X = 1) */
    assert_double_equal(s->z[(size_t)2 * nx], 0, 1e-9);
    /* the two sides of the jump are two rows, a hair apart, in mm */
    assert_double_equal(s->y[0], 20, 1e-12);
    assert_true(s->y[2] > s->y[1] && s->y[2] - s->y[1] < 1e-5);

    /* the CSV: the same range; one row per point */
    make_tmpdir();
    char path[512], csv[512];
    snprintf(path, sizeof path, "%s/p.png", tmpdir_path);
    snprintf(csv, sizeof csv, "%s/p.csv", tmpdir_path);
    if (td_surface_save(s, path, TD_FORMAT_AUTO, 84 / 25.4 * 72, 63 / 25.4 * 72, 100, true, &err) != TD_OK)
        fail_msg("td_surface_save: %s", err.msg);
    char *b = read_all(csv, NULL);
    assert_non_null(b);
    const char *header = NULL;
    csv_comment_lines(b, &header);
    assert_true(strncmp(header, "x_um,s_mm,p_gpa\n", 16) == 0);
    for (const char *col = "x_um\0s_mm\0p_gpa\0"; *col; col += strlen(col) + 1) {
        char want[32];
        snprintf(want, sizeof want, "\n# %s: ", col);
        assert_non_null(strstr(b, want));
    }
    double xmin = INFINITY, xmax = -INFINITY;
    int rows = 0;
    for (const char *line = strchr(header, '\n') + 1; *line; line = strchr(line, '\n') + 1) {
        double x, y, z;
        assert_int_equal(sscanf(line, "%lf,%lf,%lf", &x, &y, &z), 3);
        xmin = fmin(xmin, x);
        xmax = fmax(xmax, x);
        rows++;
    }
    assert_int_equal(rows, nx * FT_POS);
    assert_double_equal(xmin, -150, 1e-6);
    assert_double_equal(xmax, 150, 1e-6);
    free(b);
    remove_tmpdir();
    td_film_surface_free(&fs);

    /* the film: H b^2 / R in um, 2 (150e-6)^2 / 0.01 = 4.5 um at the widest position */
    if (td_film_surface_make(&h.t, false, &fs, &err) != TD_OK)
        fail_msg("td_film_surface_make: %s", err.msg);
    assert_double_equal(fs.s.z[(size_t)2 * fs.s.nx + 7], 4.5, 1e-9);
    assert_string_equal(fs.s.column[2], "h_um");
    td_film_surface_free(&fs);

    /* a table whose grid does not reach the edge of the window is refused, saying why */
    h.t.nodes = 50; /* X up to 0.4 */
    assert_int_equal(td_film_surface_make(&h.t, true, &fs, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "-1.5 to 1.5"));
}

/* ---- the basins' CSV, in the same style ---- */

static void test_basin_csv_style(void **state)
{
    (void)state;
    double x0[2] = {-1, 2}, v0[3] = {-0.5, 0, 0.5};
    int id[6] = {0, 1, 1, 0, 1, 1};
    td_attractor at[2] = {{.period = 1, .cells = 2}, {.period = 0, .cells = 4}};
    td_basin b = {.nx = 2, .nv = 3, .x0 = x0, .v0 = v0, .id = id, .attractors = 2, .attractor = at};
    make_tmpdir();
    char path[512];
    snprintf(path, sizeof path, "%s/basin.csv", tmpdir_path);
    td_error err = {0};
    assert_int_equal(td_basin_write_csv(path, &b, "tribodyn test, figure basin\npreset: none", &err), TD_OK);
    char *csv = read_all(path, NULL);
    assert_non_null(csv);
    print_message("%s", csv);
    /* the caller's lines open it, each as a comment */
    assert_true(strncmp(csv, "# tribodyn test, figure basin\n# preset: none\n", 45) == 0);
    const char *header = NULL;
    csv_comment_lines(csv, &header);
    assert_true(strncmp(header, "x0,v0,attractor,period\n", 23) == 0);
    /* a description line for every column of the header, before it */
    for (const char *col = "x0\0v0\0attractor\0period\0"; *col; col += strlen(col) + 1) {
        char want[32];
        snprintf(want, sizeof want, "\n# %s: ", col);
        const char *at_line = strstr(csv, want);
        assert_non_null(at_line);
        assert_true(at_line < header);
    }
    /* one row per cell, row by row; the period is that of the cell's attractor */
    const char *line = strchr(header, '\n') + 1;
    for (int j = 0; j < 3; j++)
        for (int i = 0; i < 2; i++) {
            double x, v;
            int a, p;
            assert_int_equal(sscanf(line, "%lf,%lf,%d,%d", &x, &v, &a, &p), 4);
            assert_true(x == x0[i] && v == v0[j] && a == id[j * 2 + i] && p == at[a].period);
            line = strchr(line, '\n') + 1;
        }
    assert_int_equal(*line, '\0');
    free(csv);
    remove_tmpdir();
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_glctx_colours_and_flip), cmocka_unit_test(test_glctx_bad_size),
        cmocka_unit_test(test_glctx_kept),
        cmocka_unit_test(test_paraboloid_image),       cmocka_unit_test(test_save_formats),
        cmocka_unit_test(test_bad_input),              cmocka_unit_test(test_awkward_but_valid),
        cmocka_unit_test(test_ink_inside_page), cmocka_unit_test(test_film_surface_physical_x), cmocka_unit_test(test_basin_csv_style),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
