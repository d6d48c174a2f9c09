/* Text for the renderer (GL-free): FreeType rasterizes a small glyph set of one font
 * at a few pixel sizes into one 8-bit coverage atlas; layout turns UTF-8 strings into
 * pixel quads (top-left origin, y down) with atlas texture coordinates. render.c
 * uploads the atlas and draws the quads. Private to the renderer. */
#ifndef CURIEPEND_RENDER_TEXT_H
#define CURIEPEND_RENDER_TEXT_H

#include <stdint.h>

#include "curiepend/status.h"

#define CPDR_FONT_MAX_SIZES 4

typedef struct cpdr_font cpdr_font;

typedef struct cpdr_glyph_quad {
    float x0, y0, x1, y1; /* pixels, y down */
    float u0, v0, u1, v1; /* atlas texture coordinates */
} cpdr_glyph_quad;

/* Rasterize the glyph set at each of sizes_px[0..nsizes-1]; a missing or unreadable
 * font file is an error that names the path. */
cpd_status cpdr_font_create(const char *path, const int *sizes_px, int nsizes, cpdr_font **out);
void cpdr_font_destroy(cpdr_font *f);

/* The coverage atlas (w*h bytes, row 0 = v 0). */
const uint8_t *cpdr_font_atlas(const cpdr_font *f, int *w, int *h);

int cpdr_font_size_px(const cpdr_font *f, int size_idx);
int cpdr_font_ascent_px(const cpdr_font *f, int size_idx); /* baseline below the line top */
int cpdr_font_line_px(const cpdr_font *f, int size_idx);   /* line height */

/* Advance width of a UTF-8 string in pixels. */
int cpdr_text_width_px(const cpdr_font *f, int size_idx, const char *utf8);

/* Lay out `utf8` with the pen starting at (x_px, baseline_px), both snapped to whole
 * pixels so glyph bitmaps map 1:1 onto pixels. Writes at most `cap` quads; returns
 * the number written (blanks make none). */
int cpdr_text_layout(const cpdr_font *f, int size_idx, const char *utf8, int x_px, int baseline_px,
                     cpdr_glyph_quad *out, int cap);

#endif
