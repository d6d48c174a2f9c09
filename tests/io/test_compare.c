/* Run comparison helpers (src/io/tolerance.c, csv_compare.c, ini_compare.c): the
 * tolerance rule at its edges, CSV columns paired by name, text cells, NaN, a changed
 * header and row count, scenario keys after parsing. */
#include "check.h"
#include "curiepend/csv_compare.h"
#include "curiepend/ini_compare.h"
#include "curiepend/tolerance.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

static const char *tpath(const char *name)
{
    static char buf[4][1024];
    static int k = 0;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", CPD_TEST_TMP, name);
    return buf[k];
}

static void spit(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

static void test_tolerance(void)
{
    CHECK(cpdio_tol_close(1.0, 1.0, 0, 0), "equal");
    CHECK(!cpdio_tol_close(1.0, nextafter(1.0, 2.0), 0, 0), "one ulp apart is not exact");
    CHECK(cpdio_tol_close(1.0, 1.0 + 1e-12, 1e-9, 0), "1e-12 within rtol 1e-9");
    CHECK(!cpdio_tol_close(1.0, 1.0 + 2e-9, 1e-9, 0), "2e-9 outside rtol 1e-9");
    CHECK(cpdio_tol_close(0.0, 1e-13, 0, 1e-12) && !cpdio_tol_close(0.0, 1e-11, 0, 1e-12), "atol");
    CHECK(cpdio_tol_close(NAN, NAN, 0, 0) && !cpdio_tol_close(NAN, 1.0, 1, 1), "NaN");
    CHECK(cpdio_tol_close(INFINITY, INFINITY, 0, 0) && !cpdio_tol_close(INFINITY, -INFINITY, 1, 1), "inf");
    CHECK(!cpdio_tol_close(1e308, INFINITY, 1, 0), "finite vs inf");
    cpdio_tolerances t = { .rtol = 1e-6 };
    CHECK(cpdio_tol_add_rule(&t, "theta_deg=1e-9").code == CPD_OK, "rule");
    CHECK(cpdio_tol_add_rule(&t, "omega_rad_s=0:1e-12").code == CPD_OK, "rule with atol");
    double r, a;
    cpdio_tol_for(&t, "theta_deg", &r, &a);
    CHECK(r == 1e-9 && a == 0, "theta_deg rule: %g %g", r, a);
    cpdio_tol_for(&t, "omega_rad_s", &r, &a);
    CHECK(r == 0 && a == 1e-12, "omega rule: %g %g", r, a);
    cpdio_tol_for(&t, "other", &r, &a);
    CHECK(r == 1e-6 && a == 0, "default: %g %g", r, a);
    const char *bad[] = { "theta", "=1", "x=", "x=-1", "x=nan", "x=1:", "x=1:abc", "x=1e400" };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        CHECK(cpdio_tol_add_rule(&t, bad[i]).code == CPD_ERR_INPUT, "'%s' accepted", bad[i]);
}

static void test_csv(void)
{
    spit(tpath("a.csv"), "t_s,x,y,label\n0,1,2,on\n1,1.5,2.5,off\n2,2,3,on\n");
    cpdio_csv_result r;
    CHECK(cpdio_csv_compare(tpath("a.csv"), tpath("a.csv"), NULL, &r).code == CPD_OK && r.match &&
              r.rows_a == 3 && r.ncols == 4,
          "self: match %d rows %ld cols %d", r.match, r.rows_a, r.ncols);
    cpdio_csv_result_free(&r);

    /* x of row 2 off by 1e-3 absolute, label of row 3 changed */
    spit(tpath("b.csv"), "t_s,x,y,label\n0,1,2,on\n1,1.501,2.5,off\n2,2,3,off\n");
    cpdio_tolerances t = { 0 };
    CHECK(cpdio_csv_compare(tpath("a.csv"), tpath("b.csv"), &t, &r).code == CPD_OK && !r.match, "b differs");
    if (r.ncols == 4) {
        CHECK(r.cols[1].differing == 1 && r.cols[1].first_row == 2 && r.cols[1].worst_row == 2, "x row");
        CHECK_NEAR(r.cols[1].worst_abs, 1e-3, 1e-15, "x worst");
        CHECK_NEAR(r.cols[1].worst_rel, 1e-3 / 1.501, 1e-15, "x worst rel");
        CHECK(r.cols[2].differing == 0 && r.cols[0].differing == 0, "y and t same");
        CHECK(r.cols[3].differing == 1 && r.cols[3].first_row == 3 && isinf(r.cols[3].worst_abs), "label");
    }
    cpdio_csv_result_free(&r);
    t.atol = 2e-3;
    CHECK(cpdio_csv_compare(tpath("a.csv"), tpath("b.csv"), &t, &r).code == CPD_OK && !r.match &&
              r.cols[1].differing == 0 && r.cols[1].worst_abs > 0,
          "atol forgives x, not the label; worst still reported");
    cpdio_csv_result_free(&r);

    /* columns reordered + one more, one row fewer */
    spit(tpath("c.csv"), "t_s,y,x,label,z\n0,2,1,on,9\n1,2.5,1.5,off,9\n");
    CHECK(cpdio_csv_compare(tpath("a.csv"), tpath("c.csv"), NULL, &r).code == CPD_OK, "c");
    CHECK(!r.match && !r.header_same && r.rows_a == 3 && r.rows_b == 2 && r.ncols == 5, "c: %d %ld %ld %d",
          r.header_same, r.rows_a, r.rows_b, r.ncols);
    if (r.ncols == 5)
        CHECK(r.cols[1].differing == 0 && r.cols[2].differing == 0 && r.cols[4].where == 2 &&
                  strcmp(r.cols[4].name, "z") == 0,
              "paired by name; z only in the candidate");
    cpdio_csv_result_free(&r);
    cpd_status st;

    /* from memory (the archived trace), not NUL-terminated: same numbers as the files */
    const char ma[] = "t_s,x,y,label\n0,1,2,on\n1,1.5,2.5,off\n2,2,3,on\nGARBAGE";
    const char mb[] = "t_s,x,y,label\n0,1,2,on\n1,1.501,2.5,off\n2,2,3,off\n";
    CHECK(cpdio_csv_compare_mem("ma", ma, sizeof ma - 1 - 7, "mb", mb, sizeof mb - 1, NULL, &r).code ==
                  CPD_OK &&
              !r.match && r.rows_a == 3 && r.rows_b == 3 && r.ncols == 4,
          "mem: match %d rows %ld %ld", r.match, r.rows_a, r.rows_b);
    if (r.ncols == 4)
        CHECK(r.cols[1].differing == 1 && r.cols[1].first_row == 2 && r.cols[3].first_row == 3, "mem rows");
    cpdio_csv_result_free(&r);
    st = cpdio_csv_compare_mem("ma", ma, 0, "mb", mb, sizeof mb - 1, NULL, &r);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "'ma'"), "mem empty: %d %s", st.code, st.msg);

    spit(tpath("empty.csv"), "");
    st = cpdio_csv_compare(tpath("a.csv"), tpath("empty.csv"), NULL, &r);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "empty.csv"), "empty: %d %s", st.code, st.msg);
    st = cpdio_csv_compare(tpath("a.csv"), tpath("nope.csv"), NULL, &r);
    CHECK(st.code == CPD_ERR_RUNTIME && strstr(st.msg, "nope.csv"), "missing: %d %s", st.code, st.msg);
}

static void test_ini(void)
{
    spit(tpath("s1.ini"), "; a comment\n[magnet]\ngap_m = 0.01\n[time]\nt_end_s = 2\n");
    spit(tpath("s2.ini"), "[time]\nt_end_s=2.0 ; same value\n\n[magnet]\n# other comment\ngap_m = 0.010\n");
    spit(tpath("s3.ini"), "[magnet]\ngap_m = 0.0101\n");
    cpdio_ini_scenario_diff d;
    CHECK(cpdio_ini_compare_scenario(tpath("s1.ini"), tpath("s2.ini"), &d).code == CPD_OK &&
              d.nchanged == 0 && d.nkeys > 40,
          "same after parsing: %d changed of %d", d.nchanged, d.nkeys);
    CHECK(cpdio_ini_compare_scenario(tpath("s1.ini"), tpath("s3.ini"), &d).code == CPD_OK && d.nchanged == 2,
          "gap and t_end: %d", d.nchanged);
    int gap = 0;
    for (int i = 0; i < d.nstored; i++)
        gap |= strcmp(d.changes[i].key, "magnet.gap_m") == 0 && strcmp(d.changes[i].b, "0.0101") == 0;
    CHECK(gap, "magnet.gap_m 0.0101 listed");
    spit(tpath("bad.ini"), "[magnet]\ngap_m = soon\n");
    cpd_status st = cpdio_ini_compare_scenario(tpath("s1.ini"), tpath("bad.ini"), &d);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "bad.ini"), "bad: %s", st.msg);

    spit(tpath("info.ini"), "[run]\nprogram = x\ncomplete = true\n[other]\ncomplete = no\n");
    char v[32];
    CHECK(cpdio_ini_value(tpath("info.ini"), "run", "complete", v, sizeof v).code == CPD_OK &&
              strcmp(v, "true") == 0,
          "complete: '%s'", v);
    CHECK(cpdio_ini_value(tpath("info.ini"), "run", "absent", v, sizeof v).code == CPD_OK && !v[0], "absent");
}

int main(void)
{
    mkdir(CPD_TEST_TMP, 0777);
    test_tolerance();
    test_csv();
    test_ini();
    return check_exit("test_compare");
}
