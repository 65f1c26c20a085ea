/* Nice ticks: steps of 1, 2, 2.5 or 5 x 10^k, tick values computed as
 * (k m) / 10^-e with both operands exact, so that a tick is the double
 * nearest its decimal value (0.3, not 3 x 0.1); labels printed with just the
 * digits the step needs. Every input, however degenerate, ends in a small
 * bounded loop and a non-empty tick set. */
#include "td_plot.h"

#include <float.h>
#include <stdlib.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static const double mults[4] = {1, 2, 2.5, 5};

/* ticks that are decades (not the linear ticks of a fraction of a decade,
 * whose step may be 1 or more too) */
static bool decade_ticks(const td_ticks *t)
{
    if (t->n < 2 || t->step < 1 || !(t->v[0] > 0))
        return false;
    double e0 = log10(t->v[0]), de = log10(t->v[1] / t->v[0]);
    return fabs(e0 - round(e0)) < 1e-9 && fabs(de - t->step) < 1e-9;
}

/* Spans narrower than this (absolute, or relative to the values) cannot be
 * labelled sensibly in doubles: the range is widened around its middle. */
#define MIN_SPAN 1e-303
#define MIN_REL_SPAN 1e-10

/* 10^e, exact for |e| <= 22 (the powers of ten a double holds exactly) */
static double pow10i(int e)
{
    if (e >= 0 && e <= 22) {
        double p = 1;
        for (int i = 0; i < e; i++)
            p *= 10;
        return p;
    }
    return pow(10.0, e);
}

/* k * mult * 10^e as the double nearest the decimal value where possible */
static double tick_value(double k, int mi, int e)
{
    double num = k * mults[mi]; /* exact: |k| < 2^50 and mults are halves */
    if (e >= 0)
        return num * pow10i(e);
    if (e >= -22)
        return num / pow10i(-e);
    return num * pow10i(e);
}

static double step_value(int mi, int e)
{
    return tick_value(1, mi, e);
}

/* m x 10^e, the double nearest the decimal value where possible */
static double scaled(double m, int e)
{
    if (e >= 0)
        return m * pow10i(e);
    if (e >= -22)
        return m / pow10i(-e);
    return m * pow10i(e);
}

/* The sane range behind every tick computation: finite, lo < hi, not too narrow. */
static void sanitize(double *plo, double *phi)
{
    double lo = *plo, hi = *phi;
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
    double mag = fmax(fabs(lo), fabs(hi));
    double half_span = hi / 2 - lo / 2; /* no overflow for values near DBL_MAX */
    if (half_span * 2 < MIN_SPAN || half_span * 2 <= mag * MIN_REL_SPAN) {
        double mid = lo / 2 + hi / 2;
        if (fabs(mid) < 1e-290) {
            lo = -1;
            hi = 1;
        } else {
            double d = fabs(mid) * 0.1;
            lo = mid - d;
            hi = mid + d;
            if (!isfinite(lo))
                lo = -DBL_MAX;
            if (!isfinite(hi))
                hi = DBL_MAX;
        }
    }
    *plo = lo;
    *phi = hi;
}

static int clamp_target(int target)
{
    if (target <= 0)
        return 5;
    if (target < 2)
        return 2;
    if (target > TD_MAX_TICKS - 4)
        return TD_MAX_TICKS - 4;
    return target;
}

/* the smallest nice step >= raw, as mults[*mi] x 10^*e */
static void nice_step(double raw, int *mi, int *e)
{
    int ex = (int)floor(log10(raw));
    double f = raw / pow10i(ex);
    if (f < 1) {
        ex--;
        f *= 10;
    } else if (f >= 10) {
        ex++;
        f /= 10;
    }
    for (int i = 0; i < 4; i++)
        if (mults[i] >= f * (1 - 1e-12)) {
            *mi = i;
            *e = ex;
            return;
        }
    *mi = 0;
    *e = ex + 1;
}

static void step_up(int *mi, int *e)
{
    if (*mi < 3)
        (*mi)++;
    else {
        *mi = 0;
        (*e)++;
    }
}

/* The multiples of the step inside [lo, hi]: k from *k0 to *k1. */
static int count_ticks(double lo, double hi, int mi, int e, double *k0, double *k1)
{
    double step = step_value(mi, e);
    if (!isfinite(step) || step <= 0)
        return 0;
    double a = ceil(lo / step), b = floor(hi / step);
    if (!isfinite(a) || !isfinite(b) || b - a > 4 * TD_MAX_TICKS)
        return 4 * TD_MAX_TICKS;
    /* the division rounds; settle the ends on the exact tick values */
    for (int i = 0; i < 3 && tick_value(a - 1, mi, e) >= lo; i++)
        a--;
    for (int i = 0; i < 3 && tick_value(a, mi, e) < lo; i++)
        a++;
    for (int i = 0; i < 3 && tick_value(b + 1, mi, e) <= hi; i++)
        b++;
    for (int i = 0; i < 3 && tick_value(b, mi, e) > hi; i++)
        b--;
    *k0 = a;
    *k1 = b;
    return b >= a ? (int)(b - a) + 1 : 0;
}

/* digits after the point of the mantissa of |v| printed with at most 15 */
static int mantissa_digits(double m)
{
    for (int d = 0; d < 15; d++) {
        double s = pow10i(d);
        if (fabs(m * s - nearbyint(m * s)) <= 1e-9 * fmax(1, fabs(m * s)))
            return d;
    }
    return 15;
}

/* v / 10^e without overflow or a subnormal divisor */
static double mantissa_of(double v, int e)
{
    if (e < -290)
        return v * 1e300 / pow10i(e + 300);
    return v / pow10i(e);
}

static int exponent_of(double v)
{
    int e = (int)floor(log10(fabs(v)));
    double m = fabs(mantissa_of(v, e));
    /* log10 may round across a power of ten */
    if (m >= 10 * (1 - 1e-12))
        e++;
    else if (m < 1 * (1 - 1e-12))
        e--;
    return e;
}

static void set_exponent(td_ticks *t)
{
    double mag = 0;
    for (int i = 0; i < t->n; i++)
        mag = fmax(mag, fabs(t->v[i]));
    t->exponent = mag >= 1e5 || (mag > 0 && mag < 1e-3);
    if (t->exponent) {
        int d = 0;
        for (int i = 0; i < t->n; i++)
            if (t->v[i] != 0) {
                int e = exponent_of(t->v[i]);
                int di = mantissa_digits(mantissa_of(t->v[i], e));
                if (di > d)
                    d = di;
            }
        t->decimals = d;
    }
}

/* How well a step suits a range (lower is better), after Talbot, Lin and
 * Hanrahan's extended Wilkinson: about target + 1 ticks (crowding a little
 * worse than sparseness), ticks or axis ends covering the data, and 2.5 a
 * little less simple than 1, 2 and 5. */
static double step_score(int n, double coverage, int mi, int target)
{
    double want = target + 1;
    double dev = (n - want) / want;
    dev = dev > 0 ? 1.2 * dev : -dev;
    return dev + 2.5 * (1 - coverage) + (mi == 2 ? 0.15 : 0);
}

/* the ticks of a sanitized range, and their step as mults[*pmi] x 10^*pe */
static void linear_core(double lo, double hi, int target, td_ticks *t, int *pmi, int *pe)
{
    memset(t, 0, sizeof *t);
    double half_span = hi / 2 - lo / 2;
    /* from steps giving about three times the ticks wanted, upwards */
    int mi, e;
    nice_step(half_span * 2 / (3.0 * (target + 1)), &mi, &e);
    if (!isfinite(half_span * 2))
        nice_step(half_span / (1.5 * (target + 1)), &mi, &e);
    double best = INFINITY, k0 = 0;
    int n = 0, bmi = 0, be = 0;
    for (int iter = 0; iter < 20; iter++) {
        double a, b;
        int c = count_ticks(lo, hi, mi, e, &a, &b);
        if (c >= 2 && c <= TD_MAX_TICKS) {
            double cov = (tick_value(b, mi, e) / 2 - tick_value(a, mi, e) / 2) / half_span;
            double sc = step_score(c, cov, mi, target);
            if (sc < best) {
                best = sc;
                bmi = mi;
                be = e;
                k0 = a;
                n = c;
            }
        } else if (c < 2 && n >= 2)
            break; /* larger steps only give fewer */
        step_up(&mi, &e);
    }
    if (n < 2) {
        /* not reachable for a sanitized range; still, never an empty set */
        t->n = 2;
        t->v[0] = lo;
        t->v[1] = hi;
        t->step = hi - lo;
        t->decimals = 6;
        t->exponent = true;
        *pmi = 0;
        *pe = 0;
        return;
    }
    mi = bmi;
    e = be;
    t->n = n;
    for (int i = 0; i < n; i++) {
        double v = tick_value(k0 + i, mi, e);
        t->v[i] = v == 0 ? 0 : v; /* no -0 */
    }
    t->step = step_value(mi, e);
    int dec = -e + (mi == 2 ? 1 : 0);
    t->decimals = dec > 0 ? dec : 0;
    set_exponent(t);
    *pmi = mi;
    *pe = e;
}

void td_ticks_linear(double lo, double hi, int target, td_ticks *t)
{
    int mi, e;
    sanitize(&lo, &hi);
    linear_core(lo, hi, clamp_target(target), t, &mi, &e);
}

/* ---- log axes ---- */

static void sanitize_log(double *plo, double *phi)
{
    double lo = *plo, hi = *phi;
    bool okl = isfinite(lo) && lo > 0, okh = isfinite(hi) && hi > 0;
    if (!okl && !okh) {
        lo = 1;
        hi = 10;
    } else if (!okl)
        lo = hi / 100;
    else if (!okh)
        hi = lo * 100;
    if (lo > hi) {
        double t = lo;
        lo = hi;
        hi = t;
    }
    if (lo < 1e-300)
        lo = 1e-300;
    if (hi > 1e300)
        hi = 1e300;
    if (hi <= lo * (1 + MIN_REL_SPAN)) {
        double v = lo;
        lo = v / 2;
        hi = v * 2;
        if (lo < 1e-300)
            lo = 1e-300;
        if (hi > 1e300)
            hi = 1e300;
        if (hi <= lo) {
            lo = 1e299;
            hi = 1e300;
        }
    }
    *plo = lo;
    *phi = hi;
}

/* decade exponents inside [lo, hi] */
static void decades(double lo, double hi, int *e0, int *e1)
{
    int a = (int)ceil(log10(lo) - 1e-9), b = (int)floor(log10(hi) + 1e-9);
    if (pow10i(a) < lo)
        a++;
    if (pow10i(b) > hi)
        b--;
    *e0 = a;
    *e1 = b;
}

/* decade steps 1, 2, 5, 10, 20, 50, ... */
static int decade_step(int index)
{
    static const int m[3] = {1, 2, 5};
    int s = m[index % 3];
    for (int i = 0; i < index / 3; i++)
        s *= 10;
    return s;
}

static int floor_div(int a, int b)
{
    return a >= 0 ? a / b : -((-a + b - 1) / b);
}

/* ticks m x 10^e for the mantissas given, inside [lo, hi] */
static int within_decades(double lo, double hi, const int *ms, int nm, td_ticks *t)
{
    int e0 = (int)floor(log10(lo)) - 1, e1 = (int)floor(log10(hi)) + 1;
    int n = 0;
    for (int e = e0; e <= e1; e++)
        for (int i = 0; i < nm; i++) {
            double v = scaled(ms[i], e);
            if (v >= lo && v <= hi) {
                if (n == TD_MAX_TICKS)
                    return n + 1;
                t->v[n++] = v;
            }
        }
    return n;
}

static void finish_log_labels(td_ticks *t)
{
    int d = 0;
    for (int i = 0; i < t->n; i++) {
        int di = mantissa_digits(t->v[i]);
        if (di > d)
            d = di;
    }
    t->decimals = d;
    set_exponent(t);
}

void td_ticks_log(double lo, double hi, int target, td_ticks *t)
{
    memset(t, 0, sizeof *t);
    target = clamp_target(target);
    sanitize_log(&lo, &hi);
    int e0, e1;
    decades(lo, hi, &e0, &e1);
    int ndec = e1 - e0 + 1;
    /* decades when they give three ticks or more, every 1, 2, 5, 10, ...
     * of them */
    if (ndec >= 3) {
        for (int si = 0; si < 12; si++) {
            int s = decade_step(si);
            int a = -floor_div(-e0, s), b = floor_div(e1, s);
            int n = b - a + 1;
            if (n > target + 1 && n > 3)
                continue;
            if (n < 3 && si > 0) {
                s = decade_step(si - 1);
                a = -floor_div(-e0, s);
                b = floor_div(e1, s);
                n = b - a + 1;
            }
            if (n > TD_MAX_TICKS)
                n = TD_MAX_TICKS;
            t->n = n;
            for (int i = 0; i < n; i++)
                t->v[i] = pow10i((a + i) * s);
            t->step = s;
            t->log = true;
            t->decimals = 0;
            t->exponent = true;
            return;
        }
    }
    /* fewer decades: mantissas within each, the set whose count is nearest
     * the target among those giving three ticks or more (a tie keeps the
     * sparser; 1-2-5 counts one tick nearer) */
    static const int m13[2] = {1, 3}, m125[3] = {1, 2, 5}, m1235[4] = {1, 2, 3, 5},
                     m19[9] = {1, 2, 3, 4, 5, 6, 7, 8, 9};
    static const int *const sets[4] = {m13, m125, m1235, m19};
    static const int sizes[4] = {2, 3, 4, 9};
    int best = -1, best_dev = 0;
    for (int c = 0; c < 4; c++) {
        td_ticks probe;
        int n = within_decades(lo, hi, sets[c], sizes[c], &probe);
        if (n < 3 || n > TD_MAX_TICKS)
            continue;
        int dev = abs(n - (target + 1)) - (c == 1 ? 1 : 0); /* 1-2-5 reads best */
        if (best < 0 || dev < best_dev) {
            best = c;
            best_dev = dev;
        }
    }
    if (best >= 0) {
        t->n = within_decades(lo, hi, sets[best], sizes[best], t);
        t->step = 0;
        t->log = true;
        finish_log_labels(t);
        return;
    }
    /* a fraction of a decade: linear ticks read as well */
    td_ticks_linear(lo, hi, target, t);
    t->log = true;
}

/* the largest 1-2-5 value <= a, the smallest >= b (a, b > 0, sanitized) */
static double below_125(double a)
{
    static const int m[3] = {1, 2, 5};
    int e1 = (int)floor(log10(a)) + 1;
    for (int e = e1; e >= e1 - 3; e--)
        for (int i = 2; i >= 0; i--) {
            double v = scaled(m[i], e);
            if (v <= a && v > 0)
                return v;
        }
    return a;
}

static double above_125(double b)
{
    static const int m[3] = {1, 2, 5};
    int e0 = (int)floor(log10(b)) - 1;
    for (int e = e0; e <= e0 + 3; e++)
        for (int i = 0; i < 3; i++) {
            double v = scaled(m[i], e);
            if (v >= b && isfinite(v))
                return v;
        }
    return b;
}

void td_ticks_nice_range(double *lo, double *hi, int target, bool log)
{
    if (!lo || !hi)
        return;
    double a = *lo, b = *hi;
    td_ticks t;
    if (log) {
        sanitize_log(&a, &b);
        td_ticks_log(a, b, target, &t);
        if (!decade_ticks(&t)) { /* a range that, widened to decades, holds three of them is widened so */
            double wa = pow10i((int)floor(log10(a) + 1e-9)), wb = pow10i((int)ceil(log10(b) - 1e-9));
            if (wa > 0 && isfinite(wb) && log10(wb) - log10(wa) >= 2 - 1e-9)
                td_ticks_log(wa, wb, target, &t);
        }
        if (decade_ticks(&t)) {
            /* widened to the decade step; the wider range may want a larger step: again */
            double na = a, nb = b;
            for (int round = 0; round < 3; round++) {
                int s = (int)t.step;
                int e0 = (int)floor(log10(a) + 1e-9), e1 = (int)ceil(log10(b) - 1e-9);
                if (pow10i(e0) > a)
                    e0--;
                if (pow10i(e1) < b)
                    e1++;
                na = pow10i(floor_div(e0, s) * s);
                nb = pow10i(-floor_div(-e1, s) * s);
                if (!(na > 0 && na <= a))
                    na = a;
                if (!(isfinite(nb) && nb >= b))
                    nb = b;
                td_ticks t2;
                td_ticks_log(na, nb, target, &t2);
                if (t2.step == t.step)
                    break;
                t = t2;
                if (!decade_ticks(&t))
                    break;
            }
            *lo = na;
            *hi = nb;
        } else if (t.step == 0) {
            *lo = below_125(a);
            *hi = above_125(b);
        } else {
            td_ticks_nice_range(&a, &b, target, false);
            *lo = a > 0 ? a : *lo;
            *hi = b;
        }
        return;
    }
    sanitize(&a, &b);
    target = clamp_target(target);
    /* the same search as for the ticks, each step judged on the range it widens to */
    double half_span = b / 2 - a / 2;
    int mi, e;
    nice_step(half_span * 2 / (3.0 * (target + 1)), &mi, &e);
    if (!isfinite(half_span * 2))
        nice_step(half_span / (1.5 * (target + 1)), &mi, &e);
    struct {
        double score, lo, hi;
    } cand[20];
    int nc = 0;
    for (int iter = 0; iter < 20; iter++) {
        double step = step_value(mi, e);
        double ka = floor(a / step), kb = ceil(b / step);
        if (isfinite(ka) && isfinite(kb) && kb - ka <= 4 * TD_MAX_TICKS) {
            if (tick_value(ka + 1, mi, e) <= a)
                ka++;
            if (tick_value(ka, mi, e) > a)
                ka--;
            if (tick_value(kb - 1, mi, e) >= b)
                kb--;
            if (tick_value(kb, mi, e) < b)
                kb++;
            double na = tick_value(ka, mi, e), nb = tick_value(kb, mi, e);
            int n = (int)(kb - ka) + 1;
            if (isfinite(na) && isfinite(nb) && n >= 2 && n <= TD_MAX_TICKS) {
                double cov = half_span / (nb / 2 - na / 2);
                cand[nc].score = step_score(n, cov, mi, target);
                cand[nc].lo = na;
                cand[nc].hi = nb;
                nc++;
            } else if (n < 2 && nc > 0)
                break;
        }
        step_up(&mi, &e);
    }
    /* the best widening whose own ticks end on its ends (a wider range may
     * choose another step); failing that, the best */
    double blo = a, bhi = b;
    bool chosen = false;
    for (int round = 0; round < nc && !chosen; round++) {
        int bi = -1;
        for (int i = 0; i < nc; i++)
            if (cand[i].score < INFINITY && (bi < 0 || cand[i].score < cand[bi].score))
                bi = i;
        if (bi < 0)
            break;
        if (round == 0) {
            blo = cand[bi].lo;
            bhi = cand[bi].hi;
        }
        td_ticks_linear(cand[bi].lo, cand[bi].hi, target, &t);
        if (t.v[0] == cand[bi].lo && t.v[t.n - 1] == cand[bi].hi) {
            blo = cand[bi].lo;
            bhi = cand[bi].hi;
            chosen = true;
        }
        cand[bi].score = INFINITY;
    }
    *lo = blo == 0 ? 0 : blo;
    *hi = bhi == 0 ? 0 : bhi;
}

/* ---- labels ---- */

typedef enum { STYLE_UTF8, STYLE_MARKUP } label_style;

static const char *const superscripts[10] = {"\xe2\x81\xb0", "\xc2\xb9",     "\xc2\xb2",     "\xc2\xb3",
                                             "\xe2\x81\xb4", "\xe2\x81\xb5", "\xe2\x81\xb6", "\xe2\x81\xb7",
                                             "\xe2\x81\xb8", "\xe2\x81\xb9"};
static const char sup_minus[] = "\xe2\x81\xbb";
static const char true_minus[] = "\xe2\x88\x92";
static const char times[] = "\xc3\x97";

/* "%.*f" without a sign on zero, and without trailing zeros when trim */
static void fixed(double v, int decimals, bool trim, char *out, size_t size)
{
    snprintf(out, size, "%.*f", decimals, v);
    if (strncmp(out, "-", 1) == 0) { /* -0.00 is 0.00 */
        bool zero = true;
        for (const char *c = out + 1; *c; c++)
            if (*c >= '1' && *c <= '9')
                zero = false;
        if (zero)
            memmove(out, out + 1, strlen(out));
    }
    if (trim && strchr(out, '.')) {
        size_t n = strlen(out);
        while (n > 0 && out[n - 1] == '0')
            out[--n] = '\0';
        if (n > 0 && out[n - 1] == '.')
            out[--n] = '\0';
    }
    if (strcmp(out, "-0") == 0)
        snprintf(out, size, "0");
}

static void format_label(const td_ticks *t, double v, char *buf, size_t size, label_style style)
{
    if (!buf || size == 0)
        return;
    buf[0] = '\0';
    if (isnan(v)) {
        snprintf(buf, size, "NaN");
        return;
    }
    if (isinf(v)) {
        snprintf(buf, size, "%s%s", v < 0 ? (style == STYLE_MARKUP ? true_minus : "-") : "",
                 style == STYLE_MARKUP ? "\xe2\x88\x9e" : "inf");
        return;
    }
    bool exponent = t ? t->exponent : (fabs(v) >= 1e5 || (v != 0 && fabs(v) < 1e-3));
    int decimals = t ? t->decimals : mantissa_digits(v);
    if (decimals > 17)
        decimals = 17;
    if (decimals < 0)
        decimals = 0;
    /* a value far off this tick set's scale still prints sensibly */
    if (!exponent && (fabs(v) >= 1e15 || (v != 0 && fabs(v) < 1e-15 && (!t || t->step == 0))))
        exponent = true;
    /* a figure's labels of a linear axis (or a log axis's linear ticks
     * over a fraction of a decade) all have its decimals ("0.0 0.5 1.0");
     * log ticks, a lone value and the terminal's (narrow) labels only the
     * digits they need ("0.1 1 10", "0 0.5 1") */
    bool trim = !t || style == STYLE_UTF8 || (t->log && (t->step == 0 || decade_ticks(t)));
    /* noise around zero (a sum landing on 1e-17) is zero */
    double zero_tol = t && t->step > 0 && !t->log ? t->step * 1e-9 : 0;
    if (v == 0 || fabs(v) <= zero_tol) {
        if (trim || exponent || decimals == 0)
            snprintf(buf, size, "0");
        else
            snprintf(buf, size, "%.*f", decimals, 0.0);
        return;
    }
    char num[400];
    const char *minus = style == STYLE_MARKUP ? true_minus : "-";
    if (!exponent) {
        fixed(v, decimals, trim, num, sizeof num);
        if (num[0] == '-' && style == STYLE_MARKUP)
            snprintf(buf, size, "%s%s", true_minus, num + 1);
        else
            snprintf(buf, size, "%s", num);
        return;
    }
    int e = exponent_of(v);
    double m = v / pow10i(e);
    int d = trim ? mantissa_digits(m) : decimals;
    fixed(fabs(m), d, trim, num, sizeof num);
    if (strncmp(num, "10", 2) == 0 && (num[2] == '\0' || num[2] == '.')) { /* rounding carried into the next power */
        e++;
        fixed(1, d, trim, num, sizeof num);
    }
    const char *sign = v < 0 ? minus : "";
    bool bare = t && t->log && strcmp(num, "1") == 0;
    char ex[64];
    if (style == STYLE_MARKUP)
        snprintf(ex, sizeof ex, "10^{%s%d}", e < 0 ? true_minus : "", e < 0 ? -e : e);
    else {
        size_t k = (size_t)snprintf(ex, sizeof ex, "10%s", e < 0 ? sup_minus : "");
        char digits[16];
        snprintf(digits, sizeof digits, "%d", e < 0 ? -e : e);
        for (const char *c = digits; *c && k + 4 < sizeof ex; c++) {
            const char *s = superscripts[*c - '0'];
            size_t n = strlen(s);
            memcpy(ex + k, s, n);
            k += n;
        }
        ex[k] = '\0';
    }
    if (bare)
        snprintf(buf, size, "%s%s", sign, ex);
    else
        snprintf(buf, size, "%s%s%s%s", sign, num, times, ex);
}

void td_ticks_label(const td_ticks *t, double v, char *buf, size_t size)
{
    format_label(t, v, buf, size, STYLE_UTF8);
}

void td_ticks_label_markup(const td_ticks *t, double v, char *buf, size_t size)
{
    format_label(t, v, buf, size, STYLE_MARKUP);
}
