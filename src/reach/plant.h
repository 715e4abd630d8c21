// The taut-rope model of PHYSICS.md ("Closed form") as Taylor series in time over intervals
// with gradients: the coefficients s_[0..K] of the solution through s_[0], the commands held
// over the step. Automatic differentiation in time (the recurrences of products, quotients
// and sin/cos); the gradient part of each coefficient is the same coefficient of the
// variational equation, so one pass gives the flow and its Jacobian.
#pragma once

#include "core/types.h"
#include "dual.h"

// the highest order a series carries
#define RK_MAX 8

// the parameters that may range over a box, in the order of ReachParam
typedef enum { RP_MQ, RP_MP, RP_IQ, RP_G, RP_D, RP_OMEGA, RP_COUNT } ReachParam;

// the commands the plant sees over a step: total thrust, pitch torque, winch command
typedef enum { RU_TTOT, RU_TAU, RU_UL, RU_COUNT } ReachInput;

// what a step holds fixed: parameters, the held commands and the derived constants
typedef struct {
    Dv par[RP_COUNT];
    Dv u[RU_COUNT];
    // derived by plant_fix
    Dv ttot;  // T1 + T2 + T3 + T4
    Dv tau_i; // d ((T3 + T4) - (T1 + T2)) / I_q, the torque over the inertia
    Dv t_mq;  // T_tot / m_q
    Dv at;    // m_p / (m_q + m_p) T_tot
    Dv mu;    // m_q m_p / (m_q + m_p)
    Dv inv_mq;
    int ng;
} PlantFix;

// the series of one evaluation and its intermediate quantities
typedef struct {
    Dv s[ST_COUNT][RK_MAX + 1];
    Dv sth[RK_MAX + 1], cth[RK_MAX + 1]; // sin, cos theta
    Dv sph[RK_MAX + 1], cph[RK_MAX + 1]; // sin, cos phi
    Dv dl[RK_MAX + 1];                   // phi - theta
    Dv sd[RK_MAX + 1], cd[RK_MAX + 1];   // sin, cos (phi - theta)
    Dv pd2[RK_MAX + 1];                  // phidot^2
    Dv lp[RK_MAX + 1];                   // l phidot^2
    Dv ldd[RK_MAX + 1];                  // l''
    Dv q[RK_MAX + 1];                    // the tension
    Dv w[RK_MAX + 1];                    // T_tot sin(phi - theta) / m_q + 2 l' phi'
    Dv v[RK_MAX + 1];                    // w / l
} PlantSeries;

// the derived constants of f from its par and u (ng set)
void plant_fix(PlantFix *f);

// with ps->s[i][0] set for every state, the coefficients up to order K (<= RK_MAX) of the
// solution, and the intermediates up to K - 1 (the tension's among them)
void plant_series(const PlantFix *f, PlantSeries *ps, int K);

// the tension over the state box s with the commands and parameters of f (values only)
Iv plant_tension(const PlantFix *f, const Iv *s);

// the flow over [0, h] from x0 (the ten states, values and gradients over f->ng) with f's
// commands held: res the enclosure at h (order K; the gradients are the Jacobian of the flow),
// B an enclosure of the whole step (the a-priori enclosure, by Picard iteration). ps is
// working memory. Returns 0, or -1 when no a-priori enclosure was found.
int plant_flow(const PlantFix *f, const Dv *x0, double h, int K, PlantSeries *ps, Dv *res, Dv *B);
