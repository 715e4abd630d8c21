// The network evaluator: small nets worked out on paper, every builder error, and the vector
// kernels (nn_eval) against the portable ones (nn_eval_portable) at awkward widths and on
// random nets. On a machine without AVX2 and FMA both are the portable kernels.
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../harness.h"
#include "nn/net.h"
#if defined(QT_HAVE_BLAS)
#include "nn/blas.h"
#endif

// a value no kernel writes, to see that nothing lands past the outputs
#define SENTINEL 12345.678

static double scratch[NN_SCRATCH_MAX];

// a fixed-seed generator (xorshift64*), uniform in [lo, hi)
static uint64_t rng_state = 0x9e3779b97f4a7c15u;
static double uniform(double lo, double hi) {
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    uint64_t r = rng_state * 0x2545f4914f6cdd1du;
    return lo + (hi - lo) * (double)(r >> 11) * 0x1p-53;
}

static int push(Net *net, NnLayer l) {
    char err[256];
    int rc = nn_push(net, &l, err, sizeof err);
    if (rc != 0) {
        fprintf(stderr, "  nn_push: %s\n", err);
    }
    return rc;
}

static int finalize(Net *net) {
    char err[256];
    int rc = nn_finalize(net, err, sizeof err);
    if (rc != 0) {
        fprintf(stderr, "  nn_finalize: %s\n", err);
    }
    return rc;
}

// the largest |fast - portable| / max(1, |portable|) over the outputs for input x, or +inf
// when either path wrote past its outputs or changed x
static double fast_vs_portable(const Net *net, const double *x) {
    double xs[NN_WIDTH_MAX], yf[NN_WIDTH_MAX + 1], yp[NN_WIDTH_MAX + 1];
    memcpy(xs, x, (size_t)net->n_in * sizeof *x);
    yf[net->n_out] = yp[net->n_out] = SENTINEL;
    nn_eval(net, xs, yf, scratch);
    nn_eval_portable(net, xs, yp, scratch);
    if (yf[net->n_out] != SENTINEL || yp[net->n_out] != SENTINEL ||
        memcmp(xs, x, (size_t)net->n_in * sizeof *x) != 0) {
        return INFINITY;
    }
    double worst = 0.0;
    for (int o = 0; o < net->n_out; o++) {
        double d = fabs(yf[o] - yp[o]) / fmax(1.0, fabs(yp[o]));
        if (!(d <= worst)) {
            worst = d; // NaN on either side stays
        }
    }
    return worst;
}

// both paths give want[] (to tol) for input x, writing nothing past the outputs
#define ENSURE_OUT(net, x, want, tol)                                                              \
    do {                                                                                           \
        double y_[2][NN_WIDTH_MAX + 1];                                                            \
        for (int p_ = 0; p_ < 2; p_++) {                                                           \
            y_[p_][(net)->n_out] = SENTINEL;                                                       \
            (p_ == 0 ? nn_eval : nn_eval_portable)((net), (x), y_[p_], scratch);                   \
            ENSURE(y_[p_][(net)->n_out] == SENTINEL);                                              \
            for (int o_ = 0; o_ < (net)->n_out; o_++) {                                            \
                ENSURE_NEAR(y_[p_][o_], (want)[o_], (tol));                                        \
            }                                                                                      \
        }                                                                                          \
    } while (0)

static void test_kernel_name(void) {
    const char *k = nn_kernel_name();
    ENSURE(strcmp(k, "avx2-fma") == 0 || strcmp(k, "portable") == 0);
#if defined(__x86_64__) && !defined(QT_NN_PORTABLE_ONLY)
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
        ENSURE_STR(k, "avx2-fma");
    }
#endif
    // a finalized net carries the vector kernels' copy exactly when they run
    Net *net = nn_create(2);
    ENSURE(net != NULL);
    ENSURE(push(net, (NnLayer){.kind = NN_RELU, .n_in = 2, .n_out = 2}) == 0);
    ENSURE(finalize(net) == 0);
    bool packed = net->packed != NULL;
    nn_free(net);
    ENSURE(packed == (strcmp(k, "avx2-fma") == 0));
}

static void test_dense_bias(void) {
    // y = W x + b with W = [1 2; 3 4; -1 0.5], b = [0.5 -1 2], x = [2 -1]
    const double w[] = {1, 2, 3, 4, -1, 0.5}, b[] = {0.5, -1, 2}, x[] = {2, -1};
    const double want[] = {0.5, 1, -0.5}, want_nob[] = {0, 2, -2.5};
    Net *net = nn_create(2), *nob = nn_create(2);
    ENSURE(net != NULL && nob != NULL);
    ENSURE(push(net, (NnLayer){.kind = NN_DENSE, .n_in = 2, .n_out = 3, .w = w, .b = b}) == 0);
    ENSURE(push(nob, (NnLayer){.kind = NN_DENSE, .n_in = 2, .n_out = 3, .w = w}) == 0);
    ENSURE(finalize(net) == 0 && finalize(nob) == 0);
    ENSURE(net->n_in == 2 && net->n_out == 3 && net->width == 3);
    ENSURE_OUT(net, x, want, 0.0);
    ENSURE_OUT(nob, x, want_nob, 0.0);
    nn_free(net);
    nn_free(nob);
}

static void test_affine(void) {
    // y = a .* x + c
    const double a[] = {2, -0.5, 0}, c[] = {1, 1, 3}, x[] = {1, 4, -7}, want[] = {3, -1, 3};
    Net *net = nn_create(3);
    ENSURE(net != NULL);
    ENSURE(push(net, (NnLayer){.kind = NN_AFFINE, .n_in = 3, .n_out = 3, .a = a, .b = c}) == 0);
    ENSURE(finalize(net) == 0);
    ENSURE_OUT(net, x, want, 0.0);
    nn_free(net);
}

static void test_relu_leaky(void) {
    const double x[] = {-2, 0, 3, -0.0, 1e-300};
    const double relu[] = {0, 0, 3, 0, 1e-300}, leaky[] = {-0.2, 0, 3, 0, 1e-300};
    Net *r = nn_create(5), *l = nn_create(5);
    ENSURE(r != NULL && l != NULL);
    ENSURE(push(r, (NnLayer){.kind = NN_RELU, .n_in = 5, .n_out = 5}) == 0);
    ENSURE(push(l, (NnLayer){.kind = NN_LEAKY_RELU, .n_in = 5, .n_out = 5, .alpha = 0.1}) == 0);
    ENSURE(finalize(r) == 0 && finalize(l) == 0);
    ENSURE_OUT(r, x, relu, 0.0);
    ENSURE_OUT(l, x, leaky, 1e-17);
    nn_free(r);
    nn_free(l);
}

static void test_tanh_sigmoid(void) {
    // tanh(ln a) = (a^2 - 1) / (a^2 + 1); sigmoid(ln a) = a / (1 + a)
    const double x[] = {0, log(2), -log(3), 40, -800};
    const double th[] = {0, 0.6, -0.8, 1, -1}, sg[] = {0.5, 2.0 / 3.0, 0.25, 1, 0};
    Net *t = nn_create(5), *s = nn_create(5);
    ENSURE(t != NULL && s != NULL);
    ENSURE(push(t, (NnLayer){.kind = NN_TANH, .n_in = 5, .n_out = 5}) == 0);
    ENSURE(push(s, (NnLayer){.kind = NN_SIGMOID, .n_in = 5, .n_out = 5}) == 0);
    ENSURE(finalize(t) == 0 && finalize(s) == 0);
    ENSURE_OUT(t, x, th, 1e-15);
    ENSURE_OUT(s, x, sg, 1e-15);
    nn_free(t);
    nn_free(s);
}

static void test_clip(void) {
    const double lo[] = {-1, -INFINITY, 0}, hi[] = {1, 2, INFINITY};
    const double x1[] = {-5, -1e300, 7}, want1[] = {-1, -1e300, 7};
    const double x2[] = {0.5, 5, -3}, want2[] = {0.5, 2, 0};
    Net *net = nn_create(3);
    ENSURE(net != NULL);
    ENSURE(push(net, (NnLayer){.kind = NN_CLIP, .n_in = 3, .n_out = 3, .lo = lo, .hi = hi}) == 0);
    ENSURE(finalize(net) == 0);
    ENSURE_OUT(net, x1, want1, 0.0);
    ENSURE_OUT(net, x2, want2, 0.0);
    nn_free(net);
}

static void test_chain(void) {
    // normalise, dense, then each activation the vector kernels fold into a dense layer:
    // x = 3 -> (x - 1) / 2 = 1 -> 2 ln 2 * 1 / 2 = ln 2 -> tanh 0.6 -> 5 * 0.6 - 3 = 0 ->
    // sigmoid 0.5 -> -2 * 0.5 = -1 -> leaky 0.25: -0.25 -> relu 0 -> 0 + 1 = 1 -> relu 1
    const double a[] = {0.5}, c[] = {-0.5}, w1[] = {log(2)}, w2[] = {5}, b2[] = {-3}, w3[] = {-2};
    const double w4[] = {1}, b4[] = {1}, x[] = {3}, want[] = {1};
    Net *net = nn_create(1);
    ENSURE(net != NULL);
    ENSURE(push(net, (NnLayer){.kind = NN_AFFINE, .n_in = 1, .n_out = 1, .a = a, .b = c}) == 0);
    ENSURE(push(net, (NnLayer){.kind = NN_DENSE, .n_in = 1, .n_out = 1, .w = w1}) == 0);
    ENSURE(push(net, (NnLayer){.kind = NN_TANH, .n_in = 1, .n_out = 1}) == 0);
    ENSURE(push(net, (NnLayer){.kind = NN_DENSE, .n_in = 1, .n_out = 1, .w = w2, .b = b2}) == 0);
    ENSURE(push(net, (NnLayer){.kind = NN_SIGMOID, .n_in = 1, .n_out = 1}) == 0);
    ENSURE(push(net, (NnLayer){.kind = NN_DENSE, .n_in = 1, .n_out = 1, .w = w3}) == 0);
    ENSURE(push(net, (NnLayer){.kind = NN_LEAKY_RELU, .n_in = 1, .n_out = 1, .alpha = 0.25}) == 0);
    ENSURE(push(net, (NnLayer){.kind = NN_RELU, .n_in = 1, .n_out = 1}) == 0);
    ENSURE(push(net, (NnLayer){.kind = NN_DENSE, .n_in = 1, .n_out = 1, .w = w4, .b = b4}) == 0);
    ENSURE(push(net, (NnLayer){.kind = NN_RELU, .n_in = 1, .n_out = 1}) == 0);
    ENSURE(finalize(net) == 0);
    ENSURE(net->nlayers == 10);
    ENSURE_OUT(net, x, want, 1e-15);
    nn_free(net);
}

// nn_push on a fresh net of n_in inputs fails with exactly msg and leaves the net as it was
static int push_fails(int n_in, NnLayer l, const char *msg) {
    char err[256] = "";
    Net *net = nn_create(n_in);
    if (net == NULL) {
        return 0;
    }
    int rc = nn_push(net, &l, err, sizeof err);
    bool same = net->nlayers == 0 && net->n_out == n_in && net->width == n_in;
    nn_free(net);
    if (rc != -1 || strcmp(err, msg) != 0 || !same) {
        fprintf(stderr, "  got %d \"%s\", want -1 \"%s\"\n", rc, err, msg);
        return 0;
    }
    return 1;
}

static void test_errors(void) {
    const double w[6] = {1, 2, 3, 4, 5, 6}, one[3] = {1, 1, 1};
    const double nan3[3] = {1, NAN, 1}, inf3[3] = {1, INFINITY, 1};
    ENSURE(nn_create(0) == NULL);
    ENSURE(nn_create(-1) == NULL);
    ENSURE(nn_create(NN_WIDTH_MAX + 1) == NULL);
    ENSURE(push_fails(2, (NnLayer){.kind = (NnLayerKind)99, .n_in = 2, .n_out = 2},
                      "unknown layer kind 99"));
    ENSURE(push_fails(2, (NnLayer){.kind = (NnLayerKind)-1, .n_in = 2, .n_out = 2},
                      "unknown layer kind -1"));
    ENSURE(push_fails(2, (NnLayer){.kind = NN_DENSE, .n_in = 3, .n_out = 2, .w = w},
                      "dense layer: takes 3 values, the layer before gives 2"));
    ENSURE(push_fails(2, (NnLayer){.kind = NN_DENSE, .n_in = 2, .n_out = 0, .w = w},
                      "dense layer: 0 outputs (1 to 1024 supported)"));
    ENSURE(push_fails(2, (NnLayer){.kind = NN_DENSE, .n_in = 2, .n_out = 1025, .w = w},
                      "dense layer: 1025 outputs (1 to 1024 supported)"));
    ENSURE(push_fails(2, (NnLayer){.kind = NN_RELU, .n_in = 2, .n_out = 3},
                      "relu layer: an element-wise layer keeps its width (2 in, 3 out)"));
    ENSURE(push_fails(2, (NnLayer){.kind = NN_DENSE, .n_in = 2, .n_out = 3, .name = "fc1"},
                      "layer 'fc1' (dense): missing its parameters"));
    ENSURE(push_fails(3, (NnLayer){.kind = NN_AFFINE, .n_in = 3, .n_out = 3, .b = one},
                      "affine layer: missing its parameters"));
    ENSURE(push_fails(3, (NnLayer){.kind = NN_AFFINE, .n_in = 3, .n_out = 3, .a = one},
                      "affine layer: missing its parameters"));
    ENSURE(push_fails(3, (NnLayer){.kind = NN_CLIP, .n_in = 3, .n_out = 3, .lo = one},
                      "clip layer: missing its parameters"));
    ENSURE(push_fails(3, (NnLayer){.kind = NN_CLIP, .n_in = 3, .n_out = 3, .hi = one},
                      "clip layer: missing its parameters"));
    ENSURE(push_fails(3, (NnLayer){.kind = NN_LEAKY_RELU, .n_in = 3, .n_out = 3, .alpha = NAN},
                      "leaky_relu layer: alpha is not finite"));
    ENSURE(push_fails(3,
                      (NnLayer){.kind = NN_LEAKY_RELU, .n_in = 3, .n_out = 3, .alpha = -INFINITY},
                      "leaky_relu layer: alpha is not finite"));
    const char *notfinite = "a weight is not finite (NaN or Inf)";
    char msg[128];
    snprintf(msg, sizeof msg, "layer 'fc1' (dense): %s", notfinite);
    ENSURE(push_fails(
        1, (NnLayer){.kind = NN_DENSE, .n_in = 1, .n_out = 3, .w = inf3, .name = "fc1"}, msg));
    snprintf(msg, sizeof msg, "dense layer: %s", notfinite);
    ENSURE(push_fails(1, (NnLayer){.kind = NN_DENSE, .n_in = 1, .n_out = 3, .w = one, .b = nan3},
                      msg));
    snprintf(msg, sizeof msg, "affine layer: %s", notfinite);
    ENSURE(push_fails(3, (NnLayer){.kind = NN_AFFINE, .n_in = 3, .n_out = 3, .a = inf3, .b = one},
                      msg));
    ENSURE(push_fails(3, (NnLayer){.kind = NN_AFFINE, .n_in = 3, .n_out = 3, .a = one, .b = nan3},
                      msg));
    // a clip bound may be infinite, never NaN
    snprintf(msg, sizeof msg, "clip layer: %s", notfinite);
    ENSURE(push_fails(3, (NnLayer){.kind = NN_CLIP, .n_in = 3, .n_out = 3, .lo = nan3, .hi = inf3},
                      msg));
    ENSURE(push_fails(3, (NnLayer){.kind = NN_CLIP, .n_in = 3, .n_out = 3, .lo = one, .hi = nan3},
                      msg));

    // no layers; then a layer after the net is complete
    char err[256] = "";
    Net *net = nn_create(2);
    ENSURE(net != NULL);
    ENSURE(nn_finalize(net, err, sizeof err) == -1);
    ENSURE_STR(err, "the network has no layers");
    ENSURE(!net->final);
    ENSURE(push(net, (NnLayer){.kind = NN_TANH, .n_in = 2, .n_out = 2}) == 0);
    ENSURE(finalize(net) == 0 && net->final);
    ENSURE(finalize(net) == 0);
    NnLayer more = {.kind = NN_SIGMOID, .n_in = 2, .n_out = 2, .name = "late"};
    ENSURE(nn_push(net, &more, err, sizeof err) == -1);
    ENSURE_STR(err, "layer 'late' (sigmoid): the network is already complete");
    ENSURE(net->nlayers == 1);
    // a NULL or empty buffer is fine
    ENSURE(nn_push(net, &more, NULL, 0) == -1);
    nn_free(net);
    nn_free(NULL);
}

static void test_copies(void) {
    // the net keeps its own copy of what was pushed
    double w[] = {2}, b[] = {1}, x[] = {3}, want[] = {7};
    Net *net = nn_create(1);
    ENSURE(net != NULL);
    ENSURE(push(net, (NnLayer){.kind = NN_DENSE, .n_in = 1, .n_out = 1, .w = w, .b = b}) == 0);
    w[0] = b[0] = 100;
    ENSURE(finalize(net) == 0);
    ENSURE_OUT(net, x, want, 0.0);
    nn_free(net);
}

// a random layer of kind k from n_in to n_out (n_out == n_in unless dense), its arrays in buf
static NnLayer random_layer(NnLayerKind k, int n_in, int n_out, double *buf[4]) {
    NnLayer l = {.kind = k, .n_in = n_in, .n_out = k == NN_DENSE ? n_out : n_in};
    int no = l.n_out;
    double scale = 2.0 / sqrt((double)n_in);
    switch (k) {
    case NN_DENSE:
        for (int i = 0; i < no * n_in; i++) {
            buf[0][i] = uniform(-scale, scale);
        }
        for (int o = 0; o < no; o++) {
            buf[1][o] = uniform(-1, 1);
        }
        l.w = buf[0];
        l.b = uniform(0, 1) < 0.8 ? buf[1] : NULL;
        break;
    case NN_AFFINE:
        for (int o = 0; o < no; o++) {
            buf[0][o] = uniform(-2, 2);
            buf[1][o] = uniform(-1, 1);
        }
        l.a = buf[0];
        l.b = buf[1];
        break;
    case NN_CLIP:
        for (int o = 0; o < no; o++) {
            double r = uniform(0, 1);
            buf[2][o] = r < 0.2 ? -INFINITY : uniform(-1.5, 0);
            buf[3][o] = r > 0.8 ? INFINITY : uniform(0, 1.5);
        }
        l.lo = buf[2];
        l.hi = buf[3];
        break;
    case NN_LEAKY_RELU:
        l.alpha = uniform(-0.5, 0.5);
        break;
    default:
        break;
    }
    return l;
}

// a net of the given layer kinds, every dense layer width wide (the last n_out wide), or NULL
static Net *random_net(int n_in, const NnLayerKind *kinds, int n, int width, int n_out) {
    static double w[NN_WIDTH_MAX * NN_WIDTH_MAX], b[NN_WIDTH_MAX], lo[NN_WIDTH_MAX],
        hi[NN_WIDTH_MAX];
    double *buf[4] = {w, b, lo, hi};
    Net *net = nn_create(n_in);
    if (net == NULL) {
        return NULL;
    }
    int last_dense = -1;
    for (int k = 0; k < n; k++) {
        last_dense = kinds[k] == NN_DENSE ? k : last_dense;
    }
    for (int k = 0; k < n; k++) {
        NnLayer l = random_layer(kinds[k], net->n_out, k == last_dense ? n_out : width, buf);
        if (push(net, l) != 0) {
            nn_free(net);
            return NULL;
        }
    }
    if (finalize(net) != 0) {
        nn_free(net);
        return NULL;
    }
    return net;
}

static void random_input(double *x, int n, double r) {
    for (int i = 0; i < n; i++) {
        x[i] = uniform(-r, r);
    }
}

static void test_activation_range(void) {
    // tanh and sigmoid from tiny to overflowing arguments, both signs: the vector kernels
    // within 1e-15 of libm's
    static const NnLayerKind kinds[] = {NN_TANH, NN_SIGMOID};
    double x[64];
    for (int i = 0; i < 64; i++) {
        double m = pow(10.0, -300.0 + 303.0 * i / 63.0); // 1e-300 .. 1e3
        x[i] = i % 2 ? -m : m;
    }
    x[0] = 0.0;
    x[1] = -0.0;
    for (int k = 0; k < 2; k++) {
        Net *net = nn_create(64);
        ENSURE(net != NULL);
        ENSURE(push(net, (NnLayer){.kind = kinds[k], .n_in = 64, .n_out = 64}) == 0);
        ENSURE(finalize(net) == 0);
        double y[64];
        nn_eval(net, x, y, scratch);
        for (int i = 0; i < 64; i++) {
            double want = kinds[k] == NN_TANH ? tanh(x[i]) : 1.0 / (1.0 + exp(-x[i]));
            ENSURE_NEAR(y[i], want, 1e-15);
        }
        nn_free(net);
    }
}

static void test_widths(void) {
    // each kind, and each activation after a dense layer, at widths around whole vectors
    static const int widths[] = {1, 2, 3, 4, 5, 7, 8, 9, 31, 33, 63, 65};
    double x[128];
    for (size_t wi = 0; wi < sizeof widths / sizeof *widths; wi++) {
        int n = widths[wi];
        for (int k = 0; k < NN_LAYER_KIND_COUNT; k++) {
            NnLayerKind one[] = {(NnLayerKind)k}, two[] = {NN_DENSE, (NnLayerKind)k};
            for (int form = 0; form < 2; form++) {
                for (int n_in = 1; n_in <= 65; n_in += 16) {
                    Net *net =
                        form == 0 ? random_net(n, one, 1, n, n) : random_net(n_in, two, 2, n, n);
                    ENSURE(net != NULL);
                    for (int t = 0; t < 4; t++) {
                        random_input(x, net->n_in, 4.0);
                        double d = fast_vs_portable(net, x);
                        if (!(d <= 1e-12)) {
                            fprintf(stderr, "  width %d, %s%s, n_in %d: %.3g\n", n,
                                    form ? "dense + " : "", nn_layer_kind_names[k], net->n_in, d);
                        }
                        ENSURE(d <= 1e-12);
                    }
                    nn_free(net);
                    if (form == 0) {
                        break;
                    }
                }
            }
        }
    }
}

// a random chain of 1 to 8 layers of any kind, widths 1 to 70, 1 to 12 outputs (from rng_state)
static Net *random_chain(void) {
    NnLayerKind kinds[8];
    int n = 1 + (int)uniform(0, 8);
    for (int k = 0; k < n; k++) {
        kinds[k] = uniform(0, 1) < 0.5 ? NN_DENSE : (NnLayerKind)(int)uniform(0, 7);
    }
    int n_in = 1 + (int)uniform(0, 70), width = 1 + (int)uniform(0, 70);
    int n_out = 1 + (int)uniform(0, 12);
    return random_net(n_in, kinds, n, width, n_out);
}

static void test_random_nets(void) {
    // random chains of 1 to 8 layers, widths 1 to 70, fixed seed
    double x[NN_WIDTH_MAX];
    double worst = 0.0;
    rng_state = 0x243f6a8885a308d3u;
    for (int trial = 0; trial < 400; trial++) {
        Net *net = random_chain();
        int n_in = net != NULL ? net->n_in : 0;
        ENSURE(net != NULL);
        for (int t = 0; t < 8; t++) {
            random_input(x, n_in, 3.0);
            double d = fast_vs_portable(net, x);
            ENSURE(d <= 1e-12);
            worst = fmax(worst, d);
        }
        nn_free(net);
    }
    fprintf(stderr, "  worst relative difference %.3g\n", worst);
}

static void test_widest(void) {
    // NN_WIDTH_MAX wide: the scratch suffices and nothing is written past it
    static double big[NN_SCRATCH_MAX + 8];
    double x[NN_WIDTH_MAX], y[NN_WIDTH_MAX], yp[NN_WIDTH_MAX];
    NnLayerKind kinds[] = {NN_AFFINE, NN_DENSE, NN_TANH, NN_DENSE, NN_CLIP};
    Net *net = random_net(NN_WIDTH_MAX, kinds, 5, NN_WIDTH_MAX, NN_WIDTH_MAX);
    ENSURE(net != NULL && net->width == NN_WIDTH_MAX);
    random_input(x, NN_WIDTH_MAX, 1.0);
    for (int i = NN_SCRATCH_MAX; i < NN_SCRATCH_MAX + 8; i++) {
        big[i] = SENTINEL;
    }
    nn_eval(net, x, y, big);
    nn_eval_portable(net, x, yp, big);
    for (int i = NN_SCRATCH_MAX; i < NN_SCRATCH_MAX + 8; i++) {
        ENSURE(big[i] == SENTINEL);
    }
    for (int o = 0; o < NN_WIDTH_MAX; o++) {
        ENSURE_NEAR(y[o], yp[o], 1e-12 * fmax(1.0, fabs(yp[o])));
    }
    nn_free(net);
}

// nn_eval_batch over n rows against nn_eval row by row, and the portable pair likewise: equal
// bit for bit, nothing written past y or the scratch, x unchanged. Returns false on a mismatch.
static bool batch_matches(const Net *net, size_t n, const double *x) {
    size_t ni = (size_t)net->n_in, no = (size_t)net->n_out;
    size_t ns = nn_batch_scratch_doubles(net, n);
    double *xs = malloc(n * ni * sizeof *xs), *y = malloc((n * no + 1) * sizeof *y);
    double *s = malloc((ns + 1) * sizeof *s), row[NN_WIDTH_MAX];
    bool ok = xs != NULL && y != NULL && s != NULL;
    for (int path = 0; ok && path < 2; path++) {
        memcpy(xs, x, n * ni * sizeof *xs);
        y[n * no] = s[ns] = SENTINEL;
        (path == 0 ? nn_eval_batch : nn_eval_batch_portable)(net, n, xs, y, s);
        ok = y[n * no] == SENTINEL && s[ns] == SENTINEL && memcmp(xs, x, n * ni * sizeof *xs) == 0;
        for (size_t r = 0; ok && r < n; r++) {
            (path == 0 ? nn_eval : nn_eval_portable)(net, x + r * ni, row, scratch);
            if (memcmp(row, y + r * no, no * sizeof *row) != 0) {
                fprintf(stderr, "  %s: row %zu of %zu differs\n",
                        path == 0 ? "nn_eval_batch" : "nn_eval_batch_portable", r, n);
                ok = false;
            }
        }
    }
    free(xs);
    free(y);
    free(s);
    return ok;
}

static void test_batch(void) {
    // random chains as test_random_nets', over row counts around the micro-kernels' 1 to 3
    // rows and the NN_BATCH_ROWS blocks: every row bit for bit its single evaluation
    static const size_t counts[] = {1, 2, 3, 4, 5, 7, 37, NN_BATCH_ROWS, NN_BATCH_ROWS + 1, 131};
    size_t nc = sizeof counts / sizeof *counts;
    double *x = malloc(131 * 70 * sizeof *x);
    ENSURE(x != NULL);
    rng_state = 0x13198a2e03707344u;
    for (int trial = 0; trial < 120; trial++) {
        Net *net = random_chain();
        int n_in = net != NULL ? net->n_in : 0;
        ENSURE(net != NULL);
        size_t rows = counts[trial % nc];
        random_input(x, (int)rows * n_in, 3.0);
        bool ok = batch_matches(net, rows, x);
        nn_free(net);
        if (!ok) {
            free(x);
        }
        ENSURE(ok);
    }
    // the bench's shape, 10-64-64-5 tanh, on every count
    NnLayerKind mlp[] = {NN_DENSE, NN_TANH, NN_DENSE, NN_TANH, NN_DENSE};
    Net *net = random_net(10, mlp, 5, 64, 5);
    ENSURE(net != NULL);
    bool ok = true;
    for (size_t c = 0; c < nc; c++) {
        random_input(x, (int)counts[c] * 10, 2.0);
        ok = ok && batch_matches(net, counts[c], x);
    }
    nn_free(net);
    free(x);
    ENSURE(ok);
}

static void test_batch_blas(void) {
#if defined(QT_HAVE_BLAS)
    // OpenBLAS's sums in its own order: every row within 1e-12 of max(1, |y|) of nn_eval's,
    // nothing written past y or the scratch, x unchanged
    fprintf(stderr, "  %s\n", nn_blas_name());
    double worst = 0.0;
    rng_state = 0xa4093822299f31d0u;
    for (int trial = 0; trial < 120; trial++) {
        Net *net = random_chain();
        int n_in = net != NULL ? net->n_in : 0;
        ENSURE(net != NULL);
        size_t rows = 1 + (size_t)uniform(0, 140), ni = (size_t)n_in, no = (size_t)net->n_out;
        size_t ns = nn_blas_scratch_doubles(net, rows);
        double *x = malloc(rows * ni * sizeof *x), *xs = malloc(rows * ni * sizeof *xs);
        double *y = malloc((rows * no + 1) * sizeof *y), *s = malloc((ns + 1) * sizeof *s);
        ENSURE(x != NULL && xs != NULL && y != NULL && s != NULL);
        random_input(x, (int)(rows * ni), 3.0);
        memcpy(xs, x, rows * ni * sizeof *x);
        y[rows * no] = s[ns] = SENTINEL;
        nn_eval_batch_blas(net, rows, xs, y, s);
        bool ok = y[rows * no] == SENTINEL && s[ns] == SENTINEL &&
                  memcmp(xs, x, rows * ni * sizeof *x) == 0;
        double d = 0.0, row[NN_WIDTH_MAX];
        for (size_t r = 0; r < rows; r++) {
            nn_eval(net, x + r * ni, row, scratch);
            for (size_t o = 0; o < no; o++) {
                double e = fabs(y[r * no + o] - row[o]) / fmax(1.0, fabs(row[o]));
                d = e <= d ? d : e; // NaN stays
            }
        }
        worst = fmax(worst, d);
        free(x);
        free(xs);
        free(y);
        free(s);
        nn_free(net);
        ENSURE(ok);
        ENSURE(d <= 1e-12);
    }
    fprintf(stderr, "  worst relative difference %.3g\n", worst);
#else
    SKIP("this build has no OpenBLAS (-Dblas)");
#endif
}

// threads evaluating one net at once each get the single-thread answer
typedef struct {
    const Net *net;
    const double *x, *want;
    int ok;
} Job;

static void *eval_many(void *arg) {
    Job *j = arg;
    double s[NN_SCRATCH_MAX], y[16];
    j->ok = 1;
    for (int r = 0; r < 2000; r++) {
        nn_eval(j->net, j->x, y, s);
        if (memcmp(y, j->want, (size_t)j->net->n_out * sizeof *y) != 0) {
            j->ok = 0;
        }
    }
    return NULL;
}

static void test_threads(void) {
    NnLayerKind kinds[] = {NN_DENSE, NN_TANH, NN_DENSE, NN_SIGMOID, NN_DENSE};
    Net *net = random_net(10, kinds, 5, 32, 5);
    ENSURE(net != NULL);
    double x[10], want[16];
    random_input(x, 10, 1.0);
    nn_eval(net, x, want, scratch);
    Job jobs[4];
    pthread_t th[4];
    for (int t = 0; t < 4; t++) {
        jobs[t] = (Job){.net = net, .x = x, .want = want};
        ENSURE(pthread_create(&th[t], NULL, eval_many, &jobs[t]) == 0);
    }
    for (int t = 0; t < 4; t++) {
        pthread_join(th[t], NULL);
    }
    for (int t = 0; t < 4; t++) {
        ENSURE(jobs[t].ok);
    }
    nn_free(net);
}

static const TestCase cases[] = {
    {"kernel_name", test_kernel_name},
    {"dense_bias", test_dense_bias},
    {"affine", test_affine},
    {"relu_leaky", test_relu_leaky},
    {"tanh_sigmoid", test_tanh_sigmoid},
    {"clip", test_clip},
    {"chain", test_chain},
    {"activation_range", test_activation_range},
    {"errors", test_errors},
    {"copies", test_copies},
    {"widths", test_widths},
    {"random_nets", test_random_nets},
    {"widest", test_widest},
    {"threads", test_threads},
    {"batch", test_batch},
    {"batch_blas", test_batch_blas},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
