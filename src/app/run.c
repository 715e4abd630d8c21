// quadtether run: the scenario headless, as fast as the machine allows, with CSV telemetry
// and a summary.
#include "commands.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli.h"
#include "io/outfile.h"
#include "report.h"
#include "session_cli.h"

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
    "  --replay FILE      replay a live session (sessions/*.yaml): its config and every\n"
    "                     command at the step it was applied; --csv gives the telemetry the\n"
    "                     dashboard's --csv wrote, byte for byte\n"
    "  --replay-config F  replay the session's commands over config F instead of its own\n"
    "  --summary FORMAT   text (default) or json\n"
    "  --quiet            no summary\n"
    "  --help             this text\n"
    "\n"
    "Exit status: 0 success, 1 runtime failure (divergence, tension iteration, a write\n"
    "error), 2 usage or config error.\n";

// --- output files ----------------------------------------------------------------------

// run.csv -> run.events.csv (the extension, if any, replaced)
static void events_name(const char *csv, char *out, size_t n) {
    const char *slash = strrchr(csv, '/'), *dot = strrchr(csv, '.');
    size_t stem = dot && (!slash || dot > slash) ? (size_t)(dot - csv) : strlen(csv);
    snprintf(out, n, "%.*s.events.csv", (int)stem, csv);
}

// a replayed session's telemetry: a row for every new state (after each step and each reset)
typedef struct {
    IoOut *tel;
    bool failed;
} ReplayRows;

static void replay_row(void *user, const Sim *sim) {
    ReplayRows *rr = user;
    if (rr->tel->f && !rr->failed) {
        report_csv_row(rr->tel->f, sim);
        rr->failed = io_out_failed(rr->tel);
    }
}

// --- the command -------------------------------------------------------------------------

int cmd_run(int argc, char **argv) {
    CliCommon common = {0};
    const char *csv = NULL, *inputs = NULL, *duration = NULL, *summary = "text", *events = NULL;
    const char *every = NULL;
    bool quiet = false;
    SessCliOpts so = {0};
    const CliOpt opts[] = {
        {"--replay", &so.replay, NULL},
        {"--replay-config", &so.config, NULL},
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

    if (sess_cli_refuse(&so, &common) != 0) {
        return 2;
    }
    if (so.replay && (duration || inputs || every)) {
        fprintf(stderr,
                PROG ": --%s does not go with --replay: the session says how long it "
                     "ran and what flew\n",
                duration ? "duration"
                : inputs ? "inputs"
                         : "log-every");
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
    Session session = {0};
    int rc = so.replay ? sess_cli_load(&so, NULL, &session, &cfg)
                       : cli_load_config(&common, extra, inputs, &cfg, NULL);
    if (rc != 0) {
        return rc;
    }

    // one clean-up ladder: each label undoes what was set up before it
    char err[CFG_PATH_MAX + 256];
    IoOut tel = {0}, evf = {0};
    Sim *sim = malloc(sizeof *sim);
    if (sim == NULL) {
        fprintf(stderr, PROG ": out of memory\n");
        rc = 1;
        goto out_cfg;
    }
    if (sim_init(sim, &cfg.sim) != 0) {
        fprintf(stderr, PROG ": %s: %s\n", cfg.path, sim->reason);
        rc = 2;
        goto out_sim;
    }

    // the telemetry, then the events: named, or beside a telemetry file (not a device or FIFO)
    if (csv && io_out_open(&tel, csv, 0, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        rc = 1;
        goto out_sim;
    }
    char evname[CFG_PATH_MAX + 16];
    if (events == NULL && csv && io_out_renames(&tel)) {
        events_name(csv, evname, sizeof evname);
        events = evname;
    }
    if (events && io_out_open(&evf, events, 0, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        rc = 1;
        goto out_tel;
    }
    if (tel.f) {
        static char buf[1 << 16];
        setvbuf(tel.f, buf, _IOFBF, sizeof buf);
        report_csv_header(tel.f, sim);
    }

    // a write error (full disk, file-size limit) stops the run at once
    long total = sim_steps_total(sim);
    double t0 = cli_now();
    bool write_failed = false;
    if (so.replay) {
        // the session's steps, its commands applied between them as the dashboard applied them
        ReplayRows rr = {.tel = &tel};
        if (tel.f) {
            report_csv_row(tel.f, sim);
            rr.failed = io_out_failed(&tel);
        }
        SessPlay play;
        sess_play_init(&play, &session, NULL, replay_row, &rr);
        sess_play_until(&play, sim, session.end);
        write_failed = rr.failed;
    }
    for (; !so.replay;) {
        if (tel.f && sim->step % log_every == 0) {
            report_csv_row(tel.f, sim);
            if (io_out_failed(&tel)) {
                write_failed = true;
                break;
            }
        }
        if (sim->step >= total || sim_step(sim) != SIM_OK) {
            break;
        }
    }
    double wall = cli_now() - t0;

    rc = 0;
    if (io_out_commit(&tel, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        rc = 1;
        write_failed = true;
    }
    if (write_failed) {
        goto out_evf; // no events and no summary of a run cut short by its output
    }
    if (evf.f) {
        report_events_csv(evf.f, sim);
    }
    if (io_out_commit(&evf, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        rc = 1;
    }
    if (sim->status != SIM_OK) {
        fprintf(stderr, PROG ": run stopped: %s\n", sim->reason);
        rc = 1;
    }
    if (!quiet) {
        // the summary goes to stdout, or to stderr when the CSV takes stdout
        IoOut sum = {0};
        bool to_stdout = !(csv && strcmp(csv, "-") == 0);
        if (to_stdout) {
            io_out_open(&sum, "-", 0, err, sizeof err);
        }
        FILE *out = to_stdout ? sum.f : stderr;
        ReportInfo info = {
            .config = cfg.path,
            .scenario = cfg.scenario_path,
            .name = cfg.scenario_name,
            .description = cfg.scenario_text,
            .wall = wall,
            .model = cfg.nn_model_path,
            .nn = cfg.net != NULL ? &cfg.nn_info : NULL,
        };
        if (strcmp(summary, "json") == 0) {
            report_summary_json(out, sim, &info);
        } else {
            report_summary_text(out, sim, &info);
            if (so.replay) {
                char line[2 * SESS_PATH_MAX];
                sess_cli_describe(&so, &session, line, sizeof line);
                fprintf(out, "replayed %s\n", line);
            }
        }
        if (to_stdout && io_out_commit(&sum, err, sizeof err) != 0) {
            fprintf(stderr, PROG ": %s\n", err);
            rc = 1;
        }
    }

out_evf:
    io_out_abort(&evf);
out_tel:
    io_out_abort(&tel);
out_sim:
    free(sim);
out_cfg:
    cfg_fini(&cfg);
    sess_free(&session);
    return rc;
}
