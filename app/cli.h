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
 * in *value (given twice, or with an empty value, is a usage error); a
 * flag, "--name" exactly, sets *flag (twice is the same as once). */
typedef enum { CLI_VALUE = 0, CLI_OUTPUT, CLI_INPUT } cli_role;

typedef struct {
    const char *name;
    const char **value;
    bool *flag;
    cli_role role;   /* a file the command writes or reads: checked before any work */
} cli_option;

/* Parses the whole command line: the shared options (--preset, --set,
 * --json, --no-cache, --help) and `opts`, ended by a NULL name. Anything
 * else is a usage error pointing to the command's --help. Returns
 * TD_EXIT_OK, or TD_EXIT_USAGE after reporting. */
int cli_parse(td_cli *cli, int argc, char **argv, const cli_option *opts);

/* Refuses (usage error, reported) an output that is also an input of the
 * command (the preset, an option with role CLI_INPUT, stdout redirected
 * into the preset) or the same file as another output: compared by device
 * and inode, so that a link or another spelling of the name is caught.
 * cli_parse calls it for its options; a command that writes files of its
 * own naming (figures) calls it with those. Character devices (/dev/null)
 * may be given twice. */
int cli_check_files(const td_cli *cli, const cli_option *opts, const char *const *extra, int nextra);

/* The value of option argv[*i]: "--opt=value" or "--opt value". Reports a
 * usage error and returns NULL if it is missing or empty. */
const char *cli_option_value(const td_cli *cli, int argc, char **argv, int *i);

/* Does argv[i] name option `name` (as "--name" or "--name=...")? */
bool cli_is_option(const char *arg, const char *name);

/* Loads the preset (or defaults), applies --set, validates. Reports errors
 * and returns TD_EXIT_FAIL, else TD_EXIT_OK. */
int cli_load_params(const td_cli *cli, td_params *p, char *preset_label, size_t label_size);

/* Longest directory or file name the preset search handles. */
#define CLI_PATH_MAX 4096
/* Most directories in the preset search path. */
#define CLI_PRESET_DIRS 4

/* The directories searched for a preset by name, in order: $TRIBODYN_PRESETS
 * (when set), $XDG_CONFIG_HOME/tribodyn/presets (default
 * ~/.config/tribodyn/presets), the installed share/tribodyn/presets found
 * beside the running binary (from the build tree: the source tree's
 * presets/), then ".". Returns how many (at most max). */
int cli_preset_dirs(char dirs[][CLI_PATH_MAX], int max);

/* Resolves a preset argument: a name with a '/' is a path, used as given;
 * else NAME.ini or NAME in the first directory of cli_preset_dirs that has
 * it. Not found: arg itself, for the loader to report. */
const char *cli_resolve_preset(const char *arg, char *buf, size_t size);

/* The film-table cache for this command: `tables` kept in memory plus the
 * user's disk cache (no disk with --no-cache), capped by p's cache_max_mb
 * (p may be NULL: the default). NULL after reporting why (out of memory, a
 * cache directory name too long to use). */
struct td_film_cache *cli_film_cache(const td_cli *cli, int tables, const td_params *p);

/* A command's stdout is its result: a write that failed there (a full
 * disk, a closed descriptor) fails the command, however well it computed;
 * a reader that went away (EPIPE) needs no message. Flushes and closes
 * stdout; returns rc, or TD_EXIT_FAIL after "PROGRAM: cannot write ...". */
int cli_finish_stdout(const char *program, int rc);

/* A descriptor 0-2 that the caller closed is held by a read-only
 * /dev/null: no file opened later can take it (the summary meant for
 * stdout would land in a CSV), and writing to it fails as it should. */
void cli_hold_closed_stdio(void);

/* "tribodyn <command>: message" on stderr. */
void cli_error(const td_cli *cli, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* A number option value, strict as in presets (td_parse_decimal); reports
 * and returns false if bad. */
bool cli_parse_number(const td_cli *cli, const char *opt, const char *text, double *out);

/* Parses an integer option value in [lo, hi]; reports and returns false if bad. */
bool cli_parse_int(const td_cli *cli, const char *opt, const char *text, int lo, int hi, int *out);

/* Progress on stderr when it is a terminal, after the work has taken a
 * second; after cli_install_interrupt, SIGINT (Ctrl-C), SIGTERM and SIGHUP
 * make the callback ask for cancellation (a second signal ends the
 * program at once, removing the temporary files). */
typedef struct {
    double start_ms, last_ms;
    bool shown;
} cli_progress_state;

void cli_install_interrupt(void);
bool cli_interrupted(void);
/* The signal that interrupted the command (0: none); it exits 128 + it. */
int cli_interrupt_signal(void);
/* The flag itself, for work on other threads to poll. */
const atomic_int *cli_interrupt_flag(void);
int cli_progress(void *user, double fraction, const char *what);
void cli_progress_done(cli_progress_state *s);

#endif
