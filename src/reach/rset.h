// The reachable set of one box: c + G e + E f + [-H, H], e and f ranging over unit boxes.
// G carries the box's own sides and E what the updates added (their rounding, their Taylor
// remainders and the nonlinearity the mean-value form leaves), both through the linear part of
// every update exactly, so that an oscillation does not wrap them. The newest additions
// gather in the box H, which is mapped by |J| (wrapping, but only over one block of
// RSET_BLOCK updates) and then becomes n new columns of E. Every product's rounding is bounded
// a priori and added; everything is a sound over-approximation under round-to-nearest.
#pragma once

#include "dual.h"

// the most sides a box has
#define RG_MAX 8
// updates a block of additions gathers in H before it joins E
#define RSET_BLOCK 50
// the most columns of E (past them the smallest are boxed into H)
#define RSET_EMAX 2048

typedef struct {
    int n, p, ne;
    long steps;
    double c[RD_MAX];
    double G[RD_MAX][RG_MAX];
    double H[RD_MAX];
    double (*E)[RD_MAX]; // ne columns of n entries (RSET_EMAX allocated by the caller)
} RSet;

// the box lo..hi over the n entries, the ones in side[] (p of them) as generators; E holds
// RSET_EMAX columns of the caller's
void rset_init(RSet *s, int n, const double *lo, const double *hi, const int *side, int p,
               double (*E)[RD_MAX]);

// the interval hull of the set, entry by entry
void rset_hull(const RSet *s, Iv *x);

// the set's image under a map F with F(c') in fc (n intervals, c' the set's centre) and a
// Jacobian J (n x n intervals, row-major, stride RD_MAX) over the hull: F(c') + J (x - c')
void rset_map(RSet *s, const Iv *fc, const Iv *J);
