/* The run archive DIR/run.h5 (HDF5, README "The run archive" has the layout): the
 * effective scenario, the grid and cells, the magnet pose, and one snapshot per frame
 * time holding every field of curiepend/snapshot.h, plus the trace text up to it.
 * Every snapshot is a restart point.
 *
 * Crash safety (README "Crash safety"): a flush after every snapshot; a snapshot counts
 * once its row of /snapshots/step is flushed, which happens after every other row of it.
 * Everything HDF5 overwrites of the flushed state goes first to path.journal (the
 * rollback journal of src/io/h5_journal.h), so after kill -9 at any moment the last
 * flushed state is the file with its journal laid over it: cpdio_archive_open reads
 * exactly that. The file is in the 1.8 format without SWMR: h5py and h5dump open a
 * killed file as it is. */
#ifndef CURIEPEND_ARCHIVE_H
#define CURIEPEND_ARCHIVE_H

#include <stddef.h>

#include "curiepend/model.h"
#include "curiepend/snapshot.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CPDIO_ARCHIVE_FORMAT "curiepend-archive"
#define CPDIO_ARCHIVE_FORMAT_VERSION 1

typedef struct cpdio_archive cpdio_archive;

/* Create (truncate) path for model m: scenario text, program name and version, whether
 * the run draws frames, grid,
 * cells, magnet pose and the empty snapshot datasets, flushed. */
cpd_status cpdio_archive_create(const char *path, const cpd_model *m, const char *scenario_text,
                                const char *program, int frames, cpdio_archive **out);

/* Append one snapshot of s, with the trace text written since the previous one
 * (trace_len bytes, may be 0), and flush it to the file. */
cpd_status cpdio_archive_append(cpdio_archive *a, const cpd_model *m, cpd_state *s, const char *trace,
                                size_t trace_len);

/* Move the writer's HDF5 work to a thread of its own (src/io/archive_ring.h): from now
 * on append copies the snapshot into a small ring of preallocated buffers and returns;
 * the thread writes the copies in order, with the same calls and so the same bytes as
 * the synchronous writer. Debian's HDF5 is not thread-safe: until cpdio_archive_sync
 * (or close) the caller makes no other HDF5 call in the process, and calls nothing on a
 * but append, sync and close. A failed write comes back from the next append, sync or
 * close (the file then holds every snapshot before the failed one). */
cpd_status cpdio_archive_start_writer(cpdio_archive *a);

/* Wait until every snapshot handed to the writer thread is in the file (flushed and
 * committed as append does it) and stop the thread; the first write failure, or ok.
 * Afterwards every call is synchronous again, on the caller's thread. No thread: ok. */
cpd_status cpdio_archive_sync(cpdio_archive *a);

/* Open an archive for reading. Missing, truncated, foreign or corrupted files fail
 * with CPD_ERR_INPUT and a message naming the file and what is wrong. */
cpd_status cpdio_archive_open(const char *path, cpdio_archive **out);

/* Close (a writer syncs and flushes first) and free; NULL is fine. */
cpd_status cpdio_archive_close(cpdio_archive *a);

/* Rename the file (a writer stays open and goes on under the new name). */
cpd_status cpdio_archive_rename(cpdio_archive *a, const char *path);

/* Complete snapshots. */
long cpdio_archive_count(const cpdio_archive *a);
/* 1 if the run that wrote it drew frames (resume draws them again). */
int cpdio_archive_frames(const cpdio_archive *a);
/* The effective scenario text (the run's scenario.ini) and the program that wrote it. */
const char *cpdio_archive_scenario(const cpdio_archive *a);
const char *cpdio_archive_program(const cpdio_archive *a);

/* Check that the model built from the archive's scenario gives the archived grid and
 * magnet pose to the last bit (another build or program version would not). */
cpd_status cpdio_archive_check_model(cpdio_archive *a, const cpd_model *m);

/* Restore snapshot k (0 <= k < count) into s, a state of the same model. */
cpd_status cpdio_archive_read(cpdio_archive *a, long k, const cpd_model *m, cpd_state *s);

/* One scalar column (a field of extent "one", one component, e.g. "t_s", "theta_rad",
 * or a path such as "trace/end") for snapshots 0..count-1 as doubles (integers
 * converted). out holds count values. */
cpd_status cpdio_archive_column(cpdio_archive *a, const char *name, double *out);

/* The trace text (rows after the header) up to and including snapshot k: malloc'ed
 * (free it), *len bytes, NUL-terminated. */
cpd_status cpdio_archive_trace(cpdio_archive *a, long k, char **text, size_t *len);

/* Range over snapshots k0..k1 (inclusive) of T at every node [K] and of |M| [A/m]:
 * for colour ranges fitted to the whole run. */
cpd_status cpdio_archive_ranges(cpdio_archive *a, long k0, long k1, double T_K[2], double Mabs_A_m[2]);

#ifdef __cplusplus
}
#endif
#endif
