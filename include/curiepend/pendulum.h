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

/* The same step, and the energy it moved (docs/map.md "Energy"): W_J = work of the held
 * torque, tau_z (theta_{n+1} - theta_n), exact for the held torque; D_J = energy
 * dissipated by damping, c * integral of omega^2 by RK4's own quadrature of its stages.
 * theta and omega come out bit-identical to cpd_pendulum_step. Over a step,
 * E_{n+1} - E_n - (W - D) is the RK4 local error, O(dt^5). */
void cpd_pendulum_step_energy(const cpd_pendulum *p, double tau_z_Nm, double dt_s, double *theta_rad,
                              double *omega_rad_s, double *W_J, double *D_J);

/* Mechanical energy: I omega^2 / 2 + m g L (1 - cos theta). */
double cpd_pendulum_energy(const cpd_pendulum *p, double theta_rad, double omega_rad_s);

/* Linearized small-swing solution of the free damped pendulum (tau = 0), for tests:
 * angular frequency of the decaying oscillation and the decay rate of the amplitude. */
double cpd_pendulum_damped_omega(const cpd_pendulum *p);
double cpd_pendulum_decay_rate(const cpd_pendulum *p);

#ifdef __cplusplus
}
#endif
#endif
