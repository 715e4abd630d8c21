#include "load.h"

#include <ctype.h>
#include <errno.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <nettle/sha2.h>

#include "formats.h"

// a network file larger than this is refused before it is parsed
#define NN_FILE_MAX ((size_t)256 << 20)

void *nn_fail(char *err, size_t errsz, const char *fmt, ...) {
    if (err != NULL && errsz > 0) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, errsz, fmt, ap);
        va_end(ap);
        // one line whatever the file held: control characters (a name's newline) become '?'
        for (char *p = err; *p != '\0'; p++) {
            if ((unsigned char)*p < 0x20 || *p == 0x7f) {
                *p = '?';
            }
        }
    }
    return NULL;
}

int nn_have_onnx(void) {
#ifdef QT_NN_ONNX
    return 1;
#else
    return 0;
#endif
}

// does name end in "." ext (ext lowercase), ignoring case?
static int has_ext(const char *name, const char *ext) {
    const char *slash = strrchr(name, '/');
    const char *dot = strrchr(slash != NULL ? slash + 1 : name, '.');
    if (dot == NULL || strlen(dot + 1) != strlen(ext)) {
        return 0;
    }
    for (size_t i = 0; ext[i] != '\0'; i++) {
        if (tolower((unsigned char)dot[1 + i]) != ext[i]) {
            return 0;
        }
    }
    return 1;
}

void nn_sha256_hex(const void *data, size_t len, char hex[65]) {
    struct sha256_ctx ctx;
    uint8_t digest[SHA256_DIGEST_SIZE];
    sha256_init(&ctx);
    sha256_update(&ctx, len, data);
    sha256_digest(&ctx, sizeof digest, digest);
    static const char digits[] = "0123456789abcdef";
    for (int i = 0; i < SHA256_DIGEST_SIZE; i++) {
        hex[2 * i] = digits[digest[i] >> 4];
        hex[2 * i + 1] = digits[digest[i] & 15];
    }
    hex[64] = '\0';
}

Net *nn_load_bytes(const char *name, const unsigned char *data, size_t len, NnFileInfo *info,
                   char *err, size_t errsz) {
    NnFileInfo local;
    if (info == NULL) {
        info = &local;
    }
    memset(info, 0, sizeof *info);
    int onnx = has_ext(name, "onnx");
    if (!onnx && !has_ext(name, "nnet")) {
        return nn_fail(err, errsz, "%s: unknown network format (expected .onnx or .nnet)", name);
    }
    info->format = onnx ? NN_FORMAT_ONNX : NN_FORMAT_NNET;
    if (len == 0) {
        return nn_fail(err, errsz, "%s: file is empty", name);
    }
    if (len > NN_FILE_MAX) {
        return nn_fail(err, errsz, "%s: file is too large (more than %zu MiB)", name,
                       NN_FILE_MAX >> 20);
    }
    nn_sha256_hex(data, len, info->sha256);
    if (!onnx) {
        return nn_nnet_read(name, data, len, err, errsz);
    }
#ifdef QT_NN_ONNX
    return nn_onnx_read(name, data, len, info, err, errsz);
#else
    return nn_fail(err, errsz,
                   "%s: this build reads no ONNX files (built without protobuf-c and onnx.proto; "
                   "-Dnn=enabled to require them)",
                   name);
#endif
}

Net *nn_load(const char *path, NnFileInfo *info, char *err, size_t errsz) {
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        return nn_fail(err, errsz, "%s: cannot open (%s)", path, strerror(errno));
    }
    size_t cap = 1 << 16, len = 0;
    unsigned char *buf = malloc(cap);
    if (buf == NULL) {
        fclose(f);
        return nn_fail(err, errsz, "%s: out of memory", path);
    }
    // read whole, growing the buffer, until the end or one byte past the limit
    for (;;) {
        size_t got = fread(buf + len, 1, cap - len, f);
        len += got;
        if (len > NN_FILE_MAX) {
            break;
        }
        if (len < cap) {
            if (ferror(f)) {
                int e = errno;
                free(buf);
                fclose(f);
                return nn_fail(err, errsz, "%s: cannot read (%s)", path,
                               e != 0 ? strerror(e) : "read error");
            }
            break;
        }
        size_t ncap = cap * 2 > NN_FILE_MAX + 1 ? NN_FILE_MAX + 1 : cap * 2;
        unsigned char *nb = realloc(buf, ncap);
        if (nb == NULL) {
            free(buf);
            fclose(f);
            return nn_fail(err, errsz, "%s: out of memory", path);
        }
        buf = nb;
        cap = ncap;
    }
    fclose(f);
    Net *net = nn_load_bytes(path, buf, len, info, err, errsz);
    free(buf);
    return net;
}
