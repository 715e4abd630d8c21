// config.yaml loading, --set, the open-loop CSV and saving gains in place.
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "config/config.h"
#include "core/numfmt.h"
#include "config/inputs.h"
#include "config/util.h"
#include "harness.h"

static char tmpdir[256];

static const char *write_file(const char *name, const char *text) {
    static char path[512];
    snprintf(path, sizeof path, "%s/%s", tmpdir, name);
    FILE *f = fopen(path, "w");
    if (f == NULL) {
        abort();
    }
    fputs(text, f);
    fclose(f);
    return path;
}

static char *read_text(const char *path) {
    size_t len;
    return harness_slurp(path, &len);
}

// load text as a config; returns 0 or -1 with err
static int load_text(const char *text, Config *cfg, char *err, size_t n) {
    const char *path = write_file("c.yaml", text);
    cfg_defaults(cfg);
    if (cfg_load(cfg, path, err, n) != 0) {
        return -1;
    }
    return cfg_finish(cfg, err, n);
}

// the shipped file loads and says what the built-in defaults say
static void test_shipped_config(void) {
    Config cfg;
    char err[512] = "";
    cfg_defaults(&cfg);
    int rc = cfg_load(&cfg, QT_SOURCE_DIR "/config.yaml", err, sizeof err);
    if (rc != 0) {
        fprintf(stderr, "  %s\n", err);
    }
    ENSURE(rc == 0);
    ENSURE(cfg_finish(&cfg, err, sizeof err) == 0);
    SimDef d = simdef_defaults();
    ENSURE(memcmp(&cfg.sim.params, &d.params, sizeof d.params) == 0);
    for (int l = 0; l < LOOP_COUNT; l++) {
        ENSURE(memcmp(&cfg.sim.gains[l], &d.gains[l], sizeof d.gains[l]) == 0);
    }
    ENSURE_NEAR(cfg.sim.dt, 1e-3, 0);
    ENSURE(cfg.sim.controller == CTRL_PID);
    ENSURE_NEAR(cfg.sim.initial.s[ST_ZQ], 5.0, 0);
    cfg_fini(&cfg);
}

// each class of bad file: the one-line message names file, line, column and key
static void test_bad_files(void) {
    static const struct {
        const char *text;
        const char *expect; // after "FILE:"
    } cases[] = {
        {"model:\n  m_q: 1.5\n  mq: 2\n", "3:3: model.mq: unknown key (did you mean 'model.m_q'?)"},
        {"modle:\n  m_q: 1.5\n", "1:1: modle: unknown key (did you mean 'model'?)"},
        // campaign.vary: a list of KEY=DIST, each item checked where it is
        {"campaign:\n  vary: \"model.m_p=uniform(0,1); model.d=uniform(1,2)\"\n",
         "2:9: campaign.vary: expected a list, one item a line (- ITEM) or [\"ITEM\", ...], got "
         "one string"},
        {"campaign:\n  vary:\n    - model.m_p=uniform(0.3,0.7)\n    - model.m_p=uniform(1,0)\n",
         "4:7: campaign.vary[1]: model.m_p=uniform(1,0): a range with a > b"},
        {"campaign:\n  vary: [model.m_p=normal(1,0.1)]\n",
         "2:10: campaign.vary[0]: model.m_p=normal(1: no ')'"},
        {"campaign:\n  vary: [[1]]\n", "2:10: campaign.vary[0]: expected a string, got a list"},
        {"campaign:\n  vary: [\"sim.dt=loguniform(0,1)\"]\n",
         "2:10: campaign.vary[0]: sim.dt=loguniform(0,1): loguniform needs 0 < a"},
        {"model:\n  m_q: heavy\n", "2:8: model.m_q: expected a number, got 'heavy'"},
        {"model:\n  m_q: \"1.5\"\n", "2:8: model.m_q: expected a number"},
        {"model:\n  m_q: [1, 2]\n", "2:8: model.m_q: expected a number, got a list"},
        {"model:\n  m_q: 1\n  m_q: 2\n", "3:3: model.m_q: duplicate key (first given on line 2)"},
        {"model:\n  m_q: -1\n", "2:8: model.m_q: must be > 0 (got -1)"},
        {"model:\n  I_q: 0\n", "2:8: model.I_q: must be > 0 (got 0)"},
        {"model:\n  m_p: -0.5\n", "2:8: model.m_p: must be > 0"},
        {"model:\n  m_q: .nan\n", "2:8: model.m_q: must be a finite number"},
        {"model:\n  m_q:\n", "model.m_q: missing value"},
        {"model:\n  tension: approx\n",
         "2:12: model.tension: expected exact | iterate, got 'approx'"},
        {"model:\n  tension_iterations: 1\n", "2:23: model.tension_iterations: must be >= 2"},
        {"model:\n  tension_iterations: 2.5\n",
         "model.tension_iterations: expected a whole number"},
        {"sim:\n  dt: 0\n", "2:7: sim.dt: must be > 0 (got 0)"},
        {"sim:\n  dt: -0.001\n", "2:7: sim.dt: must be > 0"},
        {"sim:\n  dt: 0.1\n", "2:7: sim.dt: must be <= 0.05"},
        {"sim:\n  dt: 0.04\n", "2:7: sim.dt: 0.04 s is too large"},
        {"sim:\n  dt: 0.001\n  control_dt: 0.0015\n",
         "3:15: sim.control_dt: must be a whole multiple"},
        {"reference:\n  l: 0\n", "2:6: reference.l: must be > 0"},
        {"initial:\n  l: -1\n", "2:6: initial.l: must be > 0"},
        {"initial:\n  l: 20\n", "2:6: initial.l: initial rope length 20 m is outside"},
        {"winch:\n  length_min: 2\n  length_max: 1\n", "3:15: winch.length_max: must be greater"},
        {"controller:\n  pid:\n    x:\n      kp: -1\n", "4:11: controller.pid.x.kp: must be >= 0"},
        {"controller:\n  pid:\n    x:\n      out_min: 1\n      out_max: 0\n",
         "5:16: controller.pid.x.out_max: must be greater than out_min"},
        {"controller:\n  pid:\n    y:\n      kp: 1\n", "3:5: controller.pid.y: unknown key"},
        {"controller:\n  type: open_loop\n",
         "controller.inputs (built-in default): controller.type is "
         "open_loop but no CSV"},
        {"controller:\n  type: open_loop\n  inputs: missing.csv\n", "missing.csv: cannot open"},
        {"render:\n  width: 641\n", "2:10: render.width: must be even"},
        {"render:\n  hud: maybe\n", "2:8: render.hud: expected true or false, got 'maybe'"},
        {"world:\n  ground: soil\n",
         "2:11: world.ground: expected a height [m] or none, got 'soil'"},
        {"world:\n  ground: 0\n  tether: taut\n",
         "3:11: world.tether: a ground (world.ground) needs"},
        {"world:\n  ground: 0\ninitial:\n  z_q: 0.5\n",
         "4:8: initial.z_q: the payload starts at z = -0.5 m, below the ground at 0 m"},
        {"world:\n  ground: 0\n", "initial.z_q (built-in default): the drone starts below its "
                                  "landing height"},
        {"world:\n  restitution: 2\n", "2:16: world.restitution: must be <= 1"},
        {"scenario:\n  steps:\n    - {move: 2}\n",
         "3:7: scenario.steps[0]: move needs a target x, z or l (or use wait)"},
        {"scenario:\n  steps:\n    - {wait: 1}\n    - {wait: 1, x: 2}\n",
         "4:7: scenario.steps[1]: targets x, z, l need move"},
        {"scenario:\n  steps:\n    - {wait: 1, move: 2, x: 1}\n",
         "3:23: scenario.steps[0].move: a step either waits or moves, not both"},
        {"scenario:\n  steps:\n    - {set: {phi.kx: 1}}\n",
         "3:14: scenario.steps[0].set.phi.kx: expected LOOP.GAIN"},
        {"scenario:\n  steps:\n    - {move: 2, until: landing, z: 1}\n",
         "3:24: scenario.steps[0].until: expected touchdown"},
        {"scenario:\n  steps: 3\n", "2:10: scenario.steps: expected a list, got a value"},
        {"scenario:\n  steps:\n    - {move: 2, l: 50}\n",
         "3:5: scenario.steps[0].l: rope target 50 m is outside"},
        {"disturbances:\n  gusts:\n    - {t: 1}\n",
         "3:7: disturbances.gusts[0]: a gust needs t >= 0 and duration > 0"},
        {"disturbances:\n  gusts:\n    - {t: 1, duration: 2, speed: 3}\n",
         "3:27: disturbances.gusts[0].speed: unknown key 'speed' (known: t, duration, x, z)"},
        {"disturbances:\n  noise:\n    x_q: -0.1\n", "3:10: disturbances.noise.x_q: must be >= 0"},
        {"disturbances:\n  sensor_delay: 2\n", "2:17: disturbances.sensor_delay: must be <= 1"},
        {"safety:\n  action: panic\n", "2:11: safety.action: expected warn | hold | abort, got "
                                       "'panic'"},
        {"sim:\n  seed: -3\n", "2:9: sim.seed: expected a whole number >= 0, got '-3'"},
        {"model: 3\n", "1:8: model: expected a mapping of keys, got a value"},
        {"- a\n- b\n", "1:1: (top): expected a mapping of sections, got a list"},
        {"", "1:1: (top): the file is empty"},
        // a syntax error names where the construct began and where libyaml noticed it
        {"model:\n  m_q: [1\n", "2:8: flow sequence started here; "},
        {"model:\n  m_q: [1\n", ":3:1: expected ',' or ']'"},
        {"model:\n\tm_q: 1\n", "2:1: found character that cannot start any token"},
        {"model:\n  m_q: \xff\n", "2:8: invalid leading UTF-8 octet"},
        // a second document is an error, also when it is malformed
        {"model:\n  m_q: 1\n---\nmodel:\n  m_q: 2\n", "3:1: a second YAML document"},
        {"model:\n  m_q: 1\n---\nmodel: {m_q: [\n", "5:1: expected node content"},
        // a NUL inside a quoted value or key would cut it short
        {"scenario:\n  name: \"x\\0evil\"\n", "2:9: a NUL character"},
        {"model:\n  \"m_q\\0x\": 1\n", "2:3: a NUL character"},
        // tags are not read
        {"model:\n  m_q: !!str 7\n", "2:8: a YAML tag (tag:yaml.org,2002:str)"},
        {"model:\n  m_q: !foo 7\n", "2:8: a YAML tag (!foo)"},
        {"model: !!map\n  m_q: 7\n", "1:8: a YAML tag"},
        // a gain changed twice in one step
        {"scenario:\n  steps:\n    - {set: {phi.kd: 0, phi.kd: 1}}\n",
         "3:25: scenario.steps[0].set.phi.kd: duplicate key (first given on line 3)"},
        // a block scalar's value on one line
        {"model:\n  m_q: |\n    1.5\n", "2:8: model.m_q: expected a number, got '1.5\\n'"},
        // enough digits to show why a value is out of range
        {"render:\n  fps: 1000.0000001\n", "2:8: render.fps: must be <= 1000 (got 1000.0000001)"},
        {"render:\n  out_dir: \"\"\n", "2:12: render.out_dir: missing value"},
        // step counts beyond what a run can hold
        {"sim:\n  dt: 1e-300\n", "2:7: sim.dt: sim.duration / sim.dt = 10 s / 1e-300 s is 1e+301 "
                                 "steps; a run takes at most 1e+12"},
        {"sim:\n  dt: 1e-12\n  duration: 1e7\nwinch:\n  omega: 10\n", "2:7: sim.dt: "},
        {"sim:\n  dt: 5.684341886080802e-14\n  control_dt: 1\n  duration: 9.094947017729282e-13\n",
         "3:15: sim.control_dt: is 1.76e+13 steps of sim.dt; at most 1e+12"},
    };
    int bad = 0; // every case is tried, each failure printed
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        Config cfg;
        char err[1024] = "";
        int rc = load_text(cases[k].text, &cfg, err, sizeof err);
        cfg_fini(&cfg);
        if (rc == 0 || strchr(err, '\n') != NULL || strstr(err, tmpdir) == NULL ||
            strstr(err, cases[k].expect) == NULL) {
            fprintf(stderr, "  case %zu: %s\n    got: %s\n", k, cases[k].expect,
                    rc == 0 ? "(loaded)" : err);
            bad++;
        }
    }
    ENSURE(bad == 0);
}

// a folder given as the config or the CSV says so
static void test_directory(void) {
    Config cfg;
    char err[512] = "";
    cfg_defaults(&cfg);
    ENSURE(cfg_load(&cfg, tmpdir, err, sizeof err) != 0);
    ENSURE_CONTAINS(err, tmpdir);
    ENSURE_CONTAINS(err, ": is a directory");
    InputRow *rows = NULL;
    size_t n = 0;
    ENSURE(inputs_load(tmpdir, &rows, &n, err, sizeof err) != 0);
    ENSURE_CONTAINS(err, ": is a directory");
}

// a good file: any subset of keys, the rest default; l starts at reference.l
static void test_partial_file(void) {
    Config cfg;
    char err[512] = "";
    int rc =
        load_text("model:\n  m_p: 0.8\nreference:\n  l: 2.5\n# a comment\n", &cfg, err, sizeof err);
    if (rc != 0) {
        fprintf(stderr, "  %s\n", err);
    }
    ENSURE(rc == 0);
    ENSURE_NEAR(cfg.sim.params.m_p, 0.8, 0);
    ENSURE_NEAR(cfg.sim.params.m_q, 1.5, 0);
    ENSURE_NEAR(cfg.sim.initial.s[ST_L], 2.5, 0);
    ENSURE_NEAR(cfg.sim.initial.s[ST_ZQ], 0.0, 0);
    ENSURE_NEAR(cfg.sim.control_dt, cfg.sim.dt, 0);
    cfg_fini(&cfg);
}

// --set: same checks as the file, applied over it
// the world, disturbance and scenario sections read into the run's definition
static void test_world_and_scenario(void) {
    Config cfg;
    char err[512] = "";
    int rc = load_text("world:\n  ground: -1.5\n  restitution: 0.3\ninitial:\n  z_q: 4\n"
                       "disturbances:\n  gusts:\n    - {t: 2, duration: 1.5, x: 4}\n"
                       "    - {t: 9, duration: 1, z: -1}\n  noise: {phi: 0.01}\n"
                       "safety: {action: hold}\n"
                       "scenario:\n  name: demo\n  steps:\n    - {wait: 1}\n"
                       "    - {move: 4, x: 3, l: 2, until: touchdown}\n"
                       "    - {release: true, set: {phi.kd: 0, x.kp: 0.3}}\n",
                       &cfg, err, sizeof err);
    if (rc != 0) {
        fprintf(stderr, "  %s\n", err);
    }
    ENSURE(rc == 0);
    const SimDef *d = &cfg.sim;
    ENSURE(d->params.ground && d->params.slack);
    ENSURE_NEAR(d->params.ground_z, -1.5, 0);
    ENSURE_NEAR(d->params.restitution, 0.3, 0);
    ENSURE(d->disturb.ngusts == 2);
    ENSURE_NEAR(d->disturb.gusts[1].vz, -1.0, 0);
    ENSURE_NEAR(d->disturb.gusts[0].duration, 1.5, 0);
    ENSURE_NEAR(d->disturb.noise[ST_PHI], 0.01, 0);
    ENSURE(d->safety.action == SAFETY_HOLD);
    ENSURE_STR(cfg.scenario_name, "demo");
    ENSURE(d->scenario.nsteps == 3);
    const ScnStep *m = &d->scenario.steps[1];
    ENSURE(m->has[0] && !m->has[1] && m->has[2] && m->until == SCN_UNTIL_TOUCHDOWN);
    ENSURE_NEAR(m->duration, 4.0, 0);
    ENSURE_NEAR(m->target[2], 2.0, 0);
    const ScnStep *a = &d->scenario.steps[2];
    ENSURE(a->release && a->nset == 2 && a->duration == 0.0);
    ENSURE(a->set[0].loop == LOOP_PHI && a->set[0].gain == PID_KD && a->set[0].value == 0.0);
    ENSURE(a->set[1].loop == LOOP_X && a->set[1].gain == PID_KP);

    // the taut tether and no ground, by name
    rc = load_text("world:\n  ground: none\n  tether: taut\n", &cfg, err, sizeof err);
    ENSURE(rc == 0);
    ENSURE(!cfg.sim.params.ground && !cfg.sim.params.slack);
    cfg_fini(&cfg);
}

static void test_set(void) {
    Config cfg;
    char err[512] = "";
    const char *path = write_file("s.yaml", "model:\n  m_p: 0.8\n");
    cfg_defaults(&cfg);
    ENSURE(cfg_load(&cfg, path, err, sizeof err) == 0);
    ENSURE(cfg_set(&cfg, "model.m_p=0.6", err, sizeof err) == 0);
    ENSURE(cfg_set(&cfg, "model.tension=iterate", err, sizeof err) == 0);
    ENSURE(cfg_set(&cfg, "render.hud=false", err, sizeof err) == 0);
    ENSURE(cfg_set(&cfg, "sim.dt=0.002", err, sizeof err) == 0);
    ENSURE(cfg_finish(&cfg, err, sizeof err) == 0);
    ENSURE_NEAR(cfg.sim.params.m_p, 0.6, 0);
    ENSURE(cfg.sim.params.tension == TENSION_ITERATE);
    ENSURE(!cfg.render.hud);
    ENSURE_NEAR(cfg.sim.control_dt, 0.002, 0);

    ENSURE(cfg_set(&cfg, "model.m_p=-2", err, sizeof err) != 0);
    ENSURE_STR(err, "--set model.m_p=-2: model.m_p: must be > 0 (got -2)");
    ENSURE(cfg_set(&cfg, "model.mp=2", err, sizeof err) != 0);
    ENSURE_CONTAINS(err, "unknown key (did you mean 'model.m_p'?)");
    ENSURE(cfg_set(&cfg, "model=2", err, sizeof err) != 0);
    ENSURE_CONTAINS(err, "is a section");
    ENSURE(cfg_set(&cfg, "model.m_p", err, sizeof err) != 0);
    ENSURE_CONTAINS(err, "expected key.path=value");

    // a cross-key error caused by --set names the --set
    cfg_defaults(&cfg);
    ENSURE(cfg_load(&cfg, path, err, sizeof err) == 0);
    ENSURE(cfg_set(&cfg, "sim.control_dt=0.0025", err, sizeof err) == 0);
    ENSURE(cfg_finish(&cfg, err, sizeof err) != 0);
    ENSURE_CONTAINS(err, "--set sim.control_dt=0.0025: sim.control_dt: must be a whole multiple");
    cfg_fini(&cfg);
}

// --set takes YAML values: lists and mappings, and list items named as messages name them
static void test_set_yaml(void) {
    Config cfg;
    char err[512] = "";
    cfg_defaults(&cfg);
    static const char *const ok[] = {
        "disturbances.gusts=[{t: 1, duration: 2, x: 3}]",
        "disturbances.gusts[1]={t: 5, duration: 1, z: -1}",
        "disturbances.gusts[0].x=8",
        "scenario.steps=[{wait: 1}, {move: 2, x: 1}]",
        "scenario.steps[1].move=3",
        "scenario.steps[2]={set: {phi.kd: 0, x.kp: 0.5}}",
        "scenario.steps[2].set={z.ki: 0.25}",
        "model={m_q: 2, m_p: 0.6}",
        "scenario.name=two words",
        "render.hud=off",
    };
    for (size_t k = 0; k < sizeof ok / sizeof ok[0]; k++) {
        if (cfg_set(&cfg, ok[k], err, sizeof err) != 0) {
            fprintf(stderr, "  %s: %s\n", ok[k], err);
        }
        ENSURE(cfg_set(&cfg, ok[k], err, sizeof err) == 0);
    }
    const Disturb *d = &cfg.sim.disturb;
    ENSURE(d->ngusts == 2);
    ENSURE_NEAR(d->gusts[0].vx, 8, 0);
    ENSURE_NEAR(d->gusts[0].duration, 2, 0);
    ENSURE_NEAR(d->gusts[1].vz, -1, 0);
    const Scenario *sc = &cfg.sim.scenario;
    ENSURE(sc->nsteps == 3);
    ENSURE_NEAR(sc->steps[1].duration, 3, 0);
    ENSURE(sc->steps[1].has[0] && sc->steps[1].target[0] == 1.0);
    ENSURE(sc->steps[2].nset == 1 && sc->steps[2].set[0].loop == LOOP_Z);
    // one gain change of a step, by the name messages give it: replaced, then one added
    ENSURE(cfg_set(&cfg, "scenario.steps[2].set.z.ki=0.5", err, sizeof err) == 0);
    ENSURE(sc->steps[2].nset == 1 && sc->steps[2].set[0].value == 0.5);
    ENSURE(cfg_set(&cfg, "scenario.steps[2].set.phi.kd=0", err, sizeof err) == 0);
    ENSURE(sc->steps[2].nset == 2 && sc->steps[2].set[1].loop == LOOP_PHI);
    ENSURE_NEAR(cfg.sim.params.m_q, 2, 0);
    ENSURE_NEAR(cfg.sim.params.m_p, 0.6, 0);
    ENSURE_STR(cfg.scenario_name, "two words");
    ENSURE(!cfg.render.hud);

    // the same checks as a file, each one line naming the --set
    static const struct {
        const char *assign, *expect;
    } bad[] = {
        {"disturbances.gusts[3].x=1", "disturbances.gusts[3]: no such item: the list has 2 "
                                      "(disturbances.gusts[2] adds one)"},
        {"disturbances.gusts[2].x=1", "disturbances.gusts[2]: a gust needs t >= 0"},
        {"disturbances.gusts[0].speed=1", "disturbances.gusts[0].speed: unknown key 'speed'"},
        {"disturbances.gusts=[{t: 1, duration: 2, t: 3}]", "gusts[0].t: duplicate key"},
        {"scenario.steps[0].x=1", "scenario.steps[0]: targets x, z, l need move"},
        {"scenario.steps[x].move=1", "expected LIST[N] or LIST[N].key"},
        {"model.m_q[0]=1", "model.m_q: not a list"},
        {"model.m_q=[1]", "--set model.m_q=[1]: model.m_q: expected a number, got a list"},
        {"model.m_q=[1", "--set model.m_q=[1: the value at character 1: flow sequence started "
                         "here; at character 3: expected ',' or ']'"},
        {"model.m_q=!!str 7", "a YAML tag"},
        {"model.m_q=\"7\"", "model.m_q: expected a number, got '7'"},
        {"model={m_q: -1}", "--set model={m_q: -1}: model.m_q: must be > 0 (got -1)"},
        {"model={mq: 1}", "model.mq: unknown key (did you mean 'model.m_q'?)"},
        {"model=3", "model: is a section, not a key (set one of its keys, such as model.m_q)"},
        {"model.m_q=", "model.m_q: missing value"},
        {"scenario.steps[2].set.phi.kx=1", "scenario.steps[2].set.phi.kx: expected LOOP.GAIN"},
        {"scenario.steps[0].move.x=1", "give one key of the item"},
        // an argument over several lines is shown on one
        {"model.m_q=1\n---\n2", "--set model.m_q=1\\n---\\n2: the value at character 3: a "
                                "second YAML document"},
    };
    int nbad = 0;
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        int rc = cfg_set(&cfg, bad[k].assign, err, sizeof err);
        if (rc == 0 || strstr(err, bad[k].expect) == NULL || strchr(err, '\n') != NULL ||
            strncmp(err, "--set ", 6) != 0) {
            fprintf(stderr, "  %s: want %s\n    got: %s\n", bad[k].assign, bad[k].expect,
                    rc == 0 ? "(accepted)" : err);
            nbad++;
        }
    }
    ENSURE(nbad == 0);
    cfg_fini(&cfg);
}

// scenarios laid over in order, later wins; each key's messages and paths name the file that
// set it
static void test_overlays_and_paths(void) {
    char dir[600], sub[700];
    snprintf(dir, sizeof dir, "%s/ov", tmpdir);
    snprintf(sub, sizeof sub, "%s/ov/other", tmpdir);
    mkdir(dir, 0755);
    mkdir(sub, 0755);
    const char *base = write_file("ov/config.yaml", "reference:\n  x: 0.5\n");
    char basep[600];
    snprintf(basep, sizeof basep, "%s", base);
    write_file("ov/other/one.yaml", "reference:\n  x: 1\nmodel:\n  m_p: 0.7\ncontroller:\n"
                                    "  type: open_loop\n  inputs: cmds.csv\n");
    write_file("ov/other/cmds.csv", "t,T1,T2,T3,T4,u_l\n0,4.905,4.905,4.905,4.905,0\n");
    write_file("ov/two.yaml", "reference:\n  x: 2\n");
    write_file("ov/bad.yaml", "winch:\n  length_max: 0.1\n");
    char one[1500], two[1500], badp[1500];
    snprintf(one, sizeof one, "%s/one.yaml", sub);
    snprintf(two, sizeof two, "%s/two.yaml", dir);
    snprintf(badp, sizeof badp, "%s/bad.yaml", dir);

    Config cfg;
    char err[1024] = "";
    cfg_defaults(&cfg);
    ENSURE(cfg_load(&cfg, basep, err, sizeof err) == 0);
    ENSURE(cfg_load_scenario(&cfg, one, err, sizeof err) == 0);
    ENSURE(cfg_load_scenario(&cfg, two, err, sizeof err) == 0);
    int rc = cfg_finish(&cfg, err, sizeof err);
    if (rc != 0) {
        fprintf(stderr, "  %s\n", err);
    }
    ENSURE(rc == 0);
    ENSURE_NEAR(cfg.sim.ref.x, 2, 0);
    ENSURE_NEAR(cfg.sim.params.m_p, 0.7, 0);
    // the CSV beside the scenario that names it, not beside the config
    char want[1600];
    snprintf(want, sizeof want, "%s/cmds.csv", sub);
    ENSURE_STR(cfg.inputs_path, want);
    ENSURE(cfg.sim.nrows == 1);
    cfg_fini(&cfg);

    // a cross-key error names the scenario that set the key, not the last one
    cfg_defaults(&cfg);
    ENSURE(cfg_load(&cfg, basep, err, sizeof err) == 0);
    ENSURE(cfg_load_scenario(&cfg, badp, err, sizeof err) == 0);
    ENSURE(cfg_load_scenario(&cfg, two, err, sizeof err) == 0);
    ENSURE(cfg_finish(&cfg, err, sizeof err) != 0);
    snprintf(want, sizeof want, "%s:2:15: winch.length_max: must be greater", badp);
    ENSURE_CONTAINS(err, want);
    cfg_fini(&cfg);

    // a --set path is relative to the working folder
    cfg_defaults(&cfg);
    ENSURE(cfg_load(&cfg, basep, err, sizeof err) == 0);
    ENSURE(cfg_set(&cfg, "controller.type=open_loop", err, sizeof err) == 0);
    ENSURE(cfg_set(&cfg, "controller.inputs=no/such.csv", err, sizeof err) == 0);
    ENSURE(cfg_finish(&cfg, err, sizeof err) != 0);
    ENSURE_STR(cfg.inputs_path, "no/such.csv");
    cfg_fini(&cfg);
}

// the effective config of cfg as text (free() it)
static char *effective_text(const Config *cfg) {
    char *buf = NULL, err[256];
    size_t len = 0;
    if (cfg_effective_text(cfg, &buf, &len, err, sizeof err) != 0 || strlen(buf) != len) {
        free(buf);
        return NULL;
    }
    return buf;
}

// two loaded configs define the same run and the same outputs
static int same_run(const Config *a, const Config *b) {
    SimDef x = a->sim, y = b->sim;
    int bad = 0;
    if (x.nrows != y.nrows || (x.nrows && memcmp(x.rows, y.rows, x.nrows * sizeof *x.rows))) {
        fprintf(stderr, "  open-loop rows differ\n");
        bad++;
    }
    x.rows = y.rows = NULL;
#define SAME(field)                                                                                \
    if (memcmp(&x.field, &y.field, sizeof x.field) != 0) {                                         \
        fprintf(stderr, "  SimDef." #field " differs\n");                                          \
        bad++;                                                                                     \
    }
    SAME(params) SAME(initial) SAME(ref) SAME(dt) SAME(control_dt) SAME(duration) SAME(seed);
    SAME(controller) SAME(gains) SAME(disturb) SAME(safety) SAME(scenario) SAME(pad_x);
    SAME(target_x) SAME(hook_mass) SAME(tension_check);
#undef SAME
    if (memcmp(&x, &y, sizeof x) != 0) {
        fprintf(stderr, "  SimDef differs\n");
        bad++;
    }
    // the same render settings; out_dir is written absolute (checked by the caller)
    RenderSettings ra = a->render, rb = b->render;
    memset(ra.out_dir, 0, sizeof ra.out_dir);
    memset(rb.out_dir, 0, sizeof rb.out_dir);
    if (memcmp(&ra, &rb, sizeof ra) != 0 || memcmp(&a->dash, &b->dash, sizeof a->dash) != 0 ||
        strcmp(a->scenario_name, b->scenario_name) != 0 ||
        strcmp(a->scenario_text, b->scenario_text) != 0) {
        fprintf(stderr, "  render, dashboard or scenario text differs\n");
        bad++;
    }
    return bad;
}

// config + scenario + --set (a list item, a path) -> the effective file -> loaded alone over
// the defaults: the same run, and writing it again gives the same text
static void test_effective(void) {
    char cwd[1024];
    ENSURE(getcwd(cwd, sizeof cwd) != NULL);
    write_file("eff.csv", "t,T1,T2,T3,T4,u_l\n0,4.905,4.905,4.905,4.905,0\n1,5,5,5,5,0.1\n");
    static const char *const sets[][7] = {
        {"disturbances.gusts[0].x=8", "scenario.steps[1].move=5", "model.m_p=0.6",
         "render.out_dir=shots", "scenario.description=a \"quoted\" line\twith a tab",
         "campaign.vary=[\"model.m_p=uniform(0.3, 0.7)\", \"initial.phi=normal(0,0.05)\"]", NULL},
        {"controller.type=open_loop", "controller.inputs=eff.csv",
         "disturbances.gusts[1]={t: 12, "
         "duration: 1, z: -1}",
         "sim.seed=18446744073709551615", NULL},
    };
    for (size_t v = 0; v < sizeof sets / sizeof sets[0]; v++) {
        Config a, b;
        char err[1024] = "";
        // a --set path is relative to the working folder: work in the temporary folder
        ENSURE(chdir(tmpdir) == 0);
        cfg_defaults(&a);
        int rc = cfg_load(&a, QT_SOURCE_DIR "/config.yaml", err, sizeof err);
        rc = rc ? rc : cfg_load_scenario(&a, QT_SOURCE_DIR "/scenarios/gust.yaml", err, sizeof err);
        for (int k = 0; rc == 0 && sets[v][k]; k++) {
            rc = cfg_set(&a, sets[v][k], err, sizeof err);
        }
        rc = rc ? rc : cfg_finish(&a, err, sizeof err);
        char *text = rc == 0 ? effective_text(&a) : NULL;
        ENSURE(chdir(cwd) == 0);
        if (rc != 0) {
            fprintf(stderr, "  %s\n", err);
        }
        ENSURE(rc == 0 && text != NULL);
        const char *path = write_file("effective.yaml", text);

        // from another folder, alone over the defaults
        cfg_defaults(&b);
        rc = cfg_load(&b, path, err, sizeof err);
        rc = rc ? rc : cfg_finish(&b, err, sizeof err);
        if (rc != 0) {
            fprintf(stderr, "  %s\n%s", err, text);
        }
        ENSURE(rc == 0);
        ENSURE(same_run(&a, &b) == 0);
        char *again = effective_text(&b);
        ENSURE(again != NULL);
        const char *body = strstr(text, "\nmodel:"), *body2 = strstr(again, "\nmodel:");
        ENSURE(body != NULL && body2 != NULL);
        ENSURE_STR(body, body2); // only the header's list of files differs
        if (v == 0) {
            ENSURE(a.sim.disturb.gusts[0].vx == 8.0 && a.sim.scenario.steps[1].duration == 5.0);
            ENSURE_CONTAINS(
                text, "vary: [\"model.m_p=uniform(0.3, 0.7)\", \"initial.phi=normal(0,0.05)\"]");
            ENSURE(b.campaign_nvary == 2 && strcmp(b.campaign_vary[1], a.campaign_vary[1]) == 0);
            char want[1100];
            snprintf(want, sizeof want, "out_dir: \"%s/shots\"", tmpdir);
            ENSURE_CONTAINS(text, want);
        } else {
            ENSURE(b.sim.nrows == 2 && b.sim.disturb.ngusts == 2);
            char want[1100];
            snprintf(want, sizeof want, "inputs: \"%s/eff.csv\"", tmpdir);
            ENSURE_CONTAINS(text, want);
        }
        free(text);
        free(again);
        cfg_fini(&a);
        cfg_fini(&b);
    }
}

static void test_inputs_csv(void) {
    InputRow *rows = NULL;
    size_t n = 0;
    char err[512] = "";
    const char *p = write_file("ok.csv", "t,T1,T2,T3,T4,u_l\n0,1,2,3,4,0.1\n0.5, 5,5,5,5,-0.2\n"
                                         "1.0,6,6,6,6,0\n");
    ENSURE(inputs_load(p, &rows, &n, err, sizeof err) == 0);
    ENSURE(n == 3);
    ENSURE_NEAR(rows[1].t, 0.5, 0);
    ENSURE_NEAR(rows[1].u.u[IN_UL], -0.2, 0);
    ENSURE_NEAR(rows[0].u.u[IN_T4], 4.0, 0);
    free(rows);

    static const struct {
        const char *text, *expect;
    } bad[] = {
        {"time,T1,T2,T3,T4,u_l\n0,1,1,1,1,0\n", ":1: expected the header t,T1,T2,T3,T4,u_l"},
        {"t,T1,T2,T3,T4,u_l\n0,1,1,1,1,0\n0.1,1,1,", ":3: expected 6 values (t,T1,T2,T3,T4,u_l), "
                                                     "found 4 (file truncated?)"},
        {"t,T1,T2,T3,T4,u_l\n0,1,1,x,1,0\n", ":2: T3: expected a finite number, got 'x'"},
        {"t,T1,T2,T3,T4,u_l\n0,1,1,1,1,0\n0.5,1,1,1,1,0\n0.2,1,1,1,1,0\n", ":4: t=0.2 s is before"},
        {"t,T1,T2,T3,T4,u_l\n0.5,1,1,1,1,0\n", ":2: the first row is at t=0.5 s"},
        {"t,T1,T2,T3,T4,u_l\n-5,1,1,1,1,0\n", ":2: the first row is at t=-5 s"},
        {"t,T1,T2,T3,T4,u_l\n0,1,1,1,1,0,7\n",
         ":2: expected 6 values (t,T1,T2,T3,T4,u_l), found more"},
        {"t,T1,T2,T3,T4,u_l\n", ":2: no command rows"},
        {"", ":1: empty file"},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        const char *path = write_file("bad.csv", bad[k].text);
        ENSURE(inputs_load(path, &rows, &n, err, sizeof err) != 0);
        ENSURE_CONTAINS(err, "bad.csv");
        ENSURE_CONTAINS(err, bad[k].expect);
    }
}

// an open-loop config reads its CSV relative to the config file's folder
static void test_open_loop_config(void) {
    write_file("cmds.csv", "t,T1,T2,T3,T4,u_l\n0,4.905,4.905,4.905,4.905,0\n");
    Config cfg;
    char err[512] = "";
    int rc =
        load_text("controller:\n  type: open_loop\n  inputs: cmds.csv\n", &cfg, err, sizeof err);
    if (rc != 0) {
        fprintf(stderr, "  %s\n", err);
    }
    ENSURE(rc == 0);
    ENSURE(cfg.sim.nrows == 1);
    ENSURE(cfg.sim.rows == cfg.rows);
    ENSURE_CONTAINS(cfg.inputs_path, tmpdir);
    cfg_fini(&cfg);
}

// saving gains changes those scalars and not one other byte
static void test_save_gains(void) {
    char *orig = read_text(QT_SOURCE_DIR "/config.yaml");
    ENSURE(orig != NULL);
    const char *path = write_file("save.yaml", orig);
    chmod(path, 0640);
    Config cfg;
    char err[512] = "";
    cfg_defaults(&cfg);
    ENSURE(cfg_load(&cfg, path, err, sizeof err) == 0);
    PidGains g[LOOP_COUNT];
    memcpy(g, cfg.sim.gains, sizeof g);
    g[LOOP_X].kd = 0.123456789;
    g[LOOP_PHI].kp = 2.5;
    ENSURE(cfg_save_gains(path, g, err, sizeof err) == 0);
    char *now = read_text(path);
    ENSURE(now != NULL);

    // the new text is the old with exactly two scalars replaced
    char expect[65536];
    snprintf(expect, sizeof expect, "%s", orig);
    char *x = strstr(expect, "    x:");
    char *kd = strstr(x, "kd: 0.35");
    ENSURE(kd != NULL);
    memmove(kd + strlen("kd: 0.123456789"), kd + strlen("kd: 0.35"),
            strlen(kd + strlen("kd: 0.35")) + 1);
    memcpy(kd, "kd: 0.123456789", strlen("kd: 0.123456789"));
    char *phi = strstr(expect, "    phi:");
    char *kp = strstr(phi, "kp: 1.0");
    ENSURE(kp != NULL);
    memmove(kp + strlen("kp: 2.5"), kp + strlen("kp: 1.0"), strlen(kp + strlen("kp: 1.0")) + 1);
    memcpy(kp, "kp: 2.5", strlen("kp: 2.5"));
    ENSURE_STR(now, expect);

    // reads back to the same gains, mode kept
    Config back;
    cfg_defaults(&back);
    ENSURE(cfg_load(&back, path, err, sizeof err) == 0);
    ENSURE_NEAR(back.sim.gains[LOOP_X].kd, 0.123456789, 0);
    ENSURE_NEAR(back.sim.gains[LOOP_PHI].kp, 2.5, 0);
    struct stat st;
    ENSURE(stat(path, &st) == 0 && (st.st_mode & 0777) == 0640);
    free(orig);
    free(now);
}

// multi-byte characters before a scalar: libyaml counts characters, the file has bytes
static void test_save_gains_utf8(void) {
    const char *text = "# r\xc3\xa9glage \xe2\x80\x94 gains\ncontroller:\n  pid:\n"
                       "    x: {kp: 0.2, ki: 0, kd: 0.35}  # \xc2\xb0\n"
                       "    z: {kp: 25, ki: 1, kd: 12}\n    theta: {kp: 18, ki: 0, kd: 1.2}\n"
                       "    phi: {kp: 1, ki: 0, kd: 0.4}\n    l: {kp: 3, ki: 0, kd: 0}\n";
    const char *path = write_file("u.yaml", text);
    PidGains g[LOOP_COUNT] = {0};
    double v[LOOP_COUNT][3] = {{0.2, 0, 0.35}, {25, 1, 12}, {18, 0, 1.2}, {1, 0, 0.4}, {3, 0, 0}};
    for (int l = 0; l < LOOP_COUNT; l++) {
        g[l].kp = v[l][0];
        g[l].ki = v[l][1];
        g[l].kd = v[l][2];
    }
    g[LOOP_X].ki = 0.05;
    char err[256];
    ENSURE(cfg_save_gains(path, g, err, sizeof err) == 0);
    char *now = read_text(path);
    char *x = strstr(now, "x: {kp: 0.2, ki: 0.05, kd: 0.35}  # \xc2\xb0\n");
    ENSURE(x != NULL);
    ENSURE(strncmp(now, text, (size_t)(x - now)) == 0);
    free(now);

    // a file without a gain key cannot be saved in place: an error, the file untouched
    path = write_file("m.yaml", "controller:\n  pid:\n    x:\n      kp: 1\n");
    ENSURE(cfg_save_gains(path, g, err, sizeof err) != 0);
    ENSURE_CONTAINS(err, "controller.pid.x.ki: not in the file");
    now = read_text(path);
    ENSURE_STR(now, "controller:\n  pid:\n    x:\n      kp: 1\n");
    free(now);
}

// text with every "\n" of tmpl replaced by br
static void with_breaks(const char *tmpl, const char *br, char *out, size_t n) {
    size_t o = 0;
    for (const char *c = tmpl; *c && o + 4 < n; c++) {
        if (*c == '\n') {
            o += (size_t)snprintf(out + o, n - o, "%s", br);
        } else {
            out[o++] = *c;
        }
    }
    out[o] = '\0';
}

// the first "from" in text replaced by "to"
static void replace_once(char *text, size_t n, const char *from, const char *to) {
    char *at = strstr(text, from);
    if (at == NULL || strlen(text) - strlen(from) + strlen(to) >= n) {
        return;
    }
    memmove(at + strlen(to), at + strlen(from), strlen(at + strlen(from)) + 1);
    memcpy(at, to, strlen(to));
}

static void gains_of(double v[LOOP_COUNT][3], PidGains g[LOOP_COUNT]) {
    memset(g, 0, sizeof(PidGains) * LOOP_COUNT);
    for (int l = 0; l < LOOP_COUNT; l++) {
        g[l].kp = v[l][0];
        g[l].ki = v[l][1];
        g[l].kd = v[l][2];
    }
}

// line breaks libyaml counts that a newline count misses: NEL, LS, PS in a comment, CRLF,
// CR alone. The saver finds each scalar by libyaml's character index, whatever the breaks.
static void test_save_gains_breaks(void) {
    static const char *const tmpl =
        "# tuned%s# by hand\ncontroller:\n  pid:\n    x: {kp: 0.2, ki: 0, kd: 0.35}  # x\n"
        "    z: {kp: 25, ki: 1, kd: 12}\n    theta: {kp: 18, ki: 0, kd: 1.2}\n"
        "    phi: {kp: 1, ki: 0, kd: 0.4}\n    l: {kp: 3, ki: 0, kd: 0}\n";
    static const struct {
        const char *name, *inner, *br;
    } cases[] = {
        {"NEL", "\xc2\x85", "\n"}, {"LS", "\xe2\x80\xa8", "\n"}, {"PS", "\xe2\x80\xa9", "\n"},
        {"CRLF", "\r\n", "\r\n"},  {"CR", "\r", "\r"},           {"BOM", "\n", "\n"},
    };
    double v[LOOP_COUNT][3] = {{0.2, 0, 0.35}, {25, 1, 12}, {18, 0, 1.2}, {1, 0, 0.4}, {3, 0, 0}};
    int bad = 0; // every case tried, each failure printed
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        char t1[1024], text[1200], expect[1200];
        snprintf(t1, sizeof t1, tmpl, cases[k].inner);
        with_breaks(t1, cases[k].br, text + 3, sizeof text - 3);
        const char *orig = text + 3;
        if (strcmp(cases[k].name, "BOM") == 0) {
            memcpy(text, "\xef\xbb\xbf", 3); // libyaml does not count a BOM
            orig = text;
        }
        snprintf(expect, sizeof expect, "%s", orig);
        replace_once(expect, sizeof expect, "kd: 0.35", "kd: 0.77");
        replace_once(expect, sizeof expect, "phi: {kp: 1,", "phi: {kp: 2.5,");
        const char *path = write_file("br.yaml", orig);
        PidGains g[LOOP_COUNT];
        gains_of(v, g);
        g[LOOP_X].kd = 0.77;
        g[LOOP_PHI].kp = 2.5;
        char err[512] = "";
        int rc = cfg_save_gains(path, g, err, sizeof err);
        char *now = read_text(path);
        if (rc != 0 || now == NULL || strcmp(now, expect) != 0) {
            fprintf(stderr, "  %s: rc %d %s\n", cases[k].name, rc, err);
            bad++;
        }
        free(now);
    }
    ENSURE(bad == 0);
}

// where a scalar cannot be edited in place the saver refuses and leaves every byte
static void test_save_gains_refused(void) {
    static const char *const rest =
        "    theta: {kp: 18, ki: 0, kd: 1.2}\n"
        "    phi: {kp: 1, ki: 0, kd: 0.4}\n    l: {kp: 3, ki: 0, kd: 0}\n";
    static const struct {
        const char *head; // controller.pid.x and .z
        int loop, term;   // the gain changed
        const char *expect;
    } cases[] = {
        // one loop's mapping shared by another through an alias
        {"    x: &g {kp: 0.2, ki: 0, kd: 0.35}\n    z: *g\n", LOOP_X, PID_KD,
         "controller.pid.x.kd: shared through a YAML anchor and alias"},
        {"    x: &g {kp: 0.2, ki: 0, kd: 0.35}\n    z: *g\n", LOOP_Z, PID_KP,
         "controller.pid.z.kp: shared through a YAML anchor and alias"},
        // one scalar used twice
        {"    x: {kp: &k 0.2, ki: 0, kd: 0.35}\n    z: {kp: 25, ki: *k, kd: 12}\n", LOOP_X, PID_KP,
         "3:13: controller.pid.x.kp: shared through"},
        // the section itself is an alias
        {"    x: {kp: 0.2, ki: 0, kd: 0.35}\n    z: {kp: 25, ki: 1, kd: 12}\n", -1, PID_KP,
         "controller.pid.x.kp: shared through"},
    };
    int bad = 0;
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        char text[1024];
        if (cases[k].loop < 0) {
            snprintf(text, sizeof text, "base: &c\n  pid:\n%s%scontroller: *c\n", cases[k].head,
                     rest);
        } else {
            snprintf(text, sizeof text, "controller:\n  pid:\n%s%s", cases[k].head, rest);
        }
        const char *path = write_file("alias.yaml", text);
        // the gains as the file holds them, one changed
        Config cfg;
        char err[512] = "";
        cfg_defaults(&cfg);
        PidGains g[LOOP_COUNT];
        if (cases[k].loop < 0) {
            double v[LOOP_COUNT][3] = {
                {0.2, 0, 0.35}, {25, 1, 12}, {18, 0, 1.2}, {1, 0, 0.4}, {3, 0, 0}};
            gains_of(v, g);
            g[LOOP_X].kp = 0.5;
        } else {
            ENSURE(cfg_load(&cfg, path, err, sizeof err) == 0);
            memcpy(g, cfg.sim.gains, sizeof g);
            *pid_gain(&g[cases[k].loop], (PidTerm)cases[k].term) += 0.5;
        }
        int rc = cfg_save_gains(path, g, err, sizeof err);
        char *now = read_text(path);
        if (rc == 0 || strstr(err, cases[k].expect) == NULL || strchr(err, '\n') != NULL ||
            now == NULL || strcmp(now, text) != 0) {
            fprintf(stderr, "  case %zu: rc %d: %s\n", k, rc, rc ? err : "(saved)");
            bad++;
        }
        free(now);
    }
    ENSURE(bad == 0);

    // an anchor used nowhere else stays, and a gain beside a shared one may change
    const char *text = "controller:\n  pid:\n    x: {kp: &k 0.2, ki: 0, kd: 0.35}\n"
                       "    z: {kp: 25, ki: 1, kd: 12}\n    theta: {kp: 18, ki: 0, kd: 1.2}\n"
                       "    phi: {kp: 1, ki: 0, kd: 0.4}\n    l: {kp: 3, ki: 0, kd: 0}\n";
    const char *path = write_file("anchor.yaml", text);
    double v[LOOP_COUNT][3] = {{0.5, 0, 0.35}, {25, 1, 12}, {18, 0, 1.2}, {1, 0, 0.4}, {3, 0, 0}};
    PidGains g[LOOP_COUNT];
    gains_of(v, g);
    char err[512] = "";
    ENSURE(cfg_save_gains(path, g, err, sizeof err) == 0);
    char *now = read_text(path);
    ENSURE_CONTAINS(now, "x: {kp: &k 0.5, ki: 0, kd: 0.35}");
    free(now);

    // a file libyaml reads as UTF-16: the character index is not a UTF-8 offset, and the
    // check of the edited text refuses it
    const char *u8 = "controller:\n  pid:\n    x: {kp: 0.2, ki: 0, kd: 0.35}\n"
                     "    z: {kp: 25, ki: 1, kd: 12}\n    theta: {kp: 18, ki: 0, kd: 1.2}\n"
                     "    phi: {kp: 1, ki: 0, kd: 0.4}\n    l: {kp: 3, ki: 0, kd: 0}\n";
    char u16[2048];
    size_t n = 0;
    u16[n++] = '\xff';
    u16[n++] = '\xfe';
    for (const char *c = u8; *c; c++) {
        u16[n++] = *c;
        u16[n++] = '\0';
    }
    char upath[600];
    snprintf(upath, sizeof upath, "%s/u16.yaml", tmpdir);
    FILE *f = fopen(upath, "wb");
    ENSURE(f != NULL);
    fwrite(u16, 1, n, f);
    fclose(f);
    gains_of(v, g);
    g[LOOP_Z].kd = 13;
    ENSURE(cfg_save_gains(upath, g, err, sizeof err) != 0);
    ENSURE_CONTAINS(err, "not saved");
    size_t got = 0;
    char *back = harness_slurp(upath, &got);
    ENSURE(back != NULL && got == n && memcmp(back, u16, n) == 0);
    free(back);
}

static void test_format_double(void) {
    char buf[40];
    static const double v[] = {0.1,       1.0, 2.5,   0.123456789, 1e-7,  123456789.0,
                               1.0 / 3.0, 1e3, 1.5e3, 1e16,        1e300, -0.0};
    for (size_t k = 0; k < sizeof v / sizeof v[0]; k++) {
        numfmt_double(v[k], buf, sizeof buf);
        ENSURE_NEAR(strtod(buf, NULL), v[k], 0);
    }
    numfmt_double(0.1, buf, sizeof buf);
    ENSURE_STR(buf, "0.1");
    // a whole part in digits, not an exponent
    numfmt_double(1000.0, buf, sizeof buf);
    ENSURE_STR(buf, "1000");
    numfmt_double(-1500.0, buf, sizeof buf);
    ENSURE_STR(buf, "-1500");
    numfmt_double(1e-7, buf, sizeof buf);
    ENSURE_STR(buf, "1e-07");
}

// numbers below the smallest normal double are numbers (strtod's ERANGE marks underflow too);
// beyond the largest they are not
static void test_tiny_numbers(void) {
    Config cfg;
    char err[512] = "";
    ENSURE(load_text("controller:\n  pid:\n    x: {kp: 5e-324, kd: 1e-400}\n", &cfg, err,
                     sizeof err) == 0);
    ENSURE(cfg.sim.gains[LOOP_X].kp == 5e-324);
    ENSURE(cfg.sim.gains[LOOP_X].kd == 0.0);
    cfg_fini(&cfg);
    ENSURE(load_text("controller:\n  pid:\n    x: {kp: 1e999}\n", &cfg, err, sizeof err) != 0);
    ENSURE_CONTAINS(err, "must be a finite number (got '1e999')");

    InputRow *rows = NULL;
    size_t n = 0;
    const char *p = write_file("tiny.csv", "t,T1,T2,T3,T4,u_l\n0,1e-310,1,1,1,0\n");
    ENSURE(inputs_load(p, &rows, &n, err, sizeof err) == 0);
    ENSURE(n == 1 && rows[0].u.u[IN_T1] == 1e-310);
    free(rows);
}

// the shipped config with scenario dir/name laid over it, finished; 0, or -1 (printed)
static int shipped_with(Config *cfg, const char *dir, const char *name) {
    char err[1024] = "", path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    cfg_defaults(cfg);
    int rc = cfg_load(cfg, QT_SOURCE_DIR "/config.yaml", err, sizeof err);
    rc = rc ? rc : cfg_load_scenario(cfg, path, err, sizeof err);
    rc = rc ? rc : cfg_finish(cfg, err, sizeof err);
    if (rc != 0) {
        fprintf(stderr, "  %s\n", err);
    }
    return rc;
}

// paths collapse lexically as a reader writes them, but only where that names the same file
static void test_path_tidy(void) {
    static const char *const cases[][2] = {
        {"./scenarios/../controllers/x.onnx", "controllers/x.onnx"},
        {"a/./b//c/", "a/b/c"},
        {"a/b/../../c", "c"},
        {"a/../..", ".."},
        {"../a/../../b", "../../b"},
        {"/x/../../y", "/y"},
        {"/..", "/"},
        {"./", "."},
        {"a/..", "."},
        {"", ""},
        {"plain.csv", "plain.csv"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char buf[256];
        snprintf(buf, sizeof buf, "%s", cases[i][0]);
        cfg_path_tidy(buf);
        ENSURE_STR(buf, cases[i][1]);
    }
    // the open-loop CSV of a scenario one folder down: shown without the "dir/.."
    char dir[600], link[700], want[700];
    snprintf(dir, sizeof dir, "%s/tidy", tmpdir);
    ENSURE(mkdir(dir, 0777) == 0 || errno == EEXIST);
    write_file("tidy.csv", "t,T1,T2,T3,T4,u_l\n0,4.905,4.905,4.905,4.905,0\n");
    write_file("tidy/tidy.csv", "t,T1,T2,T3,T4,u_l\n0,5,5,5,5,0\n");
    write_file("tidy/s.yaml", "controller:\n  type: open_loop\n  inputs: ../tidy.csv\n");
    Config cfg;
    ENSURE(shipped_with(&cfg, dir, "s.yaml") == 0);
    snprintf(want, sizeof want, "%s/tidy.csv", tmpdir);
    ENSURE_STR(cfg.inputs_path, want);
    cfg_fini(&cfg);
    // through a symlink to a folder, L/.. is the folder above the link's target, not the one
    // holding the link: the path stays as written and reads the file it names
    char deep[800];
    snprintf(deep, sizeof deep, "%s/deep", dir);
    ENSURE(mkdir(deep, 0777) == 0 || errno == EEXIST);
    snprintf(deep, sizeof deep, "%s/deep/sub", dir);
    ENSURE(mkdir(deep, 0777) == 0 || errno == EEXIST);
    snprintf(link, sizeof link, "%s/L", dir);
    unlink(link);
    ENSURE(symlink("deep/sub", link) == 0);
    write_file("tidy/f.csv", "t,T1,T2,T3,T4,u_l\n0,4.905,4.905,4.905,4.905,0\n");
    write_file("tidy/deep/f.csv", "t,T1,T2,T3,T4,u_l\n0,5,5,5,5,0\n");
    write_file("tidy/s2.yaml", "controller:\n  type: open_loop\n  inputs: L/../f.csv\n");
    ENSURE(shipped_with(&cfg, dir, "s2.yaml") == 0);
    snprintf(want, sizeof want, "%s/L/../f.csv", dir);
    ENSURE_STR(cfg.inputs_path, want);
    ENSURE(cfg.sim.nrows == 1 && cfg.rows[0].u.u[0] == 5.0);
    cfg_fini(&cfg);
}

// a value --set takes literally must still be text a YAML file can hold (the effective config
// writes it back), and the message shows the bad byte escaped
static void test_set_plain_utf8(void) {
    Config cfg;
    char err[512] = "";
    cfg_defaults(&cfg);
    ENSURE(cfg_set_plain(&cfg, "render.out_dir=frames/\xc3\xa9t\xc3\xa9", err, sizeof err) == 0);
    ENSURE(cfg_set_plain(&cfg, "render.out_dir=frames\x8c", err, sizeof err) != 0);
    ENSURE_CONTAINS(err, "--set render.out_dir=frames\\x8C: render.out_dir: not valid UTF-8");
    ENSURE(cfg_set_plain(&cfg, "render.out_dir=\xed\xa0\x80", err, sizeof err) != 0); // surrogate
    ENSURE(cfg_set_plain(&cfg, "render.out_dir=\xc0\xaf", err, sizeof err) != 0);     // overlong
    cfg_fini(&cfg);
}

static const TestCase cases[] = {
    {"shipped_config", test_shipped_config},
    {"bad_files", test_bad_files},
    {"directory", test_directory},
    {"partial_file", test_partial_file},
    {"world_and_scenario", test_world_and_scenario},
    {"set", test_set},
    {"set_yaml", test_set_yaml},
    {"set_plain_utf8", test_set_plain_utf8},
    {"tiny_numbers", test_tiny_numbers},
    {"overlays_and_paths", test_overlays_and_paths},
    {"effective", test_effective},
    {"path_tidy", test_path_tidy},
    {"inputs_csv", test_inputs_csv},
    {"open_loop_config", test_open_loop_config},
    {"save_gains", test_save_gains},
    {"save_gains_utf8", test_save_gains_utf8},
    {"save_gains_breaks", test_save_gains_breaks},
    {"save_gains_refused", test_save_gains_refused},
    {"format_double", test_format_double},
    {0},
};

int main(int argc, char **argv) {
    harness_temp_dir(tmpdir, sizeof tmpdir, "config");
    int rc = harness_main(argc, argv, cases);
    harness_remove_tree(tmpdir);
    return rc;
}
