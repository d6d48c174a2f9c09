#include "curiepend/pendulum.h"

#include <math.h>

double cpd_pendulum_accel(const cpd_pendulum *p, double theta_rad, double omega_rad_s, double tau_z_Nm)
{
    /* eq:pendulum_dynamics with the paper's tau_mag = -tau_z (docs/model.md §2) */
    return (tau_z_Nm - p->c_kg_m2_s * omega_rad_s - p->mgL_Nm * sin(theta_rad)) / p->I_kg_m2;
}

/* the four RK4 stages for a held torque: stage angular velocities kt[], accelerations ko[] */
static void rk4_stages(const cpd_pendulum *p, double tau_z_Nm, double h, double th, double om, double kt[4],
                       double ko[4])
{
    kt[0] = om;
    ko[0] = cpd_pendulum_accel(p, th, om, tau_z_Nm);
    kt[1] = om + 0.5 * h * ko[0];
    ko[1] = cpd_pendulum_accel(p, th + 0.5 * h * kt[0], kt[1], tau_z_Nm);
    kt[2] = om + 0.5 * h * ko[1];
    ko[2] = cpd_pendulum_accel(p, th + 0.5 * h * kt[1], kt[2], tau_z_Nm);
    kt[3] = om + h * ko[2];
    ko[3] = cpd_pendulum_accel(p, th + h * kt[2], kt[3], tau_z_Nm);
}

void cpd_pendulum_step(const cpd_pendulum *p, double tau_z_Nm, double dt_s, double *theta_rad,
                       double *omega_rad_s)
{
    const double th = *theta_rad, om = *omega_rad_s, h = dt_s;
    double kt[4], ko[4];
    rk4_stages(p, tau_z_Nm, h, th, om, kt, ko);
    *theta_rad = th + h / 6.0 * (kt[0] + 2.0 * kt[1] + 2.0 * kt[2] + kt[3]);
    *omega_rad_s = om + h / 6.0 * (ko[0] + 2.0 * ko[1] + 2.0 * ko[2] + ko[3]);
}

void cpd_pendulum_step_energy(const cpd_pendulum *p, double tau_z_Nm, double dt_s, double *theta_rad,
                              double *omega_rad_s, double *W_J, double *D_J)
{
    const double th = *theta_rad, om = *omega_rad_s, h = dt_s;
    double kt[4], ko[4];
    rk4_stages(p, tau_z_Nm, h, th, om, kt, ko);
    const double dth = h / 6.0 * (kt[0] + 2.0 * kt[1] + 2.0 * kt[2] + kt[3]);
    *theta_rad = th + dth;
    *omega_rad_s = om + h / 6.0 * (ko[0] + 2.0 * ko[1] + 2.0 * ko[2] + ko[3]);
    /* RK4 on the augmented system W' = tau omega, D' = c omega^2 with the same stages:
     * W is exactly tau (theta_{n+1} - theta_n), D is RK4's quadrature of c omega^2 */
    *W_J = tau_z_Nm * dth;
    *D_J =
        p->c_kg_m2_s * h / 6.0 * (kt[0] * kt[0] + 2.0 * kt[1] * kt[1] + 2.0 * kt[2] * kt[2] + kt[3] * kt[3]);
}

double cpd_pendulum_energy(const cpd_pendulum *p, double theta_rad, double omega_rad_s)
{
    /* kinetic about the pivot plus gravity's potential from the lowest point */
    return 0.5 * p->I_kg_m2 * omega_rad_s * omega_rad_s + p->mgL_Nm * (1.0 - cos(theta_rad));
}

double cpd_pendulum_decay_rate(const cpd_pendulum *p)
{
    /* theta'' + 2 zeta w0 theta' + w0^2 theta = 0: amplitude ~ exp(-c/(2I) t) */
    return p->c_kg_m2_s / (2.0 * p->I_kg_m2);
}

double cpd_pendulum_damped_omega(const cpd_pendulum *p)
{
    const double w0sq = p->mgL_Nm / p->I_kg_m2;
    const double a = cpd_pendulum_decay_rate(p);
    return sqrt(w0sq - a * a);
}
