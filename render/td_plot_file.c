/* The figure files: td_plot_draw onto a PNG, SVG or PDF surface written
 * atomically, and the plotted data as CSV beside it. */
#include "td_plot_internal.h"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <locale.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "td_atomic.h"

#define DEFAULT_DPI 150.0
#define MAX_PIXELS 32767 /* Cairo's image surface limit */

td_status td_format_parse(const char *name, td_format *out, td_error *err)
{
    if (name && name[0] == '.')
        name++;
    if (name && strcasecmp(name, "png") == 0)
        *out = TD_FORMAT_PNG;
    else if (name && strcasecmp(name, "svg") == 0)
        *out = TD_FORMAT_SVG;
    else if (name && strcasecmp(name, "pdf") == 0)
        *out = TD_FORMAT_PDF;
    else
        return td_fail(err, TD_ERR_INVALID, "unknown figure format '%s'; use png, svg or pdf",
                       name ? name : "(none)");
    return TD_OK;
}

const char *td_format_extension(td_format f)
{
    switch (f) {
    case TD_FORMAT_PNG: return "png";
    case TD_FORMAT_SVG: return "svg";
    case TD_FORMAT_PDF: return "pdf";
    case TD_FORMAT_AUTO: break;
    }
    return "";
}

/* the extension of path (after the last '.' of its last component), or NULL */
static const char *extension(const char *path)
{
    const char *slash = strrchr(path, '/');
    const char *base = slash ? slash + 1 : path;
    const char *dot = strrchr(base, '.');
    return dot && dot != base ? dot + 1 : NULL;
}

typedef struct {
    FILE *f;
} stream;

static cairo_status_t write_stream(void *closure, const unsigned char *data, unsigned int length)
{
    stream *s = closure;
    return fwrite(data, 1, length, s->f) == length ? CAIRO_STATUS_SUCCESS : CAIRO_STATUS_WRITE_ERROR;
}

/* ---- PNG with its resolution ---- */

typedef struct {
    unsigned char *data;
    size_t n, cap;
    bool failed;
} png_buffer;

static cairo_status_t png_collect(void *closure, const unsigned char *data, unsigned int length)
{
    png_buffer *b = closure;
    if (b->n + length > b->cap) {
        size_t cap = b->cap ? b->cap : 65536;
        while (cap < b->n + length)
            cap *= 2;
        unsigned char *d = realloc(b->data, cap);
        if (!d) {
            b->failed = true;
            return CAIRO_STATUS_NO_MEMORY;
        }
        b->data = d;
        b->cap = cap;
    }
    memcpy(b->data + b->n, data, length);
    b->n += length;
    return CAIRO_STATUS_SUCCESS;
}

/* the CRC-32 of PNG chunks (ISO 3309, polynomial 0xedb88320) */
static uint32_t png_crc(const unsigned char *p, size_t n)
{
    uint32_t c = 0xffffffffu;
    for (size_t i = 0; i < n; i++) {
        c ^= p[i];
        for (int k = 0; k < 8; k++)
            c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return c ^ 0xffffffffu;
}

static void put_be32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24);
    p[1] = (unsigned char)(v >> 16);
    p[2] = (unsigned char)(v >> 8);
    p[3] = (unsigned char)v;
}

td_status td_png_write(cairo_surface_t *img, double dpi, cairo_write_func_t write, void *closure, td_error *err)
{
    if (!isfinite(dpi) || dpi < 1 || dpi > 100000)
        return td_fail(err, TD_ERR_INVALID, "the PNG resolution is %g dpi; give 1 .. 100000", dpi);
    png_buffer b = {0};
    cairo_status_t cs = cairo_surface_write_to_png_stream(img, png_collect, &b);
    /* the signature (8 bytes) and IHDR (length, type, 13 bytes, CRC) come first */
    static const unsigned char ihdr[4] = {'I', 'H', 'D', 'R'};
    if (cs == CAIRO_STATUS_SUCCESS && (b.n < 33 || memcmp(b.data + 12, ihdr, 4) != 0))
        cs = CAIRO_STATUS_PNG_ERROR;
    if (cs != CAIRO_STATUS_SUCCESS) {
        free(b.data);
        return plot_cairo_error(cs, err);
    }
    /* pHYs: pixels per metre in x and y, unit 1 (metre) */
    unsigned char phys[21];
    uint32_t ppm = (uint32_t)lround(dpi / 0.0254);
    put_be32(phys, 9);
    static const unsigned char type[4] = {'p', 'H', 'Y', 's'};
    memcpy(phys + 4, type, sizeof type);
    put_be32(phys + 8, ppm);
    put_be32(phys + 12, ppm);
    phys[16] = 1;
    put_be32(phys + 17, png_crc(phys + 4, 13));
    if (write(closure, b.data, 33) != CAIRO_STATUS_SUCCESS || write(closure, phys, sizeof phys) != CAIRO_STATUS_SUCCESS ||
        write(closure, b.data + 33, (unsigned int)(b.n - 33)) != CAIRO_STATUS_SUCCESS)
        cs = CAIRO_STATUS_WRITE_ERROR;
    free(b.data);
    return cs == CAIRO_STATUS_SUCCESS ? TD_OK : plot_cairo_error(cs, err);
}

static td_status render_to(const td_figure *f, td_format fmt, double w, double h, double dpi, FILE *out,
                           td_error *err)
{
    stream s = {out};
    cairo_surface_t *surf;
    double px_w = w, px_h = h;
    if (fmt == TD_FORMAT_PNG) {
        px_w = fmax(1, round(w * dpi / 72));
        px_h = fmax(1, round(h * dpi / 72));
        surf = cairo_image_surface_create(CAIRO_FORMAT_RGB24, (int)px_w, (int)px_h);
    } else if (fmt == TD_FORMAT_SVG)
        surf = cairo_svg_surface_create_for_stream(write_stream, &s, w, h);
    else {
        surf = cairo_pdf_surface_create_for_stream(write_stream, &s, w, h);
        if (cairo_surface_status(surf) == CAIRO_STATUS_SUCCESS) {
            cairo_pdf_surface_set_metadata(surf, CAIRO_PDF_METADATA_CREATOR, "tribodyn " TD_VERSION);
            if (plot_has_text(f->title)) {
                char plain[512];
                td_text_utf8(f->title, plain, sizeof plain);
                cairo_pdf_surface_set_metadata(surf, CAIRO_PDF_METADATA_TITLE, plain);
            }
        }
    }
    if (cairo_surface_status(surf) != CAIRO_STATUS_SUCCESS) {
        td_status st = plot_cairo_error(cairo_surface_status(surf), err);
        cairo_surface_destroy(surf);
        return st;
    }
    cairo_t *cr = cairo_create(surf);
    if (fmt == TD_FORMAT_PNG)
        cairo_scale(cr, px_w / w, px_h / h);
    td_status st = td_plot_draw(cr, f, w, h, err);
    cairo_destroy(cr);
    if (st == TD_OK) {
        if (fmt == TD_FORMAT_PNG) {
            cairo_surface_flush(surf);
            st = td_png_write(surf, dpi, write_stream, &s, err);
        } else {
            cairo_surface_finish(surf); /* the SVG or PDF is written out here */
            if (cairo_surface_status(surf) != CAIRO_STATUS_SUCCESS)
                st = plot_cairo_error(cairo_surface_status(surf), err);
        }
    }
    cairo_surface_destroy(surf);
    return st;
}

static char *csv_path_for(const char *path)
{
    const char *ext = extension(path);
    size_t stem = ext ? (size_t)(ext - 1 - path) : strlen(path);
    char *out = malloc(stem + 5);
    if (!out)
        return NULL;
    memcpy(out, path, stem); /* NOLINT(bugprone-not-null-terminated-result): the next copy ends it */
    memcpy(out + stem, ".csv", 5);
    return out;
}

td_status td_plot_save(const td_figure *f, const char *path, td_format fmt, double dpi, bool csv, td_error *err)
{
    if (!path || !*path)
        return td_fail(err, TD_ERR_INVALID, "no file name given for the figure");
    if (fmt == TD_FORMAT_AUTO) {
        const char *ext = extension(path);
        if (!ext || td_format_parse(ext, &fmt, NULL) != TD_OK)
            return td_fail(err, TD_ERR_INVALID,
                           "cannot tell the figure format of '%s' from its extension '%s%s'; name it .png, .svg "
                           "or .pdf, or give the format",
                           path, ext ? "." : "", ext ? ext : "");
    } else if (fmt != TD_FORMAT_PNG && fmt != TD_FORMAT_SVG && fmt != TD_FORMAT_PDF)
        return td_fail(err, TD_ERR_INVALID, "unknown figure format %d; use TD_FORMAT_AUTO, _PNG, _SVG or _PDF",
                       (int)fmt);
    td_status st = plot_validate(f, err);
    if (st != TD_OK)
        return st;
    if (dpi == 0)
        dpi = DEFAULT_DPI;
    double w, h;
    td_plot_page_size(f, &w, &h);
    if (fmt == TD_FORMAT_PNG) {
        if (!isfinite(dpi) || dpi < 1 || dpi > 10000)
            return td_fail(err, TD_ERR_INVALID, "the PNG resolution is %g dpi; give 1 .. 10000 (0: %g)", dpi,
                           DEFAULT_DPI);
        if (round(w * dpi / 72) > MAX_PIXELS || round(h * dpi / 72) > MAX_PIXELS)
            return td_fail(err, TD_ERR_INVALID,
                           "a %g x %g pt page at %g dpi is %.0f x %.0f pixels; PNG images can be at most %d "
                           "pixels each way: lower the dpi or the page size",
                           w, h, dpi, round(w * dpi / 72), round(h * dpi / 72), MAX_PIXELS);
    }
    char *csv_path = NULL;
    if (csv) {
        csv_path = csv_path_for(path);
        if (!csv_path)
            return td_fail(err, TD_ERR_NOMEM, "out of memory");
        if (strcmp(csv_path, path) == 0) {
            free(csv_path);
            return td_fail(err, TD_ERR_INVALID,
                           "the figure '%s' and its data would both be written to '%s'; give the figure a .%s "
                           "name or save it without the CSV",
                           path, path, td_format_extension(fmt));
        }
    }
    td_atomic_file af;
    st = td_atomic_open(&af, path, err);
    if (st != TD_OK) {
        free(csv_path);
        return st;
    }
    st = render_to(f, fmt, w, h, dpi, af.f, err);
    if (st != TD_OK) {
        td_atomic_abort(&af);
        free(csv_path);
        if (st == TD_ERR_IO)
            td_error_prefix(err, "'%s'", path);
        return st;
    }
    st = td_atomic_commit(&af, err);
    if (st == TD_OK && csv_path)
        st = td_plot_write_csv(f, csv_path, err);
    free(csv_path);
    return st;
}

/* ---- CSV ---- */

typedef struct {
    const td_series *s;
    int panel;
    bool own_x; /* writes its x column (else it shares the previous series' x) */
    char xname[160], yname[160];
} csv_col;

static bool name_taken(const csv_col *c, int nc, const char *name)
{
    for (int i = 0; i < nc; i++)
        if ((c[i].own_x && strcmp(c[i].xname, name) == 0) || strcmp(c[i].yname, name) == 0)
            return true;
    return false;
}

/* name, or name_2, name_3, ...: pandas and R read the columns apart */
static void unique_name(const csv_col *c, int nc, char *name, size_t size)
{
    if (!name_taken(c, nc, name))
        return;
    char base[160];
    snprintf(base, sizeof base, "%s", name);
    for (int k = 2; k < 100000; k++) {
        snprintf(name, size, "%.140s_%d", base, k);
        if (!name_taken(c, nc, name))
            return;
    }
}

#define SHORT_NAME 16

/* an x column's name: the axis's column, else the label as a plain name;
 * a long one shortened to the symbol before the unit and the unit ("...
 * line of action, s (mm)" -> "s_mm"), or the words before the unit, cut
 * at a '_' within SHORT_NAME characters */
static void x_name(const td_axis *a, char *out, size_t size)
{
    if (a->column && *a->column) {
        snprintf(out, size, "%s", a->column);
        return;
    }
    char plain[160];
    td_text_plain(a->label, plain, sizeof plain);
    const char *paren = a->label ? strrchr(a->label, '(') : NULL;
    if (strlen(plain) > SHORT_NAME && paren && paren > a->label) {
        /* the symbol before the unit and the unit: "position along the
         * line of action, s (mm)" -> "s_mm", else the words before it */
        const char *end = paren;
        while (end > a->label && end[-1] == ' ')
            end--;
        const char *sym = end;
        while (sym > a->label && sym[-1] != ' ' && sym[-1] != ',')
            sym--;
        char head[160], name[160];
        snprintf(head, sizeof head, "%.*s %s", (int)(end - sym), sym, paren);
        td_text_plain(head, name, sizeof name);
        if (sym < end && strlen(name) <= SHORT_NAME)
            snprintf(plain, sizeof plain, "%s", name);
        else {
            snprintf(head, sizeof head, "%.*s", (int)(paren - a->label), a->label);
            td_text_plain(head, plain, sizeof plain);
        }
    }
    if (strlen(plain) > SHORT_NAME) {
        size_t cut = SHORT_NAME;
        while (cut > 1 && plain[cut] != '_')
            cut--;
        plain[cut > 1 ? cut : SHORT_NAME] = '\0';
    }
    snprintf(out, size, "%s", plain[0] ? plain : "x");
}

/* an x name seen before gets the panel's prefix, "p2_t" (then _2, ...) */
static void x_unique(const csv_col *c, int nc, int panel, char *name, size_t size)
{
    if (!name_taken(c, nc, name))
        return;
    char base[160];
    snprintf(base, sizeof base, "p%d_%.140s", panel + 1, name);
    snprintf(name, size, "%s", base);
    unique_name(c, nc, name, size);
}

static void put_field(FILE *out, const char *s)
{
    if (strpbrk(s, ",\"\r\n")) {
        fputc('"', out);
        for (; *s; s++) {
            if (*s == '"')
                fputc('"', out);
            fputc(*s, out);
        }
        fputc('"', out);
    } else
        fputs(s, out);
}

/* a value, or an empty field for a missing one (NaN or inf: a break in a
 * line is a gap, as is the padding of a shorter series) */
static void put_number(FILE *out, double v)
{
    if (isfinite(v))
        fprintf(out, "%.10g", v);
}

/* markup as readable one-line text */
static void put_comment_text(FILE *out, const char *markup)
{
    char text[1024];
    td_text_utf8(markup, text, sizeof text);
    for (const char *s = text; *s; s++)
        fputc(*s == '\n' || *s == '\r' ? ' ' : *s, out);
}

/* "# " and the title flattened, unless the comment already says it */
static bool put_title_line(FILE *out, const char *title, const char *comment)
{
    if (!plot_has_text(title))
        return false;
    char text[1024];
    td_text_utf8(title, text, sizeof text);
    if (comment && strstr(comment, text))
        return true;
    fputs("# ", out);
    put_comment_text(out, title);
    fputc('\n', out);
    return true;
}

/* the comment lines: csv_comment's, then the titles drawn (the figure's,
 * else the panels'); "tribodyn figure" when there is none of them */
static void put_comment_block(FILE *out, const td_figure *f)
{
    const char *c = f->csv_comment;
    bool any = false;
    if (plot_has_text(c)) {
        any = true;
        while (*c) {
            const char *end = strchr(c, '\n');
            size_t n = end ? (size_t)(end - c) : strlen(c);
            if (n > 0 && c[n - 1] == '\r')
                n--;
            fputs("# ", out);
            fwrite(c, 1, n, out);
            fputc('\n', out);
            c += n;
            if (*c == '\r')
                c++;
            if (*c == '\n')
                c++;
        }
    }
    if (put_title_line(out, f->title, f->csv_comment))
        any = true;
    else
        for (int k = 0; k < f->npanels; k++)
            any = put_title_line(out, f->panels[k].title, f->csv_comment) || any;
    if (!any)
        fputs("# tribodyn figure\n", out);
}

/* "# <column>: <description>" */
static void put_column_line(FILE *out, const char *name, const char *markup, bool is_markup)
{
    fputs("# ", out);
    for (const char *s = name; *s; s++)
        fputc(*s == '\n' || *s == '\r' ? ' ' : *s, out);
    fputs(": ", out);
    if (!plot_has_text(markup))
        fputs("-", out);
    else if (is_markup)
        put_comment_text(out, markup);
    else
        for (const char *s = markup; *s; s++)
            fputc(*s == '\n' || *s == '\r' ? ' ' : *s, out);
    fputc('\n', out);
}

td_status td_plot_write_csv(const td_figure *f, const char *path, td_error *err)
{
    if (!path || !*path)
        return td_fail(err, TD_ERR_INVALID, "no file name given for the CSV");
    td_status st = plot_validate(f, err);
    if (st != TD_OK)
        return st;
    int nc = 0;
    for (int k = 0; k < f->npanels; k++)
        nc += f->panels[k].nseries;
    csv_col *cols = calloc(nc > 0 ? (size_t)nc : 1, sizeof *cols);
    if (!cols)
        return td_fail(err, TD_ERR_NOMEM, "out of memory writing '%s'", path);
    int m = 0, rows = 0;
    for (int k = 0; k < f->npanels; k++) {
        const td_panel *p = &f->panels[k];
        char xbase[160];
        x_name(&p->x, xbase, sizeof xbase);
        for (int j = 0; j < p->nseries; j++) {
            const td_series *se = &p->series[j];
            csv_col *c = &cols[m];
            c->s = se;
            c->panel = k;
            int n = plot_series_usable(se) ? se->n : 0;
            if (n > rows)
                rows = n;
            const td_series *prev = j > 0 ? &p->series[j - 1] : NULL;
            int pn = prev && plot_series_usable(prev) ? prev->n : 0;
            c->own_x = !(prev && n > 0 && pn == n && prev->x == se->x);
            if (c->own_x) {
                snprintf(c->xname, sizeof c->xname, "%s", se->x_column && *se->x_column ? se->x_column : xbase);
                x_unique(cols, m, k, c->xname, sizeof c->xname);
            }
            if (se->column && *se->column)
                snprintf(c->yname, sizeof c->yname, "%s", se->column);
            else {
                char plain[128];
                td_text_plain(se->label, plain, sizeof plain);
                if (plain[0])
                    snprintf(c->yname, sizeof c->yname, "%s", plain);
                else
                    snprintf(c->yname, sizeof c->yname, "p%d_y%d", k + 1, j + 1);
            }
            unique_name(cols, m, c->yname, sizeof c->yname);
            if (c->own_x && strcmp(c->xname, c->yname) == 0) {
                size_t l = strlen(c->yname);
                if (l + 3 < sizeof c->yname)
                    memcpy(c->yname + l, "_y", 3);
            }
            m++;
        }
    }
    td_atomic_file af;
    st = td_atomic_open(&af, path, err);
    if (st != TD_OK) {
        free(cols);
        return st;
    }
    /* numbers with a '.', whatever the program's locale */
    locale_t cloc = newlocale(LC_NUMERIC_MASK, "C", (locale_t)0);
    locale_t old = cloc ? uselocale(cloc) : (locale_t)0;
    FILE *out = af.f;
    put_comment_block(out, f);
    for (int i = 0; i < m; i++) {
        const td_panel *p = &f->panels[cols[i].panel];
        const td_series *se = cols[i].s;
        if (cols[i].own_x)
            put_column_line(out, cols[i].xname, p->x.label, true);
        const td_axis *ya = se->axis == 1 ? &p->y2 : &p->y;
        if (plot_has_text(se->unit))
            put_column_line(out, cols[i].yname, se->unit, false);
        else
            put_column_line(out, cols[i].yname, plot_has_text(ya->label) ? ya->label : se->label, true);
    }
    bool first = true;
    for (int i = 0; i < m; i++) {
        if (cols[i].own_x) {
            if (!first)
                fputc(',', out);
            put_field(out, cols[i].xname);
            first = false;
        }
        if (!first)
            fputc(',', out);
        put_field(out, cols[i].yname);
        first = false;
    }
    fputc('\n', out);
    for (int r = 0; r < rows; r++) {
        first = true;
        for (int i = 0; i < m; i++) {
            const td_series *se = cols[i].s;
            bool have = plot_series_usable(se) && r < se->n;
            if (cols[i].own_x) {
                if (!first)
                    fputc(',', out);
                if (have)
                    put_number(out, se->x[r]);
                first = false;
            }
            if (!first)
                fputc(',', out);
            if (have)
                put_number(out, se->y[r]);
            first = false;
        }
        fputc('\n', out);
    }
    if (cloc) {
        uselocale(old);
        freelocale(cloc);
    }
    free(cols);
    return td_atomic_commit(&af, err);
}
