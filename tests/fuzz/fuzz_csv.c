/* libFuzzer target: the CSV reader of `curiepend plot` (cpdio_trace_read_mem).
 * Invariants: success gives at least 2 rows of finite numbers in every wanted column;
 * failure leaves the columns freed and a message of one printable line (an escaped
 * excerpt of bad input, never raw bytes). */
#include <math.h>

#include "curiepend/trace_read.h"
#include "fuzz_util.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char *const names[] = { "theta_deg", "omega_rad_s" };
    cpdio_trace_columns tc;
    cpd_status st = cpdio_trace_read_mem((const char *)data, size, "fuzz.csv", names, 2, &tc);
    if (st.code) {
        FUZZ_REQUIRE(tc.n == 0 && tc.v[0] == NULL, "failure left %ld rows", tc.n);
        FUZZ_REQUIRE(fuzz_printable(st.msg), "message not one printable line: %s", st.msg);
        return 0;
    }
    FUZZ_REQUIRE(tc.n >= 2 && tc.nwant == 3, "%ld rows, %d columns", tc.n, tc.nwant);
    for (int k = 0; k < tc.nwant; k++)
        for (long i = 0; i < tc.n; i++)
            FUZZ_REQUIRE(isfinite(tc.v[k][i]), "column %d row %ld not finite", k, i);
    cpdio_trace_columns_free(&tc);
    return 0;
}
