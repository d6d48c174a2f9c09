/* Scene snapshots: freeing, and the synthetic uniform scene used by tests and golden
 * images (default paper geometry, MODEL.md §1). */
#include "curiepend/scene.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define PI_D 3.14159265358979323846 /* M_PI is not in strict C11/POSIX */

void cpd_scene_destroy(cpd_scene *s)
{
    if (!s) return;
    free(s->surface_T_C);
    free(s->surface_M_A_m);
    free(s->slice_T_C);
    free(s->slice_M_A_m);
    free(s->hist_t_s);
    free(s->hist_theta_deg);
    memset(s, 0, sizeof *s);
}

/* distance from point p to the box (centre c, half sizes h, rotated by tilt about z) */
static double point_box_distance_m(const double p[3], const double c[3], const double h[3], double tilt_rad)
{
    const double dx = p[0] - c[0], dy = p[1] - c[1], dz = p[2] - c[2];
    /* into the magnet frame: rotate by -tilt */
    const double ct = cos(tilt_rad), st = sin(tilt_rad);
    const double q[3] = {ct * dx + st * dy, -st * dx + ct * dy, dz};
    double d2 = 0.0;
    for (int i = 0; i < 3; i++) {
        const double e = fabs(q[i]) - h[i];
        if (e > 0.0) d2 += e * e;
    }
    return sqrt(d2);
}

/* Magnet centre distance from O along the theta_m ray such that, at theta = theta_m, the
 * bob surface is gap_m from the magnet surface (MODEL.md §1: computed, not approximated).
 * The distance grows monotonically with the centre distance, so bisection is safe. */
static double magnet_ray_distance_m(double L_m, double R_m, const double half_m[3], double tilt_rad,
                                    double angle_rad, double gap_m)
{
    const double u[3] = {sin(angle_rad), -cos(angle_rad), 0.0};
    const double bob[3] = {L_m * u[0], L_m * u[1], 0.0};
    double lo = L_m, hi = L_m + R_m + gap_m + 2.0 * (half_m[0] + half_m[1] + half_m[2]);
    for (int it = 0; it < 200 && hi - lo > 1e-15; it++) {
        const double mid = 0.5 * (lo + hi);
        const double c[3] = {mid * u[0], mid * u[1], 0.0};
        if (point_box_distance_m(bob, c, half_m, tilt_rad) - R_m < gap_m) lo = mid;
        else hi = mid;
    }
    return 0.5 * (lo + hi);
}

static float *filled(int n, float v)
{
    float *a = malloc((size_t)n * sizeof *a);
    if (a) for (int i = 0; i < n; i++) a[i] = v;
    return a;
}

cpd_status cpd_scene_make_uniform(cpd_scene *s, int nr, int ngamma, int nphi, double theta_rad,
                                  float T_C, float M_A_m)
{
    if (!s) return cpd_error(CPD_ERR_INPUT, "cpd_scene_make_uniform: scene is NULL");
    memset(s, 0, sizeof *s);
    if (nr < 2 || ngamma < 3 || nphi < 3)
        return cpd_error(CPD_ERR_INPUT, "cpd_scene_make_uniform: grid nr=%d ngamma=%d nphi=%d too small (need >= 2, 3, 3)",
                         nr, ngamma, nphi);

    /* default paper geometry: rod 0.1 m + R 0.015 m, 5 cm cube at 30 deg, gap 1 cm */
    const double R_m = 0.015, L_m = 0.1 + R_m, angle_rad = 30.0 * PI_D / 180.0, gap_m = 0.01;
    s->theta_rad = theta_rad;
    s->L_m = L_m;
    s->bob_radius_m = R_m;
    s->bob_center_m[0] = L_m * sin(theta_rad);
    s->bob_center_m[1] = -L_m * cos(theta_rad);
    for (int i = 0; i < 3; i++) s->magnet_half_m[i] = 0.025;
    s->magnet_tilt_rad = 0.0;
    const double d_m = magnet_ray_distance_m(L_m, R_m, s->magnet_half_m, s->magnet_tilt_rad, angle_rad, gap_m);
    s->magnet_center_m[0] = d_m * sin(angle_rad);
    s->magnet_center_m[1] = -d_m * cos(angle_rad);
    s->magnet_dir[1] = 1.0; /* +y, MODEL.md §1 */
    s->magnet_on = 1;
    s->heater_min_rad = 20.0 * PI_D / 180.0;
    s->heater_max_rad = 40.0 * PI_D / 180.0;
    s->heater_present = 1;
    s->heater_on = theta_rad >= s->heater_min_rad && theta_rad <= s->heater_max_rad;

    s->ngamma = ngamma;
    s->nphi = nphi;
    s->nr = nr;
    s->surface_T_C = filled(ngamma * nphi, T_C);
    s->surface_M_A_m = filled(ngamma * nphi, M_A_m);
    s->slice_T_C = filled(nr * nphi, T_C);
    s->slice_M_A_m = filled(nr * nphi, M_A_m);
    if (!s->surface_T_C || !s->surface_M_A_m || !s->slice_T_C || !s->slice_M_A_m) {
        cpd_scene_destroy(s);
        return cpd_error(CPD_ERR_RUNTIME, "cpd_scene_make_uniform: out of memory");
    }

    /* fixed colour ranges: ambient-ish to above the Curie point; 0 to Ms0 (MODEL.md §8) */
    s->T_range_C[0] = 20.0f;
    s->T_range_C[1] = 380.0f;
    s->M_range_A_m[0] = 0.0f;
    s->M_range_A_m[1] = 5.1e5f;

    s->t_s = 0.0;
    s->t_end_s = 20.0;
    s->omega_rad_s = 0.0;
    s->T_min_C = s->T_max_C = s->T_mean_C = T_C;
    s->tau_mag_Nm = 0.0;
    return cpd_ok();
}
