#include "cover.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

// a run of pixels in a row: columns x0 .. x1 - 1
typedef struct {
    int x0, x1;
} Run;

// the rectangles of one kind still growing downward, and their start rows
typedef struct {
    Run *run;
    int *y0;
    int n;
    Run *nrun; // the next row's, swapped in by merge_row
    int *ny0;
} Open;

static int open_init(Open *o, int cap) {
    o->run = malloc((size_t)cap * sizeof *o->run);
    o->nrun = malloc((size_t)cap * sizeof *o->nrun);
    o->y0 = malloc((size_t)cap * sizeof *o->y0);
    o->ny0 = malloc((size_t)cap * sizeof *o->ny0);
    o->n = 0;
    return o->run && o->nrun && o->y0 && o->ny0 ? 0 : -1;
}

static void open_fini(Open *o) {
    free(o->run);
    free(o->nrun);
    free(o->y0);
    free(o->ny0);
}

// row y's runs (sorted, disjoint) against the open rectangles: a run the same as an open
// rectangle's extends it, an open rectangle with no such run ends above y (emitted), a new
// run starts a rectangle at y
static void merge_row(Open *o, const Run *runs, int nr, int y, bool edge, CoverEmit emit,
                      void *user) {
    int i = 0, j = 0, m = 0;
    while (i < o->n || j < nr) {
        if (i < o->n && j < nr && o->run[i].x0 == runs[j].x0 && o->run[i].x1 == runs[j].x1) {
            o->nrun[m] = o->run[i];
            o->ny0[m++] = o->y0[i];
            i++;
            j++;
        } else if (i < o->n && (j == nr || o->run[i].x0 <= runs[j].x0)) {
            emit(user, edge, o->run[i].x0, o->y0[i], o->run[i].x1, y);
            i++;
        } else {
            o->nrun[m] = runs[j++];
            o->ny0[m++] = y;
        }
    }
    Run *tr = o->run;
    o->run = o->nrun;
    o->nrun = tr;
    int *ty = o->y0;
    o->y0 = o->ny0;
    o->ny0 = ty;
    o->n = m;
}

// the runs of the set cells of row[0 .. n), offset by dx, clipped to [0, w)
static int row_runs(const uint8_t *row, int n, int dx, int w, Run *out) {
    int k = 0;
    for (int x = 0; x < n;) {
        if (!row[x]) {
            x++;
            continue;
        }
        int a = x;
        while (x < n && row[x]) {
            x++;
        }
        int x0 = a + dx, x1 = x + dx;
        x0 = x0 < 0 ? 0 : x0;
        x1 = x1 > w ? w : x1;
        if (x1 > x0) {
            out[k++] = (Run){x0, x1};
        }
    }
    return k;
}

static int clampi(int v, int lo, int hi) {
    return v < lo ? lo : v > hi ? hi : v;
}

// the boxes by a row of theirs (first rows, or the rows after their last): box order[e] for
// e in first[r] .. first[r + 1] - 1 has it at grid row r. Boxes off the grid are left out.
static void bucket(const CoverBox *boxes, size_t n, bool ends, int gx0, int gx1, int gy0, int gy1,
                   int *first, int *order) {
    int gh = gy1 - gy0;
    memset(first, 0, ((size_t)gh + 2) * sizeof *first);
    for (int pass = 0; pass < 2; pass++) {
        for (size_t i = 0; i < n; i++) {
            const CoverBox *b = &boxes[i];
            int y0 = clampi(b->y0, gy0, gy1), y1 = clampi(b->y1, gy0, gy1);
            if (y1 <= y0 || clampi(b->x1, gx0, gx1) <= clampi(b->x0, gx0, gx1)) {
                continue;
            }
            int r = (ends ? y1 : y0) - gy0;
            if (pass == 0) {
                first[r + 1]++;
            } else {
                order[first[r]++] = (int)i;
            }
        }
        if (pass == 0) {
            for (int r = 0; r <= gh; r++) {
                first[r + 1] += first[r];
            }
        } else {
            // each first[r] has moved on to where bucket r + 1 starts
            memmove(first + 1, first, ((size_t)gh + 1) * sizeof *first);
            first[0] = 0;
        }
    }
}

int cover_union(const CoverBox *boxes, size_t n, int w, int h, int rim, CoverEmit emit,
                void *user) {
    rim = rim < 0 ? 0 : rim;
    // the grid worked on: the boxes' extent, at most rim px past the frame. Outside the grid
    // counts as outside the union, so where the union leaves the frame its false rim lies in
    // that margin, off the frame.
    int gx0 = w + rim, gx1 = -rim, gy0 = h + rim, gy1 = -rim;
    for (size_t i = 0; i < n; i++) {
        const CoverBox *b = &boxes[i];
        if (b->x1 > b->x0 && b->y1 > b->y0) {
            gx0 = b->x0 < gx0 ? b->x0 : gx0;
            gx1 = b->x1 > gx1 ? b->x1 : gx1;
            gy0 = b->y0 < gy0 ? b->y0 : gy0;
            gy1 = b->y1 > gy1 ? b->y1 : gy1;
        }
    }
    gx0 = clampi(gx0, -rim, w + rim);
    gx1 = clampi(gx1, -rim, w + rim);
    gy0 = clampi(gy0, -rim, h + rim);
    gy1 = clampi(gy1, -rim, h + rim);
    if (gx1 <= gx0 || gy1 <= gy0) {
        return 0;
    }
    int gw = gx1 - gx0, gh = gy1 - gy0, R = 2 * rim + 1;

    int rc = -1;
    int *sfirst = malloc(((size_t)gh + 2) * sizeof *sfirst);
    int *efirst = malloc(((size_t)gh + 2) * sizeof *efirst);
    int *sorder = malloc((n + 1) * sizeof *sorder), *eorder = malloc((n + 1) * sizeof *eorder);
    int *diff = calloc((size_t)gw + 1, sizeof *diff);
    int *colcnt = calloc((size_t)gw, sizeof *colcnt);
    uint8_t *cov = malloc((size_t)R * (size_t)gw), *hrow = malloc((size_t)R * (size_t)gw);
    uint8_t *inside = malloc((size_t)gw), *edge = malloc((size_t)gw);
    Run *runs = malloc(((size_t)gw / 2 + 2) * sizeof *runs);
    Open oin = {0}, oedge = {0};
    if (!sfirst || !efirst || !sorder || !eorder || !diff || !colcnt || !cov || !hrow || !inside ||
        !edge || !runs || open_init(&oin, gw / 2 + 2) != 0 || open_init(&oedge, gw / 2 + 2) != 0) {
        goto out;
    }
    bucket(boxes, n, false, gx0, gx1, gy0, gy1, sfirst, sorder);
    bucket(boxes, n, true, gx0, gx1, gy0, gy1, efirst, eorder);

    // row by row: the coverage (a running sum over a difference row), the coverage eroded
    // across by rim, and per column how many of the last R rows are eroded-covered; row y is
    // finished once row y + rim is in, inside where all of rows y - rim .. y + rim are
    for (int yy = 0; yy < gh + rim; yy++) {
        if (yy < gh) {
            for (int pass = 0; pass < 2; pass++) {
                const int *first = pass ? efirst : sfirst, *order = pass ? eorder : sorder;
                for (int e = first[yy]; e < first[yy + 1]; e++) {
                    const CoverBox *b = &boxes[order[e]];
                    int a = clampi(b->x0, gx0, gx1) - gx0, z = clampi(b->x1, gx0, gx1) - gx0;
                    diff[a] += pass ? -1 : 1;
                    diff[z] -= pass ? -1 : 1;
                }
            }
            uint8_t *c = cov + (size_t)(yy % R) * (size_t)gw;
            uint8_t *hr = hrow + (size_t)(yy % R) * (size_t)gw;
            int sum = 0;
            for (int x = 0; x < gw; x++) {
                sum += diff[x];
                c[x] = sum > 0;
            }
            // eroded across: set where all of x - rim .. x + rim is covered
            memset(hr, 0, (size_t)gw);
            int nc = row_runs(c, gw, 0, gw, runs);
            for (int i = 0; i < nc; i++) {
                for (int k = runs[i].x0 + rim; k < runs[i].x1 - rim; k++) {
                    hr[k] = 1;
                }
            }
            for (int x = 0; x < gw; x++) {
                colcnt[x] += hr[x];
            }
        }
        int y = yy - rim;
        if (y < 0) {
            continue;
        }
        // a window cut by the grid's top or bottom has fewer than R rows: never inside
        const uint8_t *c = cov + (size_t)(y % R) * (size_t)gw;
        for (int x = 0; x < gw; x++) {
            inside[x] = c[x] && colcnt[x] == R;
            edge[x] = c[x] && !inside[x];
        }
        int fy = y + gy0; // the frame's row
        bool in_frame = fy >= 0 && fy < h;
        int nr = in_frame ? row_runs(inside, gw, gx0, w, runs) : 0;
        merge_row(&oin, runs, nr, fy, false, emit, user);
        nr = in_frame ? row_runs(edge, gw, gx0, w, runs) : 0;
        merge_row(&oedge, runs, nr, fy, true, emit, user);
        if (y - rim >= 0) {
            const uint8_t *old = hrow + (size_t)((y - rim) % R) * (size_t)gw;
            for (int x = 0; x < gw; x++) {
                colcnt[x] -= old[x];
            }
        }
    }
    merge_row(&oin, runs, 0, gy1, false, emit, user);
    merge_row(&oedge, runs, 0, gy1, true, emit, user);
    rc = 0;
out:
    open_fini(&oin);
    open_fini(&oedge);
    free(sfirst);
    free(efirst);
    free(sorder);
    free(eorder);
    free(diff);
    free(colcnt);
    free(cov);
    free(hrow);
    free(inside);
    free(edge);
    free(runs);
    return rc;
}
