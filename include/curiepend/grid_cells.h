/* Cells over the bob's node grid (docs/model.md §3, numbering in curiepend/grid.h), for
 * drawing and export: the nodes are the cell vertices, so node values are point data.
 * Between shells i and i+1: hexahedra between neighbouring rings and wedges at the two
 * poles; between the centre and shell 1: pyramids and tetrahedra. The cells fill the
 * polyhedral ball through the nodes exactly once. Cell types and vertex order follow VTK
 * (tetra 10, hexahedron 12, wedge 13, pyramid 14). */
#ifndef CURIEPEND_GRID_CELLS_H
#define CURIEPEND_GRID_CELLS_H

#include <stdint.h>

#include "curiepend/grid.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CPD_CELL_TETRA 10
#define CPD_CELL_HEXAHEDRON 12
#define CPD_CELL_WEDGE 13
#define CPD_CELL_PYRAMID 14

typedef struct cpd_grid_cells {
    long ncells;
    long nconn;       /* entries of conn */
    int64_t *conn;    /* vertex node indices, cell after cell (nconn) */
    int64_t *offsets; /* end of each cell in conn (ncells), the VTK convention */
    uint8_t *types;   /* VTK cell type per cell (ncells) */
} cpd_grid_cells;

/* Build the cells of g; free with cpd_grid_cells_destroy. */
cpd_status cpd_grid_cells_create(const cpd_grid *g, cpd_grid_cells *out);
void cpd_grid_cells_destroy(cpd_grid_cells *c);

#ifdef __cplusplus
}
#endif
#endif
