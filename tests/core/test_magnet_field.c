/* Tests of the cuboid field (docs/model.md §4, §6): the magpylib reference rows, an
 * independent long-double evaluation of the closed form, the analytic gradient
 * against central differences, div B = curl B = 0, the dipole limit and its order,
 * the global frame (tilt, shift), mirror symmetries, face planes and edge-extension
 * lines, the mean value property over a ball, batched = scalar, contains/distance. */
#include "curiepend/magnet_field.h"

#include "check.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ---------- small helpers ---------- */

static double norm3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

static double diff3(const double a[3], const double b[3])
{
    const double d[3] = { a[0] - b[0], a[1] - b[1], a[2] - b[2] };
    return norm3(d);
}

static double norm9(const double g[9])
{
    double s = 0.0;
    for (int i = 0; i < 9; i++)
        s += g[i] * g[i];
    return sqrt(s);
}

static double diff9(const double a[9], const double b[9])
{
    double s = 0.0;
    for (int i = 0; i < 9; i++)
        s += (a[i] - b[i]) * (a[i] - b[i]);
    return sqrt(s);
}

static int finite3(const double v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

static int finite9(const double g[9])
{
    for (int i = 0; i < 9; i++)
        if (!isfinite(g[i]))
            return 0;
    return 1;
}

/* deterministic uniform numbers in [0, 1) (64-bit LCG, top 53 bits) */
static double rnd(unsigned long long *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) * (1.0 / 9007199254740992.0);
}

/* distance of a magnet-frame point from the box */
static double box_distance(const double h[3], const double p[3])
{
    double d2 = 0.0;
    for (int i = 0; i < 3; i++) {
        const double e = fabs(p[i]) - h[i];
        if (e > 0.0)
            d2 += e * e;
    }
    return sqrt(d2);
}

/* a random point with box distance in [dmin, dmax], inside the cube of side 2 rmax */
static void random_outside(unsigned long long *s, const double h[3], double dmin, double dmax, double rmax,
                           double p[3])
{
    for (;;) {
        for (int i = 0; i < 3; i++)
            p[i] = (2.0 * rnd(s) - 1.0) * rmax;
        const double d = box_distance(h, p);
        if (d >= dmin && d <= dmax)
            return;
    }
}

/* Expected rounding of the closed form: its terms are O(1) and its sum O(V / r^3), so
 * about eps r^3 / V is lost (the file comment of magnet_field.c); 32 eps of margin. */
static double closed_form_tol(const double h[3], const double p[3])
{
    const double V = 8.0 * h[0] * h[1] * h[2], r = norm3(p);
    return 32.0 * 2.220446049250313e-16 * (1.0 + r * r * r / V);
}

/* ---------- an independent evaluation: the docs/model.md §6 sum term by term, long double ---------- */

static long double ld_log_term(long double G, long double W, long double w)
{
    return w < 0 ? logl(G - W) : -logl(G + W);
}

static long double ld_atan_term(long double u, long double v)
{
    if (v == 0)
        return u == 0 ? 0.0L : (u > 0 ? 0.5L : -0.5L) * 3.141592653589793238462643383279503L;
    return atanl(u / v);
}

static void field_naive_ld(const double h[3], const double J[3], const double p[3], double B[3])
{
    long double acc[3] = { 0, 0, 0 };
    const long double x = p[0], y = p[1], z = p[2];
    for (int s1 = 1; s1 >= -1; s1 -= 2)
        for (int s2 = 1; s2 >= -1; s2 -= 2)
            for (int s3 = 1; s3 >= -1; s3 -= 2) {
                const long double X = x - s1 * (long double)h[0], Y = y - s2 * (long double)h[1],
                                  Z = z - s3 * (long double)h[2];
                const long double G = sqrtl(X * X + Y * Y + Z * Z);
                const long double S = s1 * s2 * s3;
                const long double lz = ld_log_term(G, Z, z), ly = ld_log_term(G, Y, y),
                                  lx = ld_log_term(G, X, x);
                acc[0] += S * (J[0] * ld_atan_term(Y * Z, X * G) + J[1] * lz + J[2] * ly);
                acc[1] += S * (J[0] * lz + J[1] * ld_atan_term(X * Z, Y * G) + J[2] * lx);
                acc[2] += S * (J[0] * ly + J[1] * lx + J[2] * ld_atan_term(X * Y, Z * G));
            }
    for (int i = 0; i < 3; i++)
        B[i] = (double)(acc[i] / (4.0L * 3.141592653589793238462643383279503L));
}

/* ---------- central differences of B (6th order), magnet frame or global ---------- */

typedef void (*field_fn)(const void *ctx, const double p[3], double B[3]);

typedef struct local_ctx {
    const double *h, *J;
} local_ctx;

static void local_field(const void *ctx, const double p[3], double B[3])
{
    const local_ctx *c = ctx;
    cpd_magnet_field_local(c->h, c->J, p, B);
}

static void global_field(const void *ctx, const double p[3], double B[3])
{
    cpd_magnet_field_at((const cpd_magnet *)ctx, p, B);
}

static void grad_cd6(field_fn f, const void *ctx, const double p[3], double step, double G[9])
{
    static const double w[3] = { 45.0 / 60.0, -9.0 / 60.0, 1.0 / 60.0 };
    for (int j = 0; j < 3; j++) {
        double d[3] = { 0, 0, 0 };
        for (int k = 1; k <= 3; k++) {
            double pp[3] = { p[0], p[1], p[2] }, pm[3] = { p[0], p[1], p[2] }, bp[3], bm[3];
            pp[j] += k * step;
            pm[j] -= k * step;
            f(ctx, pp, bp);
            f(ctx, pm, bm);
            for (int i = 0; i < 3; i++)
                d[i] += w[k - 1] * (bp[i] - bm[i]);
        }
        for (int i = 0; i < 3; i++)
            G[3 * i + j] = d[i] / step;
    }
}

/* ---------- 1. the reference rows ---------- */

static void test_reference(void)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/field_reference.csv", CPD_TEST_DATA);
    FILE *f = fopen(path, "r");
    CHECK(f != NULL, "cannot open %s", path);
    if (!f)
        return;
    char line[1024];
    CHECK(fgets(line, sizeof line, f) != NULL, "empty reference file");
    int rows = 0;
    double worst_rel = 0.0, worst_tol = 0.0, worst_rel_ld = 0.0, worst_ld_tol = 0.0;
    while (fgets(line, sizeof line, f)) {
        char name[64];
        double v[15];
        const int got = sscanf(line, "%63[^,],%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", name, &v[0],
                               &v[1], &v[2], &v[3], &v[4], &v[5], &v[6], &v[7], &v[8], &v[9], &v[10], &v[11]);
        CHECK(got == 13, "bad reference line: %s", line);
        if (got != 13)
            continue;
        const double *J = v, *h = v + 3, *p = v + 6, *Bref = v + 9;
        double B[3], Bg[3], G[9], Bm[3], Bld[3];
        cpd_magnet_field_local(h, J, p, B);
        cpd_magnet_field_grad_local(h, J, p, Bg, G);
        cpd_magnet mag;
        const double zero[3] = { 0, 0, 0 };
        cpd_magnet_field_init(zero, 0.0, h, J, &mag);
        cpd_magnet_field_at(&mag, p, Bm);
        field_naive_ld(h, J, p, Bld);

        const double nref = norm3(Bref), err = diff3(B, Bref), tol = 1e-9 * nref + 1e-13;
        CHECK(err <= tol, "%s row %d p=(%g,%g,%g): |dB| %.3g > tol %.3g (B %.17g %.17g %.17g)", name,
              rows + 2, p[0], p[1], p[2], err, tol, B[0], B[1], B[2]);
        CHECK(diff3(Bg, B) == 0.0 && diff3(Bm, B) == 0.0,
              "%s row %d: field-only, field+grad and global B differ", name, rows + 2);
        CHECK(finite9(G), "%s row %d: gradient not finite", name, rows + 2);
        if (err / nref > worst_rel)
            worst_rel = err / nref;
        if (err / tol > worst_tol)
            worst_tol = err / tol;
        /* against the term-by-term long-double sum: far tighter than the reference */
        const double eld = diff3(B, Bld) / norm3(Bld);
        if (eld > worst_rel_ld)
            worst_rel_ld = eld;
        if (eld / closed_form_tol(h, p) > worst_ld_tol)
            worst_ld_tol = eld / closed_form_tol(h, p);
        rows++;
    }
    fclose(f);
    CHECK(rows == 174, "expected 174 reference rows, read %d", rows);
    printf("reference: %d rows, worst |dB|/|B| = %.3g, worst |dB|/tol = %.3g\n", rows, worst_rel, worst_tol);
    printf("reference points vs long-double term-by-term sum: worst relative %.3g, worst / (32 eps (1 + "
           "r^3/V)) %.3g\n",
           worst_rel_ld, worst_ld_tol);
    CHECK(worst_ld_tol <= 1.0, "long-double cross-check: %.3g of the rounding bound", worst_ld_tol);
}

/* ---------- 2. random points against the long-double sum ---------- */

static void test_naive_random(void)
{
    const double h[3] = { 0.02, 0.01, 0.005 };
    const double J[3] = { 0.3, -1.1, 0.45 };
    unsigned long long s = 12345;
    double worst = 0.0, worst_far = 0.0, worst_tol = 0.0;
    int nfar = 0;
    for (int n = 0; n < 3000; n++) {
        double p[3], B[3], Bld[3];
        /* out to 0.5 m: both the closed form and the far-field quadrature (>= 0.18 m) */
        random_outside(&s, h, 1e-4, 1.0, 0.3, p);
        cpd_magnet_field_local(h, J, p, B);
        field_naive_ld(h, J, p, Bld);
        const double e = diff3(B, Bld) / norm3(Bld);
        const int far = norm3(p) >= 8.0 * norm3(h);
        nfar += far;
        if (far)
            worst_far = fmax(worst_far, e);
        else
            worst = fmax(worst, e);
        worst_tol = fmax(worst_tol, e / closed_form_tol(h, p));
    }
    printf(
        "3000 random points (0.1 mm .. 0.5 m) vs long-double sum: closed form worst %.3g, far zone (%d pts) "
        "worst %.3g; worst / rounding bound %.3g\n",
        worst, nfar, worst_far, worst_tol);
    CHECK(worst_tol <= 1.0, "random points vs long double: %.3g of the rounding bound", worst_tol);
    CHECK(worst_far <= 1e-13, "far zone vs long double: %.3g", worst_far);
    CHECK(nfar > 100, "too few far points (%d)", nfar);

    /* 1-10 um from an edge, within its span: there a naive G - |W| would cancel
     * (relative loss ~ 2 W^2 / R ~ 1e8 at 1 um); the long-double sum keeps ~1e-11, so
     * a 1e-9 bound separates the stable rewrite R / (G + |W|) from the naive one */
    double worst_edge = 0.0;
    for (int n = 0; n < 600; n++) {
        const int axis = n % 3; /* the edge runs along this axis */
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        double p[3], B[3], Bld[3];
        const double d = pow(10.0, -6.0 + rnd(&s)), ang = 0.5 * M_PI * rnd(&s);
        const double su = rnd(&s) < 0.5 ? -1.0 : 1.0, sv = rnd(&s) < 0.5 ? -1.0 : 1.0;
        p[axis] = (2.0 * rnd(&s) - 1.0) * 0.9 * h[axis];
        p[u] = su * (h[u] + d * cos(ang));
        p[v] = sv * (h[v] + d * sin(ang));
        cpd_magnet_field_local(h, J, p, B);
        field_naive_ld(h, J, p, Bld);
        worst_edge = fmax(worst_edge, diff3(B, Bld) / norm3(Bld));
    }
    printf("600 points 1-10 um from an edge vs long-double sum: worst relative %.3g\n", worst_edge);
    CHECK(worst_edge <= 1e-9, "near edges vs long double: %.3g", worst_edge);

    /* the switch to the far form is continuous (both sides agree to ~1e-13) */
    double worst_sw = 0.0;
    for (int n = 0; n < 200; n++) {
        double d[3], p0[3], p1[3], B0[3], B1[3], G0[9], G1[9];
        random_outside(&s, h, 0.0, 10.0, 1.0, d);
        const double r = 8.0 * norm3(h), dn = norm3(d);
        for (int i = 0; i < 3; i++) {
            p0[i] = d[i] / dn * r * (1.0 - 1e-12);
            p1[i] = d[i] / dn * r * (1.0 + 1e-12);
        }
        cpd_magnet_field_grad_local(h, J, p0, B0, G0);
        cpd_magnet_field_grad_local(h, J, p1, B1, G1);
        worst_sw = fmax(worst_sw, fmax(diff3(B0, B1) / norm3(B1), diff9(G0, G1) / norm9(G1)));
    }
    printf("switch to the far form at 8 half diagonals: worst jump of B or G %.3g (relative)\n", worst_sw);
    CHECK(worst_sw <= 1e-11, "jump at the far switch %.3g", worst_sw);
}

/* ---------- 3. gradient vs central differences, symmetric and traceless ---------- */

static void gradient_case(const char *what, field_fn f, const void *ctx, const cpd_magnet *mag,
                          const double h[3], unsigned long long seed, int npts, double dmin, double dmax,
                          double rmax)
{
    unsigned long long s = seed;
    double worst = 0.0, worst_asym_an = 0.0, worst_tr_an = 0.0, worst_asym_cd = 0.0, worst_tr_cd = 0.0;
    for (int n = 0; n < npts; n++) {
        double q[3], p[3], B[3], G[9], Gcd[9];
        random_outside(&s, h, dmin, dmax, rmax, q);
        /* step: 1/200 of the distance to the box, the nearest non-smooth place; the
         * truncation error of the 6th-order stencil is then ~(1/200)^6 9!/280 ~ 2e-11
         * (derivatives of a 1/d^3 field grow like factorials), rounding ~200 eps_B */
        const double step = box_distance(h, q) / 200.0;
        /* magnet frame -> the frame f works in */
        const double c = mag->cos_tilt, sn = mag->sin_tilt;
        p[0] = mag->center_m[0] + c * q[0] - sn * q[1];
        p[1] = mag->center_m[1] + sn * q[0] + c * q[1];
        p[2] = mag->center_m[2] + q[2];
        if (f == local_field) {
            cpd_magnet_field_grad_local(h, mag->J_T, q, B, G);
            grad_cd6(f, ctx, q, step, Gcd);
        } else {
            cpd_magnet_field_grad(mag, p, B, G);
            grad_cd6(f, ctx, p, step, Gcd);
        }
        const double gn = norm9(G);
        const double e = diff9(G, Gcd) / gn;
        if (e > worst)
            worst = e;
        const double asym_an = fmax(fabs(G[1] - G[3]), fmax(fabs(G[2] - G[6]), fabs(G[5] - G[7]))) / gn;
        const double asym_cd =
            fmax(fabs(Gcd[1] - Gcd[3]), fmax(fabs(Gcd[2] - Gcd[6]), fabs(Gcd[5] - Gcd[7]))) / gn;
        const double tr_an = fabs(G[0] + G[4] + G[8]) / gn, tr_cd = fabs(Gcd[0] + Gcd[4] + Gcd[8]) / gn;
        worst_asym_an = fmax(worst_asym_an, asym_an);
        worst_tr_an = fmax(worst_tr_an, tr_an);
        worst_asym_cd = fmax(worst_asym_cd, asym_cd);
        worst_tr_cd = fmax(worst_tr_cd, tr_cd);
    }
    printf("gradient %-30s %3d pts: |G - G_cd6|/|G| <= %.3g; analytic asym %.2g trace %.2g; "
           "cd6 of B (curl, div) %.2g %.2g\n",
           what, npts, worst, worst_asym_an, worst_tr_an, worst_asym_cd, worst_tr_cd);
    CHECK(worst <= 1e-9, "%s: analytic vs central differences %.3g", what, worst);
    CHECK(worst_asym_an <= 1e-13 && worst_tr_an <= 1e-13, "%s: analytic G not symmetric/traceless", what);
    /* the field itself (through differences) is curl- and divergence-free */
    CHECK(worst_asym_cd <= 1e-9 && worst_tr_cd <= 1e-9, "%s: curl/div of B %.3g %.3g", what, worst_asym_cd,
          worst_tr_cd);
}

static void test_gradient(void)
{
    const double zero[3] = { 0, 0, 0 };
    {
        const double h[3] = { 0.025, 0.025, 0.025 }, J[3] = { 0, 1.2, 0 };
        cpd_magnet mag;
        cpd_magnet_field_init(zero, 0.0, h, J, &mag);
        local_ctx ctx = { h, J };
        gradient_case("cube +y, magnet frame", local_field, &ctx, &mag, h, 1, 300, 0.003, 0.08, 0.12);
        gradient_case("cube +y, 0.1-1 mm", local_field, &ctx, &mag, h, 11, 100, 1e-4, 1e-3, 0.03);
        gradient_case("cube +y, far zone", local_field, &ctx, &mag, h, 12, 100, 0.4, 3.0, 2.0);
    }
    {
        const double h[3] = { 0.02, 0.01, 0.005 }, J[3] = { 0.3, -1.1, 0.45 };
        cpd_magnet mag;
        cpd_magnet_field_init(zero, 0.0, h, J, &mag);
        local_ctx ctx = { h, J };
        gradient_case("box, general J, magnet frame", local_field, &ctx, &mag, h, 2, 300, 0.003, 0.08, 0.12);
        gradient_case("box, general J, far zone", local_field, &ctx, &mag, h, 21, 100, 0.2, 3.0, 2.0);
    }
    {
        const double h[3] = { 0.02, 0.01, 0.005 }, J[3] = { -0.7, 0.5, 0.9 };
        const double c[3] = { 0.08, -0.03, 0.01 };
        cpd_magnet mag;
        cpd_magnet_field_init(c, 0.61, h, J, &mag);
        gradient_case("box, tilted 0.61 rad, global", global_field, &mag, &mag, h, 3, 300, 0.003, 0.08, 0.12);
    }
}

/* ---------- 4. far field -> dipole, error order ---------- */

static double dipole_rel_error(const double h[3], const double J[3], const double dir[3], double r)
{
    const double V = 8.0 * h[0] * h[1] * h[2];
    const double p[3] = { r * dir[0], r * dir[1], r * dir[2] };
    const double jr = J[0] * dir[0] + J[1] * dir[1] + J[2] * dir[2];
    /* B_dip = mu0/(4 pi r^3) (3 (m.n) n - m), m = J V / mu0 */
    double Bd[3], B[3];
    for (int i = 0; i < 3; i++)
        Bd[i] = V / (4.0 * M_PI * r * r * r) * (3.0 * jr * dir[i] - J[i]);
    cpd_magnet_field_local(h, J, p, B);
    return diff3(B, Bd) / norm3(Bd);
}

static void far_case(const char *what, const double h[3], const double J[3], double want_order)
{
    double dir[3] = { 0.45, 0.8, -0.39 };
    const double dn = norm3(dir);
    for (int i = 0; i < 3; i++)
        dir[i] /= dn;
    const double size = fmax(h[0], fmax(h[1], h[2]));
    double e_prev = 0.0;
    printf("dipole limit, %s:", what);
    for (int k = 0; k < 4; k++) {
        const double r = size * 4.0 * (double)(1 << k);
        const double e = dipole_rel_error(h, J, dir, r);
        if (k > 0) {
            const double order = log2(e_prev / e);
            printf(" r/size=%g err=%.3g order=%.3f;", r / size, e, order);
            CHECK(fabs(order - want_order) <= 0.15, "%s: observed order %.3f at r/size %g, want %.0f", what,
                  order, r / size, want_order);
        } else {
            printf(" r/size=%g err=%.3g;", r / size, e);
        }
        e_prev = e;
    }
    printf("\n");
    CHECK(e_prev < 1e-2, "%s: far field not dipolar", what);
}

static void test_dipole(void)
{
    /* a general box: the quadrupole of its shape makes the error fall like (size/r)^2 */
    const double hb[3] = { 0.02, 0.01, 0.005 }, Jb[3] = { 0.3, -1.1, 0.45 };
    far_case("box, general J", hb, Jb, 2.0);
    /* a cube has no quadrupole: the first correction is (size/r)^4 */
    const double hc[3] = { 0.025, 0.025, 0.025 }, Jc[3] = { 0, 1.2, 0 };
    far_case("cube +y", hc, Jc, 4.0);
}

/* ---------- 5. global frame: tilt and shift ---------- */

static void test_global_frame(void)
{
    const double h[3] = { 0.02, 0.01, 0.005 }, J[3] = { 0.3, -1.1, 0.45 };
    const double c[3] = { 0.1, -0.05, 0.02 };
    const double psi = 0.37;
    cpd_magnet mag;
    cpd_magnet_field_init(c, psi, h, J, &mag);
    CHECK_NEAR(mag.cos_tilt, cos(psi), 0.0, "cos_tilt");
    CHECK_NEAR(mag.sin_tilt, sin(psi), 0.0, "sin_tilt");
    unsigned long long s = 99;
    double worst_B = 0.0, worst_G = 0.0, worst_shift = 0.0;
    for (int n = 0; n < 200; n++) {
        double q[3];
        random_outside(&s, h, 0.002, 0.1, 0.15, q);
        const double cs = cos(psi), sn = sin(psi);
        const double p[3] = { c[0] + cs * q[0] - sn * q[1], c[1] + sn * q[0] + cs * q[1], c[2] + q[2] };
        double Bl[3], Gl[9], B[3], G[9], Bexp[3], Gexp[9];
        cpd_magnet_field_grad_local(h, J, q, Bl, Gl);
        cpd_magnet_field_grad(&mag, p, B, G);
        /* rotated field of the untilted magnet: B = R B_l, G = R G_l R^T */
        const double R[9] = { cs, -sn, 0, sn, cs, 0, 0, 0, 1 };
        for (int i = 0; i < 3; i++) {
            Bexp[i] = 0.0;
            for (int k = 0; k < 3; k++)
                Bexp[i] += R[3 * i + k] * Bl[k];
        }
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double t = 0.0;
                for (int k = 0; k < 3; k++)
                    for (int l = 0; l < 3; l++)
                        t += R[3 * i + k] * Gl[3 * k + l] * R[3 * j + l];
                Gexp[3 * i + j] = t;
            }
        /* the two routes evaluate at points a rounding apart, ~ 2 eps (|q| + |c|), which
         * moves B (and G) by that over the distance d to the box, and each carries the
         * rounding of the closed form itself (closed_form_tol) */
        const double eps = 2.220446049250313e-16;
        const double bound = closed_form_tol(h, q) + 16.0 * eps * (norm3(q) + norm3(c)) / box_distance(h, q);
        worst_B = fmax(worst_B, diff3(B, Bexp) / norm3(Bexp) / bound);
        worst_G = fmax(worst_G, diff9(G, Gexp) / norm9(Gexp) / bound);
        /* shifting the centre by d shifts the field by d */
        const double d[3] = { -0.031, 0.0173, 0.0041 };
        const double c2[3] = { c[0] + d[0], c[1] + d[1], c[2] + d[2] };
        const double p2[3] = { p[0] + d[0], p[1] + d[1], p[2] + d[2] };
        cpd_magnet mag2;
        cpd_magnet_field_init(c2, psi, h, J, &mag2);
        double B2[3];
        cpd_magnet_field_at(&mag2, p2, B2);
        worst_shift = fmax(worst_shift, diff3(B2, B) / norm3(B) / bound);
    }
    printf("global frame, in units of the rounding bound: tilted vs rotated "
           "local B %.3g, G %.3g; shifted centre %.3g\n",
           worst_B, worst_G, worst_shift);
    CHECK(worst_B <= 1.0 && worst_G <= 1.0, "tilt: B %.3g G %.3g of the bound", worst_B, worst_G);
    CHECK(worst_shift <= 1.0, "shift: %.3g of the bound", worst_shift);

    /* a quarter turn is an independent check of the rotation direction: a +y magnet tilted
     * by +90 deg about z is a -x magnet with its x and y sizes swapped */
    {
        const double hq[3] = { 0.02, 0.01, 0.005 }, Jy[3] = { 0, 1.2, 0 };
        const double hsw[3] = { 0.01, 0.02, 0.005 }, Jmx[3] = { -1.2, 0, 0 };
        const double cq[3] = { 0.05, 0.07, -0.01 };
        cpd_magnet mq, msw;
        cpd_magnet_field_init(cq, M_PI / 2, hq, Jy, &mq);
        cpd_magnet_field_init(cq, 0.0, hsw, Jmx, &msw);
        double worst = 0.0;
        for (int n = 0; n < 50; n++) {
            double q[3];
            random_outside(&s, hsw, 0.002, 0.1, 0.15, q);
            const double p[3] = { cq[0] + q[0], cq[1] + q[1], cq[2] + q[2] };
            double B1[3], B2[3], G1[9], G2[9];
            cpd_magnet_field_grad(&mq, p, B1, G1);
            cpd_magnet_field_grad(&msw, p, B2, G2);
            worst = fmax(worst, fmax(diff3(B1, B2) / norm3(B2), diff9(G1, G2) / norm9(G2)));
        }
        printf("quarter turn of a +y magnet vs a -x magnet with swapped sizes: %.3g\n", worst);
        CHECK(worst <= 1e-12, "quarter turn: %.3g", worst);
    }
}

/* ---------- 6. mirror symmetries of a +y cube ---------- */

static void test_symmetry(void)
{
    const double h[3] = { 0.025, 0.025, 0.025 }, J[3] = { 0, 1.2, 0 };
    unsigned long long s = 7;
    double worst = 0.0;
    for (int n = 0; n < 300; n++) {
        double p[3], B[3], Bx[3], Bz[3], By[3];
        random_outside(&s, h, 1e-4, 0.1, 0.12, p);
        const double px[3] = { -p[0], p[1], p[2] }, pz[3] = { p[0], p[1], -p[2] };
        const double py[3] = { p[0], -p[1], p[2] };
        cpd_magnet_field_local(h, J, p, B);
        cpd_magnet_field_local(h, J, px, Bx);
        cpd_magnet_field_local(h, J, pz, Bz);
        cpd_magnet_field_local(h, J, py, By);
        const double nb = norm3(B);
        /* x -> -x: Bx odd, By and Bz even; z -> -z: Bz odd; y -> -y (the pole axis): By even,
         * Bx and Bz odd */
        const double e = fmax(fmax(fabs(Bx[0] + B[0]), fmax(fabs(Bx[1] - B[1]), fabs(Bx[2] - B[2]))),
                              fmax(fmax(fabs(Bz[0] - B[0]), fmax(fabs(Bz[1] - B[1]), fabs(Bz[2] + B[2]))),
                                   fmax(fabs(By[0] + B[0]), fmax(fabs(By[1] - B[1]), fabs(By[2] + B[2])))));
        worst = fmax(worst, e / nb);
    }
    /* on the mirror planes themselves the odd components vanish */
    double worst_plane = 0.0;
    for (int n = 0; n < 100; n++) {
        double p[3], B[3];
        random_outside(&s, h, 1e-4, 0.1, 0.12, p);
        p[0] = 0.0;
        if (box_distance(h, p) < 1e-4)
            continue;
        cpd_magnet_field_local(h, J, p, B);
        worst_plane = fmax(worst_plane, fabs(B[0]) / norm3(B));
        p[0] = 0.01, p[2] = 0.0;
        if (box_distance(h, p) < 1e-4)
            continue;
        cpd_magnet_field_local(h, J, p, B);
        worst_plane = fmax(worst_plane, fabs(B[2]) / norm3(B));
    }
    printf("mirror symmetry of the +y cube: worst %.3g, odd components on the planes %.3g (relative)\n",
           worst, worst_plane);
    CHECK(worst <= 1e-13, "mirror symmetry %.3g", worst);
    CHECK(worst_plane <= 1e-13, "odd components on the mirror planes %.3g", worst_plane);
}

/* ---------- 7. face planes and edge-extension lines ---------- */

static void test_singular_lines(void)
{
    const double h[3] = { 0.02, 0.01, 0.005 }, J[3] = { 0.3, -1.1, 0.45 };
    const double a = h[0], b = h[1], c = h[2];
    /* points in face planes (one coordinate = +-half size) and on edge-extension lines
     * (two coordinates), outside the box */
    const double pts[][3] = {
        { a, 0.0, c + 0.002 },
        { a, b + 0.003, 0.0 },
        { -a, -b - 0.01, 0.001 },
        { 0.003, b, c + 0.004 },
        { a + 0.01, b, 0.002 },
        { 0.0, -b, -c - 0.001 },
        { a, b, c + 0.001 },
        { a, b, -c - 0.02 },
        { -a, b, 0.3 },
        { a, -b - 0.002, c },
        { a + 0.005, b, c },
        { -a, b + 0.001, -c },
        { a, b + 1e-6, c + 1e-6 },
        { a + 1e-4, b, c },
        { a, b, c + 0.5 },
        { 1.0, b, c },
    };
    const int npts = (int)(sizeof pts / sizeof pts[0]);
    const double delta = 1e-9;
    double worst_lin = 0.0, worst_ld = 0.0;
    for (int n = 0; n < npts; n++) {
        const double *p = pts[n];
        double B[3], G[9], Bf[3], Bld[3];
        cpd_magnet_field_grad_local(h, J, p, B, G);
        cpd_magnet_field_local(h, J, p, Bf);
        CHECK(finite3(B) && finite9(G) && finite3(Bf), "point %d (%g,%g,%g): not finite", n, p[0], p[1],
              p[2]);
        /* continuity: the value 1e-9 m away, on either side and along every axis, is the
         * value on the line plus G delta (to the rounding of B) */
        const double nb = norm3(B), ng = norm9(G), dist = box_distance(h, p);
        const double eps = 2.220446049250313e-16;
        /* residual of the linearization: rounding of B plus delta^2 |B''|, |B''| ~ |G| / dist */
        const double tol = 64.0 * eps * (nb + ng * delta) + 2.0 * delta * delta * ng / dist;
        for (int j = 0; j < 3; j++)
            for (int sgn = -1; sgn <= 1; sgn += 2) {
                double q[3] = { p[0], p[1], p[2] }, Bq[3], lin[3];
                q[j] += sgn * delta;
                cpd_magnet_field_local(h, J, q, Bq);
                for (int i = 0; i < 3; i++)
                    lin[i] = B[i] + G[3 * i + j] * (q[j] - p[j]);
                worst_lin = fmax(worst_lin, diff3(Bq, lin) / tol);
            }
        /* a nearby generic point against the term-by-term long-double sum (that sum is
         * NaN on the lines themselves) */
        const double q[3] = { p[0] + 3.1e-7, p[1] - 2.3e-7, p[2] + 1.7e-7 };
        double Bq[3];
        cpd_magnet_field_local(h, J, q, Bq);
        field_naive_ld(h, J, q, Bld);
        worst_ld = fmax(worst_ld, diff3(Bq, Bld) / norm3(Bld));
    }
    printf("face planes / edge lines (%d points): B(p +- 1e-9 m e_j) - B(p) - G dp: %.3g of the "
           "bound; nearby vs long double %.3g\n",
           npts, worst_lin, worst_ld);
    CHECK(worst_lin <= 1.0, "continuity across face planes / edge lines: %.3g of the bound", worst_lin);
    CHECK(worst_ld <= 1e-11, "near the lines vs long double %.3g", worst_ld);

    /* limits onto an edge-extension line: the value at distance d -> the value on the line */
    {
        const double p[3] = { a, b, c + 0.003 };
        double B0[3], G0[9], Bd[3];
        cpd_magnet_field_grad_local(h, J, p, B0, G0);
        double worst = 0.0;
        for (int k = 3; k <= 15; k += 2) {
            const double d = pow(10.0, -k);
            const double q[3] = { a + 0.6 * d, b - 0.8 * d, c + 0.003 };
            cpd_magnet_field_local(h, J, q, Bd);
            /* |B(q) - B(p)| <= |G| d (plus rounding): the limit is the value on the line */
            worst = fmax(worst, diff3(Bd, B0) / (norm9(G0) * d + 64.0 * 2.220446049250313e-16 * norm3(B0)));
        }
        CHECK(worst <= 1.0, "approach to the edge line: %.3g of |G| d", worst);
    }
}

/* ---------- 8. mean value property over a ball (docs/model.md §6) ---------- */

/* Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n) */
static void gauss_legendre(int n, double *x, double *w)
{
    for (int i = 0; i < n; i++) {
        double t = cos(M_PI * (i + 0.75) / (n + 0.5)), dp = 1.0;
        for (int it = 0; it < 100; it++) {
            double p0 = 1.0, p1 = t;
            for (int k = 2; k <= n; k++) {
                const double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (t * p1 - p0) / (t * t - 1.0);
            const double dt = p1 / dp;
            t -= dt;
            if (fabs(dt) < 1e-16)
                break;
        }
        x[i] = t;
        w[i] = 2.0 / ((1.0 - t * t) * dp * dp);
    }
}

static void test_mean_value(void)
{
    const double h[3] = { 0.025, 0.025, 0.025 }, J[3] = { 0.2, 1.2, -0.3 };
    const double c0[3] = { 0.03, -0.02, 0.01 };
    const double psi = 0.2;
    cpd_magnet mag;
    cpd_magnet_field_init(c0, psi, h, J, &mag);
    /* a ball of radius R whose surface is 1 cm from the magnet (the paper's gap) */
    const double R = 0.015;
    double dir[3] = { 0.6, 0.7, 0.2 };
    const double dn = norm3(dir);
    for (int i = 0; i < 3; i++)
        dir[i] /= dn;
    double ctr[3];
    double lo = 0.0, hi = 1.0;
    for (int it = 0; it < 200; it++) { /* bisection: ball surface at 0.01 from the box */
        const double t = 0.5 * (lo + hi);
        for (int i = 0; i < 3; i++)
            ctr[i] = c0[i] + t * dir[i];
        if (cpd_magnet_field_distance(&mag, ctr) > R + 0.01)
            hi = t;
        else
            lo = t;
    }
    const double M[3] = { 1e5, -2e5, 3e4 }; /* a fixed uniform M [A/m] */
    const double V = 4.0 / 3.0 * M_PI * R * R * R;
    double Bc[3], Gc[9], Fc[3];
    cpd_magnet_field_grad(&mag, ctr, Bc, Gc);
    for (int i = 0; i < 3; i++)
        Fc[i] = V * (M[0] * Gc[3 * i] + M[1] * Gc[3 * i + 1] + M[2] * Gc[3 * i + 2]);
    /* Gauss-Legendre in r and cos(gamma), trapezoid in phi, at two resolutions: the
     * quadrature error must fall (spectral convergence) to a small final value */
    static const int res[2][3] = { { 8, 12, 24 }, { 16, 24, 48 } };
    double eF[2], eT[2];
    for (int lev = 0; lev < 2; lev++) {
        const int nr = res[lev][0], nc = res[lev][1], nphi = res[lev][2];
        double xr[32], wr[32], xc[32], wc[32];
        gauss_legendre(nr, xr, wr);
        gauss_legendre(nc, xc, wc);
        double F[3] = { 0, 0, 0 }, T[3] = { 0, 0, 0 }, wsum = 0.0;
        for (int ir = 0; ir < nr; ir++) {
            const double r = 0.5 * R * (xr[ir] + 1.0), wrr = 0.5 * R * wr[ir] * r * r;
            for (int ic = 0; ic < nc; ic++) {
                const double ct = xc[ic], st = sqrt(1.0 - ct * ct);
                for (int ip = 0; ip < nphi; ip++) {
                    const double ph = 2.0 * M_PI * ip / nphi, wgt = wrr * wc[ic] * (2.0 * M_PI / nphi);
                    const double off[3] = { r * st * cos(ph), r * st * sin(ph), r * ct };
                    const double p[3] = { ctr[0] + off[0], ctr[1] + off[1], ctr[2] + off[2] };
                    double B[3], G[9], f[3];
                    cpd_magnet_field_grad(&mag, p, B, G);
                    for (int i = 0; i < 3; i++)
                        f[i] = M[0] * G[3 * i] + M[1] * G[3 * i + 1] + M[2] * G[3 * i + 2];
                    for (int i = 0; i < 3; i++)
                        F[i] += wgt * f[i];
                    T[0] += wgt * (off[1] * f[2] - off[2] * f[1]);
                    T[1] += wgt * (off[2] * f[0] - off[0] * f[2]);
                    T[2] += wgt * (off[0] * f[1] - off[1] * f[0]);
                    wsum += wgt;
                }
            }
        }
        CHECK(fabs(wsum - V) <= 1e-13 * V, "quadrature volume");
        eF[lev] = diff3(F, Fc) / norm3(Fc);
        eT[lev] = norm3(T) / (R * norm3(Fc));
        printf("mean value over a ball (R %g, 1 cm gap, %dx%dx%d nodes): |F - V (M.grad)B(c)|/|F| %.3g, "
               "|torque about c|/(R|F|) %.3g\n",
               R, nr, nc, nphi, eF[lev], eT[lev]);
    }
    CHECK(eF[1] <= 1e-11 && eF[1] < 0.1 * eF[0], "mean value property %.3g (coarse %.3g)", eF[1], eF[0]);
    CHECK(eT[1] <= 1e-11 && eT[1] < 0.1 * eT[0], "torque about the ball centre %.3g (coarse %.3g)", eT[1],
          eT[0]);
}

/* ---------- 9. batched = scalar, field-only = field+grad ---------- */

static void test_batched(void)
{
    const double h[3] = { 0.02, 0.01, 0.005 }, J[3] = { 0.3, -1.1, 0.45 };
    const double c[3] = { 0.01, 0.02, -0.005 };
    cpd_magnet mag;
    cpd_magnet_field_init(c, -0.4, h, J, &mag);
    enum { N = 23 };
    double p[3 * N], B[3 * N], G[9 * N];
    unsigned long long s = 4242;
    for (int n = 0; n < N; n++) {
        double q[3];
        random_outside(&s, h, 1e-4, 0.1, 0.12, q);
        for (int i = 0; i < 3; i++)
            p[3 * n + i] = q[i] + c[i];
    }
    p[3 * 5 + 0] = p[3 * 6 + 0]; /* not all lanes alike */
    int same = 1;
    for (int len = 1; len <= N; len += 3) {
        cpd_magnet_field_grad_n(&mag, len, p, B, G);
        for (int n = 0; n < len; n++) {
            double b1[3], g1[9], b2[3];
            cpd_magnet_field_grad(&mag, p + 3 * n, b1, g1);
            cpd_magnet_field_at(&mag, p + 3 * n, b2);
            if (memcmp(b1, B + 3 * n, sizeof b1) != 0 || memcmp(g1, G + 9 * n, sizeof g1) != 0 ||
                memcmp(b2, b1, sizeof b1) != 0)
                same = 0;
        }
    }
    CHECK(same, "batched and single-point results are not bit-identical");
    /* n = 0 writes nothing */
    double sentinel = 12.5;
    cpd_magnet_field_grad_n(&mag, 0, p, &sentinel, &sentinel);
    CHECK(sentinel == 12.5, "n = 0 wrote output");
}

/* ---------- 9b. the single-axis path = the generic path, value for value ---------- */

static void test_axis_path(void)
{
    const double h[3] = { 0.025, 0.02, 0.0125 }, c[3] = { 0.08, -0.15, 0.0 };
    const double tilts[2] = { 0.0, 0.37 };
    enum { N = 61 };
    double p[3 * N], B1[3 * N], G1[9 * N], B2[3 * N], G2[9 * N];
    unsigned long long s = 777;
    for (int n = 0; n < N; n++) {
        double q[3];
        random_outside(&s, h, 1e-4, 0.3, 0.5, q); /* some beyond 8 half diagonals: quadrature */
        if (n % 7 == 0)
            q[2] = 0.0; /* the mid plane, where sums vanish */
        if (n % 11 == 0)
            q[0] = 0.0;
        for (int i = 0; i < 3; i++)
            p[3 * n + i] = q[i] + c[i];
    }
    p[3 * 3] = c[0] + 3.0, p[3 * 3 + 1] = c[1], p[3 * 3 + 2] = c[2]; /* far for sure */
    int set = 1, equal = 1;
    for (int a = 0; a < 3; a++)
        for (int sg = -1; sg <= 1; sg += 2)
            for (int t = 0; t < 2; t++) {
                double J[3] = { 0, 0, 0 };
                J[a] = 1.2 * sg;
                cpd_magnet fast, slow;
                cpd_magnet_field_init(c, tilts[t], h, J, &fast);
                slow = fast;
                slow.fast_axis = 0;
                set = set && fast.fast_axis == a + 1 && fast.untilted == (t == 0);
                cpd_magnet_field_grad_n(&fast, N, p, B1, G1);
                cpd_magnet_field_grad_n(&slow, N, p, B2, G2);
                for (int i = 0; i < 3 * N; i++) /* == : a zero may carry the other sign */
                    equal = equal && B1[i] == B2[i];
                for (int i = 0; i < 9 * N; i++)
                    equal = equal && G1[i] == G2[i];
            }
    CHECK(set, "cpd_magnet_field_init did not select the single-axis path");
    CHECK(equal, "the single-axis path differs from the generic path");
    const double J3[3] = { 0.3, 1.0, 0.0 };
    cpd_magnet mix;
    cpd_magnet_field_init(c, 0.0, h, J3, &mix);
    CHECK(mix.fast_axis == 0, "J with two components took the single-axis path");
}

/* ---------- 10. contains / distance ---------- */

static void test_contains_distance(void)
{
    /* dyadic sizes and centre: the surface point is exactly representable */
    const double h[3] = { 0.03125, 0.015625, 0.0078125 }, J[3] = { 0, 1.2, 0 };
    const double c[3] = { 0.25, 0.5, 0.0 };
    cpd_magnet m0, mt;
    cpd_magnet_field_init(c, 0.0, h, J, &m0);
    cpd_magnet_field_init(c, M_PI / 2, h, J, &mt);
    const double in[3] = { 0.25 + 0.03, 0.5 - 0.015, 0.007 };
    const double face[3] = { 0.25 + 0.03125, 0.5, 0.0078125 };
    const double out1[3] = { 0.25 + 0.04125, 0.5, 0.0 };
    const double outc[3] = { 0.25 + 0.03125 + 0.003, 0.5 + 0.015625 + 0.004, 0.0 };
    const double outk[3] = { 0.25 - 0.03125 - 0.001, 0.5 - 0.015625 - 0.002, -0.0078125 - 0.002 };
    CHECK(cpd_magnet_field_contains(&m0, in) == 1, "inside point");
    CHECK(cpd_magnet_field_contains(&m0, face) == 1, "surface point counts as contained");
    CHECK(cpd_magnet_field_contains(&m0, out1) == 0, "outside point");
    CHECK_NEAR(cpd_magnet_field_distance(&m0, in), 0.0, 0.0, "distance inside");
    CHECK_NEAR(cpd_magnet_field_distance(&m0, face), 0.0, 0.0, "distance on the surface");
    CHECK_NEAR(cpd_magnet_field_distance(&m0, out1), 0.01, 1e-15, "distance to a face");
    CHECK_NEAR(cpd_magnet_field_distance(&m0, outc), 0.005, 1e-15, "distance to an edge (3-4-5)");
    CHECK_NEAR(cpd_magnet_field_distance(&m0, outk), sqrt(1e-6 + 4e-6 + 4e-6), 1e-15, "distance to a corner");
    /* tilted by 90 deg: the body's long side now lies along global y */
    const double ty_in[3] = { 0.25 + 0.015, 0.5 + 0.03, 0.0 };
    const double ty_out[3] = { 0.25 + 0.025, 0.5 + 0.01, 0.0 };
    CHECK(cpd_magnet_field_contains(&mt, ty_in) == 1, "tilted: inside");
    CHECK(cpd_magnet_field_contains(&mt, ty_out) == 0, "tilted: outside");
    CHECK_NEAR(cpd_magnet_field_distance(&mt, ty_out), 0.025 - 0.015625, 1e-14, "tilted: distance");
}

int main(void)
{
    test_reference();
    test_naive_random();
    test_gradient();
    test_dipole();
    test_global_frame();
    test_symmetry();
    test_singular_lines();
    test_mean_value();
    test_batched();
    test_axis_path();
    test_contains_distance();
    return check_exit("test_magnet_field");
}
