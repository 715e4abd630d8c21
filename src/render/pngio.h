// PNG files with libpng: frames written under a temporary name and renamed, images read
// back (the font atlas, tests). The only includer of <png.h>.
#pragma once

#include <stddef.h>
#include <stdint.h>

// write w x h pixels given as 8-bit RGBA (rows top first, tightly packed) to path as an
// 8-bit RGB PNG (the alpha byte is dropped) with zlib level 0..9 and filter NONE, through
// io_out_open: a frame appears under path only when complete (a hidden temporary file in the
// same folder, renamed), a replaced frame keeps its mode. Returns 0, or -1 with "path: what
// went wrong" in err (nothing is left behind). Safe to call from any thread.
int pngout_write(const char *path, const uint8_t *rgba, int w, int h, int level, char *err,
                 size_t errsz);

// read an 8-bit grey, grey+alpha, RGB or RGBA PNG (palette and 16-bit are converted to 8-bit).
// *pixels is malloc'd, rows top first, *channels values per pixel. Returns 0, or -1 with
// a message in err.
int pngin_read(const char *path, uint8_t **pixels, int *w, int *h, int *channels, char *err,
               size_t errsz);
