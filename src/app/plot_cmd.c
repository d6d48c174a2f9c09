/* `curiepend plot TRACE.csv --out FILE.png [--columns a,b]`: a run's trace as stacked
 * panels sharing the time axis (the paper's Fig. 4 a/b by default). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "plot.h"

#define MAX_COLS 256

static void plot_usage(void)
{
    printf("usage:\n"
           "  curiepend plot TRACE.csv --out FILE.png [--columns LIST] [--title TEXT]\n"
           "      Draws columns of a run's trace (OUT/trace.csv) against t_s, one panel each,\n"
           "      stacked and sharing the time axis. Default columns theta_deg,omega_rad_s\n"
           "      (the paper's Fig. 4 a/b); at most %d. The PNG is 1200 px wide (800 px high\n"
           "      for one panel, 900 for two, 300 more per further panel), written atomically.\n",
           CPDIO_PLOT_MAX_PANELS);
}

/* a column name as an axis label with its unit; other names stay as they are */
static const char *axis_label(const char *col)
{
    static const char *const map[][2] = {
        { "theta_deg", "θ (deg)" },
        { "omega_rad_s", "θ′ (rad/s)" },
        { "t_s", "t (s)" },
        { "tau_mag_Nm", "τ_{mag} (N·m)" },
        { "tau_gravity_Nm", "τ_{g} (N·m)" },
        { "T_min_C", "T_{min} (°C)" },
        { "T_mean_C", "T_{mean} (°C)" },
        { "T_max_C", "T_{max} (°C)" },
        { "T_center_C", "T_{center} (°C)" },
        { "M_mean_A_m", "|M|_{mean} (A/m)" },
        { "F_mag_x_N", "F_{x} (N)" },
        { "F_mag_y_N", "F_{y} (N)" },
        { "F_mag_z_N", "F_{z} (N)" },
    };
    for (size_t i = 0; i < sizeof map / sizeof map[0]; i++)
        if (strcmp(col, map[i][0]) == 0)
            return map[i][1];
    return col;
}

/* split a line in place at commas (the trace never quotes); returns the field count */
static int split(char *line, char **f, int cap)
{
    int n = 0;
    line[strcspn(line, "\r\n")] = 0;
    for (char *p = line;; p++) {
        if (n < cap)
            f[n] = p;
        n++;
        p = strchr(p, ',');
        if (!p)
            break;
        *p = 0;
    }
    return n;
}

typedef struct trace_cols {
    int want[CPDIO_PLOT_MAX_PANELS + 1]; /* header index of t_s, then each requested column */
    int nwant;
    double *v[CPDIO_PLOT_MAX_PANELS + 1];
    long n, cap;
} trace_cols;

static cpd_status find_columns(const char *path, char **hdr, int nh, const char **names, int nnames,
                               trace_cols *tc)
{
    tc->nwant = nnames + 1;
    for (int k = 0; k < tc->nwant; k++) {
        const char *name = k ? names[k - 1] : "t_s";
        tc->want[k] = -1;
        for (int i = 0; i < nh && i < MAX_COLS; i++)
            if (strcmp(hdr[i], name) == 0)
                tc->want[k] = i;
        if (tc->want[k] >= 0)
            continue;
        char avail[400];
        size_t o = 0;
        avail[0] = 0;
        for (int i = 0; i < nh && i < MAX_COLS && o + 2 < sizeof avail; i++)
            o += (size_t)snprintf(avail + o, sizeof avail - o, "%s%s", i ? "," : "", hdr[i]);
        return cpd_error(CPD_ERR_INPUT, "%s: no column '%s' (the columns are %s)", path, name, avail);
    }
    return cpd_ok();
}

static cpd_status add_row(const char *path, long lineno, char **f, int nf, int nh, char **hdr, trace_cols *tc)
{
    if (nf != nh)
        return cpd_error(CPD_ERR_INPUT, "%s:%ld: %d fields, the header has %d", path, lineno, nf, nh);
    if (tc->n == tc->cap) {
        const long cap = tc->cap ? 2 * tc->cap : 4096;
        for (int k = 0; k < tc->nwant; k++) {
            double *p = realloc(tc->v[k], (size_t)cap * sizeof *p);
            if (!p)
                return cpd_error(CPD_ERR_RUNTIME, "%s: out of memory at line %ld", path, lineno);
            tc->v[k] = p;
        }
        tc->cap = cap;
    }
    for (int k = 0; k < tc->nwant; k++) {
        const char *s = f[tc->want[k]];
        char *end;
        errno = 0;
        const double v = strtod(s, &end);
        if (end == s || *end || !isfinite(v))
            return cpd_error(CPD_ERR_INPUT, "%s:%ld: column %s: '%s' is not a finite number", path, lineno,
                             hdr[tc->want[k]], s);
        tc->v[k][tc->n] = v;
    }
    tc->n++;
    return cpd_ok();
}

static cpd_status read_trace(const char *path, const char **names, int nnames, trace_cols *tc)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return cpd_error(CPD_ERR_INPUT, "%s: cannot open: %s", path, strerror(errno));
    char *hline = NULL, *line = NULL;
    size_t hcap = 0, lcap = 0;
    char *hdr[MAX_COLS], *fld[MAX_COLS];
    cpd_status st = cpd_ok();
    if (getline(&hline, &hcap, f) < 0) {
        st = cpd_error(CPD_ERR_INPUT, "%s: empty file (expected a header line)", path);
    } else {
        const int nh = split(hline, hdr, MAX_COLS);
        if (nh > MAX_COLS)
            st = cpd_error(CPD_ERR_INPUT, "%s:1: %d columns (at most %d)", path, nh, MAX_COLS);
        if (!st.code)
            st = find_columns(path, hdr, nh, names, nnames, tc);
        for (long lineno = 2; !st.code && getline(&line, &lcap, f) >= 0; lineno++) {
            if (line[strspn(line, " \t\r\n")] == 0)
                continue; /* blank lines (a trailing newline) */
            const int nf = split(line, fld, MAX_COLS);
            st = add_row(path, lineno, fld, nf > MAX_COLS ? MAX_COLS + 1 : nf, nh, hdr, tc);
        }
        if (!st.code && ferror(f))
            st = cpd_error(CPD_ERR_RUNTIME, "%s: read error: %s", path, strerror(errno));
        if (!st.code && tc->n < 2)
            st = cpd_error(CPD_ERR_INPUT, "%s: %ld data rows (a plot needs at least 2)", path, tc->n);
    }
    free(hline);
    free(line);
    fclose(f);
    return st;
}

int cpd_cmd_plot(int argc, char **argv)
{
    const char *out = NULL, *columns = "theta_deg,omega_rad_s", *title = NULL;
    const cpd_opt opts[] = {
        { "--out", CPD_OPT_STRING, NULL, &out },
        { "--columns", CPD_OPT_STRING, NULL, &columns },
        { "--title", CPD_OPT_STRING, NULL, &title },
    };
    cpd_cli cli;
    cpd_status st = cpd_cli_parse(argc, argv, opts, 3, &cli);
    if (st.code)
        return cpd_cli_fail("plot", st);
    if (cli.help) {
        plot_usage();
        return 0;
    }
    if (!cli.scenario_path)
        return cpd_cli_fail(
            "plot", cpd_error(CPD_ERR_INPUT, "which trace? (curiepend plot TRACE.csv --out FILE.png)"));
    if (cli.nsets)
        return cpd_cli_fail(
            "plot", cpd_error(CPD_ERR_INPUT, "--set does not apply (plot reads a trace, not a scenario)"));
    if (!out)
        return cpd_cli_fail("plot", cpd_error(CPD_ERR_INPUT, "--out FILE.png is required"));
    /* the column list, split in a copy */
    char list[1024];
    if (strlen(columns) >= sizeof list)
        return cpd_cli_fail("plot", cpd_error(CPD_ERR_INPUT, "--columns: too long"));
    strcpy(list, columns);
    char *names[CPDIO_PLOT_MAX_PANELS + 1];
    const int nn = split(list, names, CPDIO_PLOT_MAX_PANELS + 1);
    if (nn > CPDIO_PLOT_MAX_PANELS)
        return cpd_cli_fail("plot", cpd_error(CPD_ERR_INPUT, "--columns: %d columns (at most %d)", nn,
                                              CPDIO_PLOT_MAX_PANELS));
    for (int i = 0; i < nn; i++)
        if (!names[i][0])
            return cpd_cli_fail("plot", cpd_error(CPD_ERR_INPUT, "--columns '%s': an empty name", columns));

    trace_cols tc;
    memset(&tc, 0, sizeof tc);
    st = read_trace(cli.scenario_path, (const char **)names, nn, &tc);
    if (!st.code) {
        cpdio_plot_series se[CPDIO_PLOT_MAX_PANELS];
        cpdio_plot_panel pn[CPDIO_PLOT_MAX_PANELS];
        for (int i = 0; i < nn; i++) {
            se[i] = (cpdio_plot_series){ tc.v[0], tc.v[i + 1], tc.n, NULL };
            pn[i] = (cpdio_plot_panel){ axis_label(names[i]), &se[i], 1, NULL, 0, 0, 0.0, 0.0, i };
        }
        const int h = nn == 1 ? 800 : nn == 2 ? 900 : 300 + 300 * nn;
        const cpdio_plot_figure fig = { 1200, h, title, "t (s)", pn, nn, 0, 0.0, 0.0, NULL };
        st = cpdio_plot_write_png(out, &fig);
    }
    for (int k = 0; k < tc.nwant; k++)
        free(tc.v[k]);
    if (st.code)
        return cpd_cli_fail("plot", st);
    return 0;
}
