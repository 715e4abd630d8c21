// A simulation run: the model, the integrator and a controller stepped together, with the
// checks made after every step (divergence, slack rope, saturation) and the run statistics.
// No I/O and no allocation: the caller owns the Sim and reads what it needs from it.
#pragma once

#include <stdbool.h>
#include <stddef.h>

#include "control.h"
#include "dynamics.h"
#include "types.h"

typedef enum { CTRL_PID, CTRL_OPEN_LOOP } ControllerType;

// everything that defines a run; start from simdef_defaults()
typedef struct {
    Params params;
    State initial;     // state at t = 0
    Reference ref;     // references at t = 0
    double dt;         // integration step [s]
    double control_dt; // controller period [s], a whole multiple of dt
    double duration;   // run length [s]
    ControllerType controller;
    PidGains gains[LOOP_COUNT];
    const InputRow *rows; // open-loop commands (caller-owned), sorted by t
    size_t nrows;
} SimDef;

// the default model, gains and step of PHYSICS.md and the shipped config.yaml
SimDef simdef_defaults(void);

typedef enum {
    SIM_OK = 0,
    SIM_DIVERGED,    // a state became NaN or Inf
    SIM_ITER_FAILED, // the quasi-static tension iteration does not converge
} SimStatus;

typedef enum {
    EV_SLACK,        // Q < 0: the rope would have to push; peak = min Q [N]
    EV_ROPE_PUSH,    // algebraic winch: a jump of u_l needed a pushing impulse; peak = J [N s]
    EV_SATURATION,   // a rotor or the mixer at a limit; peak = largest rotor thrust [N]
    EV_LENGTH_LIMIT, // rope held at length_min or length_max; peak = l [m]
    EV_DIVERGED,     // the run stopped: NaN or Inf
    EV_ITER_FAILED,  // the run stopped: tension iteration does not converge
    EV_KIND_COUNT
} EventKind;

extern const char *const event_names[EV_KIND_COUNT];

// an interval during which something held; instantaneous events have t0 == t1
typedef struct {
    EventKind kind;
    double t0, t1; // start, end (latest time seen while open) [s]
    double peak;   // the extreme value over the interval (meaning per kind)
    bool open;     // still going on
} Event;

#define SIM_EVENT_CAP 256

// the last SIM_EVENT_CAP events; count is how many there have been in all
typedef struct {
    Event ev[SIM_EVENT_CAP];
    unsigned long count;
    unsigned long open_seq[EV_KIND_COUNT]; // 1 + sequence number of the open event, 0 = none
} EventLog;

// settling bands: |error| within these counts as settled (x, z, l in m; theta, phi in rad)
extern const double sim_settle_band[LOOP_COUNT];

typedef struct {
    double q_min, q_max;       // tension extremes [N]
    double phi_absmax;         // largest |phi| [rad]
    double sat_time;           // time with an actuator at a limit [s]
    double settle[LOOP_COUNT]; // last time the loop's error was outside its band [s]
    bool settled[LOOP_COUNT];  // inside the band at the latest state
    unsigned long slack_count; // slack events
} SimStats;

typedef struct {
    SimDef def;      // copy of the definition
    DynConst dc;     // constants derived from def.params
    State s;         // state at time t
    Input u;         // input applied over [t, t + dt), after the actuator limits
    double q;        // tension at (s, u) [N]
    State k1;        // f(s, u): the first RK4 stage, computed with q
    long step;       // t = step * dt
    long ctrl_every; // control_dt / dt
    Reference ref;   // references in force
    bool saturated;  // an actuator limit is active for u
    SimStatus status;
    char reason[1024]; // what stopped the run, with the time and the state
    Cascade cascade;   // built-in controllers (ctrl points at one, or elsewhere)
    OpenLoop openloop;
    Controller ctrl;
    EventLog log;
    SimStats stats;
} Sim;

// set up a run from def and evaluate its t = 0 input and tension. Returns 0, or -1 with a
// reason in sim->reason for a definition that cannot be run. A Sim points into itself:
// do not copy it by assignment (copy fields instead).
int sim_init(Sim *sim, const SimDef *def);

// back to t = 0 with the initial state and references; gains keep their current values.
void sim_reset(Sim *sim);

// integrate one step, then run the controller if it is due and check the new state.
// Returns the status (SIM_OK to go on); once not SIM_OK it stays so until sim_reset.
SimStatus sim_step(Sim *sim);

// time of the current state [s]
double sim_time(const Sim *sim);

// number of steps in def.duration (the last state is at steps * dt <= duration)
long sim_steps_total(const Sim *sim);

// replace the controller; the built-in ones are used when ctrl.ops is NULL.
void sim_set_controller(Sim *sim, Controller ctrl);

// new references, applied from the next controller update
void sim_set_reference(Sim *sim, const Reference *ref);

// new gains for one loop of the cascade, applied from the next update
void sim_set_gains(Sim *sim, Loop loop, const PidGains *g);

// the event with sequence number seq (0 = the first ever), or NULL when it has left the log
const Event *sim_event(const Sim *sim, unsigned long seq);

// "name=value" for every state into buf, for messages
void sim_format_state(const State *s, char *buf, size_t n);
