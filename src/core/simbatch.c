#include "simbatch.h"

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "qtmath.h"
#include "rk4.h"
#include "sim_internal.h"

#if defined(__x86_64__) || defined(__i386__)
#define BATCH_X86 1
#else
#define BATCH_X86 0
#endif

const char *const simbatch_path_names[SIMBATCH_PATH_COUNT] = {
    [SIMBATCH_PATH_AUTO] = "auto",
    [SIMBATCH_PATH_SCALAR] = "scalar",
    [SIMBATCH_PATH_VECTOR] = "vector",
};

const char *const simbatch_isa_names[SIMBATCH_ISA_COUNT] = {
    [SIMBATCH_ISA_GENERIC] = "generic",
    [SIMBATCH_ISA_SSE2] = "sse2",
    [SIMBATCH_ISA_AVX2] = "avx2",
    [SIMBATCH_ISA_AVX512] = "avx512",
};

const char *const simbatch_trig_names[SIMBATCH_TRIG_COUNT] = {
    [SIMBATCH_TRIG_EXACT] = "exact",
    [SIMBATCH_TRIG_NONE] = "none",
    [SIMBATCH_TRIG_ROTATE] = "rotate",
};

bool simbatch_vector_available(void) {
#if BATCH_X86
    return __builtin_cpu_supports("avx2");
#else
    return false;
#endif
}

// the machine runs the AVX-512 kernels
static bool avx512_available(void) {
#if BATCH_X86
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
           __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw");
#else
    return false;
#endif
}

SimBatchIsa simbatch_isa_best(void) {
    if (avx512_available()) {
        return SIMBATCH_ISA_AVX512;
    }
#if defined(__x86_64__)
    return simbatch_vector_available() ? SIMBATCH_ISA_AVX2 : SIMBATCH_ISA_SSE2;
#elif BATCH_X86
    if (simbatch_vector_available()) {
        return SIMBATCH_ISA_AVX2;
    }
    return __builtin_cpu_supports("sse2") ? SIMBATCH_ISA_SSE2 : SIMBATCH_ISA_GENERIC;
#else
    return SIMBATCH_ISA_GENERIC;
#endif
}

// --- four flights to a pack ----------------------------------------------------------------
//
// The kernels are written once with the compiler's vector types and built three times: for
// AVX2 (one register a pack), for SSE2 (two) and for no particular machine (the compiler's
// own lowering); the run picks one. No FMA in any of them, so that every operation rounds as
// dynamics.c's, control.c's and sim.c's do in the baseline build.

// flights in a pack. Eight (one AVX-512 register; two AVX2 ones) measured slower on both:
// 0.6x four on the AVX-512 kernels and 0.3x on the AVX2 ones, the step's many live values
// spilling. The code is written over W lanes.
#define W 4
_Static_assert(W % 4 == 0, "a pack is whole AVX vectors");

// a pack's W lanes
typedef double v4d __attribute__((vector_size(8 * W)));
typedef long long v4m __attribute__((vector_size(8 * W))); // masks: all ones or zero per lane

#define KINLINE static inline __attribute__((always_inline))

// the helpers below pass vectors by value, but every one of them inlines into a kernel, so no
// call between code built for different machines passes one: the ABI note does not apply
#pragma GCC diagnostic ignored "-Wpsabi"

// the state of record of up to four flights while their steps are plain and quiet (see
// pack_eligible): the model, the cascade, the references, the limits and the statistics the
// step reads and writes, one lane a flight. A lane out of the pack (in[j] false) holds
// numbers that are computed but never kept.
typedef struct __attribute__((aligned(64))) SimBatchPack {
    // the state at the start of the step, its derivative, the input over it, the tension
    double x[ST_COUNT][W], k1[ST_COUNT][W], t[4][W], ul[W], q[W], meas_q[W], step[W];
    // the model and the step
    double d[W], omega[W], g[W], h[W], mu[W], inv_mq[W], inv_mp[W], inv_iq[W], mg[W], d4[W];
    double tmax[W], tmax2[W], rmax[W], lmin[W], lmax[W], ground[W], floor_z[W], ground_z[W];
    // references, gains and the cascade's memory (per loop)
    double rx[W], rz[W], rl[W];
    double kp[LOOP_COUNT][W], ki[LOOP_COUNT][W], kd[LOOP_COUNT][W], omin[LOOP_COUNT][W],
        omax[LOOP_COUNT][W], tf[LOOP_COUNT][W], alpha[LOOP_COUNT][W], cdt[W];
    double iterm[LOOP_COUNT][W], dterm[LOOP_COUNT][W], primed[LOOP_COUNT][W];
    double l_ref[LOOP_COUNT][W], l_meas[LOOP_COUNT][W], l_p[LOOP_COUNT][W], l_i[LOOP_COUNT][W],
        l_d[LOOP_COUNT][W], l_out[LOOP_COUNT][W], l_sat[LOOP_COUNT][W], l_frozen[LOOP_COUNT][W];
    double theta_ref[W], ttot[W], tau[W], mixer_lim[W];
    // sin and cos of theta and phi at the state (for TRIG_ROTATE)
    double sth[W], cth[W], sph[W], cph[W];
    // an actuator at a limit: the flag, its times, and the open saturation event's end, peak
    // and the worst of its kind (while the flag is on)
    double sat_on[W], sat_time[W], sat_run[W], ev_t1[W], ev_peak[W], ev_worst[W];
    // statistics and the safety limits
    double q_min[W], q_max[W], phi_absmax[W], settle[LOOP_COUNT][W], settled[LOOP_COUNT][W];
    double swing_max[W], tension_min[W], tension_max[W], tilt_max[W], alt_min[W], pad_x[W],
        pad_r[W], sat_max[W], attached[W];
    // every rule's limit, and the flight's worst margins so far (simbatch_track)
    double lim[SAFETY_RULE_COUNT][W], wm[SAFETY_RULE_COUNT][W], wn[SAFETY_RULE_COUNT][W];
    // a network's lane (nnctrl.h): the commands the network gives the cascade, held between
    // its evaluations (the CASCADE_* parts as flags, 1 or 0), its clock; zeros for a cascade's
    double g_thref[W], g_tau[W], g_ttot[W], g_rot[W], g_ul[W];
    double v_thref[W], v_tau[W], v_ttot[W], v_rot[4][W], v_ul[W];
    long nn_count[W]; // NnCtrl's count: 0 when it evaluates at the step's update
    bool nn[W];       // the lane's flight flies a network (its cascade in store.nn)
    long nn_every[W]; // ... and its updates per evaluation (0: no network flies the lane)
    bool in[W];       // the lane's flight is in the pack (its Sim is behind)
    long nstep[W];    // steps taken in the pack since it came in
} Pack;

KINLINE v4d vld(const double *p) {
    v4d v;
    memcpy(&v, p, sizeof v);
    return v;
}

KINLINE void vst(double *p, v4d v) {
    memcpy(p, &v, sizeof v);
}

KINLINE v4d vset(double a) {
    v4d v;
    for (int j = 0; j < W; j++) {
        v[j] = a;
    }
    return v;
}

// every lane of m is set
KINLINE bool vall(v4m m) {
    long long a = m[0];
    for (int j = 1; j < W; j++) {
        a &= m[j];
    }
    return a != 0;
}

KINLINE v4d vsel(v4m m, v4d a, v4d b) { // m ? a : b
    return (v4d)(((v4m)a & m) | ((v4m)b & ~m));
}

KINLINE v4d vabs(v4d a) {
    return (v4d)((v4m)a & ~(v4m)vset(-0.0));
}

KINLINE v4d vneg(v4d a) {
    return (v4d)((v4m)a ^ (v4m)vset(-0.0));
}

KINLINE v4m vfinite(v4d a) { // a - a is zero exactly for a finite a
    return (v4m)((a - a) == vset(0.0));
}

KINLINE v4d vflag(v4m m) { // 1.0 where m, else 0.0
    return (v4d)(m & (v4m)vset(1.0));
}

KINLINE v4m vtrue(const double *p) {
    return (v4m)(vld(p) != vset(0.0));
}

// which trig a kernel takes
typedef enum { TRIG_EXACT, TRIG_NONE, TRIG_ROTATE } Trig;

// sin and cos of every lane of v: the model's (qtmath.h: SLEEF's deterministic sincos, as
// wide as the kernel's machine takes it, or libm's per lane), or none at all (sin v = v,
// cos v = 1 - v^2/2: for measuring what the trig costs, not for flying)
KINLINE void vsincos(Trig trig, SimBatchIsa isa, v4d v, v4d *s, v4d *c) {
    if (trig == TRIG_NONE) {
        *s = v;
        *c = vset(1.0) - vset(0.5) * v * v;
        return;
    }
#if QT_SLEEF_X86
    double *so = (double *)s, *co = (double *)c;
    const double *vi = (const double *)&v;
    if (isa == SIMBATCH_ISA_AVX2 || isa == SIMBATCH_ISA_AVX512) {
        for (int h = 0; h < W; h += 4) {
            qt_v4d part;
            memcpy(&part, vi + h, sizeof part);
            QtSleefPair4 r = QT_SINCOSD4(part);
            memcpy(so + h, &r.x, sizeof r.x);
            memcpy(co + h, &r.y, sizeof r.y);
        }
        return;
    }
    for (int h = 0; h < W; h += 2) {
        qt_v2d part;
        memcpy(&part, vi + h, sizeof part);
        QtSleefPair2 r = QT_SINCOSD2(part);
        memcpy(so + h, &r.x, sizeof r.x);
        memcpy(co + h, &r.y, sizeof r.y);
    }
#else
    (void)isa;
    for (int j = 0; j < W; j++) {
        double sj, cj;
        qt_sincos(v[j], &sj, &cj);
        (*s)[j] = sj;
        (*c)[j] = cj;
    }
#endif
}

// vsincos of a and of b (theta and phi): on the AVX-512 kernels one eight-lane call for both
KINLINE void vsincos2(Trig trig, SimBatchIsa isa, v4d a, v4d b, v4d *sa, v4d *ca, v4d *sb,
                      v4d *cb) {
#if QT_SLEEF_X86
    if (trig != TRIG_NONE && isa == SIMBATCH_ISA_AVX512 && W == 4) {
        qt_v8d v;
        memcpy(&v, &a, sizeof a);
        memcpy((char *)&v + sizeof a, &b, sizeof b);
        QtSleefPair8 r = QT_SINCOSD8(v);
        memcpy(sa, &r.x, sizeof *sa);
        memcpy(ca, &r.y, sizeof *ca);
        memcpy(sb, (const char *)&r.x + sizeof *sa, sizeof *sb);
        memcpy(cb, (const char *)&r.y + sizeof *ca, sizeof *cb);
        return;
    }
#endif
    vsincos(trig, isa, a, sa, ca);
    vsincos(trig, isa, b, sb, cb);
}

// the model's constants of a pack, loaded once a step
typedef struct {
    v4d t[4], ul, d, omega, g, mu, inv_mq, inv_mp, inv_iq;
} PackConst;

// dynamics.c's taut_derivs with thrusts from the command, no drag, no rope damping, the
// closed-form tension and the first-order winch: the same operations in the same order, with
// the trig of theta and phi given. Returns the tension.
KINLINE v4d derivs(const PackConst *c, const v4d *x, v4d sth, v4d cth, v4d sph, v4d cph, v4d *dx) {
    v4d zero = vset(0.0);
    v4d l = x[ST_L], ld = x[ST_LD], phid = x[ST_PHID];
    v4d inv_l = vset(1.0) / l;
    // mixer_unmix
    v4d t01 = c->t[0] + c->t[1], t23 = c->t[2] + c->t[3];
    v4d ttot = t01 + t23, tau = c->d * (t23 - t01);
    v4d fqx = vneg(ttot) * sth, fqz = ttot * cth;
    v4d fpx = zero, fpz = zero;
    v4d ux = sph, uz = vneg(cph), tx = cph, tz = sph;

    v4d ldd = c->omega * (c->ul - ld);
    v4d fpu = fpx * ux + fpz * uz, fqu = fqx * ux + fqz * uz;
    v4d q = c->mu * (fpu * c->inv_mp - fqu * c->inv_mq + l * phid * phid - ldd);
    v4d ax = (fqx + q * ux) * c->inv_mq;
    v4d az = (fqz + q * uz) * c->inv_mq - c->g;
    v4d fpt = fpx * tx + fpz * tz, fqt = fqx * tx + fqz * tz;
    v4d phidd = (fpt * c->inv_mp - fqt * c->inv_mq - vset(2.0) * ld * phid) * inv_l;

    dx[ST_XQ] = x[ST_XQD];
    dx[ST_ZQ] = x[ST_ZQD];
    dx[ST_TH] = x[ST_THD];
    dx[ST_XQD] = ax;
    dx[ST_ZQD] = az;
    dx[ST_THD] = tau * c->inv_iq;
    dx[ST_L] = ld;
    dx[ST_PHI] = phid;
    dx[ST_LD] = ldd;
    dx[ST_PHID] = phidd;
    return q;
}

KINLINE void pack_const(const Pack *pk, PackConst *c) {
    for (int i = 0; i < 4; i++) {
        c->t[i] = vld(pk->t[i]);
    }
    c->ul = vld(pk->ul);
    c->d = vld(pk->d);
    c->omega = vld(pk->omega);
    c->g = vld(pk->g);
    c->mu = vld(pk->mu);
    c->inv_mq = vld(pk->inv_mq);
    c->inv_mp = vld(pk->inv_mp);
    c->inv_iq = vld(pk->inv_iq);
}

// sin and cos of a + d from s = sin a, c = cos a, for a small d (|d| < 0.05: the series'
// next terms are below 1e-20)
KINLINE void vrotate(v4d s, v4d c, v4d d, v4d *sd, v4d *cd) {
    v4d d2 = d * d;
    v4d sn = d * (vset(1.0) -
                  d2 * (vset(1.0 / 6.0) - d2 * (vset(1.0 / 120.0) - d2 * vset(1.0 / 5040.0))));
    v4d cs = vset(1.0) -
             d2 * (vset(0.5) -
                   d2 * (vset(1.0 / 24.0) - d2 * (vset(1.0 / 720.0) - d2 * vset(1.0 / 40320.0))));
    *sd = s * cs + c * sn;
    *cd = c * cs - s * sn;
}

// the stage's trig: by rotation from the state's (TRIG_ROTATE, when every lane moved little),
// else taken
KINLINE void stage_sincos(Trig trig, SimBatchIsa isa, const v4d *sc0, v4d v, v4d d, int which,
                          v4d *s, v4d *c) {
    if (trig == TRIG_ROTATE && sc0 != NULL) {
        v4m small = (v4m)(vabs(d) < vset(0.05));
        if (vall(small)) {
            vrotate(sc0[2 * which], sc0[2 * which + 1], d, s, c);
            return;
        }
    }
    vsincos(trig, isa, v, s, c);
}

// rk4.h's rk4_step over the pack's lanes from x with k1: the state after the step in xn;
// sc0 (NULL: none) the trig of theta and phi at x, for TRIG_ROTATE
KINLINE void rk4_pack(const Pack *pk, const PackConst *c, Trig trig, SimBatchIsa isa,
                      const v4d *sc0, v4d *xn) {
    static const double a[4] = RK4_A, b[4] = RK4_B;
    v4d h = vld(pk->h);
    v4d x[ST_COUNT], k[ST_COUNT], acc[ST_COUNT], xs[ST_COUNT];
    for (int i = 0; i < ST_COUNT; i++) {
        x[i] = vld(pk->x[i]);
        k[i] = vld(pk->k1[i]);
        acc[i] = vset(b[0]) * k[i];
    }
    for (int st = 1; st < 4; st++) {
        v4d ah = vset(a[st]) * h;
        for (int i = 0; i < ST_COUNT; i++) {
            xs[i] = x[i] + ah * k[i];
        }
        v4d sth, cth, sph, cph;
        if (trig == TRIG_ROTATE && sc0 != NULL) {
            stage_sincos(trig, isa, sc0, xs[ST_TH], ah * k[ST_TH], 0, &sth, &cth);
            stage_sincos(trig, isa, sc0, xs[ST_PHI], ah * k[ST_PHI], 1, &sph, &cph);
        } else {
            vsincos2(trig, isa, xs[ST_TH], xs[ST_PHI], &sth, &cth, &sph, &cph);
        }
        derivs(c, xs, sth, cth, sph, cph, k);
        for (int i = 0; i < ST_COUNT; i++) {
            acc[i] = acc[i] + vset(b[st]) * k[i];
        }
    }
    for (int i = 0; i < ST_COUNT; i++) {
        xn[i] = x[i] + h * acc[i];
    }
}

// what pid.c's pid_update computes for one loop of the pack, to keep or not
typedef struct {
    v4d ref, meas, p, iterm, dterm, out, inext;
    v4m sat, frozen;
    v4d ld, primed; // the terms kept as last.d and primed (a loop that runs: dterm, 1)
} PidStep;

// pid.c's pid_update on loop k of the pack; returns the output, the rest in *o
KINLINE v4d pid_pack(const Pack *pk, int k, v4d ref, v4d meas, v4d rate, PidStep *o) {
    v4d e = ref - meas;
    v4d draw = vneg(vld(pk->kd[k])) * rate;
    v4d dterm = vld(pk->dterm[k]), iterm = vld(pk->iterm[k]);
    v4m filt = (v4m)(vld(pk->tf[k]) > vset(0.0)) & vtrue(pk->primed[k]);
    dterm = vsel(filt, dterm + vld(pk->alpha[k]) * (draw - dterm), draw);
    v4d p = vld(pk->kp[k]) * e;
    v4d u = p + iterm + dterm;
    v4d omax = vld(pk->omax[k]), omin = vld(pk->omin[k]);
    v4m above = (v4m)(u > omax), below = (v4m)(u < omin);
    v4m frozen = (above & (v4m)(e > vset(0.0))) | (below & (v4m)(e < vset(0.0)));
    v4d out = vsel(above, omax, vsel(below, omin, u));
    *o = (PidStep){.ref = ref,
                   .meas = meas,
                   .p = p,
                   .iterm = iterm,
                   .dterm = dterm,
                   .out = out,
                   .inext = vsel(frozen, iterm, iterm + vld(pk->ki[k]) * e * vld(pk->cdt)),
                   .sat = above | below,
                   .frozen = frozen,
                   .ld = dterm,
                   .primed = vset(1.0)};
    return out;
}

// what a pack's step keeps, in the lanes of keep
typedef struct {
    v4m keep, ev; // the lanes kept; of those, the ones whose saturation event goes on
    v4d q, step, t, tr[4], ul, theta_ref, ttot, tau, mixer_lim, sc[4], sat_time, sat_run;
    v4d peak, worst, aphi;
    const v4d *x, *k1;
    const PidStep *ps;
    v4m settled[LOOP_COUNT];
} PackKeep;

// store v into dst in the lanes of m (masked), or in all of them
KINLINE void vkeep(double *dst, v4m m, bool masked, v4d v) {
    vst(dst, masked ? vsel(m, v, vld(dst)) : v);
}

// the step's end kept (masked: only in the lanes of kv->keep; else in all four)
KINLINE void pack_keep(Pack *pk, const PackKeep *kv, bool masked) {
    v4m m = kv->keep;
    for (int k = 0; k < LOOP_COUNT; k++) {
        const PidStep *o = &kv->ps[k];
        vkeep(pk->l_ref[k], m, masked, o->ref);
        vkeep(pk->l_meas[k], m, masked, o->meas);
        vkeep(pk->l_p[k], m, masked, o->p);
        vkeep(pk->l_i[k], m, masked, o->iterm);
        vkeep(pk->l_d[k], m, masked, o->ld);
        vkeep(pk->l_out[k], m, masked, o->out);
        vkeep(pk->l_sat[k], m, masked, vflag(o->sat));
        vkeep(pk->l_frozen[k], m, masked, vflag(o->frozen));
        vkeep(pk->dterm[k], m, masked, o->dterm);
        vkeep(pk->iterm[k], m, masked, o->inext);
        vkeep(pk->primed[k], m, masked, o->primed);
    }
    vkeep(pk->meas_q, m, masked, vld(pk->q));
    vkeep(pk->q, m, masked, kv->q);
    vkeep(pk->step, m, masked, kv->step);
    for (int i = 0; i < 4; i++) {
        vkeep(pk->t[i], m, masked, kv->tr[i]);
    }
    vkeep(pk->ul, m, masked, kv->ul);
    vkeep(pk->theta_ref, m, masked, kv->theta_ref);
    vkeep(pk->ttot, m, masked, kv->ttot);
    vkeep(pk->tau, m, masked, kv->tau);
    vkeep(pk->mixer_lim, m, masked, kv->mixer_lim);
    vkeep(pk->sth, m, masked, kv->sc[0]);
    vkeep(pk->cth, m, masked, kv->sc[1]);
    vkeep(pk->sph, m, masked, kv->sc[2]);
    vkeep(pk->cph, m, masked, kv->sc[3]);
    vkeep(pk->sat_time, m, masked, kv->sat_time);
    vkeep(pk->sat_run, m, masked, kv->sat_run);
    // the saturation event only where it is open
    vst(pk->ev_t1, vsel(kv->ev, kv->t, vld(pk->ev_t1)));
    vst(pk->ev_peak, vsel(kv->ev, kv->peak, vld(pk->ev_peak)));
    vst(pk->ev_worst, vsel(kv->ev, kv->worst, vld(pk->ev_worst)));
    for (int i = 0; i < ST_COUNT; i++) {
        vkeep(pk->x[i], m, masked, kv->x[i]);
        vkeep(pk->k1[i], m, masked, kv->k1[i]);
    }
    // stage_statistics
    v4d q = kv->q, qmin = vld(pk->q_min), qmax = vld(pk->q_max), pmax = vld(pk->phi_absmax);
    vkeep(pk->q_min, m, masked, vsel((v4m)(q < qmin), q, qmin));
    vkeep(pk->q_max, m, masked, vsel((v4m)(q > qmax), q, qmax));
    vkeep(pk->phi_absmax, m, masked, vsel((v4m)(pmax > kv->aphi), pmax, kv->aphi));
    for (int k = 0; k < LOOP_COUNT; k++) {
        vkeep(pk->settled[k], m, masked, vflag(kv->settled[k]));
        vst(pk->settle[k], vsel(m & ~kv->settled[k], kv->t, vld(pk->settle[k])));
    }
}

// the step's safety margins of every rule as safety.c's margins_fill takes them (the rules'
// table says when each applies and which way its limit points; in a pack the payload hangs
// in the air, the quad flies and no touchdown happens), folded into the worst in the lanes
// of keep (masked: only those)
KINLINE void pack_worst(Pack *pk, v4m keep, bool masked, v4m attached, v4m ground, v4m off_pad,
                        const v4d *x, v4d q, v4d sat_run) {
    _Static_assert(SAFETY_RULE_COUNT == 7, "a new rule needs its value in a pack here");
    v4d zero = vset(0.0);
    v4m yes = (v4m)(zero == zero), no = ~yes;
    // the SafetyWhen conditions, bit by bit
    const v4m when[6] = {attached, yes, ground, yes, off_pad, no};
    const v4d val[SAFETY_RULE_COUNT] = {
        [SAFETY_RULE_SWING] = vabs(x[ST_PHI]),
        [SAFETY_RULE_TENSION] = q,
        [SAFETY_RULE_OVERLOAD] = q,
        [SAFETY_RULE_TILT] = vabs(x[ST_TH]),
        [SAFETY_RULE_ALTITUDE] = x[ST_ZQ] - vld(pk->ground_z),
        [SAFETY_RULE_TOUCHDOWN] = zero,
        [SAFETY_RULE_SATURATION] = sat_run,
    };
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        const SafetyRuleInfo *r = &safety_rules[k];
        v4m applies = yes;
        for (int f = 0; f < 6; f++) {
            applies &= (r->when >> f & 1u) ? when[f] : yes;
        }
        v4d lim = vld(pk->lim[k]), alim = vabs(lim);
        v4d m = vsel(applies, r->upper ? lim - val[k] : val[k] - lim, alim);
        v4d n = vsel((v4m)(lim != zero), m / alim, m);
        v4d wm = vld(pk->wm[k]), wn = vld(pk->wn[k]);
        vkeep(pk->wm[k], keep, masked, vsel((v4m)(m < wm), m, wm));
        vkeep(pk->wn[k], keep, masked, vsel((v4m)(n < wn), n, wn));
    }
}

// --- a network's commands in a pack -------------------------------------------------------
//
// A network's lane flies control.c's cascade_fly with the commands its network gave at its
// last evaluation (held in the lane): each replaces what cascade_fly says it replaces, and the
// loops it replaces do not run (their memory and last terms stay as they were).

// the lanes' given parts (CASCADE_*) as masks
typedef struct {
    v4m thref, tau, ttot, rot, ul;
} NnGiven;

// the parts given in the pack's lanes into *g; false when no lane has any (a cascade's pack)
KINLINE bool nn_given(const Pack *pk, NnGiven *g) {
    *g = (NnGiven){.thref = vtrue(pk->g_thref),
                   .tau = vtrue(pk->g_tau),
                   .ttot = vtrue(pk->g_ttot),
                   .rot = vtrue(pk->g_rot),
                   .ul = vtrue(pk->g_ul)};
    v4m any = g->thref | g->tau | g->ttot | g->rot | g->ul;
    return (any[0] | any[1] | any[2] | any[3]) != 0;
}

// cascade_fly's theta_ref and ttot with the parts given (held where a part given replaces the
// loops that make them: torque or rotors)
KINLINE void nn_outer(const Pack *pk, const NnGiven *g, v4d *theta_ref, v4d *ttot) {
    v4m torque = g->rot | g->tau;
    *theta_ref = vsel(g->thref, vld(pk->v_thref), vsel(torque, vld(pk->theta_ref), *theta_ref));
    *ttot = vsel(g->ttot, vld(pk->v_ttot), vsel(g->rot, vld(pk->ttot), *ttot));
}

// ... its tau and u_l
KINLINE void nn_inner(const Pack *pk, const NnGiven *g, v4d *tau, v4d *ul) {
    *tau = vsel(g->tau, vld(pk->v_tau), vsel(g->rot, vld(pk->tau), *tau));
    *ul = vsel(g->ul, vld(pk->v_ul), *ul);
}

// ... and the rotor thrusts given in place of the mixer's (which is then not limited)
KINLINE void nn_rotors(const Pack *pk, const NnGiven *g, v4d tr[4], v4m *lim) {
    for (int i = 0; i < 4; i++) {
        tr[i] = vsel(g->rot, vld(pk->v_rot[i]), tr[i]);
    }
    *lim &= ~g->rot;
}

// the loops the given parts replace keep their memory and last terms (cascade_loops_flown)
KINLINE void nn_hold_loops(const Pack *pk, const NnGiven *g, PidStep ps[LOOP_COUNT]) {
    v4m torque = g->rot | g->tau;
    v4m held[LOOP_COUNT] = {
        [LOOP_X] = torque | g->thref,
        [LOOP_Z] = g->rot | g->ttot,
        [LOOP_THETA] = torque,
        [LOOP_PHI] = torque | g->thref,
        [LOOP_L] = g->ul,
    };
    for (int k = 0; k < LOOP_COUNT; k++) {
        v4m h = held[k];
        if ((h[0] | h[1] | h[2] | h[3]) == 0) {
            continue;
        }
        PidStep *o = &ps[k];
        o->ref = vsel(h, vld(pk->l_ref[k]), o->ref);
        o->meas = vsel(h, vld(pk->l_meas[k]), o->meas);
        o->p = vsel(h, vld(pk->l_p[k]), o->p);
        o->iterm = vsel(h, vld(pk->l_i[k]), o->iterm);
        o->ld = vsel(h, vld(pk->l_d[k]), o->ld);
        o->out = vsel(h, vld(pk->l_out[k]), o->out);
        o->sat = (h & vtrue(pk->l_sat[k])) | (~h & o->sat);
        o->frozen = (h & vtrue(pk->l_frozen[k])) | (~h & o->frozen);
        o->dterm = vsel(h, vld(pk->dterm[k]), o->dterm);
        o->inext = vsel(h, vld(pk->iterm[k]), o->inext);
        o->primed = vsel(h, vld(pk->primed[k]), o->primed);
    }
}

// one whole step of the pack's lanes: the integration, then everything sim_step does after
// it, vectorised for the quiet case. A lane whose step is not quiet (anything that would
// change the tether, touch the ground, hit a limit, start or end an event, or is not finite)
// keeps nothing: its bit in the result is set, and xn holds its state after the integration
// for the scalar code to finish the step from. Returns the lanes to hand to the scalar code.
// pre (NULL: none): the integration already done (pack_integrate at the state, a network's
// tick), taken instead of integrating again: the same numbers
KINLINE unsigned pack_step(Pack *pk, Trig trig, SimBatchIsa isa, bool track, const double (*pre)[W],
                           double xn_out[ST_COUNT][W]) {
    PackConst c;
    pack_const(pk, &c);
    v4d x[ST_COUNT];
    if (pre != NULL) {
        for (int i = 0; i < ST_COUNT; i++) {
            x[i] = vld(pre[i]);
        }
    } else {
        v4d sc0[4] = {vld(pk->sth), vld(pk->cth), vld(pk->sph), vld(pk->cph)};
        rk4_pack(pk, &c, trig, isa, sc0, x);
    }
    for (int i = 0; i < ST_COUNT; i++) {
        vst(xn_out[i], x[i]);
    }
    v4m in;
    for (int j = 0; j < W; j++) {
        in[j] = pk->in[j] ? -1 : 0;
    }
    v4d zero = vset(0.0);

    // step_after: the clock and the divergence check
    v4m sat_on = vtrue(pk->sat_on);
    v4d h = vld(pk->h);
    v4d sat_time = vsel(sat_on, vld(pk->sat_time) + h, vld(pk->sat_time));
    v4d step = vld(pk->step) + vset(1.0);
    v4d t = step * h;
    v4d sum = zero;
    for (int i = 0; i < ST_COUNT; i++) {
        sum = sum + x[i];
    }
    v4m ok = vfinite(sum);

    // contact: the quad above its floor and the payload above the ground where there is one
    v4d sth, cth, sph, cph;
    vsincos2(trig, isa, x[ST_TH], x[ST_PHI], &sth, &cth, &sph, &cph);
    v4d l = x[ST_L];
    v4m ground = vtrue(pk->ground);
    v4d payz = x[ST_ZQ] - l * cph;
    ok &= ~ground | ((v4m)(x[ST_ZQ] > vld(pk->floor_z)) & (v4m)(payz >= vld(pk->ground_z)));
    // sim.c's stage_rope_limits: a rope at a length limit is held there; one moving outward
    // is stopped by an impulse, the scalar code's
    v4d lmin = vld(pk->lmin), lmax = vld(pk->lmax);
    v4m atmax = (v4m)(l >= lmax), atlim = atmax | (v4m)(l <= lmin);
    v4m outward = (atmax & (v4m)(x[ST_LD] > zero)) | (~atmax & (v4m)(x[ST_LD] < zero));
    ok &= ~(atlim & outward);
    l = vsel(atlim, vsel(atmax, lmax, lmin), l);
    x[ST_L] = l;

    // the cascade (control.c's cascade_fly, no values given) on the true state
    PidStep ps[LOOP_COUNT];
    v4d tilt_x = pid_pack(pk, LOOP_X, vld(pk->rx), x[ST_XQ], x[ST_XQD], &ps[LOOP_X]);
    v4d tilt_phi = pid_pack(pk, LOOP_PHI, zero, x[ST_PHI], x[ST_PHID], &ps[LOOP_PHI]);
    v4d tilt = tilt_x - tilt_phi, gxmin = vld(pk->omin[LOOP_X]), gxmax = vld(pk->omax[LOOP_X]);
    tilt = vsel((v4m)(tilt < gxmin), gxmin, vsel((v4m)(tilt > gxmax), gxmax, tilt));
    v4d theta_ref = vneg(tilt);
    v4d uz = pid_pack(pk, LOOP_Z, vld(pk->rz), x[ST_ZQ], x[ST_ZQD], &ps[LOOP_Z]);
    v4d ct = vsel((v4m)(cth > vset(0.5)), cth, vset(0.5));
    v4d ttot = (vld(pk->mg) + uz) / ct;
    NnGiven gv;
    bool given = nn_given(pk, &gv);
    if (given) {
        nn_outer(pk, &gv, &theta_ref, &ttot);
    }
    v4d tau = pid_pack(pk, LOOP_THETA, theta_ref, x[ST_TH], x[ST_THD], &ps[LOOP_THETA]);
    v4d ul = pid_pack(pk, LOOP_L, vld(pk->rl), l, x[ST_LD], &ps[LOOP_L]);
    if (given) {
        nn_inner(pk, &gv, &tau, &ul);
    }

    // mixer.c's mixer_mix
    v4d tmax = vld(pk->tmax), tmax2 = vld(pk->tmax2);
    v4d mean = ttot / vset(4.0), diff = tau / vld(pk->d4);
    v4m lim = (v4m)(vabs(diff) > tmax2);
    diff = vsel(lim, (v4d)(((v4m)tmax2 & ~(v4m)vset(-0.0)) | ((v4m)diff & (v4m)vset(-0.0))), diff);
    v4d lo = vabs(diff), hi = tmax - vabs(diff);
    v4m mlo = (v4m)(mean < lo), mhi = (v4m)(mean > hi) & ~mlo;
    lim |= mlo | mhi;
    mean = vsel(mlo, lo, vsel(mhi, hi, mean));
    v4d t01 = mean - diff, t23 = mean + diff;
    v4d tr[4] = {t01, t01, t23, t23};
    if (given) {
        nn_rotors(pk, &gv, tr, &lim);
        nn_hold_loops(pk, &gv, ps);
    }

    // sim.c's control_apply: a finite command, then the actuator limits
    v4d csum = zero + tr[0] + tr[1] + tr[2] + tr[3] + ul;
    ok &= vfinite(csum);
    v4m mixer_lim = lim;
    v4m sat = lim;
    for (int i = 0; i < 4; i++) {
        v4m clo = (v4m)(tr[i] < zero), chi = (v4m)(tr[i] > tmax);
        sat |= clo | chi;
        tr[i] = vsel(clo, zero, vsel(chi, tmax, tr[i]));
    }
    v4d rmax = vld(pk->rmax);
    ul = vsel((v4m)(ul < vneg(rmax)), vneg(rmax), ul);
    ul = vsel((v4m)(ul > rmax), rmax, ul);
    // no feed beyond the length limits; a real command stopped there is an event
    v4m cut = ((v4m)(l >= lmax) & (v4m)(ul > zero)) | ((v4m)(l <= lmin) & (v4m)(ul < zero));
    ok &= ~(cut & (v4m)(vabs(ul) > vset(1e-6)));
    ul = vsel(cut, zero, ul);
    // saturation going on or off starts or ends an event: the scalar code's
    ok &= ~(sat ^ sat_on);
    // stage_statistics: the open saturation event goes on (its end, its peak, the worst)
    v4d m12 = vsel((v4m)(tr[0] > tr[1]), tr[0], tr[1]);
    v4d m34 = vsel((v4m)(tr[2] > tr[3]), tr[2], tr[3]);
    v4d tmaxu = vsel((v4m)(m12 > m34), m12, m34);
    v4d peak = vld(pk->ev_peak), worst = vld(pk->ev_worst);
    peak = vsel((v4m)(tmaxu > peak), tmaxu, peak);
    worst = vsel((v4m)(peak > worst), peak, worst);
    v4d sat_run = vsel(sat, vld(pk->sat_run) + h, zero);

    // the tension at the new state: a rope that would push goes to the scalar code
    PackConst cn = c;
    for (int i = 0; i < 4; i++) {
        cn.t[i] = tr[i];
    }
    cn.ul = ul;
    v4d k1[ST_COUNT];
    v4d q = derivs(&cn, x, sth, cth, sph, cph, k1);
    v4d ksum = zero;
    for (int i = 0; i < ST_COUNT; i++) {
        ksum = ksum + k1[i];
    }
    ok &= vfinite(q) & vfinite(ksum) & (v4m)(q >= zero);

    // the safety rules that apply, each broken when its margin is negative
    v4d phi = x[ST_PHI], aphi = vabs(phi);
    v4m attached = vtrue(pk->attached);
    v4m off_pad = (v4m)(vabs(x[ST_XQ] - vld(pk->pad_x)) > vld(pk->pad_r));
    v4m broken = attached &
                 ((v4m)(vld(pk->swing_max) - aphi < zero) | (v4m)(q - vld(pk->tension_min) < zero));
    broken |= (v4m)(vld(pk->tension_max) - q < zero);
    broken |= (v4m)(vld(pk->tilt_max) - vabs(x[ST_TH]) < zero);
    broken |= ground & off_pad & (v4m)((x[ST_ZQ] - vld(pk->ground_z)) - vld(pk->alt_min) < zero);
    broken |= (v4m)(vld(pk->sat_max) - sat_run < zero);
    ok &= ~broken;

    // keep the quiet lanes' step: every lane's stored whole in the common case
    v4m keep = in & ok;
    PackKeep kv = {.keep = keep,
                   .ev = keep & sat_on,
                   .q = q,
                   .step = step,
                   .t = t,
                   .tr = {tr[0], tr[1], tr[2], tr[3]},
                   .ul = ul,
                   .theta_ref = theta_ref,
                   .ttot = ttot,
                   .tau = tau,
                   .mixer_lim = vflag(mixer_lim),
                   .sc = {sth, cth, sph, cph},
                   .sat_time = sat_time,
                   .sat_run = sat_run,
                   .peak = peak,
                   .worst = worst,
                   .aphi = aphi,
                   .x = x,
                   .k1 = k1,
                   .ps = ps};
    v4d err[LOOP_COUNT] = {
        [LOOP_X] = x[ST_XQ] - vld(pk->rx), [LOOP_Z] = x[ST_ZQ] - vld(pk->rz),
        [LOOP_THETA] = x[ST_TH],           [LOOP_PHI] = phi,
        [LOOP_L] = l - vld(pk->rl),
    };
    for (int k = 0; k < LOOP_COUNT; k++) {
        kv.settled[k] = (v4m)(vabs(err[k]) <= vset(sim_settle_band[k]));
    }
    bool whole = vall(keep);
    if (whole) {
        pack_keep(pk, &kv, false);
    } else {
        pack_keep(pk, &kv, true);
    }
    if (track) {
        pack_worst(pk, keep, !whole, attached, ground, off_pad, x, q, sat_run);
    }
    unsigned out = 0;
    for (int j = 0; j < W; j++) {
        out |= pk->in[j] && ok[j] == 0 ? 1u << j : 0u;
        pk->nstep[j] += pk->in[j] && ok[j] != 0;
    }
    return out;
}

// rk4_pack alone, for flights whose step is plain but not quiet: the state after the step
// the pack's step integrated (rk4_pack) into xn_out, nothing else; at_state: the lanes hold a
// state of record (with its trig, as pack_step takes it: what a network evaluating at the
// step's end reads), else a scratch pack's (no trig at the state)
KINLINE void pack_integrate(const Pack *pk, Trig trig, SimBatchIsa isa, bool at_state,
                            double xn_out[ST_COUNT][W]) {
    PackConst c;
    pack_const(pk, &c);
    v4d x[ST_COUNT], sc0[4];
    if (at_state) {
        sc0[0] = vld(pk->sth), sc0[1] = vld(pk->cth), sc0[2] = vld(pk->sph), sc0[3] = vld(pk->cph);
    }
    rk4_pack(pk, &c, trig, isa, at_state ? sc0 : NULL, x);
    for (int i = 0; i < ST_COUNT; i++) {
        vst(xn_out[i], x[i]);
    }
}

// the kernels for each machine
#define KERNELS(sfx, attr, isa)                                                                    \
    static attr unsigned pack_step_##sfx(Pack *pk, Trig trig, const double(*pre)[W],               \
                                         double xn[ST_COUNT][W]) {                                 \
        return pack_step(pk, trig, isa, false, pre, xn);                                           \
    }                                                                                              \
    static attr unsigned pack_track_##sfx(Pack *pk, Trig trig, const double(*pre)[W],              \
                                          double xn[ST_COUNT][W]) {                                \
        return pack_step(pk, trig, isa, true, pre, xn);                                            \
    }                                                                                              \
    static attr void pack_integrate_##sfx(const Pack *pk, Trig trig, bool at_state,                \
                                          double xn[ST_COUNT][W]) {                                \
        pack_integrate(pk, trig, isa, at_state, xn);                                               \
    }
KERNELS(generic, , SIMBATCH_ISA_GENERIC)
#if defined(__x86_64__)
KERNELS(sse2, , SIMBATCH_ISA_SSE2) // the baseline x86-64 build is SSE2
#elif BATCH_X86
KERNELS(sse2, __attribute__((target("sse2"))), SIMBATCH_ISA_SSE2)
#endif
#if BATCH_X86
KERNELS(avx2, __attribute__((target("avx2"))), SIMBATCH_ISA_AVX2)
KERNELS(avx512, __attribute__((target("avx512f,avx512dq,avx512vl,avx512bw"))), SIMBATCH_ISA_AVX512)
#endif

static unsigned kern_step(const SimBatch *b, Pack *pk, const double (*pre)[W],
                          double xn[ST_COUNT][W]) {
    Trig trig = (Trig)b->trig;
    bool track = b->worst != NULL;
    switch (b->isa) {
#if BATCH_X86
    case SIMBATCH_ISA_AVX512:
        return track ? pack_track_avx512(pk, trig, pre, xn) : pack_step_avx512(pk, trig, pre, xn);
    case SIMBATCH_ISA_AVX2:
        return track ? pack_track_avx2(pk, trig, pre, xn) : pack_step_avx2(pk, trig, pre, xn);
    case SIMBATCH_ISA_SSE2:
        return track ? pack_track_sse2(pk, trig, pre, xn) : pack_step_sse2(pk, trig, pre, xn);
#endif
    default:
        return track ? pack_track_generic(pk, trig, pre, xn) : pack_step_generic(pk, trig, pre, xn);
    }
}

// pack_integrate on the batch's kernels
static void kern_integrate(const SimBatch *b, const Pack *pk, bool at_state,
                           double xn[ST_COUNT][W]) {
    Trig trig = (Trig)b->trig;
    switch (b->isa) {
#if BATCH_X86
    case SIMBATCH_ISA_AVX512:
        pack_integrate_avx512(pk, trig, at_state, xn);
        return;
    case SIMBATCH_ISA_AVX2:
        pack_integrate_avx2(pk, trig, at_state, xn);
        return;
    case SIMBATCH_ISA_SSE2:
        pack_integrate_sse2(pk, trig, at_state, xn);
        return;
#endif
    default:
        pack_integrate_generic(pk, trig, at_state, xn);
    }
}

// --- between a Sim and a lane --------------------------------------------------------------

// the cascade a flight's controller flies (a network's flies the loops it leaves)
static Cascade *lane_cascade(Sim *sim) {
    return sim->kind == CTRL_NN ? &sim->store.nn.cascade : &sim->store.cascade;
}

// a network's flight can fly in a pack: its own controller, its network evaluated in the
// core (not given from outside) or handed back to the cascade
static bool nn_lane_ok(const Sim *sim) {
    const NnCtrl *n = &sim->store.nn;
    if (sim->kind != CTRL_NN || sim->ctrl.ops != &nnctrl_ops ||
        sim->ctrl.self != (const void *)&sim->store) {
        return false;
    }
    const NnSpec *sp = n->spec;
    return !n->active || (sp->net != NULL && sp->net->n_in == sp->nin &&
                          sp->net->n_out == sp->nout && sp->nin <= NN_IO_MAX);
}

// lane j's held commands from n's (none: NULL, or the network does not fly)
static void nn_lane_given(Pack *pk, int j, const NnCtrl *n) {
    static const CascadeGiven none = {0};
    unsigned has = n != NULL && n->active ? n->given.has : 0;
    const CascadeGiven *g = has != 0 ? &n->given : &none;
    pk->g_thref[j] = (has & CASCADE_THETA_REF) ? 1.0 : 0.0;
    pk->g_tau[j] = (has & CASCADE_TAU) ? 1.0 : 0.0;
    pk->g_ttot[j] = (has & CASCADE_TTOT) ? 1.0 : 0.0;
    pk->g_rot[j] = (has & CASCADE_ROTORS) ? 1.0 : 0.0;
    pk->g_ul[j] = (has & CASCADE_UL) ? 1.0 : 0.0;
    pk->v_thref[j] = g->theta_ref;
    pk->v_tau[j] = g->tau;
    pk->v_ttot[j] = g->ttot;
    for (int i = 0; i < 4; i++) {
        pk->v_rot[i][j] = g->rotor[i];
    }
    pk->v_ul[j] = g->ul;
}

// a network's part of lane j from its flight sim (lane_enter)
static void nn_lane_enter(Pack *pk, int j, const Sim *sim) {
    const NnCtrl *n = sim->kind == CTRL_NN ? &sim->store.nn : NULL;
    pk->nn[j] = n != NULL;
    nn_lane_given(pk, j, n);
    pk->nn_count[j] = n != NULL ? n->count : 0;
    pk->nn_every[j] = n != NULL && n->active ? n->every : 0;
}

// ... and back (lane_leave: the held commands are the NnCtrl's own, stored at each evaluation)
static void nn_lane_leave(const Pack *pk, int j, Sim *sim) {
    if (pk->nn[j]) {
        sim->store.nn.count = pk->nn_count[j];
    }
}

// lane j's network evaluates at the update of the pack's step
static bool nn_lane_due(const Pack *pk, int j) {
    return pk->in[j] && pk->nn_every[j] > 0 && pk->nn_count[j] == 0;
}

// the clocks of the networks of the lanes whose step the pack kept (nnctrl_update's count)
static void nn_lanes_count(Pack *pk, unsigned back) {
    for (int j = 0; j < W; j++) {
        if (pk->in[j] && !(back >> j & 1u) && pk->nn_every[j] > 0) {
            pk->nn_count[j] = (pk->nn_count[j] + 1) % pk->nn_every[j];
        }
    }
}

// the open saturation event (NULL: none open, or pushed out of the log)
static Event *sat_event(Sim *sim) {
    unsigned long seq1 = sim->log.open_seq[EV_SATURATION];
    return seq1 == 0 ? NULL : (Event *)sim_event(sim, seq1 - 1);
}

// no event is open but the saturation event while the actuators are at a limit (a quiet
// step does not start or end one)
static bool events_quiet(const Sim *sim) {
    for (int k = 0; k < EV_KIND_COUNT; k++) {
        if (k != EV_SATURATION && sim->log.open_seq[k] != 0) {
            return false;
        }
    }
    bool open = sim->log.open_seq[EV_SATURATION] != 0;
    return open == sim->saturated && (!open || sat_event((Sim *)sim) != NULL);
}

// the flight's steps are plain and the pack's vector step can do all that sim_step does
// after the integration: its own cascade at every step (no shield), no delay, noise or wind, no
// scenario step waiting for the touchdown (a scenario's references are lane_scenario's), not
// resting on the ground (each step there is a contact), nothing held open, nothing that pauses
static bool pack_eligible(const Sim *sim) {
    const Disturb *d = &sim->def.disturb;
    const Scenario *sc = &sim->def.scenario;
    bool armed = !sim->released && !sim->manual && sim->player.step < sc->nsteps &&
                 sc->steps[sim->player.step].until == SCN_UNTIL_TOUCHDOWN;
    bool own = (sim->kind == CTRL_PID && sim->ctrl.ops == &cascade_ops &&
                sim->ctrl.self == (void *)&sim->store) ||
               nn_lane_ok(sim);
    return own && !sim->shield.on && sim->ctrl_every == 1 && sim->delay_s == 0 &&
           sim->delay_u == 0 && !sim->noisy && d->noise_q == 0.0 && d->wind[0] == 0.0 &&
           d->wind[1] == 0.0 && d->ngusts == 0 && d->turb_sigma == 0.0 && !sim->pause_control &&
           !sim->paused && !sim->def.tension_check && !armed && !sim->winch_cut && !sim->landed &&
           sim->touchdown_now < 0.0 && sim->low_q_time == 0.0 && !sim->touchdown_seen &&
           events_quiet(sim) && sim_step_plain(sim);
}

// flight sim into lane j: what the integration needs (all a plain step needs)
static void lane_load_model(Pack *pk, int j, const Sim *sim) {
    for (int i = 0; i < ST_COUNT; i++) {
        pk->x[i][j] = sim->x[i];
        pk->k1[i][j] = sim->k1[i];
    }
    for (int i = 0; i < 4; i++) {
        pk->t[i][j] = sim->u.u[IN_T1 + i];
    }
    pk->ul[j] = sim->u.u[IN_UL];
    pk->d[j] = sim->p.d;
    pk->omega[j] = sim->p.winch_omega;
    pk->g[j] = sim->p.g;
    pk->h[j] = sim->def.dt;
    pk->mu[j] = sim->dc.mu;
    pk->inv_mq[j] = sim->dc.inv_mq;
    pk->inv_mp[j] = sim->dc.inv_mp;
    pk->inv_iq[j] = sim->dc.inv_iq;
}

// flight sim into lane j as its state of record (pack_eligible(sim)), with its worst margins
// (w; NULL: not tracked)
static void lane_enter(Pack *pk, int j, Sim *sim, const SimBatchWorst *w) {
    const Params *p = &sim->p;
    const SafetyLimits *sl = &sim->def.safety;
    const Cascade *cs = lane_cascade(sim);
    lane_load_model(pk, j, sim);
    nn_lane_enter(pk, j, sim);
    pk->q[j] = sim->q;
    pk->meas_q[j] = sim->meas_q;
    pk->step[j] = (double)sim->step;
    pk->mg[j] = (p->m_q + p->m_p) * p->g;
    pk->d4[j] = 4.0 * p->d;
    pk->tmax[j] = p->thrust_max;
    pk->tmax2[j] = p->thrust_max / 2.0;
    pk->rmax[j] = p->winch_rate_max;
    pk->lmin[j] = p->length_min;
    pk->lmax[j] = p->length_max;
    pk->ground[j] = p->ground ? 1.0 : 0.0;
    pk->floor_z[j] = p->ground_z + p->gear;
    pk->ground_z[j] = p->ground_z;
    pk->rx[j] = sim->ref.x;
    pk->rz[j] = sim->ref.z;
    pk->rl[j] = sim->ref.l;
    pk->cdt[j] = sim->def.control_dt;
    for (int k = 0; k < LOOP_COUNT; k++) {
        const Pid *pid = &cs->loop[k];
        const PidGains *g = &pid->g;
        pk->kp[k][j] = g->kp;
        pk->ki[k][j] = g->ki;
        pk->kd[k][j] = g->kd;
        pk->omin[k][j] = g->out_min;
        pk->omax[k][j] = g->out_max;
        pk->tf[k][j] = g->tf;
        pk->alpha[k][j] = sim->def.control_dt / (g->tf + sim->def.control_dt);
        pk->iterm[k][j] = pid->iterm;
        pk->dterm[k][j] = pid->dterm;
        pk->primed[k][j] = pid->primed ? 1.0 : 0.0;
        pk->l_ref[k][j] = pid->last.ref;
        pk->l_meas[k][j] = pid->last.meas;
        pk->l_p[k][j] = pid->last.p;
        pk->l_i[k][j] = pid->last.i;
        pk->l_d[k][j] = pid->last.d;
        pk->l_out[k][j] = pid->last.out;
        pk->l_sat[k][j] = pid->last.saturated ? 1.0 : 0.0;
        pk->l_frozen[k][j] = pid->last.frozen ? 1.0 : 0.0;
        pk->settle[k][j] = sim->stats.settle[k];
        pk->settled[k][j] = sim->stats.settled[k] ? 1.0 : 0.0;
    }
    pk->theta_ref[j] = cs->theta_ref;
    pk->ttot[j] = cs->ttot;
    pk->tau[j] = cs->tau;
    pk->mixer_lim[j] = cs->mixer_limited ? 1.0 : 0.0;
    const QtTrig *tr = qt_trig(&sim->trig, sim->x[ST_TH], sim->x[ST_PHI]); // the Sim's kept one
    pk->sth[j] = tr->sth;
    pk->cth[j] = tr->cth;
    pk->sph[j] = tr->sph;
    pk->cph[j] = tr->cph;
    pk->sat_on[j] = sim->saturated ? 1.0 : 0.0;
    pk->sat_time[j] = sim->stats.sat_time;
    pk->sat_run[j] = sim->sat_run;
    const Event *e = sat_event(sim);
    pk->ev_t1[j] = e != NULL ? e->t1 : 0.0;
    pk->ev_peak[j] = e != NULL ? e->peak : 0.0;
    pk->ev_worst[j] = sim->log.worst[EV_SATURATION];
    pk->q_min[j] = sim->stats.q_min;
    pk->q_max[j] = sim->stats.q_max;
    pk->phi_absmax[j] = sim->stats.phi_absmax;
    pk->swing_max[j] = sl->swing_max;
    pk->tension_min[j] = sl->tension_min;
    pk->tension_max[j] = sl->tension_max;
    pk->tilt_max[j] = sl->tilt_max;
    pk->alt_min[j] = sl->altitude_min;
    pk->pad_x[j] = sim->def.pad_x;
    pk->pad_r[j] = sl->pad_radius;
    pk->sat_max[j] = sl->saturation_time_max;
    pk->attached[j] = sim->released ? 0.0 : 1.0;
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        pk->lim[k][j] = *(const double *)((const char *)sl + safety_rules[k].limit);
        pk->wm[k][j] = w != NULL ? w->margin[k] : 0.0;
        pk->wn[k][j] = w != NULL ? w->norm[k] : 0.0;
    }
    pk->in[j] = true;
    pk->nstep[j] = 0;
}

// lane j back into its flight sim, which is then its state of record again: exactly what
// sim_step would have left after the quiet steps the lane took (and its worst margins into w,
// when not NULL)
static void lane_leave(Pack *pk, int j, Sim *sim, SimBatchWorst *w) {
    pk->in[j] = false;
    for (int k = 0; w != NULL && k < SAFETY_RULE_COUNT; k++) {
        w->margin[k] = pk->wm[k][j];
        w->norm[k] = pk->wn[k][j];
    }
    if (pk->nstep[j] == 0) {
        return; // nothing happened since it came in
    }
    Cascade *cs = lane_cascade(sim);
    nn_lane_leave(pk, j, sim);
    for (int i = 0; i < ST_COUNT; i++) {
        sim->x[i] = pk->x[i][j];
        sim->k1[i] = pk->k1[i][j];
    }
    for (int i = ST_COUNT; i < X_COUNT; i++) {
        sim->k1[i] = 0.0;
    }
    qt_trig_forget(&sim->trig);
    dyn_payload_to_x(&sim->s, sim->x + X_XP);
    sim->step = (long)pk->step[j];
    for (int i = 0; i < 4; i++) {
        sim->u.u[IN_T1 + i] = pk->t[i][j];
    }
    sim->u.u[IN_UL] = pk->ul[j];
    sim->cmd = sim->u;
    sim->q = pk->q[j];
    sim->meas = sim->s;
    sim->meas_q = pk->meas_q[j];
    sim->r = sim->s.s[ST_L];
    sim->rdot = sim->s.s[ST_LD];
    sim->landed = false;
    sim->ref = (Reference){.x = pk->rx[j], .z = pk->rz[j], .l = pk->rl[j]};
    sim->wind[0] = sim->wind[1] = 0.0;
    for (int k = 0; k < LOOP_COUNT; k++) {
        Pid *pid = &cs->loop[k];
        pid->iterm = pk->iterm[k][j];
        pid->dterm = pk->dterm[k][j];
        pid->primed = pk->primed[k][j] != 0.0;
        pid->last = (PidTerms){
            .ref = pk->l_ref[k][j],
            .meas = pk->l_meas[k][j],
            .p = pk->l_p[k][j],
            .i = pk->l_i[k][j],
            .d = pk->l_d[k][j],
            .out = pk->l_out[k][j],
            .saturated = pk->l_sat[k][j] != 0.0,
            .frozen = pk->l_frozen[k][j] != 0.0,
        };
        sim->stats.settle[k] = pk->settle[k][j];
        sim->stats.settled[k] = pk->settled[k][j] != 0.0;
    }
    cs->theta_ref = pk->theta_ref[j];
    cs->ttot = pk->ttot[j];
    cs->tau = pk->tau[j];
    cs->mixer_limited = pk->mixer_lim[j] != 0.0;
    sim->saturated = pk->sat_on[j] != 0.0;
    sim->stats.sat_time = pk->sat_time[j];
    sim->sat_run = pk->sat_run[j];
    Event *e = sat_event(sim);
    if (e != NULL) {
        e->t1 = pk->ev_t1[j];
        e->peak = pk->ev_peak[j];
        sim->log.worst[EV_SATURATION] = pk->ev_worst[j];
    }
    sim->stats.q_min = pk->q_min[j];
    sim->stats.q_max = pk->q_max[j];
    sim->stats.phi_absmax = pk->phi_absmax[j];
}

// --- stepping ------------------------------------------------------------------------------

// the flight of a lane known to have one
static Sim *lane_flight(SimBatch *b, int p, int j) {
    return &b->sims[p * W + j];
}

// the lane's flight, or NULL past the end of the batch
static Sim *lane_sim(SimBatch *b, int p, int j) {
    int i = p * W + j;
    return i < b->n ? &b->sims[i] : NULL;
}

// flight i's worst margins (NULL: not tracked)
static SimBatchWorst *flight_worst(const SimBatch *b, int i) {
    return b->worst != NULL ? &b->worst[i] : NULL;
}

// flight i has taken its sim_steps_total (tracked only; else never)
static bool flight_done(const SimBatch *b, int i) {
    if (b->end == NULL) {
        return false;
    }
    const Pack *pk = &b->packs[i / W];
    long step = pk->in[i % W] ? (long)pk->step[i % W] : b->sims[i].step;
    return step >= b->end[i];
}

// the margins after a step of flight i out of its pack folded into its worst (tracked, still
// SIM_OK): as assure.c's loop over sim_step does it
static void fold_scalar(SimBatch *b, int i) {
    SimBatchWorst *w = flight_worst(b, i);
    const Sim *sim = &b->sims[i];
    if (w == NULL || sim->status != SIM_OK) {
        return;
    }
    double m[SAFETY_RULE_COUNT], n[SAFETY_RULE_COUNT];
    safety_margins(sim, m, n);
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        w->margin[k] = m[k] < w->margin[k] ? m[k] : w->margin[k];
        w->norm[k] = n[k] < w->norm[k] ? n[k] : w->norm[k];
    }
}

// finish the step of sim, integrated into xn's lane j, by the scalar code
static void finish_scalar(Sim *sim, double xn[ST_COUNT][W], int j) {
    State before = sim->s;
    for (int i = 0; i < ST_COUNT; i++) {
        sim->x[i] = xn[i][j];
    }
    sim_step_integrated(sim, &before);
}

// the references of lane j's scenario at the end of the step the lane is about to take, into
// the lane (sim's player goes on with them): false when a scenario step begins or ends in
// that step (its actions are the scalar code's), and nothing is changed
static bool lane_scenario(Pack *pk, int j, Sim *sim) {
    const Scenario *sc = &sim->def.scenario;
    if (sc->nsteps == 0 || sim->manual || sim->hold || sim->player.step >= sc->nsteps) {
        return true;
    }
    ScnPlayer pl = sim->player;
    Reference ref = {.x = pk->rx[j], .z = pk->rz[j], .l = pk->rl[j]};
    // sim_time after the step; the touchdown is not armed in a pack (pack_eligible)
    const ScnStep *st = scn_advance(&pl, sc, (pk->step[j] + 1.0) * pk->h[j], false, &ref);
    if (st != NULL || pl.step != sim->player.step) {
        return false;
    }
    sim->player = pl;
    pk->rx[j] = ref.x;
    pk->rz[j] = ref.z;
    pk->rl[j] = ref.l;
    return true;
}

// the start of a step of pack p's running flights: the quiet ones into the pack, the lanes of
// the other plain ones into *plain_out (to integrate together), the rest into *scalar_out
static void step_pack_lanes(SimBatch *b, int p, unsigned *plain_out, unsigned *scalar_out) {
    Pack *pk = &b->packs[p];
    unsigned plain = 0, scalar = 0; // lanes out of the pack
    for (int j = 0; j < W; j++) {
        Sim *sim = lane_sim(b, p, j);
        if (sim == NULL || sim->status != SIM_OK) {
            continue;
        }
        if (flight_done(b, p * W + j)) {
            if (pk->in[j]) {
                lane_leave(pk, j, sim, flight_worst(b, p * W + j)); // its whole flight flown
            }
            continue;
        }
        if (pk->in[j]) {
            continue;
        }
        if (b->vector && pack_eligible(sim)) {
            lane_enter(pk, j, sim, flight_worst(b, p * W + j));
        } else if (b->vector && sim_step_plain(sim)) {
            plain |= 1u << j;
        } else {
            scalar |= 1u << j;
        }
    }
    // a scenario playing: its references for this step, or the lane leaves for a step that
    // begins or ends
    for (int j = 0; j < W; j++) {
        if (pk->in[j] && !lane_scenario(pk, j, lane_flight(b, p, j))) {
            Sim *sim = lane_flight(b, p, j);
            lane_leave(pk, j, sim, flight_worst(b, p * W + j));
            if (sim_step_plain(sim)) {
                plain |= 1u << j;
            } else {
                scalar |= 1u << j;
            }
        }
    }
    *plain_out = plain;
    *scalar_out = scalar;
}

// the rest of the step of pack p: the pack's lanes stepped, the plain lanes out of it
// integrated together and finished by the scalar code, the rest stepped by sim_step
// what a network's controller held before an evaluation in its pack (on: there was one),
// put back when the lane's step goes to the scalar code, which evaluates the same again at
// its update, or stops before it (a crash, a NaN) as the flight alone does
typedef struct {
    bool on;
    double sig[NN_IO_MAX], xin[NN_IO_MAX], y[NN_IO_MAX];
    CascadeGiven given;
} NnSaved;

static void nn_save(NnSaved *sv, const NnCtrl *n) {
    sv->on = true;
    memcpy(sv->sig, n->sig, sizeof sv->sig);
    memcpy(sv->xin, n->xin, sizeof sv->xin);
    memcpy(sv->y, n->y, sizeof sv->y);
    sv->given = n->given;
}

static void nn_restore(const NnSaved *sv, Sim *sim) {
    if (sv == NULL || !sv->on) {
        return;
    }
    NnCtrl *n = &sim->store.nn;
    memcpy(n->sig, sv->sig, sizeof sv->sig);
    memcpy(n->xin, sv->xin, sizeof sv->xin);
    memcpy(n->y, sv->y, sizeof sv->y);
    n->given = sv->given;
}

// (saved: the pack's lanes' NnSaved, W of them)
// (pre: the pack's integration already done, or NULL)
static void step_pack_rest(SimBatch *b, int p, unsigned plain, unsigned scalar,
                           const NnSaved *saved, const double (*pre)[W], SimBatchCount *cnt) {
    Pack *pk = &b->packs[p];
    double xn[ST_COUNT][W];
    bool any = false;
    for (int j = 0; j < W; j++) {
        any |= pk->in[j];
    }
    if (any) {
        unsigned back = kern_step(b, pk, pre, xn);
        nn_lanes_count(pk, back);
        for (int j = 0; j < W; j++) {
            if (back >> j & 1u) {
                // not quiet: the scalar code finishes this step from the integrated state
                Sim *sim = lane_flight(b, p, j);
                nn_restore(&saved[j], sim);
                lane_leave(pk, j, sim, flight_worst(b, p * W + j));
                finish_scalar(sim, xn, j);
                fold_scalar(b, p * W + j);
                cnt->vec++;
            } else if (pk->in[j]) {
                cnt->vec++;
                cnt->pack++;
            }
        }
    }
    if (plain != 0) {
        // the plain flights out of the pack: integrated together in a scratch pack (the lanes
        // without one carry a copy)
        Pack scratch;
        int first = __builtin_ctz(plain);
        for (int j = 0; j < W; j++) {
            lane_load_model(&scratch, j, lane_flight(b, p, (plain >> j & 1u) ? j : first));
        }
        kern_integrate(b, &scratch, false, xn);
        for (int j = 0; j < W; j++) {
            if (plain >> j & 1u) {
                finish_scalar(lane_flight(b, p, j), xn, j);
                fold_scalar(b, p * W + j);
                cnt->vec++;
            }
        }
    }
    for (int j = 0; j < W; j++) {
        if (scalar >> j & 1u) {
            sim_step(lane_flight(b, p, j));
            fold_scalar(b, p * W + j);
            cnt->sca++;
        }
    }
}

// one step of flight i alone (its pack is not wholly in the caller's range): out of its pack,
// integrated on the vector path when plain
static void step_one(SimBatch *b, int i, SimBatchCount *cnt) {
    Sim *sim = &b->sims[i];
    Pack *pk = &b->packs[i / W];
    if (pk->in[i % W]) {
        lane_leave(pk, i % W, sim, flight_worst(b, i));
    }
    if (sim->status != SIM_OK || flight_done(b, i)) {
        return;
    }
    if (b->vector && sim_step_plain(sim)) {
        Pack scratch;
        double xn[ST_COUNT][W];
        for (int j = 0; j < W; j++) {
            lane_load_model(&scratch, j, sim);
        }
        kern_integrate(b, &scratch, false, xn);
        finish_scalar(sim, xn, 0);
        fold_scalar(b, i);
        cnt->vec++;
        return;
    }
    sim_step(sim);
    fold_scalar(b, i);
    cnt->sca++;
}

// the end of a range's stepping: its counts c added to the caller's *out; returns the
// number of its flights still SIM_OK (and, tracked, not through their flight)
static int range_end(const SimBatch *b, int from, int to, const SimBatchCount *c,
                     SimBatchCount *out) {
    out->vec += c->vec;
    out->sca += c->sca;
    out->pack += c->pack;
    int running = 0;
    for (int i = from; i < to; i++) {
        running += b->sims[i].status == SIM_OK && !flight_done(b, i);
    }
    return running;
}

// packs stepped together: their networks evaluate at once
enum { NN_TICK_PACKS = NN_BATCH_ROWS / W, NN_TICK_WIDTH = 64 };

// the network evaluations due at this step in packs p0..p1-1 (at most NN_TICK_PACKS), before
// their vector steps: each lane's state after the step's integration and its rope limits (what
// pack_step's cascade will see), the inputs by nnctrl_inputs, one nn_eval_batch over the rows
// of each network, the outputs stored by nnctrl_store, and the lanes' held commands from them.
// A lane whose step then is not quiet goes to the scalar code with its network still due, and
// there evaluates the same again.
// The integration of each ticking pack is kept in pre[p - p0] (ticked[p - p0] set) for its
// pack_step to take.
static void nn_ticks(SimBatch *b, int p0, int p1, NnSaved saved[][W], double pre[][ST_COUNT][W],
                     bool *ticked) {
    enum { ROWS = NN_TICK_PACKS * W };
    NnCtrl *who[ROWS];
    int lane[ROWS], np = 0;
    for (int p = p0; p < p1; p++) {
        Pack *pk = &b->packs[p];
        unsigned due = 0;
        for (int j = 0; j < W; j++) {
            due |= nn_lane_due(pk, j) ? 1u << j : 0u;
        }
        if (due == 0) {
            continue;
        }
        double(*xn)[W] = pre[p - p0];
        kern_integrate(b, pk, true, xn);
        ticked[p - p0] = true;
        for (int j = 0; j < W; j++) {
            if (!(due >> j & 1u)) {
                continue;
            }
            Sim *sim = lane_flight(b, p, j);
            State meas; // sim.c's control_measure after stage_rope_limits
            for (int i = 0; i < ST_COUNT; i++) {
                meas.s[i] = xn[i][j];
            }
            double l = meas.s[ST_L], lmax = pk->lmax[j], lmin = pk->lmin[j];
            if (l >= lmax || l <= lmin) {
                meas.s[ST_L] = l >= lmax ? lmax : lmin;
            }
            Reference ref = {.x = pk->rx[j], .z = pk->rz[j], .l = pk->rl[j]};
            CtrlIn in = {.t = (pk->step[j] + 1.0) * pk->h[j],
                         .dt = pk->cdt[j],
                         .p = &sim->p,
                         .meas = &meas,
                         .ref = &ref,
                         .q = pk->q[j]};
            NnCtrl *n = &sim->store.nn;
            nn_save(&saved[p - p0][j], n);
            nnctrl_inputs(n->spec, &in, n->sig, n->xin);
            who[np] = n;
            lane[np++] = p * W + j;
        }
    }
    // one batch of rows a network
    double x[ROWS * NN_IO_MAX], y[ROWS * NN_IO_MAX];
    int rows[ROWS];
    bool done[ROWS] = {false};
    for (int r = 0; r < np; r++) {
        if (done[r]) {
            continue;
        }
        const Net *net = who[r]->spec->net;
        int m = 0;
        for (int k = r; k < np; k++) {
            if (!done[k] && who[k]->spec->net == net) {
                memcpy(x + (size_t)m * (size_t)net->n_in, who[k]->xin,
                       (size_t)net->n_in * sizeof x[0]);
                rows[m++] = k;
                done[k] = true;
            }
        }
        // the batch's scratch on the stack for networks up to NN_TICK_WIDTH wide (64 kB), so
        // the common tick allocates nothing; a wider one takes it from the heap
        double stack_scratch[2 * ROWS * NN_TICK_WIDTH];
        size_t need = nn_batch_scratch_doubles(net, (size_t)m);
        double *heap = need > sizeof stack_scratch / sizeof stack_scratch[0]
                           ? malloc(need * sizeof *heap)
                           : NULL;
        double *scratch = heap != NULL                       ? heap
                          : need <= 2 * ROWS * NN_TICK_WIDTH ? stack_scratch
                                                             : NULL;
        if (scratch != NULL) {
            nn_eval_batch(net, (size_t)m, x, y, scratch);
        }
        for (int i = 0; i < m; i++) {
            NnCtrl *n = who[rows[i]];
            if (scratch != NULL) {
                nnctrl_store(n, y + (size_t)i * (size_t)net->n_out);
            } else { // no room for the batch: row by row, the same numbers
                nn_eval(net, n->xin, n->y, n->scratch);
                nnctrl_store(n, n->y);
            }
            int f = lane[rows[i]];
            nn_lane_given(&b->packs[f / W], f % W, n);
        }
        free(heap);
    }
}

// one step of the whole packs p0..p1-1 (at most NN_TICK_PACKS)
static void step_packs(SimBatch *b, int p0, int p1, SimBatchCount *cnt) {
    unsigned plain[NN_TICK_PACKS], scalar[NN_TICK_PACKS];
    NnSaved saved[NN_TICK_PACKS][W];
    double pre[NN_TICK_PACKS][ST_COUNT][W];
    bool ticked[NN_TICK_PACKS] = {false};
    for (int p = p0; p < p1; p++) {
        step_pack_lanes(b, p, &plain[p - p0], &scalar[p - p0]);
        for (int j = 0; j < W; j++) {
            saved[p - p0][j].on = false;
        }
    }
    nn_ticks(b, p0, p1, saved, pre, ticked);
    for (int p = p0; p < p1; p++) {
        step_pack_rest(b, p, plain[p - p0], scalar[p - p0], saved[p - p0],
                       ticked[p - p0] ? (const double(*)[W])pre[p - p0] : NULL, cnt);
    }
}

int simbatch_step_range(SimBatch *b, int from, int to, SimBatchCount *out) {
    SimBatchCount c = {0}, *cnt = &c; // counted here, not in the caller's (shared) line
    int i = from;
    while (i < to) {
        int p = i / W, end = p * W + W < b->n ? p * W + W : b->n;
        if (i == p * W && end <= to) {
            // whole packs, as many as come in a row (up to NN_TICK_PACKS)
            int p1 = p + 1;
            while (p1 - p < NN_TICK_PACKS && p1 * W < to &&
                   (p1 * W + W < b->n ? p1 * W + W : b->n) <= to) {
                p1++;
            }
            step_packs(b, p, p1, cnt);
            i = p1 * W < b->n ? p1 * W : b->n;
        } else {
            step_one(b, i, cnt);
            i++;
        }
    }
    return range_end(b, from, to, &c, out);
}

int simbatch_run_range(SimBatch *b, int from, int to, long steps, SimBatchCount *out) {
    SimBatchCount c = {0}, *cnt = &c;
    // a few packs at a time through all the steps, so that their data stays in cache
    enum { GROUP = NN_TICK_PACKS * W };
    for (int g = from; g < to; g += GROUP) {
        int end = to - g < GROUP ? to : g + GROUP;
        for (long k = 0; k < steps; k++) {
            if (simbatch_step_range(b, g, end, cnt) == 0) {
                break;
            }
        }
    }
    return range_end(b, from, to, &c, out);
}

static void count_add(SimBatch *b, const SimBatchCount *c) {
    b->steps_vec += c->vec;
    b->steps_sca += c->sca;
    b->steps_pack += c->pack;
}

int simbatch_run(SimBatch *b, long steps) {
    SimBatchCount c = {0};
    int running = simbatch_run_range(b, 0, b->n, steps, &c);
    count_add(b, &c);
    return running;
}

int simbatch_step(SimBatch *b) {
    SimBatchCount c = {0};
    int running = simbatch_step_range(b, 0, b->n, &c);
    count_add(b, &c);
    return running;
}

void simbatch_share(const SimBatch *b, int k, int parts, int *from, int *to) {
    int npacks = (b->n + W - 1) / W;
    int p0 = (int)((long)npacks * k / parts), p1 = (int)((long)npacks * (k + 1) / parts);
    *from = p0 * W < b->n ? p0 * W : b->n;
    *to = p1 * W < b->n ? p1 * W : b->n;
}

int simbatch_init(SimBatch *b, const SimDef *defs, int n, SimBatchPath path, char *err,
                  size_t errsz) {
    *b = (SimBatch){0};
    if (n < 1) {
        snprintf(err, errsz, "a batch needs at least one flight (got %d)", n);
        return -1;
    }
    int npacks = (n + W - 1) / W;
    Sim *sims = calloc((size_t)n, sizeof *sims);
    Pack *packs = aligned_alloc(_Alignof(Pack), (size_t)npacks * sizeof *packs);
    if (sims == NULL || packs == NULL) {
        snprintf(err, errsz, "out of memory for %d flights", n);
        free(sims);
        free(packs);
        return -1;
    }
    memset(packs, 0, (size_t)npacks * sizeof *packs);
    for (int i = 0; i < n; i++) {
        if (sim_init(&sims[i], &defs[i]) != 0) {
            snprintf(err, errsz, "flight %d: %s", i, sims[i].reason);
            free(sims);
            free(packs);
            return -1;
        }
    }
    // lanes out of a pack compute on numbers too: start them all from the pack's first flight
    for (int p = 0; p < npacks; p++) {
        for (int j = 0; j < W; j++) {
            lane_enter(&packs[p], j, &sims[p * W], NULL);
            packs[p].in[j] = false;
        }
    }
    *b = (SimBatch){.sims = sims,
                    .packs = packs,
                    .n = n,
                    .isa = simbatch_isa_best(),
                    .vector = path == SIMBATCH_PATH_VECTOR ||
                              (path == SIMBATCH_PATH_AUTO && simbatch_vector_available())};
    return 0;
}

void simbatch_free(SimBatch *b) {
    free(b->worst);
    free(b->end);
    free(b->sims);
    free(b->packs);
    *b = (SimBatch){0};
}

void simbatch_sync(SimBatch *b) {
    for (int i = 0; i < b->n; i++) {
        Pack *pk = &b->packs[i / W];
        if (pk->in[i % W]) {
            lane_leave(pk, i % W, &b->sims[i], flight_worst(b, i));
        }
    }
}

// flight i's worst margins from its current state (tracked)
static void worst_start(SimBatch *b, int i) {
    SimBatchWorst *w = &b->worst[i];
    safety_margins(&b->sims[i], w->margin, w->norm);
}

int simbatch_track(SimBatch *b) {
    if (b->worst != NULL) {
        return 0;
    }
    SimBatchWorst *worst = malloc((size_t)b->n * sizeof *worst);
    long *end = malloc((size_t)b->n * sizeof *end);
    if (worst == NULL || end == NULL) {
        free(worst);
        free(end);
        return -1;
    }
    simbatch_sync(b);
    b->worst = worst;
    b->end = end;
    for (int i = 0; i < b->n; i++) {
        worst_start(b, i);
        end[i] = sim_steps_total(&b->sims[i]);
    }
    return 0;
}

const SimBatchWorst *simbatch_worst(SimBatch *b, int i) {
    simbatch_sim(b, i);
    return flight_worst(b, i);
}

void simbatch_reset(SimBatch *b) {
    for (int i = 0; i < b->n; i++) {
        b->packs[i / W].in[i % W] = false; // the Sim starts over: nothing to keep
        sim_reset(&b->sims[i]);
        if (b->worst != NULL) {
            worst_start(b, i);
        }
    }
    b->steps_vec = b->steps_sca = b->steps_pack = 0;
}

int simbatch_set_trig(SimBatch *b, SimBatchTrig trig) {
    if (trig != SIMBATCH_TRIG_EXACT && !b->vector) {
        return -1;
    }
    b->trig = trig;
    return 0;
}

int simbatch_set_isa(SimBatch *b, SimBatchIsa isa) {
    bool ok = isa == SIMBATCH_ISA_GENERIC;
#if defined(__x86_64__)
    ok |= isa == SIMBATCH_ISA_SSE2;
#elif BATCH_X86
    ok |= isa == SIMBATCH_ISA_SSE2 && __builtin_cpu_supports("sse2");
#endif
    ok |= isa == SIMBATCH_ISA_AVX2 && simbatch_vector_available();
    ok |= isa == SIMBATCH_ISA_AVX512 && avx512_available();
    if (!ok) {
        return -1;
    }
    b->isa = isa;
    return 0;
}

Sim *simbatch_sim(SimBatch *b, int i) {
    Pack *pk = &b->packs[i / W];
    if (pk->in[i % W]) {
        lane_leave(pk, i % W, &b->sims[i], flight_worst(b, i));
    }
    return &b->sims[i];
}

double simbatch_vector_share(const SimBatch *b) {
    unsigned long long all = b->steps_vec + b->steps_sca;
    return all > 0 ? (double)b->steps_vec / (double)all : 0.0;
}

double simbatch_pack_share(const SimBatch *b) {
    unsigned long long all = b->steps_vec + b->steps_sca;
    return all > 0 ? (double)b->steps_pack / (double)all : 0.0;
}

int simbatch_reset_flight(SimBatch *b, int i, const SimDef *def, char *err, size_t errsz) {
    Sim *sim = &b->sims[i];
    if (def != NULL) {
        // the definition tried on a flight of its own first: refused, flight i stays as it was
        Sim *check = malloc(sizeof *check);
        if (check == NULL) {
            snprintf(err, errsz, "out of memory");
            return -1;
        }
        int rc = sim_init(check, def);
        if (rc != 0) {
            snprintf(err, errsz, "%s", check->reason);
        }
        free(check);
        if (rc != 0) {
            return -1;
        }
    }
    b->packs[i / W].in[i % W] = false; // the Sim starts over: nothing of its lane to keep
    if (def != NULL) {
        sim_init(sim, def);
    } else {
        sim_reset(sim);
    }
    if (b->worst != NULL) {
        worst_start(b, i);
        b->end[i] = sim_steps_total(sim);
    }
    return 0;
}
