// Many flights stepped together: N runs of one config, each with its own SimDef (parameters,
// initial state, references, seed), for campaigns, training and reinforcement learning.
//
// One physics, two speeds. Each flight is a whole Sim, and the common case is vectorised four
// flights to a pack:
//  - a flight whose step is plain and quiet (sim_internal.h sim_step_plain, and besides: its
//    own PID cascade at every step, no delay, noise, wind or scenario at work, no event open)
//    lives in its pack: the pack's arrays (structure of arrays, four lanes) are its state of
//    record across steps, and the whole step (RK4, contact and length checks, the cascade,
//    the mixer, the actuator limits, the tension, the statistics, the safety margins and the
//    divergence checks) runs on the four lanes at once with its Sim left behind;
//  - a lane whose step turns out not quiet (it would touch the ground, go slack, saturate, hit
//    a limit or a safety rule, or is not finite) keeps nothing of the vector step's end: its
//    Sim is brought up to date, takes the integrated state and finishes the step with the
//    scalar code (sim.c), which owns every event; it comes back into its pack at the first
//    step that is quiet again;
//  - a flight that is plain but not quiet (a scenario playing, noise, delays, a network) is
//    integrated in a scratch pack and finished by the scalar code; any other takes sim_step.
// The kernels do the same operations in the same order as dynamics.c, pid.c, mixer.c and
// sim.c (no FMA contraction) with the same trig (qtmath.h: SLEEF's deterministic sincos, or
// libm's where the build has no SLEEF), so a flight's
// trajectory, events and results are bit for bit those of its Sim stepped alone. They are
// built for AVX2, SSE2 and no particular machine, chosen at run time (simbatch_set_isa).
//
// Threads: simbatch_step_range and simbatch_run_range on disjoint ranges may run on different
// threads at once when the ranges split no pack of four (simbatch_share gives such ranges;
// each thread then writes only its own packs and Sims); everything else from one thread at a
// time.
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
// simbatch_sim brings the flight's Sim up to date (and takes it out of its pack until the next
// step): read flights through it, not through b->sims.
#pragma once

#include <stdbool.h>
#include <stddef.h>

#include "safety.h"
#include "sim.h"

// which integration a batch uses
typedef enum {
    SIMBATCH_PATH_AUTO,   // the vector path where the machine has AVX2, else scalar
    SIMBATCH_PATH_SCALAR, // sim_step for every flight
    SIMBATCH_PATH_VECTOR, // the vector path (on the best kernels the machine runs)
    SIMBATCH_PATH_COUNT
} SimBatchPath;

// "auto", "scalar", "vector"
extern const char *const simbatch_path_names[SIMBATCH_PATH_COUNT];

// the kernels of the vector path: the same code built for no particular machine, for SSE2
// (every x86-64) and for AVX2
typedef enum {
    SIMBATCH_ISA_GENERIC,
    SIMBATCH_ISA_SSE2,
    SIMBATCH_ISA_AVX2,
    SIMBATCH_ISA_AVX512, // F, DQ, VL and BW
    SIMBATCH_ISA_COUNT
} SimBatchIsa;

// "generic", "sse2", "avx2", "avx512"
extern const char *const simbatch_isa_names[SIMBATCH_ISA_COUNT];

// the trig of the vector path: exact (the model's, qtmath.h: bit for bit the Sim's, the
// default), none (sin v = v, cos v = 1 - v^2/2: a bench-only ceiling that shows what the trig
// costs, not a model to fly), or rotate: in a pack, the RK4 stages' sin and cos by the
// angle-sum rule from the state's (a short series for the small angle a stage moves), taken
// only at the state: a quarter of the trig, close to the Sim's, not equal
typedef enum {
    SIMBATCH_TRIG_EXACT,
    SIMBATCH_TRIG_NONE,
    SIMBATCH_TRIG_ROTATE,
    SIMBATCH_TRIG_COUNT
} SimBatchTrig;

// "exact", "none", "rotate"
extern const char *const simbatch_trig_names[SIMBATCH_TRIG_COUNT];

// a flight's worst safety margins so far (simbatch_track)
typedef struct {
    double margin[SAFETY_RULE_COUNT], norm[SAFETY_RULE_COUNT];
} SimBatchWorst;

typedef struct {
    Sim *sims;                     // the flights, n of them (owned; read through simbatch_sim)
    struct SimBatchPack *packs;    // their packs of four (owned, simbatch.c)
    int n;                         // number of flights
    bool vector;                   // the vector path is in use
    SimBatchIsa isa;               // the kernels in use
    SimBatchTrig trig;             // the trig in use
    unsigned long long steps_vec;  // flight-steps integrated on the vector path
    unsigned long long steps_sca;  // flight-steps taken on the scalar path
    unsigned long long steps_pack; // of steps_vec, those run whole in a pack
    SimBatchWorst *worst;          // per flight, with simbatch_track (else NULL; owned)
    long *end;                     // per flight, its sim_steps_total, with simbatch_track
} SimBatch;

// flight-steps by path, one thread's share (simbatch_step_range)
typedef struct {
    unsigned long long vec, sca, pack;
} SimBatchCount;

// the best kernels this machine runs; any thread
SimBatchIsa simbatch_isa_best(void);

// the machine can run the vector path (AVX2); any thread.
bool simbatch_vector_available(void);

// set up n >= 1 flights from defs[0..n-1] (copied; what they point to, such as open-loop rows
// or a network, must outlive the batch) on the given path, with the best kernels of the
// machine. Allocates about 130 kB a flight.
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
// the path counters are added to *cnt (the caller sums them into b). Returns the number of
// those flights still SIM_OK.
int simbatch_step_range(SimBatch *b, int from, int to, SimBatchCount *cnt);

// part k of parts (0 <= k < parts) of the batch's flights, [*from, *to), split at packs so
// that the parts may step on different threads at once
void simbatch_share(const SimBatch *b, int k, int parts, int *from, int *to);

// steps steps of every running flight, a few flights at a time through all the steps (their
// data stays in cache: much faster than simbatch_step in a loop for a large batch, and the same
// result, since the flights are independent). Returns the number still SIM_OK.
int simbatch_run(SimBatch *b, long steps);

// simbatch_run over flights from..to-1, for one thread's share (counters as
// simbatch_step_range)
int simbatch_run_range(SimBatch *b, int from, int to, long steps, SimBatchCount *cnt);

// the vector path's trig (see SimBatchTrig). Returns 0, or -1 when the batch is not on the
// vector path (none and rotate need it).
int simbatch_set_trig(SimBatch *b, SimBatchTrig trig);

// the vector path's kernels. Returns 0, or -1 when the machine cannot run them.
int simbatch_set_isa(SimBatch *b, SimBatchIsa isa);

// every flight's Sim brought up to date (as simbatch_sim does for one)
void simbatch_sync(SimBatch *b);

// a campaign's bookkeeping from now on (off by default, so the other users pay nothing):
// each flight's worst margin of every rule (and normalised margin), safety_margins at the
// current state and after every step that leaves the flight SIM_OK, the least of each
// (m < worst ? m : worst, in step order: bit for bit what a loop over sim_step tracking them
// gets, in the packs and out of them), and each flight stops stepping at its own
// sim_steps_total (simbatch_run with LONG_MAX steps flies every flight whole).
// Returns 0, or -1 when out of memory (nothing changed).
int simbatch_track(SimBatch *b);

// flight i's worst margins so far (simbatch_track on), brought up to date as simbatch_sim
const SimBatchWorst *simbatch_worst(SimBatch *b, int i);

// flight i (0 <= i < n): read its state, events and statistics, or set references and gains
// through the sim_* calls between steps.
Sim *simbatch_sim(SimBatch *b, int i);

// share of flight-steps on the vector path so far, 0..1 (0 before any step)
double simbatch_vector_share(const SimBatch *b);

// share of flight-steps run whole in a pack (the state of record in its arrays) so far
double simbatch_pack_share(const SimBatch *b);

// flight i (0 <= i < n) alone back to t = 0 (sim_reset: its definition as it is, a seed set
// through simbatch_sim included), or with def not NULL set up anew from *def (sim_init, copied
// as simbatch_init does); tracked, its worst margins start again. Returns 0, or -1 with the
// Sim's reason (or out of memory) in err and flight i as it was.
int simbatch_reset_flight(SimBatch *b, int i, const SimDef *def, char *err, size_t errsz);
