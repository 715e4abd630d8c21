// The cascade with the gains shipped in config.yaml, flying the responses the project promises,
// and the controller plumbing (period, open-loop hold, a swapped-in controller).
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "config/config.h"
#include "harness.h"

#define DEG (QT_PI / 180.0)

// the shipped config, set to hover at (0, 5) with 1 m of rope
// a small network flying the x loop: theta_ref = -0.2 clip(e_x, -1, 1) + 0.05 xdot_q
static const Net *tiny_net(void) {
    static Net *net;
    if (net == NULL) {
        char err[200] = "out of memory";
        // tanh of the first input, the second passed through a clip that never acts
        NnLayer split = {
            .kind = NN_AFFINE, .n_in = 2, .n_out = 2, .a = (double[]){1, 1}, .b = (double[]){0, 0}};
        NnLayer squash = {.kind = NN_CLIP,
                          .n_in = 2,
                          .n_out = 2,
                          .lo = (double[]){-1, -1e9},
                          .hi = (double[]){1, 1e9}};
        NnLayer out = {.kind = NN_DENSE, .n_in = 2, .n_out = 1, .w = (double[]){-0.2, 0.05}};
        net = nn_create(2);
        if (net == NULL || nn_push(net, &split, err, sizeof err) != 0 ||
            nn_push(net, &squash, err, sizeof err) != 0 ||
            nn_push(net, &out, err, sizeof err) != 0 || nn_finalize(net, err, sizeof err) != 0) {
            fprintf(stderr, "tiny_net: %s\n", err);
            abort();
        }
    }
    return net;
}

// d flies tiny_net as its outer loop
static void with_network(SimDef *d) {
    d->nn = (NnSpec){.net = tiny_net(), .nin = 2, .nout = 1};
    d->nn.in[0] = NN_SIG_EX;
    d->nn.in[1] = NN_SIG_XQD;
    d->nn.out[0] = NN_OUT_THETA_REF;
    for (int i = 0; i < 2; i++) {
        d->nn.in_scale[i] = 1.0;
    }
    d->nn.out_scale[0] = 1.0;
}

static SimDef shipped_hover(void) {
    Config cfg;
    char err[512];
    cfg_defaults(&cfg);
    if (cfg_load(&cfg, QT_SOURCE_DIR "/config.yaml", err, sizeof err) != 0 ||
        cfg_finish(&cfg, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        abort();
    }
    SimDef d = cfg.sim;
    cfg_fini(&cfg);
    d.initial = (State){{0}};
    d.initial.s[ST_ZQ] = 5.0;
    d.initial.s[ST_L] = 1.0;
    d.ref = (Reference){.x = 0.0, .z = 5.0, .l = 1.0};
    return d;
}

typedef struct {
    double settle;  // last time the condition failed [s]
    double phi_max; // largest |phi| [rad]
    double final;   // tracked value at the end
} Response;

typedef enum { TRACK_X, TRACK_Z, TRACK_L } Track;

// run d for t seconds; settle is the last time |y - ref| > band or |phi| > phi_band
static Response fly(const SimDef *d, double t, Track tr, double band, double phi_band) {
    Sim *sim = malloc(sizeof *sim);
    Response r = {0};
    if (sim == NULL || sim_init(sim, d) != 0) {
        abort();
    }
    long n = (long)llround(t / d->dt);
    for (long k = 0; k <= n; k++) {
        const double *s = sim->s.s;
        double y = tr == TRACK_X ? s[ST_XQ] - sim->ref.x
                                 : (tr == TRACK_Z ? s[ST_ZQ] - sim->ref.z : s[ST_L] - sim->ref.l);
        r.phi_max = fmax(r.phi_max, fabs(s[ST_PHI]));
        if (fabs(y) > band || fabs(s[ST_PHI]) > phi_band) {
            r.settle = sim_time(sim);
        }
        r.final = y;
        if (k < n && sim_step(sim) != SIM_OK) {
            r.settle = INFINITY;
            break;
        }
    }
    free(sim);
    return r;
}

// a 2 m step of x: within 5 cm and 2 deg for good within 6 s, |phi| never above 15 deg
static void test_x_step(void) {
    SimDef d = shipped_hover();
    d.ref.x = 2.0;
    Response r = fly(&d, 15.0, TRACK_X, 0.05, 2.0 * DEG);
    ENSURE_LT(r.settle, 6.0);
    ENSURE_LT(r.phi_max, 15.0 * DEG);
    ENSURE_NEAR(r.final, 0.0, 0.01);
    // and the mirror image
    d.ref.x = -2.0;
    Response m = fly(&d, 15.0, TRACK_X, 0.05, 2.0 * DEG);
    ENSURE_NEAR(m.settle, r.settle, 1e-9);
    ENSURE_NEAR(m.phi_max, r.phi_max, 1e-9);
}

// a 1 m step of z settles to 2 cm within 4 s, up and down
static void test_z_step(void) {
    SimDef d = shipped_hover();
    d.ref.z = 6.0;
    Response r = fly(&d, 10.0, TRACK_Z, 0.02, INFINITY);
    ENSURE_LT(r.settle, 4.0);
    d.ref.z = 4.0;
    r = fly(&d, 10.0, TRACK_Z, 0.02, INFINITY);
    ENSURE_LT(r.settle, 4.0);
}

// rope 1 m -> 2 m while hovering: within 2 cm in 4 s, |phi| under 5 deg
static void test_rope_payout(void) {
    SimDef d = shipped_hover();
    d.ref.l = 2.0;
    Response r = fly(&d, 10.0, TRACK_L, 0.02, INFINITY);
    ENSURE_LT(r.settle, 4.0);
    ENSURE_LT(r.phi_max, 5.0 * DEG);
    // and with the drone displaced at the same time, so the rope swings while paying out
    d.ref.x = 1.0;
    r = fly(&d, 10.0, TRACK_L, 0.02, INFINITY);
    ENSURE_LT(r.settle, 4.0);
}

// the cascade holds hover exactly: no drift from the feed-forward
static void test_hover_holds(void) {
    SimDef d = shipped_hover();
    Sim *sim = malloc(sizeof *sim);
    ENSURE(sim_init(sim, &d) == 0);
    for (int k = 0; k < 5000; k++) {
        ENSURE(sim_step(sim) == SIM_OK);
    }
    ENSURE_NEAR(sim->s.s[ST_ZQ], 5.0, 1e-12);
    ENSURE_NEAR(sim->s.s[ST_XQ], 0.0, 1e-12);
    ENSURE_NEAR(sim->q, d.params.m_p * d.params.g, 1e-12);
    free(sim);
}

static int calls;
static double last_t;
static State last_meas;

static void count_update(void *self, const CtrlIn *in, Input *out) {
    (void)self;
    calls++;
    last_t = in->t;
    last_meas = *in->meas;
    double t = (in->p->m_q + in->p->m_p) * in->p->g / 4.0;
    *out = (Input){{t, t, t, t + 100.0, -9.0}}; // T4 and u_l beyond the limits
}

static void count_reset(void *self) {
    (void)self;
    calls = 0;
}

// a controller plugged in through the interface runs every control_dt and is clamped
static void test_swapped_controller_and_period(void) {
    static const ControllerOps ops = {
        .name = "counter", .reset = count_reset, .update = count_update};
    SimDef d = shipped_hover();
    d.control_dt = 0.01;
    Sim *sim = malloc(sizeof *sim);
    ENSURE(sim_init(sim, &d) == 0);
    sim_set_controller(sim, (Controller){.ops = &ops});
    sim_reset(sim);
    ENSURE(calls == 1);
    for (int k = 0; k < 100; k++) {
        ENSURE(sim_step(sim) == SIM_OK);
    }
    ENSURE(calls == 11); // t = 0, 0.01, ..., 0.1
    ENSURE_NEAR(last_t, 0.1, 1e-12);
    ENSURE_NEAR(last_meas.s[ST_ZQ], sim->s.s[ST_ZQ], 0);
    ENSURE_NEAR(sim->u.u[IN_T4], d.params.thrust_max, 0);
    ENSURE_NEAR(sim->u.u[IN_UL], -d.params.winch_rate_max, 0);
    ENSURE(sim->saturated);
    ENSURE_STR(sim->ctrl.ops->name, "counter");
    free(sim);
}

// open loop: the row with the largest t <= now applies, on step boundaries
static void test_open_loop_hold(void) {
    SimDef d = shipped_hover();
    InputRow rows[3] = {
        {.t = 0.0, .u = {{5, 5, 5, 5, 0}}},
        {.t = 0.25, .u = {{4, 4, 4, 4, 0}}},
        {.t = 0.25, .u = {{6, 6, 6, 6, 0}}}, // the later of equal times wins
    };
    d.controller = CTRL_OPEN_LOOP;
    d.rows = rows;
    d.nrows = 3;
    Sim *sim = malloc(sizeof *sim);
    ENSURE(sim_init(sim, &d) == 0);
    ENSURE_STR(sim->ctrl.ops->name, "open_loop");
    for (int k = 0; k < 249; k++) {
        ENSURE(sim_step(sim) == SIM_OK);
        ENSURE_NEAR(sim->u.u[IN_T1], 5.0, 0);
    }
    ENSURE(sim_step(sim) == SIM_OK); // t = 0.25 exactly (250 * 0.001)
    ENSURE_NEAR(sim->u.u[IN_T1], 6.0, 0);
    sim_reset(sim); // back to the first row
    ENSURE_NEAR(sim->u.u[IN_T1], 5.0, 0);
    free(sim);
}

// --- the controller interface: registry, observe, copy, gains ------------------------------

// every registered controller has its name, its ops and a set-up, in registry order
static void test_registry_rows_filled(void) {
    for (int k = 0; k < CTRL_TYPE_COUNT; k++) {
        const CtrlKind *c = &ctrl_kinds[k];
        ENSURE(c->ops != NULL && c->ops->name != NULL && c->init != NULL);
        ENSURE_STR(ctrl_type_names[k], c->ops->name);
        ENSURE(c->ops->reset != NULL && c->ops->update != NULL && c->ops->copy != NULL);
    }
    ENSURE(ctrl_type_names[CTRL_TYPE_COUNT] == NULL);
    // a type outside the registry is refused, by the Sim too
    SimDef d = shipped_hover();
    CtrlStore store;
    Controller c;
    ENSURE(ctrl_make(CTRL_TYPE_COUNT, &store, &d, &c) == -1);
    d.controller = CTRL_TYPE_COUNT;
    Sim *sim = malloc(sizeof *sim);
    ENSURE(sim_init(sim, &d) == -1);
    ENSURE_CONTAINS(sim->reason, "controller");
    free(sim);
}

// the cascade shows its pitch reference and each loop's last terms, and the mixer limit
static void test_observe_cascade(void) {
    SimDef d = shipped_hover();
    d.ref = (Reference){.x = 2.0, .z = 6.0, .l = 1.5}; // steps: loops saturate, the mixer limits
    Sim *sim = malloc(sizeof *sim);
    ENSURE(sim_init(sim, &d) == 0);
    for (int k = 0; k < 200; k++) {
        ENSURE(sim_step(sim) == SIM_OK);
    }
    const Cascade *c = &sim->store.cascade;
    CtrlView v;
    ctrl_observe(&sim->ctrl, &v);
    ENSURE_STR(v.name, "pid");
    ENSURE(v.tunable && v.has_pitch_ref);
    ENSURE(v.pitch_ref == c->theta_ref && v.pitch_ref != 0.0);
    ENSURE(v.limited == c->mixer_limited);
    ENSURE(v.nrows == LOOP_COUNT);
    bool any_sat = false;
    for (int k = 0; k < LOOP_COUNT; k++) {
        const PidTerms *t = &c->loop[k].last;
        ENSURE_STR(v.row[k].label, loop_names[k]);
        ENSURE(v.row[k].unit != NULL);
        ENSURE(v.row[k].p == t->p && v.row[k].i == t->i && v.row[k].d == t->d);
        ENSURE(v.row[k].out == t->out);
        ENSURE(v.row[k].saturated == t->saturated && v.row[k].frozen == t->frozen);
        any_sat |= t->saturated;
    }
    ENSURE(any_sat);
    ENSURE(v.row[LOOP_Z].p != 0.0);
    free(sim);
}

// open loop has no loops to show and takes no gains; sim_set_gains keeps them in def only
static void test_observe_open_loop_and_gains(void) {
    SimDef d = shipped_hover();
    InputRow rows[1] = {{.t = 0.0, .u = {{5, 5, 5, 5, 0}}}};
    d.controller = CTRL_OPEN_LOOP;
    d.rows = rows;
    d.nrows = 1;
    Sim *sim = malloc(sizeof *sim);
    ENSURE(sim_init(sim, &d) == 0);
    CtrlView v;
    ctrl_observe(&sim->ctrl, &v);
    ENSURE_STR(v.name, "open_loop");
    ENSURE(!v.tunable && !v.has_pitch_ref && !v.limited && v.nrows == 0);
    ENSURE(v.pitch_ref == 0.0);
    PidGains g = d.gains[LOOP_X];
    g.kp = 0.5;
    sim_set_gains(sim, LOOP_X, &g);
    ENSURE(sim->def.gains[LOOP_X].kp == 0.5);
    ENSURE(sim->store.openloop.n == 1); // the open loop's data untouched
    // the cascade gets the gains through the controller, kept across a reset
    d = shipped_hover();
    ENSURE(sim_init(sim, &d) == 0);
    sim_set_gains(sim, LOOP_X, &g);
    ENSURE(sim->store.cascade.loop[LOOP_X].g.kp == 0.5);
    sim_reset(sim);
    ENSURE(sim->store.cascade.loop[LOOP_X].g.kp == 0.5);
    free(sim);
}

// the k-th of a made-up sequence of measurements around hover, with references away from it
static void made_up_input(int k, State *s, Reference *ref, double *t) {
    *s = (State){{0}};
    s->s[ST_XQ] = 0.3 * sin(0.05 * k);
    s->s[ST_ZQ] = 5.0 + 0.2 * cos(0.07 * k);
    s->s[ST_TH] = 0.1 * sin(0.11 * k);
    s->s[ST_XQD] = 0.2 * cos(0.05 * k);
    s->s[ST_THD] = 0.3 * cos(0.11 * k);
    s->s[ST_L] = 1.0 + 0.1 * sin(0.03 * k);
    s->s[ST_PHI] = 0.2 * sin(0.13 * k);
    s->s[ST_PHID] = 0.1 * cos(0.13 * k);
    *ref = (Reference){.x = 1.0, .z = 5.5, .l = 1.2};
    *t = 0.001 * k;
}

static void update_at(const Controller *c, const Params *p, int k, Input *out) {
    State s;
    Reference ref;
    double t;
    made_up_input(k, &s, &ref, &t);
    CtrlIn in = {.t = t, .dt = 0.001, .p = p, .meas = &s, .ref = &ref};
    c->ops->update(c->self, &in, out);
}

static bool same_input(const Input *a, const Input *b) {
    return memcmp(a, b, sizeof *a) == 0;
}

// a copy flown elsewhere leaves the original alone, and a copy goes on exactly as it would
static void test_copy_flies_apart(void) {
    InputRow rows[3] = {
        {.t = 0.0, .u = {{5, 5, 5, 5, 0}}},
        {.t = 0.2, .u = {{4, 6, 4, 6, 0.1}}},
        {.t = 0.4, .u = {{6, 4, 6, 4, -0.1}}},
    };
    for (int type = 0; type < CTRL_TYPE_COUNT; type++) {
        SimDef d = shipped_hover();
        d.controller = (ControllerType)type;
        d.rows = rows;
        d.nrows = 3;
        if (type == CTRL_NN) {
            with_network(&d);
        }
        static CtrlStore s_orig, s_twin, s_copy;
        Controller orig, twin, copy;
        ENSURE(ctrl_make(d.controller, &s_orig, &d, &orig) == 0);
        ENSURE(ctrl_make(d.controller, &s_twin, &d, &twin) == 0);
        ENSURE(ctrl_make(d.controller, &s_copy, &d, &copy) == 0);
        // the original and its twin fly the same 300 updates: they hold the same state
        Input uo, ut, uc;
        for (int k = 0; k < 300; k++) {
            update_at(&orig, &d.params, k, &uo);
            update_at(&twin, &d.params, k, &ut);
        }
        // a copy flies 200 updates of other inputs (a look-ahead)
        ENSURE(ctrl_copy(&copy, &orig) == 0);
        for (int k = 1000; k < 1200; k++) {
            update_at(&copy, &d.params, k, &uc);
        }
        // the original's next outputs are those of the twin that was never copied
        for (int k = 300; k < 400; k++) {
            update_at(&orig, &d.params, k, &uo);
            update_at(&twin, &d.params, k, &ut);
            ENSURE(same_input(&uo, &ut));
        }
        // a fresh copy goes on exactly as the original does
        ENSURE(ctrl_copy(&copy, &orig) == 0);
        bool all_same = true;
        for (int k = 400; k < 700; k++) {
            update_at(&orig, &d.params, k, &uo);
            update_at(&copy, &d.params, k, &uc);
            all_same &= same_input(&uo, &uc);
        }
        ENSURE(all_same);
        // and the look-ahead did move the copy away from the original (the test can fail)
        if (type == CTRL_PID || type == CTRL_NN) {
            ENSURE(ctrl_copy(&copy, &orig) == 0);
            update_at(&copy, &d.params, 5000, &uc);
            update_at(&orig, &d.params, 700, &uo);
            ENSURE(!same_input(&uo, &uc));
        }
        // copying between different controllers is refused
        Controller other;
        static CtrlStore s_other;
        ENSURE(ctrl_make((ControllerType)((type + 1) % CTRL_TYPE_COUNT), &s_other, &d, &other) ==
               0);
        ENSURE(ctrl_copy(&other, &orig) == -1);
    }
}

// a Sim paused at each due update and resumed at once flies the very run of one never paused
// (noise, delays and the scenario's order of operations included); an external source's
// outputs are what the cascade flies
static void test_pause_resume_and_external(void) {
    SimDef d = shipped_hover();
    d.ref.x = 2.0;
    d.control_dt = 0.002;
    d.disturb.noise[ST_PHI] = 0.01;
    d.disturb.noise_q = 0.1;
    d.disturb.sensor_delay = 0.003;
    Sim *a = malloc(sizeof *a), *b = malloc(sizeof *b);
    ENSURE(sim_init(a, &d) == 0 && sim_init(b, &d) == 0);
    b->pause_control = true;
    sim_reset(b);
    ENSURE(b->paused);
    long pauses = 0;
    for (int k = 0; k < 3000; k++) {
        if (b->paused) {
            pauses++;
            ENSURE(sim_resume(b) == SIM_OK && !b->paused);
        }
        ENSURE(sim_step(a) == SIM_OK);
        ENSURE(sim_step(b) == SIM_OK);
    }
    ENSURE(pauses == 1500 && b->paused);
    sim_resume(b); // the last state's update and tension
    ENSURE(memcmp(a->x, b->x, sizeof a->x) == 0);
    ENSURE(memcmp(&a->meas, &b->meas, sizeof a->meas) == 0);
    ENSURE(a->q == b->q && a->meas_q == b->meas_q);

    // the network's outputs given from outside: theta_ref held at 0.1, every second update
    d.controller = CTRL_NN;
    d.nn = (NnSpec){.nin = 1,
                    .nout = 1,
                    .in = {NN_SIG_PHI},
                    .in_offset = {0.0},
                    .in_scale = {2.0},
                    .out = {NN_OUT_THETA_REF},
                    .out_offset = {0.05},
                    .out_scale = {0.5},
                    .period = 0.004,
                    .external = true};
    ENSURE(sim_init(b, &d) == 0);
    b->pause_control = true;
    sim_reset(b);
    NnCtrl *n = &b->store.nn;
    double y = 0.1, obs[1], sig[1];
    for (int k = 0; k < 200; k++) {
        if (b->paused) {
            CtrlIn in = sim_control_in(b);
            nnctrl_inputs(&b->def.nn, &in, sig, obs);
            ENSURE(obs[0] == b->meas.s[ST_PHI] / 2.0);
            if (nnctrl_due(n)) {
                nnctrl_give(n, &y);
            }
            sim_resume(b);
            ENSURE(n->y[0] == y && n->cascade.theta_ref == 0.05 + 0.5 * y);
        }
        ENSURE(sim_step(b) == SIM_OK);
    }
    free(a);
    free(b);
}

static const TestCase cases[] = {
    {"x_step", test_x_step},
    {"z_step", test_z_step},
    {"rope_payout", test_rope_payout},
    {"hover_holds", test_hover_holds},
    {"swapped_controller_and_period", test_swapped_controller_and_period},
    {"open_loop_hold", test_open_loop_hold},
    {"registry_rows_filled", test_registry_rows_filled},
    {"observe_cascade", test_observe_cascade},
    {"observe_open_loop_and_gains", test_observe_open_loop_and_gains},
    {"copy_flies_apart", test_copy_flies_apart},
    {"pause_resume_and_external", test_pause_resume_and_external},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
