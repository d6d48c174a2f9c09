/* The archive's writer thread and its ring of snapshot copies (archive_ring.h). Nothing
 * here prints and nothing here calls HDF5: the write callback does. */
#include "archive_ring.h"

#include <pthread.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>

/* A slot is the producer's while outside [head, head + count) and the thread's while
 * inside; the slot being written stays counted until its write returns, so the ring
 * bounds the memory and the producer never overwrites what the thread reads. */
struct cpdio_archive_ring {
    int nslots, nfields;
    size_t field_bytes[CPD_SNAP_MAX_FIELDS];
    cpdio_archive_slot *slots; /* (nslots) */
    int head;                  /* oldest pushed slot */
    int count;                 /* pushed and not yet written, the one being written included */
    int closing;               /* finish(): the thread exits once count is 0 */
    int failed;                /* a write failed: later slots are dropped */
    cpd_status first_err;
    cpdio_archive_ring_write_fn write;
    void *ctx;
    pthread_mutex_t mu;
    pthread_cond_t not_empty; /* push and finish signal it */
    pthread_cond_t not_full;  /* the thread signals it after each slot */
    pthread_t thread;
};

static void *ring_thread(void *arg)
{
    cpdio_archive_ring *r = arg;
    pthread_mutex_lock(&r->mu);
    for (;;) {
        while (r->count == 0 && !r->closing)
            pthread_cond_wait(&r->not_empty, &r->mu);
        if (r->count == 0)
            break; /* closing and drained */
        const cpdio_archive_slot *s = &r->slots[r->head];
        const int skip = r->failed;
        pthread_mutex_unlock(&r->mu);
        /* behind a failure nothing more is written: the file keeps exactly the
         * snapshots before the failing one, whatever the timing */
        const cpd_status st = skip ? cpd_ok() : r->write(r->ctx, s);
        pthread_mutex_lock(&r->mu);
        if (st.code && !r->failed) {
            r->failed = 1;
            r->first_err = st;
        }
        r->head = (r->head + 1) % r->nslots;
        r->count--;
        pthread_cond_broadcast(&r->not_full);
    }
    pthread_mutex_unlock(&r->mu);
    return NULL;
}

static void ring_free(cpdio_archive_ring *r)
{
    for (int i = 0; r->slots && i < r->nslots; i++) {
        for (int f = 0; f < r->nfields; f++)
            free(r->slots[i].field[f]);
        free(r->slots[i].trace);
    }
    free(r->slots);
    free(r);
}

static int ring_alloc(cpdio_archive_ring *r, size_t trace_cap0)
{
    r->slots = calloc((size_t)r->nslots, sizeof *r->slots);
    if (!r->slots)
        return -1;
    for (int i = 0; i < r->nslots; i++) {
        cpdio_archive_slot *s = &r->slots[i];
        for (int f = 0; f < r->nfields; f++)
            if (!(s->field[f] = malloc(r->field_bytes[f] ? r->field_bytes[f] : 1)))
                return -1;
        if (!(s->trace = malloc(trace_cap0 ? trace_cap0 : 1)))
            return -1;
        s->trace_cap = trace_cap0 ? trace_cap0 : 1;
    }
    return 0;
}

/* the thread is started with every signal blocked (it inherits the mask): stop signals
 * go to the run loop, and no HDF5 write of the thread sees EINTR */
static int start_thread(cpdio_archive_ring *r)
{
    sigset_t all, old;
    sigfillset(&all);
    pthread_sigmask(SIG_SETMASK, &all, &old);
    const int rc = pthread_create(&r->thread, NULL, ring_thread, r);
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    return rc;
}

cpd_status cpdio_archive_ring_create(int nslots, int nfields, const size_t *field_bytes, size_t trace_cap0,
                                     cpdio_archive_ring_write_fn write, void *ctx, const char *what,
                                     cpdio_archive_ring **out)
{
    *out = NULL;
    if (nslots < 1 || nfields < 0 || nfields > CPD_SNAP_MAX_FIELDS)
        return cpd_error(CPD_ERR_RUNTIME, "%s: writer ring of %d slots, %d fields (1.. slots, 0..%d fields)",
                         what, nslots, nfields, CPD_SNAP_MAX_FIELDS);
    cpdio_archive_ring *r = calloc(1, sizeof *r);
    if (!r)
        return cpd_error(CPD_ERR_RUNTIME, "%s: out of memory for the writer ring", what);
    r->nslots = nslots;
    r->nfields = nfields;
    memcpy(r->field_bytes, field_bytes, sizeof(size_t) * (size_t)nfields);
    r->write = write;
    r->ctx = ctx;
    if (ring_alloc(r, trace_cap0) != 0) {
        ring_free(r);
        return cpd_error(CPD_ERR_RUNTIME, "%s: out of memory for the writer ring (%d snapshot copies)", what,
                         nslots);
    }
    pthread_mutex_init(&r->mu, NULL);
    pthread_cond_init(&r->not_empty, NULL);
    pthread_cond_init(&r->not_full, NULL);
    if (start_thread(r) != 0) {
        pthread_cond_destroy(&r->not_full);
        pthread_cond_destroy(&r->not_empty);
        pthread_mutex_destroy(&r->mu);
        ring_free(r);
        return cpd_error(CPD_ERR_RUNTIME, "%s: cannot start the writer thread", what);
    }
    *out = r;
    return cpd_ok();
}

/* the slot is the producer's (outside the pushed range): copy into it without the lock */
static cpd_status fill_slot(const cpdio_archive_ring *r, cpdio_archive_slot *s, const void *const *fields,
                            const char *trace, size_t trace_len)
{
    if (trace_len > s->trace_cap) { /* grows rarely: to the largest trace chunk seen */
        char *p = realloc(s->trace, 2 * trace_len);
        if (!p)
            return cpd_error(CPD_ERR_RUNTIME, "out of memory for %zu trace bytes of the archive", trace_len);
        s->trace = p;
        s->trace_cap = 2 * trace_len;
    }
    for (int f = 0; f < r->nfields; f++)
        memcpy(s->field[f], fields[f], r->field_bytes[f]);
    if (trace_len)
        memcpy(s->trace, trace, trace_len);
    s->trace_len = trace_len;
    return cpd_ok();
}

cpd_status cpdio_archive_ring_push(cpdio_archive_ring *r, const void *const *fields, const char *trace,
                                   size_t trace_len)
{
    pthread_mutex_lock(&r->mu);
    while (r->count == r->nslots && !r->failed)
        pthread_cond_wait(&r->not_full, &r->mu);
    const cpd_status failed = r->failed ? r->first_err : cpd_ok();
    const int tail = (r->head + r->count) % r->nslots;
    pthread_mutex_unlock(&r->mu);
    if (failed.code)
        return failed;
    cpd_status st = fill_slot(r, &r->slots[tail], fields, trace, trace_len);
    if (st.code)
        return st;
    pthread_mutex_lock(&r->mu);
    r->count++;
    pthread_cond_signal(&r->not_empty);
    pthread_mutex_unlock(&r->mu);
    return cpd_ok();
}

cpd_status cpdio_archive_ring_finish(cpdio_archive_ring *r)
{
    if (!r)
        return cpd_ok();
    pthread_mutex_lock(&r->mu);
    r->closing = 1;
    pthread_cond_signal(&r->not_empty);
    pthread_mutex_unlock(&r->mu);
    pthread_join(r->thread, NULL); /* after it, HDF5 is the caller's again */
    const cpd_status st = r->failed ? r->first_err : cpd_ok();
    pthread_cond_destroy(&r->not_full);
    pthread_cond_destroy(&r->not_empty);
    pthread_mutex_destroy(&r->mu);
    ring_free(r);
    return st;
}
