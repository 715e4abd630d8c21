// What the core's stages (sim.c, contact.c, safety.c) share inside a step; not for callers.
#pragma once

#include "sim.h"

// stop the run with status, the fatal event k (its peak) and a reason: what, the time and
// the state s
void sim_stop(Sim *sim, SimStatus status, EventKind k, double peak, const char *what,
              const State *s);
