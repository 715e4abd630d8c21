#include "ui.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "fmt.h"

// references the arrow keys may reach [m]
#define REF_X_LIM 1000.0
#define REF_Z_MIN 0.0
#define REF_Z_MAX 1000.0

// --- keys -------------------------------------------------------------------------------

typedef struct {
    int key;
    Action act;
} KeyBind;

// every key binding of the dashboard
static const KeyBind binds[] = {
    {DK_LEFT, ACT_X_LEFT},     {'h', ACT_X_LEFT},        {DK_RIGHT, ACT_X_RIGHT},
    {'l', ACT_X_RIGHT},        {DK_UP, ACT_Z_UP},        {'k', ACT_Z_UP},
    {DK_DOWN, ACT_Z_DOWN},     {'j', ACT_Z_DOWN},        {'[', ACT_ROPE_DOWN},
    {DK_PGDN, ACT_ROPE_DOWN},  {']', ACT_ROPE_UP},       {DK_PGUP, ACT_ROPE_UP},
    {'\t', ACT_GAIN_NEXT},     {DK_BTAB, ACT_GAIN_PREV}, {'+', ACT_GAIN_MUL},
    {'-', ACT_GAIN_DIV},       {'*', ACT_GAIN_FINE_UP},  {'/', ACT_GAIN_FINE_DOWN},
    {DK_ENTER, ACT_GAIN_EDIT}, {'0', ACT_GAIN_ZERO},     {' ', ACT_PAUSE},
    {'.', ACT_STEP},           {'r', ACT_RESET},         {'a', ACT_AUTO},
    {'<', ACT_SLOWER},         {'>', ACT_FASTER},        {'s', ACT_SAVE},
    {'f', ACT_RECORD},         {'n', ACT_NETWORK},       {'g', ACT_SHIELD},
    {'t', ACT_TAKEOVER},       {'?', ACT_HELP},          {'q', ACT_QUIT},
    {DK_CTRL_C, ACT_QUIT},
};

const ActionHelp ui_action_help[ACT_COUNT] = {
    [ACT_NONE] = {"", "", ""},
    [ACT_X_LEFT] = {"← h", "Left h", "x reference left {ref}"},
    [ACT_X_RIGHT] = {"→ l", "Right l", "x reference right {ref}"},
    [ACT_Z_UP] = {"↑ k", "Up k", "z reference up {ref}"},
    [ACT_Z_DOWN] = {"↓ j", "Down j", "z reference down {ref}"},
    [ACT_ROPE_DOWN] = {"[ PgDn", "[ PgDn", "rope shorter by {rope}"},
    [ACT_ROPE_UP] = {"] PgUp", "] PgUp", "rope longer by {rope}"},
    [ACT_GAIN_NEXT] = {"Tab", "Tab", "select the next gain"},
    [ACT_GAIN_PREV] = {"Shift-Tab", "Shift-Tab", "select the previous gain"},
    [ACT_GAIN_MUL] = {"+", "+", "gain x 1.2"},
    [ACT_GAIN_DIV] = {"-", "-", "gain / 1.2"},
    [ACT_GAIN_FINE_UP] = {"*", "*", "gain + 5% (x 1.05)"},
    [ACT_GAIN_FINE_DOWN] = {"/", "/", "gain - 5% (/ 1.05)"},
    [ACT_GAIN_EDIT] = {"Enter", "Enter", "type a value (Esc cancels)"},
    [ACT_GAIN_ZERO] = {"0", "0", "set the gain to zero"},
    [ACT_PAUSE] = {"Space", "Space", "pause / resume"},
    [ACT_STEP] = {".", ".", "one step while paused"},
    [ACT_RESET] = {"r", "r", "reset to t = 0, gains kept"},
    [ACT_AUTO] = {"a", "a", "references back to the scenario"},
    [ACT_SLOWER] = {"<", "<", "slower (0.1x .. 10x, max)"},
    [ACT_FASTER] = {">", ">", "faster"},
    [ACT_SAVE] = {"s", "s", "save gains in the config"},
    [ACT_RECORD] = {"f", "f", "start / stop PNG recording"},
    [ACT_NETWORK] = {"n", "n", "switch between the network and the PID cascade"},
    [ACT_SHIELD] = {"g", "g", "runtime shield on / off"},
    [ACT_TAKEOVER] = {"t", "t", "take over a replay (live --replay)"},
    [ACT_HELP] = {"?", "?", "this help"},
    [ACT_QUIT] = {"q Ctrl-C", "q Ctrl-C", "quit"},
};

const FooterItem ui_footer[] = {
    {"←→↑↓", "arrows", "ref", 1}, {"[]", "[]", "rope", 2},       {"Tab", "Tab", "gain", 2},
    {"+-", "+-", "x1.2", 2},      {"Enter", "Enter", "type", 6}, {"Space", "Space", "pause", 3},
    {"r", "r", "reset", 5},       {"<>", "<>", "speed", 7},      {"s", "s", "save", 3},
    {"f", "f", "rec", 8},         {"n", "n", "nn/pid", 9},       {"g", "g", "shield", 9},
    {"?", "?", "help", 1},        {"q", "q", "quit", 1},
};
const int ui_footer_count = (int)(sizeof ui_footer / sizeof ui_footer[0]);

Action ui_action_of(int key) {
    for (size_t i = 0; i < sizeof binds / sizeof binds[0]; i++) {
        if (binds[i].key == key) {
            return binds[i].act;
        }
    }
    return ACT_NONE;
}

static const double speed_ladder[] = {0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0};
enum { LADDER_N = sizeof speed_ladder / sizeof speed_ladder[0] };

double ui_speed_next(double speed, int dir) {
    if (speed == SPEED_MAX) {
        return dir > 0 ? SPEED_MAX : speed_ladder[LADDER_N - 1];
    }
    if (dir > 0) {
        for (int i = 0; i < LADDER_N; i++) {
            if (speed_ladder[i] > speed * (1.0 + 1e-9)) {
                return speed_ladder[i];
            }
        }
        return SPEED_MAX;
    }
    for (int i = LADDER_N - 1; i >= 0; i--) {
        if (speed_ladder[i] < speed * (1.0 - 1e-9)) {
            return speed_ladder[i];
        }
    }
    return speed_ladder[0];
}

double ui_ref_move(double v, double step, double lo, double hi) {
    double n = v + step;
    if (n < lo) {
        n = fmin(v, lo);
    }
    if (n > hi) {
        n = fmax(v, hi);
    }
    return n;
}

// --- notes ------------------------------------------------------------------------------

static LogEntry *log_push(Ui *ui) {
    LogEntry *e = &ui->log[ui->log_count % UI_LOG];
    ui->log_count++;
    *e = (LogEntry){0};
    return e;
}

void ui_note(Ui *ui, NoteLevel level, const char *fmt, ...) {
    LogEntry *e = log_push(ui);
    e->t = ui->snap.t;
    e->level = level;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(e->text, sizeof e->text, fmt, ap);
    va_end(ap);
}

// a short message in the footer, for UI_FLASH_SEC
static void ui_flash(Ui *ui, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void ui_flash(Ui *ui, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(ui->flash, sizeof ui->flash, fmt, ap);
    va_end(ap);
    ui->flash_until = ui->now + UI_FLASH_SEC;
}

const LogEntry *ui_log_get(const Ui *ui, unsigned long i) {
    if (i >= ui->log_count || i >= UI_LOG) {
        return NULL;
    }
    return &ui->log[(ui->log_count - 1 - i) % UI_LOG];
}

// --- snapshot ---------------------------------------------------------------------------

static void adopt(Ui *ui) {
    const Snapshot *s = &ui->snap;
    ui->ref = s->ref;
    memcpy(ui->gains, s->gains, sizeof ui->gains);
    ui->paused = s->paused;
    ui->speed = s->speed;
}

void ui_init(Ui *ui, const DashSetup *setup, Channel *chan, const DashRecorder *rec) {
    memset(ui, 0, sizeof *ui);
    ui->setup = setup;
    ui->chan = chan;
    ui->rec = rec;
    chan_latest(chan, &ui->snap);
    adopt(ui);
    ui->sent = ui->snap.cmd_seq;
    memcpy(ui->saved, setup->gains, sizeof ui->saved);
    ui->epoch = ui->snap.epoch;
    if (setup->replay_note != NULL) {
        ui_note(ui, NOTE_INFO, "%s", setup->replay_note);
    }
}

static void save_gains(Ui *ui) {
    char err[600];
    const Snapshot *s = &ui->snap;
    if (ui->setup->save_gains(ui->setup->save_user, s->gains, err, sizeof err) != 0) {
        ui_note(ui, NOTE_BAD, "save failed: %s", err);
        ui_flash(ui, "save failed (see events)");
        return;
    }
    memcpy(ui->saved, s->gains, sizeof ui->saved);
    SimCmd mark = {.kind = CMD_SAVED}; // a mark in the session file (dropped if the queue is full)
    chan_send(ui->chan, &mark);
    ui_note(ui, NOTE_GOOD, "gains saved to %s", ui->setup->config_path);
    ui_flash(ui, "gains saved to %s", ui->setup->config_path);
}

// how an event of the core's log is shown (its row in event_info says how loud)
static const NoteLevel event_note[EV_LEVEL_COUNT] = {
    [EV_LEVEL_WARN] = NOTE_WARN,
    [EV_LEVEL_BAD] = NOTE_BAD,
};

// the core's new events into the list; the open ones are kept up to date
static void take_events(Ui *ui) {
    const Snapshot *s = &ui->snap;
    if (s->epoch != ui->epoch) {
        ui->epoch = s->epoch;
        ui->ev_next = 0;
        ui_note(ui, NOTE_INFO, "reset to t = 0");
    }
    unsigned long first = s->event_count - (unsigned long)s->nevents;
    if (ui->ev_next < first) {
        ui_note(ui, NOTE_WARN, "%lu events came too fast to list", first - ui->ev_next);
        ui->ev_next = first;
    }
    for (unsigned long seq = ui->ev_next; seq < s->event_count; seq++) {
        LogEntry *e = log_push(ui);
        e->sim = true;
        e->epoch = s->epoch;
        e->seq = seq;
        e->ev = s->events[seq - first];
        e->t = e->ev.t0;
        e->level = event_note[event_info[e->ev.kind].level];
    }
    ui->ev_next = s->event_count;
    unsigned long n = ui->log_count < UI_LOG ? ui->log_count : UI_LOG;
    for (unsigned long i = 0; i < n; i++) {
        LogEntry *e = &ui->log[i];
        if (e->sim && e->epoch == s->epoch && e->seq >= first && e->seq < s->event_count) {
            e->ev = s->events[e->seq - first];
        }
    }
}

// a replayed session's commands into the list as the replay reaches them
static void take_script(Ui *ui) {
    const DashSetup *d = ui->setup;
    const Snapshot *s = &ui->snap;
    for (; ui->script_noted < s->script_done && ui->script_noted < d->nscript; ui->script_noted++) {
        const DashScriptLine *l = &d->script[ui->script_noted];
        ui_note(ui, l->physics ? NOTE_GOOD : NOTE_INFO, "replay @%ld: %s", l->tick, l->what);
    }
    if (s->script_over && !ui->script_over) {
        ui->script_over = true;
        ui_note(ui, NOTE_WARN, "the session ended here (tick %ld): t flies on, q quits", s->tick);
    }
}

void ui_sync(Ui *ui) {
    chan_latest(ui->chan, &ui->snap);
    const Snapshot *s = &ui->snap;
    if (s->cmd_seq >= ui->sent) {
        adopt(ui); // nothing in flight: the simulation's values are the truth
    }
    take_events(ui);
    take_script(ui);
    if (ui->save_pending && s->cmd_seq >= ui->save_after) {
        ui->save_pending = false;
        save_gains(ui);
    }
    if (ui->recording && ui->rec != NULL && ui->rec->stats != NULL) {
        ui->rec->stats(ui->rec->user, &ui->rec_frames, &ui->rec_dropped);
    }
}

// --- commands ---------------------------------------------------------------------------

static bool send(Ui *ui, SimCmd *c) {
    if (chan_send(ui->chan, c) != 0) {
        ui_flash(ui, "the simulation has %d commands waiting: key ignored", CHAN_QUEUE);
        return false;
    }
    ui->sent = c->seq;
    return true;
}

static void send_ref(Ui *ui, Reference r) {
    SimCmd c = {.kind = CMD_REFERENCE, .ref = r};
    if (send(ui, &c)) {
        ui->ref = r;
    }
}

static void set_gain(Ui *ui, double v) {
    int loop = ui->sel / 3, which = ui->sel % 3;
    PidGains g = ui->gains[loop];
    *pid_gain(&g, (PidTerm)which) = v;
    SimCmd c = {.kind = CMD_GAINS, .gains = {.loop = (Loop)loop, .g = g}};
    if (send(ui, &c)) {
        ui->gains[loop] = g;
    }
}

static void scale_gain(Ui *ui, double f) {
    int loop = ui->sel / 3, which = ui->sel % 3;
    double v = pid_gain_get(&ui->gains[loop], (PidTerm)which);
    if (v == 0.0) {
        ui_flash(ui, "%s.%s is 0: press Enter to type a value", loop_names[loop],
                 pid_term_names[which]);
        return;
    }
    set_gain(ui, fmt_round_sig(v * f, 4));
}

static void record(Ui *ui) {
    if (ui->rec == NULL) {
        ui_note(ui, NOTE_WARN, "renderer not built: PNG recording is not available");
        ui_flash(ui, "renderer not built");
        return;
    }
    if (ui->recording) {
        ui_stop_recording(ui);
        return;
    }
    char err[400] = "";
    if (ui->rec->start(ui->rec->user, err, sizeof err) != 0) {
        ui_note(ui, NOTE_BAD, "recording failed: %s", err);
        return;
    }
    ui->recording = true;
    ui->rec_frames = ui->rec_dropped = 0;
    ui_note(ui, NOTE_GOOD, "recording PNG frames");
}

void ui_stop_recording(Ui *ui) {
    if (!ui->recording || ui->rec == NULL) {
        return;
    }
    ui->rec->stop(ui->rec->user);
    if (ui->rec->stats != NULL) {
        ui->rec->stats(ui->rec->user, &ui->rec_frames, &ui->rec_dropped);
    }
    ui->recording = false;
    ui_note(ui, NOTE_INFO, "recording stopped: %ld frames, %ld dropped", ui->rec_frames,
            ui->rec_dropped);
}

// what a key may do while a session replays: watch, not fly
static const bool replay_allows[ACT_COUNT] = {
    [ACT_NONE] = true,     [ACT_GAIN_NEXT] = true, [ACT_GAIN_PREV] = true, [ACT_PAUSE] = true,
    [ACT_STEP] = true,     [ACT_SLOWER] = true,    [ACT_FASTER] = true,    [ACT_RECORD] = true,
    [ACT_TAKEOVER] = true, [ACT_HELP] = true,      [ACT_QUIT] = true,
};

static unsigned edit_key(Ui *ui, int key) {
    size_t n = strlen(ui->edit);
    if (key == DK_ESC) {
        ui->editing = false;
        ui_flash(ui, "cancelled");
    } else if (key == DK_ENTER) {
        double v;
        if (n == 0) {
            ui->editing = false;
        } else if (fmt_parse_gain(ui->edit, &v, ui->edit_err, sizeof ui->edit_err) == 0) {
            ui->editing = false;
            set_gain(ui, v);
        }
    } else if (key == DK_BACKSPACE) {
        if (n > 0) {
            ui->edit[n - 1] = '\0';
        }
        ui->edit_err[0] = '\0';
    } else if (key >= 0x20 && key < 0x7f) {
        if (n + 1 < sizeof ui->edit) {
            ui->edit[n] = (char)key;
            ui->edit[n + 1] = '\0';
        }
        ui->edit_err[0] = '\0';
    }
    return UI_REDRAW;
}

unsigned ui_key(Ui *ui, int key) {
    if (key == DK_CTRL_C) {
        return UI_QUIT;
    }
    if (ui->editing) {
        return edit_key(ui, key);
    }
    if (ui->help) {
        ui->help = false; // any key closes the help
        return UI_REDRAW;
    }
    const Params *p = &ui->setup->params;
    const DashSettings *ds = &ui->setup->settings;
    Reference r = ui->ref;
    Action act = ui_action_of(key);
    if (ui->snap.script_on && !replay_allows[act]) {
        ui_flash(ui, "replaying %s: t takes over to fly", ui->setup->replay_path);
        return UI_REDRAW;
    }
    switch (act) {
    case ACT_NONE:
        if (key >= 0x20 && key < 0x7f) {
            ui_flash(ui, "'%c' does nothing here; ? lists the keys", key);
        }
        break;
    case ACT_X_LEFT:
    case ACT_X_RIGHT:
        r.x = ui_ref_move(r.x, ui_action_of(key) == ACT_X_LEFT ? -ds->ref_step : ds->ref_step,
                          -REF_X_LIM, REF_X_LIM);
        send_ref(ui, r);
        break;
    case ACT_Z_UP:
    case ACT_Z_DOWN:
        r.z = ui_ref_move(r.z, ui_action_of(key) == ACT_Z_DOWN ? -ds->ref_step : ds->ref_step,
                          REF_Z_MIN, REF_Z_MAX);
        send_ref(ui, r);
        break;
    case ACT_ROPE_DOWN:
    case ACT_ROPE_UP:
        r.l = ui_ref_move(r.l, ui_action_of(key) == ACT_ROPE_DOWN ? -ds->rope_step : ds->rope_step,
                          p->length_min, p->length_max);
        send_ref(ui, r);
        break;
    case ACT_GAIN_NEXT:
        ui->sel = (ui->sel + 1) % (LOOP_COUNT * 3);
        break;
    case ACT_GAIN_PREV:
        ui->sel = (ui->sel + LOOP_COUNT * 3 - 1) % (LOOP_COUNT * 3);
        break;
    case ACT_GAIN_MUL:
        scale_gain(ui, 1.2);
        break;
    case ACT_GAIN_DIV:
        scale_gain(ui, 1.0 / 1.2);
        break;
    case ACT_GAIN_FINE_UP:
        scale_gain(ui, 1.05);
        break;
    case ACT_GAIN_FINE_DOWN:
        scale_gain(ui, 1.0 / 1.05);
        break;
    case ACT_GAIN_EDIT:
        ui->editing = true;
        ui->edit[0] = '\0';
        ui->edit_err[0] = '\0';
        break;
    case ACT_GAIN_ZERO:
        set_gain(ui, 0.0);
        break;
    case ACT_PAUSE: {
        SimCmd c = {.kind = CMD_PAUSE, .paused = !ui->paused};
        if (send(ui, &c)) {
            ui->paused = c.paused;
        }
        break;
    }
    case ACT_STEP:
        if (!ui->paused) {
            ui_flash(ui, "'.' steps while paused: Space pauses");
        } else {
            SimCmd c = {.kind = CMD_STEP};
            send(ui, &c);
        }
        break;
    case ACT_RESET: {
        SimCmd c = {.kind = CMD_RESET};
        if (send(ui, &c)) {
            ui->ref = ui->snap.ref0;
        }
        break;
    }
    case ACT_AUTO:
        if (ui->snap.scn_steps == 0) {
            ui_flash(ui, "no scenario: the references are yours (--scenario NAME plays one)");
        } else if (!ui->snap.manual) {
            ui_flash(ui, "the scenario already has the references");
        } else {
            SimCmd c = {.kind = CMD_RESUME};
            if (send(ui, &c)) {
                ui_flash(ui, "references back to the scenario");
            }
        }
        break;
    case ACT_SLOWER:
    case ACT_FASTER: {
        double v = ui_speed_next(ui->speed, ui_action_of(key) == ACT_FASTER ? 1 : -1);
        char b[16];
        fmt_speed(b, sizeof b, v);
        if (v == ui->speed) {
            ui_flash(ui, "speed is already %s", b);
            break;
        }
        SimCmd c = {.kind = CMD_SPEED, .speed = v};
        if (send(ui, &c)) {
            ui->speed = v;
        }
        break;
    }
    case ACT_SAVE:
        ui->save_pending = true;
        ui->save_after = ui->sent;
        break;
    case ACT_RECORD:
        record(ui);
        break;
    case ACT_NETWORK: {
        const CtrlNetView *nv = &ui->snap.ctrl.net;
        if (!nv->present) {
            ui_flash(ui, "no network to switch to: controller.nn.model names none");
            break;
        }
        SimCmd c = {.kind = CMD_NETWORK, .network = !nv->active};
        if (send(ui, &c)) {
            ui_flash(ui, c.network ? "the network takes the controls"
                                   : "the PID cascade takes every loop");
        }
        break;
    }
    case ACT_SHIELD: {
        const SnapShield *sh = &ui->snap.shield;
        if (!sh->can) {
            ui_flash(ui, "no shield: controller.shield.dt does not fit sim.control_dt");
            break;
        }
        SimCmd c = {.kind = CMD_SHIELD, .shield = !sh->on};
        if (send(ui, &c)) {
            ui_flash(ui, c.shield ? "the shield watches the controller"
                                  : "the shield is off: the primary flies alone");
        }
        break;
    }
    case ACT_TAKEOVER:
        if (!ui->snap.script_on) {
            ui_flash(ui, "'t' takes over from a replay ("
                         "live --replay FILE)");
            break;
        } else {
            SimCmd c = {.kind = CMD_TAKEOVER};
            if (send(ui, &c)) {
                const char *sp = ui->setup->session_path;
                ui_note(ui, NOTE_GOOD, "you have the controls%s%s", sp ? ": recording " : "",
                        sp ? sp : " (not recorded)");
                ui_flash(ui, "you have the controls");
            }
        }
        break;
    case ACT_HELP:
        ui->help = true;
        break;
    case ACT_QUIT:
        return UI_QUIT;
    case ACT_COUNT:
        break;
    }
    return UI_REDRAW;
}
