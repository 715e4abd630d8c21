// What a viewer may know of a run besides the state: how it stands (SimStatus), how the
// payload hangs (Tether), when an error counts as settled, and the state as text. Plain data
// and the tables behind it (defined in sim.c); no Sim.
#pragma once

#include <stddef.h>

#include "types.h"

// how the payload hangs
typedef enum {
    TETHER_TAUT,    // on a taut rope: the seed's model, payload given by (l, phi)
    TETHER_FREE,    // airborne on a slack rope: a free body until the rope is straight again
    TETHER_RESTING, // on the ground, rope slack
} Tether;

typedef enum {
    SIM_OK = 0,
    SIM_DIVERGED,    // a state became NaN or Inf
    SIM_ITER_FAILED, // the quasi-static tension iteration does not converge
    SIM_CRASHED,     // the quad hit the ground too fast
    SIM_ABORTED,     // a safety rule with safety.action: abort
    SIM_STATUS_COUNT
} SimStatus;

// how a status is named: in files and JSON ("crashed"), and on a screen ("CRASHED")
typedef struct {
    const char *name;    // machine name
    const char *display; // for a header or banner
} SimStatusInfo;

extern const SimStatusInfo sim_status_info[SIM_STATUS_COUNT];

// settling bands: |error| within these counts as settled (x, z, l in m; theta, phi in rad)
extern const double sim_settle_band[LOOP_COUNT];

// "name=value" for every state into buf, for messages
void sim_format_state(const State *s, char *buf, size_t n);
