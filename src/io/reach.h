// The enclosure file `quadtether verify` writes (DIR/reach.csv): one row per interval of time
// [t0, t1], each a box holding the drone's and the payload's position (and the swing angle and
// tension) of every flight from the verified box throughout it; the rows are contiguous and in
// time order. Its format (the first line, the columns) and its reader; `render --reach` draws
// what it reads (render/scene.c). libc and POSIX only.
#pragma once

#include <stdbool.h>
#include <stddef.h>

#define REACH_FILE  "reach.csv"             // the file in the folder verify --out wrote
#define REACH_MAGIC "# quadtether reach v1" // its first line
#define REACH_COLS  14                      // values a row holds

// the header line, the columns in the order a row gives them
extern const char *const reach_columns[REACH_COLS];

// an axis-aligned box in the plane [m]
typedef struct {
    double x0, x1, z0, z1; // x from x0 to x1, z from z0 to z1
} ReachBox;

// one row of reach.csv
typedef struct {
    double t0, t1;         // the interval of time [s], t0 < t1
    ReachBox q, p;         // the drone's (x_q, z_q) and the payload's (x_p, z_p) box [m]
    double phi[2], ten[2]; // the swing angle [rad] and the tension [N]: lowest, highest
} ReachRow;

typedef struct {
    ReachRow *rows;  // in time order, each row's t0 the previous row's t1
    size_t n;        // rows, at least one
    ReachBox all_q;  // the drone's boxes of every row together [m]
    ReachBox all_p;  // the payload's [m]
    char path[4200]; // DIR/reach.csv, for messages
} ReachSet;

// read DIR/reach.csv into *out (reach_free it). Returns 0, or -1 with one line in err naming
// the folder, or the file and line: a missing folder or file, a first line or header that is
// not the format's, a field that is not a finite number, a row of the wrong length, a last
// line without its newline (a truncated file), t0 >= t1, a lowest value above its highest,
// rows out of time order or with a gap between them, no rows.
int reach_load(const char *dir, ReachSet *out, char *err, size_t errsz);

// release what reach_load allocated (a zeroed set is allowed)
void reach_free(ReachSet *set);

// rows with t0 <= t [s]: the ones the swept enclosure at t holds
size_t reach_count(const ReachSet *set, double t);

// the row with t0 <= t < t1 (the last row also at its own t1), or NULL before the first row
// and after the last
const ReachRow *reach_at(const ReachSet *set, double t);
