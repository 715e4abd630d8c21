// ONNX models through protobuf-c (onnx.pb-c.h is generated at build time from the onnx.proto
// Debian ships), turned into the chain of layers of a Net: the graph must be one chain of nodes
// on the one dynamic value that starts at the graph's input, every other operand a constant
// (an initializer or a Constant node's tensor).
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <protobuf-c/protobuf-c.h>

#include "formats.h"
#include "onnx.pb-c.h"

#define RANK_MAX  8
#define IR_MIN    3
#define IR_MAX    8
#define OPSET_MIN 6
#define OPSET_MAX 17
// the most nodes (and initializers) a graph may have: far more than a controller needs
#define NODES_MAX 4096
// the most elements one constant tensor may have
#define TENSOR_MAX ((size_t)1 << 22)

static const char supported_ops[] =
    "Add, BatchNormalization, Clip, Constant, Conv, Div, Dropout, Flatten, Gemm, Identity, "
    "LeakyRelu, MatMul, Mul, Relu, Reshape, Sigmoid, Sub, Tanh";

// a constant: an initializer (parsed when first used) or a Constant node's value
typedef struct {
    const char *name;
    const Onnx__TensorProto *t; // where the values come from (NULL once synthesised)
    bool parsed;
    int rank;
    int64_t dims[RANK_MAX];
    size_t n;
    double *v; // owned, n values
} Const;

// the conversion under way
typedef struct {
    const char *file;
    char *err;
    size_t errsz;
    long opset;
    Const *consts;
    size_t nconsts, capconsts;
    // the dynamic value: its name and shape
    const char *cur;
    int n_in; // the graph input's width
    int rank;
    int64_t dims[RANK_MAX];
    size_t n;
    // dynamic values already consumed by a node
    const char **dead;
    size_t ndead, capdead;
    // the layers made so far (their arrays owned here)
    NnLayer *layers;
    int nlayers, caplayers;
    // the node being converted, for messages ("" outside nodes)
    char where[200];
    char lname[64];
} Conv;

static const char *str(const char *s) {
    return s != NULL ? s : "";
}

// one line "FILE: [node 'N' (Op): ]message" into the error buffer; returns false
__attribute__((format(printf, 2, 3))) static bool cfail(Conv *c, const char *fmt, ...) {
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    nn_fail(c->err, c->errsz, "%s: %s%s", c->file, c->where, msg);
    return false;
}

// "[1,3,4]" for messages
static const char *shape_str(const int64_t *dims, int rank, char *buf, size_t n) {
    size_t k = (size_t)snprintf(buf, n, "[");
    for (int i = 0; i < rank && k < n; i++) {
        k += (size_t)snprintf(buf + k, n - k, "%s%lld", i ? "," : "", (long long)dims[i]);
    }
    if (k < n) {
        snprintf(buf + k, n - k, "]");
    }
    return buf;
}

static bool name_eq(const char *a, const char *b) {
    return strcmp(str(a), str(b)) == 0;
}

static Const *find_const(Conv *c, const char *name) {
    for (size_t i = c->nconsts; i-- > 0;) {
        if (name_eq(c->consts[i].name, name)) {
            return &c->consts[i];
        }
    }
    return NULL;
}

static bool is_dead(const Conv *c, const char *name) {
    for (size_t i = 0; i < c->ndead; i++) {
        if (name_eq(c->dead[i], name)) {
            return true;
        }
    }
    return false;
}

static Const *add_const(Conv *c, const char *name) {
    if (c->nconsts == c->capconsts) {
        size_t cap = c->capconsts ? 2 * c->capconsts : 16;
        Const *nc = realloc(c->consts, cap * sizeof *nc);
        if (nc == NULL) {
            cfail(c, "out of memory");
            return NULL;
        }
        c->consts = nc;
        c->capconsts = cap;
    }
    Const *k = &c->consts[c->nconsts++];
    memset(k, 0, sizeof *k);
    k->name = name;
    return k;
}

static uint64_t le_bytes(const uint8_t *p, int n) {
    uint64_t v = 0;
    for (int i = n - 1; i >= 0; i--) {
        v = v << 8 | p[i];
    }
    return v;
}

// the values of tensor t into k (shape and doubles)
static bool parse_tensor(Conv *c, const Onnx__TensorProto *t, const char *tname, Const *k) {
    k->parsed = true;
    if (t->has_data_location && t->data_location == ONNX__TENSOR_PROTO__DATA_LOCATION__EXTERNAL) {
        return cfail(c, "tensor '%s': external data is not supported", tname);
    }
    if (t->n_dims > RANK_MAX) {
        return cfail(c, "tensor '%s': rank %zu is more than %d", tname, t->n_dims, RANK_MAX);
    }
    size_t n = 1;
    k->rank = (int)t->n_dims;
    for (size_t i = 0; i < t->n_dims; i++) {
        if (t->dims[i] < 0 || (t->dims[i] > 0 && n > TENSOR_MAX / (size_t)t->dims[i])) {
            return cfail(c, "tensor '%s': bad or too large dimensions", tname);
        }
        k->dims[i] = t->dims[i];
        n *= (size_t)t->dims[i];
    }
    k->n = n;
    k->v = malloc(sizeof(double) * (n ? n : 1));
    if (k->v == NULL) {
        return cfail(c, "out of memory");
    }
    int type = t->has_data_type ? (int)t->data_type : 0;
    int size = type == ONNX__TENSOR_PROTO__DATA_TYPE__FLOAT    ? 4
               : type == ONNX__TENSOR_PROTO__DATA_TYPE__DOUBLE ? 8
               : type == ONNX__TENSOR_PROTO__DATA_TYPE__INT64  ? 8
               : type == ONNX__TENSOR_PROTO__DATA_TYPE__INT32  ? 4
               : type == ONNX__TENSOR_PROTO__DATA_TYPE__BOOL   ? 1
                                                               : 0;
    if (size == 0) {
        return cfail(
            c, "tensor '%s': data type %d is not supported (float, double, int64, int32, bool)",
            tname, type);
    }
    if (t->has_raw_data) {
        if (t->raw_data.len != n * (size_t)size) {
            return cfail(c, "tensor '%s': raw data holds %zu bytes, its shape needs %zu", tname,
                         t->raw_data.len, n * (size_t)size);
        }
        const uint8_t *p = t->raw_data.data;
        for (size_t i = 0; i < n; i++) {
            uint64_t u = le_bytes(p + i * (size_t)size, size);
            if (type == ONNX__TENSOR_PROTO__DATA_TYPE__FLOAT) {
                uint32_t u32 = (uint32_t)u;
                float f;
                memcpy(&f, &u32, sizeof f);
                k->v[i] = f;
            } else if (type == ONNX__TENSOR_PROTO__DATA_TYPE__DOUBLE) {
                double d;
                memcpy(&d, &u, sizeof d);
                k->v[i] = d;
            } else if (type == ONNX__TENSOR_PROTO__DATA_TYPE__INT64) {
                k->v[i] = (double)(int64_t)u;
            } else if (size == 4) {
                k->v[i] = (double)(int32_t)(uint32_t)u;
            } else {
                k->v[i] = (double)(u != 0);
            }
        }
        return true;
    }
    size_t have = type == ONNX__TENSOR_PROTO__DATA_TYPE__FLOAT    ? t->n_float_data
                  : type == ONNX__TENSOR_PROTO__DATA_TYPE__DOUBLE ? t->n_double_data
                  : type == ONNX__TENSOR_PROTO__DATA_TYPE__INT64  ? t->n_int64_data
                                                                  : t->n_int32_data; // int32, bool
    if (have != n) {
        return cfail(c, "tensor '%s': holds %zu values, its shape needs %zu", tname, have, n);
    }
    for (size_t i = 0; i < n; i++) {
        k->v[i] = type == ONNX__TENSOR_PROTO__DATA_TYPE__FLOAT    ? (double)t->float_data[i]
                  : type == ONNX__TENSOR_PROTO__DATA_TYPE__DOUBLE ? t->double_data[i]
                  : type == ONNX__TENSOR_PROTO__DATA_TYPE__INT64  ? (double)t->int64_data[i]
                                                                  : (double)t->int32_data[i];
    }
    return true;
}

// the constant called name with its values (parsed now if need be), or NULL after a message
static Const *get_const(Conv *c, const char *name) {
    Const *k = find_const(c, name);
    if (k == NULL) {
        cfail(c, "'%s' is not a constant", str(name));
        return NULL;
    }
    if (!k->parsed && !parse_tensor(c, k->t, str(name), k)) {
        return NULL;
    }
    return k;
}

// every value of k finite (infinities allowed when allow_inf; NaN never)
static bool check_finite(Conv *c, const Const *k, bool allow_inf) {
    for (size_t i = 0; i < k->n; i++) {
        if (isnan(k->v[i]) || (!allow_inf && isinf(k->v[i]))) {
            return cfail(c, "tensor '%s': element %zu is not finite (%g)", str(k->name), i,
                         k->v[i]);
        }
    }
    return true;
}

static const Onnx__AttributeProto *attr(const Onnx__NodeProto *nd, const char *name) {
    for (size_t i = 0; i < nd->n_attribute; i++) {
        if (name_eq(nd->attribute[i]->name, name)) {
            return nd->attribute[i];
        }
    }
    return NULL;
}

static long long attr_int(const Onnx__NodeProto *nd, const char *name, long long dflt) {
    const Onnx__AttributeProto *a = attr(nd, name);
    return a != NULL && a->has_i ? (long long)a->i : dflt;
}

static double attr_float(const Onnx__NodeProto *nd, const char *name, double dflt) {
    const Onnx__AttributeProto *a = attr(nd, name);
    return a != NULL && a->has_f ? (double)a->f : dflt;
}

// append a layer of the given kind on the current width n_out; the arrays become the Conv's
static bool add_layer(Conv *c, NnLayerKind kind, int n_in, int n_out, double *w, double *b,
                      double *a, double *lo, double *hi, double alpha) {
    // a pure offset after a dense layer goes into its bias
    if (kind == NN_AFFINE && c->nlayers > 0 && c->layers[c->nlayers - 1].kind == NN_DENSE) {
        bool ones = true;
        for (int i = 0; i < n_out; i++) {
            ones = ones && a[i] == 1.0;
        }
        NnLayer *d = &c->layers[c->nlayers - 1];
        if (ones) {
            double *db = (double *)d->b;
            if (db == NULL) {
                d->b = b;
                b = NULL;
            } else {
                for (int i = 0; i < n_out; i++) {
                    db[i] += b[i];
                }
            }
            free(a);
            free(b);
            return true;
        }
    }
    if (c->nlayers == c->caplayers) {
        int cap = c->caplayers ? 2 * c->caplayers : 16;
        NnLayer *nl = realloc(c->layers, (size_t)cap * sizeof *nl);
        if (nl == NULL) {
            free(w), free(b), free(a), free(lo), free(hi);
            return cfail(c, "out of memory");
        }
        c->layers = nl;
        c->caplayers = cap;
    }
    NnLayer *l = &c->layers[c->nlayers++];
    *l = (NnLayer){.kind = kind,
                   .n_in = n_in,
                   .n_out = n_out,
                   .w = w,
                   .b = b,
                   .a = a,
                   .lo = lo,
                   .hi = hi,
                   .alpha = alpha};
    snprintf(l->name, sizeof l->name, "%s", c->lname);
    return true;
}

static double *dalloc(Conv *c, size_t n) {
    double *p = calloc(n ? n : 1, sizeof(double));
    if (p == NULL) {
        cfail(c, "out of memory");
    }
    return p;
}

// the value's width after a layer that makes n values: within the Net's limit
static bool check_width(Conv *c, size_t n) {
    if (n < 1 || n > NN_WIDTH_MAX) {
        return cfail(c, "makes %zu values (a layer may have 1 to %d)", n, NN_WIDTH_MAX);
    }
    return true;
}

// the values of k broadcast to the dynamic value's shape into a new array of c->n doubles
static double *broadcast(Conv *c, const Const *k) {
    char s1[96], s2[96];
    int r = c->rank > k->rank ? c->rank : k->rank;
    int64_t xd[RANK_MAX], kd[RANK_MAX];
    for (int i = 0; i < r; i++) {
        int xi = i - (r - c->rank), ki = i - (r - k->rank);
        xd[i] = xi >= 0 ? c->dims[xi] : 1;
        kd[i] = ki >= 0 ? k->dims[ki] : 1;
        if (kd[i] != 1 && kd[i] != xd[i]) {
            cfail(c, "constant '%s' of shape %s does not broadcast to the value's shape %s",
                  str(k->name), shape_str(k->dims, k->rank, s1, sizeof s1),
                  shape_str(c->dims, c->rank, s2, sizeof s2));
            return NULL;
        }
    }
    double *v = dalloc(c, c->n);
    if (v == NULL) {
        return NULL;
    }
    for (size_t e = 0; e < c->n; e++) {
        // e's multi-index in the value, then the constant's flat index
        size_t rem = e, ki = 0, stride = 1;
        for (int i = r - 1; i >= 0; i--) {
            size_t idx = (size_t)(rem % (size_t)xd[i]);
            rem /= (size_t)xd[i];
            if (kd[i] != 1) {
                ki += idx * stride;
            }
            stride *= (size_t)kd[i];
        }
        v[e] = k->v[ki];
    }
    // a constant of higher rank gives the result its rank (leading ones)
    if (r > c->rank) {
        memcpy(c->dims, xd, sizeof(int64_t) * (size_t)r);
        c->rank = r;
    }
    return v;
}

// the product of dims[from..to)
static size_t prod(const int64_t *dims, int from, int to) {
    size_t p = 1;
    for (int i = from; i < to; i++) {
        p *= (size_t)dims[i];
    }
    return p;
}

// leading dimensions (all but the last `keep`) are all 1: one row
static bool one_row(const Conv *c, int keep) {
    return prod(c->dims, 0, c->rank - keep) == 1;
}

static bool op_gemm(Conv *c, const Onnx__NodeProto *nd, int dyn) {
    char s1[96];
    if (dyn != 0) {
        return cfail(c, "the network's value must be input A (the first)");
    }
    if (nd->n_input < 2) {
        return cfail(c, "needs inputs A and B");
    }
    if (attr_int(nd, "transA", 0) != 0) {
        return cfail(c, "transA must be 0 (the network's value is one row)");
    }
    // one row: [K], [1,K], or (as MATLAB's exporter writes) an image [1,C,H,W] taken flat
    if (c->rank > 1 && c->dims[0] != 1) {
        return cfail(c, "input A of shape %s is not one row",
                     shape_str(c->dims, c->rank, s1, sizeof s1));
    }
    int transb = attr_int(nd, "transB", 0) != 0;
    double alpha = attr_float(nd, "alpha", 1.0), beta = attr_float(nd, "beta", 1.0);
    Const *B = get_const(c, nd->input[1]);
    if (B == NULL || !check_finite(c, B, false)) {
        return false;
    }
    size_t K = c->n;
    if (B->rank != 2 || (size_t)B->dims[transb ? 1 : 0] != K) {
        return cfail(c, "B of shape %s does not take %zu inputs%s",
                     shape_str(B->dims, B->rank, s1, sizeof s1), K, transb ? " (transB=1)" : "");
    }
    size_t N = (size_t)B->dims[transb ? 0 : 1];
    if (!check_width(c, N)) {
        return false;
    }
    double *w = dalloc(c, N * K), *b = NULL;
    if (w == NULL) {
        return false;
    }
    for (size_t j = 0; j < N; j++) {
        for (size_t i = 0; i < K; i++) {
            double x = transb ? B->v[j * K + i] : B->v[i * N + j];
            w[j * K + i] = alpha == 1.0 ? x : alpha * x;
        }
    }
    if (nd->n_input > 2 && str(nd->input[2])[0] != '\0') {
        Const *C = get_const(c, nd->input[2]);
        if (C == NULL || !check_finite(c, C, false)) {
            free(w);
            return false;
        }
        bool ok = C->rank <= 2 &&
                  (C->rank < 1 || C->dims[C->rank - 1] == 1 || (size_t)C->dims[C->rank - 1] == N);
        ok = ok && (C->rank < 2 || C->dims[0] == 1);
        if (!ok) {
            free(w);
            return cfail(c, "C of shape %s does not broadcast to [1,%zu]",
                         shape_str(C->dims, C->rank, s1, sizeof s1), N);
        }
        b = dalloc(c, N);
        if (b == NULL) {
            free(w);
            return false;
        }
        for (size_t j = 0; j < N; j++) {
            double x = C->v[C->n == 1 ? 0 : j];
            b[j] = beta == 1.0 ? x : beta * x;
        }
    }
    if (!add_layer(c, NN_DENSE, (int)K, (int)N, w, b, NULL, NULL, NULL, 0)) {
        return false;
    }
    c->rank = 2;
    c->dims[0] = 1;
    c->dims[1] = (int64_t)N;
    c->n = N;
    return true;
}

static bool op_matmul(Conv *c, const Onnx__NodeProto *nd, int dyn) {
    char s1[96], s2[96];
    if (nd->n_input != 2) {
        return cfail(c, "needs two inputs");
    }
    Const *W = get_const(c, nd->input[1 - dyn]);
    if (W == NULL || !check_finite(c, W, false)) {
        return false;
    }
    size_t K = c->n, N;
    double *w;
    if (dyn == 0) {
        // x @ W: x of shape [..., K] with one row, W of [K, N] (or [K])
        if (c->rank < 1 || !one_row(c, 1) || W->rank < 1 || W->rank > 2 ||
            (size_t)W->dims[0] != K) {
            return cfail(c, "cannot multiply the value of shape %s by '%s' of shape %s",
                         shape_str(c->dims, c->rank, s1, sizeof s1), str(W->name),
                         shape_str(W->dims, W->rank, s2, sizeof s2));
        }
        N = W->rank == 2 ? (size_t)W->dims[1] : 1;
        if (!check_width(c, N) || (w = dalloc(c, N * K)) == NULL) {
            return false;
        }
        for (size_t j = 0; j < N; j++) {
            for (size_t i = 0; i < K; i++) {
                w[j * K + i] = W->v[i * N + j];
            }
        }
        if (W->rank == 2) {
            c->dims[c->rank - 1] = (int64_t)N;
        } else {
            c->rank--;
        }
    } else {
        // W @ x: W of [M, K], x of [K] or [K, 1]
        bool col = c->rank == 1 || (c->rank == 2 && c->dims[1] == 1);
        if (!col || W->rank != 2 || (size_t)W->dims[1] != K) {
            return cfail(c, "cannot multiply '%s' of shape %s by the value of shape %s",
                         str(W->name), shape_str(W->dims, W->rank, s2, sizeof s2),
                         shape_str(c->dims, c->rank, s1, sizeof s1));
        }
        N = (size_t)W->dims[0];
        if (!check_width(c, N) || (w = dalloc(c, N * K)) == NULL) {
            return false;
        }
        memcpy(w, W->v, sizeof(double) * N * K);
        c->dims[0] = (int64_t)N;
    }
    if (!add_layer(c, NN_DENSE, (int)K, (int)N, w, NULL, NULL, NULL, NULL, 0)) {
        return false;
    }
    c->n = N;
    return true;
}

// Add, Sub, Mul, Div with one constant operand: an affine layer a .* x + b
static bool op_arith(Conv *c, const Onnx__NodeProto *nd, int dyn, const char *op) {
    if (nd->n_input != 2) {
        return cfail(c, "needs two inputs");
    }
    bool div = strcmp(op, "Div") == 0;
    if (div && dyn == 1) {
        return cfail(c, "divides a constant by the network's value, which is not affine (only "
                        "value / constant is supported)");
    }
    Const *k = get_const(c, nd->input[1 - dyn]);
    if (k == NULL || !check_finite(c, k, false)) {
        return false;
    }
    size_t n = c->n;
    double *kv = broadcast(c, k);
    double *a = dalloc(c, n), *b = dalloc(c, n);
    if (kv == NULL || a == NULL || b == NULL) {
        free(kv), free(a), free(b);
        return false;
    }
    for (size_t i = 0; i < n; i++) {
        if (strcmp(op, "Add") == 0) {
            a[i] = 1, b[i] = kv[i];
        } else if (strcmp(op, "Sub") == 0) {
            a[i] = dyn == 0 ? 1 : -1, b[i] = dyn == 0 ? -kv[i] : kv[i];
        } else if (strcmp(op, "Mul") == 0) {
            a[i] = kv[i], b[i] = 0;
        } else if (kv[i] == 0) {
            free(kv), free(a), free(b);
            return cfail(c, "divides by zero (tensor '%s')", str(k->name));
        } else {
            a[i] = 1 / kv[i], b[i] = 0;
        }
    }
    free(kv);
    return add_layer(c, NN_AFFINE, (int)n, (int)n, NULL, b, a, NULL, NULL, 0);
}

// a scalar bound of Clip from input i (opset 11 on): absent or empty keeps dflt
static bool clip_bound(Conv *c, const Onnx__NodeProto *nd, size_t i, double *v) {
    if (i >= nd->n_input || str(nd->input[i])[0] == '\0') {
        return true;
    }
    Const *k = get_const(c, nd->input[i]);
    if (k == NULL || !check_finite(c, k, true)) {
        return false;
    }
    if (k->n != 1) {
        return cfail(c, "bound '%s' is not a scalar", str(k->name));
    }
    *v = k->v[0];
    return true;
}

static bool op_clip(Conv *c, const Onnx__NodeProto *nd) {
    double lo = -INFINITY, hi = INFINITY;
    if (c->opset < 11) {
        lo = attr_float(nd, "min", lo);
        hi = attr_float(nd, "max", hi);
        if (isnan(lo) || isnan(hi)) {
            return cfail(c, "min or max is NaN");
        }
    } else if (!clip_bound(c, nd, 1, &lo) || !clip_bound(c, nd, 2, &hi)) {
        return false;
    }
    double *l = dalloc(c, c->n), *h = dalloc(c, c->n);
    if (l == NULL || h == NULL) {
        free(l), free(h);
        return false;
    }
    for (size_t i = 0; i < c->n; i++) {
        l[i] = lo, h[i] = hi;
    }
    return add_layer(c, NN_CLIP, (int)c->n, (int)c->n, NULL, NULL, NULL, l, h, 0);
}

static bool op_reshape(Conv *c, const Onnx__NodeProto *nd) {
    char s1[96];
    if (nd->n_input != 2) {
        return cfail(c, "needs two inputs");
    }
    Const *k = get_const(c, nd->input[1]);
    if (k == NULL) {
        return false;
    }
    if (k->rank > 1 || k->n > RANK_MAX) {
        return cfail(c, "shape '%s' is not a list of at most %d dimensions", str(k->name),
                     RANK_MAX);
    }
    bool allowzero = attr_int(nd, "allowzero", 0) != 0;
    int64_t d[RANK_MAX];
    int infer = -1;
    size_t known = 1;
    for (size_t i = 0; i < k->n; i++) {
        double v = k->v[i];
        if (v != floor(v) || v < -1 || v > 1e9) {
            return cfail(c, "shape '%s' has a bad dimension %g", str(k->name), v);
        }
        d[i] = (int64_t)v;
        if (d[i] == 0 && !allowzero) {
            if ((int)i >= c->rank) {
                return cfail(c, "shape '%s' copies dimension %zu, which the value has not",
                             str(k->name), i);
            }
            d[i] = c->dims[i];
        }
        if (d[i] == -1) {
            if (infer >= 0) {
                return cfail(c, "shape '%s' has two -1 dimensions", str(k->name));
            }
            infer = (int)i;
        } else if (d[i] > (int64_t)c->n || (known *= (size_t)d[i]) > c->n) {
            // more values than the value has (checked as it grows, so it cannot overflow)
            return cfail(c, "cannot reshape %zu values to %s", c->n,
                         shape_str(d, (int)i + 1, s1, sizeof s1));
        }
    }
    if (infer >= 0 && known > 0 && c->n % known == 0) {
        d[infer] = (int64_t)(c->n / known);
        known = c->n;
    }
    if (known != c->n) {
        return cfail(c, "cannot reshape %zu values to %s", c->n,
                     shape_str(d, (int)k->n, s1, sizeof s1));
    }
    c->rank = (int)k->n;
    memcpy(c->dims, d, sizeof(int64_t) * k->n);
    return true;
}

static bool op_flatten(Conv *c, const Onnx__NodeProto *nd) {
    long long axis = attr_int(nd, "axis", 1);
    if (axis < 0) {
        axis += c->rank;
    }
    if (axis < 0 || axis > c->rank) {
        return cfail(c, "axis %lld is out of range for rank %d", attr_int(nd, "axis", 1), c->rank);
    }
    int64_t d0 = (int64_t)prod(c->dims, 0, (int)axis),
            d1 = (int64_t)prod(c->dims, (int)axis, c->rank);
    c->rank = 2;
    c->dims[0] = d0;
    c->dims[1] = d1;
    return true;
}

// Conv whose kernel spans the whole image (so one output pixel): a dense layer
static bool op_conv(Conv *c, const Onnx__NodeProto *nd, int dyn) {
    char s1[96], s2[96];
    if (dyn != 0 || nd->n_input < 2) {
        return cfail(c, "the network's value must be input X (the first), with weights W");
    }
    int sr = c->rank - 2; // spatial rank
    if (sr < 1 || c->dims[0] != 1) {
        return cfail(c, "input of shape %s is not one image [1,C,...]",
                     shape_str(c->dims, c->rank, s1, sizeof s1));
    }
    if (attr_int(nd, "group", 1) != 1) {
        return cfail(c, "group %lld is not 1 (only Conv used as a dense layer is supported)",
                     attr_int(nd, "group", 1));
    }
    Const *W = get_const(c, nd->input[1]);
    if (W == NULL || !check_finite(c, W, false)) {
        return false;
    }
    if (W->rank != c->rank || W->dims[1] != c->dims[1]) {
        return cfail(c, "weights '%s' of shape %s do not fit the input of shape %s", str(W->name),
                     shape_str(W->dims, W->rank, s1, sizeof s1),
                     shape_str(c->dims, c->rank, s2, sizeof s2));
    }
    bool spans = true, image1 = true;
    for (int s = 0; s < sr; s++) {
        spans = spans && W->dims[2 + s] == c->dims[2 + s];
        image1 = image1 && c->dims[2 + s] == 1;
    }
    if (!spans) {
        return cfail(c,
                     "kernel %s does not span the input %s (only Conv used as a dense layer "
                     "is supported)",
                     shape_str(W->dims + 2, sr, s1, sizeof s1),
                     shape_str(c->dims + 2, sr, s2, sizeof s2));
    }
    const Onnx__AttributeProto *a = attr(nd, "kernel_shape");
    if (a != NULL) {
        bool same = (int)a->n_ints == sr;
        for (int s = 0; same && s < sr; s++) {
            same = a->ints[s] == W->dims[2 + s];
        }
        if (!same) {
            return cfail(c, "kernel_shape does not match the weights '%s'", str(W->name));
        }
    }
    a = attr(nd, "pads");
    for (size_t i = 0; a != NULL && i < a->n_ints; i++) {
        if (a->ints[i] != 0) {
            return cfail(c, "pads are not 0 (only Conv used as a dense layer is supported)");
        }
    }
    a = attr(nd, "auto_pad");
    if (a != NULL && a->has_s && !image1) {
        bool valid = (a->s.len == 5 && memcmp(a->s.data, "VALID", 5) == 0) ||
                     (a->s.len == 6 && memcmp(a->s.data, "NOTSET", 6) == 0);
        if (!valid) {
            return cfail(c,
                         "auto_pad '%.*s' pads the input (only Conv used as a dense layer is "
                         "supported)",
                         (int)(a->s.len < 16 ? a->s.len : 16), (const char *)a->s.data);
        }
    }
    a = attr(nd, "dilations");
    for (size_t i = 0; a != NULL && i < a->n_ints && (int)i < sr; i++) {
        if (a->ints[i] != 1 && W->dims[2 + i] != 1) {
            return cfail(c, "dilations are not 1 (only Conv used as a dense layer is supported)");
        }
    }
    size_t M = (size_t)W->dims[0], K = c->n;
    if (!check_width(c, M)) {
        return false;
    }
    double *w = dalloc(c, M * K), *b = NULL;
    if (w == NULL) {
        return false;
    }
    memcpy(w, W->v, sizeof(double) * M * K);
    if (nd->n_input > 2 && str(nd->input[2])[0] != '\0') {
        Const *B = get_const(c, nd->input[2]);
        if (B == NULL || !check_finite(c, B, false)) {
            free(w);
            return false;
        }
        if (B->n != M) {
            free(w);
            return cfail(c, "bias '%s' has %zu values for %zu outputs", str(B->name), B->n, M);
        }
        if ((b = dalloc(c, M)) == NULL) {
            free(w);
            return false;
        }
        memcpy(b, B->v, sizeof(double) * M);
    }
    if (!add_layer(c, NN_DENSE, (int)K, (int)M, w, b, NULL, NULL, NULL, 0)) {
        return false;
    }
    c->dims[1] = (int64_t)M;
    for (int s = 0; s < sr; s++) {
        c->dims[2 + s] = 1;
    }
    c->n = M;
    return true;
}

// a Constant node: its value into the constant table
static bool op_constant(Conv *c, const Onnx__NodeProto *nd) {
    if (nd->n_output != 1) {
        return cfail(c, "needs one output");
    }
    Const *k = add_const(c, nd->output[0]);
    if (k == NULL) {
        return false;
    }
    const Onnx__AttributeProto *a;
    if ((a = attr(nd, "value")) != NULL && a->t != NULL) {
        return parse_tensor(c, a->t, str(nd->output[0]), k);
    }
    k->parsed = true;
    if ((a = attr(nd, "value_float")) != NULL || (a = attr(nd, "value_int")) != NULL) {
        k->n = 1;
        k->v = dalloc(c, 1);
        if (k->v == NULL) {
            return false;
        }
        k->v[0] = a->has_f ? (double)a->f : (double)a->i;
        return true;
    }
    if ((a = attr(nd, "value_floats")) != NULL || (a = attr(nd, "value_ints")) != NULL) {
        k->n = a->n_floats ? a->n_floats : a->n_ints;
        k->rank = 1;
        k->dims[0] = (int64_t)k->n;
        k->v = dalloc(c, k->n);
        if (k->v == NULL) {
            return false;
        }
        for (size_t i = 0; i < k->n; i++) {
            k->v[i] = a->n_floats ? (double)a->floats[i] : (double)a->ints[i];
        }
        return true;
    }
    return cfail(c, "has no value (value, value_float(s) or value_int(s))");
}

// Identity of a constant: the same values under the output's name
static bool op_alias(Conv *c, const Onnx__NodeProto *nd) {
    Const *src = get_const(c, nd->input[0]);
    if (src == NULL) {
        return false;
    }
    Const copy = *src;
    Const *k = add_const(c, nd->output[0]); // may move the table: src is stale from here
    if (k == NULL) {
        return false;
    }
    const char *name = k->name;
    *k = copy;
    k->name = name;
    k->v = dalloc(c, copy.n);
    if (k->v == NULL) {
        return false;
    }
    memcpy(k->v, copy.v, sizeof(double) * copy.n);
    return true;
}

// BatchNormalization at inference: per channel (dimension 1), scale (x - mean) / sqrt(var +
// epsilon) + bias, one affine layer
static bool op_batchnorm(Conv *c, const Onnx__NodeProto *nd) {
    if (nd->n_input != 5) {
        return cfail(c, "needs five inputs (X, scale, B, mean, var)");
    }
    if (attr_int(nd, "training_mode", 0) != 0 || attr_int(nd, "spatial", 1) != 1) {
        return cfail(c, "only inference with per-channel statistics is supported");
    }
    for (size_t i = 1; i < nd->n_output; i++) {
        if (str(nd->output[i])[0] != '\0') {
            return cfail(c, "has more than one output (training statistics)");
        }
    }
    if (c->rank < 2 || c->dims[0] != 1) {
        char s1[96];
        return cfail(c, "input of shape %s has no channel dimension",
                     shape_str(c->dims, c->rank, s1, sizeof s1));
    }
    size_t ch = (size_t)c->dims[1], inner = prod(c->dims, 2, c->rank);
    const Const *k[4];
    for (int i = 0; i < 4; i++) {
        if ((k[i] = get_const(c, nd->input[1 + i])) == NULL || !check_finite(c, k[i], false)) {
            return false;
        }
        if (k[i]->n != ch) {
            return cfail(c, "'%s' has %zu values for %zu channels", str(k[i]->name), k[i]->n, ch);
        }
    }
    double eps = attr_float(nd, "epsilon", (double)1e-5f); // a float attribute
    double *a = dalloc(c, c->n), *b = dalloc(c, c->n);
    if (a == NULL || b == NULL) {
        free(a), free(b);
        return false;
    }
    for (size_t e = 0; e < c->n; e++) {
        size_t j = e / inner % ch;
        double var = k[3]->v[j] + eps;
        if (!(var > 0)) {
            free(a), free(b);
            return cfail(c, "variance '%s' plus epsilon is not positive", str(k[3]->name));
        }
        a[e] = k[0]->v[j] / sqrt(var);
        b[e] = k[1]->v[j] - k[2]->v[j] * a[e];
    }
    return add_layer(c, NN_AFFINE, (int)c->n, (int)c->n, NULL, b, a, NULL, NULL, 0);
}

// Dropout at inference passes its input through (a training_mode input must be false)
static bool op_dropout(Conv *c, const Onnx__NodeProto *nd) {
    if (nd->n_input > 2 && str(nd->input[2])[0] != '\0') {
        Const *t = get_const(c, nd->input[2]);
        if (t == NULL) {
            return false;
        }
        if (t->n != 1 || t->v[0] != 0) {
            return cfail(c, "training_mode is not false");
        }
    }
    return true;
}

// one node on the chain: it consumes the dynamic value (and constants) and makes the next one
static bool convert_node(Conv *c, const Onnx__NodeProto *nd) {
    const char *op = str(nd->op_type);
    const char *dom = str(nd->domain);
    if (dom[0] != '\0' && strcmp(dom, "ai.onnx") != 0) {
        return cfail(c, "domain '%s' is not supported (only the default ONNX domain)", dom);
    }
    static const char *const ops[] = {"Add",       "BatchNormalization",
                                      "Clip",      "Constant",
                                      "Conv",      "Div",
                                      "Dropout",   "Flatten",
                                      "Gemm",      "Identity",
                                      "LeakyRelu", "MatMul",
                                      "Mul",       "Relu",
                                      "Reshape",   "Sigmoid",
                                      "Sub",       "Tanh"};
    bool known = false;
    for (size_t i = 0; i < sizeof ops / sizeof ops[0]; i++) {
        known = known || strcmp(op, ops[i]) == 0;
    }
    if (!known) {
        return cfail(c, "operator not supported (supported: %s)", supported_ops);
    }
    if (strcmp(op, "Constant") == 0) {
        return op_constant(c, nd);
    }
    int dyn = -1, ndyn = 0;
    for (size_t i = 0; i < nd->n_input; i++) {
        const char *in = str(nd->input[i]);
        if (in[0] == '\0') {
            continue;
        }
        if (strcmp(in, c->cur) == 0) {
            ndyn++;
            dyn = (int)i;
        } else if (is_dead(c, in)) {
            return cfail(c,
                         "uses '%s', which another node already took (the graph must be one "
                         "chain: no branches)",
                         in);
        } else if (find_const(c, in) == NULL) {
            return cfail(c, "input '%s' is not defined", in);
        }
    }
    if (ndyn == 0 && strcmp(op, "Identity") == 0 && nd->n_input == 1 && nd->n_output == 1) {
        // a constant under another name (exporters share equal initializers this way)
        return op_alias(c, nd);
    }
    if (ndyn == 0) {
        return cfail(c, "no input depends on the network's input (the graph must be one chain)");
    }
    if (ndyn > 1) {
        return cfail(c, "two dynamic operands (the graph must be one chain on one value)");
    }
    if (nd->n_output < 1 || str(nd->output[0])[0] == '\0') {
        return cfail(c, "has no output");
    }
    // (Dropout's mask may be named as long as no node takes it)
    for (size_t i = 1; i < nd->n_output && strcmp(op, "Dropout") != 0; i++) {
        if (str(nd->output[i])[0] != '\0') {
            return cfail(c, "has more than one output");
        }
    }
    bool unary_first = strcmp(op, "Gemm") && strcmp(op, "MatMul") && strcmp(op, "Add") &&
                       strcmp(op, "Sub") && strcmp(op, "Mul") && strcmp(op, "Div");
    if (unary_first && dyn != 0) {
        return cfail(c, "the network's value must be the first input");
    }
    bool ok = true;
    size_t n = c->n;
    if (strcmp(op, "Gemm") == 0) {
        ok = op_gemm(c, nd, dyn);
    } else if (strcmp(op, "MatMul") == 0) {
        ok = op_matmul(c, nd, dyn);
    } else if (!unary_first) {
        ok = op_arith(c, nd, dyn, op);
    } else if (strcmp(op, "Relu") == 0) {
        ok = add_layer(c, NN_RELU, (int)n, (int)n, NULL, NULL, NULL, NULL, NULL, 0);
    } else if (strcmp(op, "Tanh") == 0) {
        ok = add_layer(c, NN_TANH, (int)n, (int)n, NULL, NULL, NULL, NULL, NULL, 0);
    } else if (strcmp(op, "Sigmoid") == 0) {
        ok = add_layer(c, NN_SIGMOID, (int)n, (int)n, NULL, NULL, NULL, NULL, NULL, 0);
    } else if (strcmp(op, "LeakyRelu") == 0) {
        double alpha = attr_float(nd, "alpha", (double)0.01f); // a float attribute
        ok = isfinite(alpha)
                 ? add_layer(c, NN_LEAKY_RELU, (int)n, (int)n, NULL, NULL, NULL, NULL, NULL, alpha)
                 : cfail(c, "alpha is not finite");
    } else if (strcmp(op, "Clip") == 0) {
        ok = op_clip(c, nd);
    } else if (strcmp(op, "Flatten") == 0) {
        ok = op_flatten(c, nd);
    } else if (strcmp(op, "Reshape") == 0) {
        ok = op_reshape(c, nd);
    } else if (strcmp(op, "Conv") == 0) {
        ok = op_conv(c, nd, dyn);
    } else if (strcmp(op, "BatchNormalization") == 0) {
        ok = op_batchnorm(c, nd);
    } else if (strcmp(op, "Dropout") == 0) {
        ok = op_dropout(c, nd);
    } // Identity: nothing to do
    if (!ok) {
        return false;
    }
    // the value taken is dead from now on; the node's output is the new one
    if (c->ndead == c->capdead) {
        size_t cap = c->capdead ? 2 * c->capdead : 16;
        const char **nd2 = realloc(c->dead, cap * sizeof *nd2);
        if (nd2 == NULL) {
            return cfail(c, "out of memory");
        }
        c->dead = nd2;
        c->capdead = cap;
    }
    c->dead[c->ndead++] = c->cur;
    c->cur = str(nd->output[0]);
    return true;
}

static void set_where(Conv *c, const Onnx__NodeProto *nd, size_t i) {
    if (str(nd->name)[0] != '\0') {
        snprintf(c->where, sizeof c->where, "node '%.100s' (%.40s): ", nd->name, str(nd->op_type));
        snprintf(c->lname, sizeof c->lname, "%s", nd->name);
    } else {
        snprintf(c->where, sizeof c->where, "node #%zu (%.40s): ", i, str(nd->op_type));
        snprintf(c->lname, sizeof c->lname, "#%zu %s", i, str(nd->op_type));
    }
}

// a node's output, for finding the node that makes a value
typedef struct {
    const char *name;
    size_t node;
} Maker;

static int maker_cmp(const void *pa, const void *pb) {
    const Maker *x = pa, *y = pb;
    int k = strcmp(x->name, y->name);
    return k != 0 ? k : (x->node > y->node) - (x->node < y->node);
}

// the first node that makes value name, or SIZE_MAX (a constant, the input, or undefined)
static size_t maker_of(const Maker *m, size_t n, const char *name) {
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (strcmp(m[mid].name, name) < 0) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    return lo < n && strcmp(m[lo].name, name) == 0 ? m[lo].node : SIZE_MAX;
}

// the nodes in topological order (the first ready one in file order each time), each converted
// once the nodes making its inputs have been
static bool walk(Conv *c, const Onnx__GraphProto *g) {
    size_t nn = g->n_node, nm = 0, ne = 0;
    for (size_t i = 0; i < nn; i++) {
        nm += g->node[i]->n_output;
        ne += g->node[i]->n_input;
    }
    Maker *makers = malloc((nm ? nm : 1) * sizeof *makers);
    size_t *deps = malloc((ne ? ne : 1) * sizeof *deps); // each input's maker, node by node
    size_t *first = malloc((nn + 1) * sizeof *first);    // node i's inputs: deps[first[i]..]
    bool *done = calloc(nn ? nn : 1, sizeof *done);
    bool ok = makers != NULL && deps != NULL && first != NULL && done != NULL;
    if (!ok) {
        cfail(c, "out of memory");
    }
    nm = 0;
    for (size_t i = 0; ok && i < nn; i++) {
        for (size_t j = 0; j < g->node[i]->n_output; j++) {
            if (str(g->node[i]->output[j])[0] != '\0') {
                makers[nm++] = (Maker){str(g->node[i]->output[j]), i};
            }
        }
    }
    if (ok) {
        qsort(makers, nm, sizeof *makers, maker_cmp);
        ne = 0;
        for (size_t i = 0; i < nn; i++) {
            first[i] = ne;
            for (size_t j = 0; j < g->node[i]->n_input; j++) {
                const char *in = str(g->node[i]->input[j]);
                deps[ne++] = in[0] != '\0' ? maker_of(makers, nm, in) : SIZE_MAX;
            }
        }
        first[nn] = ne;
    }
    for (size_t left = nn; ok && left > 0; left--) {
        size_t pick = nn;
        for (size_t i = 0; i < nn && pick == nn; i++) {
            bool ready = !done[i];
            for (size_t e = first[i]; e < first[i + 1] && ready; e++) {
                ready = deps[e] == SIZE_MAX || (deps[e] != i && done[deps[e]]);
            }
            pick = ready ? i : nn;
        }
        if (pick == nn) {
            // nothing can run: every node left waits on another left
            for (size_t i = 0; i < nn; i++) {
                if (!done[i]) {
                    set_where(c, g->node[i], i);
                    break;
                }
            }
            ok = cfail(c, "cannot run: the graph has a cycle");
            break;
        }
        done[pick] = true;
        set_where(c, g->node[pick], pick);
        ok = convert_node(c, g->node[pick]);
        c->where[0] = '\0';
        c->lname[0] = '\0';
    }
    free(makers);
    free(deps);
    free(first);
    free(done);
    return ok;
}

// a dimension's value, or -1 when symbolic or missing
static int64_t dim_value(const Onnx__TensorShapeProto__Dimension *d) {
    return d->value_case == ONNX__TENSOR_SHAPE_PROTO__DIMENSION__VALUE_DIM_VALUE ? d->dim_value
                                                                                 : -1;
}

// the graph's one dynamic input into c->cur and its shape
static bool graph_input(Conv *c, const Onnx__GraphProto *g) {
    const Onnx__ValueInfoProto *in = NULL;
    size_t nin = 0;
    char names[160] = "";
    for (size_t i = 0; i < g->n_input; i++) {
        bool init = false;
        for (size_t j = 0; j < g->n_initializer && !init; j++) {
            init = name_eq(g->initializer[j]->name, g->input[i]->name);
        }
        if (!init) {
            size_t k = strlen(names);
            snprintf(names + k, sizeof names - k, "%s%s", nin ? ", " : "", str(g->input[i]->name));
            in = g->input[i];
            nin++;
        }
    }
    if (nin != 1) {
        return cfail(c, "graph has %zu inputs%s%s%s; a network has one", nin, nin ? " (" : "",
                     names, nin ? ")" : "");
    }
    const char *name = str(in->name);
    const Onnx__TypeProto *t = in->type;
    if (t == NULL || t->value_case != ONNX__TYPE_PROTO__VALUE_TENSOR_TYPE ||
        t->tensor_type == NULL) {
        return cfail(c, "input '%s' is not a tensor", name);
    }
    int et = t->tensor_type->has_elem_type ? (int)t->tensor_type->elem_type : 0;
    if (et != ONNX__TENSOR_PROTO__DATA_TYPE__FLOAT && et != ONNX__TENSOR_PROTO__DATA_TYPE__DOUBLE) {
        return cfail(c, "input '%s' has element type %d (float or double expected)", name, et);
    }
    const Onnx__TensorShapeProto *sh = t->tensor_type->shape;
    if (sh == NULL || sh->n_dim < 1 || sh->n_dim > RANK_MAX) {
        return cfail(c, "input '%s' has no shape of rank 1 to %d", name, RANK_MAX);
    }
    c->rank = (int)sh->n_dim;
    c->n = 1;
    for (size_t i = 0; i < sh->n_dim; i++) {
        int64_t v = dim_value(sh->dim[i]);
        if (i == 0 && sh->n_dim > 1) {
            // the batch dimension: 1 or symbolic
            if (v != 1 && v != -1) {
                return cfail(c, "input '%s' has batch dimension %lld (1 or symbolic expected)",
                             name, (long long)v);
            }
            v = 1;
        } else if (v < 0) {
            return cfail(c,
                         "input '%s' dimension %zu is symbolic (only the batch dimension may be)",
                         name, i);
        } else if (v < 1 || v > NN_WIDTH_MAX) {
            return cfail(c, "input '%s' dimension %zu is %lld (1 to %d)", name, i, (long long)v,
                         NN_WIDTH_MAX);
        }
        c->dims[i] = v;
        c->n *= (size_t)v;
        if (c->n > NN_WIDTH_MAX) {
            return cfail(c, "input '%s' has more than %d values", name, NN_WIDTH_MAX);
        }
    }
    c->cur = name;
    c->n_in = (int)c->n;
    return true;
}

// the declared output shape (when concrete) against what the chain makes
static bool graph_output(Conv *c, const Onnx__GraphProto *g) {
    if (g->n_output != 1) {
        return cfail(c, "graph has %zu outputs; a network has one", g->n_output);
    }
    const Onnx__ValueInfoProto *out = g->output[0];
    if (!name_eq(out->name, c->cur)) {
        return cfail(c,
                     "graph output '%s' is not the end of the chain on the input (which ends "
                     "at '%s')",
                     str(out->name), c->cur);
    }
    const Onnx__TypeProto *t = out->type;
    if (t != NULL && t->value_case == ONNX__TYPE_PROTO__VALUE_TENSOR_TYPE &&
        t->tensor_type != NULL && t->tensor_type->shape != NULL) {
        const Onnx__TensorShapeProto *sh = t->tensor_type->shape;
        size_t n = 1;
        bool concrete = true;
        for (size_t i = 0; i < sh->n_dim; i++) {
            int64_t v = dim_value(sh->dim[i]);
            if (v < 0 && i == 0 && sh->n_dim > 1) {
                v = 1;
            }
            concrete = concrete && v >= 0 && v <= NN_WIDTH_MAX;
            n *= concrete ? (size_t)v : 1;
        }
        if (concrete && sh->n_dim > 0 && n != c->n) {
            return cfail(c, "graph output '%s' is declared with %zu values, the network makes %zu",
                         str(out->name), n, c->n);
        }
    }
    return true;
}

static bool convert(Conv *c, const Onnx__ModelProto *m, NnFileInfo *info) {
    if (m->graph == NULL) {
        return cfail(c, "not an ONNX model (no graph)");
    }
    if (!m->has_ir_version) {
        return cfail(c, "not an ONNX model (no IR version)");
    }
    info->ir_version = (long)m->ir_version;
    snprintf(info->producer, sizeof info->producer, "%s%s%s", str(m->producer_name),
             str(m->producer_version)[0] ? " " : "", str(m->producer_version));
    if (m->ir_version < IR_MIN || m->ir_version > IR_MAX) {
        return cfail(c, "IR version %lld is not supported (%d to %d)", (long long)m->ir_version,
                     IR_MIN, IR_MAX);
    }
    bool have = false;
    for (size_t i = 0; i < m->n_opset_import; i++) {
        const char *d = str(m->opset_import[i]->domain);
        if ((d[0] == '\0' || strcmp(d, "ai.onnx") == 0) && m->opset_import[i]->has_version) {
            c->opset = (long)m->opset_import[i]->version;
            have = true;
        }
    }
    if (!have) {
        return cfail(c, "no opset for the default ONNX domain");
    }
    info->opset = c->opset;
    if (c->opset < OPSET_MIN || c->opset > OPSET_MAX) {
        return cfail(c, "opset %ld is not supported (%d to %d)", c->opset, OPSET_MIN, OPSET_MAX);
    }
    const Onnx__GraphProto *g = m->graph;
    if (g->n_node > NODES_MAX || g->n_initializer > NODES_MAX || g->n_input > 2 * NODES_MAX) {
        return cfail(c, "graph has %zu nodes, %zu initializers and %zu inputs (at most %d each)",
                     g->n_node, g->n_initializer, g->n_input, NODES_MAX);
    }
    if (g->n_sparse_initializer > 0) {
        return cfail(c, "sparse initializers are not supported");
    }
    for (size_t i = 0; i < g->n_initializer; i++) {
        Const *k = add_const(c, g->initializer[i]->name);
        if (k == NULL) {
            return false;
        }
        k->t = g->initializer[i];
    }
    return graph_input(c, g) && walk(c, g) && graph_output(c, g);
}

// the layers made into a new finalized Net of n_in inputs
static Net *build(Conv *c, int n_in) {
    char e[256];
    Net *net = nn_create(n_in);
    if (net == NULL) {
        cfail(c, "out of memory");
        return NULL;
    }
    if (c->nlayers == 0) {
        // a graph that passes its input through: one identity layer
        double *a = dalloc(c, (size_t)n_in), *b = dalloc(c, (size_t)n_in);
        if (a == NULL || b == NULL) {
            free(a), free(b);
            nn_free(net);
            return NULL;
        }
        for (int i = 0; i < n_in; i++) {
            a[i] = 1;
        }
        NnLayer id = {.kind = NN_AFFINE, .n_in = n_in, .n_out = n_in, .a = a, .b = b};
        int rc = nn_push(net, &id, e, sizeof e);
        free(a), free(b);
        if (rc != 0) {
            nn_free(net);
            cfail(c, "%s", e);
            return NULL;
        }
    }
    for (int i = 0; i < c->nlayers; i++) {
        if (nn_push(net, &c->layers[i], e, sizeof e) != 0) {
            nn_free(net);
            cfail(c, "%s", e);
            return NULL;
        }
    }
    if (nn_finalize(net, e, sizeof e) != 0) {
        nn_free(net);
        cfail(c, "%s", e);
        return NULL;
    }
    return net;
}

static void conv_free(Conv *c) {
    for (int i = 0; i < c->nlayers; i++) {
        NnLayer *l = &c->layers[i];
        free((void *)l->w), free((void *)l->b), free((void *)l->a);
        free((void *)l->lo), free((void *)l->hi);
    }
    free(c->layers);
    for (size_t i = 0; i < c->nconsts; i++) {
        free(c->consts[i].v);
    }
    free(c->consts);
    free(c->dead);
}

Net *nn_onnx_read(const char *name, const unsigned char *data, size_t len, NnFileInfo *info,
                  char *err, size_t errsz) {
    Onnx__ModelProto *m = onnx__model_proto__unpack(NULL, len, data);
    if (m == NULL) {
        return nn_fail(err, errsz, "%s: not an ONNX model (protobuf parse failed)", name);
    }
    Conv c = {.file = name, .err = err, .errsz = errsz};
    Net *net = NULL;
    if (convert(&c, m, info)) {
        net = build(&c, c.n_in);
    }
    conv_free(&c);
    onnx__model_proto__free_unpacked(m, NULL);
    return net;
}
