// Classic fixed-step fourth-order Runge-Kutta (seed §3.1), written once from its tableau.
// It is inline so that a caller with a fixed system size and derivative gets it specialised.
#pragma once

#include <assert.h>

// largest system rk4_step integrates
#define RK4_MAX_DIM 32

// dx = f(x) for a system of n equations; ctx is the caller's
typedef void (*Rk4Fn)(const void *ctx, const double *x, double *dx);

// Butcher tableau of classic RK4: stage offsets a (the tableau's sub-diagonal), weights b
#define RK4_A                                                                                      \
    { 0.0, 0.5, 0.5, 1.0 }
#define RK4_B                                                                                      \
    { 1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0 }

// advance x (n <= RK4_MAX_DIM values) by one step h. k1 = f(x) is passed in, already
// evaluated by the caller (who needed it for the tension at the start of the step).
static inline void rk4_step(Rk4Fn f, const void *ctx, double *x, const double *k1, int n,
                            double h) {
    static const double a[4] = RK4_A, b[4] = RK4_B;
    assert(n > 0 && n <= RK4_MAX_DIM);
    double k[RK4_MAX_DIM], acc[RK4_MAX_DIM], xs[RK4_MAX_DIM];

    for (int i = 0; i < n; i++) {
        k[i] = k1[i];
        acc[i] = b[0] * k1[i];
    }
    // stages 2..4: evaluate at x + a_s h k_{s-1}, accumulate b_s k_s
    for (int st = 1; st < 4; st++) {
        for (int i = 0; i < n; i++) {
            xs[i] = x[i] + a[st] * h * k[i];
        }
        f(ctx, xs, k);
        for (int i = 0; i < n; i++) {
            acc[i] += b[st] * k[i];
        }
    }
    for (int i = 0; i < n; i++) {
        x[i] += h * acc[i];
    }
}
