/* The coupled thermal-magnetic-mechanical step (docs/model.md §5) and its parts. */
#include "curiepend/step.h"

#include "curiepend/convection.h"
#include "curiepend/field_cache.h"
#include "workers.h"

#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* ---- the step's magnetics in chunks of nodes (README "Speed", two cores) ----
 *
 * A plan is one evaluation of the field, |M|, M and the force terms over n nodes: the
 * mirror half (compacted, then copied to the images) or the whole bob. The nodes are cut
 * into chunks that the threads claim from counters; every node's results depend on that
 * node alone, and the force is summed afterwards by one thread over the nodes in order,
 * so the values are the same bits whoever computed which chunk and however many threads
 * there are. Chunks are multiples of 4 nodes (the field kernel's block and the vector
 * width of the magnetization solve), so a node meets the same vector code in every split.
 *
 * With helpers (solver.threads > 1) the field job is posted at the start of the step: the
 * field at theta_n depends on theta alone (docs/model.md §5 step 3), so a helper computes it
 * chunk by chunk while the caller does the convection and the thermal solve. When T^{n+1}
 * is there the caller posts the magnetization job and every thread claims chunks of it
 * (computing a chunk's field first if nobody has). The caller never waits for a helper to
 * wake up (a late helper finds the work done); it waits only for a chunk a helper is in the
 * middle of, and at the close for a helper still inside its last chunk. */
#define CHUNK_MIN 64   /* nodes: ~2 us of work, so the last chunk waited for is short */
#define CHUNKS_MAX 256 /* larger meshes get larger chunks */

enum { CH_FREE, CH_FIELD, CH_READY }; /* a chunk's field: nobody, being computed, done */

/* the fields the threads write get cache lines of their own, apart from the read-only
 * ones and from the caller's stack (no false sharing) */
#define CPD_LINE _Alignas(64)

typedef struct mag_plan {
    CPD_LINE const cpd_model *m;
    cpd_state *s;
    double theta_rad;
    const double *T_K;            /* the temperatures, node order; set before the magnetization job */
    int n;                        /* nodes evaluated (mirror_nhalf or grid.n) */
    int half;                     /* 1: the mirror half, compacted, copied to the images */
    int force;                    /* 1: the force terms too */
    const int *node;              /* node of each index: mirror_node or the identity */
    const cpd_field_cache *cache; /* the field from the interpolant in theta (piece >= 0), else exact */
    int piece;
    /* with the interpolant no kernel reads the node positions: the torque arm is made where
     * it is used (cpd_model_position_xy, the formula of cpd_model_node_positions_of) */
    double cth, sth, cx_m, cy_m;
    int chunk, nchunks;
    CPD_LINE atomic_int field_phase; /* 1 while the field job is the newest (helpers may start chunks) */
    CPD_LINE cpd_gate progress;      /* bumped when a chunk's field is ready */
    int nhelpers;                    /* solver.threads - 1 */
    CPD_LINE atomic_int field_state[CHUNKS_MAX]; /* CH_FREE, CH_FIELD, CH_READY */
    CPD_LINE atomic_int mag_taken[CHUNKS_MAX];   /* 1 once a thread has taken the chunk's |M| */
    CPD_LINE struct {
        CPD_LINE int iters; /* the largest Newton count of this thread's chunks */
    } part[CPD_THREADS_MAX];
    CPD_LINE char end; /* nothing of the caller's stack shares the last line */
} mag_plan;

static void plan_init(mag_plan *p, const cpd_model *m, cpd_state *s, double theta_rad, int half, int force)
{
    p->m = m;
    p->s = s;
    p->theta_rad = theta_rad;
    p->T_K = NULL;
    p->half = half;
    p->force = force;
    p->n = half ? m->mirror_nhalf : m->grid.n;
    p->node = half ? m->mirror_node : s->node_id;
    /* the cache holds the node list of the model's plan (the half if mirror, else the whole
     * bob; the half has fewer nodes): a plan on the other list (the whole bob of a mirror
     * model, T asymmetric) uses the exact kernel */
    p->cache = s->field_cache && cpd_field_cache_count(s->field_cache) == p->n ? s->field_cache : NULL;
    p->piece = p->cache ? cpd_field_cache_piece(s->field_cache, theta_rad) : -1;
    p->cth = cos(theta_rad), p->sth = sin(theta_rad);
    p->cx_m = m->L_m * p->sth, p->cy_m = -m->L_m * p->cth;
    const int per = (p->n + CHUNKS_MAX - 1) / CHUNKS_MAX;
    p->chunk = per > CHUNK_MIN ? 4 * ((per + 3) / 4) : CHUNK_MIN;
    p->nchunks = (p->n + p->chunk - 1) / p->chunk;
    atomic_init(&p->field_phase, 1);
    cpd_gate_init(&p->progress, 0);
    p->nhelpers = cpd_workers_count(s->workers) - 1;
    for (int k = 0; k < p->nchunks; k++) {
        atomic_init(&p->field_state[k], CH_FREE);
        atomic_init(&p->mag_taken[k], 0);
    }
    for (int t = 0; t < CPD_THREADS_MAX; t++)
        p->part[t].iters = 0;
}

static void chunk_range(const mag_plan *p, int k, int *lo, int *hi)
{
    *lo = k * p->chunk;
    *hi = *lo + p->chunk < p->n ? *lo + p->chunk : p->n;
}

/* positions at theta, B and grad B of chunk k (they depend on theta alone) */
static void field_chunk(const mag_plan *p, int k)
{
    int lo, hi;
    chunk_range(p, k, &lo, &hi);
    cpd_state *s = p->s;
    if (p->piece >= 0) {
        cpd_field_cache_eval(p->cache, p->piece, p->theta_rad, lo, hi, s->B_T, s->G_T_m);
        return;
    }
    cpd_model_node_positions_of(p->m, p->theta_rad, hi - lo, p->node + lo, s->pos_m + 3 * (size_t)lo);
    cpd_magnet_field_grad_n(&p->m->magnet, hi - lo, s->pos_m + 3 * (size_t)lo, s->B_T + 3 * (size_t)lo,
                            s->G_T_m + 9 * (size_t)lo);
}

/* compute chunk k's field unless another thread has claimed it */
static int try_field(mag_plan *p, int k)
{
    int expect = CH_FREE;
    if (!atomic_compare_exchange_strong(&p->field_state[k], &expect, CH_FIELD))
        return 0;
    field_chunk(p, k);
    atomic_store(&p->field_state[k], CH_READY);
    cpd_gate_bump(&p->progress);
    return 1;
}

static double wall_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void ensure_field(mag_plan *p, int k, int part)
{
    if (atomic_load(&p->field_state[k]) == CH_READY || try_field(p, k))
        return;
    const double t0 = part == 0 ? wall_s() : 0.0;
    for (;;) { /* another thread is computing it */
        const unsigned v = cpd_gate_get(&p->progress);
        if (atomic_load(&p->field_state[k]) == CH_READY)
            break;
        cpd_gate_wait_change(&p->progress, v);
    }
    if (part == 0)
        cpd_workers_waited(p->s->workers, wall_s() - t0);
}

/* M along B and the force terms of nodes [lo, hi): force density f = (M . grad) B_ext,
 * f_i = sum_j M_j dB_i/dx_j, times the CV volume (on the half: doubled off the plane, the
 * image's f' = R f at the same (x, y), so no f_z); eq:torque about the pivot:
 * (c(theta) + Rz r0) x f, z component. The flags are constants where it is inlined, and
 * the arrays do not overlap (restrict), so each variant is straight-line code. */
static inline __attribute__((always_inline)) void
m_and_force(const int half, const int force, const mag_plan *p, int lo, int hi, const double *restrict B,
            const double *restrict H, const double *restrict Mabs, const double *restrict G,
            const double *restrict pos, const double *restrict V, double *restrict Mv, double *restrict f)
{
    const double *restrict p0 = p->m->grid.pos0_m;
    for (int u = lo; u < hi; u++) {
        const double *b = B + 3 * u;
        const double Bmag = H[u] * CPD_MU0;
        const double sc = Bmag > 0.0 ? Mabs[u] / Bmag : 0.0;
        const double M0 = sc * b[0], M1 = sc * b[1], M2 = sc * b[2];
        double *M = Mv + 3 * u;
        M[0] = M0;
        M[1] = M1;
        M[2] = M2;
        if (force) {
            const double *g = G + 9 * u, *pp = pos + 3 * u;
            const double fx = V[u] * (g[0] * M0 + g[1] * M1 + g[2] * M2);
            const double fy = V[u] * (g[3] * M0 + g[4] * M1 + g[5] * M2);
            double *fu = f + 4 * u;
            fu[0] = fx;
            fu[1] = fy;
            fu[2] = half ? 0.0 : V[u] * (g[6] * M0 + g[7] * M1 + g[8] * M2);
            double px, py;
            if (p->piece >= 0) { /* c(theta) + Rz(theta) r0, as cpd_model_node_positions_of */
                const double *r0 = p0 + 3 * p->node[u];
                cpd_model_position_xy(p->cth, p->sth, p->cx_m, p->cy_m, r0[0], r0[1], &px, &py);
            } else {
                px = pp[0], py = pp[1];
            }
            fu[3] = px * fy - py * fx;
        }
    }
}

/* |M| (eq:tanh_approx, self-consistent along H_ext, docs/model.md §4; the previous |M| is
 * the warm start), M along B, and the force terms of chunk k; on the half, |M| and M are
 * copied to the images (M' = sign R M, R = diag(1, 1, -1)) */
static void mag_chunk(mag_plan *p, int k, int part)
{
    const cpd_model *m = p->m;
    cpd_state *s = p->s;
    int lo, hi;
    chunk_range(p, k, &lo, &hi);
    const double *T = p->T_K;
    double *Mabs = s->Mabs_A_m, *Mv = s->M_A_m;
    if (p->half) {
        for (int u = lo; u < hi; u++) {
            const int i = p->node[u];
            s->half_T_K[u] = p->T_K[i];
            s->half_Mabs_A_m[u] = s->Mabs_A_m[i];
        }
        T = s->half_T_K;
        Mabs = s->half_Mabs_A_m;
        Mv = s->half_M_A_m;
    }
    double *H = s->H_A_m;
    cpd_magnet_field_H_n(hi - lo, s->B_T + 3 * (size_t)lo, H + lo);
    int it = 0;
    cpd_magnetization_solve_n(&m->law, hi - lo, T + lo, H + lo, Mabs + lo, &it);
    if (it > p->part[part].iters)
        p->part[part].iters = it;
    const double *V = p->half ? m->mirror_wV_m3 : m->grid.volume_m3;
    const double *B = s->B_T, *G = s->G_T_m, *pos = s->pos_m;
    if (p->half && p->force)
        m_and_force(1, 1, p, lo, hi, B, H, Mabs, G, pos, V, Mv, s->f_terms);
    else if (p->force)
        m_and_force(0, 1, p, lo, hi, B, H, Mabs, G, pos, V, Mv, s->f_terms);
    else
        m_and_force(p->half, 0, p, lo, hi, B, H, Mabs, G, pos, V, Mv, s->f_terms);
    if (!p->half)
        return;
    const double sg = m->mirror_sign;
    for (int u = lo; u < hi; u++) {
        const int i = p->node[u], kk = m->mirror_of[i];
        const double *M = Mv + 3 * u;
        double *Mi = s->M_A_m + 3 * i, *Mk = s->M_A_m + 3 * kk;
        s->Mabs_A_m[i] = s->Mabs_A_m[kk] = Mabs[u];
        Mi[0] = M[0], Mi[1] = M[1], Mi[2] = M[2];
        if (kk != i)
            Mk[0] = sg * M[0], Mk[1] = sg * M[1], Mk[2] = -sg * M[2];
    }
}

static int take_mag(mag_plan *p, int k)
{
    int expect = 0;
    return atomic_compare_exchange_strong(&p->mag_taken[k], &expect, 1);
}

/* The caller takes chunks from the front, helpers from the back, until they meet: a
 * helper magnetizes the chunks whose field it computed during the thermal solve, so their
 * B, grad B and positions (15 doubles a node) stay in its core's cache, and each side
 * keeps about the same chunks step after step. */
static void run_mag(mag_plan *p, int part)
{
    if (part == 0) {
        for (int k = 0; k < p->nchunks && take_mag(p, k); k++) {
            ensure_field(p, k, part);
            mag_chunk(p, k, part);
        }
        return;
    }
    for (int k = p->nchunks - 1; k >= 0; k--) {
        if (!take_mag(p, k)) {
            if (p->nhelpers == 1)
                break; /* the caller's side from here down */
            continue;  /* perhaps another helper's */
        }
        ensure_field(p, k, part);
        mag_chunk(p, k, part);
    }
}

/* the helpers' jobs: the field alone, from the back, until the magnetization job is
 * posted; the magnetization */
static void field_job(void *ctx, int part)
{
    mag_plan *p = ctx;
    (void)part;
    for (int k = p->nchunks - 1; k >= 0 && atomic_load(&p->field_phase); k--)
        try_field(p, k);
}

static void mag_job(void *ctx, int part)
{
    run_mag(ctx, part);
}

/* the magnetization once T is set (with the helpers, if any), then the close; F and tau
 * summed in node order */
static void finish_plan(mag_plan *p, const double *T_K, double F_N[3], double *tau_z_Nm)
{
    cpd_state *s = p->s;
    p->T_K = T_K;
    atomic_store(&p->field_phase, 0);
    if (s->workers)
        cpd_workers_post(s->workers, mag_job, p);
    run_mag(p, 0);
    if (s->workers)
        cpd_workers_close(s->workers);
    int itmax = 0;
    for (int t = 0; t < cpd_workers_count(s->workers); t++)
        itmax = p->part[t].iters > itmax ? p->part[t].iters : itmax;
    s->diag.mag_iterations_max = itmax;
    if (!p->force)
        return;
    double Fx = 0.0, Fy = 0.0, Fz = 0.0, tz = 0.0;
    for (int u = 0; u < p->n; u++) {
        const double *f = s->f_terms + 4 * u;
        Fx += f[0];
        Fy += f[1];
        Fz += f[2];
        tz += f[3];
    }
    F_N[0] = Fx;
    F_N[1] = Fy;
    F_N[2] = p->half ? 0.0 : Fz;
    *tau_z_Nm = tz;
}

/* a plan started and finished here (no field computed early) */
static void run_plan(const cpd_model *m, cpd_state *s, double theta_rad, const double *T_K, int half,
                     int force, double F_N[3], double *tau_z_Nm)
{
    mag_plan p;
    plan_init(&p, m, s, theta_rad, half, force);
    finish_plan(&p, T_K, F_N, tau_z_Nm);
}

static void magnet_off(const cpd_model *m, cpd_state *s, double F_N[3], double *tau_z_Nm)
{
    const size_t n = (size_t)m->grid.n;
    memset(s->M_A_m, 0, sizeof(double) * 3 * n);
    memset(s->Mabs_A_m, 0, sizeof(double) * n);
    s->diag.mag_iterations_max = 0;
    F_N[0] = F_N[1] = F_N[2] = 0.0;
    *tau_z_Nm = 0.0;
}

void cpd_step_magnetize(const cpd_model *m, cpd_state *s, double theta_rad, const double *T_K)
{
    double F[3], tau;
    if (!m->magnet_on)
        magnet_off(m, s, F, &tau);
    else
        run_plan(m, s, theta_rad, T_K, 0, 0, F, &tau);
}

/* docs/model.md §5 "Mirror symmetry": 1 when the model is mirror-symmetric and T is too
 * (every node's T within CPD_MIRROR_T_TOL_K of its image's), so the half suffices */
static int mirror_holds(const cpd_model *m, cpd_state *s, const double *T_K)
{
    if (!m->mirror)
        return 0;
    double asym = 0.0;
    for (int u = 0; u < m->mirror_nhalf; u++) {
        const int i = m->mirror_node[u];
        const double d = fabs(T_K[i] - T_K[m->mirror_of[i]]);
        asym = d > asym || d != d ? d : asym;
    }
    if (asym > s->diag.mirror_T_asym_K || asym != asym)
        s->diag.mirror_T_asym_K = asym;
    if (!(asym <= CPD_MIRROR_T_TOL_K)) {
        s->diag.mirror_full_evals++;
        return 0;
    }
    return 1;
}

/* the step's magnetics at theta with T: on the half when the model and T are
 * mirror-symmetric; early is the plan posted at the start of the step, or NULL. T_sym = 1:
 * T was just written by a thermal step on the half or the quarter, which gives each node's
 * image the node's own value, so T is symmetric bit for bit and the check is skipped */
static void step_magnetics(const cpd_model *m, cpd_state *s, double theta_rad, const double *T_K, int T_sym,
                           double F_N[3], double *tau_z_Nm, mag_plan *early)
{
    if (!m->magnet_on) {
        magnet_off(m, s, F_N, tau_z_Nm);
        return;
    }
    const int half = m->mirror && T_sym ? 1 : mirror_holds(m, s, T_K);
    if (early && early->half == half) {
        finish_plan(early, T_K, F_N, tau_z_Nm);
        return;
    }
    if (early) /* a field computed early on the half is of no use here: recomputed whole */
        cpd_workers_close(s->workers);
    run_plan(m, s, theta_rad, T_K, half, 1, F_N, tau_z_Nm);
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

/* the implicit thermal solve: T^{n+1} (docs/model.md §3) and its heat balance; *T_sym = 1
 * when it was solved on the half or the quarter (T^{n+1} mirror-symmetric bit for bit) */
static cpd_status thermal_part(const cpd_model *m, cpd_state *s, int *T_sym)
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
        .quarter = m->thermal_quarter,
    };
    cpd_thermal_energy e;
    cpd_status st = cpd_thermal_step(s->thermal, &bc, s->T_K, s->T_new_K, &e);
    if (st.code)
        return st;
    *T_sym = e.mirror_half;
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
    d->thermal_quarter_solves += e.mirror_quarter;
    return cpd_ok();
}

cpd_status cpd_step(const cpd_model *m, cpd_state *s)
{
    const double t0 = now_s(s);
    const double th = s->theta_rad, om = s->omega_rad_s;
    cpd_diag *d = &s->diag;
    /* with helpers, the field at theta_n on them while this thread solves T (file comment
     * of the chunks above); the plan lives until the magnetics below have closed it */
    mag_plan early;
    const int posted = s->workers && m->magnet_on;
    if (posted) {
        plan_init(&early, m, s, th, m->mirror, 1);
        cpd_workers_post(s->workers, field_job, &early);
    }
    /* 1. heater and convection from (theta_n, omega_n) */
    d->heater_on = cpd_model_heater_on(m, th);
    cpd_status st = cpd_convection_update(m, th, om, s->h_W_m2K, &d->h_mean_W_m2K, &d->Re_max);
    /* 2. implicit thermal solve: T^{n+1} */
    int T_sym = 0;
    if (!st.code)
        st = thermal_part(m, s, &T_sym);
    if (st.code) {
        if (posted) /* the helpers write the state: closed also on failure */
            cpd_workers_close(s->workers);
        return st;
    }
    const double t1 = now_s(s);
    /* 3. magnetization at theta_n with T^{n+1}, force and torque */
    step_magnetics(m, s, th, s->T_K, T_sym, d->F_mag_N, &d->tau_mag_Nm, posted ? &early : NULL);
    const double t2 = now_s(s), t3 = t2;
    /* 4. mechanical update with the torque held over the step */
    if (!m->locked) {
        cpd_pendulum_step(&m->pend, d->tau_mag_Nm, m->dt_s, &s->theta_rad, &s->omega_rad_s);
        if (m->scheme == CPD_SCHEME_HEUN) {
            /* stricter option (never the default, docs/model.md §5): the torque at the
             * predicted theta_{n+1}, averaged with tau(theta_n) (trapezoid), held over
             * a repeated step; second order in the magnetic forcing */
            double F1[3], tau1;
            step_magnetics(m, s, s->theta_rad, s->T_K, T_sym, F1, &tau1, NULL);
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
