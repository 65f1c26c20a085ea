/* Internals of the EHL solver, shared by its files: td_ehl.c (options,
 * set-up, the solve and its results, state), td_ehl_grid.c (grid,
 * finite-volume coefficients, deformation, film), td_ehl_start.c (the
 * starts of a solve), td_ehl_newton.c (the discrete equations and the
 * Newton iteration), td_ehl_krylov.c (its linear solves: preconditioner,
 * GMRES), td_ehl_sensitivity.c (the load derivative of the film
 * results). Not part of the library's interface. */
#ifndef TD_EHL_INTERNAL_H
#define TD_EHL_INTERNAL_H

#include <fftw3.h>
#include <lapacke.h>

#include "td_ehl.h"

#define MAX_BAND 48     /* deformation couplings the preconditioner can keep: |i - j| <= MAX_BAND */
#define KRYLOV 40        /* GMRES restart length */
#define MAX_KRYLOV 200   /* Krylov iterations per Newton step */
#define MAX_HALVINGS 12  /* backtracking steps of the line search */

/* the Jacobian's per-node coefficients (jacobian_prepare) */
enum { JC_EP, JC_EH, JC_EG, JC_WP, JC_WH, JC_WG, JC_RP, JC_RH, JC_PW, JC_PE, JC_EW, JC_EE, JC_ID, JC_COUNT };

/* The scaling, Hertz half-width, central film and load of the current
 * solution: what a warm start stretches from. */
typedef struct {
    double ell, c, ph, hc, w;
} ehl_solution_scale;

struct td_ehl {
    td_ehl_opts o;
    int n;            /* nodes; unknowns: interior pressures 1..n-2 and H0 */
    int nu;           /* n - 2 + 1 */
    double h;         /* the spacing of the uniform part */
    int u0;           /* the uniform part (the lattice) is nodes u0..n-1; before it the stretched inlet */
    double *X, *K;    /* grid, deformation kernel K_|i-j| over the lattice */
    /* The finite-volume coefficients of each node i (cell from the midpoint
     * with i-1 to that with i+1, volume V_i; spacings hw = X_i - X_i-1,
     * he = X_i+1 - X_i), written so that a uniform spacing gives the
     * uniform-grid numbers exactly: Poiseuille rw = h/hw, re = h/he,
     * pq = h V_i (the term is (e_w rw dP_w + e_e re dP_e)/pq); the wedge's
     * weights wc0..wc2 of w_i, w_i-1, w_i-2; lw = V_i/h (the load, the
     * traction); gd = X_b - X_a of the gradient stencil. */
    double *rw, *re, *pq, *wc0, *wc1, *wc2, *lw, *gd;
    double v1;        /* V_1: the first-order wedge term (w_1 - w_0)/V_1 of the Jacobian product */
    /* deformation by FFT convolution over the lattice */
    int m;
    double *fin;
    fftw_complex *fout, *khat;
    fftw_plan fwd, bwd;
    /* and, with a stretched inlet, the exact cell integrals the FFT does not
     * cover: dcol (n x u0, by columns) of the cells of nodes 1..u0 at every
     * node, drow (u0 x (n - 2 - u0), by rows) of the lattice cells
     * u0+1..n-2 at the stretched nodes */
    double *dcol, *drow;

    /* the solution and per-node state */
    double *P, *H, *rho, *drho, *etab, *dleta, *eps, *epsfac, *wfac, *rhoh_old, *L, *diag;
    /* eps at the faces f+1/2 and its derivatives by eps_f and eps_f+1 (face_coefficients) */
    double *ef, *efl, *efr;
    /* derivatives of the Yang-Wen factors f (eps and wedge) at each node:
     * df_i = fg (P_b - P_a) + fp dP_i + fh dH_i, a/b the gradient stencil */
    double *fe_g, *fe_p, *fe_h, *fw_g, *fw_p, *fw_h;
    double *jc[JC_COUNT];        /* the Jacobian's coefficients at the current state */
    int node_arrays;             /* the per-node arrays, one block from X on (td_ehl_create lays it out) */
    unsigned char *active;
    unsigned char *active_built; /* the active set the preconditioner was built with */
    bool have_preconditioner;    /* a factorised preconditioner is at hand */
    double prec_beta;            /* the squeeze coefficient it was built with */
    bool jacobian_current;       /* the per-node arrays belong to P, H0 and beta (a converged Newton) */
    /* the last load tangent (ehl_load_tangent), a start for the next */
    double *tangent;
    bool have_tangent;
    double tangent_beta, tangent_scaling;
    int tangent_krylov;          /* GMRES iterations of the last tangent */
    int krylov_used;             /* GMRES iterations of the last step */
    double H0;

    /* Newton-Krylov work */
    double *F, *dx, *trial, *dH, *tmp, *hcol, *z2, *de, *dw, *drh;
    double *V, *Z, *hess, *rot_c, *rot_s, *g;
    double *band;     /* LAPACK band storage of the preconditioner */
    lapack_int *ipiv;
    int kl, ku, ldab; /* of the last factorisation: kl = band + 3, ku = band + 2 */
    int couplings;    /* deformation couplings kept in it, |i - j| <= couplings (set per case) */
    int u_bandwidth;  /* superdiagonals of the factor U that are not all zero */

    /* the case and its scaling */
    td_ehl_case cs;
    double c, ph, lambda, beta, ue, moes_m, moes_l;
    double ell;          /* length unit of X: c unless the case sets one */
    double kdef;         /* c / ell: the deformation's coefficient in these units */
    double load_target;  /* (c / ell) pi / 2: the load balance */
    double visc_a, visc_b, dens_a, dens_b;
    double homotopy;  /* 0..1: scales the pressure-viscosity exponent (continuation) */
    bool have_solution;
    ehl_solution_scale sol;
    /* the two solutions before the current one, most recent first, for
     * td_ehl_predict (entry: the one a solve started with, which joins the
     * history if the solve succeeds) */
    int history;
    bool have_entry;
    ehl_solution_scale hist[2], entry;
    double *hist_P[2], *entry_P;
    int predict_order;       /* of the next warm start (0: none) */
    double predict_w[3];     /* its weights of the current solution and the history */
    bool have_prev;
    double *prev_x, *prev_rhoh;
    double prev_curv; /* rho0 / 2R of the previous level: its rho h is rho0 x^2/2R plus a slowly varying rest */
    double *out;
    double *sens;     /* the load derivatives of the last td_ehl_load_sensitivity and their work: 9 n */
    td_ehl *coarse;   /* half the nodes: nested iteration for a cold start */
};

/* A saved solution (td_ehl_state_save): enough to solve the same case
 * again or to take its load derivative in another solver. */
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

/* td_ehl_grid.c: the nodes (finer: the stretched inlet of the grid this
 * one is the coarse grid of, NULL for the finest), the finite-volume
 * coefficients, the uniform kernel K_k, the couplings of a stretched inlet,
 * and the deformation and film */
void ehl_build_grid(td_ehl *s, const double *finer);
void ehl_grid_coefficients(td_ehl *s);
double ehl_uniform_kernel(int k, double h);
void ehl_direct_couplings(td_ehl *s);
void ehl_deform(td_ehl *s, const double *v, double *out);
/* int over the cell of node j of ln|X_i - X'| dX' (1 <= j <= n-2): the
 * coefficient of P_j in the deformation integral at node i */
static inline double ehl_kernel(const td_ehl *s, int i, int j)
{
    if (j <= s->u0)
        return s->dcol[(size_t)(j - 1) * (size_t)s->n + (size_t)i];
    if (i < s->u0)
        return s->drow[(size_t)i * (size_t)(s->n - 2 - s->u0) + (size_t)(j - s->u0 - 1)];
    return s->K[i > j ? i - j : j - i];
}
void ehl_film(td_ehl *s, const double *P, double H0, double *H);

/* td_ehl_start.c: interpolation on the grid, the starts of a solve (see
 * td_ehl_solve), the previous time level on the grid */
double ehl_interpolate_nodes(const double *x, const double *v, int n, int u0, double dx, double q, double curv);
double ehl_interpolate(const td_ehl *s, const double *v, double X);
void ehl_start_hertz(td_ehl *s);
bool ehl_start_from_coarse(td_ehl *s, const td_ehl_case *c, double dt_s);
bool ehl_start_from_coarse_warm(td_ehl *s, const td_ehl_case *c, double dt_s, double hc);
double ehl_start_warm(td_ehl *s, int order, const double *w);
void ehl_previous_level(td_ehl *s);

/* td_ehl_sensitivity.c: the shear stresses on both surfaces and the
 * mid-film speed at node i for P and H (dimensionless) */
void ehl_node_shear(const td_ehl *s, const double *P, const double *H, int i, double *tau_p, double *tau_g,
                    double *u_mid);

/* Gradient stencil at node i: central inside, one-sided at the ends. */
static inline void ehl_stencil(const td_ehl *s, int i, int *a, int *b)
{
    *a = i > 0 ? i - 1 : i;
    *b = i < s->n - 1 ? i + 1 : i;
}

/* The wedge's weights of w_i, w_i-1, w_i-2 at node i */
static inline void ehl_upwind(const td_ehl *s, int i, double c[3])
{
    c[0] = s->wc0[i];
    c[1] = s->wc1[i];
    c[2] = s->wc2[i];
}

/* td_ehl_newton.c */
double ehl_positive_film(double H);
void ehl_viscosity(const td_ehl *s, double P, double *eta_bar, double *dlog_eta);
void ehl_density(const td_ehl *s, double P, double *rho_bar, double *drho);
void ehl_properties(td_ehl *s, const double *P, const double *H);
double ehl_load(const td_ehl *s, const double *P);
double ehl_wedge(const td_ehl *s, const double *H, int i);

typedef struct {
    int iterations;
    double residual, load_error;
    bool converged;
} ehl_outcome;

/* Newton iterations from the current P, H0 until the tolerances are met
 * or max_iterations are spent, or, with give_up_on_stall, as soon as four
 * iterations have not halved the residual (a warm start too far away: the
 * coarse grids are faster then). TD_ERR_NOCONV only for a non-finite state
 * (not for running out of iterations: see out->converged). */
td_status ehl_newton(td_ehl *s, int max_iterations, bool give_up_on_stall, ehl_outcome *out, td_error *err);

/* td_ehl_start.c: the coarsest grid's cold start, from Hertz or by a
 * continuation in the pressure-viscosity exponent */
td_status ehl_cold_start_continuation(td_ehl *s, ehl_outcome *o, td_error *err);

/* The per-node properties, Yang-Wen factors and derivatives, diagonal and
 * active set at the current P, H0 (with rhoh_old of the equation set):
 * what a Newton step or a tangent linearises. */
void ehl_linearize(td_ehl *s);

/* J v at the current linearisation (ehl_linearize or a Newton step),
 * rows scaled by the diagonal like the residual */
void ehl_jacobian_times(td_ehl *s, const double *v, double *out);

/* td_ehl_krylov.c: the preconditioner at the current linearisation (into
 * s->band, s->ipiv, s->z2), and GMRES for J dx = -F to relative tolerance
 * rtol (from dx when guess and it is better than none); returns the
 * Krylov iterations spent */
td_status ehl_build_preconditioner(td_ehl *s, td_error *err);
int ehl_gmres(td_ehl *s, const double *F, double *dx, double rtol, bool guess);

/* d[P; H0]/d(load target) at the current solution (see td_ehl_newton.c). */
td_status ehl_load_tangent(td_ehl *s, double beta, double *dP, double *dH0, double *relres, int *iterations,
                           td_error *err);

#endif
