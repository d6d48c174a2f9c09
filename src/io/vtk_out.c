/* VTK XML output (curiepend/vtk_out.h): the XML header names every array with its
 * offset into the appended block; the block holds, per array, a UInt64 byte count and
 * the raw little-endian values (VTK's "appended raw" encoding). */
#include "curiepend/vtk_out.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "curiepend/atomic_file.h"

typedef struct block {
    const char *type, *name;
    int components;
    const void *data;
    uint64_t bytes;
} block;

static void header_array(FILE *f, const block *b, uint64_t offset, const char *indent)
{
    fprintf(f, "%s<DataArray type=\"%s\"", indent, b->type);
    if (b->name)
        fprintf(f, " Name=\"%s\"", b->name);
    if (b->components > 1)
        fprintf(f, " NumberOfComponents=\"%d\"", b->components);
    fprintf(f, " format=\"appended\" offset=\"%llu\"/>\n", (unsigned long long)offset);
}

static int is_little_endian(void)
{
    const uint16_t one = 1;
    return *(const uint8_t *)&one == 1;
}

cpd_status cpdio_vtu_write(const char *path, const cpdio_vtu *g)
{
    if (!is_little_endian())
        return cpd_error(CPD_ERR_RUNTIME, "%s: VTK output assumes a little-endian machine", path);
    if (g->narrays > 16)
        return cpd_error(CPD_ERR_INPUT, "%s: at most 16 point arrays", path);
    block b[24];
    int nb = 0;
    const int has_time = !isnan(g->time_s);
    if (has_time)
        b[nb++] = (block){ "Float64", "TimeValue", 1, &g->time_s, 8 };
    const int first_pd = nb;
    for (int i = 0; i < g->narrays; i++)
        b[nb++] =
            (block){ "Float64", g->point_data[i].name, g->point_data[i].components, g->point_data[i].data,
                     8ull * (uint64_t)g->npoints * (uint64_t)g->point_data[i].components };
    const int pts = nb;
    b[nb++] = (block){ "Float64", "Points", 3, g->points_m, 24ull * (uint64_t)g->npoints };
    const int cells = nb;
    const uint64_t nconn = g->ncells ? (uint64_t)g->offsets[g->ncells - 1] : 0;
    b[nb++] = (block){ "Int64", "connectivity", 1, g->conn, 8 * nconn };
    b[nb++] = (block){ "Int64", "offsets", 1, g->offsets, 8ull * (uint64_t)g->ncells };
    b[nb++] = (block){ "UInt8", "types", 1, g->types, (uint64_t)g->ncells };
    uint64_t off[24], o = 0;
    for (int i = 0; i < nb; i++)
        off[i] = o, o += 8 + b[i].bytes;

    cpdio_afile a;
    cpd_status st = cpdio_afile_open(&a, path);
    if (st.code)
        return st;
    FILE *f = a.f;
    fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
               "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <UnstructuredGrid>\n");
    if (has_time) {
        fprintf(f, "    <FieldData>\n");
        fprintf(
            f,
            "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"appended\" "
            "offset=\"0\"/>\n    </FieldData>\n");
    }
    fprintf(f, "    <Piece NumberOfPoints=\"%ld\" NumberOfCells=\"%ld\">\n", g->npoints, g->ncells);
    fprintf(f, "      <PointData%s%s%s>\n", g->narrays ? " Scalars=\"" : "",
            g->narrays ? g->point_data[0].name : "", g->narrays ? "\"" : "");
    for (int i = first_pd; i < pts; i++)
        header_array(f, &b[i], off[i], "        ");
    fprintf(f, "      </PointData>\n      <Points>\n");
    block p = b[pts];
    p.name = NULL;
    header_array(f, &p, off[pts], "        ");
    fprintf(f, "      </Points>\n      <Cells>\n");
    for (int i = cells; i < nb; i++)
        header_array(f, &b[i], off[i], "        ");
    fprintf(f,
            "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding=\"raw\">\n   _");
    for (int i = 0; i < nb; i++) {
        fwrite(&b[i].bytes, 8, 1, f);
        if (b[i].bytes)
            fwrite(b[i].data, 1, (size_t)b[i].bytes, f);
    }
    fprintf(f, "\n  </AppendedData>\n</VTKFile>\n");
    return cpdio_afile_commit(&a);
}

cpd_status cpdio_pvd_write(const char *path, long n, const char *const *files, const double *t_s)
{
    cpdio_afile a;
    cpd_status st = cpdio_afile_open(&a, path);
    if (st.code)
        return st;
    fprintf(a.f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
                 "byte_order=\"LittleEndian\">\n  <Collection>\n");
    for (long i = 0; i < n; i++)
        fprintf(a.f, "    <DataSet timestep=\"%.17g\" group=\"\" part=\"0\" file=\"%s\"/>\n", t_s[i],
                files[i]);
    fprintf(a.f, "  </Collection>\n</VTKFile>\n");
    return cpdio_afile_commit(&a);
}
