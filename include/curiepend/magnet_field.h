/* Field of a uniformly magnetized cuboid: the corrected, stable closed form of
 * docs/model.md §6 (eq:engel_field as corrected there) and its analytic gradient.
 *
 * Local (magnet) frame: centre at the origin, half-sizes a,b,c, polarization
 * J = mu0*M [T].  Global frame: the magnet body is rotated by tilt about +z and
 * its centre placed at center_m.  B in tesla, gradients in T/m, G[3*i+j] = dB_i/dx_j.
 */
#ifndef CURIEPEND_MAGNET_FIELD_H
#define CURIEPEND_MAGNET_FIELD_H

#ifdef __cplusplus
extern "C" {
#endif

#define CPD_MU0 1.25663706212e-6 /* vacuum permeability [T m/A] */

typedef struct cpd_magnet {
    double center_m[3]; /* magnet centre, global frame */
    double tilt_rad;    /* psi: rotation of the body about +z */
    double cos_tilt, sin_tilt;
    double half_m[3]; /* half side lengths, magnet frame */
    double J_T[3];    /* polarization mu0*M, magnet frame */
    /* batched path (set by cpd_magnet_field_init; a zeroed struct takes the generic one):
     * 1 + a when J lies along magnet axis a alone, else 0 (0 forces the generic path,
     * which gives the same values: the benchmark's "today" path) */
    int fast_axis;
    int untilted; /* 1 when cos(tilt) = 1 and sin(tilt) = 0 exactly */
} cpd_magnet;

/* Fill a magnet (computes cos/sin of the tilt). */
void cpd_magnet_field_init(const double center_m[3], double tilt_rad, const double half_m[3],
                           const double J_T[3], cpd_magnet *mag);

/* B at p, magnet frame (centre at origin). Finite everywhere outside the magnet,
 * including face planes and edge-extension lines. */
void cpd_magnet_field_local(const double half_m[3], const double J_T[3], const double p_m[3], double B_T[3]);

/* B and its analytic gradient at p, magnet frame. */
void cpd_magnet_field_grad_local(const double half_m[3], const double J_T[3], const double p_m[3],
                                 double B_T[3], double G_T_m[9]);

/* Global-frame versions. */
void cpd_magnet_field_at(const cpd_magnet *mag, const double p_m[3], double B_T[3]);
void cpd_magnet_field_grad(const cpd_magnet *mag, const double p_m[3], double B_T[3], double G_T_m[9]);

/* Batched: n points p (3n), outputs B (3n) and G (9n). The hot loop of the coupled step. */
void cpd_magnet_field_grad_n(const cpd_magnet *mag, int n, const double *p_m, double *B_T, double *G_T_m);

/* |H_ext| = |B| / mu0 at n points (B: 3n) into H_A_m (n): sqrt(B_x^2 + B_y^2 + B_z^2) / mu0
 * with the operations in that order, vectorized (the same bits as the scalar expression). */
void cpd_magnet_field_H_n(int n, const double *B_T, double *H_A_m);

/* 1 if p lies inside or on the surface of the magnet body, else 0. */
int cpd_magnet_field_contains(const cpd_magnet *mag, const double p_m[3]);

/* Distance from p to the magnet body's surface (0 inside). */
double cpd_magnet_field_distance(const cpd_magnet *mag, const double p_m[3]);

#ifdef __cplusplus
}
#endif
#endif
