// quadtether export: the problem a config flies, written in the formats other verification
// tools read. Each format is one row of the table below: its name, what it needs, and the
// function that writes it.
#include "commands.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "arch_export.h"
#include "assure_cli.h"
#include "cli.h"
#include "config/util.h"
#include "core/events.h"
#include "core/nnctrl.h"
#include "core/numfmt.h"
#include "core/safety.h"
#include "io/outfile.h"
#include "verify/vnnlib.h"
#include "verify_cli.h"

// what the command line gives a format
typedef struct {
    const char *out;               // --out DIR (NULL: not given)
    VerifyWords words;             // every --box KEY=[a,b], --at and --require, as given
    const char *horizon;           // --horizon T (NULL: not given)
    const char *timeout;           // --timeout S (NULL: not given)
    const char *config, *scenario; // for the texts: what was exported
} ExportArgs;

// one format: its name, what it needs and takes (for the usage text), what it writes, and its
// writer (the config loaded and finished; prints its one-line error and returns the exit status)
typedef struct {
    const char *name;
    const char *needs;
    const char *what;
    int (*write)(const ExportArgs *a, const Config *cfg);
} ExportFormat;

static int export_arch(const ExportArgs *a, const Config *cfg);
static int export_vnnlib(const ExportArgs *a, const Config *cfg);

static const ExportFormat export_formats[] = {
    {"arch", "--out DIR [--box initial.KEY=[a,b] ...] [--horizon T]",
     "the closed loop in the ARCH-COMP AINNCS layout (plant ODE in C, MATLAB and\n"
     "         expressions, specification, the network in ONNX and .nnet), for a network\n"
     "         that drives the actuators (T1..T4, or T_tot and tau; u_l from it or held)",
     export_arch},
    {"vnnlib",
     "--out DIR --box SIGNAL=[a,b] ... [--at SIGNAL=v ...] --require 'OUT in [lo,hi]' ...\n"
     "         [--timeout S]",
     "verify-net's property for VNN-COMP's tools: the network (the same bytes),\n"
     "         property.vnnlib (over its raw inputs and outputs: the violation) and\n"
     "         instances.csv (timeout S, default 60)",
     export_vnnlib},
};
#define EXPORT_FORMATS ((int)(sizeof export_formats / sizeof export_formats[0]))

static const char export_usage_head[] =
    "usage: " PROG " export --format F --config FILE [--scenario S] [options]\n"
    "Write the problem the config flies in a format other verification tools read.\n"
    "\n"
    "  --format F             the format (below)\n"
    "  --out DIR              the folder written (made when missing; files in it replaced)\n"
    "  --box KEY=[a,b]        a range (repeatable); the keys each format takes are below\n"
    "                         (arch: initial.x_q .. initial.phidot; keys not boxed start at\n"
    "                         the config's value; vnnlib: the network's input signals, as\n"
    "                         verify-net takes them, with --at and --require)\n"
    "  --horizon T            (arch) the time the specification covers [s] (default\n"
    "                         sim.duration)\n"
    "  --at, --require        (vnnlib) as verify-net takes them\n"
    "  --timeout S            (vnnlib) the instance's timeout in instances.csv [s] (default 60)\n"
    "  --config, --scenario, --set as for run\n"
    "\n"
    "formats:\n";

static const char export_usage_tail[] =
    "\n"
    "Exit status: 0 written, 1 runtime failure, 2 usage, config or wiring error (one line,\n"
    "nothing written).\n";

// --- writing a folder of files: all opened, all written, then all committed -----------------

#define FOLDER_FILES_MAX 16

typedef struct {
    const char *dir;
    IoOut out[FOLDER_FILES_MAX];
    int n;
} Folder;

// a new file name in the folder, open for writing; NULL with the message printed
static FILE *folder_open(Folder *fo, const char *name) {
    char path[IO_PATH_MAX], err[IO_PATH_MAX + 256];
    if (fo->n == FOLDER_FILES_MAX) {
        fprintf(stderr, PROG ": too many files\n");
        return NULL;
    }
    snprintf(path, sizeof path, "%s/%s", fo->dir, name);
    if (io_out_open(&fo->out[fo->n], path, 0, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        return NULL;
    }
    return fo->out[fo->n++].f;
}

static void folder_abort(Folder *fo) {
    for (int i = 0; i < fo->n; i++) {
        io_out_abort(&fo->out[i]);
    }
    fo->n = 0;
}

// commit every file; 0, or 1 with the message printed (the files not committed yet removed)
static int folder_commit(Folder *fo) {
    char err[IO_PATH_MAX + 256];
    for (int i = 0; i < fo->n; i++) {
        if (io_out_failed(&fo->out[i]) || io_out_commit(&fo->out[i], err, sizeof err) != 0) {
            if (fo->out[i].f != NULL) {
                io_out_commit(&fo->out[i], err, sizeof err);
            }
            fprintf(stderr, PROG ": %s\n", err);
            for (int k = i + 1; k < fo->n; k++) {
                io_out_abort(&fo->out[k]);
            }
            return 1;
        }
    }
    return 0;
}

// --- the arch format ------------------------------------------------------------------------

// v in the shortest text that reads back to it (numfmt.h), from a ring of buffers: up to 16 in
// one call
static const char *nf(double v) {
    static char ring[16][48];
    static int next;
    char *b = ring[next++ % 16];
    numfmt_double(v, b, sizeof ring[0]);
    return b;
}

static const char *const state_units[ST_COUNT] = {"m",     "m", "rad", "m/s", "m/s",
                                                  "rad/s", "m", "rad", "m/s", "rad/s"};

// the initial box: --box initial.KEY=[a,b] over the config's initial state; 2 with the message
static int parse_boxes(const ExportArgs *a, const State *init, double lo[ST_COUNT],
                       double hi[ST_COUNT]) {
    for (int i = 0; i < ST_COUNT; i++) {
        lo[i] = hi[i] = init->s[i];
    }
    for (int k = 0; k < a->words.nbox; k++) {
        const char *b = a->words.box[k], *eq = strchr(b, '=');
        int idx = -1;
        for (int i = 0; eq && i < ST_COUNT; i++) {
            size_t n = strlen(state_names[i]);
            if ((size_t)(eq - b) == 8 + n && strncmp(b, "initial.", 8) == 0 &&
                strncmp(b + 8, state_names[i], n) == 0) {
                idx = i;
            }
        }
        if (idx < 0) {
            fprintf(stderr,
                    PROG ": --box %s: not an initial-state key (initial.x_q, initial.z_q, "
                         "initial.theta, initial.xdot_q, initial.zdot_q, initial.thetadot, "
                         "initial.l, initial.phi, initial.ldot, initial.phidot)\n",
                    b);
            return 2;
        }
        double x, y;
        int used = 0;
        if (sscanf(eq + 1, " [ %lf , %lf ] %n", &x, &y, &used) != 2 || eq[1 + used] != '\0' ||
            !isfinite(x) || !isfinite(y)) {
            fprintf(stderr, PROG ": --box %s: expected KEY=[a,b] with two finite numbers\n", b);
            return 2;
        }
        if (x > y) {
            fprintf(stderr, PROG ": --box %s: the range is empty (%s > %s)\n", b, nf(x), nf(y));
            return 2;
        }
        lo[idx] = x;
        hi[idx] = y;
    }
    return 0;
}

// the set of the plant's input j that keeps its command within [cmin, cmax]
static void input_bounds(double off, double sc, double cmin, double cmax, double *ulo,
                         double *uhi) {
    double a = (cmin - off) / sc, b = (cmax - off) / sc;
    *ulo = sc > 0 ? a : b;
    *uhi = sc > 0 ? b : a;
}

static void write_spec(FILE *f, const ExportArgs *a, const Config *cfg, const ArchWiring *w,
                       const double *lo, const double *hi, double horizon, const char *netname,
                       const char *sha) {
    const SimDef *d = &cfg->sim;
    const Params *p = &d->params;
    const NnSpec *sp = &d->nn;
    const SafetyLimits *sl = &d->safety;
    fprintf(f, "quadtether closed loop: %s%s%s\n\n", a->config, a->scenario ? " with " : "",
            a->scenario ? a->scenario : "");
    fputs("Initial states:\n", f);
    for (int i = 0; i < ST_COUNT; i++) {
        if (lo[i] == hi[i]) {
            fprintf(f, "x%d = %s", i + 1, nf(lo[i]));
        } else {
            fprintf(f, "x%d = [%s, %s]", i + 1, nf(lo[i]), nf(hi[i]));
        }
        fprintf(f, "    (%s [%s])\n", state_names[i], state_units[i]);
    }
    fprintf(f, "\nt = %s seconds\ncontrol period = %s s (%s steps)\n", nf(horizon), nf(w->period),
            nf(horizon / w->period));
    fputs("\nController: u = N(observe(x)) at t = 0, period, 2 period, ..., held in between.\n", f);
    fprintf(f, "  N: %s (SHA-256 %s), %d inputs, %d outputs\n", netname, sha, sp->nin, sp->nout);
    const char *un[NN_IO_MAX];
    arch_input_names(d, w, un);
    for (int j = 0; j < w->nu; j++) {
        fprintf(f, "  u%d: network output %d -> %s = %s + %s * u%d\n", j + 1, j + 1, un[j],
                nf(sp->out_offset[j]), nf(sp->out_scale[j]), j + 1);
    }
    if (w->ul_held) {
        fprintf(f, "  u_l = %s m/s, held (controller.pid.l gains 0)\n", nf(w->ul_value));
    }
    fputs("  observe(x): the network's inputs (observe.m, observe() in dynamics.c, in1.. in "
          "dynamics.txt)\n",
          f);
    fputs("\nProperty (the config's safety rules as sets; each must hold at every time in "
          "[0, t]):\n",
          f);
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        const char *name = event_info[safety_rules[k].kind].name;
        switch ((SafetyRule)k) {
        case SAFETY_RULE_SWING:
            fprintf(f, "%s: -%s <= x8 <= %s    (safety.swing_max)\n", name, nf(sl->swing_max),
                    nf(sl->swing_max));
            break;
        case SAFETY_RULE_TILT:
            fprintf(f, "%s: -%s <= x3 <= %s    (safety.tilt_max)\n", name, nf(sl->tilt_max),
                    nf(sl->tilt_max));
            break;
        case SAFETY_RULE_TENSION:
            fprintf(f, "%s: Q(x, u) >= %s    (safety.tension_min; Q in dynamics.txt)\n", name,
                    nf(sl->tension_min));
            break;
        case SAFETY_RULE_OVERLOAD:
            fprintf(f, "%s: Q(x, u) <= %s    (safety.tension_max)\n", name, nf(sl->tension_max));
            break;
        case SAFETY_RULE_ALTITUDE:
            if (p->ground) {
                fprintf(f,
                        "%s: x2 >= %s or |x1 - %s| <= %s    (safety.altitude_min over "
                        "world.ground, away from the pad)\n",
                        name, nf(p->ground_z + sl->altitude_min), nf(d->pad_x), nf(sl->pad_radius));
            } else {
                fprintf(f, "%s: none (world.ground none)\n", name);
            }
            break;
        case SAFETY_RULE_TOUCHDOWN:
            fprintf(f, "%s: not exported (judged at a ground contact, which the ODE has not)\n",
                    name);
            break;
        default:
            fprintf(f, "%s: not exported (a time spent at an actuator limit, not a set)\n", name);
            break;
        }
    }
    fputs("\nAssumptions: the ODE is quadtether's model (src/core/dynamics.c) only where\n", f);
    fputs("taut: Q(x, u) > 0 (the rope is taut; the model is the taut-rope closed form)\n", f);
    double tmax = p->thrust_max;
    if (w->rotors) {
        for (int i = 0; i < 4; i++) {
            int j = w->cmd[NN_OUT_T1 + i];
            double a0, b0;
            input_bounds(sp->out_offset[j], sp->out_scale[j], 0.0, tmax, &a0, &b0);
            fprintf(f, "rotor %d: %s <= u%d <= %s (0 <= T%d <= %s N, rotors.thrust_max)\n", i + 1,
                    nf(a0), j + 1, nf(b0), i + 1, nf(tmax));
        }
    } else {
        fprintf(f,
                "rotors: 0 <= T_tot/4 -+ tau/(4 d) <= %s N with d = %s (the mixer gives "
                "T_tot and tau unclipped)\n",
                nf(tmax), nf(p->d));
    }
    if (!w->ul_held) {
        int j = w->cmd[NN_OUT_UL];
        double a0, b0;
        input_bounds(sp->out_offset[j], sp->out_scale[j], -p->winch_rate_max, p->winch_rate_max,
                     &a0, &b0);
        fprintf(f, "winch: %s <= u%d <= %s (|u_l| <= %s m/s, winch.rate_max)\n", nf(a0), j + 1,
                nf(b0), nf(p->winch_rate_max));
    }
    fprintf(f, "rope: %s <= x7 <= %s (winch.length_min, winch.length_max)\n", nf(p->length_min),
            nf(p->length_max));
    if (p->ground) {
        fprintf(f, "ground: no contact (x2 > %s, and the payload above %s)\n",
                nf(p->ground_z + p->gear), nf(p->ground_z));
    }
    fputs("Outside them the simulator clips the commands, stops the rope or lets it go slack.\n",
          f);
}

static void write_readme(FILE *f, const ExportArgs *a, const ArchWiring *w, const Config *cfg,
                         const char *netname, const char *nnetname, const char *nnet_why,
                         const char *sha) {
    const SimDef *d = &cfg->sim;
    fprintf(f, "quadtether export --format arch: %s%s%s\n\n", a->config,
            a->scenario ? " with " : "", a->scenario ? a->scenario : "");
    fputs("A quadcopter (x_q, z_q, pitch theta) carrying a package on a winched rope (length l,\n"
          "swing phi) in the vertical plane, flown by a neural network that drives the\n"
          "actuators directly, as an ARCH-COMP AINNCS benchmark: the plant is one continuous\n"
          "ODE dx/dt = f(x, u) and the network is evaluated every control period on the state\n"
          "and held in between. The model is the taut rope with the closed-form tension only\n"
          "(PHYSICS.md of quadtether); where the rope would go slack (Q <= 0) the ODE no longer\n"
          "describes the simulator. Winch: ",
          f);
    fputs(d->params.winch == WINCH_FIRST_ORDER ? "first order, l'' = omega (u_l - l').\n"
                                               : "algebraic, l' = u_l held (l'' = 0).\n",
          f);
    fputs("\nState x1..x10 = x_q, z_q, theta, xdot_q, zdot_q, thetadot, l, phi, ldot, phidot\n"
          "(SI units, radians; z up, theta counter-clockwise, phi > 0 with the package to +x).\n",
          f);
    const char *un[NN_IO_MAX];
    arch_input_names(d, w, un);
    fputs("Inputs = the network's raw outputs (their offsets and scales are in the equations):\n",
          f);
    for (int j = 0; j < w->nu; j++) {
        fprintf(f, "  u%d -> %s\n", j + 1, un[j]);
    }
    fputc('\n', f);
    fputs("Files\n", f);
    fputs("  specification.txt  initial box, horizon, control period, the safety rules as sets,\n"
          "                     and the assumptions under which the ODE is the simulator's\n"
          "  dynamics.c         dynamics(x, u, dx), tension(x, u) and observe(x, in) in plain C\n"
          "  dynamics.m         function dx = dynamics(x, u) (CORA, NNV); tension.m, observe.m\n"
          "  dynamics.txt       dx1..dx10, Q and in1.. as expressions in x1..x10, u1.. with every\n"
          "                     constant written out (POLAR / Flow* ODE strings, JuliaReach)\n",
          f);
    fprintf(f,
            "  %-18s the network, the same bytes the simulator flies, SHA-256\n"
            "                     %s\n",
            netname, sha);
    if (nnetname != NULL) {
        fprintf(f, "  %-18s the same network in sisl/NNet text, float32 weights exact (%%.9g)\n",
                nnetname);
    } else {
        fprintf(f, "  (no .nnet: %s)\n", nnet_why);
    }
    fputs(
        "\nThe network reads observe(x), not x: its inputs are the configured signals\n"
        "(controller.nn.inputs) minus their offsets over their scales. For a tool that feeds\n"
        "the state to the network, compose observe with the first layer (it is affine when\n"
        "the signals are states, references and errors).\n"
        "\nCross-check\n"
        "  CORA:  sys = nonlinearSys(@dynamics); nn = neuralNetwork.readONNXNetwork(ONNX);\n"
        "         with observe as a preprocessing of the state, neurNetContrSys(sys, nn, period)\n"
        "  NNV:   NonLinearODE(10, nu, @dynamics, reachStep, period, eye(10)) and the ONNX\n"
        "  JuliaReach (ClosedLoopReachability.jl): the right-hand sides of dynamics.txt in an\n"
        "         @taylorize function, read_NNet on the .nnet (or the ONNX), period as the\n"
        "         ControlledPlant's sampling time\n"
        "  POLAR: dx1..dx10 of dynamics.txt as the ODE strings, the network converted from the\n"
        "         .nnet or ONNX to POLAR's format, the control period as the step\n"
        "Then compare the reached sets with quadtether's own flights: quadtether run with the\n"
        "same config from corners of the initial box.\n",
        f);
}

// the configured network file's bytes (to free), checked against the SHA-256 of what the
// config loaded, with its hex SHA-256 and its base name; NULL with the message printed
static unsigned char *net_bytes(const Config *cfg, size_t *len, char sha[65], char *name,
                                size_t namesz) {
    char err[512];
    unsigned char *bytes = (unsigned char *)cfg_read_all(cfg->nn_model_path, len, err, sizeof err);
    if (bytes == NULL) {
        fprintf(stderr, PROG ": %s\n", err);
        return NULL;
    }
    nn_sha256_hex(bytes, *len, sha);
    if (strcmp(sha, cfg->nn_info.sha256) != 0) {
        fprintf(stderr, PROG ": %s: the file changed since it was loaded\n", cfg->nn_model_path);
        free(bytes);
        return NULL;
    }
    const char *base = strrchr(cfg->nn_model_path, '/');
    snprintf(name, namesz, "%s", base ? base + 1 : cfg->nn_model_path);
    return bytes;
}

static int export_arch(const ExportArgs *a, const Config *cfg) {
    const SimDef *d = &cfg->sim;
    char err[512];
    ArchWiring w;
    if (a->out == NULL) {
        fprintf(stderr, PROG " export: --format arch needs --out DIR\n");
        return 2;
    }
    if (a->words.nat > 0 || a->words.nreq > 0 || a->timeout != NULL) {
        fprintf(stderr, PROG " export: --at, --require and --timeout are for --format vnnlib\n");
        return 2;
    }
    if (arch_wiring(d, &w, err, sizeof err) != 0) {
        fprintf(stderr, PROG " export: cannot export as one ODE: %s\n", err);
        return 2;
    }
    double lo[ST_COUNT], hi[ST_COUNT];
    if (parse_boxes(a, &d->initial, lo, hi) != 0) {
        return 2;
    }
    if (d->params.winch == WINCH_ALGEBRAIC &&
        (lo[ST_LD] != w.ul_value || hi[ST_LD] != w.ul_value)) {
        fprintf(stderr,
                PROG " export: winch.model algebraic: initial.ldot must be the held u_l (%s), "
                     "or the rope's impulse at t = 0 jumps the state\n",
                nf(w.ul_value));
        return 2;
    }
    if (lo[ST_L] <= 0.0) {
        fprintf(stderr, PROG ": --box initial.l: the rope length must stay above 0\n");
        return 2;
    }
    double horizon = d->duration;
    if (a->horizon != NULL && (cli_double("--horizon", a->horizon, &horizon) != 0 ||
                               !(horizon > 0.0) || !isfinite(horizon))) {
        if (horizon <= 0.0 || !isfinite(horizon)) {
            fprintf(stderr, PROG ": --horizon: expected a time > 0, got '%s'\n", a->horizon);
        }
        return 2;
    }
    // the network: its bytes, checked against what the config loaded
    size_t len = 0;
    char sha[65], netname[CFG_PATH_MAX], nnetname[CFG_PATH_MAX + 8];
    unsigned char *bytes = net_bytes(cfg, &len, sha, netname, sizeof netname);
    if (bytes == NULL) {
        return 1;
    }
    char why[256] = "";
    bool nnet = cfg->nn_info.format == NN_FORMAT_ONNX &&
                nn_nnet_write(d->nn.net, NULL, why, sizeof why) == 0;
    if (cfg->nn_info.format != NN_FORMAT_ONNX) {
        snprintf(why, sizeof why, "the network file is the .nnet itself");
    }
    snprintf(nnetname, sizeof nnetname, "%.*s.nnet",
             (int)(strrchr(netname, '.') ? strrchr(netname, '.') - netname : (long)strlen(netname)),
             netname);

    // an unwritable folder is bad input: exit 2
    int rc = assure_cli_mkdir(a->out) != 0 ? 2 : 0;
    if (rc != 0) {
        free(bytes);
        return rc;
    }
    Folder fo = {.dir = a->out};
    FILE *f;
    rc = 2;
    bool ok = true;
    if ((f = folder_open(&fo, "README.txt")) == NULL) {
        goto fail;
    }
    write_readme(f, a, &w, cfg, netname, nnet ? nnetname : NULL, why, sha);
    if ((f = folder_open(&fo, "specification.txt")) == NULL) {
        goto fail;
    }
    write_spec(f, a, cfg, &w, lo, hi, horizon, netname, sha);
    if ((f = folder_open(&fo, "dynamics.c")) == NULL) {
        goto fail;
    }
    fprintf(f,
            "// quadtether closed loop (%s): the taut-rope plant, written by quadtether export.\n"
            "// x[0..9] = x_q, z_q, theta, xdot_q, zdot_q, thetadot, l, phi, ldot, phidot;\n"
            "// u[0..%d] = the network's raw outputs (specification.txt). Link with -lm.\n"
            "#include <math.h>\n\n"
            "void dynamics(const double x[10], const double u[%d], double dx[10]);\n"
            "double tension(const double x[10], const double u[%d]);\n"
            "void observe(const double x[10], double in[%d]);\n\n",
            a->config, w.nu - 1, w.nu, w.nu, d->nn.nin);
    ok &= arch_write_model(d, &w, ARCH_LANG_C, NULL, f) == 0;
    static const char *const mfiles[][2] = {
        {"dynamics.m", "dynamics"}, {"tension.m", "tension"}, {"observe.m", "observe"}};
    for (int k = 0; k < 3 && ok; k++) {
        if ((f = folder_open(&fo, mfiles[k][0])) == NULL) {
            goto fail;
        }
        fprintf(f, "%% quadtether closed loop (%s), written by quadtether export: %s\n", a->config,
                k == 0   ? "dx = dynamics(x, u), x the 10 states, u the network's raw outputs"
                : k == 1 ? "the rope tension Q [N] (the rope is taut while Q > 0)"
                         : "the network's inputs for state x");
        ok &= arch_write_model(d, &w, ARCH_LANG_MATLAB, mfiles[k][1], f) == 0;
    }
    if (ok && (f = folder_open(&fo, "dynamics.txt")) == NULL) {
        goto fail;
    }
    if (ok) {
        fprintf(f,
                "# quadtether closed loop (%s), written by quadtether export.\n"
                "# x1..x10 = x_q, z_q, theta, xdot_q, zdot_q, thetadot, l, phi, ldot, phidot;\n"
                "# u1..u%d = the network's raw outputs; in1..in%d = the network's inputs.\n"
                "# One line each: dxI = f_I(x, u), Q = the tension, inJ = observe_J(x).\n",
                a->config, w.nu, d->nn.nin);
        ok &= arch_write_model(d, &w, ARCH_LANG_TEXT, NULL, f) == 0;
    }
    if (ok && (f = folder_open(&fo, netname)) == NULL) {
        goto fail;
    }
    if (ok) {
        fwrite(bytes, 1, len, f);
    }
    if (ok && nnet) {
        if ((f = folder_open(&fo, nnetname)) == NULL) {
            goto fail;
        }
        ok &= nn_nnet_write(d->nn.net, f, err, sizeof err) == 0;
    }
    if (!ok) {
        fprintf(stderr, PROG ": %s: out of memory or a write failed\n", a->out);
        rc = 1;
        goto fail;
    }
    free(bytes);
    rc = folder_commit(&fo);
    if (rc == 0) {
        printf("wrote %s/: README.txt specification.txt dynamics.c dynamics.m tension.m "
               "observe.m dynamics.txt %s%s%s\n",
               a->out, netname, nnet ? " " : "", nnet ? nnetname : "");
    }
    return rc;
fail:
    folder_abort(&fo);
    free(bytes);
    return rc;
}

// --- the vnnlib format ----------------------------------------------------------------------

// the folder VNN-COMP's tools take: the network as the simulator flies it (the same bytes),
// property.vnnlib and instances.csv naming the two
static int export_vnnlib(const ExportArgs *a, const Config *cfg) {
    const NnSpec *spec = &cfg->sim.nn;
    if (a->out == NULL) {
        fprintf(stderr, PROG " export: --format vnnlib needs --out DIR\n");
        return 2;
    }
    if (a->horizon != NULL) {
        fprintf(stderr, PROG " export: --horizon is for --format arch (a VNN-LIB property is "
                             "one evaluation of the network)\n");
        return 2;
    }
    if (spec->net == NULL) {
        fprintf(stderr, PROG " export: --format vnnlib needs a network (controller.nn.model)\n");
        return 2;
    }
    VerifyProperty prop;
    if (verify_cli_property(spec, &a->words, &prop) != 0) {
        return 2;
    }
    double timeout = 60.0;
    if (a->timeout != NULL && (cli_double("--timeout", a->timeout, &timeout) != 0 ||
                               !(timeout > 0.0) || !isfinite(timeout))) {
        if (!(timeout > 0.0) || !isfinite(timeout)) {
            fprintf(stderr, PROG ": --timeout: expected a time > 0, got '%s'\n", a->timeout);
        }
        return 2;
    }
    size_t len = 0;
    char sha[65], netname[CFG_PATH_MAX], err[512];
    unsigned char *bytes = net_bytes(cfg, &len, sha, netname, sizeof netname);
    if (bytes == NULL) {
        return 1;
    }
    char comment[CFG_PATH_MAX + 128], row[2 * CFG_PATH_MAX + 64];
    snprintf(comment, sizeof comment, "quadtether export: %s, SHA-256 %s", netname, sha);
    long n = verify_vnnlib(spec, &prop, comment, NULL, 0, err, sizeof err);
    char *text = n >= 0 ? malloc((size_t)n + 1) : NULL;
    int rc = 2;
    if (n < 0) {
        fprintf(stderr, PROG " export: %s\n", err);
        goto out;
    }
    if (text == NULL) {
        fprintf(stderr, PROG ": out of memory\n");
        rc = 1;
        goto out;
    }
    verify_vnnlib(spec, &prop, comment, text, (size_t)n + 1, err, sizeof err);
    if (verify_instances_row(netname, "property.vnnlib", timeout, row, sizeof row) < 0) {
        fprintf(stderr, PROG " export: %s: instances.csv cannot hold a name with a comma\n",
                netname);
        goto out;
    }
    if (assure_cli_mkdir(a->out) != 0) {
        goto out;
    }
    Folder fo = {.dir = a->out};
    FILE *f[3] = {folder_open(&fo, netname), NULL, NULL};
    f[1] = f[0] ? folder_open(&fo, "property.vnnlib") : NULL;
    f[2] = f[1] ? folder_open(&fo, "instances.csv") : NULL;
    if (f[2] == NULL) {
        folder_abort(&fo);
        goto out;
    }
    fwrite(bytes, 1, len, f[0]);
    fputs(text, f[1]);
    fputs(row, f[2]);
    rc = folder_commit(&fo);
    if (rc == 0) {
        printf("wrote %s/: %s property.vnnlib instances.csv\n", a->out, netname);
    }
out:
    free(text);
    free(bytes);
    return rc;
}

// --- the command ------------------------------------------------------------------------------

int cmd_export(int argc, char **argv) {
    char **rest = calloc((size_t)argc + 1, sizeof *rest);
    Config *cfg = malloc(sizeof *cfg);
    int nrest = 0, rc = 1;
    ExportArgs a = {0};
    char usage[4096];
    size_t ul = (size_t)snprintf(usage, sizeof usage, "%s", export_usage_head);
    for (int k = 0; k < EXPORT_FORMATS && ul < sizeof usage; k++) {
        ul += (size_t)snprintf(usage + ul, sizeof usage - ul, "  %-6s %s\n         %s\n",
                               export_formats[k].name, export_formats[k].needs,
                               export_formats[k].what);
    }
    if (ul < sizeof usage) {
        snprintf(usage + ul, sizeof usage - ul, "%s", export_usage_tail);
    }
    if (rest == NULL || cfg == NULL) {
        fprintf(stderr, PROG ": out of memory\n");
        goto out;
    }
    // the repeatable --box, --at and --require out of the way of cli_parse
    if (verify_cli_words(argc, argv, &a.words, rest, &nrest) != 0) {
        rc = 2;
        goto out;
    }
    CliCommon common = {0};
    const char *format = NULL;
    const CliOpt opts[] = {
        {"--format", &format, NULL},
        {"--out", &a.out, NULL},
        {"--horizon", &a.horizon, NULL},
        {"--timeout", &a.timeout, NULL},
        {0},
    };
    int pr = cli_parse(nrest, rest, "export", usage, &common, opts);
    if (pr != 0) {
        rc = pr == 1 ? 0 : 2;
        goto out;
    }
    rc = 2;
    const ExportFormat *fmt = NULL;
    for (int k = 0; k < EXPORT_FORMATS; k++) {
        fmt = format && strcmp(format, export_formats[k].name) == 0 ? &export_formats[k] : fmt;
    }
    if (fmt == NULL) {
        char names[256] = "";
        for (int k = 0; k < EXPORT_FORMATS; k++) {
            snprintf(names + strlen(names), sizeof names - strlen(names), "%s%s", k ? ", " : "",
                     export_formats[k].name);
        }
        fprintf(stderr, PROG " export: %s%s%s (formats: %s)\n",
                format ? "unknown format '" : "give --format F", format ? format : "",
                format ? "'" : "", names);
        goto out;
    }
    a.config = common.config ? common.config : "config.yaml";
    a.scenario = common.scenario;
    rc = cli_load_config(&common, NULL, NULL, cfg, NULL);
    if (rc != 0) {
        goto out_cfg;
    }
    rc = fmt->write(&a, cfg);
out_cfg:
    cfg_fini(cfg);
out:
    free(cfg);
    free(rest);
    return rc;
}
