#include "simthread.h"

#include "capture.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define RTF_WINDOW 30 // ticks the measured speed averages over (half a second)

struct SimThread {
    Sim sim; // owned by the thread once it runs
    Channel *chan;
    pthread_t thread;
    bool started;

    // what the UI asked for
    bool paused;
    double speed;
    unsigned long cmd_seq; // last command applied
    unsigned long epoch;   // resets so far
    unsigned long pub_seq; // snapshots published

    // pacing: steps_since_anchor steps were due speed * (now - anchor_ns) / dt from anchor_ns
    int64_t anchor_ns;
    long steps_since_anchor;
    long steps_run; // every step ever taken, for the measured speed

    // measured speed over the last RTF_WINDOW ticks
    int64_t rtf_ns[RTF_WINDOW];
    long rtf_steps[RTF_WINDOW];
    int rtf_len, rtf_pos;
    double rtf;

    // frame hook: frame k is due at the first state with hook_steps * dt >= k / hook_fps
    FrameHookFn hook;
    void *hook_user;
    double hook_fps;
    long hook_steps;
    long hook_next;
    long hook_frames;
    Snapshot hook_snap; // what the hook is handed

    SnapHistory hist; // the plots' samples

    SimTap tap;
    int64_t flushed_ns; // when tap.flush was last called

    // a replayed session (simthread_set_script)
    const TickCmd *script;
    size_t script_n, script_i;
    long script_end;
    bool script_on, script_over;
};

#define FLUSH_NS 500000000 // the tap is flushed at least this often while running [ns]

static int64_t mono_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static struct timespec ns_to_ts(int64_t ns) {
    return (struct timespec){.tv_sec = (time_t)(ns / 1000000000),
                             .tv_nsec = (long)(ns % 1000000000)};
}

static double clamp_speed(double speed) {
    if (speed == SPEED_MAX) {
        return SPEED_MAX;
    }
    return fmin(fmax(speed, 0.1), 10.0);
}

// --- what a step leaves behind --------------------------------------------------------------

// call the hook for every frame time the latest state reached
static void hook_frames(SimThread *st) {
    double t = (double)st->hook_steps * st->sim.def.dt * st->hook_fps;
    while (st->hook != NULL && t >= (double)st->hook_next - 1e-9) {
        snap_capture(&st->hook_snap, &st->sim, NULL);
        st->hook(&st->hook_snap, st->hook_user);
        st->hook_next++;
        st->hook_frames++;
    }
}

static void play_script(SimThread *st);

// one step; false when none was taken (the run stopped, or a replay reached its end)
static bool step_once(SimThread *st) {
    play_script(st);
    if (st->script_on && st->steps_run >= st->script_end) {
        st->script_over = true;
        st->paused = true; // a replay stops where the live session was quit
        return false;
    }
    if (sim_step(&st->sim) != SIM_OK) {
        return false;
    }
    st->steps_run++;
    if (st->tap.state != NULL) {
        st->tap.state(st->tap.user, &st->sim);
    }
    snap_history_step(&st->hist, &st->sim);
    if (st->hook != NULL) {
        st->hook_steps++;
        hook_frames(st);
    }
    return true;
}

// --- pacing --------------------------------------------------------------------------------

// start counting due steps afresh from now: after a pause, a speed change or a stall nothing
// is owed, so the thread never bursts to catch up
static void resync(SimThread *st, int64_t now) {
    st->anchor_ns = now;
    st->steps_since_anchor = 0;
}

static void rtf_clear(SimThread *st) {
    st->rtf_len = st->rtf_pos = 0;
    st->rtf = 0.0;
}

static void rtf_sample(SimThread *st, int64_t now) {
    st->rtf_ns[st->rtf_pos] = now;
    st->rtf_steps[st->rtf_pos] = st->steps_run;
    st->rtf_pos = (st->rtf_pos + 1) % RTF_WINDOW;
    if (st->rtf_len < RTF_WINDOW) {
        st->rtf_len++;
    }
    if (st->rtf_len < 2) {
        st->rtf = 0.0;
        return;
    }
    int oldest = (st->rtf_pos - st->rtf_len + RTF_WINDOW) % RTF_WINDOW;
    int64_t dns = now - st->rtf_ns[oldest];
    long dsteps = st->steps_run - st->rtf_steps[oldest];
    st->rtf = dns > 0 ? (double)dsteps * st->sim.def.dt / ((double)dns * 1e-9) : 0.0;
}

long simthread_due(double speed, double dt, int64_t anchor_ns, int64_t now_ns, long done,
                   int64_t period_ns, bool *stalled) {
    double owed = speed * (double)(now_ns - anchor_ns) * 1e-9 / dt;
    long due = (long)floor(owed + 1e-9) - done;
    long per_tick = (long)ceil(speed * (double)period_ns * 1e-9 / dt);
    *stalled = false;
    if (due > 2 * per_tick + 1) {
        // stalled (stopped process, slow machine): do one tick's worth, forget the rest
        due = per_tick;
        *stalled = true;
    }
    return due;
}

// the steps due at now, taken with a wall-time budget of most of one tick
static void advance(SimThread *st, int64_t now, int64_t period) {
    if (st->speed == SPEED_MAX) {
        // as fast as possible, looking up from the work once per tick
        int64_t end = now + period;
        do {
            for (int i = 0; i < 256; i++) {
                if (!step_once(st)) {
                    return;
                }
            }
        } while (mono_ns() < end);
        return;
    }
    bool drop = false;
    long due = simthread_due(st->speed, st->sim.def.dt, st->anchor_ns, now, st->steps_since_anchor,
                             period, &drop);
    int64_t budget_end = now + period * 3 / 4;
    for (long i = 0; i < due; i++) {
        if (!step_once(st)) {
            return;
        }
        st->steps_since_anchor++;
        if ((i & 63) == 63 && mono_ns() > budget_end) {
            drop = true; // the machine cannot keep this speed: run slower, not in bursts
            break;
        }
    }
    if (drop) {
        resync(st, mono_ns());
    }
}

// --- commands and snapshots ----------------------------------------------------------------

// after a reset: the events and the plots start afresh, the observer gets the new state
static void after_reset(SimThread *st) {
    st->epoch++;
    snap_history_clear(&st->hist);
    snap_history_push(&st->hist, &st->sim);
}

static void apply(SimThread *st, const SimCmd *c) {
    if (st->tap.command != NULL) {
        st->tap.command(st->tap.user, c, st->steps_run, &st->sim);
    }
    // the physics, as every replay applies it (cmd.c)
    if (cmd_apply(&st->sim, c) && st->tap.state != NULL) {
        st->tap.state(st->tap.user, &st->sim);
    }
    // what the thread itself does
    switch (c->kind) {
    case CMD_PAUSE:
        st->paused = c->paused;
        break;
    case CMD_STEP:
        if (st->paused) {
            step_once(st);
        }
        break;
    case CMD_RESET:
        after_reset(st);
        break;
    case CMD_SPEED:
        st->speed = clamp_speed(c->speed);
        resync(st, mono_ns());
        rtf_clear(st);
        break;
    case CMD_HOOK_ON:
        st->hook = c->hook.fn;
        st->hook_user = c->hook.user;
        st->hook_fps = c->hook.fps > 0.0 ? c->hook.fps : 30.0;
        st->hook_steps = st->hook_next = st->hook_frames = 0;
        hook_frames(st); // frame 0: the state at this moment
        break;
    case CMD_HOOK_OFF:
        st->hook = NULL;
        st->hook_user = NULL;
        break;
    case CMD_TAKEOVER:
        // what the session did at this tick is done (a continuation holds every command up
        // to it), then the rest of the session is dropped
        play_script(st);
        st->script_n = st->script_i;
        st->script_on = st->script_over = false;
        break;
    default:
        break;
    }
}

// the replayed session's commands due at this tick: the physics only (a pause or a speed of
// the recorded session is the viewer's to choose now)
static void play_script(SimThread *st) {
    while (st->script_on && st->script_i < st->script_n &&
           st->script[st->script_i].tick <= st->steps_run) {
        const SimCmd *c = &st->script[st->script_i++].cmd;
        if (cmd_apply(&st->sim, c) && st->tap.state != NULL) {
            st->tap.state(st->tap.user, &st->sim);
        }
        if (c->kind == CMD_RESET) {
            after_reset(st);
        }
    }
}

static void tap_flush(SimThread *st, int64_t now) {
    if (st->tap.flush != NULL) {
        st->tap.flush(st->tap.user);
    }
    st->flushed_ns = now;
}

static void apply_commands(SimThread *st) {
    SimCmd cmds[CHAN_QUEUE];
    size_t n = chan_drain(st->chan, cmds, CHAN_QUEUE);
    for (size_t i = 0; i < n; i++) {
        apply(st, &cmds[i]);
    }
    if (n > 0) {
        st->cmd_seq = cmds[n - 1].seq;
        chan_applied(st->chan, st->cmd_seq);
    }
}

static void publish(SimThread *st) {
    Snapshot *sn = chan_back(st->chan);
    snap_capture(sn, &st->sim, &st->hist);
    sn->seq = ++st->pub_seq;
    sn->epoch = st->epoch;
    sn->cmd_seq = st->cmd_seq;
    sn->paused = st->paused;
    sn->speed = st->speed;
    sn->rtf = st->rtf;
    sn->hook_on = st->hook != NULL;
    sn->hook_frames = st->hook_frames;
    sn->tick = st->steps_run;
    sn->script_on = st->script_on;
    sn->script_over = st->script_over;
    sn->script_done = st->script_i;
    chan_publish(st->chan);
}

static void sleep_until(int64_t ns) {
    struct timespec ts = ns_to_ts(ns);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
    }
}

static void *sim_main(void *arg) {
    SimThread *st = arg;
    const int64_t period = (int64_t)(1e9 / SIMTHREAD_PUBLISH_HZ);
    int64_t next = mono_ns();
    bool was_running = false;
    if (st->tap.state != NULL) {
        st->tap.state(st->tap.user, &st->sim); // the first state
    }
    st->flushed_ns = next;
    while (!chan_quitting(st->chan)) {
        // commands are applied here, between steps, and nowhere else
        apply_commands(st);
        play_script(st);
        int64_t now = mono_ns();
        bool running = !st->paused && st->sim.status == SIM_OK;
        if (!running) {
            // stopped: publish what changed, write out what is buffered, then sleep until the
            // UI asks for something
            rtf_clear(st);
            publish(st);
            tap_flush(st, now);
            was_running = false;
            chan_wait(st->chan, NULL);
            continue;
        }
        if (!was_running) {
            resync(st, now);
            rtf_clear(st);
            next = now;
            was_running = true;
        }
        advance(st, now, period);
        rtf_sample(st, mono_ns());
        publish(st);
        if (now - st->flushed_ns >= FLUSH_NS) {
            tap_flush(st, now);
        }

        // the next tick on the monotonic clock; a late tick starts the count afresh
        next += period;
        now = mono_ns();
        if (next <= now) {
            next = now + period;
        }
        sleep_until(next);
    }
    if (st->tap.end != NULL) {
        st->tap.end(st->tap.user, st->steps_run);
    }
    tap_flush(st, mono_ns());
    // nothing queued will be applied any more: release whoever waits for it
    chan_applied(st->chan, CHAN_SEQ_ALL);
    return NULL;
}

// --- lifecycle -----------------------------------------------------------------------------

SimThread *simthread_create(const SimDef *def, double speed, bool paused, char *err, size_t errsz) {
    SimThread *st = calloc(1, sizeof *st);
    if (st == NULL) {
        snprintf(err, errsz, "out of memory");
        return NULL;
    }
    if (sim_init(&st->sim, def) != 0) {
        snprintf(err, errsz, "%s", st->sim.reason);
        free(st);
        return NULL;
    }
    st->chan = chan_create();
    if (st->chan == NULL) {
        snprintf(err, errsz, "out of memory");
        free(st);
        return NULL;
    }
    st->paused = paused;
    st->speed = clamp_speed(speed);
    snap_history_init(&st->hist, SIMTHREAD_HIST_DT, def->dt);
    snap_history_push(&st->hist, &st->sim);
    publish(st);
    return st;
}

int simthread_start(SimThread *st, char *err, size_t errsz) {
    // signals go to the UI thread, which turns them into a clean exit
    sigset_t all, old;
    sigfillset(&all);
    pthread_sigmask(SIG_BLOCK, &all, &old);
    int rc = pthread_create(&st->thread, NULL, sim_main, st);
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    if (rc != 0) {
        snprintf(err, errsz, "cannot start the simulation thread: %s", strerror(rc));
        return -1;
    }
    st->started = true;
    return 0;
}

void simthread_destroy(SimThread *st) {
    if (st == NULL) {
        return;
    }
    if (st->started) {
        chan_quit(st->chan);
        pthread_join(st->thread, NULL);
        st->started = false;
    }
    chan_destroy(st->chan);
    free(st);
}

void simthread_set_tap(SimThread *st, const SimTap *tap) {
    st->tap = *tap;
}

void simthread_set_script(SimThread *st, const TickCmd *cmds, size_t n, long end) {
    st->script = cmds;
    st->script_n = n;
    st->script_i = 0;
    st->script_end = end;
    st->script_on = true;
    st->script_over = false;
    publish(st);
}

Channel *simthread_channel(SimThread *st) {
    return st->chan;
}

int simthread_hook_on(SimThread *st, FrameHookFn fn, void *user, double fps) {
    SimCmd c = {.kind = CMD_HOOK_ON, .hook = {.fn = fn, .user = user, .fps = fps}};
    return chan_send(st->chan, &c);
}

void simthread_hook_off(SimThread *st) {
    if (!st->started) {
        st->hook = NULL;
        st->hook_user = NULL;
        return;
    }
    SimCmd c = {.kind = CMD_HOOK_OFF};
    while (chan_send(st->chan, &c) != 0) {
        if (chan_quitting(st->chan)) {
            // ending anyway: it marks everything applied once it stops calling anything
            chan_wait_applied(st->chan, CHAN_SEQ_ALL);
            return;
        }
        // the queue is full: the sim drains it within a tick
        struct timespec ms = {.tv_sec = 0, .tv_nsec = 1000000};
        nanosleep(&ms, NULL);
    }
    chan_wait_applied(st->chan, c.seq);
}
