/* The figure's layout: validation of the figure data, axis ranges from the
 * data, ticks fitted to the axis lengths, margins from the measured labels,
 * and the panel grid with its data rectangles aligned across rows and
 * columns. */
#include "td_plot_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    double lo, hi;
    bool any;
} span;

/* ---- small helpers ---- */

bool plot_finite_pos(double v)
{
    return isfinite(v) && v > 0;
}

bool plot_value_ok(double v, bool log)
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

/* position of v along the axis, 0 at lo and 1 at hi, bounded so that it
 * can become a device coordinate; v must be plot_value_ok */
double plot_frac(const axis *a, double v)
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

bool plot_axis_has(const axis *a, double v)
{
    double mn = fmin(a->lo, a->hi), mx = fmax(a->lo, a->hi);
    double tol = a->log ? 0 : (mx / 2 - mn / 2) * 2e-9;
    return v >= mn - tol && v <= mx + tol;
}

void plot_grid_of(const td_figure *f, int *rows, int *cols)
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
        plot_grid_of(f, &rows, &cols);
        if (rows < 1 || rows > MAX_GRID)
            rows = 1;
        if (cols < 1 || cols > MAX_GRID)
            cols = 1;
    }
    /* a journal column for one column of panels, the page width for more;
     * rows of panels about 0.7 times as high as wide (within 110 .. 180
     * pt), the whole never above the page */
    double w = cols == 1 ? TD_JOURNAL_SINGLE_PT : TD_JOURNAL_DOUBLE_PT;
    double row = fmin(180, fmax(110, 0.7 * w / cols));
    bool shared = f && f->share_x && rows > 1;
    double h = rows * row - (shared ? (rows - 1) * 25 : 0);
    if (f && plot_has_text(f->title))
        h += 16;
    h = fmin(h, TD_JOURNAL_MAX_HEIGHT_PT);
    if (f && plot_finite_pos(f->width_pt) && f->width_pt <= MAX_PAGE_PT)
        w = f->width_pt;
    if (f && plot_finite_pos(f->height_pt) && f->height_pt <= MAX_PAGE_PT)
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

td_status plot_validate(const td_figure *f, td_error *err)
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
    plot_grid_of(f, &rows, &cols);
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
        if (p->nbands < 0 || p->nbands > 4 || p->nmarks < 0 || p->nmarks > 8)
            return td_fail(err, TD_ERR_INVALID, "panel %d: %d bands and %d marks; give 0 .. 4 bands and 0 .. 8 "
                           "marks", k + 1, p->nbands, p->nmarks);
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
            if ((int)s->dash < TD_DASH_AUTO || s->dash > TD_DASH_DASHDOT)
                return td_fail(err, TD_ERR_INVALID, "panel %d, series %d: dash is %d; use a td_dash (TD_DASH_AUTO "
                               ".. TD_DASH_DASHDOT)", k + 1, j + 1, (int)s->dash);
            if ((int)s->marker < TD_MARKER_AUTO || s->marker > TD_MARKER_RING)
                return td_fail(err, TD_ERR_INVALID, "panel %d, series %d: marker is %d; use a td_marker "
                               "(TD_MARKER_AUTO .. TD_MARKER_RING)", k + 1, j + 1, (int)s->marker);
            if (s->axis != 0 && s->axis != 1)
                return td_fail(err, TD_ERR_INVALID, "panel %d, series %d: axis is %d; use 0 (left y axis) or 1 "
                               "(right y axis)", k + 1, j + 1, s->axis);
        }
    }
    return TD_OK;
}

/* ---- ranges and ticks ---- */

bool plot_series_usable(const td_series *s)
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
        if (!plot_series_usable(se))
            continue;
        bool ylog = yspec(p, se->axis)->log;
        for (int i = 0; i < se->n; i++)
            if (plot_value_ok(se->x[i], xlog) && plot_value_ok(se->y[i], ylog))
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
        if (se->axis != which || !plot_series_usable(se))
            continue;
        bool any = false;
        for (int i = 0; i < se->n; i++)
            if (plot_value_ok(se->x[i], x->log) && plot_value_ok(se->y[i], ylog) && plot_axis_has(x, se->x[i])) {
                span_add(&s, se->y[i]);
                any = true;
            }
        if (any && se->kind == TD_SERIES_STEM && !ylog)
            span_add(&s, 0); /* stems stand on zero */
    }
    return s;
}

bool plot_degenerate(double lo, double hi)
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
        bool bad = log ? !(fmax(lo, hi) > fmin(lo, hi) * (1 + 1e-10)) : plot_degenerate(lo, hi);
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
        if (!(hi > lo) || (log ? !(hi > lo * (1 + 1e-10)) : plot_degenerate(lo, hi))) {
            lo = nlo;
            hi = nhi;
        }
    }
    if (log) {
        if (!plot_finite_pos(lo))
            lo = 1;
        if (!plot_finite_pos(hi) || hi == lo)
            hi = lo * 10;
        a->l0 = log10(lo);
        a->l1 = log10(hi);
        if (!(fabs(a->l1 - a->l0) > 1e-12)) {
            lo = 1;
            hi = 10;
            a->l0 = 0;
            a->l1 = 1;
        }
    } else if (!isfinite(lo) || !isfinite(hi) || plot_degenerate(lo, hi)) {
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
        if (plot_axis_has(a, t.v[i]))
            t.v[n++] = t.v[i];
    t.n = n;
    a->ticks = t;
    a->label_w = a->label_asc = a->label_desc = a->first_w = a->last_w = 0;
    td_ticks shown = t;
    a->scaled = false;
    a->offset = 0;
    /* a log axis over a fraction of a decade has linear ticks: labelled as a linear axis's */
    bool linear = !a->log;
    if (a->log && t.n >= 2 && t.step > 0 && t.v[0] > 0) {
        double e0 = log10(t.v[0]), de = log10(t.v[1] / t.v[0]);
        linear = !(fabs(e0 - round(e0)) < 1e-9 && fabs(de - t.step) < 1e-9);
    }
    /* a span tiny beside the values: the ticks labelled as offsets from a
     * round value (in the axis label), never with six significant digits */
    double mag = 0;
    for (int i = 0; i < t.n; i++)
        mag = fmax(mag, fabs(t.v[i]));
    if (linear && t.n >= 2 && mag > 0 && t.step > 0 &&
        exponent_of(mag) - exponent_of(t.step) + (fabs(t.step / pow(10.0, exponent_of(t.step)) - 2.5) < 1e-6)
            >= 5) {
        double extent = t.v[t.n - 1] - t.v[0];
        double q = pow(10.0, ceil(log10(extent)) + 1); /* a round offset: 1000, not 1000.001 */
        double off = floor(t.v[0] / q) * q;
        if (isfinite(off) && off != 0) {
            a->offset = off;
            mag = 0;
            for (int i = 0; i < t.n; i++) {
                shown.v[i] = t.v[i] - off;
                mag = fmax(mag, fabs(shown.v[i]));
            }
            shown.exponent = mag >= 1e5 || (mag > 0 && mag < 1e-3);
            int es = exponent_of(t.step);
            shown.decimals = es < 0 ? -es + (fabs(t.step / pow(10.0, es) - 2.5) < 1e-6) : 0;
        }
    }
    /* one factor for the axis reads better than 10^e on every tick */
    if (linear && shown.exponent && mag > 0 && shown.step > 0) {
        int e = exponent_of(mag), es = exponent_of(shown.step);
        double sm = shown.step / pow(10.0, es);
        for (int i = 0; i < t.n; i++)
            shown.v[i] = scale10(shown.v[i], -e);
        shown.step = scale10(shown.step, -e);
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
double plot_tick_spacing(const axis *a, double length)
{
    double best = INFINITY;
    for (int i = 1; i < a->ticks.n; i++) {
        double d = fabs(plot_frac(a, a->ticks.v[i]) - plot_frac(a, a->ticks.v[i - 1])) * length;
        if (d < best)
            best = d;
    }
    return best;
}

/* tick intervals wanted along an axis of len points */
static int x_target(double len)
{
    int t = (int)lround(len / 50);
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
    char with_offset[600];
    if (a->offset != 0) {
        /* "k_{o} (N/m)" -> "k_{o} − 1000 (N/m)": the ticks read as k_o − 1000 */
        char num[64];
        snprintf(num, sizeof num, "%.12g", fabs(a->offset));
        size_t n = strlen(l);
        while (n > 0 && l[n - 1] == ' ')
            n--;
        const char *open = NULL;
        if (n > 0 && l[n - 1] == ')')
            for (const char *c = l; c < l + n - 1; c++)
                if (*c == '(')
                    open = c;
        size_t head = open ? (size_t)(open - l) : n;
        while (head > 0 && l[head - 1] == ' ')
            head--;
        snprintf(with_offset, sizeof with_offset, "%.*s %s %s%s%s", (int)head, l,
                 a->offset > 0 ? "\xe2\x88\x92" : "+", num, open ? " " : "", open ? open : "");
        l = with_offset;
    }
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
void plot_fit_ticks(cairo_t *cr, axis *a, double length, bool horizontal, const char *label)
{
    int target = horizontal ? x_target(length) : y_target(length);
    make_ticks(cr, a, target);
    while (target > 2 && a->ticks.n > 2) {
        double need = horizontal ? a->label_w + 8 : (a->label_asc + a->label_desc) * 1.8;
        if (plot_tick_spacing(a, length) >= need)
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

/* ranges of every panel (shared x columns together), for data areas of the
 * given sizes */
static void compute_ranges(const td_figure *f, pstate *ps, int cols, const double *len_x, const double *len_y)
{
    for (int k = 0; k < f->npanels; k++) {
        pstate *s = &ps[k];
        const td_panel *p = s->p;
        if (s->fills || s->blank)
            continue;
        bool xlog = p->x.log;
        double elo = p->x.lo, ehi = p->x.hi;
        span xs = x_data(p, xlog);
        if (f->share_x) {
            /* one x axis per column: the bottom panel's scale, the union of the data, explicit limits of any */
            int bottom = k;
            for (int q = k + cols; q < f->npanels; q += cols)
                if (!ps[q].blank)
                    bottom = q;
            xlog = f->panels[bottom].x.log;
            xs.any = false;
            bool have_lo = false, have_hi = false;
            for (int q = s->col; q < f->npanels; q += cols) {
                if (ps[q].fills || ps[q].blank)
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

double plot_text_h(cairo_t *cr, const char *markup, double size)
{
    if (!markup || !*markup)
        return 0;
    td_text_extent e;
    td_text_measure(cr, markup, size, &e);
    return e.ascent + e.descent;
}

bool plot_has_text(const char *s)
{
    return s && *s;
}

/* the width a panel title may take in a cell cell_w wide: the cell less
 * its pads and the tag */
static double title_avail(const pstate *s, double cell_w)
{
    return fmax(20, cell_w - PAD - (s->tag[0] && !s->title_above ? s->tag_w + 6 : 0));
}

/* the title beside the tag, or above it when too little room is left there */
void plot_title_place(cairo_t *cr, pstate *s, double cell_w, int max_lines)
{
    s->title_above = false;
    if (s->tag[0] && title_avail(s, cell_w) < 0.4 * (cell_w - PAD))
        s->title_above = true;
    plot_title_layout(cr, s, title_avail(s, cell_w), max_lines);
}

double plot_header_h(const pstate *s)
{
    double tag = s->tag[0] ? s->tag_h : 0;
    double title = s->title.lines > 0 ? s->title.lines * (s->title.line_h + 1.5) - 1.5 : 0;
    return s->title_above && title > 0 ? tag + 1.5 + title : fmax(tag, title);
}

/* markup break points: spaces outside braces and not ending a command
 * (whose space is part of the text, "\mu m") */
static bool break_ok(const char *t, size_t i)
{
    if (t[i] != ' ')
        return false;
    int depth = 0;
    for (size_t k = 0; k < i; k++) {
        if (t[k] == '\\' && t[k + 1]) {
            k++;
            continue;
        }
        depth += t[k] == '{' ? 1 : t[k] == '}' ? -1 : 0;
    }
    if (depth != 0)
        return false;
    size_t k = i;
    while (k > 0 && ((t[k - 1] >= 'a' && t[k - 1] <= 'z') || (t[k - 1] >= 'A' && t[k - 1] <= 'Z')))
        k--;
    return !(k > 0 && t[k - 1] == '\\');
}

static double markup_w(cairo_t *cr, const char *t, double size)
{
    td_text_extent e;
    td_text_measure(cr, t, size, &e);
    return e.width;
}

/* t shortened at break points (or, for one long word, characters) until it
 * fits with an ellipsis */
static void ellipsize(cairo_t *cr, char *t, double size, double avail)
{
    static const char dots[] = "\xe2\x80\xa6";
    if (markup_w(cr, t, size) <= avail)
        return;
    size_t n = strlen(t);
    char buf[600];
    while (n > 0) {
        size_t cut = n;
        while (cut > 0 && !break_ok(t, cut - 1))
            cut--;
        if (cut > 1)
            n = cut - 1; /* before the space */
        else {
            n--;
            while (n > 0 && ((unsigned char)t[n] & 0xc0) == 0x80)
                n--;
        }
        snprintf(buf, sizeof buf, "%.*s%s", (int)n, t, dots);
        if (markup_w(cr, buf, size) <= avail || n == 0)
            break;
    }
    snprintf(t, 600, "%s", buf);
}

void plot_fit_text(cairo_t *cr, const char *text, double size, double min_size, double avail, int max_lines,
                   plot_fitted *out)
{
    out->size = size;
    out->lines = 0;
    out->line_h = 0;
    out->text[0][0] = out->text[1][0] = '\0';
    if (!plot_has_text(text) || max_lines < 1)
        return;
    out->lines = 1;
    snprintf(out->text[0], sizeof out->text[0], "%s", text);
    if (markup_w(cr, text, size) > avail) {
        out->size = min_size;
        if (markup_w(cr, text, min_size) > avail) {
            size_t n = strlen(text), best = 0;
            if (max_lines >= 2)
                for (size_t i = 1; i < n && i < sizeof out->text[0] - 1; i++)
                    if (break_ok(text, i)) {
                        snprintf(out->text[0], sizeof out->text[0], "%.*s", (int)i, text);
                        if (markup_w(cr, out->text[0], min_size) <= avail)
                            best = i;
                        else
                            break;
                    }
            if (best > 0) {
                out->lines = 2;
                snprintf(out->text[0], sizeof out->text[0], "%.*s", (int)best, text);
                snprintf(out->text[1], sizeof out->text[1], "%s", text + best + 1);
                ellipsize(cr, out->text[1], min_size, avail);
            } else {
                snprintf(out->text[0], sizeof out->text[0], "%s", text);
                ellipsize(cr, out->text[0], min_size, avail);
            }
        }
    }
    out->line_h = plot_text_h(cr, "(Ag)", out->size);
}

/* the title at its size if it fits, else at FS_TITLE_MIN, else on two
 * lines at a break point, the second ellipsized if need be */
void plot_title_layout(cairo_t *cr, pstate *s, double avail, int max_lines)
{
    plot_fit_text(cr, s->p->title, FS_PANEL_TITLE, FS_TITLE_MIN, avail, max_lines, &s->title);
}

/* mark labels in row 0 above the frame, else row 1, else inside the data */
static void mark_layout(cairo_t *cr, pstate *s, double rw)
{
    const td_panel *p = s->p;
    int nm = p->nmarks < 0 ? 0 : p->nmarks > 8 ? 8 : p->nmarks;
    double end[2] = {-INFINITY, -INFINITY};
    s->mark_rows = 0;
    int order[8];
    for (int m = 0; m < nm; m++)
        order[m] = m;
    for (int a = 1; a < nm; a++) /* by x: a few marks, insertion sort */
        for (int b = a; b > 0 && p->mark[order[b]].x < p->mark[order[b - 1]].x; b--) {
            int t = order[b];
            order[b] = order[b - 1];
            order[b - 1] = t;
        }
    for (int q = 0; q < nm; q++) {
        int m = order[q];
        double x = p->mark[m].x;
        s->mark_row[m] = -2;
        if (!plot_has_text(p->mark[m].label) || !plot_value_ok(x, s->x.log) || !plot_axis_has(&s->x, x))
            continue;
        double w = markup_w(cr, p->mark[m].label, FS_MARK);
        double c = plot_frac(&s->x, x) * rw;
        double lo = c - w / 2, hi = c + w / 2;
        int row = -1;
        for (int r = 0; r < 2 && row < 0; r++)
            if (lo >= end[r] + 2) {
                row = r;
                end[r] = hi;
            }
        s->mark_row[m] = row;
        if (row + 1 > s->mark_rows)
            s->mark_rows = row + 1;
    }
}

static void panel_margins(cairo_t *cr, const td_figure *f, pstate *s, double est_w, double est_h, double cell_w)
{
    const td_panel *p = s->p;
    double ylab = plot_text_h(cr, s->y.text, FS_LABEL);
    s->ml = PAD + (ylab > 0 ? ylab + LABEL_GAP : 0) + s->y.label_w + TICK_GAP + TICK_LEN;
    if (s->x_labels) /* the first x tick label reaches left of the frame */
        s->ml = fmax(s->ml, PAD + s->x.first_w / 2);
    if (s->has_y2) {
        double y2lab = plot_text_h(cr, s->y2.text, FS_LABEL);
        s->mr = PAD + (y2lab > 0 ? y2lab + LABEL_GAP : 0) + s->y2.label_w + TICK_GAP + TICK_LEN;
    } else
        s->mr = PAD + (s->x_labels ? s->x.last_w / 2 : 0);
    s->cb_w = 0;
    if (p->colorbar_label) {
        s->cb_w =
            td_plot_colorbar(cr, 0, 0, CB_W, est_h, p->colorbar_lo, p->colorbar_hi, p->colorbar_label,
                             p->colorbar_map, false);
        s->mr = (s->has_y2 ? s->mr - PAD : 0) + CB_GAP + s->cb_w + PAD;
    }
    /* above the frame, upwards: mark labels, a legend put outside, the tag and title */
    mark_layout(cr, s, est_w);
    plot_title_place(cr, s, cell_w, 2);
    double head = plot_header_h(s);
    double above = HEAD_GAP;
    if (s->mark_rows > 0)
        above += s->mark_rows * (plot_text_h(cr, "A", FS_MARK) + 1.5) + 1;
    if (s->legend_outside) {
        s->legend_out_h = plot_legend_outside_height(cr, s, s->cw > 0 ? plot_legend_outside_width(s, s->cw) : est_w);
        above += s->legend_out_h + HEAD_GAP;
    }
    if (head > 0)
        above += head + PAD / 2;
    double half_label = (s->y.label_asc + s->y.label_desc) / 2 + 1;
    s->mt = fmax(fmax(PAD * 0.75, half_label + 2), head > 0 || s->mark_rows > 0 || s->legend_outside ? above : 0);
    if (s->x_labels) {
        double xlab = plot_text_h(cr, s->x.text, FS_LABEL);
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
        if (s->fills || s->blank)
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

void plot_equal_aspect(pstate *s)
{
    if (!s->p->equal_aspect || s->x.log || s->y.log)
        return;
    double dx = fabs(s->x.hi / 2 - s->x.lo / 2) * 2, dy = fabs(s->y.hi / 2 - s->y.lo / 2) * 2;
    double sx = s->rw / dx, sy = s->rh / dy;
    if (!plot_finite_pos(sx) || !plot_finite_pos(sy))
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

void plot_layout_pass(cairo_t *cr, const td_figure *f, pstate *ps, int rows, int cols, double top, double width,
                      double height, const double *lx, const double *ly)
{
    compute_ranges(f, ps, cols, lx, ly);
    for (int k = 0; k < f->npanels; k++) {
        pstate *s = &ps[k];
        if (s->blank)
            continue;
        if (s->fills) {
            plot_title_place(cr, s, width / cols, 2);
            continue;
        }
        plot_fit_ticks(cr, &s->x, lx[k], true, s->p->x.label);
        plot_fit_ticks(cr, &s->y, ly[k], false, s->p->y.label);
        if (s->has_y2)
            plot_fit_ticks(cr, &s->y2, ly[k], false, s->p->y2.label);
        panel_margins(cr, f, s, lx[k], ly[k], width / cols);
    }
    place(f, ps, rows, cols, 0, top, width, height - top);
}
