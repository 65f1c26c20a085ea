/* Sweeps of one preset key with continuation, and basins of attraction
 * (docs/model.md section 10).
 *
 * A sweep sets the key to n values from `from` to `to` (ascending), builds
 * the model at each value, and integrates each for transient_periods mesh
 * periods and then sampled_periods with samples: per value the Poincare
 * set, period, steady statistics, impact regime, first-harmonic amplitude,
 * dynamic factor, separation and back-contact fractions, and the largest
 * Lyapunov exponent when asked. With continuation each value starts from
 * the end state of the previous one in its direction (up: ascending, down:
 * descending), so that a branch of solutions is followed and the jumps of
 * a multi-valued response show up as hysteresis between the directions.
 *
 * Parallelism (OpenMP): the values of one direction depend on each other
 * only through the start state, so with continuation the directions run
 * side by side; without it every value starts from (x0, v0) and the values
 * run in parallel (and both directions are the same: computed once).
 * Results do not depend on the number of threads. The progress callback
 * is called by one thread at a time (from any of them).
 *
 * Plain data for plotting: every array runs over the values, in the order
 * of values[] for both directions; poincare_x[i * points + j] is the j-th
 * Poincare point of value i. */
#ifndef TD_SWEEP_H
#define TD_SWEEP_H

#include "td_analysis.h"
#include "td_film_cache.h"
#include "td_pipeline.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum { TD_SWEEP_UP = 1, TD_SWEEP_DOWN = 2, TD_SWEEP_BOTH = 3 } td_sweep_direction;

typedef enum {
    TD_SWEEP_KEY = 0,      /* a numeric preset key "section.key" */
    TD_SWEEP_OMEGA_E,      /* the frequency ratio: sets the pinion speed (or oscillator.omega) */
    TD_SWEEP_F_M,          /* the mean force: sets the pinion torque (or oscillator.f_m) */
    TD_SWEEP_F_E           /* the STE amplitude over the backlash: sets ste_amplitude_um (or oscillator.f_e) */
} td_sweep_kind;

/* What --param names, resolved against a parameter set. */
typedef struct {
    char name[96];               /* as given */
    td_sweep_kind kind;
    const td_param_key *key;     /* the preset key that is set (for a derived name, the one it maps to) */
    double per_unit;             /* derived: key value per unit of the derived quantity at the base point */
    char label[96];              /* for axes: "operating.speed_pinion_rpm [rpm]", "omega_e" */
} td_sweep_param;

/* What a sweep compares its model with (docs/model.md section 10.3). */
typedef enum {
    TD_SWEEP_COMPARE_NONE = 0,
    TD_SWEEP_COMPARE_CONVENTIONAL /* the same sweep of the model without its oil-film terms */
} td_sweep_compare;

typedef struct {
    td_sweep_direction direction;
    bool continuation;
    int transient_periods;       /* before the sampled window (300 in the benchmark) */
    int sampled_periods;         /* analysed, with samples; also the Poincare points per value */
    int samples_per_period;      /* 0: the preset's [solver] samples_per_period */
    bool lyapunov;               /* the largest exponent over sampled_periods from the transient's end */
    int threads;                 /* 0: all cores */
    double x0, v0;               /* start of the first value (of every value without continuation) */
    td_sweep_compare compare;    /* also sweep the conventional model, and the differences */
} td_sweep_opts;

/* Both directions, continuation, 300 + 100 periods, the preset's samples,
 * no Lyapunov, all cores, from rest, no comparison. */
void td_sweep_opts_default(td_sweep_opts *o);

typedef struct {
    int *period;                 /* 1 .. TD_MAX_PERIOD, 0 none found */
    td_regime *regime;
    double *mean_x, *rms_x, *pp_x, *min_x, *max_x;
    double *amplitude;           /* first-harmonic amplitude of x at the excitation frequency (order 1) */
    double *dynamic_factor;      /* max mesh force / F_m */
    double *separation_fraction, *back_contact_fraction;
    double *lyapunov;            /* largest exponent per unit dimensionless time; NaN unless asked */
    double *poincare_x, *poincare_v; /* [n * points] */
    double *x_start, *v_start;   /* the state each value started from */
    long *steps;                 /* integrator steps of the value (transient + sampled) */
    int *settling;               /* td_settling_poincare of the value's Poincare points (transient and
                                  * sampled), lag its period (1 if none): mesh periods from the value's
                                  * start state; -1 = not settled */
    /* per value: 1 valid; 0 computed but not physical (td_model_validity); -1 the computation failed (an
     * integrator failure or a result that is not finite: its numbers are NaN, its period 0, and with
     * continuation the next value starts from (x0, v0) again). validity[i]: why, "" when valid */
    signed char *valid;
    char (*validity)[TD_VALIDITY_MAX];
} td_sweep_branch;

/* The film's effect at each value of a compared sweep: the model minus the
 * conventional model, both in the same direction. */
typedef struct {
    double *pp_x_percent;        /* 100 (pp_x / pp_x_conventional - 1); NaN if pp_x_conventional is 0 */
    double *mean_x;              /* mean_x - mean_x_conventional */
    double *settling_periods;    /* settling - settling_conventional; NaN if either did not settle */
    bool *regime_changed;        /* the period or the impact regime differ */
} td_sweep_delta;

typedef struct {
    td_sweep_param param;
    td_sweep_opts opts;          /* as run (samples_per_period and threads resolved) */
    int n;
    double *values;              /* [n] ascending */
    double *omega_e, *f_m, *f_e, *f_a; /* [n] the dimensionless groups of the model at each value */
    int points;                  /* Poincare points per value = sampled_periods */
    bool has_up, has_down;
    td_sweep_branch up, down;
    char model[32];              /* td_model_name of the swept models */
    /* with opts.compare: the conventional model swept at the same values
     * with the same options, each direction from the same first start
     * state (x0, v0) and then continued along its own branch; and the
     * differences, direction by direction */
    bool has_compare;
    char compare_model[32];      /* td_model_name of the compared models ("conventional") */
    td_sweep_branch compare_up, compare_down;
    td_sweep_delta delta_up, delta_down;
    double sweep_ms;
} td_sweep_result;

/* Resolves a --param name against p: a numeric key "section.key" (not an
 * on/off switch, a choice or a list, not an [output] key, of [solver] only
 * the numerics (rtol, atol, path_positions, the EHL grid) and not the keys
 * the sweep sets itself, and of the part of the model in use: [oscillator]
 * keys only with the oscillator on, gear keys only with it off, a key that
 * reaches the motion only through the film only with a film term on), or
 * omega_e, f_m, f_e. Errors name what works. */
td_status td_sweep_resolve(const td_params *p, const char *name, td_sweep_param *out, td_error *err);

/* p with the swept quantity set to `value`, checked (range, relations,
 * geometry; a derived quantity mapped to its key exactly). */
td_status td_sweep_params_at(const td_params *p, const td_sweep_param *sp, double value, td_params *out,
                             td_error *err);

/* The whole sweep: every value is checked before anything is computed.
 * Film tables (a film switch on) come from cache (may be NULL), one per
 * value (the compared conventional model needs none) when the swept key
 * changes the film (the speed, the load); they are not kept once the
 * value's model is built. With opts.compare the conventional model runs
 * beside the model as separate tasks: its arrays are those of a sweep of
 * the conventional model alone, bit for bit, and neither depends on the
 * threads. The progress fraction runs once from 0 to 1 over the builds
 * and the runs together, the builds weighed by an estimate of their cost
 * (a table to build, one in the cache); its text names the film table
 * being built. On failure or cancellation r holds nothing. */
td_status td_sweep_run(const td_params *p, const char *param, double from, double to, int steps,
                       const td_sweep_opts *o, td_film_cache *cache, td_sweep_result *r,
                       const td_progress *progress, td_error *err);
void td_sweep_free(td_sweep_result *r);

/* Values whose computation failed (valid -1) in any branch of r. */
int td_sweep_failed(const td_sweep_result *r);

/* The differences of model branch m against conventional branch c over n
 * values (d's arrays allocated here; td_sweep_delta_free). false: out of
 * memory. */
bool td_sweep_delta_make(const td_sweep_branch *m, const td_sweep_branch *c, int n, td_sweep_delta *d);
void td_sweep_delta_free(td_sweep_delta *d);

const char *td_sweep_direction_name(td_sweep_direction d);
/* "conventional" -> TD_SWEEP_COMPARE_CONVENTIONAL; TD_ERR_INVALID otherwise, naming what is valid. */
td_status td_sweep_compare_parse(const char *text, td_sweep_compare *c, td_error *err);
/* "up", "down", "both"; TD_ERR_INVALID otherwise. */
td_status td_sweep_direction_parse(const char *text, td_sweep_direction *d, td_error *err);

/* The range of values over which the two directions differ (the
 * multi-valued band a continuation sweep can see): the first and last
 * value where the first-harmonic amplitudes differ by more than rel_tol of
 * the larger. false if they never do, or a direction is missing. */
bool td_sweep_hysteresis(const td_sweep_result *r, double rel_tol, double *lo, double *hi);

/* CSV, written atomically: one row per direction and value (direction,
 * index, value, omega_e, f_m, f_e, period, regime, mean_x, rms_x, pp_x,
 * min_x, max_x, amplitude_1, dynamic_factor, separation_fraction,
 * back_contact_fraction, lyapunov, x_start, v_start, steps,
 * settling_periods; compared: the conventional model's period, regime,
 * mean_x, rms_x, pp_x, min_x, max_x, amplitude_1, settling_periods as
 * <quantity>_conventional and delta_pp_x_percent_<model>,
 * delta_mean_x_<model>, delta_settling_periods_<model>,
 * regime_changed_<model> (1 or 0); last valid (1, 0 not physical, -1
 * failed) and validity (quoted), and compared valid_conventional and
 * validity_conventional); and the
 * Poincare points, one row each (direction, index, value, point, x, v). */
td_status td_sweep_write_csv(const char *path, const td_sweep_result *r, const char *title, td_error *err);
td_status td_sweep_write_poincare_csv(const char *path, const td_sweep_result *r, const char *title,
                                      td_error *err);

/* ---- basins of attraction ----
 *
 * A grid of initial states (x0, v0) at t = 0, each integrated for
 * transient_periods and then sampled_periods; the Poincare sequence of the
 * sampled periods gives the attractor: a period-p orbit (p <= TD_MAX_PERIOD)
 * or, if none is found, "aperiodic" (chaotic or not yet settled). Two cells
 * reach the same periodic attractor when the periods agree and a point of
 * one orbit is within `tolerance` (in x and v) of a point of the other; the
 * aperiodic cells share one attractor. Ids are assigned in the order the
 * attractors are first met scanning the grid row by row, so the map does
 * not depend on the threads. */
#define TD_BASIN_MAX_ORBIT TD_MAX_PERIOD

typedef struct {
    int nx, nv;                  /* grid size (at least 2 each) */
    double x_min, x_max, v_min, v_max;
    int transient_periods, sampled_periods;
    double tolerance;            /* matching distance (and period detection tolerance) */
    int threads;                 /* 0: all cores */
} td_basin_opts;

/* 41 x 41 over x in [-2, 3], v in [-1.5, 1.5]; 200 + 40 periods; 1e-3. */
void td_basin_opts_default(td_basin_opts *o);

typedef struct {
    int period;                  /* 0: aperiodic */
    int points;                  /* orbit points stored: period, or TD_BASIN_MAX_ORBIT for aperiodic */
    double px[TD_BASIN_MAX_ORBIT], pv[TD_BASIN_MAX_ORBIT];
    double x_min, x_max;         /* range of the Poincare x of its first cell's sampled periods */
    int cells;                   /* grid cells that reach it */
    int first_cell;              /* index (j * nx + i) of the first cell that reached it */
} td_attractor;

typedef struct {
    int nx, nv;
    double *x0, *v0;             /* [nx], [nv] grid coordinates */
    int *id;                     /* [nv * nx] attractor of (x0[i], v0[j]) at [j * nx + i] */
    int attractors;
    td_attractor *attractor;     /* [attractors] */
    double basin_ms;
} td_basin;

td_status td_basin_run(const td_model *m, const td_basin_opts *o, td_basin *b, const td_progress *progress,
                       td_error *err);
void td_basin_free(td_basin *b);

/* CSV: x0, v0, attractor per cell, the attractors in comment lines. */
td_status td_basin_write_csv(const char *path, const td_basin *b, const char *title, td_error *err);

#ifdef __cplusplus
}
#endif

#endif
