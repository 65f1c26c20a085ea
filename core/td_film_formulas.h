/* Published film-thickness formulas for line contacts, used as test oracles
 * and printed beside the solver's results. Dimensionless groups with the
 * mean speed u_m = (u_p + u_g)/2: U = eta0 u_m/(E' R), G = alpha E',
 * W = w/(E' R); Moes: M = W (2U)^-1/2, L = G (2U)^1/4. */
#ifndef TD_FILM_FORMULAS_H
#define TD_FILM_FORMULAS_H

#ifdef __cplusplus
extern "C" {
#endif

/* Moes (1992), as in Venner & Lubrecht (2000): central film H_M = (h/R)(2U)^-1/2
 * (Barus viscosity, incompressible). */
double td_moes_central(double m, double l);

/* Pan & Hamrock (1989), fitted to Roelands + Dowson-Higginson solutions. */
double td_pan_hamrock_central_m(double w_n_per_m, double r_m, double u_m_s, double eta0_pa_s,
                                double alpha_per_pa, double e_reduced_pa);
double td_pan_hamrock_minimum_m(double w_n_per_m, double r_m, double u_m_s, double eta0_pa_s,
                                double alpha_per_pa, double e_reduced_pa);

/* Dowson & Higginson (1977) minimum film. */
double td_dowson_higginson_minimum_m(double w_n_per_m, double r_m, double u_m_s, double eta0_pa_s,
                                     double alpha_per_pa, double e_reduced_pa);

/* Rigid cylinder, isoviscous, Reynolds (Swift-Stieber) cavitation (Martin):
 * load per width w = 2.4458 eta0 (u_p + u_g) R / h0, the film rupturing at
 * x = 0.475 sqrt(2 R h0) downstream of the centre. */
double td_martin_load_n_per_m(double eta0_pa_s, double u_sum_m_s, double r_m, double h0_m);
double td_martin_cavitation_m(double r_m, double h0_m);

#ifdef __cplusplus
}
#endif

#endif
