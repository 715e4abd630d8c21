// Safety assurance: the seeded sampling of run i (the distributions are config/vary.h's), the
// config of one flight, and the evaluation of the flight into its robustness per rule (the
// worst margin of each rule over the flight, by the rules' own margin functions). Run i draws its
// parameters from seed S + i and flies with sim.seed = S + i, so a result depends on i alone.
// No printing; errors go into the caller's buffer.
#pragma once

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "config/config.h"
#include "config/vary.h"
#include "core/safety.h"

// the values of run i of a campaign seeded seed: vary_sample with seed + i
void assure_sample(const Vary *vary, int nvary, uint64_t seed, long i, double *values);

// the assignments one run lays over the base config (they must outlive the Config)
typedef struct {
    char text[VARY_MAX][VARY_KEY_MAX + 40];
} AssureAssign;

// the config of one flight into cfg: base (loaded, NOT finished: rows and network not yet
// read) copied, each vary[j] set to values[j] as --set does, sim.seed = seed, then finished.
// Returns 0, or -1 with the config's message in err (a value its key refuses); cfg needs
// cfg_fini in both cases. keep holds the assignment texts and must outlive cfg.
int assure_config(const Config *base, const Vary *vary, int nvary, const double *values,
                  uint64_t seed, Config *cfg, AssureAssign *keep, char *err, size_t errsz);

// what one flight came to
typedef struct {
    SimStatus status;                            // how the run ended
    unsigned long violations[SAFETY_RULE_COUNT]; // events of each rule
    double margin[SAFETY_RULE_COUNT];            // worst margin of each rule [its unit]
    double norm[SAFETY_RULE_COUNT];              // worst normalised margin of each rule
    double norm_any;                             // the least of norm[]
    double touchdown_error;                      // |touchdown x - target x| [m] (NAN: none)
    double touchdown_speed;                      // payload speed at touchdown [m/s] (NAN: none)
    double max_swing;                            // largest |phi| [rad]
    double max_tension;                          // largest tension [N]
} AssureResult;

// fly cfg (finished) to its end in sim (caller's memory, set up here with sim_init) and
// judge it. Returns 0, or -1 with the reason in err when the run cannot be set up. Any thread.
int assure_fly(const Config *cfg, Sim *sim, AssureResult *r, char *err, size_t errsz);

// the rest of r from a flight flown to its end (or stopped): its status, violations and
// statistics; r->margin and r->norm hold the flight's worst margins already (assure_fly's
// tracking, or the batch's, simbatch_track)
void assure_judge(const Sim *sim, AssureResult *r);

// a rule's name ("swing_limit"), or "any"
const char *assure_rule_name(int rule);

// the rule named name (SAFETY_RULE_COUNT for "any"), or -1
int assure_rule_find(const char *name);

// FNV-1a 64 of n bytes, continued from h (start with ASSURE_HASH_INIT)
#define ASSURE_HASH_INIT 0xcbf29ce484222325ull
uint64_t assure_hash(uint64_t h, const void *data, size_t n);
