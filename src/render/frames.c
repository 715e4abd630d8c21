#include "frames.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "io/outfile.h"

long frames_count(double duration, double fps) {
    return (long)floor(duration * fps + FRAMES_EPS) + 1;
}

double frames_time(long k, double fps) {
    return (double)k / fps;
}

void frames_name(char *buf, size_t n, const char *dir, long k) {
    snprintf(buf, n, "%s/frame_%06ld.png", dir, k);
}

// mkdir -p: each prefix of path in turn
static int make_dirs(const char *dir, char *err, size_t errsz) {
    char p[4096];
    if (snprintf(p, sizeof p, "%s", dir) >= (int)sizeof p) {
        snprintf(err, errsz, "%s: path too long", dir);
        return -1;
    }
    for (char *s = p + 1;; s++) {
        if (*s != '/' && *s != '\0') {
            continue;
        }
        char c = *s;
        *s = '\0';
        if (mkdir(p, 0777) != 0 && errno != EEXIST) {
            snprintf(err, errsz, "%s: cannot create folder %s: %s", dir, p, strerror(errno));
            return -1;
        }
        struct stat st;
        if (stat(p, &st) != 0 || !S_ISDIR(st.st_mode)) {
            snprintf(err, errsz, "%s: cannot create folder: %s is not a folder", dir, p);
            return -1;
        }
        *s = c;
        if (c == '\0') {
            break;
        }
    }
    return 0;
}

int frames_prepare_dir(const char *dir, char *err, size_t errsz) {
    if (dir[0] == '\0') {
        snprintf(err, errsz, "the output folder name is empty");
        return -1;
    }
    if (make_dirs(dir, err, errsz) != 0) {
        return -1;
    }
    // a probe file proves we can create and write files there (made and removed as any frame
    // is, through a registered temporary file)
    char probe[4200], why[4400];
    snprintf(probe, sizeof probe, "%s/.quadtether-probe", dir);
    if (io_out_probe(probe, why, sizeof why) != 0) {
        snprintf(err, errsz, "%s: cannot write in this folder: %s", dir, strerror(errno));
        return -1;
    }
    return 0;
}

long frames_next_free(const char *dir) {
    DIR *d = opendir(dir);
    if (d == NULL) {
        return 0;
    }
    long next = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        long k;
        char tail[8];
        if (sscanf(e->d_name, "frame_%ld.%7s", &k, tail) == 2 && strcmp(tail, "png") == 0 &&
            k >= 0 && k + 1 > next) {
            next = k + 1;
        }
    }
    closedir(d);
    return next;
}
