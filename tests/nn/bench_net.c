// bench_net [CALLS]: nanoseconds per evaluation of a 10-64-64-5 MLP (tanh, then ReLU, random
// weights from a fixed seed) with nn_eval and nn_eval_portable, the best of several repeats.
// Each call's input depends on the last call's output, as a controller's does, so the figure
// is the latency of one evaluation.
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "nn/net.h"

#define REPEATS 30

static uint64_t rng_state = 0x9e3779b97f4a7c15u;
static double uniform(double lo, double hi) {
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    uint64_t r = rng_state * 0x2545f4914f6cdd1du;
    return lo + (hi - lo) * (double)(r >> 11) * 0x1p-53;
}

// dense n_in -> n_out with weights uniform within +-1/sqrt(n_in), then act (NN_DENSE: none)
static int dense(Net *net, int n_in, int n_out, NnLayerKind act) {
    static double w[64 * 64], b[64];
    char err[256];
    double s = 1.0 / sqrt((double)n_in);
    for (int i = 0; i < n_in * n_out; i++) {
        w[i] = uniform(-s, s);
    }
    for (int o = 0; o < n_out; o++) {
        b[o] = uniform(-0.1, 0.1);
    }
    NnLayer l = {.kind = NN_DENSE, .n_in = n_in, .n_out = n_out, .w = w, .b = b};
    NnLayer a = {.kind = act, .n_in = n_out, .n_out = n_out};
    if (nn_push(net, &l, err, sizeof err) != 0 ||
        (act != NN_DENSE && nn_push(net, &a, err, sizeof err) != 0)) {
        fprintf(stderr, "bench_net: %s\n", err);
        return -1;
    }
    return 0;
}

static Net *mlp(NnLayerKind act) {
    char err[256];
    Net *net = nn_create(10);
    if (net == NULL || dense(net, 10, 64, act) != 0 || dense(net, 64, 64, act) != 0 ||
        dense(net, 64, 5, NN_DENSE) != 0 || nn_finalize(net, err, sizeof err) != 0) {
        nn_free(net);
        return NULL;
    }
    return net;
}

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

typedef void (*EvalFn)(const Net *, const double *, double *, double *);

// the best over REPEATS of the mean nanoseconds per call over calls chained calls
static double time_eval(const Net *net, EvalFn eval, long calls) {
    static double scratch[NN_SCRATCH_MAX];
    double x[10], y[5], best = INFINITY;
    for (int r = 0; r < REPEATS; r++) {
        for (int i = 0; i < 10; i++) {
            x[i] = 0.1 * (i - 5);
        }
        double t0 = now();
        for (long c = 0; c < calls; c++) {
            eval(net, x, y, scratch);
            x[c % 10] = 0.5 * y[c % 5];
        }
        double ns = (now() - t0) * 1e9 / (double)calls;
        best = ns < best ? ns : best;
    }
    return best;
}

int main(int argc, char **argv) {
    long calls = argc > 1 ? atol(argv[1]) : 20000;
    if (calls < 1) {
        fprintf(stderr, "usage: bench_net [CALLS]\n");
        return 2;
    }
    printf("kernels: %s; best of %d repeats of %ld calls\n", nn_kernel_name(), REPEATS, calls);
    const NnLayerKind acts[] = {NN_TANH, NN_RELU};
    for (int k = 0; k < 2; k++) {
        Net *net = mlp(acts[k]);
        if (net == NULL) {
            return 1;
        }
        double fast = time_eval(net, nn_eval, calls);
        double portable = time_eval(net, nn_eval_portable, calls);
        printf("10-64-64-5 %-4s  nn_eval %7.1f ns  nn_eval_portable %7.1f ns  ratio %.2f\n",
               nn_layer_kind_names[acts[k]], fast, portable, portable / fast);
        nn_free(net);
    }
    return 0;
}
