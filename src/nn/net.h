// A feed-forward network as a chain of layers on one vector: what the loaders build (load.h)
// and the evaluator runs. Set-up allocates; evaluation allocates nothing and touches only the
// caller's buffers, so one Net serves any number of flights on any threads at once.
#pragma once

#include <stdbool.h>
#include <stddef.h>

// the widest layer a Net may have (inputs and outputs included)
#define NN_WIDTH_MAX 1024

// doubles of scratch nn_eval needs for any Net (two vectors of the widest layer)
#define NN_SCRATCH_MAX (2 * NN_WIDTH_MAX)

typedef enum {
    NN_DENSE,      // y = W x + b
    NN_AFFINE,     // y = a .* x + c, element by element (normalisation, Add/Sub/Mul/Div)
    NN_RELU,       // y = max(x, 0)
    NN_LEAKY_RELU, // y = x >= 0 ? x : alpha x
    NN_TANH,       // y = tanh(x)
    NN_SIGMOID,    // y = 1 / (1 + exp(-x))
    NN_CLIP,       // y = min(max(x, lo), hi), element by element
    NN_LAYER_KIND_COUNT
} NnLayerKind;

// "dense", "affine", "relu", ...
extern const char *const nn_layer_kind_names[NN_LAYER_KIND_COUNT];

// one layer. The arrays belong to the Net once pushed (nn_push copies them).
typedef struct {
    NnLayerKind kind;
    int n_in, n_out;  // element-wise kinds: n_in == n_out
    const double *w;  // NN_DENSE: n_out rows of n_in weights, row-major
    const double *b;  // NN_DENSE: n_out biases, NULL for none; NN_AFFINE: the n_out offsets c
    const double *a;  // NN_AFFINE: the n_out factors
    const double *lo; // NN_CLIP: n_out lower bounds (-INFINITY for none)
    const double *hi; // NN_CLIP: n_out upper bounds (+INFINITY for none)
    double alpha;     // NN_LEAKY_RELU: slope below zero
    char name[64];    // the node or line it came from, for messages ("" when none)
} NnLayer;

typedef struct Net {
    int n_in, n_out; // network inputs and outputs
    int nlayers;
    NnLayer *layers; // in evaluation order; read-only once finalized
    int width;       // widest vector between layers
    bool final;      // nn_finalize succeeded: ready to evaluate
    void *packed;    // the evaluator's own copy of the weights (owned)
} Net;

// a new empty network of n_in inputs (1..NN_WIDTH_MAX), or NULL (out of memory)
Net *nn_create(int n_in);

// append layer l (its n_in must be the current output width; arrays copied). Returns 0, or
// -1 with one line in err (bad sizes, a non-finite weight, too wide, out of memory).
int nn_push(Net *net, const NnLayer *l, char *err, size_t errsz);

// check the whole network and prepare it for evaluation (at least one layer, every weight
// finite). Returns 0, or -1 with one line in err.
int nn_finalize(Net *net, char *err, size_t errsz);

// free net and everything it owns (NULL is fine)
void nn_free(Net *net);

// evaluate a finalized net: x holds net->n_in inputs, y receives net->n_out outputs; scratch
// holds at least NN_SCRATCH_MAX doubles. Sums accumulate in double. No allocation; any thread.
void nn_eval(const Net *net, const double *x, double *y, double *scratch);

// the same with the portable kernels only (the reference the vector kernels are tested against)
void nn_eval_portable(const Net *net, const double *x, double *y, double *scratch);

// rows a batch evaluation takes through the whole network at a time (its scratch holds two
// layers of this many rows, so they stay in the cache)
#define NN_BATCH_ROWS 64

// doubles of scratch nn_eval_batch needs for n rows of net (any alignment)
size_t nn_batch_scratch_doubles(const Net *net, size_t n);

// evaluate a finalized net on n rows at once: x holds n rows of net->n_in inputs (row-major),
// y receives n rows of net->n_out outputs; scratch holds nn_batch_scratch_doubles(net, n)
// doubles; x, y and scratch do not overlap. One matrix product per dense layer over each block
// of NN_BATCH_ROWS rows, then its activation over the block. Row r of y is bit for bit what
// nn_eval gives for row r of x (the same kernels, sums in the same order, the same activation
// functions). No allocation; any thread.
void nn_eval_batch(const Net *net, size_t n, const double *x, double *y, double *scratch);

// the same with the portable kernels only: row r bit for bit what nn_eval_portable gives
void nn_eval_batch_portable(const Net *net, size_t n, const double *x, double *y, double *scratch);

// the kernels nn_eval uses on this machine: "avx2-fma" or "portable"
const char *nn_kernel_name(void);
