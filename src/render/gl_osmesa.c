// The OSMesa backend of gl_context.h: a core-profile context from OSMesaCreateContextAttribs
// (Mesa's llvmpipe on the CPU), current on a tiny buffer of its own.
#include "gl_context.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <GL/osmesa.h>

// OSMesa needs some colour buffer to make a context current; we draw into FBOs instead
#define DUMMY_SIZE 16

struct GlContext {
    OSMesaContext osm;
    unsigned char buf[DUMMY_SIZE * DUMMY_SIZE * 4];
};

GlContext *glctx_create(int major, int minor, char *err, size_t errsz) {
    // Mesa 22.3's OSMesa crashes (instead of failing) when GALLIUM_DRIVER names a driver it
    // cannot start (zink without Vulkan, a misspelling): only the CPU drivers are let through
    const char *drv = getenv("GALLIUM_DRIVER");
    if (drv && drv[0] && strcmp(drv, "llvmpipe") != 0 && strcmp(drv, "softpipe") != 0) {
        snprintf(err, errsz,
                 "no OpenGL context: GALLIUM_DRIVER=%s, but OSMesa renders with llvmpipe or "
                 "softpipe only (unset GALLIUM_DRIVER)",
                 drv);
        return NULL;
    }
    GlContext *ctx = calloc(1, sizeof *ctx);
    if (ctx == NULL) {
        snprintf(err, errsz, "out of memory");
        return NULL;
    }
    const int attribs[] = {
        OSMESA_FORMAT,
        OSMESA_RGBA,
        OSMESA_DEPTH_BITS,
        0,
        OSMESA_STENCIL_BITS,
        0,
        OSMESA_ACCUM_BITS,
        0,
        OSMESA_PROFILE,
        OSMESA_CORE_PROFILE,
        OSMESA_CONTEXT_MAJOR_VERSION,
        major,
        OSMESA_CONTEXT_MINOR_VERSION,
        minor,
        0,
    };
    ctx->osm = OSMesaCreateContextAttribs(attribs, NULL);
    if (ctx->osm == NULL) {
        snprintf(err, errsz,
                 "no OpenGL context: OSMesaCreateContextAttribs cannot make a %d.%d core "
                 "profile context",
                 major, minor);
        free(ctx);
        return NULL;
    }
    if (glctx_make_current(ctx, err, errsz) != 0) {
        glctx_destroy(ctx);
        return NULL;
    }
    return ctx;
}

int glctx_make_current(GlContext *ctx, char *err, size_t errsz) {
    if (!OSMesaMakeCurrent(ctx->osm, ctx->buf, GL_UNSIGNED_BYTE, DUMMY_SIZE, DUMMY_SIZE)) {
        snprintf(err, errsz, "no OpenGL context: OSMesaMakeCurrent failed");
        return -1;
    }
    return 0;
}

GlProc glctx_proc(GlContext *ctx, const char *name) {
    (void)ctx;
    return (GlProc)OSMesaGetProcAddress(name);
}

const char *glctx_backend(const GlContext *ctx) {
    (void)ctx;
    return "OSMesa";
}

void glctx_destroy(GlContext *ctx) {
    if (ctx == NULL) {
        return;
    }
    if (ctx->osm) {
        if (OSMesaGetCurrentContext() == ctx->osm) {
            OSMesaMakeCurrent(NULL, NULL, GL_UNSIGNED_BYTE, 0, 0);
        }
        OSMesaDestroyContext(ctx->osm);
    }
    free(ctx);
}
