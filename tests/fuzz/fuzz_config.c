// Fuzz target: the config loader. The input is up to four parts split by lines that are
// exactly "%%": a config file, a scenario file laid over it, --set lines (one KEY=VALUE per
// line) and the open-loop CSV that controller.inputs would name. Each part goes through the
// loader as the program would use it: cfg_load, cfg_load_scenario, cfg_set, cfg_finish.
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
    if (rc == 0 && nparts > 1) {
        const char *scn = fuzz_file(1, "scenario.yaml", part[1], plen[1]);
        rc = cfg_load_scenario(&cfg, scn, err, sizeof err);
        check_rc(rc, err, "cfg_load_scenario");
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
                rc = cfg_set(&cfg, p, err, sizeof err);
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
    }
    fuzz_note("config: %d parts, %s%s", nparts, rc == 0 ? "accepted" : "refused: ", rc ? err : "");
    cfg_fini(&cfg);
    free(text);
    return 0;
}
