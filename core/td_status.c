#include "td_status.h"

#include <stdarg.h>
#include <stdio.h>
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

/* the parentheses keep the analyzer's td_fail macro (td_status.h) out of the definition */
td_status (td_fail)(td_error *err, td_status code, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        err->code = code;
        err->key[0] = '\0';
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
    }
    return code;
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
    /* prefix + ": " + old message, truncated to the buffer */
    char old[TD_ERROR_MSG_MAX];
    memcpy(old, err->msg, sizeof old);
    size_t cap = sizeof err->msg - 1, n = strlen(prefix);
    if (n > cap)
        n = cap;
    memcpy(err->msg, prefix, n);
    size_t used = n;
    for (const char *s = ": "; *s && used < cap; s++)
        err->msg[used++] = *s;
    size_t m = strlen(old);
    if (m > cap - used)
        m = cap - used;
    memcpy(err->msg + used, old, m);
    err->msg[used + m] = '\0';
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
