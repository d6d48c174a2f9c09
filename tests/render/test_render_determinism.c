/* Determinism of frames: the same scene gives byte-identical pixels
 *  - twice in one renderer, and in a second renderer of the same process;
 *  - in child processes with LP_NUM_THREADS = 1 and 4 (llvmpipe reads it when the
 *    context is created, hence a fresh process each);
 *  - with the EGL surfaceless backend instead of OSMesa (that check is skipped with a
 *    message when EGL cannot give a context on this machine).
 * The child mode is this executable run as `test_render_determinism --child BACKEND OUT`. */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "check.h"
#include "curiepend/render.h"
#include "curiepend/scene.h"
#include "scene_fixture.h"

#define W 640
#define H 360
#define NPIX ((size_t)W * H * 4)
#define PI_D 3.14159265358979323846
#define EXIT_NO_CONTEXT 3

/* a scene that exercises every part: non-uniform fields, history, heater on */
static cpd_status demo_scene(cpd_scene *s)
{
    cpd_status st = cpd_test_scene_uniform(8, 17, 32, 27.0 * PI_D / 180.0, 0.0f, 0.0f, s);
    if (st.code)
        return st;
    for (int j = 0; j < s->ngamma; j++)
        for (int k = 0; k < s->nphi; k++) {
            const double gamma = PI_D * j / (s->ngamma - 1), phi = 2.0 * PI_D * k / s->nphi;
            const double w = (j == 0 || j == s->ngamma - 1) ? 0.5 : 0.5 + 0.5 * sin(phi + 0.3) * sin(gamma);
            s->surface_T_C[j * s->nphi + k] = (float)(200.0 + 170.0 * w);
            s->surface_M_A_m[j * s->nphi + k] = (float)(4.5e5 * (1.0 - w));
        }
    s->t_s = 4.25;
    s->omega_rad_s = 2.5;
    s->T_min_C = 200.0;
    s->T_max_C = 370.0;
    s->nhist = s->hist_cap = 3000;
    s->hist_t_s = malloc(3000 * sizeof(float));
    s->hist_theta_deg = malloc(3000 * sizeof(float));
    if (!s->hist_t_s || !s->hist_theta_deg)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory");
    for (int i = 0; i < 3000; i++) {
        const double t = 4.25 * i / 2999.0;
        s->hist_t_s[i] = (float)t;
        s->hist_theta_deg[i] = (float)(30.0 + 40.0 * cos(3.1 * t) * exp(-0.2 * t));
    }
    cpd_test_scene_theta_range(s);
    return cpd_ok();
}

/* *no_ctx = 1 when the context itself could not be made (the probe); any later
 * failure is the renderer's */
static cpd_status render_demo(cpdr_glctx_kind kind, uint8_t *rgba, char *info, size_t ninfo, int *no_ctx)
{
    const cpdr_options o = { W, H, 0, 0, 0, CPDIO_FONT_DEFAULT, NULL, 0, { 0 }, 0 }; /* as the program */
    cpdr_glctx *ctx = NULL;
    cpdr_renderer *r = NULL;
    *no_ctx = 0;
    cpd_status st = cpdr_glctx_create(kind, W, H, &ctx);
    if (st.code) {
        *no_ctx = 1;
        return st;
    }
    st = cpdr_create(&o, ctx, &r);
    if (st.code) {
        cpdr_glctx_destroy(ctx);
        return st;
    }
    if (info)
        snprintf(info, ninfo, "%s", cpdr_info(r));
    cpd_scene s;
    st = demo_scene(&s);
    if (!st.code)
        st = cpdr_draw(r, &s, rgba);
    cpd_scene_destroy(&s);
    cpdr_destroy(r);
    cpdr_glctx_destroy(ctx);
    return st;
}

static int child_main(const char *backend, const char *out)
{
    static uint8_t rgba[NPIX];
    char info[400] = "";
    int no_ctx = 0;
    cpd_status st = render_demo(strcmp(backend, "egl") == 0 ? CPDR_GLCTX_EGL : CPDR_GLCTX_OSMESA, rgba, info,
                                sizeof info, &no_ctx);
    if (st.code) {
        fprintf(stderr, "child (%s): %s\n", backend, st.msg);
        return no_ctx ? EXIT_NO_CONTEXT : 1;
    }
    printf("child: %s, LP_NUM_THREADS=%s\n", info,
           getenv("LP_NUM_THREADS") ? getenv("LP_NUM_THREADS") : "(unset)");
    FILE *f = fopen(out, "wb");
    if (!f || fwrite(rgba, 1, NPIX, f) != NPIX || fclose(f) != 0) {
        fprintf(stderr, "child: cannot write %s\n", out);
        return 1;
    }
    return 0;
}

/* run this executable as a child with LP_NUM_THREADS set; returns its exit status */
static int run_child(const char *self, const char *backend, const char *threads, const char *out)
{
    fflush(stdout);
    const pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        if (threads)
            setenv("LP_NUM_THREADS", threads, 1);
        else
            unsetenv("LP_NUM_THREADS");
        char *const argv[] = { (char *)self, "--child", (char *)backend, (char *)out, NULL };
        execv(self, argv);
        _exit(127);
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR)
            return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

static int read_frame(const char *path, uint8_t *rgba)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    const size_t n = fread(rgba, 1, NPIX, f);
    fclose(f);
    return n == NPIX;
}

static long count_diff(const uint8_t *a, const uint8_t *b)
{
    long n = 0;
    for (size_t i = 0; i < NPIX; i += 4)
        n += memcmp(a + i, b + i, 4) != 0;
    return n;
}

int main(int argc, char **argv)
{
    if (argc == 4 && strcmp(argv[1], "--child") == 0)
        return child_main(argv[2], argv[3]);
    if (!cpdr_available()) {
        printf("skip: this curiepend was built without OSMesa\n");
        return 77;
    }
    static uint8_t a[NPIX], b[NPIX], c[NPIX];
    char info[400] = "";
    int no_ctx = 0;
    cpd_status st = render_demo(CPDR_GLCTX_OSMESA, a, info, sizeof info, &no_ctx);
    if (st.code && no_ctx) {
        printf("skip: no OSMesa context on this machine: %s\n", st.msg);
        return 77;
    }
    CHECK(st.code == CPD_OK, "rendering after a successful context probe: %s", st.msg);
    if (st.code)
        return check_exit("test_render_determinism");
    printf("renderer: %s\n", info);

    /* same process: a second renderer, and the same renderer twice */
    st = render_demo(CPDR_GLCTX_OSMESA, b, NULL, 0, &no_ctx);
    CHECK(st.code == CPD_OK && count_diff(a, b) == 0,
          "second renderer in one process: %ld pixels differ (%s)", count_diff(a, b), st.msg);
    {
        const cpdr_options o = { W, H, 0, 0, 0, CPDIO_FONT_DEFAULT, NULL, 0, { 0 }, 0 }; /* as the program */
        cpdr_renderer *r = NULL;
        cpdr_glctx *ctx = NULL;
        cpd_scene s;
        st = cpdr_glctx_create(CPDR_GLCTX_OSMESA, W, H, &ctx);
        if (!st.code)
            st = cpdr_create(&o, ctx, &r);
        CHECK(st.code == CPD_OK, "renderer for the draw-twice check: %s", st.msg);
        if (!st.code)
            st = demo_scene(&s);
        if (!st.code) {
            cpd_status s1 = cpdr_draw(r, &s, b), s2 = cpdr_draw(r, &s, c);
            CHECK(s1.code == CPD_OK && s2.code == CPD_OK && count_diff(b, c) == 0 && count_diff(a, c) == 0,
                  "one renderer drawing twice: %ld / %ld pixels differ", count_diff(b, c), count_diff(a, c));
            cpd_scene_destroy(&s);
        }
        cpdr_destroy(r);
        cpdr_glctx_destroy(ctx);
    }

    /* child processes with different llvmpipe thread counts */
    const char *self = argv[0];
    mkdir(CPD_TEST_TMP, 0755);
    char p1[512], p4[512], pe[512];
    snprintf(p1, sizeof p1, "%s/osmesa_t1.rgba", CPD_TEST_TMP);
    snprintf(p4, sizeof p4, "%s/osmesa_t4.rgba", CPD_TEST_TMP);
    snprintf(pe, sizeof pe, "%s/egl.rgba", CPD_TEST_TMP);
    const int e1 = run_child(self, "osmesa", "1", p1), e4 = run_child(self, "osmesa", "4", p4);
    CHECK(e1 == 0 && e4 == 0, "children exited with %d (LP_NUM_THREADS=1) and %d (=4)", e1, e4);
    if (e1 == 0 && e4 == 0) {
        CHECK(read_frame(p1, b) && read_frame(p4, c), "cannot read the children's frames");
        const long d14 = count_diff(b, c), d1a = count_diff(a, b);
        printf("LP_NUM_THREADS 1 vs 4: %ld differing pixels; 1 vs this process: %ld\n", d14, d1a);
        CHECK(d14 == 0, "LP_NUM_THREADS=1 and =4 give different frames (%ld pixels)", d14);
        CHECK(d1a == 0, "child and parent frames differ (%ld pixels)", d1a);
    }

    /* EGL surfaceless must give the same pixels as OSMesa */
    const int ee = run_child(self, "egl", "2", pe);
    if (ee == EXIT_NO_CONTEXT) {
        printf("note: EGL check skipped: EGL surfaceless gave no context on this machine (see the child's "
               "message)\n");
    } else {
        CHECK(ee == 0, "EGL child exited with %d", ee);
        if (ee == 0) {
            CHECK(read_frame(pe, b), "cannot read the EGL frame");
            const long de = count_diff(a, b);
            printf("EGL vs OSMesa: %ld differing pixels\n", de);
            CHECK(de == 0, "EGL and OSMesa frames differ in %ld pixels", de);
        }
    }
    return check_exit("test_render_determinism");
}
