// A one-step property of a network controller: a box over the signals the network reads (the
// controller.nn.inputs vocabulary, before the input normalisation), the signals not boxed held
// at a value, and requirements on the commands it gives (the outputs after output_offset and
// output_scale, named as controller.nn.outputs names them). Parsed from the command line's
// words by verify-net and export; pure (no files).
#pragma once

#include <stdbool.h>
#include <stddef.h>

#include "core/nnctrl.h"

// the most requirements one property holds
#define VERIFY_REQ_MAX 64

typedef struct {
    int out;       // the network output (index into spec->out) the requirement is on
    double lo, hi; // the command must lie in [lo, hi] (either may be infinite)
} VerifyReq;

typedef struct {
    int nin;               // the network's inputs (spec->nin)
    double lo[NN_IO_MAX];  // signal of input i ranges over [lo, hi] ...
    double hi[NN_IO_MAX];  // ... (lo == hi where it is held)
    bool boxed[NN_IO_MAX]; // given by --box (false: by --at)
    int nreq;              // requirements, in the order given
    VerifyReq req[VERIFY_REQ_MAX];
} VerifyProperty;

// the property's words: --box SIGNAL=[a,b], --at SIGNAL=v, --require OUTPUT in [lo,hi] (as
// given, one text each)
typedef struct {
    const char *box[NN_IO_MAX];
    int nbox;
    const char *at[NN_IO_MAX];
    int nat;
    const char *req[VERIFY_REQ_MAX];
    int nreq;
} VerifyWords;

// parse w against the network wiring spec into p. Every input must be boxed or held, exactly
// once; at least one requirement. Returns 0, or -1 with one line in err naming the option and
// its text, e.g.
//   "--box 'foo=[0,1]': no input signal 'foo' (the network reads e_x, e_z, ...)"
//   "--box 'theta=[0.3,0.1]': a > b"
//   "--require 'T9 in [0,1]': no output 'T9' (the network gives T1, T2, ...)"
//   "input 'phi' is neither boxed (--box) nor held (--at)"
int verify_property_parse(const NnSpec *spec, const VerifyWords *w, VerifyProperty *p, char *err,
                          size_t errsz);

// the name of network input i (its signal) and of network output j (its command)
const char *verify_input_name(const NnSpec *spec, int i);
const char *verify_output_name(const NnSpec *spec, int j);
