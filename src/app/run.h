/* The run loop shared by `run` and `resume` (run.c), and the archive hooks it calls
 * (run_archive.c). */
#ifndef CPD_RUN_H
#define CPD_RUN_H

#include "curiepend/archive.h"
#include "curiepend/model.h"
#include "curiepend/run_range.h"
#include "curiepend/scene.h"

#include "curiepend/version.h"
#define CPD_PROGRAM "curiepend " CPD_VERSION

/* Where a resumed run picks up: its state is at the archive's last snapshot. */
typedef struct cpd_run_resume {
    struct cpdio_run_folder *folder; /* locked, with the staging folder to continue in (taken over) */
    cpdio_archive *archive;          /* open for appending, holding snapshots 0..frame_k-1 (taken over) */
    cpd_scene scene;                 /* the strip-chart history up to the snapshot (taken over) */
    long frame_k;                    /* frame times done = snapshots in the archive */
    cpd_run_range run_range;         /* the extremes of those snapshots (read back by the replay) */
    char *trace_rows;                /* the trace's rows up to the snapshot (taken over, freed) */
    size_t trace_len;
    struct cpdio_video *video; /* output.video: the encoder, fed frames 0..frame_k-1 (taken over) */
} cpd_run_resume;

/* Simulate from s to the model's end into out_dir (frames: draw them, checked by
 * cpd_preflight); font_path = NULL for the default font; resume = NULL for a new run.
 * Returns the exit status (messages printed). */
int cpd_run_execute(const cpd_model *m, cpd_state *s, const char *out_dir, int quiet, int frames,
                    const char *font_path, cpd_run_resume *resume);

/* The effective scenario as the archive stores it: the [sections] and [derived] of
 * scenario.ini (malloc'ed). */
cpd_status cpd_run_scenario_text(const cpd_model *m, char **out);

/* Create out_dir/run.h5 for a new run (NULL when output.archive = false). */
cpd_status cpd_run_archive_create(const cpd_model *m, const char *out_dir, int frames, cpdio_archive **out);

#endif
