/* Decoded-pixel comparison (curiepend/image_diff.h). Nothing here prints. */
#include "curiepend/image_diff.h"

#include <math.h>
#include <stdlib.h>

#include "curiepend/png_read.h"
#include "png_ctx.h"

/* largest absolute channel difference of one RGBA pixel */
static int pixel_max_diff(const uint8_t *a, const uint8_t *b)
{
    int m = 0;
    for (int c = 0; c < 4; c++) {
        int d = abs((int)a[c] - (int)b[c]);
        if (d > m)
            m = d;
    }
    return m;
}

static uint64_t pixel_sq_sum(const uint8_t *a, const uint8_t *b)
{
    uint64_t s = 0;
    for (int c = 0; c < 4; c++) {
        int d = (int)a[c] - (int)b[c];
        s += (uint64_t)(d * d);
    }
    return s;
}

/* smallest pixel_max_diff between p (a pixel of one image) and the 3x3 neighbours of
 * (x, y) in the other image `o` */
static int nearest_in_3x3(const uint8_t *p, const uint8_t *o, int w, int h, int x, int y)
{
    int best = 255;
    for (int yy = y > 0 ? y - 1 : 0; yy <= y + 1 && yy < h; yy++)
        for (int xx = x > 0 ? x - 1 : 0; xx <= x + 1 && xx < w; xx++) {
            int d = pixel_max_diff(p, o + 4 * ((long)yy * w + xx));
            if (d < best)
                best = d;
        }
    return best;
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

static cpd_status check_opts(int w, int h, const cpdio_diff_opts *o)
{
    if (cpdio_png_rgba_bytes(w, h) == 0)
        return cpd_error(CPD_ERR_INPUT, "diff: bad size %dx%d", w, h);
    if (!o)
        return cpd_ok();
    if (o->channel_tol < 0 || o->channel_tol > 255)
        return cpd_error(CPD_ERR_INPUT, "diff: channel tolerance %d out of range 0..255", o->channel_tol);
    if (!(o->max_frac >= 0.0 && o->max_frac <= 1.0))
        return cpd_error(CPD_ERR_INPUT, "diff: max fraction %g out of range 0..1", o->max_frac);
    if (o->shift_px < 0 || o->shift_px > 1)
        return cpd_error(CPD_ERR_INPUT, "diff: shift %d px out of range 0..1", o->shift_px);
    return cpd_ok();
}

cpd_status cpdio_diff(const uint8_t *a, const uint8_t *b, int w, int h, const cpdio_diff_opts *o,
                      cpdio_diff_result *res, uint8_t *diff_rgba)
{
    if (!a || !b || !res)
        return cpd_error(CPD_ERR_INPUT, "diff: null image or result");
    cpd_status st = check_opts(w, h, o);
    if (st.code)
        return st;
    const int tol = o ? o->channel_tol : 0, shift = o ? o->shift_px : 0;
    const double frac = o ? o->max_frac : 0.0;

    long differing = 0;
    int max_d = 0;
    uint64_t sq_sum = 0; /* <= 4 * 255^2 per pixel: no overflow below 2^44 pixels */
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            const long i = (long)y * w + x;
            int d = pixel_max_diff(a + 4 * i, b + 4 * i);
            if (d > 0) {
                sq_sum += pixel_sq_sum(a + 4 * i, b + 4 * i);
                if (shift && d > tol) {
                    int da = nearest_in_3x3(a + 4 * i, b, w, h, x, y);
                    int db = nearest_in_3x3(b + 4 * i, a, w, h, x, y);
                    d = da > db ? da : db;
                }
            }
            const int differs = d > tol;
            differing += differs;
            if (d > max_d)
                max_d = d;
            if (diff_rgba)
                diff_pixel(a + 4 * i, d, differs, diff_rgba + 4 * i);
        }
    const long n = (long)w * (long)h;
    /* PSNR over all four channels, MAX = 255 */
    const double mse = (double)sq_sum / (4.0 * (double)n);
    /* allowed count with a relative guard, so that e.g. 0.29 * 100 (= 28.999...96
     * in binary) still allows 29 pixels */
    const double allowed = floor(frac * (double)n * (1.0 + 1e-12));
    res->differing = differing;
    res->total = n;
    res->max_channel_diff = max_d;
    res->psnr_db = sq_sum == 0 ? INFINITY : 10.0 * log10(255.0 * 255.0 / mse);
    res->match = (double)differing <= allowed;
    return cpd_ok();
}

cpd_status cpdio_diff_with_png(const char *ref_path, const uint8_t *rgba, int w, int h,
                               const cpdio_diff_opts *o, cpdio_diff_result *res, uint8_t *diff_rgba)
{
    if (!ref_path || !rgba || !res)
        return cpd_error(CPD_ERR_INPUT, "diff: null reference path, image or result");
    uint8_t *ref = NULL;
    int rw, rh;
    cpd_status st = cpdio_png_read(ref_path, &ref, &rw, &rh);
    if (st.code)
        return st;
    if (rw != w || rh != h)
        st = cpd_error(CPD_ERR_INPUT, "diff: sizes differ: image %dx%d, reference '%s' %dx%d", w, h, ref_path,
                       rw, rh);
    else
        st = cpdio_diff(ref, rgba, w, h, o, res, diff_rgba);
    free(ref);
    return st;
}
