// TEMPORARY stand-in (the ival helper's version replaces it): intervals with outward rounding.
#pragma once
#include <math.h>
#include <stdbool.h>
typedef struct {
    double lo, hi;
} Iv;
static inline double iv_dn(double r) {
    return isfinite(r) ? r - (fabs(r) * 0x1p-52 + 0x1p-1074) : r;
}
static inline double iv_up(double r) {
    return isfinite(r) ? r + (fabs(r) * 0x1p-52 + 0x1p-1074) : r;
}
static inline Iv iv_pt(double x) { return (Iv){x, x}; }
static inline Iv iv_mk(double lo, double hi) { return (Iv){lo, hi}; }
static inline Iv iv_add(Iv a, Iv b) { return (Iv){iv_dn(a.lo + b.lo), iv_up(a.hi + b.hi)}; }
static inline Iv iv_sub(Iv a, Iv b) { return (Iv){iv_dn(a.lo - b.hi), iv_up(a.hi - b.lo)}; }
static inline Iv iv_neg(Iv a) { return (Iv){-a.hi, -a.lo}; }
static inline double iv_m0(double a, double b) { return (a == 0.0 || b == 0.0) ? 0.0 : a * b; }
static inline Iv iv_mul(Iv a, Iv b) {
    double p1 = iv_m0(a.lo, b.lo), p2 = iv_m0(a.lo, b.hi), p3 = iv_m0(a.hi, b.lo),
           p4 = iv_m0(a.hi, b.hi);
    return (Iv){iv_dn(fmin(fmin(p1, p2), fmin(p3, p4))), iv_up(fmax(fmax(p1, p2), fmax(p3, p4)))};
}
static inline Iv iv_mul_d(Iv a, double k) { return iv_mul(a, iv_pt(k)); }
static inline Iv iv_add_d(Iv a, double k) { return iv_add(a, iv_pt(k)); }
static inline Iv iv_div(Iv a, Iv b) {
    if (b.lo <= 0.0 && b.hi >= 0.0) {
        return (Iv){-INFINITY, INFINITY};
    }
    double p1 = a.lo / b.lo, p2 = a.lo / b.hi, p3 = a.hi / b.lo, p4 = a.hi / b.hi;
    return (Iv){iv_dn(fmin(fmin(p1, p2), fmin(p3, p4))), iv_up(fmax(fmax(p1, p2), fmax(p3, p4)))};
}
static inline Iv iv_sqr(Iv a) {
    double l = fabs(a.lo), h = fabs(a.hi);
    double mn = (a.lo <= 0.0 && a.hi >= 0.0) ? 0.0 : fmin(l, h) * fmin(l, h);
    double mx = fmax(l, h) * fmax(l, h);
    return (Iv){fmax(0.0, iv_dn(mn)), iv_up(mx)};
}
static inline Iv iv_hull(Iv a, Iv b) { return (Iv){fmin(a.lo, b.lo), fmax(a.hi, b.hi)}; }
static inline Iv iv_meet(Iv a, Iv b) { return (Iv){fmax(a.lo, b.lo), fmin(a.hi, b.hi)}; }
static inline bool iv_empty(Iv a) { return !(a.lo <= a.hi); }
static inline double iv_mid(Iv a) {
    double m = 0.5 * a.lo + 0.5 * a.hi;
    return isfinite(m) ? m : 0.0;
}
static inline double iv_rad(Iv a) {
    double m = iv_mid(a);
    return iv_up(fmax(m - a.lo, a.hi - m));
}
static inline double iv_width(Iv a) { return iv_up(a.hi - a.lo); }
static inline double iv_mag(Iv a) { return fmax(fabs(a.lo), fabs(a.hi)); }
static inline bool iv_has(Iv a, double x) { return a.lo <= x && x <= a.hi; }
static inline bool iv_sub_set(Iv a, Iv b) { return b.lo <= a.lo && a.hi <= b.hi; }
static inline Iv iv_widen(Iv a, double r) { return (Iv){iv_dn(a.lo - r), iv_up(a.hi + r)}; }
static inline Iv iv_fma(Iv a, Iv b, Iv c) { return iv_add(iv_mul(a, b), c); }
Iv iv_sin(Iv a);
Iv iv_cos(Iv a);
void iv_sincos(Iv a, Iv *s, Iv *c);
Iv iv_tanh(Iv a);
Iv iv_exp(Iv a);
Iv iv_sqrt(Iv a);
Iv iv_recip(Iv a);
