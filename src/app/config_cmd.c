/* `curiepend config`: the effective scenario plus its [derived] section. */
#include <stdio.h>

#include "cli.h"
#include "commands.h"
#include "curiepend/model.h"
#include "preflight.h"

int cpd_cmd_config(int argc, char **argv)
{
    cpd_cli cli;
    cpd_status st = cpd_cli_parse(argc, argv, NULL, 0, &cli);
    if (st.code)
        return cpd_cli_fail("config", st);
    if (cli.help) {
        printf("usage: curiepend config [SCENARIO.ini] [--set section.key=value ...]\n\n"
               "Prints the effective scenario (defaults, then the file, then every --set) as a valid\n"
               "scenario file, followed by a [derived] section (L, inertia, magnet centre, nodes, ...)\n"
               "that is skipped when the file is read back.\n");
        return 0;
    }
    cpd_model m;
    st = cpd_cli_model(&cli, &m);
    if (st.code)
        return cpd_cli_fail("config", st);
    /* what `run` would refuse before its first file, config refuses too */
    const cpd_preflight_opts pre = { .frames = cpdr_available(), .out_dir = NULL, .cmd = "config" };
    st = cpd_preflight(&m, &pre);
    if (st.code) {
        cpd_model_destroy(&m);
        return cpd_cli_fail("config", st);
    }
    cpd_scenario_write(&m.sc, stdout);
    cpd_model_write_derived(&m, stdout);
    cpd_model_destroy(&m);
    return fflush(stdout) == 0 ? 0 : 1;
}
