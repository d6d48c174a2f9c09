/* CSV comparison (curiepend/csv_compare.h): both files are streamed line by line;
 * memory is one line of each plus the per-column results. */
#include "curiepend/csv_compare.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_COLS 512

typedef struct csv_file {
    const char *path;
    FILE *f;
    char *line;
    size_t cap;
    int ncells;
    char *cells[MAX_COLS];
} csv_file;

/* next line split at commas (in place); 0 at end of file, -1 on a read error */
static int next_row(csv_file *c)
{
    errno = 0;
    ssize_t n = getline(&c->line, &c->cap, c->f);
    if (n < 0)
        return ferror(c->f) ? -1 : 0;
    while (n > 0 && (c->line[n - 1] == '\n' || c->line[n - 1] == '\r'))
        c->line[--n] = '\0';
    c->ncells = 0;
    char *p = c->line;
    for (;;) {
        if (c->ncells < MAX_COLS)
            c->cells[c->ncells] = p;
        c->ncells++;
        char *comma = strchr(p, ',');
        if (!comma)
            break;
        *comma = '\0';
        p = comma + 1;
    }
    return 1;
}

/* f: an open stream (a file, or fmemopen'ed text) or NULL to open path */
static cpd_status open_csv(csv_file *c, const char *path, FILE *f)
{
    memset(c, 0, sizeof *c);
    c->path = path;
    c->f = f ? f : fopen(path, "r");
    if (!c->f)
        return cpd_error(CPD_ERR_RUNTIME, "reading CSV '%s': %s", path, strerror(errno));
    int rc = next_row(c);
    if (rc < 0)
        return cpd_error(CPD_ERR_RUNTIME, "reading CSV '%s': read error", path);
    if (rc == 0 || (c->ncells == 1 && !c->cells[0][0]))
        return cpd_error(CPD_ERR_INPUT, "reading CSV '%s': empty file (no header line)", path);
    if (c->ncells > MAX_COLS)
        return cpd_error(CPD_ERR_INPUT, "reading CSV '%s': %d columns, at most %d", path, c->ncells,
                         MAX_COLS);
    return cpd_ok();
}

static void close_csv(csv_file *c)
{
    if (c->f)
        fclose(c->f);
    free(c->line);
}

/* the columns: baseline order, then candidate-only; map_a/map_b: cell index or -1 */
static cpd_status build_columns(const csv_file *a, const csv_file *b, const cpdio_tolerances *t,
                                cpdio_csv_result *r, int *map_a, int *map_b)
{
    r->cols = calloc((size_t)(a->ncells + b->ncells), sizeof *r->cols);
    if (!r->cols)
        return cpd_error(CPD_ERR_RUNTIME, "comparing CSV: out of memory");
    r->header_same = a->ncells == b->ncells;
    for (int i = 0; i < a->ncells && r->header_same; i++)
        r->header_same = strcmp(a->cells[i], b->cells[i]) == 0;
    for (int i = 0; i < a->ncells + b->ncells; i++) {
        const int in_a = i < a->ncells;
        const char *name = in_a ? a->cells[i] : b->cells[i - a->ncells];
        int other = -1;
        const csv_file *o = in_a ? b : a;
        for (int j = 0; j < o->ncells && other < 0; j++)
            if (strcmp(o->cells[j], name) == 0)
                other = j;
        if (!in_a && other >= 0)
            continue; /* already paired from the baseline side */
        cpdio_csv_column *c = &r->cols[r->ncols];
        snprintf(c->name, sizeof c->name, "%s", name);
        c->where = other >= 0 ? 0 : in_a ? 1 : 2;
        cpdio_tol_for(t, c->name, &c->rtol, &c->atol);
        map_a[r->ncols] = in_a ? i : other;
        map_b[r->ncols] = in_a ? other : i - a->ncells;
        r->ncols++;
    }
    return cpd_ok();
}

/* a cell as a number; 0 when it is not one (then compared as text) */
static int cell_number(const char *s, double *v)
{
    char *e;
    if (!*s)
        return 0;
    *v = strtod(s, &e);
    return *e == '\0';
}

static void compare_cell(cpdio_csv_column *c, long row, const char *sa, const char *sb)
{
    if (strcmp(sa, sb) == 0)
        return;
    double a = NAN, b = NAN, d = INFINITY;
    const int na = cell_number(sa, &a), nb = cell_number(sb, &b);
    int close = 0;
    if (na && nb) {
        close = cpdio_tol_close(a, b, c->rtol, c->atol);
        if (isfinite(a) && isfinite(b))
            d = fabs(a - b);
        else if (close)
            d = 0.0;
    } else {
        a = na ? a : NAN;
        b = nb ? b : NAN;
    }
    if (!close) {
        c->differing++;
        if (!c->first_row)
            c->first_row = row;
    }
    if (d > c->worst_abs) {
        const double s = fabs(a) > fabs(b) ? fabs(a) : fabs(b);
        c->worst_abs = d;
        c->worst_row = row;
        c->worst_a = a;
        c->worst_b = b;
        c->worst_rel = s > 0 && isfinite(d) ? d / s : INFINITY;
    }
}

static cpd_status compare_rows(csv_file *a, csv_file *b, cpdio_csv_result *r, const int *map_a,
                               const int *map_b)
{
    int ra = 1, rb = 1;
    for (long row = 1;; row++) {
        ra = ra > 0 ? next_row(a) : ra;
        rb = rb > 0 ? next_row(b) : rb;
        if (ra < 0 || rb < 0)
            return cpd_error(CPD_ERR_RUNTIME, "reading CSV '%s': read error", ra < 0 ? a->path : b->path);
        r->rows_a += ra;
        r->rows_b += rb;
        if (ra == 0 && rb == 0)
            break;
        if (ra == 0 || rb == 0)
            continue; /* count the longer file's rows */
        for (int k = 0; k < r->ncols; k++) {
            if (r->cols[k].where)
                continue;
            int ia = map_a[k], ib = map_b[k];
            const char *sa = ia < a->ncells && ia < MAX_COLS ? a->cells[ia] : "";
            const char *sb = ib < b->ncells && ib < MAX_COLS ? b->cells[ib] : "";
            compare_cell(&r->cols[k], row, sa, sb);
        }
    }
    return cpd_ok();
}

static cpd_status compare_streams(const char *pa, FILE *fa, const char *pb, FILE *fb,
                                  const cpdio_tolerances *t, cpdio_csv_result *r)
{
    memset(r, 0, sizeof *r);
    csv_file a, b;
    int map_a[2 * MAX_COLS], map_b[2 * MAX_COLS];
    cpd_status st = open_csv(&a, pa, fa);
    if (st.code == CPD_OK) {
        st = open_csv(&b, pb, fb);
        if (st.code == CPD_OK) {
            st = build_columns(&a, &b, t, r, map_a, map_b);
            if (st.code == CPD_OK)
                st = compare_rows(&a, &b, r, map_a, map_b);
        }
        close_csv(&b);
    } else if (fb) {
        fclose(fb);
    }
    close_csv(&a);
    if (st.code) {
        cpdio_csv_result_free(r);
        return st;
    }
    r->match = r->header_same && r->rows_a == r->rows_b;
    for (int k = 0; k < r->ncols; k++)
        if (r->cols[k].differing || r->cols[k].where)
            r->match = 0;
    return cpd_ok();
}

cpd_status cpdio_csv_compare(const char *pa, const char *pb, const cpdio_tolerances *t, cpdio_csv_result *r)
{
    return compare_streams(pa, NULL, pb, NULL, t, r);
}

cpd_status cpdio_csv_compare_mem(const char *name_a, const char *a, size_t len_a, const char *name_b,
                                 const char *b, size_t len_b, const cpdio_tolerances *t, cpdio_csv_result *r)
{
    memset(r, 0, sizeof *r);
    /* fmemopen refuses a zero-length buffer: an empty text reads as "no header" */
    static const char empty[1] = "";
    FILE *fa = fmemopen((void *)(len_a ? a : empty), len_a ? len_a : 1, "r");
    FILE *fb = fa ? fmemopen((void *)(len_b ? b : empty), len_b ? len_b : 1, "r") : NULL;
    if (!fa || !fb) {
        if (fa)
            fclose(fa);
        return cpd_error(CPD_ERR_RUNTIME, "comparing CSV '%s': %s", name_a, strerror(errno));
    }
    return compare_streams(name_a, fa, name_b, fb, t, r);
}

void cpdio_csv_result_free(cpdio_csv_result *r)
{
    free(r->cols);
    r->cols = NULL;
    r->ncols = 0;
}
