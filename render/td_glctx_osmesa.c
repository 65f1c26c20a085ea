/* The offscreen GL context on OSMesa (Mesa's software rasteriser, llvmpipe
 * in Debian 12): needs no display, no GPU and no window system, so figures
 * render the same in CI as on a desktop. libOSMesa is opened at the first
 * context (see td_gl.h for why not at link time). */
#include "td_glctx.h"

#include <GL/gl.h>
#include <GL/osmesa.h>
#include <dlfcn.h>
#include <pthread.h>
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
    int width, height;
};

/* Mesa's software rasteriser refuses buffers wider or taller than this */
enum { MAX_SIDE = 16384 };

td_glctx *td_glctx_create(int width, int height, td_error *err)
{
    if (width < 1 || height < 1 || width > MAX_SIDE || height > MAX_SIDE) {
        td_fail(err, TD_ERR_INVALID, "offscreen GL context of %d x %d pixels: each side must be 1 to %d", width,
                height, MAX_SIDE);
        return NULL;
    }
    pthread_once(&load_once, load_osmesa);
    if (load_error[0]) {
        td_fail(err, TD_ERR_IO, "%s", load_error);
        return NULL;
    }
    td_glctx *c = calloc(1, sizeof *c);
    if (c)
        c->buf = malloc((size_t)width * (size_t)height * 4);
    if (!c || !c->buf) {
        free(c);
        td_fail(err, TD_ERR_NOMEM, "out of memory for an offscreen GL context of %d x %d pixels", width, height);
        return NULL;
    }
    c->width = width;
    c->height = height;
    c->ctx = osm.CreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
    if (!c->ctx) {
        free(c->buf);
        free(c);
        td_fail(err, TD_ERR_IO, "cannot create an OSMesa GL context (RGBA, 24-bit depth)");
        return NULL;
    }
    if (!osm.MakeCurrent(c->ctx, c->buf, GL_UNSIGNED_BYTE, width, height)) {
        osm.DestroyContext(c->ctx);
        free(c->buf);
        free(c);
        td_fail(err, TD_ERR_IO, "cannot make the OSMesa GL context of %d x %d pixels current", width, height);
        return NULL;
    }
    /* the buffer's row 0 is the bottom of the viewport (GL convention); td_glctx_read flips */
    osm.PixelStore(OSMESA_Y_UP, 1);
    glViewport(0, 0, width, height);
    return c;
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
    size_t row = (size_t)c->width * 4;
    for (int y = 0; y < c->height; y++)
        memcpy(rgba + (size_t)y * row, c->buf + (size_t)(c->height - 1 - y) * row, row);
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
