/* The work-precision benchmark of `curiepend bench --work-precision` (work_precision.c). */
#ifndef CPD_WORK_PRECISION_H
#define CPD_WORK_PRECISION_H

#include "curiepend/scenario.h"
#include "curiepend/status.h"

/* Runs the scenario for each dt (1..16 values dividing 4 ms) with time.scheme = paper
 * and heun to t_end_s (>= 2 s), prints the error of theta over [0, 2 s] against a
 * heun reference at min(dt)/4, the last swing's amplitude and period errors and the
 * wall times, and draws wall time against error into png_path (NULL = no figure). */
cpd_status cpd_bench_work_precision(const cpd_scenario *sc, const double *dts, int ndt, double t_end_s,
                                    const char *png_path);

#endif
