// The network controller: a Net (nn/net.h) reads measured signals and writes commands, and
// the PID cascade flies whatever the network does not output. The vocabularies of signals and
// outputs are tables, one row each. The controller can hand every loop back to the cascade
// and take them again while it flies (bumpless: the loops taking over start from zero).
#pragma once

#include <stdbool.h>

#include "control.h"
#include "nn/net.h"

// the signals a network can read: all measured (sensor noise and delay apply)
typedef enum {
    NN_SIG_XQ,
    NN_SIG_ZQ,
    NN_SIG_TH,
    NN_SIG_XQD,
    NN_SIG_ZQD,
    NN_SIG_THD,
    NN_SIG_L,
    NN_SIG_PHI,
    NN_SIG_LD,
    NN_SIG_PHID,
    NN_SIG_XREF,
    NN_SIG_ZREF,
    NN_SIG_LREF,
    NN_SIG_EX,
    NN_SIG_EZ,
    NN_SIG_EL,
    NN_SIG_Q,
    NN_SIG_SIN_TH,
    NN_SIG_COS_TH,
    NN_SIG_SIN_PHI,
    NN_SIG_COS_PHI,
    NN_SIG_COUNT
} NnSignal;

// what a network can command
typedef enum {
    NN_OUT_T1,
    NN_OUT_T2,
    NN_OUT_T3,
    NN_OUT_T4,
    NN_OUT_TTOT,
    NN_OUT_TAU,
    NN_OUT_THETA_REF,
    NN_OUT_UL,
    NN_OUT_COUNT
} NnOutput;

typedef struct {
    const char *unit;                // "m", "rad", "N", "" ...
    double (*get)(const CtrlIn *in); // its value at an update
} NnSignalInfo;

typedef struct {
    const char *unit;
    unsigned part; // the CASCADE_* value it gives
} NnOutputInfo;

extern const NnSignalInfo nn_signal_info[NN_SIG_COUNT];
extern const NnOutputInfo nn_output_info[NN_OUT_COUNT];

// the names of the two tables' rows, as controller.nn.inputs and .outputs spell them,
// NULL-terminated (the config's words)
extern const char *const nn_signal_names[NN_SIG_COUNT + 1];
extern const char *const nn_output_names[NN_OUT_COUNT + 1];

// the most signals a network may read, and outputs it may give
#define NN_IO_MAX 32

// how a network is wired into the controller; the Net belongs to the caller and must
// outlive every controller set up from this
typedef struct {
    const Net *net; // NULL: no network configured
    int nin, nout;
    unsigned char in[NN_IO_MAX]; // NnSignal of network input i
    double in_offset[NN_IO_MAX]; // network input i = (signal - offset) / scale
    double in_scale[NN_IO_MAX];
    unsigned char out[NN_IO_MAX]; // NnOutput of network output j
    double out_offset[NN_IO_MAX]; // command j = offset + scale * y_j
    double out_scale[NN_IO_MAX];
    double period; // seconds between evaluations; 0: every controller update
    bool external; // net NULL: the outputs come from nnctrl_give (a policy outside the core)
} NnSpec;

// check a set of outputs: no repeats, all four rotors or none, rotors alone or T_tot/tau
// alone, tau not with theta_ref. Returns 0 with the loops the cascade still flies in *flown
// (bit 1 << Loop), or -1 with one line in err.
int nn_outputs_check(const unsigned char *out, int n, unsigned *flown, char *err, size_t errsz);

typedef struct {
    const NnSpec *spec;
    Cascade cascade;       // flies the loops the network leaves, and every loop when handed back
    bool active;           // the network flies (false: the cascade flies it all)
    bool active0;          // ... at the start of the run
    long every;            // controller updates between evaluations
    long count;            // updates since the last evaluation
    unsigned flown;        // loops the cascade flies beside the network
    CascadeGiven given;    // the network's commands, held between evaluations
    double sig[NN_IO_MAX]; // the signals of the last evaluation
    double xin[NN_IO_MAX]; // the network inputs they gave
    double y[NN_IO_MAX];   // the raw network outputs
    double ext[NN_IO_MAX]; // the outputs given (nnctrl_give) when the spec is external
    double scratch[NN_SCRATCH_MAX];
} NnCtrl;

// set up n from spec (spec->net not NULL) with its network flying when active; every is
// controller updates per evaluation (>= 1)
void nnctrl_init(NnCtrl *n, const NnSpec *spec, const PidGains gains[LOOP_COUNT], bool active,
                 long every);

// the network inputs spec gives for what a controller sees: the signals into sig and the
// normalised inputs (signal - offset) / scale into xin (spec->nin of each). Pure.
void nnctrl_inputs(const NnSpec *spec, const CtrlIn *in, double *sig, double *xin);

// the raw outputs y (spec->nout of them) for the next evaluations of a controller whose spec
// is external, applied with the output offsets and scales as a network's; held until given
// again (the thread that steps n)
void nnctrl_give(NnCtrl *n, const double *y);

// the raw outputs y of an evaluation (spec->nout of them; y may be n->y) stored as the
// controller's own evaluation stores them: into n->y, and as the commands held in n->given
// until the next one (the batch evaluates many networks at once and hands each its row)
void nnctrl_store(NnCtrl *n, const double *y);

// the next update of n evaluates its outputs (its policy flies and an evaluation is due)
bool nnctrl_due(const NnCtrl *n);

extern const ControllerOps nnctrl_ops;
