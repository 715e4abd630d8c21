// quadtether bench: RK4 steps per second of model plus controller on the config's scenario.
#include "commands.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli.h"

// the target on a 2-core machine [steps/s]
#define BENCH_TARGET 5e6

static const char bench_usage[] =
    "usage: " PROG " bench [--steps N] [--repeat R] [--config FILE] [--set KEY=VALUE]\n"
    "Time N RK4 steps (default 2000000) of model plus controller on the config's scenario,\n"
    "R times (default 5), and print steps/s and ns/step of the best and median runs.\n";

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

int cmd_bench(int argc, char **argv) {
    CliCommon common = {0};
    long steps = 2000000, repeat = 5;
    for (int i = 0; i < argc; i++) {
        const char *v;
        int r;
        if ((r = cli_common(argc, argv, &i, &common)) != 0) {
            if (r < 0) {
                return 2;
            }
        } else if ((r = cli_value(argc, argv, &i, "--steps", &v)) != 0) {
            if (r < 0 || cli_long("--steps", v, &steps) != 0 || steps < 1) {
                fprintf(stderr, PROG " bench: --steps needs a positive whole number\n");
                return 2;
            }
        } else if ((r = cli_value(argc, argv, &i, "--repeat", &v)) != 0) {
            if (r < 0 || cli_long("--repeat", v, &repeat) != 0 || repeat < 1 || repeat > 100) {
                fprintf(stderr, PROG " bench: --repeat needs a whole number in 1..100\n");
                return 2;
            }
        } else if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            fputs(bench_usage, stdout);
            return 0;
        } else {
            fprintf(stderr, PROG " bench: unknown option '%s' (see " PROG " bench --help)\n",
                    argv[i]);
            return 2;
        }
    }
    Config cfg;
    int rc = cli_load_config(&common, NULL, NULL, &cfg);
    if (rc != 0) {
        return rc;
    }
    Sim *sim = malloc(sizeof *sim);
    if (sim == NULL || sim_init(sim, &cfg.sim) != 0) {
        fprintf(stderr, PROG " bench: %s\n", sim ? sim->reason : "out of memory");
        free(sim);
        cfg_fini(&cfg);
        return 2;
    }
    double secs[100];
    for (long r = 0; r < repeat; r++) {
        sim_reset(sim);
        double t0 = now_s();
        for (long k = 0; k < steps; k++) {
            if (sim_step(sim) != SIM_OK) {
                fprintf(stderr, PROG " bench: run stopped: %s\n", sim->reason);
                free(sim);
                cfg_fini(&cfg);
                return 1;
            }
        }
        secs[r] = now_s() - t0;
    }
    qsort(secs, (size_t)repeat, sizeof secs[0], cmp_double);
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
    free(sim);
    cfg_fini(&cfg);
    return 0;
}
