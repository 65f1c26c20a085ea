/* tribodyn map's command line, checks and outputs, shared by `tribodyn map`
 * (rows over OpenMP threads) and `tribodyn-mpi map` (rows over MPI ranks):
 * both parse the same options, refuse the same maps and write the same
 * files, so that their outputs are identical. */
#ifndef TD_MAP_JOB_H
#define TD_MAP_JOB_H

#include <limits.h>

#include "cli.h"
#include "td_map.h"

typedef struct {
    td_cli cli;
    td_params p;
    char label[PATH_MAX + 64];
    td_map_spec spec;
    td_map_result m;        /* prepared by map_job_setup: axes, empty rows */
    const char *csv;
    bool allow_long;
    double estimate_s, tables_s;
    int ranks;              /* the processes the rows run on: 1 for tribodyn map, the MPI ranks of tribodyn-mpi */
} map_job;

/* Parses argv, loads the parameters, checks the map (td_map_prepare) and
 * refuses one that would take hours on its cores: `ranks` processes (1 for
 * tribodyn map, the MPI ranks of tribodyn-mpi) of the map's threads each. Returns
 * TD_EXIT_OK, or the exit status after reporting (help: TD_EXIT_OK with
 * *done set). */
int map_job_setup(map_job *j, int argc, char **argv, const char *program, int ranks, bool *done);

/* Writes the CSV and prints the summary or the JSON of the finished map. */
int map_job_output(map_job *j);

void map_job_free(map_job *j);

#endif
