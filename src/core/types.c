#include "types.h"

const char *const state_names[ST_COUNT] = {
    "x_q", "z_q", "theta", "xdot_q", "zdot_q", "thetadot", "l", "phi", "ldot", "phidot",
};

const char *const input_names[IN_COUNT] = {"T1", "T2", "T3", "T4", "u_l"};

const char *const loop_names[LOOP_COUNT] = {"x", "z", "theta", "phi", "l"};

const char *const pid_term_names[PID_TERM_COUNT] = {"kp", "ki", "kd"};

double *pid_gain(PidGains *g, PidTerm k) {
    return k == PID_KP ? &g->kp : k == PID_KI ? &g->ki : &g->kd;
}

double pid_gain_get(const PidGains *g, PidTerm k) {
    return k == PID_KP ? g->kp : k == PID_KI ? g->ki : g->kd;
}
