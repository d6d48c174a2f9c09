#include "preflight.h"

#include "curiepend/field_cache.h"

#include "frame_writer.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/statvfs.h>
#include <unistd.h>

/* Memory model of a run, measured with /usr/bin/time -f %M (Release, llvmpipe):
 * 59 MiB with the default mesh and no frames; +0.48 KiB per node up to 121 759
 * nodes (81 MiB in all at 200 003 nodes with nphi = 200 000) (taken as 1 KiB: the factor's fill grows faster than the node count);
 * frames: +47 B per pixel at 3840x2160 (RGBA copies, the PNG queue, the MSAA and
 * resolve framebuffers) plus the GL driver. */
#define BASE_MIB 64.0
#define NODE_BYTES 1024.0
#define GL_BASE_MIB 32.0
#define FRAME_BYTES_PER_PX 56.0
/* what a run writes: 232 B per trace row, a PNG at level 1 ~0.6 B per pixel at most */
#define TRACE_ROW_BYTES 240.0
#define PNG_BYTES_PER_PX 0.6

long cpd_preflight_frames(const cpd_scenario *sc)
{
    return (long)floor(sc->t_end_s * sc->fps + 1e-9) + 1;
}

cpdr_options cpd_preflight_render_options(const cpd_model *m, const char *font_path)
{
    const cpd_scenario *sc = &m->sc;
    const char *shader_dir = getenv("CURIEPEND_SHADER_DIR");
    const cpdr_options o = {
        .width_px = sc->width_px,
        .height_px = sc->height_px,
        .msaa_samples = 0, /* the renderer anti-aliases by coverage (README "Speed") */
        .layout = (int)sc->layout,
        .cutaway = (int)sc->cutaway,
        .n_isotherms = sc->isotherms_C.n,
        .font_path = font_path && *font_path ? font_path : CPDIO_FONT_DEFAULT,
        .shader_dir = shader_dir && *shader_dir ? shader_dir : NULL,
    };
    cpdr_options out = o;
    for (int i = 0; i < sc->isotherms_C.n && i < CPD_ISOTHERMS_MAX; i++)
        out.isotherms_C[i] = sc->isotherms_C.C[i];
    return out;
}

/* CURIEPEND_GL_BACKEND names a backend this build has */
static cpd_status check_backend(void)
{
    cpdr_glctx_kind kind;
    cpd_status st = cpdr_glctx_kind_parse(getenv("CURIEPEND_GL_BACKEND"), "CURIEPEND_GL_BACKEND", &kind);
    if (!st.code && !cpdr_glctx_available(kind))
        st = cpd_error(CPD_ERR_INPUT, "CURIEPEND_GL_BACKEND=%s: this build has no such backend",
                       getenv("CURIEPEND_GL_BACKEND"));
    return st;
}

void cpd_preflight_geometry(const cpd_model *m, cpd_scene *g)
{
    memset(g, 0, sizeof *g);
    g->theta_rad = m->sc.theta0_deg * M_PI / 180.0;
    g->L_m = m->L_m;
    g->bob_radius_m = m->R_m;
    g->bob_center_m[0] = m->L_m * sin(g->theta_rad);
    g->bob_center_m[1] = -m->L_m * cos(g->theta_rad);
    memcpy(g->magnet_center_m, m->magnet.center_m, sizeof g->magnet_center_m);
    memcpy(g->magnet_half_m, m->magnet.half_m, sizeof g->magnet_half_m);
    g->magnet_tilt_rad = m->magnet.tilt_rad;
    g->magnet_on = m->magnet_on;
    g->heater_min_rad = m->heater_min_rad;
    g->heater_max_rad = m->heater_max_rad;
    g->heater_present = m->heater_present;
    /* the grid sizes (no field arrays): the renderer checks its field textures fit */
    g->nr = m->grid.nr;
    g->ngamma = m->grid.ngamma;
    g->nphi = m->grid.nphi;
}

double cpd_preflight_memory_MiB(const cpd_model *m, int frames, char *why, size_t n)
{
    const double MiB = 1024.0 * 1024.0;
    const cpd_scenario *sc = &m->sc;
    const double nodes = (double)m->grid.n;
    const double mesh = nodes * NODE_BYTES / MiB; /* the azimuthal transform is an FFT: O(nphi) */
    const double px = (double)sc->width_px * sc->height_px;
    /* ranges = run: the PNG bytes of frames drawn early (frame_writer.h), at most */
    const double early = cpd_frames_after_run(sc) && sc->frames && !sc->video[0] ? CPD_FRAME_EARLY_MIB : 0.0;
    const double fr = frames ? GL_BASE_MIB + px * FRAME_BYTES_PER_PX / MiB + early : 0.0;
    /* the field's pieces in theta (docs/model.md §6), as the stepped state reserves them */
    const cpd_field_cache_opts fo = cpd_field_cache_defaults(m->field_cache_MiB);
    const double cache = (double)cpd_field_cache_reserve_bytes(m, &fo) / MiB;
    if (why)
        snprintf(why, n, "program %.0f MiB + mesh %.0f nodes %.0f MiB + field cache %.0f MiB + frames %s%dx%d %.0f MiB",
                 BASE_MIB, nodes, mesh, cache, frames ? "" : "off, ", sc->width_px, sc->height_px, fr);
    return BASE_MIB + mesh + cache + fr;
}

double cpd_preflight_memory_limit_MiB(const cpd_scenario *sc)
{
    if (sc->memory_MiB > 0)
        return sc->memory_MiB;
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
    if (pages <= 0 || page <= 0)
        return INFINITY;
    return 0.5 * (double)pages * (double)page / (1024.0 * 1024.0);
}

static cpd_status check_memory(const cpd_model *m, int frames)
{
    char why[400];
    const double need = cpd_preflight_memory_MiB(m, frames, why, sizeof why);
    const double limit = cpd_preflight_memory_limit_MiB(&m->sc);
    if (need <= limit)
        return cpd_ok();
    return cpd_error(CPD_ERR_INPUT,
                     "the run needs about %.0f MiB (%s), more than limits.memory_MiB = %.0f%s; use a smaller "
                     "mesh or frame, or raise limits.memory_MiB",
                     need, why, limit, m->sc.memory_MiB > 0 ? "" : " (auto: half the machine's RAM)");
}

/* free bytes on the file system that will hold dir (its nearest existing ancestor) */
static double free_bytes(const char *dir)
{
    char path[4096];
    snprintf(path, sizeof path, "%s", dir);
    for (;;) {
        struct statvfs v;
        if (statvfs(path, &v) == 0)
            return (double)v.f_bavail * (double)v.f_frsize;
        char *slash = strrchr(path, '/');
        if (!slash || slash == path)
            return statvfs(slash ? "/" : ".", &v) == 0 ? (double)v.f_bavail * (double)v.f_frsize : INFINITY;
        *slash = '\0';
    }
}

static void warn_disk(const cpd_model *m, const cpd_preflight_opts *o)
{
    const cpd_scenario *sc = &m->sc;
    const double rows = (double)m->nsteps / sc->trace_every + 2.0;
    const double nframes = o->frames ? (double)cpd_preflight_frames(sc) : 0.0;
    const double need = rows * TRACE_ROW_BYTES + nframes * sc->width_px * sc->height_px * PNG_BYTES_PER_PX;
    const double have = free_bytes(o->out_dir);
    if (need > have)
        fprintf(stderr,
                "curiepend %s: warning: the run will write about %.0f MiB (%.0f trace rows, %.0f frames) but "
                "the file system of %s has %.0f MiB free\n",
                o->cmd ? o->cmd : "run", need / 1048576.0, rows, nframes, o->out_dir, have / 1048576.0);
}

/* ranges = run fit the colours to the whole run, which only the archive holds before
 * the first frame is drawn: without it the run is refused, never silently re-ranged */
static cpd_status check_run_ranges(const cpd_scenario *sc)
{
    if (!cpd_frames_after_run(sc) || sc->archive || (!sc->frames && !sc->video[0]))
        return cpd_ok();
    return cpd_error(CPD_ERR_INPUT,
                     "scenario: output.%s = run fits the colours to the whole run, which needs the run "
                     "archive (output.archive = true): set output.archive = true, or output.T_range and "
                     "output.M_range to frame, span or fixed",
                     sc->T_range == CPD_RANGE_RUN ? "T_range" : "M_range");
}

cpd_status cpd_preflight(const cpd_model *m, const cpd_preflight_opts *o)
{
    if (o->frames) {
        cpd_status rr = check_run_ranges(&m->sc);
        if (rr.code)
            return rr;
        cpd_scene g;
        cpd_preflight_geometry(m, &g);
        const cpdr_options ro = cpd_preflight_render_options(m, o->font_path);
        cpd_status st = check_backend();
        if (!st.code)
            st = cpdr_check(&ro, &g);
        if (st.code)
            return st;
    }
    cpd_status st = check_memory(m, o->frames);
    if (st.code)
        return st;
    if (o->out_dir)
        warn_disk(m, o);
    return cpd_ok();
}

cpd_status cpd_preflight_program(const char *name, const char *purpose)
{
    const char *path = getenv("PATH");
    char buf[4096];
    while (path && *path) {
        const char *colon = strchr(path, ':');
        const size_t len = colon ? (size_t)(colon - path) : strlen(path);
        snprintf(buf, sizeof buf, "%.*s/%s", (int)len, len ? path : ".", name);
        if (access(buf, X_OK) == 0)
            return cpd_ok();
        path = colon ? colon + 1 : NULL;
    }
    return cpd_error(CPD_ERR_RUNTIME, "%s needs %s, which is not on PATH (Debian: apt-get install %s)",
                     purpose, name, name);
}
