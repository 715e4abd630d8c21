#include "pngio.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <png.h>

// what libpng's callbacks report back; the first error wins
typedef struct {
    FILE *f;
    int err_no;    // errno of a failed write or flush, 0 if none
    char msg[200]; // libpng's own message
} PngIo;

static void on_error(png_structp png, png_const_charp msg) {
    PngIo *io = png_get_error_ptr(png);
    if (io->msg[0] == '\0') {
        snprintf(io->msg, sizeof io->msg, "%s", msg);
    }
    png_longjmp(png, 1);
}

static void on_warning(png_structp png, png_const_charp msg) {
    (void)png;
    (void)msg;
}

static void on_write(png_structp png, png_bytep data, size_t n) {
    PngIo *io = png_get_io_ptr(png);
    if (fwrite(data, 1, n, io->f) != n) {
        io->err_no = errno ? errno : EIO;
        png_error(png, "write failed");
    }
}

static void on_flush(png_structp png) {
    (void)png; // the file is flushed once, at the end
}

// the temporary name: hidden, beside the final one, unique to this process
static void tmp_name(const char *path, char *tmp, size_t n) {
    const char *slash = strrchr(path, '/');
    size_t dirlen = slash ? (size_t)(slash - path) + 1 : 0;
    snprintf(tmp, n, "%.*s.%s.%ld.tmp", (int)dirlen, path, path + dirlen, (long)getpid());
}

// libpng jumps back here on error; the volatile locals survive the longjmp
static int write_stream(PngIo *io, const uint8_t *rgba, int w, int h, int level) {
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, io, on_error, on_warning);
    if (png == NULL) {
        snprintf(io->msg, sizeof io->msg, "out of memory");
        return -1;
    }
    png_infop info = png_create_info_struct(png);
    if (info == NULL) {
        png_destroy_write_struct(&png, NULL);
        snprintf(io->msg, sizeof io->msg, "out of memory");
        return -1;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return -1;
    }
    png_set_write_fn(png, io, on_write, on_flush);
    png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
    png_set_compression_level(png, level);
    png_set_compression_buffer_size(png, 1 << 17);
    png_write_info(png, info);
    // the rows come as RGBA; libpng drops the alpha byte on the way
    png_set_filler(png, 0, PNG_FILLER_AFTER);
    size_t stride = (size_t)w * 4;
    for (int y = 0; y < h; y++) {
        png_write_row(png, (png_const_bytep)(rgba + (size_t)y * stride));
    }
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return 0;
}

int pngout_write(const char *path, const uint8_t *rgba, int w, int h, int level, char *err,
                 size_t errsz) {
    char tmp[4096];
    tmp_name(path, tmp, sizeof tmp);
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0666);
    if (fd < 0) {
        snprintf(err, errsz, "%s: cannot write: %s", path, strerror(errno));
        return -1;
    }
    PngIo io = {.f = fdopen(fd, "wb")};
    if (io.f == NULL) {
        snprintf(err, errsz, "%s: cannot write: %s", path, strerror(errno));
        close(fd);
        unlink(tmp);
        return -1;
    }
    static const size_t bufsz = 1 << 18;
    char *buf = malloc(bufsz);
    if (buf) {
        setvbuf(io.f, buf, _IOFBF, bufsz);
    }
    errno = 0;
    int rc = write_stream(&io, rgba, w, h, level);
    if (rc == 0 && fflush(io.f) != 0) {
        io.err_no = errno ? errno : EIO;
        rc = -1;
    }
    if (fclose(io.f) != 0 && rc == 0) {
        io.err_no = errno ? errno : EIO;
        rc = -1;
    }
    free(buf);
    if (rc == 0 && rename(tmp, path) != 0) {
        io.err_no = errno;
        rc = -1;
    }
    if (rc != 0) {
        unlink(tmp);
        snprintf(err, errsz, "%s: cannot write: %s", path,
                 io.err_no ? strerror(io.err_no) : io.msg);
        return -1;
    }
    return 0;
}

// reading: into a malloc'd buffer; the pointers a longjmp must not lose live in a struct
typedef struct {
    FILE *f;
    uint8_t *pixels;
    png_bytep *rows;
    char msg[200];
} PngRead;

static void on_read_error(png_structp png, png_const_charp msg) {
    PngRead *rd = png_get_error_ptr(png);
    if (rd->msg[0] == '\0') {
        snprintf(rd->msg, sizeof rd->msg, "%s", msg);
    }
    png_longjmp(png, 1);
}

static int read_stream(PngRead *rd, int *w, int *h, int *channels) {
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, rd, on_read_error, on_warning);
    if (png == NULL) {
        snprintf(rd->msg, sizeof rd->msg, "out of memory");
        return -1;
    }
    png_infop info = png_create_info_struct(png);
    if (info == NULL) {
        png_destroy_read_struct(&png, NULL, NULL);
        snprintf(rd->msg, sizeof rd->msg, "out of memory");
        return -1;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, NULL);
        return -1;
    }
    png_init_io(png, rd->f);
    png_read_info(png, info);
    // everything to 8 bits per channel, no palette
    png_set_expand(png);
    png_set_strip_16(png);
    png_read_update_info(png, info);
    png_uint_32 pw = png_get_image_width(png, info), ph = png_get_image_height(png, info);
    int ch = png_get_channels(png, info);
    if (pw == 0 || ph == 0 || pw > 16384 || ph > 16384) {
        snprintf(rd->msg, sizeof rd->msg, "unsupported image size %lux%lu", (unsigned long)pw,
                 (unsigned long)ph);
        png_destroy_read_struct(&png, &info, NULL);
        return -1;
    }
    size_t stride = (size_t)pw * (size_t)ch;
    rd->pixels = malloc(stride * ph);
    rd->rows = malloc(sizeof *rd->rows * ph);
    if (rd->pixels == NULL || rd->rows == NULL) {
        snprintf(rd->msg, sizeof rd->msg, "out of memory");
        png_destroy_read_struct(&png, &info, NULL);
        return -1;
    }
    for (png_uint_32 y = 0; y < ph; y++) {
        rd->rows[y] = rd->pixels + y * stride;
    }
    png_read_image(png, rd->rows);
    png_read_end(png, NULL);
    png_destroy_read_struct(&png, &info, NULL);
    *w = (int)pw;
    *h = (int)ph;
    *channels = ch;
    return 0;
}

int pngin_read(const char *path, uint8_t **pixels, int *w, int *h, int *channels, char *err,
               size_t errsz) {
    PngRead rd = {.f = fopen(path, "rb")};
    if (rd.f == NULL) {
        snprintf(err, errsz, "%s: cannot read: %s", path, strerror(errno));
        return -1;
    }
    unsigned char sig[8];
    if (fread(sig, 1, sizeof sig, rd.f) != sizeof sig || png_sig_cmp(sig, 0, sizeof sig) != 0) {
        snprintf(err, errsz, "%s: not a PNG file", path);
        fclose(rd.f);
        return -1;
    }
    rewind(rd.f);
    int rc = read_stream(&rd, w, h, channels);
    fclose(rd.f);
    free(rd.rows);
    if (rc != 0) {
        free(rd.pixels);
        snprintf(err, errsz, "%s: %s", path, rd.msg);
        return -1;
    }
    *pixels = rd.pixels;
    return 0;
}
