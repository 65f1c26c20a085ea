#include "td_film_formulas.h"

#include <math.h>

double td_moes_central(double m, double l)
{
    double hri = 3.0 / m, hei = 2.621 * pow(m, -0.2), hrp = 1.287 * pow(l, 2.0 / 3.0);
    double hep = 1.311 * pow(m, -0.125) * pow(l, 0.75);
    double s = 1.5 * (1.0 + exp(-1.2 * hei / hri));
    return pow(pow(pow(hri, 7.0 / 3.0) + pow(hei, 7.0 / 3.0), 3.0 * s / 7.0) +
                   pow(pow(hrp, -3.5) + pow(hep, -3.5), -2.0 * s / 7.0),
               1.0 / s);
}

typedef struct {
    double u, g, w;
} groups;

static groups dimensionless(double w, double r, double um, double eta0, double alpha, double e)
{
    groups q = {eta0 * um / (e * r), alpha * e, w / (e * r)};
    return q;
}

double td_pan_hamrock_central_m(double w_n_per_m, double r_m, double u_m_s, double eta0_pa_s, double alpha_per_pa,
                                double e_reduced_pa)
{
    groups q = dimensionless(w_n_per_m, r_m, u_m_s, eta0_pa_s, alpha_per_pa, e_reduced_pa);
    return r_m * 2.922 * pow(q.w, -0.166) * pow(q.u, 0.692) * pow(q.g, 0.470);
}

double td_pan_hamrock_minimum_m(double w_n_per_m, double r_m, double u_m_s, double eta0_pa_s, double alpha_per_pa,
                                double e_reduced_pa)
{
    groups q = dimensionless(w_n_per_m, r_m, u_m_s, eta0_pa_s, alpha_per_pa, e_reduced_pa);
    return r_m * 1.714 * pow(q.w, -0.128) * pow(q.u, 0.694) * pow(q.g, 0.568);
}

double td_dowson_higginson_minimum_m(double w_n_per_m, double r_m, double u_m_s, double eta0_pa_s, double alpha_per_pa,
                                     double e_reduced_pa)
{
    groups q = dimensionless(w_n_per_m, r_m, u_m_s, eta0_pa_s, alpha_per_pa, e_reduced_pa);
    return r_m * 2.65 * pow(q.u, 0.70) * pow(q.g, 0.54) * pow(q.w, -0.13);
}

double td_martin_load_n_per_m(double eta0, double u_sum, double r, double h0)
{
    return 2.4458 * eta0 * u_sum * r / h0;
}

double td_martin_cavitation_m(double r, double h0)
{
    return 0.475 * sqrt(2.0 * r * h0);
}
