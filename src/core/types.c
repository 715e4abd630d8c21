#include "types.h"

const char *const state_names[ST_COUNT] = {
    "x_q", "z_q", "theta", "xdot_q", "zdot_q", "thetadot", "l", "phi", "ldot", "phidot",
};

const char *const input_names[IN_COUNT] = {"T1", "T2", "T3", "T4", "u_l"};

const char *const loop_names[LOOP_COUNT] = {"x", "z", "theta", "phi", "l"};
