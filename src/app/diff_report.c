/* Reports of `curiepend diff` (diff_report.h). */
#include "diff_report.h"

#include <math.h>
#include <string.h>

#include "curiepend/atomic_file.h"

void cpd_diff_print(FILE *f, const cpd_diff_config *cfg, const cpd_diff_run *run, int verbose)
{
    for (int i = 0; i < run->n; i++) {
        const cpd_diff_item *it = &run->items[i];
        if (it->result == CPD_DR_SAME && !verbose)
            continue;
        fprintf(f, "%-7s %-8s %s: %s", cpd_diff_result_name(it->result), cpd_diff_kind_name(it->kind),
                it->rel, it->summary);
        if (cfg->nbaselines > 1 && it->baseline >= 0)
            fprintf(f, " [baseline %s]", cfg->baselines[it->baseline]);
        fputc('\n', f);
    }
    fprintf(f, "%d files compared, %d differ, %d missing", run->ncompared, run->ndiffer, run->nmissing);
    if (run->nerrors)
        fprintf(f, ", %d errors", run->nerrors);
    fputc('\n', f);
}

/* ---- JSON ---------------------------------------------------------------------- */

static void json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\')
            fprintf(f, "\\%c", c);
        else if (c < 0x20)
            fprintf(f, "\\u%04x", c);
        else
            fputc(c, f);
    }
    fputc('"', f);
}

/* a number, or null for NaN/infinity (JSON has neither) */
static void json_num(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, "%.17g", v);
    else
        fputs("null", f);
}

/* , "key": value (a member after the first) */
static void json_num_at(FILE *f, const char *key, double v)
{
    fprintf(f, ", \"%s\": ", key);
    json_num(f, v);
}

static void json_str_at(FILE *f, const char *key, const char *s)
{
    fprintf(f, ", \"%s\": ", key);
    json_str(f, s);
}

static void json_frame(FILE *f, const cpd_diff_item *it)
{
    fprintf(f,
            ", \"width_px\": %d, \"height_px\": %d, \"bytes_identical\": %s, \"differing_pixels\": %ld, "
            "\"total_pixels\": %ld, \"max_channel_diff\": %d, \"psnr_db\": ",
            it->w, it->h, it->bytes_same ? "true" : "false", it->img.differing, it->img.total,
            it->img.max_channel_diff);
    json_num(f, it->img.psnr_db);
}

static void json_csv(FILE *f, const cpd_diff_item *it)
{
    const cpdio_csv_result *r = &it->csv;
    fprintf(f, ", \"header_same\": %s, \"rows_baseline\": %ld, \"rows_candidate\": %ld, \"columns\": [",
            r->header_same ? "true" : "false", r->rows_a, r->rows_b);
    for (int i = 0; i < r->ncols; i++) {
        const cpdio_csv_column *c = &r->cols[i];
        static const char *where[] = { "both", "baseline", "candidate" };
        fprintf(f, "%s\n      {\"name\": ", i ? "," : "");
        json_str(f, c->name);
        fprintf(f, ", \"in\": \"%s\", \"rtol\": ", where[c->where]);
        json_num(f, c->rtol);
        json_num_at(f, "atol", c->atol);
        fprintf(f, ", \"differing_rows\": %ld, \"first_row\": %ld, \"worst_row\": %ld, \"worst_abs\": ",
                c->differing, c->first_row, c->worst_row);
        json_num(f, c->worst_abs);
        json_num_at(f, "worst_rel", c->worst_rel);
        json_num_at(f, "worst_baseline", c->worst_a);
        json_num_at(f, "worst_candidate", c->worst_b);
        fputc('}', f);
    }
    fputs("]", f);
}

static void json_scenario(FILE *f, const cpd_diff_item *it)
{
    if (!it->ini)
        return;
    fprintf(f, ", \"keys_compared\": %d, \"keys_differ\": %d, \"changes\": [", it->ini->nkeys,
            it->ini->nchanged);
    for (int i = 0; i < it->ini->nstored; i++) {
        fprintf(f, "%s{\"key\": ", i ? ", " : "");
        json_str(f, it->ini->changes[i].key);
        json_str_at(f, "baseline", it->ini->changes[i].a);
        json_str_at(f, "candidate", it->ini->changes[i].b);
        fputc('}', f);
    }
    fputs("]", f);
}

static void json_index(FILE *f, int rank, const long long *idx)
{
    fputc('[', f);
    for (int r = 0; r < rank && r < CPDIO_AC_MAX_RANK; r++)
        fprintf(f, "%s%lld", r ? ", " : "", idx[r]);
    fputc(']', f);
}

static void json_archive(FILE *f, const cpd_diff_item *it)
{
    static const char *kinds[] = { "numbers", "text", "trace", "group", "attribute", "other" };
    static const char *where[] = { "both", "baseline", "candidate" };
    const cpdio_archive_diff *r = it->h5;
    if (!r)
        return;
    json_str_at(f, "program_baseline", r->program_a);
    json_str_at(f, "program_candidate", r->program_b);
    fprintf(f, ", \"entries_differ\": %d, \"entries\": [", r->ndiffer);
    for (int i = 0; i < r->n; i++) {
        const cpdio_ac_entry *e = &r->e[i];
        fprintf(f, "%s\n      {\"name\": ", i ? "," : "");
        json_str(f, e->name);
        fprintf(f, ", \"kind\": \"%s\", \"in\": \"%s\", \"differ\": %s", kinds[e->kind], where[e->where],
                e->differ ? "true" : "false");
        if (e->kind != CPDIO_AC_ATTRIBUTE && e->kind != CPDIO_AC_GROUP && e->where == 0) {
            fputs(", \"shape_baseline\": ", f);
            json_index(f, e->rank_a, e->dims_a);
            fputs(", \"shape_candidate\": ", f);
            json_index(f, e->rank_b, e->dims_b);
            json_num_at(f, "rtol", e->rtol);
            json_num_at(f, "atol", e->atol);
            fprintf(f, ", \"values\": %lld, \"differing\": %lld, \"first_index\": ", e->values, e->differing);
            if (e->differing)
                json_index(f, e->kind == CPDIO_AC_TRACE ? 1 : e->rank_a, e->first);
            else
                fputs("null", f);
            fputs(", \"worst_index\": ", f);
            if (e->worst_abs > 0)
                json_index(f, e->kind == CPDIO_AC_TRACE ? 1 : e->rank_a, e->worst);
            else
                fputs("null", f);
            json_num_at(f, "worst_abs", e->worst_abs);
            json_num_at(f, "worst_rel", e->worst_rel);
            json_num_at(f, "worst_baseline", e->worst_a);
            json_num_at(f, "worst_candidate", e->worst_b);
        }
        json_str_at(f, "note", e->note);
        fputc('}', f);
    }
    fputs("]", f);
}

static void json_item(FILE *f, const cpd_diff_config *cfg, const cpd_diff_item *it)
{
    fputs("    {\"file\": ", f);
    json_str(f, it->rel);
    fprintf(f, ", \"kind\": \"%s\", \"result\": \"%s\", \"baseline\": ", cpd_diff_kind_name(it->kind),
            cpd_diff_result_name(it->result));
    if (it->baseline >= 0)
        json_str(f, cfg->baselines[it->baseline]);
    else
        fputs("null", f);
    json_str_at(f, "summary", it->summary);
    fprintf(f, ", \"seconds\": %.6f", it->seconds);
    if (it->result == CPD_DR_MISSING)
        fprintf(f, ", \"only_in\": \"%s\"", it->where == 1 ? "baseline" : "candidate");
    else if (it->result != CPD_DR_ERROR && it->kind == CPD_DK_FRAME)
        json_frame(f, it);
    else if (it->result != CPD_DR_ERROR && it->kind == CPD_DK_CSV)
        json_csv(f, it);
    else if (it->result != CPD_DR_ERROR && it->kind == CPD_DK_SCENARIO)
        json_scenario(f, it);
    else if (it->result != CPD_DR_ERROR && it->kind == CPD_DK_ARCHIVE)
        json_archive(f, it);
    else if (it->result != CPD_DR_ERROR && it->kind == CPD_DK_RUN_INFO) {
        json_str_at(f, "complete_baseline", it->complete_a);
        json_str_at(f, "complete_candidate", it->complete_b);
    }
    fputc('}', f);
}

static void json_options(FILE *f, const cpd_diff_config *cfg)
{
    fprintf(f, "  \"options\": {\"channel_tolerance\": %d, \"max_fraction\": ", cfg->image.channel_tol);
    json_num(f, cfg->image.max_frac);
    fprintf(f, ", \"shift_px\": %d, \"rtol\": ", cfg->image.shift_px);
    json_num(f, cfg->tol.rtol);
    json_num_at(f, "atol", cfg->tol.atol);
    fputs(", \"tol\": {", f);
    for (int i = 0; i < cfg->tol.nrules; i++) {
        fputs(i ? ", " : "", f);
        json_str(f, cfg->tol.rules[i].name);
        fputs(": {\"rtol\": ", f);
        json_num(f, cfg->tol.rules[i].rtol);
        json_num_at(f, "atol", cfg->tol.rules[i].atol);
        fputc('}', f);
    }
    fputs("}},\n", f);
}

cpd_status cpd_diff_write_json(const char *path, const cpd_diff_config *cfg, const cpd_diff_run *run,
                               const char *sheet)
{
    cpdio_afile a;
    cpd_status st = cpdio_afile_open(&a, path);
    if (st.code)
        return st;
    FILE *f = a.f;
    fputs("{\n  \"tool\": \"curiepend diff\",\n  \"baselines\": [", f);
    for (int k = 0; k < cfg->nbaselines; k++) {
        fputs(k ? ", " : "", f);
        json_str(f, cfg->baselines[k]);
    }
    fputs("],\n  \"candidate\": ", f);
    json_str(f, cfg->candidate);
    fputs(",\n", f);
    json_options(f, cfg);
    fprintf(
        f,
        "  \"summary\": {\"files\": %d, \"compared\": %d, \"differ\": %d, \"missing\": %d, \"errors\": %d, "
        "\"threads\": %d, \"wall_s\": %.3f},\n  \"contact_sheet\": ",
        run->n, run->ncompared, run->ndiffer, run->nmissing, run->nerrors, run->threads, run->wall_s);
    if (sheet)
        json_str(f, sheet);
    else
        fputs("null", f);
    fputs(",\n  \"comparisons\": [\n", f);
    for (int i = 0; i < run->n; i++) {
        json_item(f, cfg, &run->items[i]);
        fputs(i + 1 < run->n ? ",\n" : "\n", f);
    }
    fputs("  ]\n}\n", f);
    return cpdio_afile_commit(&a);
}

/* ---- JUnit XML ------------------------------------------------------------------ */

static void xml_str(FILE *f, const char *s)
{
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        switch (c) {
        case '&':
            fputs("&amp;", f);
            break;
        case '<':
            fputs("&lt;", f);
            break;
        case '>':
            fputs("&gt;", f);
            break;
        case '"':
            fputs("&quot;", f);
            break;
        default:
            if (c >= 0x20 || c == '\n' || c == '\t')
                fputc(c, f);
            else
                fputc('?', f); /* not allowed in XML 1.0 */
        }
    }
}

cpd_status cpd_diff_write_junit(const char *path, const cpd_diff_config *cfg, const cpd_diff_run *run)
{
    cpdio_afile a;
    cpd_status st = cpdio_afile_open(&a, path);
    if (st.code)
        return st;
    FILE *f = a.f;
    const int failures = run->ndiffer + run->nmissing;
    fprintf(f,
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
            "<testsuites name=\"curiepend diff\" tests=\"%d\" failures=\"%d\" errors=\"%d\" time=\"%.3f\">\n"
            "  <testsuite name=\"",
            run->n, failures, run->nerrors, run->wall_s);
    xml_str(f, cfg->candidate);
    fprintf(f, "\" tests=\"%d\" failures=\"%d\" errors=\"%d\" skipped=\"0\" time=\"%.3f\">\n", run->n,
            failures, run->nerrors, run->wall_s);
    for (int i = 0; i < run->n; i++) {
        const cpd_diff_item *it = &run->items[i];
        fprintf(f, "    <testcase classname=\"curiepend.diff.%s\" name=\"", cpd_diff_kind_name(it->kind));
        xml_str(f, it->rel);
        fprintf(f, "\" time=\"%.6f\"", it->seconds);
        if (it->result == CPD_DR_SAME) {
            fputs("/>\n", f);
            continue;
        }
        const char *tag = it->result == CPD_DR_ERROR ? "error" : "failure";
        fprintf(f, ">\n      <%s type=\"%s\" message=\"", tag, cpd_diff_result_name(it->result));
        xml_str(f, it->summary);
        fputs("\">", f);
        xml_str(f, it->summary);
        fprintf(f, "</%s>\n    </testcase>\n", tag);
    }
    fputs("  </testsuite>\n</testsuites>\n", f);
    return cpdio_afile_commit(&a);
}
