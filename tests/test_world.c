// Beyond the seed: the slack rope, ground contact, drag and wind, rope damping, sensor and
// actuator effects, and the safety rules. Physics against analytic results and invariants.
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/dynamics.h"
#include "core/safety.h"
#include "core/sim.h"
#include "harness.h"

static Sim *new_sim(const SimDef *d) {
    Sim *sim = malloc(sizeof *sim);
    if (sim == NULL || sim_init(sim, d) != 0) {
        abort();
    }
    return sim;
}

// an open-loop run holding one input
static SimDef open_loop(InputRow *row, double t1, double t2, double t3, double t4, double ul) {
    SimDef d = simdef_defaults();
    *row = (InputRow){.t = 0.0, .u = {{t1, t2, t3, t4, ul}}};
    d.controller = CTRL_OPEN_LOOP;
    d.rows = row;
    d.nrows = 1;
    d.params.thrust_max = 50.0;
    d.initial.s[ST_ZQ] = 50.0;
    return d;
}

static double hover_thrust(const SimDef *d) {
    return (d->params.m_q + d->params.m_p) * d->params.g / 4.0;
}

static unsigned long count(const Sim *sim, EventKind k) {
    return sim->log.per_kind[k];
}

// total momentum of quad and payload in any tether mode [kg m/s]
static void momentum(const Sim *sim, double p[2]) {
    double pos[2], vel[2];
    sim_payload(sim, pos, vel);
    p[0] = sim->p.m_q * sim->s.s[ST_XQD] + sim->p.m_p * vel[0];
    p[1] = sim->p.m_q * sim->s.s[ST_ZQD] + sim->p.m_p * vel[1];
}

static double energy(const Sim *sim) {
    return dyn_energy_x(&sim->p, &sim->s, sim->x + X_XP);
}

// a slack payload is a free body: a parabola under gravity
static void test_free_payload_parabola(void) {
    InputRow row;
    SimDef d = open_loop(&row, 0, 0, 0, 0, 5.0);
    d.params.winch_rate_max = 5.0;
    d.params.winch_omega = 40.0;
    d.params.length_max = 30.0;
    d.initial.s[ST_PHID] = 1.0; // the payload moves sideways as the rope goes slack
    d.initial.s[ST_PHI] = 0.3;
    Sim *sim = new_sim(&d);
    ENSURE(sim->tether == TETHER_FREE); // paying out faster than a fall: slack at once
    double p0[2], v0[2];
    sim_payload(sim, p0, v0);
    int n = 0;
    while (sim->tether == TETHER_FREE && n < 3000) {
        ENSURE(sim_step(sim) == SIM_OK);
        n++;
        if (sim->tether != TETHER_FREE) {
            break;
        }
        double t = sim_time(sim), pos[2], vel[2];
        sim_payload(sim, pos, vel);
        ENSURE_NEAR(pos[0], p0[0] + v0[0] * t, 1e-9);
        ENSURE_NEAR(pos[1], p0[1] + v0[1] * t - 0.5 * d.params.g * t * t, 1e-9);
        ENSURE_NEAR(vel[1], v0[1] - d.params.g * t, 1e-9);
    }
    ENSURE(n > 100);
    ENSURE(count(sim, EV_SLACK) == 1);
    free(sim);
}

// the snap: momentum kept, centre of mass kept, energy lost, the rope straight at length l
static void test_snap_impulse(void) {
    Params p = simdef_defaults().params;
    for (int k = 0; k < 3; k++) {
        p.restitution = (double[]){0.0, 0.5, 1.0}[k];
        State s = {{1.0, 5.0, 0.0, 0.3, -0.2, 0.0, 1.0, 0.0, 0.0, 0.0}};
        double pay[4] = {1.6, 4.1, 2.0, -3.0}; // 1.08 m away, moving apart fast
        double m = p.m_q + p.m_p;
        double P0[2] = {p.m_q * s.s[ST_XQD] + p.m_p * pay[2], p.m_q * s.s[ST_ZQD] + p.m_p * pay[3]};
        double C0[2] = {(p.m_q * s.s[ST_XQ] + p.m_p * pay[0]) / m,
                        (p.m_q * s.s[ST_ZQ] + p.m_p * pay[1]) / m};
        double E0 = dyn_energy_x(&p, &s, pay);
        double dx = pay[0] - s.s[ST_XQ], dz = pay[1] - s.s[ST_ZQ], r = hypot(dx, dz);
        double vr0 = ((pay[2] - s.s[ST_XQD]) * dx + (pay[3] - s.s[ST_ZQD]) * dz) / r;
        bool taut;
        double j = dyn_snap(&p, &s, pay, &taut);
        ENSURE(j > 0.0);
        ENSURE(taut == (p.restitution == 0.0));
        ENSURE_NEAR(p.m_q * s.s[ST_XQD] + p.m_p * pay[2], P0[0], 1e-12);
        ENSURE_NEAR(p.m_q * s.s[ST_ZQD] + p.m_p * pay[3], P0[1], 1e-12);
        ENSURE_NEAR((p.m_q * s.s[ST_XQ] + p.m_p * pay[0]) / m, C0[0], 1e-12);
        ENSURE_NEAR((p.m_q * s.s[ST_ZQ] + p.m_p * pay[1]) / m, C0[1], 1e-12);
        ENSURE_NEAR(hypot(pay[0] - s.s[ST_XQ], pay[1] - s.s[ST_ZQ]), 1.0, 1e-12);
        // separating speed reversed by the restitution (the winch is still: w = 0)
        dx = pay[0] - s.s[ST_XQ];
        dz = pay[1] - s.s[ST_ZQ];
        double vr = ((pay[2] - s.s[ST_XQD]) * dx + (pay[3] - s.s[ST_ZQD]) * dz);
        ENSURE_NEAR(vr, -p.restitution * vr0, 1e-12);
        double E = dyn_energy_x(&p, &s, pay);
        double mu = p.m_q * p.m_p / m;
        ENSURE_NEAR(E, E0 - 0.5 * mu * vr0 * vr0 * (1 - p.restitution * p.restitution), 1e-9);
        ENSURE(E <= E0 + 1e-12);
        // phi now points along the rope
        ENSURE_NEAR(sin(s.s[ST_PHI]), dx, 1e-12);
    }
}

// through slack and snaps with no thrust: only gravity changes the momentum, and the energy
// never rises (the winch is idle while the rope is slack)
static void test_slack_and_snap_in_flight(void) {
    InputRow row;
    SimDef d = open_loop(&row, 0, 0, 0, 0, 0.0);
    d.initial.s[ST_LD] = -1.0;  // the rope was being reeled in: it goes slack at once
    d.initial.s[ST_PHID] = 2.0; // and the payload swings round
    Sim *sim = new_sim(&d);
    ENSURE(sim->tether == TETHER_FREE);
    double P0[2], m = d.params.m_q + d.params.m_p;
    momentum(sim, P0);
    double e_prev = energy(sim);
    unsigned long snaps = 0;
    for (int k = 0; k < 3000; k++) {
        ENSURE(sim_step(sim) == SIM_OK);
        double P[2], t = sim_time(sim);
        momentum(sim, P);
        ENSURE_NEAR(P[0], P0[0], 1e-9);
        ENSURE_NEAR(P[1], P0[1] - m * d.params.g * t, 1e-9);
        double e = energy(sim);
        if (sim->tether == TETHER_FREE || fabs(sim->s.s[ST_LD]) < 1e-9) {
            ENSURE(e <= e_prev + 1e-9);
        }
        e_prev = e;
        snaps = count(sim, EV_SNAP);
    }
    ENSURE(snaps >= 1);
    ENSURE(count(sim, EV_SLACK) >= 1);
    free(sim);
}

// a payload lowered onto the ground rests there, stops sliding, and the rope goes slack
static void test_payload_rests_on_ground(void) {
    SimDef d = simdef_defaults();
    d.params.ground = true;
    d.initial.s[ST_ZQ] = 2.0;
    d.initial.s[ST_L] = 1.0;
    d.ref = (Reference){.x = 0.0, .z = 2.0, .l = 1.0};
    d.scenario.nsteps = 1;
    d.scenario.steps[0] =
        (ScnStep){.duration = 6.0, .has = {false, false, true}, .target = {0, 0, 2.5}};
    Sim *sim = new_sim(&d);
    for (int k = 0; k < 8000; k++) {
        ENSURE(sim_step(sim) == SIM_OK);
    }
    ENSURE(sim->tether == TETHER_RESTING);
    double pos[2], vel[2];
    sim_payload(sim, pos, vel);
    ENSURE_NEAR(pos[1], 0.0, 0);
    ENSURE_NEAR(vel[1], 0.0, 0);
    ENSURE_NEAR(vel[0], 0.0, 1e-9);
    ENSURE(sim->r < sim->s.s[ST_L]);
    ENSURE_NEAR(sim->q, 0.0, 0);
    ENSURE(count(sim, EV_TOUCHDOWN) >= 1);
    ENSURE(sim->stats.touchdown_speed > 0.0 && sim->stats.touchdown_speed < 0.5);
    ENSURE(count(sim, EV_SLACK) == 0); // resting on the ground is not slack in the air
    free(sim);
}

// a hard touch of the ground is a crash that stops the run; a soft one lands
static void test_ground_crash_and_landing(void) {
    InputRow row;
    SimDef d = open_loop(&row, 0, 0, 0, 0, 0);
    d.params.ground = true;
    d.initial.s[ST_ZQ] = 3.0;
    Sim *sim = new_sim(&d);
    SimStatus st = SIM_OK;
    for (int k = 0; k < 3000 && st == SIM_OK; k++) {
        st = sim_step(sim);
    }
    ENSURE(st == SIM_CRASHED);
    ENSURE_CONTAINS(sim->reason, "hit the ground");
    ENSURE(count(sim, EV_CRASH) == 1);
    free(sim);

    double h = hover_thrust(&d) * 0.97; // slightly under the weight: a slow sink
    d = open_loop(&row, h, h, h, h, 0);
    d.params.ground = true;
    d.initial.s[ST_ZQ] = 1.5;
    d.initial.s[ST_L] = 0.2; // the package reeled in, clear of the ground when landed
    sim = new_sim(&d);
    for (int k = 0; k < 6000; k++) {
        ENSURE(sim_step(sim) == SIM_OK);
    }
    ENSURE(sim->landed);
    ENSURE_NEAR(sim->s.s[ST_ZQ], d.params.ground_z + d.params.gear, 0);
    ENSURE(count(sim, EV_LANDED) == 1);
    free(sim);
}

// in a steady wind with drag and no horizontal thrust, the drone and payload end up moving
// with the air, and the swing dies
static void test_wind_terminal_speed(void) {
    InputRow row;
    SimDef d = simdef_defaults();
    double h = hover_thrust(&d);
    d = open_loop(&row, h, h, h, h, 0);
    d.params.drag_q_lin = 0.3;
    d.params.drag_q_quad = 0.1;
    d.params.drag_p_lin = 0.2;
    d.params.drag_p_quad = 0.05;
    d.disturb.wind[0] = 3.0;
    Sim *sim = new_sim(&d);
    ENSURE(sim->k1[ST_XQD] > 0.0); // pushed downwind at once
    for (int k = 0; k < 120000; k++) {
        ENSURE(sim_step(sim) == SIM_OK);
    }
    double pos[2], vel[2];
    sim_payload(sim, pos, vel);
    ENSURE_NEAR(sim->s.s[ST_XQD], 3.0, 1e-4);
    ENSURE_NEAR(vel[0], 3.0, 1e-4);
    ENSURE_NEAR(sim->s.s[ST_PHI], 0.0, 1e-3);
    free(sim);
}

// rope damping is an internal force pair: momentum kept, swing energy lost
static void test_rope_damping(void) {
    InputRow row;
    SimDef d = simdef_defaults();
    double h = hover_thrust(&d);
    d = open_loop(&row, h, h, h, h, 0);
    d.params.rope_damping = 0.5;
    d.initial.s[ST_PHI] = 0.4;
    Sim *sim = new_sim(&d);
    double p0 = dyn_momentum_x(&sim->p, &sim->s);
    double e_prev = dyn_energy(&sim->p, &sim->s) - 4 * h * sim->s.s[ST_ZQ];
    for (int k = 0; k < 5000; k++) {
        ENSURE(sim_step(sim) == SIM_OK);
        double e = dyn_energy(&sim->p, &sim->s) - 4 * h * sim->s.s[ST_ZQ];
        ENSURE(e <= e_prev + 1e-12);
        e_prev = e;
        ENSURE_NEAR(dyn_momentum_x(&sim->p, &sim->s), p0, 1e-10);
    }
    ENSURE(fabs(sim->s.s[ST_PHI]) < 0.1);
    free(sim);
}

static void test_gust_shape_and_turbulence(void) {
    Disturb d = {.wind = {1.0, 0.0}, .ngusts = 1, .gusts = {{.t0 = 2, .duration = 2, .vx = 4}}};
    Turbulence tb;
    turb_init(&tb, 7);
    double w[2];
    wind_sample(&d, &tb, 1.0, 1e-3, w);
    ENSURE_NEAR(w[0], 1.0, 0);
    wind_sample(&d, &tb, 3.0, 1e-3, w); // the middle of the gust: its peak
    ENSURE_NEAR(w[0], 5.0, 1e-12);
    wind_sample(&d, &tb, 2.5, 1e-3, w);
    ENSURE_NEAR(w[0], 1.0 + 4.0 * 0.5 * (1 - cos(QT_PI / 2)), 1e-12);

    // turbulence: zero mean, standard deviation sigma, same seed same sequence
    Disturb t = {.turb_sigma = 0.5, .turb_tau = 0.2};
    Turbulence a, b, c;
    turb_init(&a, 42);
    turb_init(&b, 42);
    turb_init(&c, 43);
    double sum = 0, sum2 = 0, wa[2], wb[2], wc[2];
    bool differ = false;
    long n = 400000;
    for (long k = 0; k < n; k++) {
        wind_sample(&t, &a, 0.0, 1e-2, wa);
        wind_sample(&t, &b, 0.0, 1e-2, wb);
        wind_sample(&t, &c, 0.0, 1e-2, wc);
        ENSURE(wa[0] == wb[0] && wa[1] == wb[1]);
        differ |= wa[0] != wc[0];
        sum += wa[0];
        sum2 += wa[0] * wa[0];
    }
    double mean = sum / (double)n, sd = sqrt(sum2 / (double)n - mean * mean);
    ENSURE(differ);
    ENSURE_NEAR(mean, 0.0, 0.03);
    ENSURE_NEAR(sd, 0.5, 0.02);
}

// a first-order rotor lag: thrust rises as 1 - exp(-t/tau)
static void test_rotor_lag(void) {
    InputRow rows[2];
    SimDef d = open_loop(&rows[0], 0, 0, 0, 0, 0);
    rows[1] = (InputRow){.t = 0.1, .u = {{8, 8, 8, 8, 0}}};
    d.nrows = 2;
    d.params.rotor_tau = 0.05;
    Sim *sim = new_sim(&d);
    for (int k = 0; k < 300; k++) {
        ENSURE(sim_step(sim) == SIM_OK);
        double t = sim_time(sim), want = t < 0.1 ? 0.0 : 8.0 * (1.0 - exp(-(t - 0.1) / 0.05));
        ENSURE_NEAR(sim->x[X_T1], want, 1e-8);
    }
    free(sim);
}

static State seen[4096];
static double seen_t[4096];
static int nseen;

static void record_update(void *self, const CtrlIn *in, Input *out) {
    (void)self;
    if (nseen < 4096) {
        seen_t[nseen] = in->t;
        seen[nseen++] = *in->meas;
    }
    double t = (in->p->m_q + in->p->m_p) * in->p->g / 4.0;
    // a command that changes every update, to see when it acts
    *out = (Input){{t, t, t, t, 0.001 * (double)nseen}};
}

static void record_reset(void *self) {
    (void)self;
    nseen = 0;
}

static const ControllerOps recorder = {
    .name = "recorder", .reset = record_reset, .update = record_update};

// the controller sees the state sensor_delay late, with noise of the given deviation; its
// commands act actuator_delay late
static void test_sensor_and_actuator_effects(void) {
    SimDef d = simdef_defaults();
    d.initial.s[ST_ZQ] = 5.0;
    d.initial.s[ST_PHI] = 0.2; // something that moves
    d.disturb.sensor_delay = 0.02;
    d.disturb.actuator_delay = 0.005;
    Sim *sim = new_sim(&d);
    sim_set_controller(sim, (Controller){.ops = &recorder});
    sim_reset(sim);
    State truth[1200];
    truth[0] = sim->s;
    for (int k = 1; k < 1200; k++) {
        ENSURE(sim_step(sim) == SIM_OK);
        truth[k] = sim->s;
        // the command made at step k - 5 acts now
        if (k >= 5) {
            ENSURE_NEAR(sim->u.u[IN_UL], fmin(0.001 * (double)(k - 5 + 1), d.params.winch_rate_max),
                        1e-15);
        }
    }
    for (int k = 0; k < nseen; k++) {
        int src = k >= 20 ? k - 20 : 0;
        ENSURE_NEAR(seen[k].s[ST_PHI], truth[src].s[ST_PHI], 0);
    }

    // noise: the measurement error has the configured deviation, and the seed fixes it
    d = simdef_defaults();
    d.initial.s[ST_ZQ] = 5.0;
    d.disturb.noise[ST_XQ] = 0.02;
    d.seed = 99;
    sim_init(sim, &d);
    sim_set_controller(sim, (Controller){.ops = &recorder});
    sim_reset(sim);
    double sum2 = 0;
    static State truth2[4001];
    truth2[0] = sim->s;
    for (int k = 1; k <= 4000; k++) {
        ENSURE(sim_step(sim) == SIM_OK);
        truth2[k] = sim->s;
    }
    for (int k = 0; k < nseen; k++) {
        double e = seen[k].s[ST_XQ] - truth2[k].s[ST_XQ];
        sum2 += e * e;
        ENSURE_NEAR(seen[k].s[ST_ZQ], truth2[k].s[ST_ZQ], 0); // no noise set on z
    }
    ENSURE_NEAR(sqrt(sum2 / nseen), 0.02, 0.002);
    free(sim);
}

// a run that breaks one rule: that rule's event, and no other violation
typedef struct {
    const char *name;
    EventKind kind;
} RuleCase;

static SimDef rule_case(EventKind k) {
    SimDef d = simdef_defaults();
    d.initial.s[ST_ZQ] = 5.0;
    d.initial.s[ST_L] = 1.0;
    d.ref = (Reference){.x = 0.0, .z = 5.0, .l = 1.0};
    d.duration = 8.0;
    switch (k) {
    case EV_SAFE_SWING:
        d.initial.s[ST_PHI] = 0.4;
        break;
    case EV_SAFE_SLACK: // a fast pay-out
        d.params.winch_rate_max = 4.0;
        d.params.winch_omega = 40.0;
        d.gains[LOOP_L].kp = 20.0;
        d.gains[LOOP_L].out_max = 4.0;
        d.ref.l = 3.0;
        break;
    case EV_SAFE_OVERLOAD:
        d.safety.tension_max = 4.5; // below the hanging weight
        break;
    case EV_SAFE_TILT:
        d.safety.tilt_max = 0.1;
        d.ref.x = 2.0;
        break;
    case EV_SAFE_ALTITUDE:
        d.params.ground = true;
        d.initial.s[ST_XQ] = 5.0;
        d.ref = (Reference){.x = 5.0, .z = 1.2, .l = 1.0}; // lower than allowed off the pad
        d.safety.altitude_min = 1.5;
        break;
    case EV_SAFE_TOUCHDOWN: // lowered fast onto the ground
        d.params.ground = true;
        d.initial.s[ST_ZQ] = 2.0;
        d.ref = (Reference){.x = 0.0, .z = 2.0, .l = 3.0};
        d.params.winch_rate_max = 1.5;
        d.gains[LOOP_L].out_max = 1.5;
        d.safety.tension_min = -1.0; // the fast lowering must not also count as slack
        break;
    case EV_SAFE_SATURATION:
        d.safety.saturation_time_max = 0.05;
        d.params.thrust_max = 7.0; // the climb asks for more
        d.ref.z = 8.0;
        break;
    default:
        break;
    }
    return d;
}

static void test_safety_rules(void) {
    static const EventKind rules[] = {EV_SAFE_SWING,     EV_SAFE_SLACK,    EV_SAFE_OVERLOAD,
                                      EV_SAFE_TILT,      EV_SAFE_ALTITUDE, EV_SAFE_TOUCHDOWN,
                                      EV_SAFE_SATURATION};
    for (size_t r = 0; r < sizeof rules / sizeof rules[0]; r++) {
        SimDef d = rule_case(rules[r]);
        Sim *sim = new_sim(&d);
        long n = sim_steps_total(sim);
        for (long k = 0; k < n; k++) {
            ENSURE(sim_step(sim) == SIM_OK);
        }
        if (count(sim, rules[r]) == 0) {
            fprintf(stderr, "  rule %s did not fire\n", event_info[rules[r]].name);
        }
        ENSURE(count(sim, rules[r]) >= 1);
        // the event has a start, an end (or is open) and a peak beyond the limit
        const Event *e = NULL;
        for (unsigned long s = 0; s < sim->log.count; s++) {
            if (sim_event(sim, s)->kind == rules[r]) {
                e = sim_event(sim, s);
                break;
            }
        }
        ENSURE(e != NULL && e->t1 >= e->t0);
        free(sim);
    }
    // and none of them on a nominal flight: the rule cases' base run
    SimDef d = rule_case(EV_KIND_COUNT);
    d.ref.x = 2.0;
    d.ref.l = 1.5;
    Sim *sim = new_sim(&d);
    for (long k = 0; k < sim_steps_total(sim); k++) {
        ENSURE(sim_step(sim) == SIM_OK);
    }
    for (int k = 0; k < EV_KIND_COUNT; k++) {
        if (event_info[k].severity == SEV_VIOLATION && count(sim, (EventKind)k) != 0) {
            fprintf(stderr, "  nominal flight: %s\n", event_info[k].name);
        }
        ENSURE(event_info[k].severity != SEV_VIOLATION || count(sim, (EventKind)k) == 0);
    }
    free(sim);
}

// the margins against values worked out by hand
static void test_safety_margins(void) {
    SimDef d = rule_case(EV_KIND_COUNT);
    d.params.ground = true;
    d.initial.s[ST_XQ] = 5.0; // away from the pad
    Sim *sim = new_sim(&d);
    double m[SAFETY_RULE_COUNT], n[SAFETY_RULE_COUNT];
    State s = d.initial;
    s.s[ST_PHI] = 0.3; // swing_max 0.2618
    s.s[ST_TH] = -0.7; // tilt_max 0.6109
    s.s[ST_ZQ] = 0.4;  // altitude_min 0.5, above the gear (0.3)
    s.s[ST_L] = 0.3;   // the payload hangs clear of the ground
    sim_set_state(sim, &s);
    safety_margins(sim, m, n);
    ENSURE_NEAR(m[SAFETY_RULE_SWING], -0.0382, 1e-12);
    ENSURE_NEAR(n[SAFETY_RULE_SWING], -0.0382 / 0.2618, 1e-12);
    ENSURE_NEAR(n[SAFETY_RULE_SWING], -0.146, 5e-4);
    ENSURE_NEAR(m[SAFETY_RULE_TILT], 0.6109 - 0.7, 1e-12);
    ENSURE_NEAR(n[SAFETY_RULE_TILT], (0.6109 - 0.7) / 0.6109, 1e-12);
    ENSURE_NEAR(m[SAFETY_RULE_ALTITUDE], -0.1, 1e-12);
    ENSURE_NEAR(n[SAFETY_RULE_ALTITUDE], -0.2, 1e-12);
    ENSURE_NEAR(m[SAFETY_RULE_TENSION], sim->q - 0.5, 1e-12);
    ENSURE_NEAR(m[SAFETY_RULE_OVERLOAD], 15.0 - sim->q, 1e-12);
    ENSURE_NEAR(n[SAFETY_RULE_OVERLOAD], (15.0 - sim->q) / 15.0, 1e-12);
    // no touchdown in this step: not applicable, reported as the limit (normalised 1)
    ENSURE_NEAR(m[SAFETY_RULE_TOUCHDOWN], 0.5, 0.0);
    ENSURE_NEAR(n[SAFETY_RULE_TOUCHDOWN], 1.0, 0.0);
    // the monitor saw the broken ones
    ENSURE(sim->log.open_seq[EV_SAFE_SWING] != 0 && sim->log.open_seq[EV_SAFE_TILT] != 0);
    ENSURE(sim->log.open_seq[EV_SAFE_ALTITUDE] != 0 && sim->log.open_seq[EV_SAFE_OVERLOAD] == 0);

    // a touchdown at 0.8 m/s against 0.5 m/s; saturated for 1.5 s against 1 s
    sim->touchdown_now = 0.8;
    sim->sat_run = 1.5;
    safety_margins(sim, m, n);
    ENSURE_NEAR(m[SAFETY_RULE_TOUCHDOWN], -0.3, 1e-12);
    ENSURE_NEAR(n[SAFETY_RULE_TOUCHDOWN], -0.6, 1e-12);
    ENSURE_NEAR(m[SAFETY_RULE_SATURATION], -0.5, 1e-12);
    ENSURE_NEAR(n[SAFETY_RULE_SATURATION], -0.5, 1e-12);

    // rules that do not apply: the package released, the quad over its pad
    sim->released = true;
    sim->s.s[ST_XQ] = 0.5;
    safety_margins(sim, m, NULL);
    ENSURE_NEAR(m[SAFETY_RULE_SWING], 0.2618, 0.0);
    ENSURE_NEAR(m[SAFETY_RULE_TENSION], 0.5, 0.0);
    ENSURE_NEAR(m[SAFETY_RULE_TOUCHDOWN], 0.5, 0.0);
    ENSURE_NEAR(m[SAFETY_RULE_ALTITUDE], 0.5, 0.0);
    ENSURE_NEAR(m[SAFETY_RULE_TILT], 0.6109 - 0.7, 1e-12); // always applies
    free(sim);

    // every rule is a row: its event a violation, its key under safety.
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        ENSURE(event_info[safety_rules[k].kind].severity == SEV_VIOLATION);
        ENSURE(strncmp(safety_rules[k].key, "safety.", 7) == 0);
        ENSURE(safety_rules[k].value != NULL);
    }
}

// the monitor fires exactly when a margin is negative, in every rule case
static void test_monitor_is_margins(void) {
    for (int c = 0; c <= SAFETY_RULE_COUNT; c++) {
        EventKind kind = c < SAFETY_RULE_COUNT ? safety_rules[c].kind : EV_KIND_COUNT;
        SimDef d = rule_case(kind);
        Sim *sim = new_sim(&d);
        long mismatch = 0, negative = 0, contact = 0;
        for (long k = 0; k < sim_steps_total(sim) && sim_step(sim) == SIM_OK; k++) {
            double m[SAFETY_RULE_COUNT];
            safety_margins(sim, m, NULL);
            for (int r = 0; r < SAFETY_RULE_COUNT; r++) {
                bool broken = m[r] < 0.0;
                negative += broken;
                if (safety_rules[r].at_contact) {
                    contact += broken;
                } else {
                    mismatch += broken != (sim->log.open_seq[safety_rules[r].kind] != 0);
                }
            }
        }
        ENSURE(mismatch == 0);
        ENSURE(count(sim, EV_SAFE_TOUCHDOWN) == (unsigned long)contact);
        ENSURE(kind == EV_KIND_COUNT ? negative == 0 : negative > 0);
        free(sim);
    }
}

// safety.action: hold freezes the references where the drone is; abort stops the run
static void test_safety_actions(void) {
    SimDef d = rule_case(EV_SAFE_TILT);
    d.safety.action = SAFETY_HOLD;
    Sim *sim = new_sim(&d);
    for (long k = 0; k < sim_steps_total(sim); k++) {
        ENSURE(sim_step(sim) == SIM_OK);
    }
    ENSURE(sim->hold);
    ENSURE(count(sim, EV_HOLD) == 1);
    ENSURE(sim->ref.x < 1.0); // frozen early in the step, not at 2 m
    ENSURE_NEAR(sim->s.s[ST_XQ], sim->ref.x, 0.05);
    free(sim);

    d.safety.action = SAFETY_ABORT;
    sim = new_sim(&d);
    SimStatus st = SIM_OK;
    for (long k = 0; k < sim_steps_total(sim) && st == SIM_OK; k++) {
        st = sim_step(sim);
    }
    ENSURE(st == SIM_ABORTED);
    ENSURE_CONTAINS(sim->reason, "safety");
    free(sim);
}

// a reference set by hand takes over from the scenario; resuming gives it back
static void test_manual_and_resume(void) {
    SimDef d = rule_case(EV_KIND_COUNT);
    d.scenario.nsteps = 2;
    d.scenario.steps[0] =
        (ScnStep){.duration = 2.0, .has = {true, false, false}, .target = {2, 0, 0}};
    d.scenario.steps[1] = (ScnStep){.duration = 5.0};
    Sim *sim = new_sim(&d);
    for (int k = 0; k < 1000; k++) {
        sim_step(sim);
    }
    ENSURE_NEAR(sim->ref.x, 1.0, 1e-9); // halfway along the minimum-jerk move
    Reference r = sim->ref;
    r.x = -1.0;
    sim_set_reference(sim, &r);
    ENSURE(sim->manual);
    for (int k = 0; k < 1000; k++) {
        sim_step(sim);
    }
    ENSURE_NEAR(sim->ref.x, -1.0, 0);
    sim_resume_scenario(sim);
    ENSURE(!sim->manual);
    for (int k = 0; k < 2500; k++) {
        sim_step(sim);
    }
    ENSURE_NEAR(sim->ref.x, 2.0, 1e-12); // the move started over from -1 and finished
    free(sim);
}

// the same seed gives the same run, bit for bit; another seed another
static void test_determinism(void) {
    SimDef d = rule_case(EV_KIND_COUNT);
    d.disturb.turb_sigma = 0.5;
    d.disturb.noise[ST_XQ] = 0.01;
    d.disturb.noise[ST_PHI] = 0.005;
    d.params.drag_q_quad = 0.05;
    d.seed = 5;
    Sim *a = new_sim(&d), *b = new_sim(&d);
    d.seed = 6;
    Sim *c = new_sim(&d);
    bool differ = false;
    for (int k = 0; k < 4000; k++) {
        sim_step(a);
        sim_step(b);
        sim_step(c);
        ENSURE(memcmp(a->s.s, b->s.s, sizeof a->s.s) == 0);
        differ |= memcmp(a->s.s, c->s.s, sizeof a->s.s) != 0;
    }
    ENSURE(differ);
    free(a);
    free(b);
    free(c);
}

static const TestCase cases[] = {
    {"free_payload_parabola", test_free_payload_parabola},
    {"snap_impulse", test_snap_impulse},
    {"slack_and_snap_in_flight", test_slack_and_snap_in_flight},
    {"payload_rests_on_ground", test_payload_rests_on_ground},
    {"ground_crash_and_landing", test_ground_crash_and_landing},
    {"wind_terminal_speed", test_wind_terminal_speed},
    {"rope_damping", test_rope_damping},
    {"gust_shape_and_turbulence", test_gust_shape_and_turbulence},
    {"rotor_lag", test_rotor_lag},
    {"sensor_and_actuator_effects", test_sensor_and_actuator_effects},
    {"safety_rules", test_safety_rules},
    {"safety_actions", test_safety_actions},
    {"safety_margins", test_safety_margins},
    {"monitor_is_margins", test_monitor_is_margins},
    {"manual_and_resume", test_manual_and_resume},
    {"determinism", test_determinism},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
