/* PNG files with libpng: atomic writes, reading any PNG as RGBA8, a one-thread
 * writer queue, and the decoded-pixel comparison behind `curiepend diff`.
 *
 * Atomicity: a frame is encoded into `path.tmp.<pid>` in the same directory,
 * flushed, fsync'ed and closed (every step checked), then renamed over `path`.
 * rename() within one file system is atomic, so a reader, a crash or a full disk
 * sees the previous good file or the new good file, never a torn one; on any
 * failure the temporary is removed.
 *
 * libpng reports errors by calling a handler that must not return; ours records
 * the message in a per-call context and longjmps back to the setjmp in the
 * encode/decode helper. Nothing here prints except cpdio_diff_main (a CLI). */
#include "curiepend/png_out.h"

#include "curiepend/fault.h"

#include <errno.h>
#include <fcntl.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <png.h>
#include <pthread.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* ------------------------------------------------------------------------ */
/* shared helpers                                                           */

/* errno as text; strerror_r (XSI form under _POSIX_C_SOURCE) because the queue
 * worker encodes on its own thread */
static void errno_text(int err, char *buf, size_t n)
{
    if (strerror_r(err, buf, n) != 0)
        snprintf(buf, n, "errno %d", err);
}

/* the defaults documented in png_out.h: level 1, filter UP */
static cpd_status resolve_opts(const cpdio_png_opts *o, int *level, int *filter)
{
    *level = 1;
    *filter = 1;
    if (!o)
        return cpd_ok();
    if (o->level > 9)
        return cpd_error(CPD_ERR_INPUT, "png: zlib level %d out of range 0..9", o->level);
    if (o->filter < 0 || o->filter > 2)
        return cpd_error(CPD_ERR_INPUT, "png: filter %d out of range (0 NONE, 1 UP, 2 all)", o->filter);
    *level = o->level < 0 ? 1 : o->level;
    *filter = o->filter;
    return cpd_ok();
}

/* w*h*4 as size_t, 0 when it does not fit or the size is not positive */
static size_t rgba_bytes(int w, int h)
{
    if (w <= 0 || h <= 0)
        return 0;
    if ((size_t)w > SIZE_MAX / 4 / (size_t)h)
        return 0;
    return (size_t)w * (size_t)h * 4;
}

/* libpng callback state for one encode or decode */
typedef struct png_ctx {
    FILE *fp;
    int io_errno;  /* errno of a failed fwrite/fread, 0 otherwise */
    int io_eof;    /* fread hit the end of the file */
    char msg[256]; /* libpng's error message */
} png_ctx;

static void on_png_error(png_structp png, png_const_charp msg)
{
    png_ctx *c = (png_ctx *)png_get_error_ptr(png);
    snprintf(c->msg, sizeof c->msg, "%s", msg ? msg : "libpng error");
    png_longjmp(png, 1);
}

/* warnings (e.g. a bad ancillary CRC) are not fatal and must not print */
static void on_png_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

/* ------------------------------------------------------------------------ */
/* writing                                                                  */

static void write_cb(png_structp png, png_bytep data, size_t n)
{
    png_ctx *c = (png_ctx *)png_get_io_ptr(png);
    if (fwrite(data, 1, n, c->fp) != n) {
        c->io_errno = errno ? errno : EIO;
        png_error(png, "write failed");
    }
}

/* the stream is flushed and fsync'ed once, after png_write_end */
static void flush_cb(png_structp png)
{
    (void)png;
}

/* Encode into c->fp. Returns 0 on success. setjmp lives here, so the caller's
 * locals are never live across a longjmp. */
static int encode_png(png_ctx *c, const uint8_t *rgba, int w, int h, int level, int filter)
{
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, c, on_png_error, on_png_warning);
    if (!png) {
        snprintf(c->msg, sizeof c->msg, "out of memory (png_create_write_struct)");
        return -1;
    }
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_write_struct(&png, NULL);
        snprintf(c->msg, sizeof c->msg, "out of memory (png_create_info_struct)");
        return -1;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return -1;
    }
    static const int filters[3] = { PNG_FILTER_NONE, PNG_FILTER_UP, PNG_ALL_FILTERS };
    png_set_write_fn(png, c, write_cb, flush_cb);
    png_set_compression_level(png, level);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, filters[filter]);
    /* bigger IDAT chunks: fewer chunk headers and CRCs per frame */
    png_set_compression_buffer_size(png, (size_t)1 << 16);
    png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, 8, PNG_COLOR_TYPE_RGB_ALPHA, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_BASE, PNG_FILTER_TYPE_BASE);
    /* fixed text and no tIME chunk: the same pixels give the same bytes */
    char key[] = "Software", val[] = "curiepend";
    png_text text = { .compression = PNG_TEXT_COMPRESSION_NONE, .key = key, .text = val };
    png_set_text(png, info, &text, 1);
    png_write_info(png, info);
    for (int y = 0; y < h; y++)
        png_write_row(png, rgba + (size_t)y * (size_t)w * 4);
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return 0;
}

/* `path.tmp.<pid>`, malloc'ed; same directory as path so rename stays atomic */
static char *temp_name(const char *path)
{
    size_t n = strlen(path) + 32;
    char *t = malloc(n);
    if (t)
        snprintf(t, n, "%s.tmp.%ld", path, (long)getpid());
    return t;
}

/* encode into the open temporary, then flush, fsync and close it (all checked);
 * closes fp in every case */
static cpd_status write_temp(FILE *fp, const char *path, const uint8_t *rgba, int w, int h, int level,
                             int filter)
{
    char et[128];
    png_ctx c = { .fp = fp };
    if (encode_png(&c, rgba, w, h, level, filter) != 0) {
        fclose(fp);
        if (c.io_errno) {
            errno_text(c.io_errno, et, sizeof et);
            return cpd_error(CPD_ERR_RUNTIME, "writing PNG '%s': %s", path, et);
        }
        return cpd_error(CPD_ERR_RUNTIME, "writing PNG '%s': libpng: %s", path, c.msg);
    }
    if (fflush(fp) != 0 || fsync(fileno(fp)) != 0) {
        int e = errno;
        fclose(fp);
        errno_text(e, et, sizeof et);
        return cpd_error(CPD_ERR_RUNTIME, "writing PNG '%s': %s", path, et);
    }
    if (fclose(fp) != 0) {
        errno_text(errno, et, sizeof et);
        return cpd_error(CPD_ERR_RUNTIME, "writing PNG '%s': close: %s", path, et);
    }
    return cpd_ok();
}

cpd_status cpdio_png_write(const char *path, const uint8_t *rgba, int w, int h, const cpdio_png_opts *o)
{
    if (!path || !*path || !rgba)
        return cpd_error(CPD_ERR_INPUT, "png write: null path or pixels");
    if (rgba_bytes(w, h) == 0 || w > 0x7fffffff / 4)
        return cpd_error(CPD_ERR_INPUT, "png write '%s': bad size %dx%d", path, w, h);
    int level, filter;
    cpd_status st = resolve_opts(o, &level, &filter);
    if (st.code)
        return st;

    /* rename() would replace a device node or FIFO (say /dev/null) with a regular
     * file; refuse those. A directory is left to rename, which refuses it. */
    struct stat sb;
    if (stat(path, &sb) == 0 && !S_ISREG(sb.st_mode) && !S_ISDIR(sb.st_mode))
        return cpd_error(CPD_ERR_RUNTIME, "writing PNG '%s': exists and is not a regular file", path);

    char et[128];
    char *tmp = temp_name(path);
    if (!tmp)
        return cpd_error(CPD_ERR_RUNTIME, "writing PNG '%s': out of memory", path);
    /* O_TRUNC: a stale temporary of an earlier process with our pid is overwritten */
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0666);
    if (fd < 0) {
        errno_text(errno, et, sizeof et);
        st = cpd_error(CPD_ERR_RUNTIME, "writing PNG '%s': cannot create '%s': %s", path, tmp, et);
        free(tmp);
        return st;
    }
    FILE *fp = fdopen(fd, "wb");
    if (!fp) {
        errno_text(errno, et, sizeof et);
        close(fd);
        remove(tmp);
        st = cpd_error(CPD_ERR_RUNTIME, "writing PNG '%s': fdopen: %s", path, et);
        free(tmp);
        return st;
    }
    st = write_temp(fp, path, rgba, w, h, level, filter);
    cpdio_fault_point("frame_write"); /* tests: killed between the temporary and the rename */
    if (st.code == CPD_OK && rename(tmp, path) != 0) {
        errno_text(errno, et, sizeof et);
        st = cpd_error(CPD_ERR_RUNTIME, "writing PNG '%s': rename from '%s': %s", path, tmp, et);
    }
    if (st.code)
        remove(tmp); /* the destination is untouched: it was never opened */
    free(tmp);
    return st;
}

/* ------------------------------------------------------------------------ */
/* reading                                                                  */

static void read_cb(png_structp png, png_bytep data, size_t n)
{
    png_ctx *c = (png_ctx *)png_get_io_ptr(png);
    if (fread(data, 1, n, c->fp) != n) {
        if (ferror(c->fp)) {
            c->io_errno = errno ? errno : EIO;
            png_error(png, "read failed");
        }
        c->io_eof = 1;
        png_error(png, "unexpected end of file (truncated PNG)");
    }
}

/* decode output, owned by the caller so it survives a longjmp */
typedef struct png_image_out {
    uint8_t *rgba;
    png_bytep *rows;
    int w, h;
} png_image_out;

/* Decode c->fp (positioned after the 8-byte signature) into out as RGBA8.
 * The transforms turn every colour type and depth into 8-bit RGBA: palette and
 * low-depth gray are expanded, tRNS becomes alpha, 16 bits are scaled (rounded,
 * not truncated) to 8, gray is copied to RGB, opaque images get alpha 255. */
static int decode_png(png_ctx *c, png_image_out *out)
{
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, c, on_png_error, on_png_warning);
    if (!png) {
        snprintf(c->msg, sizeof c->msg, "out of memory (png_create_read_struct)");
        return -1;
    }
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_read_struct(&png, NULL, NULL);
        snprintf(c->msg, sizeof c->msg, "out of memory (png_create_info_struct)");
        return -1;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, NULL);
        return -1;
    }
    png_set_read_fn(png, c, read_cb);
    png_set_sig_bytes(png, 8);
    png_read_info(png, info);
    png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
    int ct = png_get_color_type(png, info);
    png_set_expand(png);
    png_set_scale_16(png);
    if (ct == PNG_COLOR_TYPE_GRAY || ct == PNG_COLOR_TYPE_GRAY_ALPHA)
        png_set_gray_to_rgb(png);
    if (!(ct & PNG_COLOR_MASK_ALPHA) && !png_get_valid(png, info, PNG_INFO_tRNS))
        png_set_add_alpha(png, 0xff, PNG_FILLER_AFTER);
    png_set_interlace_handling(png);
    png_read_update_info(png, info);

    size_t nbytes = w <= INT_MAX && h <= INT_MAX ? rgba_bytes((int)w, (int)h) : 0;
    if (nbytes == 0)
        png_error(png, "image too large");
    if (png_get_rowbytes(png, info) != (size_t)w * 4)
        png_error(png, "unexpected row size after RGBA transforms");
    out->rgba = malloc(nbytes);
    out->rows = malloc((size_t)h * sizeof *out->rows);
    if (!out->rgba || !out->rows)
        png_error(png, "out of memory");
    for (png_uint_32 y = 0; y < h; y++)
        out->rows[y] = out->rgba + (size_t)y * w * 4;
    png_read_image(png, out->rows);
    /* reads through IEND, so a file cut after the pixel data is caught too */
    png_read_end(png, NULL);
    png_destroy_read_struct(&png, &info, NULL);
    out->w = (int)w;
    out->h = (int)h;
    return 0;
}

cpd_status cpdio_png_read(const char *path, uint8_t **rgba, int *w, int *h)
{
    if (!path || !rgba || !w || !h)
        return cpd_error(CPD_ERR_INPUT, "png read: null argument");
    *rgba = NULL;
    *w = *h = 0;
    char et[128];
    FILE *fp = fopen(path, "rb");
    if (!fp) {
        errno_text(errno, et, sizeof et);
        return cpd_error(CPD_ERR_RUNTIME, "reading PNG '%s': %s", path, et);
    }
    unsigned char sig[8];
    size_t got = fread(sig, 1, sizeof sig, fp);
    if (got != sizeof sig || png_sig_cmp(sig, 0, sizeof sig) != 0) {
        int io = ferror(fp);
        fclose(fp);
        if (io)
            return cpd_error(CPD_ERR_RUNTIME, "reading PNG '%s': read error", path);
        return cpd_error(CPD_ERR_INPUT, "reading PNG '%s': not a PNG file (bad signature)", path);
    }
    png_ctx c = { .fp = fp };
    png_image_out out = { 0 };
    int rc = decode_png(&c, &out);
    fclose(fp);
    free(out.rows);
    if (rc != 0) {
        free(out.rgba);
        if (c.io_errno) {
            errno_text(c.io_errno, et, sizeof et);
            return cpd_error(CPD_ERR_RUNTIME, "reading PNG '%s': %s", path, et);
        }
        return cpd_error(CPD_ERR_INPUT, "reading PNG '%s': %s", path, c.msg);
    }
    *rgba = out.rgba;
    *w = out.w;
    *h = out.h;
    return cpd_ok();
}

/* ------------------------------------------------------------------------ */
/* writer queue                                                             */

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
    size_t nbytes = rgba_bytes(w, h);
    if (nbytes == 0 || w > 0x7fffffff / 4)
        return cpd_error(CPD_ERR_INPUT, "png queue: bad frame size %dx%d", w, h);
    if (depth <= 0)
        depth = 2; /* zero means default: one frame encoding, one waiting */
    int level, filter;
    cpd_status st = resolve_opts(o, &level, &filter);
    if (st.code)
        return st;

    cpdio_png_queue *q = calloc(1, sizeof *q);
    if (!q)
        return cpd_error(CPD_ERR_RUNTIME, "png queue: out of memory");
    q->w = w;
    q->h = h;
    q->depth = depth;
    q->opts = (cpdio_png_opts){ .level = level, .filter = filter };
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
        errno_text(e, et, sizeof et);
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

/* ------------------------------------------------------------------------ */
/* comparison                                                               */

/* largest absolute channel difference of one RGBA pixel */
static int pixel_max_diff(const uint8_t *a, const uint8_t *b, uint64_t *sq_sum)
{
    int m = 0;
    for (int c = 0; c < 4; c++) {
        int d = abs((int)a[c] - (int)b[c]);
        *sq_sum += (uint64_t)(d * d);
        if (d > m)
            m = d;
    }
    return m;
}

/* diff image pixel: differing pixels bright red (128..255 with the difference),
 * the rest a dimmed gray of A (at most 102) so the red stands out */
static void diff_pixel(const uint8_t *a, int d, int differs, uint8_t *out)
{
    if (differs) {
        out[0] = (uint8_t)(128 + (d * 127) / 255);
        out[1] = out[2] = 0;
    } else {
        int luma = (77 * a[0] + 150 * a[1] + 29 * a[2]) >> 8; /* Rec.601 weights /256 */
        out[0] = out[1] = out[2] = (uint8_t)(luma * 2 / 5);
    }
    out[3] = 255;
}

cpd_status cpdio_diff(const uint8_t *a, const uint8_t *b, int w, int h, const cpdio_diff_opts *o,
                      cpdio_diff_result *res, uint8_t *diff_rgba)
{
    if (!a || !b || !res)
        return cpd_error(CPD_ERR_INPUT, "diff: null image or result");
    if (rgba_bytes(w, h) == 0)
        return cpd_error(CPD_ERR_INPUT, "diff: bad size %dx%d", w, h);
    int tol = o ? o->channel_tol : 0;
    double frac = o ? o->max_frac : 0.0;
    if (tol < 0 || tol > 255)
        return cpd_error(CPD_ERR_INPUT, "diff: channel tolerance %d out of range 0..255", tol);
    if (!(frac >= 0.0 && frac <= 1.0))
        return cpd_error(CPD_ERR_INPUT, "diff: max fraction %g out of range 0..1", frac);

    long n = (long)w * (long)h, differing = 0;
    int max_d = 0;
    uint64_t sq_sum = 0; /* <= 4 * 255^2 per pixel: no overflow below 2^44 pixels */
    for (long i = 0; i < n; i++) {
        int d = pixel_max_diff(a + 4 * i, b + 4 * i, &sq_sum);
        int differs = d > tol;
        differing += differs;
        if (d > max_d)
            max_d = d;
        if (diff_rgba)
            diff_pixel(a + 4 * i, d, differs, diff_rgba + 4 * i);
    }
    /* PSNR over all four channels, MAX = 255 */
    double mse = (double)sq_sum / (4.0 * (double)n);
    /* allowed count with a relative guard, so that e.g. 0.29 * 100 (= 28.999...96
     * in binary) still allows 29 pixels */
    double allowed = floor(frac * (double)n * (1.0 + 1e-12));
    res->differing = differing;
    res->total = n;
    res->max_channel_diff = max_d;
    res->psnr_db = sq_sum == 0 ? INFINITY : 10.0 * log10(255.0 * 255.0 / mse);
    res->match = (double)differing <= allowed;
    return cpd_ok();
}

static void diff_usage(FILE *f)
{
    fprintf(f, "usage: curiepend diff A.png B.png [options]\n"
               "Compare the decoded pixels (RGBA8) of two PNG files, not their bytes.\n"
               "A pixel differs when any channel differs by more than the tolerance.\n"
               "Prints: differing_pixels=N (P%%) max_channel_diff=D psnr_db=X (\"inf\" when identical;\n"
               "PSNR over the R, G, B, A channels with MAX=255).\n"
               "\n"
               "options:\n"
               "  --out DIFF.png      write a diff image: matching pixels as dimmed gray of A,\n"
               "                      differing pixels bright red, brighter for larger differences\n"
               "  --tolerance N       channel tolerance 0..255 (default 0: exact)\n"
               "  --max-fraction F    pass when at most this fraction 0..1 of pixels differ (default 0)\n"
               "  --tolerant          same as --tolerance 2 --max-fraction 0.0001: fail only when more\n"
               "                      than 0.01%% of pixels differ by more than 2/255. Use it to compare\n"
               "                      frames rendered by another Mesa version or driver, whose\n"
               "                      rasterization and rounding may differ slightly\n"
               "  --help              this text\n"
               "\n"
               "exit status: 0 match, 1 differ, 2 error (unreadable file, not a PNG, sizes differ,\n"
               "bad option)\n");
}

/* the value of `--name V` or `--name=V`; advances *i past a separate value */
static const char *opt_value(int argc, char **argv, int *i, const char *name)
{
    size_t n = strlen(name);
    const char *arg = argv[*i];
    if (strncmp(arg, name, n) != 0)
        return NULL;
    if (arg[n] == '=')
        return arg + n + 1;
    if (arg[n] != '\0')
        return NULL;
    if (*i + 1 >= argc)
        return "";
    return argv[++*i];
}

typedef struct diff_args {
    const char *a, *b, *out;
    cpdio_diff_opts opts;
} diff_args;

/* returns 0 ok, 1 help printed, 2 error printed */
static int parse_diff_args(int argc, char **argv, diff_args *da)
{
    int npos = 0;
    for (int i = 1; i < argc; i++) {
        const char *arg = argv[i], *v;
        char *end;
        if (strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0) {
            diff_usage(stdout);
            return 1;
        } else if (strcmp(arg, "--tolerant") == 0) {
            da->opts.channel_tol = 2;
            da->opts.max_frac = 0.0001;
        } else if ((v = opt_value(argc, argv, &i, "--out"))) {
            if (!*v) {
                fprintf(stderr, "curiepend diff: --out needs a file name\n");
                return 2;
            }
            da->out = v;
        } else if ((v = opt_value(argc, argv, &i, "--tolerance"))) {
            errno = 0;
            long t = strtol(v, &end, 10);
            if (!*v || *end || errno || t < 0 || t > 255) {
                fprintf(stderr, "curiepend diff: --tolerance '%s': want an integer 0..255\n", v);
                return 2;
            }
            da->opts.channel_tol = (int)t;
        } else if ((v = opt_value(argc, argv, &i, "--max-fraction"))) {
            errno = 0;
            double f = strtod(v, &end);
            if (!*v || *end || errno || !(f >= 0.0 && f <= 1.0)) {
                fprintf(stderr, "curiepend diff: --max-fraction '%s': want a number 0..1\n", v);
                return 2;
            }
            da->opts.max_frac = f;
        } else if (arg[0] == '-' && arg[1] != '\0') {
            fprintf(stderr, "curiepend diff: unknown option '%s' (see curiepend diff --help)\n", arg);
            return 2;
        } else if (npos < 2) {
            if (npos++ == 0)
                da->a = arg;
            else
                da->b = arg;
        } else {
            fprintf(stderr, "curiepend diff: unexpected argument '%s' (want two PNG files)\n", arg);
            return 2;
        }
    }
    if (npos != 2) {
        fprintf(stderr, "curiepend diff: want two PNG files (see curiepend diff --help)\n");
        return 2;
    }
    return 0;
}

/* compare the loaded images, print the summary line, write --out; exit status */
static int diff_images(const diff_args *da, const uint8_t *a, const uint8_t *b, int w, int h)
{
    uint8_t *img = NULL;
    if (da->out && !(img = malloc(rgba_bytes(w, h)))) {
        fprintf(stderr, "curiepend diff: out of memory\n");
        return 2;
    }
    cpdio_diff_result r;
    cpd_status st = cpdio_diff(a, b, w, h, &da->opts, &r, img);
    if (st.code == CPD_OK && img)
        st = cpdio_png_write(da->out, img, w, h, NULL);
    free(img);
    if (st.code) {
        fprintf(stderr, "curiepend diff: %s\n", st.msg);
        return 2;
    }
    char psnr[32];
    if (isinf(r.psnr_db))
        snprintf(psnr, sizeof psnr, "inf");
    else
        snprintf(psnr, sizeof psnr, "%.2f", r.psnr_db);
    printf("differing_pixels=%ld (%.4f%%) max_channel_diff=%d psnr_db=%s result=%s\n", r.differing,
           100.0 * (double)r.differing / (double)r.total, r.max_channel_diff, psnr,
           r.match ? "match" : "differ");
    return r.match ? 0 : 1;
}

int cpdio_diff_main(int argc, char **argv)
{
    diff_args da = { 0 };
    int rc = parse_diff_args(argc, argv, &da);
    if (rc)
        return rc == 1 ? 0 : 2;

    uint8_t *a = NULL, *b = NULL;
    int wa, ha, wb, hb;
    cpd_status st = cpdio_png_read(da.a, &a, &wa, &ha);
    if (st.code == CPD_OK)
        st = cpdio_png_read(da.b, &b, &wb, &hb);
    if (st.code) {
        fprintf(stderr, "curiepend diff: %s\n", st.msg);
        rc = 2;
    } else if (wa != wb || ha != hb) {
        fprintf(stderr, "curiepend diff: sizes differ: '%s' is %dx%d, '%s' is %dx%d\n", da.a, wa, ha, da.b,
                wb, hb);
        rc = 2;
    } else {
        rc = diff_images(&da, a, b, wa, ha);
    }
    free(a);
    free(b);
    return rc;
}
