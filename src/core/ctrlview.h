// What a controller shows to viewers (dashboard, HUD), the same for every controller: plain
// data with static strings, so it copies by assignment and crosses threads.
#pragma once

#include <stdbool.h>

#include "types.h"

// one row of what a controller shows: a loop of the cascade, or a stage of another controller
typedef struct {
    const char *label; // short name ("x", "theta"); static storage
    const char *unit;  // unit of out ("rad", "N m"); static storage, NULL when none
    double p, i, d;    // contributions to out
    double out;        // output after the limits
    bool saturated;    // the unlimited output was outside its limits
    bool frozen;       // the integrator did not integrate (seed §3.3)
} CtrlViewRow;

#define CTRL_VIEW_ROWS LOOP_COUNT

// what a controller exposes to viewers
typedef struct {
    const char *name;   // the controller's name (ops->name)
    bool has_pitch_ref; // the controller works through a pitch reference ...
    double pitch_ref;   // ... this one, at its last update [rad] (0 when it has none)
    int nrows;          // rows in use: row[0..nrows)
    CtrlViewRow row[CTRL_VIEW_ROWS];
    bool limited; // the last update could not give all it asked (the cascade's mixer)
    bool tunable; // takes PID gains per loop (sim_set_gains reaches it)
} CtrlView;
