// Scenarios: a timed schedule of references with holds, moved along minimum-jerk profiles,
// with actions (set gains, release the package) at the start of a step.
#pragma once

#include <stdbool.h>

#include "types.h"

#define SCN_STEPS_MAX 64
#define SCN_SETS_MAX  8

typedef enum { SCN_UNTIL_NONE, SCN_UNTIL_TOUCHDOWN } ScnUntil;

// who flies from the start of a step: unchanged, the PID cascade, or the network
typedef enum { SCN_CTRL_KEEP, SCN_CTRL_PID, SCN_CTRL_NN } ScnController;

// a gain change made when a step starts
typedef struct {
    Loop loop;
    PidTerm gain;
    double value;
} ScnSet;

// one step: for duration seconds, move the references that have a target (the others hold)
typedef struct {
    double duration;          // [s]; a step without targets is a hold
    bool has[3];              // x, z, l have a target
    double target[3];         // x, z [m], l [m]
    ScnUntil until;           // end early when this happens
    bool release;             // release the package as the step starts
    ScnController controller; // hand the controls over as the step starts
    int nset;
    ScnSet set[SCN_SETS_MAX];
} ScnStep;

typedef struct {
    int nsteps; // 0: no scenario, the references stay where they are put
    ScnStep steps[SCN_STEPS_MAX];
    double touchdown_fraction; // touchdown: measured tension below this share of m_p g ...
    double touchdown_time;     // ... for this long [s]
    double touchdown_slack;    // rope paid out beyond where a lowering stopped at touchdown [m]
} Scenario;

// where a scenario is
typedef struct {
    int step;       // the step in progress; nsteps when finished
    double t_start; // its start [s]
    Reference from; // references at its start
    bool started;   // the step's actions have been done
} ScnPlayer;

// the minimum-jerk blend 10 s^3 - 15 s^4 + 6 s^5 of s in [0, 1]: zero speed and acceleration
// at both ends
double scn_min_jerk(double s);

// start playing sc at time t from references ref.
void scn_start(ScnPlayer *pl, double t, const Reference *ref);

// advance to time t: the references to fly, into ref. touchdown says the package is down.
// Returns the step that has just started (its actions are due), or NULL.
const ScnStep *scn_advance(ScnPlayer *pl, const Scenario *sc, double t, bool touchdown,
                           Reference *ref);

// total scheduled time [s] (steps ending early at an event count in full)
double scn_duration(const Scenario *sc);
