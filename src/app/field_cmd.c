/* `curiepend field --points FILE`: B of the scenario's magnet at given points. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "curiepend/model.h"
#include "curiepend/trace_read.h"

static void field_usage(void)
{
    printf("usage: curiepend field [SCENARIO.ini] [--set section.key=value ...] --points FILE\n\n"
           "Reads points, one 'x,y,z' per line in metres in the global frame (pivot at the origin,\n"
           "x right, y up; an optional first line 'x_m,y_m,z_m' (or 'x,y,z') as a header; blank lines\n"
           "and lines starting with '#' are\n"
           "skipped; '-' reads standard input), and prints CSV x_m,y_m,z_m,Bx_T,By_T,Bz_T for the\n"
           "scenario's magnet (pose derived from magnet.angle_deg, tilt_deg and gap_m). Points\n"
           "inside the magnet are an error.\n");
}

/* parse "x,y,z" exactly: three finite numbers, nothing else */
static int parse_point(char *line, double p[3])
{
    char *s = line;
    for (int i = 0; i < 3; i++) {
        char *end = NULL;
        errno = 0;
        p[i] = strtod(s, &end);
        if (end == s || errno == ERANGE || !isfinite(p[i]))
            return 0;
        while (*end == ' ' || *end == '\t')
            end++;
        if (i < 2) {
            if (*end != ',')
                return 0;
            s = end + 1;
        } else {
            s = end;
        }
    }
    while (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n')
        s++;
    return *s == '\0';
}

static int is_blank_or_comment(const char *line)
{
    while (*line == ' ' || *line == '\t')
        line++;
    return *line == '\0' || *line == '\n' || *line == '\r' || *line == '#';
}

/* the documented header, exactly (spaces around the names allowed) */
static int is_header(const char *line)
{
    char buf[64];
    size_t o = 0;
    for (const char *p = line; *p && *p != '\n' && *p != '\r' && o + 1 < sizeof buf; p++)
        if (*p != ' ' && *p != '\t')
            buf[o++] = *p;
    buf[o] = '\0';
    return strcmp(buf, "x_m,y_m,z_m") == 0 || strcmp(buf, "x,y,z") == 0;
}

/* read and check every point first, so a bad line prints no partial CSV */
static cpd_status read_points(const cpd_model *m, FILE *in, const char *name, double **pts, long *npts)
{
    char line[4096];
    long lineno = 0, n = 0, cap = 0;
    double *p = NULL;
    while (fgets(line, sizeof line, in)) {
        lineno++;
        if (!strchr(line, '\n') && !feof(in))
            return free(p), cpd_error(CPD_ERR_INPUT, "%s:%ld: line too long", name, lineno);
        if (is_blank_or_comment(line))
            continue;
        if (n == cap) {
            cap = cap ? 2 * cap : 256;
            double *q = realloc(p, sizeof(double) * 3 * (size_t)cap);
            if (!q)
                return free(p), cpd_error(CPD_ERR_RUNTIME, "out of memory reading %s", name);
            p = q;
        }
        double *x = p + 3 * n;
        if (!parse_point(line, x)) {
            if (n == 0 && lineno == 1 && is_header(line))
                continue;
            line[strcspn(line, "\r\n")] = '\0';
            char q[200];
            cpdio_excerpt(q, sizeof q, line, strlen(line), 40);
            free(p);
            return cpd_error(
                CPD_ERR_INPUT,
                "%s:%ld: '%s': expected x,y,z (three finite numbers in metres; the only header is "
                "x_m,y_m,z_m)",
                name, lineno, q);
        }
        if (cpd_magnet_field_contains(&m->magnet, x)) {
            const cpd_status st =
                cpd_error(CPD_ERR_INPUT, "%s:%ld: point (%g, %g, %g) m is inside the magnet", name, lineno,
                          x[0], x[1], x[2]);
            free(p);
            return st;
        }
        n++;
    }
    if (ferror(in))
        return free(p), cpd_error(CPD_ERR_RUNTIME, "%s: read error", name);
    *pts = p;
    *npts = n;
    return cpd_ok();
}

static cpd_status process(const cpd_model *m, FILE *in, const char *name)
{
    double *p = NULL;
    long n = 0;
    cpd_status st = read_points(m, in, name, &p, &n);
    if (st.code)
        return st;
    printf("x_m,y_m,z_m,Bx_T,By_T,Bz_T\n");
    for (long i = 0; i < n; i++) {
        double B[3];
        cpd_magnet_field_at(&m->magnet, p + 3 * i, B);
        printf("%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", p[3 * i], p[3 * i + 1], p[3 * i + 2], B[0], B[1],
               B[2]);
    }
    free(p);
    return cpd_ok();
}

int cpd_cmd_field(int argc, char **argv)
{
    const char *points = NULL;
    const cpd_opt opts[] = { { "--points", CPD_OPT_STRING, NULL, &points } };
    cpd_cli cli;
    cpd_status st = cpd_cli_parse(argc, argv, opts, 1, &cli);
    if (st.code)
        return cpd_cli_fail("field", st);
    if (cli.help) {
        field_usage();
        return 0;
    }
    if (!points)
        return cpd_cli_fail("field", cpd_error(CPD_ERR_INPUT, "--points FILE is required"));
    cpd_model m;
    st = cpd_cli_model(&cli, &m);
    if (st.code)
        return cpd_cli_fail("field", st);
    FILE *in = strcmp(points, "-") == 0 ? stdin : fopen(points, "r");
    if (!in) {
        st = cpd_error(CPD_ERR_INPUT, "--points %s: cannot open: %s", points, strerror(errno));
    } else {
        st = process(&m, in, points);
        if (in != stdin)
            fclose(in);
    }
    cpd_model_destroy(&m);
    if (st.code)
        return cpd_cli_fail("field", st);
    return fflush(stdout) == 0 ? 0 : 1;
}
