/* Where a solve starts (td_ehl_solve tries them in turn): the Hertz
 * pressure, the coarse grids (nested iteration, cold or from a warm start),
 * the previous solution stretched to the new case or extrapolated from the
 * last ones (td_ehl_predict), a continuation in the pressure-viscosity
 * exponent; and the previous time level mapped onto the grid. */
#include <stdbool.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "td_ehl_internal.h"
#include "td_film_formulas.h"

/* v at q, linear between the nodes x (increasing; uniformly spaced by dx
 * from node u0 on, found by a division there, by bisection before),
 * constant beyond the ends. Before node u0 (the stretched inlet, cells of
 * up to a tenth of the distance to the contact) the part curv x^2 of v is
 * taken exactly and the rest interpolated: the film there is mostly the
 * parabola of the gap, which a linear interpolation over such cells would
 * miss by a few 1e-4 of itself. */
double ehl_interpolate_nodes(const double *x, const double *v, int n, int u0, double dx, double q,
                                double curv)
{
    if (u0 > 0 && q < x[u0]) {
        if (q <= x[0])
            return v[0] + curv * (q * q - x[0] * x[0]);
        int lo = 0, hi = u0; /* x[lo] <= q < x[hi] */
        while (hi - lo > 1) {
            int mid = (lo + hi) / 2;
            if (x[mid] <= q)
                lo = mid;
            else
                hi = mid;
        }
        double t = (q - x[lo]) / (x[hi] - x[lo]);
        return (1.0 - t) * (v[lo] - curv * x[lo] * x[lo]) + t * (v[hi] - curv * x[hi] * x[hi]) + curv * q * q;
    }
    const int nl = n - u0;
    double u = (q - x[u0]) / dx;
    if (u <= 0.0)
        return v[u0];
    if (u >= nl - 1)
        return v[n - 1];
    int i = (int)u;
    if (i >= nl - 1)
        i = nl - 2;
    double t = u - i;
    return (1.0 - t) * v[u0 + i] + t * v[u0 + i + 1];
}

double ehl_interpolate(const td_ehl *s, const double *v, double X)
{
    return ehl_interpolate_nodes(s->X, v, s->n, s->u0, s->h, X, 0.0);
}

void ehl_start_hertz(td_ehl *s)
{
    for (int i = 0; i < s->n; i++) {
        double x = s->X[i] / s->kdef; /* in Hertz half-widths */
        s->P[i] = fabs(x) < 1.0 ? sqrt(1.0 - x * x) : 0.0;
    }
    s->P[0] = s->P[s->n - 1] = 0.0;
    ehl_film(s, s->P, 0.0, s->H);
    /* Moes' central film as the starting H0, in Hertz units H = H_M pi/(8M) */
    double target = s->cs.rigid ? 0.1 : td_moes_central(s->moes_m, fmax(s->moes_l, 0.0)) * M_PI / (8.0 * s->moes_m);
    target *= s->kdef * s->kdef; /* H in units of l instead of c */
    s->H0 = target - ehl_interpolate(s, s->H, 0.0);
}

/* The cubic through the coarse nodes J-1..J+2 at x (Lagrange). */
static double cubic_at(const td_ehl *q, int J, double x)
{
    double v = 0.0;
    for (int k = J - 1; k <= J + 2; k++) {
        double w = 1.0;
        for (int l = J - 1; l <= J + 2; l++)
            if (l != k)
                w *= (x - q->X[l]) / (q->X[k] - q->X[l]);
        v += w * q->P[k];
    }
    return v;
}

/* The node of the finer grid s that is node J of its coarse grid. */
static int finer_node(const td_ehl *s, int J)
{
    return J < s->u0 ? J : s->u0 + 2 * (J - s->u0);
}

/* The coarse grid's solution, interpolated (cubic) to this one: the
 * midpoint weights on the lattice, Lagrange's next to the stretched inlet
 * (whose nodes both grids share). */
static void prolongate(td_ehl *s)
{
    const td_ehl *q = s->coarse;
    for (int J = 0; J < q->n; J++)
        s->P[finer_node(s, J)] = q->P[J];
    for (int J = q->u0; J + 1 < q->n; J++) {
        const int f = finer_node(s, J) + 1;
        double v;
        if (J >= 1 && J + 2 < q->n)
            v = J - 1 >= q->u0 ? (-q->P[J - 1] + 9.0 * q->P[J] + 9.0 * q->P[J + 1] - q->P[J + 2]) / 16.0
                               : cubic_at(q, J, s->X[f]);
        else
            v = 0.5 * (q->P[J] + q->P[J + 1]);
        s->P[f] = v > 0.0 ? v : 0.0;
    }
    s->H0 = q->H0;
}

/* A transient step is started from the same step on the coarse grid, its
 * previous film every other node of this one's. */
static void restrict_previous(td_ehl *s)
{
    td_ehl *q = s->coarse;
    for (int J = 0; J < q->n; J++) {
        q->prev_x[J] = s->prev_x[finer_node(s, J)];
        q->prev_rhoh[J] = s->prev_rhoh[finer_node(s, J)];
    }
    q->prev_curv = s->prev_curv;
    q->have_prev = true;
}

/* Does a solve on the coarse grid give a start? A film that vanishes there
 * is still one: the fine grid decides. */
static bool coarse_start(td_status st, const td_ehl_result *r)
{
    return st == TD_OK || st == TD_ERR_NOCONV || (st == TD_ERR_INVALID && r->nodes > 0);
}

/* Cold start on the coarse grid, interpolated to this one. False if the
 * coarse solve failed (then start from Hertz here). */
bool ehl_start_from_coarse(td_ehl *s, const td_ehl_case *c, double dt_s)
{
    td_ehl_result r;
    td_error e;
    if (dt_s > 0.0)
        restrict_previous(s);
    td_status st = td_ehl_solve(s->coarse, c, TD_EHL_START_HERTZ, dt_s, &r, &e);
    if (!coarse_start(st, &r))
        return false;
    prolongate(s);
    return true;
}

/* Warm start on the coarse grid from every other node of the warm start
 * here (P, with the central film hc), interpolated back. Where the
 * cavitation boundary has to move many nodes, Newton moves it about one
 * node an iteration: on the coarser grids that is fewer nodes at a lower
 * cost each, and the grids above then move it the last node or so. */
bool ehl_start_from_coarse_warm(td_ehl *s, const td_ehl_case *c, double dt_s, double hc)
{
    td_ehl *q = s->coarse;
    for (int J = 0; J < q->n; J++)
        q->P[J] = s->P[finer_node(s, J)];
    q->sol = (ehl_solution_scale){.ell = s->ell, .c = s->c, .ph = s->ph, .hc = hc, .w = c->load_n_per_m};
    q->have_solution = true;
    q->history = 0;
    q->predict_order = 0;
    q->have_preconditioner = false;
    q->homotopy = 1.0;
    if (dt_s > 0.0)
        restrict_previous(s);
    td_ehl_result r;
    td_error e;
    td_status st = td_ehl_solve(q, c, TD_EHL_START_WARM, dt_s, &r, &e);
    if (!coarse_start(st, &r))
        return false;
    prolongate(s);
    return true;
}

/* The current solution mapped onto the new case: the same physical
 * pressure profile and central film, or with a prediction the Lagrange
 * extrapolation from the current solution and the ones before it
 * (td_ehl_predict), where all had the same scaling relative to their Hertz
 * widths. */
double ehl_start_warm(td_ehl *s, int order, const double *w)
{
    double hc = s->sol.hc;
    bool same = order > 0 && s->history >= order;
    for (int k = 0; same && k < order; k++)
        same = fabs(s->hist[k].ell / s->hist[k].c - s->sol.ell / s->sol.c) < 1e-12;
    if (same) {
        const double *h0 = s->hist_P[0], *h1 = s->hist_P[1];
        for (int i = 1; i < s->n - 1; i++) {
            double p = w[0] * s->P[i] + w[1] * h0[i] + (order > 1 ? w[2] * h1[i] : 0.0);
            s->P[i] = p > 0.0 ? p : 0.0;
        }
        hc = w[0] * s->sol.hc + w[1] * s->hist[0].hc + (order > 1 ? w[2] * s->hist[1].hc : 0.0);
    }
    /* the old pressure profile stretched like a Hertz contact, x in units
     * of the Hertz half-width, and scaled to carry the new load: a load
     * increment over a fixed domain keeps the film parallel, and along the
     * path the profile follows the contact */
    double ratio = s->ell / s->sol.ell * s->sol.c / s->c;
    double pscale = s->sol.ph / s->ph * s->cs.load_n_per_m / s->sol.w * s->sol.c / s->c;
    if (fabs(ratio - 1.0) > 1e-14 || fabs(pscale - 1.0) > 1e-14) {
        double *old = s->trial;
        memcpy(old, s->P, (size_t)s->n * sizeof *old);
        for (int i = 0; i < s->n; i++) {
            double xo = s->X[i] * ratio;
            s->P[i] = (xo < s->X[0] || xo > s->X[s->n - 1]) ? 0.0 : ehl_interpolate(s, old, xo) * pscale;
        }
        s->P[0] = s->P[s->n - 1] = 0.0;
    }
    ehl_film(s, s->P, 0.0, s->H);
    s->H0 = hc * s->cs.radius_m / (s->ell * s->ell) - ehl_interpolate(s, s->H, 0.0);
    return hc;
}

/* Previous time level, mapped to the current grid in current units. */
void ehl_previous_level(td_ehl *s)
{
    double unit = s->cs.rho0_kg_m3 * s->ell * s->ell / s->cs.radius_m; /* rho0 l^2 / R */
    /* the previous film lives on the same nodes in its own units: uniform
     * from u0 on, with the spacing it had */
    const int u0 = s->u0;
    double dx = s->prev_x[u0 + 1] - s->prev_x[u0];
    for (int i = 0; i < s->n; i++) {
        double v = ehl_interpolate_nodes(s->prev_x, s->prev_rhoh, s->n, u0, dx, s->X[i] * s->ell, s->prev_curv);
        s->rhoh_old[i] = v / unit;
    }
}

/* Cold start on the coarsest grid: Newton from the Hertz pressure, and if
 * that stalls, continuation in the pressure-viscosity exponent (the
 * solution of a less piezoviscous problem is the start of a more
 * piezoviscous one), with the step halved when a stage fails. */
td_status ehl_cold_start_continuation(td_ehl *s, ehl_outcome *o, td_error *err)
{
    ehl_start_hertz(s);
    s->homotopy = 1.0;
    td_status st = ehl_newton(s, 30, false, o, err);
    if (st == TD_OK && o->converged)
        return TD_OK;
    ehl_start_hertz(s);
    double done = 0.0, step = 0.25;
    s->homotopy = 0.0;
    st = ehl_newton(s, s->o.max_cycles, false, o, err);
    if (st != TD_OK || !o->converged)
        return st;
    td_ehl_state *saved = td_ehl_state_save(s);
    if (!saved)
        return td_fail(err, TD_ERR_NOMEM, "out of memory in the EHL continuation");
    while (done < 1.0) {
        double next = fmin(1.0, done + step);
        s->homotopy = next;
        st = ehl_newton(s, 20, false, o, err);
        if (st == TD_OK && o->converged) {
            done = next;
            step *= 1.5;
            td_ehl_state_free(saved);
            if (!(saved = td_ehl_state_save(s)))
                return td_fail(err, TD_ERR_NOMEM, "out of memory in the EHL continuation");
        } else {
            memcpy(s->P, saved->P, (size_t)s->n * sizeof *s->P);
            s->H0 = saved->H0;
            step *= 0.5;
            if (step < 1.0 / 128.0)
                break;
        }
    }
    td_ehl_state_free(saved);
    s->homotopy = 1.0;
    if (done < 1.0 && st == TD_OK)
        return ehl_newton(s, s->o.max_cycles, false, o, err);
    return st;
}

void td_ehl_predict(td_ehl *s, int order, const double at[4])
{
    s->predict_order = 0;
    if (order < 1 || order > 2)
        return;
    /* Lagrange weights of the nodes at[1..order+1] at at[0] */
    for (int k = 1; k <= order + 1; k++) {
        double w = 1.0;
        for (int l = 1; l <= order + 1; l++)
            if (l != k) {
                double d = at[k] - at[l];
                if (!(fabs(d) > 0.0) || !isfinite(d))
                    return;
                w *= (at[0] - at[l]) / d;
            }
        s->predict_w[k - 1] = w;
    }
    s->predict_order = order;
}
