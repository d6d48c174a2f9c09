/* Run extremes gathered snapshot by snapshot (curiepend/run_range.h). fmin/fmax over
 * the same doubles in the same order as cpdio_archive_ranges: the archive stores the
 * state's values exactly, so the two are equal bit for bit. */
#include "curiepend/run_range.h"

#include <math.h>

void cpd_run_range_init(cpd_run_range *r)
{
    r->snapshots = 0;
    r->T_K[0] = r->Mabs_A_m[0] = r->theta_rad[0] = INFINITY;
    r->T_K[1] = r->Mabs_A_m[1] = r->theta_rad[1] = -INFINITY;
}

void cpd_run_range_add(cpd_run_range *r, const cpd_model *m, const cpd_state *s)
{
    const int n = m->grid.n;
    for (int i = 0; i < n; i++)
        r->T_K[0] = fmin(r->T_K[0], s->T_K[i]), r->T_K[1] = fmax(r->T_K[1], s->T_K[i]);
    for (int i = 0; i < n; i++)
        r->Mabs_A_m[0] = fmin(r->Mabs_A_m[0], s->Mabs_A_m[i]),
        r->Mabs_A_m[1] = fmax(r->Mabs_A_m[1], s->Mabs_A_m[i]);
    r->theta_rad[0] = fmin(r->theta_rad[0], s->theta_rad);
    r->theta_rad[1] = fmax(r->theta_rad[1], s->theta_rad);
    r->snapshots++;
}

cpd_status cpd_run_range_to_scene(const cpd_run_range *r, cpd_scene *scn)
{
    if (r->snapshots < 1)
        return cpd_error(CPD_ERR_INPUT, "no snapshot yet: no run range to fit the colours to");
    cpd_scene_set_run_ranges(scn, r->T_K, r->Mabs_A_m, r->theta_rad);
    return cpd_ok();
}
