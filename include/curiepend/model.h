/* The constant model: the scenario compiled once (MuJoCo's mjSpec -> mjModel). Every
 * value the step, the solvers and the scene need is resolved here, converted to SI and
 * kelvin, with its one default applied (the key table in scenario.c): L, I, the magnet's
 * pose from the gap, the grid, the convection constants, the solver knobs, the colour
 * ranges. Data flows one way: scenario -> model (const) + state -> step -> observers.
 * The step and the scene never read m->sc; it is kept only to be written back out. */
#ifndef CURIEPEND_MODEL_H
#define CURIEPEND_MODEL_H

#include "curiepend/grid.h"
#include "curiepend/magnet_field.h"
#include "curiepend/magnetization.h"
#include "curiepend/pendulum.h"
#include "curiepend/scenario.h"
#include "curiepend/status.h"
#include "curiepend/thermal.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Largest solver.threads (the fork-join keeps per-part results in arrays of this size). */
#define CPD_THREADS_MAX 64

typedef struct cpd_model {
    cpd_scenario sc; /* the effective scenario, as the user gave it: only for writing it out */
    /* mechanics (docs/model.md §2) */
    double L_m;        /* pivot to bob centre, l + R */
    double R_m;        /* bob radius */
    cpd_pendulum pend; /* I, c, m g L */
    double mass_kg;
    double theta0_rad, omega0_rad_s;
    int locked;        /* theta held at theta0 (pendulum.locked) */
    cpd_scheme scheme; /* time.scheme (docs/model.md §5) */
    /* thermal (docs/model.md §3) */
    double density_kg_m3;
    double rho_cp_J_m3K, k_W_mK;
    double T0_K, T_inf_K, emissivity;
    int heater_present;   /* heater.power_W > 0 */
    double q_heater_W_m2; /* P / (4 pi R^2) */
    double heater_min_rad, heater_max_rad;
    /* convection (docs/model.md §3, eq:Nusselt, eq:Re_Pr) */
    cpd_conv_model conv_model;
    double h_fixed_W_m2K;     /* convection.model = fixed */
    double Re_per_speed_s_m;  /* rho_f D / mu_f: Reynolds number per m/s of speed */
    double k_air_per_D_W_m2K; /* k_inf / D: h = Nu * this */
    double Pr;                /* air Prandtl number */
    /* solvers */
    int picard_max;      /* radiation re-linearizations per step */
    double picard_tol_K; /* Picard stop */
    double cg_rtol;      /* relative residual of the thermal CG solve */
    int cg_max_iter;     /* CG iterations before the step fails (CPD_THERMAL_CG_MAX_ITER) */
    int threads;         /* 1 .. CPD_THREADS_MAX, per-node work */
    /* magnetics (docs/model.md §4, §6) */
    cpd_magnetization_law law;
    cpd_magnet magnet;        /* pose derived from the gap */
    int magnet_on;            /* remanence > 0 */
    double magnet_distance_m; /* pivot to magnet centre along the theta_m ray */
    double min_clearance_m;   /* smallest bob-surface to magnet distance over a full turn */
    double min_clearance_theta_rad;
    /* time */
    double dt_s;
    long nsteps; /* round(t_end / dt) */
    /* grid */
    cpd_grid grid;
    double bob_volume_m3;
    /* the scene's colour ranges of output.T_range/M_range = span or fixed (resolved
     * here; run and frame ranges come from the data, cpd_scene_update) */
    double scene_T_range_C[2];
    double scene_M_range_A_m[2];
} cpd_model;

/* Derive the model; fails (CPD_ERR_INPUT) for impossible geometry, e.g. a magnet
 * that the bob would hit. The model owns its grid: free with cpd_model_destroy. */
cpd_status cpd_model_create(const cpd_scenario *sc, cpd_model *m);
void cpd_model_destroy(cpd_model *m);

/* Magnet centre distance along the theta_m ray for a given gap (closest point of the
 * box to the bob's surface at theta = theta_m equals gap). */
cpd_status cpd_model_magnet_for_gap(const cpd_scenario *sc, double L_m, double R_m, double gap_m,
                                    cpd_magnet *mag, double *distance_m);

/* Write the [derived] section (docs/model.md §8). */
void cpd_model_write_derived(const cpd_model *m, FILE *f);

/* Node positions in the global frame at angle theta: c(theta) + Rz(theta) r0 (pos_m: 3n). */
void cpd_model_node_positions(const cpd_model *m, double theta_rad, double *pos_m);

/* 1 if the heater is on at theta (power > 0 and theta inside the heated window). */
int cpd_model_heater_on(const cpd_model *m, double theta_rad);

#ifdef __cplusplus
}
#endif
#endif
