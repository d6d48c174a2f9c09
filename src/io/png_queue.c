/* The PNG writer queue (curiepend/png_queue.h): `threads` worker threads and a ring
 * of `depth` frame slots. Workers take frames in submission order and encode them at
 * the same time, then write their files one at a time in that order, so the files on
 * disk are always frames 0..j of what was submitted, whatever the timing. Nothing
 * here prints. */
#include "curiepend/png_queue.h"

#include <limits.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "png_ctx.h"

#define PNG_QUEUE_MAX_THREADS 64

/* One slot per pending frame. A slot is owned by the producer while it is
 * outside [head, head+count) and by the workers while inside; the frame being
 * encoded stays counted until its file is renamed, so `depth` bounds memory. */
typedef struct png_slot {
    uint8_t *rgba; /* w*h*4 copy of the submitted pixels (or the submitted buffer itself) */
    char *path;    /* malloc'ed destination */
    uint8_t *png;  /* or the file's bytes, encoded before (malloc'ed, taken over) */
    size_t png_len;
} png_slot;

struct cpdio_png_queue {
    int w, h, depth, nthreads;
    cpdio_png_opts opts;
    png_slot *slots; /* (depth) ring buffer */
    int head;        /* oldest pending slot: the next file to be written */
    int count;       /* pending frames, including the ones being encoded */
    int taken;       /* of those, taken by a worker (slots head .. head+taken-1) */
    int closing;     /* finish() called: workers exit when every frame is taken */
    int failed;      /* a frame failed: later frames are dropped, not written */
    cpd_status first_err;
    pthread_mutex_t mu;
    pthread_cond_t not_empty; /* signalled by submit and finish */
    pthread_cond_t not_full;  /* signalled when a frame is done */
    pthread_cond_t turn;      /* signalled when head moves */
    pthread_t threads[PNG_QUEUE_MAX_THREADS];
};

/* encode slot i (no lock held); the bytes, or NULL with *st set */
static uint8_t *encode_slot(const cpdio_png_queue *q, int i, size_t *len, cpd_status *st)
{
    uint8_t *png = NULL;
    *st = cpdio_png_encode(q->slots[i].rgba, q->w, q->h, &q->opts, &png, len);
    if (st->code)
        *st = cpd_error(st->code, "writing PNG '%s': %s", q->slots[i].path, st->msg);
    return png;
}

/* worker: take the oldest untaken frame, encode it without the lock, wait until it is
 * the oldest pending frame, write its file, release the slot */
static void *queue_worker(void *arg)
{
    cpdio_png_queue *q = arg;
    pthread_mutex_lock(&q->mu);
    for (;;) {
        while (q->taken == q->count && !q->closing)
            pthread_cond_wait(&q->not_empty, &q->mu);
        if (q->taken == q->count)
            break; /* closing and every frame taken */
        const int i = (q->head + q->taken) % q->depth;
        q->taken++;
        const int skip = q->failed;
        pthread_mutex_unlock(&q->mu);

        /* after a failure, frames behind it are dropped: the files on disk are then
         * exactly the frames before the failing one, whatever the timing */
        size_t len = q->slots[i].png_len;
        cpd_status st = cpd_ok();
        uint8_t *png = q->slots[i].png;
        q->slots[i].png = NULL;
        if (!png && !skip)
            png = encode_slot(q, i, &len, &st);

        pthread_mutex_lock(&q->mu);
        while (q->head != i)
            pthread_cond_wait(&q->turn, &q->mu);
        const int write = !q->failed && !st.code && png;
        pthread_mutex_unlock(&q->mu);
        if (write)
            st = cpdio_png_write_bytes(q->slots[i].path, png, len);
        free(png);
        free(q->slots[i].path);
        q->slots[i].path = NULL;

        pthread_mutex_lock(&q->mu);
        if (st.code && !q->failed) {
            q->failed = 1;
            q->first_err = st;
        }
        q->head = (q->head + 1) % q->depth;
        q->count--;
        q->taken--;
        pthread_cond_broadcast(&q->turn);
        pthread_cond_broadcast(&q->not_full);
    }
    pthread_mutex_unlock(&q->mu);
    return NULL;
}

static void queue_free(cpdio_png_queue *q)
{
    for (int i = 0; i < q->depth; i++) {
        free(q->slots[i].rgba);
        free(q->slots[i].path);
        free(q->slots[i].png);
    }
    free(q->slots);
    free(q);
}

cpd_status cpdio_png_queue_create(int w, int h, int depth, const cpdio_png_opts *o, cpdio_png_queue **out)
{
    return cpdio_png_queue_create_threads(w, h, depth, 1, o, out);
}

/* stop and join the first n workers (all of them, or those made before creation failed) */
static void stop_workers(cpdio_png_queue *q, int n)
{
    pthread_mutex_lock(&q->mu);
    q->closing = 1;
    pthread_cond_broadcast(&q->not_empty);
    pthread_mutex_unlock(&q->mu);
    for (int i = 0; i < n; i++)
        pthread_join(q->threads[i], NULL);
}

cpd_status cpdio_png_queue_create_threads(int w, int h, int depth, int threads, const cpdio_png_opts *o,
                                          cpdio_png_queue **out)
{
    if (!out)
        return cpd_error(CPD_ERR_INPUT, "png queue: null output pointer");
    *out = NULL;
    size_t nbytes = cpdio_png_rgba_bytes(w, h);
    if (nbytes == 0 || w > INT_MAX / 4)
        return cpd_error(CPD_ERR_INPUT, "png queue: bad frame size %dx%d", w, h);
    if (threads < 1 || threads > PNG_QUEUE_MAX_THREADS)
        return cpd_error(CPD_ERR_INPUT, "png queue: %d threads, allowed 1..%d", threads,
                         PNG_QUEUE_MAX_THREADS);
    if (depth <= 0)
        depth = threads + 1; /* zero means default: a frame encoding per thread, one waiting */
    if (depth < threads)
        depth = threads; /* a thread without a frame to take would only wait */
    cpdio_png_opts opts;
    cpd_status st = cpdio_png_opts_resolve(o, &opts);
    if (st.code)
        return st;

    cpdio_png_queue *q = calloc(1, sizeof *q);
    if (!q)
        return cpd_error(CPD_ERR_RUNTIME, "png queue: out of memory");
    q->w = w;
    q->h = h;
    q->depth = depth;
    q->nthreads = threads;
    q->opts = opts;
    q->first_err = cpd_ok();
    q->slots = calloc((size_t)depth, sizeof *q->slots);
    if (!q->slots) {
        free(q);
        return cpd_error(CPD_ERR_RUNTIME, "png queue: out of memory");
    }
    for (int i = 0; i < depth; i++) {
        q->slots[i].rgba = malloc(nbytes);
        if (!q->slots[i].rgba) {
            queue_free(q);
            return cpd_error(CPD_ERR_RUNTIME, "png queue: out of memory for %d frames of %dx%d", depth, w, h);
        }
    }
    pthread_mutex_init(&q->mu, NULL);
    pthread_cond_init(&q->not_empty, NULL);
    pthread_cond_init(&q->not_full, NULL);
    pthread_cond_init(&q->turn, NULL);
    int e = 0, started = 0;
    while (started < threads && (e = pthread_create(&q->threads[started], NULL, queue_worker, q)) == 0)
        started++;
    if (e != 0) {
        char et[128];
        cpdio_png_errno_text(e, et, sizeof et);
        stop_workers(q, started);
        pthread_cond_destroy(&q->turn);
        pthread_cond_destroy(&q->not_full);
        pthread_cond_destroy(&q->not_empty);
        pthread_mutex_destroy(&q->mu);
        queue_free(q);
        return cpd_error(CPD_ERR_RUNTIME, "png queue: cannot start worker thread: %s", et);
    }
    *out = q;
    return cpd_ok();
}

/* the next free slot for path (blocking while the queue is full), lock held on success;
 * NULL with *st set after an earlier failure */
static png_slot *take_slot(cpdio_png_queue *q, const char *path, cpd_status *st)
{
    char *p = malloc(strlen(path) + 1);
    if (!p) {
        *st = cpd_error(CPD_ERR_RUNTIME, "png queue submit '%s': out of memory", path);
        return NULL;
    }
    strcpy(p, path);
    pthread_mutex_lock(&q->mu);
    while (q->count == q->depth && !q->failed)
        pthread_cond_wait(&q->not_full, &q->mu);
    if (q->failed) {
        /* report early so the caller can stop producing frames */
        *st = q->first_err;
        pthread_mutex_unlock(&q->mu);
        free(p);
        return NULL;
    }
    png_slot *s = &q->slots[(q->head + q->count) % q->depth];
    s->path = p;
    return s;
}

/* the slot filled: hand it to the workers and drop the lock */
static void queue_slot(cpdio_png_queue *q)
{
    q->count++;
    pthread_cond_signal(&q->not_empty);
    pthread_mutex_unlock(&q->mu);
}

cpd_status cpdio_png_queue_submit(cpdio_png_queue *q, const char *path, const uint8_t *rgba)
{
    if (!q || !path || !*path || !rgba)
        return cpd_error(CPD_ERR_INPUT, "png queue submit: null queue, path or pixels");
    cpd_status st = cpd_ok();
    png_slot *s = take_slot(q, path, &st);
    if (!s)
        return st;
    /* the copy happens under the lock; the workers only take the lock briefly
     * between frames, so this does not stall encoding */
    memcpy(s->rgba, rgba, (size_t)q->w * (size_t)q->h * 4);
    queue_slot(q);
    return cpd_ok();
}

cpd_status cpdio_png_queue_submit_swap(cpdio_png_queue *q, const char *path, uint8_t **rgba)
{
    if (!q || !path || !*path || !rgba || !*rgba)
        return cpd_error(CPD_ERR_INPUT, "png queue submit: null queue, path or pixels");
    cpd_status st = cpd_ok();
    png_slot *s = take_slot(q, path, &st);
    if (!s)
        return st;
    /* the slot is outside [head, head + count): no worker holds its buffer */
    uint8_t *free_px = s->rgba;
    s->rgba = *rgba;
    *rgba = free_px;
    queue_slot(q);
    return cpd_ok();
}

cpd_status cpdio_png_queue_submit_png(cpdio_png_queue *q, const char *path, uint8_t *png, size_t len)
{
    if (!q || !path || !*path || !png) {
        free(png);
        return cpd_error(CPD_ERR_INPUT, "png queue submit: null queue, path or bytes");
    }
    cpd_status st = cpd_ok();
    png_slot *s = take_slot(q, path, &st);
    if (!s) {
        free(png);
        return st;
    }
    s->png = png;
    s->png_len = len;
    queue_slot(q);
    return cpd_ok();
}

cpd_status cpdio_png_queue_finish(cpdio_png_queue *q)
{
    if (!q)
        return cpd_error(CPD_ERR_INPUT, "png queue finish: null queue");
    stop_workers(q, q->nthreads);
    cpd_status st = q->first_err;
    pthread_cond_destroy(&q->turn);
    pthread_cond_destroy(&q->not_full);
    pthread_cond_destroy(&q->not_empty);
    pthread_mutex_destroy(&q->mu);
    queue_free(q);
    return st;
}
