/* libFuzzer target: the scenario INI loader (cpdio_scenario_load).
 * Invariants: a failed load leaves the scenario byte-for-byte unchanged and says why;
 * an accepted scenario writes (cpd_scenario_write) and reads back to the same text. */
#include "curiepend/scenario_ini.h"
#include "fuzz_util.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[256], path2[256];
    cpd_scenario sc, before;
    cpd_scenario_defaults(&sc);
    memcpy(&before, &sc, sizeof sc);
    cpd_status st = cpdio_scenario_load(&sc, fuzz_file("scenario", path, sizeof path, data, size));
    if (st.code) {
        FUZZ_REQUIRE(memcmp(&sc, &before, sizeof sc) == 0, "failed load changed the scenario: %s", st.msg);
        FUZZ_REQUIRE(st.msg[0] != '\0', "an error without a message");
        return 0;
    }
    (void)cpd_scenario_validate(&sc); /* any verdict, but no crash */
    size_t n1 = 0, n2 = 0;
    char *t1 = fuzz_scenario_text(&sc, &n1);
    cpd_scenario back;
    cpd_scenario_defaults(&back);
    st = cpdio_scenario_load(&back, fuzz_file("scenario_back", path2, sizeof path2, (const uint8_t *)t1, n1));
    FUZZ_REQUIRE(!st.code, "the written scenario does not read back: %s", st.msg);
    char *t2 = fuzz_scenario_text(&back, &n2);
    FUZZ_REQUIRE(n1 == n2 && memcmp(t1, t2, n1) == 0, "written and read back differ:\n%s\n---\n%s", t1, t2);
    free(t1);
    free(t2);
    return 0;
}
