// quadtether: a quadcopter lowering a package on a winched tether, simulated.
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "commands.h"

#ifndef QT_VERSION
#define QT_VERSION "unknown"
#endif

static const char usage[] =
    "usage: " PROG " [COMMAND] [options]\n"
    "Simulate a quadcopter lowering a package on a winched tether.\n"
    "\n"
    "commands:\n"
    "  run      run the scenario headless, write telemetry CSV and a summary\n"
    "  bench    time model + controller steps\n"
#if defined(QT_HAVE_RENDER)
    "  render   draw the scenario headless into PNG frames or an MP4 video\n"
#else
    "  render   (not built: needs osmesa and libpng)\n"
#endif
    "\n"
    "Every command reads ./config.yaml unless --config FILE is given, and takes\n"
    "--set KEY=VALUE overrides. '" PROG " COMMAND --help' lists a command's options.\n"
    "  --help       this text\n"
    "  --version    the version\n";

int main(int argc, char **argv) {
    if (argc < 2) {
        fputs(usage, stderr);
        return 2;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 || strcmp(cmd, "help") == 0) {
        fputs(usage, stdout);
        return 0;
    }
    if (strcmp(cmd, "--version") == 0) {
        printf(PROG " %s\n", QT_VERSION);
        return 0;
    }
    if (strcmp(cmd, "run") == 0) {
        return cmd_run(argc - 2, argv + 2);
    }
    if (strcmp(cmd, "bench") == 0) {
        return cmd_bench(argc - 2, argv + 2);
    }
    if (strcmp(cmd, "render") == 0) {
#if defined(QT_HAVE_RENDER)
        return cmd_render(argc - 2, argv + 2);
#else
        fprintf(stderr, PROG ": render was not built (it needs osmesa and libpng; reconfigure "
                             "with -Drender=enabled)\n");
        return 2;
#endif
    }
    fprintf(stderr, PROG ": unknown command '%s' (see " PROG " --help)\n", cmd);
    return 2;
}
