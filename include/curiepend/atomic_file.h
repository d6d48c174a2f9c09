/* Files that appear whole or not at all: written under a temporary name in the same
 * folder, flushed and fsync'ed, then renamed over the destination. A crash, a full
 * disk or Ctrl-C leaves either the previous good file or the new good file. */
#ifndef CURIEPEND_ATOMIC_FILE_H
#define CURIEPEND_ATOMIC_FILE_H

#include <stdio.h>

#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cpdio_afile {
    FILE *f;         /* write here */
    char path[4096]; /* destination */
    char tmp[4096];  /* temporary name */
} cpdio_afile;

cpd_status cpdio_afile_open(cpdio_afile *a, const char *path);
/* Flush, fsync, close and rename; on any failure the temporary is removed. */
cpd_status cpdio_afile_commit(cpdio_afile *a);
/* Close and remove the temporary (no-op when not open). */
void cpdio_afile_abort(cpdio_afile *a);

/* Create a folder (and parents) and check that a file can be written in it. */
cpd_status cpdio_prepare_dir(const char *dir);

#ifdef __cplusplus
}
#endif
#endif
