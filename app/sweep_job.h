/* tribodyn sweep's command line, checks and outputs, shared by `tribodyn
 * sweep` and `tribodyn-mpi sweep`: the same options, checks and files; only
 * the computation (td_sweep_run, or its distribution over MPI ranks) is
 * the caller's. */
#ifndef TD_SWEEP_JOB_H
#define TD_SWEEP_JOB_H

#include <stdbool.h>

#include "cli.h"
#include "td_sweep.h"

typedef struct sweep_runner sweep_runner;

struct sweep_runner {
    /* td_sweep_run's arguments and contract */
    td_status (*run)(sweep_runner *self, const td_params *p, const char *param, double from, double to, int steps,
                     const td_sweep_opts *o, td_film_cache *cache, td_sweep_result *r, const td_progress *progress,
                     td_error *err);
    void *user;
    bool quiet;       /* this process prints and writes nothing (an MPI rank other than 0) */
    bool reported;    /* set by run: its failure was reported already (or by another rank) */
    int exit_status;  /* set by run with a failure: the exit status, 0 for TD_EXIT_FAIL */
};

/* The texts of the options a sweep and a map share: --transient,
 * --sampled, --samples, --threads, --x0, --v0 (NULL: not given). */
typedef struct {
    const char *transient, *sampled, *samples, *threads, *x0, *v0;
} sweep_run_texts;

/* Reads the texts given into o; false after reporting a usage error. */
bool sweep_run_texts_parse(const td_cli *cli, const sweep_run_texts *t, td_sweep_opts *o);

/* tribodyn sweep with argv (argv[0] the command name); runner NULL:
 * td_sweep_run on this machine's threads. Returns the exit status. */
int sweep_command(int argc, char **argv, sweep_runner *runner);

#endif
