/* The integrator against closed forms (linear limit, free flight), physical
 * invariants (momentum balance over a steady period), tolerance convergence
 * and the paper's conventional case (period-1, Fig. 6). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "spawn.h"
#include "td_pipeline.h"
#include "td_preset.h"

static td_scaling plain_scaling(double f_m, double f_e, double omega)
{
    td_scaling sc;
    memset(&sc, 0, sizeof sc);
    sc.f_m = f_m;
    sc.f_e = f_e;
    sc.omega_e = omega;
    return sc;
}

static td_run_opts opts(int periods, int spp, double x0, double v0)
{
    td_run_opts o;
    memset(&o, 0, sizeof o);
    o.rtol = 1e-10;
    o.atol = 1e-12;
    o.periods = periods;
    o.samples_per_period = spp;
    o.x0 = x0;
    o.v0 = v0;
    return o;
}

static void linear_limit_matches_forced_response(void **state)
{
    (void)state;
    /* x'' + 2 zeta x' + (x - 1) = F_m + F_e w^2 sin(w t), always in contact:
     * steady x = 1 + F_m + X sin(w t - phi) */
    const double zeta = 0.05, fm = 3.0, fe = 0.1;
    const double omegas[] = {0.5, 0.95, 1.6};
    for (int q = 0; q < 3; q++) {
        double w = omegas[q];
        td_cycle cy;
        td_error err;
        assert_int_equal(td_cycle_constant(&cy, 1.0, 2.0 * zeta, &err), TD_OK);
        td_scaling sc = plain_scaling(fm, fe, w);
        td_run_opts o = opts(150, 32, 1.0 + fm, 0.0);
        td_record rec;
        if (td_dynamics_run(&cy, &sc, &o, &rec, NULL, &err) != TD_OK)
            fail_msg("%s", err.msg);
        double amp = fe * w * w / sqrt(pow(1.0 - w * w, 2) + pow(2.0 * zeta * w, 2));
        double phi = atan2(2.0 * zeta * w, 1.0 - w * w);
        double worst = 0.0;
        for (int i = rec.samples - 5 * 32; i < rec.samples; i++) {
            double t = rec.t[i];
            worst = fmax(worst, fabs(rec.x[i] - (1.0 + fm + amp * sin(w * t - phi))));
            worst = fmax(worst, fabs(rec.v[i] - amp * w * cos(w * t - phi)));
        }
        printf("# linear limit w = %.2f: amplitude %.6f, worst deviation %.2e\n", w, amp, worst);
        assert_true(worst < 1e-7);
        assert_int_equal(rec.stats.contact_events, 0);
        td_steady s;
        assert_int_equal(td_analyse(&rec, 20, &s, &err), TD_OK);
        assert_int_equal(s.period, 1);
        assert_int_equal(s.regime, TD_REGIME_NO_IMPACT);
        assert_true(fabs(s.rms_x - amp / sqrt(2.0)) < 1e-3 * amp);
        td_record_free(&rec);
        td_cycle_free(&cy);
    }
}

static void free_flight_is_the_closed_form(void **state)
{
    (void)state;
    /* inside the backlash with no damping: x'' = F_m + F_e w^2 sin(w t), so
     * from rest x = F_m t^2/2 + F_e (w t - sin w t) until x reaches 1 */
    const double fm = 0.1, fe = 1.5, w = 0.25;
    td_cycle cy;
    td_error err;
    assert_int_equal(td_cycle_constant(&cy, 1.0, 0.0, &err), TD_OK);
    td_scaling sc = plain_scaling(fm, fe, w);
    td_run_opts o = opts(1, 4096, 0.0, 0.0);
    td_record rec;
    assert_int_equal(td_dynamics_run(&cy, &sc, &o, &rec, NULL, &err), TD_OK);
    /* contact time: bisection on the closed form */
    double lo = 0.0, hi = 2.0 * M_PI / w;
    for (int it = 0; it < 200; it++) {
        double mid = 0.5 * (lo + hi);
        double x = fm * mid * mid / 2.0 + fe * (w * mid - sin(w * mid));
        if (x < 1.0)
            lo = mid;
        else
            hi = mid;
    }
    double t_contact = lo;
    int checked = 0;
    for (int i = 0; i < rec.samples; i++) {
        double t = rec.t[i];
        if (t < t_contact) {
            double x = fm * t * t / 2.0 + fe * (w * t - sin(w * t));
            assert_true(fabs(rec.x[i] - x) < 1e-8);
            assert_int_equal(rec.mode[i], 0);
            checked++;
        } else {
            assert_int_equal(rec.mode[i], 1); /* in contact from the located event on */
            break;
        }
    }
    printf("# free flight: contact at t = %.6f, %d samples before it checked\n", t_contact, checked);
    assert_true(checked > 100);
    assert_true(rec.stats.contact_events >= 1);
    td_record_free(&rec);
    td_cycle_free(&cy);
}

static td_model table1_model(int spp, int periods)
{
    td_params p;
    td_params_default(&p);
    p.samples_per_period = spp;
    p.periods = periods;
    td_model m;
    td_error err;
    if (td_model_build(&m, &p, NULL, NULL, &err) != TD_OK)
        fail_msg("%s", err.msg);
    return m;
}

static void table1_conventional_is_period_one(void **state)
{
    (void)state;
    td_model m = table1_model(64, 200);
    td_run_result r;
    td_error err;
    assert_int_equal(td_model_run(&m, &r, NULL, &err), TD_OK);
    const td_steady *s = &r.steady;
    /* MODEL-NOTES: from rest, free flight, impact, a decaying transient and a
     * period-1 steady state in permanent contact with mean x about 1 + F_m/k */
    assert_int_equal(s->period, 1);
    assert_true(s->min_x > 1.0);
    assert_int_equal(s->regime, TD_REGIME_NO_IMPACT);
    assert_true(r.rec.stats.contact_events >= 1); /* the first impact */
    assert_true(s->settling_periods >= 1.0 && s->settling_periods < 150.0);
    /* quasi-static mean: k (x - 1) = F_m on average, x - 1 = F_m <1/k> */
    double inv_k = 0.0;
    const int n = 20000;
    for (int i = 0; i < n; i++) {
        double tau = (i + 0.5) / n, k, c;
        td_cycle_eval(&m.cycle, td_cycle_zone(&m.cycle, tau), tau, &k, &c);
        inv_k += 1.0 / k / n;
    }
    double quasi_static = 1.0 + m.scaling.f_m * inv_k;
    printf("# steady mean x %.5f, quasi-static 1 + F_m <1/k> = %.5f\n", s->mean_x, quasi_static);
    assert_true(fabs(s->mean_x - quasi_static) < 0.01 * quasi_static);
    /* ARKODE statistics: no step-size collapse at the events */
    const td_run_stats *st = &r.rec.stats;
    printf("# steps %ld, rejected %ld, rhs %ld, events %ld, zone changes %ld, h %.3g .. %.3g\n",
           st->steps, st->error_fails, st->rhs_evals, st->contact_events, st->zone_changes, st->h_min,
           st->h_max);
    assert_true(st->steps < 400L * 200);
    assert_true(st->error_fails < st->steps / 5);
    assert_true(st->h_min >= 1e-4 * st->h_max);
    assert_int_equal(st->zone_changes, 2 * 200);
    td_run_result_free(&r);
    td_model_free(&m);
}

static void momentum_balance_over_a_steady_period(void **state)
{
    (void)state;
    /* over one period of a periodic orbit x' returns to its value, so
     * int (k f(x) + c x') dt = F_m T (the forcing averages to zero) */
    const int spp = 4096;
    td_model m = table1_model(spp, 120);
    td_run_result r;
    td_error err;
    assert_int_equal(td_model_run(&m, &r, NULL, &err), TD_OK);
    const td_record *rec = &r.rec;
    double T = rec->period_T, sum = 0.0;
    int first = rec->samples - 1 - spp;
    for (int i = first; i < rec->samples - 1; i++) {
        double t0 = rec->t[i], t1 = rec->t[i + 1];
        double tau = m.scaling.phase0 + 0.5 * (t0 + t1) / T; /* midpoint: no node on a jump */
        double k, c;
        td_cycle_eval(&m.cycle, td_cycle_zone(&m.cycle, tau), tau - floor(tau), &k, &c);
        double x = 0.5 * (rec->x[i] + rec->x[i + 1]), v = 0.5 * (rec->v[i] + rec->v[i + 1]);
        sum += (k * td_backlash(x) + c * v) * (t1 - t0);
    }
    double balance = sum / (m.scaling.f_m * T);
    printf("# momentum balance: <k f + c v> / F_m = %.7f\n", balance);
    assert_true(fabs(balance - 1.0) < 2e-4);
    td_run_result_free(&r);
    td_model_free(&m);
}

static void tolerance_convergence(void **state)
{
    (void)state;
    td_model m = table1_model(0, 100);
    td_error err;
    double end[2][2];
    const double rtols[2] = {1e-8, 1e-11};
    for (int q = 0; q < 2; q++) {
        td_run_opts o;
        td_run_opts_default(&o, &m.params);
        o.samples_per_period = 0;
        o.rtol = rtols[q];
        o.atol = rtols[q] / 10.0;
        td_record rec;
        assert_int_equal(td_dynamics_run(&m.cycle, &m.scaling, &o, &rec, NULL, &err), TD_OK);
        assert_int_equal(rec.samples, 0);
        end[q][0] = rec.px[rec.poincare - 1];
        end[q][1] = rec.pv[rec.poincare - 1];
        td_record_free(&rec);
    }
    double d = hypot(end[0][0] - end[1][0], end[0][1] - end[1][1]);
    printf("# Poincare point after 100 periods: rtol 1e-8 vs 1e-11 differ by %.2e\n", d);
    assert_true(d < 1e-6);
    td_model_free(&m);
}

static int cancel_at_half(void *user, double fraction, const char *what)
{
    (void)what;
    (*(int *)user)++;
    return fraction >= 0.5;
}

static void cancellation_leaves_nothing(void **state)
{
    (void)state;
    td_model m = table1_model(64, 200);
    int calls = 0;
    td_progress pr = {cancel_at_half, &calls};
    td_run_result r;
    td_error err;
    assert_int_equal(td_model_run(&m, &r, &pr, &err), TD_ERR_CANCELLED);
    assert_null(r.rec.t);
    assert_null(r.rec.px);
    assert_true(calls >= 50);
    td_model_free(&m);
}

static void bad_options_are_refused(void **state)
{
    (void)state;
    td_cycle cy;
    td_error err;
    assert_int_equal(td_cycle_constant(&cy, 1.0, 0.1, &err), TD_OK);
    td_scaling sc = plain_scaling(0.1, 1.0, 0.0);
    td_run_opts o = opts(10, 8, 0.0, 0.0);
    td_record rec;
    assert_int_equal(td_dynamics_run(&cy, &sc, &o, &rec, NULL, &err), TD_ERR_INVALID);
    sc.omega_e = 0.3;
    o.rtol = 0.5;
    assert_int_equal(td_dynamics_run(&cy, &sc, &o, &rec, NULL, &err), TD_ERR_INVALID);
    o.rtol = 1e-8;
    o.x0 = NAN;
    assert_int_equal(td_dynamics_run(&cy, &sc, &o, &rec, NULL, &err), TD_ERR_INVALID);
    td_cycle_free(&cy);
}

/* ---- tribodyn's Dormand-Prince 5(4) against ARKODE, the reference ---- */

typedef struct {
    const char *what;
    const char *sets[6];
    bool chaotic;
} dp45_case;

static void dp45_matches_arkode(void **state)
{
    (void)state;
    static const dp45_case cases[] = {
        {"Table 1, permanent contact", {NULL}, false},
        {"rattle, double-sided impacts", {"operating.torque_pinion_nm=25", NULL}, false},
        {"resonance, single-sided impacts", {"operating.speed_pinion_rpm=4100", "operating.ste_amplitude_um=2", NULL},
         false},
        {"resonance, period 8", {"operating.speed_pinion_rpm=4100", "operating.ste_amplitude_um=5", NULL}, false},
        {"oscillator, stiffness harmonics, STE and constant-amplitude forcing",
         {"oscillator.enabled=on", "oscillator.omega=0.8", "oscillator.f_e=0.05",
          "oscillator.stiffness_harmonics=0.2, 0.05", "oscillator.stiffness_phases_deg=30, -90", NULL},
         false},
        {"oscillator, chaotic", {"oscillator.enabled=on", "oscillator.omega=0.36", NULL}, true},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        td_params p;
        td_params_default(&p);
        td_error err;
        for (int k = 0; cases[c].sets[k]; k++)
            if (td_preset_apply_set(&p, cases[c].sets[k], NULL, &err) != TD_OK)
                fail_msg("%s", err.msg);
        td_model m;
        if (td_model_build(&m, &p, NULL, NULL, &err) != TD_OK)
            fail_msg("%s", err.msg);
        td_record rec[2];
        td_steady st[2];
        for (int q = 0; q < 2; q++) {
            td_run_opts o;
            td_run_opts_default(&o, &p);
            o.integrator = q ? TD_INTEGRATOR_DP45 : TD_INTEGRATOR_ARKODE;
            o.periods = cases[c].chaotic ? 400 : 200;
            o.samples_per_period = 16;
            if (td_dynamics_run(&m.cycle, &m.scaling, &o, &rec[q], NULL, &err) != TD_OK)
                fail_msg("%s: %s", cases[c].what, err.msg);
            assert_int_equal(td_analyse(&rec[q], cases[c].chaotic ? 300 : 50, &st[q], &err), TD_OK);
        }
        const td_record *a = &rec[0], *b = &rec[1];
        const int last = a->poincare - 1;
        double d = hypot(a->px[last] - b->px[last], a->pv[last] - b->pv[last]);
        printf("# %s: period %d / %d, %s / %s, %ld / %ld events, %ld / %ld steps, end points %.2e apart, "
               "rms %.6f / %.6f\n",
               cases[c].what, st[0].period, st[1].period, td_regime_name(st[0].regime), td_regime_name(st[1].regime),
               a->stats.contact_events, b->stats.contact_events, a->stats.steps, b->stats.steps, d, st[0].rms_x,
               st[1].rms_x);
        assert_int_equal(st[0].regime, st[1].regime);
        if (!cases[c].chaotic) {
            assert_true(st[0].period > 0);
            assert_int_equal(st[0].period, st[1].period);
            assert_true(d < 1e-6);
            assert_int_equal(a->stats.contact_events, b->stats.contact_events);
            /* the stepper wraps the phase of a smooth one-zone cycle instead
             * of restarting every period */
            if (m.cycle.grid.zones > 1)
                assert_int_equal(a->stats.zone_changes, b->stats.zone_changes);
            else
                assert_int_equal(b->stats.zone_changes, 0);
            for (int k = 0; k < a->poincare - 1; k++)
                for (int q = 0; q < 2; q++)
                    assert_int_equal(a->crossings[2 * k + q], b->crossings[2 * k + q]);
            /* the steady window sample by sample (a transient through impacts
             * amplifies the integration error: 6e-6 in the period-8 case) */
            for (int i = a->samples - 1 - 50 * 16; i < a->samples; i++)
                assert_true(fabs(a->x[i] - b->x[i]) < 1e-6);
            for (int k = 3 * (a->poincare - 1 - 50); k < 3 * (a->poincare - 1); k++)
                assert_true(fabs(a->mode_time[k] - b->mode_time[k]) < 1e-6);
        } else {
            /* trajectories part (that is chaos), the attractor stays: no
             * period, and its statistics over 300 periods agree */
            assert_int_equal(st[0].period, 0);
            assert_int_equal(st[1].period, 0);
            assert_true(d > 1e-3);
            assert_true(fabs(st[0].mean_x / st[1].mean_x - 1.0) < 0.03);
            assert_true(fabs(st[0].rms_x / st[1].rms_x - 1.0) < 0.05);
            assert_true(fabs(st[0].min_x - st[1].min_x) < 0.1 && fabs(st[0].max_x - st[1].max_x) < 0.1);
        }
        /* the record is complete either way */
        assert_true(b->t_end == a->t_end);
        assert_int_equal(b->samples, a->samples);
        td_record_free(&rec[0]);
        td_record_free(&rec[1]);
        td_model_free(&m);
    }
}

static void dp45_cancellation_and_bad_input(void **state)
{
    (void)state;
    td_model m = table1_model(64, 200);
    int calls = 0;
    td_progress pr = {cancel_at_half, &calls};
    td_run_opts o;
    td_run_opts_default(&o, &m.params);
    o.integrator = TD_INTEGRATOR_DP45;
    td_record rec;
    td_error err;
    assert_int_equal(td_dynamics_run(&m.cycle, &m.scaling, &o, &rec, &pr, &err), TD_ERR_CANCELLED);
    assert_null(rec.t);
    assert_null(rec.px);
    td_stepper s;
    double y[2] = {0.0, 0.0};
    assert_int_equal(td_stepper_init(&s, &m.cycle, &m.scaling, 1e-8, 1e-9, 3, 0.0, y, &err), TD_ERR_INVALID);
    assert_int_equal(td_stepper_init(&s, &m.cycle, &m.scaling, 0.5, 1e-9, 0, 0.0, y, &err), TD_ERR_INVALID);
    y[0] = NAN;
    assert_int_equal(td_stepper_init(&s, &m.cycle, &m.scaling, 1e-8, 1e-9, 0, 0.0, y, &err), TD_ERR_INVALID);
    y[0] = 0.0;
    assert_int_equal(td_stepper_init(&s, &m.cycle, &m.scaling, 1e-8, 1e-9, 0, 0.0, y, &err), TD_OK);
    assert_int_equal(td_stepper_step(&s, -1.0, &err), TD_ERR_INVALID); /* a stop behind the start */
    td_model_free(&m);
}

static void dp45_free_flight_and_linear_limit(void **state)
{
    (void)state;
    /* the closed forms of the ARKODE tests, with the stepper */
    const double fm = 0.1, fe = 1.5, w = 0.25;
    td_cycle cy;
    td_error err;
    assert_int_equal(td_cycle_constant(&cy, 1.0, 0.0, &err), TD_OK);
    td_scaling sc = plain_scaling(fm, fe, w);
    td_run_opts o = opts(1, 1024, 0.0, 0.0);
    o.integrator = TD_INTEGRATOR_DP45;
    td_record rec;
    assert_int_equal(td_dynamics_run(&cy, &sc, &o, &rec, NULL, &err), TD_OK);
    double worst = 0.0;
    int i = 0;
    for (; i < rec.samples && rec.mode[i] == 0; i++) {
        double t = rec.t[i], x = fm * t * t / 2.0 + fe * (w * t - sin(w * t));
        worst = fmax(worst, fabs(rec.x[i] - x));
    }
    printf("# DP45 free flight: %d samples before contact, worst deviation %.2e\n", i, worst);
    assert_true(i > 100 && worst < 1e-8);
    assert_true(rec.stats.contact_events >= 1);
    td_record_free(&rec);
    td_cycle_free(&cy);
    const double zeta = 0.05, fm2 = 3.0, fe2 = 0.1, w2 = 0.95;
    assert_int_equal(td_cycle_constant(&cy, 1.0, 2.0 * zeta, &err), TD_OK);
    sc = plain_scaling(fm2, fe2, w2);
    o = opts(150, 32, 1.0 + fm2, 0.0);
    o.integrator = TD_INTEGRATOR_DP45;
    assert_int_equal(td_dynamics_run(&cy, &sc, &o, &rec, NULL, &err), TD_OK);
    double amp = fe2 * w2 * w2 / hypot(1.0 - w2 * w2, 2.0 * zeta * w2), phi = atan2(2.0 * zeta * w2, 1.0 - w2 * w2);
    worst = 0.0;
    for (int k = rec.samples - 5 * 32; k < rec.samples; k++)
        worst = fmax(worst, fabs(rec.x[k] - (1.0 + fm2 + amp * sin(w2 * rec.t[k] - phi))));
    printf("# DP45 linear limit: worst deviation %.2e\n", worst);
    assert_true(worst < 1e-7);
    assert_int_equal(rec.stats.contact_events, 0);
    td_record_free(&rec);
    td_cycle_free(&cy);
}

/* ---- issue 13: numbers ---- */

/* 41 bytes a sample (t, x, v, a, k and the mode byte): 1e6 periods of 2000
 * samples are 2e9 samples, 82 GB, far over the 2 GiB limit; 200 x 64 (the
 * defaults) are 0.5 MB. Refused by count, before anything is allocated
 * (before, the int count overflowed and the message said "0 samples"). */
static void records_that_cannot_be_held_are_refused(void **state)
{
    (void)state;
    td_error err;
    assert_int_equal(td_dynamics_check_memory(200, 64, "periods", "samples", &err), TD_OK);
    assert_int_equal(td_dynamics_check_memory(1000000, 0, "periods", "samples", &err), TD_OK);
    assert_int_equal(td_dynamics_check_memory(1000000, 2000, "solver.periods", "solver.samples_per_period", &err),
                     TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "2e+09 samples"));
    /* 41 bytes a sample, 64 a period (Poincare point, crossings, mode times, extremes of x) */
    assert_non_null(strstr(err.msg, "82.1 GB"));
    assert_non_null(strstr(err.msg, "solver.samples_per_period"));
    assert_string_equal(err.key, "solver.periods");
    /* 600 samples: 6e8 samples, 24.7 GB (before: allocated, and the run went on) */
    assert_int_equal(td_dynamics_check_memory(1000000, 600, "p", "s", &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "24.7 GB"));
    /* the integrator itself refuses it */
    td_cycle cy;
    assert_int_equal(td_cycle_constant(&cy, 1.0, 0.1, &err), TD_OK);
    td_scaling sc = plain_scaling(0.5, 0.0, 0.5);
    td_run_opts o = opts(1000000, 4096, 0.0, 0.0);
    td_record rec;
    assert_int_equal(td_dynamics_run(&cy, &sc, &o, &rec, NULL, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "4.096e+09 samples"));
    assert_null(rec.t);
    td_cycle_free(&cy);
}

static bool prints_non_finite(const char *msg)
{
    return strstr(msg, "nan") || strstr(msg, "inf ") || strstr(msg, "inf,") || strstr(msg, "inf)") ||
           strstr(msg, "= inf") || strstr(msg, "-inf");
}

/* A backlash of 1e-300 um: F_m / (b k) = 2.8e300 and x, in units of b,
 * overflows its squares (before: rms inf printed, exit 0). A failed run,
 * naming operating.backlash_um, the key that divides both groups. */
static void a_response_that_overflows_names_the_key(void **state)
{
    (void)state;
    td_params p;
    td_params_default(&p);
    p.backlash_um = 1e-300;
    td_model m;
    td_error err;
    assert_int_equal(td_model_build(&m, &p, NULL, NULL, &err), TD_OK);
    td_run_result r;
    assert_int_equal(td_model_run(&m, &r, NULL, &err), TD_ERR_SOLVER);
    assert_string_equal(err.key, "operating.backlash_um");
    assert_non_null(strstr(err.msg, "not finite"));
    assert_non_null(strstr(err.msg, "operating.backlash_um = 1e-300"));
    assert_false(prints_non_finite(err.msg));
    td_model_free(&m);
}

/* The reference quantities checked before they reach the integrator or a
 * message: an equivalent mass of 0 (a density that underflows the disk
 * inertias) and a NaN frequency ratio (before: "w_e = -nan") name a key. */
static void a_scaling_that_cannot_be_formed_names_a_key(void **state)
{
    (void)state;
    td_params p;
    td_params_default(&p);
    td_scaling sc = plain_scaling(0.14, 1.5, 0.24);
    sc.m_e_kg = 1.8;
    sc.k_ref_n_per_m = 1.2e9;
    sc.omega_n_rad_s = 26000.0;
    td_error err;
    assert_int_equal(td_scaling_check(&sc, &p, &err), TD_OK);
    sc.m_e_kg = 0.0;
    assert_int_equal(td_scaling_check(&sc, &p, &err), TD_ERR_INVALID);
    assert_string_equal(err.key, "gear.density_kg_m3");
    sc.m_e_kg = 1.8;
    sc.omega_e = NAN;
    assert_int_equal(td_scaling_check(&sc, &p, &err), TD_ERR_INVALID);
    assert_string_equal(err.key, "operating.speed_pinion_rpm");
    assert_false(prints_non_finite(err.msg));
    sc.omega_e = 0.24;
    sc.f_m = HUGE_VAL;
    assert_int_equal(td_scaling_check(&sc, &p, &err), TD_ERR_INVALID);
    assert_string_equal(err.key, "operating.torque_pinion_nm");
    assert_false(prints_non_finite(err.msg));
}

/* The validity of a response, by hand for Table 1: the tooth thickness at
 * the pitch circle of standard gears is pi m / 2 = 3.927 mm, 5 % of it
 * 196.3 um, 9.82 half backlashes of 20 um beyond contact; a DTE above
 * 3.927 mm needs a backlash wider than a tooth. */
static void validity_of_a_response(void **state)
{
    (void)state;
    td_model m = table1_model(64, 200);
    char why[TD_VALIDITY_MAX];
    const double s = M_PI * 2.5 / 2.0 * 1e-3, lim = 0.05 * s / 20e-6;
    assert_true(td_model_validity(&m, -0.5, 1.3, why, sizeof why));
    assert_string_equal(why, "");
    assert_true(td_model_validity(&m, -1.0 - 0.99 * lim, 1.0 + 0.99 * lim, why, sizeof why));
    assert_false(td_model_validity(&m, 0.0, 1.0 + 1.01 * lim, why, sizeof why));
    assert_non_null(strstr(why, "drive side"));
    assert_false(td_model_validity(&m, -1.0 - 1.01 * lim, 0.0, why, sizeof why));
    assert_non_null(strstr(why, "back side"));
    td_model_free(&m);
    /* a half backlash of 5 mm: free flight at x = 0.9 is a DTE of 4.5 mm */
    td_params p;
    td_params_default(&p);
    p.backlash_um = 5000.0;
    td_error err;
    assert_int_equal(td_model_build(&m, &p, NULL, NULL, &err), TD_OK);
    assert_true(td_model_validity(&m, -0.7, 0.7, why, sizeof why));
    assert_false(td_model_validity(&m, -0.5, 0.9, why, sizeof why));
    assert_non_null(strstr(why, "wider than a tooth"));
    td_model_free(&m);
    /* a run carries it: a face width of 1 um deflects the teeth by some 160 mm */
    td_params_default(&p);
    p.face_width_mm = 0.001;
    p.periods = 50;
    p.steady_periods = 10;
    assert_int_equal(td_model_build(&m, &p, NULL, NULL, &err), TD_OK);
    td_run_result r;
    assert_int_equal(td_model_run(&m, &r, NULL, &err), TD_OK);
    assert_false(r.valid);
    assert_non_null(strstr(r.validity, "deflect"));
    td_run_result_free(&r);
    td_model_free(&m);
}

/* ---- Kahraman and Singh (1991): an integration written here ----
 *
 * x'' + 2 zeta x' + k(t) f(x) = F_m + sum_r F_r (r W)^2 cos(r W t), k(t) = 1 + sum_r a_r cos(r W t),
 * f the dead zone of half width 1. Classical RK4 with a fixed step of T / KS_STEPS; a step across
 * x = +-1 is cut at the crossing (its length found by bisection, each trial an RK4 step from the
 * step's start in the old mode) and the rest taken in the new mode; the turning points v = 0 are
 * found the same way for the extremes. Nothing of tribodyn's integrator or forcing is used. */
#define KS_STEPS 4000

typedef struct {
    double zeta, fm, w, a[3], f[3];
    int mode; /* +1 contact, 0 free flight, -1 back contact */
} ks_case;

static void ks_rhs(const ks_case *c, double t, const double *y, double *d)
{
    double k = 1.0, force = c->fm;
    for (int r = 1; r <= 3; r++) {
        double ph = r * c->w * t;
        k += c->a[r - 1] * cos(ph);
        force += c->f[r - 1] * (r * c->w) * (r * c->w) * cos(ph);
    }
    double fx = c->mode > 0 ? y[0] - 1.0 : (c->mode < 0 ? y[0] + 1.0 : 0.0);
    d[0] = y[1];
    d[1] = force - 2.0 * c->zeta * y[1] - k * fx;
}

static void ks_rk4(const ks_case *c, double t, const double *y, double h, double *out)
{
    double k1[2], k2[2], k3[2], k4[2], yt[2];
    ks_rhs(c, t, y, k1);
    for (int i = 0; i < 2; i++)
        yt[i] = y[i] + 0.5 * h * k1[i];
    ks_rhs(c, t + 0.5 * h, yt, k2);
    for (int i = 0; i < 2; i++)
        yt[i] = y[i] + 0.5 * h * k2[i];
    ks_rhs(c, t + 0.5 * h, yt, k3);
    for (int i = 0; i < 2; i++)
        yt[i] = y[i] + h * k3[i];
    ks_rhs(c, t + h, yt, k4);
    for (int i = 0; i < 2; i++)
        out[i] = y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

static int ks_mode_of(double x)
{
    return x > 1.0 ? 1 : (x < -1.0 ? -1 : 0);
}

/* The largest h' in (0, h] over which `same` holds for the RK4 step from (t, y): bisection to rounding. */
static double ks_cut(const ks_case *c, double t, const double *y, double h, int what, double *out)
{
    double lo = 0.0, hi = h, ys[2];
    for (int it = 0; it < 200 && hi - lo > 1e-15 * (1.0 + t); it++) {
        double m = 0.5 * (lo + hi);
        ks_rk4(c, t, y, m, ys);
        bool same = what == 0 ? ks_mode_of(ys[0]) == c->mode : (ys[1] > 0.0) == (y[1] > 0.0);
        if (same)
            lo = m;
        else
            hi = m;
    }
    ks_rk4(c, t, y, hi, out);
    return hi;
}

typedef struct {
    double mean, max, min, px, pv; /* over the last period; the Poincare point at its start */
} ks_result;

static ks_result ks_integrate(ks_case c, int periods)
{
    const double T = 2.0 * M_PI / c.w, h = T / KS_STEPS;
    double y[2] = {0.0, 0.0}, t = 0.0, sum = 0.0;
    ks_result res = {0.0, -HUGE_VAL, HUGE_VAL, 0.0, 0.0};
    c.mode = ks_mode_of(0.0);
    for (int p = 0; p < periods; p++) {
        bool last = p == periods - 1;
        if (last) {
            res.px = y[0];
            res.pv = y[1];
        }
        for (int i = 0; i < KS_STEPS; i++) {
            double t1 = p * T + (i + 1) * h, x_prev = y[0];
            while (t1 - t > 1e-13 * T) {
                double y1[2], part = t1 - t;
                ks_rk4(&c, t, y, part, y1);
                if (ks_mode_of(y1[0]) != c.mode) {
                    part = ks_cut(&c, t, y, part, 0, y1);
                    c.mode = c.mode == 0 ? (y1[0] > 0.0 ? 1 : -1) : 0;
                } else if (last && (y1[1] > 0.0) != (y[1] > 0.0)) {
                    part = ks_cut(&c, t, y, part, 1, y1); /* a turning point */
                    res.max = fmax(res.max, y1[0]);
                    res.min = fmin(res.min, y1[0]);
                }
                t += part;
                y[0] = y1[0];
                y[1] = y1[1];
            }
            t = t1;
            if (last) {
                sum += 0.5 * (x_prev + y[0]); /* trapezoid rule over the period */
                res.max = fmax(res.max, y[0]);
                res.min = fmin(res.min, y[0]);
            }
        }
    }
    res.mean = sum / KS_STEPS;
    return res;
}

static void kahraman_singh_1991_against_an_independent_integration(void **state)
{
    (void)state;
    char path[4096];
    td_params p;
    td_error err;
    if (td_preset_load(td_source_path("presets/kahraman-singh-1991.ini", path, sizeof path), &p, NULL, &err) != TD_OK)
        fail_msg("%s", err.msg);
    /* the preset states the paper's case */
    assert_true(p.osc_enabled);
    assert_int_equal(p.osc_harmonics, 3);
    assert_int_equal(p.osc_ste_count, 3);
    const ks_case c = {.zeta = p.osc_zeta, .fm = p.osc_f_m, .w = p.osc_omega,
                       .a = {p.osc_stiffness_harmonics[0], p.osc_stiffness_harmonics[1], p.osc_stiffness_harmonics[2]},
                       .f = {p.osc_ste_harmonics[0], p.osc_ste_harmonics[1], p.osc_ste_harmonics[2]}};
    assert_true(c.zeta == 0.05 && c.fm == 0.1 && c.w == 0.5 && c.a[0] == -0.2 && c.a[1] == -0.1 &&
                c.a[2] == -0.05 && c.f[0] == 0.01 && c.f[1] == 0.004 && c.f[2] == 0.002);
    assert_true(p.osc_f_a == 0.0 && p.osc_f_e == 0.0 && p.osc_phases == 0 && p.osc_ste_phase_count == 0);
    assert_int_equal(p.periods, 80);

    ks_result ind = ks_integrate(c, 80);
    /* tribodyn at the preset, its own tolerances */
    td_model m;
    if (td_model_build(&m, &p, NULL, NULL, &err) != TD_OK)
        fail_msg("%s", err.msg);
    td_run_result r;
    if (td_model_run(&m, &r, NULL, &err) != TD_OK)
        fail_msg("%s", err.msg);
    const td_steady *s = &r.steady;
    const double px = r.rec.px[79], pv = r.rec.pv[79];
    printf("# Kahraman & Singh 1991      mean x       max x        min x        P(79T) x     P(79T) v\n");
    printf("# tribodyn              %12.9f %12.9f %12.9f %12.9f %12.9f\n", s->mean_x, s->max_x, s->min_x, px, pv);
    printf("# RK4 in the test       %12.9f %12.9f %12.9f %12.9f %12.9f\n", ind.mean, ind.max, ind.min, ind.px,
           ind.pv);
    printf("# reference             %12.6f %12.6f %12.6f %12.6f %12.6f\n", 1.092864, 1.242393, 0.951038, 1.038253,
           0.088574);
    printf("# tribodyn - RK4        %12.3g %12.3g %12.3g %12.3g %12.3g\n", s->mean_x - ind.mean, s->max_x - ind.max,
           s->min_x - ind.min, px - ind.px, pv - ind.pv);
    /* the period-1 single-sided response of the paper */
    assert_int_equal(s->period, 1);
    assert_int_equal(s->regime, TD_REGIME_SINGLE_SIDED);
    assert_true(ind.min < 1.0 && ind.max > 1.0);
    /* tribodyn (rtol 1e-8) against the independent integration: 1.6e-8 at most when written */
    assert_true(fabs(s->mean_x - ind.mean) < 5e-8);
    assert_true(fabs(s->max_x - ind.max) < 5e-8);
    assert_true(fabs(s->min_x - ind.min) < 5e-8);
    assert_true(fabs(px - ind.px) < 5e-8);
    assert_true(fabs(pv - ind.pv) < 5e-8);
    /* both against the published values, given to 6 decimals */
    const double ref[5] = {1.092864, 1.242393, 0.951038, 1.038253, 0.088574};
    const double got[2][5] = {{s->mean_x, s->max_x, s->min_x, px, pv}, {ind.mean, ind.max, ind.min, ind.px, ind.pv}};
    for (int q = 0; q < 2; q++)
        for (int i = 0; i < 5; i++)
            assert_true(fabs(got[q][i] - ref[i]) <= 5e-7);
    td_run_result_free(&r);
    td_model_free(&m);
}

/* The first transmission-error harmonic at phase -90 degrees is the f_e term, bit for bit, with either
 * integrator; an oscillator preset and a gear preset alike. */
static void ste_harmonic_restates_f_e(void **state)
{
    (void)state;
    for (int gear = 0; gear < 2; gear++)
        for (int arkode = 0; arkode < 2; arkode++) {
            td_params a, b;
            td_params_default(&a);
            a.periods = 40;
            a.steady_periods = 10;
            a.integrator = arkode ? TD_INTEGRATOR_ARKODE : TD_INTEGRATOR_DP45;
            if (!gear) {
                a.osc_enabled = true;
                a.osc_f_e = 0.1;
                a.osc_f_a = 0.0;
            }
            b = a;
            if (gear) {
                b.ste_amplitude_um = 0.0;
                b.ste_harmonic_count = b.ste_phase_count = 1;
                b.ste_harmonics_um[0] = a.ste_amplitude_um;
                b.ste_phases_deg[0] = -90.0;
            } else {
                b.osc_f_e = 0.0;
                b.osc_ste_count = b.osc_ste_phase_count = 1;
                b.osc_ste_harmonics[0] = 0.1;
                b.osc_ste_phases_deg[0] = -90.0;
            }
            td_model ma, mb;
            td_run_result ra, rb;
            td_error err;
            assert_int_equal(td_model_build(&ma, &a, NULL, NULL, &err), TD_OK);
            assert_int_equal(td_model_build(&mb, &b, NULL, NULL, &err), TD_OK);
            assert_int_equal(td_model_run(&ma, &ra, NULL, &err), TD_OK);
            assert_int_equal(td_model_run(&mb, &rb, NULL, &err), TD_OK);
            assert_int_equal(ra.rec.samples, rb.rec.samples);
            assert_memory_equal(ra.rec.x, rb.rec.x, (size_t)ra.rec.samples * sizeof *ra.rec.x);
            assert_memory_equal(ra.rec.v, rb.rec.v, (size_t)ra.rec.samples * sizeof *ra.rec.v);
            assert_true(ra.steady.pp_x == rb.steady.pp_x && ra.steady.pp_x > 0.0);
            td_run_result_free(&ra);
            td_run_result_free(&rb);
            td_model_free(&ma);
            td_model_free(&mb);
        }
}

/* The gear pair's harmonics in um become the scaling's F_r = e_r / b, their phases as given. */
static void gear_ste_harmonics_scale_by_the_backlash(void **state)
{
    (void)state;
    td_params p;
    td_params_default(&p);
    p.ste_harmonic_count = 2;
    p.ste_harmonics_um[0] = 10.0;
    p.ste_harmonics_um[1] = -4.0;
    p.ste_phase_count = 2;
    p.ste_phases_deg[0] = 30.0;
    p.ste_phases_deg[1] = 270.0;
    td_model m;
    td_error err;
    assert_int_equal(td_model_build(&m, &p, NULL, NULL, &err), TD_OK);
    assert_int_equal(m.scaling.ste_count, 2);
    assert_true(m.scaling.ste_f[0] == 10.0 / 20.0 && m.scaling.ste_f[1] == -4.0 / 20.0);
    assert_true(m.scaling.ste_phase_deg[0] == 30.0 && m.scaling.ste_phase_deg[1] == 270.0);
    assert_true(m.scaling.f_e == 1.5); /* e~ = 30 um stays */
    /* the Fourier coefficients: w^2 F_1 cos 30 deg, and the second at 270 deg exactly a sine */
    double as, ac, c[TD_OSC_MAX_HARMONICS], sn[TD_OSC_MAX_HARMONICS];
    int higher = td_forcing_coefficients(&m.scaling, &as, &ac, c, sn);
    const double w2 = m.scaling.omega_e * m.scaling.omega_e;
    assert_int_equal(higher, 1);
    assert_true(fabs(ac - 0.5 * w2 * cos(M_PI / 6.0)) < 1e-15);
    assert_true(fabs(as - (1.5 * w2 - 0.5 * w2 * sin(M_PI / 6.0))) < 1e-15);
    assert_true(c[0] == 0.0 && sn[0] == -0.2 * 4.0 * w2); /* -F_2 (2 w)^2 sin 270 deg */
    td_model_free(&m);
}

/* Linear limit with three transmission-error harmonics at phases: always in contact, constant stiffness,
 * the steady response is the sum of the harmonics' forced responses,
 * x = 1 + F_m + sum_r F_r (r w)^2 / |1 - (r w)^2 + 2 i zeta r w| cos(r w t + phi_r - psi_r). */
static void ste_harmonics_linear_limit(void **state)
{
    (void)state;
    const double zeta = 0.05, fm = 3.0, w = 0.37;
    const double F[3] = {0.05, 0.02, 0.01}, phi_deg[3] = {10.0, -40.0, 75.0};
    for (int arkode = 0; arkode < 2; arkode++) {
        td_cycle cy;
        td_error err;
        assert_int_equal(td_cycle_constant(&cy, 1.0, 2.0 * zeta, &err), TD_OK);
        td_scaling sc = plain_scaling(fm, 0.0, w);
        sc.ste_count = 3;
        for (int r = 0; r < 3; r++) {
            sc.ste_f[r] = F[r];
            sc.ste_phase_deg[r] = phi_deg[r];
        }
        td_run_opts o = opts(150, 32, 1.0 + fm, 0.0);
        o.integrator = arkode ? TD_INTEGRATOR_ARKODE : TD_INTEGRATOR_DP45;
        td_record rec;
        if (td_dynamics_run(&cy, &sc, &o, &rec, NULL, &err) != TD_OK)
            fail_msg("%s", err.msg);
        double worst = 0.0;
        for (int i = rec.samples - 32 * 20; i < rec.samples; i++) {
            double t = rec.t[i], x = 1.0 + fm;
            for (int r = 1; r <= 3; r++) {
                double rw = r * w, amp = F[r - 1] * rw * rw / hypot(1.0 - rw * rw, 2.0 * zeta * rw);
                double psi = atan2(2.0 * zeta * rw, 1.0 - rw * rw);
                x += amp * cos(rw * t + phi_deg[r - 1] * M_PI / 180.0 - psi);
            }
            worst = fmax(worst, fabs(rec.x[i] - x));
        }
        printf("# %s, linear limit with 3 STE harmonics: worst deviation %.3g\n", arkode ? "ARKODE" : "DP45", worst);
        assert_true(worst < 1e-7);
        td_record_free(&rec);
        td_cycle_free(&cy);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(linear_limit_matches_forced_response),
        cmocka_unit_test(free_flight_is_the_closed_form),
        cmocka_unit_test(table1_conventional_is_period_one),
        cmocka_unit_test(momentum_balance_over_a_steady_period),
        cmocka_unit_test(tolerance_convergence),
        cmocka_unit_test(cancellation_leaves_nothing),
        cmocka_unit_test(bad_options_are_refused),
        cmocka_unit_test(dp45_matches_arkode),
        cmocka_unit_test(dp45_cancellation_and_bad_input),
        cmocka_unit_test(dp45_free_flight_and_linear_limit),
        cmocka_unit_test(records_that_cannot_be_held_are_refused),
        cmocka_unit_test(a_response_that_overflows_names_the_key),
        cmocka_unit_test(a_scaling_that_cannot_be_formed_names_a_key),
        cmocka_unit_test(validity_of_a_response),
        cmocka_unit_test(kahraman_singh_1991_against_an_independent_integration),
        cmocka_unit_test(ste_harmonic_restates_f_e),
        cmocka_unit_test(ste_harmonics_linear_limit),
        cmocka_unit_test(gear_ste_harmonics_scale_by_the_backlash),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
