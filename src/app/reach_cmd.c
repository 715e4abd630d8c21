// quadtether verify: a sound enclosure of every flight from a box of initial states and
// parameters (src/reach), a verdict per safety rule, the counterexample of a broken one as an
// overlay that run, render and live replay, the enclosure for render --reach.
#include "commands.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "assure/assure.h"
#include "assure_cli.h"
#include "cli.h"
#include "io/json.h"
#include "io/outfile.h"
#include "reach/reach.h"
#include "reach/sample.h"

static const char verify_usage[] =
    "usage: " PROG " verify --config F [--scenario S] --box KEY=[a,b] ... --horizon T\n"
    "                        [--rule NAME ...] [--splits N] [--jobs J] [--out DIR]\n"
    "                        [--summary text|json] [--sample N] [--search N] [--seed S]\n"
    "Prove that every flight from the box keeps the safety rules over the horizon, in\n"
    "continuous time, with the config's controller (the PID cascade, a network, or a network\n"
    "over the cascade): a sound enclosure of the flow (a validated Taylor method with outward\n"
    "rounding, the network bounded as verify-net bounds it), split where it grows too loose.\n"
    "Taut-rope model, no disturbances; README \"Closed-loop reachability\".\n"
    "\n"
    "  --box KEY=[a,b]   a side of the box (repeatable): initial.x_q, initial.z_q,\n"
    "                    initial.theta, initial.xdot_q, initial.zdot_q, initial.thetadot,\n"
    "                    initial.l, initial.phi, initial.ldot, initial.phidot, model.m_q,\n"
    "                    model.m_p, model.I_q, model.g, model.d, winch.omega\n"
    "  --horizon T       seconds (default sim.duration)\n"
    "  --rule NAME       swing_limit, tension_low, overload, tilt_limit, saturation_long, taut\n"
    "                    (Q > 0 throughout); repeatable; default all of them\n"
    "  --splits N        the most times a side is halved on the way to a sub-box (default\n"
    "                    10, 0..30)\n"
    "  --jobs J          threads (default: the processors)\n"
    "  --out DIR         output folder (default verify): reach.csv (the enclosure over time),\n"
    "                    result.csv (ARCH-COMP: benchmark,instance,result,time), summary.json,\n"
    "                    counterexample_RULE.yaml for a broken rule (replay with run|render|live\n"
    "                    --config F --scenario DIR/counterexample_RULE.yaml)\n"
    "  --summary FORMAT  text (default) or json on stdout\n"
    "  --sample N        then fly N random flights from the box with the simulator and check\n"
    "                    that none leaves the enclosure or breaks a verified rule\n"
    "  --search N        flights the counterexample search tries (default 64 before and 256\n"
    "                    after the enclosure)\n"
    "  --seed S          the random flights' seed (default 1)\n"
    "  --config, --scenario, --set as for run\n"
    "\n"
    "Exit status: 0 when it ran to a verdict of any kind, 1 runtime failure (or a sampled\n"
    "flight that contradicts the enclosure), 2 usage or config error (nothing written).\n";

typedef enum { V_VERIFIED, V_FALSIFIED, V_UNKNOWN, V_SKIPPED } Verdict;
static const char *const verdict_names[] = {"verified", "falsified", "unknown", "not judged"};

#define BOX_TEXT_MAX 160

static char vary_opt[] = "--vary";

typedef struct {
    Verdict v[REACH_RULE_COUNT];
    double cex[REACH_RULE_COUNT][RG_MAX]; // the counterexample's point
    double cex_margin[REACH_RULE_COUNT];
    double cex_t[REACH_RULE_COUNT];
    char cex_path[REACH_RULE_COUNT][CFG_PATH_MAX + 64];
} Verdicts;

// KEY=[a,b] into the box (side q) and its vary text KEY=range(a,b). Prints and returns 2 on
// a bad one.
static int parse_box(const char *text, ReachBox *box, char *vtext, size_t vsz) {
    const char *eq = strchr(text, '=');
    if (eq == NULL || eq == text) {
        fprintf(stderr, PROG ": --box %s: expected KEY=[a,b]\n", text);
        return 2;
    }
    char key[96];
    size_t kl = (size_t)(eq - text);
    if (kl >= sizeof key) {
        fprintf(stderr, PROG ": --box %s: no such key\n", text);
        return 2;
    }
    memcpy(key, text, kl);
    key[kl] = '\0';
    int row = reach_key_find(key);
    if (row < 0) {
        fprintf(stderr,
                PROG ": --box %s: verify ranges over initial.* (the ten states) and model.m_q, "
                     "model.m_p, model.I_q, model.g, model.d, winch.omega, not '%s'\n",
                text, key);
        return 2;
    }
    for (int q = 0; q < box->n; q++) {
        if (box->key[q] == row) {
            fprintf(stderr, PROG ": --box %s: %s has a side already\n", text, key);
            return 2;
        }
    }
    if (box->n >= RG_MAX) {
        fprintf(stderr, PROG ": --box %s: at most %d sides\n", text, RG_MAX);
        return 2;
    }
    const char *v = eq + 1;
    char *end;
    while (*v == ' ') {
        v++;
    }
    double a = NAN, b = NAN;
    bool ok = *v == '[';
    if (ok) {
        a = strtod(v + 1, &end);
        ok = end != v + 1;
        v = end;
        while (ok && *v == ' ') {
            v++;
        }
        ok = ok && *v == ',';
        if (ok) {
            b = strtod(v + 1, &end);
            ok = end != v + 1;
            v = end;
            while (ok && *v == ' ') {
                v++;
            }
            ok = ok && v[0] == ']' && v[1] == '\0';
        }
    }
    if (!ok || !isfinite(a) || !isfinite(b)) {
        fprintf(stderr, PROG ": --box %s: expected %s=[a,b] with two finite numbers\n", text, key);
        return 2;
    }
    if (a > b) {
        fprintf(stderr, PROG ": --box %s: the lower end %.6g is above the upper %.6g\n", text, a,
                b);
        return 2;
    }
    box->key[box->n] = row;
    box->lo[box->n] = a;
    box->hi[box->n] = b;
    box->n++;
    snprintf(vtext, vsz, "%s=range(%.17g,%.17g)", key, a, b);
    return 0;
}

// the widths of the drone's and the payload's position hulls over time: least and largest
static void widths(const ReachResult *r, double w[4]) {
    w[0] = w[2] = INFINITY;
    w[1] = w[3] = 0.0;
    for (long k = 0; k < r->nrows; k++) {
        const ReachRow *rw = &r->rows[k];
        double d = fmax(rw->xq.hi - rw->xq.lo, rw->zq.hi - rw->zq.lo);
        double p = fmax(rw->xp.hi - rw->xp.lo, rw->zp.hi - rw->zp.lo);
        w[0] = fmin(w[0], d), w[1] = fmax(w[1], d);
        w[2] = fmin(w[2], p), w[3] = fmax(w[3], p);
    }
}

static int write_rows(const char *path, const ReachResult *r, char *err, size_t errsz) {
    IoOut o = {0};
    if (io_out_open(&o, path, 0, err, errsz) != 0) {
        return -1;
    }
    fputs("# quadtether reach v1\n"
          "t0,t1,x_q_lo,x_q_hi,z_q_lo,z_q_hi,x_p_lo,x_p_hi,z_p_lo,z_p_hi,phi_lo,phi_hi,q_lo,q_hi\n",
          o.f);
    for (long k = 0; k < r->nrows; k++) {
        const ReachRow *w = &r->rows[k];
        fprintf(o.f,
                "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
                "%.17g\n",
                w->t0, w->t1, w->xq.lo, w->xq.hi, w->zq.lo, w->zq.hi, w->xp.lo, w->xp.hi, w->zp.lo,
                w->zp.hi, w->phi.lo, w->phi.hi, w->q.lo, w->q.hi);
    }
    return io_out_commit(&o, err, errsz);
}

// a rule's bound in words: what the enclosure keeps the rule's quantity within
static void bound_text(const SimDef *def, int r, double margin, char *buf, size_t n) {
    const SafetyLimits *l = &def->safety;
    switch ((ReachRule)r) {
    case REACH_SWING:
        snprintf(buf, n, "|phi| <= %.4g rad (limit %.4g)", l->swing_max - margin, l->swing_max);
        break;
    case REACH_TILT:
        snprintf(buf, n, "|theta| <= %.4g rad (limit %.4g)", l->tilt_max - margin, l->tilt_max);
        break;
    case REACH_TENSION:
        snprintf(buf, n, "Q >= %.4g N (limit %.4g)", l->tension_min + margin, l->tension_min);
        break;
    case REACH_OVERLOAD:
        snprintf(buf, n, "Q <= %.4g N (limit %.4g)", l->tension_max - margin, l->tension_max);
        break;
    case REACH_SATURATION:
        snprintf(buf, n, "saturated runs <= %.4g s (limit %.4g)", l->saturation_time_max - margin,
                 l->saturation_time_max);
        break;
    case REACH_TAUT:
        snprintf(buf, n, "Q >= %.4g N (limit > 0)", margin);
        break;
    default:
        buf[0] = '\0';
        break;
    }
}

typedef struct {
    const Config *cfg;
    const char *cfg_path;
    const ReachProblem *pr;
    const ReachResult *res; // NULL: no enclosure computed
    const Verdicts *vd;
    const ReachSampled *smp; // NULL: no sampling
    long nsample;
    double wall;
    int jobs;
} Report;

static void report_json(FILE *f, const Report *rp) {
    const ReachProblem *pr = rp->pr;
    const ReachResult *res = rp->res;
    fprintf(f, "{\"benchmark\": \"%s\", \"horizon\": ", rp->cfg->scenario_name);
    io_json_num(f, IO_JSON_EXACT, pr->horizon);
    fputs(", \"box\": {", f);
    for (int q = 0; q < pr->box.n; q++) {
        fprintf(f, "%s\"%s\": [", q ? ", " : "", reach_keys[pr->box.key[q]].key);
        io_json_num(f, IO_JSON_EXACT, pr->box.lo[q]);
        fputs(", ", f);
        io_json_num(f, IO_JSON_EXACT, pr->box.hi[q]);
        fputs("]", f);
    }
    fputs("}, \"rules\": {", f);
    bool first = true;
    for (int r = 0; r < REACH_RULE_COUNT; r++) {
        if (!(pr->rules >> r & 1u)) {
            continue;
        }
        const Verdicts *vd = rp->vd;
        fprintf(f, "%s\"%s\": {\"result\": \"%s\"", first ? "" : ", ", reach_rule_name(r),
                verdict_names[vd->v[r]]);
        first = false;
        if (res != NULL && vd->v[r] == V_VERIFIED) {
            fputs(", \"margin\": ", f);
            io_json_num(f, 10, res->margin[r]);
            fputs(", \"t\": ", f);
            io_json_num(f, 10, res->t_margin[r]);
        } else if (res != NULL && vd->v[r] == V_UNKNOWN) {
            fputs(", \"t_cross\": ", f);
            io_json_num(f, 10, res->t_cross[r]);
            fputs(", \"margin_at_cross\": ", f);
            io_json_num(f, 10, res->m_cross[r]);
        }
        if (vd->v[r] == V_FALSIFIED) {
            fputs(", \"counterexample\": {", f);
            for (int q = 0; q < pr->box.n; q++) {
                fprintf(f, "%s\"%s\": ", q ? ", " : "", reach_keys[pr->box.key[q]].key);
                io_json_num(f, IO_JSON_EXACT, vd->cex[r][q]);
            }
            fputs("}, \"margin\": ", f);
            io_json_num(f, 10, vd->cex_margin[r]);
            fputs(", \"t\": ", f);
            io_json_num(f, 10, vd->cex_t[r]);
            fprintf(f, ", \"overlay\": \"%s\"", vd->cex_path[r]);
        }
        fputs("}", f);
    }
    fputs("}", f);
    if (res != NULL) {
        double w[4];
        widths(res, w);
        fprintf(f, ", \"boxes\": %ld, \"leaves\": %ld, \"leaves_verified\": %ld, \"depth\": %d",
                res->boxes, res->leaves, res->leaves_proved, res->depth_used);
        fputs(", \"share_verified\": ", f);
        io_json_num(f, 6, res->share_proved);
        fprintf(f, ", \"complete\": %s, \"model_note\": \"%s\", \"widths\": {\"drone\": [",
                res->complete ? "true" : "false", res->why);
        io_json_num(f, 6, w[0]);
        fputs(", ", f);
        io_json_num(f, 6, w[1]);
        fputs("], \"package\": [", f);
        io_json_num(f, 6, w[2]);
        fputs(", ", f);
        io_json_num(f, 6, w[3]);
        fputs("]}, \"box_steps_per_s\": ", f);
        io_json_num(f, 6, res->steps_per_s);
    }
    if (rp->smp != NULL) {
        fprintf(f, ", \"sampled\": {\"flights\": %ld, \"outside\": %ld, \"failed\": %ld}",
                rp->nsample, rp->smp->outside, rp->smp->failed);
    }
    fputs(", \"jobs\": ", f);
    fprintf(f, "%d, \"wall_s\": ", rp->jobs);
    io_json_num(f, 6, rp->wall);
    fputs("}\n", f);
}

static void report_text(FILE *f, const Report *rp) {
    const ReachProblem *pr = rp->pr;
    const ReachResult *res = rp->res;
    const Verdicts *vd = rp->vd;
    fprintf(f, "verify %s: %.4g s from", rp->cfg->scenario_name, pr->horizon);
    for (int q = 0; q < pr->box.n; q++) {
        fprintf(f, "%s %s in [%.6g, %.6g]", q ? "," : "", reach_keys[pr->box.key[q]].key,
                pr->box.lo[q], pr->box.hi[q]);
    }
    fputs("\n", f);
    for (int r = 0; r < REACH_RULE_COUNT; r++) {
        if (!(pr->rules >> r & 1u)) {
            continue;
        }
        char b[160];
        fprintf(f, "  %-12s %-10s ", reach_rule_name(r), verdict_names[vd->v[r]]);
        if (vd->v[r] == V_FALSIFIED) {
            fputs("the flight from", f);
            for (int q = 0; q < pr->box.n; q++) {
                fprintf(f, "%s %s = %.6g", q ? "," : "", reach_keys[pr->box.key[q]].key,
                        vd->cex[r][q]);
            }
            fprintf(f, " breaks it at t = %.4g s (margin %.4g %s)\n", vd->cex_t[r],
                    vd->cex_margin[r], reach_rule_unit(r));
            fprintf(f, "               replay: " PROG " run --config %s --scenario %s\n",
                    rp->cfg_path, vd->cex_path[r]);
        } else if (res != NULL && vd->v[r] == V_VERIFIED) {
            bound_text(&rp->cfg->sim, r, res->margin[r], b, sizeof b);
            fprintf(f, "%s, margin %.4g %s at t = %.4g s\n", b, res->margin[r], reach_rule_unit(r),
                    res->t_margin[r]);
        } else if (res != NULL && res->t_cross[r] < INFINITY) {
            bound_text(&rp->cfg->sim, r, res->m_cross[r], b, sizeof b);
            fprintf(f,
                    "the enclosure keeps it until t = %.4g s, where its bound first crosses the "
                    "limit: %s, %.4g %s past it\n",
                    res->t_cross[r], b, -res->m_cross[r], reach_rule_unit(r));
        } else if (res != NULL) {
            fprintf(f, "not proved: the model stops holding before the horizon (below)\n");
        } else {
            fputs("\n", f);
        }
    }
    if (res != NULL) {
        double w[4];
        widths(res, w);
        fprintf(
            f,
            "  enclosure: %ld sub-boxes computed, %ld leaves (%ld verified, %.1f %% of the box), "
            "deepest split %d; %.3g box-steps/s\n",
            res->boxes, res->leaves, res->leaves_proved, 100.0 * res->share_proved, res->depth_used,
            res->steps_per_s);
        if (res->complete) {
            fprintf(f,
                    "  widths: drone %.3g .. %.3g m, package %.3g .. %.3g m (tightest .. "
                    "loosest)\n",
                    w[0], w[1], w[2], w[3]);
        }
        if (res->why[0] != '\0') {
            fprintf(f, "  the model stops holding: %s\n", res->why);
        }
    }
    if (rp->smp != NULL) {
        const ReachSampled *s = rp->smp;
        fprintf(f, "  sampled %ld flights: %ld left the enclosure", rp->nsample, s->outside);
        if (s->outside > 0) {
            fprintf(f, " (first: %s)", s->out_what);
        }
        long contra = 0;
        for (int r = 0; r < REACH_RULE_COUNT; r++) {
            contra += vd->v[r] == V_VERIFIED && (pr->rules >> r & 1u) ? s->broken[r] : 0;
        }
        fprintf(f, ", %ld broke a verified rule\n", contra);
    }
    fprintf(f, "  %.2f s on %d thread%s\n", rp->wall, rp->jobs, rp->jobs == 1 ? "" : "s");
}

// flights from the box that break a rule not yet judged: corners, centre and random points
static int search(const ReachProblem *pr, unsigned open, long flights, bool corners, uint64_t seed,
                  Verdicts *vd, char *err, size_t errsz) {
    if (open == 0 || flights <= 0) {
        return 0;
    }
    ReachSampling s = {.flights = flights, .corners = corners, .seed = seed, .jobs = pr->jobs};
    ReachSampled *o = malloc(sizeof *o);
    if (o == NULL) {
        snprintf(err, errsz, "out of memory");
        return -1;
    }
    if (reach_sample(pr, &s, o, err, errsz) != 0) {
        free(o);
        return -1;
    }
    for (int r = 0; r < REACH_RULE_COUNT; r++) {
        if ((open >> r & 1u) && !(o->margin[r] > 0.0)) {
            vd->v[r] = V_FALSIFIED;
            memcpy(vd->cex[r], o->worst[r], sizeof vd->cex[r]);
            vd->cex_margin[r] = o->margin[r];
            vd->cex_t[r] = o->t_worst[r];
        }
    }
    free(o);
    return 0;
}

int cmd_verify(int argc, char **argv) {
    char **rest = calloc((size_t)argc + 1, sizeof *rest);
    char **vargv = calloc(2 * RG_MAX + 2, sizeof *vargv);
    char(*vtext)[BOX_TEXT_MAX] = calloc(RG_MAX, sizeof *vtext);
    Vary *vary = calloc(VARY_MAX, sizeof *vary);
    Config *base = malloc(sizeof *base), *cfg = malloc(sizeof *cfg);
    AssureAssign *keep = malloc(sizeof *keep);
    Verdicts *vd = calloc(1, sizeof *vd);
    ReachSampled *smp = NULL;
    ReachResult res = {0};
    bool loaded = false, have_cfg = false, have_res = false;
    int rc = 1, nrest = 0, nvary = 0;
    ReachProblem pr = {0};
    if (!rest || !vargv || !vtext || !vary || !base || !cfg || !keep || !vd) {
        fprintf(stderr, PROG ": out of memory\n");
        goto out;
    }
    rc = 2;
    // the repeatable --box and --rule
    unsigned rules = 0;
    for (int i = 0; i < argc; i++) {
        const char *v = NULL;
        int got = cli_value(argc, argv, &i, "--box", &v);
        if (got < 0) {
            goto out;
        }
        if (got > 0) {
            if (pr.box.n < RG_MAX) {
                snprintf(vtext[pr.box.n], BOX_TEXT_MAX, "%s", "");
            }
            char vt[BOX_TEXT_MAX];
            if (parse_box(v, &pr.box, vt, sizeof vt) != 0) {
                goto out;
            }
            snprintf(vtext[pr.box.n - 1], BOX_TEXT_MAX, "%s", vt);
            continue;
        }
        got = cli_value(argc, argv, &i, "--rule", &v);
        if (got < 0) {
            goto out;
        }
        if (got > 0) {
            int r = reach_rule_find(v);
            if (r < 0) {
                bool ground = strcmp(v, "altitude_low") == 0 || strcmp(v, "touchdown_fast") == 0;
                fprintf(stderr,
                        ground ? PROG ": --rule %s: it judges ground contact, which the "
                                      "taut-rope model of verify leaves out\n"
                               : PROG ": --rule: no rule '%s' (swing_limit, tension_low, "
                                      "overload, tilt_limit, saturation_long, taut)\n",
                        v);
                goto out;
            }
            rules |= 1u << r;
            continue;
        }
        rest[nrest++] = argv[i];
    }
    CliCommon common = {0};
    const char *horizon = NULL, *splits = NULL, *jobs = NULL, *dir = "verify", *summary = "text";
    const char *sample = NULL, *searchn = NULL, *seed = NULL;
    const CliOpt opts[] = {
        {"--horizon", &horizon, NULL}, {"--splits", &splits, NULL},   {"--jobs", &jobs, NULL},
        {"--out", &dir, NULL},         {"--summary", &summary, NULL}, {"--sample", &sample, NULL},
        {"--search", &searchn, NULL},  {"--seed", &seed, NULL},       {0},
    };
    int prc = cli_parse(nrest, rest, "verify", verify_usage, &common, opts);
    if (prc != 0) {
        rc = prc == 1 ? 0 : 2;
        goto out;
    }
    if (pr.box.n == 0) {
        fprintf(stderr,
                PROG " verify: give the box, --box KEY=[a,b] (see " PROG " verify --help)\n");
        goto out;
    }
    if (strcmp(summary, "text") != 0 && strcmp(summary, "json") != 0) {
        fprintf(stderr, PROG ": --summary: expected text or json, got '%s'\n", summary);
        goto out;
    }
    long nsplit = 10, njobs = sysconf(_SC_NPROCESSORS_ONLN), nsample = 0, nsearch = -1, sd = 1;
    njobs = njobs < 1 ? 1 : (njobs > 64 ? 64 : njobs);
    if ((splits && (cli_long("--splits", splits, &nsplit) != 0 || nsplit < 0 || nsplit > 30)) ||
        (jobs && (cli_long("--jobs", jobs, &njobs) != 0 || njobs < 1 || njobs > 64)) ||
        (sample && (cli_long("--sample", sample, &nsample) != 0 || nsample < 0)) ||
        (searchn && (cli_long("--search", searchn, &nsearch) != 0 || nsearch < 0)) ||
        (seed && (cli_long("--seed", seed, &sd) != 0 || sd < 0))) {
        if ((splits && (nsplit < 0 || nsplit > 30)) || (jobs && (njobs < 1 || njobs > 64)) ||
            nsample < 0 || (searchn && nsearch < 0) || sd < 0) {
            fprintf(stderr, PROG ": --splits 0..30, --jobs 1..64, --sample, --search and --seed "
                                 ">= 0\n");
        }
        goto out;
    }

    // the base config with the box's keys checked at their ends, then its centre
    for (int q = 0; q < pr.box.n; q++) {
        vargv[2 * q] = vary_opt;
        vargv[2 * q + 1] = vtext[q];
    }
    char **vrest = calloc(2 * RG_MAX + 2, sizeof *vrest);
    int nvr = 0;
    if (vrest == NULL) {
        fprintf(stderr, PROG ": out of memory\n");
        rc = 1;
        goto out;
    }
    int vrc = assure_cli_vary(2 * pr.box.n, vargv, false, vary, &nvary, vrest, &nvr);
    free(vrest);
    if (vrc != 0) {
        goto out;
    }
    uint64_t hash;
    rc = assure_cli_base(&common, vary, &nvary, false, base, &hash);
    loaded = true;
    if (rc != 0) {
        goto out;
    }
    rc = 2;
    double mid[RG_MAX];
    for (int q = 0; q < pr.box.n; q++) {
        mid[q] = pr.box.lo[q] + 0.5 * (pr.box.hi[q] - pr.box.lo[q]);
    }
    char err[CFG_PATH_MAX + 400];
    have_cfg = true;
    if (assure_config(base, vary, nvary, mid, base->sim.seed, cfg, keep, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        goto out;
    }
    double hz = cfg->sim.duration;
    if (horizon && (cli_double("--horizon", horizon, &hz) != 0 || !(hz > 0.0) || hz > 1e4)) {
        if (!(hz > 0.0) || hz > 1e4) {
            fprintf(stderr, PROG ": --horizon: expected seconds in (0, 10000], got '%s'\n",
                    horizon);
        }
        goto out;
    }
    pr.def = &cfg->sim;
    pr.horizon = hz;
    pr.rules = rules ? rules : (1u << REACH_RULE_COUNT) - 1u;
    pr.depth = (int)nsplit;
    pr.jobs = (int)njobs;
    {
        // the wiring, refused before anything is flown or written
        ReachModel m;
        bool boxed[RP_COUNT] = {false};
        for (int q = 0; q < pr.box.n; q++) {
            const ReachKeyInfo *ki = &reach_keys[pr.box.key[q]];
            if (ki->kind == REACH_KEY_PARAM) {
                boxed[ki->index] = true;
            }
        }
        if (reach_model_init(&m, pr.def, boxed, err, sizeof err) != 0) {
            fprintf(stderr, PROG " verify: %s\n", err);
            goto out;
        }
    }
    rc = assure_cli_mkdir(dir);
    if (rc != 0) {
        goto out;
    }
    rc = 1;
    double t0 = cli_now();

    // a counterexample first: the corners, the centre and a few random flights
    for (int r = 0; r < REACH_RULE_COUNT; r++) {
        vd->v[r] = (pr.rules >> r & 1u) ? V_UNKNOWN : V_SKIPPED;
    }
    long before = nsearch >= 0 ? nsearch : 64;
    if (search(&pr, pr.rules, before, true, (uint64_t)sd, vd, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        goto out;
    }
    unsigned open = 0;
    for (int r = 0; r < REACH_RULE_COUNT; r++) {
        open |= vd->v[r] == V_UNKNOWN ? 1u << r : 0u;
    }
    // the enclosure, for the rules no flight broke
    if (open != 0) {
        ReachProblem rp = pr;
        rp.rules = open;
        if (reach_run(&rp, &res, err, sizeof err) != 0) {
            fprintf(stderr, PROG ": %s\n", err);
            goto out;
        }
        have_res = true;
        for (int r = 0; r < REACH_RULE_COUNT; r++) {
            if ((open >> r & 1u) && res.proved[r]) {
                vd->v[r] = V_VERIFIED;
                open &= ~(1u << r);
            }
        }
        long after = nsearch >= 0 ? nsearch : 256;
        if (search(&pr, open, after, false, (uint64_t)sd + 1000003u, vd, err, sizeof err) != 0) {
            fprintf(stderr, PROG ": %s\n", err);
            goto out;
        }
    }
    // the sampled check of the enclosure
    if (nsample > 0 && have_res && res.complete) {
        smp = malloc(sizeof *smp);
        ReachSampling s = {.flights = nsample,
                           .seed = (uint64_t)sd + 2000003u,
                           .jobs = pr.jobs,
                           .rows = res.rows,
                           .nrows = res.nrows};
        if (smp == NULL || reach_sample(&pr, &s, smp, err, sizeof err) != 0) {
            fprintf(stderr, PROG ": %s\n", smp ? err : "out of memory");
            goto out;
        }
    }
    double wall = cli_now() - t0;

    // the files
    char path[CFG_PATH_MAX + 64];
    for (int r = 0; r < REACH_RULE_COUNT; r++) {
        snprintf(path, sizeof path, "%s/counterexample_%s.yaml", dir, reach_rule_name(r));
        if (vd->v[r] == V_FALSIFIED) {
            snprintf(vd->cex_path[r], sizeof vd->cex_path[r], "%s", path);
            if (assure_cli_write_point(base, vary, nvary, vd->cex[r], path, err, sizeof err) != 0) {
                fprintf(stderr, PROG ": %s\n", err);
                goto out;
            }
        } else if (unlink(path) != 0 && errno != ENOENT) {
            fprintf(stderr, PROG ": %s: cannot remove: %s\n", path, strerror(errno));
            goto out;
        }
    }
    snprintf(path, sizeof path, "%s/reach.csv", dir);
    if (have_res && res.complete) {
        if (write_rows(path, &res, err, sizeof err) != 0) {
            fprintf(stderr, PROG ": %s\n", err);
            goto out;
        }
    } else if (unlink(path) != 0 && errno != ENOENT) {
        fprintf(stderr, PROG ": %s: cannot remove: %s\n", path, strerror(errno));
        goto out;
    }
    Report rep = {.cfg = cfg,
                  .cfg_path = common.config ? common.config : "config.yaml",
                  .pr = &pr,
                  .res = have_res ? &res : NULL,
                  .vd = vd,
                  .smp = smp,
                  .nsample = nsample,
                  .wall = wall,
                  .jobs = pr.jobs};
    IoOut o = {0};
    snprintf(path, sizeof path, "%s/result.csv", dir);
    if (io_out_open(&o, path, 0, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        goto out;
    }
    fputs("benchmark,instance,result,time\n", o.f);
    for (int r = 0; r < REACH_RULE_COUNT; r++) {
        if (pr.rules >> r & 1u) {
            fprintf(o.f, "%s,%s,%s,%.3f\n", cfg->scenario_name, reach_rule_name(r),
                    verdict_names[vd->v[r]], wall);
        }
    }
    if (io_out_commit(&o, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        goto out;
    }
    snprintf(path, sizeof path, "%s/summary.json", dir);
    if (io_out_open(&o, path, 0, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        goto out;
    }
    report_json(o.f, &rep);
    if (io_out_commit(&o, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        goto out;
    }
    if (strcmp(summary, "json") == 0) {
        report_json(stdout, &rep);
    } else {
        report_text(stdout, &rep);
    }
    rc = 0;
    if (smp != NULL) {
        long contra = smp->outside;
        for (int r = 0; r < REACH_RULE_COUNT; r++) {
            contra += vd->v[r] == V_VERIFIED ? smp->broken[r] : 0;
        }
        if (contra > 0) {
            fprintf(stderr, PROG ": %ld sampled flights contradict the enclosure\n", contra);
            rc = 1;
        }
    }

out:
    if (have_res) {
        reach_result_fini(&res);
    }
    if (have_cfg) {
        cfg_fini(cfg);
    }
    if (loaded) {
        cfg_fini(base);
    }
    free(smp);
    free(vd);
    free(keep);
    free(cfg);
    free(base);
    free(vary);
    free(vtext);
    free(vargv);
    free(rest);
    return rc;
}
