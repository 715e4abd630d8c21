#include "rset.h"

#include <math.h>
#include <string.h>

// an upper bound of a sum of n nonnegative terms computed in round-to-nearest
static inline double up_sum(double s, int n) {
    return s * (1.0 + (double)(n + 4) * 0x1p-52) + 0x1p-1074;
}

// gamma_n: the relative error bound of an n-term dot product, any order, with or without FMA
static inline double gam(int n) {
    return (double)(2 * n + 8) * 0x1p-53;
}

void rset_init(RSet *s, int n, const double *lo, const double *hi, const int *side, int p) {
    memset(s, 0, sizeof *s);
    s->n = n;
    s->p = p;
    for (int i = 0; i < n; i++) {
        Iv x = iv_mk(lo[i], hi[i]);
        s->c[i] = iv_mid(x);
        s->A[i][i] = 1.0;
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
            // a fixed entry: its rounding of the centre (none for a double) in b
            s->b[i] = fmax(s->c[i] - lo[i], hi[i] - s->c[i]);
        }
    }
}

void rset_hull(const RSet *s, Iv *x) {
    int n = s->n;
    for (int i = 0; i < n; i++) {
        double h = s->b[i];
        for (int q = 0; q < s->p; q++) {
            h += fabs(s->G[i][q]);
        }
        for (int k = 0; k < n; k++) {
            h += fabs(s->A[i][k]) * s->r[k];
        }
        h = up_sum(h, s->p + n + 1);
        x[i] = iv_widen(iv_pt(s->c[i]), h);
    }
}

// Householder QR of P (n x n, columns taken largest first): Q into q (orthogonal to rounding)
static void qr_q(int n, double P[RD_MAX][RD_MAX], double q[RD_MAX][RD_MAX]) {
    double norm[RD_MAX];
    int ord[RD_MAX];
    for (int k = 0; k < n; k++) {
        double s = 0.0;
        for (int i = 0; i < n; i++) {
            s += P[i][k] * P[i][k];
        }
        norm[k] = s;
        ord[k] = k;
    }
    for (int a = 1; a < n; a++) {
        int o = ord[a];
        int b = a - 1;
        while (b >= 0 && norm[ord[b]] < norm[o]) {
            ord[b + 1] = ord[b];
            b--;
        }
        ord[b + 1] = o;
    }
    double R[RD_MAX][RD_MAX];
    for (int i = 0; i < n; i++) {
        for (int k = 0; k < n; k++) {
            R[i][k] = P[i][ord[k]];
            q[i][k] = i == k ? 1.0 : 0.0;
        }
    }
    double v[RD_MAX];
    for (int k = 0; k < n; k++) {
        double s = 0.0;
        for (int i = k; i < n; i++) {
            s += R[i][k] * R[i][k];
        }
        double nk = sqrt(s);
        if (!(nk > 1e-300)) {
            continue;
        }
        double alpha = R[k][k] > 0.0 ? -nk : nk;
        for (int i = 0; i < n; i++) {
            v[i] = i < k ? 0.0 : R[i][k];
        }
        v[k] -= alpha;
        double vv = 0.0;
        for (int i = k; i < n; i++) {
            vv += v[i] * v[i];
        }
        if (!(vv > 0.0)) {
            continue;
        }
        // R <- H R, q <- q H with H = I - 2 v v^T / v^T v
        for (int j = k; j < n; j++) {
            double d = 0.0;
            for (int i = k; i < n; i++) {
                d += v[i] * R[i][j];
            }
            d = 2.0 * d / vv;
            for (int i = k; i < n; i++) {
                R[i][j] -= d * v[i];
            }
        }
        for (int i = 0; i < n; i++) {
            double d = 0.0;
            for (int j = k; j < n; j++) {
                d += q[i][j] * v[j];
            }
            d = 2.0 * d / vv;
            for (int j = k; j < n; j++) {
                q[i][j] -= d * v[j];
            }
        }
    }
}

void rset_map(RSet *s, const Iv *fc, const Iv *J) {
    int n = s->n, p = s->p;
    double hr[RD_MAX], e[RD_MAX];
    double Jm[RD_MAX][RD_MAX], Jr[RD_MAX][RD_MAX];
    for (int i = 0; i < n; i++) {
        double h = s->b[i];
        for (int q = 0; q < p; q++) {
            h += fabs(s->G[i][q]);
        }
        for (int k = 0; k < n; k++) {
            h += fabs(s->A[i][k]) * s->r[k];
        }
        hr[i] = up_sum(h, p + n + 1);
        for (int j = 0; j < n; j++) {
            Iv x = J[i * RD_MAX + j];
            Jm[i][j] = iv_mid(x);
            Jr[i][j] = iv_rad(x);
        }
    }

    // what goes beside the linear part: the centre's enclosure, the Jacobian's spread over
    // the hull, the residue b mapped, and the rounding of the products below
    double G2[RD_MAX][RG_MAX], M[RD_MAX][RD_MAX];
    for (int i = 0; i < n; i++) {
        double acc = iv_rad(fc[i]);
        int terms = 1;
        for (int j = 0; j < n; j++) {
            acc += Jr[i][j] * hr[j] + fabs(Jm[i][j]) * s->b[j];
            terms += 2;
        }
        double rg = 0.0;
        for (int q = 0; q < p; q++) {
            double d = 0.0, a = 0.0;
            for (int j = 0; j < n; j++) {
                d += Jm[i][j] * s->G[j][q];
                a += fabs(Jm[i][j] * s->G[j][q]);
            }
            G2[i][q] = d;
            rg += a;
        }
        double rm = 0.0;
        for (int k = 0; k < n; k++) {
            double d = 0.0, a = 0.0;
            for (int j = 0; j < n; j++) {
                d += Jm[i][j] * s->A[j][k];
                a += fabs(Jm[i][j] * s->A[j][k]);
            }
            M[i][k] = d;
            rm += a * s->r[k];
        }
        acc += gam(n) * (rg + rm) * (1.0 + 1e-10);
        e[i] = up_sum(acc, terms + 2);
    }

    // the new coordinates: Q of M diag(r), its columns largest first
    double P[RD_MAX][RD_MAX], Q[RD_MAX][RD_MAX];
    for (int i = 0; i < n; i++) {
        for (int k = 0; k < n; k++) {
            P[i][k] = M[i][k] * s->r[k];
        }
    }
    qr_q(n, P, Q);

    // r' = |Q^T M| r + |Q^T| e, and the residue (I - Q Q^T) of |M| r + e
    double rn[RD_MAX], sv[RD_MAX];
    for (int i = 0; i < n; i++) {
        double a = e[i];
        for (int k = 0; k < n; k++) {
            a += fabs(M[i][k]) * s->r[k];
        }
        sv[i] = up_sum(a, n + 1);
    }
    for (int i = 0; i < n; i++) {
        double acc = 0.0;
        for (int k = 0; k < n; k++) {
            double w = 0.0, wa = 0.0;
            for (int j = 0; j < n; j++) {
                w += Q[j][i] * M[j][k];
                wa += fabs(Q[j][i] * M[j][k]);
            }
            acc += (fabs(w) + gam(n) * wa * (1.0 + 1e-10)) * s->r[k];
        }
        for (int j = 0; j < n; j++) {
            acc += fabs(Q[j][i]) * e[j];
        }
        rn[i] = up_sum(acc, 2 * n);
    }
    double bn[RD_MAX];
    for (int i = 0; i < n; i++) {
        double acc = 0.0;
        for (int j = 0; j < n; j++) {
            double d = i == j ? 1.0 : 0.0, da = 0.0;
            for (int k = 0; k < n; k++) {
                d -= Q[i][k] * Q[j][k];
                da += fabs(Q[i][k] * Q[j][k]);
            }
            acc += (fabs(d) + gam(n + 1) * (da + 1.0) * (1.0 + 1e-10)) * sv[j];
        }
        bn[i] = up_sum(acc, n);
    }

    for (int i = 0; i < n; i++) {
        s->c[i] = iv_mid(fc[i]);
        for (int q = 0; q < p; q++) {
            s->G[i][q] = G2[i][q];
        }
        for (int k = 0; k < n; k++) {
            s->A[i][k] = Q[i][k];
        }
        s->r[i] = rn[i];
        s->b[i] = bn[i];
    }
}
