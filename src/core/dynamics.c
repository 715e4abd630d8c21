#include "dynamics.h"

#include <math.h>

#include "mixer.h"
#include "qtmath.h"

// the forces of one evaluation besides gravity and the rope, and the trig they share
typedef struct {
    double sth, cth;  // sin, cos of theta
    double fqx, fqz;  // on the quad [N]
    double fpx, fpz;  // on the payload [N]
    double ttot, tau; // total thrust [N], pitch torque [N m]
} Forces;

double dyn_thrust_total(const Input *u) {
    return (u->u[IN_T1] + u->u[IN_T2]) + (u->u[IN_T3] + u->u[IN_T4]);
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

// thrust along the body axis b_z = [-sin th, cos th]; no other force yet
static void forces_thrust(Forces *f, const Params *p, double sth, double cth, const double *t) {
    f->sth = sth;
    f->cth = cth;
    mixer_unmix(t, p->d, &f->ttot, &f->tau);
    f->fqx = -f->ttot * f->sth;
    f->fqz = f->ttot * f->cth;
    f->fpx = 0.0;
    f->fpz = 0.0;
}

void dyn_ctx_finish(DynCtx *ctx) {
    const Params *p = ctx->p;
    ctx->aero = p->drag_q_lin != 0.0 || p->drag_q_quad != 0.0 || p->drag_p_lin != 0.0 ||
                p->drag_p_quad != 0.0 || ctx->wind[0] != 0.0 || ctx->wind[1] != 0.0;
}

int dyn_size(const DynCtx *ctx) {
    if (ctx->mode != TETHER_TAUT) {
        return X_COUNT;
    }
    return ctx->p->rotor_tau > 0.0 ? X_XP : ST_COUNT;
}

// linear plus quadratic drag of a body moving at v through air moving at w
static void drag_add(double c1, double c2, double vx, double vz, const double w[2], double *fx,
                     double *fz) {
    double rx = vx - w[0], rz = vz - w[1];
    double k = c1 + c2 * sqrt(rx * rx + rz * rz);
    *fx -= k * rx;
    *fz -= k * rz;
}

// the taut-rope model with thrusts t: closed-form tension from the radial projection with a_q
// eliminated, Q = mu [ f_p.u/m_p - f_q.u/m_q + l phi'^2 - l'' ]   (PHYSICS.md "Closed form"),
// written with the forces as vectors so that drag and damping slot in
static double taut_derivs(const DynCtx *ctx, const State *s, const double *t, State *ds) {
    const Params *p = ctx->p;
    const DynConst *c = ctx->c;
    double l = s->s[ST_L], ld = s->s[ST_LD], phid = s->s[ST_PHID];
    double inv_l = 1.0 / l; // independent of the trig, so it overlaps with it
    Forces f;
    double sth, cth, sph, cph;
    if (qt_trig_holds(ctx->trig, s->s[ST_TH], s->s[ST_PHI])) {
        sth = ctx->trig->sth, cth = ctx->trig->cth, sph = ctx->trig->sph, cph = ctx->trig->cph;
    } else {
        qt_sincos2(s->s[ST_TH], s->s[ST_PHI], &sth, &cth, &sph, &cph);
    }
    forces_thrust(&f, p, sth, cth, t);
    double ux = sph, uz = -cph, tx = cph, tz = sph;

    // drag on both bodies, the payload moving at v_q + l' u + l phi' t (seed §2.4)
    if (ctx->aero) {
        double vqx = s->s[ST_XQD], vqz = s->s[ST_ZQD];
        drag_add(p->drag_q_lin, p->drag_q_quad, vqx, vqz, ctx->wind, &f.fqx, &f.fqz);
        double vpx = vqx + ld * ux + l * phid * tx, vpz = vqz + ld * uz + l * phid * tz;
        drag_add(p->drag_p_lin, p->drag_p_quad, vpx, vpz, ctx->wind, &f.fpx, &f.fpz);
    }
    // rope damping: a force pair along t against the relative swing speed l phi'
    if (p->rope_damping != 0.0) {
        double fd = p->rope_damping * l * phid;
        f.fpx -= fd * tx;
        f.fpz -= fd * tz;
        f.fqx += fd * tx;
        f.fqz += fd * tz;
    }

    double ldd = dyn_winch_accel(p, s, ctx->u->u[IN_UL]);
    double fpu = f.fpx * ux + f.fpz * uz, fqu = f.fqx * ux + f.fqz * uz;
    double q = p->tension == TENSION_EXACT
                   ? c->mu * (fpu * c->inv_mp - fqu * c->inv_mq + l * phid * phid - ldd)
                   : ctx->q_frozen;

    // quad: m_q a_q = F + Q u - m_q g e_z   (seed §2.6a)
    double ax = (f.fqx + q * ux) * c->inv_mq;
    double az = (f.fqz + q * uz) * c->inv_mq - p->g;

    // swing: l phi'' + 2 l' phi' = f_p.t/m_p - f_q.t/m_q   (PHYSICS.md, a_q.t eliminated)
    double fpt = f.fpx * tx + f.fpz * tz, fqt = f.fqx * tx + f.fqz * tz;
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

// slack rope: the quad flies free, the winch reels with no load, the payload is a free body
// (or rests on the ground with Coulomb friction); phi and phi' follow from the positions
// after the step, so their derivatives here are zero
static void free_derivs(const DynCtx *ctx, const double *x, const double *t, double *dx) {
    const Params *p = ctx->p;
    const DynConst *c = ctx->c;
    const State *s = (const State *)(const void *)x;
    Forces f;
    double sth, cth;
    qt_sincos(x[ST_TH], &sth, &cth);
    forces_thrust(&f, p, sth, cth, t);
    if (ctx->aero) {
        drag_add(p->drag_q_lin, p->drag_q_quad, x[ST_XQD], x[ST_ZQD], ctx->wind, &f.fqx, &f.fqz);
        drag_add(p->drag_p_lin, p->drag_p_quad, x[X_VXP], x[X_VZP], ctx->wind, &f.fpx, &f.fpz);
    }
    dx[ST_XQ] = x[ST_XQD];
    dx[ST_ZQ] = x[ST_ZQD];
    dx[ST_TH] = x[ST_THD];
    dx[ST_XQD] = f.fqx * c->inv_mq;
    dx[ST_ZQD] = f.fqz * c->inv_mq - p->g;
    dx[ST_THD] = f.tau * c->inv_iq;
    dx[ST_L] = x[ST_LD];
    dx[ST_LD] = dyn_winch_accel(p, s, ctx->u->u[IN_UL]);
    dx[ST_PHI] = 0.0;
    dx[ST_PHID] = 0.0;
    dx[X_XP] = x[X_VXP];
    if (ctx->mode == TETHER_FREE) {
        dx[X_ZP] = x[X_VZP];
        dx[X_VXP] = f.fpx * c->inv_mp;
        dx[X_VZP] = f.fpz * c->inv_mp - p->g;
        return;
    }
    // resting: held at the ground, sliding against friction mu m_p g
    double fr = p->friction * p->m_p * p->g, v = x[X_VXP], fx = f.fpx;
    if (v > 0.0) {
        fx -= fr;
    } else if (v < 0.0) {
        fx += fr;
    } else {
        fx = fabs(fx) <= fr ? 0.0 : fx - copysign(fr, fx); // static friction holds it
    }
    dx[X_ZP] = 0.0;
    dx[X_VXP] = fx * c->inv_mp;
    dx[X_VZP] = 0.0;
}

double dyn_derivs(const DynCtx *ctx, const State *s, State *ds) {
    return taut_derivs(ctx, s, ctx->u->u, ds);
}

void dyn_derivs_rk4(const void *ctx, const double *x, double *dx) {
    // State is a struct of one double array, so the cast is exact
    dyn_derivs(ctx, (const State *)(const void *)x, (State *)(void *)dx);
}

double dyn_derivs_x(const DynCtx *ctx, const double *x, double *dx) {
    const Params *p = ctx->p;
    // actual thrusts: the lag states, or the command itself
    const double *t = p->rotor_tau > 0.0 ? x + X_T1 : ctx->u->u;
    double q = 0.0;
    if (ctx->mode == TETHER_TAUT) {
        q = taut_derivs(ctx, (const State *)(const void *)x, t, (State *)(void *)dx);
        dx[X_XP] = dx[X_ZP] = dx[X_VXP] = dx[X_VZP] = 0.0; // derived after the step
    } else {
        free_derivs(ctx, x, t, dx);
    }
    if (p->rotor_tau > 0.0) {
        for (int i = 0; i < 4; i++) {
            dx[X_T1 + i] = (ctx->u->u[IN_T1 + i] - x[X_T1 + i]) / p->rotor_tau;
        }
    } else {
        dx[X_T1] = dx[X_T2] = dx[X_T3] = dx[X_T4] = 0.0;
    }
    return q;
}

void dyn_derivs_x_rk4(const void *ctx, const double *x, double *dx) {
    dyn_derivs_x(ctx, x, dx);
}

double dyn_tension(const Params *p, const State *s, const Input *u) {
    DynConst c = dyn_const(p);
    Params exact = *p;
    exact.tension = TENSION_EXACT;
    DynCtx ctx = {.p = &exact, .c = &c, .u = u};
    dyn_ctx_finish(&ctx);
    State ds;
    return taut_derivs(&ctx, s, u->u, &ds);
}

int dyn_tension_iterate(const Params *p, const State *s, const Input *u, double q0, double *q) {
    double ldd = dyn_winch_accel(p, s, u->u[IN_UL]);
    double l = s->s[ST_L], phid = s->s[ST_PHID];
    double th = s->s[ST_TH], phi = s->s[ST_PHI], cph = qt_cos(phi);
    // f_q.u with f_q the thrust (PHYSICS.md: b_z.u = -cos(phi - theta)); no payload force
    double fqu = -dyn_thrust_total(u) * qt_cos(phi - th);
    double qk = q0, prev = 0.0;

    for (int k = 0; k < p->tension_iterations; k++) {
        // Q <- m_p (g cos phi - a_q(Q).u - (l'' - l phi'^2)),
        // a_q(Q) = (f_q + Q u)/m_q - g e_z   (seed §3.1 step 4 with the sign corrected)
        double aqu = (fqu + qk) / p->m_q + p->g * cph;
        double next = p->m_p * (p->g * cph - aqu - (ldd - l * phid * phid));
        double delta = next - qk;
        qk = next;
        if (fabs(delta) <= 1e-9 * (1.0 + fabs(qk))) {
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
    double ux, uz;
    qt_sincos(s->s[ST_PHI], &ux, &uz);
    uz = -uz;
    // quad velocity += J u / m_q; the payload's -= J u / m_p follows from l' changing by du
    s->s[ST_XQD] += j * ux / p->m_q;
    s->s[ST_ZQD] += j * uz / p->m_q;
    s->s[ST_LD] = ldot_new;
    return j;
}

void dyn_payload(const State *s, double pos[2], double vel[2]) {
    double sph, cph;
    qt_sincos(s->s[ST_PHI], &sph, &cph);
    dyn_payload_sc(s, sph, cph, pos, vel);
}

void dyn_payload_sc(const State *s, double sph, double cph, double pos[2], double vel[2]) {
    double l = s->s[ST_L], ld = s->s[ST_LD], phid = s->s[ST_PHID];
    pos[0] = s->s[ST_XQ] + l * sph;
    pos[1] = s->s[ST_ZQ] - l * cph;
    // v_p = v_q + l' u + l phi' t   (seed §2.4)
    vel[0] = s->s[ST_XQD] + ld * sph + l * phid * cph;
    vel[1] = s->s[ST_ZQD] - ld * cph + l * phid * sph;
}

void dyn_payload_to_x(const State *s, double *pay) {
    double sph, cph;
    qt_sincos(s->s[ST_PHI], &sph, &cph);
    dyn_payload_to_x_sc(s, sph, cph, pay);
}

void dyn_payload_to_x_sc(const State *s, double sph, double cph, double *pay) {
    double pos[2], vel[2];
    dyn_payload_sc(s, sph, cph, pos, vel);
    pay[0] = pos[0];
    pay[1] = pos[1];
    pay[2] = vel[0];
    pay[3] = vel[1];
}

double dyn_line_from_payload(State *s, const double *pay, double *rdot) {
    double dx = pay[0] - s->s[ST_XQ], dz = pay[1] - s->s[ST_ZQ];
    double r = sqrt(dx * dx + dz * dz);
    if (r < 1e-9) {
        *rdot = 0.0; // payload at the quad: the direction is whatever it was
        s->s[ST_PHID] = 0.0;
        return r;
    }
    double ux = dx / r, uz = dz / r, tx = -uz, tz = ux;
    double phi = atan2(dx, -dz), prev = s->s[ST_PHI];
    // keep phi continuous across a full turn
    while (phi - prev > QT_PI) {
        phi -= 2.0 * QT_PI;
    }
    while (phi - prev < -QT_PI) {
        phi += 2.0 * QT_PI;
    }
    double vx = pay[2] - s->s[ST_XQD], vz = pay[3] - s->s[ST_ZQD];
    s->s[ST_PHI] = phi;
    s->s[ST_PHID] = (vx * tx + vz * tz) / r;
    *rdot = vx * ux + vz * uz;
    return r;
}

double dyn_snap(const Params *p, State *s, double *pay, bool *taut) {
    double m = p->m_q + p->m_p, mu = p->m_q * p->m_p / m;
    double dx = pay[0] - s->s[ST_XQ], dz = pay[1] - s->s[ST_ZQ];
    double r = sqrt(dx * dx + dz * dz);
    double ux = dx / r, uz = dz / r;

    // both bodies along the line to distance l, the centre of mass where it was
    double ex = r - s->s[ST_L];
    s->s[ST_XQ] += ex * p->m_p / m * ux;
    s->s[ST_ZQ] += ex * p->m_p / m * uz;
    pay[0] -= ex * p->m_q / m * ux;
    pay[1] -= ex * p->m_q / m * uz;

    // separating faster than the winch pays out: the rope stops it
    double vr = (pay[2] - s->s[ST_XQD]) * ux + (pay[3] - s->s[ST_ZQD]) * uz;
    double w = s->s[ST_LD], j = 0.0;
    if (vr > w) {
        j = mu * (1.0 + p->restitution) * (vr - w);
        s->s[ST_XQD] += j * ux / p->m_q;
        s->s[ST_ZQD] += j * uz / p->m_q;
        pay[2] -= j * ux / p->m_p;
        pay[3] -= j * uz / p->m_p;
    }
    *taut = !(j > 0.0 && p->restitution > 0.0);
    double rdot;
    dyn_line_from_payload(s, pay, &rdot);
    return j;
}

void dyn_quad_velocity_set(State *s, double vx, double vz) {
    double tx, tz;
    qt_sincos(s->s[ST_PHI], &tz, &tx);
    double dvx = s->s[ST_XQD] - vx, dvz = s->s[ST_ZQD] - vz;
    s->s[ST_PHID] += (dvx * tx + dvz * tz) / s->s[ST_L];
    s->s[ST_XQD] = vx;
    s->s[ST_ZQD] = vz;
}

double dyn_energy_x(const Params *p, const State *s, const double *pay) {
    double vq2 = s->s[ST_XQD] * s->s[ST_XQD] + s->s[ST_ZQD] * s->s[ST_ZQD];
    double vp2 = pay[2] * pay[2] + pay[3] * pay[3];
    double rot = 0.5 * p->I_q * s->s[ST_THD] * s->s[ST_THD];
    return 0.5 * p->m_q * vq2 + 0.5 * p->m_p * vp2 + rot +
           p->g * (p->m_q * s->s[ST_ZQ] + p->m_p * pay[1]);
}

double dyn_energy(const Params *p, const State *s) {
    double pay[4];
    dyn_payload_to_x(s, pay);
    return dyn_energy_x(p, s, pay);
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
