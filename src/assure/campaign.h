// A Monte Carlo campaign: runs [first, last) of N flown on threads (each takes blocks of runs
// and steps them together through the core's batch, core/simbatch.h), their rows
// in runs.csv (written, and read back to merge shards), and the summary over the rows: per
// rule the violation rate with its 95% Clopper-Pearson interval and the distribution of the
// worst margin. Nothing here prints to a terminal; files are written to the caller's FILE.
#pragma once

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "assure.h"

#define ASSURE_RUNS_FORMAT 1 // the version in runs.csv's first line

// what defines a campaign (equal in every shard of it)
typedef struct {
    Vary vary[VARY_MAX];
    int nvary;
    uint64_t seed;   // run i: seed + i
    long runs;       // N, in all shards together
    int shard_k;     // this slice, 1-based
    int shard_n;     // of this many
    uint64_t hash;   // of the base config's effective text and the varied keys
    bool one_by_one; // fly each run alone (assure_fly), not in blocks through the batch
                     // (core/simbatch.h): the same rows, for tests
} AssureCampaign;

// one run's row
typedef struct {
    long index;
    uint64_t seed;
    double values[VARY_MAX];
    bool valid;       // the sampled config was accepted and flown
    AssureResult res; // when valid
} AssureRow;

// runs [*first, *last) of the K-th of n slices of runs (K 1-based): contiguous, in order
void assure_slice(long runs, int k, int n, long *first, long *last);

// progress: done of total, called about 4 times a second from the calling thread
typedef void (*AssureProgress)(long done, long total, void *user);

// fly runs [first, last) of c over base (loaded, not finished) on jobs threads into
// rows[0 .. last - first). A run whose sampled config is refused is a row with valid = false
// (its message, the first such, in note). Returns 0, or -1 with err when threads cannot start.
int assure_campaign_run(const AssureCampaign *c, const Config *base, long first, long last,
                        int jobs, AssureRow *rows, AssureProgress progress, void *user, char *note,
                        size_t notesz, char *err, size_t errsz);

// runs.csv: the format and campaign line, the varied keys, the column names, then the rows
void assure_runs_write(FILE *f, const AssureCampaign *c, const AssureRow *rows, long n);

// read runs.csv at path into c (its campaign line and varied keys) and *rows (malloc'd, *n of
// them). Returns 0, or -1 with "path:line: what is wrong" in err.
int assure_runs_read(const char *path, AssureCampaign *c, AssureRow **rows, long *n, char *err,
                     size_t errsz);

// the summary of one rule (SAFETY_RULE_COUNT: any rule)
typedef struct {
    long violated;       // valid runs with at least one violation
    double rate, lo, hi; // violated / valid and its 95% interval
    double q[4];         // min, 1%, 5%, 50% of the worst margin (any: normalised)
    long worst;          // the run with the least margin among those violated (-1: none)
} AssureRuleSummary;

typedef struct {
    long runs, valid;
    long status[SIM_STATUS_COUNT]; // valid runs by how they ended
    AssureRuleSummary rule[SAFETY_RULE_COUNT + 1];
} AssureSummary;

// the summary of n rows (any order); -1 when out of memory
int assure_summarise(const AssureRow *rows, long n, AssureSummary *s);

// summary.json / the text summary; wall [s] the time the runs took (runs per second)
void assure_summary_json(FILE *f, const AssureCampaign *c, const AssureSummary *s, double wall);
void assure_summary_text(FILE *f, const AssureCampaign *c, const AssureSummary *s, double wall,
                         const char *dir);
