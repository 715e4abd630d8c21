// The bare loop: a run's own model, integrator and controller stepped with none of the
// bookkeeping around them (no limits beyond the controller's, no checks, events, statistics,
// scenario or safety), for measuring what that bookkeeping costs. Not for simulation.
#pragma once

#include "sim.h"

// step sim's model and controller n times from its current state on a taut rope without
// wind: controller update every control_dt, the start-of-step derivative, one RK4 step and
// the payload's position and velocity from the new state (the model's whole vector). The
// state is left in sim->x and the last command in sim->u; everything else in sim is stale
// afterwards (sim_reset before a real run). Returns the sum of the final state (so the work
// cannot be optimised away). Caller's thread.
double sim_bare_run(Sim *sim, long n);
