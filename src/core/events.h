// Events as data: every kind of event a run reports is one row of event_info (its name, unit,
// severity, which way is worse, how loudly the dashboard shows it and its wording), and the
// event log that records them (intervals, instantaneous pulses, the 50 ms merge).
// Adding a kind is one enum value, one row and the line that emits it.
// No I/O and no allocation; a log belongs to the thread that steps its run.
#pragma once

#include <stdbool.h>
#include <stddef.h>

typedef enum {
    EV_SLACK,           // the rope went slack with the package in the air; peak = min Q [N]
    EV_ROPE_PUSH,       // algebraic winch: a jump of u_l needed a pushing impulse; peak = J [N s]
    EV_SATURATION,      // a rotor or the mixer at a limit; peak = largest rotor thrust [N]
    EV_LENGTH_LIMIT,    // rope held at length_min or length_max; peak = l [m]
    EV_SNAP,            // the slack rope came taut; peak = impulse [N s]
    EV_TOUCHDOWN,       // the payload reached the ground; peak = its speed [m/s]
    EV_TOUCHDOWN_SEEN,  // the tension drop said the package is down; peak = tension [N]
    EV_RELEASE,         // the package was released; peak = its distance from the target [m]
    EV_LANDED,          // the quad set down on the ground; peak = its speed [m/s]
    EV_ITER_CHECK,      // the seed's iteration would diverge here; peak = m_p/m_q
    EV_HOLD,            // safety hold: references frozen, hovering
    EV_CTRL_NN,         // the network took the controls (a key or a scenario step)
    EV_CTRL_PID,        // the PID cascade took every loop back from the network
    EV_SHIELD,          // the shield's fallback flies; cause = the rule predicted to break,
                        // peak = its least predicted normalised margin (shield.h)
    EV_SAFE_SWING,      // |phi| above safety.swing_max; peak = |phi| [rad]
    EV_SAFE_SLACK,      // tension below safety.tension_min; peak = min Q [N]
    EV_SAFE_OVERLOAD,   // tension above safety.tension_max; peak = max Q [N]
    EV_SAFE_TILT,       // |theta| above safety.tilt_max; peak = |theta| [rad]
    EV_SAFE_ALTITUDE,   // quad below safety.altitude_min; peak = least height [m]
    EV_SAFE_TOUCHDOWN,  // payload faster than safety.touchdown_speed_max; peak = speed [m/s]
    EV_SAFE_SATURATION, // saturated longer than safety.saturation_time_max; peak = time [s]
    EV_CRASH,           // the run stopped: the quad hit the ground; peak = speed [m/s]
    EV_DIVERGED,        // the run stopped: NaN or Inf
    EV_ITER_FAILED,     // the run stopped: tension iteration does not converge
    EV_ABORT,           // the run stopped: a safety rule with action abort
    EV_KIND_COUNT
} EventKind;

// how bad an event is: news, a broken safety rule, or the end of the run
typedef enum { SEV_INFO, SEV_VIOLATION, SEV_FATAL, SEV_COUNT } Severity;

// how loudly a live display shows an event
typedef enum { EV_LEVEL_WARN, EV_LEVEL_BAD, EV_LEVEL_COUNT } EventLevel;

// one kind of event, as data
typedef struct {
    const char *name;  // machine name, as in the events CSV and JSON ("slack")
    const char *unit;  // unit of the peak ("N s"; "" when the peak means nothing)
    Severity severity; // info, violation or fatal
    bool lower_worse;  // the peak keeps the smallest value seen (else the largest)
    bool interval;     // it lasts (tracked while a condition holds): its wording gives how long
    EventLevel level;  // the dashboard's level
    double scale;      // the peak is shown times this (180/pi: degrees)
    int digits;        // digits of the shown peak; < 0: -digits significant digits
    const char *text;  // full wording; '@' stands for the shown peak, '#' for the cause's name
    const char *brief; // short wording, for narrow places
} EventInfo;

extern const EventInfo event_info[EV_KIND_COUNT];

// "info", "violation", "fatal"
extern const char *const event_severity_names[SEV_COUNT];

// an interval during which something held; instantaneous events have t0 == t1
typedef struct {
    EventKind kind;
    double t0, t1; // start, end (latest time seen while open) [s]
    double peak;   // the extreme value over the interval (meaning per kind)
    int cause;     // the EventKind that set it off, for the kinds that have one; -1: none
    bool open;     // still going on
} Event;

#define SIM_EVENT_CAP 256

// the last SIM_EVENT_CAP events; count is how many there have been in all
typedef struct {
    Event ev[SIM_EVENT_CAP];
    unsigned long count;
    unsigned long open_seq[EV_KIND_COUNT]; // 1 + sequence number of the open event, 0 = none
    unsigned long per_kind[EV_KIND_COUNT]; // events of each kind, in all
    double worst[EV_KIND_COUNT];           // the worst peak of each kind, in all
} EventLog;

// events of one kind that come back within this long are one event (a chattering contact) [s]
#define EVENT_MERGE_S 0.05

// word event e into buf (size n) in at most budget characters (budget < 1: no limit): the
// full wording with how long it lasted, then without, then the brief one, then the bare name.
// Returns the length written. ASCII only; pure, any thread.
size_t event_describe(const Event *e, char *buf, size_t n, size_t budget);

// the event with sequence number seq (0 = the first ever), or NULL when it has left the log
const Event *event_get(const EventLog *log, unsigned long seq);

// a new event of kind k at time t [s] with peak value; open for an interval still going on.
// Returns it (in the log, valid until SIM_EVENT_CAP more are pushed).
Event *event_push(EventLog *log, EventKind k, double t, double value, bool open);

// an instantaneous event of kind k; repeats within EVENT_MERGE_S widen the last one
void event_pulse(EventLog *log, EventKind k, double t, double v);

// event_track's slow path: the interval of kind k is active now or not, with value v
bool event_change(EventLog *log, EventKind k, bool active, double t, double v);

// track an interval event of kind k: active now or not, with value v (the peak keeps the
// worst). Returns true when it has just started. The common case (nothing on, nothing open)
// stays cheap.
static inline bool event_track(EventLog *log, EventKind k, bool active, double t, double v) {
    if (!active && log->open_seq[k] == 0) {
        return false;
    }
    return event_change(log, k, active, t, v);
}
