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
// Threads: batch_step_range on disjoint ranges may run on different threads at once (the
// flights share nothing); everything else from one thread at a time.
#pragma once

#include <stdbool.h>
#include <stddef.h>

#include "sim.h"

// which integration a batch uses
typedef enum {
    BATCH_PATH_AUTO,   // the vector path where the machine has AVX2, else scalar
    BATCH_PATH_SCALAR, // sim_step for every flight
    BATCH_PATH_VECTOR, // the vector path (batch_init fails without AVX2)
    BATCH_PATH_COUNT
} BatchPath;

// "auto", "scalar", "vector"
extern const char *const batch_path_names[BATCH_PATH_COUNT];

typedef struct {
    Sim *sims;                    // the flights, n of them (owned)
    int n;                        // number of flights
    bool vector;                  // the vector path is in use
    unsigned long long steps_vec; // flight-steps integrated on the vector path
    unsigned long long steps_sca; // flight-steps taken on the scalar path
} Batch;

// the machine can run the vector path (AVX2); any thread.
bool batch_vector_available(void);

// set up n >= 1 flights from defs[0..n-1] (copied; what they point to, such as open-loop rows
// or a network, must outlive the batch) on the given path. Allocates about 130 kB a flight.
// Returns 0, or -1 with a reason in err (naming the flight) and nothing to free.
int batch_init(Batch *b, const SimDef *defs, int n, BatchPath path, char *err, size_t errsz);

// free what batch_init allocated; b may be zeroed or already freed.
void batch_free(Batch *b);

// every flight back to t = 0 (sim_reset), the path counters to zero.
void batch_reset(Batch *b);

// one step of every running flight (a stopped one stays as it stopped). Returns the number
// of flights still SIM_OK.
int batch_step(Batch *b);

// one step of the running flights from..to-1 (0 <= from <= to <= n), for one thread's share;
// the path counters are added to *vec and *sca (the caller sums them into b). Returns the
// number of those flights still SIM_OK.
int batch_step_range(Batch *b, int from, int to, unsigned long long *vec, unsigned long long *sca);

// flight i (0 <= i < n): read its state, events and statistics, or set references and gains
// through the sim_* calls between steps.
Sim *batch_sim(Batch *b, int i);

// share of flight-steps on the vector path so far, 0..1 (0 before any step)
double batch_vector_share(const Batch *b);
