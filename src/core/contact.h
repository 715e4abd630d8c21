// Contact after an integration step: the payload's place on the rope or in flight, the quad
// and the payload on the ground (landing, crash, touchdown, friction), and a slack rope
// snapping taut. PHYSICS.md and README "Beyond the seed" give the model.
#pragma once

#include <stdbool.h>

#include "sim.h"

// everything contact does after the step that ended at time t [s]; vx_before is the payload's
// horizontal velocity before the step [m/s]. Returns false when the quad crashed (the run
// is stopped).
bool contact_resolve(Sim *sim, double t, double vx_before);

// the quad at or below its landing height at time t [s]: a soft touch lands it, a hard one
// crashes it (returns false, the run stopped)
bool contact_quad_ground(Sim *sim, double t);
