#include "assure_cli.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "io/outfile.h"

int assure_cli_vary(int argc, char **argv, bool sampled, Vary *vary, int *nvary, char **rest,
                    int *nrest) {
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
        if (*nvary == VARY_MAX) {
            fprintf(stderr, PROG ": too many --vary options (at most %d)\n", VARY_MAX);
            return 2;
        }
        char err[512];
        if (vary_parse(v, &vary[*nvary], sampled, err, sizeof err) != 0) {
            fprintf(stderr, PROG ": --vary %s\n", err);
            return 2;
        }
        (*nvary)++;
    }
    rest[*nrest] = NULL;
    return 0;
}

// a value the distribution can give, for the check of its key
static double typical(const VaryDist *d) {
    switch (d->kind) {
    case VARY_NORMAL:
        return d->p[0];
    case VARY_LOGNORMAL:
        return exp(d->p[0]);
    case VARY_CHOICE:
        return d->p[0];
    case VARY_INT:
        return floor(0.5 * (d->p[0] + d->p[1]));
    default:
        return 0.5 * (d->p[0] + d->p[1]);
    }
}

// campaign.vary (each item checked as the config was read) into vary
static int config_vary(const Config *base, Vary *vary, int *nvary) {
    for (int j = 0; j < base->campaign_nvary; j++) {
        char err[512], where[CFG_PATH_MAX + 512];
        if (vary_parse(base->campaign_vary[j], &vary[j], true, err, sizeof err) != 0) {
            cfg_key_where(base, "campaign.vary", where, sizeof where);
            fprintf(stderr, "%s[%d]: %s\n", where, j, err);
            return 2;
        }
    }
    *nvary = base->campaign_nvary;
    return 0;
}

int assure_cli_base(const CliCommon *c, Vary *vary, int *nvary_p, bool from_config, Config *base,
                    uint64_t *hash) {
    int rc = cli_load_base(c, base, NULL);
    if (rc != 0) {
        return rc;
    }
    // the varied keys from the command line, else the config's campaign.vary
    bool from_file = from_config && *nvary_p == 0 && base->campaign_nvary > 0;
    if (from_file && (rc = config_vary(base, vary, nvary_p)) != 0) {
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
            char where[CFG_PATH_MAX + 512];
            if (from_file) {
                cfg_key_where(base, "campaign.vary", where, sizeof where);
                fprintf(stderr, "%s[%d]: %s: %s\n", where, j, vary[j].text, err);
            } else {
                fprintf(stderr, PROG ": --vary %s: %s\n", vary[j].text, err);
            }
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

int assure_cli_write_point(const Config *base, const Vary *vary, int nvary, const double *values,
                           const char *path, char *err, size_t errsz) {
    Config *cfg = malloc(sizeof *cfg);
    AssureAssign *keep = malloc(sizeof *keep);
    char *text = NULL;
    size_t len = 0;
    int rc = -1;
    IoOut o = {0};
    if (cfg == NULL || keep == NULL) {
        snprintf(err, errsz, "out of memory");
    } else {
        rc = assure_config(base, vary, nvary, values, base->sim.seed, cfg, keep, err, errsz);
        rc = rc ? rc : cfg_effective_text(cfg, &text, &len, err, errsz);
        cfg_fini(cfg);
        if (rc == 0 && (rc = io_out_open(&o, path, 0, err, errsz)) == 0) {
            fwrite(text, 1, len, o.f);
            rc = io_out_commit(&o, err, errsz);
        }
    }
    free(text);
    free(keep);
    free(cfg);
    return rc;
}
