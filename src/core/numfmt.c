#include "numfmt.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void numfmt_double(double v, char *buf, size_t n) {
    if (buf == NULL || n == 0) {
        return; // nowhere to write
    }
    int prec = 1;
    for (; prec <= 17; prec++) {
        snprintf(buf, n, "%.*g", prec, v);
        if (strtod(buf, NULL) == v) {
            break;
        }
    }
    // a whole part written out rather than an exponent: 1000, not 1e+03 (both read back)
    double a = fabs(v);
    if (strchr(buf, 'e') != NULL && a >= 1.0 && a < 1e17) {
        int digits = (int)floor(log10(a)) + 1;
        snprintf(buf, n, "%.*g", digits > prec ? digits : prec, v);
    }
    // keep it a number to a YAML reader: "1e-07" and "3" both read back as numbers
}
