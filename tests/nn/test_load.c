// The network loaders (nn/load.h): the ONNX cases tests/nn/make_onnx_cases.py writes (each
// checked against the outputs numpy computed from the same weights), a hand-written .nnet
// file, every refusal with its exact message, and truncated or corrupted files that must be
// refused (or read) without a crash.
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sys/stat.h>

#include "../harness.h"
#include "nn/load.h"

#define CASES QT_SOURCE_DIR "/tests/nn/cases/"

static double scratch[NN_SCRATCH_MAX];

// load CASES name and compare it with every row of name.expect (inputs then outputs)
static int check_expect(const char *name, double tol) {
    char path[512], err[512];
    snprintf(path, sizeof path, CASES "%s.onnx", name);
    NnFileInfo info;
    Net *net = nn_load(path, &info, err, sizeof err);
    if (net == NULL) {
        fprintf(stderr, "  %s\n", err);
        return -1;
    }
    snprintf(path, sizeof path, CASES "%s.expect", name);
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        nn_free(net);
        fprintf(stderr, "  cannot open %s\n", path);
        return -1;
    }
    char line[4096];
    int rows = 0, bad = 0;
    while (fgets(line, sizeof line, f) != NULL) {
        if (line[0] == '#') {
            continue;
        }
        double v[64];
        int n = 0;
        char *p = line, *e;
        for (double x = strtod(p, &e); e != p && n < 64; x = strtod(p, &e)) {
            v[n++] = x;
            p = e;
        }
        if (n != net->n_in + net->n_out) {
            fprintf(stderr, "  %s: a row of %d numbers for %d inputs and %d outputs\n", name, n,
                    net->n_in, net->n_out);
            bad++;
            break;
        }
        double y[64], yp[64];
        nn_eval(net, v, y, scratch);
        nn_eval_portable(net, v, yp, scratch);
        for (int j = 0; j < net->n_out; j++) {
            double want = v[net->n_in + j];
            if (!(fabs(y[j] - want) <= tol) || !(fabs(yp[j] - want) <= tol)) {
                fprintf(stderr, "  %s row %d output %d: %.17g (portable %.17g), numpy %.17g\n",
                        name, rows, j, y[j], yp[j], want);
                bad++;
            }
        }
        rows++;
    }
    fclose(f);
    nn_free(net);
    return bad == 0 && rows > 0 ? 0 : -1;
}

static void test_gemm_tanh(void) {
    ENSURE(check_expect("gemm_tanh", 1e-9) == 0);
}
static void test_matmul_add_relu(void) {
    ENSURE(check_expect("matmul_add_relu", 1e-9) == 0);
    char err[256];
    Net *net = nn_load(CASES "matmul_add_relu.onnx", NULL, err, sizeof err);
    ENSURE(net != NULL);
    // MatMul + Add fuse into one dense layer each: dense, relu, dense
    int n = net->nlayers;
    NnLayerKind k0 = net->layers[0].kind, k1 = net->layers[1].kind, k2 = net->layers[2].kind;
    nn_free(net);
    ENSURE(n == 3);
    ENSURE(k0 == NN_DENSE && k1 == NN_RELU && k2 == NN_DENSE);
}
static void test_normalise_sigmoid(void) {
    ENSURE(check_expect("normalise_sigmoid", 1e-9) == 0);
}
static void test_clip6_ir3(void) {
    ENSURE(check_expect("clip6_ir3", 1e-9) == 0);
}
static void test_clip11(void) {
    ENSURE(check_expect("clip11", 1e-9) == 0);
}
static void test_conv_matlab(void) {
    ENSURE(check_expect("conv_matlab", 1e-9) == 0);
}
static void test_matlab_gemm(void) {
    ENSURE(check_expect("matlab_gemm", 1e-9) == 0);
}
static void test_bn_dropout(void) {
    ENSURE(check_expect("bn_dropout", 1e-9) == 0);
}
static void test_conv_image(void) {
    ENSURE(check_expect("conv_image", 1e-9) == 0);
}
static void test_float64_raw(void) {
    ENSURE(check_expect("float64_raw", 1e-12) == 0);
}
static void test_typed_data(void) {
    ENSURE(check_expect("typed_float", 1e-9) == 0);
    ENSURE(check_expect("typed_double", 1e-12) == 0);
}

static void test_info(void) {
    char err[256];
    NnFileInfo info;
    Net *net = nn_load(CASES "clip6_ir3.onnx", &info, err, sizeof err);
    ENSURE(net != NULL);
    int n_in = net->n_in, n_out = net->n_out;
    nn_free(net);
    ENSURE(n_in == 2 && n_out == 3);
    ENSURE(info.format == NN_FORMAT_ONNX);
    ENSURE_STR(info.producer, "make_onnx_cases 1");
    ENSURE(info.ir_version == 3 && info.opset == 6);
    ENSURE(strlen(info.sha256) == 64);
    ENSURE(nn_have_onnx() == 1);
    // the hash is of the bytes: FIPS 180-2's "abc" (the file is refused, the hash is filled)
    net = nn_load_bytes("abc.nnet", (const unsigned char *)"abc", 3, &info, err, sizeof err);
    ENSURE(net == NULL);
    ENSURE_STR(info.sha256, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    ENSURE(info.format == NN_FORMAT_NNET && info.ir_version == 0);
}

static void test_extension_case(void) {
    size_t len;
    char *data = harness_slurp(CASES "gemm_tanh.onnx", &len);
    ENSURE(data != NULL);
    char err[256];
    Net *net =
        nn_load_bytes("dir.x/POLICY.Onnx", (unsigned char *)data, len, NULL, err, sizeof err);
    ENSURE(net != NULL);
    nn_free(net);
    net = nn_load_bytes("policy.pt", (unsigned char *)data, len, NULL, err, sizeof err);
    ENSURE(net == NULL);
    ENSURE_STR(err, "policy.pt: unknown network format (expected .onnx or .nnet)");
    net = nn_load_bytes("onnx", (unsigned char *)data, len, NULL, err, sizeof err);
    ENSURE(net == NULL);
    ENSURE_STR(err, "onnx: unknown network format (expected .onnx or .nnet)");
    net = nn_load_bytes("x.onnx.d/policy", (unsigned char *)data, len, NULL, err, sizeof err);
    free(data);
    ENSURE(net == NULL);
    ENSURE_STR(err, "x.onnx.d/policy: unknown network format (expected .onnx or .nnet)");
}

static void test_file_errors(void) {
    char err[512];
    Net *net = nn_load(CASES "missing.onnx", NULL, err, sizeof err);
    ENSURE(net == NULL);
    ENSURE_STR(err, CASES "missing.onnx: cannot open (No such file or directory)");
    net = nn_load_bytes("empty.onnx", (const unsigned char *)"", 0, NULL, err, sizeof err);
    ENSURE(net == NULL);
    ENSURE_STR(err, "empty.onnx: file is empty");
    // the size is refused before a byte is read (so a short buffer stands in for a huge one)
    net = nn_load_bytes("huge.nnet", (const unsigned char *)"", ((size_t)256 << 20) + 1, NULL, err,
                        sizeof err);
    ENSURE(net == NULL);
    ENSURE_STR(err, "huge.nnet: file is too large (more than 256 MiB)");
    // a folder named like a network
    char dir[256];
    harness_temp_dir(dir, sizeof dir - 16, "load");
    strcat(dir, "/d.onnx");
    ENSURE(mkdir(dir, 0700) == 0);
    net = nn_load(dir, NULL, err, sizeof err);
    char want[512];
    snprintf(want, sizeof want, "%s: cannot read (Is a directory)", dir);
    dir[strlen(dir) - 7] = '\0';
    harness_remove_tree(dir);
    ENSURE(net == NULL);
    ENSURE_STR(err, want);
}

// every ONNX file the loader must refuse, with the message after the file's name
static const struct {
    const char *file, *msg;
} onnx_errors[] = {
    {"err_softmax", "node 'Softmax_3' (Softmax): operator not supported (supported: Add, "
                    "BatchNormalization, Clip, Constant, Conv, Div, Dropout, Flatten, Gemm, "
                    "Identity, LeakyRelu, MatMul, Mul, Relu, Reshape, Sigmoid, Sub, Tanh)"},
    {"err_branch", "node 'B' (Tanh): uses 'x', which another node already took (the graph must "
                   "be one chain: no branches)"},
    {"err_two_dynamic",
     "node 'square' (Mul): two dynamic operands (the graph must be one chain on one value)"},
    {"err_div_cx", "node 'recip' (Div): divides a constant by the network's value, which is not "
                   "affine (only value / constant is supported)"},
    {"err_opset", "opset 18 is not supported (6 to 17)"},
    {"err_opset5", "opset 5 is not supported (6 to 17)"},
    {"err_ir9", "IR version 9 is not supported (3 to 8)"},
    {"err_nan", "node 'Gemm_0' (Gemm): tensor 'W': element 2 is not finite (nan)"},
    {"err_two_inputs", "graph has 2 inputs (x, z); a network has one"},
    {"err_undefined", "node 'add' (Add): input 'ghost' is not defined"},
    {"err_cycle", "node 'first' (Add): cannot run: the graph has a cycle"},
    {"err_conv_not_dense", "node 'conv' (Conv): kernel [1,1] does not span the input [2,2] (only "
                           "Conv used as a dense layer is supported)"},
    {"err_constant_only", "node 'lonely' (Tanh): no input depends on the network's input (the "
                          "graph must be one chain)"},
    {"err_transa", "node 'g' (Gemm): transA must be 0 (the network's value is one row)"},
    {"err_domain", "node 'f' (FusedGemm): domain 'com.microsoft' is not supported (only the "
                   "default ONNX domain)"},
    {"err_batch", "input 'x' has batch dimension 2 (1 or symbolic expected)"},
    {"err_symbolic", "input 'x' dimension 1 is symbolic (only the batch dimension may be)"},
    {"err_div_zero", "node 'd' (Div): divides by zero (tensor 'k')"},
    {"err_reshape", "node 'r' (Reshape): cannot reshape 2 values to [1,3]"},
    {"err_output", "graph output 'W' is not the end of the chain on the input (which ends at 'r')"},
    {"err_external", "node 'g' (Gemm): tensor 'W': external data is not supported"},
    {"err_float16", "node 'm' (Mul): tensor 'k': data type 10 is not supported (float, double, "
                    "int64, int32, bool)"},
    {"err_conv_group", "node 'c' (Conv): group 2 is not 1 (only Conv used as a dense layer is "
                       "supported)"},
    {"err_wide", "node 'm' (MatMul): makes 2000 values (a layer may have 1 to 1024)"},
    {"err_truncated", "not an ONNX model (protobuf parse failed)"},
    {"err_not_onnx", "not an ONNX model (protobuf parse failed)"},
};

static void test_onnx_errors(void) {
    int bad = 0;
    for (size_t i = 0; i < sizeof onnx_errors / sizeof onnx_errors[0]; i++) {
        char path[512], want[1024], err[1024];
        snprintf(path, sizeof path, CASES "%s.onnx", onnx_errors[i].file);
        snprintf(want, sizeof want, "%s: %s", path, onnx_errors[i].msg);
        Net *net = nn_load(path, NULL, err, sizeof err);
        if (net != NULL || strcmp(err, want) != 0) {
            fprintf(stderr, "  %s:\n    got  %s\n    want %s\n", onnx_errors[i].file,
                    net != NULL ? "(loaded)" : err, want);
            bad++;
        }
        nn_free(net);
    }
    ENSURE(bad == 0);
}

static const char small_nnet[] = "// a small network\n"
                                 "// 2 inputs, one ReLU layer of 2, 1 output\n"
                                 "2,2,1,2,\n" // 3
                                 "2,2,1,\n"   // 4
                                 "0,\n"       // 5
                                 "-1,0,\n"    // 6
                                 "1,10,\n"    // 7
                                 "0,5,1,\n"   // 8
                                 "2,5,10,\n"  // 9
                                 "1,-1,\n"    // 10
                                 "0.5,0.2,\n" // 11
                                 "0.1,\n"     // 12
                                 "-0.2,\n"    // 13
                                 "1,2,\n"     // 14
                                 "0.5,\n";    // 15

static void test_nnet(void) {
    char err[256];
    NnFileInfo info;
    Net *net = nn_load(CASES "small.nnet", &info, err, sizeof err);
    ENSURE(net != NULL);
    double y[1], y2[1];
    // (0.5, 7): normalised (0.25, 0.4); hidden relu(-0.05) = 0, relu(0.005); out 0.51 -> 6.1
    nn_eval(net, (const double[]){0.5, 7}, y, scratch);
    // (3, -2) is clipped to (1, 0): (0.5, -1); hidden 1.6, relu(-0.15) = 0; out 2.1 -> 22
    nn_eval(net, (const double[]){3, -2}, y2, scratch);
    int n_in = net->n_in, n_out = net->n_out;
    nn_free(net);
    ENSURE(n_in == 2 && n_out == 1);
    ENSURE(info.format == NN_FORMAT_NNET && info.opset == 0 && info.producer[0] == '\0');
    // what sha256sum says of the file
    ENSURE_STR(info.sha256, "953963d16b957d6fb5f62ad2435b36249e86416f485ff9971b1b415ce2bf5971");
    ENSURE_NEAR(y[0], 6.1, 1e-12);
    ENSURE_NEAR(y2[0], 22.0, 1e-12);
    // the same text from memory, CRLF line ends, no trailing commas, blank lines, spaces
    const char *crlf = "// c\r\n2, 2, 1, 2\r\n2,2,1\r\n0\r\n\r\n-1,0\r\n1,10\r\n0,5,1\r\n"
                       "2,5,10\r\n1,-1\r\n0.5,0.2\r\n0.1\r\n-0.2\r\n1,2\r\n 0.5 \r\n\r\n";
    net = nn_load_bytes("crlf.NNET", (const unsigned char *)crlf, strlen(crlf), NULL, err,
                        sizeof err);
    if (net == NULL) {
        fprintf(stderr, "  %s\n", err);
    }
    ENSURE(net != NULL);
    nn_eval(net, (const double[]){0.5, 7}, y, scratch);
    nn_free(net);
    ENSURE_NEAR(y[0], 6.1, 1e-12);
}

// the ARCH-COMP layout: four lone 0 lines for no normalisation, extra layer sizes ignored
static void test_nnet_no_normalisation(void) {
    char err[256];
    Net *net = nn_load(CASES "zero_norm.nnet", NULL, err, sizeof err);
    ENSURE(net != NULL);
    double y[1], y2[1];
    // (0.5, 7): hidden relu(-6.4) = 0, relu(1.45); out 2.9 + 0.5
    nn_eval(net, (const double[]){0.5, 7}, y, scratch);
    // (3, -2), no clipping: hidden 5.1, 0.9; out 5.1 + 1.8 + 0.5
    nn_eval(net, (const double[]){3, -2}, y2, scratch);
    int nlayers = net->nlayers;
    nn_free(net);
    ENSURE(nlayers == 3); // dense, relu, dense: no clip or affine layers
    ENSURE_NEAR(y[0], 3.4, 1e-12);
    ENSURE_NEAR(y2[0], 7.4, 1e-12);
}

// small_nnet with line `line` (1-based) replaced by `text` (NULL: the file ends before it)
static Net *nnet_edit(int line, const char *text, char *err, size_t errsz) {
    char buf[1024] = "";
    const char *p = small_nnet;
    for (int n = 1; *p != '\0'; n++) {
        const char *e = strchr(p, '\n');
        if (n == line) {
            if (text == NULL) {
                break;
            }
            strcat(buf, text);
            strcat(buf, "\n");
        } else {
            strncat(buf, p, (size_t)(e - p + 1));
        }
        p = e + 1;
    }
    return nn_load_bytes("policy.nnet", (const unsigned char *)buf, strlen(buf), NULL, err, errsz);
}

static void test_nnet_errors(void) {
    static const struct {
        int line;
        const char *text, *msg;
    } cases[] = {
        {7, "1,", "policy.nnet:7: expected 2 numbers, got 1"},
        {6, "0", "policy.nnet:6: expected 2 numbers, got 1"},
        {9, "0", "policy.nnet:9: expected 3 numbers, got 1"},
        {8, "0,5,1,2,", "policy.nnet:8: expected 3 numbers, got 4"},
        {10, "1,abc,", "policy.nnet:10: 'abc' is not a number"},
        {11, "0.5,nan,", "policy.nnet:11: number 2 is not finite"},
        {10,
         "1,a\x01"
         "b,",
         "policy.nnet:10: 'a?b' is not a number"},
        {14, "1,,2,", "policy.nnet:14: empty field 2"},
        {13, NULL, "policy.nnet:13: file ends early (expected layer 1's biases)"},
        {14, NULL, "policy.nnet:14: file ends early (expected layer 2's weights)"},
        {6, NULL, "policy.nnet:6: file ends early (expected the input minimums)"},
        {3, "2,2,2,2,",
         "policy.nnet:4: layer sizes run from 2 to 1, the first line says 2 inputs "
         "and 2 outputs"},
        {3, "2,2.5,1,2,", "policy.nnet:3: inputSize 2.5 is not a whole number from 1 to 1024"},
        {9, "2,0,10,", "policy.nnet:9: range 2 is zero"},
        {7, "-2,10,", "policy.nnet:7: input 1: maximum -2 is below minimum -1"},
        {15, "0.5,\n7,", "policy.nnet:16: unexpected text after the last layer's biases"},
    };
    int bad = 0;
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char err[256] = "";
        Net *net = nnet_edit(cases[i].line, cases[i].text, err, sizeof err);
        if (net != NULL || strcmp(err, cases[i].msg) != 0) {
            fprintf(stderr, "  case %zu:\n    got  %s\n    want %s\n", i,
                    net != NULL ? "(loaded)" : err, cases[i].msg);
            bad++;
        }
        nn_free(net);
    }
    ENSURE(bad == 0);
}

// a refused load leaves one line; a read one evaluates
static int check_outcome(Net *net, const char *err) {
    if (net == NULL) {
        return err[0] != '\0' && strchr(err, '\n') == NULL ? 0 : -1;
    }
    double x[NN_WIDTH_MAX] = {0}, y[NN_WIDTH_MAX];
    nn_eval(net, x, y, scratch);
    nn_free(net);
    return 0;
}

// every prefix of a good file, every byte changed three ways, and random changes: refused (one
// line) or read, never a crash
static void test_garbage(void) {
    static const char *const files[] = {"gemm_tanh.onnx", "conv_matlab.onnx", "clip11.onnx",
                                        "clip6_ir3.onnx", "matlab_gemm.onnx", "small.nnet",
                                        "zero_norm.nnet"};
    int bad = 0;
    for (size_t f = 0; f < sizeof files / sizeof files[0]; f++) {
        char path[512];
        snprintf(path, sizeof path, CASES "%s", files[f]);
        size_t len;
        unsigned char *data = (unsigned char *)harness_slurp(path, &len);
        ENSURE(data != NULL);
        unsigned char *copy = malloc(len);
        ENSURE(copy != NULL);
        for (size_t cut = 0; cut < len; cut++) {
            char err[512] = "";
            memcpy(copy, data, cut);
            bad +=
                check_outcome(nn_load_bytes(files[f], copy, cut, NULL, err, sizeof err), err) < 0;
        }
        static const unsigned char flips[] = {0xff, 0x80, 0x01};
        for (size_t i = 0; i < len; i++) {
            for (size_t k = 0; k < sizeof flips; k++) {
                char err[512] = "";
                memcpy(copy, data, len);
                copy[i] ^= flips[k];
                bad += check_outcome(nn_load_bytes(files[f], copy, len, NULL, err, sizeof err),
                                     err) < 0;
            }
        }
        // a few changes at once, at random places (a fixed sequence)
        unsigned long long seed = 20261215u + f;
        for (int it = 0; it < 4000; it++) {
            memcpy(copy, data, len);
            size_t n = len;
            for (int m = 0; m < 1 + it % 5; m++) {
                seed = seed * 6364136223846793005ull + 1442695040888963407ull;
                size_t i = (size_t)(seed >> 33) % n;
                unsigned char v = (unsigned char)(seed >> 20);
                if (m % 3 == 2 && n > 1) {
                    memmove(copy + i, copy + i + 1, n - i - 1);
                    n--;
                } else {
                    copy[i] = m % 3 == 0 ? v : (unsigned char)(copy[i] ^ (1u << (v & 7)));
                }
            }
            char err[512] = "";
            bad += check_outcome(nn_load_bytes(files[f], copy, n, NULL, err, sizeof err), err) < 0;
        }
        free(copy);
        free(data);
    }
    ENSURE(bad == 0);
}

static const TestCase cases[] = {
    {"gemm_tanh", test_gemm_tanh},
    {"matmul_add_relu", test_matmul_add_relu},
    {"normalise_sigmoid", test_normalise_sigmoid},
    {"clip6_ir3", test_clip6_ir3},
    {"clip11", test_clip11},
    {"conv_matlab", test_conv_matlab},
    {"matlab_gemm", test_matlab_gemm},
    {"conv_image", test_conv_image},
    {"bn_dropout", test_bn_dropout},
    {"float64_raw", test_float64_raw},
    {"typed_data", test_typed_data},
    {"info", test_info},
    {"extension_case", test_extension_case},
    {"file_errors", test_file_errors},
    {"onnx_errors", test_onnx_errors},
    {"nnet", test_nnet},
    {"nnet_no_normalisation", test_nnet_no_normalisation},
    {"nnet_errors", test_nnet_errors},
    {"garbage", test_garbage},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
