// quadtether render: the scenario headless, drawn with OpenGL (OSMesa) into numbered PNG
// frames on simulation time, or piped into ffmpeg for a video.
#include "commands.h"

#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "io/reach.h"
#include "render/datadir.h"
#include "render/encoder.h"
#include "render/frames.h"
#include "render/renderer.h"
#include "render/scene.h"
#include "render/video.h"
#include "scenecfg.h"
#include "session_cli.h"
#include "sim/capture.h"

static const char render_usage[] =
    "usage: " PROG " render [options]\n"
    "Run the scenario headless and draw it: frame k shows the simulation at t = k/fps, from\n"
    "t = 0 to the last frame time <= the duration, written as DIR/frame_000000.png, ...\n"
    "\n"
    "  --config FILE      config file (default ./config.yaml)\n"
    "  --scenario NAME    lay a scenario over the config (delivery, swing, heavy, gust, slack)\n"
    "                     or a file; repeat to lay several, later wins\n"
    "  --duration S       simulated time [s] (default sim.duration)\n"
    "  --fps N            frames per second of simulated time (default render.fps)\n"
    "  --size WxH         frame size in pixels, both even (default render.width x height)\n"
    "  --out DIR          folder for the frames (default render.out_dir), made if missing\n"
    "  --video FILE.mp4   pipe the frames into ffmpeg (libx264, yuv420p) instead of PNGs\n"
    "  --set KEY=VALUE    override a config key, e.g. --set render.camera=follow (repeatable);\n"
    "                     VALUE is YAML ('[a, b]', '{t: 1, x: 2}'), KEY may name a list item:\n"
    "                     --set disturbances.gusts[0].x=8\n"
    "  --save-config FILE write the effective config to FILE; --config FILE alone replays it\n"
    "  --replay FILE      draw a recorded live session (sessions/*.yaml) from its start to\n"
    "                     where it was quit, frame k at k/fps of session time; the HUD lists\n"
    "                     each command as it comes (x.kd 0.35 -> 0.42)\n"
    "  --replay-config F  replay the session's commands over config F instead of its own\n"
    "  --reach DIR        draw the enclosure quadtether verify --out DIR wrote (DIR/reach.csv)\n"
    "                     under the flight: the drone's and the package's boxes swept so far,\n"
    "                     faint, and the current ones outlined; the fixed camera takes it in\n"
    "  --data-dir DIR     folder with shaders/ and assets/ (default: $QUADTETHER_DATA, the\n"
    "                     source tree when run from the build tree, else the installed one)\n"
    "  --quiet            no progress line and no summary\n"
    "  --help             this text\n"
    "\n"
    "Exit status: 0 success, 1 runtime failure (no GL context, shader error, unwritable\n"
    "folder, full disk, divergence, ffmpeg), 2 usage or config error.\n";

// --size WxH: two whole numbers, both even
static int parse_size(const char *text, int *w, int *h) {
    char *end;
    long a = strtol(text, &end, 10);
    if (end == text || (*end != 'x' && *end != 'X')) {
        fprintf(stderr, PROG ": --size: expected WIDTHxHEIGHT such as 1280x720, got '%s'\n", text);
        return -1;
    }
    const char *hs = end + 1;
    long b = strtol(hs, &end, 10);
    if (end == hs || *end != '\0') {
        fprintf(stderr, PROG ": --size: expected WIDTHxHEIGHT such as 1280x720, got '%s'\n", text);
        return -1;
    }
    if (a < 16 || b < 16 || a > 8192 || b > 8192) {
        fprintf(stderr, PROG ": --size %s: width and height must be 16..8192 pixels\n", text);
        return -1;
    }
    if (a % 2 || b % 2) {
        fprintf(stderr,
                PROG ": --size %s: width and height must be even (video encoders need even "
                     "sizes)\n",
                text);
        return -1;
    }
    *w = (int)a;
    *h = (int)b;
    return 0;
}

// text as one shell word: unchanged when it is plain, else in single quotes
static void shell_word(char *buf, size_t n, const char *text) {
    bool plain = text[0] != '\0';
    for (const char *c = text; *c; c++) {
        if (!strchr("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_./%:+=-", *c)) {
            plain = false;
        }
    }
    if (plain) {
        snprintf(buf, n, "%s", text);
        return;
    }
    size_t o = 0;
    if (o + 1 < n) {
        buf[o++] = '\'';
    }
    for (const char *c = text; *c && o + 5 < n; c++) {
        if (*c == '\'') {
            memcpy(buf + o, "'\\''", 4);
            o += 4;
        } else {
            buf[o++] = *c;
        }
    }
    if (o + 1 < n) {
        buf[o++] = '\'';
    }
    buf[o < n ? o : n - 1] = '\0';
}

// the progress line: frames done of total, rate, time left
static void progress(long done, long total, double elapsed) {
    double rate = elapsed > 0.0 ? (double)done / elapsed : 0.0;
    double eta = rate > 0.0 ? (double)(total - done) / rate : 0.0;
    fprintf(stderr, "\r  frame %ld/%ld  %.1f frames/s  ETA %.1f s   ", done, total, rate, eta);
    fflush(stderr);
}

typedef struct {
    const char *video;    // --video FILE or NULL
    const char *data_dir; // --data-dir or NULL
    bool quiet;
    const Session *session; // --replay: the session to play (NULL: the scenario)
    const char *reach_dir;  // --reach DIR or NULL
    const ReachSet *reach;  // what it holds, read before anything is written
} RenderOpts;

// how long a replayed command stays in the HUD [s of session time]
#define NOTE_SECONDS 4.0

// the latest commands of a replayed session, for the HUD
typedef struct {
    double dt;
    long *tick; // the player's
    long at[SCENE_NOTES];
    char text[SCENE_NOTES][128];
    int n; // entries, newest first
} Notes;

static void note_cmd(void *user, const TickCmd *tc, const Sim *before) {
    Notes *nt = user;
    char what[96], t[16];
    cmd_describe(&tc->cmd, before, what, sizeof what);
    if (what[0] == '\0') {
        return;
    }
    memmove(&nt->at[1], &nt->at[0], sizeof nt->at[0] * (SCENE_NOTES - 1));
    memmove(&nt->text[1], &nt->text[0], sizeof nt->text[0] * (SCENE_NOTES - 1));
    nt->at[0] = *nt->tick;
    snprintf(t, sizeof t, "%.2f", sim_time(before));
    snprintf(nt->text[0], sizeof nt->text[0], "%s s  %s", t, what);
    nt->n = nt->n < SCENE_NOTES ? nt->n + 1 : SCENE_NOTES;
}

// the notes still fresh at tick into frame
static void notes_to_frame(const Notes *nt, long tick, SceneFrame *frame) {
    frame->nnotes = 0;
    for (int i = 0; i < nt->n; i++) {
        if ((double)(tick - nt->at[i]) * nt->dt <= NOTE_SECONDS) {
            memcpy(frame->notes[frame->nnotes++], nt->text[i], sizeof frame->notes[0]);
        }
    }
}

// the frame loop: simulate to each frame time, draw, hand the pixels to the encoder
static int render_frames(Config *cfg, const RenderOpts *o, const char *data_dir,
                         const char *ffmpeg) {
    char err[8192];
    const RenderSettings *rs = &cfg->render;
    const Session *ses = o->session;
    long total = frames_count(ses ? (double)ses->end * cfg->sim.dt : cfg->sim.duration, rs->fps);
    SessPlay play;
    Notes notes = {.dt = cfg->sim.dt, .tick = &play.tick};

    // one clean-up ladder at the end: everything below starts empty and is undone there
    int rc = 1;
    Renderer *r = NULL;
    Encoder *enc = NULL;
    VideoOut *vid = NULL;
    Sim *sim = malloc(sizeof *sim);
    Snapshot *snap = calloc(1, sizeof *snap);
    SceneFrame *frame = malloc(sizeof *frame);
    History *hist = malloc(sizeof *hist);
    if (sim == NULL || snap == NULL || frame == NULL || hist == NULL) {
        fprintf(stderr, PROG ": out of memory\n");
        goto out;
    }
    if (sim_init(sim, &cfg->sim) != 0) {
        fprintf(stderr, PROG ": %s: %s\n", cfg->path, sim->reason);
        rc = 2;
        goto out;
    }
    SceneDesc desc = scenecfg_desc(cfg);
    desc.reach = o->reach;
    history_init(hist, &desc);

    // GL context, shaders and font before any frame
    r = renderer_create(&desc, rs->msaa, data_dir, err, sizeof err);
    if (r == NULL) {
        fprintf(stderr, PROG ": %s\n", err);
        goto out;
    }
    EncDesc ed = {.mode = ENC_PNG,
                  .width = rs->width,
                  .height = rs->height,
                  .png_level = rs->png_level,
                  .dir = rs->out_dir};
    if (o->video) {
        vid = video_open(ffmpeg, o->video, rs->width, rs->height, rs->fps, err, sizeof err);
        if (vid == NULL) {
            fprintf(stderr, PROG ": %s\n", err);
            goto out;
        }
        ed.mode = ENC_RAW;
        ed.fd = video_fd(vid);
    }
    enc = enc_create(&ed, err, sizeof err);
    if (enc == NULL) {
        fprintf(stderr, PROG ": %s\n", err);
        goto out;
    }
    long stale = o->video ? 0 : frames_next_free(rs->out_dir);

    bool tty = !o->quiet && isatty(STDERR_FILENO);
    double t0 = cli_now(), last_print = t0;
    long k = 0;
    bool stopped = false, failed = false;
    if (ses) {
        sess_play_init(&play, ses, note_cmd, NULL, &notes);
    }
    for (; k < total; k++) {
        // the simulation at the frame's time: the last step with t <= k / fps (of session
        // time, through resets, for a replay)
        double tf = frames_time(k, rs->fps) + FRAMES_EPS;
        if (ses) {
            long tick = (long)floor(tf / cfg->sim.dt);
            if (!sess_play_until(&play, sim, tick) && play.tick < tick) {
                stopped = true;
                break;
            }
        } else if (snap_advance(sim, tf) != SIM_OK) {
            stopped = true;
            break;
        }
        snap_capture(snap, sim, NULL);
        history_add(hist, snap);
        scene_capture(frame, snap, hist);
        if (ses) {
            notes_to_frame(&notes, play.tick, frame);
        }
        int slot;
        uint8_t *px = enc_acquire(enc, &slot);
        if (px == NULL) {
            failed = true; // the encoder's error is reported below
            break;
        }
        if (renderer_draw(r, frame, px, err, sizeof err) != 0) {
            enc_cancel(enc, slot);
            fprintf(stderr, "%s" PROG ": frame %ld: %s\n", tty ? "\n" : "", k, err);
            failed = true;
            break;
        }
        enc_submit(enc, slot, k);
        double now = cli_now();
        if (tty && now - last_print >= 0.1) {
            progress(enc_written(enc), total, now - t0);
            last_print = now;
        }
    }
    int enc_rc = enc_finish(enc, err, sizeof err);
    long written = enc_written(enc);
    if (tty) {
        progress(written, total, cli_now() - t0);
        fputc('\n', stderr);
    }
    if (enc_rc != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        failed = true;
    }
    if (vid) {
        // ffmpeg finishes the file after the last frame: its time counts too
        VideoOut *v = vid;
        vid = NULL;
        if (video_close(v, !failed && !stopped, err, sizeof err) != 0) {
            fprintf(stderr, PROG ": %s\n", err);
            failed = true;
        }
    }
    double wall = cli_now() - t0;
    if (stopped) {
        fprintf(stderr,
                PROG ": simulation stopped, no frame drawn from frame %ld (t = %.6g s) "
                     "on: %s\n",
                k, frames_time(k, rs->fps), sim->reason);
        if (!o->video && written > 0) {
            fprintf(stderr, PROG ": frames 0..%ld in %s are complete\n", written - 1, rs->out_dir);
        }
    }
    if (failed || stopped) {
        goto out;
    }
    rc = 0;
    if (o->quiet) {
        goto out;
    }

    // the summary
    double fps_wall = wall > 0.0 ? (double)written / wall : 0.0;
    char aa[48];
    snprintf(aa, sizeof aa, rs->msaa > 0 ? "analytic edges + %dx MSAA" : "analytic edges",
             rs->msaa);
    if (o->video) {
        printf(PROG " render: %s, %ld frames %dx%d at %g frames/s (t = 0 .. %g s)\n", o->video,
               written, rs->width, rs->height, rs->fps, frames_time(total - 1, rs->fps));
    } else {
        printf(PROG " render: %ld frames %dx%d at %g frames/s (t = 0 .. %g s) in %s/\n", written,
               rs->width, rs->height, rs->fps, frames_time(total - 1, rs->fps), rs->out_dir);
    }
    printf("  %.2f s wall, %.1f frames/s; %s, %s, %d %s\n", wall, fps_wall, renderer_name(r), aa,
           enc_workers(enc), o->video ? "pipe writer" : "PNG threads");
    printf("  tension %.2f .. %.2f N (limit %g N), largest swing %.1f deg, %lu events\n",
           sim->stats.q_min, sim->stats.q_max, cfg->sim.safety.tension_max,
           sim->stats.phi_absmax * 180.0 / QT_PI, sim->log.count);
    if (o->reach) {
        const ReachSet *re = o->reach;
        printf("  enclosure: %zu rows, t = %g .. %g s, from %s\n", re->n, re->rows[0].t0,
               re->rows[re->n - 1].t1, re->path);
    }
    if (!o->video) {
        if (stale > total) {
            printf("  note: %s/ also holds older frames from frame_%06ld.png on (left alone)\n",
                   rs->out_dir, total);
        }
        char pattern[4200], dirw[4200], outw[4200], name[4200];
        snprintf(pattern, sizeof pattern, "%s/frame_%%06d.png", rs->out_dir);
        shell_word(dirw, sizeof dirw, pattern);
        snprintf(name, sizeof name, "%s", rs->out_dir);
        size_t nl = strlen(name);
        while (nl > 1 && name[nl - 1] == '/') {
            name[--nl] = '\0';
        }
        snprintf(name + nl, sizeof name - nl, ".mp4");
        shell_word(outw, sizeof outw, name);
        printf("make a video with:\n  ffmpeg -framerate %g -i %s -frames:v %ld -c:v libx264 "
               "-pix_fmt yuv420p %s\n",
               rs->fps, dirw, written, outw);
    }

out:
    if (vid) {
        char e2[256];
        video_close(vid, false, e2, sizeof e2);
    }
    enc_destroy(enc);
    renderer_destroy(r);
    free(sim);
    free(snap);
    free(frame);
    free(hist);
    return rc;
}

int cmd_render(int argc, char **argv) {
    CliCommon common = {0};
    RenderOpts o = {0};
    SessCliOpts so = {0};
    Session session = {0};
    const char *duration = NULL, *fps = NULL, *size = NULL, *out = NULL;
    const CliOpt opts[] = {
        {"--duration", &duration, NULL},
        {"--fps", &fps, NULL},
        {"--size", &size, NULL},
        {"--out", &out, NULL},
        {"--video", &o.video, NULL},
        {"--data-dir", &o.data_dir, NULL},
        {"--quiet", NULL, &o.quiet},
        {"-q", NULL, &o.quiet},
        {"--replay", &so.replay, NULL},
        {"--replay-config", &so.config, NULL},
        {"--reach", &o.reach_dir, NULL}, // the enclosure verify --out wrote
        {0},
    };
    int pr = cli_parse(argc, argv, "render", render_usage, &common, opts);
    if (pr != 0) {
        return pr == 1 ? 0 : 2;
    }
    if (sess_cli_refuse(&so, &common) != 0) {
        return 2;
    }
    if (so.replay && duration) {
        fprintf(stderr, PROG ": --duration does not go with --replay: the session says how long "
                             "it ran\n");
        return 2;
    }

    // command-line values go through the config's own checks
    char set_dur[96], set_fps[96], set_w[48], set_h[48], set_out[CFG_PATH_MAX + 32];
    const char *extra[8] = {0};
    int ne = 0;
    double d;
    if (duration) {
        if (cli_double("--duration", duration, &d) != 0) {
            return 2;
        }
        snprintf(set_dur, sizeof set_dur, "sim.duration=%s", duration);
        extra[ne++] = set_dur;
    }
    if (fps) {
        if (cli_double("--fps", fps, &d) != 0) {
            return 2;
        }
        snprintf(set_fps, sizeof set_fps, "render.fps=%s", fps);
        extra[ne++] = set_fps;
    }
    if (size) {
        int w, h;
        if (parse_size(size, &w, &h) != 0) {
            return 2;
        }
        snprintf(set_w, sizeof set_w, "render.width=%d", w);
        snprintf(set_h, sizeof set_h, "render.height=%d", h);
        extra[ne++] = set_w;
        extra[ne++] = set_h;
    }
    if (out) {
        if (out[0] == '\0' || strlen(out) >= CFG_PATH_MAX) {
            fprintf(stderr, PROG ": --out: expected a folder name\n");
            return 2;
        }
        snprintf(set_out, sizeof set_out, "render.out_dir=%s", out);
        extra[ne++] = set_out;
    }
    if (o.video && out) {
        fprintf(stderr, PROG ": --video writes no PNG frames, so --out has nothing to do: give "
                             "one of them\n");
        return 2;
    }
    if (o.video) {
        size_t n = strlen(o.video);
        if (n == 0 || n >= 4000) {
            fprintf(stderr, PROG ": --video: expected a file name such as out.mp4\n");
            return 2;
        }
    }

    // the tools and folders the run needs, before any simulation
    char ffmpeg[4096] = "", err[4096];
    if (o.video && video_find_ffmpeg(ffmpeg, sizeof ffmpeg, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        return 1;
    }
    // the enclosure, read whole before the config and before any folder is made
    ReachSet reach = {0};
    if (o.reach_dir) {
        if (reach_load(o.reach_dir, &reach, err, sizeof err) != 0) {
            fprintf(stderr, PROG ": %s\n", err);
            return 2;
        }
        o.reach = &reach;
    }
    Config cfg;
    int rc = so.replay ? sess_cli_load(&so, extra, &session, &cfg)
                       : cli_load_config(&common, extra, NULL, &cfg, NULL);
    if (rc != 0) {
        reach_free(&reach);
        return rc;
    }
    o.session = so.replay ? &session : NULL;
    rc = 1;
    char data_dir[4096];
    if (datadir_find(o.data_dir, data_dir, sizeof data_dir, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        goto out_cfg;
    }
    if (o.video ? video_check_output(o.video, err, sizeof err) != 0
                : frames_prepare_dir(cfg.render.out_dir, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        goto out_cfg;
    }
    rc = render_frames(&cfg, &o, data_dir, ffmpeg);
    if (rc == 0 && so.replay && !o.quiet) {
        char line[2 * SESS_PATH_MAX];
        sess_cli_describe(&so, &session, line, sizeof line);
        printf("  replayed %s\n", line);
    }
out_cfg:
    cfg_fini(&cfg);
    sess_free(&session);
    reach_free(&reach);
    return rc;
}
