// Intervals with interval gradients: forward-mode differentiation over boxes. A Dv holds an
// enclosure of a quantity over a box of the reach state z and an enclosure of its gradient
// with respect to the first ng entries of z over the same box. With ng = 0 it is a plain
// interval. Every operation rounds outward (ival.h); the non-smooth ones (min, max, abs, a
// clamp) take the hull of the one-sided gradients where the box straddles the kink, which
// holds by Clarke's mean-value theorem for the Lipschitz functions they are.
#pragma once

#include <string.h>

#include "ival.h"

// the most entries of z a gradient runs over
#define RD_MAX 24

typedef struct {
    Iv v;
    Iv g[RD_MAX];
} Dv;

// a constant (zero gradient)
static inline void dv_const(Dv *r, Iv v, int ng) {
    r->v = v;
    for (int j = 0; j < ng; j++) {
        r->g[j] = iv_pt(0.0);
    }
}

// entry j of z over the box X_j: gradient e_j
static inline void dv_var(Dv *r, Iv v, int j, int ng) {
    dv_const(r, v, ng);
    if (j >= 0 && j < ng) {
        r->g[j] = iv_pt(1.0);
    }
}

static inline void dv_add(Dv *r, const Dv *a, const Dv *b, int ng) {
    r->v = iv_add(a->v, b->v);
    for (int j = 0; j < ng; j++) {
        r->g[j] = iv_add(a->g[j], b->g[j]);
    }
}

static inline void dv_sub(Dv *r, const Dv *a, const Dv *b, int ng) {
    r->v = iv_sub(a->v, b->v);
    for (int j = 0; j < ng; j++) {
        r->g[j] = iv_sub(a->g[j], b->g[j]);
    }
}

// r = a + k (k an interval constant)
static inline void dv_addc(Dv *r, const Dv *a, Iv k, int ng) {
    r->v = iv_add(a->v, k);
    for (int j = 0; j < ng; j++) {
        r->g[j] = a->g[j];
    }
}

// r = k a (k an interval constant)
static inline void dv_scale(Dv *r, const Dv *a, Iv k, int ng) {
    r->v = iv_mul(a->v, k);
    for (int j = 0; j < ng; j++) {
        r->g[j] = iv_mul(a->g[j], k);
    }
}

// r = a b (r may alias neither)
static inline void dv_mul(Dv *r, const Dv *a, const Dv *b, int ng) {
    r->v = iv_mul(a->v, b->v);
    for (int j = 0; j < ng; j++) {
        r->g[j] = iv_add(iv_mul(a->v, b->g[j]), iv_mul(b->v, a->g[j]));
    }
}

// r += a b
static inline void dv_fma(Dv *r, const Dv *a, const Dv *b, int ng) {
    r->v = iv_add(r->v, iv_mul(a->v, b->v));
    for (int j = 0; j < ng; j++) {
        r->g[j] = iv_add(r->g[j], iv_add(iv_mul(a->v, b->g[j]), iv_mul(b->v, a->g[j])));
    }
}

// r = a / b (b's value away from 0, else the result is the whole line)
static inline void dv_div(Dv *r, const Dv *a, const Dv *b, int ng) {
    Iv q = iv_div(a->v, b->v);
    for (int j = 0; j < ng; j++) {
        // (a' b - a b') / b^2 = (a' - q b') / b
        r->g[j] = iv_div(iv_sub(a->g[j], iv_mul(q, b->g[j])), b->v);
    }
    r->v = q;
}

// r = f(a) with f's value fa over a's value and its derivative's range dfa
static inline void dv_chain(Dv *r, const Dv *a, Iv fa, Iv dfa, int ng) {
    for (int j = 0; j < ng; j++) {
        r->g[j] = iv_mul(dfa, a->g[j]);
    }
    r->v = fa;
}

// r = the hull of a and b, values and gradients (the generalised gradient of a switch
// between two functions that meet where it switches)
static inline void dv_hull(Dv *r, const Dv *a, const Dv *b, int ng) {
    r->v = iv_hull(a->v, b->v);
    for (int j = 0; j < ng; j++) {
        r->g[j] = iv_hull(a->g[j], b->g[j]);
    }
}

// r = max(a, b)
static inline void dv_max(Dv *r, const Dv *a, const Dv *b, int ng) {
    if (a->v.lo >= b->v.hi) {
        *r = *a;
    } else if (b->v.lo >= a->v.hi) {
        *r = *b;
    } else {
        Iv v = {a->v.lo > b->v.lo ? a->v.lo : b->v.lo, a->v.hi > b->v.hi ? a->v.hi : b->v.hi};
        dv_hull(r, a, b, ng);
        r->v = v;
    }
}

// r = min(a, b)
static inline void dv_min(Dv *r, const Dv *a, const Dv *b, int ng) {
    if (a->v.hi <= b->v.lo) {
        *r = *a;
    } else if (b->v.hi <= a->v.lo) {
        *r = *b;
    } else {
        Iv v = {a->v.lo < b->v.lo ? a->v.lo : b->v.lo, a->v.hi < b->v.hi ? a->v.hi : b->v.hi};
        dv_hull(r, a, b, ng);
        r->v = v;
    }
}

// r = |a|
static inline void dv_abs(Dv *r, const Dv *a, int ng) {
    if (a->v.lo >= 0.0) {
        *r = *a;
        return;
    }
    if (a->v.hi <= 0.0) {
        r->v = iv_neg(a->v);
        for (int j = 0; j < ng; j++) {
            r->g[j] = iv_neg(a->g[j]);
        }
        return;
    }
    double m = -a->v.lo > a->v.hi ? -a->v.lo : a->v.hi;
    dv_chain(r, a, iv_mk(0.0, m), iv_mk(-1.0, 1.0), ng);
}

// r = clamp(a, lo, hi) with constant bounds; *active: the clamp may act somewhere in the box
static inline void dv_clamp(Dv *r, const Dv *a, double lo, double hi, bool *active, int ng) {
    Dv c;
    if (a->v.lo >= lo && a->v.hi <= hi) {
        *r = *a;
        *active = false;
        return;
    }
    *active = true;
    dv_const(&c, iv_pt(lo), ng);
    Dv t;
    dv_max(&t, a, &c, ng);
    dv_const(&c, iv_pt(hi), ng);
    dv_min(r, &t, &c, ng);
}
