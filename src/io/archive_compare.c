/* HDF5 file comparison (curiepend/archive_compare.h). Datasets are read in blocks of
 * whole rows along axis 0 (about BLOCK_VALUES values of each file at a time), so a long
 * run's fields are compared without holding them. Kept apart from archive.c (the
 * writer and restart reader): this side reads any HDF5 file and refuses nothing but
 * what it cannot read. */
#include "curiepend/archive_compare.h"

#include <hdf5.h>

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "curiepend/csv_compare.h"
#include "curiepend/trace_csv.h"
#include "curiepend/trace_read.h"
#include "h5_journal.h"

#define BLOCK_VALUES (1 << 18)
#define MAX_TEXT_BYTES (64u << 20) /* a text dataset or archived trace larger is refused */
#define MAX_ATTR_VALUES 64         /* numeric attribute values shown and compared */

typedef struct h5file {
    const char *path;
    hid_t f;
    cpdio_h5_journal *journal; /* the file driver that lays a killed writer's journal over it */
} h5file;

/* ---- object and attribute lists ---------------------------------------------- */

typedef struct name_list {
    char **v;
    char *type; /* 'g' group, 'd' dataset, 'o' other (one per name) */
    int n, cap;
} name_list;

static int list_add(name_list *l, const char *s, char type)
{
    if (l->n == l->cap) {
        const int cap = l->cap ? 2 * l->cap : 64;
        char **v = realloc(l->v, (size_t)cap * sizeof *v);
        if (v)
            l->v = v;
        char *t = v ? realloc(l->type, (size_t)cap) : NULL;
        if (!t)
            return 0;
        l->type = t;
        l->cap = cap;
    }
    if (!(l->v[l->n] = strdup(s)))
        return 0;
    l->type[l->n++] = type;
    return 1;
}

static void list_free(name_list *l)
{
    for (int i = 0; i < l->n; i++)
        free(l->v[i]);
    free(l->v);
    free(l->type);
    memset(l, 0, sizeof *l);
}

/* sort names and types together (insertion sort: a few hundred names) */
static void list_sort(name_list *l)
{
    for (int i = 1; i < l->n; i++) {
        char *s = l->v[i], t = l->type[i];
        int j = i;
        for (; j > 0 && strcmp(l->v[j - 1], s) > 0; j--) {
            l->v[j] = l->v[j - 1];
            l->type[j] = l->type[j - 1];
        }
        l->v[j] = s;
        l->type[j] = t;
    }
}

static herr_t visit_link(hid_t g, const char *name, const H5L_info_t *info, void *op)
{
    (void)info;
    const hid_t o = H5Oopen(g, name, H5P_DEFAULT);
    const H5I_type_t t = o >= 0 ? H5Iget_type(o) : H5I_BADID;
    if (o >= 0)
        H5Oclose(o);
    return list_add(op, name, t == H5I_GROUP ? 'g' : t == H5I_DATASET ? 'd' : 'o') ? 0 : -1;
}

static cpd_status list_objects(const h5file *h, name_list *l)
{
    if (!list_add(l, "", 'g') || H5Lvisit(h->f, H5_INDEX_NAME, H5_ITER_INC, visit_link, l) < 0)
        return cpd_error(CPD_ERR_INPUT, "'%s': cannot list the objects of the HDF5 file (corrupted?)",
                         h->path);
    list_sort(l);
    return cpd_ok();
}

static herr_t visit_attr(hid_t o, const char *name, const H5A_info_t *info, void *op)
{
    (void)o, (void)info;
    return list_add(op, name, 'a') ? 0 : -1;
}

/* ---- entries -------------------------------------------------------------------- */

static cpdio_ac_entry *add_entry(cpdio_archive_diff *r, const char *name, cpdio_ac_kind kind)
{
    if (r->n == r->cap) {
        const int cap = r->cap ? 2 * r->cap : 64;
        cpdio_ac_entry *e = realloc(r->e, (size_t)cap * sizeof *e);
        if (!e)
            return NULL;
        r->e = e;
        r->cap = cap;
    }
    cpdio_ac_entry *e = &r->e[r->n++];
    memset(e, 0, sizeof *e);
    snprintf(e->name, sizeof e->name, "%s", name);
    e->kind = kind;
    e->shape_same = 1;
    return e;
}

static cpd_status oom(void)
{
    return cpd_error(CPD_ERR_RUNTIME, "comparing HDF5 files: out of memory");
}

/* the tolerance of a dataset: a rule for its path wins over one for its name */
static void tol_for_path(const cpdio_tolerances *t, const char *path, double *rtol, double *atol)
{
    const char *base = strrchr(path, '/');
    cpdio_tol_for(t, base ? base + 1 : path, rtol, atol);
    for (int i = 0; t && i < t->nrules; i++)
        if (strcmp(t->rules[i].name, path) == 0) {
            *rtol = t->rules[i].rtol;
            *atol = t->rules[i].atol;
        }
}

/* "(7, 2129, 3)"; "()" for a scalar */
static void shape_text(char *buf, size_t n, int rank, const long long *dims)
{
    int k = snprintf(buf, n, "(");
    for (int r = 0; r < rank && k < (int)n; r++)
        k += snprintf(buf + k, n - (size_t)k, "%s%lld", r ? ", " : "", dims[r]);
    if (k < (int)n)
        snprintf(buf + k, n - (size_t)k, ")");
}

/* ---- datasets ------------------------------------------------------------------- */

typedef struct dinfo {
    hid_t d, type;
    H5T_class_t cls;
    size_t tsize;
    int rank;
    hsize_t dims[H5S_MAX_RANK];
} dinfo;

static void dinfo_close(dinfo *di)
{
    if (di->type >= 0)
        H5Tclose(di->type);
    if (di->d >= 0)
        H5Dclose(di->d);
    di->d = di->type = -1;
}

static cpd_status dinfo_open(const h5file *h, const char *name, dinfo *di)
{
    memset(di, 0, sizeof *di);
    di->d = H5Dopen2(h->f, name, H5P_DEFAULT);
    di->type = di->d >= 0 ? H5Dget_type(di->d) : -1;
    const hid_t sp = di->d >= 0 ? H5Dget_space(di->d) : -1;
    di->rank = sp >= 0 ? H5Sget_simple_extent_ndims(sp) : -1;
    if (di->rank >= 0)
        H5Sget_simple_extent_dims(sp, di->dims, NULL);
    if (sp >= 0)
        H5Sclose(sp);
    if (di->type < 0 || di->rank < 0) {
        dinfo_close(di);
        return cpd_error(CPD_ERR_INPUT, "'%s': cannot open the dataset /%s (corrupted?)", h->path, name);
    }
    di->cls = H5Tget_class(di->type);
    di->tsize = H5Tget_size(di->type);
    return cpd_ok();
}

static int is_number(H5T_class_t c)
{
    return c == H5T_INTEGER || c == H5T_FLOAT;
}

static const char *class_name(H5T_class_t c, size_t size, char *buf, size_t n)
{
    const char *k = c == H5T_INTEGER  ? "integer"
                    : c == H5T_FLOAT  ? "float"
                    : c == H5T_STRING ? "string"
                                      : "other";
    snprintf(buf, n, "%s of %zu bytes", k, size);
    return buf;
}

/* rows r0 .. r0 + nrows - 1 of a dataset (all of a scalar) as doubles */
static cpd_status read_rows(const h5file *h, const char *name, const dinfo *di, hsize_t r0, hsize_t nrows,
                            double *out)
{
    int ok;
    if (di->rank == 0) {
        ok = H5Dread(di->d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) >= 0;
    } else {
        hsize_t start[H5S_MAX_RANK] = { 0 }, cnt[H5S_MAX_RANK];
        memcpy(cnt, di->dims, sizeof cnt);
        start[0] = r0;
        cnt[0] = nrows;
        const hid_t fs = H5Dget_space(di->d);
        const hid_t ms = H5Screate_simple(di->rank, cnt, NULL);
        ok = fs >= 0 && ms >= 0 && H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, cnt, NULL) >= 0 &&
             H5Dread(di->d, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, out) >= 0;
        if (ms >= 0)
            H5Sclose(ms);
        if (fs >= 0)
            H5Sclose(fs);
    }
    if (!ok)
        return cpd_error(CPD_ERR_INPUT,
                         "'%s': cannot read /%s rows %llu..%llu (corrupted: a checksum failed, or truncated)",
                         h->path, name, (unsigned long long)r0, (unsigned long long)(r0 + nrows - 1));
    return cpd_ok();
}

/* linear index within the compared part -> index per axis */
static void unravel(long long lin, int rank, const long long *dims, long long *idx)
{
    for (int r = rank - 1; r >= 1; r--) {
        idx[r] = lin % dims[r];
        lin /= dims[r];
    }
    if (rank >= 1)
        idx[0] = lin;
}

/* one pair of values; the rule of curiepend/tolerance.h, worst |a - b| kept (a NaN or
 * an infinity against anything else is infinitely far) */
static void compare_value(cpdio_ac_entry *e, long long lin, double a, double b)
{
    if (a == b)
        return;
    const int close = cpdio_tol_close(a, b, e->rtol, e->atol);
    const double d = isfinite(a) && isfinite(b) ? fabs(a - b) : close ? 0.0 : INFINITY;
    if (!close && e->differing++ == 0)
        unravel(lin, e->rank_a, e->dims_a, e->first);
    if (d > e->worst_abs) {
        const double s = fabs(a) > fabs(b) ? fabs(a) : fabs(b);
        e->worst_abs = d;
        e->worst_a = a;
        e->worst_b = b;
        e->worst_rel = s > 0 && isfinite(d) ? d / s : INFINITY;
        unravel(lin, e->rank_a, e->dims_a, e->worst);
    }
}

static void set_dims(cpdio_ac_entry *e, const dinfo *da, const dinfo *db)
{
    e->rank_a = da->rank;
    e->rank_b = db->rank;
    for (int r = 0; r < CPDIO_AC_MAX_RANK; r++) {
        e->dims_a[r] = r < da->rank ? (long long)da->dims[r] : 0;
        e->dims_b[r] = r < db->rank ? (long long)db->dims[r] : 0;
    }
    e->shape_same = da->rank == db->rank;
    for (int r = 0; e->shape_same && r < da->rank; r++)
        e->shape_same = da->dims[r] == db->dims[r];
}

/* 1 when only axis 0 may differ: the common leading rows can be compared */
static int rows_comparable(const dinfo *da, const dinfo *db)
{
    if (da->rank != db->rank || da->rank > CPDIO_AC_MAX_RANK)
        return 0;
    for (int r = 1; r < da->rank; r++)
        if (da->dims[r] != db->dims[r])
            return 0;
    return 1;
}

static void shape_note(cpdio_ac_entry *e)
{
    char sa[96], sb[96];
    shape_text(sa, sizeof sa, e->rank_a < CPDIO_AC_MAX_RANK ? e->rank_a : CPDIO_AC_MAX_RANK, e->dims_a);
    shape_text(sb, sizeof sb, e->rank_b < CPDIO_AC_MAX_RANK ? e->rank_b : CPDIO_AC_MAX_RANK, e->dims_b);
    const size_t k = strlen(e->note);
    snprintf(e->note + k, sizeof e->note - k, "%sshape %s in the baseline, %s in the candidate",
             k ? "; " : "", sa, sb);
}

static cpd_status compare_numbers(const h5file *A, const h5file *B, const char *name, const dinfo *da,
                                  const dinfo *db, const cpdio_tolerances *t, cpdio_ac_entry *e)
{
    tol_for_path(t, name, &e->rtol, &e->atol);
    if (!H5Tequal(da->type, db->type)) {
        char ca[48], cb[48];
        snprintf(e->note, sizeof e->note, "type %s in the baseline, %s in the candidate",
                 class_name(da->cls, da->tsize, ca, sizeof ca),
                 class_name(db->cls, db->tsize, cb, sizeof cb));
        e->differ = 1;
    }
    if (!e->shape_same) {
        shape_note(e);
        e->differ = 1;
    }
    if (!rows_comparable(da, db))
        return cpd_ok();
    const hsize_t rows = da->rank == 0 ? 1 : (da->dims[0] < db->dims[0] ? da->dims[0] : db->dims[0]);
    hsize_t per = 1;
    for (int r = 1; r < da->rank; r++)
        per *= da->dims[r];
    if (rows == 0 || per == 0)
        return cpd_ok();
    const hsize_t block = per >= BLOCK_VALUES ? 1 : BLOCK_VALUES / per;
    const size_t nbuf = (size_t)((block < rows ? block : rows) * per);
    double *a = malloc(nbuf * sizeof *a), *b = malloc(nbuf * sizeof *b);
    cpd_status st = a && b ? cpd_ok() : oom();
    for (hsize_t r0 = 0; st.code == CPD_OK && r0 < rows; r0 += block) {
        const hsize_t nr = rows - r0 < block ? rows - r0 : block;
        st = read_rows(A, name, da, r0, nr, a);
        if (st.code == CPD_OK)
            st = read_rows(B, name, db, r0, nr, b);
        const long long base = (long long)(r0 * per);
        for (size_t i = 0; st.code == CPD_OK && i < (size_t)(nr * per); i++)
            compare_value(e, base + (long long)i, a[i], b[i]);
        e->values += st.code == CPD_OK ? (long long)(nr * per) : 0;
    }
    free(a);
    free(b);
    if (e->differing)
        e->differ = 1;
    return st;
}

/* a scalar fixed-length string dataset, malloc'ed and NUL-terminated */
static cpd_status read_text(const h5file *h, const char *name, const dinfo *di, char **out)
{
    *out = NULL;
    const int vlen = H5Tis_variable_str(di->type) > 0; /* h5py writes Python strings so */
    if (!vlen && di->tsize > MAX_TEXT_BYTES)
        return cpd_error(CPD_ERR_INPUT, "'%s': /%s is a text of %zu bytes, more than %u MiB", h->path, name,
                         di->tsize, MAX_TEXT_BYTES >> 20);
    char *s = NULL, *v = NULL;
    const hid_t mt = H5Tcopy(H5T_C_S1);
    int ok = mt >= 0 && H5Tset_size(mt, vlen ? H5T_VARIABLE : di->tsize) >= 0 &&
             H5Tset_cset(mt, H5Tget_cset(di->type)) >= 0 &&   /* HDF5 does not convert ASCII <-> UTF-8 */
             H5Tset_strpad(mt, H5Tget_strpad(di->type)) >= 0; /* a null-padded text fills its size */
    if (ok && vlen) {
        ok = H5Dread(di->d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v) >= 0 && v;
        ok = ok && (s = strdup(v)) != NULL;
        H5free_memory(v);
    } else if (ok) {
        ok = (s = calloc(di->tsize + 1, 1)) != NULL &&
             H5Dread(di->d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, s) >= 0;
    }
    if (mt >= 0)
        H5Tclose(mt);
    if (!ok) {
        free(s);
        return cpd_error(CPD_ERR_INPUT, "'%s': cannot read the text /%s (corrupted?)", h->path, name);
    }
    *out = s;
    return cpd_ok();
}

/* where two texts first differ: "line N: 'excerpt' -> 'excerpt'" */
static void text_note(cpdio_ac_entry *e, const char *a, const char *b)
{
    size_t i = 0, line_start = 0;
    long line = 1;
    for (; a[i] && a[i] == b[i]; i++)
        if (a[i] == '\n') {
            line++;
            line_start = i + 1;
        }
    const char *la = a + line_start, *lb = b + line_start;
    char xa[136], xb[136]; /* 4 * 32 + 4 bytes at most */
    cpdio_excerpt(xa, sizeof xa, la, strcspn(la, "\n"), 32);
    cpdio_excerpt(xb, sizeof xb, lb, strcspn(lb, "\n"), 32);
    snprintf(e->note, sizeof e->note, "text differs from line %ld: '%s' -> '%s'", line, xa, xb);
}

static cpd_status compare_text(const h5file *A, const h5file *B, const char *name, const dinfo *da,
                               const dinfo *db, cpdio_ac_entry *e)
{
    char *a = NULL, *b = NULL;
    cpd_status st = read_text(A, name, da, &a);
    if (st.code == CPD_OK)
        st = read_text(B, name, db, &b);
    if (st.code == CPD_OK) {
        e->values = 1;
        if (strcmp(a, b) != 0) {
            e->differ = 1;
            e->differing = 1;
            text_note(e, a, b);
        }
    }
    free(a);
    free(b);
    return st;
}

/* any other type: the whole dataset's bytes in its own (file) type */
static cpd_status compare_bytes(const h5file *A, const h5file *B, const char *name, const dinfo *da,
                                const dinfo *db, cpdio_ac_entry *e)
{
    const int same_type = H5Tequal(da->type, db->type) > 0;
    if (!same_type || !e->shape_same) {
        char ca[48], cb[48];
        if (!same_type)
            snprintf(e->note, sizeof e->note, "type %s%s in the baseline, %s%s in the candidate",
                     H5Tis_variable_str(da->type) > 0 ? "variable-length " : "",
                     class_name(da->cls, da->tsize, ca, sizeof ca),
                     H5Tis_variable_str(db->type) > 0 ? "variable-length " : "",
                     class_name(db->cls, db->tsize, cb, sizeof cb));
        if (!e->shape_same)
            shape_note(e);
        e->differ = 1;
        return cpd_ok();
    }
    if (H5Tdetect_class(da->type, H5T_VLEN) > 0 || H5Tis_variable_str(da->type) > 0)
        return cpd_error(CPD_ERR_INPUT, "'%s': /%s holds variable-length data, which diff does not compare",
                         A->path, name);
    size_t n = da->tsize;
    for (int r = 0; r < da->rank; r++)
        n *= (size_t)da->dims[r];
    if (n > MAX_TEXT_BYTES)
        return cpd_error(CPD_ERR_INPUT,
                         "'%s': /%s: %zu bytes of a type diff compares only as bytes, more than %u MiB",
                         A->path, name, n, MAX_TEXT_BYTES >> 20);
    char *a = malloc(n ? n : 1), *b = malloc(n ? n : 1);
    cpd_status st = a && b ? cpd_ok() : oom();
    if (st.code == CPD_OK && n && H5Dread(da->d, da->type, H5S_ALL, H5S_ALL, H5P_DEFAULT, a) < 0)
        st = cpd_error(CPD_ERR_INPUT, "'%s': cannot read /%s (corrupted?)", A->path, name);
    if (st.code == CPD_OK && n && H5Dread(db->d, db->type, H5S_ALL, H5S_ALL, H5P_DEFAULT, b) < 0)
        st = cpd_error(CPD_ERR_INPUT, "'%s': cannot read /%s (corrupted?)", B->path, name);
    if (st.code == CPD_OK && memcmp(a, b, n) != 0) {
        e->differ = 1;
        snprintf(e->note, sizeof e->note, "bytes differ");
    }
    free(a);
    free(b);
    return st;
}

/* ---- the archived trace (/trace/csv, /trace/end) ---------------------------------- */

typedef struct trace_text {
    int loaded;    /* 0 not yet, 1 read, -1 not an archived trace (compared as data) */
    char *text[2]; /* the trace header line, then the rows (text[k] + hlen) */
    size_t len[2]; /* bytes after the header */
    size_t hlen;   /* header line with its newline */
} trace_text;

/* a 1-D dataset of single bytes (the archived trace text) */
static int is_byte_vector(const dinfo *di)
{
    return di->cls == H5T_INTEGER && di->tsize == 1 && di->rank == 1;
}

static cpd_status load_trace(const h5file *A, const h5file *B, trace_text *tt)
{
    if (tt->loaded)
        return cpd_ok();
    const h5file *h[2] = { A, B };
    const char *header = cpdio_trace_header();
    tt->hlen = strlen(header) + 1;
    tt->loaded = 1;
    for (int k = 0; k < 2; k++) {
        if (H5Lexists(h[k]->f, "trace", H5P_DEFAULT) <= 0 ||
            H5Lexists(h[k]->f, "trace/csv", H5P_DEFAULT) <= 0) {
            tt->loaded = -1; /* no archived trace on this side: /trace/end is plain data */
            return cpd_ok();
        }
        dinfo di;
        cpd_status st = dinfo_open(h[k], "trace/csv", &di);
        if (st.code)
            return st;
        if (!is_byte_vector(&di) || di.dims[0] > MAX_TEXT_BYTES) {
            dinfo_close(&di);
            tt->loaded = -1;
            return cpd_ok();
        }
        tt->len[k] = (size_t)di.dims[0];
        tt->text[k] = malloc(tt->hlen + tt->len[k] + 1);
        if (!tt->text[k]) {
            dinfo_close(&di);
            return oom();
        }
        memcpy(tt->text[k], header, tt->hlen - 1);
        tt->text[k][tt->hlen - 1] = '\n';
        const int ok = !tt->len[k] || H5Dread(di.d, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                                              tt->text[k] + tt->hlen) >= 0;
        tt->text[k][tt->hlen + tt->len[k]] = '\0';
        dinfo_close(&di);
        if (!ok)
            return cpd_error(CPD_ERR_INPUT,
                             "'%s': cannot read /trace/csv (corrupted: a checksum failed, or truncated)",
                             h[k]->path);
    }
    return cpd_ok();
}

static cpd_status compare_trace_csv(const h5file *A, const h5file *B, const cpdio_tolerances *t,
                                    trace_text *tt, cpdio_ac_entry *e)
{
    cpdio_csv_result r;
    char na[4200], nb[4200];
    snprintf(na, sizeof na, "%s:/trace/csv", A->path);
    snprintf(nb, sizeof nb, "%s:/trace/csv", B->path);
    cpd_status st = cpdio_csv_compare_mem(na, tt->text[0], tt->hlen + tt->len[0], nb, tt->text[1],
                                          tt->hlen + tt->len[1], t, &r);
    if (st.code)
        return st;
    e->kind = CPDIO_AC_TRACE;
    e->rank_a = e->rank_b = 1;
    e->dims_a[0] = r.rows_a;
    e->dims_b[0] = r.rows_b;
    e->shape_same = r.rows_a == r.rows_b;
    e->values = (r.rows_a < r.rows_b ? r.rows_a : r.rows_b) * r.ncols;
    int k = snprintf(e->note, sizeof e->note, "%ld rows", r.rows_b);
    if (r.rows_a != r.rows_b)
        k += snprintf(e->note + k, sizeof e->note - (size_t)k, " (baseline %ld)", r.rows_a);
    int shown = 0;
    for (int i = 0; i < r.ncols; i++) {
        const cpdio_csv_column *c = &r.cols[i];
        if (!c->differing)
            continue;
        if (e->differing == 0) { /* the first column that differs gives the numbers */
            e->first[0] = c->first_row;
            e->worst[0] = c->worst_row;
            e->worst_abs = c->worst_abs;
            e->worst_rel = c->worst_rel;
            e->worst_a = c->worst_a;
            e->worst_b = c->worst_b;
            e->rtol = c->rtol;
            e->atol = c->atol;
        }
        e->differing += c->differing;
        if (shown++ < 3 && k < (int)sizeof e->note - 1)
            k += snprintf(e->note + k, sizeof e->note - (size_t)k,
                          "; %s: %ld rows differ, first row %ld, worst |d| %.6g at row %ld", c->name,
                          c->differing, c->first_row, c->worst_abs, c->worst_row);
    }
    if (shown > 3 && k < (int)sizeof e->note - 1)
        snprintf(e->note + k, sizeof e->note - (size_t)k, "; %d more columns differ", shown - 3);
    e->differ = !r.match;
    cpdio_csv_result_free(&r);
    return cpd_ok();
}

/* /trace/end[j] is the byte count of the trace up to snapshot j: as bytes it changes
 * whenever a number's text does, so it is compared as the number of rows up to j */
static cpd_status rows_upto(const h5file *h, const trace_text *tt, int k, const dinfo *di, long long **out)
{
    const hsize_t n = di->dims[0];
    long long *end = malloc((n ? n : 1) * sizeof *end), *rows = malloc((n ? n : 1) * sizeof *rows);
    if (!end || !rows) {
        free(end);
        free(rows);
        return oom();
    }
    int ok = !n || H5Dread(di->d, H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, end) >= 0;
    const char *text = tt->text[k] + tt->hlen;
    long long pos = 0, count = 0;
    for (hsize_t j = 0; ok && j < n; j++) {
        ok = end[j] >= pos && (size_t)end[j] <= tt->len[k];
        for (; ok && pos < end[j]; pos++)
            count += text[pos] == '\n';
        rows[j] = count;
    }
    free(end);
    if (!ok) {
        free(rows);
        return cpd_error(CPD_ERR_INPUT,
                         "'%s': /trace/end is unreadable or points outside /trace/csv (corrupted?)", h->path);
    }
    *out = rows;
    return cpd_ok();
}

static cpd_status compare_trace_end(const h5file *A, const h5file *B, const dinfo *da, const dinfo *db,
                                    const trace_text *tt, cpdio_ac_entry *e)
{
    e->kind = CPDIO_AC_TRACE;
    long long *ra = NULL, *rb = NULL;
    cpd_status st = rows_upto(A, tt, 0, da, &ra);
    if (st.code == CPD_OK)
        st = rows_upto(B, tt, 1, db, &rb);
    if (st.code == CPD_OK) {
        const long long n = e->dims_a[0] < e->dims_b[0] ? e->dims_a[0] : e->dims_b[0];
        for (long long j = 0; j < n; j++)
            compare_value(e, j, (double)ra[j], (double)rb[j]);
        e->values = n;
        if (!e->shape_same)
            shape_note(e);
        const size_t k = strlen(e->note);
        snprintf(e->note + k, sizeof e->note - k, "%scompared as trace rows up to each snapshot",
                 k ? "; " : "");
        e->differ = e->differing || !e->shape_same;
    }
    free(ra);
    free(rb);
    return st;
}

/* ---- one object ------------------------------------------------------------------ */

typedef struct ctx {
    const h5file *A, *B;
    const cpdio_tolerances *t;
    cpdio_archive_diff *r;
    trace_text tt;
} ctx;

static cpd_status compare_dataset(ctx *c, const char *name, cpdio_ac_entry *e)
{
    dinfo da, db;
    cpd_status st = dinfo_open(c->A, name, &da);
    if (st.code)
        return st;
    st = dinfo_open(c->B, name, &db);
    if (st.code) {
        dinfo_close(&da);
        return st;
    }
    set_dims(e, &da, &db);
    const int trace_csv = strcmp(name, "trace/csv") == 0, trace_end = strcmp(name, "trace/end") == 0;
    if ((trace_csv || trace_end) && is_number(da.cls) && is_number(db.cls))
        st = load_trace(c->A, c->B, &c->tt);
    if (st.code == CPD_OK && trace_csv && c->tt.loaded == 1) {
        st = compare_trace_csv(c->A, c->B, c->t, &c->tt, e);
    } else if (st.code == CPD_OK && trace_end && c->tt.loaded == 1 && da.cls == H5T_INTEGER &&
               db.cls == H5T_INTEGER && da.rank == 1 && db.rank == 1) {
        st = compare_trace_end(c->A, c->B, &da, &db, &c->tt, e);
    } else if (st.code == CPD_OK && is_number(da.cls) && is_number(db.cls)) {
        st = compare_numbers(c->A, c->B, name, &da, &db, c->t, e);
    } else if (st.code == CPD_OK && da.cls == H5T_STRING && db.cls == H5T_STRING && da.rank == 0 &&
               db.rank == 0) {
        e->kind = CPDIO_AC_TEXT;
        st = compare_text(c->A, c->B, name, &da, &db, e);
    } else if (st.code == CPD_OK && da.cls != db.cls) {
        char ca[48], cb[48];
        snprintf(e->note, sizeof e->note, "type %s in the baseline, %s in the candidate",
                 class_name(da.cls, da.tsize, ca, sizeof ca), class_name(db.cls, db.tsize, cb, sizeof cb));
        e->differ = 1;
    } else if (st.code == CPD_OK) {
        e->kind = CPDIO_AC_OTHER;
        st = compare_bytes(c->A, c->B, name, &da, &db, e);
    }
    dinfo_close(&da);
    dinfo_close(&db);
    return st;
}

/* an attribute's value as text: strings as they are, numbers "%.17g" joined by ", " */
static cpd_status attr_text(const h5file *h, hid_t obj, const char *obj_name, const char *name, char *buf,
                            size_t n)
{
    const hid_t at = H5Aopen(obj, name, H5P_DEFAULT);
    const hid_t t = at >= 0 ? H5Aget_type(at) : -1;
    const hid_t sp = at >= 0 ? H5Aget_space(at) : -1;
    const hssize_t np = sp >= 0 ? H5Sget_simple_extent_npoints(sp) : -1;
    int ok = t >= 0 && np >= 0;
    buf[0] = '\0';
    if (ok && H5Tget_class(t) == H5T_STRING && H5Tis_variable_str(t) > 0 && np == 1) {
        char *s = NULL;
        const hid_t mt = H5Tcopy(H5T_C_S1);
        ok = mt >= 0 && H5Tset_size(mt, H5T_VARIABLE) >= 0 && H5Tset_cset(mt, H5Tget_cset(t)) >= 0 &&
             H5Aread(at, mt, &s) >= 0;
        snprintf(buf, n, "%s", ok && s ? s : "");
        H5free_memory(s);
        if (mt >= 0)
            H5Tclose(mt);
    } else if (ok && H5Tget_class(t) == H5T_STRING && np == 1) {
        const size_t sz = H5Tget_size(t);
        char *s = calloc(sz + 1, 1);
        const hid_t mt = H5Tcopy(H5T_C_S1);
        ok = s && mt >= 0 && H5Tset_size(mt, sz) >= 0 && H5Tset_cset(mt, H5Tget_cset(t)) >= 0 &&
             H5Tset_strpad(mt, H5Tget_strpad(t)) >= 0 && H5Aread(at, mt, s) >= 0;
        if (ok)
            snprintf(buf, n, "%s", s);
        free(s);
        if (mt >= 0)
            H5Tclose(mt);
    } else if (ok && H5Tget_class(t) == H5T_INTEGER) { /* as integers: an int64 is exact */
        long long v[MAX_ATTR_VALUES];
        ok = np <= MAX_ATTR_VALUES && H5Aread(at, H5T_NATIVE_LLONG, v) >= 0;
        for (int i = 0, k = 0; ok && i < (int)np && k < (int)n; i++)
            k += snprintf(buf + k, n - (size_t)k, "%s%lld", i ? ", " : "", v[i]);
        if (np > MAX_ATTR_VALUES) { /* larger numeric attributes: not written by curiepend */
            snprintf(buf, n, "(%lld values, not compared)", (long long)np);
            ok = 1;
        }
    } else if (ok && H5Tget_class(t) == H5T_FLOAT) {
        double v[MAX_ATTR_VALUES];
        ok = np <= MAX_ATTR_VALUES && H5Aread(at, H5T_NATIVE_DOUBLE, v) >= 0;
        for (int i = 0, k = 0; ok && i < (int)np && k < (int)n; i++)
            k += snprintf(buf + k, n - (size_t)k, "%s%.17g", i ? ", " : "", v[i]);
        if (np > MAX_ATTR_VALUES) { /* larger numeric attributes: not written by curiepend */
            snprintf(buf, n, "(%lld values, not compared)", (long long)np);
            ok = 1;
        }
    } else if (ok) {
        snprintf(buf, n, "(type class %d, not compared)", (int)H5Tget_class(t));
    }
    if (sp >= 0)
        H5Sclose(sp);
    if (t >= 0)
        H5Tclose(t);
    if (at >= 0)
        H5Aclose(at);
    if (!ok)
        return cpd_error(CPD_ERR_INPUT, "'%s': cannot read the attribute %s of /%s (corrupted?)", h->path,
                         name, obj_name);
    return cpd_ok();
}

static cpd_status attr_entry(ctx *c, hid_t oa, hid_t ob, const char *obj, const char *name, int where)
{
    char full[sizeof c->r->e[0].name];
    snprintf(full, sizeof full, "%s@%s", obj, name);
    cpdio_ac_entry *e = add_entry(c->r, full, CPDIO_AC_ATTRIBUTE);
    if (!e)
        return oom();
    e->where = where;
    char va[200] = "", vb[200] = "";
    cpd_status st = where == 2 ? cpd_ok() : attr_text(c->A, oa, obj, name, va, sizeof va);
    if (st.code == CPD_OK && where != 1)
        st = attr_text(c->B, ob, obj, name, vb, sizeof vb);
    if (st.code)
        return st;
    const int program = obj[0] == '\0' && strcmp(name, "program") == 0;
    if (program) {
        snprintf(c->r->program_a, sizeof c->r->program_a, "%s", va);
        snprintf(c->r->program_b, sizeof c->r->program_b, "%s", vb);
    }
    e->values = where == 0;
    e->differ = where != 0 || strcmp(va, vb) != 0;
    if (e->differ)
        snprintf(e->note, sizeof e->note, "'%s' -> '%s'", where == 2 ? "(absent)" : va,
                 where == 1 ? "(absent)" : vb);
    if (program) { /* the version that wrote the file: shown, never a difference */
        const size_t k = strlen(e->note);
        snprintf(e->note + k, sizeof e->note - k, "%snot compared (the program version)", k ? "; " : "");
        e->differ = 0;
    }
    return cpd_ok();
}

static cpd_status compare_attributes(ctx *c, const char *obj)
{
    const char *path = obj[0] ? obj : ".";
    const hid_t oa = H5Oopen(c->A->f, path, H5P_DEFAULT), ob = H5Oopen(c->B->f, path, H5P_DEFAULT);
    name_list la = { 0 }, lb = { 0 };
    cpd_status st = cpd_ok();
    if (oa < 0 || H5Aiterate2(oa, H5_INDEX_NAME, H5_ITER_INC, NULL, visit_attr, &la) < 0)
        st =
            cpd_error(CPD_ERR_INPUT, "'%s': cannot list the attributes of /%s (corrupted?)", c->A->path, obj);
    else if (ob < 0 || H5Aiterate2(ob, H5_INDEX_NAME, H5_ITER_INC, NULL, visit_attr, &lb) < 0)
        st =
            cpd_error(CPD_ERR_INPUT, "'%s': cannot list the attributes of /%s (corrupted?)", c->B->path, obj);
    list_sort(&la);
    list_sort(&lb);
    for (int i = 0, j = 0; st.code == CPD_OK && (i < la.n || j < lb.n);) {
        const int cmp = i == la.n ? 1 : j == lb.n ? -1 : strcmp(la.v[i], lb.v[j]);
        st = attr_entry(c, oa, ob, obj, cmp <= 0 ? la.v[i] : lb.v[j], cmp == 0 ? 0 : cmp < 0 ? 1 : 2);
        i += cmp <= 0;
        j += cmp >= 0;
    }
    list_free(&la);
    list_free(&lb);
    if (oa >= 0)
        H5Oclose(oa);
    if (ob >= 0)
        H5Oclose(ob);
    return st;
}

/* object `name` of type ta in A and tb in B ('\0' where absent) */
static cpd_status compare_object(ctx *c, const char *name, char ta, char tb)
{
    cpd_status st = cpd_ok();
    const char t = ta ? ta : tb;
    if (name[0] != '\0') { /* the root group is there for its attributes */
        cpdio_ac_entry *e = add_entry(c->r, name, t == 'g' ? CPDIO_AC_GROUP : CPDIO_AC_NUMBERS);
        if (!e)
            return oom();
        e->where = ta && tb ? 0 : ta ? 1 : 2;
        e->differ = e->where != 0;
        if (ta && tb && ta != tb) {
            e->differ = 1;
            snprintf(e->note, sizeof e->note, "a %s in the baseline, a %s in the candidate",
                     ta == 'g' ? "group" : "dataset", tb == 'g' ? "group" : "dataset");
        } else if (ta && tb && t == 'd') {
            st = compare_dataset(c, name, e);
        } else if (ta && tb && t == 'o') {
            e->kind = CPDIO_AC_OTHER;
            snprintf(e->note, sizeof e->note,
                     "neither a group nor a dataset (a dangling link?): not compared");
        }
    }
    if (st.code == CPD_OK && ta && tb && ta == tb && t != 'o')
        st = compare_attributes(c, name);
    return st;
}

/* ---- files ------------------------------------------------------------------------ */

static void close_h5(h5file *h)
{
    if (h->f >= 0)
        H5Fclose(h->f);
    cpdio_h5_journal_destroy(h->journal); /* after the file that uses the driver */
    h->f = -1;
    h->journal = NULL;
}

/* h->f open on path, or an error; close_h5 either way */
static cpd_status open_h5(const char *path, h5file *h)
{
    h->path = path;
    h->f = -1;
    h->journal = NULL;
    struct stat sb;
    if (stat(path, &sb) != 0)
        return cpd_error(CPD_ERR_RUNTIME, "cannot read '%s': %s", path, strerror(errno));
    if (!S_ISREG(sb.st_mode))
        return cpd_error(CPD_ERR_INPUT, "'%s': not a regular file", path);
    /* read as resume and render read it (archive.c open_file): through the journal
     * driver, so a run killed inside a write is compared in its last committed state
     * (h5_journal.h), and with one metadata read attempt, so a corrupt file is an error
     * at once instead of after SWMR's retry loop */
    h->journal = cpdio_h5_journal_create();
    const hid_t fapl = h->journal ? cpdio_h5_journal_fapl(h->journal, path) : -1;
    if (fapl < 0)
        return cpd_error(CPD_ERR_RUNTIME, "'%s': cannot set up the HDF5 file driver", path);
    H5Pset_metadata_read_attempts(fapl, 1);
    h->f = H5Fopen(path, H5F_ACC_RDONLY, fapl);
    if (h->f < 0) /* an archive of an older build (1.10 format, SWMR) whose writer was killed */
        h->f = H5Fopen(path, H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, fapl);
    H5Pclose(fapl);
    if (h->f >= 0)
        return cpd_ok();
    if (H5Fis_hdf5(path) <= 0)
        return cpd_error(CPD_ERR_INPUT, "'%s': not an HDF5 file (%lld bytes; truncated or corrupted?)", path,
                         (long long)sb.st_size);
    return cpd_error(CPD_ERR_INPUT, "'%s': HDF5 cannot open it (truncated or corrupted?)", path);
}

static cpd_status walk(ctx *c)
{
    name_list la = { 0 }, lb = { 0 };
    cpd_status st = list_objects(c->A, &la);
    if (st.code == CPD_OK)
        st = list_objects(c->B, &lb);
    for (int i = 0, j = 0; st.code == CPD_OK && (i < la.n || j < lb.n);) {
        const int cmp = i == la.n ? 1 : j == lb.n ? -1 : strcmp(la.v[i], lb.v[j]);
        st = compare_object(c, cmp <= 0 ? la.v[i] : lb.v[j], cmp <= 0 ? la.type[i] : '\0',
                            cmp >= 0 ? lb.type[j] : '\0');
        i += cmp <= 0;
        j += cmp >= 0;
    }
    list_free(&la);
    list_free(&lb);
    return st;
}

static int cmp_entry(const void *x, const void *y)
{
    return strcmp(((const cpdio_ac_entry *)x)->name, ((const cpdio_ac_entry *)y)->name);
}

cpd_status cpdio_archive_compare(const char *pa, const char *pb, const cpdio_tolerances *t,
                                 cpdio_archive_diff *r)
{
    memset(r, 0, sizeof *r);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL); /* errors come back as statuses (per thread) */
    h5file A, B;
    cpd_status st = open_h5(pa, &A);
    if (st.code == CPD_OK) {
        st = open_h5(pb, &B);
        if (st.code == CPD_OK) {
            ctx c = { .A = &A, .B = &B, .t = t, .r = r };
            st = walk(&c);
            free(c.tt.text[0]);
            free(c.tt.text[1]);
        }
        close_h5(&B);
    }
    close_h5(&A);
    if (st.code)
        return st;
    qsort(r->e, (size_t)r->n, sizeof *r->e, cmp_entry);
    for (int i = 0; i < r->n; i++)
        r->ndiffer += r->e[i].differ;
    r->match = r->ndiffer == 0;
    return cpd_ok();
}

void cpdio_archive_diff_free(cpdio_archive_diff *r)
{
    free(r->e);
    memset(r, 0, sizeof *r);
}

int cpdio_archive_compare_threadsafe(void)
{
    hbool_t ts = 0;
    return H5is_library_threadsafe(&ts) >= 0 && ts;
}
