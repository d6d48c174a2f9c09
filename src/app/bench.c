/* `curiepend bench`: where a coupled step spends its time, on the default mesh and
 * two finer ones, against the obvious alternatives (central-difference field
 * gradients; refactoring the thermal matrix every step), and the wall time of the
 * paper's 20-second run. Prints figures; asserts nothing. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "commands.h"
#include "curiepend/field_cache.h"
#include "curiepend/png_write.h"
#include "curiepend/step.h"
#include "frame_writer.h"
#include "png_bench.h"
#include "curiepend/thermal_direct.h"
#include "progress.h"
#include "work_precision.h"

typedef struct mesh3 {
    int nr, ngamma, nphi;
} mesh3;

static void bench_usage(void)
{
    printf(
        "usage: curiepend bench [SCENARIO.ini] [--set k=v ...] [--steps N] [--compare-steps N] "
        "[--no-full-run]\n"
        "       curiepend bench --frames N [SCENARIO.ini] [--set ...]   per-frame CPU of drawing and PNG\n"
        "       curiepend bench --png [--frames N] [SCENARIO.ini] [--set ...]   PNG encoder settings "
        "compared\n"
        "       curiepend bench --work-precision [SCENARIO.ini] [--set k=v ...] [--dts S,S,...] [--t-end S]\n"
        "                       [--out FILE.png]\n\n"
        "--work-precision: the scenario for each dt (default 4,2,1,0.5,0.25 ms; each must divide 4 ms)\n"
        "with time.scheme = paper and heun to --t-end (default 2 s), the error of theta over [0, 2 s]\n"
        "against a heun reference at min(dt)/4, the last swing's amplitude and period, CPU times;\n"
        "CPU time against error (log-log) into --out (default media/work_precision.png).\n\n"
        "--frames N: N frames of the run (one per 1/output.fps), at the scenario's size and at 1280x720\n"
        "and 1920x1080: process CPU and wall time of drawing (llvmpipe, all its threads) and, apart,\n"
        "the CPU of encoding and writing each PNG on this thread, as run writes them; asserts nothing.\n\n"
        "--png: the same at 1280x720 and 1920x1080 (N default 60, i.e. t = 2 s at 30 fps), and every\n"
        "PNG encoder setting worth comparing on each drawn frame: thread CPU and KB per frame (every\n"
        "10th frame's files decoded and compared with the drawn pixels).\n\n"
        "First runs today's path (the generic field kernel, whole bob), the single-axis kernel on the\n"
        "whole bob, the mirror half with the thermal solve whole, the mirror half with the thermal\n"
        "solve on it (also on solver.threads = 2), that with the thermal solve on the quarter\n"
        "(x -> -x in the bob's frame too), and the new one: that with the field from its checked\n"
        "interpolant in theta (solver.field_cache_MiB; on 1 thread and on solver.threads = 2),\n"
        "for --compare-steps steps (default 20000, the paper's run) in turns of 250 steps in this\n"
        "process, and prints their times (the pieces' builds included) and the largest difference\n"
        "in the trace "
        "columns. Then (unless --no-full-run):\n"
        "Times N coupled steps (default 2000) of the scenario on its mesh and two finer ones,\n"
        "split into thermal solve (with convection), field + magnetization, force/torque and\n"
        "mechanics (on a mesh with the field in theta, the next N steps too: the first N build\n"
        "the pieces of the angles they visit); compares the analytic field gradient with central\n"
        "differences and the thermal solver with a 3-D CHOLMOD factorization every step; then\n"
        "times the whole run (default: the paper's 20 s) without frames.\n");
}

/* central-difference gradient: 6 extra field evaluations per node (the alternative) */
static double time_central_diff(const cpd_model *m, const cpd_state *s, int reps)
{
    const int n = m->grid.n;
    const double h = 1e-6;
    double sink = 0.0;
    const double t0 = cpd_wall_s();
    for (int r = 0; r < reps; r++)
        for (int i = 0; i < n; i++) {
            double B[3], G[9];
            const double *p = s->pos_m + 3 * i;
            cpd_magnet_field_at(&m->magnet, p, B);
            for (int j = 0; j < 3; j++) {
                double pp[3] = { p[0], p[1], p[2] }, pm[3] = { p[0], p[1], p[2] }, Bp[3], Bm[3];
                pp[j] += h;
                pm[j] -= h;
                cpd_magnet_field_at(&m->magnet, pp, Bp);
                cpd_magnet_field_at(&m->magnet, pm, Bm);
                for (int k = 0; k < 3; k++)
                    G[3 * k + j] = (Bp[k] - Bm[k]) / (2.0 * h);
            }
            sink += B[0] + G[0];
        }
    const double dt = cpd_wall_s() - t0;
    if (sink == 12345.678)
        printf("(unlikely)\n");
    return dt / ((double)reps * n);
}

static double time_analytic(const cpd_model *m, cpd_state *s, int reps)
{
    const double t0 = cpd_wall_s();
    for (int r = 0; r < reps; r++)
        cpd_magnet_field_grad_n(&m->magnet, m->grid.n, s->pos_m, s->B_T, s->G_T_m);
    return (cpd_wall_s() - t0) / ((double)reps * m->grid.n);
}

/* the alternative to the reused factorization: a 3-D CHOLMOD factorization of the
 * step's matrix every step (thermal_direct.c); also its solve alone, i.e. what one
 * CG iteration would cost with a single reused 3-D factor as the preconditioner */
static cpd_status time_direct(const cpd_model *m, const cpd_state *s, int reps,
                              cpd_thermal_direct_stats *best)
{
    const cpd_thermal_params tp = {
        .rho_cp_J_m3K = m->rho_cp_J_m3K,
        .k_W_mK = m->k_W_mK,
        .dt_s = m->dt_s,
    };
    const cpd_thermal_bc bc = { .h_W_m2K = s->h_W_m2K,
                                .q_in_W_m2 = m->q_heater_W_m2,
                                .T_inf_K = m->T_inf_K,
                                .emissivity = m->emissivity,
                                .picard_max = 1 };
    double *T = malloc(sizeof(double) * (size_t)m->grid.n);
    if (!T)
        return cpd_error(CPD_ERR_RUNTIME, "bench: out of memory");
    cpd_status st = cpd_ok();
    for (int r = 0; r < reps && !st.code; r++) {
        cpd_thermal_direct_stats d;
        st = cpd_thermal_direct_step(&m->grid, &tp, &bc, s->T_K, T, &d);
        if (r == 0 || d.analyze_s + d.factor_s + d.solve_s < best->analyze_s + best->factor_s + best->solve_s)
            *best = d;
    }
    free(T);
    return st;
}

static cpd_status bench_mesh(const cpd_scenario *base, mesh3 mesh, long steps)
{
    cpd_scenario sc = *base;
    sc.nr = mesh.nr, sc.ngamma = mesh.ngamma, sc.nphi = mesh.nphi;
    cpd_model m;
    cpd_state s;
    cpd_status st = cpd_model_create(&sc, &m);
    if (!st.code)
        st = cpd_state_create(&m, &s);
    if (st.code) {
        cpd_model_destroy(&m);
        return st;
    }
    for (long i = 0; i < 100 && !st.code; i++) /* warm-up */
        st = cpd_step(&m, &s);
    s.profile = 1;
    double total = 0.0;
    /* with the field in theta a second window of as many steps follows: the first builds
     * the pieces of the angles it visits, the second mostly finds them built */
    for (int w = 0; w < (s.field_cache ? 2 : 1) && !st.code; w++) {
        cpd_field_cache_stats fs0 = { 0 }, fs1 = { 0 };
        if (s.field_cache)
            cpd_field_cache_stats_get(s.field_cache, &fs0);
        memset(s.prof_s, 0, sizeof s.prof_s);
        const double t0 = cpd_wall_s();
        for (long i = 0; i < steps && !st.code; i++)
            st = cpd_step(&m, &s);
        total = (cpd_wall_s() - t0) / steps;
        if (st.code)
            break;
        const double us = 1e6 / steps;
        if (s.field_cache)
            cpd_field_cache_stats_get(s.field_cache, &fs1);
        if (w == 0)
            printf("mesh %2d x %2d x %2d  %6d nodes  mode factors nnz %6.0f  step %8.1f us = thermal %7.1f + "
                   "field+M+force %7.1f + mech %4.1f   (%.1f ns/node/step; CG its/step %d)",
                   mesh.nr, mesh.ngamma, mesh.nphi, m.grid.n, cpd_thermal_factor_nnz(s.thermal), 1e6 * total,
                   s.prof_s[0] * us, (s.prof_s[1] + s.prof_s[2]) * us, s.prof_s[3] * us,
                   1e9 * total / m.grid.n, s.diag.cg_iterations);
        else
            printf("    the next %ld steps: step %8.1f us = thermal %7.1f + field+M+force %7.1f + mech %4.1f "
                   "(%.1f ns/node/step)",
                   steps, 1e6 * total, s.prof_s[0] * us, (s.prof_s[1] + s.prof_s[2]) * us, s.prof_s[3] * us,
                   1e9 * total / m.grid.n);
        if (s.field_cache)
            printf("; the field in theta: %ld pieces built in these steps", fs1.builds - fs0.builds);
        printf("\n");
    }
    if (!st.code) {
        const double us = 1e6 / steps;
        const double an = time_analytic(&m, &s, 20), cd = time_central_diff(&m, &s, 5);
        cpd_thermal_direct_stats d = { 0 };
        st = time_direct(&m, &s, 3, &d);
        printf("    field+gradient: analytic %.1f ns/node, central differences %.1f ns/node (%.1fx)\n",
               1e9 * an, 1e9 * cd, cd / an);
        printf("    thermal: per-mode factors + CG %.1f us/step; 3-D CHOLMOD factor (nnz(L) %.0f): analyze "
               "%.0f + "
               "factorize %.0f + solve %.0f us per refactored step, its solve alone %.0f us\n",
               s.prof_s[0] * us, d.nnz_L, 1e6 * d.analyze_s, 1e6 * d.factor_s, 1e6 * d.solve_s,
               1e6 * d.solve_s);
    }
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
    return st;
}

/* ---- today's path against the new one, in this process ----
 * "today" is the generic field kernel (all 13 sums, full J, rotations: the code of the
 * morning of the speed work, selected by magnet.fast_axis = 0); "new" the single-axis
 * kernel, on one thread and on solver.threads = 2.  The runs advance in turns of a
 * chunk of steps each, so that the load of a shared machine falls on all of them
 * alike, and after every chunk their trace columns are compared. */
static double cpu_s(clockid_t id);

typedef struct path_run {
    const char *name;
    cpd_model m;
    cpd_state s;
    double wall_s;
    double cpu_s; /* process CPU during its turns: its helper threads too */
    int ok;
} path_run;

/* the largest |a - b| over the trace's state columns */
static double trace_diff(const cpd_state *a, const cpd_state *b)
{
    const cpd_diag *x = &a->diag, *y = &b->diag;
    const double va[] = { a->theta_rad,  a->omega_rad_s, x->tau_mag_Nm,   x->tau_gravity_Nm,   x->F_mag_N[0],
                          x->F_mag_N[1], x->F_mag_N[2],  x->T_min_K,      x->T_mean_K,         x->T_max_K,
                          x->T_center_K, x->M_mean_A_m,  x->h_mean_W_m2K, x->Re_max,           x->Q_in_J,
                          x->Q_conv_J,   x->Q_rad_J,     x->E_stored_J,   x->energy_residual_J };
    const double vb[] = { b->theta_rad,  b->omega_rad_s, y->tau_mag_Nm,   y->tau_gravity_Nm,   y->F_mag_N[0],
                          y->F_mag_N[1], y->F_mag_N[2],  y->T_min_K,      y->T_mean_K,         y->T_max_K,
                          y->T_center_K, y->M_mean_A_m,  y->h_mean_W_m2K, y->Re_max,           y->Q_in_J,
                          y->Q_conv_J,   y->Q_rad_J,     y->E_stored_J,   y->energy_residual_J };
    double d = 0.0;
    for (size_t i = 0; i < sizeof va / sizeof va[0]; i++) {
        const double e = fabs(va[i] - vb[i]);
        if (e > d || e != e)
            d = e;
    }
    return d;
}

static cpd_status compare_paths(const cpd_scenario *base, long steps, long chunk)
{
    enum { NRUN = 8 };
    path_run r[NRUN] = { { .name = "today (generic field kernel), 1 thread" },
                         { .name = "single-axis kernel, whole bob, 1 thread" },
                         { .name = "mirror half, thermal whole, 1 thread" },
                         { .name = "mirror half, thermal on the half" },
                         { .name = "the same, solver.threads = 2" },
                         { .name = "thermal on the quarter, 1 thread" },
                         { .name = "new: + the field in theta, 1 thread" },
                         { .name = "new, solver.threads = 2" } };
    cpd_status st = cpd_ok();
    for (int k = 0; k < NRUN && !st.code; k++) {
        cpd_scenario sc = *base;
        sc.threads = k == 4 || k == 7 ? 2 : 1;
        if (k < 6)
            sc.field_cache_MiB = 0; /* the exact field kernel every step */
        /* k = 5: the thermal step on the quarter (docs/model.md §5); the others the half at most */
        if (!(st = cpd_model_create(&sc, &r[k].m)).code) {
            if (k == 0)
                r[k].m.magnet.fast_axis = 0;
            if (k <= 1)
                r[k].m.mirror = 0; /* the whole bob (docs/model.md §5 "Mirror symmetry") */
            if (k <= 2)
                r[k].m.thermal_mirror = 0; /* the thermal solve on the whole bob */
            if (k < 5)
                r[k].m.thermal_quarter = 0;
            st = cpd_state_create(&r[k].m, &r[k].s);
            if (st.code)
                cpd_model_destroy(&r[k].m);
            else
                r[k].ok = 1;
            r[k].s.profile = k >= 3; /* the caller's thermal and magnetics apart */
        }
    }
    if (steps > r[0].m.nsteps && r[0].ok)
        steps = r[0].m.nsteps;
    /* the pairs of runs compared after every turn, and their largest difference (NaN kept) */
    enum { NPAIR = 8 };
    static const int pair[NPAIR][2] = { { 0, 3 }, { 0, 1 }, { 3, 4 }, { 2, 3 },
                                        { 3, 5 }, { 5, 6 }, { 6, 7 }, { 0, 6 } };
    double dmax[NPAIR] = { 0 };
    long done = 0;
    while (!st.code && done < steps) {
        const long n = steps - done < chunk ? steps - done : chunk;
        for (int k = 0; k < NRUN && !st.code; k++) {
            const double t0 = cpd_wall_s(), c0 = cpu_s(CLOCK_PROCESS_CPUTIME_ID);
            for (long i = 0; i < n && !st.code; i++)
                st = cpd_step(&r[k].m, &r[k].s);
            r[k].wall_s += cpd_wall_s() - t0;
            r[k].cpu_s += cpu_s(CLOCK_PROCESS_CPUTIME_ID) - c0;
        }
        done += n;
        for (int q = 0; q < NPAIR && !st.code; q++) {
            const double d = trace_diff(&r[pair[q][0]].s, &r[pair[q][1]].s);
            dmax[q] = d > dmax[q] || d != d ? d : dmax[q];
        }
    }
    if (!st.code) {
        printf("today's path vs the new one, %ld steps of the scenario each, in turns of %ld steps:\n", steps,
               chunk);
        for (int k = 0; k < NRUN; k++)
            printf("  %-42s %8.1f us/step  (%.2fx today), CPU %6.1f us/step\n", r[k].name,
                   1e6 * r[k].wall_s / steps, r[0].wall_s / r[k].wall_s, 1e6 * r[k].cpu_s / steps);
        for (int k = 3; k < NRUN; k++)
            printf(
                "  %-42s the caller's step: thermal (with convection) %.1f us, then the magnetics %.1f us\n",
                r[k].name, 1e6 * r[k].s.prof_s[0] / steps, 1e6 * r[k].s.prof_s[1] / steps);
        printf("  largest difference in the trace columns after a turn: today vs new %.3g (vs the whole-bob "
               "single-axis path %.3g), thermal half vs whole %.3g, 1 vs 2 threads %.3g; new: %ld magnetic "
               "evaluations and %ld thermal steps solved whole\n",
               dmax[0], dmax[1], dmax[3], dmax[2], r[3].s.diag.mirror_full_evals,
               r[3].s.diag.thermal_full_solves);
        printf("  thermal quarter vs half %.3g; quarter: %ld of %ld thermal steps on the quarter\n", dmax[4],
               r[5].s.diag.thermal_quarter_solves, steps);
        cpd_field_cache_stats fs = { 0 };
        if (r[6].s.field_cache)
            cpd_field_cache_stats_get(r[6].s.field_cache, &fs);
        printf(
            "  field in theta vs the exact kernel %.3g (today vs it %.3g), 1 vs 2 threads %.3g; %ld pieces "
            "built (%.2f MiB each, %d fit), %ld evicted, %ld failed their check (split or exact), kept "
            "pieces' worst check %.3g of half the tolerance\n",
            dmax[5], dmax[7], dmax[6], fs.builds, fs.piece_bytes / 1048576.0, fs.slots, fs.evictions,
            fs.exact_pieces, fs.worst_ratio);
    }
    for (int k = 0; k < NRUN; k++)
        if (r[k].ok) {
            cpd_state_destroy(&r[k].s);
            cpd_model_destroy(&r[k].m);
        }
    return st;
}

static cpd_status full_run(const cpd_scenario *sc)
{
    cpd_model m;
    cpd_state s;
    cpd_status st = cpd_model_create(sc, &m);
    if (!st.code)
        st = cpd_state_create(&m, &s);
    if (st.code) {
        cpd_model_destroy(&m);
        return st;
    }
    const double t0 = cpd_wall_s();
    while (!st.code && s.step < m.nsteps)
        st = cpd_step(&m, &s);
    const double wall = cpd_wall_s() - t0;
    if (!st.code)
        printf("full run: %ld steps (%.3g s simulated) on %d nodes in %.2f s wall (%.1fx faster than real "
               "time), "
               "final theta %.3f deg\n",
               m.nsteps, m.nsteps * m.dt_s, m.grid.n, wall, m.nsteps * m.dt_s / wall,
               s.theta_rad * 180.0 / M_PI);
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
    return st;
}

static double cpu_s(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* one frame size: draw (process CPU, i.e. llvmpipe's threads too) and PNG (this thread) apart */
static cpd_status bench_frames_size(const cpd_scenario *base, int w, int h, int nframes, const char *dir,
                                    cpd_png_bench *pb)
{
    cpd_scenario sc = *base;
    sc.width_px = w, sc.height_px = h;
    cpd_model m;
    cpd_state s;
    cpdr_glctx *ctx = NULL;
    cpdr_renderer *r = NULL;
    uint8_t *rgba = NULL;
    cpd_scene scn;
    memset(&scn, 0, sizeof scn);
    cpd_status st = cpd_model_create(&sc, &m);
    if (st.code)
        return st;
    if ((st = cpd_state_create(&m, &s)).code) {
        cpd_model_destroy(&m);
        return st;
    }
    st = cpd_frame_renderer_open(&m, NULL, &ctx, &r);
    if (!st.code && !(rgba = malloc((size_t)w * h * 4)))
        st = cpd_error(CPD_ERR_RUNTIME, "out of memory for a %d x %d frame", w, h);
    const long every = lround(1.0 / (sc.fps * m.dt_s)) > 0 ? lround(1.0 / (sc.fps * m.dt_s)) : 1;
    double draw_cpu = 0.0, draw_wall = 0.0, png_cpu = 0.0, bytes = 0.0, first_cpu = 0.0;
    char path[4096];
    snprintf(path, sizeof path, "%s/frame.png", dir);
    for (int k = 0; k <= nframes && !st.code; k++) {
        for (long i = 0; k > 0 && i < every && !st.code; i++)
            st = cpd_step(&m, &s);
        if (!st.code)
            st = cpd_scene_update(&m, &s, &scn);
        const double c0 = cpu_s(CLOCK_PROCESS_CPUTIME_ID), w0 = cpd_wall_s();
        if (!st.code)
            st = cpdr_draw(r, &scn, rgba);
        const double c1 = cpu_s(CLOCK_PROCESS_CPUTIME_ID), w1 = cpd_wall_s();
        const cpdio_png_opts po = { .level = sc.png_level, .filter = 0 }; /* as run.c */
        const double p0 = cpu_s(CLOCK_THREAD_CPUTIME_ID);
        if (!st.code)
            st = cpdio_png_write(path, rgba, w, h, &po);
        const double p1 = cpu_s(CLOCK_THREAD_CPUTIME_ID);
        struct stat sb;
        if (k == 0) { /* the first frame compiles the shaders: reported apart */
            first_cpu = c1 - c0;
            continue;
        }
        if (pb && !st.code)
            st = cpd_png_bench_frame(pb, rgba, w, h);
        draw_cpu += c1 - c0, draw_wall += w1 - w0, png_cpu += p1 - p0;
        bytes += stat(path, &sb) == 0 ? (double)sb.st_size : 0.0;
    }
    if (!st.code)
        printf("frames %4d x %4d: draw %6.2f ms CPU (%6.2f ms wall) + PNG %6.2f ms CPU = %6.2f ms CPU per "
               "frame, "
               "%.0f KB per PNG (%d frames; the first draw, with shader compilation, %.0f ms CPU)\n",
               w, h, 1e3 * draw_cpu / nframes, 1e3 * draw_wall / nframes, 1e3 * png_cpu / nframes,
               1e3 * (draw_cpu + png_cpu) / nframes, bytes / nframes / 1024.0, nframes, 1e3 * first_cpu);
    remove(path);
    if (r)
        cpdr_destroy(r);
    cpdr_glctx_destroy(ctx); /* after the renderer that draws in it */
    free(rgba);
    cpd_scene_destroy(&scn);
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
    return st;
}

/* png: also the encoder comparison (png_bench.h), at 720p and 1080p only */
static cpd_status bench_frames(const cpd_scenario *sc, int nframes, int png)
{
    char dir[] = "/tmp/curiepend-bench-XXXXXX";
    if (!mkdtemp(dir))
        return cpd_error(CPD_ERR_RUNTIME, "bench --frames: cannot create a scratch folder in /tmp");
    const int sizes[3][2] = { { sc->width_px, sc->height_px }, { 1280, 720 }, { 1920, 1080 } };
    cpd_png_bench *pb = NULL;
    cpd_status st = png ? cpd_png_bench_create(dir, &pb) : cpd_ok();
    for (int i = png ? 1 : 0; i < 3 && !st.code; i++)
        if (i == 0 || png || sizes[i][0] != sc->width_px || sizes[i][1] != sc->height_px) {
            st = bench_frames_size(sc, sizes[i][0], sizes[i][1], nframes, dir, pb);
            if (pb && !st.code)
                cpd_png_bench_print(pb);
        }
    cpd_png_bench_destroy(pb);
    rmdir(dir);
    return st;
}

int cpd_cmd_bench(int argc, char **argv)
{
    const char *steps_text = NULL, *compare_text = NULL, *wp_dts_text = NULL, *wp_out = NULL, *wp_tend = NULL,
               *frames_text = NULL;
    int no_full = 0, wp = 0, png = 0;
    const cpd_opt opts[] = {
        { "--steps", CPD_OPT_STRING, NULL, &steps_text },
        { "--no-full-run", CPD_OPT_FLAG, &no_full, NULL },
        { "--compare-steps", CPD_OPT_STRING, NULL, &compare_text },
        { "--work-precision", CPD_OPT_FLAG, &wp, NULL },
        { "--dts", CPD_OPT_STRING, NULL, &wp_dts_text },
        { "--out", CPD_OPT_STRING, NULL, &wp_out },
        { "--t-end", CPD_OPT_STRING, NULL, &wp_tend },
        { "--frames", CPD_OPT_STRING, NULL, &frames_text },
        { "--png", CPD_OPT_FLAG, &png, NULL },
    };
    cpd_cli cli;
    cpd_status st = cpd_cli_parse(argc, argv, opts, 9, &cli);
    if (st.code)
        return cpd_cli_fail("bench", st);
    if (cli.help) {
        bench_usage();
        return 0;
    }
    double steps = 2000;
    if (steps_text && (st = cpd_cli_double("--steps", steps_text, &steps)).code)
        return cpd_cli_fail("bench", st);
    if (!(steps >= 1 && steps <= 1e7))
        return cpd_cli_fail("bench", cpd_error(CPD_ERR_INPUT, "--steps %g: must be 1 .. 1e7", steps));
    double compare = 20000;
    if (compare_text && (st = cpd_cli_double("--compare-steps", compare_text, &compare)).code)
        return cpd_cli_fail("bench", st);
    if (!(compare >= 1 && compare <= 1e7))
        return cpd_cli_fail("bench",
                            cpd_error(CPD_ERR_INPUT, "--compare-steps %g: must be 1 .. 1e7", compare));
    const long compare_steps = (long)compare;
    cpd_scenario sc;
    st = cpd_cli_scenario(&cli, &sc);
    if (st.code)
        return cpd_cli_fail("bench", st);
    if (frames_text || png) {
        double nf = 60; /* --png: the 2 s of 30 fps the issue measures */
        if (frames_text && (st = cpd_cli_double("--frames", frames_text, &nf)).code)
            return cpd_cli_fail("bench", st);
        if (!(nf >= 1 && nf <= 100000 && nf == floor(nf)))
            return cpd_cli_fail(
                "bench", cpd_error(CPD_ERR_INPUT, "--frames %g: must be a whole number 1 .. 100000", nf));
        st = bench_frames(&sc, (int)nf, png);
        return st.code ? cpd_cli_fail("bench", st) : 0;
    }
    if (wp) {
        double dts[16] = { 4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4 }, tend = 2.0;
        int ndt = 5;
        if (wp_dts_text && (st = cpd_cli_double_list("--dts", wp_dts_text, dts, 16, &ndt)).code)
            return cpd_cli_fail("bench", st);
        if (wp_tend && (st = cpd_cli_double("--t-end", wp_tend, &tend)).code)
            return cpd_cli_fail("bench", st);
        st = cpd_bench_work_precision(&sc, dts, ndt, tend, wp_out ? wp_out : "media/work_precision.png");
        return st.code ? cpd_cli_fail("bench", st) : 0;
    }
    const mesh3 meshes[3] = {
        { sc.nr, sc.ngamma, sc.nphi },
        { 2 * sc.nr - 1, 2 * sc.ngamma - 1, 2 * sc.nphi },
        { 3 * sc.nr - 2, 3 * sc.ngamma - 2, 3 * sc.nphi },
    };
    printf("curiepend bench: %ld steps per mesh after 100 warm-up steps, one thread\n", (long)steps);
    st = compare_paths(&sc, compare_steps, 250);
    for (int i = 0; i < 3 && !st.code && !no_full; i++) {
        const long n = i == 0 ? (long)steps : (long)(steps / (i == 1 ? 4 : 10)) + 1;
        st = bench_mesh(&sc, meshes[i], n);
    }
    if (!st.code && !no_full)
        st = full_run(&sc);
    if (st.code)
        return cpd_cli_fail("bench", st);
    return 0;
}
