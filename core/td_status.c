#include "td_status.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

const char *td_strerror(td_status code)
{
    switch (code) {
    case TD_OK: return "success";
    case TD_ERR_INVALID: return "invalid value";
    case TD_ERR_PARSE: return "parse error";
    case TD_ERR_IO: return "input/output error";
    case TD_ERR_NOMEM: return "out of memory";
    case TD_ERR_SOLVER: return "solver failure";
    case TD_ERR_NOCONV: return "no convergence";
    case TD_ERR_CANCELLED: return "cancelled";
    case TD_ERR_GEOMETRY: return "impossible gear geometry";
    }
    return "unknown status";
}

/* Puts text into a buffer of `size`; text that does not fit loses its
 * middle, not its end: a message names the file first and the reason last,
 * and the reason is what the user needs. */
static void fit_middle(char *out, size_t size, const char *text, size_t n)
{
    static const char gap[] = " ... ";
    if (n < size) {
        memcpy(out, text, n);
        out[n] = '\0';
        return;
    }
    size_t keep = size - sizeof gap, head = keep / 3, tail = keep - head;
    memcpy(out, text, head);
    memcpy(out + head, gap, sizeof gap - 1);
    memcpy(out + head + sizeof gap - 1, text + n - tail, tail);
    out[size - 1] = '\0';
}

/* the parentheses keep the analyzer's td_fail macro (td_status.h) out of the definition */
td_status (td_fail)(td_error *err, td_status code, const char *fmt, ...)
{
    if (err) {
        va_list ap, again;
        va_start(ap, fmt);
        va_copy(again, ap);
        err->code = code;
        err->key[0] = '\0';
        int n = vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        if (n >= (int)sizeof err->msg) {
            char *whole = malloc((size_t)n + 1);
            if (whole) {
                vsnprintf(whole, (size_t)n + 1, fmt, again);
                fit_middle(err->msg, sizeof err->msg, whole, (size_t)n);
                free(whole);
            }
        }
        va_end(again);
        va_end(ap);
    }
    return code;
}

const char *td_short_path(const char *path, char *buf, size_t size)
{
    fit_middle(buf, size, path, strlen(path));
    return buf;
}

void td_error_prefix(td_error *err, const char *fmt, ...)
{
    if (!err)
        return;
    char prefix[TD_ERROR_MSG_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(prefix, sizeof prefix, fmt, ap);
    va_end(ap);
    /* prefix + ": " + old message; what does not fit goes from the middle */
    size_t n = strlen(prefix), m = strlen(err->msg);
    char *whole = malloc(n + 2 + m + 1);
    if (!whole)
        return;
    snprintf(whole, n + 2 + m + 1, "%s: %s", prefix, err->msg);
    fit_middle(err->msg, sizeof err->msg, whole, n + 2 + m);
    free(whole);
}

void td_error_clear(td_error *err)
{
    if (err) {
        err->code = TD_OK;
        err->msg[0] = '\0';
        err->key[0] = '\0';
    }
}

void td_error_blame(td_error *err, const char *section_dot_key)
{
    if (err)
        snprintf(err->key, sizeof err->key, "%s", section_dot_key);
}

int td_progress_report(const td_progress *progress, double fraction, const char *what)
{
    if (!progress || !progress->fn)
        return 0;
    return progress->fn(progress->user, fraction, what);
}

double td_now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}
