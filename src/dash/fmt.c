#include "fmt.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "sim/channel.h"

// write s right-aligned in width columns (s is ASCII)
static void right_align(char *buf, size_t n, const char *s, int width) {
    int len = (int)strlen(s);
    int pad = width > len ? width - len : 0;
    snprintf(buf, n, "%*s%s", pad, "", s);
}

void fmt_fixed(char *buf, size_t n, double v, int width, int decimals, bool plus) {
    char tmp[64];
    if (isnan(v)) {
        right_align(buf, n, "nan", width);
        return;
    }
    if (isinf(v)) {
        right_align(buf, n, v > 0 ? (plus ? "+inf" : "inf") : "-inf", width);
        return;
    }
    for (int d = decimals; d >= 0; d--) {
        snprintf(tmp, sizeof tmp, plus ? "%+.*f" : "%.*f", d, v);
        if (strspn(tmp, "+-0.") == strlen(tmp)) {
            // rounds to zero: no "-0.000"
            snprintf(tmp, sizeof tmp, plus ? "%+.*f" : "%.*f", d, 0.0);
        }
        if ((int)strlen(tmp) <= width) {
            right_align(buf, n, tmp, width);
            return;
        }
    }
    for (int d = 2; d >= 0; d--) {
        snprintf(tmp, sizeof tmp, plus ? "%+.*e" : "%.*e", d, v);
        if ((int)strlen(tmp) <= width) {
            right_align(buf, n, tmp, width);
            return;
        }
    }
    int w = width < 63 ? width : 63;
    memset(tmp, '#', (size_t)w);
    tmp[w] = '\0';
    snprintf(buf, n, "%s", tmp);
}

void fmt_compact(char *buf, size_t n, double v, int width) {
    char tmp[64];
    for (int prec = 4; prec >= 1; prec--) {
        snprintf(tmp, sizeof tmp, "%.*g", prec, v);
        if ((int)strlen(tmp) <= width) {
            snprintf(buf, n, "%s", tmp);
            return;
        }
    }
    // "1e+05" is wider than needed: drop the '+' and leading zeros of the exponent
    snprintf(tmp, sizeof tmp, "%.0e", v);
    char *e = strchr(tmp, 'e');
    if (e != NULL) {
        int ex = atoi(e + 1);
        snprintf(e, sizeof tmp - (size_t)(e - tmp), "e%d", ex);
    }
    if ((int)strlen(tmp) > width) {
        int w = width < 63 ? width : 63;
        memset(tmp, '#', (size_t)w);
        tmp[w] = '\0';
    }
    snprintf(buf, n, "%s", tmp);
}

double fmt_round_sig(double v, int digits) {
    if (v == 0.0 || !isfinite(v)) {
        return v;
    }
    char tmp[64];
    snprintf(tmp, sizeof tmp, "%.*e", digits - 1, v);
    return strtod(tmp, NULL);
}

void fmt_speed(char *buf, size_t n, double speed) {
    if (speed == SPEED_MAX) {
        snprintf(buf, n, "max");
    } else {
        snprintf(buf, n, "%gx", speed);
    }
}

void fmt_rtf(char *buf, size_t n, double rtf) {
    if (rtf < 10.0) {
        snprintf(buf, n, "%.2fx", rtf);
    } else if (rtf < 100.0) {
        snprintf(buf, n, "%.1fx", rtf);
    } else {
        snprintf(buf, n, "%.0fx", rtf);
    }
}

void fmt_path_tail(char *buf, size_t n, const char *path, int width, bool unicode) {
    int len = (int)strlen(path);
    if (width <= 0) {
        snprintf(buf, n, "%s", "");
        return;
    }
    if (len <= width) {
        snprintf(buf, n, "%s", path);
        return;
    }
    const char *ell = unicode ? "…" : "...";
    int ew = unicode ? 1 : 3;
    if (width <= ew) {
        snprintf(buf, n, "%.*s", width, path + len - width);
        return;
    }
    // keep the tail, starting at a '/' when one is near enough
    const char *tail = path + len - (width - ew);
    const char *slash = strchr(tail, '/');
    if (slash != NULL && slash - tail < (width - ew) / 2) {
        tail = slash;
    }
    snprintf(buf, n, "%s%s", ell, tail);
}

int fmt_parse_gain(const char *text, double *out, char *err, size_t errsz) {
    while (isspace((unsigned char)*text)) {
        text++;
    }
    if (*text == '\0') {
        snprintf(err, errsz, "type a number");
        return -1;
    }
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    while (isspace((unsigned char)*end)) {
        end++;
    }
    if (end == text || *end != '\0') {
        snprintf(err, errsz, "'%.32s' is not a number", text);
        return -1;
    }
    if (!isfinite(v) || errno == ERANGE) {
        snprintf(err, errsz, "'%.32s' is out of range", text);
        return -1;
    }
    if (v < 0.0) {
        snprintf(err, errsz, "gains are >= 0 (the signs live in the cascade)");
        return -1;
    }
    if (v > 1e9) {
        snprintf(err, errsz, "%g is too large (at most 1e9)", v);
        return -1;
    }
    *out = v == 0.0 ? 0.0 : v; // no -0
    return 0;
}

bool fmt_unicode_ok(const char *codeset, const char *term) {
    if (codeset == NULL ||
        (strcasecmp(codeset, "UTF-8") != 0 && strcasecmp(codeset, "UTF8") != 0)) {
        return false;
    }
    if (term == NULL || *term == '\0') {
        return false;
    }
    // consoles and old terminals without braille or box-drawing glyphs
    static const char *const limited[] = {"linux", "vt", "dumb", "ansi", "cons", "sun", "pcansi"};
    for (size_t i = 0; i < sizeof limited / sizeof limited[0]; i++) {
        if (strncmp(term, limited[i], strlen(limited[i])) == 0) {
            return false;
        }
    }
    return true;
}
