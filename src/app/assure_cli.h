// What campaign and falsify share on the command line: the repeatable --vary options, the
// base config they lay their values over, and the checks that refuse a bad key before
// anything is written.
#pragma once

#include <stdbool.h>
#include <stdint.h>

#include "assure/assure.h"
#include "cli.h"

// take every --vary KEY=DIST out of argv into vary (parsed and checked against the schema;
// sampled: range(a,b) refused), the other arguments into rest (*nrest of them, same order).
// Prints one line and returns 2 on a bad one, else 0.
int assure_cli_vary(int argc, char **argv, bool sampled, Vary *vary, int *nvary, char **rest,
                    int *nrest);

// load the base config of c (not finished) into base; with no --vary and from_config, take
// the varied keys from its campaign.vary; check it whole (finished on a copy) and each varied
// key with a value from its range on a copy, and hash the effective text with the varied keys
// into *hash. Prints one line and returns 2 on bad input, 1 out of memory, else 0.
int assure_cli_base(const CliCommon *c, Vary *vary, int *nvary, bool from_config, Config *base,
                    uint64_t *hash);

// make folder dir (and no parents) unless it is there; prints and returns 1 on failure
int assure_cli_mkdir(const char *dir);

// the flight at values (one per vary) laid over base, as its effective config, into path
// (whole or not at all): the counterexample overlay falsify and verify write, which run,
// render and live replay. Returns 0, or -1 with one line in err.
int assure_cli_write_point(const Config *base, const Vary *vary, int nvary, const double *values,
                           const char *path, char *err, size_t errsz);
