// An offscreen OpenGL context, behind one small interface so that the scene code never sees
// the window-system layer. The backend here is OSMesa (gl_osmesa.c); an EGL surfaceless
// backend would implement the same four functions. The context has no useful default
// framebuffer: callers render into their own framebuffer objects.
#pragma once

#include <stddef.h>

typedef struct GlContext GlContext;

// a GL entry point as the backend returns it; cast to the right PFNGL...PROC before calling
typedef void (*GlProc)(void);

// create a core-profile context of at least version major.minor and make it current on the
// calling thread. Returns NULL with a one-line reason in err when no context can be made.
// The context belongs to the calling thread until glctx_destroy.
GlContext *glctx_create(int major, int minor, char *err, size_t errsz);

// make ctx current on the calling thread again. Returns 0, or -1 with a reason in err.
int glctx_make_current(GlContext *ctx, char *err, size_t errsz);

// the address of the GL function name, or NULL when the implementation lacks it
GlProc glctx_proc(GlContext *ctx, const char *name);

// which backend made the context, for messages ("OSMesa")
const char *glctx_backend(const GlContext *ctx);

// release the context (NULL is allowed); call on the thread that owns it.
void glctx_destroy(GlContext *ctx);
