// One PID loop: derivative on the measurement, output limits, anti-windup by freezing the
// integrator (seed §3.3), optional low-pass on the derivative term.
#pragma once

#include <stdbool.h>

#include "types.h"

// what the last update did, for telemetry and the dashboard
typedef struct {
    double ref, meas; // reference and measurement
    double p, i, d;   // contributions to the output
    double out;       // output after the limits
    bool saturated;   // the unlimited output was outside [out_min, out_max]
    bool frozen;      // the integrator did not integrate (seed §3.3)
} PidTerms;

typedef struct {
    PidGains g;
    double iterm; // integral contribution [output units]; ki-weighted, so gain changes are bumpless
    double dterm; // filtered derivative contribution
    bool primed;  // dterm holds a value
    PidTerms last;
} Pid;

// set up a loop with gains g and zero memory.
void pid_init(Pid *pid, const PidGains *g);

// forget the integral and the derivative filter.
void pid_reset(Pid *pid);

// change gains while running; the integral contribution is kept unless ki becomes 0.
void pid_set_gains(Pid *pid, const PidGains *g);

// one update over dt [s] with error e = ref - meas. meas_rate is d(meas)/dt: the derivative
// acts on the measurement, so a jump of ref gives no kick. Returns the limited output.
double pid_update(Pid *pid, double ref, double meas, double meas_rate, double dt);
