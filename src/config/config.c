#include "config.h"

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

#include "inputs.h"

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
    size_t size;              // KT_STRING, KT_ENUM: size of the field
} Key;

static const char *const tension_names[] = {"exact", "iterate", NULL};
static const char *const winch_names[] = {"first_order", "algebraic", NULL};
static const char *const camera_names[] = {"fixed", "follow", NULL};
static const char *const tether_names[] = {"taut", "slack", NULL};
static const char *const action_names[] = {"warn", "hold", "abort", NULL};

#define OFF(field) offsetof(Config, field)
#define DBL(p, f, r, lo, hi)                                                                       \
    { p, KT_DOUBLE, OFF(f), r, lo, hi, NULL, 0 }
#define INT(p, f, r, lo, hi)                                                                       \
    { p, KT_INT, OFF(f), r, lo, hi, NULL, 0 }
#define BOOL(p, f)                                                                                 \
    { p, KT_BOOL, OFF(f), 0, 0, 0, NULL, 0 }
#define ENUM(p, f, n)                                                                              \
    { p, KT_ENUM, OFF(f), 0, 0, 0, n, sizeof(((Config *)0)->f) }
#define STR(p, f)                                                                                  \
    { p, KT_STRING, OFF(f), 0, 0, 0, NULL, sizeof(((Config *)0)->f) }
#define U64(p, f)                                                                                  \
    { p, KT_U64, OFF(f), 0, 0, 0, NULL, 0 }
#define SPECIAL(p, t, f)                                                                           \
    { p, t, OFF(f), 0, 0, 0, NULL, 0 }
#define NOISE(name, idx)   DBL("disturbances.noise." name, sim.disturb.noise[idx], R_GE, 0, 0)
#define INITIAL(name, idx) DBL("initial." name, sim.initial.s[idx], 0, 0, 0)
#define PID(loop, idx)                                                                             \
    DBL("controller.pid." loop ".kp", sim.gains[idx].kp, R_GE, 0, 0),                              \
        DBL("controller.pid." loop ".ki", sim.gains[idx].ki, R_GE, 0, 0),                          \
        DBL("controller.pid." loop ".kd", sim.gains[idx].kd, R_GE, 0, 0),                          \
        DBL("controller.pid." loop ".out_min", sim.gains[idx].out_min, 0, 0, 0),                   \
        DBL("controller.pid." loop ".out_max", sim.gains[idx].out_max, 0, 0, 0),                   \
        DBL("controller.pid." loop ".tf", sim.gains[idx].tf, R_GE, 0, 0)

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
    PID("x", LOOP_X),
    PID("z", LOOP_Z),
    PID("theta", LOOP_THETA),
    PID("phi", LOOP_PHI),
    PID("l", LOOP_L),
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
    INT("render.width", render.width, R_GE | R_LE, 16, 8192),
    INT("render.height", render.height, R_GE | R_LE, 16, 8192),
    DBL("render.fps", render.fps, R_GT | R_LE, 0, 1000),
    STR("render.out_dir", render.out_dir),
    INT("render.png_compression", render.png_level, R_GE | R_LE, 0, 9),
    INT("render.antialias", render.msaa, R_GE | R_LE, 0, 16),
    ENUM("render.camera", render.camera, camera_names),
    BOOL("render.hud", render.hud),
    BOOL("render.plot", render.plot),
    DBL("render.trail", render.trail, R_GE | R_LE, 0, 600),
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
    cfg->dash = (DashSettings){.ref_step = 0.5, .rope_step = 0.1, .refresh_hz = 30.0, .speed = 1.0};
    cfg->render = (RenderSettings){
        .width = 1280,
        .height = 720,
        .fps = 30.0,
        .png_level = 1,
        .msaa = 0,
        .camera = CAM_FIXED,
        .hud = true,
        .plot = true,
        .trail = 3.0,
    };
    snprintf(cfg->render.out_dir, sizeof cfg->render.out_dir, "frames");
}

void cfg_fini(Config *cfg) {
    free(cfg->rows);
    cfg->rows = NULL;
    cfg->sim.rows = NULL;
    cfg->sim.nrows = 0;
}

// --- messages ------------------------------------------------------------------------

static int errf(char *err, size_t n, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, n, fmt, ap);
    va_end(ap);
    return -1;
}

// "where: key: " for key k according to where its value came from
static void origin_prefix(const Config *cfg, int k, char *buf, size_t n) {
    const CfgOrigin *o = &cfg->origin[k];
    const char *file = cfg->path[0] ? cfg->path : "config";
    if (o->src == CFG_SRC_FILE && o->file == 1) {
        file = cfg->scenario_path;
    }
    switch (o->src) {
    case CFG_SRC_FILE:
        snprintf(buf, n, "%s:%d:%d: %s", file, o->line, o->col, keys[k].path);
        break;
    case CFG_SRC_SET:
        snprintf(buf, n, "--set %s: %s", o->assign, keys[k].path);
        break;
    default:
        snprintf(buf, n, "%s: %s (built-in default)", file, keys[k].path);
        break;
    }
}

static int key_err(const Config *cfg, int k, char *err, size_t n, const char *fmt, ...) {
    char where[CFG_PATH_MAX + 160], what[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    origin_prefix(cfg, k, where, sizeof where);
    return errf(err, n, "%s: %s", where, what);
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
        return "a list";
    default:
        return "a string";
    }
}

static int check_range(const Key *k, double v, char *what, size_t n) {
    if ((k->range & R_GT) && !(v > k->lo)) {
        return errf(what, n, "must be > %g (got %g)", k->lo, v);
    }
    if ((k->range & R_GE) && !(v >= k->lo)) {
        return errf(what, n, "must be >= %g (got %g)", k->lo, v);
    }
    if ((k->range & R_LT) && !(v < k->hi)) {
        return errf(what, n, "must be < %g (got %g)", k->hi, v);
    }
    if ((k->range & R_LE) && !(v <= k->hi)) {
        return errf(what, n, "must be <= %g (got %g)", k->hi, v);
    }
    return 0;
}

// parse text into key k of cfg; quoted says the scalar was quoted in YAML.
// On error writes what is wrong (without the location) into what.
static int value_set(Config *cfg, const Key *k, const char *text, bool quoted, char *what,
                     size_t n) {
    char *base = (char *)cfg + k->off;
    if (text[0] == '\0' && k->type != KT_STRING) {
        return errf(what, n, "missing value: expected %s", type_word(k));
    }
    switch (k->type) {
    case KT_DOUBLE: {
        char *end;
        errno = 0;
        double v = strtod(text, &end);
        // YAML spells infinity and NaN .inf and .nan
        const char *bare = text + (text[0] == '-' || text[0] == '+');
        if (!quoted && (strcasecmp(bare, ".inf") == 0 || strcasecmp(bare, ".nan") == 0)) {
            return errf(what, n, "must be a finite number (got '%s')", text);
        }
        if (quoted || end == text || *end != '\0') {
            return errf(what, n, "expected a number, got '%s'", text);
        }
        if (!isfinite(v) || errno == ERANGE) {
            return errf(what, n, "must be a finite number (got '%s')", text);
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
            return errf(what, n, "expected a whole number, got '%s'", text);
        }
        if (errno == ERANGE || v < INT_MIN || v > INT_MAX) {
            return errf(what, n, "out of range (got '%s')", text);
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
        return errf(what, n, "expected true or false, got '%s'", text);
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
        return errf(what, n, "expected %s, got '%s'", list, text);
    }
    case KT_U64: {
        char *end;
        errno = 0;
        unsigned long long v = strtoull(text, &end, 10);
        if (quoted || end == text || *end != '\0' || text[0] == '-' || errno == ERANGE) {
            return errf(what, n, "expected a whole number >= 0, got '%s'", text);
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
            return errf(what, n, "expected a height [m] or none, got '%s'", text);
        }
        cfg->sim.params.ground = true;
        cfg->sim.params.ground_z = v;
        return 0;
    }
    case KT_STEPS:
    case KT_GUSTS:
        return errf(what, n, "is a list: give it in a file");
    case KT_STRING:
        if (strlen(text) >= k->size) {
            return errf(what, n, "too long (at most %zu characters)", k->size - 1);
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
    int file_index; // 0 the config file, 1 a scenario file
    char *err;
    size_t errsz;
    unsigned char step_kw[SCN_STEPS_MAX]; // per scenario step: 1 move, 2 wait, 0 neither
    yaml_mark_t key_mark;                 // the key of the list item's pair being read
} Loader;

static int at(Loader *L, yaml_mark_t m, const char *path, const char *fmt, ...) {
    char what[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    return errf(L->err, L->errsz, "%s:%zu:%zu: %s: %s", L->file, m.line + 1, m.column + 1, path,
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
        return at(L, n->start_mark, path, "expected a finite number, got '%s'", text);
    }
    return 0;
}

// the items of a list of mappings; each visits its pairs through fn
typedef int (*ItemFn)(Loader *L, void *item, const char *name, yaml_node_t *v, const char *path);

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
        for (yaml_node_pair_t *pr = n->data.mapping.pairs.start; pr < n->data.mapping.pairs.top;
             pr++) {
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
        if (done(L, item, n, ipath) != 0) {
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
static int step_set(Loader *L, ScnStep *st, yaml_node_t *v, const char *path) {
    if (v->type != YAML_MAPPING_NODE) {
        return at(L, v->start_mark, path, "expected a mapping of gains, e.g. {phi.kd: 0}");
    }
    for (yaml_node_pair_t *pr = v->data.mapping.pairs.start; pr < v->data.mapping.pairs.top; pr++) {
        yaml_node_t *kn = yaml_document_get_node(L->doc, pr->key);
        const char *name = kn->type == YAML_SCALAR_NODE ? (const char *)kn->data.scalar.value : "";
        char kpath[400];
        snprintf(kpath, sizeof kpath, "%s.%s", path, name);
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
            return at(L, kn->start_mark, kpath,
                      "expected LOOP.GAIN with LOOP x, z, theta, phi or l "
                      "and GAIN kp, ki or kd");
        }
        if (st->nset == SCN_SETS_MAX) {
            return at(L, kn->start_mark, kpath, "too many gain changes in one step (at most %d)",
                      SCN_SETS_MAX);
        }
        double val;
        yaml_node_t *vn = yaml_document_get_node(L->doc, pr->value);
        if (node_number(L, vn, kpath, &val) != 0) {
            return -1;
        }
        if (val < 0.0) {
            return at(L, vn->start_mark, kpath, "must be >= 0 (got %g)", val);
        }
        st->set[st->nset++] = (ScnSet){.loop = (Loop)loop, .gain = (PidTerm)gain, .value = val};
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
    return unknown_in(L, path, "wait, move, x, z, l, until, release, set");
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
    if (!move && !wait && st->nset == 0 && !st->release) {
        return at(L, n->start_mark, path, "an empty step: give wait, move, release or set");
    }
    if (st->until != SCN_UNTIL_NONE && !move && !wait) {
        return at(L, n->start_mark, path, "until needs a wait or a move to end early");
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

        // a key given twice in one mapping
        for (yaml_node_pair_t *q = map->data.mapping.pairs.start; q < pr; q++) {
            yaml_node_t *qk = yaml_document_get_node(L->doc, q->key);
            if (qk->type == YAML_SCALAR_NODE &&
                strcmp((const char *)qk->data.scalar.value, name) == 0) {
                return at(L, kn->start_mark, path, "duplicate key (first given on line %zu)",
                          qk->start_mark.line + 1);
            }
        }

        int k = key_find(path);
        if (k >= 0 && (keys[k].type == KT_STEPS || keys[k].type == KT_GUSTS)) {
            if (vn->type != YAML_SEQUENCE_NODE) {
                return at(L, vn->start_mark, path, "expected a list, got %s", node_kind(vn));
            }
            int rc;
            if (keys[k].type == KT_STEPS) {
                Scenario *sc = &L->cfg->sim.scenario;
                rc = parse_list(L, vn, path, SCN_STEPS_MAX, sc->steps, sizeof sc->steps[0],
                                &sc->nsteps, step_item, step_done);
            } else {
                Disturb *d = &L->cfg->sim.disturb;
                rc = parse_list(L, vn, path, GUSTS_MAX, d->gusts, sizeof d->gusts[0], &d->ngusts,
                                gust_item, gust_done);
            }
            if (rc != 0) {
                return -1;
            }
            L->cfg->origin[k] = (CfgOrigin){
                .src = CFG_SRC_FILE,
                .file = L->file_index,
                .line = (int)vn->start_mark.line + 1,
                .col = (int)vn->start_mark.column + 1,
            };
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
            L->cfg->origin[k] = (CfgOrigin){
                .src = CFG_SRC_FILE,
                .file = L->file_index,
                .line = (int)vn->start_mark.line + 1,
                .col = (int)vn->start_mark.column + 1,
            };
        } else if (is_section(path)) {
            if (vn->type != YAML_MAPPING_NODE) {
                return at(L, vn->start_mark, path, "expected a mapping of keys, got %s",
                          node_kind(vn));
            }
            if (walk(L, vn, path) != 0) {
                return -1;
            }
        } else {
            char hint[128];
            suggest(path, hint, sizeof hint);
            return at(L, kn->start_mark, path, "unknown key%s", hint);
        }
    }
    return 0;
}

// parse a whole YAML file into doc; on a syntax error writes FILE:LINE:COL
static int parse_file(const char *path, yaml_document_t *doc, char *err, size_t errsz) {
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        return errf(err, errsz, "%s: cannot open: %s", path, strerror(errno));
    }
    yaml_parser_t parser;
    yaml_parser_initialize(&parser);
    yaml_parser_set_input_file(&parser, f);
    int rc = 0;
    if (!yaml_parser_load(&parser, doc)) {
        yaml_mark_t m = parser.problem_mark;
        rc = errf(err, errsz, "%s:%zu:%zu: (yaml): %s%s%s", path, m.line + 1, m.column + 1,
                  parser.problem ? parser.problem : "malformed YAML", parser.context ? " " : "",
                  parser.context ? parser.context : "");
    } else if (ferror(f)) {
        yaml_document_delete(doc);
        rc = errf(err, errsz, "%s: read error", path);
    }
    yaml_parser_delete(&parser);
    fclose(f);
    return rc;
}

static int load_into(Config *cfg, const char *path, int file_index, char *err, size_t errsz) {
    yaml_document_t doc;
    if (parse_file(path, &doc, err, errsz) != 0) {
        return -1;
    }
    Loader L = {.cfg = cfg,
                .doc = &doc,
                .file = path,
                .file_index = file_index,
                .err = err,
                .errsz = errsz};
    yaml_node_t *root = yaml_document_get_root_node(&doc);
    int rc = 0;
    if (root == NULL) {
        rc = errf(err, errsz, "%s:1:1: (top): the file is empty", path);
    } else if (root->type != YAML_MAPPING_NODE) {
        rc = at(&L, root->start_mark, "(top)", "expected a mapping of sections, got %s",
                node_kind(root));
    } else {
        rc = walk(&L, root, "");
    }
    yaml_document_delete(&doc);
    return rc;
}

int cfg_load(Config *cfg, const char *path, char *err, size_t errsz) {
    if (strlen(path) >= sizeof cfg->path) {
        return errf(err, errsz, "%s: path too long", path);
    }
    snprintf(cfg->path, sizeof cfg->path, "%s", path);
    return load_into(cfg, path, 0, err, errsz);
}

int cfg_load_scenario(Config *cfg, const char *path, char *err, size_t errsz) {
    if (strlen(path) >= sizeof cfg->scenario_path) {
        return errf(err, errsz, "%s: path too long", path);
    }
    snprintf(cfg->scenario_path, sizeof cfg->scenario_path, "%s", path);
    return load_into(cfg, path, 1, err, errsz);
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
    return errf(err, errsz, "--scenario %s: no %s.yaml in %s", name, name, tried);
}

int cfg_set(Config *cfg, const char *assign, char *err, size_t errsz) {
    const char *eq = strchr(assign, '=');
    if (eq == NULL || eq == assign) {
        return errf(err, errsz, "--set %s: expected key.path=value", assign);
    }
    char path[256];
    size_t pl = (size_t)(eq - assign);
    if (pl >= sizeof path) {
        return errf(err, errsz, "--set %s: key too long", assign);
    }
    memcpy(path, assign, pl);
    path[pl] = '\0';
    int k = key_find(path);
    if (k < 0) {
        char hint[128];
        suggest(path, hint, sizeof hint);
        return errf(err, errsz, "--set %s: %s: %s%s", assign, path,
                    is_section(path) ? "is a section, not a key" : "unknown key", hint);
    }
    char what[400];
    if (value_set(cfg, &keys[k], eq + 1, false, what, sizeof what) != 0) {
        return errf(err, errsz, "--set %s: %s: %s", assign, path, what);
    }
    cfg->origin[k] = (CfgOrigin){.src = CFG_SRC_SET, .assign = assign};
    return 0;
}

// --- checks across keys ------------------------------------------------------------------

static int K(const char *path) {
    int k = key_find(path);
    // every name used here is in the table
    if (k < 0) {
        abort();
    }
    return k;
}

static int resolve_inputs(Config *cfg, char *err, size_t errsz) {
    if (cfg->inputs_path[0]) {
        return 0; // set by the caller (a command-line path)
    }
    if (cfg->inputs[0] == '\0') {
        return key_err(cfg, K("controller.inputs"), err, errsz,
                       "controller.type is open_loop but no CSV of commands is given");
    }
    // relative to the folder of the config file
    const char *slash = strrchr(cfg->path, '/');
    int w;
    if (cfg->inputs[0] == '/' || slash == NULL) {
        w = snprintf(cfg->inputs_path, sizeof cfg->inputs_path, "%s", cfg->inputs);
    } else {
        w = snprintf(cfg->inputs_path, sizeof cfg->inputs_path, "%.*s/%s", (int)(slash - cfg->path),
                     cfg->path, cfg->inputs);
    }
    if (w < 0 || (size_t)w >= sizeof cfg->inputs_path) {
        return key_err(cfg, K("controller.inputs"), err, errsz, "path too long");
    }
    return 0;
}

int cfg_finish(Config *cfg, char *err, size_t errsz) {
    SimDef *d = &cfg->sim;
    Params *p = &d->params;

    // the rope starts at its reference length, and the controller runs every step, unless
    // the file says otherwise
    if (cfg->origin[K("initial.l")].src == CFG_SRC_DEFAULT) {
        d->initial.s[ST_L] = d->ref.l;
    }
    if (cfg->origin[K("sim.control_dt")].src == CFG_SRC_DEFAULT) {
        d->control_dt = d->dt;
    }
    if (!(p->length_min < p->length_max)) {
        return key_err(cfg, K("winch.length_max"), err, errsz,
                       "must be greater than winch.length_min (%g m), got %g m", p->length_min,
                       p->length_max);
    }
    double l0 = d->initial.s[ST_L];
    if (l0 < p->length_min || l0 > p->length_max) {
        int k =
            cfg->origin[K("initial.l")].src == CFG_SRC_DEFAULT ? K("reference.l") : K("initial.l");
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
    for (int l = 0; l < LOOP_COUNT; l++) {
        if (!(d->gains[l].out_min < d->gains[l].out_max)) {
            char path[64];
            snprintf(path, sizeof path, "controller.pid.%s.out_max", loop_names[l]);
            return key_err(cfg, K(path), err, errsz, "must be greater than out_min (%g), got %g",
                           d->gains[l].out_min, d->gains[l].out_max);
        }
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
            return key_err(cfg, K("scenario.steps"), err, errsz,
                           "step %d: rope target %g m is outside [winch.length_min, "
                           "winch.length_max] = [%g, %g] m",
                           k, st->target[2], p->length_min, p->length_max);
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

    // open loop: read the commands
    if (d->controller == CTRL_OPEN_LOOP) {
        if (resolve_inputs(cfg, err, errsz) != 0) {
            return -1;
        }
        size_t n = 0;
        if (inputs_load(cfg->inputs_path, &cfg->rows, &n, err, errsz) != 0) {
            return -1;
        }
        d->rows = cfg->rows;
        d->nrows = n;
    }
    return 0;
}

// --- saving gains in place -------------------------------------------------------------

void cfg_format_double(double v, char *buf, size_t n) {
    for (int prec = 1; prec <= 17; prec++) {
        snprintf(buf, n, "%.*g", prec, v);
        if (strtod(buf, NULL) == v) {
            break;
        }
    }
    // keep it a number to a YAML reader: "1e+02" and "3" both read back as numbers
}

// byte offset of (0-based) line and character column in text; libyaml counts characters
static size_t byte_offset(const char *text, size_t len, size_t line, size_t col) {
    size_t i = 0;
    for (size_t l = 0; l < line && i < len; i++) {
        if (text[i] == '\n') {
            l++;
        }
    }
    for (size_t c = 0; c < col && i < len; c++) {
        i++;
        while (i < len && ((unsigned char)text[i] & 0xC0) == 0x80) {
            i++; // continuation bytes of a UTF-8 character
        }
    }
    return i;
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

static char *read_all(const char *path, size_t *len, char *err, size_t errsz) {
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        errf(err, errsz, "%s: cannot open: %s", path, strerror(errno));
        return NULL;
    }
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    while (buf != NULL) {
        n += fread(buf + n, 1, cap - n, f);
        if (n < cap) {
            break;
        }
        char *nb = realloc(buf, cap * 2);
        if (nb == NULL) {
            free(buf);
            buf = NULL;
            break;
        }
        buf = nb;
        cap *= 2;
    }
    bool bad = buf == NULL || ferror(f);
    fclose(f);
    if (bad) {
        free(buf);
        errf(err, errsz, "%s: read error", path);
        return NULL;
    }
    *len = n;
    return buf;
}

// write data to path through a temporary file in the same folder and a rename
static int write_atomic(const char *path, const char *data, size_t len, mode_t mode, char *err,
                        size_t errsz) {
    char tmp[CFG_PATH_MAX + 16];
    snprintf(tmp, sizeof tmp, "%s.XXXXXX", path);
    int fd = mkstemp(tmp);
    if (fd < 0) {
        return errf(err, errsz, "%s: cannot create a temporary file beside it: %s", path,
                    strerror(errno));
    }
    FILE *f = fdopen(fd, "wb");
    if (f == NULL) {
        close(fd);
        unlink(tmp);
        return errf(err, errsz, "%s: %s", tmp, strerror(errno));
    }
    bool ok = fwrite(data, 1, len, f) == len;
    ok = fflush(f) == 0 && ok;
    ok = fchmod(fileno(f), mode) == 0 && ok;
    ok = fsync(fileno(f)) == 0 && ok;
    int saved = errno;
    ok = fclose(f) == 0 && ok;
    if (!ok || rename(tmp, path) != 0) {
        saved = ok ? errno : saved;
        unlink(tmp);
        return errf(err, errsz, "%s: cannot write: %s", path, strerror(saved));
    }
    return 0;
}

int cfg_save_gains(const char *path, const PidGains gains[LOOP_COUNT], char *err, size_t errsz) {
    size_t len = 0;
    char *text = read_all(path, &len, err, errsz);
    if (text == NULL) {
        return -1;
    }
    yaml_document_t doc;
    if (parse_file(path, &doc, err, errsz) != 0) {
        free(text);
        return -1;
    }
    Patch patches[LOOP_COUNT * 3];
    int np = 0, rc = 0;
    yaml_node_t *pid =
        map_get(&doc, map_get(&doc, yaml_document_get_root_node(&doc), "controller"), "pid");
    for (int l = 0; l < LOOP_COUNT && rc == 0; l++) {
        yaml_node_t *loop = map_get(&doc, pid, loop_names[l]);
        for (int j = 0; j < PID_TERM_COUNT; j++) {
            double v = pid_gain_get(&gains[l], (PidTerm)j);
            yaml_node_t *n = map_get(&doc, loop, pid_term_names[j]);
            if (n == NULL || n->type != YAML_SCALAR_NODE) {
                rc = errf(err, errsz,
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
            Patch *p = &patches[np++];
            p->start = byte_offset(text, len, n->start_mark.line, n->start_mark.column);
            p->end = byte_offset(text, len, n->end_mark.line, n->end_mark.column);
            cfg_format_double(v, p->text, sizeof p->text);
        }
    }
    yaml_document_delete(&doc);
    if (rc != 0) {
        free(text);
        return rc;
    }

    // splice the new scalars into the old bytes
    qsort(patches, (size_t)np, sizeof patches[0], patch_cmp);
    size_t cap = len + (size_t)np * sizeof patches[0].text + 1;
    char *out = malloc(cap);
    if (out == NULL) {
        free(text);
        return errf(err, errsz, "%s: out of memory", path);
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

    struct stat st;
    mode_t mode = stat(path, &st) == 0 ? (st.st_mode & 07777) : 0644;
    rc = write_atomic(path, out, o, mode, err, errsz);
    free(out);
    free(text);
    return rc;
}
