#include "td_film.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/mman.h>
#include <unistd.h>

void td_film_ehl_opts(const td_params *p, double moes_m, td_ehl_opts *o)
{
    td_ehl_opts_default(o);
    o->nodes = p->ehl_nodes;
    o->x_in = p->ehl_inlet;
    o->x_out = p->ehl_outlet;
    if (p->ehl_domain == TD_EHL_DOMAIN_FLOODED) {
        /* at the spacing of ehl_nodes over the paper's domain, whatever
         * ehl_inlet and ehl_outlet say */
        o->x_in = -4.5;
        o->x_out = 1.5;
        td_ehl_opts_flooded(o, moes_m);
    }
}

double td_film_lightest_moes(const td_gear *g, const td_path *path, const td_params *p)
{
    double lightest = HUGE_VAL;
    for (int i = 0; i < path->grid.nodes; i++) {
        td_ehl_case c;
        td_error e;
        if (td_film_ehl_case(g, path, p, path->grid.x[i], td_pwgrid_node_zone(&path->grid, i), &c, &e) != TD_OK)
            continue;
        const double er = c.reduced_modulus_pa * c.radius_m, w = c.load_n_per_m / er,
                     u = c.eta0_pa_s * 0.5 * (c.u_p_m_s + c.u_g_m_s) / er;
        if (w > 0.0 && u > 0.0)
            lightest = fmin(lightest, w / sqrt(2.0 * u));
    }
    return lightest;
}

td_status td_film_ehl_case(const td_gear *g, const td_path *path, const td_params *p, double s_m,
                           int zone, td_ehl_case *c, td_error *err)
{
    if (!(s_m >= g->s_a_m && s_m <= g->s_e_m))
        return td_fail(err, TD_ERR_INVALID,
                       "s = %.4f mm is outside the path of contact [%.4f, %.4f] mm (A to E, from N1)",
                       s_m * 1e3, g->s_a_m * 1e3, g->s_e_m * 1e3);
    if (zone < 0)
        zone = td_pwgrid_zone(&path->grid, s_m);
    td_kinematics k;
    td_gear_kinematics(g, s_m, &k);
    c->load_n_per_m = td_path_eval(path, path->load_n, path->dload_n, zone, s_m) / g->face_width_m;
    c->radius_m = k.radius_m;
    c->u_p_m_s = k.u_m_s[0];
    c->u_g_m_s = k.u_m_s[1];
    c->reduced_modulus_pa = p->reduced_modulus_gpa * 1e9;
    c->eta0_pa_s = p->eta0_pa_s;
    c->alpha_per_pa = p->alpha_per_pa;
    c->tau0_pa = p->newtonian ? HUGE_VAL : p->tau0_mpa * 1e6;
    c->rho0_kg_m3 = p->oil_density_kg_m3;
    c->viscosity = TD_VISCOSITY_ROELANDS;
    c->density = TD_DENSITY_DOWSON_HIGGINSON;
    c->rigid = false;
    c->length_scale_m = 0.0;
    return TD_OK;
}

void td_film_key(const td_params *p, char *key, size_t size)
{
    /* %.17g: exact; any change of these inputs is a different table, and
     * so is a change of the code that computes it (TD_FILM_ALGORITHM) */
    snprintf(key, size,
             "film=%d tribodyn=%s z=%d,%d m=%.17g a=%.17g ha=%.17g hf=%.17g rf=%.17g x=%.17g,%.17g b=%.17g "
             "E=%.17g nu=%.17g "
             "bore=%.17g,%.17g stiff=%d T=%.17g n=%.17g eta0=%.17g alpha=%.17g tau0=%.17g newt=%d rho0=%.17g "
             "pos=%d nodes=%d in=%.17g out=%.17g inc=%.17g%s%s",
             TD_FILM_ALGORITHM, TD_VERSION, p->teeth_pinion, p->teeth_gear, p->module_mm, p->pressure_angle_deg,
             p->addendum_coefficient,
             p->dedendum_coefficient, p->root_radius_coefficient, p->profile_shift_pinion,
             p->profile_shift_gear, p->face_width_mm, p->reduced_modulus_gpa, p->poisson_ratio,
             p->bore_radius_pinion_mm, p->bore_radius_gear_mm, (int)p->mesh_stiffness, p->torque_pinion_nm,
             p->speed_pinion_rpm, p->eta0_pa_s, p->alpha_per_pa, p->tau0_mpa, (int)p->newtonian,
             p->oil_density_kg_m3, p->path_positions, p->ehl_nodes, p->ehl_inlet, p->ehl_outlet,
             p->film_increment, p->ehl_domain == TD_EHL_DOMAIN_FLOODED ? " domain=flooded" : "",
             p->film_displacement == TD_FILM_LOAD_WEIGHTED ? " displacement=load" : "");
}

int td_film_profile_first(const td_film_table *t)
{
    const int n = t->nodes;
    if (n < 3)
        return 0;
    const double first = t->X[1] - t->X[0], last = t->X[n - 1] - t->X[n - 2];
    if (!(first > last * (1.0 + 1e-6))) /* uniform */
        return 0;
    int i = 0;
    while (i < n - 1 && t->X[i] < -4.5)
        i++;
    return i;
}

size_t td_film_table_block(int positions, int nodes)
{
    size_t n = (size_t)positions;
    return n * 14 + (size_t)nodes + 2 * n * (size_t)nodes;
}

td_status td_film_table_alloc(td_film_table *t, int positions, int nodes, td_error *err)
{
    memset(t, 0, sizeof *t);
    t->positions = positions;
    t->nodes = nodes;
    size_t n = (size_t)positions;
    /* megabytes, filled at once: map them prefaulted (one kernel call, not a
     * page fault per 4 KiB, which costs more than the copy in a VM) */
    size_t bytes = td_film_table_block(positions, nodes) * sizeof *t->s_m;
    void *block = mmap(NULL, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_POPULATE, -1, 0);
    t->s_m = block == MAP_FAILED ? NULL : block;
    t->block_bytes = block == MAP_FAILED ? 0 : bytes;
    t->converged = calloc(n, 1);
    if (!t->s_m || !t->converged) {
        td_film_table_free(t);
        return td_fail(err, TD_ERR_NOMEM, "out of memory for the film table (%d positions)", positions);
    }
    double **fields[] = {&t->dt_s, &t->k_o, &t->c_no, &t->c_to, &t->h_c_m, &t->h_min_m, &t->p_max_pa,
                         &t->spike_x_m, &t->traction_n, &t->half_width_m, &t->p_hertz_pa, &t->radius_m};
    for (size_t f = 0; f < sizeof fields / sizeof fields[0]; f++)
        *fields[f] = t->s_m + (f + 1) * n;
    t->X = t->s_m + 14 * n;
    t->P = t->X + nodes;
    t->H = t->P + n * (size_t)nodes;
    return TD_OK;
}

void td_film_table_free(td_film_table *t)
{
    if (t->s_m)
        munmap(t->s_m, t->block_bytes);
    free(t->converged);
    t->s_m = NULL;
    t->converged = NULL;
    t->positions = 0;
}

void td_film_eval(const td_film_table *t, const td_pwgrid *grid, int zone, double s, double *k_o, double *c_no,
                  double *c_to)
{
    const int a = grid->first[zone], b = grid->first[zone + 1] - 1;
    double u = (s - grid->x[a]) * grid->inv_h[zone];
    int i = (int)floor(u);
    if (i < 0)
        i = 0;
    if (i > b - a - 1)
        i = b - a - 1;
    double w = u - i;
    if (w < 0.0)
        w = 0.0;
    if (w > 1.0)
        w = 1.0;
    i += a;
    *k_o = (1.0 - w) * t->k_o[i] + w * t->k_o[i + 1];
    *c_no = (1.0 - w) * t->c_no[i] + w * t->c_no[i + 1];
    *c_to = (1.0 - w) * t->c_to[i] + w * t->c_to[i + 1];
}

int td_film_invalid(const td_film_table *t)
{
    int n = 0;
    for (int i = 0; i < t->positions; i++)
        n += !(t->k_o[i] > 0.0 && isfinite(t->k_o[i]) && t->c_no[i] > 0.0 && isfinite(t->c_no[i]) &&
               t->c_to[i] >= 0.0 && isfinite(t->c_to[i]));
    return n;
}

int td_film_unconverged(const td_film_table *t)
{
    int n = 0;
    for (int i = 0; i < t->positions; i++)
        n += !t->converged[i];
    return n;
}
