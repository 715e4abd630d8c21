#include "assure_cli.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int assure_cli_vary(int argc, char **argv, AssureVary *vary, int *nvary, char **rest, int *nrest) {
    *nvary = 0;
    *nrest = 0;
    for (int i = 0; i < argc; i++) {
        const char *v;
        int r = cli_value(argc, argv, &i, "--vary", &v);
        if (r < 0) {
            return 2;
        }
        if (r == 0) {
            rest[(*nrest)++] = argv[i];
            continue;
        }
        if (*nvary == ASSURE_VARY_MAX) {
            fprintf(stderr, PROG ": too many --vary options (at most %d)\n", ASSURE_VARY_MAX);
            return 2;
        }
        char err[512];
        if (assure_vary_parse(v, &vary[*nvary], err, sizeof err) != 0) {
            fprintf(stderr, PROG ": %s\n", err);
            return 2;
        }
        (*nvary)++;
    }
    rest[*nrest] = NULL;
    return 0;
}

// a value the distribution can give, for the check of its key
static double typical(const AssureDist *d) {
    switch (d->kind) {
    case ASSURE_NORMAL:
        return d->p[0];
    case ASSURE_LOGNORMAL:
        return exp(d->p[0]);
    case ASSURE_CHOICE:
        return d->p[0];
    case ASSURE_INT:
        return floor(0.5 * (d->p[0] + d->p[1]));
    default:
        return 0.5 * (d->p[0] + d->p[1]);
    }
}

// campaign.vary: "KEY=DIST; KEY=DIST ..." into vary
static int config_vary(const Config *base, AssureVary *vary, int *nvary) {
    char list[sizeof base->campaign_vary];
    snprintf(list, sizeof list, "%s", base->campaign_vary);
    char *save = NULL;
    for (char *item = strtok_r(list, ";", &save); item; item = strtok_r(NULL, ";", &save)) {
        while (*item == ' ') {
            item++;
        }
        size_t n = strlen(item);
        while (n > 0 && item[n - 1] == ' ') {
            item[--n] = '\0';
        }
        if (n == 0) {
            continue;
        }
        char err[512], where[CFG_PATH_MAX + 512];
        cfg_key_where(base, "campaign.vary", where, sizeof where);
        if (*nvary == ASSURE_VARY_MAX) {
            fprintf(stderr, "%s: too many keys (at most %d)\n", where, ASSURE_VARY_MAX);
            return 2;
        }
        if (assure_vary_parse(item, &vary[*nvary], err, sizeof err) != 0) {
            // the item as written, not as an option
            fprintf(stderr, "%s: %s\n", where, err + (strncmp(err, "--vary ", 7) ? 0 : 7));
            return 2;
        }
        (*nvary)++;
    }
    return 0;
}

int assure_cli_base(const CliCommon *c, AssureVary *vary, int *nvary_p, bool from_config,
                    Config *base, uint64_t *hash) {
    int rc = cli_load_base(c, base);
    if (rc != 0) {
        return rc;
    }
    if (from_config && *nvary_p == 0 && (rc = config_vary(base, vary, nvary_p)) != 0) {
        return rc;
    }
    int nvary = *nvary_p;
    Config *copy = malloc(sizeof *copy);
    AssureAssign *keep = malloc(sizeof *keep);
    if (copy == NULL || keep == NULL) {
        fprintf(stderr, PROG ": out of memory\n");
        free(copy);
        free(keep);
        return 1;
    }
    char err[1600];
    rc = 0;
    // each key on its own: the message names the one at fault
    for (int j = 0; j < nvary && rc == 0; j++) {
        double v = typical(&vary[j].dist);
        *copy = *base;
        snprintf(keep->text[0], sizeof keep->text[0], "%s=%.17g", vary[j].key, v);
        if (cfg_set(copy, keep->text[0], err, sizeof err) != 0) {
            fprintf(stderr, PROG ": --vary %s: %s\n", vary[j].text, err);
            rc = 2;
        }
    }
    // the base itself, finished, and its effective text for the hash
    if (rc == 0) {
        *copy = *base;
        char *text = NULL;
        size_t len = 0;
        if (cfg_finish(copy, err, sizeof err) != 0 ||
            cfg_effective_text(copy, &text, &len, err, sizeof err) != 0) {
            fprintf(stderr, "%s\n", err);
            rc = 2;
        } else {
            uint64_t h = assure_hash(ASSURE_HASH_INIT, text, len);
            for (int j = 0; j < nvary; j++) {
                h = assure_hash(h, vary[j].text, strlen(vary[j].text) + 1);
            }
            *hash = h;
        }
        free(text);
        cfg_fini(copy);
    }
    free(keep);
    free(copy);
    return rc;
}

int assure_cli_mkdir(const char *dir) {
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, PROG ": %s: cannot make the folder: %s\n", dir, strerror(errno));
        return 1;
    }
    struct stat st;
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
        fprintf(stderr, PROG ": %s: not a folder\n", dir);
        return 1;
    }
    return 0;
}
