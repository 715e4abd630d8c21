#include "model.h"

#include <math.h>
#include <stdio.h>

#include "core/nnctrl.h"

// the relative rounding allowance of every command: the controller's own arithmetic (a few
// dozen operations of half an ulp each, and the 3.5 ulp of the cosine the z loop divides by)
#define CMD_ROUND 1e-12

static const double u_unit = 0x1p-53;

double *reach_param(Params *p, ReachParam k) {
    double *const f[RP_COUNT] = {
        [RP_MQ] = &p->m_q, [RP_MP] = &p->m_p, [RP_IQ] = &p->I_q,
        [RP_G] = &p->g,    [RP_D] = &p->d,    [RP_OMEGA] = &p->winch_omega,
    };
    return f[k];
}

int reach_model_init(ReachModel *m, const SimDef *def, const bool boxed[RP_COUNT], char *err,
                     size_t errsz) {
    const Params *p = &def->params;
    const Disturb *d = &def->disturb;
    *m = (ReachModel){.def = def, .every = 1};
    Params pv = *p;
    for (int k = 0; k < RP_COUNT; k++) {
        m->par[k] = *reach_param(&pv, (ReachParam)k);
    }

    // what the model leaves out, each a reason
    const char *why = NULL;
    bool noise = d->noise_q != 0.0;
    for (int i = 0; i < ST_COUNT; i++) {
        noise |= d->noise[i] != 0.0;
    }
    if (def->controller != CTRL_PID && def->controller != CTRL_NN) {
        why = "the controller is open_loop: verify bounds the cascade and networks";
    } else if (def->shield.enabled) {
        why = "the runtime shield is on (controller.shield.enabled): its switching is not "
              "bounded";
    } else if (d->wind[0] != 0.0 || d->wind[1] != 0.0 || d->ngusts > 0 || d->turb_sigma > 0.0) {
        why = "wind, gusts or turbulence are on: verify bounds a flight without disturbances";
    } else if (noise) {
        why = "sensor noise is on: verify bounds a flight without disturbances";
    } else if (d->sensor_delay != 0.0 || d->actuator_delay != 0.0) {
        why = "a sensor or actuator delay is on: verify bounds a flight without delays";
    } else if (p->drag_q_lin != 0.0 || p->drag_q_quad != 0.0 || p->drag_p_lin != 0.0 ||
               p->drag_p_quad != 0.0 || p->rope_damping != 0.0) {
        why = "drag or rope damping is on: verify bounds the model of PHYSICS.md without them";
    } else if (p->rotor_tau != 0.0) {
        why = "rotor lag is on (disturbances.rotor_tau): verify bounds instant thrust";
    } else if (p->tension != TENSION_EXACT) {
        why = "model.tension is iterate: verify bounds the exact tension";
    } else if (p->winch != WINCH_FIRST_ORDER) {
        why = "winch.model is algebraic: verify bounds the first-order winch";
    } else if (def->scenario.nsteps > 0) {
        why = "the scenario has steps: verify bounds a flight holding one reference";
    }
    if (why != NULL) {
        snprintf(err, errsz, "cannot bound this wiring: %s", why);
        return -1;
    }

    int n = ST_COUNT;
    for (int k = 0; k < RP_COUNT; k++) {
        m->lay.par[k] = boxed[k] ? n++ : -1;
    }
    const NnSpec *sp = &def->nn;
    m->net = def->controller == CTRL_NN && sp->net != NULL;
    m->flown = cascade_loops_flown(0);
    if (def->controller == CTRL_NN && !m->net) {
        snprintf(err, errsz, "cannot bound this wiring: controller.type is nn without a model");
        return -1;
    }
    if (m->net) {
        m->nnet = sp->net;
        for (int li = 0; li < sp->net->nlayers; li++) {
            NnLayerKind kd = sp->net->layers[li].kind;
            m->smooth_net |= kd == NN_TANH || kd == NN_SIGMOID;
        }
        // pieces of each input: the most with pieces^n_in <= 81
        m->net_pieces = 1;
        for (int per = 2; per <= 9; per++) {
            double t = pow((double)per, (double)sp->net->n_in);
            if (t <= 81.0) {
                m->net_pieces = per;
            }
        }
        char e2[200];
        if (nn_outputs_check(sp->out, sp->nout, &m->flown, e2, sizeof e2) != 0) {
            snprintf(err, errsz, "cannot bound this wiring: %s", e2);
            return -1;
        }
        for (int i = 0; i < sp->nin; i++) {
            if (sp->in[i] == NN_SIG_Q) {
                snprintf(err, errsz,
                         "cannot bound this wiring: the network reads the tension Q, which the "
                         "reachability does not carry between updates");
                return -1;
            }
        }
        double r = sp->period > 0.0 ? sp->period / def->control_dt : 1.0;
        m->every = (long)floor(r + 0.5);
        if (m->every < 1) {
            m->every = 1;
        }
        for (int j = 0; j < NN_IO_MAX; j++) {
            m->lay.hold[j] = -1;
        }
        if (m->every > 1) {
            for (int j = 0; j < sp->nout; j++) {
                m->lay.hold[j] = n++;
            }
        }
    } else {
        for (int j = 0; j < NN_IO_MAX; j++) {
            m->lay.hold[j] = -1;
        }
    }
    for (int k = 0; k < LOOP_COUNT; k++) {
        bool flies = (m->flown >> k) & 1u;
        m->lay.iterm[k] = flies && def->gains[k].ki != 0.0 ? n++ : -1;
        m->lay.dterm[k] = flies && def->gains[k].tf > 0.0 ? n++ : -1;
    }
    if (n > RD_MAX) {
        snprintf(err, errsz,
                 "cannot bound this wiring: its reach state has %d entries, more than %d", n,
                 RD_MAX);
        return -1;
    }
    m->lay.n = n;
    return 0;
}

void reach_fix(const ReachModel *m, const Dv *z, const Dv *u, int ng, PlantFix *f) {
    f->ng = ng;
    for (int k = 0; k < RP_COUNT; k++) {
        if (m->lay.par[k] >= 0) {
            f->par[k] = z[m->lay.par[k]];
        } else {
            dv_const(&f->par[k], iv_pt(m->par[k]), ng);
        }
    }
    for (int i = 0; i < RU_COUNT; i++) {
        f->u[i] = u[i];
    }
    plant_fix(f);
}

static void centre(Dv *b, const Dv *pc, const Iv *X, const double *c, int n) {
    Iv v = pc->v;
    for (int j = 0; j < n; j++) {
        v = iv_add(v, iv_mul(b->g[j], iv_sub(X[j], iv_pt(c[j]))));
    }
    Iv m = iv_meet(b->v, v);
    if (!iv_empty(m)) {
        b->v = m;
    }
}

void reach_fix_centre(PlantFix *fb, const PlantFix *fc, const Iv *X, const double *c, int n) {
    for (int i = 0; i < RU_COUNT; i++) {
        centre(&fb->u[i], &fc->u[i], X, c, n);
    }
    centre(&fb->ttot, &fc->ttot, X, c, n);
    centre(&fb->tau_i, &fc->tau_i, X, c, n);
    centre(&fb->t_mq, &fc->t_mq, X, c, n);
    centre(&fb->at, &fc->at, X, c, n);
    centre(&fb->mu, &fc->mu, X, c, n);
    centre(&fb->inv_mq, &fc->inv_mq, X, c, n);
}

// --- the cascade --------------------------------------------------------------------------

// one PID loop (pid.c's pid_update) on reference ref, measurement meas and its rate: the
// output limited to the loop's bounds, the loop's memory into zn
static void pid_dv(const ReachModel *m, int loop, long k, const Dv *ref, const Dv *meas,
                   const Dv *rate, const Dv *z, Dv *zn, Dv *out, ReachDecide *d, bool box, int ng) {
    const PidGains *g = &m->def->gains[loop];
    double dt = m->def->control_dt;
    Dv e, draw, u, t;
    dv_sub(&e, ref, meas, ng);
    dv_scale(&draw, rate, iv_pt(-g->kd), ng);
    int id = m->lay.dterm[loop];
    Dv dterm = draw;
    if (id >= 0) {
        if (k > 0) {
            // dterm += dt / (tf + dt) (draw - dterm)
            Iv a = iv_div(iv_pt(dt), iv_add(iv_pt(g->tf), iv_pt(dt)));
            dv_sub(&t, &draw, &z[id], ng);
            dv_scale(&t, &t, a, ng);
            dv_add(&dterm, &z[id], &t, ng);
        }
        zn[id] = dterm;
    }
    dv_scale(&u, &e, iv_pt(g->kp), ng);
    int ii = m->lay.iterm[loop];
    if (ii >= 0) {
        dv_add(&u, &u, &z[ii], ng);
    }
    dv_add(&u, &u, &dterm, ng);
    bool active;
    dv_clamp(out, &u, g->out_min, g->out_max, &active, ng);
    if (ii < 0) {
        return;
    }
    // anti-windup: no integration while beyond a bound with the error driving further out.
    // The box pass decides the branch; where the box holds both, the smooth branch (integrate)
    // is the mean-value part and the freeze's jump, -ki e dt or nothing, goes beside it
    if (box) {
        bool can_hi = u.v.hi > g->out_max && e.v.hi > 0.0;
        bool can_lo = u.v.lo < g->out_min && e.v.lo < 0.0;
        bool must = (u.v.lo > g->out_max && e.v.lo > 0.0) || (u.v.hi < g->out_min && e.v.hi < 0.0);
        d->freeze[loop] = must ? 1 : (can_hi || can_lo ? 2 : 0);
        Iv ke = iv_mul(iv_mul_d(e.v, g->ki), iv_pt(dt));
        d->jump[loop] = iv_neg(iv_hull(iv_pt(0.0), ke));
    }
    Dv in = z[ii];
    if (d->freeze[loop] != 1) {
        dv_scale(&t, &e, iv_mul(iv_pt(g->ki), iv_pt(dt)), ng);
        dv_add(&in, &in, &t, ng);
    }
    if (d->freeze[loop] == 2) {
        in.v = iv_add(in.v, d->jump[loop]);
    }
    zn[ii] = in;
}

// a constant as a Dv
static Dv dconst(double v, int ng) {
    Dv r;
    dv_const(&r, iv_pt(v), ng);
    return r;
}

// parameter k: its entry of z where it ranges, else its value
static Dv dpar(const ReachModel *m, const Dv *z, int k, int ng) {
    return m->lay.par[k] >= 0 ? z[m->lay.par[k]] : dconst(m->par[k], ng);
}

// widen a command's value by the controller's rounding
static void cmd_round(Dv *c) {
    double r = CMD_ROUND * iv_mag(c->v) + 1e-300;
    c->v = iv_widen(c->v, r);
}

// the layers of net on x (values and gradients over ng, their rounding bounds ex) in the
// buffers a and b: returns 0 when the outputs are in a (and ea), 1 in b
static int net_layers(const Net *net, Dv *a, Dv *b, double *ea, double *eb, int ng) {
    Dv *x = a, *y = b;
    double *ex = ea, *ey = eb;
    int in_b = 0;
    for (int li = 0; li < net->nlayers; li++) {
        const NnLayer *L = &net->layers[li];
        int no = L->n_out;
        switch (L->kind) {
        case NN_DENSE:
            for (int o = 0; o < no; o++) {
                const double *wr = L->w + (size_t)o * (size_t)L->n_in;
                Dv acc;
                dv_const(&acc, iv_pt(L->b != NULL ? L->b[o] : 0.0), ng);
                double mag = L->b != NULL ? fabs(L->b[o]) : 0.0, prop = 0.0;
                for (int j = 0; j < L->n_in; j++) {
                    if (wr[j] == 0.0) {
                        continue;
                    }
                    acc.v = iv_add(acc.v, iv_mul_d(x[j].v, wr[j]));
                    for (int q = 0; q < ng; q++) {
                        acc.g[q] = iv_add(acc.g[q], iv_mul_d(x[j].g[q], wr[j]));
                    }
                    mag += fabs(wr[j]) * iv_mag(x[j].v);
                    prop += fabs(wr[j]) * ex[j];
                }
                y[o] = acc;
                ey[o] = (2.0 * (L->n_in + 4) * u_unit * mag + prop) * (1.0 + 1e-9);
            }
            break;
        case NN_AFFINE:
            for (int o = 0; o < no; o++) {
                dv_scale(&y[o], &x[o], iv_pt(L->a[o]), ng);
                dv_addc(&y[o], &y[o], iv_pt(L->b[o]), ng);
                ey[o] = fabs(L->a[o]) * ex[o] +
                        4.0 * u_unit * (fabs(L->a[o]) * iv_mag(x[o].v) + fabs(L->b[o]));
            }
            break;
        case NN_RELU:
        case NN_LEAKY_RELU: {
            double al = L->kind == NN_RELU ? 0.0 : L->alpha;
            for (int o = 0; o < no; o++) {
                Iv v = x[o].v;
                Iv fv = {v.lo >= 0.0 ? v.lo : iv_mul_d(iv_pt(v.lo), al).lo,
                         v.hi >= 0.0 ? v.hi : iv_mul_d(iv_pt(v.hi), al).hi};
                if (al > 1.0) {
                    fv = iv_hull(iv_mul_d(iv_pt(v.lo), v.lo < 0.0 ? al : 1.0),
                                 iv_mul_d(iv_pt(v.hi), v.hi < 0.0 ? al : 1.0));
                }
                Iv dv = v.lo >= 0.0 ? iv_pt(1.0)
                                    : (v.hi <= 0.0 ? iv_pt(al) : iv_hull(iv_pt(al), iv_pt(1.0)));
                dv_chain(&y[o], &x[o], fv, dv, ng);
                ey[o] = ex[o] * fmax(1.0, fabs(al));
            }
            break;
        }
        case NN_TANH:
            for (int o = 0; o < no; o++) {
                Iv tv = iv_tanh(x[o].v);
                Iv dv = iv_sub(iv_pt(1.0), iv_sqr(tv));
                dv.lo = fmax(dv.lo, 0.0);
                dv_chain(&y[o], &x[o], tv, dv, ng);
                ey[o] = ex[o] + 1e-15;
            }
            break;
        case NN_SIGMOID:
            for (int o = 0; o < no; o++) {
                Iv e = iv_exp(iv_neg(x[o].v));
                Iv sv = iv_div(iv_pt(1.0), iv_add(iv_pt(1.0), e));
                sv = iv_meet(sv, iv_mk(0.0, 1.0));
                Iv dv = iv_mul(sv, iv_sub(iv_pt(1.0), sv));
                dv = iv_meet(dv, iv_mk(0.0, 0.25));
                dv_chain(&y[o], &x[o], sv, dv, ng);
                ey[o] = 0.25 * ex[o] + 1e-15;
            }
            break;
        case NN_CLIP:
            for (int o = 0; o < no; o++) {
                bool act;
                dv_clamp(&y[o], &x[o], L->lo[o], L->hi[o], &act, ng);
                ey[o] = ex[o];
            }
            break;
        default:
            break;
        }
        Dv *tx = x;
        x = y, y = tx;
        double *te = ex;
        ex = ey, ey = te;
        in_b = !in_b;
    }
    return in_b;
}

// the box pass of a smooth network (tanh, logistic): the gradient over pieces of the inputs'
// box. Interval arithmetic gives the network's derivatives over a box a width that grows with
// the box and with every layer's sums; over PIECES^n_in pieces, each a fraction of the box,
// the hull of the pieces' derivatives is that much tighter. The outputs over z then follow by
// the chain rule through the inputs' own gradients. Into w->a (values, gradients over ng) and
// w->ea (the rounding bound: the largest over the pieces, each bounding its own inputs).
static void net_pieces(const ReachModel *m, Dv *x, double *ex, int ng, ReachNetWork *w) {
    const Net *net = m->nnet;
    int nin = net->n_in, nout = net->n_out;
    int per = m->net_pieces;
    long total = 1;
    for (int i = 0; i < nin; i++) {
        total *= per;
    }
    Iv xv[NN_IO_MAX];
    Dv xg[NN_IO_MAX];
    double xe[NN_IO_MAX];
    for (int i = 0; i < nin; i++) {
        xv[i] = x[i].v;
        xg[i] = x[i];
        xe[i] = ex[i];
    }
    Iv yv[NN_IO_MAX], yg[NN_IO_MAX][NN_IO_MAX];
    double ye[NN_IO_MAX] = {0};
    for (long pc = 0; pc < total; pc++) {
        long rest = pc;
        for (int i = 0; i < nin; i++) {
            int k = (int)(rest % per);
            rest /= per;
            double lo = xv[i].lo, hi = xv[i].hi, wd = (hi - lo) / per;
            Iv piece = {k == 0 ? lo : iv_down(lo + wd * k),
                        k == per - 1 ? hi : iv_up(lo + wd * (k + 1))};
            piece = iv_meet(piece, xv[i]);
            dv_var(&w->a[i], piece, i, nin);
            w->ea[i] = xe[i];
        }
        int out = net_layers(net, w->a, w->b, w->ea, w->eb, nin);
        const Dv *y = out ? w->b : w->a;
        const double *e = out ? w->eb : w->ea;
        for (int j = 0; j < nout; j++) {
            yv[j] = pc == 0 ? y[j].v : iv_hull(yv[j], y[j].v);
            for (int i = 0; i < nin; i++) {
                yg[j][i] = pc == 0 ? y[j].g[i] : iv_hull(yg[j][i], y[j].g[i]);
            }
            ye[j] = e[j] > ye[j] ? e[j] : ye[j];
        }
    }
    for (int j = 0; j < nout; j++) {
        Dv r;
        dv_const(&r, yv[j], ng);
        for (int i = 0; i < nin; i++) {
            for (int q = 0; q < ng; q++) {
                r.g[q] = iv_add(r.g[q], iv_mul(yg[j][i], xg[i].g[q]));
            }
        }
        w->a[j] = r;
        w->ea[j] = ye[j];
    }
}

// the network's inputs, layers and commands over the box (values, gradients, and the bound of
// nn_eval's own rounding); writes the commands into cmd (sp->nout)
static void net_dv(const ReachModel *m, const Dv *z, Dv *cmd, ReachDecide *d, bool box, int ng,
                   ReachNetWork *w) {
    const NnSpec *sp = &m->def->nn;
    const Reference *ref = &m->def->ref;
    const Net *net = m->nnet;
    Dv *x = w->a;
    double *ex = w->ea;
    for (int i = 0; i < sp->nin; i++) {
        Dv s, t;
        int sig = sp->in[i];
        switch (sig) {
        case NN_SIG_XREF:
            dv_const(&s, iv_pt(ref->x), ng);
            break;
        case NN_SIG_ZREF:
            dv_const(&s, iv_pt(ref->z), ng);
            break;
        case NN_SIG_LREF:
            dv_const(&s, iv_pt(ref->l), ng);
            break;
        case NN_SIG_EX:
        case NN_SIG_EZ:
        case NN_SIG_EL: {
            int st = sig == NN_SIG_EX ? ST_XQ : (sig == NN_SIG_EZ ? ST_ZQ : ST_L);
            double r = sig == NN_SIG_EX ? ref->x : (sig == NN_SIG_EZ ? ref->z : ref->l);
            dv_const(&t, iv_pt(r), ng);
            dv_sub(&s, &t, &z[st], ng);
            break;
        }
        case NN_SIG_SIN_TH:
        case NN_SIG_COS_TH:
        case NN_SIG_SIN_PHI:
        case NN_SIG_COS_PHI: {
            const Dv *a = &z[sig == NN_SIG_SIN_TH || sig == NN_SIG_COS_TH ? ST_TH : ST_PHI];
            Iv sv, cv;
            iv_sincos(a->v, &sv, &cv);
            // the simulator's sine and cosine are within 3.5 ulp
            sv = iv_widen(sv, 4.0 * 0x1p-52), cv = iv_widen(cv, 4.0 * 0x1p-52);
            if (sig == NN_SIG_SIN_TH || sig == NN_SIG_SIN_PHI) {
                dv_chain(&s, a, sv, cv, ng);
            } else {
                dv_chain(&s, a, cv, iv_neg(sv), ng);
            }
            break;
        }
        default: // a state
            s = z[sig];
            break;
        }
        dv_addc(&t, &s, iv_pt(-sp->in_offset[i]), ng);
        Iv inv = iv_div(iv_pt(1.0), iv_pt(sp->in_scale[i]));
        dv_scale(&x[i], &t, inv, ng);
        ex[i] = 4.0 * u_unit * (iv_mag(x[i].v) + fabs(sp->in_offset[i] / sp->in_scale[i]));
    }

    // part 1's bounds of what nn_eval returns over the box of inputs
    bool have_b = false;
    if (box && w->bounder != NULL) {
        for (int i = 0; i < sp->nin; i++) {
            w->xlo[i] = x[i].v.lo - ex[i];
            w->xhi[i] = x[i].v.hi + ex[i];
        }
        verify_bounds(w->bounder, w->xlo, w->xhi, w->ylo, w->yhi, NULL, NULL);
        have_b = true;
    }

    if (box && m->smooth_net) {
        net_pieces(m, x, ex, ng, w);
    } else {
        int out = net_layers(net, w->a, w->b, w->ea, w->eb, ng);
        x = out ? w->b : w->a;
        ex = out ? w->eb : w->ea;
    }
    for (int j = 0; j < sp->nout; j++) {
        Dv c;
        if (have_b) {
            // the value is what nn_eval returns: within the exact network's and its rounding,
            // and within part 1's bounds
            Iv v = iv_widen(x[j].v, ex[j]);
            Iv b = iv_meet(v, iv_mk(w->ylo[j], w->yhi[j]));
            x[j].v = iv_empty(b) ? v : b;
        }
        dv_scale(&c, &x[j], iv_pt(sp->out_scale[j]), ng);
        dv_addc(&c, &c, iv_pt(sp->out_offset[j]), ng);
        if (box) {
            double e = fabs(sp->out_scale[j]) * ex[j] +
                       4.0 * u_unit * (fabs(sp->out_offset[j]) + iv_mag(c.v));
            d->net_err[j] = iv_mk(-e, e);
        }
        if (!have_b) {
            c.v = iv_add(c.v, d->net_err[j]);
        }
        cmd[j] = c;
    }
}

void reach_control(const ReachModel *m, long k, const Dv *z, Dv *u, Dv *zn, ReachDecide *d,
                   bool box, int ng, ReachNetWork *w) {
    const SimDef *def = m->def;
    const Params *p = &def->params;
    const Reference *ref = &def->ref;
    if (box) {
        d->may_saturate = false;
        Iv l = z[ST_L].v;
        d->rope_limit = l.lo <= p->length_min || l.hi >= p->length_max;
    }

    // the network's commands: evaluated at its updates, held between them
    CascadeGiven given = {0};
    Dv gv[NN_OUT_COUNT];
    if (m->net) {
        const NnSpec *sp = &def->nn;
        Dv cmd[NN_IO_MAX];
        if (k % m->every == 0) {
            net_dv(m, z, cmd, d, box, ng, w);
        }
        for (int j = 0; j < sp->nout; j++) {
            int ih = m->lay.hold[j];
            if (ih >= 0) {
                if (k % m->every != 0) {
                    cmd[j] = z[ih];
                }
                zn[ih] = cmd[j];
            }
            gv[sp->out[j]] = cmd[j];
            given.has |= nn_output_info[sp->out[j]].part;
        }
    }
    unsigned has = given.has;
    bool rotors = has & CASCADE_ROTORS;
    bool torque = rotors || (has & CASCADE_TAU);
    bool sat = false, act;
    // (zeroed: the branches below set each one the wiring uses)
    Dv theta_ref = {0}, ttot = {0}, tau = {0}, ul = {0}, t, t2, r;

    // outer position loop and swing damping, both as a tilt toward +x
    if (has & CASCADE_THETA_REF) {
        theta_ref = gv[NN_OUT_THETA_REF];
    } else if (!torque) {
        Dv tx, tp;
        r = dconst(ref->x, ng);
        pid_dv(m, LOOP_X, k, &r, &z[ST_XQ], &z[ST_XQD], z, zn, &tx, d, box, ng);
        r = dconst(0.0, ng);
        pid_dv(m, LOOP_PHI, k, &r, &z[ST_PHI], &z[ST_PHID], z, zn, &tp, d, box, ng);
        const PidGains *gx = &def->gains[LOOP_X];
        dv_sub(&t, &tx, &tp, ng);
        dv_clamp(&t2, &t, gx->out_min, gx->out_max, &act, ng);
        dv_scale(&theta_ref, &t2, iv_pt(-1.0), ng);
    }

    // altitude around the hover feed-forward, over the cosine floored at 0.5
    if (has & CASCADE_TTOT) {
        ttot = gv[NN_OUT_TTOT];
    } else if (!rotors) {
        Dv uz, ct, ff;
        r = dconst(ref->z, ng);
        pid_dv(m, LOOP_Z, k, &r, &z[ST_ZQ], &z[ST_ZQD], z, zn, &uz, d, box, ng);
        Iv sv, cv;
        iv_sincos(z[ST_TH].v, &sv, &cv);
        cv = iv_widen(cv, 4.0 * 0x1p-52); // the simulator's cosine is within 3.5 ulp
        dv_chain(&ct, &z[ST_TH], cv, iv_neg(sv), ng);
        Dv half = dconst(0.5, ng), mq = dpar(m, z, RP_MQ, ng), mp = dpar(m, z, RP_MP, ng),
           g = dpar(m, z, RP_G, ng);
        dv_max(&t, &ct, &half, ng);
        dv_add(&ff, &mq, &mp, ng);
        dv_mul(&t2, &ff, &g, ng);
        dv_add(&ff, &t2, &uz, ng);
        dv_div(&ttot, &ff, &t, ng);
    }

    // inner attitude loop
    if (has & CASCADE_TAU) {
        tau = gv[NN_OUT_TAU];
    } else if (!rotors) {
        pid_dv(m, LOOP_THETA, k, &theta_ref, &z[ST_TH], &z[ST_THD], z, zn, &tau, d, box, ng);
    }

    // rope length
    if (has & CASCADE_UL) {
        ul = gv[NN_OUT_UL];
    } else {
        r = dconst(ref->l, ng);
        pid_dv(m, LOOP_L, k, &r, &z[ST_L], &z[ST_LD], z, zn, &ul, d, box, ng);
    }

    // the thrusts as the plant sees them: their sum and their torque. Through the mixer
    // (mixer.c: attitude first, the collective within what is left) every rotor stays in
    // [0, thrust_max], so sim.c's clamp does not act; T_tot = 4 mean and the torque
    // 4 d diff keep the mixer's correlation that four separate thrusts would lose
    Dv dp = dpar(m, z, RP_D, ng);
    if (rotors) {
        Dv th[4], a, b;
        for (int i = 0; i < 4; i++) {
            cmd_round(&gv[NN_OUT_T1 + i]);
            dv_clamp(&th[i], &gv[NN_OUT_T1 + i], 0.0, p->thrust_max, &act, ng);
            sat |= act;
        }
        dv_add(&a, &th[0], &th[1], ng);
        dv_add(&b, &th[2], &th[3], ng);
        dv_add(&u[RU_TTOT], &a, &b, ng);
        dv_sub(&t, &b, &a, ng);
        dv_mul(&u[RU_TAU], &t, &dp, ng);
    } else {
        Dv mean, diff, four, ad, lo, hi, tm;
        dv_scale(&mean, &ttot, iv_pt(0.25), ng);
        dv_scale(&four, &dp, iv_pt(4.0), ng);
        dv_div(&diff, &tau, &four, ng);
        dv_clamp(&t, &diff, -p->thrust_max / 2.0, p->thrust_max / 2.0, &act, ng);
        sat |= act;
        diff = t;
        dv_abs(&ad, &diff, ng);
        lo = ad;
        dv_const(&tm, iv_pt(p->thrust_max), ng);
        dv_sub(&hi, &tm, &ad, ng);
        dv_max(&t, &mean, &lo, ng);
        sat |= !(mean.v.lo >= lo.v.hi);
        dv_min(&t2, &t, &hi, ng);
        sat |= !(mean.v.hi <= hi.v.lo);
        dv_scale(&u[RU_TTOT], &t2, iv_pt(4.0), ng);
        if (act) {
            dv_mul(&u[RU_TAU], &diff, &four, ng);
        } else {
            u[RU_TAU] = tau;
        }
        cmd_round(&u[RU_TTOT]);
        cmd_round(&u[RU_TAU]);
    }
    // (the winch's clamp is not a saturation in sim.c's sense)
    cmd_round(&ul);
    dv_clamp(&u[RU_UL], &ul, -p->winch_rate_max, p->winch_rate_max, &act, ng);
    if (box) {
        d->may_saturate = sat;
    }
}
