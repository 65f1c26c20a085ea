/* tribodyn complete: the words that the bash completion (completions/tribodyn)
 * offers, asked of the binary itself so that they cannot drift from it. The
 * commands and the options of each command are read from the binary's own
 * help (tribodyn --help, tribodyn CMD --help: the text the man pages and
 * tests/test_manpages.sh hold to), the preset names from the search path that
 * --preset uses, the keys from the key table, and the enumerated values from
 * the tables that parse them where those are reachable from here. Not listed
 * in the usage: a tool for the shell, documented in tribodyn(1). */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli.h"
#include "commands.h"
#include "td_bench.h"
#include "td_figures.h"
#include "td_pipeline.h"
#include "td_sweep.h"
#include "tui.h"

enum { HELP_MAX = 1 << 16, WORD_MAX = 128, OPTIONS_MAX = 64, PRESETS_MAX = 512 };

static void usage(FILE *f)
{
    fputs("usage: tribodyn complete WHAT [ARG...]\n"
          "\n"
          "The words the bash completion offers, one per line (for completions/tribodyn):\n"
          "  commands                 the commands of tribodyn --help\n"
          "  options [CMD]            the options that CMD --help lists (none: tribodyn's own)\n"
          "  presets                  the preset names that --preset finds, sorted\n"
          "  keys [sweep]             section.key of every preset key (sweep: those --param,\n"
          "                           --x and --y take, and omega_e, f_m, f_e)\n"
          "  choices SECTION.KEY      the values of an on/off or enumerated key\n"
          "  values CMD OPTION [WORD] the values of OPTION that start with WORD; a line\n"
          "                           ':file' or ':dir' asks for file or directory names.\n"
          "                           Status 1 if OPTION takes no value (a flag) or is not\n"
          "                           an option of CMD.\n",
          f);
}

/* ---- the binary's own help ---- */

/* The stdout of this binary run with args (NULL-terminated, after argv[0]),
 * in buf; false if it could not be run. Run as a child rather than called:
 * the usage texts are private to their commands, and a child's exit cannot
 * take this process with it. */
static bool own_output(const char *const *args, char *buf, size_t size)
{
    char *argv[8];
    int n = 0;
    argv[n++] = "tribodyn";
    for (; *args && n < 7; args++)
        argv[n++] = (char *)*args; /* NOLINT: execv's prototype predates const */
    argv[n] = NULL;
    int fd[2];
    if (pipe(fd) != 0)
        return false;
    fflush(stdout);
    pid_t pid = fork();
    if (pid < 0) {
        close(fd[0]);
        close(fd[1]);
        return false;
    }
    if (pid == 0) {
        int null = open("/dev/null", O_RDWR);
        if (null >= 0) {
            dup2(null, STDIN_FILENO);
            dup2(null, STDERR_FILENO);
        }
        dup2(fd[1], STDOUT_FILENO);
        close(fd[0]);
        close(fd[1]);
        execv("/proc/self/exe", argv);
        _exit(127);
    }
    close(fd[1]);
    /* read to the end, past a full buffer too: a child left writing into a
     * full pipe would never exit, and waitpid would wait for ever */
    size_t len = 0;
    bool whole = true;
    for (;;) {
        char spill[4096];
        bool room = len + 1 < size;
        ssize_t got = room ? read(fd[0], buf + len, size - 1 - len) : read(fd[0], spill, sizeof spill);
        if (got < 0 && errno == EINTR)
            continue;
        if (got <= 0)
            break;
        if (room)
            len += (size_t)got;
        else
            whole = false;
    }
    buf[len] = '\0';
    close(fd[0]);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR)
        ;
    return whole && WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

typedef struct {
    char name[WORD_MAX];   /* without the dashes */
    char value[WORD_MAX];  /* the placeholder (FILE, on|off, NAME,...), "" for a flag */
} help_option;

/* The next word of a line: its start, its length, and how many blanks came
 * before it. */
static const char *next_word(const char *s, const char *end, size_t *len, int *blanks)
{
    *blanks = 0;
    while (s < end && (*s == ' ' || *s == '\t')) {
        s++;
        ++*blanks;
    }
    const char *w = s;
    while (s < end && *s != ' ' && *s != '\t')
        s++;
    *len = (size_t)(s - w);
    return w;
}

static void copy_word(char *dst, const char *w, size_t len, const char *strip)
{
    while (len > 0 && strchr(strip, w[0])) {
        w++;
        len--;
    }
    while (len > 0 && strchr(strip, w[len - 1]))
        len--;
    if (len >= WORD_MAX)
        len = WORD_MAX - 1;
    memcpy(dst, w, len);
    dst[len] = '\0';
}

static int add_option(help_option *opts, int n, const char *name, const char *value)
{
    for (int i = 0; i < n; i++)
        if (strcmp(opts[i].name, name) == 0) {
            if (!opts[i].value[0])
                snprintf(opts[i].value, sizeof opts[i].value, "%s", value);
            return n;
        }
    if (n >= OPTIONS_MAX)
        return n;
    snprintf(opts[n].name, sizeof opts[n].name, "%s", name);
    snprintf(opts[n].value, sizeof opts[n].value, "%s", value);
    return n + 1;
}

/* The options of a help text. The usage line names options only
 * ([--runs N] [--json]); below it an option entry is a line that starts
 * with --: a run of options, each with its placeholder one blank after it
 * (--film-stiffness on|off  --normal-damping on|off, --x KEY, --y KEY), up
 * to the first word that is neither, where the description begins. A --word
 * in a description (map's "what tribodyn sweep --param takes") is not an
 * option of the command. */
static int parse_help(const char *text, help_option *opts)
{
    int n = 0;
    for (const char *line = text; *line;) {
        const char *end = strchr(line, '\n');
        if (!end)
            end = line + strlen(line);
        bool usage_line = strncmp(line, "usage:", 6) == 0;
        const char *s = line;
        size_t len;
        int blanks;
        const char *w = next_word(s, end, &len, &blanks);
        bool entry = usage_line || (blanks > 0 && len > 2 && strncmp(w, "--", 2) == 0);
        while (entry && len > 0) {
            bool bracket_open = w[0] == '[';
            const char *o = bracket_open ? w + 1 : w;
            size_t olen = bracket_open ? len - 1 : len;
            if (olen > 2 && strncmp(o, "--", 2) == 0 && o[2] != '-') {
                char name[WORD_MAX], value[WORD_MAX] = "";
                copy_word(name, o + 2, olen - 2, ",]");
                bool closed = o[olen - 1] == ']';
                s = w + len;
                size_t vlen;
                const char *v = next_word(s, end, &vlen, &blanks);
                /* the placeholder: one blank after the option, not itself an
                 * option, not "[options]" */
                if (!closed && vlen > 0 && blanks == 1 && v[0] != '-' && v[0] != '[') {
                    copy_word(value, v, vlen, ",]");
                    /* NAME,... keeps its list mark */
                    if (vlen > 4 && strncmp(v + vlen - 4, ",...", 4) == 0)
                        snprintf(value + strlen(value), sizeof value - strlen(value), ",...");
                    s = v + vlen;
                }
                n = add_option(opts, n, name, value);
            } else if (!usage_line) {
                break; /* the description */
            } else {
                s = w + len;
            }
            w = next_word(s, end, &len, &blanks);
        }
        line = *end ? end + 1 : end;
    }
    return n;
}

/* tribodyn --help's command list (the lines after "commands:" up to a blank
 * line): its commands (an indented word not starting with '-') and the
 * --words that open a line (--version). */
typedef struct {
    char cmd[OPTIONS_MAX][WORD_MAX];
    int ncmd;
    help_option opt[OPTIONS_MAX];
    int nopt;
} command_list;

/* false if the binary's help could not be read */
static bool read_command_list(command_list *cl)
{
    static char help[HELP_MAX];
    const char *args[] = {"--help", NULL};
    cl->ncmd = cl->nopt = 0;
    if (!own_output(args, help, sizeof help))
        return false;
    const char *sec = strstr(help, "\ncommands:\n");
    for (const char *line = sec ? sec + 11 : ""; *line && *line != '\n';) {
        const char *end = strchr(line, '\n');
        if (!end)
            end = line + strlen(line);
        size_t len;
        int blanks;
        const char *w = next_word(line, end, &len, &blanks);
        if (len > 2 && strncmp(w, "--", 2) == 0) {
            char name[WORD_MAX];
            copy_word(name, w + 2, len - 2, "");
            cl->nopt = add_option(cl->opt, cl->nopt, name, "");
        } else if (blanks > 0 && len > 0 && w[0] != '-' && cl->ncmd < OPTIONS_MAX) {
            copy_word(cl->cmd[cl->ncmd++], w, len, "");
        }
        line = *end ? end + 1 : end;
    }
    return true;
}

/* The options of CMD's --help (NULL: tribodyn's own, --help and the
 * --words of the command list); -1 if CMD is not a command (checked before
 * it is passed to the child). */
static int command_options(const char *cmd, help_option *opts)
{
    static command_list cl;
    if (!read_command_list(&cl))
        return -1;
    if (!cmd) {
        int n = add_option(opts, 0, "help", "");
        for (int i = 0; i < cl.nopt; i++)
            n = add_option(opts, n, cl.opt[i].name, "");
        return n;
    }
    bool known = false;
    for (int i = 0; i < cl.ncmd && !known; i++)
        known = strcmp(cl.cmd[i], cmd) == 0;
    if (!known)
        return -1;
    static char help[HELP_MAX];
    const char *args[] = {cmd, "--help", NULL};
    if (!own_output(args, help, sizeof help))
        return -1;
    return parse_help(help, opts);
}

/* ---- words ---- */

static bool starts_with(const char *s, const char *prefix)
{
    return strncmp(s, prefix, strlen(prefix)) == 0;
}

/* candidate, if it continues what was typed */
static void offer(const char *candidate, const char *typed)
{
    if (starts_with(candidate, typed))
        puts(candidate);
}

static int by_name(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

/* Preset names on the search path of --preset (cli_preset_dirs): NAME for
 * every regular NAME.ini, each once, sorted. */
static void list_presets(const char *prefix)
{
    char dirs[CLI_PRESET_DIRS][CLI_PATH_MAX];
    int nd = cli_preset_dirs(dirs, CLI_PRESET_DIRS);
    char *names[PRESETS_MAX];
    int n = 0;
    for (int d = 0; d < nd; d++) {
        DIR *dir = opendir(dirs[d]);
        if (!dir)
            continue;
        const struct dirent *e;
        while ((e = readdir(dir)) && n < PRESETS_MAX) {
            size_t len = strlen(e->d_name);
            if (len <= 4 || strcmp(e->d_name + len - 4, ".ini") != 0 || e->d_name[0] == '.')
                continue;
            char path[CLI_PATH_MAX + 512];
            struct stat st;
            snprintf(path, sizeof path, "%.4095s/%.255s", dirs[d], e->d_name);
            if (stat(path, &st) != 0 || !S_ISREG(st.st_mode))
                continue;
            char *name = strndup(e->d_name, len - 4);
            if (name)
                names[n++] = name;
        }
        closedir(dir);
    }
    qsort((void *)names, (size_t)n, sizeof names[0], by_name);
    for (int i = 0; i < n; i++) {
        if (i == 0 || strcmp(names[i], names[i - 1]) != 0)
            offer(names[i], prefix);
    }
    for (int i = 0; i < n; i++)
        free(names[i]);
}

/* Can a sweep or map vary this parameter? td_sweep_resolve decides, in the
 * two contexts a preset can give: the gear pair with a film model, and the
 * oscillator. */
static bool sweepable(const char *name)
{
    static td_params gear, osc;
    static bool ready;
    if (!ready) {
        td_params_default(&gear);
        td_model_select(&gear, "enhanced", NULL);
        osc = gear;
        osc.osc_enabled = true;
        ready = true;
    }
    td_sweep_param sp;
    td_error err;
    return td_sweep_resolve(&osc, name, &sp, &err) == TD_OK || td_sweep_resolve(&gear, name, &sp, &err) == TD_OK;
}

static void list_keys(const char *prefix, bool sweep, const char *suffix)
{
    char word[WORD_MAX * 2];
    if (sweep) {
        static const char *const derived[] = {"omega_e", "f_m", "f_e"};
        for (size_t i = 0; i < sizeof derived / sizeof derived[0]; i++)
            if (sweepable(derived[i]))
                offer(derived[i], prefix);
    }
    size_t nk;
    const td_param_key *keys = td_param_keys(&nk);
    for (size_t i = 0; i < nk; i++) {
        snprintf(word, sizeof word, "%s.%s", keys[i].section, keys[i].key);
        if (!sweep || sweepable(word)) {
            snprintf(word + strlen(word), sizeof word - strlen(word), "%s", suffix);
            offer(word, prefix);
        }
    }
    if (sweep)
        return; /* a list key cannot be swept */
    size_t nl;
    const td_param_list_key *lists = td_param_list_keys(&nl);
    for (size_t i = 0; i < nl; i++) {
        snprintf(word, sizeof word, "%s.%s%s", lists[i].section, lists[i].key, suffix);
        offer(word, prefix);
    }
}

/* The values a --set of this key takes as words: on/off, the choices,
 * "auto"; each as before + value (before: "solver.integrator=" or ""). */
static int list_choices(const char *name, const char *before, const char *prefix)
{
    char section[WORD_MAX];
    const char *dot = strchr(name, '.');
    if (!dot || (size_t)(dot - name) >= sizeof section)
        return 1;
    memcpy(section, name, (size_t)(dot - name));
    section[dot - name] = '\0';
    const td_param_key *k = td_param_find(section, dot + 1);
    if (!k)
        return td_param_list_find(section, dot + 1) ? 0 : 1;
    char word[WORD_MAX * 3];
    if (k->type == TD_KEY_BOOL) {
        static const char *const onoff[] = {"on", "off"};
        for (int i = 0; i < 2; i++) {
            snprintf(word, sizeof word, "%s%s", before, onoff[i]);
            offer(word, prefix);
        }
    }
    for (int i = 0; k->type == TD_KEY_ENUM && k->choices && k->choices[i]; i++) {
        snprintf(word, sizeof word, "%s%s", before, k->choices[i]);
        offer(word, prefix);
    }
    if (k->flags & TD_KEY_AUTO) {
        snprintf(word, sizeof word, "%sauto", before);
        offer(word, prefix);
    }
    return 0;
}

/* --set: SECTION.KEY= until the = is typed, then the key's values. */
static void set_values(const char *word)
{
    const char *eq = strchr(word, '=');
    if (!eq) {
        list_keys(word, false, "=");
        return;
    }
    char name[WORD_MAX], before[WORD_MAX + 1];
    size_t n = (size_t)(eq - word);
    if (n >= sizeof name)
        return;
    memcpy(name, word, n);
    name[n] = '\0';
    snprintf(before, sizeof before, "%s=", name);
    list_choices(name, before, word);
}

/* A comma-separated list of names (figures --only a,b,c): the names for the
 * part after the last comma, with the part before it kept. */
static void list_item(const char *name, const char *word)
{
    const char *comma = strrchr(word, ',');
    char full[WORD_MAX * 3];
    snprintf(full, sizeof full, "%.*s%s", comma ? (int)(comma - word + 1) : 0, word, name);
    offer(full, word);
}

/* The words of a placeholder that lists them: "on|off", "png|svg|pdf", or
 * a literal lowercase word ("conventional" of --compare). */
static bool placeholder_words(const char *value, const char *word)
{
    bool literal = value[0] != '\0';
    for (const char *c = value; *c; c++)
        if (!((*c >= 'a' && *c <= 'z') || *c == '_' || *c == '|' || (*c >= '0' && *c <= '9')))
            literal = false;
    if (!literal)
        return false;
    char buf[WORD_MAX];
    snprintf(buf, sizeof buf, "%s", value);
    for (char *save = NULL, *tok = strtok_r(buf, "|", &save); tok; tok = strtok_r(NULL, "|", &save))
        offer(tok, word);
    return true;
}

static int option_values(const char *cmd, const char *option, const char *word)
{
    help_option opts[OPTIONS_MAX];
    int n = command_options(cmd, opts);
    const char *name = starts_with(option, "--") ? option + 2 : option;
    const help_option *o = NULL;
    for (int i = 0; i < n; i++)
        if (strcmp(opts[i].name, name) == 0)
            o = &opts[i];
    if (!o || !o->value[0])
        return 1; /* not an option of cmd, or a flag */
    const char *v = o->value;
    if (strcmp(name, "preset") == 0) {
        list_presets(word);
        if (strchr(word, '/') || word[0] == '.' || word[0] == '~')
            puts(":file");
    } else if (strcmp(name, "set") == 0) {
        set_values(word);
    } else if (strcmp(v, "FILE") == 0) {
        puts(":file");
    } else if (strcmp(v, "DIR") == 0) {
        puts(":dir");
    } else if (strcmp(v, "KEY") == 0) {
        list_keys(word, true, "");
    } else if (strcmp(name, "model") == 0) {
        /* the names td_model_select takes; run also shows all five */
        static const char *const models[] = {"conventional", "stiffness", "normal", "tangential", "enhanced"};
        for (size_t i = 0; i < sizeof models / sizeof models[0]; i++)
            offer(models[i], word);
        if (strcmp(cmd, "run") == 0)
            offer("all", word);
    } else if (strcmp(name, "images") == 0) {
        for (int i = 0; i < IMAGES_COUNT; i++)
            offer(tui_images_name((tui_images)i), word);
    } else if (strcmp(name, "at") == 0) {
        /* cmd_ehl's points; s_mm= takes a number */
        static const char *const points[] = {"approach", "pitch", "recession", "s_mm="};
        for (size_t i = 0; i < sizeof points / sizeof points[0]; i++)
            offer(points[i], word);
    } else if (strcmp(cmd, "bench") == 0 && strcmp(name, "only") == 0) {
        for (const char *const *b = td_bench_names(); *b; b++)
            offer(*b, word);
    } else if (strcmp(cmd, "figures") == 0 && strcmp(name, "only") == 0) {
        for (int i = 0; i < td_figures_count(); i++)
            list_item(td_figures_entry(i)->name, word);
    } else {
        placeholder_words(v, word); /* a number (N, A, X ...) has none */
    }
    return 0;
}

int cmd_complete(int argc, char **argv)
{
    if (argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? TD_EXIT_USAGE : TD_EXIT_OK;
    }
    const char *what = argv[1];
    if (strcmp(what, "commands") == 0 && argc == 2) {
        static command_list cl;
        if (!read_command_list(&cl))
            return TD_EXIT_FAIL;
        for (int i = 0; i < cl.ncmd; i++)
            printf("%s\n", cl.cmd[i]);
        return TD_EXIT_OK;
    }
    if (strcmp(what, "options") == 0 && argc <= 3) {
        help_option opts[OPTIONS_MAX];
        int n = command_options(argc == 3 ? argv[2] : NULL, opts);
        if (n < 0) {
            fprintf(stderr, "tribodyn complete: '%s' is not a command (tribodyn complete commands lists them)\n",
                    argv[2]);
            return TD_EXIT_USAGE;
        }
        for (int i = 0; i < n; i++)
            printf("--%s\n", opts[i].name);
        return TD_EXIT_OK;
    }
    if (strcmp(what, "presets") == 0 && argc <= 3) {
        list_presets(argc == 3 ? argv[2] : "");
        return TD_EXIT_OK;
    }
    if (strcmp(what, "keys") == 0 && argc <= 3) {
        bool sweep = argc == 3 && strcmp(argv[2], "sweep") == 0;
        if (argc == 3 && !sweep) {
            fprintf(stderr, "tribodyn complete keys: '%s': expected nothing or 'sweep'\n", argv[2]);
            return TD_EXIT_USAGE;
        }
        list_keys("", sweep, "");
        return TD_EXIT_OK;
    }
    if (strcmp(what, "choices") == 0 && argc == 3) {
        if (list_choices(argv[2], "", "") != 0) {
            fprintf(stderr, "tribodyn complete choices: '%s' is not a preset key (section.key)\n", argv[2]);
            return TD_EXIT_USAGE;
        }
        return TD_EXIT_OK;
    }
    if (strcmp(what, "values") == 0 && (argc == 4 || argc == 5))
        return option_values(argv[2], argv[3], argc == 5 ? argv[4] : "") == 0 ? TD_EXIT_OK : TD_EXIT_FAIL;
    fprintf(stderr, "tribodyn complete: '%s' with %d argument(s) is not a question it answers\n\n", what, argc - 2);
    usage(stderr);
    return TD_EXIT_USAGE;
}
