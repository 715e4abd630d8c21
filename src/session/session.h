// Live sessions that replay: the session file a dashboard session writes as it goes (the
// config and its overlays as they were loaded, the --set overrides, the seed, and every
// command that reached the simulation at the tick it was applied at), its strict reader, and
// the replay driver the headless commands (run, render) step a Sim with.
//
// The file is YAML, one command per line as a flow mapping, so that a file cut short by a
// crash still reads up to its last full line. It is read here by a small strict reader of
// exactly what the writer writes (not by libyaml): a partial last line is dropped and every
// other bad line is refused with its file:line, which a whole-document parser cannot do.
#pragma once

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "core/sim.h"
#include "sim/cmd.h"

#define SESS_FORMAT    1
#define SESS_PATH_MAX  4096
#define SESS_FILES_MAX 9  // the config and up to 8 overlays (CFG_FILES_MAX)
#define SESS_SETS_MAX  64 // --set overrides (CLI_SETS_MAX)

typedef struct {
    char path[SESS_PATH_MAX];
    char sha256[65]; // lowercase hex ("" when this build has no SHA-256)
    char *text;      // owned, NUL-terminated
    size_t len;
} SessFile;

// a session: what the header holds, then the commands
typedef struct {
    int format;
    char program[64];
    char started[32]; // UTC, ISO 8601
    char config[SESS_PATH_MAX];
    uint64_t seed;
    double dt;
    char continues[SESS_PATH_MAX]; // the session this one goes on from ("" for none) ...
    long continues_tick;           // ... taken over at this tick
    char *sets[SESS_SETS_MAX];     // owned
    int nsets;
    SessFile files[SESS_FILES_MAX]; // [0] the config, then each overlay in order
    int nfiles;
    TickCmd *cmds; // owned, sorted by tick
    size_t ncmds, cap;
    long end;       // the tick the session ended at
    bool ended;     // the file has its end line (false: cut short; end is the last tick)
    bool truncated; // a partial last line was dropped
} Session;

// lowercase hex SHA-256 of data into hex[65]; false (hex "") when this build has none
bool sess_sha256(const void *data, size_t len, char hex[65]);

// add a copy of text as file path (sha256 computed) / a copy of a --set argument
int sess_add_file(Session *s, const char *path, const char *text, size_t len);
int sess_add_set(Session *s, const char *assign);

// the time now in UTC, ISO 8601: 2026-12-19T19:05:49Z, or 20261219T190549Z (compact, for names)
void sess_utc_now(char *buf, size_t n, bool compact);

// free what s owns
void sess_free(Session *s);

// --- reading ---------------------------------------------------------------------------------

// read the session file at path into s. Returns 0, or -1 with one line "FILE:LINE: what" in
// err: a bad format version, an embedded text that does not match its sha256, an unknown
// command, a tick before the one above it or past the end, a malformed line (a partial last
// line is dropped, s->truncated says so).
int sess_read(const char *path, Session *s, char *err, size_t errsz);

// --- writing -----------------------------------------------------------------------------

typedef struct {
    FILE *f;
    char path[SESS_PATH_MAX];
    bool failed; // a write failed (the file is kept as far as it got)
} SessWriter;

// the default name: DIR/sessions/STEM-YYYYMMDDTHHMMSSZ.yaml beside config (the folder made)
int sess_default_path(const char *config, char *out, size_t n, char *err, size_t errsz);

// create path (written in place, not through a rename: a crash leaves what was flushed) and
// write the comment header and s's header. Returns 0, or -1 with err.
int sess_write_open(SessWriter *w, const char *path, const Session *s, char *err, size_t errsz);

// one command line: c at tick, told as what ("" for nothing)
void sess_write_cmd(SessWriter *w, long tick, const SimCmd *c, const char *what);

// the commands of s up to tick (a continuation's first part)
void sess_write_prefix(SessWriter *w, const Session *s, long tick);

// the end line
void sess_write_end(SessWriter *w, long tick);

// hand what is buffered to the system
void sess_write_flush(SessWriter *w);

// flush and close; returns 0, or -1 with err when a write failed
int sess_write_close(SessWriter *w, char *err, size_t errsz);

// --- replaying ----------------------------------------------------------------------------

// called for each command of the session as it is applied (before; sim is the state before)
typedef void (*SessCmdFn)(void *user, const TickCmd *tc, const Sim *before);
// a new state: after each step and after a reset (not the first: the caller has it)
typedef void (*SessStateFn)(void *user, const Sim *sim);

typedef struct {
    const Session *s;
    size_t next; // the next command
    long tick;   // steps taken
    SessCmdFn on_cmd;
    SessStateFn on_state;
    void *user;
} SessPlay;

// replay s from its start on sim (just set up by sim_init from the session's config)
void sess_play_init(SessPlay *p, const Session *s, SessCmdFn on_cmd, SessStateFn on_state,
                    void *user);

// play on until tick (or the session's end, or the run stops for good): the commands due at
// each tick are applied before the step, as the simulation thread applied them. Returns true
// while the session goes on past where it stopped, false when it is over (its end reached, or
// the run stopped with no command left to revive it; sim->status says which).
bool sess_play_until(SessPlay *p, Sim *sim, long tick);
