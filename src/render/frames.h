// The frame schedule on simulation time and the frame files: frame k is taken at t = k/fps,
// from t = 0 to the last instant <= the duration, and named DIR/frame_%06d.png.
#pragma once

#include <stddef.h>

// tolerance when comparing times on the frame grid [s]; the batch render steps its Sim to the
// last step with t <= frames_time(k) + FRAMES_EPS (snap_advance, sim/capture.h)
#define FRAMES_EPS 1e-9

// number of frames in duration [s] at fps: floor(duration fps + 1e-9) + 1
long frames_count(double duration, double fps);

// simulation time of frame k [s]
double frames_time(long k, double fps);

// DIR/frame_NNNNNN.png for frame k
void frames_name(char *buf, size_t n, const char *dir, long k);

// create dir and its parents as needed and check that files can be made in it. Returns 0,
// or -1 with "dir: what is wrong" in err.
int frames_prepare_dir(const char *dir, char *err, size_t errsz);

// one past the highest frame number already in dir (0 when there is none)
long frames_next_free(const char *dir);
