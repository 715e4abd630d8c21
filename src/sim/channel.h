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

#include "core/types.h"
#include "snapshot.h"

#define CHAN_QUEUE 64 // commands waiting at most

// requested speed meaning "as fast as possible"
#define SPEED_MAX 0.0

// called on the sim thread at each frame time with the Sim's snapshot of that moment (without
// the plot history); must be quick (copy and enqueue, never block)
typedef void (*FrameHookFn)(const Snapshot *snap, void *user);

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
    CMD_NETWORK,   // the network flies, or the PID cascade (sim_set_network)
    CMD_SHIELD,    // the runtime shield watches, or not (sim_set_shield)
    CMD_SAVED,     // a mark: the gains were saved into the config file
    CMD_TAKEOVER,  // a replay's script ends here: the rest is dropped, the user flies on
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
        bool network; // CMD_NETWORK: the network flies (false: the PID cascade)
        bool shield;  // CMD_SHIELD: the shield watches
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
