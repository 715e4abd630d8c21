// Command-line helpers shared by the subcommands: option matching and config loading.
#pragma once

#include <stdbool.h>

#include "config/config.h"

#define CLI_SETS_MAX      64
#define CLI_SCENARIOS_MAX (CFG_FILES_MAX - 1)

// options every subcommand that runs a scenario takes
typedef struct {
    const char *config;                       // --config FILE (default ./config.yaml)
    const char *scenario;                     // the last --scenario NAME (NULL for none)
    const char *scenarios[CLI_SCENARIOS_MAX]; // every --scenario, laid over it in order
    int nscenarios;
    const char *sets[CLI_SETS_MAX]; // --set k=v, in order
    int nsets;
    const char *save_config; // --save-config FILE: the effective config, written once loaded
} CliCommon;

// does argv[*i] name option name, as "--name VALUE" or "--name=VALUE"? Returns 1 and sets
// *val (advancing *i past a separate value), 0 when it is another option, -1 (with a message
// on stderr) when the value is missing.
int cli_value(int argc, char **argv, int *i, const char *name, const char **val);

// take --config, --scenario, --set and --save-config at argv[*i]: 1 taken, 0 not these, -1 error
// (message printed)
int cli_common(int argc, char **argv, int *i, CliCommon *c);

// a command's own option: "--name VALUE" into *value, or a flag "--name" setting *flag
typedef struct {
    const char *name;
    const char **value; // valued option (NULL for a flag)
    bool *flag;         // flag
} CliOpt;

// parse a command's arguments: the common options, those of opts (ended by a zero entry)
// and --help. Returns 0 to go on, 1 when --help printed usage (exit 0), 2 after a usage error
// message naming cmd (exit 2).
int cli_parse(int argc, char **argv, const char *cmd, const char *usage, CliCommon *c,
              const CliOpt *opts);

// the monotonic clock [s], for wall-time figures
double cli_now(void);

// load the config of c into cfg: defaults, the file, each scenario in order (later wins), the
// --set overrides, extra assignments (NULL-terminated, may be NULL; plain values, not YAML),
// then the checks; then --save-config, when given, gets the effective config ('-': stdout). inputs,
// when not NULL, is an open-loop CSV named on the command line (relative to the working folder).
// keep, when not NULL, gets the bytes of the config and of each scenario as parsed (the caller
// frees it with cfg_sources_free, also on failure). Prints the one-line error and returns 2 on
// failure (1 when --save-config cannot be written), 0 on success.
int cli_load_config(const CliCommon *c, const char *const *extra, const char *inputs, Config *cfg,
                    CfgSources *keep);

// the first part of cli_load_config: defaults, the file, the scenarios and the --set overrides,
// not finished (no checks across keys, no open-loop CSV or network read yet). Prints the error
// and returns 2 on failure, 0 on success.
int cli_load_base(const CliCommon *c, Config *cfg, CfgSources *keep);

// parse a number option value; prints an error naming the option and returns -1 on failure
int cli_double(const char *opt, const char *text, double *out);
int cli_long(const char *opt, const char *text, long *out);

// the program's name in messages
#define PROG "quadtether"
