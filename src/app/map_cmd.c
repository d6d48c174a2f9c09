/* `curiepend map`: design-space maps of full coupled runs (docs/map.md). Parses the
 * grid, checks every point before anything is written, then runs the missing points
 * (serially, in --jobs worker processes or over MPI ranks) and assembles map.csv;
 * `--merge DIR` assembles the shards of a job array. */
#include <dirent.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "curiepend/atomic_file.h"
#include "curiepend/model.h"
#include "map_exec.h"
#include "map_mpi.h"
#include "map_plot.h"
#include "progress.h"

#define MAP_MAX_JOBS 256

static volatile sig_atomic_t stop_flag = 0;

static void on_signal(int sig)
{
    (void)sig;
    stop_flag = 1;
}

static void map_usage(void)
{
    printf("usage: curiepend map [SCENARIO.ini] [--set section.key=value ...] --vary KEY=SPEC [--vary "
           "KEY2=SPEC ...]\n"
           "                     --out DIR [--settle S] [--window S] [--plot FILE.png] [--jobs N] [--shard "
           "K/N] [--quiet]\n"
           "       curiepend map --merge DIR [--plot FILE.png]\n"
           "\n"
           "Runs the scenario (default: the paper's case) once per point of a grid of scenario\n"
           "keys - each point a full coupled run to time.t_end_s, no frames - and classifies\n"
           "its last window: sustained (amplitude, period, distinct swing maxima), captured\n"
           "(at rest, held by the magnet), released (at rest, not held), irregular.\n"
           "\n"
           "  --vary KEY=SPEC  a varied key (up to %d; the first varies slowest). SPEC is a list\n"
           "                   a,b,c (numbers or words), from:to:step, or from:to/N (N values,\n"
           "                   both ends included), e.g. --vary magnet.gap_m=0.008:0.02/7\n"
           "  --out DIR        DIR/map.csv (one row per point, grid order), DIR/map.ini (the grid,\n"
           "                   the classification settings, the base scenario), DIR/map_wall.csv\n"
           "                   (wall time per point), DIR/points/ (each point as it finishes)\n"
           "  --settle S       run S seconds before the window (sets time.t_end_s = S + window)\n"
           "  --window S       the classified window (default: the last quarter, at least 2 s)\n"
           "  --plot FILE.png  1 key: amplitude and period against it, outcome markers;\n"
           "                   2 keys: heat map of the amplitude with outcome symbols\n"
           "  --jobs N         N worker processes (default 1)\n"
           "  --shard K/N      only the points p with p mod N = K, into DIR/shard-K-of-N/\n"
           "  --merge DIR      check that the shards in DIR hold every point exactly once and\n"
           "                   write DIR/map.csv (and the plot)\n"
           "  --quiet          no progress bar (shown only when stderr is a terminal)\n"
           "\n"
           "Resumable: a rerun with the same arguments computes only the missing points.\n"
           "Under mpirun (a build with -DCPD_WITH_MPI=ON) the ranks share the points; rank 0\n"
           "writes. Every mode gives the same map.csv bytes. Method: docs/map.md.\n"
           "This curiepend was built %s MPI.\n",
           CPD_MAP_MAX_AXES, map_mpi_built() ? "with" : "without");
}

typedef struct map_args {
    const char *vary[CPD_MAP_MAX_AXES + 1];
    int nvary;
    const char *out, *plot, *jobs, *shard, *settle, *window, *merge;
    int quiet;
    int njobs, shard_k, shard_n;
    double settle_s;
} map_args;

/* --vary repeats, so it is taken out of argv before the shared parser sees the rest */
static cpd_status take_vary(int argc, char **argv, map_args *a, int *nargc, char **nargv)
{
    *nargc = 0;
    for (int i = 0; i < argc; i++) {
        const char *v = NULL;
        if (strcmp(argv[i], "--vary") == 0) {
            if (i + 1 >= argc)
                return cpd_error(CPD_ERR_INPUT, "--vary needs KEY=SPEC");
            v = argv[++i];
        } else if (strncmp(argv[i], "--vary=", 7) == 0) {
            v = argv[i] + 7;
        }
        if (!v) {
            nargv[(*nargc)++] = argv[i];
            continue;
        }
        if (a->nvary >= CPD_MAP_MAX_AXES)
            return cpd_error(CPD_ERR_INPUT, "--vary: at most %d keys", CPD_MAP_MAX_AXES);
        a->vary[a->nvary++] = v;
    }
    return cpd_ok();
}

static cpd_status parse_numbers(map_args *a, cpd_map_settings *ms)
{
    cpd_status st = cpd_ok();
    a->njobs = 1, a->settle_s = NAN;
    if (a->jobs) {
        char *end = NULL;
        const long n = strtol(a->jobs, &end, 10);
        if (end == a->jobs || *end || n < 1 || n > MAP_MAX_JOBS)
            return cpd_error(CPD_ERR_INPUT, "--jobs %s: allowed 1..%d", a->jobs, MAP_MAX_JOBS);
        a->njobs = (int)n;
    }
    if (a->shard) {
        int k, n, used = 0;
        if (sscanf(a->shard, "%d/%d%n", &k, &n, &used) != 2 || a->shard[used] || n < 1 || k < 0 || k >= n)
            return cpd_error(CPD_ERR_INPUT, "--shard %s: expected K/N with 0 <= K < N", a->shard);
        a->shard_k = k, a->shard_n = n;
    }
    if (a->settle && !(st = cpd_cli_double("--settle", a->settle, &a->settle_s)).code && !(a->settle_s > 0.0))
        st = cpd_error(CPD_ERR_INPUT, "--settle %s: must be > 0 s", a->settle);
    if (!st.code && a->window && !(st = cpd_cli_double("--window", a->window, &ms->window_s)).code &&
        !(ms->window_s > 0.0))
        st = cpd_error(CPD_ERR_INPUT, "--window %s: must be > 0 s", a->window);
    return st;
}

static cpd_status parse_args(int argc, char **argv, map_args *a, cpd_cli *cli, cpd_map_settings *ms)
{
    char *nargv[1024];
    int nargc;
    if (argc > 1024)
        return cpd_error(CPD_ERR_INPUT, "too many arguments");
    cpd_status st = take_vary(argc, argv, a, &nargc, nargv);
    if (st.code)
        return st;
    const cpd_opt opts[] = {
        { "--out", CPD_OPT_STRING, NULL, &a->out },       { "--plot", CPD_OPT_STRING, NULL, &a->plot },
        { "--jobs", CPD_OPT_STRING, NULL, &a->jobs },     { "--shard", CPD_OPT_STRING, NULL, &a->shard },
        { "--settle", CPD_OPT_STRING, NULL, &a->settle }, { "--window", CPD_OPT_STRING, NULL, &a->window },
        { "--merge", CPD_OPT_STRING, NULL, &a->merge },   { "--quiet", CPD_OPT_FLAG, &a->quiet, NULL },
    };
    if ((st = cpd_cli_parse(nargc, nargv, opts, 8, cli)).code || cli->help)
        return st;
    if ((st = parse_numbers(a, ms)).code)
        return st;
    if (a->merge) {
        if (a->nvary || a->out || a->jobs || a->shard || a->settle || a->window || cli->nsets ||
            cli->scenario_path)
            return cpd_error(CPD_ERR_INPUT,
                             "--merge DIR takes only --plot (the grid is read from the shards)");
        return cpd_ok();
    }
    if (a->nvary == 0)
        return cpd_error(CPD_ERR_INPUT, "map: at least one --vary KEY=SPEC (see 'curiepend map --help')");
    if (!a->out)
        return cpd_error(CPD_ERR_INPUT, "map: --out DIR is required");
    if (a->plot && a->nvary > 2)
        return cpd_error(CPD_ERR_INPUT, "--plot: %d varied keys (a figure shows one or two)", a->nvary);
    if (a->plot && a->shard)
        return cpd_error(CPD_ERR_INPUT,
                         "--plot with --shard: plot the merged map (curiepend map --merge DIR --plot FILE)");
    return cpd_ok();
}

/* every point's scenario and model, before the first byte is written: a value outside
 * its key's range stops the map; values that do not fit together make that point
 * invalid (it is reported, not run) unless every point is */
static cpd_status check_points(const cpd_map_grid *g, const cpd_scenario *base, const map_args *a)
{
    long valid = 0, mine = 0;
    cpd_status first = cpd_ok();
    for (long p = 0; p < g->npoints; p++) {
        if (a->shard_n > 0 && p % a->shard_n != a->shard_k)
            continue;
        mine++;
        cpd_scenario sc;
        int inconsistent;
        cpd_status st = cpd_map_grid_scenario(g, base, p, &sc, &inconsistent);
        if (st.code && !inconsistent)
            return st;
        if (!st.code) {
            cpd_model m;
            st = cpd_model_create(&sc, &m);
            cpd_model_destroy(&m);
            if (st.code && st.code != CPD_ERR_INPUT)
                return st;
            if (st.code)
                st = cpd_error(st.code, "map point %ld: %s", p, st.msg);
        }
        valid += !st.code;
        if (st.code && !first.code)
            first = st;
    }
    if (mine > 0 && valid == 0)
        return cpd_error(CPD_ERR_INPUT, "no point of the map is valid; the first: %s", first.msg);
    return cpd_ok();
}

static cpd_status build_grid(const map_args *a, const cpd_cli *cli, cpd_map_settings *ms, cpd_scenario *base,
                             cpd_map_grid *g)
{
    cpd_status st = cpd_cli_scenario(cli, base);
    for (int i = 0; !st.code && i < a->nvary; i++)
        st = cpd_map_grid_add(g, a->vary[i]);
    if (st.code)
        return st;
    if (!isnan(a->settle_s)) {
        for (int i = 0; i < g->naxes; i++)
            if (strcmp(g->axis[i].key, "time.t_end_s") == 0)
                return cpd_error(CPD_ERR_INPUT, "--settle sets time.t_end_s: it cannot also be varied");
        const double w = isnan(ms->window_s) ? fmax(a->settle_s / 3.0, 2.0) : ms->window_s;
        char set[128];
        snprintf(set, sizeof set, "time.t_end_s=%.17g", a->settle_s + w);
        if ((st = cpd_scenario_set(base, set, "--settle")).code || (st = cpd_scenario_validate(base)).code)
            return st;
    }
    if (a->plot && (st = map_plot_check(g)).code)
        return st;
    return check_points(g, base, a);
}

static void shard_dir(const map_args *a, char *buf, size_t n)
{
    if (a->shard_n > 0)
        snprintf(buf, n, "%s/shard-%d-of-%d", a->out, a->shard_k, a->shard_n);
    else
        snprintf(buf, n, "%s", a->out);
}

/* the points of this run (its shard) that have no stored file yet */
static cpd_status missing_points(const cpd_map_grid *g, const map_args *a, const char *dir, long **todo,
                                 long *n, long *have)
{
    *todo = malloc(sizeof(long) * (size_t)g->npoints);
    if (!*todo)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory");
    *n = 0, *have = 0;
    char row[MAP_ROW_MAX];
    for (long p = 0; p < g->npoints; p++) {
        if (a->shard_n > 0 && p % a->shard_n != a->shard_k)
            continue;
        double w;
        if (map_load_point(dir, p, row, sizeof row, &w))
            (*have)++;
        else
            (*todo)[(*n)++] = p;
    }
    return cpd_ok();
}

/* map.csv, map_wall.csv and the figure from a folder holding every point */
static cpd_status assemble(const char *out, const cpd_map_grid *g, const char *const *src, const char *plot)
{
    map_figures fig = { 0 };
    cpd_status st = plot ? map_figures_alloc(g->npoints, &fig) : cpd_ok();
    if (!st.code)
        st = map_write_csv(out, g, src, plot ? &fig : NULL);
    if (!st.code && plot)
        st = map_plot_write(plot, g, &fig);
    map_figures_free(&fig);
    return st;
}

static cpd_status finish_map(const map_args *a, const cpd_map_grid *g, const char *dir)
{
    if (a->shard_n > 0)
        return cpd_ok();
    const char **src = malloc(sizeof(char *) * (size_t)g->npoints);
    if (!src)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory");
    for (long p = 0; p < g->npoints; p++)
        src[p] = dir;
    cpd_status st = assemble(a->out, g, src, a->plot);
    free(src);
    return st;
}

typedef struct map_run {
    map_args a;
    cpd_cli cli;
    cpd_map_settings ms;
    cpd_scenario base;
    cpd_map_grid g;
    char dir[4096];
    long *todo, ntodo, have;
    map_tally tally;
    double t0;
    int rank, size; /* MPI: this rank and the world's size; 0 and 1 without MPI */
} map_run;

static cpd_status prepare(map_run *r)
{
    char *ini = NULL;
    cpd_status st = map_ini_text(&r->g, &r->base, &r->ms, r->a.settle_s, r->a.shard_k, r->a.shard_n, &ini);
    shard_dir(&r->a, r->dir, sizeof r->dir);
    if (!st.code)
        st = map_store_open(r->dir, ini);
    free(ini);
    if (!st.code)
        st = missing_points(&r->g, &r->a, r->dir, &r->todo, &r->ntodo, &r->have);
    return st;
}

static cpd_status execute(map_run *r)
{
    const map_job job = { &r->g, &r->base, &r->ms, r->dir, r->todo, r->ntodo, r->a.quiet, &stop_flag };
    if (r->size > 1)
        return map_mpi_run(&job, r->rank, r->size, &r->tally);
    if (r->a.njobs > 1)
        return map_exec_fork(&job, r->a.njobs, &r->tally);
    return map_exec_serial(&job, &r->tally);
}

static int report(const map_run *r, cpd_status st)
{
    if (st.code)
        return cpd_cli_fail("map", st);
    const long stored = r->have + r->tally.done;
    const long mine =
        r->a.shard_n > 0 ? (r->g.npoints - r->a.shard_k + r->a.shard_n - 1) / r->a.shard_n : r->g.npoints;
    if (stop_flag || stored < mine) {
        fprintf(stderr,
                "curiepend map: interrupted: %ld of %ld points stored in %s/points; rerun the same command "
                "to compute the rest\n",
                stored, mine, r->dir);
        return 130;
    }
    if (r->tally.failed)
        fprintf(stderr,
                "curiepend map: %ld point(s) failed (outcome 'failed', the reason in the error column)\n",
                r->tally.failed);
    if (!r->a.quiet) {
        if (r->a.shard_n > 0)
            fprintf(stderr,
                    "curiepend map: shard %d/%d: %ld points (%ld computed now) in %.2f s -> %s/; then "
                    "'curiepend map --merge %s'\n",
                    r->a.shard_k, r->a.shard_n, mine, r->tally.done, cpd_wall_s() - r->t0, r->dir, r->a.out);
        else
            fprintf(stderr, "curiepend map: %ld points (%ld computed now) in %.2f s -> %s/map.csv\n", mine,
                    r->tally.done, cpd_wall_s() - r->t0, r->a.out);
    }
    return 0;
}

static int run_map(map_run *r)
{
    cpd_status st = build_grid(&r->a, &r->cli, &r->ms, &r->base, &r->g);
    /* rank 0 alone touches the folder; the others wait for its verdict */
    if (!st.code && r->rank == 0)
        st = prepare(r);
    st = map_mpi_share_status(st, r->size);
    if (st.code)
        return r->rank == 0 ? cpd_cli_fail("map", st) : st.code;
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    st = execute(r);
    if (r->rank != 0)
        return st.code;
    if (!st.code && !stop_flag && r->have + r->tally.done == r->ntodo + r->have)
        st = finish_map(&r->a, &r->g, r->dir);
    return report(r, st);
}

/* ---- --merge ---- */

static cpd_status read_text(const char *path, char **text)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return cpd_error(CPD_ERR_INPUT, "%s: cannot read", path);
    size_t len = 0;
    FILE *m = open_memstream(text, &len);
    char buf[8192];
    size_t k;
    while (m && (k = fread(buf, 1, sizeof buf, f)) > 0)
        fwrite(buf, 1, k, m);
    fclose(f);
    if (!m || fclose(m) != 0)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory");
    return cpd_ok();
}

/* the map.ini text without its [shard] section */
static void strip_shard(char *text)
{
    char *s = strstr(text, "\n[shard]\n");
    if (!s)
        return;
    char *e = strstr(s + 9, "\n;");
    if (!e)
        e = strstr(s + 9, "\n[");
    if (e)
        memmove(s, e, strlen(e) + 1);
    else
        s[1] = '\0';
}

static cpd_status grid_from_ini(const char *text, const char *path, cpd_map_grid *g)
{
    long points = -1;
    const char *p = text;
    cpd_status st = cpd_ok();
    while (!st.code && p && *p) {
        const char *nl = strchr(p, '\n');
        char line[1024];
        snprintf(line, sizeof line, "%.*s", (int)(nl ? nl - p : (long)strlen(p)), p);
        if (strncmp(line, "vary = ", 7) == 0)
            st = cpd_map_grid_add(g, line + 7);
        else if (strncmp(line, "points = ", 9) == 0)
            points = strtol(line + 9, NULL, 10);
        if (strcmp(line, "[classify]") == 0)
            break;
        p = nl ? nl + 1 : NULL;
    }
    if (!st.code && (g->naxes == 0 || points != g->npoints))
        st = cpd_error(CPD_ERR_INPUT, "%s: not a curiepend map.ini (no grid, or %ld points against %ld)",
                       path, points, g->npoints);
    return st;
}

typedef struct shard_set {
    int n;      /* N of every shard */
    char **dir; /* dir[k] for k in 0..N-1 */
    char *ini;  /* the shards' common map.ini, [shard] removed */
} shard_set;

static cpd_status add_shard(const char *root, int k, int n, shard_set *s)
{
    if (s->n == 0) {
        s->n = n;
        s->dir = calloc((size_t)n, sizeof(char *));
        if (!s->dir)
            return cpd_error(CPD_ERR_RUNTIME, "out of memory");
    } else if (n != s->n) {
        return cpd_error(CPD_ERR_INPUT, "%s: shards of %d and of %d: one map is split one way", root, s->n,
                         n);
    }
    char path[4200], *text = NULL;
    s->dir[k] = malloc(4200);
    if (!s->dir[k])
        return cpd_error(CPD_ERR_RUNTIME, "out of memory");
    snprintf(s->dir[k], 4200, "%s/shard-%d-of-%d", root, k, n);
    snprintf(path, sizeof path, "%s/map.ini", s->dir[k]);
    cpd_status st = read_text(path, &text);
    if (st.code)
        return st;
    strip_shard(text);
    if (!s->ini) {
        s->ini = text;
        return cpd_ok();
    }
    const int same = strcmp(s->ini, text) == 0;
    free(text);
    return same ? cpd_ok()
                : cpd_error(CPD_ERR_INPUT, "%s/map.ini: another map than the other shards'", s->dir[k]);
}

static cpd_status find_shards(const char *root, shard_set *s)
{
    DIR *d = opendir(root);
    if (!d)
        return cpd_error(CPD_ERR_INPUT, "--merge %s: cannot open the folder", root);
    struct dirent *e;
    cpd_status st = cpd_ok();
    while (!st.code && (e = readdir(d))) {
        int k, n, used = 0;
        if (sscanf(e->d_name, "shard-%d-of-%d%n", &k, &n, &used) == 2 && !e->d_name[used] && n > 0 &&
            k >= 0 && k < n && n <= CPD_MAP_MAX_POINTS)
            st = add_shard(root, k, n, s);
    }
    closedir(d);
    if (!st.code && s->n == 0)
        st = cpd_error(CPD_ERR_INPUT, "--merge %s: no shard-K-of-N folders in it", root);
    for (int k = 0; !st.code && k < s->n; k++)
        if (!s->dir[k])
            st = cpd_error(CPD_ERR_INPUT, "--merge %s: shard-%d-of-%d is missing", root, k, s->n);
    return st;
}

/* every point in exactly one shard (its own) */
static cpd_status locate_points(const cpd_map_grid *g, const shard_set *s, const char **src)
{
    char path[4200];
    long missing = 0, first_missing = -1;
    for (long p = 0; p < g->npoints; p++) {
        src[p] = NULL;
        for (int k = 0; k < s->n; k++) {
            map_point_path(s->dir[k], p, path, sizeof path);
            FILE *f = fopen(path, "rb");
            if (!f)
                continue;
            fclose(f);
            if (p % s->n != k || src[p])
                return cpd_error(CPD_ERR_INPUT,
                                 "point %ld: stored in %s, but it belongs to shard %ld only once", p,
                                 s->dir[k], p % s->n);
            src[p] = s->dir[k];
        }
        if (!src[p] && missing++ == 0)
            first_missing = p;
    }
    if (missing)
        return cpd_error(CPD_ERR_INPUT,
                         "%ld point(s) missing, the first %ld (in shard-%ld-of-%d): rerun that shard",
                         missing, first_missing, first_missing % s->n, s->n);
    return cpd_ok();
}

static cpd_status write_ini(const char *root, const char *text)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/map.ini", root);
    cpdio_afile a;
    cpd_status st = cpdio_afile_open(&a, path);
    if (st.code)
        return st;
    fputs(text, a.f);
    return cpdio_afile_commit(&a);
}

static int run_merge(const map_args *a)
{
    shard_set s = { 0 };
    cpd_map_grid g = { 0 };
    const char **src = NULL;
    cpd_status st = find_shards(a->merge, &s);
    if (!st.code)
        st = grid_from_ini(s.ini, a->merge, &g);
    if (!st.code && a->plot)
        st = map_plot_check(&g);
    if (!st.code && !(src = malloc(sizeof(char *) * (size_t)g.npoints)))
        st = cpd_error(CPD_ERR_RUNTIME, "out of memory");
    if (!st.code)
        st = locate_points(&g, &s, src);
    if (!st.code)
        st = write_ini(a->merge, s.ini);
    if (!st.code)
        st = assemble(a->merge, &g, src, a->plot);
    if (!st.code)
        fprintf(stderr, "curiepend map: merged %d shards, %ld points -> %s/map.csv\n", s.n, g.npoints,
                a->merge);
    free(src);
    for (int k = 0; k < s.n; k++)
        free(s.dir[k]);
    free(s.dir);
    free(s.ini);
    cpd_map_grid_destroy(&g);
    return st.code ? cpd_cli_fail("map", st) : 0;
}

int cpd_cmd_map(int argc, char **argv)
{
    map_run *r = calloc(1, sizeof *r);
    if (!r)
        return cpd_cli_fail("map", cpd_error(CPD_ERR_RUNTIME, "out of memory"));
    cpd_map_settings_defaults(&r->ms);
    r->t0 = cpd_wall_s();
    r->size = 1;
    map_mpi_init(&argc, &argv, &r->rank, &r->size);
    cpd_status st = parse_args(argc, argv, &r->a, &r->cli, &r->ms);
    int rc;
    if (st.code)
        rc = r->rank == 0 ? cpd_cli_fail("map", st) : st.code;
    else if (r->cli.help)
        rc = (r->rank == 0 ? (map_usage(), 0) : 0);
    else if (r->a.merge)
        rc = r->rank == 0 ? run_merge(&r->a) : 0;
    else if (r->size > 1 && r->a.njobs > 1)
        rc = r->rank == 0 ? cpd_cli_fail("map", cpd_error(CPD_ERR_INPUT,
                                                          "--jobs under mpirun: the ranks are the workers"))
                          : 2;
    else
        rc = run_map(r);
    map_mpi_finalize(r->size);
    free(r->todo);
    cpd_map_grid_destroy(&r->g);
    free(r);
    return rc;
}
