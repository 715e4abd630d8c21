// Fuzz target: saving gains in place. The input is a config file. When it loads, new kp, ki,
// kd values (picked from a hash of the input) are saved into it with cfg_save_gains; the saved
// file must load again, with exactly the saved gains and every other value as before. When
// the saver refuses, the file must be untouched. A file that does not load still goes
// through the saver, which must fail or succeed cleanly.
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config/config.h"
#include "core/types.h"
#include "fuzz_common.h"

// gains that are awkward to write back: long digits, exponents, zero, a subnormal
static const double pick[] = {
    0.0, 1.0, 0.1, 0.30000000000000004, 2.5e-7, 123456.789, 1e300, 1e-300, 7.0, 1e22, 0.35, 5e-324,
};
enum { NPICK = sizeof pick / sizeof pick[0] };

static uint64_t fnv1a(const uint8_t *data, size_t size) {
    uint64_t h = 1469598103934665603u;
    for (size_t i = 0; i < size; i++) {
        h = (h ^ data[i]) * 1099511628211u;
    }
    return h;
}

// the values a file gives, without what may differ between two reads of the same text
static void comparable(const Config *in, Config *out) {
    memcpy(out, in, sizeof *out);
    memset(out->path, 0, sizeof out->path);
    memset(out->scenario_path, 0, sizeof out->scenario_path);
    memset(out->inputs_path, 0, sizeof out->inputs_path);
    memset(out->origin, 0, sizeof out->origin);
    out->rows = NULL;
}

static void fail(const char *what, const char *err, const char *saved, size_t saved_len) {
    fprintf(stderr, "fuzz_saver: %s%s%s\n", what, err[0] ? ": " : "", err);
    if (saved != NULL) {
        fprintf(stderr, "--- the saved file (%zu bytes) ---\n%.*s\n---\n", saved_len,
                (int)saved_len, saved);
    }
    abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const char *path = fuzz_file(0, "config.yaml", data, size);
    static Config before, after, a, b; // large: kept off the stack
    char err[2048] = "";
    cfg_defaults(&before);
    int loads = cfg_load(&before, path, err, sizeof err) == 0;

    // the new gains: each term kept, scaled or replaced, by the input's hash
    PidGains gains[LOOP_COUNT];
    uint64_t h = fnv1a(data, size);
    for (int l = 0; l < LOOP_COUNT; l++) {
        gains[l] = before.sim.gains[l];
        for (int j = 0; j < PID_TERM_COUNT; j++) {
            unsigned r = (unsigned)(h & 15u);
            h = h >> 4 | h << 60;
            double v = pid_gain_get(&gains[l], (PidTerm)j);
            if (r < NPICK) {
                v = pick[r];
            } else if (r < 14) {
                v = v * 1.5 + 0.25;
            }
            *pid_gain(&gains[l], (PidTerm)j) = v;
        }
    }

    err[0] = '\0';
    int rc = cfg_save_gains(path, gains, err, sizeof err);
    fuzz_note("saver: %s, save %s%s", loads ? "loads" : "does not load", rc ? "refused: " : "done",
              rc ? err : "");
    size_t saved_len = 0;
    char *saved = fuzz_read(path, &saved_len);
    if (saved == NULL) {
        fail("the file is gone after saving", err, NULL, 0);
    }
    if (rc != 0) {
        // a refusal says why and leaves the file as it was
        if (rc != -1 || err[0] == '\0') {
            fail("the saver failed without a message", err, NULL, 0);
        }
        if (saved_len != size || memcmp(saved, data, size) != 0) {
            fail("the saver refused but changed the file", err, saved, saved_len);
        }
        free(saved);
        cfg_fini(&before);
        return 0;
    }
    if (!loads) {
        // nothing to compare with; the saver only had to survive it
        free(saved);
        cfg_fini(&before);
        return 0;
    }

    cfg_defaults(&after);
    if (cfg_load(&after, path, err, sizeof err) != 0) {
        fail("the saved file does not load", err, saved, saved_len);
    }
    for (int l = 0; l < LOOP_COUNT; l++) {
        for (int j = 0; j < PID_TERM_COUNT; j++) {
            double want = pid_gain_get(&gains[l], (PidTerm)j);
            double got = pid_gain_get(&after.sim.gains[l], (PidTerm)j);
            if (memcmp(&want, &got, sizeof want) != 0) {
                char what[160];
                snprintf(what, sizeof what, "controller.pid.%s.%s: saved %.17g, read back %.17g",
                         loop_names[l], pid_term_names[j], want, got);
                fail(what, "", saved, saved_len);
            }
        }
    }
    // every other value as before: put the saved gains into the first read and compare
    memcpy(before.sim.gains, gains, sizeof gains);
    comparable(&before, &a);
    comparable(&after, &b);
    if (memcmp(&a, &b, sizeof a) != 0) {
        const unsigned char *x = (const unsigned char *)&a, *y = (const unsigned char *)&b;
        size_t off = 0;
        while (x[off] == y[off]) {
            off++;
        }
        char what[160];
        snprintf(what, sizeof what, "a value other than a gain changed (Config byte %zu)", off);
        fail(what, "", saved, saved_len);
    }
    free(saved);
    cfg_fini(&before);
    cfg_fini(&after);
    return 0;
}
