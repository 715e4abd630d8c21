// quadtether export --format arch: the exported equations against the C model (dyn_derivs,
// nnctrl_inputs) at random states, inputs and parameters, read back by a small evaluator of
// the expression text; the .nnet writer read back by the project's loader; the wirings refused.
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/arch_export.h"
#include "config/config.h"
#include "core/dynamics.h"
#include "core/nnctrl.h"
#include "harness.h"
#include "nn/load.h"

#define SRC QT_SOURCE_DIR

// --- a small evaluator of the text: numbers, x1.., u1.., + - * /, unary -, sin cos sqrt ---

typedef struct {
    const char *p;
    const double *x, *u;
    bool bad;
} Ev;

static double ev_sum(Ev *e);

static void ev_space(Ev *e) {
    while (*e->p == ' ') {
        e->p++;
    }
}

static double ev_atom(Ev *e) {
    ev_space(e);
    const char *p = e->p;
    if (*p == '(') {
        e->p++;
        double v = ev_sum(e);
        ev_space(e);
        if (*e->p != ')') {
            e->bad = true;
            return NAN;
        }
        e->p++;
        return v;
    }
    if (*p == '-') {
        e->p++;
        return -ev_atom(e);
    }
    if (isdigit((unsigned char)*p)) {
        char *end;
        double v = strtod(p, &end);
        e->p = end;
        return v;
    }
    if ((*p == 'x' || *p == 'u') && isdigit((unsigned char)p[1])) {
        char *end;
        long i = strtol(p + 1, &end, 10);
        e->p = end;
        return *p == 'x' ? e->x[i - 1] : e->u[i - 1];
    }
    static const struct {
        const char *name;
        double (*fn)(double);
    } fns[] = {{"sin", sin}, {"cos", cos}, {"sqrt", sqrt}};
    for (size_t k = 0; k < sizeof fns / sizeof fns[0]; k++) {
        size_t n = strlen(fns[k].name);
        if (strncmp(p, fns[k].name, n) == 0 && p[n] == '(') {
            e->p += n;
            return fns[k].fn(ev_atom(e));
        }
    }
    e->bad = true;
    return NAN;
}

static double ev_product(Ev *e) {
    double v = ev_atom(e);
    for (;;) {
        ev_space(e);
        if (*e->p == '*') {
            e->p++;
            v = v * ev_atom(e);
        } else if (*e->p == '/') {
            e->p++;
            v = v / ev_atom(e);
        } else {
            return v;
        }
    }
}

static double ev_sum(Ev *e) {
    double v = ev_product(e);
    for (;;) {
        ev_space(e);
        if (*e->p == '+') {
            e->p++;
            v = v + ev_product(e);
        } else if (*e->p == '-') {
            e->p++;
            v = v - ev_product(e);
        } else {
            return v;
        }
    }
}

// the expression of the line "name = ..." in text evaluated at x, u; NAN when missing or bad
static double ev_line(const char *text, const char *name, const double *x, const double *u) {
    char key[32];
    snprintf(key, sizeof key, "\n%s = ", name);
    const char *s = strstr(text, key);
    if (s == NULL) {
        return NAN;
    }
    Ev e = {.p = s + strlen(key), .x = x, .u = u};
    double v = ev_sum(&e);
    ev_space(&e);
    return e.bad || *e.p != '\n' ? NAN : v;
}

// --- the cases ---------------------------------------------------------------------------

static double urand(double a, double b) {
    return a + (b - a) * ((double)rand() / RAND_MAX);
}

static int load(Config *cfg, const char *scenario, char *err, size_t errsz) {
    cfg_defaults(cfg);
    if (cfg_load(cfg, SRC "/config.yaml", err, errsz) != 0) {
        return -1;
    }
    if (scenario && cfg_load_scenario(cfg, scenario, err, errsz) != 0) {
        return -1;
    }
    return cfg_finish(cfg, err, errsz);
}

// the text of def's model; NULL on failure (free() it)
static char *model_text(const SimDef *def, const ArchWiring *w) {
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    fputc('\n', f);
    int rc = arch_write_model(def, w, ARCH_LANG_TEXT, NULL, f);
    fclose(f);
    if (rc != 0) {
        free(buf);
        return NULL;
    }
    return buf;
}

// relative difference of a from b
static double rel(double a, double b) {
    return a == b ? 0.0 : fabs(a - b) / fmax(fabs(b), 1e-300);
}

typedef enum { WIRE_ROTORS, WIRE_TTOT_TAU, WIRE_ROTORS_HELD } Wire;

// random parameters, wiring wire, 200 random states and inputs: every derivative, the tension
// and every network input from the text equal the C model's to 1e-12 (relative)
static void check_wire(Wire wire, WinchModel winch) {
    Config *cfg = malloc(sizeof *cfg);
    char err[512];
    ENSURE(load(cfg, SRC "/controllers/relu_act.yaml", err, sizeof err) == 0);
    srand(1234 + (unsigned)wire * 7 + (unsigned)winch);
    double worst = 0.0;
    for (int trial = 0; trial < 24; trial++) {
        SimDef def = cfg->sim;
        Params *p = &def.params;
        p->m_q = urand(0.5, 3.0);
        p->m_p = urand(0.05, 2.0);
        p->I_q = urand(0.01, 0.1);
        p->d = urand(0.1, 0.4);
        p->g = urand(9.0, 10.0);
        p->winch = winch;
        p->winch_omega = urand(2.0, 30.0);
        bool aero = trial % 3 == 1, damp = trial % 4 >= 2;
        p->drag_q_lin = aero ? urand(0.0, 0.5) : 0.0;
        p->drag_q_quad = aero ? urand(0.0, 0.2) : 0.0;
        p->drag_p_lin = aero ? urand(0.0, 0.5) : 0.0;
        p->drag_p_quad = aero ? urand(0.0, 0.2) : 0.0;
        p->rope_damping = damp ? urand(0.0, 0.3) : 0.0;
        def.ref = (Reference){urand(-3, 3), urand(0, 8), urand(0.5, 3)};
        NnSpec *sp = &def.nn;
        static const unsigned char rotors[] = {NN_OUT_T1, NN_OUT_T2, NN_OUT_T3, NN_OUT_T4,
                                               NN_OUT_UL};
        static const unsigned char ttau[] = {NN_OUT_TTOT, NN_OUT_TAU, NN_OUT_UL};
        sp->nout = wire == WIRE_ROTORS ? 5 : wire == WIRE_TTOT_TAU ? 3 : 4;
        memcpy(sp->out, wire == WIRE_TTOT_TAU ? ttau : rotors, (size_t)sp->nout);
        for (int j = 0; j < sp->nout; j++) {
            // T_tot and tau given straight, so that the C model's sums can be matched exactly
            bool straight = wire == WIRE_TTOT_TAU && j < 2;
            sp->out_offset[j] = straight ? 0.0 : urand(-1, 5);
            sp->out_scale[j] = straight ? 1.0 : urand(0.01, 2);
        }
        // inputs: every signal but Q, with random normalisation
        sp->nin = 0;
        for (int s = 0; s < NN_SIG_COUNT; s++) {
            if (s != NN_SIG_Q) {
                sp->in[sp->nin] = (unsigned char)s;
                sp->in_offset[sp->nin] = trial % 2 ? urand(-1, 1) : 0.0;
                sp->in_scale[sp->nin] = trial % 2 ? urand(0.1, 3) : 1.0;
                sp->nin++;
            }
        }
        if (wire == WIRE_ROTORS_HELD || winch == WINCH_ALGEBRAIC) {
            def.gains[LOOP_L].kp = def.gains[LOOP_L].ki = def.gains[LOOP_L].kd = 0.0;
            if (winch == WINCH_ALGEBRAIC) {
                sp->nout = 4; // u_l held: the algebraic winch takes no u_l from the network
            }
        }
        ArchWiring w;
        int wr = arch_wiring(&def, &w, err, sizeof err);
        if (wr != 0) {
            h_report(__FILE__, __LINE__, "refused: %s", err);
            break;
        }
        char *text = model_text(&def, &w);
        ENSURE(text != NULL);
        DynConst dc = dyn_const(p);
        for (int k = 0; k < 200; k++) {
            State s;
            double lim[ST_COUNT][2] = {{-5, 5}, {0, 10},  {-0.6, 0.6}, {-3, 3}, {-3, 3},
                                       {-4, 4}, {0.2, 5}, {-1.2, 1.2}, {-1, 1}, {-3, 3}};
            for (int i = 0; i < ST_COUNT; i++) {
                s.s[i] = urand(lim[i][0], lim[i][1]);
            }
            double u[8];
            Input in = {{0}};
            if (wire == WIRE_TTOT_TAU) {
                // rotor pairs a, b: the T_tot and tau the C model makes of them
                double a = urand(0, 8), b = urand(0, 8);
                in.u[IN_T1] = in.u[IN_T2] = a;
                in.u[IN_T3] = in.u[IN_T4] = b;
                u[0] = (a + a) + (b + b);
                u[1] = p->d * ((b + b) - (a + a));
                u[2] = urand(-2, 2);
                in.u[IN_UL] = sp->out_offset[2] + sp->out_scale[2] * u[2];
            } else {
                for (int j = 0; j < sp->nout; j++) {
                    u[j] = urand(-3, 3);
                    double c = sp->out_offset[j] + sp->out_scale[j] * u[j];
                    in.u[sp->out[j] == NN_OUT_UL ? IN_UL : IN_T1 + (sp->out[j] - NN_OUT_T1)] = c;
                }
                if (w.ul_held) {
                    in.u[IN_UL] = w.ul_value;
                }
            }
            if (winch == WINCH_ALGEBRAIC) {
                s.s[ST_LD] = in.u[IN_UL];
            }
            DynCtx ctx = {.p = p, .c = &dc, .u = &in, .mode = TETHER_TAUT};
            dyn_ctx_finish(&ctx);
            State ds;
            double q = dyn_derivs(&ctx, &s, &ds);
            for (int i = 0; i < ST_COUNT; i++) {
                char name[16];
                snprintf(name, sizeof name, "dx%d", i + 1);
                double v = ev_line(text, name, s.s, u);
                if (!(rel(v, ds.s[i]) <= 1e-12)) {
                    h_report(__FILE__, __LINE__, "trial %d: %s = %.17g, the model %.17g", trial,
                             name, v, ds.s[i]);
                    free(text);
                    free(cfg);
                    return;
                }
                worst = fmax(worst, rel(v, ds.s[i]));
            }
            double qv = ev_line(text, "Q", s.s, u);
            ENSURE(rel(qv, q) <= 1e-12);
            // the network's inputs
            double sig[NN_IO_MAX], xin[NN_IO_MAX];
            CtrlIn ci = {.p = p, .meas = &s, .ref = &def.ref, .q = q};
            nnctrl_inputs(sp, &ci, sig, xin);
            for (int i = 0; i < sp->nin; i++) {
                char name[16];
                snprintf(name, sizeof name, "in%d", i + 1);
                ENSURE(rel(ev_line(text, name, s.s, u), xin[i]) <= 1e-12);
            }
        }
        free(text);
    }
    printf("  worst relative difference %.3g\n", worst);
    cfg_fini(cfg);
    free(cfg);
}

static void test_text_rotors(void) {
    check_wire(WIRE_ROTORS, WINCH_FIRST_ORDER);
}

static void test_text_ttot_tau(void) {
    check_wire(WIRE_TTOT_TAU, WINCH_FIRST_ORDER);
}

static void test_text_held_ul(void) {
    check_wire(WIRE_ROTORS_HELD, WINCH_FIRST_ORDER);
}

static void test_text_algebraic_winch(void) {
    check_wire(WIRE_ROTORS_HELD, WINCH_ALGEBRAIC);
}

// the .nnet written for relu_act.onnx, read back by the loader: the same float32 weights and
// the same outputs to float32 precision
static void test_nnet_round_trip(void) {
    char err[512];
    NnFileInfo info;
    Net *a = nn_load(SRC "/controllers/relu_act.onnx", &info, err, sizeof err);
    if (a == NULL && !nn_have_onnx()) {
        SKIP("no ONNX loader in this build");
    }
    ENSURE(a != NULL);
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    ENSURE(nn_nnet_write(a, f, err, sizeof err) == 0);
    fclose(f);
    Net *b = nn_load_bytes("relu_act.nnet", (const unsigned char *)buf, len, NULL, err, sizeof err);
    if (b == NULL) {
        h_report(__FILE__, __LINE__, "read back: %s", err);
        nn_free(a);
        free(buf);
        return;
    }
    // the dense layers of both, in order: the same weights once rounded to float32
    int ka = 0, kb = 0, ndense = 0;
    for (;;) {
        while (ka < a->nlayers && a->layers[ka].kind != NN_DENSE) {
            ka++;
        }
        while (kb < b->nlayers && b->layers[kb].kind != NN_DENSE) {
            kb++;
        }
        if (ka == a->nlayers || kb == b->nlayers) {
            break;
        }
        const NnLayer *la = &a->layers[ka++], *lb = &b->layers[kb++];
        ENSURE(la->n_in == lb->n_in && la->n_out == lb->n_out);
        for (int i = 0; i < la->n_in * la->n_out; i++) {
            ENSURE((float)la->w[i] == (float)lb->w[i]);
        }
        for (int j = 0; j < la->n_out; j++) {
            ENSURE((float)la->b[j] == (float)lb->b[j]);
        }
        ndense++;
    }
    ENSURE(ndense == 3 && ka == a->nlayers && kb == b->nlayers);
    double scratch[NN_SCRATCH_MAX], x[16], ya[8], yb[8];
    srand(99);
    for (int k = 0; k < 1000; k++) {
        for (int i = 0; i < a->n_in; i++) {
            x[i] = urand(-5, 5);
        }
        nn_eval(a, x, ya, scratch);
        nn_eval(b, x, yb, scratch);
        for (int j = 0; j < a->n_out; j++) {
            ENSURE(fabs(ya[j] - yb[j]) <= 1.2e-7 * (fabs(ya[j]) + 1e-3));
        }
    }
    nn_free(a);
    nn_free(b);
    free(buf);
}

// a network the format cannot hold is refused naming the layer
static void test_nnet_refuses_tanh(void) {
    char err[512];
    Net *a = nn_load(SRC "/controllers/mlp_bench.onnx", NULL, err, sizeof err);
    if (a == NULL && !nn_have_onnx()) {
        SKIP("no ONNX loader in this build");
    }
    ENSURE(a != NULL);
    ENSURE(nn_nnet_write(a, NULL, err, sizeof err) != 0);
    ENSURE_CONTAINS(err, "tanh");
    nn_free(a);
}

// wirings that are not one ODE sampled every period: refused, saying why
static void test_wiring_refused(void) {
    Config *cfg = malloc(sizeof *cfg);
    char err[512];
    ArchWiring w;
    ENSURE(load(cfg, SRC "/controllers/pd_outer_unsafe.yaml", err, sizeof err) == 0);
    ENSURE(arch_wiring(&cfg->sim, &w, err, sizeof err) != 0);
    ENSURE_CONTAINS(err, "theta_ref");
    cfg_fini(cfg);
    ENSURE(load(cfg, SRC "/controllers/bc_delivery.yaml", err, sizeof err) == 0);
    ENSURE(arch_wiring(&cfg->sim, &w, err, sizeof err) != 0);
    ENSURE_CONTAINS(err, "l loop");
    cfg_fini(cfg);
    ENSURE(load(cfg, NULL, err, sizeof err) == 0);
    ENSURE(arch_wiring(&cfg->sim, &w, err, sizeof err) != 0);
    ENSURE_CONTAINS(err, "not a network");
    cfg_fini(cfg);
    ENSURE(load(cfg, SRC "/controllers/relu_act.yaml", err, sizeof err) == 0);
    ENSURE(arch_wiring(&cfg->sim, &w, err, sizeof err) == 0);
    ENSURE(w.rotors && !w.ul_held && w.period == 0.05 && w.nu == 5);
    SimDef d = cfg->sim;
    d.params.tension = TENSION_ITERATE;
    ENSURE(arch_wiring(&d, &w, err, sizeof err) != 0);
    d = cfg->sim;
    d.params.winch = WINCH_ALGEBRAIC;
    ENSURE(arch_wiring(&d, &w, err, sizeof err) != 0);
    ENSURE_CONTAINS(err, "impulse");
    d = cfg->sim;
    d.disturb.wind[0] = 1.0;
    ENSURE(arch_wiring(&d, &w, err, sizeof err) != 0);
    d = cfg->sim;
    d.shield.enabled = true;
    ENSURE(arch_wiring(&d, &w, err, sizeof err) != 0);
    cfg_fini(cfg);
    free(cfg);
}

static const TestCase cases[] = {
    {"text_rotors", test_text_rotors},         {"text_ttot_tau", test_text_ttot_tau},
    {"text_held_ul", test_text_held_ul},       {"text_algebraic_winch", test_text_algebraic_winch},
    {"nnet_round_trip", test_nnet_round_trip}, {"nnet_refuses_tanh", test_nnet_refuses_tanh},
    {"wiring_refused", test_wiring_refused},   {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
