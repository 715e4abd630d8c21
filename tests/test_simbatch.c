// The batch (core/simbatch.h) against the scalar Sim: random batches of 37 flights (not a
// multiple of the vector width) with mixed parameters, some going slack, some on the ground,
// some with wind and noise, flown 10 s together and one by one, compared bit for bit at every
// step: state, status, events and statistics.
#include <limits.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "config/config.h"
#include "core/simbatch.h"
#include "core/disturb.h"
#include "harness.h"

#define FLIGHTS 37

// the base definitions the flights vary: the shipped config and three scenarios
static const char *const families[] = {NULL, "delivery", "slack", "gust"};
#define NFAM 4

static int load_family(int f, SimDef *def) {
    Config cfg;
    char err[1024], path[512];
    cfg_defaults(&cfg);
    int rc = cfg_load(&cfg, QT_SOURCE_DIR "/config.yaml", err, sizeof err);
    if (rc == 0 && families[f] != NULL) {
        snprintf(path, sizeof path, "%s/scenarios/%s.yaml", QT_SOURCE_DIR, families[f]);
        rc = cfg_load_scenario(&cfg, path, err, sizeof err);
    }
    if (rc == 0) {
        rc = cfg_finish(&cfg, err, sizeof err);
    }
    if (rc != 0) {
        fprintf(stderr, "  %s\n", err);
        return -1;
    }
    *def = cfg.sim;
    cfg_fini(&cfg);
    return 0;
}

// uniform in [lo, hi)
static double uni(Rng *r, double lo, double hi) {
    return lo + (hi - lo) * rng_uniform(r);
}

// flight k of a batch drawn with seed: a family and its parameters varied
static void draw(Rng *r, const SimDef base[NFAM], SimDef *d, int *fam) {
    int f = (int)(rng_uniform(r) * NFAM);
    *fam = f;
    *d = base[f];
    d->duration = 10.0;
    d->seed = (uint64_t)(rng_uniform(r) * 1e9);
    d->params.m_p *= uni(r, 0.6, 1.6);
    d->params.m_q *= uni(r, 0.8, 1.2);
    d->params.winch_omega *= uni(r, 0.7, 1.3);
    d->gains[LOOP_X].kp *= uni(r, 0.8, 1.2);
    d->gains[LOOP_Z].kd *= uni(r, 0.8, 1.2);
    d->ref.x += uni(r, -1.0, 1.0);
    d->initial.s[ST_PHI] += uni(r, -0.2, 0.2);
    double u = rng_uniform(r);
    if (u < 0.2) {
        d->disturb.wind[0] = uni(r, -3.0, 3.0); // wind: drag terms, the scalar path
        d->params.drag_q_lin = 0.1;
    } else if (u < 0.35) {
        d->disturb.noise[ST_XQ] = 0.01; // sensor noise: vector path, noisy controller
        d->disturb.noise_q = 0.05;
    } else if (u < 0.45) {
        d->initial.s[ST_LD] = -1.5; // reeling in fast: slack at once
    }
}

// a random batch of FLIGHTS flights drawn with seed into defs, the families counted into
// fam_seen (NULL: not counted). Returns 0, or -1 when a family does not load.
static int draw_batch(uint64_t seed, SimDef *defs, int fam_seen[NFAM]) {
    SimDef base[NFAM];
    for (int f = 0; f < NFAM; f++) {
        if (load_family(f, &base[f]) != 0) {
            return -1;
        }
    }
    Rng r;
    rng_seed(&r, seed, 7);
    for (int k = 0; k < FLIGHTS; k++) {
        int f;
        draw(&r, base, &defs[k], &f);
        if (fam_seen != NULL) {
            fam_seen[f]++;
        }
    }
    return 0;
}

// the networks' controllers of a and b bit for bit: clock, commands held, what the last
// evaluation read and gave
static bool same_network(const NnCtrl *a, const NnCtrl *b) {
    const NnSpec *sp = a->spec;
    const CascadeGiven *ga = &a->given, *gb = &b->given;
    return a->active == b->active && a->count == b->count && ga->has == gb->has &&
           ga->theta_ref == gb->theta_ref && ga->tau == gb->tau && ga->ttot == gb->ttot &&
           memcmp(ga->rotor, gb->rotor, sizeof ga->rotor) == 0 && ga->ul == gb->ul &&
           memcmp(a->sig, b->sig, (size_t)sp->nin * sizeof a->sig[0]) == 0 &&
           memcmp(a->xin, b->xin, (size_t)sp->nin * sizeof a->xin[0]) == 0 &&
           memcmp(a->y, b->y, (size_t)sp->nout * sizeof a->y[0]) == 0;
}

// the cascades of a and b bit for bit: every loop's memory and last terms (and a network's)
static bool same_cascade(const Sim *a, const Sim *b) {
    if (a->kind != CTRL_PID && a->kind != CTRL_NN) {
        return true;
    }
    const Cascade *ca = &a->store.cascade, *cb = &b->store.cascade;
    if (a->kind == CTRL_NN) {
        if (!same_network(&a->store.nn, &b->store.nn)) {
            return false;
        }
        ca = &a->store.nn.cascade;
        cb = &b->store.nn.cascade;
    }
    bool ok = ca->theta_ref == cb->theta_ref && ca->ttot == cb->ttot && ca->tau == cb->tau &&
              ca->mixer_limited == cb->mixer_limited;
    for (int k = 0; ok && k < LOOP_COUNT; k++) {
        const Pid *pa = &ca->loop[k], *pb = &cb->loop[k];
        ok = pa->iterm == pb->iterm && pa->dterm == pb->dterm && pa->primed == pb->primed &&
             pa->last.ref == pb->last.ref && pa->last.meas == pb->last.meas &&
             pa->last.p == pb->last.p && pa->last.i == pb->last.i && pa->last.d == pb->last.d &&
             pa->last.out == pb->last.out && pa->last.saturated == pb->last.saturated &&
             pa->last.frozen == pb->last.frozen;
    }
    return ok;
}

// a and b bit for bit: state, input, what the controller saw, the controller, status,
// statistics, the monitor's memory and every event
static int same(const Sim *a, const Sim *b, int flight, long step) {
    bool ok =
        memcmp(a->x, b->x, sizeof a->x) == 0 && a->status == b->status && a->tether == b->tether &&
        a->log.count == b->log.count && memcmp(&a->stats, &b->stats, sizeof a->stats) == 0 &&
        a->q == b->q && memcmp(a->k1, b->k1, sizeof a->k1) == 0 && a->step == b->step &&
        memcmp(&a->u, &b->u, sizeof a->u) == 0 && memcmp(&a->cmd, &b->cmd, sizeof a->cmd) == 0 &&
        a->saturated == b->saturated && a->winch_cut == b->winch_cut && a->sat_run == b->sat_run &&
        a->r == b->r && a->rdot == b->rdot && a->landed == b->landed &&
        memcmp(&a->meas, &b->meas, sizeof a->meas) == 0 && a->meas_q == b->meas_q &&
        memcmp(&a->ref, &b->ref, sizeof a->ref) == 0 &&
        memcmp(a->log.worst, b->log.worst, sizeof a->log.worst) == 0 &&
        memcmp(a->log.open_seq, b->log.open_seq, sizeof a->log.open_seq) == 0 && same_cascade(a, b);
    for (unsigned long e = 0; ok && e < a->log.count; e++) {
        const Event *ea = sim_event(a, e), *eb = sim_event(b, e);
        ok = (ea == NULL) == (eb == NULL) &&
             (ea == NULL || (ea->kind == eb->kind && ea->t0 == eb->t0 && ea->t1 == eb->t1 &&
                             ea->peak == eb->peak && ea->open == eb->open));
    }
    if (!ok) {
        fprintf(stderr, "  flight %d differs after step %ld: x_q %.17g / %.17g, events %lu / %lu\n",
                flight, step, a->x[ST_XQ], b->x[ST_XQ], a->log.count, b->log.count);
    }
    return ok;
}

// fly the batch defs on path (kernels isa) against the flights alone, reading the batch's
// flights every every steps and at the end; *share gets the vector share, *pack the share
// run whole in packs
static int fly_defs(const SimDef *defs, SimBatchPath path, SimBatchIsa isa, long every,
                    double *share, double *pack, bool *slack_seen, bool *ground_seen) {
    SimBatch b;
    char err[256];
    if (simbatch_init(&b, defs, FLIGHTS, path, err, sizeof err) != 0) {
        fprintf(stderr, "  %s\n", err);
        return -1;
    }
    Sim *alone = calloc(FLIGHTS, sizeof *alone);
    int rc =
        alone == NULL || (path == SIMBATCH_PATH_VECTOR && simbatch_set_isa(&b, isa) != 0) ? -1 : 0;
    for (int k = 0; rc == 0 && k < FLIGHTS; k++) {
        rc = sim_init(&alone[k], &defs[k]);
    }
    long steps = sim_steps_total(&alone[0]);
    for (long s = 0; rc == 0 && s < steps; s++) {
        simbatch_step(&b);
        bool look = (s + 1) % every == 0 || s == steps - 1;
        for (int k = 0; rc == 0 && k < FLIGHTS; k++) {
            sim_step(&alone[k]);
            rc = !look || same(simbatch_sim(&b, k), &alone[k], k, s) ? 0 : -1;
            *slack_seen |= alone[k].tether == TETHER_FREE;
            *ground_seen |= alone[k].landed || alone[k].tether == TETHER_RESTING;
        }
    }
    *share = simbatch_vector_share(&b);
    *pack = simbatch_pack_share(&b);
    free(alone);
    simbatch_free(&b);
    return rc;
}

// fly one random batch drawn with seed (fly_defs)
static int fly_batch(uint64_t seed, SimBatchPath path, SimBatchIsa isa, long every, double *share,
                     double *pack, int fam_seen[NFAM], bool *slack_seen, bool *ground_seen) {
    static SimDef defs[FLIGHTS];
    if (draw_batch(seed, defs, fam_seen) != 0) {
        return -1;
    }
    return fly_defs(defs, path, isa, every, share, pack, slack_seen, ground_seen);
}

// the vector path gives each flight exactly its scalar trajectory, events and results, read
// at every step (each flight leaves its pack and comes back every step)
static void test_vector_matches_scalar(void) {
    int fam[NFAM] = {0};
    bool slack = false, ground = false;
    for (uint64_t seed = 1; seed <= 2; seed++) {
        double share = 0.0, pack = 0.0;
        ENSURE(fly_batch(seed, SIMBATCH_PATH_VECTOR, simbatch_isa_best(), 1, &share, &pack, fam,
                         &slack, &ground) == 0);
        ENSURE(share > 0.3 && share < 1.0);  // both paths took part
        ENSURE(pack > 0.02 && pack < share); // and the packs, not for every vector step
    }
    ENSURE(slack && ground); // the mix did go slack and touch the ground
    for (int f = 0; f < NFAM; f++) {
        ENSURE(fam[f] > 0);
    }
}

// read only now and then, flights stay in their packs for hundreds of steps: the packs'
// arrays are their state of record, and what comes back out is still the scalar Sim's, on
// every kernel this machine runs
static void test_packs_keep_state(void) {
    for (int isa = 0; isa < SIMBATCH_ISA_COUNT; isa++) {
        if (isa > (int)simbatch_isa_best()) {
            continue;
        }
        int fam[NFAM] = {0};
        bool slack = false, ground = false;
        double share = 0.0, pack = 0.0;
        ENSURE(fly_batch(7 + (uint64_t)isa, SIMBATCH_PATH_VECTOR, (SimBatchIsa)isa, 997, &share,
                         &pack, fam, &slack, &ground) == 0);
        ENSURE(pack > 0.1 && pack < share);
    }
}

// the scalar path is sim_step itself
static void test_scalar_path_matches(void) {
    int fam[NFAM] = {0};
    bool slack = false, ground = false;
    double share = 1.0, pack = 1.0;
    ENSURE(fly_batch(3, SIMBATCH_PATH_SCALAR, SIMBATCH_ISA_GENERIC, 1, &share, &pack, fam, &slack,
                     &ground) == 0);
    ENSURE(share == 0.0 && pack == 0.0);
}

// with the stages' trig by rotation, the vector path stays within 1e-9 of
// the scalar Sim over 10 s (the flights read now and then, so they stay in their packs)
static int trig_close(SimBatchTrig trig) {
    SimDef base;
    if (load_family(0, &base) != 0) {
        return -1;
    }
    Rng r;
    rng_seed(&r, 11, 7);
    static SimDef defs[FLIGHTS];
    for (int k = 0; k < FLIGHTS; k++) {
        defs[k] = base;
        defs[k].duration = 10.0;
        defs[k].params.m_p *= uni(&r, 0.6, 1.6);
        defs[k].ref.x += uni(&r, -1.0, 1.0);
        defs[k].initial.s[ST_PHI] += uni(&r, -0.2, 0.2);
    }
    SimBatch b;
    char err[256];
    if (simbatch_init(&b, defs, FLIGHTS, SIMBATCH_PATH_VECTOR, err, sizeof err) != 0) {
        return -1;
    }
    Sim *alone = calloc(FLIGHTS, sizeof *alone);
    int rc = alone != NULL && simbatch_set_trig(&b, trig) == 0 ? 0 : -1;
    for (int k = 0; rc == 0 && k < FLIGHTS; k++) {
        rc = sim_init(&alone[k], &defs[k]);
    }
    double worst = 0.0;
    bool differs = false;
    long steps = rc == 0 ? sim_steps_total(&alone[0]) : 0;
    for (long s = 0; s < steps; s++) {
        simbatch_step(&b);
        for (int k = 0; k < FLIGHTS; k++) {
            sim_step(&alone[k]);
            for (int i = 0; (s + 1) % 500 == 0 && i < ST_COUNT; i++) {
                double d = fabs(simbatch_sim(&b, k)->x[i] - alone[k].x[i]);
                worst = d > worst ? d : worst;
                differs |= d != 0.0;
            }
        }
    }
    free(alone);
    simbatch_free(&b);
    fprintf(stderr, "  %s: largest difference %.3g\n", simbatch_trig_names[trig], worst);
    // another trig, and the same physics
    return rc == 0 && differs && worst <= 1e-9 ? 0 : -1;
}

static void test_rotate_trig_close(void) {
    ENSURE(trig_close(SIMBATCH_TRIG_ROTATE) == 0);
}

// simbatch_run (groups of flights through all the steps) ends where stepping all does
static void test_run_matches_steps(void) {
    static SimDef defs[FLIGHTS];
    ENSURE(draw_batch(5, defs, NULL) == 0);
    SimBatch a, b;
    char err[256];
    ENSURE(simbatch_init(&a, defs, FLIGHTS, SIMBATCH_PATH_AUTO, err, sizeof err) == 0);
    ENSURE(simbatch_init(&b, defs, FLIGHTS, SIMBATCH_PATH_AUTO, err, sizeof err) == 0);
    long steps = 3000;
    simbatch_run(&a, steps);
    for (long s = 0; s < steps; s++) {
        simbatch_step(&b);
    }
    bool ok =
        a.steps_vec == b.steps_vec && a.steps_sca == b.steps_sca && a.steps_pack == b.steps_pack;
    for (int k = 0; ok && k < FLIGHTS; k++) {
        ok = same(simbatch_sim(&a, k), simbatch_sim(&b, k), k, steps);
    }
    simbatch_free(&a);
    simbatch_free(&b);
    ENSURE(ok);
}

// one thread's part of a batch (test_threads_match)
typedef struct {
    SimBatch *b;
    int from, to;
    SimBatchCount cnt;
} Part;

static void *run_part(void *arg) {
    Part *pt = arg;
    simbatch_run_range(pt->b, pt->from, pt->to, 3000, &pt->cnt);
    return NULL;
}

// the batch split at packs over three threads (one part not a whole number of groups) ends
// where one thread does
static void test_threads_match(void) {
    static SimDef defs[FLIGHTS];
    ENSURE(draw_batch(13, defs, NULL) == 0);
    SimBatch a, b;
    char err[256];
    ENSURE(simbatch_init(&a, defs, FLIGHTS, SIMBATCH_PATH_VECTOR, err, sizeof err) == 0);
    ENSURE(simbatch_init(&b, defs, FLIGHTS, SIMBATCH_PATH_VECTOR, err, sizeof err) == 0);
    simbatch_run(&a, 3000);
    enum { PARTS = 3 };
    Part pt[PARTS];
    pthread_t th[PARTS];
    int started = 0;
    for (int k = 0; k < PARTS; k++) {
        pt[k] = (Part){.b = &b};
        simbatch_share(&b, k, PARTS, &pt[k].from, &pt[k].to);
        ENSURE(pt[k].from % 4 == 0 && pt[k].from < pt[k].to);
        started += pthread_create(&th[k], NULL, run_part, &pt[k]) == 0;
    }
    ENSURE(started == PARTS);
    unsigned long long vec = 0, pack = 0;
    for (int k = 0; k < PARTS; k++) {
        pthread_join(th[k], NULL);
        vec += pt[k].cnt.vec;
        pack += pt[k].cnt.pack;
    }
    bool ok = vec == a.steps_vec && pack == a.steps_pack && pt[PARTS - 1].to == FLIGHTS;
    for (int k = 0; ok && k < FLIGHTS; k++) {
        ok = same(simbatch_sim(&a, k), simbatch_sim(&b, k), k, 3000);
    }
    simbatch_free(&a);
    simbatch_free(&b);
    ENSURE(ok);
}

// --- network flights ----------------------------------------------------------------------

// the network families: a 10-64-64-5 tanh network on the rotors and the winch (actuators), and
// controllers/pd_outer.onnx on the outer loop over the cascade (the network scenario, which
// hands every loop back to the cascade at 8 s); their configs own the networks
static const char *const nn_families[] = {"controllers/mlp_bench.yaml", "scenarios/network.yaml"};
#define NNFAM 2
static Config nn_cfg[NNFAM];
static bool nn_loaded;

static int nets_load(void) {
    char err[1024], path[512];
    for (int f = 0; !nn_loaded && f < NNFAM; f++) {
        Config *cfg = &nn_cfg[f];
        cfg_defaults(cfg);
        snprintf(path, sizeof path, "%s/%s", QT_SOURCE_DIR, nn_families[f]);
        if (cfg_load(cfg, QT_SOURCE_DIR "/config.yaml", err, sizeof err) != 0 ||
            cfg_load_scenario(cfg, path, err, sizeof err) != 0 ||
            cfg_finish(cfg, err, sizeof err) != 0 || cfg->sim.nn.net == NULL) {
            fprintf(stderr, "  %s: %s\n", nn_families[f], err);
            return -1;
        }
    }
    nn_loaded = true;
    return 0;
}

static void nets_unload(void) {
    for (int f = 0; nn_loaded && f < NNFAM; f++) {
        cfg_fini(&nn_cfg[f]);
    }
    nn_loaded = false;
}

// a random batch of FLIGHTS mixing network flights (a third on the actuators, a third on the
// outer loop, each network every 1 to 20 steps, a few with sensor noise) with the cascade's;
// *nets_out gets the number of each network family
static int draw_nn_batch(uint64_t seed, SimDef *defs, int nets_out[NNFAM]) {
    static SimDef base[NFAM];
    if (nets_load() != 0 || draw_batch(seed, defs, NULL) != 0) {
        return -1;
    }
    for (int f = 0; f < NFAM; f++) {
        if (load_family(f, &base[f]) != 0) {
            return -1;
        }
    }
    Rng r;
    rng_seed(&r, seed, 9);
    for (int k = 0; k < FLIGHTS; k++) {
        double u = rng_uniform(&r);
        if (u >= 2.0 / 3.0) {
            continue; // the cascade's flight draw_batch drew
        }
        int f = u < 1.0 / 3.0 ? 0 : 1;
        nets_out[f]++;
        SimDef *d = &defs[k];
        *d = nn_cfg[f].sim;
        d->duration = 10.0;
        d->seed = (uint64_t)(rng_uniform(&r) * 1e9);
        d->nn.period = d->dt * (double)(1 + (int)(rng_uniform(&r) * 20.0));
        d->ref.x += uni(&r, -0.5, 0.5);
        d->initial.s[ST_PHI] += uni(&r, -0.15, 0.15);
        d->params.winch_omega *= uni(&r, 0.7, 1.3);
        d->gains[LOOP_Z].kd *= uni(&r, 0.8, 1.2);
        if (f == 1) {
            d->params.m_p *= uni(&r, 0.7, 1.3); // the cascade's z loop holds it
            d->gains[LOOP_THETA].kp *= uni(&r, 0.8, 1.2);
        } else {
            d->ref.l += uni(&r, -0.2, 0.2);
        }
        if (rng_uniform(&r) < 0.1) {
            d->disturb.noise[ST_XQ] = 0.01; // noise: plain, not quiet
        }
    }
    return 0;
}

// network flights in packs among the cascade's, read at every step (out of their packs and in
// again every step, a network evaluating at the step's update among them) and now and then
// (in their packs for hundreds of steps, networks evaluating in them), on every kernel this
// machine runs: bit for bit the flights alone
static void test_network_packs(void) {
    static SimDef defs[FLIGHTS];
    for (int isa = 0; isa < SIMBATCH_ISA_COUNT; isa++) {
        if (isa > (int)simbatch_isa_best()) {
            continue;
        }
        for (int pass = 0; pass < 2; pass++) {
            int nets[NNFAM] = {0};
            ENSURE(draw_nn_batch(21 + (uint64_t)(2 * isa + pass), defs, nets) == 0);
            ENSURE(nets[0] >= 4 && nets[1] >= 4);
            bool slack = false, ground = false;
            double share = 0.0, pack = 0.0;
            long every = pass == 0 ? 1 : 997;
            ENSURE(fly_defs(defs, SIMBATCH_PATH_VECTOR, (SimBatchIsa)isa, every, &share, &pack,
                            &slack, &ground) == 0);
            ENSURE(pack > 0.3 && pack < share);
        }
    }
    nets_unload();
}

// whole network flights through simbatch_run with the campaign's tracking: each flight's end,
// statistics, events and worst margins are those of its flight alone tracked step by step
static void test_network_whole_flights(void) {
    static SimDef defs[FLIGHTS];
    int nets[NNFAM] = {0};
    ENSURE(draw_nn_batch(31, defs, nets) == 0);
    SimBatch b;
    char err[256];
    ENSURE(simbatch_init(&b, defs, FLIGHTS, SIMBATCH_PATH_VECTOR, err, sizeof err) == 0);
    ENSURE(simbatch_track(&b) == 0);
    simbatch_run(&b, LONG_MAX);
    bool ok = simbatch_pack_share(&b) > 0.3;
    for (int k = 0; ok && k < FLIGHTS; k++) {
        static Sim alone;
        ok = sim_init(&alone, &defs[k]) == 0;
        double m[SAFETY_RULE_COUNT], n[SAFETY_RULE_COUNT], wm[SAFETY_RULE_COUNT],
            wn[SAFETY_RULE_COUNT];
        safety_margins(&alone, wm, wn);
        for (long s = sim_steps_total(&alone); ok && s > 0 && alone.status == SIM_OK; s--) {
            if (sim_step(&alone) == SIM_OK) {
                safety_margins(&alone, m, n);
                for (int r = 0; r < SAFETY_RULE_COUNT; r++) {
                    wm[r] = m[r] < wm[r] ? m[r] : wm[r];
                    wn[r] = n[r] < wn[r] ? n[r] : wn[r];
                }
            }
        }
        const SimBatchWorst *w = simbatch_worst(&b, k);
        ok = ok && same(simbatch_sim(&b, k), &alone, k, alone.step) &&
             memcmp(w->margin, wm, sizeof wm) == 0 && memcmp(w->norm, wn, sizeof wn) == 0;
    }
    fprintf(stderr, "  in packs %.1f %%\n", 100.0 * simbatch_pack_share(&b));
    simbatch_free(&b);
    nets_unload();
    ENSURE(ok);
}

// a bad flight is named; nothing is left to free
static void test_init_errors(void) {
    SimDef d[2] = {simdef_defaults(), simdef_defaults()};
    d[1].control_dt = 1.5e-3;
    SimBatch b;
    char err[256];
    ENSURE(simbatch_init(&b, d, 2, SIMBATCH_PATH_AUTO, err, sizeof err) == -1);
    ENSURE_CONTAINS(err, "flight 1");
    ENSURE(simbatch_init(&b, d, 0, SIMBATCH_PATH_AUTO, err, sizeof err) == -1);
    ENSURE(b.sims == NULL && b.packs == NULL);
}

static const TestCase cases[] = {
    {"vector_matches_scalar", test_vector_matches_scalar},
    {"packs_keep_state", test_packs_keep_state},
    {"scalar_path_matches", test_scalar_path_matches},
    {"rotate_trig_close", test_rotate_trig_close},
    {"run_matches_steps", test_run_matches_steps},
    {"threads_match", test_threads_match},
    {"init_errors", test_init_errors},
    {"network_packs", test_network_packs},
    {"network_whole_flights", test_network_whole_flights},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
