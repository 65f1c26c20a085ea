#include "td_analysis.h"

#include <math.h>

/* Relative tolerance of period detection: far above the integration error
 * at rtol 1e-8, far below any real difference between orbit points. */
#define PERIOD_TOL 1e-4

const char *td_regime_name(td_regime r)
{
    switch (r) {
    case TD_REGIME_NO_IMPACT: return "no_impact";
    case TD_REGIME_SINGLE_SIDED: return "single_sided";
    case TD_REGIME_DOUBLE_SIDED: return "double_sided";
    }
    return "unknown";
}

static double scaled_distance(double dx, double dv, double sx, double sv)
{
    return hypot(dx / sx, dv / sv);
}

int td_detect_period(const double *px, const double *pv, int n, double sx, double sv,
                     double tol, int max_period)
{
    for (int p = 1; p <= max_period; p++) {
        if (n < 2 * p + 1)
            return 0; /* too few points to see the pattern repeat twice */
        int ok = 1;
        for (int i = p; i < n && ok; i++)
            if (scaled_distance(px[i] - px[i - p], pv[i] - pv[i - p], sx, sv) > tol)
                ok = 0;
        if (ok)
            return p;
    }
    return 0;
}

/* ---- settling and the first overshoot ---- */

static int settling_hold(int lag)
{
    return TD_SETTLING_HOLD_PERIODS > 2 * lag ? TD_SETTLING_HOLD_PERIODS : 2 * lag;
}

/* A cubic on s in [0, 1] given by its ends and its slopes d/ds there. */
typedef struct {
    double e0, e1, d0, d1;
} hermite3;

static double hermite3_at(const hermite3 *c, double s)
{
    double s2 = s * s, s3 = s2 * s;
    return (2.0 * s3 - 3.0 * s2 + 1.0) * c->e0 + (s3 - 2.0 * s2 + s) * c->d0 + (3.0 * s2 - 2.0 * s3) * c->e1 +
           (s3 - s2) * c->d1;
}

/* The stationary points of the cubic inside (0, 1), ascending; their count. */
static int hermite3_extrema(const hermite3 *c, double r[2])
{
    double a = 6.0 * c->e0 + 3.0 * c->d0 - 6.0 * c->e1 + 3.0 * c->d1;
    double b = -6.0 * c->e0 - 4.0 * c->d0 + 6.0 * c->e1 - 2.0 * c->d1;
    double k = c->d0;
    double cand[2];
    int m = 0;
    double scale = fabs(a) + fabs(b) + fabs(k);
    if (scale == 0.0)
        return 0;
    if (fabs(a) < 1e-12 * scale) {
        if (b != 0.0)
            cand[m++] = -k / b;
    } else {
        double disc = b * b - 4.0 * a * k;
        if (disc >= 0.0) {
            double q = -0.5 * (b + copysign(sqrt(disc), b));
            cand[m++] = q / a;
            if (q != 0.0)
                cand[m++] = k / q;
        }
    }
    int n = 0;
    for (int i = 0; i < m; i++)
        if (cand[i] > 0.0 && cand[i] < 1.0)
            r[n++] = cand[i];
    if (n == 2 && r[0] > r[1]) {
        double t = r[0];
        r[0] = r[1];
        r[1] = t;
    }
    return n;
}

/* The last s in [0, 1] where |e(s)| >= tol, or -1 if there is none.
 * Between consecutive stationary points the cubic is monotone, so the
 * last crossing is found by bisection on the last piece that reaches tol. */
static double last_exceedance(const hermite3 *c, double tol)
{
    double knot[4];
    int nk = 0;
    knot[nk++] = 0.0;
    double r[2];
    int ne = hermite3_extrema(c, r);
    for (int i = 0; i < ne; i++)
        knot[nk++] = r[i];
    knot[nk++] = 1.0;
    for (int k = nk - 1; k >= 0; k--) {
        double ek = hermite3_at(c, knot[k]);
        if (fabs(ek) < tol)
            continue;
        if (k == nk - 1)
            return 1.0;
        /* |e| >= tol at knot[k], < tol at every later knot: one crossing of
         * e = +-tol (the sign of e at knot[k]) on the monotone piece */
        double target = copysign(tol, ek), lo = knot[k], hi = knot[k + 1];
        for (int it = 0; it < 60; it++) {
            double mid = 0.5 * (lo + hi);
            if ((hermite3_at(c, mid) - target) * (ek - target) > 0.0)
                lo = mid;
            else
                hi = mid;
        }
        return 0.5 * (lo + hi);
    }
    return -1.0;
}

double td_settling_time(const td_record *rec, int lag, double tol)
{
    int periods = rec->poincare - 1;
    if (lag < 1 || rec->samples < 2 || periods < 2 * lag || !(tol > 0.0))
        return NAN;
    const int spp = (rec->samples - 1) / periods;
    const int L = lag * spp, last = rec->samples - 1;
    const double h = rec->t[1] - rec->t[0];
    const double *x = rec->x, *v = rec->v;
    if (fabs(x[last] - x[last - L]) >= tol)
        return NAN;
    double ts = lag;
    for (int i = last - 1; i >= L; i--) {
        hermite3 c = {x[i] - x[i - L], x[i + 1] - x[i + 1 - L], h * (v[i] - v[i - L]), h * (v[i + 1] - v[i + 1 - L])};
        double s = last_exceedance(&c, tol);
        if (s >= 0.0) {
            ts = (i + s) / spp;
            break;
        }
    }
    return periods - ts >= settling_hold(lag) ? ts : NAN;
}

int td_settling_poincare(const double *px, int n, int lag, double tol)
{
    if (lag < 1 || n < lag + 1 || !(tol > 0.0))
        return -1;
    int k = n;
    for (int j = n - 1; j >= lag; j--) {
        if (fabs(px[j] - px[j - lag]) >= tol)
            break;
        k = j;
    }
    if (k == n || (n - 1) - k < settling_hold(lag))
        return -1;
    return k;
}

/* x and dx/ds on [0, 1] of the quintic matching x, h v and h^2 a at both ends */
static void hermite5(const double x[2], const double hv[2], const double h2a[2], double s, double *xs, double *ds)
{
    double s2 = s * s, s3 = s2 * s, s4 = s3 * s, s5 = s4 * s;
    *xs = (1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5) * x[0] + (s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5) * hv[0] +
          0.5 * (s2 - 3.0 * s3 + 3.0 * s4 - s5) * h2a[0] + (10.0 * s3 - 15.0 * s4 + 6.0 * s5) * x[1] +
          (-4.0 * s3 + 7.0 * s4 - 3.0 * s5) * hv[1] + 0.5 * (s3 - 2.0 * s4 + s5) * h2a[1];
    *ds = (-30.0 * s2 + 60.0 * s3 - 30.0 * s4) * (x[0] - x[1]) + (1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4) * hv[0] +
          0.5 * (2.0 * s - 9.0 * s2 + 12.0 * s3 - 5.0 * s4) * h2a[0] + (-12.0 * s2 + 28.0 * s3 - 15.0 * s4) * hv[1] +
          0.5 * (3.0 * s2 - 8.0 * s3 + 5.0 * s4) * h2a[1];
}

bool td_first_peak(const td_record *rec, double *xp, double *periods_out)
{
    *xp = *periods_out = NAN;
    int periods = rec->poincare - 1;
    if (rec->samples < 2 || periods < 1)
        return false;
    const int spp = (rec->samples - 1) / periods;
    const double h = rec->t[1] - rec->t[0];
    for (int i = 0; i + 1 < rec->samples; i++) {
        if (!(rec->v[i] > 0.0 && rec->v[i + 1] <= 0.0))
            continue;
        const double x[2] = {rec->x[i], rec->x[i + 1]};
        const double hv[2] = {h * rec->v[i], h * rec->v[i + 1]};
        const double h2a[2] = {h * h * rec->a[i], h * h * rec->a[i + 1]};
        double lo = 0.0, hi = 1.0, xs, ds;
        for (int it = 0; it < 60; it++) {
            double mid = 0.5 * (lo + hi);
            hermite5(x, hv, h2a, mid, &xs, &ds);
            if (ds > 0.0)
                lo = mid;
            else
                hi = mid;
        }
        double s = 0.5 * (lo + hi);
        hermite5(x, hv, h2a, s, &xs, &ds);
        *xp = xs;
        *periods_out = (i + s) / spp;
        return true;
    }
    return false;
}

static double range_scale(double lo, double hi, double mean)
{
    double s = hi - lo;
    double floor_ = 1e-3 * fabs(mean) + 1e-9;
    return s > floor_ ? s : floor_;
}

/* The extremes of x over the last `steady` periods from the integrator's
 * (td_record.x_max, x_min: the turning points and the step ends in each
 * period) and the Poincare points that bound the window; a record without
 * them (made by hand) keeps what the caller found in its samples. */
static void exact_extremes(const td_record *rec, int steady, double *mn, double *mx)
{
    if (!rec->x_max || !rec->x_min)
        return;
    int periods = rec->poincare - 1;
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (int k = periods - steady; k < periods; k++) {
        lo = fmin(lo, rec->x_min[k]);
        hi = fmax(hi, rec->x_max[k]);
    }
    for (int k = periods - steady; k <= periods; k++) {
        lo = fmin(lo, rec->px[k]);
        hi = fmax(hi, rec->px[k]);
    }
    *mn = lo;
    *mx = hi;
}

td_status td_analyse(const td_record *rec, int steady_periods, td_steady *out, td_error *err)
{
    int periods = rec->poincare - 1;
    if (periods < 1)
        return td_fail(err, TD_ERR_INVALID, "the record holds no mesh period");
    if (steady_periods > periods)
        steady_periods = periods;
    if (steady_periods < 1)
        steady_periods = 1;
    out->steady_periods = steady_periods;

    double sx = 0.0, sv = 0.0;
    if (rec->samples > 0) {
        int spp = (rec->samples - 1) / periods;
        int first = rec->samples - 1 - steady_periods * spp;
        int n = steady_periods * spp; /* a whole number of periods, end point left out */
        out->first_sample = first;
        double sum = 0.0, sumv = 0.0, mn = HUGE_VAL, mx = -HUGE_VAL, vmn = HUGE_VAL, vmx = -HUGE_VAL;
        for (int i = first; i <= first + n; i++) {
            mn = fmin(mn, rec->x[i]);
            mx = fmax(mx, rec->x[i]);
            vmn = fmin(vmn, rec->v[i]);
            vmx = fmax(vmx, rec->v[i]);
        }
        for (int i = first; i < first + n; i++) {
            sum += rec->x[i];
            sumv += rec->v[i];
        }
        double mean = sum / n, meanv = sumv / n, ss = 0.0, ssv = 0.0, ssa = 0.0;
        for (int i = first; i < first + n; i++) {
            ss += (rec->x[i] - mean) * (rec->x[i] - mean);
            ssv += (rec->v[i] - meanv) * (rec->v[i] - meanv);
            ssa += rec->a[i] * rec->a[i];
        }
        out->mean_x = mean;
        out->rms_x = sqrt(ss / n);
        out->mean_v = meanv;
        out->rms_v = sqrt(ssv / n);
        out->rms_a = sqrt(ssa / n);
        exact_extremes(rec, steady_periods, &mn, &mx);
        out->min_x = mn;
        out->max_x = mx;
        out->pp_x = mx - mn;
        sx = range_scale(mn, mx, mean);
        sv = range_scale(vmn, vmx, 0.0);
        if (sv < sx * 1e-3)
            sv = sx * 1e-3 + 1e-9;
    } else {
        /* without samples, statistics of the Poincare points stand in */
        out->first_sample = -1;
        int first = rec->poincare - steady_periods;
        double sum = 0.0, mn = HUGE_VAL, mx = -HUGE_VAL, vmn = HUGE_VAL, vmx = -HUGE_VAL;
        for (int i = first; i < rec->poincare; i++) {
            sum += rec->px[i];
            mn = fmin(mn, rec->px[i]);
            mx = fmax(mx, rec->px[i]);
            vmn = fmin(vmn, rec->pv[i]);
            vmx = fmax(vmx, rec->pv[i]);
        }
        out->mean_x = sum / steady_periods;
        double ss = 0.0;
        for (int i = first; i < rec->poincare; i++)
            ss += (rec->px[i] - out->mean_x) * (rec->px[i] - out->mean_x);
        out->rms_x = sqrt(ss / steady_periods);
        exact_extremes(rec, steady_periods, &mn, &mx);
        out->min_x = mn;
        out->max_x = mx;
        out->pp_x = mx - mn;
        out->mean_v = out->rms_v = out->rms_a = 0.0;
        sx = range_scale(mn, mx, out->mean_x) + 1e-3;
        sv = range_scale(vmn, vmx, 0.0) + 1e-3;
    }

    /* the one number check of a run's results: a statistic that is not
     * finite (x overflowing, typically the response in units of a backlash
     * that is numerically 0) is a failed computation, never a result; the
     * caller knows the parameters and adds the likeliest cause */
    const double stat[] = {out->mean_x, out->rms_x, out->pp_x, out->min_x, out->max_x,
                           out->mean_v, out->rms_v, out->rms_a};
    for (size_t q = 0; q < sizeof stat / sizeof stat[0]; q++)
        if (!isfinite(stat[q]))
            return td_fail(err, TD_ERR_SOLVER,
                           "the steady-state response is not finite: x, the DTE over the half backlash b, "
                           "overflows the range of numbers");
    const double *px = rec->px + rec->poincare - steady_periods - 1;
    const double *pv = rec->pv + rec->poincare - steady_periods - 1;
    out->period = td_detect_period(px, pv, steady_periods + 1, sx, sv, PERIOD_TOL, TD_MAX_PERIOD);
    /* without a period the test is whether the motion repeats itself
     * every mesh period: a chaotic or quasi-periodic one never settles */
    out->settling_lag = out->period > 0 ? out->period : 1;
    out->settling_periods = rec->samples > 0 ? td_settling_time(rec, out->settling_lag, TD_SETTLING_TOL) : NAN;
    out->settling_poincare = td_settling_poincare(rec->px, rec->poincare, out->settling_lag, TD_SETTLING_TOL);
    td_first_peak(rec, &out->first_peak_x, &out->first_peak_periods);

    long pos = 0, neg = 0;
    for (int k = periods - steady_periods; k < periods; k++) {
        pos += rec->crossings[2 * k];
        neg += rec->crossings[2 * k + 1];
    }
    if (neg > 0 || out->min_x < -1.0)
        out->regime = TD_REGIME_DOUBLE_SIDED;
    else if (pos > 0 || out->min_x < 1.0)
        out->regime = TD_REGIME_SINGLE_SIDED;
    else
        out->regime = TD_REGIME_NO_IMPACT;
    return TD_OK;
}
