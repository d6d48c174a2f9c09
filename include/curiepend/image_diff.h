/* Decoded-pixel comparison of RGBA8 images (never file bytes): the engine behind
 * `curiepend diff` and the golden-image tests. */
#ifndef CURIEPEND_IMAGE_DIFF_H
#define CURIEPEND_IMAGE_DIFF_H

#include <stdint.h>

#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cpdio_diff_opts {
    int channel_tol; /* a pixel differs when any channel differs by more than this (0 = exact) */
    double max_frac; /* fail when more than this fraction of pixels differ (0 = none may) */
    int shift_px;    /* 0, or 1: forgive edges moved by up to one pixel (VTK's regression test):
                        a pixel differs only when its value in either image is not found, within
                        the tolerance, among the 3x3 neighbours of that pixel in the other image */
} cpdio_diff_opts;

/* --tolerant: more than 0.01 % of pixels differing by more than 2/255 fails; for frames
 * rendered by another Mesa version or driver */
#define CPDIO_DIFF_TOLERANT_CHANNEL 2
#define CPDIO_DIFF_TOLERANT_FRACTION 0.0001

typedef struct cpdio_diff_result {
    long differing; /* pixels with a channel difference > channel_tol (after the shift allowance) */
    long total;
    int max_channel_diff; /* 0..255 (after the shift allowance) */
    double psnr_db;       /* of the unshifted images, R G B A, MAX = 255; INFINITY when identical */
    int match;            /* 1 within tolerance */
} cpdio_diff_result;

/* Compare a and b (w*h RGBA8 each); diff_rgba (optional, w*h*4) gets the diff image:
 * matching pixels a dimmed gray of a, differing ones red, brighter for larger
 * differences. */
cpd_status cpdio_diff(const uint8_t *a, const uint8_t *b, int w, int h, const cpdio_diff_opts *o,
                      cpdio_diff_result *res, uint8_t *diff_rgba);

/* Compare a rendered image with a reference PNG (the golden tests): reads ref_path
 * (default pixel cap), fails with CPD_ERR_INPUT naming both sizes when they differ,
 * then as cpdio_diff. */
cpd_status cpdio_diff_with_png(const char *ref_path, const uint8_t *rgba, int w, int h,
                               const cpdio_diff_opts *o, cpdio_diff_result *res, uint8_t *diff_rgba);

#ifdef __cplusplus
}
#endif
#endif
