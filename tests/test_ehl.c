/* The EHL solver against independent oracles, each under the assumptions it
 * was derived with: the Hertz pressure's flat deformation, the rigid
 * isoviscous (Martin) limit, Moes' formula (Newtonian, Barus,
 * incompressible), Pan-Hamrock (Newtonian, Roelands, Dowson-Higginson),
 * grid convergence, the Newtonian limit of the Ree-Eyring path, and the
 * transient squeeze response. Tables are printed into the test log. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "td_ehl.h"
#include "td_film.h"
#include "td_film_formulas.h"
#include "td_pipeline.h"

static td_ehl *solver(int nodes)
{
    td_ehl_opts o;
    td_ehl_opts_default(&o);
    o.nodes = nodes;
    td_error err;
    td_ehl *s = td_ehl_create(&o, &err);
    if (!s)
        fail_msg("%s", err.msg);
    return s;
}

/* A contact with given Moes M and L (Newtonian, Barus, incompressible). */
static td_ehl_case moes_case(double m, double l)
{
    const double r = 0.01, e = 2.26e11, u = 1e-11, eta0 = 0.05, um = u * e * r / eta0;
    td_ehl_case c = {m * sqrt(2.0 * u) * e * r, r, um, um, e, eta0, l * pow(2.0 * u, -0.25) / e, HUGE_VAL, 870.0,
                     TD_VISCOSITY_BARUS, TD_DENSITY_CONSTANT, false, 0.0};
    return c;
}

/* Table 1's gear pair and tooth-pair table along the path. */
static void table1_pair(td_params *p, td_gear *g, td_path *path)
{
    td_params_default(p);
    td_error err;
    if (td_gear_init(g, p, &err) != TD_OK || td_path_build(path, g, p, &err) != TD_OK)
        fail_msg("%s", err.msg);
}

/* The Table 1 contact at s (m from N1): quasi-static load of the pair there. */
static td_ehl_case table1_case(double s_m, double *load_out)
{
    td_params p;
    td_gear g;
    td_path path;
    table1_pair(&p, &g, &path);
    td_kinematics k;
    td_gear_kinematics(&g, s_m, &k);
    int z = td_pwgrid_zone(&path.grid, s_m);
    double w = td_path_eval(&path, path.load_n, path.dload_n, z, s_m) / g.face_width_m;
    td_path_free(&path);
    if (load_out)
        *load_out = w;
    td_ehl_case c = {w, k.radius_m, k.u_m_s[0], k.u_m_s[1], 228e9, 0.075, 2.19e-8, 10e6, 870.0,
                     TD_VISCOSITY_ROELANDS, TD_DENSITY_DOWSON_HIGGINSON, false, 0.0};
    return c;
}

static double table1_point(int which)
{
    td_params p;
    td_params_default(&p);
    td_gear g;
    td_error err;
    td_gear_init(&g, &p, &err);
    /* a hair inside the path so that the pair's zone is unambiguous */
    return which == 0 ? g.s_a_m + 1e-9 : (which == 1 ? g.s_p_m : g.s_e_m - 1e-9);
}

static void formulas_sample_values(void **state)
{
    (void)state;
    /* MODEL-NOTES: H_M,c(10,10) = 5.340, (20,10) = 4.994, (100,10) = 4.218 */
    assert_true(fabs(td_moes_central(10, 10) - 5.340) < 0.001);
    assert_true(fabs(td_moes_central(20, 10) - 4.994) < 0.001);
    assert_true(fabs(td_moes_central(100, 10) - 4.218) < 0.001);
    /* Table 1 pitch point: Pan-Hamrock central 1.16 um, minimum 1.01 um, D-H minimum 1.09 um */
    double w = 116.3e3, r = 16.26e-3, u = 2.731;
    assert_true(fabs(td_pan_hamrock_central_m(w, r, u, 0.075, 2.19e-8, 228e9) - 1.16e-6) < 0.01e-6);
    assert_true(fabs(td_pan_hamrock_minimum_m(w, r, u, 0.075, 2.19e-8, 228e9) - 1.01e-6) < 0.01e-6);
    assert_true(fabs(td_dowson_higginson_minimum_m(w, r, u, 0.075, 2.19e-8, 228e9) - 1.09e-6) < 0.01e-6);
}

static void table1_points_converge_with_load_balance(void **state)
{
    (void)state;
    td_ehl *s = solver(961);
    const char *name[3] = {"A", "P", "E"};
    printf("# Table 1, Ree-Eyring, Roelands + Dowson-Higginson, 961 nodes\n");
    printf("# point  w [kN/m]  M      L      h_c [um]  h_min [um]  p_max [GPa]  x_pmax [um]  load err  iters\n");
    for (int q = 0; q < 3; q++) {
        td_ehl_case c = table1_case(table1_point(q), NULL);
        td_ehl_result r;
        td_error err;
        td_status st = td_ehl_solve(s, &c, TD_EHL_START_HERTZ, 0.0, &r, &err);
        if (st != TD_OK)
            fail_msg("%s: %s", name[q], err.msg);
        printf("# %-5s  %8.2f  %5.2f  %5.2f  %8.4f  %10.4f  %11.4f  %11.1f  %8.1e  %d\n", name[q],
               c.load_n_per_m * 1e-3, r.moes_m, r.moes_l, r.h_central_m * 1e6, r.h_min_m * 1e6,
               r.p_max_pa * 1e-9, r.x_p_max_m * 1e6, r.load_error, r.cycles);
        assert_true(r.converged);
        assert_true(r.load_error < 1e-6);
        assert_true(r.h_min_m > 0.0 && r.h_min_m < r.h_central_m);
        /* the film carries the load: integral of p dx = w */
        double integral = 0.0;
        for (int i = 0; i < r.nodes - 1; i++)
            integral += 0.5 * (r.p_pa[i] + r.p_pa[i + 1]) * (r.x_m[i + 1] - r.x_m[i]);
        assert_true(fabs(integral - c.load_n_per_m) < 1e-6 * c.load_n_per_m);
    }
    td_ehl_free(s);
}

static void hertz_pressure_deforms_flat(void **state)
{
    (void)state;
    /* -(1/pi) int ln|X - X'| sqrt(1 - X'^2) dX' = -X^2/2 + 1/4 + ln(2)/2 on |X| <= 1:
     * with the Hertz pressure and no lubricant (M huge) the film is flat */
    td_ehl *s = solver(961);
    td_ehl_case c = moes_case(200.0, 10.0);
    td_ehl_result r;
    td_error err;
    assert_int_equal(td_ehl_solve(s, &c, TD_EHL_START_HERTZ, 0.0, &r, &err), TD_OK);
    double worst = 0.0;
    for (int i = 0; i < r.nodes; i++) {
        double x = r.X[i];
        if (x < -0.8 || x > 0.5)
            continue;
        worst = fmax(worst, fabs(r.P[i] - sqrt(1.0 - x * x)));
    }
    printf("# M = 200, L = 10: |P - sqrt(1 - X^2)| <= %.4f on [-0.8, 0.5]\n", worst);
    assert_true(worst < 0.03);
    td_ehl_free(s);
}

static void rigid_isoviscous_martin(void **state)
{
    (void)state;
    /* rigid cylinder, constant viscosity, incompressible: w = 2.4458 eta0 (u_p + u_g) R / h0,
     * rupture at x = 0.475 sqrt(2 R h0). A high M keeps the pressure zone
     * (width ~ sqrt(2 R h0)) deep inside the domain; fine nodes resolve it. */
    td_ehl_opts o;
    td_ehl_opts_default(&o);
    o.nodes = 3841;
    td_error err;
    td_ehl *s = td_ehl_create(&o, &err);
    assert_non_null(s);
    td_ehl_case c = moes_case(10.0, 0.0);
    c.rigid = true;
    c.viscosity = TD_VISCOSITY_CONSTANT;
    td_ehl_result r;
    if (td_ehl_solve(s, &c, TD_EHL_START_HERTZ, 0.0, &r, &err) != TD_OK)
        fail_msg("%s", err.msg);
    double h0 = r.H0 * r.half_width_m * r.half_width_m / c.radius_m;
    double w_martin = td_martin_load_n_per_m(c.eta0_pa_s, c.u_p_m_s + c.u_g_m_s, c.radius_m, h0);
    /* rupture: the last pressurised nodes, P ~ (x_c - x)^2 near the free boundary */
    int k = r.nodes - 2;
    while (k > 0 && r.P[k] <= 0.0)
        k--;
    double ratio = sqrt(r.P[k - 1] / r.P[k]);
    double x_c = (ratio * r.x_m[k] - r.x_m[k - 1]) / (ratio - 1.0);
    double x_martin = td_martin_cavitation_m(c.radius_m, h0);
    printf("# rigid isoviscous: load %.6g vs Martin %.6g N/m (%.3f %%), rupture %.4g vs %.4g um (%.2f %%)\n",
           c.load_n_per_m, w_martin, 100.0 * (c.load_n_per_m / w_martin - 1.0), x_c * 1e6, x_martin * 1e6,
           100.0 * (x_c / x_martin - 1.0));
    assert_true(fabs(c.load_n_per_m / w_martin - 1.0) < 0.005);
    assert_true(fabs(x_c / x_martin - 1.0) < 0.02);
    td_ehl_free(s);
}

static void moes_grid(void **state)
{
    (void)state;
    td_ehl *s = solver(961);
    const double ms[] = {2, 5, 10, 20, 50}, ls[] = {5, 10, 16};
    printf("# Newtonian, Barus, incompressible: central film H_M vs Moes (1992)\n#  M     L    solver   Moes    ratio\n");
    for (size_t a = 0; a < 5; a++)
        for (size_t b = 0; b < 3; b++) {
            td_ehl_case c = moes_case(ms[a], ls[b]);
            td_ehl_result r;
            td_error err;
            if (td_ehl_solve(s, &c, TD_EHL_START_HERTZ, 0.0, &r, &err) != TD_OK)
                fail_msg("M = %g, L = %g: %s", ms[a], ls[b], err.msg);
            double u = c.eta0_pa_s * c.u_p_m_s / (c.reduced_modulus_pa * c.radius_m);
            double hm = r.h_central_m / c.radius_m / sqrt(2.0 * u), moes = td_moes_central(ms[a], ls[b]);
            printf("# %4.0f  %4.0f  %7.4f  %7.4f  %6.4f\n", ms[a], ls[b], hm, moes, hm / moes);
            assert_true(fabs(hm / moes - 1.0) < 0.10);
        }
    td_ehl_free(s);
}

static void pan_hamrock_at_table1_points(void **state)
{
    (void)state;
    /* Pan and Hamrock fitted fully flooded solutions: the paper's inlet at
     * -4.5 half-widths starves these light loads, so the inlet is moved to
     * -12 (same spacing); Newtonian, Roelands + Dowson-Higginson */
    td_ehl_opts o;
    td_ehl_opts_default(&o);
    o.x_in = -12.0;
    o.nodes = 2241;
    td_error err;
    td_ehl *s = td_ehl_create(&o, &err);
    assert_non_null(s);
    const char *name[3] = {"A", "P", "E"};
    printf("# Newtonian, Roelands + Dowson-Higginson, inlet at -12 c, vs Pan-Hamrock (1989)\n");
    printf("# point  M      h_c [um]  P-H     ratio   h_min [um]  P-H     ratio   spike [GPa] at x [um]\n");
    for (int q = 0; q < 3; q++) {
        td_ehl_case c = table1_case(table1_point(q), NULL);
        c.tau0_pa = HUGE_VAL;
        td_ehl_result r;
        if (td_ehl_solve(s, &c, TD_EHL_START_HERTZ, 0.0, &r, &err) != TD_OK)
            fail_msg("%s: %s", name[q], err.msg);
        double um = r.u_entrain_m_s;
        double hc = td_pan_hamrock_central_m(c.load_n_per_m, c.radius_m, um, c.eta0_pa_s, c.alpha_per_pa,
                                             c.reduced_modulus_pa);
        double hmin = td_pan_hamrock_minimum_m(c.load_n_per_m, c.radius_m, um, c.eta0_pa_s, c.alpha_per_pa,
                                               c.reduced_modulus_pa);
        printf("# %-5s  %5.2f  %8.4f  %6.4f  %6.4f  %10.4f  %6.4f  %6.4f  %11.4f  %8.1f\n", name[q], r.moes_m,
               r.h_central_m * 1e6, hc * 1e6, r.h_central_m / hc, r.h_min_m * 1e6, hmin * 1e6, r.h_min_m / hmin,
               r.spike_p_pa * 1e-9, r.spike_x_m * 1e6);
        assert_true(fabs(r.h_min_m / hmin - 1.0) < 0.10);
        /* The central film meets the 10 % band at the pitch point only. At A
         * and E (M about 1) the formulas sit in their light-load corner,
         * where Moes' rigid-isoviscous asymptote 3/M exceeds Martin's exact
         * 2.4458/M by 23 % (the solver reproduces Martin to 0.2 %, see
         * rigid_isoviscous_light_load); there it is 12-15 % below P-H. */
        if (q == 1)
            assert_true(fabs(r.h_central_m / hc - 1.0) < 0.10);
        else
            assert_true(r.h_central_m / hc > 0.80 && r.h_central_m / hc < 0.92);
    }
    td_ehl_free(s);
}

static void rigid_isoviscous_light_load(void **state)
{
    (void)state;
    /* the light-load limit the gear's A and E points approach: rigid,
     * isoviscous, fully flooded (inlet at -40 c): Martin H_M = 2.4458/M */
    td_ehl_opts o;
    td_ehl_opts_default(&o);
    o.x_in = -40.0;
    o.nodes = 6721;
    td_error err;
    td_ehl *s = td_ehl_create(&o, &err);
    assert_non_null(s);
    const double ms[] = {1.04, 3.0};
    for (int q = 0; q < 2; q++) {
        td_ehl_case c = moes_case(ms[q], 0.0);
        c.rigid = true;
        c.viscosity = TD_VISCOSITY_CONSTANT;
        td_ehl_result r;
        assert_int_equal(td_ehl_solve(s, &c, TD_EHL_START_HERTZ, 0.0, &r, &err), TD_OK);
        double u = c.eta0_pa_s * c.u_p_m_s / (c.reduced_modulus_pa * c.radius_m);
        double hm = r.h_central_m / c.radius_m / sqrt(2.0 * u);
        printf("# rigid isoviscous M = %.2f: H_M %.4f, Martin %.4f, Moes asymptote 3/M %.4f\n", ms[q], hm,
               2.4458 / ms[q], 3.0 / ms[q]);
        assert_true(fabs(hm / (2.4458 / ms[q]) - 1.0) < 0.005);
    }
    td_ehl_free(s);
}

static void grid_convergence(void **state)
{
    (void)state;
    td_ehl_case c = table1_case(table1_point(1), NULL);
    double hc[2];
    const int nodes[2] = {481, 961};
    for (int q = 0; q < 2; q++) {
        td_ehl *s = solver(nodes[q]);
        td_ehl_result r;
        td_error err;
        assert_int_equal(td_ehl_solve(s, &c, TD_EHL_START_HERTZ, 0.0, &r, &err), TD_OK);
        hc[q] = r.h_central_m;
        td_ehl_free(s);
    }
    printf("# pitch point central film: 481 nodes %.5f um, 961 nodes %.5f um (%.3f %%)\n", hc[0] * 1e6,
           hc[1] * 1e6, 100.0 * (hc[0] / hc[1] - 1.0));
    assert_true(fabs(hc[0] / hc[1] - 1.0) < 0.01);
}

static void ree_eyring_tends_to_newtonian(void **state)
{
    (void)state;
    td_ehl *s = solver(961);
    td_ehl_case c = table1_case(table1_point(1), NULL);
    td_ehl_result r;
    td_error err;
    c.tau0_pa = HUGE_VAL;
    assert_int_equal(td_ehl_solve(s, &c, TD_EHL_START_HERTZ, 0.0, &r, &err), TD_OK);
    double hc = r.h_central_m, hmin = r.h_min_m, pmax = r.p_max_pa;
    c.tau0_pa = 1e13; /* the Ree-Eyring path, far above any shear stress here */
    assert_int_equal(td_ehl_solve(s, &c, TD_EHL_START_HERTZ, 0.0, &r, &err), TD_OK);
    printf("# tau0 = 1e13 Pa vs Newtonian: h_c %.2e, h_min %.2e, p_max %.2e relative\n", r.h_central_m / hc - 1.0,
           r.h_min_m / hmin - 1.0, r.p_max_pa / pmax - 1.0);
    assert_true(fabs(r.h_central_m / hc - 1.0) < 1e-6);
    assert_true(fabs(r.h_min_m / hmin - 1.0) < 1e-6);
    assert_true(fabs(r.p_max_pa / pmax - 1.0) < 1e-6);
    /* with the paper's tau0 = 10 MPa the film barely changes, the traction does */
    c.tau0_pa = 10e6;
    assert_int_equal(td_ehl_solve(s, &c, TD_EHL_START_HERTZ, 0.0, &r, &err), TD_OK);
    assert_true(fabs(r.h_central_m / hc - 1.0) < 0.02);
    td_ehl_free(s);
}

static void transient_steps(void **state)
{
    (void)state;
    td_ehl *s = solver(961);
    td_ehl_case c = table1_case(table1_point(1), NULL);
    td_ehl_result r;
    td_error err;
    assert_int_equal(td_ehl_solve(s, &c, TD_EHL_START_HERTZ, 0.0, &r, &err), TD_OK);
    double hc_steady = r.h_central_m;
    td_ehl_commit(s);
    /* constant conditions: the squeeze term vanishes, the steady film stays */
    const double dt = 5e-6;
    assert_int_equal(td_ehl_solve(s, &c, TD_EHL_START_WARM, dt, &r, &err), TD_OK);
    assert_true(fabs(r.h_central_m / hc_steady - 1.0) < 1e-7);
    /* a sudden 50 % load increase: the film is squeezed at once, then the
     * disturbance is carried through the contact at the entrainment speed
     * (dt = 5 us moves the oil 0.09 c) and the film settles to the new
     * steady value */
    td_ehl_case heavy = c;
    heavy.load_n_per_m *= 1.5;
    td_ehl *ref = solver(961);
    assert_int_equal(td_ehl_solve(ref, &heavy, TD_EHL_START_HERTZ, 0.0, &r, &err), TD_OK);
    double hc_new = r.h_central_m;
    td_ehl_free(ref);
    double dev[60];
    printf("# load step +50 %%: steady h_c %.4f -> %.4f um; transient:", hc_steady * 1e6, hc_new * 1e6);
    for (int k = 0; k < 60; k++) {
        if (td_ehl_solve(s, &heavy, TD_EHL_START_WARM, dt, &r, &err) != TD_OK)
            fail_msg("step %d: %s", k, err.msg);
        td_ehl_commit(s);
        dev[k] = fabs(r.h_central_m - hc_new);
        if (k == 0)
            assert_true(r.h_central_m < hc_steady); /* squeezed */
        if (k % 6 == 0)
            printf(" %.4f", r.h_central_m * 1e6);
    }
    printf("\n");
    for (int k = 41; k < 60; k++)
        assert_true(dev[k] <= dev[k - 1] * (1.0 + 1e-6)); /* decaying */
    assert_true(dev[59] < 0.01 * hc_new);
    td_ehl_free(s);
}

/* Compares the load derivative (one linear solve with the Newton
 * Jacobian) with central differences of full nonlinear solves at w +- dw
 * over the same domain, pointwise over the Hertz zone: the film, the
 * mid-film shear stress and speed, steady and for a transient step. */
static void compare_with_central_differences(td_ehl *s, const td_ehl_case *c, const td_ehl_state *before,
                                             double dt, const char *what)
{
    td_error err;
    td_ehl_result r;
    td_ehl_state_restore(s, before);
    if (td_ehl_solve(s, c, TD_EHL_START_WARM, dt, &r, &err) != TD_OK)
        fail_msg("%s: %s", what, err.msg);
    const int n = r.nodes;
    const double half = r.half_width_m;
    double *base = malloc((size_t)n * 6 * sizeof *base);
    assert_non_null(base);
    double *x = base, *dh = x + n, *dtau = x + 2 * n, *du = x + 3 * n, *hp = x + 4 * n, *hm = x + 5 * n;
    memcpy(x, r.x_m, (size_t)n * sizeof *x);
    td_ehl_sensitivity q;
    if (td_ehl_load_sensitivity(s, dt, &q, &err) != TD_OK)
        fail_msg("%s: %s", what, err.msg);
    assert_true(q.residual < 1e-6);
    memcpy(dh, q.dh_dw, (size_t)n * sizeof *dh);
    memcpy(dtau, q.dtau_mid_dw, (size_t)n * sizeof *dtau);
    memcpy(du, q.du_mid_dw, (size_t)n * sizeof *du);
    double *tp = malloc((size_t)n * 4 * sizeof *tp), *tm = tp + n, *up = tp + 2 * n, *um = tp + 3 * n;
    assert_non_null(tp);
    const double dw = 2e-4 * c->load_n_per_m;
    for (int side = 0; side < 2; side++) {
        td_ehl_case ci = *c;
        ci.length_scale_m = half;
        ci.load_n_per_m += side ? -dw : dw;
        td_ehl_state_restore(s, before);
        td_ehl_result ri;
        if (td_ehl_solve(s, &ci, TD_EHL_START_WARM, dt, &ri, &err) != TD_OK)
            fail_msg("%s, increment: %s", what, err.msg);
        for (int i = 0; i < n; i++) {
            assert_true(fabs(ri.x_m[i] - x[i]) <= 1e-12 * half); /* the same nodes */
            (side ? hm : hp)[i] = ri.h_m[i];
            (side ? tm : tp)[i] = 0.5 * (ri.tau_p_pa[i] + ri.tau_g_pa[i]);
            (side ? um : up)[i] = ri.u_mid_m_s[i];
        }
    }
    double scale[3] = {0, 0, 0}, worst[3] = {0, 0, 0}, mean_t = 0, mean_c = 0;
    int count = 0;
    for (int i = 0; i < n; i++) {
        if (fabs(x[i]) > half)
            continue;
        double cd[3] = {(hp[i] - hm[i]) / (2 * dw), (tp[i] - tm[i]) / (2 * dw), (up[i] - um[i]) / (2 * dw)};
        double tg[3] = {dh[i], dtau[i], du[i]};
        for (int k = 0; k < 3; k++) {
            scale[k] = fmax(scale[k], fabs(cd[k]));
            worst[k] = fmax(worst[k], fabs(tg[k] - cd[k]));
        }
        mean_t += dh[i];
        mean_c += cd[0];
        count++;
    }
    printf("# %s: derivative vs central difference over the Hertz zone, max deviation / max value: film %.2e, "
           "shear %.2e, speed %.2e; mean film change %.5g vs %.5g nm per kN/m\n",
           what, worst[0] / scale[0], worst[1] / scale[1], worst[2] / scale[2], mean_t / count * 1e12,
           mean_c / count * 1e12);
    for (int k = 0; k < 3; k++)
        assert_true(worst[k] < 1e-3 * scale[k]);
    assert_true(fabs(mean_t / mean_c - 1.0) < 1e-3);
    assert_true(mean_t < 0.0); /* more load, a thinner film */
    free(tp);
    free(base);
}

static void load_derivative_matches_central_differences(void **state)
{
    (void)state;
    td_ehl *s = solver(481);
    td_error err;
    td_ehl_result r;
    /* steady, in the single-tooth zone 0.4 mm before the pitch point (at
     * the pitch point itself, pure rolling, the mid-film stress is zero
     * whatever the load) and at A */
    const double single = table1_point(1) - 0.4e-3;
    for (int q = 0; q < 2; q++) {
        td_ehl_case c = table1_case(q == 0 ? single : table1_point(0), NULL);
        assert_int_equal(td_ehl_solve(s, &c, TD_EHL_START_HERTZ, 0.0, &r, &err), TD_OK);
        td_ehl_state *st = td_ehl_state_save(s);
        compare_with_central_differences(s, &c, st, 0.0, q == 0 ? "steady, single zone" : "steady, A");
        td_ehl_state_free(st);
    }
    /* a transient step of 9 us (the film table's spacing) at 5 % more load
     * than the steady film it starts from */
    td_ehl_case c = table1_case(single, NULL);
    assert_int_equal(td_ehl_solve(s, &c, TD_EHL_START_HERTZ, 0.0, &r, &err), TD_OK);
    td_ehl_commit(s);
    td_ehl_state *st = td_ehl_state_save(s);
    c.load_n_per_m *= 1.05;
    compare_with_central_differences(s, &c, st, 9e-6, "transient step");
    /* a solution saved and restored into another solver (what the film
     * table's second thread does) gives the same derivative */
    td_ehl_state_restore(s, st);
    assert_int_equal(td_ehl_solve(s, &c, TD_EHL_START_WARM, 9e-6, &r, &err), TD_OK);
    td_ehl_state *solved = td_ehl_state_save(s);
    td_ehl_sensitivity q1, q2;
    assert_int_equal(td_ehl_load_sensitivity(s, 9e-6, &q1, &err), TD_OK);
    double dh_mid = q1.dh_dw[q1.nodes / 2 + 60], du_mid = q1.du_mid_dw[q1.nodes / 2 + 60];
    td_ehl *other = solver(481);
    td_ehl_state_restore(other, solved);
    assert_int_equal(td_ehl_load_sensitivity(other, 9e-6, &q2, &err), TD_OK);
    assert_true(fabs(q2.dh_dw[q2.nodes / 2 + 60] / dh_mid - 1.0) < 1e-6);
    assert_true(fabs(q2.du_mid_dw[q2.nodes / 2 + 60] / du_mid - 1.0) < 1e-6);
    td_ehl_free(other);
    td_ehl_state_free(solved);
    td_ehl_state_free(st);
    td_ehl_free(s);
}

/* ---- the stretched (flooded) grid ---- */

/* Table 1's lightest contact along the path (its Moes M sets the flooded
 * domain: that of the film table) */
static double table1_lightest_moes(void)
{
    td_params p;
    td_gear g;
    td_path path;
    table1_pair(&p, &g, &path);
    double m = td_film_lightest_moes(&g, &path, &p);
    td_path_free(&path);
    return m;
}

/* The flooded grid of the film table at the spacing of `nodes` over the paper's domain. */
static td_ehl_opts flooded_opts(int nodes)
{
    td_ehl_opts o;
    td_ehl_opts_default(&o);
    o.nodes = nodes;
    td_ehl_opts_flooded(&o, table1_lightest_moes());
    return o;
}

static td_ehl *create_or_fail(const td_ehl_opts *o)
{
    td_error err;
    td_ehl *s = td_ehl_create(o, &err);
    if (!s)
        fail_msg("%s", err.msg);
    return s;
}

static td_ehl_result solve_or_fail(td_ehl *s, const td_ehl_case *c, const char *what)
{
    td_ehl_result r;
    td_error err;
    if (td_ehl_solve(s, c, TD_EHL_START_HERTZ, 0.0, &r, &err) != TD_OK)
        fail_msg("%s: %s", what, err.msg);
    return r;
}

/* The last pressurised node: the rupture (Reynolds) point. */
static double rupture_x(const td_ehl_result *r)
{
    int k = r->nodes - 2;
    while (k > 0 && r->P[k] <= 0.0)
        k--;
    return r->X[k];
}

/* The fewest even cells that reach x_far from the flooded lattice growing
 * by at most `growth` (what td_ehl_opts_flooded does for its x_far). */
static int cells_to(const td_ehl_opts *lattice, double x_far, double growth)
{
    const double h = (lattice->x_out - lattice->x_in) / (lattice->nodes - 1), length = lattice->x_in - x_far;
    for (int m = 2;; m += 2) {
        double sum = 0.0, w = 1.0;
        for (int q = 0; q < m; q++) {
            w *= growth;
            sum += w;
        }
        if (sum * h >= length)
            return m;
    }
}

static void flooded_inlet_length(void **state)
{
    (void)state;
    /* How long an inlet floods Table 1's contacts: h_c for inlets from the
     * paper's -4.5 to -160 half-widths (stretched grids, so that -160 costs
     * 80 cells), and the rule's (-40/min(1, M_lightest)) within 0.1 % of
     * -160. The criterion is 0.5 %. */
    const double inlets[] = {-10, -15, -20, -30, -60, -160};
    const int ninlets = sizeof inlets / sizeof inlets[0];
    const td_ehl_opts rule = flooded_opts(961);
    td_ehl *paper = solver(961), *flooded = create_or_fail(&rule), *other[6];
    for (int k = 0; k < ninlets; k++) {
        td_ehl_opts o = rule;
        o.x_far = inlets[k];
        o.far_cells = cells_to(&rule, inlets[k], 1.10);
        other[k] = create_or_fail(&o);
    }
    printf("# h_c [um] against the inlet (half-widths); the rule's inlet %.2f, %d cells\n", rule.x_far, rule.far_cells);
    printf("# point  M      -4.5 (paper)");
    for (int k = 0; k < ninlets; k++)
        printf("  %7.0f", inlets[k]);
    printf("  rule     rule vs -160\n");
    const char *name[3] = {"A", "P", "E"};
    for (int q = 0; q < 3; q++) {
        td_ehl_case c = table1_case(table1_point(q), NULL);
        td_ehl_result rp = solve_or_fail(paper, &c, "paper"), rf = solve_or_fail(flooded, &c, "rule");
        double hc[6];
        for (int k = 0; k < ninlets; k++)
            hc[k] = solve_or_fail(other[k], &c, "inlet").h_central_m;
        printf("# %-5s  %5.3f  %.5f (%+.2f %%)", name[q], rp.moes_m, rp.h_central_m * 1e6,
               100.0 * (rp.h_central_m / hc[ninlets - 1] - 1.0));
        for (int k = 0; k < ninlets; k++)
            printf("  %.5f", hc[k] * 1e6);
        printf("  %.5f  %+.3f %%\n", rf.h_central_m * 1e6, 100.0 * (rf.h_central_m / hc[ninlets - 1] - 1.0));
        assert_true(fabs(rf.h_central_m / hc[ninlets - 1] - 1.0) < 1e-3);
        assert_true(rp.h_central_m / hc[ninlets - 1] < 0.96); /* the paper's domain starves them */
    }
    for (int k = 0; k < ninlets; k++)
        td_ehl_free(other[k]);
    td_ehl_free(paper);
    td_ehl_free(flooded);
}

static void flooded_grid_matches_uniform_long_inlet(void **state)
{
    (void)state;
    /* The stretched grid against a uniform grid of the same spacing over
     * the same domain (-44.8 to 2 half-widths: 7486 nodes instead of 869):
     * the film and the peak pressure within 0.05 % at A, P, E. */
    const td_ehl_opts f = flooded_opts(961);
    td_ehl_opts u;
    td_ehl_opts_default(&u);
    const double h = (f.x_out - f.x_in) / (f.nodes - 1);
    u.x_in = f.x_far;
    u.x_out = f.x_out;
    u.nodes = (int)lround((u.x_out - u.x_in) / h) + 1;
    td_ehl *paper = solver(961), *flooded = create_or_fail(&f), *uniform = create_or_fail(&u);
    printf("# flooded grid: uniform over [%g, %g] (%d nodes) and %d stretched cells to %.2f, against %d uniform nodes\n",
           f.x_in, f.x_out, f.nodes, f.far_cells, f.x_far, u.nodes);
    printf("# point  domain     h_c [um]   h_min [um]  p_max [GPa]  rupture [c]\n");
    const char *name[3] = {"A", "P", "E"};
    for (int q = 0; q < 3; q++) {
        td_ehl_case c = table1_case(table1_point(q), NULL);
        td_ehl_result r[3] = {solve_or_fail(paper, &c, "paper"), solve_or_fail(flooded, &c, "flooded"),
                              solve_or_fail(uniform, &c, "uniform")};
        const char *dom[3] = {"paper", "flooded", "uniform"};
        for (int k = 0; k < 3; k++)
            printf("# %-5s  %-8s  %9.5f  %10.5f  %11.5f  %11.4f\n", name[q], dom[k], r[k].h_central_m * 1e6,
                   r[k].h_min_m * 1e6, r[k].p_max_pa * 1e-9, rupture_x(&r[k]));
        printf("# %-5s  flooded vs uniform: %+.4f %%, %+.4f %%, %+.4f %%\n", name[q],
               100.0 * (r[1].h_central_m / r[2].h_central_m - 1.0), 100.0 * (r[1].h_min_m / r[2].h_min_m - 1.0),
               100.0 * (r[1].p_max_pa / r[2].p_max_pa - 1.0));
        assert_int_equal(r[1].uniform_from, f.far_cells);
        assert_true(fabs(r[1].h_central_m / r[2].h_central_m - 1.0) < 5e-4);
        assert_true(fabs(r[1].h_min_m / r[2].h_min_m - 1.0) < 5e-4);
        assert_true(fabs(r[1].p_max_pa / r[2].p_max_pa - 1.0) < 5e-4);
        /* the outlet at 2 keeps the rupture inside the domain, not at its last node */
        assert_true(rupture_x(&r[1]) < f.x_out - 0.2);
        /* the film carries the load: the trapezoid rule over the nodes
         * (piecewise-constant cells are that rule) */
        double integral = 0.0;
        for (int i = 0; i < r[1].nodes - 1; i++)
            integral += 0.5 * (r[1].p_pa[i] + r[1].p_pa[i + 1]) * (r[1].x_m[i + 1] - r[1].x_m[i]);
        assert_true(fabs(integral / c.load_n_per_m - 1.0) < 1e-6);
    }
    td_ehl_free(paper);
    td_ehl_free(flooded);
    td_ehl_free(uniform);
}

/* int_a^b ln|x - t| dt, the plain antiderivative */
static double cell_log_integral(double x, double a, double b)
{
    double u = x - a, v = x - b;
    double fu = u == 0.0 ? 0.0 : u * (log(fabs(u)) - 1.0), fv = v == 0.0 ? 0.0 : v * (log(fabs(v)) - 1.0);
    return fu - fv;
}

static void stretched_deformation_is_the_exact_kernel(void **state)
{
    (void)state;
    /* The film of a flooded solution (the lattice by FFT, the stretched
     * cells by direct sums) against the film recomputed by brute force:
     * H_i = H0 + X_i^2/2 - (1/pi) sum_j P_j int over cell j of ln|X_i - t| dt,
     * the cells from midpoint to midpoint between the nodes. */
    const td_ehl_opts f = flooded_opts(961);
    td_ehl *s = create_or_fail(&f);
    td_ehl_case c = table1_case(table1_point(2), NULL);
    td_ehl_result r = solve_or_fail(s, &c, "E");
    const int n = r.nodes;
    double worst = 0.0, scale = 0.0;
    for (int i = 0; i < n; i++) {
        double d = 0.0;
        for (int j = 1; j < n - 1; j++)
            if (r.P[j] != 0.0)
                d += r.P[j] * cell_log_integral(r.X[i], 0.5 * (r.X[j - 1] + r.X[j]), 0.5 * (r.X[j] + r.X[j + 1]));
        double H = r.H0 + 0.5 * r.X[i] * r.X[i] - d / M_PI;
        worst = fmax(worst, fabs(H - r.H[i]));
        scale = fmax(scale, fabs(d / M_PI));
    }
    printf("# stretched grid at E: film vs the brute-force exact kernel, max difference %.2e of the deformation %.3g\n",
           worst / scale, scale);
    assert_true(worst < 1e-11 * scale);
    td_ehl_free(s);
}

static void stretched_grid_transient_and_load_derivative(void **state)
{
    (void)state;
    /* on the flooded grid at 241 nodes' spacing: the load derivative
     * against central differences (steady at A and in the single zone, a
     * transient step), and a transient step at constant conditions keeps
     * the steady film */
    const td_ehl_opts f = flooded_opts(241);
    td_ehl *s = create_or_fail(&f);
    td_error err;
    td_ehl_result r;
    const double single = table1_point(1) - 0.4e-3;
    for (int q = 0; q < 2; q++) {
        td_ehl_case c = table1_case(q == 0 ? single : table1_point(0), NULL);
        r = solve_or_fail(s, &c, "steady");
        td_ehl_state *st = td_ehl_state_save(s);
        compare_with_central_differences(s, &c, st, 0.0, q == 0 ? "stretched grid, steady, single zone"
                                                                : "stretched grid, steady, A");
        td_ehl_state_free(st);
    }
    td_ehl_case c = table1_case(table1_point(2), NULL);
    r = solve_or_fail(s, &c, "E");
    const double hc = r.h_central_m;
    td_ehl_commit(s);
    td_ehl_state *st = td_ehl_state_save(s);
    assert_int_equal(td_ehl_solve(s, &c, TD_EHL_START_WARM, 9e-6, &r, &err), TD_OK);
    printf("# stretched grid, transient step at constant conditions: h_c changes by %.2e\n", r.h_central_m / hc - 1.0);
    assert_true(fabs(r.h_central_m / hc - 1.0) < 1e-7);
    c.load_n_per_m *= 1.05;
    compare_with_central_differences(s, &c, st, 9e-6, "stretched grid, transient step");
    td_ehl_state_free(st);
    td_ehl_free(s);
}

static void flooded_rule(void **state)
{
    (void)state;
    /* Table 1 (lightest M 0.89 at E): the paper's spacing over [-3, 2], an
     * inlet to -40/M; a lighter contact moves the outlet (its rupture point
     * moves out) and the inlet further */
    td_ehl_opts o = flooded_opts(961);
    const double h = (o.x_out - o.x_in) / (o.nodes - 1);
    assert_true(fabs(h - 6.0 / 960.0) < 1e-15);
    assert_true(o.x_in == -3.0 && fabs(o.x_out - 2.0) < 1e-12 && o.nodes == 801);
    assert_true(fabs(o.x_far + 40.0 / table1_lightest_moes()) < 1e-12);
    assert_true(o.far_cells % 2 == 0 && o.far_cells >= 16 && td_ehl_opts_nodes(&o) == o.nodes + o.far_cells);
    td_ehl_opts light;
    td_ehl_opts_default(&light);
    td_ehl_opts_flooded(&light, 0.25);
    assert_true(light.x_out >= 1.2 + 0.7 / 0.25 && (light.nodes - 1) % 16 == 0 && light.x_far == -160.0);
    td_ehl_opts heavy;
    td_ehl_opts_default(&heavy);
    td_ehl_opts_flooded(&heavy, 20.0);
    assert_true(fabs(heavy.x_out - 2.0) < 1e-12 && heavy.x_far == -40.0);
    printf("# flooded rule: M 0.89: %d + %d nodes to %.2f; M 0.25: [%g, %.3g] %d + %d nodes to %g; M 20: %d + %d\n",
           o.nodes, o.far_cells, o.x_far, light.x_in, light.x_out, light.nodes, light.far_cells, light.x_far,
           heavy.nodes, heavy.far_cells);
    /* refused: a far inlet the cells cannot reach growing */
    td_ehl_opts bad = o;
    bad.x_far = o.x_in - 0.5 * bad.far_cells * h;
    td_error err;
    assert_null(td_ehl_create(&bad, &err));
    assert_non_null(strstr(err.msg, "stretched inlet"));
}

static void bad_input(void **state)
{
    (void)state;
    td_ehl_opts o;
    td_error err;
    td_ehl_opts_default(&o);
    o.nodes = 20;
    assert_null(td_ehl_create(&o, &err));
    assert_non_null(strstr(err.msg, "20 nodes"));
    o.nodes = 1000000;
    assert_null(td_ehl_create(&o, &err));
    td_ehl_opts_default(&o);
    o.x_in = -0.8;
    assert_null(td_ehl_create(&o, &err));
    assert_non_null(strstr(err.msg, "Hertz zone"));

    td_ehl *s = solver(241);
    td_ehl_case good = table1_case(table1_point(1), NULL), c;
    td_ehl_result r;
    const size_t fields[] = {offsetof(td_ehl_case, load_n_per_m), offsetof(td_ehl_case, radius_m),
                             offsetof(td_ehl_case, eta0_pa_s), offsetof(td_ehl_case, reduced_modulus_pa)};
    for (size_t k = 0; k < sizeof fields / sizeof fields[0]; k++) {
        for (int sign = 0; sign < 2; sign++) {
            c = good;
            *(double *)((char *)&c + fields[k]) = sign ? -1.0 : 0.0;
            assert_int_equal(td_ehl_solve(s, &c, TD_EHL_START_HERTZ, 0.0, &r, &err), TD_ERR_INVALID);
        }
    }
    c = good;
    c.u_p_m_s = c.u_g_m_s = 0.0;
    assert_int_equal(td_ehl_solve(s, &c, TD_EHL_START_HERTZ, 0.0, &r, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "entrainment"));
    c = good;
    c.load_n_per_m = NAN;
    assert_int_equal(td_ehl_solve(s, &c, TD_EHL_START_HERTZ, 0.0, &r, &err), TD_ERR_INVALID);
    /* a transient step without a previous state */
    assert_int_equal(td_ehl_solve(s, &good, TD_EHL_START_HERTZ, 1e-6, &r, &err), TD_ERR_INVALID);
    td_ehl_free(s);
}

/* ---- issue 13: numbers ---- */

/* Every input positive and finite, and yet eta0 = 1e-320 Pa s makes the
 * dimensionless speed U underflow and M = W / sqrt(2U) infinite: refused
 * before the solve, naming keys, no inf in the message (before: "EHL solver
 * diverged ... M = inf, L = 0"). A NaN load says so in words (before: "the
 * load is -nan"). */
static void cases_whose_numbers_cannot_be_formed_are_refused(void **state)
{
    (void)state;
    td_ehl_case c = moes_case(10.0, 10.0);
    td_error err;
    assert_int_equal(td_ehl_check_case(&c, &err), TD_OK);
    c.eta0_pa_s = 1e-320;
    assert_int_equal(td_ehl_check_case(&c, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "lubricant.eta0_pa_s"));
    assert_null(strstr(err.msg, "inf"));
    c = moes_case(10.0, 10.0);
    c.load_n_per_m = NAN;
    assert_int_equal(td_ehl_check_case(&c, &err), TD_ERR_INVALID);
    assert_null(strstr(err.msg, "nan"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(cases_whose_numbers_cannot_be_formed_are_refused),
        cmocka_unit_test(formulas_sample_values),
        cmocka_unit_test(table1_points_converge_with_load_balance),
        cmocka_unit_test(hertz_pressure_deforms_flat),
        cmocka_unit_test(rigid_isoviscous_martin),
        cmocka_unit_test(moes_grid),
        cmocka_unit_test(pan_hamrock_at_table1_points),
        cmocka_unit_test(rigid_isoviscous_light_load),
        cmocka_unit_test(grid_convergence),
        cmocka_unit_test(ree_eyring_tends_to_newtonian),
        cmocka_unit_test(transient_steps),
        cmocka_unit_test(load_derivative_matches_central_differences),
        cmocka_unit_test(flooded_rule),
        cmocka_unit_test(flooded_inlet_length),
        cmocka_unit_test(flooded_grid_matches_uniform_long_inlet),
        cmocka_unit_test(stretched_deformation_is_the_exact_kernel),
        cmocka_unit_test(stretched_grid_transient_and_load_derivative),
        cmocka_unit_test(bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
