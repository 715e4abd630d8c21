// One capture of a Sim for everything that shows it: the dashboard (through the channel), the
// live recorder (through the simulation thread's frame hook) and the batch render all read a
// Snapshot filled by snap_capture (sim/capture.h), and one HistSample type for their plots and
// trails. Plain data, no pointers into the Sim (the strings in ctrl are static), so a Snapshot
// copies by assignment and crosses threads. This header sees only core's plain types, so a
// viewer that includes it cannot reach the Sim.
#pragma once

#include <stdbool.h>

#include "core/ctrlview.h"
#include "core/events.h"
#include "core/status.h"
#include "core/types.h"

#define SNAP_EVENTS  24   // latest events carried in a snapshot
#define SNAP_HISTORY 512  // plot samples carried in a snapshot (a ring)
#define SNAP_HIST_DT 0.02 // plot sample interval of the live history [s of sim time]

// one sample of the recent past (angles in rad)
typedef struct {
    double t;               // sim time [s]
    float x, x_ref;         // quad x and its reference [m]
    float z, z_ref;         // quad z and its reference [m]
    float theta, theta_ref; // pitch and the controller's pitch reference [rad]
    float phi;              // swing [rad]
    float q;                // tension [N]
    float l, l_ref;         // rope length and its reference [m]
    float xp, zp;           // payload position (any tether mode) [m]
    float wx, wz;           // wind at the drone over the step from t [m/s]
} HistSample;

// the world's disturbances as a viewer shows them (the cause next to the effect)
typedef struct {
    bool windy;          // any wind is configured: a mean, gusts or turbulence
    double wind[2];      // wind over the step from t: mean + gusts + turbulence [m/s]
    int ngusts;          // scripted gusts of the run
    int gust;            // the gust in force (0-based), -1 when none
    double gust_peak[2]; // its peak [m/s]
    double gust_left;    // time until it ends [s]
    double gust_next;    // start of the next gust [s], -1 when none is left
    bool noise;          // sensor noise on some state or the tension
    double sensor_delay; // measurement delay [s]
    double act_delay;    // command delay [s]
    double rotor_tau;    // rotor thrust lag [s]
} SnapWorld;

// the runtime shield as a viewer shows it
typedef struct {
    bool can;      // the run can be shielded (a key may turn it on)
    bool on;       // it watches
    bool shielded; // the fallback flies
    char who[24];  // who flies: "NN", "NN>PID", "PID>HOLD" ("" when it does not watch)
    unsigned long interventions; // take-overs so far
} SnapShield;

// the live plot history: a sample every `every` steps, the latest SNAP_HISTORY kept
typedef struct {
    double interval;     // nominal time between samples [s]
    long every;          // steps between samples
    unsigned long count; // samples since the last clear; sample k at ring[k % SNAP_HISTORY]
    HistSample ring[SNAP_HISTORY];
} SnapHistory;

// everything a viewer draws, copied out of the Sim between two steps
typedef struct {
    // set by the simulation thread, not by snap_capture
    unsigned long seq;     // publish count (1 for the first snapshot)
    unsigned long epoch;   // resets so far; events and history restart when it changes
    unsigned long cmd_seq; // sequence number of the last command applied (0 = none)
    bool paused;
    double speed;     // requested real-time factor, or SPEED_MAX (channel.h)
    double rtf;       // measured real-time factor (sim s per wall s; 0 while stopped)
    bool hook_on;     // the frame hook is enabled
    long hook_frames; // frames handed to the hook since it was enabled
    long tick;        // steps since the thread started, on through resets (a session's tick)
    bool script_on;   // a replayed session's commands are playing (simthread_set_script)
    bool script_over; // ... and the replay reached the tick its session ended at
    unsigned long script_done; // the script's commands applied so far

    // the Sim, by snap_capture
    double t;  // sim time [s]
    long step; // steps since the last reset
    double dt; // integration step [s]
    State s;
    Input u;                    // input applied over the next step, after the actuator limits
    double q;                   // rope tension [N]
    Reference ref;              // references in force
    Reference ref0;             // references a reset returns to
    PidGains gains[LOOP_COUNT]; // gains in force (def.gains)
    CtrlView ctrl;              // what the controller shows (ctrl_observe)
    bool saturated;             // an actuator limit is active
    SimStatus status;
    char reason[1024];         // why the run stopped (status != SIM_OK)
    double pay[4];             // payload x, z, vx, vz [m], [m/s] (any tether mode)
    Tether tether;             // taut, slack in the air, or resting on the ground
    bool landed;               // the drone sits on the ground
    bool released;             // the package has been released ...
    double package[2];         // ... and lies here [m]
    int scn_step, scn_steps;   // scenario step in progress and how many (0: no scenario)
    bool manual;               // a person has the references, not the scenario
    bool hold;                 // safety hold engaged
    HistSample now;            // the sample of this very state
    SnapWorld world;           // wind, gusts and sensor effects
    SnapShield shield;         // the runtime shield
    unsigned long event_count; // events since the last reset
    int nevents;               // events[0..nevents) are the latest, oldest first
    Event events[SNAP_EVENTS]; // events[i] has sequence number event_count - nevents + i

    // the history given to snap_capture (none: hist_count 0)
    double hist_dt;           // nominal time between samples [s]
    unsigned long hist_count; // samples since the last reset; sample k at hist[k % SNAP_HISTORY]
    HistSample hist[SNAP_HISTORY];
} Snapshot;

// an empty history sampling every interval [s] of a run stepped by dt [s] (at least every step)
void snap_history_init(SnapHistory *h, double interval, double dt);

// forget every sample (after a reset)
void snap_history_clear(SnapHistory *h);
