/* PNG files read as RGBA8 (any colour type and bit depth), with the image size
 * checked from the header before any pixel memory is allocated: a small file that
 * declares a huge image (a decompression bomb) is refused, not decoded. */
#ifndef CURIEPEND_PNG_READ_H
#define CURIEPEND_PNG_READ_H

#include <stddef.h>
#include <stdint.h>

#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The default pixel cap: the renderer's largest frame, 8192 x 8192 (scenario keys
 * output.width_px/height_px), i.e. 256 MiB of RGBA8. */
#define CPDIO_PNG_MAX_SIDE_PX 8192
#define CPDIO_PNG_MAX_PIXELS_DEFAULT ((long long)CPDIO_PNG_MAX_SIDE_PX * CPDIO_PNG_MAX_SIDE_PX)

/* Width and height from the IHDR chunk only (signature and IHDR are checked, the
 * rest of the file is not read). */
cpd_status cpdio_png_info(const char *path, int *w, int *h);

/* Read any PNG as RGBA8 with the default cap; *rgba is malloc'ed (free it); on
 * failure *rgba = NULL and *w = *h = 0. */
cpd_status cpdio_png_read(const char *path, uint8_t **rgba, int *w, int *h);

/* As cpdio_png_read with a pixel cap (max_pixels <= 0: the default) and a reusable
 * buffer: *rgba (capacity *cap bytes, may be NULL/0) is reused when large enough and
 * grown otherwise; it stays the caller's to free, also on failure. */
cpd_status cpdio_png_read_into(const char *path, long long max_pixels, uint8_t **rgba, size_t *cap, int *w,
                               int *h);

#ifdef __cplusplus
}
#endif
#endif
