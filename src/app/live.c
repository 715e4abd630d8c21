// quadtether live: the scenario flown in real time in a terminal dashboard, with keys for the
// references and the gains (src/dash), the physics on its own thread (src/sim).
#include "commands.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "io/outfile.h"
#include "report.h"
#include "session_cli.h"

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
// what the simulation thread tells the app while the dashboard flies: the session file gets
// every command at its tick, the telemetry CSV a row for every new state. On the sim thread,
// and after it ended on the main thread.
typedef struct {
    SessWriter w;
    const char *path;    // the session file ("" : none)
    Session head;        // what its header says
    const Session *from; // live --replay: the session replayed; recording starts at a take-over
    IoOut tel;           // --csv
    bool tel_header, tel_failed;
    char err[SESS_PATH_MAX + 128]; // the first failure, reported at the end
} LiveTap;

static void tap_command(void *user, const SimCmd *c, long tick, const Sim *sim) {
    LiveTap *lt = user;
    if (lt->w.f == NULL && lt->from != NULL && c->kind == CMD_TAKEOVER && lt->path[0]) {
        // the replayed part first, so the new file replays alone from t = 0
        lt->head.continues_tick = tick;
        if (sess_write_open(&lt->w, lt->path, &lt->head, lt->err, sizeof lt->err) == 0) {
            sess_write_prefix(&lt->w, lt->from, tick);
        }
    }
    char what[96];
    cmd_describe(c, sim, what, sizeof what);
    sess_write_cmd(&lt->w, tick, c, what);
}

static void tap_state(void *user, const Sim *sim) {
    LiveTap *lt = user;
    if (lt->tel.f == NULL || lt->tel_failed) {
        return;
    }
    if (!lt->tel_header) {
        report_csv_header(lt->tel.f, sim);
        lt->tel_header = true;
    }
    report_csv_row(lt->tel.f, sim);
    lt->tel_failed = io_out_failed(&lt->tel);
}

static void tap_flush(void *user) {
    LiveTap *lt = user;
    sess_write_flush(&lt->w);
}

static void tap_end(void *user, long tick) {
    LiveTap *lt = user;
    sess_write_end(&lt->w, tick);
}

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
    "  --session FILE     record the session into FILE (default: sessions/CONFIG-UTCTIME.yaml\n"
    "                     beside the config, unless dashboard.record_session is false)\n"
    "  --csv FILE         write the telemetry to FILE as it flies (the format of run --csv)\n"
    "  --replay FILE      play a recorded session in the dashboard (t takes over from there,\n"
    "                     recorded as a new session that continues it)\n"
    "  --replay-config F  play the session's commands over config F instead of its own\n"
    "  --help             this text\n"
    "\n"
    "It needs a terminal on stdin and stdout. Without one: '" PROG " run' for a headless run,\n"
    "'" PROG " render' for PNG frames.\n";

int cmd_live(int argc, char **argv, volatile sig_atomic_t *stop) {
    CliCommon common = {0};
    SessCliOpts so = {0};
    const char *session_path = NULL, *csv = NULL;
    const CliOpt opts[] = {
        {"--session", &session_path, NULL},
        {"--csv", &csv, NULL},
        {"--replay", &so.replay, NULL},
        {"--replay-config", &so.config, NULL},
        {0},
    };
    int pr = cli_parse(argc, argv, "live", live_usage, &common, opts);
    if (pr != 0) {
        return pr == 1 ? 0 : 2;
    }
    if (sess_cli_refuse(&so, &common) != 0) {
        return 2;
    }
    if (csv && strcmp(csv, "-") == 0) {
        fprintf(stderr, PROG ": live --csv -: the dashboard owns the terminal; name a file\n");
        return 2;
    }
#ifndef QT_HAVE_DASH
    (void)stop;
    (void)session_path;
    (void)csv;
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
    Session replayed = {0};
    CfgSources src = {0}; // the texts as loaded, for the session's header
    int rc = so.replay ? sess_cli_load(&so, NULL, &replayed, &cfg)
                       : cli_load_config(&common, NULL, NULL, &cfg, &src);
    if (rc != 0) {
        cfg_sources_free(&src);
        return rc;
    }
    char err[1600];
    LiveTap *lt = calloc(1, sizeof *lt);
    char spath[SESS_PATH_MAX] = "";
    if (lt == NULL) {
        fprintf(stderr, PROG ": out of memory\n");
        rc = 1;
        goto out_cfg;
    }
    lt->path = spath;
    // the session file: named, or beside the config unless the config says not to
    if (session_path != NULL) {
        snprintf(spath, sizeof spath, "%s", session_path);
    } else if (cfg.dash.record_session &&
               sess_default_path(cfg.path, spath, sizeof spath, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        rc = 1;
        goto out_cfg;
    }
    if (so.replay) {
        // a continuation, should the user take over: the replayed session's header
        lt->head = replayed;
        lt->head.cmds = NULL;
        lt->head.ncmds = 0;
        sess_utc_now(lt->head.started, sizeof lt->head.started, false);
        char abs[PATH_MAX];
        snprintf(lt->head.continues, sizeof lt->head.continues, "%s",
                 realpath(so.replay, abs) ? abs : so.replay);
        lt->from = &replayed;
    } else if (spath[0] && sess_cli_head(&lt->head, &common, &cfg, &src, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        rc = 1;
        goto out_cfg;
    }
    if (spath[0] && !so.replay && sess_write_open(&lt->w, spath, &lt->head, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        rc = 1;
        goto out_cfg;
    }
    if (csv && io_out_open(&lt->tel, csv, 0, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        rc = 1;
        goto out_cfg;
    }
    SimThread *st = simthread_create(&cfg.sim, cfg.dash.speed, false, err, sizeof err);
    if (st == NULL) {
        fprintf(stderr, PROG ": %s: %s\n", cfg.path, err);
        rc = 2;
        goto out_cfg;
    }
    const SimTap tap = {
        .command = tap_command, .state = tap_state, .flush = tap_flush, .end = tap_end, .user = lt};
    simthread_set_tap(st, &tap);
    DashScriptLine *script = NULL;
    if (so.replay) {
        simthread_set_script(st, replayed.cmds, replayed.ncmds, replayed.end);
        script = calloc(replayed.ncmds + 1, sizeof *script);
        if (script == NULL) {
            fprintf(stderr, PROG ": out of memory\n");
            simthread_destroy(st);
            rc = 1;
            goto out_cfg;
        }
        for (size_t i = 0; i < replayed.ncmds; i++) {
            const TickCmd *tc = &replayed.cmds[i];
            script[i] = (DashScriptLine){
                .tick = tc->tick,
                .what = tc->what[0] ? tc->what : cmd_kinds[tc->cmd.kind].name,
                .physics = cmd_physics(&tc->cmd),
            };
        }
    }
    if (simthread_start(st, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        simthread_destroy(st);
        free(script);
        rc = 1;
        goto out_cfg;
    }

    DashSetup setup;
    dash_setup_of(&setup, &cfg);
    setup.session_path = spath[0] ? spath : NULL;
    char note[2 * SESS_PATH_MAX];
    if (so.replay) {
        sess_cli_describe(&so, &replayed, note, sizeof note);
        setup.replay_note = note;
        setup.replay_path = so.replay;
        setup.script = script;
        setup.nscript = replayed.ncmds;
        setup.script_end = replayed.end;
    }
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
    // the thread's end: the session file gets its end line and is flushed
    simthread_destroy(st);
    free(script);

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
    if (lt->err[0]) {
        fprintf(stderr, PROG ": %s\n", lt->err);
        rc = rc ? rc : 1;
    }
    bool flew = r != DASH_ERR_TERMINAL; // (a dashboard that never opened leaves no session)
    if (!flew && lt->w.f != NULL) {
        sess_write_close(&lt->w, err, sizeof err);
        remove(lt->w.path);
    }
    if (sess_write_close(&lt->w, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        rc = rc ? rc : 1;
    } else if (flew && lt->w.path[0] && rc == 0) {
        printf(PROG ": session recorded in %s (replay: " PROG " live --replay %s)\n", lt->w.path,
               lt->w.path);
    }
    if (lt->tel.f && io_out_commit(&lt->tel, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        rc = rc ? rc : 1;
    }

out_cfg:
    if (lt != NULL) {
        io_out_abort(&lt->tel);
        sess_write_close(&lt->w, err, sizeof err);
        if (!so.replay) {
            sess_free(&lt->head);
        }
        free(lt);
    }
    cfg_fini(&cfg);
    cfg_sources_free(&src);
    sess_free(&replayed);
    return rc;
#endif
}
