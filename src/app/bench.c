// quadtether bench: RK4 steps per second of model plus controller on the config's scenario.
#include "commands.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli.h"
#include "core/simbare.h"

// the target on a 2-core machine [steps/s]
#define BENCH_TARGET 5e6

// a network evaluation's target on one core of a 2-core machine [s] (10-64-64-5 tanh)
#define BENCH_NN_TARGET 0.5e-6

static const char bench_usage[] =
    "usage: " PROG " bench [--steps N] [--repeat R] [--controller TYPE] [--config FILE]\n"
    "                      [--scenario NAME] [--set KEY=VALUE]\n"
    "Time N RK4 steps (default 2000000) of model plus controller on the config's scenario,\n"
    "R times (default 5), and print steps/s and ns/step of the best and median runs, and the\n"
    "ratio to a bare loop of the same model and controller without the per-step bookkeeping\n"
    "(alternated with the full step in the same run).\n"
    "--controller TYPE flies pid, open_loop or nn (controller.type). With a network configured\n"
    "(controller.nn.model) it also times one network evaluation alone, e.g.\n"
    "  " PROG " bench --scenario controllers/mlp_bench.yaml   (a 10-64-64-5 tanh network)\n";

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

// time one evaluation of cfg's network on inputs that change every call, best and median of
// repeat runs of a million evaluations each
static void bench_network(const Config *cfg, long repeat) {
    const Net *net = cfg->net;
    enum { EVALS = 1000000 };
    static double scratch[NN_SCRATCH_MAX];
    double x[NN_WIDTH_MAX], y[NN_WIDTH_MAX], secs[100], sink = 0.0;
    for (int i = 0; i < net->n_in; i++) {
        x[i] = 0.1 * (i + 1);
    }
    for (long r = 0; r < repeat; r++) {
        double t0 = cli_now();
        for (long k = 0; k < EVALS; k++) {
            x[k % net->n_in] += 1e-9; // a new input each time, so nothing is hoisted
            nn_eval(net, x, y, scratch);
            sink += y[0];
        }
        secs[r] = cli_now() - t0;
    }
    qsort(secs, (size_t)repeat, sizeof secs[0], cmp_double);
    double best = secs[0] / EVALS, median = secs[repeat / 2] / EVALS;
    int dense = 0;
    for (int k = 0; k < net->nlayers; k++) {
        dense += net->layers[k].kind == NN_DENSE;
    }
    printf("network %s: %d inputs, %d outputs, %d layers (%d dense), %s kernels, sha256 %.12s\n",
           cfg->nn_model_path, net->n_in, net->n_out, net->nlayers, dense, nn_kernel_name(),
           cfg->nn_info.sha256);
    printf("eval    best %.1f ns  median %.1f ns per evaluation (%d x %ld runs)%s\n", best * 1e9,
           median * 1e9, EVALS, repeat, isfinite(sink) ? "" : " (outputs not finite)");
    printf("ratio   %.2fx the 0.5 us target for a 10-64-64-5 tanh network (median)\n",
           BENCH_NN_TARGET / median);
}

int cmd_bench(int argc, char **argv) {
    CliCommon common = {0};
    const char *steps_s = NULL, *repeat_s = NULL, *ctrl = NULL;
    const CliOpt opts[] = {{"--steps", &steps_s, NULL},
                           {"--repeat", &repeat_s, NULL},
                           {"--controller", &ctrl, NULL},
                           {0}};
    int pr = cli_parse(argc, argv, "bench", bench_usage, &common, opts);
    if (pr != 0) {
        return pr == 1 ? 0 : 2;
    }
    long steps = 2000000, repeat = 5;
    if (steps_s && (cli_long("--steps", steps_s, &steps) != 0 || steps < 1)) {
        fprintf(stderr, PROG " bench: --steps needs a positive whole number\n");
        return 2;
    }
    if (repeat_s && (cli_long("--repeat", repeat_s, &repeat) != 0 || repeat < 1 || repeat > 100)) {
        fprintf(stderr, PROG " bench: --repeat needs a whole number in 1..100\n");
        return 2;
    }
    char ctrl_set[96];
    const char *extra[2] = {NULL, NULL};
    if (ctrl != NULL) {
        snprintf(ctrl_set, sizeof ctrl_set, "controller.type=%.60s", ctrl);
        extra[0] = ctrl_set;
    }
    Config cfg;
    int rc = cli_load_config(&common, extra, NULL, &cfg);
    if (rc != 0) {
        return rc;
    }
    if (cfg.net != NULL) {
        bench_network(&cfg, repeat);
    }
    Sim *sim = malloc(sizeof *sim);
    if (sim == NULL || sim_init(sim, &cfg.sim) != 0) {
        fprintf(stderr, PROG " bench: %s\n", sim ? sim->reason : "out of memory");
        free(sim);
        cfg_fini(&cfg);
        return 2;
    }
    // the full step and the bare loop of the same model and controller, alternated so that
    // both see the same machine
    double secs[100], bare[100], sink = 0.0;
    for (long r = 0; r < repeat; r++) {
        sim_reset(sim);
        double t0 = cli_now();
        for (long k = 0; k < steps; k++) {
            if (sim_step(sim) != SIM_OK) {
                fprintf(stderr, PROG " bench: run stopped: %s\n", sim->reason);
                free(sim);
                cfg_fini(&cfg);
                return 1;
            }
        }
        secs[r] = cli_now() - t0;
        sim_reset(sim);
        t0 = cli_now();
        sink += sim_bare_run(sim, steps);
        bare[r] = cli_now() - t0;
    }
    sim_reset(sim);
    qsort(secs, (size_t)repeat, sizeof secs[0], cmp_double);
    qsort(bare, (size_t)repeat, sizeof bare[0], cmp_double);
    double best = secs[0], median = secs[repeat / 2];
    printf("bench: %ld steps x %ld runs, model + %s controller, dt %g s, %s tension, %s winch\n",
           steps, repeat, sim->ctrl.ops->name, cfg.sim.dt,
           cfg.sim.params.tension == TENSION_EXACT ? "exact" : "iterated",
           cfg.sim.params.winch == WINCH_FIRST_ORDER ? "first-order" : "algebraic");
    printf("best    %.3f Msteps/s  %.1f ns/step\n", (double)steps / best / 1e6,
           best / (double)steps * 1e9);
    printf("median  %.3f Msteps/s  %.1f ns/step\n", (double)steps / median / 1e6,
           median / (double)steps * 1e9);
    printf("ratio   %.2fx the 5 Msteps/s target (median)\n", (double)steps / median / BENCH_TARGET);
    printf("bare    best %.1f ns/step  median %.1f ns/step: model, RK4 and controller alone%s\n",
           bare[0] / (double)steps * 1e9, bare[repeat / 2] / (double)steps * 1e9,
           isfinite(sink) ? "" : " (state not finite)");
    printf("full    %.2fx the bare loop (best to best), %.2fx (median to median); target 1.25\n",
           best / bare[0], median / bare[repeat / 2]);
    free(sim);
    cfg_fini(&cfg);
    return 0;
}
