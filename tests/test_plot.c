/* The figure engine (render/td_plot.h): the tick algorithm against cases
 * worked out by hand and invariants over random ranges, tick labels, log
 * ticks, the colours (published Okabe-Ito values; cubehelix luminance by
 * the sRGB formula), the markup, figures written as PNG, SVG and PDF and
 * checked by decoding them, the CSV beside them, bad data, and bad paths. */
#include <dirent.h>
#include <float.h>
#include <locale.h>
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

#include "td_plot.h"

/* ---- helpers ---- */

static bool close_rel(double a, double b, double rel)
{
    return fabs(a - b) <= rel * fmax(fabs(a), fabs(b));
}

/* step in {1, 2, 2.5, 5} x 10^k */
static bool nice_step(double step)
{
    if (!(step > 0) || !isfinite(step))
        return false;
    double e = floor(log10(step));
    double m = step / pow(10, e);
    static const double ms[] = {1, 2, 2.5, 5, 10};
    for (int i = 0; i < 5; i++)
        if (fabs(m - ms[i]) < 1e-9 * ms[i])
            return true;
    return false;
}

static void check_basic(const td_ticks *t)
{
    assert_true(t->n >= 2);
    assert_true(t->n <= TD_MAX_TICKS);
    for (int i = 0; i < t->n; i++)
        assert_true(isfinite(t->v[i]));
    for (int i = 1; i < t->n; i++)
        assert_true(t->v[i] > t->v[i - 1]);
}

static const char *sup_digit[10] = {"\xe2\x81\xb0", "\xc2\xb9",     "\xc2\xb2",     "\xc2\xb3",
                                    "\xe2\x81\xb4", "\xe2\x81\xb5", "\xe2\x81\xb6", "\xe2\x81\xb7",
                                    "\xe2\x81\xb8", "\xe2\x81\xb9"};

/* Reads a label back: "-12.5", "1.5×10⁻⁷", "10⁸"; false when it is neither. */
static bool parse_label(const char *s, double *v)
{
    char *end;
    double m = 1;
    const char *p = s;
    if (strncmp(p, "10", 2) != 0 || (p[2] != '\xe2' && p[2] != '\xc2')) {
        m = strtod(p, &end);
        if (end == p)
            return false;
        p = end;
        if (*p == '\0') {
            *v = m;
            return true;
        }
        if (strncmp(p, "\xc3\x97", 2) != 0)
            return false;
        p += 2;
    }
    if (strncmp(p, "10", 2) != 0)
        return false;
    p += 2;
    int sign = 1, e = 0, digits = 0;
    if (strncmp(p, "\xe2\x81\xbb", 3) == 0) {
        sign = -1;
        p += 3;
    }
    while (*p) {
        int d = -1;
        for (int k = 0; k < 10; k++)
            if (strncmp(p, sup_digit[k], strlen(sup_digit[k])) == 0) {
                d = k;
                p += strlen(sup_digit[k]);
                break;
            }
        if (d < 0)
            return false;
        e = e * 10 + d;
        digits++;
    }
    if (digits == 0)
        return false;
    *v = m * pow(10, sign * e);
    return true;
}

/* digits after the decimal point of a plain label (0 when none) */
static int label_decimals(const char *s)
{
    const char *dot = strchr(s, '.');
    if (!dot)
        return 0;
    int n = 0;
    for (const char *c = dot + 1; *c >= '0' && *c <= '9'; c++)
        n++;
    return n;
}

/* ---- the tick algorithm: cases worked out by hand ---- */

static void test_ticks_hand_cases(void **state)
{
    (void)state;
    td_ticks t;

    /* [0, 1], 5 intervals: the 0.2 step; each tick is the double nearest its decimal */
    td_ticks_linear(0, 1, 5, &t);
    const double e01[] = {0, 0.2, 0.4, 0.6, 0.8, 1};
    assert_int_equal(t.n, 6);
    for (int i = 0; i < 6; i++)
        assert_true(t.v[i] == e01[i]);
    assert_true(t.step == 0.2);
    assert_int_equal(t.decimals, 1);
    assert_false(t.exponent);

    /* [0, 7]: step 1 (0..7) or 2 (0..6) */
    td_ticks_linear(0, 7, 5, &t);
    assert_true(t.step == 1 || t.step == 2);
    assert_true(t.v[0] == 0);
    assert_true(t.v[t.n - 1] == (t.step == 1 ? 7 : 6));
    assert_int_equal(t.n, t.step == 1 ? 8 : 4);

    /* [-3.7, 12.1]: a step of 2, 2.5 or 5, and then every multiple of it inside */
    td_ticks_linear(-3.7, 12.1, 5, &t);
    assert_true(t.step == 2 || t.step == 2.5 || t.step == 5);
    double first = ceil(-3.7 / t.step) * t.step, last = floor(12.1 / t.step) * t.step;
    assert_int_equal(t.n, (int)lround((last - first) / t.step) + 1);
    assert_true(close_rel(t.v[0], first, 1e-12) || (first == 0 && t.v[0] == 0));
    assert_true(close_rel(t.v[t.n - 1], last, 1e-12));
    for (int i = 0; i < t.n; i++)
        assert_true(t.v[i] >= -3.7 && t.v[i] <= 12.1);

    /* [1e-9, 3e-9]: 5e-10 steps, labelled with exponents */
    td_ticks_linear(1e-9, 3e-9, 5, &t);
    const double enano[] = {1e-9, 1.5e-9, 2e-9, 2.5e-9, 3e-9};
    assert_int_equal(t.n, 5);
    for (int i = 0; i < 5; i++)
        assert_true(close_rel(t.v[i], enano[i], 1e-12));
    assert_true(t.exponent);

    /* [1e6, 5e6]: 1e6 steps, exact */
    td_ticks_linear(1e6, 5e6, 5, &t);
    assert_int_equal(t.n, 5);
    for (int i = 0; i < 5; i++)
        assert_true(t.v[i] == (i + 1) * 1e6);
    assert_true(t.exponent);

    /* [0.99, 1.01]: 0.005 steps give exactly 5 ticks on the ends */
    td_ticks_linear(0.99, 1.01, 5, &t);
    const double eone[] = {0.99, 0.995, 1, 1.005, 1.01};
    assert_int_equal(t.n, 5);
    for (int i = 0; i < 5; i++)
        assert_true(t.v[i] == eone[i]);
    assert_int_equal(t.decimals, 3);

    /* [0, 10] in 4 intervals: 2.5 */
    td_ticks_linear(0, 10, 4, &t);
    assert_true(t.step == 2.5);
    assert_int_equal(t.n, 5);
    assert_true(t.v[1] == 2.5 && t.v[3] == 7.5);
}

static void test_ticks_degenerate(void **state)
{
    (void)state;
    td_ticks t;

    /* 0 == 0: a range around zero */
    td_ticks_linear(0, 0, 5, &t);
    check_basic(&t);
    assert_true(t.v[0] < 0 && t.v[t.n - 1] > 0);

    /* 5 == 5: around 5, not far from it */
    td_ticks_linear(5, 5, 5, &t);
    check_basic(&t);
    bool has5 = false;
    for (int i = 0; i < t.n; i++) {
        assert_true(t.v[i] >= 4 && t.v[i] <= 6);
        has5 |= t.v[i] == 5;
    }
    assert_true(has5);

    /* reversed: the same as the right way round */
    td_ticks r;
    td_ticks_linear(10, 0, 5, &t);
    td_ticks_linear(0, 10, 5, &r);
    assert_int_equal(t.n, r.n);
    for (int i = 0; i < t.n; i++)
        assert_true(t.v[i] == r.v[i]);

    /* non-finite ends */
    td_ticks_linear(NAN, NAN, 5, &t);
    check_basic(&t);
    td_ticks_linear(-INFINITY, INFINITY, 5, &t);
    check_basic(&t);
    td_ticks_linear(NAN, 3, 5, &t);
    check_basic(&t);
    assert_true(t.v[0] <= 3 && t.v[t.n - 1] >= 3);

    /* a 1e-300 span: ticks of that size, not a collapse */
    td_ticks_linear(0, 1e-300, 5, &t);
    check_basic(&t);
    for (int i = 0; i < t.n; i++)
        assert_true(t.v[i] >= 0 && t.v[i] <= 1e-300);
    assert_true(t.n >= 4);
    assert_true(t.exponent);

    /* 1 .. 1 + 1e-300 is 1 .. 1 in doubles; the next double after 1 is no better */
    td_ticks_linear(1, 1 + 1e-300, 5, &t);
    check_basic(&t);
    td_ticks_linear(1, nextafter(1, 2), 5, &t);
    check_basic(&t);
    assert_true(t.v[0] <= 1 && t.v[t.n - 1] >= 1);

    /* 1e300 values and the ends of the doubles */
    td_ticks_linear(1e300, 3e300, 5, &t);
    check_basic(&t);
    assert_int_equal(t.n, 5);
    for (int i = 0; i < 5; i++)
        assert_true(close_rel(t.v[i], 1e300 + i * 5e299, 1e-12));
    td_ticks_linear(-DBL_MAX, DBL_MAX, 5, &t);
    check_basic(&t);
    td_ticks_linear(-DBL_MAX, DBL_MAX, 2, &t);
    check_basic(&t);
    td_ticks_linear(DBL_MAX, DBL_MAX, 5, &t);
    check_basic(&t);
    td_ticks_linear(-5e-324, 5e-324, 5, &t); /* subnormals */
    check_basic(&t);

    /* silly targets */
    int targets[] = {-5, 0, 1, 1000, INT32_MAX};
    for (int i = 0; i < 5; i++) {
        td_ticks_linear(0, 1, targets[i], &t);
        check_basic(&t);
    }
}

static void test_ticks_random_invariants(void **state)
{
    (void)state;
    srand(12345);
    for (int it = 0; it < 20000; it++) {
        double mag = pow(10, (rand() / (double)RAND_MAX) * 30 - 15);
        double lo = (rand() / (double)RAND_MAX * 2 - 1) * mag;
        /* spans from 1e-7 of the values to 1e3 times them, sometimes from zero */
        double span = fmax(fabs(lo), mag * 1e-3) * pow(10, (rand() / (double)RAND_MAX) * 10 - 7);
        if (rand() % 5 == 0)
            lo = 0;
        double hi = lo + span;
        int target = 2 + rand() % 12;
        td_ticks t;
        td_ticks_linear(lo, hi, target, &t);
        check_basic(&t);
        assert_true(nice_step(t.step));
        for (int i = 0; i < t.n; i++) {
            assert_true(t.v[i] >= lo && t.v[i] <= hi);
            if (i > 0)
                assert_true(close_rel(t.v[i] - t.v[i - 1], t.step, 1e-6));
        }
        char labels[TD_MAX_TICKS][64];
        for (int i = 0; i < t.n; i++) {
            td_ticks_label(&t, t.v[i], labels[i], sizeof labels[i]);
            /* no "e-17" style, no "0.30000000000000004" style */
            assert_null(strchr(labels[i], 'e'));
            assert_true(strlen(labels[i]) <= 24);
            double back = NAN;
            if (!parse_label(labels[i], &back))
                fail_msg("label '%s' of %.17g does not read back", labels[i], t.v[i]);
            assert_true(fabs(back - t.v[i]) <= 1e-6 * t.step);
            if (!t.exponent)
                assert_true(label_decimals(labels[i]) <= t.decimals);
            for (int j = 0; j < i; j++)
                if (strcmp(labels[i], labels[j]) == 0)
                    fail_msg("ticks %.17g and %.17g both read '%s'", t.v[j], t.v[i], labels[i]);
        }
        /* the nice range holds the range and ends on its own ticks */
        double a = lo, b = hi;
        td_ticks_nice_range(&a, &b, target, false);
        assert_true(a <= lo && b >= hi);
        td_ticks w;
        td_ticks_linear(a, b, target, &w);
        assert_true(w.v[0] == a && w.v[w.n - 1] == b);
    }
}

static void test_nice_range_cases(void **state)
{
    (void)state;
    double lo = 0, hi = 9.5;
    td_ticks_nice_range(&lo, &hi, 5, false);
    assert_true(lo == 0 && hi == 10);
    lo = 0.13;
    hi = 0.87;
    td_ticks_nice_range(&lo, &hi, 5, false);
    assert_true(lo <= 0.13 && lo >= 0 && hi >= 0.87 && hi <= 1);
    lo = hi = 3;
    td_ticks_nice_range(&lo, &hi, 5, false);
    assert_true(lo < 3 && hi > 3 && isfinite(lo) && isfinite(hi));
    lo = NAN;
    hi = NAN;
    td_ticks_nice_range(&lo, &hi, 5, false);
    assert_true(isfinite(lo) && isfinite(hi) && lo < hi);
    lo = -DBL_MAX;
    hi = DBL_MAX;
    td_ticks_nice_range(&lo, &hi, 5, false);
    assert_true(isfinite(lo) && isfinite(hi) && lo < 0 && hi > 0);
    /* log: decades around 3 .. 700 */
    lo = 3;
    hi = 700;
    td_ticks_nice_range(&lo, &hi, 5, true);
    assert_true(lo == 1 && hi == 1000);
    lo = 1e8;
    hi = 1e11;
    td_ticks_nice_range(&lo, &hi, 5, true);
    assert_true(lo == 1e8 && hi == 1e11);
    lo = -5;
    hi = 100;
    td_ticks_nice_range(&lo, &hi, 5, true);
    assert_true(lo > 0 && hi >= 100 && isfinite(hi));
}

/* ---- labels ---- */

static void test_labels(void **state)
{
    (void)state;
    char buf[64];
    td_ticks t;
    td_ticks_linear(0, 1, 5, &t);
    td_ticks_label(&t, 0.1 + 0.2, buf, sizeof buf);
    assert_string_equal(buf, "0.3");
    /* the terminal's labels: only the digits each needs */
    td_ticks_label(&t, -0.0, buf, sizeof buf);
    assert_string_equal(buf, "0");
    td_ticks_label(&t, -0.01, buf, sizeof buf); /* rounds to -0.0 at one decimal */
    assert_string_equal(buf, "0");
    td_ticks_label(&t, 0.1 + 0.2 - 0.3, buf, sizeof buf); /* 5.6e-17 */
    assert_string_equal(buf, "0");
    td_ticks_label(&t, 1, buf, sizeof buf);
    assert_string_equal(buf, "1");
    td_ticks_label(&t, -0.6, buf, sizeof buf);
    assert_string_equal(buf, "-0.6");
    /* a figure's: every label of a linear axis with the step's decimals (0.2 steps: one) */
    td_ticks_label_markup(&t, -0.0, buf, sizeof buf);
    assert_string_equal(buf, "0.0");
    td_ticks_label_markup(&t, -0.01, buf, sizeof buf);
    assert_string_equal(buf, "0.0");
    td_ticks_label_markup(&t, 0.1 + 0.2 - 0.3, buf, sizeof buf);
    assert_string_equal(buf, "0.0");
    td_ticks_label_markup(&t, 1, buf, sizeof buf);
    assert_string_equal(buf, "1.0");
    td_ticks_label_markup(&t, -0.6, buf, sizeof buf);
    assert_string_equal(buf, "\xe2\x88\x92" "0.6");

    td_ticks_linear(0, 10, 4, &t);
    assert_true(t.step == 2.5);
    const char *want[] = {"0", "2.5", "5", "7.5", "10"}, *fig[] = {"0.0", "2.5", "5.0", "7.5", "10.0"};
    assert_int_equal(t.n, 5);
    for (int i = 0; i < t.n && i < 5; i++) {
        td_ticks_label(&t, t.v[i], buf, sizeof buf);
        assert_string_equal(buf, want[i]);
        td_ticks_label_markup(&t, t.v[i], buf, sizeof buf);
        assert_string_equal(buf, fig[i]);
    }
    /* 1 .. 1.5 by 0.25: two decimals on all, "1.00 1.25 1.50" */
    td_ticks_linear(1, 1.5, 2, &t);
    assert_true(t.step == 0.25);
    const char *q[] = {"1.00", "1.25", "1.50"};
    assert_int_equal(t.n, 3);
    for (int i = 0; i < t.n && i < 3; i++) {
        td_ticks_label_markup(&t, t.v[i], buf, sizeof buf);
        assert_string_equal(buf, q[i]);
    }
    /* random ranges: a figure's labels of one axis have one decimal count */
    srand(15);
    for (int c = 0; c < 300; c++) {
        double lo = (rand() / (double)RAND_MAX - 0.5) * pow(10, rand() % 7 - 3);
        double hi = lo + pow(10, rand() % 5 - 2) * (0.1 + rand() / (double)RAND_MAX);
        td_ticks_linear(lo, hi, 2 + rand() % 6, &t);
        if (t.exponent)
            continue;
        int dec = -1;
        for (int i = 0; i < t.n; i++) {
            td_ticks_label_markup(&t, t.v[i], buf, sizeof buf);
            const char *dot = strchr(buf, '.');
            int d = dot ? (int)strlen(dot + 1) : 0;
            if (dec < 0)
                dec = d;
            assert_int_equal(d, dec);
        }
    }

    /* exponents: 1.5×10⁻⁹ in UTF-8 */
    td_ticks_linear(1e-9, 3e-9, 5, &t);
    td_ticks_label(&t, 1.5e-9, buf, sizeof buf);
    assert_string_equal(buf, "1.5\xc3\x97" "10\xe2\x81\xbb\xe2\x81\xb9");
    td_ticks_label(&t, 2e-9, buf, sizeof buf);
    assert_string_equal(buf, "2\xc3\x97" "10\xe2\x81\xbb\xe2\x81\xb9");
    td_ticks_label_markup(&t, 2e-9, buf, sizeof buf); /* in a figure, the mantissas' decimals alike */
    assert_string_equal(buf, "2.0\xc3\x97" "10^{\xe2\x88\x92" "9}");
    td_ticks_label_markup(&t, 1.5e-9, buf, sizeof buf);
    assert_string_equal(buf, "1.5\xc3\x97" "10^{\xe2\x88\x92" "9}");
    td_ticks_linear(1e6, 5e6, 5, &t);
    td_ticks_label(&t, 3e6, buf, sizeof buf);
    assert_string_equal(buf, "3\xc3\x97" "10\xe2\x81\xb6");
    td_ticks_label(&t, -3e6, buf, sizeof buf);
    assert_string_equal(buf, "-3\xc3\x97" "10\xe2\x81\xb6");
    td_ticks_label_markup(&t, -3e6, buf, sizeof buf);
    assert_string_equal(buf, "\xe2\x88\x92" "3\xc3\x97" "10^{6}");
    td_ticks_linear(1e300, 3e300, 5, &t);
    td_ticks_label(&t, 2.5e300, buf, sizeof buf);
    assert_string_equal(buf, "2.5\xc3\x97" "10\xc2\xb3\xe2\x81\xb0\xe2\x81\xb0");

    /* without a tick set, and odd values */
    td_ticks_label(NULL, 0.25, buf, sizeof buf);
    assert_string_equal(buf, "0.25");
    td_ticks_label(NULL, NAN, buf, sizeof buf);
    assert_true(buf[0] != '\0');
    td_ticks_linear(0, 1, 5, &t);
    td_ticks_label(&t, 1e300, buf, sizeof buf); /* far off the tick scale: still short */
    assert_true(strlen(buf) < 20);
    /* a short buffer truncates, never overruns (ASan watches) */
    char small[4];
    td_ticks_linear(1e-9, 3e-9, 5, &t);
    td_ticks_label(&t, 1.5e-9, small, sizeof small);
    assert_true(strlen(small) < sizeof small);
    td_ticks_label(&t, 1.5e-9, small, 0);
}

static void test_log_ticks(void **state)
{
    (void)state;
    td_ticks t;
    td_ticks_log(1e8, 1e11, 5, &t);
    assert_int_equal(t.n, 4);
    const double dec[] = {1e8, 1e9, 1e10, 1e11};
    for (int i = 0; i < 4; i++)
        assert_true(t.v[i] == dec[i]);
    assert_true(t.exponent);
    char buf[64];
    td_ticks_label(&t, 1e9, buf, sizeof buf);
    assert_string_equal(buf, "10\xe2\x81\xb9");
    td_ticks_label_markup(&t, 1e10, buf, sizeof buf);
    assert_string_equal(buf, "10^{10}");

    /* many decades: powers of ten every 1, 2, 5, 10, ... decades, about 4 intervals */
    td_ticks_log(1, 1e12, 4, &t);
    check_basic(&t);
    assert_true(t.n >= 3 && t.n <= 7);
    int de = (int)lround(log10(t.v[1]) - log10(t.v[0]));
    assert_true(de == 2 || de == 5 || de == 10 || de == 20);
    for (int i = 0; i < t.n; i++) {
        double e = log10(t.v[i]);
        assert_true(fabs(e - round(e)) < 1e-12);
        assert_int_equal((int)lround(e) % de, 0);
        if (i > 0)
            assert_int_equal((int)lround(e - log10(t.v[i - 1])), de);
    }
    assert_true(t.v[0] == 1 && t.v[t.n - 1] * pow(10, de) > 1e12); /* all the multiples inside */
    double lo = 1, hi = 1e12;
    td_ticks_nice_range(&lo, &hi, 4, true); /* and the nice range ends on them */
    td_ticks_log(lo, hi, 4, &t);
    assert_true(t.v[0] == lo && t.v[t.n - 1] == hi);
    /* two and a half decades hold only two decades: 1-2-5 values give at
     * least three labels (7, one from the 6 wanted; 1-3 gives 5); fewer
     * wanted, 1-3: 3, 10, 30, 100, 300 */
    td_ticks_log(3, 700, 5, &t);
    const double d125b[] = {5, 10, 20, 50, 100, 200, 500};
    assert_int_equal(t.n, 7);
    for (int i = 0; i < 7; i++)
        assert_true(t.v[i] == d125b[i]);
    td_ticks_log(3, 700, 3, &t);
    const double d13[] = {3, 10, 30, 100, 300};
    assert_int_equal(t.n, 5);
    for (int i = 0; i < 5; i++)
        assert_true(t.v[i] == d13[i]);

    /* under one decade: the mantissa set nearest the target (6 ticks):
     * 1..9 gives 2000 .. 8000 (7); fewer wanted, 2, 3, 5 thousand */
    td_ticks_log(1.5e3, 8e3, 5, &t);
    assert_int_equal(t.n, 7);
    assert_true(t.v[0] == 2e3 && t.v[6] == 8e3);
    td_ticks_log(1.5e3, 8e3, 2, &t);
    assert_int_equal(t.n, 3);
    assert_true(t.v[0] == 2e3 && t.v[1] == 3e3 && t.v[2] == 5e3);
    /* a fraction of a decade with fewer than three such values: linear, 1.5 2 2.5 */
    td_ticks_log(1.4, 2.6, 2, &t);
    assert_true(t.n >= 3 && t.v[0] == 1.5 && t.v[1] == 2);
    td_ticks_log(1e8, 1e9, 5, &t);
    const double d125[] = {1e8, 2e8, 5e8, 1e9};
    assert_int_equal(t.n, 4);
    for (int i = 0; i < 4; i++)
        assert_true(t.v[i] == d125[i]);

    /* bad input: positive, finite, bounded */
    double bad[][2] = {{-1, 100}, {0, 0},          {-5, -1},      {NAN, NAN},
                       {3, 3},    {1e-320, 1e308}, {INFINITY, 1}, {1.1, 1.2}};
    for (int c = 0; c < 8; c++) {
        td_ticks_log(bad[c][0], bad[c][1], 5, &t);
        check_basic(&t);
        for (int i = 0; i < t.n; i++)
            assert_true(t.v[i] > 0);
    }
}

/* ---- colours ---- */

static double srgb_lin(double c)
{
    return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4);
}

static double luminance(const double rgb[3])
{
    return 0.2126 * srgb_lin(rgb[0]) + 0.7152 * srgb_lin(rgb[1]) + 0.0722 * srgb_lin(rgb[2]);
}

static void test_colors(void **state)
{
    (void)state;
    /* Okabe and Ito (2008), as published */
    static const int oi[8][3] = {{230, 159, 0},  {86, 180, 233}, {0, 158, 115},   {240, 228, 66},
                                 {0, 114, 178}, {213, 94, 0},   {204, 121, 167}, {0, 0, 0}};
    int n = td_plot_color_count();
    assert_int_equal(n, 8);
    bool seen[8] = {false};
    for (int i = 0; i < n; i++) {
        double rgb[3];
        td_plot_color(i, rgb);
        int c[3] = {(int)lround(rgb[0] * 255), (int)lround(rgb[1] * 255), (int)lround(rgb[2] * 255)};
        int found = -1;
        for (int k = 0; k < 8; k++)
            if (c[0] == oi[k][0] && c[1] == oi[k][1] && c[2] == oi[k][2])
                found = k;
        if (found < 0)
            fail_msg("colour %d (%d, %d, %d) is not an Okabe-Ito colour", i, c[0], c[1], c[2]);
        assert_false(seen[found]);
        seen[found] = true;
        /* the first three: blue, orange, bluish green */
        if (i < 3)
            assert_true(found == 0 || found == 2 || found == 4);
    }
    double a[3], b[3];
    td_plot_color(n, a);
    td_plot_color(0, b);
    assert_true(a[0] == b[0] && a[1] == b[1] && a[2] == b[2]);
    td_plot_color(-1, a);
    td_plot_color(n - 1, b);
    assert_true(a[0] == b[0] && a[1] == b[1] && a[2] == b[2]);
}

static void test_colormap(void **state)
{
    (void)state;
    double prev = -1, rgb[3];
    for (int i = 0; i <= 512; i++) {
        td_colormap(i / 512.0, rgb);
        for (int c = 0; c < 3; c++)
            assert_true(rgb[c] >= 0 && rgb[c] <= 1);
        double y = luminance(rgb);
        if (!(y > prev))
            fail_msg("luminance not increasing at t = %g (%g after %g)", i / 512.0, y, prev);
        prev = y;
    }
    td_colormap(0, rgb);
    assert_true(luminance(rgb) < 0.05); /* dark to light */
    td_colormap(1, rgb);
    assert_true(luminance(rgb) > 0.8);
    td_colormap(0.5, rgb); /* a helix, not a grey ramp */
    assert_true(fmax(fmax(rgb[0], rgb[1]), rgb[2]) - fmin(fmin(rgb[0], rgb[1]), rgb[2]) > 0.1);
    double lo[3], hi[3];
    td_colormap(-3, rgb);
    td_colormap(0, lo);
    assert_memory_equal(rgb, lo, sizeof rgb);
    td_colormap(INFINITY, rgb);
    td_colormap(1, hi);
    assert_memory_equal(rgb, hi, sizeof rgb);
    td_colormap(NAN, rgb);
    assert_true(rgb[0] == rgb[1] && rgb[1] == rgb[2] && fabs(rgb[0] - 0.5) < 0.1);
}

/* Viridis: its published ends (#440154, #fde725) and middle (#21918c at
 * 0.5, between the steps #26828e and #1f9e89: within 4/255), luminance
 * increasing throughout (the map's design goal), clamped, NaN grey. */
static void test_colormap_viridis(void **state)
{
    (void)state;
    double rgb[3], prev = -1;
    td_colormap_viridis(0, rgb);
    assert_true(fabs(rgb[0] - 0x44 / 255.0) < 1e-12 && fabs(rgb[1] - 0x01 / 255.0) < 1e-12 &&
                fabs(rgb[2] - 0x54 / 255.0) < 1e-12);
    td_colormap_viridis(1, rgb);
    assert_true(fabs(rgb[0] - 0xfd / 255.0) < 1e-12 && fabs(rgb[1] - 0xe7 / 255.0) < 1e-12 &&
                fabs(rgb[2] - 0x25 / 255.0) < 1e-12);
    td_colormap_viridis(0.5, rgb);
    assert_true(fabs(rgb[0] - 0x21 / 255.0) < 4 / 255.0 && fabs(rgb[1] - 0x91 / 255.0) < 4 / 255.0 &&
                fabs(rgb[2] - 0x8c / 255.0) < 4 / 255.0);
    for (int i = 0; i <= 512; i++) {
        td_colormap_viridis(i / 512.0, rgb);
        double y = luminance(rgb);
        if (!(y > prev))
            fail_msg("viridis luminance not increasing at t = %g (%g after %g)", i / 512.0, y, prev);
        prev = y;
    }
    double lo[3];
    td_colormap_viridis(-1, rgb);
    td_colormap_viridis(0, lo);
    assert_memory_equal(rgb, lo, sizeof rgb);
    td_colormap_viridis(NAN, rgb);
    assert_true(rgb[0] == rgb[1] && rgb[1] == rgb[2]);
}

/* ---- markup ---- */

static void test_text_plain(void **state)
{
    (void)state;
    char buf[128];
    td_text_plain("k_{o} (N/m)", buf, sizeof buf);
    assert_string_equal(buf, "k_o_N_per_m");
    td_text_plain("time (ms)", buf, sizeof buf);
    assert_string_equal(buf, "time_ms");
    td_text_plain("\\omega", buf, sizeof buf);
    assert_string_equal(buf, "omega");
    td_text_plain("h_{c} (\\mu m)", buf, sizeof buf);
    assert_string_equal(buf, "h_c_um");
    td_text_plain("x^2", buf, sizeof buf);
    assert_string_equal(buf, "x2");
    td_text_plain("  ", buf, sizeof buf);
    assert_string_equal(buf, "");
    td_text_plain(NULL, buf, sizeof buf);
    assert_string_equal(buf, "");
    char small[5];
    td_text_plain("a long label (units)", small, sizeof small);
    assert_true(strlen(small) < sizeof small);

    /* readable UTF-8 for metadata and comments */
    td_text_utf8("k_{o} (N/\\mu m)", buf, sizeof buf);
    assert_string_equal(buf, "k_o (N/\xce\xbcm)");
    td_text_utf8("10^{-7} \\times x", buf, sizeof buf);
    assert_string_equal(buf, "10^-7 \xc3\x97 x");
    td_text_utf8("\\alpha\\alpha\\alpha", small, sizeof small); /* no half characters */
    assert_string_equal(small, "\xce\xb1\xce\xb1");
    td_text_utf8(NULL, buf, sizeof buf);
    assert_string_equal(buf, "");
}

static cairo_t *scratch(int w, int h, cairo_surface_t **surf)
{
    *surf = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
    cairo_t *cr = cairo_create(*surf);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    return cr;
}

/* the box of the dark pixels */
static void ink_box(cairo_surface_t *s, int *x0, int *y0, int *x1, int *y1)
{
    cairo_surface_flush(s);
    int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s);
    int stride = cairo_image_surface_get_stride(s);
    const unsigned char *d = cairo_image_surface_get_data(s);
    *x0 = w;
    *y0 = h;
    *x1 = *y1 = -1;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            uint32_t p;
            memcpy(&p, d + y * stride + 4 * x, 4);
            if (((p >> 8) & 0xff) < 128) {
                *x0 = x < *x0 ? x : *x0;
                *y0 = y < *y0 ? y : *y0;
                *x1 = x > *x1 ? x : *x1;
                *y1 = y > *y1 ? y : *y1;
            }
        }
}

static void test_markup(void **state)
{
    (void)state;
    cairo_surface_t *s;
    cairo_t *cr = scratch(200, 200, &s);
    td_text_extent a, b;
    /* scripts are smaller: k_{o} is narrower than ko */
    td_text_measure(cr, "k_{o}", 10, &a);
    td_text_measure(cr, "ko", 10, &b);
    assert_true(a.width < b.width && a.width > 0.5 * b.width);
    /* a subscript hangs below the baseline, a superscript rises above the letter */
    td_text_measure(cr, "x_2", 10, &a);
    td_text_measure(cr, "x2", 10, &b);
    assert_true(a.descent > b.descent + 0.5);
    td_text_measure(cr, "x^{2}", 10, &a);
    td_text_measure(cr, "x", 10, &b);
    assert_true(a.ascent > b.ascent + 1);
    /* Greek by name is the UTF-8 letter */
    td_text_measure(cr, "\\alpha\\Omega", 10, &a);
    td_text_measure(cr, "\xce\xb1\xce\xa9", 10, &b);
    assert_true(a.width == b.width && a.width > 0);
    /* "\mu m" is "μm"; "\omega = 3" keeps its space */
    td_text_measure(cr, "\\mu m", 10, &a);
    td_text_measure(cr, "\xce\xbcm", 10, &b);
    assert_true(a.width == b.width);
    td_text_measure(cr, "\\omega = 3", 10, &a);
    td_text_measure(cr, "\xcf\x89 = 3", 10, &b);
    assert_true(a.width == b.width);
    /* escapes and an unknown command are shown as written */
    td_text_measure(cr, "\\foo", 10, &a);
    td_text_measure(cr, "\\\\foo", 10, &b);
    assert_true(a.width == b.width && a.width > 0);
    td_text_measure(cr, "a\\_b", 10, &a);
    td_text_measure(cr, "a_", 10, &b); /* a trailing '_' is literal */
    assert_true(a.width > b.width);
    td_text_measure(NULL, "x", 10, &a);
    assert_true(a.width == 0);
    td_text_measure(cr, "", 10, &a);
    assert_true(a.width == 0 && a.ascent == 0);

    /* bad text never puts the context in an error state */
    char *deep = malloc(200001);
    memset(deep, '{', 100000);
    memset(deep + 100000, '^', 100000);
    deep[200000] = '\0';
    td_text_draw(cr, deep, 10, 10, 10, 0, 0, TD_TEXT_BASELINE);
    free(deep);
    td_text_draw(cr, "bad \xff\xfe utf-8 \xe2\x82", 10, 10, 50, 0, 0, TD_TEXT_BASELINE);
    td_text_draw(cr, "x^", 10, NAN, 50, 0, 0, TD_TEXT_BASELINE);
    td_text_draw(cr, "x", INFINITY, 10, 50, 0, 0, TD_TEXT_BASELINE);
    assert_int_equal(cairo_status(cr), CAIRO_STATUS_SUCCESS);
    cairo_destroy(cr);
    cairo_surface_destroy(s);

    /* rotated for a y axis: the ink is tall, not wide, and centred on the anchor */
    cr = scratch(200, 200, &s);
    td_text_draw(cr, "time_{x} (ms)", 12, 100, 100, -M_PI / 2, 0.5, TD_TEXT_MIDDLE);
    int x0, y0, x1, y1;
    ink_box(s, &x0, &y0, &x1, &y1);
    assert_true(y1 - y0 > 3 * (x1 - x0));
    assert_true(abs((y0 + y1) / 2 - 100) <= 3 && abs((x0 + x1) / 2 - 100) <= 3);
    cairo_destroy(cr);
    cairo_surface_destroy(s);
}

/* ---- figures ---- */

typedef struct {
    char dir[64];
} tmpdir;

static void tmp_path(const tmpdir *t, const char *name, char *out, size_t size)
{
    snprintf(out, size, "%s/%s", t->dir, name);
}

static int tmp_count(const tmpdir *t)
{
    DIR *d = opendir(t->dir);
    assert_non_null(d);
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0)
            n++;
    closedir(d);
    return n;
}

static void tmp_remove(tmpdir *t)
{
    if (!t->dir[0])
        return;
    DIR *d = opendir(t->dir);
    if (!d)
        return;
    struct dirent *e;
    char p[512];
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0) {
            snprintf(p, sizeof p, "%s/%s", t->dir, e->d_name);
            unlink(p);
        }
    closedir(d);
    rmdir(t->dir);
    t->dir[0] = '\0';
}

/* The scratch directory of the tests that write files: made by setup and
 * removed by teardown, so that a failed assertion leaves nothing behind. */
static tmpdir scratch_dir;

static int make_scratch(void **state)
{
    (void)state;
    snprintf(scratch_dir.dir, sizeof scratch_dir.dir, "/tmp/td_plot_test_XXXXXX");
    return mkdtemp(scratch_dir.dir) ? 0 : -1;
}

static int remove_scratch(void **state)
{
    (void)state;
    tmp_remove(&scratch_dir);
    return 0;
}

static bool exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

typedef struct {
    int w, h;
    double nonwhite; /* fraction of pixels */
    int colours;     /* distinct colours, counted up to 4096 */
    long blue, orange, red;
    int best_dark_column; /* dark pixels in the darkest column */
} png_stats;

static bool near(uint32_t p, int r, int g, int b, int tol)
{
    return abs((int)((p >> 16) & 0xff) - r) <= tol && abs((int)((p >> 8) & 0xff) - g) <= tol &&
           abs((int)(p & 0xff) - b) <= tol;
}

static png_stats png_read(const char *path)
{
    png_stats st = {0};
    cairo_surface_t *s = cairo_image_surface_create_from_png(path);
    if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS)
        fail_msg("'%s' does not decode as PNG: %s", path, cairo_status_to_string(cairo_surface_status(s)));
    st.w = cairo_image_surface_get_width(s);
    st.h = cairo_image_surface_get_height(s);
    int stride = cairo_image_surface_get_stride(s);
    const unsigned char *d = cairo_image_surface_get_data(s);
    uint32_t *seen = calloc(8192, sizeof *seen);
    int *dark_col = calloc((size_t)st.w, sizeof *dark_col);
    long nonwhite = 0;
    for (int y = 0; y < st.h; y++)
        for (int x = 0; x < st.w; x++) {
            uint32_t p;
            memcpy(&p, d + y * stride + 4 * x, 4);
            uint32_t rgb = p & 0xffffff;
            if (!near(p, 255, 255, 255, 6))
                nonwhite++;
            if (((p >> 16) & 0xff) < 170 && ((p >> 8) & 0xff) < 170 && (p & 0xff) < 170)
                dark_col[x]++;
            st.blue += near(p, 0, 114, 178, 12);
            st.orange += near(p, 230, 159, 0, 12);
            st.red += near(p, 255, 0, 0, 12);
            if (st.colours < 4096) {
                uint32_t h = (rgb * 2654435761u) >> 19; /* 13 bits */
                while (seen[h] && seen[h] != (rgb | 0x1000000u))
                    h = (h + 1) & 8191;
                if (!seen[h]) {
                    seen[h] = rgb | 0x1000000u;
                    st.colours++;
                }
            }
        }
    for (int x = 0; x < st.w; x++)
        if (dark_col[x] > st.best_dark_column)
            st.best_dark_column = dark_col[x];
    st.nonwhite = (double)nonwhite / ((double)st.w * st.h);
    free(seen);
    free(dark_col);
    cairo_surface_destroy(s);
    return st;
}

static void assert_not_blank(const png_stats *st)
{
    assert_true(st->colours > 3);
    assert_true(st->nonwhite >= 0.01);
}

static bool starts_with_file(const char *path, const char *a, const char *b)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return false;
    char buf[16] = {0};
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    return strncmp(buf, a, strlen(a)) == 0 || (b && strncmp(buf, b, strlen(b)) == 0);
}

/* the lines of a text file, without the '#' comments */
typedef struct {
    char **line;
    int n;
} lines;

static lines read_lines(const char *path)
{
    lines l = {NULL, 0};
    FILE *f = fopen(path, "r");
    if (!f)
        fail_msg("cannot read '%s'", path);
    char *buf = NULL;
    size_t cap = 0;
    ssize_t len;
    while ((len = getline(&buf, &cap, f)) >= 0) {
        if (len > 0 && buf[len - 1] == '\n')
            buf[--len] = '\0';
        if (buf[0] == '#')
            continue;
        l.line = realloc(l.line, (size_t)(l.n + 1) * sizeof *l.line);
        l.line[l.n++] = strdup(buf);
    }
    free(buf);
    fclose(f);
    return l;
}

static void free_lines(lines *l)
{
    for (int i = 0; i < l->n; i++)
        free(l->line[i]);
    free(l->line);
}

static int fields(const char *s)
{
    int n = 1;
    bool q = false;
    for (; *s; s++) {
        if (*s == '"')
            q = !q;
        else if (*s == ',' && !q)
            n++;
    }
    return n;
}

/* field k (0-based) of a CSV line without quotes */
static void field(const char *s, int k, char *out, size_t size)
{
    for (int i = 0; i < k && s; i++) {
        s = strchr(s, ',');
        if (s)
            s++;
    }
    size_t n = 0;
    if (s)
        for (; s[n] && s[n] != ','; n++)
            ;
    snprintf(out, size, "%.*s", (int)n, s ? s : "");
}

#define NP 400
static double T[NP], A[NP], B[NP], K[NP], F[NP], XS[NP], P[NP], H[NP], FX[120], FY[120];
static double PX[2000], PY[2000];

static void make_data(void)
{
    for (int i = 0; i < NP; i++) {
        T[i] = i * 0.05;
        A[i] = 1e-6 * sin(T[i] * 2.1) + 2e-7 * sin(T[i] * 13);
        B[i] = 0.8 * A[i];
        K[i] = 120 + 30 * cos(T[i] * 1.3);
        F[i] = 1.2e9 + 1.5e8 * sin(T[i]);
        XS[i] = -1.5 + 3.0 * i / (NP - 1);
        P[i] = fabs(XS[i]) < 1 ? sqrt(1 - XS[i] * XS[i]) : 0;
        H[i] = 0.6 + 0.35 * (1 - P[i]);
    }
    K[150] = NAN; /* a break in the line */
    for (int i = 0; i < 2000; i++) {
        double th = i * 0.7;
        PX[i] = cos(th) * (1 + 0.3 * sin(3 * th));
        PY[i] = sin(th) * (1 + 0.2 * cos(5 * th));
    }
    for (int i = 0; i < 120; i++) {
        FX[i] = (i + 1) * 25.0;
        FY[i] = 1e-3 * exp(-i / 30.0) + 1e-8;
    }
}

static cairo_surface_t *make_map(void)
{
    cairo_surface_t *img = cairo_image_surface_create(CAIRO_FORMAT_RGB24, 40, 30);
    unsigned char *d = cairo_image_surface_get_data(img);
    int stride = cairo_image_surface_get_stride(img);
    for (int j = 0; j < 30; j++)
        for (int i = 0; i < 40; i++) {
            double rgb[3];
            td_colormap(0.5 + 0.5 * sin(i * 0.2) * cos(j * 0.25), rgb);
            uint32_t p =
                ((uint32_t)(rgb[0] * 255) << 16) | ((uint32_t)(rgb[1] * 255) << 8) | (uint32_t)(rgb[2] * 255);
            memcpy(d + j * stride + 4 * i, &p, 4);
        }
    cairo_surface_mark_dirty(img);
    return img;
}

static void test_draw_files(void **state)
{
    (void)state;
    make_data();
    tmpdir td = scratch_dir;
    char path[256], csv[256];

    /* three stacked histories sharing x */
    td_series s1[2] = {{.label = "DTE", .x = T, .y = A, .n = NP, .color = -1},
                       {.label = "DTE (rigid)", .x = T, .y = B, .n = NP, .color = -1, .dashed = true}};
    td_series s2[1] = {{.label = "k_{o}", .column = "k_o_N_per_m", .x = T, .y = K, .n = NP, .color = -1}};
    td_series s3[1] = {{.label = "F_{m}", .x = T, .y = F, .n = NP, .color = -1}};
    td_panel st[3] = {
        {.title = "Dynamic response", .x = {NAN, NAN, false, "time (ms)", NULL}, .y = {NAN, NAN, false, "\\delta (m)", NULL},
         .y2 = {NAN, NAN, false, NULL, NULL}, .series = s1, .nseries = 2, .legend = true},
        {.x = {NAN, NAN, false, "time (ms)", NULL}, .y = {NAN, NAN, false, "k_{o} (N/\\mu m)", NULL},
         .y2 = {NAN, NAN, false, NULL, NULL}, .series = s2, .nseries = 1},
        {.x = {NAN, NAN, false, "time (ms)", NULL}, .y = {NAN, NAN, false, "F_{m} (N)", NULL}, .y2 = {NAN, NAN, false, NULL, NULL},
         .series = s3, .nseries = 1},
    };
    td_figure stacked = {.title = "Spur pair, \\omega = 3000 rpm", .panels = st, .npanels = 3, .share_x = true};

    /* a grid: dual axes, a Poincare section, a log spectrum, a map with a colour bar */
    cairo_surface_t *map = make_map();
    td_series sd[2] = {{.label = "pressure", .x = XS, .y = P, .n = NP, .color = -1},
                       {.label = "film", .x = XS, .y = H, .n = NP, .color = -1, .axis = 1}};
    td_series ss[1] = {{.label = NULL, .x = PX, .y = PY, .n = 2000, .kind = TD_SERIES_SCATTER, .color = -1}};
    td_series sl[1] = {{.label = "|X|", .x = FX, .y = FY, .n = 120, .kind = TD_SERIES_STEM, .color = -1}};
    td_panel gp[4] = {
        {.title = "EHL contact", .x = {NAN, NAN, false, "x/b", NULL}, .y = {NAN, NAN, false, "p/p_{H}", NULL},
         .y2 = {NAN, NAN, false, "h/h_{c}", NULL}, .series = sd, .nseries = 2, .legend = true},
        {.title = "Poincar\xc3\xa9 map", .x = {NAN, NAN, false, "\\delta (\\mu m)", NULL},
         .y = {NAN, NAN, false, "v (m/s)", NULL}, .y2 = {NAN, NAN, false, NULL, NULL}, .series = ss, .nseries = 1,
         .equal_aspect = true},
        {.title = "Spectrum", .x = {NAN, NAN, false, "f (Hz)", NULL}, .y = {NAN, NAN, true, "|X| (m)", NULL},
         .y2 = {NAN, NAN, false, NULL, NULL}, .series = sl, .nseries = 1, .legend = true, .grid = true},
        {.title = "Basin map", .x = {0, 2, false, "\\Omega/\\omega_{n}", NULL}, .y = {0, 1.5, false, "\\zeta", NULL},
         .y2 = {NAN, NAN, false, NULL, NULL}, .image = map, .colorbar_label = "h_{min} (nm)", .colorbar_lo = 20,
         .colorbar_hi = 180},
    };
    td_figure grid = {.panels = gp, .npanels = 4, .rows = 2, .cols = 2};

    const char *ext[3] = {"png", "svg", "pdf"};
    const td_figure *figs[2] = {&stacked, &grid};
    const char *names[2] = {"stacked", "grid"};
    for (int k = 0; k < 2; k++)
        for (int e = 0; e < 3; e++) {
            char name[64];
            snprintf(name, sizeof name, "%s.%s", names[k], ext[e]);
            tmp_path(&td, name, path, sizeof path);
            td_error err;
            if (td_plot_save(figs[k], path, TD_FORMAT_AUTO, 100, e == 0, &err) != TD_OK)
                fail_msg("%s: %s", path, err.msg);
            assert_true(exists(path));
        }
    /* figure files and one CSV each, no temporary files left */
    assert_int_equal(tmp_count(&td), 8);

    double w, h;
    td_plot_page_size(&stacked, &w, &h);
    tmp_path(&td, "stacked.png", path, sizeof path);
    png_stats ps = png_read(path);
    assert_int_equal(ps.w, (int)lround(w * 100 / 72));
    assert_int_equal(ps.h, (int)lround(h * 100 / 72));
    assert_not_blank(&ps);
    assert_true(ps.blue > 500 && ps.orange > 100); /* the first two colours of the cycle were drawn */
    /* aligned stacked axes: one pixel column holds the three left frame edges */
    assert_true(ps.best_dark_column > 0.55 * ps.h);

    td_plot_page_size(&grid, &w, &h);
    tmp_path(&td, "grid.png", path, sizeof path);
    ps = png_read(path);
    assert_int_equal(ps.w, (int)lround(w * 100 / 72));
    assert_int_equal(ps.h, (int)lround(h * 100 / 72));
    assert_not_blank(&ps);
    assert_true(ps.colours > 50); /* the map and the colour bar */

    for (int k = 0; k < 2; k++) {
        char name[64];
        snprintf(name, sizeof name, "%s.svg", names[k]);
        tmp_path(&td, name, path, sizeof path);
        assert_true(starts_with_file(path, "<?xml", "<svg"));
        snprintf(name, sizeof name, "%s.pdf", names[k]);
        tmp_path(&td, name, path, sizeof path);
        assert_true(starts_with_file(path, "%PDF-", NULL));
    }

    /* the CSV beside the PNG: shared x once per panel, units in the names */
    tmp_path(&td, "stacked.csv", csv, sizeof csv);
    lines l = read_lines(csv);
    assert_int_equal(l.n, 1 + NP);
    /* short x names, the panel's prefix only where a name repeats */
    assert_string_equal(l.line[0], "time_ms,DTE,DTE_rigid,p2_time_ms,k_o_N_per_m,p3_time_ms,F_m");
    char f0[64];
    for (int r = 1; r <= NP; r++)
        assert_int_equal(fields(l.line[r]), 7);
    field(l.line[11], 0, f0, sizeof f0);
    assert_true(close_rel(strtod(f0, NULL), T[10], 1e-9));
    field(l.line[11], 1, f0, sizeof f0);
    assert_true(close_rel(strtod(f0, NULL), A[10], 1e-9));
    field(l.line[151], 4, f0, sizeof f0);
    assert_string_equal(f0, ""); /* the break is in the data: an empty field, no "nan" */
    free_lines(&l);

    tmp_path(&td, "grid.csv", csv, sizeof csv);
    l = read_lines(csv);
    /* pressure and film share x; the scatter (no label) and stems get names; the map has no series */
    assert_string_equal(l.line[0], "x_per_b,pressure,film,delta_um,p2_y1,f_Hz,X");
    assert_int_equal(l.n, 1 + 2000);
    for (int r = 1; r < l.n; r++)
        assert_int_equal(fields(l.line[r]), 7);
    /* past the 400-point series: only the Poincare columns have values */
    field(l.line[1500], 0, f0, sizeof f0);
    assert_string_equal(f0, "");
    field(l.line[1500], 3, f0, sizeof f0);
    assert_true(close_rel(strtod(f0, NULL), PX[1499], 1e-9));
    field(l.line[1500], 6, f0, sizeof f0);
    assert_string_equal(f0, "");
    free_lines(&l);

    /* an image filling its panel (a 3-D view) beside an ordinary panel */
    cairo_surface_t *red = cairo_image_surface_create(CAIRO_FORMAT_RGB24, 64, 48);
    cairo_t *rc = cairo_create(red);
    cairo_set_source_rgb(rc, 1, 0, 0);
    cairo_paint(rc);
    cairo_destroy(rc);
    td_panel vp[2] = {{.title = "surface", .image = red, .image_fills_panel = true}, gp[0]};
    td_figure view = {.panels = vp, .npanels = 2, .rows = 1, .cols = 2};
    tmp_path(&td, "view.png", path, sizeof path);
    td_error err;
    assert_int_equal(td_plot_save(&view, path, TD_FORMAT_PNG, 72, false, &err), TD_OK);
    ps = png_read(path);
    assert_true(ps.red > 0.15 * ps.w * ps.h);
    cairo_surface_destroy(red);
    cairo_surface_destroy(map);
}

/* ---- bad data ---- */

typedef struct {
    const char *what;
    td_series s;
    td_axis x, y;
    bool expect_line; /* the series' colour must show */
} bad_case;

static void test_bad_data(void **state)
{
    (void)state;
    static double x5[5] = {0, 1, 2, 3, 4}, nan5[5] = {NAN, NAN, NAN, NAN, NAN}, eq[5] = {7, 7, 7, 7, 7};
    static double inf5[5] = {1, INFINITY, 2, -INFINITY, 3}, neg[5] = {-1, 0, 10, 100, -5};
    static double huge[5] = {1e300, -1e300, 5e299, 1e308, -1e308}, tiny[5] = {0, 1e-300, 2e-300, 3e-300, 4e-300};
    static double flat[5] = {1, 1 + 1e-300, 1, 1, 1}, one[1] = {3}, dmax[2] = {-DBL_MAX, DBL_MAX};
    const td_axis a = {NAN, NAN, false, "v (m)", NULL};
    td_axis rev = {4, 0, false, "t (s)", NULL}, logy = {NAN, NAN, true, "y", NULL}, fixed = {1, 2, false, "y", NULL};
    bad_case cases[] = {
        {"empty, NULL pointers", {.label = "e", .x = NULL, .y = NULL, .n = 0, .color = -1}, a, a, false},
        {"NULL x with n > 0", {.label = "e", .x = NULL, .y = x5, .n = 5, .color = -1}, a, a, false},
        {"negative n", {.label = "e", .x = x5, .y = x5, .n = -3, .color = -1}, a, a, false},
        {"all NaN", {.label = "n", .x = x5, .y = nan5, .n = 5, .color = -1}, a, a, false},
        {"all equal", {.label = "q", .x = x5, .y = eq, .n = 5, .color = -1}, a, a, true},
        {"one point", {.label = "o", .x = one, .y = one, .n = 1, .color = -1}, a, a, true},
        {"infinities", {.label = "i", .x = x5, .y = inf5, .n = 5, .color = -1}, a, a, true},
        {"hi < lo", {.label = "r", .x = x5, .y = x5, .n = 5, .color = -1}, rev, a, true},
        {"log axis, data <= 0", {.label = "l", .x = x5, .y = neg, .n = 5, .color = -1}, a, logy, true},
        {"log axis, all data <= 0", {.label = "l", .x = x5, .y = nan5, .n = 5, .color = -1}, a, logy, false},
        {"1e300 values", {.label = "h", .x = x5, .y = huge, .n = 5, .color = -1}, a, a, true},
        {"1e300 values, fixed axis", {.label = "h", .x = huge, .y = huge, .n = 5, .color = -1}, a, fixed, false},
        {"DBL_MAX span", {.label = "d", .x = dmax, .y = dmax, .n = 2, .color = -1}, a, a, true},
        {"1e-300 span", {.label = "t", .x = x5, .y = tiny, .n = 5, .color = -1}, a, a, true},
        {"1 + 1e-300", {.label = "f", .x = x5, .y = flat, .n = 5, .color = -1}, a, a, true},
        {"scatter of one point", {.x = one, .y = one, .n = 1, .kind = TD_SERIES_SCATTER, .color = -1}, a, a, true},
        {"stems, all equal", {.x = x5, .y = eq, .n = 5, .kind = TD_SERIES_STEM, .color = -1}, a, a, true},
        {"huge width", {.x = x5, .y = x5, .n = 5, .width = 1e300, .color = -1}, a, a, true},
        {"NaN width, odd colour", {.x = x5, .y = x5, .n = 5, .width = NAN, .color = 1000003}, a, a, false},
    };
    tmpdir td = scratch_dir;
    char path[256];
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        td_panel p = {.title = cases[c].what, .x = cases[c].x, .y = cases[c].y, .y2 = a, .series = &cases[c].s,
                      .nseries = 1, .legend = true};
        td_figure f = {.panels = &p, .npanels = 1};
        snprintf(path, sizeof path, "%s/bad%zu.png", td.dir, c);
        td_error err = {0};
        td_status st = td_plot_save(&f, path, TD_FORMAT_AUTO, 150, true, &err);
        if (st != TD_OK)
            fail_msg("%s: %s", cases[c].what, err.msg);
        png_stats ps = png_read(path);
        if (ps.nonwhite < 0.005 || ps.colours < 3)
            fail_msg("%s: a blank figure", cases[c].what);
        if (cases[c].expect_line && ps.blue < 3)
            fail_msg("%s: the data are not drawn", cases[c].what);
    }
    /* no panel with series at all: empty axes */
    td_panel empty = {.title = "nothing", .x = a, .y = a, .y2 = a};
    td_figure fe = {.panels = &empty, .npanels = 1};
    snprintf(path, sizeof path, "%s/empty.svg", td.dir);
    td_error err;
    assert_int_equal(td_plot_save(&fe, path, TD_FORMAT_AUTO, 0, true, &err), TD_OK);
    assert_true(starts_with_file(path, "<?xml", "<svg"));
}

/* errors: a clear message, nothing written */
static void expect_invalid(const td_figure *f, const char *what)
{
    const char *path = scratch_dir.dir;
    char file[128];
    snprintf(file, sizeof file, "%s/f.png", path);
    td_error err = {0};
    td_status st = td_plot_save(f, file, TD_FORMAT_AUTO, 72, true, &err);
    if (st != TD_ERR_INVALID)
        fail_msg("%s: status %d, expected TD_ERR_INVALID", what, st);
    assert_true(strlen(err.msg) > 10);
    assert_false(exists(file));
    snprintf(file, sizeof file, "%s/f.csv", path);
    assert_false(exists(file));
    assert_int_equal(tmp_count(&scratch_dir), 0); /* no temporary files either */
}

static void test_invalid_figures(void **state)
{
    (void)state;
    static double x5[5] = {1, 2, 3, 4, 5};
    const td_axis a = {NAN, NAN, false, NULL, NULL};
    td_series s = {.x = x5, .y = x5, .n = 5, .color = -1};
    td_panel p = {.x = a, .y = a, .y2 = a, .series = &s, .nseries = 1};
    td_figure f = {.panels = &p, .npanels = 1};

    expect_invalid(NULL, "no figure");
    td_figure g = f;
    g.npanels = 0;
    expect_invalid(&g, "zero panels");
    g = f;
    g.panels = NULL;
    expect_invalid(&g, "NULL panels");
    g = f;
    g.rows = 1;
    g.cols = 1;
    g.npanels = 1;
    td_panel two[2] = {p, p};
    g.panels = two;
    g.npanels = 2;
    expect_invalid(&g, "2 panels in a 1 x 1 grid");
    g = f;
    g.width_pt = -5;
    expect_invalid(&g, "negative width");
    g = f;
    g.height_pt = NAN;
    expect_invalid(&g, "NaN height");

    td_panel q = p;
    q.series = NULL;
    g = f;
    g.panels = &q;
    expect_invalid(&g, "nseries 1 with NULL series");
    q = p;
    q.nseries = -1;
    expect_invalid(&g, "negative nseries");
    td_series t = s;
    t.axis = 2;
    q = p;
    q.series = &t;
    expect_invalid(&g, "axis 2");
    t = s;
    t.kind = (td_series_kind)99;
    expect_invalid(&g, "kind 99");
    q = p;
    q.x.log = true;
    q.x.lo = -1;
    expect_invalid(&g, "log axis from -1");
    q = p;
    q.y.log = true;
    q.y.hi = 0;
    expect_invalid(&g, "log axis to 0");
    q = p;
    q.y.lo = -INFINITY;
    expect_invalid(&g, "infinite limit");

    /* drawing: bad sizes or a broken context */
    cairo_surface_t *surf = cairo_image_surface_create(CAIRO_FORMAT_RGB24, 10, 10);
    cairo_t *cr = cairo_create(surf);
    td_error err;
    assert_int_equal(td_plot_draw(cr, &f, NAN, 100, &err), TD_ERR_INVALID);
    assert_int_equal(td_plot_draw(cr, &f, 100, 0, &err), TD_ERR_INVALID);
    assert_int_equal(td_plot_draw(NULL, &f, 100, 100, &err), TD_ERR_INVALID);
    cairo_destroy(cr);
    cairo_surface_destroy(surf);
    cairo_t *broken = cairo_create(NULL);
    assert_int_not_equal(td_plot_draw(broken, &f, 100, 100, &err), TD_OK);
    assert_true(strlen(err.msg) > 0);
    cairo_destroy(broken);

    /* resolutions */
    const char *dir = scratch_dir.dir;
    char file[128];
    snprintf(file, sizeof file, "%s/f.png", dir);
    assert_int_equal(td_plot_save(&f, file, TD_FORMAT_PNG, -72, false, &err), TD_ERR_INVALID);
    assert_int_equal(td_plot_save(&f, file, TD_FORMAT_PNG, NAN, false, &err), TD_ERR_INVALID);
    assert_int_equal(td_plot_save(&f, file, TD_FORMAT_PNG, 10000, false, &err), TD_ERR_INVALID); /* 33056 px wide */
    assert_non_null(strstr(err.msg, "pixels"));
    assert_false(exists(file));
    assert_int_equal(tmp_count(&scratch_dir), 0);
}

static void test_paths_and_formats(void **state)
{
    (void)state;
    static double x5[5] = {1, 2, 3, 4, 5};
    const td_axis a = {NAN, NAN, false, "x", NULL};
    td_series s = {.label = "s", .x = x5, .y = x5, .n = 5, .color = -1};
    td_panel p = {.x = a, .y = a, .y2 = a, .series = &s, .nseries = 1};
    td_figure f = {.panels = &p, .npanels = 1};
    td_error err = {0};

    /* an unwritable place: an I/O error, nothing behind */
    assert_int_equal(td_plot_save(&f, "/nonexistent-dir/x.png", TD_FORMAT_AUTO, 72, true, &err), TD_ERR_IO);
    assert_non_null(strstr(err.msg, "/nonexistent-dir/x.png"));
    assert_false(exists("/nonexistent-dir/x.png"));
    assert_false(exists("/nonexistent-dir/x.csv"));
    assert_int_equal(td_plot_write_csv(&f, "/nonexistent-dir/x.csv", &err), TD_ERR_IO);

    tmpdir td = scratch_dir;
    char path[256];
    /* unknown or missing extensions */
    tmp_path(&td, "x.jpg", path, sizeof path);
    assert_int_equal(td_plot_save(&f, path, TD_FORMAT_AUTO, 72, true, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, ".png"));
    assert_non_null(strstr(err.msg, ".svg"));
    assert_non_null(strstr(err.msg, ".pdf"));
    tmp_path(&td, "noext", path, sizeof path);
    assert_int_equal(td_plot_save(&f, path, TD_FORMAT_AUTO, 72, true, &err), TD_ERR_INVALID);
    tmp_path(&td, "dir.d/", path, sizeof path);
    assert_int_equal(td_plot_save(&f, path, TD_FORMAT_AUTO, 72, true, &err), TD_ERR_INVALID);
    /* the figure and its CSV cannot be one file */
    tmp_path(&td, "x.csv", path, sizeof path);
    assert_int_equal(td_plot_save(&f, path, TD_FORMAT_PNG, 72, true, &err), TD_ERR_INVALID);
    /* a directory in the way */
    tmp_path(&td, "sub.png", path, sizeof path);
    assert_int_equal(mkdir(path, 0755), 0);
    assert_int_equal(td_plot_save(&f, path, TD_FORMAT_AUTO, 72, false, &err), TD_ERR_IO);
    rmdir(path);
    assert_int_equal(tmp_count(&td), 0);

    /* case-insensitive extension; an explicit format for any name */
    tmp_path(&td, "UP.PNG", path, sizeof path);
    assert_int_equal(td_plot_save(&f, path, TD_FORMAT_AUTO, 72, true, &err), TD_OK);
    png_stats ps = png_read(path);
    assert_not_blank(&ps);
    tmp_path(&td, "UP.csv", path, sizeof path);
    assert_true(exists(path));
    tmp_path(&td, "fig.dat", path, sizeof path);
    assert_int_equal(td_plot_save(&f, path, TD_FORMAT_SVG, 0, false, &err), TD_OK);
    assert_true(starts_with_file(path, "<?xml", "<svg"));
    assert_int_equal(tmp_count(&td), 3);

    td_format fmt;
    assert_int_equal(td_format_parse("SVG", &fmt, &err), TD_OK);
    assert_int_equal(fmt, TD_FORMAT_SVG);
    assert_int_equal(td_format_parse("pdf", &fmt, &err), TD_OK);
    assert_int_equal(fmt, TD_FORMAT_PDF);
    assert_int_equal(td_format_parse("Png", &fmt, &err), TD_OK);
    assert_int_equal(fmt, TD_FORMAT_PNG);
    assert_int_equal(td_format_parse("jpeg", &fmt, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "png"));
    assert_int_equal(td_format_parse(NULL, &fmt, NULL), TD_ERR_INVALID);
    assert_string_equal(td_format_extension(TD_FORMAT_PDF), "pdf");
}

static void test_csv_details(void **state)
{
    (void)state;
    static double x3[3] = {0.1, 1.0 / 3, 2}, y3[3] = {NAN, -INFINITY, 1e-300}, x1[1] = {5};
    td_series s[3] = {{.column = "a,b \"q\"", .x = x3, .y = y3, .n = 3},
                      {.label = "\\theta (\\deg)", .x = x1, .y = x1, .n = 1},
                      {.label = "\\theta (\\deg)", .x = x1, .y = x1, .n = 1}};
    td_panel p = {.title = "two\nlines", .x = {NAN, NAN, false, NULL, NULL}, .y = {NAN, NAN, false, NULL, NULL},
                  .y2 = {NAN, NAN, false, NULL, NULL}, .series = s, .nseries = 3};
    td_figure f = {.title = "csv", .panels = &p, .npanels = 1};
    tmpdir td = scratch_dir;
    char path[256];
    tmp_path(&td, "d.csv", path, sizeof path);
    /* numbers with a '.', in any locale the program may have set */
    char *old = strdup(setlocale(LC_NUMERIC, NULL));
    if (!setlocale(LC_NUMERIC, "de_DE.UTF-8"))
        setlocale(LC_NUMERIC, "fr_FR.UTF-8");
    td_error err;
    assert_int_equal(td_plot_write_csv(&f, path, &err), TD_OK);
    setlocale(LC_NUMERIC, old);
    free(old);
    FILE *in = fopen(path, "r");
    assert_non_null(in);
    char buf[4096];
    size_t n = fread(buf, 1, sizeof buf - 1, in);
    fclose(in);
    buf[n] = '\0';
    /* the title as the comment, a line per column, quoted names, unique names,
     * %.10g numbers, empty fields for NaN, inf and the padding */
    assert_true(strncmp(buf, "# csv\n# x: -\n", strlen("# csv\n# x: -\n")) == 0);
    assert_null(strstr(buf, "# panel"));
    assert_null(strstr(buf, "# figure"));
    assert_non_null(strstr(buf, "\nx,\"a,b \"\"q\"\"\",p1_x,theta_deg,theta_deg_2\n"));
    assert_non_null(strstr(buf, "\n0.1,,5,5,5\n"));
    assert_non_null(strstr(buf, "\n0.3333333333,,,,\n"));
    assert_non_null(strstr(buf, "\n2,1e-300,,,\n"));
    assert_null(strstr(buf, "nan"));
    assert_null(strstr(buf, "inf"));
}

/* The comment block: csv_comment's lines, then "# name: description" for
 * every column in order (the unit, else the axis label flattened); short
 * x names from td_axis.column or the label, prefixed by the panel only
 * when repeated. */
static void test_csv_header(void **state)
{
    (void)state;
    static double t[3] = {0, 1, 2}, a[3] = {1, 2, 3}, b[3] = {3, 2, 1}, s[2] = {0.5, 0.75};
    td_series s1[2] = {{.label = "conventional", .column = "x_conventional", .x = t, .y = a, .n = 3},
                       {.label = "enhanced", .column = "x_enhanced", .x = t, .y = b, .n = 3, .unit = "um"}};
    td_series s2[1] = {{.column = "k_o", .x = s, .y = s, .n = 2}};
    td_series s3[1] = {{.column = "x_again", .x = t, .y = b, .n = 3}};
    td_panel p[3] = {
        {.x = {NAN, NAN, false, "t \\omega_{n}", "t"}, .y = {NAN, NAN, false, "x (\\mu m)", NULL},
         .y2 = {NAN, NAN, false, NULL, NULL}, .series = s1, .nseries = 2},
        {.x = {NAN, NAN, false, "position along the line of action s (mm)", NULL},
         .y = {NAN, NAN, false, "k_{o} (N/m)", NULL}, .y2 = {NAN, NAN, false, NULL, NULL}, .series = s2,
         .nseries = 1},
        {.x = {NAN, NAN, false, "t \\omega_{n}", "t"}, .y = {NAN, NAN, false, "x (\\mu m)", NULL},
         .y2 = {NAN, NAN, false, NULL, NULL}, .series = s3, .nseries = 1},
    };
    td_figure f = {.title = "Fig 10: the film stiffness", .panels = p, .npanels = 3, /* said by the comment */
                   .csv_comment = "Fig 10: the film stiffness\npreset: paper-table1; overrides: none"};
    char path[256];
    tmp_path(&scratch_dir, "h.csv", path, sizeof path);
    td_error err;
    assert_int_equal(td_plot_write_csv(&f, path, &err), TD_OK);
    FILE *in = fopen(path, "r");
    assert_non_null(in);
    char buf[4096];
    size_t n = fread(buf, 1, sizeof buf - 1, in);
    fclose(in);
    buf[n] = '\0';
    const char *want = "# Fig 10: the film stiffness\n"
                       "# preset: paper-table1; overrides: none\n"
                       "# t: t \xcf\x89_n\n"
                       "# x_conventional: x (\xce\xbcm)\n"
                       "# x_enhanced: um\n"
                       "# s_mm: position along the line of action s (mm)\n"
                       "# k_o: k_o (N/m)\n"
                       "# p3_t: t \xcf\x89_n\n"
                       "# x_again: x (\xce\xbcm)\n"
                       "t,x_conventional,x_enhanced,s_mm,k_o,p3_t,x_again\n";
    assert_true(strncmp(buf, want, strlen(want)) == 0);
    /* every name short */
    const char *hdr = strstr(buf, "\nt,") + 1;
    for (const char *c = hdr, *start = hdr; *c && *c != '\n'; c++)
        if (c[1] == ',' || c[1] == '\n') {
            assert_true(c + 1 - start <= 16);
            start = c + 2;
        }
    /* without comment or title: a generic line */
    f.csv_comment = NULL;
    f.title = NULL;
    assert_int_equal(td_plot_write_csv(&f, path, &err), TD_OK);
    in = fopen(path, "r");
    n = fread(buf, 1, sizeof buf - 1, in);
    fclose(in);
    buf[n] = '\0';
    assert_true(strncmp(buf, "# tribodyn figure\n# t: ", strlen("# tribodyn figure\n# t: ")) == 0);
    /* a series' own x column under its own name (a phase plane's x of one model) */
    s3[0].x = b; /* not the previous series' x: it writes one */
    s3[0].x_column = "x_orbit_enhanced";
    assert_int_equal(td_plot_write_csv(&f, path, &err), TD_OK);
    in = fopen(path, "r");
    n = fread(buf, 1, sizeof buf - 1, in);
    fclose(in);
    buf[n] = '\0';
    assert_non_null(strstr(buf, "\nt,x_conventional,x_enhanced,s_mm,k_o,x_orbit_enhanced,x_again\n"));
    assert_non_null(strstr(buf, "\n# x_orbit_enhanced: t"));
}

static void test_draw_into_context(void **state)
{
    (void)state;
    make_data();
    td_series s = {.label = "k", .x = T, .y = K, .n = NP, .color = 2, .width = 2};
    td_panel p = {.x = {NAN, NAN, false, "t", NULL}, .y = {NAN, NAN, false, "k", NULL}, .y2 = {NAN, NAN, false, NULL, NULL},
                  .series = &s, .nseries = 1, .legend = true};
    td_figure f = {.panels = &p, .npanels = 1};
    /* a recording surface (any backend) and a context whose state must survive */
    cairo_surface_t *rec = cairo_recording_surface_create(CAIRO_CONTENT_COLOR_ALPHA, NULL);
    cairo_t *cr = cairo_create(rec);
    cairo_set_line_width(cr, 7);
    cairo_translate(cr, 10, 20);
    td_error err;
    assert_int_equal(td_plot_draw(cr, &f, 300, 200, &err), TD_OK);
    assert_true(cairo_get_line_width(cr) == 7);
    double x = 0, y = 0;
    cairo_user_to_device(cr, &x, &y);
    assert_true(x == 10 && y == 20);
    double x0, y0, w, h;
    cairo_recording_surface_ink_extents(rec, &x0, &y0, &w, &h);
    assert_true(w > 250 && h > 150 && w < 320 && h < 220);
    cairo_destroy(cr);
    cairo_surface_destroy(rec);

    /* a long series and a dense Poincare section stay quick and sane */
    int n = 200000;
    double *bx = malloc((size_t)n * sizeof *bx), *by = malloc((size_t)n * sizeof *by);
    for (int i = 0; i < n; i++) {
        bx[i] = i;
        by[i] = sin(i * 0.001) + (i % 1000 == 0 ? NAN : 0);
    }
    td_series big[2] = {{.label = "line", .x = bx, .y = by, .n = n, .color = -1},
                        {.label = "points", .x = bx, .y = by, .n = n, .kind = TD_SERIES_SCATTER, .color = -1}};
    p.series = big;
    p.nseries = 2;
    cairo_surface_t *img = cairo_image_surface_create(CAIRO_FORMAT_RGB24, 400, 300);
    cr = cairo_create(img);
    assert_int_equal(td_plot_draw(cr, &f, 400, 300, &err), TD_OK);
    cairo_destroy(cr);
    cairo_surface_destroy(img);
    free(bx);
    free(by);
}

/* ---- what the pixels show ---- */

/* f drawn at 2 pixels per point */
static cairo_surface_t *render(const td_figure *f, double w, double h)
{
    cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, (int)(2 * w), (int)(2 * h));
    cairo_t *cr = cairo_create(s);
    cairo_scale(cr, 2, 2);
    td_error err;
    if (td_plot_draw(cr, f, w, h, &err) != TD_OK)
        fail_msg("draw: %s", err.msg);
    cairo_destroy(cr);
    cairo_surface_flush(s);
    return s;
}

static uint32_t pixel(cairo_surface_t *s, int x, int y)
{
    uint32_t p;
    memcpy(&p, cairo_image_surface_get_data(s) + y * cairo_image_surface_get_stride(s) + 4 * x, 4);
    return p;
}

/* bounding box and count of the pixels near a colour */
static long colour_box(cairo_surface_t *s, int r, int g, int b, int tol, int *x0, int *y0, int *x1, int *y1)
{
    int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s);
    long n = 0;
    *x0 = w;
    *y0 = h;
    *x1 = *y1 = -1;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            if (near(pixel(s, x, y), r, g, b, tol)) {
                n++;
                *x0 = x < *x0 ? x : *x0;
                *y0 = y < *y0 ? y : *y0;
                *x1 = x > *x1 ? x : *x1;
                *y1 = y > *y1 ? y : *y1;
            }
    return n;
}

static bool dark(uint32_t p)
{
    return ((p >> 16) & 0xff) < 140 && ((p >> 8) & 0xff) < 140 && (p & 0xff) < 200;
}

/* dark pixels right of the frame's right edge (the darkest column of the right half) */
static long dark_beyond_frame(cairo_surface_t *s)
{
    int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s);
    int edge = w / 2, best = -1;
    for (int x = w / 2; x < w; x++) {
        int n = 0;
        for (int y = 0; y < h; y++)
            n += dark(pixel(s, x, y));
        if (n > best) {
            best = n;
            edge = x;
        }
    }
    long n = 0;
    for (int y = 0; y < h; y++)
        for (int x = edge + 3; x < w; x++)
            n += dark(pixel(s, x, y));
    return n;
}

static void test_clipping_and_breaks(void **state)
{
    (void)state;
    /* lines far outside fixed axes stay inside the data area */
    static double x[4] = {-10, 10, -1e300, 1e300}, y[4] = {0.5, 0.5, -1e300, 1e300};
    td_series s = {.x = x, .y = y, .n = 4, .color = 0, .width = 2};
    td_panel p = {.x = {0, 1, false, NULL, NULL}, .y = {0, 1, false, NULL, NULL}, .y2 = {NAN, NAN, false, NULL, NULL}, .series = &s,
                  .nseries = 1};
    td_figure f = {.panels = &p, .npanels = 1};
    cairo_surface_t *img = render(&f, 300, 200);
    int x0, y0, x1, y1;
    long n = colour_box(img, 0, 114, 178, 20, &x0, &y0, &x1, &y1);
    assert_true(n > 100);
    assert_true(x0 > 20 && x1 < 600 - 10 && y0 > 6 && y1 < 400 - 10); /* the margins are a few pt */
    cairo_surface_destroy(img);

    /* a NaN breaks the line: 0..4 and 6..10 drawn, nothing in between */
    static double bx[11], by[11];
    for (int i = 0; i <= 10; i++) {
        bx[i] = i;
        by[i] = i == 5 ? NAN : 0.5;
    }
    s = (td_series){.x = bx, .y = by, .n = 11, .color = 0, .width = 2};
    p.x = (td_axis){0, 10, false, NULL, NULL};
    img = render(&f, 300, 200);
    colour_box(img, 0, 114, 178, 20, &x0, &y0, &x1, &y1);
    int row = (y0 + y1) / 2, width = x1 - x0;
    int at = 0, gap = 0;
    for (int xx = x0; xx <= x1; xx++) {
        bool blue = near(pixel(img, xx, row), 0, 114, 178, 60);
        if (!blue)
            gap++;
        if (xx == x0 + width / 2)
            at = blue;
    }
    assert_false(at);
    assert_true(gap > 0.15 * width && gap < 0.25 * width); /* from 4 to 6 of 0..10 */
    cairo_surface_destroy(img);
}

static void test_legend_avoids_data(void **state)
{
    (void)state;
    /* the diagonal covers the top-right and bottom-left corners */
    static double x[2] = {0, 1};
    td_series s = {.label = "a rather long legend entry", .x = x, .y = x, .n = 2, .color = 0, .width = 2};
    td_panel p = {.x = {0, 1, false, NULL, NULL}, .y = {0, 1, false, NULL, NULL}, .y2 = {NAN, NAN, false, NULL, NULL}, .series = &s,
                  .nseries = 1, .legend = true};
    td_figure f = {.panels = &p, .npanels = 1};
    cairo_surface_t *img = render(&f, 320, 320);
    /* the legend's sample line: the only long horizontal blue runs */
    long sx = 0, sy = 0, count = 0;
    for (int yy = 0; yy < 640; yy++) {
        int run = 0;
        for (int xx = 0; xx < 640; xx++) {
            run = near(pixel(img, xx, yy), 0, 114, 178, 40) ? run + 1 : 0;
            if (run >= 25) {
                sx += xx;
                sy += yy;
                count++;
            }
        }
    }
    assert_true(count > 10);
    sx /= count;
    sy /= count;
    bool top_left = sx < 320 && sy < 320, bottom_right = sx > 320 && sy > 320;
    assert_true(top_left || bottom_right);
    /* the diagonal shows in every row it spans: nothing hides it */
    int x0, y0, x1, y1;
    colour_box(img, 0, 114, 178, 40, &x0, &y0, &x1, &y1);
    int rows = 0, shown = 0;
    for (int yy = y0 + 4; yy <= y1 - 4; yy++) {
        bool any = false;
        for (int xx = 0; xx < 640 && !any; xx++)
            any = near(pixel(img, xx, yy), 0, 114, 178, 40) &&
                  !(abs(yy - (int)sy) < 4 && abs(xx - (int)sx) < 30); /* not the sample */
        rows++;
        shown += any;
    }
    assert_true(shown >= rows - 2);
    cairo_surface_destroy(img);
}

static void test_right_axis_and_colorbar(void **state)
{
    (void)state;
    static double x[3] = {0, 1, 2}, y[3] = {10, 30, 20};
    td_series s = {.label = "film", .x = x, .y = y, .n = 3, .color = -1};
    td_panel p = {.x = {NAN, NAN, false, "x", NULL}, .y = {NAN, NAN, false, "p", NULL}, .y2 = {NAN, NAN, false, "h", NULL},
                  .series = &s, .nseries = 1};
    td_figure f = {.panels = &p, .npanels = 1};
    /* on the left axis the right margin is bare; on the right axis it holds ticks and labels */
    cairo_surface_t *left = render(&f, 300, 200);
    s.axis = 1;
    cairo_surface_t *right = render(&f, 300, 200);
    long bare = dark_beyond_frame(left), labelled = dark_beyond_frame(right);
    assert_true(labelled > 300 && labelled > 4 * bare);
    cairo_surface_destroy(left);
    cairo_surface_destroy(right);

    /* a colour bar brings the colour map's many colours */
    s.axis = 0;
    p.colorbar_label = "T (K)";
    p.colorbar_lo = 300;
    p.colorbar_hi = 400;
    cairo_surface_t *bar = render(&f, 300, 200);
    double lo[3], hi[3];
    /* green and pink: no blend of the blue line, black and white makes them */
    td_colormap(0.3, lo);
    td_colormap(0.6, hi);
    /* mean positions of the two colours; nearly all of them right of the data */
    double my[2] = {0, 0};
    const double *want[2] = {lo, hi};
    for (int c = 0; c < 2; c++) {
        long n = 0, right_side = 0;
        int r = (int)lround(want[c][0] * 255), g = (int)lround(want[c][1] * 255);
        int b = (int)lround(want[c][2] * 255);
        for (int yy = 0; yy < 400; yy++)
            for (int xx = 0; xx < 600; xx++)
                if (near(pixel(bar, xx, yy), r, g, b, 4)) {
                    n++;
                    right_side += xx > 400;
                    my[c] += yy;
                }
        assert_true(n > 20);
        assert_true(right_side > 0.9 * n);
        my[c] /= n;
    }
    assert_true(my[0] > my[1] + 50); /* low values at the bottom */
    cairo_surface_destroy(bar);
}

static bool black(uint32_t p)
{
    return ((p >> 16) & 0xff) < 100 && ((p >> 8) & 0xff) < 100 && (p & 0xff) < 100;
}

/* black ink between the first panel's bottom edge (and its tick marks) and
 * the second panel's top edge, inside the frames' width */
static long ink_between_panels(cairo_surface_t *s)
{
    int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s);
    int edges[16], ne = 0;
    bool in = false;
    for (int y = 0; y < h && ne < 16; y++) {
        int n = 0;
        for (int x = 0; x < w; x++)
            n += black(pixel(s, x, y));
        bool edge = n > w / 2;
        if (edge && !in)
            edges[ne++] = y;
        in = edge;
    }
    assert_true(ne >= 4); /* top and bottom of at least two frames */
    /* the frames' sides: the blackest columns of each half */
    int left = 0, right = w - 1, bl = -1, br = -1;
    for (int x = 0; x < w; x++) {
        int n = 0;
        for (int y = 0; y < h; y++)
            n += black(pixel(s, x, y));
        if (x < w / 2 && n > bl) {
            bl = n;
            left = x;
        }
        if (x >= w / 2 && n > br) {
            br = n;
            right = x;
        }
    }
    long ink = 0;
    /* NOLINTNEXTLINE(clang-analyzer-core.UndefinedBinaryOperatorResult): assert_true(ne >= 4) stopped short */
    for (int y = edges[1] + 12; y < edges[2] - 2; y++) /* past 3.5 pt tick marks at 2 px per pt */
        for (int x = left + 3; x < right - 3; x++)
            ink += black(pixel(s, x, y));
    return ink;
}

static void test_shared_x(void **state)
{
    (void)state;
    make_data();
    td_series s[3] = {{.x = T, .y = A, .n = NP, .color = -1},
                      {.x = T, .y = K, .n = NP, .color = -1},
                      {.x = T, .y = F, .n = NP, .color = -1}};
    td_panel p[3];
    for (int i = 0; i < 3; i++)
        p[i] = (td_panel){.x = {NAN, NAN, false, "time (ms)", NULL}, .y = {NAN, NAN, false, "y", NULL},
                          .y2 = {NAN, NAN, false, NULL, NULL}, .series = &s[i], .nseries = 1};
    td_figure f = {.panels = p, .npanels = 3, .share_x = true};
    double w, h;
    td_plot_page_size(&f, &w, &h);
    cairo_surface_t *shared = render(&f, w, h);
    f.share_x = false;
    cairo_surface_t *apart = render(&f, w, h);
    long a = ink_between_panels(shared), b = ink_between_panels(apart);
    assert_true(a < 10);  /* only the bottom row has x tick labels and the x label */
    assert_true(b > 200); /* (and the measure does see them when they are there) */
    cairo_surface_destroy(shared);
    cairo_surface_destroy(apart);
}

static void test_page_size(void **state)
{
    (void)state;
    td_panel p[6] = {{0}};
    td_figure f = {.panels = p, .npanels = 1};
    double w, h;
    /* one column of panels: 84 mm = 238.1 pt; two columns: 174 mm = 493.2 pt */
    td_plot_page_size(&f, &w, &h);
    assert_true(fabs(w - 84 / 25.4 * 72) < 1e-9);
    assert_true(h > 100 && h < w);
    f.npanels = 3; /* stacked: taller, same width */
    double h1 = h;
    td_plot_page_size(&f, &w, &h);
    assert_true(fabs(w - 84 / 25.4 * 72) < 1e-9 && h > 2 * h1);
    f.npanels = 6; /* 3 x 2 */
    f.cols = 2;
    td_plot_page_size(&f, &w, &h);
    assert_true(fabs(w - 174 / 25.4 * 72) < 1e-9);
    assert_true(h <= 234 / 25.4 * 72 + 1e-9);
    f.cols = 1; /* six stacked rows would be taller than the page: capped */
    td_plot_page_size(&f, &w, &h);
    assert_true(fabs(h - 234 / 25.4 * 72) < 1e-9);
    f.width_pt = 252;
    f.height_pt = 700;
    td_plot_page_size(&f, &w, &h);
    assert_true(w == 252 && h == 700);
    td_plot_page_size(NULL, &w, &h);
    assert_true(fabs(w - TD_JOURNAL_SINGLE_PT) < 1e-9 && h < w);
}

/* ---- issue 15: the files' sizes, text inside the page, legends off the data ---- */

/* CRC-32 as PNG defines it (ISO 3309, reflected polynomial 0xedb88320) */
static uint32_t crc32_png(const unsigned char *p, size_t n)
{
    uint32_t c = 0xffffffffu;
    for (size_t i = 0; i < n; i++) {
        c ^= p[i];
        for (int k = 0; k < 8; k++)
            c = (c & 1u) ? (c >> 1) ^ 0xedb88320u : c >> 1;
    }
    return ~c;
}

static uint32_t be32(const unsigned char *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

static unsigned char *slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        fail_msg("cannot read '%s'", path);
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *b = malloc((size_t)len + 1);
    *n = fread(b, 1, (size_t)len, f);
    b[*n] = 0;
    fclose(f);
    return b;
}

static td_figure one_line_figure(td_panel *p, td_series *se)
{
    static double x[5] = {0, 1, 2, 3, 4}, y[5] = {1, 3, 2, 5, 4};
    *se = (td_series){.label = "film", .x = x, .y = y, .n = 5, .color = -1};
    *p = (td_panel){.x = {NAN, NAN, false, "t (s)", NULL}, .y = {NAN, NAN, false, "x (mm)", NULL},
                    .y2 = {NAN, NAN, false, NULL, NULL}, .series = se, .nseries = 1};
    return (td_figure){.panels = p, .npanels = 1};
}

static void test_png_phys_and_pdf_size(void **state)
{
    (void)state;
    /* the CRC routine against the well-known CRC of an empty IEND chunk */
    assert_true(crc32_png((const unsigned char *)"IEND", 4) == 0xAE426082u);
    td_panel p;
    td_series se;
    td_figure f = one_line_figure(&p, &se);
    double w, h;
    td_plot_page_size(&f, &w, &h);
    const double dpis[3] = {100, 150, 300};
    char path[256];
    td_error err;
    for (int i = 0; i < 3; i++) {
        tmp_path(&scratch_dir, "phys.png", path, sizeof path);
        assert_int_equal(td_plot_save(&f, path, TD_FORMAT_PNG, dpis[i], false, &err), TD_OK);
        size_t n;
        unsigned char *b = slurp(path, &n);
        assert_true(n > 8 + 25 + 21);
        assert_memory_equal(b, "\x89PNG\r\n\x1a\n", 8);
        assert_memory_equal(b + 12, "IHDR", 4);
        /* the pixel size: the page at dpi / 72 pixels per point */
        assert_int_equal(be32(b + 16), lround(w * dpis[i] / 72));
        assert_int_equal(be32(b + 20), lround(h * dpis[i] / 72));
        /* pHYs right after IHDR: 9 bytes, x and y pixels per metre, unit 1 */
        const unsigned char *c = b + 33;
        assert_int_equal(be32(c), 9);
        assert_memory_equal(c + 4, "pHYs", 4);
        uint32_t ppm = (uint32_t)lround(dpis[i] / 0.0254);
        assert_int_equal(be32(c + 8), ppm);
        assert_int_equal(be32(c + 12), ppm);
        assert_int_equal(c[16], 1);
        assert_true(be32(c + 17) == crc32_png(c + 4, 13));
        free(b);
        cairo_surface_t *img = cairo_image_surface_create_from_png(path);
        assert_int_equal(cairo_surface_status(img), CAIRO_STATUS_SUCCESS);
        assert_int_equal(cairo_image_surface_get_width(img), lround(w * dpis[i] / 72));
        cairo_surface_destroy(img);
    }
    /* PDF and SVG pages are the page size in points: 84 mm wide */
    assert_true(fabs(w - 84 / 25.4 * 72) < 1e-9);
    tmp_path(&scratch_dir, "size.pdf", path, sizeof path);
    assert_int_equal(td_plot_save(&f, path, TD_FORMAT_PDF, 0, false, &err), TD_OK);
    size_t n;
    unsigned char *b = slurp(path, &n);
    const char *mb = NULL;
    for (size_t i = 0; i + 10 < n && !mb; i++)
        if (memcmp(b + i, "/MediaBox", 9) == 0)
            mb = (const char *)b + i;
    assert_non_null(mb);
    double x0, y0, x1, y1;
    assert_int_equal(sscanf(mb, "/MediaBox [ %lf %lf %lf %lf ]", &x0, &y0, &x1, &y1), 4);
    assert_true(x0 == 0 && y0 == 0 && fabs(x1 - w) < 1e-3 && fabs(y1 - h) < 1e-3);
    free(b);
    tmp_path(&scratch_dir, "size.svg", path, sizeof path);
    assert_int_equal(td_plot_save(&f, path, TD_FORMAT_SVG, 0, false, &err), TD_OK);
    b = slurp(path, &n);
    const char *sw = strstr((const char *)b, "width=\"");
    assert_non_null(sw);
    assert_true(fabs(strtod(sw + 7, NULL) - w) < 0.01);
    free(b);
}

/* the hard cases for text: long titles and labels, dual axes, colour bars,
 * 3 x 2 grids, at both journal widths */
static void test_text_inside_page(void **state)
{
    (void)state;
    make_data();
    td_series s[6] = {
        {.label = "dynamic transmission error of the enhanced film model", .x = T, .y = A, .n = NP, .color = -1},
        {.label = "mesh stiffness k_{m}(t)", .x = T, .y = K, .n = NP, .color = -1, .axis = 1},
        {.label = "F_{m}", .x = T, .y = F, .n = NP, .color = -1},
        {.label = "a", .x = T, .y = A, .n = NP, .color = -1, .dash = TD_DASH_DASHDOT},
        {.label = "b", .x = T, .y = F, .n = NP, .color = -1, .kind = TD_SERIES_SCATTER, .marker = TD_MARKER_RING},
        {.label = "c", .x = T, .y = K, .n = NP, .color = -1},
    };
    td_panel p[6];
    for (int k = 0; k < 6; k++)
        p[k] = (td_panel){.title = "normal damping coefficient of the oil film along the line of action, a very "
                                   "long panel title indeed",
                          .x = {NAN, NAN, false, "position along the path of contact, from A to E s (mm)", NULL},
                          .y = {NAN, NAN, false, "normal damping coefficient of the film c_{no} (N s/m)", NULL},
                          .y2 = {NAN, NAN, false, "combined mesh stiffness k_{m} (N/m)", NULL},
                          .series = &s[k], .nseries = 1, .legend = true};
    p[0].nseries = 2; /* dual axes */
    p[1].colorbar_label = "pressure p (GPa)";
    p[1].colorbar_lo = 0;
    p[1].colorbar_hi = 1.2e9;
    const double mx[3] = {1, 1.05, 1.1};
    const char *ml[3] = {"A", "D", "P"};
    for (int m = 0; m < 3; m++) {
        p[2].mark[m].x = mx[m];
        p[2].mark[m].label = ml[m];
    }
    p[2].nmarks = 3;
    p[2].note = "period 1 after 40 mesh periods";
    p[3].band[0].lo = 2;
    p[3].band[0].hi = 4;
    p[3].band[0].label = "single-tooth zone";
    p[3].nbands = 1;
    p[4].tag = "(e) approach, the long tag";
    td_figure figs[3] = {
        {.title = "Fig 10: the film stiffness model against the conventional one, a long figure title",
         .panels = p, .npanels = 6, .rows = 3, .cols = 2, .letters = true},
        {.panels = p, .npanels = 6, .rows = 3, .cols = 2, .letters = true},
        {.panels = p, .npanels = 3, .letters = true, .share_x = true},
    };
    const double widths[2] = {TD_JOURNAL_SINGLE_PT, TD_JOURNAL_DOUBLE_PT};
    td_error err;
    for (int fi = 0; fi < 3; fi++)
        for (int wi = 0; wi < 2; wi++) {
            double w = widths[wi], h;
            td_plot_page_size(&figs[fi], NULL, &h);
            double box[4];
            assert_int_equal(td_plot_text_bounds(&figs[fi], w, h, box, &err), TD_OK);
            /* text was drawn, and all of it on the page */
            assert_true(box[2] > box[0] && box[3] > box[1]);
            if (!(box[0] >= 0 && box[1] >= 0 && box[2] <= w && box[3] <= h))
                fail_msg("figure %d at %.0f x %.0f pt: text over %.1f %.1f .. %.1f %.1f", fi, w, h, box[0], box[1],
                         box[2], box[3]);
        }
    /* the measure sees text beyond the page when there is some: a y label
     * rotated in a page too short for it */
    td_figure tiny = {.panels = p, .npanels = 1};
    double box[4];
    assert_int_equal(td_plot_text_bounds(&tiny, 60, 30, box, &err), TD_OK);
    assert_true(box[0] < 0 || box[1] < 0 || box[2] > 60 || box[3] > 30);
    /* no text: all zeros */
    td_series bare = {.x = T, .y = A, .n = NP, .color = 0};
    td_panel bp = {.x = {0, 1, false, NULL, NULL}, .y = {0, 1, false, NULL, NULL}, .y2 = {NAN, NAN, false, NULL, NULL},
                   .series = &bare, .nseries = 1};
    td_figure none = {.panels = &bp, .npanels = 1};
    /* (ticks have labels: the measure does count them) */
    assert_int_equal(td_plot_text_bounds(&none, 200, 150, box, &err), TD_OK);
    assert_true(box[2] > box[0]);
    assert_int_equal(td_plot_text_bounds(NULL, 200, 150, box, &err), TD_ERR_INVALID);
}

/* does the segment (ax, ay)-(bx, by) touch the rectangle x, y, w, h? */
static bool segment_hits(const double r[4], double ax, double ay, double bx, double by)
{
    const double box[4] = {r[0], r[0] + r[2], r[1], r[1] + r[3]};
    return td_clip_segment(box, &ax, &ay, &bx, &by, NULL, NULL);
}

static double to_x(const td_panel_layout *L, double v)
{
    return L->data[0] + (v - L->x_lo) / (L->x_hi - L->x_lo) * L->data[2];
}

static double to_y(const td_panel_layout *L, double v)
{
    return L->data[1] + L->data[3] - (v - L->y_lo) / (L->y_hi - L->y_lo) * L->data[3];
}

/* no segment of a line and no marker of a scatter under the legend box */
static void assert_legend_clear(const td_figure *f, double w, double h, bool *outside)
{
    td_panel_layout L[8];
    td_error err;
    assert_int_equal(td_plot_layout_info(f, w, h, L, &err), TD_OK);
    for (int k = 0; k < f->npanels; k++) {
        const td_panel *p = &f->panels[k];
        if (!p->legend)
            continue;
        assert_true(L[k].legend[2] > 0 && L[k].legend[3] > 0);
        outside[k] = L[k].legend_outside;
        if (L[k].legend_outside) /* above the data rectangle */
            assert_true(L[k].legend[1] + L[k].legend[3] <= L[k].data[1]);
        for (int j = 0; j < p->nseries; j++) {
            const td_series *se = &p->series[j];
            for (int i = 0; i < se->n; i++) {
                double ax = to_x(&L[k], se->x[i]), ay = to_y(&L[k], se->y[i]);
                if (se->kind == TD_SERIES_SCATTER) {
                    double r[4] = {L[k].legend[0] - 2, L[k].legend[1] - 2, L[k].legend[2] + 4, L[k].legend[3] + 4};
                    if (ax >= r[0] && ax <= r[0] + r[2] && ay >= r[1] && ay <= r[1] + r[3])
                        fail_msg("panel %d: point %d of series %d under the legend", k, i, j);
                } else if (i + 1 < se->n) {
                    double bx = to_x(&L[k], se->x[i + 1]), by = to_y(&L[k], se->y[i + 1]);
                    if (segment_hits(L[k].legend, ax, ay, bx, by))
                        fail_msg("panel %d: segment %d of series %d under the legend", k, i, j);
                }
            }
        }
    }
}

static void test_legend_never_on_data(void **state)
{
    (void)state;
    enum { N = 300 };
    static double x[N], full[3][N], low[N], pts[N];
    for (int i = 0; i < N; i++) {
        x[i] = i / (double)(N - 1);
        /* three curves sweeping the whole panel, top to bottom */
        for (int c = 0; c < 3; c++)
            full[c][i] = sin(2 * M_PI * (3 + c) * x[i] + c);
        low[i] = -0.8 + 0.1 * sin(20 * x[i]);
        pts[i] = cos(7 * x[i] + 0.3 * i);
    }
    td_series crowd[4] = {
        {.label = "conventional", .x = x, .y = full[0], .n = N, .color = 0},
        {.label = "film stiffness", .x = x, .y = full[1], .n = N, .color = 1, .dash = TD_DASH_DASHED},
        {.label = "normal damping", .x = x, .y = full[2], .n = N, .color = 2, .dash = TD_DASH_DOTTED},
        {.label = "Poincar\xc3\xa9 points", .x = x, .y = pts, .n = N, .color = 3, .kind = TD_SERIES_SCATTER},
    };
    td_series quiet[2] = {{.label = "low", .x = x, .y = low, .n = N, .color = 0},
                          {.label = "also low", .x = x, .y = low, .n = N, .color = 1, .dash = TD_DASH_DASHED}};
    td_panel p[4];
    for (int k = 0; k < 4; k++)
        p[k] = (td_panel){.x = {NAN, NAN, false, "t (s)", NULL}, .y = {-1, 1, false, "x (mm)", NULL},
                          .y2 = {NAN, NAN, false, NULL, NULL}, .series = crowd, .nseries = 4, .legend = true};
    p[1].y = (td_axis){NAN, NAN, false, "x (mm)", NULL}; /* free to make room above the data */
    p[1].nseries = 3;
    p[2].series = quiet; /* room at the top inside the fixed range */
    p[2].nseries = 2;
    p[3].nseries = 1;
    td_figure f = {.panels = p, .npanels = 4, .letters = true};
    const double widths[2] = {TD_JOURNAL_SINGLE_PT, TD_JOURNAL_DOUBLE_PT};
    for (int wi = 0; wi < 2; wi++) {
        f.cols = wi == 0 ? 1 : 2;
        double h;
        td_plot_page_size(&f, NULL, &h);
        bool outside[4] = {false};
        assert_legend_clear(&f, widths[wi], h, outside);
        assert_true(outside[0]);  /* fixed range, data everywhere: above the panel */
        assert_false(outside[2]); /* the top of the panel is free: inside */
    }
    /* an image (a regime map) covers its whole data rectangle: however few
     * series mark it, a legend inside would hide cells */
    cairo_surface_t *map = cairo_image_surface_create(CAIRO_FORMAT_RGB24, 8, 6);
    p[2].image = map;
    f.npanels = 3;
    f.cols = 1;
    double h;
    td_plot_page_size(&f, NULL, &h);
    td_panel_layout lay[3];
    td_error err;
    assert_int_equal(td_plot_layout_info(&f, TD_JOURNAL_SINGLE_PT, h, lay, &err), TD_OK);
    assert_true(lay[2].legend_outside);
    cairo_surface_destroy(map);
}

/* dash patterns along a horizontal line: gaps counted on its row */
static int gaps_along(td_dash dash)
{
    static double x[2] = {0, 1}, y[2] = {0.5, 0.5};
    td_series se = {.x = x, .y = y, .n = 2, .color = 0, .width = 1.5, .dash = dash};
    td_panel p = {.x = {0, 1, false, NULL, NULL}, .y = {0, 1, false, NULL, NULL}, .y2 = {NAN, NAN, false, NULL, NULL},
                  .series = &se, .nseries = 1};
    td_figure f = {.panels = &p, .npanels = 1};
    cairo_surface_t *img = render(&f, 200, 100);
    int x0, y0, x1, y1;
    colour_box(img, 0, 114, 178, 60, &x0, &y0, &x1, &y1);
    int row = (y0 + y1) / 2, gaps = 0;
    bool prev = true;
    for (int xx = x0; xx <= x1; xx++) {
        bool on = near(pixel(img, xx, row), 0, 114, 178, 60);
        gaps += prev && !on;
        prev = on;
    }
    cairo_surface_destroy(img);
    return gaps;
}

static void test_dashes_markers_blank(void **state)
{
    (void)state;
    int solid = gaps_along(TD_DASH_SOLID), dashed = gaps_along(TD_DASH_DASHED);
    int dotted = gaps_along(TD_DASH_DOTTED), dashdot = gaps_along(TD_DASH_DASHDOT);
    assert_int_equal(solid, 0);
    /* periods at width 1.5: dashed 6.25 + 4.1 pt, dotted 1.5 + 3.15 pt, dash-dot 6.25 + 3.2 + 1.5 + 3.2 pt,
     * over a data width of about 170 pt: gaps 170 / period, 170 / period, 2 x 170 / period */
    assert_true(dashed > 10 && dashed < 25);
    assert_true(dotted > 25 && dotted > 2 * dashed - 5);
    assert_true(dashdot > dashed + 4);
    /* a blank panel draws nothing and takes no letter; the letters skip it */
    td_series se;
    td_panel p[3];
    one_line_figure(&p[0], &se);
    p[1] = p[0];
    p[1].blank = true;
    p[2] = p[0];
    td_figure f = {.panels = p, .npanels = 3, .rows = 1, .cols = 3, .letters = true};
    td_panel_layout L[3];
    td_error err;
    assert_int_equal(td_plot_layout_info(&f, TD_JOURNAL_DOUBLE_PT, 150, L, &err), TD_OK);
    assert_true(L[1].data[2] == 0 && L[0].data[2] > 0 && L[2].data[2] > 0);
    cairo_surface_t *img = render(&f, TD_JOURNAL_DOUBLE_PT, 150);
    long ink = 0;
    for (int yy = 0; yy < 300; yy++)
        for (int xx = (int)(2 * (L[0].data[0] + L[0].data[2] + 30)); xx < (int)(2 * (L[2].data[0] - 40)); xx++)
            ink += (pixel(img, xx, yy) & 0xffffff) != 0xffffff;
    assert_true(ink == 0);
    cairo_surface_destroy(img);
    /* bad styles are refused, saying which */
    se.dash = (td_dash)9;
    assert_int_equal(td_plot_draw(NULL, &f, 100, 100, &err), TD_ERR_INVALID);
    cairo_surface_t *s1 = cairo_image_surface_create(CAIRO_FORMAT_RGB24, 10, 10);
    cairo_t *cr = cairo_create(s1);
    p[0].series = &se;
    assert_int_equal(td_plot_draw(cr, &f, 100, 100, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "dash"));
    se.dash = TD_DASH_AUTO;
    se.marker = (td_marker)-2;
    assert_int_equal(td_plot_draw(cr, &f, 100, 100, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "marker"));
    cairo_destroy(cr);
    cairo_surface_destroy(s1);
}

/* significant digits of a tick label's number (markup: "1.25", "−0.5", "2.0×10^{−9}") */
static int sig_digits(const char *label)
{
    int n = 0;
    bool lead = true;
    for (const char *c = label; *c; c++) {
        if ((unsigned char)*c == 0xc3) /* × : the mantissa ends */
            break;
        if (*c >= '0' && *c <= '9') {
            if (*c != '0')
                lead = false;
            if (!lead)
                n++;
        }
    }
    return n;
}

/* the factor an axis label names, "(10^{−4} N/m)" -> 1e-4; 1 without one */
static double label_factor(const char *text)
{
    const char *f = strstr(text, "10^{");
    if (!f)
        return 1;
    f += 4;
    int sign = 1;
    if (strncmp(f, "\xe2\x88\x92", 3) == 0) {
        sign = -1;
        f += 3;
    }
    return pow(10, sign * atoi(f));
}

/* Axes whose span is tiny beside their values: offsets from a round value
 * in the axis label, never six significant digits; a log axis over a
 * fraction of a decade labelled as a linear one, with a factor. */
static void test_axis_offsets(void **state)
{
    (void)state;
    static double x[3] = {0, 1, 2}, y[3] = {1000.0012, 1000.0015, 1000.0019}, k[3] = {1.61e10, 1.64e10, 1.69e10};
    td_series s[2] = {{.x = x, .y = y, .n = 3, .color = 0}, {.x = x, .y = k, .n = 3, .color = 0}};
    td_panel p[2] = {{.x = {NAN, NAN, false, "t (s)", NULL}, .y = {NAN, NAN, false, "k_{o} (N/m)", NULL},
                      .y2 = {NAN, NAN, false, NULL, NULL}, .series = &s[0], .nseries = 1},
                     {.x = {NAN, NAN, false, "t (s)", NULL}, .y = {NAN, NAN, true, "k_{o} (N/m)", NULL},
                      .y2 = {NAN, NAN, false, NULL, NULL}, .series = &s[1], .nseries = 1}};
    td_figure f = {.panels = p, .npanels = 2};
    td_panel_layout L[2];
    td_error err;
    assert_int_equal(td_plot_layout_info(&f, TD_JOURNAL_SINGLE_PT, 300, L, &err), TD_OK);
    /* 1000.0012 .. 1000.0019: the labels are k_o − 1000 (0.0012 .. 0.0020) */
    assert_non_null(strstr(L[0].y_text, "\xe2\x88\x92 1000 ("));
    assert_true(L[0].ny_ticks >= 3);
    for (int i = 0; i < L[0].ny_ticks; i++) {
        assert_true(sig_digits(L[0].y_tick[i]) <= 4);
        /* the label read back plus the offset is the tick: within the axis */
        double v = strtod(L[0].y_tick[i], NULL) * label_factor(L[0].y_text) + 1000;
        assert_true(v >= L[0].y_lo - 1e-9 && v <= L[0].y_hi + 1e-9);
    }
    /* 1.61e10 .. 1.69e10 on a log axis: linear ticks, one factor in the label, uniform decimals */
    assert_non_null(strstr(L[1].y_text, "10^{10}"));
    int dec = -1;
    for (int i = 0; i < L[1].ny_ticks; i++) {
        assert_null(strstr(L[1].y_tick[i], "10^"));
        const char *dot = strchr(L[1].y_tick[i], '.');
        int d = dot ? (int)strlen(dot + 1) : 0;
        if (dec < 0)
            dec = d;
        assert_int_equal(d, dec);
        assert_true(sig_digits(L[1].y_tick[i]) <= 4);
    }
}

static bool boxes_overlap(const double a[4], const double b[4])
{
    if (a[2] <= 0 || b[2] <= 0)
        return false;
    return a[0] < b[0] + b[2] && b[0] < a[0] + a[2] && a[1] < b[1] + b[3] && b[1] < a[1] + a[3];
}

/* Tags, titles and mark labels never overlap one another, at both widths,
 * with long titles and marks close together (A, D, P, B, E of a line of
 * action whose single-tooth zone is narrow) */
static void test_header_text_apart(void **state)
{
    (void)state;
    static double s[50], k[50];
    for (int i = 0; i < 50; i++) {
        s[i] = 19 + i * 0.28;
        k[i] = 1.6e10 + 1e9 * (s[i] > 25.3 && s[i] < 26.6);
    }
    td_series se = {.label = "k_o", .x = s, .y = k, .n = 50, .color = 0};
    const double mx[5] = {19.2, 25.3, 26.0, 26.6, 32.6};
    const char *ml[5] = {"A", "D", "P", "B", "E"};
    td_panel p[4];
    for (int q = 0; q < 4; q++) {
        p[q] = (td_panel){.title = q % 2 ? "oil film stiffness k_{o} along the line of action" : "k_o",
                          .x = {NAN, NAN, false, "s (mm)", NULL}, .y = {NAN, NAN, false, "k_{o} (N/m)", NULL},
                          .y2 = {NAN, NAN, false, NULL, NULL}, .series = &se, .nseries = 1, .legend = q == 3,
                          .nmarks = 5};
        for (int m = 0; m < 5; m++) {
            p[q].mark[m].x = mx[m];
            p[q].mark[m].label = ml[m];
        }
    }
    p[2].tag = "(c) the pitch point P, a long tag";
    td_figure f = {.panels = p, .npanels = 4, .letters = true};
    const double widths[2] = {TD_JOURNAL_SINGLE_PT, TD_JOURNAL_DOUBLE_PT};
    td_error err;
    for (int wi = 0; wi < 2; wi++) {
        f.cols = wi + 1;
        double h;
        td_plot_page_size(&f, NULL, &h);
        td_panel_layout L[4];
        assert_int_equal(td_plot_layout_info(&f, widths[wi], h, L, &err), TD_OK);
        for (int q = 0; q < 4; q++) {
            assert_true(L[q].tag_box[2] > 0 && L[q].title_box[2] > 0);
            assert_false(boxes_overlap(L[q].tag_box, L[q].title_box));
            assert_int_equal(L[q].nmark_boxes, 5);
            /* D, P and B are about 7 pt apart at 84 mm: P staggered up (or dropped inside) */
            bool staggered = false;
            for (int a = 1; a < L[q].nmark_boxes; a++)
                staggered = staggered || fabs(L[q].mark_box[a][1] - L[q].mark_box[0][1]) > 1;
            if (wi == 0)
                assert_true(staggered);
            for (int a = 0; a < L[q].nmark_boxes; a++) {
                assert_false(boxes_overlap(L[q].mark_box[a], L[q].tag_box));
                assert_false(boxes_overlap(L[q].mark_box[a], L[q].title_box));
                for (int b = a + 1; b < L[q].nmark_boxes; b++)
                    assert_false(boxes_overlap(L[q].mark_box[a], L[q].mark_box[b]));
            }
            /* and the tag, title and marks of the other panels */
            for (int r = 0; r < 4; r++)
                if (r != q) {
                    assert_false(boxes_overlap(L[q].tag_box, L[r].tag_box));
                    assert_false(boxes_overlap(L[q].title_box, L[r].title_box));
                    assert_false(boxes_overlap(L[q].tag_box, L[r].title_box));
                }
        }
    }
}

int main(void)
{
    /* the tests that write files get a scratch directory, removed even when they fail */
#define WITH_DIR(t) cmocka_unit_test_setup_teardown(t, make_scratch, remove_scratch)
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ticks_hand_cases),
        cmocka_unit_test(test_ticks_degenerate),
        cmocka_unit_test(test_ticks_random_invariants),
        cmocka_unit_test(test_nice_range_cases),
        cmocka_unit_test(test_labels),
        cmocka_unit_test(test_log_ticks),
        cmocka_unit_test(test_colors),
        cmocka_unit_test(test_colormap),
        cmocka_unit_test(test_text_plain),
        cmocka_unit_test(test_markup),
        WITH_DIR(test_draw_files),
        WITH_DIR(test_bad_data),
        WITH_DIR(test_invalid_figures),
        WITH_DIR(test_paths_and_formats),
        WITH_DIR(test_csv_details),
        WITH_DIR(test_csv_header),
        cmocka_unit_test(test_draw_into_context),
        cmocka_unit_test(test_clipping_and_breaks),
        cmocka_unit_test(test_legend_avoids_data),
        cmocka_unit_test(test_right_axis_and_colorbar),
        cmocka_unit_test(test_shared_x),
        cmocka_unit_test(test_colormap_viridis),
        cmocka_unit_test(test_page_size),
        WITH_DIR(test_png_phys_and_pdf_size),
        cmocka_unit_test(test_text_inside_page),
        cmocka_unit_test(test_legend_never_on_data),
        cmocka_unit_test(test_dashes_markers_blank),
        cmocka_unit_test(test_axis_offsets),
        cmocka_unit_test(test_header_text_apart),
    };
    int failed = cmocka_run_group_tests(tests, NULL, NULL);
    cairo_debug_reset_static_data(); /* Cairo's caches, so that LeakSanitizer sees only real leaks */
    return failed;
}
