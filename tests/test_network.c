// The network controller end to end through the config: its wiring, the rule that the PID
// cascade flies what the network does not output, its period, the hand-over both ways, and
// every config error with its exact message. The equivalence case flies the shipped
// controllers/pd_outer.onnx (the cascade's x and phi loops as one Gemm and a Clip) against the
// cascade itself.
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "config/config.h"
#include "harness.h"

#define SRC QT_SOURCE_DIR

// the shipped config with sets applied (NULL-terminated); -1 with err on a config error
static int load(Config *cfg, const char *const *sets, char *err, size_t errsz) {
    cfg_defaults(cfg);
    if (cfg_load(cfg, SRC "/config.yaml", err, errsz) != 0) {
        return -1;
    }
    for (int i = 0; sets != NULL && sets[i] != NULL; i++) {
        if (cfg_set(cfg, sets[i], err, errsz) != 0) {
            return -1;
        }
    }
    return cfg_finish(cfg, err, errsz);
}

// this build reads no network files: every case here skips
static bool no_loader(const char *err) {
    return strstr(err, "this build reads no network files") != NULL;
}

// load with call (it fills err); skip the case in a build that reads no network files
#define LOAD_OR_SKIP(call)                                                                         \
    do {                                                                                           \
        if ((call) != 0) {                                                                         \
            if (no_loader(err)) {                                                                  \
                SKIP("%s", err);                                                                   \
            }                                                                                      \
            fprintf(stderr, "  %s\n", err);                                                        \
            ENSURE(false);                                                                         \
        }                                                                                          \
    } while (0)

#define PD_OUTER                                                                                   \
    "controller.nn.model=" SRC "/controllers/pd_outer.onnx",                                       \
        "controller.nn.inputs=[e_x, xdot_q, phi, phidot]", "controller.nn.outputs=[theta_ref]"

// the network that is the x and phi loops flies within 1e-6 of the cascade with those gains:
// a 0.8 m step, 10 s, the phi loop's limits opened so only the final tilt clamp remains (the
// cascade clamps x and phi outputs before subtracting them, one Clip cannot; on this flight
// the x loop's own clamp stays idle too, checked below)
static void test_equivalence_pd_outer(void) {
    const char *common[] = {"reference.x=0.8", "sim.duration=10", "controller.pid.phi.out_min=-10",
                            "controller.pid.phi.out_max=10", NULL};
    const char *with_net[] = {"reference.x=0.8",
                              "sim.duration=10",
                              "controller.pid.phi.out_min=-10",
                              "controller.pid.phi.out_max=10",
                              "controller.type=nn",
                              PD_OUTER,
                              NULL};
    static Config a, b;
    char err[512];
    ENSURE(load(&a, common, err, sizeof err) == 0);
    if (load(&b, with_net, err, sizeof err) != 0) {
        cfg_fini(&a);
        if (no_loader(err)) {
            SKIP("%s", err);
        }
        fprintf(stderr, "%s\n", err);
        ENSURE(false);
    }
    ENSURE(a.sim.gains[LOOP_X].ki == 0.0 && a.sim.gains[LOOP_PHI].ki == 0.0);
    ENSURE(a.sim.gains[LOOP_X].tf == 0.0 && a.sim.gains[LOOP_PHI].tf == 0.0);
    Sim *pid = malloc(sizeof *pid), *nn = malloc(sizeof *nn);
    ENSURE(pid && nn && sim_init(pid, &a.sim) == 0 && sim_init(nn, &b.sim) == 0);
    ENSURE(nn->kind == CTRL_NN && sim_network_outputs(nn) != NULL);
    double worst = 0.0, tilt_max = 0.0;
    long total = sim_steps_total(pid);
    bool x_clamped = false;
    for (long k = 0; k < total; k++) {
        ENSURE(sim_step(pid) == SIM_OK && sim_step(nn) == SIM_OK);
        for (int i = 0; i < ST_COUNT; i++) {
            worst = fmax(worst, fabs(pid->s.s[i] - nn->s.s[i]));
        }
        x_clamped |= pid->store.cascade.loop[LOOP_X].last.saturated;
        tilt_max = fmax(tilt_max, fabs(pid->store.cascade.theta_ref));
    }
    fprintf(stderr, "  max state difference %.3g over %ld steps, largest tilt %.3f rad\n", worst,
            total, tilt_max);
    ENSURE(!x_clamped);
    ENSURE_LT(worst, 1e-6);
    // the flight did something: the quad moved to the reference
    ENSURE_NEAR(nn->s.s[ST_XQ], 0.8, 0.05);
    free(pid);
    free(nn);
    cfg_fini(&a);
    cfg_fini(&b);
}

// which loops stay with the cascade for each set of outputs, and every inconsistent set
static void test_output_sets(void) {
    struct {
        unsigned char out[8];
        int n;
        unsigned flown;
        const char *err;
    } cases[] = {
        {{NN_OUT_THETA_REF}, 1, 1u << LOOP_Z | 1u << LOOP_THETA | 1u << LOOP_L, NULL},
        {{NN_OUT_TTOT, NN_OUT_TAU}, 2, 1u << LOOP_L, NULL},
        {{NN_OUT_T1, NN_OUT_T2, NN_OUT_T3, NN_OUT_T4, NN_OUT_UL}, 5, 0, NULL},
        {{NN_OUT_UL}, 1, 1u << LOOP_X | 1u << LOOP_Z | 1u << LOOP_THETA | 1u << LOOP_PHI, NULL},
        {{NN_OUT_TAU}, 1, 1u << LOOP_Z | 1u << LOOP_L, NULL},
        {{NN_OUT_TTOT}, 1, 1u << LOOP_X | 1u << LOOP_THETA | 1u << LOOP_PHI | 1u << LOOP_L, NULL},
        {{NN_OUT_T1, NN_OUT_TTOT}, 2, 0, "give all four rotors T1, T2, T3, T4 or none of them"},
        {{NN_OUT_T1, NN_OUT_T2, NN_OUT_T3},
         3,
         0,
         "give all four rotors T1, T2, T3, T4 or none of them"},
        {{NN_OUT_T1, NN_OUT_T2, NN_OUT_T3, NN_OUT_T4, NN_OUT_TTOT},
         5,
         0,
         "rotor thrusts T1..T4 replace the mixer: they cannot come with T_tot, tau or "
         "theta_ref"},
        {{NN_OUT_TAU, NN_OUT_THETA_REF},
         2,
         0,
         "tau replaces the theta loop that theta_ref feeds: give one of them"},
        {{NN_OUT_UL, NN_OUT_UL}, 2, 0, "u_l is listed twice"},
        {{0}, 0, 0, "a network needs at least one output"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        unsigned flown = 0xFFu;
        char err[200] = "";
        int rc = nn_outputs_check(cases[i].out, cases[i].n, &flown, err, sizeof err);
        if (cases[i].err == NULL) {
            ENSURE(rc == 0);
            ENSURE(flown == cases[i].flown);
        } else {
            ENSURE(rc == -1);
            ENSURE_STR(err, cases[i].err);
        }
    }
}

// a 10 ms network over a 1 ms cascade: the network's outputs hold between its evaluations
// while the theta loop under it updates every millisecond
static void test_period_holds(void) {
    const char *sets[] = {"controller.type=nn",        PD_OUTER,
                          "controller.nn.period=0.01", "reference.x=1",
                          "sim.control_dt=0.001",      NULL};
    static Config c;
    char err[512];
    LOAD_OR_SKIP(load(&c, sets, err, sizeof err));
    Sim *sim = malloc(sizeof *sim);
    ENSURE(sim && sim_init(sim, &c.sim) == 0);
    double prev = sim_network_outputs(sim)[0], tau_prev = sim->store.nn.cascade.tau;
    int changes = 0, tau_changes = 0;
    for (long k = 1; k <= 500; k++) {
        ENSURE(sim_step(sim) == SIM_OK);
        double y = sim_network_outputs(sim)[0];
        if (y != prev) {
            ENSURE(k % 10 == 0); // only at an evaluation
            changes++;
        }
        tau_changes += sim->store.nn.cascade.tau != tau_prev;
        prev = y;
        tau_prev = sim->store.nn.cascade.tau;
    }
    ENSURE(changes >= 40);
    ENSURE(tau_changes >= 450);
    free(sim);
    cfg_fini(&c);
}

// handing over: the cascade takes every loop (raw outputs gone, the x and phi loops start from
// zero), an event each way; a Sim without a network refuses
static void test_hand_over(void) {
    const char *sets[] = {"controller.type=nn", PD_OUTER, "reference.x=1", NULL};
    static Config c;
    char err[512];
    LOAD_OR_SKIP(load(&c, sets, err, sizeof err));
    Sim *sim = malloc(sizeof *sim);
    ENSURE(sim && sim_init(sim, &c.sim) == 0);
    for (int k = 0; k < 1000; k++) {
        ENSURE(sim_step(sim) == SIM_OK);
    }
    CtrlView v;
    ctrl_observe(&sim->ctrl, &v);
    ENSURE(v.net.present && v.net.active && v.row[LOOP_X].idle && !v.row[LOOP_Z].idle);
    ENSURE_STR(v.name, "nn");
    ENSURE(sim_set_network(sim, false) == 0);
    ENSURE(sim_network_outputs(sim) == NULL);
    ENSURE(sim->log.per_kind[EV_CTRL_PID] == 1);
    ENSURE(!sim->store.nn.cascade.loop[LOOP_X].primed);
    ENSURE(sim_step(sim) == SIM_OK);
    ctrl_observe(&sim->ctrl, &v);
    ENSURE(!v.net.active && !v.row[LOOP_X].idle && isnan(v.net.out_raw[0]));
    ENSURE_STR(v.name, "pid");
    // the x loop now flies: its output is the cascade's tilt toward the reference
    ENSURE(sim->store.nn.cascade.loop[LOOP_X].last.out != 0.0);
    ENSURE(sim_set_network(sim, true) == 0 && sim->log.per_kind[EV_CTRL_NN] == 1);
    ENSURE(sim_step(sim) == SIM_OK && sim_network_outputs(sim) != NULL);
    // the same twice is no change and no event
    ENSURE(sim_set_network(sim, true) == 0 && sim->log.per_kind[EV_CTRL_NN] == 1);
    // a reset goes back to the configured controller
    ENSURE(sim_set_network(sim, false) == 0);
    sim_reset(sim);
    ENSURE(sim_network_outputs(sim) != NULL);
    free(sim);
    cfg_fini(&c);

    static Config p;
    ENSURE(load(&p, NULL, err, sizeof err) == 0);
    Sim *plain = malloc(sizeof *plain);
    ENSURE(plain && sim_init(plain, &p.sim) == 0);
    ENSURE(sim_set_network(plain, true) == -1);
    free(plain);
    cfg_fini(&p);
}

// a scenario step hands the controls over at its start; type pid with a network configured
// starts with the cascade flying and the raw outputs absent
static void test_scenario_switch(void) {
    static Config c;
    char err[512];
    cfg_defaults(&c);
    ENSURE(cfg_load(&c, SRC "/config.yaml", err, sizeof err) == 0);
    ENSURE(cfg_load_scenario(&c, SRC "/scenarios/network.yaml", err, sizeof err) == 0);
    LOAD_OR_SKIP(cfg_finish(&c, err, sizeof err));
    Sim *sim = malloc(sizeof *sim);
    ENSURE(sim && sim_init(sim, &c.sim) == 0);
    while (sim_time(sim) < 7.999) {
        ENSURE(sim_step(sim) == SIM_OK);
        ENSURE(sim_network_outputs(sim) != NULL);
    }
    while (sim_time(sim) < 8.01) {
        ENSURE(sim_step(sim) == SIM_OK);
    }
    ENSURE(sim_network_outputs(sim) == NULL && sim->log.per_kind[EV_CTRL_PID] == 1);
    free(sim);
    cfg_fini(&c);

    const char *sets[] = {"controller.type=pid", PD_OUTER, NULL};
    ENSURE(load(&c, sets, err, sizeof err) == 0);
    sim = malloc(sizeof *sim);
    ENSURE(sim && sim_init(sim, &c.sim) == 0);
    ENSURE(sim->kind == CTRL_NN && sim_network_outputs(sim) == NULL);
    ENSURE(sim_set_network(sim, true) == 0);
    ENSURE(sim_step(sim) == SIM_OK && sim_network_outputs(sim) != NULL);
    free(sim);
    cfg_fini(&c);
}

// every config error of the network, as one line with the key, or the file
static void test_config_errors(void) {
    static const struct {
        const char *sets[6];
        const char *want; // the message must contain this
    } cases[] = {
        {{"controller.type=nn"},
         "config.yaml:70:12: controller.nn.model: controller.type is nn but no network file is "
         "given"},
        {{"controller.type=nn", PD_OUTER, "controller.nn.inputs=[e_x, xdot_q, phi, e_q]"},
         "controller.nn.inputs[3]: unknown name 'e_q' (known: x_q z_q theta xdot_q zdot_q "
         "thetadot l phi ldot phidot x_ref z_ref l_ref e_x e_z e_l Q sin_theta cos_theta "
         "sin_phi cos_phi)"},
        {{"controller.type=nn", PD_OUTER, "controller.nn.outputs=[theta]"},
         "controller.nn.outputs[0]: unknown name 'theta' (known: T1 T2 T3 T4 T_tot tau "
         "theta_ref u_l)"},
        {{"controller.type=nn", PD_OUTER, "controller.nn.input_scale=[1, 1]"},
         "controller.nn.input_scale: lists 2 values, controller.nn.inputs lists 4"},
        {{"controller.type=nn", PD_OUTER, "controller.nn.input_scale=[1, 0, 1, 1]"},
         "controller.nn.input_scale: item 1 is 0: a scale must not be 0"},
        {{"controller.type=nn", PD_OUTER, "controller.nn.period=0.0015"},
         "controller.nn.period: must be a whole multiple of sim.control_dt (0.001 s), got "
         "0.0015 s"},
        {{"controller.type=nn", PD_OUTER, "controller.nn.outputs=[theta_ref, tau]"},
         "controller.nn.outputs: tau replaces the theta loop that theta_ref feeds: give one of "
         "them"},
        {{"controller.type=nn", PD_OUTER, "controller.nn.inputs=[e_x, xdot_q, phi]"},
         "pd_outer.onnx: network has 4 inputs, controller.nn.inputs lists 3"},
        {{"controller.type=nn", PD_OUTER, "controller.nn.outputs=[theta_ref, u_l]"},
         "pd_outer.onnx: network has 1 outputs, controller.nn.outputs lists 2"},
        {{"controller.type=open_loop", "controller.inputs=x.csv", PD_OUTER},
         "controller.type: open_loop cannot fly with a network (controller.nn.model is set): "
         "use pid or nn"},
        {{"controller.type=nn", "controller.nn.model=/nonexistent/policy.onnx",
          "controller.nn.inputs=[e_x]", "controller.nn.outputs=[theta_ref]"},
         "/nonexistent/policy.onnx: "},
        {{"controller.type=nn", "controller.nn.model=" SRC "/controllers/pd_outer.onnx",
          "controller.nn.outputs=[theta_ref]"},
         "config.yaml:71:13: controller.nn.inputs: missing: list the signals the network reads"},
        {{"controller.nn.inputs[0]=e_x"},
         "--set controller.nn.inputs[0]=e_x: controller.nn.inputs: give the whole list, e.g. "
         "controller.nn.inputs=[a, b]"},
        {{"controller.nn.inputs=e_x"},
         "--set controller.nn.inputs=e_x: controller.nn.inputs: expected a list [a, b, ...], got "
         "a value"},
        {{"scenario.steps=[{controller: nn, wait: 1}]"},
         "scenario.steps[0].controller: hands over to a network, but controller.nn.model names "
         "none"},
        {{"scenario.steps=[{controller: mpc}]"},
         "scenario.steps[0].controller: expected pid or nn"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        static Config c;
        char err[1024] = "";
        int rc = load(&c, cases[i].sets, err, sizeof err);
        cfg_fini(&c);
        if (rc == 0) {
            fprintf(stderr, "  case %zu loaded without an error\n", i);
        }
        ENSURE(rc != 0);
        if (no_loader(err)) {
            continue; // the cases that reach the loader cannot run here
        }
        if (strstr(err, cases[i].want) == NULL) {
            fprintf(stderr, "  case %zu: got  %s\n  want %s\n", i, err,
                    cases[i].want ? cases[i].want : "");
        }
        ENSURE_CONTAINS(err, cases[i].want);
        ENSURE(strchr(err, '\n') == NULL);
    }
}

// the effective config writes the network's keys and replays the same wiring
static void test_effective_roundtrip(void) {
    const char *sets[] = {"controller.type=nn", PD_OUTER, "controller.nn.input_scale=[2, 1, 1, 1]",
                          "controller.nn.period=0.002", NULL};
    static Config a, b;
    char err[512];
    LOAD_OR_SKIP(load(&a, sets, err, sizeof err));
    char *text = NULL;
    size_t len = 0;
    ENSURE(cfg_effective_text(&a, &text, &len, err, sizeof err) == 0);
    ENSURE(strstr(text, "    inputs: [e_x, xdot_q, phi, phidot]\n") != NULL);
    ENSURE(strstr(text, "    input_scale: [2, 1, 1, 1]\n") != NULL);
    char path[] = "/tmp/qt_nn_effXXXXXX";
    int fd = mkstemp(path);
    ENSURE(fd >= 0);
    FILE *f = fdopen(fd, "w");
    ENSURE(f != NULL && fwrite(text, 1, len, f) == len && fclose(f) == 0);
    free(text);
    cfg_defaults(&b);
    int rc = cfg_load(&b, path, err, sizeof err) == 0 ? cfg_finish(&b, err, sizeof err) : -1;
    remove(path);
    if (rc != 0) {
        fprintf(stderr, "%s\n", err);
    }
    ENSURE(rc == 0);
    const NnSpec *x = &a.sim.nn, *y = &b.sim.nn;
    ENSURE(x->nin == y->nin && x->nout == y->nout && x->period == y->period);
    ENSURE(memcmp(x->in, y->in, sizeof x->in) == 0 && memcmp(x->out, y->out, sizeof x->out) == 0);
    ENSURE(memcmp(x->in_scale, y->in_scale, sizeof x->in_scale) == 0);
    ENSURE_STR(a.nn_info.sha256, b.nn_info.sha256);
    cfg_fini(&a);
    cfg_fini(&b);
}

// every signal of the table reads what its name says, from a state where each differs
static void test_signals(void) {
    State m;
    for (int i = 0; i < ST_COUNT; i++) {
        m.s[i] = 0.1 * (i + 1) + 0.01 * i * i;
    }
    Reference ref = {.x = 3.0, .z = 7.0, .l = 2.5};
    CtrlIn in = {.meas = &m, .ref = &ref, .q = 4.25};
    double want[NN_SIG_COUNT];
    for (int i = 0; i < ST_COUNT; i++) {
        want[i] = m.s[i]; // the ten states come first, in the state's order
        ENSURE_STR(nn_signal_names[i], state_names[i]);
    }
    want[NN_SIG_XREF] = 3.0;
    want[NN_SIG_ZREF] = 7.0;
    want[NN_SIG_LREF] = 2.5;
    want[NN_SIG_EX] = 3.0 - m.s[ST_XQ];
    want[NN_SIG_EZ] = 7.0 - m.s[ST_ZQ];
    want[NN_SIG_EL] = 2.5 - m.s[ST_L];
    want[NN_SIG_Q] = 4.25;
    want[NN_SIG_SIN_TH] = sin(m.s[ST_TH]);
    want[NN_SIG_COS_TH] = cos(m.s[ST_TH]);
    want[NN_SIG_SIN_PHI] = sin(m.s[ST_PHI]);
    want[NN_SIG_COS_PHI] = cos(m.s[ST_PHI]);
    for (int k = 0; k < NN_SIG_COUNT; k++) {
        ENSURE(nn_signal_names[k] != NULL && nn_signal_info[k].unit != NULL);
        ENSURE_NEAR(nn_signal_info[k].get(&in), want[k], 0);
    }
    ENSURE(nn_signal_names[NN_SIG_COUNT] == NULL && nn_output_names[NN_OUT_COUNT] == NULL);
}

static const TestCase cases[] = {
    {"signals", test_signals},
    {"equivalence_pd_outer", test_equivalence_pd_outer},
    {"output_sets", test_output_sets},
    {"period_holds", test_period_holds},
    {"hand_over", test_hand_over},
    {"scenario_switch", test_scenario_switch},
    {"config_errors", test_config_errors},
    {"effective_roundtrip", test_effective_roundtrip},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
