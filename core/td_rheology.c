#include "td_rheology.h"

#include <math.h>
#include <stdbool.h>
#include <string.h>

double td_roelands_z0(double alpha_per_pa, double eta0_pa_s)
{
    return alpha_per_pa / (5.1e-9 * (log(eta0_pa_s) + 9.67));
}

double td_roelands(double p_pa, double eta0_pa_s, double z0)
{
    double x = 5.1e-9 * p_pa;
    /* (1 + x)^z0 - 1 without cancellation for small x */
    double g = expm1(z0 * log1p(x));
    return eta0_pa_s * exp((log(eta0_pa_s) + 9.67) * g);
}

double td_barus(double p_pa, double eta0_pa_s, double alpha_per_pa)
{
    return eta0_pa_s * exp(alpha_per_pa * p_pa);
}

double td_dowson_higginson(double p_pa)
{
    return 1.0 + 0.6e-9 * p_pa / (1.0 + 1.7e-9 * p_pa);
}

/* sinh(x)/x, 1 at 0. The Yang-Wen quadratures call it millions of times:
 * a Taylor polynomial (to x^12, error below 1e-15 relative) where |x| < 0.5,
 * one exp elsewhere. */
static double sinhc(double x)
{
    if (fabs(x) < 0.5) {
        double x2 = x * x;
        return 1.0 + x2 * (1.0 / 6.0 + x2 * (1.0 / 120.0 + x2 * (1.0 / 5040.0 + x2 * (1.0 / 362880.0 +
               x2 * (1.0 / 39916800.0 + x2 / 6227020800.0)))));
    }
    double e = exp(x);
    return 0.5 * (e - 1.0 / e) / x;
}

/* sinhc and its derivative sinhc'(x) = (cosh x - sinhc x)/x together */
static void sinhc_and_prime(double x, double *g, double *gp)
{
    if (fabs(x) < 0.5) {
        double x2 = x * x;
        *g = 1.0 + x2 * (1.0 / 6.0 + x2 * (1.0 / 120.0 + x2 * (1.0 / 5040.0 + x2 * (1.0 / 362880.0 +
             x2 * (1.0 / 39916800.0 + x2 / 6227020800.0)))));
        /* d/dx of the same series */
        *gp = x * (1.0 / 3.0 + x2 * (1.0 / 30.0 + x2 * (1.0 / 840.0 + x2 * (1.0 / 45360.0 +
              x2 * (1.0 / 3991680.0 + x2 / 518918400.0)))));
        return;
    }
    double e = exp(x), ei = 1.0 / e;
    *g = 0.5 * (e - ei) / x;
    *gp = (0.5 * (e + ei) - *g) / x;
}

double td_ree_eyring_eta_star(double eta, double tau, double tau0)
{
    if (isinf(tau0))
        return eta;
    return eta / sinhc(tau / tau0);
}

/* sinh(x)/x - 1 and (e^b - 1)/b - 1 by their Taylor series where the
 * subtraction would cancel (|x| < 0.25, |b| < 0.5; both series truncated
 * below 1e-16 relative), from exp elsewhere */
static double sinhc_m1_series(double x)
{
    double x2 = x * x;
    return x2 * (1.0 / 6.0 + x2 * (1.0 / 120.0 + x2 * (1.0 / 5040.0 + x2 * (1.0 / 362880.0 +
           x2 * (1.0 / 39916800.0 + x2 / 6227020800.0)))));
}

static double expm1c_m1_series(double b)
{
    static const double c[14] = {
        0.5, 0.16666666666666666, 0.041666666666666664, 0.0083333333333333332, 0.0013888888888888889,
        0.00019841269841269841, 2.4801587301587302e-05, 2.7557319223985893e-06, 2.7557319223985888e-07,
        2.505210838544172e-08, 2.08767569878681e-09, 1.6059043836821613e-10, 1.1470745597729725e-11,
        7.6471637318198164e-13};
    double sum = 0.0;
    for (int k = 13; k >= 0; k--) /* sum of b^(k+1)/(k + 2)! */
        sum = c[k] + b * sum;
    return b * sum;
}

/* sinhc(b/2) - 1 and (e^b - 1)/b - 1, (e^-b - 1)/(-b) - 1 with one exp */
static void film_exponentials(double b, double *sm_half, double *ep, double *em)
{
    if (fabs(b) < 0.5) {
        *sm_half = sinhc_m1_series(0.5 * b);
        *ep = expm1c_m1_series(b);
        *em = expm1c_m1_series(-b);
        return;
    }
    double eh = exp(0.5 * b), ehi = 1.0 / eh;
    *sm_half = (eh - ehi) / b - 1.0;
    *ep = (eh * eh - 1.0) / b - 1.0;
    *em = (ehi * ehi - 1.0) / -b - 1.0;
}

/* Dimensionless film state: a = tau_p/tau0, b = h p_x/tau0, kappa = eta (u_g - u_p)/(h tau0). */
typedef struct {
    double a, b, kappa;
} film_state;

static double clamp_b(double b)
{
    /* beyond this sinh overflows; no film of a gear contact comes near */
    return fmax(-300.0, fmin(300.0, b));
}

/* Solves u(h) = u_g for a: cosh(a) C1 + sinh(a) S1 = kappa with
 * C1 = (cosh b - 1)/b, S1 = sinh(b)/b. With y = e^a the roots are
 * y = [kappa +- sqrt(kappa^2 + 2 C1/b)]/(C1 + S1); the positive one is taken
 * in the form that does not cancel. */
static film_state solve_state(const td_film_point *f)
{
    film_state s;
    s.b = clamp_b(f->h * f->p_x / f->tau0);
    s.kappa = f->eta * (f->u_g - f->u_p) / (f->h * f->tau0);
    /* everything relative to 1, so that a = log(y) keeps its digits when
     * the film is nearly Newtonian (y close to 1) */
    double sm, ep, em;
    film_exponentials(s.b, &sm, &ep, &em);
    double two_c1_over_b_m1 = sm * (sm + 2.0); /* 2 (cosh b - 1)/b^2 - 1 */
    double root = sqrt(s.kappa * s.kappa + 1.0 + two_c1_over_b_m1);
    double root_m1 = (s.kappa * s.kappa + two_c1_over_b_m1) / (root + 1.0);
    double y_m1;
    if (s.kappa >= 0.0) {
        double sum = 1.0 + ep; /* C1 + S1 = (e^b - 1)/b */
        y_m1 = (s.kappa + root_m1 - ep) / sum;
    } else {
        double e_m = em; /* S1 - C1 = (1 - e^-b)/b = 1 + e_m */
        y_m1 = (e_m - fabs(s.kappa) - root_m1) / (fabs(s.kappa) + root);
    }
    s.a = log1p(y_m1);
    return s;
}

double td_ree_eyring_surface_stress(const td_film_point *f)
{
    if (isinf(f->tau0))
        return f->eta * (f->u_g - f->u_p) / f->h - 0.5 * f->h * f->p_x;
    return f->tau0 * solve_state(f).a;
}

double td_ree_eyring_velocity(const td_film_point *f, double tau_p, double z)
{
    if (isinf(f->tau0))
        return f->u_p + (tau_p * z + 0.5 * f->p_x * z * z) / f->eta;
    /* u = u_p + (tau0 h/(eta b)) [cosh(a + b zeta) - cosh a]
     *   = u_p + (tau0 z/eta) sinh(a + b zeta/2) sinhc(b zeta/2) */
    double a = tau_p / f->tau0, bz = clamp_b(z * f->p_x / f->tau0);
    return f->u_p + f->tau0 * z / f->eta * sinh(a + 0.5 * bz) * sinhc(0.5 * bz);
}

/* (sinh b - b)/b^3, 1/6 at 0 */
static double e3(double b)
{
    if (fabs(b) < 0.5) {
        double b2 = b * b;
        return 1.0 / 6.0 + b2 * (1.0 / 120.0 + b2 * (1.0 / 5040.0 + b2 * (1.0 / 362880.0 + b2 / 39916800.0)));
    }
    return (sinh(b) - b) / (b * b * b);
}

double td_ree_eyring_flow(const td_film_point *f)
{
    if (isinf(f->tau0))
        return 0.5 * f->h * (f->u_p + f->u_g) - f->h * f->h * f->h * f->p_x / (12.0 * f->eta);
    film_state s = solve_state(f);
    double half = sinhc(0.5 * s.b);
    double e2 = 0.5 * half * half; /* (cosh b - 1)/b^2 */
    /* q = h u_p + (tau0 h^2/eta)[sinh(a)(cosh b - 1)/b^2 + cosh(a)(sinh b - b)/b^2] */
    return f->h * f->u_p + f->tau0 * f->h * f->h / f->eta * (sinh(s.a) * e2 + cosh(s.a) * s.b * e3(s.b));
}

static const double gl_x[8] = {0.0950125098376374, 0.2816035507792589, 0.4580167776572274,
                               0.6178762444026438, 0.7554044083550030, 0.8656312023878318,
                               0.9445750230732326, 0.9894009349916499};
static const double gl_w[8] = {0.1894506104550685, 0.1826034150449236, 0.1691565193950025,
                               0.1495959888165767, 0.1246289712555339, 0.0951585116824928,
                               0.0622535239386479, 0.0271524594117541};

static const double gl8_x[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                0.9602898564975363};
static const double gl8_w[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                0.1012285362903763};

/* 6-point Gauss-Legendre: J_k and D_k to round-off (1e-15 of J_0, against
 * 40 points, a in [-4, 4]) for |b| <= 0.5, where 95 % of the nodes of the
 * Table 1 film table are; 4 points would leave 7e-13 at |b| = 0.1 */
static const double gl6_x[3] = {0.2386191860831969, 0.6612093864662645, 0.9324695142031521};
static const double gl6_w[3] = {0.4679139345726910, 0.3607615730481386, 0.1713244923791704};

void td_yang_wen_coefficients(const td_film_point *f, double rho, td_yang_wen *out)
{
    const double h = f->h, du = f->u_g - f->u_p, ue = 0.5 * (f->u_p + f->u_g);
    double tau_p = td_ree_eyring_surface_stress(f);
    out->tau_p = tau_p;
    out->tau_g = tau_p + h * f->p_x;
    /* I_k = h^(k+1) int_0^1 zeta^k / eta*(tau_p + zeta h p_x) d zeta, with
     * 1/eta* = sinh(s)/(eta s), s = tau/tau0: 16-point Gauss-Legendre, the
     * integrand pairs (zeta, 1 - zeta) evaluated together */
    double j0 = 0.0, j1 = 0.0, j2 = 0.0;
    const double a = tau_p / f->tau0, b = h * f->p_x / f->tau0;
    /* the integrand is entire in zeta; for |b| <= 2 eight points already
     * integrate it to round-off */
    const bool few = fabs(b) <= 2.0;
    const double *xs = few ? gl8_x : gl_x, *ws = few ? gl8_w : gl_w;
    for (int k = 0; k < (few ? 4 : 8); k++) {
        double w = 0.5 * ws[k];
        for (int side = 0; side < 2; side++) {
            double zeta = 0.5 * (1.0 + (side ? xs[k] : -xs[k]));
            double inv = isinf(f->tau0) ? 1.0 : sinhc(a + zeta * b);
            j0 += w * inv;
            j1 += w * zeta * inv;
            j2 += w * zeta * zeta * inv;
        }
    }
    j0 /= f->eta;
    j1 /= f->eta;
    j2 /= f->eta;
    out->i0 = h * j0;
    out->i1 = h * h * j1;
    out->i2 = h * h * h * j2;
    out->eta_e = 1.0 / j0;
    out->eta_e_prime = 1.0 / j1;
    /* (rho/eta)_e = 12 rho (I2 - I1^2/I0)/h^3 = 12 rho (j2 - j1^2/j0) */
    out->rho_eta_e = 12.0 * rho * (j2 - j1 * j1 / j0);
    /* rho* u_e = rho'_e eta_e (u_g - u_p) + rho u_p, rho'_e eta_e = rho (1 - j1/j0) */
    out->rho_star = rho * (f->u_p + (1.0 - j1 / j0) * du) / ue;
}

void td_yang_wen_factor_derivatives(const td_film_point *f, td_yang_wen_factors *out)
{
    memset(out, 0, sizeof *out);
    if (isinf(f->tau0)) {
        out->fe = out->fw = 1.0;
        return;
    }
    film_state st = solve_state(f);
    const double a = st.a, b = st.b;
    double J[3] = {0, 0, 0}, D[4] = {0, 0, 0, 0};
    const double ab = fabs(b);
    const int pairs = ab <= 0.5 ? 3 : ab <= 2.0 ? 4 : 8;
    const double *xs = pairs == 3 ? gl6_x : pairs == 4 ? gl8_x : gl_x;
    const double *ws = pairs == 3 ? gl6_w : pairs == 4 ? gl8_w : gl_w;
    for (int k = 0; k < pairs; k++) {
        double w = 0.5 * ws[k];
        for (int side = 0; side < 2; side++) {
            double z = 0.5 * (1.0 + (side ? xs[k] : -xs[k]));
            double g, gp;
            sinhc_and_prime(a + b * z, &g, &gp);
            double zp = 1.0;
            for (int q = 0; q < 4; q++) {
                if (q < 3)
                    J[q] += w * zp * g;
                D[q] += w * zp * gp;
                zp *= z;
            }
        }
    }
    const double du = f->u_g - f->u_p, ue = 0.5 * (f->u_p + f->u_g);
    double r = J[1] / J[0];
    out->fe = 12.0 * (J[2] - J[1] * r);
    out->fw = (f->u_p + (1.0 - r) * du) / ue;
    /* partials at fixed a, b: d/da J_k = D_k, d/db J_k = D_(k+1) */
    double fe_a = 12.0 * (D[1 + 1] - 2.0 * r * D[1] + r * r * D[0]);
    double fe_bp = 12.0 * (D[3] - 2.0 * r * D[2] + r * r * D[1]);
    double r_a = (D[1] - r * D[0]) / J[0], r_b = (D[2] - r * D[1]) / J[0];
    double fw_a = -du * r_a / ue, fw_bp = -du * r_b / ue;
    /* a(b, kappa) from G = cosh(a) C1(b) + sinh(a) S1(b) - kappa = 0. Only
     * the derivatives use what follows (the Newton step, not the solution),
     * so one exp for a and one for b do, their cancellation near 0 harmless. */
    double c1, s1, c1p, s1p; /* C1, S1 and C1'(b), S1'(b) */
    if (fabs(b) < 0.05) {
        double b2 = b * b;
        c1 = b * (0.5 + b2 * (1.0 / 24.0 + b2 / 720.0));
        s1 = 1.0 + b2 * (1.0 / 6.0 + b2 * (1.0 / 120.0 + b2 / 5040.0));
        c1p = 0.5 + b2 * (1.0 / 8.0 + b2 / 144.0);
        s1p = b * (1.0 / 3.0 + b2 / 30.0);
    } else {
        double eb = exp(b), ib = 1.0 / eb, sb = 0.5 * (eb - ib), cb = 0.5 * (eb + ib);
        c1 = (cb - 1.0) / b;
        s1 = sb / b;
        c1p = (b * sb - cb + 1.0) / (b * b);
        s1p = (b * cb - sb) / (b * b);
    }
    double ea = exp(a), ia = 1.0 / ea, sa = 0.5 * (ea - ia), ca = 0.5 * (ea + ia);
    double ga = sa * c1 + ca * s1, gb = ca * c1p + sa * s1p;
    double da_dk = 1.0 / ga, da_db = -gb / ga;
    out->fe_k = fe_a * da_dk;
    out->fw_k = fw_a * da_dk;
    out->fe_b = fe_a * da_db + fe_bp;
    out->fw_b = fw_a * da_db + fw_bp;
    out->b = b;
    out->kappa = st.kappa;
}
