#include "assure.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/disturb.h"
#include "core/events.h"

// the stream of the sampled parameters: none of the run's own streams
#define ASSURE_STREAM 0x61737375726531ull

const char *const assure_dist_names[ASSURE_DIST_COUNT] = {
    [ASSURE_UNIFORM] = "uniform", [ASSURE_NORMAL] = "normal", [ASSURE_LOGNORMAL] = "lognormal",
    [ASSURE_CHOICE] = "choice",   [ASSURE_INT] = "int",       [ASSURE_RANGE] = "range",
};

static int fail(char *err, size_t errsz, const char *text, const char *what) {
    snprintf(err, errsz, "--vary %s: %s", text, what);
    return -1;
}

int assure_vary_parse(const char *text, AssureVary *v, char *err, size_t errsz) {
    memset(v, 0, sizeof *v);
    snprintf(v->text, sizeof v->text, "%s", text);
    const char *eq = strchr(text, '=');
    if (eq == NULL || eq == text) {
        return fail(err, errsz, text, "expected KEY=DIST, e.g. model.m_p=uniform(0.3,0.7)");
    }
    size_t kl = (size_t)(eq - text);
    if (kl >= sizeof v->key) {
        return fail(err, errsz, text, "key too long");
    }
    memcpy(v->key, text, kl);
    v->key[kl] = '\0';
    if (!cfg_key_numeric(v->key)) {
        char what[ASSURE_KEY_MAX + 80];
        snprintf(what, sizeof what, "%s: not a numeric key of the config", v->key);
        return fail(err, errsz, text, what);
    }
    // NAME(a, b, ...)
    const char *d = eq + 1, *open = strchr(d, '(');
    size_t len = strlen(d);
    if (open == NULL || len < 2 || d[len - 1] != ')') {
        return fail(err, errsz, text,
                    "expected a distribution: uniform(a,b), normal(mu,sigma), "
                    "lognormal(mu,sigma), choice(a,b,...), int(a,b) or range(a,b)");
    }
    int kind = -1;
    for (int k = 0; k < ASSURE_DIST_COUNT; k++) {
        if (strlen(assure_dist_names[k]) == (size_t)(open - d) &&
            strncmp(d, assure_dist_names[k], (size_t)(open - d)) == 0) {
            kind = k;
        }
    }
    if (kind < 0) {
        return fail(err, errsz, text,
                    "unknown distribution (uniform, normal, lognormal, choice, int, range)");
    }
    v->dist.kind = (AssureDistKind)kind;
    const char *p = open + 1;
    for (;;) {
        if (v->dist.np == ASSURE_CHOICES_MAX) {
            return fail(err, errsz, text, "too many values (at most 32)");
        }
        char *end;
        errno = 0;
        double x = strtod(p, &end);
        if (end == p || !isfinite(x) || errno == ERANGE) {
            return fail(err, errsz, text, "expected a number inside the parentheses");
        }
        v->dist.p[v->dist.np++] = x;
        while (*end == ' ') {
            end++;
        }
        if (*end == ',') {
            p = end + 1;
            continue;
        }
        if (*end == ')' && end[1] == '\0') {
            break;
        }
        return fail(err, errsz, text, "expected ',' or ')' after a number");
    }
    int np = v->dist.np;
    double a = v->dist.p[0], b = np > 1 ? v->dist.p[1] : 0.0;
    switch (v->dist.kind) {
    case ASSURE_CHOICE:
        return 0;
    case ASSURE_NORMAL:
    case ASSURE_LOGNORMAL:
        if (np != 2) {
            return fail(err, errsz, text, "expected two numbers (mu, sigma)");
        }
        if (!(b >= 0.0)) {
            return fail(err, errsz, text, "sigma must be >= 0");
        }
        return 0;
    case ASSURE_INT:
        if (np != 2 || a != floor(a) || b != floor(b) || fabs(a) > 1e15 || fabs(b) > 1e15) {
            return fail(err, errsz, text, "expected two whole numbers (a, b)");
        }
        break;
    default:
        if (np != 2) {
            return fail(err, errsz, text, "expected two numbers (a, b)");
        }
        break;
    }
    if (a > b) {
        return fail(err, errsz, text, "a range with a > b");
    }
    return 0;
}

double assure_draw(const AssureDist *d, uint64_t seed, int j) {
    Rng r;
    rng_seed(&r, seed, ASSURE_STREAM + (uint64_t)j);
    const double *p = d->p;
    switch (d->kind) {
    case ASSURE_UNIFORM:
    case ASSURE_RANGE:
        return p[0] + (p[1] - p[0]) * rng_uniform(&r);
    case ASSURE_NORMAL:
        return p[0] + p[1] * rng_gauss(&r);
    case ASSURE_LOGNORMAL:
        return exp(p[0] + p[1] * rng_gauss(&r));
    case ASSURE_CHOICE: {
        int k = (int)(rng_uniform(&r) * d->np);
        return p[k < d->np ? k : d->np - 1];
    }
    case ASSURE_INT: {
        double n = p[1] - p[0] + 1.0, k = floor(rng_uniform(&r) * n);
        return p[0] + (k < n ? k : n - 1.0);
    }
    case ASSURE_DIST_COUNT:
        break;
    }
    return NAN;
}

void assure_sample(const AssureVary *vary, int nvary, uint64_t seed, long i, double *values) {
    for (int j = 0; j < nvary; j++) {
        values[j] = assure_draw(&vary[j].dist, seed + (uint64_t)i, j);
    }
}

int assure_config(const Config *base, const AssureVary *vary, int nvary, const double *values,
                  uint64_t seed, Config *cfg, AssureAssign *keep, char *err, size_t errsz) {
    *cfg = *base;
    cfg->rows = NULL;
    cfg->net = NULL;
    for (int j = 0; j < nvary; j++) {
        snprintf(keep->text[j], sizeof keep->text[j], "%s=%.17g", vary[j].key, values[j]);
        if (cfg_set(cfg, keep->text[j], err, errsz) != 0) {
            return -1;
        }
    }
    cfg->sim.seed = seed;
    return cfg_finish(cfg, err, errsz);
}

int assure_fly(const Config *cfg, Sim *sim, AssureResult *r, char *err, size_t errsz) {
    if (sim_init(sim, &cfg->sim) != 0) {
        snprintf(err, errsz, "%s", sim->reason);
        return -1;
    }
    double m[SAFETY_RULE_COUNT], n[SAFETY_RULE_COUNT];
    safety_margins(sim, r->margin, r->norm);
    long total = sim_steps_total(sim);
    while (sim->step < total && sim_step(sim) == SIM_OK) {
        safety_margins(sim, m, n);
        for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
            r->margin[k] = m[k] < r->margin[k] ? m[k] : r->margin[k];
            r->norm[k] = n[k] < r->norm[k] ? n[k] : r->norm[k];
        }
    }
    r->status = sim->status;
    r->norm_any = INFINITY;
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        r->violations[k] = sim->log.per_kind[safety_rules[k].kind];
        r->norm_any = r->norm[k] < r->norm_any ? r->norm[k] : r->norm_any;
    }
    const SimStats *st = &sim->stats;
    bool down = st->touchdown_speed >= 0.0;
    r->touchdown_error = down ? fabs(st->touchdown_x - cfg->sim.target_x) : NAN;
    r->touchdown_speed = down ? st->touchdown_speed : NAN;
    r->max_swing = st->phi_absmax;
    r->max_tension = st->q_max;
    return 0;
}

const char *assure_rule_name(int rule) {
    if (rule >= 0 && rule < SAFETY_RULE_COUNT) {
        return event_info[safety_rules[rule].kind].name;
    }
    return "any";
}

int assure_rule_find(const char *name) {
    for (int k = 0; k <= SAFETY_RULE_COUNT; k++) {
        if (strcmp(assure_rule_name(k), name) == 0) {
            return k;
        }
    }
    return -1;
}

uint64_t assure_hash(uint64_t h, const void *data, size_t n) {
    const unsigned char *b = data;
    for (size_t i = 0; i < n; i++) {
        h = (h ^ b[i]) * 0x100000001b3ull;
    }
    return h;
}
