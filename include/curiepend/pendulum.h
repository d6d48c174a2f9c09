/* The pendulum's motion (docs/model.md §2, eq:pendulum_dynamics):
 *   I theta'' + c theta' + m g L sin(theta) = tau_z
 * with tau_z the physical magnetic torque about +z, held constant over a step (the
 * coupled step of docs/model.md §5 computes it once per step). Integrated with the
 * classical 4th-order Runge-Kutta method: order 4 for the mechanical part with the
 * torque held, so the coupled scheme's order is set by the splitting (first). */
#ifndef CURIEPEND_PENDULUM_H
#define CURIEPEND_PENDULUM_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cpd_pendulum {
    double I_kg_m2;   /* moment of inertia about the pivot */
    double c_kg_m2_s; /* viscous damping at the pivot */
    double mgL_Nm;    /* m g L */
} cpd_pendulum;

/* theta'' for a given state and held torque. */
double cpd_pendulum_accel(const cpd_pendulum *p, double theta_rad, double omega_rad_s, double tau_z_Nm);

/* Advance (theta, omega) by dt with tau_z held (RK4). */
void cpd_pendulum_step(const cpd_pendulum *p, double tau_z_Nm, double dt_s, double *theta_rad,
                       double *omega_rad_s);

/* Linearized small-swing solution of the free damped pendulum (tau = 0), for tests:
 * angular frequency of the decaying oscillation and the decay rate of the amplitude. */
double cpd_pendulum_damped_omega(const cpd_pendulum *p);
double cpd_pendulum_decay_rate(const cpd_pendulum *p);

#ifdef __cplusplus
}
#endif
#endif
