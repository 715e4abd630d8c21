// The runtime shield: its light model against the run it predicts, the deliberately unsafe
// network kept safe, the cascade never overridden where it is safe, the hand-overs.
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "config/config.h"
#include "core/safety.h"
#include "harness.h"

// the shipped config with the files (relative to the source tree) and the --set lines laid
// over it, and a run of it; the config owns the network the run flies: keep both
typedef struct {
    Config cfg;
    Sim sim;
} Run;

static Run *load(const char *const *files, const char *const *sets) {
    Run *r = malloc(sizeof *r);
    char err[1024], path[512];
    if (r == NULL) {
        abort();
    }
    cfg_defaults(&r->cfg);
    if (cfg_load(&r->cfg, QT_SOURCE_DIR "/config.yaml", err, sizeof err) != 0) {
        fprintf(stderr, "  %s\n", err);
        abort();
    }
    for (int k = 0; files && files[k]; k++) {
        snprintf(path, sizeof path, "%s/%s", QT_SOURCE_DIR, files[k]);
        if (cfg_load_scenario(&r->cfg, path, err, sizeof err) != 0) {
            fprintf(stderr, "  %s\n", err);
            abort();
        }
    }
    for (int k = 0; sets && sets[k]; k++) {
        if (cfg_set(&r->cfg, sets[k], err, sizeof err) != 0) {
            fprintf(stderr, "  %s\n", err);
            abort();
        }
    }
    if (cfg_finish(&r->cfg, err, sizeof err) != 0 || sim_init(&r->sim, &r->cfg.sim) != 0) {
        fprintf(stderr, "  %s %s\n", err, r->sim.reason);
        abort();
    }
    return r;
}

static void done(Run *r) {
    cfg_fini(&r->cfg);
    free(r);
}

static void fly(Sim *sim) {
    while (sim_step(sim) == SIM_OK && sim->step < sim_steps_total(sim)) {
    }
}

static unsigned long violations(const Sim *sim) {
    unsigned long n = 0;
    for (int k = 0; k < EV_KIND_COUNT; k++) {
        n += event_info[k].severity == SEV_VIOLATION ? sim->log.per_kind[k] : 0;
    }
    return n;
}

static double share(const Sim *sim) {
    return sim->shield.t_primary / (sim->shield.t_primary + sim->shield.t_fallback);
}

// the light model stepped at shield.dt = sim.dt from the run's state, with a copy of its
// controller taken just before an update, is the run itself over a second of flight without
// disturbances (the same stages, the same RK4, the controller at its own period)
static void model_matches(const char *const *files, const char *const *sets, double t0) {
    Run *r = load(files, sets);
    Sim *sim = &r->sim;
    sim->pause_control = true; // stop at each update, before the controller runs
    sim_reset(sim);
    while (sim_time(sim) < t0 - 1e-9 || !sim->paused) {
        if (sim->paused) {
            sim_resume(sim);
        }
        ENSURE(sim_step(sim) == SIM_OK);
    }
    static ShieldModel m;
    m.h = sim->def.shield.dt;
    m.control_dt = sim->def.control_dt;
    m.steps_per_ctrl = lround(sim->def.control_dt / sim->def.dt);
    m.ctrl_per_step = 1;
    ENSURE(ctrl_make(sim->kind, &m.store, &sim->def, &m.ctrl) == 0);
    ENSURE(ctrl_copy(&m.ctrl, &sim->ctrl) == 0);
    shield_model_start(&m, &sim->p, &sim->meas, sim->meas_q, &sim->ref, &sim->cmd, sim_time(sim));
    sim_resume(sim);
    double worst = 0.0, moved = 0.0;
    State s0 = sim->s;
    for (int i = 0; i < 1000; i++) {
        ENSURE(sim_step(sim) == SIM_OK);
        if (sim->paused) {
            sim_resume(sim);
        }
        shield_model_step(&m);
        for (int k = 0; k < ST_COUNT; k++) {
            worst = fmax(worst, fabs(shield_model_state(&m)->s[k] - sim->s.s[k]));
            moved = fmax(moved, fabs(sim->s.s[k] - s0.s[k]));
        }
        ENSURE_NEAR(m.q, sim->q, 1e-9);
    }
    ENSURE(worst <= 1e-9);
    ENSURE(moved > 0.05); // it was a flight, not a hover
    done(r);
}

static void test_model_is_the_run_cascade(void) {
    static const char *const sets[] = {"controller.shield.dt=0.001", NULL};
    model_matches(NULL, sets, 0.5);
}

static void test_model_is_the_run_network(void) {
    // the network evaluated every 20 ms, the cascade around it every 2 ms, a step of 1 ms
    static const char *const files[] = {"controllers/pd_outer_unsafe.yaml", NULL};
    static const char *const sets[] = {"controller.shield.dt=0.001", "sim.control_dt=0.002",
                                       "controller.nn.period=0.02", NULL};
    model_matches(files, sets, 1.013);
}

static void test_unsafe_network_kept_safe(void) {
    static const char *const files[] = {"controllers/pd_outer_unsafe.yaml", NULL};
    Run *r = load(files, NULL);
    fly(&r->sim);
    ENSURE(r->sim.log.per_kind[EV_SAFE_SWING] >= 1); // it breaks the swing limit alone
    ENSURE(r->sim.shield.checks == 0 && r->sim.log.per_kind[EV_SHIELD] == 0);
    done(r);

    static const char *const on[] = {"controller.shield.enabled=true", NULL};
    r = load(files, on);
    Sim *sim = &r->sim;
    fly(sim);
    ENSURE(sim->status == SIM_OK);
    ENSURE(violations(sim) == 0);
    ENSURE(sim->shield.interventions >= 1);
    ENSURE(sim->log.per_kind[EV_SHIELD] == sim->shield.interventions);
    ENSURE_LT(0.5, share(sim)); // the network still flies most of the time
    ENSURE_NEAR(sim->shield.t_primary + sim->shield.t_fallback, sim_time(sim), 2e-3);
    for (unsigned long seq = 0; seq < sim->log.count; seq++) {
        const Event *e = sim_event(sim, seq);
        if (e->kind == EV_SHIELD) {
            ENSURE(e->cause == EV_SAFE_SWING); // the swing is what the network pumps up
            ENSURE(e->peak < 1.0 - sim->def.shield.margin);
        }
    }
    done(r);
}

static void test_hold_fallback(void) {
    static const char *const files[] = {"controllers/pd_outer_unsafe.yaml", NULL};
    static const char *const on[] = {"controller.shield.enabled=true",
                                     "controller.shield.fallback=hold", NULL};
    Run *r = load(files, on);
    Sim *sim = &r->sim;
    // to the first take-over: the hold is the position of that moment
    while (sim->shield.interventions == 0 && sim_step(sim) == SIM_OK) {
    }
    ENSURE(sim->shield.shielded);
    ENSURE_NEAR(sim->shield.hold_ref.x, sim->meas.s[ST_XQ], 0.05);
    ENSURE(fabs(sim->shield.hold_ref.x - sim->ref.x) > 0.1);
    fly(sim);
    ENSURE(violations(sim) == 0);
    done(r);
}

// the cascade as primary is never overridden where it keeps well within the limits, and is on
// gust, where its swing reaches 12.8 degrees, past 0.8 of the 15-degree limit
static void test_cascade_primary(void) {
    static const char *const on[] = {"controller.shield.enabled=true", NULL};
    const char *const flights[][2] = {{NULL, NULL}, {"scenarios/delivery.yaml", NULL}};
    for (int k = 0; k < 2; k++) {
        Run *r = load(flights[k][0] ? flights[k] : NULL, on);
        fly(&r->sim);
        ENSURE(r->sim.shield.checks > 100);
        ENSURE(r->sim.shield.interventions == 0);
        ENSURE(r->sim.shield.t_fallback == 0.0);
        done(r);
    }
    static const char *const gust[] = {"scenarios/gust.yaml", NULL};
    Run *r = load(gust, on);
    fly(&r->sim);
    ENSURE(r->sim.shield.interventions >= 1);
    ENSURE(violations(&r->sim) == 0);
    done(r);
}

// turned off while the fallback flies, the primary has the controls back at once and the
// event ends; turned on again, it watches from the next update
static void test_toggle(void) {
    static const char *const files[] = {"controllers/pd_outer_unsafe.yaml", NULL};
    static const char *const on[] = {"controller.shield.enabled=true", NULL};
    Run *r = load(files, on);
    Sim *sim = &r->sim;
    while (!sim->shield.shielded && sim_step(sim) == SIM_OK) {
    }
    ENSURE(sim->log.open_seq[EV_SHIELD] != 0);
    ENSURE(sim_set_shield(sim, false) == 0);
    ENSURE(!sim->shield.shielded && !sim->shield.on);
    ENSURE(sim->log.open_seq[EV_SHIELD] == 0);
    unsigned long checks = sim->shield.checks;
    for (int i = 0; i < 100; i++) {
        sim_step(sim);
    }
    ENSURE(sim->shield.checks == checks);
    ENSURE(sim_set_shield(sim, true) == 0);
    sim_step(sim);
    ENSURE(sim->shield.checks == checks + 1);
    done(r);
}

// fly r to its end, the gains of x (kp tripled) and phi (kd halved) tuned at t = 1 s as the
// dashboard tunes them; the final state into out
static void fly_tuned(Run *r, bool tune_x, State *out) {
    Sim *sim = &r->sim;
    while (sim_time(sim) < 1.0 - 1e-9 && sim_step(sim) == SIM_OK) {
    }
    PidGains gx = sim->def.gains[LOOP_X], gphi = sim->def.gains[LOOP_PHI];
    gx.kp *= 3.0;
    gphi.kd *= 0.5;
    if (tune_x) {
        sim_set_gains(sim, LOOP_X, &gx);
    }
    sim_set_gains(sim, LOOP_PHI, &gphi);
    fly(sim);
    *out = sim->s;
}

static bool same_state(const State *a, const State *b) {
    return memcmp(a->s, b->s, sizeof a->s) == 0;
}

// with no fallback_gains the fallback flies the gains in force as they are tuned: a run whose
// fallback flies throughout (a margin no prediction keeps) is the unshielded run tuned alike;
// a fallback gain given keeps its value, the others still follow
static void test_fallback_follows_gains(void) {
    static const char *const plain[] = {"sim.duration=3", NULL};
    static const char *const always[] = {"sim.duration=3", "controller.shield.enabled=true",
                                         "controller.shield.margin=1e-9", NULL};
    State shielded, unshielded, own, phi_only;
    Run *r = load(NULL, always);
    fly_tuned(r, true, &shielded);
    ENSURE(r->sim.shield.interventions == 1 && r->sim.shield.t_primary == 0.0);
    ENSURE(r->sim.def.shield.gains[LOOP_X].kp == r->sim.def.gains[LOOP_X].kp);
    static char own_kp[96];
    snprintf(own_kp, sizeof own_kp, "controller.shield.fallback_gains.x.kp=%.17g",
             r->cfg.sim.gains[LOOP_X].kp);
    done(r);
    r = load(NULL, plain);
    fly_tuned(r, true, &unshielded);
    done(r);
    ENSURE(same_state(&shielded, &unshielded));

    // x.kp given (the config's own value): the x tuning does not reach the fallback
    const char *const with_own[] = {"sim.duration=3", "controller.shield.enabled=true",
                                    "controller.shield.margin=1e-9", own_kp, NULL};
    r = load(NULL, with_own);
    fly_tuned(r, true, &own);
    ENSURE(r->sim.shield.t_primary == 0.0);
    ENSURE(r->sim.def.shield.gains[LOOP_X].kp != r->sim.def.gains[LOOP_X].kp);
    done(r);
    r = load(NULL, plain);
    fly_tuned(r, false, &phi_only);
    done(r);
    ENSURE(same_state(&own, &phi_only));
    ENSURE(fabs(own.s[ST_XQ] - unshielded.s[ST_XQ]) > 1e-6);
}

// the effective config holds the fallback gains given and no others, so the run it replays
// follows the tuning as the original did
static void test_effective_keeps_following(void) {
    static const char *const sets[] = {"controller.shield.fallback_gains.phi.kd=0.5", NULL};
    Run *r = load(NULL, sets);
    char *text = NULL, err[512];
    size_t len = 0;
    ENSURE(cfg_effective_text(&r->cfg, &text, &len, err, sizeof err) == 0);
    Config back;
    cfg_defaults(&back);
    int rc = cfg_load_text(&back, "/tmp/effective.yaml", false, text, len, err, sizeof err);
    rc = rc ? rc : cfg_finish(&back, err, sizeof err);
    bool has_phi = strstr(text, "      phi:\n        kd: 0.5\n") != NULL;
    bool has_x = strstr(text, "fallback_gains:\n      x:") != NULL;
    free(text);
    unsigned own[LOOP_COUNT], own_back[LOOP_COUNT];
    memcpy(own, r->sim.def.shield.own, sizeof own);
    memcpy(own_back, back.sim.shield.own, sizeof own_back);
    cfg_fini(&back);
    done(r);
    ENSURE(rc == 0);
    ENSURE(has_phi && !has_x);
    ENSURE(own[LOOP_PHI] == 1u << 2 && own[LOOP_X] == 0);
    ENSURE(memcmp(own, own_back, sizeof own) == 0);
}

// the fallback's gains are the cascade's unless given; the step must fit the period
static void test_config(void) {
    static const char *const sets[] = {"controller.pid.x.kp=0.3",
                                       "controller.shield.fallback_gains.z.kd=9", NULL};
    Run *r = load(NULL, sets);
    const ShieldDef *d = &r->sim.def.shield;
    ENSURE(!d->enabled && d->fallback == SHIELD_FALLBACK_PID);
    ENSURE(d->gains[LOOP_X].kp == 0.3);
    ENSURE(d->gains[LOOP_Z].kd == 9.0 && r->sim.def.gains[LOOP_Z].kd == 12.0);
    ENSURE(d->gains[LOOP_THETA].kp == r->sim.def.gains[LOOP_THETA].kp);
    ENSURE(!r->sim.shield.on);
    done(r);

    Config cfg;
    char err[512];
    cfg_defaults(&cfg);
    ENSURE(cfg_load(&cfg, QT_SOURCE_DIR "/config.yaml", err, sizeof err) == 0);
    ENSURE(cfg_set(&cfg, "controller.shield.enabled=true", err, sizeof err) == 0);
    ENSURE(cfg_set(&cfg, "controller.shield.dt=0.0007", err, sizeof err) == 0);
    ENSURE(cfg_finish(&cfg, err, sizeof err) != 0);
    ENSURE_CONTAINS(err, "controller.shield.dt");
    cfg_fini(&cfg);
}

static const TestCase cases[] = {
    {"model_is_the_run_cascade", test_model_is_the_run_cascade},
    {"model_is_the_run_network", test_model_is_the_run_network},
    {"unsafe_network_kept_safe", test_unsafe_network_kept_safe},
    {"hold_fallback", test_hold_fallback},
    {"cascade_primary", test_cascade_primary},
    {"toggle", test_toggle},
    {"config", test_config},
    {"fallback_follows_gains", test_fallback_follows_gains},
    {"effective_keeps_following", test_effective_keeps_following},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
