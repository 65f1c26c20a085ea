/* The pipeline from a parameter set to a dynamic response:
 * params -> gear geometry -> tooth-pair table along the path (mesh
 * stiffness, load sharing) -> oil film table (with a film switch on, from
 * the cache) -> scaling and mesh-cycle coefficients -> integration ->
 * steady-state analysis.
 * A td_model is plain data that render/ and app/ read; they never recompute
 * physics. */
#ifndef TD_PIPELINE_H
#define TD_PIPELINE_H

#include "td_analysis.h"
#include "td_cycle.h"
#include "td_dynamics.h"
#include "td_film_cache.h"
#include "td_gear.h"
#include "td_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TD_CYCLE_NODES 512
#define TD_OSCILLATOR_NODES 1024

typedef struct {
    td_params params;
    td_gear gear;
    td_path path;          /* tooth-pair table, stiffness model of params */
    td_scaling scaling;
    td_cycle cycle;        /* coefficients of the model the switches select */
    bool has_film;         /* the oil-film table (when a film switch is on) */
    td_film_table film;
    td_film_origin film_origin;
    char film_note[512];   /* why the disk cache was not used, if it was not */
    double build_ms;
} td_model;

/* Physically possible, as far as the gear pair can tell (docs/model.md,
 * "Validity"): the teeth deflect by at most TD_DEFLECTION_MAX_FRACTION of
 * the thinner tooth's thickness at its pitch circle (beyond it no gear
 * material is elastic, and Eq. (7)'s linear mesh stiffness describes
 * nothing), and the DTE is no larger than that thickness. */
#define TD_DEFLECTION_MAX_FRACTION 0.05
#define TD_VALIDITY_MAX 384

typedef struct {
    td_record rec;
    td_steady steady;
    bool valid;                       /* td_model_validity of the steady window */
    char validity[TD_VALIDITY_MAX];   /* why not, when !valid; else empty */
} td_run_result;

/* Name of the model the three switches select: conventional, stiffness,
 * normal, tangential, enhanced, or "custom" for other combinations;
 * "oscillator" when [oscillator] enabled = on. */
const char *td_model_name(const td_params *p);

/* Sets the three switches from a model name; TD_ERR_INVALID for an unknown name. */
td_status td_model_select(td_params *p, const char *name, td_error *err);

/* Builds the model p selects. With [oscillator] enabled the scaling and the
 * cycle are the dimensionless oscillator's (td_scaling_oscillator,
 * td_cycle_oscillator) and the film switches are ignored. A film switch on needs the oil-film table:
 * taken from `cache` (memory, then disk, else built and stored there), or
 * built without one when cache is NULL. */
td_status td_model_build(td_model *m, const td_params *p, td_film_cache *cache, const td_progress *progress,
                         td_error *err);
void td_model_free(td_model *m);

/* Whether a response whose x (the DTE over b) spans [min_x, max_x] is
 * physically possible for the gear pair of m; when not, why (with the
 * numbers, in um and mm) in `why`. Always true for the oscillator, which has
 * no teeth. */
bool td_model_validity(const td_model *m, double min_x, double max_x, char *why, size_t size);

/* Adds to the message of a failed integration or analysis (a solver
 * error, a response that is not finite) the preset key most likely
 * responsible (td_scaling_suspect) and blames it. */
void td_model_blame(const td_model *m, td_error *err);

/* Integrates from rest over params.periods and analyses the steady window.
 * A failure of the integration or a result that is not finite is an error
 * (td_model_blame names the key), never a result. */
td_status td_model_run(const td_model *m, td_run_result *r, const td_progress *progress, td_error *err);
void td_run_result_free(td_run_result *r);

#ifdef __cplusplus
}
#endif

#endif
