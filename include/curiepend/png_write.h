/* PNG files written atomically (through curiepend/atomic_file.h: temporary name +
 * fsync + rename, so a crash or a full disk leaves the previous good file or the new
 * good file). The same pixels and options give the same bytes. */
#ifndef CURIEPEND_PNG_WRITE_H
#define CURIEPEND_PNG_WRITE_H

#include <stddef.h>
#include <stdint.h>

#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The encoder behind a file. Frames (filter NONE) go through libdeflate, whose level-1
 * deflate costs 0.68x the CPU of zlib's for 14-16 % smaller files on real frames
 * (README "Speed", `curiepend bench --png`); any other filter goes through libpng. */
enum {
    CPDIO_PNG_ENCODER_AUTO = 0,       /* libdeflate for filter NONE, else libpng */
    CPDIO_PNG_ENCODER_LIBPNG = 1,     /* libpng + zlib, for every filter */
    CPDIO_PNG_ENCODER_LIBDEFLATE = 2, /* libdeflate, filter NONE only */
};

/* zlib strategies for the libpng encoder: 1 + zlib's Z_* value; 0 leaves it to libpng
 * (Z_FILTERED with a filter, the default strategy without) */
enum {
    CPDIO_PNG_STRATEGY_LIBPNG = 0,
    CPDIO_PNG_STRATEGY_DEFAULT = 1,
    CPDIO_PNG_STRATEGY_FILTERED = 2,
    CPDIO_PNG_STRATEGY_HUFFMAN_ONLY = 3,
    CPDIO_PNG_STRATEGY_RLE = 4,
    CPDIO_PNG_STRATEGY_FIXED = 5,
};

typedef struct cpdio_png_opts {
    int level;  /* deflate level 0..9 (default 1 if negative): 0 stores, 1 is fastest */
    int filter; /* 0 = NONE (libdeflate), 1 = UP (the default of NULL opts), 2 = all (adaptive),
                   3 = SUB, 4 = PAETH */
} cpdio_png_opts;

/* Settings beyond level and filter, for the encoder comparison of `curiepend bench
 * --png`. Zero in a field means its default (docs/style.md habit 9); the fields after
 * `encoder` are libpng's (an error with CPDIO_PNG_ENCODER_LIBDEFLATE). */
typedef struct cpdio_png_tuning {
    int encoder;     /* CPDIO_PNG_ENCODER_* (0 = auto) */
    int strategy;    /* CPDIO_PNG_STRATEGY_* (0 = libpng's choice) */
    int window_bits; /* 0 = libpng's choice, else 8..15 */
    int mem_level;   /* 0 = libpng's (8), else 1..9 */
    int idat_bytes;  /* 0 = 64 KiB, else libpng's compression buffer (the IDAT size) 1024 .. 2^24 */
} cpdio_png_tuning;

/* Check the options (NULL = defaults) and resolve them: *out gets level and filter. */
cpd_status cpdio_png_opts_resolve(const cpdio_png_opts *o, cpdio_png_opts *out);

/* Write RGBA8 (top row first) to path atomically; o = NULL for the defaults. */
cpd_status cpdio_png_write(const char *path, const uint8_t *rgba, int w, int h, const cpdio_png_opts *o);

/* The two halves of cpdio_png_write, for encoders on several threads whose files
 * appear in order (curiepend/png_queue.h): the bytes it would write (malloc'ed into
 * *png, *len bytes; free them), and those bytes written to path atomically. */
cpd_status cpdio_png_encode(const uint8_t *rgba, int w, int h, const cpdio_png_opts *o, uint8_t **png,
                            size_t *len);
cpd_status cpdio_png_write_bytes(const char *path, const uint8_t *png, size_t len);

/* cpdio_png_encode with tuning (NULL = none, the same bytes as cpdio_png_encode). */
cpd_status cpdio_png_encode_tuned(const uint8_t *rgba, int w, int h, const cpdio_png_opts *o,
                                  const cpdio_png_tuning *t, uint8_t **png, size_t *len);

#ifdef __cplusplus
}
#endif
#endif
