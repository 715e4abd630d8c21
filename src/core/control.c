#include "control.h"

#include <math.h>

#include "mixer.h"
#include "qtmath.h"

void cascade_init(Cascade *c, const PidGains gains[LOOP_COUNT]) {
    *c = (Cascade){0};
    for (int k = 0; k < LOOP_COUNT; k++) {
        pid_init(&c->loop[k], &gains[k]);
    }
}

static void cascade_reset(void *self) {
    Cascade *c = self;
    for (int k = 0; k < LOOP_COUNT; k++) {
        pid_reset(&c->loop[k]);
    }
    c->theta_ref = c->ttot = c->tau = 0.0;
    c->mixer_limited = false;
}

static double clamp(double v, double lo, double hi) {
    return v < lo ? lo : (v > hi ? hi : v);
}

void cascade_fly(Cascade *c, const CtrlIn *in, const CascadeGiven *given, Input *out) {
    const double *s = in->meas->s;
    const Params *p = in->p;
    double dt = in->dt;
    unsigned has = given != NULL ? given->has : 0;
    bool rotors = has & CASCADE_ROTORS;
    bool torque = rotors || (has & CASCADE_TAU);

    // outer position loop and swing damping, both as a tilt toward +x
    if (has & CASCADE_THETA_REF) {
        c->theta_ref = given->theta_ref;
    } else if (!torque) {
        double tilt_x = pid_update(&c->loop[LOOP_X], in->ref->x, s[ST_XQ], s[ST_XQD], dt);
        double tilt_phi = pid_update(&c->loop[LOOP_PHI], 0.0, s[ST_PHI], s[ST_PHID], dt);
        const PidGains *gx = &c->loop[LOOP_X].g;
        double tilt = clamp(tilt_x - tilt_phi, gx->out_min, gx->out_max);
        c->theta_ref = -tilt;
    }

    // altitude around the hover feed-forward, compensated for the tilt
    if (has & CASCADE_TTOT) {
        c->ttot = given->ttot;
    } else if (!rotors) {
        double uz = pid_update(&c->loop[LOOP_Z], in->ref->z, s[ST_ZQ], s[ST_ZQD], dt);
        double ct = fmax(qt_trig_cos_th(in->trig, s[ST_TH]), 0.5);
        c->ttot = ((p->m_q + p->m_p) * p->g + uz) / ct;
    }

    // inner attitude loop
    if (has & CASCADE_TAU) {
        c->tau = given->tau;
    } else if (!rotors) {
        c->tau = pid_update(&c->loop[LOOP_THETA], c->theta_ref, s[ST_TH], s[ST_THD], dt);
    }

    // rope length
    out->u[IN_UL] = has & CASCADE_UL
                        ? given->ul
                        : pid_update(&c->loop[LOOP_L], in->ref->l, s[ST_L], s[ST_LD], dt);

    if (rotors) {
        c->mixer_limited = false;
        for (int i = 0; i < 4; i++) {
            out->u[IN_T1 + i] = given->rotor[i];
        }
        return;
    }
    double t[4];
    c->mixer_limited = mixer_mix(c->ttot, c->tau, p->d, p->thrust_max, t);
    for (int i = 0; i < 4; i++) {
        out->u[IN_T1 + i] = t[i];
    }
}

unsigned cascade_loops_flown(unsigned has) {
    bool rotors = has & CASCADE_ROTORS;
    bool torque = rotors || (has & CASCADE_TAU);
    unsigned flown = 0;
    if (!torque && !(has & CASCADE_THETA_REF)) {
        flown |= 1u << LOOP_X | 1u << LOOP_PHI;
    }
    if (!rotors && !(has & CASCADE_TTOT)) {
        flown |= 1u << LOOP_Z;
    }
    if (!torque) {
        flown |= 1u << LOOP_THETA;
    }
    if (!(has & CASCADE_UL)) {
        flown |= 1u << LOOP_L;
    }
    return flown;
}

static void cascade_update(void *self, const CtrlIn *in, Input *out) {
    cascade_fly(self, in, NULL, out);
}

static bool cascade_limited(const void *self) {
    const Cascade *c = self;
    return c->mixer_limited;
}

// units of each loop's output
static const char *const cascade_units[LOOP_COUNT] = {"rad", "N", "N m", "rad", "m/s"};

static void cascade_observe(const void *self, CtrlView *v) {
    const Cascade *c = self;
    v->has_pitch_ref = true;
    v->pitch_ref = c->theta_ref;
    v->nrows = LOOP_COUNT;
    for (int k = 0; k < LOOP_COUNT; k++) {
        const PidTerms *t = &c->loop[k].last;
        v->row[k] = (CtrlViewRow){
            .label = loop_names[k],
            .unit = cascade_units[k],
            .p = t->p,
            .i = t->i,
            .d = t->d,
            .out = t->out,
            .saturated = t->saturated,
            .frozen = t->frozen,
        };
    }
}

static void cascade_copy(void *dst, const void *src) {
    *(Cascade *)dst = *(const Cascade *)src;
}

static void cascade_set_gains(void *self, Loop loop, const PidGains *g) {
    Cascade *c = self;
    pid_set_gains(&c->loop[loop], g);
}

const ControllerOps cascade_ops = {
    .name = "pid",
    .reset = cascade_reset,
    .update = cascade_update,
    .limited = cascade_limited,
    .observe = cascade_observe,
    .copy = cascade_copy,
    .set_gains = cascade_set_gains,
};

void openloop_init(OpenLoop *o, const InputRow *rows, size_t n) {
    *o = (OpenLoop){.rows = rows, .n = n, .cursor = 0};
}

size_t openloop_row_at(const OpenLoop *o, size_t from, double t) {
    // times computed as step * dt may sit an ulp below a row's time: allow a hair
    double tol = 1e-9 * (1.0 + fabs(t));
    size_t k = from < o->n ? from : 0;
    if (k > 0 && o->rows[k].t > t + tol) {
        k = 0; // time went back (a reset): search from the start
    }
    while (k + 1 < o->n && o->rows[k + 1].t <= t + tol) {
        k++;
    }
    return k;
}

static void openloop_reset(void *self) {
    OpenLoop *o = self;
    o->cursor = 0;
}

static void openloop_update(void *self, const CtrlIn *in, Input *out) {
    OpenLoop *o = self;
    if (o->n == 0) {
        *out = (Input){0};
        return;
    }
    o->cursor = openloop_row_at(o, o->cursor, in->t);
    *out = o->rows[o->cursor].u;
}

// the rows are the caller's and shared: only the cursor is state
static void openloop_copy(void *dst, const void *src) {
    *(OpenLoop *)dst = *(const OpenLoop *)src;
}

const ControllerOps openloop_ops = {
    .name = "open_loop",
    .reset = openloop_reset,
    .update = openloop_update,
    .copy = openloop_copy,
};

// --- any controller ------------------------------------------------------------------------

void ctrl_observe(const Controller *c, CtrlView *v) {
    const ControllerOps *ops = c->ops;
    *v = (CtrlView){
        .name = ops->name,
        .limited = ops->limited != NULL && ops->limited(c->self),
        .tunable = ops->set_gains != NULL,
    };
    if (ops->observe != NULL) {
        ops->observe(c->self, v);
    }
}

int ctrl_copy(const Controller *dst, const Controller *src) {
    if (dst->ops != src->ops || src->ops->copy == NULL) {
        return -1;
    }
    src->ops->copy(dst->self, src->self);
    return 0;
}
