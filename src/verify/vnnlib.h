// A verify-net property (property.h) as VNN-COMP's tools read it: a VNN-LIB file over the ONNX
// file's raw inputs X_i and outputs Y_j, and a row of instances.csv. Pure string building.
//
// The box over signals becomes a box over X_i = (signal - offset) / scale (nnctrl_inputs'
// arithmetic; a boxed input widened by two ulps each way, a held one exact). The requirement
// offset + scale Y_j in [lo, hi] becomes its negation, which is what a VNN-LIB file states: the
// disjunction of Y_j <= t and Y_j >= t' for each finite end (the sides swapped where the scale
// is negative), each threshold moved two ulps so that the stated violation covers the true one
// (<= for <: a proof of the file proves the requirement, boundary included).
#pragma once

#include <stddef.h>

#include "property.h"

// the VNN-LIB text of p (over spec's wiring) into buf (bufsz bytes, NUL-terminated); comment
// (NULL for none) is written as a leading ';' line, e.g. the network's file name and SHA-256.
// Returns the length of the whole text as snprintf does (the text is cut when it is >= bufsz:
// call again with a larger buffer), or -1 with one line in err (a requirement open on both
// ends leaves no violation to state).
long verify_vnnlib(const NnSpec *spec, const VerifyProperty *p, const char *comment, char *buf,
                   size_t bufsz, char *err, size_t errsz);

// the instances.csv row "onnx,vnnlib,timeout\n" (timeout in seconds, as a whole number when it
// is one) into buf; returns the length as snprintf does, or -1 when a name holds a comma or a
// line break (the format has no quoting)
long verify_instances_row(const char *onnx, const char *vnnlib, double timeout, char *buf,
                          size_t bufsz);
