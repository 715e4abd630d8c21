// The dashboard's state and what keys do, without curses: the latest snapshot, the values the
// user asked for, the selected gain, the line editor, the event list. Keys become commands on
// the channel; nothing here touches the Sim.
#pragma once

#include <stdbool.h>
#include <stddef.h>

#include "dash.h"
#include "sim/channel.h"

// keys as term.c reports them: printable characters as themselves, the others from here
enum {
    DK_NONE = -1,
    DK_LEFT = 0x1000,
    DK_RIGHT,
    DK_UP,
    DK_DOWN,
    DK_PGUP,
    DK_PGDN,
    DK_BTAB,
    DK_ENTER,
    DK_BACKSPACE,
    DK_ESC,
    DK_RESIZE,
    DK_CTRL_C,
};

typedef enum {
    ACT_NONE,
    ACT_X_LEFT,
    ACT_X_RIGHT,
    ACT_Z_UP,
    ACT_Z_DOWN,
    ACT_ROPE_DOWN,
    ACT_ROPE_UP,
    ACT_GAIN_NEXT,
    ACT_GAIN_PREV,
    ACT_GAIN_MUL,
    ACT_GAIN_DIV,
    ACT_GAIN_FINE_UP,
    ACT_GAIN_FINE_DOWN,
    ACT_GAIN_EDIT,
    ACT_GAIN_ZERO,
    ACT_PAUSE,
    ACT_STEP,
    ACT_RESET,
    ACT_AUTO,
    ACT_SLOWER,
    ACT_FASTER,
    ACT_SAVE,
    ACT_RECORD,
    ACT_NETWORK,
    ACT_SHIELD,
    ACT_TAKEOVER,
    ACT_HELP,
    ACT_QUIT,
    ACT_COUNT
} Action;

// how the help overlay names an action and its keys
typedef struct {
    const char *keys;       // with Unicode arrows
    const char *keys_ascii; // without
    const char *what;
} ActionHelp;

extern const ActionHelp ui_action_help[ACT_COUNT];

// one entry of the footer: keys, a word, and how much it matters when space is short
typedef struct {
    const char *keys, *keys_ascii, *what;
    int prio; // 1 first
} FooterItem;

extern const FooterItem ui_footer[];
extern const int ui_footer_count;

// the action bound to key (ACT_NONE when none); the one table of key bindings
Action ui_action_of(int key);

// the speed after speed on the ladder 0.1, 0.2, 0.5, 1, 2, 5, 10, max; dir +1 faster, -1
// slower. A speed between rungs moves to the neighbouring rung; the ends stay.
double ui_speed_next(double speed, int dir);

// a reference moved by step, kept within [lo, hi] (a value already outside never moves
// further out)
double ui_ref_move(double v, double step, double lo, double hi);

typedef enum { NOTE_INFO, NOTE_GOOD, NOTE_WARN, NOTE_BAD } NoteLevel;

#define UI_LOG       64 // entries kept in the event list
#define UI_NOTE_LEN  160
#define UI_EDIT_LEN  32
#define UI_FLASH_SEC 3.0 // how long a flash message stays in the footer [s]

// one line of the event list: an event of the core's log (kept up to date while it is in the
// snapshot) or a note of the dashboard's own (gains saved, recording, ...)
typedef struct {
    bool sim;
    unsigned long epoch, seq; // sim: which event
    Event ev;                 // sim: its latest copy
    double t;                 // note: sim time when it was made [s]
    NoteLevel level;
    char text[UI_NOTE_LEN];
} LogEntry;

// flags ui_key returns
enum { UI_REDRAW = 1, UI_QUIT = 2 };

typedef struct {
    const DashSetup *setup; // the caller's, outlives the Ui
    Channel *chan;
    const DashRecorder *rec;
    double now; // wall clock [s], set by the loop before ui_key and ui_sync

    Snapshot snap; // the latest

    // what the user asked for: shown at once, adopted from the snapshot when nothing is in flight
    Reference ref;
    PidGains gains[LOOP_COUNT];
    bool paused;
    double speed;
    unsigned long sent; // sequence number of the last command sent

    PidGains saved[LOOP_COUNT]; // gains as they are in the file
    int sel;                    // selected gain: loop * 3 + (0 kp, 1 ki, 2 kd)
    bool help;                  // the help overlay is open

    bool editing; // the line editor is open for the selected gain
    char edit[UI_EDIT_LEN];
    char edit_err[UI_NOTE_LEN];

    bool save_pending; // save once the snapshot has every command up to save_after
    unsigned long save_after;

    bool recording;
    long rec_frames, rec_dropped;

    char flash[UI_NOTE_LEN]; // a short message in the footer until flash_until
    double flash_until;

    size_t script_noted; // live --replay: the session's commands listed so far
    bool script_over;    // ... and its end has been said

    unsigned long epoch;   // of the events taken so far
    unsigned long ev_next; // sequence number of the next sim event to take
    LogEntry log[UI_LOG];  // ring, log_count entries ever
    unsigned long log_count;
} Ui;

// set up from setup (kept, not copied) and the channel's first snapshot. rec may be NULL.
void ui_init(Ui *ui, const DashSetup *setup, Channel *chan, const DashRecorder *rec);

// read the latest snapshot: adopt its values when no command is in flight, take new events,
// finish a pending save, read the recorder's counts.
void ui_sync(Ui *ui);

// handle one key; returns UI_REDRAW and/or UI_QUIT.
unsigned ui_key(Ui *ui, int key);

// add a note to the event list
void ui_note(Ui *ui, NoteLevel level, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

// the i-th newest entry of the event list (0 = newest), or NULL
const LogEntry *ui_log_get(const Ui *ui, unsigned long i);

// stop a recording that is still going (before the app tears the renderer down)
void ui_stop_recording(Ui *ui);
