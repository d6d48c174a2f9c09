/* The bob's structured spherical grid (docs/model.md §3): node-centred control volumes
 * in (r, gamma, phi) with faces midway between nodes, one centre volume and one
 * cap volume per pole per shell.
 *
 * Material frame: origin at the bob centre, polar axis = z (normal to the plane of
 * motion), phi measured in the x-y plane (the plane of motion) from +x.
 *
 * Node numbering (global index):
 *   0                         the centre node, r = 0
 *   1 + (i-1)*nshell + l      shell i = 1 .. nr-1, r_i = i * R / (nr-1)
 *     l = 0                   north pole cap, gamma = 0
 *     l = 1 + (j-1)*nphi + k  ring node, gamma_j = j*pi/(ngamma-1), j = 1 .. ngamma-2,
 *                             phi_k = k*2*pi/nphi, k = 0 .. nphi-1
 *     l = nshell - 1          south pole cap, gamma = pi
 *   nshell = 2 + (ngamma-2)*nphi
 * The surface shell (i = nr-1, r = R) is contiguous at the end: [first_surface, n).
 */
#ifndef CURIEPEND_GRID_H
#define CURIEPEND_GRID_H

#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cpd_grid {
    int nr;            /* radial nodes, centre and surface included (>= 2) */
    int ngamma;        /* polar nodes, both poles included (>= 3) */
    int nphi;          /* azimuthal nodes (>= 3) */
    int nshell;        /* nodes per shell = 2 + (ngamma-2)*nphi */
    int n;             /* total nodes = 1 + (nr-1)*nshell */
    int first_surface; /* index of the first surface node; nsurf = n - first_surface = nshell */
    int nsurf;         /* surface nodes */
    double R_m;        /* bob radius */
    double *pos0_m;    /* material-frame node position (3n: x,y,z) */
    double *volume_m3; /* control volume (n); sums to 4/3 pi R^3 to round-off */
    double *area_m2;   /* outer (r = R) face area of surface nodes (nsurf); sums to 4 pi R^2 */
    /* conduction graph: each undirected pair once; heat flow a->b = k*g*(T_a - T_b) */
    int nedge;
    int *edge_a;      /* (nedge) */
    int *edge_b;      /* (nedge) */
    double *edge_g_m; /* geometric conductance area/distance [m] (nedge) */
} cpd_grid;

/* Largest node count accepted (memory guard for absurd meshes). */
#define CPD_GRID_MAX_NODES 2000000

/* Build the grid; fails with CPD_ERR_INPUT on counts out of range. */
cpd_status cpd_grid_create(int nr, int ngamma, int nphi, double R_m, cpd_grid *out);

/* Free the arrays (safe on a zeroed grid). */
void cpd_grid_destroy(cpd_grid *g);

/* Node count for given counts without building (for validation and [derived]);
 * returns -1 if out of range. */
long cpd_grid_node_count(int nr, int ngamma, int nphi);

/* Index helpers (see the numbering above). */
int cpd_grid_ring(const cpd_grid *g, int i, int j, int k); /* 1<=i<nr, 1<=j<ngamma-1 */
int cpd_grid_pole(const cpd_grid *g, int i, int south);    /* 1<=i<nr */

/* The node at the mirror image of node under z -> -z (gamma -> pi - gamma): the same shell
 * and phi, ring ngamma-1-j, the caps swapped, the centre itself (docs/model.md §5 "Mirror
 * symmetry"). An index map; whether the positions agree is the caller's check. */
int cpd_grid_z_image(const cpd_grid *g, int node);

#ifdef __cplusplus
}
#endif
#endif
