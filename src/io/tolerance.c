/* Numeric tolerances (curiepend/tolerance.h). */
#include "curiepend/tolerance.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static int parse_tol(const char *text, const char *end, double *out)
{
    char buf[64], *e;
    size_t n = (size_t)(end - text);
    if (n == 0 || n >= sizeof buf)
        return 0;
    memcpy(buf, text, n);
    buf[n] = '\0';
    errno = 0;
    double v = strtod(buf, &e);
    if (*e || errno || !isfinite(v) || v < 0)
        return 0;
    *out = v;
    return 1;
}

cpd_status cpdio_tol_add_rule(cpdio_tolerances *t, const char *spec)
{
    const char *eq = strchr(spec, '=');
    if (!eq || eq == spec || (size_t)(eq - spec) >= sizeof t->rules[0].name)
        return cpd_error(CPD_ERR_INPUT, "tolerance '%.80s': want NAME=RTOL or NAME=RTOL:ATOL", spec);
    const char *colon = strchr(eq + 1, ':');
    const char *rend = colon ? colon : eq + 1 + strlen(eq + 1);
    double rtol, atol = 0.0;
    if (!parse_tol(eq + 1, rend, &rtol) ||
        (colon && !parse_tol(colon + 1, colon + 1 + strlen(colon + 1), &atol)))
        return cpd_error(CPD_ERR_INPUT, "tolerance '%.80s': RTOL and ATOL must be finite numbers >= 0", spec);
    cpdio_tol_rule r = { .rtol = rtol, .atol = atol };
    memcpy(r.name, spec, (size_t)(eq - spec));
    for (int i = 0; i < t->nrules; i++)
        if (strcmp(t->rules[i].name, r.name) == 0) {
            t->rules[i] = r;
            return cpd_ok();
        }
    if (t->nrules >= CPDIO_TOL_MAX_RULES)
        return cpd_error(CPD_ERR_INPUT, "tolerance '%.80s': more than %d rules", spec, CPDIO_TOL_MAX_RULES);
    t->rules[t->nrules++] = r;
    return cpd_ok();
}

void cpdio_tol_for(const cpdio_tolerances *t, const char *name, double *rtol, double *atol)
{
    *rtol = t ? t->rtol : 0.0;
    *atol = t ? t->atol : 0.0;
    for (int i = 0; t && i < t->nrules; i++)
        if (strcmp(t->rules[i].name, name) == 0) {
            *rtol = t->rules[i].rtol;
            *atol = t->rules[i].atol;
        }
}

int cpdio_tol_close(double a, double b, double rtol, double atol)
{
    if (a == b || (isnan(a) && isnan(b)))
        return 1;
    if (!isfinite(a) || !isfinite(b))
        return 0;
    const double scale = fabs(a) > fabs(b) ? fabs(a) : fabs(b);
    return fabs(a - b) <= atol + rtol * scale;
}
