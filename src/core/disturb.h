// Disturbances (seed §3.4): wind with gusts and seeded turbulence, and the random numbers
// behind it and behind sensor noise. Deterministic for a given seed.
#pragma once

#include <stdint.h>

#include "types.h"

// xoshiro256** seeded through splitmix64
typedef struct {
    uint64_t s[4];
} Rng;

// a stream for seed; different stream numbers give independent sequences.
void rng_seed(Rng *r, uint64_t seed, uint64_t stream);

// uniform in [0, 1)
double rng_uniform(Rng *r);

// standard normal (Box-Muller)
double rng_gauss(Rng *r);

// a scripted gust: 1 - cos shape from t0 over duration to a peak of (vx, vz) [m/s]
typedef struct {
    double t0, duration;
    double vx, vz;
} Gust;

#define GUSTS_MAX 8

// every disturbance of a run; all zero means none
typedef struct {
    double wind[2];        // mean wind [m/s]
    Gust gusts[GUSTS_MAX]; // scripted gusts
    int ngusts;
    double turb_sigma;      // turbulence standard deviation per axis [m/s]
    double turb_tau;        // turbulence correlation time [s]
    double noise[ST_COUNT]; // sensor noise standard deviation per state (SI, rad)
    double noise_q;         // tension sensor noise [N]
    double sensor_delay;    // measurement delay [s]
    double actuator_delay;  // command delay [s]
} Disturb;

// the turbulence process (first-order Gauss-Markov per axis)
typedef struct {
    Rng rng;
    double v[2]; // current turbulence [m/s]
} Turbulence;

void turb_init(Turbulence *tb, uint64_t seed);

// wind velocity [m/s] at time t: mean + gusts + turbulence; advances the turbulence by dt
// (an exact discretisation, so the statistics do not depend on dt).
void wind_sample(const Disturb *d, Turbulence *tb, double t, double dt, double w[2]);

// the scripted gust in force at time t (the first of several), or -1 when none is
int wind_gust_active(const Disturb *d, double t);

// the next scripted gust to start after time t, or -1 when none is left
int wind_gust_next(const Disturb *d, double t);
