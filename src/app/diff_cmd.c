/* `curiepend diff`: two PNG files (decoded pixels, curiepend/image_diff.h, one summary
 * line) or two run folders (diff_folder.h: every file paired by relative path, reports
 * in diff_report.h, contact sheet in diff_sheet.h); exit 0 same, 1 differ, 2 error. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "commands.h"
#include "curiepend/image_diff.h"
#include "curiepend/png_read.h"
#include "curiepend/png_write.h"
#include "curiepend/text_ft.h"
#include "curiepend/tolerance.h"
#include "diff_folder.h"
#include "diff_report.h"
#include "diff_sheet.h"

static void diff_usage(FILE *f)
{
    fprintf(f,
            "usage: curiepend diff A.png B.png [options]\n"
            "       curiepend diff BASELINE_DIR CANDIDATE_DIR [options]\n"
            "       curiepend diff --baseline DIR [--baseline DIR2 ...] CANDIDATE_DIR [options]\n"
            "\n"
            "Two PNG files: compare the decoded pixels (RGBA8), not the bytes. A pixel differs\n"
            "when any channel differs by more than the tolerance. Prints: differing_pixels=N (P%%)\n"
            "max_channel_diff=D psnr_db=X (\"inf\" when identical; PSNR over the R, G, B, A\n"
            "channels with MAX=255).\n"
            "\n"
            "Two folders (e.g. run outputs): files are paired by relative path (hidden names\n"
            "such as .curiepend.lock are skipped) and compared by kind, in parallel:\n"
            "  *.png          decoded pixels, with the image options below\n"
            "  *.csv          column by column (trace.csv): |a-b| <= atol + rtol*max(|a|,|b|);\n"
            "                 reports the first row outside and the worst difference per column;\n"
            "                 a changed header or row count is a difference\n"
            "  scenario.ini   key by key after parsing (comments and order do not matter)\n"
            "  run_info.ini   only `complete` (run ids, wall time, ... differ between runs)\n"
            "  *.h5           (run.h5) dataset by dataset: the fields (T_K, M_A_m, theta_rad, ...)\n"
            "                 and the grid value by value with the same tolerances (a --tol rule\n"
            "                 names the dataset, T_K, or its path, snapshots/T_K), reporting the\n"
            "                 first and the worst (snapshot, node) per dataset; the scenario text\n"
            "                 and every attribute exactly (the writing program's version is shown,\n"
            "                 not compared); the archived trace as CSV; a different shape or a\n"
            "                 dataset on one side only is a difference\n"
            "  anything else  bytes\n"
            "A file on one side only is a difference. Prints one line per differing file (name,\n"
            "kind, metric), then: N files compared, N differ, N missing. With --baseline given\n"
            "more than once, a file passes when it matches any baseline (alternates per Mesa\n"
            "version or platform, as VTK's _1, _2 images).\n"
            "\n"
            "image options:\n"
            "  --tolerance N       channel tolerance 0..255 (default 0: exact)\n"
            "  --max-fraction F    pass when at most this fraction 0..1 of pixels differ (default 0)\n"
            "  --tolerant          same as --tolerance 2 --max-fraction 0.0001: fail only when more\n"
            "                      than 0.01%% of pixels differ by more than 2/255. Use it to compare\n"
            "                      frames rendered by another Mesa version or driver, whose\n"
            "                      rasterization and rounding may differ slightly\n"
            "  --shift 1           forgive edges moved by up to 1 pixel (as VTK's image regression\n"
            "                      test): a pixel differs only when its value in either image is not\n"
            "                      found among the 3x3 neighbours in the other (default 0)\n"
            "  --max-pixels N      refuse images of more than N pixels, checked from the PNG header\n"
            "                      before decoding (default %lld = %dx%d, the renderer's largest frame)\n"
            "  --out DIFF.png      two files: write a diff image (matching pixels dimmed gray of A,\n"
            "                      differing pixels red, brighter for larger differences); may not\n"
            "                      name an input\n"
            "folder options:\n"
            "  --rtol R, --atol A  default tolerances of CSV columns and HDF5 datasets (default 0, 0:\n"
            "                      exact)\n"
            "  --tol NAME=R[:A]    tolerances of one column or dataset, e.g. --tol theta_deg=1e-9,\n"
            "                      --tol T_K=0:1e-9 (repeatable)\n"
            "  --out DIR           diff images of the differing frames (same relative paths) and a\n"
            "                      contact sheet DIR/index.png: baseline | candidate | diff of the\n"
            "                      %d worst frames, each labelled with its name and metric; DIR\n"
            "                      may not be inside an input folder\n"
            "  --font FILE         font of the contact sheet's labels (default " CPDIO_FONT_DEFAULT ")\n"
            "  --report FILE.json  every comparison with its numbers\n"
            "  --junit FILE.xml    JUnit XML, one test case per file (for CI test reports)\n"
            "  --exclude PATTERN   leave out files whose relative path or name matches (fnmatch:\n"
            "                      --exclude run.h5, --exclude '*.txt'; repeatable)\n"
            "  --threads N         files compared in parallel (default: one per CPU)\n"
            "  --verbose           also list the files that match\n"
            "  --help              this text\n"
            "\n"
            "exit status: 0 same, 1 differ (or files missing), 2 error (unreadable or corrupted\n"
            "file, not a PNG, two files of different sizes, bad option)\n",
            CPDIO_PNG_MAX_PIXELS_DEFAULT, CPDIO_PNG_MAX_SIDE_PX, CPDIO_PNG_MAX_SIDE_PX, CPD_DIFF_SHEET_ROWS);
}

/* the value of `--name V` or `--name=V`; advances *i past a separate value */
static const char *opt_value(int argc, char **argv, int *i, const char *name)
{
    size_t n = strlen(name);
    const char *arg = argv[*i];
    if (strncmp(arg, name, n) != 0)
        return NULL;
    if (arg[n] == '=')
        return arg + n + 1;
    if (arg[n] != '\0')
        return NULL;
    if (*i + 1 >= argc)
        return "";
    return argv[++*i];
}

typedef struct diff_args {
    const char *a, *b, *out, *report, *junit, *font;
    cpdio_diff_opts opts;
    long long max_pixels;
    const char *baselines[CPD_DIFF_MAX_BASELINES];
    const char *excludes[CPD_DIFF_MAX_EXCLUDES];
    int nbaselines, nexcludes, folder_opts, threads, verbose;
    cpdio_tolerances tol;
} diff_args;

/* a finite number >= 0; 0 with a message on error */
static int parse_nonneg(const char *opt, const char *v, double *out)
{
    char *end;
    errno = 0;
    double f = strtod(v, &end);
    if (!*v || *end || errno || !isfinite(f) || f < 0) {
        fprintf(stderr, "curiepend diff: %s '%s': want a finite number >= 0\n", opt, v);
        return 0;
    }
    *out = f;
    return 1;
}

/* an integer lo..hi; 0 with a message on error */
static int parse_int(const char *opt, const char *v, long long lo, long long hi, long long *out)
{
    char *end;
    errno = 0;
    long long t = strtoll(v, &end, 10);
    if (!*v || *end || errno || t < lo || t > hi) {
        fprintf(stderr, "curiepend diff: %s '%s': want an integer %lld..%lld\n", opt, v, lo, hi);
        return 0;
    }
    *out = t;
    return 1;
}

/* one option at argv[*i]; returns 0 ok, 1 help printed, 2 error printed, -1 not an option */
static int parse_option(int argc, char **argv, int *i, diff_args *da)
{
    const char *arg = argv[*i], *v;
    long long t;
    if (strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0) {
        diff_usage(stdout);
        return 1;
    } else if (strcmp(arg, "--tolerant") == 0) {
        da->opts.channel_tol = CPDIO_DIFF_TOLERANT_CHANNEL;
        da->opts.max_frac = CPDIO_DIFF_TOLERANT_FRACTION;
    } else if ((v = opt_value(argc, argv, i, "--out"))) {
        if (!*v) {
            fprintf(stderr, "curiepend diff: --out needs a file name\n");
            return 2;
        }
        da->out = v;
    } else if ((v = opt_value(argc, argv, i, "--tolerance"))) {
        if (!parse_int("--tolerance", v, 0, 255, &t))
            return 2;
        da->opts.channel_tol = (int)t;
    } else if ((v = opt_value(argc, argv, i, "--shift"))) {
        if (!parse_int("--shift", v, 0, 1, &t))
            return 2;
        da->opts.shift_px = (int)t;
    } else if ((v = opt_value(argc, argv, i, "--max-pixels"))) {
        if (!parse_int("--max-pixels", v, 1, (long long)1 << 40, &t))
            return 2;
        da->max_pixels = t;
    } else if ((v = opt_value(argc, argv, i, "--baseline"))) {
        if (!*v || da->nbaselines == CPD_DIFF_MAX_BASELINES) {
            fprintf(stderr, "curiepend diff: --baseline needs a folder (at most %d)\n",
                    CPD_DIFF_MAX_BASELINES);
            return 2;
        }
        da->baselines[da->nbaselines++] = v;
    } else if ((v = opt_value(argc, argv, i, "--report")) || (v = opt_value(argc, argv, i, "--junit"))) {
        if (!*v) {
            fprintf(stderr, "curiepend diff: %s needs a file name\n", arg);
            return 2;
        }
        *(strncmp(arg, "--report", 8) == 0 ? &da->report : &da->junit) = v;
        da->folder_opts = 1;
    } else if ((v = opt_value(argc, argv, i, "--rtol"))) {
        if (!parse_nonneg("--rtol", v, &da->tol.rtol))
            return 2;
        da->folder_opts = 1;
    } else if ((v = opt_value(argc, argv, i, "--atol"))) {
        if (!parse_nonneg("--atol", v, &da->tol.atol))
            return 2;
        da->folder_opts = 1;
    } else if ((v = opt_value(argc, argv, i, "--tol"))) {
        cpd_status st = cpdio_tol_add_rule(&da->tol, v);
        if (st.code) {
            fprintf(stderr, "curiepend diff: --tol: %s\n", st.msg);
            return 2;
        }
        da->folder_opts = 1;
    } else if ((v = opt_value(argc, argv, i, "--exclude"))) {
        if (!*v || da->nexcludes == CPD_DIFF_MAX_EXCLUDES) {
            fprintf(stderr, "curiepend diff: --exclude needs a pattern (at most %d)\n",
                    CPD_DIFF_MAX_EXCLUDES);
            return 2;
        }
        da->excludes[da->nexcludes++] = v;
        da->folder_opts = 1;
    } else if ((v = opt_value(argc, argv, i, "--font"))) {
        if (!*v) {
            fprintf(stderr, "curiepend diff: --font needs a file name\n");
            return 2;
        }
        da->font = v;
    } else if ((v = opt_value(argc, argv, i, "--threads"))) {
        if (!parse_int("--threads", v, 1, 64, &t))
            return 2;
        da->threads = (int)t;
    } else if (strcmp(arg, "--verbose") == 0) {
        da->verbose = 1;
    } else if ((v = opt_value(argc, argv, i, "--max-fraction"))) {
        char *end;
        errno = 0;
        double f = strtod(v, &end);
        if (!*v || *end || errno || !(f >= 0.0 && f <= 1.0)) {
            fprintf(stderr, "curiepend diff: --max-fraction '%s': want a number 0..1\n", v);
            return 2;
        }
        da->opts.max_frac = f;
    } else if (arg[0] == '-' && arg[1] != '\0') {
        fprintf(stderr, "curiepend diff: unknown option '%s' (see curiepend diff --help)\n", arg);
        return 2;
    } else {
        return -1;
    }
    return 0;
}

/* returns 0 ok, 1 help printed, 2 error printed */
static int parse_diff_args(int argc, char **argv, diff_args *da)
{
    int npos = 0;
    for (int i = 1; i < argc; i++) {
        int rc = parse_option(argc, argv, &i, da);
        if (rc >= 0) {
            if (rc)
                return rc;
        } else if (npos < 2) {
            if (npos++ == 0)
                da->a = argv[i];
            else
                da->b = argv[i];
        } else {
            fprintf(stderr, "curiepend diff: unexpected argument '%s' (want two files or folders)\n",
                    argv[i]);
            return 2;
        }
    }
    if (da->nbaselines ? npos != 1 : npos != 2) {
        fprintf(stderr, "curiepend diff: want two PNG files, two folders, or --baseline DIR and one "
                        "folder (see curiepend diff --help)\n");
        return 2;
    }
    return 0;
}

/* 1 when path names the same file as `other` (same device and inode: hard links,
 * symbolic links and "./a" vs "a" included) */
static int same_file(const char *path, const char *other)
{
    struct stat s1, s2;
    return stat(path, &s1) == 0 && stat(other, &s2) == 0 && s1.st_dev == s2.st_dev && s1.st_ino == s2.st_ino;
}

/* compare the loaded images, print the summary line, write --out; exit status */
static int diff_images(const diff_args *da, const uint8_t *a, const uint8_t *b, int w, int h)
{
    uint8_t *img = NULL;
    if (da->out && !(img = malloc((size_t)w * (size_t)h * 4))) {
        fprintf(stderr, "curiepend diff: out of memory\n");
        return 2;
    }
    cpdio_diff_result r;
    cpd_status st = cpdio_diff(a, b, w, h, &da->opts, &r, img);
    if (st.code == CPD_OK && img)
        st = cpdio_png_write(da->out, img, w, h, NULL);
    free(img);
    if (st.code) {
        fprintf(stderr, "curiepend diff: %s\n", st.msg);
        return 2;
    }
    char psnr[32];
    if (isinf(r.psnr_db))
        snprintf(psnr, sizeof psnr, "inf");
    else
        snprintf(psnr, sizeof psnr, "%.2f", r.psnr_db);
    printf("differing_pixels=%ld (%.4f%%) max_channel_diff=%d psnr_db=%s result=%s\n", r.differing,
           100.0 * (double)r.differing / (double)r.total, r.max_channel_diff, psnr,
           r.match ? "match" : "differ");
    return r.match ? 0 : 1;
}

static int diff_pair(const diff_args *da)
{
    if (da->out && (same_file(da->out, da->a) || same_file(da->out, da->b))) {
        fprintf(stderr, "curiepend diff: --out '%s' names an input file; choose another name\n", da->out);
        return 2;
    }
    uint8_t *a = NULL, *b = NULL;
    size_t ca = 0, cb = 0;
    int wa, ha, wb, hb, rc;
    cpd_status st = cpdio_png_read_into(da->a, da->max_pixels, &a, &ca, &wa, &ha);
    if (st.code == CPD_OK)
        st = cpdio_png_read_into(da->b, da->max_pixels, &b, &cb, &wb, &hb);
    if (st.code) {
        fprintf(stderr, "curiepend diff: %s\n", st.msg);
        if (strstr(st.msg, "pixel limit"))
            fprintf(stderr, "curiepend diff: --max-pixels N raises the limit\n");
        rc = 2;
    } else if (wa != wb || ha != hb) {
        fprintf(stderr, "curiepend diff: sizes differ: '%s' is %dx%d, '%s' is %dx%d\n", da->a, wa, ha, da->b,
                wb, hb);
        rc = 2;
    } else {
        rc = diff_images(da, a, b, wa, ha);
    }
    free(a);
    free(b);
    return rc;
}

static int is_dir(const char *p)
{
    struct stat sb;
    return stat(p, &sb) == 0 && S_ISDIR(sb.st_mode);
}

/* path made absolute through its nearest existing ancestor (the rest need not exist) */
static int resolve(const char *path, char *out, size_t n)
{
    char head[4096], tail[4096] = "", t[8192];
    if (strlen(path) >= sizeof head)
        return 0;
    memcpy(head, path, strlen(path) + 1);
    for (;;) {
        char *r = realpath(head[0] ? head : ".", NULL);
        if (r) {
            int k = snprintf(out, n, "%s%s%s", r, tail[0] ? "/" : "", tail);
            free(r);
            return k > 0 && (size_t)k < n;
        }
        char *slash = strrchr(head, '/');
        snprintf(t, sizeof t, "%s%s%s", slash ? slash + 1 : head, tail[0] ? "/" : "", tail);
        if (strlen(t) >= sizeof tail)
            return 0;
        memcpy(tail, t, strlen(t) + 1);
        if (!slash)
            head[0] = '\0';
        else if (slash == head)
            head[1] = '\0';
        else
            *slash = '\0';
    }
}

/* 1 when path is dir or lies inside it */
static int inside(const char *path, const char *dir)
{
    char rp[8192], rd[8192];
    if (!resolve(path, rp, sizeof rp) || !resolve(dir, rd, sizeof rd))
        return 0;
    size_t n = strlen(rd);
    return strncmp(rp, rd, n) == 0 && (rp[n] == '/' || rp[n] == '\0');
}

static int check_folders(const diff_args *da, cpd_diff_config *cfg)
{
    for (int k = 0; k <= cfg->nbaselines; k++) {
        const char *d = k < cfg->nbaselines ? cfg->baselines[k] : cfg->candidate;
        if (!is_dir(d)) {
            fprintf(stderr,
                    "curiepend diff: '%s' is not a folder but the other argument is a folder (Is a "
                    "directory): compare two folders or two PNG files\n",
                    d);
            return 2;
        }
        if (da->out && inside(da->out, d)) {
            fprintf(stderr, "curiepend diff: --out '%s' is inside the input folder '%s'; choose another\n",
                    da->out, d);
            return 2;
        }
    }
    return 0;
}

static int write_outputs(const diff_args *da, const cpd_diff_config *cfg, const cpd_diff_run *run)
{
    char sheet[4096];
    int rows = 0, idx[CPD_DIFF_SHEET_ROWS];
    cpd_status st = cpd_ok();
    if (da->out) {
        snprintf(sheet, sizeof sheet, "%s/index.png", da->out);
        st = cpd_diff_sheet_write(sheet, cfg, run, da->font, &rows, idx);
        if (st.code == CPD_OK && rows > 0) {
            printf("contact sheet: %s (baseline | candidate | diff:", sheet);
            for (int i = 0; i < rows; i++)
                printf(" %s", run->items[idx[i]].rel);
            printf(")\n");
        }
    }
    if (st.code == CPD_OK && da->report)
        st = cpd_diff_write_json(da->report, cfg, run, rows > 0 ? sheet : NULL);
    if (st.code == CPD_OK && da->junit)
        st = cpd_diff_write_junit(da->junit, cfg, run);
    if (st.code) {
        fprintf(stderr, "curiepend diff: %s\n", st.msg);
        return 2;
    }
    return 0;
}

static int diff_folders(const diff_args *da)
{
    cpd_diff_config cfg = { .image = da->opts,
                            .max_pixels = da->max_pixels,
                            .tol = da->tol,
                            .threads = da->threads,
                            .out_dir = da->out,
                            .nexcludes = da->nexcludes };
    memcpy(cfg.excludes, da->excludes, sizeof cfg.excludes);
    if (da->nbaselines) {
        memcpy(cfg.baselines, da->baselines, sizeof cfg.baselines);
        cfg.nbaselines = da->nbaselines;
        cfg.candidate = da->a;
    } else {
        cfg.baselines[0] = da->a;
        cfg.nbaselines = 1;
        cfg.candidate = da->b;
    }
    int rc = check_folders(da, &cfg);
    if (rc)
        return rc;
    if (da->out) { /* the contact sheet's font, before any comparison or output */
        cpd_status fst = cpdio_text_check(da->font);
        if (fst.code) {
            fprintf(stderr, "curiepend diff: %s\n", fst.msg);
            return 2;
        }
    }
    cpd_diff_run run;
    cpd_status st = cpd_diff_folders(&cfg, &run);
    if (st.code) {
        fprintf(stderr, "curiepend diff: %s\n", st.msg);
        cpd_diff_run_free(&run);
        return 2;
    }
    cpd_diff_print(stdout, &cfg, &run, da->verbose);
    rc = run.nerrors ? 2 : (run.ndiffer || run.nmissing) ? 1 : 0;
    int orc = write_outputs(da, &cfg, &run);
    cpd_diff_run_free(&run);
    fflush(stdout);
    return orc ? orc : rc;
}

int cpd_cmd_diff(int argc, char **argv)
{
    diff_args da = { .font = CPDIO_FONT_DEFAULT };
    int rc = parse_diff_args(argc, argv, &da);
    if (rc)
        return rc == 1 ? 0 : 2;
    if (da.nbaselines || is_dir(da.a) || (da.b && is_dir(da.b)))
        return diff_folders(&da);
    if (da.folder_opts) {
        fprintf(stderr,
                "curiepend diff: --rtol/--atol/--tol/--report/--junit/--exclude apply to folders only\n");
        return 2;
    }
    return diff_pair(&da);
}
