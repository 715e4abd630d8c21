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
    "  --csv FILE         write telemetry to FILE ('-' for stdout)\n"
    "  --log-every N      steps between telemetry rows (default 1)\n"
    "  --set KEY=VALUE    override a config key, e.g. --set model.m_p=0.8 (repeatable)\n"
    "  --summary FORMAT   text (default) or json\n"
    "  --quiet            no summary\n"
    "  --help             this text\n"
    "\n"
    "Exit status: 0 success, 1 runtime failure (divergence, tension iteration), 2 usage or\n"
    "config error.\n";

// --- telemetry -------------------------------------------------------------------------

typedef struct {
    FILE *f;
    const char *path; // final name, or NULL for stdout
    char tmp[CFG_PATH_MAX + 16];
} Telemetry;

static int tel_open(Telemetry *t, const char *path) {
    *t = (Telemetry){0};
    if (strcmp(path, "-") == 0) {
        t->f = stdout;
    } else {
        // a temporary name beside the final one, renamed when complete
        t->path = path;
        snprintf(t->tmp, sizeof t->tmp, "%s.XXXXXX", path);
        int fd = mkstemp(t->tmp);
        if (fd < 0 || (t->f = fdopen(fd, "w")) == NULL) {
            fprintf(stderr, PROG ": %s: cannot write: %s\n", path, strerror(errno));
            if (fd >= 0) {
                close(fd);
                unlink(t->tmp);
            }
            return -1;
        }
    }
    static char buf[1 << 16];
    setvbuf(t->f, buf, _IOFBF, sizeof buf);
    report_csv_header(t->f);
    return 0;
}

// finish the file; on failure or when !keep, nothing is left under the final name
static int tel_close(Telemetry *t, bool keep) {
    if (t->f == NULL) {
        return 0;
    }
    bool ok = fflush(t->f) == 0 && !ferror(t->f);
    int saved = errno;
    if (t->path == NULL) {
        t->f = NULL;
        if (!ok) {
            fprintf(stderr, PROG ": writing telemetry to stdout failed: %s\n", strerror(saved));
        }
        return ok ? 0 : -1;
    }
    ok = fclose(t->f) == 0 && ok;
    t->f = NULL;
    if (ok && keep && rename(t->tmp, t->path) == 0) {
        return 0;
    }
    saved = ok ? errno : saved;
    unlink(t->tmp);
    if (keep) {
        fprintf(stderr, PROG ": %s: cannot write: %s\n", t->path, strerror(saved));
    }
    return keep ? -1 : 0;
}

// --- the command -------------------------------------------------------------------------

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int cmd_run(int argc, char **argv) {
    CliCommon common = {0};
    const char *csv = NULL, *inputs = NULL, *duration = NULL, *summary = "text";
    long log_every = 1;
    bool quiet = false;

    for (int i = 0; i < argc; i++) {
        const char *v;
        int r;
        if ((r = cli_common(argc, argv, &i, &common)) != 0) {
            if (r < 0) {
                return 2;
            }
        } else if ((r = cli_value(argc, argv, &i, "--duration", &v)) != 0) {
            if (r < 0) {
                return 2;
            }
            duration = v;
        } else if ((r = cli_value(argc, argv, &i, "--inputs", &v)) != 0) {
            if (r < 0) {
                return 2;
            }
            inputs = v;
        } else if ((r = cli_value(argc, argv, &i, "--csv", &v)) != 0) {
            if (r < 0) {
                return 2;
            }
            csv = v;
        } else if ((r = cli_value(argc, argv, &i, "--log-every", &v)) != 0) {
            if (r < 0 || cli_long("--log-every", v, &log_every) != 0) {
                return 2;
            }
            if (log_every < 1) {
                fprintf(stderr, PROG ": --log-every: must be >= 1, got %ld\n", log_every);
                return 2;
            }
        } else if ((r = cli_value(argc, argv, &i, "--summary", &v)) != 0) {
            if (r < 0) {
                return 2;
            }
            if (strcmp(v, "text") != 0 && strcmp(v, "json") != 0) {
                fprintf(stderr, PROG ": --summary: expected text or json, got '%s'\n", v);
                return 2;
            }
            summary = v;
        } else if (strcmp(argv[i], "--quiet") == 0 || strcmp(argv[i], "-q") == 0) {
            quiet = true;
        } else if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            fputs(run_usage, stdout);
            return 0;
        } else {
            fprintf(stderr, PROG " run: unknown option '%s' (see " PROG " run --help)\n", argv[i]);
            return 2;
        }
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

    Telemetry tel = {0};
    if (csv && tel_open(&tel, csv) != 0) {
        free(sim);
        cfg_fini(&cfg);
        return 1;
    }

    long total = sim_steps_total(sim);
    double t0 = now_s();
    for (;;) {
        if (tel.f && sim->step % log_every == 0) {
            report_csv_row(tel.f, sim);
        }
        if (sim->step >= total || sim_step(sim) != SIM_OK) {
            break;
        }
    }
    double wall = now_s() - t0;

    rc = 0;
    if (tel_close(&tel, true) != 0) {
        rc = 1;
    }
    if (sim->status != SIM_OK) {
        fprintf(stderr, PROG ": run stopped: %s\n", sim->reason);
        rc = 1;
    }
    if (!quiet) {
        FILE *out = csv && strcmp(csv, "-") == 0 ? stderr : stdout;
        ReportInfo info = {.config = cfg.path, .wall = wall, .tension_max = cfg.sim.safety.tension_max};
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
