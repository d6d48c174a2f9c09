/* Folder comparison for `curiepend diff` (diff_folder.h). */
#include "diff_folder.h"

#include <dirent.h>
#include <errno.h>
#include <fnmatch.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "curiepend/atomic_file.h"
#include "curiepend/png_read.h"
#include "curiepend/png_write.h"
#include "progress.h"

#define MAX_THREADS 64

/* ---- scanning ---------------------------------------------------------------- */

typedef struct name_list {
    char **v;
    int n, cap;
} name_list;

static int list_add(name_list *l, const char *s)
{
    if (l->n == l->cap) {
        int cap = l->cap ? 2 * l->cap : 256;
        char **v = realloc(l->v, (size_t)cap * sizeof *v);
        if (!v)
            return 0;
        l->v = v;
        l->cap = cap;
    }
    l->v[l->n] = strdup(s);
    return l->v[l->n++] != NULL;
}

static void list_free(name_list *l)
{
    for (int i = 0; i < l->n; i++)
        free(l->v[i]);
    free(l->v);
    memset(l, 0, sizeof *l);
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* every regular file under root/rel, as paths relative to root; hidden names (".lock",
 * ".tmp" staging folders) are skipped */
static cpd_status scan(const char *root, const char *rel, name_list *out, int depth)
{
    char dir[2048];
    snprintf(dir, sizeof dir, "%s%s%s", root, *rel ? "/" : "", rel);
    DIR *d = opendir(dir);
    if (!d)
        return cpd_error(CPD_ERR_RUNTIME, "cannot read folder '%s': %s", dir, strerror(errno));
    cpd_status st = cpd_ok();
    struct dirent *e;
    while (st.code == CPD_OK && (e = readdir(d))) {
        if (e->d_name[0] == '.')
            continue;
        char sub[1024], full[3072];
        if (snprintf(sub, sizeof sub, "%s%s%s", rel, *rel ? "/" : "", e->d_name) >= (int)sizeof sub) {
            st = cpd_error(CPD_ERR_INPUT, "'%s/%s': path too long", dir, e->d_name);
            break;
        }
        snprintf(full, sizeof full, "%s/%s", root, sub);
        struct stat sb;
        if (stat(full, &sb) != 0) {
            if (!list_add(out, sub)) /* a dangling link: listed, its comparison reports it */
                st = cpd_error(CPD_ERR_RUNTIME, "out of memory");
        } else if (S_ISDIR(sb.st_mode)) {
            st = depth < 16 ? scan(root, sub, out, depth + 1)
                            : cpd_error(CPD_ERR_INPUT, "'%s': folders nested more than 16 deep", full);
        } else if (!list_add(out, sub)) {
            st = cpd_error(CPD_ERR_RUNTIME, "out of memory");
        }
    }
    closedir(d);
    return st;
}

/* 1 when --exclude names rel: the pattern matches the whole relative path or its last
 * component (fnmatch, so "*.h5" and "frames/frame_0000?.png" both work) */
static int excluded(const cpd_diff_config *cfg, const char *rel)
{
    const char *base = strrchr(rel, '/');
    base = base ? base + 1 : rel;
    for (int i = 0; i < cfg->nexcludes; i++)
        if (fnmatch(cfg->excludes[i], rel, FNM_PATHNAME) == 0 || fnmatch(cfg->excludes[i], base, 0) == 0)
            return 1;
    return 0;
}

static cpd_status scan_sorted(const cpd_diff_config *cfg, const char *root, name_list *out)
{
    cpd_status st = scan(root, "", out, 0);
    int kept = 0;
    for (int i = 0; i < out->n; i++) {
        if (excluded(cfg, out->v[i]))
            free(out->v[i]);
        else
            out->v[kept++] = out->v[i];
    }
    out->n = kept;
    if (st.code == CPD_OK)
        qsort(out->v, (size_t)out->n, sizeof *out->v, cmp_str);
    return st;
}

static int list_has(const name_list *l, const char *s)
{
    return bsearch(&s, l->v, (size_t)l->n, sizeof *l->v, cmp_str) != NULL;
}

static cpd_diff_kind kind_of(const char *rel)
{
    const char *base = strrchr(rel, '/');
    base = base ? base + 1 : rel;
    size_t n = strlen(base);
    if (n > 4 && strcmp(base + n - 4, ".png") == 0)
        return CPD_DK_FRAME;
    if (n > 4 && strcmp(base + n - 4, ".csv") == 0)
        return CPD_DK_CSV;
    if (n > 3 && strcmp(base + n - 3, ".h5") == 0)
        return CPD_DK_ARCHIVE;
    if (strcmp(base, "scenario.ini") == 0)
        return CPD_DK_SCENARIO;
    if (strcmp(base, "run_info.ini") == 0)
        return CPD_DK_RUN_INFO;
    return CPD_DK_BYTES;
}

const char *cpd_diff_kind_name(cpd_diff_kind k)
{
    static const char *names[] = { "frame", "csv", "scenario", "run_info", "archive", "bytes" };
    return names[k];
}

const char *cpd_diff_result_name(cpd_diff_result r)
{
    static const char *names[] = { "same", "differ", "missing", "error" };
    return names[r];
}

/* ---- one comparison per kind -------------------------------------------------- */

typedef struct scratch {
    uint8_t *a, *b, *d;
    size_t ca, cb, cd;
    pthread_mutex_t *h5_mu; /* held around HDF5 calls when the library is not thread-safe */
} scratch;

static FILE *open_read(const char *path, cpd_status *st)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        *st = cpd_error(CPD_ERR_RUNTIME, "cannot read '%s': %s", path, strerror(errno));
    return f;
}

/* 1 same bytes, 0 different, -1 error (message in st) */
static int same_bytes(const char *pa, const char *pb, cpd_status *st)
{
    FILE *fa = open_read(pa, st);
    if (!fa)
        return -1;
    FILE *fb = open_read(pb, st);
    if (!fb) {
        fclose(fa);
        return -1;
    }
    struct stat sa, sb;
    int same = fstat(fileno(fa), &sa) == 0 && fstat(fileno(fb), &sb) == 0 && sa.st_size == sb.st_size;
    static const size_t chunk = 65536;
    char *ba = same ? malloc(2 * chunk) : NULL, *bb = ba ? ba + chunk : NULL;
    if (same && !ba) {
        *st = cpd_error(CPD_ERR_RUNTIME, "out of memory");
        same = -1;
    }
    while (same > 0) {
        size_t na = fread(ba, 1, chunk, fa), nb = fread(bb, 1, chunk, fb);
        if (ferror(fa) || ferror(fb)) {
            *st = cpd_error(CPD_ERR_RUNTIME, "cannot read '%s': %s", ferror(fa) ? pa : pb, strerror(errno));
            same = -1;
        } else if (na != nb || memcmp(ba, bb, na) != 0) {
            same = 0;
        } else if (na == 0) {
            break;
        }
    }
    free(ba);
    fclose(fa);
    fclose(fb);
    return same;
}

static void set_error(cpd_diff_item *it, cpd_status st)
{
    it->result = CPD_DR_ERROR;
    snprintf(it->summary, sizeof it->summary, "%s", st.msg);
}

static void frame_summary(cpd_diff_item *it)
{
    char psnr[32];
    if (isinf(it->img.psnr_db))
        snprintf(psnr, sizeof psnr, "inf");
    else
        snprintf(psnr, sizeof psnr, "%.2f", it->img.psnr_db);
    snprintf(it->summary, sizeof it->summary,
             "%ld of %ld px differ (%.4f%%), max channel diff %d, PSNR %s dB", it->img.differing,
             it->img.total, 100.0 * (double)it->img.differing / (double)it->img.total,
             it->img.max_channel_diff, psnr);
}

static void write_diff_image(const cpd_diff_config *cfg, cpd_diff_item *it, const uint8_t *d)
{
    char path[2048];
    snprintf(path, sizeof path, "%s/%s", cfg->out_dir, it->rel);
    cpd_status st = cpdio_png_write(path, d, it->w, it->h, NULL);
    if (st.code)
        set_error(it, st);
}

static void compare_frame(const cpd_diff_config *cfg, scratch *s, const char *pa, const char *pb,
                          cpd_diff_item *it)
{
    cpd_status st = cpd_ok();
    int same = same_bytes(pa, pb, &st);
    if (same < 0)
        return set_error(it, st);
    if (same) { /* identical bytes decode to identical pixels: check the header only */
        st = cpdio_png_info(pb, &it->w, &it->h);
        if (st.code)
            return set_error(it, st);
        it->bytes_same = 1;
        it->img = (cpdio_diff_result){ .total = (long)it->w * it->h, .psnr_db = INFINITY, .match = 1 };
        it->result = CPD_DR_SAME;
        return frame_summary(it);
    }
    int wa, ha;
    st = cpdio_png_read_into(pa, cfg->max_pixels, &s->a, &s->ca, &wa, &ha);
    if (st.code == CPD_OK)
        st = cpdio_png_read_into(pb, cfg->max_pixels, &s->b, &s->cb, &it->w, &it->h);
    if (st.code)
        return set_error(it, st);
    if (wa != it->w || ha != it->h) {
        it->result = CPD_DR_DIFFER;
        snprintf(it->summary, sizeof it->summary, "size %dx%d in the baseline, %dx%d in the candidate", wa,
                 ha, it->w, it->h);
        return;
    }
    const size_t nd = (size_t)wa * ha * 4;
    if (cfg->out_dir && s->cd < nd) {
        free(s->d);
        s->cd = (s->d = malloc(nd)) ? nd : 0;
        if (!s->d)
            return set_error(it, cpd_error(CPD_ERR_RUNTIME, "out of memory"));
    }
    st = cpdio_diff(s->a, s->b, wa, ha, &cfg->image, &it->img, cfg->out_dir ? s->d : NULL);
    if (st.code)
        return set_error(it, st);
    it->result = it->img.match ? CPD_DR_SAME : CPD_DR_DIFFER;
    frame_summary(it);
    if (cfg->out_dir && !it->img.match)
        write_diff_image(cfg, it, s->d);
}

/* "%.6g" or "nan"/"inf" */
static const char *num(char *buf, size_t n, double v)
{
    snprintf(buf, n, "%.6g", v);
    return buf;
}

static void csv_summary(cpd_diff_item *it)
{
    const cpdio_csv_result *r = &it->csv;
    char *p = it->summary;
    size_t left = sizeof it->summary;
    int k = snprintf(p, left, "%s%ld rows", r->header_same ? "" : "header changed; ", r->rows_b);
    if (r->rows_a != r->rows_b)
        k += snprintf(p + k, left - (size_t)k, " (baseline %ld)", r->rows_a);
    int shown = 0, ndiff = 0;
    for (int i = 0; i < r->ncols; i++) {
        const cpdio_csv_column *c = &r->cols[i];
        if (!c->differing && !c->where)
            continue;
        ndiff++;
        if (shown >= 3 || (size_t)k >= left - 1)
            continue;
        shown++;
        char w1[32], w2[32];
        if (c->where)
            k += snprintf(p + k, left - (size_t)k, "; %s only in the %s", c->name,
                          c->where == 1 ? "baseline" : "candidate");
        else
            k += snprintf(p + k, left - (size_t)k,
                          "; %s: %ld rows differ, first row %ld, worst |d| %s (rel %s) at row %ld", c->name,
                          c->differing, c->first_row, num(w1, sizeof w1, c->worst_abs),
                          num(w2, sizeof w2, c->worst_rel), c->worst_row);
    }
    if (ndiff > shown && (size_t)k < left - 1)
        k += snprintf(p + k, left - (size_t)k, "; %d more columns differ", ndiff - shown);
    if (ndiff == 0 && (size_t)k < left - 1)
        snprintf(p + k, left - (size_t)k, ", %d columns within tolerance", r->ncols);
}

static void compare_csv(const cpd_diff_config *cfg, const char *pa, const char *pb, cpd_diff_item *it)
{
    cpdio_csv_result_free(&it->csv);
    cpd_status st = cpdio_csv_compare(pa, pb, &cfg->tol, &it->csv);
    if (st.code)
        return set_error(it, st);
    it->result = it->csv.match ? CPD_DR_SAME : CPD_DR_DIFFER;
    csv_summary(it);
}

static void compare_scenario(const char *pa, const char *pb, cpd_diff_item *it)
{
    if (!it->ini && !(it->ini = calloc(1, sizeof *it->ini)))
        return set_error(it, cpd_error(CPD_ERR_RUNTIME, "out of memory"));
    cpd_status st = cpdio_ini_compare_scenario(pa, pb, it->ini);
    if (st.code)
        return set_error(it, st);
    const cpdio_ini_scenario_diff *r = it->ini;
    it->result = r->nchanged ? CPD_DR_DIFFER : CPD_DR_SAME;
    int k = snprintf(it->summary, sizeof it->summary, "%d of %d keys differ", r->nchanged, r->nkeys);
    for (int i = 0; i < r->nstored && i < 4 && k < (int)sizeof it->summary - 1; i++)
        k += snprintf(it->summary + k, sizeof it->summary - (size_t)k, "%s %s: %s -> %s", i ? ";" : ":",
                      r->changes[i].key, r->changes[i].a, r->changes[i].b);
}

static void compare_run_info(const char *pa, const char *pb, cpd_diff_item *it)
{
    cpd_status st = cpdio_ini_value(pa, "run", "complete", it->complete_a, sizeof it->complete_a);
    if (st.code == CPD_OK)
        st = cpdio_ini_value(pb, "run", "complete", it->complete_b, sizeof it->complete_b);
    if (st.code)
        return set_error(it, st);
    it->result = strcmp(it->complete_a, it->complete_b) == 0 ? CPD_DR_SAME : CPD_DR_DIFFER;
    snprintf(it->summary, sizeof it->summary, "complete = %s%s%s (other keys not compared)",
             it->complete_b[0] ? it->complete_b : "(absent)", it->result == CPD_DR_SAME ? "" : ", baseline ",
             it->result == CPD_DR_SAME ? "" : (it->complete_a[0] ? it->complete_a : "(absent)"));
}

/* "(snapshot 3, node 17, component 0)" for the archive's per-snapshot fields, "row 3"
 * for the archived trace, "[i, j]" elsewhere */
static void index_text(char *buf, size_t n, const cpdio_ac_entry *e, const long long *idx)
{
    static const char *snap_axes[] = { "snapshot", "node", "component" };
    static const char *grid_axes[] = { "node", "component" };
    const int rank = e->rank_a < CPDIO_AC_MAX_RANK ? e->rank_a : CPDIO_AC_MAX_RANK;
    const char *const *axes = strncmp(e->name, "snapshots/", 10) == 0 && rank <= 3 ? snap_axes
                              : strncmp(e->name, "grid/", 5) == 0 && rank <= 2     ? grid_axes
                                                                                   : NULL;
    if (strcmp(e->name, "trace/csv") == 0) {
        snprintf(buf, n, "row %lld", idx[0]);
        return;
    }
    if (strcmp(e->name, "trace/end") == 0)
        axes = snap_axes;
    int k = snprintf(buf, n, "%s", axes ? "(" : "[");
    for (int r = 0; r < rank && k < (int)n; r++)
        k += axes ? snprintf(buf + k, n - (size_t)k, "%s%s %lld", r ? ", " : "", axes[r], idx[r])
                  : snprintf(buf + k, n - (size_t)k, "%s%lld", r ? ", " : "", idx[r]);
    if (k < (int)n)
        snprintf(buf + k, n - (size_t)k, "%s", axes ? ")" : "]");
}

/* one differing entry of an archive comparison, appended to p (left bytes) */
static int archive_entry_text(char *p, size_t left, const cpdio_ac_entry *e)
{
    if (e->where)
        return snprintf(p, left, "; %s only in the %s", e->name, e->where == 1 ? "baseline" : "candidate");
    if (e->kind == CPDIO_AC_TRACE && strcmp(e->name, "trace/csv") == 0)
        return snprintf(p, left, "; %s: %s", e->name, e->note);
    if (!e->differing)
        return snprintf(p, left, "; %s: %s", e->name, e->note);
    if (e->kind != CPDIO_AC_NUMBERS && e->kind != CPDIO_AC_TRACE)
        return snprintf(p, left, "; %s: %s", e->name, e->note);
    char first[96], worst[96], w1[32], w2[32];
    index_text(first, sizeof first, e, e->first);
    index_text(worst, sizeof worst, e, e->worst);
    return snprintf(p, left, "; %s: %lld of %lld values differ, first at %s, worst |d| %s (rel %s) at %s%s%s",
                    e->name, e->differing, e->values, first, num(w1, sizeof w1, e->worst_abs),
                    num(w2, sizeof w2, e->worst_rel), worst, e->shape_same ? "" : "; ",
                    e->shape_same              ? ""
                    : strstr(e->note, "shape") ? strstr(e->note, "shape")
                                               : "shape differs");
}

/* the order differences are shown in: the fields a person looks at first, the other
 * snapshot datasets, the rest, attributes last */
static int archive_rank(const cpdio_ac_entry *e)
{
    static const char *fields[] = { "snapshots/T_K", "snapshots/M_A_m", "snapshots/theta_rad", "trace/csv" };
    for (size_t i = 0; i < sizeof fields / sizeof fields[0]; i++)
        if (strcmp(e->name, fields[i]) == 0)
            return 0;
    if (e->kind == CPDIO_AC_ATTRIBUTE)
        return 3;
    return strncmp(e->name, "snapshots/", 10) == 0 ? 1 : 2;
}

static void archive_summary(cpd_diff_item *it)
{
    const cpdio_archive_diff *r = it->h5;
    char *p = it->summary;
    const size_t left = sizeof it->summary;
    int ndata = 0;
    for (int i = 0; i < r->n; i++)
        ndata += r->e[i].kind != CPDIO_AC_ATTRIBUTE && r->e[i].kind != CPDIO_AC_GROUP;
    int k = snprintf(p, left, "%d of %d datasets and attributes differ", r->ndiffer, r->n);
    if (r->match)
        k = snprintf(p, left, "%d datasets and %d attributes within tolerance", ndata, r->n - ndata);
    int shown = 0;
    for (int rank = 0; rank < 4; rank++)
        for (int i = 0; i < r->n && (size_t)k < left - 1; i++) {
            if (!r->e[i].differ || shown >= 3 || archive_rank(&r->e[i]) != rank)
                continue;
            shown++;
            k += archive_entry_text(p + k, left - (size_t)k, &r->e[i]);
        }
    if (r->ndiffer > shown && (size_t)k < left - 1)
        k += snprintf(p + k, left - (size_t)k, "; %d more differ", r->ndiffer - shown);
    if (strcmp(r->program_a, r->program_b) != 0 && (size_t)k < left - 1)
        snprintf(p + k, left - (size_t)k, "; written by %s, baseline by %s (not compared)", r->program_b,
                 r->program_a);
}

static void compare_archive(const cpd_diff_config *cfg, scratch *s, const char *pa, const char *pb,
                            cpd_diff_item *it)
{
    if (!it->h5 && !(it->h5 = calloc(1, sizeof *it->h5)))
        return set_error(it, cpd_error(CPD_ERR_RUNTIME, "out of memory"));
    cpdio_archive_diff_free(it->h5);
    if (s->h5_mu)
        pthread_mutex_lock(s->h5_mu);
    cpd_status st = cpdio_archive_compare(pa, pb, &cfg->tol, it->h5);
    if (s->h5_mu)
        pthread_mutex_unlock(s->h5_mu);
    if (st.code) {
        cpdio_archive_diff_free(it->h5);
        return set_error(it, st);
    }
    it->result = it->h5->match ? CPD_DR_SAME : CPD_DR_DIFFER;
    archive_summary(it);
}

static void compare_bytes(const char *pa, const char *pb, cpd_diff_item *it, const char *note)
{
    cpd_status st = cpd_ok();
    int same = same_bytes(pa, pb, &st);
    if (same < 0)
        return set_error(it, st);
    struct stat sa, sb;
    stat(pa, &sa);
    stat(pb, &sb);
    it->result = same ? CPD_DR_SAME : CPD_DR_DIFFER;
    snprintf(it->summary, sizeof it->summary, "%s (%lld bytes%s%lld)%s", same ? "same bytes" : "bytes differ",
             (long long)sb.st_size, same ? "" : ", baseline ", same ? 0LL : (long long)sa.st_size, note);
    if (same)
        snprintf(it->summary, sizeof it->summary, "same bytes (%lld bytes)%s", (long long)sb.st_size, note);
}

static void compare_one(const cpd_diff_config *cfg, scratch *s, const char *pa, const char *pb,
                        cpd_diff_item *it)
{
    switch (it->kind) {
    case CPD_DK_FRAME:
        return compare_frame(cfg, s, pa, pb, it);
    case CPD_DK_CSV:
        return compare_csv(cfg, pa, pb, it);
    case CPD_DK_SCENARIO:
        return compare_scenario(pa, pb, it);
    case CPD_DK_RUN_INFO:
        return compare_run_info(pa, pb, it);
    case CPD_DK_ARCHIVE:
        return compare_archive(cfg, s, pa, pb, it);
    case CPD_DK_BYTES:
        return compare_bytes(pa, pb, it, "");
    }
}

/* ---- pairing and the worker pool ------------------------------------------------ */

typedef struct pool {
    const cpd_diff_config *cfg;
    const name_list *base; /* one per baseline */
    const name_list *cand;
    cpd_diff_run *run;
    int next, done;
    double last_print_s;
    int tty;
    pthread_mutex_t mu;
    pthread_mutex_t h5_mu; /* archives one at a time when HDF5 is not thread-safe */
    int h5_serial;
} pool;

static void free_h5(cpdio_archive_diff *d)
{
    if (d)
        cpdio_archive_diff_free(d);
    free(d);
}

/* compare item i against each baseline that has it; the first match wins (VTK's
 * alternate baselines), else the first baseline's result is kept */
static void compare_item(pool *p, scratch *s, cpd_diff_item *it)
{
    const cpd_diff_config *cfg = p->cfg;
    const double t0 = cpd_wall_s();
    char pb[2048];
    snprintf(pb, sizeof pb, "%s/%s", cfg->candidate, it->rel);
    cpd_diff_item first = { 0 };
    int have_first = 0;
    for (int k = 0; k < cfg->nbaselines; k++) {
        if (!list_has(&p->base[k], it->rel))
            continue;
        char pa[2048];
        snprintf(pa, sizeof pa, "%s/%s", cfg->baselines[k], it->rel);
        it->baseline = k;
        compare_one(cfg, s, pa, pb, it);
        if (it->result == CPD_DR_SAME)
            break;
        if (!have_first) { /* keep the first baseline's result; later ones may still match */
            first = *it;
            it->csv = (cpdio_csv_result){ 0 };
            it->ini = NULL;
            it->h5 = NULL;
            have_first = 1;
        }
    }
    if (it->result != CPD_DR_SAME && have_first) {
        cpdio_csv_result_free(&it->csv);
        free(it->ini);
        free_h5(it->h5);
        *it = first;
    } else if (have_first) {
        cpdio_csv_result_free(&first.csv);
        free(first.ini);
        free_h5(first.h5);
    }
    it->seconds = cpd_wall_s() - t0;
}

static void progress_tick(pool *p)
{
    p->done++;
    if (!p->tty)
        return;
    const double now = cpd_wall_s();
    if (now - p->last_print_s < 0.2 && p->done < p->run->n)
        return;
    p->last_print_s = now;
    fprintf(stderr, "\rcuriepend diff: %d/%d files", p->done, p->run->n);
    if (p->done == p->run->n)
        fprintf(stderr, "\r\033[K");
}

static void *worker(void *arg)
{
    pool *p = arg;
    scratch s = { .h5_mu = p->h5_serial ? &p->h5_mu : NULL };
    for (;;) {
        pthread_mutex_lock(&p->mu);
        int i = p->next < p->run->n ? p->next++ : -1;
        pthread_mutex_unlock(&p->mu);
        if (i < 0)
            break;
        cpd_diff_item *it = &p->run->items[i];
        if (it->result != CPD_DR_MISSING)
            compare_item(p, &s, it);
        pthread_mutex_lock(&p->mu);
        progress_tick(p);
        pthread_mutex_unlock(&p->mu);
    }
    free(s.a);
    free(s.b);
    free(s.d);
    return NULL;
}

/* the union of all paths, sorted; items missing on one side marked */
static cpd_status build_items(const cpd_diff_config *cfg, const name_list *base, const name_list *cand,
                              cpd_diff_run *run)
{
    name_list all = { 0 };
    for (int k = 0; k <= cfg->nbaselines; k++) {
        const name_list *l = k < cfg->nbaselines ? &base[k] : cand;
        for (int i = 0; i < l->n; i++)
            if (!list_add(&all, l->v[i])) {
                list_free(&all);
                return cpd_error(CPD_ERR_RUNTIME, "out of memory");
            }
    }
    qsort(all.v, (size_t)all.n, sizeof *all.v, cmp_str);
    run->items = calloc((size_t)(all.n ? all.n : 1), sizeof *run->items);
    if (!run->items) {
        list_free(&all);
        return cpd_error(CPD_ERR_RUNTIME, "out of memory");
    }
    for (int i = 0; i < all.n; i++) {
        if (run->n > 0 && strcmp(run->items[run->n - 1].rel, all.v[i]) == 0)
            continue;
        cpd_diff_item *it = &run->items[run->n++];
        snprintf(it->rel, sizeof it->rel, "%s", all.v[i]);
        it->kind = kind_of(it->rel);
        it->baseline = -1;
        int in_base = 0;
        for (int k = 0; k < cfg->nbaselines; k++)
            in_base |= list_has(&base[k], it->rel);
        if (!in_base || !list_has(cand, it->rel)) {
            it->result = CPD_DR_MISSING;
            it->where = in_base ? 1 : 2;
            snprintf(it->summary, sizeof it->summary, "only in the %s", in_base ? "baseline" : "candidate");
        }
    }
    list_free(&all);
    return cpd_ok();
}

/* the folders under out_dir that differing frames will be written into */
static cpd_status prepare_out_dirs(const cpd_diff_config *cfg, const cpd_diff_run *run)
{
    cpd_status st = cpdio_prepare_dir(cfg->out_dir);
    char last[1024] = "";
    for (int i = 0; st.code == CPD_OK && i < run->n; i++) {
        const char *slash = strrchr(run->items[i].rel, '/');
        if (run->items[i].kind != CPD_DK_FRAME || !slash)
            continue;
        char sub[1024], dir[2048];
        snprintf(sub, sizeof sub, "%.*s", (int)(slash - run->items[i].rel), run->items[i].rel);
        if (strcmp(sub, last) == 0)
            continue;
        snprintf(last, sizeof last, "%s", sub);
        snprintf(dir, sizeof dir, "%s/%s", cfg->out_dir, sub);
        st = cpdio_prepare_dir(dir);
    }
    return st;
}

static int thread_count(const cpd_diff_config *cfg, int nitems)
{
    long n = cfg->threads > 0 ? cfg->threads : sysconf(_SC_NPROCESSORS_ONLN);
    if (n < 1)
        n = 1;
    if (n > MAX_THREADS)
        n = MAX_THREADS;
    return (int)(n < nitems ? n : (nitems > 0 ? nitems : 1));
}

static void run_pool(pool *p)
{
    pthread_t th[MAX_THREADS];
    int started = 0;
    for (int t = 0; t < p->run->threads; t++)
        if (pthread_create(&th[started], NULL, worker, p) == 0)
            started++;
    if (started == 0)
        worker(p); /* no thread could start: do the work here */
    for (int t = 0; t < started; t++)
        pthread_join(th[t], NULL);
}

static void count_results(cpd_diff_run *run)
{
    for (int i = 0; i < run->n; i++) {
        const cpd_diff_item *it = &run->items[i];
        run->ncompared += it->result != CPD_DR_MISSING;
        run->ndiffer += it->result == CPD_DR_DIFFER;
        run->nmissing += it->result == CPD_DR_MISSING;
        run->nerrors += it->result == CPD_DR_ERROR;
    }
}

cpd_status cpd_diff_folders(const cpd_diff_config *cfg, cpd_diff_run *run)
{
    memset(run, 0, sizeof *run);
    const double t0 = cpd_wall_s();
    name_list base[CPD_DIFF_MAX_BASELINES] = { { 0 } }, cand = { 0 };
    cpd_status st = scan_sorted(cfg, cfg->candidate, &cand);
    for (int k = 0; st.code == CPD_OK && k < cfg->nbaselines; k++)
        st = scan_sorted(cfg, cfg->baselines[k], &base[k]);
    if (st.code == CPD_OK)
        st = build_items(cfg, base, &cand, run);
    if (st.code == CPD_OK && cfg->out_dir)
        st = prepare_out_dirs(cfg, run);
    if (st.code == CPD_OK) {
        pool p = { .cfg = cfg, .base = base, .cand = &cand, .run = run, .tty = isatty(2) };
        pthread_mutex_init(&p.mu, NULL);
        pthread_mutex_init(&p.h5_mu, NULL);
        p.h5_serial = !cpdio_archive_compare_threadsafe();
        run->threads = thread_count(cfg, run->n);
        run_pool(&p);
        pthread_mutex_destroy(&p.mu);
        pthread_mutex_destroy(&p.h5_mu);
        count_results(run);
    }
    for (int k = 0; k < CPD_DIFF_MAX_BASELINES; k++)
        list_free(&base[k]);
    list_free(&cand);
    run->wall_s = cpd_wall_s() - t0;
    return st;
}

void cpd_diff_run_free(cpd_diff_run *run)
{
    for (int i = 0; i < run->n; i++) {
        cpdio_csv_result_free(&run->items[i].csv);
        free(run->items[i].ini);
        free_h5(run->items[i].h5);
    }
    free(run->items);
    memset(run, 0, sizeof *run);
}
