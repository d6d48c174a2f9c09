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
#include "curiepend/scenario.h"
#include "curiepend/scene.h"
#include "render_batch.h"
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

static int render_iso(int layout, int cutaway, int n_iso, const double *iso, const cpd_scene *s,
                      cpdr_frame_layout *lay)
{
    cpdr_options o = { W, H, 0, layout, cutaway, CPDIO_FONT_DEFAULT, NULL, 0, { 0 }, 0 };
    o.n_isotherms = n_iso;
    for (int i = 0; i < n_iso; i++)
        o.isotherms_C[i] = iso[i];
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

static int render(int layout, int cutaway, const cpd_scene *s, cpdr_frame_layout *lay)
{
    return render_iso(layout, cutaway, 0, NULL, s, lay);
}

/* linear interpolation along a clamped axis of n nodes: lower node and fraction */
static void axis(double g, int n, int *i0, double *f)
{
    const double y = fmin(fmax(g, 0.0), n - 1.0), y0 = fmin(floor(y), n - 2.0);
    *i0 = (int)y0;
    *f = y - y0;
}

static void columns(double gx, int nphi, int *k0, int *k1, double *fx)
{
    const double x0 = floor(gx);
    *fx = gx - x0;
    *k0 = (int)x0 % nphi;
    if (*k0 < 0)
        *k0 += nphi;
    *k1 = (*k0 + 1) % nphi;
}

/* the shader's bilinear rule on the nodal grid (cols = nphi wrapping, rows clamped);
 * `base` = first row of the block (a shell of the volume) */
static double bilinear(const float *f, int nphi, int rows, int base, double gx, double gy)
{
    int k0, k1, j0;
    double fx, fy;
    columns(gx, nphi, &k0, &k1, &fx);
    axis(gy, rows, &j0, &fy);
    const long r0 = (long)(base + j0) * nphi, r1 = r0 + nphi;
    const double a = f[r0 + k0], b = f[r0 + k1], c = f[r1 + k0], d = f[r1 + k1];
    return (a + (b - a) * fx) + ((c + (d - c) * fx) - (a + (b - a) * fx)) * fy;
}

/* trilinear in (phi, gamma, r) over the volume (cpd_scene.volume_*) */
static double trilinear(const cpd_scene *s, const float *vol, double gx, double gy, double gr)
{
    int i0;
    double fr;
    axis(gr, s->nr, &i0, &fr);
    const double a = bilinear(vol, s->nphi, s->ngamma, i0 * s->ngamma, gx, gy);
    const double b = bilinear(vol, s->nphi, s->ngamma, (i0 + 1) * s->ngamma, gx, gy);
    return a + (b - a) * fr;
}

/* the material point an inset pixel shows, for cutaway 1..3 (README "Slices": the
 * material x and y axes as the scene shows them; xz and yz turned into the screen
 * about their line in the plane of motion, +z in place of +y or +x) */
static void slice_point(int cutaway, double theta, double lx, double ly, double m[3])
{
    const double c = cos(theta), sn = sin(theta);
    const double a = c * lx + sn * ly, b = -sn * lx + c * ly;
    m[0] = cutaway == 3 ? 0.0 : a;
    m[1] = cutaway == 2 ? 0.0 : b;
    m[2] = cutaway == 1 ? 0.0 : cutaway == 2 ? b : a;
}

/* the field value the inset shows at the continuous pixel position (x, y); rr = its
 * radius in units of the inset radius */
static double inset_value(const cpd_scene *s, const cpdr_view *v, int cutaway, const float *field, double x,
                          double y, double *rr)
{
    double lx = (x - v->inset_c_px[0]) / v->inset_r_px, ly = -(y - v->inset_c_px[1]) / v->inset_r_px;
    *rr = hypot(lx, ly);
    const double c = cos(s->theta_rad), sn = sin(s->theta_rad);
    if (!cutaway) {
        const double nz = sqrt(fmax(1.0 - lx * lx - ly * ly, 0.0));
        const double mx = c * lx + sn * ly, my = -sn * lx + c * ly;
        const double gamma = acos(fmin(fmax(nz, -1.0), 1.0)), phi = atan2(my, mx);
        return bilinear(field, s->nphi, s->ngamma, 0, phi / (2.0 * PI_D) * s->nphi,
                        gamma / PI_D * (s->ngamma - 1));
    }
    if (*rr > 1.0)
        lx /= *rr, ly /= *rr;
    double m[3];
    slice_point(cutaway, s->theta_rad, lx, ly, m);
    const double r = fmin(sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]), 1.0);
    const double gy = cutaway == 1
                          ? 0.5 * (s->ngamma - 1)
                          : acos(fmin(fmax(m[2] / fmax(r, 1e-300), -1.0), 1.0)) / PI_D * (s->ngamma - 1);
    const double phi = r > 0.0 ? atan2(m[1], m[0]) : 0.0;
    return trilinear(s, field, phi / (2.0 * PI_D) * s->nphi, gy, r * (s->nr - 1));
}

/* the bilinear rule's derivatives along the grid coordinates gx and gy, in the cell the
 * value comes from (shaders/bob.frag "bilinear") */
static void bilinear_d(const float *f, int nphi, int rows, int base, double gx, double gy, double *dgx,
                       double *dgy)
{
    int k0, k1, j0;
    double fx, fy;
    columns(gx, nphi, &k0, &k1, &fx);
    axis(gy, rows, &j0, &fy);
    const long r0 = (long)(base + j0) * nphi, r1 = r0 + nphi;
    const double a = f[r0 + k0], b = f[r0 + k1], c = f[r1 + k0], d = f[r1 + k1];
    *dgx = (b - a) + ((d - c) - (b - a)) * fy;
    *dgy = (c + (d - c) * fx) - (a + (b - a) * fx);
}

/* |grad v| in value per pixel at the continuous pixel position (x, y), the contour rule
 * (README "Slices and isotherms"): the exact gradient of the interpolant there, i.e. its
 * derivatives along the grid coordinates (phi, gamma, r) times the lengths of those
 * coordinates' screen gradients. Derived here from the inset's geometry: on the surface
 * phi = polar angle - theta (|grad| = 1 / rho) and gamma = asin(rho) (|grad| = 1 / nz,
 * held at nz >= sqrt(1 / R_px)); on a slice the in-plane angle (phi on xy, gamma on xz
 * and yz) has |grad| = 1 / r and r has 1; the two coordinates that vary are polar, so
 * their gradients are orthogonal. */
static double inset_grad_px(const cpd_scene *s, const cpdr_view *v, int cutaway, const float *field, double x,
                            double y)
{
    const double R = v->inset_r_px;
    double lx = (x - v->inset_c_px[0]) / R, ly = -(y - v->inset_c_px[1]) / R;
    const double rr = hypot(lx, ly);
    if (rr > 1.0)
        lx /= rr, ly /= rr;
    const double c = cos(s->theta_rad), sn = sin(s->theta_rad);
    double dgx, dgy;
    if (!cutaway) {
        const double rho = fmin(rr, 1.0), nz = sqrt(fmax(1.0 - lx * lx - ly * ly, 0.0));
        const double mx = c * lx + sn * ly, my = -sn * lx + c * ly;
        const double gamma = acos(fmin(fmax(nz, -1.0), 1.0)), phi = atan2(my, mx);
        bilinear_d(field, s->nphi, s->ngamma, 0, phi / (2.0 * PI_D) * s->nphi, gamma / PI_D * (s->ngamma - 1),
                   &dgx, &dgy);
        const double wx = s->nphi / (2.0 * PI_D) / fmax(rho, 1e-20),
                     wy = (s->ngamma - 1) / PI_D / fmax(nz, 1.0 / sqrt(R));
        return hypot(dgx * wx, dgy * wy) / R;
    }
    double m[3];
    slice_point(cutaway, s->theta_rad, lx, ly, m);
    const double r = fmin(sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]), 1.0);
    const double gy = cutaway == 1
                          ? 0.5 * (s->ngamma - 1)
                          : acos(fmin(fmax(m[2] / fmax(r, 1e-300), -1.0), 1.0)) / PI_D * (s->ngamma - 1);
    const double gx = (r > 0.0 ? atan2(m[1], m[0]) : 0.0) / (2.0 * PI_D) * s->nphi;
    int i0;
    double fr, d0x, d0y, d1x, d1y;
    axis(r * (s->nr - 1), s->nr, &i0, &fr);
    bilinear_d(field, s->nphi, s->ngamma, i0 * s->ngamma, gx, gy, &d0x, &d0y);
    bilinear_d(field, s->nphi, s->ngamma, (i0 + 1) * s->ngamma, gx, gy, &d1x, &d1y);
    const double dgr = bilinear(field, s->nphi, s->ngamma, (i0 + 1) * s->ngamma, gx, gy) -
                       bilinear(field, s->nphi, s->ngamma, i0 * s->ngamma, gx, gy);
    const double dang = cutaway == 1 ? d0x + (d1x - d0x) * fr : d0y + (d1y - d0y) * fr;
    const double wang = (cutaway == 1 ? s->nphi / (2.0 * PI_D) : (s->ngamma - 1) / PI_D) / fmax(r, 1e-20);
    return hypot(dang * wang, dgr * (s->nr - 1)) / R;
}

/* contour levels (of T) the insets must show (the renderer's rule, README
 * "Isotherms"): Tc when inside the range, then the extra ones */
typedef struct levels {
    int n;
    double L[9];
    uint8_t rgb[9][3];
} levels;

static const uint8_t ISO_TC[3] = { CPDR_RGB_ISO_TC }, ISO[3] = { CPDR_RGB_ISO };

static levels levels_of(const cpd_scene *s, const cpdr_view *v, int n_iso, const double *iso)
{
    levels l;
    memset(&l, 0, sizeof l);
    (void)v; /* the isotherms (of T) are on the |M| inset too */
    const float tc = (float)s->Tc_C;
    if (tc >= s->T_range_C[0] && tc <= s->T_range_C[1]) {
        l.L[l.n] = tc;
        memcpy(l.rgb[l.n++], ISO_TC, 3);
    }
    for (int i = 0; i < n_iso; i++) {
        l.L[l.n] = (float)iso[i];
        memcpy(l.rgb[l.n++], ISO, 3);
    }
    return l;
}

typedef struct inset_stats {
    long exact, bad, ambiguous, band, crossings, crossings_missed, line_exact, line_bad;
} inset_stats;

/* Every inset pixel well inside the disc against the prediction: away from every
 * contour (predicted distance > w/2 + 1 px) exactly the map's colour of its value;
 * within w/2 - 0.75 px of a level exactly the line's colour; and of every pair of
 * neighbouring pixels whose values lie on both sides of a level, at least one is
 * exactly the line's colour (the line passes through the crossing). */
static inset_stats check_inset_levels(const cpd_scene *s, const cpdr_view *v, int cutaway, const levels *lv,
                                      const char *what)
{
    const int mag = v->field == CPDR_FIELD_MAGNETIZATION;
    const float *field =
        cutaway ? (mag ? s->volume_M_A_m : s->volume_T_C) : (mag ? s->surface_M_A_m : s->surface_T_C);
    const float *tf = cutaway ? s->volume_T_C : s->surface_T_C; /* the contours' field */
    const float *rg = mag ? s->M_range_A_m : s->T_range_C;
    const cpd_cmap map = mag ? CPD_CMAP_VIRIDIS : CPD_CMAP_INFERNO;
    const double wl = cpdr_isotherm_width_px(H);
    inset_stats st;
    memset(&st, 0, sizeof st);
    const int x0 = (int)(v->inset_c_px[0] - v->inset_r_px), x1 = (int)(v->inset_c_px[0] + v->inset_r_px);
    const int y0 = (int)(v->inset_c_px[1] - v->inset_r_px), y1 = (int)(v->inset_c_px[1] + v->inset_r_px);
    for (int y = y0; y <= y1; y++)
        for (int x = x0; x <= x1; x++) {
            double rr, r2;
            const double val = inset_value(s, v, cutaway, field, x + 0.5, y + 0.5, &rr);
            if (rr > 0.97)
                continue;
            /* the level nearest in pixels: |T - L| / |grad T| (the interpolant's gradient) */
            const double tv = inset_value(s, v, cutaway, tf, x + 0.5, y + 0.5, &r2);
            const double g = inset_grad_px(s, v, cutaway, tf, x + 0.5, y + 0.5);
            double dmin = INFINITY;
            int lmin = -1;
            for (int l = 0; l < lv->n; l++) {
                const double d = g > 0.0 ? fabs(tv - lv->L[l]) / g : (tv == lv->L[l] ? 0.0 : INFINITY);
                if (d < dmin)
                    dmin = d, lmin = l;
                /* a crossing between this pixel and its right / lower neighbour */
                for (int dir = 0; dir < 2; dir++) {
                    const int nx = x + (dir == 0), ny = y + (dir == 1);
                    double rn;
                    const double vn = inset_value(s, v, cutaway, tf, nx + 0.5, ny + 0.5, &rn);
                    if (rn > 0.97 || (tv - lv->L[l]) * (vn - lv->L[l]) >= 0.0)
                        continue;
                    st.crossings++;
                    if (!same(px(x, y), lv->rgb[l]) && !same(px(nx, ny), lv->rgb[l])) {
                        if (st.crossings_missed < 3)
                            printf("%s: level %g crosses between (%d,%d) and (%d,%d) (values %.6g, %.6g): "
                                   "(%d,%d,%d) and (%d,%d,%d), neither is the line's colour\n",
                                   what, lv->L[l], x, y, nx, ny, tv, vn, px(x, y)[0], px(x, y)[1],
                                   px(x, y)[2], px(nx, ny)[0], px(nx, ny)[1], px(nx, ny)[2]);
                        st.crossings_missed++;
                    }
                }
            }
            if (dmin <= 0.5 * wl - 0.75) {
                st.line_exact++;
                if (!same(px(x, y), lv->rgb[lmin])) {
                    if (st.line_bad < 3)
                        printf("%s: (%d,%d) %.2f px from level %g: (%d,%d,%d), want the line's colour\n",
                               what, x, y, dmin, lv->L[lmin], px(x, y)[0], px(x, y)[1], px(x, y)[2]);
                    st.line_bad++;
                }
                continue;
            }
            if (dmin <= 0.5 * wl + 1.0) {
                st.band++;
                continue;
            }
            const double u = (val - rg[0]) / (rg[1] - rg[0]), t = u * 255.0 + 0.5;
            /* the shader works in float: pixels whose colour entry changes within 0.05 px
             * of the centre, or whose value lies within 0.01 entries of a rounding boundary
             * or 1e-5 of the range's ends (float32 arithmetic and llvmpipe's atan), are not
             * compared */
            int unstable = fabs(t - nearbyint(t)) < 1e-2 || fabs(u) < 1e-5 || fabs(u - 1.0) < 1e-5;
            for (int d = 0; d < 4 && !unstable; d++) {
                const double vd = inset_value(s, v, cutaway, field,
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
                st.ambiguous++;
                continue;
            }
            uint8_t want[3];
            if (u < 0.0)
                memcpy(want, UNDER, 3);
            else if (u > 1.0)
                memcpy(want, OVER, 3);
            else
                cpdr_colormap_rgb8(map, (int)floor(t), want);
            st.exact++;
            if (!same(px(x, y), want)) {
                if (st.bad < 3)
                    printf("%s: (%d,%d) entry %.6f value %.6g: got (%d,%d,%d) want (%d,%d,%d)\n", what, x, y,
                           t, val, px(x, y)[0], px(x, y)[1], px(x, y)[2], want[0], want[1], want[2]);
                st.bad++;
            }
        }
    printf("%s: %ld pixels exactly the map's colour (%ld differ, %ld at a colour boundary, %ld near a "
           "contour not compared); %ld on a contour (%ld differ); %ld crossings (%ld missed)\n",
           what, st.exact, st.bad, st.ambiguous, st.band, st.line_exact, st.line_bad, st.crossings,
           st.crossings_missed);
    CHECK(st.exact > 1000 && st.bad == 0,
          "%s: %ld of %ld inset pixels are not the map's colour of their value", what, st.bad, st.exact);
    CHECK(st.line_bad == 0, "%s: %ld of %ld pixels on a contour are not the line's colour", what, st.line_bad,
          st.line_exact);
    CHECK(st.crossings_missed == 0, "%s: the contour misses %ld of %ld crossings", what, st.crossings_missed,
          st.crossings);
    return st;
}

static long check_inset(const cpd_scene *s, const cpdr_view *v, int cutaway, const char *what)
{
    const levels lv = levels_of(s, v, 0, NULL);
    return check_inset_levels(s, v, cutaway, &lv, what).exact;
}

/* a field with structure in every direction and across the seam (pole rows and the
 * centre constant, as the scene's are) */
static double structured(double r, double g, double ph)
{
    return r *
           (sin(g) * (0.5 * cos(ph) + 0.3 * sin(2.0 * ph)) + 0.35 * cos(g) - 0.2 * sin(g) * sin(3.0 * ph));
}

typedef double (*field_fn)(double r, double gamma, double phi);

static void fill_fields(cpd_scene *s, field_fn f)
{
    for (int i = 0; i < s->nr; i++)
        for (int j = 0; j < s->ngamma; j++)
            for (int k = 0; k < s->nphi; k++) {
                const double r = (double)i / (s->nr - 1), g = PI_D * j / (s->ngamma - 1),
                             ph = 2.0 * PI_D * k / s->nphi;
                /* the centre and the poles are single nodes: their value at phi = 0 */
                const double w = f(r, g, (i == 0 || j == 0 || j == s->ngamma - 1) ? 0.0 : ph);
                const size_t o = ((size_t)i * s->ngamma + j) * s->nphi + k;
                s->volume_T_C[o] = (float)(200.0 + 150.0 * w);
                s->volume_M_A_m[o] = (float)(2.5e5 + 2.0e5 * w);
                if (i == s->nr - 1) {
                    s->surface_T_C[j * s->nphi + k] = s->volume_T_C[o];
                    s->surface_M_A_m[j * s->nphi + k] = s->volume_M_A_m[o];
                }
            }
}

/* a linear field in the material frame: T = 200 + 150 (0.6 x - 0.3 y + 0.7 z) / R */
static double linear(double r, double g, double ph)
{
    return r * (0.6 * sin(g) * cos(ph) - 0.3 * sin(g) * sin(ph) + 0.7 * cos(g));
}

static void test_fields(void)
{
    const double thetas[3] = { 0.0, 25.0, -47.0 };
    const field_fn fns[2] = { structured, linear };
    for (int f = 0; f < 2; f++)
        for (int cutaway = 0; cutaway < 4; cutaway++)
            for (int t = 0; t < 3; t++) {
                cpd_scene s;
                /* ngamma even for the linear field: the xy slice is then midway between rows */
                cpd_status st =
                    cpd_test_scene_uniform(7, f ? 12 : 13, 24, thetas[t] * PI_D / 180.0, 300.0f, 1e5f, &s);
                CHECK(st.code == CPD_OK, "scene: %s", st.msg);
                fill_fields(&s, fns[f]);
                /* a Curie point inside the range 20..380 that the field crosses: the Tc
                 * contour is on the T insets */
                s.Tc_C = 255.0;
                cpdr_frame_layout lay;
                if (render(0, cutaway, &s, &lay))
                    for (int i = 0; i < lay.nviews; i++) {
                        char what[96];
                        snprintf(what, sizeof what, "%s field, inset %s, %s, theta %g",
                                 f ? "linear" : "structured",
                                 cutaway ? cpd_cutaway_name((cpd_cutaway)cutaway) : "surface",
                                 i ? "|M|" : "T", thetas[t]);
                        check_inset(&s, &lay.view[i], cutaway, what);
                    }
                cpd_scene_destroy(&s);
            }
}

/* Isotherms: with extra levels (output.isotherms_C) their lines pass through every
 * crossing; with Tc outside the colour range its line is not drawn (no pixel differs
 * from the map's colour, though the field crosses Tc); a uniform field shows no line. */
static void test_isotherms(void)
{
    const double iso[2] = { 150.0, 260.0 };
    for (int cutaway = 0; cutaway < 4; cutaway++) {
        cpd_scene s;
        cpd_status st = cpd_test_scene_uniform(7, 13, 24, 0.4, 300.0f, 1e5f, &s);
        CHECK(st.code == CPD_OK, "scene: %s", st.msg);
        fill_fields(&s, structured);
        s.Tc_C = 240.0;
        cpdr_frame_layout lay;
        if (render_iso(1, cutaway, 2, iso, &s, &lay)) {
            char what[96];
            snprintf(what, sizeof what, "isotherms 150, 260 and Tc, %s",
                     cutaway ? cpd_cutaway_name((cpd_cutaway)cutaway) : "surface");
            const levels lv = levels_of(&s, &lay.view[0], 2, iso);
            const inset_stats is = check_inset_levels(&s, &lay.view[0], cutaway, &lv, what);
            CHECK(is.crossings > 100 && is.line_exact > 50, "%s: the levels cross the inset (%ld crossings)",
                  what, is.crossings);
        }
        /* Tc outside the range: no Tc line (the field still crosses 240 C) */
        s.T_range_C[1] = 235.0f;
        if (render(1, cutaway, &s, &lay)) {
            char what[96];
            snprintf(what, sizeof what, "Tc above the range, %s",
                     cutaway ? cpd_cutaway_name((cpd_cutaway)cutaway) : "surface");
            const levels none = { 0 };
            check_inset_levels(&s, &lay.view[0], cutaway, &none, what);
        }
        cpd_scene_destroy(&s);
    }
}

/* Which plane a slice shows, checked against the documented axes without the
 * predictor: a field linear in one material axis q is uniform on the slice whose
 * normal is q, and otherwise hot on the side where q > 0 shows: xy as the scene
 * (material x along (cos, sin) theta, y along (-sin, cos)); xz with +z where +y would
 * be; yz with +z where +x would be. */
static double axis_x(double r, double g, double ph)
{
    return r * sin(g) * cos(ph);
}
static double axis_y(double r, double g, double ph)
{
    return r * sin(g) * sin(ph);
}
static double axis_z(double r, double g, double ph)
{
    (void)ph;
    return r * cos(g);
}

static void test_planes(void)
{
    const field_fn fns[3] = { axis_x, axis_y, axis_z };
    const double theta = 35.0 * PI_D / 180.0, c = cos(theta), sn = sin(theta);
    /* the screen direction (y up) of +q on slice cut, or none (0, 0) when q is its normal */
    const double dirs[4][3][2] = {
        { { 0, 0 }, { 0, 0 }, { 0, 0 } },    /* unused (the surface) */
        { { c, sn }, { -sn, c }, { 0, 0 } }, /* xy */
        { { c, sn }, { 0, 0 }, { -sn, c } }, /* xz */
        { { 0, 0 }, { -sn, c }, { c, sn } }, /* yz */
    };
    for (int cutaway = 1; cutaway < 4; cutaway++)
        for (int q = 0; q < 3; q++) {
            cpd_scene s;
            cpd_status st = cpd_test_scene_uniform(9, 17, 32, theta, 300.0f, 1e5f, &s);
            CHECK(st.code == CPD_OK, "scene: %s", st.msg);
            fill_fields(&s, fns[q]);
            s.Tc_C = 1000.0; /* no contour */
            cpdr_frame_layout lay;
            if (render(1, cutaway, &s, &lay)) {
                const cpdr_view *v = &lay.view[0];
                const double *d = dirs[cutaway][q];
                const int hx = (int)floor(v->inset_c_px[0] + 0.6 * v->inset_r_px * (d[0] ? d[0] : 1.0)),
                          hy = (int)floor(v->inset_c_px[1] - 0.6 * v->inset_r_px * d[1]);
                const int cx = (int)floor(v->inset_c_px[0] - 0.6 * v->inset_r_px * (d[0] ? d[0] : 1.0)),
                          cy = (int)floor(v->inset_c_px[1] + 0.6 * v->inset_r_px * d[1]);
                const uint8_t *ph = px(hx, hy), *pc = px(cx, cy);
                /* T at +-0.6 R along the axis: 200 +- 150 * 0.6 (or 200 on the plane) */
                uint8_t hot[3], cold[3], mid[3];
                cpdr_colormap_rgb8(CPD_CMAP_INFERNO, cpdr_colormap_index(290.0f, 20.0f, 380.0f), hot);
                cpdr_colormap_rgb8(CPD_CMAP_INFERNO, cpdr_colormap_index(110.0f, 20.0f, 380.0f), cold);
                cpdr_colormap_rgb8(CPD_CMAP_INFERNO, cpdr_colormap_index(200.0f, 20.0f, 380.0f), mid);
                const int normal = d[0] == 0.0 && d[1] == 0.0;
                /* the nodal interpolation of a linear field is within an entry or two of it */
                int okh = 0, okc = 0;
                for (int e = -3; e <= 3; e++) {
                    uint8_t a[3], b[3];
                    const int ih = cpdr_colormap_index(normal ? 200.0f : 290.0f, 20.0f, 380.0f) + e,
                              ic = cpdr_colormap_index(normal ? 200.0f : 110.0f, 20.0f, 380.0f) + e;
                    cpdr_colormap_rgb8(CPD_CMAP_INFERNO, ih, a);
                    cpdr_colormap_rgb8(CPD_CMAP_INFERNO, ic, b);
                    okh |= same(ph, a);
                    okc |= same(pc, b);
                }
                CHECK(
                    okh && okc,
                    "slice %s, field along material %c: (%d,%d) = (%d,%d,%d) and (%d,%d) = (%d,%d,%d); want "
                    "%s (%d,%d,%d) / (%d,%d,%d)",
                    cpd_cutaway_name((cpd_cutaway)cutaway), "xyz"[q], hx, hy, ph[0], ph[1], ph[2], cx, cy,
                    pc[0], pc[1], pc[2], normal ? "uniform" : "hot / cold", normal ? mid[0] : hot[0],
                    normal ? mid[1] : hot[1], normal ? mid[2] : hot[2], normal ? mid[0] : cold[0],
                    normal ? mid[1] : cold[1], normal ? mid[2] : cold[2]);
            }
            cpd_scene_destroy(&s);
        }
}

/* some pixel within rad px of (x, y) is exactly rgb */
static int colour_near(double x, double y, double rad, const uint8_t rgb[3])
{
    for (int j = (int)floor(y - rad); j <= (int)floor(y + rad); j++)
        for (int i = (int)floor(x - rad); i <= (int)floor(x + rad); i++)
            if (i >= 0 && j >= 0 && i < W && j < H && hypot(i + 0.5 - x, j + 0.5 - y) <= rad &&
                same(px(i, j), rgb))
                return 1;
    return 0;
}

/* The orientation marks: on every inset a triangle just outside the ring in the magnet's
 * colour where the direction to the magnet centre points, and one in the motion colour
 * along the velocity (sign of omega times the +theta direction), never on the opposite
 * side. Predicted from the global geometry for the surface and the xy slice (seen from
 * +z), and for the motion on the xz slice (the motion lies in it: material +x shows
 * where the scene shows it). */
static void test_marks(void)
{
    static const uint8_t MAGNET[3] = { CPDR_RGB_MARK_MAGNET }, MOTION[3] = { CPDR_RGB_MARK_MOTION };
    const double thetas[2] = { 0.4, -0.7 }, omegas[2] = { 1.5, -0.8 };
    for (int cutaway = 0; cutaway < 3; cutaway++)
        for (int t = 0; t < 2; t++) {
            cpd_scene s;
            cpd_status st = cpd_test_scene_uniform(6, 9, 16, thetas[t], 200.0f, 1e5f, &s);
            CHECK(st.code == CPD_OK, "scene: %s", st.msg);
            s.omega_rad_s = omegas[t];
            cpdr_frame_layout lay;
            if (render(0, cutaway, &s, &lay))
                for (int i = 0; i < lay.nviews; i++) {
                    const cpdr_view *v = &lay.view[i];
                    const double r0 = v->inset_r_px + v->inset_outline_px, at = r0 + 0.3 * v->inset_mark_px;
                    const double sg = omegas[t] > 0 ? 1.0 : -1.0;
                    double dirs[2][2] = { { s.magnet_center_m[0] - s.bob_center_m[0],
                                            s.magnet_center_m[1] - s.bob_center_m[1] },
                                          { sg * cos(thetas[t]), sg * sin(thetas[t]) } };
                    for (int k = cutaway == 2 ? 1 : 0; k < 2; k++) {
                        const double l = hypot(dirs[k][0], dirs[k][1]), ux = dirs[k][0] / l,
                                     uy = -dirs[k][1] / l;
                        const uint8_t *rgb = k ? MOTION : MAGNET;
                        const int here =
                            colour_near(v->inset_c_px[0] + at * ux, v->inset_c_px[1] + at * uy, 1.5, rgb);
                        const int there =
                            colour_near(v->inset_c_px[0] - at * ux, v->inset_c_px[1] - at * uy, 2.0, rgb);
                        CHECK(here && !there,
                              "%s inset %d, theta %g: %s mark %s at the predicted side, %s opposite",
                              cutaway ? cpd_cutaway_name((cpd_cutaway)cutaway) : "surface", i, thetas[t],
                              k ? "motion" : "magnet", here ? "present" : "missing", there ? "also" : "not");
                    }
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
            if (m == CPD_CMAP_INFERNO) {
                /* the isotherm lines (on both insets) */
                const int dt = abs(rgb[0] - ISO_TC[0]) + abs(rgb[1] - ISO_TC[1]) + abs(rgb[2] - ISO_TC[2]);
                const int di = abs(rgb[0] - ISO[0]) + abs(rgb[1] - ISO[1]) + abs(rgb[2] - ISO[2]);
                CHECK(dt > 60 && di > 60, "inferno entry %d (%d,%d,%d) is close to an isotherm colour", i,
                      rgb[0], rgb[1], rgb[2]);
            }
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
    test_isotherms();
    test_planes();
    test_marks();
    test_extends();
    cpdr_glctx_destroy(ctx);
    return check_exit("test_render_colours");
}
