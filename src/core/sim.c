#include "sim.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "contact.h"
#include "qtmath.h"
#include "rk4.h"
#include "safety.h"
#include "sim_internal.h"

const SimStatusInfo sim_status_info[SIM_STATUS_COUNT] = {
    [SIM_OK] = {"ok", "OK"},
    [SIM_DIVERGED] = {"diverged", "DIVERGED"},
    [SIM_ITER_FAILED] = {"iteration_failed", "ITERATION FAILED"},
    [SIM_CRASHED] = {"crashed", "CRASHED"},
    [SIM_ABORTED] = {"aborted", "ABORTED"},
};

const double sim_settle_band[LOOP_COUNT] = {
    [LOOP_X] = 0.05,
    [LOOP_Z] = 0.02,
    [LOOP_THETA] = 1.0 * QT_PI / 180.0,
    [LOOP_PHI] = 2.0 * QT_PI / 180.0,
    [LOOP_L] = 0.02,
};

SimDef simdef_defaults(void) {
    SimDef d = {
        .params =
            {
                .m_q = 1.5,
                .I_q = 0.03,
                .m_p = 0.5,
                .g = 9.81,
                .d = 0.2,
                .tension = TENSION_EXACT,
                .tension_iterations = 2,
                .winch = WINCH_FIRST_ORDER,
                .winch_omega = 10.0,
                .winch_rate_max = 0.5,
                .length_min = 0.2,
                .length_max = 10.0,
                .thrust_max = 8.0,
                .slack = true,
                .ground = false,
                .ground_z = 0.0,
                .gear = 0.3,
                .crash_speed = 1.5,
                .friction = 0.6,
                .restitution = 0.0,
            },
        .ref = {.x = 0.0, .z = 0.0, .l = 1.0},
        .dt = 1e-3,
        .control_dt = 1e-3,
        .duration = 10.0,
        .seed = 1,
        .controller = CTRL_PID,
        .gains =
            {
                [LOOP_X] = {.kp = 0.2, .ki = 0.0, .kd = 0.35, .out_min = -0.35, .out_max = 0.35},
                [LOOP_Z] = {.kp = 25.0, .ki = 1.0, .kd = 12.0, .out_min = -10.0, .out_max = 10.0},
                [LOOP_THETA] = {.kp = 18.0, .ki = 0.0, .kd = 1.2, .out_min = -3.0, .out_max = 3.0},
                [LOOP_PHI] = {.kp = 1.0, .ki = 0.0, .kd = 0.4, .out_min = -0.3, .out_max = 0.3},
                [LOOP_L] = {.kp = 3.0, .ki = 0.0, .kd = 0.0, .out_min = -1.0, .out_max = 1.0},
            },
        .safety =
            {
                .swing_max = 0.2618,
                .tension_min = 0.5,
                .tension_max = 15.0,
                .tilt_max = 0.6109,
                .altitude_min = 0.5,
                .pad_radius = 1.0,
                .touchdown_speed_max = 0.5,
                .saturation_time_max = 1.0,
                .action = SAFETY_WARN,
            },
        .disturb = {.turb_tau = 1.0},
        .scenario = {.touchdown_fraction = 0.5, .touchdown_time = 0.2, .touchdown_slack = 0.3},
        .hook_mass = 0.05,
        .shield = {.fallback = SHIELD_FALLBACK_PID,
                   .horizon = 1.0,
                   .margin = 0.8,
                   .recover = 1.0,
                   .dt = 0.005},
    };
    d.initial.s[ST_L] = d.ref.l;
    memcpy(d.shield.gains, d.gains, sizeof d.gains);
    return d;
}

double sim_time(const Sim *sim) {
    return (double)sim->step * sim->def.dt;
}

long sim_steps_total(const Sim *sim) {
    // the tiny slack keeps duration = k dt from losing its last step to rounding
    return (long)floor(sim->def.duration / sim->def.dt + 1e-9);
}

void sim_format_state(const State *s, char *buf, size_t n) {
    size_t off = 0;
    for (int i = 0; i < ST_COUNT && off < n; i++) {
        int w = snprintf(buf + off, n - off, "%s%s=%.17g", i ? " " : "", state_names[i], s->s[i]);
        if (w < 0) {
            break;
        }
        off += (size_t)w;
    }
}

void sim_payload(const Sim *sim, double pos[2], double vel[2]) {
    pos[0] = sim->x[X_XP];
    pos[1] = sim->x[X_ZP];
    vel[0] = sim->x[X_VXP];
    vel[1] = sim->x[X_VZP];
}

// --- events -------------------------------------------------------------------------------

const Event *sim_event(const Sim *sim, unsigned long seq) {
    return event_get(&sim->log, seq);
}

// --- stopping -------------------------------------------------------------------------------

// the larger of a and b, for values known to be numbers (fmax is a call into libm)
static inline double max_num(double a, double b) {
    return a > b ? a : b;
}

// a NaN or Inf anywhere makes the sum NaN or Inf (so would finite values near DBL_MAX,
// which are a blow-up all the same)
static inline bool finite_all(const double *v, int n) {
    double sum = 0.0;
    for (int i = 0; i < n; i++) {
        sum += v[i];
    }
    return isfinite(sum);
}

// finite_all for the sizes a step has, with the common one (the ten seed states) unrolled
static inline bool finite_state(const double *v, int n) {
    return n == ST_COUNT ? finite_all(v, ST_COUNT) : finite_all(v, n);
}

void sim_stop(Sim *sim, SimStatus status, EventKind k, double peak, const char *what,
              const State *s) {
    char st[400];
    sim_format_state(s, st, sizeof st);
    snprintf(sim->reason, sizeof sim->reason, "%s at t=%.6g s; state: %s", what, sim_time(sim), st);
    sim->status = status;
    event_push(&sim->log, k, sim_time(sim), peak, false);
}

// --- pieces of a step ----------------------------------------------------------------------

bool sim_apply_limits(const Params *p, const State *s, Input *u, bool *cut) {
    bool limited = false;
    for (int i = IN_T1; i <= IN_T4; i++) {
        double t = u->u[i];
        double c = t < 0.0 ? 0.0 : (t > p->thrust_max ? p->thrust_max : t);
        limited |= c != t;
        u->u[i] = c;
    }
    // the command is finite here, so plain comparisons do what fmin and fmax would
    double ul = u->u[IN_UL], rmax = p->winch_rate_max;
    ul = ul < -rmax ? -rmax : ul;
    ul = ul > rmax ? rmax : ul;
    *cut = false;
    if ((s->s[ST_L] >= p->length_max && ul > 0.0) || (s->s[ST_L] <= p->length_min && ul < 0.0)) {
        *cut = fabs(ul) > 1e-6;
        ul = 0.0;
    }
    u->u[IN_UL] = ul;
    return limited;
}

// set the rope rate ldot [m/s]: with the rope's impulse when taut (returned [N s]), freely
// when slack (no load, 0 returned)
static double rope_rate_set(Sim *sim, double ldot) {
    if (sim->tether == TETHER_TAUT) {
        double j = dyn_rope_rate_jump(&sim->p, &sim->s, ldot);
        dyn_payload_to_x(&sim->s, sim->x + X_XP);
        return j;
    }
    sim->s.s[ST_LD] = ldot;
    return 0.0;
}

static void release_package(Sim *sim, double t) {
    if (sim->released) {
        return;
    }
    sim->released = true;
    sim->package[0] = sim->x[X_XP];
    sim->package[1] = sim->x[X_ZP];
    // the rope now carries the empty hook
    sim->p.m_p = sim->def.hook_mass;
    sim->dc = dyn_const(&sim->p);
    event_push(&sim->log, EV_RELEASE, t, fabs(sim->package[0] - sim->def.target_x), false);
}

// the scenario's references and actions for time t
static void scenario_update(Sim *sim, double t) {
    const Scenario *sc = &sim->def.scenario;
    if (sc->nsteps == 0 || sim->manual || sim->hold) {
        return;
    }
    Reference ref = sim->ref;
    const ScnStep *st = scn_advance(&sim->player, sc, t, sim->touchdown_seen, &ref);
    sim->ref = ref;
    if (st == NULL) {
        return;
    }
    for (int k = 0; k < st->nset; k++) {
        PidGains g = sim->def.gains[st->set[k].loop];
        *pid_gain(&g, st->set[k].gain) = st->set[k].value;
        sim_set_gains(sim, st->set[k].loop, &g);
    }
    if (st->release) {
        release_package(sim, t);
    }
    if (st->controller != SCN_CTRL_KEEP) {
        sim_set_network(sim, st->controller == SCN_CTRL_NN);
    }
}

// what the controller sees: the true state sensor_delay ago, plus noise
static void measure(Sim *sim, State *meas) {
    if (sim->delay_s == 0) {
        *meas = sim->s;
    } else {
        long k = sim->step >= sim->delay_s ? sim->step - sim->delay_s : 0;
        *meas = sim->hist_s[k % SIM_DELAY_MAX];
    }
    const Disturb *d = &sim->def.disturb;
    for (int i = 0; sim->noisy && i < ST_COUNT; i++) {
        if (d->noise[i] > 0.0) {
            meas->s[i] += d->noise[i] * rng_gauss(&sim->noise);
        }
    }
}

// what the controller sees at an update: sim->meas and sim->meas_q, measured for this one
static void control_measure(Sim *sim) {
    measure(sim, &sim->meas);
    double mq = sim->q;
    if (sim->def.disturb.noise_q > 0.0) {
        mq += sim->def.disturb.noise_q * rng_gauss(&sim->noise);
    }
    sim->meas_q = mq;
}

CtrlIn sim_control_in(const Sim *sim) {
    return (CtrlIn){.t = sim_time(sim),
                    .dt = sim->def.control_dt,
                    .p = &sim->p,
                    .meas = &sim->meas,
                    .ref = &sim->ref,
                    .q = sim->meas_q,
                    .trig = &sim->trig};
}

// the controller's update on what control_measure measured
static void control_apply(Sim *sim) {
    const Params *p = &sim->p;
    CtrlIn in = sim_control_in(sim);
    Input cmd;
    bool ctrl_limited;
    if (sim->shield.on) {
        ctrl_limited = shield_control(sim, &in, &cmd);
    } else {
        sim->ctrl.ops->update(sim->ctrl.self, &in, &cmd);
        ctrl_limited = sim->ctrl.ops->limited != NULL && sim->ctrl.ops->limited(sim->ctrl.self);
    }
    if (!finite_all(cmd.u, IN_COUNT)) {
        sim_stop(sim, SIM_DIVERGED, EV_DIVERGED, 0.0, "controller output is not finite", &sim->s);
        return;
    }
    bool limited = sim_apply_limits(p, &sim->s, &cmd, &sim->winch_cut);
    limited |= ctrl_limited;
    sim->cmd = cmd;
    sim->saturated = limited;
}

// --- the stages between two steps ---------------------------------------------------------

// rope limits: a rope at a length limit is stopped there by the winch. Returns true when it
// stopped a moving rope.
static bool stage_rope_limits(Sim *sim) {
    const Params *p = &sim->p;
    State *s = &sim->s;
    bool stopped = false;
    if (s->s[ST_L] >= p->length_max || s->s[ST_L] <= p->length_min) {
        double lim = s->s[ST_L] >= p->length_max ? p->length_max : p->length_min;
        bool outward = lim == p->length_max ? s->s[ST_LD] > 0.0 : s->s[ST_LD] < 0.0;
        s->s[ST_L] = lim;
        if (sim->tether == TETHER_TAUT) {
            dyn_payload_to_x(s, sim->x + X_XP);
        }
        if (outward) {
            stopped = fabs(s->s[ST_LD]) > 1e-9;
            rope_rate_set(sim, 0.0);
        }
    }
    return stopped;
}

// actuation: the actuators act on the command actuator_delay ago; rotors start spinning at
// the first command; the algebraic winch follows u_l with the rope impulse at each jump
static void stage_actuation(Sim *sim, double t) {
    const Params *p = &sim->p;
    State *s = &sim->s;
    if (sim->delay_u == 0) {
        sim->u = sim->cmd;
    } else {
        sim->hist_u[sim->step % SIM_DELAY_MAX] = sim->cmd;
        long k = sim->step >= sim->delay_u ? sim->step - sim->delay_u : 0;
        sim->u = sim->hist_u[k % SIM_DELAY_MAX];
    }
    if (sim->step == 0 && p->rotor_tau > 0.0) {
        for (int i = 0; i < 4; i++) {
            sim->x[X_T1 + i] = sim->u.u[IN_T1 + i]; // spinning at the first command
        }
    }

    // algebraic winch: l' = u_l, with the rope impulse at each jump of u_l
    if (p->winch == WINCH_ALGEBRAIC && s->s[ST_LD] != sim->u.u[IN_UL]) {
        double j = rope_rate_set(sim, sim->u.u[IN_UL]);
        if (j < 0.0) {
            event_pulse(&sim->log, EV_ROPE_PUSH, t, j);
        }
    }
}

// tension: the wind of the step, then the closed form inside the derivative or the seed's
// iteration frozen over the step; a rope that would push goes slack. Sets sim->q and k1;
// *q_taut is what the taut rope would carry, *pushes whether that is a push.
static SimStatus stage_tension(Sim *sim, double t, double *q_taut, bool *pushes) {
    const Params *p = &sim->p;
    State *s = &sim->s;
    wind_sample(&sim->def.disturb, &sim->turb, t, sim->def.dt, sim->wind);
    DynCtx ctx = {.p = p,
                  .c = &sim->dc,
                  .u = &sim->u,
                  .wind = {sim->wind[0], sim->wind[1]},
                  .mode = sim->tether,
                  .trig = &sim->trig};
    dyn_ctx_finish(&ctx);
    if (p->tension == TENSION_ITERATE && sim->tether == TETHER_TAUT) {
        double q0 = sim->step == 0 ? p->m_p * p->g * qt_cos(s->s[ST_PHI]) : sim->q;
        if (dyn_tension_iterate(p, s, &sim->u, q0, &ctx.q_frozen) != 0) {
            char what[160];
            snprintf(what, sizeof what,
                     "tension iteration does not converge (slope m_p/m_q = %.3g >= 1; "
                     "use model.tension: exact)",
                     p->m_p / p->m_q);
            sim_stop(sim, SIM_ITER_FAILED, EV_ITER_FAILED, p->m_p / p->m_q, what, s);
            return sim->status;
        }
    }
    double q = dyn_derivs_x(&ctx, sim->x, sim->k1);
    bool rope_pushes = sim->tether == TETHER_TAUT && q < 0.0;
    if (rope_pushes && p->slack) {
        // a rope cannot push: it goes slack and the payload flies free
        sim->tether = TETHER_FREE;
        ctx.mode = TETHER_FREE;
        dyn_derivs_x(&ctx, sim->x, sim->k1);
    }
    sim->q = sim->tether == TETHER_TAUT ? q : 0.0;
    *q_taut = q;
    *pushes = rope_pushes;
    // past dyn_size the derivative is zeros, which cannot change the sum
    if (!isfinite(q) || !finite_state(sim->k1, dyn_size(&ctx))) {
        sim_stop(sim, SIM_DIVERGED, EV_DIVERGED, 0.0, "state derivative is not finite", s);
        return sim->status;
    }

    // the seed's iteration beside the exact tension, for teaching
    if (sim->def.tension_check && !sim->check_failed && sim->tether == TETHER_TAUT) {
        double q0 = sim->step == 0 ? q : sim->q_check;
        if (dyn_tension_iterate(p, s, &sim->u, q0, &sim->q_check) != 0) {
            sim->check_failed = true;
            event_push(&sim->log, EV_ITER_CHECK, t, p->m_p / p->m_q, false);
        }
    }
    return SIM_OK;
}

// statistics of this state: slack and saturation events, the extremes and the settling
static void stage_statistics(Sim *sim, double t, double q, bool rope_pushes) {
    SimStats *st = &sim->stats;
    const State *s = &sim->s;
    double phi = s->s[ST_PHI];
    bool slack = !sim->released && (sim->tether == TETHER_FREE || rope_pushes);
    event_track(&sim->log, EV_SLACK, slack, t, q);
    st->slack_count = sim->log.per_kind[EV_SLACK];
    double tmax = max_num(max_num(sim->u.u[IN_T1], sim->u.u[IN_T2]),
                          max_num(sim->u.u[IN_T3], sim->u.u[IN_T4]));
    event_track(&sim->log, EV_SATURATION, sim->saturated, t, tmax);
    sim->sat_run = sim->saturated ? sim->sat_run + (sim->step > 0 ? sim->def.dt : 0.0) : 0.0;
    if (sim->step == 0 || sim->q < st->q_min) {
        st->q_min = sim->q;
    }
    if (sim->step == 0 || sim->q > st->q_max) {
        st->q_max = sim->q;
    }
    st->phi_absmax = max_num(st->phi_absmax, fabs(phi));
    double err[LOOP_COUNT] = {
        [LOOP_X] = s->s[ST_XQ] - sim->ref.x, [LOOP_Z] = s->s[ST_ZQ] - sim->ref.z,
        [LOOP_THETA] = s->s[ST_TH],          [LOOP_PHI] = phi,
        [LOOP_L] = s->s[ST_L] - sim->ref.l,
    };
    for (int k = 0; k < LOOP_COUNT; k++) {
        st->settled[k] = fabs(err[k]) <= sim_settle_band[k];
        if (!st->settled[k]) {
            st->settle[k] = t;
        }
    }
}

static SimStatus sim_prepare_rest(Sim *sim, double t, bool stopped);

// everything between two steps, stage by stage: rope limits, sensors and scenario, the
// controller, actuation, tension, statistics, the safety monitor (with sim->pause_control,
// up to the controller's update when one is due: sim_resume runs the rest).
// On return (s, u, q, x, k1) describe the start of the next step.
static SimStatus sim_prepare(Sim *sim) {
    double t = sim_time(sim);
    bool stopped = stage_rope_limits(sim);

    if (sim->delay_s > 0) {
        sim->hist_s[sim->step % SIM_DELAY_MAX] = sim->s;
    }
    safety_touchdown_detect(sim, t);
    scenario_update(sim, t);

    if (sim->ctrl_every == 1 || sim->step % sim->ctrl_every == 0) {
        control_measure(sim);
        if (sim->pause_control) {
            sim->paused = true;
            sim->paused_stopped = stopped;
            return SIM_OK;
        }
        control_apply(sim);
        if (sim->status != SIM_OK) {
            return sim->status;
        }
    }
    return sim_prepare_rest(sim, t, stopped);
}

// the stages after the controller's update at t; stopped: the rope limit stopped the rope
static SimStatus sim_prepare_rest(Sim *sim, double t, bool stopped) {
    // the limit stopped the rope, or the winch command that would have gone past it
    event_track(&sim->log, EV_LENGTH_LIMIT, stopped || sim->winch_cut, t, sim->s.s[ST_L]);

    stage_actuation(sim, t);
    double q = 0.0;
    bool rope_pushes = false;
    if (stage_tension(sim, t, &q, &rope_pushes) != SIM_OK) {
        return sim->status;
    }
    stage_statistics(sim, t, q, rope_pushes);
    safety_check(sim, t);
    return sim->status;
}

SimStatus sim_resume(Sim *sim) {
    if (!sim->paused) {
        return sim->status;
    }
    sim->paused = false;
    control_apply(sim);
    if (sim->status != SIM_OK) {
        return sim->status;
    }
    return sim_prepare_rest(sim, sim_time(sim), sim->paused_stopped);
}

// the context of the step from the current state (what the integration holds fixed)
static inline void step_ctx(const Sim *sim, DynCtx *ctx) {
    *ctx = (DynCtx){.p = &sim->p,
                    .c = &sim->dc,
                    .u = &sim->u,
                    .q_frozen = sim->q,
                    .wind = {sim->wind[0], sim->wind[1]},
                    .mode = sim->tether};
    dyn_ctx_finish(ctx);
}

// after the integration of n entries of x: the clock, the divergence check (back to before
// on a NaN or Inf), the contacts and everything up to the next step
static inline SimStatus step_after(Sim *sim, const State *before, double vx_before, int n) {
    if (sim->saturated) {
        sim->stats.sat_time += sim->def.dt;
    }
    sim->step++;
    double t = sim_time(sim);
    if (!finite_state(sim->x, n)) {
        char what[96];
        snprintf(what, sizeof what, "state became NaN or Inf in the step from t=%.6g s",
                 (double)(sim->step - 1) * sim->def.dt);
        sim->s = *before;
        sim_stop(sim, SIM_DIVERGED, EV_DIVERGED, 0.0, what, before);
        return sim->status;
    }
    if (!contact_resolve(sim, t, vx_before)) {
        return sim->status;
    }
    return sim_prepare(sim);
}

SimStatus sim_step(Sim *sim) {
    if (sim->status != SIM_OK) {
        return sim->status;
    }
    DynCtx ctx;
    step_ctx(sim, &ctx);
    State before = sim->s;
    double vx_before = sim->x[X_VXP];
    sim->touchdown_now = -1.0;
    int n = dyn_size(&ctx);
    if (n == ST_COUNT) {
        // the common size, as a constant so that the stages unroll
        rk4_step(dyn_derivs_x_rk4, &ctx, sim->x, sim->k1, ST_COUNT, sim->def.dt);
    } else {
        rk4_step(dyn_derivs_x_rk4, &ctx, sim->x, sim->k1, n, sim->def.dt);
    }
    return step_after(sim, &before, vx_before, n);
}

bool sim_step_plain(const Sim *sim) {
    const Params *p = &sim->p;
    DynCtx ctx;
    step_ctx(sim, &ctx);
    return sim->status == SIM_OK && sim->tether == TETHER_TAUT && !ctx.aero &&
           dyn_size(&ctx) == ST_COUNT && p->tension == TENSION_EXACT &&
           p->winch == WINCH_FIRST_ORDER && p->rope_damping == 0.0;
}

SimStatus sim_step_integrated(Sim *sim, const State *before) {
    sim->touchdown_now = -1.0;
    return step_after(sim, before, sim->x[X_VXP], ST_COUNT);
}

// --- set-up ------------------------------------------------------------------------------

void sim_set_controller(Sim *sim, Controller ctrl) {
    if (ctrl.ops == NULL) {
        ctrl = (Controller){.ops = ctrl_kinds[sim->kind].ops, .self = &sim->store};
    }
    sim->ctrl = ctrl;
}

int sim_set_network(Sim *sim, bool on) {
    if (sim->ctrl.ops->engage == NULL) {
        return -1;
    }
    CtrlView v;
    ctrl_observe(&sim->ctrl, &v);
    if (v.net.active != on) {
        sim->ctrl.ops->engage(sim->ctrl.self, on);
        event_pulse(&sim->log, on ? EV_CTRL_NN : EV_CTRL_PID, sim_time(sim), 0.0);
    }
    return 0;
}

const double *sim_network_outputs(const Sim *sim) {
    const NnCtrl *n = &sim->store.nn;
    bool ours = sim->kind == CTRL_NN && sim->ctrl.self == (const void *)&sim->store;
    return ours && n->active ? n->y : NULL;
}

void sim_set_reference(Sim *sim, const Reference *ref) {
    sim->ref = *ref;
    if (sim->def.scenario.nsteps > 0 && sim->player.step < sim->def.scenario.nsteps) {
        sim->manual = true;
    }
}

void sim_resume_scenario(Sim *sim) {
    if (!sim->manual) {
        return;
    }
    // the step in progress starts over from where the references are now
    sim->manual = false;
    sim->player.from = sim->ref;
    sim->player.t_start = sim_time(sim);
}

void sim_set_state(Sim *sim, const State *s) {
    sim->s = *s;
    sim->tether = TETHER_TAUT;
    qt_trig_forget(&sim->trig);
    dyn_payload_to_x(&sim->s, sim->x + X_XP);
    sim->r = sim->s.s[ST_L];
    sim->rdot = sim->s.s[ST_LD];
    sim_prepare(sim);
}

void sim_set_gains(Sim *sim, Loop loop, const PidGains *g) {
    sim->def.gains[loop] = *g;
    if (sim->ctrl.ops->set_gains != NULL) {
        sim->ctrl.ops->set_gains(sim->ctrl.self, loop, g);
    }
    shield_set_gains(sim, loop, g);
}

void sim_reset(Sim *sim) {
    sim->p = sim->def.params;
    sim->dc = dyn_const(&sim->p);
    memset(sim->x, 0, sizeof sim->x);
    sim->s = sim->def.initial;
    sim->ref = sim->def.ref;
    sim->step = 0;
    sim->q = 0.0;
    sim->u = sim->cmd = (Input){0};
    qt_trig_forget(&sim->trig);
    dyn_payload_to_x(&sim->s, sim->x + X_XP);
    sim->tether = TETHER_TAUT;
    sim->r = sim->s.s[ST_L];
    sim->rdot = sim->s.s[ST_LD];
    sim->landed = sim->released = false;
    sim->package[0] = sim->package[1] = 0.0;
    sim->wind[0] = sim->wind[1] = 0.0;
    sim->saturated = sim->winch_cut = sim->manual = sim->hold = sim->touchdown_seen = false;
    sim->low_q_time = sim->sat_run = sim->q_check = 0.0;
    sim->touchdown_now = -1.0;
    sim->check_failed = sim->paused = false;
    sim->status = SIM_OK;
    sim->reason[0] = '\0';
    memset(&sim->log, 0, sizeof sim->log);
    sim->stats = (SimStats){.touchdown_speed = -1.0};
    turb_init(&sim->turb, sim->def.seed);
    rng_seed(&sim->noise, sim->def.seed, 2);
    scn_start(&sim->player, 0.0, &sim->ref);
    sim->ctrl.ops->reset(sim->ctrl.self);
    shield_reset(sim);
    for (int l = 0; sim->ctrl.ops->set_gains != NULL && l < LOOP_COUNT; l++) {
        sim->ctrl.ops->set_gains(sim->ctrl.self, (Loop)l, &sim->def.gains[l]);
    }
    // the quad may start on the ground
    contact_quad_ground(sim, 0.0);
    sim_prepare(sim);
}

int sim_init(Sim *sim, const SimDef *def) {
    memset(sim, 0, sizeof *sim);
    sim->def = *def;
    double ratio = def->control_dt / def->dt;
    sim->ctrl_every = (long)llround(ratio);
    if (!(def->dt > 0.0) || sim->ctrl_every < 1 || fabs(ratio - (double)sim->ctrl_every) > 1e-6) {
        snprintf(sim->reason, sizeof sim->reason,
                 "control_dt (%g s) must be a whole multiple of dt (%g s)", def->control_dt,
                 def->dt);
        return -1;
    }
    if (!(def->initial.s[ST_L] > 0.0)) {
        snprintf(sim->reason, sizeof sim->reason, "initial rope length must be > 0");
        return -1;
    }
    for (int i = 0; i < ST_COUNT; i++) {
        sim->noisy |= def->disturb.noise[i] > 0.0;
    }
    sim->delay_s = llround(def->disturb.sensor_delay / def->dt);
    sim->delay_u = llround(def->disturb.actuator_delay / def->dt);
    if (sim->delay_s >= SIM_DELAY_MAX || sim->delay_u >= SIM_DELAY_MAX) {
        snprintf(sim->reason, sizeof sim->reason, "delays must be under %d steps", SIM_DELAY_MAX);
        return -1;
    }
    sim->kind = def->controller;
    if ((def->nn.net != NULL || def->nn.external) && def->controller != CTRL_OPEN_LOOP) {
        sim->kind = CTRL_NN;
        double every = def->nn.period / def->control_dt;
        if (def->nn.period != 0.0 && (!(every >= 0.5) || fabs(every - round(every)) > 1e-6)) {
            snprintf(sim->reason, sizeof sim->reason,
                     "the network's period (%g s) must be a whole multiple of control_dt (%g s)",
                     def->nn.period, def->control_dt);
            return -1;
        }
    } else if (def->controller == CTRL_NN) {
        snprintf(sim->reason, sizeof sim->reason, "controller type nn needs a network");
        return -1;
    }
    Controller ctrl;
    if (ctrl_make(sim->kind, &sim->store, &sim->def, &ctrl) != 0) {
        snprintf(sim->reason, sizeof sim->reason, "unknown controller type %d",
                 (int)def->controller);
        return -1;
    }
    sim_set_controller(sim, ctrl);
    if (def->shield.enabled) {
        char why[160];
        if (shield_step_check(def->shield.dt, def->control_dt, why, sizeof why) != 0) {
            snprintf(sim->reason, sizeof sim->reason, "%s", why);
            return -1;
        }
    }
    shield_setup(sim);
    sim_reset(sim);
    return 0;
}
