/* The figure engine: layout (panel grid, aligned data rectangles, margins
 * from the measured labels), axes, series, legend, colour bar, and the
 * files (PNG, SVG, PDF from the one drawing path; CSV beside them).
 *
 * All coordinates reach Cairo through frac() and the segment clipper, so
 * NaN, infinities or 1e300 never do: Cairo's 24.8 fixed point would turn
 * them into garbage strokes, not errors. */
#include "td_plot.h"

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

/* sizes in points */
#define FS_TICK 9.0
#define FS_LABEL 10.0
#define FS_PANEL_TITLE 10.5
#define FS_TITLE 12.0
#define FS_LEGEND 9.0
#define FS_NOTE 10.0
#define TICK_LEN 3.5
#define MINOR_LEN 2.0
#define TICK_GAP 2.5  /* tick to its label */
#define LABEL_GAP 5.0 /* tick labels to the axis label */
#define PAD 8.0       /* panel edge to its outermost text */
#define SHARED_GAP 7.0
#define FRAME_W 0.8
#define TICK_W 0.7
#define LINE_W 1.3
#define MARKER_D 2.8
#define STEM_W 1.0
#define CB_W 10.0
#define CB_GAP 10.0
#define MIN_RECT 16.0
#define MAX_PAGE_PT 100000.0
#define MAX_GRID 64
#define DEFAULT_DPI 150.0
#define MAX_PIXELS 32767 /* Cairo's image surface limit */

/* the legend's occupancy grid over the data rectangle */
#define GX 64
#define GY 48

typedef struct {
    double lo, hi;  /* the axis runs from lo (left or bottom) to hi; lo > hi is a reversed axis */
    double l0, l1;  /* log10 of lo and hi, for log axes */
    bool log;
    td_ticks ticks;
    char labels[TD_MAX_TICKS][96];
    double label_w, label_asc, label_desc; /* the largest tick label */
    double first_w, last_w;                /* of the labels at the ends (overhang) */
    /* very large or small values: ticks labelled as multiples of 10^factor,
     * which goes into the axis label ("F (10^{9} N)") */
    bool scaled;
    int factor;
    char text[600]; /* the axis label as drawn */
} axis;

typedef struct {
    double lo, hi;
    bool any;
} span;

typedef struct {
    const td_panel *p;
    int row, col;
    bool fills;    /* image_fills_panel */
    bool x_labels; /* x tick labels and x label drawn */
    bool has_data, has_y2;
    axis x, y, y2;
    double ml, mr, mt, mb; /* margins wanted around the data rectangle */
    double rx, ry, rw, rh; /* the data rectangle */
    double cx, cy, cw, ch; /* the cell (for panels filled by an image) */
    double cb_w;           /* colour bar width beyond its gap; 0: none */
    double headroom;       /* fraction of the height kept free of data at the top, for the legend */
} pstate;

/* ---- small helpers ---- */

static bool finite_pos(double v)
{
    return isfinite(v) && v > 0;
}

static bool value_ok(double v, bool log)
{
    return isfinite(v) && (!log || v > 0);
}

static void span_add(span *s, double v)
{
    if (!s->any) {
        s->lo = s->hi = v;
        s->any = true;
    } else {
        if (v < s->lo)
            s->lo = v;
        if (v > s->hi)
            s->hi = v;
    }
}

static double clampd(double v, double lo, double hi)
{
    if (!(v >= lo)) /* NaN too */
        return lo;
    return v > hi ? hi : v;
}

/* position of v along the axis, 0 at lo and 1 at hi, bounded so that it
 * can become a device coordinate; v must be value_ok */
static double frac(const axis *a, double v)
{
    double u;
    if (a->log)
        u = (log10(v) - a->l0) / (a->l1 - a->l0);
    else
        u = (v / 2 - a->lo / 2) / (a->hi / 2 - a->lo / 2); /* halves: no overflow near DBL_MAX */
    if (!(u > -1e6))
        return -1e6;
    return u > 1e6 ? 1e6 : u;
}

static bool axis_has(const axis *a, double v)
{
    double mn = fmin(a->lo, a->hi), mx = fmax(a->lo, a->hi);
    double tol = a->log ? 0 : (mx / 2 - mn / 2) * 2e-9;
    return v >= mn - tol && v <= mx + tol;
}

static void grid_of(const td_figure *f, int *rows, int *cols)
{
    int r = f->rows, c = f->cols, n = f->npanels > 0 ? f->npanels : 1;
    if (r <= 0 && c <= 0) {
        r = n;
        c = 1;
    } else if (r <= 0)
        r = (n + c - 1) / c;
    else if (c <= 0)
        c = (n + r - 1) / r;
    *rows = r;
    *cols = c;
}

void td_plot_page_size(const td_figure *f, double *width_pt, double *height_pt)
{
    int rows = 1, cols = 1;
    if (f) {
        grid_of(f, &rows, &cols);
        if (rows < 1 || rows > MAX_GRID)
            rows = 1;
        if (cols < 1 || cols > MAX_GRID)
            cols = 1;
    }
    /* one panel is a 3:2 slide or column figure; stacked histories get
     * shorter panels (3 rows: 480 x 570, each data area about 140 pt) */
    double w = 480 + 200 * (cols - 1), h = 320 + 125 * (rows - 1);
    if (f && finite_pos(f->width_pt) && f->width_pt <= MAX_PAGE_PT)
        w = f->width_pt;
    if (f && finite_pos(f->height_pt) && f->height_pt <= MAX_PAGE_PT)
        h = f->height_pt;
    if (width_pt)
        *width_pt = w;
    if (height_pt)
        *height_pt = h;
}

/* ---- validation: every error is found before anything is drawn ---- */

static td_status check_axis(const td_axis *a, int k, const char *name, td_error *err)
{
    if (isinf(a->lo) || isinf(a->hi))
        return td_fail(err, TD_ERR_INVALID,
                       "panel %d: the %s axis limits are %g .. %g; give finite limits, or NAN for a limit "
                       "from the data",
                       k, name, a->lo, a->hi);
    if (a->log && ((!isnan(a->lo) && a->lo <= 0) || (!isnan(a->hi) && a->hi <= 0)))
        return td_fail(err, TD_ERR_INVALID,
                       "panel %d: the %s axis is logarithmic but its limits are %g .. %g; give positive "
                       "limits, or NAN for a limit from the data",
                       k, name, a->lo, a->hi);
    return TD_OK;
}

static td_status validate(const td_figure *f, td_error *err)
{
    if (!f)
        return td_fail(err, TD_ERR_INVALID, "no figure given (NULL)");
    if (f->npanels <= 0 || !f->panels)
        return td_fail(err, TD_ERR_INVALID,
                       "the figure has no panels (npanels = %d, panels %s); give at least one panel", f->npanels,
                       f->panels ? "set" : "NULL");
    if (f->rows < 0 || f->cols < 0 || f->rows > MAX_GRID || f->cols > MAX_GRID)
        return td_fail(err, TD_ERR_INVALID, "the panel grid is %d x %d; rows and cols must be 0 .. %d (0, 0: "
                       "one column)", f->rows, f->cols, MAX_GRID);
    int rows, cols;
    grid_of(f, &rows, &cols);
    if (rows > MAX_GRID || cols > MAX_GRID || (long)rows * cols < f->npanels)
        return td_fail(err, TD_ERR_INVALID,
                       "a grid of %d x %d panels cannot hold the figure's %d panels; give rows x cols >= npanels "
                       "(at most %d each way)",
                       rows, cols, f->npanels, MAX_GRID);
    if (isnan(f->width_pt) || isnan(f->height_pt) || f->width_pt < 0 || f->height_pt < 0 ||
        f->width_pt > MAX_PAGE_PT || f->height_pt > MAX_PAGE_PT)
        return td_fail(err, TD_ERR_INVALID, "the page size is %g x %g pt; give 0 (default) or 1 .. %g pt",
                       f->width_pt, f->height_pt, MAX_PAGE_PT);
    for (int k = 0; k < f->npanels; k++) {
        const td_panel *p = &f->panels[k];
        if (p->nseries < 0 || (p->nseries > 0 && !p->series))
            return td_fail(err, TD_ERR_INVALID, "panel %d: nseries is %d with series %s; give nseries >= 0 and "
                           "the series array", k + 1, p->nseries, p->series ? "set" : "NULL");
        td_status st;
        if ((st = check_axis(&p->x, k + 1, "x", err)) != TD_OK ||
            (st = check_axis(&p->y, k + 1, "y", err)) != TD_OK ||
            (st = check_axis(&p->y2, k + 1, "right y", err)) != TD_OK)
            return st;
        for (int j = 0; j < p->nseries; j++) {
            const td_series *s = &p->series[j];
            if (s->kind != TD_SERIES_LINE && s->kind != TD_SERIES_SCATTER && s->kind != TD_SERIES_STEM)
                return td_fail(err, TD_ERR_INVALID, "panel %d, series %d: kind is %d; use TD_SERIES_LINE, "
                               "TD_SERIES_SCATTER or TD_SERIES_STEM", k + 1, j + 1, (int)s->kind);
            if (s->axis != 0 && s->axis != 1)
                return td_fail(err, TD_ERR_INVALID, "panel %d, series %d: axis is %d; use 0 (left y axis) or 1 "
                               "(right y axis)", k + 1, j + 1, s->axis);
        }
    }
    return TD_OK;
}

/* ---- ranges and ticks ---- */

static bool series_usable(const td_series *s)
{
    return s->x && s->y && s->n > 0;
}

static const td_axis *yspec(const td_panel *p, int which)
{
    return which ? &p->y2 : &p->y;
}

/* x range of the drawable points */
static span x_data(const td_panel *p, bool xlog)
{
    span s = {0, 0, false};
    for (int j = 0; j < p->nseries; j++) {
        const td_series *se = &p->series[j];
        if (!series_usable(se))
            continue;
        bool ylog = yspec(p, se->axis)->log;
        for (int i = 0; i < se->n; i++)
            if (value_ok(se->x[i], xlog) && value_ok(se->y[i], ylog))
                span_add(&s, se->x[i]);
    }
    return s;
}

/* y range of one axis over the points whose x is visible */
static span y_data(const td_panel *p, int which, const axis *x)
{
    span s = {0, 0, false};
    bool ylog = yspec(p, which)->log;
    for (int j = 0; j < p->nseries; j++) {
        const td_series *se = &p->series[j];
        if (se->axis != which || !series_usable(se))
            continue;
        bool any = false;
        for (int i = 0; i < se->n; i++)
            if (value_ok(se->x[i], x->log) && value_ok(se->y[i], ylog) && axis_has(x, se->x[i])) {
                span_add(&s, se->y[i]);
                any = true;
            }
        if (any && se->kind == TD_SERIES_STEM && !ylog)
            span_add(&s, 0); /* stems stand on zero */
    }
    return s;
}

static bool degenerate(double lo, double hi)
{
    double d = fabs(hi / 2 - lo / 2) * 2;
    return !(d >= 1e-303) || d <= fmax(fabs(lo), fabs(hi)) * 1e-10;
}

/* the axis range: explicit ends kept, the others from the data widened to
 * nice ticks; never degenerate, never non-finite */
static void resolve_range(axis *a, double elo, double ehi, span data, bool log, int target)
{
    a->log = log;
    double lo, hi;
    if (!isnan(elo) && !isnan(ehi)) {
        lo = elo;
        hi = ehi;
        bool bad = log ? !(fmax(lo, hi) > fmin(lo, hi) * (1 + 1e-10)) : degenerate(lo, hi);
        if (bad) {
            td_ticks_nice_range(&lo, &hi, target, log);
        }
    } else {
        double dlo = data.any ? data.lo : (log ? 1 : 0), dhi = data.any ? data.hi : (log ? 10 : 1);
        lo = isnan(elo) ? dlo : elo;
        hi = isnan(ehi) ? dhi : ehi;
        if (lo > hi) { /* one explicit end beyond all the data: a range from that end */
            if (!isnan(elo))
                hi = lo;
            else
                lo = hi;
        }
        td_ticks_nice_range(&lo, &hi, target, log);
        double nlo = lo, nhi = hi;
        if (!isnan(elo))
            lo = elo;
        if (!isnan(ehi))
            hi = ehi;
        if (!(hi > lo) || (log ? !(hi > lo * (1 + 1e-10)) : degenerate(lo, hi))) {
            lo = nlo;
            hi = nhi;
        }
    }
    if (log) {
        if (!finite_pos(lo))
            lo = 1;
        if (!finite_pos(hi) || hi == lo)
            hi = lo * 10;
        a->l0 = log10(lo);
        a->l1 = log10(hi);
        if (!(fabs(a->l1 - a->l0) > 1e-12)) {
            lo = 1;
            hi = 10;
            a->l0 = 0;
            a->l1 = 1;
        }
    } else if (!isfinite(lo) || !isfinite(hi) || degenerate(lo, hi)) {
        lo = 0;
        hi = 1;
    }
    a->lo = lo;
    a->hi = hi;
}

static int exponent_of(double v)
{
    int e = (int)floor(log10(fabs(v)));
    double m = fabs(v) / pow(10.0, e);
    if (m >= 10 * (1 - 1e-12))
        e++;
    else if (m < 1 - 1e-12)
        e--;
    return e;
}

/* v x 10^e, exact-operand style: 10^|e| is exact up to 10^22 */
static double scale10(double v, int e)
{
    return e >= 0 ? v * pow(10.0, e) : v / pow(10.0, -e);
}

static void make_ticks(cairo_t *cr, axis *a, int target)
{
    double mn = fmin(a->lo, a->hi), mx = fmax(a->lo, a->hi);
    td_ticks t;
    if (a->log)
        td_ticks_log(mn, mx, target, &t);
    else
        td_ticks_linear(mn, mx, target, &t);
    /* keep the ticks on the axis (a degenerate explicit range may give others) */
    int n = 0;
    for (int i = 0; i < t.n; i++)
        if (axis_has(a, t.v[i]))
            t.v[n++] = t.v[i];
    t.n = n;
    a->ticks = t;
    a->label_w = a->label_asc = a->label_desc = a->first_w = a->last_w = 0;
    /* one factor for the axis reads better than 10^e on every tick */
    td_ticks shown = t;
    a->scaled = false;
    double mag = 0;
    for (int i = 0; i < t.n; i++)
        mag = fmax(mag, fabs(t.v[i]));
    if (!a->log && t.exponent && mag > 0 && t.step > 0) {
        int e = exponent_of(mag), es = exponent_of(t.step);
        double sm = t.step / pow(10.0, es);
        for (int i = 0; i < t.n; i++)
            shown.v[i] = scale10(t.v[i], -e);
        shown.step = scale10(t.step, -e);
        shown.exponent = false;
        int dec = e - es + (fabs(sm - 2.5) < 1e-6 ? 1 : 0);
        shown.decimals = dec > 0 ? dec : 0;
        a->scaled = true;
        a->factor = e;
    }
    for (int i = 0; i < t.n; i++) {
        td_ticks_label_markup(&shown, shown.v[i], a->labels[i], sizeof a->labels[i]);
        td_text_extent e;
        td_text_measure(cr, a->labels[i], FS_TICK, &e);
        a->label_w = fmax(a->label_w, e.width);
        a->label_asc = fmax(a->label_asc, e.ascent);
        a->label_desc = fmax(a->label_desc, e.descent);
        if (i == 0)
            a->first_w = e.width;
        a->last_w = e.width;
    }
}

/* the smallest distance in points between neighbouring ticks */
static double tick_spacing(const axis *a, double length)
{
    double best = INFINITY;
    for (int i = 1; i < a->ticks.n; i++) {
        double d = fabs(frac(a, a->ticks.v[i]) - frac(a, a->ticks.v[i - 1])) * length;
        if (d < best)
            best = d;
    }
    return best;
}

/* tick intervals wanted along an axis of len points */
static int x_target(double len)
{
    int t = (int)lround(len / 65);
    return t < 2 ? 2 : t > 10 ? 10 : t;
}

static int y_target(double len)
{
    int t = (int)lround(len / 38);
    return t < 2 ? 2 : t > 8 ? 8 : t;
}

/* the axis label as drawn: with the factor of scaled tick labels put in
 * front of the unit, "F_{m} (N)" -> "F_{m} (10^{9} N)", or appended */
static void axis_text(axis *a, const char *label)
{
    const char *l = label ? label : "";
    if (!a->scaled) {
        snprintf(a->text, sizeof a->text, "%s", l);
        return;
    }
    char f[48];
    snprintf(f, sizeof f, "10^{%s%d}", a->factor < 0 ? "\xe2\x88\x92" : "", abs(a->factor));
    size_t n = strlen(l);
    while (n > 0 && l[n - 1] == ' ')
        n--;
    const char *open = NULL;
    if (n > 0 && l[n - 1] == ')')
        for (const char *c = l; c < l + n - 1; c++)
            if (*c == '(')
                open = c;
    if (open)
        snprintf(a->text, sizeof a->text, "%.*s%s %s", (int)(open + 1 - l), l, f, open + 1);
    else if (n > 0)
        snprintf(a->text, sizeof a->text, "%.*s (\xc3\x97%s)", (int)n, l, f);
    else
        snprintf(a->text, sizeof a->text, "\xc3\x97%s", f);
}

/* fewer ticks until the labels stand apart */
static void fit_ticks(cairo_t *cr, axis *a, double length, bool horizontal, const char *label)
{
    int target = horizontal ? x_target(length) : y_target(length);
    make_ticks(cr, a, target);
    while (target > 2 && a->ticks.n > 2) {
        double need = horizontal ? a->label_w + 8 : (a->label_asc + a->label_desc) * 1.8;
        if (tick_spacing(a, length) >= need)
            break;
        make_ticks(cr, a, --target);
    }
    axis_text(a, label);
}

/* raises the top of a data span so that the data keep below 1 - h of the axis */
static void lift(span *sp, bool log, double h)
{
    if (!sp->any || !(sp->hi > sp->lo))
        return;
    double nh;
    if (log)
        nh = pow(10.0, log10(sp->lo) + (log10(sp->hi) - log10(sp->lo)) / (1 - h));
    else
        nh = sp->lo + 2 * ((sp->hi / 2 - sp->lo / 2) / (1 - h));
    if (isfinite(nh) && nh > sp->hi)
        sp->hi = nh;
}

static bool is_bottom(const td_figure *f, int k, int cols)
{
    return k + cols >= f->npanels;
}

/* ranges of every panel (shared x columns together), for data areas of the
 * given sizes */
static void compute_ranges(const td_figure *f, pstate *ps, int cols, const double *len_x, const double *len_y)
{
    for (int k = 0; k < f->npanels; k++) {
        pstate *s = &ps[k];
        const td_panel *p = s->p;
        if (s->fills)
            continue;
        bool xlog = p->x.log;
        double elo = p->x.lo, ehi = p->x.hi;
        span xs = x_data(p, xlog);
        if (f->share_x) {
            /* one x axis per column: the bottom panel's scale, the union of the data, explicit limits of any */
            int bottom = k;
            while (bottom + cols < f->npanels)
                bottom += cols;
            xlog = f->panels[bottom].x.log;
            xs.any = false;
            bool have_lo = false, have_hi = false;
            for (int q = s->col; q < f->npanels; q += cols) {
                if (ps[q].fills)
                    continue;
                const td_panel *pq = &f->panels[q];
                span sq = x_data(pq, xlog);
                if (sq.any) {
                    span_add(&xs, sq.lo);
                    span_add(&xs, sq.hi);
                }
                if (!have_lo && !isnan(pq->x.lo) && (!xlog || pq->x.lo > 0)) {
                    elo = pq->x.lo;
                    have_lo = true;
                }
                if (!have_hi && !isnan(pq->x.hi) && (!xlog || pq->x.hi > 0)) {
                    ehi = pq->x.hi;
                    have_hi = true;
                }
            }
            if (!have_lo)
                elo = NAN;
            if (!have_hi)
                ehi = NAN;
        }
        resolve_range(&s->x, elo, ehi, xs, xlog, x_target(len_x[k]));
        span y0s = y_data(p, 0, &s->x), y1s = y_data(p, 1, &s->x);
        if (s->headroom > 0) {
            if (isnan(p->y.hi))
                lift(&y0s, p->y.log, s->headroom);
            if (isnan(p->y2.hi))
                lift(&y1s, p->y2.log, s->headroom);
        }
        resolve_range(&s->y, p->y.lo, p->y.hi, y0s, p->y.log, y_target(len_y[k]));
        resolve_range(&s->y2, p->y2.lo, p->y2.hi, y1s, p->y2.log, y_target(len_y[k]));
        s->has_data = y0s.any || y1s.any;
        s->has_y2 = false;
        for (int j = 0; j < p->nseries; j++)
            if (p->series[j].axis == 1)
                s->has_y2 = true;
    }
}

/* ---- layout ---- */

static double text_h(cairo_t *cr, const char *markup, double size)
{
    if (!markup || !*markup)
        return 0;
    td_text_extent e;
    td_text_measure(cr, markup, size, &e);
    return e.ascent + e.descent;
}

static bool has_text(const char *s)
{
    return s && *s;
}

static void panel_margins(cairo_t *cr, const td_figure *f, pstate *s, double est_h)
{
    const td_panel *p = s->p;
    double ylab = text_h(cr, s->y.text, FS_LABEL);
    s->ml = PAD + (ylab > 0 ? ylab + LABEL_GAP : 0) + s->y.label_w + TICK_GAP + TICK_LEN;
    if (s->x_labels) /* the first x tick label reaches left of the frame */
        s->ml = fmax(s->ml, PAD + s->x.first_w / 2);
    if (s->has_y2) {
        double y2lab = text_h(cr, s->y2.text, FS_LABEL);
        s->mr = PAD + (y2lab > 0 ? y2lab + LABEL_GAP : 0) + s->y2.label_w + TICK_GAP + TICK_LEN;
    } else
        s->mr = PAD + (s->x_labels ? s->x.last_w / 2 : 0);
    s->cb_w = 0;
    if (p->colorbar_label) {
        s->cb_w =
            td_plot_colorbar(cr, 0, 0, CB_W, est_h, p->colorbar_lo, p->colorbar_hi, p->colorbar_label, false);
        s->mr = (s->has_y2 ? s->mr - PAD : 0) + CB_GAP + s->cb_w + PAD;
    }
    double half_label = (s->y.label_asc + s->y.label_desc) / 2 + 1;
    s->mt = fmax(PAD * 0.75, half_label + 2);
    if (has_text(p->title))
        s->mt = PAD * 0.75 + text_h(cr, p->title, FS_PANEL_TITLE) + 7;
    if (s->x_labels) {
        double xlab = text_h(cr, s->x.text, FS_LABEL);
        s->mb = TICK_LEN + TICK_GAP + s->x.label_asc + s->x.label_desc + (xlab > 0 ? LABEL_GAP + xlab : 0) + PAD;
    } else
        s->mb = f->share_x ? fmax(SHARED_GAP, half_label) : PAD;
}

/* Data rectangles of equal size across the grid, margins aligned per row and
 * column so that stacked axes line up. */
static void place(const td_figure *f, pstate *ps, int rows, int cols, double x0, double y0, double w, double h)
{
    double ml[MAX_GRID] = {0}, mr[MAX_GRID] = {0}, mt[MAX_GRID] = {0}, mb[MAX_GRID] = {0};
    bool colset[MAX_GRID] = {false}, rowset[MAX_GRID] = {false};
    for (int k = 0; k < f->npanels; k++) {
        pstate *s = &ps[k];
        if (s->fills)
            continue;
        ml[s->col] = fmax(ml[s->col], s->ml);
        mr[s->col] = fmax(mr[s->col], s->mr);
        mt[s->row] = fmax(mt[s->row], s->mt);
        mb[s->row] = fmax(mb[s->row], s->mb);
        colset[s->col] = rowset[s->row] = true;
    }
    double sumx = 0, sumy = 0;
    for (int c = 0; c < cols; c++) {
        if (!colset[c])
            ml[c] = mr[c] = PAD;
        sumx += ml[c] + mr[c];
    }
    for (int r = 0; r < rows; r++) {
        if (!rowset[r])
            mt[r] = mb[r] = PAD;
        sumy += mt[r] + mb[r];
    }
    double dw = fmax(MIN_RECT, (w - sumx) / cols), dh = fmax(MIN_RECT, (h - sumy) / rows);
    double colx[MAX_GRID], rowy[MAX_GRID];
    double x = x0;
    for (int c = 0; c < cols; c++) {
        colx[c] = x;
        x += ml[c] + dw + mr[c];
    }
    double y = y0;
    for (int r = 0; r < rows; r++) {
        rowy[r] = y;
        y += mt[r] + dh + mb[r];
    }
    for (int k = 0; k < f->npanels; k++) {
        pstate *s = &ps[k];
        /* cppcheck-suppress uninitvar ; a panel's column and row are inside the grid, all of it set above */
        s->cx = colx[s->col];
        /* cppcheck-suppress uninitvar ; as the column */
        s->cy = rowy[s->row];
        s->cw = ml[s->col] + dw + mr[s->col];
        s->ch = mt[s->row] + dh + mb[s->row];
        s->rx = s->cx + ml[s->col];
        s->ry = s->cy + mt[s->row];
        s->rw = dw;
        s->rh = dh;
    }
}

static void equal_aspect(pstate *s)
{
    if (!s->p->equal_aspect || s->x.log || s->y.log)
        return;
    double dx = fabs(s->x.hi / 2 - s->x.lo / 2) * 2, dy = fabs(s->y.hi / 2 - s->y.lo / 2) * 2;
    double sx = s->rw / dx, sy = s->rh / dy;
    if (!finite_pos(sx) || !finite_pos(sy))
        return;
    if (sx > sy) {
        double nw = fmax(MIN_RECT, dx * sy);
        s->rx += (s->rw - nw) / 2;
        s->rw = nw;
    } else {
        double nh = fmax(MIN_RECT, dy * sx);
        s->ry += (s->rh - nh) / 2;
        s->rh = nh;
    }
}

/* ---- drawing ---- */

static void set_rgb(cairo_t *cr, const double rgb[3])
{
    cairo_set_source_rgb(cr, rgb[0], rgb[1], rgb[2]);
}

static double X(const pstate *s, double u)
{
    return s->rx + u * s->rw;
}

static double Y(const pstate *s, double w)
{
    return s->ry + s->rh - w * s->rh;
}

/* Liang-Barsky against [lo, hi]^2 in axis fractions; c0, c1: an end was moved */
static bool clip_segment(double *ax, double *ay, double *bx, double *by, bool *c0, bool *c1)
{
    const double lo = -0.02, hi = 1.02;
    double dx = *bx - *ax, dy = *by - *ay, t0 = 0, t1 = 1;
    double p[4] = {-dx, dx, -dy, dy}, q[4] = {*ax - lo, hi - *ax, *ay - lo, hi - *ay};
    for (int i = 0; i < 4; i++) {
        if (p[i] == 0) {
            if (q[i] < 0)
                return false;
        } else {
            double r = q[i] / p[i];
            if (p[i] < 0) {
                if (r > t1)
                    return false;
                if (r > t0)
                    t0 = r;
            } else {
                if (r < t0)
                    return false;
                if (r < t1)
                    t1 = r;
            }
        }
    }
    double nax = *ax + t0 * dx, nay = *ay + t0 * dy, nbx = *ax + t1 * dx, nby = *ay + t1 * dy;
    *ax = nax;
    *ay = nay;
    *bx = nbx;
    *by = nby;
    *c0 = t0 > 0;
    *c1 = t1 < 1;
    return true;
}

static const axis *y_of(const pstate *s, const td_series *se)
{
    return se->axis == 1 ? &s->y2 : &s->y;
}

static bool point_ok(const pstate *s, const td_series *se, int i)
{
    return value_ok(se->x[i], s->x.log) && value_ok(se->y[i], y_of(s, se)->log);
}

static double series_width(const td_series *se)
{
    if (finite_pos(se->width) && se->width < 50)
        return se->width;
    return se->kind == TD_SERIES_SCATTER ? MARKER_D : se->kind == TD_SERIES_STEM ? STEM_W : LINE_W;
}

static void set_dash(cairo_t *cr, const td_series *se, double lw)
{
    if (se->dashed) {
        double d[2] = {3.5 * lw + 1, 2.2 * lw + 0.8};
        cairo_set_dash(cr, d, 2, 0);
    } else
        cairo_set_dash(cr, NULL, 0, 0);
}

static void draw_line(cairo_t *cr, const pstate *s, const td_series *se, double lw)
{
    const axis *ya = y_of(s, se);
    bool prev = false, pen = false;
    double pu = 0, pw = 0;
    /* isolated points (a single point, or one between NaNs) become dots */
    int dots = 0;
    for (int i = 0; i < se->n; i++) {
        if (!point_ok(s, se, i)) {
            prev = pen = false;
            continue;
        }
        double u = frac(&s->x, se->x[i]), w = frac(ya, se->y[i]);
        if (prev) {
            double au = pu, aw = pw, bu = u, bw = w;
            bool c0, c1;
            if (clip_segment(&au, &aw, &bu, &bw, &c0, &c1)) {
                if (!pen || c0)
                    cairo_move_to(cr, X(s, au), Y(s, aw));
                cairo_line_to(cr, X(s, bu), Y(s, bw));
                pen = !c1;
            } else
                pen = false;
        } else {
            bool next_ok = i + 1 < se->n && point_ok(s, se, i + 1);
            if (!next_ok && u >= 0 && u <= 1 && w >= 0 && w <= 1)
                dots++;
        }
        prev = true;
        pu = u;
        pw = w;
    }
    cairo_stroke(cr);
    if (dots == 0)
        return;
    prev = false;
    for (int i = 0; i < se->n; i++) {
        bool ok = point_ok(s, se, i);
        bool next_ok = i + 1 < se->n && point_ok(s, se, i + 1);
        if (ok && !prev && !next_ok) {
            double u = frac(&s->x, se->x[i]), w = frac(ya, se->y[i]);
            if (u >= 0 && u <= 1 && w >= 0 && w <= 1) {
                cairo_new_sub_path(cr);
                cairo_arc(cr, X(s, u), Y(s, w), fmax(1.2, lw), 0, 2 * M_PI);
            }
        }
        prev = ok;
    }
    cairo_fill(cr);
}

static void draw_scatter(cairo_t *cr, const pstate *s, const td_series *se, double d)
{
    const axis *ya = y_of(s, se);
    double r = d / 2;
    int pending = 0;
    for (int i = 0; i < se->n; i++) {
        if (!point_ok(s, se, i))
            continue;
        double u = frac(&s->x, se->x[i]), w = frac(ya, se->y[i]);
        if (u < -0.01 || u > 1.01 || w < -0.01 || w > 1.01)
            continue;
        cairo_new_sub_path(cr);
        cairo_arc(cr, X(s, u), Y(s, w), r, 0, 2 * M_PI);
        if (++pending == 4096) { /* bounded path size for a Poincare section of a million points */
            cairo_fill(cr);
            pending = 0;
        }
    }
    cairo_fill(cr);
}

static void draw_stems(cairo_t *cr, const pstate *s, const td_series *se, double lw)
{
    const axis *ya = y_of(s, se);
    double base = ya->log ? 0 : clampd(frac(ya, 0), 0, 1);
    int count = 0;
    for (int i = 0; i < se->n; i++) {
        if (!point_ok(s, se, i))
            continue;
        double u = frac(&s->x, se->x[i]), w = clampd(frac(ya, se->y[i]), -0.02, 1.02);
        if (u < 0 || u > 1)
            continue;
        cairo_move_to(cr, X(s, u), Y(s, base));
        cairo_line_to(cr, X(s, u), Y(s, w));
        count++;
    }
    cairo_stroke(cr);
    if (count == 0 || count > 60)
        return; /* heads only where they can be told apart */
    for (int i = 0; i < se->n; i++) {
        if (!point_ok(s, se, i))
            continue;
        double u = frac(&s->x, se->x[i]), w = frac(ya, se->y[i]);
        if (u < 0 || u > 1 || w < 0 || w > 1)
            continue;
        cairo_new_sub_path(cr);
        cairo_arc(cr, X(s, u), Y(s, w), lw + 0.8, 0, 2 * M_PI);
    }
    cairo_fill(cr);
}

/* colour index of each series: explicit ones as given, the rest the next
 * colours of the cycle not taken explicitly in the panel */
static int series_color(const td_panel *p, int j)
{
    const td_series *se = &p->series[j];
    int nc = td_plot_color_count();
    if (se->color >= 0)
        return se->color % nc;
    bool used[64] = {false};
    for (int q = 0; q < p->nseries; q++)
        if (p->series[q].color >= 0)
            used[p->series[q].color % nc] = true;
    int auto_index = 0;
    for (int q = 0; q < j; q++)
        if (p->series[q].color < 0)
            auto_index++;
    int free_count = 0;
    for (int c = 0; c < nc; c++)
        free_count += !used[c];
    if (free_count == 0)
        return auto_index % nc;
    int want = auto_index % free_count;
    for (int c = 0; c < nc; c++)
        if (!used[c] && want-- == 0)
            return c;
    return 0;
}

static void draw_series(cairo_t *cr, const pstate *s)
{
    const td_panel *p = s->p;
    cairo_save(cr);
    cairo_rectangle(cr, s->rx - 1, s->ry - 1, s->rw + 2, s->rh + 2);
    cairo_clip(cr);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
    for (int j = 0; j < p->nseries; j++) {
        const td_series *se = &p->series[j];
        if (!series_usable(se))
            continue;
        double rgb[3], lw = series_width(se);
        td_plot_color(series_color(p, j), rgb);
        set_rgb(cr, rgb);
        cairo_set_line_width(cr, lw);
        set_dash(cr, se, lw);
        switch (se->kind) {
        case TD_SERIES_SCATTER: draw_scatter(cr, s, se, lw); break;
        case TD_SERIES_STEM: draw_stems(cr, s, se, lw); break;
        case TD_SERIES_LINE:
        default: draw_line(cr, s, se, lw); break;
        }
    }
    cairo_restore(cr);
}

static void draw_image(cairo_t *cr, cairo_surface_t *img, double x, double y, double w, double h, bool keep_aspect)
{
    if (!img || cairo_surface_status(img) != CAIRO_STATUS_SUCCESS ||
        cairo_surface_get_type(img) != CAIRO_SURFACE_TYPE_IMAGE)
        return;
    int iw = cairo_image_surface_get_width(img), ih = cairo_image_surface_get_height(img);
    if (iw <= 0 || ih <= 0 || w <= 0 || h <= 0)
        return;
    double sx = w / iw, sy = h / ih;
    if (keep_aspect) {
        double sc = fmin(sx, sy);
        x += (w - iw * sc) / 2;
        y += (h - ih * sc) / 2;
        sx = sy = sc;
    }
    /* A map enlarged keeps its cells crisp. SVG and PDF viewers smooth
     * embedded images whatever Cairo's filter says, so the cells are
     * enlarged here, by whole pixels, to about twice the points they cover. */
    cairo_surface_t *big = NULL;
    if (fmin(sx, sy) >= 2) {
        int k = (int)ceil(2 * fmin(sx, sy));
        while (k > 1 && ((long)iw * k > 4096 || (long)ih * k > 4096))
            k--;
        if (k > 1) {
            big = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, iw * k, ih * k);
            if (cairo_surface_status(big) == CAIRO_STATUS_SUCCESS) {
                cairo_t *bc = cairo_create(big);
                cairo_scale(bc, k, k);
                cairo_set_source_surface(bc, img, 0, 0);
                cairo_pattern_set_filter(cairo_get_source(bc), CAIRO_FILTER_NEAREST);
                cairo_paint(bc);
                cairo_destroy(bc);
                sx /= k;
                sy /= k;
                img = big;
            } else {
                cairo_surface_destroy(big);
                big = NULL;
            }
        }
    }
    cairo_save(cr);
    cairo_rectangle(cr, x, y, cairo_image_surface_get_width(img) * sx, cairo_image_surface_get_height(img) * sy);
    cairo_clip(cr);
    cairo_translate(cr, x, y);
    cairo_scale(cr, sx, sy);
    cairo_set_source_surface(cr, img, 0, 0);
    cairo_pattern_set_filter(cairo_get_source(cr), fmin(sx, sy) >= 1 ? CAIRO_FILTER_NEAREST : CAIRO_FILTER_GOOD);
    cairo_paint(cr);
    cairo_restore(cr);
    if (big)
        cairo_surface_destroy(big);
}

static void draw_grid(cairo_t *cr, const pstate *s)
{
    cairo_save(cr);
    cairo_set_source_rgb(cr, 0.87, 0.87, 0.87);
    cairo_set_line_width(cr, 0.5);
    for (int i = 0; i < s->x.ticks.n; i++) {
        double u = frac(&s->x, s->x.ticks.v[i]);
        if (u > 0.001 && u < 0.999) {
            cairo_move_to(cr, X(s, u), s->ry);
            cairo_line_to(cr, X(s, u), s->ry + s->rh);
        }
    }
    for (int i = 0; i < s->y.ticks.n; i++) {
        double w = frac(&s->y, s->y.ticks.v[i]);
        if (w > 0.001 && w < 0.999) {
            cairo_move_to(cr, s->rx, Y(s, w));
            cairo_line_to(cr, s->rx + s->rw, Y(s, w));
        }
    }
    cairo_stroke(cr);
    cairo_restore(cr);
}

/* minor ticks of a log axis: 2..9 within each decade when decades are
 * ticked one by one, else the decades between the ticks */
static void log_minor(cairo_t *cr, const axis *a, bool horizontal, const pstate *s, double base, double dir)
{
    if (!a->log || a->ticks.step < 1 || fabs(a->l1 - a->l0) > 40)
        return;
    bool decades = a->ticks.step > 1;
    if (!decades && fabs(a->l1 - a->l0) > 12)
        return;
    int e0 = (int)floor(fmin(a->l0, a->l1)), e1 = (int)ceil(fmax(a->l0, a->l1));
    for (int e = e0; e <= e1; e++)
        for (int m = decades ? 1 : 2; m <= (decades ? 1 : 9); m++) {
            double v = m * pow(10.0, e);
            if (!axis_has(a, v))
                continue;
            double f = frac(a, v);
            if (horizontal) {
                cairo_move_to(cr, X(s, f), base);
                cairo_line_to(cr, X(s, f), base + dir * MINOR_LEN);
            } else {
                cairo_move_to(cr, base, Y(s, f));
                cairo_line_to(cr, base + dir * MINOR_LEN, Y(s, f));
            }
        }
}

/* the height of a digit: y tick labels are centred on it, so that labels
 * with and without superscripts sit alike */
static double digit_mid(cairo_t *cr)
{
    td_text_extent e;
    td_text_measure(cr, "0", FS_TICK, &e);
    return e.ascent / 2;
}

static void draw_axes(cairo_t *cr, const pstate *s, const double *ylabel_rgb, const double *y2label_rgb)
{
    const td_panel *p = s->p;
    double bottom = s->ry + s->rh, right = s->rx + s->rw;
    cairo_save(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, TICK_W);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
    /* ticks point outwards: they never hide data */
    for (int i = 0; i < s->x.ticks.n; i++) {
        double xx = X(s, frac(&s->x, s->x.ticks.v[i]));
        cairo_move_to(cr, xx, bottom);
        cairo_line_to(cr, xx, bottom + TICK_LEN);
    }
    log_minor(cr, &s->x, true, s, bottom, 1);
    for (int i = 0; i < s->y.ticks.n; i++) {
        double yy = Y(s, frac(&s->y, s->y.ticks.v[i]));
        cairo_move_to(cr, s->rx, yy);
        cairo_line_to(cr, s->rx - TICK_LEN, yy);
    }
    log_minor(cr, &s->y, false, s, s->rx, -1);
    if (s->has_y2) {
        for (int i = 0; i < s->y2.ticks.n; i++) {
            double yy = Y(s, frac(&s->y2, s->y2.ticks.v[i]));
            cairo_move_to(cr, right, yy);
            cairo_line_to(cr, right + TICK_LEN, yy);
        }
        log_minor(cr, &s->y2, false, s, right, 1);
    }
    cairo_stroke(cr);

    cairo_set_line_width(cr, FRAME_W);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_MITER);
    cairo_rectangle(cr, s->rx, s->ry, s->rw, s->rh);
    cairo_stroke(cr);

    double mid = digit_mid(cr);
    if (s->x_labels) {
        double base = bottom + TICK_LEN + TICK_GAP + s->x.label_asc;
        for (int i = 0; i < s->x.ticks.n; i++)
            td_text_draw(cr, s->x.labels[i], FS_TICK, X(s, frac(&s->x, s->x.ticks.v[i])), base, 0, 0.5,
                         TD_TEXT_BASELINE);
        if (has_text(s->x.text)) {
            double yl = base + s->x.label_desc + LABEL_GAP;
            td_text_draw(cr, s->x.text, FS_LABEL, s->rx + s->rw / 2, yl, 0, 0.5, TD_TEXT_TOP);
        }
    }
    for (int i = 0; i < s->y.ticks.n; i++)
        td_text_draw(cr, s->y.labels[i], FS_TICK, s->rx - TICK_LEN - TICK_GAP,
                     Y(s, frac(&s->y, s->y.ticks.v[i])) + mid, 0, 1, TD_TEXT_BASELINE);
    if (has_text(s->y.text)) {
        double xl = s->rx - TICK_LEN - TICK_GAP - s->y.label_w - LABEL_GAP;
        if (ylabel_rgb)
            set_rgb(cr, ylabel_rgb);
        /* rotated: the ink's "bottom" faces the tick labels */
        td_text_draw(cr, s->y.text, FS_LABEL, xl, s->ry + s->rh / 2, -M_PI / 2, 0.5, TD_TEXT_BOTTOM);
        cairo_set_source_rgb(cr, 0, 0, 0);
    }
    if (s->has_y2) {
        for (int i = 0; i < s->y2.ticks.n; i++)
            td_text_draw(cr, s->y2.labels[i], FS_TICK, right + TICK_LEN + TICK_GAP,
                         Y(s, frac(&s->y2, s->y2.ticks.v[i])) + mid, 0, 0, TD_TEXT_BASELINE);
        if (has_text(s->y2.text)) {
            double xl = right + TICK_LEN + TICK_GAP + s->y2.label_w + LABEL_GAP;
            if (y2label_rgb)
                set_rgb(cr, y2label_rgb);
            td_text_draw(cr, s->y2.text, FS_LABEL, xl, s->ry + s->rh / 2, -M_PI / 2, 0.5, TD_TEXT_TOP);
            cairo_set_source_rgb(cr, 0, 0, 0);
        }
    }
    if (has_text(p->title))
        td_text_draw(cr, p->title, FS_PANEL_TITLE, s->rx + s->rw / 2, s->ry - 7, 0, 0.5, TD_TEXT_BOTTOM);
    cairo_restore(cr);
}

/* ---- legend ---- */

static void legend_sample(cairo_t *cr, const td_series *se, double x, double y, double len)
{
    double lw = series_width(se);
    switch (se->kind) {
    case TD_SERIES_SCATTER:
        cairo_arc(cr, x + len / 2, y, fmax(lw / 2, 1.6), 0, 2 * M_PI);
        cairo_fill(cr);
        break;
    case TD_SERIES_STEM:
        cairo_set_line_width(cr, lw);
        cairo_set_dash(cr, NULL, 0, 0);
        cairo_move_to(cr, x + len / 2, y + 4);
        cairo_line_to(cr, x + len / 2, y - 3);
        cairo_stroke(cr);
        cairo_arc(cr, x + len / 2, y - 3, lw + 0.8, 0, 2 * M_PI);
        cairo_fill(cr);
        break;
    case TD_SERIES_LINE:
    default:
        cairo_set_line_width(cr, fmin(lw, 4));
        set_dash(cr, se, fmin(lw, 2));
        cairo_move_to(cr, x, y);
        cairo_line_to(cr, x + len, y);
        cairo_stroke(cr);
        cairo_set_dash(cr, NULL, 0, 0);
        break;
    }
}

/* Where the data are: a coarse grid of counts over the data rectangle, the
 * series traced as they are drawn (lines through every cell they cross). */
typedef struct {
    int *cells; /* GX x GY counts */
} occupancy;

static void occ_mark(occupancy *o, double u, double w)
{
    if (!(u >= 0 && u <= 1 && w >= 0 && w <= 1))
        return;
    int i = (int)(u * GX), j = (int)(w * GY);
    if (i >= GX)
        i = GX - 1;
    if (j >= GY)
        j = GY - 1;
    o->cells[j * GX + i]++;
}

static void occ_segment(occupancy *o, double au, double aw, double bu, double bw)
{
    double steps = ceil(fmax(fabs(bu - au) * GX, fabs(bw - aw) * GY) * 2);
    int n = steps > 4 * (GX + GY) ? 4 * (GX + GY) : (int)steps;
    for (int i = 0; i <= n; i++) {
        double t = n > 0 ? (double)i / n : 0;
        occ_mark(o, au + t * (bu - au), aw + t * (bw - aw));
    }
}

static void occ_build(occupancy *o, const pstate *s)
{
    memset(o->cells, 0, GX * GY * sizeof *o->cells);
    const td_panel *p = s->p;
    for (int j = 0; j < p->nseries; j++) {
        const td_series *se = &p->series[j];
        if (!series_usable(se))
            continue;
        const axis *ya = y_of(s, se);
        double base = ya->log ? 0 : clampd(frac(ya, 0), 0, 1);
        bool prev = false;
        double pu = 0, pw = 0;
        for (int i = 0; i < se->n; i++) {
            if (!point_ok(s, se, i)) {
                prev = false;
                continue;
            }
            double u = frac(&s->x, se->x[i]), w = frac(ya, se->y[i]);
            /* a point of a scatter, and (the last branch) the first point of a line */
            if (se->kind == TD_SERIES_SCATTER)
                occ_mark(o, u, w); /* NOLINT(bugprone-branch-clone) */
            else if (se->kind == TD_SERIES_STEM) {
                if (u >= 0 && u <= 1)
                    occ_segment(o, u, base, u, clampd(w, 0, 1));
            } else if (prev) {
                double au = pu, aw = pw, bu = u, bw = w;
                bool c0, c1;
                if (clip_segment(&au, &aw, &bu, &bw, &c0, &c1))
                    occ_segment(o, au, aw, bu, bw);
            } else
                occ_mark(o, u, w);
            prev = true;
            pu = u;
            pw = w;
        }
    }
}

static double box_cost(const occupancy *o, const pstate *s, double bx, double by, double bw, double bh)
{
    /* the cells under the box, and a rim around it */
    const double rim = 3;
    double u0 = (bx - rim - s->rx) / s->rw, u1 = (bx + bw + rim - s->rx) / s->rw;
    double w0 = (s->ry + s->rh - (by + bh + rim)) / s->rh, w1 = (s->ry + s->rh - (by - rim)) / s->rh;
    int i0 = (int)floor(clampd(u0, 0, 1) * GX), i1 = (int)ceil(clampd(u1, 0, 1) * GX);
    int j0 = (int)floor(clampd(w0, 0, 1) * GY), j1 = (int)ceil(clampd(w1, 0, 1) * GY);
    double cost = 0;
    for (int j = j0; j < j1 && j < GY; j++)
        for (int i = i0; i < i1 && i < GX; i++)
            cost += o->cells[j * GX + i];
    return cost;
}

#define LEGEND_MAX 64
#define LG_PAD 5.0
#define LG_SAMPLE 18.0
#define LG_GAP 5.0
#define LG_ROW (FS_LEGEND * 1.42)
#define LG_INSET 6.0

typedef struct {
    int idx[LEGEND_MAX], n;
    double x, y, w, h;
    double cost; /* data cells under the box where it goes */
} legend_box;

/* the entries, the box size, and the place among the corners and the top
 * and bottom edges that covers the least data (a tie keeps the earlier) */
static bool legend_place(cairo_t *cr, const pstate *s, const occupancy *o, legend_box *g)
{
    const td_panel *p = s->p;
    double maxw = 0;
    g->n = 0;
    for (int j = 0; j < p->nseries && g->n < LEGEND_MAX; j++)
        if (has_text(p->series[j].label)) {
            td_text_extent e;
            td_text_measure(cr, p->series[j].label, FS_LEGEND, &e);
            maxw = fmax(maxw, e.width);
            g->idx[g->n++] = j;
        }
    if (g->n == 0)
        return false;
    /* only as many entries as fit in the data area */
    int fit = (int)((s->rh - 2 * LG_INSET - 2 * LG_PAD + (LG_ROW - FS_LEGEND)) / LG_ROW);
    if (fit < 1)
        fit = 1;
    if (g->n > fit)
        g->n = fit;
    maxw = fmin(maxw, fmax(40, s->rw - 2 * LG_INSET - 2 * LG_PAD - LG_SAMPLE - LG_GAP));
    g->w = 2 * LG_PAD + LG_SAMPLE + LG_GAP + maxw;
    g->h = 2 * (LG_PAD - 1.5) + g->n * LG_ROW;
    static const double along[10][2] = {{1, 0},   {0, 0},    {1, 1},    {0, 1},    {0.5, 0},
                                        {0.5, 1}, {0.25, 0}, {0.75, 0}, {0.25, 1}, {0.75, 1}};
    double left = s->rx + LG_INSET, span_x = fmax(0, s->rw - 2 * LG_INSET - g->w);
    double top = s->ry + LG_INSET, span_y = fmax(0, s->rh - 2 * LG_INSET - g->h);
    g->x = left + span_x;
    g->y = top;
    g->cost = INFINITY;
    for (int c = 0; c < 10; c++) {
        double cx = left + along[c][0] * span_x, cy = top + along[c][1] * span_y;
        double cost = o->cells ? box_cost(o, s, cx, cy, g->w, g->h) : 0;
        if (cost < g->cost) {
            g->cost = cost;
            g->x = cx;
            g->y = cy;
        }
    }
    return true;
}

static void draw_legend(cairo_t *cr, const pstate *s, const legend_box *g)
{
    const td_panel *p = s->p;
    cairo_save(cr);
    cairo_rectangle(cr, g->x, g->y, g->w, g->h);
    cairo_set_source_rgba(cr, 1, 1, 1, 0.9);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.7, 0.7, 0.7);
    cairo_set_line_width(cr, 0.5);
    cairo_stroke(cr);
    double mid = digit_mid(cr);
    for (int k = 0; k < g->n; k++) {
        const td_series *se = &p->series[g->idx[k]];
        double rgb[3];
        td_plot_color(series_color(p, g->idx[k]), rgb);
        set_rgb(cr, rgb);
        double yc = g->y + LG_PAD - 1.5 + LG_ROW * (k + 0.5);
        legend_sample(cr, se, g->x + LG_PAD, yc, LG_SAMPLE);
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_save(cr);
        cairo_rectangle(cr, g->x, g->y, g->w - LG_PAD / 2, g->h);
        cairo_clip(cr);
        td_text_draw(cr, se->label, FS_LEGEND, g->x + LG_PAD + LG_SAMPLE + LG_GAP, yc + mid, 0, 0,
                     TD_TEXT_BASELINE);
        cairo_restore(cr);
    }
    cairo_restore(cr);
}

/* ---- colour bar ---- */

double td_plot_colorbar(cairo_t *cr, double x, double y, double w, double h, double lo, double hi,
                        const char *label, bool draw)
{
    if (!cr || !isfinite(x) || !isfinite(y) || !finite_pos(w) || !finite_pos(h))
        return 0;
    if (!isfinite(lo) && !isfinite(hi)) {
        lo = 0;
        hi = 1;
    } else if (!isfinite(lo))
        lo = hi;
    else if (!isfinite(hi))
        hi = lo;
    if (lo > hi) {
        double t = lo;
        lo = hi;
        hi = t;
    }
    if (degenerate(lo, hi))
        td_ticks_nice_range(&lo, &hi, 4, false);
    axis a;
    memset(&a, 0, sizeof a);
    a.lo = lo;
    a.hi = hi;
    fit_ticks(cr, &a, h, false, label);
    double lab = text_h(cr, a.text, FS_LABEL);
    double total = w + TICK_LEN + TICK_GAP + a.label_w + (lab > 0 ? LABEL_GAP + lab : 0);
    if (!draw)
        return total;
    cairo_save(cr);
    cairo_pattern_t *g = cairo_pattern_create_linear(0, y + h, 0, y);
    for (int i = 0; i <= 64; i++) {
        double rgb[3];
        td_colormap(i / 64.0, rgb);
        cairo_pattern_add_color_stop_rgb(g, i / 64.0, rgb[0], rgb[1], rgb[2]);
    }
    cairo_rectangle(cr, x, y, w, h);
    cairo_set_source(cr, g);
    cairo_fill(cr);
    cairo_pattern_destroy(g);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 0.6);
    cairo_rectangle(cr, x, y, w, h);
    cairo_stroke(cr);
    cairo_set_line_width(cr, TICK_W);
    double mid = digit_mid(cr);
    for (int i = 0; i < a.ticks.n; i++) {
        double yy = y + h - frac(&a, a.ticks.v[i]) * h;
        cairo_move_to(cr, x + w, yy);
        cairo_line_to(cr, x + w + TICK_LEN, yy);
        cairo_stroke(cr);
        td_text_draw(cr, a.labels[i], FS_TICK, x + w + TICK_LEN + TICK_GAP, yy + mid, 0, 0, TD_TEXT_BASELINE);
    }
    if (lab > 0)
        td_text_draw(cr, a.text, FS_LABEL, x + w + TICK_LEN + TICK_GAP + a.label_w + LABEL_GAP, y + h / 2,
                     -M_PI / 2, 0.5, TD_TEXT_TOP);
    cairo_restore(cr);
    return total;
}

/* ---- the figure ---- */

static void no_data_note(cairo_t *cr, const pstate *s)
{
    cairo_save(cr);
    cairo_set_source_rgb(cr, 0.45, 0.45, 0.45);
    td_text_draw(cr, "no data", FS_NOTE, s->rx + s->rw / 2, s->ry + s->rh / 2, 0, 0.5, TD_TEXT_MIDDLE);
    cairo_restore(cr);
}

/* the colour of an axis label in a dual-axis panel: that of its one series */
static bool axis_color(const td_panel *p, int which, double rgb[3])
{
    int found = -1;
    for (int j = 0; j < p->nseries; j++)
        if (p->series[j].axis == which) {
            if (found >= 0)
                return false;
            found = j;
        }
    if (found < 0)
        return false;
    td_plot_color(series_color(p, found), rgb);
    return true;
}

static void draw_panel(cairo_t *cr, const pstate *s)
{
    const td_panel *p = s->p;
    if (s->fills) {
        double top = s->cy + PAD / 2;
        if (has_text(p->title)) {
            double th = text_h(cr, p->title, FS_PANEL_TITLE);
            cairo_set_source_rgb(cr, 0, 0, 0);
            td_text_draw(cr, p->title, FS_PANEL_TITLE, s->cx + s->cw / 2, top, 0, 0.5, TD_TEXT_TOP);
            top += th + 6;
        }
        draw_image(cr, p->image, s->cx + PAD / 2, top, s->cw - PAD, s->cy + s->ch - PAD / 2 - top, true);
        return;
    }
    draw_image(cr, p->image, s->rx, s->ry, s->rw, s->rh, false);
    if (p->grid)
        draw_grid(cr, s);
    draw_series(cr, s);
    if (!s->has_data && !p->image)
        no_data_note(cr, s);
    double c0[3], c1[3];
    bool dual = s->has_y2;
    bool k0 = dual && axis_color(p, 0, c0), k1 = dual && axis_color(p, 1, c1);
    draw_axes(cr, s, k0 ? c0 : NULL, k1 ? c1 : NULL);
    if (p->legend) {
        occupancy o = {calloc(GX * GY, sizeof(int))}; /* without it the legend goes top right */
        if (o.cells)
            occ_build(&o, s);
        legend_box g;
        if (legend_place(cr, s, &o, &g))
            draw_legend(cr, s, &g);
        free(o.cells);
    }
    if (p->colorbar_label) {
        double x = s->rx + s->rw + CB_GAP;
        if (s->has_y2)
            x += s->mr - PAD - CB_GAP - s->cb_w;
        td_plot_colorbar(cr, x, s->ry, CB_W, s->rh, p->colorbar_lo, p->colorbar_hi, p->colorbar_label, true);
    }
}

static td_status cairo_error(cairo_status_t cs, td_error *err)
{
    if (cs == CAIRO_STATUS_NO_MEMORY)
        return td_fail(err, TD_ERR_NOMEM, "out of memory drawing the figure");
    if (cs == CAIRO_STATUS_WRITE_ERROR)
        return td_fail(err, TD_ERR_IO, "cannot write the figure: %s", cairo_status_to_string(cs));
    return td_fail(err, TD_ERR_INVALID, "cairo failed drawing the figure: %s", cairo_status_to_string(cs));
}

static void layout_pass(cairo_t *cr, const td_figure *f, pstate *ps, int rows, int cols, double top, double width,
                        double height, const double *lx, const double *ly)
{
    compute_ranges(f, ps, cols, lx, ly);
    for (int k = 0; k < f->npanels; k++) {
        pstate *s = &ps[k];
        if (s->fills)
            continue;
        fit_ticks(cr, &s->x, lx[k], true, s->p->x.label);
        fit_ticks(cr, &s->y, ly[k], false, s->p->y.label);
        if (s->has_y2)
            fit_ticks(cr, &s->y2, ly[k], false, s->p->y2.label);
        panel_margins(cr, f, s, ly[k]);
    }
    place(f, ps, rows, cols, 0, top, width, height - top);
}

td_status td_plot_draw(cairo_t *cr, const td_figure *f, double width, double height, td_error *err)
{
    if (!cr)
        return td_fail(err, TD_ERR_INVALID, "no cairo context given (NULL)");
    td_status st = validate(f, err);
    if (st != TD_OK)
        return st;
    if (!finite_pos(width) || !finite_pos(height) || width > MAX_PAGE_PT || height > MAX_PAGE_PT)
        return td_fail(err, TD_ERR_INVALID, "the drawing area is %g x %g; give sizes in 1 .. %g pt", width, height,
                       MAX_PAGE_PT);
    if (cairo_status(cr) != CAIRO_STATUS_SUCCESS)
        return cairo_error(cairo_status(cr), err);
    int rows, cols;
    grid_of(f, &rows, &cols);
    pstate *ps = calloc((size_t)f->npanels, sizeof *ps);
    double *lx = malloc(2 * (size_t)f->npanels * sizeof *lx);
    if (!ps || !lx) {
        free(ps);
        free(lx);
        return td_fail(err, TD_ERR_NOMEM, "out of memory laying out %d panels", f->npanels);
    }
    double *ly = lx + f->npanels;
    for (int k = 0; k < f->npanels; k++) {
        pstate *s = &ps[k];
        s->p = &f->panels[k];
        s->row = k / cols;
        s->col = k % cols;
        s->fills = s->p->image_fills_panel && s->p->image;
        s->x_labels = !f->share_x || is_bottom(f, k, cols);
    }

    cairo_save(cr);
    cairo_font_options_t *fo = cairo_font_options_create();
    /* unhinted metrics: the same layout in PNG, SVG and PDF */
    cairo_font_options_set_hint_metrics(fo, CAIRO_HINT_METRICS_OFF);
    cairo_font_options_set_hint_style(fo, CAIRO_HINT_STYLE_NONE);
    cairo_set_font_options(cr, fo);
    cairo_font_options_destroy(fo);
    cairo_new_path(cr);
    cairo_rectangle(cr, 0, 0, width, height);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_fill(cr);

    double top = 0;
    if (has_text(f->title))
        top = PAD * 0.75 + text_h(cr, f->title, FS_TITLE) + 4;
    /* first pass on estimated data areas, second on those the first gave */
    for (int k = 0; k < f->npanels; k++) {
        lx[k] = fmax(MIN_RECT, width / cols - 80);
        ly[k] = fmax(MIN_RECT, (height - top) / rows - (ps[k].x_labels ? 60 : 25));
    }
    layout_pass(cr, f, ps, rows, cols, top, width, height, lx, ly);
    for (int k = 0; k < f->npanels; k++) {
        pstate *s = &ps[k];
        lx[k] = s->rw;
        ly[k] = s->rh;
        /* a legend that cannot avoid the data gets room above it */
        if (s->fills || !s->p->legend)
            continue;
        occupancy o = {calloc(GX * GY, sizeof(int))};
        if (!o.cells)
            continue;
        occ_build(&o, s);
        legend_box g;
        if (legend_place(cr, s, &o, &g) && g.cost > 0)
            s->headroom = fmin(0.4, (g.h + LG_INSET + 4) / s->rh);
        free(o.cells);
    }
    layout_pass(cr, f, ps, rows, cols, top, width, height, lx, ly);
    for (int k = 0; k < f->npanels; k++) {
        pstate *s = &ps[k];
        if (s->fills)
            continue;
        equal_aspect(s);
        /* the ticks were fitted to the first pass's sizes: again where the
         * final size would crowd them (the margins stay) */
        if (s->p->equal_aspect || tick_spacing(&s->x, s->rw) < s->x.label_w + 8)
            fit_ticks(cr, &s->x, s->rw, true, s->p->x.label);
        if (s->p->equal_aspect) {
            fit_ticks(cr, &s->y, s->rh, false, s->p->y.label);
            if (s->has_y2)
                fit_ticks(cr, &s->y2, s->rh, false, s->p->y2.label);
        }
    }

    if (has_text(f->title)) {
        cairo_set_source_rgb(cr, 0, 0, 0);
        td_text_draw(cr, f->title, FS_TITLE, width / 2, PAD * 0.75, 0, 0.5, TD_TEXT_TOP);
    }
    for (int k = 0; k < f->npanels; k++)
        draw_panel(cr, &ps[k]);
    cairo_restore(cr);
    free(ps);
    free(lx);
    if (cairo_status(cr) != CAIRO_STATUS_SUCCESS)
        return cairo_error(cairo_status(cr), err);
    return TD_OK;
}

/* ---- formats and files ---- */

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
            if (has_text(f->title)) {
                char plain[512];
                td_text_utf8(f->title, plain, sizeof plain);
                cairo_pdf_surface_set_metadata(surf, CAIRO_PDF_METADATA_TITLE, plain);
            }
        }
    }
    if (cairo_surface_status(surf) != CAIRO_STATUS_SUCCESS) {
        td_status st = cairo_error(cairo_surface_status(surf), err);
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
            cairo_status_t cs = cairo_surface_write_to_png_stream(surf, write_stream, &s);
            if (cs != CAIRO_STATUS_SUCCESS)
                st = cairo_error(cs, err);
        } else {
            cairo_surface_finish(surf); /* the SVG or PDF is written out here */
            if (cairo_surface_status(surf) != CAIRO_STATUS_SUCCESS)
                st = cairo_error(cairo_surface_status(surf), err);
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
    td_status st = validate(f, err);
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

static void put_number(FILE *out, double v)
{
    if (isnan(v))
        fputs("nan", out);
    else if (isinf(v))
        fputs(v < 0 ? "-inf" : "inf", out);
    else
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

td_status td_plot_write_csv(const td_figure *f, const char *path, td_error *err)
{
    if (!path || !*path)
        return td_fail(err, TD_ERR_INVALID, "no file name given for the CSV");
    td_status st = validate(f, err);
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
        char xbase[128];
        td_text_plain(p->x.label, xbase, sizeof xbase);
        for (int j = 0; j < p->nseries; j++) {
            const td_series *se = &p->series[j];
            csv_col *c = &cols[m];
            c->s = se;
            c->panel = k;
            int n = series_usable(se) ? se->n : 0;
            if (n > rows)
                rows = n;
            const td_series *prev = j > 0 ? &p->series[j - 1] : NULL;
            int pn = prev && series_usable(prev) ? prev->n : 0;
            c->own_x = !(prev && n > 0 && pn == n && prev->x == se->x);
            if (c->own_x) {
                snprintf(c->xname, sizeof c->xname, "panel%d_%s", k + 1, xbase[0] ? xbase : "x");
                unique_name(cols, m, c->xname, sizeof c->xname);
            }
            if (se->column && *se->column)
                snprintf(c->yname, sizeof c->yname, "%s", se->column);
            else {
                char plain[128];
                td_text_plain(se->label, plain, sizeof plain);
                if (plain[0])
                    snprintf(c->yname, sizeof c->yname, "%s", plain);
                else
                    snprintf(c->yname, sizeof c->yname, "panel%d_y%d", k + 1, j + 1);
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
    fputs("# ", out);
    put_comment_text(out, has_text(f->title) ? f->title : "figure");
    fputs("\n", out);
    for (int k = 0; k < f->npanels; k++) {
        const td_panel *p = &f->panels[k];
        fprintf(out, "# panel %d:", k + 1);
        if (has_text(p->title)) {
            fputc(' ', out);
            put_comment_text(out, p->title);
            fputc(';', out);
        }
        fputs(" x: ", out);
        put_comment_text(out, has_text(p->x.label) ? p->x.label : "-");
        fputs("; y: ", out);
        put_comment_text(out, has_text(p->y.label) ? p->y.label : "-");
        for (int j = 0; j < p->nseries; j++)
            if (p->series[j].axis == 1) {
                fputs("; right y: ", out);
                put_comment_text(out, has_text(p->y2.label) ? p->y2.label : "-");
                break;
            }
        fputc('\n', out);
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
            bool have = series_usable(se) && r < se->n;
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
