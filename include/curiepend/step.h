/* One coupled step (docs/model.md §5): heater and h from (theta_n, omega_n) -> implicit
 * thermal solve -> T^{n+1} -> magnetization at theta_n with T^{n+1} -> F, tau_z ->
 * mechanical update -> (theta_{n+1}, omega_{n+1}). First order overall (the paper's
 * splitting). The parts are public so sweeps, the state's initial diagnostics and tests
 * can use them. */
#ifndef CURIEPEND_STEP_H
#define CURIEPEND_STEP_H

#include "curiepend/model.h"
#include "curiepend/state.h"
#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A mirror-symmetric model (cpd_model_mirror_detect) lets cpd_step solve the field, the
 * magnetization and the force on the half z >= 0 and mirror the rest, when the step's T is
 * mirror-symmetric to within this (the thermal solve keeps it so to rounding, ~1e-13 K;
 * docs/model.md §5 "Mirror symmetry"); otherwise that step's magnetics is solved whole. */
#define CPD_MIRROR_T_TOL_K 1e-10

/* Advance the state by one time step. Fails (CPD_ERR_RUNTIME) on a solver failure or a
 * non-finite state; the state is then not to be stepped again. */
cpd_status cpd_step(const cpd_model *m, cpd_state *s);

/* Magnetization of every node at theta (always the whole bob) for the temperatures T (field, gradient and
 * the self-consistent |M|; the previous |M| in s is the warm start, negative = none).
 * Leaves node positions, B and grad B in the state's workspace for
 * cpd_step_force_torque. */
void cpd_step_magnetize(const cpd_model *m, cpd_state *s, double theta_rad, const double *T_K);

/* Total force and torque about +z through the pivot (eq:torque) from the last
 * cpd_step_magnetize, on the thermal control volumes. */
void cpd_step_force_torque(const cpd_model *m, const cpd_state *s, double F_N[3], double *tau_z_Nm);

/* Both of the above. */
void cpd_step_magnetics(const cpd_model *m, cpd_state *s, double theta_rad, const double *T_K, double F_N[3],
                        double *tau_z_Nm);

#ifdef __cplusplus
}
#endif
#endif
