#define _DEFAULT_SOURCE /* syscall (futex) */
#include "workers.h"

#include "curiepend/model.h"

#include <limits.h>
#include <pthread.h>
#include <stdlib.h>
#include <time.h>
#if defined(__linux__)
#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

#define MAX_THREADS CPD_THREADS_MAX
/* How long a waiter spins before it sleeps. A futex wake-up costs the waker a system call
 * and the sleeper tens of microseconds before it runs again, so short waits are spun: the
 * gap between two steps of a run without frames (mechanics, the trace row) and a helper's
 * wait for the thermal solve are a few to a few tens of microseconds. Longer waits sleep,
 * so that a helper holds no core while the caller draws a frame or is descheduled (the
 * earlier 300 us spin on both sides made two threads slower than one on a loaded machine,
 * README "Speed"). */
#define SPIN_S 50e-6
/* A loaded machine: a helper descheduled inside a chunk makes the caller wait (for that
 * chunk or at the close) for a time slice, milliseconds against ~100 us of work in a step,
 * and waking a helper that went to sleep can cost the caller its core. When the caller
 * waits longer than 50 us 4 times in 128 closes, the team stops offering jobs for the next 8192 posts (about 4000
 * steps, 0.5 s) and the caller works alone; then it tries again. Only who computes what
 * changes, never a result. */
#define SLOW_CLOSE_S 50e-6
#define CLOSE_WINDOW 128
#define SLOW_CLOSES_MAX 4
#define PAUSE_POSTS 8192

typedef struct worker_arg {
    struct cpd_workers *w;
    int part;
} worker_arg;

struct cpd_workers {
    int nthreads;
    pthread_t threads[MAX_THREADS];
    worker_arg args[MAX_THREADS];
    int nstarted;
    cpd_gate job;                   /* generation: bumped per post */
    atomic_uint open;               /* the generation helpers may enter, 0 after a close */
    atomic_int inside[MAX_THREADS]; /* 1 while helper t is inside a job */
    cpd_gate left;                  /* bumped when a helper leaves a job */
    atomic_int quit;
    /* the jobs, by generation parity (two posts between closes), written before the bump */
    cpd_job_fn fn[2];
    void *ctx[2];
    /* the caller's own (see SLOW_CLOSE_S) */
    int closes, slow_closes;
    long paused_posts; /* posts left to skip */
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

/* sleep while *a == v (the kernel checks it atomically); spurious returns are fine */
static void sleep_while(atomic_uint *a, unsigned v)
{
#if defined(__linux__)
    syscall(SYS_futex, (unsigned *)a, FUTEX_WAIT_PRIVATE, v, NULL, NULL, 0);
#else
    (void)a, (void)v;
    const struct timespec ts = { 0, 20000 }; /* no futex: poll every 20 us */
    nanosleep(&ts, NULL);
#endif
}

static void wake_all(atomic_uint *a)
{
#if defined(__linux__)
    syscall(SYS_futex, (unsigned *)a, FUTEX_WAKE_PRIVATE, INT_MAX, NULL, NULL, 0);
#else
    (void)a;
#endif
}

void cpd_gate_init(cpd_gate *g, unsigned v)
{
    atomic_init(&g->value, v);
    atomic_init(&g->sleepers, 0);
}

/* the store and the load of sleepers are sequentially consistent, as are the waiter's
 * increment of sleepers and its load of the value: one of the two sees the other */
static void wake_sleepers(cpd_gate *g)
{
    if (atomic_load(&g->sleepers) > 0)
        wake_all(&g->value);
}

unsigned cpd_gate_bump(cpd_gate *g)
{
    const unsigned v = atomic_fetch_add(&g->value, 1u) + 1u;
    wake_sleepers(g);
    return v;
}

unsigned cpd_gate_get(cpd_gate *g)
{
    return atomic_load_explicit(&g->value, memory_order_acquire);
}

unsigned cpd_gate_wait_change(cpd_gate *g, unsigned seen)
{
    unsigned v;
    double t0 = 0.0;
    for (int k = 0;; k++) {
        if ((v = cpd_gate_get(g)) != seen)
            return v;
        relax();
        if ((k & 63) == 63) {
            const double t = now_s();
            if (k == 63)
                t0 = t;
            else if (t - t0 > SPIN_S)
                break;
        }
    }
    for (;;) {
        atomic_fetch_add(&g->sleepers, 1);
        if (atomic_load(&g->value) == seen)
            sleep_while(&g->value, seen);
        atomic_fetch_sub(&g->sleepers, 1);
        if ((v = cpd_gate_get(g)) != seen)
            return v;
    }
}

/* Enter job g only while it is open: inside is raised before open is read and the close
 * lowers open before it reads inside (all sequentially consistent), so either the close
 * waits for this helper or this helper sees the job closed and leaves ctx alone. */
static void *worker_main(void *p)
{
    const worker_arg *a = p;
    struct cpd_workers *w = a->w;
    unsigned seen = 0;
    for (;;) {
        seen = cpd_gate_wait_change(&w->job, seen);
        if (atomic_load(&w->quit))
            break;
        atomic_store(&w->inside[a->part], 1);
        if (atomic_load(&w->open) == seen)
            w->fn[seen & 1](w->ctx[seen & 1], a->part);
        atomic_store(&w->inside[a->part], 0); /* the job's writes before it */
        cpd_gate_bump(&w->left);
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
    cpd_gate_init(&w->job, 0);
    cpd_gate_init(&w->left, 0);
    atomic_init(&w->open, 0);
    for (int t = 0; t < MAX_THREADS; t++)
        atomic_init(&w->inside[t], 0);
    atomic_init(&w->quit, 0);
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

void cpd_workers_post(cpd_workers *w, cpd_job_fn fn, void *ctx)
{
    if (w->paused_posts > 0) {
        w->paused_posts--;
        return;
    }
    const unsigned g = cpd_gate_get(&w->job) + 1;
    w->fn[g & 1] = fn;
    w->ctx[g & 1] = ctx;
    atomic_store(&w->open, g);
    if (atomic_load(&w->job.sleepers) == 0) {
        cpd_gate_bump(&w->job); /* release: the job before it */
        return;
    }
    /* waking a sleeper can hand it this core at once (the scheduler's wake-up preemption):
     * on a loaded machine ~90 us per post, measured, so it counts as a wait */
    const double t0 = now_s();
    cpd_gate_bump(&w->job);
    cpd_workers_waited(w, now_s() - t0);
}

static int anyone_inside(struct cpd_workers *w)
{
    for (int t = 1; t < w->nthreads; t++)
        if (atomic_load(&w->inside[t]))
            return 1;
    return 0;
}

void cpd_workers_waited(cpd_workers *w, double wait_s)
{
    w->slow_closes += wait_s > SLOW_CLOSE_S;
}

/* one close and its wait, against SLOW_CLOSE_S */
static void count_close(cpd_workers *w, double wait_s)
{
    cpd_workers_waited(w, wait_s);
    if (++w->closes < CLOSE_WINDOW)
        return;
    if (w->slow_closes >= SLOW_CLOSES_MAX)
        w->paused_posts = PAUSE_POSTS;
    w->closes = w->slow_closes = 0;
}

void cpd_workers_close(cpd_workers *w)
{
    atomic_store(&w->open, 0);
    if (!anyone_inside(w)) {
        count_close(w, 0.0);
        return;
    }
    const double t0 = now_s();
    for (;;) {
        const unsigned v = cpd_gate_get(&w->left);
        if (!anyone_inside(w))
            break;
        cpd_gate_wait_change(&w->left, v);
    }
    count_close(w, now_s() - t0);
}

int cpd_workers_count(const cpd_workers *w)
{
    return w ? w->nthreads : 1;
}

void cpd_workers_destroy(cpd_workers *w)
{
    if (!w)
        return;
    atomic_store(&w->quit, 1);
    cpd_gate_bump(&w->job);
    for (int t = 1; t <= w->nstarted; t++)
        pthread_join(w->threads[t], NULL);
    free(w);
}
