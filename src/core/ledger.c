/* Mechanical energy bookkeeping around cpd_step (ledger.h, docs/map.md "Energy"). */
#include "curiepend/ledger.h"

#include "curiepend/step.h"

void cpd_ledger_start(const cpd_model *m, const cpd_state *s, cpd_ledger *l)
{
    l->W_mag_J = 0.0;
    l->D_damp_J = 0.0;
    l->E_mech_J = cpd_pendulum_energy(&m->pend, s->theta_rad, s->omega_rad_s);
    l->E_mech0_J = l->E_mech_J;
}

cpd_status cpd_ledger_step(const cpd_model *m, cpd_state *s, cpd_ledger *l)
{
    double th = s->theta_rad, om = s->omega_rad_s;
    cpd_status st = cpd_step(m, s);
    if (st.code || m->locked)
        return st; /* a locked bob does no work and dissipates nothing */
    /* the step held diag.tau_mag_Nm over its mechanical update (docs/model.md §5; for
     * time.scheme = heun the averaged torque, held over the repeated step) */
    double W = 0.0, D = 0.0;
    cpd_pendulum_step_energy(&m->pend, s->diag.tau_mag_Nm, m->dt_s, &th, &om, &W, &D);
    if (th != s->theta_rad || om != s->omega_rad_s)
        return cpd_error(CPD_ERR_RUNTIME,
                         "energy ledger: the replayed mechanical update at step %ld gives theta = %.17g, "
                         "omega = %.17g, the step %.17g, %.17g (the step's scheme changed?)",
                         s->step, th, om, s->theta_rad, s->omega_rad_s);
    l->W_mag_J += W;
    l->D_damp_J += D;
    l->E_mech_J = cpd_pendulum_energy(&m->pend, s->theta_rad, s->omega_rad_s);
    return st;
}

double cpd_ledger_residual_J(const cpd_ledger *l)
{
    return (l->E_mech_J - l->E_mech0_J) - (l->W_mag_J - l->D_damp_J);
}
