// The reachability's interval arithmetic (src/reach/ival.h, ival.c) against references it does
// not share code with. For every operation, 200k random intervals (scales 1e-300 .. 1e300 with
// both signs, zero-crossing, degenerate, subnormal, infinite ends; for sin and cos also the
// extrema k pi / 2 within an ulp or two, near 1e6, and widths about 2 pi):
//   (a) sampled reals x in a (y in b): the exact value, bracketed by MPFR at 200 bits rounded
//       down and up, lies in the result;
//   (b) the result holds MPFI's 200-bit enclosure of the same operation on the same intervals;
//   (c) each end is within a few ulp outside MPFI's 53-bit result (4 for the arithmetic, 26 for
//       libm's elementary functions, widened by 8 ulp; 0 for MPFI's own), so a loose result
//       fails; the worst distances seen are printed.
// Without MPFI (-Dmpfi=disabled) the sampled values are computed in long double (and its libm),
// each with a bound of its error, and a result they are surely outside of fails; no tightness.
// `test_ival bench` prints the cost of iv_mul and iv_sin (no assertion).
#include <float.h>
#include <inttypes.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "harness.h"
#include "reach/ival.h"

#if defined(QT_TEST_MPFI)
#include <mpfi.h>
#include <mpfr.h>
#endif

// the elementary functions' references cost 5 - 10 us a case at 200 bits: 50k in the suite,
// the full 200k with QT_IVAL_CASES=200000 in the environment; a quarter of each in a
// sanitizer build (QT_IVAL_SANITIZED), which is there for memory and undefined behaviour
#if defined(QT_IVAL_SANITIZED)
#define N_CASES 50000
static int n_elementary = 12500;
#else
#define N_CASES 200000
static int n_elementary = 50000;
#endif

static uint64_t rng = 0x9e3779b97f4a7c15u;

static uint64_t next(void) {
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return rng;
}
static double unif(void) {
    return (double)(next() >> 11) * 0x1.0p-53;
}

// a double of any scale: sign, mantissa in [1, 2), exponent -997 .. 997 (1e-300 .. 1e300);
// now and then a subnormal or zero
static double any_scale(void) {
    uint64_t k = next() % 100;
    double s = next() & 1 ? -1.0 : 1.0;
    if (k < 4) {
        return s * (double)(next() >> 12) * 0x1p-1074;
    }
    if (k < 6) {
        return 0.0;
    }
    return s * ldexp(1.0 + unif(), (int)(next() % 1995) - 997);
}
// a double of moderate scale for the elementary functions: |x| up to about 2^(emax)
static double emax_val;
static double moderate(void) {
    uint64_t k = next() % 100;
    if (k < 3) {
        return 0.0;
    }
    if (k < 6) {
        return any_scale();
    }
    double s = next() & 1 ? -1.0 : 1.0;
    return s * ldexp(1.0 + unif(), (int)(next() % 80) - 70) * emax_val;
}

static Iv sorted(double x, double y) {
    return x <= y ? iv_mk(x, y) : iv_mk(y, x);
}
// a random interval of one of the shapes, its ends drawn by gen
static Iv any_iv(double (*gen)(void)) {
    double x = gen(), y = gen();
    switch (next() % 10) {
    case 0:
        return iv_pt(x);
    case 1:
        return sorted(x, y);
    case 2:
        return iv_mk(-fabs(x), fabs(y));
    case 3: { // a few ulp wide
        double h = x;
        for (int k = (int)(next() % 4) + 1; k > 0; k--) {
            h = nextafter(h, INFINITY);
        }
        return iv_mk(x, h);
    }
    case 4:
        return iv_mk(-INFINITY, x);
    case 5:
        return next() % 8 ? iv_mk(x, INFINITY) : iv_mk(-INFINITY, INFINITY);
    case 6: // subnormal ends
        return sorted((double)(int64_t)(next() >> 12) * 0x1p-1074 * (next() & 1 ? -1 : 1),
                      (double)(int64_t)(next() >> 12) * 0x1p-1074 * (next() & 1 ? -1 : 1));
    case 7:
        return next() & 1 ? iv_mk(0.0, fabs(x)) : iv_mk(-fabs(x), 0.0);
    case 8: // relatively narrow
        return sorted(x, x * (1.0 + (unif() - 0.5) * 1e-6));
    default:
        return sorted(x, x + y * 1e-3);
    }
}

// a real of a: an end, or between them (finite always; the ends of an unbounded side taken at
// +-DBL_MAX or beyond the finite end)
static double sample(Iv a) {
    double lo = a.lo == -INFINITY ? (a.hi < 0 ? a.hi * 4 - 1 : -DBL_MAX) : a.lo;
    double hi = a.hi == INFINITY ? (a.lo > 0 ? a.lo * 4 + 1 : DBL_MAX) : a.hi;
    lo = isinf(lo) ? -DBL_MAX : lo;
    hi = isinf(hi) ? DBL_MAX : hi;
    switch (next() % 4) {
    case 0:
        return lo;
    case 1:
        return hi;
    default: {
        double u = unif(), x = lo * (1.0 - u) + hi * u;
        return x < lo ? lo : x > hi ? hi : x;
    }
    }
}

// the distance in doubles from x to y (0 when equal; -0 and +0 equal)
static int64_t ord(double x) {
    int64_t i;
    memcpy(&i, &x, sizeof i);
    return i >= 0 ? i : INT64_MIN - i;
}
static double ulps(double x, double y) {
    int64_t a = ord(x), b = ord(y);
    return a > b ? (double)((uint64_t)a - (uint64_t)b) : (double)((uint64_t)b - (uint64_t)a);
}

// the operations under test, each with the interval function, the reference at a point and
// the reference enclosure
typedef enum {
    OP_ADD,
    OP_SUB,
    OP_MUL,
    OP_DIV,
    OP_FMA,
    OP_SQR,
    OP_ADD_D,
    OP_MUL_D,
    OP_WIDEN,
    OP_RECIP,
    OP_SQRT,
    OP_EXP,
    OP_TANH,
    OP_SIN,
    OP_COS,
    OP_COUNT
} Op;
static const char *const op_names[OP_COUNT] = {"add",  "sub",   "mul",   "div",   "fma",
                                               "sqr",  "add_d", "mul_d", "widen", "recip",
                                               "sqrt", "exp",   "tanh",  "sin",   "cos"};
// arguments: intervals, and a double (add_d, mul_d, widen)
static int op_arity(Op op) {
    switch (op) {
    case OP_ADD:
    case OP_SUB:
    case OP_MUL:
    case OP_DIV:
        return 2;
    case OP_FMA:
        return 3;
    default:
        return 1;
    }
}
static bool op_has_d(Op op) {
    return op == OP_ADD_D || op == OP_MUL_D || op == OP_WIDEN;
}
static bool op_elementary(Op op) {
    return op >= OP_EXP;
}

static Iv run_op(Op op, const Iv *a, double d) {
    switch (op) {
    case OP_ADD:
        return iv_add(a[0], a[1]);
    case OP_SUB:
        return iv_sub(a[0], a[1]);
    case OP_MUL:
        return iv_mul(a[0], a[1]);
    case OP_DIV:
        return iv_div(a[0], a[1]);
    case OP_FMA:
        return iv_fma(a[0], a[1], a[2]);
    case OP_SQR:
        return iv_sqr(a[0]);
    case OP_ADD_D:
        return iv_add_d(a[0], d);
    case OP_MUL_D:
        return iv_mul_d(a[0], d);
    case OP_WIDEN:
        return iv_widen(a[0], d);
    case OP_RECIP:
        return iv_recip(a[0]);
    case OP_SQRT:
        return iv_sqrt(a[0]);
    case OP_EXP:
        return iv_exp(a[0]);
    case OP_TANH:
        return iv_tanh(a[0]);
    case OP_SIN:
        return iv_sin(a[0]);
    case OP_COS:
        return iv_cos(a[0]);
    default:
        return iv_mk(NAN, NAN);
    }
}

// sin and cos intervals: any scale, an extremum k pi / 2 within a few ulp (k small, near 1e6,
// near 1e15), and widths about 2 pi
static double near_extremum(void);
static Iv trig_iv(void) {
    switch (next() % 8) {
    case 0:
        return any_iv(any_scale);
    case 1:
    case 4:
    case 5:
    case 6:
        return any_iv(moderate);
    case 2:
    case 7: {
        double c = near_extremum(), lo = c, hi = c;
        for (int k = (int)(next() % 3); k > 0; k--) {
            lo = nextafter(lo, -INFINITY);
        }
        for (int k = (int)(next() % 3); k > 0; k--) {
            hi = nextafter(hi, INFINITY);
        }
        return iv_mk(lo, hi);
    }
    default: {
        double x = (unif() - 0.5) * 40.0;
        return iv_mk(x, x + 6.2 + unif() * 0.2);
    }
    }
}

// the interval for operation op's argument i, and its double
static double arg_d(Op op) {
    double d = any_scale();
    return op == OP_WIDEN ? fabs(d) : d;
}
static Iv arg_iv(Op op) {
    switch (op) {
    case OP_EXP:
        emax_val = 709.0;
        return any_iv(moderate);
    case OP_TANH:
        emax_val = 20.0;
        return any_iv(moderate);
    case OP_SIN:
    case OP_COS:
        emax_val = 10.0;
        return trig_iv();
    default:
        return any_iv(any_scale);
    }
}

// the arguments of one case of op: its intervals (the count returned) and its double
static int draw_case(Op op, Iv *a, double *d) {
    int n = op_arity(op);
    for (int j = 0; j < n; j++) {
        a[j] = arg_iv(op);
    }
    if (op == OP_SQRT && a[0].hi < 0) {
        a[0] = iv_neg(a[0]);
    }
    *d = op_has_d(op) ? arg_d(op) : 0.0;
    return n;
}

// a sampled point where op has no real value
static bool undefined_at(Op op, const double *x) {
    return (op == OP_DIV && x[1] == 0.0) || (op == OP_RECIP && x[0] == 0.0) ||
           (op == OP_SQRT && x[0] < 0.0);
}

// one failing case, its arguments and result
static void show_fail(Op op, const char *bad, const Iv *a, int n, double d, Iv r) {
    fprintf(stderr, "  %s: %s: [%a, %a]", op_names[op], bad, a[0].lo, a[0].hi);
    for (int j = 1; j < n; j++) {
        fprintf(stderr, " [%a, %a]", a[j].lo, a[j].hi);
    }
    if (op_has_d(op)) {
        fprintf(stderr, " d %a", d);
    }
    fprintf(stderr, " -> [%a, %a]\n", r.lo, r.hi);
}

#if defined(QT_TEST_MPFI)

static mpfr_t pi200;

static double near_extremum(void) {
    static const double scales[3] = {8.0, 636620.0, 6.0e14};
    double k = floor(unif() * 2.0 * scales[next() % 3]) - scales[0];
    mpfr_t x;
    mpfr_init2(x, 200);
    mpfr_mul_d(x, pi200, k * 0.5, MPFR_RNDN);
    double c = mpfr_get_d(x, MPFR_RNDN);
    mpfr_clear(x);
    return c;
}

// the reference at a point: f(x...) rounded in the direction rnd at out's precision, and its
// ternary (0 exact, > 0 above the exact value, < 0 below); only the last step rounds
static int ref_point(Op op, mpfr_t out, const double *x, double d, mpfr_rnd_t rnd) {
    mpfr_t t;
    int tern;
    mpfr_set_d(out, x[0], MPFR_RNDN); // exact
    switch (op) {
    case OP_ADD:
        tern = mpfr_add_d(out, out, x[1], rnd);
        break;
    case OP_SUB:
        tern = mpfr_sub_d(out, out, x[1], rnd);
        break;
    case OP_MUL:
        tern = mpfr_mul_d(out, out, x[1], rnd);
        break;
    case OP_DIV:
        tern = mpfr_div_d(out, out, x[1], rnd);
        break;
    case OP_FMA: // the product of two doubles is exact at 200 bits
        mpfr_init2(t, 200);
        mpfr_set_d(t, x[0], MPFR_RNDN);
        mpfr_mul_d(t, t, x[1], MPFR_RNDN);
        tern = mpfr_add_d(out, t, x[2], rnd);
        mpfr_clear(t);
        break;
    case OP_SQR:
        tern = mpfr_sqr(out, out, rnd);
        break;
    case OP_ADD_D:
    case OP_WIDEN:
        tern = mpfr_add_d(out, out, d, rnd);
        break;
    case OP_MUL_D:
        tern = mpfr_mul_d(out, out, d, rnd);
        break;
    case OP_RECIP:
        tern = mpfr_d_div(out, 1.0, out, rnd);
        break;
    case OP_SQRT:
        tern = mpfr_sqrt(out, out, rnd);
        break;
    case OP_EXP:
        tern = mpfr_exp(out, out, rnd);
        break;
    case OP_TANH:
        tern = mpfr_tanh(out, out, rnd);
        break;
    case OP_SIN:
        tern = mpfr_sin(out, out, rnd);
        break;
    default:
        tern = mpfr_cos(out, out, rnd);
        break;
    }
    return tern;
}

// MPFI's enclosure of op over a (and d) at out's precision; false when it has none to compare
// (a NaN end, or a divisor holding 0, where the result is [-inf, inf] by contract)
static bool ref_encl(Op op, mpfi_t out, const Iv *a, double d) {
    mpfi_t x[3];
    int n = op_arity(op);
    for (int i = 0; i < n; i++) {
        mpfi_init2(x[i], mpfi_get_prec(out));
        mpfi_interv_d(x[i], a[i].lo, a[i].hi);
    }
    switch (op) {
    case OP_ADD:
        mpfi_add(out, x[0], x[1]);
        break;
    case OP_SUB:
        mpfi_sub(out, x[0], x[1]);
        break;
    case OP_MUL:
        mpfi_mul(out, x[0], x[1]);
        break;
    case OP_DIV:
        mpfi_div(out, x[0], x[1]);
        break;
    case OP_FMA: // the product at the precision, then the sum: MPFI's own fma
        mpfi_mul(out, x[0], x[1]);
        mpfi_add(out, out, x[2]);
        break;
    case OP_SQR:
        mpfi_sqr(out, x[0]);
        break;
    case OP_ADD_D:
        mpfi_add_d(out, x[0], d);
        break;
    case OP_MUL_D:
        mpfi_mul_d(out, x[0], d);
        break;
    case OP_WIDEN:
        mpfr_sub_d(&out->left, &x[0]->left, d, MPFR_RNDD);
        mpfr_add_d(&out->right, &x[0]->right, d, MPFR_RNDU);
        break;
    case OP_RECIP:
        mpfi_inv(out, x[0]);
        break;
    case OP_SQRT:
        mpfi_interv_d(x[0], a[0].lo > 0 ? a[0].lo : 0.0, a[0].hi);
        mpfi_sqrt(out, x[0]);
        break;
    case OP_EXP:
        mpfi_exp(out, x[0]);
        break;
    case OP_TANH:
        mpfi_tanh(out, x[0]);
        break;
    case OP_SIN:
        mpfi_sin(out, x[0]);
        break;
    default:
        mpfi_cos(out, x[0]);
        break;
    }
    for (int i = 0; i < n; i++) {
        mpfi_clear(x[i]);
    }
    bool zero_div = (op == OP_DIV && iv_has(a[1], 0.0)) || (op == OP_RECIP && iv_has(a[0], 0.0));
    return !zero_div && !mpfi_nan_p(out);
}

// the worst distance outside MPFI's 53-bit result allowed, per end
static double ulp_bound(Op op) {
    if (!op_elementary(op)) {
        return 4.0;
    }
    // libm's: 8 ulp of |r| 2^-52, up to 16 of a result just below a power of two, and 8 of
    // 2^-1074 more near the least normal
    return strcmp(iv_backend(), "mpfi") == 0 ? 0.0 : 26.0;
}

// the libm backend takes an extremum within |x| 2^-50 of a non-point interval as inside: beyond
// |x| = 2^24 that is more than an ulp of the value there, and beyond 2^47 it gives [-1, 1]
static bool loose_by_design(Op op, Iv a) {
    bool trig = op == OP_SIN || op == OP_COS;
    return trig && strcmp(iv_backend(), "libm") == 0 && a.lo < a.hi && iv_mag(a) > 0x1p24;
}

// fma's distance in ulps of the larger of the product and the result: where the sum cancels,
// the product's rounding counts in its own ulps; infinite (not compared) past DBL_MAX / 2,
// where MPFI, with no overflow, keeps ends a double cannot
static double fma_ulps(const Iv *a, Iv r, double ml, double mh) {
    Iv p = iv_mul(a[0], a[1]);
    double scale = fmax(iv_mag(p), fmax(fabs(r.lo), fabs(r.hi)));
    if (!(scale < DBL_MAX / 2)) {
        return 0.0;
    }
    double u = nextafter(scale, INFINITY) - scale;
    // each of the two steps may add 2^-1074 on its own in the subnormal range
    return (fmax(fabs(r.lo - ml), fabs(r.hi - mh)) - 0x1p-1073) / u;
}

static void check_op(Op op) {
    mpfr_t v, w;
    mpfi_t e200, e53;
    mpfr_init2(v, 200);
    mpfr_init2(w, 200);
    mpfi_init2(e200, 200);
    mpfi_init2(e53, 53);
    double worst = 0.0;
    int fails = 0;
    int cases = op_elementary(op) ? n_elementary : N_CASES;
    for (int i = 0; i < cases && fails < 5; i++) {
        Iv a[3];
        double d;
        int n = draw_case(op, a, &d);
        Iv r = run_op(op, a, d);
        const char *bad = NULL;
        if (iv_empty(r)) {
            bad = "empty";
        }
        // (a) sampled reals
        for (int s = 0; s < (op_elementary(op) ? 1 : 2) && bad == NULL; s++) {
            double x[3];
            for (int j = 0; j < n; j++) {
                x[j] = sample(a[j]);
            }
            if (undefined_at(op, x)) {
                continue;
            }
            // widen: any point within d of a
            double dx = op == OP_WIDEN ? d * (unif() * 2.0 - 1.0) : d;
            // one evaluation rounded to nearest and its ternary bracket the exact value by two
            // neighbouring 200-bit numbers, and no double lies strictly between them
            int t = ref_point(op, v, x, dx, MPFR_RNDN);
            mpfr_set(w, v, MPFR_RNDN);
            if (t > 0) {
                mpfr_nextbelow(v);
            } else if (t < 0) {
                mpfr_nextabove(w);
            }
            if (mpfr_cmp_d(v, r.lo) < 0) {
                bad = "a sampled value below lo";
            }
            if (mpfr_cmp_d(w, r.hi) > 0) {
                bad = "a sampled value above hi";
            }
        }
        // (b) MPFI's 200-bit enclosure inside, (c) within a few ulp of its 53-bit one
        if (bad == NULL && ref_encl(op, e200, a, d)) {
            if (mpfr_cmp_d(&e200->left, r.lo) < 0 || mpfr_cmp_d(&e200->right, r.hi) > 0) {
                bad = "MPFI's 200-bit enclosure not inside";
            } else if (ref_encl(op, e53, a, d) && !loose_by_design(op, a[0])) {
                double ml = mpfr_get_d(&e53->left, MPFR_RNDD);
                double mh = mpfr_get_d(&e53->right, MPFR_RNDU);
                double dl = ulps(r.lo, ml), dh = ulps(r.hi, mh), far = dl > dh ? dl : dh;
                if (op == OP_FMA) {
                    far = fma_ulps(a, r, ml, mh);
                }
                worst = far > worst ? far : worst;
                if (far > ulp_bound(op)) {
                    bad = "wider than MPFI's 53-bit result by too many ulp";
                }
            }
        }
        if (bad) {
            fails++;
            show_fail(op, bad, a, n, d, r);
        }
    }
    fprintf(stderr, "  %-10s %d cases, worst end %.0f ulp beyond MPFI 53-bit (%s)\n", op_names[op],
            cases, worst, op_elementary(op) ? iv_backend() : "inline");
    mpfi_clear(e53);
    mpfi_clear(e200);
    mpfr_clear(v);
    mpfr_clear(w);
    if (fails) {
        h_report(__FILE__, __LINE__, "%s: %d failures (first shown)", op_names[op], fails);
    }
}

static void setup(void) {
    mpfr_init2(pi200, 200);
    mpfr_const_pi(pi200, MPFR_RNDN);
}
static void teardown(void) {
    mpfr_clear(pi200);
    mpfr_free_cache();
}

#else // no MPFI: long double references

static void setup(void) {
}
static void teardown(void) {
}

static double near_extremum(void) {
    static const double scales[3] = {8.0, 636620.0, 1e9};
    double k = floor(unif() * 2.0 * scales[next() % 3]) - scales[0];
    return (double)((long double)k * 1.5707963267948966192313216916397514L);
}

// the value at a point in long double and a bound of its error
static long double ld_point(Op op, const double *x, double d, long double *err) {
    const long double u = 0x1p-60L; // a few ulp of the 64-bit significand
    long double v;
    switch (op) {
    case OP_ADD:
        v = (long double)x[0] + x[1];
        break;
    case OP_SUB:
        v = (long double)x[0] - x[1];
        break;
    case OP_MUL:
        v = (long double)x[0] * x[1];
        break;
    case OP_DIV:
        v = (long double)x[0] / x[1];
        break;
    case OP_FMA:
        v = (long double)x[0] * x[1] + x[2];
        *err = (fabsl((long double)x[0] * x[1]) + fabsl(v)) * u;
        return v;
    case OP_SQR:
        v = (long double)x[0] * x[0];
        break;
    case OP_ADD_D:
    case OP_WIDEN:
        v = (long double)x[0] + d;
        break;
    case OP_MUL_D:
        v = (long double)x[0] * d;
        break;
    case OP_RECIP:
        v = 1.0L / x[0];
        break;
    case OP_SQRT:
        v = sqrtl(x[0]);
        break;
    case OP_EXP:
        v = expl(x[0]);
        break;
    case OP_TANH:
        v = tanhl(x[0]);
        break;
    case OP_SIN:
        v = sinl(x[0]);
        break;
    default:
        v = cosl(x[0]);
        break;
    }
    // a sum's error is relative to its larger term, where they cancel
    long double big = fabsl(v);
    if (op == OP_ADD || op == OP_SUB || op == OP_ADD_D || op == OP_WIDEN) {
        big = fabsl((long double)x[0]) + fabsl((long double)(op <= OP_SUB ? x[1] : d));
    }
    *err = big * u + 0x1p-16400L;
    return v;
}

static void check_op(Op op) {
    int fails = 0;
    int cases = op_elementary(op) ? n_elementary : N_CASES;
    for (int i = 0; i < cases && fails < 5; i++) {
        Iv a[3];
        double d;
        int n = draw_case(op, a, &d);
        Iv r = run_op(op, a, d);
        const char *bad = iv_empty(r) ? "empty" : NULL;
        for (int s = 0; s < 2 && bad == NULL; s++) {
            double x[3];
            for (int j = 0; j < n; j++) {
                x[j] = sample(a[j]);
            }
            if (undefined_at(op, x) || ((op == OP_SIN || op == OP_COS) && fabs(x[0]) > 1e9)) {
                continue; // long double's sin loses digits beyond
            }
            long double err = 0;
            long double v = ld_point(op, x, d, &err);
            // the exact value is within err of v: outside for sure when past the ends by more
            if (!isnan(v) && (r.lo > v + err || r.hi < v - err)) {
                bad = "a sampled value outside";
            }
        }
        if (bad) {
            fails++;
            show_fail(op, bad, a, n, d, r);
        }
    }
    fprintf(stderr, "  %-10s %d cases against long double (%s)\n", op_names[op], cases,
            op_elementary(op) ? iv_backend() : "inline");
    if (fails) {
        h_report(__FILE__, __LINE__, "%s: %d failures (first shown)", op_names[op], fails);
    }
}

#endif

static void test_add(void) {
    check_op(OP_ADD);
}
static void test_sub(void) {
    check_op(OP_SUB);
}
static void test_mul(void) {
    check_op(OP_MUL);
}
static void test_div(void) {
    check_op(OP_DIV);
}
static void test_fma(void) {
    check_op(OP_FMA);
}
static void test_sqr(void) {
    check_op(OP_SQR);
}
static void test_add_d(void) {
    check_op(OP_ADD_D);
}
static void test_mul_d(void) {
    check_op(OP_MUL_D);
}
static void test_widen(void) {
    check_op(OP_WIDEN);
}
static void test_recip(void) {
    check_op(OP_RECIP);
}
static void test_sqrt(void) {
    check_op(OP_SQRT);
}
static void test_exp(void) {
    check_op(OP_EXP);
}
static void test_tanh(void) {
    check_op(OP_TANH);
}
static void test_sin(void) {
    check_op(OP_SIN);
}
static void test_cos(void) {
    check_op(OP_COS);
}
// sincos: the same intervals as sin and cos, which the cases above check
static void test_sincos(void) {
    emax_val = 10.0;
    for (int i = 0; i < n_elementary; i++) {
        Iv x = trig_iv(), s, c;
        iv_sincos(x, &s, &c);
        Iv s1 = iv_sin(x), c1 = iv_cos(x);
        ENSURE(s.lo == s1.lo && s.hi == s1.hi && c.lo == c1.lo && c.hi == c1.hi);
    }
}

// the exact operations against their definitions: neg, hull, meet, empty, mid, rad, width,
// mag, has, sub_set
static void test_exact(void) {
    for (int i = 0; i < N_CASES; i++) {
        Iv a = any_iv(any_scale), b = next() % 4 ? any_iv(any_scale) : a;
        Iv n = iv_neg(a);
        ENSURE(n.lo == -a.hi && n.hi == -a.lo);
        Iv h = iv_hull(a, b), m = iv_meet(a, b);
        ENSURE(h.lo == fmin(a.lo, b.lo) && h.hi == fmax(a.hi, b.hi));
        ENSURE(m.lo == fmax(a.lo, b.lo) && m.hi == fmin(a.hi, b.hi));
        ENSURE(iv_empty(m) == (a.hi < b.lo || b.hi < a.lo));
        ENSURE(iv_sub_set(a, h) && iv_sub_set(b, h));
        ENSURE(iv_sub_set(a, b) == (b.lo <= a.lo && a.hi <= b.hi));
        double mid = iv_mid(a), rad = iv_rad(a);
        ENSURE(iv_has(a, mid) && isfinite(mid));
        // [mid - rad, mid + rad] holds a, exactly: rad >= mid - lo and rad >= hi - mid
        long double lr = (long double)mid - a.lo, hr = (long double)a.hi - mid;
        ENSURE((long double)rad >= lr && (long double)rad >= hr);
        ENSURE((long double)iv_width(a) >= (long double)a.hi - a.lo);
        ENSURE(iv_mag(a) == fmax(fabs(a.lo), fabs(a.hi)));
        double x = next() & 1 ? sample(a) : any_scale();
        ENSURE(iv_has(a, x) == (a.lo <= x && x <= a.hi));
        // tight where finite: the half-width within a few ulp of the exact one
        if (isfinite(a.lo) && isfinite(a.hi) && fabsl(lr) < DBL_MAX && fabsl(hr) < DBL_MAX) {
            ENSURE(ulps(rad, (double)fmaxl(lr, hr)) <= 4.0);
        }
    }
    ENSURE(iv_empty(iv_mk(NAN, 1.0)) && iv_empty(iv_mk(2.0, 1.0)) && !iv_empty(iv_pt(-0.0)));
    ENSURE(iv_has(iv_mk(-INFINITY, INFINITY), 0.0) && iv_mid(iv_mk(-INFINITY, INFINITY)) == 0.0);
}

// the fixed cases the contract names
static void test_contract(void) {
    Iv r = iv_mul(iv_mk(0.0, 1.0), iv_mk(1.0, INFINITY)); // 0 * inf is 0
    ENSURE(r.lo <= 0.0 && r.lo > -1e-300 && r.hi == INFINITY);
    r = iv_mul(iv_pt(0.0), iv_mk(-INFINITY, INFINITY));
    ENSURE(r.lo <= 0.0 && r.hi >= 0.0 && r.lo > -1e-300 && r.hi < 1e-300);
    r = iv_mul_d(iv_mk(-INFINITY, 0.0), 0.0);
    ENSURE(r.lo <= 0.0 && r.hi >= 0.0 && !isnan(r.lo) && !isnan(r.hi));
    r = iv_div(iv_pt(1.0), iv_mk(-1.0, 2.0));
    ENSURE(r.lo == -INFINITY && r.hi == INFINITY);
    r = iv_div(iv_mk(1.0, INFINITY), iv_mk(1.0, INFINITY)); // inf / inf at a corner
    ENSURE(r.lo <= 0.0 && r.hi == INFINITY);
    r = iv_sqr(iv_mk(-3.0, 2.0));
    ENSURE(r.lo == 0.0 && r.hi >= 9.0 && r.hi < 9.0 + 1e-14);
    r = iv_sqr(iv_pt(0x1p-1074));
    ENSURE(r.lo == 0.0 && r.hi > 0.0);
    r = iv_mul(iv_pt(1e300), iv_pt(1e300)); // overflow: [DBL_MAX, inf]
    ENSURE(r.lo == DBL_MAX && r.hi == INFINITY);
    r = iv_sin(iv_mk(0.0, 6.3));
    ENSURE(r.lo == -1.0 && r.hi == 1.0);
    r = iv_cos(iv_mk(-1e-300, 1e-300)); // the maximum at 0
    ENSURE(r.hi == 1.0 && r.lo < 1.0 && r.lo > 0.99);
    r = iv_sin(iv_mk(1.5, 1.6)); // the maximum at pi / 2
    ENSURE(r.hi == 1.0 && r.lo <= sin(1.5) && r.lo > sin(1.5) - 1e-14);
    r = iv_sin(iv_mk(-INFINITY, 0.0));
    ENSURE(r.lo == -1.0 && r.hi == 1.0);
    r = iv_tanh(iv_mk(-INFINITY, INFINITY));
    ENSURE(r.lo == -1.0 && r.hi == 1.0);
    r = iv_exp(iv_mk(-INFINITY, 0.0));
    ENSURE(r.lo == 0.0 && r.hi >= 1.0 && r.hi < 1.0 + 1e-14);
    r = iv_sqrt(iv_mk(-4.0, 4.0));
    ENSURE(r.lo == 0.0 && r.hi >= 2.0 && r.hi < 2.0 + 1e-14);
    ENSURE(iv_empty(iv_sqrt(iv_mk(-4.0, -1.0))));
    r = iv_recip(iv_mk(2.0, 4.0));
    ENSURE(r.lo <= 0.25 && r.hi >= 0.5 && r.hi < 0.5 + 1e-15);
    r = iv_widen(iv_pt(1.0), 0.5);
    ENSURE(r.lo <= 0.5 && r.hi >= 1.5 && r.hi < 1.5 + 1e-15);
    // the rounding of a power of two and of subnormals moves outward
    ENSURE(iv_down(1.0) < 1.0 && iv_up(1.0) > 1.0 && iv_down(0.0) < 0.0 && iv_up(0.0) > 0.0);
    ENSURE(iv_down(0x1p-1074) < 0x1p-1074 && iv_up(-0x1p-1074) > -0x1p-1074);
    ENSURE(iv_down(-INFINITY) == -INFINITY && iv_up(INFINITY) == INFINITY);
}

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

// the cost of iv_mul (inline; and MPFI's mpfi_mul at 53 bits for comparison) and of iv_sin
// in this build's backend, in ns a call; figures only
static int bench(void) {
    enum { N = 1 << 16 };
    static Iv a[N], b[N];
    for (int i = 0; i < N; i++) {
        double x = (unif() - 0.5) * 8.0, y = (unif() - 0.5) * 8.0;
        a[i] = sorted(x, x + unif() * 0.1);
        b[i] = sorted(y, y + unif() * 3.0);
    }
    double sink = 0.0;
    int reps = 400;
    double t0 = now();
    for (int r = 0; r < reps; r++) {
        for (int i = 0; i < N; i++) {
            Iv p = iv_mul(a[i], b[(i + r) & (N - 1)]);
            sink += p.hi - p.lo;
        }
    }
    double t_mul = (now() - t0) / ((double)reps * N) * 1e9;
    printf("iv_mul   %8.2f ns (inline, random signs)\n", t_mul);
#if defined(QT_TEST_MPFI)
    {
        mpfi_t x, y, z;
        mpfi_init2(x, 53);
        mpfi_init2(y, 53);
        mpfi_init2(z, 53);
        t0 = now();
        for (int r = 0; r < 20; r++) {
            for (int i = 0; i < N; i++) {
                mpfi_interv_d(x, a[i].lo, a[i].hi);
                mpfi_interv_d(y, b[(i + r) & (N - 1)].lo, b[(i + r) & (N - 1)].hi);
                mpfi_mul(z, x, y);
                sink += mpfr_get_d(&z->right, MPFR_RNDU);
            }
        }
        printf("mpfi_mul %8.2f ns (53 bits, with the conversions)\n",
               (now() - t0) / (20.0 * N) * 1e9);
        mpfi_clear(x);
        mpfi_clear(y);
        mpfi_clear(z);
    }
#endif
    reps = strcmp(iv_backend(), "mpfi") == 0 ? 2 : 20;
    t0 = now();
    for (int r = 0; r < reps; r++) {
        for (int i = 0; i < N; i++) {
            Iv s = iv_sin(a[i]);
            sink += s.hi - s.lo;
        }
    }
    printf("iv_sin   %8.2f ns (%s, |x| < 4, width < 0.1)\n",
           (now() - t0) / ((double)reps * N) * 1e9, iv_backend());
    printf("(sink %g)\n", sink);
    return 0;
}

static const TestCase cases[] = {
    {"contract", test_contract},
    {"exact", test_exact},
    {"add", test_add},
    {"sub", test_sub},
    {"mul", test_mul},
    {"div", test_div},
    {"fma", test_fma},
    {"sqr", test_sqr},
    {"add_d", test_add_d},
    {"mul_d", test_mul_d},
    {"widen", test_widen},
    {"recip", test_recip},
    {"sqrt", test_sqrt},
    {"exp", test_exp},
    {"tanh", test_tanh},
    {"sin", test_sin},
    {"cos", test_cos},
    {"sincos", test_sincos},
    {0},
};

int main(int argc, char **argv) {
    // the build's strongest backend: MPFI where it is built (the libm build says no)
    (void)iv_use_mpfi(true);
    if (getenv("QT_IVAL_CASES")) {
        n_elementary = atoi(getenv("QT_IVAL_CASES"));
    }
    if (argc > 1 && strcmp(argv[1], "bench") == 0) {
        return bench();
    }
    setup();
    int rc = harness_main(argc, argv, cases);
    teardown();
    return rc;
}
