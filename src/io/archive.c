/* The run archive in HDF5 (curiepend/archive.h; layout in README "The run archive").
 * Datasets along time are chunked one snapshot per chunk for the per-node fields
 * (shuffle + deflate level 1 + Fletcher32, each chunk written once) and 256 snapshots per chunk,
 * unfiltered, for the scalars (fixed-size chunks rewritten in place). Object times are
 * not recorded, so the same run gives the same bytes. */
#include "curiepend/archive.h"

#include "curiepend/fault.h"
#include "curiepend/grid_cells.h"
#include "archive_ring.h"
#include "h5_journal.h"

#include <hdf5.h>

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* The partly filled trace chunk is rewritten in place (journaled, checksummed again) at
 * every snapshot, so it is kept small: 16 KiB (~2 snapshots of the paper's trace) instead
 * of 64 KiB cuts the instructions per snapshot by 7 % (README "Speed"). Scalar chunks of
 * 32 rows would cut 6 % more, but then a short run has too few in-place writes that cross
 * a page for the torn-write tests (cli_resume.sh, archive_tear:N up to 151: 94 with them,
 * 280 with 256 rows). Readers do not depend on the chunk sizes. */
#define SCALAR_CHUNK 256
#define TRACE_CHUNK 16384
/* level 1: 18 % fewer instructions per snapshot than level 4 for a file 0.7 % larger
 * (callgrind, README "Speed"); readers do not depend on the level */
#define DEFLATE_LEVEL 1

struct cpdio_archive {
    hid_t file;
    int writer;
    char path[4096];
    int nfields;
    cpd_snap_field field[CPD_SNAP_MAX_FIELDS]; /* names, types and sizes (data unused) */
    hid_t dset[CPD_SNAP_MAX_FIELDS];
    int step_field; /* index of "step": the commit mark, written last */
    hid_t trace_csv, trace_end;
    long count;          /* complete snapshots */
    long long trace_len; /* bytes in /trace/csv */
    char *scenario;
    char program[128];
    int n, nsurf;
    int frames;
    int fd;                    /* the writer's own descriptor, for reserving disk space */
    long long reserve_len;     /* bytes kept allocated past HDF5's end of allocation */
    cpdio_h5_journal *journal; /* the driver that makes in-place rewrites undoable (h5_journal.h) */
    cpdio_archive_ring *ring;  /* the writer thread, between start_writer and sync (archive_ring.h) */
};

/* ---- small HDF5 helpers ---- */

static cpd_status h5fail(const cpdio_archive *a, const char *what)
{
    return cpd_error(a->writer ? CPD_ERR_RUNTIME : CPD_ERR_INPUT, "%s: %s%s", a->path, what,
                     a->writer ? (errno ? ": " : "")
                               : " (truncated, corrupted or not written by curiepend?)");
}

static cpd_status wfail(const cpdio_archive *a, const char *what)
{
    const int e = errno;
    return cpd_error(CPD_ERR_RUNTIME, "%s: %s%s%s (the snapshots before are kept)", a->path, what,
                     e ? ": " : "", e ? strerror(e) : "");
}

static hid_t plist_untimed(hid_t cls)
{
    const hid_t p = H5Pcreate(cls);
    if (p >= 0)
        H5Pset_obj_track_times(p, 0);
    return p;
}

static int attr_string(hid_t obj, const char *name, const char *value)
{
    const hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, strlen(value) + 1);
    const hid_t sp = H5Screate(H5S_SCALAR);
    const hid_t at = H5Acreate2(obj, name, t, sp, H5P_DEFAULT, H5P_DEFAULT);
    const int ok = at >= 0 && H5Awrite(at, t, value) >= 0;
    H5Aclose(at), H5Sclose(sp), H5Tclose(t);
    return ok ? 0 : -1;
}

static int attr_int(hid_t obj, const char *name, long long v)
{
    const hid_t sp = H5Screate(H5S_SCALAR);
    const hid_t at = H5Acreate2(obj, name, H5T_STD_I64LE, sp, H5P_DEFAULT, H5P_DEFAULT);
    const int ok = at >= 0 && H5Awrite(at, H5T_NATIVE_LLONG, &v) >= 0;
    H5Aclose(at), H5Sclose(sp);
    return ok ? 0 : -1;
}

/* a fixed dataset written at once (grid, magnet) */
static int write_fixed(hid_t loc, const char *name, hid_t ftype, hid_t mtype, int rank, const hsize_t *dims,
                       const void *data, const char *unit)
{
    const hid_t sp = rank ? H5Screate_simple(rank, dims, NULL) : H5Screate(H5S_SCALAR);
    const hid_t dcpl = plist_untimed(H5P_DATASET_CREATE);
    const hid_t d = H5Dcreate2(loc, name, ftype, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    int ok = d >= 0 && H5Dwrite(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0;
    if (ok && unit)
        ok = attr_string(d, "unit", unit) == 0;
    H5Dclose(d), H5Pclose(dcpl), H5Sclose(sp);
    return ok ? 0 : -1;
}

static hid_t group(hid_t loc, const char *name)
{
    const hid_t gcpl = plist_untimed(H5P_GROUP_CREATE);
    const hid_t g = H5Gcreate2(loc, name, H5P_DEFAULT, gcpl, H5P_DEFAULT);
    H5Pclose(gcpl);
    return g;
}

static hid_t file_type(cpd_snap_type t)
{
    return t == CPD_SNAP_F64 ? H5T_IEEE_F64LE : t == CPD_SNAP_I64 ? H5T_STD_I64LE : H5T_STD_I32LE;
}

static hid_t mem_type(cpd_snap_type t)
{
    return t == CPD_SNAP_F64 ? H5T_NATIVE_DOUBLE : t == CPD_SNAP_I64 ? H5T_NATIVE_LONG : H5T_NATIVE_INT;
}

/* dims of one snapshot row of field f: (per[, components]) after the time axis */
static int row_dims(const cpd_snap_field *f, hsize_t *dims)
{
    int r = 1;
    dims[0] = 0;
    if (f->extent != CPD_SNAP_ONE)
        dims[r++] = f->count / (size_t)f->components;
    if (f->components > 1)
        dims[r++] = (hsize_t)f->components;
    return r;
}

/* ---- writing ---- */

static int write_grid(hid_t root, const cpd_model *m)
{
    const cpd_grid *g = &m->grid;
    const hid_t gr = group(root, "grid");
    if (gr < 0)
        return -1;
    const hsize_t n = (hsize_t)g->n, ns = (hsize_t)g->nsurf, d3[2] = { n, 3 };
    int rc = write_fixed(gr, "pos0_m", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 2, d3, g->pos0_m, "m");
    rc |= write_fixed(gr, "volume_m3", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &n, g->volume_m3, "m^3");
    rc |= write_fixed(gr, "area_m2", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &ns, g->area_m2, "m^2");
    rc |= attr_int(gr, "nr", g->nr) | attr_int(gr, "ngamma", g->ngamma) | attr_int(gr, "nphi", g->nphi);
    rc |= attr_int(gr, "nodes", g->n) | attr_int(gr, "first_surface", g->first_surface);
    rc |= attr_string(gr, "frame",
                      "bob material frame: origin at the bob centre, z normal to the plane of "
                      "motion; global position = c(theta) + Rz(theta) pos0");
    cpd_grid_cells c;
    if (cpd_grid_cells_create(g, &c).code) {
        H5Gclose(gr);
        return -1;
    }
    const hsize_t nc = (hsize_t)c.ncells, nconn = (hsize_t)c.nconn;
    rc |= write_fixed(gr, "cell_connectivity", H5T_STD_I64LE, H5T_NATIVE_INT64, 1, &nconn, c.conn, NULL);
    rc |= write_fixed(gr, "cell_offsets", H5T_STD_I64LE, H5T_NATIVE_INT64, 1, &nc, c.offsets, NULL);
    rc |= write_fixed(gr, "cell_types", H5T_STD_U8LE, H5T_NATIVE_UINT8, 1, &nc, c.types, NULL);
    cpd_grid_cells_destroy(&c);
    H5Gclose(gr);
    return rc ? -1 : 0;
}

static int write_magnet(hid_t root, const cpd_model *m)
{
    const hid_t gr = group(root, "magnet");
    if (gr < 0)
        return -1;
    const hsize_t three = 3;
    int rc =
        write_fixed(gr, "center_m", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &three, m->magnet.center_m, "m");
    rc |= write_fixed(gr, "half_size_m", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &three, m->magnet.half_m, "m");
    rc |= write_fixed(gr, "J_T", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &three, m->magnet.J_T, "T");
    rc |= write_fixed(gr, "tilt_rad", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 0, NULL, &m->magnet.tilt_rad, "rad");
    rc |=
        attr_string(gr, "frame", "global frame; the body is rotated by tilt about +z, J in the magnet frame");
    H5Gclose(gr);
    return rc ? -1 : 0;
}

static hid_t create_series(hid_t loc, const char *name, hid_t ftype, int rank, const hsize_t *row,
                           int compressed, hsize_t chunk0)
{
    hsize_t dims[3], maxd[3], chunk[3];
    for (int r = 0; r < rank; r++)
        dims[r] = maxd[r] = chunk[r] = row[r];
    dims[0] = 0;
    maxd[0] = H5S_UNLIMITED;
    chunk[0] = chunk0;
    const hid_t sp = H5Screate_simple(rank, dims, maxd);
    const hid_t dcpl = plist_untimed(H5P_DATASET_CREATE);
    H5Pset_chunk(dcpl, rank, chunk);
    H5Pset_fletcher32(dcpl); /* a checksum per chunk: a corrupted file is refused, never read */
    if (compressed) {
        H5Pset_shuffle(dcpl);
        H5Pset_deflate(dcpl, DEFLATE_LEVEL);
    }
    const hid_t d = H5Dcreate2(loc, name, ftype, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    H5Pclose(dcpl), H5Sclose(sp);
    return d;
}

static int create_snapshots(cpdio_archive *a, hid_t root)
{
    const hid_t gr = group(root, "snapshots");
    if (gr < 0)
        return -1;
    int rc = attr_string(gr, "rule",
                         "one row per frame time k/fps (output.fps), frames on or off; a row counts "
                         "once /snapshots/step has it");
    for (int i = 0; i < a->nfields; i++) {
        const cpd_snap_field *f = &a->field[i];
        hsize_t row[3];
        const int rank = row_dims(f, row);
        const int per_node = f->extent != CPD_SNAP_ONE;
        a->dset[i] =
            create_series(gr, f->name, file_type(f->type), rank, row, per_node, per_node ? 1 : SCALAR_CHUNK);
        if (a->dset[i] < 0)
            return -1;
        rc |= attr_string(a->dset[i], "unit", f->unit) | attr_string(a->dset[i], "description", f->what);
        rc |= attr_int(a->dset[i], "restart", f->restart);
    }
    H5Gclose(gr);
    const hid_t tr = group(root, "trace");
    if (tr < 0)
        return -1;
    const hsize_t one = 1;
    /* not compressed: a compressed chunk would be rewritten, and its old copies left as
     * holes, at every snapshot until it is full (a checksummed one keeps its size) */
    a->trace_csv = create_series(tr, "csv", H5T_STD_U8LE, 1, &one, 0, TRACE_CHUNK);
    a->trace_end = create_series(tr, "end", H5T_STD_I64LE, 1, &one, 0, SCALAR_CHUNK);
    rc |= a->trace_csv < 0 || a->trace_end < 0;
    rc |= attr_string(tr, "about",
                      "csv: the rows of trace.csv after its header, as bytes; end[k]: the number of "
                      "those bytes written up to snapshot k");
    H5Gclose(tr);
    return rc ? -1 : 0;
}

static void init_fields(cpdio_archive *a, const cpd_model *m, cpd_state *s)
{
    a->nfields = cpd_snapshot_fields(m, s, a->field, CPD_SNAP_MAX_FIELDS);
    a->step_field = -1;
    for (int i = 0; i < a->nfields; i++) {
        if (strcmp(a->field[i].name, "step") == 0)
            a->step_field = i;
    }
    a->n = m->grid.n;
    a->nsurf = m->grid.nsurf;
}

static cpdio_archive *archive_new(const char *path)
{
    cpdio_archive *a = calloc(1, sizeof *a);
    if (!a)
        return NULL;
    a->file = a->trace_csv = a->trace_end = -1;
    a->fd = -1;
    for (int i = 0; i < CPD_SNAP_MAX_FIELDS; i++)
        a->dset[i] = -1;
    snprintf(a->path, sizeof a->path, "%s", path);
    /* HDF5's exit handler closes what is still open, and crashes on a file whose close
     * failed (a full disk): the process ends without it (the file and its journal hold the
     * last commit); errors come back as statuses, not printed */
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    return a;
}

/* FNV-1a, 64 bits: the scenario text's checksum (its dataset cannot be chunked, so no
 * Fletcher-32 filter) */
static long long text_hash(const char *t)
{
    unsigned long long h = 1469598103934665603ULL;
    for (; *t; t++)
        h = (h ^ (unsigned char)*t) * 1099511628211ULL;
    return (long long)(h >> 1);
}

static int write_header(cpdio_archive *a, const cpd_model *m, const char *scenario_text, const char *program)
{
    const hid_t root = a->file;
    int rc = attr_string(root, "format", CPDIO_ARCHIVE_FORMAT);
    rc |= attr_int(root, "format_version", CPDIO_ARCHIVE_FORMAT_VERSION);
    rc |= attr_string(root, "program", program);
    rc |= attr_string(root, "temperature_unit", "K (T_C = T_K - 273.15)");
    const hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, strlen(scenario_text) + 1);
    rc |= write_fixed(root, "scenario_ini", t, t, 0, NULL, scenario_text, NULL);
    rc |= attr_int(root, "scenario_ini_fnv1a", text_hash(scenario_text));
    H5Tclose(t);
    rc |= write_grid(root, m) | write_magnet(root, m);
    return rc ? -1 : create_snapshots(a, root);
}

cpd_status cpdio_archive_create(const char *path, const cpd_model *m, const char *scenario_text,
                                const char *program, int frames, cpdio_archive **out)
{
    *out = NULL;
    cpdio_archive *a = archive_new(path);
    if (!a)
        return cpd_error(CPD_ERR_RUNTIME, "%s: out of memory", path);
    a->writer = 1;
    cpd_state probe; /* the field list needs only the model's sizes: take it from a zeroed state */
    memset(&probe, 0, sizeof probe);
    init_fields(a, m, &probe);
    /* built under a temporary name and renamed once its header is in the file: a kill
     * before that leaves no torn run.h5 */
    char tmp[4200], tmp_journal[4300];
    snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid());
    snprintf(tmp_journal, sizeof tmp_journal, "%s.journal", tmp);
    a->journal = cpdio_h5_journal_create();
    const hid_t fapl = a->journal ? cpdio_h5_journal_fapl(a->journal, tmp) : -1;
    if (fapl >= 0)
        /* the 1.8 format (superblock v2): it has no "open for writing" mark, so after a kill
         * h5py and h5dump open the file as it is. The 1.10 format with SWMR would keep
         * it consistent during a flush for readers that follow its rules, but not against a
         * torn write (h5_journal.h), and it locks plain readers out of a killed file */
        H5Pset_libver_bounds(fapl, H5F_LIBVER_EARLIEST, H5F_LIBVER_V18);
    const hid_t fcpl = plist_untimed(H5P_FILE_CREATE);
    errno = 0;
    a->file = fapl >= 0 ? H5Fcreate(tmp, H5F_ACC_TRUNC, fcpl, fapl) : -1;
    H5Pclose(fcpl), H5Pclose(fapl);
    cpd_status st = cpd_ok();
    if (a->file < 0)
        st = wfail(a, "cannot create the archive");
    else if (write_header(a, m, scenario_text, program) != 0 || attr_int(a->file, "frames", frames != 0) != 0)
        st = wfail(a, "cannot write the archive's header");
    else if (H5Fflush(a->file, H5F_SCOPE_GLOBAL) < 0 || cpdio_h5_journal_commit(a->journal) != 0)
        st = wfail(a, "cannot flush the archive's header");
    else if ((a->fd = open(tmp, O_RDWR)) < 0)
        st = wfail(a, "cannot open the archive");
    else if (rename(tmp, path) != 0 || cpdio_h5_journal_rename(a->journal, path) != 0)
        st = wfail(a, "cannot rename the new archive into place");
    if (st.code) {
        cpdio_archive_close(a);
        remove(tmp);
        remove(tmp_journal);
        return st;
    }
    snprintf(a->program, sizeof a->program, "%s", program);
    /* bound on one snapshot: its fields uncompressed, a trace chunk, metadata */
    /* 128 KiB for the trace as when its chunks were 64 KiB: the reserve, and so where a
     * nearly full disk stops the run, stays as it was (cli_resume.sh) */
    a->reserve_len = 2 * 65536 + (1 << 18);
    for (int i = 0; i < a->nfields; i++)
        a->reserve_len += 2 * 8 * (long long)a->field[i].count + 64;
    *out = a;
    return cpd_ok();
}

/* A full disk must not hit HDF5 in the middle of a snapshot: a write that fails there
 * leaves metadata pointing past the end of the file, which HDF5 then refuses to open.
 * So the next snapshot's space is allocated (posix_fallocate) before it is written:
 * with it in place HDF5's writes land in blocks the file already owns, and no room
 * fails here, cleanly, with every earlier snapshot intact. A clean close truncates the
 * file to HDF5's end of allocation, so the reserve leaves no trace in a finished file. */
static cpd_status ensure_room(cpdio_archive *a)
{
    haddr_t eoa = 0;
    if (H5Fget_eoa(a->file, &eoa) < 0)
        return wfail(a, "cannot query the archive's size");
    const int rc = posix_fallocate(a->fd, 0, (off_t)eoa + (off_t)a->reserve_len);
    if (rc != 0) {
        errno = rc;
        return wfail(a, "no room for the next snapshot");
    }
    return cpd_ok();
}

/* rank and dims of a dataset; -1 if it cannot be read */
static int dset_dims(hid_t d, hsize_t dims[3])
{
    const hid_t sp = H5Dget_space(d);
    if (sp < 0)
        return -1;
    const int nd = H5Sget_simple_extent_ndims(sp);
    const int rank = nd >= 1 && nd <= 3 ? H5Sget_simple_extent_dims(sp, dims, NULL) : -1;
    H5Sclose(sp);
    return rank;
}

/* rows k .. k + nvals - 1 of d (its extent dims, rank dims) read into or written from
 * buf; 0 or -1 */
static int rows_io(hid_t d, int rank, const hsize_t dims[3], long k, hsize_t nvals, hid_t mtype, void *buf,
                   int write)
{
    hsize_t start[3] = { (hsize_t)k, 0, 0 }, cnt[3];
    memcpy(cnt, dims, sizeof cnt);
    cnt[0] = nvals;
    const hid_t fs = H5Dget_space(d);
    H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, cnt, NULL);
    const hid_t ms = H5Screate_simple(rank, cnt, NULL);
    const int ok = (write ? H5Dwrite(d, mtype, ms, fs, H5P_DEFAULT, buf)
                          : H5Dread(d, mtype, ms, fs, H5P_DEFAULT, buf)) >= 0;
    H5Sclose(ms), H5Sclose(fs);
    return ok ? 0 : -1;
}

/* append nvals values of mtype as rows k.. of d */
static int append_row(hid_t d, long k, const void *data, hid_t mtype, hsize_t nvals)
{
    hsize_t dims[3];
    const int rank = dset_dims(d, dims);
    if (rank < 1)
        return -1;
    dims[0] = (hsize_t)k + nvals;
    if (H5Dset_extent(d, dims) < 0)
        return -1;
    return rows_io(d, rank, dims, k, nvals, mtype, (void *)data, 1);
}

/* One snapshot into the file: fields data[i] in the order of a->field, then the trace
 * bytes; two flushes (README "Crash safety"). On the writer thread when there is one. */
static cpd_status write_snapshot(cpdio_archive *a, const void *const *data, const char *trace,
                                 size_t trace_len)
{
    if ((size_t)a->reserve_len < 2 * trace_len + (1 << 18))
        a->reserve_len = 2 * (long long)trace_len + (1 << 18);
    cpd_status room = ensure_room(a);
    if (room.code)
        return room;
    errno = 0;
    for (int i = 0; i < a->nfields; i++)
        if (i != a->step_field &&
            append_row(a->dset[i], a->count, data[i], mem_type(a->field[i].type), 1) != 0)
            return wfail(a, "cannot write a snapshot");
    if (trace_len && append_row(a->trace_csv, (long)a->trace_len, trace, H5T_NATIVE_UCHAR, trace_len) != 0)
        return wfail(a, "cannot write the trace rows");
    const long long end = a->trace_len + (long long)trace_len;
    cpdio_fault_point("archive_rows");
    /* after an H5Fflush the file is consistent: the journal's new rollback point
     * (h5_journal.h); what HDF5 writes before the next one is undoable */
    if (append_row(a->trace_end, a->count, &end, H5T_NATIVE_LLONG, 1) != 0 ||
        H5Fflush(a->file, H5F_SCOPE_GLOBAL) < 0 || cpdio_h5_journal_commit(a->journal) != 0)
        return wfail(a, "cannot write a snapshot");
    /* the commit mark: the step row, after everything else of the snapshot is in the file */
    cpdio_fault_point("archive_commit");
    if (append_row(a->dset[a->step_field], a->count, data[a->step_field], H5T_NATIVE_LONG, 1) != 0 ||
        H5Fflush(a->file, H5F_SCOPE_GLOBAL) < 0 || cpdio_h5_journal_commit(a->journal) != 0)
        return wfail(a, "cannot write a snapshot");
    a->count++;
    a->trace_len = end;
    return cpd_ok();
}

static cpd_status write_slot(void *ctx, const cpdio_archive_slot *slot)
{
    return write_snapshot(ctx, (const void *const *)slot->field, slot->trace, slot->trace_len);
}

cpd_status cpdio_archive_append(cpdio_archive *a, const cpd_model *m, cpd_state *s, const char *trace,
                                size_t trace_len)
{
    cpd_snap_field f[CPD_SNAP_MAX_FIELDS];
    const int nf = cpd_snapshot_fields(m, s, f, CPD_SNAP_MAX_FIELDS);
    if (!a->writer || nf != a->nfields)
        return cpd_error(CPD_ERR_RUNTIME, "%s: archive not open for this model", a->path);
    const void *data[CPD_SNAP_MAX_FIELDS];
    for (int i = 0; i < nf; i++)
        data[i] = f[i].data;
    /* with the writer thread: copied into its ring, written there (archive_ring.h) */
    return a->ring ? cpdio_archive_ring_push(a->ring, data, trace, trace_len)
                   : write_snapshot(a, data, trace, trace_len);
}

/* Copies of a few snapshots are enough to ride out a slow flush; the ring is kept under
 * RING_MAX_BYTES so that a fine mesh does not double the run's memory (a 2129-node
 * snapshot is ~90 KB, 8 of them 0.7 MB). */
#define RING_MAX_SLOTS 8
#define RING_MAX_BYTES (16 << 20)

cpd_status cpdio_archive_start_writer(cpdio_archive *a)
{
    if (!a->writer || a->ring || a->step_field < 0)
        return cpd_error(CPD_ERR_RUNTIME, "%s: archive not open for writing (or its writer runs)", a->path);
    size_t bytes[CPD_SNAP_MAX_FIELDS], slot = 0;
    for (int i = 0; i < a->nfields; i++)
        slot += bytes[i] = a->field[i].count * H5Tget_size(mem_type(a->field[i].type));
    const size_t fit = RING_MAX_BYTES / (slot + TRACE_CHUNK);
    const int nslots = fit >= RING_MAX_SLOTS ? RING_MAX_SLOTS : fit < 2 ? 2 : (int)fit;
    return cpdio_archive_ring_create(nslots, a->nfields, bytes, TRACE_CHUNK, write_slot, a, a->path,
                                     &a->ring);
}

cpd_status cpdio_archive_sync(cpdio_archive *a)
{
    if (!a || !a->ring)
        return cpd_ok();
    const cpd_status st = cpdio_archive_ring_finish(a->ring);
    a->ring = NULL;
    return st;
}

cpd_status cpdio_archive_close(cpdio_archive *a)
{
    if (!a)
        return cpd_ok();
    /* what was handed to the writer thread is written first; its failure is the close's */
    const cpd_status ws = cpdio_archive_sync(a);
    int rc = 0;
    for (int i = 0; i < CPD_SNAP_MAX_FIELDS; i++)
        if (a->dset[i] >= 0)
            rc |= H5Dclose(a->dset[i]) < 0;
    if (a->trace_csv >= 0)
        rc |= H5Dclose(a->trace_csv) < 0;
    if (a->trace_end >= 0)
        rc |= H5Dclose(a->trace_end) < 0;
    errno = 0;
    if (a->file >= 0)
        rc |= H5Fclose(a->file) < 0;
    if (a->fd >= 0) { /* give back the reserve: the file ends at HDF5's end of allocation */
        const hid_t f = rc ? -1 : H5Fopen(a->path, H5F_ACC_RDONLY, H5P_DEFAULT);
        haddr_t eoa = 0;
        rc |= f < 0 || H5Fget_eoa(f, &eoa) < 0;
        if (f >= 0)
            H5Fclose(f);
        rc |= rc || ftruncate(a->fd, (off_t)eoa) != 0;
        close(a->fd);
    }
    cpd_status st = ws.code ? ws : rc && a->writer ? wfail(a, "cannot close the archive") : cpd_ok();
    cpdio_h5_journal_destroy(a->journal); /* after the file that uses the driver is closed */
    free(a->scenario);
    free(a);
    return st;
}

/* ---- reading ---- */

static int read_attr_string(hid_t obj, const char *name, char *buf, size_t n)
{
    const hid_t at = H5Aopen(obj, name, H5P_DEFAULT);
    if (at < 0)
        return -1;
    const hid_t t = H5Aget_type(at);
    int ok = t >= 0 && H5Tget_class(t) == H5T_STRING && !H5Tis_variable_str(t) && H5Tget_size(t) < n;
    if (ok) {
        const hid_t mt = H5Tcopy(H5T_C_S1);
        H5Tset_size(mt, H5Tget_size(t));
        memset(buf, 0, n);
        ok = H5Aread(at, mt, buf) >= 0;
        H5Tclose(mt);
    }
    H5Tclose(t), H5Aclose(at);
    buf[n - 1] = '\0';
    return ok ? 0 : -1;
}

static int read_attr_int(hid_t obj, const char *name, long long *v)
{
    const hid_t at = H5Aopen(obj, name, H5P_DEFAULT);
    if (at < 0)
        return -1;
    const hid_t t = H5Aget_type(at);
    const int ok = t >= 0 && H5Tget_class(t) == H5T_INTEGER && H5Aread(at, H5T_NATIVE_LLONG, v) >= 0;
    H5Tclose(t), H5Aclose(at);
    return ok ? 0 : -1;
}

static cpd_status read_scenario(cpdio_archive *a)
{
    const hid_t d = H5Dopen2(a->file, "scenario_ini", H5P_DEFAULT);
    if (d < 0)
        return h5fail(a, "no /scenario_ini");
    const hid_t t = H5Dget_type(d);
    const size_t sz = t >= 0 && H5Tget_class(t) == H5T_STRING && !H5Tis_variable_str(t) ? H5Tget_size(t) : 0;
    int ok = sz > 0 && sz < (1u << 20) && (a->scenario = calloc(sz + 1, 1)) != NULL;
    if (ok) {
        const hid_t mt = H5Tcopy(H5T_C_S1);
        H5Tset_size(mt, sz);
        ok = H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, a->scenario) >= 0;
        H5Tclose(mt);
    }
    H5Tclose(t), H5Dclose(d);
    long long h = 0;
    if (ok && (read_attr_int(a->file, "scenario_ini_fnv1a", &h) != 0 || h != text_hash(a->scenario)))
        return cpd_error(CPD_ERR_INPUT, "%s: /scenario_ini does not match its checksum (corrupted)", a->path);
    return ok ? cpd_ok() : h5fail(a, "cannot read /scenario_ini");
}

static cpd_status open_file(cpdio_archive *a)
{
    struct stat stt;
    if (stat(a->path, &stt) != 0)
        return cpd_error(CPD_ERR_INPUT, "%s: cannot open: %s%s", a->path, strerror(errno),
                         errno == ENOENT ? " (was the run made with output.archive = false?)" : "");
    if (!S_ISREG(stt.st_mode))
        return cpd_error(CPD_ERR_INPUT, "%s: not a regular file", a->path);
    /* through the journal driver: a writer killed inside a write left the bytes it was
     * overwriting in run.h5.journal, and they are laid over the file (h5_journal.h) */
    a->journal = cpdio_h5_journal_create();
    const hid_t fapl = a->journal ? cpdio_h5_journal_fapl(a->journal, a->path) : -1;
    if (fapl < 0)
        return cpd_error(CPD_ERR_RUNTIME, "%s: cannot set up the HDF5 file driver", a->path);
    /* SWMR reading (the fallback below) retries a checksum failure 100 times with growing
     * sleeps, for a live writer; the writer of a file read here is gone (or locked out),
     * so a failure is corruption and is reported at once instead of after minutes */
    H5Pset_metadata_read_attempts(fapl, 1);
    a->file = H5Fopen(a->path, H5F_ACC_RDONLY, fapl);
    if (a->file < 0) /* an archive of an older build (1.10 format, SWMR) whose writer was killed */
        a->file = H5Fopen(a->path, H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, fapl);
    H5Pclose(fapl);
    if (a->file >= 0)
        return cpd_ok();
    if (H5Fis_hdf5(a->path) <= 0)
        return cpd_error(CPD_ERR_INPUT,
                         "%s: not an HDF5 file (%lld bytes; truncated or not a curiepend archive)", a->path,
                         (long long)stt.st_size);
    return h5fail(a, "HDF5 cannot open it");
}

static cpd_status check_header(cpdio_archive *a)
{
    char fmt[64];
    long long ver = 0;
    if (read_attr_string(a->file, "format", fmt, sizeof fmt) != 0 || strcmp(fmt, CPDIO_ARCHIVE_FORMAT) != 0)
        return cpd_error(CPD_ERR_INPUT, "%s: an HDF5 file, but not a curiepend archive (no format = \"%s\")",
                         a->path, CPDIO_ARCHIVE_FORMAT);
    if (read_attr_int(a->file, "format_version", &ver) != 0 || ver != CPDIO_ARCHIVE_FORMAT_VERSION)
        return cpd_error(CPD_ERR_INPUT, "%s: archive format version %lld; this curiepend reads version %d",
                         a->path, ver, CPDIO_ARCHIVE_FORMAT_VERSION);
    long long frames = 0;
    if (read_attr_string(a->file, "program", a->program, sizeof a->program) != 0 ||
        read_attr_int(a->file, "frames", &frames) != 0)
        return h5fail(a, "no program or frames attribute");
    a->frames = frames != 0;
    return read_scenario(a);
}

static cpd_status count_snapshots(cpdio_archive *a)
{
    const hid_t d = H5Dopen2(a->file, "snapshots/step", H5P_DEFAULT);
    hsize_t dims[3];
    const int rank = d >= 0 ? dset_dims(d, dims) : -1;
    if (d >= 0)
        H5Dclose(d);
    if (rank != 1)
        return h5fail(a, "no readable /snapshots/step");
    a->count = (long)dims[0];
    return cpd_ok();
}

cpd_status cpdio_archive_open(const char *path, cpdio_archive **out)
{
    *out = NULL;
    cpdio_archive *a = archive_new(path);
    if (!a)
        return cpd_error(CPD_ERR_RUNTIME, "%s: out of memory", path);
    a->step_field = -1;
    cpd_status st = open_file(a);
    if (!st.code)
        st = check_header(a);
    if (!st.code)
        st = count_snapshots(a);
    if (st.code) {
        cpdio_archive_close(a);
        return st;
    }
    *out = a;
    return cpd_ok();
}

cpd_status cpdio_archive_rename(cpdio_archive *a, const char *path)
{
    if (rename(a->path, path) != 0 || (a->journal && cpdio_h5_journal_rename(a->journal, path) != 0))
        return cpd_error(CPD_ERR_RUNTIME, "%s: cannot rename to %s: %s", a->path, path, strerror(errno));
    snprintf(a->path, sizeof a->path, "%s", path);
    return cpd_ok();
}

long cpdio_archive_count(const cpdio_archive *a)
{
    return a->count;
}

int cpdio_archive_frames(const cpdio_archive *a)
{
    return a->frames;
}

const char *cpdio_archive_scenario(const cpdio_archive *a)
{
    return a->scenario;
}

const char *cpdio_archive_program(const cpdio_archive *a)
{
    return a->program;
}

/* read a whole fixed dataset of exactly nvals values into out */
static int read_fixed(hid_t loc, const char *name, hid_t mtype, void *out, hsize_t nvals)
{
    const hid_t d = H5Dopen2(loc, name, H5P_DEFAULT);
    if (d < 0)
        return -1;
    const hid_t sp = H5Dget_space(d);
    const int ok = sp >= 0 && (hsize_t)H5Sget_simple_extent_npoints(sp) == nvals &&
                   H5Dread(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) >= 0;
    H5Sclose(sp), H5Dclose(d);
    return ok ? 0 : -1;
}

static int same_doubles(hid_t loc, const char *name, const double *want, size_t n)
{
    double *got = malloc(sizeof(double) * (n ? n : 1));
    const int same = got && read_fixed(loc, name, H5T_NATIVE_DOUBLE, got, n) == 0 &&
                     memcmp(got, want, sizeof(double) * n) == 0;
    free(got);
    return same;
}

cpd_status cpdio_archive_check_model(cpdio_archive *a, const cpd_model *m)
{
    const cpd_grid *g = &m->grid;
    const cpd_magnet *mg = &m->magnet;
    const struct {
        const char *name;
        const double *v;
        size_t n;
    } items[] = {
        { "grid/pos0_m", g->pos0_m, 3 * (size_t)g->n },   { "grid/volume_m3", g->volume_m3, (size_t)g->n },
        { "grid/area_m2", g->area_m2, (size_t)g->nsurf }, { "magnet/center_m", mg->center_m, 3 },
        { "magnet/half_size_m", mg->half_m, 3 },          { "magnet/J_T", mg->J_T, 3 },
        { "magnet/tilt_rad", &mg->tilt_rad, 1 },
    };
    for (size_t i = 0; i < sizeof items / sizeof items[0]; i++)
        if (!same_doubles(a->file, items[i].name, items[i].v, items[i].n))
            return cpd_error(CPD_ERR_INPUT,
                             "%s: /%s differs from what this curiepend derives from the archived scenario "
                             "(written by %s; another version or build?)",
                             a->path, items[i].name, a->program);
    a->n = g->n;
    a->nsurf = g->nsurf;
    return cpd_ok();
}

static cpd_status open_field(cpdio_archive *a, int i, const cpd_snap_field *f)
{
    char name[160];
    snprintf(name, sizeof name, "snapshots/%s", f->name);
    a->dset[i] = H5Dopen2(a->file, name, H5P_DEFAULT);
    if (a->dset[i] < 0)
        return h5fail(a, "a snapshot field is missing");
    hsize_t dims[3], want[3];
    const int rank = dset_dims(a->dset[i], dims), wrank = row_dims(f, want);
    int ok = rank == wrank && dims[0] >= (hsize_t)a->count;
    for (int r = 1; ok && r < rank; r++)
        ok = dims[r] == want[r];
    if (!ok)
        return cpd_error(CPD_ERR_INPUT,
                         "%s: /%s has the wrong shape for this grid or fewer rows than /snapshots/step",
                         a->path, name);
    return cpd_ok();
}

static int read_row(hid_t d, long k, void *out, hid_t mtype, hsize_t nvals)
{
    hsize_t dims[3];
    const int rank = dset_dims(d, dims);
    if (rank < 1 || (hsize_t)k + nvals > dims[0])
        return -1;
    return rows_io(d, rank, dims, k, nvals, mtype, out, 0);
}

cpd_status cpdio_archive_read(cpdio_archive *a, long k, const cpd_model *m, cpd_state *s)
{
    if (k < 0 || k >= a->count)
        return cpd_error(CPD_ERR_INPUT, "%s: snapshot %ld does not exist (%ld snapshots)", a->path, k,
                         a->count);
    cpd_snap_field f[CPD_SNAP_MAX_FIELDS];
    const int nf = cpd_snapshot_fields(m, s, f, CPD_SNAP_MAX_FIELDS);
    for (int i = 0; i < nf; i++) {
        if (a->dset[i] < 0) {
            cpd_status st = open_field(a, i, &f[i]);
            if (st.code)
                return st;
            a->field[i] = f[i];
            a->nfields = i + 1;
        }
        if (read_row(a->dset[i], k, f[i].data, mem_type(f[i].type), 1) != 0)
            return cpd_error(CPD_ERR_INPUT, "%s: cannot read /snapshots/%s row %ld (corrupted?)", a->path,
                             f[i].name, k);
    }
    cpd_status st = cpd_snapshot_restored(m, s);
    if (st.code)
        return cpd_error(CPD_ERR_INPUT, "%s: snapshot %ld: %s", a->path, k, st.msg);
    return cpd_ok();
}

cpd_status cpdio_archive_column(cpdio_archive *a, const char *name, double *out)
{
    char path[160];
    snprintf(path, sizeof path, "%s%s", strchr(name, '/') ? "" : "snapshots/", name);
    const hid_t d = H5Dopen2(a->file, path, H5P_DEFAULT);
    hsize_t dims[3];
    const int ok = d >= 0 && dset_dims(d, dims) == 1 && dims[0] >= (hsize_t)a->count &&
                   (a->count == 0 || read_row(d, 0, out, H5T_NATIVE_DOUBLE, (hsize_t)a->count) == 0);
    if (d >= 0)
        H5Dclose(d);
    return ok ? cpd_ok() : cpd_error(CPD_ERR_INPUT, "%s: cannot read /%s (corrupted?)", a->path, path);
}

cpd_status cpdio_archive_trace(cpdio_archive *a, long k, char **text, size_t *len)
{
    *text = NULL;
    *len = 0;
    long long end = 0;
    const hid_t de = H5Dopen2(a->file, "trace/end", H5P_DEFAULT);
    const hid_t dc = H5Dopen2(a->file, "trace/csv", H5P_DEFAULT);
    hsize_t dims[3];
    int ok = de >= 0 && dc >= 0 && k >= 0 && k < a->count &&
             read_row(de, k, &end, H5T_NATIVE_LLONG, 1) == 0 && dset_dims(dc, dims) == 1 && end >= 0 &&
             (hsize_t)end <= dims[0];
    char *buf = ok ? malloc((size_t)end + 1) : NULL;
    ok = buf && (end == 0 || read_row(dc, 0, buf, H5T_NATIVE_UCHAR, (hsize_t)end) == 0);
    if (de >= 0)
        H5Dclose(de);
    if (dc >= 0)
        H5Dclose(dc);
    if (!ok) {
        free(buf);
        return cpd_error(CPD_ERR_INPUT, "%s: cannot read the trace up to snapshot %ld (corrupted?)", a->path,
                         k);
    }
    buf[end] = '\0';
    *text = buf;
    *len = (size_t)end;
    return cpd_ok();
}

cpd_status cpdio_archive_ranges(cpdio_archive *a, long k0, long k1, double T_K[2], double Mabs_A_m[2])
{
    if (k0 < 0 || k1 < k0 || k1 >= a->count || a->n <= 0)
        return cpd_error(CPD_ERR_INPUT,
                         "%s: snapshots %ld..%ld out of range (%ld snapshots; check the model first)",
                         a->path, k0, k1, a->count);
    const hid_t dt = H5Dopen2(a->file, "snapshots/T_K", H5P_DEFAULT);
    const hid_t dm = H5Dopen2(a->file, "snapshots/Mabs_A_m", H5P_DEFAULT);
    double *row = malloc(sizeof(double) * (size_t)a->n);
    int ok = dt >= 0 && dm >= 0 && row;
    T_K[0] = Mabs_A_m[0] = INFINITY;
    T_K[1] = Mabs_A_m[1] = -INFINITY;
    for (long k = k0; ok && k <= k1; k++) {
        ok = read_row(dt, k, row, H5T_NATIVE_DOUBLE, 1) == 0;
        for (int i = 0; ok && i < a->n; i++)
            T_K[0] = fmin(T_K[0], row[i]), T_K[1] = fmax(T_K[1], row[i]);
        ok = ok && read_row(dm, k, row, H5T_NATIVE_DOUBLE, 1) == 0;
        for (int i = 0; ok && i < a->n; i++)
            Mabs_A_m[0] = fmin(Mabs_A_m[0], row[i]), Mabs_A_m[1] = fmax(Mabs_A_m[1], row[i]);
    }
    free(row);
    if (dt >= 0)
        H5Dclose(dt);
    if (dm >= 0)
        H5Dclose(dm);
    return ok ? cpd_ok()
              : cpd_error(CPD_ERR_INPUT, "%s: cannot read the fields for the ranges (corrupted?)", a->path);
}
