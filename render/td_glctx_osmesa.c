/* The offscreen GL context on OSMesa (Mesa's software rasteriser, llvmpipe
 * in Debian 12): needs no display, no GPU and no window system, so figures
 * render the same in CI as on a desktop. libOSMesa is opened at the first
 * context (see td_gl.h for why not at link time). */
#include "td_glctx.h"

#include <GL/gl.h>
#include <GL/osmesa.h>
#include <dlfcn.h>
#include <pthread.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "td_gl.h"

td_gl_api td_gl;

/* Debian 12's libosmesa6; the unversioned name is the -dev package's link */
static const char *const library_names[] = {"libOSMesa.so.8", "libOSMesa.so"};

static struct {
    OSMesaContext (*CreateContextExt)(GLenum format, GLint depth, GLint stencil, GLint accum, OSMesaContext share);
    GLboolean (*MakeCurrent)(OSMesaContext ctx, void *buffer, GLenum type, GLsizei width, GLsizei height);
    void (*DestroyContext)(OSMesaContext ctx);
    OSMesaContext (*GetCurrentContext)(void);
    void (*PixelStore)(GLint pname, GLint value);
} osm;

static pthread_once_t load_once = PTHREAD_ONCE_INIT;
static char load_error[512]; /* empty when loaded */

static void *symbol(void *lib, const char *name)
{
    void *f = dlsym(lib, name);
    if (!f && !load_error[0])
        snprintf(load_error, sizeof load_error, "libOSMesa lacks %s", name);
    return f;
}

static void load_osmesa(void)
{
    void *lib = NULL;
    for (size_t i = 0; i < sizeof library_names / sizeof library_names[0] && !lib; i++)
        lib = dlopen(library_names[i], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        snprintf(load_error, sizeof load_error,
                 "3-D views need Mesa's offscreen GL, libOSMesa.so.8 (Debian: libosmesa6, in scripts/setup-deps): %s",
                 dlerror());
        return;
    }
    /* POSIX: a data pointer from dlsym converts to a function pointer */
    *(void **)&osm.CreateContextExt = symbol(lib, "OSMesaCreateContextExt");
    *(void **)&osm.MakeCurrent = symbol(lib, "OSMesaMakeCurrent");
    *(void **)&osm.DestroyContext = symbol(lib, "OSMesaDestroyContext");
    *(void **)&osm.GetCurrentContext = symbol(lib, "OSMesaGetCurrentContext");
    *(void **)&osm.PixelStore = symbol(lib, "OSMesaPixelStore");
#define TD_GL_LOAD(ret, name, params) *(void **)&td_gl.name = symbol(lib, "gl" #name);
    TD_GL_FUNCTIONS(TD_GL_LOAD)
#undef TD_GL_LOAD
    /* the library stays loaded: contexts come and go for the whole run */
}

struct td_glctx {
    OSMesaContext ctx;
    unsigned char *buf; /* the colour buffer OSMesa renders into, bottom row first */
    int width, height;  /* the render's size: the viewport, at the buffer's bottom left */
    int buf_w, buf_h;   /* the buffer's size */
};

/* Mesa's software rasteriser refuses buffers wider or taller than this */
enum { MAX_SIDE = 16384 };

static td_status check_size(int width, int height, td_error *err)
{
    if (width < 1 || height < 1 || width > MAX_SIDE || height > MAX_SIDE)
        return td_fail(err, TD_ERR_INVALID, "offscreen GL context of %d x %d pixels: each side must be 1 to %d", width,
                       height, MAX_SIDE);
    pthread_once(&load_once, load_osmesa);
    if (load_error[0])
        return td_fail(err, TD_ERR_IO, "%s", load_error);
    return TD_OK;
}

/* Binds c's buffer (buf_w x buf_h) on this thread, the render's width x height at its bottom left */
static td_status bind(td_glctx *c, int width, int height, td_error *err)
{
    if (!osm.MakeCurrent(c->ctx, c->buf, GL_UNSIGNED_BYTE, c->buf_w, c->buf_h))
        return td_fail(err, TD_ERR_IO, "cannot make the OSMesa GL context of %d x %d pixels current", c->buf_w,
                       c->buf_h);
    /* the buffer's row 0 is the bottom of the viewport (GL convention); td_glctx_read flips */
    osm.PixelStore(OSMESA_Y_UP, 1);
    c->width = width;
    c->height = height;
    glViewport(0, 0, width, height);
    /* glClear clears the scissor box only: the rest of a larger buffer is never read */
    glScissor(0, 0, width, height);
    if (width < c->buf_w || height < c->buf_h)
        glEnable(GL_SCISSOR_TEST);
    else
        glDisable(GL_SCISSOR_TEST);
    return TD_OK;
}

static td_glctx *make(int buf_w, int buf_h, int width, int height, td_error *err)
{
    td_glctx *c = calloc(1, sizeof *c);
    if (c)
        c->buf = malloc((size_t)buf_w * (size_t)buf_h * 4);
    if (!c || !c->buf) {
        free(c);
        td_fail(err, TD_ERR_NOMEM, "out of memory for an offscreen GL context of %d x %d pixels", buf_w, buf_h);
        return NULL;
    }
    c->buf_w = buf_w;
    c->buf_h = buf_h;
    c->ctx = osm.CreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
    if (!c->ctx) {
        free(c->buf);
        free(c);
        td_fail(err, TD_ERR_IO, "cannot create an OSMesa GL context (RGBA, 24-bit depth)");
        return NULL;
    }
    if (bind(c, width, height, err) != TD_OK) {
        osm.DestroyContext(c->ctx);
        free(c->buf);
        free(c);
        return NULL;
    }
    return c;
}

td_glctx *td_glctx_create(int width, int height, td_error *err)
{
    if (check_size(width, height, err) != TD_OK)
        return NULL;
    return make(width, height, width, height, err);
}

/* ---- kept contexts ----
 * OSMesa keeps a framebuffer (with its depth buffer) for every buffer size
 * it has been bound at and never frees it, so kept contexts grow their
 * buffers in steps of BUCKET pixels: a few sizes, however many renders. */
enum { KEEP = 2, BUCKET = 256 };

static pthread_mutex_t kept_lock = PTHREAD_MUTEX_INITIALIZER;
static td_glctx *kept[KEEP];
static int nkept;

static int bucket(int n)
{
    int b = (n + BUCKET - 1) / BUCKET * BUCKET;
    return b > MAX_SIDE ? MAX_SIDE : b;
}

td_glctx *td_glctx_acquire(int width, int height, td_error *err)
{
    if (check_size(width, height, err) != TD_OK)
        return NULL;
    td_glctx *c = NULL;
    pthread_mutex_lock(&kept_lock);
    /* a kept one that fits as it is, else any kept one */
    int pick = -1;
    for (int i = 0; i < nkept; i++)
        if (kept[i]->buf_w >= width && kept[i]->buf_h >= height)
            pick = i;
    if (pick < 0 && nkept > 0)
        pick = nkept - 1;
    if (pick >= 0) {
        c = kept[pick];
        kept[pick] = kept[--nkept];
    }
    pthread_mutex_unlock(&kept_lock);
    if (!c)
        return make(bucket(width), bucket(height), width, height, err);
    if (c->buf_w < width || c->buf_h < height) {
        int w = bucket(width > c->buf_w ? width : c->buf_w), h = bucket(height > c->buf_h ? height : c->buf_h);
        unsigned char *nb = malloc((size_t)w * (size_t)h * 4);
        if (!nb) {
            td_glctx_free(c);
            td_fail(err, TD_ERR_NOMEM, "out of memory for an offscreen GL context of %d x %d pixels", w, h);
            return NULL;
        }
        free(c->buf);
        c->buf = nb;
        c->buf_w = w;
        c->buf_h = h;
    }
    if (bind(c, width, height, err) != TD_OK) {
        td_glctx_free(c);
        return NULL;
    }
    return c;
}

void td_glctx_release(td_glctx *c)
{
    if (!c)
        return;
    if (osm.GetCurrentContext() == c->ctx)
        osm.MakeCurrent(NULL, NULL, 0, 0, 0);
    pthread_mutex_lock(&kept_lock);
    bool keep = nkept < KEEP;
    if (keep)
        kept[nkept++] = c;
    pthread_mutex_unlock(&kept_lock);
    if (!keep)
        td_glctx_free(c);
}

void td_glctx_drain(void)
{
    pthread_mutex_lock(&kept_lock);
    td_glctx *all[KEEP];
    int n = nkept;
    for (int i = 0; i < n; i++)
        all[i] = kept[i];
    nkept = 0;
    pthread_mutex_unlock(&kept_lock);
    for (int i = 0; i < n; i++)
        td_glctx_free(all[i]);
}

td_status td_glctx_read(td_glctx *c, unsigned char *rgba, td_error *err)
{
    if (!c || !rgba)
        return td_fail(err, TD_ERR_INVALID, "td_glctx_read: no context or no pixel buffer");
    if (osm.GetCurrentContext() != c->ctx)
        return td_fail(err, TD_ERR_INVALID, "td_glctx_read: the context is not current on this thread");
    /* llvmpipe rasterises on worker threads: the buffer is complete only after glFinish */
    glFinish();
    GLenum e = glGetError();
    if (e != GL_NO_ERROR)
        return td_fail(err, TD_ERR_IO, "OpenGL reported error 0x%04x while rendering", (unsigned)e);
    size_t row = (size_t)c->width * 4, stride = (size_t)c->buf_w * 4;
    for (int y = 0; y < c->height; y++)
        memcpy(rgba + (size_t)y * row, c->buf + (size_t)(c->height - 1 - y) * stride, row);
    return TD_OK;
}

void td_glctx_free(td_glctx *c)
{
    if (!c)
        return;
    if (osm.GetCurrentContext() == c->ctx)
        osm.MakeCurrent(NULL, NULL, 0, 0, 0);
    osm.DestroyContext(c->ctx);
    free(c->buf);
    free(c);
}

const char *td_glctx_backend(void)
{
    return "osmesa";
}
