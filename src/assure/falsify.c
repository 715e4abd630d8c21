#include "falsify.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <nlopt.h>

#include "core/disturb.h"

#define FALSIFY_STREAM 0x66616c73696679ull // the random start's own stream

const char *const assure_search_names[ASSURE_SEARCH_COUNT] = {"crs2", "direct", "random"};

typedef struct {
    const AssureFalsify *f;
    AssureFalsified *out;
    Config *cfg;
    Sim *sim;
    AssureAssign keep;
    const char *phase;
} Search;

// the robustness of one flight at x (a refused config counts as far from broken)
static double robustness(Search *s, const double *x) {
    const AssureFalsify *f = s->f;
    char err[1600];
    AssureResult r;
    double rob = HUGE_VAL;
    if (assure_config(f->base, f->vary, f->nvary, x, f->base->sim.seed, s->cfg, &s->keep, err,
                      sizeof err) == 0 &&
        assure_fly(s->cfg, s->sim, &r, err, sizeof err) == 0) {
        rob = f->rule < SAFETY_RULE_COUNT ? r.norm[f->rule] : r.norm_any;
    }
    cfg_fini(s->cfg);
    AssureFalsified *o = s->out;
    o->sims++;
    if (o->sims == 1 || rob < o->robustness) {
        o->robustness = rob;
        memcpy(o->x, x, (size_t)f->nvary * sizeof *x);
    }
    o->found = o->robustness < 0.0;
    if (f->trace) {
        f->trace(o->sims, s->phase, x, f->nvary, rob, o->robustness, f->user);
    }
    return rob;
}

static double objective(unsigned n, const double *x, double *grad, void *data) {
    (void)n;
    (void)grad;
    Search *s = data;
    double rob = robustness(s, x);
    return isfinite(rob) ? rob : DBL_MAX;
}

int assure_falsify(const AssureFalsify *f, AssureFalsified *out, char *err, size_t errsz) {
    memset(out, 0, sizeof *out);
    out->robustness = HUGE_VAL;
    Search *s = calloc(1, sizeof *s);
    Config *cfg = malloc(sizeof *cfg);
    Sim *sim = malloc(sizeof *sim);
    int rc = 0;
    if (s == NULL || cfg == NULL || sim == NULL) {
        snprintf(err, errsz, "out of memory");
        rc = -1;
        goto out;
    }
    *s = (Search){.f = f, .out = out, .cfg = cfg, .sim = sim, .phase = "random"};
    double lo[VARY_MAX], hi[VARY_MAX], x[VARY_MAX];
    for (int j = 0; j < f->nvary; j++) {
        lo[j] = f->vary[j].dist.p[0];
        hi[j] = f->vary[j].dist.p[1];
    }

    // the random start (all of it for a plain random search)
    Rng rng;
    rng_seed(&rng, f->seed, FALSIFY_STREAM);
    long nrand = f->method == ASSURE_SEARCH_RANDOM ? f->budget : f->random_start;
    nrand = nrand < f->budget ? nrand : f->budget;
    for (long i = 0; i < nrand && !out->found; i++) {
        for (int j = 0; j < f->nvary; j++) {
            x[j] = lo[j] + (hi[j] - lo[j]) * rng_uniform(&rng);
        }
        robustness(s, x);
    }
    if (out->found || out->sims >= f->budget || f->method == ASSURE_SEARCH_RANDOM) {
        goto out;
    }

    // the optimiser from the best point of the random start
    s->phase = "nlopt";
    nlopt_srand((unsigned long)f->seed);
    nlopt_opt opt =
        nlopt_create(f->method == ASSURE_SEARCH_DIRECT ? NLOPT_GN_DIRECT_L : NLOPT_GN_CRS2_LM,
                     (unsigned)f->nvary);
    if (opt == NULL) {
        snprintf(err, errsz, "NLopt: cannot create the optimiser");
        rc = -1;
        goto out;
    }
    memcpy(x, out->x, (size_t)f->nvary * sizeof *x);
    nlopt_set_lower_bounds(opt, lo);
    nlopt_set_upper_bounds(opt, hi);
    nlopt_set_min_objective(opt, objective, s);
    nlopt_set_stopval(opt, -DBL_MIN); // the first negative robustness ends it
    nlopt_set_maxeval(opt, (int)(f->budget - out->sims));
    double fx;
    nlopt_result res = nlopt_optimize(opt, x, &fx);
    nlopt_destroy(opt);
    if (res < 0 && res != NLOPT_ROUNDOFF_LIMITED && res != NLOPT_FORCED_STOP) {
        snprintf(err, errsz, "NLopt failed (code %d)", (int)res);
        rc = -1;
    }

out:
    free(sim);
    free(cfg);
    free(s);
    return rc;
}
