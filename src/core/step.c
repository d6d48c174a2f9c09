/* The coupled thermal-magnetic-mechanical step (docs/model.md §5) and its parts. */
#include "curiepend/step.h"

#include "curiepend/convection.h"
#include "workers.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* one node range of the magnetization update (field, gradient, |M|, M) over the arrays
 * below: the whole bob in node order, or the half z >= 0 compacted (mirror) */
typedef struct mag_job {
    const cpd_model *m;
    const double *pos_m, *T_K;
    double *B_T, *G_T_m, *H_A_m, *Mabs_A_m, *M_A_m;
    int field_done;             /* B and grad B are already in B_T, G_T_m (computed early) */
    int iters[CPD_THREADS_MAX]; /* per part */
} mag_job;

/* the field and its gradient alone (it depends on theta only, not on T) */
static void field_range(void *ctx, int part, int lo, int hi)
{
    const mag_job *j = ctx;
    (void)part;
    cpd_magnet_field_grad_n(&j->m->magnet, hi - lo, j->pos_m + 3 * (size_t)lo, j->B_T + 3 * (size_t)lo,
                            j->G_T_m + 9 * (size_t)lo);
}

static void magnetize_range(void *ctx, int part, int lo, int hi)
{
    mag_job *j = ctx;
    const cpd_model *m = j->m;
    const int n = hi - lo;
    if (!j->field_done)
        field_range(ctx, part, lo, hi);
    double *H = j->H_A_m;
    for (int i = lo; i < hi; i++) {
        const double *B = j->B_T + 3 * i;
        H[i] = sqrt(B[0] * B[0] + B[1] * B[1] + B[2] * B[2]) / CPD_MU0;
    }
    /* eq:tanh_approx, self-consistent along H_ext (docs/model.md §4); the previous |M| is
     * the warm start */
    cpd_magnetization_solve_n(&m->law, n, j->T_K + lo, H + lo, j->Mabs_A_m + lo, &j->iters[part]);
    for (int i = lo; i < hi; i++) {
        const double *B = j->B_T + 3 * i;
        const double Bmag = H[i] * CPD_MU0;
        const double sc = Bmag > 0.0 ? j->Mabs_A_m[i] / Bmag : 0.0;
        double *M = j->M_A_m + 3 * i;
        M[0] = sc * B[0];
        M[1] = sc * B[1];
        M[2] = sc * B[2];
    }
}

/* every node depends on itself alone: the split over threads changes no bit */
static void run_job(cpd_state *s, int n, mag_job *job)
{
    if (s->workers)
        cpd_workers_run(s->workers, n, magnetize_range, job);
    else
        magnetize_range(job, 0, 0, n);
    int itmax = 0;
    for (int p = 0; p < cpd_workers_count(s->workers); p++)
        if (job->iters[p] > itmax)
            itmax = job->iters[p];
    s->diag.mag_iterations_max = itmax;
}

/* what the step has computed before the thermal solve (solver.threads > 1): nothing,
 * the field on the mirror half, or the field on the whole bob */
enum { FIELD_NONE, FIELD_HALF, FIELD_ALL };

static void magnetize_all(const cpd_model *m, cpd_state *s, double theta_rad, const double *T_K,
                          int field_done)
{
    const int n = m->grid.n;
    if (!m->magnet_on) {
        memset(s->M_A_m, 0, sizeof(double) * 3 * (size_t)n);
        memset(s->Mabs_A_m, 0, sizeof(double) * (size_t)n);
        s->diag.mag_iterations_max = 0;
        return;
    }
    if (!field_done)
        cpd_model_node_positions(m, theta_rad, s->pos_m);
    mag_job job = { .m = m,
                    .field_done = field_done,
                    .pos_m = s->pos_m,
                    .T_K = T_K,
                    .B_T = s->B_T,
                    .G_T_m = s->G_T_m,
                    .H_A_m = s->H_A_m,
                    .Mabs_A_m = s->Mabs_A_m,
                    .M_A_m = s->M_A_m };
    run_job(s, n, &job);
}

void cpd_step_magnetize(const cpd_model *m, cpd_state *s, double theta_rad, const double *T_K)
{
    magnetize_all(m, s, theta_rad, T_K, 0);
}

/* gather the half's T and warm start; the largest |T_i - T_mirror(i)| */
static double gather_half(const cpd_model *m, cpd_state *s, const double *T_K)
{
    double asym = 0.0;
    for (int u = 0; u < m->mirror_nhalf; u++) {
        const int i = m->mirror_node[u];
        const double d = fabs(T_K[i] - T_K[m->mirror_of[i]]);
        asym = d > asym || d != d ? d : asym;
        s->half_T_K[u] = T_K[i];
        s->half_Mabs_A_m[u] = s->Mabs_A_m[i];
    }
    return asym;
}

/* the half's |M| and M to its nodes and their images: M' = sign R M, R = diag(1, 1, -1) */
static void scatter_half(const cpd_model *m, cpd_state *s)
{
    const double sg = m->mirror_sign;
    for (int u = 0; u < m->mirror_nhalf; u++) {
        const int i = m->mirror_node[u], k = m->mirror_of[i];
        const double *hM = s->half_M_A_m + 3 * u;
        double *Mi = s->M_A_m + 3 * i, *Mk = s->M_A_m + 3 * k;
        s->Mabs_A_m[i] = s->Mabs_A_m[k] = s->half_Mabs_A_m[u];
        Mi[0] = hM[0], Mi[1] = hM[1], Mi[2] = hM[2];
        if (k != i)
            Mk[0] = sg * hM[0], Mk[1] = sg * hM[1], Mk[2] = -sg * hM[2];
    }
}

/* docs/model.md §5 "Mirror symmetry": the half z >= 0 alone, when T has the symmetry too;
 * 0 (nothing done) when it does not */
static int magnetics_half(const cpd_model *m, cpd_state *s, double theta_rad, const double *T_K,
                          double F_N[3], double *tau_z_Nm, int field_done)
{
    const double asym = gather_half(m, s, T_K);
    if (asym > s->diag.mirror_T_asym_K || asym != asym)
        s->diag.mirror_T_asym_K = asym;
    if (!(asym <= CPD_MIRROR_T_TOL_K)) {
        s->diag.mirror_full_evals++;
        return 0;
    }
    const int nh = m->mirror_nhalf;
    if (!field_done)
        cpd_model_node_positions_of(m, theta_rad, nh, m->mirror_node, s->pos_m);
    mag_job job = { .m = m,
                    .field_done = field_done,
                    .pos_m = s->pos_m,
                    .T_K = s->half_T_K,
                    .B_T = s->B_T,
                    .G_T_m = s->G_T_m,
                    .H_A_m = s->H_A_m,
                    .Mabs_A_m = s->half_Mabs_A_m,
                    .M_A_m = s->half_M_A_m };
    run_job(s, nh, &job);
    scatter_half(m, s);
    /* the image of a node off the plane carries f' = R f at the same (x, y): F_z and the
     * in-plane torque cancel, F_x, F_y and tau_z double (the weights in mirror_wV_m3) */
    double Fx = 0.0, Fy = 0.0, tz = 0.0;
    for (int u = 0; u < nh; u++) {
        const double *M = s->half_M_A_m + 3 * u, *G = s->G_T_m + 9 * u, *p = s->pos_m + 3 * u;
        const double V = m->mirror_wV_m3[u];
        const double fx = V * (G[0] * M[0] + G[1] * M[1] + G[2] * M[2]);
        const double fy = V * (G[3] * M[0] + G[4] * M[1] + G[5] * M[2]);
        Fx += fx;
        Fy += fy;
        tz += p[0] * fy - p[1] * fx;
    }
    F_N[0] = Fx;
    F_N[1] = Fy;
    F_N[2] = 0.0;
    *tau_z_Nm = tz;
    return 1;
}

/* the step's magnetics: on the half when the model and T are mirror-symmetric */
static void step_magnetics(const cpd_model *m, cpd_state *s, double theta_rad, const double *T_K,
                           double F_N[3], double *tau_z_Nm, int field)
{
    if (m->mirror && m->magnet_on && magnetics_half(m, s, theta_rad, T_K, F_N, tau_z_Nm, field == FIELD_HALF))
        return;
    /* (a field computed early on the half is of no use here: recomputed whole) */
    magnetize_all(m, s, theta_rad, T_K, field == FIELD_ALL);
    cpd_step_force_torque(m, s, F_N, tau_z_Nm);
}

/* With workers, the field at theta_n (it depends on theta alone, docs/model.md §5 step 3)
 * runs on them while this thread does the thermal solve: the same values in the same
 * arrays as when computed after it. Returns what was started; cpd_workers_wait before use. */
static int start_field(const cpd_model *m, cpd_state *s, double theta_rad, mag_job *job)
{
    if (!s->workers || !m->magnet_on)
        return FIELD_NONE;
    const int half = m->mirror != 0, n = half ? m->mirror_nhalf : m->grid.n;
    cpd_model_node_positions_of(m, theta_rad, n, half ? m->mirror_node : NULL, s->pos_m);
    *job = (mag_job){ .m = m, .pos_m = s->pos_m, .B_T = s->B_T, .G_T_m = s->G_T_m };
    cpd_workers_start(s->workers, n, field_range, job);
    return half ? FIELD_HALF : FIELD_ALL;
}

void cpd_step_force_torque(const cpd_model *m, const cpd_state *s, double F_N[3], double *tau_z_Nm)
{
    const cpd_grid *g = &m->grid;
    double Fx = 0.0, Fy = 0.0, Fz = 0.0, tz = 0.0;
    if (m->magnet_on) {
        for (int i = 0; i < g->n; i++) {
            const double *M = s->M_A_m + 3 * i, *G = s->G_T_m + 9 * i, *p = s->pos_m + 3 * i;
            /* force density f = (M . grad) B_ext, f_i = sum_j M_j dB_i/dx_j, times the CV volume */
            const double V = g->volume_m3[i];
            const double fx = V * (G[0] * M[0] + G[1] * M[1] + G[2] * M[2]);
            const double fy = V * (G[3] * M[0] + G[4] * M[1] + G[5] * M[2]);
            const double fz = V * (G[6] * M[0] + G[7] * M[1] + G[8] * M[2]);
            Fx += fx;
            Fy += fy;
            Fz += fz;
            /* eq:torque about the pivot: (c(theta) + Rz r0) x f, z component */
            tz += p[0] * fy - p[1] * fx;
        }
    }
    F_N[0] = Fx;
    F_N[1] = Fy;
    F_N[2] = Fz;
    *tau_z_Nm = tz;
}

void cpd_step_magnetics(const cpd_model *m, cpd_state *s, double theta_rad, const double *T_K, double F_N[3],
                        double *tau_z_Nm)
{
    cpd_step_magnetize(m, s, theta_rad, T_K);
    cpd_step_force_torque(m, s, F_N, tau_z_Nm);
}

static cpd_status check_finite(const cpd_model *m, const cpd_state *s)
{
    if (!isfinite(s->theta_rad) || !isfinite(s->omega_rad_s) || !isfinite(s->diag.T_max_K) ||
        !isfinite(s->diag.T_min_K) || !isfinite(s->diag.tau_mag_Nm))
        return cpd_error(CPD_ERR_RUNTIME,
                         "non-finite state at step %ld (t = %.6g s): theta = %g, omega = %g, "
                         "T range [%g, %g] K, tau = %g",
                         s->step, s->t_s, s->theta_rad, s->omega_rad_s, s->diag.T_min_K, s->diag.T_max_K,
                         s->diag.tau_mag_Nm);
    if (s->diag.T_min_K <= 0.0)
        return cpd_error(CPD_ERR_RUNTIME,
                         "temperature fell to %g K at step %ld (t = %.6g s): time step too large "
                         "for the radiation linearization?",
                         s->diag.T_min_K, s->step, s->t_s);
    (void)m;
    return cpd_ok();
}

static double now_s(const cpd_state *s)
{
    if (!s->profile)
        return 0.0;
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* the implicit thermal solve: T^{n+1} (docs/model.md §3) and its heat balance */
static cpd_status thermal_part(const cpd_model *m, cpd_state *s)
{
    cpd_diag *d = &s->diag;
    const cpd_thermal_bc bc = {
        .h_W_m2K = s->h_W_m2K,
        .q_in_W_m2 = d->heater_on ? m->q_heater_W_m2 : 0.0,
        .T_inf_K = m->T_inf_K,
        .emissivity = m->emissivity,
        .picard_max = m->picard_max,
        .picard_tol_K = m->picard_tol_K,
        .mirror = m->thermal_mirror,
    };
    cpd_thermal_energy e;
    cpd_status st = cpd_thermal_step(s->thermal, &bc, s->T_K, s->T_new_K, &e);
    if (st.code)
        return st;
    double *tmp = s->T_K;
    s->T_K = s->T_new_K;
    s->T_new_K = tmp;
    d->Q_in_J += e.Q_in_J;
    d->Q_conv_J += e.Q_conv_J;
    d->Q_rad_J += e.Q_rad_J;
    d->E_stored_J += e.dE_J;
    d->step_residual_J = e.residual_J;
    d->energy_residual_J = d->E_stored_J - (d->Q_in_J - d->Q_conv_J - d->Q_rad_J);
    d->cg_iterations = e.cg_iterations;
    if (m->thermal_mirror && !e.mirror_half)
        d->thermal_full_solves++;
    return cpd_ok();
}

cpd_status cpd_step(const cpd_model *m, cpd_state *s)
{
    const double t0 = now_s(s);
    const double th = s->theta_rad, om = s->omega_rad_s;
    cpd_diag *d = &s->diag;
    mag_job fjob;
    const int field = start_field(m, s, th, &fjob);
    /* 1. heater and convection from (theta_n, omega_n) */
    d->heater_on = cpd_model_heater_on(m, th);
    cpd_status st = cpd_convection_update(m, th, om, s->h_W_m2K, &d->h_mean_W_m2K, &d->Re_max);
    /* 2. implicit thermal solve: T^{n+1} */
    if (!st.code)
        st = thermal_part(m, s);
    if (field != FIELD_NONE)
        cpd_workers_wait(s->workers); /* also on failure: the workers write the state */
    if (st.code)
        return st;
    const double t1 = now_s(s);
    /* 3. magnetization at theta_n with T^{n+1}, force and torque */
    step_magnetics(m, s, th, s->T_K, d->F_mag_N, &d->tau_mag_Nm, field);
    const double t2 = now_s(s), t3 = t2;
    /* 4. mechanical update with the torque held over the step */
    if (!m->locked) {
        cpd_pendulum_step(&m->pend, d->tau_mag_Nm, m->dt_s, &s->theta_rad, &s->omega_rad_s);
        if (m->scheme == CPD_SCHEME_HEUN) {
            /* stricter option (never the default, docs/model.md §5): the torque at the
             * predicted theta_{n+1}, averaged with tau(theta_n) (trapezoid), held over
             * a repeated step; second order in the magnetic forcing */
            double F1[3], tau1;
            step_magnetics(m, s, s->theta_rad, s->T_K, F1, &tau1, FIELD_NONE);
            d->tau_mag_Nm = 0.5 * (d->tau_mag_Nm + tau1);
            for (int i = 0; i < 3; i++)
                d->F_mag_N[i] = 0.5 * (d->F_mag_N[i] + F1[i]);
            s->theta_rad = th;
            s->omega_rad_s = om;
            cpd_pendulum_step(&m->pend, d->tau_mag_Nm, m->dt_s, &s->theta_rad, &s->omega_rad_s);
        }
    }
    s->step++;
    if (s->profile) {
        s->prof_s[0] += t1 - t0;
        s->prof_s[1] += t2 - t1;
        s->prof_s[2] += t3 - t2;
        s->prof_s[3] += now_s(s) - t3;
    }
    s->t_s = (double)s->step * m->dt_s; /* no accumulated round-off in t */
    cpd_state_summarize(m, s);
    return check_finite(m, s);
}
