// The safety rules as rows of one table, their margins, the monitor that turns a broken rule
// into an event (and a hold or an abort), and the tension drop that says the package is down.
// Each rule's margin is the signed distance of its value from its limit in the rule's unit
// (negative = broken), and that distance over |limit| (normalised); everything that judges
// a run against the rules (the monitor, reports, tools) reads these and derives none.
// Adding a rule is one enum value, one row in safety.c and its key row in the config schema.
#pragma once

#include <stdbool.h>
#include <stddef.h>

#include "sim.h"

typedef enum {
    SAFETY_RULE_SWING,      // |phi| <= swing_max, package in the air
    SAFETY_RULE_TENSION,    // Q >= tension_min, package in the air
    SAFETY_RULE_OVERLOAD,   // Q <= tension_max
    SAFETY_RULE_TILT,       // |theta| <= tilt_max
    SAFETY_RULE_ALTITUDE,   // height >= altitude_min, flying away from the pad over the ground
    SAFETY_RULE_TOUCHDOWN,  // payload speed <= touchdown_speed_max, at a touchdown
    SAFETY_RULE_SATURATION, // actuators at a limit without a break <= saturation_time_max
    SAFETY_RULE_COUNT
} SafetyRule;

// the conditions under which a rule applies (all of its set must hold)
typedef enum {
    SAFETY_WHEN_ATTACHED = 1 << 0,  // the package is on the rope (not released)
    SAFETY_WHEN_AIRBORNE = 1 << 1,  // the payload is not resting on the ground
    SAFETY_WHEN_GROUND = 1 << 2,    // the world has a ground
    SAFETY_WHEN_FLYING = 1 << 3,    // the quad is not resting on the ground
    SAFETY_WHEN_OFF_PAD = 1 << 4,   // the quad is farther than pad_radius from the pad
    SAFETY_WHEN_TOUCHDOWN = 1 << 5, // the payload touched the ground in this step
} SafetyWhen;

// what the rules judge: a state, its tension and the conditions around it. The monitor judges
// the run's own (safety_margins); a look-ahead (the shield) judges states it predicts.
typedef struct {
    const State *s;       // the state
    double q;             // rope tension [N]
    double ground_z;      // height of the ground [m]
    double touchdown_now; // payload speed at a touchdown in this step [m/s] (-1: none)
    double sat_run;       // how long the actuators have been at a limit without a break [s]
    double pad_x;         // the pad [m]
    bool attached;        // the package is on the rope
    bool airborne;        // the payload is not resting on the ground
    bool ground;          // the world has a ground
    bool flying;          // the quad is not resting on the ground
} SafetyPoint;

// one rule, as data
typedef struct {
    EventKind kind;  // the event of a violation (its name is the rule's name)
    const char *key; // the config key of the limit ("safety.swing_max")
    size_t limit;    // offsetof(SafetyLimits, the limit)
    bool upper;      // the limit is a largest value (else a least one)
    unsigned when;   // SafetyWhen flags that must all hold for the rule to apply
    bool at_contact; // judged at the moment of a ground contact, not after every step
    double (*value)(const SafetyPoint *pt); // what the rule measures, in the limit's unit; the peak
} SafetyRuleInfo;

extern const SafetyRuleInfo safety_rules[SAFETY_RULE_COUNT];

// the margins of every rule for the current state of sim: margin[k] in the rule's unit and,
// when norm is not NULL, norm[k] = margin[k] / |limit| (margin[k] itself for a zero limit).
// Negative = broken. A rule that does not apply (the package released, the quad landed, no
// touchdown in this step...) reports its margin as |limit| (norm 1): finite, never broken.
// Pure; the thread that owns sim.
void safety_margins(const Sim *sim, double margin[SAFETY_RULE_COUNT],
                    double norm[SAFETY_RULE_COUNT]);

// the margins of every rule at pt against the limits lim, as safety_margins gives them for a
// run's state. Pure, any thread.
void safety_point_margins(const SafetyLimits *lim, const SafetyPoint *pt,
                          double margin[SAFETY_RULE_COUNT], double norm[SAFETY_RULE_COUNT]);

// the monitor after a step at time t [s]: an event for each rule whose margin is negative
// (all but the contact rules), then safety.action's hold or abort.
void safety_check(Sim *sim, double t);

// the contact rules at a ground contact at time t [s] (touchdown_fast): an event when broken
void safety_check_contact(Sim *sim, double t);

// the tension drop that tells a scenario step waiting for it that the package is down
void safety_touchdown_detect(Sim *sim, double t);
