#include "rset.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

// an upper bound of a sum of n nonnegative terms computed in round-to-nearest
static inline double up_sum(double s, int n) {
    return s * (1.0 + (double)(n + 4) * 0x1p-52) + 0x1p-1074;
}

// gamma_n: the relative error bound of an n-term dot product, any order, with or without FMA
static inline double gam(int n) {
    return (double)(2 * n + 8) * 0x1p-53;
}

void rset_init(RSet *s, int n, const double *lo, const double *hi, const int *side, int p,
               double (*E)[RD_MAX]) {
    memset(s, 0, sizeof *s);
    s->n = n;
    s->p = p;
    s->E = E;
    for (int i = 0; i < n; i++) {
        s->c[i] = iv_mid(iv_mk(lo[i], hi[i]));
    }
    for (int q = 0; q < p; q++) {
        int i = side[q];
        s->G[i][q] = iv_rad(iv_mk(lo[i], hi[i]));
    }
    for (int i = 0; i < n; i++) {
        bool is_side = false;
        for (int q = 0; q < p; q++) {
            is_side |= side[q] == i;
        }
        if (!is_side) {
            s->H[i] = fmax(s->c[i] - lo[i], hi[i] - s->c[i]);
        }
    }
}

// the hull's radius of entry i about the centre (an upper bound)
static double radius(const RSet *s, int i) {
    double h = s->H[i];
    for (int q = 0; q < s->p; q++) {
        h += fabs(s->G[i][q]);
    }
    for (int q = 0; q < s->ne; q++) {
        h += fabs(s->E[q][i]);
    }
    return up_sum(h, s->p + s->ne + 1);
}

void rset_hull(const RSet *s, Iv *x) {
    for (int i = 0; i < s->n; i++) {
        x[i] = iv_widen(iv_pt(s->c[i]), radius(s, i));
    }
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

// past RSET_EMAX columns: the smaller half boxed into H
static void reduce(RSet *s) {
    int n = s->n;
    static _Thread_local double norm[RSET_EMAX], sorted[RSET_EMAX];
    for (int q = 0; q < s->ne; q++) {
        double a = 0.0;
        for (int i = 0; i < n; i++) {
            a += fabs(s->E[q][i]);
        }
        norm[q] = sorted[q] = a;
    }
    qsort(sorted, (size_t)s->ne, sizeof sorted[0], cmp_double);
    double thr = sorted[s->ne / 2];
    int m = 0;
    for (int q = 0; q < s->ne; q++) {
        if (norm[q] < thr) {
            for (int i = 0; i < n; i++) {
                s->H[i] += fabs(s->E[q][i]);
            }
        } else {
            if (m != q) {
                memcpy(s->E[m], s->E[q], sizeof s->E[0]);
            }
            m++;
        }
    }
    for (int i = 0; i < n; i++) {
        s->H[i] = up_sum(s->H[i], s->ne);
    }
    s->ne = m;
}

void rset_map(RSet *s, const Iv *fc, const Iv *J) {
    int n = s->n, p = s->p;
    double hr[RD_MAX], e[RD_MAX], Hn[RD_MAX];
    double Jm[RD_MAX][RD_MAX], Jr[RD_MAX][RD_MAX];
    for (int i = 0; i < n; i++) {
        hr[i] = radius(s, i);
        for (int j = 0; j < n; j++) {
            Iv x = J[i * RD_MAX + j];
            Jm[i][j] = iv_mid(x);
            Jr[i][j] = iv_rad(x);
        }
    }
    // what goes beside the linear part: the centre's enclosure, the Jacobian's spread over
    // the hull, and the rounding of the products below; the block box mapped by |J|
    for (int i = 0; i < n; i++) {
        double acc = iv_rad(fc[i]), mag = 0.0, hb = 0.0;
        for (int j = 0; j < n; j++) {
            acc += Jr[i][j] * hr[j];
            mag += fabs(Jm[i][j]) * (hr[j] - s->H[j] > 0.0 ? hr[j] - s->H[j] : 0.0);
            hb += (fabs(Jm[i][j]) + Jr[i][j]) * s->H[j];
        }
        acc += gam(n) * mag * (1.0 + 1e-10);
        e[i] = up_sum(acc, 3 * n + 2);
        Hn[i] = up_sum(hb + e[i], 2 * n + 1);
    }
    // the columns through the linear part
    double col[RD_MAX];
    for (int q = 0; q < p; q++) {
        for (int i = 0; i < n; i++) {
            double d = 0.0;
            for (int j = 0; j < n; j++) {
                d += Jm[i][j] * s->G[j][q];
            }
            col[i] = d;
        }
        for (int i = 0; i < n; i++) {
            s->G[i][q] = col[i];
        }
    }
    for (int q = 0; q < s->ne; q++) {
        double *g = s->E[q];
        for (int i = 0; i < n; i++) {
            double d = 0.0;
            for (int j = 0; j < n; j++) {
                d += Jm[i][j] * g[j];
            }
            col[i] = d;
        }
        memcpy(g, col, sizeof(double) * (size_t)n);
    }
    for (int i = 0; i < n; i++) {
        s->c[i] = iv_mid(fc[i]);
        s->H[i] = Hn[i];
    }
    // a block's additions join E as columns
    s->steps++;
    if (s->steps % RSET_BLOCK == 0) {
        while (s->ne + n > RSET_EMAX) {
            reduce(s);
        }
        for (int i = 0; i < n; i++) {
            if (s->H[i] > 0.0) {
                memset(s->E[s->ne], 0, sizeof s->E[0]);
                s->E[s->ne][i] = s->H[i];
                s->ne++;
                s->H[i] = 0.0;
            }
        }
    }
}
