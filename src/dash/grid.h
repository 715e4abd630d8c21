// A screen-sized grid of styled character cells. The whole dashboard is drawn into one of these
// by curses-free code (so it can be tested), and term.c copies it to the terminal.
#pragma once

#include <stdbool.h>
#include <stddef.h>

// what a cell means; term.c maps each to colours or, without colour, to bold/reverse/dim
typedef enum {
    STY_NORMAL,
    STY_DIM,     // secondary text, empty gauge parts
    STY_BOLD,    // values that matter
    STY_TITLE,   // section titles and column heads
    STY_BAR,     // the header line
    STY_SEL,     // the selected gain
    STY_GOOD,    // within limits
    STY_WARN,    // near a limit, saturated, frozen
    STY_BAD,     // slack, overload, diverged
    STY_ALERT,   // a state that stops the run (reverse)
    STY_REF,     // references the user sets
    STY_PLOT,    // a measured series
    STY_PLOTREF, // a reference series
    STY_KEY,     // key names in the footer and help
    STY_QUAD,    // the drone in the side view
    STY_LOAD,    // the payload
    STY_COUNT
} Style;

typedef struct {
    int x, y, w, h;
} Rect;

// one character cell: a UTF-8 character one column wide, and its style
typedef struct {
    char g[5];
    unsigned char style;
} Cell;

typedef struct {
    int w, h;
    Cell *cells; // h rows of w cells
} Grid;

// allocate a w x h grid of blanks. Returns 0, or -1 when out of memory (g is then empty).
int grid_init(Grid *g, int w, int h);

// free the cells.
void grid_fini(Grid *g);

// change the size (contents become blank). Returns 0 or -1 (out of memory; g keeps its size).
int grid_resize(Grid *g, int w, int h);

// every cell blank and normal
void grid_clear(Grid *g);

// write the UTF-8 text s at (x, y) in style st, at most maxw columns (< 0: to the edge);
// clipped to the grid. Returns the columns written.
int grid_text(Grid *g, int x, int y, const char *s, Style st, int maxw);

// the same, right-aligned so that the text ends just before column xend
int grid_text_right(Grid *g, int xend, int y, const char *s, Style st);

// fill r with the one-column character glyph in style st
void grid_fill(Grid *g, Rect r, const char *glyph, Style st);

// the cell at (x, y), or NULL outside
const Cell *grid_at(const Grid *g, int x, int y);

// row y as UTF-8 text into buf (for tests and captures)
void grid_row_text(const Grid *g, int y, char *buf, size_t n);

// columns the UTF-8 text s takes (one per character)
int utf8_width(const char *s);

// bytes of the first n characters of s (fewer when s is shorter)
size_t utf8_prefix(const char *s, int n);
