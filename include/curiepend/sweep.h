/* Parametric sweeps at a uniform bob temperature (the paper's Fig. 2 and Fig. 3). */
#ifndef CURIEPEND_SWEEP_H
#define CURIEPEND_SWEEP_H

#include "curiepend/model.h"
#include "curiepend/state.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Model and state for the scenario with magnet.gap_m replaced by gap_m. */
cpd_status cpd_sweep_setup(const cpd_scenario *sc, double gap_m, cpd_model *m, cpd_state *s);

/* Force and torque about +z at theta for a uniform temperature T. */
void cpd_sweep_eval(const cpd_model *m, cpd_state *s, double theta_rad, double T_K, double F_N[3],
                    double *tau_z_Nm);

#ifdef __cplusplus
}
#endif
#endif
