#ifndef _DEFAULT_SOURCE
#define _DEFAULT_SOURCE 1 // realpath, which the project's POSIX level alone leaves out
#endif
#include "session_cli.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef QT_VERSION
#define QT_VERSION "unknown"
#endif

int sess_cli_head(Session *s, const CliCommon *c, const Config *cfg, const CfgSources *src,
                  char *err, size_t errsz) {
    memset(s, 0, sizeof *s);
    s->format = SESS_FORMAT;
    snprintf(s->program, sizeof s->program, "quadtether %s", QT_VERSION);
    sess_utc_now(s->started, sizeof s->started, false);
    s->seed = cfg->sim.seed;
    s->dt = cfg->sim.dt;
    for (int i = 0; i < src->n; i++) {
        // the bytes the loader parsed, whatever the file holds by now; the path absolute, so a
        // replay from elsewhere finds what the config names relative to its folder
        const CfgText *t = &src->file[i];
        char abs[PATH_MAX];
        const char *path = realpath(t->path, abs) ? abs : t->path;
        if (sess_add_file(s, path, t->text, t->len) != 0) {
            snprintf(err, errsz, "out of memory");
            sess_free(s);
            return -1;
        }
        if (i == 0) {
            snprintf(s->config, sizeof s->config, "%s", path);
        }
    }
    for (int i = 0; i < c->nsets; i++) {
        if (sess_add_set(s, c->sets[i]) != 0) {
            snprintf(err, errsz, "out of memory");
            sess_free(s);
            return -1;
        }
    }
    return 0;
}

int sess_cli_refuse(const SessCliOpts *o, const CliCommon *c) {
    if (o->replay == NULL) {
        if (o->config != NULL) {
            fprintf(stderr, PROG ": --replay-config needs --replay FILE\n");
            return 2;
        }
        return 0;
    }
    const char *what = c->config       ? "--config"
                       : c->nscenarios ? "--scenario"
                       : c->nsets      ? "--set"
                                       : NULL;
    if (what != NULL) {
        fprintf(stderr,
                PROG ": %s does not go with --replay: the session holds its config "
                     "(--replay-config FILE replays it over another)\n",
                what);
        return 2;
    }
    return 0;
}

int sess_cli_load(const SessCliOpts *o, const char *const *extra, Session *s, Config *cfg) {
    char err[1600];
    if (sess_read(o->replay, s, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        return 2;
    }
    cfg_defaults(cfg);
    int rc;
    if (o->config != NULL) {
        rc = cfg_load(cfg, o->config, err, sizeof err);
    } else {
        rc = cfg_load_text(cfg, s->files[0].path, false, s->files[0].text, s->files[0].len, err,
                           sizeof err);
    }
    for (int i = 1; rc == 0 && i < s->nfiles; i++) {
        rc = cfg_load_text(cfg, s->files[i].path, true, s->files[i].text, s->files[i].len, err,
                           sizeof err);
    }
    for (int i = 0; rc == 0 && i < s->nsets; i++) {
        rc = cfg_set(cfg, s->sets[i], err, sizeof err);
    }
    char seed[64];
    snprintf(seed, sizeof seed, "sim.seed=%llu", (unsigned long long)s->seed);
    if (rc == 0) {
        rc = cfg_set_plain(cfg, seed, err, sizeof err);
    }
    for (int k = 0; rc == 0 && extra && extra[k]; k++) {
        rc = cfg_set_plain(cfg, extra[k], err, sizeof err);
    }
    if (rc == 0) {
        rc = cfg_finish(cfg, err, sizeof err);
        if (rc != 0) {
            cfg_fini(cfg);
        }
    }
    if (rc != 0) {
        fprintf(stderr, PROG ": %s: %s\n", o->replay, err);
        sess_free(s);
        return 2;
    }
    if (cfg->sim.dt != s->dt) {
        fprintf(stderr,
                PROG ": %s: the session's ticks are steps of dt = %g s, the config's dt is %g s\n",
                o->replay, s->dt, cfg->sim.dt);
        cfg_fini(cfg);
        sess_free(s);
        return 2;
    }
    return 0;
}

void sess_cli_describe(const SessCliOpts *o, const Session *s, char *buf, size_t n) {
    int w = snprintf(buf, n, "session %s (%zu commands, ticks 0..%ld%s%s)", o->replay, s->ncmds,
                     s->end, s->ended ? "" : ", cut short: up to its last full command",
                     s->truncated ? ", a partial last line dropped" : "");
    if (o->config != NULL && w > 0 && (size_t)w < n) {
        snprintf(buf + w, n - (size_t)w, " over %s, not the session's original config", o->config);
    }
}
