#include "sim.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dynamics.h"
#include "rk4.h"

const char *const event_names[EV_KIND_COUNT] = {
    "slack", "rope_push", "saturation", "length_limit", "diverged", "iteration_failed",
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
                .winch_rate_max = 1.0,
                .length_min = 0.2,
                .length_max = 10.0,
                .thrust_max = 8.0,
            },
        .ref = {.x = 0.0, .z = 0.0, .l = 1.0},
        .dt = 1e-3,
        .control_dt = 1e-3,
        .duration = 10.0,
        .controller = CTRL_PID,
        .gains =
            {
                [LOOP_X] = {.kp = 0.2, .ki = 0.0, .kd = 0.35, .out_min = -0.35, .out_max = 0.35},
                [LOOP_Z] = {.kp = 25.0, .ki = 1.0, .kd = 12.0, .out_min = -10.0, .out_max = 10.0},
                [LOOP_THETA] = {.kp = 18.0, .ki = 0.0, .kd = 1.2, .out_min = -3.0, .out_max = 3.0},
                [LOOP_PHI] = {.kp = 1.0, .ki = 0.0, .kd = 0.4, .out_min = -0.3, .out_max = 0.3},
                [LOOP_L] = {.kp = 3.0, .ki = 0.0, .kd = 0.0, .out_min = -1.0, .out_max = 1.0},
            },
    };
    d.initial.s[ST_L] = d.ref.l;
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

// --- events -------------------------------------------------------------------------------

const Event *sim_event(const Sim *sim, unsigned long seq) {
    const EventLog *log = &sim->log;
    if (seq >= log->count || log->count - seq > SIM_EVENT_CAP) {
        return NULL;
    }
    return &log->ev[seq % SIM_EVENT_CAP];
}

static Event *event_open_get(Sim *sim, EventKind k) {
    unsigned long seq1 = sim->log.open_seq[k];
    if (seq1 == 0) {
        return NULL;
    }
    Event *e = (Event *)sim_event(sim, seq1 - 1);
    if (e == NULL) {
        sim->log.open_seq[k] = 0; // pushed out of the log while open
    }
    return e;
}

static Event *event_push(Sim *sim, EventKind k, double t, double value, bool open) {
    EventLog *log = &sim->log;
    Event *e = &log->ev[log->count % SIM_EVENT_CAP];
    *e = (Event){.kind = k, .t0 = t, .t1 = t, .peak = value, .open = open};
    log->count++;
    log->open_seq[k] = open ? log->count : 0;
    return e;
}

// track an interval event of kind k: active now or not, with value v (peak keeps the
// smallest when lower_is_worse, else the largest)
static void event_track(Sim *sim, EventKind k, bool active, double t, double v,
                        bool lower_is_worse) {
    Event *e = event_open_get(sim, k);
    if (active) {
        if (e == NULL) {
            event_push(sim, k, t, v, true);
            if (k == EV_SLACK) {
                sim->stats.slack_count++;
            }
            return;
        }
        e->t1 = t;
        if (lower_is_worse ? v < e->peak : v > e->peak) {
            e->peak = v;
        }
    } else if (e != NULL) {
        e->t1 = t;
        e->open = false;
        sim->log.open_seq[k] = 0;
    }
}

// --- the step -------------------------------------------------------------------------------

// a NaN or Inf anywhere makes the sum NaN or Inf (so would finite values near DBL_MAX,
// which are a blow-up all the same)
static bool state_finite(const State *s) {
    double sum = 0.0;
    for (int i = 0; i < ST_COUNT; i++) {
        sum += s->s[i];
    }
    return isfinite(sum);
}

static void sim_stop(Sim *sim, SimStatus status, EventKind k, const char *what, const State *s) {
    char st[400];
    sim_format_state(s, st, sizeof st);
    snprintf(sim->reason, sizeof sim->reason, "%s at t=%.6g s; state: %s", what, sim_time(sim), st);
    sim->status = status;
    event_push(sim, k, sim_time(sim), 0.0, false);
}

// the actuator limits of every mode: rotors in [0, thrust_max], |u_l| <= rate_max and no
// feed beyond the rope-length limits. Returns true when something was limited.
static bool apply_limits(const Params *p, const State *s, Input *u) {
    bool limited = false;
    for (int i = IN_T1; i <= IN_T4; i++) {
        double t = u->u[i];
        double c = t < 0.0 ? 0.0 : (t > p->thrust_max ? p->thrust_max : t);
        limited |= c != t;
        u->u[i] = c;
    }
    double ul = fmin(fmax(u->u[IN_UL], -p->winch_rate_max), p->winch_rate_max);
    if ((s->s[ST_L] >= p->length_max && ul > 0.0) || (s->s[ST_L] <= p->length_min && ul < 0.0)) {
        ul = 0.0;
    }
    u->u[IN_UL] = ul;
    return limited;
}

// everything between two steps: controller, winch impulses, rope stops, tension, checks.
// On return (s, u, q, k1) describe the start of the next step.
static SimStatus sim_prepare(Sim *sim) {
    const Params *p = &sim->def.params;
    State *s = &sim->s;
    double t = sim_time(sim);

    // rope at a length limit: the winch stops it (position held, rate by impulse)
    bool at_limit = false;
    if (s->s[ST_L] >= p->length_max || s->s[ST_L] <= p->length_min) {
        double lim = s->s[ST_L] >= p->length_max ? p->length_max : p->length_min;
        bool outward = lim == p->length_max ? s->s[ST_LD] > 0.0 : s->s[ST_LD] < 0.0;
        s->s[ST_L] = lim;
        if (outward) {
            dyn_rope_rate_jump(p, s, 0.0);
        }
        at_limit = true;
    }
    event_track(sim, EV_LENGTH_LIMIT, at_limit, t, s->s[ST_L], false);

    if (sim->step % sim->ctrl_every == 0) {
        CtrlIn in = {.t = t, .dt = sim->def.control_dt, .p = p, .meas = s, .ref = &sim->ref};
        Input cmd;
        sim->ctrl.ops->update(sim->ctrl.self, &in, &cmd);
        for (int i = 0; i < IN_COUNT; i++) {
            if (!isfinite(cmd.u[i])) {
                sim_stop(sim, SIM_DIVERGED, EV_DIVERGED, "controller output is not finite", s);
                return sim->status;
            }
        }
        bool limited = apply_limits(p, s, &cmd);
        if (sim->ctrl.self == &sim->cascade) {
            limited |= sim->cascade.mixer_limited;
        }
        sim->u = cmd;
        sim->saturated = limited;
    }

    // algebraic winch: l' = u_l, with the rope impulse at each jump of u_l
    if (p->winch == WINCH_ALGEBRAIC && s->s[ST_LD] != sim->u.u[IN_UL]) {
        double j = dyn_rope_rate_jump(p, s, sim->u.u[IN_UL]);
        if (j < 0.0) {
            event_push(sim, EV_ROPE_PUSH, t, j, false);
        }
    }

    // tension: closed form inside the derivative, or the seed's iteration frozen over the step
    DynCtx ctx = {.p = p, .c = &sim->dc, .u = &sim->u, .q_frozen = 0.0};
    if (p->tension == TENSION_ITERATE) {
        double q0 = sim->step == 0 ? p->m_p * p->g * cos(s->s[ST_PHI]) : sim->q;
        if (dyn_tension_iterate(p, s, &sim->u, q0, &ctx.q_frozen) != 0) {
            char what[160];
            snprintf(what, sizeof what,
                     "tension iteration does not converge (slope m_p/m_q = %.3g >= 1; "
                     "use model.tension: exact)",
                     p->m_p / p->m_q);
            sim_stop(sim, SIM_ITER_FAILED, EV_ITER_FAILED, what, s);
            return sim->status;
        }
    }
    sim->q = dyn_derivs(&ctx, s, &sim->k1);
    if (!isfinite(sim->q) || !state_finite(&sim->k1)) {
        sim_stop(sim, SIM_DIVERGED, EV_DIVERGED, "state derivative is not finite", s);
        return sim->status;
    }

    // checks and statistics of this state
    SimStats *st = &sim->stats;
    double phi = s->s[ST_PHI];
    event_track(sim, EV_SLACK, sim->q < 0.0, t, sim->q, true);
    double tmax =
        fmax(fmax(sim->u.u[IN_T1], sim->u.u[IN_T2]), fmax(sim->u.u[IN_T3], sim->u.u[IN_T4]));
    event_track(sim, EV_SATURATION, sim->saturated, t, tmax, false);
    if (sim->step == 0 || sim->q < st->q_min) {
        st->q_min = sim->q;
    }
    if (sim->step == 0 || sim->q > st->q_max) {
        st->q_max = sim->q;
    }
    st->phi_absmax = fmax(st->phi_absmax, fabs(phi));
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
    return SIM_OK;
}

SimStatus sim_step(Sim *sim) {
    if (sim->status != SIM_OK) {
        return sim->status;
    }
    DynCtx ctx = {.p = &sim->def.params, .c = &sim->dc, .u = &sim->u, .q_frozen = sim->q};
    State before = sim->s;
    rk4_step(dyn_derivs_rk4, &ctx, sim->s.s, sim->k1.s, ST_COUNT, sim->def.dt);
    if (sim->saturated) {
        sim->stats.sat_time += sim->def.dt;
    }
    sim->step++;
    if (!state_finite(&sim->s)) {
        char what[96];
        snprintf(what, sizeof what, "state became NaN or Inf in the step from t=%.6g s",
                 (double)(sim->step - 1) * sim->def.dt);
        sim->s = before;
        sim_stop(sim, SIM_DIVERGED, EV_DIVERGED, what, &before);
        return sim->status;
    }
    return sim_prepare(sim);
}

// --- set-up ------------------------------------------------------------------------------

void sim_set_controller(Sim *sim, Controller ctrl) {
    if (ctrl.ops == NULL) {
        if (sim->def.controller == CTRL_OPEN_LOOP) {
            ctrl = (Controller){.ops = &openloop_ops, .self = &sim->openloop};
        } else {
            ctrl = (Controller){.ops = &cascade_ops, .self = &sim->cascade};
        }
    }
    sim->ctrl = ctrl;
}

void sim_set_reference(Sim *sim, const Reference *ref) {
    sim->ref = *ref;
}

void sim_set_gains(Sim *sim, Loop loop, const PidGains *g) {
    sim->def.gains[loop] = *g;
    pid_set_gains(&sim->cascade.loop[loop], g);
}

void sim_reset(Sim *sim) {
    sim->s = sim->def.initial;
    sim->ref = sim->def.ref;
    sim->step = 0;
    sim->q = 0.0;
    sim->u = (Input){0};
    sim->saturated = false;
    sim->status = SIM_OK;
    sim->reason[0] = '\0';
    memset(&sim->log, 0, sizeof sim->log);
    sim->stats = (SimStats){0};
    sim->ctrl.ops->reset(sim->ctrl.self);
    sim_prepare(sim);
}

int sim_init(Sim *sim, const SimDef *def) {
    memset(sim, 0, sizeof *sim);
    sim->def = *def;
    sim->dc = dyn_const(&def->params);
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
    cascade_init(&sim->cascade, def->gains);
    openloop_init(&sim->openloop, def->rows, def->nrows);
    sim_set_controller(sim, (Controller){0});
    sim_reset(sim);
    return 0;
}
