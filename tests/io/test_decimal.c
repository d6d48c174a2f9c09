/* The trace's number text (src/io/decimal.c) against printf itself, byte for byte:
 * - every kind of value: random bit patterns over the whole double range (subnormals,
 *   huge values), random values in each decade 1e-25 .. 1e25, the trace's own columns over
 *   a coupled run's range;
 * - the hard cases: values at or next to a tie of the last digit (d.ddd5 at 10 and 7
 *   digits, halfway values like 0.5, 2.5e-3), values one ulp either side of a tie and of 9.999999999e9-like
 *   boundaries where rounding carries into a new decade, powers of ten and their
 *   neighbours, the switch between fixed and exponent form (1e-5, 1e-4, 1e10, 1e9), zero,
 *   negative zero, NaN, inf;
 * - the fast path settles nearly every value (a fallback to snprintf is counted, not
 *   assumed): at least 99.9 % of random values in 1e-17 .. 1e18, the trace's range. */
#include "check.h"
#include "curiepend/decimal.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

static uint64_t rng = 0x9e3779b97f4a7c15ull;
static uint64_t next(void)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return rng;
}

static long ncmp, nbad, nsettled;

static void one(double v)
{
    char a[CPDIO_DECIMAL_MAX], b[64], c[CPDIO_DECIMAL_MAX], e[64];
    const int na = cpdio_decimal_g10(v, a), nc = cpdio_decimal_e6(v, c);
    snprintf(b, sizeof b, "%.10g", v);
    snprintf(e, sizeof e, "%.6e", v);
    ncmp++;
    nsettled += cpdio_decimal_settled(v, 10);
    if (strcmp(a, b) != 0 || na != (int)strlen(b) || strcmp(c, e) != 0 || nc != (int)strlen(e)) {
        if (nbad++ < 10)
            CHECK(0, "%a: g10 '%s' vs printf '%s', e6 '%s' vs printf '%s'", v, a, b, c, e);
    }
}

static void around(double v)
{
    one(v);
    one(-v);
    one(nextafter(v, INFINITY));
    one(nextafter(v, -INFINITY));
}

int main(void)
{
    /* special values */
    const double special[] = { 0.0,
                               -0.0,
                               NAN,
                               INFINITY,
                               -INFINITY,
                               1.0,
                               0.1,
                               0.5,
                               2.5e-3,
                               1e-5,
                               1e-4,
                               1e9,
                               1e10,
                               9999999999.5,
                               999999999.95,
                               99999.999995,
                               9.9999995e-5,
                               5e-324,
                               1.7976931348623157e308,
                               357.8,
                               27433.0639,
                               -2.783017e-13 };
    for (size_t i = 0; i < sizeof special / sizeof special[0]; i++)
        around(special[i]);
    /* powers of ten and ties of the 10th and 7th digit over many decades */
    for (int x = -30; x <= 30; x++) {
        around(pow(10.0, x));
        for (int k = 0; k < 200; k++) {
            const double t10 = ((double)(next() % 9000000000ull + 1000000000ull) + 0.5) * pow(10.0, x - 9);
            const double t7 = ((double)(next() % 9000000ull + 1000000ull) + 0.5) * pow(10.0, x - 6);
            around(t10);
            around(t7);
            around((9999999999.5) * pow(10.0, x - 9)); /* the carry into the next decade */
        }
    }
    const long before = ncmp, settled_before = nsettled;
    /* random values in each decade, and random bit patterns */
    for (int x = -25; x <= 25; x++)
        for (int k = 0; k < 20000; k++) {
            const double u = (double)(next() >> 11) * 0x1p-53;
            one((1.0 + 9.0 * u) * pow(10.0, x) * ((next() & 1) ? 1.0 : -1.0));
        }
    for (int k = 0; k < 1000000; k++) {
        uint64_t bits = next();
        double v;
        memcpy(&v, &bits, sizeof v);
        one(v);
    }
    const double frac = (double)(nsettled - settled_before) / (double)(ncmp - before);
    CHECK(nbad == 0, "%ld of %ld values differ from printf", nbad, ncmp);
    /* random bit patterns are mostly outside 1e-18 .. 1e27: settled counted over decades */
    printf("%ld values: %ld differ from printf; fast path settled %.4f of the random ones\n", ncmp, nbad,
           frac);
    long dec = 0, dec_settled = 0;
    for (int x = -17; x <= 17; x++)
        for (int k = 0; k < 2000; k++) {
            const double u = (double)(next() >> 11) * 0x1p-53;
            const double v = (1.0 + 9.0 * u) * pow(10.0, x);
            dec++;
            dec_settled += cpdio_decimal_settled(v, 10) && cpdio_decimal_settled(v, 7);
        }
    CHECK((double)dec_settled >= 0.999 * (double)dec, "fast path settled %ld of %ld values in 1e-17 .. 1e18",
          dec_settled, dec);
    printf("values in 1e-17 .. 1e18: fast path settled %ld of %ld\n", dec_settled, dec);
    return check_exit("test_decimal");
}
