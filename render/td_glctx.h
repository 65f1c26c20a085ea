/* An offscreen OpenGL context, behind a small interface so that another
 * backend (EGL surfaceless) can replace OSMesa (Mesa 25.1 removed it).
 * The context is a compatibility profile (fixed-function GL is enough for
 * a lit surface). One context per thread at a time. */
#ifndef TD_GLCTX_H
#define TD_GLCTX_H

#include "td_status.h"

typedef struct td_glctx td_glctx;

/* A width x height RGBA context with a depth buffer, made current. */
td_glctx *td_glctx_create(int width, int height, td_error *err);

/* Finishes rendering (glFinish) and copies the pixels to rgba (width *
 * height * 4 bytes of the size the context was made or acquired at,
 * straight alpha), top row first. */
td_status td_glctx_read(td_glctx *c, unsigned char *rgba, td_error *err);

void td_glctx_free(td_glctx *c);

/* A context for one render of width x height pixels, made current on this
 * thread: one kept by td_glctx_release (on any thread) when there is one,
 * else a new one. Making a context costs llvmpipe its threads and its
 * shader variants; a kept one has both. Its buffer may be larger than
 * width x height: the viewport and scissor are the bottom-left width x
 * height, and td_glctx_read reads just those. */
td_glctx *td_glctx_acquire(int width, int height, td_error *err);

/* Unbinds c from this thread and keeps it for the next td_glctx_acquire (a
 * few are kept; the rest are freed). NULL: nothing. */
void td_glctx_release(td_glctx *c);

/* Frees the kept contexts (none may be in use); they are otherwise kept
 * for the life of the process. */
void td_glctx_drain(void);

/* Which backend this build uses ("osmesa"). */
const char *td_glctx_backend(void);

#endif
