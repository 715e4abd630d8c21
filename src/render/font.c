#include "font.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pngio.h"

// the metrics file: "key value..." lines, '#' comments
static int parse_metrics(Font *font, const char *path, char *err, size_t errsz) {
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        snprintf(err, errsz, "%s: cannot read: %s", path, strerror(errno));
        return -1;
    }
    char line[256];
    int lineno = 0, have = 0;
    while (fgets(line, sizeof line, f)) {
        lineno++;
        if (line[0] == '#' || line[0] == '\n') {
            continue;
        }
        Glyph g;
        unsigned cp;
        int ok;
        if (strncmp(line, "glyph ", 6) == 0) {
            ok = sscanf(line + 6, "%u %d %d %d %d %d %d %f", &cp, &g.x, &g.y, &g.w, &g.h, &g.left,
                        &g.top, &g.advance) == 8 &&
                 font->nglyphs < FONT_GLYPHS_MAX && g.x >= 0 && g.y >= 0 && g.w >= 0 && g.h >= 0;
            if (ok) {
                g.cp = cp;
                font->glyphs[font->nglyphs++] = g;
            }
        } else if (strncmp(line, "atlas ", 6) == 0) {
            ok = sscanf(line + 6, "%d %d", &font->atlas_w, &font->atlas_h) == 2;
            have |= 1;
        } else if (strncmp(line, "size ", 5) == 0) {
            ok = sscanf(line + 5, "%f", &font->size) == 1 && font->size > 0;
            have |= 2;
        } else if (strncmp(line, "spread ", 7) == 0) {
            ok = sscanf(line + 7, "%f", &font->spread) == 1 && font->spread > 0;
            have |= 4;
        } else if (strncmp(line, "ascender ", 9) == 0) {
            ok = sscanf(line + 9, "%f", &font->ascender) == 1;
            have |= 8;
        } else if (strncmp(line, "descender ", 10) == 0) {
            ok = sscanf(line + 10, "%f", &font->descender) == 1;
            have |= 16;
        } else if (strncmp(line, "line ", 5) == 0) {
            ok = sscanf(line + 5, "%f", &font->line) == 1;
            have |= 32;
        } else {
            ok = 0;
        }
        if (!ok) {
            snprintf(err, errsz, "%s:%d: cannot read this line", path, lineno);
            fclose(f);
            return -1;
        }
    }
    fclose(f);
    if (have != 63 || font->nglyphs == 0) {
        snprintf(err, errsz,
                 "%s: incomplete (needs atlas, size, spread, ascender, descender, "
                 "line and glyph lines)",
                 path);
        return -1;
    }
    return 0;
}

int font_load(Font *font, const char *data_dir, char *err, size_t errsz) {
    memset(font, 0, sizeof *font);
    char path[4096];
    snprintf(path, sizeof path, "%s/assets/font_sdf.txt", data_dir);
    if (parse_metrics(font, path, err, errsz) != 0) {
        return -1;
    }
    snprintf(path, sizeof path, "%s/assets/font_sdf.png", data_dir);
    uint8_t *px;
    int w, h, ch;
    if (pngin_read(path, &px, &w, &h, &ch, err, errsz) != 0) {
        return -1;
    }
    if (w != font->atlas_w || h != font->atlas_h || ch != 1) {
        snprintf(err, errsz, "%s: expected a %dx%d grey image, got %dx%d with %d channels", path,
                 font->atlas_w, font->atlas_h, w, h, ch);
        free(px);
        return -1;
    }
    font->atlas = px;
    // every glyph box must lie inside the atlas
    for (int i = 0; i < 128; i++) {
        font->ascii[i] = -1;
    }
    for (int i = 0; i < font->nglyphs; i++) {
        const Glyph *g = &font->glyphs[i];
        if (g->x + g->w > w || g->y + g->h > h) {
            snprintf(err, errsz, "%s: glyph U+%04X lies outside the atlas", path, (unsigned)g->cp);
            font_fini(font);
            return -1;
        }
        if (g->cp < 128) {
            font->ascii[g->cp] = i;
        }
    }
    return 0;
}

void font_fini(Font *font) {
    free(font->atlas);
    font->atlas = NULL;
}

const Glyph *font_glyph(const Font *font, uint32_t cp) {
    if (cp < 128) {
        int i = font->ascii[cp];
        if (i >= 0) {
            return &font->glyphs[i];
        }
    } else {
        for (int i = 0; i < font->nglyphs; i++) {
            if (font->glyphs[i].cp == cp) {
                return &font->glyphs[i];
            }
        }
    }
    int q = font->ascii['?'];
    return q >= 0 ? &font->glyphs[q] : NULL;
}

uint32_t font_next_cp(const char **s) {
    const unsigned char *p = (const unsigned char *)*s;
    uint32_t c = p[0];
    int n = c < 0x80             ? 0
            : (c & 0xE0) == 0xC0 ? 1
            : (c & 0xF0) == 0xE0 ? 2
            : (c & 0xF8) == 0xF0 ? 3
                                 : -1;
    if (n < 0) {
        *s += 1;
        return 0xFFFD;
    }
    uint32_t cp = n == 0 ? c : c & (0x3Fu >> n);
    for (int k = 1; k <= n; k++) {
        if ((p[k] & 0xC0) != 0x80) {
            *s += k;
            return 0xFFFD;
        }
        cp = (cp << 6) | (p[k] & 0x3Fu);
    }
    *s += n + 1;
    return cp;
}

float font_text_width(const Font *font, const char *text, float px) {
    float w = 0.0f;
    const char *s = text;
    while (*s) {
        const Glyph *g = font_glyph(font, font_next_cp(&s));
        if (g) {
            w += g->advance;
        }
    }
    return w * px / font->size;
}
