// A tiny test harness: one executable per suite, a table of cases, checks that print both
// sides with file:line, a name filter (argv[1], a substring), exit 77 when everything skipped.
//
//   static void test_hover(void) { ENSURE_NEAR(q, 4.905, 1e-12); }
//   static const TestCase cases[] = {{"hover", test_hover}, {0}};
//   int main(int argc, char **argv) { return harness_main(argc, argv, cases); }
#pragma once

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    const char *name;
    void (*fn)(void);
} TestCase;

static int h_failed;  // the current case failed
static int h_skipped; // the current case skipped

static void h_report(const char *file, int line, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void h_report(const char *file, int line, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "  %s:%d: ", file, line);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    h_failed = 1;
}

// a check that stops the case when it fails
#define ENSURE(cond)                                                                               \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            h_report(__FILE__, __LINE__, "ENSURE(%s) failed", #cond);                              \
            return;                                                                                \
        }                                                                                          \
    } while (0)

// |a - b| <= tol, printing both values; NaN always fails
#define ENSURE_NEAR(a, b, tol)                                                                     \
    do {                                                                                           \
        double h_a = (a), h_b = (b), h_t = (tol);                                                  \
        if (!(fabs(h_a - h_b) <= h_t)) {                                                           \
            h_report(__FILE__, __LINE__, "%s = %.17g, %s = %.17g, |diff| = %.3g > %.3g", #a, h_a,  \
                     #b, h_b, fabs(h_a - h_b), h_t);                                               \
            return;                                                                                \
        }                                                                                          \
    } while (0)

// a < b with both printed
#define ENSURE_LT(a, b)                                                                            \
    do {                                                                                           \
        double h_a = (a), h_b = (b);                                                               \
        if (!(h_a < h_b)) {                                                                        \
            h_report(__FILE__, __LINE__, "expected %s < %s: %.17g vs %.17g", #a, #b, h_a, h_b);    \
            return;                                                                                \
        }                                                                                          \
    } while (0)

// two strings equal
#define ENSURE_STR(a, b)                                                                           \
    do {                                                                                           \
        const char *h_a = (a), *h_b = (b);                                                         \
        if (h_a == NULL || h_b == NULL || strcmp(h_a, h_b) != 0) {                                 \
            h_report(__FILE__, __LINE__, "%s = \"%s\", %s = \"%s\"", #a, h_a ? h_a : "(null)", #b, \
                     h_b ? h_b : "(null)");                                                        \
            return;                                                                                \
        }                                                                                          \
    } while (0)

// h contains needle
#define ENSURE_CONTAINS(h, needle)                                                                 \
    do {                                                                                           \
        const char *h_h = (h), *h_n = (needle);                                                    \
        if (h_h == NULL || strstr(h_h, h_n) == NULL) {                                             \
            h_report(__FILE__, __LINE__, "%s = \"%s\" does not contain \"%s\"", #h,                \
                     h_h ? h_h : "(null)", h_n);                                                   \
            return;                                                                                \
        }                                                                                          \
    } while (0)

// give up on the current case without failing (exit 77 if every case skips)
#define SKIP(...)                                                                                  \
    do {                                                                                           \
        fprintf(stderr, "  skip: ");                                                               \
        fprintf(stderr, __VA_ARGS__);                                                              \
        fputc('\n', stderr);                                                                       \
        h_skipped = 1;                                                                             \
        return;                                                                                    \
    } while (0)

// a fresh empty folder under the system's temporary folder, named for tag
static inline void harness_temp_dir(char *buf, size_t n, const char *tag) {
    const char *base = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";
    snprintf(buf, n, "%s/qt-%s-XXXXXX", base, tag);
    if (mkdtemp(buf) == NULL) {
        perror("mkdtemp");
        exit(1);
    }
}

// remove a folder made by harness_temp_dir, with everything in it
static inline void harness_remove_tree(const char *path) {
    char cmd[4600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", path);
    if (system(cmd) != 0) {
        fprintf(stderr, "  could not remove %s\n", path);
    }
}

// the whole of a file, NUL-terminated, its length in *len (free() it); NULL when unreadable
static inline char *harness_slurp(const char *path, size_t *len) {
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        return NULL;
    }
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = n >= 0 ? malloc((size_t)n + 1) : NULL;
    if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        buf = NULL;
    }
    if (buf) {
        buf[n] = '\0';
        *len = (size_t)n;
    }
    fclose(f);
    return buf;
}

static int harness_main(int argc, char **argv, const TestCase *cases) {
    const char *filter = argc > 1 ? argv[1] : NULL;
    int passed = 0, failed = 0, skipped = 0;
    for (const TestCase *c = cases; c->name; c++) {
        if (filter && strstr(c->name, filter) == NULL) {
            continue;
        }
        h_failed = h_skipped = 0;
        c->fn();
        if (h_failed) {
            failed++;
            fprintf(stderr, "FAIL %s\n", c->name);
        } else if (h_skipped) {
            skipped++;
            fprintf(stderr, "skip %s\n", c->name);
        } else {
            passed++;
            fprintf(stderr, "ok   %s\n", c->name);
        }
    }
    fprintf(stderr, "%d passed, %d failed, %d skipped\n", passed, failed, skipped);
    if (failed) {
        return 1;
    }
    return passed == 0 && skipped > 0 ? 77 : 0;
}
