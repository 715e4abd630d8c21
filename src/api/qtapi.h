// The library's C API (libquadtether): environments over the same core as every command, for
// the Python package (python/quadtether) and any other caller. An environment flies the
// config's controller.nn wiring with its outputs given from outside: the observation is
// controller.nn.inputs normalised as the network controller does, the action the raw outputs y
// of controller.nn.outputs (applied with the output offsets and scales; the cascade flies what
// they leave out), one step one network period of physics steps.
// Errors are one line in the caller's buffer; nothing here prints or exits.
#pragma once

#include <stddef.h>
#include <stdint.h>

#define QT_API_VERSION 1

typedef struct QtEnv QtEnv;
typedef struct QtBatch QtBatch;

// what a step ended with (qt_env_step, qt_batch_step)
enum {
    QT_STEP_OK = 0,         // the run goes on
    QT_STEP_TERMINATED = 1, // the run stopped (crash, divergence, a safety abort)
    QT_STEP_TRUNCATED = 2,  // sim.duration reached
    QT_STEP_ERROR = -1,     // bad use: nothing stepped (the message says why)
};

// what the readers give, each a fixed count of doubles per environment (qt_field_width)
typedef enum {
    QT_FIELD_OBS,         // the observation: nin normalised network inputs
    QT_FIELD_SIGNALS,     // the same signals before normalisation
    QT_FIELD_STATE,       // the ten states, PHYSICS.md order
    QT_FIELD_REF,         // the references x, z, l in force [m]
    QT_FIELD_TIME,        // t [s]
    QT_FIELD_TENSION,     // rope tension Q [N]
    QT_FIELD_COSTS,       // per safety rule: 1 if it was broken during the last step, else 0
    QT_FIELD_MARGINS,     // per safety rule: its least margin during the last step (its unit)
    QT_FIELD_MARGINS_NOW, // per safety rule: its margin at the current state
    QT_FIELD_ACTION,      // the last action given (raw y)
    QT_FIELD_COMMAND,     // the commands it gave: offset + scale * y
    QT_FIELD_INPUT,       // the actuator inputs applied now: T1..T4 [N], u_l [m/s]
    QT_FIELD_SCN_STEP,    // the scenario step in progress (nsteps when finished; -1 none)
    QT_FIELD_EXPERT,      // the cascade's own value of each output at the step's first update
    QT_FIELD_REWARD_W,    // the reward weights env.reward.{x, z, l, phi, effort}
    QT_FIELD_EVENT_COUNT, // events there have been (the next sequence number)
    QT_FIELD_PACKED,      // what a step tells, in one read: OBS, STATE, REF, TIME, TENSION,
                          // SCN_STEP, EVENT_COUNT, COSTS, MARGINS, COMMAND, EXPERT
    QT_FIELD_COUNT
} QtField;

// the number of doubles field f gives per environment of e
int qt_field_width(const QtEnv *e, QtField f);

// a new environment: config file path (NULL: config.yaml), then the scenario (NULL or "":
// none; a name or a path, found as the CLI finds it), then nsets "key.path=value" overrides
// (strings copied). Returns it, or NULL with the config loader's message in err. Free with
// qt_env_free. Any thread; an environment is used by one thread at a time.
QtEnv *qt_env_new(const char *config, const char *scenario, const char *const *sets, int nsets,
                  char *err, size_t errsz);

// free e and all it owns (NULL: nothing)
void qt_env_free(QtEnv *e);

// rebuild e from its config, scenario and overrides plus nsets more (for domain
// randomisation: values drawn per reset); nsets 0 goes back to the original. Returns 0, or -1
// with the message in err (e unchanged). Reset afterwards.
int qt_env_configure(QtEnv *e, const char *const *sets, int nsets, char *err, size_t errsz);

// back to t = 0 with sim.seed = seed; the observation is then the one of the first update
void qt_env_reset(QtEnv *e, uint64_t seed);

// one step: the action y (nact raw outputs) from the pending evaluation, then physics steps
// up to the next one (one network period). Returns a QT_STEP_* value; QT_STEP_ERROR (with
// err) for a non-finite action or a run already ended (reset first).
int qt_env_step(QtEnv *e, const double *y, char *err, size_t errsz);

// the seed of the run (sim.seed of the config until a reset gives another)
uint64_t qt_env_seed(const QtEnv *e);

// on: from the next reset the PID cascade flies every loop and the actions are ignored (the
// observations go on, and QT_FIELD_EXPERT gives the cascade's value of each output: the data
// for behaviour cloning); off: the actions fly again from the next reset
void qt_env_expert(QtEnv *e, int on);

// the source tree the library was built from (its config.yaml and scenarios/)
const char *qt_source_dir(void);

// copy field f of e into out (qt_field_width(e, f) doubles)
void qt_env_get(const QtEnv *e, QtField f, double *out);

// dimensions and timing: observation and action sizes, physics steps per step, sim.dt [s],
// sim.duration [s]
int qt_env_nobs(const QtEnv *e);
int qt_env_nact(const QtEnv *e);
long qt_env_period_steps(const QtEnv *e);
double qt_env_dt(const QtEnv *e);
double qt_env_duration(const QtEnv *e);

// the name of input i / output j (controller.nn.inputs / outputs spelling)
const char *qt_env_obs_name(const QtEnv *e, int i);
const char *qt_env_act_name(const QtEnv *e, int j);
// the output offset and scale of output j (command = offset + scale * y)
double qt_env_act_offset(const QtEnv *e, int j);
double qt_env_act_scale(const QtEnv *e, int j);

// why the run stopped ("" while it goes on), and its status name ("ok", "crashed", ...)
const char *qt_env_reason(const QtEnv *e);
const char *qt_env_status(const QtEnv *e);

// domain randomisation: the values that seed draws for the n "KEY=DIST" items, values[j]
// from item j, with the grammar and generator of `quadtether campaign` (config/vary.h;
// range(a,b), the box falsify searches, refused): a campaign's run i with seed S draws them
// with seed S + i. KEY is a numeric config key. Returns 0, or -1 with "item: what is wrong" in
// err (nothing drawn). Pure; any thread.
int qt_vary_draw(const char *const *items, int n, uint64_t seed, double *values, char *err,
                 size_t errsz);

// the number of safety rules and rule k's name ("swing", ...)
int qt_rule_count(void);
const char *qt_rule_name(int k);

// the events of e with sequence numbers from seq on (0 = the first ever; those still in the
// log), at most cap of them: kind, t0, t1, peak, open per event into out (5 doubles each).
// Returns how many; *next is the sequence number after the last there is.
int qt_env_events(const QtEnv *e, unsigned long seq, double *out, int cap, unsigned long *next);

// the name of event kind k ("" out of range)
const char *qt_event_name(int k);

// n environments like e0 (its config, scenario and overrides), stepped on nthreads threads
// (0: the machine's cores): their flights are one SimBatch (core/simbatch.h), each thread
// stepping its share of packs through it, bit for bit what single environments do. Returns
// it, or NULL with err. Free with qt_batch_free.
QtBatch *qt_batch_new(const char *config, const char *scenario, const char *const *sets, int nsets,
                      int n, int nthreads, char *err, size_t errsz);
void qt_batch_free(QtBatch *b);

// environment i of b (owned by b; configure, reset and read it as any)
QtEnv *qt_batch_env(QtBatch *b, int i);

// reset the environments whose mask byte is set (mask NULL: all), env i with seeds[i]
void qt_batch_reset(QtBatch *b, const unsigned char *mask, const uint64_t *seeds);

// step every environment with its row of Y (n x nact, row-major), on the threads; flags[i]
// gets its QT_STEP_* value. An environment already ended is not stepped (QT_STEP_ERROR).
// Returns 0, or -1 with err when an action holds a non-finite value (nothing stepped).
int qt_batch_step(QtBatch *b, const double *Y, int *flags, char *err, size_t errsz);

// field f of every environment into out (n x width, row-major)
void qt_batch_get(const QtBatch *b, QtField f, double *out);
