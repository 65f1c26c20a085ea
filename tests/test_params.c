/* The parameter key table: defaults are Table 1, every default is valid,
 * values round-trip through text, number parsing is strict. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "td_params.h"

static void defaults_are_table1(void **state)
{
    (void)state;
    td_params p;
    td_params_default(&p);
    /* Table 1 of the paper, value by value */
    assert_int_equal(p.teeth_pinion, 61);
    assert_int_equal(p.teeth_gear, 101);
    assert_true(p.module_mm == 2.5);
    assert_true(p.pressure_angle_deg == 20.0);
    assert_true(p.addendum_coefficient == 1.0);
    assert_true(p.face_width_mm == 30.0);
    assert_true(p.backlash_um == 20.0);
    assert_true(p.ste_amplitude_um == 30.0);
    assert_true(p.torque_pinion_nm == 250.0);
    assert_true(p.speed_pinion_rpm == 1000.0);
    assert_true(p.reduced_modulus_gpa == 228.0);
    assert_true(p.temperature_k == 313.0);
    assert_true(p.oil_density_kg_m3 == 870.0);
    assert_true(p.gear_density_kg_m3 == 7850.0);
    assert_true(p.eta0_pa_s == 0.075);
    assert_true(p.alpha_per_pa == 2.19e-8);
    assert_true(p.tau0_mpa == 10.0);
    assert_true(p.mesh_damping_ratio == 0.07); /* section 2.2 */
    assert_false(p.film_stiffness || p.normal_damping || p.tangential_damping);
}

static void every_default_is_valid_and_round_trips(void **state)
{
    (void)state;
    td_params p;
    td_params_default(&p);
    size_t n;
    const td_param_key *keys = td_param_keys(&n);
    assert_true(n > 30);
    for (size_t i = 0; i < n; i++) {
        td_error err;
        double v = td_param_get(&p, &keys[i]);
        if (td_param_check(&keys[i], v, &err) != TD_OK)
            fail_msg("default of [%s] %s is invalid: %s", keys[i].section, keys[i].key, err.msg);
        char text[64];
        td_param_format(&p, &keys[i], text, sizeof text);
        double back;
        if (td_param_parse(&keys[i], text, &back, &err) != TD_OK)
            fail_msg("[%s] %s = %s does not parse: %s", keys[i].section, keys[i].key, text, err.msg);
        assert_true(back == v);
        assert_non_null(td_param_find(keys[i].section, keys[i].key));
        assert_true(strlen(keys[i].help) > 10);
    }
}

static td_status parse(const char *section, const char *key, const char *text, double *v, td_error *err)
{
    const td_param_key *k = td_param_find(section, key);
    assert_non_null(k);
    return td_param_parse(k, text, v, err);
}

static void strict_numbers(void **state)
{
    (void)state;
    double v;
    td_error err;
    assert_int_equal(parse("gear", "module_mm", "2.5", &v, &err), TD_OK);
    assert_true(v == 2.5);
    assert_int_equal(parse("gear", "module_mm", "25e-1", &v, &err), TD_OK);
    assert_true(v == 2.5);
    assert_int_equal(parse("gear", "module_mm", ".5", &v, &err), TD_OK);
    assert_int_equal(parse("gear", "module_mm", "3.", &v, &err), TD_OK);

    const char *bad[] = {"2.5mm", "abc", "nan", "NaN", "inf", "-inf", "0x10", "1,5", "", "1e", "+",
                         "--1", "1 2", "2.5.1"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        if (parse("gear", "module_mm", bad[i], &v, &err) == TD_OK)
            fail_msg("'%s' was accepted as a number", bad[i]);
        assert_true(strlen(err.msg) > 10);
    }
    assert_int_equal(parse("gear", "module_mm", "1,5", &v, &err), TD_ERR_PARSE);
    assert_non_null(strstr(err.msg, "decimal point"));
    assert_int_equal(parse("gear", "module_mm", "0x10", &v, &err), TD_ERR_PARSE);
    assert_non_null(strstr(err.msg, "hexadecimal"));
    /* the hint only where it is true: an x elsewhere is not hexadecimal */
    const char *not_hex[] = {"2.5x", "1x", "max", "2.5;x"};
    for (size_t i = 0; i < sizeof not_hex / sizeof not_hex[0]; i++) {
        assert_int_equal(parse("gear", "module_mm", not_hex[i], &v, &err), TD_ERR_PARSE);
        if (strstr(err.msg, "hexadecimal"))
            fail_msg("'%s' called hexadecimal: %s", not_hex[i], err.msg);
    }
    /* a number cut short says so */
    assert_int_equal(parse("gear", "module_mm", "1e", &v, &err), TD_ERR_PARSE);
    assert_non_null(strstr(err.msg, "'1e' is an incomplete number"));
    assert_int_equal(parse("gear", "module_mm", "-", &v, &err), TD_ERR_PARSE);
    assert_non_null(strstr(err.msg, "'-' is an incomplete number"));
    assert_int_equal(parse("gear", "module_mm", "1e999", &v, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "too large"));
}

static void ranges_and_types(void **state)
{
    (void)state;
    double v;
    td_error err;
    /* zero and negative sizes, loads, speeds, viscosity */
    const char *positive[][2] = {{"gear", "module_mm"}, {"operating", "speed_pinion_rpm"},
                                 {"lubricant", "eta0_pa_s"}, {"operating", "backlash_um"}};
    for (size_t i = 0; i < sizeof positive / sizeof positive[0]; i++) {
        assert_int_equal(parse(positive[i][0], positive[i][1], "0", &v, &err), TD_ERR_INVALID);
        assert_non_null(strstr(err.msg, "in (0, "));
        assert_int_equal(parse(positive[i][0], positive[i][1], "-1", &v, &err), TD_ERR_INVALID);
    }
    /* teeth: integers, at least 5 */
    assert_int_equal(parse("gear", "teeth_pinion", "0", &v, &err), TD_ERR_INVALID);
    assert_int_equal(parse("gear", "teeth_pinion", "-61", &v, &err), TD_ERR_INVALID);
    assert_int_equal(parse("gear", "teeth_pinion", "61.5", &v, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "integer"));
    assert_int_equal(parse("gear", "teeth_pinion", "61", &v, &err), TD_OK);
    /* pressure angle in the open interval (10, 35) */
    assert_int_equal(parse("gear", "pressure_angle_deg", "10", &v, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "(10, 35)"));
    assert_int_equal(parse("gear", "pressure_angle_deg", "35", &v, &err), TD_ERR_INVALID);
    assert_int_equal(parse("gear", "pressure_angle_deg", "10.001", &v, &err), TD_OK);
    assert_int_equal(parse("gear", "pressure_angle_deg", "34.999", &v, &err), TD_OK);
    /* -0 reads as 0 where 0 is allowed */
    assert_int_equal(parse("gear", "profile_shift_pinion", "-0", &v, &err), TD_OK);
    assert_false(signbit(v));
    /* switches and choices */
    assert_int_equal(parse("model", "film_stiffness", "on", &v, &err), TD_OK);
    assert_true(v == 1.0);
    assert_int_equal(parse("model", "film_stiffness", "OFF", &v, &err), TD_OK);
    assert_true(v == 0.0);
    assert_int_equal(parse("model", "film_stiffness", "maybe", &v, &err), TD_ERR_PARSE);
    assert_non_null(strstr(err.msg, "on or off"));
    assert_int_equal(parse("model", "mesh_stiffness", "iso6336", &v, &err), TD_OK);
    assert_true(v == TD_STIFFNESS_ISO6336);
    assert_int_equal(parse("model", "mesh_stiffness", "hertz", &v, &err), TD_ERR_PARSE);
    assert_non_null(strstr(err.msg, "ishikawa"));
    /* auto inertia */
    assert_int_equal(parse("gear", "inertia_pinion_kg_m2", "auto", &v, &err), TD_OK);
    assert_true(v == 0.0);
    assert_int_equal(parse("gear", "inertia_pinion_kg_m2", "0", &v, &err), TD_ERR_INVALID);
}

static void relations(void **state)
{
    (void)state;
    td_params p;
    td_params_default(&p);
    td_error err;
    assert_int_equal(td_params_check_relations(&p, &err), TD_OK);
    p.steady_periods = p.periods + 1;
    assert_int_equal(td_params_check_relations(&p, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "steady_periods"));
    td_params_default(&p);
    p.atol = 1e-6;
    assert_int_equal(td_params_check_relations(&p, &err), TD_ERR_INVALID);
}

/* ---- issue 13: numbers ---- */

/* Keys whose small values made the derived quantities underflow (a face
 * width, modulus or density of 1e-320 gave "the load is -nan" and "w_e =
 * -nan"; a torque of 1e-300 an ISO 6336 stiffness of 1e-67 N/m) have a
 * physical floor, closed, said in the range. */
static void sizes_and_loads_have_a_floor(void **state)
{
    (void)state;
    const struct {
        const char *section, *key, *floor, *below;
    } keys[] = {{"gear", "face_width_mm", "[0.001, ", "0.0009"},
                {"gear", "reduced_modulus_gpa", "[0.1, ", "0.09"},
                {"gear", "density_kg_m3", "[100, ", "99"},
                {"operating", "torque_pinion_nm", "[0.001, ", "0.0009"}};
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
        double v;
        td_error err;
        assert_int_equal(parse(keys[i].section, keys[i].key, "1e-320", &v, &err), TD_ERR_INVALID);
        assert_non_null(strstr(err.msg, keys[i].floor));
        assert_int_equal(parse(keys[i].section, keys[i].key, keys[i].below, &v, &err), TD_ERR_INVALID);
        assert_int_equal(parse(keys[i].section, keys[i].key, "0", &v, &err), TD_ERR_INVALID);
        /* the floor itself is allowed */
        char text[32];
        snprintf(text, sizeof text, "%.*s", (int)(strlen(keys[i].floor) - 3), keys[i].floor + 1);
        assert_int_equal(parse(keys[i].section, keys[i].key, text, &v, &err), TD_OK);
    }
}

/* The steady statistics are taken from the samples: with 8 per mesh period
 * Table 1's rms is 6 % off (conventional; 10 % enhanced), with 4 17 %; from
 * 16 on it is within 0.1 % of 4096's. Before, 4 was accepted. */
static void samples_per_period_floor(void **state)
{
    (void)state;
    double v;
    td_error err;
    assert_int_equal(parse("solver", "samples_per_period", "8", &v, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "[16, 4096]"));
    assert_int_equal(parse("solver", "samples_per_period", "16", &v, &err), TD_OK);
}

/* The transmission-error lists parse and validate as stiffness_harmonics does. */
static void ste_harmonic_lists(void **state)
{
    (void)state;
    const char *const names[][2] = {{"oscillator", "ste_harmonics"}, {"operating", "ste_harmonics_um"},
                                    {"oscillator", "ste_phases_deg"}, {"operating", "ste_phases_deg"}};
    for (int i = 0; i < 4; i++) {
        const td_param_list_key *k = td_param_list_find(names[i][0], names[i][1]);
        assert_non_null(k);
        assert_int_equal(k->max_count, TD_OSC_MAX_HARMONICS);
        double v[TD_OSC_MAX_HARMONICS];
        int n = -1;
        td_error err;
        assert_int_equal(td_param_list_parse(k, " 0.01, 0.004 ,0.002", v, &n, &err), TD_OK);
        assert_int_equal(n, 3);
        assert_true(v[0] == 0.01 && v[1] == 0.004 && v[2] == 0.002);
        assert_int_equal(td_param_list_parse(k, "", v, &n, &err), TD_OK);
        assert_int_equal(n, 0);
        assert_int_equal(td_param_list_parse(k, "0.1,,0.2", v, &n, &err), TD_ERR_PARSE);
        assert_non_null(strstr(err.msg, "entry 2 is empty"));
        assert_int_equal(td_param_list_parse(k, "0,1", v, &n, &err), TD_OK); /* two entries */
        assert_int_equal(td_param_list_parse(k, "0.1, 1e5", v, &n, &err), TD_ERR_INVALID);
        assert_non_null(strstr(err.msg, "entry 2, 1e5, is out of range"));
        assert_int_equal(td_param_list_parse(k, "0x1", v, &n, &err), TD_ERR_PARSE);
        assert_non_null(strstr(err.msg, "hexadecimal"));
    }
    /* one phase per harmonic, or none: the same message as for the stiffness */
    td_params p;
    td_params_default(&p);
    td_error err;
    p.osc_ste_count = 2;
    p.osc_ste_phase_count = 1;
    assert_int_equal(td_params_check_relations(&p, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "[oscillator] ste_phases_deg has 1 entries but ste_harmonics has 2"));
    assert_string_equal(err.key, "oscillator.ste_phases_deg");
    p.osc_ste_phase_count = 2;
    assert_int_equal(td_params_check_relations(&p, &err), TD_OK);
    p.ste_harmonic_count = 1;
    p.ste_phase_count = 3;
    assert_int_equal(td_params_check_relations(&p, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "[operating] ste_phases_deg has 3 entries but ste_harmonics_um has 1"));
    assert_string_equal(err.key, "operating.ste_phases_deg");
    p.ste_phase_count = 0;
    assert_int_equal(td_params_check_relations(&p, &err), TD_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(defaults_are_table1),
        cmocka_unit_test(every_default_is_valid_and_round_trips),
        cmocka_unit_test(strict_numbers),
        cmocka_unit_test(ranges_and_types),
        cmocka_unit_test(relations),
        cmocka_unit_test(sizes_and_loads_have_a_floor),
        cmocka_unit_test(samples_per_period_floor),
        cmocka_unit_test(ste_harmonic_lists),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
