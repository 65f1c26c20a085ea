/* The oil film along the mesh cycle (paper sections 3.2-3.4, 4.1).
 *
 * A tooth pair is marched from A to E over the nodes of the path table
 * with the transient EHL solver: at each position the quasi-static load of
 * that pair, the local radius and surface speeds, and the squeeze term from
 * the previous position (dt = the time between positions). The oil film
 * normal damping c_no (Eq. 24) and tangential damping c_to (Eq. 25) come at
 * every position from the load derivative of the converged solution
 * (film_increment = 0, td_ehl_load_sensitivity) or, as in the paper, from a
 * finite load increment (film_increment > 0); the normal stiffness k_o
 * (Eq. 23), smooth inside each contact zone, from a steady solve at about
 * one position in ten, interpolated between them (k_o_solved, k_o_error).
 * The march and the derivatives run on two threads. docs/model.md, section
 * 6, states the readings. The coupling is one-way: the dynamic mesh force
 * is not fed back into the EHL. */
#ifndef TD_FILM_H
#define TD_FILM_H

#include <stddef.h>
#include <stdint.h>

#include "td_ehl.h"
#include "td_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Bumped whenever the computation of the table changes (a cached table of
 * another version is rebuilt). */
#define TD_FILM_ALGORITHM 2

/* EHL options from the parameter set ([solver] ehl_*): the paper's
 * domain, or with ehl_domain = flooded the flooded one for the lightest
 * contact moes_m the solver will see (td_ehl_opts_flooded; unused for the
 * paper's domain). */
void td_film_ehl_opts(const td_params *p, double moes_m, td_ehl_opts *o);

/* The smallest Moes M = W (2U)^-1/2 of the pair's contacts along the path
 * (at the path table's nodes): what sets a flooded domain. */
double td_film_lightest_moes(const td_gear *g, const td_path *path, const td_params *p);

/* The EHL case of the pair at s on path zone `zone` (-1: the zone that
 * contains s; for a break point the zone starting there): load per unit
 * width from the path table, radius and surface speeds from the kinematics,
 * the lubricant of p. */
td_status td_film_ehl_case(const td_gear *g, const td_path *path, const td_params *p, double s_m,
                           int zone, td_ehl_case *c, td_error *err);

/* The film quantities at every node of the path table (same grid, so the
 * jumps at D and B keep both sides). Per tooth pair, SI units. */
typedef struct {
    int positions;       /* = path grid nodes */
    int nodes;           /* EHL grid nodes of the stored profiles */
    double increment;    /* relative load increment used; 0: load derivatives */
    double *s_m;         /* position from N1 */
    double *dt_s;        /* time from the previous position (the compression time of Eq. 24) */
    double *k_o;         /* oil film normal stiffness, N/m */
    double *c_no;        /* oil film normal damping, N s/m */
    double *c_to;        /* oil film tangential damping, N s/m */
    double *h_c_m, *h_min_m, *p_max_pa, *spike_x_m, *traction_n;
    double *half_width_m, *p_hertz_pa, *radius_m;
    unsigned char *converged;
    double *X;           /* nodes of the dimensionless EHL grid */
    double *P, *H;       /* profiles [position][node], dimensionless (Hertz scaling of each position) */
    double table_ms;     /* time it took to compute (kept in the cache) */
    int k_o_solved;      /* positions where k_o was solved; interpolated at the others */
    double k_o_error;    /* estimated relative error of the combined k_m from interpolating k_o (0: none) */
    size_t block_bytes;  /* the mapping behind s_m */
    char key[1024];      /* the inputs it was computed from (see td_film_key) */
} td_film_table;

/* The first node of the profiles to draw: 0 on a uniform grid; on a
 * stretched (flooded) one the first at or after the paper's inlet, -4.5
 * half-widths, so that a figure shows the contact and not tens of
 * half-widths of inlet. */
int td_film_profile_first(const td_film_table *t);

/* The inputs the table depends on, in canonical text: geometry, material,
 * stiffness model (load sharing), torque, speed, lubricant, positions, EHL
 * grid and domain, increment and film displacement, and the versions of the
 * algorithm (TD_FILM_ALGORITHM) and of the program. Not the dynamics-only
 * parameters. */
void td_film_key(const td_params *p, char *key, size_t size);

/* Marches the pair from A to E. Progress per position; cancellation leaves
 * t empty. A position whose EHL solve does not converge is marked (and
 * reported in err only if no position converged). */
td_status td_film_table_build(td_film_table *t, const td_gear *g, const td_path *path, const td_params *p,
                              const td_progress *progress, td_error *err);

/* Allocates the arrays of a table of the given size (for the cache reader).
 * All double arrays live in one block starting at s_m, of
 * td_film_table_block(positions, nodes) doubles. */
td_status td_film_table_alloc(td_film_table *t, int positions, int nodes, td_error *err);
size_t td_film_table_block(int positions, int nodes);
void td_film_table_free(td_film_table *t);

/* k_o, c_no, c_to at s on zone `zone` of the path grid the table was built
 * on: linear between the positions (the film terms are not smooth enough
 * for a cubic: c_to has a kink at the pitch point). */
void td_film_eval(const td_film_table *t, const td_pwgrid *grid, int zone, double s, double *k_o, double *c_no,
                  double *c_to);

/* Number of positions where k_o or c_no is not positive and finite, or c_to
 * not finite: the combined model leaves those terms out there. */
int td_film_invalid(const td_film_table *t);

/* Number of positions whose EHL solve did not converge. */
int td_film_unconverged(const td_film_table *t);

#ifdef __cplusplus
}
#endif

#endif
