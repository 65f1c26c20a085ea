/* The paper's study at one operating point, computed once for the figure
 * set and the explorer: the five models (conventional, film stiffness,
 * normal damping, tangential damping, enhanced: Figs 6, 10-13) with the
 * film table they share (Figs 7-9), and the conventional mesh cycle of each
 * stiffness model for comparison. Plain data: render/ reads it. */
#ifndef TD_STUDY_H
#define TD_STUDY_H

#include "td_map.h"
#include "td_pipeline.h"
#include "td_spectrum.h"
#include "td_sweep.h"

#define TD_STUDY_MODELS 5

typedef struct {
    td_params params;                     /* the operating point, switches as given */
    td_model model[TD_STUDY_MODELS];      /* conventional, stiffness, normal, tangential, enhanced */
    td_run_result run[TD_STUDY_MODELS];
    td_model stiffness[TD_STIFFNESS_MODELS]; /* conventional model of each stiffness model (not run) */
    int built, ran, stiffness_built;      /* how many of each are valid (for freeing) */
    /* beyond the paper (with_analysis): a frequency sweep of the
     * conventional model up and down, the spectrum of its steady DTE, a
     * basin map where the two sweep directions differ most */
    bool has_analysis;
    td_sweep_result sweep;
    td_spectrum spectrum;
    td_basin basin;
    double basin_omega_e;                 /* where the basin map was taken */
    /* beyond the paper (with the compare part): the enhanced model swept
     * over the same omega_e range against the conventional model
     * (td_sweep compare), for the film's effect on the frequency response */
    bool has_compare;
    td_sweep_result compare;
    /* beyond the paper (with the map part): a coarse 2-D map of the
     * conventional model over omega_e and f_m around the operating point,
     * continuation up and down along omega_e (regimes, amplitude,
     * hysteresis); map_x, map_y: the operating point's omega_e and f_m */
    bool has_map;
    td_map_result map;
    double map_x, map_y;
    /* where each part came from: TD_FILM_BUILT (computed now, and stored
     * when the cache has a directory) or TD_FILM_DISK (td_study_cache.h);
     * cache_note: why a cached part was not used or kept, "" if nothing */
    td_film_origin sweep_origin, basin_origin, compare_origin, map_origin;
    char cache_note[512];
    double study_ms;
} td_study;

/* The analysis part's settings: omega_e from 0.2 to 1.6 in 100 values,
 * 150 + 50 periods; the basin on 24 x 16 initial states, 120 + 30 periods. */
#define TD_STUDY_SWEEP_FROM 0.2
#define TD_STUDY_SWEEP_TO 1.6
#define TD_STUDY_SWEEP_STEPS 100

/* The options of the study's omega_e sweeps (the figures' and the
 * explorer's B): 150 + 50 mesh periods a value, up and down with
 * continuation, on p's threads. */
void td_study_sweep_opts(td_sweep_opts *so, const td_params *p);

/* The compare part: TD_STUDY_COMPARE_STEPS values over the same range, up
 * and down, 150 + 50 periods, each value one film table (cached): fewer
 * values than the conventional sweep because every one costs a film table. */
#define TD_STUDY_COMPARE_STEPS 29

/* What of the study beyond the five models to compute. */
typedef struct {
    bool analysis;       /* the conventional sweep, the spectrum, the basin */
    bool compare;        /* the enhanced model's sweep against the conventional */
    int compare_steps;   /* values of it; 0: TD_STUDY_COMPARE_STEPS */
    bool map;            /* the map over omega_e and f_m (TD_STUDY_MAP_*) */
} td_study_parts;

/* The map part: omega_e over the sweep's range in TD_STUDY_MAP_NX values,
 * f_m from TD_STUDY_MAP_FM_LO to TD_STUDY_MAP_FM_HI times the operating
 * point's in TD_STUDY_MAP_NY rows, the conventional model, continuation
 * up and down, 150 + 50 periods a cell: 480 cells in each direction,
 * about 3.7 s of CPU (under 2 s on two idle cores). */
#define TD_STUDY_MAP_NX 40
#define TD_STUDY_MAP_NY 12
#define TD_STUDY_MAP_FM_LO 0.25
#define TD_STUDY_MAP_FM_HI 2.5

/* The model names, in the order of td_study.model. */
const char *td_study_model_name(int i);

/* Builds and runs everything; the film table comes from cache (may be
 * NULL: built once and shared). The sweep, the basin, the compare sweep
 * and the map are read from cache's directory when a sound file for their
 * key is there, else computed and stored (td_study_cache.h); a cache
 * without a directory, or none, computes them. The runs sample at least 256 points per
 * mesh period (smooth phase planes; the dynamics is that of p). On failure
 * s holds nothing. */
td_status td_study_run(td_study *s, const td_params *p, td_film_cache *cache, bool with_analysis,
                       const td_progress *progress, td_error *err);
/* The same with the parts chosen one by one (td_study_run: with_analysis
 * computes all three parts). */
td_status td_study_run_parts(td_study *s, const td_params *p, td_film_cache *cache, const td_study_parts *parts,
                             const td_progress *progress, td_error *err);
void td_study_free(td_study *s);

#endif
