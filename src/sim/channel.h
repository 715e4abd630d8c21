// The one channel between the simulation thread and the UI (STYLE.md, "Threads share one
// thing"): the sim publishes a double-buffered Snapshot, the UI sends SimCmd commands through a
// small bounded queue that the sim drains between steps. The lock is held only to flip or copy
// a snapshot and to push or drain commands, never while stepping or drawing. Quit is an atomic
// flag.
#pragma once

#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stddef.h>
#include <time.h>

#include "core/sim.h"

#define SNAP_EVENTS  24  // latest events carried in a snapshot
#define SNAP_HISTORY 512 // plot samples carried in a snapshot (a ring)
#define CHAN_QUEUE   64  // commands waiting at most

// requested speed meaning "as fast as possible"
#define SPEED_MAX 0.0

// one plot sample (angles in rad)
typedef struct {
    double t;               // sim time [s]
    float x, x_ref;         // quad x and its reference [m]
    float z, z_ref;         // quad z and its reference [m]
    float theta, theta_ref; // pitch and the controller's pitch reference [rad]
    float phi;              // swing [rad]
    float q;                // tension [N]
    float l, l_ref;         // rope length and its reference [m]
} HistSample;

// everything the UI draws, copied out of the Sim between two steps
typedef struct {
    unsigned long seq;     // publish count (1 for the first snapshot)
    unsigned long epoch;   // resets so far; events and history restart when it changes
    unsigned long cmd_seq; // sequence number of the last command applied (0 = none)
    double t;              // sim time [s]
    long step;             // steps since the last reset
    double dt;             // integration step [s]
    State s;
    Input u;                    // input applied over the next step, after the actuator limits
    double q;                   // rope tension [N]
    Reference ref;              // references in force
    Reference ref0;             // references a reset returns to
    PidGains gains[LOOP_COUNT]; // gains in force (def.gains)
    CtrlView ctrl;              // what the controller shows (ctrl_observe)
    bool saturated;             // an actuator limit is active
    SimStatus status;
    char reason[1024]; // why the run stopped (status != SIM_OK)
    bool paused;
    double speed;              // requested real-time factor, or SPEED_MAX
    double rtf;                // measured real-time factor (sim s per wall s; 0 while stopped)
    double pay[4];             // payload x, z, vx, vz [m], [m/s] (any tether mode)
    Tether tether;             // taut, slack in the air, or resting on the ground
    bool landed;               // the drone sits on the ground
    bool released;             // the package has been released ...
    double package[2];         // ... and lies here [m]
    int scn_step, scn_steps;   // scenario step in progress and how many (0: no scenario)
    bool manual;               // a person has the references, not the scenario
    bool hold;                 // safety hold engaged
    bool hook_on;              // the frame hook is enabled
    long hook_frames;          // frames handed to the hook since it was enabled
    unsigned long event_count; // events since the last reset
    int nevents;               // events[0..nevents) are the latest, oldest first
    Event events[SNAP_EVENTS]; // events[i] has sequence number event_count - nevents + i
    unsigned long hist_count;  // samples since the last reset; sample k at hist[k % SNAP_HISTORY]
    HistSample hist[SNAP_HISTORY];
} Snapshot;

// called on the sim thread at each frame time; must be quick (copy and enqueue, never block)
typedef void (*FrameHookFn)(const Sim *sim, void *user);

typedef enum {
    CMD_REFERENCE, // set the references (sim_set_reference)
    CMD_GAINS,     // set one loop's gains (sim_set_gains)
    CMD_PAUSE,     // pause or resume
    CMD_STEP,      // one step while paused
    CMD_RESET,     // back to t = 0 (sim_reset)
    CMD_SPEED,     // requested real-time factor
    CMD_HOOK_ON,   // start calling a frame hook
    CMD_HOOK_OFF,  // stop calling it
    CMD_RESUME,    // give the references back to the scenario (sim_resume_scenario)
    CMD_KIND_COUNT
} SimCmdKind;

typedef struct {
    SimCmdKind kind;
    unsigned long seq; // assigned by chan_send, from 1
    union {
        Reference ref; // CMD_REFERENCE
        struct {
            Loop loop;
            PidGains g;
        } gains;      // CMD_GAINS
        bool paused;  // CMD_PAUSE
        double speed; // CMD_SPEED: 0.1..10, or SPEED_MAX
        struct {
            FrameHookFn fn;
            void *user;
            double fps; // frames per second of sim time
        } hook;         // CMD_HOOK_ON
    };
} SimCmd;

typedef struct Channel Channel;

// a new channel with an empty queue and a zeroed snapshot; NULL when out of memory.
Channel *chan_create(void);

// free the channel; no thread may use it any more.
void chan_destroy(Channel *ch);

// sim thread: the buffer to fill for the next chan_publish (never the one readers copy).
Snapshot *chan_back(Channel *ch);

// sim thread: make the back buffer the latest snapshot (a flip under the lock).
void chan_publish(Channel *ch);

// any thread: copy the latest snapshot into out.
void chan_latest(Channel *ch, Snapshot *out);

// UI thread: queue cmd and set cmd->seq. Returns 0, or -1 when the queue is full (nothing
// queued; try again later).
int chan_send(Channel *ch, SimCmd *cmd);

// sim thread: take up to max queued commands, oldest first; returns how many.
size_t chan_drain(Channel *ch, SimCmd *out, size_t max);

// sim thread: every command up to seq has been applied. A sim thread that ends marks
// everything applied (CHAN_SEQ_ALL): nothing queued will be applied after that.
void chan_applied(Channel *ch, unsigned long seq);
#define CHAN_SEQ_ALL ((unsigned long)-1)

// sim thread: sleep until a command is queued, quit is asked, or the CLOCK_MONOTONIC
// deadline passes (NULL: no deadline).
void chan_wait(Channel *ch, const struct timespec *deadline);

// any thread but the sim's: wait until the command seq has been applied (chan_applied).
void chan_wait_applied(Channel *ch, unsigned long seq);

// any thread: ask the sim thread to stop, waking it if it waits.
void chan_quit(Channel *ch);

// any thread: has quit been asked?
bool chan_quitting(Channel *ch);
