// A dot canvas for plots and the side view: lines and points rasterised into dots, then turned
// into cells: Unicode braille (2 x 4 dots a cell) or plain ASCII (1 x 3 dots a cell, drawn
// with ' - . | : characters). Each dot holds a layer number; a cell takes the style of its
// highest layer. Pure code, no curses.
#pragma once

#include <stdbool.h>

#include "grid.h"

#define CANVAS_LAYERS 8

typedef struct {
    int cols, rows; // size in cells
    int dw, dh;     // dots per cell across and down
    bool braille;
    unsigned char *dots; // (rows*dh) x (cols*dw) layers, 0 = empty
} Canvas;

// one way of drawing each layer: a style and, in ASCII, an optional character that replaces
// the dot pattern wherever that layer is on top (0 = use the pattern)
typedef struct {
    Style style[CANVAS_LAYERS];
    char ascii[CANVAS_LAYERS];
} CanvasInk;

// allocate a canvas of cols x rows cells. Returns 0, or -1 when out of memory.
int canvas_init(Canvas *c, int cols, int rows, bool braille);

// free the dots.
void canvas_fini(Canvas *c);

// resize (contents cleared); returns 0 or -1 (out of memory).
int canvas_resize(Canvas *c, int cols, int rows, bool braille);

// every dot empty
void canvas_clear(Canvas *c);

// size in dots
int canvas_width(const Canvas *c);
int canvas_height(const Canvas *c);

// height of a dot over its width on a terminal whose cells are twice as tall as wide
double canvas_aspect(const Canvas *c);

// set dot (x, y) (y down) to layer unless a higher layer is there; outside is ignored
void canvas_dot(Canvas *c, int x, int y, int layer);

// a line of dots from (x0, y0) to (x1, y1), both ends included; dash > 0 draws it dashed:
// the dots where (x + y) / dash is even
void canvas_line(Canvas *c, int x0, int y0, int x1, int y1, int layer, int dash);

// the same in fractional dot coordinates, clipped to the canvas first: safe for any value,
// including huge ones and NaN (nothing drawn)
void canvas_line_f(Canvas *c, double x0, double y0, double x1, double y1, int layer, int dash);

// the cells of the canvas into g at (x, y)
void canvas_blit(const Canvas *c, Grid *g, int x, int y, const CanvasInk *ink);
