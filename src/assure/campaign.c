#include "campaign.h"

#include <errno.h>
#include <inttypes.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/simbatch.h"
#include "io/json.h"
#include "stats.h"

void assure_slice(long runs, int k, int n, long *first, long *last) {
    *first = (long)((long long)runs * (k - 1) / n);
    *last = (long)((long long)runs * k / n);
}

// --- flying the runs -----------------------------------------------------------------------

typedef struct {
    const AssureCampaign *c;
    const Config *base;
    long first, last;
    long block; // runs a thread takes at a time (at most BLOCK)
    AssureRow *rows;
    atomic_long next, done;
    pthread_mutex_t lock; // the note
    char *note;
    size_t notesz;
} Pool;

// most runs a thread takes at a time and steps together
#define BLOCK 64

// a thread's memory: the configs of a block's runs (each must outlive its flight), and one
// Sim for a run flown alone
typedef struct {
    Config cfg[BLOCK];
    AssureAssign keep[BLOCK];
    SimDef defs[BLOCK];
    long run[BLOCK]; // the run of each config
    Sim sim;
} Block;

// a run that cannot fly: its message into the note, when the note is empty
static void refuse(Pool *p, long i, const char *err) {
    pthread_mutex_lock(&p->lock);
    if (p->note[0] == '\0') {
        snprintf(p->note, p->notesz, "run %ld: %s", i, err);
    }
    pthread_mutex_unlock(&p->lock);
}

// run i's row begun: its index, seed and values
static AssureRow *row_begin(Pool *p, long i) {
    const AssureCampaign *c = p->c;
    AssureRow *r = &p->rows[i - p->first];
    memset(r, 0, sizeof *r);
    r->index = i;
    r->seed = c->seed + (uint64_t)i;
    assure_sample(c->vary, c->nvary, c->seed, i, r->values);
    return r;
}

// the config of run i into cfg; false (the run refused) when its sampled values are not
static bool run_config(Pool *p, long i, Config *cfg, AssureAssign *keep) {
    const AssureCampaign *c = p->c;
    const AssureRow *r = &p->rows[i - p->first];
    char err[1600];
    if (assure_config(p->base, c->vary, c->nvary, r->values, r->seed, cfg, keep, err, sizeof err) !=
        0) {
        cfg_fini(cfg);
        refuse(p, i, err);
        return false;
    }
    return true;
}

// run i alone on the block's Sim (its config in cfg)
static void run_alone(Pool *p, long i, const Config *cfg, Sim *sim) {
    AssureRow *r = &p->rows[i - p->first];
    char err[1600];
    r->valid = assure_fly(cfg, sim, &r->res, err, sizeof err) == 0;
    if (!r->valid) {
        refuse(p, i, err);
    }
}

// runs [first, last) stepped together in one batch; where the batch cannot be set up (a
// definition sim_init refuses), each flies alone and the refusal is that run's
static void run_block(Pool *p, long first, long last, Block *blk) {
    int nb = 0;
    for (long i = first; i < last; i++) {
        row_begin(p, i);
        if (run_config(p, i, &blk->cfg[nb], &blk->keep[nb])) {
            blk->defs[nb] = blk->cfg[nb].sim;
            blk->run[nb++] = i;
        }
    }
    SimBatch b;
    char err[1600];
    bool batched = nb > 0 && !p->c->one_by_one &&
                   simbatch_init(&b, blk->defs, nb, SIMBATCH_PATH_AUTO, err, sizeof err) == 0;
    if (batched && simbatch_track(&b) != 0) {
        simbatch_free(&b); // no memory for the tracking: the runs fly alone instead
        batched = false;
    }
    if (!batched) {
        for (int k = 0; k < nb; k++) {
            run_alone(p, blk->run[k], &blk->cfg[k], &blk->sim);
        }
    } else {
        simbatch_run(&b, LONG_MAX);
        for (int k = 0; k < nb; k++) {
            AssureRow *r = &p->rows[blk->run[k] - p->first];
            const SimBatchWorst *w = simbatch_worst(&b, k);
            r->valid = true;
            memcpy(r->res.margin, w->margin, sizeof r->res.margin);
            memcpy(r->res.norm, w->norm, sizeof r->res.norm);
            assure_judge(simbatch_sim(&b, k), &r->res);
        }
        simbatch_free(&b);
    }
    for (int k = 0; k < nb; k++) {
        cfg_fini(&blk->cfg[k]);
    }
}

static void *worker(void *arg) {
    Pool *p = arg;
    Block *blk = malloc(sizeof *blk);
    for (;;) {
        long first = atomic_fetch_add(&p->next, p->block);
        if (first >= p->last) {
            break;
        }
        long last = p->last - first < p->block ? p->last : first + p->block;
        if (blk == NULL) {
            // out of memory: the runs are refused, the others go on
            for (long i = first; i < last; i++) {
                row_begin(p, i);
                refuse(p, i, "out of memory for a block of runs");
            }
        } else {
            run_block(p, first, last, blk);
        }
        atomic_fetch_add(&p->done, last - first);
    }
    free(blk);
    return NULL;
}

int assure_campaign_run(const AssureCampaign *c, const Config *base, long first, long last,
                        int jobs, AssureRow *rows, AssureProgress progress, void *user, char *note,
                        size_t notesz, char *err, size_t errsz) {
    Pool p = {.c = c,
              .base = base,
              .first = first,
              .last = last,
              .rows = rows,
              .note = note,
              .notesz = notesz};
    note[0] = '\0';
    atomic_init(&p.next, first);
    atomic_init(&p.done, 0);
    pthread_mutex_init(&p.lock, NULL);
    long total = last - first;
    if (jobs < 1) {
        jobs = 1;
    }
    if (jobs > total) {
        jobs = total > 0 ? (int)total : 1;
    }
    // about four blocks a thread, so that the threads end together, in whole packs of four
    p.block = (total + 4 * jobs - 1) / (4 * jobs);
    p.block = p.block < BLOCK ? (p.block + 3) / 4 * 4 : BLOCK;
    pthread_t *th = calloc((size_t)jobs, sizeof *th);
    int started = 0, rc = 0;
    for (; th && started < jobs; started++) {
        int e = pthread_create(&th[started], NULL, worker, &p);
        if (e != 0) {
            snprintf(err, errsz, "cannot start a thread: %s", strerror(e));
            break;
        }
    }
    if (started == 0) {
        // no thread at all: fly them here
        if (th == NULL) {
            snprintf(err, errsz, "out of memory");
        }
        rc = -1;
    } else {
        // a short sleep keeps the wall time honest; the progress every 0.25 s
        for (long polls = 1; atomic_load(&p.done) < total; polls++) {
            struct timespec ts = {0, 10000000L};
            nanosleep(&ts, NULL);
            if (progress && polls % 25 == 0) {
                progress(atomic_load(&p.done), total, user);
            }
        }
        for (int t = 0; t < started; t++) {
            pthread_join(th[t], NULL);
        }
    }
    free(th);
    pthread_mutex_destroy(&p.lock);
    return rc;
}

// --- runs.csv ------------------------------------------------------------------------------

// a number that reads back to the same double; empty for NAN
static void put_num(FILE *f, double v) {
    if (isnan(v)) {
        return;
    }
    fprintf(f, "%.17g", v);
}

void assure_runs_write(FILE *f, const AssureCampaign *c, const AssureRow *rows, long n) {
    fprintf(f,
            "# quadtether campaign runs %d, config %016" PRIx64 ", runs %ld, seed %" PRIu64
            ", shard %d/%d\n",
            ASSURE_RUNS_FORMAT, c->hash, c->runs, c->seed, c->shard_k, c->shard_n);
    for (int j = 0; j < c->nvary; j++) {
        fprintf(f, "# vary %s\n", c->vary[j].text);
    }
    fputs("index,seed", f);
    for (int j = 0; j < c->nvary; j++) {
        fprintf(f, ",%s", c->vary[j].key);
    }
    fputs(",status", f);
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        fprintf(f, ",%s_violations", assure_rule_name(k));
    }
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        fprintf(f, ",%s_margin", assure_rule_name(k));
    }
    fputs(",any_margin,touchdown_error,touchdown_speed,max_swing,max_tension\n", f);
    for (long i = 0; i < n; i++) {
        const AssureRow *r = &rows[i];
        fprintf(f, "%ld,%" PRIu64, r->index, r->seed);
        for (int j = 0; j < c->nvary; j++) {
            fputc(',', f);
            put_num(f, r->values[j]);
        }
        fprintf(f, ",%s", r->valid ? sim_status_info[r->res.status].name : "invalid");
        for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
            if (r->valid) {
                fprintf(f, ",%lu", r->res.violations[k]);
            } else {
                fputc(',', f);
            }
        }
        const double *more[] = {&r->res.norm_any, &r->res.touchdown_error, &r->res.touchdown_speed,
                                &r->res.max_swing, &r->res.max_tension};
        for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
            fputc(',', f);
            put_num(f, r->valid ? r->res.margin[k] : NAN);
        }
        for (size_t k = 0; k < sizeof more / sizeof more[0]; k++) {
            fputc(',', f);
            put_num(f, r->valid ? *more[k] : NAN);
        }
        fputc('\n', f);
    }
}

// the next comma-separated field of *p (NUL-terminating it in place)
static char *field(char **p) {
    char *s = *p;
    if (s == NULL) {
        return NULL;
    }
    char *comma = strchr(s, ',');
    if (comma) {
        *comma = '\0';
        *p = comma + 1;
    } else {
        *p = NULL;
    }
    return s;
}

static int num_field(char **p, double *v) {
    char *s = field(p);
    if (s == NULL) {
        return -1;
    }
    if (s[0] == '\0') {
        *v = NAN;
        return 0;
    }
    char *end;
    errno = 0;
    *v = strtod(s, &end);
    return end == s || *end != '\0' ? -1 : 0;
}

int assure_runs_read(const char *path, AssureCampaign *c, AssureRow **rows, long *n, char *err,
                     size_t errsz) {
    *rows = NULL;
    *n = 0;
    memset(c, 0, sizeof *c);
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        snprintf(err, errsz, "%s: cannot read: %s", path, strerror(errno));
        return -1;
    }
    char line[8192];
    long lineno = 0, cap = 0;
    int rc = -1, format = 0;
    AssureRow *out = NULL;
    if (fgets(line, sizeof line, f) == NULL ||
        sscanf(line,
               "# quadtether campaign runs %d, config %" SCNx64 ", runs %ld, seed %" SCNu64
               ", shard %d/%d",
               &format, &c->hash, &c->runs, &c->seed, &c->shard_k, &c->shard_n) != 6) {
        snprintf(err, errsz, "%s:1: not a campaign's runs.csv", path);
        goto out;
    }
    lineno = 1;
    if (c->runs < 1 || c->shard_n < 1 || c->shard_k < 1 || c->shard_k > c->shard_n) {
        snprintf(err, errsz, "%s:1: runs or shard out of range", path);
        goto out;
    }
    if (format != ASSURE_RUNS_FORMAT) {
        snprintf(err, errsz, "%s:1: runs.csv format %d, this program reads %d", path, format,
                 ASSURE_RUNS_FORMAT);
        goto out;
    }
    bool header = false;
    while (fgets(line, sizeof line, f) != NULL) {
        lineno++;
        line[strcspn(line, "\n")] = '\0';
        if (strncmp(line, "# vary ", 7) == 0) {
            char verr[512];
            if (c->nvary == VARY_MAX ||
                vary_parse(line + 7, &c->vary[c->nvary], false, verr, sizeof verr) != 0) {
                snprintf(err, errsz, "%s:%ld: a varied key this program cannot read", path, lineno);
                goto out;
            }
            c->nvary++;
            continue;
        }
        if (!header) {
            header = strncmp(line, "index,seed", 10) == 0;
            if (!header) {
                snprintf(err, errsz, "%s:%ld: expected the column names", path, lineno);
                goto out;
            }
            continue;
        }
        if (*n == cap) {
            cap = cap ? 2 * cap : 256;
            AssureRow *g = realloc(out, (size_t)cap * sizeof *g);
            if (g == NULL) {
                snprintf(err, errsz, "%s: out of memory", path);
                goto out;
            }
            out = g;
        }
        AssureRow *r = &out[*n];
        memset(r, 0, sizeof *r);
        char *p = line, *s;
        double v;
        bool ok = true;
        s = field(&p);
        ok = ok && s && sscanf(s, "%ld", &r->index) == 1;
        s = field(&p);
        ok = ok && s && sscanf(s, "%" SCNu64, &r->seed) == 1;
        for (int j = 0; ok && j < c->nvary; j++) {
            ok = num_field(&p, &r->values[j]) == 0;
        }
        s = ok ? field(&p) : NULL;
        ok = ok && s;
        if (ok) {
            r->valid = strcmp(s, "invalid") != 0;
            int st = -1;
            for (int k = 0; k < SIM_STATUS_COUNT; k++) {
                st = strcmp(s, sim_status_info[k].name) == 0 ? k : st;
            }
            ok = !r->valid || st >= 0;
            r->res.status = st >= 0 ? (SimStatus)st : SIM_OK;
        }
        for (int k = 0; ok && k < SAFETY_RULE_COUNT; k++) {
            ok = num_field(&p, &v) == 0;
            r->res.violations[k] = ok && !isnan(v) ? (unsigned long)v : 0;
        }
        for (int k = 0; ok && k < SAFETY_RULE_COUNT; k++) {
            ok = num_field(&p, &r->res.margin[k]) == 0;
        }
        double *more[] = {&r->res.norm_any, &r->res.touchdown_error, &r->res.touchdown_speed,
                          &r->res.max_swing, &r->res.max_tension};
        for (size_t k = 0; ok && k < sizeof more / sizeof more[0]; k++) {
            ok = num_field(&p, more[k]) == 0;
        }
        if (!ok || p != NULL) {
            snprintf(err, errsz, "%s:%ld: a row this program cannot read", path, lineno);
            goto out;
        }
        (*n)++;
    }
    if (!header) {
        snprintf(err, errsz, "%s: no column names", path);
        goto out;
    }
    rc = 0;
out:
    fclose(f);
    if (rc != 0) {
        free(out);
        out = NULL;
        *n = 0;
    }
    *rows = out;
    return rc;
}

// --- the summary ---------------------------------------------------------------------------

int assure_summarise(const AssureRow *rows, long n, AssureSummary *s) {
    memset(s, 0, sizeof *s);
    s->runs = n;
    double *m = malloc((size_t)(n > 0 ? n : 1) * sizeof *m);
    if (m == NULL) {
        return -1;
    }
    for (int k = 0; k <= SAFETY_RULE_COUNT; k++) {
        AssureRuleSummary *rs = &s->rule[k];
        rs->worst = -1;
        double worst = INFINITY;
        long worst_index = -1;
        size_t nm = 0;
        for (long i = 0; i < n; i++) {
            const AssureRow *r = &rows[i];
            if (!r->valid) {
                continue;
            }
            bool broke = false;
            double margin;
            if (k < SAFETY_RULE_COUNT) {
                broke = r->res.violations[k] > 0;
                margin = r->res.margin[k];
            } else {
                for (int j = 0; j < SAFETY_RULE_COUNT; j++) {
                    broke |= r->res.violations[j] > 0;
                }
                margin = r->res.norm_any;
            }
            m[nm++] = margin;
            if (broke) {
                rs->violated++;
                // the least margin, the lowest index on a tie: the same in any order
                if (margin < worst || (margin == worst && r->index < worst_index)) {
                    worst = margin;
                    worst_index = r->index;
                }
            }
        }
        rs->worst = worst_index;
        s->valid = (long)nm;
        assure_sort(m, nm);
        static const double qs[4] = {0.0, 0.01, 0.05, 0.5};
        for (int q = 0; q < 4; q++) {
            rs->q[q] = assure_quantile(m, nm, qs[q]);
        }
        rs->rate = nm ? (double)rs->violated / (double)nm : NAN;
        assure_clopper_pearson(rs->violated, (long)nm, 0.05, &rs->lo, &rs->hi);
    }
    for (long i = 0; i < n; i++) {
        if (rows[i].valid) {
            s->status[rows[i].res.status]++;
        }
    }
    free(m);
    return 0;
}

// summary.json: ten significant digits, for people and scripts alike
#define SUMMARY_DIGITS 10

static void json_rule(FILE *f, const AssureRuleSummary *r, int k) {
    fprintf(f, "{\"violated\": %ld, \"rate\": ", r->violated);
    io_json_num(f, SUMMARY_DIGITS, r->rate);
    fputs(", \"ci95\": [", f);
    io_json_num(f, SUMMARY_DIGITS, r->lo);
    fputs(", ", f);
    io_json_num(f, SUMMARY_DIGITS, r->hi);
    fputs("], \"margin\": {\"min\": ", f);
    io_json_num(f, SUMMARY_DIGITS, r->q[0]);
    fputs(", \"p01\": ", f);
    io_json_num(f, SUMMARY_DIGITS, r->q[1]);
    fputs(", \"p05\": ", f);
    io_json_num(f, SUMMARY_DIGITS, r->q[2]);
    fputs(", \"p50\": ", f);
    io_json_num(f, SUMMARY_DIGITS, r->q[3]);
    fputs("}, \"worst_run\": ", f);
    if (r->worst >= 0) {
        fprintf(f, "%ld", r->worst);
    } else {
        fputs("null", f);
    }
    if (k < SAFETY_RULE_COUNT && r->worst >= 0) {
        fprintf(f, ", \"worst_file\": \"worst_%s.yaml\"", assure_rule_name(k));
    }
    fputc('}', f);
}

void assure_summary_json(FILE *f, const AssureCampaign *c, const AssureSummary *s, double wall) {
    fprintf(f, "{\n  \"format\": %d,\n  \"config_hash\": \"%016" PRIx64 "\",\n", ASSURE_RUNS_FORMAT,
            c->hash);
    fprintf(f, "  \"runs\": %ld,\n  \"seed\": %" PRIu64 ",\n  \"shard\": \"%d/%d\",\n", s->runs,
            c->seed, c->shard_k, c->shard_n);
    fputs("  \"vary\": [", f);
    for (int j = 0; j < c->nvary; j++) {
        fprintf(f, "%s\"%s\"", j ? ", " : "", c->vary[j].text);
    }
    fprintf(f, "],\n  \"valid\": %ld,\n  \"invalid\": %ld,\n  \"status\": {", s->valid,
            s->runs - s->valid);
    for (int k = 0; k < SIM_STATUS_COUNT; k++) {
        fprintf(f, "%s\"%s\": %ld", k ? ", " : "", sim_status_info[k].name, s->status[k]);
    }
    fprintf(f, "},\n  \"all_safe\": %s,\n  \"rules\": {\n",
            s->rule[SAFETY_RULE_COUNT].violated == 0 && s->valid == s->runs ? "true" : "false");
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        fprintf(f, "    \"%s\": ", assure_rule_name(k));
        json_rule(f, &s->rule[k], k);
        fputs(k + 1 < SAFETY_RULE_COUNT ? ",\n" : "\n", f);
    }
    fputs("  },\n  \"any\": ", f);
    json_rule(f, &s->rule[SAFETY_RULE_COUNT], SAFETY_RULE_COUNT);
    fputs(",\n  \"wall_s\": ", f);
    io_json_num(f, SUMMARY_DIGITS, wall);
    fputs(",\n  \"runs_per_second\": ", f);
    io_json_num(f, SUMMARY_DIGITS, wall > 0.0 ? (double)s->runs / wall : NAN);
    fputs("\n}\n", f);
}

void assure_summary_text(FILE *f, const AssureCampaign *c, const AssureSummary *s, double wall,
                         const char *dir) {
    fprintf(f, "campaign: %ld runs (shard %d/%d), seed %" PRIu64 ", %ld valid", s->runs, c->shard_k,
            c->shard_n, c->seed, s->valid);
    for (int k = 1; k < SIM_STATUS_COUNT; k++) {
        if (s->status[k]) {
            fprintf(f, ", %ld %s", s->status[k], sim_status_info[k].name);
        }
    }
    fputc('\n', f);
    for (int j = 0; j < c->nvary; j++) {
        fprintf(f, "  vary %s\n", c->vary[j].text);
    }
    fprintf(f, "  %-16s %9s %8s  %-19s %10s %10s %10s %10s\n", "rule", "violated", "rate",
            "95% interval", "min", "1%", "5%", "50%");
    for (int k = 0; k <= SAFETY_RULE_COUNT; k++) {
        const AssureRuleSummary *r = &s->rule[k];
        fprintf(f, "  %-16s %9ld %7.2f%%  [%6.2f%%, %6.2f%%] %10.4g %10.4g %10.4g %10.4g\n",
                assure_rule_name(k), r->violated, 100.0 * r->rate, 100.0 * r->lo, 100.0 * r->hi,
                r->q[0], r->q[1], r->q[2], r->q[3]);
    }
    fputs("  (margins in each rule's unit, rad, N, m, m/s, s; any: over the limit, the least)\n",
          f);
    for (int k = 0; k < SAFETY_RULE_COUNT; k++) {
        if (s->rule[k].worst >= 0) {
            fprintf(f, "  worst %s: run %ld -> %s/worst_%s.yaml\n", assure_rule_name(k),
                    s->rule[k].worst, dir, assure_rule_name(k));
        }
    }
    if (wall > 0.0) {
        fprintf(f, "  %.1f runs/s (%.2f s)\n", (double)s->runs / wall, wall);
    }
}
