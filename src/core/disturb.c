#include "disturb.h"

#include <math.h>

static uint64_t splitmix64(uint64_t *x) {
    uint64_t z = (*x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

void rng_seed(Rng *r, uint64_t seed, uint64_t stream) {
    uint64_t x = seed ^ (stream * 0xD1B54A32D192ED03ull);
    for (int i = 0; i < 4; i++) {
        r->s[i] = splitmix64(&x);
    }
}

static uint64_t rotl(uint64_t x, int k) {
    return (x << k) | (x >> (64 - k));
}

static uint64_t rng_next(Rng *r) {
    uint64_t *s = r->s;
    uint64_t out = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return out;
}

double rng_uniform(Rng *r) {
    return (double)(rng_next(r) >> 11) * 0x1.0p-53;
}

double rng_gauss(Rng *r) {
    // Box-Muller on (0, 1]: never log(0)
    double u1 = 1.0 - rng_uniform(r), u2 = rng_uniform(r);
    return sqrt(-2.0 * log(u1)) * cos(2.0 * QT_PI * u2);
}

void turb_init(Turbulence *tb, uint64_t seed) {
    rng_seed(&tb->rng, seed, 1);
    tb->v[0] = tb->v[1] = 0.0;
}

int wind_gust_active(const Disturb *d, double t) {
    for (int k = 0; k < d->ngusts; k++) {
        double x = (t - d->gusts[k].t0) / d->gusts[k].duration;
        if (x >= 0.0 && x <= 1.0) {
            return k;
        }
    }
    return -1;
}

int wind_gust_next(const Disturb *d, double t) {
    int best = -1;
    for (int k = 0; k < d->ngusts; k++) {
        if (d->gusts[k].t0 > t && (best < 0 || d->gusts[k].t0 < d->gusts[best].t0)) {
            best = k;
        }
    }
    return best;
}

void wind_sample(const Disturb *d, Turbulence *tb, double t, double dt, double w[2]) {
    w[0] = d->wind[0];
    w[1] = d->wind[1];
    for (int k = 0; k < d->ngusts; k++) {
        const Gust *g = &d->gusts[k];
        double x = (t - g->t0) / g->duration;
        if (x >= 0.0 && x <= 1.0) {
            double shape = 0.5 * (1.0 - cos(2.0 * QT_PI * x));
            w[0] += g->vx * shape;
            w[1] += g->vz * shape;
        }
    }
    if (d->turb_sigma > 0.0) {
        w[0] += tb->v[0];
        w[1] += tb->v[1];
        // v <- a v + sigma sqrt(1 - a^2) n, a = exp(-dt/tau)
        double a = exp(-dt / d->turb_tau), b = d->turb_sigma * sqrt(1.0 - a * a);
        tb->v[0] = a * tb->v[0] + b * rng_gauss(&tb->rng);
        tb->v[1] = a * tb->v[1] + b * rng_gauss(&tb->rng);
    }
}
