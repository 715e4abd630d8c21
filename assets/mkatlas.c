// mkatlas: makes the signed-distance-field font atlas the renderer draws text with.
// Run once; its output (font_sdf.png, font_sdf.txt) is committed, so building quadtether
// does not need FreeType. From this folder:
//
//   cc -O2 -o /tmp/mkatlas mkatlas.c $(pkg-config --cflags --libs freetype2 libpng)
//   /tmp/mkatlas /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf font_sdf.png font_sdf.txt
//
// The glyphs are rendered by FreeType's SDF rasterizer at SIZE pixels with a distance
// spread of SPREAD pixels; a texel value v means a signed distance (v/255 - 0.5) * 2 * SPREAD
// pixels at SIZE, positive inside the glyph. The text file lists every glyph's box in the
// atlas and its metrics in pixels at SIZE.
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ft2build.h>
#include FT_FREETYPE_H
#include FT_MODULE_H
#include <png.h>

#define SIZE    48
#define SPREAD  8
#define ATLAS_W 512
#define PAD     1

// printable ASCII and the few other characters the HUD uses
static const unsigned extra[] = {0xB0, 0xB1, 0xB7, 0x3B8, 0x3C6, 0x2212};

typedef struct {
    unsigned cp;
    int x, y, w, h;      // box in the atlas [texel]
    int left, top;       // bitmap origin relative to the pen, y up [px]
    double advance;      // pen advance [px]
    unsigned char *bits; // w * h distance values
} Glyph;

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: mkatlas FONT.ttf OUT.png OUT.txt\n");
        return 2;
    }
    FT_Library lib;
    FT_Face face;
    if (FT_Init_FreeType(&lib) || FT_New_Face(lib, argv[1], 0, &face)) {
        fprintf(stderr, "mkatlas: cannot open %s\n", argv[1]);
        return 1;
    }
    FT_Int spread = SPREAD;
    FT_Property_Set(lib, "sdf", "spread", &spread);
    FT_Property_Set(lib, "bsdf", "spread", &spread);
    FT_Set_Pixel_Sizes(face, 0, SIZE);

    unsigned cps[128];
    int n = 0;
    for (unsigned c = 32; c < 127; c++) {
        cps[n++] = c;
    }
    for (size_t k = 0; k < sizeof extra / sizeof extra[0]; k++) {
        cps[n++] = extra[k];
    }
    Glyph *g = calloc((size_t)n, sizeof *g);

    // render each glyph, then pack them in shelves
    int x = PAD, y = PAD, shelf = 0;
    for (int i = 0; i < n; i++) {
        if (FT_Load_Char(face, cps[i], FT_LOAD_NO_HINTING) ||
            (cps[i] != ' ' && FT_Render_Glyph(face->glyph, FT_RENDER_MODE_SDF))) {
            fprintf(stderr, "mkatlas: cannot render U+%04X\n", cps[i]);
            return 1;
        }
        FT_GlyphSlot s = face->glyph;
        g[i].cp = cps[i];
        g[i].advance = s->advance.x / 64.0;
        if (cps[i] == ' ') {
            continue;
        }
        g[i].w = (int)s->bitmap.width;
        g[i].h = (int)s->bitmap.rows;
        g[i].left = s->bitmap_left;
        g[i].top = s->bitmap_top;
        g[i].bits = malloc((size_t)(g[i].w * g[i].h));
        for (int r = 0; r < g[i].h; r++) {
            memcpy(g[i].bits + r * g[i].w, s->bitmap.buffer + r * s->bitmap.pitch, (size_t)g[i].w);
        }
        if (x + g[i].w + PAD > ATLAS_W) {
            x = PAD;
            y += shelf + PAD;
            shelf = 0;
        }
        g[i].x = x;
        g[i].y = y;
        x += g[i].w + PAD;
        if (g[i].h > shelf) {
            shelf = g[i].h;
        }
    }
    int atlas_h = y + shelf + PAD;
    atlas_h = (atlas_h + 3) & ~3;
    unsigned char *img = calloc((size_t)(ATLAS_W * atlas_h), 1);
    for (int i = 0; i < n; i++) {
        for (int r = 0; r < g[i].h; r++) {
            memcpy(img + (g[i].y + r) * ATLAS_W + g[i].x, g[i].bits + r * g[i].w, (size_t)g[i].w);
        }
    }

    // the atlas as an 8-bit grey PNG
    FILE *f = fopen(argv[2], "wb");
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(png);
    if (f == NULL || png == NULL || info == NULL || setjmp(png_jmpbuf(png))) {
        fprintf(stderr, "mkatlas: cannot write %s\n", argv[2]);
        return 1;
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, ATLAS_W, (png_uint_32)atlas_h, 8, PNG_COLOR_TYPE_GRAY,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, 9);
    png_write_info(png, info);
    for (int r = 0; r < atlas_h; r++) {
        png_write_row(png, img + r * ATLAS_W);
    }
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    fclose(f);

    // the metrics
    FILE *t = fopen(argv[3], "w");
    if (t == NULL) {
        fprintf(stderr, "mkatlas: cannot write %s\n", argv[3]);
        return 1;
    }
    fprintf(
        t, "# quadtether font atlas made by assets/mkatlas.c from %s %s (see LICENSE-DejaVu.txt)\n",
        face->family_name, face->style_name);
    fprintf(t,
            "# glyph: codepoint x y w h left top advance (atlas texels; pixels at size, y up)\n");
    fprintf(t, "atlas %d %d\n", ATLAS_W, atlas_h);
    fprintf(t, "size %d\nspread %d\n", SIZE, SPREAD);
    fprintf(t, "ascender %.3f\ndescender %.3f\nline %.3f\n", face->size->metrics.ascender / 64.0,
            face->size->metrics.descender / 64.0, face->size->metrics.height / 64.0);
    for (int i = 0; i < n; i++) {
        fprintf(t, "glyph %u %d %d %d %d %d %d %.4f\n", g[i].cp, g[i].x, g[i].y, g[i].w, g[i].h,
                g[i].left, g[i].top, g[i].advance);
    }
    fclose(t);
    fprintf(stderr, "mkatlas: %d glyphs, atlas %dx%d\n", n, ATLAS_W, atlas_h);
    return 0;
}
