// Flights from points of a reach box, flown by the simulator itself (sim.h, the scalar core):
// the counterexample search before and after the reachability, and the check that the
// enclosure holds every sampled flight at every step.
#pragma once

#include <stdbool.h>
#include <stdint.h>

#include "reach.h"

typedef struct {
    long flights;         // flown
    bool corners;         // the first points are the box's corners and its centre
    uint64_t seed;        // the random points' (point i from seed and i alone)
    int jobs;             // threads
    const ReachRow *rows; // the enclosure to check each step against (NULL: none)
    long nrows;
} ReachSampling;

typedef struct {
    // per rule: the least margin over every flight and step, its flight's point, and the
    // flights that broke it
    double margin[REACH_RULE_COUNT];
    double worst[REACH_RULE_COUNT][RG_MAX];
    double t_worst[REACH_RULE_COUNT];
    long broken[REACH_RULE_COUNT];
    // the enclosure check: flights that left it, and the first one's point, step and what
    long outside;
    double out_point[RG_MAX];
    long out_step;
    char out_what[160];
    long failed; // flights the simulator stopped (a NaN, a divergence)
    char fail_reason[200];
} ReachSampled;

// point i of a box: a corner, the centre (with corners), or uniform from seed and i
void reach_point(const ReachBox *box, bool corners, uint64_t seed, long i, double *x);

// fly s->flights flights of pr's box over pr->horizon. Returns 0, or -1 with one line in err
// (out of memory, a flight that cannot be set up).
int reach_sample(const ReachProblem *pr, const ReachSampling *s, ReachSampled *out, char *err,
                 size_t errsz);
