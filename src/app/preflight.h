/* Checked before the first byte (README "Limits"): what a run would fail on later is
 * found from the model alone, before any file or folder is made: the renderer's frame
 * size and layout, its backend and font, the memory the run needs against
 * limits.memory_MiB, the disk space it will write (a warning), programs it calls. */
#ifndef CPD_PREFLIGHT_H
#define CPD_PREFLIGHT_H

#include "curiepend/model.h"
#include "curiepend/render.h"
#include "curiepend/scene.h"
#include "curiepend/status.h"

typedef struct cpd_preflight_opts {
    int frames;            /* the run renders frames */
    const char *out_dir;   /* where it writes (NULL: nothing written, e.g. config) */
    const char *cmd;       /* for warnings: "run" */
    const char *font_path; /* the frames' font (NULL: CPDIO_FONT_DEFAULT) */
} cpd_preflight_opts;

/* Every check; warnings (disk space) go to stderr. */
cpd_status cpd_preflight(const cpd_model *m, const cpd_preflight_opts *o);

/* Frames of a run: one per 1/output.fps from t = 0 to t_end, both ends included. */
long cpd_preflight_frames(const cpd_scenario *sc);

/* The renderer options of a run of m (one place, shared with the run): the font the
 * program chose (NULL: CPDIO_FONT_DEFAULT), CURIEPEND_SHADER_DIR read here. */
cpdr_options cpd_preflight_render_options(const cpd_model *m, const char *font_path);

/* The fixed geometry of m's scene (no fields): what the layout depends on. */
void cpd_preflight_geometry(const cpd_model *m, cpd_scene *geometry);

/* Estimated peak memory of a run [MiB], with a breakdown in why (may be NULL). */
double cpd_preflight_memory_MiB(const cpd_model *m, int frames, char *why, size_t n);

/* The memory limit in effect [MiB]: limits.memory_MiB, or half the machine's RAM. */
double cpd_preflight_memory_limit_MiB(const cpd_scenario *sc);

/* A program on PATH (e.g. "ffmpeg" for a video); `purpose` goes into the message. */
cpd_status cpd_preflight_program(const char *name, const char *purpose);

#endif
