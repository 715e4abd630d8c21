// The batch evaluator through OpenBLAS (built with -Dblas, when OpenBLAS is there): each dense
// layer one dgemm over all the rows, the element-wise layers with nn_eval's own kernels. A
// separate library from the evaluator, linked only where it is asked for: OpenBLAS starts its
// thread pool when the program loads it.
#pragma once

#include <stddef.h>

#include "net.h"

// doubles of scratch nn_eval_batch_blas needs for n rows of net (two layers of all n rows)
size_t nn_blas_scratch_doubles(const Net *net, size_t n);

// nn_eval_batch's contract through OpenBLAS's dgemm: x holds n rows of net->n_in inputs, y
// receives n rows of net->n_out outputs, scratch holds nn_blas_scratch_doubles(net, n)
// doubles. The sums are OpenBLAS's, in its order, so a row agrees with nn_eval to rounding
// (within 1e-12 of max(1, |y|) on the tested nets), not bit for bit. OpenBLAS runs on the
// calling thread only (set to one thread at the first call), so any number of threads may
// each evaluate their own rows. No allocation of ours.
void nn_eval_batch_blas(const Net *net, size_t n, const double *x, double *y, double *scratch);

// "OpenBLAS <version and the kernels it chose>"
const char *nn_blas_name(void);
