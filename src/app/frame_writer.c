/* Frames drawn on threads of their own (frame_writer.h), and frames from archived
 * snapshots: the same renderer options, scene fill and PNG settings everywhere, so a
 * frame drawn again is the same file. */
#include "frame_writer.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "curiepend/atomic_file.h"
#include "curiepend/glctx.h"
#include "curiepend/step.h"
#include "curiepend/scenario_ini.h"
#include "preflight.h"
#include "run.h"

/* ---- the renderer of one drawing thread ---------------------------------------- */

/* CURIEPEND_STATIC_LAYER=0 draws every frame whole instead of over the static layer
 * (README "Speed"; the same bytes, for timing and for checking that) */
static cpd_status static_layer_env(int *no_static_layer)
{
    const char *v = getenv("CURIEPEND_STATIC_LAYER");
    *no_static_layer = v && strcmp(v, "0") == 0;
    if (v && *v && strcmp(v, "0") != 0 && strcmp(v, "1") != 0)
        return cpd_error(CPD_ERR_INPUT, "CURIEPEND_STATIC_LAYER=%s: need 0 or 1", v);
    return cpd_ok();
}

cpd_status cpd_frame_renderer_open(const cpd_model *m, const char *font_path, cpdr_glctx **ctx,
                                   cpdr_renderer **r)
{
    const cpd_scenario *sc = &m->sc;
    *ctx = NULL;
    *r = NULL;
    if (!cpdr_available())
        return cpd_error(CPD_ERR_RUNTIME, "frames need OSMesa: this curiepend was built without it (install "
                                          "libosmesa6-dev and rebuild)");
    cpdr_options o = cpd_preflight_render_options(m, font_path);
    cpdr_glctx_kind kind;
    cpd_status st = static_layer_env(&o.no_static_layer);
    if (!st.code)
        st = cpdr_glctx_kind_parse(getenv("CURIEPEND_GL_BACKEND"), "CURIEPEND_GL_BACKEND", &kind);
    if (!st.code)
        st = cpdr_glctx_create(kind, sc->width_px, sc->height_px, ctx);
    if (!st.code)
        st = cpdr_create(&o, *ctx, r);
    if (st.code) {
        cpdr_glctx_destroy(*ctx);
        *ctx = NULL;
    }
    return st;
}

/* ---- pipeline settings from the environment ------------------------------------- */

/* a whole number lo..hi from the variable name, or dflt when it is unset or empty */
static cpd_status env_count(const char *name, int lo, int hi, int dflt, int *out)
{
    const char *v = getenv(name);
    *out = dflt;
    if (!v || !*v)
        return cpd_ok();
    char *end = NULL;
    const long n = strtol(v, &end, 10);
    if (*end || n < lo || n > hi)
        return cpd_error(CPD_ERR_INPUT, "%s=%s: need a whole number %d..%d", name, v, lo, hi);
    *out = (int)n;
    return cpd_ok();
}

cpd_status cpd_frame_writer_opts_env(cpd_frame_writer_opts *o)
{
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    cores = cores < 1 ? 1 : cores > CPD_FRAME_THREADS_MAX ? CPD_FRAME_THREADS_MAX : cores;
    cpd_status st = env_count("CURIEPEND_DRAW_THREADS", 1, CPD_FRAME_THREADS_MAX, 1, &o->draw_threads);
    if (!st.code)
        st = env_count("CURIEPEND_PNG_THREADS", 1, CPD_FRAME_THREADS_MAX, (int)cores, &o->png_threads);
    const char *e = getenv("CURIEPEND_EARLY_FRAMES");
    o->early = !e || !*e || strcmp(e, "1") == 0 ? 1
               : strcmp(e, "0") == 0            ? 0
               : strcmp(e, "wait") == 0         ? 2
                                                : -1;
    if (!st.code && o->early < 0)
        st = cpd_error(CPD_ERR_INPUT, "CURIEPEND_EARLY_FRAMES=%s: need 0, 1 or wait", e);
    int no_layer;
    if (!st.code)
        st = static_layer_env(&no_layer);
    return st;
}

/* ---- the pipeline: drawing threads, frames handed on in order ------------------- */

enum { JOB_FREE, JOB_FILLING, JOB_READY, JOB_SPEC, JOB_DRAWING };

typedef struct fw_job {
    cpd_scene scn; /* the frame's own copy */
    char *path;    /* its PNG, NULL for none */
    uint8_t *png;  /* or its PNG's bytes, drawn early (no drawing then) */
    size_t png_len;
    long seq;   /* frame number in submission order */
    long frame; /* a JOB_SPEC job: the frame it is drawn early for */
    int state;
} fw_job;

/* the run ranges a scene was filled with (cpd_scene_set_run_ranges): equal keys and
 * equal states give equal scenes, so equal frames */
typedef struct fw_key {
    double v[6];
} fw_key;

/* a frame drawn during the simulation (ranges = run) with the ranges known then */
typedef struct fw_early {
    uint8_t *png; /* its PNG's bytes, NULL: none */
    size_t len;
} fw_early;

typedef struct fw_drawer {
    struct cpd_frame_writer *fw;
    pthread_t thread;
    int started;
    int ready; /* 0 starting, 1 drawing, -1 failed to start (init) */
    cpd_status init;
    cpdr_glctx *ctx;
    cpdr_renderer *r;
    uint8_t *rgba;
} fw_drawer;

struct cpd_frame_writer {
    const cpd_model *m;
    const char *font_path;
    cpdio_png_queue *queue;
    cpdio_video *video;
    int ndraw, njobs;
    fw_drawer drawer[CPD_FRAME_THREADS_MAX];
    fw_job job[CPD_FRAME_THREADS_MAX + 1];
    cpdio_png_opts png_opts;
    fw_early *early;    /* (nearly) frames drawn early, all with the ranges `key` */
    long nearly;        /* frames of the run: the size of early */
    size_t early_bytes; /* their PNG bytes, at most early_limit */
    size_t early_limit;
    fw_key key;      /* the ranges of the early frames */
    long key_frame;  /* the frame at which they were last extended */
    long early_used; /* early frames handed on by submit */
    int early_wait;  /* tests: speculate waits until the frame is drawn */
    long next_seq;   /* the next frame submitted gets this number */
    long next_emit;  /* the frame whose turn it is to go to the PNG queue and the video */
    int closing, failed;
    cpd_status first_err;
    char gl[256];
    pthread_mutex_t mu;
    pthread_cond_t ready;   /* a job is ready to draw, or closing */
    pthread_cond_t free_cv; /* a job slot is free */
    pthread_cond_t turn;    /* next_emit moved */
    pthread_cond_t init_cv; /* a drawer started or failed to */
};

/* the ready job with the smallest number, else an early frame, or NULL (lock held) */
static fw_job *next_job(cpd_frame_writer *fw)
{
    fw_job *best = NULL;
    for (int i = 0; i < fw->njobs; i++)
        if (fw->job[i].state == JOB_READY && (!best || fw->job[i].seq < best->seq))
            best = &fw->job[i];
    for (int i = 0; i < fw->njobs && !best; i++)
        if (fw->job[i].state == JOB_SPEC)
            best = &fw->job[i];
    return best;
}

static fw_key key_of(const cpd_scene *scn)
{
    const fw_key k = { { scn->run_T_C[0], scn->run_T_C[1], scn->run_M_A_m[0], scn->run_M_A_m[1],
                         scn->run_theta_deg[0], scn->run_theta_deg[1] } };
    return k;
}

static int same_key(const fw_key *a, const fw_key *b)
{
    return memcmp(a, b, sizeof *a) == 0;
}

/* forget every early frame (lock held): they were drawn with other ranges */
static void drop_early(cpd_frame_writer *fw)
{
    for (long k = 0; k < fw->nearly; k++)
        free(fw->early[k].png), fw->early[k].png = NULL;
    fw->early_bytes = 0;
}

/* an early frame: drawn and encoded now, kept if its ranges are still the newest
 * (lock held on entry and exit) */
static void draw_early(cpd_frame_writer *fw, fw_drawer *d, fw_job *job)
{
    job->state = JOB_DRAWING;
    const fw_key key = key_of(&job->scn);
    pthread_mutex_unlock(&fw->mu);
    uint8_t *png = NULL;
    size_t len = 0;
    cpd_status st = cpdr_draw(d->r, &job->scn, d->rgba);
    if (!st.code)
        st = cpdio_png_encode(d->rgba, fw->m->sc.width_px, fw->m->sc.height_px, &fw->png_opts, &png, &len);
    pthread_mutex_lock(&fw->mu);
    /* a failure here is not the run's: the frame is drawn again after the run */
    fw_early *e = &fw->early[job->frame];
    if (!st.code && same_key(&key, &fw->key) && !e->png && fw->early_bytes + len <= fw->early_limit) {
        e->png = png, e->len = len;
        fw->early_bytes += len;
        png = NULL;
    }
    free(png);
    job->state = JOB_FREE;
    pthread_cond_broadcast(&fw->free_cv);
}

/* frame `job` drawn into *rgba: its video frame, then its PNG: the queue takes the buffer
 * and hands back a free one for the next frame (no 3.7 MB copy at 720p) */
static cpd_status emit(cpd_frame_writer *fw, const fw_job *job, uint8_t **rgba)
{
    cpd_status st = fw->video ? cpdio_video_frame(fw->video, *rgba) : cpd_ok();
    if (!st.code && job->path)
        st = cpdio_png_queue_submit_swap(fw->queue, job->path, rgba);
    return st;
}

/* draw one job, then wait for its turn and hand it on; lock held on entry and exit */
static void draw_job(cpd_frame_writer *fw, fw_drawer *d, fw_job *job)
{
    job->state = JOB_DRAWING;
    const long seq = job->seq;
    int skip = fw->failed; /* after a failure later frames are dropped, as the PNG queue does */
    pthread_mutex_unlock(&fw->mu);
    cpd_status st = skip || job->png ? cpd_ok() : cpdr_draw(d->r, &job->scn, d->rgba);
    pthread_mutex_lock(&fw->mu);
    while (fw->next_emit != seq)
        pthread_cond_wait(&fw->turn, &fw->mu);
    skip = fw->failed || st.code;
    pthread_mutex_unlock(&fw->mu);
    if (!skip && job->png) { /* drawn early: its bytes, as drawing it now would give them */
        st = cpdio_png_queue_submit_png(fw->queue, job->path, job->png, job->png_len);
        job->png = NULL;
    } else if (!skip) {
        st = emit(fw, job, &d->rgba);
    }
    free(job->png);
    job->png = NULL;
    pthread_mutex_lock(&fw->mu);
    if (st.code && !fw->failed)
        fw->failed = 1, fw->first_err = st;
    free(job->path);
    job->path = NULL;
    job->state = JOB_FREE;
    fw->next_emit++;
    pthread_cond_broadcast(&fw->turn);
    pthread_cond_broadcast(&fw->free_cv);
}

/* a drawing thread: its own GL context and renderer, made and freed on this thread
 * (a context is current on one thread at a time) */
static void *drawer_main(void *arg)
{
    fw_drawer *d = arg;
    cpd_frame_writer *fw = d->fw;
    const cpd_scenario *sc = &fw->m->sc;
    cpd_status st = cpd_frame_renderer_open(fw->m, fw->font_path, &d->ctx, &d->r);
    if (!st.code && !(d->rgba = malloc((size_t)sc->width_px * sc->height_px * 4)))
        st = cpd_error(CPD_ERR_RUNTIME, "out of memory for a %d x %d frame", sc->width_px, sc->height_px);
    pthread_mutex_lock(&fw->mu);
    d->init = st;
    d->ready = st.code ? -1 : 1;
    pthread_cond_broadcast(&fw->init_cv);
    while (!st.code) {
        fw_job *job;
        while (!(job = next_job(fw)) && !fw->closing)
            pthread_cond_wait(&fw->ready, &fw->mu);
        if (!job)
            break; /* closing, every frame drawn */
        if (job->state == JOB_SPEC)
            draw_early(fw, d, job);
        else
            draw_job(fw, d, job);
    }
    pthread_mutex_unlock(&fw->mu);
    if (d->r)
        cpdr_destroy(d->r);
    cpdr_glctx_destroy(d->ctx); /* after the renderer that draws in it */
    free(d->rgba);
    d->r = NULL, d->ctx = NULL, d->rgba = NULL;
    return NULL;
}

/* start the drawers and wait until each has its renderer; the first failure */
static cpd_status start_drawers(cpd_frame_writer *fw)
{
    for (int i = 0; i < fw->ndraw; i++) {
        fw->drawer[i].fw = fw;
        const int e = pthread_create(&fw->drawer[i].thread, NULL, drawer_main, &fw->drawer[i]);
        if (e != 0)
            return cpd_error(CPD_ERR_RUNTIME, "cannot start a drawing thread: %s", strerror(e));
        fw->drawer[i].started = 1;
    }
    cpd_status st = cpd_ok();
    pthread_mutex_lock(&fw->mu);
    for (int i = 0; i < fw->ndraw; i++) {
        while (fw->drawer[i].ready == 0)
            pthread_cond_wait(&fw->init_cv, &fw->mu);
        if (!st.code && fw->drawer[i].ready < 0)
            st = fw->drawer[i].init;
    }
    pthread_mutex_unlock(&fw->mu);
    if (!st.code)
        snprintf(fw->gl, sizeof fw->gl, "%s", cpdr_info(fw->drawer[0].r));
    return st;
}

cpd_status cpd_frame_writer_open(const cpd_model *m, const cpd_frame_writer_opts *o, cpd_frame_writer **out)
{
    const cpd_scenario *sc = &m->sc;
    *out = NULL;
    const int ndraw = o && o->draw_threads > 0 ? o->draw_threads : 1;
    const int npng = o && o->png_threads > 0 ? o->png_threads : 1;
    if (ndraw > CPD_FRAME_THREADS_MAX || npng > CPD_FRAME_THREADS_MAX)
        return cpd_error(CPD_ERR_INPUT, "frames: %d drawing and %d PNG threads, at most %d each", ndraw, npng,
                         CPD_FRAME_THREADS_MAX);
    cpd_frame_writer *fw = calloc(1, sizeof *fw);
    if (!fw)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory");
    fw->m = m;
    fw->font_path = o ? o->font_path : NULL;
    fw->video = o ? o->video : NULL;
    fw->ndraw = ndraw;
    fw->njobs = ndraw + 1; /* one filled by the caller while every drawer draws */
    fw->first_err = cpd_ok();
    pthread_mutex_init(&fw->mu, NULL);
    pthread_cond_init(&fw->ready, NULL);
    pthread_cond_init(&fw->free_cv, NULL);
    pthread_cond_init(&fw->turn, NULL);
    pthread_cond_init(&fw->init_cv, NULL);
    /* no PNG filter for frames: their flat regions compress as well unfiltered, and
     * 1280 x 720 frames encode in 7.2 ms instead of 8.1 (UP), 5 % smaller (README "Speed") */
    const cpdio_png_opts po = { .level = sc->png_level, .filter = 0 };
    fw->png_opts = po;
    cpd_status st =
        cpdio_png_queue_create_threads(sc->width_px, sc->height_px, 2 * npng + 2, npng, &po, &fw->queue);
    if (!st.code)
        st = start_drawers(fw);
    if (st.code) {
        cpd_frame_writer_close(fw);
        return st;
    }
    *out = fw;
    return cpd_ok();
}

void cpd_frame_writer_set_video(cpd_frame_writer *fw, cpdio_video *video)
{
    fw->video = video;
}

const char *cpd_frame_writer_gl(const cpd_frame_writer *fw)
{
    return fw->gl;
}

/* a free job slot, or NULL (fw->mu held) */
static fw_job *free_job(cpd_frame_writer *fw)
{
    for (int i = 0; i < fw->njobs; i++)
        if (fw->job[i].state == JOB_FREE)
            return &fw->job[i];
    return NULL;
}

cpd_status cpd_frame_writer_submit(cpd_frame_writer *fw, long frame, const cpd_scene *scn,
                                   const char *png_path)
{
    pthread_mutex_lock(&fw->mu);
    fw_job *job = NULL;
    while (!fw->failed && !(job = free_job(fw)))
        pthread_cond_wait(&fw->free_cv, &fw->mu);
    if (fw->failed) { /* report early so the caller stops producing frames */
        const cpd_status st = fw->first_err;
        pthread_mutex_unlock(&fw->mu);
        return st;
    }
    job->state = JOB_FILLING;
    /* drawn early with these very ranges: the same scene, so the same bytes */
    fw_early *e = png_path && frame >= 0 && frame < fw->nearly ? &fw->early[frame] : NULL;
    const fw_key key = key_of(scn);
    if (e && e->png && same_key(&key, &fw->key)) {
        job->png = e->png, job->png_len = e->len;
        fw->early_bytes -= e->len;
        e->png = NULL;
        fw->early_used++;
    }
    pthread_mutex_unlock(&fw->mu);
    cpd_status st = job->png ? cpd_ok() : cpd_scene_copy(scn, &job->scn);
    char *path = NULL;
    if (!st.code && png_path && !(path = strdup(png_path)))
        st = cpd_error(CPD_ERR_RUNTIME, "out of memory");
    pthread_mutex_lock(&fw->mu);
    if (st.code) {
        free(job->png), job->png = NULL;
        job->state = JOB_FREE;
    } else {
        job->path = path;
        job->seq = fw->next_seq++;
        job->state = JOB_READY;
        pthread_cond_signal(&fw->ready);
    }
    pthread_mutex_unlock(&fw->mu);
    return st;
}

cpd_status cpd_frame_writer_early(cpd_frame_writer *fw, long nframes, size_t max_bytes, int wait)
{
    pthread_mutex_lock(&fw->mu);
    drop_early(fw);
    free(fw->early);
    fw->early = nframes > 0 ? calloc((size_t)nframes, sizeof *fw->early) : NULL;
    fw->nearly = fw->early ? nframes : 0;
    fw->early_limit = max_bytes;
    fw->early_wait = wait;
    pthread_mutex_unlock(&fw->mu);
    return nframes > 0 && !fw->early ? cpd_error(CPD_ERR_RUNTIME, "out of memory") : cpd_ok();
}

void cpd_frame_writer_speculate(cpd_frame_writer *fw, long frame, const cpd_scene *scn)
{
    pthread_mutex_lock(&fw->mu);
    const fw_key key = key_of(scn);
    if (frame < 0 || frame >= fw->nearly || fw->video || fw->failed) {
        pthread_mutex_unlock(&fw->mu);
        return;
    }
    if (!same_key(&key, &fw->key)) { /* the ranges grew: the frames drawn so far are not the run's */
        drop_early(fw);
        fw->key = key;
        fw->key_frame = frame;
    }
    /* while the ranges still grow frame after frame (the start of a run), an early frame
     * would mostly be drawn for nothing: wait until they have held for a while */
    if (frame - fw->key_frame < CPD_FRAME_EARLY_SETTLE) {
        pthread_mutex_unlock(&fw->mu);
        return;
    }
    fw_job *job = free_job(fw);
    /* only with a drawer to spare: the simulation never waits for an early frame */
    if (!job || fw->early_bytes >= fw->early_limit) {
        pthread_mutex_unlock(&fw->mu);
        return;
    }
    job->state = JOB_FILLING;
    pthread_mutex_unlock(&fw->mu);
    const cpd_status st = cpd_scene_copy(scn, &job->scn);
    pthread_mutex_lock(&fw->mu);
    job->frame = frame;
    job->state = st.code ? JOB_FREE : JOB_SPEC;
    pthread_cond_signal(&fw->ready);
    while (fw->early_wait && job->state != JOB_FREE)
        pthread_cond_wait(&fw->free_cv, &fw->mu);
    pthread_mutex_unlock(&fw->mu);
}

long cpd_frame_writer_early_used(const cpd_frame_writer *fw)
{
    return fw->early_used;
}

cpd_status cpd_frame_writer_close(cpd_frame_writer *fw)
{
    if (!fw)
        return cpd_ok();
    pthread_mutex_lock(&fw->mu);
    fw->closing = 1;
    pthread_cond_broadcast(&fw->ready);
    pthread_mutex_unlock(&fw->mu);
    for (int i = 0; i < fw->ndraw; i++)
        if (fw->drawer[i].started)
            pthread_join(fw->drawer[i].thread, NULL);
    cpd_status st = fw->first_err;
    const cpd_status q = fw->queue ? cpdio_png_queue_finish(fw->queue) : cpd_ok();
    if (!st.code)
        st = q;
    for (int i = 0; i < fw->njobs; i++) {
        cpd_scene_destroy(&fw->job[i].scn);
        free(fw->job[i].path);
        free(fw->job[i].png);
    }
    drop_early(fw);
    free(fw->early);
    pthread_cond_destroy(&fw->init_cv);
    pthread_cond_destroy(&fw->turn);
    pthread_cond_destroy(&fw->free_cv);
    pthread_cond_destroy(&fw->ready);
    pthread_mutex_destroy(&fw->mu);
    free(fw);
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
