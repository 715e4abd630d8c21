// Network parity: files made by independent implementations evaluate as they did there.
// tests/nn/data: PyTorch's exports (python/tools/make_nn_parity.py) against torch's own float32
// outputs (1e-5) and its float64 outputs of the same float32 weights (1e-11 relative).
// tests/nn/archcomp: the ARCH-COMP AINNCS controller files against a float64 numpy walk of
// their graphs or the .nnet format (python/tools/make_archcomp_ref.py), and the shipped
// controllers/reach_*.onnx against torch float64 (the same script). controllers/pd_outer.onnx
// against the cascade's x and phi loops written out by hand. Every file is loaded with nn_load and
// run through nn_eval and nn_eval_portable; the largest errors are printed per file.
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../harness.h"
#include "nn/load.h"
#include "nn/net.h"
#if defined(QT_HAVE_BLAS)
#include "nn/blas.h"
#endif

// --- a strict reader for the parity CSVs -----------------------------------------------------

// header x0..x{n-1}, then y0..y{m-1} and/or y64_0..y64_{m-1}; rows of doubles
typedef struct {
    int nx, ny, ny64; // columns of each group (ny or ny64 may be 0, not both)
    int ncols, nrows;
    double *v; // nrows x ncols, row-major
} Csv;

// the k-th column name of the header layout, in buf
static const char *csv_expected(const Csv *c, int k, char *buf, size_t n) {
    if (k < c->nx) {
        snprintf(buf, n, "x%d", k);
    } else if (k < c->nx + c->ny) {
        snprintf(buf, n, "y%d", k - c->nx);
    } else {
        snprintf(buf, n, "y64_%d", k - c->nx - c->ny);
    }
    return buf;
}

// the group a header name belongs to: 0 x, 1 y, 2 y64, -1 none; *idx its number
static int csv_group(const char *s, size_t len, int *idx) {
    const char *digits;
    int g;
    if (len > 4 && strncmp(s, "y64_", 4) == 0) {
        digits = s + 4, g = 2;
    } else if (len > 1 && s[0] == 'x') {
        digits = s + 1, g = 0;
    } else if (len > 1 && s[0] == 'y') {
        digits = s + 1, g = 1;
    } else {
        return -1;
    }
    int v = 0;
    for (const char *p = digits; p < s + len; p++) {
        if (*p < '0' || *p > '9' || v > 100000) {
            return -1;
        }
        v = v * 10 + (*p - '0');
    }
    *idx = v;
    return g;
}

static void csv_free(Csv *c) {
    free(c->v);
    *c = (Csv){0};
}

// read path into c. Returns 0, or -1 with "path:line:col: what" in err.
static int csv_read(const char *path, Csv *c, char *err, size_t errsz) {
    *c = (Csv){0};
    size_t len = 0;
    char *text = harness_slurp(path, &len);
    if (text == NULL) {
        snprintf(err, errsz, "%s: cannot read: %s", path, strerror(errno));
        return -1;
    }
    if (strlen(text) != len) {
        snprintf(err, errsz, "%s: a NUL byte in the file", path);
        free(text);
        return -1;
    }
    // the header: names in order x0.., y0.., y64_0..
    char *p = text;
    int line = 1;
    int counts[3] = {0, 0, 0}, last = 0;
    for (;;) {
        char *end = p;
        while (*end != ',' && *end != '\n' && *end != '\0') {
            end++;
        }
        int idx = 0, g = csv_group(p, (size_t)(end - p), &idx);
        if (g < 0 || g < last || idx != counts[g]) {
            snprintf(err, errsz, "%s:1:%d: unexpected column name '%.*s'", path,
                     (int)(p - text) + 1, (int)(end - p), p);
            free(text);
            return -1;
        }
        last = g;
        counts[g]++;
        p = end;
        if (*p == ',') {
            p++;
            continue;
        }
        if (*p != '\n') {
            snprintf(err, errsz, "%s:1: the header does not end with a newline", path);
            free(text);
            return -1;
        }
        p++;
        break;
    }
    c->nx = counts[0], c->ny = counts[1], c->ny64 = counts[2];
    c->ncols = c->nx + c->ny + c->ny64;
    if (c->nx == 0 || (c->ny == 0 && c->ny64 == 0) || (c->ny && c->ny64 && c->ny != c->ny64)) {
        snprintf(err, errsz, "%s:1: the header needs x columns and y or y64 columns of one size",
                 path);
        free(text);
        return -1;
    }
    // the rows: exactly ncols finite numbers, strtod to the separator, each line ended by \n
    size_t cap = 0;
    while (*p != '\0') {
        line++;
        char *start = p;
        if ((size_t)(c->nrows + 1) * (size_t)c->ncols > cap) {
            cap = cap ? 2 * cap : (size_t)c->ncols * 64;
            double *grown = realloc(c->v, cap * sizeof *grown);
            if (grown == NULL) {
                snprintf(err, errsz, "%s:%d: out of memory", path, line);
                csv_free(c);
                free(text);
                return -1;
            }
            c->v = grown;
        }
        double *row = c->v + (size_t)c->nrows * (size_t)c->ncols;
        for (int k = 0; k < c->ncols; k++) {
            char name[32];
            char *end = NULL;
            errno = 0;
            double d = *p == ',' || isspace((unsigned char)*p) ? NAN : strtod(p, &end);
            char want = k == c->ncols - 1 ? '\n' : ',';
            if (end == NULL || end == p || *end != want || errno != 0 || !isfinite(d)) {
                snprintf(err, errsz, "%s:%d:%d: column %s: expected a finite number then '%s'",
                         path, line, (int)(p - start) + 1, csv_expected(c, k, name, sizeof name),
                         want == ',' ? "," : "\\n");
                csv_free(c);
                free(text);
                return -1;
            }
            row[k] = d;
            p = end + 1;
        }
        c->nrows++;
    }
    free(text);
    if (c->nrows == 0) {
        snprintf(err, errsz, "%s: no rows", path);
        csv_free(c);
        return -1;
    }
    return 0;
}

// --- the files ---------------------------------------------------------------------------

#define DATA QT_SOURCE_DIR "/tests/nn/data/"
#define ARCH QT_SOURCE_DIR "/tests/nn/archcomp/"

typedef struct {
    const char *model; // path of the network file
    const char *csv;   // path of its inputs and reference outputs
    NnFormat format;
    long ir, opset; // what NnFileInfo must say (0 for .nnet)
    double tol32;   // |y - y32| bound, absolute (the y columns: torch float32)
    double tol64;   // |y - y64| bound, relative to 1 + |y64| (the y64 columns: float64)
} ParityFile;

// scratch for nn_eval, and its output buffers
static double scratch[NN_SCRATCH_MAX];
static double out_fast[NN_WIDTH_MAX], out_port[NN_WIDTH_MAX];

// the CSV's inputs as one batch: nn_eval_batch (and the portable pair) give every row bit for
// bit nn_eval's output; OpenBLAS within 1e-12 of max(1, |y|) of it and within tol64 of the
// float64 reference. Returns false on a miss, after printing it.
static bool check_batch(const Net *net, const Csv *c, double tol64, const char *base) {
    size_t n = (size_t)c->nrows, ni = (size_t)net->n_in, no = (size_t)net->n_out;
    size_t ns = nn_batch_scratch_doubles(net, n);
#if defined(QT_HAVE_BLAS)
    size_t nb = nn_blas_scratch_doubles(net, n);
    ns = nb > ns ? nb : ns;
#endif
    double *x = malloc(n * ni * sizeof *x), *y = malloc(n * no * sizeof *y);
    double *s = malloc(ns * sizeof *s);
    bool ok = x != NULL && y != NULL && s != NULL;
    for (size_t r = 0; ok && r < n; r++) {
        memcpy(x + r * ni, c->v + r * (size_t)c->ncols, ni * sizeof *x);
    }
    for (int path = 0; ok && path < 2; path++) {
        (path == 0 ? nn_eval_batch : nn_eval_batch_portable)(net, n, x, y, s);
        for (size_t r = 0; ok && r < n; r++) {
            (path == 0 ? nn_eval : nn_eval_portable)(net, x + r * ni, out_fast, scratch);
            ok = memcmp(out_fast, y + r * no, no * sizeof *y) == 0;
        }
    }
    if (!ok) {
        fprintf(stderr, "  %s: a batch row differs from its single evaluation\n", base);
    }
#if defined(QT_HAVE_BLAS)
    double eb = 0.0, e64 = 0.0;
    if (ok) {
        nn_eval_batch_blas(net, n, x, y, s);
        for (size_t r = 0; r < n; r++) {
            nn_eval(net, x + r * ni, out_fast, scratch);
            for (size_t j = 0; j < no; j++) {
                double v = y[r * no + j], d = fabs(v - out_fast[j]) / fmax(1.0, fabs(out_fast[j]));
                eb = d <= eb ? eb : d;
                if (c->ny64) {
                    double want = c->v[r * (size_t)c->ncols + (size_t)(c->nx + c->ny) + j];
                    d = fabs(v - want) / (1.0 + fabs(want));
                    e64 = d <= e64 ? e64 : d;
                }
            }
        }
        fprintf(stderr, "  %s batched: OpenBLAS vs nn_eval %.3g, vs float64 %.3g\n", base, eb, e64);
        ok = eb <= 1e-12 && e64 <= tol64;
    }
#else
    (void)tol64;
#endif
    free(x);
    free(y);
    free(s);
    return ok;
}

// load f, evaluate every row of its CSV both ways, ENSURE the bounds, print the errors
static void check_file(const ParityFile *f) {
    if (f->format == NN_FORMAT_ONNX && !nn_have_onnx()) {
        SKIP("this build reads no ONNX files");
    }
    char err[512];
    Csv c;
    int rc = csv_read(f->csv, &c, err, sizeof err);
    if (rc != 0) {
        fprintf(stderr, "  %s\n", err);
    }
    ENSURE(rc == 0);
    NnFileInfo info;
    memset(&info, 0, sizeof info);
    err[0] = '\0';
    Net *net = nn_load(f->model, &info, err, sizeof err);
    if (net == NULL) {
        fprintf(stderr, "  %s\n", err);
        csv_free(&c);
        ENSURE(net != NULL);
    }
    bool ok = net->n_in == c.nx && net->n_out == (c.ny ? c.ny : c.ny64) &&
              info.format == f->format && info.ir_version == f->ir && info.opset == f->opset &&
              strlen(info.sha256) == 64;
    if (!ok) {
        fprintf(stderr, "  %s: %d -> %d (CSV %d -> %d), format %d, IR %ld, opset %ld, sha %s\n",
                f->model, net->n_in, net->n_out, c.nx, c.ny ? c.ny : c.ny64, (int)info.format,
                info.ir_version, info.opset, info.sha256);
    }
    double e32 = 0.0, e64 = 0.0, efp = 0.0;
    for (int r = 0; ok && r < c.nrows; r++) {
        const double *row = c.v + (size_t)r * (size_t)c.ncols;
        nn_eval(net, row, out_fast, scratch);
        nn_eval_portable(net, row, out_port, scratch);
        for (int j = 0; j < net->n_out; j++) {
            double yf = out_fast[j], yp = out_port[j];
            if (!isfinite(yf) || !isfinite(yp)) {
                e32 = e64 = efp = INFINITY;
                continue;
            }
            efp = fmax(efp, fabs(yf - yp));
            if (c.ny) {
                double want = row[c.nx + j];
                e32 = fmax(e32, fmax(fabs(yf - want), fabs(yp - want)));
            }
            if (c.ny64) {
                double want = row[c.nx + c.ny + j];
                e64 = fmax(e64, fmax(fabs(yf - want), fabs(yp - want)) / (1.0 + fabs(want)));
            }
        }
    }
    const char *base = strrchr(f->model, '/') ? strrchr(f->model, '/') + 1 : f->model;
    fprintf(stderr,
            "  %s (%s kernels): %d samples; max |err| vs float32 %s%.3g, "
            "vs float64 %.3g (relative to 1 + |y|), eval vs portable %.3g\n",
            base, nn_kernel_name(), c.nrows, c.ny ? "" : "(none) ", e32, e64, efp);
    bool has32 = c.ny > 0;
    bool batch_ok = !ok || check_batch(net, &c, f->tol64, base);
    nn_free(net);
    csv_free(&c);
    ENSURE(ok);
    ENSURE(!has32 || e32 <= f->tol32);
    ENSURE(e64 <= f->tol64);
    // the vector kernels against the portable ones (the bound)
    ENSURE(efp <= 1e-12);
    ENSURE(batch_ok);
}

// torch's float32 outputs: float32 sums of float32 products of these widths differ from the
// double evaluation by at most 1.5e-7 (measured when the data were made), so 1e-5 leaves a wide
// margin; against torch's float64 outputs only summation order and libm can differ
#define TORCH(name, ext, fmt, ir, opset)                                                           \
    { DATA name ext, DATA name ".csv", fmt, ir, opset, 1e-5, 1e-11 }
#define CTRL QT_SOURCE_DIR "/controllers/"
#define SHIPPED(name)                                                                              \
    { CTRL name ".onnx", DATA name ".csv", NN_FORMAT_ONNX, 7, 13, 0.0, 1e-11 }

static const ParityFile torch_files[] = {
    TORCH("mlp_tanh", ".onnx", NN_FORMAT_ONNX, 7, 14),
    TORCH("mlp_relu_norm", ".onnx", NN_FORMAT_ONNX, 7, 14),
    TORCH("mlp_relu_norm", ".nnet", NN_FORMAT_NNET, 0, 0),
    TORCH("mlp_sigmoid", ".onnx", NN_FORMAT_ONNX, 7, 14),
    TORCH("mlp_leaky_clip", ".onnx", NN_FORMAT_ONNX, 7, 14),
    // issue 14's reachability cases as shipped in controllers/: float64 weights, so against
    // torch's float64 outputs only (reach_a and reach_c: the gains written out in torch)
    SHIPPED("reach_a"),
    SHIPPED("reach_b"),
    SHIPPED("reach_c"),
};

// the numpy references use the same float32 weights in double: only summation order and libm
// differ, about 1e-16 of the sums' magnitudes (|y| <= 22, layers of at most 100); 1e-9 of
// 1 + |y| is far above that and far below any real mistake (a float32 rounding is 6e-8)
#define ARCHCOMP(name, ir, opset)                                                                  \
    { ARCH name ".onnx", ARCH name ".csv", NN_FORMAT_ONNX, ir, opset, 0.0, 1e-9 }

static const ParityFile archcomp_files[] = {
    ARCHCOMP("controller_5_20", 3, 6),
    ARCHCOMP("controllerTora", 5, 8),
    ARCHCOMP("cartpole_model", 8, 17),
    ARCHCOMP("quad_controller_3_64_torch", 4, 9),
    ARCHCOMP("quad_model", 7, 8),
    ARCHCOMP("controller_single_pendulum", 4, 9),
    // the .nnet format: its input clip, normalisation and output scaling from the file
    {ARCH "VertCAS_noResp_pra01_v9_20HU_200.nnet", ARCH "VertCAS_noResp_pra01_v9_20HU_200.csv",
     NN_FORMAT_NNET, 0, 0, 0.0, 1e-9},
};

static void test_mlp_tanh(void) {
    check_file(&torch_files[0]);
}
static void test_mlp_relu_norm_onnx(void) {
    check_file(&torch_files[1]);
}
static void test_mlp_relu_norm_nnet(void) {
    check_file(&torch_files[2]);
}
static void test_mlp_sigmoid(void) {
    check_file(&torch_files[3]);
}
static void test_mlp_leaky_clip(void) {
    check_file(&torch_files[4]);
}
static void test_reach_a(void) {
    check_file(&torch_files[5]);
}
static void test_reach_b(void) {
    check_file(&torch_files[6]);
}
static void test_reach_c(void) {
    check_file(&torch_files[7]);
}
static void test_archcomp_acc(void) {
    check_file(&archcomp_files[0]);
}
static void test_archcomp_tora(void) {
    check_file(&archcomp_files[1]);
}
static void test_archcomp_cartpole(void) {
    check_file(&archcomp_files[2]);
}
static void test_archcomp_quad_torch(void) {
    check_file(&archcomp_files[3]);
}
static void test_archcomp_quad_matlab(void) {
    check_file(&archcomp_files[4]);
}
static void test_archcomp_single_pendulum(void) {
    check_file(&archcomp_files[5]);
}
static void test_archcomp_vcas_nnet(void) {
    check_file(&archcomp_files[6]);
}

// the shipped equivalence network is the x and phi loops of config.yaml (kp_x 0.2, kd_x 0.35,
// kp_phi 1.0, kd_phi 0.4, tilt limit 0.35): theta_ref = -clamp(tilt_x - tilt_phi)
static void test_pd_outer(void) {
    if (!nn_have_onnx()) {
        SKIP("this build reads no ONNX files");
    }
    char err[512] = "";
    NnFileInfo info;
    Net *net = nn_load(QT_SOURCE_DIR "/controllers/pd_outer.onnx", &info, err, sizeof err);
    if (net == NULL) {
        fprintf(stderr, "  %s\n", err);
    }
    ENSURE(net != NULL);
    bool shape = net->n_in == 4 && net->n_out == 1;
    double worst = 0.0;
    int clipped = 0;
    for (int k = 0; shape && k < 1000; k++) {
        // e_x, xdot_q, phi, phidot on a grid that reaches past the tilt limit both ways
        double s[4] = {-2.0 + 0.004 * k, 0.8 * sin(0.37 * k), 0.25 * cos(0.11 * k),
                       0.9 * sin(0.05 * k)};
        double tilt_x = 0.2 * s[0] - 0.35 * s[1];
        double tilt_phi = 1.0 * (0.0 - s[2]) - 0.4 * s[3];
        double tilt = tilt_x - tilt_phi;
        clipped += fabs(tilt) > 0.35;
        tilt = tilt < -0.35 ? -0.35 : (tilt > 0.35 ? 0.35 : tilt);
        double y;
        nn_eval(net, s, &y, scratch);
        worst = fmax(worst, fabs(y - -tilt));
    }
    fprintf(stderr,
            "  pd_outer.onnx: max |theta_ref - cascade| %.3g over 1000 states, %d at the "
            "tilt limit\n",
            worst, clipped);
    nn_free(net);
    ENSURE(shape);
    ENSURE(clipped > 0 && clipped < 1000);
    ENSURE(worst <= 1e-15);
}

// the reader itself is strict: the header layout and every field
static void test_csv_reader_strict(void) {
    char dir[256], path[300], err[512];
    harness_temp_dir(dir, sizeof dir, "parity");
    snprintf(path, sizeof path, "%s/t.csv", dir);
    static const struct {
        const char *text;
        const char *msg; // NULL: reads
    } cases[] = {
        {"x0,y0\n1,2\n", NULL},
        {"x0,x1,y0,y64_0\n1,2,3,4\n", NULL},
        {"x0,y1\n1,2\n", "unexpected column name 'y1'"},
        {"y0,x0\n1,2\n", "unexpected column name 'x0'"},
        {"x0,y0\n1,2", "expected a finite number then '\\n'"},
        {"x0,y0\n1,,\n", "column y0: expected a finite number"},
        {"x0,y0\n1,2,3\n", "column y0: expected a finite number then '\\n'"},
        {"x0,y0\n1,nan\n", "column y0"},
        {"x0,y0\n1, 2\n", "t.csv:2:3: column y0"},
        {"x0,y0\n", "no rows"},
        {"x0,y0\n1,2\n\n", "t.csv:3:1: column x0"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        FILE *fp = fopen(path, "wb");
        ENSURE(fp != NULL);
        fputs(cases[i].text, fp);
        fclose(fp);
        Csv c;
        int rc = csv_read(path, &c, err, sizeof err);
        if (cases[i].msg == NULL) {
            ENSURE(rc == 0);
            csv_free(&c);
        } else {
            ENSURE(rc == -1);
            ENSURE_CONTAINS(err, cases[i].msg);
        }
    }
    harness_remove_tree(dir);
}

static const TestCase cases[] = {
    {"csv_reader_strict", test_csv_reader_strict},
    {"mlp_tanh", test_mlp_tanh},
    {"mlp_relu_norm_onnx", test_mlp_relu_norm_onnx},
    {"mlp_relu_norm_nnet", test_mlp_relu_norm_nnet},
    {"mlp_sigmoid", test_mlp_sigmoid},
    {"mlp_leaky_clip", test_mlp_leaky_clip},
    {"reach_a", test_reach_a},
    {"reach_b", test_reach_b},
    {"reach_c", test_reach_c},
    {"archcomp_acc", test_archcomp_acc},
    {"archcomp_tora", test_archcomp_tora},
    {"archcomp_cartpole", test_archcomp_cartpole},
    {"archcomp_quad_torch", test_archcomp_quad_torch},
    {"archcomp_quad_matlab", test_archcomp_quad_matlab},
    {"archcomp_single_pendulum", test_archcomp_single_pendulum},
    {"archcomp_vcas_nnet", test_archcomp_vcas_nnet},
    {"pd_outer", test_pd_outer},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
