/* Nice ticks and tick labels (ticks.h). */
#include "curiepend/ticks.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define U_MINUS "\xE2\x88\x92"

double cpdio_tick_step(double span, int target)
{
    const double want = (double)(target > 0 ? target : 1);
    const double p = pow(10.0, floor(log10(span / want)));
    static const double mult[5] = { 1.0, 2.0, 5.0, 10.0, 20.0 };
    double best = p, best_err = INFINITY;
    for (int k = 0; k < 5; k++) {
        const double err = fabs(span / (mult[k] * p) - want);
        if (err <= best_err + 1e-9) {
            best = mult[k] * p;
            best_err = err;
        }
    }
    return best;
}

int cpdio_ticks(double lo, double hi, int target, double *ticks, int cap, double *step)
{
    if (!(hi > lo) || !isfinite(lo) || !isfinite(hi)) {
        *step = 0.0;
        return 0;
    }
    const double s = cpdio_tick_step(hi - lo, target);
    *step = s;
    int n = 0;
    /* k * s, not a running sum, so tick values do not drift */
    for (double k = ceil(lo / s - 1e-9); n < cap && k * s <= hi + 1e-9 * s; k += 1.0) {
        const double v = k * s;
        ticks[n++] = fabs(v) < 1e-9 * s ? 0.0 : v;
    }
    return n;
}

int cpdio_tick_decimals(double step)
{
    int dec = 0;
    while (dec < 12 &&
           fabs(step * pow(10.0, dec) - nearbyint(step * pow(10.0, dec))) > 1e-6 * step * pow(10.0, dec))
        dec++;
    return dec;
}

/* copy src to buf with every '-' as U+2212 */
static void real_minus(const char *src, char *buf, size_t cap)
{
    size_t o = 0;
    for (; *src && o + 4 < cap; src++) {
        if (*src == '-') {
            memcpy(buf + o, U_MINUS, 3);
            o += 3;
        } else {
            buf[o++] = *src;
        }
    }
    buf[o] = 0;
}

void cpdio_format_fixed(double v, int decimals, char *buf, size_t cap)
{
    char tmp[64];
    snprintf(tmp, sizeof tmp, "%.*f", decimals, v);
    int nonzero = 0;
    for (const char *p = tmp; *p; p++)
        if (*p >= '1' && *p <= '9')
            nonzero = 1;
    if (tmp[0] == '-' && !nonzero)
        memmove(tmp, tmp + 1, strlen(tmp));
    real_minus(tmp, buf, cap);
}

void cpdio_tick_label(double v, double step, char *buf, size_t cap)
{
    if (step >= 1e-4 && step < 1e6) {
        cpdio_format_fixed(v, cpdio_tick_decimals(step), buf, cap);
        return;
    }
    char tmp[64];
    int sig = 3;
    if (v != 0.0 && step > 0.0) {
        const int need = (int)floor(log10(fabs(v))) - (int)floor(log10(step)) + 1;
        sig = need > sig ? (need < 17 ? need : 17) : sig;
    }
    snprintf(tmp, sizeof tmp, "%.*g", sig, v);
    real_minus(tmp, buf, cap);
}
