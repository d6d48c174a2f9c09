/* Temperature-dependent magnetization of the bob (docs/model.md §4):
 * Ms(T) = Ms0 (1 - T/Tc)^beta below Tc, 0 at and above (eq:sat_mag);
 * M = Ms tanh(|H_eff|/Ms) H_eff/|H_eff| with H_eff = H_ext - N M (eq:tanh_approx).
 * Because N is isotropic, M is parallel to H_ext and the self-consistency is the
 * scalar equation  m = Ms tanh((H - N m)/Ms),  H = |H_ext|,  solved per node. */
#ifndef CURIEPEND_MAGNETIZATION_H
#define CURIEPEND_MAGNETIZATION_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cpd_magnetization_law {
    double Ms0_A_m; /* zero-temperature saturation magnetization */
    double Tc_K;    /* Curie temperature */
    double beta;    /* critical exponent */
    double N_demag; /* demagnetization factor (1/3 for a sphere) */
    double rtol;    /* relative tolerance of the scalar solve, |dm| <= rtol * Ms */
} cpd_magnetization_law;

/* Saturation magnetization at T (eq:sat_mag); 0 for T >= Tc. */
double cpd_magnetization_Ms(const cpd_magnetization_law *law, double T_K);

/* Solve m = Ms tanh((H - N m)/Ms) for m in [0, min(Ms, H/N)].
 * m_guess: a warm start (e.g. the previous step's value) or a negative number for none.
 * Returns m [A/m]; *iters (optional) gets the Newton iterations used. */
double cpd_magnetization_solve(const cpd_magnetization_law *law, double Ms_A_m, double H_A_m, double m_guess,
                               int *iters);

/* Batched: n nodes with temperatures T and field magnitudes H; m_inout holds the warm
 * starts (negative = none) and receives |M|. Two vectorized Newton steps per node,
 * the scalar safeguarded solve where they do not meet the tolerance. */
void cpd_magnetization_solve_n(const cpd_magnetization_law *law, int n, const double *T_K,
                               const double *H_A_m, double *m_inout, int *iters_max);

/* The residual m - Ms tanh((H - N m)/Ms), for tests. */
double cpd_magnetization_residual(const cpd_magnetization_law *law, double Ms_A_m, double H_A_m, double m);

#ifdef __cplusplus
}
#endif
#endif
