// quadtether falsify: search ranges of parameters for a flight that breaks a rule, and write
// it as an overlay that run, render and live replay, with the robustness trace.
#include "commands.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "assure/falsify.h"
#include "assure_cli.h"
#include "cli.h"
#include "io/outfile.h"

static const char falsify_usage[] =
    "usage: " PROG " falsify --config F [--scenario S] --vary KEY=range(a,b) ...\n"
    "                         [--rule NAME|any] [--budget N] [--seed S] [--out DIR]\n"
    "Search the box of the varied keys for a flight that breaks a safety rule: the rule's\n"
    "robustness (its worst margin over the flight over |limit|; negative = broken) is\n"
    "minimised by NLopt's controlled random search (CRS2-LM) after a short random start.\n"
    "\n"
    "  --vary KEY=range(a,b)  a numeric config key and its range (repeatable)\n"
    "  --rule NAME            swing_limit (default), tension_low, overload, tilt_limit,\n"
    "                         altitude_low, touchdown_fast, saturation_long, or any\n"
    "  --budget N             most simulations (default 1000)\n"
    "  --seed S               the search's seed (default 1); flights keep sim.seed\n"
    "  --method M             crs2 (default), direct (NLopt DIRECT-L) or random (a plain\n"
    "                         random search, for comparison)\n"
    "  --out DIR              output folder (default falsify): counterexample.yaml, which\n"
    "                         replays with run|render|live --config F --scenario\n"
    "                         DIR/counterexample.yaml, and search.csv, the robustness trace\n"
    "  --summary FORMAT       text (default) or json on stdout\n"
    "  --config, --scenario, --set as for run\n"
    "\n"
    "Exit status: 0 when the search ran to its end, found or not (\"found\" in JSON), 1\n"
    "runtime failure, 2 usage or config error (nothing written).\n";

typedef struct {
    FILE *f;
    bool failed;
} Trace;

static void trace_row(long sim, const char *phase, const double *x, int n, double rob, double best,
                      void *user) {
    Trace *t = user;
    fprintf(t->f, "%ld,%s", sim, phase);
    for (int j = 0; j < n; j++) {
        fprintf(t->f, ",%.17g", x[j]);
    }
    fprintf(t->f, ",%.17g,%.17g\n", rob, best);
}

int cmd_falsify(int argc, char **argv) {
    Vary *vary = calloc(VARY_MAX, sizeof *vary);
    char **rest = calloc((size_t)argc + 1, sizeof *rest);
    Config *base = malloc(sizeof *base);
    char *text = NULL;
    bool loaded = false;
    int nvary = 0, nrest = 0, rc = 1;
    IoOut trace = {0}, cex = {0};
    if (vary == NULL || rest == NULL || base == NULL) {
        fprintf(stderr, PROG ": out of memory\n");
        goto out;
    }
    rc = assure_cli_vary(argc, argv, false, vary, &nvary, rest, &nrest);
    if (rc != 0) {
        goto out;
    }
    CliCommon common = {0};
    const char *rule = "swing_limit", *budget = NULL, *seed = NULL, *dir = "falsify";
    const char *method = "crs2", *summary = "text";
    const CliOpt opts[] = {
        {"--rule", &rule, NULL},
        {"--budget", &budget, NULL},
        {"--seed", &seed, NULL},
        {"--out", &dir, NULL},
        {"--method", &method, NULL},
        {"--summary", &summary, NULL},
        {0},
    };
    int pr = cli_parse(nrest, rest, "falsify", falsify_usage, &common, opts);
    if (pr != 0) {
        rc = pr == 1 ? 0 : 2;
        goto out;
    }
    rc = 2;
    AssureFalsify f = {.vary = vary, .nvary = nvary, .budget = 1000, .seed = 1};
    f.rule = assure_rule_find(rule);
    if (f.rule < 0) {
        fprintf(stderr,
                PROG ": --rule: no rule '%s' (swing_limit, tension_low, overload, "
                     "tilt_limit, altitude_low, touchdown_fast, saturation_long, any)\n",
                rule);
        goto out;
    }
    if (budget &&
        (cli_long("--budget", budget, &f.budget) != 0 || f.budget < 1 || f.budget > 100000000)) {
        if (f.budget < 1 || f.budget > 100000000) {
            fprintf(stderr, PROG ": --budget: expected 1 to 100000000, got '%s'\n", budget);
        }
        goto out;
    }
    long sd = 1;
    if (seed && (cli_long("--seed", seed, &sd) != 0 || sd < 0)) {
        if (sd < 0) {
            fprintf(stderr, PROG ": --seed: expected a whole number >= 0, got '%s'\n", seed);
        }
        goto out;
    }
    f.seed = (uint64_t)sd;
    f.method = ASSURE_SEARCH_COUNT;
    for (int m = 0; m < ASSURE_SEARCH_COUNT; m++) {
        f.method = strcmp(method, assure_search_names[m]) == 0 ? (AssureSearch)m : f.method;
    }
    if (f.method == ASSURE_SEARCH_COUNT) {
        fprintf(stderr, PROG ": --method: expected crs2, direct or random, got '%s'\n", method);
        goto out;
    }
    if (strcmp(summary, "text") != 0 && strcmp(summary, "json") != 0) {
        fprintf(stderr, PROG ": --summary: expected text or json, got '%s'\n", summary);
        goto out;
    }
    if (nvary == 0) {
        fprintf(stderr, PROG " falsify: give the box to search, --vary KEY=range(a,b) (see " PROG
                             " falsify --help)\n");
        goto out;
    }
    for (int j = 0; j < nvary; j++) {
        if (vary[j].dist.kind != VARY_RANGE) {
            fprintf(stderr, PROG ": --vary %s: falsify searches a box: give range(a,b)\n",
                    vary[j].text);
            goto out;
        }
    }
    uint64_t hash;
    rc = assure_cli_base(&common, vary, &nvary, false, base, &hash);
    loaded = true;
    if (rc != 0) {
        goto out;
    }
    f.base = base;
    // a short random start: four points a key, at most a tenth of the budget
    f.random_start = 4L * nvary;
    f.random_start = f.random_start < f.budget / 10 ? f.random_start : f.budget / 10;
    f.random_start = f.random_start > 0 ? f.random_start : 1;

    rc = assure_cli_mkdir(dir);
    if (rc != 0) {
        goto out;
    }
    char path[CFG_PATH_MAX + 64], err[CFG_PATH_MAX + 1600];
    snprintf(path, sizeof path, "%s/search.csv", dir);
    if (io_out_open(&trace, path, 0, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        rc = 1;
        goto out;
    }
    fputs("sim,phase", trace.f);
    for (int j = 0; j < nvary; j++) {
        fprintf(trace.f, ",%s", vary[j].key);
    }
    fputs(",robustness,best\n", trace.f);
    Trace t = {.f = trace.f};
    f.trace = trace_row;
    f.user = &t;
    AssureFalsified res;
    double t0 = cli_now();
    if (assure_falsify(&f, &res, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        rc = 1;
        goto out;
    }
    double wall = cli_now() - t0;
    if (io_out_commit(&trace, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        rc = 1;
        goto out;
    }

    // the counterexample as its effective config; an old one goes when none was found
    snprintf(path, sizeof path, "%s/counterexample.yaml", dir);
    rc = 0;
    if (res.found) {
        if (assure_cli_write_point(base, vary, nvary, res.x, path, err, sizeof err) != 0) {
            fprintf(stderr, PROG ": %s\n", err);
            rc = 1;
            goto out;
        }
    } else if (unlink(path) != 0 && errno != ENOENT) {
        fprintf(stderr, PROG ": %s: cannot remove: %s\n", path, strerror(errno));
        rc = 1;
        goto out;
    }
    const char *rname = assure_rule_name(f.rule);
    if (strcmp(summary, "json") == 0) {
        printf("{\"found\": %s, \"rule\": \"%s\", \"robustness\": %.10g, \"sims\": %ld, "
               "\"budget\": %ld, \"method\": \"%s\", \"seed\": %ld, \"wall_s\": %.6g, \"x\": {",
               res.found ? "true" : "false", rname, res.robustness, res.sims, f.budget, method, sd,
               wall);
        for (int j = 0; j < nvary; j++) {
            printf("%s\"%s\": %.17g", j ? ", " : "", vary[j].key, res.x[j]);
        }
        printf("}%s%s%s}\n", res.found ? ", \"counterexample\": \"" : "", res.found ? path : "",
               res.found ? "\"" : "");
    } else {
        printf("falsify %s: %s after %ld of %ld simulations (%.2f s)\n", rname,
               res.found ? "counterexample found" : "no counterexample", res.sims, f.budget, wall);
        for (int j = 0; j < nvary; j++) {
            printf("  %s = %.17g\n", vary[j].key, res.x[j]);
        }
        printf("  robustness %.6g (%s)\n", res.robustness,
               res.found ? "broken" : "the least seen; not broken");
        if (res.found) {
            printf("  replay: " PROG " run --config %s --scenario %s\n",
                   common.config ? common.config : "config.yaml", path);
        }
    }

out:
    io_out_abort(&cex);
    io_out_abort(&trace);
    free(text);
    if (loaded) {
        cfg_fini(base);
    }
    free(base);
    free(rest);
    free(vary);
    return rc;
}
