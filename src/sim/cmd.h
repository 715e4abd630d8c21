// The commands that reach a Sim between steps, as a table: one row per kind of SimCmd (its name
// in a session file, whether it changes the physics, the fields it carries and how it is
// applied). The simulation thread and the headless replay loops (run, render) apply a command
// through the same function, so a live session and its replay take the same path.
// Adding a kind: an enum value and a union member in channel.h, one row in cmd.c.
#pragma once

#include <stdbool.h>
#include <stddef.h>

#include "channel.h"
#include "core/sim.h"

typedef enum {
    CF_NUM,  // a double
    CF_BOOL, // a bool
    CF_LOOP, // a Loop, written by its name (x, z, theta, phi, l)
} CmdFieldType;

typedef struct {
    const char *key; // as the session file writes it
    CmdFieldType type;
    size_t off; // offsetof(SimCmd, ...)
} CmdField;

#define CMD_FIELDS_MAX 4

typedef struct {
    const char *name; // in a session file; NULL: never recorded (the thread's own)
    // apply to the Sim (NULL: the kind does not change the physics, it is a mark: the thread
    // acts on it, a replay only shows it). Returns true when the Sim is in a new state (a
    // reset): a telemetry row is due.
    bool (*apply)(Sim *sim, const SimCmd *c);
    // "x.kd 0.35 -> 0.42": the command as an event, told against the Sim before it
    void (*describe)(const SimCmd *c, const Sim *before, char *buf, size_t n);
    const char *words; // what it is told as without describe
    int nfields;
    CmdField fields[CMD_FIELDS_MAX];
} CmdKindInfo;

extern const CmdKindInfo cmd_kinds[CMD_KIND_COUNT];

// the kind named name (CMD_KIND_COUNT: none)
SimCmdKind cmd_kind_named(const char *name);

// does c change the physics?
bool cmd_physics(const SimCmd *c);

// apply c to sim when it changes the physics (nothing for a mark); true when the Sim is in a
// new state (a reset): a telemetry row is due
bool cmd_apply(Sim *sim, const SimCmd *c);

// c as an event, told against sim before it is applied, into buf
void cmd_describe(const SimCmd *c, const Sim *before, char *buf, size_t n);

// a command of a session: applied when the session has taken tick steps (counted from its
// start, on through resets)
typedef struct {
    long tick;
    SimCmd cmd;
    char what[96]; // as the file tells it ("" when it does not)
} TickCmd;
