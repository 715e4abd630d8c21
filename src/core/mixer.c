#include "mixer.h"

#include <math.h>

bool mixer_mix(double ttot, double tau, double d, double tmax, double t[4]) {
    double mean = ttot / 4.0;      // per-rotor collective
    double diff = tau / (4.0 * d); // per-rotor differential, + on rotors 3, 4
    bool limited = false;

    // attitude first: the largest differential any collective allows is tmax/2
    if (fabs(diff) > tmax / 2.0) {
        diff = copysign(tmax / 2.0, diff);
        limited = true;
    }
    // then the collective, within what keeps every rotor in [0, tmax] with that differential
    double lo = fabs(diff), hi = tmax - fabs(diff);
    if (mean < lo) {
        mean = lo;
        limited = true;
    } else if (mean > hi) {
        mean = hi;
        limited = true;
    }
    t[0] = t[1] = mean - diff;
    t[2] = t[3] = mean + diff;
    return limited;
}
