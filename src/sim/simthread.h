// The real-time simulation thread: owns a Sim, steps it paced against CLOCK_MONOTONIC at a
// requested speed (0.1x..10x or as fast as possible), applies the UI's commands between steps,
// publishes a Snapshot about 60 times a second and calls an optional frame hook at fixed
// intervals of simulation time (live recording).
#pragma once

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "channel.h"
#include "cmd.h"
#include "core/sim.h"

#define SIMTHREAD_PUBLISH_HZ 60.0         // snapshots per wall second while running
#define SIMTHREAD_HIST_DT    SNAP_HIST_DT // plot sample interval [s of sim time]

typedef struct SimThread SimThread;

// set up a simulation of def at real-time factor speed (0.1..10 or SPEED_MAX), paused or not,
// and publish its first snapshot. Returns NULL with a message in err when def cannot be run
// or memory is short. The thread does not run until simthread_start.
SimThread *simthread_create(const SimDef *def, double speed, bool paused, char *err, size_t errsz);

// what the thread tells an observer (a session recorder, a telemetry writer), on the sim
// thread; each may be NULL. tick counts the steps since the thread started, on through resets.
typedef struct {
    // a command is about to be applied at tick; sim is the state before it
    void (*command)(void *user, const SimCmd *c, long tick, const Sim *sim);
    // a new state: the first one, after every step, after every reset
    void (*state)(void *user, const Sim *sim);
    // write out what is buffered: about once a second of wall time while running, before the
    // thread sleeps with nothing to do, and at its end
    void (*flush)(void *user);
    // the thread ends at tick (called before the last flush)
    void (*end)(void *user, long tick);
    void *user;
} SimTap;

// before simthread_start: tell tap (copied) what the thread does
void simthread_set_tap(SimThread *st, const SimTap *tap);

// before simthread_start: play the n commands of a recorded session (sorted by tick; the
// caller's, they outlive the thread) as the ticks come, then pause at end. Only the commands
// that change the physics are applied from it; a CMD_TAKEOVER drops the rest.
void simthread_set_script(SimThread *st, const TickCmd *cmds, size_t n, long end);

// start the thread (signals are blocked in it, so they reach the caller's thread). Returns 0,
// or -1 with a message in err.
int simthread_start(SimThread *st, char *err, size_t errsz);

// stop the thread if it runs, wait for it and free everything. Call from the creating thread.
void simthread_destroy(SimThread *st);

// the channel to the UI (owned by st).
Channel *simthread_channel(SimThread *st);

// any thread but the sim's: start calling fn(sim, user) on the sim thread at every 1/fps of
// simulation time from now (the first call is for the state at the moment the command is
// applied). Returns 0, or -1 when the command queue is full.
int simthread_hook_on(SimThread *st, FrameHookFn fn, void *user, double fps);

// any thread but the sim's: stop calling the hook; when this returns, the hook is not running
// and will not be called again.
void simthread_hook_off(SimThread *st);

// the pacing rule, pure (the thread calls it every tick): how many steps of dt [s] are due at
// now_ns for a run at speed (> 0) counted from anchor_ns, with done steps taken since. A tick
// of period_ns takes at most about one tick's worth; when more than two ticks' worth is owed
// (a stopped process, a slow machine) only one tick's worth is due and *stalled is set, so
// the caller starts counting afresh rather than bursting to catch up.
long simthread_due(double speed, double dt, int64_t anchor_ns, int64_t now_ns, long done,
                   int64_t period_ns, bool *stalled);
