/* Test fixture: a synthetic scene (uniform fields, default paper geometry) for the
 * renderer's tests and golden images, built without running the simulation. */
#ifndef CPD_TEST_SCENE_FIXTURE_H
#define CPD_TEST_SCENE_FIXTURE_H

#include "curiepend/scene.h"

/* Uniform temperature T_C and |M| M_A_m on a grid of the given size, bob at theta, default
 * paper geometry (L = 0.115 m, R = 0.015 m, 5 cm magnet at 30 deg, gap 1 cm, placed by
 * cpd_model_magnet_for_gap). Free with cpd_scene_destroy. */
cpd_status cpd_test_scene_uniform(int nr, int ngamma, int nphi, double theta_rad, float T_C, float M_A_m,
                                  cpd_scene *s);

/* The strip chart's theta axis from the scene's history (as cpd_scene_update keeps it). */
void cpd_test_scene_theta_range(cpd_scene *s);
/* Copy the xy slice (slice_T_C, slice_M_A_m over (r, phi)) into every gamma row of the
 * volume fields, so a test that sets the slice sees it in the cutaway insets. */
void cpd_test_scene_volume_from_slice(cpd_scene *s);

#endif
