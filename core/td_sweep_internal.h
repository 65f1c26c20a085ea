/* What sweeps (td_sweep.c) and basins (td_basin.c) share: many independent
 * runs spread over the cores (OpenMP), one progress report for them all.
 * Private to core/. */
#ifndef TD_SWEEP_INTERNAL_H
#define TD_SWEEP_INTERNAL_H

#include <pthread.h>

#include "td_params.h"
#include "td_status.h"
#include "td_sweep.h"

typedef struct {
    const td_progress *user;
    long total, done;        /* in mesh periods; done is updated atomically */
    int cancel;              /* atomically */
    const char *what;
    double shown;            /* the largest fraction reported (under lock) */
    /* the user's callback and the first error, one thread at a time: a
     * pthread mutex, not an omp critical, because the explorer runs sweeps
     * on its worker thread, and an omp critical in a parallel region that
     * thread starts crashes LLVM's libomp under ThreadSanitizer (Archer;
     * the tsan preset); libgomp's critical is a mutex just the same */
    pthread_mutex_t lock;
} shared_progress;

typedef struct {
    shared_progress *sh;
    long units;              /* of the run in progress */
} run_progress;

/* The progress callback of one run (user: its run_progress): adds the
 * run's fraction to what is done, reports to the user's callback one
 * thread at a time, and cancels every run once it asks to stop. */
int sweep_on_run_progress(void *user, double fraction, const char *what);
/* A run of `units` mesh periods is done. */
void sweep_add_done(shared_progress *sh, long units);
/* The cores OpenMP would use (1 without OpenMP). */
int sweep_cores(void);
/* The integrator a run uses: ARKODE when asked for, else DP45. */
td_integrator sweep_integrator(const td_params *p);

/* A branch's arrays for n values of `points` Poincare points each, in
 * the one block layout td_sweep_free frees (false: out of memory, b
 * empty); and its release. */
bool sweep_branch_alloc(td_sweep_branch *b, int n, int points);
void sweep_branch_free(td_sweep_branch *b);
/* A delta's arrays for n values (uninitialised; td_sweep_delta_free). */
bool sweep_delta_alloc(td_sweep_delta *d, int n);

#endif
