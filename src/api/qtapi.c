#include "qtapi.h"

#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "config/config.h"
#include "config/vary.h"
#include "core/safety.h"

// what an environment is made from: kept to build it again (qt_env_configure)
typedef struct {
    char *config;
    char *scenario;
    char **sets;
    int nsets;
} QtSource;

struct QtEnv {
    QtSource src;
    Config *cfg;     // the config in force (owned unless shared)
    bool shared_cfg; // cfg belongs to a batch's first environment
    Sim *sim;
    long period;    // physics steps per step
    long total;     // physics steps in sim.duration
    bool done;      // terminated or truncated: reset first
    bool expert_on; // the cascade flies every loop; actions are ignored
    double y[NN_IO_MAX];
    double sig[NN_IO_MAX], obs[NN_IO_MAX];
    double cost[SAFETY_RULE_COUNT], margin[SAFETY_RULE_COUNT];
    double expert[NN_IO_MAX];
};

static int errf(char *err, size_t errsz, const char *fmt, ...) {
    if (err != NULL && errsz > 0) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, errsz, fmt, ap);
        va_end(ap);
    }
    return -1;
}

static char *dup_str(const char *s) {
    if (s == NULL) {
        return NULL;
    }
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d != NULL) {
        memcpy(d, s, n);
    }
    return d;
}

static void source_free(QtSource *s) {
    free(s->config);
    free(s->scenario);
    for (int k = 0; k < s->nsets; k++) {
        free(s->sets[k]);
    }
    free(s->sets);
    memset(s, 0, sizeof *s);
}

static int source_init(QtSource *s, const char *config, const char *scenario,
                       const char *const *sets, int nsets) {
    memset(s, 0, sizeof *s);
    s->config = dup_str(config ? config : "config.yaml");
    s->scenario = scenario && scenario[0] ? dup_str(scenario) : NULL;
    s->sets = nsets > 0 ? calloc((size_t)nsets, sizeof *s->sets) : NULL;
    bool ok = s->config != NULL && (scenario == NULL || !scenario[0] || s->scenario != NULL) &&
              (nsets <= 0 || s->sets != NULL);
    for (int k = 0; ok && k < nsets; k++) {
        s->sets[k] = dup_str(sets[k]);
        ok = s->sets[k] != NULL;
        s->nsets = k + 1;
    }
    if (!ok) {
        source_free(s);
        return -1;
    }
    return 0;
}

// a config from src plus nsets more overrides, finished and with its network wiring checked;
// NULL with err
static Config *config_build(const QtSource *src, const char *const *sets, int nsets, char *err,
                            size_t errsz) {
    Config *cfg = malloc(sizeof *cfg);
    if (cfg == NULL) {
        errf(err, errsz, "out of memory");
        return NULL;
    }
    cfg_defaults(cfg);
    if (cfg_load(cfg, src->config, err, errsz) != 0) {
        goto fail;
    }
    if (src->scenario != NULL) {
        // beside the config, then $QUADTETHER_DATA, the installed data, the source tree
        const char *dirs[4];
        cfg_data_dirs(dirs);
        char spath[CFG_PATH_MAX];
        if (cfg_find_scenario(cfg, src->scenario, dirs, spath, sizeof spath, err, errsz) != 0 ||
            cfg_load_scenario(cfg, spath, err, errsz) != 0) {
            goto fail;
        }
    }
    for (int k = 0; k < src->nsets; k++) {
        if (cfg_set(cfg, src->sets[k], err, errsz) != 0) {
            goto fail;
        }
    }
    for (int k = 0; k < nsets; k++) {
        if (cfg_set(cfg, sets[k], err, errsz) != 0) {
            goto fail;
        }
    }
    if (cfg_finish(cfg, err, errsz) != 0 || cfg_nn_wiring(cfg, err, errsz) != 0) {
        cfg_fini(cfg);
        free(cfg);
        return NULL;
    }
    if (cfg->sim.controller == CTRL_OPEN_LOOP) {
        errf(err, errsz, "%s: controller.type open_loop: an environment flies controller.nn",
             cfg->path);
        cfg_fini(cfg);
        free(cfg);
        return NULL;
    }
    return cfg;
fail:
    free(cfg);
    return NULL;
}

// set up e's Sim from its config: the network's outputs come from outside
static int env_start(QtEnv *e, char *err, size_t errsz) {
    SimDef def = e->cfg->sim;
    def.controller = CTRL_NN;
    def.nn.net = NULL;
    def.nn.external = true;
    if (sim_init(e->sim, &def) != 0) {
        return errf(err, errsz, "%s: %s", e->cfg->path, e->sim->reason);
    }
    long every = def.nn.period > 0.0 ? lround(def.nn.period / def.control_dt) : 1;
    e->period = every * e->sim->ctrl_every;
    e->total = sim_steps_total(e->sim);
    e->sim->pause_control = true;
    return 0;
}

static void env_observe(QtEnv *e) {
    if (e->sim->paused) {
        CtrlIn in = sim_control_in(e->sim);
        nnctrl_inputs(&e->sim->def.nn, &in, e->sig, e->obs);
    }
}

void qt_env_reset(QtEnv *e, uint64_t seed) {
    e->sim->def.seed = seed;
    sim_reset(e->sim);
    if (e->expert_on) {
        // paused before the first update: the cascade flies it
        e->sim->ctrl.ops->engage(e->sim->ctrl.self, false);
    }
    e->done = false;
    // nothing judged yet: the first state is judged in the first step
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        e->cost[k] = 0.0;
        e->margin[k] = INFINITY;
    }
    for (int j = 0; j < NN_IO_MAX; j++) {
        e->y[j] = e->expert[j] = NAN;
    }
    env_observe(e);
}

static QtEnv *env_alloc(void) {
    QtEnv *e = calloc(1, sizeof *e);
    if (e == NULL) {
        return NULL;
    }
    e->sim = malloc(sizeof *e->sim);
    if (e->sim == NULL) {
        free(e);
        return NULL;
    }
    return e;
}

QtEnv *qt_env_new(const char *config, const char *scenario, const char *const *sets, int nsets,
                  char *err, size_t errsz) {
    QtEnv *e = env_alloc();
    if (e == NULL || source_init(&e->src, config, scenario, sets, nsets) != 0) {
        qt_env_free(e);
        errf(err, errsz, "out of memory");
        return NULL;
    }
    e->cfg = config_build(&e->src, NULL, 0, err, errsz);
    if (e->cfg == NULL || env_start(e, err, errsz) != 0) {
        qt_env_free(e);
        return NULL;
    }
    qt_env_reset(e, e->cfg->sim.seed);
    return e;
}

void qt_env_free(QtEnv *e) {
    if (e == NULL) {
        return;
    }
    if (e->cfg != NULL && !e->shared_cfg) {
        cfg_fini(e->cfg);
        free(e->cfg);
    }
    source_free(&e->src);
    free(e->sim);
    free(e);
}

int qt_env_configure(QtEnv *e, const char *const *sets, int nsets, char *err, size_t errsz) {
    Config *cfg = config_build(&e->src, sets, nsets, err, errsz);
    if (cfg == NULL) {
        return -1;
    }
    Config *old = e->cfg;
    bool old_shared = e->shared_cfg;
    Sim *sim = malloc(sizeof *sim);
    if (sim == NULL) {
        cfg_fini(cfg);
        free(cfg);
        return errf(err, errsz, "out of memory");
    }
    Sim *old_sim = e->sim;
    e->cfg = cfg;
    e->sim = sim;
    e->shared_cfg = false;
    if (env_start(e, err, errsz) != 0) {
        e->cfg = old;
        e->sim = old_sim;
        e->shared_cfg = old_shared;
        cfg_fini(cfg);
        free(cfg);
        free(sim);
        return -1;
    }
    free(old_sim);
    if (!old_shared) {
        cfg_fini(old);
        free(old);
    }
    qt_env_reset(e, cfg->sim.seed);
    return 0;
}

// the cascade's own value of each output at the update just made (meaningful while it flies
// every loop)
static void env_expert(QtEnv *e) {
    const Sim *sim = e->sim;
    const Cascade *c = &sim->store.nn.cascade;
    const NnSpec *sp = &sim->def.nn;
    for (int j = 0; j < sp->nout; j++) {
        double v = NAN;
        switch ((NnOutput)sp->out[j]) {
        case NN_OUT_T1:
        case NN_OUT_T2:
        case NN_OUT_T3:
        case NN_OUT_T4:
            v = sim->cmd.u[IN_T1 + (sp->out[j] - NN_OUT_T1)];
            break;
        case NN_OUT_TTOT:
            v = c->ttot;
            break;
        case NN_OUT_TAU:
            v = c->tau;
            break;
        case NN_OUT_THETA_REF:
            v = c->theta_ref;
            break;
        case NN_OUT_UL:
            v = sim->cmd.u[IN_UL];
            break;
        default:
            break;
        }
        e->expert[j] = v;
    }
}

// the costs and least margins of the state just reached
static void env_account(QtEnv *e) {
    double m[SAFETY_RULE_COUNT];
    safety_margins(e->sim, m, NULL);
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        if (m[k] < e->margin[k]) {
            e->margin[k] = m[k];
        }
        if (m[k] < 0.0) {
            e->cost[k] = 1.0;
        }
    }
}

int qt_env_step(QtEnv *e, const double *y, char *err, size_t errsz) {
    Sim *sim = e->sim;
    NnCtrl *n = &sim->store.nn;
    int nact = sim->def.nn.nout;
    if (e->done) {
        errf(err, errsz, "the run has ended (t = %g s, %s): reset before stepping again",
             sim_time(sim), sim->status == SIM_OK ? "truncated" : sim->reason);
        return QT_STEP_ERROR;
    }
    for (int j = 0; j < nact; j++) {
        if (!isfinite(y[j])) {
            errf(err, errsz, "action %d (%s) is not finite", j,
                 nn_output_names[sim->def.nn.out[j]]);
            return QT_STEP_ERROR;
        }
        e->y[j] = y[j];
    }
    nnctrl_give(n, e->y);
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        e->cost[k] = 0.0;
        e->margin[k] = INFINITY;
    }
    // each state is judged once its stages have run: the paused one at the start, each
    // state stepped to unless it pauses (that one belongs to the next step)
    sim_resume(sim);
    env_expert(e);
    env_account(e);
    // physics steps to the next evaluation; updates between evaluations go straight on
    for (long k = 0; sim->status == SIM_OK && sim->step < e->total; k++) {
        sim_step(sim);
        if (sim->paused) {
            if (nnctrl_due(n) || k + 1 >= e->period || sim->step >= e->total) {
                break;
            }
            sim_resume(sim);
        }
        env_account(e);
    }
    if (sim->paused && sim->step >= e->total) {
        // the last update holds the action, as a run's last state has its commands
        sim_resume(sim);
        env_account(e);
    }
    env_observe(e);
    if (sim->status != SIM_OK) {
        e->done = true;
        return QT_STEP_TERMINATED;
    }
    if (sim->step >= e->total) {
        e->done = true;
        return QT_STEP_TRUNCATED;
    }
    return QT_STEP_OK;
}

uint64_t qt_env_seed(const QtEnv *e) {
    return e->sim->def.seed;
}

void qt_env_expert(QtEnv *e, int on) {
    e->expert_on = on != 0;
}

const char *qt_source_dir(void) {
    return QT_SOURCE_DIR;
}

// the fields of QT_FIELD_PACKED, in order
static const QtField qt_packed[] = {
    QT_FIELD_OBS,     QT_FIELD_STATE,    QT_FIELD_REF,         QT_FIELD_TIME,
    QT_FIELD_TENSION, QT_FIELD_SCN_STEP, QT_FIELD_EVENT_COUNT, QT_FIELD_COSTS,
    QT_FIELD_MARGINS, QT_FIELD_COMMAND,  QT_FIELD_EXPERT,
};
enum { QT_PACKED_N = sizeof qt_packed / sizeof qt_packed[0] };

int qt_field_width(const QtEnv *e, QtField f) {
    switch (f) {
    case QT_FIELD_OBS:
    case QT_FIELD_SIGNALS:
        return e->sim->def.nn.nin;
    case QT_FIELD_STATE:
        return ST_COUNT;
    case QT_FIELD_REF:
        return 3;
    case QT_FIELD_TIME:
    case QT_FIELD_TENSION:
    case QT_FIELD_SCN_STEP:
        return 1;
    case QT_FIELD_COSTS:
    case QT_FIELD_MARGINS:
    case QT_FIELD_MARGINS_NOW:
        return SAFETY_RULE_COUNT;
    case QT_FIELD_ACTION:
    case QT_FIELD_COMMAND:
    case QT_FIELD_EXPERT:
        return e->sim->def.nn.nout;
    case QT_FIELD_INPUT:
        return IN_COUNT;
    case QT_FIELD_REWARD_W:
        return CFG_REWARD_COUNT;
    case QT_FIELD_EVENT_COUNT:
        return 1;
    case QT_FIELD_PACKED: {
        int w = 0;
        for (int k = 0; k < QT_PACKED_N; k++) {
            w += qt_field_width(e, qt_packed[k]);
        }
        return w;
    }
    default:
        return 0;
    }
}

void qt_env_get(const QtEnv *e, QtField f, double *out) {
    const Sim *sim = e->sim;
    const NnSpec *sp = &sim->def.nn;
    int w = qt_field_width(e, f);
    switch (f) {
    case QT_FIELD_OBS:
        memcpy(out, e->obs, (size_t)w * sizeof *out);
        break;
    case QT_FIELD_SIGNALS:
        memcpy(out, e->sig, (size_t)w * sizeof *out);
        break;
    case QT_FIELD_STATE:
        memcpy(out, sim->s.s, sizeof sim->s.s);
        break;
    case QT_FIELD_REF:
        out[0] = sim->ref.x;
        out[1] = sim->ref.z;
        out[2] = sim->ref.l;
        break;
    case QT_FIELD_TIME:
        out[0] = sim_time(sim);
        break;
    case QT_FIELD_TENSION:
        out[0] = sim->q;
        break;
    case QT_FIELD_SCN_STEP:
        out[0] = sim->def.scenario.nsteps > 0 ? (double)sim->player.step : -1.0;
        break;
    case QT_FIELD_COSTS:
        memcpy(out, e->cost, sizeof e->cost);
        break;
    case QT_FIELD_MARGINS:
        memcpy(out, e->margin, sizeof e->margin);
        break;
    case QT_FIELD_MARGINS_NOW:
        safety_margins(sim, out, NULL);
        break;
    case QT_FIELD_ACTION:
        memcpy(out, e->y, (size_t)w * sizeof *out);
        break;
    case QT_FIELD_COMMAND:
        for (int j = 0; j < w; j++) {
            out[j] = sp->out_offset[j] + sp->out_scale[j] * e->y[j];
        }
        break;
    case QT_FIELD_EXPERT:
        memcpy(out, e->expert, (size_t)w * sizeof *out);
        break;
    case QT_FIELD_INPUT:
        memcpy(out, sim->u.u, sizeof sim->u.u);
        break;
    case QT_FIELD_REWARD_W:
        memcpy(out, e->cfg->reward, sizeof e->cfg->reward);
        break;
    case QT_FIELD_EVENT_COUNT:
        out[0] = (double)sim->log.count;
        break;
    case QT_FIELD_PACKED:
        for (int k = 0; k < QT_PACKED_N; k++) {
            qt_env_get(e, qt_packed[k], out);
            out += qt_field_width(e, qt_packed[k]);
        }
        break;
    default:
        break;
    }
}

int qt_env_nobs(const QtEnv *e) {
    return e->sim->def.nn.nin;
}

int qt_env_nact(const QtEnv *e) {
    return e->sim->def.nn.nout;
}

long qt_env_period_steps(const QtEnv *e) {
    return e->period;
}

double qt_env_dt(const QtEnv *e) {
    return e->sim->def.dt;
}

double qt_env_duration(const QtEnv *e) {
    return e->sim->def.duration;
}

const char *qt_env_obs_name(const QtEnv *e, int i) {
    return i >= 0 && i < e->sim->def.nn.nin ? nn_signal_names[e->sim->def.nn.in[i]] : "";
}

const char *qt_env_act_name(const QtEnv *e, int j) {
    return j >= 0 && j < e->sim->def.nn.nout ? nn_output_names[e->sim->def.nn.out[j]] : "";
}

double qt_env_act_offset(const QtEnv *e, int j) {
    return j >= 0 && j < e->sim->def.nn.nout ? e->sim->def.nn.out_offset[j] : NAN;
}

double qt_env_act_scale(const QtEnv *e, int j) {
    return j >= 0 && j < e->sim->def.nn.nout ? e->sim->def.nn.out_scale[j] : NAN;
}

const char *qt_env_reason(const QtEnv *e) {
    return e->sim->reason;
}

const char *qt_env_status(const QtEnv *e) {
    return sim_status_info[e->sim->status].name;
}

int qt_vary_draw(const char *const *items, int n, uint64_t seed, double *values, char *err,
                 size_t errsz) {
    if (n < 0 || n > VARY_MAX) {
        return errf(err, errsz, "vary: %d keys, at most %d", n, VARY_MAX);
    }
    Vary *v = malloc((size_t)(n > 0 ? n : 1) * sizeof *v);
    if (v == NULL) {
        return errf(err, errsz, "out of memory");
    }
    int rc = 0;
    for (int j = 0; j < n && rc == 0; j++) {
        rc = vary_parse(items[j], &v[j], true, err, errsz);
    }
    if (rc == 0) {
        vary_sample(v, n, seed, values);
    }
    free(v);
    return rc;
}

int qt_rule_count(void) {
    return SAFETY_RULE_COUNT;
}

const char *qt_rule_name(int k) {
    return k >= 0 && k < SAFETY_RULE_COUNT ? event_info[safety_rules[k].kind].name : "";
}

const char *qt_event_name(int k) {
    return k >= 0 && k < EV_KIND_COUNT ? event_info[k].name : "";
}

int qt_env_events(const QtEnv *e, unsigned long seq, double *out, int cap, unsigned long *next) {
    const EventLog *log = &e->sim->log;
    int n = 0;
    for (unsigned long s = seq; s < log->count && n < cap; s++) {
        const Event *ev = sim_event(e->sim, s);
        if (ev == NULL) {
            continue;
        }
        double *o = out + 5 * n++;
        o[0] = (double)ev->kind;
        o[1] = ev->t0;
        o[2] = ev->t1;
        o[3] = ev->peak;
        o[4] = ev->open ? 1.0 : 0.0;
    }
    *next = log->count;
    return n;
}

// --- batches -----------------------------------------------------------------------------

struct QtBatch {
    int n, nthreads;
    QtEnv **env;
    Config *cfg; // the config the environments share until one is configured apart (owned)
};

QtBatch *qt_batch_new(const char *config, const char *scenario, const char *const *sets, int nsets,
                      int n, int nthreads, char *err, size_t errsz) {
    if (n < 1) {
        errf(err, errsz, "a batch needs at least one environment, got %d", n);
        return NULL;
    }
    QtBatch *b = calloc(1, sizeof *b);
    if (b == NULL || (b->env = calloc((size_t)n, sizeof *b->env)) == NULL) {
        free(b);
        errf(err, errsz, "out of memory");
        return NULL;
    }
    b->n = n;
    if (nthreads < 1) {
        long cpus = sysconf(_SC_NPROCESSORS_ONLN);
        nthreads = cpus > 0 ? (int)cpus : 1;
    }
    b->nthreads = nthreads < n ? nthreads : n;
    b->env[0] = qt_env_new(config, scenario, sets, nsets, err, errsz);
    if (b->env[0] == NULL) {
        qt_batch_free(b);
        return NULL;
    }
    // every environment shares the batch's config (the first one's, handed over)
    b->cfg = b->env[0]->cfg;
    b->env[0]->shared_cfg = true;
    for (int i = 1; i < n; i++) {
        QtEnv *e = env_alloc();
        b->env[i] = e;
        if (e == NULL || source_init(&e->src, config, scenario, sets, nsets) != 0) {
            qt_batch_free(b);
            errf(err, errsz, "out of memory");
            return NULL;
        }
        e->cfg = b->cfg;
        e->shared_cfg = true;
        if (env_start(e, err, errsz) != 0) {
            qt_batch_free(b);
            return NULL;
        }
        qt_env_reset(e, e->cfg->sim.seed);
    }
    return b;
}

void qt_batch_free(QtBatch *b) {
    if (b == NULL) {
        return;
    }
    for (int i = 0; i < b->n; i++) {
        qt_env_free(b->env[i]);
    }
    if (b->cfg != NULL) {
        cfg_fini(b->cfg);
        free(b->cfg);
    }
    free(b->env);
    free(b);
}

QtEnv *qt_batch_env(QtBatch *b, int i) {
    return i >= 0 && i < b->n ? b->env[i] : NULL;
}

void qt_batch_reset(QtBatch *b, const unsigned char *mask, const uint64_t *seeds) {
    for (int i = 0; i < b->n; i++) {
        if (mask == NULL || mask[i]) {
            qt_env_reset(b->env[i], seeds[i]);
        }
    }
}

typedef struct {
    QtBatch *b;
    const double *Y;
    int *flags;
    int from, to;
} BatchJob;

static void *batch_run(void *arg) {
    BatchJob *j = arg;
    for (int i = j->from; i < j->to; i++) {
        QtEnv *e = j->b->env[i];
        int nact = e->sim->def.nn.nout;
        j->flags[i] = e->done ? QT_STEP_ERROR : qt_env_step(e, j->Y + (size_t)i * nact, NULL, 0);
    }
    return NULL;
}

int qt_batch_step(QtBatch *b, const double *Y, int *flags, char *err, size_t errsz) {
    int nact = b->env[0]->sim->def.nn.nout;
    for (int i = 0; i < b->n; i++) {
        if (b->env[i]->sim->def.nn.nout != nact) {
            return errf(err, errsz, "environment %d has %d outputs, environment 0 has %d", i,
                        b->env[i]->sim->def.nn.nout, nact);
        }
        for (int j = 0; j < nact; j++) {
            if (!isfinite(Y[(size_t)i * (size_t)nact + (size_t)j])) {
                return errf(err, errsz, "action [%d, %d] is not finite", i, j);
            }
        }
    }
    int nt = b->nthreads;
    BatchJob jobs[64];
    pthread_t th[64];
    if (nt > 64) {
        nt = 64;
    }
    for (int t = 0; t < nt; t++) {
        jobs[t] =
            (BatchJob){b, Y, flags, (int)((long)b->n * t / nt), (int)((long)b->n * (t + 1) / nt)};
    }
    int started = 0;
    for (int t = 1; t < nt; t++) {
        if (pthread_create(&th[t], NULL, batch_run, &jobs[t]) != 0) {
            break;
        }
        started = t;
    }
    // the calling thread takes the first share, and any share a thread could not take
    batch_run(&jobs[0]);
    for (int t = started + 1; t < nt; t++) {
        batch_run(&jobs[t]);
    }
    for (int t = 1; t <= started; t++) {
        pthread_join(th[t], NULL);
    }
    return 0;
}

void qt_batch_get(const QtBatch *b, QtField f, double *out) {
    size_t off = 0;
    for (int i = 0; i < b->n; i++) {
        qt_env_get(b->env[i], f, out + off);
        off += (size_t)qt_field_width(b->env[i], f);
    }
}
