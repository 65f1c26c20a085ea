/* tribodyn bench: timings of the hot paths, one line each. */
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "json.h"
#include "td_bench.h"

static void usage(void)
{
    puts("usage: tribodyn bench [--runs N] [--only NAME] [--json]\n"
         "\n"
         "Times the hot paths (after one warm-up run) and prints the median of N runs\n"
         "(default 11). Benchmarks:");
    for (const char *const *n = td_bench_names(); *n; n++)
        printf("  %s\n", *n);
}

int cmd_bench(int argc, char **argv)
{
    td_cli cli = {.command = "bench"};
    int runs = 11;
    const char *only = NULL, *runs_text = NULL;
    const cli_option opts[] = {{"runs", &runs_text, NULL, CLI_VALUE}, {"only", &only, NULL, CLI_VALUE}, {0}};
    if (cli_parse(&cli, argc, argv, opts) != TD_EXIT_OK)
        return TD_EXIT_USAGE;
    if (cli.help) {
        usage();
        return TD_EXIT_OK;
    }
    if (runs_text && !cli_parse_int(&cli, "--runs", runs_text, 1, 100000, &runs))
        return TD_EXIT_USAGE;
    if (cli.preset || cli.nsets)
        cli_error(&cli, "note: benchmarks always use the Table 1 case; --preset/--set are ignored");
    /* checked before the first byte of JSON: a usage error leaves stdout empty */
    bool known = !only;
    for (const char *const *n = td_bench_names(); *n && !known; n++)
        known = strcmp(only, *n) == 0;
    if (!known) {
        cli_error(&cli, "no benchmark named '%s' (see tribodyn bench --help)", only);
        return TD_EXIT_USAGE;
    }
    td_json j;
    if (cli.json) {
        json_init(&j, stdout);
        json_begin_object(&j);
        json_key(&j, "benchmarks");
        json_begin_array(&j);
    }
    for (const char *const *n = td_bench_names(); *n; n++) {
        if (only && strcmp(only, *n) != 0)
            continue;
        td_bench_result r;
        td_error err;
        if (td_bench_run(*n, runs, &r, &err) != TD_OK) {
            cli_error(&cli, "%s: %s", *n, err.msg);
            return TD_EXIT_FAIL;
        }
        if (cli.json) {
            json_begin_object(&j);
            json_kv_string(&j, "name", r.name);
            json_kv_number(&j, "median_ms", r.median_ms);
            json_kv_number(&j, "min_ms", r.min_ms);
            json_kv_number(&j, "max_ms", r.max_ms);
            json_kv_int(&j, "runs", r.runs);
            json_kv_string(&j, "what", r.what);
            json_kv_string(&j, "detail", r.detail);
            json_end_object(&j);
        } else {
            printf("%-24s median %9.3f ms  (min %.3f, max %.3f, %d runs)  %s%s%s\n", r.name,
                   r.median_ms, r.min_ms, r.max_ms, r.runs, r.what, r.detail[0] ? "; " : "", r.detail);
            fflush(stdout);
        }
    }
    if (cli.json) {
        json_end_array(&j);
        json_end_object(&j);
        json_finish(&j);
    }
    return TD_EXIT_OK;
}
