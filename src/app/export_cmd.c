/* `curiepend export DIR --format vtk --out DIR2 [--from T0] [--to T1] [--every N]`:
 * the archive as a ParaView time series: DIR2/bob.pvd (one entry per snapshot with its
 * time), DIR2/bob_NNNNN.vtu (the node grid's cells, global frame: the bob swings;
 * point data T_C, M_A_m, absM_A_m, the archive's values) and DIR2/magnet.vtu (the box). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "curiepend/atomic_file.h"
#include "curiepend/grid_cells.h"
#include "curiepend/vtk_out.h"
#include "frame_writer.h"

#define KELVIN 273.15

static void export_usage(void)
{
    printf("usage: curiepend export DIR --format vtk --out DIR2 [--from T0_s] [--to T1_s] [--every N] "
           "[--quiet]\n"
           "\n"
           "Writes the archive DIR/run.h5 as VTK XML files for ParaView (binary, appended raw):\n"
           "  DIR2/bob.pvd          the time series: open this one (one step per snapshot, t in s)\n"
           "  DIR2/bob_NNNNN.vtu    snapshot NNNNN: the bob's cells over its nodes in the global frame\n"
           "                        (the bob swings), point data T_C, M_A_m (vector), absM_A_m\n"
           "  DIR2/magnet.vtu       the magnet's box\n"
           "DIR is only read; DIR2 may not be DIR.\n");
}

typedef struct export_job {
    const char *dir, *out;
    double from_s, to_s;
    long every;
    const cpd_model *m;
    cpd_grid_cells cells;
    double *pos, *T_C;
    long n_written;
    char **files;
    double *times;
} export_job;

static cpd_status write_snapshot(export_job *j, long k, const cpd_state *s)
{
    const cpd_grid *g = &j->m->grid;
    cpd_model_node_positions(j->m, s->theta_rad, j->pos);
    for (int i = 0; i < g->n; i++)
        j->T_C[i] = s->T_K[i] - KELVIN;
    const cpdio_vtu_array pd[3] = { { "T_C", 1, j->T_C },
                                    { "M_A_m", 3, s->M_A_m },
                                    { "absM_A_m", 1, s->Mabs_A_m } };
    const cpdio_vtu v = { .npoints = g->n,
                          .points_m = j->pos,
                          .ncells = j->cells.ncells,
                          .conn = j->cells.conn,
                          .offsets = j->cells.offsets,
                          .types = j->cells.types,
                          .narrays = 3,
                          .point_data = pd,
                          .time_s = s->t_s };
    char name[64], path[4200];
    snprintf(name, sizeof name, "bob_%05ld.vtu", k);
    snprintf(path, sizeof path, "%s/%s", j->out, name);
    cpd_status st = cpdio_vtu_write(path, &v);
    if (st.code)
        return st;
    j->files[j->n_written] = strdup(name);
    j->times[j->n_written++] = s->t_s;
    return j->files[j->n_written - 1] ? cpd_ok() : cpd_error(CPD_ERR_RUNTIME, "out of memory");
}

static cpd_status visit(void *ctx, long k, cpd_state *s, const cpd_scene *scn)
{
    (void)scn;
    export_job *j = ctx;
    if (k % j->every != 0 || s->t_s < j->from_s || s->t_s > j->to_s)
        return cpd_ok();
    return write_snapshot(j, k, s);
}

/* the magnet box: corners c + Rz(tilt) (+-a, +-b, +-c), one hexahedron */
static cpd_status write_magnet(const export_job *j)
{
    const cpd_magnet *mg = &j->m->magnet;
    static const int sgn[8][3] = { { -1, -1, -1 }, { 1, -1, -1 }, { 1, 1, -1 }, { -1, 1, -1 },
                                   { -1, -1, 1 },  { 1, -1, 1 },  { 1, 1, 1 },  { -1, 1, 1 } };
    double p[24];
    const double c = cos(mg->tilt_rad), s = sin(mg->tilt_rad);
    for (int i = 0; i < 8; i++) {
        const double x = sgn[i][0] * mg->half_m[0], y = sgn[i][1] * mg->half_m[1],
                     z = sgn[i][2] * mg->half_m[2];
        p[3 * i] = mg->center_m[0] + c * x - s * y;
        p[3 * i + 1] = mg->center_m[1] + s * x + c * y;
        p[3 * i + 2] = mg->center_m[2] + z;
    }
    const int64_t conn[8] = { 0, 1, 2, 3, 4, 5, 6, 7 }, off[1] = { 8 };
    const uint8_t type[1] = { CPD_CELL_HEXAHEDRON };
    const cpdio_vtu v = { .npoints = 8,
                          .points_m = p,
                          .ncells = 1,
                          .conn = conn,
                          .offsets = off,
                          .types = type,
                          .narrays = 0,
                          .point_data = NULL,
                          .time_s = NAN };
    char path[4200];
    snprintf(path, sizeof path, "%s/magnet.vtu", j->out);
    return cpdio_vtu_write(path, &v);
}

static cpd_status export_all(export_job *j, cpdio_archive *a, const cpd_model *m)
{
    const long n = cpdio_archive_count(a);
    if (n == 0)
        return cpd_error(CPD_ERR_INPUT, "%s/run.h5 holds no snapshot", j->dir);
    cpd_state s;
    cpd_status st = cpd_state_create_static(m, &s);
    if (st.code)
        return st;
    j->m = m;
    j->pos = malloc(sizeof(double) * 3 * (size_t)m->grid.n);
    j->T_C = malloc(sizeof(double) * (size_t)m->grid.n);
    j->files = calloc((size_t)n, sizeof *j->files);
    j->times = malloc(sizeof(double) * (size_t)n);
    if (!j->pos || !j->T_C || !j->files || !j->times)
        st = cpd_error(CPD_ERR_RUNTIME, "out of memory");
    if (!st.code)
        st = cpd_grid_cells_create(&m->grid, &j->cells);
    if (!st.code)
        st = cpd_out_beside_run("export", j->dir, j->out);
    if (!st.code)
        st = write_magnet(j);
    for (long k = 0; !st.code && k < n; k++) {
        st = cpdio_archive_read(a, k, m, &s);
        if (!st.code)
            st = visit(j, k, &s, NULL);
    }
    char path[4200];
    snprintf(path, sizeof path, "%s/bob.pvd", j->out);
    if (!st.code) /* last: the collection appears once every file it lists is there */
        st = cpdio_pvd_write(path, j->n_written, (const char *const *)j->files, j->times);
    cpd_state_destroy(&s);
    return st;
}

static void free_job(export_job *j)
{
    for (long i = 0; j->files && i < j->n_written; i++)
        free(j->files[i]);
    free(j->files);
    free(j->times);
    free(j->pos);
    free(j->T_C);
    cpd_grid_cells_destroy(&j->cells);
}

int cpd_cmd_export(int argc, char **argv)
{
    const char *out = NULL, *format = NULL, *from = NULL, *to = NULL, *every = NULL;
    int quiet = 0;
    const cpd_opt opts[] = {
        { "--out", CPD_OPT_STRING, NULL, &out },     { "--format", CPD_OPT_STRING, NULL, &format },
        { "--from", CPD_OPT_STRING, NULL, &from },   { "--to", CPD_OPT_STRING, NULL, &to },
        { "--every", CPD_OPT_STRING, NULL, &every }, { "--quiet", CPD_OPT_FLAG, &quiet, NULL },
    };
    cpd_cli cli;
    cpd_status st = cpd_cli_parse(argc, argv, opts, 6, &cli);
    if (st.code)
        return cpd_cli_fail("export", st);
    if (cli.help) {
        export_usage();
        return 0;
    }
    if (!cli.scenario_path || !out || cli.nsets)
        return cpd_cli_fail("export",
                            cpd_error(CPD_ERR_INPUT, "usage: curiepend export DIR --format vtk --out DIR2 "
                                                     "(no --set: the archive is exported as it is)"));
    if (!format || strcmp(format, "vtk") != 0)
        return cpd_cli_fail("export", cpd_error(CPD_ERR_INPUT, "--format %s: the one format is vtk",
                                                format ? format : "(missing)"));
    export_job j;
    memset(&j, 0, sizeof j);
    j.dir = cli.scenario_path;
    j.out = out;
    j.from_s = -INFINITY, j.to_s = INFINITY, j.every = 1;
    double e = 1;
    st = from ? cpd_cli_double("--from", from, &j.from_s) : cpd_ok();
    if (!st.code && to)
        st = cpd_cli_double("--to", to, &j.to_s);
    if (!st.code && every)
        st = cpd_cli_double("--every", every, &e);
    if (!st.code && (e < 1 || e > 1e9 || e != floor(e)))
        st = cpd_error(CPD_ERR_INPUT, "--every %s: need a whole number >= 1", every);
    j.every = (long)e;
    cpdio_archive *a = NULL;
    cpd_model m;
    memset(&m, 0, sizeof m);
    static const char *const allowed[] = { "output." };
    if (!st.code)
        st = cpd_archive_model(j.dir, NULL, 0, allowed, 1, &a, &m);
    if (!st.code)
        st = export_all(&j, a, &m);
    const long written = j.n_written;
    free_job(&j);
    cpdio_archive_close(a);
    cpd_model_destroy(&m);
    if (st.code)
        return cpd_cli_fail("export", st);
    if (!quiet)
        fprintf(stderr, "curiepend export: %ld snapshots -> %s/bob.pvd\n", written, out);
    return 0;
}
