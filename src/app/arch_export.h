// The closed loop of a network that drives the actuators, written for the closed-loop verifiers
// of ARCH-COMP's AINNCS category: the taut-rope plant as one ODE dx = f(x, u), u the network's
// raw outputs held over each controller.nn.period, in C, MATLAB and plain expressions; the
// network's inputs as a map of the state; the tension; and the wiring check that refuses the
// loops a single ODE cannot hold. The export command (export_cmd.c) writes the folder.
#pragma once

#include <stdbool.h>
#include <stdio.h>

#include "core/sim.h"

// the languages the model is written in
typedef enum {
    ARCH_LANG_C,      // a self-contained dynamics.c: dynamics(), tension(), observe()
    ARCH_LANG_MATLAB, // function files: dynamics.m, tension.m, observe.m (one per call)
    ARCH_LANG_TEXT,   // one expression per line in x1..x10 and u1..um, every name substituted
} ArchLang;

// what the network's wiring gives the plant
typedef struct {
    int nu;                // the network's outputs: the plant's inputs u1..u_nu
    bool rotors;           // the network gives T1..T4 (else T_tot and tau)
    int cmd[NN_OUT_COUNT]; // network output of each NnOutput, -1 when not given
    bool ul_held;          // u_l is not the network's: held at ul_value
    double ul_value;       // the held u_l [m/s]
    double period;         // seconds between evaluations (controller.nn.period, or control_dt)
} ArchWiring;

// check that def's closed loop is one ODE sampled every controller.nn.period (a network giving
// T1..T4, or T_tot and tau, with u_l from the network or held by an l loop of zero gains; the
// closed-form tension; no disturbances, noise, delays, rotor lag, shield or scenario steps)
// and fill w. Returns 0, or -1 with one line in err saying why not.
int arch_wiring(const SimDef *def, ArchWiring *w, char *err, size_t errsz);

// the derivative, tension and network-input map of def's plant written in lang to f (for
// ARCH_LANG_MATLAB, what selects the file: "dynamics", "tension" or "observe"; NULL for the
// others, which write all three into one file). Returns 0, or -1 on a write or memory failure.
int arch_write_model(const SimDef *def, const ArchWiring *w, ArchLang lang, const char *which,
                     FILE *f);

// the names of the plant's inputs u1.. as the wiring gives them ("T1", "u_l" ...), into names
// (w->nu of them)
void arch_input_names(const SimDef *def, const ArchWiring *w, const char **names);
