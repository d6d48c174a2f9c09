/* `curiepend run`: scenario -> model + state -> step loop -> observers (CSV trace,
 * renderer, PNG queue). Everything that can fail on bad input is checked before the
 * first file is written. */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "commands.h"
#include "curiepend/fault.h"
#include "curiepend/step.h"
#include "curiepend/glctx.h"
#include "curiepend/png_queue.h"
#include "curiepend/render.h"
#include "curiepend/run_folder.h"
#include "curiepend/run_range.h"
#include "curiepend/text_ft.h"
#include "curiepend/trace_csv.h"
#include "curiepend/video_pipe.h"
#include "curiepend/version.h"
#include "frame_writer.h"
#include "preflight.h"
#include "progress.h"
#include "run.h"

/* the signal that stopped the run (SIGINT, SIGTERM, SIGHUP), 0 while running */
static volatile sig_atomic_t interrupted = 0;

static void on_stop_signal(int sig)
{
    interrupted = sig;
}

/* in place before the first file is written: any of these stops the run like Ctrl-C */
static void catch_stop_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
}

static void run_usage(void)
{
    printf("usage: curiepend run [SCENARIO.ini] [--set section.key=value ...] [--out DIR] [--quiet] "
           "[--no-frames] [--font FILE]\n"
           "\n"
           "Simulates the scenario (default: the paper's 20-second case) and writes\n"
           "  DIR/trace.csv          one row per output step (output.trace_every), SI units in the names\n"
           "  DIR/scenario.ini       the effective scenario, so the run can be repeated\n"
           "  DIR/frames/frame_NNNNN.png  output.fps frames per simulated second (needs OSMesa;\n"
           "                         output.frames = false: none)\n"
           "  DIR/NAME.mp4|.webm     with --set output.video=NAME.mp4: the frames as a video, encoded\n"
           "                         while the run goes by the ffmpeg program (output.video_crf)\n"
           "  DIR/run_info.ini       program version, GL renderer, completion, wall time\n"
           "  DIR/run.h5             every snapshot (HDF5; output.archive = false turns it off):\n"
           "                         'curiepend resume DIR' continues an interrupted run from it\n"
           "\n"
           "  --out DIR      output folder (default: out)\n"
           "  --quiet        no progress bar (it is shown only when stderr is a terminal)\n"
           "  --no-frames    trace only, no rendering (no PNGs, no video)\n"
           "  --font FILE    TrueType/OpenType font of the frames' text (default: " CPDIO_FONT_DEFAULT ")\n"
           "  --set k=v      override a scenario key, e.g. --set magnet.gap_m=0.015 (repeatable)\n"
           "\n"
           "Ctrl-C (or SIGTERM, SIGHUP) stops the run cleanly: the trace keeps the rows computed so\n"
           "far, run_info.ini says complete = false, the exit status is 128 + the signal number.\n"
           "DIR is replaced as a whole when the run ends: until then it holds the previous run\n"
           "unchanged, even after kill -9. One run at a time may use DIR.\n"
           "\n"
           "Environment: CURIEPEND_GL_BACKEND=osmesa|egl|dummy (default osmesa; dummy draws\n"
           "nothing), CURIEPEND_SHADER_DIR=DIR reads shaders/*.vert|frag from DIR,\n"
           "CURIEPEND_DRAW_THREADS=N drawing threads with a GL context each (default 1),\n"
           "CURIEPEND_PNG_THREADS=N PNG encoders (default: the cores), CURIEPEND_EARLY_FRAMES=0\n"
           "draws no frame while a ranges = run run simulates (default 1). The frames' bytes do\n"
           "not depend on them. CURIEPEND_ARCHIVE_WRITER=sync writes run.h5 on the run loop's\n"
           "thread (default thread: the same bytes, written on a thread of its own).\n");
}

typedef struct run_ctx {
    const cpd_model *m;
    cpd_state *s;
    const char *out_dir; /* where the files go until commit: the run folder's staging folder */
    cpdio_run_folder *folder;
    int frames;
    const char *font_path;
    cpd_frame_writer *fw; /* the frame pipeline: drawing threads, PNG encoders */
    char gl[256];         /* its GL renderer, for run_info.ini ("": frames off) */
    cpd_scene scene;
    long frames_written; /* frames drawn (PNGs when output.frames, video frames when output.video) */
    cpdio_video *video;  /* output.video: ffmpeg encoding the frames as they are drawn */
    cpdio_trace trace;
    cpdio_archive *archive; /* DIR/run.h5, NULL when output.archive = false */
    long frame_k;           /* frame times passed: one snapshot (and frame) each */
    int resumed;
    int after;        /* ranges = run: the frames are drawn from the archive after the loop */
    int ranges_known; /* range_T_C, range_M_A_m hold the ranges drawn (not for = frame) */
    float range_T_C[2], range_M_A_m[2];
    cpd_run_range run_range; /* extremes of the snapshots written so far (ranges = run) */
    int early;               /* ranges = run: frames drawn early with the ranges so far */
    long frames_early;       /* frames written from those */
} run_ctx;

/* into dir (the staging folder); the comment names where it will be: final_dir */
static cpd_status write_scenario(const cpd_model *m, const char *dir, const char *final_dir)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/scenario.ini", dir);
    cpdio_afile a;
    cpd_status st = cpdio_afile_open(&a, path);
    if (st.code)
        return st;
    fprintf(a.f, "; effective scenario of a curiepend run: 'curiepend run %s/scenario.ini' repeats it\n",
            final_dir);
    cpd_scenario_write(&m->sc, a.f);
    cpd_model_write_derived(m, a.f);
    return cpdio_afile_commit(&a);
}

/* the colour ranges the frames used (output.T_range, M_range; README "Frames") */
static void write_ranges(const run_ctx *c, FILE *f)
{
    const cpd_scenario *sc = &c->m->sc;
    const char *what[2] = { "T", "M" };
    const cpd_range_mode mode[2] = { sc->T_range, sc->M_range };
    const float *r[2] = { c->range_T_C, c->range_M_A_m };
    const char *unit[2] = { "C", "A_m" };
    for (int i = 0; i < 2; i++) {
        fprintf(f, "%s_range = %s\n", what[i], cpd_range_mode_name(mode[i]));
        if (mode[i] == CPD_RANGE_FRAME)
            fprintf(f, "%s_range_%s = per frame (each frame's own min and max)\n", what[i], unit[i]);
        else if (c->ranges_known)
            fprintf(f, "%s_range_%s = %.9g, %.9g\n", what[i], unit[i], r[i][0], r[i][1]);
        else
            fprintf(f, "%s_range_%s = none (no frame drawn)\n", what[i], unit[i]);
    }
}

static cpd_status write_run_info(const run_ctx *c, int complete, double wall_s, const char *error)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/run_info.ini", c->out_dir);
    cpdio_afile a;
    cpd_status st = cpdio_afile_open(&a, path);
    if (st.code)
        return st;
    fprintf(a.f, "[run]\nprogram = curiepend " CPD_VERSION "\nrun_id = %s\n", cpdio_run_folder_id(c->folder));
    fprintf(a.f, "; every file beside this one was written by this run (README \"The output folder\")\n");
    fprintf(a.f, "complete = %s\n", complete ? "true" : "false");
    if (interrupted)
        fprintf(a.f, "stopped_by_signal = %d\n", (int)interrupted);
    fprintf(a.f, "steps = %ld\nsteps_planned = %ld\n", c->s->step, c->m->nsteps);
    fprintf(a.f, "t_end_s = %.10g\nt_reached_s = %.10g\n", c->m->sc.t_end_s, c->s->t_s);
    fprintf(a.f, "trace_rows = %ld\nframes = %ld\nwall_s = %.3f\n", c->trace.rows,
            c->m->sc.frames ? c->frames_written : 0, wall_s);
    if (c->early)
        fprintf(a.f,
                "; frames drawn while the run simulated, with its final colour ranges\nframes_early = %ld\n",
                c->frames_early);
    if (c->frames && c->frames_written < c->frame_k)
        fprintf(a.f,
                "; stopped while drawing the frames: 'curiepend resume' draws them\nframes_missing = %ld\n",
                c->frame_k - c->frames_written);
    if (c->m->sc.video[0])
        fprintf(a.f, "video = %s\nvideo_frames = %ld\n", c->m->sc.video, c->frames ? c->frames_written : 0);
    fprintf(a.f, "gl = %s\n", c->gl[0] ? c->gl : "none (frames off)");
    write_ranges(c, a.f);
    if (error)
        fprintf(a.f, "error = %s\n", error);
    return cpdio_afile_commit(&a);
}

/* the program, not the renderer, reads the environment and decides the font; the
 * drawing threads have their GL contexts before any file is written */
static cpd_status open_renderer(run_ctx *c)
{
    cpd_frame_writer_opts o = { .font_path = c->font_path };
    cpd_status st = cpd_frame_writer_opts_env(&o);
    if (!st.code)
        st = cpd_frame_writer_open(c->m, &o, &c->fw);
    if (!st.code)
        snprintf(c->gl, sizeof c->gl, "%s", cpd_frame_writer_gl(c->fw));
    /* ranges = run: the drawing threads would idle until the simulation ends; they draw
     * frames early with the ranges so far (frame_writer.h), PNGs only */
    const cpd_scenario *sc = &c->m->sc;
    c->early = !st.code && o.early && c->after && sc->frames && !sc->video[0] && sc->archive;
    if (c->early)
        st = cpd_frame_writer_early(c->fw, cpd_preflight_frames(sc),
                                    CPD_FRAME_EARLY_MIB << 20, o.early == 2);
    return st;
}

/* scn as frame k: drawn on the pipeline's threads while the caller goes on, into its
 * PNG (output.frames) and its video frame */
static cpd_status draw_scene(run_ctx *c, const cpd_scene *scn, long k)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/frames/frame_%05ld.png", c->out_dir, k);
    cpd_status st = cpd_frame_writer_submit(c->fw, k, scn, c->m->sc.frames ? path : NULL);
    if (st.code)
        return st;
    memcpy(c->range_T_C, scn->T_range_C, sizeof c->range_T_C);
    memcpy(c->range_M_A_m, scn->M_range_A_m, sizeof c->range_M_A_m);
    c->ranges_known = 1;
    c->frames_written++;
    return cpd_ok();
}

/* a frame as the run goes (ranges span, fixed or frame) */
static cpd_status draw_frame(run_ctx *c)
{
    if (!c->frames || c->after)
        return cpd_ok();
    cpd_status st = cpd_scene_update(c->m, c->s, &c->scene);
    return st.code ? st : draw_scene(c, &c->scene, c->frame_k);
}

static cpd_status draw_visit(void *ctx, long k, cpd_state *s, const cpd_scene *scn)
{
    (void)s;
    run_ctx *c = ctx;
    if (interrupted) /* stop drawing; the run is then incomplete (run_info.ini) */
        return cpd_error(CPD_ERR_RUNTIME, "stopped by signal %d while drawing frames", (int)interrupted);
    cpd_status st = draw_scene(c, scn, k);
    cpdio_fault_point("frame_draw"); /* tests: killed while the frames are drawn after the run */
    return st;
}

/* ranges = run: with every snapshot in the archive, the whole run's extremes are known;
 * every frame (a resumed run's too) is drawn from the snapshots, as `curiepend render`
 * draws them, so the three give the same bytes. After a solver error the frames up to
 * it are drawn (with the extremes so far); after a stop signal none. */
static cpd_status draw_after(run_ctx *c, cpd_status loop_st)
{
    if (!c->frames || !c->after || !c->archive || c->frame_k == 0 || interrupted)
        return loop_st;
    /* every snapshot in the file and the writer thread stopped before HDF5 reads; after
     * a failed write the gathered extremes may hold snapshots handed over but dropped */
    const cpd_status ws = cpdio_archive_sync(c->archive);
    if (ws.code && !loop_st.code)
        loop_st = ws;
    if (cpdio_archive_count(c->archive) == 0)
        return loop_st;
    cpd_state s2;
    cpd_scene scn;
    memset(&scn, 0, sizeof scn);
    c->frames_written = 0;
    cpd_status st = cpd_state_create_static(c->m, &s2);
    if (!st.code) {
        /* the extremes gathered as the snapshots were written: the archive's own
         * (curiepend/run_range.h), without reading it a second time; after a failed
         * write the archive's, read from the snapshots it holds */
        st = ws.code ? cpd_archive_run_ranges(c->archive, &scn) : cpd_run_range_to_scene(&c->run_range, &scn);
        if (!st.code)
            st = cpd_replay(c->archive, cpdio_archive_count(c->archive) - 1, c->m, &s2, &scn, draw_visit, c);
        cpd_state_destroy(&s2);
    }
    cpd_scene_destroy(&scn);
    if (interrupted)
        return loop_st; /* the signal is reported as such */
    return loop_st.code ? loop_st : st;
}

/* frame k shows t = k / fps: due at the first step within half a step of it, never
 * past the end (fps <= 1 / dt is checked by the scenario, so never twice in a step) */
static int frame_due(const run_ctx *c)
{
    if (!c->frames && !c->archive)
        return 0;
    const double t_next = (double)c->frame_k / c->m->sc.fps;
    const double t_last = (double)c->m->nsteps * c->m->dt_s + 1e-9 * c->m->dt_s;
    return t_next <= t_last && c->s->t_s + 0.5 * c->m->dt_s >= t_next;
}

/* at every frame time: the frame and the archive's snapshot (with the trace rows so far) */
static cpd_status frame_time(run_ctx *c)
{
    cpd_status st = draw_frame(c);
    if (!st.code && c->archive) {
        const char *rows;
        size_t len;
        cpdio_trace_take_pending(&c->trace, &rows, &len);
        st = cpdio_archive_append(c->archive, c->m, c->s, rows, len);
        if (!st.code)
            cpd_run_range_add(&c->run_range, c->m, c->s);
    }
    if (!st.code && c->early) { /* c->scene is free: the frames are drawn after the run */
        st = cpd_run_range_to_scene(&c->run_range, &c->scene);
        if (!st.code)
            st = cpd_scene_update(c->m, c->s, &c->scene);
        if (!st.code)
            cpd_frame_writer_speculate(c->fw, c->frame_k, &c->scene);
    }
    c->frame_k++;
    return st;
}

static cpd_status loop(run_ctx *c, int quiet)
{
    cpd_progress prog;
    cpd_progress_start(&prog, c->m->nsteps, quiet);
    cpd_status st = c->resumed ? cpd_ok() : cpdio_trace_row(&c->trace, c->m, c->s);
    if (!st.code && !c->resumed && frame_due(c))
        st = frame_time(c);
    while (!st.code && c->s->step < c->m->nsteps && !interrupted) {
        st = cpd_step(c->m, c->s);
        if (st.code)
            break;
        /* tests: a kill between two snapshots' writes, every snapshot handed over
         * committed (the writer thread idle), as before the thread existed */
        if (cpdio_fault_due("step")) {
            cpdio_archive_sync(c->archive);
            raise(SIGKILL);
        }
        if (c->s->step % c->m->sc.trace_every == 0 || c->s->step == c->m->nsteps)
            st = cpdio_trace_row(&c->trace, c->m, c->s);
        if (!st.code && frame_due(c))
            st = frame_time(c);
        cpd_progress_update(&prog, c->s->step, c->s->t_s);
    }
    cpd_progress_finish(&prog, c->s->step, c->s->t_s);
    return st;
}

/* frames/frame_NNNNN.png present for k < n */
static long count_frames(const char *dir, long n)
{
    long have = 0;
    char path[4200];
    for (long k = 0; k < n; k++) {
        snprintf(path, sizeof path, "%s/frames/frame_%05ld.png", dir, k);
        have += access(path, F_OK) == 0;
    }
    return have;
}

/* the renderer first (GL context, font: no file yet), then the run folder */
static cpd_status setup(run_ctx *c, const char *out_dir, int frames, cpd_run_resume *resume)
{
    c->out_dir = out_dir;
    c->frames = frames;
    const cpd_scenario *sc = &c->m->sc;
    int writer_thread = 1;
    cpd_status wm = cpd_run_archive_writer_mode(&writer_thread);
    if (wm.code)
        return wm;
    c->after = cpd_frames_after_run(sc);
    if (c->frames && !sc->frames && !sc->video[0])
        c->frames = 0; /* output.frames = false and no video: nothing to draw */
    cpdio_video_opts vo = { .path = sc->video,
                            .width_px = sc->width_px,
                            .height_px = sc->height_px,
                            .fps = sc->fps,
                            .crf = sc->video_crf };
    cpd_status st = c->frames && sc->video[0] ? cpdio_video_check(&vo) : cpd_ok(); /* ffmpeg: no file yet */
    if (!st.code && c->frames)
        st = open_renderer(c);
    if (st.code)
        return st;
    if (resume)
        c->folder = resume->folder, resume->folder = NULL;
    else
        st = cpdio_run_folder_open(out_dir, &c->folder);
    if (st.code)
        return st;
    c->out_dir = cpdio_run_folder_work(c->folder);
    if (c->frames) {
        char frames_dir[4096], video_path[4096];
        snprintf(frames_dir, sizeof frames_dir, "%s/frames", c->out_dir);
        st = sc->frames ? cpdio_prepare_dir(frames_dir) : cpd_ok();
        snprintf(video_path, sizeof video_path, "%s/%s", c->out_dir, sc->video);
        vo.path = video_path;
        if (resume) /* resume opened it and fed it the frames before the snapshot */
            c->video = resume->video, resume->video = NULL;
        else if (!st.code && sc->video[0])
            st = cpdio_video_open(&vo, &c->video);
        if (st.code)
            return st;
        cpd_frame_writer_set_video(c->fw, c->video);
    }
    char path[4096];
    snprintf(path, sizeof path, "%s/trace.csv", c->out_dir);
    c->trace.mirror = c->m->sc.archive;
    cpd_run_range_init(&c->run_range);
    if (!resume) {
        st = cpdio_trace_open(&c->trace, path);
        if (!st.code)
            st = cpd_run_archive_create(c->m, c->out_dir, c->frames, &c->archive);
        return st.code ? st : cpd_run_archive_start(c->archive, writer_thread);
    }
    c->resumed = 1;
    c->archive = resume->archive, resume->archive = NULL;
    c->scene = resume->scene, memset(&resume->scene, 0, sizeof resume->scene);
    c->run_range = resume->run_range; /* of the snapshots before the one it continues from */
    c->frame_k = c->frames_written = resume->frame_k;
    if (c->frames && c->after) /* resume drew none: count what an earlier process left */
        c->frames_written = count_frames(c->out_dir, c->frame_k);
    st = cpdio_trace_open_with(&c->trace, path, resume->trace_rows, resume->trace_len);
    free(resume->trace_rows), resume->trace_rows = NULL;
    return st.code ? st : cpd_run_archive_start(c->archive, writer_thread);
}

/* Close every file in the staging folder; when all of them are written the folder
 * is committed (complete, interrupted or stopped by a solver error: run_info.ini
 * says which), otherwise it is dropped and --out keeps the previous run whole. */
static cpd_status finish(run_ctx *c, cpd_status st, double t0)
{
    c->frames_early = c->fw ? cpd_frame_writer_early_used(c->fw) : 0;
    cpd_status q = cpd_frame_writer_close(c->fw); /* every frame submitted drawn and written */
    c->fw = NULL;
    if (c->video && q.code)
        cpdio_video_abort(c->video);
    else if (c->video)
        q = cpdio_video_close(c->video); /* the video of the frames so far, renamed into place */
    c->video = NULL;
    if (!st.code)
        st = q;
    cpd_status ac = cpdio_archive_close(c->archive); /* every complete snapshot is in it */
    c->archive = NULL;
    if (!st.code)
        st = ac;
    cpd_status tc = cpdio_trace_close(&c->trace); /* complete rows so far are good rows */
    if (!st.code)
        st = tc;
    /* the scenario is written after its trace, so the pair in the folder always matches */
    cpd_status ws = tc.code ? tc : write_scenario(c->m, c->out_dir, cpdio_run_folder_dir(c->folder));
    if (!st.code)
        st = ws;
    /* every planned step done is complete, even when a stop signal came after the last one */
    /* complete = every step simulated; a stop while the frames are drawn after the run
     * (ranges = run) leaves fewer frames, counted as such, which resume draws */
    const int complete = !st.code && c->s->step == c->m->nsteps;
    cpd_status ri = write_run_info(c, complete, cpd_wall_s() - t0, st.code ? st.msg : NULL);
    if (!st.code)
        st = ri;
    if ((q.code || tc.code || ws.code || ri.code) && c->frame_k > 0 && c->m->sc.archive) {
        cpdio_run_folder_keep(c->folder); /* its run.h5 holds every snapshot so far */
        return cpd_error(CPD_ERR_RUNTIME,
                         "%s (--out %s left as it was; 'curiepend resume %s' continues the run)", st.msg,
                         cpdio_run_folder_dir(c->folder), cpdio_run_folder_dir(c->folder));
    }
    if (q.code || tc.code || ws.code || ri.code)
        return cpd_error(CPD_ERR_RUNTIME, "%s (--out %s left as it was)", st.msg,
                         cpdio_run_folder_dir(c->folder));
    cpd_status cm = cpdio_run_folder_commit(c->folder);
    return st.code ? st : cm;
}

/* solver.threads = 0 (auto): both cores for the step when nothing else of the run wants
 * one: no frames or video (llvmpipe's threads and the PNG encoder) and no archive (its
 * writer); else one thread (README "Speed", two cores). A map point is always 1 (map_cmd.c
 * runs one point per process, --jobs N of them). */
static int run_threads(const cpd_model *m, int frames)
{
    if (m->sc.threads > 0)
        return m->sc.threads;
    const int draws = frames && (m->sc.frames || m->sc.video[0]);
    const long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    return !draws && !m->sc.archive && ncpu >= 2 ? 2 : 1;
}

int cpd_cmd_run(int argc, char **argv)
{
    const char *out_dir = "out";
    const char *font_path = CPDIO_FONT_DEFAULT;
    int quiet = 0, no_frames = 0;
    const cpd_opt opts[] = {
        { "--out", CPD_OPT_STRING, NULL, &out_dir },
        { "--quiet", CPD_OPT_FLAG, &quiet, NULL },
        { "--no-frames", CPD_OPT_FLAG, &no_frames, NULL },
        { "--font", CPD_OPT_STRING, NULL, &font_path },
    };
    cpd_cli cli;
    cpd_status st = cpd_cli_parse(argc, argv, opts, 4, &cli);
    if (st.code)
        return cpd_cli_fail("run", st);
    if (cli.help) {
        run_usage();
        return 0;
    }
    catch_stop_signals();
    cpd_model m;
    st = cpd_cli_model(&cli, &m);
    if (st.code)
        return cpd_cli_fail("run", st);
    int frames = !no_frames;
    if (frames && !cpdr_available()) {
        fprintf(stderr, "curiepend run: frames need OSMesa: this curiepend was built without it (install "
                        "libosmesa6-dev and rebuild); writing the trace only (--no-frames silences this)\n");
        frames = 0;
    }
    const cpd_preflight_opts pre = {
        .frames = frames, .out_dir = out_dir, .cmd = "run", .font_path = font_path
    };
    st = cpd_preflight(&m, &pre);
    if (st.code) {
        cpd_model_destroy(&m);
        return cpd_cli_fail("run", st);
    }
    m.threads = run_threads(&m, frames);
    cpd_state s;
    st = cpd_state_create(&m, &s);
    if (st.code) {
        cpd_model_destroy(&m);
        return cpd_cli_fail("run", st);
    }
    const int rc = cpd_run_execute(&m, &s, out_dir, quiet, frames, font_path, NULL);
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
    return rc;
}

int cpd_run_execute(const cpd_model *m, cpd_state *s, const char *out_dir, int quiet, int frames,
                    const char *font_path, cpd_run_resume *resume)
{
    cpd_status st;
    run_ctx c;
    memset(&c, 0, sizeof c);
    c.m = m;
    c.s = s;
    c.font_path = font_path ? font_path : CPDIO_FONT_DEFAULT;
    const double t0 = cpd_wall_s();
    st = setup(&c, out_dir, frames, resume);
    if (st.code) {
        cpd_frame_writer_close(c.fw);
        c.fw = NULL;
        cpdio_trace_abort(&c.trace);
        cpdio_archive_close(c.archive);
    } else {
        st = loop(&c, quiet);
        st = draw_after(&c, st);
        st = finish(&c, st, t0);
    }
    cpdio_video_abort(c.video); /* only when setup or finish did not close it */
    const long steps_done = s->step, frames_done = c.frames_written;
    cpd_scene_destroy(&c.scene);
    cpdio_run_folder_close(c.folder);
    if (st.code)
        return cpd_cli_fail("run", st);
    if (interrupted) {
        fprintf(stderr,
                "curiepend run: stopped by signal %d at step %ld; %s/trace.csv holds the rows so far\n",
                (int)interrupted, steps_done, out_dir);
        return 128 + (int)interrupted;
    }
    if (!quiet)
        fprintf(stderr, "curiepend run: %ld steps, %ld frames in %.2f s -> %s/\n", steps_done, frames_done,
                cpd_wall_s() - t0, out_dir);
    return 0;
}
