#include "vary.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config.h"
#include "core/disturb.h"

// the stream of the drawn values: none of the run's own streams
#define VARY_STREAM 0x61737375726531ull

const char *const vary_kind_names[VARY_KIND_COUNT] = {
    [VARY_UNIFORM] = "uniform",       [VARY_NORMAL] = "normal", [VARY_LOGNORMAL] = "lognormal",
    [VARY_LOGUNIFORM] = "loguniform", [VARY_CHOICE] = "choice", [VARY_INT] = "int",
    [VARY_RANGE] = "range",
};

static int fail(char *err, size_t errsz, const char *text, const char *what) {
    snprintf(err, errsz, "%s: %s", text, what);
    return -1;
}

// the numbers between the parentheses of NAME(a, b, ...) into d; what is wrong, or NULL
static const char *numbers(const char *p, VaryDist *d) {
    for (;;) {
        if (d->np == VARY_CHOICES_MAX) {
            return "too many values (at most 32)";
        }
        char *end;
        errno = 0;
        double x = strtod(p, &end);
        if (end == p || !isfinite(x) || errno == ERANGE) {
            return "expected a number inside the parentheses";
        }
        d->p[d->np++] = x;
        while (*end == ' ') {
            end++;
        }
        if (*end == ',') {
            p = end + 1;
            continue;
        }
        if (*end == ')' && end[1] == '\0') {
            return NULL;
        }
        return "expected ',' or ')' after a number";
    }
}

// what is wrong with the numbers of d for its kind, or NULL
static const char *check(const VaryDist *d) {
    int np = d->np;
    double a = d->p[0], b = np > 1 ? d->p[1] : 0.0;
    switch (d->kind) {
    case VARY_CHOICE:
        return NULL;
    case VARY_NORMAL:
    case VARY_LOGNORMAL:
        if (np != 2) {
            return "expected two numbers (mu, sigma)";
        }
        return b >= 0.0 ? NULL : "sigma must be >= 0";
    case VARY_INT:
        if (np != 2 || a != floor(a) || b != floor(b) || fabs(a) > 1e15 || fabs(b) > 1e15) {
            return "expected two whole numbers (a, b)";
        }
        break;
    case VARY_LOGUNIFORM:
        if (np == 2 && !(a > 0.0)) {
            return "loguniform needs 0 < a";
        }
        // fall through
    default:
        if (np != 2) {
            return "expected two numbers (a, b)";
        }
        break;
    }
    return a > b ? "a range with a > b" : NULL;
}

int vary_parse(const char *text, Vary *v, bool sampled, char *err, size_t errsz) {
    memset(v, 0, sizeof *v);
    size_t tl = strlen(text);
    if (tl >= sizeof v->text) {
        return fail(err, errsz, text, "too long (at most 255 characters)");
    }
    memcpy(v->text, text, tl + 1);
    const char *eq = strchr(text, '=');
    if (eq == NULL || eq == text) {
        return fail(err, errsz, text, "expected KEY=DIST, e.g. model.m_p=uniform(0.3,0.7)");
    }
    size_t kl = (size_t)(eq - text);
    if (kl >= sizeof v->key) {
        return fail(err, errsz, text, "key too long");
    }
    memcpy(v->key, text, kl);
    v->key[kl] = '\0';
    if (!cfg_key_numeric(v->key)) {
        char what[VARY_KEY_MAX + 80];
        snprintf(what, sizeof what, "%s: not a numeric key of the config", v->key);
        return fail(err, errsz, text, what);
    }
    // NAME(a, b, ...)
    const char *d = eq + 1, *open = strchr(d, '(');
    size_t len = strlen(d);
    if (open != NULL && strchr(open, ')') == NULL) {
        // what a comma of a YAML flow list [a, b] does to an item it does not quote
        return fail(err, errsz, text,
                    "no ')': in a [flow, list] quote each item (\"KEY=uniform(a,b)\"), as a "
                    "comma there ends the item");
    }
    if (open == NULL || len < 2 || d[len - 1] != ')') {
        return fail(err, errsz, text,
                    "expected a distribution: uniform(a,b), normal(mu,sigma), "
                    "lognormal(mu,sigma), loguniform(a,b), choice(a,b,...), int(a,b) or "
                    "range(a,b)");
    }
    int kind = -1;
    for (int k = 0; k < VARY_KIND_COUNT; k++) {
        if (strlen(vary_kind_names[k]) == (size_t)(open - d) &&
            strncmp(d, vary_kind_names[k], (size_t)(open - d)) == 0) {
            kind = k;
        }
    }
    if (kind < 0) {
        return fail(err, errsz, text,
                    "unknown distribution (uniform, normal, lognormal, loguniform, choice, int, "
                    "range)");
    }
    v->dist.kind = (VaryKind)kind;
    const char *what = numbers(open + 1, &v->dist);
    what = what ? what : check(&v->dist);
    if (what == NULL && sampled && v->dist.kind == VARY_RANGE) {
        what = "range(a,b) is the box falsify searches; sample uniform(a,b)";
    }
    return what ? fail(err, errsz, text, what) : 0;
}

double vary_draw(const VaryDist *d, uint64_t seed, int j) {
    Rng r;
    rng_seed(&r, seed, VARY_STREAM + (uint64_t)j);
    const double *p = d->p;
    switch (d->kind) {
    case VARY_UNIFORM:
    case VARY_RANGE:
        return p[0] + (p[1] - p[0]) * rng_uniform(&r);
    case VARY_NORMAL:
        return p[0] + p[1] * rng_gauss(&r);
    case VARY_LOGNORMAL:
        return exp(p[0] + p[1] * rng_gauss(&r));
    case VARY_LOGUNIFORM: {
        double la = log(p[0]), lb = log(p[1]), x = exp(la + (lb - la) * rng_uniform(&r));
        return x < p[0] ? p[0] : x > p[1] ? p[1] : x; // in [a, b] despite the rounding
    }
    case VARY_CHOICE: {
        int k = (int)(rng_uniform(&r) * d->np);
        return p[k < d->np ? k : d->np - 1];
    }
    case VARY_INT: {
        double n = p[1] - p[0] + 1.0, k = floor(rng_uniform(&r) * n);
        return p[0] + (k < n ? k : n - 1.0);
    }
    case VARY_KIND_COUNT:
        break;
    }
    return NAN;
}

void vary_sample(const Vary *vary, int n, uint64_t seed, double *values) {
    for (int j = 0; j < n; j++) {
        values[j] = vary_draw(&vary[j].dist, seed, j);
    }
}
