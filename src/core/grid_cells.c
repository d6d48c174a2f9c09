/* Cells over the node grid (curiepend/grid_cells.h). Vertex orders follow VTK's rules
 * so that every cell has a positive volume: a hexahedron's first face (inner shell)
 * has its right-hand normal toward the second (outer) face; a wedge's first triangle
 * has it away from the second; the base of a pyramid or tetrahedron has it toward the
 * apex (here the centre node). */
#include "curiepend/grid_cells.h"

#include <stdlib.h>
#include <string.h>

typedef struct builder {
    const cpd_grid *g;
    cpd_grid_cells *c;
} builder;

/* node at shell i, polar row j (0 = north pole .. ngamma-1 = south pole), column k */
static int64_t node(const cpd_grid *g, int i, int j, int k)
{
    if (i == 0)
        return 0;
    if (j == 0)
        return cpd_grid_pole(g, i, 0);
    if (j == g->ngamma - 1)
        return cpd_grid_pole(g, i, 1);
    return cpd_grid_ring(g, i, j, k % g->nphi);
}

static void emit(builder *b, uint8_t type, const int64_t *v, int nv)
{
    cpd_grid_cells *c = b->c;
    memcpy(c->conn + c->nconn, v, sizeof(int64_t) * (size_t)nv);
    c->nconn += nv;
    c->types[c->ncells] = type;
    c->offsets[c->ncells] = c->nconn;
    c->ncells++;
}

/* the surface patch (j, k) of shell i: a quad between rings, a triangle at a pole; its
 * vertices ordered so that the right-hand normal points outward (gamma then phi) */
static int patch(const cpd_grid *g, int i, int j, int k, int64_t v[4])
{
    const int ng = g->ngamma;
    if (j == 0) {
        v[0] = node(g, i, 0, 0), v[1] = node(g, i, 1, k), v[2] = node(g, i, 1, k + 1);
        return 3;
    }
    if (j == ng - 2) {
        v[0] = node(g, i, j, k), v[1] = node(g, i, ng - 1, 0), v[2] = node(g, i, j, k + 1);
        return 3;
    }
    v[0] = node(g, i, j, k), v[1] = node(g, i, j + 1, k), v[2] = node(g, i, j + 1, k + 1);
    v[3] = node(g, i, j, k + 1);
    return 4;
}

static void reverse(int64_t *v, int nv)
{
    for (int a = 0, z = nv - 1; a < z; a++, z--) {
        const int64_t t = v[a];
        v[a] = v[z];
        v[z] = t;
    }
}

static void shell_layer(builder *b, int i)
{
    const cpd_grid *g = b->g;
    for (int j = 0; j < g->ngamma - 1; j++)
        for (int k = 0; k < g->nphi; k++) {
            int64_t v[8], outer[4];
            const int nv = patch(g, i == 0 ? 1 : i, j, k, v);
            if (i == 0) { /* centre to shell 1: base on shell 1 facing the centre, apex last */
                reverse(v, nv);
                v[nv] = 0;
                emit(b, nv == 4 ? CPD_CELL_PYRAMID : CPD_CELL_TETRA, v, nv + 1);
                continue;
            }
            patch(g, i + 1, j, k, outer);
            if (nv == 3) {
                reverse(v, 3);
                reverse(outer, 3);
            }
            memcpy(v + nv, outer, sizeof(int64_t) * (size_t)nv);
            emit(b, nv == 4 ? CPD_CELL_HEXAHEDRON : CPD_CELL_WEDGE, v, 2 * nv);
        }
}

void cpd_grid_cells_destroy(cpd_grid_cells *c)
{
    free(c->conn);
    free(c->offsets);
    free(c->types);
    memset(c, 0, sizeof *c);
}

cpd_status cpd_grid_cells_create(const cpd_grid *g, cpd_grid_cells *out)
{
    memset(out, 0, sizeof *out);
    const long per_layer = (long)(g->ngamma - 1) * g->nphi, ncells = per_layer * (g->nr - 1);
    out->conn = malloc(sizeof(int64_t) * (size_t)(8 * ncells + 1));
    out->offsets = malloc(sizeof(int64_t) * (size_t)(ncells + 1));
    out->types = malloc((size_t)ncells + 1);
    if (!out->conn || !out->offsets || !out->types) {
        cpd_grid_cells_destroy(out);
        return cpd_error(CPD_ERR_RUNTIME, "out of memory for %ld grid cells", ncells);
    }
    builder b = { g, out };
    for (int i = 0; i < g->nr - 1; i++)
        shell_layer(&b, i);
    return cpd_ok();
}
