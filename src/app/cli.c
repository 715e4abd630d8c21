#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "io/outfile.h"

int cli_value(int argc, char **argv, int *i, const char *name, const char **val) {
    const char *a = argv[*i];
    size_t n = strlen(name);
    if (strncmp(a, name, n) != 0) {
        return 0;
    }
    if (a[n] == '=') {
        *val = a + n + 1;
        return 1;
    }
    if (a[n] != '\0') {
        return 0;
    }
    if (*i + 1 >= argc) {
        fprintf(stderr, PROG ": %s needs a value\n", name);
        return -1;
    }
    *val = argv[++*i];
    return 1;
}

int cli_common(int argc, char **argv, int *i, CliCommon *c) {
    const char *v;
    int r = cli_value(argc, argv, i, "--config", &v);
    if (r != 0) {
        if (r > 0) {
            c->config = v;
        }
        return r;
    }
    r = cli_value(argc, argv, i, "--scenario", &v);
    if (r != 0) {
        if (r > 0) {
            if (c->nscenarios == CLI_SCENARIOS_MAX) {
                fprintf(stderr, PROG ": too many --scenario options (at most %d)\n",
                        CLI_SCENARIOS_MAX);
                return -1;
            }
            c->scenarios[c->nscenarios++] = v;
            c->scenario = v;
        }
        return r;
    }
    r = cli_value(argc, argv, i, "--save-config", &v);
    if (r != 0) {
        if (r > 0) {
            c->save_config = v;
        }
        return r;
    }
    r = cli_value(argc, argv, i, "--set", &v);
    if (r > 0) {
        if (c->nsets == CLI_SETS_MAX) {
            fprintf(stderr, PROG ": too many --set options (at most %d)\n", CLI_SETS_MAX);
            return -1;
        }
        c->sets[c->nsets++] = v;
    }
    return r;
}

int cli_parse(int argc, char **argv, const char *cmd, const char *usage, CliCommon *c,
              const CliOpt *opts) {
    for (int i = 0; i < argc; i++) {
        int r = cli_common(argc, argv, &i, c);
        if (r < 0) {
            return 2;
        }
        if (r > 0) {
            continue;
        }
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            fputs(usage, stdout);
            return 1;
        }
        const CliOpt *o = opts;
        for (; o && o->name; o++) {
            if (o->flag && strcmp(argv[i], o->name) == 0) {
                *o->flag = true;
                break;
            }
            if (o->value && (r = cli_value(argc, argv, &i, o->name, o->value)) != 0) {
                if (r < 0) {
                    return 2;
                }
                break;
            }
        }
        if (o == NULL || o->name == NULL) {
            fprintf(stderr, PROG " %s: unknown option '%s' (see " PROG " %s --help)\n", cmd,
                    argv[i], cmd);
            return 2;
        }
    }
    return 0;
}

double cli_now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int cli_load_base(const CliCommon *c, Config *cfg, CfgSources *keep) {
    char err[1600];
    cfg_defaults(cfg);
    const char *path = c->config ? c->config : "config.yaml";
    if (cfg_load_keep(cfg, path, false, keep, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }
    // each scenario over the one before: beside the config, then $QUADTETHER_DATA, the
    // installed data, the source tree
    const char *dirs[4];
    cfg_data_dirs(dirs);
    for (int k = 0; k < c->nscenarios; k++) {
        char spath[CFG_PATH_MAX];
        if (cfg_find_scenario(cfg, c->scenarios[k], dirs, spath, sizeof spath, err, sizeof err) !=
                0 ||
            cfg_load_keep(cfg, spath, true, keep, err, sizeof err) != 0) {
            fprintf(stderr, "%s\n", err);
            return 2;
        }
    }
    for (int k = 0; k < c->nsets; k++) {
        if (cfg_set(cfg, c->sets[k], err, sizeof err) != 0) {
            fprintf(stderr, "%s\n", err);
            return 2;
        }
    }
    return 0;
}

int cli_load_config(const CliCommon *c, const char *const *extra, const char *inputs, Config *cfg,
                    CfgSources *keep) {
    char err[1600];
    int brc = cli_load_base(c, cfg, keep);
    if (brc != 0) {
        return brc;
    }
    for (int k = 0; extra && extra[k]; k++) {
        if (cfg_set_plain(cfg, extra[k], err, sizeof err) != 0) {
            fprintf(stderr, "%s\n", err);
            return 2;
        }
    }
    if (inputs) {
        if (strlen(inputs) >= sizeof cfg->inputs_path) {
            fprintf(stderr, PROG ": --inputs: path too long\n");
            return 2;
        }
        snprintf(cfg->inputs_path, sizeof cfg->inputs_path, "%s", inputs);
    }
    if (cfg_finish(cfg, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        cfg_fini(cfg);
        return 2;
    }
    if (c->save_config) {
        // what this run uses, replayable alone with --config; written like every output
        IoOut out;
        int rc = io_out_open(&out, c->save_config, 0, err, sizeof err);
        if (rc == 0) {
            // a write error is reported by the commit, with its reason
            char werr[256];
            if (cfg_write_effective(cfg, out.f, werr, sizeof werr) != 0) {
                io_out_failed(&out);
            }
            rc = io_out_commit(&out, err, sizeof err);
        }
        if (rc != 0) {
            fprintf(stderr, PROG ": --save-config %s\n", err);
            cfg_fini(cfg);
            return 1;
        }
    }
    return 0;
}

int cli_double(const char *opt, const char *text, double *out) {
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    if (end == text || *end != '\0' || !isfinite(v) || errno == ERANGE) {
        fprintf(stderr, PROG ": %s: expected a number, got '%s'\n", opt, text);
        return -1;
    }
    *out = v;
    return 0;
}

int cli_long(const char *opt, const char *text, long *out) {
    char *end;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (end == text || *end != '\0' || errno == ERANGE) {
        fprintf(stderr, PROG ": %s: expected a whole number, got '%s'\n", opt, text);
        return -1;
    }
    *out = v;
    return 0;
}
