/* The archive side of `run` and `resume`: the scenario text it stores and its creation
 * beside the trace (curiepend/archive.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "run.h"

cpd_status cpd_run_scenario_text(const cpd_model *m, char **out)
{
    size_t len = 0;
    *out = NULL;
    FILE *f = open_memstream(out, &len);
    if (!f)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory for the scenario text");
    cpd_scenario_write(&m->sc, f);
    cpd_model_write_derived(m, f);
    if (fclose(f) != 0 || !*out) {
        free(*out);
        *out = NULL;
        return cpd_error(CPD_ERR_RUNTIME, "out of memory for the scenario text");
    }
    return cpd_ok();
}

cpd_status cpd_run_archive_create(const cpd_model *m, const char *out_dir, int frames, cpdio_archive **out)
{
    *out = NULL;
    if (!m->sc.archive)
        return cpd_ok();
    char path[4096], *text = NULL;
    snprintf(path, sizeof path, "%s/run.h5", out_dir);
    cpd_status st = cpd_run_scenario_text(m, &text);
    if (!st.code)
        st = cpdio_archive_create(path, m, text, CPD_PROGRAM, frames, out);
    free(text);
    return st;
}

cpd_status cpd_run_archive_writer_mode(int *thread)
{
    const char *v = getenv("CURIEPEND_ARCHIVE_WRITER");
    *thread = !v || strcmp(v, "sync") != 0;
    if (v && strcmp(v, "sync") != 0 && strcmp(v, "thread") != 0)
        return cpd_error(CPD_ERR_INPUT, "CURIEPEND_ARCHIVE_WRITER=%s: expected sync or thread (the default)",
                         v);
    return cpd_ok();
}

cpd_status cpd_run_archive_start(cpdio_archive *a, int thread)
{
    /* the snapshots' HDF5 work on a thread of its own (README "The run archive"): from
     * here until the archive is synced, this process makes no other HDF5 call */
    return a && thread ? cpdio_archive_start_writer(a) : cpd_ok();
}
