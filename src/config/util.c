#include "util.h"

#include <errno.h>
#include <math.h>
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
    // text that is not UTF-8 shows its high bytes escaped too, so the message stays readable
    bool utf8 = cfg_utf8_valid(text, len);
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
        } else if (c < 0x20 || c == 0x7f || (!utf8 && c >= 0x80)) {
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

bool cfg_parse_double(const char *text, double *v) {
    char *end;
    *v = strtod(text, &end);
    // strtod's ERANGE also marks underflow, which still gives the nearest double
    return end != text && *end == '\0' && isfinite(*v);
}

bool cfg_utf8_valid(const char *text, size_t len) {
    const unsigned char *s = (const unsigned char *)text;
    for (size_t i = 0; i < len;) {
        unsigned c = s[i];
        size_t n = c < 0x80             ? 1
                   : (c & 0xE0) == 0xC0 ? 2
                   : (c & 0xF0) == 0xE0 ? 3
                   : (c & 0xF8) == 0xF0 ? 4
                                        : 0;
        if (n == 0 || i + n > len) {
            return false;
        }
        unsigned cp = n == 1 ? c : c & (0x7Fu >> n);
        for (size_t j = 1; j < n; j++) {
            if ((s[i + j] & 0xC0) != 0x80) {
                return false;
            }
            cp = cp << 6 | (s[i + j] & 0x3Fu);
        }
        // no overlong forms, no surrogates, nothing past U+10FFFF
        static const unsigned least[5] = {0, 0, 0x80, 0x800, 0x10000};
        if (cp < least[n] || (cp >= 0xD800 && cp <= 0xDFFF) || cp > 0x10FFFF) {
            return false;
        }
        i += n;
    }
    return true;
}

void cfg_path_tidy(char *path) {
    if (path[0] == '\0') {
        return; // no path at all
    }
    bool abs = path[0] == '/';
    size_t out = abs ? 1 : 0, kept = 0; // kept: parts written that a ".." may take back
    const char *p = path;
    while (*p) {
        while (*p == '/') {
            p++;
        }
        size_t n = strcspn(p, "/");
        if (n == 0 || (n == 1 && p[0] == '.')) {
            p += n;
            continue;
        }
        if (n == 2 && p[0] == '.' && p[1] == '.') {
            if (kept > 0) {
                // drop the last part written, and its slash
                while (out > (abs ? 1 : 0) && path[out - 1] != '/') {
                    out--;
                }
                out -= out > (abs ? 1 : 0);
                kept--;
                p += n;
                continue;
            }
            if (abs) {
                p += n; // "/.." is "/"
                continue;
            }
        } else {
            kept++;
        }
        // memmove: the part may overlap where it goes (out never passes p)
        if (out > (abs ? 1 : 0)) {
            path[out++] = '/';
        }
        memmove(path + out, p, n);
        out += n;
        p += n;
    }
    if (out == 0) {
        path[out++] = '.';
    }
    path[out] = '\0';
}

bool cfg_same_file(const char *a, const char *b) {
    struct stat sa, sb;
    return stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev &&
           sa.st_ino == sb.st_ino;
}
