#include "td_ehl.h"

#include <dlfcn.h>
#include <fftw3.h>
#include <lapacke.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "td_ehl_internal.h"
/* after fftw3.h: the BLAS's header brings complex.h, which would change fftw_complex */
#include <cblas.h>
#include "td_film_formulas.h"
#include "td_rheology.h"

/* FFTW's planner is process-global and not thread-safe: plan creation and
 * destruction go through this lock (execution is thread-safe). The one
 * global of the library, and only because FFTW has one. */
static pthread_mutex_t fftw_planner_lock = PTHREAD_MUTEX_INITIALIZER;




struct td_ehl_state {
    int n;
    double *P;
    double H0, beta;
    ehl_solution_scale sol;
    td_ehl_case cs; /* the case solved: restoring rebuilds its scaling */
    bool have_solution;
    double *prev_x, *prev_rhoh; /* the previous time level (td_ehl_commit) */
    double prev_curv;
    bool have_prev;
    /* with a converged solution: every per-node array of the solver (its
     * properties, Yang-Wen factors and derivatives, active set, Jacobian
     * coefficients), so that a solver it is restored into can take the
     * load derivative without linearising again */
    double *nodes;
    int node_arrays;
    unsigned char *active;
};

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

/* ---- the grid ----
 * Uniform (the paper's): nodes x_in + i h. With a stretched inlet: the
 * same uniform nodes over [x_in, x_out] (the lattice, where the pressure
 * varies on the scale of the Hertz zone) and before them far_cells cells
 * growing by a constant ratio r, the first r h long, to x_far: the long,
 * slowly varying inlet that floods a light load then costs a few dozen
 * nodes instead of thousands, and the ratio of neighbouring spacings is r
 * everywhere (no jump that would cost the finite volumes an order). */

/* r + r^2 + ... + r^m */
static double geometric_sum(double r, int m)
{
    double sum = 0.0, t = 1.0;
    for (int q = 0; q < m; q++) {
        t *= r;
        sum += t;
    }
    return sum;
}

/* The ratio r > 1 with h (r + r^2 + ... + r^m) = length (> m h). */
static double growth_ratio(double h, int m, double length)
{
    const double target = length / h;
    double lo = 1.0, hi = 2.0;
    while (geometric_sum(hi, m) < target)
        hi *= 2.0;
    for (int k = 0; k < 200 && hi - lo > 1e-15 * hi; k++) {
        double mid = 0.5 * (lo + hi);
        if (geometric_sum(mid, m) < target)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

/* The nodes. A coarse grid (the nested starts) takes every other node of
 * the finer lattice and all of its stretched inlet: halving those few
 * cells too would leave the coarsest grids two or four cells for tens of
 * half-widths, on which Newton finds no useful start. */
static void build_grid(td_ehl *s, const double *finer)
{
    const int n = s->n, u0 = s->u0;
    for (int k = 0; u0 + k < n; k++)
        s->X[u0 + k] = s->o.x_in + k * s->h;
    if (u0 == 0)
        return;
    if (finer) {
        memcpy(s->X, finer, (size_t)u0 * sizeof *s->X);
        return;
    }
    const double r = growth_ratio(s->h, u0, s->o.x_in - s->o.x_far);
    double w = s->h;
    for (int q = 1; q <= u0; q++) {
        w *= r;
        s->X[u0 - q] = s->X[u0 - q + 1] - w;
    }
    s->X[0] = s->o.x_far; /* not a rounding away */
}

/* The flooded grid's lattice starts at -3 half-widths (at Table 1's E,
 * 17 % of the peak pressure and 16 % of the load lie upstream of it) and
 * its stretched cells grow by at most 10 %: h_c, h_min and p_max within
 * 0.02 % of a uniform grid over the same domain at A, P and E (test_ehl).
 * Starting at -4 with 15 % growth is as close for 16 % more nodes; at
 * -2.5 or with 15 % growth the error doubles. */
#define FLOODED_START (-3.0)
#define FLOODED_GROWTH 1.10

void td_ehl_opts_flooded(td_ehl_opts *o, double moes_m)
{
    const double h = (o->x_out - o->x_in) / (o->nodes - 1);
    const double m = moes_m > 0.0 && isfinite(moes_m) ? fmin(moes_m, 1.0) : 1.0;
    const double x_in = FLOODED_START, x_out = fmax(2.0, 1.2 + 0.7 / m);
    int cells = (int)ceil((x_out - x_in) / h - 1e-9);
    cells = (cells + 15) / 16 * 16;
    o->x_in = x_in;
    o->x_out = x_in + cells * h;
    o->nodes = cells + 1;
    o->x_far = -40.0 / m;
    int far = 16;
    while (far < 4096 && growth_ratio(h, far, o->x_in - o->x_far) > FLOODED_GROWTH)
        far += 2;
    o->far_cells = far;
}

/* X_i+1 - X_i: the lattice's h exactly, so that the uniform part's
 * coefficients are the uniform grid's to the last bit */
static double spacing(const td_ehl *s, int i)
{
    return i >= s->u0 ? s->h : s->X[i + 1] - s->X[i];
}

/* The finite-volume coefficients of td_ehl_internal.h. On a uniform
 * spacing every one is the uniform grid's number exactly (h/h = 1,
 * h (h + h)/2 = h^2, (1 + 1/2)/h = 1.5/h ...): the paper's grid gives the
 * same solutions bit for bit as before the stretched inlet existed.
 * The wedge term: the flux rho* H through the face between i and i+1 by
 * linear upwind extrapolation, w_i + (w_i - w_i-1) (he/2)/hw, and the
 * difference of the two face fluxes over V_i (the second-order upwind
 * 1.5, -2, 0.5 of a uniform spacing); first order at the first interior
 * node, as before. */
static void grid_coefficients(td_ehl *s)
{
    const int n = s->n;
    const double h = s->h;
    for (int i = 0; i < n; i++) {
        const double hw = i > 0 ? spacing(s, i - 1) : 0.0, he = i < n - 1 ? spacing(s, i) : 0.0;
        s->gd[i] = hw + he;
        if (i == 0 || i == n - 1) {
            s->rw[i] = s->re[i] = s->pq[i] = s->lw[i] = s->wc0[i] = s->wc1[i] = s->wc2[i] = 0.0;
            continue;
        }
        const double V = 0.5 * (hw + he);
        s->rw[i] = h / hw;
        s->re[i] = h / he;
        s->pq[i] = h * V;
        s->lw[i] = V / h;
        if (i >= 2) {
            const double a = he / (2.0 * hw), b = hw / (2.0 * spacing(s, i - 2));
            s->wc0[i] = (1.0 + a) / V;
            s->wc1[i] = -(a + 1.0 + b) / V;
            s->wc2[i] = b / V;
        } else {
            s->wc0[i] = 1.0 / V;
            s->wc1[i] = -1.0 / V;
            s->wc2[i] = 0.0;
            s->v1 = V;
        }
    }
}


/* ---- deformation ---- */

/* Deformation at X_i of unit pressure on the cell [X_j - h/2, X_j + h/2]:
 * int ln|X_i - X'| dX' = h [(k+1/2)(ln|k+1/2| - 1) - (k-1/2)(ln|k-1/2| - 1) + ln h], k = i - j. */
static double kernel(int k, double h)
{
    double a = k + 0.5, b = k - 0.5;
    return h * (a * (log(fabs(a)) - 1.0) - b * (log(fabs(b)) - 1.0) + log(h));
}

/* F(u) = u (ln|u| - 1), the antiderivative of ln|u| with F(0) = 0 */
static double antiderivative(double u)
{
    return u == 0.0 ? 0.0 : u * (log(fabs(u)) - 1.0);
}

/* int_a^b ln|x - t| dt = F(x - a) - F(x - b), the same kernel for a cell
 * of any width. Far from the cell (width w, its middle at distance d,
 * w < |d|/10) the two F nearly cancel; there the series
 * w [ln|d| - sum_k 2 (w/2d)^k / (k (k + 1))] over even k (to k = 8; the
 * next term is below 1e-15 w) keeps the digits. */
static double cell_integral(double x, double a, double b)
{
    const double w = b - a, d = x - 0.5 * (a + b);
    if (w < 0.1 * fabs(d)) {
        const double q = (w / d) * (w / d);
        return w * (log(fabs(d)) - q * (1.0 / 24.0 + q * (1.0 / 320.0 + q * (1.0 / 2688.0 + q / 18432.0))));
    }
    return antiderivative(x - a) - antiderivative(x - b);
}

/* The cell of node j (1 <= j <= n-2): from the midpoint with j-1 to that with j+1. */
static void cell_of(const td_ehl *s, int j, double *a, double *b)
{
    *a = s->X[j] - 0.5 * spacing(s, j - 1);
    *b = s->X[j] + 0.5 * spacing(s, j);
}

/* The couplings of a stretched inlet that the lattice's FFT does not
 * cover (dcol by columns, drow by rows: both products then run over long
 * contiguous vectors, which the BLAS does several times faster than over
 * columns of a few dozen): every node with the cells of nodes 1..u0 (node u0's cell reaches
 * half a stretched spacing into the inlet), the stretched nodes with the
 * lattice cells. Node 0 and n-1 hold P = 0 (the boundary condition). */
static void direct_couplings(td_ehl *s)
{
    const int n = s->n, u0 = s->u0;
    for (int j = 1; j <= u0; j++) {
        double a, b;
        cell_of(s, j, &a, &b);
        double *col = s->dcol + (size_t)(j - 1) * (size_t)n;
        for (int i = 0; i < n; i++)
            col[i] = cell_integral(s->X[i], a, b);
    }
    const size_t lattice = (size_t)(n - 2 - u0);
    for (int j = u0 + 1; j <= n - 2; j++) {
        double a, b;
        cell_of(s, j, &a, &b);
        for (int i = 0; i < u0; i++)
            s->drow[(size_t)i * lattice + (size_t)(j - u0 - 1)] = cell_integral(s->X[i], a, b);
    }
}

/* out_i = -(1/pi) sum_j K_ij v_j (the deformation part of H): by FFT over
 * the lattice (K_ij = K_|i-j|), and with a stretched inlet the direct sums
 * of the couplings with its cells (dense products: u0 columns of n and
 * n - u0 columns of u0, a few dozen cells against the whole grid) */
void ehl_deform(td_ehl *s, const double *v, double *out)
{
    const int n = s->n, u0 = s->u0, nl = n - u0;
    memcpy(s->fin, v + u0, (size_t)nl * sizeof *s->fin);
    if (u0 > 0)
        s->fin[0] = 0.0; /* node u0's cell is not a lattice cell: in dcol */
    memset(s->fin + nl, 0, (size_t)(s->m - nl) * sizeof *s->fin);
    fftw_execute_dft_r2c(s->fwd, s->fin, s->fout);
    for (int k = 0; k <= s->m / 2; k++) {
        double re = s->fout[k][0] * s->khat[k][0] - s->fout[k][1] * s->khat[k][1];
        double im = s->fout[k][0] * s->khat[k][1] + s->fout[k][1] * s->khat[k][0];
        s->fout[k][0] = re;
        s->fout[k][1] = im;
    }
    fftw_execute_dft_c2r(s->bwd, s->fout, s->fin);
    const double scale = -s->kdef / (M_PI * s->m);
    for (int i = 0; i < nl; i++)
        out[u0 + i] = s->fin[i] * scale;
    if (u0 == 0)
        return;
    for (int i = 0; i < u0; i++)
        out[i] = 0.0;
    const double direct = -s->kdef / M_PI;
    cblas_dgemv(CblasColMajor, CblasNoTrans, n, u0, direct, s->dcol, n, v + 1, 1, 1.0, out, 1);
    cblas_dgemv(CblasColMajor, CblasTrans, n - 2 - u0, u0, direct, s->drow, n - 2 - u0, v + u0 + 1, 1, 1.0, out, 1);
}

/* H = H0 + X^2/2 - (1/pi) sum_j K_|i-j| P_j */
void ehl_film(td_ehl *s, const double *P, double H0, double *H)
{
    if (s->cs.rigid) {
        for (int i = 0; i < s->n; i++)
            H[i] = H0 + 0.5 * s->X[i] * s->X[i];
        return;
    }
    ehl_deform(s, P, H);
    for (int i = 0; i < s->n; i++)
        H[i] += H0 + 0.5 * s->X[i] * s->X[i];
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
        if (!(positive[i].v > 0.0) || isnan(positive[i].v))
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
    build_grid(s, finer);
    grid_coefficients(s);
    for (int i = 0; i < n; i++) {
        s->K[i] = kernel(i, s->h);
        s->epsfac[i] = s->wfac[i] = 1.0;
        s->efl[i] = s->efr[i] = 0.5; /* the faces of the lattice keep these */
    }
    if (far > 0) {
        s->drow = s->dcol + (size_t)n * (size_t)far;
        direct_couplings(s);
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

/* v at q, linear between the nodes x (increasing; uniformly spaced by dx
 * from node u0 on, found by a division there, by bisection before),
 * constant beyond the ends. Before node u0 (the stretched inlet, cells of
 * up to a tenth of the distance to the contact) the part curv x^2 of v is
 * taken exactly and the rest interpolated: the film there is mostly the
 * parabola of the gap, which a linear interpolation over such cells would
 * miss by a few 1e-4 of itself. */
static double interpolate_nodes(const double *x, const double *v, int n, int u0, double dx, double q,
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

static double interpolate(const td_ehl *s, const double *v, double X)
{
    return interpolate_nodes(s->X, v, s->n, s->u0, s->h, X, 0.0);
}

static void start_hertz(td_ehl *s)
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
    s->H0 = target - interpolate(s, s->H, 0.0);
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
static bool start_from_coarse(td_ehl *s, const td_ehl_case *c, double dt_s)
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
static bool start_from_coarse_warm(td_ehl *s, const td_ehl_case *c, double dt_s, double hc)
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
static double start_warm(td_ehl *s, int order, const double *w)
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
            s->P[i] = (xo < s->X[0] || xo > s->X[s->n - 1]) ? 0.0 : interpolate(s, old, xo) * pscale;
        }
        s->P[0] = s->P[s->n - 1] = 0.0;
    }
    ehl_film(s, s->P, 0.0, s->H);
    s->H0 = hc * s->cs.radius_m / (s->ell * s->ell) - interpolate(s, s->H, 0.0);
    return hc;
}

/* Previous time level, mapped to the current grid in current units. */
static void previous_level(td_ehl *s)
{
    double unit = s->cs.rho0_kg_m3 * s->ell * s->ell / s->cs.radius_m; /* rho0 l^2 / R */
    /* the previous film lives on the same nodes in its own units: uniform
     * from u0 on, with the spacing it had */
    const int u0 = s->u0;
    double dx = s->prev_x[u0 + 1] - s->prev_x[u0];
    for (int i = 0; i < s->n; i++) {
        double v = interpolate_nodes(s->prev_x, s->prev_rhoh, s->n, u0, dx, s->X[i] * s->ell, s->prev_curv);
        s->rhoh_old[i] = v / unit;
    }
}

/* The shear stresses on both surfaces and the mid-film speed at node i
 * for the pressure P and film H (dimensionless). */
static void node_shear(const td_ehl *s, const double *P, const double *H, int i, double *tau_p, double *tau_g,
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
        node_shear(s, s->P, s->H, i, &tp[i], &tg[i], &um[i]);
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
    r->h_central_m = interpolate(s, s->H, 0.0) * hscale;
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

/* Cold start on the coarsest grid: Newton from the Hertz pressure, and if
 * that stalls, continuation in the pressure-viscosity exponent (the
 * solution of a less piezoviscous problem is the start of a more
 * piezoviscous one), with the step halved when a stage fails. */
static td_status cold_start_continuation(td_ehl *s, ehl_outcome *o, td_error *err)
{
    start_hertz(s);
    s->homotopy = 1.0;
    td_status st = ehl_newton(s, 30, false, o, err);
    if (st == TD_OK && o->converged)
        return TD_OK;
    start_hertz(s);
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
        previous_level(s);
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
        start_warm(s, order, w);
        st = ehl_newton(s, 8, true, &o, err);
        if (st != TD_OK || !o.converged) {
            memcpy(s->P, s->entry_P, (size_t)s->n * sizeof *s->P);
            s->have_preconditioner = false;
            start_warm(s, 0, w);
            st = ehl_newton(s, s->o.max_cycles, true, &o, err);
        }
    } else if (warm) {
        start_warm(s, 0, w);
        st = ehl_newton(s, s->o.max_cycles, true, &o, err);
    }
    /* a warm start that stalls (the cavitation boundary far from where it
     * was): the same start on the coarse grids first */
    if (warm && (st != TD_OK || !o.converged) && s->coarse) {
        memcpy(s->P, s->entry_P, (size_t)s->n * sizeof *s->P);
        s->have_preconditioner = false;
        double hc = start_warm(s, 0, w);
        if (start_from_coarse_warm(s, c, dt_s, hc))
            st = ehl_newton(s, s->o.max_cycles, true, &o, err);
    }
    /* a cold start, or a warm start too far from the new case (a sudden
     * jump of load or speed): start over from the coarse grids */
    if (!warm || st != TD_OK || !o.converged) {
        s->have_preconditioner = false;
        if (s->coarse && start_from_coarse(s, c, dt_s))
            st = ehl_newton(s, s->o.max_cycles, false, &o, err);
        else
            st = cold_start_continuation(s, &o, err);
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
            previous_level(s);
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
            node_shear(s, Pt, Ht, i, &tp[side], &tg[side], &um[side]);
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
