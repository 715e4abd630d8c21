// quadtether: a quadcopter lowering a package on a winched tether, simulated.
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "io/outfile.h"

#ifndef QT_VERSION
#define QT_VERSION "unknown"
#endif

static const char usage[] =
    "usage: " PROG " [COMMAND] [options]\n"
    "Simulate a quadcopter lowering a package on a winched tether.\n"
    "\n"
    "commands:\n"
    "  live     fly the scenario in a terminal dashboard and tune the gains (the default\n"
    "           when no command is given)\n"
    "  run      run the scenario headless, write telemetry CSV and a summary\n"
    "  bench    time model + controller steps\n"
    "  campaign fly many randomised flights: violation rates with confidence intervals,\n"
    "           the worst flight of each rule (campaign merge: shards into one result)\n"
#if defined(QT_HAVE_NLOPT)
    "  falsify  search parameter ranges for a flight that breaks a rule\n"
#else
    "  falsify  (not built: needs NLopt)\n"
#endif
    "  verify-net prove the network's commands stay in bounds over a box of inputs, or\n"
    "           find an input that breaks them\n"
    "  verify   prove every flight from a box of initial states keeps the safety rules\n"
    "           (closed-loop reachability), or find one that breaks them\n"
#if defined(QT_HAVE_NN)
    "  export   write the closed loop for other verification tools (ARCH-COMP layout)\n"
#else
    "  export   (not built: needs the network loaders, -Dnn)\n"
#endif
#if defined(QT_HAVE_RENDER)
    "  render   draw the scenario headless into PNG frames or an MP4 video\n"
#else
    "  render   (not built: needs osmesa and libpng)\n"
#endif
    "\n"
    "Every command reads ./config.yaml unless --config FILE is given, and takes\n"
    "--scenario NAME (delivery, swing, heavy, gust, slack; repeatable) and --set KEY=VALUE\n"
    "overrides, and --save-config FILE writes the effective config, which replays the run.\n"
    "'" PROG " COMMAND --help' lists a command's options.\n"
    "  --help       this text\n"
    "  --version    the version\n";

// the one mutable global: the signal that asked the program to stop (0 = none). Only the
// handler writes it; the dashboard polls it and restores the terminal on its way out.
static volatile sig_atomic_t stop_signal;

static void on_stop_signal(int sig) {
    stop_signal = sig;
}

// SIGINT, SIGTERM, SIGHUP and SIGQUIT end the dashboard cleanly. No SA_RESTART, so a wait for
// a key returns at once.
static void catch_stop_signals(void) {
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    static const int sigs[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};
    for (size_t i = 0; i < sizeof sigs / sizeof sigs[0]; i++) {
        sigaction(sigs[i], &sa, NULL);
    }
}

static int live(int argc, char **argv) {
    catch_stop_signals();
    return cmd_live(argc, argv, &stop_signal);
}

// a signal that ends a headless command: its temporary files go, then the signal's default
// action ends the process (a shell sees 128 + the signal)
static void on_end_signal(int sig) {
    io_remove_pending();
    signal(sig, SIG_DFL);
    raise(sig);
}

static void catch_end_signals(void) {
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_end_signal;
    sigfillset(&sa.sa_mask);
    static const int sigs[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE};
    for (size_t i = 0; i < sizeof sigs / sizeof sigs[0]; i++) {
        sigaction(sigs[i], &sa, NULL);
    }
}

// what a command wrote to stdout reached it, or the status says so
static int finish(int rc) {
    char err[256];
    if (io_stdout_finish(err, sizeof err) != 0) {
        if (err[0]) {
            fprintf(stderr, PROG ": %s\n", err);
        }
        return rc == 0 ? 1 : rc;
    }
    return rc;
}

static int command(const char *cmd, int argc, char **argv) {
    catch_end_signals();
    if (strcmp(cmd, "run") == 0) {
        return cmd_run(argc, argv);
    }
    if (strcmp(cmd, "bench") == 0) {
        return cmd_bench(argc, argv);
    }
    if (strcmp(cmd, "campaign") == 0) {
        return cmd_campaign(argc, argv);
    }
    if (strcmp(cmd, "verify-net") == 0) {
        return cmd_verify_net(argc, argv);
    }
    if (strcmp(cmd, "verify") == 0) {
        return cmd_verify(argc, argv);
    }
    if (strcmp(cmd, "export") == 0) {
#if defined(QT_HAVE_NN)
        return cmd_export(argc, argv);
#else
        fprintf(stderr, PROG ": export was not built (it needs protobuf-c, onnx.proto and "
                             "nettle; reconfigure with -Dnn=enabled)\n");
        return 2;
#endif
    }
    if (strcmp(cmd, "falsify") == 0) {
#if defined(QT_HAVE_NLOPT)
        return cmd_falsify(argc, argv);
#else
        fprintf(stderr, PROG ": falsify was not built (it needs NLopt; reconfigure with "
                             "-Dnlopt=enabled)\n");
        return 2;
#endif
    }
#if defined(QT_HAVE_RENDER)
    return cmd_render(argc, argv);
#else
    (void)argc;
    (void)argv;
    fprintf(stderr, PROG ": render was not built (it needs osmesa and libpng; reconfigure "
                         "with -Drender=enabled)\n");
    return 2;
#endif
}

int main(int argc, char **argv) {
    // past a file-size limit a write fails with EFBIG and is reported, instead of a silent kill
    signal(SIGXFSZ, SIG_IGN);
    // no command, or options only: the dashboard
    if (argc < 2 || (strncmp(argv[1], "--", 2) == 0 && strcmp(argv[1], "--help") != 0 &&
                     strcmp(argv[1], "--version") != 0)) {
        return live(argc - 1, argv + 1);
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 || strcmp(cmd, "help") == 0) {
        fputs(usage, stdout);
        return finish(0);
    }
    if (strcmp(cmd, "--version") == 0) {
        printf(PROG " %s\n", QT_VERSION);
        return finish(0);
    }
    if (strcmp(cmd, "live") == 0) {
        return live(argc - 2, argv + 2);
    }
    if (strcmp(cmd, "run") == 0 || strcmp(cmd, "bench") == 0 || strcmp(cmd, "render") == 0 ||
        strcmp(cmd, "campaign") == 0 || strcmp(cmd, "falsify") == 0 ||
        strcmp(cmd, "verify-net") == 0 || strcmp(cmd, "verify") == 0 ||
        strcmp(cmd, "export") == 0) {
        return finish(command(cmd, argc - 2, argv + 2));
    }
    fprintf(stderr, PROG ": unknown command '%s' (see " PROG " --help)\n", cmd);
    return 2;
}
