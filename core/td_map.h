/* 2-D parameter maps (docs/model.md section 10.3, Maps): a sweep of key x at
 * each of ny values of key y. A row (one y) is a td_sweep_run over the nx
 * values of x, with continuation along x when asked; it is the unit of
 * work, and it depends on nothing but the parameters and its y value, so
 * rows can be computed in any order, on any thread or machine, with the
 * same result bit for bit. Rows run in parallel (OpenMP, one row per
 * thread, handed out dynamically: rows near chaos cost more). */
#ifndef TD_MAP_H
#define TD_MAP_H

#include "td_sweep.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    char x_name[96], y_name[96];  /* as given: omega_e, f_m, f_e or section.key */
    double x_from, x_to, y_from, y_to;
    int nx, ny;                   /* at least 2 each */
    td_sweep_opts sweep;          /* per row: direction/continuation, periods, samples, lyapunov, compare;
                                   * threads: the map's threads (0: all cores), each row uses one */
} td_map_spec;

/* Continuation up along x, 300 + 100 periods, the rest as td_sweep_opts_default. */
void td_map_spec_default(td_map_spec *s);

/* "up", "down", "both" (continuation), "off" (every cell from x0, v0). */
td_status td_map_continuation_parse(const char *text, td_sweep_opts *o, td_error *err);
const char *td_map_continuation_name(const td_sweep_opts *o);

typedef struct {
    td_map_spec spec;             /* as run (threads resolved) */
    td_sweep_param x, y;
    double *xs, *ys;              /* [nx], [ny] ascending */
    td_sweep_result *rows;        /* [ny]: row j is the sweep of x at ys[j] */
    int rows_done;                /* rows filled (all of them after td_map_run) */
    char model[32];
    double map_ms;
} td_map_result;

/* Checks everything before any work: the keys (numeric, not the same on
 * both axes), the steps, every cell's parameter set, the memory; fills
 * the axes and allocates the rows (empty). */
td_status td_map_prepare(const td_params *p, const td_map_spec *s, td_map_result *m, td_error *err);

/* An estimate of the map's time in seconds on `threads` cores (film tables
 * to build counted from the cache), and of what of it is film tables. */
double td_map_estimate_s(const td_params *p, const td_map_result *m, int threads, td_film_cache *cache,
                         double *tables_s);

/* Row j (0 <= j < ny) into m->rows[j], on the calling thread. */
td_status td_map_row(const td_params *p, td_map_result *m, int j, td_film_cache *cache, const td_progress *progress,
                     td_error *err);

/* td_map_prepare, then every row over spec.sweep.threads threads. On
 * failure or cancellation m holds nothing. */
td_status td_map_run(const td_params *p, const td_map_spec *s, td_film_cache *cache, td_map_result *m,
                     const td_progress *progress, td_error *err);
void td_map_free(td_map_result *m);

/* What a cell holds, by name (the CSV columns and JSON arrays). */
typedef enum {
    TD_MAP_PERIOD,
    TD_MAP_REGIME,              /* td_regime as a number: 0 no impact, 1 single-sided, 2 double-sided */
    TD_MAP_MEAN_X,
    TD_MAP_RMS_X,
    TD_MAP_PP_X,
    TD_MAP_MIN_X,
    TD_MAP_AMPLITUDE,
    TD_MAP_DYNAMIC_FACTOR,
    TD_MAP_SEPARATION,
    TD_MAP_BACK_CONTACT,
    TD_MAP_LYAPUNOV,            /* NaN unless asked */
    TD_MAP_VALID,               /* 1 valid, 0 not physical, -1 failed */
    TD_MAP_DELTA_PP_PERCENT,    /* with compare: the model minus conventional */
    TD_MAP_DELTA_MEAN_X,
    TD_MAP_REGIME_CHANGED,
    TD_MAP_QUANTITIES
} td_map_quantity;

const char *td_map_quantity_name(td_map_quantity q);

/* The branch of row j in direction d (TD_SWEEP_UP or TD_SWEEP_DOWN), NULL if the map has none. */
const td_sweep_branch *td_map_branch(const td_map_result *m, int j, td_sweep_direction d);

/* Cell (ix, iy) of quantity q in direction d; NaN where there is none
 * (a failed cell, lyapunov not asked, a delta without compare). */
double td_map_cell(const td_map_result *m, td_map_quantity q, td_sweep_direction d, int iy, int ix);

/* Both directions ran with continuation and differ at the cell (period or
 * regime, or first-harmonic amplitudes more than 5 % apart): hysteresis. */
bool td_map_hysteresis(const td_map_result *m, int iy, int ix);
int td_map_hysteresis_cells(const td_map_result *m);

/* CSV in long format, written atomically: a header comment with the keys,
 * units and options, then one row per direction and cell: direction, ix,
 * iy, x, y, the quantities by name, hysteresis (1/0), validity (quoted). */
td_status td_map_write_csv(const char *path, const td_map_result *m, const char *title, td_error *err);

#ifdef __cplusplus
}
#endif

#endif
