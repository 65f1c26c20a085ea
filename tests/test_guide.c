/* The user guide keeps to the program: every key of the key table (scalar and
 * list keys) has a row in the preset reference of docs/guide.md, under its
 * section, with the unit, default and range the program uses; no row names a
 * key that does not exist. Run with a path (argv[1] or TD_GUIDE) to check
 * another copy of the guide. */
#include <ctype.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "spawn.h"
#include "td_params.h"

#define REL_TOL 1e-9
#define MAX_ROWS 256
#define CELL 512

typedef struct {
    int line;
    char section[64];
    char key[CELL], unit[CELL], def[CELL], range[CELL];
} row;

static const char *guide_arg;   /* argv[1], if given */
static char guide_path[1024];
static row rows[MAX_ROWS];
static int nrows;
static char setup_error[2048];
static bool quiet; /* the self-test's deliberate mismatches are not reported */

static void report(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static void report(const char *fmt, ...)
{
    if (quiet)
        return;
    va_list ap;
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
}

/* ---- reading the reference tables ---- */

static void trim(char *s)
{
    size_t n = strlen(s);
    while (n > 0 && isspace((unsigned char)s[n - 1]))
        s[--n] = '\0';
    size_t i = 0;
    while (s[i] && isspace((unsigned char)s[i]))
        i++;
    memmove(s, s + i, n - i + 1);
}

/* Splits a table line "| a | b | ... |" into at most max cells (pipes
 * escaped as \| stay in the cell); returns the number of cells. */
static int split_cells(const char *line, char cells[][CELL], int max)
{
    const char *c = strchr(line, '|');
    if (!c)
        return 0;
    c++;
    int n = 0;
    while (*c && *c != '\n') {
        char buf[CELL];
        size_t len = 0;
        while (*c && *c != '\n' && !(*c == '|' && (len == 0 || buf[len - 1] != '\\'))) {
            if (len + 1 < sizeof buf)
                buf[len++] = *c;
            c++;
        }
        buf[len] = '\0';
        if (*c != '|')
            break; /* text after the last pipe */
        c++;
        if (n < max) {
            snprintf(cells[n], CELL, "%s", buf);
            trim(cells[n]);
        }
        n++;
    }
    return n;
}

static void strip_backticks(char *s)
{
    size_t n = strlen(s);
    if (n >= 2 && s[0] == '`' && s[n - 1] == '`') {
        memmove(s, s + 1, n - 2);
        s[n - 2] = '\0';
    }
}

/* Reads the rows of the tables under "## Preset reference", each with the
 * "### [section]" it stands under. Returns 0, or -1 with setup_error. */
static int read_guide(const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        snprintf(setup_error, sizeof setup_error, "cannot open the guide %s", path);
        return -1;
    }
    char line[4096], section[64] = "";
    int lineno = 0;
    bool in_reference = false, seen_reference = false;
    nrows = 0;
    while (fgets(line, sizeof line, f)) {
        lineno++;
        if (strncmp(line, "## ", 3) == 0) {
            in_reference = strncmp(line, "## Preset reference", 19) == 0;
            seen_reference = seen_reference || in_reference;
            section[0] = '\0';
            continue;
        }
        if (!in_reference)
            continue;
        if (strncmp(line, "### [", 5) == 0) {
            const char *close = strchr(line + 5, ']');
            size_t len = close ? (size_t)(close - (line + 5)) : 0;
            if (len == 0 || len >= sizeof section) {
                snprintf(setup_error, sizeof setup_error, "%s:%d: a section heading must read ### [name]", path,
                         lineno);
                fclose(f);
                return -1;
            }
            memcpy(section, line + 5, len);
            section[len] = '\0';
            continue;
        }
        if (strncmp(line, "| `", 3) != 0)
            continue; /* prose, table headers and separators */
        char cells[6][CELL];
        int n = split_cells(line, cells, 6);
        if (n != 5) {
            snprintf(setup_error, sizeof setup_error,
                     "%s:%d: a reference row needs 5 cells (key | unit | default | valid range | meaning), "
                     "this one has %d",
                     path, lineno, n);
            fclose(f);
            return -1;
        }
        if (!section[0]) {
            snprintf(setup_error, sizeof setup_error, "%s:%d: a reference row before any ### [section] heading",
                     path, lineno);
            fclose(f);
            return -1;
        }
        if (nrows == MAX_ROWS) {
            snprintf(setup_error, sizeof setup_error, "%s: more than %d reference rows", path, MAX_ROWS);
            fclose(f);
            return -1;
        }
        row *r = &rows[nrows++];
        r->line = lineno;
        snprintf(r->section, sizeof r->section, "%s", section);
        snprintf(r->key, sizeof r->key, "%s", cells[0]);
        strip_backticks(r->key);
        snprintf(r->unit, sizeof r->unit, "%s", cells[1]);
        snprintf(r->def, sizeof r->def, "%s", cells[2]);
        snprintf(r->range, sizeof r->range, "%s", cells[3]);
    }
    fclose(f);
    if (!seen_reference) {
        snprintf(setup_error, sizeof setup_error, "%s has no '## Preset reference' section", path);
        return -1;
    }
    if (nrows == 0) {
        snprintf(setup_error, sizeof setup_error, "%s: no rows in the preset reference", path);
        return -1;
    }
    return 0;
}

static int setup(void **state)
{
    (void)state;
    const char *env = getenv("TD_GUIDE");
    if (guide_arg)
        snprintf(guide_path, sizeof guide_path, "%s", guide_arg);
    else if (env && env[0])
        snprintf(guide_path, sizeof guide_path, "%s", env);
    else
        td_source_path("docs/guide.md", guide_path, sizeof guide_path);
    setup_error[0] = '\0';
    if (read_guide(guide_path) != 0)
        nrows = -1;
    return 0;
}

static void require_rows(void)
{
    if (nrows < 0)
        fail_msg("%s", setup_error);
}

static const row *find_row(const char *section, const char *key)
{
    for (int i = 0; i < nrows; i++)
        if (strcmp(rows[i].section, section) == 0 && strcmp(rows[i].key, key) == 0)
            return &rows[i];
    return NULL;
}

/* ---- comparing cells ---- */

static bool close_enough(double a, double b)
{
    if (a == b)
        return true;
    return fabs(a - b) <= REL_TOL * fmax(fabs(a), fabs(b));
}

/* The whole cell as one number. */
static bool cell_number(const char *s, double *v)
{
    char *end;
    *v = strtod(s, &end);
    if (end == s)
        return false;
    while (isspace((unsigned char)*end))
        end++;
    return *end == '\0' && isfinite(*v);
}

/* The numbers in a text, in order: a number starts at a digit, or at a sign
 * or point followed by a digit, not inside a word (iso6336). Each one's
 * position goes to at[] (the first character) and after[] (past its end). */
static int numbers_in(const char *s, double *out, size_t *at, size_t *after, int max)
{
    int n = 0;
    size_t i = 0, len = strlen(s);
    while (i < len) {
        bool starts = isdigit((unsigned char)s[i]) ||
                      ((s[i] == '-' || s[i] == '+' || s[i] == '.') && isdigit((unsigned char)s[i + 1]));
        bool in_word = i > 0 && (isalnum((unsigned char)s[i - 1]) || s[i - 1] == '_' || s[i - 1] == '.');
        if (!starts || in_word) {
            i++;
            continue;
        }
        char *end;
        double v = strtod(s + i, &end);
        size_t stop = (size_t)(end - s);
        if (stop <= i) {
            i++;
            continue;
        }
        if (n < max) {
            out[n] = v;
            at[n] = i;
            after[n] = stop;
        }
        n++;
        i = stop;
    }
    return n;
}

static char prev_char(const char *s, size_t i)
{
    while (i > 0 && s[i - 1] == ' ')
        i--;
    if (i == 0)
        return '\0';
    return s[i - 1];
}

static char next_char(const char *s, size_t i)
{
    while (s[i] == ' ')
        i++;
    return s[i];
}

/* Whether word appears in s as a whole word. */
static bool has_word(const char *s, const char *word)
{
    size_t wl = strlen(word);
    for (const char *p = strstr(s, word); p; p = strstr(p + 1, word)) {
        bool left = p == s || !(isalnum((unsigned char)p[-1]) || p[-1] == '_');
        bool right = !(isalnum((unsigned char)p[wl]) || p[wl] == '_');
        if (left && right)
            return true;
    }
    return false;
}

static void unit_text(const char *unit, char *buf, size_t size)
{
    snprintf(buf, size, "%s", unit[0] ? unit : "-");
}

/* ---- the tests ---- */

static void every_key_is_in_the_reference(void **state)
{
    (void)state;
    require_rows();
    int missing = 0;
    size_t n, nl;
    const td_param_key *keys = td_param_keys(&n);
    const td_param_list_key *lists = td_param_list_keys(&nl);
    for (size_t i = 0; i < n; i++)
        if (!find_row(keys[i].section, keys[i].key)) {
            report("[%s] %s is missing from the preset reference of %s (a row under ### [%s])\n",
                        keys[i].section, keys[i].key, guide_path, keys[i].section);
            missing++;
        }
    for (size_t i = 0; i < nl; i++)
        if (!find_row(lists[i].section, lists[i].key)) {
            report("[%s] %s (a list key) is missing from the preset reference of %s\n", lists[i].section,
                        lists[i].key, guide_path);
            missing++;
        }
    if (missing)
        fail_msg("%d key(s) of the key table are missing from %s", missing, guide_path);
}

static void the_reference_names_only_real_keys(void **state)
{
    (void)state;
    require_rows();
    int bad = 0;
    for (int i = 0; i < nrows; i++) {
        const row *r = &rows[i];
        if (!td_param_find(r->section, r->key) && !td_param_list_find(r->section, r->key)) {
            report("%s:%d: [%s] %s is not a key of tribodyn (stale documentation?)\n", guide_path, r->line,
                        r->section, r->key);
            bad++;
        }
        for (int j = 0; j < i; j++)
            if (strcmp(rows[j].section, r->section) == 0 && strcmp(rows[j].key, r->key) == 0) {
                report("%s:%d: [%s] %s is listed twice (also line %d)\n", guide_path, r->line, r->section,
                            r->key, rows[j].line);
                bad++;
            }
    }
    if (bad)
        fail_msg("%d row(s) of the preset reference in %s name no key, or one twice", bad, guide_path);
}

static void units_match(void **state)
{
    (void)state;
    require_rows();
    int bad = 0;
    for (int i = 0; i < nrows; i++) {
        const row *r = &rows[i];
        const td_param_key *k = td_param_find(r->section, r->key);
        const td_param_list_key *lk = td_param_list_find(r->section, r->key);
        if (!k && !lk)
            continue; /* reported by the_reference_names_only_real_keys */
        char want[64];
        unit_text(k ? k->unit : lk->unit, want, sizeof want);
        if (strcmp(r->unit, want) != 0) {
            report("%s:%d: [%s] %s: the guide's unit is '%s', the program's is '%s'\n", guide_path, r->line,
                        r->section, r->key, r->unit, want);
            bad++;
        }
    }
    if (bad)
        fail_msg("%d unit(s) in %s differ from the key table", bad, guide_path);
}

/* Returns false (after printing why) when the guide's default is not the
 * program's. */
static bool default_matches(const row *r, const td_param_key *k, const td_params *d)
{
    double actual = td_param_get(d, k);
    char want[128];
    td_param_format(d, k, want, sizeof want);
    switch (k->type) {
    case TD_KEY_BOOL:
    case TD_KEY_ENUM:
        if (strcmp(r->def, want) == 0)
            return true;
        break;
    case TD_KEY_INT:
    case TD_KEY_REAL: {
        if ((k->flags & TD_KEY_AUTO) && actual == 0.0) {
            if (strcmp(r->def, "auto") == 0)
                return true;
            break;
        }
        double v;
        if (!cell_number(r->def, &v)) {
            report("%s:%d: [%s] %s: the guide's default '%s' is not a number; the default is %s\n", guide_path,
                        r->line, r->section, r->key, r->def, want);
            return false;
        }
        if (close_enough(v, actual))
            return true;
        break;
    }
    }
    report("%s:%d: [%s] %s: the guide's default is '%s', the program's is %s\n", guide_path, r->line, r->section,
                r->key, r->def, want);
    return false;
}

static bool list_default_matches(const row *r, const td_param_list_key *k, const td_params *d)
{
    char want[1024];
    td_param_list_format(d, k, want, sizeof want);
    const char *shown = want[0] ? want : "(empty)";
    if (strcmp(r->def, shown) == 0)
        return true;
    report("%s:%d: [%s] %s: the guide's default is '%s', the program's is '%s'\n", guide_path, r->line,
                r->section, r->key, r->def, shown);
    return false;
}

static void defaults_match(void **state)
{
    (void)state;
    require_rows();
    td_params d;
    td_params_default(&d);
    int bad = 0;
    for (int i = 0; i < nrows; i++) {
        const row *r = &rows[i];
        const td_param_key *k = td_param_find(r->section, r->key);
        const td_param_list_key *lk = td_param_list_find(r->section, r->key);
        bool ok = k ? default_matches(r, k, &d) : !lk || list_default_matches(r, lk, &d);
        bad += ok ? 0 : 1;
    }
    if (bad)
        fail_msg("%d default(s) in %s differ from td_params_default", bad, guide_path);
}

/* Checks the numbers of a range cell against the expected ones; false after
 * printing why. */
static bool numbers_match(const row *r, const double *want, int nwant, const char *text)
{
    double got[8];
    size_t at[8], after[8];
    int n = numbers_in(r->range, got, at, after, 8);
    bool ok = n == nwant;
    for (int i = 0; ok && i < n; i++)
        ok = close_enough(got[i], want[i]);
    if (!ok)
        report("%s:%d: [%s] %s: the guide's range is '%s', the program's is '%s'\n", guide_path, r->line,
                    r->section, r->key, r->range, text);
    return ok;
}

static bool range_matches(const row *r, const td_param_key *k)
{
    char want[256];
    td_param_describe_range(k, want, sizeof want);
    bool ok = true;
    switch (k->type) {
    case TD_KEY_BOOL: ok = has_word(r->range, "on") && has_word(r->range, "off"); break;
    case TD_KEY_ENUM:
        for (const char *const *c = k->choices; *c && ok; c++)
            ok = has_word(r->range, *c);
        break;
    case TD_KEY_INT:
    case TD_KEY_REAL: {
        double lim[2] = {k->min, k->max};
        bool bounded = isfinite(k->max);
        if (!numbers_match(r, lim, bounded ? 2 : 1, want))
            return false;
        double got[2];
        size_t at[2], after[2];
        numbers_in(r->range, got, at, after, 2);
        if (bounded) {
            /* the brackets say which ends are allowed */
            ok = prev_char(r->range, at[0]) == ((k->flags & TD_KEY_MIN_OPEN) ? '(' : '[') &&
                 next_char(r->range, after[1]) == ((k->flags & TD_KEY_MAX_OPEN) ? ')' : ']');
        } else {
            bool ge = strstr(r->range, ">=") != NULL;
            ok = strchr(r->range, '>') != NULL && ge == ((k->flags & TD_KEY_MIN_OPEN) == 0);
        }
        ok = ok && has_word(r->range, "auto") == ((k->flags & TD_KEY_AUTO) != 0);
        ok = ok && has_word(r->range, "integer") == (k->type == TD_KEY_INT);
        break;
    }
    }
    if (!ok)
        report("%s:%d: [%s] %s: the guide's range is '%s', the program's is '%s'\n", guide_path, r->line,
                    r->section, r->key, r->range, want);
    return ok;
}

static bool list_range_matches(const row *r, const td_param_list_key *k)
{
    char text[256];
    snprintf(text, sizeof text, "comma-separated numbers in [%.17g, %.17g], at most %d", k->min, k->max,
             k->max_count);
    double want[3] = {k->min, k->max, k->max_count};
    return numbers_match(r, want, 3, text);
}

static void ranges_match(void **state)
{
    (void)state;
    require_rows();
    int bad = 0;
    for (int i = 0; i < nrows; i++) {
        const row *r = &rows[i];
        const td_param_key *k = td_param_find(r->section, r->key);
        const td_param_list_key *lk = td_param_list_find(r->section, r->key);
        bool ok = k ? range_matches(r, k) : !lk || list_range_matches(r, lk);
        bad += ok ? 0 : 1;
    }
    if (bad)
        fail_msg("%d range(s) in %s differ from the key table", bad, guide_path);
}

/* The checks themselves: a reader that missed everything would pass. */
static void the_checks_see_a_wrong_cell(void **state)
{
    (void)state;
    quiet = true;
    td_params d;
    td_params_default(&d);
    const td_param_key *k = td_param_find("gear", "module_mm");
    assert_non_null(k);
    row r = {.line = 0, .section = "gear", .key = "module_mm", .unit = "mm", .def = "2.5", .range = "(0, 100]"};
    assert_true(default_matches(&r, k, &d));
    assert_true(range_matches(&r, k));
    snprintf(r.def, sizeof r.def, "2.6");
    assert_false(default_matches(&r, k, &d));
    snprintf(r.range, sizeof r.range, "[0, 100]");
    assert_false(range_matches(&r, k));
    snprintf(r.range, sizeof r.range, "(0, 1000]");
    assert_false(range_matches(&r, k));
    const td_param_key *th = td_param_find("solver", "threads");
    assert_non_null(th);
    row t = {.line = 0, .section = "solver", .key = "threads", .unit = "threads", .def = "auto",
             .range = "an integer in (0, 64] or auto"};
    assert_true(default_matches(&t, th, &d));
    assert_true(range_matches(&t, th));
    snprintf(t.range, sizeof t.range, "an integer in (0, 64]");
    assert_false(range_matches(&t, th));
    const td_param_key *ms = td_param_find("model", "mesh_stiffness");
    assert_non_null(ms);
    row m = {.line = 0, .section = "model", .key = "mesh_stiffness", .unit = "-", .def = "iso6336",
             .range = "ishikawa, iso6336 or potential"};
    assert_false(default_matches(&m, ms, &d));
    assert_true(range_matches(&m, ms));
    quiet = false;
}

int main(int argc, char **argv)
{
    if (argc > 1)
        guide_arg = argv[1];
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_key_is_in_the_reference),
        cmocka_unit_test(the_reference_names_only_real_keys),
        cmocka_unit_test(units_match),
        cmocka_unit_test(defaults_match),
        cmocka_unit_test(ranges_match),
        cmocka_unit_test(the_checks_see_a_wrong_cell),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
