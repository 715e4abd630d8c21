// The tethered-quadcopter model of PHYSICS.md: state derivatives, tension, rope impulses,
// and, beyond the seed, a rope that goes slack, ground contact, drag and rotor lag.
#pragma once

#include <stdbool.h>

#include "qtmath.h"
#include "status.h"
#include "types.h"

// constants of the model derived once from Params
typedef struct {
    double inv_mq, inv_mp; // 1/m_q, 1/m_p [1/kg]
    double mu;             // reduced mass m_q m_p / (m_q + m_p) [kg]
    double inv_iq;         // 1/I_q [1/(kg m^2)]
} DynConst;

// derive the constants of p.
DynConst dyn_const(const Params *p);

// the vector a run integrates: the ten seed states, the four actual rotor thrusts (used when
// rotor_tau > 0) and the payload in the plane (the truth while slack, derived from l and phi
// while taut). dyn_size() says how much of it a step has to integrate.
enum { X_T1 = ST_COUNT, X_T2, X_T3, X_T4, X_XP, X_ZP, X_VXP, X_VZP, X_COUNT };

// what a derivative evaluation needs besides the state; all of it held over a step
typedef struct {
    const Params *p;
    const DynConst *c;
    const Input *u;  // commanded input
    double q_frozen; // tension used in iterate mode [N]; ignored in exact mode
    double wind[2];  // wind velocity [m/s]
    Tether mode;
    bool aero;          // drag or wind: set by dyn_ctx_finish
    const QtTrig *trig; // theta's and phi's trig where it holds the state's (NULL: none)
} DynCtx;

// fill what ctx derives from its other fields; call after setting them.
void dyn_ctx_finish(DynCtx *ctx);

// entries of the X_COUNT vector a step in ctx's mode integrates (the rest stay put)
int dyn_size(const DynCtx *ctx);

// derivative of the seed state on a taut rope, thrusts straight from ctx->u, and the
// tension Q [N] that goes with it (closed form in exact mode, ctx->q_frozen in iterate mode).
double dyn_derivs(const DynCtx *ctx, const State *s, State *ds);

// dyn_derivs with the signature the integrator wants, for the ten seed states alone
void dyn_derivs_rk4(const void *ctx, const double *x, double *dx);

// derivative of the whole X_COUNT vector in ctx->mode; returns the rope tension (0 when slack).
double dyn_derivs_x(const DynCtx *ctx, const double *x, double *dx);

// dyn_derivs_x with the signature the integrator wants (ctx is a DynCtx)
void dyn_derivs_x_rk4(const void *ctx, const double *x, double *dx);

// closed-form tension [N] at state s under input u on a taut rope, no wind.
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

// payload position and velocity [m], [m/s] from the taut-rope state
void dyn_payload(const State *s, double pos[2], double vel[2]);
// the same with phi's sine and cosine given
void dyn_payload_sc(const State *s, double sph, double cph, double pos[2], double vel[2]);

// the payload part of a run's vector (x, z, vx, vz) from the taut-rope state
void dyn_payload_to_x(const State *s, double *pay);
void dyn_payload_to_x_sc(const State *s, double sph, double cph, double *pay);

// phi, phi' from the payload in the plane (while slack): phi is the direction of the line
// from the quad to the payload, kept within pi of its previous value. Returns the distance r
// [m] and sets *rdot [m/s].
double dyn_line_from_payload(State *s, const double *pay, double *rdot);

// the rope has come straight while slack (distance >= l): both bodies are moved along the
// line to distance l (keeping the centre of mass), then an impulse along the rope removes the
// payload's separating speed beyond the winch's (restitution p->restitution). Sets phi, phi'
// from the result. Returns the impulse [N s] (>= 0) and whether the rope stays taut.
double dyn_snap(const Params *p, State *s, double *pay, bool *taut);

// the quad's velocity is set to (vx, vz) by a contact; on a taut rope the payload keeps its
// tangential velocity (the rope takes the radial part)
void dyn_quad_velocity_set(State *s, double vx, double vz);

// kinetic plus gravitational energy of both bodies [J] (zero height at z = 0), taut rope
double dyn_energy(const Params *p, const State *s);

// the same with the payload given in the plane (any tether mode)
double dyn_energy_x(const Params *p, const State *s, const double *pay);

// total horizontal momentum m_q x_q' + m_p x_p' [kg m/s], taut rope
double dyn_momentum_x(const Params *p, const State *s);

// centre of mass of quad and payload [m], taut rope
void dyn_com(const Params *p, const State *s, double com[2]);

// sum of the four rotor thrusts [N] (their pitch torque: mixer_unmix)
double dyn_thrust_total(const Input *u);
