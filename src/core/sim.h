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
#include "events.h"
#include "scenario.h"
#include "shield.h"
#include "status.h"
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
    NnSpec nn;       // a network and its wiring (nn.net NULL: none; caller-owned)
    Disturb disturb; // wind, noise, delays (all off by default)
    SafetyLimits safety;
    Scenario scenario;  // a schedule of references (none by default)
    double pad_x;       // take-off and landing pad [m]
    double target_x;    // delivery target on the ground [m]
    double hook_mass;   // what hangs on the rope once the package is released [kg]
    bool tension_check; // run the seed's iteration beside the exact tension, report it
    ShieldDef shield;   // the runtime shield (controller.shield)
} SimDef;

// the default model, gains and step of PHYSICS.md and the shipped config.yaml
SimDef simdef_defaults(void);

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

// A run, in groups: the model in force (the definition and what follows from it, changed
// only at set-up and at a release, like MuJoCo's mjModel), then the data that changes as it
// runs (like mjData): the state and what acts on it, the references, what the controller
// sees, the controller, the monitor's memory, the event log and statistics, the delay rings.
typedef struct {
    // the model in force
    struct {
        SimDef def;            // the definition, as given
        Params p;              // parameters in force (the payload mass drops at a release)
        DynConst dc;           // constants derived from p
        long ctrl_every;       // control_dt / dt
        long delay_s, delay_u; // sensor and actuator delays [steps]
        bool noisy;            // some sensor noise is set
    };
    // the state and what acts on it
    struct {
        union {
            State s;           // state at time t: the first ST_COUNT entries of x
            double x[X_COUNT]; // the integrated vector: s, rotor thrusts, the payload in the plane
        };
        long step;          // t = step * dt
        Input u;            // input applied over [t, t + dt), after the limits and the delay
        Input cmd;          // the controller's latest command, after the limits
        bool saturated;     // an actuator limit is active for u
        bool winch_cut;     // the rope-length limits stopped the winch command
        double q;           // rope tension at (s, u) [N]; 0 while slack
        double k1[X_COUNT]; // its derivative at the start of the step
        double r, rdot;     // distance quad-payload and its rate [m], [m/s] (= l, l' when taut)
        Tether tether;      // how the payload hangs
        bool landed;        // the quad rests on the ground
        bool released;      // the package has been released
        double package[2];  // where the released package lies [m]
        double wind[2];     // wind over the current step [m/s]
        Turbulence turb;    // the wind's random part
    };
    // the references and who sets them
    struct {
        Reference ref;    // references in force
        ScnPlayer player; // the scenario's progress
        bool manual;      // the references are a person's, not the scenario's
        bool hold;        // safety hold engaged
    };
    // what the controller sees
    struct {
        State meas;    // what the controller saw at its last update
        double meas_q; // the tension it saw [N]
        Rng noise;     // sensor noise
    };
    // a policy outside the Sim (the library's environments, src/api): with pause_control set,
    // a due controller update waits (paused) after the measurement for sim_resume
    struct {
        bool pause_control;
        bool paused;
        bool paused_stopped; // the rope limit stopped the rope in the paused step
    };
    ControllerType kind; // the controller in store: def.controller, or CTRL_NN whenever a
                         // network is configured beside the cascade
    CtrlStore store;     // its data
    Controller ctrl;     // in use: that one (self = &store), or one from sim_set_controller
    // the monitor's memory and the run's end
    struct {
        bool touchdown_seen;  // the tension drop has said the package is down
        double touchdown_now; // payload speed at its touchdown in this step [m/s] (-1: none)
        double low_q_time;    // how long the tension has been low [s]
        double sat_run;       // how long the actuators have been at a limit without a break [s]
        double q_check;       // the seed iteration's tension beside the exact one [N]
        bool check_failed;    // the seed iteration has failed (reported once)
        SimStatus status;
        char reason[1024]; // what stopped the run, with the time and the state
    };
    Shield shield; // the runtime shield: who flies, the look-ahead, the hand-overs (shield.h)
    EventLog log;
    SimStats stats;
    // the delay rings
    struct {
        State hist_s[SIM_DELAY_MAX]; // recent true states (sensor delay)
        Input hist_u[SIM_DELAY_MAX]; // recent commands (actuator delay)
    };
    QtTrig trig; // theta's and phi's trig of the state, taken once between two steps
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

// with sim->pause_control set, sim_step and sim_reset stop at a due controller update once
// the sensors have measured (sim->paused): this runs the controller's update and the rest of
// the step. Returns the status; does nothing when not paused. Call it before the next sim_step.
SimStatus sim_resume(Sim *sim);

// what the controller sees at its current (or last) update: pointers into sim
CtrlIn sim_control_in(const Sim *sim);

// time of the current state [s]
double sim_time(const Sim *sim);

// number of steps in def.duration (the last state is at steps * dt <= duration)
long sim_steps_total(const Sim *sim);

// replace the controller; the one def.controller names is used when ctrl.ops is NULL.
void sim_set_controller(Sim *sim, Controller ctrl);

// the network flies (on) or the PID cascade flies every loop (off), from the next controller
// update, with an event when it changes. Returns 0, or -1 when the controller has no network.
int sim_set_network(Sim *sim, bool on);

// the shield watches (on) or not, from the next controller update; turned off while the
// fallback flies, it hands back to the primary at once. Returns 0, or -1 when the definition
// cannot be shielded (controller.shield.dt and sim.control_dt do not fit).
int sim_set_shield(Sim *sim, bool on);

// the raw outputs of the network's last evaluation (def.nn.nout of them), or NULL when no
// network flies now (none configured, or the cascade flies every loop)
const double *sim_network_outputs(const Sim *sim);

// new references, applied from the next controller update. With a scenario playing, this
// takes manual control (sim->manual) until sim_resume_scenario.
void sim_set_reference(Sim *sim, const Reference *ref);

// hand the references back to the scenario: the current step goes on from where they are.
void sim_resume_scenario(Sim *sim);

// new gains for one loop, kept in def.gains and handed to the controller when it takes gains
// (ops->set_gains), applied from the next update; the shield's fallback takes those of its
// gains that controller.shield.fallback_gains did not give (def.shield.own)
void sim_set_gains(Sim *sim, Loop loop, const PidGains *g);

// payload position and velocity [m], [m/s] in any tether mode
void sim_payload(const Sim *sim, double pos[2], double vel[2]);

// the event with sequence number seq (0 = the first ever), or NULL when it has left the log
const Event *sim_event(const Sim *sim, unsigned long seq);
