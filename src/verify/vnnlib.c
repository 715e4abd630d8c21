#include "vnnlib.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "verify.h"

typedef struct {
    char *buf;
    size_t size, len; // len: the whole text so far, also past size
} Text;

__attribute__((format(printf, 2, 3))) static void put(Text *t, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    size_t room = t->len < t->size ? t->size - t->len : 0;
    int n = vsnprintf(room ? t->buf + t->len : NULL, room, fmt, ap);
    va_end(ap);
    t->len += n > 0 ? (size_t)n : 0;
}

static double away(double v, double dir, int ulps) {
    for (int k = 0; k < ulps; k++) {
        v = nextafter(v, dir);
    }
    return v;
}

long verify_vnnlib(const NnSpec *spec, const VerifyProperty *p, const char *comment, char *buf,
                   size_t bufsz, char *err, size_t errsz) {
    for (int r = 0; r < p->nreq; r++) {
        if (isinf(p->req[r].lo) && isinf(p->req[r].hi)) {
            snprintf(err, errsz, "requirement %s in [-inf, inf] has no violation to state",
                     verify_output_name(spec, p->req[r].out));
            return -1;
        }
    }
    Text t = {buf, bufsz, 0};
    if (bufsz > 0) {
        buf[0] = '\0';
    }
    if (comment != NULL) {
        put(&t, "; %s\n", comment);
    }
    put(&t, "; quadtether verify-net property; X_i = (signal - input_offset) / input_scale,\n"
            "; command = output_offset + output_scale * Y_j; what follows is the violation\n");
    for (int i = 0; i < spec->nin; i++) {
        put(&t, "; X_%d: %s in [%.17g, %.17g]%s\n", i, verify_input_name(spec, i), p->lo[i],
            p->hi[i], p->boxed[i] ? "" : " (held)");
    }
    for (int r = 0; r < p->nreq; r++) {
        put(&t, "; Y_%d: %s in [%.17g, %.17g] required\n", p->req[r].out,
            verify_output_name(spec, p->req[r].out), p->req[r].lo, p->req[r].hi);
    }
    put(&t, "\n");
    for (int i = 0; i < spec->nin; i++) {
        put(&t, "(declare-const X_%d Real)\n", i);
    }
    put(&t, "\n");
    for (int j = 0; j < spec->nout; j++) {
        put(&t, "(declare-const Y_%d Real)\n", j);
    }
    put(&t, "\n; the input box\n");
    for (int i = 0; i < spec->nin; i++) {
        double a = verify_norm_input(spec, i, p->lo[i]), b = verify_norm_input(spec, i, p->hi[i]);
        double lo = fmin(a, b), hi = fmax(a, b);
        if (p->boxed[i]) {
            lo = away(lo, -INFINITY, 2);
            hi = away(hi, INFINITY, 2);
        }
        put(&t, "(assert (<= X_%d %.17g))\n(assert (>= X_%d %.17g))\n", i, hi, i, lo);
    }
    // the violation: one term per finite end of each requirement
    int nterm = 0;
    char terms[2 * VERIFY_REQ_MAX][80];
    for (int r = 0; r < p->nreq; r++) {
        int j = p->req[r].out;
        double off = spec->out_offset[j], sc = spec->out_scale[j];
        for (int end = 0; end < 2; end++) {
            double v = end ? p->req[r].hi : p->req[r].lo;
            if (isinf(v)) {
                continue;
            }
            // command < lo: Y < (lo - off) / sc when sc > 0, Y > it when sc < 0; and > hi
            bool below = (end == 0) == (sc > 0.0);
            double y = (v - off) / sc;
            y = away(y, below ? INFINITY : -INFINITY, 2);
            snprintf(terms[nterm++], sizeof terms[0], "(%s Y_%d %.17g)", below ? "<=" : ">=", j, y);
        }
    }
    put(&t, "\n; the violation: some command outside its requirement\n");
    if (nterm == 1) {
        put(&t, "(assert %s)\n", terms[0]);
    } else {
        put(&t, "(assert (or\n");
        for (int k = 0; k < nterm; k++) {
            put(&t, "    (and %s)\n", terms[k]);
        }
        put(&t, "))\n");
    }
    return (long)t.len;
}

long verify_instances_row(const char *onnx, const char *vnnlib, double timeout, char *buf,
                          size_t bufsz) {
    if (strpbrk(onnx, ",\n\r") != NULL || strpbrk(vnnlib, ",\n\r") != NULL) {
        return -1;
    }
    if (timeout == floor(timeout) && fabs(timeout) < 1e15) {
        return snprintf(buf, bufsz, "%s,%s,%.0f\n", onnx, vnnlib, timeout);
    }
    return snprintf(buf, bufsz, "%s,%s,%.17g\n", onnx, vnnlib, timeout);
}
