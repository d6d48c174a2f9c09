#include "curiepend/pendulum.h"

#include <math.h>

double cpd_pendulum_accel(const cpd_pendulum *p, double theta_rad, double omega_rad_s, double tau_z_Nm)
{
    /* eq:pendulum_dynamics with the paper's tau_mag = -tau_z (docs/model.md §2) */
    return (tau_z_Nm - p->c_kg_m2_s * omega_rad_s - p->mgL_Nm * sin(theta_rad)) / p->I_kg_m2;
}

void cpd_pendulum_step(const cpd_pendulum *p, double tau_z_Nm, double dt_s, double *theta_rad,
                       double *omega_rad_s)
{
    const double th = *theta_rad, om = *omega_rad_s, h = dt_s;
    const double k1t = om;
    const double k1o = cpd_pendulum_accel(p, th, om, tau_z_Nm);
    const double k2t = om + 0.5 * h * k1o;
    const double k2o = cpd_pendulum_accel(p, th + 0.5 * h * k1t, k2t, tau_z_Nm);
    const double k3t = om + 0.5 * h * k2o;
    const double k3o = cpd_pendulum_accel(p, th + 0.5 * h * k2t, k3t, tau_z_Nm);
    const double k4t = om + h * k3o;
    const double k4o = cpd_pendulum_accel(p, th + h * k3t, k4t, tau_z_Nm);
    *theta_rad = th + h / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
    *omega_rad_s = om + h / 6.0 * (k1o + 2.0 * k2o + 2.0 * k3o + k4o);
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
