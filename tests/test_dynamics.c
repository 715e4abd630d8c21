// The model against first principles and the invariants of PHYSICS.md.
#include <math.h>
#include <string.h>

#include "config/config.h"
#include "core/dynamics.h"
#include "core/rk4.h"
#include "core/sim.h"
#include "harness.h"

static Params params(void) {
    return simdef_defaults().params;
}

static Input thrusts(double t1, double t2, double t3, double t4, double ul) {
    return (Input){{t1, t2, t3, t4, ul}};
}

static Input hover_input(const Params *p) {
    double t = (p->m_q + p->m_p) * p->g / 4.0;
    return thrusts(t, t, t, t, 0.0);
}

// integrate the bare model with a held input (no controller, no limits)
static void integrate(const Params *p, State *s, const Input *u, double dt, long steps) {
    DynConst c = dyn_const(p);
    DynCtx ctx = {.p = p, .c = &c, .u = u, .q_frozen = 0.0};
    for (long k = 0; k < steps; k++) {
        State k1;
        dyn_derivs(&ctx, s, &k1);
        rk4_step(dyn_derivs_rk4, &ctx, s->s, k1.s, ST_COUNT, dt);
    }
}

static State derivs(const Params *p, const State *s, const Input *u, double *q) {
    DynConst c = dyn_const(p);
    DynCtx ctx = {.p = p, .c = &c, .u = u, .q_frozen = 0.0};
    State ds;
    double qq = dyn_derivs(&ctx, s, &ds);
    if (q) {
        *q = qq;
    }
    return ds;
}

// a state with everything moving
static State busy_state(void) {
    State s = {{0.3, 4.0, 0.2, 0.7, -0.4, 0.5, 1.3, 0.4, 0.25, -0.8}};
    return s;
}

// Newton's laws for both bodies hold for the derivative the model returns (seed §2.6 a, c)
static void test_newton_both_bodies(void) {
    Params p = params();
    State s = busy_state();
    Input u = thrusts(3.0, 3.5, 6.0, 5.5, 0.4);
    double q;
    State ds = derivs(&p, &s, &u, &q);
    double th = s.s[ST_TH], phi = s.s[ST_PHI];
    double ux = sin(phi), uz = -cos(phi), tx = cos(phi), tz = sin(phi);
    double T = 18.0;
    double ax = ds.s[ST_XQD], az = ds.s[ST_ZQD];
    // quad: m_q a_q = T b_z + Q u - m_q g e_z
    ENSURE_NEAR(p.m_q * ax, -T * sin(th) + q * ux, 1e-12);
    ENSURE_NEAR(p.m_q * az, T * cos(th) + q * uz - p.m_q * p.g, 1e-12);
    // payload: p'' = a_q + (l'' - l phi'^2) u + (2 l' phi' + l phi'') t = -g e_z - Q u / m_p
    double l = s.s[ST_L], ld = s.s[ST_LD], phid = s.s[ST_PHID];
    double ldd = ds.s[ST_LD], phidd = ds.s[ST_PHID];
    double rad = ldd - l * phid * phid, tan_ = 2 * ld * phid + l * phidd;
    double px = ax + rad * ux + tan_ * tx, pz = az + rad * uz + tan_ * tz;
    ENSURE_NEAR(p.m_p * px, -q * ux, 1e-12);
    ENSURE_NEAR(p.m_p * pz, -p.m_p * p.g - q * uz, 1e-12);
    // winch and pitch
    ENSURE_NEAR(ldd, p.winch_omega * (0.4 - ld), 1e-12);
    ENSURE_NEAR(ds.s[ST_THD], p.d * ((6.0 + 5.5) - (3.0 + 3.5)) / p.I_q, 1e-12);
}

// invariant 1: hover stays put, Q = m_p g
static void test_hover(void) {
    Params p = params();
    State s = {{0}};
    s.s[ST_ZQ] = 5.0;
    s.s[ST_L] = 1.0;
    State s0 = s;
    Input u = hover_input(&p);
    double q;
    derivs(&p, &s, &u, &q);
    ENSURE_NEAR(q, p.m_p * p.g, 4e-15);
    integrate(&p, &s, &u, 1e-3, 20000);
    for (int i = 0; i < ST_COUNT; i++) {
        ENSURE_NEAR(s.s[i], s0.s[i], 1e-12);
    }
    derivs(&p, &s, &u, &q);
    ENSURE_NEAR(q, p.m_p * p.g, 4e-15);
}

// invariant 2: zero thrust, the centre of mass falls freely whatever the winch and swing do
static void test_free_fall(void) {
    Params p = params();
    State s = busy_state();
    Input u = thrusts(0, 0, 0, 0, -0.3);
    double c0[2], v0[2], pos[2], vel[2];
    dyn_com(&p, &s, c0);
    dyn_payload(&s, pos, vel);
    double m = p.m_q + p.m_p;
    v0[0] = (p.m_q * s.s[ST_XQD] + p.m_p * vel[0]) / m;
    v0[1] = (p.m_q * s.s[ST_ZQD] + p.m_p * vel[1]) / m;
    double h0 = s.s[ST_L] * s.s[ST_L] * s.s[ST_PHID];
    double dt = 1e-3, tend = 1.0;
    integrate(&p, &s, &u, dt, 1000);
    double c[2];
    dyn_com(&p, &s, c);
    ENSURE_NEAR(c[0], c0[0] + v0[0] * tend, 1e-10);
    ENSURE_NEAR(c[1], c0[1] + v0[1] * tend - 0.5 * p.g * tend * tend, 1e-10);
    // l^2 phi' conserved
    ENSURE_NEAR(s.s[ST_L] * s.s[ST_L] * s.s[ST_PHID], h0, 1e-10);
    // Q = mu (l phi'^2 - l'')
    double q;
    State ds = derivs(&p, &s, &u, &q);
    double mu = p.m_q * p.m_p / (p.m_q + p.m_p);
    ENSURE_NEAR(q, mu * (s.s[ST_L] * s.s[ST_PHID] * s.s[ST_PHID] - ds.s[ST_LD]), 1e-12);
}

// invariant 3: vertical thrust only conserves horizontal momentum and E - T z_q (fixed rope)
static void test_vertical_thrust_momentum_energy(void) {
    Params p = params();
    State s = {{0}};
    s.s[ST_ZQ] = 3.0;
    s.s[ST_L] = 1.2;
    s.s[ST_PHI] = 0.6;
    s.s[ST_PHID] = 0.5;
    s.s[ST_XQD] = 0.3;
    double T = 21.0;
    Input u = thrusts(T / 4, T / 4, T / 4, T / 4, 0.0);
    double px0 = dyn_momentum_x(&p, &s);
    double e0 = dyn_energy(&p, &s) - T * s.s[ST_ZQ];
    integrate(&p, &s, &u, 1e-3, 5000);
    ENSURE_NEAR(dyn_momentum_x(&p, &s), px0, 1e-12);
    ENSURE_NEAR(dyn_energy(&p, &s) - T * s.s[ST_ZQ], e0, 1e-9 * fabs(e0));
    ENSURE_NEAR(s.s[ST_L], 1.2, 1e-15);
}

// complete elliptic integral of the first kind K(m), by the arithmetic-geometric mean
static double ellipk(double m) {
    double a = 1.0, b = sqrt(1.0 - m);
    for (int i = 0; i < 40 && fabs(a - b) > 1e-17; i++) {
        double an = 0.5 * (a + b);
        b = sqrt(a * b);
        a = an;
    }
    return QT_PI / (2.0 * a);
}

// invariant 4: with hover thrust the swing is a pendulum in g_eff = g (1 + m_p/m_q)
static void test_pendulum_period(void) {
    Params p = params();
    double l = 1.0, phi0 = 0.3;
    double geff = p.g * (1.0 + p.m_p / p.m_q);
    double expect = 4.0 * sqrt(l / geff) * ellipk(sin(phi0 / 2) * sin(phi0 / 2));
    ENSURE_NEAR(expect, 1.74713, 5e-6); // the figure PHYSICS.md gives
    State s = {{0}};
    s.s[ST_ZQ] = 10.0;
    s.s[ST_L] = l;
    s.s[ST_PHI] = phi0;
    Input u = hover_input(&p);
    // times phi' crosses zero from above (turning points at +phi0), by cubic Hermite
    // interpolation of phi' over the step
    double dt = 1e-3, t = 0.0, crossings[4];
    int nc = 0;
    DynConst c = dyn_const(&p);
    DynCtx ctx = {.p = &p, .c = &c, .u = &u};
    State prev = s, dprev = derivs(&p, &s, &u, NULL);
    for (long k = 0; k < 20000 && nc < 4; k++) {
        rk4_step(dyn_derivs_rk4, &ctx, s.s, dprev.s, ST_COUNT, dt);
        State ds = derivs(&p, &s, &u, NULL);
        double w0 = prev.s[ST_PHID], w1 = s.s[ST_PHID];
        if (k > 0 && ((w0 > 0 && w1 <= 0) || (w0 < 0 && w1 >= 0))) {
            // Hermite on [0,1] with slopes phi'' * dt; solve by bisection
            double a0 = dprev.s[ST_PHID] * dt, a1 = ds.s[ST_PHID] * dt;
            double lo = 0, hi = 1;
            for (int it = 0; it < 60; it++) {
                double x = 0.5 * (lo + hi), x2 = x * x, x3 = x2 * x;
                double h = (2 * x3 - 3 * x2 + 1) * w0 + (x3 - 2 * x2 + x) * a0 +
                           (-2 * x3 + 3 * x2) * w1 + (x3 - x2) * a1;
                if ((h > 0) == (w0 > 0)) {
                    lo = x;
                } else {
                    hi = x;
                }
            }
            crossings[nc++] = t + 0.5 * (lo + hi) * dt;
        }
        t += dt;
        prev = s;
        dprev = ds;
    }
    ENSURE(nc == 4);
    // two turning points a period apart
    ENSURE_NEAR(crossings[2] - crossings[0], expect, 1e-6);
    ENSURE_NEAR(crossings[3] - crossings[1], expect, 1e-6);
}

// invariant 5: mirroring x mirrors the trajectory exactly
static void test_mirror_symmetry(void) {
    Params p = params();
    State a = busy_state(), b = a;
    b.s[ST_XQ] = -a.s[ST_XQ];
    b.s[ST_XQD] = -a.s[ST_XQD];
    b.s[ST_TH] = -a.s[ST_TH];
    b.s[ST_THD] = -a.s[ST_THD];
    b.s[ST_PHI] = -a.s[ST_PHI];
    b.s[ST_PHID] = -a.s[ST_PHID];
    Input ua = thrusts(3.0, 3.5, 6.0, 5.5, 0.4);
    Input ub = thrusts(6.0, 5.5, 3.0, 3.5, 0.4); // the rotor pairs swap sides
    integrate(&p, &a, &ua, 1e-3, 2000);
    integrate(&p, &b, &ub, 1e-3, 2000);
    static const int odd[] = {ST_XQ, ST_XQD, ST_TH, ST_THD, ST_PHI, ST_PHID};
    static const int even[] = {ST_ZQ, ST_ZQD, ST_L, ST_LD};
    for (size_t i = 0; i < 6; i++) {
        ENSURE_NEAR(b.s[odd[i]], -a.s[odd[i]], 1e-12 * (1 + fabs(a.s[odd[i]])));
    }
    for (size_t i = 0; i < 4; i++) {
        ENSURE_NEAR(b.s[even[i]], a.s[even[i]], 1e-12 * (1 + fabs(a.s[even[i]])));
    }
}

// invariant 6: global error of RK4 falls 16x when dt halves
static void test_rk4_fourth_order(void) {
    Params p = params();
    Input u = thrusts(4.5, 4.5, 5.5, 5.5, 0.3);
    double tend = 1.0;
    State ref = busy_state();
    integrate(&p, &ref, &u, tend / 8192, 8192);
    double err[3];
    long n[3] = {50, 100, 200};
    for (int k = 0; k < 3; k++) {
        State s = busy_state();
        integrate(&p, &s, &u, tend / (double)n[k], n[k]);
        double e = 0;
        for (int i = 0; i < ST_COUNT; i++) {
            e = fmax(e, fabs(s.s[i] - ref.s[i]));
        }
        err[k] = e;
    }
    double r1 = err[0] / err[1], r2 = err[1] / err[2];
    ENSURE(r1 > 13.0 && r1 < 19.0);
    ENSURE(r2 > 13.0 && r2 < 19.0);
}

// the seed's sign error: climbing at a raises the tension to m_p (g + a)
static void test_tension_under_vertical_acceleration(void) {
    Params p = params();
    State s = {{0}};
    s.s[ST_L] = 1.0;
    double a = 3.0, T = (p.m_q + p.m_p) * (p.g + a);
    Input u = thrusts(T / 4, T / 4, T / 4, T / 4, 0.0);
    double q;
    State ds = derivs(&p, &s, &u, &q);
    ENSURE_NEAR(q, p.m_p * (p.g + a), 1e-12);
    ENSURE_NEAR(ds.s[ST_ZQD], a, 1e-12);
    ENSURE_NEAR(dyn_tension(&p, &s, &u), q, 1e-12);
}

// a quad accelerating toward +x leaves the payload behind
static void test_payload_left_behind(void) {
    Params p = params();
    State s = {{0}};
    s.s[ST_L] = 1.0;
    s.s[ST_TH] = -0.2; // negative pitch tilts the thrust toward +x
    Input u = hover_input(&p);
    State ds = derivs(&p, &s, &u, NULL);
    ENSURE(ds.s[ST_XQD] > 0.0);
    ENSURE(ds.s[ST_PHID] < 0.0);
}

// the quasi-static iteration converges for m_p < m_q and is caught when m_p = 2 m_q
static void test_tension_iteration(void) {
    Params p = params();
    p.tension_iterations = 200;
    State s = busy_state();
    Input u = thrusts(3.0, 3.5, 6.0, 5.5, 0.4);
    double exact = dyn_tension(&p, &s, &u), q;
    ENSURE(dyn_tension_iterate(&p, &s, &u, 0.0, &q) == 0);
    ENSURE_NEAR(q, exact, 1e-7); // stops when a pass changes Q by under 1e-9 relative

    p.m_p = 2.0 * p.m_q;
    exact = dyn_tension(&p, &s, &u);
    ENSURE(dyn_tension_iterate(&p, &s, &u, exact + 0.01, &q) == -1);
    // oscillates forever at m_p = m_q
    p.m_p = p.m_q;
    ENSURE(dyn_tension_iterate(&p, &s, &u, exact + 0.01, &q) == -1);
}

// the iteration as a run: first-order close to the exact run, stopped when it cannot converge
static void test_iteration_in_a_run(void) {
    SimDef d = simdef_defaults();
    d.initial.s[ST_ZQ] = 5;
    d.ref = (Reference){.x = 1.0, .z = 5.5, .l = 1.0};
    d.duration = 3.0;
    Sim *a = malloc(sizeof *a), *b = malloc(sizeof *b);
    ENSURE(sim_init(a, &d) == 0);
    d.params.tension = TENSION_ITERATE;
    d.params.tension_iterations = 3;
    ENSURE(sim_init(b, &d) == 0);
    for (long k = 0; k < 3000; k++) {
        ENSURE(sim_step(a) == SIM_OK);
        ENSURE(sim_step(b) == SIM_OK);
    }
    ENSURE_NEAR(b->s.s[ST_XQ], a->s.s[ST_XQ], 2e-3);
    ENSURE_NEAR(b->s.s[ST_PHI], a->s.s[ST_PHI], 2e-3);

    d.params.m_p = 2.0 * d.params.m_q;
    ENSURE(sim_init(b, &d) == 0);
    SimStatus st = SIM_OK;
    for (long k = 0; k < 3000 && st == SIM_OK; k++) {
        st = sim_step(b);
    }
    ENSURE(st == SIM_ITER_FAILED);
    ENSURE_CONTAINS(b->reason, "does not converge");
    ENSURE_CONTAINS(b->reason, "t=");
    ENSURE_CONTAINS(b->reason, "phidot=");
    free(a);
    free(b);
}

// algebraic winch: the rope impulse keeps momentum and sets l' = u_l; a push is flagged
static void test_algebraic_winch_impulse(void) {
    Params p = params();
    State s = busy_state();
    double px = dyn_momentum_x(&p, &s);
    double com_v[2], pos[2], vel[2];
    dyn_payload(&s, pos, vel);
    com_v[1] = p.m_q * s.s[ST_ZQD] + p.m_p * vel[1];
    double j = dyn_rope_rate_jump(&p, &s, 0.9);
    ENSURE_NEAR(s.s[ST_LD], 0.9, 0);
    ENSURE(j < 0.0); // paying out faster would need a push
    ENSURE_NEAR(dyn_momentum_x(&p, &s), px, 1e-14);
    dyn_payload(&s, pos, vel);
    ENSURE_NEAR(p.m_q * s.s[ST_ZQD] + p.m_p * vel[1], com_v[1], 1e-14);

    SimDef d = simdef_defaults();
    d.params.winch = WINCH_ALGEBRAIC;
    d.initial.s[ST_ZQ] = 5;
    d.ref = (Reference){.x = 0, .z = 5, .l = 1.5}; // pay out: u_l jumps up at t = 0
    Sim *sim = malloc(sizeof *sim);
    ENSURE(sim_init(sim, &d) == 0);
    ENSURE(sim->log.count >= 1);
    bool push = false;
    for (unsigned long k = 0; k < sim->log.count; k++) {
        push |= sim_event(sim, k)->kind == EV_ROPE_PUSH;
    }
    ENSURE(push);
    ENSURE_NEAR(sim->s.s[ST_LD], sim->u.u[IN_UL], 0);
    free(sim);
}

// the shipped config with the algebraic winch paying out from t = 0 at initial.ldot: the
// rope loop's first command is its rate limit (kp (l_ref - l) = 4.5 m/s, held to 0.5 m/s)
static Sim *algebraic_start(const char *ldot, double phi, char *err, size_t errsz) {
    static Config cfg;
    char set[64];
    snprintf(set, sizeof set, "initial.ldot=%s", ldot);
    const char *sets[] = {"winch.model=algebraic", "initial.l=1.0", "reference.l=2.5",
                          "initial.xdot_q=0.3", set};
    cfg_defaults(&cfg);
    if (cfg_load(&cfg, QT_SOURCE_DIR "/config.yaml", err, errsz) != 0) {
        return NULL;
    }
    for (size_t i = 0; i < sizeof sets / sizeof sets[0]; i++) {
        if (cfg_set(&cfg, sets[i], err, errsz) != 0) {
            return NULL;
        }
    }
    cfg.sim.initial.s[ST_PHI] = phi;
    if (cfg_finish(&cfg, err, errsz) != 0) {
        return NULL;
    }
    Sim *sim = malloc(sizeof *sim);
    if (sim == NULL || sim_init(sim, &cfg.sim) != 0) {
        free(sim);
        snprintf(err, errsz, "sim_init failed");
        return NULL;
    }
    return sim;
}

static unsigned long events_of(const Sim *sim, EventKind k) {
    return sim->log.per_kind[k];
}

// a start with initial.ldot equal to the first command is consistent: no impulse at all
static void test_algebraic_consistent_start(void) {
    char err[512] = "";
    Sim *sim = algebraic_start("0.5", 0.2, err, sizeof err);
    if (sim == NULL) {
        fprintf(stderr, "  %s\n", err);
    }
    ENSURE(sim != NULL);
    if (sim == NULL) {
        return;
    }
    ENSURE_NEAR(sim->u.u[IN_UL], 0.5, 0.0); // the first command
    ENSURE(events_of(sim, EV_ROPE_PUSH) == 0);
    // momentum continuous at t = 0: nothing changed the velocities
    const State *s0 = &sim->def.initial;
    for (int i = 0; i < ST_COUNT; i++) {
        ENSURE_NEAR(sim->s.s[i], s0->s[i], 0.0);
    }
    ENSURE_NEAR(dyn_momentum_x(&sim->p, &sim->s), dyn_momentum_x(&sim->p, s0), 0.0);
    // and it flies on paying out at the command
    for (int k = 0; k < 200; k++) {
        ENSURE(sim_step(sim) == SIM_OK);
    }
    ENSURE(events_of(sim, EV_ROPE_PUSH) == 0);
    ENSURE_NEAR(sim->s.s[ST_L], 1.0 + 0.5 * 0.2, 1e-9);
    free(sim);
}

// any other start takes the momentum-keeping rope impulse at t = 0
static void test_algebraic_mismatched_start(void) {
    char err[512] = "";
    double phi = 0.2, ld0 = -0.2;
    Sim *sim = algebraic_start("-0.2", phi, err, sizeof err);
    if (sim == NULL) {
        fprintf(stderr, "  %s\n", err);
    }
    ENSURE(sim != NULL);
    if (sim == NULL) {
        return;
    }
    const Params *p = &sim->p;
    const State *s0 = &sim->def.initial;
    // J = -mu du along the rope's unit vector u = (sin phi, -cos phi), mu = m_q m_p/(m_q + m_p)
    double mu = p->m_q * p->m_p / (p->m_q + p->m_p);
    double j = -mu * (0.5 - ld0);
    ENSURE(events_of(sim, EV_ROPE_PUSH) == 1);
    ENSURE_NEAR(sim_event(sim, 0)->peak, j, 1e-15);
    ENSURE_NEAR(sim_event(sim, 0)->t0, 0.0, 0.0);
    ENSURE_NEAR(sim->s.s[ST_LD], 0.5, 0.0);
    ENSURE_NEAR(sim->s.s[ST_XQD], s0->s[ST_XQD] + j * sin(phi) / p->m_q, 1e-15);
    ENSURE_NEAR(sim->s.s[ST_ZQD], s0->s[ST_ZQD] - j * cos(phi) / p->m_q, 1e-15);
    // the horizontal momentum of quad and payload is kept across t = 0
    double m0 = p->m_q * s0->s[ST_XQD] +
                p->m_p * (s0->s[ST_XQD] + ld0 * sin(phi) + s0->s[ST_L] * s0->s[ST_PHID] * cos(phi));
    ENSURE_NEAR(dyn_momentum_x(p, &sim->s), m0, 1e-14);
    free(sim);
}

// the rope stays within its limits and the rotors within theirs, whatever is commanded
static void test_actuator_limits(void) {
    SimDef d = simdef_defaults();
    InputRow rows[2] = {{.t = 0, .u = {{-3, 20, 4, 4, 5.0}}}, {.t = 2, .u = {{5, 5, 5, 5, -5.0}}}};
    d.controller = CTRL_OPEN_LOOP;
    d.rows = rows;
    d.nrows = 2;
    d.initial.s[ST_ZQ] = 100;
    d.params.length_max = 1.8;
    d.params.length_min = 0.5;
    Sim *sim = malloc(sizeof *sim);
    ENSURE(sim_init(sim, &d) == 0);
    ENSURE_NEAR(sim->u.u[IN_T1], 0.0, 0);
    ENSURE_NEAR(sim->u.u[IN_T2], d.params.thrust_max, 0);
    ENSURE_NEAR(sim->u.u[IN_UL], d.params.winch_rate_max, 0);
    double lmax = 0, lmin = 10;
    for (long k = 0; k < 6000; k++) {
        ENSURE(sim_step(sim) == SIM_OK);
        lmax = fmax(lmax, sim->s.s[ST_L]);
        lmin = fmin(lmin, sim->s.s[ST_L]);
    }
    ENSURE(lmax <= 1.8);
    ENSURE_NEAR(lmax, 1.8, 1e-12);
    ENSURE(lmin >= 0.5);
    ENSURE_NEAR(lmin, 0.5, 1e-12);
    free(sim);
}

// with the seed's always-taut rope, Q < 0 is reported as a slack event with its start, end
// and minimum, and the run goes on under the taut model
static void test_slack_event(void) {
    SimDef d = simdef_defaults();
    d.params.slack = false;
    // zero thrust and the winch paying out at full rate: Q = mu (l phi'^2 - l'') < 0 at first
    InputRow rows[2] = {{.t = 0, .u = {{0, 0, 0, 0, 1.0}}}, {.t = 0.3, .u = {{0, 0, 0, 0, 0.0}}}};
    d.controller = CTRL_OPEN_LOOP;
    d.rows = rows;
    d.nrows = 2;
    d.initial.s[ST_ZQ] = 100;
    Sim *sim = malloc(sizeof *sim);
    ENSURE(sim_init(sim, &d) == 0);
    for (long k = 0; k < 1000; k++) {
        ENSURE(sim_step(sim) == SIM_OK);
    }
    ENSURE(sim->stats.slack_count >= 1);
    const Event *e = NULL;
    for (unsigned long k = 0; k < sim->log.count && !e; k++) {
        if (sim_event(sim, k)->kind == EV_SLACK) {
            e = sim_event(sim, k);
        }
    }
    ENSURE(e != NULL);
    ENSURE_NEAR(e->t0, 0.0, 0);
    ENSURE(e->t1 > 0.0 && !e->open);
    // l'' = omega (rate_max - l') is largest at t = 0: Q = -mu omega rate_max
    double mu = d.params.m_q * d.params.m_p / (d.params.m_q + d.params.m_p);
    ENSURE_NEAR(e->peak, -mu * d.params.winch_omega * d.params.winch_rate_max, 1e-9);
    free(sim);
}

static void bad_update(void *self, const CtrlIn *in, Input *out) {
    (void)self;
    *out = (Input){{1, 1, 1, 1, 0}};
    if (in->t > 0.5) {
        out->u[IN_T2] = NAN;
    }
}

static void noop_reset(void *self) {
    (void)self;
}

// a NaN stops the run with the time and the state
static void test_divergence_reported(void) {
    static const ControllerOps bad = {.name = "bad", .reset = noop_reset, .update = bad_update};
    SimDef d = simdef_defaults();
    d.initial.s[ST_ZQ] = 100;
    Sim *sim = malloc(sizeof *sim);
    ENSURE(sim_init(sim, &d) == 0);
    sim_set_controller(sim, (Controller){.ops = &bad, .self = NULL});
    sim_reset(sim);
    SimStatus st = SIM_OK;
    long k = 0;
    for (; k < 2000 && st == SIM_OK; k++) {
        st = sim_step(sim);
    }
    ENSURE(st == SIM_DIVERGED);
    ENSURE_NEAR(sim_time(sim), 0.501, 1e-12);
    ENSURE_CONTAINS(sim->reason, "t=0.501");
    ENSURE_CONTAINS(sim->reason, "x_q=");
    ENSURE_CONTAINS(sim->reason, "phidot=");
    ENSURE(sim_step(sim) == SIM_DIVERGED); // stays stopped

    // a state that overflows: a huge swing rate
    d = simdef_defaults();
    d.initial.s[ST_PHID] = 1e200;
    ENSURE(sim_init(sim, &d) == 0);
    ENSURE(sim->status == SIM_DIVERGED);
    ENSURE_CONTAINS(sim->reason, "not finite");
    free(sim);
}

static const TestCase cases[] = {
    {"newton_both_bodies", test_newton_both_bodies},
    {"hover", test_hover},
    {"free_fall", test_free_fall},
    {"vertical_thrust_momentum_energy", test_vertical_thrust_momentum_energy},
    {"pendulum_period", test_pendulum_period},
    {"mirror_symmetry", test_mirror_symmetry},
    {"rk4_fourth_order", test_rk4_fourth_order},
    {"tension_under_vertical_acceleration", test_tension_under_vertical_acceleration},
    {"payload_left_behind", test_payload_left_behind},
    {"tension_iteration", test_tension_iteration},
    {"iteration_in_a_run", test_iteration_in_a_run},
    {"algebraic_winch_impulse", test_algebraic_winch_impulse},
    {"algebraic_consistent_start", test_algebraic_consistent_start},
    {"algebraic_mismatched_start", test_algebraic_mismatched_start},
    {"actuator_limits", test_actuator_limits},
    {"slack_event", test_slack_event},
    {"divergence_reported", test_divergence_reported},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
