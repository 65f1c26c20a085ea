/* Period detection and settling on constructed Poincare sequences; the
 * settling time and the first overshoot of a run against the closed form
 * of the linear oscillator. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "td_analysis.h"
#include "td_pipeline.h"

#define N 64

static void periodic(double *x, double *v, int n, int p, double noise)
{
    for (int i = 0; i < n; i++) {
        int r = i % p;
        x[i] = 1.0 + 0.1 * r + noise * sin(12.9898 * i);
        v[i] = 0.05 * (r * r % 7) - 0.1 + noise * cos(78.233 * i);
    }
}

static void detects_constructed_periods(void **state)
{
    (void)state;
    double x[N], v[N];
    const int ps[] = {1, 2, 3, 4, 8, 16};
    for (size_t q = 0; q < sizeof ps / sizeof ps[0]; q++) {
        periodic(x, v, N, ps[q], 1e-9);
        assert_int_equal(td_detect_period(x, v, N, 0.5, 0.5, 1e-4, 16), ps[q]);
    }
    /* period 17 is beyond the search: none */
    periodic(x, v, N, 17, 0.0);
    assert_int_equal(td_detect_period(x, v, N, 0.5, 0.5, 1e-4, 16), 0);
    /* too few points to see a period repeat twice */
    periodic(x, v, 10, 8, 0.0);
    assert_int_equal(td_detect_period(x, v, 10, 0.5, 0.5, 1e-4, 16), 0);
}

static void chaos_has_no_period(void **state)
{
    (void)state;
    /* the logistic map at r = 4 is chaotic */
    double x[N], v[N], u = 0.3;
    for (int i = 0; i < N; i++) {
        u = 4.0 * u * (1.0 - u);
        x[i] = u;
        v[i] = 0.0;
    }
    assert_int_equal(td_detect_period(x, v, N, 1.0, 1.0, 1e-4, 16), 0);
    /* the period-4 window of the logistic map at r = 3.5 */
    u = 0.3;
    for (int i = 0; i < 1000; i++)
        u = 3.5 * u * (1.0 - u);
    for (int i = 0; i < N; i++) {
        u = 3.5 * u * (1.0 - u);
        x[i] = u;
    }
    assert_int_equal(td_detect_period(x, v, N, 1.0, 1.0, 1e-4, 16), 4);
}

static void period_doubling_and_chaos_of_maps(void **state)
{
    (void)state;
    double x[N], v[N];
    /* the logistic map's period-doubling cascade: period 1 at r = 2.8
     * (fixed point 1 - 1/r), 2 at 3.2, 4 at 3.5, 8 at 3.55; chaos at 3.9 */
    const double r[] = {2.8, 3.2, 3.5, 3.55, 3.9};
    const int expect[] = {1, 2, 4, 8, 0};
    for (int q = 0; q < 5; q++) {
        double u = 0.3;
        for (int i = 0; i < 5000; i++)
            u = r[q] * u * (1.0 - u);
        for (int i = 0; i < N; i++) {
            u = r[q] * u * (1.0 - u);
            x[i] = u;
            v[i] = 0.0;
        }
        assert_int_equal(td_detect_period(x, v, N, 1.0, 1.0, 1e-4, 16), expect[q]);
        if (q == 0)
            assert_true(fabs(x[N - 1] - (1.0 - 1.0 / 2.8)) < 1e-9);
    }
    /* the Henon map (a = 1.4, b = 0.3) in both coordinates: a chaotic attractor */
    double hx = 0.1, hy = 0.1;
    for (int i = 0; i < 1000 + N; i++) {
        double nx = 1.0 - 1.4 * hx * hx + hy;
        hy = 0.3 * hx;
        hx = nx;
        if (i >= 1000) {
            x[i - 1000] = hx;
            v[i - 1000] = hy;
        }
    }
    assert_int_equal(td_detect_period(x, v, N, 3.0, 1.0, 1e-4, 16), 0);
    /* a period-2 orbit still approaching (the gap 0.01 0.95^i closes by
     * 1e-3 over two periods at the start) is not yet periodic; with
     * integration noise of 1e-8 it is */
    for (int i = 0; i < N; i++) {
        x[i] = (i % 2 ? 1.3 : 0.9) + 1e-2 * pow(0.95, i);
        v[i] = (i % 2 ? 0.1 : -0.2) + 1e-8 * sin(7.0 * i);
    }
    assert_int_equal(td_detect_period(x, v, N, 1.0, 1.0, 1e-4, 16), 0);
    for (int i = 0; i < N; i++)
        x[i] = (i % 2 ? 1.3 : 0.9) + 1e-8 * cos(3.0 * i);
    assert_int_equal(td_detect_period(x, v, N, 1.0, 1.0, 1e-4, 16), 2);
}

static void poincare_settling_of_constructed_sequences(void **state)
{
    (void)state;
    double x[N];
    /* |x_k - x_{k-1}| = 0.5^k: below 1e-3 from k = 10 (0.5^10 = 9.8e-4, 0.5^9 = 2.0e-3) */
    for (int i = 0; i < N; i++)
        x[i] = 1.0 + pow(0.5, i);
    assert_int_equal(td_settling_poincare(x, N, 1, 1e-3), 10);
    /* the tolerance must hold over the last TD_SETTLING_HOLD_PERIODS periods at least */
    assert_int_equal(td_settling_poincare(x, 10 + TD_SETTLING_HOLD_PERIODS + 1, 1, 1e-3), 10);
    assert_int_equal(td_settling_poincare(x, 10 + TD_SETTLING_HOLD_PERIODS, 1, 1e-3), -1);
    /* a period-2 orbit approached geometrically, lag 2: |x_k - x_{k-2}| = 3 0.5^k,
     * below 1e-3 from k = 12 (3 0.5^11 = 1.5e-3, 3 0.5^12 = 7.3e-4) */
    for (int i = 0; i < N; i++)
        x[i] = (i % 2 ? 1.2 : 1.0) + pow(0.5, i);
    assert_int_equal(td_settling_poincare(x, N, 2, 1e-3), 12);
    /* with lag 1 it never settles: the orbit alternates */
    assert_int_equal(td_settling_poincare(x, N, 1, 1e-3), -1);
    /* a late excursion at 40: the differences at 40 and 42 exceed, settled from 43 */
    x[40] += 0.01;
    assert_int_equal(td_settling_poincare(x, N, 2, 1e-3), 43);
    /* chaos (the logistic map at r = 4) does not settle */
    double u = 0.3;
    for (int i = 0; i < N; i++) {
        u = 4.0 * u * (1.0 - u);
        x[i] = u;
    }
    assert_int_equal(td_settling_poincare(x, N, 1, 1e-3), -1);
    /* the first point that can be tested is the lag itself */
    for (int i = 0; i < N; i++)
        x[i] = 2.0;
    assert_int_equal(td_settling_poincare(x, N, 3, 1e-3), 3);
}

/* ---- the linear oscillator in permanent contact, closed form ----
 *
 * x'' + 2 zeta x' + (x - 1) = F_m + F_a cos(W t) while x > 1. With
 * y = x - 1: y = y_p + y_h, y_p = F_m + A cos(W t - phi),
 * A = F_a / sqrt((1 - W^2)^2 + (2 zeta W)^2), tan phi = 2 zeta W / (1 - W^2),
 * y_h = exp(-zeta t) (C1 cos(w_d t) + C2 sin(w_d t)), w_d = sqrt(1 - zeta^2),
 * C1 = y0 - y_p(0), C2 = (v0 - y_p'(0) + zeta C1) / w_d. y_p has the
 * period T = 2 pi / W, so x(t) - x(t - T) = y_h(t) - y_h(t - T). */
typedef struct {
    double zeta, fm, fa, w, A, phi, wd, c1, c2;
} linear_osc;

static linear_osc linear_osc_make(double zeta, double fm, double fa, double w, double x0, double v0)
{
    linear_osc o = {zeta, fm, fa, w, 0, 0, 0, 0, 0};
    o.A = fa / hypot(1.0 - w * w, 2.0 * zeta * w);
    o.phi = atan2(2.0 * zeta * w, 1.0 - w * w);
    o.wd = sqrt(1.0 - zeta * zeta);
    double yp0 = fm + o.A * cos(-o.phi), vp0 = -o.A * w * sin(-o.phi);
    o.c1 = (x0 - 1.0) - yp0;
    o.c2 = (v0 - vp0 + zeta * o.c1) / o.wd;
    return o;
}

static double osc_yh(const linear_osc *o, double t)
{
    return exp(-o->zeta * t) * (o->c1 * cos(o->wd * t) + o->c2 * sin(o->wd * t));
}

static double osc_x(const linear_osc *o, double t)
{
    return 1.0 + o->fm + o->A * cos(o->w * t - o->phi) + osc_yh(o, t);
}

static double osc_v(const linear_osc *o, double t)
{
    double e = exp(-o->zeta * t), c = cos(o->wd * t), s = sin(o->wd * t);
    return -o->A * o->w * sin(o->w * t - o->phi) - o->zeta * e * (o->c1 * c + o->c2 * s) +
           e * o->wd * (-o->c1 * s + o->c2 * c);
}

/* The settling time of the closed form, the definition applied on a fine
 * grid (linear interpolation of the crossing), in mesh periods. */
static double osc_settling(const linear_osc *o, int periods, double tol)
{
    const double T = 2.0 * M_PI / o->w;
    const int fine = 8192;
    const long n = (long)periods * fine;
    for (long i = n - 1; i >= fine; i--) {
        double t = T * i / fine, e = osc_yh(o, t) - osc_yh(o, t - T);
        if (fabs(e) < tol)
            continue;
        double t1 = T * (i + 1) / fine, e1 = osc_yh(o, t1) - osc_yh(o, t1 - T);
        double target = copysign(tol, e);
        return (i + (e - target) / (e - e1)) / fine;
    }
    return 1.0;
}

/* The first maximum of the closed form after t = 0: the first sign change
 * of v from + to - on a fine grid, refined by bisection. */
static void osc_first_peak(const linear_osc *o, double *x, double *periods)
{
    const double T = 2.0 * M_PI / o->w, h = T / 8192;
    for (long k = 1;; k++) {
        const double t = k * h;
        if (!(osc_v(o, t) > 0.0 && osc_v(o, t + h) <= 0.0))
            continue;
        double lo = t, hi = t + h;
        for (int it = 0; it < 80; it++) {
            double mid = 0.5 * (lo + hi);
            if (osc_v(o, mid) > 0.0)
                lo = mid;
            else
                hi = mid;
        }
        *x = osc_x(o, 0.5 * (lo + hi));
        *periods = 0.5 * (lo + hi) / T;
        return;
    }
}

static td_record osc_run(const td_model *m, double x0, double v0, int periods, int spp)
{
    td_run_opts ro;
    td_run_opts_default(&ro, &m->params);
    ro.x0 = x0;
    ro.v0 = v0;
    ro.periods = periods;
    ro.samples_per_period = spp;
    td_record rec;
    td_error err;
    if (td_dynamics_run(&m->cycle, &m->scaling, &ro, &rec, NULL, &err) != TD_OK)
        fail_msg("%s", err.msg);
    return rec;
}

static void settling_and_overshoot_of_the_linear_oscillator(void **state)
{
    (void)state;
    const double zeta = 0.05, fm = 2.0, fa = 0.3, w = 0.5, x0 = 4.0, v0 = 0.0;
    td_params p;
    td_params_default(&p);
    p.osc_enabled = true;
    p.osc_zeta = zeta;
    p.osc_f_m = fm;
    p.osc_f_a = fa;
    p.osc_f_e = 0.0;
    p.osc_omega = w;
    td_model m;
    td_error err;
    if (td_model_build(&m, &p, NULL, NULL, &err) != TD_OK)
        fail_msg("%s", err.msg);
    const linear_osc o = linear_osc_make(zeta, fm, fa, w, x0, v0);
    const int periods = 40;
    const double ts = osc_settling(&o, periods, TD_SETTLING_TOL);
    double peak_x, peak_t;
    osc_first_peak(&o, &peak_x, &peak_t);
    printf("# closed form: settled at %.6f mesh periods, first peak x = %.6f at %.6f periods\n", ts, peak_x, peak_t);
    /* the case is what it should be: a transient of several periods, and the
     * start (x decreasing: a = F_m + F_a - (x0 - 1) < 0) is not the first peak */
    assert_true(ts > 5.0 && ts < 20.0);
    assert_true(peak_t > 0.1);
    const int spps[] = {16, 64};
    for (int q = 0; q < 2; q++) {
        td_record rec = osc_run(&m, x0, v0, periods, spps[q]);
        /* permanent contact: the equation is the linear one throughout */
        assert_int_equal(rec.stats.contact_events, 0);
        double worst = 0.0;
        for (int i = 0; i < rec.samples; i++)
            worst = fmax(worst, fabs(rec.x[i] - osc_x(&o, rec.t[i])));
        assert_true(worst < 1e-6);
        double got = td_settling_time(&rec, 1, TD_SETTLING_TOL), gx, gt;
        assert_true(td_first_peak(&rec, &gx, &gt));
        printf("# %d samples per period: settled at %.6f (closed form %+.2e), first peak %.6f (%+.2e) at %.6f "
               "(%+.2e)\n",
               spps[q], got, got - ts, gx, gx - peak_x, gt, gt - peak_t);
        assert_true(fabs(got - ts) < 1e-4);
        assert_true(fabs(gx - peak_x) < 1e-6);
        assert_true(fabs(gt - peak_t) < 1e-4);
        /* td_analyse reports the same, with the detected period as the lag */
        td_steady s;
        assert_int_equal(td_analyse(&rec, 10, &s, &err), TD_OK);
        assert_int_equal(s.period, 1);
        assert_int_equal(s.settling_lag, 1);
        assert_true(s.settling_periods == got);
        assert_true(s.first_peak_x == gx && s.first_peak_periods == gt);
        /* the Poincare variant sees the mesh-period instants only: the first
         * whole period k with every later |x_j - x_{j-1}| < tol */
        int k = (int)ceil(ts) + 1;
        while (k - 1 >= 1 && fabs(osc_x(&o, (k - 1) * 2.0 * M_PI / w) - osc_x(&o, (k - 2) * 2.0 * M_PI / w)) <
                                 TD_SETTLING_TOL)
            k--;
        assert_int_equal(s.settling_poincare, k);
        assert_true(s.settling_poincare <= ceil(ts));
        td_record_free(&rec);
    }
    /* a run that ends too soon after the tolerance is reached has not settled */
    int short_run = (int)ceil(ts) + TD_SETTLING_HOLD_PERIODS - 1;
    td_record rec = osc_run(&m, x0, v0, short_run, 64);
    assert_true(isnan(td_settling_time(&rec, 1, TD_SETTLING_TOL)));
    td_record_free(&rec);
    rec = osc_run(&m, x0, v0, short_run + 2, 64);
    assert_true(fabs(td_settling_time(&rec, 1, TD_SETTLING_TOL) - ts) < 1e-4);
    td_record_free(&rec);
    td_model_free(&m);
}

static void chaos_never_settles(void **state)
{
    (void)state;
    /* the Kahraman-Singh oscillator at Omega = 0.36 (chaotic, impacting) */
    td_params p;
    td_params_default(&p);
    p.osc_enabled = true;
    p.osc_zeta = 0.05;
    p.osc_f_m = 0.1;
    p.osc_f_a = 0.1;
    p.osc_f_e = 0.0;
    p.osc_omega = 0.36;
    td_model m;
    td_error err;
    if (td_model_build(&m, &p, NULL, NULL, &err) != TD_OK)
        fail_msg("%s", err.msg);
    td_record rec = osc_run(&m, 0.0, 0.0, 200, 32);
    td_steady s;
    assert_int_equal(td_analyse(&rec, 100, &s, &err), TD_OK);
    assert_int_equal(s.period, 0);
    assert_int_equal(s.settling_lag, 1);
    assert_true(isnan(s.settling_periods));
    assert_int_equal(s.settling_poincare, -1);
    /* from rest the first maximum still exists */
    assert_true(isfinite(s.first_peak_x) && s.first_peak_periods > 0.0);
    td_record_free(&rec);
    td_model_free(&m);
}

static void regime_from_a_record(void **state)
{
    (void)state;
    /* a hand-made record: 4 periods of 4 samples */
    td_record rec;
    memset(&rec, 0, sizeof rec);
    double t[17], x[17], vv[17], a[17], k[17], px[5], pv[5];
    int crossings[8] = {0};
    rec.samples = 17;
    rec.t = t;
    rec.x = x;
    rec.v = vv;
    rec.a = a;
    rec.k = k;
    rec.poincare = 5;
    rec.px = px;
    rec.pv = pv;
    rec.crossings = crossings;
    for (int i = 0; i < 17; i++) {
        t[i] = i;
        x[i] = 1.5 + 0.2 * sin(M_PI * i / 2.0);
        vv[i] = 0.0;
        a[i] = 0.0;
    }
    for (int i = 0; i < 5; i++) {
        px[i] = x[4 * i];
        pv[i] = 0.0;
    }
    td_steady s;
    td_error err;
    assert_int_equal(td_analyse(&rec, 2, &s, &err), TD_OK);
    assert_int_equal(s.regime, TD_REGIME_NO_IMPACT);
    assert_true(fabs(s.mean_x - 1.5) < 1e-12);
    assert_true(fabs(s.pp_x - 0.4) < 1e-12);
    assert_true(fabs(s.rms_x - 0.2 / sqrt(2.0)) < 1e-12);
    crossings[6] = 2; /* separations in the last period */
    assert_int_equal(td_analyse(&rec, 2, &s, &err), TD_OK);
    assert_int_equal(s.regime, TD_REGIME_SINGLE_SIDED);
    crossings[7] = 1; /* back-side contact */
    assert_int_equal(td_analyse(&rec, 2, &s, &err), TD_OK);
    assert_int_equal(s.regime, TD_REGIME_DOUBLE_SIDED);
}

/* ---- issue 13: numbers ---- */

/* x of order 1e300: (x - mean)^2 overflows, so the rms would be inf. A
 * statistic that is not finite is a failed analysis (before: TD_OK, rms inf). */
static void statistics_that_are_not_finite_are_an_error(void **state)
{
    (void)state;
    td_record rec;
    memset(&rec, 0, sizeof rec);
    double t[17], x[17], vv[17], a[17], k[17], px[5], pv[5];
    int crossings[8] = {0};
    rec.samples = 17;
    rec.t = t;
    rec.x = x;
    rec.v = vv;
    rec.a = a;
    rec.k = k;
    rec.poincare = 5;
    rec.px = px;
    rec.pv = pv;
    rec.crossings = crossings;
    for (int i = 0; i < 17; i++) {
        t[i] = i;
        x[i] = 1e300 * (3.0 + sin(M_PI * i / 2.0));
        vv[i] = a[i] = k[i] = 0.0;
    }
    for (int i = 0; i < 5; i++) {
        px[i] = x[4 * i];
        pv[i] = 0.0;
    }
    td_steady s;
    td_error err;
    assert_int_equal(td_analyse(&rec, 2, &s, &err), TD_ERR_SOLVER);
    assert_non_null(strstr(err.msg, "not finite"));
    for (int i = 0; i < 17; i++)
        x[i] *= 1e-300; /* the same motion at a scale that fits */
    for (int i = 0; i < 5; i++)
        px[i] = x[4 * i];
    assert_int_equal(td_analyse(&rec, 2, &s, &err), TD_OK);
    assert_true(fabs(s.rms_x - 1.0 / sqrt(2.0)) < 1e-12);
}

static td_steady run_at(const td_params *p0, int spp, double *sample_pp)
{
    td_params p = *p0;
    p.samples_per_period = spp;
    td_model m;
    td_run_result r;
    td_error err;
    assert_int_equal(td_model_build(&m, &p, NULL, NULL, &err), TD_OK);
    assert_int_equal(td_model_run(&m, &r, NULL, &err), TD_OK);
    td_steady s = r.steady;
    /* what the samples alone give */
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (int i = s.first_sample; i < r.rec.samples; i++) {
        lo = fmin(lo, r.rec.x[i]);
        hi = fmax(hi, r.rec.x[i]);
    }
    *sample_pp = hi - lo;
    td_run_result_free(&r);
    td_model_free(&m);
    return s;
}

/* max, min and p-p of x come from the integrator's dense output, not from the samples: the same at 16
 * and at 1024 samples per period (both integrators, the oscillator and the gear pair), never below what
 * the samples show, and the closed form in the linear limit. */
static void extremes_do_not_depend_on_the_sampling(void **state)
{
    (void)state;
    for (int q = 0; q < 4; q++) {
        td_params p;
        td_params_default(&p);
        p.periods = 120;
        p.steady_periods = 40;
        p.integrator = q % 2 ? TD_INTEGRATOR_ARKODE : TD_INTEGRATOR_DP45;
        if (q < 2) {
            p.osc_enabled = true; /* single-sided impacts, period 1 */
            p.osc_omega = 0.8;
        }
        double pp16, pp1024;
        td_steady a = run_at(&p, 16, &pp16), b = run_at(&p, 1024, &pp1024);
        printf("# %s %s: p-p %.12f (16 samples) %.12f (1024); the samples alone %.12f, %.12f\n",
               q < 2 ? "oscillator" : "gear pair", q % 2 ? "ARKODE" : "DP45", a.pp_x, b.pp_x, pp16, pp1024);
        /* DP45 takes the same steps whatever the sampling: the same extremes to rounding. ARKODE's own
         * step sequence moves with the output times (5768 and 5771 steps here, before this change too) and
         * its turning points are on its interpolant: 1e-9 apart at most when written */
        const double tol = q % 2 ? 3e-9 : 1e-12;
        assert_true(fabs(a.pp_x - b.pp_x) < tol);
        assert_true(fabs(a.max_x - b.max_x) < tol);
        assert_true(fabs(a.min_x - b.min_x) < tol);
        assert_true(a.pp_x >= pp1024 - 1e-12 && pp1024 >= pp16);
        assert_true(a.pp_x - pp16 > 1e-4); /* 16 samples miss the peaks by more */
        assert_true(a.pp_x - pp1024 < 1e-5); /* 1024 come close: O(1/n^2) */
    }
    /* the linear limit: x = 1 + F_m + X sin(w t - phi) in permanent contact, p-p = 2 X */
    const double zeta = 0.05, fm = 3.0, fe = 0.1, w = 0.9;
    td_cycle cy;
    td_error err;
    assert_int_equal(td_cycle_constant(&cy, 1.0, 2.0 * zeta, &err), TD_OK);
    td_scaling sc;
    memset(&sc, 0, sizeof sc);
    sc.f_m = fm;
    sc.f_e = fe;
    sc.omega_e = w;
    td_run_opts o;
    memset(&o, 0, sizeof o);
    o.rtol = 1e-11;
    o.atol = 1e-13;
    o.periods = 200;
    o.samples_per_period = 16;
    o.x0 = 1.0 + fm;
    td_record rec;
    assert_int_equal(td_dynamics_run(&cy, &sc, &o, &rec, NULL, &err), TD_OK);
    td_steady s;
    assert_int_equal(td_analyse(&rec, 20, &s, &err), TD_OK);
    double X = fe * w * w / hypot(1.0 - w * w, 2.0 * zeta * w);
    printf("# linear limit: p-p %.12f, closed form 2 X = %.12f\n", s.pp_x, 2.0 * X);
    assert_true(fabs(s.pp_x - 2.0 * X) < 1e-8);
    assert_true(fabs(s.max_x - (1.0 + fm + X)) < 1e-8);
    td_record_free(&rec);
    td_cycle_free(&cy);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(detects_constructed_periods),
        cmocka_unit_test(chaos_has_no_period),
        cmocka_unit_test(period_doubling_and_chaos_of_maps),
        cmocka_unit_test(poincare_settling_of_constructed_sequences),
        cmocka_unit_test(settling_and_overshoot_of_the_linear_oscillator),
        cmocka_unit_test(chaos_never_settles),
        cmocka_unit_test(regime_from_a_record),
        cmocka_unit_test(statistics_that_are_not_finite_are_an_error),
        cmocka_unit_test(extremes_do_not_depend_on_the_sampling),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
