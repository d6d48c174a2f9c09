/* Frames from archived snapshots (frame_writer.h): the same renderer options, scene
 * fill and PNG settings as `run`, so a frame drawn again is the same file. */
#include "frame_writer.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "curiepend/atomic_file.h"
#include "curiepend/glctx.h"
#include "curiepend/step.h"
#include "curiepend/scenario_ini.h"
#include "preflight.h"
#include "run.h"

cpd_status cpd_frame_writer_open(const cpd_model *m, cpd_frame_writer *fw)
{
    const cpd_scenario *sc = &m->sc;
    memset(fw, 0, sizeof *fw);
    if (!cpdr_available())
        return cpd_error(CPD_ERR_RUNTIME, "frames need OSMesa: this curiepend was built without it (install "
                                          "libosmesa6-dev and rebuild)");
    const cpdr_options o = cpd_preflight_render_options(m, NULL);
    cpdr_glctx_kind kind;
    cpd_status st = cpdr_glctx_kind_parse(getenv("CURIEPEND_GL_BACKEND"), "CURIEPEND_GL_BACKEND", &kind);
    if (!st.code)
        st = cpdr_glctx_create(kind, sc->width_px, sc->height_px, &fw->glctx);
    if (!st.code)
        st = cpdr_create(&o, fw->glctx, &fw->renderer);
    if (st.code)
        return st;
    fw->rgba = malloc((size_t)sc->width_px * sc->height_px * 4);
    if (!fw->rgba)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory for a %d x %d frame", sc->width_px, sc->height_px);
    const cpdio_png_opts po = { .level = sc->png_level, .filter = 1 };
    return cpdio_png_queue_create(sc->width_px, sc->height_px, 4, &po, &fw->queue);
}

cpd_status cpd_frame_writer_draw(cpd_frame_writer *fw, const cpd_scene *scn, const char *path)
{
    cpd_status st = cpdr_draw(fw->renderer, scn, fw->rgba);
    if (!st.code)
        st = cpdio_png_queue_submit(fw->queue, path, fw->rgba);
    if (!st.code)
        fw->written++;
    return st;
}

cpd_status cpd_frame_writer_close(cpd_frame_writer *fw)
{
    cpd_status st = fw->queue ? cpdio_png_queue_finish(fw->queue) : cpd_ok();
    if (fw->renderer)
        cpdr_destroy(fw->renderer);
    cpdr_glctx_destroy(fw->glctx); /* after the renderer that draws in it */
    free(fw->rgba);
    const long n = fw->written;
    memset(fw, 0, sizeof *fw);
    fw->written = n;
    return st;
}

cpd_status cpd_replay(cpdio_archive *a, long last, const cpd_model *m, cpd_state *s, cpd_scene *scn,
                      cpd_replay_visit visit, void *ctx)
{
    for (long k = 0; k <= last; k++) {
        cpd_status st = cpdio_archive_read(a, k, m, s);
        if (!st.code)
            st = cpd_scene_update(m, s, scn);
        if (!st.code)
            st = visit(ctx, k, s, scn);
        if (st.code)
            return st;
    }
    return cpd_ok();
}

int cpd_frames_after_run(const cpd_scenario *sc)
{
    return sc->T_range == CPD_RANGE_RUN || sc->M_range == CPD_RANGE_RUN;
}

cpd_status cpd_archive_run_ranges(cpdio_archive *a, cpd_scene *scn)
{
    const long n = cpdio_archive_count(a);
    if (n < 1)
        return cpd_error(CPD_ERR_INPUT, "the archive holds no snapshot: no range to fit the colours to");
    double T_K[2], M[2], th[2] = { INFINITY, -INFINITY };
    cpd_status st = cpdio_archive_ranges(a, 0, n - 1, T_K, M);
    double *theta = malloc(sizeof(double) * (size_t)n);
    if (!st.code && !theta)
        st = cpd_error(CPD_ERR_RUNTIME, "out of memory");
    if (!st.code)
        st = cpdio_archive_column(a, "theta_rad", theta);
    for (long k = 0; !st.code && k < n; k++)
        th[0] = fmin(th[0], theta[k]), th[1] = fmax(th[1], theta[k]);
    free(theta);
    if (!st.code && scn)
        cpd_scene_set_run_ranges(scn, T_K, M, th);
    return st;
}

/* canonical path of p, which may not exist yet (its parent must) */
static int resolve(const char *p, char *out)
{
    char buf[4096], parent[4096];
    if (realpath(p, out))
        return 0;
    snprintf(buf, sizeof buf, "%s", p);
    size_t n = strlen(buf);
    while (n > 1 && buf[n - 1] == '/')
        buf[--n] = '\0';
    char *slash = strrchr(buf, '/');
    const char *base = slash ? slash + 1 : buf;
    if (slash)
        *slash = '\0';
    if (!realpath(slash ? (buf[0] ? buf : "/") : ".", parent))
        return -1;
    if (strlen(parent) + strlen(base) + 2 > 4096)
        return -1;
    snprintf(out, 4096, "%.2000s/%.2000s", parent, base);
    return 0;
}

cpd_status cpd_out_beside_run(const char *cmd, const char *dir, const char *out)
{
    char a[4096], b[4096];
    if (!realpath(dir, a))
        return cpd_error(CPD_ERR_INPUT, "%s: no such run folder", dir);
    if (resolve(out, b) != 0)
        return cpd_error(CPD_ERR_INPUT, "--out %s: its parent folder does not exist", out);
    const size_t n = strlen(a);
    if (strncmp(a, b, n) == 0 && (b[n] == '\0' || b[n] == '/'))
        return cpd_error(CPD_ERR_INPUT,
                         "--out %s is inside the run folder %s: %s only reads the run; choose "
                         "another folder",
                         out, dir, cmd);
    return cpdio_prepare_dir(out);
}

static int allowed_set(const char *set, const char *const *allowed, int nallowed)
{
    for (int i = 0; i < nallowed; i++)
        if (strncmp(set, allowed[i], strlen(allowed[i])) == 0)
            return 1;
    return 0;
}

/* defaults, then the archived scenario text, then the overrides */
static cpd_status archived_scenario(cpdio_archive *a, const char *path, const char *const *sets, int nsets,
                                    cpd_scenario *sc)
{
    cpd_scenario_defaults(sc);
    char origin[4200];
    snprintf(origin, sizeof origin, "%s:/scenario_ini", path);
    const char *text = cpdio_archive_scenario(a);
    cpd_status st = cpdio_scenario_load_text(sc, origin, text, strlen(text));
    for (int i = 0; !st.code && i < nsets; i++)
        st = cpd_scenario_set(sc, sets[i], "--set");
    return st.code ? st : cpd_scenario_validate(sc);
}

cpd_status cpd_archive_model(const char *dir, const char *const *sets, int nsets, const char *const *allowed,
                             int nallowed, cpdio_archive **a, cpd_model *m)
{
    memset(m, 0, sizeof *m);
    *a = NULL;
    for (int i = 0; i < nsets; i++)
        if (!allowed_set(sets[i], allowed, nallowed))
            return cpd_error(CPD_ERR_INPUT,
                             "--set %s: this command keeps the archived run's scenario; it may "
                             "change only %s%s",
                             sets[i], allowed[0], nallowed > 1 ? " (and the keys listed in --help)" : "");
    char path[4096];
    snprintf(path, sizeof path, "%s/run.h5", dir);
    cpd_status st = cpdio_archive_open(path, a);
    if (st.code)
        return st;
    if (strcmp(cpdio_archive_program(*a), CPD_PROGRAM) != 0)
        st = cpd_error(CPD_ERR_INPUT, "%s was written by %s; this is %s: run it again with this version",
                       path, cpdio_archive_program(*a), CPD_PROGRAM);
    cpd_scenario sc;
    if (!st.code)
        st = archived_scenario(*a, path, sets, nsets, &sc);
    if (!st.code)
        st = cpd_model_create(&sc, m);
    if (!st.code)
        st = cpdio_archive_check_model(*a, m);
    if (st.code) {
        cpd_model_destroy(m);
        cpdio_archive_close(*a);
        *a = NULL;
    }
    return st;
}
