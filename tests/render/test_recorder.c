// Live recording: a simulation thread offers snapshots at every step while the render thread
// draws and the PNG workers write. With a stand-in drawer (no GL), so that ThreadSanitizer
// sees only our threads; and once with the real OSMesa renderer. Skips (77) only when the
// GL case is all that ran and no OSMesa context can be made.
#include <dirent.h>
#include <pthread.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "../harness.h"
#include "config/config.h"
#include "render/frames.h"
#include "render/gl_context.h"
#include "render/pngio.h"
#include "render/recorder.h"
#include "render/renderer.h"
#include "app/scenecfg.h"
#include "render/scene.h"
#include "sim/capture.h"

#ifndef QT_SOURCE_DIR
#error "QT_SOURCE_DIR must point at the source tree"
#endif

// ThreadSanitizer cannot see inside Mesa (not instrumented); the GL case is left to the
// normal and AddressSanitizer builds there, and QT_TEST_NO_GL=1 skips it anywhere
#if defined(__SANITIZE_THREAD__)
#define UNDER_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define UNDER_TSAN 1
#endif
#endif
#ifndef UNDER_TSAN
#define UNDER_TSAN 0
#endif

static void sleep_us(long us) {
    struct timespec ts = {.tv_sec = us / 1000000, .tv_nsec = (us % 1000000) * 1000};
    nanosleep(&ts, NULL);
}

static int count_pngs(const char *dir) {
    DIR *d = opendir(dir);
    int n = 0;
    struct dirent *e;
    while (d && (e = readdir(d)) != NULL) {
        n += strstr(e->d_name, ".png") != NULL && strstr(e->d_name, ".tmp") == NULL;
    }
    if (d) {
        closedir(d);
    }
    return n;
}

static void small_config(Config *cfg, const char *out, double fps) {
    cfg_defaults(cfg);
    cfg->render.width = 64;
    cfg->render.height = 48;
    cfg->render.fps = fps;
    snprintf(cfg->render.out_dir, sizeof cfg->render.out_dir, "%s", out);
}

// the scene description the app makes of cfg (the recorder copies it)
static const SceneDesc *desc_of(const Config *cfg) {
    static SceneDesc desc;
    desc = scenecfg_desc(cfg);
    return &desc;
}

// --- a stand-in drawer: the frame's time as pixels, held back until released ----------------

typedef struct {
    pthread_mutex_t lock;
    pthread_cond_t cond;
    bool hold; // the first draw waits while this is set
    int drawn; // frames drawn
    int w, h;
} Fake;

static void *fake_open(void *arg, const RenderSettings *rs, const SceneDesc *desc, char *err,
                       size_t errsz) {
    (void)desc;
    (void)err;
    (void)errsz;
    Fake *f = arg;
    f->w = rs->width;
    f->h = rs->height;
    return f;
}

static int fake_draw(void *self, const void *frame, unsigned char *rgba, char *err, size_t errsz) {
    (void)err;
    (void)errsz;
    Fake *f = self;
    const SceneFrame *sf = frame;
    pthread_mutex_lock(&f->lock);
    while (f->hold) {
        pthread_cond_wait(&f->cond, &f->lock);
    }
    f->drawn++;
    pthread_mutex_unlock(&f->lock);
    // the frame's time in hundredths, in every pixel's red channel
    unsigned v = (unsigned)(sf->t * 100.0 + 0.5);
    for (int i = 0; i < f->w * f->h; i++) {
        rgba[4 * i] = (unsigned char)(v & 0xFF);
        rgba[4 * i + 1] = (unsigned char)(v >> 8);
        rgba[4 * i + 2] = 7;
        rgba[4 * i + 3] = 255;
    }
    return 0;
}

static void fake_close(void *self) {
    (void)self;
}

static const RecorderDrawer fake_drawer = {fake_open, fake_draw, fake_close};

// offer sim's current state as the simulation thread does: a snapshot of it
static RecPush push_sim(Recorder *rec, const Sim *sim) {
    static _Thread_local Snapshot snap;
    snap_capture(&snap, sim, NULL);
    return recorder_push(rec, &snap);
}

// --- the simulation thread -----------------------------------------------------------------------

typedef struct {
    Recorder *rec;
    const Config *cfg;
    long steps;
    long queued, dropped, failed, due;
} SimThread;

static void *sim_main(void *arg) {
    SimThread *st = arg;
    Sim *sim = malloc(sizeof *sim);
    if (sim == NULL || sim_init(sim, &st->cfg->sim) != 0) {
        free(sim);
        return NULL;
    }
    for (long k = 0; k <= st->steps; k++) {
        if (k > 0 && sim_step(sim) != SIM_OK) {
            break;
        }
        switch (push_sim(st->rec, sim)) {
        case REC_QUEUED:
            st->queued++;
            st->due++;
            break;
        case REC_DROPPED:
            st->dropped++;
            st->due++;
            break;
        case REC_FAILED:
            st->failed++;
            st->due++;
            break;
        case REC_NOT_DUE:
            break;
        }
    }
    free(sim);
    return NULL;
}

static void test_queue_drops_when_full(void) {
    char dir[512];
    harness_temp_dir(dir, sizeof dir, "rec-queue");
    Config cfg;
    small_config(&cfg, dir, 100.0);
    Fake fake = {.hold = true};
    pthread_mutex_init(&fake.lock, NULL);
    pthread_cond_init(&fake.cond, NULL);
    char err[1024];
    Recorder *rec =
        recorder_create_with(&cfg.render, desc_of(&cfg), &fake_drawer, &fake, err, sizeof err);
    if (rec == NULL) {
        fprintf(stderr, "  %s\n", err);
    }
    ENSURE(rec != NULL);
    ENSURE(recorder_first_frame(rec) == 0);

    // 1 s at 1 kHz offered at every step: 101 frames due at 100 frames/s, the drawer held
    SimThread st = {.rec = rec, .cfg = &cfg, .steps = 1000};
    pthread_t t;
    ENSURE(pthread_create(&t, NULL, sim_main, &st) == 0);
    long written = -1, dropped = -1;
    for (int i = 0; i < 50; i++) {
        recorder_stats(rec, &written, &dropped); // from another thread, while it runs
        ENSURE(written == 0);
    }
    pthread_join(t, NULL);
    ENSURE(st.due == 101);
    // the queue holds 8 frames (the first being drawn); the rest were dropped, never blocking
    ENSURE(st.queued == 8);
    ENSURE(st.dropped == 93);
    ENSURE(st.failed == 0);
    recorder_stats(rec, &written, &dropped);
    ENSURE(dropped == 93);

    pthread_mutex_lock(&fake.lock);
    fake.hold = false;
    pthread_cond_broadcast(&fake.cond);
    pthread_mutex_unlock(&fake.lock);
    recorder_stats(rec, &written, &dropped);
    recorder_destroy(rec); // drains the queue, joins
    ENSURE(fake.drawn == 8);
    ENSURE(count_pngs(dir) == 8);

    // frames 0..7 hold the first eight frame times, 0.00 .. 0.07 s
    for (int k = 0; k < 8; k++) {
        char path[700];
        frames_name(path, sizeof path, dir, k);
        uint8_t *px;
        int w, h, ch;
        ENSURE(pngin_read(path, &px, &w, &h, &ch, err, sizeof err) == 0);
        bool ok = w == 64 && h == 48 && ch == 3 && px[0] == k && px[1] == 0 && px[2] == 7;
        free(px);
        ENSURE(ok);
    }
    pthread_mutex_destroy(&fake.lock);
    pthread_cond_destroy(&fake.cond);
    harness_remove_tree(dir);
}

static void test_keeps_up_and_numbers_on(void) {
    char dir[512], path[700];
    harness_temp_dir(dir, sizeof dir, "rec-numbers");
    // an earlier recording left frames up to 4: this one starts at 5
    frames_name(path, sizeof path, dir, 4);
    fclose(fopen(path, "w"));
    Config cfg;
    small_config(&cfg, dir, 20.0);
    Fake fake = {.hold = false};
    pthread_mutex_init(&fake.lock, NULL);
    pthread_cond_init(&fake.cond, NULL);
    char err[1024];
    Recorder *rec =
        recorder_create_with(&cfg.render, desc_of(&cfg), &fake_drawer, &fake, err, sizeof err);
    ENSURE(rec != NULL);
    ENSURE(recorder_first_frame(rec) == 5);
    // 2 s offered step by step: 41 frames due; the pushes are slow enough to all fit when
    // the producer pauses between frames
    SimThread st = {.rec = rec, .cfg = &cfg, .steps = 2000};
    Sim *sim = malloc(sizeof *sim);
    ENSURE(sim != NULL && sim_init(sim, &cfg.sim) == 0);
    long queued = 0;
    for (long k = 0; k <= st.steps; k++) {
        if (k > 0) {
            sim_step(sim);
        }
        RecPush r = push_sim(rec, sim);
        if (r == REC_QUEUED) {
            queued++;
            // give the render thread time, as a real-time simulation would
            long written, dropped;
            for (int spin = 0; spin < 2000; spin++) {
                recorder_stats(rec, &written, &dropped);
                if (written >= queued) {
                    break;
                }
                sleep_us(500);
            }
        }
        ENSURE(r != REC_FAILED && r != REC_DROPPED);
    }
    free(sim);
    ENSURE(queued == 41);
    recorder_destroy(rec);
    ENSURE(count_pngs(dir) == 42);
    frames_name(path, sizeof path, dir, 45);
    ENSURE(access(path, F_OK) == 0);
    frames_name(path, sizeof path, dir, 46);
    ENSURE(access(path, F_OK) != 0 && fake.drawn == 41);
    pthread_mutex_destroy(&fake.lock);
    pthread_cond_destroy(&fake.cond);
    harness_remove_tree(dir);
}

static void test_failure_is_reported(void) {
    char dir[512], out[700];
    harness_temp_dir(dir, sizeof dir, "rec-fail");
    snprintf(out, sizeof out, "%s/frames", dir);
    Config cfg;
    small_config(&cfg, out, 50.0);
    Fake fake = {.hold = false};
    pthread_mutex_init(&fake.lock, NULL);
    pthread_cond_init(&fake.cond, NULL);
    char err[1024];
    Recorder *rec =
        recorder_create_with(&cfg.render, desc_of(&cfg), &fake_drawer, &fake, err, sizeof err);
    ENSURE(rec != NULL);
    // the folder disappears under the recorder: writes fail and say so
    harness_remove_tree(out);
    Sim *sim = malloc(sizeof *sim);
    ENSURE(sim != NULL && sim_init(sim, &cfg.sim) == 0);
    // offer frames until the failure comes back (at most about 10 s on a slow machine)
    bool failed = false;
    for (long k = 0; k <= 100000 && !failed; k++) {
        if (k > 0) {
            sim_step(sim);
        }
        if (push_sim(rec, sim) == REC_FAILED) {
            failed = true;
        }
        if (k % 10 == 0) {
            sleep_us(1000);
        }
    }
    free(sim);
    ENSURE(failed);
    ENSURE(recorder_error(rec, err, sizeof err) == -1);
    fprintf(stderr, "  reported: %s\n", err);
    ENSURE_CONTAINS(err, "cannot write");
    long written, dropped;
    recorder_stats(rec, &written, &dropped);
    ENSURE(written == 0 && dropped > 0);
    recorder_destroy(rec);
    pthread_mutex_destroy(&fake.lock);
    pthread_cond_destroy(&fake.cond);
    harness_remove_tree(dir);
}

static void test_create_errors(void) {
    char dir[512], file[700];
    harness_temp_dir(dir, sizeof dir, "rec-create");
    snprintf(file, sizeof file, "%s/plain", dir);
    fclose(fopen(file, "w"));
    char out[800];
    snprintf(out, sizeof out, "%s/sub", file);
    Config cfg;
    small_config(&cfg, out, 30.0);
    char err[1024];
    Fake fake = {.hold = false};
    ENSURE(recorder_create_with(&cfg.render, desc_of(&cfg), &fake_drawer, &fake, err, sizeof err) ==
           NULL);
    ENSURE_CONTAINS(err, "cannot create folder");
    // a data folder without shaders
    small_config(&cfg, dir, 30.0);
    ENSURE(recorder_create(&cfg.render, desc_of(&cfg), dir, err, sizeof err) == NULL);
    ENSURE_CONTAINS(err, "no shaders");
    harness_remove_tree(dir);
}

// a GL case skips in a ThreadSanitizer build (Mesa's threads trip it), with QT_TEST_NO_GL, or
// when no OSMesa context can be made; err is a buffer for the reason
#define NEED_GL_CASE(err)                                                                          \
    do {                                                                                           \
        if ((UNDER_TSAN && !getenv("QT_TEST_GL_UNDER_TSAN")) || getenv("QT_TEST_NO_GL")) {         \
            SKIP("GL case left out (ThreadSanitizer build or QT_TEST_NO_GL)");                     \
        }                                                                                          \
        GlContext *probe_ = glctx_create(3, 3, err, sizeof err);                                   \
        if (probe_ == NULL) {                                                                      \
            SKIP("no OSMesa context: %s", err);                                                    \
        }                                                                                          \
        glctx_destroy(probe_);                                                                     \
    } while (0)

static void test_with_gl(void) {
    char err[2048];
    NEED_GL_CASE(err);
    char dir[512];
    harness_temp_dir(dir, sizeof dir, "rec-gl");
    Config cfg;
    cfg_defaults(&cfg);
    cfg.render.width = 320;
    cfg.render.height = 180;
    cfg.render.fps = 30;
    snprintf(cfg.render.out_dir, sizeof cfg.render.out_dir, "%s", dir);
    Recorder *rec = recorder_create(&cfg.render, desc_of(&cfg), QT_SOURCE_DIR, err, sizeof err);
    if (rec == NULL) {
        fprintf(stderr, "  %s\n", err);
    }
    ENSURE(rec != NULL);
    SimThread st = {.rec = rec, .cfg = &cfg, .steps = 300};
    pthread_t t;
    ENSURE(pthread_create(&t, NULL, sim_main, &st) == 0);
    pthread_join(t, NULL);
    recorder_destroy(rec);
    ENSURE(st.due == 10 && st.failed == 0);
    ENSURE(count_pngs(dir) == st.queued);
    char path[700];
    frames_name(path, sizeof path, dir, 0);
    uint8_t *px;
    int w, h, ch;
    ENSURE(pngin_read(path, &px, &w, &h, &ch, err, sizeof err) == 0);
    const uint8_t *sky = px + (10 * 320 + 60) * 3; // top left, beside the HUD edge
    bool blue = sky[2] > sky[0];
    free(px);
    ENSURE(w == 320 && h == 180 && blue);
    harness_remove_tree(dir);
}

// a live recording offered every step (and given time, so nothing drops) is the same, byte
// for byte, as a batch render of the same frames
static void test_gl_matches_batch(void) {
    char err[2048];
    NEED_GL_CASE(err);
    char dir[512], live[600], batch[600];
    harness_temp_dir(dir, sizeof dir, "rec-match");
    snprintf(live, sizeof live, "%s/live", dir);
    snprintf(batch, sizeof batch, "%s/batch", dir);
    Config cfg;
    cfg_defaults(&cfg);
    cfg.render.width = 320;
    cfg.render.height = 180;
    cfg.render.fps = 24;
    cfg.sim.duration = 0.5;
    snprintf(cfg.render.out_dir, sizeof cfg.render.out_dir, "%s", live);
    long frames = frames_count(cfg.sim.duration, cfg.render.fps);

    // live: every step offered, waiting for each queued frame to be written
    Recorder *rec = recorder_create(&cfg.render, desc_of(&cfg), QT_SOURCE_DIR, err, sizeof err);
    ENSURE(rec != NULL);
    Sim *sim = malloc(sizeof *sim);
    ENSURE(sim != NULL && sim_init(sim, &cfg.sim) == 0);
    long queued = 0, total = sim_steps_total(sim);
    for (long k = 0; k <= total; k++) {
        if (k > 0) {
            sim_step(sim);
        }
        RecPush r = push_sim(rec, sim);
        ENSURE(r == REC_QUEUED || r == REC_NOT_DUE);
        if (r == REC_QUEUED) {
            queued++;
            long written = 0, dropped = 0;
            for (int spin = 0; spin < 20000 && written < queued; spin++) {
                recorder_stats(rec, &written, &dropped);
                sleep_us(500);
            }
        }
    }
    recorder_destroy(rec);
    ENSURE(queued == frames);

    // batch: the render command's loop
    ENSURE(frames_prepare_dir(batch, err, sizeof err) == 0);
    SceneDesc desc = scenecfg_desc(&cfg);
    Renderer *rd = renderer_create(&desc, 0, QT_SOURCE_DIR, err, sizeof err);
    ENSURE(rd != NULL);
    History *h = malloc(sizeof *h);
    SceneFrame *f = malloc(sizeof *f);
    Snapshot *snap = calloc(1, sizeof *snap);
    uint8_t *px = malloc((size_t)320 * 180 * 4);
    ENSURE(h && f && snap && px);
    history_init(h, &desc);
    sim_reset(sim);
    bool ok = true;
    for (long k = 0; k < frames && ok; k++) {
        char path[700];
        ok = snap_advance(sim, frames_time(k, cfg.render.fps) + FRAMES_EPS) == SIM_OK;
        snap_capture(snap, sim, NULL);
        history_add(h, snap);
        scene_capture(f, snap, h);
        frames_name(path, sizeof path, batch, k);
        ok = ok && renderer_draw(rd, f, px, err, sizeof err) == 0 &&
             pngout_write(path, px, 320, 180, cfg.render.png_level, err, sizeof err) == 0;
    }
    renderer_destroy(rd);
    free(h);
    free(f);
    free(snap);
    free(px);
    free(sim);
    ENSURE(ok);
    for (long k = 0; k < frames; k++) {
        char pa[700], pb[700];
        frames_name(pa, sizeof pa, live, k);
        frames_name(pb, sizeof pb, batch, k);
        size_t la = 0, lb = 0;
        char *a = harness_slurp(pa, &la), *b = harness_slurp(pb, &lb);
        bool same = a && b && la == lb && memcmp(a, b, la) == 0;
        free(a);
        free(b);
        if (!same) {
            fprintf(stderr, "  frame %ld differs\n", k);
        }
        ENSURE(same);
    }
    harness_remove_tree(dir);
}

static const TestCase cases[] = {
    {"queue_drops_when_full", test_queue_drops_when_full},
    {"keeps_up_and_numbers_on", test_keeps_up_and_numbers_on},
    {"failure_is_reported", test_failure_is_reported},
    {"create_errors", test_create_errors},
    {"with_gl", test_with_gl},
    {"gl_matches_batch", test_gl_matches_batch},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
