// The elementary functions of the interval arithmetic (ival.h). With MPFI (QT_HAVE_MPFI) each
// is MPFI's at 53 bits, whose ends are doubles rounded outward, read back exactly. Without it,
// libm at the ends (and +-1 at an extremum the interval may hold), each value moved outward by
// 8 ulp: glibc's sin, cos, tanh and exp are within 1 ulp (its manual's error table), the same
// margin the network bounds take for libm (src/verify/bounds.h). sqrt and 1/x are IEEE
// operations, correctly rounded, in both builds.
#include <float.h>
#include <math.h>
#include <stddef.h>

#include "ival.h"

#if defined(QT_HAVE_MPFI)
#include <mpfi.h>
#include <mpfr.h>
#endif

// the interval holding every sine and cosine
static const Iv unit = {-1.0, 1.0};

static Iv clamp(Iv r, double lo, double hi) {
    return (Iv){r.lo < lo ? lo : r.lo, r.hi > hi ? hi : r.hi};
}

// an interval whose sine and cosine take every value of [-1, 1] for all we know: an infinite
// end, or a width of 2 pi or more (the search below takes widths up to 6.3 > 2 pi)
static bool trig_whole(Iv x) {
    return !(x.lo > -INFINITY && x.hi < INFINITY && x.hi - x.lo < 6.3);
}

// the backend in use: libm (the default, fast) or MPFI, chosen before any thread starts
static bool use_mpfi;

#if defined(QT_HAVE_MPFI)

typedef int (*MpfiFn)(mpfi_ptr, mpfi_srcptr);

// f over x in MPFI at 53 bits; the ends are doubles already, so reading them back is exact
static Iv by_mpfi(MpfiFn f, Iv x) {
    mpfi_t a, y;
    mpfi_init2(a, 53);
    mpfi_init2(y, 53);
    mpfi_interv_d(a, x.lo, x.hi);
    f(y, a);
    Iv r = {mpfr_get_d(&y->left, MPFR_RNDD), mpfr_get_d(&y->right, MPFR_RNDU)};
    mpfi_clear(y);
    mpfi_clear(a);
    return r;
}

static Iv sin_mpfi(Iv x) {
    return trig_whole(x) ? unit : clamp(by_mpfi(mpfi_sin, x), -1.0, 1.0);
}

static Iv cos_mpfi(Iv x) {
    return trig_whole(x) ? unit : clamp(by_mpfi(mpfi_cos, x), -1.0, 1.0);
}

static Iv tanh_mpfi(Iv x) {
    return clamp(by_mpfi(mpfi_tanh, x), -1.0, 1.0);
}

static Iv exp_mpfi(Iv x) {
    return clamp(by_mpfi(mpfi_exp, x), 0.0, INFINITY);
}

#endif

// r moved down (up) by 8 ulp and 8 of the least subnormal: a libm result within 1 ulp of its
// exact value stays on the right side of it with room to spare
static double down8(double r) {
    return r > DBL_MAX ? DBL_MAX : r - (fabs(r) * 0x1p-49 + 0x1p-1071);
}
static double up8(double r) {
    return r < -DBL_MAX ? -DBL_MAX : r + (fabs(r) * 0x1p-49 + 0x1p-1071);
}

// sin (cos_ 0) or cos (cos_ 1) over a finite x narrower than 2 pi. Between its extrema the
// function is monotone, so its range is the hull of its values at the ends and of every
// extremum inside. The extrema sit where t = x 2 / pi is an integer: sin's maximum at
// t = 1 mod 4 and minimum at 3, cos's at 0 and 2. t is computed with a relative error below
// 2^-52 (2 / pi rounded, the product rounded), so an integer within |t| 2^-50 of the computed
// range counts as inside (an extremum is taken when in doubt, never missed). A point x needs no
// search; where |t| is so large that an ulp of t nears 1 the whole of [-1, 1] is given.
static Iv trig_libm(Iv x, int cos_) {
    double fl = cos_ ? cos(x.lo) : sin(x.lo), fh = cos_ ? cos(x.hi) : sin(x.hi);
    Iv r = {down8(fl < fh ? fl : fh), up8(fl > fh ? fl : fh)};
    if (x.lo < x.hi) {
        const double two_over_pi = 0.63661977236758134308;
        double tl = x.lo * two_over_pi, th = x.hi * two_over_pi;
        double el = fabs(tl) * 0x1p-50 + 0x1p-1074, eh = fabs(th) * 0x1p-50 + 0x1p-1074;
        if (el > 0.25 || eh > 0.25) {
            return unit;
        }
        int max_at = cos_ ? 0 : 1, min_at = cos_ ? 2 : 3;
        for (double m = ceil(tl - el), last = floor(th + eh); m <= last; m++) {
            int q = (int)((long long)m & 3);
            if (q == max_at) {
                r.hi = 1.0;
            } else if (q == min_at) {
                r.lo = -1.0;
            }
        }
    }
    return clamp(r, -1.0, 1.0);
}

// tanh and exp increase: their values at the ends
static Iv tanh_libm(Iv x) {
    return clamp((Iv){down8(tanh(x.lo)), up8(tanh(x.hi))}, -1.0, 1.0);
}

static Iv exp_libm(Iv x) {
    return clamp((Iv){down8(exp(x.lo)), up8(exp(x.hi))}, 0.0, INFINITY);
}

int iv_use_mpfi(bool on) {
#if defined(QT_HAVE_MPFI)
    use_mpfi = on;
    return 0;
#else
    return on ? -1 : 0;
#endif
}

const char *iv_backend(void) {
    return use_mpfi ? "mpfi" : "libm";
}

#if defined(QT_HAVE_MPFI)
#define PICK(name, x) (use_mpfi ? name##_mpfi(x) : name##_libm(x))
#else
#define PICK(name, x) name##_libm(x)
#endif

Iv iv_sin(Iv x) {
#if defined(QT_HAVE_MPFI)
    if (use_mpfi) {
        return sin_mpfi(x);
    }
#endif
    return trig_whole(x) ? unit : trig_libm(x, 0);
}

Iv iv_cos(Iv x) {
#if defined(QT_HAVE_MPFI)
    if (use_mpfi) {
        return cos_mpfi(x);
    }
#endif
    return trig_whole(x) ? unit : trig_libm(x, 1);
}

Iv iv_tanh(Iv x) {
    return PICK(tanh, x);
}

Iv iv_exp(Iv x) {
    return PICK(exp, x);
}

void iv_sincos(Iv x, Iv *s, Iv *c) {
    *s = iv_sin(x);
    *c = iv_cos(x);
}

// sqrt is correctly rounded (IEEE 754), so one ulp outward holds
Iv iv_sqrt(Iv x) {
    if (x.hi < 0.0) {
        return (Iv){NAN, NAN};
    }
    double lo = x.lo > 0.0 ? x.lo : 0.0;
    Iv r = {iv_down(sqrt(lo)), iv_up(sqrt(x.hi))};
    return clamp(r, 0.0, INFINITY);
}

Iv iv_recip(Iv x) {
    return iv_div(iv_pt(1.0), x);
}
