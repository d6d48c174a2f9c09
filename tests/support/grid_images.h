/* Test support: a node's images under the bob's two mirror reflections (grid.h numbering,
 * docs/model.md §5 "Mirror symmetry"), computed from the grid's indices alone, so a test
 * does not take them from the code it checks. */
#ifndef CPD_TEST_GRID_IMAGES_H
#define CPD_TEST_GRID_IMAGES_H

#include "curiepend/grid.h"

/* the node at gamma -> pi - gamma (z -> -z) */
int cpd_test_z_image(const cpd_grid *g, int i);
/* the node at phi -> pi - phi (x -> -x in the material frame; nphi even) */
int cpd_test_x_image(const cpd_grid *g, int i);

#endif
