#include "workers.h"

#include "curiepend/model.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <time.h>

#define MAX_THREADS CPD_THREADS_MAX
/* A wake-up through a condition variable costs tens of microseconds here, about as
 * much as a step's share of the work, so both sides spin this long before they sleep
 * (the gap between two jobs is one thermal solve, ~60 us). */
#define SPIN_S 300e-6

typedef struct worker_arg {
    struct cpd_workers *w;
    int part;
} worker_arg;

struct cpd_workers {
    int nthreads;
    pthread_t threads[MAX_THREADS];
    worker_arg args[MAX_THREADS];
    int nstarted;
    pthread_mutex_t mu;
    pthread_cond_t go, done;
    atomic_ulong generation; /* bumped per job (release), read by workers (acquire) */
    atomic_int pending;      /* parts not finished */
    atomic_int quit;
    /* the current job, written before generation is bumped */
    cpd_range_fn fn;
    void *ctx;
    int n;
    int first; /* 0: the caller takes part 0 (run); 1: the workers alone (start) */
};

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void relax(void)
{
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
}

static void range_of(const struct cpd_workers *w, int part, int *lo, int *hi)
{
    /* equal parts rounded to blocks of 4 nodes, over parts first .. nthreads-1 */
    const int blocks = (w->n + 3) / 4, np = w->nthreads - w->first, q = part - w->first;
    const int b0 = (int)((long)blocks * q / np), b1 = (int)((long)blocks * (q + 1) / np);
    *lo = 4 * b0 < w->n ? 4 * b0 : w->n;
    *hi = 4 * b1 < w->n ? 4 * b1 : w->n;
}

/* wait for a job newer than seen (or quit): spin, then sleep */
static unsigned long wait_job(struct cpd_workers *w, unsigned long seen)
{
    const double t0 = now_s();
    unsigned long g;
    for (int k = 0;; k++) {
        g = atomic_load_explicit(&w->generation, memory_order_acquire);
        if (g != seen || atomic_load(&w->quit))
            return g;
        relax();
        if ((k & 63) == 63 && now_s() - t0 > SPIN_S)
            break;
    }
    pthread_mutex_lock(&w->mu);
    while ((g = atomic_load_explicit(&w->generation, memory_order_acquire)) == seen && !atomic_load(&w->quit))
        pthread_cond_wait(&w->go, &w->mu);
    pthread_mutex_unlock(&w->mu);
    return g;
}

static void *worker_main(void *p)
{
    const worker_arg *a = p;
    struct cpd_workers *w = a->w;
    unsigned long seen = 0;
    for (;;) {
        seen = wait_job(w, seen);
        if (atomic_load(&w->quit))
            break;
        int lo, hi;
        range_of(w, a->part, &lo, &hi);
        if (hi > lo)
            w->fn(w->ctx, a->part, lo, hi);
        if (atomic_fetch_sub_explicit(&w->pending, 1, memory_order_acq_rel) == 1) {
            pthread_mutex_lock(&w->mu);
            pthread_cond_signal(&w->done);
            pthread_mutex_unlock(&w->mu);
        }
    }
    return NULL;
}

cpd_status cpd_workers_create(int nthreads, cpd_workers **out)
{
    *out = NULL;
    if (nthreads < 2 || nthreads > MAX_THREADS)
        return cpd_error(CPD_ERR_INPUT, "solver.threads = %d: need 2 .. %d for workers", nthreads,
                         MAX_THREADS);
    struct cpd_workers *w = calloc(1, sizeof *w);
    if (!w)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory for worker threads");
    w->nthreads = nthreads;
    atomic_init(&w->generation, 0);
    atomic_init(&w->pending, 0);
    atomic_init(&w->quit, 0);
    pthread_mutex_init(&w->mu, NULL);
    pthread_cond_init(&w->go, NULL);
    pthread_cond_init(&w->done, NULL);
    for (int t = 1; t < nthreads; t++) {
        w->args[t].w = w;
        w->args[t].part = t;
        if (pthread_create(&w->threads[t], NULL, worker_main, &w->args[t]) != 0) {
            cpd_workers_destroy(w);
            return cpd_error(CPD_ERR_RUNTIME, "cannot start worker thread %d of %d", t, nthreads - 1);
        }
        w->nstarted = t;
    }
    *out = w;
    return cpd_ok();
}

static void post(cpd_workers *w, int n, cpd_range_fn fn, void *ctx, int first)
{
    w->fn = fn;
    w->ctx = ctx;
    w->n = n;
    w->first = first;
    atomic_store_explicit(&w->pending, w->nthreads - 1, memory_order_relaxed);
    pthread_mutex_lock(&w->mu); /* so that a sleeping worker cannot miss the bump */
    atomic_fetch_add_explicit(&w->generation, 1, memory_order_release);
    pthread_cond_broadcast(&w->go);
    pthread_mutex_unlock(&w->mu);
}

void cpd_workers_run(cpd_workers *w, int n, cpd_range_fn fn, void *ctx)
{
    post(w, n, fn, ctx, 0);
    int lo, hi;
    range_of(w, 0, &lo, &hi);
    if (hi > lo)
        fn(ctx, 0, lo, hi);
    cpd_workers_wait(w);
}

void cpd_workers_start(cpd_workers *w, int n, cpd_range_fn fn, void *ctx)
{
    post(w, n, fn, ctx, 1);
}

void cpd_workers_wait(cpd_workers *w)
{
    const double t0 = now_s();
    for (int k = 0; atomic_load_explicit(&w->pending, memory_order_acquire) > 0; k++) {
        relax();
        if ((k & 63) == 63 && now_s() - t0 > SPIN_S)
            break;
    }
    pthread_mutex_lock(&w->mu);
    while (atomic_load_explicit(&w->pending, memory_order_acquire) > 0)
        pthread_cond_wait(&w->done, &w->mu);
    pthread_mutex_unlock(&w->mu);
}

int cpd_workers_count(const cpd_workers *w)
{
    return w ? w->nthreads : 1;
}

void cpd_workers_destroy(cpd_workers *w)
{
    if (!w)
        return;
    pthread_mutex_lock(&w->mu);
    atomic_store(&w->quit, 1);
    pthread_cond_broadcast(&w->go);
    pthread_mutex_unlock(&w->mu);
    for (int t = 1; t <= w->nstarted; t++)
        pthread_join(w->threads[t], NULL);
    pthread_cond_destroy(&w->go);
    pthread_cond_destroy(&w->done);
    pthread_mutex_destroy(&w->mu);
    free(w);
}
