#include "curiepend/trace_csv.h"

#include "curiepend/decimal.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define KELVIN 273.15

const char *cpdio_trace_header(void)
{
    return "t_s,theta_deg,omega_rad_s,tau_mag_Nm,tau_gravity_Nm,F_mag_x_N,F_mag_y_N,F_mag_z_N,"
           "T_min_C,T_mean_C,T_max_C,T_center_C,M_mean_A_m,heater_on,h_mean_W_m2K,Re_max,"
           "Q_in_J,Q_conv_J,Q_rad_J,E_stored_J,energy_residual_J";
}

cpd_status cpdio_trace_open(cpdio_trace *t, const char *path)
{
    return cpdio_trace_open_with(t, path, "", 0);
}

cpd_status cpdio_trace_open_with(cpdio_trace *t, const char *path, const char *rows_text, size_t len)
{
    const int mirror = t->mirror;
    char *pending = t->pending;
    const size_t cap = t->pending_cap;
    memset(t, 0, sizeof *t);
    t->mirror = mirror, t->pending = pending, t->pending_cap = cap;
    cpd_status st = cpdio_afile_open(&t->file, path);
    if (st.code)
        return st;
    fprintf(t->file.f, "%s\n", cpdio_trace_header());
    if (len && fwrite(rows_text, 1, len, t->file.f) != len) {
        cpdio_afile_abort(&t->file);
        return cpd_error(CPD_ERR_RUNTIME, "%s: write failed: %s", path, strerror(errno));
    }
    for (size_t i = 0; i < len; i++)
        t->rows += rows_text[i] == '\n';
    return cpd_ok();
}

void cpdio_trace_take_pending(cpdio_trace *t, const char **text, size_t *len)
{
    *text = t->pending ? t->pending : "";
    *len = t->pending_len;
    t->pending_len = 0;
}

static cpd_status keep_pending(cpdio_trace *t, const char *row, size_t n)
{
    if (t->pending_len + n > t->pending_cap) {
        const size_t cap = 2 * (t->pending_len + n) + 4096;
        char *p = realloc(t->pending, cap);
        if (!p)
            return cpd_error(CPD_ERR_RUNTIME, "out of memory for the trace rows of the archive");
        t->pending = p, t->pending_cap = cap;
    }
    memcpy(t->pending + t->pending_len, row, n);
    t->pending_len += n;
    return cpd_ok();
}

cpd_status cpdio_trace_row(cpdio_trace *t, const cpd_model *m, const cpd_state *s)
{
    const cpd_diag *d = &s->diag;
    (void)m;
    /* "%.10g" each (ten significant digits, deterministic for a given build), heater_on as
     * "%d", the energy residual "%.6e": cpdio_decimal writes printf's bytes ~4x faster */
    const double v[] = { s->t_s,
                         s->theta_rad * 180.0 / M_PI,
                         s->omega_rad_s,
                         d->tau_mag_Nm,
                         d->tau_gravity_Nm,
                         d->F_mag_N[0],
                         d->F_mag_N[1],
                         d->F_mag_N[2],
                         d->T_min_K - KELVIN,
                         d->T_mean_K - KELVIN,
                         d->T_max_K - KELVIN,
                         d->T_center_K - KELVIN,
                         d->M_mean_A_m,
                         d->h_mean_W_m2K,
                         d->Re_max,
                         d->Q_in_J,
                         d->Q_conv_J,
                         d->Q_rad_J,
                         d->E_stored_J };
    enum { NV = sizeof v / sizeof v[0], HEATER_AFTER = 13 }; /* heater_on follows M_mean_A_m */
    char row[1024];
    size_t n = 0;
    for (int i = 0; i < NV; i++) {
        if (i == HEATER_AFTER && d->heater_on >= 0 && d->heater_on <= 9)
            row[n++] = (char)('0' + d->heater_on), row[n++] = ',';
        else if (i == HEATER_AFTER)
            n += (size_t)snprintf(row + n, sizeof row - n, "%d,", d->heater_on);
        n += (size_t)cpdio_decimal_g10(v[i], row + n);
        row[n++] = ',';
    }
    n += (size_t)cpdio_decimal_e6(d->energy_residual_J, row + n);
    row[n++] = '\n';
    if (fwrite(row, 1, n, t->file.f) != n)
        return cpd_error(CPD_ERR_RUNTIME, "%s: write failed: %s (the previous file, if any, is kept)",
                         t->file.path, strerror(errno));
    t->rows++;
    return t->mirror ? keep_pending(t, row, n) : cpd_ok();
}

cpd_status cpdio_trace_close(cpdio_trace *t)
{
    free(t->pending);
    t->pending = NULL;
    t->pending_len = t->pending_cap = 0;
    return cpdio_afile_commit(&t->file);
}

void cpdio_trace_abort(cpdio_trace *t)
{
    free(t->pending);
    t->pending = NULL;
    t->pending_len = t->pending_cap = 0;
    cpdio_afile_abort(&t->file);
}
