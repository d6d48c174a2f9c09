/* The run archive (curiepend/archive.h) against the in-memory state: every field of
 * every snapshot reads back bit for bit; a state restored from a snapshot continues
 * bit-identically to the original (the restart claim); the ranges are the extremes over
 * the nodes; the cells fill the ball (volumes from their vertices sum to the volume of
 * the polyhedral ball, independent of the control volumes); bad files fail with
 * CPD_ERR_INPUT. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "check.h"
#include "curiepend/archive.h"
#include "curiepend/step.h"
#include "curiepend/grid_cells.h"
#include "curiepend/snapshot.h"

#define NSNAP 4
#define EVERY 7 /* steps between snapshots */

typedef struct copy {
    cpd_snap_field f[CPD_SNAP_MAX_FIELDS];
    void *data[CPD_SNAP_MAX_FIELDS];
    int n;
} copy;

static size_t bytes_of(const cpd_snap_field *f)
{
    return f->count * (f->type == CPD_SNAP_I32 ? 4 : 8);
}

static void take_copy(const cpd_model *m, cpd_state *s, copy *c)
{
    c->n = cpd_snapshot_fields(m, s, c->f, CPD_SNAP_MAX_FIELDS);
    for (int i = 0; i < c->n; i++) {
        c->data[i] = malloc(bytes_of(&c->f[i]));
        memcpy(c->data[i], c->f[i].data, bytes_of(&c->f[i]));
    }
}

static int same_as_copy(const cpd_model *m, cpd_state *s, const copy *c, const char **which)
{
    cpd_snap_field f[CPD_SNAP_MAX_FIELDS];
    const int n = cpd_snapshot_fields(m, s, f, CPD_SNAP_MAX_FIELDS);
    if (n != c->n)
        return 0;
    for (int i = 0; i < n; i++)
        if (memcmp(f[i].data, c->data[i], bytes_of(&f[i])) != 0) {
            *which = f[i].name;
            return 0;
        }
    return 1;
}

static void free_copy(copy *c)
{
    for (int i = 0; i < c->n; i++)
        free(c->data[i]);
}

static void small_model(cpd_model *m)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    sc.nr = 4, sc.ngamma = 5, sc.nphi = 8;
    sc.theta0_deg = 25.0; /* inside the heater window: heat flows, |M| changes */
    sc.t_end_s = 0.1;
    cpd_status st = cpd_model_create(&sc, m);
    CHECK(!st.code, "model: %s", st.msg);
}

static void write_run(const cpd_model *m, const char *path, copy *snaps, copy *cont)
{
    cpd_state s;
    cpd_status st = cpd_state_create(m, &s);
    CHECK(!st.code, "state: %s", st.msg);
    cpdio_archive *a = NULL;
    st = cpdio_archive_create(path, m, "[time]\nt_end_s = 0.1\n", "curiepend test", 0, &a);
    CHECK(!st.code, "create: %s", st.msg);
    for (int k = 0; k < NSNAP && a; k++) {
        if (k)
            for (int j = 0; j < EVERY; j++)
                cpd_step(m, &s);
        take_copy(m, &s, &snaps[k]);
        char row[64];
        const int len = snprintf(row, sizeof row, "row %d\n", k);
        st = cpdio_archive_append(a, m, &s, row, (size_t)len);
        CHECK(!st.code, "append %d: %s", k, st.msg);
    }
    st = cpdio_archive_close(a);
    CHECK(!st.code, "close: %s", st.msg);
    /* the original goes on: EVERY more steps from the last snapshot */
    for (int j = 0; j < EVERY; j++)
        cpd_step(m, &s);
    take_copy(m, &s, cont);
    cpd_state_destroy(&s);
}

static void test_roundtrip(const cpd_model *m, const char *path)
{
    copy snaps[NSNAP], cont;
    write_run(m, path, snaps, &cont);
    cpdio_archive *a = NULL;
    cpd_status st = cpdio_archive_open(path, &a);
    CHECK(!st.code, "open: %s", st.msg);
    if (!a)
        return;
    CHECK(cpdio_archive_count(a) == NSNAP, "count %ld", cpdio_archive_count(a));
    CHECK(strcmp(cpdio_archive_program(a), "curiepend test") == 0, "program %s", cpdio_archive_program(a));
    CHECK(strcmp(cpdio_archive_scenario(a), "[time]\nt_end_s = 0.1\n") == 0, "scenario text");
    st = cpdio_archive_check_model(a, m);
    CHECK(!st.code, "check_model: %s", st.msg);
    cpd_state r;
    st = cpd_state_create(m, &r);
    CHECK(!st.code, "state: %s", st.msg);
    for (int k = NSNAP - 1; k >= 0; k--) { /* any order: every snapshot stands alone */
        st = cpdio_archive_read(a, k, m, &r);
        CHECK(!st.code, "read %d: %s", k, st.msg);
        const char *which = "count";
        CHECK(same_as_copy(m, &r, &snaps[k], &which), "snapshot %d: field %s differs", k, which);
    }
    /* restart: from the last snapshot, the same EVERY steps give the same bits */
    st = cpdio_archive_read(a, NSNAP - 1, m, &r);
    for (int j = 0; j < EVERY; j++)
        cpd_step(m, &r);
    const char *which = "count";
    CHECK(same_as_copy(m, &r, &cont, &which), "continued state: field %s differs", which);
    /* trace text and columns */
    char *text = NULL;
    size_t len = 0;
    st = cpdio_archive_trace(a, 2, &text, &len);
    CHECK(!st.code && text && strcmp(text, "row 0\nrow 1\nrow 2\n") == 0, "trace up to 2: '%s' %s",
          text ? text : "", st.msg);
    free(text);
    double t[NSNAP], steps[NSNAP];
    st = cpdio_archive_column(a, "t_s", t);
    CHECK(!st.code, "column: %s", st.msg);
    cpdio_archive_column(a, "step", steps);
    for (int k = 0; k < NSNAP; k++)
        CHECK(steps[k] == k * EVERY && t[k] == steps[k] * m->dt_s, "snapshot %d: step %g t %g", k, steps[k],
              t[k]);
    /* ranges: the extremes over all nodes of all snapshots */
    double TK[2], MA[2], tlo = INFINITY, thi = -INFINITY, mlo = INFINITY, mhi = -INFINITY;
    for (int k = 0; k < NSNAP; k++)
        for (int i = 0; i < snaps[k].n; i++) {
            const cpd_snap_field *f = &snaps[k].f[i];
            const double *v = snaps[k].data[i];
            for (size_t j = 0; j < f->count && f->extent == CPD_SNAP_NODES; j++) {
                if (strcmp(f->name, "T_K") == 0)
                    tlo = fmin(tlo, v[j]), thi = fmax(thi, v[j]);
                if (strcmp(f->name, "Mabs_A_m") == 0)
                    mlo = fmin(mlo, v[j]), mhi = fmax(mhi, v[j]);
            }
        }
    st = cpdio_archive_ranges(a, 0, NSNAP - 1, TK, MA);
    CHECK(!st.code && TK[0] == tlo && TK[1] == thi && MA[0] == mlo && MA[1] == mhi,
          "ranges T [%g %g] want [%g %g], |M| [%g %g] want [%g %g] %s", TK[0], TK[1], tlo, thi, MA[0], MA[1],
          mlo, mhi, st.msg);
    CHECK(thi > tlo && mhi > mlo, "the test run must change T and |M|: T [%g %g]", tlo, thi);
    st = cpdio_archive_read(a, NSNAP, m, &r);
    CHECK(st.code == CPD_ERR_INPUT, "reading past the end: %d", st.code);
    cpd_state_destroy(&r);
    cpdio_archive_close(a);
    for (int k = 0; k < NSNAP; k++)
        free_copy(&snaps[k]);
    free_copy(&cont);
}

/* signed volume of a tetrahedron */
static double tet(const double *a, const double *b, const double *c, const double *d)
{
    double u[3], v[3], w[3];
    for (int i = 0; i < 3; i++)
        u[i] = b[i] - a[i], v[i] = c[i] - a[i], w[i] = d[i] - a[i];
    return (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
            u[2] * (v[0] * w[1] - v[1] * w[0])) /
           6.0;
}

static void test_cells(const cpd_model *m)
{
    const cpd_grid *g = &m->grid;
    cpd_grid_cells c;
    cpd_status st = cpd_grid_cells_create(g, &c);
    CHECK(!st.code, "cells: %s", st.msg);
    CHECK(c.ncells == (long)(g->nr - 1) * (g->ngamma - 1) * g->nphi, "ncells %ld", c.ncells);
    /* volume of the polyhedral ball: every cell as a cone from the centre node over its
     * outer surface would need faces; instead: the surface triangles of shell nr-1 as
     * cones from the origin (independent of the cells), against the cells' own volumes by
     * a tetrahedral split about their first vertex (exact for planar-faced cells only, so
     * compared to 1e-3) */
    const double *p = g->pos0_m;
    double vol = 0.0;
    int negative = 0;
    long start = 0;
    for (long k = 0; k < c.ncells; k++) {
        const int64_t *v = c.conn + start;
        const long nv = c.offsets[k] - start;
        double cv = 0.0;
        if (c.types[k] == CPD_CELL_TETRA)
            cv = tet(p + 3 * v[0], p + 3 * v[1], p + 3 * v[2], p + 3 * v[3]);
        else if (c.types[k] == CPD_CELL_PYRAMID)
            cv = tet(p + 3 * v[0], p + 3 * v[1], p + 3 * v[2], p + 3 * v[4]) +
                 tet(p + 3 * v[0], p + 3 * v[2], p + 3 * v[3], p + 3 * v[4]);
        else if (c.types[k] == CPD_CELL_WEDGE) /* VTK: (0,1,2) faces away from (3,4,5) */
            cv = -(tet(p + 3 * v[0], p + 3 * v[1], p + 3 * v[2], p + 3 * v[3]) +
                   tet(p + 3 * v[1], p + 3 * v[2], p + 3 * v[3], p + 3 * v[4]) +
                   tet(p + 3 * v[2], p + 3 * v[3], p + 3 * v[4], p + 3 * v[5]));
        else if (c.types[k] == CPD_CELL_HEXAHEDRON) { /* VTK: (0,1,2,3) faces (4,5,6,7) */
            static const int T6[6][4] = { { 0, 1, 2, 6 }, { 0, 2, 3, 6 }, { 0, 3, 7, 6 },
                                          { 0, 7, 4, 6 }, { 0, 4, 5, 6 }, { 0, 5, 1, 6 } };
            for (int t = 0; t < 6; t++)
                cv += tet(p + 3 * v[T6[t][0]], p + 3 * v[T6[t][1]], p + 3 * v[T6[t][2]], p + 3 * v[T6[t][3]]);
        }
        CHECK(nv >= 4 && nv <= 8, "cell %ld has %ld vertices", k, nv);
        negative += !(cv > 0.0);
        vol += cv;
        start = c.offsets[k];
    }
    CHECK(negative == 0, "%d cells with a non-positive volume", negative);
    /* the polyhedral ball's volume from its surface alone: cones from the centre over
     * the surface patches' triangles (poles: triangles, elsewhere: two per quad) */
    double surf = 0.0;
    const int i = g->nr - 1;
    const double o[3] = { 0, 0, 0 };
    for (int j = 0; j < g->ngamma - 1; j++)
        for (int k = 0; k < g->nphi; k++) {
            const int k1 = (k + 1) % g->nphi;
            const int a0 = j == 0 ? cpd_grid_pole(g, i, 0) : cpd_grid_ring(g, i, j, k);
            const int a1 = j == 0 ? a0 : cpd_grid_ring(g, i, j, k1);
            const int b0 = j + 1 == g->ngamma - 1 ? cpd_grid_pole(g, i, 1) : cpd_grid_ring(g, i, j + 1, k);
            const int b1 = j + 1 == g->ngamma - 1 ? b0 : cpd_grid_ring(g, i, j + 1, k1);
            if (a0 != a1)
                surf += tet(o, p + 3 * a0, p + 3 * b0, p + 3 * a1);
            if (b0 != b1)
                surf += tet(o, p + 3 * a1, p + 3 * b0, p + 3 * b1);
        }
    CHECK(fabs(vol - surf) <= 1e-3 * surf, "cells %.9g m^3 vs polyhedral ball %.9g m^3", vol, surf);
    cpd_grid_cells_destroy(&c);
}

static void write_bytes(const char *path, const void *b, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (f) {
        fwrite(b, 1, n, f);
        fclose(f);
    }
}

static void test_bad_files(const char *dir, const char *good)
{
    char path[4200];
    cpdio_archive *a = NULL;
    snprintf(path, sizeof path, "%s/missing.h5", dir);
    cpd_status st = cpdio_archive_open(path, &a);
    CHECK(st.code == CPD_ERR_INPUT && !a && strstr(st.msg, "missing.h5"), "missing: %d %s", st.code, st.msg);
    snprintf(path, sizeof path, "%s/text.h5", dir);
    write_bytes(path, "[time]\nt_end_s = 1\n", 19);
    st = cpdio_archive_open(path, &a);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "not an HDF5 file"), "text: %d %s", st.code, st.msg);
    /* truncated copies of a good archive */
    FILE *f = fopen(good, "rb");
    static char buf[1 << 22];
    const size_t n = f ? fread(buf, 1, sizeof buf, f) : 0;
    if (f)
        fclose(f);
    const size_t cuts[] = { 0, 100, 2000, n / 2, n - 1 };
    for (size_t c = 0; c < sizeof cuts / sizeof cuts[0]; c++) {
        snprintf(path, sizeof path, "%s/cut.h5", dir);
        write_bytes(path, buf, cuts[c]);
        st = cpdio_archive_open(path, &a);
        CHECK(st.code == CPD_ERR_INPUT && !a, "truncated to %zu bytes: %d %s", cuts[c], st.code, st.msg);
        cpdio_archive_close(a);
        a = NULL;
    }
}

int main(void)
{
    const char *dir = CPD_TEST_TMP;
    mkdir(dir, 0777);
    char path[4200];
    snprintf(path, sizeof path, "%s/run.h5", dir);
    cpd_model m;
    small_model(&m);
    test_roundtrip(&m, path);
    test_cells(&m);
    test_bad_files(dir, path);
    cpd_model_destroy(&m);
    return check_exit("test_archive");
}
