/* GL-free parts of the renderer (run with or without OSMesa): the colour-map tables
 * and the value -> entry rule, the synthetic uniform scene (its magnet gap against a
 * brute-force distance), and the frame layout / camera (the whole swing range, the
 * magnet and the pivot stay in view; text sizes). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "colormap.h"
#include "curiepend/render.h"
#include "curiepend/scene.h"
#include "scene_fixture.h"
#include "render_view.h"

#define PI_D 3.14159265358979323846

static double srgb_to_linear(double c)
{
    return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4);
}

static void test_tables(void)
{
    const float(*inf)[3] = cpdr_colormap_table(CPD_CMAP_INFERNO);
    const float(*vir)[3] = cpdr_colormap_table(CPD_CMAP_VIRIDIS);
    CHECK(inf && vir && inf != vir, "tables exist");
    /* matplotlib's published end points and viridis(0.5) = #21918c */
    const float want[5][3] = { { 0.001462f, 0.000466f, 0.013866f },
                               { 0.988362f, 0.998364f, 0.644924f },
                               { 0.267004f, 0.004874f, 0.329415f },
                               { 0.993248f, 0.906157f, 0.143936f },
                               { 0.127568f, 0.566949f, 0.550556f } };
    const float *got[5] = { inf[0], inf[255], vir[0], vir[255], vir[128] };
    for (int i = 0; i < 5; i++)
        for (int c = 0; c < 3; c++)
            CHECK_NEAR(got[i][c], want[i][c], 0.0, "published entry");
    uint8_t rgb[3];
    cpdr_colormap_rgb8(CPD_CMAP_VIRIDIS, 128, rgb);
    CHECK(rgb[0] == 0x21 && rgb[1] == 0x91 && rgb[2] == 0x8c, "viridis 128 = #%02x%02x%02x, want #21918c",
          rgb[0], rgb[1], rgb[2]);
    cpdr_colormap_rgb8(CPD_CMAP_INFERNO, 999, rgb);
    CHECK(rgb[0] == 252 && rgb[1] == 255 && rgb[2] == 164, "index clamped to 255: (%d,%d,%d)", rgb[0], rgb[1],
          rgb[2]);
    cpdr_colormap_rgb8(CPD_CMAP_INFERNO, -5, rgb);
    CHECK(rgb[0] == 0 && rgb[1] == 0 && rgb[2] == 4, "index clamped to 0: (%d,%d,%d)", rgb[0], rgb[1],
          rgb[2]);

    /* a copying slip shows as a kink: second differences of a smooth map stay small,
     * and both maps rise monotonically in luminance (their design property) */
    for (int m = 0; m < 2; m++) {
        const float(*t)[3] = m ? vir : inf;
        double worst = 0.0;
        int mono_bad = 0;
        double prev_lum = -1.0;
        for (int i = 0; i < 256; i++) {
            if (i > 0 && i < 255)
                for (int c = 0; c < 3; c++)
                    worst = fmax(worst, fabs(t[i + 1][c] - 2.0 * t[i][c] + t[i - 1][c]));
            const double lum = 0.2126 * srgb_to_linear(t[i][0]) + 0.7152 * srgb_to_linear(t[i][1]) +
                               0.0722 * srgb_to_linear(t[i][2]);
            if (lum <= prev_lum)
                mono_bad++;
            prev_lum = lum;
        }
        printf("%s: max |second difference| %.2e, luminance decreases at %d entries\n", cpdr_colormap_name(m),
               worst, mono_bad);
        CHECK(worst < 2e-3, "%s: a kink of %.3g in the table (copying error?)", cpdr_colormap_name(m), worst);
        CHECK(mono_bad == 0, "%s: luminance not increasing at %d entries", cpdr_colormap_name(m), mono_bad);
    }

    uint8_t tex[256 * 4];
    cpdr_colormap_rgba8_table(CPD_CMAP_VIRIDIS, tex);
    CHECK(tex[4 * 128] == 0x21 && tex[4 * 128 + 3] == 255 && tex[4 * 255 + 3] == 255, "rgba texture table");
}

static void test_index(void)
{
    CHECK(cpdr_colormap_index(20.0f, 20.0f, 380.0f) == 0, "lo -> 0");
    CHECK(cpdr_colormap_index(380.0f, 20.0f, 380.0f) == 255, "hi -> 255");
    CHECK(cpdr_colormap_index(-100.0f, 20.0f, 380.0f) == 0, "below -> 0");
    CHECK(cpdr_colormap_index(1e9f, 20.0f, 380.0f) == 255, "above -> 255");
    CHECK(cpdr_colormap_index(NAN, 20.0f, 380.0f) == 0, "NaN -> 0");
    CHECK(cpdr_colormap_index(5.0f, 5.0f, 5.0f) == 0, "empty range -> 0");
    /* nearest entry: u * 255 = 100.4 -> 100, 100.6 -> 101 */
    CHECK(cpdr_colormap_index(100.4f, 0.0f, 255.0f) == 100, "100.4 -> 100");
    CHECK(cpdr_colormap_index(100.6f, 0.0f, 255.0f) == 101, "100.6 -> 101");
    int prev = 0, mono = 1;
    for (int i = 0; i <= 10000; i++) {
        const int k = cpdr_colormap_index(20.0f + 360.0f * i / 10000.0f, 20.0f, 380.0f);
        if (k < prev)
            mono = 0;
        prev = k;
    }
    CHECK(mono && prev == 255, "index is monotone and reaches 255");
}

/* brute force: the smallest distance from point p to the box surface, sampled on a grid */
static double brute_box_distance(const double p[3], const double c[3], const double h[3])
{
    const int n = 400;
    double best = INFINITY;
    for (int face = 0; face < 6; face++) {
        const int ax = face / 2, u = (ax + 1) % 3, v = (ax + 2) % 3;
        for (int i = 0; i <= n; i++)
            for (int j = 0; j <= n; j++) {
                double q[3];
                q[ax] = c[ax] + (face % 2 ? h[ax] : -h[ax]);
                q[u] = c[u] - h[u] + 2.0 * h[u] * i / n;
                q[v] = c[v] - h[v] + 2.0 * h[v] * j / n;
                const double d = sqrt((q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]) +
                                      (q[2] - p[2]) * (q[2] - p[2]));
                if (d < best)
                    best = d;
            }
    }
    return best;
}

static void test_scene(void)
{
    cpd_scene s;
    memset(&s, 0, sizeof s);
    cpd_scene_destroy(&s); /* safe on a zeroed scene */
    CHECK(cpd_test_scene_uniform(1, 9, 16, 0.0, 25.0f, 0.0f, &s).code == CPD_ERR_INPUT, "nr = 1 refused");
    const double theta = 0.4;
    cpd_status st = cpd_test_scene_uniform(5, 9, 16, theta, 123.0f, 4.0e5f, &s);
    CHECK(st.code == CPD_OK, "make_uniform: %s", st.msg);
    if (st.code)
        return;
    CHECK_NEAR(s.L_m, 0.115, 1e-15, "L");
    CHECK_NEAR(s.bob_radius_m, 0.015, 1e-15, "R");
    CHECK_NEAR(s.bob_center_m[0], 0.115 * sin(theta), 1e-15, "bob x");
    CHECK_NEAR(s.bob_center_m[1], -0.115 * cos(theta), 1e-15, "bob y");
    /* magnet centre on the 30 deg ray, 1 cm from the bob surface at theta = 30 deg */
    const double am = 30.0 * PI_D / 180.0, d = hypot(s.magnet_center_m[0], s.magnet_center_m[1]);
    CHECK_NEAR(atan2(s.magnet_center_m[0], -s.magnet_center_m[1]), am, 1e-12, "magnet on the 30 deg ray");
    const double bob30[3] = { 0.115 * sin(am), -0.115 * cos(am), 0.0 };
    const double gap = brute_box_distance(bob30, s.magnet_center_m, s.magnet_half_m) - s.bob_radius_m;
    printf("magnet centre at %.6f m along the ray, (%.6f, %.6f); brute-force gap %.6f m\n", d,
           s.magnet_center_m[0], s.magnet_center_m[1], gap);
    CHECK_NEAR(gap, 0.01, 2e-5, "gap at theta_m (brute force, 400x400 samples per face)");
    int all = 1;
    for (int i = 0; i < s.ngamma * s.nphi; i++)
        all &= s.surface_T_C[i] == 123.0f && s.surface_M_A_m[i] == 4.0e5f;
    for (int i = 0; i < s.nr * s.nphi; i++)
        all &= s.slice_T_C[i] == 123.0f && s.slice_M_A_m[i] == 4.0e5f;
    CHECK(all, "uniform fields");
    CHECK(s.T_range_C[1] > s.T_range_C[0] && s.M_range_A_m[1] > s.M_range_A_m[0], "ranges");
    CHECK(s.magnet_on && s.magnet_dir[1] == 1.0 && s.heater_present, "magnet +y, heater");
    cpd_scene_destroy(&s);
    CHECK(s.surface_T_C == NULL && s.nhist == 0, "destroy zeroes the scene");
}

/* every pixel the camera maps these world points to lies in the view's scene area */
static void test_layout(void)
{
    int hud, label;
    cpdr_font_sizes(1280, 720, &hud, &label);
    printf("fonts: 1280x720 HUD %d px, labels %d px; ", hud, label);
    CHECK(hud >= 22 && hud <= 26, "HUD size at 720p: %d px", hud);
    cpdr_font_sizes(320, 180, &hud, &label);
    printf("320x180 HUD %d px, labels %d px\n", hud, label);
    CHECK(hud >= 9 && label >= 8, "text at 180p: %d / %d px", hud, label);

    const int sizes[3][2] = { { 1280, 720 }, { 640, 360 }, { 320, 180 } };
    for (int z = 0; z < 3; z++)
        for (int layout = 0; layout <= 2; layout++) {
            const int Wd = sizes[z][0], Hd = sizes[z][1];
            cpd_scene s0, s1;
            cpd_test_scene_uniform(3, 5, 8, 0.0, 25.0f, 0.0f, &s0);
            cpd_test_scene_uniform(3, 5, 8, 1.2, 25.0f, 0.0f, &s1);
            cpdr_frame_layout a, b;
            cpd_status st = cpdr_layout_compute(Wd, Hd, layout, &s0, &a);
            CHECK(st.code == CPD_OK, "%dx%d layout %d: %s", Wd, Hd, layout, st.msg);
            cpdr_layout_compute(Wd, Hd, layout, &s1, &b);
            CHECK(memcmp(&a, &b, sizeof a) == 0, "%dx%d layout %d: the camera moves with theta", Wd, Hd,
                  layout);
            CHECK(a.nviews == (layout == 0 ? 2 : 1), "views");
            for (int i = 0; i < a.nviews; i++) {
                const cpdr_view *v = &a.view[i];
                const double x0 = v->x, x1 = v->cbar_x, y0 = v->y, y1 = v->y + v->h;
                int bad = 0;
                for (int k = 0; k <= 60; k++) {
                    const double th =
                        (CPDR_SWING_MIN_DEG + (CPDR_SWING_MAX_DEG - CPDR_SWING_MIN_DEG) * k / 60.0) * PI_D /
                        180.0;
                    for (int q = 0; q < 4; q++) {
                        const double ang = q * PI_D / 2.0;
                        double p[2];
                        cpdr_world_to_px(v, s0.L_m * sin(th) + s0.bob_radius_m * cos(ang),
                                         -s0.L_m * cos(th) + s0.bob_radius_m * sin(ang), p);
                        bad += p[0] < x0 || p[0] > x1 || p[1] < y0 || p[1] > y1;
                    }
                }
                for (int k = 0; k < 4; k++) {
                    double c[2], p[2];
                    cpdr_magnet_corner(&s0, k, 0.0, c);
                    cpdr_world_to_px(v, c[0], c[1], p);
                    bad += p[0] < x0 || p[0] > x1 || p[1] < y0 || p[1] > y1;
                }
                CHECK(bad == 0, "%dx%d layout %d view %d: %d swing/magnet points outside the scene area", Wd,
                      Hd, layout, i, bad);
                CHECK(y1 <= a.chart_y && y0 >= a.hud_h_px, "view overlaps the HUD or the chart");
                CHECK(v->cbar_x + v->cbar_w <= v->x + v->w && v->cbar_h > 0, "colour bar inside its view");
                if (layout == 0)
                    CHECK(v->field == (i == 0 ? CPDR_FIELD_TEMPERATURE : CPDR_FIELD_MAGNETIZATION),
                          "split fields");
            }
            CHECK(a.chart_x > 0 && a.chart_x + a.chart_w < Wd && a.chart_y + a.chart_h < Hd && a.chart_h >= 4,
                  "chart inside");
            cpd_scene_destroy(&s0);
            cpd_scene_destroy(&s1);
        }
}

/* cpdr_check (GL-free, before a run's first byte): the field grids must fit the
 * renderer's textures (nphi; with a cutaway nr * ngamma), and the cutaway and the
 * isotherm options are checked */
static void test_check_grid(void)
{
    cpd_scene g;
    cpd_status st = cpd_test_scene_uniform(4, 5, 8, 0.2, 300.0f, 1e5f, &g);
    CHECK(st.code == CPD_OK, "scene: %s", st.msg);
    if (st.code)
        return;
    cpdr_options o = { 640, 360, 4, 0, 2, CPDIO_FONT_DEFAULT, NULL, 0, { 0 } };
    st = cpdr_check(&o, &g);
    CHECK(st.code == CPD_OK, "small grid, xz: %s", st.msg);
    g.nr = 200, g.ngamma = 100; /* 20000 rows */
    st = cpdr_check(&o, &g);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "output.cutaway = xz") && strstr(st.msg, "20000"),
          "nr * ngamma = 20000 with a cutaway: %s", st.msg);
    o.cutaway = 0;
    st = cpdr_check(&o, &g);
    CHECK(st.code == CPD_OK, "the same grid without a cutaway: %s", st.msg);
    g.nphi = CPDR_FIELD_TEX_MAX + 1;
    st = cpdr_check(&o, &g);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "mesh.nphi"), "nphi too large: %s", st.msg);
    g.nphi = 8;
    o.cutaway = 4;
    st = cpdr_check(&o, &g);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "cutaway"), "cutaway 4: %s", st.msg);
    o.cutaway = 1;
    o.n_isotherms = CPD_ISOTHERMS_MAX + 1;
    st = cpdr_check(&o, &g);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "isotherms"), "9 isotherms: %s", st.msg);
    o.n_isotherms = 1;
    o.isotherms_C[0] = NAN;
    st = cpdr_check(&o, &g);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "isotherm 1"), "a NaN isotherm: %s", st.msg);
    cpd_scene_destroy(&g);
}

int main(void)
{
    test_tables();
    test_index();
    test_scene();
    test_layout();
    test_check_grid();
    return check_exit("test_render_layout");
}
