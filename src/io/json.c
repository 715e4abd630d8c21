#include "json.h"

#include <math.h>

void io_json_num(FILE *f, int digits, double v) {
    if (isfinite(v)) {
        fprintf(f, "%.*g", digits, v);
    } else {
        fputs("null", f);
    }
}
