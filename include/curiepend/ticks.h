/* "Nice" axis ticks and their labels, one rule for the CPU figures (plot.c) and the
 * renderer's colour bars and strip chart: steps of 1, 2 or 5 x 10^k giving the interval
 * count nearest the target; labels with exactly the decimals the step needs, so two
 * different ticks never read the same. GL-free, FreeType-free. */
#ifndef CURIEPEND_TICKS_H
#define CURIEPEND_TICKS_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The 1/2/5 x 10^k step whose interval count over `span` is nearest `target`
 * (ties: the larger step). span > 0. */
double cpdio_tick_step(double span, int target);

/* Tick values k * step in [lo, hi] (step = cpdio_tick_step(hi - lo, target)); returns
 * the count (at most cap; 0 when the range is empty or not finite) and the step. */
int cpdio_ticks(double lo, double hi, int target, double *ticks, int cap, double *step);

/* Decimals that print every multiple of step exactly (0 for steps >= 1; at most 12). */
int cpdio_tick_decimals(double step);

/* printf "%.*f" with a real minus sign (U+2212) and never "-0". */
void cpdio_format_fixed(double v, int decimals, char *buf, size_t cap);

/* The label of tick v on an axis of this step: fixed decimals for 1e-4 <= step < 1e6,
 * otherwise %g with the significant digits the step needs. Unique per tick. */
void cpdio_tick_label(double v, double step, char *buf, size_t cap);

#ifdef __cplusplus
}
#endif
#endif
