// quadtether campaign: many randomised flights of one config, their rows, the violation rates
// with confidence intervals, and the worst flight of each broken rule as a replayable overlay;
// campaign merge: shard folders into the result of one campaign.
#include "commands.h"

#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "assure/campaign.h"
#include "assure_cli.h"
#include "cli.h"
#include "config/util.h"
#include "io/outfile.h"

static const char campaign_usage[] =
    "usage: " PROG " campaign --config F [--scenario S] --runs N [--seed S] [--jobs J]\n"
    "                          [--vary KEY=DIST ...] [--shard K/N] [--out DIR]\n"
    "                          [--summary text|json]\n"
    "       " PROG " campaign merge DIR... [--out DIR] [--summary text|json]\n"
    "Fly the scenario N times with sampled parameters and judge every flight by the safety\n"
    "rules: per rule the violation rate with a 95% Clopper-Pearson interval and the\n"
    "distribution of the worst margin, and the worst flight of each broken rule.\n"
    "\n"
    "  --runs N           flights (N >= 1)\n"
    "  --seed S           run i samples its values and flies with seed S + i (default sim.seed)\n"
    "  --jobs J           threads (default: every core); results do not depend on it\n"
    "  --vary KEY=DIST    a numeric config key (list items as --set names them:\n"
    "                     disturbances.gusts[0].x) drawn from uniform(a,b), normal(mu,sigma),\n"
    "                     lognormal(mu,sigma), choice(a,b,...) or int(a,b); repeatable\n"
    "  --shard K/N        fly only the K-th of N slices of the runs (merge them afterwards)\n"
    "  --out DIR          output folder (default campaign): runs.csv, summary.json and\n"
    "                     worst_<rule>.yaml, which replays with run|render|live --config F\n"
    "                     --scenario DIR/worst_<rule>.yaml\n"
    "  --summary FORMAT   text (default) or json on stdout\n"
    "  --config, --scenario, --set as for run\n"
    "\n"
    "Exit status: 0 when the campaign ran to its end (what it found is in the summary:\n"
    "\"all_safe\" in JSON), 1 runtime failure, 2 usage or config error (nothing written).\n";

// --- outputs -------------------------------------------------------------------------------

typedef void (*WriteFn)(FILE *f, const void *arg);

// write one file of the output folder through the output registry
static int write_file(const char *dir, const char *name, WriteFn fn, const void *arg) {
    char path[CFG_PATH_MAX + 64], err[CFG_PATH_MAX + 256];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    IoOut o;
    if (io_out_open(&o, path, 0, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        return 1;
    }
    fn(o.f, arg);
    if (io_out_commit(&o, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        return 1;
    }
    return 0;
}

typedef struct {
    const AssureCampaign *c;
    const AssureRow *rows;
    long n;
    const AssureSummary *s;
    double wall;
    const char *text; // a file's bytes (worst overlays)
    size_t len;
} Out;

static void put_runs(FILE *f, const void *arg) {
    const Out *o = arg;
    assure_runs_write(f, o->c, o->rows, o->n);
}

static void put_summary(FILE *f, const void *arg) {
    const Out *o = arg;
    assure_summary_json(f, o->c, o->s, o->wall);
}

static void put_text(FILE *f, const void *arg) {
    const Out *o = arg;
    fwrite(o->text, 1, o->len, f);
}

static int rows_cmp(const void *a, const void *b) {
    long x = ((const AssureRow *)a)->index, y = ((const AssureRow *)b)->index;
    return (x > y) - (x < y);
}

// runs.csv, summary.json, the worst overlays (worst[k] their texts, NULL: rule not broken; an
// old overlay of that rule goes), then the summary on stdout
static int write_outputs(const char *dir, const AssureCampaign *c, const AssureRow *rows, long n,
                         const AssureSummary *s, double wall, char *const worst[],
                         const size_t worst_len[], bool json) {
    Out o = {.c = c, .rows = rows, .n = n, .s = s, .wall = wall};
    int rc = write_file(dir, "runs.csv", put_runs, &o);
    rc = rc ? rc : write_file(dir, "summary.json", put_summary, &o);
    for (int k = 0; k < SAFETY_RULE_COUNT && rc == 0; k++) {
        char name[64];
        snprintf(name, sizeof name, "worst_%s.yaml", assure_rule_name(k));
        if (worst[k] != NULL) {
            o.text = worst[k];
            o.len = worst_len[k];
            rc = write_file(dir, name, put_text, &o);
        } else {
            char path[CFG_PATH_MAX + 64];
            snprintf(path, sizeof path, "%s/%s", dir, name);
            if (unlink(path) != 0 && errno != ENOENT) {
                fprintf(stderr, PROG ": %s: cannot remove: %s\n", path, strerror(errno));
                rc = 1;
            }
        }
    }
    if (rc != 0) {
        return rc;
    }
    if (json) {
        assure_summary_json(stdout, c, s, wall);
    } else {
        assure_summary_text(stdout, c, s, wall, dir);
    }
    return 0;
}

// --- the campaign --------------------------------------------------------------------------

static void progress_line(long done, long total, void *user) {
    double t0 = *(const double *)user, el = cli_now() - t0;
    double rate = el > 0.0 ? (double)done / el : 0.0;
    double left = rate > 0.0 ? (double)(total - done) / rate : 0.0;
    fprintf(stderr, "\r%ld/%ld runs, %.1f runs/s, %.0f s left   ", done, total, rate, left);
    fflush(stderr);
}

static int parse_shard(const char *text, int *k, int *n) {
    char *end;
    long a = strtol(text, &end, 10);
    if (end == text || *end != '/') {
        return -1;
    }
    const char *p = end + 1;
    long b = strtol(p, &end, 10);
    if (end == p || *end != '\0' || b < 1 || b > 1000000 || a < 1 || a > b) {
        return -1;
    }
    *k = (int)a;
    *n = (int)b;
    return 0;
}

static int campaign(int argc, char **argv) {
    AssureCampaign *c = calloc(1, sizeof *c);
    char **rest = calloc((size_t)argc + 1, sizeof *rest);
    Config *base = malloc(sizeof *base);
    if (c == NULL || rest == NULL || base == NULL) {
        fprintf(stderr, PROG ": out of memory\n");
        free(c);
        free(rest);
        free(base);
        return 1;
    }
    char seed_assign[48]; // campaign.seed=S, lives as long as base
    char note[2048], err[1600];
    int nrest = 0, rc = assure_cli_vary(argc, argv, true, c->vary, &c->nvary, rest, &nrest);
    AssureRow *rows = NULL;
    char *worst[SAFETY_RULE_COUNT] = {0};
    size_t worst_len[SAFETY_RULE_COUNT] = {0};
    bool loaded = false;
    if (rc != 0) {
        goto out;
    }
    CliCommon common = {0};
    const char *runs = NULL, *seed = NULL, *jobs = NULL, *shard = NULL, *dir = "campaign";
    const char *summary = "text";
    const CliOpt opts[] = {
        {"--runs", &runs, NULL},
        {"--seed", &seed, NULL},
        {"--jobs", &jobs, NULL},
        {"--shard", &shard, NULL},
        {"--out", &dir, NULL},
        {"--summary", &summary, NULL},
        {0},
    };
    int pr = cli_parse(nrest, rest, "campaign", campaign_usage, &common, opts);
    if (pr != 0) {
        rc = pr == 1 ? 0 : 2;
        goto out;
    }
    rc = 2;
    long nruns = 0, njobs = sysconf(_SC_NPROCESSORS_ONLN);
    if (runs && cli_long("--runs", runs, &nruns) != 0) {
        goto out;
    }
    if (runs && (nruns < 1 || nruns > 100000000)) {
        fprintf(stderr, PROG ": --runs: expected 1 to 100000000, got %ld\n", nruns);
        goto out;
    }
    if (jobs && (cli_long("--jobs", jobs, &njobs) != 0 || njobs < 1 || njobs > 1024)) {
        if (njobs < 1 || njobs > 1024) {
            fprintf(stderr, PROG ": --jobs: expected 1 to 1024, got '%s'\n", jobs);
        }
        goto out;
    }
    c->shard_k = c->shard_n = 1;
    if (shard && parse_shard(shard, &c->shard_k, &c->shard_n) != 0) {
        fprintf(stderr, PROG ": --shard: expected K/N with 1 <= K <= N, got '%s'\n", shard);
        goto out;
    }
    if (strcmp(summary, "text") != 0 && strcmp(summary, "json") != 0) {
        fprintf(stderr, PROG ": --summary: expected text or json, got '%s'\n", summary);
        goto out;
    }
    rc = assure_cli_base(&common, c->vary, &c->nvary, true, base, &c->hash);
    loaded = true;
    if (rc != 0) {
        goto out;
    }
    rc = 2;
    // the command line, else the config's campaign: section
    nruns = runs ? nruns : base->campaign_runs;
    if (nruns < 1) {
        fprintf(stderr,
                PROG " campaign: --runs N is needed, or campaign.runs in the config (see " PROG
                     " campaign --help)\n");
        goto out;
    }
    c->runs = nruns;
    c->seed = cfg_key_given(base, "campaign.seed") ? base->campaign_seed : base->sim.seed;
    if (seed) {
        char *end;
        errno = 0;
        unsigned long long s = strtoull(seed, &end, 10);
        if (end == seed || *end != '\0' || errno == ERANGE || seed[0] == '-') {
            fprintf(stderr, PROG ": --seed: expected a whole number >= 0, got '%s'\n", seed);
            rc = 2;
            goto out;
        }
        c->seed = s;
    }
    // the flights' configs (and so the worst overlays) hold the seed this campaign used, not
    // sim.seed, which each run replaces with its own
    snprintf(seed_assign, sizeof seed_assign, "campaign.seed=%llu", (unsigned long long)c->seed);
    if (cfg_set_plain(base, seed_assign, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        goto out;
    }
    long first, last;
    assure_slice(nruns, c->shard_k, c->shard_n, &first, &last);
    rows = calloc((size_t)(last > first ? last - first : 1), sizeof *rows);
    if (rows == NULL) {
        fprintf(stderr, PROG ": out of memory\n");
        rc = 1;
        goto out;
    }
    rc = assure_cli_mkdir(dir);
    if (rc != 0) {
        goto out;
    }

    // the flights
    double t0 = cli_now();
    bool tty = isatty(fileno(stderr));
    if (assure_campaign_run(c, base, first, last, (int)njobs, rows, tty ? progress_line : NULL, &t0,
                            note, sizeof note, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        rc = 1;
        goto out;
    }
    double wall = cli_now() - t0;
    if (tty) {
        fputs("\r\033[K", stderr);
    }
    if (note[0]) {
        fprintf(stderr, PROG ": some sampled configs were refused and not flown; the first: %s\n",
                note);
    }
    AssureSummary s;
    if (assure_summarise(rows, last - first, &s) != 0) {
        fprintf(stderr, PROG ": out of memory\n");
        rc = 1;
        goto out;
    }

    // the worst flight of each broken rule, as its effective config
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        long w = s.rule[k].worst;
        if (w < 0) {
            continue;
        }
        Config *cfg = malloc(sizeof *cfg);
        AssureAssign *keep = malloc(sizeof *keep);
        int wr = cfg && keep ? 0 : -1;
        if (wr == 0) {
            const AssureRow *r = &rows[w - first];
            wr = assure_config(base, c->vary, c->nvary, r->values, r->seed, cfg, keep, err,
                               sizeof err);
            wr = wr ? wr : cfg_effective_text(cfg, &worst[k], &worst_len[k], err, sizeof err);
            cfg_fini(cfg);
        } else {
            snprintf(err, sizeof err, "out of memory");
        }
        free(keep);
        free(cfg);
        if (wr != 0) {
            fprintf(stderr, PROG ": worst_%s.yaml: %s\n", assure_rule_name(k), err);
            rc = 1;
            goto out;
        }
    }
    rc = write_outputs(dir, c, rows, last - first, &s, wall, worst, worst_len,
                       strcmp(summary, "json") == 0);

out:
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        free(worst[k]);
    }
    if (loaded) {
        cfg_fini(base);
    }
    free(rows);
    free(base);
    free(rest);
    free(c);
    return rc;
}

// --- merge ---------------------------------------------------------------------------------

// the "wall_s" of a shard's summary.json (0 when it cannot be read)
static double shard_wall(const char *dir) {
    char path[CFG_PATH_MAX + 64], buf[1 << 15];
    snprintf(path, sizeof path, "%s/summary.json", dir);
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        return 0.0;
    }
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    const char *p = strstr(buf, "\"wall_s\": ");
    return p ? strtod(p + 10, NULL) : 0.0;
}

static int merge(int argc, char **argv) {
    const char *dir = "campaign", *summary = "text";
    const char **dirs = calloc((size_t)argc + 1, sizeof *dirs);
    AssureCampaign *c = calloc(1, sizeof *c), *sc = calloc(1, sizeof *sc);
    char *worst[SAFETY_RULE_COUNT] = {0};
    size_t worst_len[SAFETY_RULE_COUNT] = {0};
    AssureRow *all = NULL;
    long nall = 0;
    int ndirs = 0, rc = 2;
    char err[CFG_PATH_MAX * 2 + 256];
    int *owner = NULL; // the folder of each shard
    if (dirs == NULL || c == NULL || sc == NULL) {
        fprintf(stderr, PROG ": out of memory\n");
        rc = 1;
        goto out;
    }
    for (int i = 0; i < argc; i++) {
        const char *v;
        int r;
        if ((r = cli_value(argc, argv, &i, "--out", &v)) != 0) {
            if (r < 0) {
                goto out;
            }
            dir = v;
        } else if ((r = cli_value(argc, argv, &i, "--summary", &v)) != 0) {
            if (r < 0) {
                goto out;
            }
            summary = v;
        } else if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            fputs(campaign_usage, stdout);
            rc = 0;
            goto out;
        } else if (strncmp(argv[i], "--", 2) == 0) {
            fprintf(stderr,
                    PROG " campaign merge: unknown option '%s' (see " PROG " campaign --help)\n",
                    argv[i]);
            goto out;
        } else {
            dirs[ndirs++] = argv[i];
        }
    }
    if (strcmp(summary, "text") != 0 && strcmp(summary, "json") != 0) {
        fprintf(stderr, PROG ": --summary: expected text or json, got '%s'\n", summary);
        goto out;
    }
    if (ndirs == 0) {
        fprintf(stderr, PROG " campaign merge: name the shard folders to merge\n");
        goto out;
    }
    double wall = 0.0;
    for (int d = 0; d < ndirs; d++) {
        char path[CFG_PATH_MAX + 64];
        snprintf(path, sizeof path, "%s/runs.csv", dirs[d]);
        AssureRow *rows;
        long n;
        if (assure_runs_read(path, sc, &rows, &n, err, sizeof err) != 0) {
            fprintf(stderr, PROG ": %s\n", err);
            goto out;
        }
        bool same = d == 0 || (sc->hash == c->hash && sc->runs == c->runs && sc->seed == c->seed &&
                               sc->shard_n == c->shard_n && sc->nvary == c->nvary);
        for (int j = 0; same && d > 0 && j < c->nvary; j++) {
            same = strcmp(sc->vary[j].text, c->vary[j].text) == 0;
        }
        if (!same) {
            fprintf(stderr,
                    PROG ": %s: from a different campaign than %s (config %016" PRIx64
                         ", %ld runs, seed %" PRIu64 ", %d shards against config %016" PRIx64
                         ", %ld runs, seed %" PRIu64 ", %d shards)\n",
                    path, dirs[0], sc->hash, sc->runs, sc->seed, sc->shard_n, c->hash, c->runs,
                    c->seed, c->shard_n);
            free(rows);
            goto out;
        }
        if (d == 0) {
            *c = *sc;
            owner = malloc((size_t)c->shard_n * sizeof *owner);
            if (owner == NULL) {
                fprintf(stderr, PROG ": out of memory\n");
                free(rows);
                rc = 1;
                goto out;
            }
            for (int k = 0; k < c->shard_n; k++) {
                owner[k] = -1;
            }
        }
        if (owner[sc->shard_k - 1] >= 0) {
            fprintf(stderr, PROG ": %s: shard %d/%d is also in %s\n", path, sc->shard_k,
                    sc->shard_n, dirs[owner[sc->shard_k - 1]]);
            free(rows);
            goto out;
        }
        owner[sc->shard_k - 1] = d;
        long first, last;
        assure_slice(c->runs, sc->shard_k, sc->shard_n, &first, &last);
        bool whole = n == last - first;
        for (long i = 0; whole && i < n; i++) {
            whole = rows[i].index == first + i;
        }
        if (!whole) {
            fprintf(stderr, PROG ": %s: shard %d/%d should hold runs %ld to %ld, one row each\n",
                    path, sc->shard_k, sc->shard_n, first, last - 1);
            free(rows);
            goto out;
        }
        AssureRow *g = realloc(all, (size_t)(nall + n + 1) * sizeof *g);
        if (g == NULL) {
            fprintf(stderr, PROG ": out of memory\n");
            free(rows);
            rc = 1;
            goto out;
        }
        all = g;
        memcpy(all + nall, rows, (size_t)n * sizeof *rows);
        nall += n;
        free(rows);
        wall += shard_wall(dirs[d]);
    }
    for (int k = 0; k < c->shard_n; k++) {
        if (owner[k] < 0) {
            fprintf(stderr, PROG ": shard %d/%d is missing: name every shard's folder\n", k + 1,
                    c->shard_n);
            goto out;
        }
    }
    qsort(all, (size_t)nall, sizeof *all, rows_cmp);
    AssureSummary s;
    if (assure_summarise(all, nall, &s) != 0) {
        fprintf(stderr, PROG ": out of memory\n");
        rc = 1;
        goto out;
    }
    // each worst overlay from the shard that flew that run
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        long w = s.rule[k].worst;
        if (w < 0) {
            continue;
        }
        int shard = 0;
        for (int q = 1; q <= c->shard_n; q++) {
            long first, last;
            assure_slice(c->runs, q, c->shard_n, &first, &last);
            shard = w >= first && w < last ? q : shard;
        }
        char path[CFG_PATH_MAX + 64];
        snprintf(path, sizeof path, "%s/worst_%s.yaml", dirs[owner[shard - 1]],
                 assure_rule_name(k));
        worst[k] = cfg_read_all(path, &worst_len[k], err, sizeof err);
        if (worst[k] == NULL) {
            fprintf(stderr, PROG ": %s\n", err);
            rc = 1;
            goto out;
        }
    }
    c->shard_k = c->shard_n = 1;
    rc = assure_cli_mkdir(dir);
    if (rc == 0) {
        rc = write_outputs(dir, c, all, nall, &s, wall, worst, worst_len,
                           strcmp(summary, "json") == 0);
    }

out:
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        free(worst[k]);
    }
    free(owner);
    free(all);
    free(sc);
    free(c);
    free(dirs);
    return rc;
}

int cmd_campaign(int argc, char **argv) {
    if (argc > 0 && strcmp(argv[0], "merge") == 0) {
        return merge(argc - 1, argv + 1);
    }
    return campaign(argc, argv);
}
