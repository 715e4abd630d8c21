#include "reach.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/events.h"

// --- the tables ---------------------------------------------------------------------------

const ReachRuleInfo reach_rules[REACH_RULE_COUNT] = {
    [REACH_SWING] = {SAFETY_RULE_SWING, NULL, NULL},
    [REACH_TENSION] = {SAFETY_RULE_TENSION, NULL, NULL},
    [REACH_OVERLOAD] = {SAFETY_RULE_OVERLOAD, NULL, NULL},
    [REACH_TILT] = {SAFETY_RULE_TILT, NULL, NULL},
    [REACH_SATURATION] = {SAFETY_RULE_SATURATION, NULL, NULL},
    [REACH_TAUT] = {-1, "taut", "N"},
};

const char *reach_rule_name(int r) {
    int s = reach_rules[r].safety;
    return s >= 0 ? event_info[safety_rules[s].kind].name : reach_rules[r].name;
}

const char *reach_rule_unit(int r) {
    int s = reach_rules[r].safety;
    return s >= 0 ? event_info[safety_rules[s].kind].unit : reach_rules[r].unit;
}

int reach_rule_find(const char *name) {
    for (int r = 0; r < REACH_RULE_COUNT; r++) {
        if (strcmp(reach_rule_name(r), name) == 0) {
            return r;
        }
    }
    return -1;
}

const ReachKeyInfo reach_keys[] = {
    {"initial.x_q", REACH_KEY_STATE, ST_XQ},     {"initial.z_q", REACH_KEY_STATE, ST_ZQ},
    {"initial.theta", REACH_KEY_STATE, ST_TH},   {"initial.xdot_q", REACH_KEY_STATE, ST_XQD},
    {"initial.zdot_q", REACH_KEY_STATE, ST_ZQD}, {"initial.thetadot", REACH_KEY_STATE, ST_THD},
    {"initial.l", REACH_KEY_STATE, ST_L},        {"initial.phi", REACH_KEY_STATE, ST_PHI},
    {"initial.ldot", REACH_KEY_STATE, ST_LD},    {"initial.phidot", REACH_KEY_STATE, ST_PHID},
    {"model.m_q", REACH_KEY_PARAM, RP_MQ},       {"model.m_p", REACH_KEY_PARAM, RP_MP},
    {"model.I_q", REACH_KEY_PARAM, RP_IQ},       {"model.g", REACH_KEY_PARAM, RP_G},
    {"model.d", REACH_KEY_PARAM, RP_D},          {"winch.omega", REACH_KEY_PARAM, RP_OMEGA},
};
const int reach_key_count = (int)(sizeof reach_keys / sizeof reach_keys[0]);

int reach_key_find(const char *key) {
    for (int k = 0; k < reach_key_count; k++) {
        if (strcmp(reach_keys[k].key, key) == 0) {
            return k;
        }
    }
    return -1;
}

// --- one step's flow ----------------------------------------------------------------------

// --- one box ------------------------------------------------------------------------------

typedef struct {
    double lo[RG_MAX], hi[RG_MAX];
    int depth;
} BoxItem;

typedef struct {
    PlantSeries ps;
    ReachNetWork nw;
    Dv z[RD_MAX], zn[RD_MAX], zc[RD_MAX], znc[RD_MAX];
    Dv u[RU_COUNT], uc[RU_COUNT];
    Dv res[ST_COUNT], B[ST_COUNT], resc[ST_COUNT], Bc[ST_COUNT];
    Iv J[RD_MAX * RD_MAX];
    double E[RSET_EMAX][RD_MAX];
    ReachRow *rows;
} Work;

typedef struct {
    double margin[REACH_RULE_COUNT], t_margin[REACH_RULE_COUNT];
    double t_cross[REACH_RULE_COUNT], m_cross[REACH_RULE_COUNT];
    bool complete;
    double t_why;
    char why[200];
} BoxOut;

typedef struct {
    const ReachProblem *pr;
    ReachModel m;
    long nsteps;
    // the queue and the result, under mu
    pthread_mutex_t mu;
    pthread_cond_t cv;
    BoxItem *queue;
    long nq, capq;
    int busy;
    bool failed;
    char err[200];
    ReachResult *res;
    double t_why;
    long box_steps;
} Ctx;

static void box_why(BoxOut *o, double t, const char *what) {
    if (o->why[0] == '\0') {
        o->t_why = t;
        snprintf(o->why, sizeof o->why, "%s at t = %.4g s", what, t);
    }
}

// run one box to the horizon (or, early, to the first broken rule); rows into w->rows
static long box_run(const Ctx *cx, const BoxItem *bi, Work *w, BoxOut *out, bool early) {
    const ReachProblem *pr = cx->pr;
    const ReachModel *m = &cx->m;
    const SimDef *def = m->def;
    const Params *p = &def->params;
    const SafetyLimits *lim = &def->safety;
    int n = m->lay.n;
    double lo[RD_MAX] = {0}, hi[RD_MAX] = {0};
    for (int i = 0; i < ST_COUNT; i++) {
        lo[i] = hi[i] = def->initial.s[i];
    }
    for (int k = 0; k < RP_COUNT; k++) {
        if (m->lay.par[k] >= 0) {
            lo[m->lay.par[k]] = hi[m->lay.par[k]] = m->par[k];
        }
    }
    int side[RG_MAX];
    for (int q = 0; q < pr->box.n; q++) {
        const ReachKeyInfo *ki = &reach_keys[pr->box.key[q]];
        int i = ki->kind == REACH_KEY_STATE ? ki->index : m->lay.par[ki->index];
        side[q] = i;
        lo[i] = bi->lo[q];
        hi[i] = bi->hi[q];
    }
    RSet S;
    rset_init(&S, n, lo, hi, side, pr->box.n, w->E);
    for (int r = 0; r < REACH_RULE_COUNT; r++) {
        out->margin[r] = INFINITY;
        out->t_margin[r] = 0.0;
        out->t_cross[r] = INFINITY;
        out->m_cross[r] = INFINITY;
    }
    out->complete = false;
    out->why[0] = '\0';
    double h = def->control_dt;
    double sat_run = 0.0;
    Iv X[RD_MAX];
    long k;
    for (k = 0; k < cx->nsteps; k++) {
        double t = (double)k * h;
        rset_hull(&S, X);
        // the controller over the box, then at the centre following the box's decisions
        ReachDecide dec;
        for (int i = 0; i < n; i++) {
            dv_var(&w->z[i], X[i], i, n);
            w->zn[i] = w->z[i];
            dv_const(&w->zc[i], iv_pt(S.c[i]), 0);
            w->znc[i] = w->zc[i];
        }
        reach_control(m, k, w->z, w->u, w->zn, &dec, true, n, &w->nw);
        if (dec.rope_limit) {
            box_why(out, t, "the rope may reach a length limit (winch.length_min/max)");
            break;
        }
        reach_control(m, k, w->zc, w->uc, w->znc, &dec, false, 0, &w->nw);

        // the flow over the period, over the box (the Jacobian) and from the centre
        PlantFix fb, fc;
        reach_fix(m, w->z, w->u, n, &fb);
        reach_fix(m, w->zc, w->uc, 0, &fc);
        reach_fix_centre(&fb, &fc, X, S.c, n);
        if (plant_flow(&fb, w->z, h, REACH_ORDER_J, &w->ps, w->res, w->B) != 0 ||
            plant_flow(&fc, w->zc, h, REACH_ORDER, &w->ps, w->resc, w->Bc) != 0) {
            box_why(out, t, "no enclosure of a step was found (the flow is too fast for it)");
            break;
        }

        // the rules over the step's enclosure
        Iv bv[ST_COUNT];
        for (int i = 0; i < ST_COUNT; i++) {
            bv[i] = w->B[i].v;
        }
        Iv q = plant_tension(&fb, bv);
        Iv sp, cp;
        iv_sincos(bv[ST_PHI], &sp, &cp);
        ReachRow *row = &w->rows[k];
        *row = (ReachRow){.t0 = t,
                          .t1 = (double)(k + 1) * h,
                          .xq = bv[ST_XQ],
                          .zq = bv[ST_ZQ],
                          .xp = iv_add(bv[ST_XQ], iv_mul(bv[ST_L], sp)),
                          .zp = iv_sub(bv[ST_ZQ], iv_mul(bv[ST_L], cp)),
                          .phi = bv[ST_PHI],
                          .q = q};
        sat_run = dec.may_saturate ? sat_run + h : 0.0;
        double mg[REACH_RULE_COUNT] = {
            [REACH_SWING] = lim->swing_max - iv_mag(bv[ST_PHI]),
            [REACH_TENSION] = q.lo - lim->tension_min,
            [REACH_OVERLOAD] = lim->tension_max - q.hi,
            [REACH_TILT] = lim->tilt_max - iv_mag(bv[ST_TH]),
            [REACH_SATURATION] = lim->saturation_time_max - sat_run,
            [REACH_TAUT] = q.lo,
        };
        bool broken = false;
        for (int r = 0; r < REACH_RULE_COUNT; r++) {
            if (!(mg[r] >= out->margin[r])) {
                if (mg[r] < out->margin[r] || isnan(mg[r])) {
                    out->margin[r] = isnan(mg[r]) ? -INFINITY : mg[r];
                    out->t_margin[r] = t;
                }
            }
            if (!(mg[r] > 0.0) && out->t_cross[r] == INFINITY) {
                out->t_cross[r] = t;
                out->m_cross[r] = isnan(mg[r]) ? -INFINITY : mg[r];
            }
            broken |= (pr->rules >> r & 1u) && !(out->margin[r] > 0.0);
        }
        if (p->ground && (row->zq.lo - p->gear <= p->ground_z || row->zp.lo <= p->ground_z)) {
            box_why(out, t, "the enclosure reaches the ground, outside the model");
            break;
        }
        if (early && broken) {
            break;
        }

        // the map of the period: F(c) and J over the hull
        Iv fcv[RD_MAX];
        for (int i = 0; i < n; i++) {
            for (int j = 0; j < n; j++) {
                w->J[i * RD_MAX + j] = iv_pt(i == j ? 1.0 : 0.0);
            }
            fcv[i] = iv_pt(S.c[i]);
        }
        for (int i = 0; i < ST_COUNT; i++) {
            fcv[i] = w->resc[i].v;
            for (int j = 0; j < n; j++) {
                w->J[i * RD_MAX + j] = w->res[i].g[j];
            }
        }
        for (int i = ST_COUNT; i < n; i++) {
            bool param = false;
            for (int kk = 0; kk < RP_COUNT; kk++) {
                param |= m->lay.par[kk] == i;
            }
            if (param) {
                continue;
            }
            fcv[i] = w->znc[i].v;
            for (int j = 0; j < n; j++) {
                w->J[i * RD_MAX + j] = w->zn[i].g[j];
            }
        }
        rset_map(&S, fcv, w->J);
    }
    out->complete = k == cx->nsteps;
    return k;
}

// --- the split search on threads ----------------------------------------------------------

static void merge_leaf(Ctx *cx, const BoxItem *bx, const BoxOut *o, const Work *w, long steps) {
    ReachResult *res = cx->res;
    res->leaves++;
    for (int r = 0; r < REACH_RULE_COUNT; r++) {
        if (o->t_cross[r] < res->t_cross[r]) {
            res->t_cross[r] = o->t_cross[r];
            res->m_cross[r] = o->m_cross[r];
        }
    }
    bool clean = o->complete && o->why[0] == '\0';
    bool all = clean;
    for (int r = 0; r < REACH_RULE_COUNT; r++) {
        bool ok = clean && o->margin[r] > 0.0;
        res->proved[r] &= ok;
        all &= !(cx->pr->rules >> r & 1u) || ok;
        if (o->margin[r] < res->margin[r] ||
            (o->margin[r] == res->margin[r] && o->t_margin[r] < res->t_margin[r])) {
            res->margin[r] = o->margin[r];
            res->t_margin[r] = o->t_margin[r];
        }
    }
    res->leaves_proved += all;
    if (all) {
        double v = 1.0;
        for (int q = 0; q < cx->pr->box.n; q++) {
            double whole = cx->pr->box.hi[q] - cx->pr->box.lo[q];
            v *= whole > 0.0 ? (bx->hi[q] - bx->lo[q]) / whole : 1.0;
        }
        res->share_proved += v;
    }
    if (o->why[0] != '\0' && (res->why[0] == '\0' || o->t_why < cx->t_why)) {
        cx->t_why = o->t_why;
        snprintf(res->why, sizeof res->why, "%s", o->why);
    }
    res->complete &= o->complete;
    for (long k = 0; k < steps && k < res->nrows; k++) {
        ReachRow *a = &res->rows[k];
        const ReachRow *b = &w->rows[k];
        if (a->t1 == 0.0) {
            *a = *b;
            continue;
        }
        a->xq = iv_hull(a->xq, b->xq);
        a->zq = iv_hull(a->zq, b->zq);
        a->xp = iv_hull(a->xp, b->xp);
        a->zp = iv_hull(a->zp, b->zp);
        a->phi = iv_hull(a->phi, b->phi);
        a->q = iv_hull(a->q, b->q);
    }
}

static int push(Ctx *cx, const BoxItem *b) {
    if (cx->nq == cx->capq) {
        long cap = cx->capq ? 2 * cx->capq : 64;
        BoxItem *q = realloc(cx->queue, (size_t)cap * sizeof *q);
        if (q == NULL) {
            return -1;
        }
        cx->queue = q;
        cx->capq = cap;
    }
    cx->queue[cx->nq++] = *b;
    return 0;
}

static void *worker(void *arg) {
    Ctx *cx = arg;
    const ReachProblem *pr = cx->pr;
    Work *w = calloc(1, sizeof *w);
    ReachRow *rows = w ? calloc((size_t)cx->nsteps + 1, sizeof *rows) : NULL;
    char err[200] = "";
    if (w != NULL && rows != NULL && cx->m.net) {
        w->nw.bounder = verify_bounder_new(cx->m.nnet, err, sizeof err);
    }
    pthread_mutex_lock(&cx->mu);
    if (w == NULL || rows == NULL || (cx->m.net && w->nw.bounder == NULL)) {
        cx->failed = true;
        snprintf(cx->err, sizeof cx->err, "%s", err[0] ? err : "out of memory");
        pthread_cond_broadcast(&cx->cv);
    }
    if (w != NULL) {
        w->rows = rows;
    }
    for (;;) {
        while (cx->nq == 0 && cx->busy > 0 && !cx->failed) {
            pthread_cond_wait(&cx->cv, &cx->mu);
        }
        if (cx->nq == 0 || cx->failed) {
            break;
        }
        BoxItem b = cx->queue[--cx->nq];
        cx->busy++;
        pthread_mutex_unlock(&cx->mu);

        bool last = b.depth >= pr->depth;
        BoxOut o;
        long steps = box_run(cx, &b, w, &o, !last);
        bool ok = o.complete && o.why[0] == '\0';
        for (int r = 0; r < REACH_RULE_COUNT; r++) {
            ok &= !(pr->rules >> r & 1u) || o.margin[r] > 0.0;
        }

        pthread_mutex_lock(&cx->mu);
        cx->busy--;
        cx->res->boxes++;
        cx->box_steps += steps;
        cx->res->depth_used = b.depth > cx->res->depth_used ? b.depth : cx->res->depth_used;
        if (ok || last) {
            merge_leaf(cx, &b, &o, w, steps);
        } else {
            // halve the side widest against the whole box
            int best = 0;
            double bw = -1.0;
            for (int q = 0; q < pr->box.n; q++) {
                double whole = pr->box.hi[q] - pr->box.lo[q];
                double rel = whole > 0.0 ? (b.hi[q] - b.lo[q]) / whole : 0.0;
                if (rel > bw) {
                    bw = rel;
                    best = q;
                }
            }
            BoxItem c1 = b, c2 = b;
            double mid = b.lo[best] + 0.5 * (b.hi[best] - b.lo[best]);
            c1.hi[best] = mid;
            c2.lo[best] = mid;
            c1.depth = c2.depth = b.depth + 1;
            if (push(cx, &c2) != 0 || push(cx, &c1) != 0) {
                cx->failed = true;
                snprintf(cx->err, sizeof cx->err, "out of memory");
            }
        }
        pthread_cond_broadcast(&cx->cv);
    }
    pthread_mutex_unlock(&cx->mu);
    if (w != NULL) {
        verify_bounder_free(w->nw.bounder);
    }
    free(rows);
    free(w);
    return NULL;
}

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int reach_run(const ReachProblem *pr, ReachResult *res, char *err, size_t errsz) {
    memset(res, 0, sizeof *res);
    Ctx *cx = calloc(1, sizeof *cx);
    if (cx == NULL) {
        snprintf(err, errsz, "out of memory");
        return -1;
    }
    cx->pr = pr;
    cx->res = res;
    bool boxed[RP_COUNT] = {false};
    for (int q = 0; q < pr->box.n; q++) {
        const ReachKeyInfo *ki = &reach_keys[pr->box.key[q]];
        if (ki->kind == REACH_KEY_PARAM) {
            boxed[ki->index] = true;
        }
    }
    if (reach_model_init(&cx->m, pr->def, boxed, err, errsz) != 0) {
        free(cx);
        return -1;
    }
    cx->nsteps = (long)floor(pr->horizon / pr->def->control_dt + 0.5);
    res->nrows = cx->nsteps;
    res->rows = calloc((size_t)cx->nsteps + 1, sizeof *res->rows);
    if (res->rows == NULL) {
        free(cx);
        snprintf(err, errsz, "out of memory");
        return -1;
    }
    for (int r = 0; r < REACH_RULE_COUNT; r++) {
        res->proved[r] = true;
        res->margin[r] = INFINITY;
        res->t_cross[r] = INFINITY;
        res->m_cross[r] = INFINITY;
    }
    res->complete = true;
    pthread_mutex_init(&cx->mu, NULL);
    pthread_cond_init(&cx->cv, NULL);
    BoxItem root = {.depth = 0};
    for (int q = 0; q < pr->box.n; q++) {
        root.lo[q] = pr->box.lo[q];
        root.hi[q] = pr->box.hi[q];
    }
    int rc = push(cx, &root);
    double t0 = now_s();
    int jobs = pr->jobs < 1 ? 1 : (pr->jobs > 64 ? 64 : pr->jobs);
    pthread_t th[64];
    int started = 0;
    for (int j = 0; rc == 0 && j < jobs; j++) {
        if (pthread_create(&th[j], NULL, worker, cx) != 0) {
            break;
        }
        started++;
    }
    if (started == 0 && rc == 0) {
        worker(cx);
    }
    for (int j = 0; j < started; j++) {
        pthread_join(th[j], NULL);
    }
    double wall = now_s() - t0;
    res->steps_per_s = wall > 0.0 ? (double)cx->box_steps / wall : 0.0;
    if (rc != 0 || cx->failed) {
        snprintf(err, errsz, "%s", rc != 0 ? "out of memory" : cx->err);
        rc = -1;
    }
    pthread_mutex_destroy(&cx->mu);
    pthread_cond_destroy(&cx->cv);
    free(cx->queue);
    free(cx);
    if (rc != 0) {
        reach_result_fini(res);
    }
    return rc;
}

void reach_result_fini(ReachResult *res) {
    free(res->rows);
    res->rows = NULL;
}
