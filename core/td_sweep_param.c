/* What --param names: a preset key or a derived quantity (omega_e, f_m,
 * f_e), resolved and checked, and the parameters at one of its values. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "td_preset.h"
#include "td_sweep.h"

#define PARAM_HINT                                                                                           \
    "give a numeric preset key as section.key (e.g. operating.speed_pinion_rpm, operating.torque_pinion_nm, " \
    "operating.backlash_um, operating.ste_amplitude_um, model.mesh_damping_ratio, lubricant.eta0_pa_s, "       \
    "oscillator.omega) or omega_e, f_m, f_e"

/* The [solver] keys the sweep sets itself. */
static bool set_by_sweep(const td_param_key *k)
{
    static const char *const own[] = {"periods", "steady_periods", "samples_per_period", "threads", NULL};
    if (strcmp(k->section, "solver") != 0)
        return false;
    for (int i = 0; own[i]; i++)
        if (strcmp(k->key, own[i]) == 0)
            return true;
    return false;
}

/* The [solver] keys that change the motion computed: the integrator's
 * tolerances, the resolution of the tooth-pair tables, the EHL grid (through
 * the film). The others (threads, ...) only say how the program runs. */
static bool solver_numerics(const td_param_key *k)
{
    static const char *const numerics[] = {"rtol", "atol", "path_positions", "ehl_nodes", "ehl_inlet", "ehl_outlet",
                                           "ehl_domain", "integrator", NULL};
    for (int i = 0; numerics[i]; i++)
        if (strcmp(k->key, numerics[i]) == 0)
            return true;
    return false;
}

/* Keys that reach the equations of motion only through the oil film table
 * (the lubricant, the EHL grid, the film increment): without a film term
 * in the model every value of a sweep over them gives the same motion. */
static bool film_only(const td_param_key *k)
{
    static const char *const film[] = {"ehl_nodes", "ehl_inlet", "ehl_outlet", "film_increment", NULL};
    if (strcmp(k->section, "lubricant") == 0)
        return true;
    for (int i = 0; film[i]; i++)
        if (strcmp(k->key, film[i]) == 0)
            return true;
    return false;
}

/* A model without the film, for the scaling of the base point. */
static td_status scaling_of(const td_params *p, td_scaling *sc, td_error *err)
{
    td_params q = *p;
    q.film_stiffness = q.normal_damping = q.tangential_damping = false;
    td_model m;
    td_status st = td_model_build(&m, &q, NULL, NULL, err);
    if (st != TD_OK)
        return st;
    *sc = m.scaling;
    td_model_free(&m);
    return TD_OK;
}

td_status td_sweep_resolve(const td_params *p, const char *name, td_sweep_param *out, td_error *err)
{
    memset(out, 0, sizeof *out);
    snprintf(out->name, sizeof out->name, "%s", name);
    static const struct {
        const char *name;
        td_sweep_kind kind;
        const char *osc_key, *gear_section, *gear_key;
    } derived[] = {
        {"omega_e", TD_SWEEP_OMEGA_E, "omega", "operating", "speed_pinion_rpm"},
        {"f_m", TD_SWEEP_F_M, "f_m", "operating", "torque_pinion_nm"},
        {"f_e", TD_SWEEP_F_E, "f_e", "operating", "ste_amplitude_um"},
    };
    for (size_t i = 0; i < sizeof derived / sizeof derived[0]; i++) {
        if (strcmp(name, derived[i].name) != 0)
            continue;
        out->kind = derived[i].kind;
        snprintf(out->label, sizeof out->label, "%s", name);
        if (p->osc_enabled) {
            out->key = td_param_find("oscillator", derived[i].osc_key);
            out->per_unit = 1.0;
            return TD_OK;
        }
        out->key = td_param_find(derived[i].gear_section, derived[i].gear_key);
        td_scaling sc;
        td_status st = scaling_of(p, &sc, err);
        if (st != TD_OK)
            return st;
        double now = td_param_get(p, out->key);
        double q = out->kind == TD_SWEEP_OMEGA_E ? sc.omega_e : (out->kind == TD_SWEEP_F_M ? sc.f_m : sc.f_e);
        /* omega_e is proportional to the speed (omega_n does not depend on
         * it), f_e = e / b to the STE amplitude; f_m to the torque except
         * where the stiffness depends on the load (ISO 6336 below 100 N/mm:
         * td_sweep_params_at iterates) */
        out->per_unit = out->kind == TD_SWEEP_F_E ? p->backlash_um : now / q;
        return TD_OK;
    }
    const char *dot = strchr(name, '.');
    char section[64];
    if (!dot || dot == name || (size_t)(dot - name) >= sizeof section || !dot[1]) {
        if (strcmp(name, "f_a") == 0 || strcmp(name, "zeta") == 0 || strcmp(name, "omega") == 0)
            return td_fail(err, TD_ERR_INVALID, "--param %s: the oscillator's key is oscillator.%s", name, name);
        return td_fail(err, TD_ERR_INVALID, "--param %s is not a key; " PARAM_HINT, name);
    }
    memcpy(section, name, (size_t)(dot - name));
    section[dot - name] = '\0';
    const char *key = dot + 1;
    const td_param_key *k = td_param_find(section, key);
    if (!k) {
        if (td_param_list_find(section, key))
            return td_fail(err, TD_ERR_INVALID,
                           "--param %s is a list of numbers and cannot be swept; set it with --set and "
                           "sweep a numeric key: " PARAM_HINT,
                           name);
        const char *where = NULL;
        const char *s = td_preset_suggest(section, key, &where);
        if (s)
            return td_fail(err, TD_ERR_INVALID, "--param %s: unknown key; did you mean %s.%s? (" PARAM_HINT ")", name,
                           where, s);
        return td_fail(err, TD_ERR_INVALID, "--param %s: unknown key; " PARAM_HINT, name);
    }
    /* [output] is read by the figure writers only, and a [solver] key other
     * than the numerics is a setting of the program (threads, caching) */
    if (strcmp(section, "output") == 0)
        return td_fail(err, TD_ERR_INVALID,
                       "--param %s does not change the dynamics: [output] sets only the figures (format, "
                       "resolution) and cannot be swept; " PARAM_HINT,
                       name);
    if (strcmp(section, "solver") == 0 && !solver_numerics(k) && !set_by_sweep(k))
        return td_fail(err, TD_ERR_INVALID,
                       "--param %s does not change the dynamics: it is a setting of the program, not of the "
                       "motion; of [solver] a sweep can vary rtol, atol, path_positions and, with a film term, "
                       "ehl_nodes, ehl_inlet, ehl_outlet; or " PARAM_HINT,
                       name);
    if (k->type == TD_KEY_BOOL || k->type == TD_KEY_ENUM) {
        char range[160];
        td_param_describe_range(k, range, sizeof range);
        return td_fail(err, TD_ERR_INVALID,
                       "--param %s takes %s, not a number, and cannot be swept; run each setting with --set, "
                       "or " PARAM_HINT,
                       name, range);
    }
    if (set_by_sweep(k))
        return td_fail(err, TD_ERR_INVALID,
                       "--param %s is set by the sweep itself (--transient, --sampled, --samples, --threads); "
                       PARAM_HINT,
                       name);
    bool osc_key = strcmp(section, "oscillator") == 0, solver = strcmp(section, "solver") == 0;
    if (osc_key && !p->osc_enabled)
        return td_fail(err, TD_ERR_INVALID,
                       "--param %s has no effect: [oscillator] enabled is off (use --set oscillator.enabled=on "
                       "or --preset kahraman-singh)",
                       name);
    if (!osc_key && !solver && p->osc_enabled)
        return td_fail(err, TD_ERR_INVALID,
                       "--param %s has no effect: with [oscillator] enabled the gear sections are not used; "
                       "sweep an oscillator key (oscillator.omega, oscillator.f_m, oscillator.f_a, "
                       "oscillator.f_e, oscillator.zeta) or omega_e, f_m, f_e",
                       name);
    bool film_used = !p->osc_enabled && (p->film_stiffness || p->normal_damping || p->tangential_damping);
    if (film_only(k) && !film_used)
        return td_fail(err, TD_ERR_INVALID,
                       "--param %s has no effect: it reaches the dynamics only through the oil film, and %s",
                       name, p->osc_enabled ? "with [oscillator] enabled there is none; sweep an oscillator key "
                                              "(oscillator.omega, oscillator.f_m, oscillator.f_a, oscillator.f_e, "
                                              "oscillator.zeta) or omega_e, f_m, f_e"
                                            : "the model swept has none (conventional: the [model] switches "
                                              "film_stiffness, normal_damping and tangential_damping are off); "
                                              "sweep it with --model stiffness, normal, tangential or enhanced, "
                                              "or sweep a key of the gear pair (operating.speed_pinion_rpm, "
                                              "operating.torque_pinion_nm, ...) or omega_e, f_m, f_e");
    out->kind = TD_SWEEP_KEY;
    out->key = k;
    out->per_unit = 1.0;
    if (k->unit[0])
        snprintf(out->label, sizeof out->label, "%s [%s]", name, k->unit);
    else
        snprintf(out->label, sizeof out->label, "%s", name);
    return TD_OK;
}

td_status td_sweep_params_at(const td_params *p, const td_sweep_param *sp, double value, td_params *out,
                             td_error *err)
{
    *out = *p;
    if (!isfinite(value))
        return td_fail(err, TD_ERR_INVALID, "--param %s = %g is not a finite number", sp->name, value);
    double kv = value * sp->per_unit;
    if (sp->kind != TD_SWEEP_KEY && !p->osc_enabled) {
        if (sp->kind == TD_SWEEP_OMEGA_E && !(value > 0.0))
            return td_fail(err, TD_ERR_INVALID, "--param omega_e = %g: the frequency ratio must be > 0", value);
        if (sp->kind == TD_SWEEP_F_M && !(value > 0.0))
            return td_fail(err, TD_ERR_INVALID,
                           "--param f_m = %g: the mean force must be > 0 (the torque drives the pinion)", value);
        if (sp->kind == TD_SWEEP_F_E && value < 0.0)
            return td_fail(err, TD_ERR_INVALID, "--param f_e = %g: the STE amplitude must be >= 0", value);
    }
    td_error kerr;
    if (td_param_check(sp->key, kv, &kerr) != TD_OK) {
        char range[160];
        td_param_describe_range(sp->key, range, sizeof range);
        if (sp->kind == TD_SWEEP_KEY)
            return td_fail(err, TD_ERR_INVALID, "--param %s = %.10g is out of range: the key takes %s", sp->name,
                           value, range);
        return td_fail(err, TD_ERR_INVALID, "--param %s = %.10g needs [%s] %s = %.10g, out of its range %s",
                       sp->name, value, sp->key->section, sp->key->key, kv, range);
    }
    td_param_set(out, sp->key, kv);
    if (sp->kind == TD_SWEEP_F_M && !p->osc_enabled && p->mesh_stiffness == TD_STIFFNESS_ISO6336) {
        /* f_m = T / (R b k(T)) with k growing like T^(1/4) at light load: the
         * fixed point T <- T value / f_m(T) contracts by about 1/4 a step */
        for (int it = 0; it < 60; it++) {
            td_scaling sc;
            td_status st = scaling_of(out, &sc, err);
            if (st != TD_OK)
                return st;
            if (fabs(sc.f_m / value - 1.0) < 1e-13)
                break;
            kv *= value / sc.f_m;
            if (td_param_check(sp->key, kv, &kerr) != TD_OK)
                return td_fail(err, TD_ERR_INVALID, "--param f_m = %.10g needs a torque of %.10g N m, out of range",
                               value, kv);
            td_param_set(out, sp->key, kv);
        }
    }
    td_status st = td_params_check_relations(out, err);
    if (st == TD_OK) {
        td_gear g;
        st = td_gear_init(&g, out, err);
    }
    if (st != TD_OK)
        td_error_prefix(err, "--param %s = %.10g", sp->name, value);
    return st;
}
