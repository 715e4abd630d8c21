// The tethered-quadcopter model of PHYSICS.md: state derivatives, tension, rope impulses.
#pragma once

#include "types.h"

// constants of the model derived once from Params
typedef struct {
    double inv_mq, inv_mp; // 1/m_q, 1/m_p [1/kg]
    double mu;             // reduced mass m_q m_p / (m_q + m_p) [kg]
    double inv_iq;         // 1/I_q [1/(kg m^2)]
} DynConst;

// derive the constants of p.
DynConst dyn_const(const Params *p);

// what a derivative evaluation needs besides the state; inputs held over a step
typedef struct {
    const Params *p;
    const DynConst *c;
    const Input *u;
    double q_frozen; // tension used in iterate mode [N]; ignored in exact mode
} DynCtx;

// state derivative ds = f(s) and the rope tension Q [N] that goes with it
// (closed form in exact mode, ctx->q_frozen in iterate mode).
double dyn_derivs(const DynCtx *ctx, const State *s, State *ds);

// the same with the signature the integrator wants (ctx is a DynCtx).
void dyn_derivs_rk4(const void *ctx, const double *x, double *dx);

// closed-form tension [N] at state s under input u (PHYSICS.md "Closed form").
double dyn_tension(const Params *p, const State *s, const Input *u);

// rope length acceleration l'' [m/s^2] the winch model gives for command u_l.
double dyn_winch_accel(const Params *p, const State *s, double u_l);

// the seed's quasi-static iteration (§3.1 step 4, sign corrected): starting from q0,
// at most p->tension_iterations passes. Returns 0 and sets *q when the passes contract,
// -1 when they do not (|slope| = m_p/m_q >= 1): successive changes stop shrinking.
int dyn_tension_iterate(const Params *p, const State *s, const Input *u, double q0, double *q);

// set the rope rate l' to ldot_new with the impulse an inextensible rope needs
// (PHYSICS.md "Winch models"): quad and payload velocities change, total momentum does not.
// Returns the impulse J along u [N s]; J < 0 is a push a real rope cannot give.
double dyn_rope_rate_jump(const Params *p, State *s, double ldot_new);

// payload position and velocity [m], [m/s]
void dyn_payload(const State *s, double pos[2], double vel[2]);

// kinetic plus gravitational energy of both bodies [J] (zero height at z = 0)
double dyn_energy(const Params *p, const State *s);

// total horizontal momentum m_q x_q' + m_p x_p' [kg m/s]
double dyn_momentum_x(const Params *p, const State *s);

// centre of mass of quad and payload [m]
void dyn_com(const Params *p, const State *s, double com[2]);

// sum of the four rotor thrusts [N] and the pitch torque they make [N m]
double dyn_thrust_total(const Input *u);
double dyn_torque(const Params *p, const Input *u);
