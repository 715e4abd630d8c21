#include "property.h"

#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *verify_input_name(const NnSpec *spec, int i) {
    return nn_signal_names[spec->in[i]];
}

const char *verify_output_name(const NnSpec *spec, int j) {
    return nn_output_names[spec->out[j]];
}

__attribute__((format(printf, 3, 4))) static int fail(char *err, size_t errsz, const char *fmt,
                                                      ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errsz, fmt, ap);
    va_end(ap);
    return -1;
}

static const char *skip_space(const char *s) {
    while (isspace((unsigned char)*s)) {
        s++;
    }
    return s;
}

// the name at the start of s (letters, digits, '_') into name; s past it
static const char *take_name(const char *s, char *name, size_t n) {
    s = skip_space(s);
    size_t k = 0;
    while ((isalnum((unsigned char)*s) || *s == '_') && k + 1 < n) {
        name[k++] = *s++;
    }
    name[k] = '\0';
    return skip_space(s);
}

// a number at s (strtod's: "inf" and "-inf" too), s past it; NULL when there is none
static const char *take_number(const char *s, double *v) {
    char *end;
    s = skip_space(s);
    *v = strtod(s, &end);
    return end == s || isnan(*v) ? NULL : skip_space(end);
}

// "[a,b]" at s, then the end of the text: 0, or -1 with the reason in why
static int take_range(const char *s, double *a, double *b, const char **why) {
    s = skip_space(s);
    if (*s++ != '[' || (s = take_number(s, a)) == NULL || *s++ != ',' ||
        (s = take_number(s, b)) == NULL || *s++ != ']' || *skip_space(s) != '\0') {
        *why = "expected [a,b] with two numbers";
        return -1;
    }
    if (*a > *b) {
        *why = "a > b";
        return -1;
    }
    return 0;
}

// the names of the network's inputs or outputs, comma separated
static void list_names(const NnSpec *spec, bool inputs, char *buf, size_t n) {
    size_t k = 0;
    buf[0] = '\0';
    int count = inputs ? spec->nin : spec->nout;
    for (int i = 0; i < count && k < n; i++) {
        const char *nm = inputs ? verify_input_name(spec, i) : verify_output_name(spec, i);
        int w = snprintf(buf + k, n - k, "%s%s", i ? ", " : "", nm);
        k += w > 0 ? (size_t)w : 0;
    }
}

static int find_input(const NnSpec *spec, const char *opt, const char *text, const char *name,
                      char *err, size_t errsz) {
    for (int i = 0; i < spec->nin; i++) {
        if (strcmp(verify_input_name(spec, i), name) == 0) {
            return i;
        }
    }
    char names[600];
    list_names(spec, true, names, sizeof names);
    bool known = false;
    for (int s = 0; s < NN_SIG_COUNT; s++) {
        known = known || strcmp(nn_signal_names[s], name) == 0;
    }
    fail(err, errsz, "%s '%s': %s '%s' (the network reads %s)", opt, text,
         known ? "the network does not read" : "no input signal", name, names);
    return -1;
}

static int find_output(const NnSpec *spec, const char *text, const char *name, char *err,
                       size_t errsz) {
    for (int j = 0; j < spec->nout; j++) {
        if (strcmp(verify_output_name(spec, j), name) == 0) {
            return j;
        }
    }
    char names[400];
    list_names(spec, false, names, sizeof names);
    bool known = false;
    for (int o = 0; o < NN_OUT_COUNT; o++) {
        known = known || strcmp(nn_output_names[o], name) == 0;
    }
    fail(err, errsz, "--require '%s': %s '%s' (the network gives %s)", text,
         known ? "the network does not give" : "no output", name, names);
    return -1;
}

int verify_property_parse(const NnSpec *spec, const VerifyWords *w, VerifyProperty *p, char *err,
                          size_t errsz) {
    memset(p, 0, sizeof *p);
    p->nin = spec->nin;
    bool given[NN_IO_MAX] = {false};
    char name[64];
    const char *why = NULL;
    for (int k = 0; k < w->nbox + w->nat; k++) {
        bool box = k < w->nbox;
        const char *opt = box ? "--box" : "--at";
        const char *text = box ? w->box[k] : w->at[k - w->nbox];
        const char *s = take_name(text, name, sizeof name);
        if (name[0] == '\0' || *s++ != '=') {
            return fail(err, errsz, "%s '%s': expected %s", opt, text,
                        box ? "SIGNAL=[a,b]" : "SIGNAL=VALUE");
        }
        int i = find_input(spec, opt, text, name, err, errsz);
        if (i < 0) {
            return -1;
        }
        if (given[i]) {
            return fail(err, errsz, "%s '%s': input '%s' is given twice", opt, text, name);
        }
        double a, b;
        if (box) {
            if (take_range(s, &a, &b, &why) != 0) {
                return fail(err, errsz, "%s '%s': %s", opt, text, why);
            }
        } else {
            s = take_number(s, &a);
            if (s == NULL || *s != '\0') {
                return fail(err, errsz, "%s '%s': expected SIGNAL=VALUE with a number", opt, text);
            }
            b = a;
        }
        if (!isfinite(a) || !isfinite(b)) {
            return fail(err, errsz, "%s '%s': the values must be finite", opt, text);
        }
        given[i] = true;
        p->lo[i] = a;
        p->hi[i] = b;
        p->boxed[i] = box;
    }
    for (int i = 0; i < spec->nin; i++) {
        if (!given[i]) {
            return fail(err, errsz, "input '%s' is neither boxed (--box) nor held (--at)",
                        verify_input_name(spec, i));
        }
    }
    if (w->nreq == 0) {
        return fail(err, errsz, "give a requirement: --require OUTPUT in [lo,hi]");
    }
    if (w->nreq > VERIFY_REQ_MAX) {
        return fail(err, errsz, "at most %d requirements", VERIFY_REQ_MAX);
    }
    for (int k = 0; k < w->nreq; k++) {
        const char *text = w->req[k];
        const char *s = take_name(text, name, sizeof name);
        if (name[0] == '\0' || strncmp(s, "in", 2) != 0 || isalnum((unsigned char)s[2])) {
            return fail(err, errsz, "--require '%s': expected OUTPUT in [lo,hi]", text);
        }
        int j = find_output(spec, text, name, err, errsz);
        if (j < 0) {
            return -1;
        }
        double a, b;
        if (take_range(s + 2, &a, &b, &why) != 0) {
            return fail(err, errsz, "--require '%s': %s", text, why);
        }
        if (a == INFINITY || b == -INFINITY) {
            return fail(err, errsz, "--require '%s': no command lies in it", text);
        }
        p->req[p->nreq++] = (VerifyReq){.out = j, .lo = a, .hi = b};
    }
    return 0;
}
