#include "arch_export.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "core/control.h"
#include "core/numfmt.h"
#include "core/nnctrl.h"

// --- the wiring -----------------------------------------------------------------------------

int arch_wiring(const SimDef *def, ArchWiring *w, char *err, size_t errsz) {
    const NnSpec *sp = &def->nn;
    const Params *p = &def->params;
    const Disturb *d = &def->disturb;
    memset(w, 0, sizeof *w);
    if (def->controller != CTRL_NN || sp->net == NULL) {
        snprintf(err, errsz,
                 "the controller is not a network (controller.type nn with controller.nn.model): "
                 "the cascade alone is a discrete PID at sim.control_dt, not a network sampled "
                 "over one ODE");
        return -1;
    }
    for (int k = 0; k < NN_OUT_COUNT; k++) {
        w->cmd[k] = -1;
    }
    for (int j = 0; j < sp->nout; j++) {
        w->cmd[sp->out[j]] = j;
    }
    w->nu = sp->nout;
    w->rotors = w->cmd[NN_OUT_T1] >= 0;
    if (w->cmd[NN_OUT_THETA_REF] >= 0) {
        snprintf(err, errsz,
                 "the network gives theta_ref to the cascade's theta loop, a discrete PID at "
                 "sim.control_dt under it: the loop is not one ODE sampled every "
                 "controller.nn.period (give T1..T4, or T_tot and tau)");
        return -1;
    }
    if (!w->rotors && (w->cmd[NN_OUT_TTOT] < 0 || w->cmd[NN_OUT_TAU] < 0)) {
        snprintf(err, errsz,
                 "the network gives %s alone: the cascade's %s loop, a discrete PID at "
                 "sim.control_dt, flies beside it (give T1..T4, or T_tot and tau)",
                 w->cmd[NN_OUT_TTOT] >= 0  ? "T_tot"
                 : w->cmd[NN_OUT_TAU] >= 0 ? "tau"
                                           : "u_l",
                 w->cmd[NN_OUT_TTOT] >= 0  ? "theta"
                 : w->cmd[NN_OUT_TAU] >= 0 ? "z"
                                           : "x, z, theta");
        return -1;
    }
    if (w->cmd[NN_OUT_UL] < 0) {
        const PidGains *g = &def->gains[LOOP_L];
        if (g->kp != 0.0 || g->ki != 0.0 || g->kd != 0.0) {
            snprintf(err, errsz,
                     "u_l comes from the cascade's l loop, a discrete PID at sim.control_dt: give "
                     "u_l from the network, or hold it (controller.pid.l kp, ki and kd 0)");
            return -1;
        }
        // what the l loop of zero gains gives, through the winch's rate limit
        double v = fmin(fmax(0.0, g->out_min), g->out_max);
        v = fmin(fmax(v, -p->winch_rate_max), p->winch_rate_max);
        w->ul_held = true;
        w->ul_value = v;
    }
    for (int i = 0; i < sp->nin; i++) {
        if (sp->in[i] == NN_SIG_Q) {
            snprintf(err, errsz,
                     "the network reads the measured tension Q, which the simulator takes from "
                     "the step before: not a function of the sampled state");
            return -1;
        }
    }
    if (p->tension != TENSION_EXACT) {
        snprintf(err, errsz,
                 "model.tension is iterate: only the closed-form tension (exact) is "
                 "exported");
        return -1;
    }
    if (p->winch == WINCH_ALGEBRAIC && !w->ul_held) {
        snprintf(err, errsz,
                 "winch.model algebraic with u_l from the network: each new u_l jumps l' with a "
                 "rope impulse, a reset at every evaluation that the ODE does not hold (use "
                 "winch.model first_order, or hold u_l)");
        return -1;
    }
    if (p->rotor_tau > 0.0) {
        snprintf(err, errsz, "disturbances.rotor_tau is not 0: the rotor lag is not exported");
        return -1;
    }
    bool wind = d->wind[0] != 0.0 || d->wind[1] != 0.0 || d->ngusts > 0 || d->turb_sigma > 0.0;
    bool noise = d->noise_q > 0.0;
    for (int i = 0; i < ST_COUNT; i++) {
        noise |= d->noise[i] > 0.0;
    }
    if (wind || noise || d->sensor_delay > 0.0 || d->actuator_delay > 0.0) {
        snprintf(err, errsz, "disturbances.%s is on: the export is the plant without disturbances",
                 wind    ? "wind (or gusts, turbulence)"
                 : noise ? "noise"
                         : "sensor_delay/actuator_delay");
        return -1;
    }
    if (def->shield.enabled) {
        snprintf(err, errsz,
                 "controller.shield is enabled: the shield's switching is not "
                 "exported");
        return -1;
    }
    if (def->scenario.nsteps > 0) {
        snprintf(err, errsz,
                 "the scenario has steps: the export holds the references of t = 0 (lay a "
                 "scenario without steps)");
        return -1;
    }
    w->period = sp->period > 0.0 ? sp->period : def->control_dt;
    return 0;
}

void arch_input_names(const SimDef *def, const ArchWiring *w, const char **names) {
    for (int j = 0; j < w->nu; j++) {
        names[j] = nn_output_names[def->nn.out[j]];
    }
}

// --- writing expressions ----------------------------------------------------------------------

#define GEN_PARS_MAX 32

// one function being written: its body lines (the named forms) or, in ARCH_LANG_TEXT, the
// expressions with every name substituted
typedef struct {
    ArchLang lang;
    const SimDef *def;
    const ArchWiring *w;
    char *body;
    size_t len;
    FILE *f; // the body's stream
    struct {
        const char *name;
        double v;
    } par[GEN_PARS_MAX];
    int npar;
    char **strs; // every string made, freed together
    int nstrs, cap;
    bool failed;
} Gen;

static bool gen_open(Gen *g, ArchLang lang, const SimDef *def, const ArchWiring *w) {
    memset(g, 0, sizeof *g);
    g->lang = lang;
    g->def = def;
    g->w = w;
    g->f = open_memstream(&g->body, &g->len);
    return g->f != NULL;
}

static void gen_close(Gen *g) {
    if (g->f != NULL) {
        fclose(g->f);
    }
    free(g->body);
    for (int i = 0; i < g->nstrs; i++) {
        free(g->strs[i]);
    }
    free(g->strs);
}

// a new string from fmt (kept until gen_close); "" after a failure
__attribute__((format(printf, 2, 3))) static const char *str(Gen *g, const char *fmt, ...) {
    if (g->failed) {
        return "";
    }
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    char *s = n >= 0 ? malloc((size_t)n + 1) : NULL;
    if (s == NULL || (g->nstrs == g->cap && g->cap > 1 << 20)) {
        free(s);
        g->failed = true;
        return "";
    }
    if (g->nstrs == g->cap) {
        int cap = g->cap ? 2 * g->cap : 64;
        char **ns = realloc(g->strs, sizeof *ns * (size_t)cap);
        if (ns == NULL) {
            free(s);
            g->failed = true;
            return "";
        }
        g->strs = ns;
        g->cap = cap;
    }
    va_start(ap, fmt);
    vsnprintf(s, (size_t)n + 1, fmt, ap);
    va_end(ap);
    g->strs[g->nstrs++] = s;
    return s;
}

// a number that reads back to v exactly, in any of the languages (a decimal point or an
// exponent, so C never divides integers; parenthesised when negative)
static const char *num(Gen *g, double v) {
    char b[48];
    numfmt_double(v, b, sizeof b - 2);
    if (strpbrk(b, ".eEni") == NULL) {
        strcat(b, ".0");
    }
    return v < 0 ? str(g, "(%s)", b) : str(g, "%s", b);
}

// a parameter: its name (declared at the top of the function) or, in text, its value
static const char *par(Gen *g, const char *name, double v) {
    if (g->lang == ARCH_LANG_TEXT) {
        return num(g, v);
    }
    for (int i = 0; i < g->npar; i++) {
        if (strcmp(g->par[i].name, name) == 0) {
            return name;
        }
    }
    if (g->npar < GEN_PARS_MAX) {
        g->par[g->npar].name = name;
        g->par[g->npar].v = v;
        g->npar++;
    } else {
        g->failed = true;
    }
    return name;
}

// state i (0-based) and plant input j (0-based) as the language names them
static const char *X(Gen *g, int i) {
    return g->lang == ARCH_LANG_C        ? str(g, "x[%d]", i)
           : g->lang == ARCH_LANG_MATLAB ? str(g, "x(%d)", i + 1)
                                         : str(g, "x%d", i + 1);
}

static const char *U(Gen *g, int j) {
    return g->lang == ARCH_LANG_C        ? str(g, "u[%d]", j)
           : g->lang == ARCH_LANG_MATLAB ? str(g, "u(%d)", j + 1)
                                         : str(g, "u%d", j + 1);
}

// a named intermediate: a body line and its name, or in text the expression in parentheses
static const char *def(Gen *g, const char *name, const char *expr) {
    if (g->lang == ARCH_LANG_TEXT) {
        return str(g, "(%s)", expr);
    }
    fprintf(g->f, g->lang == ARCH_LANG_C ? "    const double %s = %s;\n" : "    %s = %s;\n", name,
            expr);
    return name;
}

// --- the model (taut_derivs in src/core/dynamics.c, operation for operation) ------------------

typedef struct {
    const char *dx[ST_COUNT];
    const char *q;
} Model;

// the command NnOutput o: offset + scale * u_j as nnctrl.c applies it
static const char *command(Gen *g, NnOutput o, const char *name) {
    const NnSpec *sp = &g->def->nn;
    int j = g->w->cmd[o];
    double off = sp->out_offset[j], sc = sp->out_scale[j];
    char on[32], sn[32];
    snprintf(on, sizeof on, "%s_offset", name);
    snprintf(sn, sizeof sn, "%s_scale", name);
    const char *u = U(g, j);
    const char *e = sc == 1.0 ? u : str(g, "%s * %s", par(g, str(g, "%s", sn), sc), u);
    if (off != 0.0) {
        e = str(g, "%s + %s", par(g, str(g, "%s", on), off), e);
    }
    return def(g, name, e);
}

// the derivative into m (q_only: the tension alone, nothing after it written)
static void model(Gen *g, Model *m, bool q_only) {
    const Params *p = &g->def->params;
    const ArchWiring *w = g->w;
    DynConst c = dyn_const(p);
    const char *ttot, *tau;
    if (w->rotors) {
        const char *t1 = command(g, NN_OUT_T1, "T1"), *t2 = command(g, NN_OUT_T2, "T2");
        const char *t3 = command(g, NN_OUT_T3, "T3"), *t4 = command(g, NN_OUT_T4, "T4");
        // mixer_unmix
        ttot = def(g, "T_tot", str(g, "(%s + %s) + (%s + %s)", t1, t2, t3, t4));
        tau = def(g, "tau",
                  str(g, "%s * ((%s + %s) - (%s + %s))", par(g, "d", p->d), t3, t4, t1, t2));
    } else {
        ttot = command(g, NN_OUT_TTOT, "T_tot");
        tau = command(g, NN_OUT_TAU, "tau");
    }
    const char *th = X(g, ST_TH), *xqd = X(g, ST_XQD), *zqd = X(g, ST_ZQD), *l = X(g, ST_L);
    const char *phi = X(g, ST_PHI), *ld = X(g, ST_LD), *phid = X(g, ST_PHID);
    const char *sth = def(g, "sth", str(g, "sin(%s)", th));
    const char *cth = def(g, "cth", str(g, "cos(%s)", th));
    const char *sph = def(g, "sph", str(g, "sin(%s)", phi));
    const char *cph = def(g, "cph", str(g, "cos(%s)", phi));
    const char *ux = sph, *uz = def(g, "uz", str(g, "-%s", cph)), *tx = cph, *tz = sph;
    const char *fqx = str(g, "-%s * %s", ttot, sth), *fqz = str(g, "%s * %s", ttot, cth);
    const char *fpx = NULL, *fpz = NULL; // NULL: exactly zero

    bool aero = p->drag_q_lin != 0.0 || p->drag_q_quad != 0.0 || p->drag_p_lin != 0.0 ||
                p->drag_p_quad != 0.0;
    if (aero) {
        // drag_add with no wind: k = c1 + c2 |v|, f -= k v
        const char *kq =
            def(g, "k_q",
                str(g, "%s + %s * sqrt(%s * %s + %s * %s)", par(g, "drag_q_lin", p->drag_q_lin),
                    par(g, "drag_q_quad", p->drag_q_quad), xqd, xqd, zqd, zqd));
        fqx = def(g, "fqx_d", str(g, "%s - %s * %s", fqx, kq, xqd));
        fqz = def(g, "fqz_d", str(g, "%s - %s * %s", fqz, kq, zqd));
        const char *vpx =
            def(g, "vpx", str(g, "%s + %s * %s + %s * %s * %s", xqd, ld, ux, l, phid, tx));
        const char *vpz =
            def(g, "vpz", str(g, "%s + %s * %s + %s * %s * %s", zqd, ld, uz, l, phid, tz));
        const char *kp =
            def(g, "k_p",
                str(g, "%s + %s * sqrt(%s * %s + %s * %s)", par(g, "drag_p_lin", p->drag_p_lin),
                    par(g, "drag_p_quad", p->drag_p_quad), vpx, vpx, vpz, vpz));
        fpx = def(g, "fpx", str(g, "0.0 - %s * %s", kp, vpx));
        fpz = def(g, "fpz", str(g, "0.0 - %s * %s", kp, vpz));
    }
    if (p->rope_damping != 0.0) {
        const char *fd = def(
            g, "f_damp", str(g, "%s * %s * %s", par(g, "rope_damping", p->rope_damping), l, phid));
        fpx = def(g, "fpx_r",
                  fpx ? str(g, "%s - %s * %s", fpx, fd, tx) : str(g, "0.0 - %s * %s", fd, tx));
        fpz = def(g, "fpz_r",
                  fpz ? str(g, "%s - %s * %s", fpz, fd, tz) : str(g, "0.0 - %s * %s", fd, tz));
        fqx = def(g, "fqx_r", str(g, "%s + %s * %s", fqx, fd, tx));
        fqz = def(g, "fqz_r", str(g, "%s + %s * %s", fqz, fd, tz));
    }
    if (!aero && p->rope_damping == 0.0) {
        fqx = def(g, "fqx", fqx);
        fqz = def(g, "fqz", fqz);
    }

    // the winch: first order toward u_l, or (algebraic, u_l held) l' constant
    const char *ldd = NULL;
    if (p->winch == WINCH_FIRST_ORDER) {
        const char *ul = w->ul_held ? par(g, "u_l", w->ul_value) : command(g, NN_OUT_UL, "u_l");
        ldd =
            def(g, "ldd", str(g, "%s * (%s - %s)", par(g, "winch_omega", p->winch_omega), ul, ld));
    }
    const char *inv_mq = par(g, "inv_m_q", c.inv_mq);
    const char *fqu = def(g, "fqu", str(g, "%s * %s + %s * %s", fqx, ux, fqz, uz));
    const char *qpay = "";
    if (fpx != NULL) {
        const char *fpu = def(g, "fpu", str(g, "%s * %s + %s * %s", fpx, ux, fpz, uz));
        qpay = str(g, "%s * %s ", fpu, par(g, "inv_m_p", c.inv_mp));
    }
    const char *q = def(g, "Q",
                        str(g, "%s * (%s- %s * %s + %s * %s * %s%s%s)", par(g, "mu", c.mu), qpay,
                            fqu, inv_mq, l, phid, phid, ldd ? " - " : "", ldd ? ldd : ""));
    m->q = q;
    if (q_only) {
        return;
    }
    const char *ax = str(g, "(%s + %s * %s) * %s", fqx, q, ux, inv_mq);
    const char *az = str(g, "(%s + %s * %s) * %s - %s", fqz, q, uz, inv_mq, par(g, "g", p->g));
    const char *fqt = def(g, "fqt", str(g, "%s * %s + %s * %s", fqx, tx, fqz, tz));
    const char *ppay = "";
    if (fpx != NULL) {
        const char *fpt = def(g, "fpt", str(g, "%s * %s + %s * %s", fpx, tx, fpz, tz));
        ppay = str(g, "%s * %s ", fpt, par(g, "inv_m_p", c.inv_mp));
    }
    const char *phidd =
        str(g, "(%s- %s * %s - 2.0 * %s * %s) * (1.0 / %s)", ppay, fqt, inv_mq, ld, phid, l);
    m->dx[ST_XQ] = xqd;
    m->dx[ST_ZQ] = zqd;
    m->dx[ST_TH] = X(g, ST_THD);
    m->dx[ST_XQD] = ax;
    m->dx[ST_ZQD] = az;
    m->dx[ST_THD] = str(g, "%s * %s", tau, par(g, "inv_I_q", c.inv_iq));
    m->dx[ST_L] = ld;
    m->dx[ST_PHI] = phid;
    m->dx[ST_LD] = ldd != NULL ? ldd : "0.0";
    m->dx[ST_PHID] = phidd;
}

// network input i: (signal - offset) / scale as nnctrl_inputs computes it
static const char *observe_one(Gen *g, int i) {
    const NnSpec *sp = &g->def->nn;
    const Reference *r = &g->def->ref;
    NnSignal s = (NnSignal)sp->in[i];
    const char *e;
    switch (s) {
    case NN_SIG_XREF:
        e = par(g, "x_ref", r->x);
        break;
    case NN_SIG_ZREF:
        e = par(g, "z_ref", r->z);
        break;
    case NN_SIG_LREF:
        e = par(g, "l_ref", r->l);
        break;
    case NN_SIG_EX:
        e = str(g, "%s - %s", par(g, "x_ref", r->x), X(g, ST_XQ));
        break;
    case NN_SIG_EZ:
        e = str(g, "%s - %s", par(g, "z_ref", r->z), X(g, ST_ZQ));
        break;
    case NN_SIG_EL:
        e = str(g, "%s - %s", par(g, "l_ref", r->l), X(g, ST_L));
        break;
    case NN_SIG_SIN_TH:
        e = str(g, "sin(%s)", X(g, ST_TH));
        break;
    case NN_SIG_COS_TH:
        e = str(g, "cos(%s)", X(g, ST_TH));
        break;
    case NN_SIG_SIN_PHI:
        e = str(g, "sin(%s)", X(g, ST_PHI));
        break;
    case NN_SIG_COS_PHI:
        e = str(g, "cos(%s)", X(g, ST_PHI));
        break;
    default: // the ten states, in the order of the signal table
        e = X(g, (int)s - NN_SIG_XQ);
        break;
    }
    double off = sp->in_offset[i], sc = sp->in_scale[i];
    if (off != 0.0 || sc != 1.0) {
        e = str(g, "((%s) - %s) / %s", e, num(g, off), num(g, sc));
    }
    return e;
}

// --- the files --------------------------------------------------------------------------------

// the parameters a function used, declared
static void put_pars(FILE *f, const Gen *g) {
    for (int i = 0; i < g->npar; i++) {
        char b[48];
        numfmt_double(g->par[i].v, b, sizeof b);
        if (g->lang == ARCH_LANG_C) {
            fprintf(f, "    const double %s = %s;\n", g->par[i].name, b);
        } else {
            fprintf(f, "    %s = %s;\n", g->par[i].name, b);
        }
    }
}

// what and which are the function ("dynamics", "tension", "observe")
static int write_function(const SimDef *def, const ArchWiring *w, ArchLang lang, const char *what,
                          FILE *f) {
    Gen g;
    if (!gen_open(&g, lang, def, w)) {
        return -1;
    }
    int nin = def->nn.nin;
    const char *res[ST_COUNT > NN_IO_MAX ? ST_COUNT : NN_IO_MAX];
    int nres = 0;
    const char *q = NULL;
    if (strcmp(what, "observe") == 0) {
        for (int i = 0; i < nin; i++) {
            res[nres++] = observe_one(&g, i);
        }
    } else {
        Model m;
        model(&g, &m, strcmp(what, "tension") == 0);
        if (strcmp(what, "dynamics") == 0) {
            for (int i = 0; i < ST_COUNT; i++) {
                res[nres++] = m.dx[i];
            }
        } else {
            q = m.q;
        }
    }
    fflush(g.f);
    int rc = g.failed || ferror(g.f) ? -1 : 0;
    if (rc == 0 && lang == ARCH_LANG_C && strcmp(what, "observe") == 0) {
        fprintf(f, "void observe(const double x[10], double in[%d]) {\n    (void)x;\n", nin);
        put_pars(f, &g);
        fwrite(g.body, 1, g.len, f);
        for (int i = 0; i < nres; i++) {
            fprintf(f, "    in[%d] = %s;\n", i, res[i]);
        }
        fputs("}\n", f);
    } else if (rc == 0 && lang == ARCH_LANG_C && strcmp(what, "dynamics") == 0) {
        // the derivative and the tension from one body
        fprintf(f, "static double plant(const double x[10], const double u[%d], double dx[10]) {\n",
                w->nu);
        put_pars(f, &g);
        fwrite(g.body, 1, g.len, f);
        for (int i = 0; i < nres; i++) {
            fprintf(f, "    dx[%d] = %s;\n", i, res[i]);
        }
        fputs("    return Q;\n}\n\n", f);
        fprintf(f,
                "void dynamics(const double x[10], const double u[%d], double dx[10]) {\n"
                "    (void)plant(x, u, dx);\n}\n\n",
                w->nu);
        fprintf(f,
                "double tension(const double x[10], const double u[%d]) {\n"
                "    double dx[10];\n    return plant(x, u, dx);\n}\n",
                w->nu);
    } else if (rc == 0 && lang == ARCH_LANG_MATLAB) {
        const char *out = strcmp(what, "dynamics") == 0 ? "dx" : q != NULL ? "Q" : "in";
        fprintf(f, "function %s = %s(x%s)\n", out, what, strcmp(what, "observe") ? ", u" : "");
        put_pars(f, &g);
        fwrite(g.body, 1, g.len, f);
        if (q == NULL) {
            fprintf(f, "    %s = zeros(%d, 1);\n", out, nres);
            for (int i = 0; i < nres; i++) {
                fprintf(f, "    %s(%d) = %s;\n", out, i + 1, res[i]);
            }
        } else if (strcmp(q, "Q") != 0) {
            fprintf(f, "    Q = %s;\n", q);
        }
        fputs("end\n", f);
    } else if (rc == 0) {
        const char *pre = strcmp(what, "dynamics") == 0 ? "dx" : "in";
        for (int i = 0; i < nres; i++) {
            fprintf(f, "%s%d = %s\n", pre, i + 1, res[i]);
        }
        if (q != NULL) {
            fprintf(f, "Q = %s\n", q);
        }
    }
    gen_close(&g);
    return rc;
}

int arch_write_model(const SimDef *def, const ArchWiring *w, ArchLang lang, const char *which,
                     FILE *f) {
    static const char *const fns[] = {"dynamics", "tension", "observe"};
    for (int k = 0; k < 3; k++) {
        // C: dynamics() and tension() share one body
        if ((which != NULL && strcmp(which, fns[k]) != 0) || (lang == ARCH_LANG_C && k == 1)) {
            continue;
        }
        if (k > 0 && which == NULL) {
            fputc('\n', f);
        }
        if (write_function(def, w, lang, fns[k], f) != 0) {
            return -1;
        }
    }
    return ferror(f) ? -1 : 0;
}
