// Thrust allocation (seed §3.2): total thrust and pitch torque to the four rotors.
#pragma once

#include <stdbool.h>

#include "types.h"

// T1..T4 [N] for total thrust ttot [N] and torque tau [N m], each rotor in [0, tmax].
// Rotors 1, 2 sit at -d b_x and 3, 4 at +d b_x, so M = [1/4 -1/(4d); 1/4 -1/(4d);
// 1/4 1/(4d); 1/4 1/(4d)]. When the rotors cannot give both, attitude comes first: the
// torque is kept (limited only by what a mean thrust of tmax/2 allows) and the collective
// thrust is clipped around it. Returns true when anything was limited.
bool mixer_mix(double ttot, double tau, double d, double tmax, double t[4]);

// inverse of the allocation: total thrust [N] and torque [N m] of four rotor thrusts; the
// one formula of the rotors' pitch torque (the model's forces use it too). Inline: it sits
// in the derivative.
static inline void mixer_unmix(const double t[4], double d, double *ttot, double *tau) {
    *ttot = (t[0] + t[1]) + (t[2] + t[3]);
    *tau = d * ((t[2] + t[3]) - (t[0] + t[1]));
}
