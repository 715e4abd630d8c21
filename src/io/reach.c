#include "reach.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

const char *const reach_columns[REACH_COLS] = {
    "t0",     "t1",     "x_q_lo", "x_q_hi", "z_q_lo", "z_q_hi", "x_p_lo",
    "x_p_hi", "z_p_lo", "z_p_hi", "phi_lo", "phi_hi", "q_lo",   "q_hi",
};

// two rows meet when the second's t0 is within this of the first's t1 [s]
#define REACH_TIME_TOL 1e-9

// the header as one line, the columns joined by commas
static void header_text(char *buf, size_t n) {
    size_t o = 0;
    buf[0] = '\0';
    for (int i = 0; i < REACH_COLS && o < n; i++) {
        int w = snprintf(buf + o, n - o, "%s%s", i ? "," : "", reach_columns[i]);
        o += w > 0 ? (size_t)w : 0;
    }
}

// the fields of line (no newline) as REACH_COLS finite numbers into v. Returns -1 with what is
// wrong in what (no file or line: the caller adds them).
static int parse_row(const char *line, double *v, char *what, size_t n) {
    const char *p = line;
    for (int i = 0; i < REACH_COLS; i++) {
        const char *end = strchr(p, ',');
        if (end == NULL) {
            end = p + strlen(p);
        }
        bool last = i == REACH_COLS - 1;
        if (*end == '\0' && !last) {
            snprintf(what, n, "expected %d values, found %d", REACH_COLS, i + 1);
            return -1;
        }
        if (*end == ',' && last) {
            snprintf(what, n, "expected %d values, found more", REACH_COLS);
            return -1;
        }
        char field[64];
        size_t len = (size_t)(end - p);
        if (len == 0 || len >= sizeof field) {
            snprintf(what, n, "%s: expected a finite number, got '%.*s'", reach_columns[i],
                     len < 40 ? (int)len : 40, p);
            return -1;
        }
        memcpy(field, p, len);
        field[len] = '\0';
        char *stop;
        errno = 0;
        double x = strtod(field, &stop);
        if (stop == field || *stop != '\0' || !isfinite(x) || field[0] == ' ' || field[0] == '\t') {
            snprintf(what, n, "%s: expected a finite number, got '%s'", reach_columns[i], field);
            return -1;
        }
        v[i] = x;
        p = end + 1;
    }
    return 0;
}

// the row's own checks: an interval of time, each lowest value at or below its highest
static int check_row(const double *v, char *what, size_t n) {
    if (!(v[0] < v[1])) {
        snprintf(what, n, "t0 = %.17g is not before t1 = %.17g", v[0], v[1]);
        return -1;
    }
    for (int i = 2; i < REACH_COLS; i += 2) {
        if (v[i] > v[i + 1]) {
            snprintf(what, n, "%s = %.17g is above %s = %.17g", reach_columns[i], v[i],
                     reach_columns[i + 1], v[i + 1]);
            return -1;
        }
    }
    return 0;
}

static ReachBox box_union(ReachBox a, ReachBox b) {
    return (ReachBox){fmin(a.x0, b.x0), fmax(a.x1, b.x1), fmin(a.z0, b.z0), fmax(a.z1, b.z1)};
}

int reach_load(const char *dir, ReachSet *out, char *err, size_t errsz) {
    memset(out, 0, sizeof *out);
    struct stat st;
    if (stat(dir, &st) != 0) {
        snprintf(err, errsz, "%s: %s (--reach wants the folder verify --out wrote)", dir,
                 errno == ENOENT ? "no such folder" : strerror(errno));
        return -1;
    }
    if (!S_ISDIR(st.st_mode)) {
        snprintf(err, errsz, "%s: not a folder (--reach wants the folder verify --out wrote)", dir);
        return -1;
    }
    snprintf(out->path, sizeof out->path, "%s/%s", dir, REACH_FILE);
    const char *path = out->path;
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        snprintf(err, errsz, "%s: %s", path, strerror(errno));
        return -1;
    }
    char header[256], what[256];
    header_text(header, sizeof header);
    char *line = NULL;
    size_t linecap = 0, cap = 0;
    long lineno = 0;
    int rc = 0;
    ssize_t got;
    while (rc == 0 && (got = getline(&line, &linecap, f)) >= 0) {
        lineno++;
        // a line without its newline is the end of a file cut short
        if (got == 0 || line[got - 1] != '\n') {
            snprintf(err, errsz, "%s:%ld: the last line has no newline (the file is truncated?)",
                     path, lineno);
            rc = -1;
            break;
        }
        line[--got] = '\0';
        if (got > 0 && line[got - 1] == '\r') {
            line[--got] = '\0';
        }
        if (lineno == 1 || lineno == 2) {
            const char *want = lineno == 1 ? REACH_MAGIC : header;
            if (strcmp(line, want) != 0) {
                snprintf(err, errsz, "%s:%ld: expected the %s '%s'", path, lineno,
                         lineno == 1 ? "first line" : "header", want);
                rc = -1;
            }
            continue;
        }
        if (got == 0) {
            continue; // an empty line carries nothing
        }
        double v[REACH_COLS];
        if (parse_row(line, v, what, sizeof what) != 0 || check_row(v, what, sizeof what) != 0) {
            snprintf(err, errsz, "%s:%ld: %s", path, lineno, what);
            rc = -1;
            break;
        }
        if (out->n > 0) {
            double prev = out->rows[out->n - 1].t1;
            if (v[0] < prev - REACH_TIME_TOL || v[0] > prev + REACH_TIME_TOL) {
                snprintf(err, errsz,
                         "%s:%ld: t0 = %.17g is %s the previous row's t1 = %.17g "
                         "(rows are contiguous, in time order)",
                         path, lineno, v[0], v[0] < prev ? "before" : "after a gap from", prev);
                rc = -1;
                break;
            }
        }
        if (out->n == cap) {
            cap = cap ? 2 * cap : 1024;
            ReachRow *nr = realloc(out->rows, cap * sizeof *nr);
            if (nr == NULL) {
                snprintf(err, errsz, "%s:%ld: out of memory", path, lineno);
                rc = -1;
                break;
            }
            out->rows = nr;
        }
        ReachRow *r = &out->rows[out->n++];
        *r = (ReachRow){
            .t0 = v[0],
            .t1 = v[1],
            .q = {v[2], v[3], v[4], v[5]},
            .p = {v[6], v[7], v[8], v[9]},
            .phi = {v[10], v[11]},
            .ten = {v[12], v[13]},
        };
        out->all_q = out->n == 1 ? r->q : box_union(out->all_q, r->q);
        out->all_p = out->n == 1 ? r->p : box_union(out->all_p, r->p);
    }
    if (rc == 0 && ferror(f)) {
        snprintf(err, errsz, "%s: read error", path);
        rc = -1;
    }
    if (rc == 0 && lineno < 2) {
        snprintf(err, errsz, "%s:%ld: expected the %s '%s'", path, lineno + 1,
                 lineno == 0 ? "first line" : "header", lineno == 0 ? REACH_MAGIC : header);
        rc = -1;
    }
    if (rc == 0 && out->n == 0) {
        snprintf(err, errsz, "%s:%ld: no rows after the header", path, lineno + 1);
        rc = -1;
    }
    free(line);
    fclose(f);
    if (rc != 0) {
        reach_free(out);
    }
    return rc;
}

void reach_free(ReachSet *set) {
    free(set->rows);
    set->rows = NULL;
    set->n = 0;
}

size_t reach_count(const ReachSet *set, double t) {
    // the first row with t0 > t, by bisection
    size_t lo = 0, hi = set->n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (set->rows[mid].t0 <= t) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    return lo;
}

const ReachRow *reach_at(const ReachSet *set, double t) {
    size_t k = reach_count(set, t);
    // the rows hold over closed intervals: the last one still at its t1
    if (k == 0 || !(t < set->rows[k - 1].t1 || (k == set->n && t == set->rows[k - 1].t1))) {
        return NULL;
    }
    return &set->rows[k - 1];
}
