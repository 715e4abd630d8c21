#include "nnctrl.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "ctrlview.h"
#include "qtmath.h"

_Static_assert(NN_IO_MAX == CTRL_VIEW_NET_MAX, "a view shows every signal and output");

// --- the signals ----------------------------------------------------------------------

#define STATE_GET(fn, idx)                                                                         \
    static double fn(const CtrlIn *in) {                                                           \
        return in->meas->s[idx];                                                                   \
    }
STATE_GET(sig_xq, ST_XQ)
STATE_GET(sig_zq, ST_ZQ)
STATE_GET(sig_th, ST_TH)
STATE_GET(sig_xqd, ST_XQD)
STATE_GET(sig_zqd, ST_ZQD)
STATE_GET(sig_thd, ST_THD)
STATE_GET(sig_l, ST_L)
STATE_GET(sig_phi, ST_PHI)
STATE_GET(sig_ld, ST_LD)
STATE_GET(sig_phid, ST_PHID)
#undef STATE_GET

static double sig_xref(const CtrlIn *in) {
    return in->ref->x;
}
static double sig_zref(const CtrlIn *in) {
    return in->ref->z;
}
static double sig_lref(const CtrlIn *in) {
    return in->ref->l;
}
static double sig_ex(const CtrlIn *in) {
    return in->ref->x - in->meas->s[ST_XQ];
}
static double sig_ez(const CtrlIn *in) {
    return in->ref->z - in->meas->s[ST_ZQ];
}
static double sig_el(const CtrlIn *in) {
    return in->ref->l - in->meas->s[ST_L];
}
static double sig_q(const CtrlIn *in) {
    return in->q;
}
static double sig_sin_th(const CtrlIn *in) {
    return qt_sin(in->meas->s[ST_TH]);
}
static double sig_cos_th(const CtrlIn *in) {
    return qt_cos(in->meas->s[ST_TH]);
}
static double sig_sin_phi(const CtrlIn *in) {
    return qt_sin(in->meas->s[ST_PHI]);
}
static double sig_cos_phi(const CtrlIn *in) {
    return qt_cos(in->meas->s[ST_PHI]);
}

const NnSignalInfo nn_signal_info[NN_SIG_COUNT] = {
    [NN_SIG_XQ] = {"m", sig_xq},
    [NN_SIG_ZQ] = {"m", sig_zq},
    [NN_SIG_TH] = {"rad", sig_th},
    [NN_SIG_XQD] = {"m/s", sig_xqd},
    [NN_SIG_ZQD] = {"m/s", sig_zqd},
    [NN_SIG_THD] = {"rad/s", sig_thd},
    [NN_SIG_L] = {"m", sig_l},
    [NN_SIG_PHI] = {"rad", sig_phi},
    [NN_SIG_LD] = {"m/s", sig_ld},
    [NN_SIG_PHID] = {"rad/s", sig_phid},
    [NN_SIG_XREF] = {"m", sig_xref},
    [NN_SIG_ZREF] = {"m", sig_zref},
    [NN_SIG_LREF] = {"m", sig_lref},
    [NN_SIG_EX] = {"m", sig_ex},
    [NN_SIG_EZ] = {"m", sig_ez},
    [NN_SIG_EL] = {"m", sig_el},
    [NN_SIG_Q] = {"N", sig_q},
    [NN_SIG_SIN_TH] = {"", sig_sin_th},
    [NN_SIG_COS_TH] = {"", sig_cos_th},
    [NN_SIG_SIN_PHI] = {"", sig_sin_phi},
    [NN_SIG_COS_PHI] = {"", sig_cos_phi},
};

const NnOutputInfo nn_output_info[NN_OUT_COUNT] = {
    [NN_OUT_T1] = {"N", CASCADE_ROTORS},
    [NN_OUT_T2] = {"N", CASCADE_ROTORS},
    [NN_OUT_T3] = {"N", CASCADE_ROTORS},
    [NN_OUT_T4] = {"N", CASCADE_ROTORS},
    [NN_OUT_TTOT] = {"N", CASCADE_TTOT},
    [NN_OUT_TAU] = {"N m", CASCADE_TAU},
    [NN_OUT_THETA_REF] = {"rad", CASCADE_THETA_REF},
    [NN_OUT_UL] = {"m/s", CASCADE_UL},
};

const char *const nn_signal_names[NN_SIG_COUNT + 1] = {
    [NN_SIG_XQ] = "x_q",
    [NN_SIG_ZQ] = "z_q",
    [NN_SIG_TH] = "theta",
    [NN_SIG_XQD] = "xdot_q",
    [NN_SIG_ZQD] = "zdot_q",
    [NN_SIG_THD] = "thetadot",
    [NN_SIG_L] = "l",
    [NN_SIG_PHI] = "phi",
    [NN_SIG_LD] = "ldot",
    [NN_SIG_PHID] = "phidot",
    [NN_SIG_XREF] = "x_ref",
    [NN_SIG_ZREF] = "z_ref",
    [NN_SIG_LREF] = "l_ref",
    [NN_SIG_EX] = "e_x",
    [NN_SIG_EZ] = "e_z",
    [NN_SIG_EL] = "e_l",
    [NN_SIG_Q] = "Q",
    [NN_SIG_SIN_TH] = "sin_theta",
    [NN_SIG_COS_TH] = "cos_theta",
    [NN_SIG_SIN_PHI] = "sin_phi",
    [NN_SIG_COS_PHI] = "cos_phi",
    [NN_SIG_COUNT] = NULL,
};

const char *const nn_output_names[NN_OUT_COUNT + 1] = {
    [NN_OUT_T1] = "T1",
    [NN_OUT_T2] = "T2",
    [NN_OUT_T3] = "T3",
    [NN_OUT_T4] = "T4",
    [NN_OUT_TTOT] = "T_tot",
    [NN_OUT_TAU] = "tau",
    [NN_OUT_THETA_REF] = "theta_ref",
    [NN_OUT_UL] = "u_l",
    [NN_OUT_COUNT] = NULL,
};

int nn_outputs_check(const unsigned char *out, int n, unsigned *flown, char *err, size_t errsz) {
    unsigned seen = 0, has = 0;
    if (n < 1) {
        snprintf(err, errsz, "a network needs at least one output");
        return -1;
    }
    for (int j = 0; j < n; j++) {
        if (out[j] >= NN_OUT_COUNT) {
            snprintf(err, errsz, "output %d is not a known command", j);
            return -1;
        }
        if (seen & (1u << out[j])) {
            snprintf(err, errsz, "%s is listed twice", nn_output_names[out[j]]);
            return -1;
        }
        seen |= 1u << out[j];
        has |= nn_output_info[out[j]].part;
    }
    unsigned rotors = seen & 0xFu;
    if (rotors != 0 && rotors != 0xFu) {
        snprintf(err, errsz, "give all four rotors T1, T2, T3, T4 or none of them");
        return -1;
    }
    if (rotors && (has & (CASCADE_TTOT | CASCADE_TAU | CASCADE_THETA_REF))) {
        snprintf(err, errsz,
                 "rotor thrusts T1..T4 replace the mixer: they cannot come with "
                 "T_tot, tau or theta_ref");
        return -1;
    }
    if ((has & CASCADE_TAU) && (has & CASCADE_THETA_REF)) {
        snprintf(err, errsz, "tau replaces the theta loop that theta_ref feeds: give one of them");
        return -1;
    }
    *flown = cascade_loops_flown(has);
    return 0;
}

// --- the controller ------------------------------------------------------------------------

void nnctrl_init(NnCtrl *n, const NnSpec *spec, const PidGains gains[LOOP_COUNT], bool active,
                 long every) {
    memset(n, 0, sizeof *n);
    n->spec = spec;
    cascade_init(&n->cascade, gains);
    n->active = n->active0 = active;
    n->every = every < 1 ? 1 : every;
    unsigned flown = 0;
    char err[8];
    if (nn_outputs_check(spec->out, spec->nout, &flown, err, sizeof err) != 0) {
        flown = cascade_loops_flown(0);
    }
    n->flown = flown;
    for (int j = 0; j < NN_IO_MAX; j++) {
        n->y[j] = NAN;
    }
}

void nnctrl_inputs(const NnSpec *spec, const CtrlIn *in, double *sig, double *xin) {
    for (int i = 0; i < spec->nin; i++) {
        sig[i] = nn_signal_info[spec->in[i]].get(in);
        xin[i] = (sig[i] - spec->in_offset[i]) / spec->in_scale[i];
    }
}

void nnctrl_give(NnCtrl *n, const double *y) {
    memcpy(n->ext, y, (size_t)n->spec->nout * sizeof *y);
}

bool nnctrl_due(const NnCtrl *n) {
    return n->active && n->count == 0;
}

// evaluate the network (or take the outputs given) on what the controller sees, into n->given
static void nnctrl_evaluate(NnCtrl *n, const CtrlIn *in) {
    const NnSpec *sp = n->spec;
    nnctrl_inputs(sp, in, n->sig, n->xin);
    if (sp->net != NULL) {
        nn_eval(sp->net, n->xin, n->y, n->scratch);
    } else {
        memcpy(n->y, n->ext, (size_t)sp->nout * sizeof n->y[0]);
    }
    nnctrl_store(n, n->y);
}

void nnctrl_store(NnCtrl *n, const double *y) {
    const NnSpec *sp = n->spec;
    if (y != n->y) {
        memcpy(n->y, y, (size_t)sp->nout * sizeof n->y[0]);
    }
    CascadeGiven *g = &n->given;
    g->has = 0;
    for (int j = 0; j < sp->nout; j++) {
        double c = sp->out_offset[j] + sp->out_scale[j] * n->y[j];
        NnOutput o = (NnOutput)sp->out[j];
        g->has |= nn_output_info[o].part;
        switch (o) {
        case NN_OUT_T1:
        case NN_OUT_T2:
        case NN_OUT_T3:
        case NN_OUT_T4:
            g->rotor[o - NN_OUT_T1] = c;
            break;
        case NN_OUT_TTOT:
            g->ttot = c;
            break;
        case NN_OUT_TAU:
            g->tau = c;
            break;
        case NN_OUT_THETA_REF:
            g->theta_ref = c;
            break;
        case NN_OUT_UL:
            g->ul = c;
            break;
        default:
            break;
        }
    }
}

static void nnctrl_update(void *self, const CtrlIn *in, Input *out) {
    NnCtrl *n = self;
    if (!n->active) {
        cascade_fly(&n->cascade, in, NULL, out);
        return;
    }
    if (n->count == 0) {
        nnctrl_evaluate(n, in);
    }
    n->count = (n->count + 1) % n->every;
    cascade_fly(&n->cascade, in, &n->given, out);
}

static void nnctrl_reset(void *self) {
    NnCtrl *n = self;
    cascade_ops.reset(&n->cascade);
    n->active = n->active0;
    n->count = 0;
    n->given = (CascadeGiven){0};
    for (int j = 0; j < NN_IO_MAX; j++) {
        n->sig[j] = n->xin[j] = 0.0;
        n->y[j] = NAN;
    }
}

static void nnctrl_engage(void *self, bool own) {
    NnCtrl *n = self;
    if (own == n->active) {
        return;
    }
    n->active = own;
    if (own) {
        n->count = 0; // the network evaluates at the next update
        return;
    }
    // the loops the network had replaced take over from zero: no integral, and a derivative
    // filter that starts from the current measurement
    for (int k = 0; k < LOOP_COUNT; k++) {
        if (!(n->flown & (1u << k))) {
            pid_reset(&n->cascade.loop[k]);
        }
    }
    for (int j = 0; j < NN_IO_MAX; j++) {
        n->y[j] = NAN;
    }
}

static bool nnctrl_limited(const void *self) {
    const NnCtrl *n = self;
    return n->cascade.mixer_limited;
}

static void nnctrl_observe(const void *self, CtrlView *v) {
    const NnCtrl *n = self;
    const NnSpec *sp = n->spec;
    cascade_ops.observe(&n->cascade, v);
    v->name = n->active ? nnctrl_ops.name : cascade_ops.name;
    unsigned flown = n->active ? n->flown : cascade_loops_flown(0);
    for (int k = 0; k < LOOP_COUNT; k++) {
        v->row[k].idle = !(flown & (1u << k));
    }
    v->has_pitch_ref = (flown & (1u << LOOP_THETA)) != 0;
    if (!v->has_pitch_ref) {
        v->pitch_ref = 0.0;
    }
    CtrlNetView *w = &v->net;
    w->present = true;
    w->active = n->active;
    w->nin = sp->nin;
    w->nout = sp->nout;
    w->flown = flown;
    for (int i = 0; i < sp->nin; i++) {
        w->in_name[i] = nn_signal_names[sp->in[i]];
        w->in_unit[i] = nn_signal_info[sp->in[i]].unit;
        w->in_value[i] = n->sig[i];
        w->in_norm[i] = n->xin[i];
    }
    for (int j = 0; j < sp->nout; j++) {
        w->out_name[j] = nn_output_names[sp->out[j]];
        w->out_unit[j] = nn_output_info[sp->out[j]].unit;
        w->out_raw[j] = n->active ? n->y[j] : NAN;
        w->out_cmd[j] = n->active ? sp->out_offset[j] + sp->out_scale[j] * n->y[j] : NAN;
    }
}

static void nnctrl_copy(void *dst, const void *src) {
    memcpy(dst, src, sizeof(NnCtrl));
}

static void nnctrl_set_gains(void *self, Loop loop, const PidGains *g) {
    NnCtrl *n = self;
    pid_set_gains(&n->cascade.loop[loop], g);
}

const ControllerOps nnctrl_ops = {
    .name = "nn",
    .reset = nnctrl_reset,
    .update = nnctrl_update,
    .limited = nnctrl_limited,
    .observe = nnctrl_observe,
    .copy = nnctrl_copy,
    .set_gains = nnctrl_set_gains,
    .engage = nnctrl_engage,
};
