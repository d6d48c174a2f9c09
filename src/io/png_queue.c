/* The PNG writer queue (curiepend/png_queue.h): one worker thread, a ring of
 * `depth` frame slots. Nothing here prints. */
#include "curiepend/png_queue.h"

#include <limits.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "png_ctx.h"

/* One slot per pending frame. A slot is owned by the producer while it is
 * outside [head, head+count) and by the worker while inside; the frame being
 * encoded stays counted until its file is renamed, so `depth` bounds memory. */
typedef struct png_slot {
    uint8_t *rgba; /* w*h*4 copy of the submitted pixels */
    char *path;    /* malloc'ed destination */
} png_slot;

struct cpdio_png_queue {
    int w, h, depth;
    cpdio_png_opts opts;
    png_slot *slots; /* (depth) ring buffer */
    int head;        /* oldest pending slot */
    int count;       /* pending frames, including the one being encoded */
    int closing;     /* finish() called: worker exits when count reaches 0 */
    int failed;      /* a frame failed: later frames are dropped, not written */
    cpd_status first_err;
    pthread_mutex_t mu;
    pthread_cond_t not_empty; /* signalled by submit and finish */
    pthread_cond_t not_full;  /* signalled by the worker */
    pthread_t thread;
};

/* worker: take the oldest frame, encode it without the lock, release the slot */
static void *queue_worker(void *arg)
{
    cpdio_png_queue *q = arg;
    pthread_mutex_lock(&q->mu);
    for (;;) {
        while (q->count == 0 && !q->closing)
            pthread_cond_wait(&q->not_empty, &q->mu);
        if (q->count == 0)
            break; /* closing and drained */
        png_slot *s = &q->slots[q->head];
        int skip = q->failed;
        pthread_mutex_unlock(&q->mu);

        /* after a failure, frames behind it are dropped: the files on disk are then
         * exactly the frames before the failing one, whatever the timing */
        cpd_status st = skip ? cpd_ok() : cpdio_png_write(s->path, s->rgba, q->w, q->h, &q->opts);
        free(s->path);
        s->path = NULL;

        pthread_mutex_lock(&q->mu);
        if (st.code && !q->failed) {
            q->failed = 1;
            q->first_err = st;
        }
        q->head = (q->head + 1) % q->depth;
        q->count--;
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
    }
    free(q->slots);
    free(q);
}

cpd_status cpdio_png_queue_create(int w, int h, int depth, const cpdio_png_opts *o, cpdio_png_queue **out)
{
    if (!out)
        return cpd_error(CPD_ERR_INPUT, "png queue: null output pointer");
    *out = NULL;
    size_t nbytes = cpdio_png_rgba_bytes(w, h);
    if (nbytes == 0 || w > INT_MAX / 4)
        return cpd_error(CPD_ERR_INPUT, "png queue: bad frame size %dx%d", w, h);
    if (depth <= 0)
        depth = 2; /* zero means default: one frame encoding, one waiting */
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
    int e = pthread_create(&q->thread, NULL, queue_worker, q);
    if (e != 0) {
        char et[128];
        cpdio_png_errno_text(e, et, sizeof et);
        pthread_cond_destroy(&q->not_full);
        pthread_cond_destroy(&q->not_empty);
        pthread_mutex_destroy(&q->mu);
        queue_free(q);
        return cpd_error(CPD_ERR_RUNTIME, "png queue: cannot start worker thread: %s", et);
    }
    *out = q;
    return cpd_ok();
}

cpd_status cpdio_png_queue_submit(cpdio_png_queue *q, const char *path, const uint8_t *rgba)
{
    if (!q || !path || !*path || !rgba)
        return cpd_error(CPD_ERR_INPUT, "png queue submit: null queue, path or pixels");
    char *p = malloc(strlen(path) + 1);
    if (!p)
        return cpd_error(CPD_ERR_RUNTIME, "png queue submit '%s': out of memory", path);
    strcpy(p, path);

    pthread_mutex_lock(&q->mu);
    while (q->count == q->depth && !q->failed)
        pthread_cond_wait(&q->not_full, &q->mu);
    if (q->failed) {
        /* report early so the caller can stop producing frames */
        cpd_status st = q->first_err;
        pthread_mutex_unlock(&q->mu);
        free(p);
        return st;
    }
    /* the copy happens under the lock; the worker only takes the lock briefly
     * between frames, so this does not stall encoding */
    png_slot *s = &q->slots[(q->head + q->count) % q->depth];
    memcpy(s->rgba, rgba, (size_t)q->w * (size_t)q->h * 4);
    s->path = p;
    q->count++;
    pthread_cond_signal(&q->not_empty);
    pthread_mutex_unlock(&q->mu);
    return cpd_ok();
}

cpd_status cpdio_png_queue_finish(cpdio_png_queue *q)
{
    if (!q)
        return cpd_error(CPD_ERR_INPUT, "png queue finish: null queue");
    pthread_mutex_lock(&q->mu);
    q->closing = 1;
    pthread_cond_signal(&q->not_empty);
    pthread_mutex_unlock(&q->mu);
    pthread_join(q->thread, NULL);
    cpd_status st = q->first_err;
    pthread_cond_destroy(&q->not_full);
    pthread_cond_destroy(&q->not_empty);
    pthread_mutex_destroy(&q->mu);
    queue_free(q);
    return st;
}
