// The closed loop as the reachability sees it: which entries the reach state z has (the ten
// states, the parameters that range over the box, the controller's memory) and one update of
// the controller over a box of z, in intervals with gradients (dual.h): the PID cascade of
// control.c, the mixer and the actuator limits of sim.c, and a network (nn/net.h) over the
// cascade, each part at its own period.
#pragma once

#include <stdbool.h>
#include <stddef.h>

#include "core/sim.h"
#include "dual.h"
#include "plant.h"
#include "verify/bounds.h"

// the reach state's layout: z index of each quantity, or -1 where it is not in z
typedef struct {
    int n;                 // entries of z
    int par[RP_COUNT];     // parameters that range over the box
    int iterm[LOOP_COUNT]; // integrators (loops with ki != 0)
    int dterm[LOOP_COUNT]; // derivative filters (loops with tf > 0)
    int hold[NN_IO_MAX];   // the network's commands held between its evaluations
} ReachLayout;

typedef struct {
    const SimDef *def;
    ReachLayout lay;
    double par[RP_COUNT]; // parameter values where they are fixed
    long every;           // controller updates per network evaluation
    unsigned flown;       // loops the cascade flies under the network (bit 1 << Loop)
    bool net;             // a network flies (controller.type nn)
    const Net *nnet;
    bool smooth_net; // its layers curve (tanh, logistic): the box pass takes pieces
    int net_pieces;  // pieces of each input's range then
} ReachModel;

// what the box pass of an update decided, for the point pass to follow: the branches of the
// discontinuous pieces (the integrators' freeze) and the errors that go beside the
// mean-value form (network rounding, the freeze's jump)
typedef struct {
    signed char freeze[LOOP_COUNT]; // 0 integrates, 1 frozen, 2 either
    Iv jump[LOOP_COUNT];            // the freeze's possible jump of the integrator
    Iv net_err[NN_IO_MAX];          // the network command's rounding
    bool may_saturate;              // an actuator limit or the mixer may act
    bool rope_limit;                // the rope may be at a length limit
} ReachDecide;

// working memory of the network's pass (one per thread)
typedef struct {
    Dv a[NN_WIDTH_MAX], b[NN_WIDTH_MAX];
    double ea[NN_WIDTH_MAX], eb[NN_WIDTH_MAX];
    VerifyBounder *bounder; // part 1's bounds of the network over the box (NULL: none)
    double xlo[NN_IO_MAX], xhi[NN_IO_MAX], ylo[NN_IO_MAX], yhi[NN_IO_MAX];
} ReachNetWork;

// parameter k's field in p (the row of ReachParam it stands for)
double *reach_param(Params *p, ReachParam k);

// set up m for def (finished config) with the box's entries marked in boxed (one per
// ReachParam, true where the parameter ranges). Returns 0, or -1 with one line in err: a
// wiring the reachability cannot bound.
int reach_model_init(ReachModel *m, const SimDef *def, const bool boxed[RP_COUNT], char *err,
                     size_t errsz);

// one controller update at update number k on z (n entries, values and gradients over ng):
// the commands after the actuator limits into u (RU_COUNT: total thrust, torque, winch), the memory
// entries of zn (the others are not touched). box: this is the box pass, which fills d; otherwise
// the point pass, which follows d and adds its errors.
void reach_control(const ReachModel *m, long k, const Dv *z, Dv *u, Dv *zn, ReachDecide *d,
                   bool box, int ng, ReachNetWork *w);

// the plant's fixed part from z (parameters) and the commands u
void reach_fix(const ReachModel *m, const Dv *z, const Dv *u, int ng, PlantFix *f);

// tighten the values of the box pass fb (the commands and what follows from them) by the
// centred form: the point pass's value fc at the centre c plus the gradient over the box X
// times X - c (the mean-value theorem; interval arithmetic alone loses that T1 and T3 move
// against each other)
void reach_fix_centre(PlantFix *fb, const PlantFix *fc, const Iv *X, const double *c, int n);
