// The live terminal dashboard: the UI thread's loop. It owns every curses call (through
// term.c), reads the simulation's snapshots and sends it commands through the channel.
#pragma once

#include <signal.h>
#include <stddef.h>

#include "config/settings.h"
#include "core/types.h"
#include "sim/channel.h"

// how the dashboard starts and stops a live PNG recording; the app wires it to the renderer.
// All three are called on the UI thread.
typedef struct {
    // start recording; returns 0, or -1 with a message in err
    int (*start)(void *user, char *err, size_t errsz);
    // stop recording (the frames written so far stay)
    void (*stop)(void *user);
    // frames written and dropped since start
    void (*stats)(void *user, long *frames, long *dropped);
    void *user;
} DashRecorder;

enum { DASH_ERR_RUNTIME = -1, DASH_ERR_TERMINAL = -2 };

// one command of a replayed session, as the event list shows it when the replay reaches it
typedef struct {
    long tick;        // when (steps since the session started)
    const char *what; // "x.kd 0.35 -> 0.42"
    bool physics;     // it changed the physics (else a mark: a save, a speed, a pause)
} DashScriptLine;

// what the dashboard shows of the run besides the snapshots, and how it saves gains; the app
// fills it from the config. The strings are the caller's and outlive the dashboard.
typedef struct {
    DashSettings settings;      // the dashboard section of the config
    Params params;              // the model (m_p g for the tension bar, the rotor limits)
    double tension_max;         // overload limit [N] (safety.tension_max)
    PidGains gains[LOOP_COUNT]; // gains as loaded: what the config file holds
    const char *config_path;    // shown in the header; where save_gains writes
    const char *scenario_name;  // scenario.name ("" for none)
    const char *model_path;     // the network file (NULL: no network configured)
    const char *model_sha256;   // its SHA-256 in hex
    // write gains into the config file (the app: cfg_save_gains into config_path). Returns 0,
    // or -1 with a message in err. On the UI thread.
    int (*save_gains)(void *user, const PidGains gains[LOOP_COUNT], char *err, size_t errsz);
    void *save_user;
    const char *session_path; // where the session is recorded (NULL: not recorded)
    // live --replay: the session played (replay_path NULL: none), its commands in order, the
    // tick it ended at; the simulation thread plays it (Snapshot.script_*), t takes over
    const char *replay_path;
    const char *replay_note; // what is replayed over which config, the event list's first line
    const DashScriptLine *script;
    size_t nscript;
    long script_end;
} DashSetup;

typedef struct {
    const DashSetup *setup;      // what to show and how gains are saved
    Channel *chan;               // to the running simulation thread
    const DashRecorder *rec;     // NULL: the renderer is not built
    volatile sig_atomic_t *quit; // set by the app's signal handlers: the loop ends when != 0
} DashArgs;

// run the dashboard until the user quits or *a->quit becomes nonzero; the terminal is restored
// on every way out. Returns 0; DASH_ERR_TERMINAL when the terminal cannot be used; or
// DASH_ERR_RUNTIME. Both errors come with a message in err, for the caller to print once the
// terminal is back to normal.
int dash_run(const DashArgs *a, char *err, size_t errsz);
