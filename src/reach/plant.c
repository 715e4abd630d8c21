#include "plant.h"

#include <math.h>

// 1 / k as an interval
static Iv inv_int(int k) {
    return iv_div(iv_pt(1.0), iv_pt((double)k));
}

// r = sum_{j=0..k} a_j b_{k-j}
static void cauchy(Dv *r, const Dv *a, const Dv *b, int k, int ng) {
    dv_mul(r, &a[0], &b[k], ng);
    for (int j = 1; j <= k; j++) {
        dv_fma(r, &a[j], &b[k - j], ng);
    }
}

// coefficient k of sin a and cos a
static void sincos_k(Dv *s, Dv *c, const Dv *a, int k, int ng) {
    if (k == 0) {
        Iv sv, cv;
        iv_sincos(a[0].v, &sv, &cv);
        dv_chain(&s[0], &a[0], sv, cv, ng);
        dv_chain(&c[0], &a[0], cv, iv_neg(sv), ng);
        return;
    }
    // s_k = 1/k sum j a_j c_{k-j},  c_k = -1/k sum j a_j s_{k-j}
    Dv ss, cs, t;
    Dv ja;
    dv_const(&ss, iv_pt(0.0), ng);
    dv_const(&cs, iv_pt(0.0), ng);
    for (int j = 1; j <= k; j++) {
        dv_scale(&ja, &a[j], iv_pt((double)j), ng);
        dv_mul(&t, &ja, &c[k - j], ng);
        dv_add(&ss, &ss, &t, ng);
        dv_mul(&t, &ja, &s[k - j], ng);
        dv_add(&cs, &cs, &t, ng);
    }
    Iv ik = inv_int(k);
    dv_scale(&s[k], &ss, ik, ng);
    dv_scale(&c[k], &cs, iv_neg(ik), ng);
}

// coefficient k of c = a / b: (a_k - sum_{j=1..k} b_j c_{k-j}) / b_0
static void div_k(Dv *c, const Dv *a, const Dv *b, int k, int ng) {
    Dv num = a[k], t;
    for (int j = 1; j <= k; j++) {
        dv_mul(&t, &b[j], &c[k - j], ng);
        dv_sub(&num, &num, &t, ng);
    }
    dv_div(&c[k], &num, &b[0], ng);
}

void plant_fix(PlantFix *f) {
    int ng = f->ng;
    Dv m;
    f->ttot = f->u[RU_TTOT];
    dv_div(&f->tau_i, &f->u[RU_TAU], &f->par[RP_IQ], ng);
    Dv one;
    dv_const(&one, iv_pt(1.0), ng);
    dv_div(&f->inv_mq, &one, &f->par[RP_MQ], ng);
    dv_mul(&f->t_mq, &f->ttot, &f->inv_mq, ng);
    dv_add(&m, &f->par[RP_MQ], &f->par[RP_MP], ng);
    Dv frac;
    dv_div(&frac, &f->par[RP_MP], &m, ng);
    dv_mul(&f->at, &frac, &f->ttot, ng);
    dv_mul(&f->mu, &frac, &f->par[RP_MQ], ng);
}

void plant_series(const PlantFix *f, PlantSeries *ps, int K) {
    int ng = f->ng;
    Dv(*s)[RK_MAX + 1] = ps->s;
    Dv t, t2;
    for (int k = 0; k < K; k++) {
        // trig of the angles and of their difference
        sincos_k(ps->sth, ps->cth, s[ST_TH], k, ng);
        sincos_k(ps->sph, ps->cph, s[ST_PHI], k, ng);
        dv_sub(&ps->dl[k], &s[ST_PHI][k], &s[ST_TH][k], ng);
        sincos_k(ps->sd, ps->cd, ps->dl, k, ng);

        // winch: l'' = omega (u_l - l')
        if (k == 0) {
            dv_sub(&t, &f->u[RU_UL], &s[ST_LD][0], ng);
        } else {
            dv_scale(&t, &s[ST_LD][k], iv_pt(-1.0), ng);
        }
        dv_mul(&ps->ldd[k], &f->par[RP_OMEGA], &t, ng);

        // Q = m_p/(m_q+m_p) T_tot cos(phi - theta) + mu (l phi'^2 - l'')
        cauchy(&ps->pd2[k], s[ST_PHID], s[ST_PHID], k, ng);
        cauchy(&ps->lp[k], s[ST_L], ps->pd2, k, ng);
        dv_sub(&t, &ps->lp[k], &ps->ldd[k], ng);
        dv_mul(&t2, &f->mu, &t, ng);
        dv_mul(&t, &f->at, &ps->cd[k], ng);
        dv_add(&ps->q[k], &t, &t2, ng);

        // x'' = (-T_tot sin theta + Q sin phi) / m_q
        Dv acc, qs;
        cauchy(&qs, ps->q, ps->sph, k, ng);
        dv_mul(&t, &f->ttot, &ps->sth[k], ng);
        dv_sub(&acc, &qs, &t, ng);
        dv_mul(&t, &acc, &f->inv_mq, ng);
        dv_scale(&s[ST_XQD][k + 1], &t, inv_int(k + 1), ng);

        // z'' = (T_tot cos theta - Q cos phi) / m_q - g
        cauchy(&qs, ps->q, ps->cph, k, ng);
        dv_mul(&t, &f->ttot, &ps->cth[k], ng);
        dv_sub(&acc, &t, &qs, ng);
        dv_mul(&t, &acc, &f->inv_mq, ng);
        if (k == 0) {
            dv_sub(&t, &t, &f->par[RP_G], ng);
        }
        dv_scale(&s[ST_ZQD][k + 1], &t, inv_int(k + 1), ng);

        // phi'' = -(T_tot sin(phi - theta) / m_q + 2 l' phi') / l
        Dv lpd;
        cauchy(&lpd, s[ST_LD], s[ST_PHID], k, ng);
        dv_scale(&lpd, &lpd, iv_pt(2.0), ng);
        dv_mul(&t, &f->t_mq, &ps->sd[k], ng);
        dv_add(&ps->w[k], &t, &lpd, ng);
        div_k(ps->v, ps->w, s[ST_L], k, ng);
        dv_scale(&s[ST_PHID][k + 1], &ps->v[k], iv_neg(inv_int(k + 1)), ng);

        // theta'' = tau / I_q, constant over the step
        if (k == 0) {
            s[ST_THD][1] = f->tau_i;
        } else {
            dv_const(&s[ST_THD][k + 1], iv_pt(0.0), ng);
        }
        dv_scale(&s[ST_LD][k + 1], &ps->ldd[k], inv_int(k + 1), ng);

        // positions and angles follow their rates
        Iv ik = inv_int(k + 1);
        dv_scale(&s[ST_XQ][k + 1], &s[ST_XQD][k], ik, ng);
        dv_scale(&s[ST_ZQ][k + 1], &s[ST_ZQD][k], ik, ng);
        dv_scale(&s[ST_TH][k + 1], &s[ST_THD][k], ik, ng);
        dv_scale(&s[ST_L][k + 1], &s[ST_LD][k], ik, ng);
        dv_scale(&s[ST_PHI][k + 1], &s[ST_PHID][k], ik, ng);
    }
}

Iv plant_tension(const PlantFix *f, const Iv *s) {
    Iv cd = iv_cos(iv_sub(s[ST_PHI], s[ST_TH]));
    Iv ldd = iv_mul(f->par[RP_OMEGA].v, iv_sub(f->u[RU_UL].v, s[ST_LD]));
    Iv lp = iv_mul(s[ST_L], iv_sqr(s[ST_PHID]));
    return iv_add(iv_mul(f->at.v, cd), iv_mul(f->mu.v, iv_sub(lp, ldd)));
}

// --- the flow over one step ------------------------------------------------------------

// the guess of a slope over the step: x outward by a tenth of its radius, a thousandth of its
// magnitude and a hair
static Iv inflate(Iv x) {
    return iv_widen(x, 0.1 * iv_rad(x) + 1e-3 * iv_mag(x) + 1e-12);
}

// x grown to hold y, with room: twice the excess, a tenth of the radius and a hair
static Iv grow(Iv x, Iv y) {
    if (iv_sub_set(y, x)) {
        return x;
    }
    double ex = fmax(x.lo - y.lo, y.hi - x.hi);
    return iv_widen(iv_hull(x, y), 2.0 * ex + 0.1 * iv_rad(x) + 1e-12);
}

static bool dv_inside(const Dv *a, const Dv *b, int ng) {
    if (!iv_sub_set(a->v, b->v)) {
        return false;
    }
    for (int j = 0; j < ng; j++) {
        if (!iv_sub_set(a->g[j], b->g[j])) {
            return false;
        }
    }
    return true;
}

static void dv_inflate(Dv *a, int ng) {
    a->v = inflate(a->v);
    for (int j = 0; j < ng; j++) {
        a->g[j] = inflate(a->g[j]);
    }
}

static void dv_grow(Dv *a, const Dv *b, int ng) {
    a->v = grow(a->v, b->v);
    for (int j = 0; j < ng; j++) {
        a->g[j] = grow(a->g[j], b->g[j]);
    }
}

int plant_flow(const PlantFix *f, const Dv *x0, double h, int K, PlantSeries *ps, Dv *res, Dv *B) {
    int ng = f->ng;
    Iv H = iv_mk(0.0, h);
    Dv t, F[ST_COUNT];
    // the a-priori enclosure: slopes F with f(x0 + [0, h] F) inside F, so that the solution
    // stays in B = x0 + [0, h] f(B) over the whole step (Picard)
    for (int i = 0; i < ST_COUNT; i++) {
        ps->s[i][0] = x0[i];
    }
    plant_series(f, ps, 1);
    for (int i = 0; i < ST_COUNT; i++) {
        F[i] = ps->s[i][1];
        dv_inflate(&F[i], ng);
    }
    bool ok = false;
    for (int it = 0; it < 16 && !ok; it++) {
        for (int i = 0; i < ST_COUNT; i++) {
            dv_scale(&t, &F[i], H, ng);
            dv_add(&ps->s[i][0], &x0[i], &t, ng);
        }
        plant_series(f, ps, 1);
        ok = true;
        for (int i = 0; i < ST_COUNT; i++) {
            ok &= dv_inside(&ps->s[i][1], &F[i], ng);
        }
        for (int i = 0; i < ST_COUNT; i++) {
            if (ok) {
                dv_scale(&t, &ps->s[i][1], H, ng);
                dv_add(&B[i], &x0[i], &t, ng);
            } else {
                dv_grow(&F[i], &ps->s[i][1], ng);
            }
        }
    }
    if (!ok) {
        return -1;
    }
    // the remainder: coefficient K over the step's enclosure
    Dv rem[ST_COUNT];
    for (int i = 0; i < ST_COUNT; i++) {
        ps->s[i][0] = B[i];
    }
    plant_series(f, ps, K);
    for (int i = 0; i < ST_COUNT; i++) {
        rem[i] = ps->s[i][K];
    }
    for (int i = 0; i < ST_COUNT; i++) {
        ps->s[i][0] = x0[i];
    }
    plant_series(f, ps, K - 1);
    Iv hp = iv_pt(h);
    for (int i = 0; i < ST_COUNT; i++) {
        // Horner: (((rem h + s_{K-1}) h + s_{K-2}) h ... ) h + s_0
        Dv acc = rem[i];
        for (int k = K - 1; k >= 0; k--) {
            dv_scale(&acc, &acc, hp, ng);
            dv_add(&acc, &acc, &ps->s[i][k], ng);
        }
        res[i] = acc;
    }
    return 0;
}
