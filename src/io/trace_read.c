#include "curiepend/trace_read.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define EXCERPT 40

void cpdio_excerpt(char *out, size_t n, const char *s, size_t len, size_t max_chars)
{
    size_t o = 0;
    if (!n)
        return;
    for (size_t i = 0; i < len && i < max_chars && o + 5 < n; i++) {
        const unsigned char c = (unsigned char)s[i];
        if (c >= 0x20 && c < 0x7f && c != '\\')
            out[o++] = (char)c;
        else
            o += (size_t)snprintf(out + o, n - o, "\\x%02x", c);
    }
    if (len > max_chars && o + 4 < n)
        o += (size_t)snprintf(out + o, n - o, "...");
    out[o < n ? o : n - 1] = '\0';
}

static void quote(char *out, size_t n, const char *s)
{
    cpdio_excerpt(out, n, s, strlen(s), EXCERPT);
}

int cpdio_split_commas(char *line, char **fields, int cap)
{
    int n = 0;
    line[strcspn(line, "\r\n")] = 0;
    for (char *p = line;; p++) {
        if (n < cap)
            fields[n] = p;
        n++;
        p = strchr(p, ',');
        if (!p)
            break;
        *p = 0;
    }
    return n;
}

static cpd_status find_columns(const char *path, char **hdr, int nh, const char *const *names, int nnames,
                               cpdio_trace_columns *tc)
{
    tc->nwant = nnames + 1;
    for (int k = 0; k < tc->nwant; k++) {
        const char *name = k ? names[k - 1] : "t_s";
        tc->want[k] = -1;
        for (int i = 0; i < nh && i < CPDIO_TRACE_READ_MAX_COLS; i++)
            if (strcmp(hdr[i], name) == 0)
                tc->want[k] = i;
        if (tc->want[k] >= 0)
            continue;
        char avail[200], q[4 * EXCERPT + 8];
        size_t o = 0;
        avail[0] = 0;
        for (int i = 0; i < nh && i < CPDIO_TRACE_READ_MAX_COLS && o + 2 < 160; i++) {
            quote(q, sizeof q, hdr[i]);
            o += (size_t)snprintf(avail + o, sizeof avail - o, "%s%s", i ? "," : "", q);
        }
        if (o >= 160)
            snprintf(avail + 156, sizeof avail - 156, "...");
        quote(q, sizeof q, name);
        return cpd_error(CPD_ERR_INPUT, "%s: no column '%s' (the columns are %s)", path, q, avail);
    }
    return cpd_ok();
}

static cpd_status grow(const char *path, long lineno, cpdio_trace_columns *tc)
{
    const long cap = tc->cap ? 2 * tc->cap : 4096;
    for (int k = 0; k < tc->nwant; k++) {
        double *p = realloc(tc->v[k], (size_t)cap * sizeof *p);
        if (!p)
            return cpd_error(CPD_ERR_RUNTIME, "%s: out of memory at line %ld", path, lineno);
        tc->v[k] = p;
    }
    tc->cap = cap;
    return cpd_ok();
}

static cpd_status add_row(const char *path, long lineno, char **f, int nf, int nh, char **hdr,
                          cpdio_trace_columns *tc)
{
    if (nf != nh)
        return cpd_error(CPD_ERR_INPUT, "%s:%ld: %s%d fields, the header has %d", path, lineno,
                         nf > CPDIO_TRACE_READ_MAX_COLS ? "more than " : "",
                         nf > CPDIO_TRACE_READ_MAX_COLS ? CPDIO_TRACE_READ_MAX_COLS : nf, nh);
    if (tc->n == tc->cap) {
        cpd_status st = grow(path, lineno, tc);
        if (st.code)
            return st;
    }
    for (int k = 0; k < tc->nwant; k++) {
        const char *s = f[tc->want[k]];
        char *end;
        errno = 0;
        const double v = strtod(s, &end);
        if (end == s || *end || !isfinite(v)) {
            char qv[4 * EXCERPT + 8], qc[4 * EXCERPT + 8];
            quote(qv, sizeof qv, s);
            quote(qc, sizeof qc, hdr[tc->want[k]]);
            return cpd_error(CPD_ERR_INPUT, "%s:%ld: column %s: '%s' is not a finite number", path, lineno,
                             qc, qv);
        }
        tc->v[k][tc->n] = v;
    }
    tc->n++;
    return cpd_ok();
}

static cpd_status read_stream(FILE *f, const char *path, const char *const *names, int nnames,
                              cpdio_trace_columns *tc)
{
    char *hline = NULL, *line = NULL;
    size_t hcap = 0, lcap = 0;
    char *hdr[CPDIO_TRACE_READ_MAX_COLS], *fld[CPDIO_TRACE_READ_MAX_COLS];
    cpd_status st = cpd_ok();
    ssize_t got = getline(&hline, &hcap, f);
    if (got < 0) {
        st = cpd_error(CPD_ERR_INPUT, "%s: empty file (expected a header line)", path);
    } else {
        const int nh = cpdio_split_commas(hline, hdr, CPDIO_TRACE_READ_MAX_COLS);
        if (nh > CPDIO_TRACE_READ_MAX_COLS)
            st = cpd_error(CPD_ERR_INPUT, "%s:1: %d columns (at most %d)", path, nh,
                           CPDIO_TRACE_READ_MAX_COLS);
        if (!st.code)
            st = find_columns(path, hdr, nh, names, nnames, tc);
        for (long lineno = 2; !st.code && (got = getline(&line, &lcap, f)) >= 0; lineno++) {
            if (line[strspn(line, " \t\r\n")] == 0)
                continue; /* blank lines (a trailing newline) */
            const int nf = cpdio_split_commas(line, fld, CPDIO_TRACE_READ_MAX_COLS);
            st = add_row(path, lineno, fld, nf, nh, hdr, tc);
        }
        if (!st.code && ferror(f))
            st = cpd_error(CPD_ERR_RUNTIME, "%s: read error: %s", path, strerror(errno));
        if (!st.code && tc->n < 2)
            st = cpd_error(CPD_ERR_INPUT, "%s: %ld data rows (a plot needs at least 2)", path, tc->n);
    }
    free(hline);
    free(line);
    return st;
}

static cpd_status read_checked(FILE *f, const char *path, const char *const *names, int nnames,
                               cpdio_trace_columns *out)
{
    memset(out, 0, sizeof *out);
    if (nnames < 0 || nnames > CPDIO_TRACE_READ_MAX_NAMES) {
        fclose(f);
        return cpd_error(CPD_ERR_INPUT, "%s: %d columns asked for (at most %d)", path, nnames,
                         CPDIO_TRACE_READ_MAX_NAMES);
    }
    cpd_status st = read_stream(f, path, names, nnames, out);
    fclose(f);
    if (st.code)
        cpdio_trace_columns_free(out);
    return st;
}

cpd_status cpdio_trace_read(const char *path, const char *const *names, int nnames, cpdio_trace_columns *out)
{
    memset(out, 0, sizeof *out);
    FILE *f = fopen(path, "r");
    if (!f)
        return cpd_error(CPD_ERR_INPUT, "%s: cannot open: %s", path, strerror(errno));
    return read_checked(f, path, names, nnames, out);
}

cpd_status cpdio_trace_read_mem(const char *data, size_t len, const char *name, const char *const *names,
                                int nnames, cpdio_trace_columns *out)
{
    memset(out, 0, sizeof *out);
    static const char empty[1] = { 0 };
    FILE *f = fmemopen(len ? (void *)data : (void *)empty, len ? len : 1, "r");
    if (!f)
        return cpd_error(CPD_ERR_RUNTIME, "%s: cannot read from memory: %s", name, strerror(errno));
    if (!len) {
        fclose(f);
        return cpd_error(CPD_ERR_INPUT, "%s: empty file (expected a header line)", name);
    }
    return read_checked(f, name, names, nnames, out);
}

void cpdio_trace_columns_free(cpdio_trace_columns *c)
{
    for (int k = 0; k < CPDIO_TRACE_READ_MAX_NAMES + 1; k++)
        free(c->v[k]);
    memset(c, 0, sizeof *c);
}
