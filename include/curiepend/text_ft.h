/* One FreeType face and UTF-8 decoding, shared by the CPU plots (src/io/plot.c) and the
 * renderer's glyph atlas (src/render/render_text.c). GL-free, so the io library's
 * figures need no GL. No FreeType type leaks out of this header. */
#ifndef CURIEPEND_TEXT_FT_H
#define CURIEPEND_TEXT_FT_H

#include <stdint.h>

#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* DejaVu Sans from Debian's fonts-dejavu-core: the program's default font. */
#define CPDIO_FONT_DEFAULT "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"

typedef struct cpdio_text cpdio_text;

/* One rendered (or measured) glyph; bitmap is owned by the face and valid until the
 * next cpdio_text_glyph call. */
typedef struct cpdio_glyph {
    unsigned index;        /* the face's glyph index (for kerning) */
    int width, rows;       /* bitmap size [px] */
    int pitch;             /* bytes per bitmap row */
    int left, top;         /* bitmap offset from the pen: right, up [px] */
    long advance_26_6;     /* horizontal advance, 26.6 fixed point */
    const uint8_t *bitmap; /* 8-bit coverage, NULL when only measured */
} cpdio_glyph;

/* Open the font file; a missing or unreadable file is an error naming the path
 * (CPD_ERR_RUNTIME, as any missing resource). */
cpd_status cpdio_text_open(const char *path, cpdio_text **out);
void cpdio_text_close(cpdio_text *t);

/* Check that `path` is a font FreeType can read (open + close). */
cpd_status cpdio_text_check(const char *path);

/* Set the pixel size of the following glyph calls (no work when unchanged). */
cpd_status cpdio_text_set_size(cpdio_text *t, int size_px);

/* Ascender and line height at the current size, rounded up to whole pixels. */
int cpdio_text_ascent_px(const cpdio_text *t);
int cpdio_text_line_px(const cpdio_text *t);

/* Load code point cp at the current size; render = 0 measures only. */
cpd_status cpdio_text_glyph(cpdio_text *t, uint32_t cp, int render, cpdio_glyph *out);

/* Kerning between two glyph indices at the current size, 26.6 (0 without kerning). */
long cpdio_text_kerning(cpdio_text *t, unsigned prev_index, unsigned index);

/* Next code point of a UTF-8 string (1-3 byte forms; an invalid byte reads as '?'). */
uint32_t cpdio_utf8_next(const char **s);

#ifdef __cplusplus
}
#endif
#endif
