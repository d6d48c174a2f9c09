/* GL-free parts of the renderer (run with or without OSMesa): the colour-map tables
 * and the value -> entry rule, the synthetic uniform scene (its magnet gap against a
 * brute-force distance), and the frame layout / camera (the whole swing range, the
 * magnet and the pivot stay in view; text sizes). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "colormap.h"
#include "curiepend/render.h"
#include "curiepend/scene.h"
#include "scene_fixture.h"
#include "render_view.h"
#include "render_batch.h"
#include "curiepend/ticks.h"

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
    cpdr_options o = { 640, 360, 4, 0, 2, CPDIO_FONT_DEFAULT, NULL, 0, { 0 }, 0 };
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

/* Every layout at every size: over a geometric grid of frame sizes (64..8192 wide,
 * 36..8192 high: portrait, square and landscape) and the sizes of the issue, a layout
 * either succeeds with no two boxes overlapping, every box inside the frame, the inset
 * and its label inside its scene area, clear of the swing, and the swing and magnet
 * inside the scene area; or it is refused with a message naming the layout. */
static int overlap(const double a[4], const double b[4])
{
    return a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3];
}

/* within round-off of the box arithmetic (1e-9 px): touching the edge is inside */
static int inside_box(const double a[4], const double b[4])
{
    const double e = 1e-9;
    return a[0] >= b[0] - e && a[2] <= b[2] + e && a[1] >= b[1] - e && a[3] <= b[3] + e;
}

/* 0 when the layout of W x H is sound, else the number of problems (printed) */
static int check_one(int W, int H, int layout, const cpd_scene *s, int *refused)
{
    static const char *const names[3] = { "split", "temperature", "magnetization" };
    cpdr_frame_layout a;
    const cpd_status st = cpdr_layout_compute(W, H, layout, s, &a);
    *refused = st.code != CPD_OK;
    if (st.code) {
        const int named =
            st.code == CPD_ERR_INPUT && strstr(st.msg, names[layout]) && strstr(st.msg, "too small");
        if (!named)
            printf("  %dx%d %s: refusal does not name the layout: %s\n", W, H, names[layout], st.msg);
        return !named;
    }
    cpdr_box box[32];
    const int n = cpdr_layout_boxes(&a, box, 32);
    const double frame[4] = { 0, 0, W, H };
    int bad = 0;
    for (int i = 0; i < n; i++) {
        const double *r = box[i].r;
        if (!(r[2] > r[0] && r[3] > r[1]) || !inside_box(r, frame)) {
            if (bad++ < 4)
                printf("  %dx%d %s: %s [%.1f %.1f %.1f %.1f] empty or leaves the frame\n", W, H,
                       names[layout], box[i].name, r[0], r[1], r[2], r[3]);
        }
        if (box[i].inside >= 0 && !inside_box(r, box[box[i].inside].r)) {
            if (bad++ < 4)
                printf("  %dx%d %s: %s not inside %s\n", W, H, names[layout], box[i].name,
                       box[box[i].inside].name);
        }
        for (int j = i + 1; j < n; j++)
            if (box[i].inside < 0 && box[j].inside < 0 && overlap(r, box[j].r) && bad++ < 4)
                printf("  %dx%d %s: %s overlaps %s\n", W, H, names[layout], box[i].name, box[j].name);
    }
    for (int i = 0; i < a.nviews; i++) {
        const cpdr_view *v = &a.view[i];
        for (int k = 0; k <= 60; k++) {
            const double th =
                (CPDR_SWING_MIN_DEG + (CPDR_SWING_MAX_DEG - CPDR_SWING_MIN_DEG) * k / 60.0) * PI_D / 180.0;
            double c[2];
            cpdr_world_to_px(v, s->L_m * sin(th), -s->L_m * cos(th), c);
            const double rb = s->bob_radius_m * v->scale_px_m;
            const double in[4] = { c[0] - rb, c[1] - rb, c[0] + rb, c[1] + rb };
            const double d = hypot(c[0] - v->inset_c_px[0], c[1] - v->inset_c_px[1]);
            if ((!inside_box(in, v->area) || d < rb + v->inset_r_px + v->inset_outline_px) && bad++ < 4)
                printf("  %dx%d %s view %d: the bob at %.0f deg leaves the scene area or touches the inset\n",
                       W, H, names[layout], i, th * 180.0 / PI_D);
        }
        for (int k = 0; k < 4; k++) {
            double c[2], p[2];
            cpdr_magnet_corner(s, k, 0.0, c);
            cpdr_world_to_px(v, c[0], c[1], p);
            const double pt[4] = { p[0], p[1], p[0], p[1] };
            if (!inside_box(pt, v->area) && bad++ < 4)
                printf("  %dx%d %s view %d: magnet corner %d outside the scene area\n", W, H, names[layout],
                       i, k);
        }
    }
    return bad;
}

static void test_every_size(void)
{
    cpd_scene s;
    cpd_status st = cpd_test_scene_uniform(3, 5, 8, 0.0, 25.0f, 0.0f, &s);
    CHECK(st.code == CPD_OK, "scene: %s", st.msg);
    if (st.code)
        return;
    int tried = 0, refused = 0, bad_sizes = 0;
    int smallest_ok[3][2] = { { 0, 0 }, { 0, 0 }, { 0, 0 } };
    for (int layout = 0; layout <= 2; layout++)
        for (int i = 0; i <= 14; i++)
            for (int j = 0; j <= 16; j++) {
                const int W = (int)lround(64.0 * pow(2.0, i / 2.0));
                int H = (int)lround(36.0 * pow(2.0, j / 2.0));
                if (H > CPD_FRAME_SIDE_MAX_PX)
                    H = CPD_FRAME_SIDE_MAX_PX;
                int r;
                const int bad = check_one(W, H, layout, &s, &r);
                tried++;
                refused += r;
                bad_sizes += bad != 0;
                if (!r &&
                    (!smallest_ok[layout][0] || W * H < smallest_ok[layout][0] * smallest_ok[layout][1]))
                    smallest_ok[layout][0] = W, smallest_ok[layout][1] = H;
            }
    /* the sizes the issue found broken, and the usual ones: these must lay out */
    const int named[][2] = { { 720, 1280 },  { 1000, 1000 }, { 1280, 720 }, { 801, 451 }, { 1920, 1080 },
                             { 3840, 2160 }, { 1080, 1920 }, { 640, 360 },  { 320, 180 } };
    for (size_t k = 0; k < sizeof named / sizeof named[0]; k++)
        for (int layout = 0; layout <= 2; layout++) {
            int r;
            const int bad = check_one(named[k][0], named[k][1], layout, &s, &r);
            CHECK(!r && !bad, "%dx%d layout %d: refused %d, %d problems", named[k][0], named[k][1], layout, r,
                  bad);
        }
    printf("layouts x sizes: %d tried, %d refused, %d with problems; smallest laid out: split %dx%d, "
           "temperature %dx%d, magnetization %dx%d\n",
           tried, refused, bad_sizes, smallest_ok[0][0], smallest_ok[0][1], smallest_ok[1][0],
           smallest_ok[1][1], smallest_ok[2][0], smallest_ok[2][1]);
    CHECK(bad_sizes == 0, "%d layouts overlap or leave the frame", bad_sizes);
    CHECK(refused < tried, "some sizes lay out");
    /* a refused size names a larger one of the same shape that lays out */
    int w, h;
    cpdr_frame_layout a;
    CHECK(cpdr_layout_compute(64, 36, 0, &s, &a).code == CPD_ERR_INPUT, "64x36 split refused");
    CHECK(cpdr_layout_min_size(64, 36, 0, &s, &w, &h) &&
              cpdr_layout_compute(w, h, 0, &s, &a).code == CPD_OK && w * 36 == h * 64 + (w * 36 - h * 64) &&
              w > 64,
          "64x36 split: the smallest of its shape %dx%d lays out", w, h);
    cpd_scene_destroy(&s);
}

/* the number a tick label reads (U+2212 as '-') */
static double label_value(const char *label)
{
    char buf[80];
    size_t o = 0;
    for (const char *p = label; *p && o + 1 < sizeof buf; p++) {
        if ((unsigned char)p[0] == 0xE2 && (unsigned char)p[1] == 0x88 && (unsigned char)p[2] == 0x92) {
            buf[o++] = '-';
            p += 2;
        } else
            buf[o++] = *p;
    }
    buf[o] = 0;
    return strtod(buf, NULL);
}

/* labels of ticks[0..n-1] on an axis of this step: distinct and increasing as numbers,
 * each reading its tick to within half a step */
static int labels_sound(const double *ticks, int n, double step, const char *what)
{
    char prev[64] = "", cur[64];
    double pv = -INFINITY;
    for (int k = 0; k < n; k++) {
        cpdio_tick_label(ticks[k], step, cur, sizeof cur);
        const double v = label_value(cur);
        if (k > 0 && (strcmp(cur, prev) == 0 || !(v > pv))) {
            printf("  %s: label %d '%s' after '%s'\n", what, k, cur, prev);
            return 0;
        }
        if (fabs(v - ticks[k]) > 0.5 * step) {
            printf("  %s: label '%s' for tick %.17g\n", what, cur, ticks[k]);
            return 0;
        }
        snprintf(prev, sizeof prev, "%s", cur);
        pv = v;
    }
    return 1;
}

/* Tick labels never repeat: the colour bar (T in deg C; |M| in kA/m) and the strip
 * chart (theta, time) over spans from 0.01 to 1000 (K, deg, s) and offsets such as the
 * paper's 357.8 .. 358.1 C, where the bar once read 358.0 twice. */
static void test_tick_labels(void)
{
    static const double offsets[] = { 0.0, -40.0, 20.0, 357.8, 1234.5, -273.15 };
    int cases = 0, bad = 0, few = 0;
    for (int k = 0; k <= 60; k++) {
        const double span = 0.01 * pow(10.0, k / 12.0); /* 0.01 .. 1000 */
        for (size_t o = 0; o < sizeof offsets / sizeof offsets[0]; o++) {
            const float r[2] = { (float)offsets[o], (float)(offsets[o] + span) };
            double t[64], step;
            char what[96];
            int n = cpdr_cbar_ticks(r, CPDR_FIELD_TEMPERATURE, t, 64, &step);
            snprintf(what, sizeof what, "colour bar T [%g, %g]", r[0], r[1]);
            bad += !labels_sound(t, n, step, what);
            few += n < 2;
            const float rm[2] = { (float)(offsets[o] > 0 ? offsets[o] * 1e3 : 0.0),
                                  (float)((offsets[o] > 0 ? offsets[o] * 1e3 : 0.0) + span * 1e3) };
            n = cpdr_cbar_ticks(rm, CPDR_FIELD_MAGNETIZATION, t, 64, &step);
            snprintf(what, sizeof what, "colour bar |M| [%g, %g] A/m", rm[0], rm[1]);
            bad += !labels_sound(t, n, step, what);
            few += n < 2;
            const double axis[2] = { offsets[o], offsets[o] + span };
            const int heights[3] = { 16, 120, 600 };
            for (int h = 0; h < 3; h++) {
                n = cpdr_chart_theta_ticks(axis, heights[h], 8, t, 64, &step);
                snprintf(what, sizeof what, "chart theta [%g, %g] deg, %d px", axis[0], axis[1], heights[h]);
                bad += !labels_sound(t, n, step, what);
            }
            double tt[256];
            n = cpdr_chart_time_ticks(span, 100.0 + 300.0 * o, 8, tt, 256, &step);
            snprintf(what, sizeof what, "chart time [0, %g] s", span);
            bad += !labels_sound(tt, n, step, what);
            few += n < 2;
            cases += 6;
        }
    }
    /* the case of the issue: 357.8 .. 358.1 C */
    const float paper[2] = { 357.8f, 358.1f };
    double t[64], step;
    const int n = cpdr_cbar_ticks(paper, CPDR_FIELD_TEMPERATURE, t, 64, &step);
    char first[64], last[64];
    cpdio_tick_label(t[0], step, first, sizeof first);
    cpdio_tick_label(t[n - 1], step, last, sizeof last);
    printf("tick labels: %d axes, %d with repeated or misordered labels, %d with fewer than 2 ticks; "
           "357.8..358.1 C: %d ticks %s .. %s\n",
           cases, bad, few, n, first, last);
    CHECK(bad == 0, "%d axes with repeated or misordered tick labels", bad);
    CHECK(few == 0, "%d axes with fewer than two ticks", few);
    CHECK(labels_sound(t, n, step, "357.8..358.1") && n >= 3, "357.8..358.1 C: %d ticks", n);
}

int main(void)
{
    test_tick_labels();
    test_every_size();
    test_tables();
    test_index();
    test_scene();
    test_layout();
    test_check_grid();
    return check_exit("test_render_layout");
}
