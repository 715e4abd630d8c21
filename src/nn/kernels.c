#include "kernels.h"

#include <math.h>
#include <stdlib.h>

// the vector kernels exist on x86-64 only; QT_NN_PORTABLE_ONLY builds the other machines' way
#if defined(__x86_64__) && !defined(QT_NN_PORTABLE_ONLY)
#define NNK_X86 1
#include <immintrin.h>
#if defined(QT_HAVE_SLEEF)
#include <sleef.h>
// sleef.h declares its AVX2 functions only to a file built for AVX; this file stays baseline
// x86-64 with its vector functions marked target("avx2,fma"), so the one it calls is declared
// here as sleef.h declares it
#ifndef __AVX__
__attribute__((target("avx2,fma"))) __m256d Sleef_expd4_u10avx2(__m256d);
#endif
#endif
#else
#define NNK_X86 0
#endif

bool nnk_vector(void) {
#if NNK_X86
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
    return false;
#endif
}

const char *nnk_name(void) {
    return nnk_vector() ? "avx2-fma" : "portable";
}

#if NNK_X86

// vectors of outputs one pass of a dense layer computes at once (6 measured fastest on a
// 64-wide layer here, against 4, 5, 7 and 8)
#define NNK_BLOCK 6
// accumulators a pass may keep in flight (of the 16 vector registers), to cover the FMA latency
#define NNK_ACC 12

// one step of the packed chain: a dense layer (with the activation after it done in the same
// pass) or an element-wise layer
typedef struct {
    NnLayerKind kind; // NN_DENSE or an element-wise kind
    NnLayerKind act;  // NN_DENSE: NN_RELU, NN_LEAKY_RELU, NN_TANH, NN_SIGMOID, or NN_DENSE (none)
    int n_in, n_out;  // as the layer's
    double alpha;     // the leaky relu's slope
    const double *w;  // NN_DENSE: the weights in blocks (pack_dense)
    const double *b;  // NN_DENSE: the biases to whole vectors, zeros for none; NN_AFFINE: c
    const double *a;  // NN_AFFINE: the factors
    const double *lo; // NN_CLIP: the lower bounds
    const double *hi; // NN_CLIP: the upper bounds
} NnkOp;

// the packed chain: one allocation, the steps then the blocked weights (32-byte aligned);
// element-wise steps point at the Net's own arrays, which outlive it
typedef struct {
    int nops;
    NnkOp op[];
} NnkPacked;

static bool fusable(NnLayerKind k) {
    return k == NN_RELU || k == NN_LEAKY_RELU || k == NN_TANH || k == NN_SIGMOID;
}

// doubles the dense layer l takes packed: its weights and biases, out to whole vectors
static size_t dense_doubles(const NnLayer *l) {
    size_t nv = ((size_t)l->n_out + 3) / 4;
    return 4 * nv * ((size_t)l->n_in + 1);
}

// the weights of dense layer l in blocks of up to NNK_BLOCK vectors of outputs: block j holds
// for each input i the weights from i to its outputs, side by side (zero past n_out), so one
// broadcast input meets whole vectors of weights; then the biases
static void pack_dense(const NnLayer *l, double *w, double *b) {
    int nv = (l->n_out + 3) / 4;
    for (int vb = 0; vb < nv; vb += NNK_BLOCK) {
        int nb = nv - vb < NNK_BLOCK ? nv - vb : NNK_BLOCK;
        double *blk = w + (size_t)4 * (size_t)vb * (size_t)l->n_in;
        for (int i = 0; i < l->n_in; i++) {
            for (int j = 0; j < 4 * nb; j++) {
                int o = 4 * vb + j;
                blk[(size_t)i * (size_t)(4 * nb) + (size_t)j] =
                    o < l->n_out ? l->w[(size_t)o * (size_t)l->n_in + (size_t)i] : 0.0;
            }
        }
    }
    for (int o = 0; o < 4 * nv; o++) {
        b[o] = o < l->n_out && l->b != NULL ? l->b[o] : 0.0;
    }
}

void *nnk_pack(const Net *net, bool *oom) {
    *oom = false;
    if (!nnk_vector()) {
        return NULL;
    }
    // count the steps and the doubles
    int nops = 0;
    size_t nd = 0;
    for (int k = 0; k < net->nlayers; k++) {
        const NnLayer *l = &net->layers[k];
        nops++;
        if (l->kind == NN_DENSE) {
            nd += dense_doubles(l);
            if (k + 1 < net->nlayers && fusable(net->layers[k + 1].kind)) {
                k++;
            }
        }
    }
    size_t head = sizeof(NnkPacked) + (size_t)nops * sizeof(NnkOp);
    head = (head + 31) / 32 * 32;
    size_t size = (head + nd * sizeof(double) + 31) / 32 * 32;
    NnkPacked *p = aligned_alloc(32, size);
    if (p == NULL) {
        *oom = true;
        return NULL;
    }
    // fill them in, each activation after a dense layer folded into it
    double *d = (double *)((char *)p + head);
    p->nops = 0;
    for (int k = 0; k < net->nlayers; k++) {
        const NnLayer *l = &net->layers[k];
        NnkOp *op = &p->op[p->nops++];
        *op = (NnkOp){.kind = l->kind,
                      .act = NN_DENSE,
                      .n_in = l->n_in,
                      .n_out = l->n_out,
                      .alpha = l->alpha,
                      .b = l->b,
                      .a = l->a,
                      .lo = l->lo,
                      .hi = l->hi};
        if (l->kind == NN_DENSE) {
            size_t nw = (size_t)4 * (size_t)((l->n_out + 3) / 4) * (size_t)l->n_in;
            pack_dense(l, d, d + nw);
            op->w = d;
            op->b = d + nw;
            d += dense_doubles(l);
            if (k + 1 < net->nlayers && fusable(net->layers[k + 1].kind)) {
                k++;
                op->act = net->layers[k].kind;
                op->alpha = net->layers[k].alpha;
            }
        }
    }
    return p;
}

#define NNK_AVX2   __attribute__((target("avx2,fma")))
#define NNK_INLINE static inline __attribute__((always_inline, target("avx2,fma")))

// lanes 0..n-1 on (n below 4)
NNK_INLINE __m256i lanes(int n) {
    return _mm256_cmpgt_epi64(_mm256_set1_epi64x(n), _mm256_setr_epi64x(0, 1, 2, 3));
}

// the first min(n, 4) doubles at p (the rest zero), reading no further
NNK_INLINE __m256d load_n(const double *p, int n) {
    return n >= 4 ? _mm256_loadu_pd(p) : _mm256_maskload_pd(p, lanes(n));
}

// store the first min(n, 4) lanes of v at p, writing no further
NNK_INLINE void store_n(double *p, __m256d v, int n) {
    if (n >= 4) {
        _mm256_storeu_pd(p, v);
    } else {
        _mm256_maskstore_pd(p, lanes(n), v);
    }
}

// tanh and the logistic function lane by lane, from SLEEF's exp (within 1 ulp), or libm's
// one lane at a time. tanh |x| = (1 - e) / (1 + e) with e = exp(-2 |x|) in (0, 1], the sign put
// back: within 2e-16 of tanh everywhere (a tanh within 1 ulp near zero too would cost SLEEF's
// tanhd4_u10 three times the time, its u35 twice)
NNK_INLINE __m256d v_tanh(__m256d v) {
#if defined(QT_HAVE_SLEEF)
    __m256d sign = _mm256_set1_pd(-0.0), one = _mm256_set1_pd(1.0);
    __m256d m2x = _mm256_mul_pd(_mm256_set1_pd(-2.0), _mm256_andnot_pd(sign, v));
    __m256d e = Sleef_expd4_u10avx2(m2x);
    __m256d t = _mm256_div_pd(_mm256_sub_pd(one, e), _mm256_add_pd(one, e));
    return _mm256_or_pd(t, _mm256_and_pd(sign, v));
#else
    double t[4];
    _mm256_storeu_pd(t, v);
    for (int j = 0; j < 4; j++) {
        t[j] = tanh(t[j]);
    }
    return _mm256_loadu_pd(t);
#endif
}

NNK_INLINE __m256d v_sigmoid(__m256d v) {
#if defined(QT_HAVE_SLEEF)
    __m256d one = _mm256_set1_pd(1.0);
    __m256d e = Sleef_expd4_u10avx2(_mm256_xor_pd(v, _mm256_set1_pd(-0.0)));
    return _mm256_div_pd(one, _mm256_add_pd(one, e));
#else
    double t[4];
    _mm256_storeu_pd(t, v);
    for (int j = 0; j < 4; j++) {
        t[j] = 1.0 / (1.0 + exp(-t[j]));
    }
    return _mm256_loadu_pd(t);
#endif
}

// an activation on four lanes, each comparison as the portable kernels make it (max_pd(a, b)
// is a > b ? a : b)
NNK_INLINE __m256d activate(NnLayerKind kind, double alpha, __m256d v) {
    __m256d zero = _mm256_setzero_pd();
    switch (kind) {
    case NN_RELU:
        return _mm256_max_pd(v, zero);
    case NN_LEAKY_RELU:
        return _mm256_blendv_pd(_mm256_mul_pd(_mm256_set1_pd(alpha), v), v,
                                _mm256_cmp_pd(v, zero, _CMP_GE_OQ));
    case NN_TANH:
        return v_tanh(v);
    case NN_SIGMOID:
        return v_sigmoid(v);
    default:
        return v;
    }
}

// nb vectors of outputs of a dense step from block weights w, starting at vector vb: nu
// partial sums per output over inputs i = u mod nu (nu = 1 keeps the portable order, bias
// first), added in order, then the fused activation
NNK_INLINE void dense_block(const NnkOp *op, const double *w, const double *x, double *y, int vb,
                            const int nb, const int nu) {
    __m256d acc[NNK_ACC];
    const double *b = op->b + 4 * vb;
    for (int v = 0; v < nb; v++) {
        acc[v] = _mm256_loadu_pd(b + 4 * v);
    }
    for (int k = nb; k < nb * nu; k++) {
        acc[k] = _mm256_setzero_pd();
    }
    int n = op->n_in, i = 0;
    size_t stride = (size_t)(4 * nb);
    for (; i + nu <= n; i += nu) {
        for (int u = 0; u < nu; u++) {
            __m256d xi = _mm256_broadcast_sd(x + i + u);
            const double *wi = w + (size_t)(i + u) * stride;
            for (int v = 0; v < nb; v++) {
                acc[u * nb + v] = _mm256_fmadd_pd(_mm256_load_pd(wi + 4 * v), xi, acc[u * nb + v]);
            }
        }
    }
    for (; i < n; i++) {
        __m256d xi = _mm256_broadcast_sd(x + i);
        const double *wi = w + (size_t)i * stride;
        for (int v = 0; v < nb; v++) {
            acc[v] = _mm256_fmadd_pd(_mm256_load_pd(wi + 4 * v), xi, acc[v]);
        }
    }
    // the partial sums into the first (loops of fixed length: the accumulators stay in registers)
    for (int u = 1; u < nu; u++) {
        for (int v = 0; v < nb; v++) {
            acc[v] = _mm256_add_pd(acc[v], acc[u * nb + v]);
        }
    }
    for (int v = 0; v < nb; v++) {
        store_n(y + 4 * (vb + v), activate(op->act, op->alpha, acc[v]), op->n_out - 4 * (vb + v));
    }
}

// y = act(W x + b), a block of up to NNK_BLOCK vectors at a time; a narrow block splits the
// sum over the inputs so that NNK_ACC accumulators stay in flight
NNK_AVX2 static void dense(const NnkOp *op, const double *x, double *y) {
    int nv = (op->n_out + 3) / 4;
    for (int vb = 0; vb < nv; vb += NNK_BLOCK) {
        const double *w = op->w + (size_t)4 * (size_t)vb * (size_t)op->n_in;
        switch (nv - vb < NNK_BLOCK ? nv - vb : NNK_BLOCK) {
        case 1:
            dense_block(op, w, x, y, vb, 1, 8);
            break;
        case 2:
            dense_block(op, w, x, y, vb, 2, 6);
            break;
        case 3:
            dense_block(op, w, x, y, vb, 3, 4);
            break;
        case 4:
            dense_block(op, w, x, y, vb, 4, 3);
            break;
        case 5:
            dense_block(op, w, x, y, vb, 5, 2);
            break;
        default:
            dense_block(op, w, x, y, vb, 6, 2);
            break;
        }
    }
}

// an element-wise step, four lanes at a time, reading and writing only its n_out values
NNK_AVX2 static void elementwise(const NnkOp *op, const double *x, double *y) {
    int n = op->n_out;
    for (int o = 0; o < n; o += 4) {
        int r = n - o;
        __m256d v = load_n(x + o, r);
        switch (op->kind) {
        case NN_AFFINE:
            // a x then + c, rounded twice as the portable kernel does
            v = _mm256_add_pd(_mm256_mul_pd(load_n(op->a + o, r), v), load_n(op->b + o, r));
            break;
        case NN_CLIP:
            v = _mm256_min_pd(load_n(op->hi + o, r), _mm256_max_pd(load_n(op->lo + o, r), v));
            break;
        default:
            v = activate(op->kind, op->alpha, v);
            break;
        }
        store_n(y + o, v, r);
    }
}

// one row through the chain, between the buffers b0 and b1
NNK_AVX2 static void eval_one(const NnkPacked *p, const double *x, double *y, double *b0,
                              double *b1) {
    const double *in = x;
    double *buf[2] = {b0, b1};
    for (int k = 0; k < p->nops; k++) {
        const NnkOp *op = &p->op[k];
        double *out = k == p->nops - 1 ? y : buf[k & 1];
        if (op->kind == NN_DENSE) {
            dense(op, in, out);
        } else {
            elementwise(op, in, out);
        }
        in = out;
    }
}

void nnk_eval(const void *p, const double *x, double *y, double *scratch) {
    eval_one(p, x, y, scratch, scratch + NN_WIDTH_MAX);
}

// --- many rows at once ------------------------------------------------------------------
// A dense step over a block of rows gives each row exactly the sums dense() gives it alone:
// the same blocks of output vectors, the same nu partial sums per output over i = u mod nu,
// the same FMAs in the same order, the same activation. What changes is only which sums are
// in flight together: a micro-kernel keeps R rows x V output vectors x nu partial sums (at
// most 12 accumulators), so one weight vector loaded serves R rows and one broadcast input
// serves V vectors.

// rows r0.. r0+R-1 (x: their inputs, ldx apart; y: their outputs, ldy apart), output vectors
// v0..v0+V-1 of the block starting at vector vb with nb vectors (weights w, its blocked copy)
NNK_INLINE void dense_micro(const NnkOp *op, const double *w, const double *x, size_t ldx,
                            double *y, size_t ldy, int vb, int nb, int v0, const int R, const int V,
                            const int nu) {
    __m256d acc[12];
    size_t stride = (size_t)(4 * nb);
    const double *b = op->b + 4 * (vb + v0);
#pragma GCC unroll 16
    for (int r = 0; r < R; r++) {
#pragma GCC unroll 16
        for (int v = 0; v < V; v++) {
            acc[(r * V + v) * nu] = _mm256_loadu_pd(b + 4 * v);
#pragma GCC unroll 16
            for (int u = 1; u < nu; u++) {
                acc[(r * V + v) * nu + u] = _mm256_setzero_pd();
            }
        }
    }
    const double *wv0 = w + 4 * v0;
    int n = op->n_in, i = 0;
    for (; i + nu <= n; i += nu) {
#pragma GCC unroll 16
        for (int u = 0; u < nu; u++) {
            const double *wi = wv0 + (size_t)(i + u) * stride;
            __m256d wv[2];
#pragma GCC unroll 16
            for (int v = 0; v < V; v++) {
                wv[v] = _mm256_load_pd(wi + 4 * v);
            }
#pragma GCC unroll 16
            for (int r = 0; r < R; r++) {
                __m256d xi = _mm256_broadcast_sd(x + (size_t)r * ldx + i + u);
#pragma GCC unroll 16
                for (int v = 0; v < V; v++) {
                    int k = (r * V + v) * nu + u;
                    acc[k] = _mm256_fmadd_pd(wv[v], xi, acc[k]);
                }
            }
        }
    }
    for (; i < n; i++) {
        const double *wi = wv0 + (size_t)i * stride;
#pragma GCC unroll 16
        for (int r = 0; r < R; r++) {
            __m256d xi = _mm256_broadcast_sd(x + (size_t)r * ldx + i);
#pragma GCC unroll 16
            for (int v = 0; v < V; v++) {
                int k = (r * V + v) * nu;
                acc[k] = _mm256_fmadd_pd(_mm256_load_pd(wi + 4 * v), xi, acc[k]);
            }
        }
    }
#pragma GCC unroll 16
    for (int r = 0; r < R; r++) {
#pragma GCC unroll 16
        for (int v = 0; v < V; v++) {
            int k = (r * V + v) * nu;
#pragma GCC unroll 16
            for (int u = 1; u < nu; u++) {
                acc[k] = _mm256_add_pd(acc[k], acc[k + u]);
            }
            int o = 4 * (vb + v0 + v);
            store_n(y + (size_t)r * ldy + o, activate(op->act, op->alpha, acc[k]), op->n_out - o);
        }
    }
}

// one block of nb output vectors (nu partial sums) over rows 0..rows-1: R rows by V vectors
// (a last odd vector alone), the rows left over one at a time by dense()'s own block
NNK_INLINE void dense_rows_block(const NnkOp *op, const double *w, const double *x, double *y,
                                 size_t rows, int vb, int nb, const int R, const int V,
                                 const int nu) {
    size_t ldx = (size_t)op->n_in, ldy = (size_t)op->n_out;
    size_t whole = rows / (size_t)R * (size_t)R;
    for (int v0 = 0; v0 < nb; v0 += V) {
        for (size_t r = 0; r < whole; r += (size_t)R) {
            if (v0 + V <= nb) {
                dense_micro(op, w, x + r * ldx, ldx, y + r * ldy, ldy, vb, nb, v0, R, V, nu);
            } else {
                dense_micro(op, w, x + r * ldx, ldx, y + r * ldy, ldy, vb, nb, v0, R, 1, nu);
            }
        }
    }
    for (size_t r = whole; r < rows; r++) {
        dense_block(op, w, x + r * ldx, y + r * ldy, vb, nb, nu);
    }
}

// y = act(W x + b) for rows rows of x (n_in apart) into y (n_out apart), in dense()'s blocks
NNK_AVX2 static void dense_rows(const NnkOp *op, size_t rows, const double *x, double *y) {
    int nv = (op->n_out + 3) / 4;
    for (int vb = 0; vb < nv; vb += NNK_BLOCK) {
        const double *w = op->w + (size_t)4 * (size_t)vb * (size_t)op->n_in;
        int nb = nv - vb < NNK_BLOCK ? nv - vb : NNK_BLOCK;
        switch (nb) {
        case 1:
            dense_rows_block(op, w, x, y, rows, vb, 1, 1, 1, 8);
            break;
        case 2:
            dense_rows_block(op, w, x, y, rows, vb, 2, 2, 1, 6);
            break;
        case 3:
            dense_rows_block(op, w, x, y, rows, vb, 3, 3, 1, 4);
            break;
        case 4:
            dense_rows_block(op, w, x, y, rows, vb, 4, 2, 2, 3);
            break;
        case 5:
            dense_rows_block(op, w, x, y, rows, vb, 5, 3, 2, 2);
            break;
        default:
            dense_rows_block(op, w, x, y, rows, vb, 6, 3, 2, 2);
            break;
        }
    }
}

NNK_AVX2 static void eval_rows_avx2(const NnkPacked *p, size_t n, const double *x, double *y,
                                    double *scratch) {
    size_t nin = (size_t)p->op[0].n_in, nout = (size_t)p->op[p->nops - 1].n_out;
    size_t width = 0;
    for (int k = 0; k < p->nops; k++) {
        width = (size_t)p->op[k].n_out > width ? (size_t)p->op[k].n_out : width;
    }
    for (size_t r0 = 0; r0 < n; r0 += NN_BATCH_ROWS) {
        size_t rows = n - r0 < NN_BATCH_ROWS ? n - r0 : NN_BATCH_ROWS;
        const double *in = x + r0 * nin;
        size_t chunk = n < NN_BATCH_ROWS ? n : NN_BATCH_ROWS;
        if (n == 1) {
            eval_one(p, x, y, scratch, scratch + width); // no blocks to share
            return;
        }
        double *buf[2] = {scratch, scratch + chunk * width};
        for (int k = 0; k < p->nops; k++) {
            const NnkOp *op = &p->op[k];
            double *out = k == p->nops - 1 ? y + r0 * nout : buf[k & 1];
            if (op->kind == NN_DENSE) {
                dense_rows(op, rows, in, out);
            } else {
                for (size_t r = 0; r < rows; r++) {
                    elementwise(op, in + r * (size_t)op->n_in, out + r * (size_t)op->n_out);
                }
            }
            in = out;
        }
    }
}

void nnk_eval_rows(const void *p, size_t n, const double *x, double *y, double *scratch) {
    eval_rows_avx2(p, n, x, y, scratch);
}

NNK_AVX2 static void elementwise_rows(const NnLayer *l, size_t rows, const double *x, double *y) {
    NnkOp op = {.kind = l->kind,
                .act = NN_DENSE,
                .n_in = l->n_in,
                .n_out = l->n_out,
                .alpha = l->alpha,
                .b = l->b,
                .a = l->a,
                .lo = l->lo,
                .hi = l->hi};
    for (size_t r = 0; r < rows; r++) {
        elementwise(&op, x + r * (size_t)l->n_in, y + r * (size_t)l->n_out);
    }
}

void nnk_elementwise_rows(const NnLayer *l, size_t rows, const double *x, double *y) {
    elementwise_rows(l, rows, x, y);
}

#else

void *nnk_pack(const Net *net, bool *oom) {
    (void)net;
    *oom = false;
    return NULL;
}

void nnk_eval(const void *p, const double *x, double *y, double *scratch) {
    (void)p, (void)x, (void)y, (void)scratch;
}

void nnk_eval_rows(const void *p, size_t n, const double *x, double *y, double *scratch) {
    (void)p, (void)n, (void)x, (void)y, (void)scratch;
}

void nnk_elementwise_rows(const NnLayer *l, size_t rows, const double *x, double *y) {
    (void)l, (void)rows, (void)x, (void)y;
}

#endif
