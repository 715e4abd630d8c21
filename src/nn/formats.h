// The readers behind load.h, one per format: bytes in memory into a new finalized Net.
#pragma once

#include <stdarg.h>
#include <stddef.h>

#include "load.h"

// the ONNX model in data[0..len) into a new finalized Net, filling info's producer, ir_version
// and opset; NULL with one line in err starting "name: ". Defined in onnx.c.
Net *nn_onnx_read(const char *name, const unsigned char *data, size_t len, NnFileInfo *info,
                  char *err, size_t errsz);

// the .nnet text in data[0..len) into a new finalized Net; NULL with one line in err starting
// "name:LINE: " where there is a line. Defined in nnet.c.
Net *nn_nnet_read(const char *name, const unsigned char *data, size_t len, char *err, size_t errsz);

// vsnprintf into err (when there is room), control characters replaced by '?' so the message
// stays one line; returns NULL so readers can `return nn_fail(...)`
__attribute__((format(printf, 3, 4))) void *nn_fail(char *err, size_t errsz, const char *fmt, ...);
