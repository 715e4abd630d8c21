// quadtether verify-net's search: is a one-step property (property.h) of a network controller
// true for every input in its box? Certified bounds (bounds.h) on the sub-boxes of an input
// splitting, the dimension of the largest influence first, across threads, until every
// requirement is proved on every sub-box, an input that breaks one is found, or the splits are
// spent. Pure computation: the caller owns the network, the wiring and the output.
#pragma once

#include <stdint.h>

#include "property.h"

typedef enum {
    VERIFY_VERIFIED,
    VERIFY_FALSIFIED,
    VERIFY_UNKNOWN,
    VERIFY_VERDICT_COUNT
} VerifyVerdict;

// "verified", "falsified", "unknown"
extern const char *const verify_verdict_names[VERIFY_VERDICT_COUNT];
// as VNN-COMP's result line says them: "holds", "violated", "unknown"
extern const char *const verify_vnncomp_names[VERIFY_VERDICT_COUNT];

typedef struct {
    const NnSpec *spec;         // the wiring: net, input normalisation, output offset and scale
    const VerifyProperty *prop; // over spec's inputs and outputs
    long splits;                // the most bisections (0: bound the whole box only)
    int jobs;                   // threads (>= 1)
    long samples;               // random inputs tried before splitting (and again before unknown)
    uint64_t seed;              // of the samples
} VerifyJob;

typedef struct {
    VerifyVerdict verdict;
    // per requirement: the certified bounds of its command over the whole box (the union over
    // the sub-boxes; falsified: those of the boxes bounded before the counterexample), and the
    // range the evaluated inputs gave (inside the true range)
    double lo[VERIFY_REQ_MAX], hi[VERIFY_REQ_MAX];
    double sample_lo[VERIFY_REQ_MAX], sample_hi[VERIFY_REQ_MAX];
    long splits;               // bisections made
    long boxes;                // sub-boxes bounded
    long evals;                // network evaluations of the counterexample search
    int broken;                // falsified: the requirement the counterexample breaks
    double cex[NN_IO_MAX];     // falsified: the input signals (inside the box)
    double cex_cmd[NN_IO_MAX]; // ... and every command they give (output offset and scale applied)
} VerifyResult;

// run job into res. Returns 0 (any verdict), or -1 with one line in err (a layer it cannot
// bound, out of memory, a thread that cannot start).
int verify_run(const VerifyJob *job, VerifyResult *res, char *err, size_t errsz);

// the network input (signal - offset) / scale as nnctrl_inputs computes it, and the command
// offset + scale * y as the controller applies it
double verify_norm_input(const NnSpec *spec, int i, double signal);
double verify_command(const NnSpec *spec, int j, double y);
