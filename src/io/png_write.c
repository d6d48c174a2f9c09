/* PNG writing with libpng (curiepend/png_write.h) through the one atomic writer,
 * atomic_file.c. Nothing here prints. */
#include "curiepend/png_write.h"

#include "curiepend/fault.h"

#include <errno.h>
#include <limits.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "curiepend/atomic_file.h"
#include "png_ctx.h"
#include "png_deflate.h"

/* ---- compression settings: the one place they are chosen ------------------------ */
/* NULL options: level 1 + the UP filter through libpng (plots and diff images).
 * Frames ask for filter NONE, which goes through libdeflate (png_deflate.c): on real
 * frames its level-1 deflate costs 0.68x zlib's level 1 for 14-16 % fewer bytes
 * (README "Speed", `curiepend bench --png`). The libpng path leaves the zlib strategy
 * to libpng (Z_FILTERED when a filter is used, the default strategy for NONE) unless
 * asked otherwise. */
#define PNG_DEFAULT_LEVEL 1
#define PNG_DEFAULT_FILTER 1
#define PNG_FILTER_CHOICES 5
#define PNG_IDAT_BUFFER_BYTES ((size_t)1 << 16) /* fewer chunk headers and CRCs per frame */
#define PNG_IDAT_BUFFER_MIN_BYTES 1024
#define PNG_IDAT_BUFFER_MAX_BYTES (1 << 24)

/* level, filter and tuning, checked, with the encoder chosen */
typedef struct png_setting {
    cpdio_png_opts o;
    cpdio_png_tuning t;
} png_setting;

static void apply_compression(png_structp png, const png_setting *s)
{
    static const int filters[PNG_FILTER_CHOICES] = { PNG_FILTER_NONE, PNG_FILTER_UP, PNG_ALL_FILTERS,
                                                     PNG_FILTER_SUB, PNG_FILTER_PAETH };
    png_set_compression_level(png, s->o.level);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, filters[s->o.filter]);
    png_set_compression_buffer_size(png, s->t.idat_bytes ? (size_t)s->t.idat_bytes : PNG_IDAT_BUFFER_BYTES);
    if (s->t.strategy)
        png_set_compression_strategy(png, s->t.strategy - 1); /* CPDIO_PNG_STRATEGY_* = 1 + Z_* */
    if (s->t.window_bits)
        png_set_compression_window_bits(png, s->t.window_bits);
    if (s->t.mem_level)
        png_set_compression_mem_level(png, s->t.mem_level);
}
/* ---------------------------------------------------------------------------------- */

cpd_status cpdio_png_opts_resolve(const cpdio_png_opts *o, cpdio_png_opts *out)
{
    out->level = PNG_DEFAULT_LEVEL;
    out->filter = PNG_DEFAULT_FILTER;
    if (!o)
        return cpd_ok();
    if (o->level > 9)
        return cpd_error(CPD_ERR_INPUT, "png: deflate level %d out of range 0..9", o->level);
    if (o->filter < 0 || o->filter >= PNG_FILTER_CHOICES)
        return cpd_error(CPD_ERR_INPUT, "png: filter %d out of range (0 NONE, 1 UP, 2 all, 3 SUB, 4 PAETH)",
                         o->filter);
    out->level = o->level < 0 ? PNG_DEFAULT_LEVEL : o->level;
    out->filter = o->filter;
    return cpd_ok();
}

/* the libpng-only fields, checked: 0 (default) or in range */
static cpd_status check_libpng_fields(const cpdio_png_tuning *t)
{
    if (t->strategy < 0 || t->strategy > CPDIO_PNG_STRATEGY_FIXED)
        return cpd_error(CPD_ERR_INPUT, "png: strategy %d out of range 0..%d", t->strategy,
                         CPDIO_PNG_STRATEGY_FIXED);
    if (t->window_bits && (t->window_bits < 8 || t->window_bits > 15))
        return cpd_error(CPD_ERR_INPUT, "png: window bits %d out of range (0 = default, 8..15)",
                         t->window_bits);
    if (t->mem_level < 0 || t->mem_level > 9)
        return cpd_error(CPD_ERR_INPUT, "png: mem level %d out of range (0 = default, 1..9)", t->mem_level);
    if (t->idat_bytes &&
        (t->idat_bytes < PNG_IDAT_BUFFER_MIN_BYTES || t->idat_bytes > PNG_IDAT_BUFFER_MAX_BYTES))
        return cpd_error(CPD_ERR_INPUT, "png: IDAT buffer %d bytes out of range (0 = default, %d..%d)",
                         t->idat_bytes, PNG_IDAT_BUFFER_MIN_BYTES, PNG_IDAT_BUFFER_MAX_BYTES);
    return cpd_ok();
}

/* Filter NONE goes to libdeflate unless a libpng setting is asked for: the frames'
 * path (README "Speed", "PNG"). */
static cpd_status resolve(const cpdio_png_opts *o, const cpdio_png_tuning *t, png_setting *s)
{
    const cpdio_png_tuning none = { 0 };
    s->t = t ? *t : none;
    cpd_status st = cpdio_png_opts_resolve(o, &s->o);
    if (st.code)
        return st;
    if (s->t.encoder < CPDIO_PNG_ENCODER_AUTO || s->t.encoder > CPDIO_PNG_ENCODER_LIBDEFLATE)
        return cpd_error(CPD_ERR_INPUT, "png: encoder %d out of range (0 auto, 1 libpng, 2 libdeflate)",
                         s->t.encoder);
    if ((st = check_libpng_fields(&s->t)).code)
        return st;
    const int libpng_fields = s->t.strategy || s->t.window_bits || s->t.mem_level || s->t.idat_bytes;
    if (s->t.encoder == CPDIO_PNG_ENCODER_LIBDEFLATE && (s->o.filter != 0 || libpng_fields))
        return cpd_error(CPD_ERR_INPUT, "png: the libdeflate encoder writes filter NONE (0) only, with no "
                                        "strategy, window bits, mem level or IDAT buffer (libpng settings)");
    if (s->t.encoder == CPDIO_PNG_ENCODER_AUTO)
        s->t.encoder =
            s->o.filter == 0 && !libpng_fields ? CPDIO_PNG_ENCODER_LIBDEFLATE : CPDIO_PNG_ENCODER_LIBPNG;
    return cpd_ok();
}

static void write_cb(png_structp png, png_bytep data, size_t n)
{
    cpdio_png_ctx *c = (cpdio_png_ctx *)png_get_io_ptr(png);
    if (fwrite(data, 1, n, c->fp) != n) {
        c->io_errno = errno ? errno : EIO;
        png_error(png, "write failed");
    }
}

/* the atomic writer flushes and fsyncs once, at commit */
static void flush_cb(png_structp png)
{
    (void)png;
}

/* 1 if every pixel's alpha is 255 */
static int all_opaque(const uint8_t *rgba, size_t npix)
{
    unsigned acc = 255;
    for (size_t i = 0; i < npix; i++)
        acc &= rgba[4 * i + 3];
    return acc == 255;
}

/* Encode into c->fp. Returns 0 on success. setjmp lives here, so the caller's
 * locals are never live across a longjmp. */
static int encode_png(cpdio_png_ctx *c, const uint8_t *rgba, int w, int h, const png_setting *o)
{
    png_structp png =
        png_create_write_struct(PNG_LIBPNG_VER_STRING, c, cpdio_png_ctx_on_error, cpdio_png_ctx_on_warning);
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
    png_set_write_fn(png, c, write_cb, flush_cb);
    apply_compression(png, o);
    /* an opaque image is stored as RGB (libpng strips the alpha byte of each pixel): a
     * quarter fewer bytes through the filter and zlib (a 1280 x 720 frame: 9.6 -> 8.1 ms
     * with UP, 16 % smaller); the reader adds alpha = 255 back (png_read.c), so the
     * decoded pixels are the same */
    const int opaque = all_opaque(rgba, (size_t)w * (size_t)h);
    png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, 8,
                 opaque ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_RGB_ALPHA, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_BASE, PNG_FILTER_TYPE_BASE);
    /* fixed text and no tIME chunk: the same pixels give the same bytes */
    char key[] = "Software", val[] = "curiepend";
    png_text text = { .compression = PNG_TEXT_COMPRESSION_NONE, .key = key, .text = val };
    png_set_text(png, info, &text, 1);
    png_write_info(png, info);
    if (opaque)
        png_set_filler(png, 0, PNG_FILLER_AFTER);
    for (int y = 0; y < h; y++)
        png_write_row(png, rgba + (size_t)y * (size_t)w * 4);
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return 0;
}

cpd_status cpdio_png_encode_tuned(const uint8_t *rgba, int w, int h, const cpdio_png_opts *o,
                                  const cpdio_png_tuning *t, uint8_t **png, size_t *len)
{
    *png = NULL;
    *len = 0;
    if (!rgba)
        return cpd_error(CPD_ERR_INPUT, "png encode: null pixels");
    if (cpdio_png_rgba_bytes(w, h) == 0 || w > INT_MAX / 4)
        return cpd_error(CPD_ERR_INPUT, "png encode: bad size %dx%d", w, h);
    png_setting s;
    cpd_status st = resolve(o, t, &s);
    if (st.code)
        return st;
    if (s.t.encoder == CPDIO_PNG_ENCODER_LIBDEFLATE)
        return cpdio_png_deflate_encode(rgba, w, h, s.o.level, png, len);
    /* the same encoder into memory: the bytes are those cpdio_png_write puts in a file */
    char *buf = NULL;
    size_t n = 0;
    cpdio_png_ctx c = { .fp = open_memstream(&buf, &n) };
    if (!c.fp)
        return cpd_error(CPD_ERR_RUNTIME, "png encode: out of memory");
    const int bad = encode_png(&c, rgba, w, h, &s) != 0;
    if (fclose(c.fp) != 0 || bad) {
        free(buf);
        return cpd_error(CPD_ERR_RUNTIME, "png encode %dx%d: %s", w, h, bad ? c.msg : "out of memory");
    }
    *png = (uint8_t *)buf;
    *len = n;
    return cpd_ok();
}

cpd_status cpdio_png_encode(const uint8_t *rgba, int w, int h, const cpdio_png_opts *o, uint8_t **png,
                            size_t *len)
{
    return cpdio_png_encode_tuned(rgba, w, h, o, NULL, png, len);
}

/* the temporary written: rename it into place (the frame is whole or absent) */
static cpd_status commit_png(cpdio_afile *a)
{
    cpdio_fault_point("frame_write"); /* tests: killed with the temporary written, not renamed */
    const cpd_status st = cpdio_afile_commit(a);
    return st.code ? cpd_error(st.code, "writing PNG %s", st.msg) : cpd_ok();
}

cpd_status cpdio_png_write_bytes(const char *path, const uint8_t *png, size_t len)
{
    if (!path || !*path || !png)
        return cpd_error(CPD_ERR_INPUT, "png write: null path or bytes");
    cpdio_afile a;
    cpd_status st = cpdio_afile_open(&a, path);
    if (st.code)
        return cpd_error(st.code, "writing PNG %s", st.msg);
    if (fwrite(png, 1, len, a.f) != len) {
        char et[128];
        const int e = errno ? errno : EIO;
        cpdio_afile_abort(&a);
        return cpd_error(CPD_ERR_RUNTIME, "writing PNG '%s': %s", path,
                         cpdio_png_errno_text(e, et, sizeof et));
    }
    return commit_png(&a);
}

cpd_status cpdio_png_write(const char *path, const uint8_t *rgba, int w, int h, const cpdio_png_opts *o)
{
    if (!path || !*path || !rgba)
        return cpd_error(CPD_ERR_INPUT, "png write: null path or pixels");
    if (cpdio_png_rgba_bytes(w, h) == 0 || w > INT_MAX / 4)
        return cpd_error(CPD_ERR_INPUT, "png write '%s': bad size %dx%d", path, w, h);
    png_setting s;
    cpd_status st = resolve(o, NULL, &s);
    if (st.code)
        return st;
    if (s.t.encoder == CPDIO_PNG_ENCODER_LIBDEFLATE) { /* whole-buffer: the bytes, then the file */
        uint8_t *png = NULL;
        size_t len = 0;
        st = cpdio_png_deflate_encode(rgba, w, h, s.o.level, &png, &len);
        st = st.code ? cpd_error(st.code, "writing PNG '%s': %s", path, st.msg)
                     : cpdio_png_write_bytes(path, png, len);
        free(png);
        return st;
    }
    cpdio_afile a;
    st = cpdio_afile_open(&a, path);
    if (st.code)
        return cpd_error(st.code, "writing PNG %s", st.msg);
    cpdio_png_ctx c = { .fp = a.f };
    if (encode_png(&c, rgba, w, h, &s) != 0) {
        cpdio_afile_abort(&a);
        char et[128];
        if (c.io_errno)
            return cpd_error(CPD_ERR_RUNTIME, "writing PNG '%s': %s", path,
                             cpdio_png_errno_text(c.io_errno, et, sizeof et));
        return cpd_error(CPD_ERR_RUNTIME, "writing PNG '%s': libpng: %s", path, c.msg);
    }
    return commit_png(&a);
}
