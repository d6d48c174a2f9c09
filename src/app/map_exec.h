/* Running a map's points (docs/map.md "Parallel"): in this process, in --jobs worker
 * processes (fork; each takes the next point from a shared counter, so points that
 * cost more do not hold the others back), or over MPI ranks (map_mpi.c). Every point is
 * computed by the same code from the same scenario, so the mode never changes a byte. */
#ifndef CPD_MAP_EXEC_H
#define CPD_MAP_EXEC_H

#include <signal.h>

#include "map_store.h"

typedef struct map_job {
    const cpd_map_grid *g;
    const cpd_scenario *base;
    const cpd_map_settings *ms;
    const char *dir;  /* where the point files go */
    const long *todo; /* the points to compute, in grid order */
    long ntodo;
    int quiet;
    const volatile sig_atomic_t *stop; /* raised by SIGINT/SIGTERM */
} map_job;

typedef struct map_tally {
    long done;   /* points computed and stored */
    long failed; /* of which the run failed (stored as outcome "failed") */
} map_tally;

/* Run point p and format its row. *interrupted = 1 when stopped (nothing to store). A
 * failing run is a result (a "failed" row); only an impossible point (CPD_ERR_INPUT,
 * checked before the map starts) is an error. */
cpd_status map_compute_row(const map_job *j, long p, char *row, size_t n, double *wall_s, int *interrupted,
                           int *failed);

cpd_status map_exec_serial(const map_job *j, map_tally *t);
cpd_status map_exec_fork(const map_job *j, int jobs, map_tally *t);

#endif
