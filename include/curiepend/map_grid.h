/* The grid of a design-space map (docs/map.md "Grid"): up to CPD_MAP_MAX_AXES scenario
 * keys, each with a list of values. SPEC is a list "0.01,0.015,0.02" (any key, numbers
 * or words), a range by step "from:to:step" (from, from+step, ... while <= to) or a
 * range by count "from:to/N" (N values, both ends included). Points are numbered in
 * grid order, the first axis slowest. */
#ifndef CURIEPEND_MAP_GRID_H
#define CURIEPEND_MAP_GRID_H

#include "curiepend/scenario.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CPD_MAP_MAX_AXES 4
#define CPD_MAP_MAX_VALUES 10000 /* per axis */
#define CPD_MAP_MAX_POINTS 1000000
#define CPD_MAP_VALUE_LEN 64

typedef struct cpd_map_axis {
    char key[128];  /* section.key */
    char spec[256]; /* as given */
    int n;
    char (*value)[CPD_MAP_VALUE_LEN]; /* n values as text (numbers in shortest round-trip form) */
    double *number;                   /* n values as numbers; NAN for words */
} cpd_map_axis;

typedef struct cpd_map_grid {
    int naxes;
    cpd_map_axis axis[CPD_MAP_MAX_AXES];
    long npoints;
} cpd_map_grid;

/* Parse "section.key=SPEC" into a new axis of the grid (the key must exist; values are
 * checked per point by cpd_map_grid_scenario). */
cpd_status cpd_map_grid_add(cpd_map_grid *g, const char *key_spec);
void cpd_map_grid_destroy(cpd_map_grid *g);

/* Per-axis value indices of point p (0 <= p < npoints). */
void cpd_map_grid_coords(const cpd_map_grid *g, long p, int *idx);

/* The scenario of point p: base with each axis's value applied (origin "--vary"),
 * then validated. A value outside its key's range is an error (CPD_ERR_INPUT); values
 * that are each fine but do not fit together (a heater window with min >= max) give
 * CPD_ERR_INPUT with *inconsistent = 1: the point is invalid, the map may go on. */
cpd_status cpd_map_grid_scenario(const cpd_map_grid *g, const cpd_scenario *base, long p, cpd_scenario *sc,
                                 int *inconsistent);

#ifdef __cplusplus
}
#endif
#endif
