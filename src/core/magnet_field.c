/* Field of a uniformly magnetized cuboid and its analytic gradient (docs/model.md §4, §6).
 *
 * The corrected closed form of docs/model.md §6 (eq:engel_field as corrected there), with
 * X = x - s1 a, Y = y - s2 b, Z = z - s3 c, G = |(X,Y,Z)|, S = s1 s2 s3:
 *
 *   B = 1/(4 pi) [ A_x  L_z  L_y ]
 *                [ L_z  A_y  L_x ] J,   A_x = sum S atan(Y Z / (X G)),  L_z = sum S ln(G - Z),
 *                [ L_y  L_x  A_z ]      (A_y, A_z, L_x, L_y cyclically).
 *
 * Evaluation (all of it exact rewrites of that sum, chosen for stability and speed):
 *
 * - logs: for a point with coordinate w >= 0 the term ln(G - W) is replaced by
 *   -ln(G + W) (docs/model.md §6: the difference ln(G^2 - W^2) does not depend on the sign
 *   of the corner, so it cancels in the signed sum), ln(G - W) is kept for w < 0.
 *   With sigma = sign(w) the term is -sigma ln(f), f = G + sigma W.  f can still be a
 *   difference G - |W| (only for the corner with s = sigma when |w| < half size); that
 *   one is written f = R/(G + |W|), R the sum of the other two squares, so no factor
 *   ever suffers cancellation.  The eight signed logs are one log of a ratio of
 *   products, sum S ln f = ln(prod_{S>0} f / prod_{S<0} f): 3 logs per point, not 24.
 *   The ratio is formed to a few ulp, so the absolute error of L is a few ulp, no
 *   worse than the naive sum.
 * - arctans: atan(u / v) = arg(v + i u) for v >= 0 (flip both signs if v < 0), and a
 *   signed sum of args is the arg of a product of complex numbers (conjugated where
 *   S < 0).  Factors are paired along z first (a pair of right-half-plane numbers
 *   cannot wrap), then the four pairs are multiplied with a winding count, then one
 *   atan2 per component: 3 atan2 per point, not 24.  A zero denominator gives the
 *   factor (0, u) = +-pi/2; 0/0 gives the factor (1, 0) = 0, as docs/model.md §6 prescribes.
 * - gradient: the tensor of derivatives of the matrix above is fully symmetric and
 *   traceless (B = -grad of a harmonic scalar potential, linear in J), so 7 sums fix
 *   all 18 derivatives:
 *     dL_z/dz = dL_y/dy = dL_x/dx = -sum S / G                        (q)
 *     dL_z/dx = -sigma_z sum S X / (G f_z), dL_z/dy likewise with Y   (d/dX ln f = X / (G f))
 *     dL_y/dx, dL_y/dz, dL_x/dy, dL_x/dz likewise
 *   and dA_x/dy = dL_z/dx, dA_x/dz = dL_y/dx, dA_x/dx = -(dL_z/dy + dL_y/dz)
 *   (curl B = 0 and div B = 0 for J along x), cyclically for A_y, A_z.  1/G and the
 *   three 1/f of a corner come from one division of their product.
 *
 * The kernel runs on blocks of CPD_FIELD_LANES points in structure-of-arrays form in a
 * `#pragma omp simd` loop (the file is compiled with -fopenmp-simd -fno-math-errno),
 * so gcc vectorizes it across points, calling glibc's vector log (libmvec); atan2 is
 * inline (kernel_atan2).  Single-point calls go through the same block kernel (the
 * point repeated in every lane), so a point gets bit-identical results whether it is
 * evaluated alone or in a batch, and B from the field-only kernel equals B from the
 * field+gradient kernel.  Far from the magnet a quadrature replaces the closed form
 * (see far_sums).
 *
 * Range: products of up to eight lengths are formed, so |p| and the sizes must stay
 * well inside 1e18 m (and above 1e-18 m from an edge) to avoid over/underflow. */
#include "curiepend/magnet_field.h"

#include <math.h>
#include <stddef.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* glibc declares its vector variants only under -ffast-math; the functions are
 * always there (libm.so pulls in libmvec), so declare them here for the kernel. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__GLIBC__) && \
    !defined(__FAST_MATH__) && (__GNUC__ >= 6) &&                                            \
    (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 35))
extern double log(double) __attribute__((__simd__("notinbranch")));
#endif

#define CPD_FIELD_LANES 4 /* points per kernel block */

/* the corner loops must be unrolled before vectorization, so that gcc vectorizes the
 * loop over the lanes of a block and not these (the pragma is gcc's; others ignore it) */
#if defined(__GNUC__) && !defined(__clang__)
#define CPD_UNROLL2 _Pragma("GCC unroll 2")
#else
#define CPD_UNROLL2
#endif

/* per-point sums the kernel produces (structure of arrays, one row per quantity) */
enum {
    SUM_AX,
    SUM_AY,
    SUM_AZ, /* arctan sums */
    SUM_LX,
    SUM_LY,
    SUM_LZ, /* log sums */
    SUM_Q,  /* dL_x/dx = dL_y/dy = dL_z/dz */
    SUM_LZX,
    SUM_LZY, /* dL_z/dx, dL_z/dy */
    SUM_LYX,
    SUM_LYZ, /* dL_y/dx, dL_y/dz */
    SUM_LXY,
    SUM_LXZ, /* dL_x/dy, dL_x/dz */
    SUM_FIELD_COUNT = SUM_Q,
    SUM_COUNT = SUM_LXZ + 1
};

/* a complex number for the arctan sums */
typedef struct cplx {
    double re, im;
} cplx;

/* one arctan factor atan(u / v) = arg(|v|, u sign v); the caller passes re = |v| and
 * im = u sign v.  0/0 -> (1, 0), i.e. 0 (docs/model.md §6); a zero re alone gives +-pi/2. */
static inline __attribute__((always_inline)) cplx arg_factor(double re, double im)
{
    const cplx f = { (re + fabs(im) == 0.0) ? 1.0 : re, im };
    return f;
}

/* a pair of factors whose S differ in sign: p conj(q), or its conjugate when the first
 * S < 0.  Both lie in the closed right half plane, so the pair's arg is the difference
 * of theirs without wrapping, and the sign of its im is exact (a sum of products of
 * equal signs), so +-pi come out with the right sign. */
static inline __attribute__((always_inline)) cplx arg_pair(cplx p, cplx q, int first_pos)
{
    const double re = p.re * q.re + p.im * q.im;
    const double im = p.im * q.re - p.re * q.im;
    const cplx r = { re, first_pos ? im : -im };
    return r;
}

/* running product of pairs with its winding count, in quarter turns */
typedef struct arg_acc {
    double re, im, quarter_turns;
} arg_acc;

/* multiply by f (arg in [-pi, pi]); the arg of the product wraps past +-pi exactly when
 * both factors' ims have one sign and the product's the other.  With sign values
 * sp, sf, sn = +-1 (the sign bits atan2 reads at the end, signed zeros included) the
 * turn is (sp + sf)(1 - sp sn)/4: +1 for (+,+,-), -1 for (-,-,+), else 0; no selects. */
static inline __attribute__((always_inline)) void arg_mul(arg_acc *p, cplx f)
{
    const double nre = p->re * f.re - p->im * f.im;
    const double nim = p->re * f.im + p->im * f.re;
    const double sp = copysign(1.0, p->im), sf = copysign(1.0, f.im), sn = copysign(1.0, nim);
    p->quarter_turns += (sp + sf) * (1.0 - sp * sn);
    p->re = nre;
    p->im = nim;
}

/* atan2(y, x) in (-pi, pi], inline so that it vectorizes with the rest of the kernel
 * (glibc's vector atan2 costs more than the whole field otherwise).  Cephes' atan:
 * reduce |y|/|x| to [0, 0.66] via pi/2 - atan(1/t) or pi/4 + atan((t-1)/(t+1)), then
 * t + t^3 P(t^2)/Q(t^2); relative error ~1e-16.  Signed zeros and x < 0 as atan2:
 * the sign of y picks +-pi.  (0, 0) never reaches it (factors are never 0). */
static inline __attribute__((always_inline)) double kernel_atan2(double y, double x)
{
    static const double T3P8 = 2.41421356237309504880; /* tan(3 pi/8) */
    static const double MOREBITS = 6.123233995736765886130e-17;
    const double ax = fabs(x), ay = fabs(y);
    const int big = ay > T3P8 * ax, mid = !big && ay > 0.66 * ax;
    const double num = big ? -ax : (mid ? ay - ax : ay);
    const double den = big ? ay : (mid ? ay + ax : ax);
    const double base = big ? 0.5 * M_PI : (mid ? 0.25 * M_PI : 0.0);
    const double extra = big ? MOREBITS : (mid ? 0.5 * MOREBITS : 0.0);
    const double t = num / den, z = t * t;
    const double P =
        (((-8.750608600031904122785e-1 * z - 1.615753718733365076637e1) * z - 7.500855792314704667340e1) * z -
         1.228866684490136173410e2) *
            z -
        6.485021904942025371773e1;
    const double Q =
        ((((z + 2.485846490142306297962e1) * z + 1.650270098316988542046e2) * z + 4.328810604912902668951e2) *
             z +
         4.853903996359136964868e2) *
            z +
        1.945506571482613964425e2;
    const double first = base + (t * (z * P / Q) + t + extra); /* atan(|y|/|x|) in [0, pi/2] */
    const double half = x < 0.0 || (x == 0.0 && copysign(1.0, x) < 0.0) ? M_PI - first : first;
    return copysign(half, y);
}

static inline __attribute__((always_inline)) double arg_value(const arg_acc *p)
{
    return kernel_atan2(p->im, p->re) + 0.5 * M_PI * p->quarter_turns;
}

/* the arctan sum from its four pairs (index pairs 00, 01, 10, 11 of the outer two axes) */
static inline __attribute__((always_inline)) double arg_sum(cplx p00, cplx p01, cplx p10, cplx p11)
{
    arg_acc acc = { p00.re, p00.im, 0.0 };
    arg_mul(&acc, p01);
    arg_mul(&acc, p10);
    arg_mul(&acc, p11);
    return arg_value(&acc);
}

/* per-axis data of one point */
typedef struct axis_data {
    double W[2];     /* w - s h for s = +1 (index 0) and s = -1 (index 1) */
    double W2[2];    /* squares */
    double absW[2];  /* |W| */
    double sgnW[2];  /* copysign(1, W) */
    double sigma;    /* sign(w), +1 for w >= 0 */
    double wrong[2]; /* 1: G + sigma W = G - |W| would cancel, use R / (G + |W|); else 0 */
} axis_data;

static inline __attribute__((always_inline)) axis_data axis_setup(double w, double h)
{
    axis_data d;
    d.W[0] = w - h;
    d.W[1] = w + h;
    CPD_UNROLL2
    for (int s = 0; s < 2; s++) {
        d.W2[s] = d.W[s] * d.W[s];
        d.absW[s] = fabs(d.W[s]);
        d.sgnW[s] = copysign(1.0, d.W[s]);
    }
    d.sigma = w >= 0.0 ? 1.0 : -1.0;
    /* sigma W < 0 only for the corner s = sigma, and only when |w| < h */
    d.wrong[0] = (fabs(w) < h && w >= 0.0) ? 1.0 : 0.0;
    d.wrong[1] = (fabs(w) < h && w < 0.0) ? 1.0 : 0.0;
    return d;
}

/* accumulators of the log and gradient sums of one point */
typedef struct sums_acc {
    double num[3], den[3]; /* log ratio products for L_x, L_y, L_z */
    double d[7];           /* gradient sums, order SUM_Q .. SUM_LXZ */
} sums_acc;

/* the log and gradient terms of corner (i, j, k) (index s = +1 / -1 per axis), S = s1 s2 s3 */
static inline __attribute__((always_inline)) void corner_logs(sums_acc *acc, const axis_data *ax,
                                                              const axis_data *ay, const axis_data *az, int i,
                                                              int j, int k, double G, int grad)
{
    const int S_pos = ((i + j + k) & 1) == 0;
    const double X2 = ax->W2[i], Y2 = ay->W2[j], Z2 = az->W2[k];

    /* f = fn / fd for each axis (see the file comment) */
    const double tx = G + ax->absW[i], ty = G + ay->absW[j], tz = G + az->absW[k];
    const double fnx = ax->wrong[i] != 0.0 ? Y2 + Z2 : tx, fdx = ax->wrong[i] != 0.0 ? tx : 1.0;
    const double fny = ay->wrong[j] != 0.0 ? X2 + Z2 : ty, fdy = ay->wrong[j] != 0.0 ? ty : 1.0;
    const double fnz = az->wrong[k] != 0.0 ? X2 + Y2 : tz, fdz = az->wrong[k] != 0.0 ? tz : 1.0;
    if (S_pos) {
        acc->num[0] *= fnx, acc->den[0] *= fdx;
        acc->num[1] *= fny, acc->den[1] *= fdy;
        acc->num[2] *= fnz, acc->den[2] *= fdz;
    } else {
        acc->num[0] *= fdx, acc->den[0] *= fnx;
        acc->num[1] *= fdy, acc->den[1] *= fny;
        acc->num[2] *= fdz, acc->den[2] *= fnz;
    }

    if (grad) {
        /* 1/G and 1/(G f) = fd / (G fn) from one division */
        const double X = ax->W[i], Y = ay->W[j], Z = az->W[k];
        const double nxy = fnx * fny, nyz = fny * fnz, nxz = fnx * fnz;
        const double inv = 1.0 / (G * fnx * nyz);
        const double inv_G = fnx * nyz * inv;
        const double gx = fdx * nyz * inv; /* 1/(G f_x) */
        const double gy = fdy * nxz * inv;
        const double gz = fdz * nxy * inv;
        if (S_pos) {
            acc->d[0] += inv_G;
            acc->d[1] += X * gz, acc->d[2] += Y * gz;
            acc->d[3] += X * gy, acc->d[4] += Z * gy;
            acc->d[5] += Y * gx, acc->d[6] += Z * gx;
        } else {
            acc->d[0] -= inv_G;
            acc->d[1] -= X * gz, acc->d[2] -= Y * gz;
            acc->d[3] -= X * gy, acc->d[4] -= Z * gy;
            acc->d[5] -= Y * gx, acc->d[6] -= Z * gx;
        }
    }
}

/* the sums of one point; o[q * CPD_FIELD_LANES] receives quantity q */
static inline __attribute__((always_inline)) void point_sums(double x, double y, double z, double a, double b,
                                                             double c, int grad, int axis, double *o)
{
    /* J along one axis needs one arctan sum, two logs and five gradient sums (file
     * comment); the others are skipped, the ones computed are the same operations */
    const int want_ax = axis < 0 || axis == 0, want_ay = axis < 0 || axis == 1,
              want_az = axis < 0 || axis == 2;
    const int want_lx = axis != 0, want_ly = axis != 1, want_lz = axis != 2;
    const axis_data ax = axis_setup(x, a), ay = axis_setup(y, b), az = axis_setup(z, c);
    double G[2][2][2];
    CPD_UNROLL2
    for (int i = 0; i < 2; i++)
        CPD_UNROLL2
    for (int j = 0; j < 2; j++)
        CPD_UNROLL2
    for (int k = 0; k < 2; k++)
        G[i][j][k] = sqrt(ax.W2[i] + ay.W2[j] + az.W2[k]);

    sums_acc acc = { .num = { 1.0, 1.0, 1.0 }, .den = { 1.0, 1.0, 1.0 }, .d = { 0.0 } };
    CPD_UNROLL2
    for (int i = 0; i < 2; i++)
        CPD_UNROLL2
    for (int j = 0; j < 2; j++)
        CPD_UNROLL2
    for (int k = 0; k < 2; k++)
        corner_logs(&acc, &ax, &ay, &az, i, j, k, G[i][j][k], grad);

    /* arctan sums: factors (|X| G, sign(X) Y Z) etc., paired over k (S alternates in k) */
    cplx px[2][2], py[2][2], pz[2][2];
    CPD_UNROLL2
    for (int i = 0; i < 2; i++)
        CPD_UNROLL2
    for (int j = 0; j < 2; j++) {
        const int first_pos = ((i + j) & 1) == 0; /* S of corner (i, j, 0) > 0 */
        cplx fx[2], fy[2], fz[2];
        CPD_UNROLL2
        for (int k = 0; k < 2; k++) {
            const double g = G[i][j][k];
            fx[k] = arg_factor(ax.absW[i] * g, ax.sgnW[i] * (ay.W[j] * az.W[k]));
            fy[k] = arg_factor(ay.absW[j] * g, ay.sgnW[j] * (ax.W[i] * az.W[k]));
            fz[k] = arg_factor(az.absW[k] * g, az.sgnW[k] * (ax.W[i] * ay.W[j]));
        }
        px[i][j] = arg_pair(fx[0], fx[1], first_pos);
        py[i][j] = arg_pair(fy[0], fy[1], first_pos);
        pz[i][j] = arg_pair(fz[0], fz[1], first_pos);
    }

    const int L = CPD_FIELD_LANES;
    if (want_ax)
        o[SUM_AX * L] = arg_sum(px[0][0], px[0][1], px[1][0], px[1][1]);
    if (want_ay)
        o[SUM_AY * L] = arg_sum(py[0][0], py[0][1], py[1][0], py[1][1]);
    if (want_az)
        o[SUM_AZ * L] = arg_sum(pz[0][0], pz[0][1], pz[1][0], pz[1][1]);
    /* term -sigma ln f summed with S */
    if (want_lx)
        o[SUM_LX * L] = -ax.sigma * log(acc.num[0] / acc.den[0]);
    if (want_ly)
        o[SUM_LY * L] = -ay.sigma * log(acc.num[1] / acc.den[1]);
    if (want_lz)
        o[SUM_LZ * L] = -az.sigma * log(acc.num[2] / acc.den[2]);
    if (grad) {
        o[SUM_Q * L] = -acc.d[0];
        if (want_lz) {
            o[SUM_LZX * L] = -az.sigma * acc.d[1];
            o[SUM_LZY * L] = -az.sigma * acc.d[2];
        }
        if (want_ly) {
            o[SUM_LYX * L] = -ay.sigma * acc.d[3];
            o[SUM_LYZ * L] = -ay.sigma * acc.d[4];
        }
        if (want_lx) {
            o[SUM_LXY * L] = -ax.sigma * acc.d[5];
            o[SUM_LXZ * L] = -ax.sigma * acc.d[6];
        }
    }
}

/* a block of CPD_FIELD_LANES points (magnet frame) -> sums[SUM_COUNT][LANES] */
/* On x86-64 the block kernels are also built for AVX2 and picked at load time (an
 * ifunc): 4 lanes per instruction and 3-operand forms make them ~2.6x faster, the
 * binary still runs on any x86-64.  No FMA: the arithmetic is the same IEEE operations
 * in both builds; only glibc's vector log (its SSE or AVX2 variant) may differ in the
 * last bit between machines with and without AVX2.  -DCPD_FIELD_NO_CLONES turns it off. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) && \
    !defined(CPD_FIELD_NO_CLONES)
#define CPD_FIELD_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define CPD_FIELD_CLONES
#endif

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunknown-pragmas"
CPD_FIELD_CLONES static void block_sums_field(const double half_m[3], const double *px, const double *py,
                                              const double *pz, double *sums)
{
    const double a = half_m[0], b = half_m[1], c = half_m[2];
#pragma omp simd
    for (int l = 0; l < CPD_FIELD_LANES; l++)
        point_sums(px[l], py[l], pz[l], a, b, c, 0, -1, sums + l);
}

CPD_FIELD_CLONES static void block_sums_grad(const double half_m[3], const double *px, const double *py,
                                             const double *pz, double *sums)
{
    const double a = half_m[0], b = half_m[1], c = half_m[2];
#pragma omp simd
    for (int l = 0; l < CPD_FIELD_LANES; l++)
        point_sums(px[l], py[l], pz[l], a, b, c, 1, -1, sums + l);
}

/* forward: the quadrature far away, and column a of B, G from the sums */
static void block_far_fix(const double half_m[3], const double *px, const double *py, const double *pz,
                          int grad, double *sums);
/* B and G of lane l for J along axis a only (j = J[a] the one nonzero component): column
 * a of the matrix of the file comment and its derivatives, o[q * LANES] = B_0..2, then
 * dB_i/dx_j at 3 + 3i + j.  The same products as sums_to_field and sums_to_grad with the
 * zero terms of J dropped, so the values are equal (x + 0 = x), a zero result possibly
 * with the other sign.  Straight-line so that the lane loop vectorizes. */
static inline __attribute__((always_inline)) void sums_to_axis(const double *sums, int l, const int a,
                                                               double j, double *o)
{
    const int L = CPD_FIELD_LANES;
    const double k = 1.0 / (4.0 * M_PI);
#define S_(q) sums[(q)*L + l]
#define O_(i, v) o[(i)*L] = k * ((v)*j)
    const double q = S_(SUM_Q);
    if (a == 0) {
        const double lzx = S_(SUM_LZX), lzy = S_(SUM_LZY), lyx = S_(SUM_LYX), lyz = S_(SUM_LYZ);
        O_(0, S_(SUM_AX)), O_(1, S_(SUM_LZ)), O_(2, S_(SUM_LY));
        O_(3, -(lzy + lyz)), O_(4, lzx), O_(5, lyx);
        O_(6, lzx), O_(7, lzy), O_(8, q);
        O_(9, lyx), O_(10, q), O_(11, lyz);
    } else if (a == 1) {
        const double lzx = S_(SUM_LZX), lzy = S_(SUM_LZY), lxy = S_(SUM_LXY), lxz = S_(SUM_LXZ);
        O_(0, S_(SUM_LZ)), O_(1, S_(SUM_AY)), O_(2, S_(SUM_LX));
        O_(3, lzx), O_(4, lzy), O_(5, q);
        O_(6, lzy), O_(7, -(lzx + lxz)), O_(8, lxy);
        O_(9, q), O_(10, lxy), O_(11, lxz);
    } else {
        const double lyx = S_(SUM_LYX), lyz = S_(SUM_LYZ), lxy = S_(SUM_LXY), lxz = S_(SUM_LXZ);
        O_(0, S_(SUM_LY)), O_(1, S_(SUM_LX)), O_(2, S_(SUM_AZ));
        O_(3, lyx), O_(4, q), O_(5, lyz);
        O_(6, q), O_(7, lxy), O_(8, lxz);
        O_(9, lyz), O_(10, lxz), O_(11, -(lyx + lxy));
    }
#undef O_
#undef S_
}

/* the same for J along one axis a of the magnet frame: only the sums that axis reads,
 * the far lanes replaced, then B and G of every lane (out[0..2] = B, out[3 + 3i + j] =
 * dB_i/dx_j, lanes innermost) in a vector loop too */
#define CPD_BLOCK_AXIS(NAME, AXIS)                                                                   \
    CPD_FIELD_CLONES static void NAME(const double half_m[3], const double J[3], const double *px,   \
                                      const double *py, const double *pz, double *sums, double *out) \
    {                                                                                                \
        const double a = half_m[0], b = half_m[1], c = half_m[2];                                    \
        _Pragma("omp simd") for (int l = 0; l < CPD_FIELD_LANES; l++)                                \
            point_sums(px[l], py[l], pz[l], a, b, c, 1, AXIS, sums + l);                             \
        block_far_fix(half_m, px, py, pz, 1, sums);                                                  \
        _Pragma("omp simd") for (int l = 0; l < CPD_FIELD_LANES; l++)                                \
            sums_to_axis(sums, l, AXIS, J[AXIS], out + l);                                           \
    }
CPD_BLOCK_AXIS(block_axis_x, 0)
CPD_BLOCK_AXIS(block_axis_y, 1)
CPD_BLOCK_AXIS(block_axis_z, 2)
#undef CPD_BLOCK_AXIS
#pragma GCC diagnostic pop

/* ---------- far away: Gauss quadrature of the dipole kernel ----------
 * The closed form is a signed sum of O(1) terms whose result is O(V / r^3): it loses
 * about log10(r^3 / V) digits (measured against a quad-precision sum: 1.6e-10
 * relative at 1.6 m from a 40x20x10 mm box, 4e-8 at 13 m).  Far away the field is
 * instead the integral of the point-dipole field over the box,
 *   B_i = 1/(4 pi) sum_k J_k int K_ik dV',  K_ik = (3 r_i r_k - delta_ik r^2) / r^5,  r = p - p',
 * whose integrand is smooth there; a tensor Gauss-Legendre rule with 6 nodes per axis
 * has an error falling like (half size / distance)^12.  At |p| = CPD_FIELD_FAR_RATIO
 * half diagonals both forms are good to ~1e-13 relative for moderate aspect ratios
 * (measured; worst ~3e-11 for a 25:1 needle, from the closed form just inside).  The
 * same rule applied to
 *   d_j K_ik = 3 (delta_ij r_k + delta_jk r_i + delta_ik r_j) / r^5 - 15 r_i r_j r_k / r^7
 * gives the gradient, so B and G stay consistent there.  The default scenario's bob
 * never reaches this zone (8 half diagonals of the 5 cm cube = 0.35 m). */
#define CPD_FIELD_FAR_RATIO 8.0

static const double gl6_x[6] = { -0.93246951420315202781, -0.66120938646626451366, -0.23861918608319690863,
                                 0.23861918608319690863,  0.66120938646626451366,  0.93246951420315202781 };
static const double gl6_w[6] = { 0.17132449237917034504, 0.36076157304813860757, 0.46791393457269104739,
                                 0.46791393457269104739, 0.36076157304813860757, 0.17132449237917034504 };

static int is_far(const double half_m[3], double x, double y, double z)
{
    const double h2 = half_m[0] * half_m[0] + half_m[1] * half_m[1] + half_m[2] * half_m[2];
    return x * x + y * y + z * z >= CPD_FIELD_FAR_RATIO * CPD_FIELD_FAR_RATIO * h2;
}

/* the same sums as point_sums (lane l of a block), by quadrature */
static void far_sums(const double half_m[3], double x, double y, double z, int grad, double *o)
{
    /* moments: i3 = int 1/r^3, m2[] = int r_i r_k / r^5 (xx yy zz xy xz yz),
     * m1[] = int r_k / r^5, m3[] = int r_i r_j r_k / r^7 (xyz xxy xyy xxz xzz yyz yzz) */
    double i3 = 0.0, m2[6] = { 0 }, m1[3] = { 0 }, m3[7] = { 0 };
    for (int i = 0; i < 6; i++) {
        const double rx = x - half_m[0] * gl6_x[i];
        for (int j = 0; j < 6; j++) {
            const double ry = y - half_m[1] * gl6_x[j], wij = gl6_w[i] * gl6_w[j];
            for (int k = 0; k < 6; k++) {
                const double rz = z - half_m[2] * gl6_x[k], w = wij * gl6_w[k];
                const double r2 = rx * rx + ry * ry + rz * rz, inv2 = 1.0 / r2;
                const double inv3 = inv2 * sqrt(inv2), inv5 = inv3 * inv2;
                const double w5 = w * inv5;
                i3 += w * inv3;
                m2[0] += w5 * rx * rx, m2[1] += w5 * ry * ry, m2[2] += w5 * rz * rz;
                m2[3] += w5 * rx * ry, m2[4] += w5 * rx * rz, m2[5] += w5 * ry * rz;
                if (grad) {
                    const double w7 = w5 * inv2;
                    m1[0] += w5 * rx, m1[1] += w5 * ry, m1[2] += w5 * rz;
                    m3[0] += w7 * rx * ry * rz;
                    m3[1] += w7 * rx * rx * ry, m3[2] += w7 * rx * ry * ry;
                    m3[3] += w7 * rx * rx * rz, m3[4] += w7 * rx * rz * rz;
                    m3[5] += w7 * ry * ry * rz, m3[6] += w7 * ry * rz * rz;
                }
            }
        }
    }
    /* the rule is on [-1, 1]^3: scale by the Jacobian a b c */
    const double jac = half_m[0] * half_m[1] * half_m[2];
    const int L = CPD_FIELD_LANES;
    o[SUM_AX * L] = jac * (3.0 * m2[0] - i3);
    o[SUM_AY * L] = jac * (3.0 * m2[1] - i3);
    o[SUM_AZ * L] = jac * (3.0 * m2[2] - i3);
    o[SUM_LZ * L] = jac * 3.0 * m2[3]; /* M_xy */
    o[SUM_LY * L] = jac * 3.0 * m2[4]; /* M_xz */
    o[SUM_LX * L] = jac * 3.0 * m2[5]; /* M_yz */
    if (grad) {
        /* T(i,j,k) = d_k M_ij, fully symmetric */
        o[SUM_Q * L] = jac * -15.0 * m3[0];                  /* T(x,y,z) */
        o[SUM_LZX * L] = jac * (3.0 * m1[1] - 15.0 * m3[1]); /* T(x,x,y) */
        o[SUM_LZY * L] = jac * (3.0 * m1[0] - 15.0 * m3[2]); /* T(x,y,y) */
        o[SUM_LYX * L] = jac * (3.0 * m1[2] - 15.0 * m3[3]); /* T(x,x,z) */
        o[SUM_LYZ * L] = jac * (3.0 * m1[0] - 15.0 * m3[4]); /* T(x,z,z) */
        o[SUM_LXY * L] = jac * (3.0 * m1[2] - 15.0 * m3[5]); /* T(y,y,z) */
        o[SUM_LXZ * L] = jac * (3.0 * m1[1] - 15.0 * m3[6]); /* T(y,z,z) */
    }
}

/* replace the far lanes of a block by the quadrature; first one branch-free test of the
 * whole block (the same comparison as is_far), since near the magnet no lane is far */
static void block_far_fix(const double half_m[3], const double *px, const double *py, const double *pz,
                          int grad, double *sums)
{
    const double h2 = half_m[0] * half_m[0] + half_m[1] * half_m[1] + half_m[2] * half_m[2];
    int any = 0;
    for (int l = 0; l < CPD_FIELD_LANES; l++)
        any |=
            px[l] * px[l] + py[l] * py[l] + pz[l] * pz[l] >= CPD_FIELD_FAR_RATIO * CPD_FIELD_FAR_RATIO * h2;
    if (!any)
        return;
    for (int l = 0; l < CPD_FIELD_LANES; l++)
        if (is_far(half_m, px[l], py[l], pz[l]))
            far_sums(half_m, px[l], py[l], pz[l], grad, sums + l);
}

/* B of lane l from the sums */
static void sums_to_field(const double *sums, int l, const double J[3], double B[3])
{
    const int L = CPD_FIELD_LANES;
    const double k = 1.0 / (4.0 * M_PI);
    const double ax = sums[SUM_AX * L + l], ay = sums[SUM_AY * L + l], az = sums[SUM_AZ * L + l];
    const double lx = sums[SUM_LX * L + l], ly = sums[SUM_LY * L + l], lz = sums[SUM_LZ * L + l];
    B[0] = k * (ax * J[0] + lz * J[1] + ly * J[2]);
    B[1] = k * (lz * J[0] + ay * J[1] + lx * J[2]);
    B[2] = k * (ly * J[0] + lx * J[1] + az * J[2]);
}

/* G[3i+j] = dB_i/dx_j of lane l from the sums (symmetric, traceless by construction) */
static void sums_to_grad(const double *sums, int l, const double J[3], double G[9])
{
    const int L = CPD_FIELD_LANES;
    const double k = 1.0 / (4.0 * M_PI);
    const double q = sums[SUM_Q * L + l];
    const double lzx = sums[SUM_LZX * L + l], lzy = sums[SUM_LZY * L + l];
    const double lyx = sums[SUM_LYX * L + l], lyz = sums[SUM_LYZ * L + l];
    const double lxy = sums[SUM_LXY * L + l], lxz = sums[SUM_LXZ * L + l];
    /* the arctan derivatives from curl B = 0 and div B = 0 */
    const double axx = -(lzy + lyz), axy = lzx, axz = lyx;
    const double ayx = lzy, ayy = -(lzx + lxz), ayz = lxy;
    const double azx = lyz, azy = lxz, azz = -(lyx + lxy);
    /* dB_i/dx_j = k sum_m d(M_im)/dx_j J_m, M = [[A_x, L_z, L_y], [L_z, A_y, L_x], [L_y, L_x, A_z]] */
    G[0] = k * (axx * J[0] + lzx * J[1] + lyx * J[2]);
    G[1] = k * (axy * J[0] + lzy * J[1] + q * J[2]);
    G[2] = k * (axz * J[0] + q * J[1] + lyz * J[2]);
    G[3] = k * (lzx * J[0] + ayx * J[1] + q * J[2]);
    G[4] = k * (lzy * J[0] + ayy * J[1] + lxy * J[2]);
    G[5] = k * (q * J[0] + ayz * J[1] + lxz * J[2]);
    G[6] = k * (lyx * J[0] + q * J[1] + azx * J[2]);
    G[7] = k * (q * J[0] + lxy * J[1] + azy * J[2]);
    G[8] = k * (lyz * J[0] + lxz * J[1] + azz * J[2]);
}

/* one point through the block kernel (repeated in every lane) */
static void single_point(const double half_m[3], const double J_T[3], const double p_m[3], double B_T[3],
                         double *G_T_m)
{
    double px[CPD_FIELD_LANES], py[CPD_FIELD_LANES], pz[CPD_FIELD_LANES];
    double sums[SUM_COUNT * CPD_FIELD_LANES];
    for (int l = 0; l < CPD_FIELD_LANES; l++) {
        px[l] = p_m[0];
        py[l] = p_m[1];
        pz[l] = p_m[2];
    }
    if (G_T_m) {
        block_sums_grad(half_m, px, py, pz, sums);
        block_far_fix(half_m, px, py, pz, 1, sums);
        sums_to_grad(sums, 0, J_T, G_T_m);
    } else {
        block_sums_field(half_m, px, py, pz, sums);
        block_far_fix(half_m, px, py, pz, 0, sums);
    }
    sums_to_field(sums, 0, J_T, B_T);
}

void cpd_magnet_field_local(const double half_m[3], const double J_T[3], const double p_m[3], double B_T[3])
{
    single_point(half_m, J_T, p_m, B_T, NULL);
}

void cpd_magnet_field_grad_local(const double half_m[3], const double J_T[3], const double p_m[3],
                                 double B_T[3], double G_T_m[9])
{
    single_point(half_m, J_T, p_m, B_T, G_T_m);
}

void cpd_magnet_field_init(const double center_m[3], double tilt_rad, const double half_m[3],
                           const double J_T[3], cpd_magnet *mag)
{
    for (int i = 0; i < 3; i++) {
        mag->center_m[i] = center_m[i];
        mag->half_m[i] = half_m[i];
        mag->J_T[i] = J_T[i];
    }
    mag->tilt_rad = tilt_rad;
    mag->cos_tilt = cos(tilt_rad);
    mag->sin_tilt = sin(tilt_rad);
    /* the specialized batched path: J along one magnet axis (every scenario's
     * magnet.direction), and no rotation when the tilt is zero */
    int nonzero = 0, axis = 0;
    for (int i = 0; i < 3; i++)
        if (J_T[i] != 0.0)
            nonzero++, axis = i;
    mag->fast_axis = nonzero == 1 ? axis + 1 : 0;
    mag->untilted = mag->cos_tilt == 1.0 && mag->sin_tilt == 0.0;
}

/* global point -> magnet frame: Rz(-tilt) (p - centre) */
static void to_local(const cpd_magnet *mag, const double p_m[3], double q[3])
{
    const double dx = p_m[0] - mag->center_m[0], dy = p_m[1] - mag->center_m[1];
    q[0] = mag->cos_tilt * dx + mag->sin_tilt * dy;
    q[1] = -mag->sin_tilt * dx + mag->cos_tilt * dy;
    q[2] = p_m[2] - mag->center_m[2];
}

/* magnet-frame vector -> global: Rz(tilt) v */
static void vec_to_global(const cpd_magnet *mag, const double v[3], double out[3])
{
    const double c = mag->cos_tilt, s = mag->sin_tilt;
    out[0] = c * v[0] - s * v[1];
    out[1] = s * v[0] + c * v[1];
    out[2] = v[2];
}

/* magnet-frame gradient -> global: R G R^T, R = Rz(tilt), written out for a rotation
 * about z (the xy block turns twice, the xz column and zx row once, zz stays) */
static void grad_to_global(const cpd_magnet *mag, const double g[9], double out[9])
{
    const double c = mag->cos_tilt, s = mag->sin_tilt;
    /* T = R G (rows x, y mix) */
    const double t00 = c * g[0] - s * g[3], t01 = c * g[1] - s * g[4], t02 = c * g[2] - s * g[5];
    const double t10 = s * g[0] + c * g[3], t11 = s * g[1] + c * g[4], t12 = s * g[2] + c * g[5];
    /* T R^T (columns x, y mix) */
    out[0] = t00 * c - t01 * s;
    out[1] = t00 * s + t01 * c;
    out[2] = t02;
    out[3] = t10 * c - t11 * s;
    out[4] = t10 * s + t11 * c;
    out[5] = t12;
    out[6] = g[6] * c - g[7] * s;
    out[7] = g[6] * s + g[7] * c;
    out[8] = g[8];
}

void cpd_magnet_field_at(const cpd_magnet *mag, const double p_m[3], double B_T[3])
{
    double q[3], b[3];
    to_local(mag, p_m, q);
    cpd_magnet_field_local(mag->half_m, mag->J_T, q, b);
    vec_to_global(mag, b, B_T);
}

void cpd_magnet_field_grad(const cpd_magnet *mag, const double p_m[3], double B_T[3], double G_T_m[9])
{
    cpd_magnet_field_grad_n(mag, 1, p_m, B_T, G_T_m);
}

/* the batched path of today's generic code: all 13 sums, full J, rotations */
static void field_grad_n_generic(const cpd_magnet *mag, int n, const double *p_m, double *B_T, double *G_T_m)
{
    double px[CPD_FIELD_LANES], py[CPD_FIELD_LANES], pz[CPD_FIELD_LANES];
    double sums[SUM_COUNT * CPD_FIELD_LANES];
    for (int i0 = 0; i0 < n; i0 += CPD_FIELD_LANES) {
        const int m = n - i0 < CPD_FIELD_LANES ? n - i0 : CPD_FIELD_LANES;
        /* gather the block into the magnet frame; a short tail repeats its last point */
        for (int l = 0; l < CPD_FIELD_LANES; l++) {
            double q[3];
            to_local(mag, p_m + 3 * (i0 + (l < m ? l : m - 1)), q);
            px[l] = q[0];
            py[l] = q[1];
            pz[l] = q[2];
        }
        block_sums_grad(mag->half_m, px, py, pz, sums);
        block_far_fix(mag->half_m, px, py, pz, 1, sums);
        for (int l = 0; l < m; l++) {
            double b[3], g[9];
            sums_to_field(sums, l, mag->J_T, b);
            sums_to_grad(sums, l, mag->J_T, g);
            vec_to_global(mag, b, B_T + 3 * (i0 + l));
            grad_to_global(mag, g, G_T_m + 9 * (i0 + l));
        }
    }
}

/* J along one axis: a third of the arctan sums, two thirds of the logs and five of the
 * seven gradient sums; without tilt the frame change is the translation alone (a
 * rotation by cos = 1, sin = 0 changes no nonzero value).  Equal to the generic path
 * value for value (tests/core/test_magnet_field.c checks it). */
static inline __attribute__((always_inline)) void
field_grad_n_axis(const cpd_magnet *mag, const int a, int n, const double *p_m, double *B_T, double *G_T_m)
{
    double px[CPD_FIELD_LANES], py[CPD_FIELD_LANES], pz[CPD_FIELD_LANES];
    double sums[SUM_COUNT * CPD_FIELD_LANES];
    const double cx = mag->center_m[0], cy = mag->center_m[1], cz = mag->center_m[2];
    for (int i0 = 0; i0 < n; i0 += CPD_FIELD_LANES) {
        const int m = n - i0 < CPD_FIELD_LANES ? n - i0 : CPD_FIELD_LANES;
        for (int l = 0; l < CPD_FIELD_LANES; l++) {
            const double *p = p_m + 3 * (i0 + (l < m ? l : m - 1));
            if (mag->untilted) {
                px[l] = p[0] - cx;
                py[l] = p[1] - cy;
                pz[l] = p[2] - cz;
            } else {
                double q[3];
                to_local(mag, p, q);
                px[l] = q[0];
                py[l] = q[1];
                pz[l] = q[2];
            }
        }
        double out[12 * CPD_FIELD_LANES];
        if (a == 0)
            block_axis_x(mag->half_m, mag->J_T, px, py, pz, sums, out);
        else if (a == 1)
            block_axis_y(mag->half_m, mag->J_T, px, py, pz, sums, out);
        else
            block_axis_z(mag->half_m, mag->J_T, px, py, pz, sums, out);
        for (int l = 0; l < m; l++) {
            double *B = B_T + 3 * (i0 + l), *G = G_T_m + 9 * (i0 + l);
            const double *o = out + l;
            const int L = CPD_FIELD_LANES;
            if (mag->untilted) {
                B[0] = o[0], B[1] = o[L], B[2] = o[2 * L];
                G[0] = o[3 * L], G[1] = o[4 * L], G[2] = o[5 * L];
                G[3] = o[6 * L], G[4] = o[7 * L], G[5] = o[8 * L];
                G[6] = o[9 * L], G[7] = o[10 * L], G[8] = o[11 * L];
            } else {
                double b[3], g[9];
                for (int i = 0; i < 3; i++)
                    b[i] = o[i * L];
                for (int i = 0; i < 9; i++)
                    g[i] = o[(3 + i) * L];
                vec_to_global(mag, b, B);
                grad_to_global(mag, g, G);
            }
        }
    }
}

static void field_grad_n_x(const cpd_magnet *mag, int n, const double *p_m, double *B_T, double *G_T_m)
{
    field_grad_n_axis(mag, 0, n, p_m, B_T, G_T_m);
}

static void field_grad_n_y(const cpd_magnet *mag, int n, const double *p_m, double *B_T, double *G_T_m)
{
    field_grad_n_axis(mag, 1, n, p_m, B_T, G_T_m);
}

static void field_grad_n_z(const cpd_magnet *mag, int n, const double *p_m, double *B_T, double *G_T_m)
{
    field_grad_n_axis(mag, 2, n, p_m, B_T, G_T_m);
}

void cpd_magnet_field_grad_n(const cpd_magnet *mag, int n, const double *p_m, double *B_T, double *G_T_m)
{
    if (mag->fast_axis == 1)
        field_grad_n_x(mag, n, p_m, B_T, G_T_m);
    else if (mag->fast_axis == 2)
        field_grad_n_y(mag, n, p_m, B_T, G_T_m);
    else if (mag->fast_axis == 3)
        field_grad_n_z(mag, n, p_m, B_T, G_T_m);
    else
        field_grad_n_generic(mag, n, p_m, B_T, G_T_m);
}

/* sqrt and the division are correctly rounded in every lane width, and the clones have no
 * FMA (see CPD_FIELD_CLONES), so each value is the scalar expression's bits */
CPD_FIELD_CLONES void cpd_magnet_field_H_n(int n, const double *B_T, double *H_A_m)
{
#pragma omp simd
    for (int u = 0; u < n; u++) {
        const double *B = B_T + 3 * u;
        H_A_m[u] = sqrt(B[0] * B[0] + B[1] * B[1] + B[2] * B[2]) / CPD_MU0;
    }
}

int cpd_magnet_field_contains(const cpd_magnet *mag, const double p_m[3])
{
    double q[3];
    to_local(mag, p_m, q);
    return fabs(q[0]) <= mag->half_m[0] && fabs(q[1]) <= mag->half_m[1] && fabs(q[2]) <= mag->half_m[2];
}

double cpd_magnet_field_distance(const cpd_magnet *mag, const double p_m[3])
{
    double q[3], d2 = 0.0;
    to_local(mag, p_m, q);
    for (int i = 0; i < 3; i++) {
        const double e = fabs(q[i]) - mag->half_m[i];
        if (e > 0.0)
            d2 += e * e;
    }
    return sqrt(d2);
}
