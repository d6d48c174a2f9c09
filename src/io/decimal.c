#include "curiepend/decimal.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

/* 10^k, exact in a 64-bit significand up to k = 27 (5^27 < 2^64) */
static const long double P10[28] = { 1e0L,  1e1L,  1e2L,  1e3L,  1e4L,  1e5L,  1e6L,  1e7L,  1e8L,  1e9L,
                                     1e10L, 1e11L, 1e12L, 1e13L, 1e14L, 1e15L, 1e16L, 1e17L, 1e18L, 1e19L,
                                     1e20L, 1e21L, 1e22L, 1e23L, 1e24L, 1e25L, 1e26L, 1e27L };

/* a > 0 rounded to n significant digits (n <= 17): *D in [10^(n-1), 10^n) and *X the
 * decimal exponent of its first digit, as printf's exact conversion gives them; 0 when the
 * product a 10^k (one rounding, relative error <= 2^-64: < 6e-10 at 10^10) lies within
 * 1e-6 of a tie, or k is outside the exact powers */
static int round_digits(double a, int n, unsigned long long *D, int *X)
{
    if (LDBL_MANT_DIG < 64 || !(a > 0.0) || !isfinite(a))
        return 0;
    int x = (int)floor(log10(a));
    for (int tries = 0; tries < 3; tries++) {
        const int k = n - 1 - x;
        if (k > 27 || k < -27)
            return 0;
        const long double s = k >= 0 ? (long double)a * P10[k] : (long double)a / P10[-k];
        if (s < P10[n - 1]) {
            x--;
            continue;
        }
        if (s >= P10[n]) {
            x++;
            continue;
        }
        const long double f = floorl(s), frac = s - f;
        if (fabsl(frac - 0.5L) < 1e-6L)
            return 0;
        unsigned long long d = (unsigned long long)f + (frac > 0.5L);
        if ((long double)d == P10[n]) { /* 9.99..95 up to the next power */
            d /= 10;
            x++;
        }
        *D = d;
        *X = x;
        return 1;
    }
    return 0;
}

int cpdio_decimal_settled(double v, int digits)
{
    unsigned long long D;
    int X;
    return v == 0.0 || round_digits(fabs(v), digits, &D, &X);
}

/* the n digits of D, most significant first */
static void digits_of(unsigned long long D, int n, char *d)
{
    for (int i = n - 1; i >= 0; i--) {
        d[i] = (char)('0' + (int)(D % 10));
        D /= 10;
    }
}

/* e+XX: the sign and at least two digits, as printf */
static int put_exponent(char *p, int X)
{
    int n = 0;
    p[n++] = 'e';
    p[n++] = X < 0 ? '-' : '+';
    const int ax = X < 0 ? -X : X;
    if (ax >= 100)
        p[n++] = (char)('0' + ax / 100);
    p[n++] = (char)('0' + ax / 10 % 10);
    p[n++] = (char)('0' + ax % 10);
    return n;
}

int cpdio_decimal_g10(double v, char *out)
{
    unsigned long long D;
    int X;
    if (v == 0.0 || !round_digits(fabs(v), 10, &D, &X))
        return snprintf(out, CPDIO_DECIMAL_MAX, "%.10g", v);
    char d[10];
    digits_of(D, 10, d);
    int last = 9; /* %g drops trailing zeros of the fraction */
    while (last > 0 && d[last] == '0')
        last--;
    int n = 0;
    if (v < 0.0)
        out[n++] = '-';
    if (X < -4 || X >= 10) { /* d.ddd e+XX */
        out[n++] = d[0];
        if (last > 0) {
            out[n++] = '.';
            for (int i = 1; i <= last; i++)
                out[n++] = d[i];
        }
        n += put_exponent(out + n, X);
    } else if (X >= 0) { /* ddd.ddd */
        for (int i = 0; i <= X; i++)
            out[n++] = d[i];
        if (last > X) {
            out[n++] = '.';
            for (int i = X + 1; i <= last; i++)
                out[n++] = d[i];
        }
    } else { /* 0.000ddd */
        out[n++] = '0';
        out[n++] = '.';
        for (int i = 0; i < -X - 1; i++)
            out[n++] = '0';
        for (int i = 0; i <= last; i++)
            out[n++] = d[i];
    }
    out[n] = '\0';
    return n;
}

int cpdio_decimal_e6(double v, char *out)
{
    unsigned long long D;
    int X;
    if (v == 0.0 || !round_digits(fabs(v), 7, &D, &X))
        return snprintf(out, CPDIO_DECIMAL_MAX, "%.6e", v);
    char d[7];
    digits_of(D, 7, d);
    int n = 0;
    if (v < 0.0)
        out[n++] = '-';
    out[n++] = d[0];
    out[n++] = '.';
    for (int i = 1; i < 7; i++)
        out[n++] = d[i];
    n += put_exponent(out + n, X);
    out[n] = '\0';
    return n;
}
