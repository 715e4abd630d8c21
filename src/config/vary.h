// A config key drawn from a distribution: "KEY=DIST", the grammar of campaign --vary, of the
// config's campaign.vary and of the Python environments' vary, and the seeded draw every one
// of them makes. Value j of seed s comes from the core's generator seeded s on a stream of its
// own (j-th), so the run's disturbances (on their own streams) do not see it, and a value
// depends on the seed, its position and its distribution alone. No printing; errors go into
// the caller's buffer.
#pragma once

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define VARY_MAX         16  // varied keys of one campaign, search or environment
#define VARY_CHOICES_MAX 32  // values of one choice(...)
#define VARY_KEY_MAX     128 // longest varied key, with its NUL
#define VARY_TEXT_MAX    256 // longest "KEY=DIST", with its NUL

typedef enum {
    VARY_UNIFORM,    // uniform(a, b): a + (b - a) u
    VARY_NORMAL,     // normal(mu, sigma)
    VARY_LOGNORMAL,  // lognormal(mu, sigma): exp of normal(mu, sigma)
    VARY_LOGUNIFORM, // loguniform(a, b), 0 < a <= b: exp of uniform(ln a, ln b)
    VARY_CHOICE,     // choice(a, b, ...): one of the values, each as likely
    VARY_INT,        // int(a, b): a whole number in [a, b], each as likely
    VARY_RANGE,      // range(a, b): a box side for falsification (drawn as uniform)
    VARY_KIND_COUNT
} VaryKind;

// one distribution
typedef struct {
    VaryKind kind;
    double p[VARY_CHOICES_MAX]; // a, b / mu, sigma / the choices
    int np;
} VaryDist;

// one varied key: "KEY=DIST" as given
typedef struct {
    char key[VARY_KEY_MAX]; // a numeric config key, list items as --set names them
    VaryDist dist;
    char text[VARY_TEXT_MAX]; // the text as given, for files and messages
} Vary;

// distribution names, by kind ("uniform", ...)
extern const char *const vary_kind_names[VARY_KIND_COUNT];

// parse "KEY=DIST" into v: KEY must be a numeric key of the config schema (cfg_key_numeric);
// sampled refuses range(a,b), which only falsify searches. Returns 0, or -1 with
// "KEY=DIST: what is wrong" in err.
int vary_parse(const char *text, Vary *v, bool sampled, char *err, size_t errsz);

// the value of d at seed, as the j-th varied key. Pure.
double vary_draw(const VaryDist *d, uint64_t seed, int j);

// values[j] = vary_draw(vary[j], seed, j) for the n keys: what a campaign's run i draws with
// seed S + i, and an environment reset with that seed
void vary_sample(const Vary *vary, int n, uint64_t seed, double *values);
