/* A fork-join over node ranges for the per-node parts of the coupled step (field,
 * gradient, magnetization): every node's result depends on that node alone, so the
 * split changes no bit of the output. nthreads - 1 threads wait between calls. */
#ifndef CPD_WORKERS_H
#define CPD_WORKERS_H

#include "curiepend/status.h"

typedef void (*cpd_range_fn)(void *ctx, int part, int lo, int hi);

typedef struct cpd_workers cpd_workers;

/* nthreads >= 2 (1 needs no workers: call fn directly). */
cpd_status cpd_workers_create(int nthreads, cpd_workers **out);

/* Run fn over [0, n) split into nthreads parts (boundaries at multiples of 4, the
 * field kernel's block); part 0 runs on the caller. Returns when all parts are done. */
void cpd_workers_run(cpd_workers *w, int n, cpd_range_fn fn, void *ctx);

/* Start fn over [0, n) split into nthreads - 1 parts (parts 1 .. nthreads-1) on the
 * workers alone and return at once, so the caller can do other work meanwhile; then
 * cpd_workers_wait. No other call on w in between. */
void cpd_workers_start(cpd_workers *w, int n, cpd_range_fn fn, void *ctx);
/* Return when the parts of the last start (or run) are done. */
void cpd_workers_wait(cpd_workers *w);

int cpd_workers_count(const cpd_workers *w);

void cpd_workers_destroy(cpd_workers *w);

#endif
