// The reach engine's step against the core's model (src/core/dynamics.c, PHYSICS.md written
// a second, independent time): over random states, commands and boxes,
// - the Taylor series' first coefficient encloses dyn_derivs at points of the box,
// - one step's enclosure holds the exact flow (RK4 at 400 substeps in long double, whose error
//   is far below the enclosure's width) from points of the box at the step's end, and the
//   a-priori enclosure holds it at every substep,
// - the Jacobian enclosure holds the flow's Jacobian (central differences of that flow),
// - the set's map (rset.h) holds the images of sampled points under a random nonlinear map
//   given by its centre value and its Jacobian over the hull.
// Breaking an enclosure on purpose (QT_REACH_BREAK=1: each end collapsed to its midpoint)
// fails it.
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/dynamics.h"
#include "core/sim.h"
#include "reach/plant.h"
#include "reach/rset.h"

static int failures;

#define CHECK(cond, ...)                                                                           \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            failures++;                                                                            \
            if (failures < 10) {                                                                   \
                fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__);                               \
                fprintf(stderr, __VA_ARGS__);                                                      \
                fprintf(stderr, "\n");                                                             \
            }                                                                                      \
        }                                                                                          \
    } while (0)

static unsigned long long rs = 88172645463325252ull;
static double urand(void) {
    rs ^= rs << 13;
    rs ^= rs >> 7;
    rs ^= rs << 17;
    return (double)(rs >> 11) * 0x1p-53;
}
static double uni(double a, double b) {
    return a + (b - a) * urand();
}

typedef struct {
    Params p;
    DynConst c;
    Input u;
} Model;

static void derivs(const void *ctx, const double *x, double *dx) {
    const Model *m = ctx;
    DynCtx d = {.p = &m->p, .c = &m->c, .u = &m->u, .mode = TETHER_TAUT};
    dyn_ctx_finish(&d);
    dyn_derivs(&d, (const State *)(const void *)x, (State *)(void *)dx);
}

// the flow of the core's model over h from x, in n RK4 substeps with the state carried in
// long double (the derivatives are the core's, in double: their rounding, times the substep,
// stays near 1e-20), so that the reference's own error is far below any enclosure's width;
// every substep's state into visit (NULL: none)
static void fine_flow(const Model *m, double *x, double h, int n,
                      void (*visit)(const double *, void *), void *user) {
    long double X[ST_COUNT], acc[ST_COUNT];
    double xs[ST_COUNT], k[ST_COUNT];
    static const long double a[4] = {0.0L, 0.5L, 0.5L, 1.0L},
                             w[4] = {1.0L / 6, 1.0L / 3, 1.0L / 3, 1.0L / 6};
    long double hs = (long double)h / n;
    for (int i = 0; i < ST_COUNT; i++) {
        X[i] = x[i];
    }
    for (int st = 0; st < n; st++) {
        for (int i = 0; i < ST_COUNT; i++) {
            acc[i] = 0.0L;
            xs[i] = (double)X[i];
        }
        for (int sg = 0; sg < 4; sg++) {
            if (sg > 0) {
                for (int i = 0; i < ST_COUNT; i++) {
                    xs[i] = (double)(X[i] + a[sg] * hs * k[i]);
                }
            }
            derivs(m, xs, k);
            for (int i = 0; i < ST_COUNT; i++) {
                acc[i] += w[sg] * k[i];
            }
        }
        for (int i = 0; i < ST_COUNT; i++) {
            X[i] += hs * acc[i];
            xs[i] = (double)X[i];
        }
        if (visit) {
            visit(xs, user);
        }
    }
    for (int i = 0; i < ST_COUNT; i++) {
        x[i] = (double)X[i];
    }
}

static void random_model(Model *m, SimDef *def) {
    *def = simdef_defaults();
    m->p = def->params;
    m->p.m_q = uni(1.0, 2.0);
    m->p.m_p = uni(0.2, 0.8);
    m->p.I_q = uni(0.02, 0.05);
    m->p.winch_omega = uni(5.0, 15.0);
    m->c = dyn_const(&m->p);
    double hover = (m->p.m_q + m->p.m_p) * m->p.g / 4.0;
    for (int i = 0; i < 4; i++) {
        m->u.u[IN_T1 + i] = hover * uni(0.8, 1.2);
    }
    m->u.u[IN_UL] = uni(-0.3, 0.3);
}

static void random_state(double *s) {
    s[ST_XQ] = uni(-1, 1), s[ST_ZQ] = uni(3, 6), s[ST_TH] = uni(-0.3, 0.3);
    s[ST_XQD] = uni(-1, 1), s[ST_ZQD] = uni(-1, 1), s[ST_THD] = uni(-2, 2);
    s[ST_L] = uni(0.5, 2.0), s[ST_PHI] = uni(-0.4, 0.4), s[ST_LD] = uni(-0.3, 0.3);
    s[ST_PHID] = uni(-1.5, 1.5);
}

// the plant's fixed part for m's parameters and commands (constants: no gradient)
static void fix_of(const Model *m, int ng, PlantFix *f) {
    f->ng = ng;
    double par[RP_COUNT] = {m->p.m_q, m->p.m_p, m->p.I_q, m->p.g, m->p.d, m->p.winch_omega};
    for (int k = 0; k < RP_COUNT; k++) {
        dv_const(&f->par[k], iv_pt(par[k]), ng);
    }
    const double *t = m->u.u;
    dv_const(&f->u[RU_TTOT], iv_pt(t[0] + t[1] + t[2] + t[3]), ng);
    dv_const(&f->u[RU_TAU], iv_pt(m->p.d * ((t[2] + t[3]) - (t[0] + t[1]))), ng);
    dv_const(&f->u[RU_UL], iv_pt(t[IN_UL]), ng);
    plant_fix(f);
}

typedef struct {
    const Dv *B;
    bool ok;
} Visit;

static void in_b(const double *x, void *user) {
    Visit *v = user;
    for (int i = 0; i < ST_COUNT; i++) {
        v->ok &= iv_has(v->B[i].v, x[i]);
    }
}

static PlantSeries ps;

int main(void) {
    bool breaking = getenv("QT_REACH_BREAK") != NULL;
    const double h = 1e-3;
    for (int trial = 0; trial < 60; trial++) {
        Model m;
        SimDef def;
        random_model(&m, &def);
        double c[ST_COUNT], rad[ST_COUNT];
        random_state(c);
        double scale = trial < 20 ? 0.0 : (trial < 40 ? 1e-4 : 1e-2);
        for (int i = 0; i < ST_COUNT; i++) {
            rad[i] = scale * uni(0.0, 1.0) * (i == ST_L ? 0.1 : 1.0);
        }

        // the first coefficient against dyn_derivs at points of the box
        PlantFix f;
        fix_of(&m, ST_COUNT, &f);
        Dv x0[ST_COUNT], res[ST_COUNT], B[ST_COUNT];
        for (int i = 0; i < ST_COUNT; i++) {
            dv_var(&x0[i], iv_mk(c[i] - rad[i], c[i] + rad[i]), i, ST_COUNT);
            ps.s[i][0] = x0[i];
        }
        plant_series(&f, &ps, 1);
        for (int k = 0; k < 20; k++) {
            double x[ST_COUNT], dx[ST_COUNT];
            for (int i = 0; i < ST_COUNT; i++) {
                x[i] = c[i] + rad[i] * uni(-1, 1);
            }
            derivs(&m, x, dx);
            for (int i = 0; i < ST_COUNT; i++) {
                CHECK(iv_has(ps.s[i][1].v, dx[i]), "trial %d: f_%d = %.17g outside [%.17g, %.17g]",
                      trial, i, dx[i], ps.s[i][1].v.lo, ps.s[i][1].v.hi);
            }
        }

        // one step: the end, every substep, and the Jacobian
        int rc = plant_flow(&f, x0, h, 4, &ps, res, B);
        CHECK(rc == 0, "trial %d: no a-priori enclosure", trial);
        if (rc != 0) {
            continue;
        }
        if (breaking) {
            for (int i = 0; i < ST_COUNT; i++) {
                res[i].v = iv_mk(iv_mid(res[i].v), iv_mid(res[i].v));
            }
        }
        for (int k = 0; k < 12; k++) {
            double x[ST_COUNT], y[ST_COUNT];
            for (int i = 0; i < ST_COUNT; i++) {
                x[i] = c[i] + rad[i] * (k < 2 ? (k ? 1.0 : -1.0) : uni(-1, 1));
                y[i] = x[i];
            }
            Visit v = {.B = B, .ok = true};
            fine_flow(&m, y, h, 400, in_b, &v);
            CHECK(v.ok, "trial %d: the flow leaves the step's a-priori enclosure", trial);
            for (int i = 0; i < ST_COUNT; i++) {
                CHECK(iv_has(res[i].v, y[i]), "trial %d: x_%d(h) = %.17g outside [%.17g, %.17g]",
                      trial, i, y[i], res[i].v.lo, res[i].v.hi);
            }
        }
        // the Jacobian at the centre by central differences of the fine flow (their error,
        // about 1e-9, is allowed for)
        for (int j = 0; j < ST_COUNT; j++) {
            double e = 1e-5, xp[ST_COUNT], xm[ST_COUNT];
            memcpy(xp, c, sizeof xp);
            memcpy(xm, c, sizeof xm);
            xp[j] += e;
            xm[j] -= e;
            fine_flow(&m, xp, h, 200, NULL, NULL);
            fine_flow(&m, xm, h, 200, NULL, NULL);
            for (int i = 0; i < ST_COUNT; i++) {
                double d = (xp[i] - xm[i]) / (2 * e);
                CHECK(iv_has(iv_widen(res[i].g[j], 1e-7 * (1 + fabs(d))), d),
                      "trial %d: J_%d%d = %.12g outside [%.12g, %.12g]", trial, i, j, d,
                      res[i].g[j].lo, res[i].g[j].hi);
            }
        }
    }

    // the set's map: F(x) = A x + b + k sin(x) over a box, images of points inside
    for (int trial = 0; trial < 200; trial++) {
        int n = 2 + (int)(urand() * 6), p = 1 + (int)(urand() * 3);
        if (p > n) {
            p = n;
        }
        double lo[RD_MAX], hi[RD_MAX], A[RD_MAX][RD_MAX], b[RD_MAX], k = uni(-0.3, 0.3);
        int side[RG_MAX];
        for (int i = 0; i < n; i++) {
            double c = uni(-1, 1), r = i < p ? uni(0.0, 0.2) : 0.0;
            lo[i] = c - r, hi[i] = c + r;
            b[i] = uni(-0.1, 0.1);
            for (int j = 0; j < n; j++) {
                A[i][j] = uni(-1.0, 1.0) / n + (i == j ? 0.5 : 0.0);
            }
        }
        for (int q = 0; q < p; q++) {
            side[q] = q;
        }
        static double E[RSET_EMAX][RD_MAX];
        RSet s;
        rset_init(&s, n, lo, hi, side, p, E);
        // points: their coordinates e in the box's sides, mapped alongside the set
        double pts[16][RD_MAX];
        for (int t = 0; t < 16; t++) {
            for (int i = 0; i < n; i++) {
                pts[t][i] = i < p ? lo[i] + (hi[i] - lo[i]) * (t < 2 ? t : urand()) : lo[i];
            }
        }
        for (int step = 0; step < 120; step++) {
            Iv X[RD_MAX], fc[RD_MAX], J[RD_MAX * RD_MAX];
            rset_hull(&s, X);
            for (int i = 0; i < n; i++) {
                Iv acc = iv_add(iv_pt(b[i]), iv_mul_d(iv_sin(iv_pt(s.c[i])), k));
                for (int j = 0; j < n; j++) {
                    acc = iv_add(acc, iv_mul_d(iv_pt(s.c[j]), A[i][j]));
                    Iv d = iv_pt(A[i][j]);
                    if (i == j) {
                        d = iv_add(d, iv_mul_d(iv_cos(X[j]), k));
                    }
                    J[i * RD_MAX + j] = d;
                }
                fc[i] = acc;
            }
            rset_map(&s, fc, J);
            rset_hull(&s, X);
            for (int t = 0; t < 16; t++) {
                double y[RD_MAX];
                for (int i = 0; i < n; i++) {
                    double v = b[i] + k * sin(pts[t][i]);
                    for (int j = 0; j < n; j++) {
                        v += A[i][j] * pts[t][j];
                    }
                    y[i] = v;
                }
                for (int i = 0; i < n; i++) {
                    pts[t][i] = y[i];
                    // the points' own rounding (a few ulp a step) is allowed for
                    CHECK(iv_has(iv_widen(X[i], 1e-13), y[i]),
                          "set trial %d step %d: point %d entry %d = %.17g outside [%.17g, %.17g]",
                          trial, step, t, i, y[i], X[i].lo, X[i].hi);
                }
            }
        }
    }
    if (failures) {
        fprintf(stderr, "%d failures\n", failures);
        return 1;
    }
    printf("reach step: all enclosures hold\n");
    return 0;
}
