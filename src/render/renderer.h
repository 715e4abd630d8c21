// The renderer as the rest of the program sees it: a scene description in, RGBA frames out.
// Hides the GL context, shaders, font and geometry; no GL type appears here.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "scene.h"

typedef struct Renderer Renderer;

// make a renderer for frames of desc with msaa samples (0: analytic edges only), reading
// shaders and the font from data_dir. The GL context is created on, and belongs to, the
// calling thread. Returns NULL with the reason in err (may span lines: a shader's info log).
Renderer *renderer_create(const SceneDesc *desc, int msaa, const char *data_dir, char *err,
                          size_t errsz);

// draw frame f into rgba (width * height * 4 bytes, rows top first, alpha 255). Returns 0,
// or -1 with the reason (a frame with a non-finite value is refused, nothing drawn).
int renderer_draw(Renderer *r, const SceneFrame *f, uint8_t *rgba, char *err, size_t errsz);

// the GL renderer's name, for the summary
const char *renderer_name(const Renderer *r);

// release everything, on the thread that created r (NULL is allowed)
void renderer_destroy(Renderer *r);
