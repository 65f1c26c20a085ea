#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "td_ehl_internal.h"
#include "td_rheology.h"

/* ---- lubricant ---- */

double ehl_positive_film(double H)
{
    return H > 1e-9 ? H : 1e-9; /* a transiently negative gap must not flip eps */
}

/* eta/eta0 and d ln(eta/eta0) / dP */
void ehl_viscosity(const td_ehl *s, double P, double *eta_bar, double *dlog_eta)
{
    double e = 0.0, d = 0.0;
    switch (s->cs.viscosity) {
    case TD_VISCOSITY_ROELANDS: {
        /* (1 + sp P)^z0 once for both: q - 1 in place of expm1 loses only
         * absolute digits of e near P = 0, where eta = exp(e) keeps all */
        double sp = 5.1e-9 * s->ph, q = exp(s->visc_b * log1p(sp * P));
        e = s->visc_a * (q - 1.0);
        d = s->visc_a * s->visc_b * sp * q / (1.0 + sp * P);
        break;
    }
    case TD_VISCOSITY_BARUS:
        e = s->visc_a * P;
        d = s->visc_a;
        break;
    case TD_VISCOSITY_CONSTANT: break;
    }
    e *= s->homotopy;
    d *= s->homotopy;
    if (e > 700.0) {
        e = 700.0;
        d = 0.0;
    }
    *eta_bar = exp(e);
    *dlog_eta = d;
}

void ehl_density(const td_ehl *s, double P, double *r, double *dr)
{
    if (s->cs.density == TD_DENSITY_CONSTANT) {
        *r = 1.0;
        *dr = 0.0;
        return;
    }
    double q = 1.0 + s->dens_b * P;
    *r = 1.0 + s->dens_a * P / q;
    *dr = s->dens_a / (q * q);
}

/* The Poiseuille coefficient at the faces between nodes f and f+1, with
 * its derivatives by the two node values. On the lattice the mean of the
 * two (the paper's grid, unchanged). In the stretched inlet a cell spans
 * up to a tenth of the distance to the contact, over which eps ~ H^3 ~ x^6
 * changes by a factor of two or more: there the mean overstates the
 * conductance of the gap by some 10 % and costs 0.2-0.5 % of h_c. The face
 * value there is the conductance of the interval for a constant flux,
 * 1 / (mean of 1/eps), with eps^(1/3) (the film, where the inlet's
 * viscosity and density barely change) linear between the nodes:
 * 2 a^2 b^2 / (a + b) with a, b = eps^(1/3) of the nodes. */
static void face_coefficients(td_ehl *s)
{
    for (int f = s->u0; f < s->n - 1; f++)
        s->ef[f] = 0.5 * (s->eps[f] + s->eps[f + 1]); /* efl = efr = 1/2 there (td_ehl_create) */
    for (int f = 0; f < s->u0; f++) {
        const double a = cbrt(s->eps[f]), b = cbrt(s->eps[f + 1]), ab = a + b;
        s->ef[f] = 2.0 * a * a * b * b / ab;
        s->efl[f] = 2.0 * b * b * (a + 2.0 * b) / (3.0 * a * ab * ab);
        s->efr[f] = 2.0 * a * a * (b + 2.0 * a) / (3.0 * b * ab * ab);
    }
}

/* eps from the viscosity and density already at each node, H and the
 * Yang-Wen factor */
static void film_coefficients(td_ehl *s, const double *H)
{
    for (int i = 0; i < s->n; i++) {
        double hh = ehl_positive_film(H[i]);
        s->eps[i] = s->rho[i] * hh * hh * hh / (s->etab[i] * s->lambda) * s->epsfac[i];
    }
    face_coefficients(s);
}

/* Per-node properties from P and H (eps with the Yang-Wen factor). */
void ehl_properties(td_ehl *s, const double *P, const double *H)
{
    for (int i = 0; i < s->n; i++) {
        double p = P[i] > 0.0 ? P[i] : 0.0;
        ehl_viscosity(s, p, &s->etab[i], &s->dleta[i]);
        ehl_density(s, p, &s->rho[i], &s->drho[i]);
    }
    film_coefficients(s, H);
}

/* The film point at node i (dimensional) and the density there. */
static td_film_point film_point(td_ehl *s, const double *P, const double *H, int i, double *rho,
                                double *dlog_eta, double *dgrid)
{
    int a, b;
    ehl_stencil(s, i, &a, &b);
    const double hscale = s->ell * s->ell / s->cs.radius_m, gscale = s->ph / s->ell;
    /* kept: the residual that follows at the same P needs them too */
    double p = P[i] > 0.0 ? P[i] : 0.0;
    ehl_viscosity(s, p, &s->etab[i], &s->dleta[i]);
    ehl_density(s, p, &s->rho[i], &s->drho[i]);
    const double eb = s->etab[i];
    *dlog_eta = s->dleta[i];
    *rho = s->rho[i];
    *dgrid = s->gd[i];
    td_film_point f = {
        .eta = s->cs.eta0_pa_s * eb,
        .h = ehl_positive_film(H[i]) * hscale,
        .p_x = gscale * (P[b] - P[a]) / *dgrid,
        .u_p = s->cs.u_p_m_s,
        .u_g = s->cs.u_g_m_s,
        .tau0 = s->cs.tau0_pa,
    };
    return f;
}

/* The Yang-Wen factors (rho/eta)_e / (rho/eta) and rho_star / rho at every
 * node from the current pressure gradient and film, and their derivatives,
 * for the Newton step. The factors depend on
 * b = h p_x/tau0 and kappa = eta du/(h tau0) only (analytic derivatives in
 * td_yang_wen_factor_derivatives); the chain rule gives the gradient, the
 * pressure (through eta) and the film: dF/dH = (b F_b - kappa F_kappa)/H. */
/* With the factors themselves (the same quadrature gives both): a Newton
 * iteration needs the factors at each trial of its line search and the
 * derivatives at the accepted one, so computing both at every trial saves
 * the separate factor pass. */
static void non_newtonian_factors_and_derivatives(td_ehl *s, const double *P, const double *H)
{
    if (isinf(s->cs.tau0_pa)) {
        for (int i = 0; i < s->n; i++) {
            s->epsfac[i] = s->wfac[i] = 1.0;
            s->fe_g[i] = s->fe_p[i] = s->fe_h[i] = s->fw_g[i] = s->fw_p[i] = s->fw_h[i] = 0.0;
        }
        return;
    }
    const double gscale = s->ph / s->ell;
    for (int i = 0; i < s->n; i++) {
        double r, dl, dgrid;
        td_film_point f = film_point(s, P, H, i, &r, &dl, &dgrid);
        td_yang_wen_factors d;
        td_yang_wen_factor_derivatives(&f, &d);
        s->epsfac[i] = d.fe;
        s->wfac[i] = d.fw;
        const double db_dg = f.h / f.tau0 * gscale / dgrid, hh = ehl_positive_film(H[i]);
        s->fe_g[i] = d.fe_b * db_dg;
        s->fw_g[i] = d.fw_b * db_dg;
        s->fe_p[i] = d.fe_k * d.kappa * dl; /* rho cancels in both factors */
        s->fw_p[i] = d.fw_k * d.kappa * dl;
        s->fe_h[i] = (d.b * d.fe_b - d.kappa * d.fe_k) / hh;
        s->fw_h[i] = (d.b * d.fw_b - d.kappa * d.fw_k) / hh;
    }
}

/* ---- the discrete equations ----
 * Finite volumes, the cell of node i from the midpoint with i-1 to that
 * with i+1 (volume V_i, spacings hw, he; on a uniform grid V = hw = he = h):
 * L_i = [e_{i-1/2}(P_{i-1} - P_i)/hw + e_{i+1/2}(P_{i+1} - P_i)/he]/V_i
 *       - (wc0 w_i + wc1 w_{i-1} + wc2 w_{i-2}) - beta (rho_i H_i - (rho H)_old,i)
 * with w = rho* H, the wedge's weights those of td_ehl_grid.c (ehl_grid_coefficients:
 * (1.5, -2, 0.5)/h when uniform; first order at i = 1). */

double ehl_wedge(const td_ehl *s, const double *H, int i)
{
    double c[3];
    ehl_upwind(s, i, c);
    double w = c[0] * s->rho[i] * s->wfac[i] * H[i] + c[1] * s->rho[i - 1] * s->wfac[i - 1] * H[i - 1];
    if (i >= 2)
        w += c[2] * s->rho[i - 2] * s->wfac[i - 2] * H[i - 2];
    return w;
}

static void reynolds(td_ehl *s, const double *P, const double *H, double *L)
{
    for (int i = 1; i < s->n - 1; i++) {
        double ew = s->ef[i - 1], ee = s->ef[i];
        double poise = (ew * s->rw[i] * (P[i - 1] - P[i]) + ee * s->re[i] * (P[i + 1] - P[i])) / s->pq[i];
        L[i] = poise - ehl_wedge(s, H, i) - s->beta * (s->rho[i] * H[i] - s->rhoh_old[i]);
    }
}

double ehl_load(const td_ehl *s, const double *P)
{
    /* the pressure is piecewise constant over the cells (as for the
     * deformation): sum P_i V_i, with V_i/h exactly 1 on a uniform spacing */
    double sum = 0.0;
    for (int i = 1; i < s->n - 1; i++)
        sum += P[i] * s->lw[i];
    return sum * s->h;
}

/* Diagonal of the Jacobian row i (pressure at i), to scale the residual
 * into pressure units and to decide the active set. */
static double diagonal(const td_ehl *s, int i)
{
    double c[3];
    ehl_upwind(s, i, c);
    const double kk = s->cs.rigid ? 0.0 : s->kdef / M_PI;
    /* dH_i/dP_i, dH_i-1/dP_i, dH_i-2/dP_i */
    double k0 = -ehl_kernel(s, i, i) * kk, k1 = -ehl_kernel(s, i - 1, i) * kk,
           k2 = i >= 2 ? -ehl_kernel(s, i - 2, i) * kk : 0.0;
    double ew = s->ef[i - 1], ee = s->ef[i];
    double dw = c[0] * s->rho[i] * s->wfac[i] * k0 + c[1] * s->rho[i - 1] * s->wfac[i - 1] * k1;
    if (i >= 2)
        dw += c[2] * s->rho[i - 2] * s->wfac[i - 2] * k2;
    return fabs(-(ew * s->rw[i] + ee * s->re[i]) / s->pq[i] - dw - s->beta * s->rho[i] * k0);
}

/* The semismooth system Phi = 0 with Phi_i = min(P_i, -L_i/d_i): the
 * Reynolds equation where the film is pressurised, P = 0 where it
 * cavitates (complementarity), plus the load balance; in pressure units
 * (d_i: the diagonal of row i, frozen during a Newton step). With
 * set_active the diagonal is recomputed and the active set (rows where the
 * P_i branch is taken) recorded for the Newton step. Returns ||Phi||_2. */
/* What of the per-node properties is already there for this P, H: all of
 * them (the accepted line-search trial), the viscosity and density (the
 * non-Newtonian factor pass just ran at this P), or nothing. */
typedef enum { PROPS_NONE, PROPS_P, PROPS_ALL } props_state;

static double system_residual(td_ehl *s, const double *P, double *H, double *F, bool set_active, props_state have)
{
    if (have == PROPS_NONE)
        ehl_properties(s, P, H);
    else if (have == PROPS_P)
        film_coefficients(s, H);
    reynolds(s, P, H, s->L);
    double sum = 0.0;
    for (int i = 1; i < s->n - 1; i++) {
        if (set_active)
            s->diag[i] = diagonal(s, i);
        double li = -s->L[i] / s->diag[i];
        bool act = P[i] < li;
        if (set_active)
            s->active[i] = act;
        double f = act ? P[i] : li;
        F[i - 1] = f;
        sum += f * f;
    }
    double span = s->X[s->n - 1] - s->X[0];
    double g = (ehl_load(s, P) - s->load_target) / span;
    F[s->nu - 1] = g;
    sum += g * g;
    return sqrt(sum);
}

/* J v for the current state (Reynolds rows linearised exactly, with the
 * Yang-Wen factors frozen; active rows are identity; the load row). Rows
 * scaled by the diagonal like the residual. */
/* The coefficients of the Jacobian rows at the current state, once per
 * linearisation instead of at every product: the perturbations of eps,
 * w = rho* H and rho H at node i are
 *   de = e_p v_i + e_h dH_i + e_g (v_b - v_a),   dw = (w_p, w_h, w_g) alike,
 *   drh = r_p v_i + r_h dH_i,
 * and the Poiseuille term's differences and 1/diag of each row. */
static void jacobian_prepare(td_ehl *s)
{
    const int n = s->n;
    double *const *j = s->jc;
    for (int i = 0; i < n; i++) {
        const double hh = ehl_positive_film(s->H[i]), e = s->eps[i], ef = e / s->epsfac[i];
        const double r = s->rho[i], H = s->H[i], dr = s->drho[i], wf = s->wfac[i];
        j[JC_EP][i] = e * (dr / r - s->dleta[i]) + ef * s->fe_p[i];
        j[JC_EH][i] = e * 3.0 / hh + ef * s->fe_h[i];
        j[JC_EG][i] = ef * s->fe_g[i];
        j[JC_WP][i] = wf * dr * H + r * H * s->fw_p[i];
        j[JC_WH][i] = wf * r + r * H * s->fw_h[i];
        j[JC_WG][i] = r * H * s->fw_g[i];
        j[JC_RP][i] = dr * H;
        j[JC_RH][i] = r;
    }
    for (int i = 1; i < n - 1; i++) {
        j[JC_PW][i] = s->rw[i] * (s->P[i - 1] - s->P[i]) / s->pq[i];
        j[JC_PE][i] = s->re[i] * (s->P[i + 1] - s->P[i]) / s->pq[i];
        j[JC_EW][i] = s->ef[i - 1] * s->rw[i] / s->pq[i];
        j[JC_EE][i] = s->ef[i] * s->re[i] / s->pq[i];
        j[JC_ID][i] = 1.0 / s->diag[i];
    }
}

/* J v for the current state (Reynolds rows linearised exactly, including
 * the Yang-Wen factors; active rows are identity; the load row). Rows
 * scaled by the diagonal like the residual. */
void ehl_jacobian_times(td_ehl *s, const double *v, double *out)
{
    const int n = s->n;
    double *vp = s->tmp; /* pressure perturbation on all nodes */
    vp[0] = vp[n - 1] = 0.0;
    for (int i = 1; i < n - 1; i++)
        vp[i] = v[i - 1];
    double vh0 = v[s->nu - 1];
    double *dH = s->dH;
    if (s->cs.rigid)
        for (int i = 0; i < n; i++)
            dH[i] = vh0;
    else {
        ehl_deform(s, vp, dH);
        for (int i = 0; i < n; i++)
            dH[i] += vh0;
    }
    double *const *j = s->jc;
    double *de = s->de, *dw = s->dw, *drh = s->drh;
    for (int i = 0; i < n; i++) {
        const int a = i > 0 ? i - 1 : i, b = i < n - 1 ? i + 1 : i;
        const double g = vp[b] - vp[a];
        de[i] = j[JC_EP][i] * vp[i] + j[JC_EH][i] * dH[i] + j[JC_EG][i] * g;
        dw[i] = j[JC_WP][i] * vp[i] + j[JC_WH][i] * dH[i] + j[JC_WG][i] * g;
        drh[i] = j[JC_RP][i] * vp[i] + j[JC_RH][i] * dH[i];
    }
    const double *c0 = s->wc0, *c1 = s->wc1, *c2 = s->wc2, beta = s->beta;
    for (int i = 1; i < n - 1; i++) {
        if (s->active[i]) {
            out[i - 1] = vp[i];
            continue;
        }
        /* the face values' perturbations: (de_i-1 + de_i)/2 on the lattice */
        double dfw, dfe;
        if (i > s->u0) {
            dfw = 0.5 * (de[i - 1] + de[i]);
            dfe = 0.5 * (de[i] + de[i + 1]);
        } else {
            dfw = s->efl[i - 1] * de[i - 1] + s->efr[i - 1] * de[i];
            dfe = s->efl[i] * de[i] + s->efr[i] * de[i + 1];
        }
        const double poise = dfw * j[JC_PW][i] + j[JC_EW][i] * (vp[i - 1] - vp[i]) + dfe * j[JC_PE][i] +
                             j[JC_EE][i] * (vp[i + 1] - vp[i]);
        /* second-order upwind wedge, first order at the first interior node */
        const double wdg =
            i >= 2 ? c0[i] * dw[i] + c1[i] * dw[i - 1] + c2[i] * dw[i - 2] : (dw[i] - dw[i - 1]) / s->v1;
        out[i - 1] = -(poise - wdg - beta * drh[i]) * j[JC_ID][i];
    }
    double sum = 0.0;
    for (int i = 1; i < n - 1; i++)
        sum += i < s->u0 ? vp[i] * s->lw[i] : vp[i]; /* lw = 1 on the lattice */
    out[s->nu - 1] = sum * s->h / (s->X[n - 1] - s->X[0]);
}

/* Relative residual of the Reynolds equation over the pressurised film. */
static double reynolds_residual(td_ehl *s)
{
    double num = 0.0, den = 0.0;
    for (int i = 1; i < s->n - 1; i++) {
        den += fabs(ehl_wedge(s, s->H, i));
        if (!s->active[i])
            num += fabs(s->L[i]);
    }
    return den > 0.0 ? num / den : num;
}

/* Has the active set moved much since the preconditioner was built? A
 * few rows of difference (the cavitation boundary moving a node) leave it
 * a good preconditioner: GMRES applies the exact Jacobian. The
 * preconditioner is kept across solves too (a warm start, a load increment
 * at the same position), rebuilt when GMRES slows down. */
static bool active_changed(const td_ehl *s)
{
    int changed = 0;
    for (int i = 0; i < s->n; i++)
        changed += s->active[i] != s->active_built[i];
    return changed > 4 + s->n / 100;
}

void ehl_linearize(td_ehl *s)
{
    ehl_film(s, s->P, s->H0, s->H);
    non_newtonian_factors_and_derivatives(s, s->P, s->H);
    system_residual(s, s->P, s->H, s->F, true, isinf(s->cs.tau0_pa) ? PROPS_NONE : PROPS_P);
    jacobian_prepare(s);
    s->jacobian_current = true;
}

/* Is a preconditioner built with squeeze coefficient a close enough for
 * b? Steady and transient are different equations; the squeeze of
 * neighbouring steps of a march (u_e changes a little) is not. */
static bool same_equation(double a, double b)
{
    if ((a == 0.0) != (b == 0.0))
        return false;
    return fabs(a - b) <= 0.25 * fmax(fabs(a), fabs(b));
}

td_status ehl_newton(td_ehl *s, int max_iterations, bool give_up_on_stall, ehl_outcome *out, td_error *err)
{
    double history[4] = {HUGE_VAL, HUGE_VAL, HUGE_VAL, HUGE_VAL};
    const int N = s->nu;
    double res = HUGE_VAL, lerr = HUGE_VAL;
    int it = 0;
    bool converged = false, failed = false;
    td_status st = TD_OK;
    /* H and the Yang-Wen factors always belong to the current P, H0: the
     * line search leaves them so for the accepted step */
    ehl_film(s, s->P, s->H0, s->H);
    non_newtonian_factors_and_derivatives(s, s->P, s->H);
    for (; it <= max_iterations; it++) {
        const bool newtonian = isinf(s->cs.tau0_pa);
        double merit = system_residual(s, s->P, s->H, s->F, true,
                                       it > 0 ? PROPS_ALL : newtonian ? PROPS_NONE : PROPS_P);
        jacobian_prepare(s);
        res = reynolds_residual(s);
        lerr = fabs(ehl_load(s, s->P) - s->load_target) / s->load_target;
        if (!isfinite(merit)) {
            failed = true;
            break;
        }
        if (res < s->o.tol && lerr < s->o.load_tol) {
            converged = true;
            break;
        }
        if (it == max_iterations)
            break;
        if (give_up_on_stall && it >= 4 && merit > 0.5 * history[it % 4])
            break;
        history[it % 4] = merit;
        /* the preconditioner is reused while GMRES converges fast with it:
         * the Krylov solve uses the exact Jacobian, the preconditioner only
         * needs to be close */
        if (!s->have_preconditioner || s->krylov_used > 8 || !same_equation(s->prec_beta, s->beta) ||
            active_changed(s)) {
            if ((st = ehl_build_preconditioner(s, err)) != TD_OK) {
                failed = true;
                break;
            }
            s->have_preconditioner = true;
            memcpy(s->active_built, s->active, (size_t)s->n);
        }
        s->krylov_used = ehl_gmres(s, s->F, s->dx, fmin(1e-2, fmax(1e-6, merit)), false);
        /* backtracking on the merit ||Phi|| */
        double t = 1.0, trial_merit = HUGE_VAL;
        double *Pt = s->trial;
        for (int k = 0; k < MAX_HALVINGS; k++, t *= 0.5) { /* NOLINT(cert-flp30-c): k counts, t follows */
            Pt[0] = Pt[s->n - 1] = 0.0;
            for (int i = 1; i < s->n - 1; i++) { /* projected onto P >= 0 */
                double p = s->P[i] + t * s->dx[i - 1];
                Pt[i] = p > 0.0 ? p : 0.0;
            }
            double h0t = s->H0 + t * s->dx[N - 1];
            ehl_film(s, Pt, h0t, s->H);
            non_newtonian_factors_and_derivatives(s, Pt, s->H);
            trial_merit = system_residual(s, Pt, s->H, s->F + N, false,
                                          isinf(s->cs.tau0_pa) ? PROPS_NONE : PROPS_P);
            if ((isfinite(trial_merit) && trial_merit < (1.0 - 1e-4 * t) * merit) || k == MAX_HALVINGS - 1)
                break;
        }
        /* take the step (even if the line search did not get a decrease:
         * the active set may need to move first) */
        memcpy(s->P, Pt, (size_t)s->n * sizeof *s->P);
        s->H0 += t * s->dx[N - 1];
    }
    for (int i = 0; !failed && i < s->n; i++)
        if (!isfinite(s->P[i]) || !isfinite(s->H[i]))
            failed = true;
    s->jacobian_current = converged && !failed;
    out->iterations = it;
    out->residual = res;
    out->load_error = lerr;
    out->converged = converged;
    if (failed || !isfinite(s->H0)) {
        if (st != TD_OK)
            return st;
        return td_fail(err, TD_ERR_NOCONV, "EHL solver diverged after %d iterations", it);
    }
    return TD_OK;
}

/* The tangent of the solution with respect to the load target at the
 * current solution: J [dP; dH0] = -dPhi/dtarget, where the target enters
 * only the load row (the Reynolds rows and the deformation do not contain
 * the load once P is held in the units of the solved case). The active set
 * (the cavitated nodes) is the solution's: the one-sided derivative of the
 * complementarity system that keeps the rupture node where it is. beta
 * selects the equation: 0 the steady one, > 0 the transient step with that
 * squeeze coefficient (the previous level is data and drops out). dP has n
 * entries (0 at the ends); out the relative residual of the linear solve. */
td_status ehl_load_tangent(td_ehl *s, double beta, double *dP, double *dH0, double *relres, int *iterations,
                           td_error *err)
{
    const int N = s->nu, n = s->n;
    const double beta_solved = s->beta;
    s->beta = beta;
    for (int i = 1; i < n - 1; i++) {
        s->diag[i] = diagonal(s, i);
        s->jc[JC_ID][i] = 1.0 / s->diag[i];
    }
    /* the preconditioner of the last Newton steps serves if it was built
     * for this equation (GMRES applies the exact Jacobian) */
    if (!s->have_preconditioner || !same_equation(s->prec_beta, beta) || active_changed(s) || s->tangent_krylov > 16) {
        td_status st = ehl_build_preconditioner(s, err);
        if (st != TD_OK) {
            s->beta = beta_solved;
            s->have_preconditioner = false;
            return st;
        }
        s->have_preconditioner = true;
        memcpy(s->active_built, s->active, (size_t)n);
    }
    double *F = s->F; /* gmres solves J dx = -F */
    memset(F, 0, (size_t)N * sizeof *F);
    F[N - 1] = -1.0 / (s->X[n - 1] - s->X[0]);
    /* the last tangent, if of the same equation and scaling, is a start:
     * along a march it changes little from one position to the next */
    const double scaling = s->ell / s->c;
    bool guess = s->have_tangent && same_equation(s->tangent_beta, beta) && fabs(s->tangent_scaling - scaling) < 1e-12;
    if (guess)
        memcpy(s->dx, s->tangent, (size_t)N * sizeof *s->dx);
    int its = ehl_gmres(s, F, s->dx, 1e-7, guess);
    s->tangent_krylov = its;
    /* the residual actually reached, with the exact product */
    double *w = s->F + N;
    ehl_jacobian_times(s, s->dx, w);
    double num = 0.0, den = 0.0;
    for (int k = 0; k < N; k++) {
        num += (w[k] + F[k]) * (w[k] + F[k]);
        den += F[k] * F[k];
    }
    *relres = sqrt(num / den);
    *iterations = its;
    memcpy(s->tangent, s->dx, (size_t)N * sizeof *s->tangent);
    s->have_tangent = true;
    s->tangent_beta = beta;
    s->tangent_scaling = scaling;
    dP[0] = dP[n - 1] = 0.0;
    for (int i = 1; i < n - 1; i++)
        dP[i] = s->dx[i - 1];
    *dH0 = s->dx[N - 1];
    s->beta = beta_solved;
    for (int i = 1; i < n - 1; i++) {
        s->diag[i] = diagonal(s, i);
        s->jc[JC_ID][i] = 1.0 / s->diag[i];
    }
    for (int k = 0; k < N; k++)
        if (!isfinite(s->dx[k]))
            return td_fail(err, TD_ERR_NOCONV, "EHL: the load derivative is not finite");
    return TD_OK;
}
