// quadtether verify-net: is a one-step property of the configured network true for every input
// in a box? Certified bounds with input splitting (src/verify), or a counterexample.
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "io/json.h"
#include "verify/verify.h"
#include "verify_cli.h"

static const char verify_usage[] =
    "usage: " PROG " verify-net --config F [--scenario S] --box SIGNAL=[a,b] ...\n"
    "                            [--at SIGNAL=v ...] --require 'OUTPUT in [lo,hi]' ...\n"
    "                            [--splits N] [--jobs J] [--summary text|json]\n"
    "Prove that for every input in the box the network of controller.nn gives commands inside\n"
    "the requirements (verified, with certified bounds), or find an input that breaks one\n"
    "(falsified), or say unknown with the best bounds reached.\n"
    "\n"
    "  --box SIGNAL=[a,b]        a signal of controller.nn.inputs over [a,b], before the input\n"
    "                            normalisation (repeatable)\n"
    "  --at SIGNAL=v             a signal not boxed, held at v (every input is boxed or held)\n"
    "  --require 'OUT in [lo,hi]' a command of controller.nn.outputs, after output_offset and\n"
    "                            output_scale, must lie in [lo,hi] (inf allowed; repeatable)\n"
    "  --splits N                most bisections of the box (default 20000)\n"
    "  --jobs J                  threads (default 1)\n"
    "  --samples N               random inputs tried before splitting (default 1000)\n"
    "  --seed S                  their seed (default 1)\n"
    "  --summary FORMAT          text (default) or json on stdout\n"
    "  --config, --scenario, --set as for run\n"
    "\n"
    "The last text line is VNN-COMP's result: holds, violated or unknown and the time [s].\n"
    "Exit status: 0 on any verdict, 1 runtime failure, 2 usage, config or property error.\n";

int verify_cli_words(int argc, char **argv, VerifyWords *w, char **rest, int *nrest) {
    memset(w, 0, sizeof *w);
    *nrest = 0;
    for (int i = 0; i < argc; i++) {
        static const char *const names[] = {"--box", "--at", "--require"};
        int which = -1;
        const char *val = NULL;
        for (int k = 0; k < 3 && which < 0; k++) {
            int r = cli_value(argc, argv, &i, names[k], &val);
            if (r < 0) {
                return 2;
            }
            which = r == 1 ? k : -1;
        }
        if (which < 0) {
            rest[(*nrest)++] = argv[i];
            continue;
        }
        int *n = which == 0 ? &w->nbox : which == 1 ? &w->nat : &w->nreq;
        int max = which == 2 ? VERIFY_REQ_MAX : NN_IO_MAX;
        if (*n >= max) {
            fprintf(stderr, PROG ": %s: at most %d of them\n", names[which], max);
            return 2;
        }
        const char **slot = which == 0 ? w->box : which == 1 ? w->at : w->req;
        slot[(*n)++] = val;
    }
    rest[*nrest] = NULL;
    return 0;
}

int verify_cli_property(const NnSpec *spec, const VerifyWords *w, VerifyProperty *p) {
    char err[1024];
    if (verify_property_parse(spec, w, p, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        return 2;
    }
    return 0;
}

static void json_range(double a, double b) {
    putchar('[');
    io_json_num(stdout, IO_JSON_EXACT, a);
    fputs(", ", stdout);
    io_json_num(stdout, IO_JSON_EXACT, b);
    putchar(']');
}

static void print_json(const Config *cfg, const VerifyProperty *p, const VerifyResult *res,
                       const VerifyJob *job, double wall) {
    const NnSpec *spec = &cfg->sim.nn;
    printf("{\"verdict\": \"%s\", \"vnncomp\": \"%s\", \"network\": \"%s\", \"sha256\": \"%s\", "
           "\"inputs\": {",
           verify_verdict_names[res->verdict], verify_vnncomp_names[res->verdict],
           cfg->nn_model_path, cfg->nn_info.sha256);
    for (int i = 0; i < p->nin; i++) {
        printf("%s\"%s\": ", i ? ", " : "", verify_input_name(spec, i));
        json_range(p->lo[i], p->hi[i]);
    }
    fputs("}, \"requirements\": [", stdout);
    for (int r = 0; r < p->nreq; r++) {
        printf("%s{\"output\": \"%s\", \"require\": ", r ? ", " : "",
               verify_output_name(spec, p->req[r].out));
        json_range(p->req[r].lo, p->req[r].hi);
        fputs(", \"certified\": ", stdout);
        json_range(res->lo[r], res->hi[r]);
        fputs(", \"sampled\": ", stdout);
        json_range(res->sample_lo[r], res->sample_hi[r]);
        putchar('}');
    }
    printf("], \"splits\": %ld, \"split_budget\": %ld, \"boxes\": %ld, \"evals\": %ld, "
           "\"jobs\": %d, \"wall_s\": %.6g",
           res->splits, job->splits, res->boxes, res->evals, job->jobs, wall);
    if (res->verdict == VERIFY_FALSIFIED) {
        printf(", \"counterexample\": {\"breaks\": %d, \"inputs\": {", res->broken);
        for (int i = 0; i < p->nin; i++) {
            printf("%s\"%s\": ", i ? ", " : "", verify_input_name(spec, i));
            io_json_num(stdout, IO_JSON_EXACT, res->cex[i]);
        }
        fputs("}, \"commands\": {", stdout);
        for (int j = 0; j < spec->nout; j++) {
            printf("%s\"%s\": ", j ? ", " : "", verify_output_name(spec, j));
            io_json_num(stdout, IO_JSON_EXACT, res->cex_cmd[j]);
        }
        fputs("}}", stdout);
    }
    fputs("}\n", stdout);
}

static void print_text(const Config *cfg, const VerifyProperty *p, const VerifyResult *res,
                       const VerifyJob *job, double wall) {
    const NnSpec *spec = &cfg->sim.nn;
    printf("verify-net %s: %s\n", cfg->nn_model_path, verify_verdict_names[res->verdict]);
    for (int r = 0; r < p->nreq; r++) {
        const VerifyReq *rq = &p->req[r];
        printf("  %s in [%g, %g]: %s [%.9g, %.9g], sampled [%.9g, %.9g]\n",
               verify_output_name(spec, rq->out), rq->lo, rq->hi,
               res->verdict == VERIFY_VERIFIED    ? "certified"
               : res->verdict == VERIFY_FALSIFIED ? "bounds of the whole box"
                                                  : "best bounds",
               res->lo[r], res->hi[r], res->sample_lo[r], res->sample_hi[r]);
    }
    if (res->verdict == VERIFY_FALSIFIED) {
        const VerifyReq *rq = &p->req[res->broken];
        printf("  counterexample: %s = %.17g breaks %s in [%g, %g] at\n",
               verify_output_name(spec, rq->out), res->cex_cmd[rq->out],
               verify_output_name(spec, rq->out), rq->lo, rq->hi);
        for (int i = 0; i < p->nin; i++) {
            printf("    %s = %.17g\n", verify_input_name(spec, i), res->cex[i]);
        }
    }
    printf("  %ld of %ld splits, %ld boxes bounded, %ld evaluations, %d job%s, %.4f s\n",
           res->splits, job->splits, res->boxes, res->evals, job->jobs, job->jobs == 1 ? "" : "s",
           wall);
    printf("vnncomp: %s %.6f\n", verify_vnncomp_names[res->verdict], wall);
}

int cmd_verify_net(int argc, char **argv) {
    char **rest = calloc((size_t)argc + 1, sizeof *rest);
    Config *cfg = malloc(sizeof *cfg);
    VerifyProperty *prop = malloc(sizeof *prop);
    VerifyResult *res = malloc(sizeof *res);
    VerifyWords words;
    bool loaded = false;
    int rc = 1, nrest = 0;
    if (rest == NULL || cfg == NULL || prop == NULL || res == NULL) {
        fprintf(stderr, PROG ": out of memory\n");
        goto out;
    }
    rc = verify_cli_words(argc, argv, &words, rest, &nrest);
    if (rc != 0) {
        goto out;
    }
    CliCommon common = {0};
    const char *splits = NULL, *jobs = NULL, *samples = NULL, *seed = NULL, *summary = "text";
    const CliOpt opts[] = {
        {"--splits", &splits, NULL}, {"--jobs", &jobs, NULL},       {"--samples", &samples, NULL},
        {"--seed", &seed, NULL},     {"--summary", &summary, NULL}, {0},
    };
    int pr = cli_parse(nrest, rest, "verify-net", verify_usage, &common, opts);
    if (pr != 0) {
        rc = pr == 1 ? 0 : 2;
        goto out;
    }
    rc = 2;
    VerifyJob job = {.splits = 20000, .jobs = 1, .samples = 1000, .seed = 1};
    long v = 0;
    if (splits && (cli_long("--splits", splits, &job.splits) != 0 || job.splits < 0 ||
                   job.splits > 100000000)) {
        if (job.splits < 0 || job.splits > 100000000) {
            fprintf(stderr, PROG ": --splits: expected 0 to 100000000, got '%s'\n", splits);
        }
        goto out;
    }
    if (jobs && (cli_long("--jobs", jobs, &v) != 0 || v < 1 || v > 256)) {
        if (v < 1 || v > 256) {
            fprintf(stderr, PROG ": --jobs: expected 1 to 256, got '%s'\n", jobs);
        }
        goto out;
    }
    job.jobs = jobs ? (int)v : 1;
    if (samples && (cli_long("--samples", samples, &job.samples) != 0 || job.samples < 0 ||
                    job.samples > 100000000)) {
        if (job.samples < 0 || job.samples > 100000000) {
            fprintf(stderr, PROG ": --samples: expected 0 to 100000000, got '%s'\n", samples);
        }
        goto out;
    }
    v = 1;
    if (seed && (cli_long("--seed", seed, &v) != 0 || v < 0)) {
        if (v < 0) {
            fprintf(stderr, PROG ": --seed: expected a whole number >= 0, got '%s'\n", seed);
        }
        goto out;
    }
    job.seed = (uint64_t)v;
    if (strcmp(summary, "text") != 0 && strcmp(summary, "json") != 0) {
        fprintf(stderr, PROG ": --summary: expected text or json, got '%s'\n", summary);
        goto out;
    }
    rc = cli_load_config(&common, NULL, NULL, cfg, NULL);
    loaded = true;
    if (rc != 0) {
        goto out;
    }
    rc = 2;
    const NnSpec *spec = &cfg->sim.nn;
    if (spec->net == NULL) {
        fprintf(stderr, PROG ": verify-net: the config flies no network (controller.nn.model)\n");
        goto out;
    }
    if (verify_cli_property(spec, &words, prop) != 0) {
        goto out;
    }
    job.spec = spec;
    job.prop = prop;
    char err[256];
    double t0 = cli_now();
    if (verify_run(&job, res, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": verify-net: %s: %s\n", cfg->nn_model_path, err);
        rc = strstr(err, "cannot bound") ? 2 : 1;
        goto out;
    }
    double wall = cli_now() - t0;
    if (strcmp(summary, "json") == 0) {
        print_json(cfg, prop, res, &job, wall);
    } else {
        print_text(cfg, prop, res, &job, wall);
    }
    rc = 0;

out:
    if (loaded) {
        cfg_fini(cfg);
    }
    free(res);
    free(prop);
    free(cfg);
    free(rest);
    return rc;
}
