#include "pngio.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <png.h>

#include "io/outfile.h"

// libpng's own message, first error wins; the first member of both the writer's and the
// reader's context, so one error callback serves both
typedef struct {
    char msg[200];
} PngErr;

static void on_error(png_structp png, png_const_charp msg) {
    PngErr *pe = png_get_error_ptr(png);
    if (pe->msg[0] == '\0') {
        snprintf(pe->msg, sizeof pe->msg, "%s", msg);
    }
    png_longjmp(png, 1);
}

// what the write callbacks report back
typedef struct {
    PngErr e;
    FILE *f;
    int err_no; // errno of a failed write, 0 if none
} PngIo;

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

// libpng jumps back here on error; the volatile locals survive the longjmp
static int write_stream(PngIo *io, const uint8_t *rgba, int w, int h, int level) {
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &io->e, on_error, on_warning);
    if (png == NULL) {
        snprintf(io->e.msg, sizeof io->e.msg, "out of memory");
        return -1;
    }
    png_infop info = png_create_info_struct(png);
    if (info == NULL) {
        png_destroy_write_struct(&png, NULL);
        snprintf(io->e.msg, sizeof io->e.msg, "out of memory");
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
    IoOut out;
    if (io_out_open(&out, path, 0, err, errsz) != 0) {
        return -1;
    }
    PngIo io = {.f = out.f};
    // the buffer outlives the stream: freed after commit or abort
    static const size_t bufsz = 1 << 18;
    char *buf = malloc(bufsz);
    if (buf) {
        setvbuf(io.f, buf, _IOFBF, bufsz);
    }
    errno = 0;
    int rc = 0;
    if (write_stream(&io, rgba, w, h, level) != 0) {
        io_out_abort(&out);
        snprintf(err, errsz, "%s: cannot write: %s", path,
                 io.err_no ? strerror(io.err_no) : io.e.msg);
        rc = -1;
    } else if (io_out_commit(&out, err, errsz) != 0) {
        rc = -1;
    }
    free(buf);
    return rc;
}

// reading: into a malloc'd buffer; the pointers a longjmp must not lose live in a struct
typedef struct {
    PngErr e;
    FILE *f;
    uint8_t *pixels;
    png_bytep *rows;
} PngRead;

static int read_stream(PngRead *rd, int *w, int *h, int *channels) {
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &rd->e, on_error, on_warning);
    if (png == NULL) {
        snprintf(rd->e.msg, sizeof rd->e.msg, "out of memory");
        return -1;
    }
    png_infop info = png_create_info_struct(png);
    if (info == NULL) {
        png_destroy_read_struct(&png, NULL, NULL);
        snprintf(rd->e.msg, sizeof rd->e.msg, "out of memory");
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
        snprintf(rd->e.msg, sizeof rd->e.msg, "unsupported image size %lux%lu", (unsigned long)pw,
                 (unsigned long)ph);
        png_destroy_read_struct(&png, &info, NULL);
        return -1;
    }
    size_t stride = (size_t)pw * (size_t)ch;
    rd->pixels = malloc(stride * ph);
    rd->rows = malloc(sizeof *rd->rows * ph);
    if (rd->pixels == NULL || rd->rows == NULL) {
        snprintf(rd->e.msg, sizeof rd->e.msg, "out of memory");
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
        snprintf(err, errsz, "%s: %s", path, rd.e.msg);
        return -1;
    }
    *pixels = rd.pixels;
    return 0;
}
