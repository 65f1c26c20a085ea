#include "cli.h"

#include "td_atomic.h"
#include "td_film_cache.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

enum { CLI_MAX_OPTIONS = 64 }; /* of one command; sweep has 17 */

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
    const char *v = eq ? eq + 1 : *i + 1 < argc ? argv[*i + 1] : NULL;
    if (!v) {
        cli_error(cli, "%s needs a value (see tribodyn %s --help)", argv[*i], cli->command);
        return NULL;
    }
    /* no option takes an empty value: "--csv=" or "--periods ''" is a
     * slip (an unset shell variable), not a file or number named "" */
    if (!v[0]) {
        cli_error(cli, "%.*s needs a value, and the one given is empty (see tribodyn %s --help)",
                  eq ? (int)(eq - argv[*i]) : (int)strlen(argv[*i]), argv[*i], cli->command);
        return NULL;
    }
    if (!eq)
        ++*i;
    return v;
}

/* An option with a value names one thing (a file, a model, a count): given
 * twice, which one was meant is a guess, so it is a usage error; the
 * earlier one is shown. --set is the one option meant to repeat. A flag
 * given twice means what it means once. */
static bool given_once(const td_cli *cli, const char *name, const char *earlier, const char *now)
{
    if (!earlier)
        return true;
    cli_error(cli, "--%s is given twice (--%s %s, then --%s %s); give it once", name, name, earlier, name, now);
    return false;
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
        if (!v || !given_once(cli, "preset", cli->preset, v))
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
    /* the value each option got on this command line, to refuse a second:
     * a command may have put a default in *value beforehand */
    const char *given[CLI_MAX_OPTIONS] = {NULL};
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
        size_t k = (size_t)(o - opts);
        if (k >= CLI_MAX_OPTIONS) {
            cli_error(cli, "internal error: more than %d options", CLI_MAX_OPTIONS);
            return TD_EXIT_USAGE;
        }
        if (o->flag) {
            *o->flag = true;
            continue;
        }
        const char *v = cli_option_value(cli, argc, argv, &i);
        if (!v || !given_once(cli, o->name, given[k], v))
            return TD_EXIT_USAGE;
        given[k] = *o->value = v;
    }
    return cli->help ? TD_EXIT_OK : cli_check_files(cli, opts, NULL, 0);
}

typedef struct {
    const char *label;  /* "--csv", "the preset", ... */
    const char *path;
    td_file_id id;
    bool known, device;
} named_file;

static named_file name_file(const char *label, const char *path)
{
    named_file f = {label, path, {0}, false, false};
    f.known = td_file_identify(path, &f.id);
    struct stat st;
    f.device = stat(path, &st) == 0 && S_ISCHR(st.st_mode);
    return f;
}

int cli_check_files(const td_cli *cli, const cli_option *opts, const char *const *extra, int nextra)
{
    enum { MAX_FILES = 16 };
    named_file in[MAX_FILES], out[MAX_FILES + 1];
    int nin = 0, nout = 0;
    char buf[4096];
    if (cli->preset)
        in[nin++] = name_file("--preset", cli_resolve_preset(cli->preset, buf, sizeof buf));
    for (const cli_option *o = opts; o && o->name && nin < MAX_FILES && nout < MAX_FILES; o++)
        if (o->value && *o->value && o->role != CLI_VALUE) {
            named_file f = name_file(o->name, *o->value);
            if (o->role == CLI_INPUT)
                in[nin++] = f;
            else
                out[nout++] = f;
        }
    struct stat so;
    bool stdout_file = fstat(STDOUT_FILENO, &so) == 0 && S_ISREG(so.st_mode);
    for (int k = 0; k < nin; k++) {
        if (stdout_file && in[k].known && in[k].id.exists && in[k].id.dev == so.st_dev && in[k].id.ino == so.st_ino) {
            cli_error(cli, "stdout is redirected into %s, the file given to %s: the shell has already emptied it; "
                           "redirect the output elsewhere", in[k].path, in[k].label);
            return TD_EXIT_USAGE;
        }
        for (int e = 0; e < nextra; e++) {
            named_file f = name_file("output", extra[e]);
            if (in[k].known && f.known && td_file_id_same(&in[k].id, &f.id)) {
                cli_error(cli, "%s %s would be overwritten by the output %s; give another file or --out",
                          in[k].label, in[k].path, extra[e]);
                return TD_EXIT_USAGE;
            }
        }
    }
    for (int a = 0; a < nout; a++) {
        for (int k = 0; k < nin; k++)
            if (out[a].known && in[k].known && !out[a].device && td_file_id_same(&out[a].id, &in[k].id)) {
                cli_error(cli, "--%s %s is the file given to %s: writing it would replace that input; give "
                               "another file name", out[a].label, out[a].path, in[k].label);
                return TD_EXIT_USAGE;
            }
        for (int b = 0; b < a; b++)
            if (out[a].known && out[b].known && !out[a].device && td_file_id_same(&out[a].id, &out[b].id)) {
                cli_error(cli, "--%s %s and --%s %s are the same file: one output would replace the other; "
                               "give each its own file", out[b].label, out[b].path, out[a].label, out[a].path);
                return TD_EXIT_USAGE;
            }
    }
    return TD_EXIT_OK;
}

/* The directory of the running binary (/proc/self/exe), without the name;
 * false if it cannot be read. */
static bool exe_dir(char *buf, size_t size)
{
    ssize_t n = readlink("/proc/self/exe", buf, size - 1);
    if (n <= 0 || (size_t)n >= size - 1)
        return false;
    buf[n] = '\0';
    char *slash = strrchr(buf, '/');
    if (!slash)
        return false;
    *slash = '\0';
    return true;
}

static bool is_dir(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

/* dirs[*n] = the formatted name, when there is room and it fits */
static void add_dir(char dirs[][CLI_PATH_MAX], int *n, int max, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static void add_dir(char dirs[][CLI_PATH_MAX], int *n, int max, const char *fmt, ...)
{
    if (*n >= max)
        return;
    va_list ap;
    va_start(ap, fmt);
    int len = vsnprintf(dirs[*n], CLI_PATH_MAX, fmt, ap);
    va_end(ap);
    if (len > 0 && len < CLI_PATH_MAX)
        ++*n;
}

int cli_preset_dirs(char dirs[][CLI_PATH_MAX], int max)
{
    int n = 0;
    const char *env = getenv("TRIBODYN_PRESETS");
    if (env && env[0])
        add_dir(dirs, &n, max, "%s", env);
    const char *xdg = getenv("XDG_CONFIG_HOME");
    const char *home = getenv("HOME");
    /* the XDG base directory rule: a relative XDG_CONFIG_HOME is ignored */
    if (xdg && xdg[0] == '/')
        add_dir(dirs, &n, max, "%s/tribodyn/presets", xdg);
    else if (home && home[0])
        add_dir(dirs, &n, max, "%s/.config/tribodyn/presets", home);
    /* installed: share/tribodyn/presets beside the binary's bin/ (so that an
     * unpacked package works wherever it is); from the build tree, the source
     * tree's presets/ */
    char exe[CLI_PATH_MAX];
    char installed[CLI_PATH_MAX + 64];
    bool have_installed = false;
    if (exe_dir(exe, sizeof exe)) {
        int len = snprintf(installed, sizeof installed, "%s/%s/tribodyn/presets", exe, TD_BIN_TO_DATADIR);
        have_installed = len > 0 && (size_t)len < sizeof installed && is_dir(installed);
    }
    add_dir(dirs, &n, max, "%s", have_installed ? installed : TD_SOURCE_DIR "/presets");
    add_dir(dirs, &n, max, ".");
    return n;
}

const char *cli_resolve_preset(const char *arg, char *buf, size_t size)
{
    /* a path is used as given */
    if (strchr(arg, '/'))
        return arg;
    size_t n = strlen(arg);
    bool has_ext = n > 4 && strcmp(arg + n - 4, ".ini") == 0;
    char dirs[CLI_PRESET_DIRS][CLI_PATH_MAX];
    int nd = cli_preset_dirs(dirs, CLI_PRESET_DIRS);
    struct stat st;
    for (int d = 0; d < nd; d++)
        for (int ext = has_ext ? 0 : 1; ext >= 0; ext--) {
            /* NAME.ini first, then NAME as it is (a file without the suffix) */
            int len = snprintf(buf, size, "%s/%s%s", dirs[d], arg, ext ? ".ini" : "");
            if (len > 0 && (size_t)len < size && stat(buf, &st) == 0 && !S_ISDIR(st.st_mode))
                return buf;
        }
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
        char buf[PATH_MAX];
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

bool cli_parse_number(const td_cli *cli, const char *opt, const char *text, double *out)
{
    td_error err;
    if (td_parse_decimal(text, out, &err) != TD_OK) {
        cli_error(cli, "%s %s: %s; expected a number", opt, text, err.msg);
        return false;
    }
    return true;
}

bool cli_parse_int(const td_cli *cli, const char *opt, const char *text, int lo, int hi, int *out)
{
    char *end;
    long v = strtol(text, &end, 10);
    /* strtol skips leading blanks: " 5" would pass where "5 " does not */
    bool digits = (text[0] >= '0' && text[0] <= '9') ||
                  ((text[0] == '-' || text[0] == '+') && text[1] >= '0' && text[1] <= '9');
    if (!digits || *end != '\0' || v < lo || v > hi) {
        cli_error(cli, "%s %s: expected an integer in [%d, %d]", opt, text, lo, hi);
        return false;
    }
    *out = (int)v;
    return true;
}

/* The first signal's number, 0 until one came. Set by the signal handler,
 * read by the work on every thread (the progress callback on the sweeps'
 * OpenMP threads, the figure set's two threads, the writer): a lock-free
 * atomic, which a handler may store to (C11 7.14.1.1) and other threads may
 * read; a volatile sig_atomic_t is safe for the handler's own thread only. */
_Static_assert(ATOMIC_INT_LOCK_FREE == 2, "atomic_int is lock-free");
static atomic_int interrupted;

/* The first signal asks the work to stop: it winds down, keeps the old
 * files and exits 128 + signal. A second one ends the program at once,
 * removing the temporary files first so that nothing half-written stays. */
static void on_interrupt(int sig)
{
    int first = atomic_load(&interrupted);
    if (first) {
        td_atomic_remove_temporaries();
        _exit(128 + first);
    }
    atomic_store(&interrupted, sig);
}

/* A reader that went away (| head) ends the program quietly, as it does
 * every Unix tool, but not before the temporaries are gone. */
static void on_broken_pipe(int sig)
{
    td_atomic_remove_temporaries();
    signal(sig, SIG_DFL);
    raise(sig);
}

/* Ctrl-C, a batch system's cancel or time limit (Slurm sends SIGTERM before
 * SIGKILL) and a closed SSH session all stop the work the same way: the
 * files being written are left as they were, none is left half-written. */
void cli_install_interrupt(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sigfillset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    sa.sa_handler = on_interrupt;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
    sa.sa_handler = on_broken_pipe;
    sigaction(SIGPIPE, &sa, NULL);
    td_atomic_set_interrupt(&interrupted);
}

int cli_interrupt_signal(void)
{
    return atomic_load(&interrupted);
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

struct td_film_cache *cli_film_cache(const td_cli *cli, int tables, const td_params *p)
{
    td_error err;
    td_film_cache *c = td_film_cache_open(cli->no_cache ? "" : NULL, tables, p ? p->cache_max_mb : 0.0, &err);
    if (!c)
        cli_error(cli, "%s", err.msg);
    return c;
}

int cli_finish_stdout(const char *program, int rc)
{
    errno = 0;
    bool failed = fflush(stdout) != 0 || ferror(stdout);
    int e = errno;
    if (fclose(stdout) != 0 && !failed) {
        failed = true;
        e = errno;
    }
    if (!failed || rc != TD_EXIT_OK)
        return rc;
    if (e != EPIPE)
        fprintf(stderr, "%s: cannot write the output to stdout: %s\n", program, strerror(e ? e : EIO));
    return TD_EXIT_FAIL;
}

void cli_hold_closed_stdio(void)
{
    for (int fd = 0; fd <= 2; fd++)
        if (fcntl(fd, F_GETFD) < 0 && errno == EBADF) {
            int held = open("/dev/null", O_RDONLY);
            if (held >= 0 && held != fd) {
                dup2(held, fd);
                close(held);
            }
        }
}
