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

static const char live_usage[] =
    "usage: " PROG " [live] [options]\n"
    "Fly the scenario of the config file in real time in a terminal dashboard: move the\n"
    "references and the rope length with the keys, tune the PID gains while it flies and save\n"
    "them into the config file. Press ? in the dashboard for every key.\n"
    "\n"
    "  --config FILE      config file (default ./config.yaml)\n"
    "  --set KEY=VALUE    override a config key, e.g. --set dashboard.speed=0.5 (repeatable)\n"
    "  --help             this text\n"
    "\n"
    "It needs a terminal on stdin and stdout. Without one: '" PROG " run' for a headless run,\n"
    "'" PROG " render' for PNG frames.\n";

int cmd_live(int argc, char **argv, volatile sig_atomic_t *stop) {
    CliCommon common = {0};
    for (int i = 0; i < argc; i++) {
        int r = cli_common(argc, argv, &i, &common);
        if (r < 0) {
            return 2;
        }
        if (r > 0) {
            continue;
        }
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            fputs(live_usage, stdout);
            return 0;
        }
        fprintf(stderr, PROG " live: unknown option '%s' (see " PROG " live --help)\n", argv[i]);
        return 2;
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

    // no renderer in this build: the dashboard says so when f is pressed
    DashArgs args = {.cfg = &cfg, .chan = simthread_channel(st), .rec = NULL, .quit = stop};
    int r = dash_run(&args, err, sizeof err);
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
