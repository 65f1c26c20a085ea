/* tribodyn map: 2-D parameter maps on this machine, rows over the threads. */
#include "commands.h"
#include "map_job.h"
#include "td_film_cache.h"

int cmd_map(int argc, char **argv)
{
    map_job j;
    bool done;
    int rc = map_job_setup(&j, argc, argv, "tribodyn", 1, &done);
    if (rc != TD_EXIT_OK || done)
        return rc;
    cli_progress_state ps = {0};
    td_progress progress = {cli_progress, &ps};
    td_film_cache *cache = cli_film_cache(&j.cli, 0, &j.p);
    if (!cache) {
        map_job_free(&j);
        return TD_EXIT_FAIL;
    }
    td_map_free(&j.m); /* td_map_run prepares it again, from the same spec */
    td_error err;
    td_status st = td_map_run(&j.p, &j.spec, cache, &j.m, &progress, &err);
    cli_progress_done(&ps);
    td_film_cache_free(cache);
    if (st != TD_OK) {
        cli_error(&j.cli, "%s", err.msg);
        return TD_EXIT_FAIL;
    }
    rc = map_job_output(&j);
    map_job_free(&j);
    return rc;
}
