#include "net.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kernels.h"

const char *const nn_layer_kind_names[NN_LAYER_KIND_COUNT] = {
    [NN_DENSE] = "dense", [NN_AFFINE] = "affine",
    [NN_RELU] = "relu",   [NN_LEAKY_RELU] = "leaky_relu",
    [NN_TANH] = "tanh",   [NN_SIGMOID] = "sigmoid",
    [NN_CLIP] = "clip",
};

__attribute__((format(printf, 3, 4))) static int fail(char *err, size_t n, const char *fmt, ...) {
    if (err != NULL && n > 0) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, n, fmt, ap);
        va_end(ap);
    }
    return -1;
}

Net *nn_create(int n_in) {
    if (n_in < 1 || n_in > NN_WIDTH_MAX) {
        return NULL;
    }
    Net *net = calloc(1, sizeof *net);
    if (net != NULL) {
        net->n_in = net->n_out = net->width = n_in;
    }
    return net;
}

static void layer_free(NnLayer *l) {
    free((void *)l->w);
    free((void *)l->b);
    free((void *)l->a);
    free((void *)l->lo);
    free((void *)l->hi);
}

void nn_free(Net *net) {
    if (net == NULL) {
        return;
    }
    for (int i = 0; i < net->nlayers; i++) {
        layer_free(&net->layers[i]);
    }
    free(net->layers);
    free(net->packed);
    free(net);
}

// a copy of n doubles of src (NULL stays NULL); *bad is set when one is not finite
static double *dup_finite(const double *src, size_t n, bool allow_inf, bool *bad, bool *oom) {
    if (src == NULL) {
        return NULL;
    }
    double *d = malloc(n * sizeof *d);
    if (d == NULL) {
        *oom = true;
        return NULL;
    }
    for (size_t i = 0; i < n; i++) {
        d[i] = src[i];
        if (isnan(src[i]) || (!allow_inf && isinf(src[i]))) {
            *bad = true;
        }
    }
    return d;
}

static const char *layer_label(const NnLayer *l, char *buf, size_t n) {
    if (l->name[0]) {
        snprintf(buf, n, "layer '%s' (%s)", l->name, nn_layer_kind_names[l->kind]);
    } else {
        snprintf(buf, n, "%s layer", nn_layer_kind_names[l->kind]);
    }
    return buf;
}

int nn_push(Net *net, const NnLayer *l, char *err, size_t errsz) {
    char what[128];
    if ((int)l->kind < 0 || l->kind >= NN_LAYER_KIND_COUNT) {
        return fail(err, errsz, "unknown layer kind %d", (int)l->kind);
    }
    layer_label(l, what, sizeof what);
    if (net->final) {
        return fail(err, errsz, "%s: the network is already complete", what);
    }
    if (l->n_in != net->n_out) {
        return fail(err, errsz, "%s: takes %d values, the layer before gives %d", what, l->n_in,
                    net->n_out);
    }
    if (l->n_out < 1 || l->n_out > NN_WIDTH_MAX) {
        return fail(err, errsz, "%s: %d outputs (1 to %d supported)", what, l->n_out, NN_WIDTH_MAX);
    }
    if (l->kind != NN_DENSE && l->n_out != l->n_in) {
        return fail(err, errsz, "%s: an element-wise layer keeps its width (%d in, %d out)", what,
                    l->n_in, l->n_out);
    }
    if ((l->kind == NN_DENSE && l->w == NULL) ||
        (l->kind == NN_AFFINE && (l->a == NULL || l->b == NULL)) ||
        (l->kind == NN_CLIP && (l->lo == NULL || l->hi == NULL))) {
        return fail(err, errsz, "%s: missing its parameters", what);
    }
    if (l->kind == NN_LEAKY_RELU && !isfinite(l->alpha)) {
        return fail(err, errsz, "%s: alpha is not finite", what);
    }
    NnLayer *grown = realloc(net->layers, (size_t)(net->nlayers + 1) * sizeof *grown);
    if (grown == NULL) {
        return fail(err, errsz, "%s: out of memory", what);
    }
    net->layers = grown;
    size_t no = (size_t)l->n_out, nw = (size_t)l->n_out * (size_t)l->n_in;
    bool bad = false, oom = false;
    NnLayer c = *l;
    c.name[sizeof c.name - 1] = '\0';
    c.w = l->kind == NN_DENSE ? dup_finite(l->w, nw, false, &bad, &oom) : NULL;
    c.b = l->kind == NN_DENSE || l->kind == NN_AFFINE ? dup_finite(l->b, no, false, &bad, &oom)
                                                      : NULL;
    c.a = l->kind == NN_AFFINE ? dup_finite(l->a, no, false, &bad, &oom) : NULL;
    c.lo = l->kind == NN_CLIP ? dup_finite(l->lo, no, true, &bad, &oom) : NULL;
    c.hi = l->kind == NN_CLIP ? dup_finite(l->hi, no, true, &bad, &oom) : NULL;
    if (bad || oom) {
        layer_free(&c);
        return fail(err, errsz, "%s: %s", what,
                    oom ? "out of memory" : "a weight is not finite (NaN or Inf)");
    }
    net->layers[net->nlayers++] = c;
    net->n_out = c.n_out;
    if (c.n_out > net->width) {
        net->width = c.n_out;
    }
    return 0;
}

int nn_finalize(Net *net, char *err, size_t errsz) {
    if (net->nlayers == 0) {
        return fail(err, errsz, "the network has no layers");
    }
    if (net->final) {
        return 0;
    }
    // the vector kernels' own copy, when this machine runs them
    bool oom;
    net->packed = nnk_pack(net, &oom);
    if (oom) {
        return fail(err, errsz, "out of memory");
    }
    net->final = true;
    return 0;
}

// --- evaluation --------------------------------------------------------------------------

static void layer_portable(const NnLayer *l, const double *x, double *y) {
    int n = l->n_out;
    switch (l->kind) {
    case NN_DENSE:
        for (int o = 0; o < n; o++) {
            const double *w = l->w + (size_t)o * (size_t)l->n_in;
            double s = l->b != NULL ? l->b[o] : 0.0;
            for (int i = 0; i < l->n_in; i++) {
                s += w[i] * x[i];
            }
            y[o] = s;
        }
        break;
    case NN_AFFINE:
        for (int o = 0; o < n; o++) {
            y[o] = l->a[o] * x[o] + l->b[o];
        }
        break;
    case NN_RELU:
        for (int o = 0; o < n; o++) {
            y[o] = x[o] > 0.0 ? x[o] : 0.0;
        }
        break;
    case NN_LEAKY_RELU:
        for (int o = 0; o < n; o++) {
            y[o] = x[o] >= 0.0 ? x[o] : l->alpha * x[o];
        }
        break;
    case NN_TANH:
        for (int o = 0; o < n; o++) {
            y[o] = tanh(x[o]);
        }
        break;
    case NN_SIGMOID:
        for (int o = 0; o < n; o++) {
            y[o] = 1.0 / (1.0 + exp(-x[o]));
        }
        break;
    case NN_CLIP:
        for (int o = 0; o < n; o++) {
            double v = x[o] < l->lo[o] ? l->lo[o] : x[o];
            y[o] = v > l->hi[o] ? l->hi[o] : v;
        }
        break;
    default:
        break;
    }
}

void nn_eval_portable(const Net *net, const double *x, double *y, double *scratch) {
    const double *in = x;
    double *buf[2] = {scratch, scratch + NN_WIDTH_MAX};
    for (int k = 0; k < net->nlayers; k++) {
        double *out = k == net->nlayers - 1 ? y : buf[k & 1];
        layer_portable(&net->layers[k], in, out);
        in = out;
    }
}

void nn_eval(const Net *net, const double *x, double *y, double *scratch) {
    if (net->packed != NULL) {
        nnk_eval(net->packed, x, y, scratch);
    } else {
        nn_eval_portable(net, x, y, scratch);
    }
}

// --- many rows at once -------------------------------------------------------------------

size_t nn_batch_scratch_doubles(const Net *net, size_t n) {
    size_t chunk = n < NN_BATCH_ROWS ? n : NN_BATCH_ROWS;
    return 2 * chunk * (size_t)net->width;
}

// a dense layer over rows rows of x (n_in apart) into y (n_out apart): four rows at a time,
// each row's sums in layer_portable's order (bias first, then input by input)
static void dense_rows_portable(const NnLayer *l, size_t rows, const double *x, double *y) {
    size_t ni = (size_t)l->n_in, no = (size_t)l->n_out, r = 0;
    for (; r + 4 <= rows; r += 4) {
        const double *x0 = x + r * ni, *x1 = x0 + ni, *x2 = x1 + ni, *x3 = x2 + ni;
        double *y0 = y + r * no;
        for (size_t o = 0; o < no; o++) {
            const double *w = l->w + o * ni;
            double b = l->b != NULL ? l->b[o] : 0.0;
            double s0 = b, s1 = b, s2 = b, s3 = b;
            for (size_t i = 0; i < ni; i++) {
                s0 += w[i] * x0[i];
                s1 += w[i] * x1[i];
                s2 += w[i] * x2[i];
                s3 += w[i] * x3[i];
            }
            y0[o] = s0;
            y0[no + o] = s1;
            y0[2 * no + o] = s2;
            y0[3 * no + o] = s3;
        }
    }
    for (; r < rows; r++) {
        layer_portable(l, x + r * ni, y + r * no);
    }
}

void nn_eval_batch_portable(const Net *net, size_t n, const double *x, double *y, double *scratch) {
    size_t nin = (size_t)net->n_in, nout = (size_t)net->n_out;
    size_t chunk = n < NN_BATCH_ROWS ? n : NN_BATCH_ROWS;
    for (size_t r0 = 0; r0 < n; r0 += NN_BATCH_ROWS) {
        size_t rows = n - r0 < NN_BATCH_ROWS ? n - r0 : NN_BATCH_ROWS;
        const double *in = x + r0 * nin;
        double *buf[2] = {scratch, scratch + chunk * (size_t)net->width};
        for (int k = 0; k < net->nlayers; k++) {
            const NnLayer *l = &net->layers[k];
            double *out = k == net->nlayers - 1 ? y + r0 * nout : buf[k & 1];
            if (l->kind == NN_DENSE) {
                dense_rows_portable(l, rows, in, out);
            } else {
                for (size_t r = 0; r < rows; r++) {
                    layer_portable(l, in + r * (size_t)l->n_in, out + r * (size_t)l->n_out);
                }
            }
            in = out;
        }
    }
}

void nn_layer_rows(const NnLayer *l, size_t rows, const double *x, double *y) {
    if (nnk_vector()) {
        nnk_elementwise_rows(l, rows, x, y);
        return;
    }
    for (size_t r = 0; r < rows; r++) {
        layer_portable(l, x + r * (size_t)l->n_in, y + r * (size_t)l->n_out);
    }
}

void nn_eval_batch(const Net *net, size_t n, const double *x, double *y, double *scratch) {
    if (net->packed != NULL) {
        nnk_eval_rows(net->packed, n, x, y, scratch);
    } else {
        nn_eval_batch_portable(net, n, x, y, scratch);
    }
}

const char *nn_kernel_name(void) {
    return nnk_name();
}
