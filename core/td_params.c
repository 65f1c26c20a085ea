#include "td_params.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static const char *const stiffness_choices[] = {"ishikawa", "iso6336", "potential", NULL};
static const char *const integrator_choices[] = {"auto", "arkode", "dp45", NULL};
static const char *const format_choices[] = {"png", "svg", "pdf", NULL};
static const char *const domain_choices[] = {"paper", "flooded", NULL};
static const char *const displacement_choices[] = {"hertz_mean", "load_weighted", NULL};

/* TD_KEY_ENUM fields are read and written as one enum type */
_Static_assert(sizeof(td_integrator) == sizeof(td_stiffness_model), "enum fields share one size");
_Static_assert(sizeof(td_output_format) == sizeof(td_stiffness_model), "enum fields share one size");
_Static_assert(sizeof(td_ehl_domain) == sizeof(td_stiffness_model), "enum fields share one size");
_Static_assert(sizeof(td_film_displacement) == sizeof(td_stiffness_model), "enum fields share one size");

#define OFF(field) offsetof(td_params, field)
#define INF HUGE_VAL

/* Ranges are the limits of physical sense or of the formulas' validity; the
 * geometric relations (contact ratio, undercut, interference) are checked on
 * the whole set by td_gear_init. */
static const td_param_key keys[] = {
    {"gear", "teeth_pinion", TD_KEY_INT, OFF(teeth_pinion), 5, 10000, 0, NULL, "",
     "number of pinion teeth Z_p (Table 1: 61)"},
    {"gear", "teeth_gear", TD_KEY_INT, OFF(teeth_gear), 5, 10000, 0, NULL, "",
     "number of gear teeth Z_g (Table 1: 101)"},
    {"gear", "module_mm", TD_KEY_REAL, OFF(module_mm), 0, 100, TD_KEY_MIN_OPEN, NULL, "mm",
     "module m (Table 1: 2.5 mm)"},
    {"gear", "pressure_angle_deg", TD_KEY_REAL, OFF(pressure_angle_deg), 10, 35,
     TD_KEY_MIN_OPEN | TD_KEY_MAX_OPEN, NULL, "deg", "pressure angle phi (Table 1: 20 deg)"},
    {"gear", "addendum_coefficient", TD_KEY_REAL, OFF(addendum_coefficient), 0, 2, TD_KEY_MIN_OPEN,
     NULL, "", "addendum / module h_a (Table 1: 1.0)"},
    {"gear", "dedendum_coefficient", TD_KEY_REAL, OFF(dedendum_coefficient), 0, 2.5,
     TD_KEY_MIN_OPEN, NULL, "", "basic rack dedendum / module h_fP (not in Table 1: ISO 53, 1.25)"},
    {"gear", "root_radius_coefficient", TD_KEY_REAL, OFF(root_radius_coefficient), 0, 1, 0, NULL,
     "", "basic rack root radius / module rho_fP (not in Table 1: ISO 53 A, 0.38)"},
    {"gear", "profile_shift_pinion", TD_KEY_REAL, OFF(profile_shift_pinion), -1.5, 1.5, 0, NULL, "",
     "pinion profile shift coefficient x1 (Table 1: standard gears, 0)"},
    {"gear", "profile_shift_gear", TD_KEY_REAL, OFF(profile_shift_gear), -1.5, 1.5, 0, NULL, "",
     "gear profile shift coefficient x2 (Table 1: standard gears, 0)"},
    {"gear", "face_width_mm", TD_KEY_REAL, OFF(face_width_mm), 1e-3, 5000, 0, NULL, "mm",
     "face width B (Table 1: 30 mm); at least 1 um, so that the stiffness and the mass it scales stay numbers"},
    {"gear", "reduced_modulus_gpa", TD_KEY_REAL, OFF(reduced_modulus_gpa), 0.1, 2000, 0,
     NULL, "GPa", "equivalent modulus E' = E/(1 - nu^2) (Table 1: 228 GPa); at least 0.1 GPa, softer than any "
     "polymer gear"},
    {"gear", "poisson_ratio", TD_KEY_REAL, OFF(poisson_ratio), 0, 0.5, TD_KEY_MAX_OPEN, NULL, "",
     "Poisson ratio nu of the tooth material (not in Table 1: steel, 0.3)"},
    {"gear", "density_kg_m3", TD_KEY_REAL, OFF(gear_density_kg_m3), 100, 50000, 0, NULL,
     "kg/m^3", "density of the gear material (Table 1: 7850); at least 100, lighter than any gear material"},
    {"gear", "inertia_pinion_kg_m2", TD_KEY_REAL, OFF(inertia_pinion_kg_m2), 0, INF,
     TD_KEY_MIN_OPEN | TD_KEY_AUTO, NULL, "kg m^2",
     "pinion polar inertia I_p; auto = solid disk of width B at the pitch radius"},
    {"gear", "inertia_gear_kg_m2", TD_KEY_REAL, OFF(inertia_gear_kg_m2), 0, INF,
     TD_KEY_MIN_OPEN | TD_KEY_AUTO, NULL, "kg m^2",
     "gear polar inertia I_g; auto = solid disk of width B at the pitch radius"},
    {"gear", "bore_radius_pinion_mm", TD_KEY_REAL, OFF(bore_radius_pinion_mm), 0, 10000, TD_KEY_MIN_OPEN,
     NULL, "mm", "pinion rim inner (bore) radius, used by the potential-energy fillet foundation (not in Table 1)"},
    {"gear", "bore_radius_gear_mm", TD_KEY_REAL, OFF(bore_radius_gear_mm), 0, 10000, TD_KEY_MIN_OPEN,
     NULL, "mm", "gear rim inner (bore) radius, used by the potential-energy fillet foundation (not in Table 1)"},

    {"operating", "torque_pinion_nm", TD_KEY_REAL, OFF(torque_pinion_nm), 1e-3, 1e7, 0,
     NULL, "N m", "pinion torque T_p (Table 1: 250 N m); at least 1 mN m, below which the teeth are unloaded"},
    {"operating", "speed_pinion_rpm", TD_KEY_REAL, OFF(speed_pinion_rpm), 0, 1e6, TD_KEY_MIN_OPEN,
     NULL, "rpm", "pinion speed n_p (Table 1: 1000 rpm)"},
    {"operating", "backlash_um", TD_KEY_REAL, OFF(backlash_um), 0, 1e4, TD_KEY_MIN_OPEN, NULL, "um",
     "half backlash b along the line of action: the clearance is 2b (Table 1: 20 um)"},
    {"operating", "ste_amplitude_um", TD_KEY_REAL, OFF(ste_amplitude_um), 0, 1e4, 0, NULL, "um",
     "static transmission error amplitude e~ (Table 1: 30 um)"},

    {"lubricant", "temperature_k", TD_KEY_REAL, OFF(temperature_k), 0, 1000, TD_KEY_MIN_OPEN, NULL,
     "K", "ambient temperature T_0; the model is isothermal (Table 1: 313 K)"},
    {"lubricant", "density_kg_m3", TD_KEY_REAL, OFF(oil_density_kg_m3), 0, 5000, TD_KEY_MIN_OPEN,
     NULL, "kg/m^3", "ambient lubricant density rho_0 (Table 1: 870)"},
    {"lubricant", "eta0_pa_s", TD_KEY_REAL, OFF(eta0_pa_s), 0, 1e4, TD_KEY_MIN_OPEN, NULL, "Pa s",
     "ambient viscosity eta_0 (Table 1: 0.075 Pa s)"},
    {"lubricant", "alpha_per_pa", TD_KEY_REAL, OFF(alpha_per_pa), 0, 1e-7, 0, NULL, "1/Pa",
     "pressure-viscosity coefficient alpha (Table 1: 2.19e-8 1/Pa)"},
    {"lubricant", "tau0_mpa", TD_KEY_REAL, OFF(tau0_mpa), 0, 1e4, TD_KEY_MIN_OPEN, NULL, "MPa",
     "Eyring stress tau_0 (Table 1: 10 MPa)"},
    {"lubricant", "newtonian", TD_KEY_BOOL, OFF(newtonian), 0, 1, 0, NULL, "",
     "ignore the Eyring stress: a Newtonian lubricant (the paper: off, Ree-Eyring)"},

    {"model", "mesh_stiffness", TD_KEY_ENUM, OFF(mesh_stiffness), 0, 2, 0, stiffness_choices, "",
     "tooth-pair stiffness model (the paper: ishikawa)"},
    {"model", "mesh_damping_ratio", TD_KEY_REAL, OFF(mesh_damping_ratio), 0, 1, TD_KEY_MAX_OPEN,
     NULL, "", "mesh damping ratio xi of Eq. (12) (the paper: 0.07)"},
    {"model", "film_stiffness", TD_KEY_BOOL, OFF(film_stiffness), 0, 1, 0, NULL, "",
     "oil film normal stiffness in series with the mesh stiffness (Eq. 26)"},
    {"model", "normal_damping", TD_KEY_BOOL, OFF(normal_damping), 0, 1, 0, NULL, "",
     "oil film normal damping in series with the mesh damping (Eq. 27)"},
    {"model", "tangential_damping", TD_KEY_BOOL, OFF(tangential_damping), 0, 1, 0, NULL, "",
     "oil film tangential damping (Eq. 28)"},
    {"model", "mesh_phase_start", TD_KEY_REAL, OFF(mesh_phase_start), 0, 1, TD_KEY_MAX_OPEN, NULL,
     "cycles", "mesh-cycle phase at t = 0 (0 = a tooth pair enters contact at A)"},
    {"model", "film_increment", TD_KEY_REAL, OFF(film_increment), 0, 0.02, 0, NULL, "",
     "oil film stiffness and damping (Eqs. 23-25): 0 for load derivatives (the small-increment limit), or "
     "a relative load increment from 0.001 to 0.02 (the paper's 2 %; larger ones move k_o by more than 2 %)"},
    {"model", "film_displacement", TD_KEY_ENUM, OFF(film_displacement), 0, 1, 0, displacement_choices, "",
     "the film's normal displacement in Eqs. (23)-(24): hertz_mean = the mean film change over the Hertz zone "
     "(MODEL-NOTES item 22); load_weighted = weighted by the load each node carries (the load's work-conjugate "
     "displacement, robust at light loads and in the flooded domain)"},

    {"solver", "rtol", TD_KEY_REAL, OFF(rtol), 1e-14, 1e-2, 0, NULL, "",
     "relative tolerance of the Dormand-Prince 5(4) integrator"},
    {"solver", "atol", TD_KEY_REAL, OFF(atol), 1e-16, 1e-2, 0, NULL, "",
     "absolute tolerance (dimensionless x and v)"},
    {"solver", "periods", TD_KEY_INT, OFF(periods), 1, 1000000, 0, NULL, "mesh periods",
     "mesh periods integrated from rest"},
    {"solver", "samples_per_period", TD_KEY_INT, OFF(samples_per_period), 16, 4096, 0, NULL,
     "samples", "output samples per mesh period, taken from the dense output; at least 16: the steady statistics "
     "are taken from them, and 8 or 4 put the rms 10-17 % off"},
    {"solver", "steady_periods", TD_KEY_INT, OFF(steady_periods), 1, 1000000, 0, NULL,
     "mesh periods", "trailing mesh periods used for steady statistics and period detection"},
    {"solver", "path_positions", TD_KEY_INT, OFF(path_positions), 16, 100000, 0, NULL, "positions",
     "positions along the path of contact A..E for the tooth-pair tables"},
    {"solver", "ehl_nodes", TD_KEY_INT, OFF(ehl_nodes), 33, 16385, 0, NULL, "nodes",
     "EHL grid nodes over the domain (the paper: 961; 241, 481, 1921 ... are fast)"},
    {"solver", "ehl_inlet", TD_KEY_REAL, OFF(ehl_inlet), -100, -1, TD_KEY_MAX_OPEN, NULL, "half-widths",
     "EHL domain inlet in Hertz half-widths (the paper: -4.5; -12 for a fully flooded light load)"},
    {"solver", "ehl_outlet", TD_KEY_REAL, OFF(ehl_outlet), 1, 20, TD_KEY_MIN_OPEN, NULL, "half-widths",
     "EHL domain outlet in Hertz half-widths (the paper: 1.5)"},
    {"solver", "ehl_domain", TD_KEY_ENUM, OFF(ehl_domain), 0, 1, 0, domain_choices, "",
     "EHL domain: paper = ehl_nodes uniform over [ehl_inlet, ehl_outlet] (the paper's [-4.5, 1.5] starves "
     "Table 1's light loads: h_c 4-11 % thin); flooded = that spacing over [-3, 2] (further out for Moes M < 1) "
     "plus a stretched inlet of about 70 cells to -40 half-widths (-40/M for M < 1): h_c within 0.1 % of fully "
     "flooded; ehl_inlet and ehl_outlet are then unused"},
    {"solver", "threads", TD_KEY_INT, OFF(threads), 0, 64, TD_KEY_MIN_OPEN | TD_KEY_AUTO, NULL, "threads",
     "threads for the film table: its steady and transient marches run side by side on 2 or more, one "
     "after the other on 1 (more than 2 changes nothing); auto = 2 on a multi-core machine"},
    {"solver", "cache_max_mb", TD_KEY_REAL, OFF(cache_max_mb), 0, 1e7, TD_KEY_MIN_OPEN | TD_KEY_AUTO, NULL, "MiB",
     "cap of the disk film cache: over it the least recently used tables are removed; auto = "
     "$TRIBODYN_CACHE_MAX_MB, else 512"},
    {"solver", "integrator", TD_KEY_ENUM, OFF(integrator), 0, 2, 0, integrator_choices, "",
     "dynamics integrator: arkode (SUNDIALS, the reference), dp45 (tribodyn's own Dormand-Prince 5(4), "
     "same method and error control, about 4 times faster); auto = dp45"},

    {"output", "format", TD_KEY_ENUM, OFF(output_format), 0, 2, 0, format_choices, "",
     "file format of tribodyn figures (--format overrides it; the explorer's p and P keys write PNG)"},
    {"output", "dpi", TD_KEY_INT, OFF(output_dpi), 72, 600, 0, NULL, "dots per inch",
     "resolution of PNG figures (--dpi overrides it)"},
    {"output", "mouse", TD_KEY_BOOL, OFF(output_mouse), 0, 1, 0, NULL, "",
     "the explorer takes the mouse where the terminal reports it (a click on a tab or a parameter, the wheel "
     "zooms); off leaves it to the terminal, to select text (TRIBODYN_MOUSE=off does the same)"},

    {"oscillator", "enabled", TD_KEY_BOOL, OFF(osc_enabled), 0, 1, 0, NULL, "",
     "use the dimensionless Kahraman-Singh oscillator of this section instead of the gear pair"},
    {"oscillator", "zeta", TD_KEY_REAL, OFF(osc_zeta), 0, 10, 0, NULL, "",
     "damping ratio zeta: the damping term is 2 zeta x' (Kahraman & Singh 1990: 0.05)"},
    {"oscillator", "f_m", TD_KEY_REAL, OFF(osc_f_m), -100, 100, 0, NULL, "",
     "mean (static) force F_m over (backlash x stiffness) (Kahraman & Singh 1990: 0.1)"},
    {"oscillator", "f_a", TD_KEY_REAL, OFF(osc_f_a), 0, 100, 0, NULL, "",
     "amplitude of the constant-amplitude force f_a cos(omega t)"},
    {"oscillator", "f_e", TD_KEY_REAL, OFF(osc_f_e), 0, 100, 0, NULL, "",
     "transmission-error amplitude over the backlash: the force f_e omega^2 sin(omega t)"},
    {"oscillator", "omega", TD_KEY_REAL, OFF(osc_omega), 0, 100, TD_KEY_MIN_OPEN, NULL, "",
     "excitation (mesh) frequency over the natural frequency, Omega"},
};

static const td_param_list_key list_keys[] = {
    {"operating", "ste_harmonics_um", OFF(ste_harmonics_um), OFF(ste_harmonic_count), TD_OSC_MAX_HARMONICS, -1e4,
     1e4, "um", "static transmission error harmonics e_1, e_2, ...: e(t) = e~ sin(w_e t) + sum e_r cos(r w_e t + "
     "phi_r), w_e the mesh frequency; empty = the single e~ sin(w_e t)"},
    {"operating", "ste_phases_deg", OFF(ste_phases_deg), OFF(ste_phase_count), TD_OSC_MAX_HARMONICS, -360, 360, "deg",
     "phases phi_r of the transmission error harmonics; empty = all 0, else one per harmonic"},
    {"oscillator", "stiffness_harmonics", OFF(osc_stiffness_harmonics), OFF(osc_harmonics), TD_OSC_MAX_HARMONICS,
     -1, 1, "", "stiffness harmonics a_1, a_2, ...: k(t) = 1 + sum a_j cos(j omega t + phi_j); empty = constant"},
    {"oscillator", "stiffness_phases_deg", OFF(osc_stiffness_phases_deg), OFF(osc_phases), TD_OSC_MAX_HARMONICS,
     -360, 360, "deg", "phases phi_j of the stiffness harmonics; empty = all 0, else one per harmonic"},
    {"oscillator", "ste_harmonics", OFF(osc_ste_harmonics), OFF(osc_ste_count), TD_OSC_MAX_HARMONICS, -100, 100, "",
     "transmission-error harmonics F_1, F_2, ... over the backlash: the force sum F_r (r omega)^2 cos(r omega t + "
     "phi_r), added to the f_e and f_a terms; empty = none"},
    {"oscillator", "ste_phases_deg", OFF(osc_ste_phases_deg), OFF(osc_ste_phase_count), TD_OSC_MAX_HARMONICS, -360,
     360, "deg", "phases phi_r of the transmission-error harmonics; empty = all 0, else one per harmonic"},
};

const td_param_key *td_param_keys(size_t *count)
{
    if (count)
        *count = sizeof keys / sizeof keys[0];
    return keys;
}

const td_param_key *td_param_find(const char *section, const char *key)
{
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++)
        if (strcmp(keys[i].section, section) == 0 && strcmp(keys[i].key, key) == 0)
            return &keys[i];
    return NULL;
}

void td_params_default(td_params *p)
{
    memset(p, 0, sizeof *p);
    p->teeth_pinion = 61;
    p->teeth_gear = 101;
    p->module_mm = 2.5;
    p->pressure_angle_deg = 20.0;
    p->addendum_coefficient = 1.0;
    p->dedendum_coefficient = 1.25;
    p->root_radius_coefficient = 0.38;
    p->profile_shift_pinion = 0.0;
    p->profile_shift_gear = 0.0;
    p->face_width_mm = 30.0;
    p->reduced_modulus_gpa = 228.0;
    p->poisson_ratio = 0.3;
    p->gear_density_kg_m3 = 7850.0;
    p->inertia_pinion_kg_m2 = 0.0;
    p->inertia_gear_kg_m2 = 0.0;
    p->bore_radius_pinion_mm = 25.0;
    p->bore_radius_gear_mm = 40.0;

    p->torque_pinion_nm = 250.0;
    p->speed_pinion_rpm = 1000.0;
    p->backlash_um = 20.0;
    p->ste_amplitude_um = 30.0;

    p->temperature_k = 313.0;
    p->oil_density_kg_m3 = 870.0;
    p->eta0_pa_s = 0.075;
    p->alpha_per_pa = 2.19e-8;
    p->tau0_mpa = 10.0;
    p->newtonian = false;

    p->mesh_stiffness = TD_STIFFNESS_ISHIKAWA;
    p->mesh_damping_ratio = 0.07;
    p->film_stiffness = false;
    p->normal_damping = false;
    p->tangential_damping = false;
    p->mesh_phase_start = 0.0;
    p->film_increment = 0.0;
    p->film_displacement = TD_FILM_HERTZ_MEAN;

    p->rtol = 1e-8;
    p->atol = 1e-9;
    p->periods = 200;
    p->samples_per_period = 64;
    p->steady_periods = 50;
    p->path_positions = 201;
    p->ehl_nodes = 961;
    p->ehl_inlet = -4.5;
    p->ehl_outlet = 1.5;
    p->ehl_domain = TD_EHL_DOMAIN_PAPER;
    p->threads = 0;
    p->cache_max_mb = 0.0;
    p->integrator = TD_INTEGRATOR_AUTO;
    p->output_format = TD_OUTPUT_PNG;
    p->output_dpi = 150;
    p->output_mouse = true;

    /* Kahraman & Singh's (1990) typical values; off: the gear pair of Table 1 */
    p->osc_enabled = false;
    p->osc_zeta = 0.05;
    p->osc_f_m = 0.1;
    p->osc_f_a = 0.1;
    p->osc_f_e = 0.0;
    p->osc_omega = 0.8;
    p->osc_harmonics = 0;
    p->osc_phases = 0;
    p->osc_ste_count = 0;
    p->osc_ste_phase_count = 0;
}

double td_param_get(const td_params *p, const td_param_key *k)
{
    const char *base = (const char *)p + k->offset;
    switch (k->type) {
    case TD_KEY_INT: return *(const int *)base;
    case TD_KEY_REAL: return *(const double *)base;
    case TD_KEY_BOOL: return *(const bool *)base ? 1.0 : 0.0;
    case TD_KEY_ENUM: return (double)*(const td_stiffness_model *)base;
    }
    return 0.0;
}

void td_param_set(td_params *p, const td_param_key *k, double value)
{
    char *base = (char *)p + k->offset;
    switch (k->type) {
    case TD_KEY_INT: *(int *)base = (int)value; break;
    case TD_KEY_REAL: *(double *)base = value; break;
    case TD_KEY_BOOL: *(bool *)base = value != 0.0; break;
    case TD_KEY_ENUM: *(td_stiffness_model *)base = (td_stiffness_model)(int)value; break;
    }
}

static void format_real(double v, char *buf, size_t size)
{
    /* Shortest of %.15g/%.17g that reads back exactly: presets round-trip. */
    snprintf(buf, size, "%.15g", v);
    if (strtod(buf, NULL) != v)
        snprintf(buf, size, "%.17g", v);
}

void td_param_describe_range(const td_param_key *k, char *buf, size_t size)
{
    char lo[32], hi[32];
    switch (k->type) {
    case TD_KEY_BOOL: snprintf(buf, size, "on or off"); return;
    case TD_KEY_ENUM: {
        size_t used = 0;
        buf[0] = '\0';
        for (const char *const *c = k->choices; *c; c++) {
            int n = snprintf(buf + used, size - used, "%s%s", c == k->choices ? "one of " : ", ", *c);
            if (n < 0 || (size_t)n >= size - used)
                return;
            used += (size_t)n;
        }
        return;
    }
    case TD_KEY_INT:
    case TD_KEY_REAL: break;
    }
    const char *what = k->type == TD_KEY_INT ? "an integer" : "a number";
    const char *autotext = (k->flags & TD_KEY_AUTO) ? " or auto" : "";
    format_real(k->min, lo, sizeof lo);
    format_real(k->max, hi, sizeof hi);
    if (isinf(k->max))
        snprintf(buf, size, "%s %s %s%s", what, (k->flags & TD_KEY_MIN_OPEN) ? ">" : ">=", lo, autotext);
    else
        snprintf(buf, size, "%s in %c%s, %s%c%s", what, (k->flags & TD_KEY_MIN_OPEN) ? '(' : '[', lo,
                 hi, (k->flags & TD_KEY_MAX_OPEN) ? ')' : ']', autotext);
}

td_status td_param_check(const td_param_key *k, double value, td_error *err)
{
    char range[160];
    td_param_describe_range(k, range, sizeof range);
    if (!isfinite(value))
        return td_fail(err, TD_ERR_INVALID, "must be %s", range);
    if ((k->flags & TD_KEY_AUTO) && value == 0.0)
        return TD_OK;
    bool low = (k->flags & TD_KEY_MIN_OPEN) ? value <= k->min : value < k->min;
    bool high = (k->flags & TD_KEY_MAX_OPEN) ? value >= k->max : value > k->max;
    if (k->type == TD_KEY_INT && value != floor(value))
        return td_fail(err, TD_ERR_INVALID, "must be %s", range);
    if (low || high)
        return td_fail(err, TD_ERR_INVALID, "must be %s", range);
    return TD_OK;
}

/* A decimal number: [+-]digits[.digits][(e|E)[+-]digits], at least one digit
 * in the mantissa ("2." and ".5" are numbers, as for strtod). Rejects hex
 * floats, "nan", "inf" and "1,5". A text that stops where more must follow
 * (a sign alone, "2e", "2e+") is incomplete: the sign of a cut-off file or
 * a half-typed value, so its message says so. */
typedef enum { NUMBER_OK, NUMBER_BAD, NUMBER_INCOMPLETE } number_form;

static number_form decimal_form(const char *s)
{
    const char *c = s;
    if (*c == '+' || *c == '-')
        c++;
    int digits = 0;
    while (isdigit((unsigned char)*c)) {
        c++;
        digits++;
    }
    if (*c == '.') {
        c++;
        while (isdigit((unsigned char)*c)) {
            c++;
            digits++;
        }
    }
    if (digits == 0)
        return *c == '\0' && (s[0] == '+' || s[0] == '-') ? NUMBER_INCOMPLETE : NUMBER_BAD;
    if (*c == 'e' || *c == 'E') {
        c++;
        if (*c == '+' || *c == '-')
            c++;
        if (*c == '\0')
            return NUMBER_INCOMPLETE;
        if (!isdigit((unsigned char)*c))
            return NUMBER_BAD;
        while (isdigit((unsigned char)*c))
            c++;
    }
    return *c == '\0' ? NUMBER_OK : NUMBER_BAD;
}

static bool is_decimal_number(const char *s)
{
    return decimal_form(s) == NUMBER_OK;
}

/* "is not a number" or "is an incomplete number", and why, for the message. */
static void number_fault(const char *text, const char **what, const char **hint)
{
    const char *c = text + (text[0] == '+' || text[0] == '-');
    *what = "is not a number";
    *hint = "";
    if (decimal_form(text) == NUMBER_INCOMPLETE) {
        *what = "is an incomplete number";
        *hint = strpbrk(text, "eE") ? " (the exponent after 'e' has no digits)" : " (a sign without digits)";
    } else if (strchr(text, ',')) {
        *hint = " (use a decimal point, not a comma)";
    } else if (c[0] == '0' && (c[1] == 'x' || c[1] == 'X')) {
        *hint = " (hexadecimal is not accepted)";
    }
}

td_status td_parse_decimal(const char *text, double *value, td_error *err)
{
    if (!is_decimal_number(text)) {
        const char *what, *hint;
        number_fault(text, &what, &hint);
        return td_fail(err, TD_ERR_PARSE, "'%s' %s%s", text, what, hint);
    }
    errno = 0;
    double v = strtod(text, NULL);
    if (errno == ERANGE && isinf(v))
        return td_fail(err, TD_ERR_INVALID, "'%s' is too large", text);
    *value = v == 0.0 ? 0.0 : v; /* -0 reads as 0 */
    return TD_OK;
}

static td_status parse_number(const td_param_key *k, const char *text, double *value, td_error *err)
{
    char range[160];
    td_param_describe_range(k, range, sizeof range);
    double v;
    td_error derr;
    td_status st = td_parse_decimal(text, &v, &derr);
    if (st != TD_OK)
        return td_fail(err, st, "%s; expected %s", derr.msg, range);
    if ((k->flags & TD_KEY_AUTO) && v == 0.0)
        return td_fail(err, TD_ERR_INVALID, "0 is not allowed; expected %s", range);
    if (k->type == TD_KEY_INT && v != floor(v))
        return td_fail(err, TD_ERR_INVALID, "'%s' is not an integer; expected %s", text, range);
    st = td_param_check(k, v, err);
    if (st != TD_OK)
        return td_fail(err, st, "%s is out of range; expected %s", text, range);
    *value = v;
    return TD_OK;
}

td_status td_param_parse(const td_param_key *k, const char *text, double *value, td_error *err)
{
    char range[160];
    td_param_describe_range(k, range, sizeof range);
    if (text[0] == '\0')
        return td_fail(err, TD_ERR_PARSE, "the value is empty; expected %s", range);
    switch (k->type) {
    case TD_KEY_BOOL: {
        static const char *const on[] = {"on", "true", "yes", "1"};
        static const char *const off[] = {"off", "false", "no", "0"};
        for (size_t i = 0; i < 4; i++) {
            if (strcasecmp(text, on[i]) == 0) {
                *value = 1.0;
                return TD_OK;
            }
            if (strcasecmp(text, off[i]) == 0) {
                *value = 0.0;
                return TD_OK;
            }
        }
        return td_fail(err, TD_ERR_PARSE, "'%s' is not a switch value; expected on or off", text);
    }
    case TD_KEY_ENUM:
        for (int i = 0; k->choices[i]; i++)
            if (strcasecmp(text, k->choices[i]) == 0) {
                *value = i;
                return TD_OK;
            }
        return td_fail(err, TD_ERR_PARSE, "'%s' is not a known choice; expected %s", text, range);
    case TD_KEY_INT:
    case TD_KEY_REAL:
        if ((k->flags & TD_KEY_AUTO) && strcasecmp(text, "auto") == 0) {
            *value = 0.0;
            return TD_OK;
        }
        return parse_number(k, text, value, err);
    }
    return td_fail(err, TD_ERR_PARSE, "unsupported key type");
}

void td_param_format(const td_params *p, const td_param_key *k, char *buf, size_t size)
{
    double v = td_param_get(p, k);
    switch (k->type) {
    case TD_KEY_BOOL: snprintf(buf, size, "%s", v != 0.0 ? "on" : "off"); return;
    case TD_KEY_ENUM: snprintf(buf, size, "%s", k->choices[(int)v]); return;
    case TD_KEY_INT:
    case TD_KEY_REAL:
        if ((k->flags & TD_KEY_AUTO) && v == 0.0)
            snprintf(buf, size, "auto");
        else if (k->type == TD_KEY_INT)
            snprintf(buf, size, "%d", (int)v);
        else
            format_real(v, buf, size);
        return;
    }
}

td_status td_params_check_relations(const td_params *p, td_error *err)
{
    /* blamed keys get the file and line where they were set (td_preset_validate) */
    if (p->steady_periods > p->periods) {
        td_fail(err, TD_ERR_INVALID,
                "[solver] steady_periods = %d is more than periods = %d; steady statistics "
                "use the last steady_periods of the run, so it must be at most periods",
                p->steady_periods, p->periods);
        td_error_blame(err, "solver.steady_periods");
        return TD_ERR_INVALID;
    }
    if (p->atol > p->rtol) {
        td_fail(err, TD_ERR_INVALID,
                "[solver] atol = %g is larger than rtol = %g; the dimensionless x and v are "
                "of order 1, so atol should be well below rtol",
                p->atol, p->rtol);
        td_error_blame(err, "solver.atol");
        return TD_ERR_INVALID;
    }
    /* each phase list: empty, or one entry per harmonic of its amplitude list */
    const struct {
        int phases, harmonics;
        const char *section, *phase_key, *amp_key;
    } lists[] = {
        {p->osc_phases, p->osc_harmonics, "oscillator", "stiffness_phases_deg", "stiffness_harmonics"},
        {p->osc_ste_phase_count, p->osc_ste_count, "oscillator", "ste_phases_deg", "ste_harmonics"},
        {p->ste_phase_count, p->ste_harmonic_count, "operating", "ste_phases_deg", "ste_harmonics_um"},
    };
    for (size_t i = 0; i < sizeof lists / sizeof lists[0]; i++) {
        if (lists[i].phases == 0 || lists[i].phases == lists[i].harmonics)
            continue;
        td_fail(err, TD_ERR_INVALID,
                "[%s] %s has %d entries but %s has %d; give one phase per harmonic, or leave the phases empty "
                "for all 0",
                lists[i].section, lists[i].phase_key, lists[i].phases, lists[i].amp_key, lists[i].harmonics);
        char blame[64];
        snprintf(blame, sizeof blame, "%s.%s", lists[i].section, lists[i].phase_key);
        td_error_blame(err, blame);
        return TD_ERR_INVALID;
    }
    if (p->film_increment > 0.0 && p->film_increment < TD_FILM_INCREMENT_MIN) {
        const td_param_key *k = td_param_find("model", "film_increment");
        td_fail(err, TD_ERR_INVALID,
                "[model] film_increment = %g: an increment below %g is lost in the EHL solver's tolerance "
                "(relative residual 1e-8) and gives noise; use 0 for the load derivatives, the limit of a "
                "small increment, or an increment from %g to %g",
                p->film_increment, TD_FILM_INCREMENT_MIN, TD_FILM_INCREMENT_MIN, k->max);
        td_error_blame(err, "model.film_increment");
        return TD_ERR_INVALID;
    }
    double sum = 0.0;
    for (int j = 0; j < p->osc_harmonics; j++)
        sum += fabs(p->osc_stiffness_harmonics[j]);
    if (sum >= 1.0) {
        td_fail(err, TD_ERR_INVALID,
                "[oscillator] stiffness_harmonics: the amplitudes add up to %g; k(t) = 1 + sum a_j cos(...) "
                "stays positive only if the sum of |a_j| is below 1",
                sum);
        td_error_blame(err, "oscillator.stiffness_harmonics");
        return TD_ERR_INVALID;
    }
    return TD_OK;
}

/* ---- list keys ---- */

const td_param_list_key *td_param_list_keys(size_t *count)
{
    if (count)
        *count = sizeof list_keys / sizeof list_keys[0];
    return list_keys;
}

const td_param_list_key *td_param_list_find(const char *section, const char *key)
{
    for (size_t i = 0; i < sizeof list_keys / sizeof list_keys[0]; i++)
        if (strcmp(list_keys[i].section, section) == 0 && strcmp(list_keys[i].key, key) == 0)
            return &list_keys[i];
    return NULL;
}

td_status td_param_list_parse(const td_param_list_key *k, const char *text, double *values, int *count,
                              td_error *err)
{
    char lo[32], hi[32];
    format_real(k->min, lo, sizeof lo);
    format_real(k->max, hi, sizeof hi);
    *count = 0;
    const char *c = text;
    while (*c == ' ' || *c == '\t')
        c++;
    if (*c == '\0')
        return TD_OK; /* an empty list */
    int n = 0;
    for (;;) {
        const char *end = strchr(c, ',');
        size_t len = end ? (size_t)(end - c) : strlen(c);
        char item[64];
        while (len > 0 && (*c == ' ' || *c == '\t')) {
            c++;
            len--;
        }
        while (len > 0 && (c[len - 1] == ' ' || c[len - 1] == '\t'))
            len--;
        if (len == 0)
            return td_fail(err, TD_ERR_PARSE, "entry %d is empty; expected comma-separated numbers in [%s, %s]",
                           n + 1, lo, hi);
        if (len >= sizeof item)
            return td_fail(err, TD_ERR_PARSE, "entry %d is too long; expected comma-separated numbers in [%s, %s]",
                           n + 1, lo, hi);
        memcpy(item, c, len);
        item[len] = '\0';
        if (n >= k->max_count)
            return td_fail(err, TD_ERR_INVALID, "more than %d entries; at most %d are allowed", k->max_count,
                           k->max_count);
        if (!is_decimal_number(item)) {
            const char *what, *hint;
            number_fault(item, &what, &hint);
            return td_fail(err, TD_ERR_PARSE, "entry %d, '%s', %s%s; expected comma-separated numbers in [%s, %s]",
                           n + 1, item, what, hint, lo, hi);
        }
        double v = strtod(item, NULL);
        if (v == 0.0)
            v = 0.0;
        if (!isfinite(v) || v < k->min || v > k->max)
            return td_fail(err, TD_ERR_INVALID, "entry %d, %s, is out of range; expected numbers in [%s, %s]", n + 1,
                           item, lo, hi);
        values[n++] = v;
        if (!end)
            break;
        c = end + 1;
    }
    *count = n;
    return TD_OK;
}

void td_param_list_set(td_params *p, const td_param_list_key *k, const double *values, int count)
{
    double *dst = (double *)((char *)p + k->offset);
    int *n = (int *)((char *)p + k->count_offset);
    for (int i = 0; i < count && i < k->max_count; i++)
        dst[i] = values[i];
    *n = count < k->max_count ? count : k->max_count;
}

int td_param_list_get(const td_params *p, const td_param_list_key *k, const double **values)
{
    if (values)
        *values = (const double *)((const char *)p + k->offset);
    return *(const int *)((const char *)p + k->count_offset);
}

void td_param_list_format(const td_params *p, const td_param_list_key *k, char *buf, size_t size)
{
    const double *v;
    int n = td_param_list_get(p, k, &v);
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < n; i++) {
        char num[32];
        format_real(v[i], num, sizeof num);
        int w = snprintf(buf + used, size - used, "%s%s", i ? ", " : "", num);
        if (w < 0 || (size_t)w >= size - used)
            return;
        used += (size_t)w;
    }
}

const char *td_integrator_name(td_integrator i)
{
    if ((int)i < 0 || (int)i > 2)
        return "unknown";
    return integrator_choices[i];
}

const char *td_ehl_domain_name(td_ehl_domain d)
{
    if ((int)d < 0 || (int)d > 1)
        return "unknown";
    return domain_choices[d];
}

const char *td_film_displacement_name(td_film_displacement d)
{
    if ((int)d < 0 || (int)d > 1)
        return "unknown";
    return displacement_choices[d];
}

const char *td_stiffness_model_name(td_stiffness_model m)
{
    if ((int)m < 0 || (int)m >= TD_STIFFNESS_MODELS)
        return "unknown";
    return stiffness_choices[m];
}

const char *td_output_format_name(td_output_format f)
{
    if ((int)f < 0 || (int)f > 2)
        return "unknown";
    return format_choices[f];
}
