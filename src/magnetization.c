#include "curiepend/magnetization.h"

#include <math.h>

double cpd_mag_Ms(const cpd_mag_law *law, double T_K)
{
    /* eq:sat_mag; the paper's model is 0 at and above Tc */
    if (!(T_K < law->Tc_K))
        return 0.0;
    return law->Ms0_A_m * pow(1.0 - T_K / law->Tc_K, law->beta);
}

double cpd_mag_residual(const cpd_mag_law *law, double Ms_A_m, double H_A_m, double m)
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
double cpd_mag_solve(const cpd_mag_law *law, double Ms_A_m, double H_A_m, double m_guess, int *iters)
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
        if (!(next > lo && next < hi))
            next = 0.5 * (lo + hi); /* guard: stay inside the bracket */
        const double step = fabs(next - m);
        m = next;
        if (step <= tol)
            break;
    }
    if (iters)
        *iters = it;
    return m;
}
