// Network files: ONNX (through protobuf-c, from the onnx.proto Debian ships) and the .nnet
// text format of sisl/NNet, read into a Net (net.h), with the SHA-256 of the file's bytes.
#pragma once

#include <stddef.h>
#include <stdio.h>

#include "net.h"

typedef enum { NN_FORMAT_ONNX, NN_FORMAT_NNET, NN_FORMAT_COUNT } NnFormat;

// "onnx", "nnet" (inline: a build without the loaders still names a format)
static inline const char *nn_format_name(NnFormat f) {
    return f == NN_FORMAT_ONNX ? "onnx" : f == NN_FORMAT_NNET ? "nnet" : "?";
}

// what the file was, beside the network it holds
typedef struct {
    NnFormat format;
    char sha256[65];   // lowercase hex of the SHA-256 of the file's bytes
    char producer[64]; // ONNX producer_name and version ("" when none)
    long ir_version;   // ONNX IR version (0 for .nnet)
    long opset;        // ONNX default-domain opset (0 for .nnet)
} NnFileInfo;

// read the network in the file at path (the format from its extension: .onnx or .nnet) into a
// new finalized Net (free with nn_free). Returns NULL with one line in err naming the file
// (and its line, node or tensor where there is one), e.g.
//   "policy.onnx: node 'Softmax_3' (Softmax): operator not supported (supported: ...)"
//   "policy.nnet:7: expected 5 numbers, got 4"
Net *nn_load(const char *path, NnFileInfo *info, char *err, size_t errsz);

// the same from bytes already in memory; name is used in messages and for the format
Net *nn_load_bytes(const char *name, const unsigned char *data, size_t len, NnFileInfo *info,
                   char *err, size_t errsz);

// the lowercase hex SHA-256 of len bytes at data into hex[65] (also for a session's embedded
// config texts, src/session)
void nn_sha256_hex(const void *data, size_t len, char hex[65]);

// the .nnet text (sisl/NNet, as nnet.c reads it) of net into f: net must be dense layers with
// a ReLU after each but the last, the last linear (the only networks the format holds). The
// normalisation lines say none (input bounds +-FLT_MAX, means 0, ranges 1), so the file computes
// what net computes. A float32 value (every ONNX float tensor) is written with %.9g, which reads
// back to the same float32; any other double with %.17g, which reads back to the same double.
// f NULL: only the check. Returns 0, or -1 with one line in err saying why net cannot be
// written (naming the layer). Defined in nnet.c.
int nn_nnet_write(const Net *net, FILE *f, char *err, size_t errsz);

// true when this build reads ONNX files (built with protobuf-c and onnx.proto)
int nn_have_onnx(void);
