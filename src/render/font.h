// The signed-distance-field font atlas of assets/ (made by assets/mkatlas.c): glyph boxes
// and metrics from font_sdf.txt, distances from font_sdf.png. Plain data, no GL.
#pragma once

#include <stddef.h>
#include <stdint.h>

#define FONT_GLYPHS_MAX 160

// one glyph: its box in the atlas and where it sits relative to the pen
typedef struct {
    uint32_t cp;    // Unicode code point
    int x, y, w, h; // box in the atlas [texel], y down
    int left, top;  // box origin relative to the pen on the baseline, y up [px at size]
    float advance;  // pen advance [px at size]
} Glyph;

typedef struct {
    int atlas_w, atlas_h;            // atlas size [texel]
    uint8_t *atlas;                  // atlas_w * atlas_h distances, 128 = on the outline (owned)
    float size;                      // pixel size the atlas was made at [px]
    float spread;                    // distance the 0..255 range covers each way [px at size]
    float ascender, descender, line; // font metrics [px at size], descender < 0
    int nglyphs;
    Glyph glyphs[FONT_GLYPHS_MAX];
    int ascii[128]; // index into glyphs of each ASCII code point, -1 if none
} Font;

// read DIR/assets/font_sdf.txt and DIR/assets/font_sdf.png. Returns 0, or -1 with the
// file name and the problem in err.
int font_load(Font *font, const char *data_dir, char *err, size_t errsz);

// free what font owns.
void font_fini(Font *font);

// the glyph of code point cp, or the '?' glyph (or NULL) when the atlas lacks it
const Glyph *font_glyph(const Font *font, uint32_t cp);

// decode the next UTF-8 character of *s and advance *s; invalid bytes give U+FFFD
uint32_t font_next_cp(const char **s);

// width of text at pixel size px [px]
float font_text_width(const Font *font, const char *text, float px);
