/* The step state as named arrays (curiepend/snapshot.h). The list below is the single
 * place that says what a restart needs: cpd_step (coupled.c) reads theta, omega, T,
 * the previous |M| (the Newton warm start of the magnetization, docs/model.md §4) and
 * the cumulative heat terms; the CG solve starts from zero every step (thermal.c), the
 * convection coefficients and the field workspace are recomputed from theta and omega,
 * and t is step * dt. The observed values (torque, force, h, summaries) are kept too so
 * that a restored state draws and traces exactly like the original. */
#include "curiepend/snapshot.h"

#include <math.h>
#include <string.h>

_Static_assert(sizeof(long) == 8, "snapshot steps are stored as 64-bit integers");

typedef struct field_list {
    cpd_snap_field *f;
    int n, max;
    size_t nodes, surface;
} field_list;

static void add(field_list *l, const char *name, const char *unit, const char *what, cpd_snap_type type,
                cpd_snap_extent extent, int components, int restart, void *data)
{
    if (l->n >= l->max)
        return;
    const size_t per = extent == CPD_SNAP_NODES ? l->nodes : extent == CPD_SNAP_SURFACE ? l->surface : 1;
    l->f[l->n++] = (cpd_snap_field){ name,    unit,   what,
                                     type,    extent, components,
                                     restart, data,   per * (size_t)components };
}

#define F64 CPD_SNAP_F64
#define ONE CPD_SNAP_ONE

static void add_diag(field_list *l, cpd_diag *d)
{
    add(l, "heater_on", "1", "heater on during the last step (1) or off (0)", CPD_SNAP_I32, ONE, 1, 0,
        &d->heater_on);
    add(l, "tau_mag_Nm", "N m", "magnetic torque about +z through the pivot", F64, ONE, 1, 0, &d->tau_mag_Nm);
    add(l, "tau_gravity_Nm", "N m", "-m g L sin(theta)", F64, ONE, 1, 0, &d->tau_gravity_Nm);
    add(l, "F_mag_N", "N", "total magnetic force, global frame (x, y, z)", F64, ONE, 3, 0, d->F_mag_N);
    add(l, "h_mean_W_m2K", "W/(m^2 K)", "area-weighted mean convection coefficient", F64, ONE, 1, 0,
        &d->h_mean_W_m2K);
    add(l, "Re_max", "1", "largest local Reynolds number", F64, ONE, 1, 0, &d->Re_max);
    add(l, "Q_in_J", "J", "heat absorbed from the heater since t = 0", F64, ONE, 1, 1, &d->Q_in_J);
    add(l, "Q_conv_J", "J", "heat lost by convection since t = 0", F64, ONE, 1, 1, &d->Q_conv_J);
    add(l, "Q_rad_J", "J", "heat lost by radiation since t = 0", F64, ONE, 1, 1, &d->Q_rad_J);
    add(l, "E_stored_J", "J", "stored heat relative to t = 0", F64, ONE, 1, 1, &d->E_stored_J);
    add(l, "energy_residual_J", "J", "E_stored - (Q_in - Q_conv - Q_rad)", F64, ONE, 1, 0,
        &d->energy_residual_J);
    add(l, "step_residual_J", "J", "the last step's energy residual", F64, ONE, 1, 0, &d->step_residual_J);
    add(l, "T_min_K", "K", "lowest node temperature", F64, ONE, 1, 0, &d->T_min_K);
    add(l, "T_mean_K", "K", "volume-weighted mean temperature", F64, ONE, 1, 0, &d->T_mean_K);
    add(l, "T_max_K", "K", "highest node temperature", F64, ONE, 1, 0, &d->T_max_K);
    add(l, "T_center_K", "K", "temperature of the centre node", F64, ONE, 1, 0, &d->T_center_K);
    add(l, "M_mean_A_m", "A/m", "volume-weighted mean |M|", F64, ONE, 1, 0, &d->M_mean_A_m);
    add(l, "cg_iterations", "1", "CG iterations of the last thermal solve", CPD_SNAP_I32, ONE, 1, 0,
        &d->cg_iterations);
    add(l, "mag_iterations_max", "1", "most Newton iterations of the last |M| solve", CPD_SNAP_I32, ONE, 1, 0,
        &d->mag_iterations_max);
}

int cpd_snapshot_fields(const cpd_model *m, cpd_state *s, cpd_snap_field *out, int max)
{
    field_list l = { out, 0, max, (size_t)m->grid.n, (size_t)m->grid.nsurf };
    add(&l, "step", "1", "steps done", CPD_SNAP_I64, ONE, 1, 1, &s->step);
    add(&l, "t_s", "s", "simulated time = step * dt", F64, ONE, 1, 1, &s->t_s);
    add(&l, "theta_rad", "rad", "pendulum angle from the downward vertical", F64, ONE, 1, 1, &s->theta_rad);
    add(&l, "omega_rad_s", "rad/s", "angular velocity", F64, ONE, 1, 1, &s->omega_rad_s);
    add(&l, "T_K", "K", "temperature per node", F64, CPD_SNAP_NODES, 1, 1, s->T_K);
    add(&l, "Mabs_A_m", "A/m", "|M| per node (the warm start of the next |M| solve)", F64, CPD_SNAP_NODES, 1,
        1, s->Mabs_A_m);
    add(&l, "M_A_m", "A/m", "magnetization per node, global frame (x, y, z)", F64, CPD_SNAP_NODES, 3, 0,
        s->M_A_m);
    add(&l, "h_W_m2K", "W/(m^2 K)", "convection coefficient per surface node in the last step", F64,
        CPD_SNAP_SURFACE, 1, 0, s->h_W_m2K);
    add_diag(&l, &s->diag);
    return l.n;
}

cpd_status cpd_snapshot_restored(const cpd_model *m, cpd_state *s)
{
    if (s->step < 0)
        return cpd_error(CPD_ERR_INPUT, "snapshot: step %ld out of range", s->step);
    /* t is step * dt exactly (cpd_step), so a stored t that differs means another dt */
    if (s->t_s != (double)s->step * m->dt_s)
        return cpd_error(CPD_ERR_INPUT, "snapshot: t = %.17g s does not match step %ld * dt %.17g s", s->t_s,
                         s->step, m->dt_s);
    if (!isfinite(s->theta_rad) || !isfinite(s->omega_rad_s))
        return cpd_error(CPD_ERR_INPUT, "snapshot: non-finite theta %g or omega %g", s->theta_rad,
                         s->omega_rad_s);
    for (int i = 0; i < m->grid.n; i++)
        if (!(s->T_K[i] > 0.0) || !isfinite(s->T_K[i]) || !(s->Mabs_A_m[i] >= 0.0) ||
            !isfinite(s->Mabs_A_m[i]))
            return cpd_error(CPD_ERR_INPUT, "snapshot: node %d has T = %g K, |M| = %g A/m", i, s->T_K[i],
                             s->Mabs_A_m[i]);
    return cpd_ok();
}
