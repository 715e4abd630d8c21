// verify-net's bounds and search against the network evaluator itself: random networks of
// every layer kind, random boxes, sampled inputs that must stay inside the certified bounds;
// verified verdicts never contradicted, planted violations found; the property's parser and
// the VNN-LIB text read back. Threads: the same verdicts on four threads (suite threads).
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "verify/bounds.h"
#include "verify/verify.h"
#include "verify/vnnlib.h"

static uint64_t rng = 88172645463325252u;

static double unif(double a, double b) {
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return a + (b - a) * (double)(rng >> 11) * 0x1.0p-53;
}

// the layer kinds a random network's hidden layers take, by case
typedef enum { ACT_RELU, ACT_TANH, ACT_SIGMOID, ACT_LEAKY, ACT_MIXED, ACT_COUNT } Act;
static const char *const act_names[ACT_COUNT] = {"relu", "tanh", "sigmoid", "leaky", "mixed"};

static int push(Net *net, NnLayer *l) {
    char err[200];
    int rc = nn_push(net, l, err, sizeof err);
    if (rc != 0) {
        fprintf(stderr, "  nn_push: %s\n", err);
    }
    return rc;
}

// a random network n_in - hidden... - n_out, the activation act between dense layers; mixed:
// a normalising affine layer in front, then relu, tanh, leaky (alpha -0.3 or 1.5) and sigmoid
// in turn, and a clip at the end
static Net *random_net(Act act, int n_in, int n_out, int hidden, int width) {
    Net *net = nn_create(n_in);
    double *w = malloc(sizeof(double) * 64 * 64), *b = malloc(sizeof(double) * 64);
    double *lo = malloc(sizeof(double) * 64), *hi = malloc(sizeof(double) * 64);
    int n = n_in, bad = 0;
    if (act == ACT_MIXED) {
        for (int i = 0; i < n; i++) {
            w[i] = unif(-2.0, 2.0);
            b[i] = unif(-0.5, 0.5);
        }
        NnLayer l = {.kind = NN_AFFINE, .n_in = n, .n_out = n, .a = w, .b = b};
        bad |= push(net, &l);
    }
    for (int k = 0; k <= hidden; k++) {
        int m = k == hidden ? n_out : width;
        double s = 2.0 / sqrt((double)n);
        for (int i = 0; i < m * n; i++) {
            w[i] = unif(-s, s);
        }
        for (int i = 0; i < m; i++) {
            b[i] = unif(-0.5, 0.5);
        }
        NnLayer d = {.kind = NN_DENSE, .n_in = n, .n_out = m, .w = w, .b = b};
        bad |= push(net, &d);
        n = m;
        if (k == hidden) {
            break;
        }
        NnLayerKind kinds[] = {NN_RELU, NN_TANH, NN_SIGMOID, NN_LEAKY_RELU};
        NnLayer a = {.kind = act == ACT_MIXED ? kinds[k % 4] : kinds[act],
                     .n_in = n,
                     .n_out = n,
                     .alpha = act == ACT_MIXED ? (k % 8 == 3 ? 1.5 : -0.3) : 0.1};
        bad |= push(net, &a);
    }
    if (act == ACT_MIXED) {
        for (int i = 0; i < n; i++) {
            lo[i] = i % 3 == 0 ? -INFINITY : unif(-1.0, 0.0);
            hi[i] = i % 3 == 1 ? INFINITY : unif(0.0, 1.0);
        }
        NnLayer c = {.kind = NN_CLIP, .n_in = n, .n_out = n, .lo = lo, .hi = hi};
        bad |= push(net, &c);
    }
    char err[200];
    if (bad || nn_finalize(net, err, sizeof err) != 0) {
        nn_free(net);
        net = NULL;
    }
    free(w);
    free(b);
    free(lo);
    free(hi);
    return net;
}

// 1,000 inputs a box (its corners, its middle, uniform points) never leave the bounds
static void soundness(Act act) {
    double scratch[NN_SCRATCH_MAX];
    for (int inst = 0; inst < 40; inst++) {
        int n_in = 1 + inst % 6, n_out = 1 + inst % 3;
        Net *net = random_net(act, n_in, n_out, 1 + inst % 3, 4 + inst % 13);
        ENSURE(net != NULL);
        char err[200];
        VerifyBounder *vb = verify_bounder_new(net, err, sizeof err);
        ENSURE(vb != NULL);
        double xlo[8], xhi[8], ylo[8], yhi[8], x[8], y[8];
        double r = inst % 4 == 0 ? 1e-6 : inst % 4 == 1 ? 0.05 : inst % 4 == 2 ? 0.5 : 3.0;
        for (int i = 0; i < n_in; i++) {
            double c = unif(-1.0, 1.0), h = i == 2 ? 0.0 : unif(0.0, r); // input 2 held
            xlo[i] = c - h;
            xhi[i] = c + h;
        }
        verify_bounds(vb, xlo, xhi, ylo, yhi, NULL, NULL);
        for (int s = 0; s < 1000; s++) {
            for (int i = 0; i < n_in; i++) {
                x[i] = s < 64 ? ((s >> i) & 1 ? xhi[i] : xlo[i]) : unif(xlo[i], xhi[i]);
            }
            for (int pass = 0; pass < 2; pass++) {
                (pass ? nn_eval_portable : nn_eval)(net, x, y, scratch);
                for (int j = 0; j < n_out; j++) {
                    if (!(y[j] >= ylo[j] && y[j] <= yhi[j])) {
                        h_report(__FILE__, __LINE__,
                                 "%s instance %d sample %d: output %d = %.17g outside [%.17g, "
                                 "%.17g]",
                                 act_names[act], inst, s, j, y[j], ylo[j], yhi[j]);
                        nn_free(net);
                        verify_bounder_free(vb);
                        return;
                    }
                }
            }
        }
        // bounds that mean something: finite, and close on a tiny box
        for (int j = 0; j < n_out; j++) {
            ENSURE(isfinite(ylo[j]) && isfinite(yhi[j]) && ylo[j] <= yhi[j]);
            if (r < 1e-5) {
                ENSURE_LT(yhi[j] - ylo[j], 1e-4);
            }
        }
        verify_bounder_free(vb);
        nn_free(net);
    }
}

static void test_sound_relu(void) {
    soundness(ACT_RELU);
}
static void test_sound_tanh(void) {
    soundness(ACT_TANH);
}
static void test_sound_sigmoid(void) {
    soundness(ACT_SIGMOID);
}
static void test_sound_leaky(void) {
    soundness(ACT_LEAKY);
}
static void test_sound_mixed(void) {
    soundness(ACT_MIXED);
}

// the back-substitution does better than intervals alone: on a small box a ReLU network's
// bounds are within a few times the sampled range (interval propagation grows with depth)
static void test_tight_small_box(void) {
    Net *net = random_net(ACT_RELU, 4, 1, 3, 16);
    ENSURE(net != NULL);
    char err[200];
    VerifyBounder *vb = verify_bounder_new(net, err, sizeof err);
    ENSURE(vb != NULL);
    double xlo[4], xhi[4], ylo[1], yhi[1], x[4], y[1], scratch[NN_SCRATCH_MAX];
    for (int i = 0; i < 4; i++) {
        xlo[i] = 0.1 * i - 0.01;
        xhi[i] = 0.1 * i + 0.01;
    }
    verify_bounds(vb, xlo, xhi, ylo, yhi, NULL, NULL);
    double lo = INFINITY, hi = -INFINITY;
    for (int s = 0; s < 16; s++) {
        for (int i = 0; i < 4; i++) {
            x[i] = (s >> i) & 1 ? xhi[i] : xlo[i];
        }
        nn_eval(net, x, y, scratch);
        lo = fmin(lo, y[0]);
        hi = fmax(hi, y[0]);
    }
    verify_bounder_free(vb);
    nn_free(net);
    ENSURE_LT(yhi[0] - ylo[0], 3.0 * (hi - lo) + 1e-12);
}

// a wiring of net: inputs e_x, e_z, ... with random normalisation (negative scales too),
// outputs T1, T2, ... with random offsets and scales (negative too)
static void random_spec(NnSpec *sp, const Net *net) {
    memset(sp, 0, sizeof *sp);
    sp->net = net;
    sp->nin = net->n_in;
    sp->nout = net->n_out;
    for (int i = 0; i < sp->nin; i++) {
        sp->in[i] = (unsigned char)(NN_SIG_EX + i);
        sp->in_offset[i] = unif(-1.0, 1.0);
        sp->in_scale[i] = (i % 2 ? -1.0 : 1.0) * unif(0.5, 2.0);
    }
    for (int j = 0; j < sp->nout; j++) {
        sp->out[j] = (unsigned char)(NN_OUT_T1 + j);
        sp->out_offset[j] = unif(0.0, 5.0);
        sp->out_scale[j] = (j % 2 ? -1.0 : 1.0) * unif(0.5, 3.0);
    }
}

static void random_box(VerifyProperty *p, const NnSpec *sp, double r) {
    memset(p, 0, sizeof *p);
    p->nin = sp->nin;
    for (int i = 0; i < sp->nin; i++) {
        double c = unif(-1.0, 1.0), h = i == 1 ? 0.0 : unif(0.2, 1.0) * r;
        p->lo[i] = c - h;
        p->hi[i] = c + h;
        p->boxed[i] = h > 0.0;
    }
}

// the command of output j at signals sig, as the controller computes it
static double command_at(const NnSpec *sp, const double *sig, int j) {
    double x[NN_IO_MAX], y[NN_IO_MAX], scratch[NN_SCRATCH_MAX];
    for (int i = 0; i < sp->nin; i++) {
        x[i] = (sig[i] - sp->in_offset[i]) / sp->in_scale[i];
    }
    nn_eval(sp->net, x, y, scratch);
    return sp->out_offset[j] + sp->out_scale[j] * y[j];
}

// the sampled range of output j's command over p's box
static void sampled_range(const NnSpec *sp, const VerifyProperty *p, int j, long n, double *lo,
                          double *hi) {
    double sig[NN_IO_MAX];
    *lo = INFINITY;
    *hi = -INFINITY;
    for (long s = 0; s < n; s++) {
        for (int i = 0; i < p->nin; i++) {
            sig[i] = unif(p->lo[i], p->hi[i]);
        }
        double c = command_at(sp, sig, j);
        *lo = fmin(*lo, c);
        *hi = fmax(*hi, c);
    }
}

// requirements a little wider than the sampled range: verified or unknown, and then 1,000
// samples inside the certified bounds and the requirement (never contradicted)
static void verdicts(int jobs) {
    int verified = 0;
    for (int inst = 0; inst < 24; inst++) {
        Act act = (Act)(inst % ACT_COUNT);
        Net *net = random_net(act, 2 + inst % 4, 1 + inst % 2, 1 + inst % 2, 8);
        ENSURE(net != NULL);
        NnSpec sp;
        random_spec(&sp, net);
        VerifyProperty p;
        random_box(&p, &sp, inst % 2 ? 0.1 : 0.4);
        for (int j = 0; j < sp.nout; j++) {
            double lo, hi;
            sampled_range(&sp, &p, j, 200, &lo, &hi);
            double pad = 0.3 * (hi - lo) + 1e-9;
            p.req[p.nreq++] = (VerifyReq){.out = j, .lo = lo - pad, .hi = j ? INFINITY : hi + pad};
        }
        VerifyJob job = {.spec = &sp,
                         .prop = &p,
                         .splits = 300,
                         .jobs = jobs,
                         .samples = 200,
                         .seed = (uint64_t)inst};
        VerifyResult res;
        char err[200];
        ENSURE(verify_run(&job, &res, err, sizeof err) == 0);
        if (res.verdict == VERIFY_FALSIFIED) { // possible: the sampled range is an inner one
            ENSURE(command_at(&sp, res.cex, p.req[res.broken].out) ==
                   res.cex_cmd[p.req[res.broken].out]);
            nn_free(net);
            continue;
        }
        verified += res.verdict == VERIFY_VERIFIED;
        double sig[NN_IO_MAX];
        for (int s = 0; s < 1000; s++) {
            for (int i = 0; i < p.nin; i++) {
                sig[i] = s < 32 ? ((s >> i) & 1 ? p.hi[i] : p.lo[i]) : unif(p.lo[i], p.hi[i]);
            }
            for (int r = 0; r < p.nreq; r++) {
                double c = command_at(&sp, sig, p.req[r].out);
                ENSURE(c >= res.lo[r] && c <= res.hi[r]);
                if (res.verdict == VERIFY_VERIFIED) {
                    ENSURE(c >= p.req[r].lo && c <= p.req[r].hi);
                }
            }
        }
        nn_free(net);
    }
    ENSURE(verified >= 12); // most of these hold and are proved
}

static void test_verified_never_contradicted(void) {
    verdicts(1);
}

// a requirement that an input of the box breaks: falsified, with an input inside the box that
// really breaks it
static void test_planted_violation(void) {
    for (int inst = 0; inst < 20; inst++) {
        Act act = (Act)(inst % ACT_COUNT);
        Net *net = random_net(act, 3 + inst % 3, 2, 2, 10);
        ENSURE(net != NULL);
        NnSpec sp;
        random_spec(&sp, net);
        VerifyProperty p;
        random_box(&p, &sp, 0.5);
        double sig[NN_IO_MAX], lo, hi;
        for (int i = 0; i < p.nin; i++) {
            sig[i] = unif(p.lo[i], p.hi[i]);
        }
        double c = command_at(&sp, sig, 1);
        sampled_range(&sp, &p, 1, 100, &lo, &hi);
        // the planted point breaks it: the requirement ends just inside its command
        p.req[0] = (VerifyReq){.out = 0, .lo = -INFINITY, .hi = INFINITY};
        p.req[1] = inst % 2 ? (VerifyReq){.out = 1, .lo = -INFINITY, .hi = nextafter(c, -INFINITY)}
                            : (VerifyReq){.out = 1, .lo = nextafter(c, INFINITY), .hi = INFINITY};
        p.nreq = 2;
        VerifyJob job = {
            .spec = &sp, .prop = &p, .splits = 2000, .jobs = 1, .samples = 300, .seed = 7};
        VerifyResult res;
        char err[200];
        ENSURE(verify_run(&job, &res, err, sizeof err) == 0);
        ENSURE(res.verdict == VERIFY_FALSIFIED);
        ENSURE(res.broken == 1);
        for (int i = 0; i < p.nin; i++) {
            ENSURE(res.cex[i] >= p.lo[i] && res.cex[i] <= p.hi[i]);
        }
        double got = command_at(&sp, res.cex, 1);
        ENSURE(got == res.cex_cmd[1]);
        ENSURE(got < p.req[1].lo || got > p.req[1].hi);
        nn_free(net);
    }
}

// --- the property's words -------------------------------------------------------------------

static NnSpec parse_spec(void) {
    NnSpec sp = {.nin = 3, .nout = 2};
    sp.in[0] = NN_SIG_EX;
    sp.in[1] = NN_SIG_TH;
    sp.in[2] = NN_SIG_PHI;
    sp.out[0] = NN_OUT_TTOT;
    sp.out[1] = NN_OUT_TAU;
    for (int i = 0; i < 3; i++) {
        sp.in_scale[i] = 1.0;
    }
    sp.out_scale[0] = sp.out_scale[1] = 1.0;
    return sp;
}

static int parse(const char *box0, const char *box1, const char *at, const char *req, char *err) {
    NnSpec sp = parse_spec();
    VerifyWords w = {.box = {box0, box1},
                     .nbox = box1 ? 2 : 1,
                     .at = {at},
                     .nat = at ? 1 : 0,
                     .req = {req},
                     .nreq = req ? 1 : 0};
    VerifyProperty p;
    return verify_property_parse(&sp, &w, &p, err, 300);
}

static void test_property_parse(void) {
    NnSpec sp = parse_spec();
    VerifyWords w = {.box = {"e_x=[-1, 2]", " theta = [ -0.5,0.5 ]"},
                     .nbox = 2,
                     .at = {"phi=0.25"},
                     .nat = 1,
                     .req = {"T_tot in [0,inf]", "tau in [-1e-3, 1e-3]"},
                     .nreq = 2};
    VerifyProperty p;
    char err[300] = "";
    ENSURE(verify_property_parse(&sp, &w, &p, err, sizeof err) == 0);
    ENSURE(p.nin == 3 && p.lo[0] == -1.0 && p.hi[0] == 2.0 && p.lo[1] == -0.5 && p.boxed[1]);
    ENSURE(p.lo[2] == 0.25 && p.hi[2] == 0.25 && !p.boxed[2]);
    ENSURE(p.nreq == 2 && p.req[0].out == 0 && p.req[0].hi == INFINITY && p.req[1].out == 1);
    ENSURE(p.req[1].lo == -1e-3);
}

static void test_property_errors(void) {
    char err[300];
    ENSURE(parse("foo=[0,1]", "theta=[0,1]", "phi=0", "tau in [0,1]", err) != 0);
    ENSURE_CONTAINS(err, "no input signal 'foo'");
    ENSURE(parse("x_ref=[0,1]", "theta=[0,1]", "phi=0", "tau in [0,1]", err) != 0);
    ENSURE_CONTAINS(err, "the network does not read 'x_ref'");
    ENSURE(parse("e_x=[0.3,0.1]", "theta=[0,1]", "phi=0", "tau in [0,1]", err) != 0);
    ENSURE_CONTAINS(err, "a > b");
    ENSURE(parse("e_x=[0,1]", "theta=[0,1]", "phi=0", "T9 in [0,1]", err) != 0);
    ENSURE_CONTAINS(err, "no output 'T9'");
    ENSURE(parse("e_x=[0,1]", "theta=[0,1]", "phi=0", "T1 in [0,1]", err) != 0);
    ENSURE_CONTAINS(err, "the network does not give 'T1'");
    ENSURE(parse("e_x=[0,1]", "theta=[0,1]", NULL, "tau in [0,1]", err) != 0);
    ENSURE_CONTAINS(err, "input 'phi' is neither boxed");
    ENSURE(parse("e_x=[0,1]", "e_x=[0,1]", "phi=0", "tau in [0,1]", err) != 0);
    ENSURE_CONTAINS(err, "given twice");
    ENSURE(parse("e_x=[0,1", "theta=[0,1]", "phi=0", "tau in [0,1]", err) != 0);
    ENSURE_CONTAINS(err, "expected [a,b]");
    ENSURE(parse("e_x=[0,1]", "theta=[0,1]", "phi=0", NULL, err) != 0);
    ENSURE_CONTAINS(err, "give a requirement");
    ENSURE(parse("e_x=[0,1]", "theta=[0,1]", "phi=0", "tau in [2,1]", err) != 0);
    ENSURE_CONTAINS(err, "a > b");
    ENSURE(strchr(err, '\n') == NULL);
}

// --- VNN-LIB: written, read back by a small reader of its assertions -------------------------

typedef struct {
    double xlo[8], xhi[8];
    int nterm;
    int term_y[16];
    bool term_le[16];
    double term_v[16];
    int ndecl_x, ndecl_y;
} Vnn;

static int read_vnnlib(const char *text, Vnn *v) {
    memset(v, 0, sizeof *v);
    for (int i = 0; i < 8; i++) {
        v->xlo[i] = -INFINITY;
        v->xhi[i] = INFINITY;
    }
    const char *s = text;
    int depth = 0;
    while (*s) {
        if (*s == ';') {
            s = strchr(s, '\n');
            if (s == NULL) {
                break;
            }
            continue;
        }
        int idx, n = 0;
        char op[3];
        double val;
        if (sscanf(s, "(declare-const X_%d Real)%n", &idx, &n) == 1 && n > 0) {
            v->ndecl_x++;
        } else if (sscanf(s, "(declare-const Y_%d Real)%n", &idx, &n) == 1 && n > 0) {
            v->ndecl_y++;
        } else if (sscanf(s, "(%2[<=>] X_%d %lf)%n", op, &idx, &val, &n) == 3 && n > 0) {
            if (depth != 1 || idx < 0 || idx >= 8) {
                return -1;
            }
            if (op[0] == '<') {
                v->xhi[idx] = val;
            } else {
                v->xlo[idx] = val;
            }
        } else if (sscanf(s, "(%2[<=>] Y_%d %lf)%n", op, &idx, &val, &n) == 3 && n > 0) {
            v->term_y[v->nterm] = idx;
            v->term_le[v->nterm] = op[0] == '<';
            v->term_v[v->nterm++] = val;
        } else {
            n = 0;
        }
        if (n > 0) {
            s += n;
            continue;
        }
        depth += *s == '(' ? 1 : *s == ')' ? -1 : 0;
        if (depth < 0) {
            return -1;
        }
        s++;
    }
    return depth == 0 ? 0 : -1;
}

static void test_vnnlib(void) {
    NnSpec sp = {.nin = 3, .nout = 2};
    sp.in[0] = NN_SIG_EX;
    sp.in[1] = NN_SIG_TH;
    sp.in[2] = NN_SIG_PHI;
    sp.in_offset[0] = 1.0;
    sp.in_scale[0] = 2.0;
    sp.in_offset[1] = 0.0;
    sp.in_scale[1] = -0.5; // a negative scale swaps the ends
    sp.in_offset[2] = 0.5;
    sp.in_scale[2] = 1.0;
    sp.out[0] = NN_OUT_TTOT;
    sp.out[1] = NN_OUT_TAU;
    sp.out_offset[0] = 9.81;
    sp.out_scale[0] = 2.0;
    sp.out_offset[1] = 0.0;
    sp.out_scale[1] = -0.25;
    VerifyProperty p = {.nin = 3};
    p.lo[0] = -1.0, p.hi[0] = 3.0, p.boxed[0] = true;
    p.lo[1] = -0.2, p.hi[1] = 0.4, p.boxed[1] = true;
    p.lo[2] = p.hi[2] = 0.75;
    p.req[0] = (VerifyReq){.out = 0, .lo = 0.0, .hi = 20.0};
    p.req[1] = (VerifyReq){.out = 1, .lo = -INFINITY, .hi = 0.1};
    p.nreq = 2;
    char buf[4096], err[200];
    long n = verify_vnnlib(&sp, &p, "net.onnx sha256 0123", buf, sizeof buf, err, sizeof err);
    ENSURE(n > 0 && (size_t)n < sizeof buf);
    ENSURE(strncmp(buf, "; net.onnx sha256 0123\n", 23) == 0);
    // a short buffer: the length it needs, the text cut
    char small[16];
    ENSURE(verify_vnnlib(&sp, &p, "net.onnx sha256 0123", small, sizeof small, err, sizeof err) ==
           n);
    ENSURE(strlen(small) == 15);
    Vnn v;
    ENSURE(read_vnnlib(buf, &v) == 0);
    ENSURE(v.ndecl_x == 3 && v.ndecl_y == 2);
    // X_0 = (s - 1) / 2 over [-1, 3]: [-1, 1]; X_1 = s / -0.5 over [-0.2, 0.4]: [-0.8, 0.4],
    // each widened by two ulps; X_2 held at (0.75 - 0.5) / 1 exactly
    ENSURE(v.xlo[0] <= -1.0 && v.xlo[0] > -1.0 - 1e-15 && v.xhi[0] >= 1.0 &&
           v.xhi[0] < 1.0 + 1e-15);
    ENSURE(v.xlo[1] <= -0.8 && v.xlo[1] > -0.8 - 1e-15 && v.xhi[1] >= 0.4 &&
           v.xhi[1] < 0.4 + 1e-15);
    ENSURE(v.xlo[2] == 0.25 && v.xhi[2] == 0.25);
    // the violation: T_tot < 0 (Y_0 <= -4.905), T_tot > 20 (Y_0 >= 5.095), tau > 0.1 (Y_1 <=
    // -0.4: the scale is negative)
    ENSURE(v.nterm == 3);
    ENSURE(v.term_y[0] == 0 && v.term_le[0] && fabs(v.term_v[0] + 4.905) < 1e-14);
    ENSURE(v.term_v[0] >= -4.905);
    ENSURE(v.term_y[1] == 0 && !v.term_le[1] && fabs(v.term_v[1] - 5.095) < 1e-14);
    ENSURE(v.term_v[1] <= 5.095);
    ENSURE(v.term_y[2] == 1 && v.term_le[2] && fabs(v.term_v[2] + 0.4) < 1e-14);
    // every Y: it breaks a requirement exactly when a term of the violation holds (away from
    // the thresholds' last ulps)
    for (int k = 0; k < 2000; k++) {
        double y0 = unif(-8.0, 8.0), y1 = unif(-2.0, 2.0);
        double c0 = sp.out_offset[0] + sp.out_scale[0] * y0;
        double c1 = sp.out_offset[1] + sp.out_scale[1] * y1;
        bool broken = c0 < 0.0 || c0 > 20.0 || c1 > 0.1;
        double y[2] = {y0, y1};
        bool stated = false;
        for (int t = 0; t < v.nterm; t++) {
            double yy = y[v.term_y[t]];
            stated = stated || (v.term_le[t] ? yy <= v.term_v[t] : yy >= v.term_v[t]);
        }
        ENSURE(broken == stated);
    }
    // one finite end: a single assertion, no disjunction
    p.nreq = 1;
    p.req[0] = (VerifyReq){.out = 1, .lo = -1.0, .hi = INFINITY};
    ENSURE(verify_vnnlib(&sp, &p, NULL, buf, sizeof buf, err, sizeof err) > 0);
    ENSURE(strstr(buf, "(or") == NULL && strstr(buf, "(assert (>= Y_1 ") != NULL);
    p.req[0] = (VerifyReq){.out = 1, .lo = -INFINITY, .hi = INFINITY};
    ENSURE(verify_vnnlib(&sp, &p, NULL, buf, sizeof buf, err, sizeof err) == -1);
    ENSURE_CONTAINS(err, "no violation");
    ENSURE(verify_instances_row("net.onnx", "prop.vnnlib", 60.0, buf, sizeof buf) == 24);
    ENSURE_STR(buf, "net.onnx,prop.vnnlib,60\n");
    ENSURE(verify_instances_row("a,b.onnx", "p.vnnlib", 60.0, buf, sizeof buf) == -1);
}

// the search on four threads: the same verdicts and sound bounds (suite threads, under TSan)
static void test_threads(void) {
    verdicts(4);
}

static const TestCase cases[] = {
    {"sound_relu", test_sound_relu},
    {"sound_tanh", test_sound_tanh},
    {"sound_sigmoid", test_sound_sigmoid},
    {"sound_leaky", test_sound_leaky},
    {"sound_mixed", test_sound_mixed},
    {"tight_small_box", test_tight_small_box},
    {"verified_never_contradicted", test_verified_never_contradicted},
    {"planted_violation", test_planted_violation},
    {"property_parse", test_property_parse},
    {"property_errors", test_property_errors},
    {"vnnlib", test_vnnlib},
    {"threads", test_threads},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
