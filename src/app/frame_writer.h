/* Frames drawn from scenes into PNG files and a video on threads of their own (the
 * frame pipeline of `run`, `render` and `resume`), and the walk over archived
 * snapshots that `render` and `resume` draw from. */
#ifndef CPD_FRAME_WRITER_H
#define CPD_FRAME_WRITER_H

#include <stdint.h>

#include "curiepend/archive.h"
#include "curiepend/png_queue.h"
#include "curiepend/glctx.h"
#include "curiepend/render.h"
#include "curiepend/scenario.h"
#include "curiepend/video_pipe.h"

#define CPD_FRAME_THREADS_MAX 16

/* The frame pipeline of run, render and resume: the caller submits scenes in frame
 * order and goes on (reading the next snapshot, or simulating); `draw_threads` threads,
 * each with its own GL context and renderer, draw copies of them; each drawn frame goes,
 * in submission order, to the PNG queue (`png_threads` encoders, files in order) and to
 * the video. The PNG bytes and the video do not depend on the thread counts. After a
 * failure, later frames are dropped: the files are the frames before it. */
typedef struct cpd_frame_writer cpd_frame_writer;

typedef struct cpd_frame_writer_opts {
    const char *font_path;     /* NULL: the default font */
    struct cpdio_video *video; /* every frame also goes to it (not owned; NULL: none) */
    int draw_threads;          /* drawing threads (0: 1) */
    int png_threads;           /* PNG encoders (0: 1) */
    int early;                 /* frames drawn early (ranges = run): 0 off, 1 on, 2 waiting (tests) */
} cpd_frame_writer_opts;

/* the PNG bytes of frames drawn early, at most [MiB] (~700 frames of 1280 x 720) */
#define CPD_FRAME_EARLY_MIB 64
/* frames drawn early only once the ranges have held for this many frame times */
#define CPD_FRAME_EARLY_SETTLE 6

/* The thread counts from CURIEPEND_DRAW_THREADS (default 1) and CURIEPEND_PNG_THREADS
 * (default: the cores), each 1..CPD_FRAME_THREADS_MAX, and CURIEPEND_EARLY_FRAMES
 * (0, 1 = the default, or "wait"); CPD_ERR_INPUT naming a bad one. */
cpd_status cpd_frame_writer_opts_env(cpd_frame_writer_opts *o);

/* Start the pipeline for the output keys of m (size, layout, cut-away, PNG level), as
 * the run draws them: every drawing thread has its renderer when this returns, or the
 * first one's error is returned. */
cpd_status cpd_frame_writer_open(const cpd_model *m, const cpd_frame_writer_opts *o, cpd_frame_writer **out);
/* The video for the frames submitted from now on (before the first, NULL: none). */
void cpd_frame_writer_set_video(cpd_frame_writer *fw, struct cpdio_video *video);
/* The GL renderer's name and version (run_info.ini). */
const char *cpd_frame_writer_gl(const cpd_frame_writer *fw);
/* Queue scn (copied) as the next frame, number `frame` of the run, with its PNG at
 * png_path (NULL: none); blocks while every drawing thread is busy. An earlier frame's
 * failure comes back here. A frame drawn early (below) with the same run ranges is
 * not drawn again: its bytes are written in its turn. */
cpd_status cpd_frame_writer_submit(cpd_frame_writer *fw, long frame, const cpd_scene *scn,
                                   const char *png_path);

/* Frames drawn early, for ranges = run (README "Speed"): while the run simulates, the
 * drawing threads are idle; speculate hands them the scene of frame `frame` with the
 * ranges so far once they have held for CPD_FRAME_EARLY_SETTLE frames, only when a
 * thread is free (never waiting), and keeps its PNG bytes
 * (at most max_bytes in all) while the ranges stay the same; frames drawn with ranges
 * that later grew are dropped. After the run, submit uses a frame whose ranges are the
 * final ones instead of drawing it: the same scene gives the same bytes, so the files
 * do not depend on how many were drawn early. Not with a video (it needs the pixels).
 * early() sets it up for nframes frames; wait = 1 (tests) makes speculate wait until
 * the frame is drawn, so which frames are drawn early does not depend on the timing. */
cpd_status cpd_frame_writer_early(cpd_frame_writer *fw, long nframes, size_t max_bytes, int wait);
void cpd_frame_writer_speculate(cpd_frame_writer *fw, long frame, const cpd_scene *scn);
/* Frames submit took from the early ones. */
long cpd_frame_writer_early_used(const cpd_frame_writer *fw);
/* Wait until every frame submitted is drawn, written and in the video; free fw (NULL
 * is fine). The first failure of any frame, or ok. */
cpd_status cpd_frame_writer_close(cpd_frame_writer *fw);

/* One renderer in its own GL context (CURIEPEND_GL_BACKEND) for the output keys of m,
 * current on the calling thread; the caller destroys both (the renderer first). */
cpd_status cpd_frame_renderer_open(const cpd_model *m, const char *font_path, cpdr_glctx **ctx,
                                   cpdr_renderer **r);

/* Walk snapshots 0..last of a: restore each into s (a state of model m), append it to
 * the scene's history (cpd_scene_update, as the run did at every frame time) and call
 * visit(ctx, k, s, scn). Stops at the first error. */
typedef cpd_status (*cpd_replay_visit)(void *ctx, long k, cpd_state *s, const cpd_scene *scn);
cpd_status cpd_replay(cpdio_archive *a, long last, const cpd_model *m, cpd_state *s, cpd_scene *scn,
                      cpd_replay_visit visit, void *ctx);

/* 1 if output.T_range or output.M_range is run: the frames need the whole run's
 * extremes, so they are drawn from the archive after the simulation. */
int cpd_frames_after_run(const cpd_scenario *sc);

/* The extremes of T, |M| and theta over every snapshot of a into scn (before its first
 * update), for the ranges = run; NULL scn only checks that they can be read. */
cpd_status cpd_archive_run_ranges(cpdio_archive *a, cpd_scene *scn);

/* Archive of a run folder, opened and checked against the model that this program
 * builds from its scenario with the --set overrides (only keys with one of the allowed
 * prefixes, e.g. "output." or "time.t_end_s", may be overridden; others are refused). */
cpd_status cpd_archive_model(const char *dir, const char *const *sets, int nsets, const char *const *allowed,
                             int nallowed, cpdio_archive **a, cpd_model *m);

/* --out for render/export: not the run folder dir nor inside it (checked before it is
 * created), then created. */
cpd_status cpd_out_beside_run(const char *cmd, const char *dir, const char *out);

#endif
