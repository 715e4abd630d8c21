#include "dynamics.h"

#include <math.h>

// everything one evaluation shares: trig of the two angles, the rope frame, the forces
typedef struct {
    double sth, cth;  // sin, cos of theta
    double ux, uz;    // u = [sin phi, -cos phi], quad to payload
    double tx, tz;    // t = [cos phi, sin phi], swing tangent
    double fqx, fqz;  // non-rope, non-gravity forces on the quad [N]
    double fpx, fpz;  // non-rope, non-gravity forces on the payload [N]
    double ttot, tau; // total thrust [N], pitch torque [N m]
} Frame;

double dyn_thrust_total(const Input *u) {
    return (u->u[IN_T1] + u->u[IN_T2]) + (u->u[IN_T3] + u->u[IN_T4]);
}

double dyn_torque(const Params *p, const Input *u) {
    // rotors 1, 2 on the -x side, 3, 4 on the +x side (PHYSICS.md conventions)
    return p->d * ((u->u[IN_T3] + u->u[IN_T4]) - (u->u[IN_T1] + u->u[IN_T2]));
}

static void frame_init(Frame *f, const Params *p, const State *s, const Input *u) {
    double sph = sin(s->s[ST_PHI]), cph = cos(s->s[ST_PHI]);
    f->sth = sin(s->s[ST_TH]);
    f->cth = cos(s->s[ST_TH]);
    f->ux = sph;
    f->uz = -cph;
    f->tx = cph;
    f->tz = sph;
    f->ttot = dyn_thrust_total(u);
    f->tau = dyn_torque(p, u);
    // thrust along the body axis b_z = [-sin th, cos th]
    f->fqx = -f->ttot * f->sth;
    f->fqz = f->ttot * f->cth;
    f->fpx = 0.0;
    f->fpz = 0.0;
}

DynConst dyn_const(const Params *p) {
    return (DynConst){
        .inv_mq = 1.0 / p->m_q,
        .inv_mp = 1.0 / p->m_p,
        .mu = p->m_q * p->m_p / (p->m_q + p->m_p),
        .inv_iq = 1.0 / p->I_q,
    };
}

double dyn_winch_accel(const Params *p, const State *s, double u_l) {
    if (p->winch == WINCH_FIRST_ORDER) {
        return p->winch_omega * (u_l - s->s[ST_LD]);
    }
    // algebraic: l' = u_l, held by impulses at the jumps of u_l
    return 0.0;
}

// closed-form tension from the radial projection with a_q eliminated:
// Q = mu [ f_p.u/m_p - f_q.u/m_q + l phi'^2 - l'' ]   (PHYSICS.md "Closed form")
static double tension_closed(const DynConst *c, const State *s, const Frame *f, double ldd) {
    double fpu = f->fpx * f->ux + f->fpz * f->uz;
    double fqu = f->fqx * f->ux + f->fqz * f->uz;
    double l = s->s[ST_L], phid = s->s[ST_PHID];
    return c->mu * (fpu * c->inv_mp - fqu * c->inv_mq + l * phid * phid - ldd);
}

double dyn_tension(const Params *p, const State *s, const Input *u) {
    Frame f;
    DynConst c = dyn_const(p);
    frame_init(&f, p, s, u);
    return tension_closed(&c, s, &f, dyn_winch_accel(p, s, u->u[IN_UL]));
}

double dyn_derivs(const DynCtx *ctx, const State *s, State *ds) {
    const Params *p = ctx->p;
    const DynConst *c = ctx->c;
    Frame f;
    frame_init(&f, p, s, ctx->u);
    double ldd = dyn_winch_accel(p, s, ctx->u->u[IN_UL]);
    double q = p->tension == TENSION_EXACT ? tension_closed(c, s, &f, ldd) : ctx->q_frozen;
    double l = s->s[ST_L], ld = s->s[ST_LD], phid = s->s[ST_PHID];
    double inv_l = 1.0 / l; // independent of the trig above, so it overlaps with it

    // quad: m_q a_q = F + Q u - m_q g e_z   (seed §2.6a)
    double ax = (f.fqx + q * f.ux) * c->inv_mq;
    double az = (f.fqz + q * f.uz) * c->inv_mq - p->g;

    // swing: l phi'' + 2 l' phi' = f_p.t/m_p - f_q.t/m_q   (PHYSICS.md, a_q.t eliminated)
    double fpt = f.fpx * f.tx + f.fpz * f.tz;
    double fqt = f.fqx * f.tx + f.fqz * f.tz;
    double phidd = (fpt * c->inv_mp - fqt * c->inv_mq - 2.0 * ld * phid) * inv_l;

    ds->s[ST_XQ] = s->s[ST_XQD];
    ds->s[ST_ZQ] = s->s[ST_ZQD];
    ds->s[ST_TH] = s->s[ST_THD];
    ds->s[ST_XQD] = ax;
    ds->s[ST_ZQD] = az;
    ds->s[ST_THD] = f.tau * c->inv_iq;
    ds->s[ST_L] = ld;
    ds->s[ST_PHI] = phid;
    ds->s[ST_LD] = ldd;
    ds->s[ST_PHID] = phidd;
    return q;
}

void dyn_derivs_rk4(const void *ctx, const double *x, double *dx) {
    // State is a struct of one double array, so the cast is exact
    dyn_derivs(ctx, (const State *)(const void *)x, (State *)(void *)dx);
}

int dyn_tension_iterate(const Params *p, const State *s, const Input *u, double q0, double *q) {
    Frame f;
    frame_init(&f, p, s, u);
    double ldd = dyn_winch_accel(p, s, u->u[IN_UL]);
    double l = s->s[ST_L], phid = s->s[ST_PHID];
    double fpu = f.fpx * f.ux + f.fpz * f.uz;
    double fqu = f.fqx * f.ux + f.fqz * f.uz;
    double cph = -f.uz;
    double qk = q0, prev = 0.0;

    for (int k = 0; k < p->tension_iterations; k++) {
        // Q <- f_p.u + m_p (g cos phi - a_q(Q).u - (l'' - l phi'^2)),
        // a_q(Q) = (f_q + Q u)/m_q - g e_z   (seed §3.1 step 4 with the sign corrected)
        double aqu = (fqu + qk) / p->m_q + p->g * cph;
        double next = fpu + p->m_p * (p->g * cph - aqu - (ldd - l * phid * phid));
        double delta = next - qk;
        qk = next;
        if (fabs(delta) <= 1e-12 * (1.0 + fabs(qk))) {
            break;
        }
        // the map is affine with slope -m_p/m_q: changes that do not shrink never will
        if (k > 0 && fabs(delta) >= fabs(prev)) {
            *q = qk;
            return -1;
        }
        prev = delta;
    }
    *q = qk;
    return 0;
}

double dyn_rope_rate_jump(const Params *p, State *s, double ldot_new) {
    double mu = p->m_q * p->m_p / (p->m_q + p->m_p);
    double du = ldot_new - s->s[ST_LD];
    double j = -mu * du;
    double ux = sin(s->s[ST_PHI]), uz = -cos(s->s[ST_PHI]);
    // quad velocity += J u / m_q; the payload's -= J u / m_p follows from l' changing by du
    s->s[ST_XQD] += j * ux / p->m_q;
    s->s[ST_ZQD] += j * uz / p->m_q;
    s->s[ST_LD] = ldot_new;
    return j;
}

void dyn_payload(const State *s, double pos[2], double vel[2]) {
    double sph = sin(s->s[ST_PHI]), cph = cos(s->s[ST_PHI]);
    double l = s->s[ST_L], ld = s->s[ST_LD], phid = s->s[ST_PHID];
    pos[0] = s->s[ST_XQ] + l * sph;
    pos[1] = s->s[ST_ZQ] - l * cph;
    // v_p = v_q + l' u + l phi' t   (seed §2.4)
    vel[0] = s->s[ST_XQD] + ld * sph + l * phid * cph;
    vel[1] = s->s[ST_ZQD] - ld * cph + l * phid * sph;
}

double dyn_energy(const Params *p, const State *s) {
    double pos[2], vel[2];
    dyn_payload(s, pos, vel);
    double vq2 = s->s[ST_XQD] * s->s[ST_XQD] + s->s[ST_ZQD] * s->s[ST_ZQD];
    double vp2 = vel[0] * vel[0] + vel[1] * vel[1];
    double rot = 0.5 * p->I_q * s->s[ST_THD] * s->s[ST_THD];
    return 0.5 * p->m_q * vq2 + 0.5 * p->m_p * vp2 + rot +
           p->g * (p->m_q * s->s[ST_ZQ] + p->m_p * pos[1]);
}

double dyn_momentum_x(const Params *p, const State *s) {
    double pos[2], vel[2];
    dyn_payload(s, pos, vel);
    return p->m_q * s->s[ST_XQD] + p->m_p * vel[0];
}

void dyn_com(const Params *p, const State *s, double com[2]) {
    double pos[2], vel[2];
    dyn_payload(s, pos, vel);
    double m = p->m_q + p->m_p;
    com[0] = (p->m_q * s->s[ST_XQ] + p->m_p * pos[0]) / m;
    com[1] = (p->m_q * s->s[ST_ZQ] + p->m_p * pos[1]) / m;
}
