/* libpng error plumbing shared by png_write.c and png_read.c (png_ctx.h). */
#include "png_ctx.h"

#include <stdint.h>
#include <string.h>

void cpdio_png_ctx_on_error(png_structp png, png_const_charp msg)
{
    cpdio_png_ctx *c = (cpdio_png_ctx *)png_get_error_ptr(png);
    snprintf(c->msg, sizeof c->msg, "%s", msg ? msg : "libpng error");
    png_longjmp(png, 1);
}

void cpdio_png_ctx_on_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

const char *cpdio_png_errno_text(int err, char *buf, size_t n)
{
    if (strerror_r(err, buf, n) != 0)
        snprintf(buf, n, "errno %d", err);
    return buf;
}

size_t cpdio_png_rgba_bytes(int w, int h)
{
    if (w <= 0 || h <= 0)
        return 0;
    if ((size_t)w > SIZE_MAX / 4 / (size_t)h)
        return 0;
    return (size_t)w * (size_t)h * 4;
}
