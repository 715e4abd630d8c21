// Numbers as text that reads back exactly: for the config writer, its messages and the
// dashboard. libc only.
#pragma once

#include <stddef.h>

// the shortest text of v that reads back as the same double, with a whole part written out
// rather than an exponent (1000, not 1e+03); into buf of n bytes (nothing when n is 0)
void numfmt_double(double v, char *buf, size_t n);
