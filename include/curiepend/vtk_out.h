/* VTK XML files for ParaView (io library): unstructured grids (.vtu) in binary
 * "appended raw" encoding with UInt64 block headers, and .pvd collections listing them
 * with their time values. Files are written atomically (curiepend/atomic_file.h). */
#ifndef CURIEPEND_VTK_OUT_H
#define CURIEPEND_VTK_OUT_H

#include <stddef.h>
#include <stdint.h>

#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cpdio_vtu_array {
    const char *name;   /* "T_C": the unit in the name */
    int components;     /* 1 or 3 */
    const double *data; /* npoints * components, Float64 */
} cpdio_vtu_array;

typedef struct cpdio_vtu {
    long npoints;
    const double *points_m; /* 3 * npoints */
    long ncells;
    const int64_t *conn;    /* vertex indices, cell after cell */
    const int64_t *offsets; /* end of each cell in conn (ncells) */
    const uint8_t *types;   /* VTK cell types (ncells) */
    int narrays;
    const cpdio_vtu_array *point_data;
    double time_s; /* written as the field TimeValue; NAN = none */
} cpdio_vtu;

cpd_status cpdio_vtu_write(const char *path, const cpdio_vtu *g);

/* A collection: files[i] (names relative to the .pvd) at times t_s[i]. */
cpd_status cpdio_pvd_write(const char *path, long n, const char *const *files, const double *t_s);

#ifdef __cplusplus
}
#endif
#endif
