#include "fuzz_common.h"

#include <dirent.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "config/util.h"

#define SLOTS 4

static char scratch[512];
static char paths[SLOTS][640];

// remove the scratch folder and whatever the loaders or the saver left in it
static void scratch_remove(void) {
    DIR *d = opendir(scratch);
    if (d != NULL) {
        struct dirent *e;
        while ((e = readdir(d)) != NULL) {
            if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0) {
                char p[1024];
                snprintf(p, sizeof p, "%s/%s", scratch, e->d_name);
                unlink(p);
            }
        }
        closedir(d);
    }
    rmdir(scratch);
}

static const char *scratch_dir(void) {
    if (scratch[0] == '\0') {
        const char *tmp = getenv("TMPDIR");
        snprintf(scratch, sizeof scratch, "%s/qtfuzz-XXXXXX", tmp && tmp[0] ? tmp : "/tmp");
        if (mkdtemp(scratch) == NULL) {
            perror("fuzz: mkdtemp");
            abort();
        }
        atexit(scratch_remove);
    }
    return scratch;
}

const char *fuzz_path(int slot, const char *name) {
    if (slot < 0 || slot >= SLOTS) {
        abort();
    }
    snprintf(paths[slot], sizeof paths[slot], "%s/%s", scratch_dir(), name);
    return paths[slot];
}

const char *fuzz_file(int slot, const char *name, const void *data, size_t len) {
    const char *path = fuzz_path(slot, name);
    FILE *f = fopen(path, "wb");
    if (f == NULL || (len > 0 && fwrite(data, 1, len, f) != len) || fclose(f) != 0) {
        perror(path);
        abort();
    }
    return path;
}

char *fuzz_read(const char *path, size_t *len) {
    char err[512];
    return cfg_read_all(path, len, err, sizeof err);
}

void fuzz_note(const char *fmt, ...) {
    static int verbose = -1;
    if (verbose < 0) {
        verbose = getenv("FUZZ_VERBOSE") != NULL;
    }
    if (verbose) {
        va_list ap;
        va_start(ap, fmt);
        vfprintf(stderr, fmt, ap);
        va_end(ap);
        fputc('\n', stderr);
    }
}
