#include "curiepend/sweep.h"

#include "curiepend/step.h"

cpd_status cpd_sweep_setup(const cpd_scenario *sc, double gap_m, cpd_model *m, cpd_state *s)
{
    cpd_scenario c = *sc;
    c.gap_m = gap_m;
    /* the sweep places the bob at chosen angles by hand: no motion, no heater */
    c.locked = 1;
    cpd_status st = cpd_model_create(&c, m);
    if (st.code) {
        cpd_model_destroy(m);
        return st;
    }
    st = cpd_state_create_static(m, s);
    if (st.code)
        cpd_model_destroy(m);
    return st;
}

void cpd_sweep_eval(const cpd_model *m, cpd_state *s, double theta_rad, double T_K, double F_N[3],
                    double *tau_z_Nm)
{
    for (int i = 0; i < m->grid.n; i++) {
        s->T_K[i] = T_K;
        s->Mabs_A_m[i] = -1.0; /* no warm start: every point is solved from scratch */
    }
    cpd_step_magnetics(m, s, theta_rad, s->T_K, F_N, tau_z_Nm);
}
