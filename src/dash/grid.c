#include "grid.h"

#include <stdlib.h>
#include <string.h>

static const Cell blank = {.g = " ", .style = STY_NORMAL};

int grid_init(Grid *g, int w, int h) {
    *g = (Grid){0};
    return grid_resize(g, w, h);
}

void grid_fini(Grid *g) {
    free(g->cells);
    *g = (Grid){0};
}

int grid_resize(Grid *g, int w, int h) {
    w = w < 1 ? 1 : w;
    h = h < 1 ? 1 : h;
    if (w != g->w || h != g->h || g->cells == NULL) {
        Cell *c = malloc(sizeof *c * (size_t)w * (size_t)h);
        if (c == NULL) {
            return -1;
        }
        free(g->cells);
        g->cells = c;
        g->w = w;
        g->h = h;
    }
    grid_clear(g);
    return 0;
}

void grid_clear(Grid *g) {
    size_t n = (size_t)g->w * (size_t)g->h;
    for (size_t i = 0; i < n; i++) {
        g->cells[i] = blank;
    }
}

// length in bytes of the UTF-8 character starting at s (1 for a stray byte)
static size_t char_len(const char *s) {
    unsigned char c = (unsigned char)s[0];
    size_t n = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 1;
    for (size_t i = 1; i < n; i++) {
        if (((unsigned char)s[i] & 0xC0) != 0x80) {
            return 1;
        }
    }
    return n;
}

int utf8_width(const char *s) {
    int w = 0;
    while (*s) {
        s += char_len(s);
        w++;
    }
    return w;
}

size_t utf8_prefix(const char *s, int n) {
    size_t b = 0;
    for (int i = 0; i < n && s[b]; i++) {
        b += char_len(s + b);
    }
    return b;
}

int grid_text(Grid *g, int x, int y, const char *s, Style st, int maxw) {
    if (y < 0 || y >= g->h) {
        return 0;
    }
    int end = maxw < 0 ? g->w : x + maxw;
    end = end > g->w ? g->w : end;
    int col = x;
    while (*s && col < end) {
        size_t n = char_len(s);
        if (col >= 0) {
            Cell *c = &g->cells[(size_t)y * (size_t)g->w + (size_t)col];
            memcpy(c->g, s, n);
            c->g[n] = '\0';
            if ((unsigned char)c->g[0] < 0x20) {
                c->g[0] = '?'; // a control character would move the cursor
                c->g[1] = '\0';
            }
            c->style = (unsigned char)st;
        }
        s += n;
        col++;
    }
    return col - x;
}

int grid_text_right(Grid *g, int xend, int y, const char *s, Style st) {
    return grid_text(g, xend - utf8_width(s), y, s, st, -1);
}

void grid_fill(Grid *g, Rect r, const char *glyph, Style st) {
    for (int y = r.y; y < r.y + r.h; y++) {
        for (int x = r.x; x < r.x + r.w; x++) {
            grid_text(g, x, y, glyph, st, 1);
        }
    }
}

const Cell *grid_at(const Grid *g, int x, int y) {
    if (x < 0 || y < 0 || x >= g->w || y >= g->h) {
        return NULL;
    }
    return &g->cells[(size_t)y * (size_t)g->w + (size_t)x];
}

void grid_row_text(const Grid *g, int y, char *buf, size_t n) {
    size_t o = 0;
    if (n == 0) {
        return;
    }
    for (int x = 0; x < g->w && y >= 0 && y < g->h; x++) {
        const char *s = g->cells[(size_t)y * (size_t)g->w + (size_t)x].g;
        size_t l = strlen(s);
        if (o + l + 1 > n) {
            break;
        }
        memcpy(buf + o, s, l);
        o += l;
    }
    buf[o] = '\0';
}
