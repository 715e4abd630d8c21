// render --reach: the union on the pixel grid (render/cover.c) against a brute-force count
// over random boxes, the reach.csv reader on the committed sample (io/reach.c), and frames
// drawn with and without an enclosure: its colours where the swept boxes and the current box
// are, the sky unchanged elsewhere and everywhere without one, the swept part kept after the
// last row, the fixed camera taking the enclosure in. The bad files go through the binary
// in test_reach_cli.sh. Skips the frames (77) only when no OSMesa context can be made.
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../harness.h"
#include "app/scenecfg.h"
#include "config/config.h"
#include "io/reach.h"
#include "render/cover.h"
#include "render/gl_context.h"
#include "render/renderer.h"
#include "render/scene.h"
#include "sim/capture.h"

#ifndef QT_SOURCE_DIR
#error "QT_SOURCE_DIR must point at the source tree"
#endif

// --- the union on the pixel grid ----------------------------------------------------------

static uint64_t lcg_state = 0x2545F4914F6CDD1Dull;

static int rnd(int lo, int hi) { // lo .. hi - 1
    lcg_state = lcg_state * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (int)((lcg_state >> 33) % (uint64_t)(hi - lo));
}

typedef struct {
    int w, h;
    uint8_t *mark; // how many times each pixel was emitted, and as what: 1 inside, 2 rim
    int count;     // pixels emitted more than once
} Paint;

static void paint(void *user, bool edge, int x0, int y0, int x1, int y1) {
    Paint *p = user;
    for (int y = y0; y < y1; y++) {
        for (int x = x0; x < x1; x++) {
            if (x < 0 || y < 0 || x >= p->w || y >= p->h) {
                p->count += 1000; // off the grid: never
                continue;
            }
            uint8_t *m = &p->mark[(size_t)y * (size_t)p->w + (size_t)x];
            p->count += *m != 0;
            *m = edge ? 2 : 1;
        }
    }
}

static bool covered(const CoverBox *b, int n, int x, int y) {
    for (int i = 0; i < n; i++) {
        if (x >= b[i].x0 && x < b[i].x1 && y >= b[i].y0 && y < b[i].y1) {
            return true;
        }
    }
    return false;
}

static void test_cover_random(void) {
    const int w = 61, h = 43;
    uint8_t mark[61 * 43];
    for (int trial = 0; trial < 600; trial++) {
        CoverBox b[24];
        int n = rnd(0, 24);
        for (int i = 0; i < n; i++) {
            // some reach past the grid, some are empty
            int x = rnd(-20, w + 10), y = rnd(-20, h + 10);
            b[i] = (CoverBox){x, y, x + rnd(-2, 30), y + rnd(-2, 25)};
        }
        int rim = rnd(0, 4);
        Paint p = {w, h, mark, 0};
        memset(mark, 0, sizeof mark);
        ENSURE(cover_union(b, (size_t)n, w, h, rim, paint, &p) == 0);
        ENSURE(p.count == 0); // disjoint, on the grid
        for (int y = 0; y < h; y++) {
            for (int x = 0; x < w; x++) {
                // inside the union, and on its rim when a pixel outside it (off the grid
                // too) is within rim in both directions
                int want = 0;
                if (covered(b, n, x, y)) {
                    want = 1;
                    for (int dy = -rim; dy <= rim && want == 1; dy++) {
                        for (int dx = -rim; dx <= rim; dx++) {
                            if (!covered(b, n, x + dx, y + dy)) {
                                want = 2;
                                break;
                            }
                        }
                    }
                }
                if (mark[y * w + x] != want) {
                    fprintf(stderr, "  trial %d (%d boxes, rim %d): pixel (%d, %d) is %d, not %d\n",
                            trial, n, rim, x, y, mark[y * w + x], want);
                }
                ENSURE(mark[y * w + x] == want);
            }
        }
    }
}

// a hovering drone's thousand equal boxes make one rectangle, not a thousand
static int nrect;
static void count_rect(void *user, bool edge, int x0, int y0, int x1, int y1) {
    (void)user;
    (void)edge;
    nrect += x1 > x0 && y1 > y0;
}

static void test_cover_merges(void) {
    CoverBox b[1000];
    for (int i = 0; i < 1000; i++) {
        b[i] = (CoverBox){100, 50, 140, 70};
    }
    nrect = 0;
    ENSURE(cover_union(b, 1000, 640, 360, 0, count_rect, NULL) == 0);
    ENSURE(nrect == 1);
    nrect = 0;
    ENSURE(cover_union(b, 1000, 640, 360, 2, count_rect, NULL) == 0);
    ENSURE(nrect == 5); // the inside, the rim's top, bottom, and its two sides between
}

// --- the reader on the committed sample ---------------------------------------------------

static void test_reach_sample(void) {
    ReachSet set;
    char err[512];
    int rc = reach_load(QT_SOURCE_DIR "/tests/render/data/reach_swing", &set, err, sizeof err);
    if (rc != 0) {
        fprintf(stderr, "  %s\n", err);
    }
    ENSURE(rc == 0);
    ENSURE(set.n == 100);
    ENSURE_NEAR(set.rows[0].t0, 0.0, 0.0);
    ENSURE_NEAR(set.rows[99].t1, 2.0, 1e-12);
    for (size_t i = 0; i < set.n; i++) {
        const ReachRow *r = &set.rows[i];
        ENSURE(r->t0 < r->t1 && r->q.x0 <= r->q.x1 && r->p.z0 <= r->p.z1);
        ENSURE(i == 0 || r->t0 == set.rows[i - 1].t1);
        ENSURE(r->q.x0 >= set.all_q.x0 && r->q.x1 <= set.all_q.x1);
        ENSURE(r->p.z0 >= set.all_p.z0 && r->p.z1 <= set.all_p.z1);
    }
    // the rows begun by t, and the one in force (the later at a shared end, the last at its own)
    ENSURE(reach_count(&set, -0.1) == 0 && reach_at(&set, -0.1) == NULL);
    ENSURE(reach_count(&set, 0.0) == 1 && reach_at(&set, 0.0) == &set.rows[0]);
    ENSURE(reach_at(&set, set.rows[4].t1) == &set.rows[5]);
    ENSURE(reach_count(&set, 1.0) == 51);
    ENSURE(reach_at(&set, 2.0) == &set.rows[99]);
    ENSURE(reach_at(&set, 2.0001) == NULL && reach_count(&set, 2.0001) == 100);
    reach_free(&set);
}

// --- frames -------------------------------------------------------------------------------

static bool have_gl(void) {
    static int known = -1;
    if (known < 0) {
        char err[256];
        GlContext *ctx = glctx_create(3, 3, err, sizeof err);
        known = ctx != NULL;
        glctx_destroy(ctx);
    }
    return known == 1;
}

// a hover at (0, 5) with the rope 0.6 m, drawn at time t with the enclosure set (or none);
// desc_out gets the scene's description, cam the camera the frame used
static uint8_t *draw_at(const ReachSet *set, double t, CameraMode mode, SceneDesc *desc_out,
                        Camera *cam) {
    Config cfg;
    cfg_defaults(&cfg);
    cfg.sim.initial.s[ST_XQ] = 0.0;
    cfg.sim.initial.s[ST_ZQ] = 5.0;
    cfg.sim.initial.s[ST_L] = 0.6;
    cfg.sim.ref = (Reference){.x = 0.0, .z = 5.0, .l = 0.6};
    SceneDesc desc = scenecfg_desc(&cfg);
    desc.camera = mode;
    desc.hud = false;
    desc.plot = false;
    desc.trail = 0.0;
    desc.reach = set;
    *desc_out = desc;
    uint8_t *rgba = malloc((size_t)desc.width * (size_t)desc.height * 4);
    Sim *sim = malloc(sizeof *sim);
    History *hist = malloc(sizeof *hist);
    SceneFrame *f = malloc(sizeof *f);
    Snapshot *snap = calloc(1, sizeof *snap);
    char err[4096];
    bool ok = rgba && sim && hist && f && snap && sim_init(sim, &cfg.sim) == 0;
    if (ok) {
        history_init(hist, &desc);
        snap_capture(snap, sim, NULL);
        history_add(hist, snap);
        scene_capture(f, snap, hist);
        f->t = t; // the enclosure follows the frame's time; the state is the hover's
        *cam = scene_camera(&desc, f);
        Renderer *r = renderer_create(&desc, 0, QT_SOURCE_DIR, err, sizeof err);
        ok = r != NULL && renderer_draw(r, f, rgba, err, sizeof err) == 0;
        if (!ok) {
            fprintf(stderr, "  %s\n", err);
        }
        renderer_destroy(r);
    }
    free(sim);
    free(hist);
    free(f);
    free(snap);
    if (!ok) {
        free(rgba);
        return NULL;
    }
    return rgba;
}

static const uint8_t *px(const uint8_t *img, int w, const Camera *cam, double x, double z) {
    float fx, fy;
    camera_project(cam, x, z, &fx, &fy);
    return img + ((size_t)(int)fy * (size_t)w + (size_t)(int)fx) * 4;
}

// ten rows from t = 0 to 1: the drone's box slides along z = 5 from x = -1.6 to -0.25 (left
// of the drone, which the scene draws at (0, 5)), the payload's along z = 4.4; the last row's
// drone box is set apart above the drone, so its outline is clear of everything
static void make_set(ReachSet *set, ReachRow *rows) {
    memset(set, 0, sizeof *set);
    for (int k = 0; k < 10; k++) {
        double x = -1.6 + 0.15 * k;
        rows[k] = (ReachRow){.t0 = 0.1 * k,
                             .t1 = 0.1 * (k + 1),
                             .q = {x - 0.05, x + 0.05, 4.95, 5.05},
                             .p = {x - 0.08, x + 0.08, 4.36, 4.44}};
    }
    rows[9].q = (ReachBox){0.4, 0.9, 5.5, 5.8};
    set->rows = rows;
    set->n = 10;
    set->all_q = (ReachBox){-1.65, 0.9, 4.95, 5.8};
    set->all_p = (ReachBox){-1.68, 0.0, 4.36, 4.44};
    snprintf(set->path, sizeof set->path, "test");
}

static void test_frame_overlay(void) {
    if (!have_gl()) {
        SKIP("no OSMesa context can be made");
    }
    ReachSet set;
    ReachRow rows[10];
    make_set(&set, rows);
    SceneDesc desc;
    Camera cr, cp;
    // the follow camera: the same view with and without the enclosure
    uint8_t *with = draw_at(&set, 0.95, CAM_FOLLOW, &desc, &cr);
    uint8_t *plain = draw_at(NULL, 0.95, CAM_FOLLOW, &desc, &cp);
    ENSURE(with != NULL && plain != NULL);
    ENSURE(cr.s == cp.s && cr.cx == cp.cx && cr.cz == cp.cz);
    int w = desc.width;

    // inside the drone's swept boxes: the sky turned toward the drone's coral (less blue)
    const uint8_t *a = px(with, w, &cr, -1.0, 5.0), *b = px(plain, w, &cp, -1.0, 5.0);
    fprintf(stderr, "  drone hull: %d %d %d over sky %d %d %d\n", a[0], a[1], a[2], b[0], b[1],
            b[2]);
    ENSURE(a[0] >= b[0] && a[2] < b[2] - 25);
    // inside the payload's: toward violet (less green, as blue)
    a = px(with, w, &cr, -1.0, 4.4);
    b = px(plain, w, &cp, -1.0, 4.4);
    fprintf(stderr, "  payload hull: %d %d %d over sky %d %d %d\n", a[0], a[1], a[2], b[0], b[1],
            b[2]);
    ENSURE(a[1] < b[1] - 20 && a[2] >= b[2] - 10);
    // between them and right of the drone nothing changed
    for (int k = 0; k < 3; k++) {
        static const double at[3][2] = {{-1.0, 4.7}, {1.2, 5.0}, {-1.0, 5.9}};
        a = px(with, w, &cr, at[k][0], at[k][1]);
        b = px(plain, w, &cp, at[k][0], at[k][1]);
        ENSURE(memcmp(a, b, 3) == 0);
    }
    // the current box (the last row, 0.9 .. 1 s), outlined in the drone's colour: its top
    // edge's middle, and its inside stronger than the swept part alone
    a = px(with, w, &cr, 0.65, 5.8);
    fprintf(stderr, "  current box's edge: %d %d %d\n", a[0], a[1], a[2]);
    ENSURE(a[0] > 220 && a[1] < 150 && a[2] < 120);
    const uint8_t *in = px(with, w, &cr, 0.65, 5.65), *sw = px(with, w, &cr, -1.0, 5.0);
    ENSURE(in[2] < sw[2]);
    int in_blue = in[2];

    // the whole frame without an enclosure has none of the overlay's colour: the plain frame
    // and the one with an empty stretch of time (before its first row) are the same
    free(with);
    uint8_t *before = draw_at(&set, -0.5, CAM_FOLLOW, &desc, &cr);
    ENSURE(before != NULL);
    ENSURE(memcmp(before, plain, (size_t)w * (size_t)desc.height * 4) == 0);
    free(before);

    // after the last row: the swept part stays, the current box goes
    uint8_t *after = draw_at(&set, 1.5, CAM_FOLLOW, &desc, &cr);
    ENSURE(after != NULL);
    a = px(after, w, &cr, -1.0, 5.0);
    b = px(plain, w, &cp, -1.0, 5.0);
    ENSURE(a[2] < b[2] - 25);
    a = px(after, w, &cr, 0.65, 5.8);
    ENSURE(a[0] < 240 || a[1] > 150); // the rim of the swept part only, fainter
    const uint8_t *c = px(after, w, &cr, 0.65, 5.65);
    ENSURE(c[2] > in_blue);
    free(after);
    free(plain);
}

static void test_frame_camera_fit(void) {
    // the fixed camera takes in an enclosure far from the flight
    ReachSet set;
    ReachRow rows[10];
    make_set(&set, rows);
    set.all_p = (ReachBox){-1.68, 30.0, 4.36, 4.44};
    Config cfg;
    cfg_defaults(&cfg);
    SceneDesc desc = scenecfg_desc(&cfg);
    SceneFrame *f = calloc(1, sizeof *f);
    ENSURE(f != NULL);
    f->s = cfg.sim.initial;
    Camera plain = scene_camera(&desc, f);
    desc.reach = &set;
    Camera fit = scene_camera(&desc, f);
    free(f);
    float x0, y0, x1, y1;
    camera_project(&plain, 30.0, 4.4, &x0, &y0);
    camera_project(&fit, 30.0, 4.4, &x1, &y1);
    fprintf(stderr, "  x = 30 m at %.0f px without the enclosure, %.0f px with it\n", x0, x1);
    ENSURE(x0 > (float)desc.width);
    ENSURE(x1 > 0.0f && x1 < (float)desc.width && y1 > 0.0f && y1 < (float)desc.height);
}

static const TestCase cases[] = {
    {"cover_random", test_cover_random},         {"cover_merges", test_cover_merges},
    {"reach_sample", test_reach_sample},         {"frame_overlay", test_frame_overlay},
    {"frame_camera_fit", test_frame_camera_fit}, {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
