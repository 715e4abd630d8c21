// Closed-loop reachability: a sound enclosure of every flight from a box of initial states and
// parameters, continuous time included, with the config's controller (the PID cascade, a
// network, or a network over the cascade, each part at its own period), and a verdict per
// safety rule. Taut-rope model (PHYSICS.md), no disturbances.
//
// The method. The reach state z holds the ten states, the parameters that range and the
// controller's memory (integrators, derivative filters, a network's held commands). One
// controller period maps z to z: the controller's update, then the flow over the period with
// the commands held. Its image of the set (rset.h) comes from the mean-value form F(c) + J(X)
// (x - c) over the set's hull X: F at the centre by a Taylor series of order REACH_ORDER in
// time with its remainder over an a-priori enclosure of the step (Picard), J by the same
// series in intervals with gradients (dual.h, plant.h) of order REACH_ORDER_J; the
// controller's pieces in the same arithmetic, the network's commands over the box also within
// part 1's bounds (verify/bounds.h). Every operation rounds outward. The a-priori enclosure of
// each step is what the rules are judged on, so nothing between the samples escapes. Where
// the enclosure grows too loose for a rule, the box is halved (its side of the largest
// relative width) and both halves are tried, across threads.
#pragma once

#include <stdbool.h>
#include <stddef.h>

#include "core/safety.h"
#include "core/sim.h"
#include "dual.h"
#include "model.h"
#include "rset.h"

#define REACH_ORDER   6
#define REACH_ORDER_J 4

// the rules judged over a flight: the safety rules that can apply without a ground, and taut
typedef enum {
    REACH_SWING,
    REACH_TENSION,
    REACH_OVERLOAD,
    REACH_TILT,
    REACH_SATURATION,
    REACH_TAUT,
    REACH_RULE_COUNT
} ReachRule;

typedef struct {
    int safety;       // its SafetyRule (its name and unit are the safety table's), or -1
    const char *name; // the name of a rule that is not a safety rule (taut: Q > 0)
    const char *unit; // and the unit of its margin
} ReachRuleInfo;

extern const ReachRuleInfo reach_rules[REACH_RULE_COUNT];

// rule r's name as --rule spells it (a safety rule's as falsify and the events spell it) and
// the unit of its margin
const char *reach_rule_name(int r);
const char *reach_rule_unit(int r);

// the rule named name, or -1
int reach_rule_find(const char *name);

// what a box side may range over: the keys of the config that --box takes
typedef enum { REACH_KEY_STATE, REACH_KEY_PARAM } ReachKeyKind;
typedef struct {
    const char *key; // "initial.phi", "model.m_p"
    ReachKeyKind kind;
    int index; // the State entry or ReachParam
} ReachKeyInfo;

extern const ReachKeyInfo reach_keys[];
extern const int reach_key_count;

// the row of key, or -1
int reach_key_find(const char *key);

typedef struct {
    int n;           // sides
    int key[RG_MAX]; // rows of reach_keys
    double lo[RG_MAX], hi[RG_MAX];
} ReachBox;

// one interval of time [t0, t1] of the enclosure: every flight from the box is inside
typedef struct {
    double t0, t1;
    Iv xq, zq, xp, zp, phi, q;
} ReachRow;

typedef struct {
    const SimDef *def; // finished; the box's entries are replaced by their ranges
    ReachBox box;
    double horizon; // [s]
    unsigned rules; // 1 << ReachRule: the rules to judge
    int depth;      // the most times a box side may be halved on the way to a sub-box
    int jobs;       // threads
} ReachProblem;

typedef struct {
    bool proved[REACH_RULE_COUNT];   // every sub-box keeps the rule over the whole horizon
    double margin[REACH_RULE_COUNT]; // the least margin of the enclosure (negative: the bound
                                     // crosses the limit), in the rule's unit
    double t_margin[REACH_RULE_COUNT];
    // where the rule was not proved: the first time a leaf's bound crossed the limit, and
    // the margin then (how far the bound was past it); INFINITY where it never did
    double t_cross[REACH_RULE_COUNT];
    double m_cross[REACH_RULE_COUNT];
    double share_proved; // the share of the box (by volume) whose leaves proved every rule
    long boxes;          // sub-boxes computed
    long leaves;         // sub-boxes that ended (proved, or at the deepest split)
    long leaves_proved;
    int depth_used; // the deepest split reached
    char why[200];  // the model stopped holding somewhere ("" when not): ground, rope limit,
                    // an enclosure lost
    long nrows;     // the horizon's control periods
    ReachRow *rows; // the enclosure over time (hull over the leaves), nrows of them; only
                    // complete when every leaf ran to the horizon (complete)
    bool complete;
    double steps_per_s; // box-steps a second, for the record
} ReachResult;

// run pr into res (res->rows allocated, free with reach_result_fini). Returns 0, or -1 with
// one line in err: the wiring cannot be bounded, out of memory.
int reach_run(const ReachProblem *pr, ReachResult *res, char *err, size_t errsz);
void reach_result_fini(ReachResult *res);
