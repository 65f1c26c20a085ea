/* Analysis of a dynamics record: steady-state statistics, period detection
 * from the Poincare sequence, settling time, the first overshoot and the
 * impact regime (docs/model.md section 7). */
#ifndef TD_ANALYSIS_H
#define TD_ANALYSIS_H

#include "td_dynamics.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TD_MAX_PERIOD 16

/* Settling, as a reader would define it: the motion has settled from the
 * first time t_s after which |x(t) - x(t - p T)| stays below
 * TD_SETTLING_TOL for the rest of the run (T the mesh period, p the
 * detected period, 1 when none is found). The tolerance is absolute, in
 * units of the half backlash b (20 nm for Table 1): the same number for
 * every model and every value of a sweep, so that settling times compare
 * like with like (docs/model.md section 7 says why). A motion that keeps
 * within it for fewer than TD_SETTLING_HOLD_PERIODS mesh periods (and two
 * orbits) at the end of the run has not settled: a chaotic motion passes
 * close to itself now and then. */
#define TD_SETTLING_TOL 1e-3
#define TD_SETTLING_HOLD_PERIODS 10

typedef enum { TD_REGIME_NO_IMPACT = 0, TD_REGIME_SINGLE_SIDED, TD_REGIME_DOUBLE_SIDED } td_regime;

typedef struct {
    int steady_periods;      /* trailing mesh periods analysed */
    int first_sample;        /* first sample of that window (or -1 without samples) */
    double mean_x, rms_x;    /* rms_x: of x - mean_x, the fluctuation */
    double pp_x, min_x, max_x;
    double mean_v, rms_v, rms_a;
    int period;              /* 1 .. TD_MAX_PERIOD, 0 = none found */
    int settling_lag;        /* the p of the settling test: period, or 1 when none was found */
    double settling_periods; /* t_s of td_settling_time in mesh periods from the start of the
                              * record (fractional); NaN = not settled, or no samples */
    int settling_poincare;   /* td_settling_poincare of the record's Poincare points; -1 = not settled */
    double first_peak_x;     /* the first local maximum of x (td_first_peak); NaN = none */
    double first_peak_periods; /* its time in mesh periods from the start of the record */
    td_regime regime;
} td_steady;

/* steady_periods is clamped to the record's periods. */
td_status td_analyse(const td_record *rec, int steady_periods, td_steady *out, td_error *err);

/* Smallest p in 1..max_period for which the last n points repeat with
 * period p: every |P_i - P_{i-p}| (scaled by sx, sv) below tol. 0 if none. */
int td_detect_period(const double *px, const double *pv, int n, double sx, double sv,
                     double tol, int max_period);

/* The settling time of a sampled record, in mesh periods from its start:
 * the first t_s >= lag after which |x(t) - x(t - lag T)| < tol up to the
 * end. Between samples x is the cubic Hermite interpolant of the sampled
 * x and v (the integrator's dense output agrees with it to O(h^4)), so an
 * excursion between two samples is seen and t_s is not tied to the
 * sample grid. NaN when the record has no samples or fewer than two lags,
 * when the last sample is outside the tolerance, or when the tolerance
 * holds for less than max(TD_SETTLING_HOLD_PERIODS, 2 lag) periods at the
 * end. lag >= 1. */
double td_settling_time(const td_record *rec, int lag, double tol);

/* The same definition on a Poincare sequence (one point per mesh period,
 * what a sweep's transient records): the first k >= lag such that
 * |x_j - x_{j-lag}| < tol for every j >= k; -1 when the last point is
 * outside or the tolerance holds for fewer than
 * max(TD_SETTLING_HOLD_PERIODS, 2 lag) points at the end. */
int td_settling_poincare(const double *px, int n, int lag, double tol);

/* The first local maximum of x after the start: the first sample interval
 * where v goes from > 0 to <= 0, located on the quintic Hermite
 * interpolant of x, v and a (v = 0 by bisection). Its value and time in
 * mesh periods from the start of the record; false (and NaN) if x never
 * turns down. */
bool td_first_peak(const td_record *rec, double *x, double *periods);

const char *td_regime_name(td_regime r);

#ifdef __cplusplus
}
#endif

#endif
