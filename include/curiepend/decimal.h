/* Decimal text of doubles for the trace (src/io/trace_csv.c): the bytes printf's "%.10g"
 * and "%.6e" give, several times faster. The digits come from one product in long double
 * (64-bit significand) rounded to the nearest; a value whose digits that product cannot
 * settle (within 1e-6 of a rounding tie, out of the exact powers of ten, NaN, inf, or a
 * long double without 64 bits) is handed to snprintf, so the text is always printf's.
 * tests/io/test_decimal.c compares both on millions of values. */
#ifndef CURIEPEND_DECIMAL_H
#define CURIEPEND_DECIMAL_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Longest text of either function, terminating zero included. */
#define CPDIO_DECIMAL_MAX 32

/* v as snprintf(out, CPDIO_DECIMAL_MAX, "%.10g", v) writes it; returns its length. */
int cpdio_decimal_g10(double v, char *out);
/* v as "%.6e"; returns its length. */
int cpdio_decimal_e6(double v, char *out);
/* 1 when the fast path settles v's first `digits` significant digits (10 for g10, 7 for
 * e6), 0 when v goes to snprintf (for the test's statistics). */
int cpdio_decimal_settled(double v, int digits);

#ifdef __cplusplus
}
#endif
#endif
