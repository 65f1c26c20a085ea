/* What every command shares: --preset and --set, loading and validating the
 * parameter set, messages on stderr, the progress line and Ctrl-C. */
#ifndef TD_CLI_H
#define TD_CLI_H

#include <stdatomic.h>
#include <stdbool.h>

#include "td_params.h"
#include "td_preset.h"

/* Exit statuses of the command-line contract. */
enum { TD_EXIT_OK = 0, TD_EXIT_FAIL = 1, TD_EXIT_USAGE = 2 };

#define TD_CLI_MAX_SETS 128

typedef struct {
    const char *command;     /* for messages: "run", "bench", ... */
    const char *preset;      /* --preset, NULL = the Table 1 defaults */
    const char *sets[TD_CLI_MAX_SETS];
    int nsets;
    bool json;
    bool help;
    bool no_cache;           /* --no-cache: the film table is neither read from nor written to disk */
} td_cli;

/* An option of one command: "--name VALUE" or "--name=VALUE" stores VALUE
 * in *value (the last one given wins); a flag, "--name" exactly, sets *flag. */
typedef struct {
    const char *name;
    const char **value;
    bool *flag;
} cli_option;

/* Parses the whole command line: the shared options (--preset, --set,
 * --json, --no-cache, --help) and `opts`, ended by a NULL name. Anything
 * else is a usage error pointing to the command's --help. Returns
 * TD_EXIT_OK, or TD_EXIT_USAGE after reporting. */
int cli_parse(td_cli *cli, int argc, char **argv, const cli_option *opts);

/* The value of option argv[*i]: "--opt=value" or "--opt value". Reports a
 * usage error and returns NULL if it is missing. */
const char *cli_option_value(const td_cli *cli, int argc, char **argv, int *i);

/* Does argv[i] name option `name` (as "--name" or "--name=...")? */
bool cli_is_option(const char *arg, const char *name);

/* Loads the preset (or defaults), applies --set, validates. Reports errors
 * and returns TD_EXIT_FAIL, else TD_EXIT_OK. */
int cli_load_params(const td_cli *cli, td_params *p, char *preset_label, size_t label_size);

/* Resolves a preset argument: an existing path, or NAME / NAME.ini in the
 * presets directory ($TRIBODYN_PRESETS, else the source tree's presets/). */
const char *cli_resolve_preset(const char *arg, char *buf, size_t size);

/* The film-table cache for this command: `tables` kept in memory plus the
 * user's disk cache (no disk with --no-cache). NULL only when out of memory. */
struct td_film_cache *cli_film_cache(const td_cli *cli, int tables);

/* "tribodyn <command>: message" on stderr. */
void cli_error(const td_cli *cli, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Parses a positive integer option value; reports and returns false if bad. */
bool cli_parse_int(const td_cli *cli, const char *opt, const char *text, int lo, int hi, int *out);

/* Progress on stderr when it is a terminal, after the work has taken a
 * second; after cli_install_interrupt, SIGINT (Ctrl-C), SIGTERM and SIGHUP
 * make the callback ask for cancellation (a second signal ends the
 * program at once). */
typedef struct {
    double start_ms, last_ms;
    bool shown;
} cli_progress_state;

void cli_install_interrupt(void);
bool cli_interrupted(void);
/* The flag itself, for work on other threads to poll. */
const atomic_int *cli_interrupt_flag(void);
int cli_progress(void *user, double fraction, const char *what);
void cli_progress_done(cli_progress_state *s);

#endif
