// What the core's stages (sim.c, contact.c, safety.c) share inside a step; not for callers.
#pragma once

#include "sim.h"

// stop the run with status, the fatal event k (its peak) and a reason: what, the time and
// the state s
void sim_stop(Sim *sim, SimStatus status, EventKind k, double peak, const char *what,
              const State *s);

// the step from the current state is the plain case a batch integrates in its vector path:
// running, taut rope, no drag or wind, no rotor lag, closed-form tension, first-order winch,
// no rope damping (dynamics.c's taut_derivs with those terms zero)
bool sim_step_plain(const Sim *sim);

// finish a plain step whose RK4 integration of the ten seed states the caller has done in
// sim->x (from before, the state at the start of the step): everything sim_step does after
// its integration. Returns the status.
SimStatus sim_step_integrated(Sim *sim, const State *before);

// the actuator limits of every mode on command u at state s: rotors in [0, thrust_max],
// |u_l| <= rate_max and no feed beyond the rope-length limits (*cut says those stopped a real
// command). Returns true when something was limited.
bool sim_apply_limits(const Params *p, const State *s, Input *u, bool *cut);

// the shield (shield.c): set up its model and fallback from the definition (sim_init), and
// back to the start of the run (sim_reset)
void shield_setup(Sim *sim);
void shield_reset(Sim *sim);

// new gains g for loop in force (sim_set_gains): the fallback's gains not its own follow them
void shield_set_gains(Sim *sim, Loop loop, const PidGains *g);

// a controller update with the shield watching: the look-ahead when a check is due, the
// primary and the fallback updated, the hand-overs; the command of the one that flies into
// cmd. Returns whether that controller could not give all it asked (ops->limited).
bool shield_control(Sim *sim, const CtrlIn *in, Input *cmd);
