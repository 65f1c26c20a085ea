/* Internals of the EHL solver shared by td_ehl.c (set-up, starts,
 * results) and td_ehl_newton.c (the discrete equations and the
 * Newton-Krylov iteration). Not part of the library's interface. */
#ifndef TD_EHL_INTERNAL_H
#define TD_EHL_INTERNAL_H

#include <fftw3.h>
#include <lapacke.h>

#include "td_ehl.h"

#define BAND 48          /* deformation couplings kept in the preconditioner: |i - j| <= BAND */
#define KRYLOV 40        /* GMRES restart length */
#define MAX_KRYLOV 200   /* Krylov iterations per Newton step */
#define MAX_HALVINGS 12  /* backtracking steps of the line search */

/* The scaling, Hertz half-width, central film and load of the current
 * solution: what a warm start stretches from. */
typedef struct {
    double ell, c, ph, hc, w;
} ehl_solution_scale;

struct td_ehl {
    td_ehl_opts o;
    int n;            /* nodes; unknowns: interior pressures 1..n-2 and H0 */
    int nu;           /* n - 2 + 1 */
    double h;
    double *X, *K;    /* grid, deformation kernel K_|i-j| */
    /* deformation by FFT convolution */
    int m;
    double *fin;
    fftw_complex *fout, *khat;
    fftw_plan fwd, bwd;

    /* the solution and per-node state */
    double *P, *H, *rho, *drho, *etab, *dleta, *eps, *epsfac, *wfac, *rhoh_old, *L, *diag;
    /* derivatives of the Yang-Wen factors f (eps and wedge) at each node:
     * df_i = fg (P_b - P_a) + fp dP_i + fh dH_i, a/b the gradient stencil */
    double *fe_g, *fe_p, *fe_h, *fw_g, *fw_p, *fw_h;
    unsigned char *active;
    unsigned char *active_built; /* the active set the preconditioner was built with */
    bool have_preconditioner;    /* a factorised preconditioner is at hand */
    int krylov_used;             /* GMRES iterations of the last step */
    double H0;

    /* Newton-Krylov work */
    double *F, *dx, *trial, *dH, *tmp, *hcol, *z2, *de, *dw, *drh;
    double *V, *Z, *hess, *rot_c, *rot_s, *g;
    double *band;     /* LAPACK band storage of the preconditioner */
    lapack_int *ipiv;
    int kl, ku, ldab;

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
    bool have_prev;
    double *prev_x, *prev_rhoh;
    double *out;
    td_ehl *coarse;   /* half the nodes: nested iteration for a cold start */
};

/* td_ehl.c */
void ehl_deform(td_ehl *s, const double *v, double *out);
void ehl_film(td_ehl *s, const double *P, double H0, double *H);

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
 * or max_iterations are spent. TD_ERR_NOCONV only for a non-finite state
 * (not for running out of iterations: see out->converged). */
td_status ehl_newton(td_ehl *s, int max_iterations, ehl_outcome *out, td_error *err);

#endif
