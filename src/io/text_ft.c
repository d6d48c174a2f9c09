/* FreeType face and UTF-8 decoding (text_ft.h): the only file that includes FreeType. */
#include "curiepend/text_ft.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <stdio.h>
#include <stdlib.h>

struct cpdio_text {
    FT_Library lib;
    FT_Face face;
    int size_px; /* the size last set on the face (0 = none) */
};

cpd_status cpdio_text_open(const char *path, cpdio_text **out)
{
    *out = NULL;
    if (!path || !*path)
        return cpd_error(CPD_ERR_INPUT, "font: no font file given");
    FILE *probe = fopen(path, "rb");
    if (!probe)
        return cpd_error(CPD_ERR_RUNTIME, "font %s not found (install fonts-dejavu-core or pass --font FILE)",
                         path);
    fclose(probe);
    cpdio_text *t = calloc(1, sizeof *t);
    if (!t)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory (font)");
    if (FT_Init_FreeType(&t->lib)) {
        free(t);
        return cpd_error(CPD_ERR_RUNTIME, "FreeType initialisation failed");
    }
    if (FT_New_Face(t->lib, path, 0, &t->face)) {
        FT_Done_FreeType(t->lib);
        free(t);
        return cpd_error(CPD_ERR_RUNTIME, "font %s: FreeType cannot read it (not a TrueType/OpenType font?)",
                         path);
    }
    *out = t;
    return cpd_ok();
}

void cpdio_text_close(cpdio_text *t)
{
    if (!t)
        return;
    FT_Done_Face(t->face);
    FT_Done_FreeType(t->lib);
    free(t);
}

cpd_status cpdio_text_check(const char *path)
{
    cpdio_text *t = NULL;
    cpd_status st = cpdio_text_open(path, &t);
    cpdio_text_close(t);
    return st;
}

cpd_status cpdio_text_set_size(cpdio_text *t, int size_px)
{
    if (t->size_px == size_px)
        return cpd_ok();
    if (FT_Set_Pixel_Sizes(t->face, 0, (FT_UInt)size_px))
        return cpd_error(CPD_ERR_RUNTIME, "FreeType: cannot set size %d px", size_px);
    t->size_px = size_px;
    return cpd_ok();
}

int cpdio_text_ascent_px(const cpdio_text *t)
{
    return (int)((t->face->size->metrics.ascender + 63) >> 6);
}

int cpdio_text_line_px(const cpdio_text *t)
{
    return (int)((t->face->size->metrics.height + 63) >> 6);
}

cpd_status cpdio_text_glyph(cpdio_text *t, uint32_t cp, int render, cpdio_glyph *out)
{
    const FT_UInt gi = FT_Get_Char_Index(t->face, cp);
    if (FT_Load_Glyph(t->face, gi, render ? FT_LOAD_RENDER : FT_LOAD_DEFAULT))
        return cpd_error(CPD_ERR_RUNTIME, "FreeType: cannot render U+%04X", (unsigned)cp);
    const FT_GlyphSlot g = t->face->glyph;
    out->index = gi;
    out->width = (int)g->bitmap.width;
    out->rows = (int)g->bitmap.rows;
    out->pitch = g->bitmap.pitch;
    out->left = g->bitmap_left;
    out->top = g->bitmap_top;
    out->advance_26_6 = g->advance.x;
    out->bitmap = render ? g->bitmap.buffer : NULL;
    return cpd_ok();
}

long cpdio_text_kerning(cpdio_text *t, unsigned prev_index, unsigned index)
{
    if (!prev_index || !index || !FT_HAS_KERNING(t->face))
        return 0;
    FT_Vector k;
    if (FT_Get_Kerning(t->face, prev_index, index, FT_KERNING_DEFAULT, &k))
        return 0;
    return k.x;
}

uint32_t cpdio_utf8_next(const char **sp)
{
    const unsigned char *s = (const unsigned char *)*sp;
    uint32_t cp = '?';
    int n = 1;
    if (s[0] < 0x80) {
        cp = s[0];
    } else if ((s[0] & 0xE0) == 0xC0 && (s[1] & 0xC0) == 0x80) {
        cp = ((uint32_t)(s[0] & 0x1F) << 6) | (s[1] & 0x3F);
        n = 2;
    } else if ((s[0] & 0xF0) == 0xE0 && (s[1] & 0xC0) == 0x80 && (s[2] & 0xC0) == 0x80) {
        cp = ((uint32_t)(s[0] & 0x0F) << 12) | ((uint32_t)(s[1] & 0x3F) << 6) | (s[2] & 0x3F);
        n = 3;
    }
    *sp += n;
    return cp;
}
