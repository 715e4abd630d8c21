// The dynamics.c that quadtether export --format arch writes for controllers/relu_act.yaml
// (generated at build time, compiled into this test) against the C model: dynamics(), tension()
// and observe() at random states and inputs equal dyn_derivs, its tension and nnctrl_inputs to
// 1e-12 (relative). Built twice: plain, and with EXPORT_SETS (comma-separated KEY=VALUE, the
// --set options the export was given: drag and rope damping).
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config/config.h"
#include "core/dynamics.h"
#include "core/nnctrl.h"
#include "harness.h"

#define SRC QT_SOURCE_DIR

// the exported file's functions
void dynamics(const double x[10], const double u[5], double dx[10]);
double tension(const double x[10], const double u[5]);
void observe(const double x[10], double in[10]);

static double urand(double a, double b) {
    return a + (b - a) * ((double)rand() / RAND_MAX);
}

static double rel(double a, double b) {
    return a == b ? 0.0 : fabs(a - b) / fmax(fabs(b), 1e-300);
}

static void test_compiled_dynamics(void) {
    Config *cfg = malloc(sizeof *cfg);
    char err[512];
    cfg_defaults(cfg);
    ENSURE(cfg_load(cfg, SRC "/config.yaml", err, sizeof err) == 0);
    ENSURE(cfg_load_scenario(cfg, SRC "/controllers/relu_act.yaml", err, sizeof err) == 0);
#ifdef EXPORT_SETS
    static char sets[] = EXPORT_SETS;
    for (char *a = strtok(sets, ","); a != NULL; a = strtok(NULL, ",")) {
        ENSURE(cfg_set(cfg, a, err, sizeof err) == 0);
    }
    ENSURE(cfg->sim.params.rope_damping > 0 && cfg->sim.params.drag_p_quad > 0);
#endif
    ENSURE(cfg_finish(cfg, err, sizeof err) == 0);
    const SimDef *d = &cfg->sim;
    const NnSpec *sp = &d->nn;
    ENSURE(sp->nout == 5 && sp->nin == 10);
    DynConst dc = dyn_const(&d->params);
    srand(4321);
    double worst = 0.0;
    for (int k = 0; k < 5000; k++) {
        State s;
        double lim[ST_COUNT][2] = {{-5, 5}, {0, 10},  {-0.6, 0.6}, {-3, 3}, {-3, 3},
                                   {-4, 4}, {0.2, 5}, {-1.2, 1.2}, {-1, 1}, {-3, 3}};
        for (int i = 0; i < ST_COUNT; i++) {
            s.s[i] = urand(lim[i][0], lim[i][1]);
        }
        double u[5];
        Input in;
        for (int j = 0; j < 5; j++) {
            u[j] = urand(-300, 300);
            in.u[j] = sp->out_offset[j] + sp->out_scale[j] * u[j]; // T1..T4, u_l in order
        }
        DynCtx ctx = {.p = &d->params, .c = &dc, .u = &in, .mode = TETHER_TAUT};
        dyn_ctx_finish(&ctx);
        State ds;
        double q = dyn_derivs(&ctx, &s, &ds);
        double dx[10];
        dynamics(s.s, u, dx);
        for (int i = 0; i < ST_COUNT; i++) {
            worst = fmax(worst, rel(dx[i], ds.s[i]));
            ENSURE(rel(dx[i], ds.s[i]) <= 1e-12);
        }
        ENSURE(rel(tension(s.s, u), q) <= 1e-12);
        double sig[NN_IO_MAX], xin[NN_IO_MAX], o[10];
        CtrlIn ci = {.p = &d->params, .meas = &s, .ref = &d->ref, .q = q};
        nnctrl_inputs(sp, &ci, sig, xin);
        observe(s.s, o);
        for (int i = 0; i < 10; i++) {
            ENSURE(rel(o[i], xin[i]) <= 1e-12);
        }
    }
    printf("  worst relative difference %.3g\n", worst);
    cfg_fini(cfg);
    free(cfg);
}

static const TestCase cases[] = {
    {"compiled_dynamics", test_compiled_dynamics},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
