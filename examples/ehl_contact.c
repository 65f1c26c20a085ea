/* One EHL line contact through libtribodyn: the Table 1 gear pair at its
 * pitch point, solved by the transient non-Newtonian solver from a Hertzian
 * start; prints the central and minimum film thickness beside Pan-Hamrock's
 * formulas. Usage: ehl_contact [PRESET.ini] */
#include <stdio.h>

#include <tribodyn/tribodyn.h>

int main(int argc, char **argv)
{
    td_params p;
    td_error err;
    td_params_default(&p);
    if (argc > 1 && td_preset_load(argv[1], &p, NULL, &err) != TD_OK) {
        fprintf(stderr, "ehl_contact: %s\n", err.msg);
        return 1;
    }
    td_gear g;
    td_path path;
    if (td_gear_init(&g, &p, &err) != TD_OK || td_path_build(&path, &g, &p, &err) != TD_OK) {
        fprintf(stderr, "ehl_contact: %s\n", err.msg);
        return 1;
    }
    /* the contact at the pitch point: load, radius and speeds from the path */
    td_ehl_case c;
    td_ehl_opts o;
    td_film_ehl_opts(&p, td_film_lightest_moes(&g, &path, &p), &o);
    td_ehl *solver = NULL;
    td_ehl_result r;
    td_status st = td_film_ehl_case(&g, &path, &p, g.s_p_m, -1, &c, &err);
    if (st == TD_OK && !(solver = td_ehl_create(&o, &err)))
        st = err.code;
    if (st == TD_OK)
        st = td_ehl_solve(solver, &c, TD_EHL_START_HERTZ, 0.0, &r, &err);
    if (st == TD_OK) {
        double um = r.u_entrain_m_s, e = c.reduced_modulus_pa;
        printf("load %.1f N/m, R %.3f mm, u_e %.3f m/s, p_max %.4f GPa\n", c.load_n_per_m, c.radius_m * 1e3, um,
               r.p_max_pa * 1e-9);
        printf("h_c %.4f um (Pan-Hamrock %.4f)\n", r.h_central_m * 1e6,
               td_pan_hamrock_central_m(c.load_n_per_m, c.radius_m, um, c.eta0_pa_s, c.alpha_per_pa, e) * 1e6);
        printf("h_min %.4f um (Pan-Hamrock %.4f)\n", r.h_min_m * 1e6,
               td_pan_hamrock_minimum_m(c.load_n_per_m, c.radius_m, um, c.eta0_pa_s, c.alpha_per_pa, e) * 1e6);
    } else {
        fprintf(stderr, "ehl_contact: %s\n", err.msg);
    }
    td_ehl_free(solver);
    td_path_free(&path);
    return st == TD_OK ? 0 : 1;
}
