/* libFuzzer target: the PNG reader (cpdio_png_read, the input of `curiepend diff`).
 * Invariants: success gives 0 < w, h and w * h within the default pixel cap, with
 * w * h * 4 readable bytes; failure gives NULL, 0 x 0 and a message. No allocation
 * beyond the cap (run with -rss_limit_mb=2048 -malloc_limit_mb=1100). */
#include "curiepend/png_read.h"
#include "fuzz_util.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[256];
    uint8_t *rgba = NULL;
    int w = -1, h = -1;
    cpd_status st = cpdio_png_read(fuzz_file("png", path, sizeof path, data, size), &rgba, &w, &h);
    if (st.code) {
        FUZZ_REQUIRE(rgba == NULL && w == 0 && h == 0, "failure left %dx%d, %p", w, h, (void *)rgba);
        FUZZ_REQUIRE(st.msg[0] != '\0', "an error without a message");
        return 0;
    }
    FUZZ_REQUIRE(rgba && w > 0 && h > 0 && (long long)w * h <= CPDIO_PNG_MAX_PIXELS_DEFAULT, "%dx%d", w, h);
    unsigned sum = 0;
    for (size_t i = 0; i < (size_t)w * (size_t)h * 4; i++)
        sum += rgba[i];
    free(rgba);
    return (int)(sum & 0); /* the loop reads every byte (ASan checks the bounds) */
}
