/* libpng plumbing shared by the PNG writer and reader (private to the io library).
 *
 * libpng reports errors by calling a handler that must not return; ours records the
 * message in a per-call context and longjmps back to the setjmp in the encode/decode
 * helper. Warnings (e.g. a bad ancillary CRC) are not fatal and print nothing. */
#ifndef CPDIO_PNG_CTX_H
#define CPDIO_PNG_CTX_H

#include <png.h>
#include <stddef.h>
#include <stdio.h>

/* libpng callback state for one encode or decode */
typedef struct cpdio_png_ctx {
    FILE *fp;
    int io_errno;  /* errno of a failed fwrite/fread, 0 otherwise */
    char msg[256]; /* libpng's (or our) error message */
} cpdio_png_ctx;

/* error and warning handlers for png_create_{read,write}_struct (error_ptr = ctx) */
void cpdio_png_ctx_on_error(png_structp png, png_const_charp msg);
void cpdio_png_ctx_on_warning(png_structp png, png_const_charp msg);

/* errno as text, thread-safe (the PNG queue and the diff workers run on threads) */
const char *cpdio_png_errno_text(int err, char *buf, size_t n);

/* w*h*4 as size_t, 0 when the size is not positive or does not fit */
size_t cpdio_png_rgba_bytes(int w, int h);

#endif
