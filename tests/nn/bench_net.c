// bench_net [CALLS [MODEL.onnx]]: nanoseconds per evaluation of a 10-64-64-5 MLP (tanh, then
// ReLU, random weights from a fixed seed) with nn_eval and nn_eval_portable, the best of several
// repeats. Each call's input depends on the last call's output, as a controller's does, so the
// figure is the latency of one evaluation.
// Then the batch: nanoseconds per row over batches of 1 to 1024 independent rows (flights) for
// nn_eval in a loop, nn_eval_batch (and its portable kernels) and OpenBLAS (-Dblas), alternated
// in each repeat, the best of several; and what a network every 20 steps costs per flight-step.
// MODEL (controllers/mlp_bench.onnx from meson's benchmark) is timed too when this build reads
// ONNX files.
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "nn/net.h"
#if defined(QT_HAVE_BLAS)
#include "nn/blas.h"
#endif
#if defined(QT_HAVE_NN_LOAD)
#include "nn/load.h"
#endif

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

// --- the batch -----------------------------------------------------------------------------

// the evaluations of the batch bench: 0 nn_eval row by row, 1 nn_eval_batch, 2 its portable
// kernels, 3 OpenBLAS
#define NPATHS 4
static const char *const path_names[NPATHS] = {"nn_eval loop", "nn_eval_batch", "batch portable",
                                               "OpenBLAS"};

// the network runs every this many steps of a flight
#define NET_EVERY 20

// repeats of each batch timing (each repeat runs every path once)
#define BATCH_REPEATS 15

static void run_path(int path, const Net *net, size_t n, const double *x, double *y, double *s) {
    size_t ni = (size_t)net->n_in, no = (size_t)net->n_out;
    switch (path) {
    case 0:
        for (size_t r = 0; r < n; r++) {
            nn_eval(net, x + r * ni, y + r * no, s);
        }
        break;
    case 1:
        nn_eval_batch(net, n, x, y, s);
        break;
    case 2:
        nn_eval_batch_portable(net, n, x, y, s);
        break;
    default:
#if defined(QT_HAVE_BLAS)
        nn_eval_batch_blas(net, n, x, y, s);
#endif
        break;
    }
}

// best ns per row of each path over batches of n rows, rows_total rows per timing, the paths
// alternated within each repeat
static void time_batch(const Net *net, size_t n, long rows_total, double best[NPATHS]) {
    size_t ni = (size_t)net->n_in, no = (size_t)net->n_out;
    size_t ns = nn_batch_scratch_doubles(net, n);
#if defined(QT_HAVE_BLAS)
    ns = nn_blas_scratch_doubles(net, n) > ns ? nn_blas_scratch_doubles(net, n) : ns;
#endif
    ns = ns > NN_SCRATCH_MAX ? ns : NN_SCRATCH_MAX;
    double *x = aligned_alloc(64, (n * ni * sizeof *x + 63) / 64 * 64);
    double *y = aligned_alloc(64, (n * no * sizeof *y + 63) / 64 * 64);
    double *s = aligned_alloc(64, (ns * sizeof *s + 63) / 64 * 64);
    if (x == NULL || y == NULL || s == NULL) {
        fprintf(stderr, "bench_net: out of memory\n");
        exit(1);
    }
    for (size_t i = 0; i < n * ni; i++) {
        x[i] = uniform(-1.0, 1.0);
    }
    long calls = rows_total / (long)n > 0 ? rows_total / (long)n : 1;
    for (int p = 0; p < NPATHS; p++) {
        best[p] = INFINITY;
    }
    for (int r = 0; r < BATCH_REPEATS; r++) {
        for (int p = 0; p < NPATHS; p++) {
#if !defined(QT_HAVE_BLAS)
            if (p == 3) {
                continue;
            }
#endif
            double t0 = now();
            for (long c = 0; c < calls; c++) {
                run_path(p, net, n, x, y, s);
                x[(size_t)c % (n * ni)] += 1e-3 * y[(size_t)c % (n * no)]; // keep it live
            }
            double ns_row = (now() - t0) * 1e9 / ((double)calls * (double)n);
            best[p] = ns_row < best[p] ? ns_row : best[p];
        }
    }
    free(x);
    free(y);
    free(s);
}

static void bench_batch(const char *label, const Net *net, long rows_total) {
    static const size_t counts[] = {1, 4, 16, 64, 256, 1024};
    printf("\n%s: ns per row (best of %d, paths alternated; %ld rows per timing)\n", label,
           BATCH_REPEATS, rows_total);
    printf("  rows  %14s %14s %14s %14s   batch/loop  net per flight-step (1 in %d)\n",
           path_names[0], path_names[1], path_names[2], path_names[3], NET_EVERY);
    for (size_t k = 0; k < sizeof counts / sizeof *counts; k++) {
        double b[NPATHS];
        time_batch(net, counts[k], rows_total, b);
        double fastest = fmin(b[1], b[3]);
        printf("  %4zu  %14.1f %14.1f %14.1f %14.1f   %10.2f  %.1f ns: %.0f M flight-steps/s\n",
               counts[k], b[0], b[1], b[2], b[3], b[0] / b[1], fastest / NET_EVERY,
               1e3 * NET_EVERY / fastest);
    }
}

int main(int argc, char **argv) {
    long calls = argc > 1 ? atol(argv[1]) : 20000;
    if (calls < 1) {
        fprintf(stderr, "usage: bench_net [CALLS [MODEL.onnx]]\n");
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
#if defined(QT_HAVE_BLAS)
    printf("\nOpenBLAS: %s\n", nn_blas_name());
#else
    printf("\nOpenBLAS: not in this build (-Dblas)\n");
#endif
    long rows_total = calls;
    for (int k = 0; k < 2; k++) {
        Net *net = mlp(acts[k]);
        if (net == NULL) {
            return 1;
        }
        char label[64];
        snprintf(label, sizeof label, "10-64-64-5 %s (random weights)",
                 nn_layer_kind_names[acts[k]]);
        bench_batch(label, net, rows_total);
        nn_free(net);
    }
#if defined(QT_HAVE_NN_LOAD)
    if (argc > 2) {
        char err[512];
        NnFileInfo info;
        Net *net = nn_load(argv[2], &info, err, sizeof err);
        if (net == NULL) {
            fprintf(stderr, "bench_net: %s\n", err);
            return 1;
        }
        bench_batch(argv[2], net, rows_total);
        nn_free(net);
    }
#endif
    return 0;
}
