/* Gear geometry and kinematics against the hand values of MODEL-NOTES.md
 * (Table 1: 61/101 teeth, m = 2.5 mm, 20 deg) and textbook identities. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "td_gear.h"

#define MM 1e-3
#define UM 1e-6

static td_gear table1(void)
{
    td_params p;
    td_params_default(&p);
    td_gear g;
    td_error err;
    if (td_gear_init(&g, &p, &err) != TD_OK)
        fail_msg("%s", err.msg);
    return g;
}

static void assert_near(double got, double want, double tol, const char *what)
{
    if (!(fabs(got - want) <= tol))
        fail_msg("%s: got %.9g, want %.9g (tolerance %.3g)", what, got, want, tol);
}

static void radii_and_distances(void **state)
{
    (void)state;
    td_gear g = table1();
    /* r = z m / 2, r_b = r cos 20 deg, r_a = r + m, r_f = r - 1.25 m */
    assert_near(g.r_pitch_m[0], 76.25 * MM, 1e-12, "pinion pitch radius");
    assert_near(g.r_pitch_m[1], 126.25 * MM, 1e-12, "gear pitch radius");
    assert_near(g.r_base_m[0], 71.652 * MM, 1 * UM, "pinion base radius");
    assert_near(g.r_base_m[1], 118.636 * MM, 1 * UM, "gear base radius");
    assert_near(g.r_tip_m[0], 78.75 * MM, 1e-12, "pinion tip radius");
    assert_near(g.r_root_m[0], 73.125 * MM, 1e-12, "pinion root radius");
    assert_near(g.center_distance_m, 202.5 * MM, 1e-12, "centre distance");
    assert_near(g.n1n2_m, 69.259 * MM, 1 * UM, "N1N2");
    assert_near(g.base_pitch_m, 7.380 * MM, 1 * UM, "base pitch");
    assert_near(g.working_angle_rad, 20.0 * M_PI / 180.0, 1e-12, "working angle, unshifted");
    /* the root circle lies outside the base circle for both gears */
    assert_true(g.r_root_m[0] > g.r_base_m[0]);
    assert_true(g.r_root_m[1] > g.r_base_m[1]);
    assert_true(g.r_form_m[0] > g.r_root_m[0] && g.r_form_m[0] < g.r_tip_m[0]);
}

static void path_of_contact(void **state)
{
    (void)state;
    td_gear g = table1();
    assert_near(g.s_a_m, 19.239 * MM, 1 * UM, "A");
    assert_near(g.s_d_m, 25.294 * MM, 1 * UM, "D");
    assert_near(g.s_p_m, 26.079 * MM, 1 * UM, "P");
    assert_near(g.s_b_m, 26.619 * MM, 1 * UM, "B");
    assert_near(g.s_e_m, 32.674 * MM, 1 * UM, "E");
    assert_near(g.contact_ratio, 1.8204, 5e-5, "contact ratio");
    assert_near(g.s_e_m - g.s_a_m, 13.435 * MM, 1 * UM, "AE");
    /* single-tooth zone of 1.325 mm, containing the pitch point */
    assert_near(g.s_b_m - g.s_d_m, 1.325 * MM, 1 * UM, "DB");
    assert_true(g.s_d_m < g.s_p_m && g.s_p_m < g.s_b_m);
    assert_near(g.mesh_frequency_hz, 61.0 * 1000.0 / 60.0, 1e-9, "mesh frequency");
}

static void kinematics(void **state)
{
    (void)state;
    td_gear g = table1();
    td_kinematics a, p, e;
    td_gear_kinematics(&g, g.s_a_m, &a);
    td_gear_kinematics(&g, g.s_p_m, &p);
    td_gear_kinematics(&g, g.s_e_m, &e);
    assert_near(a.radius_m, 13.90 * MM, 0.01 * MM, "R at A");
    assert_near(p.radius_m, 16.26 * MM, 0.01 * MM, "R at P");
    assert_near(e.radius_m, 17.26 * MM, 0.01 * MM, "R at E");
    /* at the pitch point both surfaces move at omega_p r_b,p tan(phi) */
    assert_near(p.u_entrain_m_s, 2.731, 0.001, "u_e at P");
    assert_near(p.u_slide_m_s, 0.0, 1e-12, "no sliding at P");
    assert_true(a.u_slide_m_s < 0.0 && e.u_slide_m_s > 0.0); /* sliding reverses at P */
    assert_near(a.slide_roll, 2.0 * (a.u_m_s[0] - a.u_m_s[1]) / (a.u_m_s[0] + a.u_m_s[1]), 1e-12, "SRR");
    /* mu = tan^2(phi) at the pitch point, 0.113 .. 0.152 from A to E */
    assert_near(p.mu, pow(tan(20.0 * M_PI / 180.0), 2), 1e-12, "mu at P");
    assert_near(a.mu, 0.113, 0.001, "mu at A");
    assert_near(e.mu, 0.152, 0.001, "mu at E");
    /* acting arms: distances to N1 and N2 */
    assert_near(a.arm_m[0] + a.arm_m[1], g.n1n2_m, 1e-15, "arms add to N1N2");
    /* the contact point is on both involutes: r^2 = r_b^2 + rho^2 */
    assert_near(e.r_contact_m[0], g.r_tip_m[0], 1e-12, "E is the pinion tip");
    assert_near(a.r_contact_m[1], g.r_tip_m[1], 1e-12, "A is the gear tip");
}

static void inertia_and_mass(void **state)
{
    (void)state;
    td_gear g = table1();
    assert_near(g.inertia_kg_m2[0], 1.2505e-2, 1e-6, "I_p");
    assert_near(g.inertia_kg_m2[1], 9.398e-2, 1e-5, "I_g");
    assert_near(g.equivalent_mass_kg, 1.785, 0.001, "m_e");
    assert_near(g.mesh_force_n, 3489.0, 1.0, "F_m = T_p / r_b,p");
}

static void pairs_in_contact(void **state)
{
    (void)state;
    td_gear g = table1();
    double s[TD_MAX_PAIRS];
    int n = td_gear_pairs_at_phase(&g, 0.1, s);
    assert_int_equal(n, 2);
    assert_near(s[0], g.s_a_m + 0.1 * g.base_pitch_m, 1e-15, "newest pair");
    assert_near(s[1] - s[0], g.base_pitch_m, 1e-15, "pairs one base pitch apart");
    assert_int_equal(td_gear_pairs_at_phase(&g, 0.9, s), 1); /* single zone: 0.8204 .. 1 */
    assert_true(s[0] > g.s_d_m && s[0] < g.s_b_m);
    assert_int_equal(td_gear_pairs_at_phase(&g, 3.1, s), 2); /* periodic in the phase */
    /* fraction of the cycle in double contact = contact ratio - 1 */
    int doubles = 0;
    for (int i = 0; i < 100000; i++)
        doubles += td_gear_pairs_at_phase(&g, (i + 0.5) / 100000.0, s) == 2;
    assert_near(doubles / 100000.0, g.contact_ratio - 1.0, 2e-5, "double-contact fraction");
    double br[8];
    assert_int_equal(td_gear_path_breaks(&g, br, 8), 2);
    assert_near(br[0], g.s_d_m, 1e-15, "break D");
    assert_near(br[1], g.s_b_m, 1e-15, "break B");
}

static void tooth_thickness(void **state)
{
    (void)state;
    td_gear g = table1();
    /* at the reference circle the arc thickness is half the pitch */
    assert_near(td_gear_tooth_thickness(&g, 0, g.r_pitch_m[0]), M_PI * 2.5e-3 / 2.0, 1e-15, "s at r");
    /* and a shift x adds 2 x m tan(alpha) */
    td_params p;
    td_params_default(&p);
    p.profile_shift_pinion = 0.3;
    p.profile_shift_gear = -0.3;
    td_error err;
    assert_int_equal(td_gear_init(&g, &p, &err), TD_OK);
    assert_near(td_gear_tooth_thickness(&g, 0, g.r_pitch_m[0]),
                M_PI * 2.5e-3 / 2.0 + 2 * 0.3 * 2.5e-3 * tan(20.0 * M_PI / 180.0), 1e-15, "shifted s");
    /* x1 + x2 = 0 keeps the standard centre distance */
    assert_near(g.center_distance_m, 202.5e-3, 1e-12, "V-0 centre distance");
    p.profile_shift_gear = 0.3;
    assert_int_equal(td_gear_init(&g, &p, &err), TD_OK);
    /* inv(alpha_w) = inv(alpha) + 2 tan(alpha)(x1 + x2)/(z1 + z2) */
    double inv_w = td_involute(20.0 * M_PI / 180.0) + 2.0 * tan(20.0 * M_PI / 180.0) * 0.6 / 162.0;
    assert_near(td_involute(g.working_angle_rad), inv_w, 1e-15, "working angle");
    assert_true(g.center_distance_m > 202.5e-3);
}

static void root_fillet(void **state)
{
    (void)state;
    td_gear g = table1();
    for (int i = 0; i < 2; i++) {
        double r, a, r_prev = 0.0;
        /* from the root circle at theta_f ... */
        td_gear_fillet_point(&g, i, 0.0, &r, &a);
        assert_near(r, g.r_root_m[i], 1e-12, "fillet starts on the root circle");
        assert_near(a, g.root_half_angle_rad[i], 1e-12, "at the root half angle");
        /* ... to the form circle, where it meets the involute: the rack
         * generation and the closed form of r_form agree */
        td_gear_fillet_point(&g, i, 1.0, &r, &a);
        assert_near(r, g.r_form_m[i], 1e-9, "fillet ends on the form circle");
        assert_near(a, td_gear_tooth_thickness(&g, i, r) / (2.0 * r), 1e-9, "and joins the involute");
        for (int q = 0; q <= 50; q++) { /* radius grows monotonically along the fillet */
            td_gear_fillet_point(&g, i, q / 50.0, &r, &a);
            assert_true(r >= r_prev);
            r_prev = r;
        }
    }
}

/* ---- issue 13: numbers ---- */

/* A dedendum of 2.5 at 20 deg: h_fP tan(alpha) = 0.91 > pi/4, the rack's
 * tooth is pointed before its tip and no root radius fits (rho_max < 0).
 * The advice names the key that did it and a bound the user can set:
 * pi / (4 tan 20 deg) = 2.158 (before: "root_radius_coefficient at most
 * -0.1778", a negative bound for a key left at its default). */
static void advice_the_user_can_follow(void **state)
{
    (void)state;
    td_params p;
    td_params_default(&p);
    p.dedendum_coefficient = 2.5;
    td_gear g;
    td_error err;
    assert_int_equal(td_gear_init(&g, &p, &err), TD_ERR_GEOMETRY);
    assert_string_equal(err.key, "gear.dedendum_coefficient");
    assert_non_null(strstr(err.msg, "below 2.158"));
    assert_null(strstr(err.msg, "-0."));
    /* a root radius that is too large for a possible rack keeps its own message */
    td_params_default(&p);
    p.root_radius_coefficient = 0.9;
    assert_int_equal(td_gear_init(&g, &p, &err), TD_ERR_GEOMETRY);
    assert_string_equal(err.key, "gear.root_radius_coefficient");
    /* a module of 1 um puts the root circle at 61 / 2 - 1.25 um = 29.25 um, inside the default 25 mm bore: the
     * bore key the user never set gets a bound, and the module is named as the other way out */
    td_params_default(&p);
    p.module_mm = 0.001;
    assert_int_equal(td_gear_init(&g, &p, &err), TD_ERR_GEOMETRY);
    assert_non_null(strstr(err.msg, "gear.bore_radius_pinion_mm below 0.02925 mm"));
    assert_non_null(strstr(err.msg, "gear.module_mm"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(radii_and_distances), cmocka_unit_test(path_of_contact),
        cmocka_unit_test(kinematics),          cmocka_unit_test(inertia_and_mass),
        cmocka_unit_test(pairs_in_contact),    cmocka_unit_test(tooth_thickness),
        cmocka_unit_test(root_fillet),
        cmocka_unit_test(advice_the_user_can_follow),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
