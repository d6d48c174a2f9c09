/* Transient conduction in the bob (docs/model.md §3, eq:heat-equation, eq:D_terms):
 * backward Euler on the node-centred finite-volume grid, surface condition
 * eq:boundary-conditions with q_ext > 0 heating the bob, radiation linearized about
 * the current iterate (optional Picard iterations).
 *
 * The system (C/dt + K + S) T' = C/dt T + b is SPD; C = rho*cp*V (diagonal),
 * K the conduction Laplacian (row sums zero: conservative), S the surface diagonal
 * (h + 4 eps sigma T*^3) * A.  S changes every step by a tiny fraction of C/dt, so
 * the exact inverse of a reference matrix A_ref, factored once by CHOLMOD, is reused for
 * the whole run as the preconditioner of a conjugate-gradient solve on the true matrix.
 * A_ref is rotationally symmetric about the polar axis, so a DFT over phi splits it
 * into one small (r, gamma) system per azimuthal wavenumber, each factored once
 * (thermal.c explains why this beats one 3-D factor; thermal_direct.h is the 3-D
 * reference the tests compare against).
 *
 * Mirror half (docs/model.md §5 "Mirror symmetry"): the grid is symmetric about z = 0
 * (gamma -> pi - gamma), so when the step's data are too (T_old, h per surface node; the
 * heater flux is uniform) the solution is, and the step is solved on the half z >= 0
 * with the operator and every mode system folded onto it and the whole bob's inner
 * product: the iterates of the whole solve, to rounding.  Checked every step, never
 * assumed (cpd_thermal_bc.mirror asks for it, cpd_thermal_energy.mirror_half says
 * whether it was done).
 */
#ifndef CURIEPEND_THERMAL_H
#define CURIEPEND_THERMAL_H

#include "curiepend/grid.h"
#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CPD_SIGMA_SB 5.670374419e-8 /* Stefan-Boltzmann [W/(m^2 K^4)] */

/* CG iterations per solve before a step fails: the preconditioner is the exact inverse of
 * a nearby matrix, so a solve takes 1-3 (thermal.c); 50 means the reference is far off. */
#define CPD_THERMAL_CG_MAX_ITER 50

typedef struct cpd_thermal cpd_thermal; /* opaque solver workspace */

typedef struct cpd_thermal_params {
    double rho_cp_J_m3K; /* rho * Cp */
    double k_W_mK;       /* conductivity */
    double dt_s;         /* time step */
    double h_ref_W_m2K;  /* surface coefficient the reference factorization uses */
    double T_ref_K;      /* temperature for the reference radiation term */
    double emissivity;   /* for the reference radiation term */
    double cg_rtol;      /* relative residual of the CG solve, > 0 (solver.cg_rtol) */
    int cg_max_iter;     /* >= 1; the model uses CPD_THERMAL_CG_MAX_ITER */
    int transform;       /* azimuthal transform of the preconditioner: CPD_THERMAL_TRANSFORM_* */
} cpd_thermal_params;

/* The azimuthal transform: AUTO (0) takes the folded dense DFT up to
 * CPD_THERMAL_DENSE_MAX_NPHI (the default mesh's path, its bits unchanged) and FFTW
 * above, whose time is O(nphi log nphi) and memory O(nphi) per ring instead of the
 * dense table's 16 (nphi/2)^2 bytes; the two agree to rounding. */
enum { CPD_THERMAL_TRANSFORM_AUTO = 0, CPD_THERMAL_TRANSFORM_DENSE = 1, CPD_THERMAL_TRANSFORM_FFT = 2 };
#define CPD_THERMAL_DENSE_MAX_NPHI 64

typedef struct cpd_thermal_bc {
    const double *h_W_m2K; /* convection coefficient per surface node (nsurf) */
    double q_in_W_m2;      /* uniform absorbed heat flux, >= 0 (0 = heater off) */
    double T_inf_K;        /* ambient */
    double emissivity;     /* 0 = no radiation */
    int picard_max;        /* radiation re-linearizations per step (>= 1; 1 = linearize about T^n) */
    double picard_tol_K;   /* stop Picard when max |T change| below this */
    int mirror;            /* 1: solve on the mirror half when T_old and h are symmetric */
    int quarter;           /* with mirror, 1: on the quarter when they are also symmetric in x
                            * (material frame, docs/model.md §5); 0: the half at most */
} cpd_thermal_bc;

/* The half's data check: T_old at a node and its image bit for bit equal (the half solve
 * keeps them so, and anything else would be dropped, not rounded); h to this relative
 * difference (the images' positions, so r_perp, differ by rounding). */
#define CPD_THERMAL_MIRROR_H_RTOL 1e-12

typedef struct cpd_thermal_energy { /* one step, all in J */
    double Q_in_J;                  /* heat absorbed from the heater */
    double Q_conv_J;                /* heat lost by convection */
    double Q_rad_J;                 /* heat lost by (linearized, as applied) radiation */
    double dE_J;                    /* change of stored heat sum C (T' - T) */
    double residual_J;              /* dE - (Q_in - Q_conv - Q_rad) */
    int cg_iterations;              /* total CG iterations in the step */
    int picard_iterations;
    int mirror_half;    /* 1: solved on the mirror half (bc.mirror and the data symmetric) */
    int mirror_quarter; /* 1: solved on the quarter (bc.quarter too; mirror_half is then 1 as well) */
} cpd_thermal_energy;

/* Assemble and factor the reference matrix. */
cpd_status cpd_thermal_create(const cpd_grid *g, const cpd_thermal_params *p, cpd_thermal **out);

/* One backward-Euler step from T_old to T_new (K, arrays of g->n; may not alias). */
cpd_status cpd_thermal_step(cpd_thermal *th, const cpd_thermal_bc *bc, const double *T_old_K, double *T_new_K,
                            cpd_thermal_energy *e);

/* Stored heat relative to T_ref: sum rho cp V (T - T_ref) [J]. */
double cpd_thermal_stored_J(const cpd_thermal *th, const double *T_K, double T_ref_K);

/* Volume-weighted mean temperature. */
double cpd_thermal_mean_K(const cpd_thermal *th, const double *T_K);

/* Nonzeros of the Cholesky factors, summed over the azimuthal modes (for the benchmark). */
double cpd_thermal_factor_nnz(const cpd_thermal *th);

/* Unknowns of the mirror half (centre, north caps, rings up to the equator), 0 if the grid
 * failed the symmetry check at create and every step is solved whole. */
int cpd_thermal_mirror_unknowns(const cpd_thermal *th);

/* Unknowns of the quarter (the half folded again by x -> -x in the bob's material frame), 0 if there is
 * no half, nphi is odd or the grid failed the x -> -x check at create. */
int cpd_thermal_quarter_unknowns(const cpd_thermal *th);

void cpd_thermal_destroy(cpd_thermal *th);

#ifdef __cplusplus
}
#endif
#endif
