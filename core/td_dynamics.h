/* Integration of the dimensionless gear equation (td_cycle.h) with SUNDIALS
 * ARKODE ERKStep, Dormand-Prince 5(4), or with tribodyn's own
 * implementation of the same method for this 2-variable system (td_stepper
 * below: the ARKODE per-step overhead dominates on so small a system, and
 * sweeps integrate millions of steps).
 *
 * The right-hand side is kept smooth inside every step: the contact mode
 * (tooth contact x > 1, free flight, back contact x < -1) and the cycle zone
 * (number of pairs in contact) are held fixed while ARKODE integrates, the
 * crossings x = +-1 are located by ARKODE's root finding, the zone changes
 * are known instants where the integration is stopped exactly (tstop), and
 * at each of these the integrator is restarted in the new mode or zone.
 * Output is sampled at a fixed rate from the dense output; Poincare points
 * are taken exactly at the mesh period instants t_k = t0 + 2 pi k / w_e. */
#ifndef TD_DYNAMICS_H
#define TD_DYNAMICS_H

#include <math.h>
#include <stdbool.h>

#include "td_cycle.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    double rtol, atol;
    int periods;             /* mesh periods to integrate */
    int samples_per_period;  /* 0: no sampled output (Poincare points only) */
    double x0, v0;           /* initial state (the paper: 0, 0) */
    double t0;               /* start time; Poincare points at t0 + k T (a multiple of T keeps them on
                              * the mesh period instants 2 pi k / w_e, as a continued sweep does) */
    td_integrator integrator;/* ARKODE: SUNDIALS ARKODE; AUTO and DP45: td_stepper */
} td_run_opts;

typedef struct {
    long steps;              /* accepted steps */
    long attempts;           /* step attempts, accepted or not */
    long error_fails;        /* steps rejected by the error test */
    long rhs_evals;
    long contact_events;     /* located crossings of x = +-1 */
    long zone_changes;       /* restarts at stiffness jumps */
    double h_min, h_max;     /* smallest and largest accepted step (dimensionless time) */
} td_run_stats;

typedef struct {
    int samples;             /* periods * samples_per_period + 1, or 0 */
    double *t, *x, *v, *a;   /* dimensionless time, displacement, velocity, acceleration */
    double *k;               /* dimensionless stiffness at the sample */
    signed char *mode;       /* +1 tooth contact, 0 separated, -1 back contact */
    int poincare;            /* periods + 1 points, at t_k = t0 + k T */
    double *px, *pv;
    int *crossings;          /* per mesh period k (0-based): [2k] crossings of x = 1, [2k+1] of x = -1 */
    double *mode_time;       /* per mesh period k: time in [3k] free flight (|x| < 1), [3k+1] tooth
                              * contact (x > 1), [3k+2] back contact (x < -1), from the located events */
    double *x_max, *x_min;   /* per mesh period k: the extremes of x over [t_k, t_k+1], from the
                              * integrator's dense output (the turning points v = 0 located in each
                              * step, and x at t_k and t_k+1), not from the samples */
    double period_T;         /* mesh period, dimensionless: 2 pi / w_e */
    double t_end, x_end, v_end;
    td_run_stats stats;
    double run_ms;
} td_record;

void td_run_opts_default(td_run_opts *o, const td_params *p);

/* Most bytes the sampled records of one run may take (2 GiB): a request
 * beyond it is refused before anything is allocated, with the count, rather
 * than left to fail in malloc or, with the kernel's overcommit, to fill
 * the machine's memory page by page. */
#define TD_RECORD_MAX_BYTES 2147483648.0

/* Bytes of the record of `periods` mesh periods with `samples_per_period`
 * samples each (the samples' t, x, v, a, k and mode; the Poincare points,
 * crossings and mode times per period). In double: no overflow. */
double td_record_bytes(double periods, double samples_per_period);

/* TD_ERR_INVALID when that record is over TD_RECORD_MAX_BYTES; the
 * message gives the samples, the bytes and what to change, by the names
 * the caller's user knows them (periods_name, samples_name: "solver.periods
 * or --periods", "--sampled"). Blames solver.periods or
 * solver.samples_per_period, whichever is further above its default. */
td_status td_dynamics_check_memory(long periods, int samples_per_period, const char *periods_name,
                                   const char *samples_name, td_error *err);

/* Most integration steps a run may need at least (about 20 s of work):
 * beyond it a request is refused rather than left to run for hours. */
#define TD_DYNAMICS_MAX_STEPS 1e8

/* Refuses `periods` mesh periods at omega_e when they need more than
 * TD_DYNAMICS_MAX_STEPS steps: no step is longer than a tenth of a natural
 * period, so a quasi-static case (omega_e << 1) needs 10 / omega_e steps
 * per mesh period however smooth it is. */
td_status td_dynamics_check_work(double omega_e, long periods, td_error *err);

/* Integrates from (x0, v0) at t0 over opts->periods mesh periods. On
 * failure (integrator error, cancellation) rec holds nothing (freed). */
td_status td_dynamics_run(const td_cycle *cy, const td_scaling *sc, const td_run_opts *opts,
                          td_record *rec, const td_progress *progress, td_error *err);

void td_record_free(td_record *rec);

/* The backlash function of Eq. (8): x - 1, 0 or x + 1. */
double td_backlash(double x);

/* The contact mode of state (x, v): +1 tooth contact, 0 free flight, -1
 * back contact; on a boundary, the side the velocity leads to. */
int td_contact_mode(double x, double v);

/* ---- td_stepper: Dormand-Prince 5(4) for x'' + c x' + k f(x) = F(t) ----
 *
 * The same method as ARKODE's ARKODE_DORMAND_PRINCE_7_4_5 (ode45's), the
 * same error test (weighted RMS norm of the embedded error estimate,
 * weights 1/(rtol |y| + atol), a step is accepted when the norm is at most
 * 1) and the same events: the contact mode and the cycle zone are held
 * fixed during a step; a crossing of x = +-1 is located on the step's
 * continuous extension (Hairer's 4th-order dense output of DOPRI5), also a
 * grazing one where x leaves and re-enters within one step (the extremum of
 * x inside the step is checked), and the step ends there; the zone changes
 * are stop times. The step size controller is Hairer's PI controller of
 * DOPRI5 (beta = 0.04, safety 0.9, growth 0.2 .. 10 per step).
 *
 * With `tangents` = 1 or 2 it also integrates that many tangent vectors of
 * the variational equation d' = J d, J = [[0, 1], [-k f'(x), -c]], f' = 1 in
 * contact and 0 in free flight, in the error test too. f is continuous at
 * x = +-1, so the saltation matrix of a contact event is the identity and
 * the tangents pass the events unchanged (the same holds at the zone
 * changes, which are fixed instants).
 *
 * Plain data, no allocation: a td_stepper lives on the caller's stack. */
#define TD_STEPPER_MAX_DIM 6

typedef struct {
    const td_cycle *cy;
    const td_scaling *sc;
    int n;                      /* 2 + 2 * tangents */
    double rtol, atol, h_max;
    double T, inv_T, w, amp_sin, amp_cos;
    /* transmission-error harmonics r = 2 .. harmonics + 1 of the forcing (the first is in amp_sin
     * and amp_cos): force += harm_cos[r-2] cos(r phase) + harm_sin[r-2] sin(r phase) */
    int harmonics;
    double harm_cos[TD_OSC_MAX_HARMONICS], harm_sin[TD_OSC_MAX_HARMONICS];
    bool sin_only;              /* amp_cos = 0 and no harmonics: the forcing is f_m + amp_sin sin */
    bool wrap;                  /* one smooth periodic zone: the phase wraps, no restart per period */
    /* the current point; the next step starts here */
    double t, y[TD_STEPPER_MAX_DIM], f[TD_STEPPER_MAX_DIM];
    int mode;                   /* during the last interval; +1 contact, 0 free, -1 back contact */
    int zone;
    double t_zone, tau_zone, t_zone_next, tau_edge;
    double h;                   /* step to try next */
    double log_err_old;         /* ln max(previous error norm, 1e-4), for the PI controller */
    /* the last interval [t_prev, t]: the dense output of a step of length h_dense from t_prev */
    double t_prev, h_dense, dense[5][TD_STEPPER_MAX_DIM];
    /* what happens at t before the next step: a contact event (boundary +1 for x = 1, -1 for
     * x = -1, 0 for none, and the mode after it) and/or a zone change */
    int pending_boundary, pending_mode;
    bool pending_zone;
    int stuck;                  /* consecutive events without progress */
    td_run_stats stats;
} td_stepper;

/* Starts at t0 in state y0 (n = 2 + 2 tangents values). */
td_status td_stepper_init(td_stepper *s, const td_cycle *cy, const td_scaling *sc, double rtol, double atol,
                          int tangents, double t0, const double *y0, td_error *err);

/* One accepted step from s->t, never past t_stop (a step that reaches it
 * lands on it exactly); after it [s->t_prev, s->t] has a dense output. */
td_status td_stepper_step(td_stepper *s, double t_stop, td_error *err);

/* The state at t in the last interval (from the dense output). */
void td_stepper_dense(const td_stepper *s, double t, double *y);

/* Replaces the state at s->t (after pending events are applied), e.g. the
 * tangents renormalised; the derivative there is recomputed. */
void td_stepper_set_state(td_stepper *s, const double *y);

/* x'' at (t, x, v) in the mode of the last interval; *k the stiffness. */
double td_stepper_acceleration(const td_stepper *s, double t, double x, double v, double *k);

/* Most turning points td_stepper_turns reports for one interval. */
#define TD_STEPPER_MAX_TURNS 4

/* The turning points of x in the last interval (t_prev, t]: the roots of
 * v on the dense output, each located as the contact events are (to
 * rounding), in TD_STEPPER_MAX_TURNS equal parts of the interval so that
 * two roots close together are both seen; a root at the end (v = 0 there,
 * or located within rounding of it) is the end point. Their times and x
 * values; the count returned. With the ends of a window they give the
 * extremes of x over it: x is C1 (f is continuous), so an interior
 * extreme has v = 0. */
int td_stepper_turns(const td_stepper *s, double *t, double *x);

/* false when v cannot vanish inside the last interval, from the dense
 * output's coefficients alone: v(theta) = d0 + theta d1 + theta (1 - theta)
 * (d2 + theta (d3 + (1 - theta) d4)) departs from the chord d0 + theta d1 by
 * at most B = (|d2| + |d3| + |d4|) / 4 on the whole step, so on [0, theta]
 * (theta < 1 after an event) v keeps the sign of its ends when they share
 * it and |v| exceeds 2 B at both. Inline: it runs after every step, and
 * td_stepper_turns only near a turning point. */
static inline bool td_stepper_may_turn(const td_stepper *s)
{
    double v0 = s->dense[0][1], v1 = s->y[1];
    if ((v0 < 0.0) != (v1 < 0.0) || v0 == 0.0 || v1 == 0.0)
        return true;
    double bound = 0.5 * (fabs(s->dense[2][1]) + fabs(s->dense[3][1]) + fabs(s->dense[4][1]));
    return fabs(v0) <= bound || fabs(v1) <= bound;
}

/* The forcing of sc as Fourier coefficients in the phase theta = w_e t:
 * F_m + a_sin sin(theta) + a_cos cos(theta) + sum_{r >= 2} (c[r-2] cos(r theta)
 * + s[r-2] sin(r theta)). The f_e and f_a terms and the first
 * transmission-error harmonic make the first; returns the count of higher
 * ones (0 .. TD_OSC_MAX_HARMONICS - 1). A phase that is a multiple of 90
 * degrees gives exact zeros and ones, so that a harmonic that restates the
 * f_e term (F_1 = f_e, phi_1 = -90) reproduces it bit for bit. */
int td_forcing_coefficients(const td_scaling *sc, double *a_sin, double *a_cos, double *c, double *s);

/* force plus the higher harmonics of td_forcing_coefficients (n of them,
 * c and s) at the phase whose cosine and sine are cs and sn: cos and sin of
 * r theta by the Chebyshev recurrence, no further trigonometry. Inline: it
 * runs at every stage of every step. */
static inline double td_forcing_add_harmonics(double force, int n, const double *c, const double *s, double cs,
                                              double sn)
{
    double c_prev = 1.0, s_prev = 0.0, c_r = cs, s_r = sn;
    for (int r = 0; r < n; r++) {
        double c_next = 2.0 * cs * c_r - c_prev, s_next = 2.0 * cs * s_r - s_prev;
        force += c[r] * c_next + s[r] * s_next;
        c_prev = c_r;
        s_prev = s_r;
        c_r = c_next;
        s_r = s_next;
    }
    return force;
}

#ifdef __cplusplus
}
#endif

#endif
