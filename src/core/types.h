// Plain data shared by the whole core: state, input, parameters, references.
#pragma once

#include <stdbool.h>

#define QT_PI 3.14159265358979323846

// state vector of seed §2.2, in this order; angles in radians
enum {
    ST_XQ,   // quad x [m]
    ST_ZQ,   // quad z [m], up positive
    ST_TH,   // pitch theta [rad], counter-clockwise positive (PHYSICS.md)
    ST_XQD,  // quad x rate [m/s]
    ST_ZQD,  // quad z rate [m/s]
    ST_THD,  // pitch rate [rad/s]
    ST_L,    // rope length [m]
    ST_PHI,  // swing angle from vertical [rad], > 0: payload on the +x side
    ST_LD,   // rope length rate [m/s]
    ST_PHID, // swing rate [rad/s]
    ST_COUNT
};

typedef struct {
    double s[ST_COUNT];
} State;

// inputs of seed §2.2: rotor thrusts [N] and winch command [m/s]
enum { IN_T1, IN_T2, IN_T3, IN_T4, IN_UL, IN_COUNT };

typedef struct {
    double u[IN_COUNT];
} Input;

typedef enum { TENSION_EXACT, TENSION_ITERATE } TensionMode;
typedef enum { WINCH_FIRST_ORDER, WINCH_ALGEBRAIC } WinchModel;

// physical parameters; constant during a run
typedef struct {
    double m_q;             // quad mass [kg]
    double I_q;             // quad pitch inertia [kg m^2]
    double m_p;             // payload mass [kg]
    double g;               // gravitational acceleration [m/s^2]
    double d;               // arm: centre of mass to rotor thrust line [m]
    TensionMode tension;    // closed form, or the seed's quasi-static iteration
    int tension_iterations; // passes of the iteration per step (iterate mode)
    WinchModel winch;       // rope feed model (seed §2.8)
    double winch_omega;     // first-order winch bandwidth [1/s]
    double winch_rate_max;  // |u_l| limit [m/s]
    double length_min;      // shortest rope [m]
    double length_max;      // longest rope [m]
    double thrust_max;      // per-rotor thrust limit [N]

    // the world: ground contact and a rope that can go slack (beyond the seed's model)
    bool slack;         // slack rope and free payload; false: always taut (seed §2.1)
    bool ground;        // a ground plane at ground_z
    double ground_z;    // ground height [m]
    double gear;        // quad centre of mass above the ground when landed [m]
    double crash_speed; // the quad touching the ground faster than this crashes [m/s]
    double friction;    // payload-ground Coulomb friction coefficient [-]
    double restitution; // rope snapping taut: 0 inelastic .. 1 elastic [-]

    // aerodynamics and actuators
    double drag_q_lin;   // quad linear drag [N s/m]
    double drag_q_quad;  // quad quadratic drag [N s^2/m^2]
    double drag_p_lin;   // payload linear drag [N s/m]
    double drag_p_quad;  // payload quadratic drag [N s^2/m^2]
    double rope_damping; // damping of the swing between the bodies [N s/m]
    double rotor_tau;    // first-order rotor thrust lag [s], 0 = instant
} Params;

// what the controller is asked to hold
typedef struct {
    double x; // quad x [m]
    double z; // quad z [m]
    double l; // rope length [m]
} Reference;

// the five control loops of the cascade (seed §3.2)
typedef enum { LOOP_X, LOOP_Z, LOOP_THETA, LOOP_PHI, LOOP_L, LOOP_COUNT } Loop;

// gains and limits of one PID loop; units depend on the loop (see control.h)
typedef struct {
    double kp, ki, kd;
    double out_min, out_max; // output limits
    double tf;               // derivative low-pass time constant [s], 0 = off
} PidGains;

// the three tunable gains of a loop, in the order files and screens list them
typedef enum { PID_KP, PID_KI, PID_KD, PID_TERM_COUNT } PidTerm;

// "kp", "ki", "kd"
extern const char *const pid_term_names[PID_TERM_COUNT];

// the field of g that holds gain k
double *pid_gain(PidGains *g, PidTerm k);

// the value of gain k of g
double pid_gain_get(const PidGains *g, PidTerm k);

// names of states, inputs and loops as they appear in files and on screen
extern const char *const state_names[ST_COUNT];
extern const char *const input_names[IN_COUNT];
extern const char *const loop_names[LOOP_COUNT];
