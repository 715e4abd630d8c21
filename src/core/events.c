#include "events.h"

#include <stdio.h>
#include <string.h>

#include "types.h"

#define DEG (180.0 / QT_PI)

// clang-format off
const EventInfo event_info[EV_KIND_COUNT] = {
    [EV_SLACK] = {"slack", "N", SEV_INFO, true, true, EV_LEVEL_BAD, 1.0, 2,
                  "slack rope: Q down to @ N", "slack rope, min @ N"},
    [EV_ROPE_PUSH] = {"rope_push", "N s", SEV_INFO, true, false, EV_LEVEL_BAD, 1.0, -3,
                      "rope would push: winch jump needs J = @ N s", "rope push, J @ N s"},
    [EV_SATURATION] = {"saturation", "N", SEV_INFO, false, true, EV_LEVEL_WARN, 1.0, 2,
                       "actuator saturation: rotor up to @ N", "saturation, max @ N"},
    [EV_LENGTH_LIMIT] = {"length_limit", "m", SEV_INFO, false, true, EV_LEVEL_WARN, 1.0, 2,
                         "rope held at its length limit @ m", "rope at limit, @ m"},
    [EV_SNAP] = {"snap", "N s", SEV_INFO, false, false, EV_LEVEL_WARN, 1.0, -3,
                 "rope snapped taut: impulse @ N s", "snap, @ N s"},
    [EV_TOUCHDOWN] = {"touchdown", "m/s", SEV_INFO, false, false, EV_LEVEL_WARN, 1.0, 2,
                      "package touched down at @ m/s", "touchdown, @ m/s"},
    [EV_TOUCHDOWN_SEEN] = {"touchdown_seen", "N", SEV_INFO, false, false, EV_LEVEL_WARN, 1.0, 2,
                           "touchdown seen in the tension drop (Q @ N)", "touchdown seen, Q @ N"},
    [EV_RELEASE] = {"release", "m", SEV_INFO, false, false, EV_LEVEL_WARN, 1.0, 2,
                    "package released @ m from the target", "release, @ m off"},
    [EV_LANDED] = {"landed", "m/s", SEV_INFO, false, false, EV_LEVEL_WARN, 1.0, 2,
                   "drone landed at @ m/s", "landed, @ m/s"},
    [EV_ITER_CHECK] = {"iteration_check", "", SEV_INFO, false, false, EV_LEVEL_WARN, 1.0, 2,
                       "seed iteration would diverge here (m_p/m_q = @)",
                       "iteration check, m_p/m_q @"},
    [EV_HOLD] = {"hold", "", SEV_INFO, false, false, EV_LEVEL_WARN, 1.0, 2,
                 "SAFETY HOLD: references frozen, hovering", "safety hold"},
    [EV_CTRL_NN] = {"controller_nn", "", SEV_INFO, false, false, EV_LEVEL_WARN, 1.0, 2,
                    "the network flies", "network flies"},
    [EV_CTRL_PID] = {"controller_pid", "", SEV_INFO, false, false, EV_LEVEL_WARN, 1.0, 2,
                     "the PID cascade flies", "PID flies"},
    [EV_SHIELD] = {"shield", "", SEV_INFO, true, true, EV_LEVEL_WARN, 1.0, 2,
                   "SHIELD: fallback flies, # predicted at margin @", "shield, # @"},
    [EV_SAFE_SWING] = {"swing_limit", "rad", SEV_VIOLATION, false, true, EV_LEVEL_WARN, DEG, 1,
                       "LIMIT swing: |phi| up to @ deg", "swing_limit, @ deg"},
    [EV_SAFE_SLACK] = {"tension_low", "N", SEV_VIOLATION, true, true, EV_LEVEL_WARN, 1.0, 2,
                       "LIMIT tension low: Q down to @ N", "tension_low, @ N"},
    [EV_SAFE_OVERLOAD] = {"overload", "N", SEV_VIOLATION, false, true, EV_LEVEL_WARN, 1.0, 2,
                          "LIMIT overload: Q up to @ N", "overload, @ N"},
    [EV_SAFE_TILT] = {"tilt_limit", "rad", SEV_VIOLATION, false, true, EV_LEVEL_WARN, DEG, 1,
                      "LIMIT tilt: |theta| up to @ deg", "tilt_limit, @ deg"},
    [EV_SAFE_ALTITUDE] = {"altitude_low", "m", SEV_VIOLATION, true, true, EV_LEVEL_WARN, 1.0, 2,
                          "LIMIT altitude: down to @ m", "altitude_low, @ m"},
    [EV_SAFE_TOUCHDOWN] = {"touchdown_fast", "m/s", SEV_VIOLATION, false, false, EV_LEVEL_WARN,
                           1.0, 2, "LIMIT touchdown speed @ m/s", "touchdown_fast, @ m/s"},
    [EV_SAFE_SATURATION] = {"saturation_long", "s", SEV_VIOLATION, false, true, EV_LEVEL_WARN,
                            1.0, 2, "LIMIT saturated for @ s", "saturation_long, @ s"},
    [EV_CRASH] = {"crash", "m/s", SEV_FATAL, false, false, EV_LEVEL_WARN, 1.0, 2,
                  "CRASH at @ m/s: the simulation stopped", "crash, @ m/s"},
    [EV_DIVERGED] = {"diverged", "", SEV_FATAL, false, false, EV_LEVEL_BAD, 1.0, 2,
                     "DIVERGED: the simulation stopped", "diverged"},
    [EV_ITER_FAILED] = {"iteration_failed", "", SEV_FATAL, false, false, EV_LEVEL_BAD, 1.0, 2,
                        "tension iteration failed: the simulation stopped", "iteration failed"},
    [EV_ABORT] = {"abort", "", SEV_FATAL, false, false, EV_LEVEL_WARN, 1.0, 2,
                  "SAFETY ABORT: the simulation stopped", "safety abort"},
};
// clang-format on

const char *const event_severity_names[SEV_COUNT] = {"info", "violation", "fatal"};

// --- wording ------------------------------------------------------------------------------

// template with each '@' replaced by val and each '#' by cause, into buf
static void fill(char *buf, size_t n, const char *tmpl, const char *val, const char *cause) {
    size_t o = 0;
    for (const char *c = tmpl; *c != '\0' && o + 1 < n; c++) {
        if (*c == '@' || *c == '#') {
            int w = snprintf(buf + o, n - o, "%s", *c == '@' ? val : cause);
            o += w > 0 ? (size_t)w : 0;
            o = o < n ? o : n - 1;
        } else {
            buf[o++] = *c;
        }
    }
    buf[o] = '\0';
}

size_t event_describe(const Event *e, char *buf, size_t n, size_t budget) {
    if (n == 0) {
        return 0;
    }
    const EventInfo *in = &event_info[e->kind];
    char val[48], dur[48] = "";
    double v = e->peak * in->scale;
    if (in->digits >= 0) {
        snprintf(val, sizeof val, "%.*f", in->digits, v);
    } else {
        snprintf(val, sizeof val, "%.*g", -in->digits, v);
    }
    if (in->interval && e->open) {
        snprintf(dur, sizeof dur, ", going on");
    } else if (in->interval && e->t1 > e->t0) {
        snprintf(dur, sizeof dur, " for %.3g s", e->t1 - e->t0);
    }
    // the longest wording that fits
    char full[160], brief[160], cand[4][208];
    const char *cause = e->cause >= 0 && e->cause < EV_KIND_COUNT ? event_info[e->cause].name : "?";
    fill(full, sizeof full, in->text, val, cause);
    fill(brief, sizeof brief, in->brief, val, cause);
    snprintf(cand[0], sizeof cand[0], "%s%s", full, dur);
    snprintf(cand[1], sizeof cand[1], "%s", full);
    snprintf(cand[2], sizeof cand[2], "%s%s", brief, dur);
    snprintf(cand[3], sizeof cand[3], "%s", brief);
    for (int i = 0; i < 4; i++) {
        if (budget < 1 || strlen(cand[i]) <= budget) {
            snprintf(buf, n, "%s", cand[i]);
            return strlen(buf);
        }
    }
    size_t len = strlen(in->name);
    int w = (int)(len < budget ? len : budget);
    snprintf(buf, n, "%.*s", w, in->name);
    return strlen(buf);
}

// --- the log ------------------------------------------------------------------------------

const Event *event_get(const EventLog *log, unsigned long seq) {
    if (seq >= log->count || log->count - seq > SIM_EVENT_CAP) {
        return NULL;
    }
    return &log->ev[seq % SIM_EVENT_CAP];
}

static Event *event_at(EventLog *log, unsigned long seq1) {
    return seq1 == 0 ? NULL : (Event *)event_get(log, seq1 - 1);
}

// 1 + the sequence number of the latest event of kind k if it ended within the merge window
// before t, else 0
static unsigned long event_recent(EventLog *log, EventKind k, double t) {
    for (unsigned long n = log->count; n > 0 && log->count - n < 8; n--) {
        Event *e = event_at(log, n);
        if (e != NULL && e->kind == k) {
            return t - e->t1 <= EVENT_MERGE_S ? n : 0;
        }
    }
    return 0;
}

// keep the worse of the event's peak and v, and the worst of its kind
static void peak_update(EventLog *log, Event *e, double v) {
    bool low = event_info[e->kind].lower_worse;
    if (low ? v < e->peak : v > e->peak) {
        e->peak = v;
    }
    double *w = &log->worst[e->kind];
    if (low ? e->peak < *w : e->peak > *w) {
        *w = e->peak;
    }
}

Event *event_push(EventLog *log, EventKind k, double t, double value, bool open) {
    Event *e = &log->ev[log->count % SIM_EVENT_CAP];
    *e = (Event){.kind = k, .t0 = t, .t1 = t, .peak = value, .cause = -1, .open = open};
    if (log->per_kind[k] == 0) {
        log->worst[k] = value;
    }
    log->count++;
    log->per_kind[k]++;
    peak_update(log, e, value);
    log->open_seq[k] = open ? log->count : 0;
    return e;
}

bool event_change(EventLog *log, EventKind k, bool active, double t, double v) {
    Event *e = event_at(log, log->open_seq[k]);
    if (e == NULL) {
        log->open_seq[k] = 0; // none, or pushed out of the log while open
    }
    if (active) {
        if (e == NULL) {
            unsigned long back = event_recent(log, k, t);
            if (back == 0) {
                event_push(log, k, t, v, true);
                return true;
            }
            // it stopped only a moment ago: the same event goes on
            e = event_at(log, back);
            e->open = true;
            log->open_seq[k] = back;
        }
        e->t1 = t;
        peak_update(log, e, v);
    } else if (e != NULL) {
        e->t1 = t;
        e->open = false;
        log->open_seq[k] = 0;
    }
    return false;
}

void event_pulse(EventLog *log, EventKind k, double t, double v) {
    Event *back = event_at(log, event_recent(log, k, t));
    if (back != NULL && !back->open) {
        back->t1 = t;
        peak_update(log, back, v);
        return;
    }
    event_push(log, k, t, v, false);
}
