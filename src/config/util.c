#include "util.h"

#include <errno.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int cfg_errf(char *err, size_t n, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, n, fmt, ap);
    va_end(ap);
    return -1;
}

FILE *cfg_open_read(const char *path, char *err, size_t n) {
    struct stat st;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {
        cfg_errf(err, n, "%s: is a directory, not a file", path);
        return NULL;
    }
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        cfg_errf(err, n, "%s: cannot open: %s", path, strerror(errno));
    }
    return f;
}

char *cfg_read_all(const char *path, size_t *len, char *err, size_t n) {
    FILE *f = cfg_open_read(path, err, n);
    if (f == NULL) {
        return NULL;
    }
    size_t cap = 4096, got = 0;
    char *buf = malloc(cap);
    while (buf != NULL) {
        got += fread(buf + got, 1, cap - 1 - got, f);
        if (got < cap - 1) {
            break;
        }
        char *nb = realloc(buf, cap * 2);
        if (nb == NULL) {
            free(buf);
            buf = NULL;
            break;
        }
        buf = nb;
        cap *= 2;
    }
    int saved = errno;
    bool bad = buf == NULL || ferror(f);
    fclose(f);
    if (bad) {
        cfg_errf(err, n, "%s: cannot read: %s", path, buf ? strerror(saved) : "out of memory");
        free(buf);
        return NULL;
    }
    buf[got] = '\0';
    *len = got;
    return buf;
}

void cfg_show(const char *text, size_t len, char *buf, size_t n) {
    size_t o = 0;
    for (size_t i = 0; i < len; i++) {
        unsigned char c = (unsigned char)text[i];
        char esc[8];
        if (c == '\n') {
            snprintf(esc, sizeof esc, "\\n");
        } else if (c == '\t') {
            snprintf(esc, sizeof esc, "\\t");
        } else if (c == '\0') {
            snprintf(esc, sizeof esc, "\\0");
        } else if (c < 0x20 || c == 0x7f) {
            snprintf(esc, sizeof esc, "\\x%02X", c);
        } else {
            esc[0] = (char)c;
            esc[1] = '\0';
        }
        size_t el = strlen(esc);
        if (o + el + 4 > n) {
            snprintf(buf + o, n - o, "...");
            return;
        }
        memcpy(buf + o, esc, el);
        o += el;
    }
    buf[o] = '\0';
}
