/* The archive's writer ring (src/io/archive_ring.h) on its own, with a recording write
 * callback: every pushed snapshot is written once, in order, from copies (the producer
 * overwrites its buffer right after the push); a push never waits while a slot is free
 * and waits, rather than overwrites, when none is; the first failed write is kept, the
 * slots behind it are dropped unwritten, and every later push and the finish return
 * that failure; the writer thread blocks the stop signals. */
#define _POSIX_C_SOURCE 200809L /* nanosleep */
#include <pthread.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "archive_ring.h"
#include "check.h"

#define NPUSH 200
#define NVAL 64

typedef struct recorder {
    int fail_at;         /* the write of this snapshot fails (-1: none) */
    int written[NPUSH];  /* snapshot index of each write, in order */
    int nwritten;        /* writes called */
    int bad_copy;        /* a write saw values that were not the pushed snapshot's */
    int signals_blocked; /* SIGINT and SIGTERM blocked on the writer thread */
    long delay_us;       /* a slow write: the ring fills */
} recorder;

static cpd_status record(void *ctx, const cpdio_archive_slot *s)
{
    recorder *r = ctx;
    const double *v = s->field[0];
    const long *k = s->field[1];
    for (int i = 0; i < NVAL; i++)
        r->bad_copy |= v[i] != (double)(*k * 1000 + i);
    char want[32];
    const int n = snprintf(want, sizeof want, "row %ld\n", *k);
    r->bad_copy |= s->trace_len != (size_t)n || memcmp(s->trace, want, (size_t)n) != 0;
    sigset_t cur;
    pthread_sigmask(SIG_BLOCK, NULL, &cur);
    r->signals_blocked = sigismember(&cur, SIGINT) && sigismember(&cur, SIGTERM);
    if (r->delay_us) {
        const struct timespec d = { 0, r->delay_us * 1000 };
        nanosleep(&d, NULL);
    }
    if (r->nwritten < NPUSH)
        r->written[r->nwritten] = (int)*k;
    r->nwritten++;
    return *k == r->fail_at ? cpd_error(CPD_ERR_RUNTIME, "snapshot %ld: disk full", *k) : cpd_ok();
}

/* push NPUSH snapshots through a ring of nslots; returns the index of the first push
 * that failed (NPUSH if none) and the finish's status in *fin */
static int run(recorder *r, int nslots, cpd_status *fin)
{
    const size_t bytes[2] = { NVAL * sizeof(double), sizeof(long) };
    cpdio_archive_ring *ring = NULL;
    cpd_status st = cpdio_archive_ring_create(nslots, 2, bytes, 4, record, r, "test.h5", &ring);
    CHECK(!st.code, "create: %s", st.msg);
    if (st.code)
        return -1;
    double v[NVAL];
    long k;
    int first_fail = NPUSH, later_ok = 0;
    for (int j = 0; j < NPUSH; j++) {
        k = j;
        for (int i = 0; i < NVAL; i++)
            v[i] = (double)(k * 1000 + i);
        char row[32];
        const int n = snprintf(row, sizeof row, "row %ld\n", k); /* grows the 4-byte trace buffer */
        const void *fields[2] = { v, &k };
        st = cpdio_archive_ring_push(ring, fields, row, (size_t)n);
        if (st.code && first_fail == NPUSH) {
            first_fail = j;
            CHECK(strstr(st.msg, "disk full") != NULL, "push %d: the writer's message, got %s", j, st.msg);
        }
        later_ok += !st.code && first_fail < j;
        memset(v, 0xff, sizeof v); /* the producer's buffer changes at once: the ring holds copies */
    }
    CHECK(later_ok == 0, "%d pushes after a failed one returned ok", later_ok);
    *fin = cpdio_archive_ring_finish(ring);
    return first_fail;
}

int main(void)
{
    for (int nslots = 1; nslots <= 8; nslots *= 2) {
        recorder r = { .fail_at = -1, .delay_us = nslots == 2 ? 200 : 0 };
        cpd_status fin;
        const int ff = run(&r, nslots, &fin);
        CHECK(ff == NPUSH && !fin.code, "%d slots: no failure expected, push %d, finish '%s'", nslots, ff,
              fin.msg);
        CHECK(r.nwritten == NPUSH, "%d slots: %d writes of %d pushes", nslots, r.nwritten, NPUSH);
        int in_order = 1;
        for (int j = 0; j < NPUSH && j < r.nwritten; j++)
            in_order &= r.written[j] == j;
        CHECK(in_order, "%d slots: written out of order", nslots);
        CHECK(!r.bad_copy, "%d slots: a write saw another snapshot's values", nslots);
        CHECK(r.signals_blocked, "%d slots: stop signals not blocked on the writer thread", nslots);
    }
    /* snapshot 37 fails: 0..37 written, nothing after it, the failure reported */
    for (int nslots = 1; nslots <= 8; nslots *= 2) {
        recorder r = { .fail_at = 37, .delay_us = 100 };
        cpd_status fin;
        const int ff = run(&r, nslots, &fin);
        CHECK(fin.code == CPD_ERR_RUNTIME && strstr(fin.msg, "snapshot 37: disk full"),
              "%d slots: finish returns the failure, got %d '%s'", nslots, fin.code, fin.msg);
        CHECK(r.nwritten == 38, "%d slots: %d writes, want 0..37 and none after the failure", nslots,
              r.nwritten);
        CHECK(ff > 37 && ff <= 37 + nslots,
              "%d slots: the first failed push is %d (the failure at 37 shows within the ring's depth)",
              nslots, ff);
    }
    /* a bad ring size is refused */
    const size_t b = 8;
    cpdio_archive_ring *ring = NULL;
    recorder r = { .fail_at = -1 };
    const cpd_status st = cpdio_archive_ring_create(0, 1, &b, 8, record, &r, "x.h5", &ring);
    CHECK(st.code == CPD_ERR_RUNTIME && ring == NULL, "0 slots refused: %s", st.msg);
    return check_exit("test_archive_ring");
}
