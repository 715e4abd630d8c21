// The renderer: colours of a known frame at the projected positions of the drone, the
// package and the sky; PNG round trip; the frame schedule; and, through the quadtether
// binary, frame names and counts, determinism, the shader-error, unwritable-folder,
// full-disk, odd-size, divergence and ffmpeg paths. Skips (77) only when no OSMesa context
// can be made.
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "../harness.h"
#include "config/config.h"
#include "core/dynamics.h"
#include "render/frames.h"
#include "render/gl_context.h"
#include "render/pngio.h"
#include "render/renderer.h"
#include "app/scenecfg.h"
#include "render/scene.h"
#include "sim/capture.h"

#ifndef QT_SOURCE_DIR
#error "QT_SOURCE_DIR must point at the source tree"
#endif

// --- helpers -----------------------------------------------------------------------------

static bool gl_checked, gl_ok;

// can an OSMesa core context be made here? (asked once)
static bool have_gl(void) {
    if (!gl_checked) {
        char err[256];
        GlContext *ctx = glctx_create(3, 3, err, sizeof err);
        gl_ok = ctx != NULL;
        if (!gl_ok) {
            fprintf(stderr, "  %s\n", err);
        }
        glctx_destroy(ctx);
        gl_checked = true;
    }
    return gl_ok;
}

#define NEED_GL()                                                                                  \
    do {                                                                                           \
        if (!have_gl()) {                                                                          \
            SKIP("no OSMesa context can be made");                                                 \
        }                                                                                          \
    } while (0)

// names in dir, sorted, joined by spaces into buf; returns how many
static int list_dir(const char *dir, char *buf, size_t n) {
    struct dirent **ents;
    int k = scandir(dir, &ents, NULL, alphasort);
    int count = 0;
    size_t off = 0;
    buf[0] = '\0';
    for (int i = 0; i < k; i++) {
        const char *nm = ents[i]->d_name;
        if (strcmp(nm, ".") != 0 && strcmp(nm, "..") != 0) {
            int w = snprintf(buf + off, off < n ? n - off : 0, "%s%s", count ? " " : "", nm);
            off += w > 0 ? (size_t)w : 0;
            count++;
        }
        free(ents[i]);
    }
    free(ents);
    return count;
}

typedef struct {
    int status;     // exit status, or 128 + signal
    char err[8192]; // what it wrote to stderr
} RunResult;

// run the quadtether binary with args (NULL-terminated) in the source folder; env_path, when
// not NULL, replaces PATH; fsize_limit > 0 caps the size of any file it writes [bytes]
static RunResult run_qt(const char *const *args, const char *env_path, long fsize_limit) {
    RunResult res = {.status = -1};
    const char *bin = getenv("QUADTETHER_BIN");
    if (bin == NULL) {
        snprintf(res.err, sizeof res.err, "QUADTETHER_BIN is not set");
        return res;
    }
    char errfile[] = "/tmp/qt-render-stderr-XXXXXX";
    int efd = mkstemp(errfile);
    pid_t pid = fork();
    if (pid == 0) {
        dup2(efd, STDERR_FILENO);
        int null = open("/dev/null", O_WRONLY);
        dup2(null, STDOUT_FILENO);
        if (chdir(QT_SOURCE_DIR) != 0) {
            _exit(126);
        }
        if (env_path) {
            setenv("PATH", env_path, 1);
        }
        if (fsize_limit > 0) {
            struct rlimit rl = {.rlim_cur = (rlim_t)fsize_limit, .rlim_max = (rlim_t)fsize_limit};
            signal(SIGXFSZ, SIG_IGN);
            setrlimit(RLIMIT_FSIZE, &rl);
        }
        const char *argv[64] = {bin, "render"};
        int n = 2;
        for (int i = 0; args[i] && n < 63; i++) {
            argv[n++] = args[i];
        }
        argv[n] = NULL;
        execv(bin, (char *const *)argv);
        _exit(127);
    }
    int st = 0;
    waitpid(pid, &st, 0);
    res.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    size_t len = 0;
    char *text = harness_slurp(errfile, &len);
    if (text) {
        snprintf(res.err, sizeof res.err, "%s", text);
        free(text);
    }
    close(efd);
    unlink(errfile);
    return res;
}

// --- a frame of a known state ---------------------------------------------------------------

// the scene of cfg with a state of our choosing, drawn into rgba
static int draw_known_cfg(const Config *cfgp, const SceneDesc *desc, const State *s, uint8_t *rgba,
                          char *err, size_t errsz) {
    Config cfg = *cfgp;
    Sim *sim = malloc(sizeof *sim);
    History *h = malloc(sizeof *h);
    SceneFrame *f = malloc(sizeof *f);
    int rc = -1;
    if (sim && h && f && sim_init(sim, &cfg.sim) == 0) {
        sim_set_state(sim, s);
        history_init(h, desc);
        Snapshot *snap = calloc(1, sizeof *snap);
        if (snap != NULL) {
            snap_capture(snap, sim, NULL);
            history_add(h, snap);
            scene_capture(f, snap, h);
        }
        free(snap);
        Renderer *r = renderer_create(desc, 0, QT_SOURCE_DIR, err, errsz);
        if (r) {
            rc = renderer_draw(r, f, rgba, err, errsz);
            renderer_destroy(r);
        }
    }
    free(sim);
    free(h);
    free(f);
    return rc;
}

// the same with the default config
static int draw_known(const SceneDesc *desc, const State *s, uint8_t *rgba, char *err,
                      size_t errsz) {
    Config cfg;
    cfg_defaults(&cfg);
    return draw_known_cfg(&cfg, desc, s, rgba, err, errsz);
}

static const uint8_t *px_at(const uint8_t *img, int w, int ch, float x, float y) {
    return img + ((size_t)(int)y * (size_t)w + (size_t)(int)x) * (size_t)ch;
}

static void test_known_frame_colours(void) {
    NEED_GL();
    Config cfg;
    cfg_defaults(&cfg);
    cfg.sim.initial.s[ST_XQ] = 0.0;
    cfg.sim.initial.s[ST_ZQ] = 5.0;
    cfg.sim.initial.s[ST_L] = 0.6;
    cfg.sim.ref = (Reference){.x = 2.0, .z = 6.0, .l = 0.6};
    SceneDesc desc = scenecfg_desc(&cfg);
    desc.camera = CAM_FOLLOW; // close enough that the drone is drawn to scale
    desc.hud = false;
    desc.plot = false;
    desc.trail = 0.0;
    // level, the package 0.6 m below and swung 0.3 rad toward +x
    State s = cfg.sim.initial;
    s.s[ST_TH] = 0.0;
    s.s[ST_PHI] = 0.3;
    int w = desc.width, h = desc.height;
    uint8_t *rgba = malloc((size_t)w * (size_t)h * 4);
    char err[4096];
    ENSURE(rgba != NULL);
    int rc = draw_known(&desc, &s, rgba, err, sizeof err);
    if (rc != 0) {
        fprintf(stderr, "  %s\n", err);
    }
    ENSURE(rc == 0);

    // through a PNG file and back, as a user sees it
    char dir[512], path[600];
    harness_temp_dir(dir, sizeof dir, "render-colours");
    snprintf(path, sizeof path, "%s/frame.png", dir);
    ENSURE(pngout_write(path, rgba, w, h, 1, err, sizeof err) == 0);
    free(rgba);
    uint8_t *img;
    int iw, ih, ch;
    ENSURE(pngin_read(path, &img, &iw, &ih, &ch, err, sizeof err) == 0);
    harness_remove_tree(dir);
    ENSURE(iw == w && ih == h && ch == 3);

    // the camera puts the drone and the payload at these pixels
    SceneFrame *f = calloc(1, sizeof *f);
    ENSURE(f != NULL);
    f->s = s;
    double fv[2];
    dyn_payload(&s, f->pay, fv);
    Camera cam = scene_camera(&desc, f);
    free(f);
    ENSURE(cam.s > 150.0); // so the drone is at true scale (at least 84 px wide)
    double d = cfg.sim.params.d;
    float qx, qy, px, py;
    camera_project(&cam, s.s[ST_XQ] + 0.3 * d, s.s[ST_ZQ] + 0.1 * d, &qx, &qy);
    double pp[2], pv[2];
    dyn_payload(&s, pp, pv);
    camera_project(&cam, pp[0], pp[1], &px, &py);

    // the drone's hull is dark grey-blue beside its canopy
    const uint8_t *c = px_at(img, w, 3, qx, qy);
    fprintf(stderr, "  drone hull at (%.0f, %.0f): %d %d %d\n", qx, qy, c[0], c[1], c[2]);
    ENSURE(abs(c[0] - 36) < 16 && abs(c[1] - 41) < 16 && abs(c[2] - 51) < 16);

    // the package is cardboard brown beside its tape stripe (offset across the rope)
    float ax = (float)cos(0.3), ay = (float)sin(0.3); // across the rope on screen
    float bx = px + ax * 8.0f, by = py - ay * 8.0f;
    const uint8_t *p = px_at(img, w, 3, bx, by);
    fprintf(stderr, "  package at (%.0f, %.0f): %d %d %d\n", bx, by, p[0], p[1], p[2]);
    ENSURE(abs(p[0] - 199) < 16 && abs(p[1] - 153) < 16 && abs(p[2] - 97) < 16);

    // empty sky (grid lines are faint white): blue, brighter than green, brighter than red
    float sx = (float)w * 0.2f, sy = 30.0f;
    const uint8_t *k = px_at(img, w, 3, sx, sy);
    fprintf(stderr, "  sky at (%.0f, %.0f): %d %d %d\n", sx, sy, k[0], k[1], k[2]);
    ENSURE(k[2] > k[1] && k[1] > k[0] && k[2] > 180 && k[0] < 150);
    free(img);
}

// the wind arrow's colour (scene.c WIND: 0.93, 0.30, 0.75)
static bool is_wind(const uint8_t *p) {
    return abs(p[0] - 237) < 24 && abs(p[1] - 77) < 24 && abs(p[2] - 191) < 24;
}

// a hover frame with a steady wind of (wx, wz) [m/s]; the wind-coloured pixels' box and
// count, and the height of the arrow at its left and right ends (the head is the tall end)
typedef struct {
    int n, x0, y0, x1, y1, left_h, right_h;
    float qx, qy; // the drone's centre [px]
} WindPixels;

static void wind_frame(double wx, double wz, bool hud, WindPixels *out) {
    WindPixels wp = {-1, 1 << 30, 1 << 30, -1, -1, 0, 0, 0, 0};
    *out = wp;
    wp.n = 0;
    Config cfg;
    cfg_defaults(&cfg);
    cfg.sim.initial.s[ST_XQ] = 0.0;
    cfg.sim.initial.s[ST_ZQ] = 5.0;
    cfg.sim.initial.s[ST_L] = 0.6;
    cfg.sim.ref = (Reference){.x = 0.0, .z = 5.0, .l = 0.6};
    cfg.sim.disturb.wind[0] = wx;
    cfg.sim.disturb.wind[1] = wz;
    SceneDesc desc = scenecfg_desc(&cfg);
    desc.camera = CAM_FOLLOW;
    desc.hud = hud;
    desc.plot = false;
    desc.trail = 0.0;
    State s = cfg.sim.initial;
    int w = desc.width, h = desc.height;
    uint8_t *rgba = malloc((size_t)w * (size_t)h * 4);
    char err[4096];
    ENSURE(rgba != NULL);
    int rc = draw_known_cfg(&cfg, &desc, &s, rgba, err, sizeof err);
    if (rc != 0) {
        fprintf(stderr, "  %s\n", err);
    }
    ENSURE(rc == 0);
    SceneFrame *f = calloc(1, sizeof *f);
    ENSURE(f != NULL);
    f->s = s;
    double fv[2];
    dyn_payload(&s, f->pay, fv);
    Camera cam = scene_camera(&desc, f);
    free(f);
    camera_project(&cam, s.s[ST_XQ], s.s[ST_ZQ], &wp.qx, &wp.qy);
    // the HUD's wind figure shares the colour: look only right of the HUD panel
    int xfrom = hud ? 360 : 0;
    for (int y = 0; y < h; y++) {
        for (int x = xfrom; x < w; x++) {
            if (is_wind(px_at(rgba, w, 4, (float)x, (float)y))) {
                wp.n++;
                wp.x0 = x < wp.x0 ? x : wp.x0;
                wp.x1 = x > wp.x1 ? x : wp.x1;
                wp.y0 = y < wp.y0 ? y : wp.y0;
                wp.y1 = y > wp.y1 ? y : wp.y1;
            }
        }
    }
    // the arrow's height a few pixels in from each end
    for (int side = 0; side < 2 && wp.n > 0; side++) {
        int x = side == 0 ? wp.x0 + 9 : wp.x1 - 9, cnt = 0;
        for (int y = wp.y0; y <= wp.y1; y++) {
            cnt += is_wind(px_at(rgba, w, 4, (float)x, (float)y));
        }
        *(side == 0 ? &wp.left_h : &wp.right_h) = cnt;
    }
    free(rgba);
    *out = wp;
}

static void test_known_frame_wind(void) {
    NEED_GL();
    // a steady 5 m/s wind toward +x: a horizontal arrow over the drone, its head on the right
    WindPixels e, west, up, calm;
    wind_frame(5.0, 0.0, false, &e);
    fprintf(stderr,
            "  +x wind: %d px in (%d, %d) - (%d, %d), ends %d | %d px, drone at (%.0f, %.0f)\n",
            e.n, e.x0, e.y0, e.x1, e.y1, e.left_h, e.right_h, e.qx, e.qy);
    ENSURE(e.n > 150);
    int len = e.x1 - e.x0;
    ENSURE(len > 60 && len < 85); // 14 px per m/s, plus the round tail
    ENSURE(e.y1 - e.y0 < 20);     // along x only
    ENSURE(e.y1 < e.qy);          // over the drone
    ENSURE(fabs(0.5 * (e.x0 + e.x1) - e.qx) < 10.0);
    ENSURE(e.right_h > e.left_h + 4); // the head points downwind

    // toward -x: the same arrow the other way round
    wind_frame(-5.0, 0.0, false, &west);
    ENSURE(west.n > 150 && west.left_h > west.right_h + 4);
    ENSURE(abs((west.x1 - west.x0) - len) <= 2);

    // rising air: a vertical arrow
    wind_frame(0.0, 5.0, false, &up);
    ENSURE(up.n > 150 && up.y1 - up.y0 > 60 && up.x1 - up.x0 < 20);

    // no wind: nothing in the wind's colour, in the sky or the HUD
    wind_frame(0.0, 0.0, true, &calm);
    ENSURE(calm.n == 0);
}

static void test_png_round_trip(void) {
    const int w = 37, h = 23; // odd sizes: rows without alignment slack
    uint8_t *rgba = malloc((size_t)w * h * 4);
    ENSURE(rgba != NULL);
    uint32_t x = 12345u;
    for (int i = 0; i < w * h * 4; i++) {
        x = x * 1664525u + 1013904223u;
        rgba[i] = (uint8_t)(x >> 24);
    }
    char dir[512], path[600], err[512], names[1024];
    harness_temp_dir(dir, sizeof dir, "render-png");
    for (int level = 0; level <= 9; level += 9) {
        snprintf(path, sizeof path, "%s/round.png", dir);
        ENSURE(pngout_write(path, rgba, w, h, level, err, sizeof err) == 0);
        ENSURE(list_dir(dir, names, sizeof names) == 1); // no temporary file is left
        ENSURE_STR(names, "round.png");

        // an 8-bit RGB PNG: IHDR bit depth 8, colour type 2
        size_t len = 0;
        char *raw = harness_slurp(path, &len);
        ENSURE(raw != NULL && len > 33);
        ENSURE((unsigned char)raw[24] == 8 && (unsigned char)raw[25] == 2);
        free(raw);

        uint8_t *back;
        int bw, bh, ch;
        ENSURE(pngin_read(path, &back, &bw, &bh, &ch, err, sizeof err) == 0);
        ENSURE(bw == w && bh == h && ch == 3);
        bool same = true;
        for (int i = 0; i < w * h; i++) {
            same &= memcmp(back + 3 * i, rgba + 4 * i, 3) == 0;
        }
        free(back);
        ENSURE(same);
    }
    // a write into a missing folder fails with the file name, and leaves nothing
    snprintf(path, sizeof path, "%s/missing/round.png", dir);
    ENSURE(pngout_write(path, rgba, w, h, 1, err, sizeof err) != 0);
    ENSURE_CONTAINS(err, path);
    free(rgba);
    // not a PNG
    snprintf(path, sizeof path, "%s/not.png", dir);
    FILE *f = fopen(path, "w");
    ENSURE(f != NULL);
    fputs("hello", f);
    fclose(f);
    uint8_t *px;
    int a, b, c;
    ENSURE(pngin_read(path, &px, &a, &b, &c, err, sizeof err) != 0);
    ENSURE_CONTAINS(err, "not a PNG");
    harness_remove_tree(dir);
}

static void test_frame_schedule(void) {
    // count = floor(duration fps + 1e-9) + 1, t = 0 included
    ENSURE(frames_count(10.0, 30.0) == 301);
    ENSURE(frames_count(1.0, 30.0) == 31);
    ENSURE(frames_count(0.1, 30.0) == 4); // 0.1 * 30 is 3.0000000000000004
    ENSURE(frames_count(0.7, 10.0) == 8); // 0.7 * 10 is 7.000000000000001
    ENSURE(frames_count(0.999, 30.0) == 30);
    ENSURE(frames_count(0.001, 30.0) == 1);
    ENSURE(frames_count(2.5, 24.0) == 61);
    ENSURE_NEAR(frames_time(0, 30.0), 0.0, 0.0);
    ENSURE_NEAR(frames_time(45, 30.0), 1.5, 1e-15);
    char name[64];
    frames_name(name, sizeof name, "out", 7);
    ENSURE_STR(name, "out/frame_000007.png");
    frames_name(name, sizeof name, "a/b", 1234567);
    ENSURE_STR(name, "a/b/frame_1234567.png");

    // the state of frame k is the last step with t <= k/fps
    Config cfg;
    cfg_defaults(&cfg);
    cfg.sim.duration = 1.0;
    Sim *sim = malloc(sizeof *sim);
    ENSURE(sim != NULL && sim_init(sim, &cfg.sim) == 0);
    const struct {
        double fps;
        long k, step;
    } cases[] = {{30, 0, 0},  {30, 1, 33}, {30, 2, 66},    {30, 3, 100},  {40, 1, 25},
                 {40, 3, 75}, {7, 1, 142}, {30, 30, 1000}, {30, 31, 1000}};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        if (i == 0 || cases[i].fps != cases[i - 1].fps || cases[i].k < cases[i - 1].k) {
            sim_reset(sim);
        }
        ENSURE(snap_advance(sim, frames_time(cases[i].k, cases[i].fps) + FRAMES_EPS) == SIM_OK);
        if (sim->step != cases[i].step) {
            fprintf(stderr, "  fps %g frame %ld: step %ld, expected %ld\n", cases[i].fps,
                    cases[i].k, sim->step, cases[i].step);
        }
        ENSURE(sim->step == cases[i].step);
    }
    free(sim);

    // numbering continues after the frames already in a folder
    char dir[512], path[700];
    harness_temp_dir(dir, sizeof dir, "render-next");
    ENSURE(frames_next_free(dir) == 0);
    snprintf(path, sizeof path, "%s/frame_000041.png", dir);
    fclose(fopen(path, "w"));
    snprintf(path, sizeof path, "%s/frame_000007.png", dir);
    fclose(fopen(path, "w"));
    snprintf(path, sizeof path, "%s/frame_000099.txt", dir);
    fclose(fopen(path, "w"));
    ENSURE(frames_next_free(dir) == 42);
    harness_remove_tree(dir);
}

// --- the command --------------------------------------------------------------------------------

static void test_command_frame_names(void) {
    NEED_GL();
    char dir[512], names[4096];
    harness_temp_dir(dir, sizeof dir, "render-names");
    char out[600];
    snprintf(out, sizeof out, "%s/frames", dir); // made by the command
    const char *args[] = {"--duration", "0.5",   "--fps", "10", "--size",
                          "320x180",    "--out", out,     NULL};
    RunResult r = run_qt(args, NULL, 0);
    if (r.status != 0) {
        fprintf(stderr, "%s", r.err);
    }
    ENSURE(r.status == 0);
    ENSURE(list_dir(out, names, sizeof names) == 6);
    ENSURE_STR(names, "frame_000000.png frame_000001.png frame_000002.png frame_000003.png "
                      "frame_000004.png frame_000005.png");
    char path[700], err[256];
    snprintf(path, sizeof path, "%s/frame_000005.png", out);
    uint8_t *px;
    int w, h, ch;
    ENSURE(pngin_read(path, &px, &w, &h, &ch, err, sizeof err) == 0);
    free(px);
    ENSURE(w == 320 && h == 180 && ch == 3);
    harness_remove_tree(dir);
}

// two renders with args (and --out) give the same 16 frames byte for byte
static void check_deterministic(const char *const *extra) {
    char dir[512], a[600], b[600];
    harness_temp_dir(dir, sizeof dir, "render-determinism");
    snprintf(a, sizeof a, "%s/a", dir);
    snprintf(b, sizeof b, "%s/b", dir);
    for (int run = 0; run < 2; run++) {
        const char *args[24] = {"--duration", "1.0", "--fps", "15", "--out", run ? b : a};
        int na = 6;
        for (int i = 0; extra[i] != NULL && na < 23; i++) {
            args[na++] = extra[i];
        }
        args[na] = NULL;
        RunResult r = run_qt(args, NULL, 0);
        if (r.status != 0) {
            fprintf(stderr, "%s", r.err);
        }
        ENSURE(r.status == 0);
    }
    char na[4096], nb[4096];
    int n = list_dir(a, na, sizeof na);
    ENSURE(n == 16 && list_dir(b, nb, sizeof nb) == 16);
    ENSURE_STR(na, nb);
    for (int k = 0; k < n; k++) {
        char pa[700], pb[700];
        frames_name(pa, sizeof pa, a, k);
        frames_name(pb, sizeof pb, b, k);
        size_t la = 0, lb = 0;
        char *da = harness_slurp(pa, &la), *db = harness_slurp(pb, &lb);
        bool same = da && db && la == lb && memcmp(da, db, la) == 0;
        if (!same) {
            fprintf(stderr, "  frame %d differs\n", k);
        }
        free(da);
        free(db);
        ENSURE(same);
    }
    harness_remove_tree(dir);
}

static void test_command_deterministic(void) {
    NEED_GL();
    const char *none[] = {NULL};
    check_deterministic(none);
}

// with wind, gusts and turbulence the streaks, the arrow and the wind trace still repeat
// exactly, on a small frame too
static void test_command_deterministic_wind(void) {
    NEED_GL();
    const char *gust[] = {"--scenario", "gust",
                          "--set",      "disturbances.wind.x=5",
                          "--set",      "disturbances.gusts[0].t=0.3",
                          NULL};
    check_deterministic(gust);
    const char *small[] = {"--scenario", "gust",    "--set", "disturbances.wind.x=5",
                           "--size",     "640x360", NULL};
    check_deterministic(small);
}

static void test_command_shader_error(void) {
    NEED_GL();
    char dir[512], path[700], out[700], names[1024];
    harness_temp_dir(dir, sizeof dir, "render-shader");
    snprintf(path, sizeof path, "%s/shaders", dir);
    ENSURE(mkdir(path, 0777) == 0);
    // the real vertex shader, a fragment shader with a type error, the real assets
    char cmd[2400];
    snprintf(cmd, sizeof cmd,
             "cp '%s/shaders/scene.vert.glsl' '%s/shaders/' && ln -s '%s/assets' '%s/assets'",
             QT_SOURCE_DIR, dir, QT_SOURCE_DIR, dir);
    ENSURE(system(cmd) == 0);
    snprintf(path, sizeof path, "%s/shaders/scene.frag.glsl", dir);
    FILE *f = fopen(path, "w");
    ENSURE(f != NULL);
    fputs("// broken on purpose\n#version 330 core\nout vec4 o_color;\n"
          "void main() {\n    o_color = vec3(1.0);\n}\n",
          f);
    fclose(f);
    snprintf(out, sizeof out, "%s/frames", dir);
    const char *args[] = {"--duration", "0.2", "--out", out, "--data-dir", dir, NULL};
    RunResult r = run_qt(args, NULL, 0);
    fprintf(stderr, "%s", r.err);
    ENSURE(r.status == 1);
    ENSURE_CONTAINS(r.err, path);                    // the file
    ENSURE_CONTAINS(r.err, "does not compile");      // what happened
    ENSURE_CONTAINS(r.err, "error");                 // the GL info log
    ENSURE(list_dir(out, names, sizeof names) == 0); // no frame
    harness_remove_tree(dir);
}

static void test_command_unwritable_folder(void) {
    char dir[512], out[700], file[700];
    harness_temp_dir(dir, sizeof dir, "render-unwritable");
    // a folder below a plain file can never be made, whoever runs the test
    snprintf(file, sizeof file, "%s/plain", dir);
    fclose(fopen(file, "w"));
    snprintf(out, sizeof out, "%s/plain/frames", dir);
    const char *args[] = {"--duration", "0.2", "--out", out, NULL};
    RunResult r = run_qt(args, NULL, 0);
    fprintf(stderr, "%s", r.err);
    ENSURE(r.status == 1);
    ENSURE_CONTAINS(r.err, "cannot create folder");
    ENSURE(strstr(r.err, "simulation") == NULL);
    // a folder without write permission (root may write anywhere, so only for others)
    if (geteuid() != 0) {
        snprintf(out, sizeof out, "%s/locked", dir);
        ENSURE(mkdir(out, 0555) == 0);
        const char *args2[] = {"--duration", "0.2", "--out", out, NULL};
        r = run_qt(args2, NULL, 0);
        fprintf(stderr, "%s", r.err);
        ENSURE(r.status == 1);
        ENSURE_CONTAINS(r.err, "cannot write in this folder");
        chmod(out, 0755);
    }
    harness_remove_tree(dir);
}

static void test_command_full_disk(void) {
    NEED_GL();
    // a file size limit makes every write past 40 kB fail, as a full disk would
    char dir[512], out[700], names[8192];
    harness_temp_dir(dir, sizeof dir, "render-full");
    snprintf(out, sizeof out, "%s/frames", dir);
    const char *args[] = {"--duration", "1", "--fps", "10", "--out", out, NULL};
    RunResult r = run_qt(args, NULL, 40000);
    fprintf(stderr, "%s", r.err);
    ENSURE(r.status == 1);
    ENSURE_CONTAINS(r.err, "cannot write");
    ENSURE_CONTAINS(r.err, "frame_0000");
    // whatever is there under a final name is a whole PNG, and no temporary file is left
    int n = list_dir(out, names, sizeof names);
    ENSURE(strstr(names, ".tmp") == NULL);
    for (int k = 0; k < n; k++) {
        char path[700], err[256];
        frames_name(path, sizeof path, out, k);
        if (access(path, F_OK) != 0) {
            continue;
        }
        uint8_t *px;
        int w, h, ch;
        ENSURE(pngin_read(path, &px, &w, &h, &ch, err, sizeof err) == 0);
        free(px);
    }
    harness_remove_tree(dir);
}

static void test_command_bad_sizes(void) {
    const char *odd[] = {"--size", "1281x720", "--duration", "0.1", NULL};
    RunResult r = run_qt(odd, NULL, 0);
    fprintf(stderr, "%s", r.err);
    ENSURE(r.status == 2);
    ENSURE_CONTAINS(r.err, "--size 1281x720");
    ENSURE_CONTAINS(r.err, "even");
    const char *junk[] = {"--size", "wide", NULL};
    r = run_qt(junk, NULL, 0);
    ENSURE(r.status == 2);
    ENSURE_CONTAINS(r.err, "WIDTHxHEIGHT");
    const char *set_odd[] = {"--set", "render.height=721", "--duration", "0.1", NULL};
    r = run_qt(set_odd, NULL, 0);
    fprintf(stderr, "%s", r.err);
    ENSURE(r.status == 2);
    ENSURE_CONTAINS(r.err, "render.height");
    ENSURE_CONTAINS(r.err, "even");
}

static void test_command_divergence(void) {
    NEED_GL();
    // the seed's tension iteration cannot converge with m_p = 2 m_q: the run must stop
    char dir[512], out[700], names[4096];
    harness_temp_dir(dir, sizeof dir, "render-diverge");
    snprintf(out, sizeof out, "%s/frames", dir);
    const char *args[] = {
        "--duration",    "1", "--out", out, "--set", "model.tension=iterate", "--set",
        "model.m_p=3.0", NULL};
    RunResult r = run_qt(args, NULL, 0);
    fprintf(stderr, "%s", r.err);
    ENSURE(r.status == 1);
    ENSURE_CONTAINS(r.err, "simulation stopped");
    ENSURE_CONTAINS(r.err, "t=");
    ENSURE_CONTAINS(r.err, "x_q=");
    ENSURE(list_dir(out, names, sizeof names) == 0 || strstr(names, ".tmp") == NULL);
    harness_remove_tree(dir);
}

static void test_command_video(void) {
    // without ffmpeg on PATH: a clear error before any work
    char dir[512], out[700];
    harness_temp_dir(dir, sizeof dir, "render-video");
    snprintf(out, sizeof out, "%s/clip.mp4", dir);
    const char *args[] = {"--duration", "0.5", "--video", out, NULL};
    RunResult r = run_qt(args, "/nonexistent", 0);
    fprintf(stderr, "%s", r.err);
    ENSURE(r.status == 1);
    ENSURE_CONTAINS(r.err, "ffmpeg");
    ENSURE_CONTAINS(r.err, "PATH");
    ENSURE(access(out, F_OK) != 0);

    // with ffmpeg: an MP4 appears under its name
    if (system("command -v ffmpeg >/dev/null 2>&1") != 0) {
        harness_remove_tree(dir);
        SKIP("no ffmpeg for the --video half");
    }
    NEED_GL();
    const char *args2[] = {"--duration", "0.5", "--size", "320x180", "--video", out, NULL};
    r = run_qt(args2, NULL, 0);
    fprintf(stderr, "%s", r.err);
    ENSURE(r.status == 0);
    size_t len = 0;
    char *mp4 = harness_slurp(out, &len);
    ENSURE(mp4 != NULL);
    bool ftyp = len > 12 && memcmp(mp4 + 4, "ftyp", 4) == 0;
    free(mp4);
    ENSURE(ftyp);
    char names[1024];
    ENSURE(list_dir(dir, names, sizeof names) == 1); // no temporary file beside it
    harness_remove_tree(dir);
}

static const TestCase cases[] = {
    {"known_frame_colours", test_known_frame_colours},
    {"known_frame_wind", test_known_frame_wind},
    {"png_round_trip", test_png_round_trip},
    {"frame_schedule", test_frame_schedule},
    {"command_frame_names", test_command_frame_names},
    {"command_deterministic", test_command_deterministic},
    {"command_deterministic_wind", test_command_deterministic_wind},
    {"command_shader_error", test_command_shader_error},
    {"command_unwritable_folder", test_command_unwritable_folder},
    {"command_full_disk", test_command_full_disk},
    {"command_bad_sizes", test_command_bad_sizes},
    {"command_divergence", test_command_divergence},
    {"command_video", test_command_video},
    {0},
};

int main(int argc, char **argv) {
    int rc = harness_main(argc, argv, cases);
    // the render tests skip only when there is no OSMesa context at all
    if (rc == 0 && gl_checked && !gl_ok) {
        return 77;
    }
    return rc;
}
