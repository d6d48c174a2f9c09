/* PNG writer, reader, queue and diff (src/io/png_write.c, png_read.c, png_queue.c,
 * image_diff.c; the `curiepend diff` program, src/app/diff_cmd.c, run as a process).
 * Round trips must be exact; the same input must give the same bytes; every
 * failing write must leave no temporary and must not touch the destination. */
#include "check.h"
#include "curiepend/image_diff.h"
#include "curiepend/png_queue.h"
#include "curiepend/png_read.h"
#include "curiepend/png_write.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <png.h>
#include <signal.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

/* ---- helpers ---- */

static char tmpdir[512];

static const char *tpath(const char *name)
{
    /* a small ring of buffers, so a few paths can be alive at once */
    static char buf[8][1024];
    static int k = 0;
    k = (k + 1) % 8;
    snprintf(buf[k], sizeof buf[k], "%s/%s", tmpdir, name);
    return buf[k];
}

static void clean_tmpdir(void)
{
    DIR *d = opendir(tmpdir);
    if (!d)
        return;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        const char *p = tpath(e->d_name);
        if (unlink(p) != 0) {
            /* the one directory this test makes holds one file */
            char keep[1300];
            snprintf(keep, sizeof keep, "%s/keep", p);
            unlink(keep);
            rmdir(p);
        }
    }
    closedir(d);
}

/* entries of tmpdir whose name contains ".tmp." (left-over temporaries) */
static int count_temporaries(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return -1;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        n += strstr(e->d_name, ".tmp.") != NULL;
    closedir(d);
    return n;
}

static int exists(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0;
}

static uint8_t *slurp(const char *p, size_t *n)
{
    *n = 0;
    FILE *f = fopen(p, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    uint8_t *b = malloc(len > 0 ? (size_t)len : 1);
    if (b && fread(b, 1, (size_t)len, f) != (size_t)len) {
        free(b);
        b = NULL;
    }
    fclose(f);
    if (b)
        *n = (size_t)len;
    return b;
}

static int spit(const char *p, const void *data, size_t n)
{
    FILE *f = fopen(p, "wb");
    if (!f)
        return -1;
    size_t w = fwrite(data, 1, n, f);
    return (fclose(f) == 0 && w == n) ? 0 : -1;
}

static uint64_t rng_next(uint64_t *s)
{
    /* xorshift64*: deterministic test images */
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    return *s * 2685821657736338717ULL;
}

static uint8_t *random_rgba(int w, int h, uint64_t seed)
{
    uint8_t *p = malloc((size_t)w * h * 4);
    uint64_t s = seed * 0x9E3779B97F4A7C15ULL + 1;
    for (size_t i = 0; i < (size_t)w * h * 4; i++)
        p[i] = (uint8_t)(rng_next(&s) >> 56);
    return p;
}

/* smooth gradients plus a disc: compresses well, filters matter */
static uint8_t *smooth_rgba(int w, int h)
{
    uint8_t *p = malloc((size_t)w * h * 4);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            uint8_t *q = p + 4 * ((size_t)y * w + x);
            double dx = x - 0.5 * w, dy = y - 0.5 * h;
            int in = dx * dx + dy * dy < 0.1 * w * h;
            q[0] = (uint8_t)(255 * x / (w > 1 ? w - 1 : 1));
            q[1] = (uint8_t)(255 * y / (h > 1 ? h - 1 : 1));
            q[2] = in ? 200 : 40;
            q[3] = 255;
        }
    return p;
}

static int contains(const uint8_t *b, size_t n, const char *s)
{
    size_t m = strlen(s);
    for (size_t i = 0; i + m <= n; i++)
        if (memcmp(b + i, s, m) == 0)
            return 1;
    return 0;
}

/* ---- 1. round trip ---- */

static void test_roundtrip(void)
{
    const int sizes[][2] = { { 1, 1 }, { 17, 5 }, { 64, 48 }, { 3, 200 } };
    const int levels[] = { 0, 1, 6, 9, -1 };
    long mismatched = 0, files = 0;
    for (size_t si = 0; si < sizeof sizes / sizeof sizes[0]; si++)
        for (size_t li = 0; li < sizeof levels / sizeof levels[0]; li++)
            for (int f = 0; f <= 4; f++)
                for (int kind = 0; kind < 2; kind++) {
                    int w = sizes[si][0], h = sizes[si][1];
                    uint8_t *img = kind ? smooth_rgba(w, h) : random_rgba(w, h, si * 100 + li * 10 + f);
                    cpdio_png_opts o = { .level = levels[li], .filter = f };
                    const char *p = tpath("rt.png");
                    cpd_status st = cpdio_png_write(p, img, w, h, &o);
                    CHECK(st.code == CPD_OK, "write %dx%d level %d filter %d: %s", w, h, o.level, f, st.msg);
                    uint8_t *back = NULL;
                    int bw = 0, bh = 0;
                    st = cpdio_png_read(p, &back, &bw, &bh);
                    CHECK(st.code == CPD_OK, "read: %s", st.msg);
                    CHECK(bw == w && bh == h, "size %dx%d, want %dx%d", bw, bh, w, h);
                    if (back && bw == w && bh == h)
                        mismatched += memcmp(back, img, (size_t)w * h * 4) != 0;
                    files++;
                    free(back);
                    free(img);
                }
    CHECK(mismatched == 0, "%ld of %ld round trips not exact", mismatched, files);
    printf("round trip: %ld files (4 sizes x 5 levels x 5 filters x random/smooth), %ld inexact\n", files,
           mismatched);

    /* an opaque image is stored as RGB, one with any alpha below 255 as RGBA (IHDR colour
     * type, byte 25); both decode to the same RGBA (the round trips above) */
    {
        uint8_t *op = smooth_rgba(30, 20), *tr = smooth_rgba(30, 20);
        tr[4 * 37 + 3] = 254;
        size_t n1 = 0, n2 = 0;
        CHECK(cpdio_png_write(tpath("opaque.png"), op, 30, 20, NULL).code == CPD_OK, "write opaque");
        CHECK(cpdio_png_write(tpath("translucent.png"), tr, 30, 20, NULL).code == CPD_OK,
              "write translucent");
        uint8_t *a1 = slurp(tpath("opaque.png"), &n1), *a2 = slurp(tpath("translucent.png"), &n2);
        CHECK(a1 && n1 > 25 && a1[25] == 2, "opaque image: colour type %d, want 2 (RGB)",
              a1 && n1 > 25 ? a1[25] : -1);
        CHECK(a2 && n2 > 25 && a2[25] == 6, "translucent image: colour type %d, want 6 (RGBA)",
              a2 && n2 > 25 ? a2[25] : -1);
        uint8_t *back = NULL;
        int bw = 0, bh = 0;
        CHECK(cpdio_png_read(tpath("translucent.png"), &back, &bw, &bh).code == CPD_OK && bw == 30 &&
                  bh == 20 && memcmp(back, tr, 30 * 20 * 4) == 0,
              "translucent round trip");
        free(back), free(a1), free(a2), free(op), free(tr);
    }

    /* NULL options = level 1, UP: same bytes as spelled out */
    uint8_t *img = smooth_rgba(50, 40);
    cpdio_png_opts def = { .level = 1, .filter = 1 };
    CHECK(cpdio_png_write(tpath("def_null.png"), img, 50, 40, NULL).code == CPD_OK, "write NULL opts");
    CHECK(cpdio_png_write(tpath("def_expl.png"), img, 50, 40, &def).code == CPD_OK, "write explicit opts");
    size_t na, nb;
    uint8_t *a = slurp(tpath("def_null.png"), &na), *b = slurp(tpath("def_expl.png"), &nb);
    CHECK(a && b && na == nb && memcmp(a, b, na) == 0,
          "NULL opts differ from level 1 / UP (%zu vs %zu bytes)", na, nb);
    free(a);
    free(b);
    free(img);
}

/* ---- 2. determinism, format, options ---- */

static void test_bytes(void)
{
    const int w = 160, h = 90;
    uint8_t *img = smooth_rgba(w, h);
    img[3] = 254; /* one translucent pixel: stored as RGBA (an opaque image is RGB, test_roundtrip) */
    cpdio_png_opts o = { .level = 6, .filter = 2 };
    CHECK(cpdio_png_write(tpath("d1.png"), img, w, h, &o).code == CPD_OK, "write d1");
    CHECK(cpdio_png_write(tpath("d2.png"), img, w, h, &o).code == CPD_OK, "write d2");
    size_t n1, n2;
    uint8_t *b1 = slurp(tpath("d1.png"), &n1), *b2 = slurp(tpath("d2.png"), &n2);
    CHECK(b1 && b2 && n1 == n2 && memcmp(b1, b2, n1) == 0, "same input gave different bytes (%zu, %zu)", n1,
          n2);
    if (b1 && n1 > 33) {
        /* IHDR right after the signature: bit depth 8, colour type 6 (RGBA) */
        CHECK(memcmp(b1 + 12, "IHDR", 4) == 0, "IHDR not first");
        CHECK(b1[24] == 8 && b1[25] == 6, "bit depth %d colour type %d, want 8 / 6", b1[24], b1[25]);
        CHECK(!contains(b1, n1, "tIME"), "tIME chunk present");
        CHECK(contains(b1, n1, "tEXtSoftware"), "fixed Software text missing");
    }
    free(b1);
    free(b2);

    /* the level and the filter reach zlib/libpng: sizes must differ accordingly */
    size_t sz[4];
    const cpdio_png_opts cases[4] = { { .level = 0, .filter = 0 },
                                      { .level = 1, .filter = 0 },
                                      { .level = 1, .filter = 1 },
                                      { .level = 9, .filter = 0 } };
    for (int i = 0; i < 4; i++) {
        CHECK(cpdio_png_write(tpath("lv.png"), img, w, h, &cases[i]).code == CPD_OK, "write case %d", i);
        free(slurp(tpath("lv.png"), &sz[i]));
    }
    printf("smooth %dx%d: level0/NONE %zu B, level1/NONE %zu B, level9/NONE %zu B, level1/UP %zu B, "
           "level6/ALL %zu B\n",
           w, h, sz[0], sz[1], sz[3], sz[2], n1);
    CHECK(sz[0] > (size_t)w * h * 4, "level 0 (stored) should exceed raw size: %zu", sz[0]);
    /* filter NONE is libdeflate's. zlib's level 1 (libpng) halves this image; libdeflate's
     * level 1 takes no 3-byte matches and compresses unfiltered gradients less (two
     * thirds here), while on frames it gives fewer bytes than zlib (test_encoders) */
    {
        const cpdio_png_tuning zlib_enc = { .encoder = CPDIO_PNG_ENCODER_LIBPNG };
        uint8_t *zb = NULL;
        size_t zn = 0;
        CHECK(cpdio_png_encode_tuned(img, w, h, &cases[1], &zlib_enc, &zb, &zn).code == CPD_OK,
              "zlib level 1");
        CHECK(zn < sz[0] / 2, "zlib level 1 did not compress: %zu vs %zu", zn, sz[0]);
        free(zb);
    }
    CHECK(sz[1] < sz[0], "libdeflate level 1 did not compress: %zu vs %zu", sz[1], sz[0]);
    /* (level 9 need not be smaller than 1 on this image; it must be a different stream) */
    CHECK(sz[3] != sz[1], "level 9 gave the same size as level 1 (%zu)", sz[3]);
    CHECK(sz[2] != sz[1], "filter UP gave the same size as NONE (%zu)", sz[2]);

    /* bad arguments */
    cpdio_png_opts bad_level = { .level = 10, .filter = 1 }, bad_filter = { .level = 1, .filter = 5 };
    CHECK(cpdio_png_write(tpath("bad.png"), img, w, h, &bad_level).code == CPD_ERR_INPUT,
          "level 10 accepted");
    CHECK(cpdio_png_write(tpath("bad.png"), img, w, h, &bad_filter).code == CPD_ERR_INPUT,
          "filter 5 accepted");
    CHECK(cpdio_png_write(tpath("bad.png"), img, 0, h, NULL).code == CPD_ERR_INPUT, "width 0 accepted");
    CHECK(cpdio_png_write(tpath("bad.png"), img, w, -1, NULL).code == CPD_ERR_INPUT, "height -1 accepted");
    CHECK(cpdio_png_write(NULL, img, w, h, NULL).code == CPD_ERR_INPUT, "NULL path accepted");
    CHECK(!exists(tpath("bad.png")), "a rejected write created a file");
    free(img);
}

/* ---- 2b. every encoder setting: valid chunks, lossless, deterministic ---- */

/* CRC-32 of the PNG specification (ISO/IEC 15948 annex D), bit by bit: written here
 * so the check does not come from the libraries that wrote the files */
static uint32_t crc32_spec(const uint8_t *p, size_t n)
{
    uint32_t c = 0xffffffffu;
    for (size_t i = 0; i < n; i++) {
        c ^= p[i];
        for (int k = 0; k < 8; k++)
            c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return c ^ 0xffffffffu;
}

static uint32_t be32(const uint8_t *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

/* Walk the chunks: signature, IHDR first (w, h, depth 8, colour type ctype, no
 * interlace), the fixed tEXt, one run of IDAT chunks, IEND last, every CRC right.
 * Returns the number of IDAT chunks, or -1 (with the reason in why). */
static int check_chunks(const uint8_t *b, size_t n, int w, int h, int ctype, char *why, size_t nwhy)
{
    static const uint8_t sig[8] = { 137, 80, 78, 71, 13, 10, 26, 10 };
    if (n < 8 || memcmp(b, sig, 8) != 0)
        return snprintf(why, nwhy, "no PNG signature"), -1;
    size_t at = 8;
    int k = 0, idat = 0, idat_done = 0, text = 0, end = 0;
    while (at < n && !end) {
        if (n - at < 12)
            return snprintf(why, nwhy, "chunk %d cut at byte %zu", k, at), -1;
        const size_t len = be32(b + at);
        if (len > n - at - 12)
            return snprintf(why, nwhy, "chunk %d (%zu bytes) runs past the end", k, len), -1;
        const uint8_t *type = b + at + 4, *data = b + at + 8;
        if (be32(data + len) != crc32_spec(type, 4 + len))
            return snprintf(why, nwhy, "chunk %d '%.4s': bad CRC", k, (const char *)type), -1;
        if (k == 0 && (memcmp(type, "IHDR", 4) != 0 || len != 13))
            return snprintf(why, nwhy, "first chunk is not a 13-byte IHDR"), -1;
        if (k == 0 && (be32(data) != (uint32_t)w || be32(data + 4) != (uint32_t)h || data[8] != 8 ||
                       data[9] != ctype || data[10] || data[11] || data[12]))
            return snprintf(why, nwhy, "IHDR %ux%u depth %d type %d, want %dx%d 8 %d", be32(data),
                            be32(data + 4), data[8], data[9], w, h, ctype),
                   -1;
        if (memcmp(type, "IDAT", 4) == 0) {
            if (idat_done)
                return snprintf(why, nwhy, "IDAT chunks not consecutive"), -1;
            idat++;
        } else if (idat) {
            idat_done = 1;
        }
        text += memcmp(type, "tEXt", 4) == 0 && len == 18 && memcmp(data, "Software\0curiepend", 18) == 0;
        end = memcmp(type, "IEND", 4) == 0;
        at += 12 + len;
        k++;
    }
    if (!end || at != n)
        return snprintf(why, nwhy, "%s", end ? "bytes after IEND" : "no IEND"), -1;
    if (!idat || text != 1)
        return snprintf(why, nwhy, "%d IDAT chunks, %d Software texts", idat, text), -1;
    return idat;
}

typedef struct enc_case {
    const char *name;
    cpdio_png_opts o;
    cpdio_png_tuning t;
} enc_case;

/* the settings `curiepend bench --png` compares, and every libdeflate level */
static const enc_case enc_cases[] = {
    { "libpng L1 NONE (before)", { 1, 0 }, { .encoder = CPDIO_PNG_ENCODER_LIBPNG } },
    { "libpng L1 NONE Z_RLE", { 1, 0 }, { .strategy = CPDIO_PNG_STRATEGY_RLE } },
    { "libpng L1 NONE Z_FILTERED", { 1, 0 }, { .strategy = CPDIO_PNG_STRATEGY_FILTERED } },
    { "libpng L1 NONE Z_DEFAULT", { 1, 0 }, { .strategy = CPDIO_PNG_STRATEGY_DEFAULT } },
    { "libpng L1 NONE Huffman", { 1, 0 }, { .strategy = CPDIO_PNG_STRATEGY_HUFFMAN_ONLY } },
    { "libpng L1 NONE fixed", { 1, 0 }, { .strategy = CPDIO_PNG_STRATEGY_FIXED } },
    { "libpng L1 UP", { 1, 1 }, { 0 } },
    { "libpng L1 adaptive", { 1, 2 }, { 0 } },
    { "libpng L1 SUB", { 1, 3 }, { 0 } },
    { "libpng L1 PAETH", { 1, 4 }, { 0 } },
    { "libpng L1 UP Z_RLE", { 1, 1 }, { .strategy = CPDIO_PNG_STRATEGY_RLE } },
    { "libpng L1 NONE window 2^9", { 1, 0 }, { .window_bits = 9 } },
    { "libpng L1 NONE window 2^12", { 1, 0 }, { .window_bits = 12 } },
    { "libpng L1 NONE mem level 1", { 1, 0 }, { .mem_level = 1 } },
    { "libpng L1 NONE mem level 9", { 1, 0 }, { .mem_level = 9 } },
    { "libpng L1 NONE IDAT 8 KiB", { 1, 0 }, { .idat_bytes = 8192 } },
    { "libpng L1 NONE IDAT 1 MiB", { 1, 0 }, { .idat_bytes = 1 << 20 } },
    { "libpng L6 adaptive", { 6, 2 }, { 0 } },
    { "libdeflate L0", { 0, 0 }, { 0 } },
    { "libdeflate L1 (frames)", { 1, 0 }, { 0 } },
    { "libdeflate L2", { 2, 0 }, { 0 } },
    { "libdeflate L3", { 3, 0 }, { 0 } },
    { "libdeflate L4", { 4, 0 }, { 0 } },
    { "libdeflate L5", { 5, 0 }, { .encoder = CPDIO_PNG_ENCODER_LIBDEFLATE } },
    { "libdeflate L6", { 6, 0 }, { 0 } },
    { "libdeflate L7", { 7, 0 }, { 0 } },
    { "libdeflate L8", { 8, 0 }, { 0 } },
    { "libdeflate L9", { 9, 0 }, { 0 } },
};
#define N_ENC_CASES ((int)(sizeof enc_cases / sizeof enc_cases[0]))

static int is_opaque(const uint8_t *img, int w, int h)
{
    for (size_t i = 0; i < (size_t)w * h; i++)
        if (img[4 * i + 3] != 255)
            return 0;
    return 1;
}

/* img through every setting: chunks valid, decoded by libpng (png_read.c) to img
 * exactly, the same bytes twice; sizes[] gets each setting's bytes. Returns the
 * largest IDAT count seen. */
static int check_encoders_on(const char *what, const uint8_t *img, int w, int h, size_t *sizes)
{
    const int ctype = is_opaque(img, w, h) ? 2 : 6;
    int max_idat = 0;
    long bad = 0;
    for (int c = 0; c < N_ENC_CASES; c++) {
        const enc_case *e = &enc_cases[c];
        uint8_t *b = NULL, *b2 = NULL, *back = NULL;
        size_t n = 0, n2 = 0;
        cpd_status st = cpdio_png_encode_tuned(img, w, h, &e->o, &e->t, &b, &n);
        CHECK(st.code == CPD_OK, "%s, %s: %s", what, e->name, st.msg);
        if (st.code)
            continue;
        sizes[c] = n;
        char why[200] = "";
        const int idat = check_chunks(b, n, w, h, ctype, why, sizeof why);
        CHECK(idat > 0, "%s, %s: %s", what, e->name, why);
        max_idat = idat > max_idat ? idat : max_idat;
        CHECK(cpdio_png_encode_tuned(img, w, h, &e->o, &e->t, &b2, &n2).code == CPD_OK && n2 == n &&
                  memcmp(b, b2, n) == 0,
              "%s, %s: the same pixels gave other bytes", what, e->name);
        int bw = 0, bh = 0;
        st = cpdio_png_write_bytes(tpath("enc.png"), b, n);
        if (!st.code)
            st = cpdio_png_read(tpath("enc.png"), &back, &bw, &bh);
        CHECK(st.code == CPD_OK, "%s, %s: decode: %s", what, e->name, st.msg);
        const int same = !st.code && bw == w && bh == h && memcmp(back, img, (size_t)w * h * 4) == 0;
        CHECK(same, "%s, %s: decoded pixels differ from the input", what, e->name);
        bad += !same;
        free(b), free(b2), free(back);
    }
    printf("encoders on %s (%dx%d, %s): %d settings, %ld not lossless, up to %d IDAT chunks\n", what, w, h,
           ctype == 2 ? "RGB" : "RGBA", N_ENC_CASES, bad, max_idat);
    return max_idat;
}

static void test_encoders(void)
{
    size_t sizes[N_ENC_CASES];
    /* real frames: the render goldens (320 x 180, as the program draws them) */
    static const char *frames[] = { "split", "split_cutaway", "split_xz", "hot_at_bottom", "cold_at_magnet" };
    int nframes = 0;
    for (size_t i = 0; i < sizeof frames / sizeof frames[0]; i++) {
        char p[1024];
        snprintf(p, sizeof p, "%s/golden/%s.png", CPD_TEST_DATA, frames[i]);
        uint8_t *img = NULL;
        int w = 0, h = 0;
        cpd_status st = cpdio_png_read(p, &img, &w, &h);
        CHECK(st.code == CPD_OK, "golden frame %s: %s", frames[i], st.msg);
        if (st.code)
            continue;
        check_encoders_on(frames[i], img, w, h, sizes);
        /* the frames' encoder (libdeflate level 1) gives fewer bytes than the zlib level 1
         * it replaced (enc_cases[0]) */
        CHECK(sizes[19] < sizes[0], "%s: libdeflate level 1 %zu bytes, zlib level 1 %zu", frames[i],
              sizes[19], sizes[0]);
        /* the default for filter NONE is libdeflate: the same bytes as asked for by name */
        const cpdio_png_opts frame_opts = { .level = 1, .filter = 0 };
        const cpdio_png_tuning by_name = { .encoder = CPDIO_PNG_ENCODER_LIBDEFLATE };
        uint8_t *a = NULL, *b = NULL;
        size_t na = 0, nb = 0;
        CHECK(cpdio_png_encode(img, w, h, &frame_opts, &a, &na).code == CPD_OK &&
                  cpdio_png_encode_tuned(img, w, h, &frame_opts, &by_name, &b, &nb).code == CPD_OK &&
                  na == nb && memcmp(a, b, na) == 0,
              "%s: filter NONE did not go to libdeflate", frames[i]);
        free(a), free(b), free(img);
        nframes++;
    }
    CHECK(nframes == 5, "%d of 5 golden frames read", nframes);

    /* RGBA (one translucent pixel), noise, one pixel, odd sizes */
    uint8_t *sm = smooth_rgba(161, 91);
    sm[4 * 500 + 3] = 17;
    check_encoders_on("smooth RGBA", sm, 161, 91, sizes);
    uint8_t *rn = random_rgba(37, 23, 5);
    check_encoders_on("random RGBA", rn, 37, 23, sizes);
    for (size_t i = 0; i < 37 * 23; i++)
        rn[4 * i + 3] = 255;
    check_encoders_on("random RGB", rn, 37, 23, sizes);
    /* every width modulo 4 (the RGB rows go 4 pixels at a time, then the rest) */
    for (int w = 2; w <= 9; w++) {
        char name[48];
        uint8_t *nw = random_rgba(w, 5, 11 + w);
        snprintf(name, sizeof name, "random RGBA %dx5", w);
        check_encoders_on(name, nw, w, 5, sizes);
        for (int i = 0; i < 5 * w; i++)
            nw[4 * i + 3] = 255;
        nw[4 * (5 * w - 1) + 3] = 254; /* the last pixel alone is translucent: RGBA */
        snprintf(name, sizeof name, "last pixel translucent %dx5", w);
        check_encoders_on(name, nw, w, 5, sizes);
        nw[4 * (5 * w - 1) + 3] = 255;
        snprintf(name, sizeof name, "random RGB %dx5", w);
        check_encoders_on(name, nw, w, 5, sizes);
        free(nw);
    }
    uint8_t one[4] = { 1, 2, 3, 255 };
    check_encoders_on("one pixel", one, 1, 1, sizes);
    free(sm), free(rn);
    /* stored (level 0) noise of 2.4 MB: libdeflate's IDAT chunks are at most 1 MiB */
    uint8_t *big = random_rgba(1024, 600, 9);
    const cpdio_png_opts stored = { .level = 0, .filter = 0 };
    uint8_t *b = NULL, *back = NULL;
    size_t n = 0;
    char why[200] = "";
    int bw = 0, bh = 0;
    CHECK(cpdio_png_encode(big, 1024, 600, &stored, &b, &n).code == CPD_OK, "stored 1024x600");
    const int idat = b ? check_chunks(b, n, 1024, 600, 6, why, sizeof why) : -1;
    CHECK(idat == 3, "stored 1024x600: %d IDAT chunks, want 3 (%s)", idat, why);
    CHECK(b && cpdio_png_write_bytes(tpath("big.png"), b, n).code == CPD_OK &&
              cpdio_png_read(tpath("big.png"), &back, &bw, &bh).code == CPD_OK && bw == 1024 && bh == 600 &&
              memcmp(back, big, (size_t)1024 * 600 * 4) == 0,
          "stored 1024x600: not lossless");
    free(b), free(back), free(big);

    /* bad tuning: refused before anything is written */
    uint8_t *img = smooth_rgba(8, 8);
    const struct {
        cpdio_png_opts o;
        cpdio_png_tuning t;
        const char *what;
    } bad[] = {
        { { 1, 0 }, { .encoder = 3 }, "encoder 3" },
        { { 1, 1 }, { .encoder = CPDIO_PNG_ENCODER_LIBDEFLATE }, "libdeflate with UP" },
        { { 1, 0 },
          { .encoder = CPDIO_PNG_ENCODER_LIBDEFLATE, .mem_level = 9 },
          "libdeflate with a mem level" },
        { { 1, 0 }, { .strategy = 6 }, "strategy 6" },
        { { 1, 0 }, { .window_bits = 7 }, "window bits 7" },
        { { 1, 0 }, { .window_bits = 16 }, "window bits 16" },
        { { 1, 0 }, { .mem_level = 10 }, "mem level 10" },
        { { 1, 0 }, { .idat_bytes = 1000 }, "IDAT 1000 bytes" },
        { { 10, 0 }, { 0 }, "level 10" },
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        uint8_t *p = NULL;
        size_t pn = 7;
        const cpd_status st = cpdio_png_encode_tuned(img, 8, 8, &bad[i].o, &bad[i].t, &p, &pn);
        CHECK(st.code == CPD_ERR_INPUT && !p && pn == 0, "%s accepted", bad[i].what);
    }
    free(img);
}

/* ---- 3. reading other PNG flavours ---- */

/* write a PNG with libpng directly; rows are packed as the format wants */
static int raw_png(const char *path, int w, int h, int depth, int ctype, int interlace, const uint8_t *data,
                   size_t rowbytes, const png_color *pal, int npal, const uint8_t *trns, int ntrns,
                   const png_color_16 *trns_gray)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(png);
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        fclose(f);
        return -1;
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, w, h, depth, ctype, interlace, PNG_COMPRESSION_TYPE_BASE, PNG_FILTER_TYPE_BASE);
    if (pal)
        png_set_PLTE(png, info, pal, npal);
    if (trns || trns_gray)
        png_set_tRNS(png, info, trns, ntrns, trns_gray);
    png_write_info(png, info);
    png_bytep *rows = malloc((size_t)h * sizeof *rows);
    for (int y = 0; y < h; y++)
        rows[y] = (png_bytep)(data + (size_t)y * rowbytes);
    png_write_image(png, rows);
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    free(rows);
    return fclose(f);
}

/* read path and compare with want (w*h*4); returns the number of wrong bytes */
static long read_and_compare(const char *what, const char *path, int w, int h, const uint8_t *want)
{
    uint8_t *got = NULL;
    int gw, gh;
    cpd_status st = cpdio_png_read(path, &got, &gw, &gh);
    CHECK(st.code == CPD_OK, "%s: %s", what, st.msg);
    if (st.code)
        return -1;
    CHECK(gw == w && gh == h, "%s: size %dx%d want %dx%d", what, gw, gh, w, h);
    long bad = 0;
    for (size_t i = 0; gw == w && gh == h && i < (size_t)w * h * 4; i++)
        bad += got[i] != want[i];
    CHECK(bad == 0, "%s: %ld wrong bytes", what, bad);
    free(got);
    return bad;
}

static void test_read_formats(void)
{
    enum { W = 7, H = 5 };
    uint8_t want[W * H * 4], raw[W * H * 8];

    /* gray 8 */
    for (int i = 0; i < W * H; i++) {
        raw[i] = (uint8_t)(i * 7);
        memset(want + 4 * i, raw[i], 3);
        want[4 * i + 3] = 255;
    }
    raw_png(tpath("g8.png"), W, H, 8, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, raw, W, NULL, 0, NULL, 0,
            NULL);
    read_and_compare("gray8", tpath("g8.png"), W, H, want);

    /* gray 8 with a tRNS key: that gray level becomes transparent */
    png_color_16 key = { .gray = 14 };
    for (int i = 0; i < W * H; i++)
        want[4 * i + 3] = raw[i] == 14 ? 0 : 255;
    raw_png(tpath("g8t.png"), W, H, 8, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, raw, W, NULL, 0, NULL, 0,
            &key);
    read_and_compare("gray8+tRNS", tpath("g8t.png"), W, H, want);

    /* gray 1 bit, packed MSB first: 1 -> 255 */
    memset(raw, 0, sizeof raw);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            int bit = (x + y) % 3 == 0;
            if (bit) /* rows are 1 byte wide for W = 7 */
                raw[y] |= (uint8_t)(0x80 >> x);
            uint8_t *q = want + 4 * (y * W + x);
            q[0] = q[1] = q[2] = bit ? 255 : 0;
            q[3] = 255;
        }
    raw_png(tpath("g1.png"), W, H, 1, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, raw, 1, NULL, 0, NULL, 0,
            NULL);
    read_and_compare("gray1", tpath("g1.png"), W, H, want);

    /* gray + alpha 8 */
    for (int i = 0; i < W * H; i++) {
        raw[2 * i] = (uint8_t)(200 - i);
        raw[2 * i + 1] = (uint8_t)(i * 5);
        memset(want + 4 * i, raw[2 * i], 3);
        want[4 * i + 3] = raw[2 * i + 1];
    }
    raw_png(tpath("ga8.png"), W, H, 8, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_INTERLACE_NONE, raw, 2 * W, NULL, 0,
            NULL, 0, NULL);
    read_and_compare("gray+alpha8", tpath("ga8.png"), W, H, want);

    /* palette 8 bit with tRNS for the first two entries */
    const png_color pal[3] = { { 10, 20, 30 }, { 200, 100, 50 }, { 1, 254, 127 } };
    const uint8_t trns[2] = { 0, 128 };
    for (int i = 0; i < W * H; i++) {
        int k = (i * 5) % 3;
        raw[i] = (uint8_t)k;
        uint8_t *q = want + 4 * i;
        q[0] = pal[k].red;
        q[1] = pal[k].green;
        q[2] = pal[k].blue;
        q[3] = k < 2 ? trns[k] : 255;
    }
    raw_png(tpath("pal.png"), W, H, 8, PNG_COLOR_TYPE_PALETTE, PNG_INTERLACE_NONE, raw, W, pal, 3, trns, 2,
            NULL);
    read_and_compare("palette+tRNS", tpath("pal.png"), W, H, want);

    /* RGB 8, Adam7 interlaced (7x5: every pass partly empty) */
    for (int i = 0; i < W * H; i++) {
        for (int c = 0; c < 3; c++)
            raw[3 * i + c] = want[4 * i + c] = (uint8_t)(i * 11 + c * 70);
        want[4 * i + 3] = 255;
    }
    raw_png(tpath("rgb_il.png"), W, H, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_ADAM7, raw, 3 * W, NULL, 0, NULL,
            0, NULL);
    read_and_compare("rgb8 interlaced", tpath("rgb_il.png"), W, H, want);

    /* RGBA 16: scaled to 8 bits with rounding, |error| <= 0.5 of an 8-bit step */
    const uint16_t vals[] = {
        0, 0x00FF, 0x0080, 0x7F80, 0x8080, 0xFFFF, 0x1234, 0xABCD, 0x0101 * 77, 0x807F
    };
    const int nv = sizeof vals / sizeof vals[0];
    for (int i = 0; i < W * H; i++)
        for (int c = 0; c < 4; c++) {
            uint16_t v = vals[(i + 3 * c) % nv];
            raw[8 * i + 2 * c] = (uint8_t)(v >> 8);
            raw[8 * i + 2 * c + 1] = (uint8_t)(v & 0xff);
        }
    raw_png(tpath("rgba16.png"), W, H, 16, PNG_COLOR_TYPE_RGB_ALPHA, PNG_INTERLACE_NONE, raw, 8 * W, NULL, 0,
            NULL, 0, NULL);
    uint8_t *got = NULL;
    int gw = 0, gh = 0;
    cpd_status st = cpdio_png_read(tpath("rgba16.png"), &got, &gw, &gh);
    CHECK(st.code == CPD_OK && gw == W && gh == H, "rgba16: %s %dx%d", st.msg, gw, gh);
    double worst = 0;
    for (int i = 0; got && i < W * H * 4; i++) {
        double exact = vals[(i / 4 + 3 * (i % 4)) % nv] * 255.0 / 65535.0;
        double e = fabs(got[i] - exact);
        if (e > worst)
            worst = e;
    }
    CHECK(got && worst <= 0.5 + 1e-9, "rgba16 -> 8 worst error %.4f steps (truncation gives up to 1)", worst);
    printf("16-bit -> 8-bit: worst error %.4f of an 8-bit step\n", worst);
    free(got);
}

/* ---- 4. read errors ---- */

static void test_read_errors(void)
{
    uint8_t *px = (uint8_t *)1;
    int w = -1, h = -1;
    cpd_status st = cpdio_png_read(tpath("missing.png"), &px, &w, &h);
    CHECK(st.code == CPD_ERR_RUNTIME, "missing file: code %d", st.code);
    CHECK(strstr(st.msg, "missing.png") && strstr(st.msg, "No such file"), "missing file message: %s",
          st.msg);
    CHECK(px == NULL && w == 0 && h == 0, "outputs not cleared on failure");

    const char text[] = "this is not a PNG file, just text\n";
    spit(tpath("text.png"), text, sizeof text - 1);
    st = cpdio_png_read(tpath("text.png"), &px, &w, &h);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "not a PNG"), "text file: %d %s", st.code, st.msg);
    spit(tpath("empty.png"), "", 0);
    st = cpdio_png_read(tpath("empty.png"), &px, &w, &h);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "not a PNG"), "empty file: %d %s", st.code, st.msg);

    /* a good file cut at several places: inside IHDR, inside IDAT, before IEND */
    uint8_t *img = random_rgba(40, 30, 5);
    cpdio_png_write(tpath("good.png"), img, 40, 30, NULL);
    size_t n;
    uint8_t *bytes = slurp(tpath("good.png"), &n);
    const size_t cuts[] = { 8, 20, 40, n / 2, n - 12, n - 1 };
    for (size_t i = 0; bytes && i < sizeof cuts / sizeof cuts[0]; i++) {
        spit(tpath("cut.png"), bytes, cuts[i]);
        px = NULL;
        st = cpdio_png_read(tpath("cut.png"), &px, &w, &h);
        CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "cut.png"), "truncated at %zu of %zu: code %d '%s'",
              cuts[i], n, st.code, st.msg);
        CHECK(px == NULL, "pixels returned for a truncated file");
        if (i == 3)
            printf("truncated PNG message: %s\n", st.msg);
    }
    /* a flipped byte in the pixel data: the IDAT CRC must catch it */
    if (bytes) {
        bytes[n / 2] ^= 0x5a;
        spit(tpath("crc.png"), bytes, n);
        st = cpdio_png_read(tpath("crc.png"), &px, &w, &h);
        CHECK(st.code == CPD_ERR_INPUT, "corrupted IDAT accepted: %d %s", st.code, st.msg);
        free(px);
    }
    free(bytes);
    free(img);
}

/* ---- 5. failing writes ---- */

/* a failing write: a clear RUNTIME error naming the path, no file, no temporary */
static void expect_write_failure(const char *what, const char *path, const char *dir, const char *errtext)
{
    uint8_t *img = random_rgba(16, 16, 9);
    cpd_status st = cpdio_png_write(path, img, 16, 16, NULL);
    CHECK(st.code == CPD_ERR_RUNTIME, "%s: code %d", what, st.code);
    CHECK(strstr(st.msg, path) != NULL, "%s: message does not name the path: %s", what, st.msg);
    CHECK(!errtext || strstr(st.msg, errtext), "%s: message lacks '%s': %s", what, errtext, st.msg);
    CHECK(count_temporaries(dir) <= 0, "%s: temporary left in %s", what, dir);
    printf("%s: %s\n", what, st.msg);
    free(img);
}

/* RLIMIT_FSIZE stands in for a full disk: write() fails with EFBIG (SIGXFSZ
 * ignored) once the file would pass the limit */
static void test_file_size_limit(void)
{
    struct rlimit old;
    if (getrlimit(RLIMIT_FSIZE, &old) != 0) {
        printf("file size limit: getrlimit failed, part skipped\n");
        return;
    }
    void (*old_handler)(int) = signal(SIGXFSZ, SIG_IGN);
    const char *dst = tpath("full.png");
    uint8_t *good = smooth_rgba(20, 20);
    CHECK(cpdio_png_write(dst, good, 20, 20, NULL).code == CPD_OK, "write the good file");
    size_t ngood;
    uint8_t *before = slurp(dst, &ngood);

    /* a: noise (incompressible, ~65 kB) fails inside the encoder; b: a file just
     * one byte over the limit stays in the stdio buffer and fails at fflush */
    uint8_t *noise = random_rgba(128, 128, 3);
    uint8_t *small = random_rgba(8, 8, 4);
    CHECK(cpdio_png_write(tpath("small_ref.png"), small, 8, 8, NULL).code == CPD_OK, "small reference");
    size_t nsmall;
    free(slurp(tpath("small_ref.png"), &nsmall));
    struct {
        const char *what;
        const uint8_t *px;
        int w;
        rlim_t limit;
    } cases[2] = { { "full disk (in encoder)", noise, 128, 4096 },
                   { "full disk (at fflush)", small, 8, nsmall - 1 } };
    for (int i = 0; i < 2; i++) {
        struct rlimit lim = { .rlim_cur = cases[i].limit, .rlim_max = old.rlim_max };
        if (setrlimit(RLIMIT_FSIZE, &lim) != 0) {
            printf("file size limit: setrlimit failed, part skipped\n");
            break;
        }
        cpd_status st = cpdio_png_write(dst, cases[i].px, cases[i].w, cases[i].w, NULL);
        setrlimit(RLIMIT_FSIZE, &old);
        CHECK(st.code == CPD_ERR_RUNTIME && strstr(st.msg, "File too large"), "%s: %d %s", cases[i].what,
              st.code, st.msg);
        printf("%s: %s\n", cases[i].what, st.msg);
        size_t nafter;
        uint8_t *after = slurp(dst, &nafter);
        CHECK(after && nafter == ngood && memcmp(after, before, ngood) == 0, "%s: the good file was changed",
              cases[i].what);
        CHECK(count_temporaries(tmpdir) == 0, "%s: temporary left behind", cases[i].what);
        free(after);
    }
    signal(SIGXFSZ, old_handler);
    free(before);
    free(good);
    free(noise);
    free(small);
}

static void test_write_failures(void)
{
    char dir_missing[1100], parent_file[1100];
    snprintf(dir_missing, sizeof dir_missing, "%s/no_such_dir/x.png", tmpdir);
    expect_write_failure("missing directory", dir_missing, tmpdir, "No such file");

    spit(tpath("regular"), "x", 1);
    snprintf(parent_file, sizeof parent_file, "%s/regular/x.png", tmpdir);
    expect_write_failure("parent is a regular file", parent_file, tmpdir, "Not a directory");

    expect_write_failure("inside /proc", "/proc/curiepend_test_png.png", "/proc", NULL);
    CHECK(!exists("/proc/curiepend_test_png.png"), "file appeared in /proc");

    /* destination is a directory: the temporary is written, the rename fails, the
     * temporary must be removed and the directory left alone */
    mkdir(tpath("isdir.png"), 0777);
    spit(tpath("isdir.png/keep"), "k", 1);
    expect_write_failure("destination is a directory", tpath("isdir.png"), tmpdir, "rename");
    CHECK(exists(tpath("isdir.png/keep")), "directory contents lost");

    /* destination is a FIFO (stands in for /dev/null or a device): refused, not replaced */
    const char *fifo = tpath("fifo.png");
    if (mkfifo(fifo, 0666) == 0) {
        expect_write_failure("destination is a FIFO", fifo, tmpdir, "not a regular file");
        struct stat sb;
        CHECK(stat(fifo, &sb) == 0 && S_ISFIFO(sb.st_mode), "FIFO was replaced");
    }

    /* an existing good file survives a failing write (bad options fail early,
     * the size limit fails late) */
    test_file_size_limit();
}

/* ---- 6. queue ---- */

static uint8_t *frame_pixels(int w, int h, int k)
{
    uint8_t *p = random_rgba(w, h, 1000 + (uint64_t)k);
    p[0] = (uint8_t)k; /* frame number in the first byte as well */
    return p;
}

/* threads encoders: the same files as one, every frame; the last of one path wins */
static void test_queue_threads(int threads)
{
    const int w = 40, h = 30, nframes = 9;
    const int depths[] = { 1, 2, 0 };
    for (int di = 0; di < 3; di++) {
        cpdio_png_queue *q = NULL;
        cpd_status st = cpdio_png_queue_create_threads(w, h, depths[di], threads, NULL, &q);
        CHECK(st.code == CPD_OK && q, "create depth %d threads %d: %s", depths[di], threads, st.msg);
        if (!q)
            continue;
        char name[64];
        for (int k = 0; k < nframes; k++) {
            uint8_t *px = frame_pixels(w, h, k);
            snprintf(name, sizeof name, "q%d_%03d.png", di, k);
            st = cpdio_png_queue_submit(q, tpath(name), px);
            CHECK(st.code == CPD_OK, "submit %d: %s", k, st.msg);
            /* overwriting the caller's buffer right away must not matter: submit copied it */
            memset(px, 0xEE, (size_t)w * h * 4);
            free(px);
            /* the same path again and again: the last one submitted must win */
            px = frame_pixels(w, h, 100 + k);
            st = cpdio_png_queue_submit(q, tpath("q_same.png"), px);
            CHECK(st.code == CPD_OK, "submit same %d: %s", k, st.msg);
            free(px);
        }
        st = cpdio_png_queue_finish(q);
        CHECK(st.code == CPD_OK, "finish: %s", st.msg);
        long bad = 0;
        for (int k = 0; k < nframes; k++) {
            uint8_t *want = frame_pixels(w, h, k);
            snprintf(name, sizeof name, "q%d_%03d.png", di, k);
            bad += read_and_compare("queued frame", tpath(name), w, h, want) != 0;
            free(want);
        }
        uint8_t *last = frame_pixels(w, h, 100 + nframes - 1);
        read_and_compare("same path, last submitted", tpath("q_same.png"), w, h, last);
        /* queued output is byte-identical to a direct write */
        cpdio_png_write(tpath("direct.png"), last, w, h, NULL);
        size_t na, nb;
        uint8_t *a = slurp(tpath("direct.png"), &na), *b = slurp(tpath("q_same.png"), &nb);
        CHECK(a && b && na == nb && memcmp(a, b, na) == 0, "queue bytes differ from a direct write");
        free(a);
        free(b);
        free(last);
        CHECK(count_temporaries(tmpdir) == 0, "temporaries left by the queue");
        printf("queue depth %d, %d threads: %d frames + %d same-path frames, %ld wrong\n", depths[di],
               threads, nframes, nframes, bad);
    }

    /* without the copy: each buffer handed over is written as it was when submitted, and
     * the buffer handed back is another one that may be overwritten at once */
    for (int di = 0; di < 3; di++) {
        cpdio_png_queue *q = NULL;
        cpd_status st = cpdio_png_queue_create_threads(w, h, depths[di], threads, NULL, &q);
        CHECK(st.code == CPD_OK && q, "create depth %d threads %d: %s", depths[di], threads, st.msg);
        if (!q)
            continue;
        uint8_t *px = malloc((size_t)w * h * 4);
        char name[64];
        long bad = 0;
        for (int k = 0; px && k < nframes; k++) {
            uint8_t *want = frame_pixels(w, h, 200 + k);
            memcpy(px, want, (size_t)w * h * 4);
            free(want);
            const uint8_t *given = px;
            snprintf(name, sizeof name, "s%d_%03d.png", di, k);
            st = cpdio_png_queue_submit_swap(q, tpath(name), &px);
            CHECK(st.code == CPD_OK && px && px != given, "submit_swap %d: %s", k, st.msg);
            if (px)
                memset(px, 0xEE ^ k, (size_t)w * h * 4);
        }
        free(px);
        st = cpdio_png_queue_finish(q);
        CHECK(st.code == CPD_OK, "finish: %s", st.msg);
        for (int k = 0; k < nframes; k++) {
            uint8_t *want = frame_pixels(w, h, 200 + k);
            snprintf(name, sizeof name, "s%d_%03d.png", di, k);
            bad += read_and_compare("swapped frame", tpath(name), w, h, want) != 0;
            free(want);
        }
        CHECK(bad == 0, "queue depth %d, %d threads: %ld of %d swapped frames wrong", depths[di], threads,
              bad, nframes);
    }

    /* a bad path in the middle: finish reports it, frames before it are written,
     * frames after it are not (with several threads they were encoded before it failed) */
    cpdio_png_queue *q = NULL;
    cpdio_png_opts o = { .level = 3, .filter = 2 };
    CHECK(cpdio_png_queue_create_threads(w, h, 0, threads, &o, &q).code == CPD_OK, "create");
    char bad_path[1100];
    snprintf(bad_path, sizeof bad_path, "%s/no_such_dir/f2.png", tmpdir);
    for (int k = 0; q && k < 6; k++) {
        uint8_t *px = frame_pixels(w, h, k);
        char name[64];
        snprintf(name, sizeof name, "e_%d.png", k);
        cpd_status st = cpdio_png_queue_submit(q, k == 2 ? bad_path : tpath(name), px);
        /* after the failure submit may already report it; either is fine */
        CHECK(st.code == CPD_OK || (k > 2 && strstr(st.msg, "no_such_dir")), "submit %d: %s", k, st.msg);
        free(px);
    }
    cpd_status st = q ? cpdio_png_queue_finish(q) : cpd_error(CPD_ERR_RUNTIME, "no queue");
    CHECK(st.code == CPD_ERR_RUNTIME && strstr(st.msg, "no_such_dir/f2.png"), "finish: %d %s", st.code,
          st.msg);
    printf("queue with a bad path: %s\n", st.msg);
    CHECK(exists(tpath("e_0.png")) && exists(tpath("e_1.png")), "frames before the failure missing");
    CHECK(!exists(tpath("e_3.png")) && !exists(tpath("e_4.png")) && !exists(tpath("e_5.png")),
          "frames after the failure were written");
    CHECK(count_temporaries(tmpdir) == 0, "temporaries left by the failing queue");
    for (int k = 0; k < 6; k++) { /* the next thread count starts clean */
        char name[64];
        snprintf(name, sizeof name, "e_%d.png", k);
        remove(tpath(name));
    }
}

static void test_queue(void)
{
    const int threads[] = { 1, 3 };
    for (int t = 0; t < 2; t++)
        test_queue_threads(threads[t]);
    /* the encoder's bytes are the file's */
    const int w = 40, h = 30;
    uint8_t *px = frame_pixels(w, h, 7), *png = NULL;
    size_t n = 0, nf = 0;
    cpd_status st = cpdio_png_encode(px, w, h, NULL, &png, &n);
    CHECK(!st.code && png && n > 0, "encode: %s", st.msg);
    cpdio_png_write(tpath("enc_ref.png"), px, w, h, NULL);
    uint8_t *f = slurp(tpath("enc_ref.png"), &nf);
    CHECK(f && png && nf == n && memcmp(f, png, n) == 0, "encoded bytes (%zu) differ from the file (%zu)", n,
          nf);
    free(f);
    /* encoded bytes handed to the queue among pixel frames: written in their turn, as is */
    cpdio_png_queue *q = NULL;
    CHECK(cpdio_png_queue_create_threads(w, h, 0, 2, NULL, &q).code == CPD_OK, "create");
    uint8_t *p0 = frame_pixels(w, h, 20), *p2 = frame_pixels(w, h, 22);
    st = q ? cpdio_png_queue_submit(q, tpath("mix_0.png"), p0) : st;
    CHECK(!st.code, "submit pixels: %s", st.msg);
    st = q ? cpdio_png_queue_submit_png(q, tpath("mix_1.png"), png, n) : st; /* taken over */
    CHECK(!st.code, "submit bytes: %s", st.msg);
    st = q ? cpdio_png_queue_submit(q, tpath("mix_2.png"), p2) : st;
    CHECK(!st.code && q && cpdio_png_queue_finish(q).code == CPD_OK, "mixed queue: %s", st.msg);
    uint8_t *f1 = slurp(tpath("mix_1.png"), &nf);
    uint8_t *ref = slurp(tpath("enc_ref.png"), &n);
    CHECK(f1 && ref && nf == n && memcmp(f1, ref, n) == 0, "the bytes frame is not the encoder's bytes");
    read_and_compare("pixels before the bytes frame", tpath("mix_0.png"), w, h, p0);
    read_and_compare("pixels after the bytes frame", tpath("mix_2.png"), w, h, p2);
    free(f1), free(ref), free(p0), free(p2), free(px);
    q = NULL;
    CHECK(cpdio_png_queue_create_threads(4, 5, 0, 0, NULL, &q).code == CPD_ERR_INPUT && q == NULL,
          "0 threads accepted");
    CHECK(cpdio_png_queue_finish(NULL).code != CPD_OK, "finish(NULL) ok");
    CHECK(cpdio_png_queue_create(0, 5, 2, NULL, &q).code == CPD_ERR_INPUT && q == NULL, "width 0 accepted");
    cpdio_png_opts bad = { .level = 12, .filter = 1 };
    CHECK(cpdio_png_queue_create(4, 5, 2, &bad, &q).code == CPD_ERR_INPUT && q == NULL, "level 12 accepted");
}

/* ---- 7. diff, library ---- */

static void test_diff_api(void)
{
    const int w = 64, h = 50;
    const long n = (long)w * h;
    uint8_t *a = random_rgba(w, h, 77), *b = malloc((size_t)n * 4), *img = malloc((size_t)n * 4);
    memcpy(b, a, (size_t)n * 4);
    cpdio_diff_result r;
    cpd_status st = cpdio_diff(a, b, w, h, NULL, &r, img);
    CHECK(st.code == CPD_OK && r.match == 1 && r.differing == 0 && r.total == n && r.max_channel_diff == 0 &&
              isinf(r.psnr_db) && r.psnr_db > 0,
          "identical: match %d differing %ld max %d psnr %g", r.match, r.differing, r.max_channel_diff,
          r.psnr_db);
    /* identical pixels: dimmed gray of A */
    int gray_ok = 1;
    for (long i = 0; i < n; i++) {
        int luma = (77 * a[4 * i] + 150 * a[4 * i + 1] + 29 * a[4 * i + 2]) >> 8;
        gray_ok &= img[4 * i] == luma * 2 / 5 && img[4 * i + 1] == img[4 * i] &&
                   img[4 * i + 2] == img[4 * i] && img[4 * i + 3] == 255 && img[4 * i] <= 102;
    }
    CHECK(gray_ok, "diff image of identical images is not dimmed gray of A");

    /* one pixel, one channel off by 3 */
    const long at = 17 * w + 23;
    b[4 * at + 1] = (uint8_t)(a[4 * at + 1] >= 128 ? a[4 * at + 1] - 3 : a[4 * at + 1] + 3);
    st = cpdio_diff(a, b, w, h, NULL, &r, img);
    double psnr_want = 10.0 * log10(255.0 * 255.0 / (9.0 / (4.0 * n)));
    CHECK(st.code == CPD_OK && r.differing == 1 && r.max_channel_diff == 3 && r.match == 0,
          "one pixel: differing %ld max %d match %d", r.differing, r.max_channel_diff, r.match);
    CHECK_NEAR(r.psnr_db, psnr_want, 1e-9, "psnr one pixel off by 3");
    CHECK(img[4 * at] == 128 + 3 * 127 / 255 && img[4 * at + 1] == 0 && img[4 * at + 2] == 0,
          "differing pixel not red: %d %d %d", img[4 * at], img[4 * at + 1], img[4 * at + 2]);
    printf("one pixel off by 3 in %ldx%d: differing %ld, max %d, psnr %.4f dB (want %.4f)\n", (long)w, h,
           r.differing, r.max_channel_diff, r.psnr_db, psnr_want);

    /* tolerance boundary: a difference of exactly N passes tolerance N, N+1 does not */
    for (int tol = 0; tol <= 4; tol++) {
        for (int extra = 0; extra <= 1; extra++) {
            int d = tol + extra;
            memcpy(b, a, (size_t)n * 4);
            b[4 * at + 2] = (uint8_t)(a[4 * at + 2] >= 128 ? a[4 * at + 2] - d : a[4 * at + 2] + d);
            cpdio_diff_opts o = { .channel_tol = tol, .max_frac = 0 };
            st = cpdio_diff(a, b, w, h, &o, &r, NULL);
            CHECK(st.code == CPD_OK && r.differing == extra && r.match == !extra && r.max_channel_diff == d,
                  "tol %d diff %d: differing %ld match %d max %d", tol, d, r.differing, r.match,
                  r.max_channel_diff);
        }
    }
    /* a bigger difference is brighter red */
    memcpy(b, a, (size_t)n * 4);
    b[0] = (uint8_t)(a[0] ^ 0xff);
    b[4] = (uint8_t)(a[4] >= 128 ? a[4] - 10 : a[4] + 10);
    cpdio_diff(a, b, w, h, NULL, &r, img);
    CHECK(img[0] > img[4] && img[4] >= 128, "red does not scale with the difference: %d vs %d", img[0],
          img[4]);

    /* fraction boundary on 10x10 = 100 pixels: 29 of 100 pass 0.29, 30 do not
     * (0.29 * 100 is 28.999999999999996 in binary) */
    const int sw = 10, sh = 10;
    uint8_t sa[400], sb[400];
    memset(sa, 100, sizeof sa);
    for (int k = 29; k <= 30; k++) {
        memcpy(sb, sa, sizeof sb);
        for (int i = 0; i < k; i++)
            sb[4 * i] = 110;
        cpdio_diff_opts o = { .channel_tol = 0, .max_frac = 0.29 };
        st = cpdio_diff(sa, sb, sw, sh, &o, &r, NULL);
        CHECK(st.code == CPD_OK && r.differing == k && r.match == (k == 29), "%d of 100 at 0.29: match %d", k,
              r.match);
        CHECK_NEAR(r.psnr_db, 10.0 * log10(255.0 * 255.0 / (k * 100.0 / 400.0)), 1e-9, "psnr many pixels");
    }

    /* bad options */
    cpdio_diff_opts bad1 = { .channel_tol = -1 }, bad2 = { .max_frac = 1.5 }, bad3 = { .max_frac = NAN };
    CHECK(cpdio_diff(a, b, w, h, &bad1, &r, NULL).code == CPD_ERR_INPUT, "tolerance -1 accepted");
    CHECK(cpdio_diff(a, b, w, h, &bad2, &r, NULL).code == CPD_ERR_INPUT, "fraction 1.5 accepted");
    CHECK(cpdio_diff(a, b, w, h, &bad3, &r, NULL).code == CPD_ERR_INPUT, "fraction NaN accepted");
    CHECK(cpdio_diff(a, b, 0, h, NULL, &r, NULL).code == CPD_ERR_INPUT, "width 0 accepted");
    free(a);
    free(b);
    free(img);
}

/* ---- 4b. pixel cap and buffer reuse ---- */

static void test_read_cap(void)
{
    uint8_t *img = random_rgba(100, 100, 17);
    cpdio_png_write(tpath("cap.png"), img, 100, 100, NULL);
    int w = 0, h = 0;
    CHECK(cpdio_png_info(tpath("cap.png"), &w, &h).code == CPD_OK && w == 100 && h == 100, "info: %dx%d", w,
          h);
    uint8_t *buf = NULL;
    size_t cap = 0;
    cpd_status st = cpdio_png_read_into(tpath("cap.png"), 9999, &buf, &cap, &w, &h);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "pixel limit") && buf == NULL && cap == 0,
          "9999-pixel cap: %d '%s' (nothing may be allocated)", st.code, st.msg);
    st = cpdio_png_read_into(tpath("cap.png"), 10000, &buf, &cap, &w, &h);
    CHECK(st.code == CPD_OK && w == 100 && h == 100 && cap == 40000 && memcmp(buf, img, 40000) == 0,
          "10000-pixel cap: %d '%s'", st.code, st.msg);
    /* a smaller image reuses the buffer */
    uint8_t *first = buf;
    cpdio_png_write(tpath("cap_small.png"), img, 10, 10, NULL);
    st = cpdio_png_read_into(tpath("cap_small.png"), 0, &buf, &cap, &w, &h);
    CHECK(st.code == CPD_OK && buf == first && cap == 40000 && w == 10, "reuse: %d", st.code);
    free(buf);
    free(img);
}

/* ---- 7b. one-pixel shift allowance ---- */

static void test_diff_shift(void)
{
    const int w = 40, h = 30;
    uint8_t *a = calloc((size_t)w * h * 4, 1), *b = calloc((size_t)w * h * 4, 1);
    /* a white 10x8 box at (10, 10) in a, at (11, 10) in b; then (12, 10) */
    for (int k = 0; k < 3; k++) {
        memset(a, 0, (size_t)w * h * 4);
        memset(b, 0, (size_t)w * h * 4);
        for (int y = 10; y < 18; y++)
            for (int x = 10; x < 20; x++) {
                memset(a + 4 * (y * w + x), 255, 4);
                memset(b + 4 * (y * w + x + k), 255, 4);
            }
        cpdio_diff_result r;
        cpdio_diff_opts exact = { .channel_tol = 0 }, shift = { .shift_px = 1 };
        CHECK(cpdio_diff(a, b, w, h, &exact, &r, NULL).code == CPD_OK, "exact");
        CHECK(r.differing == 16 * k && r.match == (k == 0), "shift %d, exact: %ld differ", k, r.differing);
        CHECK(cpdio_diff(a, b, w, h, &shift, &r, NULL).code == CPD_OK, "shift");
        CHECK(r.match == (k <= 1) && (k <= 1 ? r.differing == 0 : r.differing >= 16),
              "shift %d, --shift 1: %ld differ", k, r.differing);
    }
    /* a pixel changed in place (no neighbour has its value) is not forgiven */
    memset(b, 0, (size_t)w * h * 4);
    memset(a, 0, (size_t)w * h * 4);
    b[4 * (5 * w + 5)] = 9;
    cpdio_diff_result r;
    cpdio_diff_opts shift = { .shift_px = 1 }, bad = { .shift_px = 2 };
    cpdio_diff(a, b, w, h, &shift, &r, NULL);
    CHECK(r.differing == 1 && r.max_channel_diff == 9, "isolated pixel forgiven: %ld", r.differing);
    CHECK(cpdio_diff(a, b, w, h, &bad, &r, NULL).code == CPD_ERR_INPUT, "shift 2 accepted");
    free(a);
    free(b);
}

/* ---- 8. diff, command ---- */

/* run `curiepend diff ...` (CPD_EXE; argv[0] = "diff") with stdout and stderr
 * captured into out (both); returns its exit status, -1 when it did not exit */
static int run_diff(char *out, size_t outn, int argc, const char **argv)
{
    const char *cap = tpath("diff_out.txt");
    fflush(stdout);
    fflush(stderr);
    pid_t pid = fork();
    if (pid == 0) {
        int fd = open(cap, O_WRONLY | O_CREAT | O_TRUNC, 0666);
        dup2(fd, 1);
        dup2(fd, 2);
        close(fd);
        const char *args[64] = { CPD_EXE };
        for (int i = 0; i < argc && i < 62; i++)
            args[i + 1] = argv[i];
        execv(CPD_EXE, (char **)args);
        _exit(127);
    }
    int status = 0;
    if (pid < 0 || waitpid(pid, &status, 0) != pid || !WIFEXITED(status))
        return -1;
    size_t n;
    uint8_t *b = slurp(cap, &n);
    snprintf(out, outn, "%.*s", (int)n, b ? (const char *)b : "");
    free(b);
    return WEXITSTATUS(status);
}

#define RUN_DIFF(out, ...)                                                                     \
    run_diff(out, sizeof out, (int)(sizeof((const char *[]){ __VA_ARGS__ }) / sizeof(char *)), \
             (const char *[]){ __VA_ARGS__ })

static void test_diff_main(void)
{
    const int w = 100, h = 100; /* 10000 pixels: --tolerant allows exactly 1 */
    uint8_t *a = smooth_rgba(w, h), *b = malloc((size_t)w * h * 4);
    char pa[1100], pb[1100], pc[1100], pd[1100], pe[1100], out[4096];
    snprintf(pa, sizeof pa, "%s", tpath("A.png"));
    snprintf(pb, sizeof pb, "%s", tpath("B.png"));
    snprintf(pc, sizeof pc, "%s", tpath("C.png"));
    snprintf(pd, sizeof pd, "%s", tpath("D.png"));
    snprintf(pe, sizeof pe, "%s", tpath("E_small.png"));
    cpdio_png_write(pa, a, w, h, NULL);
    /* same pixels, other bytes: level 9 / all filters */
    cpdio_png_opts o9 = { .level = 9, .filter = 2 };
    cpdio_png_write(pb, a, w, h, &o9);

    int rc = RUN_DIFF(out, "diff", pa, pb);
    CHECK(rc == 0 && strstr(out, "differing_pixels=0 (0.0000%) max_channel_diff=0 psnr_db=inf"),
          "same pixels, other bytes: rc %d '%s'", rc, out);
    printf("diff same pixels: %s", out);

    /* one pixel off by 3 */
    memcpy(b, a, (size_t)w * h * 4);
    b[4 * 5050] = (uint8_t)(a[4 * 5050] >= 128 ? a[4 * 5050] - 3 : a[4 * 5050] + 3);
    cpdio_png_write(pc, b, w, h, NULL);
    rc = RUN_DIFF(out, "diff", pa, pc);
    CHECK(rc == 1 && strstr(out, "differing_pixels=1 (0.0100%) max_channel_diff=3 psnr_db="),
          "one off: rc %d '%s'", rc, out);
    printf("diff one pixel: %s", out);
    rc = RUN_DIFF(out, "diff", pa, pc, "--tolerance", "3");
    CHECK(rc == 0, "--tolerance 3: rc %d '%s'", rc, out);
    rc = RUN_DIFF(out, "diff", "--tolerance=2", pa, pc);
    CHECK(rc == 1, "--tolerance=2: rc %d '%s'", rc, out);
    rc = RUN_DIFF(out, "diff", pa, pc, "--max-fraction", "0.0001");
    CHECK(rc == 0, "--max-fraction 0.0001 with 1 of 10000: rc %d '%s'", rc, out);
    rc = RUN_DIFF(out, "diff", pa, pc, "--tolerant");
    CHECK(rc == 0, "--tolerant, 1 pixel of 10000 off by 3: rc %d '%s'", rc, out);

    /* --tolerant: two pixels off by 3 is more than 0.01 %; many off by 2 is fine */
    b[4 * 7000 + 2] = (uint8_t)(a[4 * 7000 + 2] >= 128 ? a[4 * 7000 + 2] - 3 : a[4 * 7000 + 2] + 3);
    cpdio_png_write(pd, b, w, h, NULL);
    rc = RUN_DIFF(out, "diff", pa, pd, "--tolerant");
    CHECK(rc == 1 && strstr(out, "differing_pixels=2 "), "--tolerant, 2 pixels off by 3: rc %d '%s'", rc,
          out);
    memcpy(b, a, (size_t)w * h * 4);
    for (int i = 0; i < w * h; i += 3)
        b[4 * i + 1] = (uint8_t)(a[4 * i + 1] >= 128 ? a[4 * i + 1] - 2 : a[4 * i + 1] + 2);
    cpdio_png_write(pd, b, w, h, NULL);
    rc = RUN_DIFF(out, "diff", pa, pd, "--tolerant");
    CHECK(rc == 0 && strstr(out, "max_channel_diff=2"), "--tolerant, a third off by 2: rc %d '%s'", rc, out);
    rc = RUN_DIFF(out, "diff", pa, pd);
    CHECK(rc == 1, "exact, a third off by 2: rc %d '%s'", rc, out);

    /* --out: the diff image */
    const char *dimg = tpath("D_diff.png");
    rc = RUN_DIFF(out, "diff", pa, pc, "--out", dimg);
    uint8_t *dp = NULL;
    int dw = 0, dh = 0;
    CHECK(rc == 1 && cpdio_png_read(dimg, &dp, &dw, &dh).code == CPD_OK && dw == w && dh == h, "--out: rc %d",
          rc);
    if (dp && dw == w && dh == h) {
        CHECK(dp[4 * 5050] >= 128 && dp[4 * 5050 + 1] == 0 && dp[4 * 5050 + 2] == 0,
              "differing pixel not red");
        CHECK(dp[0] == dp[1] && dp[1] == dp[2] && dp[0] <= 102, "matching pixel not dim gray");
    }
    free(dp);

    /* errors: exit 2 */
    cpdio_png_write(pe, a, 50, 40, NULL);
    rc = RUN_DIFF(out, "diff", pa, pe);
    CHECK(rc == 2 && strstr(out, "100x100") && strstr(out, "50x40"), "sizes differ: rc %d '%s'", rc, out);
    printf("diff sizes: %s", out);
    rc = RUN_DIFF(out, "diff", pa, tpath("text.png"));
    CHECK(rc == 2 && strstr(out, "not a PNG"), "not a PNG: rc %d '%s'", rc, out);
    rc = RUN_DIFF(out, "diff", pa, tpath("nope.png"));
    CHECK(rc == 2 && strstr(out, "nope.png"), "missing: rc %d '%s'", rc, out);
    rc = RUN_DIFF(out, "diff", pa, tpath("cut.png"));
    CHECK(rc == 2, "truncated: rc %d '%s'", rc, out);
    rc = RUN_DIFF(out, "diff", pa, pb, "--bogus");
    CHECK(rc == 2 && strstr(out, "--bogus"), "bad option: rc %d '%s'", rc, out);
    rc = RUN_DIFF(out, "diff", pa, pb, "--tolerance", "abc");
    CHECK(rc == 2, "--tolerance abc: rc %d", rc);
    rc = RUN_DIFF(out, "diff", pa, pb, "--tolerance", "256");
    CHECK(rc == 2, "--tolerance 256: rc %d", rc);
    rc = RUN_DIFF(out, "diff", pa, pb, "--max-fraction", "2");
    CHECK(rc == 2, "--max-fraction 2: rc %d", rc);
    rc = RUN_DIFF(out, "diff", pa, pb, "--tolerance");
    CHECK(rc == 2, "--tolerance without value: rc %d", rc);
    rc = RUN_DIFF(out, "diff", pa);
    CHECK(rc == 2, "one file: rc %d", rc);
    rc = RUN_DIFF(out, "diff", pa, pb, pc);
    CHECK(rc == 2, "three files: rc %d", rc);
    char nodir_out[1100];
    snprintf(nodir_out, sizeof nodir_out, "%s/no_such_dir/d.png", tmpdir);
    rc = RUN_DIFF(out, "diff", pa, pc, "--out", nodir_out);
    CHECK(rc == 2, "--out into a missing directory: rc %d '%s'", rc, out);
    rc = RUN_DIFF(out, "diff", "--help");
    CHECK(rc == 0 && strstr(out, "usage") && strstr(out, "Mesa") && strstr(out, "--tolerant"),
          "--help: rc %d", rc);
    free(a);
    free(b);
}

int main(void)
{
    snprintf(tmpdir, sizeof tmpdir, "%s", CPD_TEST_TMP);
    mkdir(tmpdir, 0777);
    clean_tmpdir();
    test_roundtrip();
    test_bytes();
    test_encoders();
    test_read_formats();
    test_read_errors();
    test_read_cap();
    test_write_failures();
    test_queue();
    test_diff_api();
    test_diff_shift();
    test_diff_main();
    return check_exit("test_png");
}
