/* `curiepend plot TRACE.csv --out FILE.png [--columns a,b]`: a run's trace as stacked
 * panels sharing the time axis (the paper's Fig. 4 a/b by default). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "curiepend/trace_read.h"
#include "plot.h"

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
    const int nn = cpdio_split_commas(list, names, CPDIO_PLOT_MAX_PANELS + 1);
    if (nn > CPDIO_PLOT_MAX_PANELS)
        return cpd_cli_fail("plot", cpd_error(CPD_ERR_INPUT, "--columns: %d columns (at most %d)", nn,
                                              CPDIO_PLOT_MAX_PANELS));
    for (int i = 0; i < nn; i++)
        if (!names[i][0])
            return cpd_cli_fail("plot", cpd_error(CPD_ERR_INPUT, "--columns '%s': an empty name", columns));

    cpdio_trace_columns tc;
    st = cpdio_trace_read(cli.scenario_path, (const char *const *)names, nn, &tc);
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
    cpdio_trace_columns_free(&tc);
    if (st.code)
        return cpd_cli_fail("plot", st);
    return 0;
}
