#include "cli.h"

#include "curiepend/scenario_ini.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const cpd_opt *find_opt(const cpd_opt *opts, int nopts, const char *name, size_t len)
{
    for (int i = 0; i < nopts; i++)
        if (strlen(opts[i].name) == len && strncmp(opts[i].name, name, len) == 0)
            return &opts[i];
    return NULL;
}

static cpd_status add_set(cpd_cli *cli, const char *value)
{
    if (cli->nsets >= CPD_CLI_MAX_SETS)
        return cpd_error(CPD_ERR_INPUT, "too many --set options (at most %d)", CPD_CLI_MAX_SETS);
    cli->sets[cli->nsets++] = value;
    return cpd_ok();
}

cpd_status cpd_cli_parse(int argc, char **argv, const cpd_opt *opts, int nopts, cpd_cli *cli)
{
    memset(cli, 0, sizeof *cli);
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            cli->help = 1;
            continue;
        }
        if (strncmp(a, "--", 2) != 0 || strcmp(a, "--") == 0) {
            if (cli->scenario_path)
                return cpd_error(CPD_ERR_INPUT, "%s: unexpected argument '%s' (the scenario is already '%s')",
                                 argv[0], a, cli->scenario_path);
            cli->scenario_path = a;
            continue;
        }
        const char *eq = strchr(a, '=');
        const size_t len = eq ? (size_t)(eq - a) : strlen(a);
        const char *inline_value = eq ? eq + 1 : NULL;
        if (len == 5 && strncmp(a, "--set", 5) == 0) {
            const char *v = inline_value;
            if (!v) {
                if (i + 1 >= argc)
                    return cpd_error(CPD_ERR_INPUT, "--set needs section.key=value");
                v = argv[++i];
            }
            cpd_status st = add_set(cli, v);
            if (st.code)
                return st;
            continue;
        }
        const cpd_opt *o = find_opt(opts, nopts, a, len);
        if (!o)
            return cpd_error(CPD_ERR_INPUT, "%s: unknown option '%.*s' (see 'curiepend %s --help')", argv[0],
                             (int)len, a, argv[0]);
        if (o->kind == CPD_OPT_FLAG) {
            if (inline_value)
                return cpd_error(CPD_ERR_INPUT, "%s takes no value", o->name);
            *o->flag = 1;
        } else {
            const char *v = inline_value;
            if (!v) {
                if (i + 1 >= argc)
                    return cpd_error(CPD_ERR_INPUT, "%s needs a value", o->name);
                v = argv[++i];
            }
            *o->value = v;
        }
    }
    return cpd_ok();
}

cpd_status cpd_cli_scenario(const cpd_cli *cli, cpd_scenario *sc)
{
    cpd_scenario_defaults(sc);
    if (cli->scenario_path) {
        cpd_status st = cpdio_scenario_load(sc, cli->scenario_path);
        if (st.code)
            return st;
    }
    for (int i = 0; i < cli->nsets; i++) {
        cpd_status st = cpd_scenario_set(sc, cli->sets[i], "--set");
        if (st.code)
            return st;
    }
    return cpd_scenario_validate(sc);
}

cpd_status cpd_cli_model(const cpd_cli *cli, cpd_model *m)
{
    cpd_scenario sc;
    cpd_status st = cpd_cli_scenario(cli, &sc);
    if (st.code) {
        memset(m, 0, sizeof *m);
        return st;
    }
    st = cpd_model_create(&sc, m);
    if (st.code)
        cpd_model_destroy(m);
    return st;
}

cpd_status cpd_cli_double(const char *opt, const char *text, double *out)
{
    char *end = NULL;
    const double v = strtod(text, &end);
    if (end == text || *end != '\0' || !isfinite(v))
        return cpd_error(CPD_ERR_INPUT, "%s %s: not a finite number", opt, text);
    *out = v;
    return cpd_ok();
}

cpd_status cpd_cli_double_list(const char *opt, const char *text, double *out, int max, int *n)
{
    char buf[1024];
    if (strlen(text) >= sizeof buf)
        return cpd_error(CPD_ERR_INPUT, "%s: list too long", opt);
    snprintf(buf, sizeof buf, "%s", text);
    *n = 0;
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        if (*n >= max)
            return cpd_error(CPD_ERR_INPUT, "%s: at most %d values", opt, max);
        cpd_status st = cpd_cli_double(opt, tok, &out[*n]);
        if (st.code)
            return st;
        (*n)++;
    }
    if (*n == 0)
        return cpd_error(CPD_ERR_INPUT, "%s '%s': empty list", opt, text);
    return cpd_ok();
}

int cpd_cli_fail(const char *cmd, cpd_status st)
{
    fprintf(stderr, "curiepend %s: error: %s\n", cmd, st.msg);
    return st.code ? st.code : 1;
}
