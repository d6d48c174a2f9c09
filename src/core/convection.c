/* Forced convection per surface node (docs/model.md §3, eq:conv_boundary, eq:Nusselt,
 * eq:Re_Pr). */
#include "curiepend/convection.h"

#include <math.h>

/* eq:Nusselt with pr3 = Pr^(1/3), which a step computes once for all its nodes */
static double nusselt_pr3(double Re, double pr3)
{
    /* eq:Nusselt as the paper writes it: the two branches do not meet at Re = 200
     * (Nu drops from 9.570 to 7.929 with Pr = 0.71; tests/core/test_convection.c); kept as written, docs/model.md §3 */
    if (!(Re >= 0.0) || Re >= CPD_CONVECTION_RE_MAX)
        return NAN;
    if (Re < 200.0)
        return 2.0 + 0.6 * sqrt(Re) * pr3;
    return 0.37 * pow(Re, 0.6) * pr3;
}

double cpd_convection_nusselt(double Re, double Pr)
{
    return nusselt_pr3(Re, cbrt(Pr));
}

cpd_status cpd_convection_update(const cpd_model *m, double theta_rad, double omega_rad_s, double *h_W_m2K,
                                 double *h_mean_W_m2K, double *Re_max)
{
    const cpd_grid *g = &m->grid;
    const double nu_coef = m->Re_per_speed_s_m, kD = m->k_air_per_D_W_m2K;
    const double c = cos(theta_rad), s = sin(theta_rad);
    const double cx = m->L_m * s, cy = -m->L_m * c, pr3 = cbrt(m->Pr);
    double hA = 0.0, A = 0.0, remax = 0.0;
    for (int q = 0; q < g->nsurf; q++) {
        double h;
        if (m->conv_model == CPD_CONV_FIXED) {
            h = m->h_fixed_W_m2K;
        } else {
            double v;
            if (m->conv_model == CPD_CONV_CENTER) {
                v = fabs(omega_rad_s) * m->L_m;
            } else {
                /* local speed of the surface point: |omega| times its distance from the pivot axis */
                const double *p0 = g->pos0_m + 3 * (g->first_surface + q);
                const double x = cx + c * p0[0] - s * p0[1], y = cy + s * p0[0] + c * p0[1];
                v = fabs(omega_rad_s) * sqrt(x * x + y * y);
            }
            const double Re = nu_coef * v;
            if (Re > remax)
                remax = Re;
            if (Re >= CPD_CONVECTION_RE_MAX)
                return cpd_error(
                    CPD_ERR_RUNTIME,
                    "Reynolds number %.4g at omega = %.4g rad/s is outside the Ranz-Marshall range "
                    "(Re < 1e5, docs/model.md §3); not extrapolated",
                    Re, omega_rad_s);
            h = nusselt_pr3(Re, pr3) * kD;
        }
        h_W_m2K[q] = h;
        hA += h * g->area_m2[q];
        A += g->area_m2[q];
    }
    *h_mean_W_m2K = hA / A;
    *Re_max = remax;
    return cpd_ok();
}
