/* The synthetic test scene (scene_fixture.h); default paper geometry, docs/model.md §1. */
#include "scene_fixture.h"

#include "curiepend/model.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define PI_D 3.14159265358979323846 /* M_PI is not in strict C11/POSIX */

static float *filled(int n, float v)
{
    float *a = malloc((size_t)n * sizeof *a);
    if (a)
        for (int i = 0; i < n; i++)
            a[i] = v;
    return a;
}

cpd_status cpd_test_scene_uniform(int nr, int ngamma, int nphi, double theta_rad, float T_C, float M_A_m,
                                  cpd_scene *s)
{
    if (!s)
        return cpd_error(CPD_ERR_INPUT, "cpd_test_scene_uniform: scene is NULL");
    memset(s, 0, sizeof *s);
    if (nr < 2 || ngamma < 3 || nphi < 3)
        return cpd_error(CPD_ERR_INPUT,
                         "cpd_test_scene_uniform: grid nr=%d ngamma=%d nphi=%d too small (need >= 2, 3, 3)",
                         nr, ngamma, nphi);

    /* default paper geometry (the built-in scenario: rod 0.1 m + R 0.015 m, 5 cm cube at
     * 30 deg, gap 1 cm), the magnet placed by the model's own rule (docs/model.md §1) */
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    const double R_m = sc.radius_m, L_m = sc.rod_length_m + R_m;
    cpd_magnet mag;
    double d_m;
    const cpd_status st = cpd_model_magnet_for_gap(&sc, L_m, R_m, sc.gap_m, &mag, &d_m);
    if (st.code)
        return st;
    s->theta_rad = theta_rad;
    s->L_m = L_m;
    s->bob_radius_m = R_m;
    s->bob_center_m[0] = L_m * sin(theta_rad);
    s->bob_center_m[1] = -L_m * cos(theta_rad);
    memcpy(s->magnet_half_m, mag.half_m, sizeof s->magnet_half_m);
    memcpy(s->magnet_center_m, mag.center_m, sizeof s->magnet_center_m);
    s->magnet_tilt_rad = mag.tilt_rad;
    s->magnet_dir[1] = 1.0; /* +y, docs/model.md §1 */
    s->magnet_on = 1;
    s->heater_min_rad = sc.theta_min_deg * PI_D / 180.0;
    s->heater_max_rad = sc.theta_max_deg * PI_D / 180.0;
    s->heater_present = 1;
    s->heater_on = theta_rad >= s->heater_min_rad && theta_rad <= s->heater_max_rad;

    s->ngamma = ngamma;
    s->nphi = nphi;
    s->nr = nr;
    s->surface_T_C = filled(ngamma * nphi, T_C);
    s->surface_M_A_m = filled(ngamma * nphi, M_A_m);
    s->slice_T_C = filled(nr * nphi, T_C);
    s->slice_M_A_m = filled(nr * nphi, M_A_m);
    s->volume_T_C = filled(nr * ngamma * nphi, T_C);
    s->volume_M_A_m = filled(nr * ngamma * nphi, M_A_m);
    if (!s->surface_T_C || !s->surface_M_A_m || !s->slice_T_C || !s->slice_M_A_m || !s->volume_T_C ||
        !s->volume_M_A_m) {
        cpd_scene_destroy(s);
        return cpd_error(CPD_ERR_RUNTIME, "cpd_test_scene_uniform: out of memory");
    }

    /* fixed colour ranges: ambient-ish to above the Curie point; 0 to Ms0 (docs/model.md §8) */
    s->T_range_C[0] = 20.0f;
    s->T_range_C[1] = 380.0f;
    s->M_range_A_m[0] = 0.0f;
    s->M_range_A_m[1] = 5.1e5f;
    s->Tc_C = sc.Tc_C;

    s->t_s = 0.0;
    s->t_end_s = 20.0;
    s->omega_rad_s = 0.0;
    s->T_min_C = s->T_max_C = s->T_mean_C = T_C;
    s->tau_mag_Nm = 0.0;
    return cpd_ok();
}

void cpd_test_scene_theta_range(cpd_scene *s)
{
    for (int i = 0; i < s->nhist; i++) {
        const float th = s->hist_theta_deg[i];
        if (i == 0 || th < s->theta_range_deg[0])
            s->theta_range_deg[0] = th;
        if (i == 0 || th > s->theta_range_deg[1])
            s->theta_range_deg[1] = th;
    }
}

void cpd_test_scene_volume_from_slice(cpd_scene *s)
{
    for (int i = 0; i < s->nr; i++)
        for (int j = 0; j < s->ngamma; j++)
            for (int k = 0; k < s->nphi; k++) {
                const size_t o = ((size_t)i * s->ngamma + j) * s->nphi + k;
                s->volume_T_C[o] = s->slice_T_C[i * s->nphi + k];
                s->volume_M_A_m[o] = s->slice_M_A_m[i * s->nphi + k];
            }
}
