// A simulation run: the model, the integrator and a controller stepped together, with the
// checks made after every step (divergence, slack rope, ground contact, the safety rules),
// the scenario schedule, the disturbances and the run statistics.
// No I/O and no allocation: the caller owns the Sim and reads what it needs from it.
#pragma once

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "control.h"
#include "ctrlreg.h"
#include "disturb.h"
#include "dynamics.h"
#include "scenario.h"
#include "types.h"

_Static_assert(sizeof(State) == ST_COUNT * sizeof(double), "State is its array, unpadded");

typedef enum { SAFETY_WARN, SAFETY_HOLD, SAFETY_ABORT } SafetyAction;

// the limits a run is judged against (each violation is an event)
typedef struct {
    double swing_max;           // largest |phi| [rad]
    double tension_min;         // least tension while a package hangs in the air [N] (slack)
    double tension_max;         // winch overload [N]
    double tilt_max;            // largest |theta| [rad]
    double altitude_min;        // least quad height above the ground away from the pad [m]
    double pad_radius;          // around world pad_x, where altitude_min does not apply [m]
    double touchdown_speed_max; // payload speed when it reaches the ground [m/s]
    double saturation_time_max; // longest stretch with an actuator at a limit [s]
    SafetyAction action;        // on a violation: warn, hold position, or abort the run
} SafetyLimits;

// everything that defines a run; start from simdef_defaults()
typedef struct SimDef {
    Params params;
    State initial;     // state at t = 0
    Reference ref;     // references at t = 0
    double dt;         // integration step [s]
    double control_dt; // controller period [s], a whole multiple of dt
    double duration;   // run length [s]
    uint64_t seed;     // random disturbances and noise
    ControllerType controller;
    PidGains gains[LOOP_COUNT];
    const InputRow *rows; // open-loop commands (caller-owned), sorted by t
    size_t nrows;
    Disturb disturb; // wind, noise, delays (all off by default)
    SafetyLimits safety;
    Scenario scenario;  // a schedule of references (none by default)
    double pad_x;       // take-off and landing pad [m]
    double target_x;    // delivery target on the ground [m]
    double hook_mass;   // what hangs on the rope once the package is released [kg]
    bool tension_check; // run the seed's iteration beside the exact tension, report it
} SimDef;

// the default model, gains and step of PHYSICS.md and the shipped config.yaml
SimDef simdef_defaults(void);

typedef enum {
    SIM_OK = 0,
    SIM_DIVERGED,    // a state became NaN or Inf
    SIM_ITER_FAILED, // the quasi-static tension iteration does not converge
    SIM_CRASHED,     // the quad hit the ground too fast
    SIM_ABORTED,     // a safety rule with safety.action: abort
} SimStatus;

extern const char *const sim_status_names[];

typedef enum {
    EV_SLACK,           // the rope went slack with the package in the air; peak = min Q [N]
    EV_ROPE_PUSH,       // algebraic winch: a jump of u_l needed a pushing impulse; peak = J [N s]
    EV_SATURATION,      // a rotor or the mixer at a limit; peak = largest rotor thrust [N]
    EV_LENGTH_LIMIT,    // rope held at length_min or length_max; peak = l [m]
    EV_SNAP,            // the slack rope came taut; peak = impulse [N s]
    EV_TOUCHDOWN,       // the payload reached the ground; peak = its speed [m/s]
    EV_TOUCHDOWN_SEEN,  // the tension drop said the package is down; peak = tension [N]
    EV_RELEASE,         // the package was released; peak = its distance from the target [m]
    EV_LANDED,          // the quad set down on the ground; peak = its speed [m/s]
    EV_ITER_CHECK,      // the seed's iteration would diverge here; peak = m_p/m_q
    EV_HOLD,            // safety hold: references frozen, hovering
    EV_SAFE_SWING,      // |phi| above safety.swing_max; peak = |phi| [rad]
    EV_SAFE_SLACK,      // tension below safety.tension_min; peak = min Q [N]
    EV_SAFE_OVERLOAD,   // tension above safety.tension_max; peak = max Q [N]
    EV_SAFE_TILT,       // |theta| above safety.tilt_max; peak = |theta| [rad]
    EV_SAFE_ALTITUDE,   // quad below safety.altitude_min; peak = least height [m]
    EV_SAFE_TOUCHDOWN,  // payload faster than safety.touchdown_speed_max; peak = speed [m/s]
    EV_SAFE_SATURATION, // saturated longer than safety.saturation_time_max; peak = time [s]
    EV_CRASH,           // the run stopped: the quad hit the ground; peak = speed [m/s]
    EV_DIVERGED,        // the run stopped: NaN or Inf
    EV_ITER_FAILED,     // the run stopped: tension iteration does not converge
    EV_ABORT,           // the run stopped: a safety rule with action abort
    EV_KIND_COUNT
} EventKind;

typedef enum { SEV_INFO, SEV_VIOLATION, SEV_FATAL } Severity;

extern const char *const event_names[EV_KIND_COUNT];
extern const char *const event_units[EV_KIND_COUNT];

// how bad an event of kind k is
Severity event_severity(EventKind k);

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
    unsigned long per_kind[EV_KIND_COUNT]; // events of each kind, in all
    double worst[EV_KIND_COUNT];           // the worst peak of each kind, in all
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
    double touchdown_speed;    // payload speed at its first touchdown [m/s] (-1: none)
    double touchdown_x;        // where it touched down [m]
} SimStats;

// longest delay a run can have, in steps
#define SIM_DELAY_MAX 1024

typedef struct {
    SimDef def;  // the definition, as given
    Params p;    // parameters in force (the payload mass drops at a release)
    DynConst dc; // constants derived from p
    union {
        State s;           // state at time t: the first ST_COUNT entries of x
        double x[X_COUNT]; // the integrated vector: s, rotor thrusts, the payload in the plane
    };
    Input u;               // input applied over [t, t + dt), after the limits and the delay
    Input cmd;             // the controller's latest command, after the limits
    double q;              // rope tension at (s, u) [N]; 0 while slack
    double k1[X_COUNT];    // its derivative at the start of the step
    double r, rdot;        // distance quad-payload and its rate [m], [m/s] (= l, l' when taut)
    Tether tether;         // how the payload hangs
    bool landed;           // the quad rests on the ground
    bool released;         // the package has been released
    double package[2];     // where the released package lies [m]
    double wind[2];        // wind over the current step [m/s]
    State meas;            // what the controller saw at its last update
    double meas_q;         // the tension it saw [N]
    long step;             // t = step * dt
    long ctrl_every;       // control_dt / dt
    long delay_s, delay_u; // sensor and actuator delays [steps]
    bool noisy;            // some sensor noise is set
    Reference ref;         // references in force
    bool saturated;        // an actuator limit is active for u
    bool winch_cut;        // the rope-length limits stopped the winch command
    bool manual;           // the references are a person's, not the scenario's
    bool hold;             // safety hold engaged
    bool touchdown_seen;   // the tension drop has said the package is down
    double low_q_time;     // how long the tension has been low [s]
    double sat_run;        // how long the actuators have been at a limit without a break [s]
    double q_check;        // the seed iteration's tension beside the exact one [N]
    bool check_failed;     // the seed iteration has failed (reported once)
    SimStatus status;
    char reason[1024]; // what stopped the run, with the time and the state
    ScnPlayer player;
    Turbulence turb;
    Rng noise;
    CtrlStore store; // data of the controller def.controller names
    Controller ctrl; // in use: that one (self = &store), or one from sim_set_controller
    EventLog log;
    SimStats stats;
    State hist_s[SIM_DELAY_MAX]; // recent true states (sensor delay)
    Input hist_u[SIM_DELAY_MAX]; // recent commands (actuator delay)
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

// put the run in state s on a taut rope at the current time (the payload follows from l and
// phi); the input and tension are evaluated again for it. For tests and tools.
void sim_set_state(Sim *sim, const State *s);

// time of the current state [s]
double sim_time(const Sim *sim);

// number of steps in def.duration (the last state is at steps * dt <= duration)
long sim_steps_total(const Sim *sim);

// replace the controller; the one def.controller names is used when ctrl.ops is NULL.
void sim_set_controller(Sim *sim, Controller ctrl);

// new references, applied from the next controller update. With a scenario playing, this
// takes manual control (sim->manual) until sim_resume_scenario.
void sim_set_reference(Sim *sim, const Reference *ref);

// hand the references back to the scenario: the current step goes on from where they are.
void sim_resume_scenario(Sim *sim);

// new gains for one loop, kept in def.gains and handed to the controller when it takes gains
// (ops->set_gains), applied from the next update
void sim_set_gains(Sim *sim, Loop loop, const PidGains *g);

// payload position and velocity [m], [m/s] in any tether mode
void sim_payload(const Sim *sim, double pos[2], double vel[2]);

// the event with sequence number seq (0 = the first ever), or NULL when it has left the log
const Event *sim_event(const Sim *sim, unsigned long seq);

// "name=value" for every state into buf, for messages
void sim_format_state(const State *s, char *buf, size_t n);
