/* libFuzzer target for the preset reader (td_preset_load_string), the --set
 * parser (td_preset_apply_set) and the writer (td_preset_format).
 *
 * Besides "no crash, no sanitizer report" it checks two promises of
 * td_preset.h: a preset that loads, written by td_preset_format, loads again
 * to exactly the same values; and a refused --set leaves the parameters as
 * they were. A broken promise aborts, which libFuzzer reports as a crash.
 *
 * Build: cmake --workflow --preset fuzz; run: scripts/fuzz (CI) or
 * build/fuzz/tests/fuzz/fuzz_preset tests/fuzz/corpus. */
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "td_preset.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void broken(const char *what, const char *text) __attribute__((noreturn));

static void broken(const char *what, const char *text)
{
    fprintf(stderr, "fuzz_preset: %s\n--- text ---\n%s\n--- end ---\n", what, text ? text : "(none)");
    abort();
}

/* Equal, and -0 is not 0 (no key can hold a NaN: the reader refuses them). */
static bool same_number(double a, double b)
{
    return a == b && signbit(a) == signbit(b);
}

/* The first key whose value differs between a and b, described in msg;
 * false when every key and list is the same. */
static bool differs(const td_params *a, const td_params *b, char *msg, size_t size)
{
    size_t n, nl;
    const td_param_key *keys = td_param_keys(&n);
    const td_param_list_key *lists = td_param_list_keys(&nl);
    for (size_t i = 0; i < n; i++) {
        double va = td_param_get(a, &keys[i]), vb = td_param_get(b, &keys[i]);
        if (!same_number(va, vb)) {
            snprintf(msg, size, "[%s] %s = %.17g became %.17g", keys[i].section, keys[i].key, va, vb);
            return true;
        }
    }
    for (size_t i = 0; i < nl; i++) {
        const double *la, *lb;
        int ca = td_param_list_get(a, &lists[i], &la), cb = td_param_list_get(b, &lists[i], &lb);
        bool same = ca == cb;
        for (int j = 0; same && j < ca; j++)
            same = same_number(la[j], lb[j]);
        if (!same) {
            snprintf(msg, size, "[%s] %s (%d entries) became a different list (%d entries)", lists[i].section,
                     lists[i].key, ca, cb);
            return true;
        }
    }
    return false;
}

/* What td_preset_format writes must load again, to the same values. */
static void round_trip(const td_params *p)
{
    char *text = td_preset_format(p, "fuzz");
    if (!text)
        return; /* out of memory: nothing to check */
    td_params q;
    td_error err;
    if (td_preset_load_string(text, "formatted.ini", &q, NULL, &err) != TD_OK) {
        char msg[TD_ERROR_MSG_MAX + 64];
        snprintf(msg, sizeof msg, "td_preset_format wrote a preset that does not load: %s", err.msg);
        broken(msg, text);
    }
    char msg[256];
    if (differs(p, &q, msg, sizeof msg))
        broken(msg, text);
    free(text);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    /* the reader takes a C string: an embedded NUL ends the text there */
    char *text = malloc(size + 1);
    if (!text)
        return 0;
    memcpy(text, data, size);
    text[size] = '\0';

    td_params p;
    td_error err;
    td_preset_origin origin;
    if (td_preset_origin_init(&origin) != TD_OK) {
        free(text);
        return 0;
    }
    if (td_preset_load_string(text, "fuzz.ini", &p, &origin, &err) == TD_OK) {
        /* the geometry check runs on whatever ranges the reader let through */
        (void)td_preset_validate(&p, &origin, &err);
        round_trip(&p);
    } else {
        td_params_default(&p);
    }

    /* the first line as a --set assignment, over what was loaded */
    char *nl = strchr(text, '\n');
    if (nl)
        *nl = '\0';
    td_params before = p;
    char msg[256];
    if (td_preset_apply_set(&p, text, &origin, &err) == TD_OK) {
        (void)td_preset_validate(&p, &origin, &err);
        round_trip(&p);
    } else if (differs(&before, &p, msg, sizeof msg)) {
        char what[300];
        snprintf(what, sizeof what, "a refused --set changed the parameters: %s", msg);
        broken(what, text);
    }

    td_preset_origin_free(&origin);
    free(text);
    return 0;
}
