/* The run's colour ranges gathered while it runs (curiepend/run_range.h) against the
 * archive's: T and |M| over every node of every snapshot (cpdio_archive_ranges) and
 * theta over the snapshots (the theta_rad column) are equal bit for bit, for the whole
 * run and for a resumed one (the snapshots read back up to a kill, then the rest
 * gathered as they are written). The test run heats the bob, so the ranges move. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "check.h"
#include "curiepend/archive.h"
#include "curiepend/run_range.h"
#include "curiepend/step.h"

#define NSNAP 9
#define EVERY 5   /* steps between snapshots */
#define KILL_AT 4 /* the resumed run reads snapshots 0..KILL_AT back */

static void small_model(cpd_model *m)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    sc.nr = 4, sc.ngamma = 5, sc.nphi = 8;
    sc.theta0_deg = 25.0;  /* inside the heater window: heat flows, |M| changes */
    sc.omega0_rad_s = 1.5; /* theta rises, then falls back: its extremes are inside the run */
    sc.T0_C = 357.0;       /* just below Tc: parts of the bob lose |M| */
    sc.t_end_s = 0.1;
    cpd_status st = cpd_model_create(&sc, m);
    CHECK(!st.code, "model: %s", st.msg);
}

/* the archive's ranges over snapshots 0..count-1, as cpd_archive_run_ranges reads them */
static void archive_range(cpdio_archive *a, double T_K[2], double M[2], double th[2])
{
    const long n = cpdio_archive_count(a);
    cpd_status st = cpdio_archive_ranges(a, 0, n - 1, T_K, M);
    CHECK(!st.code, "archive ranges: %s", st.msg);
    double theta[NSNAP];
    st = cpdio_archive_column(a, "theta_rad", theta);
    CHECK(!st.code, "theta column: %s", st.msg);
    th[0] = INFINITY, th[1] = -INFINITY;
    for (long k = 0; k < n; k++)
        th[0] = fmin(th[0], theta[k]), th[1] = fmax(th[1], theta[k]);
}

static int same(const double a[2], const double b[2])
{
    return memcmp(a, b, 2 * sizeof(double)) == 0;
}

static void check_equal(const char *what, const cpd_run_range *r, cpdio_archive *a)
{
    double T[2], M[2], th[2];
    archive_range(a, T, M, th);
    CHECK(r->snapshots == cpdio_archive_count(a), "%s: %ld snapshots added, archive holds %ld", what,
          r->snapshots, cpdio_archive_count(a));
    CHECK(same(r->T_K, T), "%s: T [%.17g %.17g] K, archive [%.17g %.17g]", what, r->T_K[0], r->T_K[1], T[0],
          T[1]);
    CHECK(same(r->Mabs_A_m, M), "%s: |M| [%.17g %.17g], archive [%.17g %.17g]", what, r->Mabs_A_m[0],
          r->Mabs_A_m[1], M[0], M[1]);
    CHECK(same(r->theta_rad, th), "%s: theta [%.17g %.17g], archive [%.17g %.17g]", what, r->theta_rad[0],
          r->theta_rad[1], th[0], th[1]);
}

/* NSNAP snapshots into path, the range gathered as the run writes them */
static void write_run(const cpd_model *m, const char *path, cpd_run_range *r, double first[2])
{
    cpd_state s;
    cpd_status st = cpd_state_create(m, &s);
    CHECK(!st.code, "state: %s", st.msg);
    cpdio_archive *a = NULL;
    st = cpdio_archive_create(path, m, "[time]\nt_end_s = 0.1\n", "curiepend test", 1, &a);
    CHECK(!st.code, "create: %s", st.msg);
    cpd_run_range_init(r);
    for (int k = 0; k < NSNAP && a; k++) {
        for (int j = 0; k && j < EVERY; j++) {
            st = cpd_step(m, &s);
            CHECK(!st.code, "step: %s", st.msg);
        }
        st = cpdio_archive_append(a, m, &s, "", 0);
        CHECK(!st.code, "append %d: %s", k, st.msg);
        cpd_run_range_add(r, m, &s);
        if (k == 0)
            memcpy(first, r->T_K, sizeof r->T_K);
    }
    st = cpdio_archive_close(a);
    CHECK(!st.code, "close: %s", st.msg);
    cpd_state_destroy(&s);
}

/* resume after a kill at KILL_AT: the snapshots read back, then the rest as written */
static void check_resumed(const cpd_model *m, cpdio_archive *a, const cpd_run_range *whole)
{
    cpd_state s;
    cpd_status st = cpd_state_create(m, &s);
    CHECK(!st.code, "state: %s", st.msg);
    cpd_run_range r;
    cpd_run_range_init(&r);
    for (long k = 0; k <= KILL_AT; k++) {
        st = cpdio_archive_read(a, k, m, &s);
        CHECK(!st.code, "read %ld: %s", k, st.msg);
        cpd_run_range_add(&r, m, &s);
    }
    /* the part before the kill alone is not the run's range: the check below can fail */
    CHECK(r.T_K[1] < whole->T_K[1], "T max up to the kill %.17g, whole run %.17g", r.T_K[1], whole->T_K[1]);
    for (long k = KILL_AT + 1; k < NSNAP; k++) {
        for (int j = 0; j < EVERY; j++)
            cpd_step(m, &s); /* bit-identical continuation: test_archive's restart claim */
        cpd_run_range_add(&r, m, &s);
    }
    CHECK(r.snapshots == whole->snapshots && same(r.T_K, whole->T_K) && same(r.Mabs_A_m, whole->Mabs_A_m) &&
              same(r.theta_rad, whole->theta_rad),
          "resumed: T [%.17g %.17g] want [%.17g %.17g]", r.T_K[0], r.T_K[1], whole->T_K[0], whole->T_K[1]);
    cpd_state_destroy(&s);
}

static void check_scene(const cpd_run_range *r)
{
    cpd_scene scn;
    memset(&scn, 0, sizeof scn);
    cpd_run_range e;
    cpd_run_range_init(&e);
    cpd_status st = cpd_run_range_to_scene(&e, &scn);
    CHECK(st.code == CPD_ERR_INPUT && !scn.run_set, "empty range: code %d run_set %d", st.code, scn.run_set);
    st = cpd_run_range_to_scene(r, &scn);
    CHECK(!st.code && scn.run_set, "to scene: %s", st.msg);
    cpd_scene ref;
    memset(&ref, 0, sizeof ref);
    cpd_scene_set_run_ranges(&ref, r->T_K, r->Mabs_A_m, r->theta_rad);
    CHECK(memcmp(scn.run_T_C, ref.run_T_C, sizeof ref.run_T_C) == 0 &&
              memcmp(scn.run_M_A_m, ref.run_M_A_m, sizeof ref.run_M_A_m) == 0 &&
              memcmp(scn.run_theta_deg, ref.run_theta_deg, sizeof ref.run_theta_deg) == 0,
          "scene ranges differ from cpd_scene_set_run_ranges");
}

int main(void)
{
    const char *dir = CPD_TEST_TMP;
    mkdir(dir, 0777);
    char path[4200];
    snprintf(path, sizeof path, "%s/run.h5", dir);
    cpd_model m;
    small_model(&m);
    cpd_run_range r;
    double first[2];
    write_run(&m, path, &r, first);
    cpdio_archive *a = NULL;
    cpd_status st = cpdio_archive_open(path, &a);
    CHECK(!st.code, "open: %s", st.msg);
    if (a) {
        st = cpdio_archive_check_model(a, &m);
        CHECK(!st.code, "check model: %s", st.msg);
        check_equal("whole run", &r, a);
        check_resumed(&m, a, &r);
        cpdio_archive_close(a);
    }
    /* a test that cannot fail would prove nothing: the run must move its extremes */
    CHECK(r.T_K[1] > first[1] && r.Mabs_A_m[1] > r.Mabs_A_m[0] && r.theta_rad[1] > r.theta_rad[0],
          "the test run must change the ranges: T max %.17g (first %.17g)", r.T_K[1], first[1]);
    check_scene(&r);
    remove(path);
    cpd_model_destroy(&m);
    return check_exit("test_run_range");
}
