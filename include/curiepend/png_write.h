/* PNG files written atomically (through curiepend/atomic_file.h: temporary name +
 * fsync + rename, so a crash or a full disk leaves the previous good file or the new
 * good file). The same pixels and options give the same bytes. */
#ifndef CURIEPEND_PNG_WRITE_H
#define CURIEPEND_PNG_WRITE_H

#include <stddef.h>
#include <stdint.h>

#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cpdio_png_opts {
    int level;  /* zlib level 0..9 (default 1 if negative) */
    int filter; /* 0 = NONE, 1 = UP (default), 2 = all filters */
} cpdio_png_opts;

/* Check the options (NULL = defaults) and resolve them: *out gets level and filter. */
cpd_status cpdio_png_opts_resolve(const cpdio_png_opts *o, cpdio_png_opts *out);

/* Write RGBA8 (top row first) to path atomically; o = NULL for the defaults. */
cpd_status cpdio_png_write(const char *path, const uint8_t *rgba, int w, int h, const cpdio_png_opts *o);

/* The two halves of cpdio_png_write, for encoders on several threads whose files
 * appear in order (curiepend/png_queue.h): the bytes it would write (malloc'ed into
 * *png, *len bytes; free them), and those bytes written to path atomically. */
cpd_status cpdio_png_encode(const uint8_t *rgba, int w, int h, const cpdio_png_opts *o, uint8_t **png,
                            size_t *len);
cpd_status cpdio_png_write_bytes(const char *path, const uint8_t *png, size_t len);

#ifdef __cplusplus
}
#endif
#endif
