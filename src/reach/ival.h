// Interval arithmetic over the reals, sound under floating point without fesetround: every
// result is computed in round-to-nearest and its ends moved outward by more than the rounding
// error. The reachability of `quadtether verify` (issue 14) propagates boxes of states through
// the closed loop with it.
//
// Outward rounding. A round-to-nearest result r of an exact value v has |r - v| <= ulp(r) / 2.
// iv_down(r) = r - (|r| 2^-52 + 2^-1074) subtracts d >= ulp(r): for a normal r with
// 2^e <= |r| < 2^(e+1), ulp(r) = 2^(e-52) <= |r| 2^-52 (the product is exact, or for
// |r| < 2^-970 a subnormal rounded from above a multiple of 2^-1074, so still >= ulp(r)); for
// a subnormal or zero r, ulp(r) = 2^-1074. The exact r - d lies at or below the float r - ulp(r)
// (r > 0 not a power of two: pred(r); a power of two: two floats below; r < 0: -succ(|r|)), and
// round-to-nearest is monotone, so the computed value is <= that float < r - ulp(r) / 2 <= v.
// iv_up is the mirror. Infinite ends stay as they are, except that a lower end of +inf (an
// overflow of finite reals) becomes DBL_MAX and an upper end of -inf becomes -DBL_MAX. Because
// iv_down(r) <= r for every r and round-to-nearest is monotone, iv_down of the least of several
// rounded candidates is below the least exact one too (min and max before moving outward).
//
// The ends are doubles, [-inf, x] and [x, inf] are unbounded intervals of reals, and 0 * inf
// inside a product is 0 (0 times any real). An empty interval (lo > hi, or NaN) only comes
// from iv_meet or iv_sqrt of a negative interval; the caller checks iv_empty. Needs a compiler
// that keeps IEEE semantics (no -ffast-math; contraction into fma keeps the bounds).
#pragma once

#include <float.h>
#include <math.h>
#include <stdbool.h>

// a closed interval of reals [lo, hi]
typedef struct {
    double lo, hi;
} Iv;

// r moved down (up) by more than the rounding error of a round-to-nearest result
static inline double iv_down(double r) {
    return r > DBL_MAX ? DBL_MAX : r - (fabs(r) * 0x1p-52 + 0x1p-1074);
}
static inline double iv_up(double r) {
    return r < -DBL_MAX ? -DBL_MAX : r + (fabs(r) * 0x1p-52 + 0x1p-1074);
}

// the lesser and the greater of two non-NaN doubles (one instruction each, unlike fmin)
static inline double iv_min_(double x, double y) {
    return x < y ? x : y;
}
static inline double iv_max_(double x, double y) {
    return x > y ? x : y;
}

// x * y with 0 * inf taken as 0 (the only NaN a product of non-NaN ends gives)
static inline double iv_mul0_(double x, double y) {
    double p = x * y;
    return p != p ? 0.0 : p;
}

// [x, x]
static inline Iv iv_pt(double x) {
    return (Iv){x, x};
}
// [lo, hi] as given
static inline Iv iv_mk(double lo, double hi) {
    return (Iv){lo, hi};
}
static inline Iv iv_add(Iv a, Iv b) {
    return (Iv){iv_down(a.lo + b.lo), iv_up(a.hi + b.hi)};
}
static inline Iv iv_sub(Iv a, Iv b) {
    return (Iv){iv_down(a.lo - b.hi), iv_up(a.hi - b.lo)};
}
static inline Iv iv_neg(Iv a) {
    return (Iv){-a.hi, -a.lo};
}
// the four corner products, the least down and the greatest up
static inline Iv iv_mul(Iv a, Iv b) {
    double p0 = iv_mul0_(a.lo, b.lo), p1 = iv_mul0_(a.lo, b.hi);
    double p2 = iv_mul0_(a.hi, b.lo), p3 = iv_mul0_(a.hi, b.hi);
    double lo = iv_min_(iv_min_(p0, p1), iv_min_(p2, p3));
    double hi = iv_max_(iv_max_(p0, p1), iv_max_(p2, p3));
    return (Iv){iv_down(lo), iv_up(hi)};
}
// a / b; [-inf, inf] when b contains 0. inf / inf at a corner (NaN) is taken as 0: the corner's
// limits run from 0 to the infinity another corner already gives
static inline Iv iv_div(Iv a, Iv b) {
    if (!(b.lo > 0.0 || b.hi < 0.0)) {
        return (Iv){-INFINITY, INFINITY};
    }
    double q[4] = {a.lo / b.lo, a.lo / b.hi, a.hi / b.lo, a.hi / b.hi};
    for (int i = 0; i < 4; i++) {
        q[i] = q[i] != q[i] ? 0.0 : q[i];
    }
    double lo = iv_min_(iv_min_(q[0], q[1]), iv_min_(q[2], q[3]));
    double hi = iv_max_(iv_max_(q[0], q[1]), iv_max_(q[2], q[3]));
    return (Iv){iv_down(lo), iv_up(hi)};
}
// { x^2 : x in a }, tight (0 when a crosses 0) and never below 0
static inline Iv iv_sqr(Iv a) {
    double l = a.lo * a.lo, h = a.hi * a.hi;
    if (a.lo >= 0.0) {
        return (Iv){iv_max_(iv_down(l), 0.0), iv_up(h)};
    }
    if (a.hi <= 0.0) {
        return (Iv){iv_max_(iv_down(h), 0.0), iv_up(l)};
    }
    return (Iv){0.0, iv_up(iv_max_(l, h))};
}
// a + d, d exact
static inline Iv iv_add_d(Iv a, double d) {
    return (Iv){iv_down(a.lo + d), iv_up(a.hi + d)};
}
// a * d, d exact
static inline Iv iv_mul_d(Iv a, double d) {
    double l = iv_mul0_(a.lo, d), h = iv_mul0_(a.hi, d);
    return d >= 0.0 ? (Iv){iv_down(l), iv_up(h)} : (Iv){iv_down(h), iv_up(l)};
}
// a * b + c (a product, then a sum)
static inline Iv iv_fma(Iv a, Iv b, Iv c) {
    return iv_add(iv_mul(a, b), c);
}
// the least interval holding a and b
static inline Iv iv_hull(Iv a, Iv b) {
    return (Iv){iv_min_(a.lo, b.lo), iv_max_(a.hi, b.hi)};
}
// a and b's intersection, empty (lo > hi) when they do not meet
static inline Iv iv_meet(Iv a, Iv b) {
    return (Iv){iv_max_(a.lo, b.lo), iv_min_(a.hi, b.hi)};
}
// no real in it: lo > hi, or an end NaN
static inline bool iv_empty(Iv a) {
    return !(a.lo <= a.hi);
}
// a double in a: the midpoint rounded and kept inside; 0 for [-inf, inf], the finite end when
// the other is infinite
static inline double iv_mid(Iv a) {
    if (a.lo == -INFINITY) {
        return a.hi == INFINITY ? 0.0 : a.hi;
    }
    if (a.hi == INFINITY) {
        return a.lo;
    }
    double m = 0.5 * a.lo + 0.5 * a.hi;
    return iv_min_(iv_max_(m, a.lo), a.hi);
}
// an upper bound of the half-width: [iv_mid(a) - r, iv_mid(a) + r] holds a (exactly)
static inline double iv_rad(Iv a) {
    double m = iv_mid(a);
    return iv_up(iv_max_(m - a.lo, a.hi - m));
}
// an upper bound of hi - lo
static inline double iv_width(Iv a) {
    return iv_up(a.hi - a.lo);
}
// max |x| over a (exact)
static inline double iv_mag(Iv a) {
    return iv_max_(fabs(a.lo), fabs(a.hi));
}
// x in a
static inline bool iv_has(Iv a, double x) {
    return a.lo <= x && x <= a.hi;
}
// a inside b
static inline bool iv_sub_set(Iv a, Iv b) {
    return b.lo <= a.lo && a.hi <= b.hi;
}
// a moved outward by r >= 0 on each side
static inline Iv iv_widen(Iv a, double r) {
    return (Iv){iv_down(a.lo - r), iv_up(a.hi + r)};
}

// the elementary functions (ival.c): with MPFI (QT_HAVE_MPFI) at 53 bits, provably outward;
// otherwise libm at the ends or the extremum, moved outward by 8 ulp (glibc's are within 1)
Iv iv_sin(Iv x); // in [-1, 1]; [-1, 1] when the width reaches 2 pi or an end is infinite
Iv iv_cos(Iv x); // likewise
void iv_sincos(Iv x, Iv *s, Iv *c);
Iv iv_tanh(Iv x);  // in [-1, 1]
Iv iv_exp(Iv x);   // never below 0
Iv iv_sqrt(Iv x);  // the negative part clipped; empty (NaN ends) when x is all negative
Iv iv_recip(Iv x); // 1 / x; [-inf, inf] when x contains 0
// the elementary functions' backend: "libm" (the default: libm at the ends widened by 8 ulp)
// or "mpfi" (MPFI at 53 bits, proven outward, about 100 times slower)
const char *iv_backend(void);
// choose MPFI (on) or libm before any thread uses the functions; -1 when MPFI is not built
int iv_use_mpfi(bool on);
