#include "bounds.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

// v_0 is the input, v_k the output of layer k (net->layers[k - 1]), k = 1 .. nl
struct VerifyBounder {
    const Net *net;
    int nl, w;
    double *L, *U; // (nl + 1) rows of w: bounds of v_k in exact arithmetic
    double *M;     // max |v_k| over them
    double *E;     // how far nn_eval's v_k may be from the exact one
    double *T;     // layer k's error weights: |W| M_{k-1} + |b| and the like (row k - 1)
    double *al, *bl, *au, *bu; // layer k's relaxation (activations), row k - 1
    double *A, *A2, *B, *B2;   // back-substitution: lower and upper coefficients, w x w each
    double *cl, *cu, *el, *eu; // their constants and error bounds, w each
    double *lo, *hi;           // w each
    int *sel;                  // w: the rows a back-substitution bounds
};

// Higham's gamma_n, doubled: bounds the rounding of a sum of n products in any order
static double gamma_n(int n) {
    return (double)(n + 4) * DBL_EPSILON;
}

// the error of one libm tanh, exp or logistic value t
static double fn_err(double t) {
    return 8.0 * DBL_EPSILON * fabs(t) + 1e-300;
}

// the error of a derivative 1 - t^2 or s (1 - s) from such a value
#define SLOPE_ERR 1e-14

// how far nn_eval's tanh and logistic may be from the exact functions (kernels.c: within
// 2e-16 absolute; libm: within 1 ulp)
#define EVAL_FN_ERR 1e-15

static double down(double v) {
    return isnan(v) ? -INFINITY : nextafter(v, -INFINITY);
}

static double up(double v) {
    return isnan(v) ? INFINITY : nextafter(v, INFINITY);
}

VerifyBounder *verify_bounder_new(const Net *net, char *err, size_t errsz) {
    for (int k = 0; k < net->nlayers; k++) {
        const NnLayer *l = &net->layers[k];
        if (l->kind < 0 || l->kind >= NN_LAYER_KIND_COUNT) {
            snprintf(err, errsz, "layer %d%s%s: a kind verify-net cannot bound", k + 1,
                     l->name[0] ? " " : "", l->name);
            return NULL;
        }
    }
    VerifyBounder *b = calloc(1, sizeof *b);
    if (b == NULL) {
        snprintf(err, errsz, "out of memory");
        return NULL;
    }
    b->net = net;
    b->nl = net->nlayers;
    b->w = net->n_in > net->width ? net->n_in : net->width;
    size_t rows = (size_t)(b->nl + 1) * (size_t)b->w, sq = (size_t)b->w * (size_t)b->w;
    double **vec[] = {&b->L, &b->U, &b->M, &b->E, &b->T, &b->al, &b->bl, &b->au, &b->bu};
    bool ok = true;
    for (size_t i = 0; i < sizeof vec / sizeof vec[0]; i++) {
        ok = ok && (*vec[i] = calloc(rows, sizeof(double))) != NULL;
    }
    double **mat[] = {&b->A, &b->A2, &b->B, &b->B2};
    for (size_t i = 0; i < sizeof mat / sizeof mat[0]; i++) {
        ok = ok && (*mat[i] = calloc(sq, sizeof(double))) != NULL;
    }
    double **row[] = {&b->cl, &b->cu, &b->el, &b->eu, &b->lo, &b->hi};
    for (size_t i = 0; i < sizeof row / sizeof row[0]; i++) {
        ok = ok && (*row[i] = calloc((size_t)b->w, sizeof(double))) != NULL;
    }
    ok = ok && (b->sel = calloc((size_t)b->w, sizeof *b->sel)) != NULL;
    if (!ok) {
        verify_bounder_free(b);
        snprintf(err, errsz, "out of memory");
        return NULL;
    }
    return b;
}

void verify_bounder_free(VerifyBounder *b) {
    if (b == NULL) {
        return;
    }
    double *all[] = {b->L,  b->U, b->M,  b->E,  b->T,  b->al, b->bl, b->au, b->bu, b->A,
                     b->A2, b->B, b->B2, b->cl, b->cu, b->el, b->eu, b->lo, b->hi};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; i++) {
        free(all[i]);
    }
    free(b->sel);
    free(b);
}

// --- relaxations: lines al h + bl <= f(h) <= au h + bu for h in [l, u], exact arithmetic ---

typedef struct {
    double al, bl, au, bu;
} Lines;

// the chord of f through (x1, y1), (x2, y2), values within fe of f; below f (lower, for a
// concave f) or above it (for a convex f): shifted by what the ends show and the rounding
static void chord(double x1, double y1, double x2, double y2, double fe, bool lower, double *k,
                  double *beta) {
    double s = (y2 - y1) / (x2 - x1);
    double c = y1 - s * x1;
    double g1 = s * x1 + c - y1, g2 = s * x2 + c - y2; // line - f at the ends, as computed
    double off = 4.0 * DBL_EPSILON * (fabs(s * x1) + fabs(s * x2) + fabs(c) + fabs(y1) + fabs(y2));
    off += fe;
    if (lower) {
        c -= fmax(0.0, fmax(g1, g2)) + off;
    } else {
        c += fmax(0.0, -fmin(g1, g2)) + off;
    }
    *k = s;
    *beta = c;
}

// the function of an S-shaped activation, its derivative from its value
static double s_fn(NnLayerKind kind, double x) {
    return kind == NN_TANH ? tanh(x) : 1.0 / (1.0 + exp(-x));
}

static double s_slope(NnLayerKind kind, double t) {
    return kind == NN_TANH ? 1.0 - t * t : t * (1.0 - t);
}

// tanh and the logistic function: convex below 0, concave above, slope largest at 0
static Lines relax_s(NnLayerKind kind, double l, double u) {
    double fl = s_fn(kind, l), fu = s_fn(kind, u);
    double el = fn_err(fl), eu = fn_err(fu);
    if (!(l < u) || !isfinite(l) || !isfinite(u)) {
        return (Lines){0.0, fl - el, 0.0, fu + eu};
    }
    Lines r;
    if (l >= 0.0 || u <= 0.0) {
        bool concave = l >= 0.0;
        double k, c;
        chord(l, fl, u, fu, fmax(el, eu), concave, &k, &c);
        // the tangent at the middle: above a concave f, below a convex one
        double d = 0.5 * (l + u), fd = s_fn(kind, d), kd = s_slope(kind, fd);
        double cd = fd - kd * d;
        double off = SLOPE_ERR * fmax(d - l, u - d) + fn_err(fd) +
                     4.0 * DBL_EPSILON * (fabs(fd) + fabs(kd * d) + fabs(cd));
        if (concave) {
            r = (Lines){k, c, kd, cd + off};
        } else {
            r = (Lines){kd, cd - off, k, c};
        }
        return r;
    }
    // across 0: two lines of the least slope on [l, u], at an end: f - k0 h does not decrease
    double k0 = fmax(0.0, fmin(s_slope(kind, fl), s_slope(kind, fu)) - SLOPE_ERR);
    double cl = fl - k0 * l, cu = fu - k0 * u;
    r.al = r.au = k0;
    r.bl = cl - (el + 4.0 * DBL_EPSILON * (fabs(fl) + fabs(k0 * l)));
    r.bu = cu + (eu + 4.0 * DBL_EPSILON * (fabs(fu) + fabs(k0 * u)));
    return r;
}

// f(h) = h >= 0 ? h : alpha h
static Lines relax_leaky(double alpha, double l, double u) {
    if (u <= 0.0) {
        return (Lines){alpha, 0.0, alpha, 0.0};
    }
    if (l >= 0.0) {
        return (Lines){1.0, 0.0, 1.0, 0.0};
    }
    double k, c;
    double near = u >= -l ? 1.0 : alpha; // the end with the larger part of the interval
    if (!isfinite(l) || !isfinite(u)) {
        return alpha <= 1.0 ? (Lines){near, 0.0, 0.0, INFINITY}
                            : (Lines){0.0, -INFINITY, near, 0.0};
    }
    if (alpha <= 1.0) { // convex: max(h, alpha h)
        chord(l, alpha * l, u, u, 0.0, false, &k, &c);
        return (Lines){near, 0.0, k, c};
    }
    chord(l, alpha * l, u, u, 0.0, true, &k, &c); // concave: min(h, alpha h)
    return (Lines){k, c, near, 0.0};
}

// f(h) = min(max(h, a), b)
static Lines relax_clip(double a, double b, double l, double u) {
    if (u <= a) {
        return (Lines){0.0, a, 0.0, a};
    }
    if (l >= b) {
        return (Lines){0.0, b, 0.0, b};
    }
    if (l >= a && u <= b) {
        return (Lines){1.0, 0.0, 1.0, 0.0};
    }
    double k, c;
    if (l < a && u <= b) { // max(h, a): convex
        if (!isfinite(u)) {
            return (Lines){0.0, a, 0.0, INFINITY};
        }
        chord(l, a, u, u, 0.0, false, &k, &c);
        return u - a >= a - l ? (Lines){1.0, 0.0, k, c} : (Lines){0.0, a, k, c};
    }
    if (l >= a && u > b) { // min(h, b): concave
        if (!isfinite(l)) {
            return (Lines){0.0, -INFINITY, 0.0, b};
        }
        chord(l, l, u, b, 0.0, true, &k, &c);
        return b - l >= u - b ? (Lines){k, c, 1.0, 0.0} : (Lines){k, c, 0.0, b};
    }
    return (Lines){0.0, a, 0.0, b};
}

// --- back-substitution ----------------------------------------------------------------------

// the bounds of r linear functions of v_top: rows of A (lower) and B (upper), width n(v_top),
// constants cl, cu, their errors el, eu so far; carried down to the input, where [lo, hi]
// receive the bounds (coefficients over x left in A and B)
static void backsub(VerifyBounder *b, int top, int r, const double *xlo, const double *xhi,
                    double *lo, double *hi) {
    const Net *net = b->net;
    int w = b->w;
    for (int j = top; j >= 1; j--) {
        const NnLayer *ly = &net->layers[j - 1];
        int n = ly->n_out, m = ly->n_in;
        const double *t = b->T + (size_t)(j - 1) * w;
        double g = gamma_n(n + 1);
        for (int form = 0; form < 2; form++) {
            double *X = form ? b->B : b->A, *Y = form ? b->B2 : b->A2;
            double *c = form ? b->cu : b->cl, *e = form ? b->eu : b->el;
            for (int q = 0; q < r; q++) {
                double *x = X + (size_t)q * w, *y = Y + (size_t)q * w;
                double s = 0.0, se = 0.0;
                for (int i = 0; i < n; i++) {
                    se += fabs(x[i]) * t[i];
                }
                switch (ly->kind) {
                case NN_DENSE:
                    memset(y, 0, (size_t)m * sizeof *y);
                    for (int i = 0; i < n; i++) {
                        double a = x[i];
                        if (a == 0.0) {
                            continue;
                        }
                        const double *wr = ly->w + (size_t)i * m;
                        for (int h = 0; h < m; h++) {
                            y[h] += a * wr[h];
                        }
                        s += ly->b ? a * ly->b[i] : 0.0;
                    }
                    break;
                case NN_AFFINE:
                    for (int i = 0; i < n; i++) {
                        y[i] = x[i] * ly->a[i];
                        s += x[i] * ly->b[i];
                    }
                    break;
                default: {
                    const double *al = b->al + (size_t)(j - 1) * w;
                    const double *bl = b->bl + (size_t)(j - 1) * w;
                    const double *au = b->au + (size_t)(j - 1) * w;
                    const double *bu = b->bu + (size_t)(j - 1) * w;
                    for (int i = 0; i < n; i++) {
                        // the lower form takes the lower line where its coefficient is >= 0
                        bool low = (x[i] >= 0.0) != (form == 1);
                        if (x[i] == 0.0) {
                            y[i] = 0.0;
                            continue;
                        }
                        y[i] = x[i] * (low ? al[i] : au[i]);
                        s += x[i] * (low ? bl[i] : bu[i]);
                    }
                    break;
                }
                }
                c[q] += s;
                e[q] += g * se;
            }
            if (form) {
                b->B = Y;
                b->B2 = X;
            } else {
                b->A = Y;
                b->A2 = X;
            }
        }
    }
    int n0 = net->n_in;
    double g = gamma_n(n0 + 1);
    for (int q = 0; q < r; q++) {
        const double *x = b->A + (size_t)q * w, *y = b->B + (size_t)q * w;
        double sl = b->cl[q], su = b->cu[q], ml = fabs(sl), mu = fabs(su);
        for (int h = 0; h < n0; h++) {
            sl += x[h] >= 0.0 ? x[h] * xlo[h] : x[h] * xhi[h];
            su += y[h] >= 0.0 ? y[h] * xhi[h] : y[h] * xlo[h];
            ml += fabs(x[h]) * b->M[h];
            mu += fabs(y[h]) * b->M[h];
        }
        lo[q] = down(sl - (b->el[q] + g * ml) * (1.0 + 4.0 * DBL_EPSILON));
        hi[q] = up(su + (b->eu[q] + g * mu) * (1.0 + 4.0 * DBL_EPSILON));
    }
}

// start a back-substitution from layer k's own weights (dense or affine): rows over v_{k-1},
// row q of them for output sel[q] (sel NULL: every output)
static void start_rows(VerifyBounder *b, const NnLayer *ly, const int *sel, int r) {
    int w = b->w, m = ly->n_in;
    for (int q = 0; q < r; q++) {
        int i = sel ? sel[q] : q;
        double *x = b->A + (size_t)q * w, *y = b->B + (size_t)q * w;
        if (ly->kind == NN_DENSE) {
            memcpy(x, ly->w + (size_t)i * m, (size_t)m * sizeof *x);
        } else {
            memset(x, 0, (size_t)m * sizeof *x);
            x[i] = ly->a[i];
        }
        memcpy(y, x, (size_t)m * sizeof *y);
        b->cl[q] = b->cu[q] = ly->b ? ly->b[i] : 0.0;
        b->el[q] = b->eu[q] = 0.0;
    }
}

// does the activation ly relax neuron i of [l, u] inexactly, so that tighter bounds help?
// (a piecewise-linear one only where [l, u] holds a kink)
static bool kinked(const NnLayer *ly, int i, double l, double u) {
    switch (ly->kind) {
    case NN_RELU:
    case NN_LEAKY_RELU:
        return l < 0.0 && u > 0.0;
    case NN_CLIP:
        return (l < ly->lo[i] && u > ly->lo[i]) || (l < ly->hi[i] && u > ly->hi[i]);
    default:
        return true;
    }
}

// --- the forward pass -----------------------------------------------------------------------

void verify_bounds(VerifyBounder *b, const double *xlo, const double *xhi, double *ylo, double *yhi,
                   double *cl, double *cu) {
    const Net *net = b->net;
    int w = b->w, nl = b->nl, n0 = net->n_in;
    for (int h = 0; h < n0; h++) {
        b->L[h] = xlo[h];
        b->U[h] = xhi[h];
        b->M[h] = fmax(fabs(xlo[h]), fabs(xhi[h]));
        b->E[h] = 0.0;
    }
    for (int k = 1; k <= nl; k++) {
        const NnLayer *ly = &net->layers[k - 1];
        int n = ly->n_out, m = ly->n_in;
        const double *Lp = b->L + (size_t)(k - 1) * w, *Up = b->U + (size_t)(k - 1) * w;
        const double *Mp = b->M + (size_t)(k - 1) * w, *Ep = b->E + (size_t)(k - 1) * w;
        double *L = b->L + (size_t)k * w, *U = b->U + (size_t)k * w;
        double *M = b->M + (size_t)k * w, *E = b->E + (size_t)k * w;
        double *t = b->T + (size_t)(k - 1) * w;
        double *al = b->al + (size_t)(k - 1) * w, *bl = b->bl + (size_t)(k - 1) * w;
        double *au = b->au + (size_t)(k - 1) * w, *bu = b->bu + (size_t)(k - 1) * w;
        switch (ly->kind) {
        case NN_DENSE: {
            double g = gamma_n(m + 1);
            for (int i = 0; i < n; i++) {
                const double *wr = ly->w + (size_t)i * m;
                double bi = ly->b ? ly->b[i] : 0.0;
                double sl = bi, su = bi, tw = fabs(bi), we = 0.0;
                for (int h = 0; h < m; h++) {
                    sl += wr[h] >= 0.0 ? wr[h] * Lp[h] : wr[h] * Up[h];
                    su += wr[h] >= 0.0 ? wr[h] * Up[h] : wr[h] * Lp[h];
                    tw += fabs(wr[h]) * Mp[h];
                    we += fabs(wr[h]) * Ep[h];
                }
                t[i] = tw;
                L[i] = down(sl - g * tw);
                U[i] = up(su + g * tw);
                E[i] = up(we + g * (tw + we));
            }
            break;
        }
        case NN_AFFINE: {
            double g = gamma_n(2);
            for (int i = 0; i < n; i++) {
                double a = ly->a[i], c = ly->b[i];
                double sl = a >= 0.0 ? a * Lp[i] + c : a * Up[i] + c;
                double su = a >= 0.0 ? a * Up[i] + c : a * Lp[i] + c;
                t[i] = fabs(a) * Mp[i] + fabs(c);
                L[i] = down(sl - g * t[i]);
                U[i] = up(su + g * t[i]);
                E[i] = up(fabs(a) * Ep[i] + g * (t[i] + fabs(a) * Ep[i]));
            }
            break;
        }
        default:
            for (int i = 0; i < n; i++) {
                double l = Lp[i], u = Up[i];
                Lines r;
                switch (ly->kind) {
                case NN_RELU:
                    r = relax_leaky(0.0, l, u);
                    L[i] = fmax(l, 0.0);
                    U[i] = fmax(u, 0.0);
                    E[i] = Ep[i];
                    break;
                case NN_LEAKY_RELU: {
                    double a = ly->alpha;
                    r = relax_leaky(a, l, u);
                    double fl = l >= 0.0 ? l : a * l, fu = u >= 0.0 ? u : a * u;
                    double lo = fmin(fl, fu), hi = fmax(fl, fu);
                    if (l < 0.0 && u > 0.0) {
                        lo = fmin(lo, 0.0);
                        hi = fmax(hi, 0.0);
                    }
                    L[i] = down(lo - DBL_EPSILON * fabs(lo));
                    U[i] = up(hi + DBL_EPSILON * fabs(hi));
                    E[i] = up(fmax(1.0, fabs(a)) * Ep[i] + DBL_EPSILON * fabs(a) * (Mp[i] + Ep[i]));
                    break;
                }
                case NN_CLIP:
                    r = relax_clip(ly->lo[i], ly->hi[i], l, u);
                    L[i] = fmin(fmax(l, ly->lo[i]), ly->hi[i]);
                    U[i] = fmin(fmax(u, ly->lo[i]), ly->hi[i]);
                    E[i] = Ep[i];
                    break;
                default: { // NN_TANH, NN_SIGMOID
                    r = relax_s(ly->kind, l, u);
                    double fl = s_fn(ly->kind, l), fu = s_fn(ly->kind, u);
                    double floor = ly->kind == NN_TANH ? -1.0 : 0.0;
                    L[i] = fmax(floor, down(fl - fn_err(fl)));
                    U[i] = fmin(1.0, up(fu + fn_err(fu)));
                    E[i] = up((ly->kind == NN_TANH ? 1.0 : 0.25) * Ep[i] + EVAL_FN_ERR);
                    break;
                }
                }
                al[i] = r.al;
                bl[i] = r.bl;
                au[i] = r.au;
                bu[i] = r.bu;
                t[i] = fmax(fabs(r.al), fabs(r.au)) * Mp[i] + fmax(fabs(r.bl), fabs(r.bu));
            }
            break;
        }
        // a dense or affine layer under an activation: tightened by back-substitution
        // (only the neurons whose relaxation the bounds change)
        if ((ly->kind == NN_DENSE) && k > 1 && k < nl) {
            const NnLayer *next = &net->layers[k];
            int r = 0;
            for (int i = 0; i < n; i++) {
                if (kinked(next, i, L[i], U[i])) {
                    b->sel[r++] = i;
                }
            }
            if (r > 0) {
                start_rows(b, ly, b->sel, r);
                backsub(b, k - 1, r, xlo, xhi, b->lo, b->hi);
            }
            for (int q = 0; q < r; q++) {
                int i = b->sel[q];
                L[i] = fmax(L[i], b->lo[q]);
                U[i] = fmin(U[i], b->hi[q]);
            }
        }
        for (int i = 0; i < n; i++) {
            M[i] = fmax(fabs(L[i]), fabs(U[i]));
        }
    }

    // the outputs: from the last layer's own rows when it is dense or affine, else from unit
    // rows on v_nl
    const NnLayer *last = &net->layers[nl - 1];
    int nout = net->n_out;
    if (last->kind == NN_DENSE || last->kind == NN_AFFINE) {
        start_rows(b, last, NULL, nout);
        backsub(b, nl - 1, nout, xlo, xhi, b->lo, b->hi);
    } else {
        for (int q = 0; q < nout; q++) {
            double *x = b->A + (size_t)q * w, *y = b->B + (size_t)q * w;
            memset(x, 0, (size_t)nout * sizeof *x);
            x[q] = 1.0;
            memcpy(y, x, (size_t)nout * sizeof *y);
            b->cl[q] = b->cu[q] = b->el[q] = b->eu[q] = 0.0;
        }
        backsub(b, nl, nout, xlo, xhi, b->lo, b->hi);
    }
    const double *L = b->L + (size_t)nl * w, *U = b->U + (size_t)nl * w;
    const double *E = b->E + (size_t)nl * w;
    for (int q = 0; q < nout; q++) {
        double lo = fmax(L[q], b->lo[q]), hi = fmin(U[q], b->hi[q]);
        ylo[q] = down(lo - E[q] * (1.0 + 4.0 * DBL_EPSILON));
        yhi[q] = up(hi + E[q] * (1.0 + 4.0 * DBL_EPSILON));
        if (cl != NULL && cu != NULL) {
            memcpy(cl + (size_t)q * n0, b->A + (size_t)q * w, (size_t)n0 * sizeof *cl);
            memcpy(cu + (size_t)q * n0, b->B + (size_t)q * w, (size_t)n0 * sizeof *cu);
        }
    }
}
