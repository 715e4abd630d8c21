#include "assure.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/events.h"

void assure_sample(const Vary *vary, int nvary, uint64_t seed, long i, double *values) {
    vary_sample(vary, nvary, seed + (uint64_t)i, values);
}

int assure_config(const Config *base, const Vary *vary, int nvary, const double *values,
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
    assure_judge(sim, r);
    return 0;
}

void assure_judge(const Sim *sim, AssureResult *r) {
    r->status = sim->status;
    r->norm_any = INFINITY;
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        r->violations[k] = sim->log.per_kind[safety_rules[k].kind];
        r->norm_any = r->norm[k] < r->norm_any ? r->norm[k] : r->norm_any;
    }
    const SimStats *st = &sim->stats;
    bool down = st->touchdown_speed >= 0.0;
    r->touchdown_error = down ? fabs(st->touchdown_x - sim->def.target_x) : NAN;
    r->touchdown_speed = down ? st->touchdown_speed : NAN;
    r->max_swing = st->phi_absmax;
    r->max_tension = st->q_max;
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
