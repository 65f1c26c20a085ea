/* 3-D surfaces z(x, y): the lit surface is rasterised offscreen with
 * fixed-function OpenGL (supersampled, transparent background), and
 * everything else -- back planes with grid lines, axes, ticks, labels,
 * colour bar, title -- is drawn with Cairo around it, from the same
 * model-view-projection, computed here in C, so every tick lands where the
 * GL surface says it should. The one drawing path serves the ARGB32 image,
 * SVG and PDF (raster surface embedded, text as vector glyphs). Colour map,
 * ticks, markup text and CSV column names are td_plot's, so that 3-D
 * figures read like the 2-D ones beside them.
 *
 * The scene and its layout are td_surface_scene.c's, the GL raster
 * td_surface_raster.c's; here the Cairo drawing, the image, the projection
 * of data points and the files. */
#include "td_surface_internal.h"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "td_atomic.h"

/* The axis labels on a page, pt (tick labels 8 pt, the title 10 pt): a journal's 8-10 pt at print size */
#define SURFACE_PAGE_FONT 9.0

/* ---- drawing with Cairo ---- */

/* Draws l with the centre of its ink box at (cx, cy), its baseline turned by angle (radians, Cairo's y-down sense) */
static void label_draw(cairo_t *cr, const label *l, double cx, double cy, double angle)
{
    td_text_draw(cr, l->markup, l->size, cx, cy, angle, 0.5, TD_TEXT_MIDDLE);
}

static void line3(cairo_t *cr, const scene *sc, const double a[3], const double b[3])
{
    double x0, y0, x1, y1;
    surface_user_xy(sc, a, &x0, &y0);
    surface_user_xy(sc, b, &x1, &y1);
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
        surface_user_xy(sc, c[0], &x, &y);
        cairo_move_to(cr, x, y);
        for (int k = 1; k < 4; k++) {
            surface_user_xy(sc, c[k], &x, &y);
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
            surface_user_xy(sc, b, &x, &y);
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
static td_status scene_prepare(scene *sc, const td_surface *s, double width, double height, double font,
                               cairo_t *measure, td_error *err)
{
    td_status st = surface_scene_init(sc, s, width, height, err);
    if (st != TD_OK)
        return st;
    sc->font = font;
    surface_scene_layout(measure, sc);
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

td_status surface_draw_page(cairo_t *cr, const td_surface *s, double width, double height, double font, double res,
                            td_error *err)
{
    scene *sc = malloc(sizeof *sc);
    if (!sc)
        return td_fail(err, TD_ERR_NOMEM, "surface: out of memory");
    raster r = {NULL, 0, 0, 1};
    td_status st = cairo_check(cr, "the page", err);
    if (st == TD_OK)
        st = scene_prepare(sc, s, width, height, font, cr, err);
    if (st == TD_OK)
        st = surface_raster_render(sc, res, &r, err);
    if (st == TD_OK) {
        draw_scene(cr, sc, &r);
        st = cairo_check(cr, "the page", err);
    }
    if (r.img)
        cairo_surface_destroy(r.img);
    free(sc);
    return st;
}

/* The page of width x height user units drawn into a new opaque image of
 * px_w x px_h pixels (user units scaled to pixels); font as scene.font */
static td_status render_page(const td_surface *s, double width, double height, int px_w, int px_h, double font,
                             cairo_surface_t **out, td_error *err)
{
    *out = NULL;
    if (px_w < 32 || px_h < 32 || px_w > 8192 || px_h > 8192)
        return td_fail(err, TD_ERR_INVALID, "surface: an image of %d x %d pixels; each side must be 32 to 8192 "
                       "(lower the dpi or the page size)", px_w, px_h);
    /* the data first: bad data makes no image */
    scene *probe = malloc(sizeof *probe);
    if (!probe)
        return td_fail(err, TD_ERR_NOMEM, "surface: out of memory");
    td_status st = surface_scene_init(probe, s, width, height, err);
    free(probe);
    if (st != TD_OK)
        return st;
    cairo_surface_t *img = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, px_w, px_h);
    cairo_t *cr = cairo_create(img);
    cairo_scale(cr, px_w / width, px_h / height);
    st = surface_draw_page(cr, s, width, height, font, px_w / width, err);
    cairo_destroy(cr);
    if (st != TD_OK) {
        cairo_surface_destroy(img);
        return st;
    }
    cairo_surface_flush(img);
    *out = img;
    return TD_OK;
}

td_status td_surface_render(const td_surface *s, int width, int height, cairo_surface_t **out, td_error *err)
{
    if (!out)
        return td_fail(err, TD_ERR_INVALID, "td_surface_render: no place for the image (out is NULL)");
    *out = NULL;
    return render_page(s, width, height, width, height, 0, out, err);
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
        st = scene_prepare(sc, s, width, height, 0, cr, err);
    if (st == TD_OK) {
        double b[3];
        surface_to_box(sc, x, y, z, b);
        surface_user_xy(sc, b, px, py);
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

/* The label of the axis a as markup, or its fallback name */
static const char *axis_label(const td_surface *s, int a)
{
    return a == 0 ? s->xlabel : a == 1 ? s->ylabel : s->zlabel;
}

/* Column a's name: the caller's, or td_plot's name for the label ("x (\\mu m)" -> "x_um") */
static void column_name(const td_surface *s, int a, char *buf, size_t size)
{
    static const char *const fallback[3] = {"x", "y", "z"};
    if (s->column[a] && *s->column[a])
        snprintf(buf, size, "%s", s->column[a]);
    else
        td_text_plain(axis_label(s, a), buf, size);
    if (!buf[0])
        snprintf(buf, size, "%s", fallback[a]);
}

/* A comment line: "# " and the text up to the end of its line (markup flattened, no line breaks) */
static void comment_line(FILE *f, const char *markup)
{
    char text[1024];
    td_text_utf8(markup, text, sizeof text);
    fputs("# ", f);
    for (const char *c = text; *c; c++)
        fputc(*c == '\r' ? ' ' : *c, f);
    fputc('\n', f);
}

/* The comment block: each line of csv_comment (or the title), then a line per column */
static void csv_header(FILE *f, const td_surface *s)
{
    const char *block = s->csv_comment && *s->csv_comment ? s->csv_comment : s->title;
    for (const char *line = block; line && *line;) {
        const char *nl = strchr(line, '\n');
        size_t n = nl ? (size_t)(nl - line) : strlen(line);
        char buf[1024];
        snprintf(buf, sizeof buf, "%.*s", (int)(n < sizeof buf ? n : sizeof buf - 1), line);
        comment_line(f, buf);
        line = nl ? nl + 1 : line + n;
    }
    char names[3][128];
    for (int a = 0; a < 3; a++) {
        column_name(s, a, names[a], sizeof names[a]);
        const char *text = s->column_text[a] && *s->column_text[a] ? s->column_text[a] : axis_label(s, a);
        char plain[1024];
        td_text_utf8(text ? text : "", plain, sizeof plain);
        fprintf(f, "# %s: %s\n", names[a], plain[0] ? plain : "-");
    }
    fprintf(f, "# one row per grid point with a value (%d x %d points)\n", s->nx, s->ny);
    fprintf(f, "%s,%s,%s\n", names[0], names[1], names[2]);
}

/* v with ten significant digits, as the 2-D figures' CSV ("%.10g", give or
 * take the rounding of the last digit), without printf's exact decimal
 * conversion: a surface's CSV holds some 200 000 numbers, and printf took
 * most of a surface figure's time. Plain decimals only for exponents -4 to
 * 9, which the film surfaces' um, mm and GPa keep to; printf for the rest. */
static void csv_number(FILE *f, double v)
{
    static const double pow10[14] = {1e0, 1e1, 1e2,  1e3,  1e4,  1e5,  1e6,
                                     1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13};
    double a = fabs(v);
    if (a == 0) {
        fputc('0', f);
        return;
    }
    int e = (int)floor(log10(a));
    long long m = -1;
    for (int pass = 0; pass < 2 && e >= -4 && e <= 9; pass++) {
        m = llround(a * pow10[9 - e]);
        if (m >= 10000000000LL) /* log10 a hair low, or rounded up to the next power */
            e++;
        else if (m < 1000000000LL) /* a hair high */
            e--;
        else
            break;
        m = -1;
    }
    if (m < 0 || e < -4 || e > 9) {
        fprintf(f, "%.10g", v);
        return;
    }
    char digits[11], out[32], *p = out;
    for (int k = 9; k >= 0; k--, m /= 10)
        digits[k] = (char)('0' + m % 10);
    int last = 9; /* the last digit kept: no trailing zeros after the point */
    while (last > (e > 0 ? e : 0) && digits[last] == '0')
        last--;
    if (v < 0)
        *p++ = '-';
    if (e >= 0) {
        for (int k = 0; k <= e; k++)
            *p++ = digits[k];
        if (last > e) {
            *p++ = '.';
            for (int k = e + 1; k <= last; k++)
                *p++ = digits[k];
        }
    } else {
        *p++ = '0';
        *p++ = '.';
        for (int k = 0; k < -e - 1; k++)
            *p++ = '0';
        for (int k = 0; k <= last; k++)
            *p++ = digits[k];
    }
    *p = '\0';
    fputs(out, f);
}

static td_status write_csv(const td_surface *s, const char *path, td_error *err)
{
    td_atomic_file af;
    td_status st = td_atomic_open(&af, path, err);
    if (st != TD_OK)
        return st;
    /* numbers with a '.', whatever the program's locale */
    locale_t cloc = newlocale(LC_NUMERIC_MASK, "C", (locale_t)0);
    locale_t old = cloc ? uselocale(cloc) : (locale_t)0;
    csv_header(af.f, s);
    for (int j = 0; j < s->ny; j++)
        for (int i = 0; i < s->nx; i++) {
            double z = s->z[(size_t)j * s->nx + i];
            if (!isfinite(z))
                continue;
            csv_number(af.f, surface_x(s, i, j));
            fputc(',', af.f);
            csv_number(af.f, s->y[j]);
            fputc(',', af.f);
            csv_number(af.f, z);
            fputc('\n', af.f);
        }
    if (cloc) {
        uselocale(old);
        freelocale(cloc);
    }
    return td_atomic_commit(&af, err);
}

/* The embedded view of a PDF or SVG: at least 300 dpi, what print needs */
enum { VECTOR_MIN_DPI = 300 };

static td_status save_vector(const td_surface *s, td_format fmt, double width, double height, double dpi, FILE *f,
                             td_error *err)
{
    cairo_surface_t *surf = fmt == TD_FORMAT_SVG ? cairo_svg_surface_create_for_stream(write_stream, f, width, height)
                                                 : cairo_pdf_surface_create_for_stream(write_stream, f, width, height);
    if (fmt == TD_FORMAT_PDF && cairo_surface_status(surf) == CAIRO_STATUS_SUCCESS)
        cairo_pdf_surface_set_metadata(surf, CAIRO_PDF_METADATA_CREATOR, "tribodyn " TD_VERSION);
    cairo_t *cr = cairo_create(surf);
    td_status st = surface_draw_page(cr, s, width, height, SURFACE_PAGE_FONT, fmax(dpi, VECTOR_MIN_DPI) / 72.0, err);
    cairo_destroy(cr);
    cairo_surface_finish(surf);
    if (st == TD_OK && cairo_surface_status(surf) != CAIRO_STATUS_SUCCESS)
        st = td_fail(err, TD_ERR_IO, "surface: writing the %s: %s", fmt == TD_FORMAT_SVG ? "SVG" : "PDF",
                     cairo_status_to_string(cairo_surface_status(surf)));
    cairo_surface_destroy(surf);
    return st;
}

td_status td_surface_save(const td_surface *s, const char *path, td_format fmt, double width_pt, double height_pt,
                          double dpi, bool csv, td_error *err)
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
    if (!(isfinite(dpi) && dpi >= 1 && dpi <= 10000))
        return td_fail(err, TD_ERR_INVALID, "surface: %g dpi; give 1 to 10000", dpi);
    /* check the data and the sizes before any file is opened: bad input leaves nothing behind */
    scene *probe = malloc(sizeof *probe);
    if (!probe)
        return td_fail(err, TD_ERR_NOMEM, "surface: out of memory");
    st = surface_scene_init(probe, s, width_pt, height_pt, err);
    free(probe);
    if (st != TD_OK)
        return st;

    cairo_surface_t *img = NULL;
    if (fmt == TD_FORMAT_PNG) {
        st = render_page(s, width_pt, height_pt, (int)lround(width_pt * dpi / 72.0),
                         (int)lround(height_pt * dpi / 72.0), SURFACE_PAGE_FONT, &img, err);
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
        st = td_png_write(img, dpi, write_stream, af.f, err);
        cairo_surface_destroy(img);
    } else {
        st = save_vector(s, fmt, width_pt, height_pt, dpi, af.f, err);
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
