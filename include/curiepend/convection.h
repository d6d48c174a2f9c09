/* Forced convection from the bob's motion (docs/model.md §3): eq:conv_boundary with the
 * Ranz-Marshall correlation eq:Nusselt and eq:Re_Pr, per surface node. */
#ifndef CURIEPEND_CONVECTION_H
#define CURIEPEND_CONVECTION_H

#include "curiepend/model.h"
#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The correlation is not extrapolated at and above this Reynolds number. */
#define CPD_CONVECTION_RE_MAX 1e5

/* Ranz-Marshall Nusselt number as the paper writes it (eq:Nusselt):
 * 2 + 0.6 Re^1/2 Pr^1/3 below Re = 200, 0.37 Re^0.6 Pr^1/3 from 200 on (the branches do
 * not meet); NAN for Re < 0 or NAN and for Re >= CPD_CONVECTION_RE_MAX. */
double cpd_convection_nusselt(double Re, double Pr);

/* Convection coefficient per surface node (h_W_m2K: nsurf) for (theta, omega), with its
 * area-weighted mean and the largest Reynolds number used (0 for model = fixed). Local
 * speed per docs/model.md §3 (model = local: the surface point's speed, center: the
 * bob centre's). Fails (CPD_ERR_RUNTIME) when Re >= CPD_CONVECTION_RE_MAX. */
cpd_status cpd_convection_update(const cpd_model *m, double theta_rad, double omega_rad_s, double *h_W_m2K,
                                 double *h_mean_W_m2K, double *Re_max);

#ifdef __cplusplus
}
#endif
#endif
