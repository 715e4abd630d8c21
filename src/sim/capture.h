// Filling snapshots and histories from a Sim: for the thread that owns the Sim (the simulation
// thread, the batch render, tests). Viewers include sim/snapshot.h alone and never see the Sim.
#pragma once

#include "core/sim.h"
#include "snapshot.h"

// the sample of sim's current state. On the thread owning sim.
HistSample snap_sample(const Sim *sim);

// add the sample of sim's current state when its step is due (a multiple of h->every).
// On the thread owning sim.
void snap_history_step(SnapHistory *h, const Sim *sim);

// add the sample of sim's current state, due or not. On the thread owning sim.
void snap_history_push(SnapHistory *h, const Sim *sim);

// step sim to the last step with t <= t_end (never past its duration): a frame's moment for the
// batch render (t_end = frame time + FRAMES_EPS). Returns the Sim's status: anything but SIM_OK
// means the run stopped (see sim->reason). On the thread owning sim.
SimStatus snap_advance(Sim *sim, double t_end);

// copy sim's current state into out, with the samples of h (NULL: none). The fields the
// simulation thread sets (seq .. hook_frames) are left as they are. On the thread owning sim.
void snap_capture(Snapshot *out, const Sim *sim, const SnapHistory *h);
