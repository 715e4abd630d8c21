// The GL side of the renderer: a context (gl_context.h), the scene shaders from the data
// folder, the font atlas as a texture, an offscreen framebuffer (multisampled when asked)
// and the readback of each frame as 8-bit RGB rows, top first.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "batch.h"
#include "font.h"

typedef struct Gfx Gfx;

typedef struct {
    int width, height;    // frame size [px]
    int msaa;             // samples per pixel, 0 = analytic edges only
    const char *data_dir; // folder holding shaders/ (see datadir.h)
} GfxDesc;

// create the context on the calling thread (which then owns it), compile and link
// shaders/scene.vert.glsl and shaders/scene.frag.glsl, upload the font atlas.
// Returns NULL with the reason in err: no context, a shader that does not compile (the
// file name and the GL info log, several lines), too many samples, a framebuffer error.
Gfx *gfx_create(const GfxDesc *desc, const Font *font, char *err, size_t errsz);

// draw sky, then bg over it, then fg, and read the frame back into rgba (width * height * 4
// bytes, rows top first, alpha 255). sky and bg are kept between frames and redrawn only
// when their shapes change. Returns 0, or -1 with a GL error in err.
int gfx_draw(Gfx *g, const Batch *sky, const Batch *bg, const Batch *fg, uint8_t *rgba, char *err,
             size_t errsz);

// the GL renderer's name, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
const char *gfx_renderer_name(const Gfx *g);

// release everything; on the thread that created g (NULL is allowed)
void gfx_destroy(Gfx *g);
