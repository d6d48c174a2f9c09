/* Frames drawn from scenes into PNG files (renderer + pixel buffer + encoder queue), as
 * `run` draws them: for `resume` and `render`, which draw from archived snapshots. */
#ifndef CPD_FRAME_WRITER_H
#define CPD_FRAME_WRITER_H

#include <stdint.h>

#include "curiepend/archive.h"
#include "curiepend/png_queue.h"
#include "curiepend/glctx.h"
#include "curiepend/render.h"
#include "curiepend/scenario.h"

typedef struct cpd_frame_writer {
    cpdr_glctx *glctx; /* the program's GL context; the renderer draws in it */
    cpdr_renderer *renderer;
    cpdio_png_queue *queue;
    uint8_t *rgba;
    long written;
} cpd_frame_writer;

/* Renderer and queue for the output keys of m (size, layout, cut-away, PNG level), as
 * the run opens them. */
cpd_status cpd_frame_writer_open(const cpd_model *m, cpd_frame_writer *fw);
/* Draw scn and queue it for path. */
cpd_status cpd_frame_writer_draw(cpd_frame_writer *fw, const cpd_scene *scn, const char *path);
/* Wait for the queued frames (first error) and free everything. */
cpd_status cpd_frame_writer_close(cpd_frame_writer *fw);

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
