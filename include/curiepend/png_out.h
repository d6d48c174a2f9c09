/* PNG files with libpng: atomic writes (temporary name + fsync + rename, so a crash
 * or a full disk leaves the previous good file or the new good file), reading, and
 * a writer queue that encodes on a worker thread. */
#ifndef CURIEPEND_PNG_OUT_H
#define CURIEPEND_PNG_OUT_H

#include <stdint.h>

#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cpdio_png_opts {
    int level;  /* zlib level 0..9 (default 1 if negative) */
    int filter; /* 0 = NONE, 1 = UP (default), 2 = all filters */
} cpdio_png_opts;

/* Write RGBA8 (top row first) to path atomically. */
cpd_status cpdio_png_write(const char *path, const uint8_t *rgba, int w, int h, const cpdio_png_opts *o);

/* Read any PNG as RGBA8; *rgba is malloc'ed (free it). */
cpd_status cpdio_png_read(const char *path, uint8_t **rgba, int *w, int *h);

/* A queue of frames encoded by one worker thread. submit() copies the pixels and
 * blocks while `depth` frames are pending. */
typedef struct cpdio_png_queue cpdio_png_queue;
cpd_status cpdio_png_queue_create(int w, int h, int depth, const cpdio_png_opts *o, cpdio_png_queue **out);
cpd_status cpdio_png_queue_submit(cpdio_png_queue *q, const char *path, const uint8_t *rgba);
/* Wait for all pending frames; returns the first error any frame had. Frees q. */
cpd_status cpdio_png_queue_finish(cpdio_png_queue *q);

/* Pixel comparison (decoded pixels, never file bytes). */
typedef struct cpdio_diff_opts {
    int channel_tol; /* a pixel differs when any channel differs by more than this (0 = exact) */
    double max_frac; /* fail when more than this fraction of pixels differ (0 = none may) */
} cpdio_diff_opts;

typedef struct cpdio_diff_result {
    long differing; /* pixels with a channel difference > channel_tol */
    long total;
    int max_channel_diff; /* 0..255 */
    double psnr_db;       /* INFINITY when identical */
    int match;            /* 1 within tolerance */
} cpdio_diff_result;

cpd_status cpdio_diff(const uint8_t *a, const uint8_t *b, int w, int h, const cpdio_diff_opts *o,
                      cpdio_diff_result *res, uint8_t *diff_rgba /* optional w*h*4 */);

/* `curiepend diff A.png B.png [--out DIFF.png] [--tolerance N] [--max-fraction F] [--tolerant]`:
 * returns the exit status (0 match, 1 differ, 2 error). argv[0] = "diff". */
int cpdio_diff_main(int argc, char **argv);

#ifdef __cplusplus
}
#endif
#endif
