/* `curiepend diff A.png B.png`: decoded-pixel comparison of two PNG files
 * (curiepend/image_diff.h), printed as one summary line; exit 0 match, 1 differ,
 * 2 error. */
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

static void diff_usage(FILE *f)
{
    fprintf(f,
            "usage: curiepend diff A.png B.png [options]\n"
            "Compare the decoded pixels (RGBA8) of two PNG files, not their bytes.\n"
            "A pixel differs when any channel differs by more than the tolerance.\n"
            "Prints: differing_pixels=N (P%%) max_channel_diff=D psnr_db=X (\"inf\" when identical;\n"
            "PSNR over the R, G, B, A channels with MAX=255).\n"
            "\n"
            "options:\n"
            "  --out DIFF.png      write a diff image: matching pixels as dimmed gray of A,\n"
            "                      differing pixels bright red, brighter for larger differences\n"
            "                      (may not name an input)\n"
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
            "  --help              this text\n"
            "\n"
            "exit status: 0 match, 1 differ, 2 error (unreadable file, not a PNG, sizes differ,\n"
            "bad option)\n",
            CPDIO_PNG_MAX_PIXELS_DEFAULT, CPDIO_PNG_MAX_SIDE_PX, CPDIO_PNG_MAX_SIDE_PX);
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
    const char *a, *b, *out;
    cpdio_diff_opts opts;
    long long max_pixels;
} diff_args;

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
            fprintf(stderr, "curiepend diff: unexpected argument '%s' (want two PNG files)\n", argv[i]);
            return 2;
        }
    }
    if (npos != 2) {
        fprintf(stderr, "curiepend diff: want two PNG files (see curiepend diff --help)\n");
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

int cpd_cmd_diff(int argc, char **argv)
{
    diff_args da = { 0 };
    int rc = parse_diff_args(argc, argv, &da);
    if (rc)
        return rc == 1 ? 0 : 2;
    return diff_pair(&da);
}
