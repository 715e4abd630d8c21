#include "batch.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

// quads reach this far past a shape's edge so the coverage ramp is never clipped [px]
#define AA_PAD 1.5f

void batch_init(Batch *b) {
    memset(b, 0, sizeof *b);
}

void batch_clear(Batch *b) {
    b->n = 0;
    b->nruns = 0;
    b->ntext = 0;
    b->oom = false;
}

void batch_fini(Batch *b) {
    free(b->v);
    free(b->runs);
    free(b->text);
    memset(b, 0, sizeof *b);
}

Rgba rgba(float r, float g, float b, float a) {
    return (Rgba){r, g, b, a};
}

Rgba rgba_mix(Rgba a, Rgba b, float t) {
    return (Rgba){a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t,
                  a.a + (b.a - a.a) * t};
}

Rgba rgba_alpha(Rgba c, float a) {
    c.a *= a;
    return c;
}

static uint8_t to_byte(float v) {
    v = v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v);
    return (uint8_t)lrintf(v * 255.0f);
}

// room for k more in a vertex array of *cap
static Vertex *reserve(Batch *b, Vertex **arr, size_t *n, size_t *cap, size_t k) {
    if (b->oom) {
        return NULL;
    }
    if (*n + k > *cap) {
        size_t c = *cap ? *cap : 4096;
        while (c < *n + k) {
            c *= 2;
        }
        Vertex *v = realloc(*arr, c * sizeof *v);
        if (v == NULL) {
            b->oom = true;
            return NULL;
        }
        *arr = v;
        *cap = c;
    }
    Vertex *out = *arr + *n;
    *n += k;
    return out;
}

// k more vertices drawn with prog, extending the last run or starting one
static Vertex *grow(Batch *b, size_t k, ProgramKind prog) {
    if (b->oom) {
        return NULL;
    }
    if (b->nruns == 0 || b->runs[b->nruns - 1].prog != prog) {
        if (b->nruns == b->runs_cap) {
            size_t c = b->runs_cap ? 2 * b->runs_cap : 64;
            Run *r = realloc(b->runs, c * sizeof *r);
            if (r == NULL) {
                b->oom = true;
                return NULL;
            }
            b->runs = r;
            b->runs_cap = c;
        }
        b->runs[b->nruns++] = (Run){.prog = prog, .first = b->n, .count = 0};
    }
    Vertex *v = reserve(b, &b->v, &b->n, &b->cap, k);
    if (v) {
        b->runs[b->nruns - 1].count += k;
    }
    return v;
}

void batch_layer(Batch *b) {
    if (b->ntext == 0) {
        return;
    }
    Vertex *v = grow(b, b->ntext, PROG_TEXT);
    if (v) {
        memcpy(v, b->text, b->ntext * sizeof *v);
    }
    b->ntext = 0;
}

static Vertex vtx(float x, float y, float u, float v, const float p[4], Rgba c) {
    Vertex o = {.x = x, .y = y, .u = u, .v = v};
    memcpy(o.p, p, sizeof o.p);
    o.rgba[0] = to_byte(c.r);
    o.rgba[1] = to_byte(c.g);
    o.rgba[2] = to_byte(c.b);
    o.rgba[3] = to_byte(c.a);
    return o;
}

// a quad as two triangles from four corners (counter-clockwise or not: no culling); text
// waits for the end of the layer
static void quad(Batch *b, const Vertex q[4]) {
    ShapeKind kind = (ShapeKind)q[0].p[3];
    Vertex *v = kind == SHAPE_TEXT   ? reserve(b, &b->text, &b->ntext, &b->text_cap, 6)
                : kind == SHAPE_FLAT ? grow(b, 6, PROG_FLAT)
                                     : grow(b, 6, PROG_SHAPE);
    if (v == NULL) {
        return;
    }
    v[0] = q[0];
    v[1] = q[1];
    v[2] = q[2];
    v[3] = q[0];
    v[4] = q[2];
    v[5] = q[3];
}

// a quad centred at (cx, cy) with axes (ax, ay) and (-ay, ax), reaching eu along the first
// and ev along the second; local coordinates are the offsets along those axes
static void oriented(Batch *b, float cx, float cy, float ax, float ay, float eu, float ev,
                     const float p[4], Rgba c) {
    float bx = -ay, by = ax;
    Vertex q[4];
    const float su[4] = {-1, 1, 1, -1}, sv[4] = {-1, -1, 1, 1};
    for (int k = 0; k < 4; k++) {
        float u = su[k] * eu, v = sv[k] * ev;
        q[k] = vtx(cx + ax * u + bx * v, cy + ay * u + by * v, u, v, p, c);
    }
    quad(b, q);
}

void batch_rect(Batch *b, float x0, float y0, float x1, float y1, Rgba top, Rgba bottom) {
    const float p[4] = {0, 0, 0, SHAPE_FLAT};
    Vertex q[4] = {vtx(x0, y0, 0, 0, p, top), vtx(x1, y0, 0, 0, p, top),
                   vtx(x1, y1, 0, 0, p, bottom), vtx(x0, y1, 0, 0, p, bottom)};
    quad(b, q);
}

void batch_capsule(Batch *b, float ax, float ay, float bx, float by, float r, Rgba c) {
    float dx = bx - ax, dy = by - ay;
    float len = sqrtf(dx * dx + dy * dy);
    float ux = 1.0f, uy = 0.0f;
    if (len > 1e-6f) {
        ux = dx / len;
        uy = dy / len;
    }
    float h = 0.5f * len;
    const float p[4] = {h, r, 0, SHAPE_CAPSULE};
    oriented(b, 0.5f * (ax + bx), 0.5f * (ay + by), ux, uy, h + r + AA_PAD, r + AA_PAD, p, c);
}

void batch_circle(Batch *b, float cx, float cy, float r, Rgba c) {
    batch_capsule(b, cx, cy, cx, cy, r, c);
}

void batch_box(Batch *b, float cx, float cy, float hx, float hy, float ax, float ay, float rad,
               Rgba c) {
    float m = fminf(hx, hy);
    rad = rad > m ? m : rad;
    const float p[4] = {hx, hy, rad, SHAPE_BOX};
    oriented(b, cx, cy, ax, ay, hx + AA_PAD, hy + AA_PAD, p, c);
}

void batch_panel(Batch *b, float x0, float y0, float x1, float y1, float rad, Rgba c) {
    x0 = roundf(x0);
    y0 = roundf(y0);
    x1 = roundf(x1);
    y1 = roundf(y1);
    float r = roundf(fminf(rad, 0.5f * fminf(x1 - x0, y1 - y0)));
    if (r < 1.0f) {
        batch_rect(b, x0, y0, x1, y1, c, c);
        return;
    }
    // the cross of flat fills: middle band, then the top and bottom bands between corners
    batch_rect(b, x0, y0 + r, x1, y1 - r, c, c);
    batch_rect(b, x0 + r, y0, x1 - r, y0 + r, c, c);
    batch_rect(b, x0 + r, y1 - r, x1 - r, y1, c, c);
    // the corners: the whole box's distance, evaluated only in r x r squares
    float cx = 0.5f * (x0 + x1), cy = 0.5f * (y0 + y1);
    const float p[4] = {0.5f * (x1 - x0), 0.5f * (y1 - y0), r, SHAPE_BOX};
    const float qx[4][2] = {{x0, x0 + r}, {x1 - r, x1}, {x1 - r, x1}, {x0, x0 + r}};
    const float qy[4][2] = {{y0, y0 + r}, {y0, y0 + r}, {y1 - r, y1}, {y1 - r, y1}};
    for (int k = 0; k < 4; k++) {
        float ax = qx[k][0], bx = qx[k][1], ay = qy[k][0], by = qy[k][1];
        Vertex q[4] = {vtx(ax, ay, ax - cx, ay - cy, p, c), vtx(bx, ay, bx - cx, ay - cy, p, c),
                       vtx(bx, by, bx - cx, by - cy, p, c), vtx(ax, by, ax - cx, by - cy, p, c)};
        quad(b, q);
    }
}

void batch_ring(Batch *b, float cx, float cy, float r, float hw, Rgba c) {
    const float p[4] = {r, hw, 0, SHAPE_RING};
    float e = r + hw + AA_PAD;
    oriented(b, cx, cy, 1, 0, e, e, p, c);
}

void batch_triangle(Batch *b, float tx, float ty, float dx, float dy, float h, float hb, Rgba c) {
    // local frame: u across (-dy, dx), v from the tip back toward the base (against d)
    const float p[4] = {hb, h, 0, SHAPE_TRIANGLE};
    float cx = -dy, cy = dx;
    float eu = hb + AA_PAD;
    const float us[4] = {-eu, eu, eu, -eu};
    const float vs[4] = {-AA_PAD, -AA_PAD, h + AA_PAD, h + AA_PAD};
    Vertex q[4];
    for (int k = 0; k < 4; k++) {
        q[k] = vtx(tx + cx * us[k] - dx * vs[k], ty + cy * us[k] - dy * vs[k], us[k], vs[k], p, c);
    }
    quad(b, q);
}

void batch_polyline(Batch *b, const float *xy, const Rgba *c, int n, float hw) {
    if (n < 2) {
        return;
    }
    const float p[4] = {hw, 0, 0, SHAPE_STRIP};
    float e = hw + AA_PAD;
    // offset direction at each point: the mitre of the neighbouring segments' normals
    float prev_lx = 0, prev_ly = 0, prev_rx = 0, prev_ry = 0;
    for (int i = 0; i < n; i++) {
        float nx, ny, scale = 1.0f;
        int a = i > 0 ? i - 1 : i, z = i < n - 1 ? i + 1 : i;
        float d0x = xy[2 * i] - xy[2 * a], d0y = xy[2 * i + 1] - xy[2 * a + 1];
        float d1x = xy[2 * z] - xy[2 * i], d1y = xy[2 * z + 1] - xy[2 * i + 1];
        float l0 = sqrtf(d0x * d0x + d0y * d0y), l1 = sqrtf(d1x * d1x + d1y * d1y);
        if (l0 > 1e-6f) {
            d0x /= l0;
            d0y /= l0;
        }
        if (l1 > 1e-6f) {
            d1x /= l1;
            d1y /= l1;
        }
        if (l0 <= 1e-6f) {
            d0x = d1x;
            d0y = d1y;
        }
        if (l1 <= 1e-6f) {
            d1x = d0x;
            d1y = d0y;
        }
        float tx = d0x + d1x, ty = d0y + d1y;
        float tl = sqrtf(tx * tx + ty * ty);
        if (tl < 1e-6f) {
            tx = d1x;
            ty = d1y;
            tl = 1.0f;
        }
        tx /= tl;
        ty /= tl;
        nx = -ty;
        ny = tx;
        // the mitre stretches the offset by 1/cos(half the turn), capped for sharp turns
        float cosh = nx * -d1y + ny * d1x;
        if (cosh > 0.25f) {
            scale = 1.0f / cosh;
        } else {
            scale = 4.0f;
        }
        float ox = nx * e * scale, oy = ny * e * scale;
        float lx = xy[2 * i] + ox, ly = xy[2 * i + 1] + oy;
        float rx = xy[2 * i] - ox, ry = xy[2 * i + 1] - oy;
        if (i > 0) {
            Vertex q[4] = {vtx(prev_lx, prev_ly, 0, e, p, c[i - 1]), vtx(lx, ly, 0, e, p, c[i]),
                           vtx(rx, ry, 0, -e, p, c[i]), vtx(prev_rx, prev_ry, 0, -e, p, c[i - 1])};
            quad(b, q);
        }
        prev_lx = lx;
        prev_ly = ly;
        prev_rx = rx;
        prev_ry = ry;
    }
}

void batch_dashed(Batch *b, float ax, float ay, float bx, float by, float r, float dash, float gap,
                  Rgba c) {
    float dx = bx - ax, dy = by - ay;
    float len = sqrtf(dx * dx + dy * dy);
    if (len < 1e-6f || dash <= 0.0f) {
        return;
    }
    dx /= len;
    dy /= len;
    for (float s = 0.0f; s < len; s += dash + gap) {
        float e = fminf(s + dash, len);
        batch_capsule(b, ax + dx * s, ay + dy * s, ax + dx * e, ay + dy * e, r, c);
    }
}

// the glyph quads of text in one pass: dilation grows the outline by that many pixels
static void text_pass(Batch *b, const Font *font, float x, float y, float px, const char *text,
                      Rgba c, float dilation) {
    float k = px / font->size;
    const float p[4] = {2.0f * font->spread * k, dilation, 0, SHAPE_TEXT};
    float iw = 1.0f / (float)font->atlas_w, ih = 1.0f / (float)font->atlas_h;
    const char *s = text;
    while (*s) {
        const Glyph *g = font_glyph(font, font_next_cp(&s));
        if (g == NULL) {
            continue;
        }
        if (g->w > 0 && g->h > 0) {
            float x0 = x + (float)g->left * k, y0 = y - (float)g->top * k;
            float x1 = x0 + (float)g->w * k, y1 = y0 + (float)g->h * k;
            float u0 = (float)g->x * iw, v0 = (float)g->y * ih;
            float u1 = (float)(g->x + g->w) * iw, v1 = (float)(g->y + g->h) * ih;
            Vertex q[4] = {vtx(x0, y0, u0, v0, p, c), vtx(x1, y0, u1, v0, p, c),
                           vtx(x1, y1, u1, v1, p, c), vtx(x0, y1, u0, v1, p, c)};
            quad(b, q);
        }
        x += g->advance * k;
    }
}

float batch_text(Batch *b, const Font *font, float x, float y, float px, const char *text,
                 TextAlign align, Rgba c, float halo, Rgba hc) {
    float w = font_text_width(font, text, px);
    if (align == ALIGN_CENTER) {
        x -= 0.5f * w;
    } else if (align == ALIGN_RIGHT) {
        x -= w;
    }
    if (halo > 0.0f && hc.a > 0.0f) {
        text_pass(b, font, x, y, px, text, hc, halo);
    }
    text_pass(b, font, x, y, px, text, c, 0.0f);
    return w;
}
