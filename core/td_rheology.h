/* Lubricant rheology: Roelands (Eq. 16) and Barus viscosity, Dowson-Higginson
 * density (Eq. 17), the Ree-Eyring fluid (Eq. 14) and its flow across a film
 * (Eqs. 19-22): surface shear stress, velocity profile and the Yang-Wen
 * generalized coefficients of Eq. (13). SI units; pressures in Pa.
 *
 * Across the film z runs from the pinion surface (z = 0, speed u_p) to the
 * gear surface (z = h, speed u_g); the shear stress is tau(z) = tau_p + z p_x.
 * Isothermal: viscosity and density do not vary across the film. */
#ifndef TD_RHEOLOGY_H
#define TD_RHEOLOGY_H

#ifdef __cplusplus
extern "C" {
#endif

/* Roelands' pressure-viscosity index from the pressure-viscosity coefficient,
 * matching the slope at p = 0: z0 = alpha / (5.1e-9 (ln eta0 + 9.67)). */
double td_roelands_z0(double alpha_per_pa, double eta0_pa_s);

/* eta = eta0 exp{(ln eta0 + 9.67)[(1 + 5.1e-9 p)^z0 - 1]} */
double td_roelands(double p_pa, double eta0_pa_s, double z0);

/* eta = eta0 exp(alpha p) */
double td_barus(double p_pa, double eta0_pa_s, double alpha_per_pa);

/* rho / rho0 = 1 + 0.6e-9 p / (1 + 1.7e-9 p) */
double td_dowson_higginson(double p_pa);

/* Ree-Eyring equivalent viscosity eta* = eta (tau/tau0) / sinh(tau/tau0). */
double td_ree_eyring_eta_star(double eta, double tau, double tau0);

/* The film at one point: viscosity eta, thickness h, pressure gradient p_x,
 * surface speeds, Eyring stress tau0 (HUGE_VAL: Newtonian). */
typedef struct {
    double eta, h, p_x, u_p, u_g, tau0;
} td_film_point;

/* Shear stress on the pinion surface, from u(h) = u_g: the closed form of
 * Eq. (20), tau_p = tau0 ln{[sqrt((u_p - u_g)^2 + F1^2 - F2^2) - (u_p - u_g)] / (F1 + F2)},
 * F1 = tau0^2/(eta p_x) sinh(h p_x/tau0), F2 = tau0^2/(eta p_x)(cosh(h p_x/tau0) - 1),
 * evaluated without cancellation for small p_x and large shear. */
double td_ree_eyring_surface_stress(const td_film_point *f);

/* Velocity at height z (Eq. 22): u = u_p + (tau0/eta) int_0^z sinh(tau/tau0) dz'. */
double td_ree_eyring_velocity(const td_film_point *f, double tau_p, double z);

/* Volumetric flow per unit width, q = int_0^h u dz, in closed form. */
double td_ree_eyring_flow(const td_film_point *f);

/* Yang-Wen coefficients (isothermal, rho uniform across the film), from the
 * integrals I_k = int_0^h z^k / eta* dz by 16-point Gauss-Legendre (8
 * points where |h p_x / tau0| <= 2, which already integrate the entire
 * integrand to round-off):
 *   1/eta_e = I0/h, 1/eta'_e = I1/h^2, rho'_e = rho (h I0 - I1)/h^2,
 *   rho''_e = rho (h I1 - I2)/h^3,
 *   (rho/eta)_e = 12 (eta_e rho'_e/eta'_e - rho''_e) = 12 rho (I2 - I1^2/I0)/h^3,
 *   rho* = [rho'_e eta_e (u_g - u_p) + rho u_p] / u_e.
 * With these the flow is q = u_e (rho_star / rho) h - (rho/eta)_e h^3 p_x / (12 rho). */
typedef struct {
    double tau_p, tau_g;        /* surface shear stresses */
    double eta_e, eta_e_prime;
    double rho_eta_e;           /* (rho/eta)_e */
    double rho_star;
    double i0, i1, i2;
} td_yang_wen;

void td_yang_wen_coefficients(const td_film_point *f, double rho, td_yang_wen *out);

/* The two dimensionless Yang-Wen factors and their derivatives, for the
 * EHL's Newton steps: f_e = (rho/eta)_e / (rho/eta) = 12 (J2 - J1^2/J0) and
 * f_w = rho_star / rho = [u_p + (1 - J1/J0)(u_g - u_p)]/u_e, J_k = int_0^1 zeta^k
 * sinhc(a + b zeta) d zeta. They depend on b = h p_x/tau0 and
 * kappa = eta (u_g - u_p)/(h tau0) only; derivatives in those, analytic
 * (a(b, kappa) differentiated through u(h) = u_g). */
typedef struct {
    double fe, fw;
    double fe_b, fe_k, fw_b, fw_k;
    double b, kappa;
} td_yang_wen_factors;

void td_yang_wen_factor_derivatives(const td_film_point *f, td_yang_wen_factors *out);

#ifdef __cplusplus
}
#endif

#endif
