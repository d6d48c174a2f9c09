/* The complete state of a run between two steps as a list of named arrays, for
 * archives and restarts (docs/model.md §5: what the next cpd_step reads besides the
 * model). The core knows no file format: the io library (curiepend/archive.h) writes
 * and reads these fields. Writing every field back into a state of the same model and
 * calling cpd_snapshot_restored gives a state whose next steps are bit-identical to
 * those of the original. */
#ifndef CURIEPEND_SNAPSHOT_H
#define CURIEPEND_SNAPSHOT_H

#include <stddef.h>

#include "curiepend/model.h"
#include "curiepend/state.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum { CPD_SNAP_F64 = 0, CPD_SNAP_I64 = 1, CPD_SNAP_I32 = 2 } cpd_snap_type;
typedef enum { CPD_SNAP_ONE = 0, CPD_SNAP_NODES = 1, CPD_SNAP_SURFACE = 2 } cpd_snap_extent;

typedef struct cpd_snap_field {
    const char *name;       /* "T_K": the unit is in the name */
    const char *unit;       /* "K" ("1" when dimensionless) */
    const char *what;       /* one line for the archive's attributes and the README */
    cpd_snap_type type;     /* F64 = double, I64 = long (64 bits), I32 = int */
    cpd_snap_extent extent; /* per snapshot: one value, one per node or one per surface node */
    int components;         /* values per node (3 for vectors), 1 otherwise */
    int restart;            /* 1 = read by the next step; 0 = what the last step observed */
    void *data;             /* into the state: valid until the next cpd_step or destroy */
    size_t count;           /* values per snapshot = extent size * components */
} cpd_snap_field;

#define CPD_SNAP_MAX_FIELDS 48

/* The fields of s (pointers into s; take them again after every step: buffers are
 * swapped). Returns the number written to out (at most max). */
int cpd_snapshot_fields(const cpd_model *m, cpd_state *s, cpd_snap_field *out, int max);

/* After every field of cpd_snapshot_fields has been written: check the values (step in
 * range, t consistent with step, finite temperatures and angles) and re-derive what is
 * not stored. Fails with CPD_ERR_INPUT naming the first bad value. */
cpd_status cpd_snapshot_restored(const cpd_model *m, cpd_state *s);

#ifdef __cplusplus
}
#endif
#endif
