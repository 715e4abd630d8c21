// The cascade with the gains shipped in config.yaml, flying the responses the project promises,
// and the controller plumbing (period, open-loop hold, a swapped-in controller).
#include <math.h>
#include <stdlib.h>

#include "config/config.h"
#include "harness.h"

#define DEG (QT_PI / 180.0)

// the shipped config, set to hover at (0, 5) with 1 m of rope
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

static const TestCase cases[] = {
    {"x_step", test_x_step},
    {"z_step", test_z_step},
    {"rope_payout", test_rope_payout},
    {"hover_holds", test_hover_holds},
    {"swapped_controller_and_period", test_swapped_controller_and_period},
    {"open_loop_hold", test_open_loop_hold},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
