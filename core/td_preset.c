#include "td_preset.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <ini.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "td_atomic.h"
#include "td_gear.h"

#define VALID_SECTIONS "[gear], [operating], [lubricant], [model], [solver], [output], [oscillator]"

static const char *const sections[] = {"gear", "operating", "lubricant", "model",
                                       "solver", "output", "oscillator", NULL};

/* Scalar keys first, then the list keys, in one index space. */
static size_t all_key_count(void)
{
    size_t n, nl;
    td_param_keys(&n);
    td_param_list_keys(&nl);
    return n + nl;
}

static size_t list_key_index(const td_param_list_key *k)
{
    size_t n;
    td_param_keys(&n);
    return n + (size_t)(k - td_param_list_keys(NULL));
}

td_status td_preset_origin_init(td_preset_origin *o)
{
    o->count = all_key_count();
    o->file[0] = '\0';
    o->line = calloc(o->count, sizeof *o->line);
    return o->line ? TD_OK : TD_ERR_NOMEM;
}

void td_preset_origin_free(td_preset_origin *o)
{
    free(o->line);
    o->line = NULL;
}

static size_t key_index(const td_param_key *k)
{
    return (size_t)(k - td_param_keys(NULL));
}

/* ---- closest-key suggestions ---- */

static size_t edit_distance(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b);
    if (la > 63 || lb > 63)
        return 99;
    size_t row[64];
    for (size_t j = 0; j <= lb; j++)
        row[j] = j;
    for (size_t i = 1; i <= la; i++) {
        size_t diag = row[0];
        row[0] = i;
        for (size_t j = 1; j <= lb; j++) {
            size_t up = row[j];
            size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
            size_t best = diag + cost;
            if (row[j] + 1 < best)
                best = row[j] + 1;
            if (row[j - 1] + 1 < best)
                best = row[j - 1] + 1;
            row[j] = best;
            diag = up;
        }
    }
    return row[lb];
}

const char *td_preset_suggest(const char *section, const char *key, const char **found_section)
{
    size_t n, nl;
    const td_param_key *keys = td_param_keys(&n);
    const td_param_list_key *lists = td_param_list_keys(&nl);
    const char *best = NULL;
    size_t best_d = 99;
    for (int pass = 0; pass < 2 && !best; pass++) {
        for (size_t i = 0; i < n + nl; i++) {
            const char *ksec = i < n ? keys[i].section : lists[i - n].section;
            const char *kname = i < n ? keys[i].key : lists[i - n].key;
            bool same = strcmp(ksec, section) == 0;
            if ((pass == 0) != same)
                continue;
            /* a leading part of a key ("torque" for torque_pinion_nm) counts as close */
            size_t d = strlen(key) >= 4 && strncmp(kname, key, strlen(key)) == 0 ? 1 : edit_distance(key, kname);
            size_t limit = strlen(kname) / 3 + 1;
            if (pass == 1)
                limit = d == 0 ? 1 : limit; /* elsewhere: a close or exact name */
            if (d < best_d && d <= limit) {
                best_d = d;
                best = kname;
                if (found_section)
                    *found_section = ksec;
            }
        }
    }
    return best;
}

static const char *suggest_section(const char *name)
{
    const char *best = NULL;
    size_t best_d = 99;
    for (int i = 0; sections[i]; i++) {
        size_t d = edit_distance(name, sections[i]);
        if (d < best_d && d <= strlen(sections[i]) / 2) {
            best_d = d;
            best = sections[i];
        }
    }
    return best;
}

static bool known_section(const char *name)
{
    for (int i = 0; sections[i]; i++)
        if (strcmp(name, sections[i]) == 0)
            return true;
    return false;
}

/* ---- reading ---- */

typedef struct {
    /* source: a FILE or a string */
    FILE *file;
    const char *text;
    size_t text_pos;

    const char *name;
    int line;      /* number of the line last handed to inih */
    td_params *p;
    td_preset_origin *origin;
    int *seen_line;/* per key, line of first assignment in this file */
    bool version_seen;
    int first_section_line;
    td_error *err;
    bool failed;
    char linebuf[16384];
} reader_ctx;

static int next_char(reader_ctx *c)
{
    if (c->file)
        return getc(c->file);
    unsigned char ch = (unsigned char)c->text[c->text_pos];
    if (ch == '\0')
        return EOF;
    c->text_pos++;
    return ch;
}

static void fail_at(reader_ctx *c, td_status code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static void fail_at(reader_ctx *c, td_status code, const char *fmt, ...)
{
    if (c->failed)
        return;
    c->failed = true;
    char msg[TD_ERROR_MSG_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    td_fail(c->err, code, "%s:%d: %s", c->name, c->line, msg);
}

/* inih's reader callback. It also normalises each line so that inih's
 * quirks do not surprise a user: leading blanks are dropped (inih would take
 * an indented line as a continuation of the previous value), '#' after a
 * blank starts a comment like ';', comment lines of any length are accepted,
 * and section headers are checked here because inih reports nothing for an
 * empty unknown section. */
static char *read_line(char *buf, int size, void *stream)
{
    reader_ctx *c = stream;
    if (c->failed)
        return NULL;
    size_t n = 0;
    int ch;
    bool any = false, nul = false, overflow = false;
    while ((ch = next_char(c)) != EOF) {
        any = true;
        if (ch == '\n')
            break;
        if (ch == '\0') {
            nul = true;
            break; /* at once: /dev/zero has no newline to wait for */
        }
        if (n < sizeof c->linebuf - 1)
            c->linebuf[n++] = (char)ch;
        else
            overflow = true;
    }
    if (!any)
        return NULL;
    c->line++;
    char *line = c->linebuf;
    line[n] = '\0';
    if (nul) {
        fail_at(c, TD_ERR_PARSE, "line contains a NUL byte: this is not a text preset");
        return NULL;
    }
    if (c->line == 1 && n >= 3 && memcmp(line, "\xef\xbb\xbf", 3) == 0) {
        line += 3; /* UTF-8 byte order mark */
        n -= 3;
    }
    if (n > 0 && line[n - 1] == '\r')
        line[--n] = '\0';
    while (*line == ' ' || *line == '\t') {
        line++;
        n--;
    }
    if (*line == ';' || *line == '#' || *line == '\0') {
        buf[0] = '\n'; /* a comment or blank line, whatever its length */
        buf[1] = '\0';
        return buf;
    }
    for (size_t i = 0; i < n; i++) {
        unsigned char u = (unsigned char)line[i];
        if (u < 0x20 && u != '\t') {
            fail_at(c, TD_ERR_PARSE, "line contains control character 0x%02x: this is not a text preset", u);
            return NULL;
        }
    }
    if (overflow || n + 2 > (size_t)size) {
        fail_at(c, TD_ERR_PARSE, "line is too long (%s%zu characters); a 'key = value' line may have "
                "at most %d", overflow ? "more than " : "", n, size - 2);
        return NULL;
    }
    for (size_t i = 1; i < n; i++)
        if (line[i] == '#' && (line[i - 1] == ' ' || line[i - 1] == '\t'))
            line[i] = ';';
    if (line[0] == '[') {
        char *close = strchr(line, ']');
        if (close) {
            char name[128];
            size_t len = (size_t)(close - line - 1);
            if (len >= sizeof name)
                len = sizeof name - 1;
            memcpy(name, line + 1, len);
            name[len] = '\0';
            if (!name[0]) {
                fail_at(c, TD_ERR_PARSE, "the section header [] has no name; valid sections: " VALID_SECTIONS);
                return NULL;
            }
            if (!known_section(name)) {
                const char *s = suggest_section(name);
                fail_at(c, TD_ERR_PARSE, "unknown section [%s]%s%s%s; valid sections: " VALID_SECTIONS,
                        name, s ? "; did you mean [" : "", s ? s : "", s ? "]?" : "");
                return NULL;
            }
            /* inih ignores whatever follows the ']': "[gear]junk" or
             * "[gear]]]" would pass for [gear] */
            const char *rest = close + 1;
            while (*rest == ' ' || *rest == '\t')
                rest++;
            if (*rest && !(*rest == ';' && rest > close + 1)) {
                fail_at(c, TD_ERR_PARSE, "'%.40s' after the section header [%s]; only blanks or a comment "
                        "(';' or '#' after a blank) may follow its ']'", rest, name);
                return NULL;
            }
            if (!c->first_section_line)
                c->first_section_line = c->line;
        } else {
            /* inih would report nothing here and blame the next key instead */
            fail_at(c, TD_ERR_PARSE, "section header '%.60s' lacks its closing ']'", line);
            return NULL;
        }
    }
    memcpy(buf, line, n);
    buf[n] = '\n';
    buf[n + 1] = '\0';
    return buf;
}

static int on_pair(void *user, const char *section, const char *name, const char *value)
{
    reader_ctx *c = user;
    if (c->failed)
        return 0;
    if (!name[0]) {
        fail_at(c, TD_ERR_PARSE, "'= %s' has no key before the '='; expected 'key = value'", value);
        return 0;
    }
    /* inih ends a value at ';' after a blank (read_line makes ' #' that
     * too): one left in the value was meant as a comment but stuck to it,
     * and no value holds ';' or '#' */
    const char *stuck = strpbrk(value, ";#");
    if (stuck) {
        fail_at(c, TD_ERR_PARSE, "%s%s%s%s = %s: an inline comment needs a blank before '%c' (write '%.*s %s'); "
                "no value holds ';' or '#'", section[0] ? "[" : "", section, section[0] ? "] " : "", name, value,
                *stuck, (int)(stuck - value), value, stuck);
        return 0;
    }
    if (section[0] == '\0') {
        if (strcmp(name, "version") != 0) {
            fail_at(c, TD_ERR_PARSE, "'%s' is outside any section; only 'version = %d' may come "
                    "before the first [section]", name, TD_PRESET_VERSION);
            return 0;
        }
        if (c->version_seen) {
            fail_at(c, TD_ERR_PARSE, "'version' is given twice");
            return 0;
        }
        if (strcmp(value, "1") != 0) {
            fail_at(c, TD_ERR_PARSE, "version = %s is not supported; this tribodyn reads "
                    "version = %d presets", value, TD_PRESET_VERSION);
            return 0;
        }
        c->version_seen = true;
        return 1;
    }
    const td_param_key *k = td_param_find(section, name);
    const td_param_list_key *lk = k ? NULL : td_param_list_find(section, name);
    if (lk) {
        size_t idx = list_key_index(lk);
        if (c->seen_line[idx]) {
            fail_at(c, TD_ERR_PARSE, "[%s] %s is given twice (first on line %d); keep one", section, name,
                    c->seen_line[idx]);
            return 0;
        }
        c->seen_line[idx] = c->line;
        double v[TD_OSC_MAX_HARMONICS];
        int count = 0;
        td_error perr;
        if (td_param_list_parse(lk, value, v, &count, &perr) != TD_OK) {
            fail_at(c, perr.code, "[%s] %s = %s: %s", section, name, value, perr.msg);
            return 0;
        }
        td_param_list_set(c->p, lk, v, count);
        if (c->origin)
            c->origin->line[idx] = c->line;
        return 1;
    }
    if (!k) {
        const char *where = NULL;
        const char *s = td_preset_suggest(section, name, &where);
        if (s && strcmp(where, section) != 0)
            fail_at(c, TD_ERR_PARSE, "unknown key '%s' in [%s]; did you mean '%s' in [%s]?", name,
                    section, s, where);
        else if (s)
            fail_at(c, TD_ERR_PARSE, "unknown key '%s' in [%s]; did you mean '%s'?", name, section, s);
        else
            fail_at(c, TD_ERR_PARSE, "unknown key '%s' in [%s] (see docs/guide.md for the keys)",
                    name, section);
        return 0;
    }
    size_t idx = key_index(k);
    if (c->seen_line[idx]) {
        fail_at(c, TD_ERR_PARSE, "[%s] %s is given twice (first on line %d); keep one", section,
                name, c->seen_line[idx]);
        return 0;
    }
    c->seen_line[idx] = c->line;
    double v;
    td_error perr;
    if (td_param_parse(k, value, &v, &perr) != TD_OK) {
        fail_at(c, perr.code, "[%s] %s = %s: %s", section, name, value, perr.msg);
        return 0;
    }
    td_param_set(c->p, k, v);
    if (c->origin)
        c->origin->line[idx] = c->line;
    return 1;
}

static td_status load(reader_ctx *c)
{
    size_t n = all_key_count();
    c->seen_line = calloc(n, sizeof *c->seen_line);
    if (!c->seen_line)
        return td_fail(c->err, TD_ERR_NOMEM, "out of memory reading %s", c->name);
    td_params_default(c->p);
    if (c->origin) {
        snprintf(c->origin->file, sizeof c->origin->file, "%s", c->name);
        memset(c->origin->line, 0, c->origin->count * sizeof *c->origin->line);
    }
    int rc = ini_parse_stream(read_line, c, on_pair, c);
    free(c->seen_line);
    if (c->failed)
        return c->err ? c->err->code : TD_ERR_PARSE;
    if (rc > 0) {
        c->line = rc;
        fail_at(c, TD_ERR_PARSE, "cannot read this line; expected 'key = value', '[section]' or "
                "a comment");
        return TD_ERR_PARSE;
    }
    if (rc < 0)
        return td_fail(c->err, TD_ERR_NOMEM, "%s: out of memory while reading", c->name);
    if (!c->version_seen) {
        c->line = c->first_section_line ? c->first_section_line : 1;
        fail_at(c, TD_ERR_PARSE, "missing 'version = %d' before the first section", TD_PRESET_VERSION);
        return TD_ERR_PARSE;
    }
    return TD_OK;
}

/* Opens a preset for reading: a regular file, or a pipe or FIFO that
 * something writes to within PRESET_PIPE_WAIT_MS (`--preset <(sed ...)`);
 * never a device or a FIFO without a writer, where a plain open or read
 * would block for good (and a blocked open() outlives SIGTERM). */
#define PRESET_PIPE_WAIT_MS 2000

static td_status preset_open(const char *path, FILE **out, td_error *err)
{
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return td_fail(err, TD_ERR_IO, "cannot read preset '%s': %s", path, strerror(errno));
    struct stat st;
    if (fstat(fd, &st) != 0) {
        int e = errno;
        close(fd);
        return td_fail(err, TD_ERR_IO, "cannot read preset '%s': %s", path, strerror(e));
    }
    const char *what = S_ISDIR(st.st_mode)                        ? "a directory"
                       : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "a device"
                       : S_ISSOCK(st.st_mode)                      ? "a socket"
                                                                   : NULL;
    if (what) {
        close(fd);
        return td_fail(err, TD_ERR_IO, "cannot read preset '%s': it is %s; give an .ini file", path, what);
    }
    if (S_ISFIFO(st.st_mode)) {
        struct pollfd pf = {.fd = fd, .events = POLLIN};
        int r;
        while ((r = poll(&pf, 1, PRESET_PIPE_WAIT_MS)) < 0 && errno == EINTR)
            ;
        /* data, or a writer that came and went (POLLHUP: read what it left) */
        if (r == 0) {
            close(fd);
            return td_fail(err, TD_ERR_IO,
                           "cannot read preset '%s': it is a FIFO and nothing wrote to it for %d s; start its "
                           "writer first, or give an .ini file",
                           path, PRESET_PIPE_WAIT_MS / 1000);
        }
    }
    int flags = fcntl(fd, F_GETFL);
    if (flags >= 0)
        fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
    FILE *f = fdopen(fd, "rb");
    if (!f) {
        int e = errno;
        close(fd);
        return td_fail(err, TD_ERR_IO, "cannot read preset '%s': %s", path, strerror(e));
    }
    *out = f;
    return TD_OK;
}

td_status td_preset_load(const char *path, td_params *p, td_preset_origin *origin, td_error *err)
{
    FILE *f = NULL;
    td_status st = preset_open(path, &f, err);
    if (st != TD_OK)
        return st;
    reader_ctx c = {.file = f, .name = path, .p = p, .origin = origin, .err = err};
    st = load(&c);
    if (st == TD_OK && ferror(f))
        st = td_fail(err, TD_ERR_IO, "cannot read preset '%s': read error", path);
    fclose(f);
    return st;
}

td_status td_preset_load_string(const char *text, const char *name, td_params *p,
                                td_preset_origin *origin, td_error *err)
{
    reader_ctx c = {.text = text, .name = name, .p = p, .origin = origin, .err = err};
    return load(&c);
}

td_status td_preset_apply_set(td_params *p, const char *assignment, td_preset_origin *origin,
                              td_error *err)
{
    /* messages echo at most the start of a long assignment, so that the
     * reason still fits in the message */
    char shown[96];
    snprintf(shown, sizeof shown, "%.80s%s", assignment, strlen(assignment) > 80 ? "..." : "");
    const char *eq = strchr(assignment, '=');
    const char *dot = strchr(assignment, '.');
    if (!eq || !dot || dot > eq)
        return td_fail(err, TD_ERR_PARSE, "--set %s: expected section.key=value, for example "
                       "--set operating.torque_pinion_nm=300", shown);
    char section[64], key[128], value[256];
    size_t ls = (size_t)(dot - assignment), lk = (size_t)(eq - dot - 1), lv = strlen(eq + 1);
    if (ls == 0 || lk == 0)
        return td_fail(err, TD_ERR_PARSE, "--set %s: expected section.key=value, for example "
                       "--set operating.torque_pinion_nm=300", shown);
    if (ls >= sizeof section || lk >= sizeof key || lv >= sizeof value)
        return td_fail(err, TD_ERR_PARSE, "--set %s: too long (section %zu, key %zu, value %zu characters); "
                       "at most %zu, %zu and %zu", shown, ls, lk, lv, sizeof section - 1, sizeof key - 1,
                       sizeof value - 1);
    memcpy(section, assignment, ls);
    section[ls] = '\0';
    memcpy(key, dot + 1, lk);
    key[lk] = '\0';
    memcpy(value, eq + 1, lv + 1);
    /* trim blanks around the value, as the INI reader does */
    char *v = value;
    while (*v == ' ' || *v == '\t')
        v++;
    size_t vl = strlen(v);
    while (vl > 0 && (v[vl - 1] == ' ' || v[vl - 1] == '\t'))
        v[--vl] = '\0';

    const td_param_key *k = td_param_find(section, key);
    const td_param_list_key *list = k ? NULL : td_param_list_find(section, key);
    if (list) {
        double items[TD_OSC_MAX_HARMONICS];
        int count = 0;
        td_error perr;
        if (td_param_list_parse(list, v, items, &count, &perr) != TD_OK)
            return td_fail(err, perr.code, "--set %s: %s", shown, perr.msg);
        td_param_list_set(p, list, items, count);
        if (origin && origin->line)
            origin->line[list_key_index(list)] = -1;
        return TD_OK;
    }
    if (!k) {
        if (!known_section(section)) {
            const char *s = suggest_section(section);
            return td_fail(err, TD_ERR_PARSE, "--set %s: unknown section '%s'%s%s%s", shown,
                           section, s ? "; did you mean '" : "", s ? s : "", s ? "'?" : "");
        }
        const char *where = NULL;
        const char *s = td_preset_suggest(section, key, &where);
        if (s)
            return td_fail(err, TD_ERR_PARSE, "--set %s: unknown key '%s' in [%s]; did you mean "
                           "'%s.%s'?", shown, key, section, where, s);
        return td_fail(err, TD_ERR_PARSE, "--set %s: unknown key '%s' in [%s]", shown, key, section);
    }
    double parsed;
    td_error perr;
    if (td_param_parse(k, v, &parsed, &perr) != TD_OK)
        return td_fail(err, perr.code, "--set %s: %s", shown, perr.msg);
    td_param_set(p, k, parsed);
    if (origin && origin->line)
        origin->line[key_index(k)] = -1;
    return TD_OK;
}

td_status td_preset_validate(const td_params *p, const td_preset_origin *origin, td_error *err)
{
    td_status st = td_params_check_relations(p, err);
    if (st == TD_OK) {
        td_gear g;
        st = td_gear_init(&g, p, err);
    }
    if (st == TD_OK || !err || !origin || !origin->line || !err->key[0])
        return st;
    /* say where the key to blame was set */
    char section[64];
    const char *dot = strchr(err->key, '.');
    if (!dot || (size_t)(dot - err->key) >= sizeof section)
        return st;
    memcpy(section, err->key, (size_t)(dot - err->key));
    section[dot - err->key] = '\0';
    const td_param_key *k = td_param_find(section, dot + 1);
    const td_param_list_key *lk = k ? NULL : td_param_list_find(section, dot + 1);
    if (!k && !lk)
        return st;
    int line = origin->line[k ? key_index(k) : list_key_index(lk)];
    if (line > 0)
        td_error_prefix(err, "%s:%d", origin->file, line);
    else if (line < 0 && k) {
        char value[64];
        td_param_format(p, k, value, sizeof value);
        td_error_prefix(err, "--set %s=%s", err->key, value);
    } else if (line < 0)
        td_error_prefix(err, "--set %s", err->key);
    else if (origin->file[0])
        td_error_prefix(err, "%s (%s not set there: the default applies)", origin->file, err->key);
    return st;
}

/* ---- writing ---- */

typedef struct {
    char *buf;
    size_t len, cap;
    bool oom;
} strbuf;

static void sb_printf(strbuf *sb, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static void sb_printf(strbuf *sb, const char *fmt, ...)
{
    if (sb->oom)
        return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int n = vsnprintf(sb->buf + sb->len, sb->cap - sb->len, fmt, ap);
        va_end(ap);
        if (n < 0) {
            sb->oom = true;
            return;
        }
        if ((size_t)n < sb->cap - sb->len) {
            sb->len += (size_t)n;
            return;
        }
        size_t cap = (sb->cap + (size_t)n + 1) * 2;
        char *nb = realloc(sb->buf, cap);
        if (!nb) {
            sb->oom = true;
            return;
        }
        sb->buf = nb;
        sb->cap = cap;
    }
}

static void format_lists(strbuf *sb, const td_params *p, const char *section)
{
    size_t nl;
    const td_param_list_key *lists = td_param_list_keys(&nl);
    for (size_t i = 0; i < nl; i++) {
        if (strcmp(lists[i].section, section) != 0)
            continue;
        char value[TD_OSC_MAX_HARMONICS * 26 + 8];
        td_param_list_format(p, &lists[i], value, sizeof value);
        sb_printf(sb, "; %s%s%s%s; comma-separated numbers in [%g, %g], at most %d\n", lists[i].help,
                  lists[i].unit[0] ? " [" : "", lists[i].unit, lists[i].unit[0] ? "]" : "", lists[i].min,
                  lists[i].max, lists[i].max_count);
        sb_printf(sb, "%s = %s\n", lists[i].key, value);
    }
}

char *td_preset_format(const td_params *p, const char *title)
{
    strbuf sb = {0};
    sb.cap = 4096;
    sb.buf = malloc(sb.cap);
    if (!sb.buf)
        return NULL;
    sb.buf[0] = '\0';
    sb_printf(&sb, "; tribodyn preset%s%s\n", title ? ": " : "", title ? title : "");
    sb_printf(&sb, "; Keys carry their units. Numbers use a decimal point. Keys left out\n"
                   "; keep their defaults (the paper's Table 1).\n");
    sb_printf(&sb, "version = %d\n", TD_PRESET_VERSION);
    size_t n;
    const td_param_key *keys = td_param_keys(&n);
    const char *current = "";
    for (size_t i = 0; i < n; i++) {
        if (strcmp(keys[i].section, current) != 0) {
            current = keys[i].section;
            sb_printf(&sb, "\n[%s]\n", current);
        }
        char value[64], range[160];
        td_param_format(p, &keys[i], value, sizeof value);
        td_param_describe_range(&keys[i], range, sizeof range);
        sb_printf(&sb, "; %s%s%s%s; %s\n", keys[i].help, keys[i].unit[0] ? " [" : "", keys[i].unit,
                  keys[i].unit[0] ? "]" : "", range);
        sb_printf(&sb, "%s = %s\n", keys[i].key, value);
        if (i + 1 == n || strcmp(keys[i + 1].section, current) != 0)
            format_lists(&sb, p, current);
    }
    if (sb.oom) {
        free(sb.buf);
        return NULL;
    }
    return sb.buf;
}

td_status td_preset_write(const char *path, const td_params *p, const char *title, td_error *err)
{
    char *text = td_preset_format(p, title);
    if (!text)
        return td_fail(err, TD_ERR_NOMEM, "out of memory formatting the preset");
    td_atomic_file af;
    td_status st = td_atomic_open(&af, path, err);
    if (st == TD_OK) {
        fputs(text, af.f);
        st = td_atomic_commit(&af, err);
    }
    free(text);
    return st;
}
