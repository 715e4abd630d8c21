// The model's trig (core/qtmath.h): every width of it gives the same bits for the same angle,
// so the scalar Sim and the batch's kernels on any machine fly one physics; and it is sin and
// cos to within the 3.5 ulp SLEEF's u35 promises.
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

#include "core/qtmath.h"
#include "harness.h"

#define PI 3.14159265358979323846

enum { ANGLES = 1 << 21 }; // a multiple of 8

// xorshift64: the same angles every run
static uint64_t next(uint64_t *r) {
    *r ^= *r << 13;
    *r ^= *r >> 7;
    *r ^= *r << 17;
    return *r;
}

static double from_bits(uint64_t b) {
    double d;
    memcpy(&d, &b, sizeof d);
    return d;
}

// angle k of a mix: small, around multiples of pi/2, moderate, large, huge, subnormal, any
// bit pattern at all, and the special values first
static double angle(uint64_t *r, long k) {
    static const double special[] = {0.0,    -0.0,    PI,     -PI,      PI / 2,    -PI / 2,
                                     1e-310, -1e-310, 5e-324, -5e-324,  1e-8,      2.0 * PI,
                                     1e22,   1e308,   -1e308, INFINITY, -INFINITY, NAN};
    enum { NSPECIAL = sizeof special / sizeof special[0] };
    if (k < NSPECIAL) {
        return special[k];
    }
    uint64_t b = next(r);
    double u = (double)(b >> 11) / 9007199254740992.0 - 0.5; // [-0.5, 0.5)
    switch (next(r) % 8) {
    case 0:
        return u * 1e-3;
    case 1:
        return (double)((int)(next(r) % 17) - 8) * (PI / 2) + u * 1e-9;
    case 2:
        return u * 8.0;
    case 3:
        return u * 2e6;
    case 4:
        return u * 2e15;
    case 5:
        return from_bits(next(r) & 0x800fffffffffffffULL); // subnormal or zero
    case 6:
        return u * 1e300;
    default:
        return from_bits(next(r));
    }
}

// the same bits, where any NaN equals any NaN (a NaN stops a flight: its payload is not kept)
static bool same_bits(double a, double b) {
    return (isnan(a) && isnan(b)) || memcmp(&a, &b, sizeof a) == 0;
}

static double xs[ANGLES], s1[ANGLES], c1[ANGLES], sw[ANGLES], cw[ANGLES];

static void fill(void) {
    uint64_t r = 88172645463325252ULL;
    for (long k = 0; k < ANGLES; k++) {
        xs[k] = angle(&r, k);
        qt_sincos(xs[k], &s1[k], &c1[k]);
    }
}

// sw, cw against s1, c1; prints the first that differs
static bool all_same(const char *what) {
    for (long k = 0; k < ANGLES; k++) {
        if (!same_bits(s1[k], sw[k]) || !same_bits(c1[k], cw[k])) {
            fprintf(stderr, "  %s: x = %a: sin %a against %a, cos %a against %a\n", what, xs[k],
                    sw[k], s1[k], cw[k], c1[k]);
            return false;
        }
    }
    return true;
}

// theta and phi together: each lane as the angle alone, in either lane
static void test_two_angles_as_one(void) {
    fill();
    for (long k = 0; k < ANGLES; k += 2) {
        qt_sincos2(xs[k], xs[k + 1], &sw[k], &cw[k], &sw[k + 1], &cw[k + 1]);
    }
    ENSURE(all_same("qt_sincos2"));
    for (long k = 0; k + 2 < ANGLES; k += 2) {
        qt_sincos2(xs[k + 1], xs[k + 2], &sw[k + 1], &cw[k + 1], &sw[k + 2], &cw[k + 2]);
    }
    ENSURE(all_same("qt_sincos2, the other lane"));
    for (long k = 0; k < ANGLES; k++) {
        sw[k] = qt_sin(xs[k]);
        cw[k] = qt_cos(xs[k]);
    }
    ENSURE(all_same("qt_sin, qt_cos"));
}

#if QT_SLEEF_X86
__attribute__((target("avx"))) static void lanes4(void) {
    for (long k = 0; k < ANGLES; k += 4) {
        qt_v4d v;
        memcpy(&v, &xs[k], sizeof v);
        QtSleefPair4 r = QT_SINCOSD4(v);
        memcpy(&sw[k], &r.x, sizeof r.x);
        memcpy(&cw[k], &r.y, sizeof r.y);
    }
}

__attribute__((target("avx512f"))) static void lanes8(void) {
    for (long k = 0; k < ANGLES; k += 8) {
        qt_v8d v;
        memcpy(&v, &xs[k], sizeof v);
        QtSleefPair8 r = QT_SINCOSD8(v);
        memcpy(&sw[k], &r.x, sizeof r.x);
        memcpy(&cw[k], &r.y, sizeof r.y);
    }
}
#endif

// SLEEF's one, four and eight lanes (the plain C one, AVX, AVX-512) give the bits of the
// scalar code's two-lane SSE2 one, for every angle
static void test_widths_agree(void) {
#if !defined(QT_HAVE_SLEEF)
    h_skipped = 1; // libm's everywhere: nothing to compare
#else
    fill();
    for (long k = 0; k < ANGLES; k++) {
        QtSleefPair1 r = QT_SINCOSD1(xs[k]);
        sw[k] = r.x;
        cw[k] = r.y;
    }
    ENSURE(all_same("1 lane, plain C"));
#if QT_SLEEF_X86
    if (__builtin_cpu_supports("avx")) {
        lanes4();
        ENSURE(all_same("4 lanes, AVX"));
    } else {
        fprintf(stderr, "  no AVX here: 4 lanes not checked\n");
    }
    if (__builtin_cpu_supports("avx512f")) {
        lanes8();
        ENSURE(all_same("8 lanes, AVX-512"));
    } else {
        fprintf(stderr, "  no AVX-512 here: 8 lanes not checked\n");
    }
#endif
#endif
}

// sin and cos to within 4 ulp of libm's (u35 within 3.5 ulp of the true value, libm about
// half of one) where the argument is an angle a model could see, and exact at 0 and -0
static void test_close_to_sin_cos(void) {
    fill();
    double worst = 0.0;
    for (long k = 0; k < ANGLES; k++) {
        double x = xs[k];
        if (!(fabs(x) < 1e6)) {
            continue;
        }
        double s = sin(x), c = cos(x);
        double es = fabs(s1[k] - s) / nextafter(fabs(s), INFINITY) * 0x1p52;
        double ec = fabs(c1[k] - c) / nextafter(fabs(c), INFINITY) * 0x1p52;
        if (s == 0.0 || c == 0.0 || fabs(s) < 0x1p-1000) {
            es = s1[k] == s ? 0.0 : 1e9;
        }
        worst = fmax(worst, fmax(es, ec));
        ENSURE(es <= 4.0 && ec <= 4.0);
    }
    fprintf(stderr, "  worst against libm: %.2f ulp\n", worst);
    double s, c;
    qt_sincos(-0.0, &s, &c);
    ENSURE(signbit(s) && s == 0.0 && c == 1.0);
    qt_sincos(0.0, &s, &c);
    ENSURE(!signbit(s) && s == 0.0 && c == 1.0);
}

// the kept trig (QtTrig) gives what qt_sincos gives for the angles asked, whatever it held:
// kept only for the same bits (0 and -0 are not the same angle to sin)
static void test_kept_trig(void) {
    QtTrig t = {0};
    double s, c;
    const double angles[][2] = {{0.3, -1.2}, {0.3, -1.2}, {-0.0, -1.2}, {0.0, -1.2},
                                {0.3, 1.2},  {NAN, 0.5},  {NAN, 0.5},   {0.3, -1.2}};
    for (size_t k = 0; k < sizeof angles / sizeof angles[0]; k++) {
        double th = angles[k][0], phi = angles[k][1];
        const QtTrig *r = qt_trig(&t, th, phi);
        ENSURE(qt_trig_holds(&t, th, phi));
        qt_sincos(th, &s, &c);
        ENSURE(same_bits(r->sth, s) && same_bits(r->cth, c));
        ENSURE(same_bits(qt_trig_cos_th(&t, th), c));
        qt_sincos(phi, &s, &c);
        ENSURE(same_bits(r->sph, s) && same_bits(r->cph, c));
        ENSURE(same_bits(qt_trig_cos_th(&t, 2.0), qt_cos(2.0)));
    }
    qt_trig(&t, -0.0, 0.1);
    ENSURE(!qt_trig_holds(&t, 0.0, 0.1) && signbit(t.sth));
    qt_trig_forget(&t);
    ENSURE(!qt_trig_holds(&t, -0.0, 0.1) && !qt_trig_holds(NULL, -0.0, 0.1));
    ENSURE(same_bits(qt_trig_cos_th(NULL, 0.7), qt_cos(0.7)));
}

static const TestCase cases[] = {
    {"widths_agree", test_widths_agree},
    {"two_angles_as_one", test_two_angles_as_one},
    {"close_to_sin_cos", test_close_to_sin_cos},
    {"kept_trig", test_kept_trig},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
