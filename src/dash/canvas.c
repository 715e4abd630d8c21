#include "canvas.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int canvas_init(Canvas *c, int cols, int rows, bool braille) {
    *c = (Canvas){0};
    return canvas_resize(c, cols, rows, braille);
}

void canvas_fini(Canvas *c) {
    free(c->dots);
    *c = (Canvas){0};
}

int canvas_resize(Canvas *c, int cols, int rows, bool braille) {
    cols = cols < 1 ? 1 : cols;
    rows = rows < 1 ? 1 : rows;
    int dw = braille ? 2 : 1, dh = braille ? 4 : 3;
    size_t need = (size_t)cols * (size_t)dw * (size_t)rows * (size_t)dh;
    size_t have = (size_t)c->cols * (size_t)c->dw * (size_t)c->rows * (size_t)c->dh;
    if (c->dots == NULL || need != have) {
        unsigned char *d = malloc(need);
        if (d == NULL) {
            return -1;
        }
        free(c->dots);
        c->dots = d;
    }
    c->cols = cols;
    c->rows = rows;
    c->dw = dw;
    c->dh = dh;
    c->braille = braille;
    canvas_clear(c);
    return 0;
}

void canvas_clear(Canvas *c) {
    memset(c->dots, 0, (size_t)canvas_width(c) * (size_t)canvas_height(c));
}

int canvas_width(const Canvas *c) {
    return c->cols * c->dw;
}

int canvas_height(const Canvas *c) {
    return c->rows * c->dh;
}

double canvas_aspect(const Canvas *c) {
    // a cell is about twice as tall as it is wide
    return 2.0 * (double)c->dw / (double)c->dh;
}

void canvas_dot(Canvas *c, int x, int y, int layer) {
    int w = canvas_width(c);
    if (x < 0 || y < 0 || x >= w || y >= canvas_height(c) || layer <= 0) {
        return;
    }
    unsigned char *d = &c->dots[(size_t)y * (size_t)w + (size_t)x];
    if (layer > *d) {
        *d = (unsigned char)(layer < CANVAS_LAYERS ? layer : CANVAS_LAYERS - 1);
    }
}

void canvas_line(Canvas *c, int x0, int y0, int x1, int y1, int layer, int dash) {
    // Bresenham
    int dx = abs(x1 - x0), sx = x0 < x1 ? 1 : -1;
    int dy = -abs(y1 - y0), sy = y0 < y1 ? 1 : -1;
    int err = dx + dy;
    for (;;) {
        // dashes follow the position, so a line drawn in many pieces stays evenly dashed
        if (dash <= 0 || ((x0 + y0) / dash) % 2 == 0) {
            canvas_dot(c, x0, y0, layer);
        }
        if (x0 == x1 && y0 == y1) {
            break;
        }
        int e2 = 2 * err;
        if (e2 >= dy) {
            err += dy;
            x0 += sx;
        }
        if (e2 <= dx) {
            err += dx;
            y0 += sy;
        }
    }
}

// clip one coordinate's range of the segment parameter t (Liang-Barsky)
static bool clip_edge(double p, double q, double *t0, double *t1) {
    if (p == 0.0) {
        return q >= 0.0;
    }
    double r = q / p;
    if (p < 0.0) {
        if (r > *t1) {
            return false;
        }
        if (r > *t0) {
            *t0 = r;
        }
    } else {
        if (r < *t0) {
            return false;
        }
        if (r < *t1) {
            *t1 = r;
        }
    }
    return true;
}

void canvas_line_f(Canvas *c, double x0, double y0, double x1, double y1, int layer, int dash) {
    if (!(isfinite(x0) && isfinite(y0) && isfinite(x1) && isfinite(y1))) {
        return;
    }
    // keep the part inside the canvas (plus a dot of margin), so any value is safe
    double xmax = canvas_width(c), ymax = canvas_height(c);
    double ddx = x1 - x0, ddy = y1 - y0, t0 = 0.0, t1 = 1.0;
    if (!clip_edge(-ddx, x0 + 1.0, &t0, &t1) || !clip_edge(ddx, xmax - x0, &t0, &t1) ||
        !clip_edge(-ddy, y0 + 1.0, &t0, &t1) || !clip_edge(ddy, ymax - y0, &t0, &t1)) {
        return;
    }
    double ax = x0 + t0 * ddx, ay = y0 + t0 * ddy, bx = x0 + t1 * ddx, by = y0 + t1 * ddy;
    canvas_line(c, (int)floor(ax), (int)floor(ay), (int)floor(bx), (int)floor(by), layer, dash);
}

// braille bit of dot (dx, dy) within a cell (Unicode's numbering of the eight dots)
static const unsigned char braille_bit[4][2] = {
    {0x01, 0x08},
    {0x02, 0x10},
    {0x04, 0x20},
    {0x40, 0x80},
};

// an ASCII picture of three stacked dots: top, middle, bottom
static const char ascii_dots[8] = {
    ' ',  // none
    '.',  // bottom
    '-',  // middle
    '|',  // middle + bottom
    '\'', // top
    ':',  // top + bottom
    '|',  // top + middle
    '|',  // all
};

void canvas_blit(const Canvas *c, Grid *g, int x, int y, const CanvasInk *ink) {
    int w = canvas_width(c);
    for (int r = 0; r < c->rows; r++) {
        for (int col = 0; col < c->cols; col++) {
            unsigned bits = 0;
            int top = 0;
            for (int dy = 0; dy < c->dh; dy++) {
                for (int dx = 0; dx < c->dw; dx++) {
                    int px = col * c->dw + dx, py = r * c->dh + dy;
                    int l = c->dots[(size_t)py * (size_t)w + (size_t)px];
                    if (l == 0) {
                        continue;
                    }
                    top = l > top ? l : top;
                    bits |= c->braille ? braille_bit[dy][dx] : (4u >> dy);
                }
            }
            if (top == 0) {
                continue; // leave what is under the canvas
            }
            char glyph[5];
            if (c->braille) {
                unsigned cp = 0x2800 + bits;
                glyph[0] = (char)(0xE0 | (cp >> 12));
                glyph[1] = (char)(0x80 | ((cp >> 6) & 0x3F));
                glyph[2] = (char)(0x80 | (cp & 0x3F));
                glyph[3] = '\0';
            } else {
                char a = ink->ascii[top];
                glyph[0] = a ? a : ascii_dots[bits & 7];
                glyph[1] = '\0';
            }
            grid_text(g, x + col, y + r, glyph, ink->style[top], 1);
        }
    }
}
