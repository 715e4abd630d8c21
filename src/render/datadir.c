#include "datadir.h"

#include <limits.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef QT_DATA_DIR
#error "QT_DATA_DIR (the installed data folder) must be defined by the build"
#endif
#ifndef QT_SOURCE_DIR
#error "QT_SOURCE_DIR (the source tree) must be defined by the build"
#endif
#ifndef QT_BUILD_DIR
#error "QT_BUILD_DIR (the build tree) must be defined by the build"
#endif

static bool has_shaders(const char *dir) {
    char p[4096];
    snprintf(p, sizeof p, "%s/shaders/scene.vert.glsl", dir);
    return access(p, R_OK) == 0;
}

static int take(const char *dir, char *out, size_t n, char *err, size_t errsz) {
    if (strlen(dir) >= n) {
        snprintf(err, errsz, "data folder path too long: %s", dir);
        return -1;
    }
    snprintf(out, n, "%s", dir);
    return 0;
}

// is this executable inside the build tree? (compared by inode, so symlinks do not matter)
static bool in_build_tree(void) {
    struct stat root;
    if (stat(QT_BUILD_DIR, &root) != 0) {
        return false;
    }
    char p[4096];
    ssize_t k = readlink("/proc/self/exe", p, sizeof p - 1);
    if (k <= 0) {
        return false;
    }
    p[k] = '\0';
    // each parent folder of the executable in turn
    for (char *slash = strrchr(p, '/'); slash && slash > p; slash = strrchr(p, '/')) {
        *slash = '\0';
        struct stat st;
        if (stat(p, &st) == 0 && st.st_dev == root.st_dev && st.st_ino == root.st_ino) {
            return true;
        }
    }
    return false;
}

int datadir_find(const char *opt, char *out, size_t n, char *err, size_t errsz) {
    if (opt) {
        if (!has_shaders(opt)) {
            snprintf(err, errsz, "--data-dir %s: no shaders/scene.vert.glsl there", opt);
            return -1;
        }
        return take(opt, out, n, err, errsz);
    }
    const char *env = getenv("QUADTETHER_DATA");
    if (env && env[0]) {
        if (!has_shaders(env)) {
            snprintf(err, errsz, "QUADTETHER_DATA=%s: no shaders/scene.vert.glsl there", env);
            return -1;
        }
        return take(env, out, n, err, errsz);
    }
    if (in_build_tree() && has_shaders(QT_SOURCE_DIR)) {
        return take(QT_SOURCE_DIR, out, n, err, errsz);
    }
    if (has_shaders(QT_DATA_DIR)) {
        return take(QT_DATA_DIR, out, n, err, errsz);
    }
    if (has_shaders(QT_SOURCE_DIR)) {
        return take(QT_SOURCE_DIR, out, n, err, errsz);
    }
    snprintf(err, errsz,
             "no shaders found in %s (installed) or %s (source tree); give --data-dir DIR or "
             "set QUADTETHER_DATA",
             QT_DATA_DIR, QT_SOURCE_DIR);
    return -1;
}
