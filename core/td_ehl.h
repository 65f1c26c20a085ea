/* Elastohydrodynamic line contact (paper section 3.1): transient,
 * non-Newtonian (Ree-Eyring through the Yang-Wen coefficients), Roelands
 * viscosity, Dowson-Higginson density, elastic deformation of the surfaces.
 *
 * Solved in the dimensionless form of Venner and Lubrecht: X = x/l,
 * P = p/p_h, H = h R/l^2 (l = c, the Hertz half-width of the load, unless
 * the case sets another length scale; p_h the Hertz pressure),
 *
 *   d/dX(eps dP/dX) - d(rho* H)/dX - beta (rho H - (rho H)_old) = 0,
 *   eps = (rho/eta)_e H^3 / lambda,  lambda = 12 eta0 u_e R^2/(l^3 p_h),
 *   H = H0 + X^2/2 - (c/l)(1/pi) int ln|X - X'| P(X') dX',   int P dX = (c/l) pi/2,
 *
 * with beta = l/(u_e dt) for a transient step (0 when steady), ambient
 * pressure at both ends and P >= 0 (Reynolds cavitation). Finite volumes
 * (second-order upwind wedge term); semismooth Newton with GMRES on the
 * exact Jacobian, preconditioned by its banded part (LU), nested coarse
 * grids for cold starts; deformation of piecewise-constant pressure by the
 * exact kernel: FFT convolution over the uniform part of the grid, direct
 * sums for the cells of a stretched inlet (docs/model.md, section 5).
 *
 * A td_ehl is a solver object (grids, FFT plans, the current and previous
 * solution), like a SUNDIALS memory block: create once, solve many times.
 * One solver belongs to one thread at a time; separate solvers run on
 * separate threads at once (the FFTW planner, which is not re-entrant, is
 * serialised inside td_ehl_create and td_ehl_free). */
#ifndef TD_EHL_H
#define TD_EHL_H

#include <stdbool.h>

#include "td_status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct td_ehl td_ehl;

typedef enum { TD_VISCOSITY_ROELANDS = 0, TD_VISCOSITY_BARUS, TD_VISCOSITY_CONSTANT } td_viscosity_law;
typedef enum { TD_DENSITY_DOWSON_HIGGINSON = 0, TD_DENSITY_CONSTANT } td_density_law;

/* One operating point, SI units. */
typedef struct {
    double load_n_per_m;       /* w, normal load per unit face width */
    double radius_m;           /* R, equivalent radius of curvature */
    double u_p_m_s, u_g_m_s;   /* surface speeds (entrainment u_e = mean, must be > 0) */
    double reduced_modulus_pa; /* E' */
    double eta0_pa_s;
    double alpha_per_pa;       /* pressure-viscosity coefficient (Roelands z0 from it) */
    double tau0_pa;            /* Eyring stress; HUGE_VAL = Newtonian */
    double rho0_kg_m3;
    td_viscosity_law viscosity;
    td_density_law density;
    bool rigid;                /* no elastic deformation (for the rigid-cylinder limit) */
    double length_scale_m;     /* unit of X and of the domain; 0 = this case's Hertz half-width
                                * (set it to compare two loads over the same physical domain) */
} td_ehl_case;

typedef struct {
    int nodes;                 /* uniform nodes over [x_in, x_out]; with nodes - 1 even (and nodes >= 121)
                                * cold starts go through a coarse grid of half the cells, and so on down
                                * (961: 481, 241, 121, 61) */
    double x_in, x_out;        /* the uniform part, in Hertz half-widths: the paper's domain -4.5, 1.5 */
    int max_cycles;            /* Newton iterations at most per solve (the name is older than the solver) */
    double tol;                /* relative residual of the Reynolds equation */
    double load_tol;           /* relative error of the load balance */
    /* A stretched inlet (a flooded contact): far_cells more cells before
     * x_in, growing geometrically (the first about as long as the uniform
     * spacing) to reach x_far < x_in. 0: none, the grid is the uniform one.
     * An even far_cells keeps the coarse grids nested. */
    int far_cells;
    double x_far;
} td_ehl_opts;

typedef struct {
    /* arrays over the finest grid, owned by the solver, valid until its next solve */
    int nodes;
    int uniform_from;                  /* nodes from this one on are uniformly spaced (0 without a
                                        * stretched inlet); the Hertz zone lies among them */
    const double *X, *P, *H;           /* dimensionless */
    const double *x_m, *p_pa, *h_m;    /* dimensional */
    const double *tau_p_pa, *tau_g_pa; /* shear stress on the pinion and gear surfaces */
    const double *u_mid_m_s;           /* fluid velocity at mid-film */

    /* the contact */
    double load_n_per_m, radius_m, u_entrain_m_s, u_slide_m_s;
    double half_width_m, p_hertz_pa;   /* c, p_h */
    double moes_m, moes_l, lambda, H0;

    /* the film */
    double h_central_m, h_min_m, x_h_min_m;
    double p_max_pa, x_p_max_m;
    double spike_p_pa, spike_x_m;      /* most downstream local pressure maximum */
    double traction_n_per_m;           /* int tau_p dx over the pressurised film: force on the pinion */
    double friction_coefficient;       /* |traction| / load */

    /* the solve */
    int cycles;                        /* Newton iterations taken */
    double residual, load_error;
    bool converged;
    double solve_ms;
} td_ehl_result;

typedef enum { TD_EHL_START_HERTZ, TD_EHL_START_WARM } td_ehl_start;

void td_ehl_opts_default(td_ehl_opts *o);

/* The nodes of the grid the options describe: the uniform ones and those of
 * the stretched inlet. */
int td_ehl_opts_nodes(const td_ehl_opts *o);

/* A flooded domain for contacts whose lightest has Moes M = moes_m, at the
 * spacing of the uniform grid o describes (the paper's 6/960 for 961 nodes
 * over [-4.5, 1.5]): uniform over [-3, x_out] with x_out = max(2,
 * 1.2 + 0.7/M) (the rupture point of a light load lies beyond the paper's
 * 1.5: 1.61 at Table 1's E, 3.3 at M = 0.22), its cells rounded up to a
 * multiple of 16 (nested coarse grids), and a stretched inlet to
 * x_far = -40 max(1, 1/M) in the fewest even cells that grow by at most
 * 10 % (68 for Table 1: 869 nodes). h_c is then within 0.1 % of an inlet
 * at infinity for M down to about 0.2 (docs/model.md, section 5). */
void td_ehl_opts_flooded(td_ehl_opts *o, double moes_m);

/* Makes the BLAS single-threaded and stops its idle worker threads (the
 * banded solves are too small to share, and OpenBLAS's pool spins on the
 * other core from the moment the library loads). Called by td_ehl_create;
 * a program calls it first thing so that the spinning never starts to
 * matter. Idempotent and thread-safe. */
void td_ehl_runtime_init(void);

/* Checks the options (node count, domain containing the Hertz zone). */
td_ehl *td_ehl_create(const td_ehl_opts *o, td_error *err);
void td_ehl_free(td_ehl *s);

/* Solves one case. dt_s = 0: steady. dt_s > 0: a transient step of length
 * dt from the previous state (td_ehl_commit). START_WARM starts from the
 * current solution (rescaled to the new case), START_HERTZ from the Hertz
 * pressure. Returns TD_ERR_NOCONV (with the result filled and converged =
 * false) when the tolerances are not met in max_cycles; never NaN. */
td_status td_ehl_solve(td_ehl *s, const td_ehl_case *c, td_ehl_start start, double dt_s,
                       td_ehl_result *out, td_error *err);

/* The next warm start extrapolates from the current solution and the
 * order solutions before it (order 1 or 2), for a march whose cases change
 * smoothly with a coordinate (the position along the path): by the
 * Lagrange polynomial through the coordinates at[1] (the current
 * solution's), at[2], at[3] (those before), evaluated at at[0] (the coming
 * solve's). Used by the next solve only; no effect without enough earlier
 * solutions or where they were scaled differently; a prediction that does
 * not converge fast falls back to the plain warm start. */
void td_ehl_predict(td_ehl *s, int order, const double at[4]);

/* Makes the current solution the previous time level of the next transient step. */
void td_ehl_commit(td_ehl *s);

/* Saves / restores the current solution (for load-increment solves). */
typedef struct td_ehl_state td_ehl_state;
td_ehl_state *td_ehl_state_save(const td_ehl *s);
void td_ehl_state_restore(td_ehl *s, const td_ehl_state *st);
void td_ehl_state_free(td_ehl_state *st);

/* The derivative of the current (converged) solution with respect to the
 * load per unit width, at the same physical domain: one linear solve with
 * the Newton system's exact Jacobian (the implicit function theorem), the
 * limit of a load increment solve as the increment goes to zero. dt_s = 0:
 * of the steady solution; dt_s > 0: of a transient step of that length
 * from the previous state (which, being data, drops out of the derivative).
 * Arrays over the nodes, valid until the next call. */
typedef struct {
    int nodes;
    int uniform_from;          /* as in td_ehl_result */
    const double *x_m;         /* the nodes, m */
    const double *dh_dw;       /* film thickness, m per N/m */
    const double *dtau_mid_dw; /* mid-film shear stress (mean of the surface stresses), Pa per N/m */
    const double *du_mid_dw;   /* mid-film fluid speed, m/s per N/m */
    const double *load_n_per_m; /* the load each node carries, p times its cell (sums to the load) */
    double half_width_m, length_scale_m;
    double residual;           /* relative residual of the linear solve */
    int iterations;
} td_ehl_sensitivity;

td_status td_ehl_load_sensitivity(td_ehl *s, double dt_s, td_ehl_sensitivity *out, td_error *err);

/* Checks a case (positive load, radius, speeds, viscosity...). */
td_status td_ehl_check_case(const td_ehl_case *c, td_error *err);

#ifdef __cplusplus
}
#endif

#endif
