// A frame's geometry: a list of shapes, each a quad whose fragment shader works out the
// shape's edge analytically (shaders/scene.frag.glsl). Pixel coordinates, origin at the top
// left, y down. CPU only, no GL: the scene builds a Batch, gfx.c uploads and draws it.
//
// The vertices come in runs, each drawn with one of three shader programs (flat fills,
// distance-field shapes, text): llvmpipe runs every branch of a shader for every pixel,
// so one shader for everything would pay for the atlas lookup on every sky pixel. Text
// drawn inside a layer is held back and drawn above that layer's shapes when the layer
// ends (batch_layer), which keeps the number of program switches small.
#pragma once

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "font.h"

// the kinds the fragment shader knows (keep in step with scene.frag.glsl)
typedef enum {
    SHAPE_FLAT,
    SHAPE_CAPSULE,
    SHAPE_BOX,
    SHAPE_RING,
    SHAPE_TRIANGLE,
    SHAPE_STRIP,
    SHAPE_TEXT,
} ShapeKind;

// one vertex as the vertex shader reads it (36 bytes, no padding)
typedef struct {
    float x, y;      // position [px]
    float u, v;      // shape-local coordinates [px] or atlas uv
    float p[4];      // shape parameters [px]; p[3] = ShapeKind
    uint8_t rgba[4]; // straight-alpha colour
} Vertex;

_Static_assert(sizeof(Vertex) == 36, "Vertex must stay packed: gfx.c compares them bytewise");

typedef struct {
    float r, g, b, a; // 0..1, straight alpha
} Rgba;

// the shader programs, in shaders/scene.frag.glsl as PROGRAM_FLAT, _SHAPE, _TEXT
typedef enum { PROG_FLAT, PROG_SHAPE, PROG_TEXT, PROG_COUNT } ProgramKind;

// consecutive vertices drawn with one program
typedef struct {
    ProgramKind prog;
    size_t first, count; // in vertices
} Run;

typedef struct {
    Vertex *v;
    size_t n, cap;
    Run *runs;
    size_t nruns, runs_cap;
    Vertex *text; // text of the current layer, not yet in v
    size_t ntext, text_cap;
    bool oom; // an allocation failed: the batch is incomplete
} Batch;

typedef enum { ALIGN_LEFT, ALIGN_CENTER, ALIGN_RIGHT } TextAlign;

void batch_init(Batch *b);
void batch_clear(Batch *b);
void batch_fini(Batch *b);

// end a layer: its text goes above its shapes. Call before drawing what must cover it.
void batch_layer(Batch *b);

// colour helpers
Rgba rgba(float r, float g, float b, float a);
Rgba rgba_mix(Rgba a, Rgba b, float t);
Rgba rgba_alpha(Rgba c, float a); // c with its alpha multiplied by a

// axis-aligned rectangle with a vertical gradient, no edge smoothing
void batch_rect(Batch *b, float x0, float y0, float x1, float y1, Rgba top, Rgba bottom);

// segment from a to b with round caps of radius r [px]
void batch_capsule(Batch *b, float ax, float ay, float bx, float by, float r, Rgba c);

// filled circle
void batch_circle(Batch *b, float cx, float cy, float r, Rgba c);

// rounded box centred at (cx, cy), half extents hx along the unit axis (ax, ay) and hy
// across it, corner radius rad [px]
void batch_box(Batch *b, float cx, float cy, float hx, float hy, float ax, float ay, float rad,
               Rgba c);

// axis-aligned rounded rectangle snapped to whole pixels, corner radius rad [px]: flat
// fills inside, the distance-field program only in the corners (cheap for big panels)
void batch_panel(Batch *b, float x0, float y0, float x1, float y1, float rad, Rgba c);

// circle outline of radius r and half thickness hw [px]
void batch_ring(Batch *b, float cx, float cy, float r, float hw, Rgba c);

// isosceles triangle with its tip at (tx, ty), pointing along the unit vector (dx, dy),
// height h and half base hb [px]
void batch_triangle(Batch *b, float tx, float ty, float dx, float dy, float h, float hb, Rgba c);

// ribbon of half width hw [px] through n points xy[2n] with a colour per point (mitred joins)
void batch_polyline(Batch *b, const float *xy, const Rgba *c, int n, float hw);

// dashed segment: dashes of length dash with gaps of gap [px]
void batch_dashed(Batch *b, float ax, float ay, float bx, float by, float r, float dash, float gap,
                  Rgba c);

// text with its baseline at y; x is the left end, centre or right end as align says.
// A halo of width halo [px] in colour hc is drawn under it when halo > 0. Returns the width.
float batch_text(Batch *b, const Font *font, float x, float y, float px, const char *text,
                 TextAlign align, Rgba c, float halo, Rgba hc);
