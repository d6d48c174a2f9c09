/* Classification of a run's last window (classify.h; the method and why: docs/map.md
 * "Classification"). */
#include "curiepend/classify.h"

#include <math.h>
#include <stdlib.h>

#define DEG (M_PI / 180.0)

void cpd_classify_defaults(cpd_classify_settings *cs)
{
    cs->rest_deg = 0.05;
    cs->rest_span_frac = 0.25;
    cs->turn_frac = 0.02;
    cs->repeat_frac = 0.02;
    cs->max_pattern = 8;
    cs->capture_frac = 0.01;
    cs->decay_limit_frac = 0.25;
}

static int in_open_unit(double v)
{
    return v > 0.0 && v < 1.0;
}

cpd_status cpd_classify_check(const cpd_classify_settings *cs)
{
    if (!(cs->rest_deg > 0.0 && cs->rest_deg < 90.0))
        return cpd_error(CPD_ERR_INPUT, "classify rest_deg = %g: allowed (0, 90)", cs->rest_deg);
    if (!(cs->rest_span_frac > 0.0 && cs->rest_span_frac <= 1.0))
        return cpd_error(CPD_ERR_INPUT, "classify rest_span_frac = %g: allowed (0, 1]", cs->rest_span_frac);
    if (!in_open_unit(cs->turn_frac) || !in_open_unit(cs->repeat_frac) || !in_open_unit(cs->capture_frac) ||
        !in_open_unit(cs->decay_limit_frac))
        return cpd_error(CPD_ERR_INPUT,
                         "classify turn_frac, repeat_frac, capture_frac, decay_limit_frac = "
                         "%g, %g, %g, %g: each allowed (0, 1)",
                         cs->turn_frac, cs->repeat_frac, cs->capture_frac, cs->decay_limit_frac);
    if (cs->max_pattern < 1 || cs->max_pattern > CPD_CLASSIFY_MAX_PATTERN)
        return cpd_error(CPD_ERR_INPUT, "classify max_pattern = %d: allowed 1..%d", cs->max_pattern,
                         CPD_CLASSIFY_MAX_PATTERN);
    return cpd_ok();
}

const char *cpd_outcome_name(cpd_outcome o)
{
    switch (o) {
    case CPD_OUTCOME_SUSTAINED:
        return "sustained";
    case CPD_OUTCOME_CAPTURED:
        return "captured";
    case CPD_OUTCOME_RELEASED:
        return "released";
    default:
        return "irregular";
    }
}

/* a confirmed turning point, refined by the parabola through its sample and neighbours */
typedef struct turn {
    double t_s, theta_rad;
    long i;
    int is_max;
} turn;

static turn refine(const cpd_classify_input *in, long c, int is_max)
{
    turn tp = { in->t_s[c], in->theta_rad[c], c, is_max };
    if (c <= 0 || c >= in->n - 1)
        return tp;
    const double y0 = in->theta_rad[c - 1], y1 = in->theta_rad[c], y2 = in->theta_rad[c + 1];
    const double den = y0 - 2.0 * y1 + y2;
    if (den == 0.0)
        return tp;
    const double off = 0.5 * (y0 - y2) / den; /* in samples, within (-1/2, 1/2] at an extremum */
    if (fabs(off) > 1.0)
        return tp;
    tp.theta_rad = y1 - 0.25 * (y0 - y2) * off;
    tp.t_s = in->t_s[c] + off * 0.5 * (in->t_s[c + 1] - in->t_s[c - 1]);
    return tp;
}

/* Turning points with hysteresis delta: a maximum is confirmed once theta has fallen
 * delta below it (and a minimum likewise), so round-off and small wiggles never count
 * as swings. The window's edges are never turning points. Returns the count. */
static long find_turns(const cpd_classify_input *in, double delta, turn *out)
{
    const double *th = in->theta_rad;
    long lo = 0, hi = 0, cand = 0, nt = 0;
    int dir = 0;
    for (long i = 1; i < in->n; i++) {
        if (dir == 0) {
            if (th[i] > th[hi])
                hi = i;
            if (th[i] < th[lo])
                lo = i;
            if (th[i] - th[lo] >= delta)
                dir = 1, cand = i;
            else if (th[hi] - th[i] >= delta)
                dir = -1, cand = i;
        } else if (dir > 0) {
            if (th[i] >= th[cand])
                cand = i;
            else if (th[cand] - th[i] >= delta)
                out[nt++] = refine(in, cand, 1), dir = -1, cand = i;
        } else {
            if (th[i] <= th[cand])
                cand = i;
            else if (th[i] - th[cand] >= delta)
                out[nt++] = refine(in, cand, 0), dir = 1, cand = i;
        }
    }
    return nt;
}

/* every extreme of one kind agrees with the first of its phase within tol */
static int phases_agree(const turn *x, long nx, int p, double tol)
{
    for (long k = p; k < nx; k++)
        if (fabs(x[k].theta_rad - x[k % p].theta_rad) > tol)
            return 0;
    return 1;
}

/* the smallest pattern length p (swing maxima per period) that repeats, 0 if none */
static int find_pattern(const cpd_classify_settings *cs, const turn *mx, long nmx, const turn *mn, long nmn,
                        double range)
{
    const double tol = cs->repeat_frac * range;
    for (int p = 1; p <= cs->max_pattern; p++) {
        if (nmx < 2 * p + 1 || nmn < p + 1)
            break; /* fewer than two whole repetitions seen */
        if (!phases_agree(mx, nmx, p, tol) || !phases_agree(mn, nmn, p, tol))
            continue;
        double sum = 0.0;
        for (long k = 0; k + p < nmx; k++)
            sum += mx[k + p].t_s - mx[k].t_s;
        const double mean = sum / (double)(nmx - p);
        int ok = 1;
        for (long k = 0; ok && k + p < nmx; k++)
            ok = fabs(mx[k + p].t_s - mx[k].t_s - mean) <= cs->repeat_frac * mean;
        if (ok)
            return p;
    }
    return 0;
}

static void set_rest(const cpd_classify_settings *cs, const cpd_classify_input *in, long i0, double rest_rad,
                     cpd_classification *out)
{
    double tau = 0.0;
    if (in->tau_mag_Nm) {
        for (long i = i0; i < in->n; i++)
            tau += in->tau_mag_Nm[i];
        tau /= (double)(in->n - i0);
    }
    /* held by the magnet: its torque at rest is a visible part of gravity's scale */
    out->outcome = fabs(tau) >= cs->capture_frac * in->mgL_Nm ? CPD_OUTCOME_CAPTURED : CPD_OUTCOME_RELEASED;
    out->rest_deg = rest_rad / DEG;
}

/* a geometric decay of the swings towards rest: strictly shrinking swings whose Aitken
 * limit is small against the last one */
static int decaying(const cpd_classify_settings *cs, const turn *tp, long nt, double *ratio)
{
    if (nt < 5)
        return 0;
    double s[3];
    for (long j = 0; j + 1 < nt; j++) {
        const double sj = fabs(tp[j + 1].theta_rad - tp[j].theta_rad);
        if (j > 0 && !(sj < fabs(tp[j].theta_rad - tp[j - 1].theta_rad)))
            return 0;
    }
    for (int k = 0; k < 3; k++)
        s[k] = fabs(tp[nt - 3 + k].theta_rad - tp[nt - 4 + k].theta_rad);
    const double d2 = s[2] - 2.0 * s[1] + s[0];
    if (!(d2 > 0.0))
        return 0;
    const double limit = s[2] - (s[2] - s[1]) * (s[2] - s[1]) / d2;
    *ratio = s[2] / s[1];
    return limit < cs->decay_limit_frac * s[2];
}

static void window_range(const cpd_classify_input *in, long i0, double *lo, double *hi, double *mean)
{
    double a = INFINITY, b = -INFINITY, sum = 0.0;
    for (long i = i0; i < in->n; i++) {
        const double v = in->theta_rad[i];
        a = v < a ? v : a;
        b = v > b ? v : b;
        sum += v;
    }
    *lo = a, *hi = b, *mean = sum / (double)(in->n - i0);
}

static void classify_motion(const cpd_classify_settings *cs, const cpd_classify_input *in, turn *tp, turn *mx,
                            turn *mn, long i_rest, cpd_classification *out)
{
    const double range = (out->theta_max_deg - out->theta_min_deg) * DEG;
    const double delta = fmax(cs->turn_frac * range, 0.5 * cs->rest_deg * DEG);
    const long nt = find_turns(in, delta, tp);
    long nmx = 0, nmn = 0;
    for (long k = 0; k < nt; k++) {
        if (tp[k].is_max)
            mx[nmx++] = tp[k];
        else
            mn[nmn++] = tp[k];
    }
    out->n_turns = (int)nmx;
    const int p = find_pattern(cs, mx, nmx, mn, nmn, range);
    double ratio = NAN;
    if (p > 0) {
        const long ncyc = (nmx - 1) / p;
        out->outcome = CPD_OUTCOME_SUSTAINED;
        out->n_maxima = p;
        out->n_cycles = (int)ncyc;
        out->period_s = (mx[ncyc * p].t_s - mx[0].t_s) / (double)ncyc;
        out->cycle_i0 = mx[0].i;
        out->cycle_i1 = mx[ncyc * p].i;
    } else if (decaying(cs, tp, nt, &ratio)) {
        set_rest(cs, in, i_rest, 0.5 * (tp[nt - 1].theta_rad + tp[nt - 2].theta_rad), out);
        out->settling = 1;
        out->decay_ratio = ratio;
    } else {
        out->outcome = CPD_OUTCOME_IRREGULAR;
    }
}

cpd_status cpd_classify_window(const cpd_classify_settings *cs, const cpd_classify_input *in,
                               cpd_classification *out)
{
    cpd_status st = cpd_classify_check(cs);
    if (st.code)
        return st;
    if (in->n < 3)
        return cpd_error(CPD_ERR_INPUT, "classify: %ld samples in the window (at least 3)", in->n);
    *out = (cpd_classification){ .outcome = CPD_OUTCOME_IRREGULAR,
                                 .period_s = NAN,
                                 .rest_deg = NAN,
                                 .decay_ratio = NAN,
                                 .cycle_i0 = -1,
                                 .cycle_i1 = -1 };
    double lo, hi, mean;
    window_range(in, 0, &lo, &hi, &mean);
    out->theta_min_deg = lo / DEG;
    out->theta_max_deg = hi / DEG;
    out->amplitude_deg = 0.5 * (hi - lo) / DEG;
    /* the rest span: the last rest_span_frac of the window's duration */
    const double t_rest = in->t_s[in->n - 1] - cs->rest_span_frac * (in->t_s[in->n - 1] - in->t_s[0]);
    long i_rest = in->n - 1;
    while (i_rest > 0 && in->t_s[i_rest - 1] >= t_rest)
        i_rest--;
    window_range(in, i_rest, &lo, &hi, &mean);
    if (hi - lo <= cs->rest_deg * DEG) {
        out->amplitude_deg = 0.5 * (hi - lo) / DEG;
        set_rest(cs, in, i_rest, mean, out);
        return cpd_ok();
    }
    turn *buf = malloc(sizeof(turn) * (size_t)(2 * in->n + 2));
    if (!buf)
        return cpd_error(CPD_ERR_RUNTIME, "classify: out of memory for %ld samples", in->n);
    turn *tp = buf, *mx = buf + in->n, *mn = buf + in->n + in->n / 2 + 1;
    classify_motion(cs, in, tp, mx, mn, i_rest, out);
    free(buf);
    return cpd_ok();
}
