/* Classification of synthetic windows (docs/map.md "Classification"): a periodic
 * swing, a period-3 pattern, a geometric decay to rest near and away from a magnet, a
 * chaotic driven pendulum, a bob at rest, and a periodic swing with round-off-sized
 * noise. Each trace's right answer is known by construction. */
#include <stdlib.h>

#include "check.h"
#include "curiepend/classify.h"

#define DEG (M_PI / 180.0)
#define NMAX 200000

static double t[NMAX], th[NMAX], tau[NMAX];

static cpd_classification classify(long n, int with_tau)
{
    cpd_classify_settings cs;
    cpd_classify_defaults(&cs);
    const cpd_classify_input in = { t, th, with_tau ? tau : NULL, n, 0.14 };
    cpd_classification c;
    cpd_status st = cpd_classify_window(&cs, &in, &c);
    CHECK(st.code == 0, "%s", st.msg);
    return c;
}

static void test_periodic(void)
{
    const long n = 5000;
    const double T = 0.43, dt = 1e-3;
    for (long i = 0; i < n; i++) {
        t[i] = 15.0 + dt * (double)i;
        /* a non-sinusoidal swing between 15.5 and 31.5 deg, as the paper's case */
        const double ph = 2.0 * M_PI * t[i] / T;
        th[i] = (23.5 + 8.0 * sin(ph) + 0.5 * sin(2.0 * ph)) * DEG;
    }
    cpd_classification c = classify(n, 0);
    printf("periodic: %s, period %.6f s, %d maxima/period, amplitude %.4f deg, %d cycles\n",
           cpd_outcome_name(c.outcome), c.period_s, c.n_maxima, c.amplitude_deg, c.n_cycles);
    CHECK(c.outcome == CPD_OUTCOME_SUSTAINED, "periodic: %s", cpd_outcome_name(c.outcome));
    CHECK_NEAR(c.period_s, T, 1e-6, "periodic: period");
    CHECK(c.n_maxima == 1, "periodic: %d maxima", c.n_maxima);
    CHECK(c.n_cycles >= 10 && c.cycle_i0 >= 0 && c.cycle_i1 > c.cycle_i0, "cycles %d", c.n_cycles);
    /* the whole periods span n_cycles * T between their bounding samples */
    CHECK_NEAR(t[c.cycle_i1] - t[c.cycle_i0], c.n_cycles * T, 1.5e-3, "cycle span");
}

static void test_period3(void)
{
    const long n = 12000;
    const double T = 0.4, dt = 1e-3;
    for (long i = 0; i < n; i++) {
        t[i] = dt * (double)i;
        /* a swing whose maxima repeat every third swing (subharmonic at T/3... 3T) */
        th[i] = (20.0 + 8.0 * sin(2.0 * M_PI * t[i] / T) + 3.0 * sin(2.0 * M_PI * t[i] / (3.0 * T))) * DEG;
    }
    cpd_classification c = classify(n, 0);
    printf("period-3: %s, period %.6f s, %d maxima/period\n", cpd_outcome_name(c.outcome), c.period_s,
           c.n_maxima);
    CHECK(c.outcome == CPD_OUTCOME_SUSTAINED, "period-3: %s", cpd_outcome_name(c.outcome));
    CHECK(c.n_maxima == 3, "period-3: %d maxima", c.n_maxima);
    CHECK_NEAR(c.period_s, 3.0 * T, 1e-5, "period-3: period");
}

static void fill_decay(long n, double centre_deg, double tau_Nm)
{
    for (long i = 0; i < n; i++) {
        t[i] = 1e-3 * (double)i;
        th[i] = (centre_deg + 10.0 * exp(-0.6 * t[i]) * cos(2.0 * M_PI * t[i] / 0.5)) * DEG;
        tau[i] = tau_Nm;
    }
}

static void test_decay(void)
{
    /* still swinging 0.5 deg at the end of the window, decaying geometrically */
    const long n = 5000;
    fill_decay(n, 28.0, 0.05);
    cpd_classification c = classify(n, 1);
    printf("decay near the magnet: %s, rest %.4f deg, settling %d, ratio %.4f\n", cpd_outcome_name(c.outcome),
           c.rest_deg, c.settling, c.decay_ratio);
    CHECK(c.outcome == CPD_OUTCOME_CAPTURED && c.settling == 1, "decay: %s, settling %d",
          cpd_outcome_name(c.outcome), c.settling);
    CHECK_NEAR(c.rest_deg, 28.0, 0.2, "decay: rest angle");
    /* half a swing's amplitude ratio: exp(-0.6 * 0.25) */
    CHECK_NEAR(c.decay_ratio, exp(-0.6 * 0.25), 0.01, "decay ratio");
    fill_decay(n, 0.0, 0.0);
    c = classify(n, 1);
    CHECK(c.outcome == CPD_OUTCOME_RELEASED && c.settling == 1, "decay at 0 without torque: %s",
          cpd_outcome_name(c.outcome));
    /* a decay towards a limit cycle (amplitude 6 deg) is not a decay to rest */
    for (long i = 0; i < n; i++)
        th[i] = (20.0 + (6.0 + 4.0 * exp(-0.6 * t[i])) * cos(2.0 * M_PI * t[i] / 0.5)) * DEG;
    c = classify(n, 1);
    printf("decay to a limit cycle: %s\n", cpd_outcome_name(c.outcome));
    CHECK(c.outcome == CPD_OUTCOME_IRREGULAR, "limit-cycle transient: %s", cpd_outcome_name(c.outcome));
}

/* the driven damped pendulum th'' + th'/q + sin th = g cos(wd t), q = 2, g = 1.5,
 * wd = 2/3: chaotic (Baker & Gollub, Chaotic Dynamics) */
static void test_chaotic(void)
{
    const long n = 60000;
    const double h = 0.01;
    double x = 0.2, v = 0.0, s = 0.0;
    for (long i = -20000; i < n; i++) {
        if (i >= 0)
            t[i] = s, th[i] = x;
        /* RK4 */
        const double a1 = -v / 2.0 - sin(x) + 1.5 * cos(2.0 / 3.0 * s);
        const double x2 = x + 0.5 * h * v, v2 = v + 0.5 * h * a1;
        const double a2 = -v2 / 2.0 - sin(x2) + 1.5 * cos(2.0 / 3.0 * (s + 0.5 * h));
        const double x3 = x + 0.5 * h * v2, v3 = v + 0.5 * h * a2;
        const double a3 = -v3 / 2.0 - sin(x3) + 1.5 * cos(2.0 / 3.0 * (s + 0.5 * h));
        const double x4 = x + h * v3, v4 = v + h * a3;
        const double a4 = -v4 / 2.0 - sin(x4) + 1.5 * cos(2.0 / 3.0 * (s + h));
        x += h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4);
        v += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
        s += h;
    }
    cpd_classification c = classify(n, 0);
    printf("chaotic: %s (%d maxima in the window)\n", cpd_outcome_name(c.outcome), c.n_turns);
    CHECK(c.outcome == CPD_OUTCOME_IRREGULAR, "chaotic: %s", cpd_outcome_name(c.outcome));
    /* a quasi-periodic swing (incommensurate frequencies) does not repeat either */
    for (long i = 0; i < 20000; i++) {
        t[i] = 1e-3 * (double)i;
        th[i] = (10.0 * sin(2.0 * M_PI * t[i] / 0.43) + 4.0 * sin(2.0 * M_PI * t[i] * M_SQRT2 / 0.43)) * DEG;
    }
    c = classify(20000, 0);
    printf("quasi-periodic: %s\n", cpd_outcome_name(c.outcome));
    CHECK(c.outcome == CPD_OUTCOME_IRREGULAR, "quasi-periodic: %s", cpd_outcome_name(c.outcome));
}

static void test_rest_and_noise(void)
{
    const long n = 3000;
    for (long i = 0; i < n; i++)
        t[i] = 1e-3 * (double)i, th[i] = 27.3 * DEG + 1e-6 * sin((double)i), tau[i] = 0.06;
    cpd_classification c = classify(n, 1);
    CHECK(c.outcome == CPD_OUTCOME_CAPTURED && c.settling == 0, "held at rest: %s", cpd_outcome_name(c.outcome));
    CHECK_NEAR(c.rest_deg, 27.3, 1e-4, "rest angle");
    for (long i = 0; i < n; i++)
        tau[i] = 1e-4; /* below 1 % of m g L = 0.14 N m */
    c = classify(n, 1);
    CHECK(c.outcome == CPD_OUTCOME_RELEASED, "at rest, not held: %s", cpd_outcome_name(c.outcome));
    /* a periodic swing with noise 1e-4 of its amplitude: turning points ignore it */
    srand(7);
    for (long i = 0; i < 5000; i++) {
        t[i] = 1e-3 * (double)i;
        th[i] = (20.0 + 5.0 * sin(2.0 * M_PI * t[i] / 0.5) + 5e-4 * (rand() / (double)RAND_MAX - 0.5)) * DEG;
    }
    c = classify(5000, 0);
    CHECK(c.outcome == CPD_OUTCOME_SUSTAINED && c.n_maxima == 1, "noisy periodic: %s, %d maxima",
          cpd_outcome_name(c.outcome), c.n_maxima);
    CHECK_NEAR(c.period_s, 0.5, 2e-4, "noisy period");
    /* bad input is an error, not a guess */
    cpd_classify_settings cs;
    cpd_classify_defaults(&cs);
    cs.repeat_frac = 2.0;
    const cpd_classify_input in = { t, th, NULL, 100, 0.14 };
    CHECK(cpd_classify_window(&cs, &in, &c).code == CPD_ERR_INPUT, "repeat_frac 2 rejected");
}

int main(void)
{
    test_periodic();
    test_period3();
    test_decay();
    test_chaotic();
    test_rest_and_noise();
    return check_exit("test_classify");
}
