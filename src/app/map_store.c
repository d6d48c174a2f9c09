/* A map's folder: map.ini, per-point files, map.csv (map_store.h, docs/map.md "Files"). */
#include "map_store.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "curiepend/atomic_file.h"

static const char *const col_names[MAP_NCOLS] = {
    "outcome",        "theta_min_deg", "theta_max_deg",  "amplitude_deg",   "period_s",
    "n_maxima",       "rest_deg",      "settling",       "T_mean_C",        "T_min_C",
    "T_max_C",        "heater_duty",   "Re_max",         "cycles",          "Q_in_J_cycle",
    "Q_lost_J_cycle", "W_mag_J_cycle", "W_damp_J_cycle", "dE_mech_J_cycle", "closure_J_cycle",
    "efficiency",     "carnot",        "window_s",       "error",
};

void map_csv_header(const cpd_map_grid *g, FILE *f)
{
    fputs("point", f);
    for (int i = 0; i < g->naxes; i++)
        fprintf(f, ",%s", g->axis[i].key);
    for (int c = 0; c < MAP_NCOLS; c++)
        fprintf(f, ",%s", col_names[c]);
    fputc('\n', f);
}

/* a number, or an empty field for NAN */
static size_t put_num(char *buf, size_t n, double v)
{
    return isfinite(v) ? (size_t)snprintf(buf, n, ",%.9g", v) : (size_t)snprintf(buf, n, ",");
}

void map_row_format(const cpd_map_grid *g, long p, const cpd_map_result *r, const char *kind, const char *error,
                    char *buf, size_t n)
{
    int idx[CPD_MAP_MAX_AXES];
    cpd_map_grid_coords(g, p, idx);
    size_t k = (size_t)snprintf(buf, n, "%ld", p);
    for (int i = 0; i < g->naxes && k < n; i++)
        k += (size_t)snprintf(buf + k, n - k, ",%s", g->axis[i].value[idx[i]]);
    if (error) {
        k += (size_t)snprintf(buf + k, n - k, ",%s", kind);
        for (int c = 1; c < MAP_COL_ERROR && k < n; c++)
            k += (size_t)snprintf(buf + k, n - k, ",");
        /* the message as one field: no commas, quotes or line breaks */
        char msg[600];
        snprintf(msg, sizeof msg, "%s", error);
        for (char *q = msg; *q; q++)
            if (*q == ',' || *q == '"' || *q == '\n' || *q == '\r')
                *q = *q == ',' ? ';' : ' ';
        if (k < n)
            snprintf(buf + k, n - k, ",%s", msg);
        return;
    }
    const cpd_classification *c = &r->cls;
    const double v[] = { c->theta_min_deg, c->theta_max_deg, c->amplitude_deg, c->period_s };
    if (k < n)
        k += (size_t)snprintf(buf + k, n - k, ",%s", cpd_outcome_name(c->outcome));
    for (size_t j = 0; j < sizeof v / sizeof v[0] && k < n; j++)
        k += put_num(buf + k, n - k, v[j]);
    if (k < n)
        k += (size_t)snprintf(buf + k, n - k, ",%d", c->n_maxima);
    if (k < n)
        k += put_num(buf + k, n - k, c->rest_deg);
    if (k < n)
        k += (size_t)snprintf(buf + k, n - k, ",%d", c->settling);
    const double w[] = { r->T_mean_C, r->T_min_C, r->T_max_C, r->heater_duty, r->Re_max };
    for (size_t j = 0; j < sizeof w / sizeof w[0] && k < n; j++)
        k += put_num(buf + k, n - k, w[j]);
    if (k < n)
        k += (size_t)snprintf(buf + k, n - k, ",%d", c->n_cycles);
    const double e[] = { r->Q_in_J,    r->Q_lost_J,   r->W_mag_J, r->W_damp_J, r->dE_mech_J,
                         r->closure_J, r->efficiency, r->carnot,  r->window_s };
    for (size_t j = 0; j < sizeof e / sizeof e[0] && k < n; j++)
        k += put_num(buf + k, n - k, e[j]);
    if (k < n)
        snprintf(buf + k, n - k, ",");
}

int map_row_field(const char *row, int naxes, int col, char *buf, size_t n)
{
    int target = 1 + naxes + col, f = 0;
    const char *p = row;
    while (f < target) {
        p = strchr(p, ',');
        if (!p)
            return 0;
        p++, f++;
    }
    size_t len = strcspn(p, ",\n");
    if (len >= n)
        len = n - 1;
    memcpy(buf, p, len);
    buf[len] = '\0';
    return 1;
}

cpd_status map_ini_text(const cpd_map_grid *g, const cpd_scenario *base, const cpd_map_settings *ms,
                        double settle_s, int shard_k, int shard_n, char **text)
{
    size_t len = 0;
    FILE *f = open_memstream(text, &len);
    if (!f)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory");
    const cpd_classify_settings *c = &ms->classify;
    fprintf(f,
            "; curiepend map: the grid, the classification settings and the base scenario.\n"
            "; Rerunning 'curiepend map' with the same arguments and --out computes only the\n"
            "; points missing in points/ (docs/map.md).\n[map]\npoints = %ld\n",
            g->npoints);
    for (int i = 0; i < g->naxes; i++) {
        fprintf(f, "vary = %s=%s\nvalues_%d = ", g->axis[i].key, g->axis[i].spec, i + 1);
        for (int j = 0; j < g->axis[i].n; j++)
            fprintf(f, "%s%s", j ? "," : "", g->axis[i].value[j]);
        fputc('\n', f);
    }
    if (isnan(settle_s))
        fprintf(f, "settle_s = none\n");
    else
        fprintf(f, "settle_s = %.17g\n", settle_s);
    if (isnan(ms->window_s))
        fprintf(f, "window_s = auto (max(t_end / 4, 2 s), at most t_end)\n");
    else
        fprintf(f, "window_s = %.17g\n", ms->window_s);
    fprintf(f,
            "[classify]\nrest_deg = %.17g\nrest_span_frac = %.17g\nturn_frac = %.17g\nrepeat_frac = %.17g\n"
            "max_pattern = %d\ncapture_frac = %.17g\ndecay_limit_frac = %.17g\n",
            c->rest_deg, c->rest_span_frac, c->turn_frac, c->repeat_frac, c->max_pattern, c->capture_frac,
            c->decay_limit_frac);
    if (shard_n > 0)
        fprintf(f, "[shard]\nk = %d\nn = %d\n", shard_k, shard_n);
    fprintf(f, "; the base scenario (every point applies its values of the varied keys to it)\n");
    cpd_scenario_write(base, f);
    if (fclose(f) != 0) {
        free(*text);
        *text = NULL;
        return cpd_error(CPD_ERR_RUNTIME, "out of memory");
    }
    return cpd_ok();
}

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap + 1);
    while (buf) {
        n += fread(buf + n, 1, cap - n, f);
        if (n < cap)
            break;
        char *nb = realloc(buf, 2 * cap + 1);
        if (!nb)
            free(buf);
        buf = nb, cap *= 2;
    }
    fclose(f);
    if (buf)
        buf[n] = '\0', *len = n;
    return buf;
}

/* 1-based number of the first line where a and b differ */
static int first_diff_line(const char *a, const char *b)
{
    int line = 1;
    for (; *a && *a == *b; a++, b++)
        line += *a == '\n';
    return line;
}

cpd_status map_store_open(const char *dir, const char *ini_text)
{
    char path[4200];
    cpd_status st = cpdio_prepare_dir(dir);
    if (st.code)
        return st;
    snprintf(path, sizeof path, "%s/points", dir);
    if ((st = cpdio_prepare_dir(path)).code)
        return st;
    snprintf(path, sizeof path, "%s/map.ini", dir);
    size_t len = 0;
    char *old = slurp(path, &len);
    if (old) {
        const int same = strcmp(old, ini_text) == 0;
        const int line = same ? 0 : first_diff_line(old, ini_text);
        free(old);
        if (!same)
            return cpd_error(
                CPD_ERR_INPUT,
                "%s holds a different map (its map.ini differs from these arguments at line %d); "
                "use another --out, or remove the folder to start over",
                dir, line);
        return cpd_ok();
    }
    cpdio_afile a;
    if ((st = cpdio_afile_open(&a, path)).code)
        return st;
    fputs(ini_text, a.f);
    return cpdio_afile_commit(&a);
}

void map_point_path(const char *dir, long p, char *buf, size_t n)
{
    snprintf(buf, n, "%s/points/%07ld.row", dir, p);
}

cpd_status map_store_point(const char *dir, long p, const char *row, double wall_s)
{
    char path[4200];
    map_point_path(dir, p, path, sizeof path);
    cpdio_afile a;
    cpd_status st = cpdio_afile_open(&a, path);
    if (st.code)
        return st;
    fprintf(a.f, "%s\nwall_s = %.3f\n", row, wall_s);
    return cpdio_afile_commit(&a);
}

int map_load_point(const char *dir, long p, char *row, size_t n, double *wall_s)
{
    char path[4200], line[128];
    map_point_path(dir, p, path, sizeof path);
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    int ok = fgets(row, (int)n, f) != NULL && strchr(row, '\n') != NULL;
    if (ok)
        row[strcspn(row, "\n")] = '\0';
    ok = ok && fgets(line, sizeof line, f) && sscanf(line, "wall_s = %lf", wall_s) == 1;
    fclose(f);
    /* the row must be this point's: its first field is p */
    char *end = NULL;
    return ok && strtol(row, &end, 10) == p && *end == ',';
}

cpd_status map_figures_alloc(long npoints, map_figures *f)
{
    const size_t n = (size_t)npoints;
    f->amplitude_deg = malloc(n * sizeof(double));
    f->period_s = malloc(n * sizeof(double));
    f->efficiency = malloc(n * sizeof(double));
    f->outcome = malloc(n * sizeof(int));
    if (!f->amplitude_deg || !f->period_s || !f->efficiency || !f->outcome) {
        map_figures_free(f);
        return cpd_error(CPD_ERR_RUNTIME, "--plot: out of memory for %ld points", npoints);
    }
    return cpd_ok();
}

void map_figures_free(map_figures *f)
{
    free(f->amplitude_deg);
    free(f->period_s);
    free(f->efficiency);
    free(f->outcome);
    memset(f, 0, sizeof *f);
}

static double field_num(const char *row, int naxes, int col)
{
    char buf[64];
    if (!map_row_field(row, naxes, col, buf, sizeof buf) || !buf[0])
        return NAN;
    return strtod(buf, NULL);
}

static void figures_set(map_figures *fig, long p, const char *row, int naxes)
{
    char out[32];
    fig->outcome[p] = -1;
    if (map_row_field(row, naxes, MAP_COL_OUTCOME, out, sizeof out) && strcmp(out, "invalid") == 0)
        fig->outcome[p] = -2;
    if (map_row_field(row, naxes, MAP_COL_OUTCOME, out, sizeof out))
        for (int o = CPD_OUTCOME_SUSTAINED; o <= CPD_OUTCOME_IRREGULAR; o++)
            if (strcmp(out, cpd_outcome_name((cpd_outcome)o)) == 0)
                fig->outcome[p] = o;
    fig->amplitude_deg[p] = field_num(row, naxes, MAP_COL_AMPLITUDE);
    fig->period_s[p] = field_num(row, naxes, MAP_COL_PERIOD);
    fig->efficiency[p] = field_num(row, naxes, MAP_COL_EFFICIENCY);
}

cpd_status map_write_csv(const char *dir, const cpd_map_grid *g, const char *const *src, map_figures *fig)
{
    char path[4200], row[MAP_ROW_MAX];
    cpdio_afile csv, wall;
    snprintf(path, sizeof path, "%s/map.csv", dir);
    cpd_status st = cpdio_afile_open(&csv, path);
    if (st.code)
        return st;
    snprintf(path, sizeof path, "%s/map_wall.csv", dir);
    if ((st = cpdio_afile_open(&wall, path)).code) {
        cpdio_afile_abort(&csv);
        return st;
    }
    map_csv_header(g, csv.f);
    fputs("point,wall_s,source\n", wall.f);
    for (long p = 0; p < g->npoints; p++) {
        double w;
        if (!map_load_point(src[p], p, row, sizeof row, &w)) {
            map_point_path(src[p], p, path, sizeof path);
            st = cpd_error(CPD_ERR_RUNTIME, "point %ld: %s is missing or torn", p, path);
            break;
        }
        fprintf(csv.f, "%s\n", row);
        fprintf(wall.f, "%ld,%.3f,%s\n", p, w, src[p]);
        if (fig)
            figures_set(fig, p, row, g->naxes);
    }
    if (st.code) {
        cpdio_afile_abort(&csv);
        cpdio_afile_abort(&wall);
        return st;
    }
    st = cpdio_afile_commit(&csv);
    cpd_status s2 = cpdio_afile_commit(&wall);
    return st.code ? st : s2;
}
