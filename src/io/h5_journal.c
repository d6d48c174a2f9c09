/* The rollback-journal HDF5 driver (h5_journal.h). Reads and writes like HDF5's sec2
 * driver (pread/pwrite on one descriptor, end of file tracked in memory); the journal is
 * the only addition. */
#define _DEFAULT_SOURCE /* pwritev */
#include "h5_journal.h"

#include "curiepend/fault.h"

#include <errno.h>
#include <signal.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>

#define JHDR 32
#define JREC 32
#define JMAGIC "CPDJRNL1"
#define RMAGIC "JREC"
#define MAXADDR ((haddr_t)INT64_MAX - 1)

typedef struct jrange {
    haddr_t addr;
    size_t n;
    unsigned char *data; /* reader: the bytes to lay over the file */
} jrange;

typedef struct jfile jfile;

struct cpdio_h5_journal {
    hid_t driver;
    char path[4200]; /* the file the writer writes (the journal is path.journal) */
    jfile *open;     /* the file open through this control block, if any */
    int replayed;
};

struct jfile {
    H5FD_t pub; /* first: HDF5 fills it */
    cpdio_h5_journal *ctl;
    int fd, jfd, writer, failed;
    dev_t dev;
    ino_t ino;
    haddr_t eoa, eof;
    haddr_t base; /* the committed end of allocation: bytes below it are journaled before overwrite */
    off_t jlen;   /* bytes in the journal */
    jrange *r;    /* writer: ranges journaled since the commit; reader: records to overlay */
    size_t nr, cap;
};

typedef struct jfapl {
    cpdio_h5_journal *ctl;
} jfapl;

static uint64_t fnv1a(uint64_t h, const void *p, size_t n)
{
    const unsigned char *c = p;
    for (size_t i = 0; i < n; i++)
        h = (h ^ c[i]) * 1099511628211ULL;
    return h;
}

static uint64_t record_sum(haddr_t addr, uint64_t n, const void *data)
{
    const uint64_t a = addr;
    uint64_t h = fnv1a(1469598103934665603ULL, &a, 8);
    h = fnv1a(h, &n, 8);
    return fnv1a(h, data, n);
}

static int full_pread(int fd, void *buf, size_t n, off_t at, size_t *got)
{
    size_t done = 0;
    while (done < n) {
        const ssize_t k = pread(fd, (char *)buf + done, n - done, at + (off_t)done);
        if (k < 0 && errno == EINTR)
            continue;
        if (k < 0)
            return -1;
        if (k == 0)
            break;
        done += (size_t)k;
    }
    *got = done;
    return 0;
}

static int full_pwrite(int fd, const void *buf, size_t n, off_t at)
{
    size_t done = 0;
    while (done < n) {
        const ssize_t k = pwrite(fd, (const char *)buf + done, n - done, at + (off_t)done);
        if (k < 0 && errno == EINTR)
            continue;
        if (k <= 0)
            return -1;
        done += (size_t)k;
    }
    return 0;
}

static int add_range(jfile *f, haddr_t addr, size_t n, unsigned char *data)
{
    if (f->nr == f->cap) {
        const size_t cap = f->cap ? 2 * f->cap : 64;
        jrange *r = realloc(f->r, cap * sizeof *r);
        if (!r)
            return -1;
        f->r = r, f->cap = cap;
    }
    f->r[f->nr++] = (jrange){ addr, n, data };
    return 0;
}

static void clear_ranges(jfile *f)
{
    for (size_t i = 0; i < f->nr; i++)
        free(f->r[i].data);
    f->nr = 0;
}

static void journal_path(const char *path, char *out, size_t n)
{
    snprintf(out, n, "%s.journal", path);
}

/* ---- the writer's journal ---- */

static int journal_start(jfile *f, const char *path)
{
    char jp[4300];
    journal_path(path, jp, sizeof jp);
    f->jfd = open(jp, O_RDWR | O_CREAT | O_TRUNC, 0644);
    if (f->jfd < 0)
        return -1;
    unsigned char h[JHDR] = { 0 };
    const uint64_t dev = (uint64_t)f->dev, ino = (uint64_t)f->ino;
    memcpy(h, JMAGIC, 8);
    memcpy(h + 8, &dev, 8);
    memcpy(h + 16, &ino, 8);
    f->jlen = JHDR;
    return full_pwrite(f->jfd, h, JHDR, 0);
}

/* the bytes of [addr, addr + n) below the commit point go to the journal before they
 * are overwritten; ranges already saved since the commit are not saved again (the
 * oldest copy is the one a rollback needs) */
static int journal_before_write(jfile *f, haddr_t addr, size_t n)
{
    if (addr >= f->base)
        return 0;
    const size_t m = addr + n > f->base ? (size_t)(f->base - addr) : n;
    for (size_t i = 0; i < f->nr; i++)
        if (f->r[i].addr <= addr && addr + m <= f->r[i].addr + f->r[i].n)
            return 0;
    unsigned char *old = calloc(m ? m : 1, 1);
    size_t got = 0;
    if (!old || full_pread(f->fd, old, m, (off_t)addr, &got) != 0) {
        free(old);
        return -1;
    }
    unsigned char h[JREC] = { 0 };
    const uint64_t a = addr, len = m, sum = record_sum(addr, m, old);
    memcpy(h, RMAGIC, 4);
    memcpy(h + 8, &a, 8);
    memcpy(h + 16, &len, 8);
    memcpy(h + 24, &sum, 8);
    /* one write for header and data: if it is torn, its checksum fails and the
     * overwrite it protects has not begun */
    struct iovec v[2] = { { h, JREC }, { old, m } };
    ssize_t k;
    do
        k = pwritev(f->jfd, v, 2, f->jlen);
    while (k < 0 && errno == EINTR);
    free(old);
    if (k != (ssize_t)(JREC + m))
        return -1;
    f->jlen += (off_t)(JREC + m);
    return add_range(f, addr, m, NULL);
}

static int journal_commit(jfile *f)
{
    if (!f->writer || f->failed)
        return f->failed ? -1 : 0;
    if (f->jlen > JHDR && ftruncate(f->jfd, JHDR) != 0)
        return -1;
    f->jlen = JHDR;
    clear_ranges(f);
    f->base = f->eoa > f->eof ? f->eoa : f->eof;
    return 0;
}

/* ---- the reader's overlay ---- */

static void journal_load(jfile *f, const char *path)
{
    char jp[4300];
    journal_path(path, jp, sizeof jp);
    const int jfd = open(jp, O_RDONLY);
    if (jfd < 0)
        return;
    unsigned char h[JHDR];
    size_t got = 0;
    uint64_t dev = 0, ino = 0;
    if (full_pread(jfd, h, JHDR, 0, &got) == 0 && got == JHDR && memcmp(h, JMAGIC, 8) == 0) {
        memcpy(&dev, h + 8, 8);
        memcpy(&ino, h + 16, 8);
    }
    /* a journal of another file (one renamed over this name) is not this file's */
    off_t at = JHDR;
    while (dev == (uint64_t)f->dev && ino == (uint64_t)f->ino && dev | ino) {
        unsigned char rh[JREC];
        if (full_pread(jfd, rh, JREC, at, &got) != 0 || got != JREC || memcmp(rh, RMAGIC, 4) != 0)
            break;
        uint64_t a, n, sum;
        memcpy(&a, rh + 8, 8);
        memcpy(&n, rh + 16, 8);
        memcpy(&sum, rh + 24, 8);
        unsigned char *data = n < ((uint64_t)1 << 32) ? malloc(n ? n : 1) : NULL;
        if (!data || full_pread(jfd, data, n, at + JREC, &got) != 0 || got != n ||
            record_sum(a, n, data) != sum || add_range(f, a, n, data) != 0) {
            free(data);
            break;
        }
        at += (off_t)(JREC + n);
    }
    close(jfd);
}

/* ---- the driver ---- */

static H5FD_t *j_open(const char *name, unsigned flags, hid_t fapl, haddr_t maxaddr)
{
    (void)maxaddr;
    const jfapl *fa = H5Pget_driver_info(fapl);
    int o = flags & H5F_ACC_RDWR ? O_RDWR : O_RDONLY;
    if (flags & H5F_ACC_TRUNC)
        o |= O_TRUNC;
    if (flags & H5F_ACC_CREAT)
        o |= O_CREAT;
    if (flags & H5F_ACC_EXCL)
        o |= O_EXCL;
    jfile *f = calloc(1, sizeof *f);
    if (!f)
        return NULL;
    f->jfd = -1;
    f->fd = open(name, o, 0644);
    struct stat st;
    if (f->fd < 0 || fstat(f->fd, &st) != 0) {
        if (f->fd >= 0)
            close(f->fd);
        free(f);
        return NULL;
    }
    f->dev = st.st_dev, f->ino = st.st_ino;
    f->eof = (haddr_t)st.st_size;
    f->writer = (flags & H5F_ACC_RDWR) != 0;
    f->base = flags & H5F_ACC_TRUNC ? 0 : f->eof;
    f->ctl = fa ? fa->ctl : NULL;
    if (f->writer ? journal_start(f, name) != 0 : (journal_load(f, name), 0)) {
        const int e = errno;
        if (f->jfd >= 0)
            close(f->jfd);
        close(f->fd);
        free(f);
        errno = e;
        return NULL;
    }
    if (f->ctl) {
        f->ctl->open = f;
        f->ctl->replayed = !f->writer && f->nr > 0;
    }
    return &f->pub;
}

static herr_t j_close(H5FD_t *file)
{
    jfile *f = (jfile *)file;
    int rc = 0;
    if (f->writer && !f->failed && f->ctl) { /* everything is written: the plain file is the state */
        char jp[4300];
        journal_path(f->ctl->path, jp, sizeof jp);
        rc |= unlink(jp) != 0 && errno != ENOENT;
    }
    if (f->jfd >= 0)
        rc |= close(f->jfd) != 0;
    rc |= close(f->fd) != 0;
    if (f->ctl && f->ctl->open == f)
        f->ctl->open = NULL;
    clear_ranges(f);
    free(f->r);
    free(f);
    return rc ? -1 : 0;
}

static int j_cmp(const H5FD_t *a, const H5FD_t *b)
{
    const jfile *x = (const jfile *)a, *y = (const jfile *)b;
    if (x->dev != y->dev)
        return x->dev < y->dev ? -1 : 1;
    return x->ino < y->ino ? -1 : x->ino > y->ino;
}

static herr_t j_query(const H5FD_t *file, unsigned long *flags)
{
    (void)file;
    /* what sec2 declares, so HDF5 treats the file exactly as it would a sec2 one */
    *flags = H5FD_FEAT_AGGREGATE_METADATA | H5FD_FEAT_ACCUMULATE_METADATA | H5FD_FEAT_DATA_SIEVE |
             H5FD_FEAT_AGGREGATE_SMALLDATA | H5FD_FEAT_POSIX_COMPAT_HANDLE | H5FD_FEAT_SUPPORTS_SWMR_IO |
             H5FD_FEAT_DEFAULT_VFD_COMPATIBLE;
    return 0;
}

static haddr_t j_get_eoa(const H5FD_t *file, H5FD_mem_t type)
{
    (void)type;
    return ((const jfile *)file)->eoa;
}

static herr_t j_set_eoa(H5FD_t *file, H5FD_mem_t type, haddr_t addr)
{
    (void)type;
    ((jfile *)file)->eoa = addr;
    return 0;
}

static haddr_t j_get_eof(const H5FD_t *file, H5FD_mem_t type)
{
    (void)type;
    return ((const jfile *)file)->eof;
}

static herr_t j_get_handle(H5FD_t *file, hid_t fapl, void **handle)
{
    (void)fapl;
    *handle = &((jfile *)file)->fd;
    return 0;
}

static herr_t j_read(H5FD_t *file, H5FD_mem_t type, hid_t dxpl, haddr_t addr, size_t size, void *buf)
{
    (void)type, (void)dxpl;
    jfile *f = (jfile *)file;
    size_t got = 0;
    if (addr > MAXADDR || size > MAXADDR - addr || full_pread(f->fd, buf, size, (off_t)addr, &got) != 0)
        return -1;
    memset((char *)buf + got, 0, size - got); /* past the end of the file reads as zeros (sec2) */
    if (f->writer)
        return 0;
    /* the oldest record of a byte is its committed value: lay the newest first */
    for (size_t i = f->nr; i-- > 0;) {
        const jrange *r = &f->r[i];
        const haddr_t lo = addr > r->addr ? addr : r->addr;
        const haddr_t hi = addr + size < r->addr + r->n ? addr + size : r->addr + r->n;
        if (lo < hi)
            memcpy((char *)buf + (lo - addr), r->data + (lo - r->addr), (size_t)(hi - lo));
    }
    return 0;
}

/* test-only (curiepend/fault.h "archive_tear"): what the kernel does to this write when
 * SIGKILL arrives inside it, an overwrite cut at a page boundary */
static void maybe_tear(const jfile *f, haddr_t addr, size_t size, const void *buf)
{
    const haddr_t page = 4096, cut = (addr / page + 1) * page;
    if (addr >= f->base || cut >= addr + size || !cpdio_fault_due("archive_tear"))
        return;
    if (full_pwrite(f->fd, buf, (size_t)(cut - addr), (off_t)addr) == 0)
        raise(SIGKILL);
}

static herr_t j_write(H5FD_t *file, H5FD_mem_t type, hid_t dxpl, haddr_t addr, size_t size, const void *buf)
{
    (void)type, (void)dxpl;
    jfile *f = (jfile *)file;
    if (!f->writer || addr > MAXADDR || size > MAXADDR - addr)
        return -1;
    if (journal_before_write(f, addr, size) != 0) {
        f->failed = 1;
        return -1;
    }
    maybe_tear(f, addr, size, buf);
    if (full_pwrite(f->fd, buf, size, (off_t)addr) != 0) {
        f->failed = 1; /* the journal is kept: it restores the last commit */
        return -1;
    }
    if (addr + size > f->eof)
        f->eof = addr + size;
    return 0;
}

static herr_t j_truncate(H5FD_t *file, hid_t dxpl, hbool_t closing)
{
    (void)dxpl, (void)closing;
    jfile *f = (jfile *)file;
    if (f->eoa == f->eof)
        return 0;
    if (ftruncate(f->fd, (off_t)f->eoa) != 0) {
        f->failed = f->writer;
        return -1;
    }
    f->eof = f->eoa;
    return 0;
}

static herr_t j_lock(H5FD_t *file, hbool_t rw)
{
    (void)file, (void)rw; /* the run folder's lock keeps a second writer out */
    return 0;
}

static herr_t j_unlock(H5FD_t *file)
{
    (void)file;
    return 0;
}

static const H5FD_class_t journal_class = {
    .name = "curiepend_journal",
    .maxaddr = MAXADDR,
    .fc_degree = H5F_CLOSE_WEAK,
    .fapl_size = sizeof(jfapl),
    .open = j_open,
    .close = j_close,
    .cmp = j_cmp,
    .query = j_query,
    .get_eoa = j_get_eoa,
    .set_eoa = j_set_eoa,
    .get_eof = j_get_eof,
    .get_handle = j_get_handle,
    .read = j_read,
    .write = j_write,
    .truncate = j_truncate,
    .lock = j_lock,
    .unlock = j_unlock,
    .fl_map = H5FD_FLMAP_DICHOTOMY,
};

cpdio_h5_journal *cpdio_h5_journal_create(void)
{
    cpdio_h5_journal *j = calloc(1, sizeof *j);
    if (!j)
        return NULL;
    j->driver = H5FDregister(&journal_class);
    if (j->driver < 0) {
        free(j);
        return NULL;
    }
    return j;
}

hid_t cpdio_h5_journal_fapl(cpdio_h5_journal *j, const char *path)
{
    snprintf(j->path, sizeof j->path, "%s", path);
    const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    const jfapl fa = { j };
    if (fapl >= 0 && H5Pset_driver(fapl, j->driver, &fa) < 0) {
        H5Pclose(fapl);
        return -1;
    }
    return fapl;
}

int cpdio_h5_journal_commit(cpdio_h5_journal *j)
{
    if (!j->open) {
        errno = EBADF;
        return -1;
    }
    return journal_commit(j->open);
}

int cpdio_h5_journal_rename(cpdio_h5_journal *j, const char *path)
{
    char from[4300], to[4300];
    journal_path(j->path, from, sizeof from);
    journal_path(path, to, sizeof to);
    snprintf(j->path, sizeof j->path, "%s", path);
    return rename(from, to) == 0 || errno == ENOENT ? 0 : -1;
}

int cpdio_h5_journal_replayed(const cpdio_h5_journal *j)
{
    return j && j->replayed;
}

void cpdio_h5_journal_destroy(cpdio_h5_journal *j)
{
    if (!j)
        return;
    H5FDunregister(j->driver);
    free(j);
}
