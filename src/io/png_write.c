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

/* ---- compression settings: the one place they are chosen ------------------------ */
/* Level 1 + the UP filter: frames of a run are written at ~3x the speed of level 6
 * for ~10 % more bytes. The zlib strategy is left to libpng (Z_FILTERED when a
 * filter is used, the default strategy for NONE), which is part of the byte format
 * the reference frames were made with. */
#define PNG_DEFAULT_LEVEL 1
#define PNG_DEFAULT_FILTER 1
#define PNG_IDAT_BUFFER_BYTES ((size_t)1 << 16) /* fewer chunk headers and CRCs per frame */

static void apply_compression(png_structp png, int level, int filter)
{
    static const int filters[3] = { PNG_FILTER_NONE, PNG_FILTER_UP, PNG_ALL_FILTERS };
    png_set_compression_level(png, level);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, filters[filter]);
    png_set_compression_buffer_size(png, PNG_IDAT_BUFFER_BYTES);
}
/* ---------------------------------------------------------------------------------- */

cpd_status cpdio_png_opts_resolve(const cpdio_png_opts *o, cpdio_png_opts *out)
{
    out->level = PNG_DEFAULT_LEVEL;
    out->filter = PNG_DEFAULT_FILTER;
    if (!o)
        return cpd_ok();
    if (o->level > 9)
        return cpd_error(CPD_ERR_INPUT, "png: zlib level %d out of range 0..9", o->level);
    if (o->filter < 0 || o->filter > 2)
        return cpd_error(CPD_ERR_INPUT, "png: filter %d out of range (0 NONE, 1 UP, 2 all)", o->filter);
    out->level = o->level < 0 ? PNG_DEFAULT_LEVEL : o->level;
    out->filter = o->filter;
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
static int encode_png(cpdio_png_ctx *c, const uint8_t *rgba, int w, int h, const cpdio_png_opts *o)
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
    apply_compression(png, o->level, o->filter);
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

cpd_status cpdio_png_encode(const uint8_t *rgba, int w, int h, const cpdio_png_opts *o, uint8_t **png,
                            size_t *len)
{
    *png = NULL;
    *len = 0;
    if (!rgba)
        return cpd_error(CPD_ERR_INPUT, "png encode: null pixels");
    if (cpdio_png_rgba_bytes(w, h) == 0 || w > INT_MAX / 4)
        return cpd_error(CPD_ERR_INPUT, "png encode: bad size %dx%d", w, h);
    cpdio_png_opts opts;
    cpd_status st = cpdio_png_opts_resolve(o, &opts);
    if (st.code)
        return st;
    /* the same encoder into memory: the bytes are those cpdio_png_write puts in a file */
    char *buf = NULL;
    size_t n = 0;
    cpdio_png_ctx c = { .fp = open_memstream(&buf, &n) };
    if (!c.fp)
        return cpd_error(CPD_ERR_RUNTIME, "png encode: out of memory");
    const int bad = encode_png(&c, rgba, w, h, &opts) != 0;
    if (fclose(c.fp) != 0 || bad) {
        free(buf);
        return cpd_error(CPD_ERR_RUNTIME, "png encode %dx%d: %s", w, h, bad ? c.msg : "out of memory");
    }
    *png = (uint8_t *)buf;
    *len = n;
    return cpd_ok();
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
    cpdio_png_opts opts;
    cpd_status st = cpdio_png_opts_resolve(o, &opts);
    if (st.code)
        return st;

    cpdio_afile a;
    st = cpdio_afile_open(&a, path);
    if (st.code)
        return cpd_error(st.code, "writing PNG %s", st.msg);
    cpdio_png_ctx c = { .fp = a.f };
    if (encode_png(&c, rgba, w, h, &opts) != 0) {
        cpdio_afile_abort(&a);
        char et[128];
        if (c.io_errno)
            return cpd_error(CPD_ERR_RUNTIME, "writing PNG '%s': %s", path,
                             cpdio_png_errno_text(c.io_errno, et, sizeof et));
        return cpd_error(CPD_ERR_RUNTIME, "writing PNG '%s': libpng: %s", path, c.msg);
    }
    return commit_png(&a);
}
