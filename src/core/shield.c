#include "shield.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rk4.h"
#include "safety.h"
#include "sim_internal.h"

const char *const shield_fallback_names[SHIELD_FALLBACK_COUNT + 1] = {
    [SHIELD_FALLBACK_PID] = "pid",
    [SHIELD_FALLBACK_HOLD] = "hold",
    [SHIELD_FALLBACK_COUNT] = NULL,
};

const size_t shield_gain_field[SHIELD_GAIN_FIELDS] = {
    offsetof(PidGains, kp),      offsetof(PidGains, ki),      offsetof(PidGains, kd),
    offsetof(PidGains, out_min), offsetof(PidGains, out_max), offsetof(PidGains, tf),
};

// the rules a look-ahead can judge over a horizon (the touchdown and saturation rules need
// contacts and histories the light model does not have)
static const int judged_rules[] = {SAFETY_RULE_SWING, SAFETY_RULE_TENSION, SAFETY_RULE_OVERLOAD,
                                   SAFETY_RULE_TILT, SAFETY_RULE_ALTITUDE};

// --- the light model ----------------------------------------------------------------------

// a whole number of times, within the tolerance the run's own periods have
static bool whole(double ratio) {
    return ratio >= 1.0 - 1e-6 && fabs(ratio - round(ratio)) <= 1e-6;
}

int shield_step_check(double h, double control_dt, char *why, size_t n) {
    if (!(h > 0.0) || !(whole(control_dt / h) || whole(h / control_dt))) {
        snprintf(why, n,
                 "controller.shield.dt (%g s) and sim.control_dt (%g s): one must be a whole "
                 "multiple of the other",
                 h, control_dt);
        return -1;
    }
    return 0;
}

static void model_ctx(const ShieldModel *m, DynCtx *ctx) {
    *ctx = (DynCtx){.p = &m->p, .c = &m->dc, .u = &m->cmd, .mode = TETHER_TAUT};
    dyn_ctx_finish(ctx);
}

// the stages before a step, as sim_prepare has them for a taut rope and no disturbances:
// rope limits, the controller when due (on the tension of the step before, as the run's
// sensors see it), the actuator limits, the algebraic winch's jump, the tension and k1
static void model_prepare(ShieldModel *m) {
    const Params *p = &m->p;
    State *s = (State *)m->x;
    if (s->s[ST_L] >= p->length_max || s->s[ST_L] <= p->length_min) {
        double lim = s->s[ST_L] >= p->length_max ? p->length_max : p->length_min;
        bool outward = lim == p->length_max ? s->s[ST_LD] > 0.0 : s->s[ST_LD] < 0.0;
        s->s[ST_L] = lim;
        if (outward) {
            dyn_rope_rate_jump(p, s, 0.0);
        }
        dyn_payload_to_x(s, m->x + X_XP);
    }
    if (m->k % m->steps_per_ctrl == 0) {
        CtrlIn in = {.t = m->t, .dt = m->control_dt, .p = p, .meas = s, .ref = &m->ref, .q = m->q};
        Input cmd = m->cmd;
        for (long i = 0; i < m->ctrl_per_step; i++) {
            m->ctrl.ops->update(m->ctrl.self, &in, &cmd);
        }
        bool cut;
        sim_apply_limits(p, s, &cmd, &cut);
        m->cmd = cmd;
    }
    if (p->winch == WINCH_ALGEBRAIC && s->s[ST_LD] != m->cmd.u[IN_UL]) {
        dyn_rope_rate_jump(p, s, m->cmd.u[IN_UL]);
        dyn_payload_to_x(s, m->x + X_XP);
    }
    DynCtx ctx;
    model_ctx(m, &ctx);
    m->q = dyn_derivs_x(&ctx, m->x, m->k1);
}

void shield_model_start(ShieldModel *m, const Params *p, const State *s, double q,
                        const Reference *ref, const Input *cmd, double t) {
    m->p = *p;
    m->p.tension = TENSION_EXACT; // the closed form: nothing frozen over a step to carry along
    m->dc = dyn_const(&m->p);
    memset(m->x, 0, sizeof m->x);
    memcpy(m->x, s->s, sizeof s->s);
    for (int i = 0; i < 4; i++) {
        m->x[X_T1 + i] = cmd->u[IN_T1 + i]; // rotors (when they lag): at the command in force
    }
    dyn_payload_to_x(s, m->x + X_XP);
    m->ref = *ref;
    m->cmd = *cmd;
    m->q = q;
    m->t = t;
    m->k = 0;
    model_prepare(m);
}

void shield_model_step(ShieldModel *m) {
    DynCtx ctx;
    model_ctx(m, &ctx);
    int n = dyn_size(&ctx);
    if (n == ST_COUNT) {
        rk4_step(dyn_derivs_x_rk4, &ctx, m->x, m->k1, ST_COUNT, m->h);
    } else {
        rk4_step(dyn_derivs_x_rk4, &ctx, m->x, m->k1, n, m->h);
    }
    m->k++;
    m->t += m->h;
    model_prepare(m);
}

// --- the look-ahead -----------------------------------------------------------------------

// judge the model's state against the judged rules at margin; *v keeps the closest call
static bool judge(const ShieldModel *m, const SafetyLimits *lim, SafetyPoint *pt, double floor,
                  double ahead, ShieldVerdict *v) {
    double margin[SAFETY_RULE_COUNT], norm[SAFETY_RULE_COUNT];
    pt->s = shield_model_state(m);
    pt->q = m->q;
    bool finite = isfinite(m->q);
    for (int i = 0; i < ST_COUNT; i++) {
        finite &= isfinite(m->x[i]);
    }
    if (!finite) {
        *v =
            (ShieldVerdict){.judged = true, .rule = SAFETY_RULE_COUNT, .norm = -1.0, .when = ahead};
        return false;
    }
    safety_point_margins(lim, pt, margin, norm);
    for (size_t j = 0; j < sizeof judged_rules / sizeof judged_rules[0]; j++) {
        int k = judged_rules[j];
        if (norm[k] < v->norm) {
            v->norm = norm[k];
            v->rule = k;
            v->when = ahead;
        }
    }
    return v->norm >= floor;
}

// the look-ahead from the run's measured state under the primary's actions
static ShieldVerdict predict(Sim *sim, const CtrlIn *in) {
    Shield *sh = &sim->shield;
    ShieldModel *m = &sh->model;
    ShieldVerdict v = {.norm = INFINITY, .rule = SAFETY_RULE_SWING};
    // the model is a taut rope over the air with a controller it can copy
    if (sim->tether != TETHER_TAUT || sim->landed || ctrl_copy(&m->ctrl, &sim->ctrl) != 0) {
        return v;
    }
    const ShieldDef *d = &sim->def.shield;
    SafetyPoint pt = {.ground_z = sim->p.ground_z,
                      .touchdown_now = -1.0,
                      .pad_x = sim->def.pad_x,
                      .attached = !sim->released,
                      .airborne = true,
                      .ground = sim->p.ground,
                      .flying = true};
    double floor = 1.0 - d->margin;
    long n = lround(d->horizon / m->h);
    v.judged = true;
    shield_model_start(m, &sim->p, in->meas, in->q, in->ref, &sim->cmd, in->t);
    bool safe = judge(m, &sim->def.safety, &pt, floor, 0.0, &v);
    for (long i = 1; i <= n && safe; i++) {
        shield_model_step(m);
        safe = judge(m, &sim->def.safety, &pt, floor, (double)i * m->h, &v);
    }
    v.safe = safe;
    return v;
}

// --- hand-overs ---------------------------------------------------------------------------

// the violation event of what v names (the rule, or diverged)
static int cause_of(const ShieldVerdict *v) {
    return v->rule < SAFETY_RULE_COUNT ? (int)safety_rules[v->rule].kind : (int)EV_DIVERGED;
}

static void take_over(Sim *sim, const ShieldVerdict *v, double t) {
    Shield *sh = &sim->shield;
    sh->shielded = true;
    sh->safe_for = 0.0;
    sh->interventions++;
    const State *s = &sim->meas;
    sh->hold_ref = (Reference){.x = s->s[ST_XQ], .z = s->s[ST_ZQ], .l = s->s[ST_L]};
    Event *e = event_push(&sim->log, EV_SHIELD, t, v->norm, true);
    e->cause = cause_of(v);
}

static void hand_back(Sim *sim, double t) {
    sim->shield.shielded = false;
    event_change(&sim->log, EV_SHIELD, false, t, 0.0);
}

bool shield_control(Sim *sim, const CtrlIn *in, Input *cmd) {
    Shield *sh = &sim->shield;
    double t = in->t;
    bool check = sh->count == 0;
    sh->count = (sh->count + 1) % sh->every;
    if (check) {
        sh->last = predict(sim, in);
        sh->checks += sh->last.judged;
    }
    // the primary flies or shadows
    Input up, uf;
    sim->ctrl.ops->update(sim->ctrl.self, in, &up);
    bool finite = true;
    for (int i = 0; i < IN_COUNT; i++) {
        finite &= isfinite(up.u[i]);
    }
    if (!finite && !sh->shielded) {
        ShieldVerdict bad = {.judged = true, .rule = SAFETY_RULE_COUNT, .norm = -1.0};
        take_over(sim, &bad, t);
    } else if (check && sh->last.judged) {
        if (!sh->shielded && !sh->last.safe) {
            take_over(sim, &sh->last, t);
        } else if (sh->shielded && !sh->last.safe) {
            sh->safe_for = 0.0;
            event_change(&sim->log, EV_SHIELD, true, t, sh->last.norm);
        } else if (sh->shielded) {
            sh->safe_for += (double)sh->every * sim->def.control_dt;
            if (sh->safe_for >= sim->def.shield.recover - 1e-9) {
                hand_back(sim, t);
            }
        }
    }
    // the fallback flies or shadows (hold: on the position of the take-over while it flies)
    CtrlIn inf = *in;
    bool hold = sim->def.shield.fallback == SHIELD_FALLBACK_HOLD && sh->shielded;
    inf.ref = hold ? &sh->hold_ref : in->ref;
    cascade_ops.update(&sh->fallback, &inf, &uf);
    if (sh->shielded) {
        sh->t_fallback += sim->def.control_dt;
        *cmd = uf;
        return sh->fallback.mixer_limited;
    }
    sh->t_primary += sim->def.control_dt;
    *cmd = up;
    return sim->ctrl.ops->limited != NULL && sim->ctrl.ops->limited(sim->ctrl.self);
}

// --- set-up -------------------------------------------------------------------------------

void shield_setup(Sim *sim) {
    Shield *sh = &sim->shield;
    const ShieldDef *d = &sim->def.shield;
    ShieldModel *m = &sh->model;
    char why[8];
    sh->ok = shield_step_check(d->dt, sim->def.control_dt, why, sizeof why) == 0 &&
             d->horizon > 0.0 && d->margin > 0.0 && d->margin <= 1.0;
    m->h = d->dt;
    m->control_dt = sim->def.control_dt;
    double r = sim->def.control_dt / d->dt;
    m->steps_per_ctrl = r >= 1.0 - 1e-6 ? lround(r) : 1;
    m->ctrl_per_step = r >= 1.0 - 1e-6 ? 1 : lround(1.0 / r);
    if (ctrl_make(sim->kind, &m->store, &sim->def, &m->ctrl) != 0) {
        sh->ok = false;
    }
    // a check at every network period, and at least shield.dt apart
    double period = sim->kind == CTRL_NN ? sim->def.nn.period : 0.0;
    period = period > d->dt ? period : d->dt;
    long every = lround(period / sim->def.control_dt);
    sh->every = every > 1 ? every : 1;
}

void shield_reset(Sim *sim) {
    Shield *sh = &sim->shield;
    sh->on = sim->def.shield.enabled && sh->ok;
    sh->shielded = false;
    cascade_init(&sh->fallback, sim->def.shield.gains);
    sh->hold_ref = sim->ref;
    sh->count = 0;
    sh->safe_for = 0.0;
    sh->last = (ShieldVerdict){0};
    sh->t_primary = sh->t_fallback = 0.0;
    sh->interventions = sh->checks = 0;
}

void shield_set_gains(Sim *sim, Loop loop, const PidGains *g) {
    PidGains *fb = &sim->def.shield.gains[loop];
    unsigned own = sim->def.shield.own[loop];
    if (own == (1u << SHIELD_GAIN_FIELDS) - 1) {
        return; // all its own
    }
    for (int f = 0; f < SHIELD_GAIN_FIELDS; f++) {
        if (!(own & 1u << f)) {
            memcpy((char *)fb + shield_gain_field[f], (const char *)g + shield_gain_field[f],
                   sizeof(double));
        }
    }
    cascade_ops.set_gains(&sim->shield.fallback, loop, fb);
}

int sim_set_shield(Sim *sim, bool on) {
    Shield *sh = &sim->shield;
    if (!sh->ok) {
        return -1;
    }
    if (on == sh->on) {
        return 0;
    }
    if (!on && sh->shielded) {
        hand_back(sim, sim_time(sim));
    }
    sh->on = on;
    if (on) {
        // the fallback starts warm from the current measurement
        cascade_ops.reset(&sh->fallback);
        sh->count = 0;
        sh->safe_for = 0.0;
    }
    return 0;
}
