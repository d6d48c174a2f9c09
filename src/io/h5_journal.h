/* A rollback journal under HDF5 (private to curiepend_io; used by archive.c): an HDF5
 * file driver that writes like the POSIX (sec2) driver and, before it overwrites any
 * byte below the end of allocation of the last commit, appends the bytes it replaces to
 * FILE.journal. Why: HDF5 rewrites metadata and partly filled chunks in place, and
 * Linux stops a write(2) at a page boundary when the process gets SIGKILL (a kill from
 * another thread or from outside while the writer is inside a multi-page pwrite); such a
 * torn in-place write destroys data of snapshots that were complete (README "Crash
 * safety"). With the journal, the last committed state is the file with the journal's
 * records laid over it: readers opened through this driver see exactly that (the file is
 * never changed by a reader). A commit (after each H5Fflush) empties the journal; a
 * clean close removes it, so a finished file is a plain HDF5 file.
 *
 * Journal layout: a 32-byte header ("CPDJRNL1", st_dev, st_ino of the file it belongs
 * to, 0), then records: "JREC", 0, file offset (u64), length (u64), FNV-1a 64 of
 * offset, length and data (u64), data. A record that is short or fails its checksum
 * ends the journal (it was being written when the process died, so its overwrite had
 * not started). */
#ifndef CPDIO_H5_JOURNAL_H
#define CPDIO_H5_JOURNAL_H

#include <hdf5.h>

typedef struct cpdio_h5_journal cpdio_h5_journal;

/* Register the driver (one registration per archive object; no process-wide state).
 * NULL when out of memory or HDF5 refuses. */
cpdio_h5_journal *cpdio_h5_journal_create(void);

/* A file access property list using the driver for the file at path (which the journal
 * follows: path.journal). Writers (H5Fcreate) journal, readers (H5Fopen read-only)
 * overlay a journal left by a killed writer. The caller closes the list. */
hid_t cpdio_h5_journal_fapl(cpdio_h5_journal *j, const char *path);

/* After an H5Fflush of the writer: that state is the new rollback point. 0 or -1
 * (errno set). */
int cpdio_h5_journal_commit(cpdio_h5_journal *j);

/* The writer's file was renamed to path: move the (committed, empty) journal too.
 * 0 or -1 (errno set). */
int cpdio_h5_journal_rename(cpdio_h5_journal *j, const char *path);

/* 1 if the reader's file had journal records laid over it (a writer killed inside a
 * write), 0 if not. */
int cpdio_h5_journal_replayed(const cpdio_h5_journal *j);

/* Unregister (after H5Fclose of every file using it); NULL is fine. */
void cpdio_h5_journal_destroy(cpdio_h5_journal *j);

#endif
