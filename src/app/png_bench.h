/* The PNG encoder comparison of `curiepend bench --png` (README "Speed"): every
 * setting of curiepend/png_write.h worth comparing, timed on the frames the bench
 * draws (thread CPU per frame, the settings in a rotating order so a shared machine's
 * load falls on all alike), with their sizes, and checked to decode to the drawn
 * pixels. Prints figures; asserts nothing. */
#ifndef CPD_PNG_BENCH_H
#define CPD_PNG_BENCH_H

#include <stdint.h>

#include "curiepend/status.h"

typedef struct cpd_png_bench cpd_png_bench;

/* scratch files go in dir (it must exist); *out is the caller's (cpd_png_bench_destroy) */
cpd_status cpd_png_bench_create(const char *dir, cpd_png_bench **out);
/* time every setting on one frame (RGBA8, w x h); frames of one size in a row */
cpd_status cpd_png_bench_frame(cpd_png_bench *b, const uint8_t *rgba, int w, int h);
/* print the table for the frames given since the last print, and start again */
void cpd_png_bench_print(cpd_png_bench *b);
void cpd_png_bench_destroy(cpd_png_bench *b);

#endif
