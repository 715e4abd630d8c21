// Fuzz target: the open-loop command CSV reader. The input is the file; a file that loads
// must hold rows the simulation can use (finite, starting at or before 0, never decreasing).
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>

#include "config/inputs.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const char *path = fuzz_file(0, "inputs.csv", data, size);
    InputRow *rows = NULL;
    size_t n = 0;
    char err[2048] = "";
    int rc = inputs_load(path, &rows, &n, err, sizeof err);
    fuzz_note("inputs: %s%s", rc ? "refused: " : "loaded", rc ? err : "");
    if (rc != 0) {
        if (rc != -1 || err[0] == '\0' || rows != NULL) {
            fprintf(stderr, "fuzz_inputs: rc %d, rows %p, message '%s'\n", rc, (void *)rows, err);
            abort();
        }
        return 0;
    }
    if (rows == NULL || n == 0 || !(rows[0].t <= 0.0)) {
        fprintf(stderr, "fuzz_inputs: loaded %zu rows, the first at t=%g\n", n,
                rows ? rows[0].t : NAN);
        abort();
    }
    for (size_t i = 0; i < n; i++) {
        bool ok = isfinite(rows[i].t) && (i == 0 || rows[i].t >= rows[i - 1].t);
        for (int k = 0; k < IN_COUNT; k++) {
            ok = ok && isfinite(rows[i].u.u[k]);
        }
        if (!ok) {
            fprintf(stderr, "fuzz_inputs: row %zu of %zu is not finite or goes back in time\n", i,
                    n);
            abort();
        }
    }
    fuzz_note("inputs: %zu rows", n);
    free(rows);
    return 0;
}
