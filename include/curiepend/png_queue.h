/* A queue of frames encoded by worker threads (curiepend/png_write.h per frame), so
 * the renderer draws the next frame while earlier ones are compressed. With several
 * threads the frames are encoded at the same time and their files written in the
 * order submitted, so the bytes and the files on disk do not depend on the timing. */
#ifndef CURIEPEND_PNG_QUEUE_H
#define CURIEPEND_PNG_QUEUE_H

#include <stdint.h>

#include "curiepend/png_write.h"
#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* submit() copies the pixels and blocks while `depth` frames are pending. After a
 * failed frame the later ones are dropped, so the files on disk are exactly the frames
 * before the failing one. */
typedef struct cpdio_png_queue cpdio_png_queue;
cpd_status cpdio_png_queue_create(int w, int h, int depth, const cpdio_png_opts *o, cpdio_png_queue **out);
/* The same with `threads` encoders (1..64); depth 0 = threads + 1. */
cpd_status cpdio_png_queue_create_threads(int w, int h, int depth, int threads, const cpdio_png_opts *o,
                                          cpdio_png_queue **out);
cpd_status cpdio_png_queue_submit(cpdio_png_queue *q, const char *path, const uint8_t *rgba);
/* The same without the copy: the queue takes the buffer *rgba (w*h*4 bytes from malloc)
 * and puts in its place a buffer of the same size that no pending frame uses, which is
 * the caller's from then on (its contents undefined). A 1280x720 frame is 3.7 MB to copy.
 * On failure *rgba is left as it was. */
cpd_status cpdio_png_queue_submit_swap(cpdio_png_queue *q, const char *path, uint8_t **rgba);
/* A frame encoded before (cpdio_png_encode's bytes, malloc'ed; taken over, freed on
 * failure too), written in its turn among the others. */
cpd_status cpdio_png_queue_submit_png(cpdio_png_queue *q, const char *path, uint8_t *png, size_t len);
/* Wait for all pending frames; returns the first error any frame had. Frees q. */
cpd_status cpdio_png_queue_finish(cpdio_png_queue *q);

#ifdef __cplusplus
}
#endif
#endif
