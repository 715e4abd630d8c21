#include "renderer.h"

#include <stdio.h>
#include <stdlib.h>

#include "batch.h"
#include "font.h"
#include "gfx.h"

struct Renderer {
    SceneDesc desc;
    Font font;
    Batch sky, bg, fg;
    Gfx *gfx;
};

Renderer *renderer_create(const SceneDesc *desc, int msaa, const char *data_dir, char *err,
                          size_t errsz) {
    Renderer *r = calloc(1, sizeof *r);
    if (r == NULL) {
        snprintf(err, errsz, "out of memory");
        return NULL;
    }
    r->desc = *desc;
    batch_init(&r->sky);
    batch_init(&r->bg);
    batch_init(&r->fg);
    if (font_load(&r->font, data_dir, err, errsz) != 0) {
        free(r);
        return NULL;
    }
    GfxDesc gd = {.width = desc->width, .height = desc->height, .msaa = msaa, .data_dir = data_dir};
    r->gfx = gfx_create(&gd, &r->font, err, errsz);
    if (r->gfx == NULL) {
        font_fini(&r->font);
        free(r);
        return NULL;
    }
    return r;
}

int renderer_draw(Renderer *r, const SceneFrame *f, uint8_t *rgba, char *err, size_t errsz) {
    if (scene_build(&r->desc, &r->font, f, &r->sky, &r->bg, &r->fg, err, errsz) != 0) {
        return -1;
    }
    return gfx_draw(r->gfx, &r->sky, &r->bg, &r->fg, rgba, err, errsz);
}

const char *renderer_name(const Renderer *r) {
    return gfx_renderer_name(r->gfx);
}

void renderer_destroy(Renderer *r) {
    if (r == NULL) {
        return;
    }
    gfx_destroy(r->gfx);
    batch_fini(&r->sky);
    batch_fini(&r->bg);
    batch_fini(&r->fg);
    font_fini(&r->font);
    free(r);
}
