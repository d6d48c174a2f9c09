#include "curiepend/magnetization.h"

#include <math.h>

/* glibc declares its vector variants (libmvec) only under -ffast-math; they are always
 * there, so declare the ones the batched solve uses (this file is compiled with
 * -fopenmp-simd -fno-math-errno, see CMakeLists.txt) */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__GLIBC__) && \
    !defined(__FAST_MATH__) && (__GNUC__ >= 6) &&                                            \
    (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 35))
extern double expm1(double) __attribute__((__simd__("notinbranch")));
extern double exp(double) __attribute__((__simd__("notinbranch")));
extern double log1p(double) __attribute__((__simd__("notinbranch")));
#endif

#define CHUNK 256 /* nodes per batch of the vectorized solve */

/* tanh through expm1, accurate for every argument (no cancellation near 0); libmvec's
 * vector tanh measured ~3x slower than its vector expm1 here */
static inline double tanh_em1(double u)
{
    const double t = expm1(-2.0 * fabs(u));
    const double r = -t / (2.0 + t);
    return u < 0.0 ? -r : r;
}

double cpd_magnetization_Ms(const cpd_magnetization_law *law, double T_K)
{
    /* eq:sat_mag; the paper's model is 0 at and above Tc */
    if (!(T_K < law->Tc_K))
        return 0.0;
    return law->Ms0_A_m * exp(law->beta * log1p(-T_K / law->Tc_K));
}

double cpd_magnetization_residual(const cpd_magnetization_law *law, double Ms_A_m, double H_A_m, double m)
{
    if (Ms_A_m <= 0.0)
        return m;
    return m - Ms_A_m * tanh((H_A_m - law->N_demag * m) / Ms_A_m);
}

/* g(m) = m - Ms tanh((H - N m)/Ms) is increasing and convex on the bracket
 * [0, m_hi] (tanh is concave for a positive argument, composed with a decreasing
 * affine map), g(0) <= 0 <= g(m_hi). Newton from any point at or right of the root
 * therefore decreases monotonically to it; a point left of the root jumps right
 * of it in one step. We keep the bracket as a guard against round-off. */
double cpd_magnetization_solve(const cpd_magnetization_law *law, double Ms_A_m, double H_A_m, double m_guess,
                               int *iters)
{
    const double N = law->N_demag;
    int it = 0;
    if (Ms_A_m <= 0.0 || H_A_m <= 0.0) {
        if (iters)
            *iters = 0;
        return 0.0;
    }
    double hi = Ms_A_m;
    if (N > 0.0 && H_A_m / N < hi)
        hi = H_A_m / N;
    double lo = 0.0;
    double m = (m_guess >= 0.0 && m_guess <= hi) ? m_guess : hi;
    const double tol = law->rtol * Ms_A_m;
    /* Newton's next error is e' = g''/(2 g') e^2 with g' >= 1 and
     * |g''| = 2 N^2 sech^2(u) tanh(u) / Ms <= 0.77 N^2 / Ms, so once a step s satisfies
     * 0.385 N^2 s^2 / Ms <= tol/2 the iterate after it is already within tol: this saves
     * the last, confirming tanh of plain Newton (the solve is the hot loop's largest part) */
    const double s2_accept = N > 0.0 ? 0.5 * tol * Ms_A_m / (0.385 * N * N) : INFINITY;
    for (it = 1; it <= 100; it++) {
        const double u = (H_A_m - N * m) / Ms_A_m;
        const double th = tanh(u);
        const double g = m - Ms_A_m * th;
        if (g == 0.0)
            break;
        if (g > 0.0)
            hi = m;
        else
            lo = m;
        const double dg = 1.0 + N * (1.0 - th * th);
        double next = m - g / dg;
        int newton = 1;
        if (!(next > lo && next < hi)) {
            next = 0.5 * (lo + hi); /* guard: stay inside the bracket */
            newton = 0;
        }
        const double step = fabs(next - m);
        m = next;
        if (step <= tol || (newton && step * step <= s2_accept))
            break;
    }
    if (iters)
        *iters = it;
    return m;
}

/* AVX-512 and AVX2 clones picked at load time (8 or 4 lanes, libmvec's variants of each),
 * as the field kernel does; the result is deterministic on a given machine (the variants
 * may differ in the last bit between machines). The AVX-512 clone took 8 % off the 20-s
 * run's CPU (README "Speed") */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(CPD_FIELD_NO_CLONES)
#define CPD_MAG_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define CPD_MAG_CLONES
#endif

CPD_MAG_CLONES
void cpd_magnetization_solve_n(const cpd_magnetization_law *law, int n, const double *T_K,
                               const double *H_A_m, double *m_inout, int *iters_max)
{
    const double N = law->N_demag, invTc = 1.0 / law->Tc_K, beta = law->beta, Ms0 = law->Ms0_A_m,
                 rtol = law->rtol;
    /* acceptance of the second Newton iterate, as in cpd_magnetization_solve: s^2 <= K Ms^2 */
    const double K = N > 0.0 ? 0.5 * rtol / (0.385 * N * N) : INFINITY;
    const double invN = N > 0.0 ? 1.0 / N : INFINITY;
    int itmax = n > 0 ? 2 : 0;
    for (int c0 = 0; c0 < n; c0 += CHUNK) {
        const int cn = n - c0 < CHUNK ? n - c0 : CHUNK;
        double Ms[CHUNK], top[CHUNK], m1[CHUNK], m2[CHUNK];
        const double *T = T_K + c0, *H = H_A_m + c0;
        double *m = m_inout + c0;
        /* two Newton steps from the warm start in every lane, branch-free so that it
         * vectorizes (libmvec exp, log1p, expm1) */
#pragma omp simd
        for (int i = 0; i < cn; i++) {
            const double x = -T[i] * invTc;
            const double ms = x > -1.0 ? Ms0 * exp(beta * log1p(x)) : 0.0; /* eq:sat_mag */
            const double mss = ms > 0.0 ? ms : 1.0, inv = 1.0 / mss;
            const double h = H[i];
            const double hN = h * invN;
            const double tp = hN < ms ? hN : ms;
            const double mi = m[i];
            const double mm = mi >= 0.0 ? (mi <= tp ? mi : tp) : tp;
            double th = tanh_em1((h - N * mm) * inv);
            const double a = mm - (mm - mss * th) / (1.0 + N * (1.0 - th * th));
            th = tanh_em1((h - N * a) * inv);
            m2[i] = a - (a - mss * th) / (1.0 + N * (1.0 - th * th));
            m1[i] = a;
            Ms[i] = ms;
            top[i] = tp;
        }
        /* accept where both iterates stayed in the bracket and the second step meets
         * the tolerance; elsewhere the safeguarded scalar solve */
        for (int i = 0; i < cn; i++) {
            const double ms = Ms[i], st = fabs(m2[i] - m1[i]);
            if (!(ms > 0.0) || !(H[i] > 0.0)) {
                m[i] = 0.0;
            } else if (m1[i] > 0.0 && m1[i] <= top[i] && m2[i] >= 0.0 && m2[i] <= top[i] &&
                       (st <= rtol * ms || st * st <= K * ms * ms)) {
                m[i] = m2[i];
            } else {
                int it = 0;
                m[i] = cpd_magnetization_solve(law, ms, H[i], m[i], &it);
                if (it > itmax)
                    itmax = it;
            }
        }
    }
    if (iters_max)
        *iters_max = itmax;
}
