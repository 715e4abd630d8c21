#include "safety.h"

#include <math.h>

#include "sim_internal.h"

// --- the rules ----------------------------------------------------------------------------

#define IN_AIR (SAFETY_WHEN_ATTACHED | SAFETY_WHEN_AIRBORNE)
#define AWAY   (SAFETY_WHEN_GROUND | SAFETY_WHEN_FLYING | SAFETY_WHEN_OFF_PAD)
#define AT_TD  (SAFETY_WHEN_ATTACHED | SAFETY_WHEN_TOUCHDOWN)

// one row per rule: its id, violation event, config key, SafetyLimits field of its limit,
// whether that is a largest value, when the rule applies, whether it is judged at a ground
// contact, and what it measures (an expression of the point pt, in the limit's unit)
// clang-format off
#define SAFETY_RULE_ROWS(X)                                                                       \
    X(SWING, EV_SAFE_SWING, "safety.swing_max", swing_max, true, IN_AIR, false,                   \
      fabs(pt->s->s[ST_PHI]))                                                                     \
    X(TENSION, EV_SAFE_SLACK, "safety.tension_min", tension_min, false, IN_AIR, false, pt->q)     \
    X(OVERLOAD, EV_SAFE_OVERLOAD, "safety.tension_max", tension_max, true, 0, false, pt->q)       \
    X(TILT, EV_SAFE_TILT, "safety.tilt_max", tilt_max, true, 0, false, fabs(pt->s->s[ST_TH]))     \
    X(ALTITUDE, EV_SAFE_ALTITUDE, "safety.altitude_min", altitude_min, false, AWAY, false,        \
      pt->s->s[ST_ZQ] - pt->ground_z)                                                             \
    X(TOUCHDOWN, EV_SAFE_TOUCHDOWN, "safety.touchdown_speed_max", touchdown_speed_max, true,      \
      AT_TD, true, pt->touchdown_now)                                                             \
    X(SATURATION, EV_SAFE_SATURATION, "safety.saturation_time_max", saturation_time_max, true,    \
      0, false, pt->sat_run)

// what each rule measures, as a function
#define MEASURE_FN(id, kind, key, field, upper, when, contact, expr)                              \
    static double measure_##id(const SafetyPoint *pt) {                                           \
        return (expr);                                                                            \
    }
SAFETY_RULE_ROWS(MEASURE_FN)

#define RULE_ROW(id, kind, key, field, upper, when, contact, expr)                                \
    [SAFETY_RULE_##id] = {kind, key, offsetof(SafetyLimits, field), upper, when, contact,         \
                          measure_##id},
const SafetyRuleInfo safety_rules[SAFETY_RULE_COUNT] = {SAFETY_RULE_ROWS(RULE_ROW)};

#define RULE_ONE(...) +1
_Static_assert(0 SAFETY_RULE_ROWS(RULE_ONE) == SAFETY_RULE_COUNT, "one row per SafetyRule");

// rule k's measure called directly, so that it inlines in the unrolled loops below
static inline double measure(const SafetyPoint *pt, SafetyRule k) {
    switch (k) {
#define MEASURE_CASE(id, kind, key, field, upper, when, contact, expr)                            \
    case SAFETY_RULE_##id:                                                                        \
        return measure_##id(pt);
        SAFETY_RULE_ROWS(MEASURE_CASE)
    default:
        return 0.0;
    }
}
// clang-format on

// --- margins -------------------------------------------------------------------------------

// the SafetyWhen conditions that hold at pt
static unsigned conditions(const SafetyLimits *lim, const SafetyPoint *pt) {
    unsigned c = 0;
    c |= pt->attached ? SAFETY_WHEN_ATTACHED : 0u;
    c |= pt->airborne ? SAFETY_WHEN_AIRBORNE : 0u;
    c |= pt->ground ? SAFETY_WHEN_GROUND : 0u;
    c |= pt->flying ? SAFETY_WHEN_FLYING : 0u;
    c |= fabs(pt->s->s[ST_XQ] - pt->pad_x) > lim->pad_radius ? SAFETY_WHEN_OFF_PAD : 0u;
    c |= pt->touchdown_now >= 0.0 ? SAFETY_WHEN_TOUCHDOWN : 0u;
    return c;
}

static double limit_of(const SafetyLimits *lim, SafetyRule k) {
    return *(const double *)((const char *)lim + safety_rules[k].limit);
}

// the point the run is at now
static inline SafetyPoint point_of(const Sim *sim) {
    return (SafetyPoint){.s = &sim->s,
                         .q = sim->q,
                         .ground_z = sim->p.ground_z,
                         .touchdown_now = sim->touchdown_now,
                         .sat_run = sim->sat_run,
                         .pad_x = sim->def.pad_x,
                         .attached = !sim->released,
                         .airborne = sim->tether != TETHER_RESTING,
                         .ground = sim->p.ground,
                         .flying = !sim->landed};
}

// every rule's margin at pt, and (when not NULL) its normalised margin and what it measured
// (0 where it does not apply): the one place a rule is judged
static inline void margins_fill(const SafetyLimits *lims, const SafetyPoint *pt,
                                double margin[SAFETY_RULE_COUNT], double norm[SAFETY_RULE_COUNT],
                                double value[SAFETY_RULE_COUNT]) {
    unsigned cond = conditions(lims, pt);
    // unrolled, the rows are constants: the measures inline and the flags fold away
#pragma GCC unroll 16
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        const SafetyRuleInfo *r = &safety_rules[k];
        double lim = limit_of(lims, (SafetyRule)k), v = 0.0;
        if ((cond & r->when) == r->when) {
            v = measure(pt, (SafetyRule)k);
            margin[k] = r->upper ? lim - v : v - lim;
        } else {
            margin[k] = fabs(lim); // does not apply: as far from broken as the limit is large
        }
        if (value != NULL) {
            value[k] = v;
        }
        if (norm != NULL) {
            norm[k] = lim != 0.0 ? margin[k] / fabs(lim) : margin[k];
        }
    }
}

void safety_margins(const Sim *sim, double margin[SAFETY_RULE_COUNT],
                    double norm[SAFETY_RULE_COUNT]) {
    SafetyPoint pt = point_of(sim);
    margins_fill(&sim->def.safety, &pt, margin, norm, NULL);
}

void safety_point_margins(const SafetyLimits *lim, const SafetyPoint *pt,
                          double margin[SAFETY_RULE_COUNT], double norm[SAFETY_RULE_COUNT]) {
    margins_fill(lim, pt, margin, norm, NULL);
}

// --- the monitor ---------------------------------------------------------------------------

void safety_check(Sim *sim, double t) {
    const SafetyLimits *lim = &sim->def.safety;
    const State *s = &sim->s;
    double margin[SAFETY_RULE_COUNT], value[SAFETY_RULE_COUNT];
    SafetyPoint pt = point_of(sim);
    margins_fill(lim, &pt, margin, NULL, value);
    bool fired = false;
#pragma GCC unroll 16
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        const SafetyRuleInfo *r = &safety_rules[k];
        if (!r->at_contact) {
            // broken exactly when the margin is negative; the peak is what the rule measures
            fired |= event_track(&sim->log, r->kind, margin[k] < 0.0, t, value[k]);
        }
    }
    if (!fired || lim->action == SAFETY_WARN) {
        return;
    }
    if (lim->action == SAFETY_HOLD && !sim->hold) {
        // freeze the references where the drone is and hover
        sim->hold = true;
        sim->ref = (Reference){.x = s->s[ST_XQ], .z = s->s[ST_ZQ], .l = s->s[ST_L]};
        event_push(&sim->log, EV_HOLD, t, 0.0, false);
    } else if (lim->action == SAFETY_ABORT) {
        sim_stop(sim, SIM_ABORTED, EV_ABORT, 0.0, "safety limit violated (safety.action: abort)",
                 s);
    }
}

void safety_check_contact(Sim *sim, double t) {
    double margin[SAFETY_RULE_COUNT], value[SAFETY_RULE_COUNT];
    SafetyPoint pt = point_of(sim);
    margins_fill(&sim->def.safety, &pt, margin, NULL, value);
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        if (safety_rules[k].at_contact && margin[k] < 0.0) {
            event_pulse(&sim->log, safety_rules[k].kind, t, value[k]);
        }
    }
}

// --- touchdown by the tension drop ---------------------------------------------------------

void safety_touchdown_detect(Sim *sim, double t) {
    const Scenario *sc = &sim->def.scenario;
    bool armed = !sim->released && !sim->manual && sim->player.step < sc->nsteps &&
                 sc->steps[sim->player.step].until == SCN_UNTIL_TOUCHDOWN;
    if (!armed) {
        sim->low_q_time = 0.0;
        sim->touchdown_seen = false;
        return;
    }
    bool low = sim->meas_q < sc->touchdown_fraction * sim->p.m_p * sim->p.g;
    sim->low_q_time = low ? sim->low_q_time + sim->def.dt : 0.0;
    bool seen = sim->low_q_time >= sc->touchdown_time;
    if (seen && !sim->touchdown_seen) {
        event_push(&sim->log, EV_TOUCHDOWN_SEEN, t, sim->meas_q, false);
    }
    sim->touchdown_seen = seen;
}
