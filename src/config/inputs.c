#include "inputs.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util.h"

static const char *const columns[1 + IN_COUNT] = {"t", "T1", "T2", "T3", "T4", "u_l"};

static char *trim(char *s) {
    while (*s == ' ' || *s == '\t') {
        s++;
    }
    char *e = s + strlen(s);
    while (e > s && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r' || e[-1] == '\n')) {
        *--e = '\0';
    }
    return s;
}

// split line at commas into at most max fields; returns the count
static int split(char *line, char **field, int max) {
    int n = 0;
    char *p = line;
    while (n < max) {
        char *c = strchr(p, ',');
        field[n++] = p;
        if (c == NULL) {
            return n;
        }
        *c = '\0';
        p = c + 1;
    }
    return max + 1; // more fields than wanted
}

static int check_header(const char *path, char *line, char *err, size_t errsz) {
    char *f[8];
    int nf = split(line, f, 7);
    bool ok = nf == 1 + IN_COUNT;
    for (int i = 0; ok && i < nf; i++) {
        ok = strcmp(trim(f[i]), columns[i]) == 0;
    }
    if (!ok) {
        return cfg_errf(err, errsz, "%s:1: expected the header t,T1,T2,T3,T4,u_l", path);
    }
    return 0;
}

int inputs_load(const char *path, InputRow **rows, size_t *n, char *err, size_t errsz) {
    FILE *f = cfg_open_read(path, err, errsz);
    if (f == NULL) {
        return -1;
    }
    InputRow *out = NULL;
    size_t cnt = 0, cap = 0;
    char *line = NULL;
    size_t linecap = 0;
    long lineno = 0;
    int rc = 0;
    ssize_t got;
    while ((got = getline(&line, &linecap, f)) >= 0) {
        lineno++;
        bool complete = got > 0 && line[got - 1] == '\n';
        char *s = trim(line);
        if (lineno == 1) {
            if ((rc = check_header(path, s, err, errsz)) != 0) {
                break;
            }
            continue;
        }
        if (s[0] == '\0') {
            continue; // blank lines, such as one at the end, carry nothing
        }
        char *fld[8];
        int nf = split(s, fld, 1 + IN_COUNT);
        if (nf != 1 + IN_COUNT) {
            rc = cfg_errf(
                err, errsz, "%s:%ld: expected %d values (t,T1,T2,T3,T4,u_l), found %s%d%s", path,
                lineno, 1 + IN_COUNT, nf > 1 + IN_COUNT ? "more than " : "",
                nf > 1 + IN_COUNT ? 1 + IN_COUNT : nf, complete ? "" : " (file truncated?)");
            break;
        }
        double v[1 + IN_COUNT];
        for (int i = 0; i < nf && rc == 0; i++) {
            char *t = trim(fld[i]);
            if (!cfg_parse_double(t, &v[i])) {
                rc = cfg_errf(err, errsz, "%s:%ld: %s: expected a finite number, got '%s'", path,
                              lineno, columns[i], t);
            }
        }
        if (rc != 0) {
            break;
        }
        if (cnt == 0 && v[0] != 0.0) {
            rc = cfg_errf(err, errsz,
                          "%s:%ld: the first row is at t=%g s; commands must start at t=0", path,
                          lineno, v[0]);
            break;
        }
        if (cnt > 0 && v[0] < out[cnt - 1].t) {
            rc = cfg_errf(err, errsz,
                          "%s:%ld: t=%g s is before the previous row's t=%g s (times must "
                          "ascend)",
                          path, lineno, v[0], out[cnt - 1].t);
            break;
        }
        if (cnt == cap) {
            cap = cap ? cap * 2 : 256;
            InputRow *nr = realloc(out, cap * sizeof *out);
            if (nr == NULL) {
                rc = cfg_errf(err, errsz, "%s:%ld: out of memory", path, lineno);
                break;
            }
            out = nr;
        }
        out[cnt].t = v[0];
        for (int i = 0; i < IN_COUNT; i++) {
            out[cnt].u.u[i] = v[1 + i];
        }
        cnt++;
    }
    if (rc == 0 && ferror(f)) {
        rc = cfg_errf(err, errsz, "%s: read error", path);
    }
    if (rc == 0 && lineno == 0) {
        rc = cfg_errf(err, errsz, "%s:1: empty file: expected the header t,T1,T2,T3,T4,u_l", path);
    }
    if (rc == 0 && cnt == 0) {
        rc = cfg_errf(err, errsz, "%s:%ld: no command rows after the header", path, lineno + 1);
    }
    free(line);
    fclose(f);
    if (rc != 0) {
        free(out);
        return rc;
    }
    *rows = out;
    *n = cnt;
    return 0;
}
