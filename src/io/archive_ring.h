/* The archive's writer thread (private to curiepend_io; used by archive.c): a bounded
 * ring of preallocated snapshot copies and the one thread that writes them. The producer
 * (the run loop) copies a snapshot's fields and its trace bytes into the next free slot
 * and goes on; the thread hands each slot, oldest first, to the write callback (the
 * HDF5 work of archive.c). The producer waits only while every slot is full.
 *
 * Why a thread of its own and not a pool: Debian's HDF5 is the serial build, not
 * thread-safe, so every HDF5 call of the process must come from one thread at a time;
 * while the ring runs, that thread is its writer (README "The run archive", "Writer
 * thread"). The first failed write is kept: the slots behind it are dropped unwritten
 * (the file then holds exactly the snapshots before the failing one, as a synchronous
 * writer leaves it), and every later push and the finish return that status. The thread
 * blocks every signal, so a stop signal reaches the run loop, which then finishes the
 * ring: what was handed over is written, then the file is closed. */
#ifndef CPDIO_ARCHIVE_RING_H
#define CPDIO_ARCHIVE_RING_H

#include <stddef.h>

#include "curiepend/snapshot.h"
#include "curiepend/status.h"

typedef struct cpdio_archive_ring cpdio_archive_ring;

/* One snapshot handed over: copies of its fields and of the trace bytes since the
 * previous snapshot. */
typedef struct cpdio_archive_slot {
    void *field[CPD_SNAP_MAX_FIELDS]; /* field i: field_bytes[i] bytes, in the snapshot's field order */
    char *trace;                      /* trace_len bytes (capacity trace_cap) */
    size_t trace_len, trace_cap;
} cpdio_archive_slot;

/* Called on the ring's thread for every slot in order; its status is the write's. */
typedef cpd_status (*cpdio_archive_ring_write_fn)(void *ctx, const cpdio_archive_slot *slot);

/* Preallocate nslots slots of nfields fields (field_bytes[i] bytes each, trace_cap0
 * bytes of trace) and start the thread. what names the file in messages. */
cpd_status cpdio_archive_ring_create(int nslots, int nfields, const size_t *field_bytes, size_t trace_cap0,
                                     cpdio_archive_ring_write_fn write, void *ctx, const char *what,
                                     cpdio_archive_ring **out);

/* Copy a snapshot (nfields pointers of field_bytes each, as at create; trace_len bytes
 * of trace) into the next free slot, waiting while the ring is full. Returns the first
 * write failure instead, once there was one (nothing is copied then). */
cpd_status cpdio_archive_ring_push(cpdio_archive_ring *r, const void *const *fields, const char *trace,
                                   size_t trace_len);

/* Wait until every slot pushed is written (or dropped behind a failure), stop the
 * thread and free the ring; returns the first write failure or ok. After it the caller's
 * thread may call HDF5 again. NULL is fine. */
cpd_status cpdio_archive_ring_finish(cpdio_archive_ring *r);

#endif
