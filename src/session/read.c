// The session file's strict reader: exactly the lines sess_write_* write, nothing else.
#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "session.h"

#define MAP_MAX 12 // keys in one flow mapping

typedef struct {
    const char *key;
    size_t klen;
    char *val; // decoded, owned by the line buffer
    bool quoted;
} Pair;

typedef struct {
    const char *file;
    long line;
    char *err;
    size_t errsz;
} Rd;

static int fail(Rd *r, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int fail(Rd *r, const char *fmt, ...) {
    int o = snprintf(r->err, r->errsz, "%s:%ld: ", r->file, r->line);
    if (o < 0 || (size_t)o >= r->errsz) {
        return -1;
    }
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->err + o, r->errsz - (size_t)o, fmt, ap);
    va_end(ap);
    return -1;
}

static int hexval(char c) {
    if (c >= '0' && c <= '9') {
        return c - '0';
    }
    if (c >= 'a' && c <= 'f') {
        return c - 'a' + 10;
    }
    if (c >= 'A' && c <= 'F') {
        return c - 'A' + 10;
    }
    return -1;
}

// a scalar at *p: a double-quoted string (decoded in place) or a plain word up to a ',' or a
// '}' (with stop_flow) or the end. *out points at it, NUL-terminated. -1 when malformed.
static int scalar(char **p, bool stop_flow, char **out, size_t *len, bool *quoted) {
    char *s = *p;
    if (*s == '"') {
        char *w = ++s, *start = s;
        for (;;) {
            if (*s == '\0') {
                return -1;
            }
            if (*s == '"') {
                break;
            }
            if (*s != '\\') {
                *w++ = *s++;
                continue;
            }
            s++;
            switch (*s) {
            case '"':
            case '\\':
                *w++ = *s++;
                break;
            case 'n':
                *w++ = '\n', s++;
                break;
            case 't':
                *w++ = '\t', s++;
                break;
            case 'r':
                *w++ = '\r', s++;
                break;
            case 'x': {
                int a = hexval(s[1]), b = a < 0 ? -1 : hexval(s[2]);
                if (b < 0) {
                    return -1;
                }
                *w++ = (char)(a * 16 + b);
                s += 3;
                break;
            }
            default:
                return -1;
            }
        }
        *len = (size_t)(w - start);
        *w = '\0'; // w <= s: the closing quote is overwritten at the latest
        *out = start;
        *p = s + 1;
        *quoted = true;
        return 0;
    }
    char *start = s;
    while (*s && !(stop_flow && (*s == ',' || *s == '}')) && *s != '"' && *s != '{') {
        s++;
    }
    char *e = s;
    while (e > start && e[-1] == ' ') {
        e--;
    }
    if (e == start) {
        return -1;
    }
    *p = s;
    *len = (size_t)(e - start);
    *quoted = false;
    // terminate later: the caller reads the separator at *p first
    *out = start;
    return 0;
}

// a flow mapping {k: v, k: v} filling pairs; the rest of the line must be empty
static int flow_map(char *p, Pair *pairs, int *np) {
    if (*p++ != '{') {
        return -1;
    }
    int n = 0;
    while (*p == ' ') {
        p++;
    }
    if (*p == '}') {
        *np = 0;
        return p[1] == '\0' ? 0 : -1;
    }
    for (;;) {
        if (n == MAP_MAX) {
            return -1;
        }
        char *k = p;
        while ((*p >= 'a' && *p <= 'z') || (*p >= '0' && *p <= '9') || *p == '_') {
            p++;
        }
        if (p == k || p[0] != ':' || p[1] != ' ') {
            return -1;
        }
        pairs[n].key = k;
        pairs[n].klen = (size_t)(p - k);
        p += 2;
        size_t len;
        char *v;
        if (scalar(&p, true, &v, &len, &pairs[n].quoted) != 0) {
            return -1;
        }
        char sep = *p;
        v[len] = '\0';
        pairs[n++].val = v;
        if (sep == '}') {
            p++;
            break;
        }
        if (sep != ',' || p[1] != ' ') {
            return -1;
        }
        p += 2;
    }
    *np = n;
    return *p == '\0' ? 0 : -1;
}

static const Pair *get(const Pair *pairs, int n, const char *key) {
    size_t kl = strlen(key);
    for (int i = 0; i < n; i++) {
        if (pairs[i].klen == kl && strncmp(pairs[i].key, key, kl) == 0) {
            return &pairs[i];
        }
    }
    return NULL;
}

static bool to_long(const char *s, long *v) {
    char *e;
    errno = 0;
    *v = strtol(s, &e, 10);
    return e != s && *e == '\0' && errno == 0;
}

static bool to_double(const char *s, double *v) {
    char *e;
    errno = 0;
    *v = strtod(s, &e);
    return e != s && *e == '\0' && errno != ERANGE;
}

// a command line's mapping into tc
static int read_cmd(Rd *r, const Pair *pairs, int n, TickCmd *tc) {
    const Pair *t = get(pairs, n, "tick"), *k = get(pairs, n, "cmd");
    if (t == NULL || k == NULL) {
        return fail(r, "a command needs tick: and cmd:");
    }
    memset(tc, 0, sizeof *tc);
    if (!to_long(t->val, &tc->tick) || tc->tick < 0) {
        return fail(r, "tick: expected a whole number >= 0, got '%s'", t->val);
    }
    SimCmdKind kind = cmd_kind_named(k->val);
    if (kind == CMD_KIND_COUNT) {
        return fail(r, "cmd: unknown command '%s'", k->val);
    }
    tc->cmd.kind = kind;
    const CmdKindInfo *ki = &cmd_kinds[kind];
    for (int i = 0; i < ki->nfields; i++) {
        const CmdField *fd = &ki->fields[i];
        const Pair *p = get(pairs, n, fd->key);
        if (p == NULL) {
            return fail(r, "%s: needs %s:", ki->name, fd->key);
        }
        char *at = (char *)&tc->cmd + fd->off;
        switch (fd->type) {
        case CF_NUM: {
            double v;
            if (!to_double(p->val, &v)) {
                return fail(r, "%s.%s: expected a number, got '%s'", ki->name, fd->key, p->val);
            }
            memcpy(at, &v, sizeof v);
            break;
        }
        case CF_BOOL: {
            bool v = strcmp(p->val, "true") == 0;
            if (!v && strcmp(p->val, "false") != 0) {
                return fail(r, "%s.%s: expected true or false, got '%s'", ki->name, fd->key,
                            p->val);
            }
            memcpy(at, &v, sizeof v);
            break;
        }
        case CF_LOOP: {
            Loop v = LOOP_COUNT;
            for (int l = 0; l < LOOP_COUNT; l++) {
                if (strcmp(p->val, loop_names[l]) == 0) {
                    v = (Loop)l;
                }
            }
            if (v == LOOP_COUNT) {
                return fail(r, "%s.%s: expected a loop (x, z, theta, phi, l), got '%s'", ki->name,
                            fd->key, p->val);
            }
            memcpy(at, &v, sizeof v);
            break;
        }
        }
    }
    // anything else but what: is a key this reader does not know
    for (int i = 0; i < n; i++) {
        bool known = strncmp(pairs[i].key, "tick", pairs[i].klen) == 0 ||
                     strncmp(pairs[i].key, "cmd", pairs[i].klen) == 0 ||
                     strncmp(pairs[i].key, "what", pairs[i].klen) == 0;
        for (int f = 0; f < ki->nfields && !known; f++) {
            known = strlen(ki->fields[f].key) == pairs[i].klen &&
                    strncmp(pairs[i].key, ki->fields[f].key, pairs[i].klen) == 0;
        }
        if (!known) {
            return fail(r, "%s: unknown key '%.*s'", ki->name, (int)pairs[i].klen, pairs[i].key);
        }
    }
    const Pair *w = get(pairs, n, "what");
    if (w != NULL) {
        snprintf(tc->what, sizeof tc->what, "%s", w->val);
    }
    return 0;
}

static int push_cmd(Session *s, const TickCmd *tc) {
    if (s->ncmds == s->cap) {
        size_t cap = s->cap ? s->cap * 2 : 64;
        TickCmd *n = realloc(s->cmds, cap * sizeof *n);
        if (n == NULL) {
            return -1;
        }
        s->cmds = n;
        s->cap = cap;
    }
    s->cmds[s->ncmds++] = *tc;
    return 0;
}

typedef enum { SEC_NONE, SEC_SETS, SEC_FILES, SEC_CMDS, SEC_DONE } Section;

// one line (NUL-terminated, no newline) of the file
static int read_line(Rd *r, Session *s, char *line, Section *sec) {
    if (line[0] == '\0' || line[0] == '#') {
        return 0;
    }
    Pair pairs[MAP_MAX];
    int n;
    if (strncmp(line, "  - ", 4) == 0) {
        char *p = line + 4;
        if (*sec == SEC_SETS) {
            char *v;
            size_t len;
            bool q;
            if (scalar(&p, false, &v, &len, &q) != 0 || !q || *p != '\0') {
                return fail(r, "sets: expected a quoted --set argument");
            }
            if (sess_add_set(s, v) != 0) {
                return fail(r, "sets: too many (at most %d)", SESS_SETS_MAX);
            }
            return 0;
        }
        if (flow_map(p, pairs, &n) != 0) {
            return fail(r, "malformed line: expected '  - {key: value, ...}'");
        }
        if (*sec == SEC_FILES) {
            const Pair *pa = get(pairs, n, "path"), *h = get(pairs, n, "sha256"),
                       *t = get(pairs, n, "text");
            if (pa == NULL || h == NULL || t == NULL) {
                return fail(r, "files: an entry needs path:, sha256: and text:");
            }
            if (s->nfiles == SESS_FILES_MAX) {
                return fail(r, "files: too many (at most %d)", SESS_FILES_MAX);
            }
            int idx = s->nfiles;
            if (sess_add_file(s, pa->val, t->val, strlen(t->val)) != 0) {
                return fail(r, "out of memory");
            }
            // a hash this build cannot compute is not checked
            const char *want = h->val, *got = s->files[idx].sha256;
            if (want[0] && got[0] && strcmp(want, got) != 0) {
                return fail(r,
                            "files[%d] (%s): the embedded text does not match its sha256 "
                            "(the file was edited after it was written)",
                            idx, pa->val);
            }
            snprintf(s->files[idx].sha256, sizeof s->files[idx].sha256, "%s", want);
            return 0;
        }
        if (*sec == SEC_CMDS) {
            TickCmd tc;
            if (read_cmd(r, pairs, n, &tc) != 0) {
                return -1;
            }
            if (s->ncmds > 0 && tc.tick < s->cmds[s->ncmds - 1].tick) {
                return fail(r, "tick %ld comes before the tick above it (%ld)", tc.tick,
                            s->cmds[s->ncmds - 1].tick);
            }
            if (push_cmd(s, &tc) != 0) {
                return fail(r, "out of memory");
            }
            return 0;
        }
        return fail(r, "malformed line: a list item outside sets:, files: or commands:");
    }
    // key: value at the top
    char *colon = strchr(line, ':');
    if (colon == NULL || colon == line) {
        return fail(r, "malformed line: expected 'key: value'");
    }
    *colon = '\0';
    const char *key = line;
    char *p = colon + 1;
    if (*p == '\0') {
        *sec = strcmp(key, "sets") == 0       ? SEC_SETS
               : strcmp(key, "files") == 0    ? SEC_FILES
               : strcmp(key, "commands") == 0 ? SEC_CMDS
                                              : SEC_DONE;
        if (*sec == SEC_DONE) {
            return fail(r, "%s: unknown section", key);
        }
        return 0;
    }
    if (*p++ != ' ') {
        return fail(r, "malformed line: expected 'key: value'");
    }
    *sec = SEC_NONE;
    if (strcmp(key, "continues") == 0 || strcmp(key, "end") == 0) {
        if (flow_map(p, pairs, &n) != 0) {
            return fail(r, "%s: expected a flow mapping {...}", key);
        }
        const Pair *t = get(pairs, n, "tick");
        long tick;
        if (t == NULL || !to_long(t->val, &tick) || tick < 0) {
            return fail(r, "%s: needs tick: a whole number >= 0", key);
        }
        if (strcmp(key, "end") == 0) {
            if (s->ncmds > 0 && s->cmds[s->ncmds - 1].tick > tick) {
                return fail(r,
                            "end: tick %ld is before the last command's tick (%ld): a tick "
                            "past the end",
                            tick, s->cmds[s->ncmds - 1].tick);
            }
            s->end = tick;
            s->ended = true;
            *sec = SEC_DONE;
        } else {
            const Pair *f = get(pairs, n, "file");
            snprintf(s->continues, sizeof s->continues, "%s", f ? f->val : "");
            s->continues_tick = tick;
        }
        return 0;
    }
    if (strcmp(key, "sets") == 0) {
        if (strcmp(p, "[]") != 0) {
            return fail(r, "sets: expected [] or a list below");
        }
        return 0;
    }
    char *v;
    size_t len;
    bool q;
    if (scalar(&p, false, &v, &len, &q) != 0 || *p != '\0') {
        return fail(r, "%s: malformed value", key);
    }
    v[len] = '\0';
    if (strcmp(key, "format") == 0) {
        long f;
        if (!to_long(v, &f) || f != SESS_FORMAT) {
            return fail(r, "format: this build reads session format %d, the file is format %s",
                        SESS_FORMAT, v);
        }
        s->format = (int)f;
    } else if (strcmp(key, "program") == 0) {
        snprintf(s->program, sizeof s->program, "%s", v);
    } else if (strcmp(key, "started") == 0) {
        snprintf(s->started, sizeof s->started, "%s", v);
    } else if (strcmp(key, "config") == 0) {
        snprintf(s->config, sizeof s->config, "%s", v);
    } else if (strcmp(key, "seed") == 0) {
        char *e;
        errno = 0;
        unsigned long long u = strtoull(v, &e, 10);
        if (e == v || *e != '\0' || errno != 0) {
            return fail(r, "seed: expected a whole number, got '%s'", v);
        }
        s->seed = (uint64_t)u;
    } else if (strcmp(key, "dt") == 0) {
        if (!to_double(v, &s->dt) || !(s->dt > 0.0)) {
            return fail(r, "dt: expected a number > 0, got '%s'", v);
        }
    } else {
        return fail(r, "%s: unknown key", key);
    }
    return 0;
}

int sess_read(const char *path, Session *s, char *err, size_t errsz) {
    memset(s, 0, sizeof *s);
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        snprintf(err, errsz, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    Rd r = {.file = path, .err = err, .errsz = errsz};
    Section sec = SEC_NONE;
    char *line = NULL;
    size_t cap = 0;
    ssize_t got;
    int rc = 0;
    while ((got = getline(&line, &cap, f)) > 0) {
        r.line++;
        bool whole = line[got - 1] == '\n';
        if (whole) {
            line[got - 1] = '\0';
        }
        if (strlen(line) != (size_t)(whole ? got - 1 : got)) {
            rc = fail(&r, "malformed line: a NUL byte");
            break;
        }
        if (sec == SEC_DONE && line[0] != '\0' && line[0] != '#') {
            rc = fail(&r, "nothing may follow the end line");
            break;
        }
        size_t before = s->ncmds;
        if (read_line(&r, s, line, &sec) != 0) {
            if (!whole && sec == SEC_CMDS) {
                // the last line, cut short by a crash: dropped, everything above stands
                s->ncmds = before;
                s->truncated = true;
                break;
            }
            rc = -1;
            break;
        }
    }
    if (rc == 0 && ferror(f)) {
        rc = -1;
        snprintf(err, errsz, "%s: cannot read: %s", path, strerror(errno));
    }
    free(line);
    fclose(f);
    if (rc == 0 && s->format == 0) {
        rc = -1;
        snprintf(err, errsz, "%s: not a quadtether session (no format: line)", path);
    }
    if (rc == 0 && s->nfiles == 0) {
        rc = -1;
        snprintf(err, errsz, "%s: the session holds no config (files: is empty)", path);
    }
    if (rc == 0 && !s->ended) {
        s->end = s->ncmds > 0 ? s->cmds[s->ncmds - 1].tick : 0; // cut short: up to the last
    }
    if (rc != 0) {
        sess_free(s);
    }
    return rc;
}
