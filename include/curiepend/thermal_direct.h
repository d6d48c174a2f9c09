/* The obvious alternative to thermal.c's solver, kept as an independent check and as
 * the benchmark's baseline: assemble the full 3-D matrix of one backward-Euler step
 * (C/dt + K + S*, the same equations as thermal.h, linearized about T_old) and solve
 * it with a fresh CHOLMOD factorization (analyze + factorize + solve), i.e.
 * "refactor every step". Slow by design; not used by the simulation. */
#ifndef CURIEPEND_THERMAL_DIRECT_H
#define CURIEPEND_THERMAL_DIRECT_H

#include "curiepend/thermal.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cpd_thermal_direct_stats {
    double nnz_L;     /* nonzeros of the 3-D Cholesky factor */
    double analyze_s; /* symbolic analysis (ordering) */
    double factor_s;  /* numeric factorization */
    double solve_s;   /* one forward/back solve */
} cpd_thermal_direct_stats;

/* One step from T_old (one linearization, no Picard) into T_new. */
cpd_status cpd_thermal_direct_step(const cpd_grid *g, const cpd_thermal_params *p, const cpd_thermal_bc *bc,
                                   const double *T_old_K, double *T_new_K, cpd_thermal_direct_stats *stats);

#ifdef __cplusplus
}
#endif
#endif
