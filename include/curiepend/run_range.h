/* The extremes of a run over its snapshots, gathered while it runs: T and |M| over every
 * node of every snapshot and theta over the snapshots, the ranges = run of the frames'
 * colours and strip chart (README "Colour ranges"). Added snapshot by snapshot from the
 * states the archive stores, they equal what reading the archive gives
 * (the io layer's archive ranges and theta column, curiepend/archive.h), so the run does not
 * read its archive a second time for them (tests/io/test_run_range.c). */
#ifndef CURIEPEND_RUN_RANGE_H
#define CURIEPEND_RUN_RANGE_H

#include "curiepend/model.h"
#include "curiepend/scene.h"
#include "curiepend/state.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cpd_run_range {
    long snapshots;      /* states added */
    double T_K[2];       /* min, max of T over every node [K] */
    double Mabs_A_m[2];  /* min, max of |M| over every node [A/m] */
    double theta_rad[2]; /* min, max of theta [rad] */
} cpd_run_range;

/* Empty: no snapshot yet (min +inf, max -inf). */
void cpd_run_range_init(cpd_run_range *r);

/* Add the state of one snapshot (every node of m's grid). */
void cpd_run_range_add(cpd_run_range *r, const cpd_model *m, const cpd_state *s);

/* The extremes as the scene's run ranges (cpd_scene_set_run_ranges), before the first
 * cpd_scene_update of the frames. CPD_ERR_INPUT when no snapshot was added. */
cpd_status cpd_run_range_to_scene(const cpd_run_range *r, cpd_scene *scn);

#ifdef __cplusplus
}
#endif
#endif
