// The one capture of a Sim that every viewer reads: what snap_capture copies, the present
// sample, the latest events and the live plot history with its interval.
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../harness.h"
#include "sim/capture.h"

// a step of x and rope length from hover: the loops work, the payload swings
static SimDef moving_def(void) {
    SimDef d = simdef_defaults();
    d.initial.s[ST_ZQ] = 5.0;
    d.initial.s[ST_L] = 1.0;
    d.ref = (Reference){.x = 2.0, .z = 6.0, .l = 1.5};
    return d;
}

// the snapshot holds the Sim's state, the controller's view and the latest events
static void test_capture_copies_the_sim(void) {
    SimDef d = moving_def();
    Sim *sim = malloc(sizeof *sim);
    Snapshot *sn = calloc(1, sizeof *sn);
    ENSURE(sim && sn && sim_init(sim, &d) == 0);
    for (int k = 0; k < 700; k++) {
        ENSURE(sim_step(sim) == SIM_OK);
    }
    sn->seq = 7; // the thread's fields are left alone
    snap_capture(sn, sim, NULL);
    ENSURE(sn->seq == 7);
    ENSURE(sn->step == 700 && sn->t == sim_time(sim) && sn->dt == d.dt);
    ENSURE(memcmp(&sn->s, &sim->s, sizeof sn->s) == 0);
    ENSURE(memcmp(&sn->u, &sim->u, sizeof sn->u) == 0);
    ENSURE(sn->q == sim->q && sn->ref.x == 2.0 && sn->ref0.l == 1.5);
    ENSURE(sn->gains[LOOP_Z].kp == d.gains[LOOP_Z].kp);
    double p[2], v[2];
    sim_payload(sim, p, v);
    ENSURE(sn->pay[0] == p[0] && sn->pay[1] == p[1] && sn->pay[3] == v[1]);
    // the controller, through its view
    ENSURE_STR(sn->ctrl.name, "pid");
    ENSURE(sn->ctrl.pitch_ref == sim->store.cascade.theta_ref);
    ENSURE(sn->ctrl.row[LOOP_X].out == sim->store.cascade.loop[LOOP_X].last.out);
    // the present as one sample
    ENSURE(sn->now.t == sn->t);
    ENSURE(sn->now.x == (float)sim->s.s[ST_XQ] && sn->now.l_ref == 1.5f);
    ENSURE(sn->now.theta_ref == (float)sn->ctrl.pitch_ref);
    ENSURE(sn->now.xp == (float)p[0] && sn->now.zp == (float)p[1]);
    ENSURE(sn->now.q == (float)sim->q && sn->now.phi == (float)sim->s.s[ST_PHI]);
    // the events, oldest first, ending with the latest
    ENSURE(sim->log.count > 0);
    ENSURE(sn->event_count == sim->log.count);
    ENSURE(sn->nevents == (int)(sim->log.count < SNAP_EVENTS ? sim->log.count : SNAP_EVENTS));
    const Event *last = sim_event(sim, sim->log.count - 1);
    ENSURE(sn->events[sn->nevents - 1].kind == last->kind);
    ENSURE(sn->events[sn->nevents - 1].t0 == last->t0);
    // no history given: none carried
    ENSURE(sn->hist_count == 0 && sn->hist_dt == 0.0);
    free(sn);
    free(sim);
}

// the history samples every interval of sim time, and the snapshot carries it and its interval
static void test_history_interval(void) {
    SimDef d = moving_def();
    Sim *sim = malloc(sizeof *sim);
    SnapHistory *h = malloc(sizeof *h);
    Snapshot *sn = calloc(1, sizeof *sn);
    ENSURE(sim && h && sn && sim_init(sim, &d) == 0);
    snap_history_init(h, SNAP_HIST_DT, d.dt);
    ENSURE(h->every == 20);
    snap_history_push(h, sim); // t = 0
    for (int k = 0; k < 1000; k++) {
        ENSURE(sim_step(sim) == SIM_OK);
        snap_history_step(h, sim);
    }
    ENSURE(h->count == 51); // t = 0, 0.02, ..., 1.0
    snap_capture(sn, sim, h);
    ENSURE(sn->hist_dt == SNAP_HIST_DT);
    ENSURE(sn->hist_count == 51);
    const HistSample *newest = &sn->hist[(sn->hist_count - 1) % SNAP_HISTORY];
    ENSURE_NEAR(newest->t, 1.0, 1e-12);
    ENSURE(memcmp(newest, &sn->now, sizeof *newest) == 0);
    ENSURE_NEAR(sn->hist[1].t, 0.02, 1e-12);
    // a step coarser than the interval samples every step
    snap_history_init(h, SNAP_HIST_DT, 0.05);
    ENSURE(h->every == 1);
    snap_history_clear(h);
    ENSURE(h->count == 0);
    free(sn);
    free(h);
    free(sim);
}

// the world a viewer sees: the wind a snapshot shows at t is the wind of the step from t
// (mean + gust + turbulence), and the gust in force with its peak and time left
static void test_capture_shows_the_world(void) {
    SimDef d = moving_def();
    d.disturb.wind[0] = 2.0;
    d.disturb.turb_sigma = 0.5;
    d.disturb.turb_tau = 1.0;
    d.disturb.gusts[0] = (Gust){.t0 = 1.0, .duration = 2.0, .vx = 6.0, .vz = -1.0};
    d.disturb.gusts[1] = (Gust){.t0 = 5.0, .duration = 1.0, .vx = -3.0, .vz = 0.0};
    d.disturb.ngusts = 2;
    d.disturb.sensor_delay = 0.02;
    d.disturb.noise_q = 0.1;
    Sim *sim = malloc(sizeof *sim), *twin = malloc(sizeof *twin);
    Snapshot *sn = calloc(1, sizeof *sn);
    ENSURE(sim && twin && sn && sim_init(sim, &d) == 0 && sim_init(twin, &d) == 0);
    int gust_seen = 0;
    long steps = (long)ceil(4.0 / d.dt);
    for (long k = 0; k < steps; k++) {
        snap_capture(sn, sim, NULL);
        ENSURE(sn->world.windy && sn->world.ngusts == 2 && sn->world.noise);
        ENSURE(sn->world.sensor_delay == 0.02 && sn->world.rotor_tau == 0.0);
        ENSURE(sn->world.wind[0] == sim->wind[0] && sn->world.wind[1] == sim->wind[1]);
        ENSURE(sn->now.wx == (float)sim->wind[0] && sn->now.wz == (float)sim->wind[1]);
        ENSURE(sim_step(sim) == SIM_OK);
        double t = sn->t;
        if (t >= 1.0 && t <= 3.0) {
            gust_seen++;
            ENSURE(sn->world.gust == 0 && sn->world.gust_peak[0] == 6.0);
            // the 1 - cos bump over the mean, within the turbulence (a few sigma)
            double bump = 6.0 * 0.5 * (1.0 - cos(2.0 * QT_PI * (t - 1.0) / 2.0));
            ENSURE(fabs(sn->world.wind[0] - 2.0 - bump) < 2.5);
            ENSURE_NEAR(sn->world.gust_left, 3.0 - t, 1e-9);
            ENSURE(sn->world.gust_next == 5.0);
        } else if (t < 1.0) {
            ENSURE(sn->world.gust == -1 && sn->world.gust_next == 1.0);
        }
        // looking does not change the run: the twin, never captured, flies the same
        ENSURE(sim_step(twin) == SIM_OK);
        ENSURE(memcmp(&twin->s, &sim->s, sizeof twin->s) == 0);
    }
    ENSURE(gust_seen > 100);
    // calm air: nothing to show
    SimDef calm = moving_def();
    ENSURE(sim_init(sim, &calm) == 0);
    snap_capture(sn, sim, NULL);
    ENSURE(!sn->world.windy && sn->world.gust == -1 && sn->world.gust_next < 0.0);
    ENSURE(sn->world.wind[0] == 0.0 && sn->world.wind[1] == 0.0 && !sn->world.noise);
    free(sn);
    free(sim);
    free(twin);
}

static const TestCase cases[] = {
    {"capture_copies_the_sim", test_capture_copies_the_sim},
    {"capture_shows_the_world", test_capture_shows_the_world},
    {"history_interval", test_history_interval},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
