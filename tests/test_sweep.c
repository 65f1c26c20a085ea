/* Nonlinear analysis against independent oracles: single-term harmonic
 * balance of the dead-zone oscillator (jumps and amplitudes of up and down
 * sweeps), Lyapunov exponents against the trace of the Jacobian (Liouville)
 * and the linear limit, spectra of constructed signals, the mesh force
 * against the momentum balance and the linear closed form, basins against
 * the linear steady state; the sweep machinery (continuation, threads,
 * derived parameters, input checks, cancellation) and `tribodyn sweep` end
 * to end. */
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

#include "minijson.h"
#include "spawn.h"
#include "td_lyapunov.h"
#include "td_preset.h"
#include "td_spectrum.h"
#include "td_map.h"
#include "td_sweep.h"

#define ASSERT_HAS(haystack, needle)                                                               \
    do {                                                                                           \
        if (!strstr((haystack), (needle)))                                                         \
            fail_msg("expected \"%s\" in: %s", (needle), (haystack));                              \
    } while (0)

/* The Kahraman-Singh oscillator with constant stiffness. */
static td_params oscillator(double zeta, double f_m, double f_a, double omega)
{
    td_params p;
    td_params_default(&p);
    p.osc_enabled = true;
    p.osc_zeta = zeta;
    p.osc_f_m = f_m;
    p.osc_f_a = f_a;
    p.osc_f_e = 0.0;
    p.osc_omega = omega;
    return p;
}

static td_model build(const td_params *p)
{
    td_model m;
    td_error err;
    if (td_model_build(&m, p, NULL, NULL, &err) != TD_OK)
        fail_msg("%s", err.msg);
    return m;
}

/* ---- the harmonic-balance oracle ----
 *
 * x'' + 2 zeta x' + f(x) = F_m + F_a cos(W t), f the dead zone of Eq. (8)
 * (half clearance 1). With x = x_m + X cos(W t - phi), the mean and the
 * first harmonic of f (the describing functions of Gelb & Vander Velde,
 * "Multiple-input describing functions", 1968; used for the impact pair
 * with a mean load by Comparin & Singh, J. Sound Vib. 134 (1989) 259-290,
 * and for the gear pair by Kahraman & Singh, J. Sound Vib. 142 (1990)
 * 49-75) give
 *     N_m(x_m, X) = F_m,   [(N_a - W^2)^2 + (2 zeta W)^2] X^2 = F_a^2,
 * where, for one ramp max(y - c, 0) of y = x_m + X cos(theta) with
 * u = (c - x_m)/X and alpha = acos(u) (contact for |theta| < alpha),
 *     mean = X (sin alpha - u alpha) / pi,  first harmonic / X = (alpha - u sin alpha) / pi,
 * (0 and 0 for u >= 1; -u X and 1 for u <= -1), and f(x) = max(x - 1, 0)
 * - max(-x - 1, 0) adds the back flank with u' = (1 + x_m)/X. */
static void ramp(double u, double *mean, double *harm)
{
    if (u >= 1.0) {
        *mean = *harm = 0.0;
    } else if (u <= -1.0) {
        *mean = -u;
        *harm = 1.0;
    } else {
        double a = acos(u), s = sqrt(1.0 - u * u);
        *mean = (s - u * a) / M_PI;
        *harm = (a - u * s) / M_PI;
    }
}

static void dead_zone(double xm, double X, double *n_m, double *n_a)
{
    double m1, a1, m2, a2;
    ramp((1.0 - xm) / X, &m1, &a1);
    ramp((1.0 + xm) / X, &m2, &a2);
    *n_m = X * (m1 - m2);
    *n_a = a1 + a2;
}

/* The mean x_m with N_m(x_m, X) = F_m (N_m does not decrease with x_m). */
static double hb_mean(double X, double fm)
{
    double lo = -2.0 - X - fabs(fm), hi = 2.0 + X + fabs(fm);
    for (int it = 0; it < 64; it++) {
        double mid = 0.5 * (lo + hi), nm, na;
        dead_zone(mid, X, &nm, &na);
        if (nm < fm)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

static double hb_residual(double X, double w, double zeta, double fm, double fa)
{
    double nm, na;
    dead_zone(hb_mean(X, fm), X, &nm, &na);
    return (pow(na - w * w, 2) + pow(2.0 * zeta * w, 2)) * X * X - fa * fa;
}

/* All amplitudes X in [1e-4, 10] that balance at frequency w, ascending. */
static int hb_roots(double w, double zeta, double fm, double fa, double *roots, int max)
{
    const int n = 300;
    int found = 0;
    double x0 = 1e-4, g0 = hb_residual(x0, w, zeta, fm, fa);
    for (int i = 1; i <= n && found < max; i++) {
        double x1 = 1e-4 * pow(1e5, (double)i / n), g1 = hb_residual(x1, w, zeta, fm, fa);
        if ((g0 < 0.0) != (g1 < 0.0)) {
            double a = x0, b = x1, ga = g0;
            for (int it = 0; it < 60; it++) {
                double mid = 0.5 * (a + b), gm = hb_residual(mid, w, zeta, fm, fa);
                if ((gm < 0.0) == (ga < 0.0)) {
                    a = mid;
                    ga = gm;
                } else {
                    b = mid;
                }
            }
            roots[found++] = 0.5 * (a + b);
        }
        x0 = x1;
        g0 = g1;
    }
    return found;
}

static void harmonic_balance_jumps_and_amplitudes(void **state)
{
    (void)state;
    const double zeta = 0.05, fm = 0.1, fa = 0.015;
    /* the multi-valued band of the harmonic balance */
    double band_lo = HUGE_VAL, band_hi = -HUGE_VAL, roots[8];
    const double dw = 0.001;
    for (int i = 0; i <= 300; i++) {
        double w = 0.80 + i * dw;
        if (hb_roots(w, zeta, fm, fa, roots, 8) >= 3) {
            band_lo = fmin(band_lo, w);
            band_hi = fmax(band_hi, w);
        }
    }
    /* the edges to 1e-9 by bisection between three balances and one */
    for (int e = 0; e < 2; e++) {
        double in = e ? band_hi : band_lo, out = e ? band_hi + dw : band_lo - dw;
        for (int it = 0; it < 30; it++) {
            double mid = 0.5 * (in + out);
            if (hb_roots(mid, zeta, fm, fa, roots, 8) >= 3)
                in = mid;
            else
                out = mid;
        }
        if (e)
            band_hi = in;
        else
            band_lo = in;
    }
    printf("# harmonic balance: three amplitudes for W in [%.6f, %.6f]\n", band_lo, band_hi);
    assert_true(band_lo < band_hi);
    /* below the clearance threshold the balance is the linear forced response */
    assert_int_equal(hb_roots(0.85, zeta, fm, fa, roots, 8), 1);
    assert_true(fabs(roots[0] - fa / hypot(1.0 - 0.85 * 0.85, 2.0 * zeta * 0.85)) < 1e-8);

    td_params p = oscillator(zeta, fm, fa, 1.0);
    td_sweep_opts o;
    td_sweep_opts_default(&o);
    o.transient_periods = 200;
    o.sampled_periods = 40;
    o.samples_per_period = 32;
    td_sweep_result r;
    td_error err;
    if (td_sweep_run(&p, "oscillator.omega", 0.80, 1.10, 31, &o, NULL, &r, NULL, &err) != TD_OK)
        fail_msg("%s", err.msg);
    assert_true(r.has_up && r.has_down);
    /* one jump each way: a relative change of the first harmonic above 30 % */
    int jump[2] = {-1, -1}, jumps[2] = {0, 0};
    for (int d = 0; d < 2; d++) {
        const td_sweep_branch *b = d ? &r.down : &r.up;
        for (int i = 0; i + 1 < r.n; i++) {
            double a0 = b->amplitude[i], a1 = b->amplitude[i + 1];
            if (fabs(a1 - a0) > 0.3 * fmax(a0, a1)) {
                jumps[d]++;
                jump[d] = i;
            }
        }
    }
    assert_int_equal(jumps[0], 1);
    assert_int_equal(jumps[1], 1);
    /* the frequency of a jump: the last value on the branch the sweep leaves
     * (up: the lower branch at jump[0]; down: the upper branch at jump[1] + 1) */
    double w_up = r.values[jump[0]], w_down = r.values[jump[1] + 1];
    printf("# jumps: up at W = %.3f (to %.3f), down at W = %.3f (to %.3f)\n", w_up, r.values[jump[0] + 1], w_down,
           r.values[jump[1]]);
    assert_true(r.up.amplitude[jump[0] + 1] > r.up.amplitude[jump[0]]);     /* softening: up jumps up */
    assert_true(r.down.amplitude[jump[1]] < r.down.amplitude[jump[1] + 1]); /* down jumps down */
    assert_true(w_up >= band_lo && w_up <= band_hi);
    assert_true(w_down >= band_lo && w_down <= band_hi);
    assert_true(w_down < w_up);
    /* amplitudes off the jumps, each on the balance of the branch it
     * follows: the up sweep on the lowest (linear) one until its jump and on
     * the highest after it, the down sweep the other way round (the middle
     * balance is the unstable branch) */
    double worst = 0.0;
    int compared = 0;
    for (int d = 0; d < 2; d++) {
        const td_sweep_branch *b = d ? &r.down : &r.up;
        for (int i = 0; i < r.n; i++) {
            if (i == jump[d] || i == jump[d] + 1)
                continue;
            int nr = hb_roots(r.values[i], zeta, fm, fa, roots, 8);
            assert_true(nr == 1 || nr == 3);
            bool upper = i > jump[d];
            double hb = upper ? roots[nr - 1] : roots[0];
            double rel = fabs(b->amplitude[i] / hb - 1.0);
            if (rel > worst)
                worst = rel;
            compared++;
            if (rel > 0.03)
                fail_msg("%s sweep at W = %.3f: first harmonic %.6f, harmonic balance %.6f (%.2f %%)",
                         d ? "down" : "up", r.values[i], b->amplitude[i], hb, 100.0 * rel);
            /* impacts where the balance says the amplitude exceeds x_m - 1 */
            bool hb_impact = hb > hb_mean(hb, fm) - 1.0 + 1e-9;
            if (fabs(hb - (hb_mean(hb, fm) - 1.0)) > 1e-3)
                assert_int_equal(b->regime[i] != TD_REGIME_NO_IMPACT, hb_impact);
        }
    }
    printf("# %d amplitudes off the jumps: worst difference from the harmonic balance %.2f %%\n", compared,
           100.0 * worst);
    /* the simulated hysteresis lies inside the band */
    double lo, hi;
    assert_true(td_sweep_hysteresis(&r, 0.05, &lo, &hi));
    assert_true(lo >= band_lo && hi <= band_hi);
    td_sweep_free(&r);
}

/* ---- Lyapunov exponents ---- */

static td_lyapunov_result lyapunov_of(const td_model *m, int exponents, int transient, int periods)
{
    td_error err;
    td_run_opts ro;
    td_run_opts_default(&ro, &m->params);
    ro.integrator = TD_INTEGRATOR_DP45;
    ro.periods = transient;
    ro.samples_per_period = 0;
    td_record rec;
    if (td_dynamics_run(&m->cycle, &m->scaling, &ro, &rec, NULL, &err) != TD_OK)
        fail_msg("%s", err.msg);
    td_lyapunov_opts lo;
    td_lyapunov_opts_default(&lo, &m->params);
    lo.x0 = rec.x_end;
    lo.v0 = rec.v_end;
    lo.t0 = rec.t_end;
    lo.periods = periods;
    lo.exponents = exponents;
    td_record_free(&rec);
    td_lyapunov_result r;
    if (td_lyapunov(&m->cycle, &m->scaling, &lo, &r, NULL, &err) != TD_OK)
        fail_msg("%s", err.msg);
    return r;
}

static void lyapunov_sum_is_the_mean_trace(void **state)
{
    (void)state;
    /* d/dt ln det(Phi) = trace J = -c: the two exponents add up to -mean(c)
     * on any orbit, here an impacting chaotic one (Kahraman-Singh values)... */
    td_params p = oscillator(0.05, 0.1, 0.1, 0.36);
    td_model m = build(&p);
    td_lyapunov_result r = lyapunov_of(&m, 2, 200, 300);
    printf("# oscillator W = 0.36: lambda = %.5f, %.5f, sum %.6f (-2 zeta = -0.1)\n", r.lambda[0], r.lambda[1],
           r.sum);
    assert_true(fabs(r.sum + 2.0 * 0.05) < 1e-3);
    assert_true(r.lambda[0] > 0.005); /* chaotic: sensitive to initial conditions */
    assert_true(r.lambda[0] >= r.lambda[1]);
    td_lyapunov_result_free(&r);
    td_model_free(&m);
    /* ... and the gear pair of Table 1 in rattle, c(tau) varying over the cycle */
    td_params_default(&p);
    p.torque_pinion_nm = 25.0;
    m = build(&p);
    r = lyapunov_of(&m, 2, 100, 100);
    printf("# Table 1 rattle: lambda = %.5f, %.5f, sum %.6f, -mean(c) = %.6f\n", r.lambda[0], r.lambda[1], r.sum,
           -m.cycle.c_mean);
    assert_true(fabs(r.sum + m.cycle.c_mean) < 1e-3);
    assert_true(fabs(r.mean_damping - m.cycle.c_mean) < 1e-15);
    td_lyapunov_result_free(&r);
    td_model_free(&m);
}

static void lyapunov_in_permanent_contact_is_minus_zeta(void **state)
{
    (void)state;
    /* F_m = 1 holds the teeth together (|X| = 0.28 < x_m - 1 = 1): the linear
     * oscillator x'' + 2 zeta x' + x, eigenvalues -zeta +- i sqrt(1 - zeta^2) */
    const double zeta = 0.05;
    td_params p = oscillator(zeta, 1.0, 0.1, 0.8);
    td_model m = build(&p);
    td_lyapunov_result r = lyapunov_of(&m, 2, 50, 200);
    printf("# permanent contact: lambda = %.6f, %.6f (-zeta = %.3f)\n", r.lambda[0], r.lambda[1], -zeta);
    assert_true(fabs(r.lambda[0] + zeta) < 1e-3);
    assert_true(fabs(r.lambda[1] + zeta) < 1e-3);
    td_lyapunov_result_free(&r);
    /* the largest alone (Benettin, one tangent) gives the same */
    r = lyapunov_of(&m, 1, 50, 200);
    assert_true(fabs(r.lambda[0] + zeta) < 1e-3);
    assert_true(isnan(r.sum));
    td_lyapunov_result_free(&r);
    td_model_free(&m);
    /* the Table 1 gear pair, period-1 in permanent contact: a Floquet pair of
     * complex multipliers of equal modulus, each exp(-mean(c) T / 2) */
    td_params_default(&p);
    m = build(&p);
    r = lyapunov_of(&m, 2, 100, 100);
    printf("# Table 1: lambda = %.6f, %.6f, -mean(c)/2 = %.6f\n", r.lambda[0], r.lambda[1], -0.5 * m.cycle.c_mean);
    assert_true(fabs(r.lambda[0] + 0.5 * m.cycle.c_mean) < 1e-3);
    td_lyapunov_result_free(&r);
    td_model_free(&m);
}

/* ---- spectra ---- */

static void spectrum_of_constructed_signals(void **state)
{
    (void)state;
    const int spp = 64, periods = 8, n = spp * periods;
    double *x = malloc(sizeof *x * n);
    /* mean 1.2, 0.3 at order 3 (phase 0.7), 0.05 at the subharmonic 1/2 (phase -1.1) */
    for (int i = 0; i < n; i++) {
        double s = (double)i / spp; /* time in mesh periods */
        x[i] = 1.2 + 0.3 * cos(2.0 * M_PI * 3.0 * s + 0.7) + 0.05 * cos(2.0 * M_PI * 0.5 * s - 1.1);
    }
    td_spectrum sp;
    td_error err;
    assert_int_equal(td_spectrum_compute(x, spp, periods, &sp, &err), TD_OK);
    assert_int_equal(sp.bins, n / 2 + 1);
    assert_true(fabs(sp.order[24] - 3.0) < 1e-15);
    assert_true(fabs(sp.mean - 1.2) < 1e-12);
    assert_true(fabs(td_spectrum_at(&sp, 0.0) - 1.2) < 1e-12);
    assert_true(fabs(td_spectrum_at(&sp, 3.0) - 0.3) < 1e-12);
    assert_true(fabs(sp.phase[24] - 0.7) < 1e-12);
    assert_true(fabs(td_spectrum_at(&sp, 0.5) - 0.05) < 1e-12);
    assert_true(fabs(sp.phase[4] + 1.1) < 1e-12);
    for (int i = 1; i < sp.bins; i++)
        if (i != 24 && i != 4)
            assert_true(sp.amplitude[i] < 1e-12);
    /* the direct sum gives the same bins */
    double a, ph;
    td_harmonic(x, spp, periods, 3.0, &a, &ph);
    assert_true(fabs(a - 0.3) < 1e-12 && fabs(ph - 0.7) < 1e-12);
    td_harmonic(x, spp, periods, 0.5, &a, &ph);
    assert_true(fabs(a - 0.05) < 1e-12);
    /* the Nyquist bin of an even n is not doubled */
    for (int i = 0; i < n; i++)
        x[i] = 0.25 * (i % 2 ? -1.0 : 1.0);
    td_spectrum_free(&sp);
    assert_int_equal(td_spectrum_compute(x, spp, periods, &sp, &err), TD_OK);
    assert_true(fabs(sp.amplitude[n / 2] - 0.25) < 1e-12);
    td_spectrum_free(&sp);
    free(x);
    assert_int_equal(td_spectrum_compute(NULL, 1, 4, &sp, &err), TD_ERR_INVALID);
}

/* What the spectrum figure and the explorer's S view draw: the bins of
 * orders 1/P .. 8, and the other spectrum's lines where they stand out
 * (0.5 % of the largest drawn amplitude of either). */
static void what_a_spectrum_plot_shows(void **state)
{
    (void)state;
    const int spp = 64, periods = 8, n = spp * periods;
    double *x = malloc(sizeof *x * n), *y = malloc(sizeof *y * n);
    for (int i = 0; i < n; i++) {
        double t = (double)i / spp;
        x[i] = cos(2.0 * M_PI * t);
        /* below the threshold at order 2, above it at 3; order 9 is not
         * drawn and must not set the threshold */
        y[i] = 0.004 * cos(4.0 * M_PI * t) + 0.006 * cos(6.0 * M_PI * t) + 5.0 * cos(18.0 * M_PI * t);
    }
    td_spectrum a, b;
    td_error err;
    assert_int_equal(td_spectrum_compute(x, spp, periods, &a, &err), TD_OK);
    assert_int_equal(td_spectrum_compute(y, spp, periods, &b, &err), TD_OK);
    assert_int_equal(td_spectrum_shown(&a), 8 * periods); /* orders 1/8, 2/8, ..., 8 */
    double px[64], pv[64];
    assert_int_equal(td_spectrum_overlay_points(&a, &b, px, pv), 1);
    assert_true(fabs(px[0] - 3.0) < 1e-15 && fabs(pv[0] - 0.006) < 1e-12);
    /* a spectrum shorter than order 8 is drawn whole */
    td_spectrum_free(&a);
    assert_int_equal(td_spectrum_compute(x, 8, periods, &a, &err), TD_OK);
    assert_int_equal(td_spectrum_shown(&a), a.bins - 1);
    td_spectrum_free(&a);
    td_spectrum_free(&b);
    free(x);
    free(y);
}

/* The steady forced response of the linear limit: x = 1 + F_m + X sin(W t - phi). */
static void spectrum_and_mesh_force_of_the_linear_limit(void **state)
{
    (void)state;
    const double zeta = 0.05, fm = 3.0, fe = 0.1, w = 0.7;
    td_cycle cy;
    td_error err;
    assert_int_equal(td_cycle_constant(&cy, 1.0, 2.0 * zeta, &err), TD_OK);
    td_scaling sc;
    memset(&sc, 0, sizeof sc);
    sc.f_m = fm;
    sc.f_e = fe;
    sc.omega_e = w;
    sc.backlash_m = 1.0;
    sc.k_ref_n_per_m = 1.0;
    td_run_opts o;
    memset(&o, 0, sizeof o);
    o.rtol = 1e-10;
    o.atol = 1e-12;
    o.periods = 60;
    o.samples_per_period = 256;
    o.x0 = 1.0 + fm;
    o.integrator = TD_INTEGRATOR_DP45;
    td_record rec;
    assert_int_equal(td_dynamics_run(&cy, &sc, &o, &rec, NULL, &err), TD_OK);
    double X = fe * w * w / hypot(1.0 - w * w, 2.0 * zeta * w);
    td_spectrum sp;
    assert_int_equal(td_spectrum_of_record(&rec, 20, &sp, &err), TD_OK);
    printf("# linear limit: order-1 amplitude %.9f, closed form %.9f; mean %.9f\n", td_spectrum_at(&sp, 1.0), X,
           sp.mean);
    assert_true(fabs(td_spectrum_at(&sp, 1.0) - X) < 1e-7);
    assert_true(fabs(sp.mean - (1.0 + fm)) < 1e-7);
    assert_true(td_spectrum_at(&sp, 2.0) < 1e-8);
    td_spectrum_free(&sp);
    /* mesh force W = (x - 1) + 2 zeta x' = F_m + X [sin + 2 zeta w cos]: the
     * dynamic factor is 1 + X sqrt(1 + (2 zeta w)^2) / F_m, never separated */
    td_mesh_force mf;
    assert_int_equal(td_mesh_force_compute(&cy, &sc, &rec, 20, true, &mf, &err), TD_OK);
    double df = 1.0 + X * hypot(1.0, 2.0 * zeta * w) / fm;
    printf("# linear limit: dynamic factor %.8f, closed form %.8f\n", mf.dynamic_factor, df);
    /* the samples miss the peak by at most half a spacing, pi/256 in phase:
     * 1 - cos(pi/256) of the oscillating part, 2.4e-6 here */
    assert_true(fabs(mf.dynamic_factor - df) < 3e-6);
    assert_true(fabs(mf.mean_force - fm) < 1e-7);
    assert_int_equal(mf.samples, 20 * 256);
    assert_true(mf.separation_fraction == 0.0 && mf.back_contact_fraction == 0.0);
    td_mesh_force_free(&mf);
    td_record_free(&rec);
    td_cycle_free(&cy);
}

static void mesh_force_balance_and_contact_fractions(void **state)
{
    (void)state;
    /* rattle of Table 1 (double-sided impacts, period-1) */
    td_params p;
    td_params_default(&p);
    p.torque_pinion_nm = 25.0;
    td_model m = build(&p);
    td_run_opts o;
    td_run_opts_default(&o, &p);
    o.integrator = TD_INTEGRATOR_DP45;
    o.periods = 120;
    o.samples_per_period = 4096;
    td_record rec;
    td_error err;
    assert_int_equal(td_dynamics_run(&m.cycle, &m.scaling, &o, &rec, NULL, &err), TD_OK);
    td_mesh_force mf;
    assert_int_equal(td_mesh_force_compute(&m.cycle, &m.scaling, &rec, 10, false, &mf, &err), TD_OK);
    /* over whole periods of a periodic orbit x' returns: mean(k f + c x') = F_m */
    printf("# rattle: mean mesh force / F_m = %.6f, dynamic factor %.3f, separated %.4f, back contact %.4f\n",
           mf.mean_force / mf.static_force, mf.dynamic_factor, mf.separation_fraction, mf.back_contact_fraction);
    assert_true(fabs(mf.mean_force / mf.static_force - 1.0) < 1e-3);
    assert_true(fabs(mf.newtons_per_unit - m.scaling.backlash_m * m.scaling.k_ref_n_per_m) < 1e-6);
    /* the fractions from the located events against counting fine samples */
    int first = rec.samples - 1 - 10 * 4096, sep = 0, back = 0;
    for (int i = first; i < rec.samples - 1; i++) {
        sep += fabs(rec.x[i]) < 1.0;
        back += rec.x[i] < -1.0;
    }
    double fs = (double)sep / (10 * 4096), fb = (double)back / (10 * 4096);
    printf("# sampled fractions: separated %.4f, back contact %.4f\n", fs, fb);
    assert_true(fabs(mf.separation_fraction - fs) < 1e-3);
    assert_true(fabs(mf.back_contact_fraction - fb) < 1e-3);
    assert_true(mf.back_contact_fraction > 0.0 && mf.separation_fraction > 0.0);
    td_record_free(&rec);
    td_model_free(&m);
}

/* ---- basins ---- */

static void basin_finds_the_coexisting_attractors(void **state)
{
    (void)state;
    /* inside the harmonic-balance band two period-1 motions coexist: the
     * linear one, whose Poincare point is known exactly, and an impacting one */
    const double zeta = 0.05, fm = 0.1, fa = 0.015, w = 0.92;
    td_params p = oscillator(zeta, fm, fa, w);
    p.integrator = TD_INTEGRATOR_DP45;
    td_model m = build(&p);
    td_basin_opts o;
    td_basin_opts_default(&o);
    o.nx = 7;
    o.nv = 7;
    o.x_min = 0.6;
    o.x_max = 1.6;
    o.v_min = -0.3;
    o.v_max = 0.3;
    o.transient_periods = 120;
    o.sampled_periods = 10;
    td_basin b1, b2;
    td_error err;
    o.threads = 1;
    if (td_basin_run(&m, &o, &b1, NULL, &err) != TD_OK)
        fail_msg("%s", err.msg);
    o.threads = 2;
    if (td_basin_run(&m, &o, &b2, NULL, &err) != TD_OK)
        fail_msg("%s", err.msg);
    assert_int_equal(b1.attractors, 2);
    assert_int_equal(b2.attractors, 2);
    for (int c = 0; c < 49; c++)
        assert_int_equal(b1.id[c], b2.id[c]); /* not dependent on the threads */
    /* x = 1 + F_m + X cos(W t - phi) at t = k T: (1 + F_m + X cos phi, X W sin phi) */
    double X = fa / hypot(1.0 - w * w, 2.0 * zeta * w), phi = atan2(2.0 * zeta * w, 1.0 - w * w);
    double xl = 1.0 + fm + X * cos(phi), vl = X * w * sin(phi);
    int lin = -1;
    for (int a = 0; a < 2; a++) {
        const td_attractor *t = &b1.attractor[a];
        assert_int_equal(t->period, 1);
        printf("# attractor %d: (%.7f, %.7f), %d cells\n", a, t->px[0], t->pv[0], t->cells);
        if (hypot(t->px[0] - xl, t->pv[0] - vl) < 1e-6)
            lin = a;
        assert_true(t->cells > 0);
    }
    printf("# linear steady state at the section: (%.7f, %.7f)\n", xl, vl);
    assert_true(lin >= 0);
    assert_true(b1.attractor[0].cells + b1.attractor[1].cells == 49);
    td_basin_free(&b1);
    td_basin_free(&b2);
    o.nx = 1;
    assert_int_equal(td_basin_run(&m, &o, &b1, NULL, &err), TD_ERR_INVALID);
    td_model_free(&m);
}

/* ---- the sweep machinery ---- */

static void continuation_threads_and_directions(void **state)
{
    (void)state;
    td_params p = oscillator(0.05, 0.1, 0.1, 1.0);
    td_sweep_opts o;
    td_sweep_opts_default(&o);
    o.transient_periods = 30;
    o.sampled_periods = 8;
    o.samples_per_period = 16;
    o.threads = 1;
    td_sweep_result a, b;
    td_error err;
    assert_int_equal(td_sweep_run(&p, "oscillator.omega", 0.4, 0.6, 6, &o, NULL, &a, NULL, &err), TD_OK);
    o.threads = 2;
    assert_int_equal(td_sweep_run(&p, "oscillator.omega", 0.4, 0.6, 6, &o, NULL, &b, NULL, &err), TD_OK);
    /* identical, bit for bit, whatever the threads */
    assert_memory_equal(a.up.poincare_x, b.up.poincare_x, sizeof(double) * 6 * 8);
    assert_memory_equal(a.down.poincare_x, b.down.poincare_x, sizeof(double) * 6 * 8);
    assert_memory_equal(a.up.rms_x, b.up.rms_x, sizeof(double) * 6);
    /* continuation: each value starts where the previous one (in its
     * direction) ended, its last Poincare point */
    assert_true(a.up.x_start[0] == 0.0 && a.up.v_start[0] == 0.0);
    assert_true(a.down.x_start[5] == 0.0 && a.down.v_start[5] == 0.0);
    for (int i = 1; i < 6; i++) {
        assert_true(a.up.x_start[i] == a.up.poincare_x[(i - 1) * 8 + 7]);
        assert_true(a.up.v_start[i] == a.up.poincare_v[(i - 1) * 8 + 7]);
        assert_true(a.down.x_start[i - 1] == a.down.poincare_x[i * 8 + 7]);
    }
    for (int i = 0; i < 6; i++) {
        assert_true(fabs(a.values[i] - (0.4 + 0.04 * i)) < 1e-12);
        assert_true(a.omega_e[i] == a.values[i]);
        assert_true(isnan(a.up.lyapunov[i]));
        /* the first harmonic is the spectrum's order-1 bin of the same window */
        assert_true(a.up.amplitude[i] > 0.0);
    }
    td_sweep_free(&a);
    td_sweep_free(&b);
    /* without continuation every value starts from rest and both directions agree */
    o.continuation = false;
    o.lyapunov = true;
    assert_int_equal(td_sweep_run(&p, "oscillator.omega", 0.4, 0.6, 3, &o, NULL, &a, NULL, &err), TD_OK);
    for (int i = 0; i < 3; i++) {
        assert_true(a.up.x_start[i] == 0.0 && a.up.v_start[i] == 0.0);
        assert_true(a.up.rms_x[i] == a.down.rms_x[i]);
        assert_true(isfinite(a.up.lyapunov[i]));
    }
    td_sweep_free(&a);
    /* one direction only */
    o.direction = TD_SWEEP_DOWN;
    o.continuation = true;
    o.lyapunov = false;
    assert_int_equal(td_sweep_run(&p, "oscillator.omega", 0.4, 0.6, 3, &o, NULL, &a, NULL, &err), TD_OK);
    assert_false(a.has_up);
    assert_true(a.has_down);
    assert_null(a.up.period);
    assert_true(a.down.x_start[2] == 0.0);
    td_sweep_free(&a);
}

/* ---- the comparison with the conventional model ---- */

static void assert_branches_equal(const td_sweep_branch *a, const td_sweep_branch *b, int n, int points)
{
    assert_memory_equal(a->period, b->period, sizeof(int) * n);
    assert_memory_equal(a->regime, b->regime, sizeof(td_regime) * n);
    assert_memory_equal(a->settling, b->settling, sizeof(int) * n);
    assert_memory_equal(a->steps, b->steps, sizeof(long) * n);
    const double *fa[] = {a->mean_x, a->rms_x, a->pp_x, a->min_x, a->max_x, a->amplitude, a->dynamic_factor,
                          a->x_start, a->v_start};
    const double *fb[] = {b->mean_x, b->rms_x, b->pp_x, b->min_x, b->max_x, b->amplitude, b->dynamic_factor,
                          b->x_start, b->v_start};
    for (size_t k = 0; k < sizeof fa / sizeof fa[0]; k++)
        assert_memory_equal(fa[k], fb[k], sizeof(double) * n);
    assert_memory_equal(a->poincare_x, b->poincare_x, sizeof(double) * n * points);
    assert_memory_equal(a->poincare_v, b->poincare_v, sizeof(double) * n * points);
}

/* The differences, computed here from the two branches' arrays. */
static void assert_deltas_of(const td_sweep_branch *m, const td_sweep_branch *c, const td_sweep_delta *d, int n)
{
    for (int i = 0; i < n; i++) {
        double pp = 100.0 * (m->pp_x[i] - c->pp_x[i]) / c->pp_x[i];
        assert_true(fabs(d->pp_x_percent[i] - pp) < 1e-9 * (1.0 + fabs(pp)));
        assert_true(d->mean_x[i] == m->mean_x[i] - c->mean_x[i]);
        if (m->settling[i] >= 0 && c->settling[i] >= 0)
            assert_true(d->settling_periods[i] == m->settling[i] - c->settling[i]);
        else
            assert_true(isnan(d->settling_periods[i]));
        bool changed = m->period[i] != c->period[i] || m->regime[i] != c->regime[i];
        assert_true(d->regime_changed[i] == changed);
    }
}

static void compare_without_film_terms_is_zero(void **state)
{
    (void)state;
    /* Table 1 with every film switch off is the conventional model: the
     * comparison is with itself, bit for bit, so every difference is 0 */
    td_params p;
    td_params_default(&p);
    td_sweep_opts o;
    td_sweep_opts_default(&o);
    o.transient_periods = 40;
    o.sampled_periods = 12;
    o.samples_per_period = 16;
    o.compare = TD_SWEEP_COMPARE_CONVENTIONAL;
    td_sweep_result r;
    td_error err;
    for (int cont = 0; cont < 2; cont++) {
        o.continuation = cont == 1;
        assert_int_equal(td_sweep_run(&p, "omega_e", 0.9, 1.1, 3, &o, NULL, &r, NULL, &err), TD_OK);
        assert_true(r.has_compare);
        assert_string_equal(r.model, "conventional");
        assert_string_equal(r.compare_model, "conventional");
        for (int d = 0; d < 2; d++) {
            const td_sweep_branch *m = d ? &r.down : &r.up, *c = d ? &r.compare_down : &r.compare_up;
            const td_sweep_delta *dl = d ? &r.delta_down : &r.delta_up;
            assert_branches_equal(m, c, r.n, r.points);
            for (int i = 0; i < r.n; i++) {
                assert_true(dl->pp_x_percent[i] == 0.0);
                assert_true(dl->mean_x[i] == 0.0);
                assert_false(dl->regime_changed[i]);
                /* a settled value: the difference is 0, not undefined */
                if (m->settling[i] >= 0)
                    assert_true(dl->settling_periods[i] == 0.0);
            }
        }
        td_sweep_free(&r);
    }
    /* the oscillator has no film terms either (its switches are ignored) */
    p = oscillator(0.05, 0.1, 0.1, 1.0);
    p.film_stiffness = p.normal_damping = p.tangential_damping = true;
    o.continuation = true;
    assert_int_equal(td_sweep_run(&p, "oscillator.omega", 0.4, 0.6, 4, &o, NULL, &r, NULL, &err), TD_OK);
    assert_branches_equal(&r.up, &r.compare_up, r.n, r.points);
    assert_branches_equal(&r.down, &r.compare_down, r.n, r.points);
    for (int i = 0; i < r.n; i++)
        assert_true(r.delta_up.pp_x_percent[i] == 0.0 && !r.delta_down.regime_changed[i]);
    td_sweep_free(&r);
    /* no comparison: nothing of it */
    o.compare = TD_SWEEP_COMPARE_NONE;
    assert_int_equal(td_sweep_run(&p, "oscillator.omega", 0.4, 0.6, 2, &o, NULL, &r, NULL, &err), TD_OK);
    assert_false(r.has_compare);
    assert_null(r.compare_up.period);
    assert_null(r.delta_up.pp_x_percent);
    td_sweep_free(&r);
    td_sweep_compare c;
    assert_int_equal(td_sweep_compare_parse("conventional", &c, &err), TD_OK);
    assert_int_equal(c, TD_SWEEP_COMPARE_CONVENTIONAL);
    assert_int_equal(td_sweep_compare_parse("enhanced", &c, &err), TD_ERR_INVALID);
    ASSERT_HAS(err.msg, "conventional only");
}

static void compare_is_the_conventional_sweep(void **state)
{
    (void)state;
    /* the enhanced model (a light film table: 241 EHL nodes) at 3 speeds
     * around the resonance, compared; then the conventional model alone */
    td_params p;
    td_params_default(&p);
    p.ehl_nodes = 241;
    td_model_select(&p, "enhanced", NULL);
    td_sweep_opts o;
    td_sweep_opts_default(&o);
    o.transient_periods = 60;
    o.sampled_periods = 12;
    o.samples_per_period = 16;
    o.compare = TD_SWEEP_COMPARE_CONVENTIONAL;
    o.threads = 1;
    td_film_cache *cache = td_film_cache_create("", 4);
    assert_non_null(cache);
    td_sweep_result a, b, conv;
    td_error err;
    if (td_sweep_run(&p, "omega_e", 0.9, 1.1, 3, &o, cache, &a, NULL, &err) != TD_OK)
        fail_msg("%s", err.msg);
    o.threads = 2;
    if (td_sweep_run(&p, "omega_e", 0.9, 1.1, 3, &o, cache, &b, NULL, &err) != TD_OK)
        fail_msg("%s", err.msg);
    td_params q = p;
    td_model_select(&q, "conventional", NULL);
    o.compare = TD_SWEEP_COMPARE_NONE;
    if (td_sweep_run(&q, "omega_e", 0.9, 1.1, 3, &o, NULL, &conv, NULL, &err) != TD_OK)
        fail_msg("%s", err.msg);
    assert_string_equal(a.model, "enhanced");
    assert_string_equal(a.compare_model, "conventional");
    /* the compared arrays are the conventional sweep's, bit for bit */
    assert_branches_equal(&a.compare_up, &conv.up, a.n, a.points);
    assert_branches_equal(&a.compare_down, &conv.down, a.n, a.points);
    /* and neither part depends on the threads */
    assert_branches_equal(&a.up, &b.up, a.n, a.points);
    assert_branches_equal(&a.down, &b.down, a.n, a.points);
    assert_branches_equal(&a.compare_up, &b.compare_up, a.n, a.points);
    /* the first value of each direction starts from the same state for both models */
    assert_true(a.up.x_start[0] == a.compare_up.x_start[0] && a.up.v_start[0] == a.compare_up.v_start[0]);
    assert_true(a.down.x_start[2] == a.compare_down.x_start[2]);
    /* the film does change the response: the model is not the conventional one */
    bool differs = false;
    for (int i = 0; i < a.n; i++)
        differs = differs || a.up.pp_x[i] != conv.up.pp_x[i];
    assert_true(differs);
    assert_deltas_of(&a.up, &conv.up, &a.delta_up, a.n);
    assert_deltas_of(&a.down, &conv.down, &a.delta_down, a.n);
    for (int i = 0; i < a.n; i++)
        printf("# omega_e %.2f: p-p %.5f vs %.5f (%+.3f %%), settled %d vs %d, regime %s vs %s\n", a.values[i],
               a.up.pp_x[i], conv.up.pp_x[i], a.delta_up.pp_x_percent[i], a.up.settling[i], conv.up.settling[i],
               td_regime_name(a.up.regime[i]), td_regime_name(conv.up.regime[i]));
    td_sweep_free(&a);
    td_sweep_free(&b);
    td_sweep_free(&conv);
    td_film_cache_free(cache);
}

static void sweep_settling_is_the_poincare_definition(void **state)
{
    (void)state;
    /* the oscillator in permanent contact, each value from (x0, v0) =
     * (4, 0) without continuation: the settling of each value is the
     * Poincare definition applied to a run of transient + sampled periods
     * made here */
    td_params p = oscillator(0.05, 2.0, 0.3, 0.5);
    td_sweep_opts o;
    td_sweep_opts_default(&o);
    o.transient_periods = 30;
    o.sampled_periods = 10;
    o.samples_per_period = 16;
    o.continuation = false;
    o.direction = TD_SWEEP_UP;
    o.x0 = 4.0;
    td_sweep_result r;
    td_error err;
    assert_int_equal(td_sweep_run(&p, "oscillator.omega", 0.4, 0.6, 3, &o, NULL, &r, NULL, &err), TD_OK);
    for (int i = 0; i < r.n; i++) {
        td_params q = oscillator(0.05, 2.0, 0.3, r.values[i]);
        td_model m = build(&q);
        td_run_opts ro;
        td_run_opts_default(&ro, &q);
        ro.x0 = 4.0;
        ro.v0 = 0.0;
        ro.periods = 40;
        ro.samples_per_period = 0;
        td_record rec;
        assert_int_equal(td_dynamics_run(&m.cycle, &m.scaling, &ro, &rec, NULL, &err), TD_OK);
        /* last index where |x_k - x_{k-1}| >= tol, plus one */
        int k = 1;
        for (int j = 1; j < rec.poincare; j++)
            if (fabs(rec.px[j] - rec.px[j - 1]) >= TD_SETTLING_TOL)
                k = j + 1;
        printf("# omega %.2f: settled at %d (sweep %d)\n", r.values[i], k, r.up.settling[i]);
        assert_true(k > 3 && k < 30);
        assert_int_equal(r.up.settling[i], k);
        td_record_free(&rec);
        td_model_free(&m);
    }
    td_sweep_free(&r);
}

static void derived_parameters_map_exactly(void **state)
{
    (void)state;
    td_params p;
    td_params_default(&p);
    td_sweep_param sp;
    td_params q;
    td_error err;
    /* omega_e sets the speed: omega_e = 2 pi Z_p n / 60 / omega_n */
    assert_int_equal(td_sweep_resolve(&p, "omega_e", &sp, &err), TD_OK);
    assert_string_equal(sp.key->key, "speed_pinion_rpm");
    assert_int_equal(td_sweep_params_at(&p, &sp, 1.0, &q, &err), TD_OK);
    td_model m = build(&q);
    double n_expected = m.scaling.omega_n_rad_s * 60.0 / (2.0 * M_PI * q.teeth_pinion);
    assert_true(fabs(q.speed_pinion_rpm / n_expected - 1.0) < 1e-12);
    assert_true(fabs(m.scaling.omega_e - 1.0) < 1e-12);
    td_model_free(&m);
    /* f_m sets the torque; exact also where ISO 6336 stiffens with the load */
    const td_stiffness_model models[2] = {TD_STIFFNESS_ISHIKAWA, TD_STIFFNESS_ISO6336};
    for (int k = 0; k < 2; k++) {
        p.mesh_stiffness = models[k];
        assert_int_equal(td_sweep_resolve(&p, "f_m", &sp, &err), TD_OK);
        assert_int_equal(td_sweep_params_at(&p, &sp, 0.01, &q, &err), TD_OK);
        m = build(&q);
        printf("# f_m = 0.01 with %s: torque %.6g N m, f_m %.15f\n", td_stiffness_model_name(models[k]),
               q.torque_pinion_nm, m.scaling.f_m);
        assert_true(fabs(m.scaling.f_m / 0.01 - 1.0) < 1e-10);
        td_model_free(&m);
    }
    td_params_default(&p);
    /* f_e sets the STE amplitude: f_e = e / b */
    assert_int_equal(td_sweep_resolve(&p, "f_e", &sp, &err), TD_OK);
    assert_int_equal(td_sweep_params_at(&p, &sp, 0.5, &q, &err), TD_OK);
    assert_true(fabs(q.ste_amplitude_um - 10.0) < 1e-12);
    /* with the oscillator on they are its keys */
    p.osc_enabled = true;
    assert_int_equal(td_sweep_resolve(&p, "omega_e", &sp, &err), TD_OK);
    assert_string_equal(sp.key->section, "oscillator");
    assert_string_equal(sp.key->key, "omega");
    assert_int_equal(td_sweep_resolve(&p, "f_m", &sp, &err), TD_OK);
    assert_string_equal(sp.key->key, "f_m");
}

static int count_calls(void *user, double fraction, const char *what)
{
    (void)fraction;
    (void)what;
    (*(int *)user)++;
    return 0;
}

static void expect_refused(const td_params *p, const char *param, double from, double to, int steps,
                           const char *const *needles)
{
    td_sweep_opts o;
    td_sweep_opts_default(&o);
    int calls = 0;
    td_progress pr = {count_calls, &calls};
    td_sweep_result r;
    td_error err;
    td_status st = td_sweep_run(p, param, from, to, steps, &o, NULL, &r, &pr, &err);
    assert_int_equal(calls, 0); /* refused before any computation */
    if (st == TD_OK)
        fail_msg("--param %s from %g to %g in %d steps was accepted", param, from, to, steps);
    assert_true(st == TD_ERR_INVALID || st == TD_ERR_GEOMETRY);
    for (const char *const *n = needles; *n; n++)
        ASSERT_HAS(err.msg, *n);
    assert_null(r.values);
}

static void bad_sweeps_are_refused_before_computing(void **state)
{
    (void)state;
    td_params p;
    td_params_default(&p);
    expect_refused(&p, "operating.speed_pinion_rpm", 1000, 2000, 1, (const char *[]){"--steps 1", "2", NULL});
    expect_refused(&p, "operating.speed_pinion_rpm", 1000, 2000, 0, (const char *[]){"--steps 0", NULL});
    expect_refused(&p, "operating.speed_pinion_rpm", 1000, 1000, 5, (const char *[]){"below --to", NULL});
    expect_refused(&p, "operating.speed_pinion_rpm", 2000, 1000, 5, (const char *[]){"--direction down", NULL});
    expect_refused(&p, "operating.sped_pinion_rpm", 1, 2, 5,
                   (const char *[]){"unknown key", "operating.speed_pinion_rpm", "omega_e", NULL});
    expect_refused(&p, "nonsense", 1, 2, 5, (const char *[]){"not a key", "section.key", "f_m", NULL});
    expect_refused(&p, "model.film_stiffness", 0, 1, 2, (const char *[]){"on or off", "cannot be swept", NULL});
    expect_refused(&p, "model.mesh_stiffness", 0, 2, 3, (const char *[]){"ishikawa", "cannot be swept", NULL});
    expect_refused(&p, "oscillator.stiffness_harmonics", 0, 0.2, 3, (const char *[]){"list", NULL});
    expect_refused(&p, "solver.periods", 10, 20, 3, (const char *[]){"set by the sweep", NULL});
    expect_refused(&p, "operating.backlash_um", -5, 20, 5,
                   (const char *[]){"operating.backlash_um = -5", "out of range", "(0, 10000]", NULL});
    expect_refused(&p, "model.mesh_damping_ratio", 0.5, 1.0, 3, (const char *[]){"= 1", "[0, 1)", NULL});
    expect_refused(&p, "gear.teeth_pinion", 40, 61, 3, (const char *[]){"integer key", NULL});
    expect_refused(&p, "oscillator.omega", 0.5, 1, 3, (const char *[]){"enabled is off", NULL});
    /* keys that never change the motion: the figure settings, and the film's without a film term */
    expect_refused(&p, "output.dpi", 100, 200, 3,
                   (const char *[]){"output.dpi does not change the dynamics", "figures", "omega_e", NULL});
    expect_refused(&p, "output.format", 0, 2, 3, (const char *[]){"does not change the dynamics", NULL});
    expect_refused(&p, "lubricant.eta0_pa_s", 0.05, 0.1, 3,
                   (const char *[]){"has no effect", "only through the oil film", "--model stiffness", NULL});
    expect_refused(&p, "solver.ehl_nodes", 241, 481, 2, (const char *[]){"only through the oil film", NULL});
    expect_refused(&p, "model.film_increment", 0, 0.02, 3, (const char *[]){"only through the oil film", NULL});
    {
        td_params q = p;
        q.normal_damping = true; /* with a film term the lubricant matters */
        td_sweep_param sp;
        td_error err;
        assert_int_equal(td_sweep_resolve(&q, "lubricant.eta0_pa_s", &sp, &err), TD_OK);
        assert_int_equal(td_sweep_resolve(&q, "solver.ehl_nodes", &sp, &err), TD_OK);
    }
    /* a value that breaks the geometry: 20 teeth undercut with this rack */
    expect_refused(&p, "gear.teeth_pinion", 5, 61, 57, (const char *[]){"--param gear.teeth_pinion = 5", NULL});
    p.osc_enabled = true;
    expect_refused(&p, "operating.speed_pinion_rpm", 1000, 2000, 3, (const char *[]){"gear sections", NULL});
    expect_refused(&p, "omega_e", -1, 1, 3, (const char *[]){"omega", NULL});
    expect_refused(&p, "solver.ehl_nodes", 241, 481, 2,
                   (const char *[]){"only through the oil film", "[oscillator] enabled", "oscillator.omega", NULL});
}

static int cancel_soon(void *user, double fraction, const char *what)
{
    (void)what;
    (*(int *)user)++;
    return fraction > 0.2;
}

static void cancellation_leaves_nothing(void **state)
{
    (void)state;
    td_params p = oscillator(0.05, 0.1, 0.1, 1.0);
    td_sweep_opts o;
    td_sweep_opts_default(&o);
    o.transient_periods = 50;
    o.sampled_periods = 10;
    int calls = 0;
    td_progress pr = {cancel_soon, &calls};
    td_sweep_result r;
    td_error err;
    assert_int_equal(td_sweep_run(&p, "oscillator.omega", 0.4, 1.2, 20, &o, NULL, &r, &pr, &err), TD_ERR_CANCELLED);
    assert_null(r.values);
    assert_null(r.up.period);
    assert_true(calls > 0);
}

/* The progress of a film sweep: once from 0 to 1 over the film tables and
 * the runs, the tables named while they are built; a warm cache makes the
 * tables a small share; a cancel during the tables leaves nothing. */
typedef struct {
    int calls, film_calls, other_calls, backwards;
    double last, film_max;
    bool stop_on_film;
} progress_log;

static int log_progress(void *user, double fraction, const char *what)
{
    progress_log *l = user;
    l->calls++;
    if (fraction < l->last - 1e-12)
        l->backwards++;
    l->last = fraction;
    bool film = what && strstr(what, "oil film table");
    if (film) {
        l->film_calls++;
        l->film_max = fmax(l->film_max, fraction);
    } else {
        l->other_calls++;
    }
    return l->stop_on_film && film;
}

static void film_sweep_progress_covers_the_tables(void **state)
{
    (void)state;
    td_params p;
    td_params_default(&p);
    p.path_positions = 41; /* small tables: tens of milliseconds each */
    p.ehl_nodes = 121;
    td_model_select(&p, "enhanced", NULL);
    td_sweep_opts o;
    td_sweep_opts_default(&o);
    o.transient_periods = 20;
    o.sampled_periods = 10;
    td_film_cache *cache = td_film_cache_create("", 4);
    assert_non_null(cache);
    td_error err;
    td_sweep_result cold, warm;
    progress_log l = {0};
    td_progress pr = {log_progress, &l};
    if (td_sweep_run(&p, "omega_e", 0.3, 0.5, 3, &o, cache, &cold, &pr, &err) != TD_OK)
        fail_msg("%s", err.msg);
    assert_string_equal(cold.model, "enhanced");
    assert_int_equal(l.backwards, 0);
    assert_true(l.film_calls > 0);
    assert_true(l.film_max > 0.5 && l.film_max < 1.0); /* three tables to build outweigh 180 periods */
    assert_true(l.last == 1.0);
    l = (progress_log){0};
    if (td_sweep_run(&p, "omega_e", 0.3, 0.5, 3, &o, cache, &warm, &pr, &err) != TD_OK)
        fail_msg("%s", err.msg);
    assert_int_equal(l.backwards, 0);
    assert_true(l.film_max < 0.5); /* read from memory: a small share */
    assert_true(l.last == 1.0);
    /* the same tables, the same dynamics */
    assert_memory_equal(cold.up.poincare_x, warm.up.poincare_x, sizeof(double) * 3 * 10);
    assert_memory_equal(cold.down.poincare_x, warm.down.poincare_x, sizeof(double) * 3 * 10);
    td_sweep_free(&cold);
    td_sweep_free(&warm);
    td_film_cache_free(cache);
    /* a cancel while the first table is built */
    cache = td_film_cache_create("", 4);
    assert_non_null(cache);
    l = (progress_log){.stop_on_film = true};
    assert_int_equal(td_sweep_run(&p, "omega_e", 0.3, 0.5, 3, &o, cache, &cold, &pr, &err), TD_ERR_CANCELLED);
    assert_null(cold.values);
    assert_null(cold.up.period);
    /* the table's two threads may both have asked before the stop took */
    assert_true(l.film_calls >= 1 && l.film_calls <= 2);
    assert_int_equal(l.other_calls, 0); /* no run was started */
    td_film_cache_free(cache);
}

/* ---- presets ---- */

static void kahraman_singh_preset(void **state)
{
    (void)state;
    char path[1024];
    td_params p;
    td_error err;
    if (td_preset_load(td_source_path("presets/kahraman-singh.ini", path, sizeof path), &p, NULL, &err) != TD_OK)
        fail_msg("%s", err.msg);
    assert_int_equal(td_preset_validate(&p, NULL, &err), TD_OK);
    assert_true(p.osc_enabled);
    assert_true(p.osc_zeta == 0.05 && p.osc_f_m == 0.1);
    td_model m = build(&p);
    assert_string_equal(td_model_name(&m.params), "oscillator");
    assert_true(m.scaling.omega_e == p.osc_omega && m.scaling.f_a == p.osc_f_a && m.scaling.f_m == p.osc_f_m);
    assert_true(fabs(m.cycle.k_mean - 1.0) < 1e-12);
    td_model_free(&m);
    /* a first stiffness harmonic: k = 1 + a cos(2 pi tau + phi) at any phase */
    p.osc_harmonics = p.osc_phases = 2;
    p.osc_stiffness_harmonics[0] = 0.2;
    p.osc_stiffness_harmonics[1] = 0.05;
    p.osc_stiffness_phases_deg[0] = 30.0;
    p.osc_stiffness_phases_deg[1] = -90.0;
    m = build(&p);
    double worst = 0.0;
    for (int i = 0; i < 1000; i++) {
        double tau = (i + 0.37) / 1000.0, k, c;
        td_cycle_eval(&m.cycle, 0, tau, &k, &c);
        double ke = 1.0 + 0.2 * cos(2.0 * M_PI * tau + M_PI / 6.0) + 0.05 * cos(4.0 * M_PI * tau - M_PI / 2.0);
        worst = fmax(worst, fabs(k - ke));
        assert_true(fabs(c - 0.1) < 1e-15);
    }
    printf("# oscillator stiffness table: worst deviation from the harmonics %.2e\n", worst);
    assert_true(worst < 1e-10);
    assert_true(fabs(m.cycle.k_mean - 1.0) < 1e-12);
    td_model_free(&m);
}

/* ---- end to end ---- */

static char tmpdir[256];

static int make_tmpdir(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/tribodyn-test-sweep-XXXXXX");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int remove_tmpdir(void **state)
{
    (void)state;
    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

static td_spawn_result spawn(const char *const *argv)
{
    td_spawn_result r;
    if (td_spawn(argv, NULL, &r) != 0)
        fail_msg("could not start $TD_BINARY");
    return r;
}

/* ---- maps ---- */

/* A map is its rows, each the sweep of x at its y value: computed here
 * with td_sweep_run at that value, the same arrays bit for bit; and
 * neither the threads nor the order of the rows changes them. */
static void map_rows_are_sweeps(void **state)
{
    (void)state;
    td_params p = oscillator(0.05, 0.1, 0.1, 1.0);
    td_map_spec s;
    td_map_spec_default(&s);
    snprintf(s.x_name, sizeof s.x_name, "oscillator.omega");
    snprintf(s.y_name, sizeof s.y_name, "oscillator.f_a");
    s.x_from = 0.4;
    s.x_to = 0.6;
    s.nx = 5;
    s.y_from = 0.05;
    s.y_to = 0.15;
    s.ny = 3;
    s.sweep.direction = TD_SWEEP_BOTH;
    s.sweep.transient_periods = 30;
    s.sweep.sampled_periods = 8;
    s.sweep.samples_per_period = 16;
    s.sweep.threads = 1;
    td_map_result a, b;
    td_error err;
    assert_int_equal(td_map_run(&p, &s, NULL, &a, NULL, &err), TD_OK);
    s.sweep.threads = 2;
    assert_int_equal(td_map_run(&p, &s, NULL, &b, NULL, &err), TD_OK);
    for (int j = 0; j < 3; j++) {
        /* the y values as the axis defines them, the last one exact */
        double y = j == 2 ? 0.15 : 0.05 + 0.05 * j;
        assert_true(fabs(a.ys[j] - y) < 1e-15);
        td_params row = p;
        row.osc_f_a = a.ys[j];
        td_sweep_opts o = s.sweep;
        o.threads = 1;
        td_sweep_result r;
        assert_int_equal(td_sweep_run(&row, "oscillator.omega", 0.4, 0.6, 5, &o, NULL, &r, NULL, &err), TD_OK);
        assert_branches_equal(&a.rows[j].up, &r.up, 5, 8);
        assert_branches_equal(&a.rows[j].down, &r.down, 5, 8);
        assert_branches_equal(&b.rows[j].up, &r.up, 5, 8);
        assert_branches_equal(&b.rows[j].down, &r.down, 5, 8);
        for (int i = 0; i < 5; i++) {
            assert_true(td_map_cell(&a, TD_MAP_RMS_X, TD_SWEEP_UP, j, i) == r.up.rms_x[i]);
            assert_true(td_map_cell(&a, TD_MAP_PERIOD, TD_SWEEP_DOWN, j, i) == r.down.period[i]);
            assert_true(isnan(td_map_cell(&a, TD_MAP_LYAPUNOV, TD_SWEEP_UP, j, i)));
            assert_true(isnan(td_map_cell(&a, TD_MAP_DELTA_PP_PERCENT, TD_SWEEP_UP, j, i)));
            /* hysteresis: both directions, and they differ as the definition says */
            bool differ = r.up.period[i] != r.down.period[i] || r.up.regime[i] != r.down.regime[i] ||
                          fabs(r.up.amplitude[i] - r.down.amplitude[i]) >
                              0.05 * fmax(fabs(r.up.amplitude[i]), fabs(r.down.amplitude[i]));
            assert_int_equal(td_map_hysteresis(&a, j, i), differ);
        }
        td_sweep_free(&r);
    }
    td_map_free(&a);
    td_map_free(&b);
}

/* The dead-zone oscillator of the harmonic-balance test: a map over the
 * frequency and the damping, continued both ways, has hysteresis cells
 * exactly where the harmonic balance above has three amplitudes (to a grid
 * step), and none in the row whose damping the balance finds single-valued
 * over the whole range. */
static void map_finds_the_hysteresis_band(void **state)
{
    (void)state;
    const double fm = 0.1, fa = 0.015, zetas[2] = {0.05, 0.3};
    td_params p = oscillator(zetas[0], fm, fa, 1.0);
    td_map_spec s;
    td_map_spec_default(&s);
    snprintf(s.x_name, sizeof s.x_name, "oscillator.omega");
    snprintf(s.y_name, sizeof s.y_name, "oscillator.zeta");
    s.x_from = 0.80;
    s.x_to = 1.10;
    s.nx = 31;
    s.y_from = zetas[0];
    s.y_to = zetas[1];
    s.ny = 2;
    s.sweep.direction = TD_SWEEP_BOTH;
    s.sweep.transient_periods = 200;
    s.sweep.sampled_periods = 40;
    s.sweep.samples_per_period = 32;
    td_map_result m;
    td_error err;
    if (td_map_run(&p, &s, NULL, &m, NULL, &err) != TD_OK)
        fail_msg("%s", err.msg);
    double roots[8];
    int cells[2] = {0, 0};
    for (int j = 0; j < 2; j++)
        for (int i = 0; i < 31; i++) {
            double w = m.xs[i];
            bool multi = false;
            for (int k = -1; k <= 1; k++) /* within a grid step */
                multi = multi || hb_roots(w + 0.01 * k, zetas[j], fm, fa, roots, 8) >= 3;
            if (td_map_hysteresis(&m, j, i)) {
                cells[j]++;
                if (!multi)
                    fail_msg("zeta %g, omega %g: hysteresis where the harmonic balance is single-valued", zetas[j], w);
            }
            if (j == 1)
                assert_false(multi); /* the oracle: no band at the larger damping */
        }
    printf("# map hysteresis cells: zeta %g: %d, zeta %g: %d of 31\n", zetas[0], cells[0], zetas[1], cells[1]);
    assert_true(cells[0] >= 1);
    assert_int_equal(cells[1], 0);
    assert_int_equal(td_map_hysteresis_cells(&m), cells[0]);
    td_map_free(&m);
}

static void maps_that_make_no_sense_are_refused(void **state)
{
    (void)state;
    td_params p;
    td_params_default(&p);
    td_map_spec s;
    td_map_spec_default(&s);
    snprintf(s.x_name, sizeof s.x_name, "omega_e");
    snprintf(s.y_name, sizeof s.y_name, "operating.speed_pinion_rpm");
    s.x_from = 0.5;
    s.x_to = 1.0;
    s.nx = 3;
    s.y_from = 500;
    s.y_to = 900;
    s.ny = 3;
    td_map_result m;
    td_error err;
    /* omega_e is the speed: the same key twice */
    assert_int_equal(td_map_prepare(&p, &s, &m, &err), TD_ERR_INVALID);
    ASSERT_HAS(err.msg, "both axes set operating.speed_pinion_rpm");
    snprintf(s.y_name, sizeof s.y_name, "f_m");
    s.y_from = 0.1;
    s.y_to = 0.2;
    s.ny = 1;
    assert_int_equal(td_map_prepare(&p, &s, &m, &err), TD_ERR_INVALID);
    ASSERT_HAS(err.msg, "2 to 10000 values");
    s.ny = 3;
    s.y_to = 0.1;
    assert_int_equal(td_map_prepare(&p, &s, &m, &err), TD_ERR_INVALID);
    ASSERT_HAS(err.msg, "from below to");
    /* a good one: the estimate grows with the cells and falls with the threads */
    s.y_to = 0.2;
    assert_int_equal(td_map_prepare(&p, &s, &m, &err), TD_OK);
    double one = td_map_estimate_s(&p, &m, 1, NULL, NULL), two = td_map_estimate_s(&p, &m, 2, NULL, NULL);
    assert_true(one > 0.0 && fabs(two - one / 2) < 1e-12 * one);
    td_map_free(&m);
}

static void sweep_command_json_and_csv(void **state)
{
    (void)state;
    char csv[400], pcsv[400];
    snprintf(csv, sizeof csv, "%s/sweep.csv", tmpdir);
    snprintf(pcsv, sizeof pcsv, "%s/poincare.csv", tmpdir);
    const char *a[] = {"tribodyn", "sweep", "--preset", "kahraman-singh", "--param", "omega_e", "--from", "0.5",
                       "--to", "0.7", "--steps", "3", "--transient", "40", "--sampled", "6", "--lyapunov", "--json",
                       "--csv", csv, "--poincare-csv", pcsv, NULL};
    td_spawn_result r = spawn(a);
    if (r.status != 0)
        fail_msg("exit %d: %s", r.status, r.err);
    size_t at = 0;
    mj_value *j = mj_parse(r.out, &at);
    if (!j)
        fail_msg("invalid JSON at %zu: %s", at, r.out);
    assert_string_equal(mj_str(j, "param"), "omega_e");
    const mj_value *values = mj_get(j, "values");
    assert_non_null(values);
    assert_int_equal(values->count, 3);
    assert_true(fabs(values->items[1].number - 0.6) < 1e-12);
    const char *keys[] = {"period", "mean_x", "rms_x", "pp_x", "min_x", "max_x", "regime", "poincare_x", "lyapunov",
                          NULL};
    for (int d = 0; d < 2; d++) {
        const mj_value *b = mj_get(j, d ? "down" : "up");
        if (!b)
            fail_msg("JSON lacks '%s'", d ? "down" : "up");
        for (int k = 0; keys[k]; k++) {
            const mj_value *v = mj_get(b, keys[k]);
            if (!v || v->type != MJ_ARRAY || v->count != 3)
                fail_msg("%s.%s is not an array of 3", d ? "down" : "up", keys[k]);
        }
        const mj_value *px = mj_get(b, "poincare_x");
        assert_int_equal(px->items[0].type, MJ_ARRAY);
        assert_int_equal(px->items[0].count, 6);
        const char *regime = mj_get(b, "regime")->items[0].string;
        assert_true(strcmp(regime, "no_impact") == 0 || strcmp(regime, "single_sided") == 0 ||
                    strcmp(regime, "double_sided") == 0);
        /* max - min is the peak-to-peak */
        double pp = mj_get(b, "pp_x")->items[2].number, mx = mj_get(b, "max_x")->items[2].number,
               mn = mj_get(b, "min_x")->items[2].number;
        assert_true(fabs(pp - (mx - mn)) < 1e-9);
    }
    mj_free(j);
    td_spawn_free(&r);
    /* the CSVs: a header row and a row per direction and value; 6 points each */
    FILE *f = fopen(csv, "r");
    assert_non_null(f);
    char line[2048];
    int rows = 0, header = 0;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#')
            continue;
        if (!header) {
            const char *cols = "direction,index,value,omega_e,f_m,f_e,period,regime,mean_x,rms_x,pp_x,min_x,max_x";
            assert_true(strncmp(line, cols, strlen(cols)) == 0);
            header = 1;
            continue;
        }
        rows++;
    }
    fclose(f);
    assert_int_equal(rows, 6);
    f = fopen(pcsv, "r");
    assert_non_null(f);
    rows = 0;
    while (fgets(line, sizeof line, f))
        if (line[0] != '#')
            rows++;
    fclose(f);
    assert_int_equal(rows, 1 + 2 * 3 * 6);

    /* the table without --json */
    const char *t[] = {"tribodyn", "sweep", "--preset", "kahraman-singh", "--param", "oscillator.f_a", "--from",
                       "0.05", "--to", "0.1", "--steps", "2", "--transient", "20", "--sampled", "4",
                       "--direction", "up", NULL};
    r = spawn(t);
    assert_int_equal(r.status, 0);
    ASSERT_HAS(r.out, "oscillator.f_a from 0.05 to 0.1, 2 values, up");
    td_spawn_free(&r);
    const char *h[] = {"tribodyn", "sweep", "--help", NULL};
    r = spawn(h);
    assert_int_equal(r.status, 0);
    ASSERT_HAS(r.out, "--direction up|down|both");
    td_spawn_free(&r);
}

static void sweep_command_errors(void **state)
{
    (void)state;
    char csv[400];
    snprintf(csv, sizeof csv, "%s/never.csv", tmpdir);
    static const struct {
        const char *args[16];
        int status;
        const char *needle;
    } cases[] = {
        {{"--param", "omega_e", "--from", "0.5", "--to", "1", "--steps", "0"}, 2, "--steps 0"},
        {{"--param", "omega_e", "--from", "1", "--to", "1", "--steps", "5"}, 2, "below --to"},
        {{"--param", "omega_e", "--from", "abc", "--to", "1", "--steps", "5"}, 2, "expected a number"},
        {{"--param", "omega_e", "--from", "0.5", "--to", "1"}, 2, "--steps N"},
        {{"--param", "omega_e", "--from", "0.5", "--to", "1", "--steps", "3", "--direction", "sideways"}, 2,
         "up, down or both"},
        {{"--param", "operating.nope", "--from", "0.5", "--to", "1", "--steps", "3"}, 1, "unknown key"},
        {{"--param", "model.mesh_stiffness", "--from", "0", "--to", "1", "--steps", "2"}, 1, "cannot be swept"},
        {{"--param", "operating.torque_pinion_nm", "--from", "-10", "--to", "100", "--steps", "3"}, 1,
         "out of range"},
        {{"--param", "omega_e", "--from", "0.5", "--to", "1", "--steps", "3", "--frobnicate"}, 2, "unknown option"},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        const char *argv[24] = {"tribodyn", "sweep"};
        int n = 2;
        for (int k = 0; cases[c].args[k]; k++)
            argv[n++] = cases[c].args[k];
        argv[n++] = "--csv";
        argv[n++] = csv;
        argv[n] = NULL;
        td_spawn_result r = spawn(argv);
        if (r.status != cases[c].status)
            fail_msg("case %zu: exit %d, expected %d (%s)", c, r.status, cases[c].status, r.err);
        ASSERT_HAS(r.err, cases[c].needle);
        assert_true(r.out[0] == '\0');
        td_spawn_free(&r);
        struct stat st;
        assert_true(stat(csv, &st) != 0); /* nothing written */
    }
}

/* ---- issue 13: numbers ---- */

/* A value whose result is not finite (a backlash of 1e-300 um: x in half
 * backlashes overflows) is flagged on its own and the sweep goes on: the
 * next value starts from rest again, its numbers whole (before: rms_x inf,
 * written as null, nothing flagged). Near omega_e 0.95 the conventional
 * Table 1 pair hits the back side by some 14 b (280 um, 7 % of the 3.93 mm
 * tooth): computed, finite and not physical, flagged valid 0. */
static void values_that_fail_or_are_not_physical_are_flagged(void **state)
{
    (void)state;
    td_params p;
    td_params_default(&p);
    td_sweep_opts o;
    td_sweep_opts_default(&o);
    o.direction = TD_SWEEP_UP;
    o.transient_periods = 100;
    o.sampled_periods = 20;
    td_sweep_result r;
    td_error err;
    if (td_sweep_run(&p, "operating.backlash_um", 1e-300, 20.0, 3, &o, NULL, &r, NULL, &err) != TD_OK)
        fail_msg("%s", err.msg);
    assert_int_equal(r.up.valid[0], -1);
    assert_non_null(strstr(r.up.validity[0], "operating.backlash_um"));
    assert_true(isnan(r.up.rms_x[0]));
    assert_int_equal(td_sweep_failed(&r), 1);
    for (int i = 1; i < 3; i++) {
        assert_int_equal(r.up.valid[i], 1);
        assert_string_equal(r.up.validity[i], "");
        assert_true(isfinite(r.up.rms_x[i]));
    }
    assert_true(r.up.x_start[1] == 0.0 && r.up.v_start[1] == 0.0); /* from rest, not from the lost state */
    td_sweep_free(&r);

    if (td_sweep_run(&p, "omega_e", 0.94, 0.96, 2, &o, NULL, &r, NULL, &err) != TD_OK)
        fail_msg("%s", err.msg);
    for (int i = 0; i < 2; i++) {
        /* 5 % of the pitch thickness pi m / 2 = 3.927 mm is 196 um, 9.8 b beyond the back-side contact */
        assert_true(r.up.min_x[i] < -1.0 - 9.82);
        assert_int_equal(r.up.valid[i], 0);
        assert_non_null(strstr(r.up.validity[i], "back side"));
    }
    assert_int_equal(td_sweep_failed(&r), 0);
    td_sweep_free(&r);
}

/* What a sweep would hold is refused by count before any model is built:
 * 1e6 sampled periods of 4096 samples are a 168 GB record per value; 100000
 * values of 1e6 Poincare points in two directions 3.2 TB (before: built every
 * model, then "out of memory for the sweep results"). */
static void sweeps_that_cannot_be_held_are_refused(void **state)
{
    (void)state;
    td_params p;
    td_params_default(&p);
    td_sweep_opts o;
    td_sweep_opts_default(&o);
    o.sampled_periods = 1000000;
    o.samples_per_period = 4096;
    td_sweep_result r;
    td_error err;
    assert_int_equal(td_sweep_run(&p, "omega_e", 0.5, 1.0, 3, &o, NULL, &r, NULL, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "--sampled"));
    assert_non_null(strstr(err.msg, "168 GB"));
    o.samples_per_period = 16;
    o.transient_periods = 0;
    assert_int_equal(td_sweep_run(&p, "omega_e", 0.5, 1.0, 100000, &o, NULL, &r, NULL, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "3.2e+03 GB"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(harmonic_balance_jumps_and_amplitudes),
        cmocka_unit_test(lyapunov_sum_is_the_mean_trace),
        cmocka_unit_test(lyapunov_in_permanent_contact_is_minus_zeta),
        cmocka_unit_test(spectrum_of_constructed_signals),
        cmocka_unit_test(what_a_spectrum_plot_shows),
        cmocka_unit_test(spectrum_and_mesh_force_of_the_linear_limit),
        cmocka_unit_test(mesh_force_balance_and_contact_fractions),
        cmocka_unit_test(basin_finds_the_coexisting_attractors),
        cmocka_unit_test(continuation_threads_and_directions),
        cmocka_unit_test(compare_without_film_terms_is_zero),
        cmocka_unit_test(compare_is_the_conventional_sweep),
        cmocka_unit_test(sweep_settling_is_the_poincare_definition),
        cmocka_unit_test(derived_parameters_map_exactly),
        cmocka_unit_test(bad_sweeps_are_refused_before_computing),
        cmocka_unit_test(cancellation_leaves_nothing),
        cmocka_unit_test(film_sweep_progress_covers_the_tables),
        cmocka_unit_test(kahraman_singh_preset),
        cmocka_unit_test(sweep_command_json_and_csv),
        cmocka_unit_test(sweep_command_errors),
        cmocka_unit_test(values_that_fail_or_are_not_physical_are_flagged),
        cmocka_unit_test(sweeps_that_cannot_be_held_are_refused),
        cmocka_unit_test(map_rows_are_sweeps),
        cmocka_unit_test(map_finds_the_hysteresis_band),
        cmocka_unit_test(maps_that_make_no_sense_are_refused),
    };
    return cmocka_run_group_tests(tests, make_tmpdir, remove_tmpdir);
}
