#include "td_ehl.h"

#include <dlfcn.h>
#include <fftw3.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "td_ehl_internal.h"
#include "td_rheology.h"

/* FFTW's planner is process-global and not thread-safe: plan creation and
 * destruction go through this lock (execution is thread-safe). The one
 * global of the library, and only because FFTW has one. */
static pthread_mutex_t fftw_planner_lock = PTHREAD_MUTEX_INITIALIZER;




void td_ehl_opts_default(td_ehl_opts *o)
{
    o->nodes = 961;
    o->x_in = -4.5;
    o->x_out = 1.5;
    o->max_cycles = 40;
    o->tol = 1e-8;
    o->load_tol = 1e-8;
    o->far_cells = 0;
    o->x_far = 0.0;
}

int td_ehl_opts_nodes(const td_ehl_opts *o)
{
    return o->nodes + (o->far_cells > 0 ? o->far_cells : 0);
}


/* ---- public ---- */

td_status td_ehl_check_case(const td_ehl_case *c, td_error *err)
{
    struct {
        const char *what;
        double v;
    } positive[] = {{"load", c->load_n_per_m}, {"radius", c->radius_m},
                    {"reduced modulus", c->reduced_modulus_pa}, {"viscosity eta0", c->eta0_pa_s},
                    {"density rho0", c->rho0_kg_m3}, {"Eyring stress tau0", c->tau0_pa}};
    for (size_t i = 0; i < sizeof positive / sizeof positive[0]; i++)
        if (isnan(positive[i].v)) /* no nan in a message: say what it is (+inf is allowed: tau0 of a Newtonian oil) */
            return td_fail(err, TD_ERR_INVALID, "EHL: the %s is not a number (it overflowed before the solve)",
                           positive[i].what);
        else if (!(positive[i].v > 0.0))
            return td_fail(err, TD_ERR_INVALID, "EHL: the %s is %g; it must be positive", positive[i].what,
                           positive[i].v);
    double ue = 0.5 * (c->u_p_m_s + c->u_g_m_s);
    if (!(ue > 0.0) || !isfinite(c->u_p_m_s) || !isfinite(c->u_g_m_s))
        return td_fail(err, TD_ERR_INVALID,
                       "EHL: the entrainment speed (u_p + u_g)/2 = %g m/s; it must be positive (the "
                       "film needs the surfaces to drag oil into the contact)",
                       ue);
    if (!(c->alpha_per_pa >= 0.0) || !isfinite(c->alpha_per_pa))
        return td_fail(err, TD_ERR_INVALID, "EHL: alpha = %g 1/Pa; it must be 0 or positive", c->alpha_per_pa);
    if (!(c->length_scale_m >= 0.0) || !isfinite(c->length_scale_m))
        return td_fail(err, TD_ERR_INVALID, "EHL: length scale %g m; it must be 0 (the Hertz half-width) or positive",
                       c->length_scale_m);
    /* the Moes parameters of scale(): each input positive and finite can
     * still give a dimensionless speed that underflows (a speed or a
     * viscosity of 1e-320) and an M that is not a number */
    const double ER = c->reduced_modulus_pa * c->radius_m, U = c->eta0_pa_s * ue / ER;
    const double M = c->load_n_per_m / ER / sqrt(2.0 * U), L = c->alpha_per_pa * c->reduced_modulus_pa * pow(2.0 * U, 0.25);
    if (!isfinite(M) || !isfinite(L) || !(U > 0.0)) {
        td_fail(err, TD_ERR_INVALID,
                "EHL: the dimensionless speed eta0 u_e / (E' R) underflows to %g (u_e = %g m/s, eta0 = %g Pa s): no "
                "film can be computed; raise operating.speed_pinion_rpm or lubricant.eta0_pa_s",
                U, ue, c->eta0_pa_s);
        td_error_blame(err, "operating.speed_pinion_rpm");
        return TD_ERR_INVALID;
    }
    return TD_OK;
}

/* OpenBLAS's threaded build spins worker threads that cost more than the
 * small banded solves they would share (and steal the other core from a
 * parallel sweep): keep it single-threaded when the BLAS is OpenBLAS. */
static void single_threaded_blas_once(void)
{
    void (*set)(int) = (void (*)(int))dlsym(RTLD_DEFAULT, "openblas_set_num_threads");
    int (*shutdown)(void) = (int (*)(void))dlsym(RTLD_DEFAULT, "blas_thread_shutdown_");
    if (set)
        set(1);
    /* the idle workers keep polling (sched_yield) after that; stop them */
    if (set && shutdown)
        shutdown();
}

void td_ehl_runtime_init(void)
{
    static pthread_once_t once = PTHREAD_ONCE_INIT;
    pthread_once(&once, single_threaded_blas_once);
}

/* A solver on the grid of o; a coarse grid of a stretched one takes its
 * inlet nodes from the finer grid (every other one). */
static td_ehl *create(const td_ehl_opts *o, const double *finer, td_error *err)
{
    td_ehl_runtime_init();
    const int far = o->far_cells;
    if (o->nodes < 33 || o->nodes > 16385) {
        td_fail(err, TD_ERR_INVALID, "EHL: %d nodes; use 33 to 16385 (241, 481, 961, 1921 ...)", o->nodes);
        return NULL;
    }
    if (!(o->x_in <= -1.0 - 1e-9) || !(o->x_out >= 1.0 + 1e-9) || !isfinite(o->x_in) || !isfinite(o->x_out)) {
        td_fail(err, TD_ERR_INVALID,
                "EHL: domain [%g, %g] half-widths does not contain the Hertz zone [-1, 1]; the paper "
                "uses [-4.5, 1.5]",
                o->x_in, o->x_out);
        return NULL;
    }
    if (o->max_cycles < 1 || !(o->tol > 0.0) || !(o->load_tol > 0.0)) {
        td_fail(err, TD_ERR_INVALID, "EHL: iterations %d, tol %g, load_tol %g: need positive values",
                o->max_cycles, o->tol, o->load_tol);
        return NULL;
    }
    const double h = (o->x_out - o->x_in) / (o->nodes - 1);
    /* the stretched cells must grow (ratio > 1) away from the lattice (a
     * coarse grid has its finer grid's) */
    if (far < 0 || far > 4096 ||
        (far > 0 && !finer && (!isfinite(o->x_far) || !(o->x_far < o->x_in - far * h * (1.0 + 1e-9))))) {
        td_fail(err, TD_ERR_INVALID,
                "EHL: a stretched inlet of %d cells to %g half-widths; it needs 0 to 4096 cells reaching beyond "
                "x_in - cells x spacing = %g",
                far, o->x_far, o->x_in - far * h);
        return NULL;
    }
    td_ehl *s = calloc(1, sizeof *s);
    if (!s) {
        td_fail(err, TD_ERR_NOMEM, "out of memory for the EHL solver");
        return NULL;
    }
    s->o = *o;
    const int n = td_ehl_opts_nodes(o);
    s->n = n;
    s->nu = n - 1;
    s->u0 = far;
    s->h = h;
    s->couplings = MAX_BAND;
    s->kl = MAX_BAND + 3;
    s->ku = MAX_BAND + 2;
    s->ldab = 2 * s->kl + s->ku + 1; /* the storage, for the widest band */
    const size_t N = (size_t)s->nu;
    double **arrays[] = {&s->K, &s->P, &s->H, &s->rho, &s->drho, &s->etab, &s->dleta, &s->eps,
                         &s->epsfac, &s->wfac, &s->rhoh_old, &s->L, &s->diag, &s->trial, &s->dH,
                         &s->tmp, &s->hcol, &s->z2, &s->de, &s->dw, &s->drh,
                         &s->fe_g, &s->fe_p, &s->fe_h, &s->fw_g, &s->fw_p, &s->fw_h,
                         &s->rw, &s->re, &s->pq, &s->wc0, &s->wc1, &s->wc2, &s->lw, &s->gd,
                         &s->ef, &s->efl, &s->efr};
    const size_t narrays = sizeof arrays / sizeof arrays[0];
    s->node_arrays = 1 + (int)narrays + JC_COUNT;
    s->X = calloc((size_t)n * (size_t)s->node_arrays, sizeof *s->X);
    s->active = calloc((size_t)n * 2, 1);
    s->F = calloc(N * 2, sizeof *s->F);
    s->dx = calloc(N * 2, sizeof *s->dx);
    s->V = calloc(N * (KRYLOV + 1), sizeof *s->V);
    s->Z = calloc(N * KRYLOV, sizeof *s->Z);
    s->hess = calloc((KRYLOV + 1) * (KRYLOV + 1) + 3 * (KRYLOV + 1), sizeof *s->hess);
    s->band = calloc((size_t)s->ldab * N, sizeof *s->band);
    s->ipiv = calloc(N, sizeof *s->ipiv);
    s->prev_x = calloc((size_t)n * 5, sizeof *s->prev_x);
    s->out = calloc((size_t)n * 6, sizeof *s->out);
    /* the lattice's FFT: zero padding to twice its length for a linear convolution */
    const int nl = n - far;
    s->m = 1;
    while (s->m < 2 * nl)
        s->m *= 2;
    s->fin = fftw_alloc_real((size_t)s->m);
    s->fout = fftw_alloc_complex((size_t)s->m / 2 + 1);
    s->khat = fftw_alloc_complex((size_t)s->m / 2 + 1);
    if (far > 0)
        s->dcol = malloc(((size_t)n * (size_t)far + (size_t)far * (size_t)(n - 2 - far)) * sizeof *s->dcol);
    if (!s->X || !s->active || !s->F || !s->dx || !s->V || !s->Z || !s->hess || !s->band || !s->ipiv ||
        !s->prev_x || !s->out || !s->fin || !s->fout || !s->khat || (far > 0 && !s->dcol)) {
        td_fail(err, TD_ERR_NOMEM, "out of memory for an EHL solver of %d nodes", n);
        td_ehl_free(s);
        return NULL;
    }
    s->active_built = s->active + n;
    s->tangent = s->dx + N;
    for (size_t a = 0; a < narrays; a++)
        *arrays[a] = s->X + (a + 1) * (size_t)n;
    for (int k = 0; k < JC_COUNT; k++)
        s->jc[k] = s->X + (1 + narrays + (size_t)k) * (size_t)n;
    s->rot_c = s->hess + (KRYLOV + 1) * (KRYLOV + 1);
    s->rot_s = s->rot_c + (KRYLOV + 1);
    s->g = s->rot_s + (KRYLOV + 1);
    s->prev_rhoh = s->prev_x + n;
    s->hist_P[0] = s->prev_x + 2 * n;
    s->hist_P[1] = s->prev_x + 3 * n;
    s->entry_P = s->prev_x + 4 * n;
    ehl_build_grid(s, finer);
    ehl_grid_coefficients(s);
    for (int i = 0; i < n; i++) {
        s->K[i] = ehl_uniform_kernel(i, s->h);
        s->epsfac[i] = s->wfac[i] = 1.0;
        s->efl[i] = s->efr[i] = 0.5; /* the faces of the lattice keep these */
    }
    if (far > 0) {
        s->drow = s->dcol + (size_t)n * (size_t)far;
        ehl_direct_couplings(s);
    }
    pthread_mutex_lock(&fftw_planner_lock);
    s->fwd = fftw_plan_dft_r2c_1d(s->m, s->fin, s->fout, FFTW_ESTIMATE);
    s->bwd = fftw_plan_dft_c2r_1d(s->m, s->fout, s->fin, FFTW_ESTIMATE);
    pthread_mutex_unlock(&fftw_planner_lock);
    /* the kernel, extended symmetrically for a linear (not circular) convolution */
    memset(s->fin, 0, (size_t)s->m * sizeof *s->fin);
    for (int k = 0; k < nl; k++) {
        s->fin[k] = s->K[k];
        if (k > 0)
            s->fin[s->m - k] = s->K[k];
    }
    fftw_execute(s->fwd);
    memcpy(s->khat, s->fout, ((size_t)s->m / 2 + 1) * sizeof *s->khat);
    /* a cold start is solved on a coarser grid first (nested iteration):
     * Newton from the Hertz pressure is slow on fine grids, fast from the
     * interpolated coarse solution (every other node of the lattice, the
     * same stretched inlet) */
    if (o->nodes >= 121 && (o->nodes - 1) % 2 == 0) {
        td_ehl_opts co = *o;
        co.nodes = (o->nodes - 1) / 2 + 1;
        s->coarse = create(&co, s->X, err);
        if (!s->coarse) {
            td_ehl_free(s);
            return NULL;
        }
    }
    return s;
}

td_ehl *td_ehl_create(const td_ehl_opts *o, td_error *err)
{
    return create(o, NULL, err);
}

void td_ehl_free(td_ehl *s)
{
    if (!s)
        return;
    td_ehl_free(s->coarse);
    if (s->fwd) {
        pthread_mutex_lock(&fftw_planner_lock);
        fftw_destroy_plan(s->fwd);
        fftw_destroy_plan(s->bwd);
        pthread_mutex_unlock(&fftw_planner_lock);
    }
    fftw_free(s->fin);
    fftw_free(s->fout);
    fftw_free(s->khat);
    free(s->X);
    free(s->active);
    free(s->F);
    free(s->dx);
    free(s->V);
    free(s->Z);
    free(s->hess);
    free(s->band);
    free(s->ipiv);
    free(s->prev_x);
    free(s->out);
    free(s->sens);
    free(s->dcol);
    free(s);
}

/* Scaling of a case: Hertz half-width and pressure, Moes parameters. */
static void scale(td_ehl *s, const td_ehl_case *c)
{
    s->cs = *c;
    const double R = c->radius_m, E = c->reduced_modulus_pa, w = c->load_n_per_m;
    double W = w / (E * R);
    s->ue = 0.5 * (c->u_p_m_s + c->u_g_m_s);
    double U = c->eta0_pa_s * s->ue / (E * R), G = c->alpha_per_pa * E;
    s->c = R * sqrt(8.0 * W / M_PI);
    s->ph = E * sqrt(W / (2.0 * M_PI));
    s->ell = c->length_scale_m > 0.0 ? c->length_scale_m : s->c;
    s->kdef = s->c / s->ell;
    s->load_target = 0.5 * M_PI * s->kdef;
    s->lambda = 12.0 * c->eta0_pa_s * s->ue * R * R / (s->ell * s->ell * s->ell * s->ph);
    s->moes_m = W / sqrt(2.0 * U);
    s->moes_l = G * pow(2.0 * U, 0.25);
    /* the preconditioner's deformation couplings: at light loads (M of a
     * few) the Reynolds terms dominate the rows and 8 neighbours do; at
     * heavy loads the film is nearly flat over the Hertz zone, the rows are
     * the deformation's, and a narrow band costs many more Krylov
     * iterations than a wide one (M = 20: it does not converge with 16) */
    int couplings = (int)lround(6.0 * s->moes_m);
    s->couplings = couplings < 8 ? 8 : couplings > MAX_BAND ? MAX_BAND : couplings;
    if (c->viscosity == TD_VISCOSITY_ROELANDS) {
        s->visc_a = log(c->eta0_pa_s) + 9.67;
        s->visc_b = td_roelands_z0(c->alpha_per_pa, c->eta0_pa_s);
    } else {
        s->visc_a = c->alpha_per_pa * s->ph;
        s->visc_b = 0.0;
    }
    s->dens_a = 0.6e-9 * s->ph;
    s->dens_b = 1.7e-9 * s->ph;
}


static void fill_result(td_ehl *s, td_ehl_result *r, double t0)
{
    const int n = s->n;
    const double R = s->cs.radius_m, hscale = s->ell * s->ell / R;
    double *x = s->out, *p = x + n, *h = x + 2 * n, *tp = x + 3 * n, *tg = x + 4 * n, *um = x + 5 * n;
    double traction = 0.0;
    for (int i = 0; i < n; i++) {
        x[i] = s->X[i] * s->ell;
        p[i] = s->P[i] * s->ph;
        h[i] = s->H[i] * hscale;
        ehl_node_shear(s, s->P, s->H, i, &tp[i], &tg[i], &um[i]);
        if (s->P[i] > 0.0)
            traction += tp[i] * (s->h * s->lw[i]) * s->ell;
    }
    r->nodes = n;
    r->uniform_from = s->u0;
    r->X = s->X;
    r->P = s->P;
    r->H = s->H;
    r->x_m = x;
    r->p_pa = p;
    r->h_m = h;
    r->tau_p_pa = tp;
    r->tau_g_pa = tg;
    r->u_mid_m_s = um;
    r->load_n_per_m = s->cs.load_n_per_m;
    r->radius_m = R;
    r->u_entrain_m_s = s->ue;
    r->u_slide_m_s = s->cs.u_p_m_s - s->cs.u_g_m_s;
    r->half_width_m = s->c;
    r->p_hertz_pa = s->ph;
    r->moes_m = s->moes_m;
    r->moes_l = s->moes_l;
    r->lambda = s->lambda;
    r->H0 = s->H0;
    r->h_central_m = ehl_interpolate(s, s->H, 0.0) * hscale;
    int imin = 0, imax = 0, ispike = -1;
    for (int i = 1; i < n; i++) {
        if (s->H[i] < s->H[imin])
            imin = i;
        if (s->P[i] > s->P[imax])
            imax = i;
    }
    for (int i = 1; i < n - 1; i++)
        if (s->P[i] > 0.0 && s->P[i] > s->P[i - 1] && s->P[i] >= s->P[i + 1])
            ispike = i;
    r->h_min_m = s->H[imin] * hscale;
    r->x_h_min_m = x[imin];
    r->p_max_pa = p[imax];
    r->x_p_max_m = x[imax];
    r->spike_p_pa = ispike >= 0 ? p[ispike] : p[imax];
    r->spike_x_m = ispike >= 0 ? x[ispike] : x[imax];
    r->traction_n_per_m = traction;
    r->friction_coefficient = fabs(traction) / s->cs.load_n_per_m;
    r->solve_ms = td_now_ms() - t0;
}


td_status td_ehl_solve(td_ehl *s, const td_ehl_case *c, td_ehl_start start, double dt_s,
                       td_ehl_result *out, td_error *err)
{
    double t0 = td_now_ms();
    memset(out, 0, sizeof *out);
    td_status st = td_ehl_check_case(c, err);
    if (st != TD_OK)
        return st;
    if (dt_s < 0.0 || !isfinite(dt_s))
        return td_fail(err, TD_ERR_INVALID, "EHL: time step %g s; it must be 0 (steady) or positive", dt_s);
    if (dt_s > 0.0 && !s->have_prev)
        return td_fail(err, TD_ERR_INVALID, "EHL: a transient step needs a previous state (td_ehl_commit)");
    scale(s, c);
    if (s->kdef >= -s->o.x_in || s->kdef >= s->o.x_out)
        return td_fail(err, TD_ERR_INVALID,
                       "EHL: the Hertz zone (half-width %.4g um) does not fit in the domain [%g, %g] x %.4g um",
                       s->c * 1e6, s->o.x_in, s->o.x_out, s->ell * 1e6);
    s->homotopy = 1.0;
    s->beta = dt_s > 0.0 ? s->ell / (s->ue * dt_s) : 0.0;
    for (int i = 0; i < s->n; i++) {
        s->rhoh_old[i] = 0.0;
        s->epsfac[i] = s->wfac[i] = 1.0;
    }
    if (s->beta > 0.0)
        ehl_previous_level(s);
    ehl_outcome o = {0, HUGE_VAL, HUGE_VAL, false};
    /* the solution this solve starts from becomes the history of the next
     * prediction if it succeeds */
    s->have_entry = s->have_solution;
    if (s->have_entry) {
        memcpy(s->entry_P, s->P, (size_t)s->n * sizeof *s->P);
        s->entry = s->sol;
    }
    const int order = s->predict_order;
    const double w[3] = {s->predict_w[0], s->predict_w[1], s->predict_w[2]};
    s->predict_order = 0;
    bool warm = start == TD_EHL_START_WARM && s->have_solution;
    if (!warm)
        s->have_preconditioner = false;
    if (warm && order > 0) {
        /* a prediction that does not converge fast was a bad one (a march
         * past a jump): then the plain warm start */
        ehl_start_warm(s, order, w);
        st = ehl_newton(s, 8, true, &o, err);
        if (st != TD_OK || !o.converged) {
            memcpy(s->P, s->entry_P, (size_t)s->n * sizeof *s->P);
            s->have_preconditioner = false;
            ehl_start_warm(s, 0, w);
            st = ehl_newton(s, s->o.max_cycles, true, &o, err);
        }
    } else if (warm) {
        ehl_start_warm(s, 0, w);
        st = ehl_newton(s, s->o.max_cycles, true, &o, err);
    }
    /* a warm start that stalls (the cavitation boundary far from where it
     * was): the same start on the coarse grids first */
    if (warm && (st != TD_OK || !o.converged) && s->coarse) {
        memcpy(s->P, s->entry_P, (size_t)s->n * sizeof *s->P);
        s->have_preconditioner = false;
        double hc = ehl_start_warm(s, 0, w);
        if (ehl_start_from_coarse_warm(s, c, dt_s, hc))
            st = ehl_newton(s, s->o.max_cycles, true, &o, err);
    }
    /* a cold start, or a warm start too far from the new case (a sudden
     * jump of load or speed): start over from the coarse grids */
    if (!warm || st != TD_OK || !o.converged) {
        s->have_preconditioner = false;
        if (s->coarse && ehl_start_from_coarse(s, c, dt_s))
            st = ehl_newton(s, s->o.max_cycles, false, &o, err);
        else
            st = ehl_cold_start_continuation(s, &o, err);
    }
    if (st != TD_OK) {
        s->have_solution = false; /* never hand NaN on: start from Hertz next time */
        td_fail(err, TD_ERR_NOCONV,
                "EHL solver diverged after %d iterations (w = %g N/m, R = %g mm, u_e = %g m/s, M = %.3g, "
                "L = %.3g)",
                o.iterations, c->load_n_per_m, c->radius_m * 1e3, s->ue, s->moes_m, s->moes_l);
        return TD_ERR_NOCONV;
    }
    if (s->have_entry) {
        double *t = s->hist_P[1];
        s->hist_P[1] = s->hist_P[0];
        s->hist[1] = s->hist[0];
        s->hist_P[0] = s->entry_P;
        s->hist[0] = s->entry;
        s->entry_P = t;
        s->history = s->history < 2 ? s->history + 1 : 2;
    } else
        s->history = 0;
    s->have_solution = true;
    s->sol.ell = s->ell;
    s->sol.c = s->c;
    s->sol.ph = s->ph;
    s->sol.w = c->load_n_per_m;
    fill_result(s, out, t0);
    s->sol.hc = out->h_central_m;
    out->cycles = o.iterations;
    out->residual = o.residual;
    out->load_error = o.load_error;
    out->converged = o.converged;
    if (!o.converged)
        return td_fail(err, TD_ERR_NOCONV,
                       "EHL solver did not converge in %d iterations: residual %.3g (tolerance %.3g), "
                       "load error %.3g (tolerance %.3g)",
                       o.iterations, o.residual, s->o.tol, o.load_error, s->o.load_tol);
    /* A film at or below the clamp of ehl_positive_film means Newton converged on
     * the clamp, not on a lubricated contact: the numbers (negative films, a
     * tangential damping of 1e12) would be wrong without looking wrong. */
    double hmin = HUGE_VAL;
    for (int i = 0; i < s->n; i++)
        hmin = fmin(hmin, s->H[i]);
    if (!(ehl_positive_film(hmin) == hmin) || !(out->h_min_m > 0.0)) {
        s->have_solution = false;
        return td_fail(err, TD_ERR_INVALID,
                       "EHL: the oil film vanishes (h_min = %.3g um): the surfaces would touch, which the "
                       "smooth-surface EHL model cannot describe (w = %g N/m, u_e = %g m/s, eta0 = %g Pa s); "
                       "raise the viscosity or the speed, or lower the load",
                       out->h_min_m * 1e6, c->load_n_per_m, s->ue, c->eta0_pa_s);
    }
    return TD_OK;
}

void td_ehl_commit(td_ehl *s)
{
    if (!s->have_solution)
        return;
    ehl_properties(s, s->P, s->H);
    double unit = s->cs.rho0_kg_m3 * s->ell * s->ell / s->cs.radius_m;
    for (int i = 0; i < s->n; i++) {
        s->prev_x[i] = s->X[i] * s->ell;
        s->prev_rhoh[i] = s->rho[i] * ehl_positive_film(s->H[i]) * unit;
    }
    s->prev_curv = s->cs.rho0_kg_m3 / (2.0 * s->cs.radius_m); /* rho0 x^2 / 2R, the gap's parabola */
    s->have_prev = true;
}

td_ehl_state *td_ehl_state_save(const td_ehl *s)
{
    td_ehl_state *st = malloc(sizeof *st);
    if (!st)
        return NULL;
    const size_t n = (size_t)s->n;
    st->n = s->n;
    const bool lin = s->jacobian_current;
    st->P = malloc(n * (3 + (lin ? (size_t)s->node_arrays : 0)) * sizeof *st->P + (lin ? n : 0));
    if (!st->P) {
        free(st);
        return NULL;
    }
    st->nodes = NULL;
    st->active = NULL;
    if (lin) {
        st->nodes = st->P + 3 * n;
        st->active = (unsigned char *)(st->nodes + n * (size_t)s->node_arrays);
        memcpy(st->nodes, s->X, n * (size_t)s->node_arrays * sizeof *st->nodes);
        st->node_arrays = s->node_arrays;
        memcpy(st->active, s->active, n);
    }
    st->prev_x = st->P + n;
    st->prev_rhoh = st->P + 2 * n;
    memcpy(st->P, s->P, n * sizeof *st->P);
    memcpy(st->prev_x, s->prev_x, n * sizeof *st->prev_x);
    memcpy(st->prev_rhoh, s->prev_rhoh, n * sizeof *st->prev_rhoh);
    st->have_prev = s->have_prev;
    st->prev_curv = s->prev_curv;
    st->H0 = s->H0;
    st->sol = s->sol;
    st->beta = s->beta;
    st->cs = s->cs;
    st->have_solution = s->have_solution;
    return st;
}

void td_ehl_state_restore(td_ehl *s, const td_ehl_state *st)
{
    const size_t n = (size_t)st->n;
    memcpy(s->P, st->P, n * sizeof *st->P);
    memcpy(s->prev_x, st->prev_x, n * sizeof *s->prev_x);
    memcpy(s->prev_rhoh, st->prev_rhoh, n * sizeof *s->prev_rhoh);
    s->have_prev = st->have_prev;
    s->prev_curv = st->prev_curv;
    s->H0 = st->H0;
    s->sol = st->sol;
    s->have_solution = st->have_solution;
    if (st->have_solution)
        scale(s, &st->cs);
    s->beta = st->beta;
    s->homotopy = 1.0; /* a saved state is a solution of the full problem */
    if (st->nodes && st->node_arrays == s->node_arrays) {
        memcpy(s->X, st->nodes, n * (size_t)s->node_arrays * sizeof *s->X);
        memcpy(s->active, st->active, n);
        s->jacobian_current = true;
        return;
    }
    ehl_film(s, s->P, s->H0, s->H);
    s->jacobian_current = false;
}

void td_ehl_state_free(td_ehl_state *st)
{
    if (st)
        free(st->P);
    free(st);
}
