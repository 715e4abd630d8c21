// quadtether live: the scenario flown in real time in a terminal dashboard, with keys for the
// references and the gains (src/dash), the physics on its own thread (src/sim).
#include "commands.h"

#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"

#ifdef QT_HAVE_DASH
#include "dash/dash.h"
#include "sim/simthread.h"
#endif
#if defined(QT_HAVE_DASH) && defined(QT_HAVE_RENDER)
#include "render/recorder.h"
#include "scenecfg.h"

// live recording: the dashboard's f starts a recorder, and the simulation thread's frame hook
// hands it a snapshot at every 1 / render.fps of simulation time
typedef struct {
    SimThread *st;
    const Config *cfg;
    Recorder *rec;        // while recording
    long frames, dropped; // the last recording's counts, kept after it stops
} LiveRec;

// on the simulation thread: copy and queue, never wait (a full queue drops and counts)
static void rec_hook(const Snapshot *snap, void *user) {
    LiveRec *lr = user;
    recorder_push(lr->rec, snap);
}

static int rec_start(void *user, char *err, size_t errsz) {
    LiveRec *lr = user;
    lr->frames = lr->dropped = 0;
    SceneDesc desc = scenecfg_desc(lr->cfg);
    lr->rec = recorder_create(&lr->cfg->render, &desc, NULL, err, errsz);
    if (lr->rec == NULL) {
        // a shader's log can span lines: the event list shows the first
        char *nl = strchr(err, '\n');
        if (nl != NULL) {
            *nl = '\0';
        }
        return -1;
    }
    if (simthread_hook_on(lr->st, rec_hook, lr, lr->cfg->render.fps) != 0) {
        recorder_destroy(lr->rec);
        lr->rec = NULL;
        snprintf(err, errsz, "the simulation is busy; press f again");
        return -1;
    }
    return 0;
}

static void rec_stats(void *user, long *frames, long *dropped) {
    LiveRec *lr = user;
    if (lr->rec != NULL) {
        recorder_stats(lr->rec, &lr->frames, &lr->dropped);
    }
    *frames = lr->frames;
    *dropped = lr->dropped;
}

static void rec_stop(void *user) {
    LiveRec *lr = user;
    if (lr->rec == NULL) {
        return;
    }
    // no hook call can be running once hook_off returns; then the queue is written out
    simthread_hook_off(lr->st);
    recorder_stats(lr->rec, &lr->frames, &lr->dropped);
    recorder_destroy(lr->rec);
    lr->rec = NULL;
}
#endif

#ifdef QT_HAVE_DASH
// the dashboard's s: the gains into the config file, every other byte of it kept
static int save_gains(void *user, const PidGains gains[LOOP_COUNT], char *err, size_t errsz) {
    const Config *cfg = user;
    return cfg_save_gains(cfg->path, gains, err, errsz);
}

// what the dashboard shows of cfg and how it saves gains into cfg's file
static void dash_setup_of(DashSetup *ds, const Config *cfg) {
    *ds = (DashSetup){
        .settings = cfg->dash,
        .params = cfg->sim.params,
        .tension_max = cfg->sim.safety.tension_max,
        .config_path = cfg->path,
        .scenario_name = cfg->scenario_name,
        .model_path = cfg->net != NULL ? cfg->nn_model_path : NULL,
        .model_sha256 = cfg->net != NULL ? cfg->nn_info.sha256 : NULL,
        .save_gains = save_gains,
        .save_user = (void *)cfg,
    };
    memcpy(ds->gains, cfg->sim.gains, sizeof ds->gains);
}
#endif

static const char live_usage[] =
    "usage: " PROG " [live] [options]\n"
    "Fly the scenario of the config file in real time in a terminal dashboard: move the\n"
    "references and the rope length with the keys, tune the PID gains while it flies and save\n"
    "them into the config file. Press ? in the dashboard for every key.\n"
    "\n"
    "  --config FILE      config file (default ./config.yaml)\n"
    "  --scenario NAME    play a scenario (delivery, swing, heavy, gust, slack) or a file;\n"
    "                     repeat to lay several, later wins\n"
    "  --set KEY=VALUE    override a config key, e.g. --set dashboard.speed=0.5 (repeatable);\n"
    "                     VALUE is YAML ('[a, b]', '{t: 1, x: 2}'), KEY may name a list item:\n"
    "                     --set disturbances.gusts[0].x=8\n"
    "  --save-config FILE write the effective config of the session to FILE as it starts\n"
    "  --help             this text\n"
    "\n"
    "It needs a terminal on stdin and stdout. Without one: '" PROG " run' for a headless run,\n"
    "'" PROG " render' for PNG frames.\n";

int cmd_live(int argc, char **argv, volatile sig_atomic_t *stop) {
    CliCommon common = {0};
    int pr = cli_parse(argc, argv, "live", live_usage, &common, NULL);
    if (pr != 0) {
        return pr == 1 ? 0 : 2;
    }
#ifndef QT_HAVE_DASH
    (void)stop;
    fprintf(stderr,
            PROG ": this build has no dashboard (ncursesw was not found when it was built);\n"
                 "  headless: " PROG " run\n");
    return 2;
#else
    if (!isatty(STDIN_FILENO) || !isatty(STDOUT_FILENO)) {
        fprintf(stderr, PROG ": the live dashboard needs a terminal on stdin and stdout\n"
                             "  for a headless run with telemetry: " PROG " run [--csv FILE]\n"
                             "  for PNG frames of the scenario:    " PROG " render\n");
        return 2;
    }
    Config cfg;
    int rc = cli_load_config(&common, NULL, NULL, &cfg);
    if (rc != 0) {
        return rc;
    }
    char err[1600];
    SimThread *st = simthread_create(&cfg.sim, cfg.dash.speed, false, err, sizeof err);
    if (st == NULL) {
        fprintf(stderr, PROG ": %s: %s\n", cfg.path, err);
        cfg_fini(&cfg);
        return 2;
    }
    if (simthread_start(st, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        simthread_destroy(st);
        cfg_fini(&cfg);
        return 1;
    }

    DashSetup setup;
    dash_setup_of(&setup, &cfg);
    DashArgs args = {.setup = &setup, .chan = simthread_channel(st), .rec = NULL, .quit = stop};
#ifdef QT_HAVE_RENDER
    LiveRec lr = {.st = st, .cfg = &cfg};
    const DashRecorder rec = {
        .start = rec_start, .stop = rec_stop, .stats = rec_stats, .user = &lr};
    args.rec = &rec;
#endif
    // (without the renderer, rec stays NULL and the dashboard says so when f is pressed)
    int r = dash_run(&args, err, sizeof err);
#ifdef QT_HAVE_RENDER
    rec_stop(&lr); // dash_run stops a recording on the way out; this is the safety net
#endif
    simthread_destroy(st);

    // the terminal is back to normal: messages may go out now
    rc = 0;
    if (r == DASH_ERR_TERMINAL) {
        fprintf(stderr,
                PROG ": %s\n"
                     "  for a headless run with telemetry: " PROG " run [--csv FILE]\n"
                     "  for PNG frames of the scenario:    " PROG " render\n",
                err);
        rc = 2;
    } else if (r != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        rc = 1;
    } else if (*stop != 0 && *stop != SIGINT) {
        rc = 128 + *stop; // ended by SIGTERM, SIGHUP or SIGQUIT
    }
    cfg_fini(&cfg);
    return rc;
#endif
}
