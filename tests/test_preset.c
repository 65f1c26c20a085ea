/* Presets: the shipped Table 1 file equals the defaults; every kind of bad
 * input is refused with file, line, key, value and what would be valid;
 * --set overrides; writing is atomic and round-trips. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "spawn.h"
#include "td_preset.h"

#define ASSERT_HAS(haystack, needle)                                                               \
    do {                                                                                           \
        if (!strstr((haystack), (needle)))                                                         \
            fail_msg("expected \"%s\" in: %s", (needle), (haystack));                              \
    } while (0)

static void table1_file_equals_defaults(void **state)
{
    (void)state;
    char path[1024];
    td_params p, d;
    td_error err;
    td_params_default(&d);
    td_status st = td_preset_load(td_source_path("presets/table1.ini", path, sizeof path), &p, NULL, &err);
    if (st != TD_OK)
        fail_msg("%s", err.msg);
    size_t n;
    const td_param_key *keys = td_param_keys(&n);
    for (size_t i = 0; i < n; i++)
        if (td_param_get(&p, &keys[i]) != td_param_get(&d, &keys[i]))
            fail_msg("presets/table1.ini [%s] %s differs from the default", keys[i].section, keys[i].key);
    assert_int_equal(td_preset_validate(&p, NULL, &err), TD_OK);
}

/* Loads text; expects failure with the given substrings in the message. */
static void expect_error(const char *text, const char *const *needles)
{
    td_params p;
    td_error err;
    td_status st = td_preset_load_string(text, "x.ini", &p, NULL, &err);
    if (st == TD_OK) {
        td_preset_origin o;
        td_preset_origin_init(&o);
        td_preset_load_string(text, "x.ini", &p, &o, &err);
        st = td_preset_validate(&p, &o, &err);
        td_preset_origin_free(&o);
    }
    if (st == TD_OK)
        fail_msg("accepted: %s", text);
    for (const char *const *n = needles; *n; n++)
        ASSERT_HAS(err.msg, *n);
}

#define EXPECT(text, ...)                                                                          \
    do {                                                                                           \
        const char *const needles_[] = {__VA_ARGS__, NULL};                                        \
        expect_error((text), needles_);                                                            \
    } while (0)

static void bad_keys_and_values(void **state)
{
    (void)state;
    EXPECT("version = 1\n[operating]\ntorque_pinon_nm = 250\n", "x.ini:3", "torque_pinon_nm",
           "did you mean 'torque_pinion_nm'");
    EXPECT("version = 1\n[gear]\ntorque_pinion_nm = 250\n", "x.ini:3", "in [operating]");
    EXPECT("version = 1\n[gear]\nmodule_mm = 2.5mm\n", "x.ini:3", "module_mm", "2.5mm", "not a number",
           "in (0, 100]");
    EXPECT("version = 1\n[gear]\nmodule_mm = nan\n", "x.ini:3", "nan", "not a number");
    EXPECT("version = 1\n[gear]\nface_width_mm = inf\n", "x.ini:3", "inf");
    EXPECT("version = 1\n[gear]\nmodule_mm = 1,5\n", "decimal point");
    EXPECT("version = 1\n[gear]\nteeth_pinion = 0\n", "x.ini:3", "teeth_pinion", "integer in [5, 10000]");
    EXPECT("version = 1\n[gear]\nteeth_gear = -101\n", "teeth_gear", "-101");
    EXPECT("version = 1\n[gear]\nmodule_mm = 0\n", "module_mm", "(0, 100]");
    EXPECT("version = 1\n[gear]\nface_width_mm = -30\n", "face_width_mm");
    EXPECT("version = 1\n[operating]\ntorque_pinion_nm = 0\n", "torque_pinion_nm");
    EXPECT("version = 1\n[operating]\nspeed_pinion_rpm = -1000\n", "speed_pinion_rpm");
    EXPECT("version = 1\n[lubricant]\neta0_pa_s = 0\n", "eta0_pa_s");
    EXPECT("version = 1\n[gear]\npressure_angle_deg = 40\n", "pressure_angle_deg", "(10, 35)");
    EXPECT("version = 1\n[gear]\npressure_angle_deg = 10\n", "(10, 35)");
    EXPECT("version = 1\n[gear]\nmodule_mm = 2\n\n; comment\nmodule_mm = 3\n", "x.ini:6",
           "given twice (first on line 3)");
}

static void bad_structure(void **state)
{
    (void)state;
    EXPECT("[gear]\nmodule_mm = 2\n", "missing 'version = 1'");
    EXPECT("version = 2\n[gear]\n", "version = 2 is not supported");
    EXPECT("version = 1\n[gears]\nmodule_mm = 2\n", "x.ini:2", "unknown section [gears]", "did you mean [gear]");
    EXPECT("version = 1\nmodule_mm = 2\n", "x.ini:2", "outside any section");
    EXPECT("version = 1\n[gear]junk\n", "x.ini:2", "'junk' after the section header [gear]");
    EXPECT("version = 1\n[gear] ]\n", "x.ini:2", "']' after the section header [gear]");
    EXPECT("version = 1\n[gear]#c\n", "x.ini:2", "'#c' after");
    EXPECT("version = 1\n[]\n", "x.ini:2", "[] has no name");
    EXPECT("version = 1\n[gear]\n = 2\n", "x.ini:3", "has no key before the '='");
    EXPECT("version = 1\n[gear]\nmodule_mm = 2.5;x\n", "x.ini:3", "inline comment needs a blank before ';'");
    EXPECT("version = 1\n[oscillator]\nstiffness_harmonics = 0.1,0.2#x\n", "x.ini:3", "before '#'");
    EXPECT("version = 1 ;\n[gear]\nteeth_pinion = 61#\n", "x.ini:3", "before '#'");
    EXPECT("version = 1\n[gear]\nthis line has no equals sign\n", "x.ini:3", "cannot read this line");
    EXPECT("version = 1\n[gear]\nmodule_mm = 2\x01\n", "control character");
    char longline[1200];
    memset(longline, 'a', sizeof longline);
    memcpy(longline, "version = 1\n[gear]\nmodule_mm = ", 31);
    longline[sizeof longline - 2] = '\n';
    longline[sizeof longline - 1] = '\0';
    EXPECT(longline, "x.ini:3", "too long");
}

static void geometry_is_validated_with_location(void **state)
{
    (void)state;
    /* contact ratio below 1: a short addendum */
    EXPECT("version = 1\n[gear]\naddendum_coefficient = 0.45\ndedendum_coefficient = 0.7\n", "contact ratio",
           "below 1", "x.ini:3");
    /* undercut: 12 teeth, standard 20 deg rack */
    EXPECT("version = 1\n[gear]\nteeth_pinion = 12\n", "undercut", "17.1 teeth", "x.ini:3");
    /* tip interference: the gear tip digs below the pinion's involute */
    EXPECT("version = 1\n[gear]\nteeth_pinion = 25\nteeth_gear = 100\naddendum_coefficient = 1.2\n", "tip interference");
    /* tip runs into the mate's root */
    EXPECT("version = 1\n[gear]\naddendum_coefficient = 1.3\n", "root", "dedendum");
}

static void comments_blanks_and_bom(void **state)
{
    (void)state;
    td_params p;
    td_error err;
    const char *text = "\xef\xbb\xbf; a comment\n# another comment " "xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx\n"
                       "version = 1\r\n\n[operating]\n   torque_pinion_nm = 300   ; inline\n"
                       "speed_pinion_rpm = 1500 # also inline\n";
    assert_int_equal(td_preset_load_string(text, "c.ini", &p, NULL, &err), TD_OK);
    assert_true(p.torque_pinion_nm == 300.0);
    assert_true(p.speed_pinion_rpm == 1500.0);
    assert_true(p.module_mm == 2.5); /* untouched keys keep the defaults */
    /* a comment after a section header, after a blank */
    assert_int_equal(td_preset_load_string("version = 1\n[gear] ; c\nmodule_mm = 3\n[operating]\t# c\n", "c.ini", &p,
                                           NULL, &err), TD_OK);
    assert_true(p.module_mm == 3.0);
}

static void set_overrides(void **state)
{
    (void)state;
    td_params p;
    td_error err;
    td_params_default(&p);
    assert_int_equal(td_preset_apply_set(&p, "operating.torque_pinion_nm=300", NULL, &err), TD_OK);
    assert_true(p.torque_pinion_nm == 300.0);
    assert_int_equal(td_preset_apply_set(&p, "model.film_stiffness=on", NULL, &err), TD_OK);
    assert_true(p.film_stiffness);
    /* a failed edit keeps the old value */
    assert_int_equal(td_preset_apply_set(&p, "operating.torque_pinion_nm=abc", NULL, &err), TD_ERR_PARSE);
    assert_true(p.torque_pinion_nm == 300.0);
    ASSERT_HAS(err.msg, "abc");
    assert_int_equal(td_preset_apply_set(&p, "operating.torque_pinion_nm=-5", NULL, &err), TD_ERR_INVALID);
    assert_true(p.torque_pinion_nm == 300.0);
    assert_int_equal(td_preset_apply_set(&p, "operating.torque=300", NULL, &err), TD_ERR_PARSE);
    ASSERT_HAS(err.msg, "did you mean 'operating.torque_pinion_nm'");
    assert_int_equal(td_preset_apply_set(&p, "operatin.torque_pinion_nm=1", NULL, &err), TD_ERR_PARSE);
    ASSERT_HAS(err.msg, "did you mean 'operating'");
    assert_int_equal(td_preset_apply_set(&p, "torque_pinion_nm=300", NULL, &err), TD_ERR_PARSE);
    ASSERT_HAS(err.msg, "section.key=value");
    /* the location of a blamed --set key is named */
    td_preset_origin o;
    td_preset_origin_init(&o);
    td_params_default(&p);
    assert_int_equal(td_preset_apply_set(&p, "gear.teeth_pinion=12", &o, &err), TD_OK);
    assert_int_equal(td_preset_validate(&p, &o, &err), TD_ERR_GEOMETRY);
    ASSERT_HAS(err.msg, "--set gear.teeth_pinion");
    td_preset_origin_free(&o);
}

static void oscillator_lists(void **state)
{
    (void)state;
    td_params p;
    td_error err;
    const char *text = "version = 1\n[oscillator]\nenabled = on\nstiffness_harmonics = 0.2, -0.05,0.1\n"
                       "stiffness_phases_deg = 30 , 0, -45.5   ; inline comment\n";
    assert_int_equal(td_preset_load_string(text, "o.ini", &p, NULL, &err), TD_OK);
    assert_true(p.osc_enabled);
    assert_int_equal(p.osc_harmonics, 3);
    assert_true(p.osc_stiffness_harmonics[0] == 0.2 && p.osc_stiffness_harmonics[1] == -0.05 &&
                p.osc_stiffness_harmonics[2] == 0.1);
    assert_int_equal(p.osc_phases, 3);
    assert_true(p.osc_stiffness_phases_deg[2] == -45.5);
    assert_int_equal(td_preset_validate(&p, NULL, &err), TD_OK);
    /* empty lists: constant stiffness */
    assert_int_equal(td_preset_load_string("version = 1\n[oscillator]\nstiffness_harmonics =\n", "e.ini", &p, NULL,
                                           &err), TD_OK);
    assert_int_equal(p.osc_harmonics, 0);
    /* --set takes a list too; a failed one keeps the old list */
    assert_int_equal(td_preset_apply_set(&p, "oscillator.stiffness_harmonics=0.1, 0.02", NULL, &err), TD_OK);
    assert_int_equal(p.osc_harmonics, 2);
    assert_int_equal(td_preset_apply_set(&p, "oscillator.stiffness_harmonics=0.1, x", NULL, &err), TD_ERR_PARSE);
    ASSERT_HAS(err.msg, "entry 2, 'x', is not a number");
    assert_int_equal(p.osc_harmonics, 2);
    assert_int_equal(td_preset_apply_set(&p, "oscillator.stiffness_harmonics=2", NULL, &err), TD_ERR_INVALID);
    ASSERT_HAS(err.msg, "[-1, 1]");
    /* bad lists name the file, line, key and what would be valid */
    EXPECT("version = 1\n[oscillator]\nstiffness_harmonics = 0.2,,0.1\n", "x.ini:3", "stiffness_harmonics",
           "entry 2 is empty");
    EXPECT("version = 1\n[oscillator]\nstiffness_harmonics = 0.2, nan\n", "x.ini:3", "not a number");
    EXPECT("version = 1\n[oscillator]\nstiffness_phases_deg = 400\n", "x.ini:3", "[-360, 360]");
    EXPECT("version = 1\n[oscillator]\nstiffness_harmonics = 0.01,0.01,0.01,0.01,0.01,0.01,0.01,0.01,0.01,0.01,"
           "0.01,0.01,0.01,0.01,0.01,0.01,0.01\n",
           "at most 16");
    EXPECT("version = 1\n[oscillator]\nstiffness_harmonics = 0.1\nstiffness_harmonics = 0.2\n", "x.ini:4",
           "given twice (first on line 3)");
    EXPECT("version = 1\n[oscillator]\nstiffness_harmonic = 0.1\n", "did you mean 'stiffness_harmonics'");
    /* relations: positive stiffness, one phase per harmonic, with the line */
    EXPECT("version = 1\n[oscillator]\nstiffness_harmonics = 0.6, -0.5\n", "x.ini:3", "add up to 1.1",
           "below 1");
    EXPECT("version = 1\n[oscillator]\nstiffness_harmonics = 0.1, 0.1\n\nstiffness_phases_deg = 10\n", "x.ini:5",
           "1 entries but stiffness_harmonics has 2");
    /* numeric oscillator keys are ordinary keys */
    EXPECT("version = 1\n[oscillator]\nomega = 0\n", "x.ini:3", "omega", "(0, 100]");
    EXPECT("version = 1\n[oscillator]\nzeta = -0.1\n", "zeta", "[0, 10]");
}

static char tmpdir[64];

static int make_tmpdir(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/td_preset_XXXXXX");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int remove_tmpdir(void **state)
{
    (void)state;
    char cmd[300];
    snprintf(cmd, sizeof cmd, "chmod -R u+w %s; rm -rf %s", tmpdir, tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

static void write_round_trip_and_atomicity(void **state)
{
    (void)state;
    char path[512];
    snprintf(path, sizeof path, "%s/p.ini", tmpdir);
    td_params p, q;
    td_error err;
    td_params_default(&p);
    p.torque_pinion_nm = 123.456789012345;
    p.alpha_per_pa = 1.7e-8;
    p.mesh_stiffness = TD_STIFFNESS_ISO6336;
    p.normal_damping = true;
    p.inertia_gear_kg_m2 = 0.25;
    p.osc_enabled = true;
    p.osc_omega = 0.123456789012345;
    p.integrator = TD_INTEGRATOR_DP45;
    p.osc_harmonics = 3;
    p.osc_stiffness_harmonics[0] = 0.1;
    p.osc_stiffness_harmonics[1] = -1.0 / 3.0;
    p.osc_stiffness_harmonics[2] = 1e-17;
    p.osc_phases = 3;
    p.osc_stiffness_phases_deg[0] = 12.5;
    p.osc_stiffness_phases_deg[1] = -360.0;
    p.osc_stiffness_phases_deg[2] = 0.1;
    p.osc_ste_count = 2;
    p.osc_ste_harmonics[0] = 0.01;
    p.osc_ste_harmonics[1] = -2.0 / 3.0;
    p.ste_harmonic_count = 1;
    p.ste_harmonics_um[0] = 1.0 / 7.0;
    p.ste_phase_count = 1;
    p.ste_phases_deg[0] = -90.0;
    assert_int_equal(td_preset_write(path, &p, "round trip", &err), TD_OK);
    assert_int_equal(td_preset_load(path, &q, NULL, &err), TD_OK);
    size_t n;
    const td_param_key *keys = td_param_keys(&n);
    for (size_t i = 0; i < n; i++)
        if (td_param_get(&p, &keys[i]) != td_param_get(&q, &keys[i]))
            fail_msg("[%s] %s did not round-trip", keys[i].section, keys[i].key);
    /* the lists, exactly */
    size_t nl;
    const td_param_list_key *lists = td_param_list_keys(&nl);
    assert_int_equal(nl, 6); /* stiffness and transmission-error harmonics, phases */
    for (size_t i = 0; i < nl; i++) {
        const double *a, *b;
        int na = td_param_list_get(&p, &lists[i], &a), nb = td_param_list_get(&q, &lists[i], &b);
        assert_int_equal(na, nb);
        for (int k = 0; k < na; k++)
            if (a[k] != b[k])
                fail_msg("[%s] %s entry %d did not round-trip", lists[i].section, lists[i].key, k);
    }

    /* a write into a directory that cannot be written fails and leaves the old file */
    char ro[512];
    snprintf(ro, sizeof ro, "%s/ro", tmpdir);
    mkdir(ro, 0755);
    char ro_file[600];
    snprintf(ro_file, sizeof ro_file, "%s/keep.ini", ro);
    assert_int_equal(td_preset_write(ro_file, &p, "old", &err), TD_OK);
    chmod(ro, 0555);
    if (geteuid() != 0) { /* root ignores permissions */
        p.torque_pinion_nm = 999.0;
        assert_int_equal(td_preset_write(ro_file, &p, "new", &err), TD_ERR_IO);
        ASSERT_HAS(err.msg, "unchanged");
        assert_int_equal(td_preset_load(ro_file, &q, NULL, &err), TD_OK);
        assert_true(q.torque_pinion_nm == 123.456789012345);
    }
    chmod(ro, 0755);
    /* a full disk: /dev/full cannot hold the temporary file's directory, so
     * write through a path whose directory is a file instead */
    char bad[600];
    snprintf(bad, sizeof bad, "%s/p.ini/x.ini", tmpdir);
    assert_int_equal(td_preset_write(bad, &p, "x", &err), TD_ERR_IO);
    /* the destination is a directory */
    assert_int_equal(td_preset_write(ro, &p, "x", &err), TD_ERR_IO);
    ASSERT_HAS(err.msg, "is a directory");
}

static void unreadable_inputs(void **state)
{
    (void)state;
    td_params p;
    td_error err;
    assert_int_equal(td_preset_load("/nonexistent/x.ini", &p, NULL, &err), TD_ERR_IO);
    ASSERT_HAS(err.msg, "/nonexistent/x.ini");
    assert_int_equal(td_preset_load(tmpdir, &p, NULL, &err), TD_ERR_IO);
    ASSERT_HAS(err.msg, "is a directory");
    char bin[512];
    snprintf(bin, sizeof bin, "%s/binary.ini", tmpdir);
    FILE *f = fopen(bin, "wb");
    fwrite("version = 1\n\0\0\x7f\x45LF", 1, 18, f);
    fclose(f);
    assert_int_equal(td_preset_load(bin, &p, NULL, &err), TD_ERR_PARSE);
    ASSERT_HAS(err.msg, "NUL byte");
    ASSERT_HAS(err.msg, ":2:");
}

/* A last line without its newline is valid INI (VS Code, Notepad and
 * printf > file save so): read as if the newline were there, from a file
 * as from a string. A cut shows in what it cut: an incomplete number. */
static void last_line_without_newline(void **state)
{
    (void)state;
    td_params p;
    td_error err;
    char path[512];
    snprintf(path, sizeof path, "%s/nonl.ini", tmpdir);
    FILE *f = fopen(path, "wb");
    fputs("version = 1\n[operating]\ntorque_pinion_nm = 300", f);
    fclose(f);
    assert_int_equal(td_preset_load(path, &p, NULL, &err), TD_OK);
    assert_true(p.torque_pinion_nm == 300.0);
    f = fopen(path, "wb");
    fputs("version = 1\n[gear]\nmodule_mm = 2.5e", f);
    fclose(f);
    assert_int_equal(td_preset_load(path, &p, NULL, &err), TD_ERR_PARSE);
    ASSERT_HAS(err.msg, "nonl.ini:3");
    ASSERT_HAS(err.msg, "'2.5e' is an incomplete number");
    /* "2." is a number, as for strtod: a value ending in a point is complete */
    assert_int_equal(td_preset_load_string("version = 1\n[gear]\nmodule_mm = 2.", "x.ini", &p, NULL, &err), TD_OK);
    assert_true(p.module_mm == 2.0);
    EXPECT("version = 1\n[gear]\nmodule_mm = 2E+\n", "x.ini:3", "'2E+' is an incomplete number", "(0, 100]");
    EXPECT("version = 1\n[gear]\nmodule_mm = +\n", "x.ini:3", "'+' is an incomplete number (a sign without digits)");
    EXPECT("version = 1\n[gear]\nmodule_mm = .\n", "x.ini:3", "'.' is not a number;");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(table1_file_equals_defaults),
        cmocka_unit_test(bad_keys_and_values),
        cmocka_unit_test(bad_structure),
        cmocka_unit_test(geometry_is_validated_with_location),
        cmocka_unit_test(comments_blanks_and_bom),
        cmocka_unit_test(set_overrides),
        cmocka_unit_test(oscillator_lists),
        cmocka_unit_test(write_round_trip_and_atomicity),
        cmocka_unit_test(unreadable_inputs),
        cmocka_unit_test(last_line_without_newline),
    };
    return cmocka_run_group_tests(tests, make_tmpdir, remove_tmpdir);
}
