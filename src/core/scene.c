/* (model, state) -> cpd_scene: the GL-free snapshot the renderer draws (docs/style.md §3.2),
 * and its freeing. */
#include "curiepend/scene.h"

#include "curiepend/model.h"
#include "curiepend/state.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define KELVIN 273.15

static cpd_status ensure(float **p, size_t count)
{
    float *q = realloc(*p, sizeof(float) * (count ? count : 1));
    if (!q)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory for the scene");
    *p = q;
    return cpd_ok();
}

static cpd_status alloc_fields(const cpd_grid *g, cpd_scene *scn)
{
    if (scn->ngamma == g->ngamma && scn->nphi == g->nphi && scn->nr == g->nr && scn->surface_T_C)
        return cpd_ok();
    const size_t ns = (size_t)g->ngamma * g->nphi, nsl = (size_t)g->nr * g->nphi;
    cpd_status st = ensure(&scn->surface_T_C, ns);
    if (!st.code)
        st = ensure(&scn->surface_M_A_m, ns);
    if (!st.code)
        st = ensure(&scn->slice_T_C, nsl);
    if (!st.code)
        st = ensure(&scn->slice_M_A_m, nsl);
    if (!st.code)
        st = ensure(&scn->volume_T_C, ns * (size_t)g->nr);
    if (!st.code)
        st = ensure(&scn->volume_M_A_m, ns * (size_t)g->nr);
    if (st.code)
        return st;
    scn->ngamma = g->ngamma;
    scn->nphi = g->nphi;
    scn->nr = g->nr;
    return cpd_ok();
}

/* value at shell i, polar row j (0 = north pole .. ngamma-1 = south pole), column k */
static double node_value(const cpd_grid *g, const double *v, int i, int j, int k)
{
    if (i == 0)
        return v[0];
    if (j == 0)
        return v[cpd_grid_pole(g, i, 0)];
    if (j == g->ngamma - 1)
        return v[cpd_grid_pole(g, i, 1)];
    return v[cpd_grid_ring(g, i, j, k)];
}

/* the plane of motion is material z = 0, gamma = pi/2: a ring when ngamma is odd,
 * otherwise midway between the two rings next to it */
static double slice_value(const cpd_grid *g, const double *v, int i, int k)
{
    const int ng = g->ngamma;
    if (ng % 2 == 1)
        return node_value(g, v, i, (ng - 1) / 2, k);
    return 0.5 * (node_value(g, v, i, ng / 2 - 1, k) + node_value(g, v, i, ng / 2, k));
}

static void fill_fields(const cpd_model *m, const cpd_state *s, cpd_scene *scn)
{
    const cpd_grid *g = &m->grid;
    for (int j = 0; j < g->ngamma; j++)
        for (int k = 0; k < g->nphi; k++) {
            const size_t o = (size_t)j * g->nphi + k;
            scn->surface_T_C[o] = (float)(node_value(g, s->T_K, g->nr - 1, j, k) - KELVIN);
            scn->surface_M_A_m[o] = (float)node_value(g, s->Mabs_A_m, g->nr - 1, j, k);
        }
    for (int i = 0; i < g->nr; i++)
        for (int k = 0; k < g->nphi; k++) {
            const size_t o = (size_t)i * g->nphi + k;
            scn->slice_T_C[o] = (float)(slice_value(g, s->T_K, i, k) - KELVIN);
            scn->slice_M_A_m[o] = (float)slice_value(g, s->Mabs_A_m, i, k);
        }
    for (int i = 0; i < g->nr; i++)
        for (int j = 0; j < g->ngamma; j++)
            for (int k = 0; k < g->nphi; k++) {
                const size_t o = ((size_t)i * g->ngamma + j) * g->nphi + k;
                scn->volume_T_C[o] = (float)(node_value(g, s->T_K, i, j, k) - KELVIN);
                scn->volume_M_A_m[o] = (float)node_value(g, s->Mabs_A_m, i, j, k);
            }
}

static cpd_status push_history(const cpd_state *s, cpd_scene *scn)
{
    if (scn->nhist == scn->hist_cap) {
        const int cap = scn->hist_cap ? 2 * scn->hist_cap : 1024;
        cpd_status st = ensure(&scn->hist_t_s, (size_t)cap);
        if (!st.code)
            st = ensure(&scn->hist_theta_deg, (size_t)cap);
        if (st.code)
            return st;
        scn->hist_cap = cap;
    }
    scn->hist_t_s[scn->nhist] = (float)s->t_s;
    scn->hist_theta_deg[scn->nhist] = (float)(s->theta_rad * 180.0 / M_PI);
    scn->nhist++;
    return cpd_ok();
}

static void fill_geometry(const cpd_model *m, const cpd_state *s, cpd_scene *scn)
{
    scn->theta_rad = s->theta_rad;
    scn->L_m = m->L_m;
    scn->bob_radius_m = m->R_m;
    scn->bob_center_m[0] = m->L_m * sin(s->theta_rad);
    scn->bob_center_m[1] = -m->L_m * cos(s->theta_rad);
    scn->bob_center_m[2] = 0.0;
    memcpy(scn->magnet_center_m, m->magnet.center_m, sizeof scn->magnet_center_m);
    memcpy(scn->magnet_half_m, m->magnet.half_m, sizeof scn->magnet_half_m);
    scn->magnet_tilt_rad = m->magnet.tilt_rad;
    const double J = sqrt(m->magnet.J_T[0] * m->magnet.J_T[0] + m->magnet.J_T[1] * m->magnet.J_T[1] +
                          m->magnet.J_T[2] * m->magnet.J_T[2]);
    for (int i = 0; i < 3; i++)
        scn->magnet_dir[i] = J > 0.0 ? m->magnet.J_T[i] / J : 0.0;
    scn->magnet_on = m->magnet_on;
    scn->heater_min_rad = m->heater_min_rad;
    scn->heater_max_rad = m->heater_max_rad;
    scn->heater_on = s->diag.heater_on;
    scn->heater_present = m->heater_present;
}

void cpd_scene_fit_range(double lo, double hi, double min_span, int nonneg, float out[2])
{
    if (!(hi - lo >= min_span)) {
        double a = 0.5 * (lo + hi) - 0.5 * min_span;
        if (nonneg && a < 0.0)
            a = 0.0;
        lo = a;
        hi = a + min_span;
    }
    out[0] = (float)lo;
    out[1] = (float)hi;
}

void cpd_scene_set_run_ranges(cpd_scene *scn, const double T_K[2], const double Mabs_A_m[2],
                              const double theta_rad[2])
{
    /* kelvin -> Celsius exactly as the fields are converted (fill_fields), so the extreme
     * node's float value equals the range's end */
    scn->run_T_C[0] = T_K[0] - KELVIN;
    scn->run_T_C[1] = T_K[1] - KELVIN;
    scn->run_M_A_m[0] = Mabs_A_m[0];
    scn->run_M_A_m[1] = Mabs_A_m[1];
    scn->run_theta_deg[0] = theta_rad[0] * 180.0 / M_PI;
    scn->run_theta_deg[1] = theta_rad[1] * 180.0 / M_PI;
    scn->run_set = 1;
}

/* output.T_range / M_range (README "Frames"): span and fixed from the model; frame from
 * this state's nodes; run from the caller's extremes over the whole run */
static void fill_ranges(const cpd_model *m, const cpd_state *s, cpd_scene *scn)
{
    const cpd_scenario *sc = &m->sc;
    double T[2] = { m->scene_T_range_C[0], m->scene_T_range_C[1] };
    double M[2] = { m->scene_M_range_A_m[0], m->scene_M_range_A_m[1] };
    if (sc->T_range == CPD_RANGE_FRAME)
        T[0] = s->diag.T_min_K - KELVIN, T[1] = s->diag.T_max_K - KELVIN;
    else if (sc->T_range == CPD_RANGE_RUN && scn->run_set)
        T[0] = scn->run_T_C[0], T[1] = scn->run_T_C[1];
    if (sc->M_range == CPD_RANGE_FRAME) {
        M[0] = INFINITY, M[1] = -INFINITY;
        for (int i = 0; i < m->grid.n; i++)
            M[0] = fmin(M[0], s->Mabs_A_m[i]), M[1] = fmax(M[1], s->Mabs_A_m[i]);
    } else if (sc->M_range == CPD_RANGE_RUN && scn->run_set)
        M[0] = scn->run_M_A_m[0], M[1] = scn->run_M_A_m[1];
    cpd_scene_fit_range(T[0], T[1], CPD_SCENE_T_SPAN_MIN_K, 0, scn->T_range_C);
    cpd_scene_fit_range(M[0], M[1], CPD_SCENE_M_SPAN_MIN_A_M, 1, scn->M_range_A_m);
}

/* the strip chart's axis: the run's theta extremes when known, else the history's
 * (kept up to date with each new row: a long run's history is not scanned per frame) */
static void fill_theta_range(cpd_scene *scn)
{
    if (scn->run_set) {
        scn->theta_range_deg[0] = (float)scn->run_theta_deg[0];
        scn->theta_range_deg[1] = (float)scn->run_theta_deg[1];
        return;
    }
    const float th = scn->hist_theta_deg[scn->nhist - 1];
    if (scn->nhist == 1 || th < scn->theta_range_deg[0])
        scn->theta_range_deg[0] = th;
    if (scn->nhist == 1 || th > scn->theta_range_deg[1])
        scn->theta_range_deg[1] = th;
}

static void fill_hud(const cpd_model *m, const cpd_state *s, cpd_scene *scn)
{
    scn->Tc_C = m->law.Tc_K - KELVIN;
    scn->t_s = s->t_s;
    scn->t_end_s = (double)m->nsteps * m->dt_s;
    scn->omega_rad_s = s->omega_rad_s;
    scn->T_min_C = s->diag.T_min_K - KELVIN;
    scn->T_max_C = s->diag.T_max_K - KELVIN;
    scn->T_mean_C = s->diag.T_mean_K - KELVIN;
    scn->tau_mag_Nm = s->diag.tau_mag_Nm;
}

cpd_status cpd_scene_update(const cpd_model *m, const cpd_state *s, cpd_scene *scn)
{
    cpd_status st = alloc_fields(&m->grid, scn);
    if (st.code)
        return st;
    fill_geometry(m, s, scn);
    fill_fields(m, s, scn);
    fill_ranges(m, s, scn);
    fill_hud(m, s, scn);
    st = push_history(s, scn);
    if (!st.code)
        fill_theta_range(scn);
    return st;
}

/* n floats of src into *dst (reallocated; NULL src: NULL) */
static cpd_status copy_floats(float **dst, const float *src, size_t n)
{
    if (!src) {
        free(*dst);
        *dst = NULL;
        return cpd_ok();
    }
    cpd_status st = ensure(dst, n);
    if (!st.code)
        memcpy(*dst, src, sizeof(float) * n);
    return st;
}

cpd_status cpd_scene_copy(const cpd_scene *src, cpd_scene *dst)
{
    /* every array of the struct, with its length; the rest are plain values */
    float **mine[8] = { &dst->surface_T_C, &dst->surface_M_A_m, &dst->slice_T_C, &dst->slice_M_A_m,
                        &dst->volume_T_C,  &dst->volume_M_A_m,  &dst->hist_t_s,  &dst->hist_theta_deg };
    float *keep[8];
    for (int i = 0; i < 8; i++)
        keep[i] = *mine[i];
    *dst = *src;
    for (int i = 0; i < 8; i++)
        *mine[i] = keep[i];
    const size_t ns = (size_t)src->ngamma * src->nphi, nsl = (size_t)src->nr * src->nphi;
    const float *theirs[8] = { src->surface_T_C, src->surface_M_A_m, src->slice_T_C, src->slice_M_A_m,
                               src->volume_T_C,  src->volume_M_A_m,  src->hist_t_s,  src->hist_theta_deg };
    const size_t n[8] = {
        ns, ns, nsl, nsl, ns * src->nr, ns * src->nr, (size_t)src->nhist, (size_t)src->nhist
    };
    cpd_status st = cpd_ok();
    for (int i = 0; i < 8 && !st.code; i++)
        st = copy_floats(mine[i], theirs[i], n[i]);
    /* the history holds nhist rows; the next update of the copy grows it from there */
    dst->hist_cap = dst->hist_t_s ? (src->nhist ? src->nhist : 1) : 0;
    if (st.code)
        cpd_scene_destroy(dst);
    return st;
}

void cpd_scene_destroy(cpd_scene *s)
{
    if (!s)
        return;
    free(s->surface_T_C);
    free(s->surface_M_A_m);
    free(s->slice_T_C);
    free(s->slice_M_A_m);
    free(s->volume_T_C);
    free(s->volume_M_A_m);
    free(s->hist_t_s);
    free(s->hist_theta_deg);
    memset(s, 0, sizeof *s);
}
