/* Command-line parsing shared by the subcommands: one optional SCENARIO path,
 * repeatable --set section.key=value, and a per-command table of options. */
#ifndef CPD_CLI_H
#define CPD_CLI_H

#include "curiepend/model.h"
#include "curiepend/scenario.h"
#include "curiepend/status.h"

typedef enum { CPD_OPT_FLAG, CPD_OPT_STRING } cpd_opt_kind;

typedef struct cpd_opt {
    const char *name; /* "--out" */
    cpd_opt_kind kind;
    int *flag;          /* CPD_OPT_FLAG: set to 1 */
    const char **value; /* CPD_OPT_STRING: the argument */
} cpd_opt;

#define CPD_CLI_MAX_SETS 512

typedef struct cpd_cli {
    const char *scenario_path; /* NULL = built-in defaults */
    int nsets;
    const char *sets[CPD_CLI_MAX_SETS]; /* "section.key=value" */
    int help;
} cpd_cli;

/* Parse argv[1..argc-1] (argv[0] is the subcommand name). */
cpd_status cpd_cli_parse(int argc, char **argv, const cpd_opt *opts, int nopts, cpd_cli *cli);

/* Defaults, then the file, then every --set in order, then validation. */
cpd_status cpd_cli_scenario(const cpd_cli *cli, cpd_scenario *sc);

/* The scenario as cpd_cli_scenario, then the derived model; on failure nothing is
 * left to free. */
cpd_status cpd_cli_model(const cpd_cli *cli, cpd_model *m);

/* Parse a comma-separated list of finite doubles ("0.01,0.015,0.02"). */
cpd_status cpd_cli_double_list(const char *opt, const char *text, double *out, int max, int *n);

/* Parse one finite double for option opt. */
cpd_status cpd_cli_double(const char *opt, const char *text, double *out);

/* Print an error status as "curiepend: message" on stderr and return its code. */
int cpd_cli_fail(const char *cmd, cpd_status st);

#endif
