// Certified bounds of a network's outputs over a box of its inputs: interval bound propagation
// tightened by linear relaxations with back-substitution to the input (CROWN, Zhang et al.
// 2018; DeepPoly's relaxations for tanh and the logistic function where an interval crosses 0).
//
// Every layer kind a Net holds (nn/net.h) is bounded: dense and affine exactly, ReLU and
// LeakyRelu by the triangle relaxation with the lower slope chosen from the interval, Clip as
// the same for each of its kinks, tanh and sigmoid by a chord and a mid-point tangent on one
// side of 0 and two lines of their least slope across it. A layer of another kind is refused.
//
// Soundness under floating point: an explicit a-priori error bound, not directed rounding.
// Every dot product is computed in round-to-nearest, and each bound is moved outward by
// gamma(n) * sum |terms| (Higham's gamma_n = n u / (1 - n u), here taken as 2 (n + 4) u, which
// holds for any order of summation and with fused multiply-adds), by the error of each libm
// call behind a relaxation (8 ulp, where glibc's tanh and exp are within 1 to 2), and a
// slope's error times the interval's width. Besides these bounds on the network in exact
// arithmetic at the input nn_eval sees, a forward bound of nn_eval's own rounding (its dense
// sums gamma(n) |W| |x|, its tanh and logistic within 1e-15 absolute: kernels.c's are within
// 2e-16, libm's within 1 ulp) is carried through the layers with their Lipschitz constants and
// added. So the bounds hold for what nn_eval returns, on this machine, whichever kernels it
// uses. Directed rounding (fesetround) would need -frounding-math everywhere, intervals for
// every coefficient of the back-substitution, and would still not cover nn_eval's rounding;
// the a-priori bound costs one more dot product per row and layer and widens the bounds by
// about 1e-13 relative, far below what the relaxations leave.
#pragma once

#include <stdbool.h>
#include <stddef.h>

#include "nn/net.h"

// the working memory of the bounds of one network (one per thread)
typedef struct VerifyBounder VerifyBounder;

// a bounder for net (finalized), or NULL with one line in err: a layer kind it cannot bound,
// out of memory
VerifyBounder *verify_bounder_new(const Net *net, char *err, size_t errsz);
void verify_bounder_free(VerifyBounder *b);

// bounds [ylo, yhi] (net->n_out each) of what nn_eval returns for every input x with
// xlo <= x <= xhi (net->n_in each; xlo == xhi for a fixed input). When cl and cu are not NULL
// they receive, row j for output j (net->n_in each), the coefficients of the linear lower and
// upper bounds over x that back-substitution found (zero rows where the output is fixed by
// interval propagation alone): the influence of each input, for splitting and for the corners
// a counterexample search tries. No allocation.
void verify_bounds(VerifyBounder *b, const double *xlo, const double *xhi, double *ylo, double *yhi,
                   double *cl, double *cu);
