#include "td_cycle.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void td_scaling_init(td_scaling *sc, const td_gear *g, const td_path *path, const td_params *p)
{
    memset(sc, 0, sizeof *sc);
    sc->m_e_kg = g->equivalent_mass_kg;
    sc->k_ref_n_per_m = path->k_mean_n_per_m;
    sc->omega_n_rad_s = sqrt(sc->k_ref_n_per_m / sc->m_e_kg);
    sc->backlash_m = p->backlash_um * 1e-6;
    sc->mesh_force_n = g->mesh_force_n;
    sc->omega_e = 2.0 * M_PI * g->mesh_frequency_hz / sc->omega_n_rad_s;
    sc->f_m = g->mesh_force_n / (sc->backlash_m * sc->k_ref_n_per_m);
    sc->f_e = p->ste_amplitude_um / p->backlash_um;
    sc->f_a = 0.0;
    sc->phase0 = p->mesh_phase_start;
    sc->ste_count = p->ste_harmonic_count;
    for (int r = 0; r < p->ste_harmonic_count; r++) {
        sc->ste_f[r] = p->ste_harmonics_um[r] / p->backlash_um;
        sc->ste_phase_deg[r] = r < p->ste_phase_count ? p->ste_phases_deg[r] : 0.0;
    }
}

/* Decades from 1; not finite or not positive counts as the furthest. */
static double decades(double v)
{
    return v > 0.0 && isfinite(v) ? fabs(log10(v)) : 1e3;
}

/* "2.8e+299" or "not a finite number": a message never shows inf or nan */
static void show(double v, char *buf, size_t size)
{
    if (isfinite(v))
        snprintf(buf, size, "%.3g", v);
    else
        snprintf(buf, size, "not a finite number");
}

const char *td_scaling_suspect(const td_scaling *sc, const td_params *p, char *why, size_t size)
{
    char a[48], b[48];
    if (p->osc_enabled) {
        /* the ranges bound every oscillator key: the forcing is the likeliest */
        double fm = fabs(p->osc_f_m), fe = fabs(p->osc_f_e) * p->osc_omega * p->osc_omega, fa = fabs(p->osc_f_a);
        const char *key = fe >= fm && fe >= fa ? "oscillator.f_e" : (fa >= fm ? "oscillator.f_a" : "oscillator.f_m");
        snprintf(why, size, "%s (the largest forcing of the oscillator)", key);
        return key;
    }
    double dm = decades(sc->f_m), de = p->ste_amplitude_um > 0.0 ? decades(sc->f_e) : 0.0;
    double dw = decades(sc->omega_e);
    const bool big_m = dm > 3.0 && !(sc->f_m < 1.0), big_e = de > 3.0 && !(sc->f_e < 1.0);
    show(sc->f_m, a, sizeof a);
    show(sc->f_e, b, sizeof b);
    if (big_m && (big_e || p->ste_amplitude_um == 0.0)) {
        snprintf(why, size,
                 "operating.backlash_um = %g um: the response x is measured in half backlashes, and "
                 "F_m / (b k_ref) is %s, e / b is %s",
                 p->backlash_um, a, b);
        return "operating.backlash_um";
    }
    if (dw >= dm && dw >= de) {
        show(sc->omega_e, a, sizeof a);
        snprintf(why, size, "operating.speed_pinion_rpm = %g rpm: the frequency ratio omega_e is %s",
                 p->speed_pinion_rpm, a);
        return "operating.speed_pinion_rpm";
    }
    if (de > dm) {
        snprintf(why, size, "operating.ste_amplitude_um = %g um: e / b is %s", p->ste_amplitude_um, b);
        return "operating.ste_amplitude_um";
    }
    snprintf(why, size, "operating.torque_pinion_nm = %g N m: F_m / (b k_ref) is %s", p->torque_pinion_nm, a);
    return "operating.torque_pinion_nm";
}

td_status td_scaling_check(const td_scaling *sc, const td_params *p, td_error *err)
{
    char v[48], why[512];
    const char *key = NULL;
    if (!(sc->m_e_kg > 0.0 && isfinite(sc->m_e_kg))) {
        show(sc->m_e_kg, v, sizeof v);
        snprintf(why, sizeof why,
                 "the equivalent mass m_e (%s kg) must be a positive number: it comes from gear.density_kg_m3 = "
                 "%g kg/m^3 and gear.face_width_mm = %g mm (solid disks), or from gear.inertia_pinion_kg_m2 and "
                 "gear.inertia_gear_kg_m2",
                 v, p->gear_density_kg_m3, p->face_width_mm);
        key = "gear.density_kg_m3";
    } else if (!(sc->k_ref_n_per_m > 0.0 && isfinite(sc->k_ref_n_per_m))) {
        show(sc->k_ref_n_per_m, v, sizeof v);
        snprintf(why, sizeof why,
                 "the mean mesh stiffness (%s N/m) must be a positive number: it comes from "
                 "gear.reduced_modulus_gpa = %g GPa and gear.face_width_mm = %g mm",
                 v, p->reduced_modulus_gpa, p->face_width_mm);
        key = "gear.reduced_modulus_gpa";
    } else if (!(sc->omega_e > 0.0 && isfinite(sc->omega_e) && isfinite(sc->f_m) && isfinite(sc->f_e))) {
        char s[200];
        key = td_scaling_suspect(sc, p, s, sizeof s);
        snprintf(why, sizeof why, "the dimensionless groups of Eq. (7) cannot be formed; the likeliest cause: %s",
                 s);
    }
    if (!key)
        return TD_OK;
    td_fail(err, TD_ERR_INVALID, "%s", why);
    td_error_blame(err, key);
    return TD_ERR_INVALID;
}

static td_status alloc_fields(td_cycle *cy, td_error *err)
{
    int n = cy->grid.nodes;
    cy->k = malloc((size_t)n * 4 * sizeof *cy->k);
    if (!cy->k) {
        td_pwgrid_free(&cy->grid);
        return td_fail(err, TD_ERR_NOMEM, "out of memory for the mesh cycle table");
    }
    cy->dk = cy->k + n;
    cy->c = cy->k + 2 * n;
    cy->dc = cy->k + 3 * n;
    return TD_OK;
}

static void finish(td_cycle *cy)
{
    for (int z = 0; z < cy->grid.zones; z++)
        cy->h[z] = 1.0 / cy->grid.inv_h[z];
    td_pwgrid_slopes(&cy->grid, cy->k, cy->dk);
    td_pwgrid_slopes(&cy->grid, cy->c, cy->dc);
    /* cycle means by the trapezoid rule per zone (nodes are uniform) */
    double km = 0.0, cm = 0.0;
    for (int z = 0; z < cy->grid.zones; z++) {
        int a = cy->grid.first[z], b = cy->grid.first[z + 1] - 1;
        double h = (cy->grid.edge[z + 1] - cy->grid.edge[z]) / (b - a);
        for (int i = a; i <= b; i++) {
            double w = (i == a || i == b) ? 0.5 * h : h;
            km += w * cy->k[i];
            cm += w * cy->c[i];
        }
    }
    cy->k_mean = km;
    cy->c_mean = cm;
    cy->k_min = HUGE_VAL;
    cy->k_max = -HUGE_VAL;
    for (int i = 0; i < cy->grid.nodes; i++) {
        cy->k_min = fmin(cy->k_min, cy->k[i]);
        cy->k_max = fmax(cy->k_max, cy->k[i]);
    }
}

/* The pair coefficients (N/m, N s/m) at s on path zone `zone`. */
typedef void (*pair_fn)(const void *ctx, int zone, double s, double *k, double *c);

typedef struct {
    const td_path *path;
} conventional_ctx;

static void conventional_pair(const void *ctx, int zone, double s, double *k, double *c)
{
    const td_path *path = ((const conventional_ctx *)ctx)->path;
    *k = td_path_eval(path, path->k_g, path->dk_g, zone, s);
    *c = td_path_eval(path, path->c_g, path->dc_g, zone, s);
}

/* Sums the pairs in contact at every phase of the cycle. */
static td_status build_cycle(td_cycle *cy, const td_gear *g, const td_path *path, const td_scaling *sc,
                             int nodes, pair_fn pair, const void *ctx, td_error *err)
{
    memset(cy, 0, sizeof *cy);
    /* The pair count changes when the newest pair enters at A (phase 0) and
     * when the oldest leaves at E (phase frac(eps)). */
    double f = g->contact_ratio - floor(g->contact_ratio);
    double edges[3] = {0.0, f, 1.0};
    int zones = 2;
    if (f < 1e-9 || f > 1.0 - 1e-9) {
        edges[1] = 1.0;
        zones = 1;
    }
    td_status st = td_pwgrid_init(&cy->grid, zones, edges, nodes, err);
    if (st != TD_OK)
        return st;
    if ((st = alloc_fields(cy, err)) != TD_OK)
        return st;
    const double cscale = 1.0 / (sc->m_e_kg * sc->omega_n_rad_s);
    for (int z = 0; z < zones; z++) {
        double mid = 0.5 * (edges[z] + edges[z + 1]);
        double s_mid[TD_MAX_PAIRS];
        int np = td_gear_pairs_at_phase(g, mid, s_mid);
        cy->pairs[z] = np;
        int pzone[TD_MAX_PAIRS];
        for (int j = 0; j < np; j++)
            pzone[j] = td_pwgrid_zone(&path->grid, s_mid[j]);
        for (int i = cy->grid.first[z]; i < cy->grid.first[z + 1]; i++) {
            double tau = cy->grid.x[i];
            double k = 0.0, c = 0.0;
            for (int j = 0; j < np; j++) {
                double s = g->s_a_m + (tau + j) * g->base_pitch_m, kj, cj;
                pair(ctx, pzone[j], s, &kj, &cj);
                k += kj;
                c += cj;
            }
            cy->k[i] = k / sc->k_ref_n_per_m;
            cy->c[i] = c * cscale;
        }
    }
    finish(cy);
    return TD_OK;
}

td_status td_cycle_conventional(td_cycle *cy, const td_gear *g, const td_path *path,
                                const td_scaling *sc, int nodes, td_error *err)
{
    conventional_ctx ctx = {path};
    return build_cycle(cy, g, path, sc, nodes, conventional_pair, &ctx, err);
}

typedef struct {
    const td_path *path;
    const td_film_table *film;
    bool stiffness, normal, tangential;
} enhanced_ctx;

void td_cycle_pair_enhanced(const td_path *path, const td_film_table *film, bool stiffness, bool normal,
                            bool tangential, int zone, double s, td_pair_coefficients *out)
{
    out->k_g = td_path_eval(path, path->k_g, path->dk_g, zone, s);
    out->c_g = td_path_eval(path, path->c_g, path->dc_g, zone, s);
    out->mu = td_path_eval(path, path->mu, path->dmu, zone, s);
    td_film_eval(film, &path->grid, zone, s, &out->k_o, &out->c_no, &out->c_to);
    /* Eqs. (26), (27): the film and the teeth in series; Eq. (28) c_n = c_to.
     * A film term that is not positive (a position where the film did not
     * respond to the load increment; td_film_invalid counts them) is left
     * out there rather than turned into a negative spring or damper. */
    out->k = stiffness && out->k_o > 0.0 ? 1.0 / (1.0 / out->k_g + 1.0 / out->k_o) : out->k_g;
    out->c_m = normal && out->c_no > 0.0 ? 1.0 / (1.0 / out->c_g + 1.0 / out->c_no) : out->c_g;
    out->c_n = tangential && out->c_to >= 0.0 && isfinite(out->c_to) ? out->c_to : 0.0;
    out->c = out->c_m + out->mu * out->c_n;
}

static void enhanced_pair(const void *ctx, int zone, double s, double *k, double *c)
{
    const enhanced_ctx *e = ctx;
    td_pair_coefficients pc;
    td_cycle_pair_enhanced(e->path, e->film, e->stiffness, e->normal, e->tangential, zone, s, &pc);
    *k = pc.k;
    *c = pc.c;
}

td_status td_cycle_enhanced(td_cycle *cy, const td_gear *g, const td_path *path, const td_film_table *film,
                            const td_scaling *sc, const td_params *p, int nodes, td_error *err)
{
    if (!p->film_stiffness && !p->normal_damping && !p->tangential_damping)
        return td_cycle_conventional(cy, g, path, sc, nodes, err);
    if (film->positions != path->grid.nodes)
        return td_fail(err, TD_ERR_INVALID, "the film table (%d positions) does not belong to this path (%d)",
                       film->positions, path->grid.nodes);
    enhanced_ctx ctx = {path, film, p->film_stiffness, p->normal_damping, p->tangential_damping};
    return build_cycle(cy, g, path, sc, nodes, enhanced_pair, &ctx, err);
}

td_status td_cycle_constant(td_cycle *cy, double k, double c, td_error *err)
{
    memset(cy, 0, sizeof *cy);
    double edges[2] = {0.0, 1.0};
    td_status st = td_pwgrid_init(&cy->grid, 1, edges, 5, err);
    if (st != TD_OK)
        return st;
    if ((st = alloc_fields(cy, err)) != TD_OK)
        return st;
    cy->pairs[0] = 1;
    for (int i = 0; i < cy->grid.nodes; i++) {
        cy->k[i] = k;
        cy->c[i] = c;
    }
    finish(cy);
    return TD_OK;
}

void td_scaling_oscillator(td_scaling *sc, const td_params *p)
{
    memset(sc, 0, sizeof *sc);
    sc->m_e_kg = 1.0;
    sc->k_ref_n_per_m = 1.0;
    sc->omega_n_rad_s = 1.0;
    sc->backlash_m = 1.0;
    sc->mesh_force_n = p->osc_f_m;
    sc->omega_e = p->osc_omega;
    sc->f_m = p->osc_f_m;
    sc->f_e = p->osc_f_e;
    sc->f_a = p->osc_f_a;
    sc->phase0 = 0.0;
    sc->ste_count = p->osc_ste_count;
    for (int r = 0; r < p->osc_ste_count; r++) {
        sc->ste_f[r] = p->osc_ste_harmonics[r];
        sc->ste_phase_deg[r] = r < p->osc_ste_phase_count ? p->osc_ste_phases_deg[r] : 0.0;
    }
}

td_status td_cycle_oscillator(td_cycle *cy, const td_params *p, int nodes, td_error *err)
{
    if (p->osc_harmonics == 0)
        return td_cycle_constant(cy, 1.0, 2.0 * p->osc_zeta, err);
    memset(cy, 0, sizeof *cy);
    double edges[2] = {0.0, 1.0};
    td_status st = td_pwgrid_init(&cy->grid, 1, edges, nodes, err);
    if (st != TD_OK)
        return st;
    if ((st = alloc_fields(cy, err)) != TD_OK)
        return st;
    cy->pairs[0] = 1;
    for (int i = 0; i < cy->grid.nodes; i++) {
        double tau = cy->grid.x[i];
        double k = 1.0;
        for (int j = 0; j < p->osc_harmonics; j++) {
            double phi = j < p->osc_phases ? p->osc_stiffness_phases_deg[j] * M_PI / 180.0 : 0.0;
            k += p->osc_stiffness_harmonics[j] * cos(2.0 * M_PI * (j + 1) * tau + phi);
        }
        cy->k[i] = k;
        cy->c[i] = 2.0 * p->osc_zeta;
    }
    finish(cy);
    /* the slopes are known exactly: keep the cubic's error at O(h^4) with a
     * small constant instead of that of finite differences */
    for (int i = 0; i < cy->grid.nodes; i++) {
        double tau = cy->grid.x[i], dk = 0.0;
        for (int j = 0; j < p->osc_harmonics; j++) {
            double phi = j < p->osc_phases ? p->osc_stiffness_phases_deg[j] * M_PI / 180.0 : 0.0;
            double wj = 2.0 * M_PI * (j + 1);
            dk -= p->osc_stiffness_harmonics[j] * wj * sin(wj * tau + phi);
        }
        cy->dk[i] = dk;
    }
    /* the trapezoid rule over whole periods of a trigonometric polynomial is
     * exact: the mean is 1 up to rounding, and finish() already has it */
    return TD_OK;
}

void td_cycle_free(td_cycle *cy)
{
    td_pwgrid_free(&cy->grid);
    free(cy->k);
    cy->k = NULL;
}

void td_cycle_eval(const td_cycle *cy, int zone, double tau, double *k, double *c)
{
    td_pwgrid_eval2(&cy->grid, cy->k, cy->dk, cy->c, cy->dc, zone, tau, k, c);
}

int td_cycle_zone(const td_cycle *cy, double tau)
{
    return td_pwgrid_zone(&cy->grid, tau - floor(tau));
}

double td_cycle_next_edge(const td_cycle *cy, double tau_abs, double phase0, double T, double *tau_edge)
{
    double m = floor(tau_abs);
    double frac = tau_abs - m;
    *tau_edge = m + 1.0 + cy->grid.edge[1];
    for (int z = 1; z <= cy->grid.zones; z++) {
        double e = cy->grid.edge[z]; /* edge[zones] = 1 */
        if (e > frac + 1e-12) {
            *tau_edge = m + e;
            break;
        }
    }
    return (*tau_edge - phase0) * T;
}

void td_cycle_pair_at(const td_path *path, const td_film_table *film, int i, td_pair_coefficients *out)
{
    td_cycle_pair_enhanced(path, film, true, true, true, td_pwgrid_node_zone(&path->grid, i), film->s_m[i], out);
}

void td_cycle_pair_along(const td_path *path, const td_film_table *film, td_pair_quantity q, double *v,
                         double *s_mm)
{
    for (int i = 0; i < film->positions; i++) {
        td_pair_coefficients pc;
        td_cycle_pair_at(path, film, i, &pc);
        const double values[] = {pc.k_g, pc.k_o, pc.k, pc.c_g, pc.c_no, pc.c_m, pc.c_to};
        v[i] = values[q];
        s_mm[i] = film->s_m[i] * 1e3;
    }
}
