/* The engine's mechanical bookkeeping, observed around cpd_step (docs/map.md "Energy"):
 * the work done by the magnetic torque, the energy dissipated by damping and the
 * mechanical energy, step by step. The step itself is not touched: the ledger replays
 * the step's mechanical update (RK4 with the torque the step held, cpd_diag.tau_mag_Nm)
 * from the saved (theta_n, omega_n) with cpd_pendulum_step_energy and checks that the
 * replay lands on the step's own (theta_{n+1}, omega_{n+1}) bit for bit. */
#ifndef CURIEPEND_LEDGER_H
#define CURIEPEND_LEDGER_H

#include "curiepend/model.h"
#include "curiepend/state.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cpd_ledger {
    double W_mag_J;  /* cumulative work of the magnetic torque since the start */
    double D_damp_J; /* cumulative energy dissipated by the pivot's damping */
    double E_mech_J; /* mechanical energy now, I omega^2/2 + m g L (1 - cos theta) */
    double E_mech0_J;
} cpd_ledger;

/* Start the ledger at the state's current (theta, omega). */
void cpd_ledger_start(const cpd_model *m, const cpd_state *s, cpd_ledger *l);

/* One cpd_step, observed. Fails with the step's error, or CPD_ERR_RUNTIME when the
 * replay does not reproduce the step's mechanics (the step's scheme changed). */
cpd_status cpd_ledger_step(const cpd_model *m, cpd_state *s, cpd_ledger *l);

/* E_mech - E_mech0 - (W_mag - D_damp): the closure residual since the start (round-off
 * plus the RK4 local errors, O(dt^4) over a fixed time). */
double cpd_ledger_residual_J(const cpd_ledger *l);

#ifdef __cplusplus
}
#endif
#endif
