/* libFuzzer target: the --set parser (cpd_scenario_set), one "section.key=value".
 * Invariants: a refused override leaves the scenario unchanged and says why in one
 * printable line; an accepted one writes and reads back to the same text. --set checks
 * the mesh-size product only in cpd_scenario_validate (the three counts may arrive in
 * any order), while the loader checks it at each mesh line; so a scenario that fails
 * validation may be refused on reading back, but if it reads back it must be the same. */
#include "curiepend/scenario_ini.h"
#include "fuzz_util.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    FUZZ_REQUIRE(text != NULL, "malloc");
    memcpy(text, data, size);
    text[size] = '\0';
    cpd_scenario sc, before;
    cpd_scenario_defaults(&sc);
    memcpy(&before, &sc, sizeof sc);
    cpd_status st = cpd_scenario_set(&sc, text, "--set");
    free(text);
    if (st.code) {
        FUZZ_REQUIRE(memcmp(&sc, &before, sizeof sc) == 0, "refused override changed the scenario: %s",
                     st.msg);
        FUZZ_REQUIRE(st.msg[0] != '\0', "an error without a message");
        return 0;
    }
    const int valid = cpd_scenario_validate(&sc).code == 0;
    size_t n1 = 0, n2 = 0;
    char *t1 = fuzz_scenario_text(&sc, &n1);
    char path[256];
    cpd_scenario back;
    cpd_scenario_defaults(&back);
    st = cpdio_scenario_load(&back, fuzz_file("set_back", path, sizeof path, (const uint8_t *)t1, n1));
    if (st.code) {
        FUZZ_REQUIRE(!valid, "the written valid scenario does not read back: %s", st.msg);
        free(t1);
        return 0;
    }
    char *t2 = fuzz_scenario_text(&back, &n2);
    FUZZ_REQUIRE(n1 == n2 && memcmp(t1, t2, n1) == 0, "written and read back differ");
    free(t1);
    free(t2);
    return 0;
}
