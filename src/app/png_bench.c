/* `curiepend bench --png` (png_bench.h). */
#include "png_bench.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "curiepend/png_read.h"
#include "curiepend/png_write.h"

typedef struct png_setting_row {
    const char *name;
    cpdio_png_opts o;
    cpdio_png_tuning t;
} png_setting_row;

/* the candidates: zlib strategies, filters, window, memory, IDAT buffer at
 * level 1 through libpng; libdeflate's levels (filter NONE) */
static const png_setting_row rows[] = {
    { "libpng L1 NONE (frames before)", { 1, 0 }, { .encoder = CPDIO_PNG_ENCODER_LIBPNG } },
    { "libpng L1 NONE Z_DEFAULT_STRATEGY", { 1, 0 }, { .strategy = CPDIO_PNG_STRATEGY_DEFAULT } },
    { "libpng L1 NONE Z_FILTERED", { 1, 0 }, { .strategy = CPDIO_PNG_STRATEGY_FILTERED } },
    { "libpng L1 NONE Z_RLE", { 1, 0 }, { .strategy = CPDIO_PNG_STRATEGY_RLE } },
    { "libpng L1 SUB", { 1, 3 }, { 0 } },
    { "libpng L1 UP", { 1, 1 }, { 0 } },
    { "libpng L1 PAETH", { 1, 4 }, { 0 } },
    { "libpng L1 adaptive (all filters)", { 1, 2 }, { 0 } },
    { "libpng L1 UP Z_RLE", { 1, 1 }, { .strategy = CPDIO_PNG_STRATEGY_RLE } },
    { "libpng L1 NONE window 2^9", { 1, 0 }, { .window_bits = 9 } },
    { "libpng L1 NONE window 2^12", { 1, 0 }, { .window_bits = 12 } },
    { "libpng L1 NONE mem level 1", { 1, 0 }, { .mem_level = 1 } },
    { "libpng L1 NONE mem level 9", { 1, 0 }, { .mem_level = 9 } },
    { "libpng L1 NONE IDAT buffer 8 KiB", { 1, 0 }, { .idat_bytes = 8192 } },
    { "libpng L1 NONE IDAT buffer 1 MiB", { 1, 0 }, { .idat_bytes = 1 << 20 } },
    { "libpng L2 NONE", { 2, 0 }, { .encoder = CPDIO_PNG_ENCODER_LIBPNG } },
    { "libpng L6 adaptive", { 6, 2 }, { 0 } },
    { "libdeflate L0 (stored)", { 0, 0 }, { 0 } },
    { "libdeflate L1 (frames now)", { 1, 0 }, { 0 } },
    { "libdeflate L2", { 2, 0 }, { 0 } },
    { "libdeflate L3", { 3, 0 }, { 0 } },
    { "libdeflate L4", { 4, 0 }, { 0 } },
    { "libdeflate L6", { 6, 0 }, { 0 } },
    { "libdeflate L9", { 9, 0 }, { 0 } },
};
#define NROWS ((int)(sizeof rows / sizeof rows[0]))
#define CHECK_EVERY 10 /* decode every setting's bytes of every 10th frame */

struct cpd_png_bench {
    char path[4096];
    int w, h, frames;
    double cpu_s[NROWS];
    double bytes[NROWS];
    long checked, differ;
};

static double thread_cpu_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

cpd_status cpd_png_bench_create(const char *dir, cpd_png_bench **out)
{
    *out = calloc(1, sizeof **out);
    if (!*out)
        return cpd_error(CPD_ERR_RUNTIME, "bench --png: out of memory");
    snprintf((*out)->path, sizeof(*out)->path, "%s/encoded.png", dir);
    return cpd_ok();
}

/* the bytes decode to the frame (png_read.c, libpng) */
static cpd_status check_lossless(cpd_png_bench *b, const uint8_t *png, size_t len, const uint8_t *rgba, int w,
                                 int h)
{
    uint8_t *back = NULL;
    int bw = 0, bh = 0;
    cpd_status st = cpdio_png_write_bytes(b->path, png, len);
    if (!st.code)
        st = cpdio_png_read(b->path, &back, &bw, &bh);
    if (!st.code) {
        b->checked++;
        b->differ += bw != w || bh != h || memcmp(back, rgba, (size_t)w * (size_t)h * 4) != 0;
    }
    free(back);
    remove(b->path);
    return st;
}

cpd_status cpd_png_bench_frame(cpd_png_bench *b, const uint8_t *rgba, int w, int h)
{
    b->w = w, b->h = h;
    const int check = b->frames % CHECK_EVERY == 0;
    for (int j = 0; j < NROWS; j++) {
        const int i = (j + b->frames) % NROWS; /* a rotating order */
        uint8_t *png = NULL;
        size_t len = 0;
        const double t0 = thread_cpu_s();
        cpd_status st = cpdio_png_encode_tuned(rgba, w, h, &rows[i].o, &rows[i].t, &png, &len);
        b->cpu_s[i] += thread_cpu_s() - t0;
        b->bytes[i] += (double)len;
        if (!st.code && check)
            st = check_lossless(b, png, len, rgba, w, h);
        free(png);
        if (st.code)
            return cpd_error(st.code, "bench --png, %s: %s", rows[i].name, st.msg);
    }
    b->frames++;
    return cpd_ok();
}

void cpd_png_bench_print(cpd_png_bench *b)
{
    if (b->frames == 0)
        return;
    const double n = b->frames, ref_ms = 1e3 * b->cpu_s[0] / n, ref_kb = b->bytes[0] / n / 1024.0;
    printf("PNG encoders on %d frames of %d x %d (thread CPU per frame; every setting of every %dth frame "
           "decoded: %ld checked, %ld differ from the drawn pixels)\n",
           b->frames, b->w, b->h, CHECK_EVERY, b->checked, b->differ);
    printf("  %-36s %9s %9s %9s %9s\n", "setting", "ms CPU", "x before", "KB", "x before");
    for (int i = 0; i < NROWS; i++) {
        const double ms = 1e3 * b->cpu_s[i] / n, kb = b->bytes[i] / n / 1024.0;
        printf("  %-36s %9.2f %9.2f %9.1f %9.2f\n", rows[i].name, ms, ms / ref_ms, kb, kb / ref_kb);
    }
    memset(b->cpu_s, 0, sizeof b->cpu_s);
    memset(b->bytes, 0, sizeof b->bytes);
    b->frames = 0, b->checked = 0, b->differ = 0;
}

void cpd_png_bench_destroy(cpd_png_bench *b)
{
    free(b);
}
