/* Honest colours, exact to the pixel (issue 8): on the inset (surface or slice) a
 * point's colour IS the colour map's entry for the field's value there: no lighting;
 * the value is the bilinear interpolation of the nodal field (across the phi seam, up
 * to the pole and centre rows), predicted here on the CPU from the camera model and
 * compared byte for byte; values outside the range show the under/over colours, and
 * the colour bar grows its extend triangles exactly then. Skipped (77) only without
 * an OSMesa context; after that probe every failure is a FAIL. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "colormap.h"
#include "curiepend/glctx.h"
#include "curiepend/render.h"
#include "curiepend/scene.h"
#include "render_view.h"
#include "scene_fixture.h"

#define W 640
#define H 360
#define PI_D 3.14159265358979323846

static uint8_t frame[W * H * 4];
static cpdr_glctx *ctx;
static const uint8_t UNDER[3] = { CPDR_RGB_UNDER }, OVER[3] = { CPDR_RGB_OVER },
                     BG[3] = { CPDR_RGB_BACKGROUND };

static const uint8_t *px(int x, int y)
{
    return frame + 4 * ((size_t)y * W + (size_t)x);
}

static int same(const uint8_t *p, const uint8_t rgb[3])
{
    return p[0] == rgb[0] && p[1] == rgb[1] && p[2] == rgb[2];
}

static int render(int layout, int cutaway, const cpd_scene *s, cpdr_frame_layout *lay)
{
    const cpdr_options o = { W, H, 0, layout, cutaway, CPDIO_FONT_DEFAULT, NULL, 0, { 0 } };
    cpdr_renderer *r = NULL;
    cpd_status st = cpdr_create(&o, ctx, &r);
    CHECK(st.code == CPD_OK, "cpdr_create: %s", st.msg);
    if (st.code)
        return 0;
    st = cpdr_draw(r, s, frame);
    CHECK(st.code == CPD_OK, "cpdr_draw: %s", st.msg);
    cpdr_destroy(r);
    st = cpdr_layout_compute(W, H, layout, s, lay);
    CHECK(st.code == CPD_OK, "layout: %s", st.msg);
    return st.code == CPD_OK;
}

/* the shader's bilinear rule on the nodal grid (cols = nphi wrapping, rows clamped) */
static double bilinear(const float *f, int nphi, int rows, double gx, double gy)
{
    const double x0 = floor(gx), fx = gx - x0;
    int k0 = (int)x0 % nphi;
    if (k0 < 0)
        k0 += nphi;
    const int k1 = (k0 + 1) % nphi;
    const double y = fmin(fmax(gy, 0.0), rows - 1.0), y0 = fmin(floor(y), rows - 2.0), fy = y - y0;
    const int j0 = (int)y0, j1 = j0 + 1;
    const double a = f[j0 * nphi + k0], b = f[j0 * nphi + k1], c = f[j1 * nphi + k0], d = f[j1 * nphi + k1];
    return (a + (b - a) * fx) + ((c + (d - c) * fx) - (a + (b - a) * fx)) * fy;
}

/* the field value the inset shows at pixel (x, y); *margin = distance of 255 u from a
 * rounding boundary (small = the float shader may round the other way) */
static double inset_value(const cpd_scene *s, const cpdr_view *v, int slice, const float *field, int x, int y,
                          double *rr)
{
    const double lx = (x + 0.5 - v->inset_c_px[0]) / v->inset_r_px,
                 ly = -(y + 0.5 - v->inset_c_px[1]) / v->inset_r_px;
    *rr = hypot(lx, ly);
    const double c = cos(s->theta_rad), sn = sin(s->theta_rad);
    if (!slice) {
        const double nz = sqrt(fmax(1.0 - lx * lx - ly * ly, 0.0));
        const double mx = c * lx + sn * ly, my = -sn * lx + c * ly;
        const double gamma = acos(fmin(fmax(nz, -1.0), 1.0)), phi = atan2(my, mx);
        return bilinear(field, s->nphi, s->ngamma, phi / (2.0 * PI_D) * s->nphi,
                        gamma / PI_D * (s->ngamma - 1));
    }
    const double mx = c * lx + sn * ly, my = -sn * lx + c * ly;
    const double r = fmin(hypot(mx, my), 1.0), phi = atan2(my, mx);
    return bilinear(field, s->nphi, s->nr, phi / (2.0 * PI_D) * s->nphi, r * (s->nr - 1));
}

/* every inset pixel well inside the disc against the prediction; returns pixels compared */
static long check_inset(const cpd_scene *s, const cpdr_view *v, int slice, const char *what)
{
    const int mag = v->field == CPDR_FIELD_MAGNETIZATION;
    const float *field =
        slice ? (mag ? s->slice_M_A_m : s->slice_T_C) : (mag ? s->surface_M_A_m : s->surface_T_C);
    const float *rg = mag ? s->M_range_A_m : s->T_range_C;
    const cpd_cmap map = mag ? CPD_CMAP_VIRIDIS : CPD_CMAP_INFERNO;
    long n = 0, bad = 0, ambiguous = 0;
    const int x0 = (int)(v->inset_c_px[0] - v->inset_r_px), x1 = (int)(v->inset_c_px[0] + v->inset_r_px);
    const int y0 = (int)(v->inset_c_px[1] - v->inset_r_px), y1 = (int)(v->inset_c_px[1] + v->inset_r_px);
    for (int y = y0; y <= y1; y++)
        for (int x = x0; x <= x1; x++) {
            double rr;
            const double val = inset_value(s, v, slice, field, x + 0.5, y + 0.5, &rr);
            if (rr > 0.97)
                continue;
            const double u = (val - rg[0]) / (rg[1] - rg[0]), t = u * 255.0 + 0.5;
            /* the shader works in float: pixels whose colour entry changes within 0.05 px
             * of the centre, or whose value lies within 0.01 entries of a rounding boundary
             * (float32 arithmetic and llvmpipe's acos/atan), are not compared */
            int unstable = fabs(t - nearbyint(t)) < 1e-2;
            for (int d = 0; d < 4 && !unstable; d++) {
                double r2;
                const double vd = inset_value(s, v, slice, field,
                                              x + 0.5 +
                                                  (d == 0   ? 0.01
                                                   : d == 1 ? -0.01
                                                            : 0.0),
                                              y + 0.5 +
                                                  (d == 2   ? 0.01
                                                   : d == 3 ? -0.01
                                                            : 0.0),
                                              &r2);
                unstable = floor(((vd - rg[0]) / (rg[1] - rg[0])) * 255.0 + 0.5) != floor(t);
            }
            if (unstable) {
                ambiguous++;
                continue;
            }
            uint8_t want[3];
            if (u < 0.0)
                memcpy(want, UNDER, 3);
            else if (u > 1.0)
                memcpy(want, OVER, 3);
            else
                cpdr_colormap_rgb8(map, (int)floor(t), want);
            n++;
            if (!same(px(x, y), want)) {
                if (bad < 3)
                    printf("%s: (%d,%d) entry %.6f value %.6g: got (%d,%d,%d) want (%d,%d,%d)\n", what, x, y,
                           t, val, px(x, y)[0], px(x, y)[1], px(x, y)[2], want[0], want[1], want[2]);
                bad++;
            }
        }
    printf("%s: %ld pixels compared exactly, %ld differ, %ld not compared (colour boundary within 0.05 px)\n",
           what, n, bad, ambiguous);
    CHECK(n > 1000 && bad == 0, "%s: %ld of %ld inset pixels are not the map's colour of their value", what,
          bad, n);
    return n;
}

/* a field with structure in both directions and across the seam (pole rows constant) */
static void fill_structured(cpd_scene *s)
{
    for (int j = 0; j < s->ngamma; j++)
        for (int k = 0; k < s->nphi; k++) {
            const double g = PI_D * j / (s->ngamma - 1), ph = 2.0 * PI_D * k / s->nphi;
            const double w = sin(g) * (0.5 * cos(ph) + 0.3 * sin(2.0 * ph)) + 0.2 * cos(g);
            s->surface_T_C[j * s->nphi + k] = (float)(200.0 + 150.0 * w);
            s->surface_M_A_m[j * s->nphi + k] = (float)(2.5e5 + 2.0e5 * w);
        }
    for (int i = 0; i < s->nr; i++)
        for (int k = 0; k < s->nphi; k++) {
            const double r = (double)i / (s->nr - 1), ph = 2.0 * PI_D * k / s->nphi;
            const double w = r * (0.5 * cos(ph) - 0.4 * sin(3.0 * ph));
            s->slice_T_C[i * s->nphi + k] = (float)(200.0 + 150.0 * w);
            s->slice_M_A_m[i * s->nphi + k] = (float)(2.5e5 + 2.0e5 * w);
        }
}

static void test_fields(void)
{
    const double thetas[3] = { 0.0, 25.0, -47.0 };
    for (int cutaway = 0; cutaway < 2; cutaway++)
        for (int t = 0; t < 3; t++) {
            cpd_scene s;
            cpd_status st = cpd_test_scene_uniform(7, 13, 24, thetas[t] * PI_D / 180.0, 300.0f, 1e5f, &s);
            CHECK(st.code == CPD_OK, "scene: %s", st.msg);
            fill_structured(&s);
            cpdr_frame_layout lay;
            if (render(0, cutaway, &s, &lay))
                for (int i = 0; i < lay.nviews; i++) {
                    char what[96];
                    snprintf(what, sizeof what, "%s inset, %s, theta %g", cutaway ? "slice" : "surface",
                             i ? "|M|" : "T", thetas[t]);
                    check_inset(&s, &lay.view[i], cutaway, what);
                }
            cpd_scene_destroy(&s);
        }
}

/* the extend triangles: the pixel just below (above) the bar's middle is the under (over)
 * colour exactly when a shown value is below (above) the range, else background */
static void test_extends(void)
{
    const float T[3] = { 5.0f, 200.0f, 500.0f }; /* range 20..380: under, inside, over */
    for (int c = 0; c < 3; c++) {
        cpd_scene s;
        cpd_status st = cpd_test_scene_uniform(6, 9, 16, 0.3, T[c], 1e5f, &s);
        CHECK(st.code == CPD_OK, "scene: %s", st.msg);
        cpdr_frame_layout lay;
        if (render(1, 0, &s, &lay)) {
            const cpdr_view *v = &lay.view[0];
            const int xm = v->cbar_x + v->cbar_w / 2;
            const uint8_t *below = px(xm, v->cbar_y + v->cbar_h + v->cbar_ext_px / 3);
            const uint8_t *above = px(xm, v->cbar_y - v->cbar_ext_px / 3 - 1);
            CHECK(same(below, c == 0 ? UNDER : BG), "T = %g: below the bar (%d,%d,%d), want %s", T[c],
                  below[0], below[1], below[2], c == 0 ? "the under colour" : "background");
            CHECK(same(above, c == 2 ? OVER : BG), "T = %g: above the bar (%d,%d,%d), want %s", T[c],
                  above[0], above[1], above[2], c == 2 ? "the over colour" : "background");
            const uint8_t *centre = px((int)v->inset_c_px[0], (int)v->inset_c_px[1]);
            uint8_t want[3];
            cpdr_colormap_rgb8(CPD_CMAP_INFERNO, cpdr_colormap_index(T[c], s.T_range_C[0], s.T_range_C[1]),
                               want);
            const uint8_t *w = c == 0 ? UNDER : c == 2 ? OVER : want;
            CHECK(same(centre, w), "T = %g: inset centre (%d,%d,%d), want (%d,%d,%d)", T[c], centre[0],
                  centre[1], centre[2], w[0], w[1], w[2]);
        }
        cpd_scene_destroy(&s);
    }
}

/* under/over are not colours of either map, so they cannot be mistaken for a value */
static void test_distinct(void)
{
    for (int m = 0; m < 2; m++)
        for (int i = 0; i < CPD_CMAP_SIZE; i++) {
            uint8_t rgb[3];
            cpdr_colormap_rgb8((cpd_cmap)m, i, rgb);
            const int du = abs(rgb[0] - UNDER[0]) + abs(rgb[1] - UNDER[1]) + abs(rgb[2] - UNDER[2]);
            const int d_o = abs(rgb[0] - OVER[0]) + abs(rgb[1] - OVER[1]) + abs(rgb[2] - OVER[2]);
            CHECK(du > 60 && d_o > 60, "%s entry %d (%d,%d,%d) is close to under/over", cpdr_colormap_name(m),
                  i, rgb[0], rgb[1], rgb[2]);
        }
}

int main(void)
{
    test_distinct();
    if (!cpdr_available()) {
        printf("skip: this curiepend was built without OSMesa\n");
        return 77;
    }
    cpd_status st = cpdr_glctx_create(CPDR_GLCTX_OSMESA, W, H, &ctx);
    if (st.code) {
        printf("skip: no OSMesa context on this machine: %s\n", st.msg);
        return 77;
    }
    test_fields();
    test_extends();
    cpdr_glctx_destroy(ctx);
    return check_exit("test_render_colours");
}
