#include "sample.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/disturb.h"

void reach_point(const ReachBox *box, bool corners, uint64_t seed, long i, double *x) {
    long nc = box->n <= 10 ? 1L << box->n : 0;
    if (corners && i < nc) {
        for (int q = 0; q < box->n; q++) {
            x[q] = (i >> q) & 1 ? box->hi[q] : box->lo[q];
        }
        return;
    }
    if (corners && i == nc) {
        for (int q = 0; q < box->n; q++) {
            x[q] = box->lo[q] + 0.5 * (box->hi[q] - box->lo[q]);
        }
        return;
    }
    Rng r;
    rng_seed(&r, seed, (uint64_t)i);
    for (int q = 0; q < box->n; q++) {
        x[q] = box->lo[q] + rng_uniform(&r) * (box->hi[q] - box->lo[q]);
    }
}

typedef struct {
    const ReachProblem *pr;
    const ReachSampling *s;
    pthread_mutex_t mu;
    long next;
    ReachSampled *out;
    int failed;
    char err[200];
} SCtx;

static bool inside(Iv a, double v) {
    return a.lo <= v && v <= a.hi;
}

// one flight from x into the shared result
static int fly(SCtx *c, Sim *sim, SimDef *def, const double *x, ReachSampled *loc) {
    const ReachProblem *pr = c->pr;
    const ReachSampling *s = c->s;
    *def = *pr->def;
    for (int q = 0; q < pr->box.n; q++) {
        const ReachKeyInfo *ki = &reach_keys[pr->box.key[q]];
        if (ki->kind == REACH_KEY_STATE) {
            def->initial.s[ki->index] = x[q];
        } else {
            *reach_param(&def->params, (ReachParam)ki->index) = x[q];
        }
    }
    def->duration = pr->horizon + 1.0;
    if (sim_init(sim, def) != 0) {
        snprintf(c->err, sizeof c->err, "a flight cannot be set up: %.160s", sim->reason);
        return -1;
    }
    long n = (long)floor(pr->horizon / def->control_dt + 0.5);
    long steps = n * (long)floor(def->control_dt / def->dt + 0.5);
    long per = steps / (n > 0 ? n : 1);
    double mg[REACH_RULE_COUNT], tw[REACH_RULE_COUNT];
    for (int r = 0; r < REACH_RULE_COUNT; r++) {
        mg[r] = INFINITY;
        tw[r] = 0.0;
    }
    bool out = false;
    for (long k = 0; k <= steps; k++) {
        double t = (double)k * def->dt;
        double sm[SAFETY_RULE_COUNT];
        safety_margins(sim, sm, NULL);
        for (int r = 0; r < REACH_RULE_COUNT; r++) {
            double m = reach_rules[r].safety >= 0 ? sm[reach_rules[r].safety] : sim->q;
            if (m < mg[r]) {
                mg[r] = m;
                tw[r] = t;
            }
        }
        if (s->rows != NULL && !out) {
            long row = k / per;
            row = row < s->nrows ? row : s->nrows - 1;
            const ReachRow *rw = &s->rows[row];
            const State *st = &sim->s;
            double pp[2], pv[2];
            sim_payload(sim, pp, pv);
            struct {
                const char *name;
                Iv in;
                double v;
            } q[] = {{"x_q", rw->xq, st->s[ST_XQ]},   {"z_q", rw->zq, st->s[ST_ZQ]},
                     {"phi", rw->phi, st->s[ST_PHI]}, {"x_p", rw->xp, pp[0]},
                     {"z_p", rw->zp, pp[1]},          {"Q", rw->q, sim->q}};
            for (size_t j = 0; j < sizeof q / sizeof q[0] && !out; j++) {
                if (inside(q[j].in, q[j].v)) {
                    continue;
                }
                out = true;
                loc->outside++;
                if (loc->outside == 1) {
                    memcpy(loc->out_point, x, sizeof(double) * (size_t)pr->box.n);
                    loc->out_step = k;
                    snprintf(loc->out_what, sizeof loc->out_what,
                             "%s = %.17g at t = %.6g s, outside [%.17g, %.17g]", q[j].name, q[j].v,
                             t, q[j].in.lo, q[j].in.hi);
                }
            }
        }
        if (k == steps) {
            break;
        }
        if (sim_step(sim) != SIM_OK) {
            loc->failed++;
            if (loc->failed == 1) {
                snprintf(loc->fail_reason, sizeof loc->fail_reason, "%.190s", sim->reason);
            }
            break;
        }
    }
    for (int r = 0; r < REACH_RULE_COUNT; r++) {
        if (!(mg[r] > 0.0)) {
            loc->broken[r]++;
        }
        if (mg[r] < loc->margin[r]) {
            loc->margin[r] = mg[r];
            loc->t_worst[r] = tw[r];
            memcpy(loc->worst[r], x, sizeof(double) * (size_t)pr->box.n);
        }
    }
    return 0;
}

static void result_init(ReachSampled *o) {
    memset(o, 0, sizeof *o);
    o->out_step = -1;
    for (int r = 0; r < REACH_RULE_COUNT; r++) {
        o->margin[r] = INFINITY;
    }
}

static void *sworker(void *arg) {
    SCtx *c = arg;
    Sim *sim = malloc(sizeof *sim);
    SimDef *def = malloc(sizeof *def);
    ReachSampled loc;
    result_init(&loc);
    long first_out = -1;
    bool ok = sim != NULL && def != NULL;
    for (;;) {
        pthread_mutex_lock(&c->mu);
        long i = ok && !c->failed ? c->next++ : c->s->flights;
        if (!ok && !c->failed) {
            c->failed = 1;
            snprintf(c->err, sizeof c->err, "out of memory");
        }
        pthread_mutex_unlock(&c->mu);
        if (i >= c->s->flights) {
            break;
        }
        double x[RG_MAX];
        reach_point(&c->pr->box, c->s->corners, c->s->seed, i, x);
        long before = loc.outside;
        if (fly(c, sim, def, x, &loc) != 0) {
            pthread_mutex_lock(&c->mu);
            c->failed = 1;
            pthread_mutex_unlock(&c->mu);
            break;
        }
        if (loc.outside > before && first_out < 0) {
            first_out = i;
        }
    }
    // merge: the least margins, the counts; the first leaving flight by its number
    pthread_mutex_lock(&c->mu);
    ReachSampled *o = c->out;
    for (int r = 0; r < REACH_RULE_COUNT; r++) {
        o->broken[r] += loc.broken[r];
        if (loc.margin[r] < o->margin[r]) {
            o->margin[r] = loc.margin[r];
            o->t_worst[r] = loc.t_worst[r];
            memcpy(o->worst[r], loc.worst[r], sizeof o->worst[r]);
        }
    }
    if (loc.outside > 0 && (o->outside == 0 || first_out < o->out_step)) {
        memcpy(o->out_point, loc.out_point, sizeof o->out_point);
        snprintf(o->out_what, sizeof o->out_what, "%s", loc.out_what);
    }
    o->outside += loc.outside;
    if (loc.failed > 0 && o->failed == 0) {
        snprintf(o->fail_reason, sizeof o->fail_reason, "%s", loc.fail_reason);
    }
    o->failed += loc.failed;
    pthread_mutex_unlock(&c->mu);
    free(sim);
    free(def);
    return NULL;
}

int reach_sample(const ReachProblem *pr, const ReachSampling *s, ReachSampled *out, char *err,
                 size_t errsz) {
    result_init(out);
    SCtx c = {.pr = pr, .s = s, .out = out};
    pthread_mutex_init(&c.mu, NULL);
    int jobs = s->jobs < 1 ? 1 : (s->jobs > 64 ? 64 : s->jobs);
    pthread_t th[64];
    int started = 0;
    for (int j = 0; j < jobs; j++) {
        if (pthread_create(&th[j], NULL, sworker, &c) != 0) {
            break;
        }
        started++;
    }
    if (started == 0) {
        sworker(&c);
    }
    for (int j = 0; j < started; j++) {
        pthread_join(th[j], NULL);
    }
    pthread_mutex_destroy(&c.mu);
    if (c.failed) {
        snprintf(err, errsz, "%s", c.err);
        return -1;
    }
    return 0;
}
