// Controllers: one small interface, the seed's PID cascade (§3.2) and an open-loop replay.
#pragma once

#include <stdbool.h>
#include <stddef.h>

#include "ctrlview.h"
#include "pid.h"
#include "qtmath.h"
#include "types.h"

// what a controller sees at an update
typedef struct {
    double t;             // time [s]
    double dt;            // time since the previous update [s]
    const Params *p;      // model parameters (for feed-forward terms)
    const State *meas;    // measured state
    const Reference *ref; // references to hold
    double q;             // measured rope tension [N]
    const QtTrig *trig;   // the true state's trig, for where it holds meas's (NULL: none)
} CtrlIn;

// a controller is a table of functions and its own data; any other controller (a trained
// network, say) plugs in by providing these. update writes all five inputs; the simulation
// clamps them to the actuator limits afterwards, whatever the controller. The ops marked
// optional may be NULL.
typedef struct {
    const char *name;
    void (*reset)(void *self);
    void (*update)(void *self, const CtrlIn *in, Input *out);
    // optional: the last update could not give all it asked (read after every update)
    bool (*limited)(const void *self);
    // optional: fill rows and pitch reference of v (zeroed, with name, limited and tunable
    // already set by ctrl_observe)
    void (*observe)(const void *self, CtrlView *v);
    // optional: copy src's whole state (integrators, filters, buffers) into dst, an instance
    // set up from the same definition; afterwards both give the same outputs
    void (*copy)(void *dst, const void *src);
    // optional: new gains for one loop, applied from the next update
    void (*set_gains)(void *self, Loop loop, const PidGains *g);
    // optional: fly its own policy (own true) or hand every loop to the PID cascade inside it
    // (own false), from the next update; the loops that take over start from zero
    void (*engage)(void *self, bool own);
} ControllerOps;

typedef struct {
    const ControllerOps *ops;
    void *self;
} Controller;

// what c shows to viewers, into v (every field written). Any thread that owns c.
void ctrl_observe(const Controller *c, CtrlView *v);

// copy src's state into dst, which runs the same ops on data set up from the same definition.
// Returns 0, or -1 (nothing copied) when the ops differ or cannot copy.
int ctrl_copy(const Controller *dst, const Controller *src);

// the cascade of seed §3.2, in PHYSICS.md's sign convention:
//   x loop     x_ref - x_q  -> tilt toward +x [rad]          (gains in rad/m, rad/(m s), rad s/m)
//   phi loop   0 - phi      -> tilt toward +x [rad], subtracted: the quad moves under the
//                              payload, which damps the swing
//   tilt is limited to the x loop's [out_min, out_max]; theta_ref = -tilt (a positive
//   theta tilts the thrust toward -x)
//   z loop     z_ref - z_q  -> thrust [N] added to the hover feed-forward (m_q + m_p) g,
//                              the sum divided by cos(theta)
//   theta loop theta_ref - theta -> pitch torque [N m]
//   l loop     l_ref - l    -> winch command u_l [m/s]
//   then the mixer (mixer.h): attitude torque first, collective thrust clipped around it.
typedef struct {
    Pid loop[LOOP_COUNT];
    double theta_ref;   // pitch reference of the last update [rad]
    double ttot, tau;   // total thrust [N] and torque [N m] asked of the mixer
    bool mixer_limited; // the mixer could not give both
} Cascade;

void cascade_init(Cascade *c, const PidGains gains[LOOP_COUNT]);
extern const ControllerOps cascade_ops;

// what another controller gives the cascade in place of its own loops (CASCADE_* bits in has):
//   theta_ref       replaces the x and phi loops (and their clamp: the tilt is not limited)
//   tau             replaces the x, phi and theta loops
//   ttot            replaces the z loop (its cos theta floor included)
//   rotor[0..3]     replaces every loop but l, and the mixer
//   ul              replaces the l loop
// The simulation's actuator limits apply afterwards, as for any controller.
enum {
    CASCADE_THETA_REF = 1u << 0,
    CASCADE_TAU = 1u << 1,
    CASCADE_TTOT = 1u << 2,
    CASCADE_ROTORS = 1u << 3,
    CASCADE_UL = 1u << 4,
};

typedef struct {
    unsigned has;     // CASCADE_* bits: which of the values below are given
    double theta_ref; // pitch reference [rad]
    double tau;       // pitch torque [N m]
    double ttot;      // total thrust [N]
    double rotor[4];  // rotor thrusts [N]
    double ul;        // winch command [m/s]
} CascadeGiven;

// one update of c with the values in given (NULL: none) in place of the loops they replace;
// the loops replaced do not run (their memory stays as it was)
void cascade_fly(Cascade *c, const CtrlIn *in, const CascadeGiven *given, Input *out);

// the loops (bit 1 << Loop) the cascade still flies when the values in has (CASCADE_*) are given
unsigned cascade_loops_flown(unsigned has);

// one row of recorded actuator commands
typedef struct {
    double t; // time from which the row applies [s]
    Input u;
} InputRow;

// zero-order hold over rows sorted by t: the row with the largest t <= now applies.
// The rows belong to the caller and must outlive the controller.
typedef struct {
    const InputRow *rows;
    size_t n;
    size_t cursor; // index of the row in force
} OpenLoop;

void openloop_init(OpenLoop *o, const InputRow *rows, size_t n);
extern const ControllerOps openloop_ops;

// the row of o that applies at time t [s] (rows[0] before the first time)
size_t openloop_row_at(const OpenLoop *o, size_t from, double t);
