/* Golden images (320x180, no MSAA as the program draws them, OSMesa): a cold bob at the magnet, a hot bob at the
 * bottom, the split layout with non-uniform fields and a theta(t) history, and the
 * cutaway. Compared with cpdio_diff_with_png (the comparison of `curiepend diff`) on
 * decoded pixels, exact by default.
 *
 * Exact on the Mesa that made them (its GL_VERSION is in golden/RENDERER.txt); on any
 * other Mesa the comparison is `curiepend diff --tolerant` (at most 0.01 % of pixels
 * may differ by more than 2/255), and the test says so.
 *
 * Regenerate (after an intended visual change, and look at the files!):
 *     CURIEPEND_REGEN_GOLDEN=1 build/tests/render/test_render_golden
 * writes the new files into the test's scratch folder in the build tree and prints
 * the command that copies them into tests/support/data/golden/: never silently into
 * the source tree. On a mismatch the frame and a diff image are written there too.
 *
 * The frames are also compared the way a project's CI compares a run with its baseline
 * (README "Regression tests in CI"): written into a folder and checked with the program,
 *     curiepend diff [--tolerant] tests/support/data/golden CANDIDATE --exclude RENDERER.txt
 * whose exit status must be 0 (JUnit report and diff images beside it). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "check.h"
#include "curiepend/image_diff.h"
#include "curiepend/png_write.h"
#include "curiepend/render.h"
#include "curiepend/scene.h"
#include "scene_fixture.h"

#define W 320
#define H 180
#define PI_D 3.14159265358979323846

/* non-uniform fields and a damped swing history (the split golden) */
static cpd_status demo_scene(cpd_scene *s)
{
    cpd_status st = cpd_test_scene_uniform(8, 17, 32, 12.0 * PI_D / 180.0, 0.0f, 0.0f, s);
    if (st.code)
        return st;
    for (int j = 0; j < s->ngamma; j++)
        for (int k = 0; k < s->nphi; k++) {
            const double gamma = PI_D * j / (s->ngamma - 1), phi = 2.0 * PI_D * k / s->nphi;
            const double pole = (j == 0 || j == s->ngamma - 1) ? 0.5 : 0.5 + 0.5 * cos(phi) * sin(gamma);
            s->surface_T_C[j * s->nphi + k] = (float)(250.0 + 120.0 * pole);
            s->surface_M_A_m[j * s->nphi + k] = (float)(4.0e5 * (1.0 - pole));
        }
    for (int i = 0; i < s->nr; i++)
        for (int k = 0; k < s->nphi; k++) {
            const double r = (double)i / (s->nr - 1), phi = 2.0 * PI_D * k / s->nphi;
            const double w = i == 0 ? 0.5 : 0.5 + 0.5 * r * cos(phi);
            s->slice_T_C[i * s->nphi + k] = (float)(250.0 + 120.0 * w);
            s->slice_M_A_m[i * s->nphi + k] = (float)(4.0e5 * (1.0 - w));
        }
    /* the volume: the slice's field at the equator, warmer toward +z (the xz golden) */
    for (int i = 0; i < s->nr; i++)
        for (int j = 0; j < s->ngamma; j++)
            for (int k = 0; k < s->nphi; k++) {
                const double r = (double)i / (s->nr - 1), gamma = PI_D * j / (s->ngamma - 1),
                             phi = 2.0 * PI_D * k / s->nphi;
                const double w = i == 0 ? 0.5 : 0.5 + 0.5 * r * cos(phi) * sin(gamma) + 0.25 * r * cos(gamma);
                const size_t o = ((size_t)i * s->ngamma + j) * s->nphi + k;
                s->volume_T_C[o] = (float)(250.0 + 120.0 * w);
                s->volume_M_A_m[o] = (float)(4.0e5 * (1.0 - fmin(w, 1.0)));
            }
    s->t_s = 8.5;
    s->omega_rad_s = -1.23;
    s->T_min_C = 250.0;
    s->T_max_C = 370.0;
    s->T_mean_C = 310.0;
    s->nhist = s->hist_cap = 400;
    s->hist_t_s = malloc(400 * sizeof(float));
    s->hist_theta_deg = malloc(400 * sizeof(float));
    if (!s->hist_t_s || !s->hist_theta_deg)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory");
    for (int i = 0; i < 400; i++) {
        const double t = 8.5 * i / 399.0;
        s->hist_t_s[i] = (float)t;
        s->hist_theta_deg[i] = (float)(30.0 + 35.0 * cos(2.6 * t) * exp(-0.12 * t));
    }
    cpd_test_scene_theta_range(s);
    return cpd_ok();
}

typedef struct golden_case {
    const char *name;
    int layout, cutaway;
} golden_case;

static cpd_status build_case(int which, cpd_scene *s)
{
    switch (which) {
    case 0: { /* cold bob at the magnet: theta = 30 deg, T = 25 C, fully magnetized */
        cpd_status st = cpd_test_scene_uniform(6, 13, 24, 30.0 * PI_D / 180.0, 25.0f, 4.9e5f, s);
        s->t_s = 1.0;
        /* a sparse history (one sample per frame): the chart joins it with segments */
        s->nhist = s->hist_cap = 11;
        s->hist_t_s = malloc(11 * sizeof(float));
        s->hist_theta_deg = malloc(11 * sizeof(float));
        if (!s->hist_t_s || !s->hist_theta_deg)
            return cpd_error(CPD_ERR_RUNTIME, "out of memory");
        for (int i = 0; i <= 10; i++) {
            s->hist_t_s[i] = 0.1f * (float)i;
            s->hist_theta_deg[i] = (float)(30.0 + 30.0 * cos(0.3 * i));
        }
        cpd_test_scene_theta_range(s);
        return st;
    }
    case 1: { /* hot bob at the bottom: theta = 0, T = 360 C (above Tc), |M| = 0, heater off */
        cpd_status st = cpd_test_scene_uniform(6, 13, 24, 0.0, 360.0f, 0.0f, s);
        s->t_s = 2.0;
        s->omega_rad_s = 0.8;
        return st;
    }
    default:
        return demo_scene(s);
    }
}

static void mkdir_p(const char *dir)
{
    char tmp[512];
    snprintf(tmp, sizeof tmp, "%s", dir);
    for (char *p = tmp + 1; *p; p++)
        if (*p == '/') {
            *p = '\0';
            mkdir(tmp, 0755);
            *p = '/';
        }
    mkdir(tmp, 0755);
}

/* the "Mesa x.y.z" part of a cpdr_info string (the whole string when absent) */
static void mesa_version(const char *info, char *out, size_t n)
{
    const char *m = strstr(info, "Mesa ");
    snprintf(out, n, "%s", m ? m : info);
    for (char *p = out; *p; p++)
        if (*p == ' ' && p > out + 5) {
            *p = '\0';
            break;
        }
}

/* golden/RENDERER.txt: the cpdr_info line of the machine that made the goldens */
static int read_golden_renderer(char *out, size_t n)
{
    char path[512];
    snprintf(path, sizeof path, "%s/golden/RENDERER.txt", CPD_TEST_DATA);
    FILE *f = fopen(path, "r");
    if (!f)
        return 0;
    const int ok = fgets(out, (int)n, f) != NULL;
    fclose(f);
    out[strcspn(out, "\n")] = '\0';
    return ok;
}

/* run CPD_EXE with args (NULL-terminated, args[0] = the program), stdout and stderr to
 * log; its exit status, -1 when it did not exit */
static int run_program(const char *const *args, const char *log)
{
    fflush(stdout);
    fflush(stderr);
    const pid_t pid = fork();
    if (pid == 0) {
        FILE *f = freopen(log, "w", stdout);
        if (f)
            dup2(fileno(f), 2);
        execv(CPD_EXE, (char *const *)args);
        _exit(127);
    }
    int status = 0;
    if (pid < 0 || waitpid(pid, &status, 0) != pid || !WIFEXITED(status))
        return -1;
    return WEXITSTATUS(status);
}

/* `curiepend diff` over the golden folder and the frames just drawn (candidate/) */
static void diff_folder(int exact, int nframes)
{
    char golden[512], cand[512], junit[512], out[512], log[512], excl[] = "RENDERER.txt";
    snprintf(golden, sizeof golden, "%s/golden", CPD_TEST_DATA);
    snprintf(cand, sizeof cand, "%s/candidate", CPD_TEST_TMP);
    snprintf(junit, sizeof junit, "%s/golden_junit.xml", CPD_TEST_TMP);
    snprintf(out, sizeof out, "%s/golden_diff", CPD_TEST_TMP);
    snprintf(log, sizeof log, "%s/golden_diff.txt", CPD_TEST_TMP);
    const char *args[] = { CPD_EXE,
                           "diff",
                           golden,
                           cand,
                           "--exclude",
                           excl,
                           "--junit",
                           junit,
                           "--out",
                           out,
                           exact ? "--verbose" : "--tolerant",
                           NULL };
    const int rc = run_program(args, log);
    char line[512] = "";
    FILE *f = fopen(log, "r");
    while (f && fgets(line, sizeof line, f)) /* the last line: the summary */
        ;
    if (f)
        fclose(f);
    printf("curiepend diff%s golden candidate: %s", exact ? "" : " --tolerant", line);
    CHECK(rc == 0, "curiepend diff over the golden folder: exit %d (see %s, %s)", rc, log, out);
    char want[64];
    snprintf(want, sizeof want, "%d files compared, 0 differ, 0 missing", nframes);
    CHECK(strstr(line, want) != NULL, "summary: %s (want %s)", line, want);
}

int main(void)
{
    if (!cpdr_available()) {
        printf("skip: this curiepend was built without OSMesa\n");
        return 77;
    }
    /* the probe: without an OSMesa context this machine cannot render (skip); with one,
     * a renderer failure is a FAIL */
    cpdr_glctx *ctx = NULL;
    cpd_status pst = cpdr_glctx_create(CPDR_GLCTX_OSMESA, W, H, &ctx);
    if (pst.code) {
        printf("skip: no OSMesa context on this machine: %s\n", pst.msg);
        return 77;
    }
    char made_by[400] = "", want_mesa[128] = "", have_mesa[128] = "";
    CHECK(read_golden_renderer(made_by, sizeof made_by), "golden/RENDERER.txt is missing");
    mesa_version(made_by, want_mesa, sizeof want_mesa);
    int exact = 1;
    const golden_case cases[] = {
        { "cold_at_magnet", 1, 0 }, { "hot_at_bottom", 1, 0 }, { "split", 0, 0 },
        { "split_cutaway", 0, 1 },  { "split_xz", 0, 2 },
    };
    const int regen = getenv("CURIEPEND_REGEN_GOLDEN") && strcmp(getenv("CURIEPEND_REGEN_GOLDEN"), "1") == 0;
    mkdir_p(CPD_TEST_TMP);
    static uint8_t frame[W * H * 4], diff[W * H * 4];
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        /* no MSAA: the program's frames (src/app/preflight.c), anti-aliased by coverage */
        const cpdr_options o = { W,    H, 0,    cases[c].layout, cases[c].cutaway, CPDIO_FONT_DEFAULT,
                                 NULL, 0, { 0 }, 0 };
        cpdr_renderer *r = NULL;
        cpd_status st = cpdr_create(&o, ctx, &r);
        CHECK(st.code == CPD_OK, "%s: cpdr_create after a successful probe: %s", cases[c].name, st.msg);
        if (st.code)
            continue;
        if (c == 0) {
            mesa_version(cpdr_info(r), have_mesa, sizeof have_mesa);
            exact = strcmp(want_mesa, have_mesa) == 0;
            printf("renderer: %s\ngoldens made by: %s\ncomparison: %s\n", cpdr_info(r), made_by,
                   exact ? "exact (same Mesa)" : "--tolerant (another Mesa)");
            if (regen) {
                char dir[512], path[600];
                snprintf(dir, sizeof dir, "%s/golden", CPD_TEST_TMP);
                mkdir_p(dir);
                snprintf(path, sizeof path, "%s/RENDERER.txt", dir);
                FILE *f = fopen(path, "w");
                CHECK(f && fprintf(f, "%s\n", cpdr_info(r)) > 0 && fclose(f) == 0, "writing %s", path);
            }
        }
        cpd_scene s;
        st = build_case(c < 2 ? (int)c : 2, &s);
        CHECK(st.code == CPD_OK, "%s: scene: %s", cases[c].name, st.msg);
        st = cpdr_draw(r, &s, frame);
        CHECK(st.code == CPD_OK, "%s: draw: %s", cases[c].name, st.msg);
        cpd_scene_destroy(&s);
        cpdr_destroy(r);
        if (st.code)
            continue;

        char golden[512], actual[512], diffp[512];
        snprintf(golden, sizeof golden, "%s/golden/%s.png", CPD_TEST_DATA, cases[c].name);
        snprintf(actual, sizeof actual, "%s/%s.png", CPD_TEST_TMP, cases[c].name);
        snprintf(diffp, sizeof diffp, "%s/%s_diff.png", CPD_TEST_TMP, cases[c].name);
        if (regen) {
            char fresh[600];
            snprintf(fresh, sizeof fresh, "%s/golden/%s.png", CPD_TEST_TMP, cases[c].name);
            const cpdio_png_opts po = { 9, 2 };
            st = cpdio_png_write(fresh, frame, W, H, &po);
            CHECK(st.code == CPD_OK, "%s: writing the new golden: %s", cases[c].name, st.msg);
            printf("%s: new golden %s\n", cases[c].name, fresh);
            continue;
        }
        /* the comparison `curiepend diff` makes (src/io/image_diff.c): exact on the
         * goldens' Mesa, `curiepend diff --tolerant` elsewhere */
        const cpdio_diff_opts dopt = exact ? (cpdio_diff_opts){ .channel_tol = 0 }
                                           : (cpdio_diff_opts){ .channel_tol = CPDIO_DIFF_TOLERANT_CHANNEL,
                                                                .max_frac = CPDIO_DIFF_TOLERANT_FRACTION };
        char cand[600];
        snprintf(cand, sizeof cand, "%s/candidate", CPD_TEST_TMP);
        mkdir_p(cand);
        snprintf(cand, sizeof cand, "%s/candidate/%s.png", CPD_TEST_TMP, cases[c].name);
        st = cpdio_png_write(cand, frame, W, H, NULL);
        CHECK(st.code == CPD_OK, "%s: writing %s: %s", cases[c].name, cand, st.msg);
        cpdio_diff_result res;
        st = cpdio_diff_with_png(golden, frame, W, H, &dopt, &res, diff);
        CHECK(st.code == CPD_OK,
              "%s: %s (regenerate with CURIEPEND_REGEN_GOLDEN=1, see the top of this file)", cases[c].name,
              st.msg);
        if (st.code)
            continue;
        printf("%s: %ld of %ld pixels differ, max channel diff %d, PSNR %.1f dB\n", cases[c].name,
               res.differing, res.total, res.max_channel_diff, res.psnr_db);
        CHECK(res.match, "%s: frame differs from %s (frame: %s, diff: %s)", cases[c].name, golden, actual,
              diffp);
        if (!res.match) {
            cpdio_png_write(actual, frame, W, H, NULL);
            cpdio_png_write(diffp, diff, W, H, NULL);
        }
    }
    if (regen)
        printf("look at them, then: cp %s/golden/*.png %s/golden/RENDERER.txt %s/golden/\n", CPD_TEST_TMP,
               CPD_TEST_TMP, CPD_TEST_DATA);
    else
        diff_folder(exact, (int)(sizeof cases / sizeof cases[0]));
    cpdr_glctx_destroy(ctx);
    return check_exit("test_render_golden");
}
