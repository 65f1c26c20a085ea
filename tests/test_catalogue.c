/* The catalogue of bad input: malformed presets and command lines for every
 * command, each with the exit status and the words its message must hold,
 * and a check that nothing was written; physically meaningless parameters
 * (an error or a flagged warning, never a silent NaN); output faults (the
 * previous file intact); damaged film cache files (noticed and rebuilt).
 *
 * The binary runs with a timeout and, for the output faults, a file-size
 * limit (RLIMIT_FSIZE): a write that fails part-way, whoever runs the test
 * (root ignores permissions, not rlimits). */
/* pipe2, nftw; a feature-test macro is reserved by design */
#define _GNU_SOURCE /* NOLINT(bugprone-reserved-identifier,cert-dcl37-c,cert-dcl51-cpp) */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <math.h>
#include <poll.h>
#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <linux/capability.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmocka.h>

#include "minijson.h"

#define ASSERT_HAS(haystack, needle)                                                                        \
    do {                                                                                                    \
        if (!strstr((haystack), (needle)))                                                                  \
            fail_msg("expected \"%s\" in: %s", (needle), (haystack));                                       \
    } while (0)

static char tmpdir[64], cache_env[128], startdir[4096];

/* ---- running the binary: several at once, each with a timeout ---- */

enum { TIMEOUT_S = 120, PARALLEL = 4, MAX_ARGS = 32, ARGV_MAX = 256 };

typedef struct {
    pid_t pid;
    int fd[2];          /* stdout, stderr */
    char *text[2];
    size_t len[2], cap[2];
    int status;         /* exit status, or 128 + signal */
} proc;

/* Root (CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH) reads a chmod 000 file and
 * writes into a read-only directory, so that the permission cases would
 * test nothing in a root container. The binary runs without those two
 * capabilities: dropped from the bounding and inheritable sets too, or
 * exec as uid 0 would hand them back. Best effort: where that is not
 * allowed, the cases that need it say they were skipped. */
static void drop_dac_capabilities(void)
{
    if (geteuid() != 0)
        return;
    prctl(PR_CAPBSET_DROP, CAP_DAC_OVERRIDE, 0, 0, 0);
    prctl(PR_CAPBSET_DROP, CAP_DAC_READ_SEARCH, 0, 0, 0);
    struct __user_cap_header_struct hdr = {_LINUX_CAPABILITY_VERSION_3, 0};
    struct __user_cap_data_struct data[2];
    if (syscall(SYS_capget, &hdr, data) != 0)
        return;
    const unsigned mask = ~((1u << CAP_DAC_OVERRIDE) | (1u << CAP_DAC_READ_SEARCH));
    data[0].effective &= mask;
    data[0].permitted &= mask;
    data[0].inheritable &= mask;
    syscall(SYS_capset, &hdr, data);
}

/* Whether a process like the binary's children is refused open(path, flags). */
static bool refused_to_child(const char *path, int flags)
{
    pid_t pid = fork();
    if (pid < 0)
        fail_msg("fork: %s", strerror(errno));
    if (pid == 0) {
        drop_dac_capabilities();
        int fd = open(path, flags, 0644);
        if (fd >= 0 && (flags & O_CREAT))
            unlink(path);
        _exit(fd < 0 ? 0 : 1);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

static void append(proc *p, int k, const char *data, size_t n)
{
    if (p->len[k] + n + 1 > p->cap[k]) {
        size_t cap = (p->cap[k] + n + 1) * 2;
        char *nb = realloc(p->text[k], cap);
        if (!nb)
            fail_msg("out of memory");
        p->text[k] = nb;
        p->cap[k] = cap;
    }
    memcpy(p->text[k] + p->len[k], data, n);
    p->len[k] += n;
    p->text[k][p->len[k]] = '\0';
}

/* argv[0] is replaced by $TD_BINARY. fsize > 0: RLIMIT_FSIZE of the child,
 * with SIGXFSZ ignored so that the write fails with EFBIG instead. */
/* The child's stdout: NULL the pipe the test reads, "closed" no
 * descriptor 1 at all, "broken" a pipe nobody reads, else that file (a device: opened, not created). */
static const char *child_stdout;

static void proc_start(proc *p, const char *const *argv, const char *const *env, long fsize)
{
    memset(p, 0, sizeof *p);
    append(p, 0, "", 0);
    append(p, 1, "", 0);
    const char *bin = getenv("TD_BINARY");
    if (!bin)
        fail_msg("TD_BINARY is not set");
    int po[2], pe[2];
    if (pipe2(po, O_CLOEXEC) || pipe2(pe, O_CLOEXEC))
        fail_msg("pipe: %s", strerror(errno));
    p->pid = fork();
    if (p->pid < 0)
        fail_msg("fork: %s", strerror(errno));
    if (p->pid == 0) {
        int devnull = open("/dev/null", O_RDONLY);
        dup2(devnull, 0);
        dup2(po[1], 1);
        dup2(pe[1], 2);
        int broken[2];
        if (child_stdout && strcmp(child_stdout, "closed") == 0) {
            close(1);
        } else if (child_stdout && strcmp(child_stdout, "broken") == 0) {
            /* a pipe whose reader is gone: | head after head exited */
            if (pipe(broken) != 0)
                _exit(126);
            dup2(broken[1], 1);
            close(broken[0]);
            close(broken[1]);
        } else if (child_stdout) {
            int fd = open(child_stdout, O_WRONLY);
            if (fd < 0)
                _exit(126);
            dup2(fd, 1);
            close(fd);
        }
        putenv(cache_env);
        for (const char *const *e = env; e && *e; e++)
            putenv((char *)*e);
        if (fsize > 0) {
            struct rlimit rl;
            getrlimit(RLIMIT_FSIZE, &rl);
            rl.rlim_cur = (rlim_t)fsize;
            setrlimit(RLIMIT_FSIZE, &rl);
            signal(SIGXFSZ, SIG_IGN);
        }
        drop_dac_capabilities();
        alarm(TIMEOUT_S); /* kept across exec: a hang ends as SIGALRM, a failure */
        char *args[ARGV_MAX + 1];
        int n = 0;
        args[n++] = (char *)bin;
        for (int i = 1; argv[i] && n < ARGV_MAX; i++)
            args[n++] = (char *)argv[i];
        args[n] = NULL;
        execv(bin, args);
        _exit(127);
    }
    close(po[1]);
    close(pe[1]);
    p->fd[0] = po[0];
    p->fd[1] = pe[0];
}

static void procs_wait(proc *ps, int n)
{
    for (;;) {
        struct pollfd fds[2 * PARALLEL];
        int map[2 * PARALLEL], nf = 0;
        for (int i = 0; i < n; i++)
            for (int k = 0; k < 2; k++)
                if (ps[i].fd[k] >= 0) {
                    fds[nf] = (struct pollfd){ps[i].fd[k], POLLIN, 0};
                    map[nf++] = 2 * i + k;
                }
        if (nf == 0)
            break;
        if (poll(fds, (nfds_t)nf, -1) < 0 && errno != EINTR)
            fail_msg("poll: %s", strerror(errno));
        char chunk[65536];
        for (int f = 0; f < nf; f++) {
            if (!(fds[f].revents & (POLLIN | POLLHUP | POLLERR)))
                continue;
            proc *p = &ps[map[f] / 2];
            int k = map[f] % 2;
            ssize_t got = read(p->fd[k], chunk, sizeof chunk);
            if (got > 0) {
                append(p, k, chunk, (size_t)got);
            } else {
                close(p->fd[k]);
                p->fd[k] = -1;
            }
        }
    }
    for (int i = 0; i < n; i++) {
        int st;
        waitpid(ps[i].pid, &st, 0);
        ps[i].status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    }
}

static void proc_free(proc *p)
{
    free(p->text[0]);
    free(p->text[1]);
}

static proc run_env(const char *const *argv, const char *const *env, long fsize)
{
    proc p;
    proc_start(&p, argv, env, fsize);
    procs_wait(&p, 1);
    return p;
}

static proc run(const char *const *argv)
{
    return run_env(argv, NULL, 0);
}

/* ---- what the temp directory holds: names, types, sizes, times ---- */

typedef struct {
    char *buf;
    size_t len, cap;
} strbuf;

static strbuf *walk_out;

static int walk_entry(const char *path, const struct stat *st, int type, struct FTW *ftw)
{
    (void)type;
    (void)ftw;
    char line[4200];
    int n = snprintf(line, sizeof line, "%s %o %lld %lld.%09ld\n", path + strlen(tmpdir), (unsigned)st->st_mode,
                     (long long)st->st_size, (long long)st->st_mtim.tv_sec, st->st_mtim.tv_nsec);
    if (walk_out->len + (size_t)n + 1 > walk_out->cap) {
        walk_out->cap = (walk_out->cap + (size_t)n + 1) * 2;
        walk_out->buf = realloc(walk_out->buf, walk_out->cap);
        if (!walk_out->buf)
            return -1;
    }
    memcpy(walk_out->buf + walk_out->len, line, (size_t)n + 1);
    walk_out->len += (size_t)n;
    return 0;
}

static int cmp_lines(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* One line per entry under tmpdir, sorted: equal texts, nothing written. */
static char *snapshot(void)
{
    strbuf sb = {NULL, 0, 0};
    walk_out = &sb;
    if (nftw(tmpdir, walk_entry, 16, FTW_PHYS) != 0 || !sb.buf)
        fail_msg("cannot list %s", tmpdir);
    size_t n = 0;
    for (size_t i = 0; i < sb.len; i++)
        n += sb.buf[i] == '\n';
    char **lines = calloc(n, sizeof *lines);
    size_t k = 0;
    for (char *save = NULL, *l = strtok_r(sb.buf, "\n", &save); l; l = strtok_r(NULL, "\n", &save))
        lines[k++] = l;
    qsort(lines, k, sizeof *lines, cmp_lines);
    char *out = calloc(sb.len + 2, 1);
    for (size_t i = 0; i < k; i++) {
        strcat(out, lines[i]);
        strcat(out, "\n");
    }
    free(lines);
    free(sb.buf);
    return out;
}

static void write_file(const char *name, const char *data, size_t len)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", tmpdir, name);
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(data, 1, len, f) != len || fclose(f) != 0)
        fail_msg("cannot write %s", path);
}

static char *read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)n + 1);
    if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        buf = NULL;
    }
    fclose(f);
    if (buf) {
        buf[n] = '\0';
        *len = (size_t)n;
    }
    return buf;
}

/* ---- the catalogue ---- */

typedef struct {
    const char *name;       /* the preset, if any, is written to <name>.ini */
    const char *text;       /* preset contents; NULL: no file of its own */
    size_t len;             /* bytes of text when it holds NUL bytes; 0: strlen */
    int status;
    const char *args[MAX_ARGS]; /* after "tribodyn"; "@P": the preset, "@T...": in the temp dir */
    const char *expect[3];  /* words the message must hold (status 0: the output) */
} cat_case;

#define SWEEP_ARGS "--param", "operating.speed_pinion_rpm", "--from", "500", "--to", "1500", "--steps", "3"
#define SCRIPT "--script", "@T/script.txt"

static const char elf[] = "\x7f" "ELF\x02\x01\x01\0\0\0\0\0\0\0\0\0\x03\0>\0\x01\0\0\0";
static const char png[] = "\x89PNG\r\n\x1a\n\0\0\0\rIHDR";
static const char nul_value[] = "version = 1\n[gear]\nmodule_mm = 2\0.5\n";

static const cat_case cases[] = {
    /* ---- malformed presets, through run ---- */
    {"truncated", "version = 1\n[gear]\nmodule_mm = 2e", 0, 1, {"run", "--preset", "@P", "--json"},
     {"truncated.ini:3", "module_mm = 2e", "'2e' is an incomplete number (the exponent after 'e' has no digits)"}},
    {"truncated_key", "version = 1\n[operating]\ntorque_pin\n", 0, 1, {"run", "--preset", "@P", "--json"},
     {"truncated_key.ini:3", "expected 'key = value'"}},
    {"truncated_section", "version = 1\n[gea\nmodule_mm = 2.5\n", 0, 1, {"run", "--preset", "@P"},
     {"truncated_section.ini:2", "lacks its closing ']'"}},
    {"binary_elf", elf, sizeof elf - 1, 1, {"run", "--preset", "@P", "--json"},
     {"binary_elf.ini:1", "NUL byte", "not a text preset"}},
    {"binary_png", png, sizeof png - 1, 1, {"run", "--preset", "@P"},
     {"binary_png.ini:2", "control character 0x1a"}},
    {"nul_in_value", nul_value, sizeof nul_value - 1, 1, {"run", "--preset", "@P"},
     {"nul_in_value.ini:3", "NUL byte"}},
    {"huge_number", "version = 1\n[gear]\nmodule_mm = 1e400\n", 0, 1, {"run", "--preset", "@P", "--json"},
     {"huge_number.ini:3", "module_mm", "too large; expected a number in (0, 100]"}},
    {"negative_zero", "version = 1\n[operating]\nbacklash_um = -0\n", 0, 1, {"run", "--preset", "@P"},
     {"negative_zero.ini:3", "backlash_um", "-0 is out of range; expected a number in (0, 10000]"}},
    {"hex", "version = 1\n[gear]\nteeth_pinion = 0x10\n", 0, 1, {"run", "--preset", "@P"},
     {"hex.ini:3", "teeth_pinion", "hexadecimal is not accepted"}},
    {"locale_comma", "version = 1\n[gear]\nmodule_mm = 2,5\n", 0, 1, {"run", "--preset", "@P"},
     {"locale_comma.ini:3", "use a decimal point, not a comma"}},
    {"nan", "version = 1\n[gear]\nmodule_mm = nan\n", 0, 1, {"run", "--preset", "@P"},
     {"nan.ini:3", "'nan' is not a number"}},
    {"fullwidth_digits", "version = 1\n[gear]\nmodule_mm = \xef\xbc\x92.5\n", 0, 1, {"run", "--preset", "@P"},
     {"fullwidth_digits.ini:3", "is not a number"}},
    {"bad_switch", "version = 1\n[model]\nfilm_stiffness = maybe\n", 0, 1, {"run", "--preset", "@P"},
     {"bad_switch.ini:3", "expected on or off"}},
    {"bad_choice", "version = 1\n[model]\nmesh_stiffness = fem\n", 0, 1, {"run", "--preset", "@P"},
     {"bad_choice.ini:3", "one of ishikawa, iso6336, potential"}},
    {"bad_list", "version = 1\n[oscillator]\nstiffness_harmonics = 0.1, x\n", 0, 1, {"run", "--preset", "@P"},
     {"bad_list.ini:3", "entry 2, 'x', is not a number"}},
    {"key_before_section", "version = 1\nmodule_mm = 2.5\n[gear]\n", 0, 1, {"run", "--preset", "@P"},
     {"key_before_section.ini:2", "outside any section"}},
    {"missing_version", "[gear]\nmodule_mm = 2.5\n", 0, 1, {"run", "--preset", "@P"},
     {"missing_version.ini:1", "missing 'version = 1'"}},
    {"wrong_version", "version = 2\n[gear]\n", 0, 1, {"run", "--preset", "@P"},
     {"wrong_version.ini:1", "version = 2 is not supported"}},
    {"unknown_section", "version = 1\n[gears]\nmodule_mm = 2.5\n", 0, 1, {"run", "--preset", "@P"},
     {"unknown_section.ini:2", "unknown section [gears]", "did you mean [gear]"}},
    {"repeated_key", "version = 1\n[gear]\nmodule_mm = 2.5\nface_width_mm = 20\nmodule_mm = 3\n", 0, 1,
     {"run", "--preset", "@P"}, {"repeated_key.ini:5", "module_mm is given twice (first on line 3)"}},
    {"unknown_key", "version = 1\n[operating]\nspeed_pinon_rpm = 1000\n", 0, 1, {"run", "--preset", "@P"},
     {"unknown_key.ini:3", "unknown key 'speed_pinon_rpm'", "did you mean 'speed_pinion_rpm'"}},
    {"key_in_wrong_section", "version = 1\n[gear]\ntorque_pinion_nm = 300\n", 0, 1, {"run", "--preset", "@P"},
     {"key_in_wrong_section.ini:3", "did you mean 'torque_pinion_nm' in [operating]"}},
    {"line_100k", "@LONGLINE", 0, 1, {"run", "--preset", "@P"},
     {"line_100k.ini:3", "line is too long (more than 16383 characters)"}},
    {"value_10k", "@LONGVALUE", 0, 1, {"run", "--preset", "@P"},
     {"value_10k.ini:3", "line is too long (10012 characters)", "at most 198"}},
    {"empty_file", "", 0, 1, {"run", "--preset", "@P", "--json"}, {"empty_file.ini:1", "missing 'version = 1'"}},
    {"relation", "version = 1\n[solver]\nperiods = 10\nsteady_periods = 20\n", 0, 1, {"run", "--preset", "@P"},
     {"relation.ini:4", "steady_periods = 20 is more than periods = 10"}},
    {"preset_directory", NULL, 0, 1, {"run", "--preset", "@T/adir", "--json"}, {"adir", "it is a directory"}},
    {"preset_missing", NULL, 0, 1, {"run", "--preset", "@T/nosuch.ini"}, {"nosuch.ini", "No such file"}},
    {"preset_dev_zero", NULL, 0, 1, {"run", "--preset", "/dev/zero"}, {"/dev/zero", "it is a device"}},
    {"unreadable", "version = 1\n", 0, 1, {"run", "--preset", "@P"}, {"unreadable.ini", "Permission denied"}},

    /* ---- issue 13: parsing ---- */
    /* a last line without its newline is valid INI (VS Code saves so); a cut shows in what it cut */
    {"no_final_newline", "version = 1\n[solver]\nperiods = 10\nsteady_periods = 5", 0, 0,
     {"run", "--model", "conventional", "--preset", "@P", "--json"}, {"\"periods\":10", "\"steady_periods\":5"}},
    {"point_number", "version = 1\n[gear]\nmodule_mm = 2.\n[solver]\nperiods = 10\nsteady_periods = 5\n", 0, 0,
     {"run", "--model", "conventional", "--preset", "@P", "--json"}, {"\"periods\":10"}},
    {"sign_only", "version = 1\n[operating]\nbacklash_um = -\n", 0, 1, {"run", "--preset", "@P"},
     {"sign_only.ini:3", "'-' is an incomplete number (a sign without digits)", "(0, 10000]"}},
    {"list_incomplete", "version = 1\n[oscillator]\nstiffness_harmonics = 0.1, 2e-", 0, 1, {"run", "--preset", "@P"},
     {"list_incomplete.ini:3", "entry 2, '2e-', is an incomplete number"}},
    {"set_incomplete", NULL, 0, 1, {"run", "--set", "gear.module_mm=2E"},
     {"--set gear.module_mm=2E", "'2E' is an incomplete number", "(0, 100]"}},

    /* after a section header's ']' only blanks or a comment; inih ignored the rest */
    {"section_junk", "version = 1\n[gear]junk\nmodule_mm = 2.5\n", 0, 1, {"run", "--preset", "@P"},
     {"section_junk.ini:2", "'junk' after the section header [gear]", "only blanks or a comment"}},
    {"section_brackets", "version = 1\n[gear]]]\n", 0, 1, {"run", "--preset", "@P", "--json"},
     {"section_brackets.ini:2", "']]' after the section header [gear]"}},
    {"section_stuck_comment", "version = 1\n[operating];note\n", 0, 1, {"film", "--preset", "@P"},
     {"section_stuck_comment.ini:2", "';note' after the section header [operating]", "after a blank"}},
    {"section_comment", "version = 1\n[solver]  ; the run's length\nperiods = 10 # short\nsteady_periods = 5\n",
     0, 0, {"run", "--model", "conventional", "--preset", "@P", "--json"}, {"\"periods\":10"}},
    {"section_empty", "version = 1\n[]\n", 0, 1, {"run", "--preset", "@P"},
     {"section_empty.ini:2", "[] has no name", "valid sections: [gear]"}},

    /* a comment starts at ';' or '#' after a blank; stuck to a value it is named, not called hexadecimal */
    {"comment_stuck_semicolon", "version = 1\n[gear]\nmodule_mm = 2.5;x\n", 0, 1, {"run", "--preset", "@P"},
     {"comment_stuck_semicolon.ini:3", "[gear] module_mm = 2.5;x: an inline comment needs a blank before ';'",
      "write '2.5 ;x'"}},
    {"comment_stuck_hash", "version = 1\n[model]\nfilm_stiffness = on#x\n", 0, 1, {"ehl", "--preset", "@P"},
     {"comment_stuck_hash.ini:3", "an inline comment needs a blank before '#'"}},
    {"comment_after_blank", "version = 1\n[solver]\nperiods = 10 #x\nsteady_periods = 5\t;x\n", 0, 0,
     {"run", "--model", "conventional", "--preset", "@P", "--json"}, {"\"periods\":10", "\"steady_periods\":5"}},
    {"set_stuck_semicolon", NULL, 0, 1, {"run", "--set", "gear.module_mm=2.5;x"},
     {"--set gear.module_mm=2.5;x", "'2.5;x' is not a number; expected a number in (0, 100]"}},

    /* an option with a value is given once (--set repeats, a flag twice is a flag); no value is empty */
    {"twice_csv", NULL, 0, 2, {"run", "--csv", "@T/a.csv", "--model", "conventional", "--csv", "@T/b.csv"},
     {"--csv is given twice", "then --csv", "give it once"}},
    {"twice_preset", NULL, 0, 2, {"run", "--preset", "table1", "--preset=rattle", "--json"},
     {"--preset is given twice (--preset table1, then --preset rattle)"}},
    {"twice_param", NULL, 0, 2, {"sweep", "--param", "omega_e", "--from", "0.5", "--to", "1", "--steps", "3", "--param",
     "f_m"}, {"--param is given twice (--param omega_e, then --param f_m)"}},
    {"twice_model", NULL, 0, 2, {"run", "--model", "conventional", "--model=enhanced"},
     {"--model is given twice (--model conventional, then --model enhanced)"}},
    {"twice_at", NULL, 0, 2, {"ehl", "--at", "pitch", "--at", "approach", "--json"}, {"--at is given twice"}},
    {"twice_dpi", NULL, 0, 2, {"figures", "--dpi", "100", "--out", "@T/figs", "--dpi=200"},
     {"--dpi is given twice (--dpi 100, then --dpi 200)"}},
    {"twice_script", NULL, 0, 2, {"tui", SCRIPT, SCRIPT}, {"--script is given twice"}},
    {"twice_runs", NULL, 0, 2, {"bench", "--runs", "1", "--runs", "2"}, {"--runs is given twice"}},
    {"set_repeats", NULL, 0, 0, {"run", "--model", "conventional", "--set", "solver.periods=10", "--set",
     "solver.steady_periods=5", "--json", "--json"}, {"\"periods\":10", "\"steady_periods\":5"}},
    {"empty_csv", NULL, 0, 2, {"run", "--model", "conventional", "--csv="},
     {"--csv needs a value, and the one given is empty"}},
    {"empty_periods", NULL, 0, 2, {"run", "--periods", ""}, {"--periods needs a value, and the one given is empty"}},
    {"empty_preset", NULL, 0, 2, {"film", "--preset", "", "--json"}, {"--preset needs a value, and the one given is empty"}},
    {"empty_set", NULL, 0, 2, {"run", "--set="}, {"--set needs a value, and the one given is empty"}},
    {"empty_param", NULL, 0, 2, {"sweep", "--param", "", "--from", "0.5", "--to", "1", "--steps", "3"},
     {"--param needs a value, and the one given is empty"}},
    /* help COMMAND is that command's help; anything else after help or --version is a usage error */
    {"help_command", NULL, 0, 0, {"help", "sweep"}, {"usage: tribodyn sweep", "--param"}},
    {"help_unknown", NULL, 0, 2, {"help", "nosuch"}, {"unknown command 'nosuch'"}},
    {"help_two_words", NULL, 0, 2, {"help", "run", "extra"}, {"help takes one command ('extra' after 'run')"}},
    {"version_extra", NULL, 0, 2, {"--version", "extra"}, {"--version takes no arguments ('extra' given)"}},

    /* a sweep over a key that does not reach the dynamics */
    {"sweep_output_dpi", NULL, 0, 1, {"sweep", "--param", "output.dpi", "--from", "100", "--to", "200", "--steps", "3"},
     {"--param output.dpi does not change the dynamics", "[output] sets only the figures", "operating.speed_pinion_rpm"}},
    {"sweep_output_format", NULL, 0, 1, {"sweep", "--param", "output.format", "--from", "0", "--to", "2", "--steps",
     "3", "--json"}, {"--param output.format does not change the dynamics"}},
    {"sweep_lubricant_no_film", NULL, 0, 1, {"sweep", "--param", "lubricant.eta0_pa_s", "--from", "0.05", "--to",
     "0.1", "--steps", "2"}, {"--param lubricant.eta0_pa_s has no effect", "only through the oil film",
     "--model stiffness, normal, tangential or enhanced"}},
    {"sweep_cache_cap", NULL, 0, 1, {"sweep", "--param", "solver.cache_max_mb", "--from", "100", "--to", "200",
     "--steps", "2"}, {"--param solver.cache_max_mb does not change the dynamics", "a setting of the program"}},
    {"sweep_ehl_oscillator", NULL, 0, 1, {"sweep", "--param", "solver.ehl_nodes", "--from", "241", "--to", "481",
     "--steps", "2", "--preset", "kahraman-singh"}, {"--param solver.ehl_nodes has no effect", "oscillator.omega"}},

    /* the command line's numbers follow the presets' rules and words */
    {"from_incomplete", NULL, 0, 2, {"sweep", "--param", "omega_e", "--from", "1e", "--to", "2", "--steps", "3"},
     {"--from 1e: '1e' is an incomplete number (the exponent after 'e' has no digits)"}},
    {"from_leading_blank", NULL, 0, 2, {"sweep", "--param", "omega_e", "--from", " 0.5", "--to", "1", "--steps", "3"},
     {"--from  0.5: ' 0.5' is not a number"}},
    {"to_comma", NULL, 0, 2, {"sweep", "--param", "omega_e", "--from", "0.5", "--to", "1,5", "--steps", "3"},
     {"'1,5' is not a number (use a decimal point, not a comma)"}},
    {"at_incomplete", NULL, 0, 2, {"ehl", "--at", "s_mm=22e-"}, {"--at s_mm=22e-: '22e-' is an incomplete number"}},
    {"at_empty", NULL, 0, 2, {"ehl", "--at", "s_mm="}, {"'' is not a number; expected a number of millimetres"}},
    {"periods_leading_blank", NULL, 0, 2, {"run", "--periods", " 5"}, {"--periods  5: expected an integer"}},

    /* a key or a value left out */
    {"key_missing", "version = 1\n[gear]\n= 2.5\n", 0, 1, {"run", "--preset", "@P"},
     {"key_missing.ini:3", "'= 2.5' has no key before the '='", "expected 'key = value'"}},
    {"value_missing", "version = 1\n[gear]\nmodule_mm =\n", 0, 1, {"run", "--preset", "@P"},
     {"value_missing.ini:3", "[gear] module_mm = : the value is empty", "expected a number in (0, 100]"}},
    {"value_only_comment", "version = 1\n[model]\nfilm_stiffness = ; on?\n", 0, 1, {"run", "--preset", "@P"},
     {"value_only_comment.ini:3", "the value is empty", "expected on or off"}},
    {"set_key_missing", NULL, 0, 1, {"run", "--set", "gear.=2"}, {"--set gear.=2", "expected section.key=value"}},
    {"set_value_missing", NULL, 0, 1, {"run", "--set", "gear.module_mm="},
     {"--set gear.module_mm=", "the value is empty", "(0, 100]"}},

    /* ---- the same faults through the other commands ---- */
    {"ehl_truncated", "version = 1\n[gear]\nmodule_mm = 2e+", 0, 1, {"ehl", "--preset", "@P", "--json"},
     {"ehl_truncated.ini:3", "'2e+' is an incomplete number"}},
    {"ehl_binary", elf, sizeof elf - 1, 1, {"ehl", "--preset", "@P"}, {"ehl_binary.ini:1", "NUL byte"}},
    {"film_truncated", "version = 1\n[gear]\nmodule_mm = 2e+", 0, 1, {"film", "--preset", "@P", "--json"},
     {"film_truncated.ini:3", "'2e+' is an incomplete number"}},
    {"film_binary", png, sizeof png - 1, 1, {"film", "--preset", "@P"}, {"film_binary.ini:2", "control character"}},
    {"film_directory", NULL, 0, 1, {"film", "--preset", "@T/adir", "--csv", "@T/f.csv"}, {"it is a directory"}},
    {"figures_truncated", "version = 1\n[gear]\nmodule_mm = 2e+", 0, 1,
     {"figures", "--preset", "@P", "--out", "@T/figs"}, {"figures_truncated.ini:3", "'2e+' is an incomplete number"}},
    {"figures_directory", NULL, 0, 1, {"figures", "--preset", "@T/adir", "--out", "@T/figs"}, {"it is a directory"}},
    {"sweep_truncated", "version = 1\n[gear]\nmodule_mm = 2e+", 0, 1, {"sweep", SWEEP_ARGS, "--preset", "@P", "--json"},
     {"sweep_truncated.ini:3", "'2e+' is an incomplete number"}},
    {"sweep_directory", NULL, 0, 1, {"sweep", SWEEP_ARGS, "--preset", "@T/adir"}, {"it is a directory"}},
    {"tui_truncated", "version = 1\n[gear]\nmodule_mm = 2e+", 0, 1, {"tui", SCRIPT, "--preset", "@P"},
     {"tui_truncated.ini:3", "'2e+' is an incomplete number"}},
    {"tui_binary", elf, sizeof elf - 1, 1, {"tui", SCRIPT, "--preset", "@P"}, {"NUL byte"}},
    {"tui_directory", NULL, 0, 1, {"tui", SCRIPT, "--preset", "@T/adir"}, {"it is a directory"}},

    /* ---- command lines: run ---- */
    {"run_set_no_equals", NULL, 0, 1, {"run", "--set", "gear.module_mm", "--json"},
     {"--set gear.module_mm", "expected section.key=value"}},
    {"run_set_unknown_key", NULL, 0, 1, {"run", "--set", "operating.torque=300"},
     {"unknown key 'torque'", "did you mean 'operating.torque_pinion_nm'"}},
    {"run_set_unknown_section", NULL, 0, 1, {"run", "--set", "lubricant_x.eta0_pa_s=1"},
     {"unknown section 'lubricant_x'"}},
    {"run_set_long_value", NULL, 0, 1, {"run", "--set", "@LONGSET"}, {"too long", "value 10000 characters", "255"}},
    {"run_set_out_of_range", NULL, 0, 1, {"run", "--set", "gear.module_mm=-1", "--json"},
     {"module_mm", "-1 is out of range; expected a number in (0, 100]"}},
    {"run_set_hex", NULL, 0, 1, {"run", "--set", "operating.speed_pinion_rpm=0x3e8"}, {"hexadecimal"}},
    {"run_set_missing_value", NULL, 0, 2, {"run", "--set"}, {"--set needs a value"}},
    {"run_preset_missing_value", NULL, 0, 2, {"run", "--preset"}, {"--preset needs a value"}},
    {"run_periods_missing_value", NULL, 0, 2, {"run", "--json", "--periods"}, {"--periods needs a value"}},
    {"run_periods_0", NULL, 0, 2, {"run", "--periods", "0", "--json"}, {"--periods 0", "[1, 1000000]"}},
    {"run_periods_exponent", NULL, 0, 2, {"run", "--periods", "1e3"}, {"--periods 1e3", "an integer"}},
    {"run_periods_huge", NULL, 0, 2, {"run", "--periods", "99999999999999999999"}, {"[1, 1000000]"}},
    {"run_model_bad", NULL, 0, 2, {"run", "--model", "quantum"},
     {"conventional, stiffness, normal, tangential or enhanced"}},
    {"run_switch_bad", NULL, 0, 2, {"run", "--film-stiffness", "maybe"}, {"--film-stiffness maybe", "on or off"}},
    {"run_all_with_csv", NULL, 0, 2, {"run", "--model", "all", "--csv", "@T/all.csv"}, {"cannot be combined"}},
    {"run_unknown_option", NULL, 0, 2, {"run", "--frobnicate"}, {"unknown option '--frobnicate'"}},
    {"run_too_many_sets", NULL, 0, 2, {"run", "@MANYSETS"}, {"too many --set options"}},

    /* ---- ehl ---- */
    {"ehl_at_missing_value", NULL, 0, 2, {"ehl", "--at"}, {"--at needs a value"}},
    {"ehl_at_bad", NULL, 0, 2, {"ehl", "--at", "middle", "--json"}, {"approach, pitch, recession or s_mm=VALUE"}},
    {"ehl_at_not_number", NULL, 0, 2, {"ehl", "--at", "s_mm=abc"}, {"'abc' is not a number; expected a number of millimetres"}},
    {"ehl_at_hex", NULL, 0, 2, {"ehl", "--at", "s_mm=0x16"}, {"'0x16' is not a number"}},
    {"ehl_at_outside", NULL, 0, 1, {"ehl", "--at", "s_mm=50", "--json"},
     {"path of contact runs from A = 19.2389 mm to E = 32.6744 mm"}},
    {"ehl_nodes_low", NULL, 0, 2, {"ehl", "--nodes", "20"}, {"--nodes 20", "[33, 16385]"}},
    {"ehl_nodes_missing_value", NULL, 0, 2, {"ehl", "--nodes"}, {"--nodes needs a value"}},
    {"ehl_unknown_option", NULL, 0, 2, {"ehl", "--newtonion"}, {"unknown option '--newtonion'"}},
    {"ehl_set_bad", NULL, 0, 1, {"ehl", "--set", "lubricant.eta0_pa_s=0"}, {"eta0_pa_s", "(0, 10000]"}},

    /* ---- film ---- */
    {"film_csv_missing_value", NULL, 0, 2, {"film", "--csv"}, {"--csv needs a value"}},
    {"film_unknown_option", NULL, 0, 2, {"film", "--nodes", "121"}, {"unknown option '--nodes'"}},
    {"film_increment_tiny", NULL, 0, 1, {"film", "--set", "model.film_increment=1e-5", "--json"},
     {"film_increment", "lost in the EHL solver's tolerance", "use 0 for the load derivatives"}},
    {"film_increment_negative", NULL, 0, 1, {"film", "--set", "model.film_increment=-0.01", "--json"},
     {"film_increment", "[0, 0.02]"}},
    {"film_set_unknown", NULL, 0, 1, {"film", "--set", "solver.ehl_node=121"}, {"did you mean 'solver.ehl_nodes'"}},

    /* ---- figures ---- */
    {"figures_dpi_low", NULL, 0, 2, {"figures", "--dpi", "5", "--out", "@T/figs"}, {"--dpi 5", "[72, 600]"}},
    {"figures_dpi_hex", NULL, 0, 2, {"figures", "--dpi", "0x96", "--out", "@T/figs"}, {"--dpi 0x96"}},
    {"figures_dpi_missing_value", NULL, 0, 2, {"figures", "--out", "@T/figs", "--dpi"}, {"--dpi needs a value"}},
    {"figures_format_bad", NULL, 0, 2, {"figures", "--format", "gif", "--out", "@T/figs"}, {"png, svg or pdf"}},
    {"figures_only_unknown", NULL, 0, 2, {"figures", "--only", "nosuch", "--out", "@T/figs"},
     {"no figure called 'nosuch'"}},
    {"figures_only_empty", NULL, 0, 2, {"figures", "--only", ",", "--out", "@T/figs", "--json"},
     {"no figure selected"}},
    {"figures_only_outside_group", NULL, 0, 2,
     {"figures", "--only", "basin-of-attraction", "--group", "paper", "--out", "@T/figs"}, {"no figure selected"}},
    {"figures_out_is_file", NULL, 0, 1, {"figures", "--out", "@T/afile"}, {"afile is not a directory"}},
    {"figures_out_under_file", NULL, 0, 1, {"figures", "--out", "@T/afile/figs"}, {"Not a directory"}},
    {"figures_unknown_option", NULL, 0, 2, {"figures", "--dpi=150", "--size", "3"}, {"unknown option '--size'"}},

    /* ---- sweep ---- */
    {"sweep_needs_steps", NULL, 0, 2, {"sweep", "--param", "omega_e", "--from", "0.5", "--to", "1"},
     {"needs --param KEY --from A --to B --steps N"}},
    {"sweep_steps_1", NULL, 0, 2, {"sweep", "--param", "omega_e", "--from", "0.5", "--to", "1", "--steps", "1"},
     {"--steps 1", "[2, 100000]"}},
    {"sweep_from_equals_to", NULL, 0, 2, {"sweep", "--param", "omega_e", "--from", "1", "--to", "1", "--steps", "3"},
     {"--from must be below --to"}},
    {"sweep_from_comma", NULL, 0, 2, {"sweep", "--param", "omega_e", "--from", "0,5", "--to", "1", "--steps", "3"},
     {"--from 0,5", "expected a number"}},
    {"sweep_from_hex", NULL, 0, 2, {"sweep", "--param", "omega_e", "--from", "0x1", "--to", "2", "--steps", "3"},
     {"--from 0x1"}},
    {"sweep_param_unknown", NULL, 0, 1, {"sweep", "--param", "operating.speed_pinon_rpm", "--from", "1", "--to", "2",
     "--steps", "3", "--json"}, {"did you mean operating.speed_pinion_rpm"}},
    {"sweep_param_switch", NULL, 0, 1, {"sweep", "--param", "model.film_stiffness", "--from", "0", "--to", "1",
     "--steps", "2"}, {"cannot be swept"}},
    {"sweep_param_range", NULL, 0, 1, {"sweep", "--param", "operating.speed_pinion_rpm", "--from", "-5", "--to",
     "2", "--steps", "3"}, {"-5 is out of range", "(0, 1000000]"}},
    {"sweep_direction_bad", NULL, 0, 2, {"sweep", SWEEP_ARGS, "--direction", "sideways"}, {"up, down or both"}},
    {"sweep_continuation_bad", NULL, 0, 2, {"sweep", SWEEP_ARGS, "--continuation", "maybe"}, {"on or off"}},
    {"sweep_threads_0", NULL, 0, 2, {"sweep", SWEEP_ARGS, "--threads", "0"}, {"--threads 0", "[1, 1024]"}},
    {"sweep_transient_negative", NULL, 0, 2, {"sweep", SWEEP_ARGS, "--transient", "-1"}, {"[0, 1000000]"}},
    {"sweep_x0_bad", NULL, 0, 2, {"sweep", SWEEP_ARGS, "--x0", "inf"}, {"--x0 inf", "expected a number"}},
    {"sweep_lyapunov_value", NULL, 0, 2, {"sweep", SWEEP_ARGS, "--lyapunov=off"}, {"unknown option '--lyapunov=off'"}},
    {"sweep_steps_missing_value", NULL, 0, 2, {"sweep", "--param", "omega_e", "--steps"}, {"--steps needs a value"}},
    {"sweep_unknown_option", NULL, 0, 2, {"sweep", SWEEP_ARGS, "--values", "3"}, {"unknown option '--values'"}},
    {"sweep_quasi_static", NULL, 0, 1, {"sweep", "--param", "operating.speed_pinion_rpm", "--from", "0.001", "--to",
     "1", "--steps", "2"}, {"quasi-static", "speed_pinion_rpm = 0.001"}},

    /* ---- bench ---- */
    {"bench_runs_0", NULL, 0, 2, {"bench", "--runs", "0"}, {"--runs 0", "[1, 100000]"}},
    {"bench_runs_bad", NULL, 0, 2, {"bench", "--runs", "ten", "--json"}, {"--runs ten"}},
    {"bench_runs_missing_value", NULL, 0, 2, {"bench", "--runs"}, {"--runs needs a value"}},
    {"bench_only_unknown", NULL, 0, 2, {"bench", "--only", "nosuch", "--json"}, {"no benchmark named 'nosuch'"}},
    {"bench_unknown_option", NULL, 0, 2, {"bench", "--repeat", "3"}, {"unknown option '--repeat'"}},

    /* ---- tui (scripted) ---- */
    {"tui_script_missing_value", NULL, 0, 2, {"tui", "--script"}, {"--script needs a value"}},
    {"tui_script_missing", NULL, 0, 1, {"tui", "--script", "@T/nosuch.txt"}, {"nosuch.txt", "No such file"}},
    {"tui_script_directory", NULL, 0, 1, {"tui", "--script", "@T/adir"}, {"it is a directory"}},
    {"tui_set_bad", NULL, 0, 1, {"tui", SCRIPT, "--set", "gear.module_mm=0"}, {"(0, 100]"}},
    {"tui_unknown_option", NULL, 0, 2, {"tui", SCRIPT, "--scrpt"}, {"unknown option '--scrpt'"}},
    {"tui_needs_terminal", NULL, 0, 2, {"tui"}, {"needs a terminal"}},

    /* ---- command lines: map ---- */
#define MAP_ARGS "--x", "omega_e", "--x-from", "0.5", "--x-to", "1.5", "--x-steps", "3"
    {"map_same_key", NULL, 0, 1, {"map", MAP_ARGS, "--y", "operating.speed_pinion_rpm", "--y-from", "500", "--y-to",
     "900", "--y-steps", "2"}, {"both axes set operating.speed_pinion_rpm", "two different parameters"}},
    {"map_switch_key", NULL, 0, 1, {"map", MAP_ARGS, "--y", "model.film_stiffness", "--y-from", "0", "--y-to", "1",
     "--y-steps", "2"}, {"--y model.film_stiffness"}},
    {"map_unknown_key", NULL, 0, 1, {"map", MAP_ARGS, "--y", "operating.torque", "--y-from", "100", "--y-to", "200",
     "--y-steps", "2"}, {"--y operating.torque", "torque_pinion_nm"}},
    {"map_zero_steps", NULL, 0, 2, {"map", MAP_ARGS, "--y", "f_m", "--y-from", "0.1", "--y-to", "0.2", "--y-steps",
     "0"}, {"--y-steps 0", "expected an integer in [2, 10000]"}},
    {"map_negative_steps", NULL, 0, 2, {"map", "--x", "omega_e", "--x-from", "0.5", "--x-to", "1.5", "--x-steps",
     "-4", "--y", "f_m", "--y-from", "0.1", "--y-to", "0.2", "--y-steps", "2"}, {"--x-steps -4"}},
    {"map_reversed", NULL, 0, 1, {"map", MAP_ARGS, "--y", "f_m", "--y-from", "0.2", "--y-to", "0.1", "--y-steps",
     "2"}, {"--y-from 0.2 --y-to 0.1", "from below to"}},
    {"map_missing_axis", NULL, 0, 2, {"map", MAP_ARGS}, {"needs --x KEY", "--y KEY"}},
    {"map_continuation", NULL, 0, 2, {"map", MAP_ARGS, "--y", "f_m", "--y-from", "0.1", "--y-to", "0.2",
     "--y-steps", "2", "--continuation", "sideways"}, {"--continuation sideways", "up, down, both or off"}},
    {"map_hours", NULL, 0, 1, {"map", "--x", "omega_e", "--x-from", "0.2", "--x-to", "1.6", "--x-steps", "1000",
     "--y", "f_m", "--y-from", "0.05", "--y-to", "0.3", "--y-steps", "1000", "--sampled", "10"},
     {"would take about", "hours", "tribodyn-mpi map"}},
    {"map_compare_conventional", NULL, 0, 2, {"map", MAP_ARGS, "--y", "f_m", "--y-from", "0.1", "--y-to", "0.2",
     "--y-steps", "2", "--compare", "conventional"}, {"no oil-film term to compare"}},
    {"map_cell_refused", NULL, 0, 1, {"map", MAP_ARGS, "--y", "gear.teeth_pinion", "--y-from", "5", "--y-to", "30",
     "--y-steps", "3"}, {"--y gear.teeth_pinion = 5"}},

    /* ---- no command ---- */
    {"unknown_command", NULL, 0, 2, {"frobnicate"}, {"unknown command 'frobnicate'"}},

    /* ---- issue 13: numbers ---- */
    /* a result that is not finite is a failed computation naming the key (before: rms inf, exit 0) */
    {"num_backlash_overflow", NULL, 0, 1, {"run", "--set", "operating.backlash_um=1e-300"},
     {"not finite", "operating.backlash_um = 1e-300"}},
    {"num_backlash_overflow_json", NULL, 0, 1, {"run", "--set", "operating.backlash_um=1e-300", "--json"},
     {"not finite", "operating.backlash_um"}},
    /* records refused by count before allocating (before: "out of memory for 0 samples"; 600: 25 GB allocated) */
    {"num_records_2000", NULL, 0, 1, {"run", "--periods", "1000000", "--set", "solver.samples_per_period=2000"},
     {"2e+09 samples", "82.1 GB", "fewer samples per period"}},
    {"num_records_600", NULL, 0, 1, {"run", "--periods", "1000000", "--set", "solver.samples_per_period=600",
     "--json"}, {"6e+08 samples", "24.7 GB", "integrate fewer periods"}},
    /* floors where the derived numbers underflowed (before: "the load is -nan", "w_e = -nan") */
    {"num_face_width_tiny", NULL, 0, 1, {"ehl", "--set", "gear.face_width_mm=1e-320"},
     {"face_width_mm", "[0.001, 5000]"}},
    {"num_modulus_tiny", NULL, 0, 1, {"film", "--set", "gear.reduced_modulus_gpa=1e-320", "--json"},
     {"reduced_modulus_gpa", "[0.1, 2000]"}},
    {"num_density_tiny", NULL, 0, 1, {"run", "--set", "gear.density_kg_m3=1e-320"}, {"density_kg_m3", "[100, 50000]"}},
    {"num_torque_tiny", NULL, 0, 1, {"run", "--set", "operating.torque_pinion_nm=1e-300"},
     {"torque_pinion_nm", "[0.001, 10000000]"}},
    {"num_speed_underflow_ehl", NULL, 0, 1, {"ehl", "--set", "operating.speed_pinion_rpm=1e-320"},
     {"underflows", "operating.speed_pinion_rpm"}},
    {"num_speed_underflow_run", NULL, 0, 1, {"run", "--set", "operating.speed_pinion_rpm=1e-320"},
     {"cannot be formed", "operating.speed_pinion_rpm"}},
    {"num_eta0_underflow", NULL, 0, 1, {"ehl", "--set", "lubricant.eta0_pa_s=1e-320"},
     {"underflows", "lubricant.eta0_pa_s"}},
    /* advice the user can follow (before: "root_radius_coefficient ... at most -0.1778") */
    {"num_dedendum_deep", NULL, 0, 1, {"run", "--set", "gear.dedendum_coefficient=2.5"},
     {"dedendum_coefficient = 2.5", "below 2.158"}},
    {"num_module_tiny", NULL, 0, 1, {"film", "--set", "gear.module_mm=0.001"},
     {"bore_radius_pinion_mm below 0.02925 mm", "gear.module_mm"}},
    /* settings the results must not depend on: refused outside the range where they do not (before: 0.5 accepted,
     * k_o 48 % off the derivatives') */
    {"num_film_increment_large", NULL, 0, 1, {"film", "--set", "model.film_increment=0.5", "--json"},
     {"film_increment", "[0, 0.02]"}},
    {"num_samples_few", NULL, 0, 1, {"run", "--set", "solver.samples_per_period=8"},
     {"samples_per_period", "[16, 4096]"}},
    {"num_sweep_samples_few", NULL, 0, 2, {"sweep", SWEEP_ARGS, "--samples", "8"}, {"--samples 8", "[16, 4096]"}},
    {"num_film_increment_tiny", NULL, 0, 1, {"run", "--model", "enhanced", "--set", "model.film_increment=1e-12"},
     {"film_increment = 1e-12", "from 0.001 to 0.02"}},
};

#define NCASES ((int)(sizeof cases / sizeof cases[0]))

static bool unreadable_skipped;

/* The preset files, the script and the fixtures, made once before the
 * catalogue so that a single snapshot stands for "before". */
static void make_fixtures(void)
{
    for (int i = 0; i < NCASES; i++) {
        const cat_case *c = &cases[i];
        if (!c->text)
            continue;
        char name[128];
        snprintf(name, sizeof name, "%s.ini", c->name);
        if (strcmp(c->text, "@LONGLINE") == 0 || strcmp(c->text, "@LONGVALUE") == 0) {
            size_t n = strcmp(c->text, "@LONGLINE") == 0 ? 100000 : 10000;
            const char *head = "version = 1\n[gear]\nmodule_mm = ";
            size_t lh = strlen(head);
            char *buf = malloc(lh + n + 2);
            if (!buf)
                fail_msg("out of memory");
            /* a byte buffer written with its length, no terminator wanted */
            memcpy(buf, head, lh); // NOLINT(bugprone-not-null-terminated-result)
            memset(buf + lh, '2', n);
            buf[lh + n] = '\n';
            write_file(name, buf, lh + n + 1);
            free(buf);
        } else {
            write_file(name, c->text, c->len ? c->len : strlen(c->text));
        }
    }
    write_file("script.txt", "key q\n", 6);
    write_file("afile", "a regular file\n", 15);
    char path[512];
    snprintf(path, sizeof path, "%s/adir", tmpdir);
    assert_int_equal(mkdir(path, 0755), 0);
    /* chmod 000 does not stop root (CAP_DAC_OVERRIDE): try it and skip that one case if it reads */
    snprintf(path, sizeof path, "%s/unreadable.ini", tmpdir);
    assert_int_equal(chmod(path, 0), 0);
    unreadable_skipped = !refused_to_child(path, O_RDONLY);
}

/* argv of a case with the placeholders filled in; the strings live in store */
static int expand(const cat_case *c, const char **argv, char store[][512], char **big)
{
    int n = 0;
    argv[n++] = "tribodyn";
    for (int k = 0; k < MAX_ARGS && c->args[k] && n < ARGV_MAX - 1; k++) {
        const char *a = c->args[k];
        if (strcmp(a, "@P") == 0) {
            snprintf(store[n], 512, "%s/%s.ini", tmpdir, c->name);
            argv[n] = store[n];
        } else if (strncmp(a, "@T", 2) == 0) {
            snprintf(store[n], 512, "%s%s", tmpdir, a + 2);
            argv[n] = store[n];
        } else if (strcmp(a, "@LONGSET") == 0) {
            const char *head = "gear.module_mm=";
            *big = malloc(strlen(head) + 10001);
            strcpy(*big, head);
            memset(*big + strlen(head), '1', 10000);
            (*big)[strlen(head) + 10000] = '\0';
            argv[n] = *big;
        } else if (strcmp(a, "@MANYSETS") == 0) {
            for (int m = 0; m < 129 && n < ARGV_MAX - 1; m++) /* the limit is 128 */
                argv[n++] = "--set=operating.torque_pinion_nm=300";
            continue;
        } else {
            argv[n] = a;
        }
        n++;
    }
    argv[n] = NULL;
    return n;
}

/* "nan" or "inf" as a word of their own (as printf writes them), not in "infinite" or "information" */
static bool shows_non_finite(const char *text)
{
    static const char *const words[] = {"nan", "inf"};
    for (int w = 0; w < 2; w++)
        for (const char *s = strstr(text, words[w]); s; s = strstr(s + 1, words[w])) {
            bool before = s > text && ((s[-1] >= 'a' && s[-1] <= 'z') || (s[-1] >= 'A' && s[-1] <= 'Z'));
            bool after = (s[3] >= 'a' && s[3] <= 'z') || (s[3] >= 'A' && s[3] <= 'Z');
            if (!before && !after)
                return true;
        }
    return false;
}

static void check_case(const cat_case *c, const proc *p, const char *before, int *failures)
{
    char why[4096] = "";
    size_t used = 0;
#define WHY(...) used += (size_t)snprintf(why + used, used < sizeof why ? sizeof why - used : 0, __VA_ARGS__)
    if (p->status != c->status)
        WHY("exit status %d, expected %d; ", p->status, c->status);
    if (p->status >= 128)
        WHY("killed by signal %d (%s); ", p->status - 128, p->status - 128 == SIGALRM ? "timeout: a hang" : "a crash");
    /* a case that must succeed (status 0: input that is valid, however
     * unusual) has its words in the result on stdout, and no message */
    const char *words = c->status == 0 ? p->text[0] : p->text[1];
    if (c->status == 0 && p->text[1][0])
        WHY("wrote to stderr; ");
    if (c->status != 0 && p->text[0][0])
        WHY("wrote to stdout (%.120s); ", p->text[0]);
    if (c->status != 0 && strncmp(p->text[1], "tribodyn", 8) != 0)
        WHY("the message does not start with 'tribodyn'; ");
    if (strlen(p->text[1]) > 2000)
        WHY("the message is %zu characters long; ", strlen(p->text[1]));
    for (int k = 0; k < 3 && c->expect[k]; k++)
        if (!strstr(words, c->expect[k]))
            WHY("the %s lacks \"%s\"; ", c->status == 0 ? "output" : "message", c->expect[k]);
    /* a message may quote what the user wrote ("--x0 inf"), never compute it */
    bool quoted = c->text && shows_non_finite(c->text);
    for (int k = 0; k < MAX_ARGS && c->args[k]; k++)
        quoted = quoted || shows_non_finite(c->args[k]);
    if (!quoted && shows_non_finite(p->text[1]))
        WHY("the message shows nan or inf; ");
    if (before) {
        char *after = snapshot();
        if (strcmp(before, after) != 0)
            WHY("the temporary directory changed:\n--- before\n%s--- after\n%s", before, after);
        free(after);
    }
#undef WHY
    if (why[0]) {
        print_message("FAIL %s: %s\n  stderr: %.600s\n", c->name, why, p->text[1]);
        (*failures)++;
    }
}

static void catalogue(void **state)
{
    (void)state;
    make_fixtures();
    char *before = snapshot();
    int failures = 0, counted[9] = {0};
    static const char *const commands[9] = {"run", "ehl", "film", "figures", "sweep", "bench", "tui", "map", "other"};
    for (int start = 0; start < NCASES; start += PARALLEL) {
        int batch = NCASES - start < PARALLEL ? NCASES - start : PARALLEL;
        proc ps[PARALLEL] = {0};
        char *big[PARALLEL] = {NULL};
        static char store[PARALLEL][ARGV_MAX][512];
        int live = 0;
        const cat_case *live_case[PARALLEL];
        for (int b = 0; b < batch; b++) {
            const cat_case *c = &cases[start + b];
            int cmd = 8;
            for (int k = 0; k < 8; k++)
                if (strcmp(c->args[0], commands[k]) == 0)
                    cmd = k;
            counted[cmd]++;
            if (strcmp(c->name, "unreadable") == 0 && unreadable_skipped) {
                print_message("skipped case unreadable: CAP_DAC_OVERRIDE could not be dropped, chmod 000 "
                              "does not stop reading\n");
                continue;
            }
            const char *argv[ARGV_MAX];
            expand(c, argv, store[b], &big[b]);
            proc_start(&ps[live], argv, NULL, 0);
            live_case[live++] = c;
        }
        procs_wait(ps, live);
        /* one snapshot per batch; a change is pinned on its case by running them again one by one */
        char *after = snapshot();
        bool changed = strcmp(before, after) != 0;
        free(after);
        for (int b = 0; b < live; b++) {
            check_case(live_case[b], &ps[b], changed ? NULL : before, &failures);
            proc_free(&ps[b]);
        }
        for (int b = 0; b < batch; b++)
            free(big[b]);
        if (changed) {
            print_message("a case of %s..%s changed the temporary directory; running them one by one\n",
                          cases[start].name, cases[start + batch - 1].name);
            for (int b = 0; b < live; b++) {
                const cat_case *c = live_case[b];
                char *now = snapshot();
                char *one = NULL;
                static char st1[ARGV_MAX][512];
                const char *argv[ARGV_MAX];
                expand(c, argv, st1, &one);
                proc p = run(argv);
                check_case(c, &p, now, &failures);
                proc_free(&p);
                free(one);
                free(now);
            }
            free(before);
            before = snapshot();
            failures++;
        }
    }
    free(before);
    print_message("catalogue: %d cases (run %d, ehl %d, film %d, figures %d, sweep %d, bench %d, tui %d, map %d, "
                  "other %d)\n",
                  NCASES, counted[0], counted[1], counted[2], counted[3], counted[4], counted[5], counted[6],
                  counted[7], counted[8]);
    if (failures)
        fail_msg("%d catalogue cases failed (see above)", failures);
}

/* ---- physically meaningless but parseable parameters ---- */

/* Small EHL settings: the film table in a fraction of a second. */
#define SMALL "--set", "solver.ehl_nodes=121", "--set", "solver.path_positions=40"

typedef struct {
    const char *name;
    const char *args[MAX_ARGS];
    const char *error;      /* exit 1 with this in the message, or (NULL) exit 0 with a flag in the output */
    const char *flag;       /* with exit 0: a JSON key whose value must be > 0 (or false), or text for text output */
} physics_case;

/* 0.5777 by hand: (sqrt(ra1^2 - rb1^2) + sqrt(ra2^2 - rb2^2) - a sin 20 deg) /
 * (pi m cos 20 deg) with tip radii r + 0.3 m, 61/101 teeth, m = 2.5 mm */
static const physics_case physics[] = {
    {"contact ratio below 1", {"run", "--set", "gear.addendum_coefficient=0.3", "--json"}, "contact ratio 0.5777 is below 1", NULL},
    {"contact ratio below 1 (ehl)", {"ehl", "--set", "gear.addendum_coefficient=0.3", "--json"}, "is below 1", NULL},
    {"contact ratio below 1 (film)", {"film", SMALL, "--set", "gear.addendum_coefficient=0.3", "--json"}, "is below 1", NULL},
    {"undercut", {"run", "--set", "gear.teeth_pinion=8", "--json"}, "the pinion is undercut", NULL},
    {"undercut (ehl)", {"ehl", "--set", "gear.teeth_pinion=8"}, "undercut", NULL},
    {"tip interference", {"run", "--set", "gear.profile_shift_pinion=-1", "--json"}, "tip interference", NULL},
    {"pointed teeth", {"film", SMALL, "--set", "gear.addendum_coefficient=2", "--json"}, "pointed", NULL},
    {"film vanishes: eta0 tiny (ehl)", {"ehl", SMALL, "--set", "lubricant.eta0_pa_s=1e-9", "--json"},
     "the oil film vanishes", NULL},
    {"film vanishes: eta0 tiny (film)", {"film", SMALL, "--set", "lubricant.eta0_pa_s=1e-9", "--json"},
     "the oil film vanishes", NULL},
    {"film vanishes: eta0 tiny (run)", {"run", "--model", "enhanced", SMALL, "--set", "lubricant.eta0_pa_s=1e-9",
     "--json"}, "the oil film vanishes", NULL},
    {"film vanishes: speed tiny (ehl)", {"ehl", SMALL, "--set", "operating.speed_pinion_rpm=1e-6", "--json"},
     "the oil film vanishes", NULL},
    {"film vanishes: speed tiny (film)", {"film", SMALL, "--set", "operating.speed_pinion_rpm=1e-6", "--json"},
     "the oil film vanishes", NULL},
    {"speed tiny (run, conventional)", {"run", "--set", "operating.speed_pinion_rpm=1e-6", "--json"},
     "quasi-static", NULL},
    {"speed tiny (run, oscillator)", {"run", "--set", "oscillator.enabled=on", "--set", "oscillator.omega=1e-7",
     "--json"}, "quasi-static", NULL},
    {"speed huge (ehl)", {"ehl", SMALL, "--set", "operating.speed_pinion_rpm=1e6", "--json"}, "EHL solver diverged", NULL},
    {"speed huge (run)", {"run", "--model", "enhanced", SMALL, "--set", "operating.speed_pinion_rpm=1e6", "--json"},
     "EHL solver diverged", NULL},
    {"torque huge (ehl)", {"ehl", SMALL, "--set", "operating.torque_pinion_nm=1e7", "--json"}, "did not converge", NULL},
    /* diverged, or converged on a film that vanishes: refused either way */
    {"torque huge (film)", {"film", SMALL, "--set", "operating.torque_pinion_nm=1e7", "--json"}, "EHL", NULL},
    {"torque huge (run)", {"run", "--model", "enhanced", SMALL, "--set", "operating.torque_pinion_nm=1e7", "--json"},
     "EHL", NULL},
    /* parseable, computable, and dubious: a warning travels with the numbers */
    {"heavy load (film)", {"film", SMALL, "--set", "operating.torque_pinion_nm=1e4", "--json"}, NULL, "invalid"},
    {"heavy load (film, text)", {"film", SMALL, "--set", "operating.torque_pinion_nm=1e4"}, NULL,
     "have a film term that is not positive"},
    {"heavy load (run)", {"run", "--model", "enhanced", SMALL, "--set", "operating.torque_pinion_nm=1e4", "--json"},
     NULL, "film_table.invalid"},
    {"heavy load (run, text)", {"run", "--model", "normal", SMALL, "--set", "operating.torque_pinion_nm=1e4"}, NULL,
     "non-positive film term"},

    /* ---- issue 13: numbers ---- */
    /* computed, finite and not physical: valid false with the reason (before: 87 mm of tooth deflection, unflagged) */
    {"teeth deflect beyond elastic: face width 1 um", {"run", "--set", "gear.face_width_mm=0.001", "--json"}, NULL,
     "valid"},
    {"teeth deflect beyond elastic: face width 1 um (text)", {"run", "--set", "gear.face_width_mm=0.001"}, NULL,
     "not physical"},
    {"teeth deflect beyond elastic: STE 10 mm", {"run", "--set", "operating.ste_amplitude_um=1e4", "--json"}, NULL,
     "valid"},
    {"DTE wider than a tooth: backlash 5 mm", {"run", "--set", "operating.backlash_um=5000", "--json"}, NULL, "valid"},
    {"back-side contact beyond elastic (sweep)", {"sweep", "--param", "omega_e", "--from", "0.93", "--to", "0.97",
     "--steps", "3", "--direction", "up", "--json"}, NULL, "up.valid"},
    {"back-side contact beyond elastic (sweep, text)", {"sweep", "--param", "omega_e", "--from", "0.93", "--to", "0.97",
     "--steps", "3", "--direction", "up"}, NULL, "not physical"},
    /* a value whose result is not finite: flagged in the output, named on stderr, exit 1 (before: null, exit 0) */
    {"a value fails (sweep)", {"sweep", "--param", "operating.backlash_um", "--from", "1e-300", "--to", "20", "--steps",
     "3", "--transient", "50", "--sampled", "20", "--json"}, "values swept failed", NULL},
};

/* Every null in the JSON (the writer's NaN and infinity), by path. */
static void find_nulls(const mj_value *v, const char *path, char *out, size_t size)
{
    char sub[256];
    if (v->type == MJ_NULL) {
        size_t n = strlen(out);
        snprintf(out + n, size - n, "%s ", path);
    } else if (v->type == MJ_OBJECT) {
        for (size_t i = 0; i < v->count; i++) {
            snprintf(sub, sizeof sub, "%s%s%s", path, path[0] ? "." : "", v->keys[i]);
            find_nulls(&v->items[i], sub, out, size);
        }
    } else if (v->type == MJ_ARRAY) {
        for (size_t i = 0; i < v->count; i++) {
            snprintf(sub, sizeof sub, "%s[%zu]", path, i);
            find_nulls(&v->items[i], sub, out, size);
        }
    }
}

/* The value at "a.b" in the JSON. */
static const mj_value *json_path(const mj_value *j, const char *path)
{
    char buf[128];
    snprintf(buf, sizeof buf, "%s", path);
    const mj_value *v = j;
    for (char *save = NULL, *k = strtok_r(buf, ".", &save); k && v; k = strtok_r(NULL, ".", &save))
        v = mj_get(v, k);
    /* cppcheck-suppress CastIntegerToAddressAtReturn ; v is a pointer (mj_get's), cppcheck loses the type */
    return v;
}

/* An array holding false (a per-value "valid"). */
static bool any_false(const mj_value *a)
{
    for (size_t i = 0; i < a->count; i++)
        if (a->items[i].type == MJ_BOOL && a->items[i].number == 0)
            return true;
    return false;
}

/* A "valid" key anywhere in the JSON that is false or holds false. */
static bool any_invalid(const mj_value *v)
{
    if (v->type == MJ_OBJECT) {
        for (size_t i = 0; i < v->count; i++) {
            const mj_value *it = &v->items[i];
            if (strcmp(v->keys[i], "valid") == 0 &&
                ((it->type == MJ_BOOL && it->number == 0) || (it->type == MJ_ARRAY && any_false(it))))
                return true;
            if (any_invalid(it))
                return true;
        }
    }
    return false;
}

/* An empty string when the outcome of c is right, else why not. */
static void judge_physics(const physics_case *c, bool json, const proc *p, char *why, size_t size)
{
    why[0] = '\0';
    if (p->status >= 128) {
        snprintf(why, size, "killed by signal %d", p->status - 128);
    } else if (c->error) {
        mj_value *j = NULL;
        size_t at = 0;
        if (p->status != 1)
            snprintf(why, size, "exit %d, expected 1", p->status);
        else if (!strstr(p->text[1], c->error))
            snprintf(why, size, "the message lacks \"%s\"", c->error);
        else if (p->text[0][0] && !(json && (j = mj_parse(p->text[0], &at)) &&
                                     ((mj_get(j, "converged") && mj_get(j, "converged")->type == MJ_BOOL &&
                                       !mj_get(j, "converged")->number) ||
                                      any_invalid(j))))
            /* after a failure stdout is empty, or a whole result marked converged = false, or results with
             * the failed values marked valid = false */
            snprintf(why, size, "stdout holds output that is not flagged: %.200s", p->text[0]);
        mj_free(j);
    } else if (p->status != 0) {
        snprintf(why, size, "exit %d, expected 0 with a warning", p->status);
    } else if (json) {
        size_t at = 0;
        mj_value *j = mj_parse(p->text[0], &at);
        if (!j) {
            snprintf(why, size, "invalid JSON at %zu", at);
        } else {
            const mj_value *flag = json_path(j, c->flag);
            bool flagged = flag && ((flag->type == MJ_NUMBER && flag->number > 0) ||
                                    (flag->type == MJ_BOOL && flag->number == 0) ||
                                    (flag->type == MJ_ARRAY && any_false(flag)));
            char nulls[1024] = "";
            find_nulls(j, "", nulls, sizeof nulls);
            if (!flagged)
                snprintf(why, size, "the warning %s is not set", c->flag);
            /* null is a number that is not finite: allowed only beside the flag (which counts
             * them) and where the contract says null (no film table, not settled, no first peak) */
            for (char *save = NULL, *t = strtok_r(nulls, " ", &save); t && !why[0]; t = strtok_r(NULL, " ", &save))
                if (strcmp(t, "film_table") != 0 && strcmp(t, "settling_periods") != 0 &&
                    strcmp(t, "settling_poincare_periods") != 0 && strcmp(t, "first_peak_x") != 0 &&
                    strcmp(t, "first_peak_periods") != 0 && !flagged)
                    snprintf(why, size, "null at %s without a warning", t);
            mj_free(j);
        }
    } else if (!strstr(p->text[0], c->flag) || !strcasestr(p->text[0], "warning")) {
        snprintf(why, size, "the output lacks the warning \"%s\"", c->flag);
    }
    if (!json && (strstr(p->text[0], " nan") || strstr(p->text[0], "-nan") || strstr(p->text[0], " inf") ||
                  strstr(p->text[0], "-inf")))
        snprintf(why + strlen(why), size - strlen(why), "; NaN or infinity printed");
}

static void physically_meaningless(void **state)
{
    (void)state;
    int failures = 0;
    const int n = (int)(sizeof physics / sizeof physics[0]);
    for (int start = 0; start < n; start += PARALLEL) {
        int batch = n - start < PARALLEL ? n - start : PARALLEL;
        proc ps[PARALLEL] = {0};
        bool json[PARALLEL];
        for (int b = 0; b < batch; b++) {
            const physics_case *c = &physics[start + b];
            const char *argv[MAX_ARGS + 1] = {"tribodyn"};
            int k = 0;
            for (; k < MAX_ARGS && c->args[k]; k++)
                argv[k + 1] = c->args[k];
            argv[k + 1] = NULL;
            json[b] = strcmp(argv[k], "--json") == 0;
            proc_start(&ps[b], argv, NULL, 0);
        }
        procs_wait(ps, batch);
        for (int b = 0; b < batch; b++) {
            char why[2048];
            judge_physics(&physics[start + b], json[b], &ps[b], why, sizeof why);
            if (why[0]) {
                print_message("FAIL %s: %s\n  stderr: %.400s\n", physics[start + b].name, why, ps[b].text[1]);
                failures++;
            }
            proc_free(&ps[b]);
        }
    }
    if (failures)
        fail_msg("%d physics cases failed (see above)", failures);
}

/* ---- output faults ---- */

static void path_in(char *buf, size_t size, const char *name)
{
    snprintf(buf, size, "%s/%s", tmpdir, name);
}

/* no NAME.tmp-XXXXXX left behind in dir */
static void assert_no_temporaries(const char *dir)
{
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "ls -a '%s' | grep -q '\\.tmp-'", dir);
    if (system(cmd) == 0)
        fail_msg("a temporary file was left in %s", dir);
}

/* A device that fails every write with ENOSPC: a private /dev/full when
 * we may make one (root), else /dev/full itself (then we are not root and
 * cannot replace it by mistake). */
static const char *full_device(char *buf, size_t size)
{
    path_in(buf, size, "full");
    if (mknod(buf, S_IFCHR | 0666, makedev(1, 7)) == 0)
        return buf;
    return "/dev/full";
}

static void expect_fail(const char *const *argv, long fsize, const char *what, const char *word)
{
    proc p = run_env(argv, NULL, fsize);
    if (p.status != 1 || !strstr(p.text[1], word) || p.text[0][0])
        fail_msg("%s: exit %d (expected 1), stderr: %s (expected \"%s\"), stdout: %.200s", what, p.status,
                 p.text[1], word, p.text[0]);
    proc_free(&p);
}

/* The finished figures in dir (PDFs that end as a PDF does), and whether
 * any is there at all. */
static int finished_pdfs(const char *dir, bool check)
{
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    int n = 0;
    for (struct dirent *e; (e = readdir(d));) {
        size_t len = strlen(e->d_name);
        if (len < 5 || strcmp(e->d_name + len - 4, ".pdf") != 0)
            continue;
        n++;
        if (!check)
            continue;
        char path[1200], tail[16] = {0};
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        FILE *f = fopen(path, "rb");
        assert_non_null(f);
        fseek(f, -7, SEEK_END);
        size_t got = fread(tail, 1, sizeof tail - 1, f);
        fclose(f);
        if (got < 5 || !strstr(tail, "%%EOF"))
            fail_msg("%s is not a whole PDF (it ends \"%s\")", path, tail);
    }
    closedir(d);
    return n;
}

/* A batch job cancelled (Slurm: SIGTERM, then SIGKILL), a closed SSH
 * session (SIGHUP) and Ctrl-C all stop the figure set cleanly: exit 128 +
 * the signal with the reason (unless the set was complete), every figure
 * written whole, no temporary left. */
static void signals_leave_whole_files(void **state)
{
    (void)state;
    static const int sigs[] = {SIGINT, SIGTERM, SIGHUP};
    static const char *const names[] = {"int", "term", "hup"};
    for (int k = 0; k < 3; k++) {
        char dir[512], leaf[32];
        snprintf(leaf, sizeof leaf, "signal-%s", names[k]);
        path_in(dir, sizeof dir, leaf);
        const char *argv[] = {"tribodyn", "figures", SMALL, "--group", "paper", "--format", "pdf", "--out", dir, NULL};
        proc p;
        proc_start(&p, argv, NULL, 0);
        /* the state to wait for: the first figure is written, the set is not */
        for (;;) {
            siginfo_t si = {0};
            if (waitid(P_PID, (id_t)p.pid, &si, WEXITED | WNOHANG | WNOWAIT) == 0 && si.si_pid == p.pid)
                break; /* ended already: the outcome is checked below */
            if (finished_pdfs(dir, false) > 0)
                break;
            poll(NULL, 0, 10);
        }
        assert_int_equal(kill(p.pid, sigs[k]), 0);
        procs_wait(&p, 1);
        if (p.status != 128 + sigs[k] || (!strstr(p.text[1], "interrupted") && finished_pdfs(dir, false) < 24))
            fail_msg("figures, signal %s: exit %d (expected %d), stderr: %s", names[k], p.status, 128 + sigs[k],
                     p.text[1]);
        int whole = finished_pdfs(dir, true);
        assert_true(whole >= 1);
        assert_no_temporaries(dir);
        printf("# SIG%s: exit %d, %d whole figures, no temporary\n", names[k], p.status, whole);
        proc_free(&p);
    }
}

static void output_faults(void **state)
{
    (void)state;
    char csv[512], dev[512], sub[700];
    /* a directory, a missing directory, a parent that is a file */
    path_in(csv, sizeof csv, "adir2");
    mkdir(csv, 0755);
    const char *to_dir[] = {"tribodyn", "run", "--periods", "2", "--csv", csv, NULL};
    expect_fail(to_dir, 0, "--csv to a directory", "it is a directory");
    path_in(csv, sizeof csv, "no/such/dir/out.csv");
    const char *missing[] = {"tribodyn", "film", SMALL, "--csv", csv, "--json", NULL};
    expect_fail(missing, 0, "--csv into a missing directory", "No such file or directory");
    path_in(csv, sizeof csv, "afile2");
    write_file("afile2", "x\n", 2);
    snprintf(sub, sizeof sub, "%s/out.csv", csv);
    const char *under_file[] = {"tribodyn", "ehl", "--nodes", "121", "--csv", sub, NULL};
    expect_fail(under_file, 0, "--csv below a regular file", "Not a directory");

    /* ENOSPC at write: the device stays a device (as root the rename of the
     * atomic writer would have put a plain file in its place) */
    const char *full = full_device(dev, sizeof dev);
    const char *run_full[] = {"tribodyn", "run", "--periods", "20", "--csv", full, "--json", NULL};
    expect_fail(run_full, 0, "run --csv /dev/full", "No space left on device");
    const char *ehl_full[] = {"tribodyn", "ehl", "--nodes", "121", "--csv", full, NULL};
    expect_fail(ehl_full, 0, "ehl --csv /dev/full", "No space left on device");
    /* and on stdout: the result that could not be written is a failure */
    child_stdout = full;
    const char *film_out_full[] = {"tribodyn", "film", SMALL, "--json", NULL};
    expect_fail(film_out_full, 0, "film --json > /dev/full", "No space left on device");
    const char *sweep_out_full[] = {"tribodyn", "sweep", "--param", "omega_e", "--from", "0.2", "--to", "0.3",
                                    "--steps", "2", "--transient", "5", "--sampled", "5", NULL};
    expect_fail(sweep_out_full, 0, "sweep > /dev/full", "No space left on device");
    child_stdout = "closed";
    const char *run_closed[] = {"tribodyn", "run", "--periods", "20", "--model", "all", NULL};
    expect_fail(run_closed, 0, "run --model all >&-", "cannot write the output to stdout");
    child_stdout = NULL;
    struct stat st;
    assert_int_equal(stat(full, &st), 0);
    assert_true(S_ISCHR(st.st_mode));
    if (strcmp(full, "/dev/full") != 0)
        unlink(full);

    /* a link that does not resolve is refused, and stays a link */
    char link[512], nowhere[600];
    path_in(link, sizeof link, "dangling.csv");
    path_in(nowhere, sizeof nowhere, "no/such/target.csv");
    assert_int_equal(symlink(nowhere, link), 0);
    const char *to_dangling[] = {"tribodyn", "film", SMALL, "--csv", link, "--json", NULL};
    expect_fail(to_dangling, 0, "film --csv to a dangling link", "symbolic link to a file that cannot be reached");
    assert_int_equal(lstat(link, &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    unlink(link);

    /* a good CSV, then a second write that fails part-way (file-size limit):
     * the first file stays as it was, byte for byte, and no temporary is left */
    path_in(csv, sizeof csv, "good.csv");
    const char *first[] = {"tribodyn", "run", "--periods", "2", "--set", "solver.samples_per_period=16", "--csv", csv,
                           NULL};
    proc p = run(first);
    assert_int_equal(p.status, 0);
    proc_free(&p);
    size_t n0 = 0, n1 = 0;
    char *before = read_file(csv, &n0);
    assert_non_null(before);
    assert_true(n0 > 500 && n0 < 4000);
    const char *second_run[] = {"tribodyn", "run", "--periods", "40", "--csv", csv, NULL};
    expect_fail(second_run, 8192, "run --csv over a good file, the write failing", "the previous file");
    const char *second_film[] = {"tribodyn", "film", SMALL, "--set", "solver.path_positions=200", "--csv", csv, "--json",
                                 NULL};
    expect_fail(second_film, 8192, "film --csv over a good file, the write failing", "File too large");
    const char *second_ehl[] = {"tribodyn", "ehl", "--nodes", "481", "--csv", csv, "--json", NULL};
    expect_fail(second_ehl, 8192, "ehl --csv over a good file, the write failing", "File too large");
    char *after = read_file(csv, &n1);
    assert_non_null(after);
    assert_true(n0 == n1 && memcmp(before, after, n0) == 0);
    free(after);
    assert_no_temporaries(tmpdir);

    /* a read-only directory stops only someone who is not root */
    char ro[512], ro_csv[600];
    path_in(ro, sizeof ro, "readonly");
    mkdir(ro, 0755);
    snprintf(ro_csv, sizeof ro_csv, "%s/good.csv", ro);
    write_file("readonly/good.csv", before, n0);
    chmod(ro, 0555);
    snprintf(sub, sizeof sub, "%s/probe", ro);
    if (!refused_to_child(sub, O_WRONLY | O_CREAT | O_EXCL)) {
        print_message("skipped: a read-only directory does not stop root; the file-size limit above stands "
                      "for the failing write\n");
    } else {
        const char *ro_run[] = {"tribodyn", "run", "--periods", "5", "--csv", ro_csv, NULL};
        expect_fail(ro_run, 0, "run --csv in a read-only directory", "Permission denied");
        after = read_file(ro_csv, &n1);
        assert_true(after && n0 == n1 && memcmp(before, after, n0) == 0);
        free(after);
        const char *ro_fig[] = {"tribodyn", "figures", "--out", ro, "--only", "mesh-stiffness-models", NULL};
        expect_fail(ro_fig, 0, "figures --out a read-only directory", "cannot write to");
    }
    chmod(ro, 0755);
    free(before);

    /* figures: out is a file, below a file, or the figure fails part-way */
    path_in(sub, sizeof sub, "afile2/figs");
    const char *fig_under[] = {"tribodyn", "figures", "--out", sub, "--only", "mesh-stiffness-models", NULL};
    expect_fail(fig_under, 0, "figures --out below a regular file", "Not a directory");
    path_in(sub, sizeof sub, "figs");
    const char *fig_big[] = {"tribodyn", "figures", "--out", sub, "--only", "mesh-stiffness-models", SMALL, "--set",
                             "solver.periods=20", "--set", "solver.steady_periods=10", "--json", NULL};
    proc f = run_env(fig_big, NULL, 4096);
    if (f.status != 1 || !strstr(f.text[1], "mesh-stiffness-models.png"))
        fail_msg("figures with a failing write: exit %d, stderr %s", f.status, f.text[1]);
    proc_free(&f);
    char png_path[800];
    snprintf(png_path, sizeof png_path, "%s/mesh-stiffness-models.png", sub);
    assert_int_not_equal(access(png_path, F_OK), 0); /* no partial figure */
    assert_no_temporaries(sub);
}

/* ---- every kind of destination, through the one writer ---- */

static void expect_status(const char *const *argv, int status, const char *what, const char *word)
{
    proc p = run(argv);
    if (p.status != status || !strstr(p.text[1], word))
        fail_msg("%s: exit %d (expected %d), stderr: %s (expected \"%s\")", what, p.status, status, p.text[1], word);
    proc_free(&p);
}

static bool file_is(const char *path, const char *start)
{
    size_t n = 0;
    char *text = read_file(path, &n);
    bool ok = text && n >= strlen(start) && strncmp(text, start, strlen(start)) == 0;
    free(text);
    return ok;
}

static void destinations(void **state)
{
    (void)state;
    char csv[512], link[512], chain[512], fifo[512], dir[512], fig_fifo[700];
    struct stat st;

    /* a regular file keeps its mode, and its owner and group (where the
     * writer may set them: as root) */
    path_in(csv, sizeof csv, "private.csv");
    write_file("private.csv", "old\n", 4);
    chmod(csv, 0640);
    bool root = geteuid() == 0 && chown(csv, 4321, 4322) == 0;
    const char *to_private[] = {"tribodyn", "run", "--periods", "2", "--csv", csv, NULL};
    proc p = run(to_private);
    assert_int_equal(p.status, 0);
    proc_free(&p);
    assert_int_equal(stat(csv, &st), 0);
    if ((st.st_mode & 07777) != 0640)
        fail_msg("the replaced file has mode %o (expected 640)", st.st_mode & 07777);
    if (root && (st.st_uid != 4321 || st.st_gid != 4322))
        fail_msg("the replaced file is owned by %d:%d (expected 4321:4322)", (int)st.st_uid, (int)st.st_gid);
    assert_true(file_is(csv, "# tribodyn"));
    printf("# mode 640 kept%s\n", root ? ", owner 4321:4322 kept" : " (not root: owner not checked)");

    /* a link, and a link to a link: the file at the end is replaced, the links stay */
    path_in(link, sizeof link, "link.csv");
    path_in(chain, sizeof chain, "chain.csv");
    write_file("private.csv", "old\n", 4);
    assert_int_equal(symlink("private.csv", link), 0);
    assert_int_equal(symlink("link.csv", chain), 0);
    const char *through[] = {"tribodyn", "ehl", "--nodes", "121", "--csv", chain, NULL};
    p = run(through);
    assert_int_equal(p.status, 0);
    proc_free(&p);
    assert_int_equal(lstat(link, &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    assert_int_equal(lstat(chain, &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    assert_true(file_is(csv, "# tribodyn"));
    assert_no_temporaries(tmpdir);

    /* /dev/stdout with descriptor 1 closed does not resolve: refused, and
     * (as root the rename would have succeeded) /dev/stdout stays a link */
    child_stdout = "closed";
    const char *to_closed[] = {"tribodyn", "run", "--periods", "2", "--csv", "/dev/stdout", NULL};
    expect_fail(to_closed, 0, "run --csv /dev/stdout >&-", "standard output is closed");
    const char *version_closed[] = {"tribodyn", "--version", NULL};
    expect_fail(version_closed, 0, "--version >&-", "cannot write the output to stdout");
    child_stdout = NULL;
    assert_int_equal(lstat("/dev/stdout", &st), 0);
    assert_true(S_ISLNK(st.st_mode));

    /* the stdout of every command is a file like any other: /dev/full fails
     * --help, --version, figures --list and help, with a message */
    char dev[512];
    child_stdout = full_device(dev, sizeof dev);
    const char *const *full_cases[] = {
        (const char *const[]){"tribodyn", "--help", NULL},
        (const char *const[]){"tribodyn", "--version", NULL},
        (const char *const[]){"tribodyn", "run", "--help", NULL},
        (const char *const[]){"tribodyn", "figures", "--list", NULL},
        (const char *const[]){"tribodyn", "run", "--periods", "2", "--csv", "/dev/stdout", NULL},
    };
    for (size_t i = 0; i < sizeof full_cases / sizeof full_cases[0]; i++)
        expect_fail(full_cases[i], 0, full_cases[i][1], "No space left on device");
    child_stdout = NULL;
    if (strcmp(dev, "/dev/full") != 0)
        unlink(dev);

    /* a reader that went away (| head): quiet, and not a success */
    child_stdout = "broken";
    const char *to_broken[] = {"tribodyn", "run", "--periods", "200", "--csv", "/dev/stdout", NULL};
    p = run(to_broken);
    if (p.status == 0 || p.text[1][0])
        fail_msg("run --csv /dev/stdout | (closed): exit %d, stderr \"%s\" (expected quiet and non-zero)", p.status,
                 p.text[1]);
    proc_free(&p);
    child_stdout = NULL;

    /* a FIFO: written in place while someone reads it, refused after a
     * short wait when nobody does, and a FIFO still */
    path_in(fifo, sizeof fifo, "out.fifo");
    assert_int_equal(mkfifo(fifo, 0644), 0);
    const char *to_fifo[] = {"tribodyn", "run", "--periods", "2", "--set", "solver.samples_per_period=16", "--csv",
                             fifo, NULL};
    expect_fail(to_fifo, 0, "run --csv FIFO without a reader", "nothing read from it");
    int rd = open(fifo, O_RDONLY | O_NONBLOCK);
    assert_true(rd >= 0);
    p = run(to_fifo);
    assert_int_equal(p.status, 0);
    proc_free(&p);
    char head[16] = {0};
    assert_true(read(rd, head, 10) == 10);
    close(rd);
    assert_string_equal(head, "# tribodyn");
    assert_int_equal(lstat(fifo, &st), 0);
    assert_true(S_ISFIFO(st.st_mode));
    /* a FIFO named like a figure's CSV fails that figure instead of hanging the set */
    path_in(dir, sizeof dir, "fifo-figs");
    mkdir(dir, 0755);
    snprintf(fig_fifo, sizeof fig_fifo, "%s/mesh-stiffness-models.csv", dir);
    assert_int_equal(mkfifo(fig_fifo, 0644), 0);
    const char *fig_to_fifo[] = {"tribodyn", "figures", "--out", dir, "--only", "mesh-stiffness-models", NULL};
    expect_fail(fig_to_fifo, 0, "figures with a FIFO for a CSV", "it is a FIFO");
    assert_no_temporaries(dir);

    /* a preset from a FIFO: read when something writes to it (as from
     * `--preset <(sed ...)`), refused after a short wait when nothing does
     * (a plain open() blocked for good, and swallowed SIGTERM); a device refused */
    char in_fifo[512];
    path_in(in_fifo, sizeof in_fifo, "in.fifo");
    assert_int_equal(mkfifo(in_fifo, 0644), 0);
    const char *from_fifo[] = {"tribodyn", "run", "--periods", "2", "--set", "solver.samples_per_period=16", "--preset",
                               in_fifo, NULL};
    expect_fail(from_fifo, 0, "run --preset FIFO without a writer", "nothing wrote to it");
    pid_t writer = fork();
    assert_true(writer >= 0);
    if (writer == 0) {
        int w = open(in_fifo, O_WRONLY);
        static const char text[] = "version = 1\n[operating]\ntorque_pinion_nm = 300\n";
        _exit(w >= 0 && write(w, text, sizeof text - 1) == (ssize_t)(sizeof text - 1) ? 0 : 1);
    }
    p = run(from_fifo);
    int wstatus;
    assert_int_equal(waitpid(writer, &wstatus, 0), writer);
    if (p.status != 0 || !strstr(p.text[0], in_fifo))
        fail_msg("run --preset FIFO with a writer: exit %d, stderr %s", p.status, p.text[1]);
    proc_free(&p);

    /* a Unix socket: written to its listener; refused when nobody listens */
    path_in(csv, sizeof csv, "a.sock");
    int ls = socket(AF_UNIX, SOCK_STREAM, 0);
    struct sockaddr_un sa = {.sun_family = AF_UNIX};
    assert_true(ls >= 0 && strlen(csv) < sizeof sa.sun_path);
    strcpy(sa.sun_path, csv);
    assert_int_equal(bind(ls, (const struct sockaddr *)&sa, sizeof sa), 0);
    const char *to_socket[] = {"tribodyn", "run", "--periods", "2", "--set", "solver.samples_per_period=16", "--csv",
                               csv, NULL};
    expect_fail(to_socket, 0, "run --csv SOCKET nobody listens on", "nothing listens on it");
    assert_int_equal(listen(ls, 1), 0);
    p = run(to_socket); /* the backlog takes the connection; the CSV fits the socket's buffer */
    assert_int_equal(p.status, 0);
    proc_free(&p);
    int conn = accept(ls, NULL, NULL);
    assert_true(conn >= 0);
    memset(head, 0, sizeof head);
    assert_true(read(conn, head, 10) == 10);
    assert_string_equal(head, "# tribodyn");
    close(conn);
    close(ls);
    assert_int_equal(lstat(csv, &st), 0);
    assert_true(S_ISSOCK(st.st_mode));

    /* names too long for the system are refused, not cut short */
    char *longpath = malloc(5000);
    assert_non_null(longpath);
    memset(longpath, 'a', 4999);
    longpath[0] = '/';
    longpath[4999] = '\0';
    const char *too_long[] = {"tribodyn", "run", "--periods", "2", "--csv", longpath, NULL};
    expect_fail(too_long, 0, "--csv with a 4999-character path", "the path is too long");
    free(longpath);
    /* a file name of 250 characters has no room for NAME.tmp-XXXXXX: it is
     * still written, atomically */
    char name250[256], long_csv[800];
    memset(name250, 'n', 250);
    name250[250] = '\0';
    snprintf(long_csv, sizeof long_csv, "%s/%s", tmpdir, name250);
    const char *to_long_name[] = {"tribodyn", "run", "--periods", "2", "--csv", long_csv, NULL};
    p = run(to_long_name);
    if (p.status != 0)
        fail_msg("--csv with a 250-character file name: exit %d, %s", p.status, p.text[1]);
    proc_free(&p);
    assert_true(file_is(long_csv, "# tribodyn"));
    unlink(long_csv);
    assert_no_temporaries(tmpdir);

    /* a message longer than its buffer keeps its reason (the end): a preset
     * 1400 characters deep with a misspelt key */
    char deep[1600], deep_ini[1700];
    snprintf(deep, sizeof deep, "%s", tmpdir);
    for (int level = 0; level < 7; level++) {
        size_t at = strlen(deep);
        deep[at] = '/';
        memset(deep + at + 1, 'd', 199);
        deep[at + 200] = '\0';
        assert_int_equal(mkdir(deep, 0755), 0);
    }
    snprintf(deep_ini, sizeof deep_ini, "%s/p.ini", deep);
    FILE *f = fopen(deep_ini, "w");
    assert_non_null(f);
    fputs("version = 1\n[operating]\nspeed_pinon_rpm = 1000\n", f);
    fclose(f);
    const char *deep_run[] = {"tribodyn", "run", "--preset", deep_ini, NULL};
    expect_fail(deep_run, 0, "a misspelt key in a preset 1400 characters deep", "did you mean 'speed_pinion_rpm'");
    /* and the writer names a long path by its two ends */
    char deep_csv[1700];
    snprintf(deep_csv, sizeof deep_csv, "%s/no/out.csv", deep);
    const char *deep_out[] = {"tribodyn", "run", "--periods", "2", "--csv", deep_csv, NULL};
    p = run(deep_out);
    if (p.status != 1 || !strstr(p.text[1], " ... ") || !strstr(p.text[1], "no/out.csv': No such file or directory"))
        fail_msg("--csv into a missing directory 1400 characters deep: exit %d, %s", p.status, p.text[1]);
    proc_free(&p);
}

/* An output that is an input, or two outputs that are one file, are
 * refused before any work (usage, exit 2), whatever the spelling. */
static void outputs_that_are_inputs(void **state)
{
    (void)state;
    char preset[512], alias[512], out[512], figs[512], fig_csv[700];
    const char text[] = "version = 1\n[solver]\nperiods = 80\n";
    path_in(preset, sizeof preset, "self.ini");
    write_file("self.ini", text, sizeof text - 1);
    const char *same[] = {"tribodyn", "run", "--preset", preset, "--csv", preset, NULL};
    expect_status(same, 2, "run --csv x.ini --preset x.ini", "is the file given to --preset");
    path_in(alias, sizeof alias, "alias.ini");
    assert_int_equal(symlink("self.ini", alias), 0);
    const char *via_link[] = {"tribodyn", "film", SMALL, "--preset", alias, "--csv", preset, NULL};
    expect_status(via_link, 2, "film --csv through another name", "is the file given to --preset");
    const char *other_spelling[] = {"tribodyn", "ehl", "--preset", preset, "--csv", "./self.ini", NULL};
    expect_status(other_spelling, 2, "ehl --csv ./x.ini --preset /tmp/../x.ini", "is the file given to --preset");
    size_t n = 0;
    char *after = read_file(preset, &n);
    assert_true(after && n == sizeof text - 1 && memcmp(after, text, n) == 0);
    free(after);

    path_in(out, sizeof out, "twice.csv");
    const char *two_outputs[] = {"tribodyn", "sweep", "--param", "omega_e", "--from", "0.2", "--to", "0.3", "--steps",
                                 "2", "--csv", out, "--poincare-csv", "twice.csv", NULL};
    expect_status(two_outputs, 2, "sweep --csv X --poincare-csv X", "are the same file");
    assert_int_not_equal(access(out, F_OK), 0);
    const char *two_nulls[] = {"tribodyn", "sweep", "--param", "omega_e", "--from", "0.2", "--to", "0.3", "--steps",
                               "2", "--transient", "5", "--sampled", "5", "--csv", "/dev/null", "--poincare-csv",
                               "/dev/null", NULL};
    proc p = run(two_nulls);
    assert_int_equal(p.status, 0);
    proc_free(&p);

    /* the preset among the files the figure set writes */
    path_in(figs, sizeof figs, "selffigs");
    mkdir(figs, 0755);
    snprintf(fig_csv, sizeof fig_csv, "%s/mesh-stiffness-models.csv", figs);
    write_file("selffigs/mesh-stiffness-models.csv", text, sizeof text - 1);
    const char *fig_self[] = {"tribodyn", "figures", "--preset", fig_csv, "--out", figs, NULL};
    expect_status(fig_self, 2, "figures --preset OUT/NAME.csv", "would be overwritten by the output");

    /* stdout redirected into the preset: said so, not "missing version" */
    child_stdout = preset;
    const char *into_preset[] = {"tribodyn", "run", "--preset", preset, "--json", NULL};
    expect_status(into_preset, 2, "run --preset x.ini > x.ini", "stdout is redirected into");
    child_stdout = NULL;
}

/* A signal in the middle of a CSV write: the old file stays byte for
 * byte, no temporary stays, the exit is 128 + the signal; a second signal
 * (the impatient Ctrl-C) ends it at once, as cleanly. The child is stopped
 * while its temporary exists, so that the signal lands mid-write whatever
 * the machine's load. */
static void signal_mid_write(void **state)
{
    (void)state;
    static const struct {
        int first, second, status;
        const char *name;
    } sig_cases[] = {{SIGINT, 0, 130, "SIGINT"},
                 {SIGTERM, 0, 143, "SIGTERM"},
                 {SIGHUP, 0, 129, "SIGHUP"},
                 {SIGINT, SIGTERM, 130, "SIGINT then SIGTERM"}};
    char csv[512];
    path_in(csv, sizeof csv, "midwrite.csv");
    const char old[] = "the old file\n";
    for (size_t k = 0; k < sizeof sig_cases / sizeof sig_cases[0]; k++) {
        write_file("midwrite.csv", old, sizeof old - 1);
        bool landed = false;
        for (int periods = 3000; periods <= 48000 && !landed; periods *= 2) {
            char pn[16];
            snprintf(pn, sizeof pn, "%d", periods);
            const char *argv[] = {"tribodyn", "run", "--periods", pn, "--set", "solver.steady_periods=10", "--csv",
                                  csv, NULL};
            proc p;
            proc_start(&p, argv, NULL, 0);
            for (;;) { /* the state: the temporary exists, or the run ended */
                siginfo_t si = {0};
                if (waitid(P_PID, (id_t)p.pid, &si, WEXITED | WNOHANG | WNOWAIT) == 0 && si.si_pid == p.pid)
                    break;
                if (system("ls -a . | grep -q 'midwrite.csv.tmp-'") == 0) {
                    kill(p.pid, SIGSTOP);
                    landed = system("ls -a . | grep -q 'midwrite.csv.tmp-'") == 0;
                    if (landed) {
                        kill(p.pid, sig_cases[k].first);
                        if (sig_cases[k].second)
                            kill(p.pid, sig_cases[k].second);
                    }
                    kill(p.pid, SIGCONT);
                    break;
                }
                poll(NULL, 0, 2);
            }
            procs_wait(&p, 1);
            if (landed && (p.status != sig_cases[k].status || (!sig_cases[k].second && !strstr(p.text[1], "interrupted"))))
                fail_msg("%s mid-write: exit %d (expected %d), stderr: %s", sig_cases[k].name, p.status, sig_cases[k].status,
                         p.text[1]);
            proc_free(&p);
        }
        if (!landed)
            fail_msg("%s: the CSV was never caught mid-write", sig_cases[k].name);
        size_t n = 0;
        char *after = read_file(csv, &n);
        assert_true(after && n == sizeof old - 1 && memcmp(after, old, n) == 0);
        free(after);
        assert_no_temporaries(tmpdir);
        printf("# %s mid-write: exit %d, the old file intact, no temporary\n", sig_cases[k].name, sig_cases[k].status);
    }
}

/* ---- damaged film cache files ---- */

static void cache_file(const char *dir, char *path, size_t size)
{
    char cmd[700];
    snprintf(cmd, sizeof cmd, "ls %s/film-*.bin", dir);
    FILE *ls = popen(cmd, "r");
    assert_non_null(ls);
    if (!fgets(path, (int)size, ls))
        fail_msg("no film cache file in %s", dir);
    path[strcspn(path, "\n")] = '\0';
    pclose(ls);
}

static void patch(const char *path, long offset, const void *bytes, size_t n)
{
    FILE *f = fopen(path, "r+b");
    assert_non_null(f);
    fseek(f, offset, SEEK_SET);
    assert_int_equal(fwrite(bytes, 1, n, f), n);
    fclose(f);
}

/* film --json with the cache in dir: where the table came from, and stderr */
static void film_origin(const char *env, char *origin, size_t size, char *err, size_t esize)
{
    const char *argv[] = {"tribodyn", "film", SMALL, "--json", NULL};
    const char *envv[] = {env, NULL};
    proc p = run_env(argv, envv, 0);
    if (p.status != 0)
        fail_msg("film: exit %d: %s", p.status, p.text[1]);
    size_t at = 0;
    mj_value *j = mj_parse(p.text[0], &at);
    assert_non_null(j);
    snprintf(origin, size, "%s", mj_str(j, "cache") ? mj_str(j, "cache") : "?");
    snprintf(err, esize, "%s", p.text[1]);
    mj_free(j);
    proc_free(&p);
}

static void cache_faults(void **state)
{
    (void)state;
    char dir[512], env[600], file[700], origin[32], err[2048];
    path_in(dir, sizeof dir, "filmcache");
    snprintf(env, sizeof env, "TRIBODYN_CACHE_DIR=%s", dir);
    film_origin(env, origin, sizeof origin, err, sizeof err);
    assert_string_equal(origin, "built");
    cache_file(dir, file, sizeof file);
    size_t good_len = 0;
    char *good = read_file(file, &good_len);
    assert_non_null(good);
    assert_true(good_len > 1000);
    static const struct {
        const char *what, *note;
        long offset;       /* bytes written there; -1: truncate to half, -2: append */
        const char *bytes;
        size_t n;
    } damage[] = {
        {"flipped bytes", "checksum does not match", -3, NULL, 0},
        {"truncated", "truncated", -1, NULL, 0},
        {"trailing data", "does not match the sizes", -2, NULL, 0},
        {"wrong version", "another format version", 8, "\x01\0\0\0", 4},
        {"foreign byte order", "another byte order", 12, "\x01\x02\x03\x04", 4},
        {"not a film table", "not a tribodyn film table", 0, "TDFILX\r\n", 8},
        {"huge sizes", "does not match the sizes", 20, "\x40\x42\x0f\0\x40\x42\x0f\0", 8},
    };
    for (size_t i = 0; i < sizeof damage / sizeof damage[0]; i++) {
        if (damage[i].offset >= 0) {
            patch(file, damage[i].offset, damage[i].bytes, damage[i].n);
        } else if (damage[i].offset == -1) {
            assert_int_equal(truncate(file, (off_t)(good_len / 2)), 0);
        } else if (damage[i].offset == -2) {
            FILE *f = fopen(file, "ab");
            fputs("more", f);
            fclose(f);
        } else {
            unsigned char flip[4];
            memcpy(flip, good + good_len / 2, 4);
            for (int k = 0; k < 4; k++)
                flip[k] ^= 0x5a;
            patch(file, (long)(good_len / 2), flip, 4);
        }
        film_origin(env, origin, sizeof origin, err, sizeof err);
        if (strcmp(origin, "built") != 0 || !strstr(err, "note:") || !strstr(err, damage[i].note))
            fail_msg("%s: cache '%s' (expected built), stderr: %s (expected a note \"%s\")", damage[i].what,
                     origin, err, damage[i].note);
        /* rebuilt and replaced: the table is built bit for bit the same, so the new file is the
         * good one but for the build time and the checksum over it */
        size_t len;
        char *now = read_file(file, &len);
        assert_non_null(now);
        assert_int_equal(len, good_len);
        uint32_t klen;
        memcpy(&klen, good + 28, sizeof klen);
        size_t t_ms = 40 + klen; /* magic 8, six u32, the key, f64 increment, then f64 table_ms */
        assert_true(t_ms + 8 < good_len - 8);
        if (memcmp(now, good, t_ms) != 0 || memcmp(now + t_ms + 8, good + t_ms + 8, good_len - t_ms - 16) != 0)
            fail_msg("%s: the rebuilt cache file differs from the good one", damage[i].what);
        free(now);
        assert_no_temporaries(dir);
    }
    /* and it is valid: read from disk without a note */
    film_origin(env, origin, sizeof origin, err, sizeof err);
    if (strcmp(origin, "disk") != 0 || strstr(err, "note:"))
        fail_msg("after the rebuilds the cache is '%s' (expected disk), stderr: %s", origin, err);
    free(good);
}

/* film --json at a torque with the cache in dir, capped at max_mb (NULL:
 * the default): where the table came from, and stderr */
static void film_at(const char *dir, const char *max_mb, const char *torque, char *origin, size_t size, char *err,
                    size_t esize)
{
    char env_dir[700], env_max[64], set[64];
    snprintf(env_dir, sizeof env_dir, "TRIBODYN_CACHE_DIR=%s", dir);
    snprintf(env_max, sizeof env_max, "TRIBODYN_CACHE_MAX_MB=%s", max_mb ? max_mb : "");
    snprintf(set, sizeof set, "operating.torque_pinion_nm=%s", torque);
    const char *argv[] = {"tribodyn", "film", SMALL, "--set", set, "--json", NULL};
    const char *envv[] = {env_dir, env_max, NULL};
    proc p = run_env(argv, envv, 0);
    if (p.status != 0)
        fail_msg("film at %s N m: exit %d: %s", torque, p.status, p.text[1]);
    size_t at = 0;
    mj_value *j = mj_parse(p.text[0], &at);
    assert_non_null(j);
    snprintf(origin, size, "%s", mj_str(j, "cache") ? mj_str(j, "cache") : "?");
    snprintf(err, esize, "%s", p.text[1]);
    mj_free(j);
    proc_free(&p);
}

static int cache_tables(const char *dir)
{
    DIR *d = opendir(dir);
    int n = 0;
    for (struct dirent *e; d && (e = readdir(d));)
        n += strncmp(e->d_name, "film-v", 6) == 0;
    if (d)
        closedir(d);
    return n;
}

/* The cache directory is the user's alone, its entries are never followed
 * or waited on, and it keeps to its cap by dropping the least recently
 * used tables. */
static void cache_private_and_capped(void **state)
{
    (void)state;
    char dir[512], file[800], victim[512], origin[32], err[4096];
    struct stat st;
    /* made 0700, parents too */
    path_in(dir, sizeof dir, "private-cache/tribodyn");
    film_at(dir, NULL, "250", origin, sizeof origin, err, sizeof err);
    assert_string_equal(origin, "built");
    assert_int_equal(stat(dir, &st), 0);
    assert_int_equal(st.st_mode & 0777, 0700);
    cache_file(dir, file, sizeof file);
    assert_int_equal(stat(file, &st), 0);
    assert_int_equal(st.st_mode & 0777, 0600);

    /* a link planted in place of the table: not followed, not written through */
    path_in(victim, sizeof victim, "victim.txt");
    write_file("victim.txt", "someone else's\n", 15);
    unlink(file);
    assert_int_equal(symlink(victim, file), 0);
    film_at(dir, NULL, "250", origin, sizeof origin, err, sizeof err);
    assert_string_equal(origin, "built");
    ASSERT_HAS(err, "symbolic link");
    assert_true(file_is(victim, "someone else's"));
    assert_int_equal(lstat(file, &st), 0);
    assert_true(S_ISREG(st.st_mode));

    /* a FIFO in its place: no hang */
    unlink(file);
    assert_int_equal(mkfifo(file, 0600), 0);
    film_at(dir, NULL, "250", origin, sizeof origin, err, sizeof err);
    assert_string_equal(origin, "built");
    ASSERT_HAS(err, "not a regular file");

    /* a directory others may write in is not used */
    chmod(dir, 0777);
    film_at(dir, NULL, "250", origin, sizeof origin, err, sizeof err);
    assert_string_equal(origin, "built");
    ASSERT_HAS(err, "others may write in it");
    chmod(dir, 0700);

    /* a directory name too long to use is refused, not cut to another one */
    char *longdir = malloc(5000);
    assert_non_null(longdir);
    memset(longdir, 'c', 4999);
    longdir[0] = '/';
    longdir[4999] = '\0';
    char *env_long = malloc(5100);
    assert_non_null(env_long);
    snprintf(env_long, 5100, "TRIBODYN_CACHE_DIR=%s", longdir);
    const char *film_long[] = {"tribodyn", "film", SMALL, NULL};
    const char *envv[] = {env_long, NULL};
    proc p = run_env(film_long, envv, 0);
    if (p.status != 1 || !strstr(p.text[1], "TRIBODYN_CACHE_DIR is too long"))
        fail_msg("a 4999-character cache directory: exit %d, %s", p.status, p.text[1]);
    proc_free(&p);
    free(env_long);
    free(longdir);

    /* the cap: tables of about 85 kB; 0.2 MiB holds two. The table read
     * last stays, the one unused longest goes. */
    path_in(dir, sizeof dir, "capped-cache");
    film_at(dir, "0.2", "150", origin, sizeof origin, err, sizeof err);
    film_at(dir, "0.2", "200", origin, sizeof origin, err, sizeof err);
    assert_int_equal(cache_tables(dir), 2);
    film_at(dir, "0.2", "300", origin, sizeof origin, err, sizeof err);
    assert_int_equal(cache_tables(dir), 2);
    film_at(dir, "0.2", "150", origin, sizeof origin, err, sizeof err);
    assert_string_equal(origin, "built"); /* the oldest went */
    film_at(dir, "0.2", "300", origin, sizeof origin, err, sizeof err);
    assert_string_equal(origin, "disk"); /* now the most recently used */
    film_at(dir, "0.2", "350", origin, sizeof origin, err, sizeof err);
    assert_int_equal(cache_tables(dir), 2);
    film_at(dir, "0.2", "300", origin, sizeof origin, err, sizeof err);
    assert_string_equal(origin, "disk");
    film_at(dir, "0.2", "350", origin, sizeof origin, err, sizeof err);
    assert_string_equal(origin, "disk");
    /* the preset key beats the environment: 0.1 MiB holds one */
    char env_dir[700];
    snprintf(env_dir, sizeof env_dir, "TRIBODYN_CACHE_DIR=%s", dir);
    const char *keyed[] = {"tribodyn", "film", SMALL, "--set", "solver.cache_max_mb=0.1", "--json", NULL};
    const char *envk[] = {env_dir, "TRIBODYN_CACHE_MAX_MB=100", NULL};
    p = run_env(keyed, envk, 0);
    assert_int_equal(p.status, 0);
    proc_free(&p);
    assert_int_equal(cache_tables(dir), 1);
    printf("# cache: 0700/0600, links and FIFOs not followed, the cap keeps the 2 most recently used tables\n");
}

/* ---- set-up ---- */

static int setup(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/td_catalogue_XXXXXX");
    if (!mkdtemp(tmpdir) || !getcwd(startdir, sizeof startdir))
        return -1;
    snprintf(cache_env, sizeof cache_env, "TRIBODYN_CACHE_DIR=%s/cache", tmpdir);
    /* the binary's working directory is the temp dir: a default output
     * (./figures) would show in the snapshot */
    return chdir(tmpdir);
}

static int teardown(void **state)
{
    (void)state;
    if (chdir(startdir) != 0)
        return -1;
    char cmd[300];
    snprintf(cmd, sizeof cmd, "chmod -R u+rwx %s; rm -rf %s", tmpdir, tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(catalogue),
        cmocka_unit_test(physically_meaningless),
        cmocka_unit_test(output_faults),
        cmocka_unit_test(signals_leave_whole_files),
        cmocka_unit_test(cache_faults),
        cmocka_unit_test(destinations),
        cmocka_unit_test(outputs_that_are_inputs),
        cmocka_unit_test(signal_mid_write),
        cmocka_unit_test(cache_private_and_capped),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
