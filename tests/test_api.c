// libquadtether's C API (src/api/qtapi.h): errors, stepping, a batch against single
// environments, configuring one environment of a batch apart. In every build (the sanitizer
// ones too, where the Python suite cannot load the library).
#include <math.h>
#include <string.h>

#include "api/qtapi.h"
#include "harness.h"

static const char *const outer[] = {
    "controller.nn.inputs=[e_x, xdot_q, phi, phidot]",
    "controller.nn.outputs=[theta_ref]",
    "controller.nn.period=0.01",
};

static void test_errors(void) {
    char err[512];
    const char *bad[] = {outer[0], outer[1], "model.frobnicate=1"};
    ENSURE(qt_env_new(QT_SOURCE_DIR "/config.yaml", NULL, bad, 3, err, sizeof err) == NULL);
    ENSURE(strstr(err, "model.frobnicate") != NULL);
    ENSURE(qt_env_new(QT_SOURCE_DIR "/config.yaml", NULL, NULL, 0, err, sizeof err) == NULL);
    ENSURE(strstr(err, "controller.nn.inputs") != NULL);
    ENSURE(qt_env_new(QT_SOURCE_DIR "/nope.yaml", NULL, outer, 3, err, sizeof err) == NULL);
    QtEnv *e = qt_env_new(QT_SOURCE_DIR "/config.yaml", "delivery", outer, 3, err, sizeof err);
    ENSURE(e != NULL);
    ENSURE(qt_env_nobs(e) == 4 && qt_env_nact(e) == 1 && qt_env_period_steps(e) == 10);
    double y = NAN;
    ENSURE(qt_env_step(e, &y, err, sizeof err) == QT_STEP_ERROR && strstr(err, "not finite"));
    const char *more[] = {"sim.duration=0.02"};
    ENSURE(qt_env_configure(e, more, 1, err, sizeof err) == 0);
    y = 0.0;
    ENSURE(qt_env_step(e, &y, err, sizeof err) == QT_STEP_OK);
    ENSURE(qt_env_step(e, &y, err, sizeof err) == QT_STEP_TRUNCATED);
    ENSURE(qt_env_step(e, &y, err, sizeof err) == QT_STEP_ERROR && strstr(err, "reset"));
    const char *worse[] = {"sim.dt=-1"};
    ENSURE(qt_env_configure(e, worse, 1, err, sizeof err) == -1 && strstr(err, "sim.dt"));
    qt_env_reset(e, 5);
    ENSURE(qt_env_step(e, &y, err, sizeof err) == QT_STEP_OK); // the old config stays
    qt_env_free(e);
}

// the campaign's distributions through the library: seeded, each item on its own stream,
// refusals in the campaign's words
static void test_vary_draw(void) {
    const char *items[] = {"model.m_p=uniform(2,3)", "initial.l=choice(1,2)",
                           "model.tension_iterations=int(5,7)"};
    double a[3], b[3], c[1];
    char err[256] = "";
    ENSURE(qt_vary_draw(items, 3, 42, a, err, sizeof err) == 0);
    ENSURE(qt_vary_draw(items, 3, 42, b, err, sizeof err) == 0);
    ENSURE(qt_vary_draw(items, 1, 42, c, err, sizeof err) == 0);
    ENSURE(memcmp(a, b, sizeof a) == 0 && c[0] == a[0]);
    ENSURE(a[0] >= 2.0 && a[0] < 3.0 && (a[1] == 1.0 || a[1] == 2.0));
    ENSURE(a[2] == 5.0 || a[2] == 6.0 || a[2] == 7.0);
    ENSURE(qt_vary_draw(items, 3, 43, b, err, sizeof err) == 0 && b[0] != a[0]);
    const char *bad[] = {"model.m_p=uniform(0,1)", "model.m_p=range(0,1)"};
    ENSURE(qt_vary_draw(bad, 2, 1, b, err, sizeof err) == -1);
    ENSURE_CONTAINS(err, "model.m_p=range(0,1): range(a,b) is the box falsify searches");
    ENSURE(qt_vary_draw(items, 17, 1, b, err, sizeof err) == -1);
}

static void test_batch_equals_single(void) {
    char err[512];
    QtBatch *b =
        qt_batch_new(QT_SOURCE_DIR "/config.yaml", "gust", outer, 3, 3, 2, err, sizeof err);
    QtEnv *e = qt_env_new(QT_SOURCE_DIR "/config.yaml", "gust", outer, 3, err, sizeof err);
    ENSURE(b != NULL && e != NULL);
    // environment 0 configured apart, then 2 compared with a single one
    const char *heavy[] = {"model.m_p=0.9"};
    ENSURE(qt_env_configure(qt_batch_env(b, 0), heavy, 1, err, sizeof err) == 0);
    uint64_t seeds[3] = {4, 5, 6};
    qt_batch_reset(b, NULL, seeds);
    qt_env_reset(e, 6);
    double Y[3] = {0.01, -0.02, 0.03}, s[3][10], one[10];
    int flags[3];
    for (int k = 0; k < 100; k++) {
        ENSURE(qt_batch_step(b, Y, flags, err, sizeof err) == 0);
        ENSURE(qt_env_step(e, &Y[2], err, sizeof err) == flags[2]);
    }
    qt_batch_get(b, QT_FIELD_STATE, &s[0][0]);
    qt_env_get(e, QT_FIELD_STATE, one);
    ENSURE(memcmp(s[2], one, sizeof one) == 0);
    ENSURE(memcmp(s[0], s[2], sizeof one) != 0);
    Y[1] = INFINITY;
    ENSURE(qt_batch_step(b, Y, flags, err, sizeof err) == -1 && strstr(err, "[1, 0]"));
    qt_batch_free(b);
    qt_env_free(e);
}

// 9 environments on 3 threads (a pack of the batch each, the last not full), airborne on the
// batch's vector path, each against a single environment with its seeds and actions through
// episodes that end (truncated at 1 s) and are reset by mask; one configured apart, heavier
// and ending in the middle of a step while the others go on
static void test_batch_threads_equal_single(void) {
    enum { N = 9 };
    char err[512];
    const char *sets[] = {outer[0], outer[1], outer[2], "sim.duration=1.0"};
    const char *cfg = QT_SOURCE_DIR "/config.yaml";
    QtBatch *b = qt_batch_new(cfg, NULL, sets, 4, N, 3, err, sizeof err);
    ENSURE(b != NULL);
    QtEnv *one[N];
    const char *heavy[] = {"model.m_p=0.9", "sim.duration=0.705"};
    ENSURE(qt_env_configure(qt_batch_env(b, 5), heavy, 2, err, sizeof err) == 0);
    uint64_t seeds[N];
    for (int i = 0; i < N; i++) {
        one[i] = qt_env_new(cfg, NULL, sets, 4, err, sizeof err);
        ENSURE(one[i] != NULL);
        seeds[i] = 10 + (uint64_t)i;
        qt_env_reset(one[i], seeds[i]);
    }
    ENSURE(qt_env_configure(one[5], heavy, 2, err, sizeof err) == 0);
    qt_env_reset(one[5], seeds[5]);
    qt_batch_reset(b, NULL, seeds);
    int ended = 0;
    for (int k = 0; k < 210; k++) {
        double Y[N];
        int flags[N];
        unsigned char mask[N];
        for (int i = 0; i < N; i++) {
            Y[i] = 0.06 * (double)((7 * k + 3 * i) % 11 - 5);
        }
        ENSURE(qt_batch_step(b, Y, flags, err, sizeof err) == 0);
        double got[N][64], want[64];
        int w = qt_field_width(one[0], QT_FIELD_PACKED);
        ENSURE(w <= 64);
        qt_batch_get(b, QT_FIELD_PACKED, &got[0][0]);
        for (int i = 0; i < N; i++) {
            ENSURE(qt_env_step(one[i], &Y[i], err, sizeof err) == flags[i]);
            qt_env_get(one[i], QT_FIELD_PACKED, want);
            ENSURE(memcmp(&got[0][0] + (size_t)i * (size_t)w, want, (size_t)w * sizeof *want) == 0);
            mask[i] = flags[i] != QT_STEP_OK;
            if (mask[i]) {
                seeds[i] += N;
                qt_env_reset(one[i], seeds[i]);
                ended++;
            }
        }
        qt_batch_reset(b, mask, seeds);
    }
    ENSURE(ended >= 2 * N);
    for (int i = 0; i < N; i++) {
        qt_env_free(one[i]);
    }
    qt_batch_free(b);
}

static const TestCase cases[] = {
    {"errors", test_errors},
    {"vary_draw", test_vary_draw},
    {"batch_equals_single", test_batch_equals_single},
    {"batch_threads_equal_single", test_batch_threads_equal_single},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
