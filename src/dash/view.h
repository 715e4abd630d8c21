// Drawing the dashboard into a Grid: header, states, tension and actuators, gains, plots, side
// view, events, footer, the help overlay and the divergence banner. No curses: term.c shows
// the grid, tests read it.
#pragma once

#include <stdbool.h>

#include "canvas.h"
#include "grid.h"
#include "layout.h"
#include "ui.h"

typedef struct {
    Layout lay;
    bool unicode;
    Canvas plot[LAYOUT_PLOTS];
    Canvas side;
    double side_m; // side view scale [m per dot across], 0 = not chosen yet
    bool note;     // the layout has the sensor line (set by view_draw from the snapshot)
} View;

// an empty view; Unicode (braille, box drawing) or plain ASCII
void view_init(View *v, bool unicode);

// free the canvases
void view_fini(View *v);

// lay out for a cols x rows terminal. Returns 0, or -1 when out of memory.
int view_layout(View *v, int cols, int rows);

// draw everything into g, which must be cols x rows of the last view_layout
void view_draw(View *v, const Ui *ui, Grid *g);
