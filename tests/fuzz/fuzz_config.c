// Fuzz target: the config loader. The input is up to four parts split by lines that are
// exactly "%%": a config file, scenario files laid over it (split again at lines "%+", up to
// one more than the loader takes), --set lines (one KEY=VALUE per line; a line starting with
// '!' goes to cfg_set_plain) and the open-loop CSV that controller.inputs would name. Each
// part goes through the loader as the program would use it: cfg_load, cfg_load_scenario,
// cfg_set, cfg_finish. A config that finishes is written out with cfg_write_effective (and
// cfg_effective_text must give the same bytes); that file, loaded alone over the defaults,
// must give the same run.
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config/config.h"
#include "fuzz_common.h"

#define PARTS    4
#define SETS_MAX 16

// an error must be a message: rc -1 with a non-empty line, or rc 0
static void check_rc(int rc, const char *err, const char *what) {
    if (rc != 0 && (rc != -1 || err[0] == '\0')) {
        fprintf(stderr, "fuzz_config: %s returned %d with the message '%s'\n", what, rc, err);
        abort();
    }
}

// s with the bytes after its end zeroed: what an earlier, longer value left there
static void clear_tail(char *s, size_t size) {
    size_t n = strnlen(s, size);
    memset(s + n, 0, size - n);
}

// the values of a run, without where they came from
static void comparable(const Config *in, Config *out) {
    memcpy(out, in, sizeof *out);
    clear_tail(out->scenario_name, sizeof out->scenario_name);
    clear_tail(out->scenario_text, sizeof out->scenario_text);
    memset(out->path, 0, sizeof out->path);
    memset(out->scenario_path, 0, sizeof out->scenario_path);
    memset(out->inputs, 0, sizeof out->inputs);
    memset(out->inputs_path, 0, sizeof out->inputs_path);
    memset(out->render.out_dir, 0, sizeof out->render.out_dir); // written absolute
    memset(out->origin, 0, sizeof out->origin);
    memset(out->files, 0, sizeof out->files);
    out->nfiles = 0;
    out->rows = NULL;
    out->sim.rows = NULL;
}

// cfg_write_effective of a finished config, loaded alone over the defaults and finished,
// must give the same values (the open-loop rows read from the same CSV)
static void effective_round_trip(const Config *cfg) {
    static Config again, a, b; // large: kept off the stack
    char err[2048] = "";
    const char *eff = fuzz_path(2, "effective.yaml");
    FILE *f = fopen(eff, "w");
    if (f == NULL) {
        perror(eff);
        abort();
    }
    int rc = cfg_write_effective(cfg, f, err, sizeof err);
    if (fclose(f) != 0 || rc != 0) {
        fprintf(stderr, "fuzz_config: cfg_write_effective failed: %s\n", err);
        abort();
    }
    char *text = NULL;
    size_t len = 0, flen = 0;
    if (cfg_effective_text(cfg, &text, &len, err, sizeof err) != 0) {
        fprintf(stderr, "fuzz_config: cfg_effective_text failed: %s\n", err);
        abort();
    }
    char *written = fuzz_read(eff, &flen);
    if (written == NULL || flen != len || memcmp(written, text, len) != 0 || text[len] != '\0') {
        fprintf(stderr, "fuzz_config: cfg_effective_text differs from cfg_write_effective\n");
        abort();
    }
    free(written);
    free(text);
    cfg_defaults(&again);
    rc = cfg_load(&again, eff, err, sizeof err);
    if (rc == 0) {
        snprintf(again.inputs_path, sizeof again.inputs_path, "%s", cfg->inputs_path);
        rc = cfg_finish(&again, err, sizeof err);
    }
    if (rc != 0) {
        fprintf(stderr, "fuzz_config: the effective config does not load: %s\n", err);
        abort();
    }
    comparable(cfg, &a);
    comparable(&again, &b);
    bool same = memcmp(&a, &b, sizeof a) == 0 && cfg->sim.nrows == again.sim.nrows &&
                (cfg->sim.nrows == 0 || memcmp(cfg->sim.rows, again.sim.rows,
                                               cfg->sim.nrows * sizeof *cfg->sim.rows) == 0);
    if (!same) {
        const unsigned char *x = (const unsigned char *)&a, *y = (const unsigned char *)&b;
        size_t off = 0;
        while (off < sizeof a && x[off] == y[off]) {
            off++;
        }
        fprintf(stderr,
                "fuzz_config: the effective config reads back different (Config byte %zu)\n", off);
        abort();
    }
    cfg_fini(&again);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    // a private NUL-terminated copy: the --set lines point into it while cfg lives
    char *text = malloc(size + 1);
    if (text == NULL) {
        return 0;
    }
    memcpy(text, data, size);
    text[size] = '\0';

    // split at "%%" lines; a later separator belongs to the last part
    const char *part[PARTS] = {text, text + size, text + size, text + size};
    size_t plen[PARTS] = {size, 0, 0, 0};
    int nparts = 1;
    for (size_t i = 0; i < size && nparts < PARTS;) {
        size_t e = i;
        while (e < size && text[e] != '\n') {
            e++;
        }
        if (e - i == 2 && text[i] == '%' && text[i + 1] == '%') {
            plen[nparts - 1] = (size_t)(text + i - part[nparts - 1]);
            part[nparts] = e < size ? text + e + 1 : text + size;
            plen[nparts] = (size_t)(text + size - part[nparts]);
            nparts++;
        }
        i = e + 1;
    }

    Config cfg;
    char err[2048] = "";
    cfg_defaults(&cfg);
    const char *base = fuzz_file(0, "config.yaml", part[0], plen[0]);
    int rc = cfg_load(&cfg, base, err, sizeof err);
    check_rc(rc, err, "cfg_load");
    // the scenario files, each over the ones before
    const char *p1 = part[1], *end1 = part[1] + plen[1];
    for (int n = 0; rc == 0 && nparts > 1 && n < CFG_FILES_MAX; n++) {
        const char *cut = end1;
        for (const char *q = p1; q + 2 <= end1; q++) {
            if ((q == p1 || q[-1] == '\n') && q[0] == '%' && q[1] == '+' &&
                (q + 2 == end1 || q[2] == '\n')) {
                cut = q;
                break;
            }
        }
        char name[32];
        snprintf(name, sizeof name, "scenario%d.yaml", n + 1);
        const char *scn = fuzz_file(1, name, p1, (size_t)(cut - p1));
        rc = cfg_load_scenario(&cfg, scn, err, sizeof err);
        check_rc(rc, err, "cfg_load_scenario");
        if (cut == end1) {
            break;
        }
        p1 = cut + 2 < end1 ? cut + 3 : end1;
    }
    if (rc == 0 && nparts > 2) {
        // the --set lines, cut in place (the CSV part after them is already copied out)
        char *p = (char *)part[2], *end = p + plen[2];
        if (nparts > 3) {
            fuzz_file(3, "inputs.csv", part[3], plen[3]);
        }
        for (int n = 0; rc == 0 && p < end && n < SETS_MAX; n++) {
            char *nl = memchr(p, '\n', (size_t)(end - p));
            char *stop = nl ? nl : end;
            *stop = '\0';
            if (stop > p) {
                rc = p[0] == '!' ? cfg_set_plain(&cfg, p + 1, err, sizeof err)
                                 : cfg_set(&cfg, p, err, sizeof err);
                check_rc(rc, err, "cfg_set");
            }
            p = stop + 1;
        }
    }
    if (rc == 0) {
        // never the path the file names: it could be /dev/zero or a fifo
        snprintf(cfg.inputs_path, sizeof cfg.inputs_path, "%s",
                 nparts > 3 ? fuzz_path(3, "inputs.csv") : fuzz_path(3, "absent.csv"));
        rc = cfg_finish(&cfg, err, sizeof err);
        check_rc(rc, err, "cfg_finish");
        if (rc == 0 && cfg.sim.controller == CTRL_OPEN_LOOP &&
            (cfg.sim.rows == NULL || cfg.sim.nrows == 0)) {
            fprintf(stderr, "fuzz_config: open loop accepted without command rows\n");
            abort();
        }
        if (rc == 0) {
            effective_round_trip(&cfg);
        }
    }
    fuzz_note("config: %d parts, %s%s", nparts, rc == 0 ? "accepted" : "refused: ", rc ? err : "");
    cfg_fini(&cfg);
    free(text);
    return 0;
}
