/* One map point: run, observe the last window, classify (map_point.h, docs/map.md). */
#include "curiepend/map_point.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "curiepend/ledger.h"
#include "curiepend/model.h"
#include "curiepend/state.h"

#define KELVIN 273.15
#define NWIN 8 /* sampled series */

void cpd_map_settings_defaults(cpd_map_settings *ms)
{
    ms->window_s = NAN;
    cpd_classify_defaults(&ms->classify);
}

double cpd_map_window_s(const cpd_map_settings *ms, double t_end_s)
{
    double w = isnan(ms->window_s) ? fmax(0.25 * t_end_s, 2.0) : ms->window_s;
    return w < t_end_s ? w : t_end_s;
}

/* the window's samples (state after each step from its first step on) and summaries */
typedef struct window {
    long n, cap;
    double *buf;
    double *t, *theta, *tau, *W, *D, *E, *Qin, *Qlost;
    double Tsum, Tmin, Tmax, Remax;
    long heater_steps;
} window;

static cpd_status window_alloc(window *w, long cap)
{
    memset(w, 0, sizeof *w);
    w->buf = malloc(sizeof(double) * NWIN * (size_t)cap);
    if (!w->buf)
        return cpd_error(CPD_ERR_RUNTIME, "map point: out of memory for a window of %ld samples", cap);
    double **series[NWIN] = { &w->t, &w->theta, &w->tau, &w->W, &w->D, &w->E, &w->Qin, &w->Qlost };
    for (int k = 0; k < NWIN; k++)
        *series[k] = w->buf + (size_t)k * (size_t)cap;
    w->cap = cap;
    w->Tmin = INFINITY, w->Tmax = -INFINITY;
    return cpd_ok();
}

static void window_add(window *w, const cpd_state *s, const cpd_ledger *l)
{
    const long j = w->n++;
    const cpd_diag *d = &s->diag;
    w->t[j] = s->t_s, w->theta[j] = s->theta_rad, w->tau[j] = d->tau_mag_Nm;
    w->W[j] = l->W_mag_J, w->D[j] = l->D_damp_J, w->E[j] = l->E_mech_J;
    w->Qin[j] = d->Q_in_J, w->Qlost[j] = d->Q_conv_J + d->Q_rad_J;
    w->Tsum += d->T_mean_K;
    w->Tmin = fmin(w->Tmin, d->T_min_K);
    w->Tmax = fmax(w->Tmax, d->T_max_K);
    w->Remax = fmax(w->Remax, d->Re_max);
    w->heater_steps += d->heater_on;
}

/* per-cycle integrals between the samples bounding whole periods (docs/map.md "Energy") */
static void cycle_figures(const window *w, const cpd_model *m, cpd_map_result *r)
{
    const cpd_classification *c = &r->cls;
    r->carnot = 1.0 - m->T_inf_K / (r->T_mean_C + KELVIN);
    if (c->outcome != CPD_OUTCOME_SUSTAINED || c->n_cycles < 1)
        return;
    const long a = c->cycle_i0, b = c->cycle_i1;
    const double nc = (double)c->n_cycles;
    r->Q_in_J = (w->Qin[b] - w->Qin[a]) / nc;
    r->Q_lost_J = (w->Qlost[b] - w->Qlost[a]) / nc;
    r->W_mag_J = (w->W[b] - w->W[a]) / nc;
    r->W_damp_J = (w->D[b] - w->D[a]) / nc;
    r->dE_mech_J = (w->E[b] - w->E[a]) / nc;
    r->closure_J = r->dE_mech_J - (r->W_mag_J - r->W_damp_J);
    r->efficiency = r->Q_in_J > 0.0 ? r->W_mag_J / r->Q_in_J : NAN;
}

static cpd_status run_loop(const cpd_model *m, cpd_state *s, const volatile sig_atomic_t *stop, long i_w0,
                           window *w, cpd_map_result *r)
{
    cpd_ledger l;
    cpd_ledger_start(m, s, &l);
    if (i_w0 == 0)
        window_add(w, s, &l);
    while (s->step < m->nsteps) {
        if (stop && *stop) {
            r->interrupted = 1;
            break;
        }
        cpd_status st = cpd_ledger_step(m, s, &l);
        if (st.code)
            return st;
        if (s->step >= i_w0)
            window_add(w, s, &l);
    }
    r->steps = s->step;
    return cpd_ok();
}

static void summarize(const window *w, const cpd_model *m, cpd_map_result *r)
{
    r->T_mean_C = w->Tsum / (double)w->n - KELVIN;
    r->T_min_C = w->Tmin - KELVIN;
    r->T_max_C = w->Tmax - KELVIN;
    r->Re_max = w->Remax;
    r->heater_duty = (double)w->heater_steps / (double)w->n;
    cycle_figures(w, m, r);
}

cpd_status cpd_map_point_run(const cpd_scenario *sc, const cpd_map_settings *ms,
                             const volatile sig_atomic_t *stop, cpd_map_result *out)
{
    memset(out, 0, sizeof *out);
    out->Q_in_J = out->Q_lost_J = out->W_mag_J = out->W_damp_J = NAN;
    out->dE_mech_J = out->closure_J = out->efficiency = out->carnot = NAN;
    cpd_model m;
    cpd_status st = cpd_model_create(sc, &m);
    if (st.code) {
        cpd_model_destroy(&m);
        return st;
    }
    out->window_s = cpd_map_window_s(ms, (double)m.nsteps * m.dt_s);
    long nw = lround(out->window_s / m.dt_s);
    nw = nw < 2 ? 2 : nw > m.nsteps ? m.nsteps : nw;
    cpd_state s;
    window w;
    st = cpd_state_create(&m, &s);
    if (st.code) {
        cpd_model_destroy(&m);
        return st;
    }
    st = window_alloc(&w, nw + 1);
    if (!st.code)
        st = run_loop(&m, &s, stop, m.nsteps - nw, &w, out);
    if (!st.code && !out->interrupted) {
        const cpd_classify_input in = { w.t, w.theta, m.magnet_on ? w.tau : NULL, w.n, m.pend.mgL_Nm };
        st = cpd_classify_window(&ms->classify, &in, &out->cls);
        if (!st.code)
            summarize(&w, &m, out);
    }
    free(w.buf);
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
    return st;
}
