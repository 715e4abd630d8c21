// The union of many axis-aligned boxes on the pixel grid, as few disjoint rectangles: a
// translucent union drawn this way covers each pixel once, where overlapping boxes drawn one
// by one would darken wherever they pile up. Pure geometry, pixels, y down; no GL.
#pragma once

#include <stdbool.h>
#include <stddef.h>

// a box of whole pixels: columns x0 .. x1 - 1, rows y0 .. y1 - 1 (empty when x1 <= x0 or
// y1 <= y0); it may reach past the grid
typedef struct {
    int x0, y0, x1, y1;
} CoverBox;

// receives one rectangle of the union: the rim (edge true) or the inside
typedef void (*CoverEmit)(void *user, bool edge, int x0, int y0, int x1, int y1);

// the pixels of the w x h grid inside any of the n boxes, as disjoint rectangles handed to
// emit, row by row from the top: the rim, the pixels within rim px of a pixel outside the
// union, as edge rectangles, and the rest as inside ones (rim 0: all inside). The union's
// part off the grid is not emitted, and where it leaves the grid the grid's border is no
// rim. The same boxes always give the same rectangles in the same order. Returns 0, or -1
// when memory ran out (some rectangles may have been emitted).
int cover_union(const CoverBox *boxes, size_t n, int w, int h, int rim, CoverEmit emit, void *user);
