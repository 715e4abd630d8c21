// The evaluator's vector kernels (private to src/nn): a finalized Net packed for them, and the
// choice of kernels made from what the processor supports.
#pragma once

#include <stdbool.h>
#include <stddef.h>

#include "net.h"

// true when this machine runs the vector kernels (x86-64 with AVX2 and FMA); reads only what
// the processor reported at start-up, so any thread may ask
bool nnk_vector(void);

// "avx2-fma" or "portable", after nnk_vector()
const char *nnk_name(void);

// the packed form of net's layers for the vector kernels (free with free()), or NULL with
// *oom set when out of memory, or NULL without it when this machine runs the portable kernels
void *nnk_pack(const Net *net, bool *oom);

// evaluate with the packed form p of a finalized Net (x: the inputs, y: the outputs, scratch:
// NN_SCRATCH_MAX doubles); no allocation, any thread
void nnk_eval(const void *p, const double *x, double *y, double *scratch);

// the same for n rows: x holds n rows of n_in inputs, y receives n rows of n_out outputs,
// each row exactly what nnk_eval gives it; scratch: nn_batch_scratch_doubles(net, n) doubles
void nnk_eval_rows(const void *p, size_t n, const double *x, double *y, double *scratch);

// element-wise layer l (not NN_DENSE) over rows rows of x into y, with the kernels nn_eval
// uses on this machine: each row exactly what nn_eval's step gives it
void nn_layer_rows(const NnLayer *l, size_t rows, const double *x, double *y);

// the vector kernels' element-wise step on rows rows (after nnk_vector())
void nnk_elementwise_rows(const NnLayer *l, size_t rows, const double *x, double *y);
