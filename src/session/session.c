#include "session.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "core/numfmt.h"
#include "io/yamlq.h"

// --- the session in memory --------------------------------------------------------------------

int sess_add_file(Session *s, const char *path, const char *text, size_t len) {
    if (s->nfiles == SESS_FILES_MAX) {
        return -1;
    }
    SessFile *f = &s->files[s->nfiles];
    f->text = malloc(len + 1);
    if (f->text == NULL) {
        return -1;
    }
    memcpy(f->text, text, len);
    f->text[len] = '\0';
    f->len = len;
    snprintf(f->path, sizeof f->path, "%s", path);
    sess_sha256(text, len, f->sha256);
    s->nfiles++;
    return 0;
}

int sess_add_set(Session *s, const char *assign) {
    if (s->nsets == SESS_SETS_MAX) {
        return -1;
    }
    size_t n = strlen(assign);
    char *c = malloc(n + 1);
    if (c == NULL) {
        return -1;
    }
    memcpy(c, assign, n + 1);
    s->sets[s->nsets++] = c;
    return 0;
}

void sess_utc_now(char *buf, size_t n, bool compact) {
    time_t now = time(NULL);
    struct tm tm;
    gmtime_r(&now, &tm);
    strftime(buf, n, compact ? "%Y%m%dT%H%M%SZ" : "%Y-%m-%dT%H:%M:%SZ", &tm);
}

void sess_free(Session *s) {
    for (int i = 0; i < s->nfiles; i++) {
        free(s->files[i].text);
    }
    for (int i = 0; i < s->nsets; i++) {
        free(s->sets[i]);
    }
    free(s->cmds);
    memset(s, 0, sizeof *s);
}

// --- writing ----------------------------------------------------------------------------------

static void put_str(FILE *f, const char *text) {
    io_yaml_quoted(f, text, strlen(text));
}

static void put_num(FILE *f, double v) {
    char b[40];
    numfmt_double(v, b, sizeof b);
    fputs(b, f);
}

int sess_default_path(const char *config, char *out, size_t n, char *err, size_t errsz) {
    const char *slash = strrchr(config, '/');
    const char *base = slash ? slash + 1 : config;
    const char *dot = strrchr(base, '.');
    int stem = dot && dot > base ? (int)(dot - base) : (int)strlen(base);
    char dir[SESS_PATH_MAX];
    snprintf(dir, sizeof dir, "%.*ssessions", slash ? (int)(slash - config + 1) : 0, config);
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        snprintf(err, errsz, "%s: cannot make the sessions folder: %s", dir, strerror(errno));
        return -1;
    }
    char stamp[32];
    sess_utc_now(stamp, sizeof stamp, true);
    int w = snprintf(out, n, "%s/%.*s-%s.yaml", dir, stem, base, stamp);
    if (w < 0 || (size_t)w >= n) {
        snprintf(err, errsz, "%s: session path too long", dir);
        return -1;
    }
    return 0;
}

int sess_write_open(SessWriter *w, const char *path, const Session *s, char *err, size_t errsz) {
    memset(w, 0, sizeof *w);
    snprintf(w->path, sizeof w->path, "%s", path);
    w->f = fopen(path, "w");
    if (w->f == NULL) {
        snprintf(err, errsz, "%s: cannot write: %s", path, strerror(errno));
        return -1;
    }
    FILE *f = w->f;
    fputs(
        "# quadtether session: a live dashboard session, written as it happened. Every command\n"
        "# that reached the simulation is one line under commands:, at the tick it was applied\n"
        "# at (steps since the session started, on through resets); marks (save, speed, pause,\n"
        "# record_on/off) change nothing in the physics. The config and its overlays are the\n"
        "# texts the session loaded. Replay it:\n"
        "#   quadtether run --replay THIS_FILE --csv out.csv    the telemetry, byte for byte\n"
        "#   quadtether render --replay THIS_FILE               frames or --video FILE.mp4\n"
        "#   quadtether live --replay THIS_FILE                 in the dashboard (t takes over)\n",
        f);
    fprintf(f, "format: %d\n", SESS_FORMAT);
    fputs("program: ", f);
    put_str(f, s->program);
    fputs("\nstarted: ", f);
    put_str(f, s->started);
    fputs("\nconfig: ", f);
    put_str(f, s->config);
    fprintf(f, "\nseed: %llu\ndt: ", (unsigned long long)s->seed);
    put_num(f, s->dt);
    fputc('\n', f);
    if (s->continues[0]) {
        fputs("continues: {file: ", f);
        put_str(f, s->continues);
        fprintf(f, ", tick: %ld}\n", s->continues_tick);
    }
    fputs(s->nsets ? "sets:\n" : "sets: []\n", f);
    for (int i = 0; i < s->nsets; i++) {
        fputs("  - ", f);
        put_str(f, s->sets[i]);
        fputc('\n', f);
    }
    fputs("files:\n", f);
    for (int i = 0; i < s->nfiles; i++) {
        fputs("  - {path: ", f);
        put_str(f, s->files[i].path);
        fputs(", sha256: ", f);
        put_str(f, s->files[i].sha256);
        fputs(", text: ", f);
        io_yaml_quoted(f, s->files[i].text, s->files[i].len);
        fputs("}\n", f);
    }
    fputs("commands:\n", f);
    sess_write_flush(w);
    return 0;
}

void sess_write_cmd(SessWriter *w, long tick, const SimCmd *c, const char *what) {
    if (w->f == NULL || c->kind >= CMD_KIND_COUNT || cmd_kinds[c->kind].name == NULL) {
        return;
    }
    const CmdKindInfo *k = &cmd_kinds[c->kind];
    fprintf(w->f, "  - {tick: %ld, cmd: %s", tick, k->name);
    for (int i = 0; i < k->nfields; i++) {
        const CmdField *fd = &k->fields[i];
        const char *at = (const char *)c + fd->off;
        fprintf(w->f, ", %s: ", fd->key);
        switch (fd->type) {
        case CF_NUM: {
            double v;
            memcpy(&v, at, sizeof v);
            put_num(w->f, v);
            break;
        }
        case CF_BOOL: {
            bool v;
            memcpy(&v, at, sizeof v);
            fputs(v ? "true" : "false", w->f);
            break;
        }
        case CF_LOOP: {
            Loop v;
            memcpy(&v, at, sizeof v);
            fputs(v >= 0 && v < LOOP_COUNT ? loop_names[v] : "?", w->f);
            break;
        }
        }
    }
    if (what && what[0]) {
        fputs(", what: ", w->f);
        put_str(w->f, what);
    }
    fputs("}\n", w->f);
    if (ferror(w->f)) {
        w->failed = true;
    }
}

void sess_write_prefix(SessWriter *w, const Session *s, long tick) {
    for (size_t i = 0; i < s->ncmds && s->cmds[i].tick <= tick; i++) {
        sess_write_cmd(w, s->cmds[i].tick, &s->cmds[i].cmd, s->cmds[i].what);
    }
}

void sess_write_end(SessWriter *w, long tick) {
    if (w->f != NULL) {
        fprintf(w->f, "end: {tick: %ld}\n", tick);
    }
}

void sess_write_flush(SessWriter *w) {
    if (w->f != NULL && fflush(w->f) != 0) {
        w->failed = true;
    }
}

int sess_write_close(SessWriter *w, char *err, size_t errsz) {
    if (w->f == NULL) {
        return 0;
    }
    bool bad = w->failed || fflush(w->f) != 0 || ferror(w->f);
    int e = errno;
    if (fclose(w->f) != 0) {
        bad = true;
        e = errno;
    }
    w->f = NULL;
    if (bad) {
        snprintf(err, errsz, "%s: cannot write: %s", w->path, strerror(e));
        return -1;
    }
    return 0;
}

// --- replaying --------------------------------------------------------------------------------

void sess_play_init(SessPlay *p, const Session *s, SessCmdFn on_cmd, SessStateFn on_state,
                    void *user) {
    *p = (SessPlay){.s = s, .on_cmd = on_cmd, .on_state = on_state, .user = user};
}

// the commands due at the current tick, in their order
static void play_due(SessPlay *p, Sim *sim) {
    const Session *s = p->s;
    while (p->next < s->ncmds && s->cmds[p->next].tick <= p->tick) {
        const TickCmd *tc = &s->cmds[p->next++];
        if (p->on_cmd != NULL) {
            p->on_cmd(p->user, tc, sim);
        }
        if (cmd_apply(sim, &tc->cmd) && p->on_state != NULL) {
            p->on_state(p->user, sim);
        }
    }
}

bool sess_play_until(SessPlay *p, Sim *sim, long tick) {
    const Session *s = p->s;
    for (;;) {
        play_due(p, sim);
        if (p->tick >= s->end) {
            return false;
        }
        if (p->tick >= tick) {
            return true;
        }
        if (sim_step(sim) != SIM_OK) {
            // the live thread stopped stepping here too; a command at this tick (a reset) may
            // bring the run back
            if (p->next < s->ncmds && s->cmds[p->next].tick <= p->tick) {
                continue;
            }
            return false;
        }
        p->tick++;
        if (p->on_state != NULL) {
            p->on_state(p->user, sim);
        }
    }
}
