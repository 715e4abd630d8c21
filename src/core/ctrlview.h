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
    bool idle;         // the loop does not fly now (another controller gives its output)
} CtrlViewRow;

#define CTRL_VIEW_ROWS LOOP_COUNT

// the most signals and outputs a network view shows
#define CTRL_VIEW_NET_MAX 32

// what a network controller shows: each input with its value and what the network read, each
// output raw and as the command it became, and the loops the cascade flies beside it
typedef struct {
    bool present;                           // a network is configured
    bool active;                            // it flies (false: the cascade flies every loop)
    int nin, nout;                          // signals and outputs in use
    const char *in_name[CTRL_VIEW_NET_MAX]; // signal names (static storage)
    const char *in_unit[CTRL_VIEW_NET_MAX];
    double in_value[CTRL_VIEW_NET_MAX]; // measured value at the last evaluation
    double in_norm[CTRL_VIEW_NET_MAX];  // the network input it gave, after offset and scale
    const char *out_name[CTRL_VIEW_NET_MAX];
    const char *out_unit[CTRL_VIEW_NET_MAX];
    double out_raw[CTRL_VIEW_NET_MAX]; // raw network output (NaN while the cascade flies)
    double out_cmd[CTRL_VIEW_NET_MAX]; // the command it gave, before the actuator limits
    unsigned flown;                    // loops the cascade flies (bit 1 << Loop)
} CtrlNetView;

// what a controller exposes to viewers
typedef struct {
    const char *name;   // the controller's name (ops->name)
    bool has_pitch_ref; // the controller works through a pitch reference ...
    double pitch_ref;   // ... this one, at its last update [rad] (0 when it has none)
    int nrows;          // rows in use: row[0..nrows)
    CtrlViewRow row[CTRL_VIEW_ROWS];
    bool limited;    // the last update could not give all it asked (the cascade's mixer)
    bool tunable;    // takes PID gains per loop (sim_set_gains reaches it)
    CtrlNetView net; // a network controller's side (net.present false for the others)
} CtrlView;
