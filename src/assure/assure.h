// Safety assurance: the distributions a campaign samples its parameters from, the seeded
// sampling of run i, and the evaluation of one flight into its robustness per rule (the worst
// margin of each rule over the flight, by the rules' own margin functions). Run i draws its
// parameters from seed S + i and flies with sim.seed = S + i, so a result depends on i alone.
// No printing; errors go into the caller's buffer.
#pragma once

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "config/config.h"
#include "core/safety.h"

#define ASSURE_VARY_MAX    16  // varied keys of one campaign or search
#define ASSURE_CHOICES_MAX 32  // values of one choice(...)
#define ASSURE_KEY_MAX     128 // longest varied key, with its NUL

typedef enum {
    ASSURE_UNIFORM,   // uniform(a, b): a + (b - a) u
    ASSURE_NORMAL,    // normal(mu, sigma)
    ASSURE_LOGNORMAL, // lognormal(mu, sigma): exp of normal(mu, sigma)
    ASSURE_CHOICE,    // choice(a, b, ...): one of the values, each as likely
    ASSURE_INT,       // int(a, b): a whole number in [a, b], each as likely
    ASSURE_RANGE,     // range(a, b): a box side for falsification (not sampled)
    ASSURE_DIST_COUNT
} AssureDistKind;

// one distribution
typedef struct {
    AssureDistKind kind;
    double p[ASSURE_CHOICES_MAX]; // a, b / mu, sigma / the choices
    int np;
} AssureDist;

// one varied key: "KEY=DIST" as given
typedef struct {
    char key[ASSURE_KEY_MAX]; // a numeric config key, list items as --set names them
    AssureDist dist;
    char text[256]; // the argument as given, for files and messages
} AssureVary;

// distribution names, by kind ("uniform", ...)
extern const char *const assure_dist_names[ASSURE_DIST_COUNT];

// parse "KEY=DIST" into v: the key must be a numeric key of the config schema. Returns 0, or
// -1 with "KEY=DIST: what is wrong" in err.
int assure_vary_parse(const char *text, AssureVary *v, char *err, size_t errsz);

// a value from d for run seed `seed` and varied key number j: uniform draws from the core's
// generator on a stream of its own, so the run's disturbances (on their own streams) do not
// see them. Pure.
double assure_draw(const AssureDist *d, uint64_t seed, int j);

// the values of run i: values[j] = assure_draw(vary[j], seed + i, j)
void assure_sample(const AssureVary *vary, int nvary, uint64_t seed, long i, double *values);

// the assignments one run lays over the base config (they must outlive the Config)
typedef struct {
    char text[ASSURE_VARY_MAX][ASSURE_KEY_MAX + 40];
} AssureAssign;

// the config of one flight into cfg: base (loaded, NOT finished: rows and network not yet
// read) copied, each vary[j] set to values[j] as --set does, sim.seed = seed, then finished.
// Returns 0, or -1 with the config's message in err (a value its key refuses); cfg needs
// cfg_fini in both cases. keep holds the assignment texts and must outlive cfg.
int assure_config(const Config *base, const AssureVary *vary, int nvary, const double *values,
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

// a rule's name ("swing_limit"), or "any"
const char *assure_rule_name(int rule);

// the rule named name (SAFETY_RULE_COUNT for "any"), or -1
int assure_rule_find(const char *name);

// FNV-1a 64 of n bytes, continued from h (start with ASSURE_HASH_INIT)
#define ASSURE_HASH_INIT 0xcbf29ce484222325ull
uint64_t assure_hash(uint64_t h, const void *data, size_t n);
