// The reachable set of one box: c + G e + A diag(r) f + [-b, b], e and f ranging over unit
// boxes. G carries the box's own sides through the linear part of every update exactly; A
// diag(r) gathers what each update adds (its rounding, its Taylor remainder and the
// nonlinearity the mean-value form leaves), kept in the coordinates the updates turn it into
// (Lohner's QR method) so that an oscillation does not wrap it; b is the tiny residue of
// those coordinates' rounding, absorbed at the next update. Everything is a sound
// over-approximation under round-to-nearest: each product's rounding is bounded a priori.
#pragma once

#include "dual.h"

// the most sides a box has
#define RG_MAX 8

typedef struct {
    int n, p;
    double c[RD_MAX];
    double G[RD_MAX][RG_MAX];
    double A[RD_MAX][RD_MAX];
    double r[RD_MAX];
    double b[RD_MAX];
} RSet;

// the box lo..hi over the n entries, the ones in side[] (p of them) as generators
void rset_init(RSet *s, int n, const double *lo, const double *hi, const int *side, int p);

// the interval hull of the set, entry by entry
void rset_hull(const RSet *s, Iv *x);

// the set's image under a map F with F(c') in fc (n intervals, c' the set's centre) and a
// Jacobian J (n x n intervals, row-major, stride RD_MAX) over the hull: F(c') + J (x - c')
void rset_map(RSet *s, const Iv *fc, const Iv *J);
