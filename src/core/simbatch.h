// Many flights stepped together: N runs of one config, each with its own SimDef (parameters,
// initial state, references, seed), for campaigns, training and reinforcement learning.
//
// One physics, two speeds. Each flight is a whole Sim, and everything but the integration of
// the common case is the Sim's own code: controller, limits, events, safety, statistics,
// scenario and contacts run per flight exactly as sim_step runs them. The integration of a
// step is vectorised, four flights to an AVX2 register (chosen at run time, so the baseline
// x86-64 build runs everywhere), for the flights whose step is plain (sim_internal.h
// sim_step_plain: taut rope, no drag or wind, no rotor lag, closed-form tension, first-order
// winch, no rope damping); the rest take sim_step itself, the scalar path, for that step, and
// come back when they are plain again. The vector path does the same operations in the same
// order as dynamics.c (no FMA contraction) with the same trig (libm's sin and cos, per lane),
// so a flight's trajectory, events and results are bit for bit those of its Sim stepped alone.
//
// Threads: simbatch_step_range and simbatch_run_range on disjoint ranges may run on different
// threads at once (the flights share nothing); everything else from one thread at a time.
//
// Use (a VecEnv steps one step at a time and reads each flight between steps; a campaign runs
// whole flights):
//   SimDef defs[64];                       // each from one config, varied per flight
//   SimBatch b;
//   if (simbatch_init(&b, defs, 64, SIMBATCH_PATH_AUTO, err, sizeof err) != 0) { ... }
//   simbatch_step(&b);                     // one step of every running flight
//   Sim *s = simbatch_sim(&b, 3);          // read s->s, s->q, events; sim_set_reference(s, ..)
//   simbatch_run(&b, sim_steps_total(s));  // or whole flights at once
//   simbatch_free(&b);
// A flight that stops (crash, divergence, abort) stays stopped until simbatch_reset.
#pragma once

#include <stdbool.h>
#include <stddef.h>

#include "sim.h"

// which integration a batch uses
typedef enum {
    SIMBATCH_PATH_AUTO,   // the vector path where the machine has AVX2, else scalar
    SIMBATCH_PATH_SCALAR, // sim_step for every flight
    SIMBATCH_PATH_VECTOR, // the vector path (simbatch_init fails without AVX2)
    SIMBATCH_PATH_COUNT
} SimBatchPath;

// "auto", "scalar", "vector"
extern const char *const simbatch_path_names[SIMBATCH_PATH_COUNT];

typedef struct {
    Sim *sims;                    // the flights, n of them (owned)
    int n;                        // number of flights
    bool vector;                  // the vector path is in use
    bool fast_trig;               // the vector path takes SLEEF's trig (not bit-identical)
    unsigned long long steps_vec; // flight-steps integrated on the vector path
    unsigned long long steps_sca; // flight-steps taken on the scalar path
} SimBatch;

// the machine can run the vector path (AVX2); any thread.
bool simbatch_vector_available(void);

// set up n >= 1 flights from defs[0..n-1] (copied; what they point to, such as open-loop rows
// or a network, must outlive the batch) on the given path. Allocates about 130 kB a flight.
// Returns 0, or -1 with a reason in err (naming the flight) and nothing to free.
int simbatch_init(SimBatch *b, const SimDef *defs, int n, SimBatchPath path, char *err,
                  size_t errsz);

// free what simbatch_init allocated; b may be zeroed or already freed.
void simbatch_free(SimBatch *b);

// every flight back to t = 0 (sim_reset), the path counters to zero.
void simbatch_reset(SimBatch *b);

// one step of every running flight (a stopped one stays as it stopped). Returns the number
// of flights still SIM_OK.
int simbatch_step(SimBatch *b);

// one step of the running flights from..to-1 (0 <= from <= to <= n), for one thread's share;
// the path counters are added to *vec and *sca (the caller sums them into b). Returns the
// number of those flights still SIM_OK.
int simbatch_step_range(SimBatch *b, int from, int to, unsigned long long *vec,
                        unsigned long long *sca);

// steps steps of every running flight, a few flights at a time through all the steps (their
// data stays in cache: much faster than simbatch_step in a loop for a large batch, and the same
// result, since the flights are independent). Returns the number still SIM_OK.
int simbatch_run(SimBatch *b, long steps);

// simbatch_run over flights from..to-1, for one thread's share (counters as
// simbatch_step_range)
int simbatch_run_range(SimBatch *b, int from, int to, long steps, unsigned long long *vec,
                       unsigned long long *sca);

// SLEEF's vector sincos can replace libm's on the vector path (built with SLEEF, AVX2); any
// thread.
bool simbatch_fast_trig_available(void);

// the vector path takes SLEEF's vector sincos (on) or libm's per lane (off, the default).
// SLEEF's is within an ulp of libm's but not equal to it, so with it on a flight's trajectory
// is close to its Sim's (about 1e-12 over 10 s here) but no longer bit for bit, and a
// threshold crossing can move by a step: for measuring what the trig costs, or for campaigns
// that accept that. Returns 0, or -1 when the vector path or SLEEF is not there.
int simbatch_set_fast_trig(SimBatch *b, bool on);

// flight i (0 <= i < n): read its state, events and statistics, or set references and gains
// through the sim_* calls between steps.
Sim *simbatch_sim(SimBatch *b, int i);

// share of flight-steps on the vector path so far, 0..1 (0 before any step)
double simbatch_vector_share(const SimBatch *b);
