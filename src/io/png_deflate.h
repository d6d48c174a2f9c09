/* PNG bytes made with libdeflate (private to the io library; curiepend/png_write.h
 * chooses it for filter NONE).
 *
 * libpng has no hook for another deflate, so this module writes the few chunks of an
 * 8-bit RGB/RGBA, non-interlaced, unfiltered PNG itself: the signature, IHDR, the
 * fixed tEXt "Software" = "curiepend" (what the libpng path writes), the zlib stream
 * of the rows in IDAT chunks, IEND. The rows are compressed in one libdeflate call,
 * so the bytes depend only on the pixels, the level and the libdeflate version. */
#ifndef CPDIO_PNG_DEFLATE_H
#define CPDIO_PNG_DEFLATE_H

#include <stddef.h>
#include <stdint.h>

#include "curiepend/status.h"

/* The largest IDAT chunk written (a frame of the default size takes one). */
#define CPDIO_PNG_DEFLATE_IDAT_MAX_BYTES ((size_t)1 << 20)

/* RGBA8 rows (top first, w*h*4 bytes) as PNG file bytes: RGB when every alpha is 255,
 * else RGBA; level 0..9 (0 = stored blocks, 1 = fastest). *png is malloc'ed (*len
 * bytes), NULL/0 on failure. w, h are positive and w*h*4 fits (the caller checks). */
cpd_status cpdio_png_deflate_encode(const uint8_t *rgba, int w, int h, int level, uint8_t **png, size_t *len);

#endif
