// Numbers in the JSON a command writes (the run summary, a campaign's summary.json): JSON has
// neither NaN nor infinity, so a value that is not finite is written null. libc only.
#pragma once

#include <stdio.h>

#define IO_JSON_EXACT 17 // significant digits that read back as the same double

// v onto f as a JSON number of at most digits significant digits ("%.*g"), or null
void io_json_num(FILE *f, int digits, double v);
