// quadtether run: the scenario headless, as fast as the machine allows, with CSV telemetry
// and a summary.
#include "commands.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "report.h"

static const char run_usage[] =
    "usage: " PROG " run [options]\n"
    "Run the scenario of the config file headless and print a summary.\n"
    "\n"
    "  --config FILE      config file (default ./config.yaml)\n"
    "  --duration S       simulated time [s] (default sim.duration)\n"
    "  --inputs CSV       replay actuator commands t,T1,T2,T3,T4,u_l (implies open loop)\n"
    "  --scenario NAME    lay scenarios/NAME.yaml over the config (delivery, swing, heavy,\n"
    "                     gust, slack) or a scenario file; repeat to lay several, later wins\n"
    "  --csv FILE         write telemetry to FILE ('-' for stdout); the events go beside it\n"
    "                     in FILE's name with .events.csv\n"
    "  --events FILE      write the events (kind,severity,start,end,peak,unit) to FILE\n"
    "  --log-every N      steps between telemetry rows (default 1)\n"
    "  --set KEY=VALUE    override a config key, e.g. --set model.m_p=0.8 (repeatable); VALUE\n"
    "                     is YAML ('[a, b]', '{t: 1, x: 2}'), KEY may name a list item as\n"
    "                     messages do: --set disturbances.gusts[0].x=8\n"
    "  --save-config FILE write the effective config (every key, lists in full, absolute paths)\n"
    "                     to FILE ('-' for stdout); --config FILE alone replays the run\n"
    "  --summary FORMAT   text (default) or json\n"
    "  --quiet            no summary\n"
    "  --help             this text\n"
    "\n"
    "Exit status: 0 success, 1 runtime failure (divergence, tension iteration), 2 usage or\n"
    "config error.\n";

// --- output files ----------------------------------------------------------------------

// a file written under a temporary name beside its final one and renamed when complete,
// or stdout
typedef struct {
    FILE *f;
    const char *path; // final name, or NULL for stdout
    char tmp[CFG_PATH_MAX + 16];
} OutFile;

static int out_open(OutFile *o, const char *path) {
    *o = (OutFile){0};
    if (strcmp(path, "-") == 0) {
        o->f = stdout;
        return 0;
    }
    o->path = path;
    snprintf(o->tmp, sizeof o->tmp, "%s.XXXXXX", path);
    int fd = mkstemp(o->tmp);
    if (fd < 0 || (o->f = fdopen(fd, "w")) == NULL) {
        fprintf(stderr, PROG ": %s: cannot write: %s\n", path, strerror(errno));
        if (fd >= 0) {
            close(fd);
            unlink(o->tmp);
        }
        return -1;
    }
    return 0;
}

// finish the file; on failure or when !keep, nothing is left under the final name
static int out_close(OutFile *o, bool keep) {
    if (o->f == NULL) {
        return 0;
    }
    bool ok = fflush(o->f) == 0 && !ferror(o->f);
    int saved = errno;
    if (o->path == NULL) {
        o->f = NULL;
        if (!ok) {
            fprintf(stderr, PROG ": writing to stdout failed: %s\n", strerror(saved));
        }
        return ok ? 0 : -1;
    }
    ok = fclose(o->f) == 0 && ok;
    o->f = NULL;
    if (ok && keep && rename(o->tmp, o->path) == 0) {
        return 0;
    }
    saved = ok ? errno : saved;
    unlink(o->tmp);
    if (keep) {
        fprintf(stderr, PROG ": %s: cannot write: %s\n", o->path, strerror(saved));
    }
    return keep ? -1 : 0;
}

// run.csv -> run.events.csv (the extension, if any, replaced)
static void events_name(const char *csv, char *out, size_t n) {
    const char *slash = strrchr(csv, '/'), *dot = strrchr(csv, '.');
    size_t stem = dot && (!slash || dot > slash) ? (size_t)(dot - csv) : strlen(csv);
    snprintf(out, n, "%.*s.events.csv", (int)stem, csv);
}

// --- the command -------------------------------------------------------------------------

int cmd_run(int argc, char **argv) {
    CliCommon common = {0};
    const char *csv = NULL, *inputs = NULL, *duration = NULL, *summary = "text", *events = NULL;
    const char *every = NULL;
    bool quiet = false;
    const CliOpt opts[] = {
        {"--duration", &duration, NULL},
        {"--inputs", &inputs, NULL},
        {"--csv", &csv, NULL},
        {"--events", &events, NULL},
        {"--log-every", &every, NULL},
        {"--summary", &summary, NULL},
        {"--quiet", NULL, &quiet},
        {"-q", NULL, &quiet},
        {0},
    };
    int pr = cli_parse(argc, argv, "run", run_usage, &common, opts);
    if (pr != 0) {
        return pr == 1 ? 0 : 2;
    }
    long log_every = 1;
    if (every && (cli_long("--log-every", every, &log_every) != 0 || log_every < 1)) {
        fprintf(stderr, PROG ": --log-every: must be a whole number >= 1, got '%s'\n", every);
        return 2;
    }
    if (strcmp(summary, "text") != 0 && strcmp(summary, "json") != 0) {
        fprintf(stderr, PROG ": --summary: expected text or json, got '%s'\n", summary);
        return 2;
    }

    // command-line overrides go through the same checks as the file
    char dur_set[96];
    const char *extra[3] = {NULL, NULL, NULL};
    int ne = 0;
    if (duration) {
        double d;
        if (cli_double("--duration", duration, &d) != 0) {
            return 2;
        }
        snprintf(dur_set, sizeof dur_set, "sim.duration=%s", duration);
        extra[ne++] = dur_set;
    }
    if (inputs) {
        extra[ne++] = "controller.type=open_loop";
    }
    Config cfg;
    int rc = cli_load_config(&common, extra, inputs, &cfg);
    if (rc != 0) {
        return rc;
    }

    Sim *sim = malloc(sizeof *sim);
    if (sim == NULL) {
        fprintf(stderr, PROG ": out of memory\n");
        cfg_fini(&cfg);
        return 1;
    }
    if (sim_init(sim, &cfg.sim) != 0) {
        fprintf(stderr, PROG ": %s: %s\n", cfg.path, sim->reason);
        free(sim);
        cfg_fini(&cfg);
        return 2;
    }

    // the events file: named, or beside the telemetry
    char evname[CFG_PATH_MAX + 16];
    if (events == NULL && csv && strcmp(csv, "-") != 0) {
        events_name(csv, evname, sizeof evname);
        events = evname;
    }
    OutFile tel = {0}, evf = {0};
    if ((csv && out_open(&tel, csv) != 0) || (events && out_open(&evf, events) != 0)) {
        out_close(&tel, false);
        free(sim);
        cfg_fini(&cfg);
        return 1;
    }
    if (tel.f) {
        static char buf[1 << 16];
        setvbuf(tel.f, buf, _IOFBF, sizeof buf);
        report_csv_header(tel.f);
    }

    long total = sim_steps_total(sim);
    double t0 = cli_now();
    for (;;) {
        if (tel.f && sim->step % log_every == 0) {
            report_csv_row(tel.f, sim);
        }
        if (sim->step >= total || sim_step(sim) != SIM_OK) {
            break;
        }
    }
    double wall = cli_now() - t0;

    rc = 0;
    if (evf.f) {
        report_events_csv(evf.f, sim);
    }
    if (out_close(&tel, true) != 0 || out_close(&evf, true) != 0) {
        rc = 1;
    }
    if (sim->status != SIM_OK) {
        fprintf(stderr, PROG ": run stopped: %s\n", sim->reason);
        rc = 1;
    }
    if (!quiet) {
        FILE *out = csv && strcmp(csv, "-") == 0 ? stderr : stdout;
        ReportInfo info = {
            .config = cfg.path,
            .scenario = cfg.scenario_path,
            .name = cfg.scenario_name,
            .description = cfg.scenario_text,
            .wall = wall,
        };
        if (strcmp(summary, "json") == 0) {
            report_summary_json(out, sim, &info);
        } else {
            report_summary_text(out, sim, &info);
        }
    }
    free(sim);
    cfg_fini(&cfg);
    return rc;
}
