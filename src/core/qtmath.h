// The model's trig: one sine-and-cosine for every path, so that the scalar Sim and the batch's
// vector kernels take the same bits for the same angle ("one physics, two speeds").
//
// Built with SLEEF (QT_HAVE_SLEEF), it is SLEEF's deterministic sincos (the cinz functions,
// no FMA; the 3.5-ulp u35 ones, faster than the 1-ulp u10 ones; QT_SINCOSD1..8 name them):
// the same code for one, two, four and eight lanes, meant to give identical bits on every
// machine (tests/test_qtmath.c checks it over random and special angles). The scalar code
// takes the two-lane SSE2 one (one angle, or theta and phi together), the batch's kernels the
// four-lane AVX and eight-lane AVX-512 ones (simbatch.c). Without SLEEF every path
// takes libm's sin and cos, per lane: closer, slower.
//
// Only the sincos's halves are used (qt_sin, qt_cos): SLEEF's separate sin and cos need not
// round as its sincos does.
#pragma once

#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

#if defined(QT_HAVE_SLEEF) && defined(__x86_64__)
#define QT_SLEEF_X86 1
#else
#define QT_SLEEF_X86 0
#endif

#if defined(QT_HAVE_SLEEF)
// the one, two, four and eight lane functions of the one variant every path takes
#define QT_SINCOSD1 Sleef_cinz_sincosd1_u35purec
#define QT_SINCOSD2 Sleef_cinz_sincosd2_u35sse2
#define QT_SINCOSD4 Sleef_cinz_sincosd4_u35avx
#define QT_SINCOSD8 Sleef_cinz_sincosd8_u35avx512fnofma
// declared here rather than through sleef.h, which declares the wider ones only to a file
// built for their machine; each returns sines and cosines as a pair of vectors
typedef struct {
    double x, y;
} QtSleefPair1;
QtSleefPair1 QT_SINCOSD1(double);
#endif

#if QT_SLEEF_X86
typedef double qt_v2d __attribute__((vector_size(16)));
typedef double qt_v4d __attribute__((vector_size(32)));
typedef double qt_v8d __attribute__((vector_size(64)));
typedef struct {
    qt_v2d x, y;
} QtSleefPair2;
typedef struct {
    qt_v4d x, y;
} QtSleefPair4;
typedef struct {
    qt_v8d x, y;
} QtSleefPair8;
// the vectors are passed only between code built for the machine the function is for
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
QtSleefPair2 QT_SINCOSD2(qt_v2d);
__attribute__((target("avx"))) QtSleefPair4 QT_SINCOSD4(qt_v4d);
__attribute__((target("avx512f"))) QtSleefPair8 QT_SINCOSD8(qt_v8d);
#pragma GCC diagnostic pop
#endif

// sin and cos of x
static inline void qt_sincos(double x, double *s, double *c) {
#if QT_SLEEF_X86
    QtSleefPair2 r = QT_SINCOSD2((qt_v2d){x, x});
    *s = r.x[0];
    *c = r.y[0];
#elif defined(QT_HAVE_SLEEF)
    QtSleefPair1 r = QT_SINCOSD1(x);
    *s = r.x;
    *c = r.y;
#else
    *s = sin(x);
    *c = cos(x);
#endif
}

// sin and cos of a and of b at once (theta and phi of a derivative), the same bits as two
// qt_sincos
static inline void qt_sincos2(double a, double b, double *sa, double *ca, double *sb, double *cb) {
#if QT_SLEEF_X86
    QtSleefPair2 r = QT_SINCOSD2((qt_v2d){a, b});
    *sa = r.x[0];
    *ca = r.y[0];
    *sb = r.x[1];
    *cb = r.y[1];
#else
    qt_sincos(a, sa, ca);
    qt_sincos(b, sb, cb);
#endif
}

static inline double qt_sin(double x) {
    double s, c;
    qt_sincos(x, &s, &c);
    return s;
}

static inline double qt_cos(double x) {
    double s, c;
    qt_sincos(x, &s, &c);
    return c;
}

// sin and cos of theta and phi kept with the angles they are of, so that a state's trig is
// taken once however many stages of the step between two integrations ask for it (the
// payload, the controller's mixer, the next step's first stage: sim.c). A use gets the kept
// values only where its angles have the kept ones' bits, so it gets what it would compute:
// whatever writes the state needs no care; qt_trig_forget only drops them early.
typedef struct {
    double th, phi;            // the angles
    double sth, cth, sph, cph; // their sines and cosines
    bool valid;
} QtTrig;

static inline bool qt_same_bits(double a, double b) {
    uint64_t x, y;
    memcpy(&x, &a, sizeof x);
    memcpy(&y, &b, sizeof y);
    return x == y;
}

// whether t (NULL: none) holds the trig of th and phi
static inline bool qt_trig_holds(const QtTrig *t, double th, double phi) {
    return t != NULL && t->valid && qt_same_bits(t->th, th) && qt_same_bits(t->phi, phi);
}

// the trig of th and phi: the kept one, else taken (and kept)
static inline const QtTrig *qt_trig(QtTrig *t, double th, double phi) {
    if (!qt_trig_holds(t, th, phi)) {
        qt_sincos2(th, phi, &t->sth, &t->cth, &t->sph, &t->cph);
        t->th = th;
        t->phi = phi;
        t->valid = true;
    }
    return t;
}

// cos th from t (NULL: none) where it holds th, else taken
static inline double qt_trig_cos_th(const QtTrig *t, double th) {
    if (t != NULL && t->valid && qt_same_bits(t->th, th)) {
        return t->cth;
    }
    return qt_cos(th);
}

static inline void qt_trig_forget(QtTrig *t) {
    t->valid = false;
}
