#include "cli.h"

#include "td_film_cache.h"

#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

void cli_error(const td_cli *cli, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "tribodyn %s: ", cli && cli->command ? cli->command : "");
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

bool cli_is_option(const char *arg, const char *name)
{
    size_t n = strlen(name);
    return strncmp(arg, "--", 2) == 0 && strncmp(arg + 2, name, n) == 0 &&
           (arg[2 + n] == '\0' || arg[2 + n] == '=');
}

const char *cli_option_value(const td_cli *cli, int argc, char **argv, int *i)
{
    const char *eq = strchr(argv[*i], '=');
    if (eq)
        return eq + 1;
    if (*i + 1 >= argc) {
        cli_error(cli, "%s needs a value (see tribodyn %s --help)", argv[*i], cli->command);
        return NULL;
    }
    return argv[++*i];
}

/* 1: argv[*i] was a shared option (consumed with its value), 0: not one,
 * -1: a usage error, reported */
static int common_option(td_cli *cli, int argc, char **argv, int *i)
{
    const char *a = argv[*i];
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
        cli->help = true;
        return 1;
    }
    if (strcmp(a, "--json") == 0) {
        cli->json = true;
        return 1;
    }
    if (strcmp(a, "--no-cache") == 0) {
        cli->no_cache = true;
        return 1;
    }
    if (cli_is_option(a, "preset")) {
        const char *v = cli_option_value(cli, argc, argv, i);
        if (!v)
            return -1;
        cli->preset = v;
        return 1;
    }
    if (cli_is_option(a, "set")) {
        const char *v = cli_option_value(cli, argc, argv, i);
        if (!v)
            return -1;
        if (cli->nsets >= TD_CLI_MAX_SETS) {
            cli_error(cli, "too many --set options (at most %d)", TD_CLI_MAX_SETS);
            return -1;
        }
        cli->sets[cli->nsets++] = v;
        return 1;
    }
    return 0;
}

int cli_parse(td_cli *cli, int argc, char **argv, const cli_option *opts)
{
    for (int i = 1; i < argc; i++) {
        int c = common_option(cli, argc, argv, &i);
        if (c < 0)
            return TD_EXIT_USAGE;
        if (c > 0)
            continue;
        const cli_option *o = opts;
        /* a flag matches only itself: --lyapunov=off must not turn it on */
        while (o->name && !(o->flag ? strncmp(argv[i], "--", 2) == 0 && strcmp(argv[i] + 2, o->name) == 0
                                    : cli_is_option(argv[i], o->name)))
            o++;
        if (!o->name) {
            cli_error(cli, "unknown option '%s' (see tribodyn %s --help)", argv[i], cli->command);
            return TD_EXIT_USAGE;
        }
        if (o->flag) {
            *o->flag = true;
        } else if (!(*o->value = cli_option_value(cli, argc, argv, &i))) {
            return TD_EXIT_USAGE;
        }
    }
    return TD_EXIT_OK;
}

const char *cli_resolve_preset(const char *arg, char *buf, size_t size)
{
    struct stat st;
    if (stat(arg, &st) == 0 || strchr(arg, '/'))
        return arg;
    const char *dir = getenv("TRIBODYN_PRESETS");
    if (!dir || !dir[0])
        dir = TD_SOURCE_DIR "/presets";
    size_t n = strlen(arg);
    bool has_ext = n > 4 && strcmp(arg + n - 4, ".ini") == 0;
    snprintf(buf, size, "%s/%s%s", dir, arg, has_ext ? "" : ".ini");
    if (stat(buf, &st) == 0)
        return buf;
    return arg; /* let the loader report the original name */
}

int cli_load_params(const td_cli *cli, td_params *p, char *label, size_t label_size)
{
    td_preset_origin origin;
    if (td_preset_origin_init(&origin) != TD_OK) {
        cli_error(cli, "out of memory");
        return TD_EXIT_FAIL;
    }
    td_error err;
    td_error_clear(&err);
    td_status st = TD_OK;
    if (cli->preset) {
        char buf[1024];
        const char *path = cli_resolve_preset(cli->preset, buf, sizeof buf);
        st = td_preset_load(path, p, &origin, &err);
        snprintf(label, label_size, "%s", path);
    } else {
        td_params_default(p);
        snprintf(label, label_size, "built-in Table 1 defaults");
    }
    for (int i = 0; st == TD_OK && i < cli->nsets; i++)
        st = td_preset_apply_set(p, cli->sets[i], &origin, &err);
    if (st == TD_OK)
        st = td_preset_validate(p, &origin, &err);
    td_preset_origin_free(&origin);
    if (st != TD_OK) {
        cli_error(cli, "%s", err.msg);
        return TD_EXIT_FAIL;
    }
    return TD_EXIT_OK;
}

bool cli_parse_int(const td_cli *cli, const char *opt, const char *text, int lo, int hi, int *out)
{
    char *end;
    long v = strtol(text, &end, 10);
    if (end == text || *end != '\0' || v < lo || v > hi) {
        cli_error(cli, "%s %s: expected an integer in [%d, %d]", opt, text, lo, hi);
        return false;
    }
    *out = (int)v;
    return true;
}

/* Set by the signal handler, read by the work on every thread (the progress
 * callback on the sweeps' OpenMP threads, the figure set's two threads): a
 * lock-free atomic, which a handler may store to (C11 7.14.1.1) and other
 * threads may read; a volatile sig_atomic_t is safe for the handler's own
 * thread only. */
_Static_assert(ATOMIC_INT_LOCK_FREE == 2, "atomic_int is lock-free");
static atomic_int interrupted;

static void on_interrupt(int sig)
{
    atomic_store(&interrupted, 1);
    signal(sig, SIG_DFL); /* a second one ends the program at once */
}

/* Ctrl-C, a batch system's cancel or time limit (Slurm sends SIGTERM before
 * SIGKILL) and a closed SSH session all stop the work the same way: the
 * files being written are finished or removed, none is left half-written. */
void cli_install_interrupt(void)
{
    signal(SIGINT, on_interrupt);
    signal(SIGTERM, on_interrupt);
    signal(SIGHUP, on_interrupt);
}

const atomic_int *cli_interrupt_flag(void)
{
    return &interrupted;
}

bool cli_interrupted(void)
{
    return atomic_load(&interrupted) != 0;
}


int cli_progress(void *user, double fraction, const char *what)
{
    cli_progress_state *s = user;
    if (atomic_load(&interrupted))
        return 1;
    if (!s || !isatty(STDERR_FILENO))
        return 0;
    double t = td_now_ms();
    if (s->start_ms == 0.0)
        s->start_ms = t;
    if (t - s->start_ms < 1000.0 || t - s->last_ms < 100.0)
        return 0;
    s->last_ms = t;
    s->shown = true;
    fprintf(stderr, "\r\033[K%s %3d%%", what, (int)(100.0 * fraction + 0.5));
    fflush(stderr);
    return 0;
}

void cli_progress_done(cli_progress_state *s)
{
    if (s->shown) {
        fputs("\r\033[K", stderr);
        fflush(stderr);
    }
    s->shown = false;
}

struct td_film_cache *cli_film_cache(const td_cli *cli, int tables)
{
    return td_film_cache_create(cli->no_cache ? "" : NULL, tables);
}
