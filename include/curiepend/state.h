/* The mutable state of a run (positions, temperatures, magnetization, the step's
 * diagnostics and its workspace). Created from a model, advanced by cpd_step (step.h),
 * read by observers (trace, scene). The model must outlive the state. */
#ifndef CURIEPEND_STATE_H
#define CURIEPEND_STATE_H

#include "curiepend/model.h"
#include "curiepend/status.h"
#include "curiepend/thermal.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What the step observed (for the trace and the renderer). */
typedef struct cpd_diag {
    double tau_mag_Nm;     /* physical magnetic torque about +z (docs/model.md §2) */
    double tau_gravity_Nm; /* -m g L sin(theta) at the current theta */
    double F_mag_N[3];     /* total magnetic force, global frame */
    int heater_on;
    double h_mean_W_m2K;              /* area-weighted mean convection coefficient */
    double Re_max;                    /* largest local Reynolds number used */
    double Q_in_J, Q_conv_J, Q_rad_J; /* cumulative since the start */
    double E_stored_J;                /* stored heat relative to the start */
    double energy_residual_J;         /* E_stored - (Q_in - Q_conv - Q_rad), cumulative */
    double step_residual_J;           /* the last step's residual */
    double T_min_K, T_mean_K, T_max_K, T_center_K;
    double M_mean_A_m; /* volume-weighted mean |M| */
    int cg_iterations, mag_iterations_max;
    /* mirror symmetry (docs/model.md §5 "Mirror symmetry"): the largest |T_i - T_mirror(i)|
     * a step has seen, and the magnetic evaluations done on the whole bob because it
     * exceeded CPD_MIRROR_T_TOL_K (the model being mirror-symmetric) */
    double mirror_T_asym_K;
    long mirror_full_evals;
    long
        thermal_full_solves; /* thermal steps solved whole although m->thermal_mirror (T_old or h asymmetric) */
    long
        thermal_quarter_solves; /* thermal steps solved on the quarter (m->thermal_quarter, data symmetric in x too) */
} cpd_diag;

typedef struct cpd_state {
    long step;
    double t_s;
    double theta_rad, omega_rad_s;
    double *T_K;      /* temperature per node (n) */
    double *M_A_m;    /* magnetization per node, global frame (3n) */
    double *Mabs_A_m; /* |M| per node (n) */
    cpd_diag diag;
    /* profiling (set profile = 1 to accumulate wall seconds per part of cpd_step) */
    int profile;
    double prof_s[4]; /* thermal (incl. convection), field + magnetization + force, (0), mechanics */
    /* workspace (owned) */
    cpd_thermal *thermal;
    struct cpd_workers *workers;         /* NULL unless solver.threads > 1 */
    struct cpd_field_cache *field_cache; /* B, grad B in theta (field_cache.h); NULL: exact every step */
    double *T_new_K;                     /* (n) */
    double *H_A_m;                       /* |H_ext| per node (n) */
    double *h_W_m2K;                     /* (nsurf) */
    double *pos_m;                       /* node positions, global frame (3n), as the last closed-form
                                  * field evaluation used them (a step whose field comes from
                                  * the interpolant in theta makes its torque arms in place) */
    double *B_T;                         /* (3n) */
    double *G_T_m;                       /* (9n) */
    double *half_T_K;                    /* the half's T, |M| and M, compact (mirror_nhalf, 3 mirror_nhalf) */
    double *half_Mabs_A_m;
    double *half_M_A_m;
    double *f_terms; /* per evaluated node: f_x, f_y, f_z [N] and its tau_z [N m] (4n), summed in order */
    int *node_id;    /* 0 .. n-1, the node list of a whole-bob evaluation (n) */
} cpd_state;

/* Allocate the state (thermal solver, workers, workspace) and cpd_state_init it. */
cpd_status cpd_state_create(const cpd_model *m, cpd_state *out);
/* The same without the thermal solver: for sweeps and force evaluations at a
 * prescribed temperature field (cpd_step must not be called on it). */
cpd_status cpd_state_create_static(const cpd_model *m, cpd_state *out);

/* (Re)set a created state to the model's initial condition (step 0, theta0, omega0,
 * uniform T0, no warm start) and evaluate the diagnostics there. Fails only if the
 * initial convection is outside its correlation. */
cpd_status cpd_state_init(const cpd_model *m, cpd_state *s);

/* Recompute the temperature and |M| summaries and the gravity torque in s->diag
 * from T, |M| and theta (after the step, or after restoring a state). */
void cpd_state_summarize(const cpd_model *m, cpd_state *s);

/* Free everything (safe on a zeroed state). */
void cpd_state_destroy(cpd_state *s);

#ifdef __cplusplus
}
#endif
#endif
