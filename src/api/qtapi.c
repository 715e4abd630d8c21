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
#include "core/simbatch.h"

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
    bool shared_cfg; // cfg is the batch's
    Sim *sim;        // its flight (NULL in a batch: env_sim)
    SimBatch *batch; // in a batch: the flights, this one the index-th of them (else NULL)
    int index;
    long period;    // physics steps per step
    long total;     // physics steps in sim.duration
    bool done;      // terminated or truncated: reset first
    bool expert_on; // the cascade flies every loop; actions are ignored
    double y[NN_IO_MAX];
    double sig[NN_IO_MAX], obs[NN_IO_MAX];
    double cost[SAFETY_RULE_COUNT], margin[SAFETY_RULE_COUNT];
    double expert[NN_IO_MAX];
    // in a batch's step (qt_batch_step): physics steps taken, and whether it takes another
    long count;
    bool going;
};

// e's flight: its own, or the batch's brought up to date (simbatch_sim)
static Sim *env_sim(const QtEnv *e) {
    return e->batch != NULL ? simbatch_sim(e->batch, e->index) : e->sim;
}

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

// the flight cfg defines for an environment: the network's outputs come from outside
static SimDef env_def(const Config *cfg) {
    SimDef def = cfg->sim;
    def.controller = CTRL_NN;
    def.nn.net = NULL;
    def.nn.external = true;
    return def;
}

// e's step from its flight just set up, which then waits for every action
static void env_ready(QtEnv *e, Sim *sim) {
    long every = sim->def.nn.period > 0.0 ? lround(sim->def.nn.period / sim->def.control_dt) : 1;
    e->period = every * sim->ctrl_every;
    e->total = sim_steps_total(sim);
    sim->pause_control = true;
}

// set up e's own Sim from its config
static int env_start(QtEnv *e, char *err, size_t errsz) {
    SimDef def = env_def(e->cfg);
    if (sim_init(e->sim, &def) != 0) {
        return errf(err, errsz, "%s: %s", e->cfg->path, e->sim->reason);
    }
    env_ready(e, e->sim);
    return 0;
}

static void env_observe(QtEnv *e, Sim *sim) {
    if (sim->paused) {
        CtrlIn in = sim_control_in(sim);
        nnctrl_inputs(&sim->def.nn, &in, e->sig, e->obs);
    }
}

void qt_env_reset(QtEnv *e, uint64_t seed) {
    Sim *sim = env_sim(e);
    sim->def.seed = seed;
    if (e->batch != NULL) {
        simbatch_reset_flight(e->batch, e->index, NULL, NULL, 0);
    } else {
        sim_reset(sim);
    }
    if (e->expert_on) {
        // paused before the first update: the cascade flies it
        sim->ctrl.ops->engage(sim->ctrl.self, false);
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
    env_observe(e, sim);
}

// an environment with a Sim of its own (own_sim) or none (a batch's)
static QtEnv *env_alloc(bool own_sim) {
    QtEnv *e = calloc(1, sizeof *e);
    if (e == NULL) {
        return NULL;
    }
    e->sim = own_sim ? malloc(sizeof *e->sim) : NULL;
    if (own_sim && e->sim == NULL) {
        free(e);
        return NULL;
    }
    return e;
}

QtEnv *qt_env_new(const char *config, const char *scenario, const char *const *sets, int nsets,
                  char *err, size_t errsz) {
    QtEnv *e = env_alloc(true);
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
    if (e->batch != NULL) {
        // the batch's flight set up anew (as it was when refused)
        SimDef def = env_def(cfg);
        char why[256];
        if (simbatch_reset_flight(e->batch, e->index, &def, why, sizeof why) != 0) {
            errf(err, errsz, "%s: %s", cfg->path, why);
            cfg_fini(cfg);
            free(cfg);
            return -1;
        }
        e->cfg = cfg;
        e->shared_cfg = false;
        env_ready(e, env_sim(e));
        if (!old_shared) {
            cfg_fini(old);
            free(old);
        }
        qt_env_reset(e, cfg->sim.seed);
        return 0;
    }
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
static void env_expert(QtEnv *e, const Sim *sim) {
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
static void env_account(QtEnv *e, const Sim *sim) {
    double m[SAFETY_RULE_COUNT];
    safety_margins(sim, m, NULL);
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        if (m[k] < e->margin[k]) {
            e->margin[k] = m[k];
        }
        if (m[k] < 0.0) {
            e->cost[k] = 1.0;
        }
    }
}

// A step of an environment, in three parts so that a batch can take its physics steps through
// simbatch: env_begin with the actions, then while it says so a physics step of the flight and
// env_stepped, then env_end.

// the actions y (finite) given and the paused update resumed; returns whether a physics step
// follows. Each state is judged once its stages have run: the paused one at the start, each
// state stepped to unless it pauses (that one belongs to the next step)
static bool env_begin(QtEnv *e, Sim *sim, const double *y) {
    for (int j = 0; j < sim->def.nn.nout; j++) {
        e->y[j] = y[j];
    }
    nnctrl_give(&sim->store.nn, e->y);
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        e->cost[k] = 0.0;
        e->margin[k] = INFINITY;
    }
    sim_resume(sim);
    env_expert(e, sim);
    env_account(e, sim);
    e->count = 0;
    return sim->status == SIM_OK && sim->step < e->total;
}

// after a physics step of the flight: returns whether another follows. Physics steps go on
// to the next evaluation; updates between evaluations go straight on
static bool env_stepped(QtEnv *e, Sim *sim) {
    e->count++;
    if (sim->paused) {
        if (nnctrl_due(&sim->store.nn) || e->count >= e->period || sim->step >= e->total) {
            return false;
        }
        sim_resume(sim);
    }
    env_account(e, sim);
    return sim->status == SIM_OK && sim->step < e->total;
}

// the step's end: its QT_STEP_* value
static int env_end(QtEnv *e, Sim *sim) {
    if (sim->paused && sim->step >= e->total) {
        // the last update holds the action, as a run's last state has its commands
        sim_resume(sim);
        env_account(e, sim);
    }
    env_observe(e, sim);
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

int qt_env_step(QtEnv *e, const double *y, char *err, size_t errsz) {
    Sim *sim = env_sim(e);
    if (e->done) {
        errf(err, errsz, "the run has ended (t = %g s, %s): reset before stepping again",
             sim_time(sim), sim->status == SIM_OK ? "truncated" : sim->reason);
        return QT_STEP_ERROR;
    }
    for (int j = 0; j < sim->def.nn.nout; j++) {
        if (!isfinite(y[j])) {
            errf(err, errsz, "action %d (%s) is not finite", j,
                 nn_output_names[sim->def.nn.out[j]]);
            return QT_STEP_ERROR;
        }
        e->y[j] = y[j];
    }
    for (bool go = env_begin(e, sim, y); go; go = env_stepped(e, sim)) {
        sim_step(sim);
    }
    return env_end(e, sim);
}

uint64_t qt_env_seed(const QtEnv *e) {
    return env_sim(e)->def.seed;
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
        return env_sim(e)->def.nn.nin;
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
        return env_sim(e)->def.nn.nout;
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
    const Sim *sim = env_sim(e);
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
    return env_sim(e)->def.nn.nin;
}

int qt_env_nact(const QtEnv *e) {
    return env_sim(e)->def.nn.nout;
}

long qt_env_period_steps(const QtEnv *e) {
    return e->period;
}

double qt_env_dt(const QtEnv *e) {
    return env_sim(e)->def.dt;
}

double qt_env_duration(const QtEnv *e) {
    return env_sim(e)->def.duration;
}

const char *qt_env_obs_name(const QtEnv *e, int i) {
    return i >= 0 && i < env_sim(e)->def.nn.nin ? nn_signal_names[env_sim(e)->def.nn.in[i]] : "";
}

const char *qt_env_act_name(const QtEnv *e, int j) {
    return j >= 0 && j < env_sim(e)->def.nn.nout ? nn_output_names[env_sim(e)->def.nn.out[j]] : "";
}

double qt_env_act_offset(const QtEnv *e, int j) {
    return j >= 0 && j < env_sim(e)->def.nn.nout ? env_sim(e)->def.nn.out_offset[j] : NAN;
}

double qt_env_act_scale(const QtEnv *e, int j) {
    return j >= 0 && j < env_sim(e)->def.nn.nout ? env_sim(e)->def.nn.out_scale[j] : NAN;
}

const char *qt_env_reason(const QtEnv *e) {
    return env_sim(e)->reason;
}

const char *qt_env_status(const QtEnv *e) {
    return sim_status_info[env_sim(e)->status].name;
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
    const EventLog *log = &env_sim(e)->log;
    int n = 0;
    for (unsigned long s = seq; s < log->count && n < cap; s++) {
        const Event *ev = sim_event(env_sim(e), s);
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
    Config *cfg;      // the config the environments share until one is configured apart (owned)
    SimBatch flights; // their flights, stepped together (env i's is flight i)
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
    for (int i = 0; i < n; i++) {
        QtEnv *e = env_alloc(false);
        b->env[i] = e;
        if (e == NULL || source_init(&e->src, config, scenario, sets, nsets) != 0) {
            qt_batch_free(b);
            errf(err, errsz, "out of memory");
            return NULL;
        }
    }
    // every environment shares the batch's config, and its flight is the batch's
    b->cfg = config_build(&b->env[0]->src, NULL, 0, err, errsz);
    SimDef *defs = b->cfg != NULL ? malloc((size_t)n * sizeof *defs) : NULL;
    if (b->cfg != NULL && defs == NULL) {
        errf(err, errsz, "out of memory");
    }
    for (int i = 0; defs != NULL && i < n; i++) {
        defs[i] = env_def(b->cfg);
    }
    char why[256];
    int rc = defs != NULL ? simbatch_init(&b->flights, defs, n, SIMBATCH_PATH_AUTO, why, sizeof why)
                          : -1;
    free(defs);
    if (rc != 0) {
        if (defs != NULL) {
            errf(err, errsz, "%s: %s", b->cfg->path, why);
        }
        qt_batch_free(b);
        return NULL;
    }
    for (int i = 0; i < n; i++) {
        QtEnv *e = b->env[i];
        e->cfg = b->cfg;
        e->shared_cfg = true;
        e->batch = &b->flights;
        e->index = i;
        env_ready(e, env_sim(e));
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
    simbatch_free(&b->flights);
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

// one thread's share of a batch's step: the environments from..to-1 (whole packs of the
// batch's flights, simbatch_share)
typedef struct {
    QtBatch *b;
    const double *Y;
    int *flags;
    int from, to;
    SimBatchCount cnt; // its flight-steps by path
} BatchJob;

// the step of environments from..to-1 of a job's share
static void batch_group(BatchJob *j, int from, int to) {
    QtEnv **env = j->b->env;
    SimBatch *sb = &j->b->flights;
    for (int i = from; i < to; i++) {
        QtEnv *e = env[i];
        Sim *sim = env_sim(e);
        j->flags[i] = e->done ? QT_STEP_ERROR : QT_STEP_OK;
        e->going = !e->done && env_begin(e, sim, j->Y + (size_t)i * (size_t)sim->def.nn.nout);
    }
    // a physics step of every run of environments that go on, through the batch, until none
    // does (they go in step but for those that pause early, stop or reach their end)
    for (;;) {
        bool any = false;
        for (int i = from; i < to;) {
            int k = i;
            while (k < to && env[k]->going) {
                k++;
            }
            if (k > i) {
                simbatch_step_range(sb, i, k, &j->cnt);
                any = true;
            }
            i = k + 1;
        }
        if (!any) {
            break;
        }
        for (int i = from; i < to; i++) {
            QtEnv *e = env[i];
            e->going = e->going && env_stepped(e, env_sim(e));
        }
    }
    for (int i = from; i < to; i++) {
        if (j->flags[i] != QT_STEP_ERROR) {
            j->flags[i] = env_end(env[i], env_sim(env[i]));
        }
    }
}

// a job's share a few environments at a time through the whole step, so that their flights
// stay in cache (as simbatch_run flies its flights): two of the batch's packs of four
static void *batch_run(void *arg) {
    enum { GROUP = 8 };
    BatchJob *j = arg;
    for (int g = j->from; g < j->to; g += GROUP) {
        batch_group(j, g, j->to - g < GROUP ? j->to : g + GROUP);
    }
    return NULL;
}

int qt_batch_step(QtBatch *b, const double *Y, int *flags, char *err, size_t errsz) {
    int nact = env_sim(b->env[0])->def.nn.nout;
    for (int i = 0; i < b->n; i++) {
        int ni = env_sim(b->env[i])->def.nn.nout;
        if (ni != nact) {
            return errf(err, errsz, "environment %d has %d outputs, environment 0 has %d", i, ni,
                        nact);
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
        jobs[t] = (BatchJob){.b = b, .Y = Y, .flags = flags};
        simbatch_share(&b->flights, t, nt, &jobs[t].from, &jobs[t].to);
    }
    // a thread for each share but the last (the calling thread's); none for an empty one (fewer
    // packs than threads), and a share a thread could not take is the caller's too
    bool made[64] = {false};
    for (int t = 0; t + 1 < nt; t++) {
        if (jobs[t].from < jobs[t].to) {
            if (pthread_create(&th[t], NULL, batch_run, &jobs[t]) != 0) {
                break;
            }
            made[t] = true;
        }
    }
    batch_run(&jobs[nt - 1]);
    for (int t = 0; t + 1 < nt; t++) {
        if (made[t]) {
            pthread_join(th[t], NULL);
        } else {
            batch_run(&jobs[t]);
        }
    }
    for (int t = 0; t < nt; t++) {
        b->flights.steps_vec += jobs[t].cnt.vec;
        b->flights.steps_sca += jobs[t].cnt.sca;
        b->flights.steps_pack += jobs[t].cnt.pack;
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
