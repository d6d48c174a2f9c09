/* The output folder of a run as one unit (README "The output folder").
 *
 * Invariant: at every moment, kill -9 included, the folder DIR holds the files of
 * exactly one run, and its run_info.ini (written by that run, beside them) names the
 * run (run_id) and how far it got. A run writes into a staging folder beside DIR
 * (`.<name>.run.tmp.<pid>` in DIR's parent) and, once every file there is written and
 * fsync'ed, swaps it with DIR in one rename (renameat2 RENAME_EXCHANGE); the previous
 * run is then deleted. A run killed before the swap leaves DIR exactly as it was.
 *
 * The folder is locked (flock on DIR/.curiepend.lock, which holds the holder's pid)
 * from open to close: a second run into DIR is refused at once. Staging folders and
 * `*.tmp.<pid>` files of dead runs are removed when the next run opens the folder.
 * A non-empty DIR without run_info.ini is not a run folder and is refused (it could be
 * someone's documents); a DIR holding another run is replaced whole at commit. */
#ifndef CURIEPEND_RUN_FOLDER_H
#define CURIEPEND_RUN_FOLDER_H

#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cpdio_run_folder cpdio_run_folder;

/* Lock DIR (creating it), remove dead runs' temporaries, check that DIR is empty or a
 * run folder, and create the staging folder. Exit-1 error when another process holds
 * the lock (its pid in the message). */
cpd_status cpdio_run_folder_open(const char *dir, cpdio_run_folder **out);

/* Where the run writes its files until commit (the staging folder). */
const char *cpdio_run_folder_work(const cpdio_run_folder *rf);

/* The run's id ("20261215T090711Z-12345-1a2b3c4d"): unique per run, for run_info.ini. */
const char *cpdio_run_folder_id(const cpdio_run_folder *rf);

/* The folder as given (for messages). */
const char *cpdio_run_folder_dir(const cpdio_run_folder *rf);

/* Make the staging folder DIR in one rename and delete the previous run. */
cpd_status cpdio_run_folder_commit(cpdio_run_folder *rf);

/* Drop the staging folder unless committed, release the lock, free. NULL is a no-op. */
void cpdio_run_folder_close(cpdio_run_folder *rf);

/* Remove a folder tree (no error when absent); 0 on success. */
int cpdio_remove_tree(const char *path);

#ifdef __cplusplus
}
#endif
#endif
