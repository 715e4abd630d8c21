// TEMPORARY stand-in (the ival helper's version replaces it)
#include "ival.h"
#define ULP8(x) (8.0 * 0x1p-52 * fabs(x) + 0x1p-1074)
static Iv wid(double lo, double hi) { return (Iv){lo - ULP8(lo), hi + ULP8(hi)}; }
Iv iv_sin(Iv a) { return iv_cos(iv_sub(a, iv_pt(1.5707963267948966))); }
Iv iv_cos(Iv a) {
    if (!(a.hi - a.lo < 6.0)) {
        return (Iv){-1, 1};
    }
    const double pi = 3.141592653589793;
    double c1 = cos(a.lo), c2 = cos(a.hi);
    Iv r = wid(fmin(c1, c2), fmax(c1, c2));
    // maxima at 2k pi, minima at (2k+1) pi, included when possibly inside (with slop)
    double k0 = ceil((a.lo - 1e-9) / pi), k1 = floor((a.hi + 1e-9) / pi);
    for (double k = k0; k <= k1; k++) {
        if (fmod(fabs(k), 2.0) == 0.0) {
            r.hi = 1.0;
        } else {
            r.lo = -1.0;
        }
    }
    r.lo = fmax(r.lo, -1.0), r.hi = fmin(r.hi, 1.0);
    return r;
}
void iv_sincos(Iv a, Iv *s, Iv *c) { *s = iv_sin(a), *c = iv_cos(a); }
Iv iv_tanh(Iv a) {
    Iv r = wid(tanh(a.lo), tanh(a.hi));
    r.lo = fmax(r.lo, -1.0), r.hi = fmin(r.hi, 1.0);
    return r;
}
Iv iv_exp(Iv a) {
    Iv r = wid(exp(a.lo), exp(a.hi));
    r.lo = fmax(r.lo, 0.0);
    return r;
}
Iv iv_sqrt(Iv a) { return wid(sqrt(fmax(a.lo, 0.0)), sqrt(fmax(a.hi, 0.0))); }
Iv iv_recip(Iv a) { return iv_div(iv_pt(1.0), a); }
