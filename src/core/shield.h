// The runtime shield (the Simplex architecture): an untrusted primary controller (a network,
// or any controller) flies while a look-ahead from the measured state says it keeps within a
// share of every safety limit it can judge over a horizon; when the look-ahead says a rule
// would break, a trusted fallback (the PID cascade) takes over at once, and hands back once
// the look-ahead under the primary has been safe for a while (README "Safety assurance").
//
// The look-ahead is a light model of the run (ShieldModel: the state, the parameters, the
// references and a copy of the controller, not a whole Sim) stepped with the run's RK4 and
// dynamics at shield.dt, the controller copy updated at its own period inside it. What it
// assumes: the rope stays taut (a prediction that would slacken it breaks tension_min first);
// no wind, gust, turbulence, noise or delay (it knows nothing beyond the measured state and
// the model); the references stay as they are now; the tension is the closed form; no ground
// contact. No I/O and no allocation.
#pragma once

#include <stdbool.h>
#include <stddef.h>

#include "control.h"
#include "ctrlreg.h"
#include "dynamics.h"
#include "types.h"

// what takes over: the cascade on the run's references, or the cascade holding the position
// of the moment it took over
typedef enum { SHIELD_FALLBACK_PID, SHIELD_FALLBACK_HOLD, SHIELD_FALLBACK_COUNT } ShieldFallback;

// the names of ShieldFallback, as controller.shield.fallback spells them, NULL-terminated
extern const char *const shield_fallback_names[SHIELD_FALLBACK_COUNT + 1];

// controller.shield in config.yaml
typedef struct {
    bool enabled;               // the shield watches from the start
    ShieldFallback fallback;    // what takes over
    double horizon;             // look-ahead [s]
    double margin;              // the prediction must keep within this share of each limit
    double recover;             // predicted safe this long before the primary returns [s]
    double dt;                  // step of the look-ahead [s]
    PidGains gains[LOOP_COUNT]; // the fallback cascade's gains
    unsigned own[LOOP_COUNT];   // bit f: field f of gains was given (shield_gain_field) and
                                // keeps its value; the others follow the gains in force
} ShieldDef;

// the fields of PidGains, offsetof each in the order of ShieldDef.own's bits
#define SHIELD_GAIN_FIELDS 6
extern const size_t shield_gain_field[SHIELD_GAIN_FIELDS];

// the light model the look-ahead steps: the run's stages between two steps for a taut rope
// without disturbances (rope limits, the controller when due, actuator limits, the winch,
// the tension and its derivative), then an RK4 step of h
typedef struct {
    Params p;
    DynConst dc;
    double x[X_COUNT];   // the integrated vector (taut: the ten states, rotors, the payload)
    double k1[X_COUNT];  // its derivative at the start of the step
    Reference ref;       // references, held
    Input cmd;           // the controller's latest command, after the limits
    double q;            // tension at the start of the step [N] (what the controller measures)
    double t;            // time [s]
    double h;            // step [s]
    double control_dt;   // controller period [s]
    long steps_per_ctrl; // steps between controller updates (h <= control_dt)
    long ctrl_per_step;  // controller updates at a due step (h > control_dt; else 1)
    long k;              // steps taken
    Controller ctrl;     // the controller's copy, its data in store
    CtrlStore store;
} ShieldModel;

// the step h and the controller period fit: one a whole multiple of the other. Returns 0, or
// -1 with the reason in why (n bytes).
int shield_step_check(double h, double control_dt, char *why, size_t n);

// set m up at time t from state s on a taut rope with tension q as measured, references ref
// and the command in force cmd, with p the parameters in force; m->ctrl must already hold
// the controller's state. Then the stages of the first step (the controller at t included).
void shield_model_start(ShieldModel *m, const Params *p, const State *s, double q,
                        const Reference *ref, const Input *cmd, double t);

// one RK4 step of h, then the stages of the next step
void shield_model_step(ShieldModel *m);

// the state of m
static inline const State *shield_model_state(const ShieldModel *m) {
    return (const State *)m->x;
}

// what a look-ahead found
typedef struct {
    bool judged; // a prediction was made (else the rest means nothing)
    bool safe;   // every judged rule kept within the margin over the horizon
    int rule;    // the first rule to leave it (SafetyRule; SAFETY_RULE_COUNT: the prediction
                 // became NaN or Inf, or the primary's command did), else the closest one
    double norm; // that rule's least normalised margin (safety.h) over the prediction
    double when; // how far ahead that was [s]
} ShieldVerdict;

// the run's state, statistics and hand-overs, in the Sim (sim.h)
typedef struct {
    bool on;            // the shield watches (def.shield.enabled, or toggled)
    bool ok;            // the definition can be shielded (step and period fit)
    bool shielded;      // the fallback flies
    Cascade fallback;   // the fallback, updated at every controller update (warm)
    Reference hold_ref; // hold: the position at the take-over
    long every, count;  // controller updates between checks, since the last
    double safe_for;    // shielded: how long the look-ahead has been safe [s]
    ShieldVerdict last; // the latest check
    double t_primary;   // time the primary has flown while the shield watched [s]
    double t_fallback;  // time the fallback has flown [s]
    unsigned long interventions, checks;
    ShieldModel model; // the look-ahead's scratch
} Shield;
