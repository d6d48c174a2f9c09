/* Glyph atlas and text layout (render_text.h), rasterized through the io library's
 * FreeType module (curiepend/text_ft.h). */
#include "render_text.h"

#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "curiepend/text_ft.h"

/* printable ASCII plus the few symbols the overlays use: ° θ − ′ · – µ */
static const uint32_t extra_codepoints[] = { 0x00B0, 0x03B8, 0x2212, 0x2032, 0x00B7, 0x2013, 0x00B5 };
#define N_ASCII (127 - 32)
#define N_EXTRA ((int)(sizeof extra_codepoints / sizeof extra_codepoints[0]))
#define N_GLYPHS (N_ASCII + N_EXTRA)
#define ATLAS_W 1024

typedef struct glyph {
    int x, y, w, h; /* atlas rectangle */
    int left, top;  /* bitmap offset from the pen: right, up */
    int advance;    /* whole pixels */
} glyph;

struct cpdr_font {
    int nsizes;
    int size_px[CPDR_FONT_MAX_SIZES];
    int ascent_px[CPDR_FONT_MAX_SIZES];
    int line_px[CPDR_FONT_MAX_SIZES];
    glyph g[CPDR_FONT_MAX_SIZES][N_GLYPHS];
    int atlas_w, atlas_h;
    uint8_t *atlas;
};

static uint32_t glyph_codepoint(int i)
{
    return i < N_ASCII ? (uint32_t)(32 + i) : extra_codepoints[i - N_ASCII];
}

static int glyph_index(uint32_t cp)
{
    if (cp >= 32 && cp < 127)
        return (int)cp - 32;
    for (int i = 0; i < N_EXTRA; i++)
        if (extra_codepoints[i] == cp)
            return N_ASCII + i;
    return '?' - 32;
}

/* pass 1 measures (atlas == NULL), pass 2 copies bitmaps; shelf packing with 1 px gaps */
static cpd_status rasterize(cpdio_text *face, cpdr_font *f, uint8_t *atlas, int *height_out)
{
    int pen_x = 1, pen_y = 1, shelf_h = 0;
    for (int s = 0; s < f->nsizes; s++) {
        cpd_status st = cpdio_text_set_size(face, f->size_px[s]);
        if (st.code)
            return st;
        f->ascent_px[s] = cpdio_text_ascent_px(face);
        f->line_px[s] = cpdio_text_line_px(face);
        for (int i = 0; i < N_GLYPHS; i++) {
            cpdio_glyph gs;
            if ((st = cpdio_text_glyph(face, glyph_codepoint(i), 1, &gs)).code)
                return st;
            const int w = gs.width, h = gs.rows;
            if (pen_x + w + 1 > ATLAS_W) {
                pen_x = 1;
                pen_y += shelf_h + 1;
                shelf_h = 0;
            }
            glyph *g = &f->g[s][i];
            g->x = pen_x;
            g->y = pen_y;
            g->w = w;
            g->h = h;
            g->left = gs.left;
            g->top = gs.top;
            g->advance = (int)((gs.advance_26_6 + 32) >> 6);
            if (atlas)
                for (int row = 0; row < h; row++)
                    memcpy(atlas + (size_t)(pen_y + row) * ATLAS_W + pen_x,
                           gs.bitmap + (ptrdiff_t)row * gs.pitch, (size_t)w);
            pen_x += w + 1;
            if (h > shelf_h)
                shelf_h = h;
        }
    }
    *height_out = pen_y + shelf_h + 1;
    return cpd_ok();
}

cpd_status cpdr_font_create(const char *path, const int *sizes_px, int nsizes, cpdr_font **out)
{
    *out = NULL;
    if (nsizes < 1 || nsizes > CPDR_FONT_MAX_SIZES)
        return cpd_error(CPD_ERR_INPUT, "font: %d sizes (allowed 1..%d)", nsizes, CPDR_FONT_MAX_SIZES);
    cpdio_text *face = NULL;
    cpd_status st = cpdio_text_open(path, &face);
    if (st.code)
        return st;
    cpdr_font *f = calloc(1, sizeof *f);
    if (!f)
        st = cpd_error(CPD_ERR_RUNTIME, "out of memory (font)");
    int h = 0;
    if (!st.code) {
        f->nsizes = nsizes;
        for (int s = 0; s < nsizes; s++)
            f->size_px[s] = sizes_px[s] < 4 ? 4 : sizes_px[s];
        st = rasterize(face, f, NULL, &h);
    }
    if (!st.code) {
        f->atlas_w = ATLAS_W;
        f->atlas_h = h;
        f->atlas = calloc((size_t)ATLAS_W * (size_t)h, 1);
        if (!f->atlas)
            st = cpd_error(CPD_ERR_RUNTIME, "out of memory (glyph atlas)");
    }
    if (!st.code)
        st = rasterize(face, f, f->atlas, &h);
    cpdio_text_close(face);
    if (st.code) {
        cpdr_font_destroy(f);
        return st;
    }
    *out = f;
    return cpd_ok();
}

void cpdr_font_destroy(cpdr_font *f)
{
    if (!f)
        return;
    free(f->atlas);
    free(f);
}

const uint8_t *cpdr_font_atlas(const cpdr_font *f, int *w, int *h)
{
    *w = f->atlas_w;
    *h = f->atlas_h;
    return f->atlas;
}

static int clamp_size(const cpdr_font *f, int s)
{
    return s < 0 ? 0 : (s >= f->nsizes ? f->nsizes - 1 : s);
}

int cpdr_font_size_px(const cpdr_font *f, int size_idx)
{
    return f->size_px[clamp_size(f, size_idx)];
}

int cpdr_font_ascent_px(const cpdr_font *f, int size_idx)
{
    return f->ascent_px[clamp_size(f, size_idx)];
}

int cpdr_font_line_px(const cpdr_font *f, int size_idx)
{
    return f->line_px[clamp_size(f, size_idx)];
}

int cpdr_text_width_px(const cpdr_font *f, int size_idx, const char *utf8)
{
    const int s = clamp_size(f, size_idx);
    int w = 0;
    while (*utf8)
        w += f->g[s][glyph_index(cpdio_utf8_next(&utf8))].advance;
    return w;
}

int cpdr_text_layout(const cpdr_font *f, int size_idx, const char *utf8, int x_px, int baseline_px,
                     cpdr_glyph_quad *out, int cap)
{
    const int s = clamp_size(f, size_idx);
    const float iw = 1.0f / (float)f->atlas_w, ih = 1.0f / (float)f->atlas_h;
    int n = 0, pen = x_px;
    while (*utf8) {
        const glyph *g = &f->g[s][glyph_index(cpdio_utf8_next(&utf8))];
        if (g->w > 0 && g->h > 0 && n < cap) {
            cpdr_glyph_quad *q = &out[n++];
            q->x0 = (float)(pen + g->left);
            q->y0 = (float)(baseline_px - g->top);
            q->x1 = q->x0 + (float)g->w;
            q->y1 = q->y0 + (float)g->h;
            q->u0 = (float)g->x * iw;
            q->v0 = (float)g->y * ih;
            q->u1 = (float)(g->x + g->w) * iw;
            q->v1 = (float)(g->y + g->h) * ih;
        }
        pen += g->advance;
    }
    return n;
}
