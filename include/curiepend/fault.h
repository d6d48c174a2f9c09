/* Test-only crash points. With CURIEPEND_FAULT_KILL=SITE:N in the environment, the N-th
 * pass (counting from 1) through cpdio_fault_point("SITE") kills the process with
 * SIGKILL: how the tests kill a run at an exact moment (a given step, inside an archive
 * write, between a frame's temporary file and its rename). Without the variable a call
 * costs one getenv. Sites: "step" (run loop, after each step, once the archive's writer
 * thread has written every snapshot handed to it), "archive_rows" (a
 * snapshot's rows written, not flushed), "archive_commit" (rows flushed, commit mark not
 * written), "frame_write" (PNG temporary written, not renamed), "frame_draw" (a frame
 * drawn from the archive after the simulation, ranges = run), "archive_tear" (an
 * in-place HDF5 write that spans a page boundary is cut at the boundary, as Linux cuts a
 * write(2) when SIGKILL arrives, and the process killed: src/io/h5_journal.c). */
#ifndef CURIEPEND_FAULT_H
#define CURIEPEND_FAULT_H

#ifdef __cplusplus
extern "C" {
#endif

void cpdio_fault_point(const char *site);

/* 1 on the N-th pass through site (the caller does the damage and raises SIGKILL). */
int cpdio_fault_due(const char *site);

#ifdef __cplusplus
}
#endif
#endif
