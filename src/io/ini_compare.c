/* INI comparisons of run folders (curiepend/ini_compare.h). */
#include "curiepend/ini_compare.h"

#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "curiepend/scenario.h"
#include "curiepend/scenario_ini.h"

/* "section.key = value" -> key and value */
static void split_key_text(const char *text, char *key, size_t nk, char *value, size_t nv)
{
    const char *eq = strstr(text, " = ");
    if (!eq) {
        snprintf(key, nk, "%s", text);
        value[0] = '\0';
        return;
    }
    snprintf(key, nk, "%.*s", (int)(eq - text), text);
    snprintf(value, nv, "%s", eq + 3);
}

cpd_status cpdio_ini_compare_scenario(const char *a, const char *b, cpdio_ini_scenario_diff *r)
{
    memset(r, 0, sizeof *r);
    cpd_scenario sa, sb;
    cpd_scenario_defaults(&sa);
    cpd_scenario_defaults(&sb);
    cpd_status st = cpdio_scenario_load(&sa, a);
    if (st.code == CPD_OK)
        st = cpdio_scenario_load(&sb, b);
    if (st.code)
        return st;
    r->nkeys = cpd_scenario_key_count();
    for (int i = 0; i < r->nkeys; i++) {
        char ta[256], tb[256];
        cpd_scenario_key_text(&sa, i, ta, sizeof ta);
        cpd_scenario_key_text(&sb, i, tb, sizeof tb);
        if (strcmp(ta, tb) == 0)
            continue;
        if (r->nstored < CPDIO_INI_MAX_CHANGES) {
            cpdio_ini_change *c = &r->changes[r->nstored++];
            char dummy[96];
            split_key_text(ta, c->key, sizeof c->key, c->a, sizeof c->a);
            split_key_text(tb, dummy, sizeof dummy, c->b, sizeof c->b);
        }
        r->nchanged++;
    }
    return cpd_ok();
}

/* s without leading and trailing blanks (in place) */
static char *trim(char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    size_t n = strlen(s);
    while (n > 0 && isspace((unsigned char)s[n - 1]))
        s[--n] = '\0';
    return s;
}

cpd_status cpdio_ini_value(const char *path, const char *section, const char *key, char *value, size_t n)
{
    value[0] = '\0';
    FILE *f = fopen(path, "r");
    if (!f)
        return cpd_error(CPD_ERR_RUNTIME, "reading '%s': %s", path, strerror(errno));
    char line[1024], cur[128] = "";
    while (fgets(line, sizeof line, f)) {
        char *s = trim(line);
        if (*s == '[') {
            char *close = strchr(s, ']');
            snprintf(cur, sizeof cur, "%.*s", close ? (int)(close - s - 1) : 0, s + 1);
            continue;
        }
        char *eq = strchr(s, '=');
        if (!eq || *s == ';' || *s == '#')
            continue;
        *eq = '\0';
        if (strcmp(cur, section) == 0 && strcmp(trim(s), key) == 0) {
            snprintf(value, n, "%s", trim(eq + 1));
            break;
        }
    }
    int err = ferror(f);
    fclose(f);
    if (err)
        return cpd_error(CPD_ERR_RUNTIME, "reading '%s': read error", path);
    return cpd_ok();
}
