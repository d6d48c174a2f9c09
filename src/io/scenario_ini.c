/* Scenario INI files (docs/model.md §8): the only libinih user. The key
 * table, parsing of single values and validation stay in the core
 * (curiepend/scenario.h); this module only reads files line by line and names
 * FILE:LINE in every error. A failed load leaves the scenario unchanged. */
#include "curiepend/scenario_ini.h"

#include <ini.h>

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_FILE_BYTES (1L << 20) /* a scenario is a few kB; refuse anything larger */

typedef struct load_ctx {
    cpd_scenario sc; /* working copy, committed on success */
    const char *path;
    const char *buf; /* whole file */
    size_t len, pos;
    int line;     /* lines handed to inih = the line being parsed */
    int err_line; /* first error seen by the reader or handler, 0 = none */
    char err[sizeof(((cpd_status *)0)->msg)];
    int *set_line;           /* line each key was set on, 0 = not in this file (nkeys) */
    int mesh_key, mesh_line; /* last mesh key set, for the combination message */
} load_ctx;

/* Record the first error: "FILE:LINE: section.key = value: why". */
static void load_fail(load_ctx *c, const char *section, const char *key, const char *value, const char *why)
{
    if (c->err_line)
        return;
    c->err_line = c->line;
    char name[160];
    snprintf(name, sizeof name, "%s%s%s", section, section[0] ? "." : "", key);
    snprintf(c->err, sizeof c->err, "%s:%d: %s = %s: %s", c->path, c->line, name, value, why);
}

/* inih reader over the in-memory file: one line per call, so c->line is exact.
 * Leading blanks are dropped so that an indented line is an ordinary line, not
 * an inih multi-line continuation of the previous value. */
static char *reader(char *str, int num, void *stream)
{
    load_ctx *c = stream;
    if (c->pos >= c->len)
        return NULL;
    const char *start = c->buf + c->pos;
    const char *nl = memchr(start, '\n', c->len - c->pos);
    size_t linelen = nl ? (size_t)(nl - start) : c->len - c->pos;
    c->pos += linelen + (nl ? 1 : 0);
    c->line++;
    while (linelen > 0 && (*start == ' ' || *start == '\t'))
        start++, linelen--;
    if (memchr(start, '\0', linelen) && !c->err_line) {
        c->err_line = c->line;
        snprintf(c->err, sizeof c->err, "%s:%d: malformed line (contains a NUL byte)", c->path, c->line);
        linelen = 0;
    } else if (num < 3 || linelen > (size_t)num - 3) {
        if (!c->err_line) {
            c->err_line = c->line;
            snprintf(c->err, sizeof c->err, "%s:%d: line too long (more than %d characters)", c->path,
                     c->line, num - 3);
        }
        linelen = 0;
    }
    memcpy(str, start, linelen);
    str[linelen] = '\n';
    str[linelen + 1] = '\0';
    return str;
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
    load_ctx *c = user;
    char why[400];
    if (c->err_line || strcmp(section, CPD_SCENARIO_DERIVED_SECTION) == 0)
        return 1; /* first error wins; [derived] is output only (docs/model.md §8) */
    if (name[0] == '\0') {
        load_fail(c, "", "", value, "malformed line (no key before '=')");
        return 0;
    }
    if (section[0] == '\0') {
        char hint[128];
        cpd_scenario_suggest_key(hint, sizeof hint, "", name);
        snprintf(why, sizeof why, "key outside any [section]%s", hint);
        load_fail(c, "", name, value, why);
        return 0;
    }
    int i = cpd_scenario_key_index(section, name, why, sizeof why);
    if (i < 0) {
        load_fail(c, section, name, value, why);
        return 0;
    }
    if (c->set_line[i]) {
        snprintf(why, sizeof why, "duplicate key (already set on line %d)", c->set_line[i]);
        load_fail(c, section, name, value, why);
        return 0;
    }
    c->set_line[i] = c->line;
    if (!cpd_scenario_key_apply(&c->sc, i, value, why, sizeof why)) {
        load_fail(c, section, name, value, why);
        return 0;
    }
    if (cpd_scenario_key_is_mesh(i))
        c->mesh_key = i, c->mesh_line = c->line;
    return 1;
}

/* The text of line `line` (1-based) of buf, trimmed, for quoting. */
static void quote_line(char *out, size_t n, const char *buf, size_t len, int line)
{
    size_t pos = 0;
    for (int l = 1; l < line && pos < len; l++) {
        const char *nl = memchr(buf + pos, '\n', len - pos);
        pos = nl ? (size_t)(nl - buf) + 1 : len;
    }
    const char *s = buf + pos;
    size_t sl = 0;
    while (pos + sl < len && s[sl] != '\n' && s[sl] != '\r' && s[sl] != '\0')
        sl++;
    while (sl > 0 && (*s == ' ' || *s == '\t'))
        s++, sl--;
    if (sl > 80)
        sl = 80;
    snprintf(out, n, "%.*s", (int)sl, s);
}

/* Read the whole file (small) into a malloc'ed buffer. */
static cpd_status read_file(const char *path, char **out, size_t *outlen)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return cpd_error(CPD_ERR_INPUT, "%s: cannot open scenario: %s", path, strerror(errno));
    char *buf = malloc((size_t)MAX_FILE_BYTES + 1);
    if (!buf) {
        fclose(f);
        return cpd_error(CPD_ERR_RUNTIME, "%s: out of memory", path);
    }
    size_t len = fread(buf, 1, (size_t)MAX_FILE_BYTES + 1, f);
    int err = ferror(f) ? errno : 0;
    fclose(f);
    if (err) {
        free(buf);
        return cpd_error(CPD_ERR_INPUT, "%s: cannot read scenario: %s", path, strerror(err));
    }
    if (len > (size_t)MAX_FILE_BYTES) {
        free(buf);
        return cpd_error(CPD_ERR_INPUT, "%s: not a scenario (larger than %ld bytes)", path, MAX_FILE_BYTES);
    }
    *out = buf;
    *outlen = len;
    return cpd_ok();
}

cpd_status cpdio_scenario_load(cpd_scenario *sc, const char *path)
{
    if (!path || !path[0])
        return cpd_error(CPD_ERR_INPUT, "scenario: empty file name");
    load_ctx *c = calloc(1, sizeof *c);
    if (!c)
        return cpd_error(CPD_ERR_RUNTIME, "%s: out of memory", path);
    char *buf = NULL;
    cpd_status st = read_file(path, &buf, &c->len);
    if (st.code) {
        free(c);
        return st;
    }
    c->set_line = calloc((size_t)cpd_scenario_key_count(), sizeof *c->set_line);
    if (!c->set_line) {
        free(buf);
        free(c);
        return cpd_error(CPD_ERR_RUNTIME, "%s: out of memory", path);
    }
    c->sc = *sc;
    c->path = path;
    c->buf = buf;
    int rc = ini_parse_stream(reader, c, handler, c);
    if (rc > 0 && (c->err_line == 0 || rc < c->err_line)) {
        /* an earlier line inih could not parse (no '=', unclosed '[') */
        char text[96];
        quote_line(text, sizeof text, buf, c->len, rc);
        st = cpd_error(CPD_ERR_INPUT,
                       "%s:%d: malformed line \"%s\": expected [section], key = value or a ; comment", path,
                       rc, text);
    } else if (c->err_line) {
        st = cpd_error(CPD_ERR_INPUT, "%s", c->err);
    } else if (rc < 0) {
        st = cpd_error(CPD_ERR_RUNTIME, "%s: inih failed (%d)", path, rc);
    } else {
        char why[200], text[96];
        if (!cpd_scenario_mesh_ok(&c->sc, why, sizeof why)) {
            /* name the last mesh line of this file, or the file if none set */
            if (c->mesh_line) {
                cpd_scenario_key_text(&c->sc, c->mesh_key, text, sizeof text);
                st = cpd_error(CPD_ERR_INPUT, "%s:%d: %s: %s", path, c->mesh_line, text, why);
            } else {
                st = cpd_error(CPD_ERR_INPUT, "%s: %s", path, why);
            }
        } else {
            *sc = c->sc;
        }
    }
    free(buf);
    free(c->set_line);
    free(c);
    return st;
}
