/* The parameter set: every input of the model, with its unit in its name.
 *
 * Defaults are the paper's Table 1 plus the readings of what the paper leaves
 * implicit (docs/model.md). One key table describes every field (preset
 * section and key, type, valid range, unit, help); the preset reader/writer,
 * the --set overrides, the explorer's parameter pane and the shell's
 * completion of the keys are driven by it, and tests/test_guide.c holds the
 * guide's (hand-written) preset reference to it. */
#ifndef TD_PARAMS_H
#define TD_PARAMS_H

#include <stdbool.h>
#include <stddef.h>

#include "td_status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TD_PRESET_VERSION 1

typedef enum {
    TD_STIFFNESS_ISHIKAWA = 0,
    TD_STIFFNESS_ISO6336 = 1,
    TD_STIFFNESS_POTENTIAL = 2
} td_stiffness_model;

#define TD_STIFFNESS_MODELS 3

typedef enum {
    TD_INTEGRATOR_AUTO = 0,   /* DP45 (ARKODE only when asked for) */
    TD_INTEGRATOR_ARKODE = 1, /* SUNDIALS ARKODE ERKStep, the reference */
    TD_INTEGRATOR_DP45 = 2    /* tribodyn's own Dormand-Prince 5(4) for this 2-variable system */
} td_integrator;

/* [solver] ehl_domain: the EHL grid of the film table and of tribodyn ehl */
typedef enum {
    TD_EHL_DOMAIN_PAPER = 0,  /* uniform over [ehl_inlet, ehl_outlet], the paper's [-4.5, 1.5] */
    TD_EHL_DOMAIN_FLOODED = 1 /* uniform over [-3, max(2, 1.2 + 0.7/M)], a stretched inlet to -40 max(1, 1/M),
                               * M the lightest contact's Moes load (td_ehl_opts_flooded) */
} td_ehl_domain;

/* [model] film_displacement: the film's normal displacement of Eqs. (23)-(24) */
typedef enum {
    TD_FILM_HERTZ_MEAN = 0,   /* the mean film change over the Hertz zone (MODEL-NOTES item 22) */
    TD_FILM_LOAD_WEIGHTED = 1 /* weighted by the load each node carries: the load's work-conjugate displacement */
} td_film_displacement;

/* [output] format of the figures (tribodyn figures, the explorer's P key) */
typedef enum { TD_OUTPUT_PNG = 0, TD_OUTPUT_SVG = 1, TD_OUTPUT_PDF = 2 } td_output_format;


/* Most stiffness or transmission-error harmonics of a list key. */
#define TD_OSC_MAX_HARMONICS 16

typedef struct {
    /* [gear] */
    int teeth_pinion;
    int teeth_gear;
    double module_mm;
    double pressure_angle_deg;
    double addendum_coefficient;   /* tip height / module */
    double dedendum_coefficient;   /* basic rack dedendum h_fP / module */
    double root_radius_coefficient;/* basic rack tip radius rho_fP / module */
    double profile_shift_pinion;   /* x1 */
    double profile_shift_gear;     /* x2 */
    double face_width_mm;
    double reduced_modulus_gpa;    /* E' = E/(1 - nu^2) for two equal steels */
    double poisson_ratio;
    double gear_density_kg_m3;     /* tooth material */
    double inertia_pinion_kg_m2;   /* 0 = solid disk at the pitch radius */
    double inertia_gear_kg_m2;     /* 0 = solid disk at the pitch radius */
    double bore_radius_pinion_mm;  /* inner rim radius, for the fillet-foundation term */
    double bore_radius_gear_mm;

    /* [operating] */
    double torque_pinion_nm;
    double speed_pinion_rpm;
    double backlash_um;            /* b: HALF the clearance along the LOA */
    double ste_amplitude_um;       /* e~: amplitude of e(t) = e~ sin(w_e t) */
    int ste_harmonic_count;        /* entries of ste_harmonics_um (0: e~ sin(w_e t) alone) */
    double ste_harmonics_um[TD_OSC_MAX_HARMONICS]; /* e_r: e(t) += sum_r e_r cos(r w_e t + phi_r) */
    int ste_phase_count;           /* entries of ste_phases_deg (0: all phases 0) */
    double ste_phases_deg[TD_OSC_MAX_HARMONICS];   /* phi_r, degrees */

    /* [lubricant] */
    double temperature_k;          /* fixes eta0 only: the model is isothermal */
    double oil_density_kg_m3;      /* rho_0 */
    double eta0_pa_s;
    double alpha_per_pa;
    double tau0_mpa;
    bool newtonian;                /* Eyring stress taken as infinite */

    /* [model] */
    td_stiffness_model mesh_stiffness;
    double mesh_damping_ratio;     /* xi of Eq. (12) */
    bool film_stiffness;
    bool normal_damping;
    bool tangential_damping;
    double mesh_phase_start;       /* mesh-cycle phase at t = 0, in cycles */
    double film_increment;         /* relative load increment for k_o, c_no, c_to */

    /* [solver] */
    double rtol;
    double atol;
    int periods;                   /* mesh periods integrated */
    int samples_per_period;        /* dense-output samples per mesh period */
    int steady_periods;            /* trailing mesh periods used for steady statistics */
    int path_positions;            /* positions along the path of contact A..E */
    int ehl_nodes;                 /* EHL grid nodes (the paper: 961) */
    double ehl_inlet;              /* EHL domain start, in Hertz half-widths (the paper: -4.5) */
    double ehl_outlet;             /* EHL domain end (the paper: 1.5) */
    td_ehl_domain ehl_domain;      /* the paper's domain or a flooded one */
    td_film_displacement film_displacement; /* how Eqs. (23)-(24) average the film change */
    int threads;                   /* worker threads for the film table; 0 = one per core (at most 2) */
    double cache_max_mb;           /* disk film cache cap; 0 = $TRIBODYN_CACHE_MAX_MB, else 512 */
    td_integrator integrator;      /* which integrator runs the dynamics */

    /* [output] defaults of the figure options (--format, --dpi override them) */
    td_output_format output_format;
    int output_dpi;                /* PNG resolution */
    bool output_mouse;             /* the explorer takes the mouse (clicks, wheel) */

    /* [oscillator] the dimensionless Kahraman-Singh form, used instead of the
     * gear sections when enabled: x'' + 2 zeta x' + k(t) f(x) = f_m
     * + f_e omega^2 sin(omega t) + f_a cos(omega t), with
     * k(t) = 1 + sum_j a_j cos(j omega t + phi_j), j = 1, 2, ... */
    bool osc_enabled;
    double osc_zeta;
    double osc_f_m;
    double osc_f_a;                /* constant-amplitude force f_a cos(omega t) */
    double osc_f_e;                /* STE form f_e omega^2 sin(omega t) */
    double osc_omega;              /* excitation (mesh) frequency / natural frequency */
    int osc_harmonics;             /* entries of osc_stiffness_harmonics (0: constant stiffness) */
    double osc_stiffness_harmonics[TD_OSC_MAX_HARMONICS];   /* a_j */
    int osc_phases;                /* entries of osc_stiffness_phases_deg (0: all phases 0) */
    double osc_stiffness_phases_deg[TD_OSC_MAX_HARMONICS];  /* phi_j, degrees */
    /* transmission-error harmonics: the force sum_r F_r (r omega)^2 cos(r omega t + phi_r),
     * in addition to the f_e and f_a terms (the same convention as [operating] ste_harmonics_um) */
    int osc_ste_count;             /* entries of osc_ste_harmonics (0: none) */
    double osc_ste_harmonics[TD_OSC_MAX_HARMONICS];       /* F_r */
    int osc_ste_phase_count;       /* entries of osc_ste_phases_deg (0: all phases 0) */
    double osc_ste_phases_deg[TD_OSC_MAX_HARMONICS];        /* phi_r, degrees */
} td_params;

typedef enum { TD_KEY_INT, TD_KEY_REAL, TD_KEY_BOOL, TD_KEY_ENUM } td_key_type;

enum {
    TD_KEY_MIN_OPEN = 1u << 0, /* the minimum itself is not allowed */
    TD_KEY_MAX_OPEN = 1u << 1, /* the maximum itself is not allowed */
    TD_KEY_AUTO = 1u << 2      /* "auto" is accepted and stored as 0 */
};

typedef struct {
    const char *section;
    const char *key;
    td_key_type type;
    size_t offset;
    double min, max;
    unsigned flags;
    const char *const *choices; /* NULL-terminated, for TD_KEY_ENUM */
    const char *unit;
    const char *help;
} td_param_key;

/* A key whose value is a comma-separated list of numbers (empty allowed):
 * the stiffness and transmission-error harmonics and their phases. Kept out of the scalar
 * table so that everything driven by it (the explorer's pane, --param of a
 * sweep) keeps reading plain numbers. The values are a double array at
 * `offset`, their count an int at `count_offset`. */
typedef struct {
    const char *section;
    const char *key;
    size_t offset, count_offset;
    int max_count;
    double min, max;            /* range of every element (closed) */
    const char *unit;
    const char *help;
} td_param_list_key;

/* The list keys, in preset order (each after the scalar keys of its section). */
const td_param_list_key *td_param_list_keys(size_t *count);
const td_param_list_key *td_param_list_find(const char *section, const char *key);

/* Parses "a, b, c" (or an empty text: no entries) for a list key: strict
 * numbers as td_param_parse, each in range, at most max_count of them. */
td_status td_param_list_parse(const td_param_list_key *k, const char *text, double *values, int *count,
                              td_error *err);
void td_param_list_set(td_params *p, const td_param_list_key *k, const double *values, int count);
/* The entries of the list in p; returns their count. */
int td_param_list_get(const td_params *p, const td_param_list_key *k, const double **values);
/* "a, b, c" as it would appear in a preset (round-trips exactly). */
void td_param_list_format(const td_params *p, const td_param_list_key *k, char *buf, size_t size);

/* [model] film_increment: 0 (the load derivatives) or a relative load
 * increment in [TD_FILM_INCREMENT_MIN, the key's maximum]. Below the
 * minimum the increment is lost in the EHL solver's tolerance; the maximum
 * (0.02, the paper's 2 %) is where the first-order error of the increment
 * still keeps k_o within 2 % of the derivatives' (Table 1, 961 nodes: 1.9 %
 * at worst; 0.03 gives 5 %, 0.5 gives 48 %). docs/model.md, section 6. */
#define TD_FILM_INCREMENT_MIN 1e-3

/* The key table, in preset order; *count receives its length. */
const td_param_key *td_param_keys(size_t *count);

/* The key named "section.key" (or NULL). */
const td_param_key *td_param_find(const char *section, const char *key);

void td_params_default(td_params *p);

/* Reads or writes the field a key describes as a double (ints, bools and
 * enums are converted). */
double td_param_get(const td_params *p, const td_param_key *k);
void td_param_set(td_params *p, const td_param_key *k, double value);

/* Checks value against the key's type and range. On failure fills err with
 * "must be ..." (no key name: the caller adds the context). */
td_status td_param_check(const td_param_key *k, double value, td_error *err);

/* Text of the valid range, e.g. "a number > 0" or "an integer in [5, 10000]". */
void td_param_describe_range(const td_param_key *k, char *buf, size_t size);

/* Parses text for a key (number, integer, on/off, choice, "auto"); strict:
 * no trailing characters, no NaN or infinity, no hexadecimal, decimal point
 * only. Range is checked too. */
td_status td_param_parse(const td_param_key *k, const char *text, double *value, td_error *err);

/* A number as presets write it, also for command-line options: decimal
 * only ([+-]digits[.digits][e[+-]digits], "2." and ".5" included), all of
 * the text, finite; -0 reads as 0. The message says why not ("'2e' is an
 * incomplete number (...)", "'0x10' is not a number (hexadecimal ...)",
 * "'1e400' is too large"): TD_ERR_PARSE, or TD_ERR_INVALID if too large. */
td_status td_parse_decimal(const char *text, double *value, td_error *err);

/* Formats the field's value as it would appear in a preset. */
void td_param_format(const td_params *p, const td_param_key *k, char *buf, size_t size);

/* Checks the relations between fields that no single range captures
 * (steady periods within periods, ...). Geometry is checked by td_gear_init. */
td_status td_params_check_relations(const td_params *p, td_error *err);

const char *td_stiffness_model_name(td_stiffness_model m);
const char *td_integrator_name(td_integrator i);
const char *td_ehl_domain_name(td_ehl_domain d);
const char *td_film_displacement_name(td_film_displacement d);
/* "png", "svg", "pdf" */
const char *td_output_format_name(td_output_format f);

#ifdef __cplusplus
}
#endif

#endif
