/* One coupled step (docs/model.md §5): heater and h from (theta_n, omega_n) -> implicit
 * thermal solve -> T^{n+1} -> magnetization at theta_n with T^{n+1} -> F, tau_z ->
 * mechanical update -> (theta_{n+1}, omega_{n+1}). First order overall (the paper's
 * splitting). The building blocks are public so sweeps and tests can use them. */
#ifndef CURIEPEND_COUPLED_H
#define CURIEPEND_COUPLED_H

#include "curiepend/model.h"
#include "curiepend/scene.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Advance the state by one time step. */
cpd_status cpd_step(const cpd_model *m, cpd_state *s);

/* Node positions in the global frame at angle theta: c(theta) + Rz(theta) r0. */
void cpd_node_positions(const cpd_model *m, double theta_rad, double *pos_m);

/* Convection coefficient per surface node for (theta, omega) (eq:conv_boundary,
 * eq:Nusselt, eq:Re_Pr; docs/model.md §3 for the local speed). Fails when Re >= 1e5. */
cpd_status cpd_convection(const cpd_model *m, double theta_rad, double omega_rad_s, double *h_W_m2K,
                          double *h_mean_W_m2K, double *Re_max);

/* Ranz-Marshall Nusselt number as the paper writes it (eq:Nusselt); NAN for Re >= 1e5. */
double cpd_nusselt(double Re, double Pr);

/* Magnetization of every node at theta for the temperatures T (field, gradient and
 * the self-consistent |M|; the previous |M| in s is the warm start). Leaves node
 * positions, B and grad B in the state's workspace for cpd_force_torque. */
void cpd_magnetization_update(const cpd_model *m, cpd_state *s, double theta_rad, const double *T_K);

/* Total force and torque about +z through the pivot (eq:torque) from the last
 * cpd_magnetization_update, on the thermal control volumes. */
void cpd_force_torque(const cpd_model *m, const cpd_state *s, double F_N[3], double *tau_z_Nm);

/* Both of the above. */
void cpd_magnetics(const cpd_model *m, cpd_state *s, double theta_rad, const double *T_K, double F_N[3],
                   double *tau_z_Nm);

/* Fill a scene snapshot for the renderer (copies the fields; appends to the history). */
cpd_status cpd_scene_update(const cpd_model *m, const cpd_state *s, cpd_scene *scn);

#ifdef __cplusplus
}
#endif
#endif
