#include "gl_api.h"

#include <stdio.h>
#include <string.h>

int gl_api_load(GlApi *gl, GlContext *ctx, char *err, size_t errsz) {
    memset(gl, 0, sizeof *gl);
    // each entry point by name; the cast goes through GlProc, the backend's generic type
#define GL_API_LOAD(type, member, name)                                                            \
    gl->member = (type)glctx_proc(ctx, #name);                                                     \
    if (gl->member == NULL) {                                                                      \
        snprintf(err, errsz, "the %s OpenGL has no %s", glctx_backend(ctx), #name);                \
        return -1;                                                                                 \
    }
    GL_API_FUNCS(GL_API_LOAD)
#undef GL_API_LOAD
    return 0;
}
