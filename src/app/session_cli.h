// Sessions on the command line: the header of a live session from its loaded config, and the
// config a replay runs from a session file (its embedded texts, or --replay-config FILE).
#pragma once

#include <stdbool.h>

#include "cli.h"
#include "config/config.h"
#include "session/session.h"

// the header of a session flying cfg, loaded from c: the config and every overlay as the loader
// parsed them (src, from cli_load_config: their texts, SHA-256), the --set overrides, the seed,
// the step. Returns 0, or -1 with err.
int sess_cli_head(Session *s, const CliCommon *c, const Config *cfg, const CfgSources *src,
                  char *err, size_t errsz);

// the --replay options a command takes
typedef struct {
    const char *replay; // --replay FILE
    const char *config; // --replay-config FILE (NULL: the session's own)
} SessCliOpts;

// a command's arguments given besides --replay that a replay does not take: prints the
// refusal and returns 2; 0 when there are none
int sess_cli_refuse(const SessCliOpts *o, const CliCommon *c);

// read o->replay into s and load the config it flew (its embedded texts, the --set
// overrides, its seed; or o->config's file with the session's overlays and overrides), then
// extra assignments (plain values, NULL-terminated, may be NULL). Prints a one-line error and
// returns 2 on failure, 0 on success.
int sess_cli_load(const SessCliOpts *o, const char *const *extra, Session *s, Config *cfg);

// "session FILE (N commands, ticks 0..END[, cut short][, over CONFIG, not the original])" for
// a summary
void sess_cli_describe(const SessCliOpts *o, const Session *s, char *buf, size_t n);
