// Where each panel of the dashboard goes for a terminal of a given size. 80 x 24 is the
// smallest layout; more rows go to the plots and the event list, more columns to the gauges,
// plots and side view. Pure code, unit-tested.
#pragma once

#include <stdbool.h>

#include "grid.h"

#define LAYOUT_MIN_COLS 80
#define LAYOUT_MIN_ROWS 24
#define LAYOUT_STATE_W  49 // the state table's width
#define LAYOUT_PLOTS    6  // plot slots: x, z, l on the left; phi, Q, theta on the right

typedef struct {
    bool too_small; // below LAYOUT_MIN_COLS x LAYOUT_MIN_ROWS: only a message fits
    int cols, rows;
    Rect header;  // one line: time, speed, status, controller, config
    Rect state;   // the ten states with references and errors
    Rect tension; // tension gauge, rotor bars, winch
    Rect gains;   // kp ki kd and the live P I D terms
    Rect plots;   // the plot area, split into plot[]
    Rect plot[LAYOUT_PLOTS];
    Rect side;   // the side view
    Rect note;   // one line above the events: sensor effects (h 0 when not asked for)
    Rect events; // the latest events, newest first
    Rect footer; // keys, or the line editor
} Layout;

// the layout of a cols x rows terminal
Layout layout_compute(int cols, int rows);

// the same with a note line above the events when note is set (a row of the plots and the
// side view gives way to it)
Layout layout_compute_note(int cols, int rows, bool note);
