/* PNG reading with libpng (curiepend/png_read.h). The size is taken from the IHDR
 * chunk and checked against the pixel cap before libpng sees the file, so neither a
 * header-only file nor a compressed bomb can make us allocate more than the cap.
 * Nothing here prints. */
#include "curiepend/png_read.h"

#include <errno.h>
#include <limits.h>
#include <setjmp.h>
#include <stdlib.h>
#include <string.h>

#include "png_ctx.h"

static void read_cb(png_structp png, png_bytep data, size_t n)
{
    cpdio_png_ctx *c = (cpdio_png_ctx *)png_get_io_ptr(png);
    if (fread(data, 1, n, c->fp) != n) {
        if (ferror(c->fp)) {
            c->io_errno = errno ? errno : EIO;
            png_error(png, "read failed");
        }
        png_error(png, "unexpected end of file (truncated PNG)");
    }
}

static uint32_t be32(const unsigned char *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | (uint32_t)p[3];
}

/* Signature + IHDR (8 + 8 + 13 bytes) from fp's start; leaves fp after the signature.
 * PNG allows 1..2^31-1 per side. */
static cpd_status read_header(FILE *fp, const char *path, uint32_t *w, uint32_t *h)
{
    unsigned char b[8 + 8 + 13];
    size_t got = fread(b, 1, sizeof b, fp);
    if (got < 8 || png_sig_cmp(b, 0, 8) != 0) {
        if (ferror(fp))
            return cpd_error(CPD_ERR_RUNTIME, "reading PNG '%s': read error: %s", path, strerror(errno));
        return cpd_error(CPD_ERR_INPUT, "reading PNG '%s': not a PNG file (bad signature)", path);
    }
    if (got < sizeof b)
        return cpd_error(CPD_ERR_INPUT,
                         "reading PNG '%s': unexpected end of file in the header (truncated PNG)", path);
    if (be32(b + 8) != 13 || memcmp(b + 12, "IHDR", 4) != 0)
        return cpd_error(CPD_ERR_INPUT, "reading PNG '%s': the first chunk is not a 13-byte IHDR", path);
    *w = be32(b + 16);
    *h = be32(b + 20);
    if (*w == 0 || *h == 0 || *w > 0x7fffffffu || *h > 0x7fffffffu)
        return cpd_error(CPD_ERR_INPUT, "reading PNG '%s': bad image size %lux%lu in IHDR", path,
                         (unsigned long)*w, (unsigned long)*h);
    if (fseek(fp, 8, SEEK_SET) != 0)
        return cpd_error(CPD_ERR_RUNTIME, "reading PNG '%s': seek failed", path);
    return cpd_ok();
}

/* Walk the chunk headers from offset 8 to IEND without reading their data: a chunk
 * that declares more bytes than the file holds is a truncated PNG, refused before
 * libpng allocates its declared length (tests/fuzz/fuzz_png found an 83-byte file whose
 * tEXt length made libpng ask for 1.38 GB, and then a 57-byte one whose last chunk has
 * its 8-byte header but not its 4-byte CRC: every header the file holds is checked).
 * Leaves fp after the signature. */
static cpd_status check_chunks(FILE *fp, const char *path)
{
    if (fseek(fp, 0, SEEK_END) != 0)
        return cpd_error(CPD_ERR_RUNTIME, "reading PNG '%s': seek failed: %s", path, strerror(errno));
    const long size = ftell(fp);
    long pos = 8;
    while (size >= 0 && pos + 8 <= size) {
        unsigned char b[8];
        if (fseek(fp, pos, SEEK_SET) != 0 || fread(b, 1, 8, fp) != 8)
            return cpd_error(CPD_ERR_RUNTIME, "reading PNG '%s': read error", path);
        const uint32_t len = be32(b);
        if (len > 0x7fffffffu || (long)len > size - pos - 12)
            return cpd_error(CPD_ERR_INPUT,
                             "reading PNG '%s': chunk at byte %ld declares %lu bytes, the file holds %ld "
                             "after it (truncated PNG)",
                             path, pos, (unsigned long)len, size - pos - 12);
        if (memcmp(b + 4, "IEND", 4) == 0)
            break;
        pos += 12 + (long)len;
    }
    if (fseek(fp, 8, SEEK_SET) != 0)
        return cpd_error(CPD_ERR_RUNTIME, "reading PNG '%s': seek failed", path);
    return cpd_ok();
}

static cpd_status check_cap(const char *path, uint32_t w, uint32_t h, long long max_pixels)
{
    if (max_pixels <= 0)
        max_pixels = CPDIO_PNG_MAX_PIXELS_DEFAULT;
    const double px = (double)w * (double)h;
    if (px > (double)max_pixels || w > INT_MAX / 4 || (size_t)w > SIZE_MAX / 4 / h)
        return cpd_error(CPD_ERR_INPUT,
                         "reading PNG '%s': %lux%lu = %.0f pixels is more than the pixel limit %lld "
                         "(default %dx%d, the renderer's largest frame); refused before decoding",
                         path, (unsigned long)w, (unsigned long)h, px, max_pixels, CPDIO_PNG_MAX_SIDE_PX,
                         CPDIO_PNG_MAX_SIDE_PX);
    return cpd_ok();
}

static FILE *open_png(const char *path, cpd_status *st)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) {
        char et[128];
        *st = cpd_error(CPD_ERR_RUNTIME, "reading PNG '%s': %s", path,
                        cpdio_png_errno_text(errno, et, sizeof et));
    }
    return fp;
}

cpd_status cpdio_png_info(const char *path, int *w, int *h)
{
    if (!path || !w || !h)
        return cpd_error(CPD_ERR_INPUT, "png info: null argument");
    *w = *h = 0;
    cpd_status st = cpd_ok();
    FILE *fp = open_png(path, &st);
    if (!fp)
        return st;
    uint32_t uw, uh;
    st = read_header(fp, path, &uw, &uh);
    fclose(fp);
    if (st.code == CPD_OK) {
        *w = (int)uw;
        *h = (int)uh;
    }
    return st;
}

/* decode target, owned by the caller so it survives a longjmp */
typedef struct decode_buf {
    uint8_t **rgba;
    size_t *cap;
    png_bytep *rows;
} decode_buf;

/* Set the transforms that turn every colour type and depth into 8-bit RGBA: palette
 * and low-depth gray are expanded, tRNS becomes alpha, 16 bits are scaled (rounded,
 * not truncated) to 8, gray is copied to RGB, opaque images get alpha 255. */
static void set_rgba8_transforms(png_structp png, png_infop info)
{
    int ct = png_get_color_type(png, info);
    png_set_expand(png);
    png_set_scale_16(png);
    if (ct == PNG_COLOR_TYPE_GRAY || ct == PNG_COLOR_TYPE_GRAY_ALPHA)
        png_set_gray_to_rgb(png);
    if (!(ct & PNG_COLOR_MASK_ALPHA) && !png_get_valid(png, info, PNG_INFO_tRNS))
        png_set_add_alpha(png, 0xff, PNG_FILLER_AFTER);
    png_set_interlace_handling(png);
    png_read_update_info(png, info);
}

/* Decode c->fp (positioned after the signature) as a w x h RGBA8 image (w, h from the
 * already checked IHDR) into out. Returns 0 on success. */
static int decode_png(cpdio_png_ctx *c, uint32_t w, uint32_t h, decode_buf *out)
{
    png_structp png =
        png_create_read_struct(PNG_LIBPNG_VER_STRING, c, cpdio_png_ctx_on_error, cpdio_png_ctx_on_warning);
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
    if (png_get_image_width(png, info) != w || png_get_image_height(png, info) != h)
        png_error(png, "image size changed after the header check");
    set_rgba8_transforms(png, info);
    if (png_get_rowbytes(png, info) != (size_t)w * 4)
        png_error(png, "unexpected row size after RGBA transforms");
    const size_t nbytes = (size_t)w * h * 4;
    if (*out->cap < nbytes) {
        uint8_t *grown = realloc(*out->rgba, nbytes);
        if (!grown)
            png_error(png, "out of memory");
        *out->rgba = grown;
        *out->cap = nbytes;
    }
    out->rows = malloc((size_t)h * sizeof *out->rows);
    if (!out->rows)
        png_error(png, "out of memory");
    for (png_uint_32 y = 0; y < h; y++)
        out->rows[y] = *out->rgba + (size_t)y * w * 4;
    png_read_image(png, out->rows);
    /* reads through IEND, so a file cut after the pixel data is caught too */
    png_read_end(png, NULL);
    png_destroy_read_struct(&png, &info, NULL);
    return 0;
}

cpd_status cpdio_png_read_into(const char *path, long long max_pixels, uint8_t **rgba, size_t *cap, int *w,
                               int *h)
{
    if (!path || !rgba || !cap || !w || !h)
        return cpd_error(CPD_ERR_INPUT, "png read: null argument");
    *w = *h = 0;
    cpd_status st = cpd_ok();
    FILE *fp = open_png(path, &st);
    if (!fp)
        return st;
    uint32_t uw = 0, uh = 0;
    st = read_header(fp, path, &uw, &uh);
    if (st.code == CPD_OK)
        st = check_cap(path, uw, uh, max_pixels);
    if (st.code == CPD_OK)
        st = check_chunks(fp, path);
    if (st.code) {
        fclose(fp);
        return st;
    }
    cpdio_png_ctx c = { .fp = fp };
    decode_buf out = { .rgba = rgba, .cap = cap };
    int rc = decode_png(&c, uw, uh, &out);
    fclose(fp);
    free(out.rows);
    if (rc != 0) {
        char et[128];
        if (c.io_errno)
            return cpd_error(CPD_ERR_RUNTIME, "reading PNG '%s': %s", path,
                             cpdio_png_errno_text(c.io_errno, et, sizeof et));
        return cpd_error(CPD_ERR_INPUT, "reading PNG '%s': %s", path, c.msg);
    }
    *w = (int)uw;
    *h = (int)uh;
    return cpd_ok();
}

cpd_status cpdio_png_read(const char *path, uint8_t **rgba, int *w, int *h)
{
    if (!path || !rgba || !w || !h)
        return cpd_error(CPD_ERR_INPUT, "png read: null argument");
    *rgba = NULL;
    size_t cap = 0;
    cpd_status st = cpdio_png_read_into(path, 0, rgba, &cap, w, h);
    if (st.code) {
        free(*rgba);
        *rgba = NULL;
    }
    return st;
}
