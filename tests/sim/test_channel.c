// The channel and the simulation thread with real threads (run under ThreadSanitizer in CI):
// no torn snapshot, commands kept in order, a full queue reported, pacing, pause, step,
// reset, speed and the frame hook.
#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "../harness.h"
#include "sim/channel.h"
#include "sim/simthread.h"

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void sleep_s(double s) {
    struct timespec ts = {.tv_sec = (time_t)s, .tv_nsec = (long)((s - floor(s)) * 1e9)};
    nanosleep(&ts, NULL);
}

// --- snapshots ------------------------------------------------------------------------------

#define PUBLISHES 20000

// every field the reader checks carries the publish number
static void fill(Snapshot *s, unsigned long n) {
    double v = (double)n;
    s->seq = n;
    s->t = v;
    for (int i = 0; i < ST_COUNT; i++) {
        s->s.s[i] = v;
    }
    s->q = v;
    s->event_count = n;
    for (int i = 0; i < SNAP_EVENTS; i++) {
        s->events[i].t0 = v;
    }
    for (int i = 0; i < SNAP_HISTORY; i += 7) {
        s->hist[i].t = v;
    }
    s->hist[SNAP_HISTORY - 1].t = v;
    snprintf(s->reason, sizeof s->reason, "%lu", n);
}

static atomic_ulong reader_reads; // copies the reader has made so far

static void *publisher(void *arg) {
    Channel *ch = arg;
    for (unsigned long n = 1; n <= PUBLISHES; n++) {
        if (n == PUBLISHES) {
            // the last one only once the reader has copied some while we published, so the
            // test reads concurrently however the threads are scheduled
            while (atomic_load(&reader_reads) < 2) {
                sched_yield();
            }
        }
        fill(chan_back(ch), n);
        chan_publish(ch);
    }
    return NULL;
}

static Snapshot seen; // the reader's copy

static void test_no_torn_snapshot(void) {
    Channel *ch = chan_create();
    ENSURE(ch != NULL);
    fill(chan_back(ch), 0);
    chan_publish(ch);
    pthread_t th;
    ENSURE(pthread_create(&th, NULL, publisher, ch) == 0);
    unsigned long last = 0, reads = 0, torn = 0, backwards = 0;
    atomic_store(&reader_reads, 0);
    do {
        chan_latest(ch, &seen);
        double v = (double)seen.seq;
        bool ok = seen.t == v && seen.q == v && seen.event_count == seen.seq &&
                  seen.events[SNAP_EVENTS - 1].t0 == v && seen.hist[0].t == v &&
                  seen.hist[SNAP_HISTORY - 1].t == v;
        for (int i = 0; i < ST_COUNT; i++) {
            ok = ok && seen.s.s[i] == v;
        }
        char r[32];
        snprintf(r, sizeof r, "%lu", seen.seq);
        ok = ok && strcmp(r, seen.reason) == 0;
        torn += !ok;
        backwards += seen.seq < last;
        last = seen.seq;
        reads++;
        atomic_store(&reader_reads, reads);
    } while (last < PUBLISHES);
    pthread_join(th, NULL);
    ENSURE(torn == 0);
    ENSURE(backwards == 0);
    ENSURE(reads > 1);
    chan_destroy(ch);
}

// --- commands -------------------------------------------------------------------------------

#define SENDS 20000

typedef struct {
    Channel *ch;
    atomic_long fulls;
} SendCtx;

static void *sender(void *arg) {
    SendCtx *c = arg;
    for (int i = 0; i < SENDS; i++) {
        SimCmd cmd = {.kind = CMD_REFERENCE, .ref = {.x = i, .z = -i, .l = 1}};
        while (chan_send(c->ch, &cmd) != 0) {
            atomic_fetch_add(&c->fulls, 1);
            sched_yield();
        }
    }
    return NULL;
}

static void test_order_kept(void) {
    SendCtx c = {.ch = chan_create()};
    atomic_init(&c.fulls, 0);
    pthread_t th;
    ENSURE(pthread_create(&th, NULL, sender, &c) == 0);
    SimCmd got[CHAN_QUEUE];
    int next = 0;
    unsigned long seq = 0;
    bool ordered = true;
    while (next < SENDS) {
        size_t n = chan_drain(c.ch, got, CHAN_QUEUE);
        for (size_t i = 0; i < n; i++) {
            ordered =
                ordered && got[i].ref.x == next && got[i].ref.z == -next && got[i].seq == seq + 1;
            seq = got[i].seq;
            next++;
        }
        if (n == 0) {
            sched_yield();
        }
    }
    pthread_join(th, NULL);
    ENSURE(ordered);
    ENSURE(chan_drain(c.ch, got, CHAN_QUEUE) == 0);
    chan_destroy(c.ch);
}

static void test_full_queue_reported(void) {
    Channel *ch = chan_create();
    SimCmd c = {.kind = CMD_STEP};
    for (int i = 0; i < CHAN_QUEUE; i++) {
        ENSURE(chan_send(ch, &c) == 0);
        ENSURE(c.seq == (unsigned long)i + 1);
    }
    c.seq = 0;
    ENSURE(chan_send(ch, &c) == -1);
    ENSURE(c.seq == 0); // not queued, no number
    SimCmd got[CHAN_QUEUE];
    ENSURE(chan_drain(ch, got, 10) == 10);
    ENSURE(got[0].seq == 1 && got[9].seq == 10);
    ENSURE(chan_send(ch, &c) == 0); // room again
    ENSURE(chan_drain(ch, got, CHAN_QUEUE) == CHAN_QUEUE - 10 + 1);
    ENSURE(got[CHAN_QUEUE - 10].seq == CHAN_QUEUE + 1);
    chan_destroy(ch);
}

// --- the simulation thread --------------------------------------------------------------------

static SimDef hover_def(void) {
    SimDef d = simdef_defaults();
    d.initial.s[ST_ZQ] = 5.0;
    d.ref = (Reference){.x = 0.0, .z = 5.0, .l = 1.0};
    d.initial.s[ST_L] = 1.0;
    return d;
}

static Snapshot snap;

// send c and wait until it is applied and a snapshot shows it
static void send_sync(SimThread *st, SimCmd c) {
    Channel *ch = simthread_channel(st);
    while (chan_send(ch, &c) != 0) {
        sleep_s(0.001);
    }
    chan_wait_applied(ch, c.seq);
    double end = now_s() + 5.0;
    do {
        chan_latest(ch, &snap);
        if (snap.cmd_seq >= c.seq) {
            return;
        }
        sleep_s(0.002);
    } while (now_s() < end);
}

static void test_pause_step_reset(void) {
    SimDef d = hover_def();
    char err[256];
    SimThread *st = simthread_create(&d, 1.0, true, err, sizeof err);
    ENSURE(st != NULL);
    ENSURE(simthread_start(st, err, sizeof err) == 0);
    Channel *ch = simthread_channel(st);

    // paused: time stands still
    chan_latest(ch, &snap);
    ENSURE(snap.paused);
    ENSURE_NEAR(snap.t, 0.0, 0.0);
    ENSURE_NEAR(snap.q, d.params.m_p * d.params.g, 1e-12); // hover tension
    sleep_s(0.05);
    chan_latest(ch, &snap);
    ENSURE_NEAR(snap.t, 0.0, 0.0);

    // one step: exactly dt
    send_sync(st, (SimCmd){.kind = CMD_STEP});
    ENSURE(snap.step == 1);
    ENSURE_NEAR(snap.t, d.dt, 1e-15);

    // references and gains reach the sim
    send_sync(st, (SimCmd){.kind = CMD_REFERENCE, .ref = {.x = 1.5, .z = 5.0, .l = 1.2}});
    ENSURE_NEAR(snap.ref.x, 1.5, 0.0);
    ENSURE_NEAR(snap.ref.l, 1.2, 0.0);
    PidGains g = d.gains[LOOP_Z];
    g.kp = 30.0;
    send_sync(st, (SimCmd){.kind = CMD_GAINS, .gains = {.loop = LOOP_Z, .g = g}});
    ENSURE_NEAR(snap.gains[LOOP_Z].kp, 30.0, 0.0);

    // the shield: off as defined, on and off by command; who flies in the snapshot
    ENSURE(snap.shield.can && !snap.shield.on && snap.shield.who[0] == '\0');
    send_sync(st, (SimCmd){.kind = CMD_SHIELD, .shield = true});
    ENSURE(snap.shield.on && !snap.shield.shielded);
    ENSURE_STR(snap.shield.who, "PID");
    send_sync(st, (SimCmd){.kind = CMD_SHIELD, .shield = false});
    ENSURE(!snap.shield.on);

    // running: the quad heads for the new x reference
    send_sync(st, (SimCmd){.kind = CMD_SPEED, .speed = SPEED_MAX});
    send_sync(st, (SimCmd){.kind = CMD_PAUSE, .paused = false});
    double end = now_s() + 10.0;
    do {
        sleep_s(0.01);
        chan_latest(ch, &snap);
    } while ((snap.t < 2.0 || snap.rtf == 0.0) && now_s() < end);
    ENSURE(snap.t >= 2.0);
    ENSURE(snap.s.s[ST_XQ] > 0.3);
    ENSURE(snap.rtf > 1.0);
    ENSURE(snap.hist_count > 50);
    ENSURE(snap.hist_dt == SIMTHREAD_HIST_DT);
    ENSURE_STR(snap.ctrl.name, "pid");
    ENSURE(snap.ctrl.nrows == LOOP_COUNT);

    // reset: t = 0, the config's references, the gains kept, a new epoch
    send_sync(st, (SimCmd){.kind = CMD_PAUSE, .paused = true});
    send_sync(st, (SimCmd){.kind = CMD_RESET});
    ENSURE_NEAR(snap.t, 0.0, 0.0);
    ENSURE(snap.epoch == 1);
    ENSURE_NEAR(snap.ref.x, 0.0, 0.0);
    ENSURE_NEAR(snap.gains[LOOP_Z].kp, 30.0, 0.0);
    ENSURE(snap.hist_count == 1);
    ENSURE_NEAR(snap.rtf, 0.0, 0.0);
    simthread_destroy(st);
}

// the pacing rule itself, with no clock: what is due follows speed x elapsed wall time, a
// stall is forgiven rather than caught up
static void test_pacing_rule(void) {
    const int64_t ms = 1000000, period = 1000 * ms / 60; // one tick at 60 Hz
    bool stalled = true;
    // 1x, 1 ms steps: one tick owes 16 steps, the next tick 17 more (16.67 ms a tick)
    ENSURE(simthread_due(1.0, 1e-3, 0, period, 0, period, &stalled) == 16);
    ENSURE(!stalled);
    ENSURE(simthread_due(1.0, 1e-3, 0, 2 * period, 16, period, &stalled) == 17);
    // nothing owed right at the anchor, nothing owed again once taken
    ENSURE(simthread_due(1.0, 1e-3, 5 * ms, 5 * ms, 0, period, &stalled) == 0);
    ENSURE(simthread_due(1.0, 1e-3, 0, 40 * ms, 40, period, &stalled) == 0);
    // 2x owes twice as much, 0.1x a tenth (rounded down: a step is due once it is whole)
    ENSURE(simthread_due(2.0, 1e-3, 0, 30 * ms, 0, period, &stalled) == 60);
    ENSURE(simthread_due(0.1, 1e-3, 0, 30 * ms, 0, period, &stalled) == 3);
    ENSURE(simthread_due(1.0, 1e-3, 0, 1000 * ms, 999, period, &stalled) == 1);
    // a stall of 0.6 s owes 600 steps: only one tick's worth (17) is due, and it says so
    ENSURE(simthread_due(1.0, 1e-3, 0, 600 * ms, 0, period, &stalled) == 17);
    ENSURE(stalled);
    // just within two ticks' worth plus one is still caught up
    ENSURE(simthread_due(1.0, 1e-3, 0, 35 * ms, 0, period, &stalled) == 35);
    ENSURE(!stalled);
}

// the real thread against the real clock. Only what load cannot break is asserted: the run
// never gets ahead of speed x wall time, a pause holds it exactly, a resume does not burst,
// snapshots come no faster than about 60 Hz, and it moves at all. (How fast it keeps up on a
// busy machine is not a test; BENCHMARKS.md has the dashboard's figures.)
static void test_real_time_pacing(void) {
    SimDef d = hover_def();
    char err[256];
    SimThread *st = simthread_create(&d, 1.0, false, err, sizeof err);
    ENSURE(st != NULL);
    ENSURE(simthread_start(st, err, sizeof err) == 0);
    Channel *ch = simthread_channel(st);

    // 1x: sim time never runs ahead of the wall clock (one step and one tick of slack)
    chan_latest(ch, &snap);
    double w0 = now_s(), t0 = snap.t;
    unsigned long seq0 = snap.seq;
    sleep_s(0.5);
    chan_latest(ch, &snap);
    double dw = now_s() - w0, dt = snap.t - t0;
    ENSURE(dt > 0.0);
    ENSURE(dt <= dw + 0.02);
    ENSURE(snap.rtf <= 1.15);
    // snapshots at about 60 Hz, not once per step
    ENSURE(snap.seq > seq0 && (double)(snap.seq - seq0) <= 60.0 * dw + 3.0);

    // paused for a while, then resumed: no burst to catch up
    send_sync(st, (SimCmd){.kind = CMD_PAUSE, .paused = true});
    chan_latest(ch, &snap);
    double tp = snap.t;
    sleep_s(0.3);
    chan_latest(ch, &snap);
    ENSURE_NEAR(snap.t, tp, 0.0);
    send_sync(st, (SimCmd){.kind = CMD_PAUSE, .paused = false});
    w0 = now_s();
    sleep_s(0.2);
    chan_latest(ch, &snap);
    ENSURE(snap.t - tp <= now_s() - w0 + 0.02);

    // 2x: the request is applied and never outrun
    send_sync(st, (SimCmd){.kind = CMD_SPEED, .speed = 2.0});
    chan_latest(ch, &snap);
    ENSURE_NEAR(snap.speed, 2.0, 0.0);
    w0 = now_s();
    t0 = snap.t;
    sleep_s(0.3);
    chan_latest(ch, &snap);
    ENSURE(snap.t > t0);
    ENSURE(snap.t - t0 <= 2.0 * (now_s() - w0) + 0.04);
    simthread_destroy(st);
}

// the hook's calls, made on the sim thread
typedef struct {
    atomic_int calls;
    double t[16];
    long step[16];
    const char *ctrl[16];
} HookLog;

static void hook(const Snapshot *sn, void *user) {
    HookLog *h = user;
    int n = atomic_load(&h->calls);
    if (n < 16) {
        h->t[n] = sn->t;
        h->step[n] = sn->step;
        h->ctrl[n] = sn->ctrl.name;
    }
    atomic_store(&h->calls, n + 1);
}

static void test_frame_hook(void) {
    SimDef d = hover_def();
    char err[256];
    SimThread *st = simthread_create(&d, 1.0, true, err, sizeof err);
    ENSURE(st != NULL);
    ENSURE(simthread_start(st, err, sizeof err) == 0);
    send_sync(st, (SimCmd){.kind = CMD_STEP}); // t = 1 ms when recording starts

    static HookLog h;
    atomic_init(&h.calls, 0);
    ENSURE(simthread_hook_on(st, hook, &h, 100.0) == 0); // a frame every 10 ms of sim time
    for (int i = 0; i < 25; i++) {
        send_sync(st, (SimCmd){.kind = CMD_STEP});
    }
    // frames 0, 1, 2: at the start and after 10 and 20 steps
    ENSURE(atomic_load(&h.calls) == 3);
    ENSURE_NEAR(h.t[0], 0.001, 1e-12);
    ENSURE_NEAR(h.t[1], 0.011, 1e-12);
    ENSURE_NEAR(h.t[2], 0.021, 1e-12);
    ENSURE(h.step[2] == 21);
    ENSURE_STR(h.ctrl[2], "pid");
    chan_latest(simthread_channel(st), &snap);
    ENSURE(snap.hook_on && snap.hook_frames == 3);

    // after hook_off returns the hook is never called again
    simthread_hook_off(st);
    for (int i = 0; i < 30; i++) {
        send_sync(st, (SimCmd){.kind = CMD_STEP});
    }
    ENSURE(atomic_load(&h.calls) == 3);
    ENSURE(!snap.hook_on);
    simthread_destroy(st);
}

static void test_bad_definition(void) {
    SimDef d = hover_def();
    d.control_dt = 1.5 * d.dt;
    char err[256] = "";
    ENSURE(simthread_create(&d, 1.0, false, err, sizeof err) == NULL);
    ENSURE_CONTAINS(err, "control_dt");
}

static const TestCase cases[] = {
    {"no_torn_snapshot", test_no_torn_snapshot},
    {"order_kept", test_order_kept},
    {"full_queue_reported", test_full_queue_reported},
    {"pause_step_reset", test_pause_step_reset},
    {"pacing_rule", test_pacing_rule},
    {"real_time_pacing", test_real_time_pacing},
    {"frame_hook", test_frame_hook},
    {"bad_definition", test_bad_definition},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
