/* The dimensionless form of Eq. (7) over one mesh cycle:
 *
 *   x'' + c(tau) x' + k(tau) f(x) = F_m + F_e w_e^2 sin(w_e t) + F_a cos(w_e t)
 *                                     + sum_r F_r (r w_e)^2 cos(r w_e t + phi_r)
 *
 * with x = x_bar / b, t = omega_n t_bar, tau the mesh phase in cycles, and
 * c = 2 xi + 2 zeta the total damping coefficient. A td_scaling holds the
 * reference quantities, a td_cycle the coefficient functions k(tau), c(tau)
 * tabulated over one cycle, split where the number of pairs in contact
 * changes so that the jumps stay sharp. */
#ifndef TD_CYCLE_H
#define TD_CYCLE_H

#include "td_film.h"
#include "td_mesh.h"
#include "td_pwgrid.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    double m_e_kg;           /* equivalent mass */
    double k_ref_n_per_m;    /* reference stiffness: mean conventional mesh stiffness */
    double omega_n_rad_s;    /* sqrt(k_ref / m_e): the same for every model */
    double backlash_m;       /* b, half the clearance */
    double mesh_force_n;     /* F_m bar = T_p / R_p */
    double omega_e;          /* mesh frequency / omega_n */
    double f_m;              /* F_m bar / (b k_ref) */
    double f_e;              /* e~ / b, STE form: F_e w_e^2 sin(w_e t) */
    double f_a;              /* constant-amplitude force F_a cos(w_e t) (0 for gears) */
    /* transmission-error harmonics e_r / b: the force sum_r F_r (r w_e)^2 cos(r w_e t + phi_r) */
    int ste_count;
    double ste_f[TD_OSC_MAX_HARMONICS];
    double ste_phase_deg[TD_OSC_MAX_HARMONICS];
    double phase0;           /* mesh phase at t = 0, cycles */
} td_scaling;

typedef struct {
    td_pwgrid grid;          /* phase in [0, 1] */
    int pairs[TD_PW_MAX_ZONES];
    double *k, *dk;          /* dimensionless stiffness and its slope in tau */
    double *c, *dc;          /* dimensionless damping coefficient 2 xi + 2 zeta */
    double k_mean;           /* mean of k over the cycle */
    double k_min, k_max;
    double c_mean;
    double h[TD_PW_MAX_ZONES];  /* node spacing per zone, 1 / grid.inv_h (for td_cycle_eval_inline) */
} td_cycle;

/* Reference quantities of the gear pair; k_ref from the conventional mesh
 * stiffness mean of `path` (built for the conventional model). */
void td_scaling_init(td_scaling *sc, const td_gear *g, const td_path *path, const td_params *p);

/* Coefficients of the conventional model from the path table: k = sum k_g /
 * k_ref, c = sum c_g / (m_e omega_n). `nodes` per cycle (about). */
td_status td_cycle_conventional(td_cycle *cy, const td_gear *g, const td_path *path,
                                const td_scaling *sc, int nodes, td_error *err);

/* The enhanced model's coefficients of one pair at s (path zone `zone`),
 * with each oil-film term on or off: k from Eq. (26), c_m from Eq. (27),
 * c_n = c_to from Eq. (28), and the damping coefficient of Eq. (4)
 * c = c_m + mu c_n. SI units. */
typedef struct {
    double k_g, c_g, mu;      /* the teeth */
    double k_o, c_no, c_to;   /* the film */
    double k, c_m, c_n, c;    /* combined, as switched */
} td_pair_coefficients;

void td_cycle_pair_enhanced(const td_path *path, const td_film_table *film, bool stiffness, bool normal,
                            bool tangential, int zone, double s, td_pair_coefficients *out);

/* The coefficients of a pair at position i of the film table (path node i,
 * the path the table was built on), every film term on. */
void td_cycle_pair_at(const td_path *path, const td_film_table *film, int i, td_pair_coefficients *out);

/* One coefficient of td_pair_coefficients, by name. */
typedef enum {
    TD_PAIR_K_G, TD_PAIR_K_O, TD_PAIR_K, TD_PAIR_C_G, TD_PAIR_C_NO, TD_PAIR_C_M, TD_PAIR_C_TO
} td_pair_quantity;

/* Quantity q of a tooth pair, every film term on, at each of the film
 * table's positions: v[i] at s_mm[i] (mm from N1), film->positions of
 * each (Figs 8, 9 and the explorer's views along the path). The path must
 * be the one the table was built on. */
void td_cycle_pair_along(const td_path *path, const td_film_table *film, td_pair_quantity q, double *v,
                         double *s_mm);

/* The cycle of the enhanced model with the switches of p (all off: the
 * conventional cycle, bit for bit). A film term that is not positive at a
 * position is left out there (see td_film_invalid). */
td_status td_cycle_enhanced(td_cycle *cy, const td_gear *g, const td_path *path, const td_film_table *film,
                            const td_scaling *sc, const td_params *p, int nodes, td_error *err);

/* The preset key most likely to blame when the response in these units
 * fails or is not finite: the dimensionless group furthest from 1 (in
 * decades) names it: F_m/(b k_ref) and e/b both far above 1 the backlash b
 * (it divides both, and x is measured in it), F_m/(b k_ref) alone the
 * torque, e/b alone the STE amplitude, omega_e the speed; with the
 * oscillator its own keys. `why` gets the key, its value and the group, in
 * words, with finite numbers only. */
const char *td_scaling_suspect(const td_scaling *sc, const td_params *p, char *why, size_t size);

/* TD_ERR_INVALID, naming a key, when the reference quantities (m_e, k_ref,
 * omega_n) or the groups (omega_e, F_m, F_e) are not finite and positive:
 * checked before they reach an integrator or a message. */
td_status td_scaling_check(const td_scaling *sc, const td_params *p, td_error *err);

/* The dimensionless oscillator of [oscillator] (td_params.h): no dimensional
 * scale (m_e = k_ref = omega_n = 1, b = 1 m so that x is in backlash units),
 * omega_e = omega, f_m, f_e, f_a as given, phase 0 at t = 0. */
void td_scaling_oscillator(td_scaling *sc, const td_params *p);

/* Its coefficients over one excitation cycle: k(tau) = 1 + sum_j a_j
 * cos(2 pi j tau + phi_j) with exact slopes (one zone, `nodes` nodes;
 * constant when there are no harmonics) and c = 2 zeta. */
td_status td_cycle_oscillator(td_cycle *cy, const td_params *p, int nodes, td_error *err);

/* Constant coefficients (one zone): for tests and the linear oscillator. */
td_status td_cycle_constant(td_cycle *cy, double k, double c, td_error *err);

void td_cycle_free(td_cycle *cy);

/* Coefficients at phase tau (cycles, taken mod 1) in zone `zone`. */
void td_cycle_eval(const td_cycle *cy, int zone, double tau, double *k, double *c);

/* td_cycle_eval for the integrator's inner loop: the same arithmetic as
 * td_pwgrid_eval2, bit for bit, without its calls and its division. */
static inline void td_cycle_eval_inline(const td_cycle *cy, int zone, double tau, double *k, double *c)
{
    const td_pwgrid *g = &cy->grid;
    int a = g->first[zone], last = g->first[zone + 1] - a - 1;
    double u = (tau - g->edge[zone]) * g->inv_h[zone];
    if (u < 0.0)
        u = 0.0;
    if (u > last)
        u = last;
    int j = (int)u;
    if (j >= last)
        j = last - 1;
    double t = u - j, h = cy->h[zone];
    j += a;
    double t2 = t * t, t3 = t2 * t;
    double h00 = 2.0 * t3 - 3.0 * t2 + 1.0, h10 = (t3 - 2.0 * t2 + t) * h;
    double h01 = -2.0 * t3 + 3.0 * t2, h11 = (t3 - t2) * h;
    *k = h00 * cy->k[j] + h10 * cy->dk[j] + h01 * cy->k[j + 1] + h11 * cy->dk[j + 1];
    *c = h00 * cy->c[j] + h10 * cy->dc[j] + h01 * cy->c[j + 1] + h11 * cy->dc[j + 1];
}

/* Zone containing tau mod 1 (a break belongs to the zone that starts there). */
int td_cycle_zone(const td_cycle *cy, double tau);

/* The first zone edge after the absolute phase tau_abs (mesh cycles): its
 * phase in *tau_edge, and its time (tau_edge - phase0) T returned. */
double td_cycle_next_edge(const td_cycle *cy, double tau_abs, double phase0, double T, double *tau_edge);

#ifdef __cplusplus
}
#endif

#endif
