/* Mesh stiffness and damping: tooth-pair stiffness models, load sharing and
 * the mesh damping of Eq. (12), tabulated along the path of contact.
 *
 * Models (the `[model] mesh_stiffness` key):
 *   ishikawa - Ishikawa's rectangle + trapezoid tooth (Eqs. 9-11; the paper's)
 *   iso6336  - ISO 6336-1 method B single stiffness c' and mesh stiffness
 *              c_gamma_alpha, distributed along the path (docs/model.md)
 *   potential - potential energy (Yang & Lin 1987, Tian 2004): bending, shear
 *              and axial compression of the generated tooth (involute and
 *              trochoidal fillet), Sainsot et al. (2004) fillet foundation
 * All are linear in the deflection: the dynamic load does not change the
 * stiffness. ISO 6336 sets its level from the nominal line load (below
 * 100 N/mm c' is reduced by (F_t/b / 100 N/mm)^0.25), so with it the
 * stiffness depends on the torque; Ishikawa's and the potential-energy
 * stiffness do not. */
#ifndef TD_MESH_H
#define TD_MESH_H

#include "td_gear.h"
#include "td_pwgrid.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Ishikawa's equivalent tooth of one gear: a rectangle of width S_F from
 * the root circle up to h_r, under a trapezoid whose flanks meet at h_i.
 * Heights along the tooth centre line, from the root circle. */
typedef struct {
    double s_f_m;   /* rectangle width = chordal thickness where the involute starts */
    double h_r_m;   /* rectangle height: root circle to form circle */
    double h_i_m;   /* height where the trapezoid's flanks meet */
    double h_tip_m; /* height of the tip */
    double s_tip_m; /* chordal thickness at the tip */
} td_ishikawa_tooth;

/* Compliance terms of one tooth for a unit normal load (m/N). */
typedef struct {
    double bending_rect, bending_trap, shear, foundation;
    double load_angle_rad; /* omega: load line vs. normal to the centre line */
    double load_height_m;  /* h_x: where the load line crosses the centre line */
} td_ishikawa_terms;

void td_ishikawa_tooth_build(const td_gear *g, int i, td_ishikawa_tooth *t);

/* Compliance of tooth i (0 pinion, 1 gear) loaded at contact radius r. */
double td_ishikawa_tooth_compliance(const td_gear *g, int i, const td_ishikawa_tooth *t,
                                    double e_pa, double nu, double r_contact_m,
                                    td_ishikawa_terms *terms);

/* ISO 6336-1:2019 method B. */
typedef struct {
    double q_prime;          /* minimum flexibility, mm um / N */
    double c_th;             /* theoretical single stiffness 1/q', N/(mm um) */
    double c_m, c_r, c_b;    /* correction factors */
    double c_prime_n_per_m;  /* single-pair stiffness c' times face width */
    double c_gamma_n_per_m;  /* mean mesh stiffness c_gamma_alpha times face width */
} td_iso6336;

void td_iso6336_stiffness(const td_gear *g, const td_params *p, td_iso6336 *out);

/* Potential-energy compliances of one tooth for a unit normal load (m/N). */
typedef struct {
    double bending, shear, axial, foundation;
    double load_angle_rad, load_height_m, contact_height_m;
    double sainsot[4];     /* L*, M*, P*, Q* */
} td_potential_terms;

double td_potential_tooth_compliance(const td_gear *g, const td_params *p, int i, double r_contact_m,
                                     td_potential_terms *terms);

/* Stiffness of one tooth pair in contact at s (N/m), for the given model. */
double td_mesh_pair_stiffness(const td_gear *g, const td_params *p, td_stiffness_model model,
                              double s_m);

/* Mean over one mesh cycle of the summed stiffness of the pairs in contact
 * (N/m), by integrating the pair stiffness along the path. */
double td_mesh_mean_stiffness(const td_gear *g, const td_params *p, td_stiffness_model model);

/* Per tooth pair, as a function of that pair's position s along the path. */
typedef struct {
    td_pwgrid grid;      /* s from A to E, zones split at D and B */
    int *pairs;          /* pairs in contact while this pair is at s */
    double *k_g;         /* pair stiffness, N/m */
    double *load_n;      /* quasi-static normal load on this pair, N */
    double *c_g;         /* this pair's share of the mesh damping (Eq. 12), N s/m */
    double *mu;          /* lever factor of Eq. (4) at s */
    double *dk_g, *dload_n, *dc_g, *dmu; /* slopes for td_pwgrid_eval */
    double k_mean_n_per_m;  /* mean summed mesh stiffness over a cycle */
} td_path;

/* Tabulates the pair quantities at about p->path_positions positions for
 * the model p->mesh_stiffness. Load sharing is stiffness-proportional,
 * w_i = W k_i / sum k; the mesh damping c_g = 2 xi sqrt(k_g(t) m_e) of the
 * summed stiffness is split between the pairs in proportion to stiffness. */
td_status td_path_build(td_path *path, const td_gear *g, const td_params *p, td_error *err);
void td_path_free(td_path *path);

/* Interpolates one of the path's fields at s on the given grid zone. */
double td_path_eval(const td_path *path, const double *field, const double *slope, int zone,
                    double s_m);

#ifdef __cplusplus
}
#endif

#endif
