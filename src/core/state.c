/* The mutable state of a run: allocation, the initial condition, summaries (state.h). */
#include "curiepend/state.h"

#include "curiepend/convection.h"
#include "curiepend/field_cache.h"
#include "curiepend/step.h"
#include "workers.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void cpd_state_summarize(const cpd_model *m, cpd_state *s)
{
    const cpd_grid *g = &m->grid;
    double tmin = INFINITY, tmax = -INFINITY, tv = 0.0, mv = 0.0, v = 0.0;
    for (int i = 0; i < g->n; i++) {
        const double T = s->T_K[i], V = g->volume_m3[i];
        if (T < tmin)
            tmin = T;
        if (T > tmax)
            tmax = T;
        tv += T * V;
        mv += s->Mabs_A_m[i] * V;
        v += V;
    }
    s->diag.T_min_K = tmin;
    s->diag.T_max_K = tmax;
    s->diag.T_mean_K = tv / v;
    s->diag.M_mean_A_m = mv / v;
    s->diag.T_center_K = s->T_K[0];
    s->diag.tau_gravity_Nm = -m->pend.mgL_Nm * sin(s->theta_rad);
}

static void *xcalloc(size_t n, size_t size, int *fail)
{
    void *p = calloc(n ? n : 1, size);
    if (!p)
        *fail = 1;
    return p;
}

static int alloc_arrays(const cpd_model *m, cpd_state *s)
{
    const size_t n = (size_t)m->grid.n;
    int fail = 0;
    s->T_K = xcalloc(n, sizeof(double), &fail);
    s->T_new_K = xcalloc(n, sizeof(double), &fail);
    s->H_A_m = xcalloc(n, sizeof(double), &fail);
    s->M_A_m = xcalloc(3 * n, sizeof(double), &fail);
    s->Mabs_A_m = xcalloc(n, sizeof(double), &fail);
    s->h_W_m2K = xcalloc((size_t)m->grid.nsurf, sizeof(double), &fail);
    s->pos_m = xcalloc(3 * n, sizeof(double), &fail);
    s->B_T = xcalloc(3 * n, sizeof(double), &fail);
    s->G_T_m = xcalloc(9 * n, sizeof(double), &fail);
    s->half_T_K = xcalloc(n, sizeof(double), &fail);
    s->half_Mabs_A_m = xcalloc(n, sizeof(double), &fail);
    s->half_M_A_m = xcalloc(3 * n, sizeof(double), &fail);
    s->f_terms = xcalloc(4 * n, sizeof(double), &fail);
    s->node_id = xcalloc(n, sizeof(int), &fail);
    for (size_t i = 0; !fail && i < n; i++)
        s->node_id[i] = (int)i;
    return !fail;
}

cpd_status cpd_state_init(const cpd_model *m, cpd_state *s)
{
    const size_t n = (size_t)m->grid.n;
    s->step = 0;
    s->t_s = 0.0;
    memset(&s->diag, 0, sizeof s->diag);
    memset(s->prof_s, 0, sizeof s->prof_s);
    for (size_t i = 0; i < n; i++)
        s->T_K[i] = m->T0_K;
    /* |M| = 0 is the first warm start of the magnetization solve */
    memset(s->Mabs_A_m, 0, sizeof(double) * n);
    memset(s->M_A_m, 0, sizeof(double) * 3 * n);
    s->theta_rad = m->theta0_rad;
    s->omega_rad_s = m->omega0_rad_s;
    cpd_diag *d = &s->diag;
    const cpd_status st =
        cpd_convection_update(m, s->theta_rad, s->omega_rad_s, s->h_W_m2K, &d->h_mean_W_m2K, &d->Re_max);
    if (st.code)
        return st;
    d->heater_on = cpd_model_heater_on(m, s->theta_rad);
    cpd_step_magnetics(m, s, s->theta_rad, s->T_K, d->F_mag_N, &d->tau_mag_Nm);
    cpd_state_summarize(m, s);
    return cpd_ok();
}

/* the reference factorization uses the at-rest h and the initial temperature: the
 * per-step surface diagonal differs from it by a tiny fraction of C/dt */
static cpd_status create_thermal(const cpd_model *m, cpd_state *s)
{
    double hmean = 0.0, remax = 0.0;
    const cpd_status st =
        cpd_convection_update(m, m->theta0_rad, m->omega0_rad_s, s->h_W_m2K, &hmean, &remax);
    if (st.code)
        return st;
    const cpd_thermal_params tp = {
        .rho_cp_J_m3K = m->rho_cp_J_m3K,
        .k_W_mK = m->k_W_mK,
        .dt_s = m->dt_s,
        .h_ref_W_m2K = hmean,
        .T_ref_K = m->T0_K,
        .emissivity = m->emissivity,
        .cg_rtol = m->cg_rtol,
        .cg_max_iter = m->cg_max_iter,
    };
    return cpd_thermal_create(&m->grid, &tp, &s->thermal);
}

static cpd_status state_create(const cpd_model *m, int with_thermal, cpd_state *s)
{
    memset(s, 0, sizeof *s);
    if (!alloc_arrays(m, s)) {
        cpd_state_destroy(s);
        return cpd_error(CPD_ERR_RUNTIME, "out of memory for the state of %d nodes", m->grid.n);
    }
    cpd_status st = with_thermal ? create_thermal(m, s) : cpd_ok();
    if (!st.code && m->threads > 1)
        st = cpd_workers_create(m->threads, &s->workers);
    if (!st.code && with_thermal) { /* a stepped run revisits theta; sweeps and static states do not */
        const cpd_field_cache_opts o = cpd_field_cache_defaults(m->field_cache_MiB);
        st = cpd_field_cache_create(m, &o, &s->field_cache);
    }
    if (!st.code)
        st = cpd_state_init(m, s);
    if (st.code)
        cpd_state_destroy(s);
    return st;
}

cpd_status cpd_state_create(const cpd_model *m, cpd_state *out)
{
    return state_create(m, 1, out);
}

cpd_status cpd_state_create_static(const cpd_model *m, cpd_state *out)
{
    return state_create(m, 0, out);
}

void cpd_state_destroy(cpd_state *s)
{
    if (s->thermal)
        cpd_thermal_destroy(s->thermal);
    cpd_workers_destroy(s->workers);
    free(s->T_K);
    free(s->T_new_K);
    free(s->H_A_m);
    free(s->M_A_m);
    free(s->Mabs_A_m);
    free(s->h_W_m2K);
    free(s->pos_m);
    free(s->B_T);
    free(s->G_T_m);
    free(s->half_T_K);
    free(s->half_Mabs_A_m);
    free(s->half_M_A_m);
    free(s->f_terms);
    free(s->node_id);
    cpd_field_cache_destroy(s->field_cache);
    memset(s, 0, sizeof *s);
}
