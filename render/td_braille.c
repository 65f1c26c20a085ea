#include "td_braille.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "td_plot.h"

/* The largest canvas: far beyond any terminal, small enough that no index overflows */
#define MAX_SIDE 4096
#define CELL_BYTES 5
/* data rows kept before dropping the label rows (two braille rows = eight dot rows) */
#define MIN_DATA_ROWS 2
#define MIN_DATA_COLS 8
/* a text run longer than this is cut (wider than any terminal line we draw) */
#define MAX_GLYPHS 512

/* the arms of a box-drawing character: the frame and the legend box are drawn as
 * arm masks first, so that a tick or a legend joint on the frame becomes ┤ ┬ ┼ */
enum { ARM_UP = 1, ARM_DOWN = 2, ARM_LEFT = 4, ARM_RIGHT = 8 };

struct td_canvas {
    int cols, rows;
    bool utf8;
    char (*glyph)[CELL_BYTES]; /* per cell, what td_canvas_cell returns */
    int *color;
    unsigned char *arms;
    /* the dot raster of the data area, one byte of braille bits per cell, with the
     * colour and mark of the last series that drew in the cell */
    unsigned char *dots;
    int *dcolor;
    unsigned char *dmark;
    int dc0, dr0, dcols, drows;
    double xlo, xhi, ylo, yhi;
};

typedef struct {
    char s[CELL_BYTES];
} glyph;

td_canvas *td_canvas_create(int cols, int rows, bool utf8, td_error *err)
{
    if (cols < 20 || rows < 6 || cols > MAX_SIDE || rows > MAX_SIDE) {
        td_fail(err, TD_ERR_INVALID,
                "terminal canvas of %d x %d cells: it needs at least 20 x 6 (and at most %d x %d)", cols, rows,
                MAX_SIDE, MAX_SIDE);
        return NULL;
    }
    size_t n = (size_t)cols * (size_t)rows;
    td_canvas *c = calloc(1, sizeof *c);
    if (c) {
        c->glyph = calloc(n, sizeof *c->glyph);
        c->color = calloc(n, sizeof *c->color);
        c->arms = calloc(n, 1);
        c->dots = calloc(n, 1);
        c->dcolor = calloc(n, sizeof *c->dcolor);
        c->dmark = calloc(n, 1);
    }
    if (!c || !c->glyph || !c->color || !c->arms || !c->dots || !c->dcolor || !c->dmark) {
        td_canvas_free(c);
        td_fail(err, TD_ERR_NOMEM, "out of memory for a %d x %d terminal canvas", cols, rows);
        return NULL;
    }
    c->cols = cols;
    c->rows = rows;
    c->utf8 = utf8;
    for (size_t i = 0; i < n; i++)
        strcpy(c->glyph[i], " ");
    /* until the first plot: the whole canvas inside a one-cell frame, range [0, 1] */
    c->dc0 = 1;
    c->dr0 = 1;
    c->dcols = cols - 2;
    c->drows = rows - 2;
    c->xlo = c->ylo = 0;
    c->xhi = c->yhi = 1;
    return c;
}

void td_canvas_free(td_canvas *c)
{
    if (!c)
        return;
    free(c->glyph);
    free(c->color);
    free(c->arms);
    free(c->dots);
    free(c->dcolor);
    free(c->dmark);
    free(c);
}

int td_canvas_cols(const td_canvas *c) { return c ? c->cols : 0; }
int td_canvas_rows(const td_canvas *c) { return c ? c->rows : 0; }

const char *td_canvas_cell(const td_canvas *c, int col, int row, int *color)
{
    if (color)
        *color = 0;
    if (!c || col < 0 || row < 0 || col >= c->cols || row >= c->rows)
        return "";
    size_t i = (size_t)row * (size_t)c->cols + (size_t)col;
    if (color)
        *color = c->color[i];
    return c->glyph[i];
}

void td_canvas_data_area(const td_canvas *c, int *col0, int *row0, int *cols, int *rows)
{
    if (col0)
        *col0 = c ? c->dc0 : 0;
    if (row0)
        *row0 = c ? c->dr0 : 0;
    if (cols)
        *cols = c ? c->dcols : 0;
    if (rows)
        *rows = c ? c->drows : 0;
}

void td_canvas_range(const td_canvas *c, double *xlo, double *xhi, double *ylo, double *yhi)
{
    if (xlo)
        *xlo = c ? c->xlo : 0;
    if (xhi)
        *xhi = c ? c->xhi : 1;
    if (ylo)
        *ylo = c ? c->ylo : 0;
    if (yhi)
        *yhi = c ? c->yhi : 1;
}

char *td_canvas_text(const td_canvas *c)
{
    if (!c)
        return NULL;
    char *out = malloc((size_t)c->cols * (size_t)c->rows * (CELL_BYTES - 1) + (size_t)c->rows + 1);
    if (!out)
        return NULL;
    size_t len = 0;
    for (int r = 0; r < c->rows; r++) {
        if (r > 0)
            out[len++] = '\n';
        size_t keep = len;
        for (int col = 0; col < c->cols; col++) {
            const char *g = c->glyph[(size_t)r * (size_t)c->cols + (size_t)col];
            size_t n = strlen(g);
            memcpy(out + len, g, n);
            len += n;
            if (!(n == 1 && g[0] == ' '))
                keep = len;
        }
        len = keep; /* trailing spaces trimmed */
    }
    out[len] = '\0';
    return out;
}

/* ---- text: UTF-8 in, one glyph per cell out ---- */

/* The code point at s and the bytes it takes; malformed input gives U+FFFD for one
 * byte. Never reads past a NUL (it is not a continuation byte). */
static int utf8_decode(const unsigned char *s, uint32_t *cp)
{
    unsigned char b = s[0];
    int len;
    uint32_t v, min;
    if (b < 0x80) {
        *cp = b;
        return 1;
    }
    if ((b & 0xE0) == 0xC0) {
        len = 2, v = b & 0x1Fu, min = 0x80;
    } else if ((b & 0xF0) == 0xE0) {
        len = 3, v = b & 0x0Fu, min = 0x800;
    } else if ((b & 0xF8) == 0xF0) {
        len = 4, v = b & 0x07u, min = 0x10000;
    } else {
        *cp = 0xFFFD;
        return 1;
    }
    for (int i = 1; i < len; i++) {
        if ((s[i] & 0xC0) != 0x80) {
            *cp = 0xFFFD;
            return 1;
        }
        v = (v << 6) | (s[i] & 0x3Fu);
    }
    if (v < min || v > 0x10FFFF || (v >= 0xD800 && v <= 0xDFFF))
        v = 0xFFFD;
    *cp = v;
    return len;
}

static void utf8_encode(uint32_t cp, char out[CELL_BYTES])
{
    if (cp < 0x80) {
        out[0] = (char)cp;
        out[1] = '\0';
    } else if (cp < 0x800) {
        out[0] = (char)(0xC0 | (cp >> 6));
        out[1] = (char)(0x80 | (cp & 0x3F));
        out[2] = '\0';
    } else if (cp < 0x10000) {
        out[0] = (char)(0xE0 | (cp >> 12));
        out[1] = (char)(0x80 | ((cp >> 6) & 0x3F));
        out[2] = (char)(0x80 | (cp & 0x3F));
        out[3] = '\0';
    } else {
        out[0] = (char)(0xF0 | (cp >> 18));
        out[1] = (char)(0x80 | ((cp >> 12) & 0x3F));
        out[2] = (char)(0x80 | ((cp >> 6) & 0x3F));
        out[3] = (char)(0x80 | (cp & 0x3F));
        out[4] = '\0';
    }
}

/* ASCII spellings for what labels and tick labels of this program contain: Greek
 * symbols, units (µm, °), the ×10⁻⁷ of exponent tick labels */
static const struct {
    uint32_t cp;
    const char *ascii;
} translit[] = {
    {0x00B0, "deg"}, {0x00B5, "u"}, {0x00B7, "."}, {0x00D7, "x"}, {0x00B1, "+-"}, {0x00A0, " "},
    {0x2010, "-"}, {0x2011, "-"}, {0x2012, "-"}, {0x2013, "-"}, {0x2014, "-"}, {0x2212, "-"},
    {0x2018, "'"}, {0x2019, "'"}, {0x201C, "\""}, {0x201D, "\""}, {0x2022, "o"}, {0x2026, "..."},
    {0x2032, "'"}, {0x2033, "\""}, {0x22C5, "."}, {0x2248, "~"}, {0x2264, "<="}, {0x2265, ">="},
    {0x0393, "Gamma"}, {0x0394, "Delta"}, {0x0398, "Theta"}, {0x039B, "Lambda"}, {0x039E, "Xi"},
    {0x03A0, "Pi"}, {0x03A3, "Sigma"}, {0x03A6, "Phi"}, {0x03A8, "Psi"}, {0x03A9, "Omega"},
    {0x03B1, "alpha"}, {0x03B2, "beta"}, {0x03B3, "gamma"}, {0x03B4, "delta"}, {0x03B5, "eps"},
    {0x03B6, "zeta"}, {0x03B7, "eta"}, {0x03B8, "theta"}, {0x03B9, "iota"}, {0x03BA, "kappa"},
    {0x03BB, "lambda"}, {0x03BC, "mu"}, {0x03BD, "nu"}, {0x03BE, "xi"}, {0x03BF, "o"}, {0x03C0, "pi"},
    {0x03C1, "rho"}, {0x03C2, "sigma"}, {0x03C3, "sigma"}, {0x03C4, "tau"}, {0x03C5, "upsilon"},
    {0x03C6, "phi"}, {0x03C7, "chi"}, {0x03C8, "psi"}, {0x03C9, "omega"}, {0x03D1, "theta"},
    {0x03D5, "phi"}, {0x2126, "Ohm"}, {0x00F7, "/"}, {0x00C6, "AE"}, {0x00E6, "ae"}, {0x00DF, "ss"},
    {0x1E8B, "x'"}, {0x1E8F, "y'"},
};

/* Latin-1 letters without their accents, from U+00C0 ('Poincaré' -> 'Poincare');
 * '*' marks those spelled in the table above (×, ÷, Æ, æ, ß) */
static const char latin1_base[] = "AAAAAA*CEEEEIIIIDNOOOOO*OUUUUYT*aaaaaa*ceeeeiiiidnooooo*ouuuuyty";

/* superscript digits and signs (for exponents): the digit, else 0 */
static char superscript(uint32_t cp)
{
    switch (cp) {
    case 0x2070: return '0';
    case 0x00B9: return '1';
    case 0x00B2: return '2';
    case 0x00B3: return '3';
    case 0x207A: return '+';
    case 0x207B: return '-';
    default: return (char)((cp >= 0x2074 && cp <= 0x2079) ? '4' + (cp - 0x2074) : 0);
    }
}

/* Splits s into display cells, the ASCII fallback spelling everything in 7-bit
 * characters. Stores at most max glyphs; returns how many there would be.
 * Combining marks and control characters are dropped (one cell per glyph is what
 * the layout counts on). */
static int to_glyphs(const char *s, bool utf8, glyph *out, int max)
{
    int n = 0;
    if (!s)
        return 0;
    const unsigned char *p = (const unsigned char *)s;
    bool in_sup = false;
    while (*p) {
        uint32_t cp;
        p += utf8_decode(p, &cp);
        if (cp < 0x20 || cp == 0x7F || (cp >= 0x80 && cp < 0xA0) || (cp >= 0x0300 && cp <= 0x036F) ||
            cp == 0x200B || cp == 0xFEFF) {
            if (cp == '\t' || cp == '\n')
                cp = ' ';
            else
                continue;
        }
        if (utf8) {
            if (n < max)
                utf8_encode(cp, out[n].s);
            n++;
            continue;
        }
        char ascii[8];
        const char *a = ascii;
        char sup = superscript(cp);
        if (cp < 0x80) {
            ascii[0] = (char)cp, ascii[1] = '\0';
        } else if (sup) {
            /* ×10⁻⁷ -> x10^-7: a caret opens a run of superscripts */
            if (in_sup)
                ascii[0] = sup, ascii[1] = '\0';
            else
                ascii[0] = '^', ascii[1] = sup, ascii[2] = '\0';
        } else if (cp >= 0x2080 && cp <= 0x2089) {
            ascii[0] = (char)('0' + (cp - 0x2080)), ascii[1] = '\0';
        } else if (cp >= 0xC0 && cp <= 0xFF && latin1_base[cp - 0xC0] != '*') {
            ascii[0] = latin1_base[cp - 0xC0], ascii[1] = '\0';
        } else if (cp == 0x03BC && ((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z'))) {
            a = "u"; /* the Greek mu as the micro prefix: μm -> um */
        } else {
            a = "?";
            for (size_t i = 0; i < sizeof translit / sizeof translit[0]; i++)
                if (translit[i].cp == cp) {
                    a = translit[i].ascii;
                    break;
                }
        }
        in_sup = sup != 0;
        for (; *a; a++) {
            if (n < max)
                out[n].s[0] = *a, out[n].s[1] = '\0';
            n++;
        }
    }
    return n;
}

/* The glyphs of s cut to at most width cells, an ellipsis marking the cut */
static int fit_glyphs(const char *s, bool utf8, glyph *g, int width)
{
    int n = to_glyphs(s, utf8, g, MAX_GLYPHS);
    if (n > MAX_GLYPHS)
        n = MAX_GLYPHS;
    if (width < 0)
        width = 0;
    if (n <= width)
        return n;
    int ell = utf8 ? 1 : 3;
    if (width <= ell)
        return width;
    n = width - ell;
    if (utf8) {
        strcpy(g[n++].s, "\xE2\x80\xA6");
    } else {
        for (int i = 0; i < 3; i++)
            strcpy(g[n++].s, ".");
    }
    return n;
}

static size_t cell_index(const td_canvas *c, int col, int row)
{
    return (size_t)row * (size_t)c->cols + (size_t)col;
}

static void put_glyphs(td_canvas *c, int col, int row, const glyph *g, int n, int color)
{
    if (row < 0 || row >= c->rows)
        return;
    for (int i = 0; i < n; i++) {
        int x = col + i;
        if (x < 0 || x >= c->cols)
            continue;
        size_t k = cell_index(c, x, row);
        strcpy(c->glyph[k], g[i].s);
        c->color[k] = color;
    }
}

static void put_text(td_canvas *c, int col, int row, const char *s, int width, int color)
{
    glyph g[MAX_GLYPHS];
    int n = fit_glyphs(s, c->utf8, g, width);
    put_glyphs(c, col, row, g, n, color);
}

/* ---- ranges and ticks ---- */

/* ends beyond this are clamped, so that hi - lo and every scale factor stay finite */
#define RANGE_LIMIT (DBL_MAX / 16)

typedef struct {
    double lo, hi;
    bool any;
} extent;

static void extent_add(extent *e, double v)
{
    if (!e->any) {
        e->lo = e->hi = v;
        e->any = true;
    } else {
        if (v < e->lo)
            e->lo = v;
        if (v > e->hi)
            e->hi = v;
    }
}

static double clamp_end(double v)
{
    return v < -RANGE_LIMIT ? -RANGE_LIMIT : (v > RANGE_LIMIT ? RANGE_LIMIT : v);
}

/* A range with room in it: a zero (or float-noise) width opens to 10 % of the value
 * either side, or +-1 around zero, so that a constant signal sits in the middle */
static void open_range(double *lo, double *hi)
{
    double a = clamp_end(*lo), b = clamp_end(*hi);
    if (a > b) {
        double t = a;
        a = b;
        b = t;
    }
    if (b - a <= fmax(fabs(a), fabs(b)) * 1e-12 || b - a < 1e-290) {
        double mid = clamp_end(a * 0.5 + b * 0.5);
        double d = fabs(mid) * 0.1;
        if (!(d > 1e-300))
            d = 1;
        a = clamp_end(mid - d);
        b = clamp_end(mid + d);
    }
    *lo = a;
    *hi = b;
}

typedef struct {
    double lo, hi;            /* before widening */
    bool auto_lo, auto_hi;
} axis_base;

/* The axis range before nice widening: the given (finite) ends, the data's for the rest */
static axis_base base_range(double glo, double ghi, extent e)
{
    axis_base b = {glo, ghi, !isfinite(glo), !isfinite(ghi)};
    if (b.auto_lo)
        b.lo = e.any ? e.lo : (b.auto_hi ? 0 : ghi);
    if (b.auto_hi)
        b.hi = e.any ? e.hi : (b.auto_lo ? 1 : glo);
    if (b.lo > b.hi) {
        double t = b.lo;
        b.lo = b.hi;
        b.hi = t;
        bool f = b.auto_lo;
        b.auto_lo = b.auto_hi;
        b.auto_hi = f;
    }
    open_range(&b.lo, &b.hi);
    return b;
}

/* The ends actually used for a tick target: the data ends widened to ticks, the given
 * ones as they are (the caller zooms) */
static void final_range(axis_base b, int target, double *lo, double *hi)
{
    *lo = b.lo;
    *hi = b.hi;
    if (!b.auto_lo && !b.auto_hi)
        return;
    double nlo = b.lo, nhi = b.hi;
    td_ticks_nice_range(&nlo, &nhi, target, false);
    if (!isfinite(nlo) || !isfinite(nhi) || !(nlo <= b.lo) || !(nhi >= b.hi))
        return;
    if (b.auto_lo)
        *lo = nlo;
    if (b.auto_hi)
        *hi = nhi;
    open_range(lo, hi);
}

/* data -> dot coordinates: x from the left edge, y from the top; dot centres at integers */
static double map_x(const td_canvas *c, double x)
{
    double d = (x - c->xlo) * ((2.0 * c->dcols - 1) / (c->xhi - c->xlo));
    return isfinite(d) ? d : (d > 0 ? 1e300 : -1e300);
}

static double map_y(const td_canvas *c, double y)
{
    double d = (c->yhi - y) * ((4.0 * c->drows - 1) / (c->yhi - c->ylo));
    return isfinite(d) ? d : (d > 0 ? 1e300 : -1e300);
}

/* the column of value v on the x axis (-1 if outside) */
static int x_col(const td_canvas *c, double v)
{
    double d = floor(map_x(c, v) + 0.5);
    if (!(d >= 0 && d < 2.0 * c->dcols))
        return -1;
    return c->dc0 + (int)d / 2;
}

static int y_row(const td_canvas *c, double v)
{
    double d = floor(map_y(c, v) + 0.5);
    if (!(d >= 0 && d < 4.0 * c->drows))
        return -1;
    return c->dr0 + (int)d / 4;
}

typedef struct {
    int n;
    double v[TD_MAX_TICKS];
    int pos[TD_MAX_TICKS];    /* column (x) or row (y) of the tick mark */
    int start[TD_MAX_TICKS];  /* first column of the label */
    int width[TD_MAX_TICKS];  /* 0: label dropped */
    glyph label[TD_MAX_TICKS][24];
} tick_set;

static void label_ticks(const td_canvas *c, const td_ticks *t, tick_set *ts, bool x_axis)
{
    ts->n = 0;
    int n = t->n < 0 ? 0 : (t->n > TD_MAX_TICKS ? TD_MAX_TICKS : t->n);
    for (int i = 0; i < n; i++) {
        double v = t->v[i];
        int pos = x_axis ? x_col(c, v) : y_row(c, v);
        if (!isfinite(v) || pos < 0)
            continue;
        char buf[64];
        td_ticks_label(t, v, buf, sizeof buf);
        buf[sizeof buf - 1] = '\0';
        int k = ts->n++;
        ts->v[k] = v;
        ts->pos[k] = pos;
        ts->width[k] = fit_glyphs(buf, c->utf8, ts->label[k], 24);
        ts->start[k] = 0;
    }
}

/* Centres the x labels on their ticks (shifted in at the canvas edges); false if two
 * would come closer than two blanks */
static bool place_x_labels(const td_canvas *c, tick_set *ts, bool drop)
{
    int prev_end = -3;
    bool ok = true;
    for (int i = 0; i < ts->n; i++) {
        int w = ts->width[i];
        if (w == 0)
            continue;
        int s = ts->pos[i] - w / 2;
        if (s + w > c->cols)
            s = c->cols - w;
        if (s < 0)
            s = 0;
        ts->start[i] = s;
        if (s < prev_end + 3) {
            ok = false;
            if (drop) {
                ts->width[i] = 0;
                continue;
            }
        }
        prev_end = s + w - 1;
    }
    return ok;
}

static bool x_fits(const td_canvas *c, tick_set *ts)
{
    return place_x_labels(c, ts, false);
}

/* The order in which tick targets are tried: the ideal one first, then outwards
 * within [lo, hi] */
static int candidate_targets(int ideal, int lo, int hi, int out[TD_MAX_TICKS])
{
    const int cap = TD_MAX_TICKS - 4;
    lo = lo < 2 ? 2 : (lo > cap ? cap : lo);
    hi = hi < lo ? lo : (hi > cap ? cap : hi);
    ideal = ideal < lo ? lo : (ideal > hi ? hi : ideal);
    int n = 0;
    out[n++] = ideal;
    for (int d = 1; n < hi - lo + 1; d++) {
        if (ideal + d <= hi)
            out[n++] = ideal + d;
        if (ideal - d >= lo)
            out[n++] = ideal - d;
    }
    return n;
}

static bool y_fits(const tick_set *ts)
{
    for (int i = 1; i < ts->n; i++)
        if (abs(ts->pos[i] - ts->pos[i - 1]) < 2)
            return false;
    return true;
}

/* The ticks of one axis for the current data area. Each target in a band around
 * the wanted spacing gives a nice range, and on it the densest ticks whose labels
 * fit; these are scored by the room the range wastes plus a quarter of the log
 * distance of their spacing from the ideal one (10 columns, 4 rows), so that a
 * history ending at 650 ms on a narrow pane gets an axis to 700 rather than 800. */
static void axis_ticks(td_canvas *c, axis_base b, bool x_axis, tick_set *ts)
{
    int size = x_axis ? c->dcols : c->drows, cand[TD_MAX_TICKS];
    int n = x_axis ? candidate_targets(size / 10 + 1, size / 16 + 1, size / 6 + 1, cand)
                   : candidate_targets(size / 4 + 1, size / 6 + 1, size / 3 + 1, cand);
    double ideal = x_axis ? 10 : 4;
    double *lo = x_axis ? &c->xlo : &c->ylo, *hi = x_axis ? &c->xhi : &c->yhi;
    int best_range = 2, best_ticks = 2;
    double best_score = INFINITY;
    td_ticks t;
    for (int i = 0; i < n; i++) {
        final_range(b, cand[i], lo, hi);
        for (int k = cand[i]; k >= 2; k--) {
            td_ticks_linear(*lo, *hi, k, &t);
            label_ticks(c, &t, ts, x_axis);
            if (ts->n < 2 || !(x_axis ? x_fits(c, ts) : y_fits(ts)))
                continue;
            double spacing = size * t.step / (*hi - *lo);
            double score = 1 - (b.hi - b.lo) / (*hi - *lo) + 0.25 * fabs(log(spacing / ideal));
            if (isfinite(score) && score < best_score - 1e-9)
                best_range = cand[i], best_ticks = k, best_score = score;
            break;
        }
    }
    final_range(b, best_range, lo, hi);
    td_ticks_linear(*lo, *hi, best_ticks, &t);
    label_ticks(c, &t, ts, x_axis);
    /* nothing fitted (a tiny area, huge labels): drop the labels that collide */
    if (x_axis) {
        place_x_labels(c, ts, true);
    } else {
        for (int i = 1; i < ts->n; i++)
            for (int j = 0; j < i; j++)
                if (ts->width[j] && abs(ts->pos[j] - ts->pos[i]) < 1)
                    ts->width[i] = 0;
    }
}

/* ---- the dot raster ---- */

static const unsigned char dot_bit[4][2] = {{0x01, 0x08}, {0x02, 0x10}, {0x04, 0x20}, {0x40, 0x80}};

static void set_dot(td_canvas *c, int x, int y, int color, td_mark mark)
{
    if (x < 0 || y < 0 || x >= 2 * c->dcols || y >= 4 * c->drows)
        return;
    size_t k = (size_t)(y >> 2) * (size_t)c->dcols + (size_t)(x >> 1);
    c->dots[k] |= dot_bit[y & 3][x & 1];
    c->dcolor[k] = color;
    c->dmark[k] = (unsigned char)mark;
}

/* the edges of the dot area for clipping: a coordinate inside rounds to a dot */
static void dot_box(const td_canvas *c, double *xmax, double *ymax)
{
    *xmax = 2.0 * c->dcols - 0.5 - 1e-9;
    *ymax = 4.0 * c->drows - 0.5 - 1e-9;
}

/* clips the segment to the dot box; false if nothing is left */
static bool clip(const td_canvas *c, double *x0, double *y0, double *x1, double *y1)
{
    double box[4] = {-0.5, 0.0, -0.5, 0.0};
    dot_box(c, &box[1], &box[3]);
    return td_clip_segment(box, x0, y0, x1, y1, NULL, NULL);
}

static int dot_round(double v, int n)
{
    int i = (int)floor(v + 0.5);
    return i < 0 ? 0 : (i >= n ? n - 1 : i);
}

static void draw_segment(td_canvas *c, double x0, double y0, double x1, double y1, int color)
{
    if (!clip(c, &x0, &y0, &x1, &y1))
        return;
    int w = 2 * c->dcols, h = 4 * c->drows;
    int ax = dot_round(x0, w), ay = dot_round(y0, h), bx = dot_round(x1, w), by = dot_round(y1, h);
    /* Bresenham: every dot column (or row) between the ends gets a dot, so no gaps */
    int dx = abs(bx - ax), sx = ax < bx ? 1 : -1, dy = -abs(by - ay), sy = ay < by ? 1 : -1;
    int e = dx + dy;
    for (;;) {
        set_dot(c, ax, ay, color, TD_MARK_LINE);
        if (ax == bx && ay == by)
            break;
        int e2 = 2 * e;
        if (e2 >= dy) {
            e += dy;
            ax += sx;
        }
        if (e2 <= dx) {
            e += dx;
            ay += sy;
        }
    }
}

static void draw_point(td_canvas *c, double x, double y, int color, td_mark mark)
{
    double xmax, ymax;
    dot_box(c, &xmax, &ymax);
    if (!(x >= -0.5 && x <= xmax && y >= -0.5 && y <= ymax))
        return;
    set_dot(c, dot_round(x, 2 * c->dcols), dot_round(y, 4 * c->drows), color, mark);
}

static bool finite_point(const td_canvas_series *s, int i)
{
    return isfinite(s->x[i]) && isfinite(s->y[i]);
}

static void draw_series(td_canvas *c, const td_canvas_series *s)
{
    if (!s->x || !s->y || s->n <= 0)
        return;
    if (s->mark == TD_MARK_POINTS) {
        for (int i = 0; i < s->n; i++)
            if (finite_point(s, i))
                draw_point(c, map_x(c, s->x[i]), map_y(c, s->y[i]), s->color, TD_MARK_POINTS);
        return;
    }
    bool have_prev = false;
    double px = 0, py = 0;
    for (int i = 0; i < s->n; i++) {
        if (!finite_point(s, i)) {
            have_prev = false;
            continue;
        }
        double x = map_x(c, s->x[i]), y = map_y(c, s->y[i]);
        if (have_prev) {
            draw_segment(c, px, py, x, y, s->color);
        } else if (i + 1 >= s->n || !finite_point(s, i + 1)) {
            draw_point(c, x, y, s->color, TD_MARK_LINE); /* a lone point between gaps still shows */
        }
        px = x, py = y;
        have_prev = true;
    }
}

/* ---- the legend ---- */

static int dots_in(const td_canvas *c, int col0, int row0, int ncols, int nrows)
{
    int sum = 0;
    for (int r = row0; r < row0 + nrows; r++)
        for (int k = col0; k < col0 + ncols; k++)
            sum += __builtin_popcount(c->dots[(size_t)(r - c->dr0) * (size_t)c->dcols + (size_t)(k - c->dc0)]);
    return sum;
}

static void clear_cells(td_canvas *c, int col0, int row0, int ncols, int nrows)
{
    for (int r = row0; r < row0 + nrows; r++)
        for (int k = col0; k < col0 + ncols; k++) {
            size_t i = cell_index(c, k, r);
            strcpy(c->glyph[i], " ");
            c->color[i] = 0;
        }
}

static void draw_legend(td_canvas *c, const td_canvas_series *series, int nseries)
{
    int n = 0, lw = 0;
    for (int i = 0; i < nseries; i++)
        if (series[i].label && series[i].label[0]) {
            int w = to_glyphs(series[i].label, c->utf8, NULL, 0); /* only counts */
            lw = w > lw ? w : lw;
            n++;
        }
    if (n == 0)
        return;
    /* " ── label " plus, when there is room, a line on the two inner sides that
     * joins the frame */
    int max_w = c->dcols * 3 / 5;
    bool border = n + 1 <= c->drows / 2;
    if (!border && n > c->drows / 3)
        return;
    int fixed = 5 + (border ? 1 : 0), want = lw < 6 ? lw : 6;
    if (lw > max_w - fixed)
        lw = max_w - fixed;
    if (lw < want)
        return;
    int cw = lw + 5, w = cw + (border ? 1 : 0), h = n + (border ? 1 : 0);
    int left = c->dc0, right = c->dc0 + c->dcols - w, top = c->dr0, bottom = c->dr0 + c->drows - h;
    /* the right-hand corner covering the fewer dots; top right first on a tie,
     * where the eye looks for it. The left corners are not used: there the
     * box would sit on the y axis, its ticks and the start of the data */
    const int corner_col[4] = {right, left, right, left}, corner_row[4] = {top, top, bottom, bottom};
    int best = 0, best_dots = -1;
    for (int k = 0; k < 4; k += 2) {
        int d = dots_in(c, corner_col[k], corner_row[k], w, h);
        if (best_dots < 0 || d < best_dots)
            best = k, best_dots = d;
    }
    bool on_right = best == 0 || best == 2, on_top = best < 2;
    int col0 = corner_col[best], row0 = corner_row[best];
    clear_cells(c, col0, row0, w, h);
    int ccol = col0 + (border && on_right ? 1 : 0), crow = row0 + (border && !on_top ? 1 : 0);
    int row = crow;
    for (int i = 0; i < nseries; i++) {
        const td_canvas_series *s = &series[i];
        if (!s->label || !s->label[0])
            continue;
        const char *mark = s->mark == TD_MARK_POINTS ? (c->utf8 ? "\xE2\x80\xA2\xE2\x80\xA2" : "oo")
                                                     : (c->utf8 ? "\xE2\x94\x80\xE2\x94\x80" : "--");
        put_text(c, ccol + 1, row, mark, 2, s->color);
        put_text(c, ccol + 4, row, s->label, lw, 0);
        row++;
    }
    if (!border)
        return;
    /* the inner vertical and horizontal lines, and their joints with the frame */
    int vcol = on_right ? col0 : col0 + w - 1, hrow = on_top ? row0 + h - 1 : row0;
    int frame_row = on_top ? c->dr0 - 1 : c->dr0 + c->drows, frame_col = on_right ? c->dc0 + c->dcols : c->dc0 - 1;
    for (int r = crow; r < crow + n; r++)
        c->arms[cell_index(c, vcol, r)] |= ARM_UP | ARM_DOWN;
    for (int k = ccol; k < ccol + cw; k++)
        c->arms[cell_index(c, k, hrow)] |= ARM_LEFT | ARM_RIGHT;
    c->arms[cell_index(c, vcol, hrow)] |= (on_top ? ARM_UP : ARM_DOWN) | (on_right ? ARM_RIGHT : ARM_LEFT);
    c->arms[cell_index(c, vcol, frame_row)] |= on_top ? ARM_DOWN : ARM_UP;
    c->arms[cell_index(c, frame_col, hrow)] |= on_right ? ARM_LEFT : ARM_RIGHT;
}

/* ---- composition ---- */

static const char *box_char(unsigned arms, bool utf8)
{
    bool h = arms & (ARM_LEFT | ARM_RIGHT), v = arms & (ARM_UP | ARM_DOWN);
    if (!utf8)
        return h && v ? "+" : (h ? "-" : "|");
    switch (arms) {
    case ARM_LEFT | ARM_RIGHT: return "\xE2\x94\x80";            /* ─ */
    case ARM_UP | ARM_DOWN: return "\xE2\x94\x82";               /* │ */
    case ARM_DOWN | ARM_RIGHT: return "\xE2\x94\x8C";            /* ┌ */
    case ARM_DOWN | ARM_LEFT: return "\xE2\x94\x90";             /* ┐ */
    case ARM_UP | ARM_RIGHT: return "\xE2\x94\x94";              /* └ */
    case ARM_UP | ARM_LEFT: return "\xE2\x94\x98";               /* ┘ */
    case ARM_UP | ARM_DOWN | ARM_RIGHT: return "\xE2\x94\x9C";   /* ├ */
    case ARM_UP | ARM_DOWN | ARM_LEFT: return "\xE2\x94\xA4";    /* ┤ */
    case ARM_LEFT | ARM_RIGHT | ARM_DOWN: return "\xE2\x94\xAC"; /* ┬ */
    case ARM_LEFT | ARM_RIGHT | ARM_UP: return "\xE2\x94\xB4";   /* ┴ */
    case ARM_UP | ARM_DOWN | ARM_LEFT | ARM_RIGHT: return "\xE2\x94\xBC"; /* ┼ */
    default: return h ? "\xE2\x94\x80" : "\xE2\x94\x82";
    }
}

static void compose_data(td_canvas *c)
{
    static const char density[9] = {' ', '.', '.', ':', ':', '*', '*', '#', '#'};
    for (int r = 0; r < c->drows; r++)
        for (int k = 0; k < c->dcols; k++) {
            size_t d = (size_t)r * (size_t)c->dcols + (size_t)k, i = cell_index(c, c->dc0 + k, c->dr0 + r);
            unsigned bits = c->dots[d];
            if (!bits)
                continue;
            if (c->utf8) {
                utf8_encode(0x2800u + bits, c->glyph[i]);
            } else {
                c->glyph[i][0] = (char)(c->dmark[d] == TD_MARK_POINTS ? 'o' : density[__builtin_popcount(bits)]);
                c->glyph[i][1] = '\0';
            }
            c->color[i] = c->dcolor[d];
        }
}

static void clear(td_canvas *c)
{
    size_t n = (size_t)c->cols * (size_t)c->rows;
    for (size_t i = 0; i < n; i++)
        strcpy(c->glyph[i], " ");
    memset(c->color, 0, n * sizeof *c->color);
    memset(c->arms, 0, n);
    memset(c->dots, 0, n);
    memset(c->dcolor, 0, n * sizeof *c->dcolor);
    memset(c->dmark, 0, n);
}

static bool nonempty(const char *s) { return s && s[0]; }

void td_canvas_plot(td_canvas *c, const td_canvas_axes *axes, const td_canvas_series *series, int nseries)
{
    if (!c)
        return;
    static const td_canvas_axes no_axes = {NULL, NULL, NULL, NAN, NAN, NAN, NAN, false, 0};
    if (!axes)
        axes = &no_axes;
    if (!series || nseries < 0)
        nseries = 0;
    clear(c);

    /* rows: [title] [y label] frame, data, frame, x tick labels, [x label]; on a
     * short canvas the label rows go first, the data keeps at least two rows */
    bool has_title = nonempty(axes->title), has_yl = nonempty(axes->ylabel), has_xl = nonempty(axes->xlabel);
    bool has_xt = true;
    for (;;) {
        int drows = c->rows - 2 - has_title - has_yl - has_xl - has_xt;
        if (drows >= MIN_DATA_ROWS)
            break;
        if (has_yl)
            has_yl = false;
        else if (has_xl)
            has_xl = false;
        else if (has_title)
            has_title = false;
        else
            has_xt = false;
    }
    int r = 0;
    int title_row = has_title ? r++ : -1, yl_row = has_yl ? r++ : -1, top = r++;
    c->dr0 = r;
    c->drows = c->rows - 2 - has_title - has_yl - has_xl - has_xt;
    r += c->drows;
    int bottom = r++, xt_row = has_xt ? r++ : -1, xl_row = has_xl ? r++ : -1;

    /* the data extents: a zoomed axis limits the other's auto range to what is in view */
    bool x_given = isfinite(axes->xlo) && isfinite(axes->xhi);
    bool y_given = isfinite(axes->ylo) && isfinite(axes->yhi);
    double gx0 = fmin(axes->xlo, axes->xhi), gx1 = fmax(axes->xlo, axes->xhi);
    double gy0 = fmin(axes->ylo, axes->yhi), gy1 = fmax(axes->ylo, axes->yhi);
    extent ex = {0, 0, false}, ey = {0, 0, false};
    bool any = false;
    for (int s = 0; s < nseries; s++) {
        const td_canvas_series *ser = &series[s];
        if (!ser->x || !ser->y)
            continue;
        for (int i = 0; i < ser->n; i++) {
            double x = ser->x[i], y = ser->y[i];
            if (!isfinite(x) || !isfinite(y))
                continue;
            any = true;
            if (!y_given || (y >= gy0 && y <= gy1))
                extent_add(&ex, x);
            if (!x_given || (x >= gx0 && x <= gx1))
                extent_add(&ey, y);
        }
    }
    axis_base bx = base_range(axes->xlo, axes->xhi, ex), by = base_range(axes->ylo, axes->yhi, ey);

    /* y ticks first: their widest label sets the left margin, which sets the width
     * that the x ticks have */
    tick_set yt, xt;
    c->dc0 = 1;
    c->dcols = c->cols - 2;
    axis_ticks(c, by, false, &yt);
    int margin = 0;
    for (int i = 0; i < yt.n; i++)
        margin = yt.width[i] > margin ? yt.width[i] : margin;
    int max_margin = c->cols - 2 - MIN_DATA_COLS;
    if (axes->min_margin > margin)
        margin = axes->min_margin < max_margin ? axes->min_margin : max_margin;
    if (margin > max_margin) {
        margin = max_margin;
        for (int i = 0; i < yt.n; i++)
            if (yt.width[i] > margin)
                yt.width[i] = 0;
    }
    /* room on the right for half of the last x label, which is centred on its tick */
    int rmargin = 0;
    for (int pass = 0; pass < 2; pass++) {
        c->dc0 = margin + 1;
        c->dcols = c->cols - margin - 2 - rmargin;
        axis_ticks(c, bx, true, &xt);
        if (pass == 1 || xt.n == 0)
            break;
        int last = xt.n - 1;
        int over = xt.pos[last] - xt.width[last] / 2 + xt.width[last] - c->cols;
        if (over <= 0)
            break;
        rmargin = over < c->cols - margin - 2 - MIN_DATA_COLS ? over : 0;
        if (rmargin == 0)
            break;
    }
    /* (the y ticks depend on the rows only: they stand as placed) */
    int lcol = c->dc0 - 1, rcol = c->dc0 + c->dcols;

    for (int s = 0; s < nseries; s++)
        draw_series(c, &series[s]);
    compose_data(c);
    if (!any)
        put_text(c, c->dc0 + (c->dcols - 7) / 2, c->dr0 + (c->drows - 1) / 2, "no data", c->dcols, 0);
    else if (axes->legend)
        draw_legend(c, series, nseries);

    /* the frame, with tick marks pointing out at their labels */
    for (int k = lcol; k <= rcol; k++) {
        c->arms[cell_index(c, k, top)] |= (k > lcol ? ARM_LEFT : 0) | (k < rcol ? ARM_RIGHT : 0);
        c->arms[cell_index(c, k, bottom)] |= (k > lcol ? ARM_LEFT : 0) | (k < rcol ? ARM_RIGHT : 0);
    }
    c->arms[cell_index(c, lcol, top)] |= ARM_DOWN;
    c->arms[cell_index(c, rcol, top)] |= ARM_DOWN;
    c->arms[cell_index(c, lcol, bottom)] |= ARM_UP;
    c->arms[cell_index(c, rcol, bottom)] |= ARM_UP;
    for (int k = top + 1; k < bottom; k++) {
        c->arms[cell_index(c, lcol, k)] |= ARM_UP | ARM_DOWN;
        c->arms[cell_index(c, rcol, k)] |= ARM_UP | ARM_DOWN;
    }
    for (int i = 0; i < yt.n; i++)
        c->arms[cell_index(c, lcol, yt.pos[i])] |= ARM_LEFT;
    for (int i = 0; i < xt.n; i++)
        c->arms[cell_index(c, xt.pos[i], bottom)] |= ARM_DOWN;
    size_t ncells = (size_t)c->cols * (size_t)c->rows;
    for (size_t i = 0; i < ncells; i++)
        if (c->arms[i]) {
            strcpy(c->glyph[i], box_char(c->arms[i], c->utf8));
            c->color[i] = 0;
        }

    /* the labels around it */
    for (int i = 0; i < yt.n; i++)
        if (yt.width[i])
            put_glyphs(c, lcol - yt.width[i], yt.pos[i], yt.label[i], yt.width[i], 0);
    if (xt_row >= 0)
        for (int i = 0; i < xt.n; i++)
            if (xt.width[i])
                put_glyphs(c, xt.start[i], xt_row, xt.label[i], xt.width[i], 0);
    glyph g[MAX_GLYPHS];
    if (title_row >= 0) {
        int n = fit_glyphs(axes->title, c->utf8, g, c->cols);
        put_glyphs(c, (c->cols - n) / 2, title_row, g, n, 0);
    }
    if (yl_row >= 0) {
        int n = fit_glyphs(axes->ylabel, c->utf8, g, c->cols);
        put_glyphs(c, 0, yl_row, g, n, 0);
    }
    if (xl_row >= 0) {
        int n = fit_glyphs(axes->xlabel, c->utf8, g, c->cols);
        int s = c->dc0 + (c->dcols - n) / 2;
        if (s + n > c->cols)
            s = c->cols - n;
        put_glyphs(c, s < 0 ? 0 : s, xl_row, g, n, 0);
    }
}

bool td_canvas_locate(const td_canvas *c, double x, double y, int *col, int *row)
{
    if (!c || !isfinite(x) || !isfinite(y))
        return false;
    int k = x_col(c, x), r = y_row(c, y);
    if (k < 0 || r < 0)
        return false;
    if (col)
        *col = k;
    if (row)
        *row = r;
    return true;
}
