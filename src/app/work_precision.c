/* `curiepend bench --work-precision`: the scenario (default: the paper's case) for
 * several dt with each time.scheme, the error of theta(t) over t in [0, 2 s] against a
 * converged reference this computes, the amplitude and period of the last full swing,
 * and CPU time against error (log-log) into a PNG.
 *
 * Reference: time.scheme = heun at dt_min / 4 (dt_min the smallest dt of the list); its
 * own error is estimated by the same run at dt_min / 2 (both schemes are first order
 * overall: the thermal step is backward Euler, docs/model.md §5, so the difference of
 * the two reference runs is about the error of the coarser, twice that of the finer).
 * Errors are max |theta - theta_ref| at the samples t = k * 4 ms (a multiple of every dt
 * of the list, checked). */
#include "work_precision.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "curiepend/state.h"
#include "curiepend/step.h"
#include "plot.h"
#include "progress.h"

#define WP_SAMPLE_S 0.004

/* CPU seconds of this process: the runs are single-threaded, and on a shared machine
 * the wall clock measures the neighbours */
static double cpu_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
#define WP_ERR_T_S 2.0

typedef struct wp_result {
    double dt_s, time_s, err_deg, amp_deg, period_s;
    int scheme;
    long steps;
} wp_result;

/* one run to t_end; theta at every sample into th (ns values); the last full swing */
static cpd_status wp_run(const cpd_scenario *base, int scheme, double dt, double t_end, double *th, long ns,
                         wp_result *res)
{
    cpd_scenario sc = *base;
    sc.scheme = scheme;
    sc.dt_s = dt;
    sc.t_end_s = t_end;
    sc.threads = 1;
    cpd_model m;
    cpd_state s;
    cpd_status st = cpd_model_create(&sc, &m);
    if (st.code)
        return st;
    if ((st = cpd_state_create(&m, &s)).code) {
        cpd_model_destroy(&m);
        return st;
    }
    const long every = lround(WP_SAMPLE_S / dt);
    double tmax[2] = { NAN, NAN }, amax[2] = { NAN, NAN }, amin = NAN; /* last two maxima, last minimum */
    const double t0 = cpu_s();
    th[0] = s.theta_rad;
    while (!st.code && s.step < m.nsteps) {
        const double th0 = s.theta_rad, om0 = s.omega_rad_s, tt = s.t_s;
        if ((st = cpd_step(&m, &s)).code)
            break;
        if (s.step % every == 0 && s.step / every < ns)
            th[s.step / every] = s.theta_rad;
        const double om1 = s.omega_rad_s;
        if ((om0 > 0.0) != (om1 > 0.0) && om0 != om1) { /* a turning point inside the step */
            const double tau = dt * om0 / (om0 - om1), peak = th0 + 0.5 * om0 * tau;
            if (om0 > 0.0) {
                tmax[0] = tmax[1], amax[0] = amax[1];
                tmax[1] = tt + tau, amax[1] = peak;
            } else {
                amin = peak;
            }
        }
    }
    res->time_s = cpu_s() - t0;
    res->steps = s.step;
    res->amp_deg = 0.5 * (amax[1] - amin) * 180.0 / M_PI;
    res->period_s = tmax[1] - tmax[0];
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
    return st;
}

static double max_err_deg(const double *a, const double *b, long n)
{
    double e = 0.0;
    for (long k = 0; k < n; k++)
        if (fabs(a[k] - b[k]) > e)
            e = fabs(a[k] - b[k]);
    return e * 180.0 / M_PI;
}

static cpd_status wp_plot(const char *path, const wp_result *r, int nr, const double *dts, int ndt)
{
    double x[2][16], y[2][16];
    int n[2] = { 0, 0 };
    for (int i = 0; i < nr; i++) {
        const int k = r[i].scheme == CPD_SCHEME_HEUN;
        if (!(r[i].err_deg > 0.0) || !(r[i].time_s > 0.0) || n[k] >= 16)
            continue;
        x[k][n[k]] = log10(r[i].err_deg);
        y[k][n[k]++] = log10(r[i].time_s);
    }
    cpdio_plot_series ser[2] = { { x[0], y[0], n[0], "time.scheme = paper" },
                                 { x[1], y[1], n[1], "time.scheme = heun" } };
    const int ns = (n[0] > 0) + (n[1] > 0);
    const cpdio_plot_series *use = n[0] > 0 ? ser : ser + 1;
    cpdio_plot_panel panel = { .y_label = "log10 CPU time (s)", .series = use, .nseries = ns };
    char title[160];
    snprintf(title, sizeof title, "work-precision: θ(t), t in [0, 2 s], dt %g .. %g ms", 1e3 * dts[ndt - 1],
             1e3 * dts[0]);
    cpdio_plot_figure fig = { .width_px = 1000,
                              .height_px = 640,
                              .title = title,
                              .x_label = "log10 max |θ - θ_{ref}| (deg)",
                              .panels = &panel,
                              .npanels = 1 };
    static const unsigned char disc[16] = {
        CPDIO_MARK_DISC, CPDIO_MARK_DISC, CPDIO_MARK_DISC, CPDIO_MARK_DISC, CPDIO_MARK_DISC, CPDIO_MARK_DISC,
        CPDIO_MARK_DISC, CPDIO_MARK_DISC, CPDIO_MARK_DISC, CPDIO_MARK_DISC, CPDIO_MARK_DISC, CPDIO_MARK_DISC,
        CPDIO_MARK_DISC, CPDIO_MARK_DISC, CPDIO_MARK_DISC, CPDIO_MARK_DISC
    };
    const cpdio_plot_marks marks[2] = { { 0, 0, disc, 0 }, { 0, 1, disc, 0 } };
    const cpdio_plot_extras ex = { .marks = marks, .nmarks = ns };
    return cpdio_plot_write_png_ex(path, &fig, &ex);
}

cpd_status cpd_bench_work_precision(const cpd_scenario *sc, const double *dts, int ndt, double t_end_s,
                                    const char *png_path)
{
    if (ndt < 1 || ndt > 16 || !(t_end_s >= WP_ERR_T_S))
        return cpd_error(CPD_ERR_INPUT, "bench --work-precision: need 1..16 dt values and t_end >= %g s",
                         WP_ERR_T_S);
    double dmin = dts[0];
    for (int i = 0; i < ndt; i++) {
        const double q = WP_SAMPLE_S / dts[i];
        if (!(dts[i] > 0.0) || fabs(q - round(q)) > 1e-9 * q)
            return cpd_error(CPD_ERR_INPUT,
                             "bench --work-precision: dt %g s does not divide the %g s samples", dts[i],
                             WP_SAMPLE_S);
        if (dts[i] < dmin)
            dmin = dts[i];
    }
    const long ns = lround(WP_ERR_T_S / WP_SAMPLE_S) + 1;
    double *ref = calloc((size_t)ns, sizeof(double)), *ref2 = calloc((size_t)ns, sizeof(double));
    double *th = calloc((size_t)ns, sizeof(double));
    wp_result *res = calloc(2 * (size_t)ndt, sizeof *res);
    if (!ref || !ref2 || !th || !res) {
        free(ref), free(ref2), free(th), free(res);
        return cpd_error(CPD_ERR_RUNTIME, "bench: out of memory");
    }
    wp_result rref = { 0 }, rref2 = { 0 };
    printf("work-precision: reference time.scheme = heun at dt = %g s (and %g s for its error), t_end %g s\n",
           dmin / 4, dmin / 2, t_end_s);
    fflush(stdout);
    cpd_status st = wp_run(sc, CPD_SCHEME_HEUN, dmin / 4, t_end_s, ref, ns, &rref);
    if (!st.code)
        st = wp_run(sc, CPD_SCHEME_HEUN, dmin / 2, t_end_s, ref2, ns, &rref2);
    if (!st.code)
        printf(
            "  reference: %ld steps in %.2f s CPU; its error estimate max |theta(dt/2) - theta(dt/4)| = %.3g "
            "deg;\n"
            "  last swing amplitude %.6f deg, period %.6f s\n",
            rref.steps, rref.time_s, max_err_deg(ref, ref2, ns), rref.amp_deg, rref.period_s);
    int nr = 0;
    for (int k = 0; k < 2 && !st.code; k++)
        for (int i = 0; i < ndt && !st.code; i++) {
            wp_result *r = &res[nr];
            r->scheme = k == 0 ? CPD_SCHEME_PAPER : CPD_SCHEME_HEUN;
            r->dt_s = dts[i];
            if ((st = wp_run(sc, r->scheme, dts[i], t_end_s, th, ns, r)).code)
                break;
            r->err_deg = max_err_deg(th, ref, ns);
            printf("  %-5s dt %8.3g ms  %6ld steps  CPU %7.3f s  max|theta err| %9.3g deg  amplitude err "
                   "%9.3g deg  period err %9.3g s\n",
                   k == 0 ? "paper" : "heun", 1e3 * dts[i], r->steps, r->time_s, r->err_deg,
                   r->amp_deg - rref.amp_deg, r->period_s - rref.period_s);
            fflush(stdout);
            nr++;
        }
    if (!st.code) {
        /* the paper scheme at 1 ms (if in the list), and the fastest setting at least as accurate */
        const wp_result *p1 = NULL, *best = NULL;
        for (int i = 0; i < nr; i++)
            if (res[i].scheme == CPD_SCHEME_PAPER && fabs(res[i].dt_s - 1e-3) < 1e-12)
                p1 = &res[i];
        for (int i = 0; p1 && i < nr; i++)
            if (res[i].err_deg <= p1->err_deg && (!best || res[i].time_s < best->time_s))
                best = &res[i];
        if (p1 && best)
            printf(
                "  paper at dt = 1 ms: error %.3g deg in %.3f s CPU; fastest at that accuracy or better: %s "
                "at dt = "
                "%g ms, %.3g deg in %.3f s (%.2fx faster)\n",
                p1->err_deg, p1->time_s, best->scheme == CPD_SCHEME_HEUN ? "heun" : "paper", 1e3 * best->dt_s,
                best->err_deg, best->time_s, p1->time_s / best->time_s);
        if (png_path) {
            st = wp_plot(png_path, res, nr, dts, ndt);
            if (!st.code)
                printf("  wrote %s\n", png_path);
        }
    }
    free(ref), free(ref2), free(th), free(res);
    return st;
}
