// Shared pieces of the fuzz harnesses: the libFuzzer entry point and a private scratch folder
// for the files the loaders read (they take paths, not buffers).
#pragma once

#include <stddef.h>
#include <stdint.h>

// libFuzzer's entry point, defined once by each harness: run one input, return 0.
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

// write len bytes of data to the file name inside the scratch folder (made with mkdtemp on
// first use, removed at exit) and return its path in a static buffer per name slot (0..3).
// Aborts when the scratch folder cannot be written: that is the machine, not the input.
const char *fuzz_file(int slot, const char *name, const void *data, size_t len);

// the path of name inside the scratch folder, without writing it (slot as above).
const char *fuzz_path(int slot, const char *name);

// read the whole file at path into a new buffer (free() it), or NULL when it cannot be read.
char *fuzz_read(const char *path, size_t *len);

// print a line to stderr when FUZZ_VERBOSE is set (to see what each corpus file reaches).
void fuzz_note(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
