// Every shipped scenario, flown headless from its file over the shipped config.yaml, meets its
// own acceptance.
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "config/config.h"
#include "harness.h"

#define DEG (QT_PI / 180.0)

// per-step observations a scenario's checks need
typedef struct {
    double t_first_slack; // first slack event start [s] (INFINITY: none)
    double phi_max[2];    // largest |phi| in two halves split at t_split
    double phi_tail[2];   // largest |phi| in the last 4 s of each half
    double x_dev_max;     // largest |x_q - x_ref| after t_dev
    double x_dev_late;    // the same after t_late
} Obs;

static Sim *fly(const char *name, const char *const *sets, double t_split, double t_dev,
                double t_late, Obs *o) {
    Config cfg;
    char err[1024], path[512];
    cfg_defaults(&cfg);
    snprintf(path, sizeof path, "%s/scenarios/%s.yaml", QT_SOURCE_DIR, name);
    if (cfg_load(&cfg, QT_SOURCE_DIR "/config.yaml", err, sizeof err) != 0 ||
        cfg_load_scenario(&cfg, path, err, sizeof err) != 0) {
        fprintf(stderr, "  %s\n", err);
        abort();
    }
    for (int k = 0; sets && sets[k]; k++) {
        if (cfg_set(&cfg, sets[k], err, sizeof err) != 0) {
            fprintf(stderr, "  %s\n", err);
            abort();
        }
    }
    if (cfg_finish(&cfg, err, sizeof err) != 0) {
        fprintf(stderr, "  %s\n", err);
        abort();
    }
    Sim *sim = malloc(sizeof *sim);
    if (sim == NULL || sim_init(sim, &cfg.sim) != 0) {
        abort();
    }
    cfg_fini(&cfg);
    *o = (Obs){.t_first_slack = INFINITY};
    long n = sim_steps_total(sim);
    double end = (double)n * sim->def.dt;
    for (long k = 0; k <= n; k++) {
        double t = sim_time(sim), phi = fabs(sim->s.s[ST_PHI]);
        int half = t < t_split ? 0 : 1;
        double half_end = half == 0 ? t_split : end;
        o->phi_max[half] = fmax(o->phi_max[half], phi);
        if (t > half_end - 4.0) {
            o->phi_tail[half] = fmax(o->phi_tail[half], phi);
        }
        double dev = fabs(sim->s.s[ST_XQ] - sim->ref.x);
        if (t >= t_dev) {
            o->x_dev_max = fmax(o->x_dev_max, dev);
        }
        if (t >= t_late) {
            o->x_dev_late = fmax(o->x_dev_late, dev);
        }
        if (sim->log.per_kind[EV_SLACK] > 0 && !isfinite(o->t_first_slack)) {
            o->t_first_slack = t;
        }
        if (k < n && sim_step(sim) != SIM_OK) {
            break;
        }
    }
    return sim;
}

static unsigned long violations(const Sim *sim) {
    unsigned long v = 0;
    for (int k = 0; k < EV_KIND_COUNT; k++) {
        if (event_info[k].severity == SEV_VIOLATION) {
            v += sim->log.per_kind[k];
        }
    }
    return v;
}

static const Event *first_event(const Sim *sim, EventKind kind) {
    for (unsigned long s = 0; s < sim->log.count; s++) {
        const Event *e = sim_event(sim, s);
        if (e != NULL && e->kind == kind) {
            return e;
        }
    }
    return NULL;
}

// fly out, set the package down near the target gently, no slack before, back on the pad
static void test_delivery(void) {
    Obs o;
    Sim *sim = fly("delivery", NULL, 1e9, 0, 1e9, &o);
    ENSURE(sim->status == SIM_OK);
    ENSURE(sim->player.step == sim->def.scenario.nsteps); // the whole schedule ran
    const Event *td = first_event(sim, EV_TOUCHDOWN);
    ENSURE(td != NULL);
    ENSURE_NEAR(sim->stats.touchdown_x, sim->def.target_x, 0.3);
    ENSURE_LT(sim->stats.touchdown_speed, 0.5);
    const Event *seen = first_event(sim, EV_TOUCHDOWN_SEEN); // the tension drop said so
    ENSURE(seen != NULL && seen->t0 > td->t0);
    ENSURE(!(o.t_first_slack < td->t0)); // no slack before touchdown
    ENSURE(sim->released);
    ENSURE_LT(sim->stats.q_max, sim->def.safety.tension_max);
    ENSURE(violations(sim) == 0);
    // back on the pad
    ENSURE(sim->landed);
    ENSURE_NEAR(sim->s.s[ST_XQ], sim->def.pad_x, 0.3);
    ENSURE_NEAR(sim->s.s[ST_ZQ], sim->p.ground_z + sim->p.gear, 1e-9);
    const Event *landed = first_event(sim, EV_LANDED);
    ENSURE(landed != NULL && landed->peak < sim->p.crash_speed);
    free(sim);
}

// the same step, undamped then damped: the swing loop cuts the peak and kills the tail
static void test_swing(void) {
    Obs o;
    Sim *sim = fly("swing", NULL, 11.0, 0, 1e9, &o);
    ENSURE(sim->status == SIM_OK);
    ENSURE_LT(2.0 * o.phi_max[1], o.phi_max[0]);
    ENSURE(o.phi_tail[0] > 3.0 * DEG);             // still swinging 6 s after the undamped step
    ENSURE_LT(o.phi_tail[1], 1.0 * DEG);           // settled after the damped one
    ENSURE(sim->log.per_kind[EV_SAFE_SWING] >= 1); // the undamped swing breaks the limit
    const Event *e = first_event(sim, EV_SAFE_SWING);
    ENSURE(e != NULL && e->t0 < 11.0);
    free(sim);
}

// a payload heavier than the drone: the exact solve flies it, the seed's iteration cannot
static void test_heavy(void) {
    Obs o;
    Sim *sim = fly("heavy", NULL, 1e9, 0, 1e9, &o);
    ENSURE(sim->p.m_p > sim->p.m_q);
    ENSURE(sim->status == SIM_OK);
    ENSURE(sim->player.step == sim->def.scenario.nsteps);
    ENSURE(first_event(sim, EV_ITER_CHECK) != NULL);
    ENSURE(violations(sim) == 0);
    ENSURE_NEAR(sim->s.s[ST_XQ], sim->ref.x, 0.1);
    free(sim);
    static const char *const iterate[] = {"model.tension=iterate", NULL};
    sim = fly("heavy", iterate, 1e9, 0, 1e9, &o);
    ENSURE(sim->status == SIM_ITER_FAILED);
    ENSURE_CONTAINS(sim->reason, "does not converge");
    free(sim);
}

// the gust pushes the drone away and the cascade brings it back, with the swing in limits
static void test_gust(void) {
    Obs o;
    Sim *sim = fly("gust", NULL, 1e9, 9.0, 19.0, &o);
    ENSURE(sim->status == SIM_OK);
    ENSURE(o.x_dev_max > 0.3);   // the gust is felt
    ENSURE_LT(o.x_dev_max, 1.5); // and held
    ENSURE_LT(o.x_dev_late, 0.25);
    ENSURE_LT(o.phi_max[0], 15.0 * DEG);
    ENSURE(sim->log.per_kind[EV_SLACK] == 0);
    ENSURE(violations(sim) == 0);
    free(sim);
}

// fast pay-outs: the rope goes slack, the package flies free, the rope snaps taut; twice
static void test_slack(void) {
    Obs o;
    Sim *sim = fly("slack", NULL, 1e9, 0, 1e9, &o);
    ENSURE(sim->status == SIM_OK);
    ENSURE(sim->log.per_kind[EV_SLACK] >= 2);
    ENSURE(sim->log.per_kind[EV_SNAP] >= 2);
    for (unsigned long s = 0; s < sim->log.count; s++) {
        const Event *e = sim_event(sim, s);
        if (e->kind == EV_SLACK) {
            ENSURE(!e->open && e->t1 - e->t0 > 0.1); // it ended, after a real free flight
            ENSURE(e->peak < 0.0);                   // the taut rope would have pushed
        }
    }
    ENSURE(sim->tether == TETHER_TAUT);
    ENSURE_NEAR(sim->s.s[ST_ZQ], sim->ref.z, 0.05);
    free(sim);
}

static const TestCase cases[] = {
    {"delivery", test_delivery}, {"swing", test_swing}, {"heavy", test_heavy},
    {"gust", test_gust},         {"slack", test_slack}, {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
