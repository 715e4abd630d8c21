// The event table (every kind a filled row) and the event log (push, track, pulse, merge).
#include <math.h>
#include <string.h>

#include "core/events.h"
#include "harness.h"

// every kind has a row: a unique machine name, a unit, a valid severity and level, wordings
static void test_every_row_filled(void) {
    for (int k = 0; k < EV_KIND_COUNT; k++) {
        const EventInfo *in = &event_info[k];
        ENSURE(in->name != NULL && in->name[0] != '\0');
        ENSURE(in->unit != NULL);
        ENSURE(in->text != NULL && strlen(in->text) > 5);
        ENSURE(in->brief != NULL && in->brief[0] != '\0');
        ENSURE(strlen(in->brief) <= strlen(in->text));
        ENSURE((int)in->severity >= 0 && in->severity < SEV_COUNT);
        ENSURE((int)in->level >= 0 && in->level < EV_LEVEL_COUNT);
        ENSURE(in->scale > 0.0);
        // a peak with a unit is shown; a peak without one is not
        ENSURE(in->unit[0] == '\0' || strchr(in->text, '@') != NULL);
        for (int j = 0; j < k; j++) {
            ENSURE(strcmp(event_info[j].name, in->name) != 0);
        }
    }
    // the names the CSV and JSON have always carried
    ENSURE_STR(event_info[EV_SLACK].name, "slack");
    ENSURE_STR(event_info[EV_SAFE_TOUCHDOWN].name, "touchdown_fast");
    ENSURE_STR(event_info[EV_ITER_FAILED].name, "iteration_failed");
    ENSURE(event_info[EV_SAFE_SWING].severity == SEV_VIOLATION);
    ENSURE(event_info[EV_ABORT].severity == SEV_FATAL);
    ENSURE(event_info[EV_SNAP].severity == SEV_INFO);
    ENSURE(event_info[EV_SAFE_ALTITUDE].lower_worse && !event_info[EV_SAFE_OVERLOAD].lower_worse);
    ENSURE_STR(event_severity_names[SEV_VIOLATION], "violation");
}

static void test_describe(void) {
    char b[160];
    Event e = {.kind = EV_SLACK, .t0 = 1.0, .t1 = 1.12, .peak = -0.52, .open = false};
    event_describe(&e, b, sizeof b, 0);
    ENSURE_STR(b, "slack rope: Q down to -0.52 N for 0.12 s");
    e = (Event){.kind = EV_SATURATION, .t0 = 2.0, .t1 = 2.5, .peak = 8.0, .open = true};
    event_describe(&e, b, sizeof b, 0);
    ENSURE_STR(b, "actuator saturation: rotor up to 8.00 N, going on");
    e = (Event){.kind = EV_SAFE_SWING, .t0 = 1.0, .t1 = 1.0, .peak = 0.5};
    event_describe(&e, b, sizeof b, 0);
    ENSURE_STR(b, "LIMIT swing: |phi| up to 28.6 deg");
    e = (Event){.kind = EV_ROPE_PUSH, .t0 = 0.0, .t1 = 0.01, .peak = -0.01234};
    event_describe(&e, b, sizeof b, 0);
    ENSURE_STR(b, "rope would push: winch jump needs J = -0.0123 N s"); // a pulse: no duration
    e = (Event){.kind = EV_DIVERGED, .t0 = 3.0, .t1 = 3.0};
    event_describe(&e, b, sizeof b, 0);
    ENSURE_CONTAINS(b, "DIVERGED");
    for (int k = 0; k < EV_KIND_COUNT; k++) {
        e = (Event){.kind = (EventKind)k};
        ENSURE(event_describe(&e, b, sizeof b, 0) > 5);
        ENSURE(strchr(b, '@') == NULL);
    }
}

// a narrower budget gets a shorter wording, never more than the budget
static void test_describe_budget(void) {
    char b[160];
    Event e = {.kind = EV_SLACK, .t0 = 1.0, .t1 = 1.12, .peak = -0.52};
    ENSURE(event_describe(&e, b, sizeof b, 30) == 29);
    ENSURE_STR(b, "slack rope: Q down to -0.52 N");
    event_describe(&e, b, sizeof b, 28);
    ENSURE_STR(b, "slack rope, min -0.52 N");
    event_describe(&e, b, sizeof b, 20);
    ENSURE_STR(b, "slack");
    event_describe(&e, b, sizeof b, 3);
    ENSURE_STR(b, "sla");
    for (int k = 0; k < EV_KIND_COUNT; k++) {
        for (size_t w = 1; w < 80; w += 7) {
            e = (Event){.kind = (EventKind)k, .t0 = 1, .t1 = 2, .peak = 123.456, .open = k % 2};
            ENSURE(event_describe(&e, b, sizeof b, w) <= w);
            ENSURE(strlen(b) > 0);
        }
    }
    // a small buffer is never overrun
    char small[8];
    ENSURE(event_describe(&e, small, sizeof small, 0) == 7);
}

// an interval opens, closes, and comes back within the merge window as the same event
static void test_track_and_merge(void) {
    static EventLog log;
    memset(&log, 0, sizeof log);
    ENSURE(!event_track(&log, EV_SAFE_TILT, false, 0.0, 0.0));
    ENSURE(log.count == 0);
    ENSURE(event_track(&log, EV_SAFE_TILT, true, 1.0, 0.7));
    ENSURE(!event_track(&log, EV_SAFE_TILT, true, 1.1, 0.9));
    ENSURE(!event_track(&log, EV_SAFE_TILT, false, 1.2, 0.5));
    ENSURE(log.count == 1 && !log.ev[0].open);
    ENSURE_NEAR(log.ev[0].peak, 0.9, 0.0);
    ENSURE_NEAR(log.ev[0].t1, 1.2, 0.0);
    // back 40 ms later: the same event goes on
    ENSURE(!event_track(&log, EV_SAFE_TILT, true, 1.24, 0.8));
    ENSURE(log.count == 1 && log.ev[0].open);
    event_track(&log, EV_SAFE_TILT, false, 1.25, 0.0);
    // back 100 ms later: a new one
    ENSURE(event_track(&log, EV_SAFE_TILT, true, 1.35, 0.65));
    ENSURE(log.count == 2 && log.per_kind[EV_SAFE_TILT] == 2);
    ENSURE_NEAR(log.worst[EV_SAFE_TILT], 0.9, 0.0);
    // a kind whose lower peak is worse keeps the minimum
    event_track(&log, EV_SLACK, true, 2.0, -0.1);
    event_track(&log, EV_SLACK, true, 2.1, -0.4);
    event_track(&log, EV_SLACK, true, 2.2, -0.2);
    ENSURE_NEAR(event_get(&log, 2)->peak, -0.4, 0.0);
}

// pulses within the merge window widen the last one; later ones are new events
static void test_pulse(void) {
    static EventLog log;
    memset(&log, 0, sizeof log);
    event_pulse(&log, EV_SNAP, 1.0, 0.2);
    event_pulse(&log, EV_SNAP, 1.03, 0.5);
    ENSURE(log.count == 1);
    ENSURE_NEAR(log.ev[0].t1, 1.03, 0.0);
    ENSURE_NEAR(log.ev[0].peak, 0.5, 0.0);
    event_pulse(&log, EV_SNAP, 1.2, 0.1);
    ENSURE(log.count == 2);
    ENSURE_NEAR(log.worst[EV_SNAP], 0.5, 0.0);
    // the log keeps the last SIM_EVENT_CAP; older ones are gone
    for (int i = 0; i < SIM_EVENT_CAP + 5; i++) {
        event_push(&log, EV_RELEASE, 10.0 + i, 1.0, false);
    }
    ENSURE(event_get(&log, 0) == NULL);
    ENSURE(event_get(&log, log.count - 1)->kind == EV_RELEASE);
    ENSURE(event_get(&log, log.count) == NULL);
}

static const TestCase cases[] = {
    {"every_row_filled", test_every_row_filled},
    {"describe", test_describe},
    {"describe_budget", test_describe_budget},
    {"track_and_merge", test_track_and_merge},
    {"pulse", test_pulse},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
