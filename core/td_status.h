/* Status codes and error reports shared by every core module.
 *
 * Functions return a td_status (0 = success, negative = failure, as in
 * SUNDIALS) and, when given a td_error, fill it with a message that names
 * what was wrong and what would be valid. No globals: the message lives in
 * the caller's struct, so the library is re-entrant. */
#ifndef TD_STATUS_H
#define TD_STATUS_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    TD_OK = 0,
    TD_ERR_INVALID = -1,   /* a parameter value is out of range or meaningless */
    TD_ERR_PARSE = -2,     /* a preset or option could not be read */
    TD_ERR_IO = -3,        /* a file could not be read or written */
    TD_ERR_NOMEM = -4,     /* an allocation failed */
    TD_ERR_SOLVER = -5,    /* an integrator or solver failed */
    TD_ERR_NOCONV = -6,    /* an iteration did not converge */
    TD_ERR_CANCELLED = -7, /* the caller's progress callback asked to stop */
    TD_ERR_GEOMETRY = -8   /* the gear pair cannot mesh as specified */
} td_status;

#define TD_ERROR_MSG_MAX 1024

typedef struct {
    td_status code;
    char msg[TD_ERROR_MSG_MAX];
    /* "section.key" of the parameter most to blame, when one is (lets the
     * preset layer add the file and line where it was set); else empty. */
    char key[64];
} td_error;

/* Short name of a status code: "invalid value", "parse error", ... */
const char *td_strerror(td_status code);

/* Fills err (if not NULL) with code and a printf-style message and returns
 * code, so that callers can write `return td_fail(err, TD_ERR_INVALID, ...)`. */
td_status td_fail(td_error *err, td_status code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

#ifdef __clang_analyzer__
/* clang-tidy's analyzer sees one file at a time, so it takes every
 * `st = ok ? ... : td_fail(...)` as possibly TD_OK and reports the paths
 * that follow. This tells it that td_fail returns its code; the build never
 * sees it. (td_status.c defines the function as (td_fail).) */
static inline td_status td_fail_returns_(td_status ignored, td_status code)
{
    (void)ignored;
    return code;
}
#define td_fail(err, code, ...) td_fail_returns_(td_fail((err), (code), __VA_ARGS__), (code))
#endif

/* A message longer than TD_ERROR_MSG_MAX keeps its start and its end (the
 * reason) and loses its middle. */

/* path shortened to fit buf (size bytes) by cutting its middle, for a
 * message that names a very long path; returns buf. */
const char *td_short_path(const char *path, char *buf, size_t size);

/* Prepends "prefix: " to the message already in err (context for a caller). */
void td_error_prefix(td_error *err, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

void td_error_clear(td_error *err);

/* Records the parameter to blame (see td_error.key). */
void td_error_blame(td_error *err, const char *section_dot_key);

/* Progress report: fraction in [0, 1] of the work called `what`. A non-zero
 * return asks the computation to stop; it then returns TD_ERR_CANCELLED
 * without leaving partial results behind. */
typedef int (*td_progress_fn)(void *user, double fraction, const char *what);

typedef struct {
    td_progress_fn fn;
    void *user;
} td_progress;

/* Calls the callback if there is one; returns non-zero when cancelled. */
int td_progress_report(const td_progress *progress, double fraction, const char *what);

/* Monotonic wall time in milliseconds, for the timings reported with results. */
double td_now_ms(void);

#ifdef __cplusplus
}
#endif

#endif
