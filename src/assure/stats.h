// The statistics of a campaign: the regularized incomplete beta function and its inverse,
// the Clopper-Pearson interval of a rate, and sample quantiles. Pure; any thread.
#pragma once

#include <stddef.h>

// I_x(a, b), the regularized incomplete beta function, for a, b > 0 and x in [0, 1]
// (continued fraction by the modified Lentz method); NAN outside
double assure_beta_inc(double a, double b, double x);

// the x in [0, 1] with I_x(a, b) = p (bisection to 1e-15)
double assure_beta_inv(double a, double b, double p);

// the exact (Clopper-Pearson) interval of level 1 - alpha for k successes in n trials:
// [lo, hi], lo = 0 when k = 0 and hi = 1 when k = n; n = 0 gives [0, 1]
void assure_clopper_pearson(long k, long n, double alpha, double *lo, double *hi);

// the q-quantile (q in [0, 1]) of x[0..n) sorted ascending, linear between order statistics
// (R's type 7); NAN for n = 0
double assure_quantile(const double *sorted, size_t n, double q);

// sort x[0..n) ascending
void assure_sort(double *x, size_t n);
