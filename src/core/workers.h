/* Helper threads for the coupled step (solver.threads > 1) and the flags they wait on.
 *
 * A team has nthreads - 1 helpers. The caller posts a job and goes on with its own work;
 * a helper that is free calls fn(ctx, part) (part 1 .. nthreads-1) for the newest job
 * posted. Help is optional: a job must get done by the caller alone (step.c claims chunks
 * of nodes from counters, so results do not depend on who computed what), and the caller
 * never waits for a helper to wake up: cpd_workers_close waits only for helpers already
 * inside a job, which are working.
 *
 * Waiting (a helper for the next job, a thread for a flag) spins for a few tens of
 * microseconds, then sleeps on a futex: a helper with nothing to do does not hold a core
 * (README "Speed", two cores). */
#ifndef CPD_WORKERS_H
#define CPD_WORKERS_H

#include "curiepend/status.h"

#include <stdatomic.h>

typedef void (*cpd_job_fn)(void *ctx, int part);

typedef struct cpd_workers cpd_workers;

/* A word threads wait on until it changes: a generation count or a phase. */
typedef struct cpd_gate {
    atomic_uint value;
    atomic_int sleepers; /* threads in (or entering) the futex wait */
} cpd_gate;

/* nthreads >= 2 (1 needs no workers). */
cpd_status cpd_workers_create(int nthreads, cpd_workers **out);

/* Offer fn(ctx, part) to the helpers and return at once; a helper inside the previous job
 * finishes it first (a job should return when a newer one is posted). At most two posts
 * between two closes; ctx must stay valid until the close. */
void cpd_workers_post(cpd_workers *w, cpd_job_fn fn, void *ctx);
/* No helper enters a posted job after this; returns when none is inside one (their writes
 * are then visible). */
void cpd_workers_close(cpd_workers *w);

/* The caller waited wait_s for a helper inside a job (the close counts its own waits):
 * long waits make the team pause (workers.c, SLOW_CLOSE_S). Caller's thread only. */
void cpd_workers_waited(cpd_workers *w, double wait_s);

int cpd_workers_count(const cpd_workers *w); /* 1 for NULL */

void cpd_workers_destroy(cpd_workers *w);

void cpd_gate_init(cpd_gate *g, unsigned v);
/* Add 1 (release) and wake the sleepers; returns the new value. */
unsigned cpd_gate_bump(cpd_gate *g);
unsigned cpd_gate_get(cpd_gate *g); /* acquire */
/* Return the value once it differs from seen: spin, then sleep. */
unsigned cpd_gate_wait_change(cpd_gate *g, unsigned seen);

#endif
