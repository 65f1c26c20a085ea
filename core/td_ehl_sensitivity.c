/* The load derivative of a converged EHL solution (td_ehl_load_sensitivity,
 * docs/model.md section 6): the tangent by one linear solve with the
 * Newton Jacobian (td_ehl_newton.c), then the film, the mid-film shear
 * stress and speed and the node loads from it; and the shear and speed at
 * a node, which the result reports too. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "td_ehl_internal.h"
#include "td_rheology.h"

/* The shear stresses on both surfaces and the mid-film speed at node i
 * for the pressure P and film H (dimensionless). */
void ehl_node_shear(const td_ehl *s, const double *P, const double *H, int i, double *tau_p, double *tau_g,
                       double *u_mid)
{
    const int n = s->n;
    const double hscale = s->ell * s->ell / s->cs.radius_m;
    int a = i > 0 ? i - 1 : i, b = i < n - 1 ? i + 1 : i;
    double p = P[i] > 0.0 ? P[i] : 0.0, eb, dl;
    ehl_viscosity(s, p, &eb, &dl);
    td_film_point f = {s->cs.eta0_pa_s * eb, ehl_positive_film(H[i]) * hscale,
                       s->ph / s->ell * (P[b] - P[a]) / s->gd[i], s->cs.u_p_m_s, s->cs.u_g_m_s,
                       s->cs.tau0_pa};
    *tau_p = td_ree_eyring_surface_stress(&f);
    *tau_g = *tau_p + f.h * f.p_x;
    *u_mid = td_ree_eyring_velocity(&f, *tau_p, 0.5 * f.h);
}

td_status td_ehl_load_sensitivity(td_ehl *s, double dt_s, td_ehl_sensitivity *out, td_error *err)
{
    memset(out, 0, sizeof *out);
    if (!s->have_solution)
        return td_fail(err, TD_ERR_INVALID, "EHL: a load derivative needs a converged solution");
    if (dt_s < 0.0 || !isfinite(dt_s))
        return td_fail(err, TD_ERR_INVALID, "EHL: time step %g s; it must be 0 (steady) or positive", dt_s);
    const int n = s->n;
    if (!s->sens && !(s->sens = malloc((size_t)n * 9 * sizeof *s->sens)))
        return td_fail(err, TD_ERR_NOMEM, "out of memory for the EHL load derivative");
    double *dP = s->sens, *dH = dP + n, *dh = dH + n, *dtau = dh + n, *du = dtau + n, *Pt = du + n, *Ht = Pt + n,
           *xm = Ht + n, *wl = xm + n;
    double dH0, relres;
    int its;
    /* a restored state: the per-node properties, factors and active set
     * of its own equation first */
    if (!s->jacobian_current) {
        for (int i = 0; i < n; i++) {
            s->rhoh_old[i] = 0.0;
            s->epsfac[i] = s->wfac[i] = 1.0;
        }
        if (s->beta > 0.0) {
            if (!s->have_prev)
                return td_fail(err, TD_ERR_INVALID, "EHL: the restored transient state has no previous level");
            ehl_previous_level(s);
        }
        ehl_linearize(s);
    }
    const double beta = dt_s > 0.0 ? s->ell / (s->ue * dt_s) : 0.0;
    td_status st = ehl_load_tangent(s, beta, dP, &dH0, &relres, &its, err);
    if (st != TD_OK)
        return st;
    if (s->cs.rigid)
        for (int i = 0; i < n; i++)
            dH[i] = dH0;
    else {
        ehl_deform(s, dP, dH);
        for (int i = 0; i < n; i++)
            dH[i] += dH0;
    }
    /* per unit of the dimensional load: the target is w / (p_h l) */
    const double per_w = 1.0 / (s->ph * s->ell), hscale = s->ell * s->ell / s->cs.radius_m;
    double big = 0.0;
    for (int i = 0; i < n; i++)
        big = fmax(big, fmax(fabs(dP[i]), fabs(dH[i])));
    /* the shear and speed are explicit in P, H and the gradient: their
     * derivative along (dP, dH) by a central difference of a step small
     * enough (1e-6 of the state) for a truncation of 1e-12 */
    const double e = big > 0.0 ? 1e-6 / big : 1.0;
    double tp[2], tg[2], um[2];
    for (int i = 0; i < n; i++) {
        for (int side = 0; side < 2; side++) {
            double sg = side ? -e : e;
            for (int j = i - 1; j <= i + 1; j++)
                if (j >= 0 && j < n) {
                    Pt[j] = s->P[j] + sg * dP[j];
                    Ht[j] = s->H[j] + sg * dH[j];
                }
            ehl_node_shear(s, Pt, Ht, i, &tp[side], &tg[side], &um[side]);
        }
        dtau[i] = (0.5 * (tp[0] + tg[0]) - 0.5 * (tp[1] + tg[1])) / (2.0 * e) * per_w;
        du[i] = (um[0] - um[1]) / (2.0 * e) * per_w;
        dh[i] = dH[i] * hscale * per_w;
        xm[i] = s->X[i] * s->ell;
        /* the node's load: its pressure over its cell (ehl_load's sum) */
        wl[i] = i > 0 && i < n - 1 && s->P[i] > 0.0 ? s->P[i] * s->ph * s->lw[i] * s->h * s->ell : 0.0;
    }
    out->nodes = n;
    out->load_n_per_m = wl;
    out->uniform_from = s->u0;
    out->x_m = xm;
    out->dh_dw = dh;
    out->dtau_mid_dw = dtau;
    out->du_mid_dw = du;
    out->half_width_m = s->c;
    out->length_scale_m = s->ell;
    out->residual = relres;
    out->iterations = its;
    if (!(relres < 1e-6))
        return td_fail(err, TD_ERR_NOCONV, "EHL: the load derivative's linear solve reached a residual of %.3g only",
                       relres);
    return TD_OK;
}
