/* Video through the ffmpeg program: raw RGBA frames are piped to a child `ffmpeg` (found on
 * PATH, started without a shell) that encodes them while the run goes: H.264 (libx264,
 * yuv420p) for .mp4, VP9 (libvpx-vp9, yuv420p) for .webm, at a constant rate factor.
 *
 * yuv420p needs an even width and height: an odd size is padded by one black column and/or
 * row at the right/bottom edge (the video is then (w+1) x h, w x (h+1) or (w+1) x (h+1));
 * the frames themselves are unchanged.
 *
 * The file is written under a temporary name beside the target and renamed into place only
 * when ffmpeg has finished successfully and the file is fsync'ed, so a failure leaves no
 * partial video. SIGPIPE is blocked in the writing thread around each write (a dead ffmpeg
 * is an EPIPE error with ffmpeg's last message, not a killed program); ffmpeg runs in its own
 * process group so a Ctrl-C on the terminal reaches only curiepend, which then ends the
 * video cleanly with the frames so far. */
#ifndef CURIEPEND_VIDEO_PIPE_H
#define CURIEPEND_VIDEO_PIPE_H

#include <stdint.h>

#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cpdio_video cpdio_video; /* an open encoder (a running ffmpeg) */

typedef struct cpdio_video_opts {
    const char *path; /* output file; its extension (.mp4 or .webm) chooses the codec */
    int width_px;     /* frame size of the RGBA frames given to cpdio_video_frame */
    int height_px;
    double fps;          /* frames per second of the video */
    int crf;             /* constant rate factor, 0..51 (lower = better; 18 is visually lossless) */
    const char *program; /* the encoder program; NULL = "ffmpeg" looked up on PATH */
} cpdio_video_opts;

/* Everything that can be checked before the first byte is written: the options (extension,
 * size, fps, crf), that the program exists on PATH and that it has the encoder the
 * extension needs. Errors: CPD_ERR_INPUT for bad options, CPD_ERR_RUNTIME when ffmpeg or its
 * encoder is missing (the message says which Debian package to install). */
cpd_status cpdio_video_check(const cpdio_video_opts *o);

/* Check (as above), then start the encoder writing o->path (via a temporary name). */
cpd_status cpdio_video_open(const cpdio_video_opts *o, cpdio_video **out);

/* One frame: width_px * height_px * 4 bytes, RGBA, top row first. */
cpd_status cpdio_video_frame(cpdio_video *v, const uint8_t *rgba);

/* Frames given so far. */
long cpdio_video_frames(const cpdio_video *v);

/* The video size after padding to even (what a reader of the file sees). */
void cpdio_video_size(const cpdio_video_opts *o, int *width_px, int *height_px);

/* End the input, wait for ffmpeg, check its exit status, fsync the file and rename it into
 * place. Frees v in every case. On failure nothing is left at o->path's temporary name. */
cpd_status cpdio_video_close(cpdio_video *v);

/* Stop ffmpeg (SIGTERM), wait for it, remove the temporary file, free v (NULL is fine). */
void cpdio_video_abort(cpdio_video *v);

#ifdef __cplusplus
}
#endif
#endif
