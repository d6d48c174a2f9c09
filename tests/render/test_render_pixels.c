/* Exact-pixel checks of the renderer, no golden files (the MuJoCo render_test idea):
 * solid colours land exactly where the camera model (render_view.h) says, and the
 * bob's colour comes from the colour map per fragment in the MATERIAL frame, in the
 * scene and in its magnified inset alike.
 * Skipped (77) when this build or this machine cannot render. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "check.h"
#include "colormap.h"
#include "curiepend/render.h"
#include "curiepend/scene.h"
#include "scene_fixture.h"
#include "render_batch.h"
#include "render_gl.h"
#include "render_view.h"

#define W 640
#define H 360
#define PI_D 3.14159265358979323846

static const uint8_t BG[3] = { CPDR_RGB_BACKGROUND };
static const uint8_t NORTH[3] = { CPDR_RGB_NORTH };
static const uint8_t SOUTH[3] = { CPDR_RGB_SOUTH };
static const uint8_t MAG_OFF[3] = { CPDR_RGB_MAGNET_OFF };

static uint8_t frame[W * H * 4];

static const uint8_t *px(int x, int y)
{
    return frame + 4 * ((size_t)y * W + (size_t)x);
}

static int same_rgb(const uint8_t *p, const uint8_t rgb[3])
{
    return p[0] == rgb[0] && p[1] == rgb[1] && p[2] == rgb[2];
}

static int dist2(const uint8_t *p, const double rgb[3])
{
    double d = 0;
    for (int c = 0; c < 3; c++)
        d += (p[c] - rgb[c]) * (p[c] - rgb[c]);
    return (int)d;
}

/* the OSMesa context of the whole test (made by the probe in main) */
static cpdr_glctx *ctx;

/* a renderer in ctx; after the probe succeeded, failing here is a FAIL (NULL returned) */
static cpdr_renderer *open_renderer(int layout, int msaa, int cutaway)
{
    cpdr_options o = { W, H, msaa, layout, cutaway, CPDIO_FONT_DEFAULT, NULL, 0, { 0 }, 0 };
    cpdr_renderer *r = NULL;
    cpd_status st = cpdr_create(&o, ctx, &r);
    CHECK(st.code == CPD_OK, "cpdr_create (layout %d, msaa %d, cutaway %d): %s", layout, msaa, cutaway,
          st.msg);
    return st.code ? NULL : r;
}

static int draw(cpdr_renderer *r, const cpd_scene *s)
{
    cpd_status st = cpdr_draw(r, s, frame);
    CHECK(st.code == CPD_OK, "cpdr_draw: %s", st.msg);
    return st.code == CPD_OK;
}

static void view_of(const cpd_scene *s, int layout, int i, cpdr_view *v)
{
    cpdr_frame_layout lay;
    cpd_status st = cpdr_layout_compute(W, H, layout, s, &lay);
    CHECK(st.code == CPD_OK, "layout: %s", st.msg);
    *v = lay.view[i];
}

/* pixel containing world point (x, y) */
static void world_pixel(const cpdr_view *v, double x_m, double y_m, int *ix, int *iy)
{
    double p[2];
    cpdr_world_to_px(v, x_m, y_m, p);
    *ix = (int)floor(p[0]);
    *iy = (int)floor(p[1]);
}

/* a value `frac` of an index step above entry `index` (frac away from the 0.5 tie) */
static float value_near_index(int index, float frac, const float range[2])
{
    return range[0] + ((float)index + frac) / 255.0f * (range[1] - range[0]);
}

static float value_at_index(int index, const float range[2])
{
    return value_near_index(index, 0.1f, range);
}

/* A disc (centre c_px, radius rad_px) at its centre shows exactly the colour map's
 * colour for a uniform field: the pixel holding the centre and those of its 3x3
 * neighbours whose centres lie within 0.1 radius (there the shading factor
 * 0.75 + 0.25 n.z is above 0.9987, under half an 8-bit step; needs rad_px > 7.1). */
static void check_disc_centre(const double c_px[2], double rad_px, cpd_cmap map, float value,
                              const float range[2], const char *what)
{
    uint8_t want[3];
    cpdr_colormap_rgb8(map, cpdr_colormap_index(value, range[0], range[1]), want);
    const int cx = (int)floor(c_px[0]), cy = (int)floor(c_px[1]);
    int bad = 0, n = 0;
    for (int dy = -1; dy <= 1; dy++)
        for (int dx = -1; dx <= 1; dx++) {
            if (hypot(cx + dx + 0.5 - c_px[0], cy + dy + 0.5 - c_px[1]) > 0.1 * rad_px && (dx || dy))
                continue;
            n++;
            if (!same_rgb(px(cx + dx, cy + dy), want))
                bad++;
        }
    const uint8_t *p = px(cx, cy);
    CHECK(rad_px > 7.1 && bad == 0,
          "%s: centre (%d,%d) = (%d,%d,%d), want %s entry %d = (%d,%d,%d); %d of %d differ (radius %.1f px)",
          what, cx, cy, p[0], p[1], p[2], cpdr_colormap_name(map),
          cpdr_colormap_index(value, range[0], range[1]), want[0], want[1], want[2], bad, n, rad_px);
    CHECK(p[3] == 255, "%s: alpha %d", what, p[3]);
}

/* the scene's bob (its centre and radius from the camera) */
static void check_centre_colour(const cpd_scene *s, const cpdr_view *v, cpd_cmap map, float value,
                                const float range[2], const char *what)
{
    double c[2];
    cpdr_world_to_px(v, s->bob_center_m[0], s->bob_center_m[1], c);
    check_disc_centre(c, s->bob_radius_m * v->scale_px_m, map, value, range, what);
}

/* the inset: where the layout puts it */
static void check_inset_centre(const cpdr_view *v, cpd_cmap map, float value, const float range[2],
                               const char *what)
{
    char w[160];
    snprintf(w, sizeof w, "%s, inset", what);
    check_disc_centre(v->inset_c_px, v->inset_r_px, map, value, range, w);
}

static void test_uniform_bob(void)
{
    const double thetas_deg[3] = { 0.0, 30.0, -45.0 };
    for (int msaa = 0; msaa <= 4; msaa += 4) {
        cpdr_renderer *r = open_renderer(1, msaa, 0);
        if (!r)
            return;
        for (int t = 0; t < 3; t++) {
            cpd_scene s;
            const int index = 40 + 70 * t;
            cpd_test_scene_uniform(6, 9, 16, thetas_deg[t] * PI_D / 180.0, 0.0f, 1e5f, &s);
            /* 0.6 of a step above: the nearest entry is index + 1 (round, not floor) */
            const float frac = t == 1 ? 0.6f : 0.1f;
            const int want_index = index + (t == 1);
            const float T = value_near_index(index, frac, s.T_range_C);
            for (int i = 0; i < s.ngamma * s.nphi; i++)
                s.surface_T_C[i] = T;
            if (draw(r, &s)) {
                cpdr_view v;
                view_of(&s, 1, 0, &v);
                char what[96];
                snprintf(what, sizeof what, "uniform T=%.3f C theta=%g deg msaa=%d", T, thetas_deg[t], msaa);
                check_centre_colour(&s, &v, CPD_CMAP_INFERNO, T, s.T_range_C, what);
                check_inset_centre(&v, CPD_CMAP_INFERNO, T, s.T_range_C, what);
                /* the published table, independently of cpdr_colormap_rgb8's rounding */
                const float(*tab)[3] = cpdr_colormap_table(CPD_CMAP_INFERNO);
                int cx, cy;
                world_pixel(&v, s.bob_center_m[0], s.bob_center_m[1], &cx, &cy);
                for (int c = 0; c < 3; c++)
                    CHECK(abs(px(cx, cy)[c] - (int)lround(255.0 * tab[want_index][c])) == 0,
                          "%s: channel %d = %d vs table entry %d: %.6f", what, c, px(cx, cy)[c], want_index,
                          tab[want_index][c]);
                if (t == 0) {
                    /* bounding-square corners are outside the disc: background, not bob */
                    const double R = s.bob_radius_m, d = 0.85 * R;
                    const double off[4][2] = { { d, d }, { -d, d }, { d, -d }, { -d, -d } };
                    uint8_t bob_rgb[3];
                    cpdr_colormap_rgb8(CPD_CMAP_INFERNO, index, bob_rgb);
                    for (int k = 0; k < 4; k++) {
                        int qx, qy;
                        world_pixel(&v, s.bob_center_m[0] + off[k][0], s.bob_center_m[1] + off[k][1], &qx,
                                    &qy);
                        CHECK(!same_rgb(px(qx, qy), bob_rgb) && same_rgb(px(qx, qy), BG),
                              "corner %d of the bob's square (%d,%d) = (%d,%d,%d): want background", k, qx,
                              qy, px(qx, qy)[0], px(qx, qy)[1], px(qx, qy)[2]);
                    }
                    /* the projected disc has radius R * scale: inside at 0.9 R, outside at 1.1 R (+x) */
                    int ix, iy, ox, oy;
                    world_pixel(&v, s.bob_center_m[0] + 0.9 * R, s.bob_center_m[1], &ix, &iy);
                    world_pixel(&v, s.bob_center_m[0] + 1.1 * R, s.bob_center_m[1], &ox, &oy);
                    CHECK(!same_rgb(px(ix, iy), BG),
                          "0.9 R right of the centre is background: disc too small");
                    CHECK(same_rgb(px(ox, oy), BG),
                          "1.1 R right of the centre is (%d,%d,%d), not background: disc too big",
                          px(ox, oy)[0], px(ox, oy)[1], px(ox, oy)[2]);
                    /* the frame corners are background */
                    const int corner[4][2] = { { 0, 0 }, { W - 1, 0 }, { 0, H - 1 }, { W - 1, H - 1 } };
                    for (int k = 0; k < 4; k++) {
                        const uint8_t *p = px(corner[k][0], corner[k][1]);
                        CHECK(same_rgb(p, BG) && p[3] == 255,
                              "frame corner (%d,%d) = (%d,%d,%d,%d), want background", corner[k][0],
                              corner[k][1], p[0], p[1], p[2], p[3]);
                    }
                    /* the rod: straight up from the bob to the pivot at theta = 0 */
                    int rx, ry0, ry1;
                    world_pixel(&v, 0.0, -0.25 * s.L_m, &rx, &ry0);
                    world_pixel(&v, 0.0, -0.75 * s.L_m, &rx, &ry1);
                    const uint8_t rod[3] = { 184, 189, 199 };
                    int rod_bad = 0;
                    for (int y = ry0; y <= ry1; y++)
                        rod_bad += !same_rgb(px(rx, y), rod);
                    CHECK(rod_bad == 0, "rod column x=%d rows %d..%d: %d pixels not rod-coloured", rx, ry0,
                          ry1, rod_bad);
                }
            }
            cpd_scene_destroy(&s);
        }
        cpdr_destroy(r);
    }
}

/* magnetization layout (viridis) and the split layout (inferno left, viridis right) */
static void test_layouts(void)
{
    for (int layout = 0; layout <= 2; layout += 2) {
        cpdr_renderer *r = open_renderer(layout, 4, 0);
        if (!r)
            return;
        cpd_scene s;
        cpd_test_scene_uniform(6, 9, 16, 10.0 * PI_D / 180.0, 0.0f, 0.0f, &s);
        const float T = value_at_index(200, s.T_range_C), M = value_at_index(77, s.M_range_A_m);
        for (int i = 0; i < s.ngamma * s.nphi; i++) {
            s.surface_T_C[i] = T;
            s.surface_M_A_m[i] = M;
        }
        if (draw(r, &s)) {
            cpdr_view v;
            if (layout == 0) {
                view_of(&s, 0, 0, &v);
                CHECK(v.field == CPDR_FIELD_TEMPERATURE, "split: left view shows T");
                check_centre_colour(&s, &v, CPD_CMAP_INFERNO, T, s.T_range_C, "split, left (T)");
                check_inset_centre(&v, CPD_CMAP_INFERNO, T, s.T_range_C, "split, left (T)");
                view_of(&s, 0, 1, &v);
                CHECK(v.field == CPDR_FIELD_MAGNETIZATION, "split: right view shows |M|");
                check_centre_colour(&s, &v, CPD_CMAP_VIRIDIS, M, s.M_range_A_m, "split, right (|M|)");
                check_inset_centre(&v, CPD_CMAP_VIRIDIS, M, s.M_range_A_m, "split, right (|M|)");
            } else {
                view_of(&s, 2, 0, &v);
                check_centre_colour(&s, &v, CPD_CMAP_VIRIDIS, M, s.M_range_A_m, "magnetization layout");
                check_inset_centre(&v, CPD_CMAP_VIRIDIS, M, s.M_range_A_m, "magnetization layout");
            }
            /* colour bar: top row is the hot end, bottom row the cold end (exact entries) */
            const cpd_cmap map = v.field == CPDR_FIELD_MAGNETIZATION ? CPD_CMAP_VIRIDIS : CPD_CMAP_INFERNO;
            const float *rg = v.field == CPDR_FIELD_MAGNETIZATION ? s.M_range_A_m : s.T_range_C;
            for (int j = 0; j < v.cbar_h; j += v.cbar_h / 7) {
                const float u = ((float)j + 0.5f) / (float)v.cbar_h;
                uint8_t want[3];
                cpdr_colormap_rgb8(map, cpdr_colormap_index(rg[0] + u * (rg[1] - rg[0]), rg[0], rg[1]), want);
                const uint8_t *p = px(v.cbar_x + v.cbar_w / 2, v.cbar_y + v.cbar_h - 1 - j);
                CHECK(same_rgb(p, want),
                      "layout %d colour bar row %d from the bottom = (%d,%d,%d), want (%d,%d,%d)", layout, j,
                      p[0], p[1], p[2], want[0], want[1], want[2]);
            }
        }
        cpd_scene_destroy(&s);
        cpdr_destroy(r);
    }
}

/* the pole row (gamma = 0, +z) faces the camera: the disc centre shows rows 0-1 (the
 * centre pixel lies a fraction of a row from the pole, so row 1 is set alike; a wrong
 * row mapping, e.g. the south pole in front, shows the other value) */
static void test_pole_row(void)
{
    cpdr_renderer *r = open_renderer(1, 4, 0);
    if (!r)
        return;
    cpd_scene s;
    cpd_test_scene_uniform(6, 13, 24, 20.0 * PI_D / 180.0, 0.0f, 0.0f, &s);
    const float Tpole = value_at_index(180, s.T_range_C), Trest = value_at_index(20, s.T_range_C);
    for (int j = 0; j < s.ngamma; j++)
        for (int k = 0; k < s.nphi; k++)
            s.surface_T_C[j * s.nphi + k] = j <= 1 ? Tpole : Trest;
    if (draw(r, &s)) {
        cpdr_view v;
        view_of(&s, 1, 0, &v);
        check_centre_colour(&s, &v, CPD_CMAP_INFERNO, Tpole, s.T_range_C, "pole row at the disc centre");
    }
    cpd_scene_destroy(&s);
    cpdr_destroy(r);
}

/* the hot side of a disc (centre c_px, radius rad_px) faces material +x, i.e. screen
 * (cos theta, sin theta) with y up: compare 0.6 radius either way with the table's
 * end colours times the shading there (flat = 1: the unlit inset, surface or slice) */
static void check_hot_side(const double c_px[2], double rad_px, double theta, int flat, const char *what)
{
    const float(*tab)[3] = cpdr_colormap_table(CPD_CMAP_INFERNO);
    const double ux = cos(theta), uy = sin(theta);
    const int hx = (int)floor(c_px[0] + 0.6 * rad_px * ux), hy = (int)floor(c_px[1] - 0.6 * rad_px * uy);
    const int cx = (int)floor(c_px[0] - 0.6 * rad_px * ux), cy = (int)floor(c_px[1] + 0.6 * rad_px * uy);
    /* shading dims both sides alike (no highlight there), so compare distances */
    const double f = flat ? 1.0 : 0.75 + 0.25 * sqrt(1.0 - 0.36);
    double hot_rgb[3], cold_rgb[3];
    for (int c = 0; c < 3; c++) {
        hot_rgb[c] = 255.0 * tab[255][c] * f;
        cold_rgb[c] = 255.0 * tab[0][c] * f;
    }
    const uint8_t *ph = px(hx, hy), *pc = px(cx, cy);
    CHECK(dist2(ph, hot_rgb) <= 12 && dist2(pc, cold_rgb) <= 12,
          "%s theta=%g deg: material +x side (%d,%d)=(%d,%d,%d) should be hot (%.0f,%.0f,%.0f), -x side "
          "(%d,%d)=(%d,%d,%d) cold",
          what, theta * 180 / PI_D, hx, hy, ph[0], ph[1], ph[2], hot_rgb[0], hot_rgb[1], hot_rgb[2], cx, cy,
          pc[0], pc[1], pc[2]);
}

/* The field is attached to the material (docs/model.md section 1): hot where the material
 * phi is near 0 (material +x). At theta = 0 that side faces +x on screen; at theta = 90
 * deg, Rz(90) turns material +x to global +y, so the hot side must be at the top --
 * in the scene's bob and in the inset alike. With cutaway on, the scene's bob keeps
 * the surface and the inset shows the slice (the same hot/cold halves in both). */
static void test_material_rotation(int cutaway)
{
    cpdr_renderer *r = open_renderer(1, 4, cutaway);
    if (!r)
        return;
    for (int t = 0; t < 3; t++) {
        const double theta = (t == 0 ? 0.0 : t == 1 ? 90.0 : -50.0) * PI_D / 180.0;
        cpd_scene s;
        cpd_test_scene_uniform(9, 17, 32, theta, 0.0f, 0.0f, &s);
        const float hot = s.T_range_C[1], cold = s.T_range_C[0];
        for (int k = 0; k < s.nphi; k++) {
            const float v = cos(2.0 * PI_D * k / s.nphi) > 0.0 ? hot : cold;
            for (int j = 0; j < s.ngamma; j++)
                s.surface_T_C[j * s.nphi + k] = (j == 0 || j == s.ngamma - 1) ? 0.5f * (hot + cold) : v;
            for (int i = 0; i < s.nr; i++)
                s.slice_T_C[i * s.nphi + k] = i == 0 ? 0.5f * (hot + cold) : v;
        }
        cpd_test_scene_volume_from_slice(&s);
        if (draw(r, &s)) {
            cpdr_view v;
            view_of(&s, 1, 0, &v);
            double c[2];
            cpdr_world_to_px(&v, s.bob_center_m[0], s.bob_center_m[1], c);
            check_hot_side(c, s.bob_radius_m * v.scale_px_m, theta, 0,
                           cutaway ? "cutaway, scene bob (surface)" : "surface");
            check_hot_side(v.inset_c_px, v.inset_r_px, theta, 1,
                           cutaway ? "cutaway, inset (slice)" : "surface, inset");
        }
        cpd_scene_destroy(&s);
    }
    cpdr_destroy(r);
}

/* cutaway: the slice's centre rows (0-1, as for the pole) show at the inset's centre,
 * exactly, and its outer rows near its rim; the scene's bob shows the surface */
static void test_cutaway_centre(void)
{
    cpdr_renderer *r = open_renderer(1, 4, 1);
    if (!r)
        return;
    cpd_scene s;
    cpd_test_scene_uniform(7, 9, 16, -15.0 * PI_D / 180.0, 0.0f, 0.0f, &s);
    const float Tc = value_at_index(140, s.T_range_C), To = value_at_index(240, s.T_range_C);
    const float Ts = value_at_index(60, s.T_range_C);
    for (int i = 0; i < s.nr; i++)
        for (int k = 0; k < s.nphi; k++)
            s.slice_T_C[i * s.nphi + k] = i <= 1 ? Tc : To;
    cpd_test_scene_volume_from_slice(&s);
    for (int i = 0; i < s.ngamma * s.nphi; i++)
        s.surface_T_C[i] = Ts;
    if (draw(r, &s)) {
        cpdr_view v;
        view_of(&s, 1, 0, &v);
        check_inset_centre(&v, CPD_CMAP_INFERNO, Tc, s.T_range_C, "cutaway centre");
        check_centre_colour(&s, &v, CPD_CMAP_INFERNO, Ts, s.T_range_C,
                            "cutaway: the scene's bob shows the surface");
        const float(*tab)[3] = cpdr_colormap_table(CPD_CMAP_INFERNO);
        const int ox = (int)floor(v.inset_c_px[0] + 0.85 * v.inset_r_px), oy = (int)floor(v.inset_c_px[1]);
        const uint8_t *p = px(ox, oy);
        const int idx = cpdr_colormap_index(To, s.T_range_C[0], s.T_range_C[1]);
        int ok = 1;
        for (int c = 0; c < 3; c++)
            ok &= abs(p[c] - (int)lround(255.0 * tab[idx][c])) == 0;
        CHECK(ok, "cutaway inset at 0.85 r = (%d,%d,%d), want the outer rows' colour", p[0], p[1], p[2]);
    }
    cpd_scene_destroy(&s);
    cpdr_destroy(r);
}

/* The inset is where the layout says and as large as it says: inside at 0.9 r in four
 * directions (the bob's colour), background just outside its outline on the sides
 * away from the label; radius = magnification x the scene bob's radius; its outline
 * ring (dim grey) between; and it sits clear of the scene's bob over the swing. */
static void test_inset_geometry(void)
{
    for (int layout = 0; layout <= 1; layout++) {
        cpdr_renderer *r = open_renderer(layout, 4, 0);
        if (!r)
            return;
        cpd_scene s;
        cpd_test_scene_uniform(6, 9, 16, 25.0 * PI_D / 180.0, 0.0f, 0.0f, &s);
        const float T = value_at_index(170, s.T_range_C), M = value_at_index(90, s.M_range_A_m);
        for (int i = 0; i < s.ngamma * s.nphi; i++) {
            s.surface_T_C[i] = T;
            s.surface_M_A_m[i] = M;
        }
        if (draw(r, &s)) {
            for (int i = 0; i < (layout == 0 ? 2 : 1); i++) {
                cpdr_view v;
                view_of(&s, layout, i, &v);
                const double *c = v.inset_c_px, rad = v.inset_r_px;
                printf("layout %d view %d: inset centre (%.1f, %.1f) radius %.1f px = %.3f of the view "
                       "height, x%.1f; scene bob %.1f px\n",
                       layout, i, c[0], c[1], rad, rad / v.h, v.inset_mag, s.bob_radius_m * v.scale_px_m);
                CHECK(fabs(rad - v.inset_mag * s.bob_radius_m * v.scale_px_m) < 1e-9 &&
                          v.inset_mag == floor(2 * v.inset_mag) / 2,
                      "radius %.3f = x%.2f the scene bob's %.3f px", rad, v.inset_mag,
                      s.bob_radius_m * v.scale_px_m);
                CHECK(rad >= CPDR_INSET_FRAC_MIN * v.h && rad <= CPDR_INSET_FRAC_MAX * v.h,
                      "inset radius %.1f of view height %d", rad, v.h);
                const double dir[4][2] = { { 1, 0 }, { -1, 0 }, { 0, -1 }, { 0, 1 } };
                for (int d = 0; d < 4; d++) {
                    const int ix = (int)floor(c[0] + 0.9 * rad * dir[d][0]),
                              iy = (int)floor(c[1] + 0.9 * rad * dir[d][1]);
                    CHECK(!same_rgb(px(ix, iy), BG),
                          "view %d: inside the inset at 0.9 r (%d,%d) is background", i, ix, iy);
                    if (d == 3)
                        continue; /* the label is below */
                    const double out = rad + v.inset_outline_px + 2.0;
                    const int ox = (int)floor(c[0] + out * dir[d][0]),
                              oy = (int)floor(c[1] + out * dir[d][1]);
                    CHECK(same_rgb(px(ox, oy), BG),
                          "view %d: just outside the inset (%d,%d) = (%d,%d,%d), want background", i, ox, oy,
                          px(ox, oy)[0], px(ox, oy)[1], px(ox, oy)[2]);
                }
                /* the inset never covers the scene's bob anywhere on its swing */
                double worst = INFINITY;
                for (int k = 0; k <= 60; k++) {
                    const double th =
                        (CPDR_SWING_MIN_DEG + (CPDR_SWING_MAX_DEG - CPDR_SWING_MIN_DEG) * k / 60.0) * PI_D /
                        180.0;
                    double b[2];
                    cpdr_world_to_px(&v, s.L_m * sin(th), -s.L_m * cos(th), b);
                    worst =
                        fmin(worst, hypot(b[0] - c[0], b[1] - c[1]) - rad - s.bob_radius_m * v.scale_px_m);
                }
                CHECK(worst > v.inset_outline_px, "view %d: inset and swinging bob %.1f px apart", i, worst);
            }
        }
        cpd_scene_destroy(&s);
        cpdr_destroy(r);
    }
}

/* magnet: N half (on the +magnetization side) red, S half blue, the boundary through
 * the projected magnet_center, the face as wide as the box */
static void test_magnet(void)
{
    cpdr_renderer *r = open_renderer(1, 4, 0);
    if (!r)
        return;
    for (int variant = 0; variant < 3; variant++) {
        cpd_scene s;
        cpd_test_scene_uniform(6, 9, 16, -30.0 * PI_D / 180.0, 100.0f, 0.0f, &s);
        if (variant == 1)
            s.magnet_dir[1] = -1.0; /* -y: north at the bottom */
        if (variant == 2)
            s.magnet_on = 0;
        if (!draw(r, &s)) {
            cpd_scene_destroy(&s);
            continue;
        }
        cpdr_view v;
        view_of(&s, 1, 0, &v);
        double c[2];
        cpdr_world_to_px(&v, s.magnet_center_m[0], s.magnet_center_m[1], c);
        const int cx = (int)floor(c[0]), cy = (int)floor(c[1]);
        const uint8_t *up = variant == 1 ? SOUTH : NORTH, *down = variant == 1 ? NORTH : SOUTH;
        if (variant == 2) {
            CHECK(same_rgb(px(cx, cy), MAG_OFF),
                  "magnet off: centre (%d,%d) = (%d,%d,%d), want the off colour", cx, cy, px(cx, cy)[0],
                  px(cx, cy)[1], px(cx, cy)[2]);
            cpd_scene_destroy(&s);
            continue;
        }
        CHECK(same_rgb(px(cx, cy - 4), up), "variant %d: 4 px above the magnet centre (%d,%d) = (%d,%d,%d)",
              variant, cx, cy - 4, px(cx, cy - 4)[0], px(cx, cy - 4)[1], px(cx, cy - 4)[2]);
        CHECK(same_rgb(px(cx, cy + 4), down), "variant %d: 4 px below the magnet centre (%d,%d) = (%d,%d,%d)",
              variant, cx, cy + 4, px(cx, cy + 4)[0], px(cx, cy + 4)[1], px(cx, cy + 4)[2]);
        /* the N/S boundary row: the first row (going down) that is not the upper colour */
        int yb = cy - 10;
        while (yb < cy + 10 && same_rgb(px(cx, yb), up))
            yb++;
        CHECK(fabs((yb - 0.5) - c[1]) <= 1.0,
              "variant %d: N/S boundary at row %d, camera puts the centre at y = %.2f", variant, yb, c[1]);
        /* the face's extent along a row in the upper half clear of the arrow and letters */
        const int y = cy - (int)lround(0.8 * s.magnet_half_m[1] * v.scale_px_m);
        int xl = cx, xr = cx;
        while (xl > 0 && same_rgb(px(xl - 1, y), up))
            xl--;
        while (xr < W - 1 && same_rgb(px(xr + 1, y), up))
            xr++;
        const double want_w = 2.0 * s.magnet_half_m[0] * v.scale_px_m;
        CHECK(fabs(0.5 * (xl + xr + 1) - c[0]) <= 1.0 && fabs((xr - xl + 1) - want_w) <= 2.0,
              "variant %d: face spans x %d..%d (centre %.1f, width %d), camera: centre %.2f, width %.2f",
              variant, xl, xr, 0.5 * (xl + xr + 1), xr - xl + 1, c[0], want_w);
        cpd_scene_destroy(&s);
    }
    cpdr_destroy(r);
}

/* copy shaders/<name> into dir, optionally appending a line that breaks it */
static int copy_shader(const char *dir, const char *name, const char *append)
{
    char src[512], dst[512];
    snprintf(src, sizeof src, "%s/shaders/%s", CPD_SOURCE_DIR, name);
    snprintf(dst, sizeof dst, "%s/%s", dir, name);
    FILE *in = fopen(src, "rb"), *out = fopen(dst, "wb");
    int ok = in && out;
    char buf[4096];
    size_t n;
    while (ok && (n = fread(buf, 1, sizeof buf, in)) > 0)
        ok = fwrite(buf, 1, n, out) == n;
    if (ok && append)
        ok = fputs(append, out) >= 0;
    if (in)
        fclose(in);
    if (out && fclose(out) != 0)
        ok = 0;
    return ok;
}

/* a shader that does not compile: the message names the file and carries GL's log */
static void test_shader_error(void)
{
    char dir[512];
    snprintf(dir, sizeof dir, "%s/shaders", CPD_TEST_TMP);
    mkdir(CPD_TEST_TMP, 0755);
    mkdir(dir, 0755);
    const char *names[6] = { "flat.vert", "flat.frag", "text.vert", "text.frag", "bob.vert", "bob.frag" };
    int ok = 1;
    for (int i = 0; i < 6; i++)
        ok &= copy_shader(dir, names[i], i == 5 ? "\nvoid broken() { undeclared_thing = 1; }\n" : NULL);
    CHECK(ok, "copying the shaders to %s", dir);
    if (!ok)
        return;
    cpdr_options o = { W, H, 0, 1, 0, CPDIO_FONT_DEFAULT, dir, 0, { 0 }, 0 };
    cpdr_renderer *r = NULL;
    cpd_status st = cpdr_create(&o, ctx, &r);
    printf("broken shader: %s\n", st.msg);
    CHECK(st.code == CPD_ERR_RUNTIME && strstr(st.msg, "bob.frag failed to compile") &&
              strstr(st.msg, "undeclared_thing"),
          "broken bob.frag: code %d msg '%s'", st.code, st.msg);
    cpdr_destroy(r);
    /* the same files unbroken render as the embedded ones do */
    ok = copy_shader(dir, "bob.frag", NULL);
    st = cpdr_create(&o, ctx, &r);
    CHECK(ok && st.code == CPD_OK, "shaders from the folder %s: %s", dir, st.msg);
    cpdr_destroy(r);
}

/* errors are values with messages that say what was wrong */
static void test_errors(void)
{
    cpdr_renderer *r = NULL;
    cpdr_options o = { W, H, 4, 7, 0, CPDIO_FONT_DEFAULT, NULL, 0, { 0 }, 0 };
    cpd_status st = cpdr_create(&o, ctx, &r);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "layout 7"), "layout 7: code %d msg '%s'", st.code,
          st.msg);
    o.layout = 0;
    o.font_path = "/nonexistent/font.ttf";
    st = cpdr_create(&o, ctx, &r);
    CHECK(st.code != CPD_OK && strstr(st.msg, "/nonexistent/font.ttf"), "missing font: code %d msg '%s'",
          st.code, st.msg);
    o.font_path = NULL;
    st = cpdr_create(&o, ctx, &r);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "font"), "no font given: code %d msg '%s'", st.code,
          st.msg);
    o.font_path = CPDIO_FONT_DEFAULT;
    st = cpdr_create(&o, NULL, &r);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "context"), "no context: code %d msg '%s'", st.code,
          st.msg);
    cpdr_glctx_kind kind;
    st = cpdr_glctx_kind_parse("vulkan", "CURIEPEND_GL_BACKEND", &kind);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "vulkan") && strstr(st.msg, "CURIEPEND_GL_BACKEND"),
          "bad backend name: code %d msg '%s'", st.code, st.msg);
    st = cpdr_create(&o, ctx, &r);
    CHECK(st.code == CPD_OK, "renderer in the OSMesa context: %s", st.msg);
    if (st.code)
        return;
    const char *info = cpdr_info(r);
    printf("cpdr_info: %s\n", info);
    CHECK(strstr(info, " | osmesa") != NULL && strchr(info, '|') != strrchr(info, '|'), "info '%s'", info);
    cpd_scene s;
    cpd_test_scene_uniform(6, 9, 16, 0.0, 100.0f, 0.0f, &s);
    float *keep = s.surface_M_A_m;
    s.surface_M_A_m = NULL;
    st = cpdr_draw(r, &s, frame);
    CHECK(st.code == CPD_ERR_INPUT, "scene without |M| in split layout: code %d", st.code);
    s.surface_M_A_m = keep;
    s.T_range_C[1] = s.T_range_C[0];
    st = cpdr_draw(r, &s, frame);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "range"), "empty T range: code %d msg '%s'", st.code,
          st.msg);
    cpd_scene_destroy(&s);
    cpdr_destroy(r);
}

/* Coverage anti-aliasing of the flat shapes (render_batch.c cpdr_push_poly): a white
 * shape over the background, drawn without MSAA; a pixel's value is
 * bg + (255 - bg) * coverage with coverage = clamp(d + 0.5, 0, 1), d the signed distance
 * of its centre inside the nearest edge (away from corners, where the fringe meets its
 * neighbour's); that rule is within 0.05 of the exact box-filter coverage at any angle. */
static double box_coverage(double x, double y, const double a[2], const double e[2], double side)
{
    /* the fraction of pixel (x, y) on the inner side of the line a-e, 64 x 64 samples */
    int in = 0;
    for (int i = 0; i < 64; i++)
        for (int j = 0; j < 64; j++) {
            const double sx = x + (i + 0.5) / 64.0, sy = y + (j + 0.5) / 64.0;
            in += side * ((e[0] - a[0]) * (sy - a[1]) - (e[1] - a[1]) * (sx - a[0])) > 0.0;
        }
    return in / 4096.0;
}

static void test_coverage(void)
{
    const int sizes[1] = { 12 };
    cpdr_font *font = NULL;
    cpdr_gl *g = NULL;
    cpdr_batch b;
    memset(&b, 0, sizeof b);
    cpd_status st = cpdr_font_create(CPDIO_FONT_DEFAULT, sizes, 1, &font);
    if (!st.code)
        st = cpdr_batch_init(&b, W, H, 0, font);
    const cpdr_gl_opts go = { W, H, 0, 0, NULL, font, b.flat_cap, b.text_cap };
    /* a triangle with an edge at 30 degrees to the rows */
    const double A[2] = { 300.0, 100.0 }, B[2] = { 500.0, 100.0 + 200.0 * tan(PI_D / 6.0) },
                 C[2] = { 300.0, 100.0 + 200.0 * tan(PI_D / 6.0) };
    if (!st.code)
        st = cpdr_gl_create(ctx, &go, &g);
    CHECK(st.code == CPD_OK, "coverage: renderer parts: %s", st.msg);
    if (!st.code) {
        const cpdr_rgba8 white = cpdr_col8(255, 255, 255, 255);
        cpdr_push_rect(&b, 100.25, 50.5, 140.75, 80.0, white);
        cpdr_push_tri(&b, A, B, C, white);
        b.flat_under = b.flat_n;
        cpd_scene none;
        memset(&none, 0, sizeof none);
        st = cpdr_gl_draw(g, &b, &none, frame);
        CHECK(st.code == CPD_OK, "coverage: draw: %s", st.msg);
    }
    if (!st.code) {
        long n = 0, bad = 0, box_bad = 0;
        double worst_box = 0.0;
        for (int y = 45; y < 86; y++)
            for (int x = 95; x < 146; x++) {
                const double cx = x + 0.5, cy = y + 0.5;
                const double dx = fmin(cx - 100.25, 140.75 - cx), dy = fmin(cy - 50.5, 80.0 - cy);
                if (dx < 1.0 && dy < 1.0)
                    continue; /* a corner */
                const double cov = fmin(fmax(fmin(dx, dy) + 0.5, 0.0), 1.0);
                for (int c = 0; c < 3; c++) {
                    const double want = BG[c] + (255.0 - BG[c]) * cov;
                    n++;
                    if (fabs(px(x, y)[c] - want) > 1.5) {
                        if (bad < 3)
                            printf(
                                "coverage: rect pixel (%d,%d) channel %d = %d, want %.2f (coverage %.3f)\n",
                                x, y, c, px(x, y)[c], want, cov);
                        bad++;
                    }
                }
            }
        const double len = hypot(B[0] - A[0], B[1] - A[1]);
        for (int y = 100; y < 220; y++)
            for (int x = 340; x < 460; x++) {
                const double cx = x + 0.5, cy = y + 0.5;
                /* inside = below the edge A-B (C's side) */
                const double d = ((B[0] - A[0]) * (cy - A[1]) - (B[1] - A[1]) * (cx - A[0])) / len;
                if (fabs(d) > 2.0)
                    continue;
                const double cov = fmin(fmax(d + 0.5, 0.0), 1.0), box = box_coverage(x, y, A, B, 1.0);
                worst_box = fmax(worst_box, fabs(cov - box));
                box_bad += fabs(cov - box) > 0.05;
                const double want = BG[0] + (255.0 - BG[0]) * cov;
                n++;
                if (fabs(px(x, y)[0] - want) > 1.5) {
                    if (bad < 3)
                        printf("coverage: 30 deg edge pixel (%d,%d) = %d, want %.2f (d = %.3f px)\n", x, y,
                               px(x, y)[0], want, d);
                    bad++;
                }
            }
        printf(
            "coverage: %ld pixel values on the rule clamp(d + 0.5), %ld off; the rule against the box filter "
            "at 30 deg: at most %.4f apart\n",
            n, bad, worst_box);
        CHECK(n > 500 && bad == 0, "coverage: %ld of %ld edge pixel values are off the rule", bad, n);
        CHECK(box_bad == 0, "coverage: the rule is %.4f from the box filter (more than 0.05)", worst_box);
    }
    cpdr_gl_destroy(g);
    cpdr_batch_free(&b);
    cpdr_font_destroy(font);
}

int main(void)
{
    if (!cpdr_available()) {
        printf("skip: this curiepend was built without OSMesa\n");
        return 77;
    }
    /* the probe: an OSMesa context; without one this machine cannot render (skip);
     * with one, every renderer failure below is a FAIL */
    cpd_status st = cpdr_glctx_create(CPDR_GLCTX_OSMESA, W, H, &ctx);
    if (st.code) {
        printf("skip: no OSMesa context on this machine: %s\n", st.msg);
        return 77;
    }

    test_uniform_bob();
    test_layouts();
    test_pole_row();
    test_material_rotation(0);
    test_material_rotation(1);
    test_cutaway_centre();
    test_inset_geometry();
    test_magnet();
    test_errors();
    test_shader_error();
    test_coverage();
    cpdr_glctx_destroy(ctx);
    return check_exit("test_render_pixels");
}
