/* Archive comparison (curiepend/archive_compare.h) on archives written by the archive
 * writer from a small model: the same run twice matches (to the bit: the writer is
 * deterministic); one temperature moved by 1e-12 relative in one snapshot is found at
 * exactly that (snapshot, node) and forgiven by rtol or a rule by name or path (the
 * path winning); another program version is shown, not compared; one snapshot fewer
 * is a shape difference with the common rows still compared; truncated, foreign and
 * missing files are errors naming the file. Needs no h5py (cli_diff_archive.sh does
 * the same with files changed by h5py). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "check.h"
#include "curiepend/archive.h"
#include "curiepend/archive_compare.h"
#include "curiepend/step.h"

#define NSNAP 4
#define EVERY 5 /* steps between snapshots */

static const char *tpath(const char *name)
{
    static char buf[4][1024];
    static int k = 0;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", CPD_TEST_TMP, name);
    return buf[k];
}

static void small_model(cpd_model *m)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    sc.nr = 4, sc.ngamma = 5, sc.nphi = 8;
    sc.theta0_deg = 25.0;
    sc.t_end_s = 0.1;
    cpd_status st = cpd_model_create(&sc, m);
    CHECK(!st.code, "model: %s", st.msg);
}

/* nsnap snapshots; in snapshot `bump_k` node `bump_node`'s T is written times `factor`
 * (the state itself is restored, so later snapshots are the unchanged run's) */
static void write_archive(const cpd_model *m, const char *path, int nsnap, const char *program, int bump_k,
                          int bump_node, double factor)
{
    cpd_state s;
    cpd_status st = cpd_state_create(m, &s);
    CHECK(!st.code, "state: %s", st.msg);
    cpdio_archive *a = NULL;
    st = cpdio_archive_create(path, m, "[time]\nt_end_s = 0.1\n", program, 0, &a);
    CHECK(!st.code, "create %s: %s", path, st.msg);
    for (int k = 0; k < nsnap && a; k++) {
        for (int j = 0; k && j < EVERY; j++)
            cpd_step(m, &s);
        const double keep = s.T_K[bump_node];
        if (k == bump_k)
            s.T_K[bump_node] = keep * factor;
        char row[64];
        const int len = snprintf(row, sizeof row, "%d,%.17g\n", k, s.theta_rad);
        st = cpdio_archive_append(a, m, &s, row, (size_t)len);
        CHECK(!st.code, "append %d: %s", k, st.msg);
        s.T_K[bump_node] = keep;
    }
    st = cpdio_archive_close(a);
    CHECK(!st.code, "close: %s", st.msg);
    cpd_state_destroy(&s);
}

static const cpdio_ac_entry *entry(const cpdio_archive_diff *r, const char *name)
{
    for (int i = 0; i < r->n; i++)
        if (strcmp(r->e[i].name, name) == 0)
            return &r->e[i];
    return NULL;
}

static void test_same_and_bump(const cpd_model *m)
{
    write_archive(m, tpath("a.h5"), NSNAP, "curiepend test", -1, 0, 1.0);
    write_archive(m, tpath("a2.h5"), NSNAP, "curiepend test", -1, 0, 1.0);
    write_archive(m, tpath("bump.h5"), NSNAP, "curiepend test", 2, 5, 1.0 + 1e-12);
    cpdio_archive_diff r;
    cpd_status st = cpdio_archive_compare(tpath("a.h5"), tpath("a2.h5"), NULL, &r);
    CHECK(!st.code && r.match && r.ndiffer == 0 && r.n > 30, "same run twice: %s, %d of %d differ", st.msg,
          r.ndiffer, r.n);
    const cpdio_ac_entry *e = entry(&r, "snapshots/T_K");
    CHECK(e && e->values == (long long)NSNAP * m->grid.n && e->shape_same && e->dims_a[0] == NSNAP,
          "T_K compared in full: %lld values", e ? e->values : -1);
    CHECK(entry(&r, "scenario_ini") && entry(&r, "@format_version") && entry(&r, "trace/csv") &&
              entry(&r, "grid/pos0_m") && entry(&r, "snapshots/M_A_m@unit"),
          "datasets and attributes listed");
    cpdio_archive_diff_free(&r);

    st = cpdio_archive_compare(tpath("a.h5"), tpath("bump.h5"), NULL, &r);
    CHECK(!st.code && !r.match && r.ndiffer == 1, "bump exact: %s, %d differ", st.msg, r.ndiffer);
    e = entry(&r, "snapshots/T_K");
    CHECK(e && e->differ && e->differing == 1 && e->first[0] == 2 && e->first[1] == 5 && e->worst[0] == 2 &&
              e->worst[1] == 5,
          "first and worst at (snapshot 2, node 5): %lld at (%lld, %lld)", e ? e->differing : -1,
          e ? e->first[0] : -1, e ? e->first[1] : -1);
    if (e)
        CHECK_NEAR(e->worst_rel, 1e-12, 1e-15, "worst relative difference");
    cpdio_archive_diff_free(&r);

    cpdio_tolerances t = { .rtol = 1e-9 };
    st = cpdio_archive_compare(tpath("a.h5"), tpath("bump.h5"), &t, &r);
    CHECK(!st.code && r.match, "bump, rtol 1e-9: %d differ", r.ndiffer);
    cpdio_archive_diff_free(&r);
    t = (cpdio_tolerances){ 0 };
    CHECK(cpdio_tol_add_rule(&t, "T_K=1e-9").code == CPD_OK, "rule");
    st = cpdio_archive_compare(tpath("a.h5"), tpath("bump.h5"), &t, &r);
    CHECK(!st.code && r.match, "bump, T_K=1e-9: %d differ", r.ndiffer);
    cpdio_archive_diff_free(&r);
    CHECK(cpdio_tol_add_rule(&t, "snapshots/T_K=0").code == CPD_OK, "path rule");
    st = cpdio_archive_compare(tpath("a.h5"), tpath("bump.h5"), &t, &r);
    CHECK(!st.code && !r.match, "the path's rule wins over the name's");
    cpdio_archive_diff_free(&r);
}

static void test_program_and_shape(const cpd_model *m)
{
    write_archive(m, tpath("other.h5"), NSNAP, "curiepend 9.9.9", -1, 0, 1.0);
    write_archive(m, tpath("short.h5"), NSNAP - 1, "curiepend test", -1, 0, 1.0);
    cpdio_archive_diff r;
    cpd_status st = cpdio_archive_compare(tpath("a.h5"), tpath("other.h5"), NULL, &r);
    CHECK(!st.code && r.match && strcmp(r.program_a, "curiepend test") == 0 &&
              strcmp(r.program_b, "curiepend 9.9.9") == 0,
          "another program version: match %d, '%s' '%s'", r.match, r.program_a, r.program_b);
    cpdio_archive_diff_free(&r);

    st = cpdio_archive_compare(tpath("a.h5"), tpath("short.h5"), NULL, &r);
    CHECK(!st.code && !r.match, "one snapshot fewer differs: %s", st.msg);
    const cpdio_ac_entry *e = entry(&r, "snapshots/T_K");
    CHECK(e && e->differ && !e->shape_same && e->dims_a[0] == NSNAP && e->dims_b[0] == NSNAP - 1 &&
              e->differing == 0 && e->values == (long long)(NSNAP - 1) * m->grid.n &&
              strstr(e->note, "shape"),
          "T_K: shape differs, the common rows match: %s", e ? e->note : "(none)");
    e = entry(&r, "trace/csv");
    CHECK(e && e->differ && e->dims_a[0] == NSNAP && e->dims_b[0] == NSNAP - 1, "trace rows %lld vs %lld",
          e ? e->dims_a[0] : -1, e ? e->dims_b[0] : -1);
    cpdio_archive_diff_free(&r);
}

static void copy_prefix(const char *from, const char *to, long n)
{
    FILE *a = fopen(from, "rb"), *b = fopen(to, "wb");
    for (long i = 0; a && b && i < n; i++) {
        const int c = fgetc(a);
        if (c == EOF)
            break;
        fputc(c, b);
    }
    if (a)
        fclose(a);
    if (b)
        fclose(b);
}

static void test_bad_files(void)
{
    struct stat sb;
    CHECK(stat(tpath("a.h5"), &sb) == 0, "a.h5 exists");
    copy_prefix(tpath("a.h5"), tpath("trunc.h5"), (long)sb.st_size / 2);
    FILE *f = fopen(tpath("text.h5"), "w");
    if (f) {
        fputs("not an HDF5 file\n", f);
        fclose(f);
    }
    cpdio_archive_diff r;
    cpd_status st = cpdio_archive_compare(tpath("a.h5"), tpath("trunc.h5"), NULL, &r);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "trunc.h5"), "truncated: %d %s", st.code, st.msg);
    cpdio_archive_diff_free(&r);
    st = cpdio_archive_compare(tpath("text.h5"), tpath("a.h5"), NULL, &r);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "text.h5") && strstr(st.msg, "not an HDF5 file"),
          "foreign: %d %s", st.code, st.msg);
    cpdio_archive_diff_free(&r);
    st = cpdio_archive_compare(tpath("a.h5"), tpath("nope.h5"), NULL, &r);
    CHECK(st.code == CPD_ERR_RUNTIME && strstr(st.msg, "nope.h5"), "missing: %d %s", st.code, st.msg);
    cpdio_archive_diff_free(&r);
}

int main(void)
{
    mkdir(CPD_TEST_TMP, 0777);
    cpd_model m;
    small_model(&m);
    test_same_and_bump(&m);
    test_program_and_shape(&m);
    test_bad_files();
    cpd_model_destroy(&m);
    return check_exit("test_archive_compare");
}
