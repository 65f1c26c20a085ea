/* The OpenGL entry points the 3-D surfaces use, resolved from libOSMesa when
 * the first GL context is made (td_glctx_create) instead of at link time.
 * Linking libOSMesa loads LLVM (llvmpipe) into every start of every
 * command: about 70 ms of dynamic loading before `tribodyn run` does
 * anything, for a library only the 3-D views need.
 *
 * Include it instead of calling GL through <GL/gl.h> (render/ and the
 * tests that draw into a context): each glName below becomes a call
 * through the table; a GL function not listed here does not link. */
#ifndef TD_GL_H
#define TD_GL_H

#include <GL/gl.h>

/* return type, name without "gl", parameters */
#define TD_GL_FUNCTIONS(X)                                                                 \
    X(void, Begin, (GLenum mode))                                                          \
    X(void, Clear, (GLbitfield mask))                                                      \
    X(void, ClearColor, (GLclampf r, GLclampf g, GLclampf b, GLclampf a))                  \
    X(void, ClearDepth, (GLclampd depth))                                                  \
    X(void, Color3f, (GLfloat r, GLfloat g, GLfloat b))                                    \
    X(void, ColorMaterial, (GLenum face, GLenum mode))                                     \
    X(void, ColorPointer, (GLint size, GLenum type, GLsizei stride, const GLvoid *ptr))    \
    X(void, DepthFunc, (GLenum func))                                                      \
    X(void, Disable, (GLenum cap))                                                         \
    X(void, DisableClientState, (GLenum cap))                                              \
    X(void, DrawElements, (GLenum mode, GLsizei count, GLenum type, const GLvoid *indices)) \
    X(void, Enable, (GLenum cap))                                                          \
    X(void, End, (void))                                                                   \
    X(void, EnableClientState, (GLenum cap))                                               \
    X(void, Finish, (void))                                                                \
    X(GLenum, GetError, (void))                                                            \
    X(void, LightModelfv, (GLenum pname, const GLfloat *params))                           \
    X(void, LightModeli, (GLenum pname, GLint param))                                      \
    X(void, Lightfv, (GLenum light, GLenum pname, const GLfloat *params))                  \
    X(void, LineWidth, (GLfloat width))                                                    \
    X(void, LoadIdentity, (void))                                                          \
    X(void, LoadMatrixd, (const GLdouble *m))                                              \
    X(void, Materialf, (GLenum face, GLenum pname, GLfloat param))                         \
    X(void, Materialfv, (GLenum face, GLenum pname, const GLfloat *params))                \
    X(void, MatrixMode, (GLenum mode))                                                     \
    X(void, NormalPointer, (GLenum type, GLsizei stride, const GLvoid *ptr))               \
    X(void, PolygonOffset, (GLfloat factor, GLfloat units))                                \
    X(void, Scissor, (GLint x, GLint y, GLsizei width, GLsizei height))                    \
    X(void, ShadeModel, (GLenum mode))                                                     \
    X(void, Vertex2f, (GLfloat x, GLfloat y))                                              \
    X(void, VertexPointer, (GLint size, GLenum type, GLsizei stride, const GLvoid *ptr))   \
    X(void, Viewport, (GLint x, GLint y, GLsizei width, GLsizei height))

typedef struct {
/* a declarator, not an expression: the arguments cannot be parenthesised */
#define TD_GL_MEMBER(ret, name, params) ret(GLAPIENTRY *name) params; /* NOLINT(bugprone-macro-parentheses) */
    TD_GL_FUNCTIONS(TD_GL_MEMBER)
#undef TD_GL_MEMBER
} td_gl_api;

/* Filled by td_glctx_create before it returns a context. */
extern td_gl_api td_gl;

#define glBegin td_gl.Begin
#define glClear td_gl.Clear
#define glClearColor td_gl.ClearColor
#define glClearDepth td_gl.ClearDepth
#define glColor3f td_gl.Color3f
#define glColorMaterial td_gl.ColorMaterial
#define glColorPointer td_gl.ColorPointer
#define glDepthFunc td_gl.DepthFunc
#define glDisable td_gl.Disable
#define glDisableClientState td_gl.DisableClientState
#define glDrawElements td_gl.DrawElements
#define glEnable td_gl.Enable
#define glEnd td_gl.End
#define glEnableClientState td_gl.EnableClientState
#define glFinish td_gl.Finish
#define glGetError td_gl.GetError
#define glLightModelfv td_gl.LightModelfv
#define glLightModeli td_gl.LightModeli
#define glLightfv td_gl.Lightfv
#define glLineWidth td_gl.LineWidth
#define glLoadIdentity td_gl.LoadIdentity
#define glLoadMatrixd td_gl.LoadMatrixd
#define glMaterialf td_gl.Materialf
#define glMaterialfv td_gl.Materialfv
#define glMatrixMode td_gl.MatrixMode
#define glNormalPointer td_gl.NormalPointer
#define glPolygonOffset td_gl.PolygonOffset
#define glScissor td_gl.Scissor
#define glShadeModel td_gl.ShadeModel
#define glVertex2f td_gl.Vertex2f
#define glVertexPointer td_gl.VertexPointer
#define glViewport td_gl.Viewport

#endif
