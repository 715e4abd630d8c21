#include "simbatch.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rk4.h"
#include "sim_internal.h"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define BATCH_X86 1
#else
#define BATCH_X86 0
#endif

const char *const simbatch_path_names[SIMBATCH_PATH_COUNT] = {
    [SIMBATCH_PATH_AUTO] = "auto",
    [SIMBATCH_PATH_SCALAR] = "scalar",
    [SIMBATCH_PATH_VECTOR] = "vector",
};

bool simbatch_vector_available(void) {
#if BATCH_X86
    return __builtin_cpu_supports("avx2");
#else
    return false;
#endif
}

// lanes of the vector path
#define BATCH_W 4

#if BATCH_X86

// avx2 alone: without fma the compiler cannot contract a * b + c, so every operation rounds
// as dynamics.c's do in the baseline build
#define BATCH_AVX2   __attribute__((target("avx2")))
#define BATCH_INLINE static inline __attribute__((always_inline, target("avx2")))

#if defined(QT_HAVE_SLEEF)
// SLEEF's vector sincos (1 ulp), declared here as sleef.h declares it only to a file built for
// AVX: the pair it returns is two vectors, as Sleef___m256d_2 is
typedef struct {
    __m256d x, y;
} SleefPair4;
__attribute__((target("avx2"))) SleefPair4 Sleef_sincosd4_u10avx2(__m256d);
#endif

// four flights' plain step: the state and its derivative at the start, the inputs and the
// constants, one lane each
typedef struct {
    double x[ST_COUNT][BATCH_W], k1[ST_COUNT][BATCH_W];
    double t[4][BATCH_W], ul[BATCH_W];
    double d[BATCH_W], omega[BATCH_W], g[BATCH_W], h[BATCH_W];
    double mu[BATCH_W], inv_mq[BATCH_W], inv_mp[BATCH_W], inv_iq[BATCH_W];
} Lanes;

// the constants of a plain step, loaded once per step
typedef struct {
    __m256d t[4], ul, d, omega, g, mu, inv_mq, inv_mp, inv_iq;
    bool fast_trig; // SLEEF's vector sincos in place of libm's per lane
} LaneConst;

// sin and cos of each lane of v by libm, as dynamics.c takes them
BATCH_INLINE void sincos4(bool fast, __m256d v, __m256d *s, __m256d *c) {
#if defined(QT_HAVE_SLEEF)
    if (fast) {
        SleefPair4 r = Sleef_sincosd4_u10avx2(v);
        *s = r.x;
        *c = r.y;
        return;
    }
#else
    (void)fast;
#endif
    double a[BATCH_W], sa[BATCH_W], ca[BATCH_W];
    _mm256_storeu_pd(a, v);
    for (int j = 0; j < BATCH_W; j++) {
        sa[j] = sin(a[j]);
        ca[j] = cos(a[j]);
    }
    *s = _mm256_loadu_pd(sa);
    *c = _mm256_loadu_pd(ca);
}

#define ADD _mm256_add_pd
#define SUB _mm256_sub_pd
#define MUL _mm256_mul_pd

// dynamics.c's taut_derivs with thrusts from the command, no drag, no rope damping, the
// closed-form tension and the first-order winch: the same operations in the same order
BATCH_INLINE void derivs4(const LaneConst *c, const __m256d *x, __m256d *dx) {
    __m256d zero = _mm256_setzero_pd(), neg = _mm256_set1_pd(-0.0);
    __m256d l = x[ST_L], ld = x[ST_LD], phid = x[ST_PHID];
    __m256d inv_l = _mm256_div_pd(_mm256_set1_pd(1.0), l);
    __m256d sth, cth, sph, cph;
    sincos4(c->fast_trig, x[ST_TH], &sth, &cth);
    // mixer_unmix
    __m256d t01 = ADD(c->t[0], c->t[1]), t23 = ADD(c->t[2], c->t[3]);
    __m256d ttot = ADD(t01, t23), tau = MUL(c->d, SUB(t23, t01));
    __m256d fqx = MUL(_mm256_xor_pd(ttot, neg), sth), fqz = MUL(ttot, cth);
    __m256d fpx = zero, fpz = zero;
    sincos4(c->fast_trig, x[ST_PHI], &sph, &cph);
    __m256d ux = sph, uz = _mm256_xor_pd(cph, neg), tx = cph, tz = sph;

    __m256d ldd = MUL(c->omega, SUB(c->ul, ld));
    __m256d fpu = ADD(MUL(fpx, ux), MUL(fpz, uz)), fqu = ADD(MUL(fqx, ux), MUL(fqz, uz));
    __m256d q =
        MUL(c->mu,
            SUB(ADD(SUB(MUL(fpu, c->inv_mp), MUL(fqu, c->inv_mq)), MUL(MUL(l, phid), phid)), ldd));
    __m256d ax = MUL(ADD(fqx, MUL(q, ux)), c->inv_mq);
    __m256d az = SUB(MUL(ADD(fqz, MUL(q, uz)), c->inv_mq), c->g);
    __m256d fpt = ADD(MUL(fpx, tx), MUL(fpz, tz)), fqt = ADD(MUL(fqx, tx), MUL(fqz, tz));
    __m256d phidd = MUL(
        SUB(SUB(MUL(fpt, c->inv_mp), MUL(fqt, c->inv_mq)), MUL(MUL(_mm256_set1_pd(2.0), ld), phid)),
        inv_l);

    dx[ST_XQ] = x[ST_XQD];
    dx[ST_ZQ] = x[ST_ZQD];
    dx[ST_TH] = x[ST_THD];
    dx[ST_XQD] = ax;
    dx[ST_ZQD] = az;
    dx[ST_THD] = MUL(tau, c->inv_iq);
    dx[ST_L] = ld;
    dx[ST_PHI] = phid;
    dx[ST_LD] = ldd;
    dx[ST_PHID] = phidd;
}

// rk4.h's rk4_step over four lanes, k1 given
static BATCH_AVX2 void rk4_lanes(Lanes *ln, bool fast_trig) {
    static const double a[4] = RK4_A, b[4] = RK4_B;
    LaneConst c;
    c.fast_trig = fast_trig;
    for (int i = 0; i < 4; i++) {
        c.t[i] = _mm256_loadu_pd(ln->t[i]);
    }
    c.ul = _mm256_loadu_pd(ln->ul);
    c.d = _mm256_loadu_pd(ln->d);
    c.omega = _mm256_loadu_pd(ln->omega);
    c.g = _mm256_loadu_pd(ln->g);
    c.mu = _mm256_loadu_pd(ln->mu);
    c.inv_mq = _mm256_loadu_pd(ln->inv_mq);
    c.inv_mp = _mm256_loadu_pd(ln->inv_mp);
    c.inv_iq = _mm256_loadu_pd(ln->inv_iq);
    __m256d h = _mm256_loadu_pd(ln->h);
    __m256d x[ST_COUNT], k[ST_COUNT], acc[ST_COUNT], xs[ST_COUNT];
    for (int i = 0; i < ST_COUNT; i++) {
        x[i] = _mm256_loadu_pd(ln->x[i]);
        k[i] = _mm256_loadu_pd(ln->k1[i]);
        acc[i] = MUL(_mm256_set1_pd(b[0]), k[i]);
    }
    for (int st = 1; st < 4; st++) {
        __m256d ah = MUL(_mm256_set1_pd(a[st]), h);
        for (int i = 0; i < ST_COUNT; i++) {
            xs[i] = ADD(x[i], MUL(ah, k[i]));
        }
        derivs4(&c, xs, k);
        __m256d bs = _mm256_set1_pd(b[st]);
        for (int i = 0; i < ST_COUNT; i++) {
            acc[i] = ADD(acc[i], MUL(bs, k[i]));
        }
    }
    for (int i = 0; i < ST_COUNT; i++) {
        _mm256_storeu_pd(ln->x[i], ADD(x[i], MUL(h, acc[i])));
    }
}

// flight sim into lane j
static void lane_load(Lanes *ln, int j, const Sim *sim) {
    for (int i = 0; i < ST_COUNT; i++) {
        ln->x[i][j] = sim->x[i];
        ln->k1[i][j] = sim->k1[i];
    }
    for (int i = 0; i < 4; i++) {
        ln->t[i][j] = sim->u.u[IN_T1 + i];
    }
    ln->ul[j] = sim->u.u[IN_UL];
    ln->d[j] = sim->p.d;
    ln->omega[j] = sim->p.winch_omega;
    ln->g[j] = sim->p.g;
    ln->h[j] = sim->def.dt;
    ln->mu[j] = sim->dc.mu;
    ln->inv_mq[j] = sim->dc.inv_mq;
    ln->inv_mp[j] = sim->dc.inv_mp;
    ln->inv_iq[j] = sim->dc.inv_iq;
}

// the vector path over flights idx[0..m-1] (all plain): integrate four at a time (the last
// group filled up with copies of its first flight), then each flight's own end of the step
static void step_vector(SimBatch *b, const int *idx, int m) {
    Lanes ln;
    for (int g = 0; g < m; g += BATCH_W) {
        int w = m - g < BATCH_W ? m - g : BATCH_W;
        for (int j = 0; j < BATCH_W; j++) {
            lane_load(&ln, j, &b->sims[idx[g + (j < w ? j : 0)]]);
        }
        rk4_lanes(&ln, b->fast_trig);
        for (int j = 0; j < w; j++) {
            Sim *sim = &b->sims[idx[g + j]];
            State before = sim->s;
            for (int i = 0; i < ST_COUNT; i++) {
                sim->x[i] = ln.x[i][j];
            }
            sim_step_integrated(sim, &before);
        }
    }
}

#endif

int simbatch_step_range(SimBatch *b, int from, int to, unsigned long long *vec,
                        unsigned long long *sca) {
    int running = 0;
#if BATCH_X86
    enum { CHUNK = 64 };
    int idx[CHUNK], m = 0;
#endif
    for (int i = from; i < to; i++) {
        Sim *sim = &b->sims[i];
        if (sim->status != SIM_OK) {
            continue;
        }
#if BATCH_X86
        if (b->vector && sim_step_plain(sim)) {
            idx[m++] = i;
            if (m == CHUNK) {
                step_vector(b, idx, m);
                *vec += (unsigned long long)m;
                m = 0;
            }
            continue;
        }
#endif
        sim_step(sim);
        *sca += 1;
    }
#if BATCH_X86
    if (m > 0) {
        step_vector(b, idx, m);
        *vec += (unsigned long long)m;
    }
#endif
    for (int i = from; i < to; i++) {
        running += b->sims[i].status == SIM_OK;
    }
    return running;
}

int simbatch_run_range(SimBatch *b, int from, int to, long steps, unsigned long long *vec,
                       unsigned long long *sca) {
    // a few flights at a time through all the steps, so that their data stays in cache
    enum { GROUP = 8 };
    for (int g = from; g < to; g += GROUP) {
        int end = to - g < GROUP ? to : g + GROUP;
        for (long k = 0; k < steps; k++) {
            if (simbatch_step_range(b, g, end, vec, sca) == 0) {
                break;
            }
        }
    }
    int running = 0;
    for (int i = from; i < to; i++) {
        running += b->sims[i].status == SIM_OK;
    }
    return running;
}

int simbatch_run(SimBatch *b, long steps) {
    unsigned long long vec = 0, sca = 0;
    int running = simbatch_run_range(b, 0, b->n, steps, &vec, &sca);
    b->steps_vec += vec;
    b->steps_sca += sca;
    return running;
}

int simbatch_step(SimBatch *b) {
    unsigned long long vec = 0, sca = 0;
    int running = simbatch_step_range(b, 0, b->n, &vec, &sca);
    b->steps_vec += vec;
    b->steps_sca += sca;
    return running;
}

int simbatch_init(SimBatch *b, const SimDef *defs, int n, SimBatchPath path, char *err,
                  size_t errsz) {
    *b = (SimBatch){0};
    if (n < 1) {
        snprintf(err, errsz, "a batch needs at least one flight (got %d)", n);
        return -1;
    }
    if (path == SIMBATCH_PATH_VECTOR && !simbatch_vector_available()) {
        snprintf(err, errsz, "the vector path needs AVX2, which this machine does not have");
        return -1;
    }
    Sim *sims = calloc((size_t)n, sizeof *sims);
    if (sims == NULL) {
        snprintf(err, errsz, "out of memory for %d flights", n);
        return -1;
    }
    for (int i = 0; i < n; i++) {
        if (sim_init(&sims[i], &defs[i]) != 0) {
            snprintf(err, errsz, "flight %d: %s", i, sims[i].reason);
            free(sims);
            return -1;
        }
    }
    *b = (SimBatch){.sims = sims,
                    .n = n,
                    .vector = path == SIMBATCH_PATH_VECTOR ||
                              (path == SIMBATCH_PATH_AUTO && simbatch_vector_available())};
    return 0;
}

void simbatch_free(SimBatch *b) {
    free(b->sims);
    *b = (SimBatch){0};
}

void simbatch_reset(SimBatch *b) {
    for (int i = 0; i < b->n; i++) {
        sim_reset(&b->sims[i]);
    }
    b->steps_vec = b->steps_sca = 0;
}

bool simbatch_fast_trig_available(void) {
#if defined(QT_HAVE_SLEEF)
    return simbatch_vector_available();
#else
    return false;
#endif
}

int simbatch_set_fast_trig(SimBatch *b, bool on) {
    if (on && !(b->vector && simbatch_fast_trig_available())) {
        return -1;
    }
    b->fast_trig = on;
    return 0;
}

Sim *simbatch_sim(SimBatch *b, int i) {
    return &b->sims[i];
}

double simbatch_vector_share(const SimBatch *b) {
    unsigned long long all = b->steps_vec + b->steps_sca;
    return all > 0 ? (double)b->steps_vec / (double)all : 0.0;
}
