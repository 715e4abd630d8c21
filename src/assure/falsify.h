// Falsification: search the box of varied parameters for a flight that breaks a rule, by
// minimising the rule's robustness (its worst normalised margin over the flight, margin over
// |limit|; negative = broken) with NLopt's controlled random search (CRS2 with local mutation)
// after a short random start. Stops at the first counterexample or at the budget.
// Single-threaded (NLopt's seed is process-wide); no printing.
#pragma once

#include <stdbool.h>
#include <stdint.h>

#include "assure.h"

typedef enum {
    ASSURE_SEARCH_CRS2,   // NLopt GN_CRS2_LM (the default)
    ASSURE_SEARCH_DIRECT, // NLopt GN_DIRECT_L
    ASSURE_SEARCH_RANDOM, // plain random search, for comparison
    ASSURE_SEARCH_COUNT
} AssureSearch;

extern const char *const assure_search_names[ASSURE_SEARCH_COUNT];

// called after every simulation: its number (1-based), the phase ("random", "nlopt"), the
// point, its robustness and the best so far
typedef void (*AssureTrace)(long sim, const char *phase, const double *x, int n, double rob,
                            double best, void *user);

typedef struct {
    const Config *base; // loaded, not finished; flights keep its sim.seed
    const Vary *vary;   // each a range(a, b)
    int nvary;
    int rule;          // a SafetyRule, or SAFETY_RULE_COUNT for any rule
    long budget;       // most simulations
    long random_start; // random points before the optimiser
    uint64_t seed;     // the random start's and the optimiser's
    AssureSearch method;
    AssureTrace trace;
    void *user;
} AssureFalsify;

typedef struct {
    bool found;         // robustness < 0
    double x[VARY_MAX]; // the counterexample, or the least robust point seen
    double robustness;  // at x
    long sims;          // simulations used
} AssureFalsified;

// run the search. Returns 0 (found or not), or -1 with err on a failure of the optimiser or
// memory.
int assure_falsify(const AssureFalsify *f, AssureFalsified *out, char *err, size_t errsz);
