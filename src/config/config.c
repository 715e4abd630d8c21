#include "config.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include <yaml.h>

#include "core/numfmt.h"
#include "inputs.h"
#include "io/outfile.h"
#include "io/yamlq.h"
#include "util.h"

// --- the schema ------------------------------------------------------------------------

typedef enum {
    KT_DOUBLE,
    KT_INT,
    KT_U64,
    KT_BOOL,
    KT_ENUM,
    KT_STRING,
    KT_GROUND, // a height, or none
    KT_STEPS,  // the scenario schedule: a list of steps
    KT_GUSTS,  // a list of gusts
    KT_WORDS,  // a list of words from names, stored as unsigned char, its length at count
    KT_NUMS,   // a list of finite numbers, stored as double, its length at count
    KT_STRS,   // a list of strings, each item char[item] checked by check, its length at count
} KeyType;

// range flags: which bounds apply and whether they are strict
enum { R_GT = 1, R_GE = 2, R_LT = 4, R_LE = 8 };

typedef struct {
    const char *path;
    KeyType type;
    size_t off;               // offset of the value in Config
    unsigned range;           // R_* flags
    double lo, hi;            // bounds
    const char *const *names; // KT_ENUM: accepted words, NULL-terminated, stored as int or bool
    size_t size;  // KT_STRING, KT_ENUM: size of the field; KT_WORDS, KT_NUMS, KT_STRS: items
    size_t count; // KT_WORDS, KT_NUMS, KT_STRS: offset of the int that holds the length
    size_t item;  // KT_STRS: size of one item, with its NUL
    int (*check)(const char *text, char *what, size_t n); // KT_STRS: what is wrong with an item
} Key;

static const char *const tension_names[] = {"exact", "iterate", NULL};
static const char *const winch_names[] = {"first_order", "algebraic", NULL};
static const char *const camera_names[] = {"fixed", "follow", NULL};
static const char *const plot_wind_names[] = {"auto", "on", "off", NULL};
static const char *const tether_names[] = {"taut", "slack", NULL};
static const char *const action_names[] = {"warn", "hold", "abort", NULL};

#define OFF(field) offsetof(Config, field)
#define DBL(p, f, r, lo, hi)                                                                       \
    { p, KT_DOUBLE, OFF(f), r, lo, hi, NULL, 0, 0, 0, NULL }
#define INT(p, f, r, lo, hi)                                                                       \
    { p, KT_INT, OFF(f), r, lo, hi, NULL, 0, 0, 0, NULL }
#define BOOL(p, f)                                                                                 \
    { p, KT_BOOL, OFF(f), 0, 0, 0, NULL, 0, 0, 0, NULL }
#define ENUM(p, f, n)                                                                              \
    { p, KT_ENUM, OFF(f), 0, 0, 0, n, sizeof(((Config *)0)->f), 0, 0, NULL }
#define STR(p, f)                                                                                  \
    { p, KT_STRING, OFF(f), 0, 0, 0, NULL, sizeof(((Config *)0)->f), 0, 0, NULL }
#define U64(p, f)                                                                                  \
    { p, KT_U64, OFF(f), 0, 0, 0, NULL, 0, 0, 0, NULL }
#define WORDS(p, f, cnt, n)                                                                        \
    { p, KT_WORDS, OFF(f), 0, 0, 0, n, NN_IO_MAX, OFF(cnt), 0, NULL }
#define NUMS(p, f, cnt)                                                                            \
    { p, KT_NUMS, OFF(f), 0, 0, 0, NULL, NN_IO_MAX, OFF(cnt), 0, NULL }
#define STRS(p, f, cnt, chk)                                                                       \
    {                                                                                              \
        p, KT_STRS, OFF(f), 0, 0, 0, NULL, sizeof(((Config *)0)->f) / sizeof(((Config *)0)->f[0]), \
            OFF(cnt), sizeof(((Config *)0)->f[0]), chk                                             \
    }
#define SPECIAL(p, t, f)                                                                           \
    { p, t, OFF(f), 0, 0, 0, NULL, 0, 0, 0, NULL }
#define NOISE(name, idx)   DBL("disturbances.noise." name, sim.disturb.noise[idx], R_GE, 0, 0)
#define INITIAL(name, idx) DBL("initial." name, sim.initial.s[idx], 0, 0, 0)
#define PID(loop, idx)                                                                             \
    DBL("controller.pid." loop ".kp", sim.gains[idx].kp, R_GE, 0, 0),                              \
        DBL("controller.pid." loop ".ki", sim.gains[idx].ki, R_GE, 0, 0),                          \
        DBL("controller.pid." loop ".kd", sim.gains[idx].kd, R_GE, 0, 0),                          \
        DBL("controller.pid." loop ".out_min", sim.gains[idx].out_min, 0, 0, 0),                   \
        DBL("controller.pid." loop ".out_max", sim.gains[idx].out_max, 0, 0, 0),                   \
        DBL("controller.pid." loop ".tf", sim.gains[idx].tf, R_GE, 0, 0)
#define SHIELD_GAINS(loop, idx)                                                                    \
    DBL("controller.shield.fallback_gains." loop ".kp", sim.shield.gains[idx].kp, R_GE, 0, 0),     \
        DBL("controller.shield.fallback_gains." loop ".ki", sim.shield.gains[idx].ki, R_GE, 0, 0), \
        DBL("controller.shield.fallback_gains." loop ".kd", sim.shield.gains[idx].kd, R_GE, 0, 0), \
        DBL("controller.shield.fallback_gains." loop ".out_min", sim.shield.gains[idx].out_min, 0, \
            0, 0),                                                                                 \
        DBL("controller.shield.fallback_gains." loop ".out_max", sim.shield.gains[idx].out_max, 0, \
            0, 0),                                                                                 \
        DBL("controller.shield.fallback_gains." loop ".tf", sim.shield.gains[idx].tf, R_GE, 0, 0)

// campaign.vary: what a campaign samples (vary.h), range(a,b) refused
static int campaign_vary_check(const char *text, char *what, size_t n) {
    Vary v;
    return vary_parse(text, &v, true, what, n);
}

static const Key keys[] = {
    DBL("model.m_q", sim.params.m_q, R_GT, 0, 0),
    DBL("model.I_q", sim.params.I_q, R_GT, 0, 0),
    DBL("model.m_p", sim.params.m_p, R_GT, 0, 0),
    DBL("model.g", sim.params.g, R_GE, 0, 0),
    DBL("model.d", sim.params.d, R_GT, 0, 0),
    ENUM("model.tension", sim.params.tension, tension_names),
    INT("model.tension_iterations", sim.params.tension_iterations, R_GE | R_LE, 2, 1000),
    ENUM("winch.model", sim.params.winch, winch_names),
    DBL("winch.omega", sim.params.winch_omega, R_GT, 0, 0),
    DBL("winch.rate_max", sim.params.winch_rate_max, R_GT, 0, 0),
    DBL("winch.length_min", sim.params.length_min, R_GT, 0, 0),
    DBL("winch.length_max", sim.params.length_max, R_GT, 0, 0),
    DBL("rotors.thrust_max", sim.params.thrust_max, R_GT, 0, 0),
    INITIAL("x_q", ST_XQ),
    INITIAL("z_q", ST_ZQ),
    INITIAL("theta", ST_TH),
    INITIAL("xdot_q", ST_XQD),
    INITIAL("zdot_q", ST_ZQD),
    INITIAL("thetadot", ST_THD),
    DBL("initial.l", sim.initial.s[ST_L], R_GT, 0, 0),
    INITIAL("phi", ST_PHI),
    INITIAL("ldot", ST_LD),
    INITIAL("phidot", ST_PHID),
    DBL("reference.x", sim.ref.x, 0, 0, 0),
    DBL("reference.z", sim.ref.z, 0, 0, 0),
    DBL("reference.l", sim.ref.l, R_GT, 0, 0),
    DBL("sim.dt", sim.dt, R_GT | R_LE, 0, 0.05),
    DBL("sim.duration", sim.duration, R_GT | R_LE, 0, 1e7),
    DBL("sim.control_dt", sim.control_dt, R_GT | R_LE, 0, 1.0),
    ENUM("controller.type", sim.controller, ctrl_type_names),
    STR("controller.inputs", inputs),
    STR("controller.nn.model", nn_model),
    WORDS("controller.nn.inputs", sim.nn.in, sim.nn.nin, nn_signal_names),
    NUMS("controller.nn.input_offset", sim.nn.in_offset, nn_count[0]),
    NUMS("controller.nn.input_scale", sim.nn.in_scale, nn_count[1]),
    WORDS("controller.nn.outputs", sim.nn.out, sim.nn.nout, nn_output_names),
    NUMS("controller.nn.output_offset", sim.nn.out_offset, nn_count[2]),
    NUMS("controller.nn.output_scale", sim.nn.out_scale, nn_count[3]),
    DBL("controller.nn.period", sim.nn.period, R_GE, 0, 0),
    PID("x", LOOP_X),
    PID("z", LOOP_Z),
    PID("theta", LOOP_THETA),
    PID("phi", LOOP_PHI),
    PID("l", LOOP_L),
    BOOL("controller.shield.enabled", sim.shield.enabled),
    ENUM("controller.shield.fallback", sim.shield.fallback, shield_fallback_names),
    DBL("controller.shield.horizon", sim.shield.horizon, R_GT | R_LE, 0, 60),
    DBL("controller.shield.margin", sim.shield.margin, R_GT | R_LE, 0, 1),
    DBL("controller.shield.recover", sim.shield.recover, R_GE | R_LE, 0, 600),
    DBL("controller.shield.dt", sim.shield.dt, R_GT | R_LE, 0, 0.05),
    SHIELD_GAINS("x", LOOP_X),
    SHIELD_GAINS("z", LOOP_Z),
    SHIELD_GAINS("theta", LOOP_THETA),
    SHIELD_GAINS("phi", LOOP_PHI),
    SHIELD_GAINS("l", LOOP_L),
    ENUM("world.tether", sim.params.slack, tether_names),
    SPECIAL("world.ground", KT_GROUND, sim.params.ground_z),
    DBL("world.gear", sim.params.gear, R_GE, 0, 0),
    DBL("world.crash_speed", sim.params.crash_speed, R_GT, 0, 0),
    DBL("world.friction", sim.params.friction, R_GE, 0, 0),
    DBL("world.restitution", sim.params.restitution, R_GE | R_LE, 0, 1),
    DBL("world.pad_x", sim.pad_x, 0, 0, 0),
    DBL("world.target_x", sim.target_x, 0, 0, 0),
    DBL("world.hook_mass", sim.hook_mass, R_GT, 0, 0),
    BOOL("model.tension_check", sim.tension_check),
    U64("sim.seed", sim.seed),
    DBL("disturbances.wind.x", sim.disturb.wind[0], 0, 0, 0),
    DBL("disturbances.wind.z", sim.disturb.wind[1], 0, 0, 0),
    SPECIAL("disturbances.gusts", KT_GUSTS, sim.disturb.gusts),
    DBL("disturbances.turbulence.sigma", sim.disturb.turb_sigma, R_GE, 0, 0),
    DBL("disturbances.turbulence.tau", sim.disturb.turb_tau, R_GT, 0, 0),
    DBL("disturbances.drag.quad_linear", sim.params.drag_q_lin, R_GE, 0, 0),
    DBL("disturbances.drag.quad_quadratic", sim.params.drag_q_quad, R_GE, 0, 0),
    DBL("disturbances.drag.payload_linear", sim.params.drag_p_lin, R_GE, 0, 0),
    DBL("disturbances.drag.payload_quadratic", sim.params.drag_p_quad, R_GE, 0, 0),
    DBL("disturbances.rope_damping", sim.params.rope_damping, R_GE, 0, 0),
    NOISE("x_q", ST_XQ),
    NOISE("z_q", ST_ZQ),
    NOISE("theta", ST_TH),
    NOISE("xdot_q", ST_XQD),
    NOISE("zdot_q", ST_ZQD),
    NOISE("thetadot", ST_THD),
    NOISE("l", ST_L),
    NOISE("phi", ST_PHI),
    NOISE("ldot", ST_LD),
    NOISE("phidot", ST_PHID),
    DBL("disturbances.noise.Q", sim.disturb.noise_q, R_GE, 0, 0),
    DBL("disturbances.sensor_delay", sim.disturb.sensor_delay, R_GE | R_LE, 0, 1),
    DBL("disturbances.actuator_delay", sim.disturb.actuator_delay, R_GE | R_LE, 0, 1),
    DBL("disturbances.rotor_tau", sim.params.rotor_tau, R_GE | R_LE, 0, 1),
    DBL("safety.swing_max", sim.safety.swing_max, R_GT, 0, 0),
    DBL("safety.tension_min", sim.safety.tension_min, 0, 0, 0),
    DBL("safety.tension_max", sim.safety.tension_max, R_GT, 0, 0),
    DBL("safety.tilt_max", sim.safety.tilt_max, R_GT, 0, 0),
    DBL("safety.altitude_min", sim.safety.altitude_min, 0, 0, 0),
    DBL("safety.pad_radius", sim.safety.pad_radius, R_GE, 0, 0),
    DBL("safety.touchdown_speed_max", sim.safety.touchdown_speed_max, R_GT, 0, 0),
    DBL("safety.saturation_time_max", sim.safety.saturation_time_max, R_GT, 0, 0),
    ENUM("safety.action", sim.safety.action, action_names),
    STR("scenario.name", scenario_name),
    STR("scenario.description", scenario_text),
    DBL("scenario.touchdown_fraction", sim.scenario.touchdown_fraction, R_GT | R_LT, 0, 1),
    DBL("scenario.touchdown_time", sim.scenario.touchdown_time, R_GE, 0, 0),
    DBL("scenario.touchdown_slack", sim.scenario.touchdown_slack, R_GE, 0, 0),
    SPECIAL("scenario.steps", KT_STEPS, sim.scenario),
    DBL("dashboard.ref_step", dash.ref_step, R_GT, 0, 0),
    DBL("dashboard.rope_step", dash.rope_step, R_GT, 0, 0),
    DBL("dashboard.refresh_hz", dash.refresh_hz, R_GE | R_LE, 1, 240),
    DBL("dashboard.speed", dash.speed, R_GE | R_LE, 0.1, 10),
    BOOL("dashboard.record_session", dash.record_session),
    INT("render.width", render.width, R_GE | R_LE, 16, 8192),
    INT("render.height", render.height, R_GE | R_LE, 16, 8192),
    DBL("render.fps", render.fps, R_GT | R_LE, 0, 1000),
    STR("render.out_dir", render.out_dir),
    INT("render.png_compression", render.png_level, R_GE | R_LE, 0, 9),
    INT("render.antialias", render.msaa, R_GE | R_LE, 0, 16),
    ENUM("render.camera", render.camera, camera_names),
    BOOL("render.hud", render.hud),
    BOOL("render.plot", render.plot),
    ENUM("render.plot_wind", render.plot_wind, plot_wind_names),
    DBL("render.trail", render.trail, R_GE | R_LE, 0, 600),
    DBL("env.reward.x", reward[CFG_REWARD_X], R_GE, 0, 0),
    DBL("env.reward.z", reward[CFG_REWARD_Z], R_GE, 0, 0),
    DBL("env.reward.l", reward[CFG_REWARD_L], R_GE, 0, 0),
    DBL("env.reward.phi", reward[CFG_REWARD_PHI], R_GE, 0, 0),
    DBL("env.reward.effort", reward[CFG_REWARD_EFFORT], R_GE, 0, 0),
    INT("campaign.runs", campaign_runs, R_GE | R_LE, 0, 100000000),
    U64("campaign.seed", campaign_seed),
    STRS("campaign.vary", campaign_vary, campaign_nvary, campaign_vary_check),
};

enum { KEY_COUNT = sizeof keys / sizeof keys[0] };
_Static_assert(KEY_COUNT <= CFG_KEYS_MAX, "raise CFG_KEYS_MAX");

static int key_find(const char *path) {
    for (int i = 0; i < KEY_COUNT; i++) {
        if (strcmp(keys[i].path, path) == 0) {
            return i;
        }
    }
    return -1;
}

// true when path names a section: some key lies below it
static bool is_section(const char *path) {
    size_t n = strlen(path);
    for (int i = 0; i < KEY_COUNT; i++) {
        if (strncmp(keys[i].path, path, n) == 0 && keys[i].path[n] == '.') {
            return true;
        }
    }
    return false;
}

void cfg_defaults(Config *cfg) {
    memset(cfg, 0, sizeof *cfg);
    cfg->sim = simdef_defaults();
    cfg->dash = (DashSettings){.ref_step = 0.5,
                               .rope_step = 0.1,
                               .refresh_hz = 30.0,
                               .speed = 1.0,
                               .record_session = true};
    cfg->render = (RenderSettings){
        .width = 1280,
        .height = 720,
        .fps = 30.0,
        .png_level = 1,
        .msaa = 0,
        .camera = CAM_FIXED,
        .hud = true,
        .plot = true,
        .plot_wind = PLOT_WIND_AUTO,
        .trail = 3.0,
    };
    snprintf(cfg->render.out_dir, sizeof cfg->render.out_dir, "frames");
    cfg->reward[CFG_REWARD_X] = cfg->reward[CFG_REWARD_Z] = cfg->reward[CFG_REWARD_L] = 1.0;
    cfg->reward[CFG_REWARD_PHI] = 1.0;
    cfg->reward[CFG_REWARD_EFFORT] = 0.001;
}

void cfg_fini(Config *cfg) {
    nn_free(cfg->net);
    cfg->net = NULL;
    cfg->sim.nn.net = NULL;
    free(cfg->rows);
    cfg->rows = NULL;
    cfg->sim.rows = NULL;
    cfg->sim.nrows = 0;
}

// --- messages ------------------------------------------------------------------------

// "where: key: " for key k according to where its value came from
// "where: name: " for key k, or a part of it (name: "scenario.steps[2].l")
static void origin_prefix_named(const Config *cfg, int k, const char *name, char *buf, size_t n) {
    const CfgOrigin *o = &cfg->origin[k];
    const char *file = cfg->path[0] ? cfg->path : "config";
    if (o->src == CFG_SRC_FILE && o->file > 0 && o->file < cfg->nfiles) {
        file = cfg->files[o->file];
    }
    switch (o->src) {
    case CFG_SRC_FILE:
        snprintf(buf, n, "%s:%d:%d: %s", file, o->line, o->col, name);
        break;
    case CFG_SRC_SET: {
        char shown[400];
        cfg_show(o->assign, strlen(o->assign), shown, sizeof shown);
        snprintf(buf, n, "--set %s: %s", shown, name);
        break;
    }
    default:
        snprintf(buf, n, "%s: %s (built-in default)", file, name);
        break;
    }
}

static void origin_prefix(const Config *cfg, int k, char *buf, size_t n) {
    origin_prefix_named(cfg, k, keys[k].path, buf, n);
}

__attribute__((format(printf, 5, 6))) static int key_err(const Config *cfg, int k, char *err,
                                                         size_t n, const char *fmt, ...) {
    char where[CFG_PATH_MAX + 160], what[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    if (k < 0) {
        return cfg_errf(err, n, "%s: %s", cfg->path[0] ? cfg->path : "config", what);
    }
    origin_prefix(cfg, k, where, sizeof where);
    return cfg_errf(err, n, "%s: %s", where, what);
}

// an error about field of scenario step k, named as --set names it (scenario.steps[k].field)
__attribute__((format(printf, 6, 7))) static int
step_err(const Config *cfg, int k, const char *field, char *err, size_t n, const char *fmt, ...) {
    char item[64], where[CFG_PATH_MAX + 160], what[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    snprintf(item, sizeof item, "scenario.steps[%d].%s", k, field);
    origin_prefix_named(cfg, key_find("scenario.steps"), item, where, sizeof where);
    return cfg_errf(err, n, "%s: %s", where, what);
}

static size_t edit_distance(const char *a, const char *b) {
    size_t la = strlen(a), lb = strlen(b);
    if (la > 63 || lb > 63) {
        return 99;
    }
    size_t row[64];
    for (size_t j = 0; j <= lb; j++) {
        row[j] = j;
    }
    for (size_t i = 1; i <= la; i++) {
        size_t diag = row[0];
        row[0] = i;
        for (size_t j = 1; j <= lb; j++) {
            size_t up = row[j];
            size_t sub = diag + (a[i - 1] != b[j - 1]);
            size_t best = up + 1 < row[j - 1] + 1 ? up + 1 : row[j - 1] + 1;
            row[j] = sub < best ? sub : best;
            diag = up;
        }
    }
    return row[lb];
}

// the closest known name beside an unknown path, for "did you mean"
static void suggest(const char *path, char *buf, size_t n) {
    buf[0] = '\0';
    const char *dot = strrchr(path, '.');
    size_t plen = dot ? (size_t)(dot - path) + 1 : 0;
    const char *name = path + plen;
    size_t best = 3;
    for (int i = 0; i < KEY_COUNT; i++) {
        const char *kp = keys[i].path;
        if (strncmp(kp, path, plen) != 0) {
            continue;
        }
        // the next component of this key below the same parent
        char comp[64];
        const char *rest = kp + plen;
        size_t cl = strcspn(rest, ".");
        if (cl >= sizeof comp) {
            continue;
        }
        memcpy(comp, rest, cl);
        comp[cl] = '\0';
        size_t dist = edit_distance(name, comp);
        if (dist < best) {
            best = dist;
            snprintf(buf, n, " (did you mean '%.*s%s'?)", (int)plen, path, comp);
        }
    }
}

// --- values ----------------------------------------------------------------------------

static const char *type_word(const Key *k) {
    switch (k->type) {
    case KT_DOUBLE:
        return "a number";
    case KT_INT:
        return "a whole number";
    case KT_BOOL:
        return "true or false";
    case KT_ENUM:
        return "one of the listed words";
    case KT_U64:
        return "a whole number >= 0";
    case KT_GROUND:
        return "a height or none";
    case KT_STEPS:
    case KT_GUSTS:
    case KT_WORDS:
    case KT_NUMS:
    case KT_STRS:
        return "a list";
    default:
        return "a string";
    }
}

static int check_range(const Key *k, double v, char *what, size_t n) {
    // the shortest text that reads back: 1000.0000001 is not shown as 1000
    char got[40], lo[40], hi[40];
    numfmt_double(v, got, sizeof got);
    numfmt_double(k->lo, lo, sizeof lo);
    numfmt_double(k->hi, hi, sizeof hi);
    if ((k->range & R_GT) && !(v > k->lo)) {
        return cfg_errf(what, n, "must be > %s (got %s)", lo, got);
    }
    if ((k->range & R_GE) && !(v >= k->lo)) {
        return cfg_errf(what, n, "must be >= %s (got %s)", lo, got);
    }
    if ((k->range & R_LT) && !(v < k->hi)) {
        return cfg_errf(what, n, "must be < %s (got %s)", hi, got);
    }
    if ((k->range & R_LE) && !(v <= k->hi)) {
        return cfg_errf(what, n, "must be <= %s (got %s)", hi, got);
    }
    return 0;
}

// parse text into key k of cfg; quoted says the scalar was quoted in YAML.
// On error writes what is wrong (without the location) into what.
static int value_set(Config *cfg, const Key *k, const char *text, bool quoted, char *what,
                     size_t n) {
    char *base = (char *)cfg + k->off;
    char shown[96]; // the value as a message shows it: one line, a block scalar's \n escaped
    cfg_show(text, strlen(text), shown, sizeof shown);
    if (text[0] == '\0' && k->type != KT_STRING) {
        return cfg_errf(what, n, "missing value: expected %s", type_word(k));
    }
    switch (k->type) {
    case KT_DOUBLE: {
        double v;
        bool number = cfg_parse_double(text, &v);
        // YAML spells infinity and NaN .inf and .nan; strtod reads inf, nan and 1e999
        const char *bare = text + (text[0] == '-' || text[0] == '+');
        if (!quoted && (strcasecmp(bare, ".inf") == 0 || strcasecmp(bare, ".nan") == 0)) {
            return cfg_errf(what, n, "must be a finite number (got '%s')", shown);
        }
        char *end;
        strtod(text, &end);
        if (quoted || end == text || *end != '\0') {
            return cfg_errf(what, n, "expected a number, got '%s'", shown);
        }
        if (!number) {
            return cfg_errf(what, n, "must be a finite number (got '%s')", shown);
        }
        if (check_range(k, v, what, n) != 0) {
            return -1;
        }
        *(double *)(void *)base = v;
        return 0;
    }
    case KT_INT: {
        char *end;
        errno = 0;
        long v = strtol(text, &end, 10);
        if (quoted || end == text || *end != '\0') {
            return cfg_errf(what, n, "expected a whole number, got '%s'", shown);
        }
        if (errno == ERANGE || v < INT_MIN || v > INT_MAX) {
            return cfg_errf(what, n, "out of range (got '%s')", shown);
        }
        if (check_range(k, (double)v, what, n) != 0) {
            return -1;
        }
        *(int *)(void *)base = (int)v;
        return 0;
    }
    case KT_BOOL: {
        static const char *const yes[] = {"true", "yes", "on"}, *const no[] = {"false", "no",
                                                                               "off"};
        for (int i = 0; i < 3 && !quoted; i++) {
            if (strcasecmp(text, yes[i]) == 0 || strcasecmp(text, no[i]) == 0) {
                *(bool *)(void *)base = strcasecmp(text, yes[i]) == 0;
                return 0;
            }
        }
        return cfg_errf(what, n, "expected true or false, got '%s'", shown);
    }
    case KT_ENUM: {
        char list[160] = "";
        for (int i = 0; k->names[i]; i++) {
            if (strcmp(text, k->names[i]) == 0) {
                if (k->size == sizeof(bool)) {
                    *(bool *)(void *)base = i != 0;
                } else {
                    *(int *)(void *)base = i;
                }
                return 0;
            }
            size_t l = strlen(list);
            snprintf(list + l, sizeof list - l, "%s%s", i ? " | " : "", k->names[i]);
        }
        return cfg_errf(what, n, "expected %s, got '%s'", list, shown);
    }
    case KT_U64: {
        char *end;
        errno = 0;
        unsigned long long v = strtoull(text, &end, 10);
        if (quoted || end == text || *end != '\0' || text[0] == '-' || errno == ERANGE) {
            return cfg_errf(what, n, "expected a whole number >= 0, got '%s'", shown);
        }
        *(uint64_t *)(void *)base = (uint64_t)v;
        return 0;
    }
    case KT_GROUND: {
        // world.ground: a height, or none for no ground at all
        if (!quoted && strcmp(text, "none") == 0) {
            cfg->sim.params.ground = false;
            return 0;
        }
        char *end;
        double v = strtod(text, &end);
        if (quoted || end == text || *end != '\0' || !isfinite(v)) {
            return cfg_errf(what, n, "expected a height [m] or none, got '%s'", shown);
        }
        cfg->sim.params.ground = true;
        cfg->sim.params.ground_z = v;
        return 0;
    }
    case KT_STEPS:
    case KT_GUSTS:
        return cfg_errf(what, n, "is a list: give it in a file");
    case KT_WORDS:
    case KT_NUMS:
    case KT_STRS:
        return cfg_errf(what, n, "is a list: give it as [a, b, ...]");
    case KT_STRING:
        if (strlen(text) >= k->size) {
            return cfg_errf(what, n, "too long (at most %zu characters)", k->size - 1);
        }
        memcpy(base, text, strlen(text) + 1);
        return 0;
    }
    return -1;
}

// --- loading ---------------------------------------------------------------------------

typedef struct {
    Config *cfg;
    yaml_document_t *doc;
    const char *file;
    int file_index;     // index into cfg->files
    const char *assign; // a --set argument being applied (NULL for a file)
    char *err;
    size_t errsz;
    unsigned char step_kw[SCN_STEPS_MAX]; // per scenario step: 1 move, 2 wait, 0 neither
    yaml_mark_t key_mark;                 // the key of the list item's pair being read
} Loader;

__attribute__((format(printf, 4, 5))) static int at(Loader *L, yaml_mark_t m, const char *path,
                                                    const char *fmt, ...) {
    char what[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    if (L->assign) {
        char shown[400];
        cfg_show(L->assign, strlen(L->assign), shown, sizeof shown);
        return cfg_errf(L->err, L->errsz, "--set %s: %s: %s", shown, path, what);
    }
    return cfg_errf(L->err, L->errsz, "%s:%zu:%zu: %s: %s", L->file, m.line + 1, m.column + 1, path,
                    what);
}

static const char *node_kind(const yaml_node_t *n) {
    switch (n->type) {
    case YAML_MAPPING_NODE:
        return "a mapping";
    case YAML_SEQUENCE_NODE:
        return "a list";
    default:
        return "a value";
    }
}

// a key of map given twice: the error for the second
static int dup_check(Loader *L, yaml_node_t *map, yaml_node_pair_t *pr, const char *path) {
    yaml_node_t *kn = yaml_document_get_node(L->doc, pr->key);
    for (yaml_node_pair_t *q = map->data.mapping.pairs.start; q < pr; q++) {
        yaml_node_t *qk = yaml_document_get_node(L->doc, q->key);
        if (qk->type == YAML_SCALAR_NODE && kn->type == YAML_SCALAR_NODE &&
            strcmp((const char *)qk->data.scalar.value, (const char *)kn->data.scalar.value) == 0) {
            return at(L, kn->start_mark, path, "duplicate key (first given on line %zu)",
                      qk->start_mark.line + 1);
        }
    }
    return 0;
}

// a plain scalar that is a finite number
static int node_number(Loader *L, yaml_node_t *n, const char *path, double *v) {
    if (n->type != YAML_SCALAR_NODE || n->data.scalar.style != YAML_PLAIN_SCALAR_STYLE) {
        return at(L, n->start_mark, path, "expected a number, got %s",
                  n->type == YAML_SCALAR_NODE ? "a quoted string" : node_kind(n));
    }
    const char *text = (const char *)n->data.scalar.value;
    char *end;
    *v = strtod(text, &end);
    if (end == text || *end != '\0' || !isfinite(*v)) {
        char shown[96];
        cfg_show(text, strlen(text), shown, sizeof shown);
        return at(L, n->start_mark, path, "expected a finite number, got '%s'", shown);
    }
    return 0;
}

// the items of a list of mappings; each visits its pairs through fn
typedef int (*ItemFn)(Loader *L, void *item, const char *name, yaml_node_t *v, const char *path);

// the pairs of the list item n (a mapping) at ipath into item, each through fn
static int read_item(Loader *L, yaml_node_t *n, const char *ipath, void *item, ItemFn fn) {
    for (yaml_node_pair_t *pr = n->data.mapping.pairs.start; pr < n->data.mapping.pairs.top; pr++) {
        yaml_node_t *kn = yaml_document_get_node(L->doc, pr->key);
        if (kn->type != YAML_SCALAR_NODE) {
            return at(L, kn->start_mark, ipath, "keys must be plain names");
        }
        char kpath[400];
        snprintf(kpath, sizeof kpath, "%s.%s", ipath, (const char *)kn->data.scalar.value);
        L->key_mark = kn->start_mark;
        if (dup_check(L, n, pr, kpath) != 0 ||
            fn(L, item, (const char *)kn->data.scalar.value,
               yaml_document_get_node(L->doc, pr->value), kpath) != 0) {
            return -1;
        }
    }
    return 0;
}

static int parse_list(Loader *L, yaml_node_t *seq, const char *path, int max, void *items,
                      size_t item_size, int *count, ItemFn fn,
                      int (*done)(Loader *, void *, yaml_node_t *, const char *)) {
    *count = 0;
    for (yaml_node_item_t *it = seq->data.sequence.items.start; it < seq->data.sequence.items.top;
         it++) {
        yaml_node_t *n = yaml_document_get_node(L->doc, *it);
        char ipath[300];
        snprintf(ipath, sizeof ipath, "%s[%d]", path, *count);
        if (*count == max) {
            return at(L, n->start_mark, ipath, "too many items (at most %d)", max);
        }
        if (n->type != YAML_MAPPING_NODE) {
            return at(L, n->start_mark, ipath, "expected a mapping, got %s", node_kind(n));
        }
        void *item = (char *)items + (size_t)*count * item_size;
        memset(item, 0, item_size);
        if (read_item(L, n, ipath, item, fn) != 0 || done(L, item, n, ipath) != 0) {
            return -1;
        }
        (*count)++;
    }
    return 0;
}

static int unknown_in(Loader *L, const char *path, const char *known) {
    const char *dot = strrchr(path, '.');
    return at(L, L->key_mark, path, "unknown key '%s' (known: %s)", dot ? dot + 1 : path, known);
}

// disturbances.gusts: [{t, duration, x, z}, ...]
static int gust_item(Loader *L, void *item, const char *name, yaml_node_t *v, const char *path) {
    Gust *g = item;
    double *dst = strcmp(name, "t") == 0          ? &g->t0
                  : strcmp(name, "duration") == 0 ? &g->duration
                  : strcmp(name, "x") == 0        ? &g->vx
                  : strcmp(name, "z") == 0        ? &g->vz
                                                  : NULL;
    if (dst == NULL) {
        return unknown_in(L, path, "t, duration, x, z");
    }
    return node_number(L, v, path, dst);
}

static int gust_done(Loader *L, void *item, yaml_node_t *n, const char *path) {
    Gust *g = item;
    if (!(g->duration > 0.0) || g->t0 < 0.0) {
        return at(L, n->start_mark, path, "a gust needs t >= 0 and duration > 0 [s]");
    }
    return 0;
}

// scenario.steps: [{wait: s} | {move: s, x, z, l, until}, release, set: {loop.gain: v}]
// one gain change "LOOP.GAIN: value" of a step (name at mark km, its value vn); replace says
// an earlier change of the same gain in the step gives way (--set ...set.phi.kd=V)
static int step_gain(Loader *L, ScnStep *st, const char *name, yaml_mark_t km, yaml_node_t *vn,
                     const char *kpath, bool replace) {
    const char *dot = strchr(name, '.');
    int loop = -1, gain = -1;
    for (int l = 0; dot && l < LOOP_COUNT; l++) {
        if (strlen(loop_names[l]) == (size_t)(dot - name) &&
            strncmp(name, loop_names[l], (size_t)(dot - name)) == 0) {
            loop = l;
        }
    }
    for (int k = 0; dot && k < PID_TERM_COUNT; k++) {
        if (strcmp(dot + 1, pid_term_names[k]) == 0) {
            gain = k;
        }
    }
    if (loop < 0 || gain < 0) {
        return at(L, km, kpath,
                  "expected LOOP.GAIN with LOOP x, z, theta, phi or l "
                  "and GAIN kp, ki or kd");
    }
    int slot = st->nset;
    for (int j = 0; replace && j < st->nset; j++) {
        if (st->set[j].loop == (Loop)loop && st->set[j].gain == (PidTerm)gain) {
            slot = j;
        }
    }
    if (slot == SCN_SETS_MAX) {
        return at(L, km, kpath, "too many gain changes in one step (at most %d)", SCN_SETS_MAX);
    }
    double val;
    if (node_number(L, vn, kpath, &val) != 0) {
        return -1;
    }
    if (val < 0.0) {
        return at(L, vn->start_mark, kpath, "must be >= 0 (got %g)", val);
    }
    st->set[slot] = (ScnSet){.loop = (Loop)loop, .gain = (PidTerm)gain, .value = val};
    if (slot == st->nset) {
        st->nset++;
    }
    return 0;
}

static int step_set(Loader *L, ScnStep *st, yaml_node_t *v, const char *path) {
    if (v->type != YAML_MAPPING_NODE) {
        return at(L, v->start_mark, path, "expected a mapping of gains, e.g. {phi.kd: 0}");
    }
    for (yaml_node_pair_t *pr = v->data.mapping.pairs.start; pr < v->data.mapping.pairs.top; pr++) {
        yaml_node_t *kn = yaml_document_get_node(L->doc, pr->key);
        const char *name = kn->type == YAML_SCALAR_NODE ? (const char *)kn->data.scalar.value : "";
        char kpath[400];
        snprintf(kpath, sizeof kpath, "%s.%s", path, name);
        if (dup_check(L, v, pr, kpath) != 0 ||
            step_gain(L, st, name, kn->start_mark, yaml_document_get_node(L->doc, pr->value), kpath,
                      false) != 0) {
            return -1;
        }
    }
    return 0;
}

static int step_item(Loader *L, void *item, const char *name, yaml_node_t *v, const char *path) {
    ScnStep *st = item;
    unsigned char *kw = &L->step_kw[st - L->cfg->sim.scenario.steps];
    static const char *const axes[3] = {"x", "z", "l"};
    for (int i = 0; i < 3; i++) {
        if (strcmp(name, axes[i]) == 0) {
            st->has[i] = true;
            return node_number(L, v, path, &st->target[i]);
        }
    }
    if (strcmp(name, "wait") == 0 || strcmp(name, "move") == 0) {
        if (*kw != 0) {
            return at(L, v->start_mark, path, "a step either waits or moves, not both");
        }
        if (node_number(L, v, path, &st->duration) != 0) {
            return -1;
        }
        if (!(st->duration > 0.0)) {
            return at(L, v->start_mark, path, "must be > 0 [s] (got %g)", st->duration);
        }
        *kw = name[0] == 'm' ? 1 : 2;
        return 0;
    }
    if (strcmp(name, "until") == 0) {
        if (v->type != YAML_SCALAR_NODE ||
            strcmp((const char *)v->data.scalar.value, "touchdown")) {
            return at(L, v->start_mark, path, "expected touchdown");
        }
        st->until = SCN_UNTIL_TOUCHDOWN;
        return 0;
    }
    if (strcmp(name, "release") == 0) {
        const char *t = v->type == YAML_SCALAR_NODE ? (const char *)v->data.scalar.value : "";
        if (strcmp(t, "true") != 0 && strcmp(t, "false") != 0) {
            return at(L, v->start_mark, path, "expected true or false");
        }
        st->release = t[0] == 't';
        return 0;
    }
    if (strcmp(name, "set") == 0) {
        return step_set(L, st, v, path);
    }
    if (strcmp(name, "controller") == 0) {
        const char *t = v->type == YAML_SCALAR_NODE ? (const char *)v->data.scalar.value : "";
        if (strcmp(t, "pid") != 0 && strcmp(t, "nn") != 0) {
            return at(L, v->start_mark, path, "expected pid or nn");
        }
        st->controller = t[0] == 'n' ? SCN_CTRL_NN : SCN_CTRL_PID;
        return 0;
    }
    return unknown_in(L, path, "wait, move, x, z, l, until, release, set, controller");
}

static int step_done(Loader *L, void *item, yaml_node_t *n, const char *path) {
    ScnStep *st = item;
    unsigned char *kw = &L->step_kw[st - L->cfg->sim.scenario.steps];
    bool move = *kw == 1, wait = *kw == 2;
    *kw = 0;
    bool target = st->has[0] || st->has[1] || st->has[2];
    if (target && !move) {
        return at(L, n->start_mark, path, "targets x, z, l need move: SECONDS");
    }
    if (move && !target) {
        return at(L, n->start_mark, path, "move needs a target x, z or l (or use wait)");
    }
    if (!move && !wait && st->nset == 0 && !st->release && st->controller == SCN_CTRL_KEEP) {
        return at(L, n->start_mark, path,
                  "an empty step: give wait, move, release, set or controller");
    }
    if (st->until != SCN_UNTIL_NONE && !move && !wait) {
        return at(L, n->start_mark, path, "until needs a wait or a move to end early");
    }
    return 0;
}

// where key k's value came from: this file's node at m, or the --set being applied
static void set_origin(Loader *L, int k, yaml_mark_t m) {
    if (L->assign) {
        L->cfg->origin[k] = (CfgOrigin){.src = CFG_SRC_SET, .assign = L->assign};
    } else {
        L->cfg->origin[k] = (CfgOrigin){
            .src = CFG_SRC_FILE,
            .file = L->file_index,
            .line = (int)m.line + 1,
            .col = (int)m.column + 1,
        };
    }
}

// the list key k: its items, its size and the functions that read one
typedef struct {
    void *items;
    size_t item_size;
    int *count, max;
    ItemFn fn;
    int (*done)(Loader *, void *, yaml_node_t *, const char *);
} ListKey;

static ListKey list_key(Loader *L, int k) {
    if (keys[k].type == KT_STEPS) {
        Scenario *sc = &L->cfg->sim.scenario;
        return (ListKey){sc->steps,     sizeof sc->steps[0], &sc->nsteps,
                         SCN_STEPS_MAX, step_item,           step_done};
    }
    Disturb *d = &L->cfg->sim.disturb;
    return (ListKey){d->gusts, sizeof d->gusts[0], &d->ngusts, GUSTS_MAX, gust_item, gust_done};
}

static int walk(Loader *L, yaml_node_t *map, const char *prefix);

// a flow or block list of words, numbers or strings into key k (KT_WORDS, KT_NUMS, KT_STRS)
static int read_simple_list(Loader *L, const Key *k, yaml_node_t *seq, const char *path) {
    char *base = (char *)L->cfg + k->off;
    int *count = (int *)(void *)((char *)L->cfg + k->count);
    int n = 0;
    for (yaml_node_item_t *it = seq->data.sequence.items.start; it < seq->data.sequence.items.top;
         it++, n++) {
        yaml_node_t *v = yaml_document_get_node(L->doc, *it);
        char ipath[300];
        snprintf(ipath, sizeof ipath, "%s[%d]", path, n);
        if (n == (int)k->size) {
            return at(L, v->start_mark, ipath, "too many items (at most %zu)", k->size);
        }
        if (k->type == KT_NUMS) {
            if (node_number(L, v, ipath, (double *)(void *)base + n) != 0) {
                return -1;
            }
            continue;
        }
        if (k->type == KT_STRS) {
            if (v->type != YAML_SCALAR_NODE) {
                return at(L, v->start_mark, ipath, "expected a string, got %s", node_kind(v));
            }
            const char *text = (const char *)v->data.scalar.value;
            char what[400];
            if (strlen(text) >= k->item) {
                return at(L, v->start_mark, ipath, "too long (at most %zu characters)",
                          k->item - 1);
            }
            if (k->check(text, what, sizeof what) != 0) {
                return at(L, v->start_mark, ipath, "%s", what);
            }
            memcpy(base + (size_t)n * k->item, text, strlen(text) + 1);
            continue;
        }
        const char *word = v->type == YAML_SCALAR_NODE ? (const char *)v->data.scalar.value : "";
        int found = -1;
        char list[400] = "";
        for (int i = 0; k->names[i] && found < 0; i++) {
            if (strcmp(word, k->names[i]) == 0) {
                found = i;
            }
        }
        for (int i = 0; k->names[i]; i++) {
            size_t l = strlen(list);
            snprintf(list + l, sizeof list - l, "%s%s", i ? " " : "", k->names[i]);
        }
        if (found < 0) {
            char shown[96];
            cfg_show(word, strlen(word), shown, sizeof shown);
            return at(L, v->start_mark, ipath, "unknown name '%s' (known: %s)", shown, list);
        }
        ((unsigned char *)base)[n] = (unsigned char)found;
    }
    *count = n;
    return 0;
}

// the value vn of the key at path (its key's mark km, for an unknown key)
static int walk_value(Loader *L, const char *path, yaml_mark_t km, yaml_node_t *vn) {
    int k = key_find(path);
    if (k >= 0 &&
        (keys[k].type == KT_WORDS || keys[k].type == KT_NUMS || keys[k].type == KT_STRS)) {
        if (vn->type != YAML_SEQUENCE_NODE) {
            if (keys[k].type == KT_STRS && vn->type == YAML_SCALAR_NODE) {
                return at(L, vn->start_mark, path,
                          "expected a list, one item a line (- ITEM) or [\"ITEM\", ...], got "
                          "one string");
            }
            return at(L, vn->start_mark, path, "expected a list [a, b, ...], got %s",
                      node_kind(vn));
        }
        if (read_simple_list(L, &keys[k], vn, path) != 0) {
            return -1;
        }
        set_origin(L, k, vn->start_mark);
    } else if (k >= 0 && (keys[k].type == KT_STEPS || keys[k].type == KT_GUSTS)) {
        if (vn->type != YAML_SEQUENCE_NODE) {
            return at(L, vn->start_mark, path, "expected a list, got %s", node_kind(vn));
        }
        ListKey lk = list_key(L, k);
        if (parse_list(L, vn, path, lk.max, lk.items, lk.item_size, lk.count, lk.fn, lk.done) !=
            0) {
            return -1;
        }
        set_origin(L, k, vn->start_mark);
    } else if (k >= 0) {
        if (vn->type != YAML_SCALAR_NODE) {
            return at(L, vn->start_mark, path, "expected %s, got %s", type_word(&keys[k]),
                      node_kind(vn));
        }
        bool quoted = vn->data.scalar.style != YAML_PLAIN_SCALAR_STYLE;
        const char *text = (const char *)vn->data.scalar.value;
        // a plain null (~ or null) is no value at all
        if (!quoted && (strcmp(text, "~") == 0 || strcmp(text, "null") == 0)) {
            text = "";
        }
        char what[400];
        if (value_set(L->cfg, &keys[k], text, quoted, what, sizeof what) != 0) {
            return at(L, vn->start_mark, path, "%s", what);
        }
        set_origin(L, k, vn->start_mark);
    } else if (is_section(path)) {
        if (vn->type != YAML_MAPPING_NODE) {
            return at(L, vn->start_mark, path, "expected a mapping of keys, got %s", node_kind(vn));
        }
        return walk(L, vn, path);
    } else {
        char hint[128];
        suggest(path, hint, sizeof hint);
        return at(L, km, path, "unknown key%s", hint);
    }
    return 0;
}

static int walk(Loader *L, yaml_node_t *map, const char *prefix) {
    for (yaml_node_pair_t *pr = map->data.mapping.pairs.start; pr < map->data.mapping.pairs.top;
         pr++) {
        yaml_node_t *kn = yaml_document_get_node(L->doc, pr->key);
        yaml_node_t *vn = yaml_document_get_node(L->doc, pr->value);
        if (kn->type != YAML_SCALAR_NODE) {
            return at(L, kn->start_mark, prefix[0] ? prefix : "(top)", "keys must be plain names");
        }
        const char *name = (const char *)kn->data.scalar.value;
        char path[256];
        snprintf(path, sizeof path, "%s%s%s", prefix, prefix[0] ? "." : "", name);
        if (dup_check(L, map, pr, path) != 0 || walk_value(L, path, kn->start_mark, vn) != 0) {
            return -1;
        }
    }
    return 0;
}

// "FILE:LINE:COL" of mark m in the file name; for a --set value ("--set ..." as name),
// "--set ASSIGN: the value at character N"
static const char *mark_at(char *buf, size_t n, const char *name, yaml_mark_t m) {
    if (strncmp(name, "--set ", 6) == 0) {
        snprintf(buf, n, "%s: the value at character %zu", name, m.index + 1);
    } else {
        snprintf(buf, n, "%s:%zu:%zu", name, m.line + 1, m.column + 1);
    }
    return buf;
}

// libyaml's error as one line: where the construct began (its context mark), then where the
// problem was noticed, e.g. "f:10:8: flow sequence started here; f:12:3: expected ']'"
static int syntax_err(const char *path, const yaml_parser_t *p, const char *text, char *err,
                      size_t errsz) {
    const char *problem = p->problem ? p->problem : "malformed YAML";
    if (strncmp(problem, "did not find expected ", 22) == 0) {
        problem += 13; // "expected ..."
    }
    yaml_mark_t m = p->problem_mark;
    if (p->error == YAML_READER_ERROR) {
        // the reader reports a byte offset: count lines and characters up to it
        m = (yaml_mark_t){0};
        for (size_t i = 0; i < p->problem_offset && text[i]; i++) {
            if (text[i] == '\n') {
                m.line++;
                m.column = 0;
            } else if (((unsigned char)text[i] & 0xC0) != 0x80) {
                m.column++;
            }
        }
        char w[CFG_PATH_MAX + 64];
        return cfg_errf(err, errsz, "%s: %s (byte 0x%02X)", mark_at(w, sizeof w, path, m), problem,
                        (unsigned)p->problem_value & 0xFF);
    }
    const char *ctx = p->context;
    yaml_mark_t c = p->context_mark;
    bool elsewhere = ctx && (c.line != m.line || c.column != m.column);
    const char *what = NULL;
    if (elsewhere) {
        static const char *const lead[] = {"while parsing an ", "while parsing a ",
                                           "while scanning an ", "while scanning a "};
        for (size_t i = 0; i < sizeof lead / sizeof lead[0] && what == NULL; i++) {
            if (strncmp(ctx, lead[i], strlen(lead[i])) == 0) {
                what = ctx + strlen(lead[i]);
            }
        }
    }
    if (what) {
        char w1[CFG_PATH_MAX + 64], w2[CFG_PATH_MAX + 64];
        return cfg_errf(err, errsz, "%s: %s started here; %s: %s", mark_at(w1, sizeof w1, path, c),
                        what,
                        strncmp(path, "--set ", 6) == 0
                            ? (snprintf(w2, sizeof w2, "at character %zu", m.index + 1), w2)
                            : mark_at(w2, sizeof w2, path, m),
                        problem);
    }
    char w[CFG_PATH_MAX + 64];
    return cfg_errf(err, errsz, "%s: %s%s%s", mark_at(w, sizeof w, path, m), problem,
                    ctx ? " " : "", ctx ? ctx : "");
}

// what the document loader does not show: a tag (!!str 7 would read as the number 7), a
// NUL inside a scalar (the loader's strings would end there) and a second document. Walks
// the events of the whole stream, so a syntax error anywhere is reported too.
static int check_events(const char *path, const char *text, size_t len, char *err, size_t errsz) {
    yaml_parser_t parser;
    yaml_parser_initialize(&parser);
    yaml_parser_set_input_string(&parser, (const unsigned char *)text, len);
    int rc = 0, docs = 0;
    char w[CFG_PATH_MAX + 64];
    yaml_mark_t second = {0}; // where a second document starts (reported after syntax errors)
    for (bool end = false; !end && rc == 0;) {
        yaml_event_t ev;
        if (!yaml_parser_parse(&parser, &ev)) {
            rc = syntax_err(path, &parser, text, err, errsz);
            break;
        }
        yaml_mark_t m = ev.start_mark;
        const yaml_char_t *tag = NULL;
        switch (ev.type) {
        case YAML_STREAM_END_EVENT:
            end = true;
            break;
        case YAML_DOCUMENT_START_EVENT:
            if (++docs == 2) {
                second = m;
            }
            break;
        case YAML_SCALAR_EVENT:
            tag = ev.data.scalar.tag;
            if (strlen((const char *)ev.data.scalar.value) != ev.data.scalar.length) {
                rc = cfg_errf(err, errsz, "%s: a NUL character (\\0) inside a value",
                              mark_at(w, sizeof w, path, m));
            }
            break;
        case YAML_SEQUENCE_START_EVENT:
            tag = ev.data.sequence_start.tag;
            break;
        case YAML_MAPPING_START_EVENT:
            tag = ev.data.mapping_start.tag;
            break;
        default:
            break;
        }
        if (rc == 0 && tag != NULL) {
            char shown[64];
            cfg_show((const char *)tag, strlen((const char *)tag), shown, sizeof shown);
            rc = cfg_errf(err, errsz,
                          "%s: a YAML tag (%s): tags are not read, write the plain value",
                          mark_at(w, sizeof w, path, m), shown);
        }
        yaml_event_delete(&ev);
    }
    yaml_parser_delete(&parser);
    if (rc == 0 && docs > 1) {
        rc = cfg_errf(err, errsz, "%s: a second YAML document: a config file holds one",
                      mark_at(w, sizeof w, path, second));
    }
    return rc;
}

// parse text, the bytes of the file name, into doc; on a syntax error writes FILE:LINE:COL
static int parse_text(const char *name, const char *text, size_t len, yaml_document_t *doc,
                      char *err, size_t errsz) {
    int rc = check_events(name, text, len, err, errsz);
    if (rc == 0) {
        yaml_parser_t parser;
        yaml_parser_initialize(&parser);
        yaml_parser_set_input_string(&parser, (const unsigned char *)text, len);
        if (!yaml_parser_load(&parser, doc)) {
            rc = syntax_err(name, &parser, text, err, errsz);
        }
        yaml_parser_delete(&parser);
    }
    return rc;
}

// parse a whole YAML file into doc. The file's bytes are left in *textp (free() them) when
// textp is not NULL.
static int parse_file(const char *path, yaml_document_t *doc, char **textp, size_t *lenp, char *err,
                      size_t errsz) {
    size_t len = 0;
    char *text = cfg_read_all(path, &len, err, errsz);
    if (text == NULL) {
        return -1;
    }
    int rc = parse_text(path, text, len, doc, err, errsz);
    if (rc == 0 && textp) {
        *textp = text;
        *lenp = len;
    } else {
        free(text);
    }
    return rc;
}

// read the text of file name over cfg
static int load_text(Config *cfg, const char *name, const char *text, size_t len, int file_index,
                     char *err, size_t errsz) {
    yaml_document_t doc;
    if (parse_text(name, text, len, &doc, err, errsz) != 0) {
        return -1;
    }
    Loader L = {.cfg = cfg,
                .doc = &doc,
                .file = name,
                .file_index = file_index,
                .err = err,
                .errsz = errsz};
    yaml_node_t *root = yaml_document_get_root_node(&doc);
    int rc = 0;
    if (root == NULL) {
        rc = cfg_errf(err, errsz, "%s:1:1: (top): the file is empty", name);
    } else if (root->type != YAML_MAPPING_NODE) {
        rc = at(&L, root->start_mark, "(top)", "expected a mapping of sections, got %s",
                node_kind(root));
    } else {
        rc = walk(&L, root, "");
    }
    yaml_document_delete(&doc);
    return rc;
}

// read path over cfg as file file_index; its bytes go to keep (when not NULL) once it loaded
static int load_into(Config *cfg, const char *path, int file_index, CfgSources *keep, char *err,
                     size_t errsz) {
    size_t len = 0;
    char *text = cfg_read_all(path, &len, err, errsz);
    if (text == NULL) {
        return -1;
    }
    int rc = load_text(cfg, path, text, len, file_index, err, errsz);
    if (rc == 0 && keep != NULL) {
        if (keep->n == CFG_FILES_MAX) {
            free(text);
            return cfg_errf(err, errsz, "%s: too many files (at most %d)", path, CFG_FILES_MAX);
        }
        CfgText *t = &keep->file[keep->n++];
        snprintf(t->path, sizeof t->path, "%s", path); // (file_slot checked its length)
        t->text = text;
        t->len = len;
        return 0;
    }
    free(text);
    return rc;
}

void cfg_sources_free(CfgSources *src) {
    for (int i = 0; i < src->n; i++) {
        free(src->file[i].text);
    }
    memset(src, 0, sizeof *src);
}

// the index path gets among cfg->files as the config file (scenario false) or the next
// scenario file over it; -1 with err when it cannot
static int file_slot(Config *cfg, const char *path, bool scenario, char *err, size_t errsz) {
    if (!scenario) {
        if (strlen(path) >= sizeof cfg->path) {
            return cfg_errf(err, errsz, "%s: path too long", path);
        }
        snprintf(cfg->path, sizeof cfg->path, "%s", path);
        snprintf(cfg->files[0], sizeof cfg->files[0], "%s", path);
        cfg->nfiles = 1;
        return 0;
    }
    if (strlen(path) >= sizeof cfg->scenario_path) {
        return cfg_errf(err, errsz, "%s: path too long", path);
    }
    if (cfg->nfiles == CFG_FILES_MAX) {
        return cfg_errf(err, errsz, "%s: too many scenario files (at most %d)", path,
                        CFG_FILES_MAX - 1);
    }
    if (cfg->nfiles == 0) {
        cfg->nfiles = 1; // no config file read: files[0] stays empty
    }
    snprintf(cfg->scenario_path, sizeof cfg->scenario_path, "%s", path);
    snprintf(cfg->files[cfg->nfiles], sizeof cfg->files[0], "%s", path);
    return cfg->nfiles++;
}

int cfg_load_keep(Config *cfg, const char *path, bool scenario, CfgSources *keep, char *err,
                  size_t errsz) {
    int slot = file_slot(cfg, path, scenario, err, errsz);
    if (slot == 0 && keep != NULL) {
        cfg_sources_free(keep); // a config file starts the list afresh, as it does cfg->files
    }
    return slot < 0 ? -1 : load_into(cfg, path, slot, keep, err, errsz);
}

int cfg_load(Config *cfg, const char *path, char *err, size_t errsz) {
    return cfg_load_keep(cfg, path, false, NULL, err, errsz);
}

int cfg_load_scenario(Config *cfg, const char *path, char *err, size_t errsz) {
    return cfg_load_keep(cfg, path, true, NULL, err, errsz);
}

int cfg_load_text(Config *cfg, const char *path, bool scenario, const char *text, size_t len,
                  char *err, size_t errsz) {
    int slot = file_slot(cfg, path, scenario, err, errsz);
    return slot < 0 ? -1 : load_text(cfg, path, text, len, slot, err, errsz);
}

void cfg_data_dirs(const char *dirs[4]) {
    const char *env = getenv("QUADTETHER_DATA");
    int nd = 0;
    if (env && env[0]) {
        dirs[nd++] = env;
    }
    dirs[nd++] = QT_DATA_DIR;
    dirs[nd++] = QT_SOURCE_DIR;
    dirs[nd] = NULL;
}

int cfg_find_scenario(const Config *cfg, const char *name, const char *const *dirs, char *out,
                      size_t outsz, char *err, size_t errsz) {
    size_t n = strlen(name);
    if (strchr(name, '/') != NULL || (n > 5 && strcmp(name + n - 5, ".yaml") == 0)) {
        snprintf(out, outsz, "%s", name);
        return 0;
    }
    // beside the config file first, then the data folders
    char here[CFG_PATH_MAX];
    const char *slash = strrchr(cfg->path, '/');
    snprintf(here, sizeof here, "%.*s", slash ? (int)(slash - cfg->path) : 1,
             slash ? cfg->path : ".");
    char tried[2048] = "";
    for (int k = -1; k < 0 || (dirs && dirs[k]); k++) {
        const char *dir = k < 0 ? here : dirs[k];
        int w = snprintf(out, outsz, "%s/scenarios/%s.yaml", dir, name);
        if (w > 0 && (size_t)w < outsz && access(out, R_OK) == 0) {
            return 0;
        }
        size_t tl = strlen(tried);
        if (tl < sizeof tried - 420) {
            snprintf(tried + tl, sizeof tried - tl, "%s%.400s/scenarios", tl ? ", " : "", dir);
        }
    }
    return cfg_errf(err, errsz, "--scenario %s: no %s.yaml in %s", name, name, tried);
}

// what a step's keys say it is so far: 1 move, 2 wait, 0 neither (see Loader.step_kw)
static unsigned char step_kind(const ScnStep *st) {
    if (!(st->duration > 0.0)) {
        return 0;
    }
    return st->has[0] || st->has[1] || st->has[2] ? 1 : 2;
}

// --set LIST[index]=VALUE or LIST[index].name=VALUE: replace an item, or one key of it, or add
// one item at the end (index == count); the item is checked whole, as in a file
static int set_item(Loader *L, int k, const char *base, int index, const char *name,
                    yaml_node_t *vn) {
    ListKey lk = list_key(L, k);
    char ipath[300];
    snprintf(ipath, sizeof ipath, "%s[%d]", base, index);
    if (index > *lk.count) {
        return at(L, vn->start_mark, ipath, "no such item: the list has %d (%s[%d] adds one)",
                  *lk.count, base, *lk.count);
    }
    if (index == lk.max) {
        return at(L, vn->start_mark, ipath, "too many items (at most %d)", lk.max);
    }
    void *item = (char *)lk.items + (size_t)index * lk.item_size;
    bool fresh = index == *lk.count || name[0] == '\0';
    if (fresh) {
        memset(item, 0, lk.item_size);
    }
    unsigned char *kw = keys[k].type == KT_STEPS ? &L->step_kw[index] : NULL;
    if (kw) {
        *kw = fresh ? 0 : step_kind(item);
    }
    int rc;
    if (name[0] == '\0') {
        if (vn->type != YAML_MAPPING_NODE) {
            return at(L, vn->start_mark, ipath, "expected a mapping, got %s", node_kind(vn));
        }
        rc = read_item(L, vn, ipath, item, lk.fn);
    } else {
        char kpath[400];
        snprintf(kpath, sizeof kpath, "%s.%s", ipath, name);
        L->key_mark = vn->start_mark;
        if (kw && strncmp(name, "set.", 4) == 0) {
            // one gain change of the step, as messages name it: scenario.steps[N].set.phi.kd
            rc = step_gain(L, item, name + 4, vn->start_mark, vn, kpath, true);
        } else if (strchr(name, '.') != NULL) {
            return at(L, vn->start_mark, kpath, "give one key of the item, e.g. %s.%s=VALUE", ipath,
                      kw ? "move" : "x");
        } else {
            // the key given replaces what the item had for it
            if (kw && (strcmp(name, "wait") == 0 || strcmp(name, "move") == 0)) {
                *kw = 0;
            }
            if (kw && strcmp(name, "set") == 0) {
                ((ScnStep *)item)->nset = 0;
            }
            rc = lk.fn(L, item, name, vn, kpath);
        }
    }
    if (rc != 0 || lk.done(L, item, vn, ipath) != 0) {
        return -1;
    }
    if (index == *lk.count) {
        (*lk.count)++;
    }
    set_origin(L, k, vn->start_mark);
    return 0;
}

int cfg_set_plain(Config *cfg, const char *assign, char *err, size_t errsz) {
    char shown[400]; // the argument on one line, for messages
    cfg_show(assign, strlen(assign), shown, sizeof shown);
    const char *eq = strchr(assign, '=');
    char path[256];
    size_t pl = eq ? (size_t)(eq - assign) : 0;
    if (eq == NULL || pl == 0 || pl >= sizeof path) {
        return cfg_errf(err, errsz, "--set %s: expected key.path=value", shown);
    }
    memcpy(path, assign, pl);
    path[pl] = '\0';
    int k = key_find(path);
    if (k < 0) {
        return cfg_errf(err, errsz, "--set %s: %s: unknown key", shown, path);
    }
    // the value is taken literally, but it must be text a YAML file can hold, so that the
    // effective config (cfg_write_effective) loads back
    if (!cfg_utf8_valid(eq + 1, strlen(eq + 1))) {
        return cfg_errf(err, errsz, "--set %s: %s: not valid UTF-8", shown, path);
    }
    char what[400];
    if (value_set(cfg, &keys[k], eq + 1, false, what, sizeof what) != 0) {
        return cfg_errf(err, errsz, "--set %s: %s: %s", shown, path, what);
    }
    cfg->origin[k] = (CfgOrigin){.src = CFG_SRC_SET, .assign = assign};
    return 0;
}

int cfg_set(Config *cfg, const char *assign, char *err, size_t errsz) {
    char shown[400]; // the argument on one line, for messages
    cfg_show(assign, strlen(assign), shown, sizeof shown);
    const char *eq = strchr(assign, '=');
    if (eq == NULL || eq == assign) {
        return cfg_errf(err, errsz, "--set %s: expected key.path=value", shown);
    }
    char path[256];
    size_t pl = (size_t)(eq - assign);
    if (pl >= sizeof path) {
        return cfg_errf(err, errsz, "--set %s: key too long", shown);
    }
    memcpy(path, assign, pl);
    path[pl] = '\0';

    // LIST[N] or LIST[N].name: an item of a list, named as the loader's messages name it
    int index = -1;
    const char *name = "";
    char *br = strchr(path, '[');
    if (br != NULL) {
        char *end;
        long n = strtol(br + 1, &end, 10);
        if (end == br + 1 || *end != ']' || n < 0 || n > INT_MAX || (end[1] && end[1] != '.') ||
            !isdigit((unsigned char)br[1])) {
            return cfg_errf(err, errsz, "--set %s: %s: expected LIST[N] or LIST[N].key", shown,
                            path);
        }
        index = (int)n;
        name = end[1] ? end + 2 : "";
        *br = '\0';
    }
    int k = key_find(path);
    if (br != NULL && k >= 0 &&
        (keys[k].type == KT_WORDS || keys[k].type == KT_NUMS || keys[k].type == KT_STRS)) {
        return cfg_errf(err, errsz, "--set %s: %s: give the whole list, e.g. %s=[a, b]", shown,
                        path, path);
    }
    if (br != NULL && (k < 0 || (keys[k].type != KT_STEPS && keys[k].type != KT_GUSTS))) {
        return cfg_errf(err, errsz, "--set %s: %s: not a list, so [N] does not apply", shown, path);
    }
    if (k < 0 && !is_section(path)) {
        char hint[128];
        suggest(path, hint, sizeof hint);
        return cfg_errf(err, errsz, "--set %s: %s: unknown key%s", shown, path, hint);
    }

    // the value is YAML, as after "key: " in a file: a scalar, a [list] or a {mapping}
    const char *value = eq + 1;
    char where[CFG_PATH_MAX + 64];
    snprintf(where, sizeof where, "--set %s", shown);
    yaml_document_t doc;
    if (parse_text(where, value, strlen(value), &doc, err, errsz) != 0) {
        return -1;
    }
    Loader L = {
        .cfg = cfg, .doc = &doc, .file = where, .assign = assign, .err = err, .errsz = errsz};
    yaml_node_t *root = yaml_document_get_root_node(&doc);
    int rc;
    if (root == NULL) {
        // nothing after '=': an empty string, or a missing value
        char what[400];
        rc = k >= 0 && value_set(cfg, &keys[k], "", false, what, sizeof what) == 0
                 ? 0
                 : cfg_errf(err, errsz, "--set %s: %s: %s", shown, path,
                            k >= 0 ? what : "missing value: expected a mapping of keys");
        if (rc == 0) {
            cfg->origin[k] = (CfgOrigin){.src = CFG_SRC_SET, .assign = assign};
        }
    } else if (k < 0 && root->type != YAML_MAPPING_NODE) {
        // name one of its keys rather than the section itself
        const char *first = NULL;
        size_t pl2 = strlen(path);
        for (int i = 0; i < KEY_COUNT && first == NULL; i++) {
            if (strncmp(keys[i].path, path, pl2) == 0 && keys[i].path[pl2] == '.') {
                first = keys[i].path;
            }
        }
        char hint[128] = "";
        if (first != NULL) {
            snprintf(hint, sizeof hint, " (set one of its keys, such as %s)", first);
        } else {
            suggest(path, hint, sizeof hint);
        }
        rc = cfg_errf(err, errsz, "--set %s: %s: is a section, not a key%s", shown, path, hint);
    } else if (br != NULL) {
        rc = set_item(&L, k, path, index, name, root);
    } else {
        rc = walk_value(&L, path, root->start_mark, root);
    }
    yaml_document_delete(&doc);
    return rc;
}

bool cfg_key_numeric(const char *path) {
    char base[256];
    const char *br = strchr(path, '[');
    size_t n = br ? (size_t)(br - path) : strlen(path);
    if (n >= sizeof base) {
        return false;
    }
    memcpy(base, path, n);
    base[n] = '\0';
    int k = key_find(base);
    if (k < 0) {
        return false;
    }
    if (br == NULL) {
        return keys[k].type == KT_DOUBLE || keys[k].type == KT_INT;
    }
    // LIST[N].name, a number of an item
    char *end;
    long index = strtol(br + 1, &end, 10);
    if (end == br + 1 || !isdigit((unsigned char)br[1]) || index < 0 || *end != ']' ||
        end[1] != '.') {
        return false;
    }
    static const char *const gust[] = {"t", "duration", "x", "z", NULL};
    static const char *const step[] = {"x", "z", "l", "wait", "move", NULL};
    const char *const *names = keys[k].type == KT_GUSTS   ? gust
                               : keys[k].type == KT_STEPS ? step
                                                          : NULL;
    for (int i = 0; names && names[i]; i++) {
        if (strcmp(end + 2, names[i]) == 0) {
            return true;
        }
    }
    // a gain a step sets: scenario.steps[N].set.phi.kd
    return names == step && strncmp(end + 2, "set.", 4) == 0;
}

// --- checks across keys ------------------------------------------------------------------

// the schema index of a key named in the checks below; -1 (reported by key_err as a message
// without a location, never a crash) if a name here ever drifts from the table
static int K(const char *path) {
    return key_find(path);
}

// the key still holds its built-in default
static bool from_default(const Config *cfg, const char *path) {
    int k = key_find(path);
    return k < 0 || cfg->origin[k].src == CFG_SRC_DEFAULT;
}

bool cfg_key_given(const Config *cfg, const char *path) {
    return !from_default(cfg, path);
}

void cfg_key_where(const Config *cfg, const char *path, char *buf, size_t n) {
    int k = key_find(path);
    if (k < 0) {
        snprintf(buf, n, "%s", path);
        return;
    }
    origin_prefix(cfg, k, buf, n);
}

// a path value of key k relative to the folder of the file that set it; a --set path to the
// working folder; collapsed lexically (scenarios/../controllers/x.onnx: controllers/x.onnx)
// when that names the same file, so the outputs show the path a reader would write. Returns
// what snprintf returns.
static int path_where(const Config *cfg, int k, const char *value, char *out, size_t n) {
    const CfgOrigin *o = k >= 0 ? &cfg->origin[k] : NULL;
    const char *file =
        o && o->src == CFG_SRC_FILE && o->file < cfg->nfiles ? cfg->files[o->file] : "";
    const char *slash = strrchr(file, '/');
    int w = value[0] == '/' || slash == NULL
                ? snprintf(out, n, "%s", value)
                : snprintf(out, n, "%.*s/%s", (int)(slash - file), file, value);
    char tidy[CFG_PATH_MAX];
    if (w > 0 && (size_t)w < n && (size_t)w < sizeof tidy) {
        memcpy(tidy, out, (size_t)w + 1);
        cfg_path_tidy(tidy);
        if (strcmp(tidy, out) != 0 && cfg_same_file(out, tidy)) {
            w = snprintf(out, n, "%s", tidy);
        }
    }
    return w;
}

static int inputs_where(const Config *cfg, char *out, size_t n) {
    return path_where(cfg, K("controller.inputs"), cfg->inputs, out, n);
}

static int resolve_inputs(Config *cfg, char *err, size_t errsz) {
    if (cfg->inputs_path[0]) {
        return 0; // set by the caller (a command-line path)
    }
    if (cfg->inputs[0] == '\0') {
        return key_err(cfg, K("controller.inputs"), err, errsz,
                       "controller.type is open_loop but no CSV of commands is given");
    }
    int w = inputs_where(cfg, cfg->inputs_path, sizeof cfg->inputs_path);
    if (w < 0 || (size_t)w >= sizeof cfg->inputs_path) {
        return key_err(cfg, K("controller.inputs"), err, errsz, "path too long");
    }
    return 0;
}

// --- what controllers read from files -----------------------------------------------------

// open loop: the CSV of commands
static bool needs_rows(const Config *cfg) {
    return cfg->sim.controller == CTRL_OPEN_LOOP;
}

static int load_rows(Config *cfg, char *err, size_t errsz) {
    if (resolve_inputs(cfg, err, errsz) != 0) {
        return -1;
    }
    size_t n = 0;
    if (inputs_load(cfg->inputs_path, &cfg->rows, &n, err, errsz) != 0) {
        return -1;
    }
    cfg->sim.rows = cfg->rows;
    cfg->sim.nrows = n;
    return 0;
}

// the first scenario step that hands the controls over, or -1
static int step_switching(const Config *cfg) {
    for (int k = 0; k < cfg->sim.scenario.nsteps; k++) {
        if (cfg->sim.scenario.steps[k].controller != SCN_CTRL_KEEP) {
            return k;
        }
    }
    return -1;
}

// a network: named, or wanted by controller.type or a scenario step
static bool needs_network(const Config *cfg) {
    return cfg->nn_model[0] != '\0' || cfg->sim.controller == CTRL_NN || step_switching(cfg) >= 0;
}

// one list of offsets or scales (index w of nn_count) for n signals: the default when not
// given, else exactly n values; scales must not be 0
static int nn_list(Config *cfg, int w, const char *key, double *v, int n, double dflt,
                   const char *against, char *err, size_t errsz) {
    int given = cfg->nn_count[w];
    if (given == 0) {
        for (int i = 0; i < n; i++) {
            v[i] = dflt;
        }
        return 0;
    }
    if (given != n) {
        return key_err(cfg, K(key), err, errsz, "lists %d values, %s lists %d", given, against, n);
    }
    for (int i = 0; dflt != 0.0 && i < n; i++) {
        if (v[i] == 0.0) {
            return key_err(cfg, K(key), err, errsz, "item %d is 0: a scale must not be 0", i);
        }
    }
    return 0;
}

int cfg_nn_wiring(Config *cfg, char *err, size_t errsz) {
    SimDef *d = &cfg->sim;
    NnSpec *nn = &d->nn;
    if (nn->nin == 0) {
        return key_err(cfg, K("controller.nn.inputs"), err, errsz,
                       "missing: list the signals the network reads");
    }
    if (nn->nout == 0) {
        return key_err(cfg, K("controller.nn.outputs"), err, errsz,
                       "missing: list the commands the network gives");
    }
    unsigned flown;
    char why[200];
    if (nn_outputs_check(nn->out, nn->nout, &flown, why, sizeof why) != 0) {
        return key_err(cfg, K("controller.nn.outputs"), err, errsz, "%s", why);
    }
    if (nn_list(cfg, 0, "controller.nn.input_offset", nn->in_offset, nn->nin, 0.0,
                "controller.nn.inputs", err, errsz) != 0 ||
        nn_list(cfg, 1, "controller.nn.input_scale", nn->in_scale, nn->nin, 1.0,
                "controller.nn.inputs", err, errsz) != 0 ||
        nn_list(cfg, 2, "controller.nn.output_offset", nn->out_offset, nn->nout, 0.0,
                "controller.nn.outputs", err, errsz) != 0 ||
        nn_list(cfg, 3, "controller.nn.output_scale", nn->out_scale, nn->nout, 1.0,
                "controller.nn.outputs", err, errsz) != 0) {
        return -1;
    }
    if (nn->period != 0.0) {
        double every = nn->period / d->control_dt;
        if (every < 1.0 - 1e-9 || fabs(every - round(every)) > 1e-6) {
            return key_err(cfg, K("controller.nn.period"), err, errsz,
                           "must be a whole multiple of sim.control_dt (%g s), got %g s",
                           d->control_dt, nn->period);
        }
    }
    return 0;
}

static int load_network(Config *cfg, char *err, size_t errsz) {
    SimDef *d = &cfg->sim;
    NnSpec *nn = &d->nn;
    int sw = step_switching(cfg);
    if (cfg->nn_model[0] == '\0') {
        if (d->controller == CTRL_NN) {
            return key_err(cfg, K("controller.nn.model"), err, errsz,
                           "controller.type is nn but no network file is given");
        }
        return step_err(cfg, sw, "controller", err, errsz,
                        "hands over to a network, but controller.nn.model names none");
    }
    if (d->controller == CTRL_OPEN_LOOP) {
        return key_err(cfg, K("controller.type"), err, errsz,
                       "open_loop cannot fly with a network (controller.nn.model is set): "
                       "use pid or nn");
    }
    if (cfg_nn_wiring(cfg, err, errsz) != 0) {
        return -1;
    }
    if (cfg->nn_model_path[0] == '\0') {
        int w = path_where(cfg, K("controller.nn.model"), cfg->nn_model, cfg->nn_model_path,
                           sizeof cfg->nn_model_path);
        if (w < 0 || (size_t)w >= sizeof cfg->nn_model_path) {
            cfg->nn_model_path[0] = '\0';
            return key_err(cfg, K("controller.nn.model"), err, errsz, "path too long");
        }
    }
#if defined(QT_HAVE_NN)
    nn_free(cfg->net);
    cfg->net = nn_load(cfg->nn_model_path, &cfg->nn_info, err, errsz);
    if (cfg->net == NULL) {
        return -1;
    }
#else
    return key_err(cfg, K("controller.nn.model"), err, errsz,
                   "this build reads no network files (it was built without protobuf-c, "
                   "protoc-c, libonnx-dev and nettle-dev, or with -Dnn=disabled)");
#endif
    if (cfg->net->n_in != nn->nin || cfg->net->n_out != nn->nout) {
        bool in = cfg->net->n_in != nn->nin;
        return cfg_errf(err, errsz, "%s: network has %d %s, controller.nn.%s lists %d",
                        cfg->nn_model_path, in ? cfg->net->n_in : cfg->net->n_out,
                        in ? "inputs" : "outputs", in ? "inputs" : "outputs",
                        in ? nn->nin : nn->nout);
    }
    nn->net = cfg->net;
    return 0;
}

// what a controller reads from files before a run, one row per kind of data: whether this
// config needs it, and how to load it
static const struct {
    bool (*needed)(const Config *cfg);
    int (*load)(Config *cfg, char *err, size_t errsz);
} ctrl_data[] = {
    {needs_network, load_network},
    {needs_rows, load_rows},
};

// controller.shield: the fallback's gains not given are the cascade's (controller.pid), and
// follow the gains in force during the run (ShieldDef.own), each pair of limits in order, and
// the look-ahead's step fits the controller period
static int shield_finish(Config *cfg, char *err, size_t errsz) {
    SimDef *d = &cfg->sim;
    static const char *const field[SHIELD_GAIN_FIELDS] = {"kp",      "ki",      "kd",
                                                          "out_min", "out_max", "tf"};
    for (int l = 0; l < LOOP_COUNT; l++) {
        d->shield.own[l] = 0;
        for (int f = 0; f < SHIELD_GAIN_FIELDS; f++) {
            char path[80];
            snprintf(path, sizeof path, "controller.shield.fallback_gains.%s.%s", loop_names[l],
                     field[f]);
            size_t at = shield_gain_field[f];
            if (from_default(cfg, path)) {
                memcpy((char *)&d->shield.gains[l] + at, (const char *)&d->gains[l] + at,
                       sizeof(double));
            } else {
                d->shield.own[l] |= 1u << f;
            }
        }
        if (!(d->shield.gains[l].out_min < d->shield.gains[l].out_max)) {
            char path[80];
            snprintf(path, sizeof path, "controller.shield.fallback_gains.%s.out_max",
                     loop_names[l]);
            return key_err(cfg, K(path), err, errsz, "must be greater than out_min (%g), got %g",
                           d->shield.gains[l].out_min, d->shield.gains[l].out_max);
        }
    }
    char why[200];
    if (d->shield.enabled && shield_step_check(d->shield.dt, d->control_dt, why, sizeof why)) {
        return key_err(cfg, K("controller.shield.dt"), err, errsz,
                       "%g s does not fit sim.control_dt (%g s): one must be a whole multiple of "
                       "the other",
                       d->shield.dt, d->control_dt);
    }
    if (d->shield.enabled && d->shield.horizon < d->shield.dt) {
        return key_err(cfg, K("controller.shield.horizon"), err, errsz,
                       "%g s is shorter than one step of controller.shield.dt (%g s)",
                       d->shield.horizon, d->shield.dt);
    }
    return 0;
}

int cfg_finish(Config *cfg, char *err, size_t errsz) {
    SimDef *d = &cfg->sim;
    Params *p = &d->params;

    // the rope starts at its reference length, and the controller runs every step, unless
    // the file says otherwise
    if (from_default(cfg, "initial.l")) {
        d->initial.s[ST_L] = d->ref.l;
    }
    if (from_default(cfg, "sim.control_dt")) {
        d->control_dt = d->dt;
    }
    // a campaign's seed is sim.seed unless given (so the effective config writes the one used)
    if (from_default(cfg, "campaign.seed")) {
        cfg->campaign_seed = d->seed;
    }
    if (!(p->length_min < p->length_max)) {
        return key_err(cfg, K("winch.length_max"), err, errsz,
                       "must be greater than winch.length_min (%g m), got %g m", p->length_min,
                       p->length_max);
    }
    double l0 = d->initial.s[ST_L];
    if (l0 < p->length_min || l0 > p->length_max) {
        int k = from_default(cfg, "initial.l") ? K("reference.l") : K("initial.l");
        return key_err(cfg, k, err, errsz,
                       "initial rope length %g m is outside [winch.length_min, winch.length_max] "
                       "= [%g, %g] m",
                       l0, p->length_min, p->length_max);
    }
    if (d->ref.l < p->length_min || d->ref.l > p->length_max) {
        return key_err(cfg, K("reference.l"), err, errsz,
                       "%g m is outside [winch.length_min, winch.length_max] = [%g, %g] m",
                       d->ref.l, p->length_min, p->length_max);
    }

    // RK4 with a step this large no longer resolves the fastest motions of the model
    if (d->dt * p->winch_omega > 1.0) {
        return key_err(cfg, K("sim.dt"), err, errsz,
                       "%g s is too large for winch.omega = %g 1/s (need dt * omega <= 1)", d->dt,
                       p->winch_omega);
    }
    double geff = p->g * (1.0 + p->m_p / p->m_q);
    double period = 2.0 * QT_PI * sqrt(p->length_min / fmax(geff, 1e-9));
    if (d->dt > period / 20.0) {
        return key_err(cfg, K("sim.dt"), err, errsz,
                       "%g s is too large: the shortest swing period (rope at length_min) is "
                       "%.3g s, need dt <= period/20",
                       d->dt, period);
    }
    double ratio = d->control_dt / d->dt;
    if (d->control_dt < d->dt || fabs(ratio - round(ratio)) > 1e-6) {
        return key_err(cfg, K("sim.control_dt"), err, errsz,
                       "must be a whole multiple of sim.dt (%g s), got %g s", d->dt, d->control_dt);
    }
    if (d->duration < d->dt) {
        return key_err(cfg, K("sim.duration"), err, errsz, "shorter than one step (sim.dt = %g s)",
                       d->dt);
    }
    // step counts a run can hold: beyond CFG_STEPS_MAX (far below what a long counts) the
    // run would silently do nothing
    double steps = d->duration / d->dt;
    if (!(steps <= CFG_STEPS_MAX)) {
        char a[40], b[40];
        numfmt_double(d->duration, a, sizeof a);
        numfmt_double(d->dt, b, sizeof b);
        return key_err(cfg, from_default(cfg, "sim.dt") ? K("sim.duration") : K("sim.dt"), err,
                       errsz,
                       "sim.duration / sim.dt = %s s / %s s is %.3g steps; a run takes at most "
                       "%.0e",
                       a, b, steps, CFG_STEPS_MAX);
    }
    if (!(ratio <= CFG_STEPS_MAX)) {
        return key_err(cfg, K("sim.control_dt"), err, errsz,
                       "is %.3g steps of sim.dt; at most %.0e", ratio, CFG_STEPS_MAX);
    }
    for (int l = 0; l < LOOP_COUNT; l++) {
        if (!(d->gains[l].out_min < d->gains[l].out_max)) {
            char path[64];
            snprintf(path, sizeof path, "controller.pid.%s.out_max", loop_names[l]);
            return key_err(cfg, K(path), err, errsz, "must be greater than out_min (%g), got %g",
                           d->gains[l].out_min, d->gains[l].out_max);
        }
    }
    if (shield_finish(cfg, err, errsz) != 0) {
        return -1;
    }
    // the world: a ground needs a rope that can go slack, and nothing may start below it
    if (p->ground) {
        if (!p->slack) {
            return key_err(cfg, K("world.tether"), err, errsz,
                           "a ground (world.ground) needs tether: slack, so the payload can rest "
                           "on it");
        }
        double pz = d->initial.s[ST_ZQ] - d->initial.s[ST_L] * cos(d->initial.s[ST_PHI]);
        if (d->initial.s[ST_ZQ] < p->ground_z + p->gear - 1e-9) {
            return key_err(cfg, K("initial.z_q"), err, errsz,
                           "the drone starts below its landing height (world.ground + world.gear "
                           "= %g m)",
                           p->ground_z + p->gear);
        }
        if (pz < p->ground_z - 1e-9) {
            return key_err(cfg, K("initial.z_q"), err, errsz,
                           "the payload starts at z = %g m, below the ground at %g m", pz,
                           p->ground_z);
        }
    }
    if (d->disturb.sensor_delay / d->dt >= SIM_DELAY_MAX - 1 ||
        d->disturb.actuator_delay / d->dt >= SIM_DELAY_MAX - 1) {
        int k = d->disturb.sensor_delay >= d->disturb.actuator_delay
                    ? K("disturbances.sensor_delay")
                    : K("disturbances.actuator_delay");
        return key_err(cfg, k, err, errsz, "at most %d steps of sim.dt", SIM_DELAY_MAX - 2);
    }
    for (int k = 0; k < d->scenario.nsteps; k++) {
        const ScnStep *st = &d->scenario.steps[k];
        if (st->has[2] && (st->target[2] < p->length_min || st->target[2] > p->length_max)) {
            return step_err(cfg, k, "l", err, errsz,
                            "rope target %g m is outside [winch.length_min, winch.length_max] "
                            "= [%g, %g] m",
                            st->target[2], p->length_min, p->length_max);
        }
    }
    if (cfg->render.width % 2 || cfg->render.height % 2) {
        int k = cfg->render.width % 2 ? K("render.width") : K("render.height");
        return key_err(cfg, k, err, errsz, "must be even (video encoders need even sizes)");
    }
    if (cfg->render.msaa != 0 && cfg->render.msaa != 2 && cfg->render.msaa != 4 &&
        cfg->render.msaa != 8 && cfg->render.msaa != 16) {
        return key_err(cfg, K("render.antialias"), err, errsz,
                       "expected 0 (analytic edges only), 2, 4, 8 or 16 samples, got %d",
                       cfg->render.msaa);
    }
    if (cfg->render.out_dir[0] == '\0') {
        return key_err(cfg, K("render.out_dir"), err, errsz,
                       "missing value: expected a folder for the frames");
    }

    for (size_t i = 0; i < sizeof ctrl_data / sizeof ctrl_data[0]; i++) {
        if (ctrl_data[i].needed(cfg) && ctrl_data[i].load(cfg, err, errsz) != 0) {
            return -1;
        }
    }
    return 0;
}

// --- saving gains in place -------------------------------------------------------------

// byte offset of libyaml's character index in UTF-8 text: every break (LF, CR, CRLF, NEL, LS,
// PS) and every other character counts one per character, a leading BOM not at all
static size_t byte_offset(const char *text, size_t len, size_t index) {
    size_t i = len >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0 ? 3 : 0;
    for (size_t c = 0; c < index && i < len; c++) {
        i++;
        while (i < len && ((unsigned char)text[i] & 0xC0) == 0x80) {
            i++; // continuation bytes of a UTF-8 character
        }
    }
    return i;
}

// how many times each node of doc is used: more than once means an alias shares it
static int *node_uses(yaml_document_t *doc) {
    size_t count = (size_t)(doc->nodes.top - doc->nodes.start);
    int *uses = calloc(count + 1, sizeof *uses);
    if (uses == NULL) {
        return NULL;
    }
    for (yaml_node_t *n = doc->nodes.start; n < doc->nodes.top; n++) {
        if (n->type == YAML_MAPPING_NODE) {
            for (yaml_node_pair_t *pr = n->data.mapping.pairs.start; pr < n->data.mapping.pairs.top;
                 pr++) {
                uses[pr->key]++;
                uses[pr->value]++;
            }
        } else if (n->type == YAML_SEQUENCE_NODE) {
            for (yaml_node_item_t *it = n->data.sequence.items.start;
                 it < n->data.sequence.items.top; it++) {
                uses[*it]++;
            }
        }
    }
    return uses;
}

// the document's node id of n
static int node_id(yaml_document_t *doc, const yaml_node_t *n) {
    return (int)(n - doc->nodes.start) + 1;
}

static yaml_node_t *map_get(yaml_document_t *doc, yaml_node_t *map, const char *name) {
    if (map == NULL || map->type != YAML_MAPPING_NODE) {
        return NULL;
    }
    for (yaml_node_pair_t *pr = map->data.mapping.pairs.start; pr < map->data.mapping.pairs.top;
         pr++) {
        yaml_node_t *kn = yaml_document_get_node(doc, pr->key);
        if (kn->type == YAML_SCALAR_NODE &&
            strcmp((const char *)kn->data.scalar.value, name) == 0) {
            return yaml_document_get_node(doc, pr->value);
        }
    }
    return NULL;
}

typedef struct {
    size_t start, end; // byte range of the scalar
    char text[40];
} Patch;

static int patch_cmp(const void *a, const void *b) {
    const Patch *x = a, *y = b;
    return x->start < y->start ? -1 : x->start > y->start;
}

// write data to path through io: a temporary file beside the file (a symlink's target), with
// its mode and owner, fsync'd and renamed over it. A read-only file is refused and left as it is.
static int write_atomic(const char *path, const char *data, size_t len, char *err, size_t errsz) {
    IoOut out;
    int rc = io_out_open(&out, path, IO_OUT_SYNC, err, errsz);
    if (rc == IO_READONLY) {
        return cfg_errf(err, errsz, "%s: read-only, gains not saved", path);
    }
    if (rc != 0) {
        return -1;
    }
    fwrite(data, 1, len, out.f);
    io_out_failed(&out);
    return io_out_commit(&out, err, errsz);
}

// true when a and b hold the same value for schema key k
static bool key_equal(const Config *a, const Config *b, const Key *k) {
    const char *x = (const char *)a + k->off, *y = (const char *)b + k->off;
    switch (k->type) {
    case KT_DOUBLE:
        return memcmp(x, y, sizeof(double)) == 0;
    case KT_INT:
        return *(const int *)(const void *)x == *(const int *)(const void *)y;
    case KT_U64:
        return *(const uint64_t *)(const void *)x == *(const uint64_t *)(const void *)y;
    case KT_BOOL:
        return *(const bool *)(const void *)x == *(const bool *)(const void *)y;
    case KT_ENUM:
        return k->size == sizeof(bool)
                   ? *(const bool *)(const void *)x == *(const bool *)(const void *)y
                   : *(const int *)(const void *)x == *(const int *)(const void *)y;
    case KT_STRING:
        return strcmp(x, y) == 0;
    case KT_GROUND:
        return a->sim.params.ground == b->sim.params.ground &&
               (!a->sim.params.ground || a->sim.params.ground_z == b->sim.params.ground_z);
    case KT_STEPS:
        return a->sim.scenario.nsteps == b->sim.scenario.nsteps &&
               memcmp(a->sim.scenario.steps, b->sim.scenario.steps,
                      (size_t)a->sim.scenario.nsteps * sizeof a->sim.scenario.steps[0]) == 0;
    case KT_WORDS:
    case KT_NUMS: {
        int na = *(const int *)(const void *)((const char *)a + k->count);
        int nb = *(const int *)(const void *)((const char *)b + k->count);
        size_t item = k->type == KT_WORDS ? 1 : sizeof(double);
        return na == nb && memcmp(x, y, (size_t)na * item) == 0;
    }
    case KT_STRS: {
        int na = *(const int *)(const void *)((const char *)a + k->count);
        int nb = *(const int *)(const void *)((const char *)b + k->count);
        for (int i = 0; i < na && na == nb; i++) {
            if (strcmp(x + (size_t)i * k->item, y + (size_t)i * k->item) != 0) {
                return false;
            }
        }
        return na == nb;
    }
    case KT_GUSTS:
        return a->sim.disturb.ngusts == b->sim.disturb.ngusts &&
               memcmp(a->sim.disturb.gusts, b->sim.disturb.gusts,
                      (size_t)a->sim.disturb.ngusts * sizeof a->sim.disturb.gusts[0]) == 0;
    }
    return false;
}

// load the old and the new text of path and compare every key: the gains must read as
// wanted, every other value as before. On a difference writes which key into err.
static int saved_text_check(const char *path, const char *old, size_t oldlen, const char *now,
                            size_t nowlen, const PidGains gains[LOOP_COUNT], char *err,
                            size_t errsz) {
    Config *a = malloc(sizeof *a), *b = malloc(sizeof *b);
    int rc = 0;
    char why[600] = "";
    if (a == NULL || b == NULL) {
        rc = cfg_errf(err, errsz, "%s: out of memory", path);
    }
    if (rc == 0) {
        cfg_defaults(a);
        if (load_text(a, path, old, oldlen, 0, why, sizeof why) != 0) {
            rc = cfg_errf(err, errsz, "%s: not saved: the file does not load as it is: %s", path,
                          why);
        }
    }
    if (rc == 0) {
        cfg_defaults(b);
        if (load_text(b, path, now, nowlen, 0, why, sizeof why) != 0) {
            rc = cfg_errf(err, errsz, "%s: not saved: the edited text would not load (%s)", path,
                          why);
        }
    }
    if (rc == 0) {
        // kp, ki, kd are compared with what was wanted below; every other key with before
        for (int l = 0; l < LOOP_COUNT; l++) {
            for (int j = 0; j < PID_TERM_COUNT; j++) {
                *pid_gain(&a->sim.gains[l], (PidTerm)j) =
                    pid_gain_get(&b->sim.gains[l], (PidTerm)j);
            }
        }
        for (int k = 0; k < KEY_COUNT && rc == 0; k++) {
            if (!key_equal(a, b, &keys[k])) {
                rc = cfg_errf(err, errsz,
                              "%s: not saved: editing the gains in place would "
                              "change %s",
                              path, keys[k].path);
            }
        }
        for (int l = 0; l < LOOP_COUNT && rc == 0; l++) {
            for (int j = 0; j < PID_TERM_COUNT && rc == 0; j++) {
                double want = pid_gain_get(&gains[l], (PidTerm)j);
                if (pid_gain_get(&b->sim.gains[l], (PidTerm)j) != want) {
                    rc = cfg_errf(err, errsz,
                                  "%s: not saved: controller.pid.%s.%s would read "
                                  "back as %.17g, not %.17g",
                                  path, loop_names[l], pid_term_names[j],
                                  pid_gain_get(&b->sim.gains[l], (PidTerm)j), want);
                }
            }
        }
    }
    free(a);
    free(b);
    return rc;
}

int cfg_save_gains(const char *path, const PidGains gains[LOOP_COUNT], char *err, size_t errsz) {
    size_t len = 0;
    char *text = NULL;
    yaml_document_t doc;
    if (parse_file(path, &doc, &text, &len, err, errsz) != 0) {
        return -1;
    }
    Patch patches[LOOP_COUNT * 3];
    int np = 0, rc = 0;
    int *uses = node_uses(&doc);
    if (uses == NULL) {
        rc = cfg_errf(err, errsz, "%s: out of memory", path);
    }
    yaml_node_t *ctrl = map_get(&doc, yaml_document_get_root_node(&doc), "controller");
    yaml_node_t *pid = map_get(&doc, ctrl, "pid");
    for (int l = 0; l < LOOP_COUNT && rc == 0; l++) {
        yaml_node_t *loop = map_get(&doc, pid, loop_names[l]);
        for (int j = 0; j < PID_TERM_COUNT; j++) {
            double v = pid_gain_get(&gains[l], (PidTerm)j);
            yaml_node_t *n = map_get(&doc, loop, pid_term_names[j]);
            if (n == NULL || n->type != YAML_SCALAR_NODE) {
                rc = cfg_errf(err, errsz,
                              "%s: controller.pid.%s.%s: not in the file, so it cannot be "
                              "saved in place; add the key and save again",
                              path, loop_names[l], pid_term_names[j]);
                break;
            }
            // a value that did not change keeps its spelling ("0.0" stays "0.0")
            char *end;
            double was = strtod((const char *)n->data.scalar.value, &end);
            if (*end == '\0' && end != (char *)n->data.scalar.value && was == v) {
                continue;
            }
            // a value reached through an alias is also the value of its anchor's key
            const yaml_node_t *chain[] = {ctrl, pid, loop, n};
            for (int c = 0; c < 4 && rc == 0; c++) {
                if (uses[node_id(&doc, chain[c])] > 1) {
                    rc =
                        cfg_errf(err, errsz,
                                 "%s:%zu:%zu: controller.pid.%s.%s: shared through a YAML anchor "
                                 "and alias, so it cannot be saved in place; write the values "
                                 "out in full and save again",
                                 path, chain[c]->start_mark.line + 1,
                                 chain[c]->start_mark.column + 1, loop_names[l], pid_term_names[j]);
                }
            }
            if (rc != 0) {
                break;
            }
            Patch *p = &patches[np++];
            p->start = byte_offset(text, len, n->start_mark.index);
            p->end = byte_offset(text, len, n->end_mark.index);
            // an anchor of its own (&name) stays in front of the new value
            if (p->start < p->end && text[p->start] == '&') {
                while (p->start < p->end && !strchr(" \t\r\n", text[p->start])) {
                    p->start++;
                }
                while (p->start < p->end && strchr(" \t", text[p->start])) {
                    p->start++;
                }
            }
            numfmt_double(v, p->text, sizeof p->text);
        }
    }
    free(uses);
    yaml_document_delete(&doc);
    // patches never overlap (no node is used twice); say so rather than splice wrongly
    qsort(patches, (size_t)np, sizeof patches[0], patch_cmp);
    for (int i = 0; i < np && rc == 0; i++) {
        if (patches[i].end < patches[i].start || patches[i].end > len ||
            (i > 0 && patches[i].start < patches[i - 1].end)) {
            rc = cfg_errf(err, errsz, "%s: the gains' places in the file overlap; not saved", path);
        }
    }
    if (rc != 0) {
        free(text);
        return rc;
    }

    // splice the new scalars into the old bytes
    size_t cap = len + (size_t)np * sizeof patches[0].text + 1;
    char *out = malloc(cap);
    if (out == NULL) {
        free(text);
        return cfg_errf(err, errsz, "%s: out of memory", path);
    }
    size_t o = 0, from = 0;
    for (int i = 0; i < np; i++) {
        memcpy(out + o, text + from, patches[i].start - from);
        o += patches[i].start - from;
        size_t tl = strlen(patches[i].text);
        memcpy(out + o, patches[i].text, tl);
        o += tl;
        from = patches[i].end;
    }
    memcpy(out + o, text + from, len - from);
    o += len - from;

    // the new text must load back to the same values with only the gains changed
    if (saved_text_check(path, text, len, out, o, gains, err, errsz) != 0) {
        free(out);
        free(text);
        return -1;
    }

    rc = write_atomic(path, out, o, err, errsz);
    free(out);
    free(text);
    return rc;
}

// --- the effective config -----------------------------------------------------------------

// text as a YAML double-quoted scalar
static void put_quoted(FILE *f, const char *text) {
    io_yaml_quoted(f, text, strlen(text));
}

static void put_double(FILE *f, double v) {
    char b[40];
    numfmt_double(v, b, sizeof b);
    fputs(b, f);
}

// path as an absolute path: joined to the working folder when relative
static void put_path(FILE *f, const char *path) {
    char abs[2 * CFG_PATH_MAX + 2], cwd[CFG_PATH_MAX];
    if (path[0] != '\0' && path[0] != '/' && getcwd(cwd, sizeof cwd) != NULL) {
        snprintf(abs, sizeof abs, "%s/%s", cwd, path);
        put_quoted(f, abs);
    } else {
        put_quoted(f, path);
    }
}

static void put_step(FILE *f, const ScnStep *st) {
    const char *sep = "";
    fputc('{', f);
    if (st->duration > 0.0) {
        fputs(step_kind(st) == 1 ? "move: " : "wait: ", f);
        put_double(f, st->duration);
        sep = ", ";
    }
    static const char *const axes[3] = {"x", "z", "l"};
    for (int i = 0; i < 3; i++) {
        if (st->has[i]) {
            fprintf(f, "%s%s: ", sep, axes[i]);
            put_double(f, st->target[i]);
            sep = ", ";
        }
    }
    if (st->until == SCN_UNTIL_TOUCHDOWN) {
        fprintf(f, "%suntil: touchdown", sep);
        sep = ", ";
    }
    if (st->release) {
        fprintf(f, "%srelease: true", sep);
        sep = ", ";
    }
    if (st->controller != SCN_CTRL_KEEP) {
        fprintf(f, "%scontroller: %s", sep, st->controller == SCN_CTRL_NN ? "nn" : "pid");
        sep = ", ";
    }
    if (st->nset > 0) {
        fprintf(f, "%sset: {", sep);
        for (int j = 0; j < st->nset; j++) {
            fprintf(f, "%s%s.%s: ", j ? ", " : "", loop_names[st->set[j].loop],
                    pid_term_names[st->set[j].gain]);
            put_double(f, st->set[j].value);
        }
        fputc('}', f);
    }
    fputc('}', f);
}

// the value of key k after "name:", at nesting depth
static void put_value(FILE *f, const Config *cfg, const Key *k, int depth) {
    const char *base = (const char *)cfg + k->off;
    switch (k->type) {
    case KT_DOUBLE:
        fputc(' ', f);
        put_double(f, *(const double *)(const void *)base);
        break;
    case KT_INT:
        fprintf(f, " %d", *(const int *)(const void *)base);
        break;
    case KT_U64:
        fprintf(f, " %llu", (unsigned long long)*(const uint64_t *)(const void *)base);
        break;
    case KT_BOOL:
        fputs(*(const bool *)(const void *)base ? " true" : " false", f);
        break;
    case KT_ENUM: {
        int i = k->size == sizeof(bool) ? *(const bool *)(const void *)base
                                        : *(const int *)(const void *)base;
        fprintf(f, " %s", k->names[i]);
        break;
    }
    case KT_STRING:
        fputc(' ', f);
        if (strcmp(k->path, "controller.inputs") == 0) {
            // where the run read it (or would read it), so the file replays from anywhere
            char where[CFG_PATH_MAX];
            if (cfg->inputs_path[0]) {
                put_path(f, cfg->inputs_path);
            } else if (cfg->inputs[0] && inputs_where(cfg, where, sizeof where) > 0) {
                put_path(f, where);
            } else {
                put_quoted(f, "");
            }
        } else if (strcmp(k->path, "controller.nn.model") == 0) {
            char where[CFG_PATH_MAX];
            if (cfg->nn_model_path[0]) {
                put_path(f, cfg->nn_model_path);
            } else if (cfg->nn_model[0] && path_where(cfg, K("controller.nn.model"), cfg->nn_model,
                                                      where, sizeof where) > 0) {
                put_path(f, where);
            } else {
                put_quoted(f, "");
            }
        } else if (strcmp(k->path, "render.out_dir") == 0) {
            put_path(f, base);
        } else {
            put_quoted(f, base);
        }
        break;
    case KT_GROUND:
        fputc(' ', f);
        if (cfg->sim.params.ground) {
            put_double(f, cfg->sim.params.ground_z);
        } else {
            fputs("none", f);
        }
        break;
    case KT_WORDS:
    case KT_NUMS: {
        int n = *(const int *)(const void *)((const char *)cfg + k->count);
        fputs(" [", f);
        for (int i = 0; i < n; i++) {
            fputs(i ? ", " : "", f);
            if (k->type == KT_WORDS) {
                fputs(k->names[((const unsigned char *)base)[i]], f);
            } else {
                put_double(f, ((const double *)(const void *)base)[i]);
            }
        }
        fputc(']', f);
        break;
    }
    case KT_STRS: {
        int n = *(const int *)(const void *)((const char *)cfg + k->count);
        fputs(" [", f);
        for (int i = 0; i < n; i++) {
            fputs(i ? ", " : "", f);
            put_quoted(f, base + (size_t)i * k->item);
        }
        fputc(']', f);
        break;
    }
    case KT_STEPS:
    case KT_GUSTS: {
        int n = k->type == KT_STEPS ? cfg->sim.scenario.nsteps : cfg->sim.disturb.ngusts;
        if (n == 0) {
            fputs(" []", f);
        }
        for (int i = 0; i < n; i++) {
            fprintf(f, "\n%*s- ", 2 * (depth + 1), "");
            if (k->type == KT_STEPS) {
                put_step(f, &cfg->sim.scenario.steps[i]);
                continue;
            }
            const Gust *g = &cfg->sim.disturb.gusts[i];
            fputs("{t: ", f);
            put_double(f, g->t0);
            fputs(", duration: ", f);
            put_double(f, g->duration);
            fputs(", x: ", f);
            put_double(f, g->vx);
            fputs(", z: ", f);
            put_double(f, g->vz);
            fputc('}', f);
        }
        break;
    }
    }
    fputc('\n', f);
}

// the keys below prefix ("" for all) as nested mappings, in the order of the schema table
// keys the effective config holds only when given: their default is not a value but what is
// in force during the run (the fallback's gains follow the cascade's as they are tuned)
static const char *const given_only[] = {"controller.shield.fallback_gains.", NULL};

// key i goes into the effective config
static bool written(const Config *cfg, int i) {
    for (int j = 0; given_only[j]; j++) {
        if (strncmp(keys[i].path, given_only[j], strlen(given_only[j])) == 0) {
            return cfg->origin[i].src != CFG_SRC_DEFAULT;
        }
    }
    return true;
}

// some key under prefix (a section's "a.b.") goes into the effective config
static bool section_written(const Config *cfg, const char *prefix) {
    for (int i = 0; i < KEY_COUNT; i++) {
        if (strncmp(keys[i].path, prefix, strlen(prefix)) == 0 && written(cfg, i)) {
            return true;
        }
    }
    return false;
}

static void put_level(FILE *f, const Config *cfg, const char *prefix, int depth) {
    size_t pl = strlen(prefix);
    for (int i = 0; i < KEY_COUNT; i++) {
        const char *rest = keys[i].path + pl;
        if (strncmp(keys[i].path, prefix, pl) != 0) {
            continue;
        }
        // each name once, where the table first has it
        size_t cl = strcspn(rest, ".");
        bool seen = false;
        for (int j = 0; j < i && !seen; j++) {
            const char *r = keys[j].path + pl;
            seen = strncmp(keys[j].path, prefix, pl) == 0 && strncmp(r, rest, cl) == 0 &&
                   (r[cl] == '.' || r[cl] == '\0');
        }
        if (seen) {
            continue;
        }
        if (rest[cl] == '\0' && written(cfg, i)) {
            fprintf(f, "%*s%.*s:", 2 * depth, "", (int)cl, rest);
            put_value(f, cfg, &keys[i], depth);
        } else if (rest[cl] != '\0') {
            char sub[256];
            snprintf(sub, sizeof sub, "%s%.*s.", prefix, (int)cl, rest);
            if (section_written(cfg, sub)) {
                fprintf(f, "%*s%.*s:\n", 2 * depth, "", (int)cl, rest);
                put_level(f, cfg, sub, depth + 1);
            }
        }
    }
}

int cfg_write_effective(const Config *cfg, FILE *f, char *err, size_t errsz) {
    fputs("# quadtether: the effective config of a run, every key written out (lists in full,\n"
          "# absolute paths, the seed). Replay it alone: quadtether run --config THIS_FILE\n",
          f);
    bool set = false;
    for (int k = 0; k < KEY_COUNT; k++) {
        set = set || cfg->origin[k].src == CFG_SRC_SET;
    }
    for (int i = 0; i < cfg->nfiles; i++) {
        char shown[CFG_PATH_MAX];
        cfg_show(cfg->files[i], strlen(cfg->files[i]), shown, sizeof shown);
        fprintf(f, "# %s %s\n", i == 0 ? "from" : "   +", shown[0] ? shown : "(defaults)");
    }
    if (set) {
        fputs("#    + --set overrides\n", f);
    }
    put_level(f, cfg, "", 0);
    if (fflush(f) != 0 || ferror(f)) {
        return cfg_errf(err, errsz, "cannot write the effective config: %s", strerror(errno));
    }
    return 0;
}

int cfg_effective_text(const Config *cfg, char **text, size_t *len, char *err, size_t errsz) {
    *text = NULL;
    *len = 0;
    FILE *f = open_memstream(text, len);
    if (f == NULL) {
        return cfg_errf(err, errsz, "the effective config: %s", strerror(errno));
    }
    int rc = cfg_write_effective(cfg, f, err, errsz);
    if (fclose(f) != 0 && rc == 0) {
        rc = cfg_errf(err, errsz, "the effective config: %s", strerror(errno));
    }
    if (rc != 0) {
        free(*text);
        *text = NULL;
        *len = 0;
    }
    return rc;
}
