/* PNG bytes with libdeflate (png_deflate.h). The chunk layout is the PNG
 * specification's (ISO/IEC 15948, sections 5.2-5.4, 11.2): length (big-endian), type,
 * data, CRC-32 of type and data. Nothing here prints. */
#include "png_deflate.h"

#include <libdeflate.h>
#include <stdlib.h>
#include <string.h>

static const uint8_t png_signature[8] = { 137, 80, 78, 71, 13, 10, 26, 10 };
static const char software_text[] = "Software\0curiepend"; /* keyword, NUL, text: 18 bytes */
#define SOFTWARE_TEXT_BYTES (sizeof software_text - 1)

static uint8_t *put_be32(uint8_t *d, uint32_t v)
{
    d[0] = (uint8_t)(v >> 24), d[1] = (uint8_t)(v >> 16), d[2] = (uint8_t)(v >> 8), d[3] = (uint8_t)v;
    return d + 4;
}

/* one chunk at d; returns the byte after it */
static uint8_t *put_chunk(uint8_t *d, const char type[4], const uint8_t *data, size_t n)
{
    d = put_be32(d, (uint32_t)n);
    memcpy(d, type, 4);
    if (n)
        memcpy(d + 4, data, n);
    const uint32_t crc = libdeflate_crc32(0, d, 4 + n);
    return put_be32(d + 4 + n, crc);
}

/* The scanlines of filter type 0 (NONE): a zero byte, then the row's RGB bytes. Four
 * pixels at a time are one 16-byte load, one byte shuffle that drops their alphas and
 * one 16-byte store at a stride of 12 (its last 4 bytes overwritten by the next store,
 * the row's last ones by the next row's filter byte and first pixel, or landing in the
 * buffer's spare bytes: the RGBA buffer is larger by h * w); the row's last w % 4
 * pixels are copied as 4 bytes at a stride of 3. Returns the AND of every alpha. The
 * SSSE3 clone has the shuffle in one instruction (pshufb); the 4-byte copies alone
 * (other compilers) took 7.7 instructions per pixel, a sixth of the PNG's encoding. */
#if defined(__GNUC__) && !defined(__clang__)
#if defined(__x86_64__)
#define ROWS_RGB_CLONES __attribute__((target_clones("ssse3", "default")))
#else
#define ROWS_RGB_CLONES
#endif
typedef uint8_t v16u8 __attribute__((vector_size(16)));

ROWS_RGB_CLONES static unsigned rows_rgb(const uint8_t *rgba, int w, int h, uint8_t *raw)
{
    const size_t stride = 1 + 3 * (size_t)w;
    const v16u8 drop_alpha = { 0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, 3, 7, 11, 15 };
    v16u8 all = { 0 };
    all = ~all;
    unsigned acc = 255;
    for (int y = 0; y < h; y++) {
        const uint8_t *s = rgba + (size_t)y * (size_t)w * 4;
        uint8_t *d = raw + (size_t)y * stride;
        d[0] = 0;
        int x = 0;
        for (; x + 4 <= w; x += 4) {
            v16u8 v;
            memcpy(&v, s + 4 * (size_t)x, 16);
            all &= v;
            const v16u8 rgb = __builtin_shuffle(v, drop_alpha);
            memcpy(d + 1 + 3 * (size_t)x, &rgb, 16);
        }
        for (; x < w; x++) {
            memcpy(d + 1 + 3 * (size_t)x, s + 4 * (size_t)x, 4);
            acc &= s[4 * (size_t)x + 3];
        }
    }
    return acc & all[3] & all[7] & all[11] & all[15];
}
#else
static unsigned rows_rgb(const uint8_t *rgba, int w, int h, uint8_t *raw)
{
    const size_t stride = 1 + 3 * (size_t)w;
    unsigned acc = 255;
    for (int y = 0; y < h; y++) {
        const uint8_t *s = rgba + (size_t)y * (size_t)w * 4;
        uint8_t *d = raw + (size_t)y * stride;
        d[0] = 0;
        for (int x = 0; x < w; x++) {
            memcpy(d + 1 + 3 * (size_t)x, s + 4 * (size_t)x, 4);
            acc &= s[4 * (size_t)x + 3];
        }
    }
    return acc;
}
#endif

static void rows_rgba(const uint8_t *rgba, int w, int h, uint8_t *raw)
{
    const size_t row = 4 * (size_t)w;
    for (int y = 0; y < h; y++) {
        uint8_t *d = raw + (size_t)y * (row + 1);
        d[0] = 0;
        memcpy(d + 1, rgba + (size_t)y * row, row);
    }
}

/* the file around a zlib stream z (n bytes) */
static uint8_t *assemble(int w, int h, int rgb, const uint8_t *z, size_t n, size_t *len)
{
    const size_t nidat =
        n == 0 ? 1 : (n + CPDIO_PNG_DEFLATE_IDAT_MAX_BYTES - 1) / CPDIO_PNG_DEFLATE_IDAT_MAX_BYTES;
    const size_t total = sizeof png_signature + (12 + 13) + (12 + SOFTWARE_TEXT_BYTES) + 12 * nidat + n + 12;
    uint8_t *png = malloc(total);
    if (!png)
        return NULL;
    uint8_t ihdr[13];
    put_be32(ihdr, (uint32_t)w);
    put_be32(ihdr + 4, (uint32_t)h);
    ihdr[8] = 8;                        /* bit depth */
    ihdr[9] = rgb ? 2 : 6;              /* colour type: truecolour, or truecolour with alpha */
    ihdr[10] = ihdr[11] = ihdr[12] = 0; /* deflate, adaptive filtering method, no interlace */
    memcpy(png, png_signature, sizeof png_signature);
    uint8_t *d = put_chunk(png + sizeof png_signature, "IHDR", ihdr, sizeof ihdr);
    d = put_chunk(d, "tEXt", (const uint8_t *)software_text, SOFTWARE_TEXT_BYTES);
    for (size_t off = 0, k = 0; k < nidat; k++) {
        const size_t m =
            n - off < CPDIO_PNG_DEFLATE_IDAT_MAX_BYTES ? n - off : CPDIO_PNG_DEFLATE_IDAT_MAX_BYTES;
        d = put_chunk(d, "IDAT", z + off, m);
        off += m;
    }
    d = put_chunk(d, "IEND", NULL, 0);
    *len = (size_t)(d - png);
    return png;
}

cpd_status cpdio_png_deflate_encode(const uint8_t *rgba, int w, int h, int level, uint8_t **png, size_t *len)
{
    *png = NULL;
    *len = 0;
    if (level < 0 || level > 9)
        return cpd_error(CPD_ERR_INPUT, "png (libdeflate): level %d out of range 0..9", level);
    /* the RGB rows, with spare bytes for rows_rgb's last stores (RGBA needs all of them) */
    const size_t raw_rgba = (size_t)h * (1 + 4 * (size_t)w);
    uint8_t *raw = malloc(raw_rgba);
    struct libdeflate_compressor *c = libdeflate_alloc_compressor(level);
    uint8_t *z = NULL;
    cpd_status st = cpd_ok();
    if (!raw || !c) {
        st = cpd_error(CPD_ERR_RUNTIME, "png (libdeflate) %dx%d: out of memory", w, h);
        goto out;
    }
    /* an opaque image is stored as RGB, as the libpng path does (png_write.c) */
    const int rgb = rows_rgb(rgba, w, h, raw) == 255;
    if (!rgb)
        rows_rgba(rgba, w, h, raw);
    const size_t nraw = rgb ? (size_t)h * (1 + 3 * (size_t)w) : raw_rgba;
    const size_t bound = libdeflate_zlib_compress_bound(c, nraw);
    if (!(z = malloc(bound))) {
        st = cpd_error(CPD_ERR_RUNTIME, "png (libdeflate) %dx%d: out of memory", w, h);
        goto out;
    }
    const size_t n = libdeflate_zlib_compress(c, raw, nraw, z, bound);
    if (n == 0) { /* cannot happen with the bound's buffer */
        st = cpd_error(CPD_ERR_RUNTIME, "png (libdeflate) %dx%d: compressed data exceed the bound", w, h);
        goto out;
    }
    if (!(*png = assemble(w, h, rgb, z, n, len)))
        st = cpd_error(CPD_ERR_RUNTIME, "png (libdeflate) %dx%d: out of memory", w, h);
out:
    free(z);
    free(raw);
    libdeflate_free_compressor(c);
    return st;
}
