/* td_stepper: tribodyn's Dormand-Prince 5(4) for the 2-variable backlash
 * oscillator, with the contact and zone events of the ARKODE path and its
 * error control (docs/model.md 10.2). td_dynamics_run uses it by default;
 * sweeps, basins and Lyapunov exponents step it directly. */
#include "td_dynamics.h"

#include <float.h>
#include <math.h>
#include <stdbool.h>
#include <string.h>

/* Dormand and Prince (1980), as in Hairer, Norsett and Wanner, Solving ODEs I, and ARKODE */
static const double C2 = 1.0 / 5, C3 = 3.0 / 10, C4 = 4.0 / 5, C5 = 8.0 / 9;
static const double A21 = 1.0 / 5;
static const double A31 = 3.0 / 40, A32 = 9.0 / 40;
static const double A41 = 44.0 / 45, A42 = -56.0 / 15, A43 = 32.0 / 9;
static const double A51 = 19372.0 / 6561, A52 = -25360.0 / 2187, A53 = 64448.0 / 6561, A54 = -212.0 / 729;
static const double A61 = 9017.0 / 3168, A62 = -355.0 / 33, A63 = 46732.0 / 5247, A64 = 49.0 / 176,
                    A65 = -5103.0 / 18656;
static const double A71 = 35.0 / 384, A73 = 500.0 / 1113, A74 = 125.0 / 192, A75 = -2187.0 / 6784,
                    A76 = 11.0 / 84;
/* error estimate: the 5th-order weights minus the embedded 4th-order ones */
static const double E1 = 71.0 / 57600, E3 = -71.0 / 16695, E4 = 71.0 / 1920, E5 = -17253.0 / 339200,
                    E6 = 22.0 / 525, E7 = -1.0 / 40;
#define LOG_1E_4 (-9.210340371976184) /* ln 1e-4 */
/* Hairer's continuous extension of order 4 (DOPRI5's contd5) */
static const double D1 = -12715105075.0 / 11282082432, D3 = 87487479700.0 / 32700410799,
                    D4 = -10690763975.0 / 1880347072, D5 = 701980252875.0 / 199316789632,
                    D6 = -1453857185.0 / 822651844, D7 = 69997945.0 / 29380423;

/* The time-dependent coefficients at t: stiffness, damping and forcing. */
typedef struct {
    double k, c, force;
} stage_coeffs;

/* sin and cos of 2 pi u, accurate to rounding for any u: the reduction is
 * exact in the phase (cycles), then Taylor polynomials on [-pi/4, pi/4]
 * (remainder below 5e-17). Cheaper than libm's sin and cos of omega t
 * for the 5 stages of every step, and no less accurate: omega t itself
 * carries a rounding of ulp(omega t), 1e-12 after a few thousand periods. */
static inline long round_to_long(double u)
{
    /* a conversion, not a libm call (nearbyint is one on baseline x86-64) */
    return (long)(u >= 0.0 ? u + 0.5 : u - 0.5);
}

static inline void sincos_2pi(double u, double *sn, double *cs)
{
    double r = u - (double)round_to_long(u); /* [-1/2, 1/2] */
    long q = round_to_long(4.0 * r);         /* quadrant: -2 .. 2 */
    double y = 2.0 * M_PI * (r - 0.25 * (double)q); /* [-pi/4, pi/4] */
    double y2 = y * y;
    double s = y * (1.0 + y2 * (-1.0 / 6 + y2 * (1.0 / 120 + y2 * (-1.0 / 5040 + y2 * (1.0 / 362880 +
               y2 * (-1.0 / 39916800 + y2 * (1.0 / 6227020800.0 + y2 * (-1.0 / 1307674368000.0))))))));
    double c = 1.0 + y2 * (-0.5 + y2 * (1.0 / 24 + y2 * (-1.0 / 720 + y2 * (1.0 / 40320 + y2 * (-1.0 / 3628800 +
               y2 * (1.0 / 479001600 + y2 * (-1.0 / 87178291200.0 + y2 * (1.0 / 20922789888000.0))))))));
    switch (q & 3) {
    case 0: *sn = s; *cs = c; break;
    case 1: *sn = c; *cs = -s; break;
    case 2: *sn = -s; *cs = -c; break;
    default: *sn = -c; *cs = s; break;
    }
}

/* sin(2 pi u) alone: one of the two polynomials */
static inline double sin_2pi(double u)
{
    double r = u - (double)round_to_long(u);
    long q = round_to_long(4.0 * r);
    double y = 2.0 * M_PI * (r - 0.25 * (double)q);
    double y2 = y * y;
    if (q & 1) {
        double c = 1.0 + y2 * (-0.5 + y2 * (1.0 / 24 + y2 * (-1.0 / 720 + y2 * (1.0 / 40320 + y2 * (-1.0 / 3628800 +
                   y2 * (1.0 / 479001600 + y2 * (-1.0 / 87178291200.0 + y2 * (1.0 / 20922789888000.0))))))));
        return (q & 3) == 1 ? c : -c;
    }
    double s = y * (1.0 + y2 * (-1.0 / 6 + y2 * (1.0 / 120 + y2 * (-1.0 / 5040 + y2 * (1.0 / 362880 +
               y2 * (-1.0 / 39916800 + y2 * (1.0 / 6227020800.0 + y2 * (-1.0 / 1307674368000.0))))))));
    return (q & 3) == 0 ? s : -s;
}

static inline stage_coeffs stepper_coeffs(const td_stepper *s, double t)
{
    stage_coeffs q;
    double tau = s->tau_zone + (t - s->t_zone) * s->inv_T;
    if (s->wrap) /* tau >= 0 here: truncation is floor */
        tau -= (double)(long)tau;
    td_cycle_eval_inline(s->cy, s->zone, tau, &q.k, &q.c);
    /* the forcing's phase omega t / 2 pi = t / T is the mesh phase less phase0 */
    if (s->sin_only) {
        q.force = s->sc->f_m + s->amp_sin * sin_2pi(tau - s->sc->phase0);
    } else {
        double sn, cs;
        sincos_2pi(tau - s->sc->phase0, &sn, &cs);
        q.force = td_forcing_add_harmonics(s->sc->f_m + s->amp_sin * sn + s->amp_cos * cs, s->harmonics,
                                           s->harm_cos, s->harm_sin, cs, sn);
    }
    return q;
}

static inline void stepper_apply_n(const td_stepper *s, const stage_coeffs *q, const double *y, double *f, int n)
{
    double fx = s->mode > 0 ? y[0] - 1.0 : (s->mode < 0 ? y[0] + 1.0 : 0.0);
    f[0] = y[1];
    f[1] = q->force - q->c * y[1] - q->k * fx;
    double ks = s->mode != 0 ? q->k : 0.0;
    for (int j = 2; j < n; j += 2) {
        f[j] = y[j + 1];
        f[j + 1] = -q->c * y[j + 1] - ks * y[j];
    }
}

static inline void stepper_apply(const td_stepper *s, const stage_coeffs *q, const double *y, double *f)
{
    stepper_apply_n(s, q, y, f, s->n);
}

static inline void stepper_rhs(const td_stepper *s, double t, const double *y, double *f)
{
    stage_coeffs q = stepper_coeffs(s, t);
    stepper_apply(s, &q, y, f);
}

double td_stepper_acceleration(const td_stepper *s, double t, double x, double v, double *k_out)
{
    stage_coeffs q = stepper_coeffs(s, t);
    if (k_out)
        *k_out = q.k;
    double fx = s->mode > 0 ? x - 1.0 : (s->mode < 0 ? x + 1.0 : 0.0);
    return q.force - q.c * v - q.k * fx;
}

/* A one-zone cycle whose coefficients join smoothly at the ends can be
 * evaluated at the phase mod 1 without restarting every period. */
static bool cycle_is_periodic_smooth(const td_cycle *cy)
{
    if (cy->grid.zones != 1)
        return false;
    int a = 0, b = cy->grid.nodes - 1;
    double tol = 1e-12 * (1.0 + fabs(cy->k[a]));
    return fabs(cy->k[a] - cy->k[b]) <= tol && fabs(cy->c[a] - cy->c[b]) <= 1e-12 * (1.0 + fabs(cy->c[a])) &&
           fabs(cy->dk[a] - cy->dk[b]) <= 1e-9 * (1.0 + fabs(cy->dk[a]));
}

td_status td_stepper_init(td_stepper *s, const td_cycle *cy, const td_scaling *sc, double rtol, double atol,
                          int tangents, double t0, const double *y0, td_error *err)
{
    memset(s, 0, sizeof *s);
    s->cy = cy;
    s->sc = sc;
    if (tangents < 0 || tangents > 2)
        return td_fail(err, TD_ERR_INVALID, "%d tangent vectors: the system has 2 dimensions, use 0, 1 or 2",
                       tangents);
    if (!(rtol > 0.0 && rtol <= 1e-2) || !(atol > 0.0))
        return td_fail(err, TD_ERR_INVALID, "tolerances rtol = %g, atol = %g: need 0 < rtol <= 0.01 and atol > 0",
                       rtol, atol);
    if (!(sc->omega_e > 0.0) || !isfinite(sc->omega_e))
        return td_fail(err, TD_ERR_INVALID, "the mesh frequency ratio w_e (mesh frequency / natural frequency) is %s: "
                       "it must be a positive number", isfinite(sc->omega_e) ? "not positive" : "not a finite number");
    s->n = 2 + 2 * tangents;
    s->rtol = rtol;
    s->atol = atol;
    /* as for ARKODE: no step longer than a tenth of a natural period */
    s->h_max = 0.1 * 2.0 * M_PI;
    s->h = 1e-3;
    s->log_err_old = log(1e-4); /* Hairer's start */
    s->T = 2.0 * M_PI / sc->omega_e;
    s->inv_T = 1.0 / s->T;
    s->w = sc->omega_e;
    s->harmonics = td_forcing_coefficients(sc, &s->amp_sin, &s->amp_cos, s->harm_cos, s->harm_sin);
    s->sin_only = s->amp_cos == 0.0 && s->harmonics == 0;
    s->wrap = cycle_is_periodic_smooth(cy);
    s->t = s->t_prev = t0;
    for (int i = 0; i < s->n; i++) {
        s->y[i] = y0[i];
        if (!isfinite(y0[i]))
            return td_fail(err, TD_ERR_INVALID, "initial state component %d = %g is not finite", i, y0[i]);
    }
    double tau_abs = sc->phase0 + t0 / s->T;
    s->zone = td_cycle_zone(cy, tau_abs);
    s->t_zone = t0;
    s->tau_zone = tau_abs - floor(tau_abs);
    s->t_zone_next = s->wrap ? HUGE_VAL
                             : td_cycle_next_edge(cy, tau_abs, sc->phase0, s->T, &s->tau_edge);
    s->mode = td_contact_mode(y0[0], y0[1]);
    s->stats.h_min = HUGE_VAL;
    stepper_rhs(s, t0, s->y, s->f);
    s->stats.rhs_evals = 1;
    return TD_OK;
}

static void apply_pending(td_stepper *s)
{
    bool changed = false;
    if (s->pending_boundary) {
        s->mode = s->pending_mode;
        s->pending_boundary = 0;
        s->stats.contact_events++;
        changed = true;
    }
    if (s->pending_zone) {
        s->zone = (s->zone + 1) % s->cy->grid.zones;
        s->t_zone = s->t;
        s->tau_zone = s->cy->grid.edge[s->zone];
        s->t_zone_next = td_cycle_next_edge(s->cy, s->tau_edge, s->sc->phase0, s->T, &s->tau_edge);
        s->pending_zone = false;
        s->stats.zone_changes++;
        changed = true;
    }
    if (changed) {
        stepper_rhs(s, s->t, s->y, s->f);
        s->stats.rhs_evals++;
    }
}

void td_stepper_set_state(td_stepper *s, const double *y)
{
    apply_pending(s);
    for (int i = 0; i < s->n; i++)
        s->y[i] = y[i];
    stepper_rhs(s, s->t, s->y, s->f);
    s->stats.rhs_evals++;
}

static inline double dense_component(const td_stepper *s, int i, double theta)
{
    const double u = 1.0 - theta;
    return s->dense[0][i] +
           theta * (s->dense[1][i] + u * (s->dense[2][i] + theta * (s->dense[3][i] + u * s->dense[4][i])));
}

void td_stepper_dense(const td_stepper *s, double t, double *y)
{
    if (t >= s->t) {
        for (int i = 0; i < s->n; i++)
            y[i] = s->y[i];
        return;
    }
    double theta = (t - s->t_prev) / s->h_dense;
    for (int i = 0; i < s->n; i++)
        y[i] = dense_component(s, i, theta);
}

/* The first theta in (a, b] where side * (component(theta) - level) turns
 * positive, given that it is not positive at a and positive at b: the
 * Illinois variant of regula falsi on the dense output, to rounding. The
 * point returned is just past the crossing. */
static double locate_to(const td_stepper *s, int comp, double level, double side, double a, double b, double rel)
{
    double ga = side * (dense_component(s, comp, a) - level);
    double gb = side * (dense_component(s, comp, b) - level);
    if (ga > 0.0)
        ga = 0.0;
    int last = 0;
    for (int it = 0; it < 200 && b - a > rel * b; it++) {
        double m = gb - ga != 0.0 ? b - gb * (b - a) / (gb - ga) : 0.5 * (a + b);
        if (!(m > a && m < b))
            m = 0.5 * (a + b);
        double gm = side * (dense_component(s, comp, m) - level);
        if (gm > 0.0) {
            b = m;
            gb = gm;
            if (last > 0)
                ga *= 0.5;
            last = 1;
        } else {
            a = m;
            ga = gm;
            if (last < 0)
                gb *= 0.5;
            last = -1;
        }
    }
    return b;
}

static double locate(const td_stepper *s, int comp, double level, double side, double a, double b)
{
    return locate_to(s, comp, level, side, a, b, 4.0 * DBL_EPSILON);
}

/* Earliest theta in (0, 1] where x leaves the domain of mode s->mode through
 * the boundary at `level` (outside: side * (x - level) > 0), counting an
 * excursion that returns within the step; 2 if none. */
static double first_exit(const td_stepper *s, double level, double side)
{
    double g1 = side * (dense_component(s, 0, 1.0) - level);
    if (g1 > 0.0)
        return locate(s, 0, level, side, 0.0, 1.0);
    /* x turns inside the step towards the boundary and back: the velocity
     * changes sign from towards (side * v > 0) to away */
    double v0 = side * s->dense[0][1], v1 = side * dense_component(s, 1, 1.0);
    if (!(v0 > 0.0 && v1 < 0.0))
        return 2.0;
    double tm = locate(s, 1, 0.0, -side, 0.0, 1.0); /* side * v turns negative */
    if (side * (dense_component(s, 0, tm) - level) > 0.0)
        return locate(s, 0, level, side, 0.0, tm);
    return 2.0;
}

int td_stepper_turns(const td_stepper *s, double *t, double *x)
{
    if (!(s->t > s->t_prev) || !(s->h_dense > 0.0))
        return 0;
    const double end = (s->t - s->t_prev) / s->h_dense; /* 1, or the event's theta */
    int n = 0;
    double a = 0.0, va = s->dense[0][1];
    for (int part = 1; part <= TD_STEPPER_MAX_TURNS; part++) {
        double b = end * part / TD_STEPPER_MAX_TURNS;
        double vb = part == TD_STEPPER_MAX_TURNS ? s->y[1] : dense_component(s, 1, b);
        double root = -1.0;
        if ((va < 0.0 && vb > 0.0) || (va > 0.0 && vb < 0.0))
            /* x is flat at its turning point: theta to 1e-10 puts x within 1e-20 h^2 |a| of it */
            root = locate_to(s, 1, 0.0, vb > 0.0 ? 1.0 : -1.0, a, b, 1e-10);
        else if (vb == 0.0)
            root = b; /* v is 0 on a division point or at the end: x turns there */
        if (root >= end) {
            /* at the end (to rounding): the end point, which the next interval starts from */
            t[n] = s->t;
            x[n] = s->y[0];
            n++;
        } else if (root >= 0.0) {
            t[n] = s->t_prev + root * s->h_dense;
            x[n] = dense_component(s, 0, root);
            n++;
        }
        a = b;
        va = vb;
    }
    return n;
}

static inline double wrms(const td_stepper *s, const double *err, const double *y0, const double *y1, int n)
{
    double sum = 0.0;
    for (int i = 0; i < n; i++) {
        double sc = s->rtol * fmax(fabs(y0[i]), fabs(y1[i])) + s->atol;
        double e = err[i] / sc;
        sum += e * e;
    }
    return sqrt(sum / n);
}

/* The step for a dimension n known at the call: with n = 2 (no tangents,
 * every sweep and basin run) the component loops unroll. */
static inline void rhs_n(const td_stepper *s, double t, const double *y, double *f, int n)
{
    stage_coeffs q = stepper_coeffs(s, t);
    stepper_apply_n(s, &q, y, f, n);
}

static inline __attribute__((always_inline)) td_status step_n(td_stepper *s, double t_stop, td_error *err,
                                                              const int n)
{
#ifdef __clang_analyzer__
    /* the analyzer also takes step_n alone, n unknown: n is 2, 4 or 6 (td_stepper_init) */
    if (n < 2)
        return TD_ERR_INVALID;
#endif
    apply_pending(s);
    const bool zone_limits = s->t_zone_next <= t_stop;
    const double t_lim = zone_limits ? s->t_zone_next : t_stop;
    const double span = t_lim - s->t;
    if (!(span > 0.0))
        return td_fail(err, TD_ERR_INVALID, "integration asked to stop at t = %.17g, not after t = %.17g", t_lim,
                       s->t);
    double k2[TD_STEPPER_MAX_DIM], k3[TD_STEPPER_MAX_DIM], k4[TD_STEPPER_MAX_DIM], k5[TD_STEPPER_MAX_DIM],
        k6[TD_STEPPER_MAX_DIM], k7[TD_STEPPER_MAX_DIM], yt[TD_STEPPER_MAX_DIM], y1[TD_STEPPER_MAX_DIM],
        ee[TD_STEPPER_MAX_DIM];
    const double *k1 = s->f, *y = s->y;
    const double t = s->t;
    double h = fmin(s->h, s->h_max), h_wanted = h, e = 0.0;
    bool hit;
    for (;;) {
        hit = h > 0.99 * span; /* stretch a little rather than leave a sliver */
        if (hit)
            h = span;
        s->stats.attempts++;
        for (int i = 0; i < n; i++)
            yt[i] = y[i] + h * A21 * k1[i];
        rhs_n(s, t + C2 * h, yt, k2, n);
        for (int i = 0; i < n; i++)
            yt[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        rhs_n(s, t + C3 * h, yt, k3, n);
        for (int i = 0; i < n; i++)
            yt[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        rhs_n(s, t + C4 * h, yt, k4, n);
        for (int i = 0; i < n; i++)
            yt[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        rhs_n(s, t + C5 * h, yt, k5, n);
        for (int i = 0; i < n; i++)
            yt[i] = y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        double t1 = hit ? t_lim : t + h;
        /* stages 6 and 7 are at the same time: one set of coefficients */
        stage_coeffs q1 = stepper_coeffs(s, t1);
        stepper_apply_n(s, &q1, yt, k6, n);
        for (int i = 0; i < n; i++)
            y1[i] = y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        stepper_apply_n(s, &q1, y1, k7, n);
        s->stats.rhs_evals += 6;
        for (int i = 0; i < n; i++)
            ee[i] = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
        e = wrms(s, ee, y, y1, n);
        if (e <= 1.0)
            break;
        s->stats.error_fails++;
        /* rejected: shrink, never grow (Hairer's DOPRI5) */
        double fac = isfinite(e) ? fmin(5.0, pow(e, 0.17) / 0.9) : 5.0;
        h /= fac;
        h_wanted = h;
        if (h < 1e-14 * fmax(1.0, fabs(t)))
            return td_fail(err, TD_ERR_SOLVER,
                           "the step size fell to %.3g at t = %.10g (x = %.6g, v = %.6g): the error test cannot "
                           "be met; loosen rtol/atol or check the input",
                           h, t, y[0], y[1]);
    }
    s->stats.steps++;
    if (h < s->stats.h_min)
        s->stats.h_min = h;
    if (h > s->stats.h_max)
        s->stats.h_max = h;
    /* the continuous extension over [t, t + h] */
    for (int i = 0; i < n; i++) {
        double ydiff = y1[i] - y[i], bspl = h * k1[i] - ydiff;
        s->dense[0][i] = y[i];
        s->dense[1][i] = ydiff;
        s->dense[2][i] = bspl;
        s->dense[3][i] = ydiff - h * k7[i] - bspl;
        s->dense[4][i] = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
    }
    s->t_prev = t;
    s->h_dense = h;
    /* the next step: Hairer's PI controller, fac = err^0.17 / err_old^0.04 / 0.9
     * with err_old = max(previous err, 1e-4), in logarithms: one log, one exp */
    double log_e = log(e > 1e-300 ? e : 1e-300);
    double fac = exp(0.17 * log_e - 0.04 * s->log_err_old) / 0.9;
    fac = fac < 0.1 ? 0.1 : (fac > 5.0 ? 5.0 : fac);
    double h_next = h / fac;
    s->log_err_old = log_e > LOG_1E_4 ? log_e : LOG_1E_4;
    /* a step cut short to land on a stop keeps the longer step wanted before */
    if (hit && h_wanted > h_next)
        h_next = h_wanted;
    s->h = h_next;

    /* contact events on the step */
    double theta = 2.0;
    int boundary = 0, new_mode = s->mode;
    if (s->mode == 0) {
        double up = first_exit(s, 1.0, 1.0), down = first_exit(s, -1.0, -1.0);
        if (up <= 1.0 && up <= down) {
            theta = up;
            boundary = 1;
            new_mode = 1;
        } else if (down <= 1.0) {
            theta = down;
            boundary = -1;
            new_mode = -1;
        }
    } else if (s->mode > 0) {
        theta = first_exit(s, 1.0, -1.0);
        boundary = 1;
        new_mode = 0;
    } else {
        theta = first_exit(s, -1.0, 1.0);
        boundary = -1;
        new_mode = 0;
    }
    if (theta <= 1.0 && theta * h < 1e-13 * fmax(1.0, fabs(t))) {
        if (++s->stuck > 3)
            theta = 2.0; /* grazing at the boundary without progress: take the step as it is */
    } else {
        s->stuck = 0;
    }
    if (theta < 1.0 - 1e-15) {
        s->t = t + theta * h;
        for (int i = 0; i < n; i++)
            s->y[i] = dense_component(s, i, theta);
        s->pending_boundary = boundary;
        s->pending_mode = new_mode;
        /* f at the event is recomputed in the new mode by apply_pending */
        return TD_OK;
    }
    s->t = hit ? t_lim : t + h;
    for (int i = 0; i < n; i++) {
        s->y[i] = y1[i];
        s->f[i] = k7[i];
    }
    if (theta <= 1.0) {
        /* the crossing is at the very end of the step */
        s->pending_boundary = boundary;
        s->pending_mode = new_mode;
    }
    if (hit && zone_limits)
        s->pending_zone = true;
    return TD_OK;
}

td_status td_stepper_step(td_stepper *s, double t_stop, td_error *err)
{
    return s->n == 2 ? step_n(s, t_stop, err, 2) : step_n(s, t_stop, err, s->n);
}
