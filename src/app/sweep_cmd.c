/* `curiepend sweep force-temperature|torque-angle`: the paper's Fig. 2 and Fig. 3. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "curiepend/atomic_file.h"
#include "curiepend/sweep.h"
#include "plot.h"

#define DEG (M_PI / 180.0)
#define KELVIN 273.15
#define MAX_GAPS 64

static void sweep_usage(void)
{
    printf("usage:\n"
           "  curiepend sweep force-temperature [SCENARIO.ini] [--set k=v ...] [--gaps LIST] [--theta DEG]\n"
           "                  [--from C] [--to C] [--step C] [--out FILE] [--plot FILE.png]\n"
           "      |F| versus a uniform bob temperature at a fixed angle (the paper's Fig. 2).\n"
           "      Columns gap_m,T_C,F_x_N,F_y_N,F_z_N,F_abs_N. Defaults: gaps 0.01,0.015,0.02 (or the one\n"
           "      --set magnet.gap_m names; with --gaps it is refused),\n"
           "      theta 30, 25 to 365 C by 1 C.\n"
           "  curiepend sweep torque-angle [SCENARIO.ini] [--set k=v ...] [--gaps LIST] [--T C]\n"
           "                  [--from DEG] [--to DEG] [--step DEG] [--out FILE] [--plot FILE.png]\n"
           "      Magnetic torque about +z versus angle at a uniform temperature (Fig. 3).\n"
           "      Columns gap_m,theta_deg,tau_z_Nm (tau_z is the physical torque about +z; the\n"
           "      paper's tau_mag is -tau_z). Defaults: same gaps, 345 C, -10 to 70 deg by 1 deg.\n"
           "  CSV goes to standard output, or to FILE (written atomically) with --out.\n"
           "  --plot FILE.png also draws the sweep (1200x800 PNG, one line per gap, at most 8;\n"
           "  a dashed line at Tc or at tau_z = 0), written after the CSV.\n");
}

typedef struct sweep_args {
    int torque; /* 0 force-temperature, 1 torque-angle */
    double gaps[MAX_GAPS];
    int ngaps;
    double fixed; /* theta (deg) or T (C) */
    double from, to, step;
    long count;
    const char *out;
    const char *plot; /* PNG path or NULL */
} sweep_args;

/* the swept values and the plotted quantity, per gap (ngaps * count each) */
typedef struct sweep_data {
    double *x, *y;
} sweep_data;

static cpd_status parse_range(sweep_args *a, const char *from, const char *to, const char *step)
{
    cpd_status st = cpd_ok();
    if (from)
        st = cpd_cli_double("--from", from, &a->from);
    if (!st.code && to)
        st = cpd_cli_double("--to", to, &a->to);
    if (!st.code && step)
        st = cpd_cli_double("--step", step, &a->step);
    if (st.code)
        return st;
    if (!(a->step > 0.0))
        return cpd_error(CPD_ERR_INPUT, "--step %g: must be > 0", a->step);
    if (a->to < a->from)
        return cpd_error(CPD_ERR_INPUT, "--from %g --to %g: 'to' must not be below 'from'", a->from, a->to);
    const double n = floor((a->to - a->from) / a->step + 1e-9) + 1.0;
    if (n > 1e6)
        return cpd_error(CPD_ERR_INPUT, "--from/--to/--step give %.0f points (at most 1e6)", n);
    a->count = (long)n;
    return cpd_ok();
}

static cpd_status parse_args(int argc, char **argv, sweep_args *a, cpd_cli *cli)
{
    const char *gaps = NULL, *theta = NULL, *T = NULL, *from = NULL, *to = NULL, *step = NULL;
    const cpd_opt opts[] = {
        { "--gaps", CPD_OPT_STRING, NULL, &gaps },  { "--theta", CPD_OPT_STRING, NULL, &theta },
        { "--T", CPD_OPT_STRING, NULL, &T },        { "--from", CPD_OPT_STRING, NULL, &from },
        { "--to", CPD_OPT_STRING, NULL, &to },      { "--step", CPD_OPT_STRING, NULL, &step },
        { "--out", CPD_OPT_STRING, NULL, &a->out }, { "--plot", CPD_OPT_STRING, NULL, &a->plot },
    };
    cpd_status st = cpd_cli_parse(argc, argv, opts, 8, cli);
    if (st.code || cli->help)
        return st;
    a->gaps[0] = 0.01, a->gaps[1] = 0.015, a->gaps[2] = 0.02, a->ngaps = 3;
    /* --set magnet.gap_m without --gaps sweeps that one gap; with --gaps it is a conflict */
    const char *set_gap = NULL;
    for (int i = 0; i < cli->nsets; i++)
        if (strncmp(cli->sets[i], "magnet.gap_m=", 13) == 0)
            set_gap = cli->sets[i] + 13;
    if (set_gap && gaps)
        return cpd_error(CPD_ERR_INPUT, "--set magnet.gap_m and --gaps both name the gaps: use one");
    if (set_gap) {
        a->ngaps = 1;
        if ((st = cpd_cli_double("--set magnet.gap_m", set_gap, &a->gaps[0])).code)
            return st;
    }
    if (gaps && (st = cpd_cli_double_list("--gaps", gaps, a->gaps, MAX_GAPS, &a->ngaps)).code)
        return st;
    for (int i = 0; i < a->ngaps; i++)
        if (!(a->gaps[i] > 0.0))
            return cpd_error(CPD_ERR_INPUT, "--gaps: %g m: every gap must be > 0", a->gaps[i]);
    if (a->torque) {
        if (theta)
            return cpd_error(CPD_ERR_INPUT,
                             "--theta belongs to force-temperature (torque-angle sweeps theta)");
        a->fixed = 345.0, a->from = -10.0, a->to = 70.0, a->step = 1.0;
        if (T && (st = cpd_cli_double("--T", T, &a->fixed)).code)
            return st;
    } else {
        if (T)
            return cpd_error(CPD_ERR_INPUT, "--T belongs to torque-angle (force-temperature sweeps T)");
        a->fixed = 30.0, a->from = 25.0, a->to = 365.0, a->step = 1.0;
        if (theta && (st = cpd_cli_double("--theta", theta, &a->fixed)).code)
            return st;
    }
    if ((st = parse_range(a, from, to, step)).code)
        return st;
    /* a figure's limits are checked here, before any output appears */
    if (a->plot && a->ngaps > CPDIO_PLOT_MAX_SERIES)
        return cpd_error(CPD_ERR_INPUT, "--plot: %d gaps (a figure holds at most %d)", a->ngaps,
                         CPDIO_PLOT_MAX_SERIES);
    if (a->plot && a->count < 2)
        return cpd_error(CPD_ERR_INPUT,
                         "--plot: the sweep has one point (--from %g --to %g): a line needs two", a->from,
                         a->to);
    return cpd_ok();
}

/* every (gap, theta) of the sweep must leave the bob outside the magnet */
static cpd_status check_clear(const cpd_model *m, double theta_deg)
{
    const double c[3] = { m->L_m * sin(theta_deg * DEG), -m->L_m * cos(theta_deg * DEG), 0.0 };
    if (cpd_magnet_field_distance(&m->magnet, c) <= m->R_m)
        return cpd_error(CPD_ERR_INPUT, "gap %g m, theta %g deg: the bob intersects the magnet", m->sc.gap_m,
                         theta_deg);
    return cpd_ok();
}

static cpd_status sweep_gap(const cpd_scenario *sc, const sweep_args *a, double gap, FILE *out, double *px,
                            double *py)
{
    cpd_model m;
    cpd_state s;
    cpd_status st = cpd_sweep_setup(sc, gap, &m, &s);
    if (st.code)
        return st;
    for (long i = 0; !st.code && i < a->count; i++) {
        const double v = a->from + (double)i * a->step;
        const double theta_deg = a->torque ? v : a->fixed, T_C = a->torque ? a->fixed : v;
        st = check_clear(&m, theta_deg);
        if (st.code)
            break;
        double F[3], tau;
        cpd_sweep_eval(&m, &s, theta_deg * DEG, T_C + KELVIN, F, &tau);
        const double F_abs = sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]);
        if (px)
            px[i] = v, py[i] = a->torque ? tau : F_abs;
        if (a->torque)
            fprintf(out, "%.10g,%.10g,%.10g\n", gap, theta_deg, tau);
        else
            fprintf(out, "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", gap, T_C, F[0], F[1], F[2], F_abs);
    }
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
    return st;
}

/* the figure of the sweep: the paper's Fig. 2 (|F| against T, a line at Tc) or Fig. 3
 * (tau_z against theta, a line at tau_z = 0), one series per gap */
static cpd_status plot_sweep(const sweep_args *a, const cpd_scenario *sc, const sweep_data *d)
{
    cpdio_plot_series se[CPDIO_PLOT_MAX_SERIES];
    char labels[CPDIO_PLOT_MAX_SERIES][64], ref_label[64], title[160];
    for (int g = 0; g < a->ngaps; g++) {
        snprintf(labels[g], sizeof labels[g], "L_{gap} = %g cm", a->gaps[g] * 100.0);
        se[g] = (cpdio_plot_series){ d->x + (size_t)g * (size_t)a->count, d->y + (size_t)g * (size_t)a->count,
                                     a->count, labels[g] };
    }
    cpdio_plot_ref ref;
    if (a->torque) {
        snprintf(title, sizeof title, "Magnetic torque against angle, T = %g °C", a->fixed);
        ref = (cpdio_plot_ref){ 0, 0.0, NULL };
    } else {
        snprintf(title, sizeof title, "Magnetic force against bob temperature, θ = %g°", a->fixed);
        snprintf(ref_label, sizeof ref_label, "T_{c} = %g °C", sc->Tc_C);
        ref = (cpdio_plot_ref){ 1, sc->Tc_C, ref_label };
    }
    /* the Tc line only when Tc lies in the swept range (it would otherwise stretch the axis) */
    const int nrefs = a->torque || (sc->Tc_C >= a->from && sc->Tc_C <= a->to);
    const cpdio_plot_panel pn = {
        a->torque ? "τ_{z} (N·m)" : "|F| (N)", se, a->ngaps, &ref, nrefs, 0, 0.0, 0.0, 0
    };
    const cpdio_plot_figure fig = { 1200, 800, title, a->torque ? "θ (deg)" : "T (°C)", &pn, 1, 0,
                                    0.0,  0.0, NULL };
    return cpdio_plot_write_png(a->plot, &fig);
}

int cpd_cmd_sweep(int argc, char **argv)
{
    sweep_args a;
    memset(&a, 0, sizeof a);
    if (argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
        sweep_usage();
        return argc < 2 ? 2 : 0;
    }
    if (strcmp(argv[1], "torque-angle") == 0)
        a.torque = 1;
    else if (strcmp(argv[1], "force-temperature") != 0)
        return cpd_cli_fail(
            "sweep", cpd_error(CPD_ERR_INPUT, "'%s': expected force-temperature or torque-angle", argv[1]));
    cpd_cli cli;
    cpd_status st = parse_args(argc - 1, argv + 1, &a, &cli);
    if (st.code)
        return cpd_cli_fail("sweep", st);
    if (cli.help) {
        sweep_usage();
        return 0;
    }
    cpd_scenario sc;
    st = cpd_cli_scenario(&cli, &sc);
    if (st.code)
        return cpd_cli_fail("sweep", st);
    /* the CSV is built in memory (or in the atomic file) and appears only when every
     * point succeeded: an error never leaves partial output */
    cpdio_afile f;
    char *buf = NULL;
    size_t len = 0;
    FILE *out = NULL;
    if (a.out) {
        if ((st = cpdio_afile_open(&f, a.out)).code)
            return cpd_cli_fail("sweep", st);
        out = f.f;
    } else if (!(out = open_memstream(&buf, &len))) {
        return cpd_cli_fail("sweep", cpd_error(CPD_ERR_RUNTIME, "out of memory"));
    }
    sweep_data d = { NULL, NULL };
    if (a.plot) {
        const size_t n = (size_t)a.ngaps * (size_t)a.count;
        d.x = malloc(n * sizeof *d.x), d.y = malloc(n * sizeof *d.y);
        if (!d.x || !d.y)
            st = cpd_error(CPD_ERR_RUNTIME, "--plot: out of memory (%zu points)", n);
    }
    fprintf(out, a.torque ? "gap_m,theta_deg,tau_z_Nm\n" : "gap_m,T_C,F_x_N,F_y_N,F_z_N,F_abs_N\n");
    for (int g = 0; !st.code && g < a.ngaps; g++)
        st = sweep_gap(&sc, &a, a.gaps[g], out, d.x ? d.x + (size_t)g * (size_t)a.count : NULL,
                       d.y ? d.y + (size_t)g * (size_t)a.count : NULL);
    if (a.out) {
        if (st.code)
            cpdio_afile_abort(&f);
        else
            st = cpdio_afile_commit(&f);
    } else {
        fclose(out);
        if (!st.code && fwrite(buf, 1, len, stdout) != len)
            st = cpd_error(CPD_ERR_RUNTIME, "standard output: write failed");
        free(buf);
    }
    if (!st.code && a.plot)
        st = plot_sweep(&a, &sc, &d);
    free(d.x);
    free(d.y);
    if (st.code)
        return cpd_cli_fail("sweep", st);
    return fflush(stdout) == 0 ? 0 : 1;
}
