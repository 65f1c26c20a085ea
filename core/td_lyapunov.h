/* Lyapunov exponents of the dimensionless gear (or oscillator) equation by
 * Benettin's method: the state and one or two tangent vectors of the
 * variational equation are integrated together (td_stepper, the tangents
 * in its error test), and at every mesh period the tangents are
 * renormalised (Gram-Schmidt for two); the exponents are the mean
 * logarithmic growth per unit dimensionless time (docs/model.md section 10).
 *
 * For the 2-D system the two exponents add up to the time mean of the
 * trace of the Jacobian, -c (tau), whatever the orbit: -2 zeta for the
 * oscillator, -mean(c) of the cycle for the gear pair. */
#ifndef TD_LYAPUNOV_H
#define TD_LYAPUNOV_H

#include "td_dynamics.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    double rtol, atol;
    double x0, v0, t0;       /* start, normally on the attractor (after a transient); t0 a multiple of T */
    int periods;             /* mesh periods averaged (one renormalisation each) */
    int skip_periods;        /* periods integrated before averaging, to align the tangents */
    int exponents;           /* 1: the largest; 2: both */
} td_lyapunov_opts;

typedef struct {
    int exponents;
    double lambda[2];        /* per unit dimensionless time (omega_n t), lambda[0] >= lambda[1] */
    double per_period[2];    /* lambda times the mesh period: log growth per period */
    double sum;              /* lambda[0] + lambda[1] (two exponents; else NaN) */
    double mean_damping;     /* cycle mean of c: the sum must equal -mean_damping */
    int periods;
    double *running;         /* [periods] running estimate of lambda[0] after each averaged period */
    double x_end, v_end, t_end;
    td_run_stats stats;
} td_lyapunov_result;

/* rtol, atol of p; 100 periods, 10 skipped, one exponent, from rest. */
void td_lyapunov_opts_default(td_lyapunov_opts *o, const td_params *p);

td_status td_lyapunov(const td_cycle *cy, const td_scaling *sc, const td_lyapunov_opts *o, td_lyapunov_result *r,
                      const td_progress *progress, td_error *err);
void td_lyapunov_result_free(td_lyapunov_result *r);

#ifdef __cplusplus
}
#endif

#endif
