/* Map grids: parsing KEY=SPEC, numbering points, the scenario of a point (map_grid.h). */
#include "curiepend/map_grid.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* shortest %g text that reads back as exactly v ("50", not "5e+01", between 1e-4 and 1e15) */
static void shortest(double v, char *buf, size_t n)
{
    const int plain = v == 0.0 || (fabs(v) >= 1e-4 && fabs(v) < 1e15);
    for (int prec = 1; prec <= 17; prec++) {
        snprintf(buf, n, "%.*g", prec, v);
        if (strtod(buf, NULL) == v && !(plain && strchr(buf, 'e')))
            return;
    }
}

static int parse_num(const char *s, double *v)
{
    char *end = NULL;
    *v = strtod(s, &end);
    return end != s && *end == '\0' && isfinite(*v);
}

static cpd_status axis_alloc(cpd_map_axis *a, long n)
{
    if (n < 1 || n > CPD_MAP_MAX_VALUES)
        return cpd_error(CPD_ERR_INPUT, "--vary %s=%s: %ld values (allowed 1..%d)", a->key, a->spec, n,
                         CPD_MAP_MAX_VALUES);
    a->value = calloc((size_t)n, sizeof *a->value);
    a->number = calloc((size_t)n, sizeof *a->number);
    if (!a->value || !a->number)
        return cpd_error(CPD_ERR_RUNTIME, "--vary: out of memory");
    a->n = (int)n;
    return cpd_ok();
}

static cpd_status parse_range(cpd_map_axis *a, char *spec)
{
    char *c1 = strchr(spec, ':');
    char *c2 = strchr(c1 + 1, ':');
    char *slash = strchr(c1 + 1, '/');
    double from, to, step = 0.0, count = 0.0;
    if ((c2 != NULL) == (slash != NULL))
        return cpd_error(CPD_ERR_INPUT, "--vary %s=%s: a range is from:to:step or from:to/N", a->key,
                         a->spec);
    char *third = c2 ? c2 : slash;
    *c1 = '\0', *third = '\0';
    if (!parse_num(spec, &from) || !parse_num(c1 + 1, &to) || !parse_num(third + 1, c2 ? &step : &count))
        return cpd_error(CPD_ERR_INPUT, "--vary %s=%s: from, to and %s must be finite numbers", a->key,
                         a->spec, c2 ? "step" : "N");
    if (to < from)
        return cpd_error(CPD_ERR_INPUT, "--vary %s=%s: to (%g) is below from (%g)", a->key, a->spec, to,
                         from);
    long n;
    if (c2) {
        if (!(step > 0.0))
            return cpd_error(CPD_ERR_INPUT, "--vary %s=%s: step %g must be > 0", a->key, a->spec, step);
        const double nn = floor((to - from) / step + 1e-9) + 1.0;
        n = nn > CPD_MAP_MAX_VALUES ? CPD_MAP_MAX_VALUES + 1 : (long)nn;
    } else {
        if (count != floor(count) || count < 2.0 || (count > 1.0 && from == to))
            return cpd_error(CPD_ERR_INPUT, "--vary %s=%s: N must be a whole number >= 2 and from < to",
                             a->key, a->spec);
        n = count > CPD_MAP_MAX_VALUES ? CPD_MAP_MAX_VALUES + 1 : (long)count;
    }
    cpd_status st = axis_alloc(a, n);
    for (long i = 0; !st.code && i < n; i++) {
        /* each value from its index, never by accumulation; the last of N is exactly `to` */
        const double v = c2 ? from + (double)i * step
                            : (i == n - 1 ? to : from + (to - from) * (double)i / (double)(n - 1));
        /* rounded to 12 significant digits: 0:1:0.1 gives 0.3, not 0.30000000000000004 */
        char tmp[40];
        snprintf(tmp, sizeof tmp, "%.12g", v);
        a->number[i] = strtod(tmp, NULL);
        shortest(a->number[i], a->value[i], CPD_MAP_VALUE_LEN);
    }
    return st;
}

static cpd_status parse_list(cpd_map_axis *a, char *spec)
{
    long n = 1;
    for (const char *p = spec; *p; p++)
        n += *p == ',';
    cpd_status st = axis_alloc(a, n);
    char *save = NULL;
    long i = 0;
    for (char *tok = strtok_r(spec, ",", &save); !st.code && tok; tok = strtok_r(NULL, ",", &save), i++) {
        while (*tok == ' ')
            tok++;
        size_t len = strlen(tok);
        while (len > 0 && tok[len - 1] == ' ')
            tok[--len] = '\0';
        if (len == 0 || len >= CPD_MAP_VALUE_LEN)
            return cpd_error(CPD_ERR_INPUT, "--vary %s=%s: value %ld is empty or too long", a->key, a->spec,
                             i + 1);
        double v;
        a->number[i] = parse_num(tok, &v) ? v : NAN;
        snprintf(a->value[i], CPD_MAP_VALUE_LEN, "%s", tok);
    }
    if (!st.code && i != n)
        return cpd_error(CPD_ERR_INPUT, "--vary %s=%s: an empty value in the list", a->key, a->spec);
    return st;
}

static cpd_status check_key(const cpd_map_grid *g, const char *key, const char *spec)
{
    char sec[128], why[400];
    const char *dot = strchr(key, '.');
    if (!dot || dot == key || !dot[1] || (size_t)(dot - key) >= sizeof sec)
        return cpd_error(CPD_ERR_INPUT, "--vary %s=%s: expected section.key=SPEC", key, spec);
    snprintf(sec, sizeof sec, "%.*s", (int)(dot - key), key);
    if (cpd_scenario_key_index(sec, dot + 1, why, sizeof why) < 0)
        return cpd_error(CPD_ERR_INPUT, "--vary %s=%s: %s", key, spec, why);
    for (int i = 0; i < g->naxes; i++)
        if (strcmp(g->axis[i].key, key) == 0)
            return cpd_error(CPD_ERR_INPUT, "--vary %s: the key is varied twice", key);
    return cpd_ok();
}

cpd_status cpd_map_grid_add(cpd_map_grid *g, const char *key_spec)
{
    if (g->naxes >= CPD_MAP_MAX_AXES)
        return cpd_error(CPD_ERR_INPUT, "--vary %s: at most %d keys", key_spec, CPD_MAP_MAX_AXES);
    const char *eq = strchr(key_spec, '=');
    cpd_map_axis *a = &g->axis[g->naxes];
    memset(a, 0, sizeof *a);
    if (!eq || eq == key_spec || !eq[1] || (size_t)(eq - key_spec) >= sizeof a->key ||
        strlen(eq + 1) >= sizeof a->spec)
        return cpd_error(CPD_ERR_INPUT,
                         "--vary '%s': expected section.key=SPEC (SPEC: a,b,c or from:to:step "
                         "or from:to/N)",
                         key_spec);
    snprintf(a->key, sizeof a->key, "%.*s", (int)(eq - key_spec), key_spec);
    snprintf(a->spec, sizeof a->spec, "%s", eq + 1);
    cpd_status st = check_key(g, a->key, a->spec);
    if (st.code)
        return st;
    char spec[256];
    snprintf(spec, sizeof spec, "%s", a->spec);
    st = strchr(spec, ':') ? parse_range(a, spec) : parse_list(a, spec);
    if (!st.code) {
        const long np = (g->naxes == 0 ? 1 : g->npoints) * (long)a->n;
        if (np > CPD_MAP_MAX_POINTS)
            st = cpd_error(CPD_ERR_INPUT, "--vary %s: the grid would have %ld points (at most %d)", key_spec,
                           np, CPD_MAP_MAX_POINTS);
        else
            g->npoints = np;
    }
    if (st.code) {
        free(a->value);
        free(a->number);
        memset(a, 0, sizeof *a);
        return st;
    }
    g->naxes++;
    return st;
}

void cpd_map_grid_destroy(cpd_map_grid *g)
{
    for (int i = 0; i < g->naxes; i++) {
        free(g->axis[i].value);
        free(g->axis[i].number);
    }
    memset(g, 0, sizeof *g);
}

void cpd_map_grid_coords(const cpd_map_grid *g, long p, int *idx)
{
    for (int i = g->naxes - 1; i >= 0; i--) {
        idx[i] = (int)(p % g->axis[i].n);
        p /= g->axis[i].n;
    }
}

cpd_status cpd_map_grid_scenario(const cpd_map_grid *g, const cpd_scenario *base, long p, cpd_scenario *sc,
                                 int *inconsistent)
{
    *inconsistent = 0;
    int idx[CPD_MAP_MAX_AXES];
    cpd_map_grid_coords(g, p, idx);
    *sc = *base;
    for (int i = 0; i < g->naxes; i++) {
        char assign[256];
        snprintf(assign, sizeof assign, "%s=%s", g->axis[i].key, g->axis[i].value[idx[i]]);
        cpd_status st = cpd_scenario_set(sc, assign, "--vary");
        if (st.code)
            return cpd_error(st.code, "map point %ld: %s", p, st.msg);
    }
    cpd_status st = cpd_scenario_validate(sc);
    if (st.code) {
        *inconsistent = 1;
        return cpd_error(st.code, "map point %ld: %s", p, st.msg);
    }
    return st;
}
