// quadtether bench: RK4 steps per second of model plus controller on the config's scenario.
#include "commands.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli.h"
#include "core/simbatch.h"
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
    "  " PROG " bench --scenario controllers/mlp_bench.yaml   (a 10-64-64-5 tanh network)\n"
    "--batch N times N flights of the config stepped together (core/simbatch.h) instead: each\n"
    "flight its own seed and x reference, --steps steps of each (default 2000), on the scalar\n"
    "path; the vector path (AVX-512 and AVX2 kernels, exact trig) on one thread and on\n"
    "--threads T threads (default 2); with the stages' trig by rotation (rotate); with no\n"
    "trig at all (a ceiling: not the model); and on the SSE2 and generic kernels. The rows\n"
    "alternate run by run; each prints M flight-steps/s, the ratio to the scalar path (and\n"
    "to one thread), on one thread the same per second of its CPU time (cpu: what the row\n"
    "costs a core on a shared machine), and the shares of flight-steps integrated on the\n"
    "vector path and run whole in packs.\n"
    "--shield times the runtime shield (controller.shield, turned on): the run with and without\n"
    "it, alternated, over --steps steps (default 20000), and prints what one check costs and\n"
    "the share of one core it takes at 1x, e.g.\n"
    "  " PROG
    " bench --shield --scenario controllers/mlp_bench.yaml --set controller.nn.period=0.02\n";

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

// one thread's share of a batch: its flights stepped the whole run (a cache line of its own,
// so that the threads share no line they write)
typedef struct {
    _Alignas(64) SimBatch *b;
    int from, to;
    long steps;
    SimBatchCount cnt;
} BenchShare;

static void *bench_share_run(void *arg) {
    BenchShare *sh = arg;
    simbatch_run_range(sh->b, sh->from, sh->to, sh->steps, &sh->cnt);
    return NULL;
}

// seconds for steps steps of every flight of b from t = 0, the flights split over threads at
// packs; *cnt gets the flight-steps by path
// this thread's CPU time [s]: on a shared machine, what a one-thread row cost its core
static double bench_cpu_now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

// seconds of wall time for one run of b over threads threads; *cpu gets the calling thread's
// CPU seconds
static double bench_batch_once(SimBatch *b, long steps, int threads, SimBatchCount *cnt,
                               double *cpu) {
    enum { THREADS_MAX = 64 };
    static BenchShare sh[THREADS_MAX];
    pthread_t th[THREADS_MAX];
    simbatch_reset(b);
    double t0 = cli_now(), c0 = bench_cpu_now();
    int started = 0;
    for (int k = 0; k < threads; k++) {
        sh[k] = (BenchShare){.b = b, .steps = steps};
        simbatch_share(b, k, threads, &sh[k].from, &sh[k].to);
        if (k > 0 && pthread_create(&th[k], NULL, bench_share_run, &sh[k]) == 0) {
            started |= 1 << k;
        } else if (k > 0) {
            bench_share_run(&sh[k]); // no thread: this one does it
        }
    }
    bench_share_run(&sh[0]);
    *cnt = sh[0].cnt;
    for (int k = 1; k < threads; k++) {
        if (started & (1 << k)) {
            pthread_join(th[k], NULL);
        }
        cnt->vec += sh[k].cnt.vec;
        cnt->sca += sh[k].cnt.sca;
        cnt->pack += sh[k].cnt.pack;
    }
    *cpu = bench_cpu_now() - c0;
    return cli_now() - t0;
}

// one row of bench --batch: a path, its kernels, its trig and its threads
typedef struct {
    const char *label;
    SimBatchPath path;
    SimBatchIsa isa;
    SimBatchTrig trig;
    int threads; // 0: --threads
} BenchBatchRow;

// bench --batch: flights of cfg stepped together on each path, best and median of repeat;
// the rows alternate run by run (the machine's load falls on all of them alike)
static int bench_batch(const Config *cfg, int n, long steps, long repeat, int threads) {
    const BenchBatchRow rows[] = {
        {"scalar", SIMBATCH_PATH_SCALAR, SIMBATCH_ISA_AVX2, SIMBATCH_TRIG_EXACT, 1},
        {"vector", SIMBATCH_PATH_VECTOR, SIMBATCH_ISA_AVX512, SIMBATCH_TRIG_EXACT, 1},
        {"vector", SIMBATCH_PATH_VECTOR, SIMBATCH_ISA_AVX512, SIMBATCH_TRIG_EXACT, 0},
        {"rotate", SIMBATCH_PATH_VECTOR, SIMBATCH_ISA_AVX512, SIMBATCH_TRIG_ROTATE, 1},
        {"no-trig", SIMBATCH_PATH_VECTOR, SIMBATCH_ISA_AVX512, SIMBATCH_TRIG_NONE, 1},
        {"vector", SIMBATCH_PATH_VECTOR, SIMBATCH_ISA_AVX2, SIMBATCH_TRIG_EXACT, 1},
        {"vector", SIMBATCH_PATH_VECTOR, SIMBATCH_ISA_AVX2, SIMBATCH_TRIG_EXACT, 0},
        {"rotate", SIMBATCH_PATH_VECTOR, SIMBATCH_ISA_AVX2, SIMBATCH_TRIG_ROTATE, 1},
        {"rotate", SIMBATCH_PATH_VECTOR, SIMBATCH_ISA_AVX2, SIMBATCH_TRIG_ROTATE, 0},
        {"no-trig", SIMBATCH_PATH_VECTOR, SIMBATCH_ISA_AVX2, SIMBATCH_TRIG_NONE, 1},
        {"vector", SIMBATCH_PATH_VECTOR, SIMBATCH_ISA_SSE2, SIMBATCH_TRIG_EXACT, 1},
        {"vector", SIMBATCH_PATH_VECTOR, SIMBATCH_ISA_GENERIC, SIMBATCH_TRIG_EXACT, 1},
    };
    enum { NROWS = sizeof rows / sizeof rows[0] };
    SimDef *defs = malloc((size_t)n * sizeof *defs);
    SimBatch b;
    bool ok[NROWS] = {0};
    double secs[NROWS][100], cpus[NROWS][100];
    SimBatchCount cnt[NROWS] = {0};
    char err[256];
    if (defs == NULL) {
        fprintf(stderr, PROG " bench: out of memory\n");
        return 1;
    }
    for (int i = 0; i < n; i++) {
        defs[i] = cfg->sim;
        defs[i].seed = cfg->sim.seed + (uint64_t)i;
        defs[i].ref.x += 0.001 * (i % 100); // each flight its own reference
    }
    printf("batch: %d flights x %ld steps x %ld runs, model + %s controller, dt %g s; rows "
           "alternate run by run\n",
           n, steps, repeat,
           ctrl_kinds[cfg->sim.nn.net != NULL ? CTRL_NN : cfg->sim.controller].ops->name,
           cfg->sim.dt);
    // one batch at a time (1024 flights are some 130 MB), set up outside the timing
    for (long k = 0; k < repeat; k++) {
        for (int r = 0; r < NROWS; r++) {
            if (simbatch_init(&b, defs, n, rows[r].path, err, sizeof err) != 0) {
                fprintf(stderr, PROG " bench: %s\n", err);
                free(defs);
                return 2;
            }
            ok[r] =
                rows[r].path == SIMBATCH_PATH_SCALAR || (simbatch_set_isa(&b, rows[r].isa) == 0 &&
                                                         simbatch_set_trig(&b, rows[r].trig) == 0);
            if (ok[r]) {
                int th = rows[r].threads > 0 ? rows[r].threads : threads;
                secs[r][k] = bench_batch_once(&b, steps, th, &cnt[r], &cpus[r][k]);
            }
            simbatch_free(&b);
        }
    }
    double fs = (double)n * (double)steps, med[NROWS] = {0};
    for (int r = 0; r < NROWS; r++) {
        int th = rows[r].threads > 0 ? rows[r].threads : threads;
        const char *isa =
            rows[r].path == SIMBATCH_PATH_SCALAR ? "-" : simbatch_isa_names[rows[r].isa];
        if (!ok[r]) {
            printf("%-7s %-7s %d thread%s  (not on this machine or build)\n", rows[r].label, isa,
                   th, th > 1 ? "s" : " ");
            continue;
        }
        qsort(secs[r], (size_t)repeat, sizeof secs[r][0], cmp_double);
        qsort(cpus[r], (size_t)repeat, sizeof cpus[r][0], cmp_double);
        double best = fs / secs[r][0] / 1e6;
        med[r] = fs / secs[r][repeat / 2] / 1e6;
        unsigned long long all = cnt[r].vec + cnt[r].sca;
        printf("%-7s %-7s %d thread%s  best %6.3f  median %6.3f M flight-steps/s  %5.2fx scalar",
               rows[r].label, isa, th, th > 1 ? "s" : " ", best, med[r],
               med[0] > 0.0 ? med[r] / med[0] : 0.0);
        // the same row on one thread, for the threaded ones
        for (int o = 0; o < r && th > 1; o++) {
            if (rows[o].trig == rows[r].trig && rows[o].isa == rows[r].isa &&
                rows[o].threads == 1 && rows[o].path == rows[r].path && med[o] > 0.0) {
                printf("  %4.2fx one thread", med[r] / med[o]);
            }
        }
        if (th == 1) {
            printf("  cpu median %6.3f", fs / cpus[r][repeat / 2] / 1e6);
        }
        printf("  vector %.1f %%  in packs %.1f %%\n",
               all > 0 ? 100.0 * (double)cnt[r].vec / (double)all : 0.0,
               all > 0 ? 100.0 * (double)cnt[r].pack / (double)all : 0.0);
    }
    free(defs);
    return 0;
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

// seconds for steps steps of sim from t = 0 with the shield on or off; -1 when it stopped
static double bench_shield_once(Sim *sim, long steps, bool on) {
    sim_reset(sim);
    sim_set_shield(sim, on);
    double t0 = cli_now();
    for (long k = 0; k < steps; k++) {
        if (sim_step(sim) != SIM_OK) {
            return -1.0;
        }
    }
    return cli_now() - t0;
}

// the shield's cost: the same flight with and without it, alternated so that both see the
// same machine; the difference over the checks is what one check costs (the look-ahead and
// the fallback's shadow update)
static int bench_shield(Sim *sim, long steps, long repeat) {
    double on[100], off[100];
    for (long r = 0; r < repeat; r++) {
        on[r] = bench_shield_once(sim, steps, true);
        off[r] = bench_shield_once(sim, steps, false);
        if (on[r] < 0.0 || off[r] < 0.0) {
            fprintf(stderr, PROG " bench: run stopped: %s\n", sim->reason);
            return 1;
        }
    }
    bench_shield_once(sim, steps, true); // for the counts of one run with the shield
    const Shield *sh = &sim->shield;
    const ShieldDef *d = &sim->def.shield;
    qsort(on, (size_t)repeat, sizeof on[0], cmp_double);
    qsort(off, (size_t)repeat, sizeof off[0], cmp_double);
    double flight = (double)steps * sim->def.dt, checks = (double)sh->checks;
    double per = checks > 0 ? (on[repeat / 2] - off[repeat / 2]) / checks : 0.0;
    double best = checks > 0 ? (on[0] - off[0]) / checks : 0.0;
    printf("shield: %ld steps (%g s of flight) x %ld runs, model + %s controller, a check every "
           "%g s, horizon %g s at dt %g s, fallback %s\n",
           steps, flight, repeat, sim->ctrl.ops->name, (double)sh->every * sim->def.control_dt,
           d->horizon, d->dt, shield_fallback_names[d->fallback]);
    printf("checks  %lu in a run, %lu intervention%s, the primary flew %.1f %% of the time\n",
           sh->checks, sh->interventions, sh->interventions == 1 ? "" : "s",
           100.0 * sh->t_primary / fmax(sh->t_primary + sh->t_fallback, 1e-12));
    printf("check   best %.1f us  median %.1f us per check (the run with the shield less the run "
           "without, over the checks)\n",
           best * 1e6, per * 1e6);
    printf("core    the shield %.2f %% of one core at 1x (median), the whole run with it %.2f %%; "
           "target under 10 %%\n",
           100.0 * per * checks / flight, 100.0 * on[repeat / 2] / flight);
    return 0;
}

int cmd_bench(int argc, char **argv) {
    CliCommon common = {0};
    const char *steps_s = NULL, *repeat_s = NULL, *ctrl = NULL, *batch_s = NULL, *threads_s = NULL;
    bool shield = false;
    const CliOpt opts[] = {{"--steps", &steps_s, NULL},
                           {"--repeat", &repeat_s, NULL},
                           {"--controller", &ctrl, NULL},
                           {"--batch", &batch_s, NULL},
                           {"--threads", &threads_s, NULL},
                           {"--shield", NULL, &shield},
                           {0}};
    int pr = cli_parse(argc, argv, "bench", bench_usage, &common, opts);
    if (pr != 0) {
        return pr == 1 ? 0 : 2;
    }
    long steps = batch_s != NULL ? 2000 : (shield ? 20000 : 2000000), repeat = 5, nbatch = 0,
         threads = 2;
    if (batch_s && (cli_long("--batch", batch_s, &nbatch) != 0 || nbatch < 1 || nbatch > 100000)) {
        fprintf(stderr, PROG " bench: --batch needs a whole number of flights in 1..100000\n");
        return 2;
    }
    if (threads_s &&
        (cli_long("--threads", threads_s, &threads) != 0 || threads < 1 || threads > 64)) {
        fprintf(stderr, PROG " bench: --threads needs a whole number in 1..64\n");
        return 2;
    }
    if (steps_s && (cli_long("--steps", steps_s, &steps) != 0 || steps < 1)) {
        fprintf(stderr, PROG " bench: --steps needs a positive whole number\n");
        return 2;
    }
    if (repeat_s && (cli_long("--repeat", repeat_s, &repeat) != 0 || repeat < 1 || repeat > 100)) {
        fprintf(stderr, PROG " bench: --repeat needs a whole number in 1..100\n");
        return 2;
    }
    char ctrl_set[96];
    const char *extra[3] = {NULL, NULL, NULL};
    int nextra = 0;
    if (ctrl != NULL) {
        snprintf(ctrl_set, sizeof ctrl_set, "controller.type=%.60s", ctrl);
        extra[nextra++] = ctrl_set;
    }
    if (shield) {
        extra[nextra++] = "controller.shield.enabled=true";
    }
    Config cfg;
    int rc = cli_load_config(&common, extra, NULL, &cfg, NULL);
    if (rc != 0) {
        return rc;
    }
    if (nbatch > 0) {
        rc = bench_batch(&cfg, (int)nbatch, steps, repeat, (int)threads);
        cfg_fini(&cfg);
        return rc;
    }
    if (cfg.net != NULL && !shield) {
        bench_network(&cfg, repeat);
    }
    Sim *sim = malloc(sizeof *sim);
    if (sim == NULL || sim_init(sim, &cfg.sim) != 0) {
        fprintf(stderr, PROG " bench: %s\n", sim ? sim->reason : "out of memory");
        free(sim);
        cfg_fini(&cfg);
        return 2;
    }
    if (shield) {
        rc = bench_shield(sim, steps, repeat);
        free(sim);
        cfg_fini(&cfg);
        return rc;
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
