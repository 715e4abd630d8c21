// The open-loop command file: CSV with the header t,T1,T2,T3,T4,u_l.
#pragma once

#include <stddef.h>

#include "core/control.h"

// read path into a new array *rows of *n rows (free() it). Times start at 0 and never
// decrease; every row has six finite numbers. Returns 0, or -1 with "FILE:LINE: what"
// in err.
int inputs_load(const char *path, InputRow **rows, size_t *n, char *err, size_t errsz);
