/* `curiepend resume DIR [--set time.t_end_s=T] [--quiet]`: continue a run from the last
 * complete snapshot of DIR/run.h5 (after Ctrl-C, SIGTERM, a full disk or kill -9), or
 * extend a finished run to a later t_end. The archive is rebuilt up to that snapshot
 * by replaying the same writes the run made (so its bytes are those of an uninterrupted
 * run), missing frames are drawn again from the snapshots, and the run loop continues
 * from the restored state (curiepend/snapshot.h: bit-identical steps). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "commands.h"
#include "curiepend/run_folder.h"
#include "curiepend/scenario_ini.h"
#include "curiepend/video_pipe.h"
#include "frame_writer.h"
#include "preflight.h"
#include "run.h"

static void resume_usage(void)
{
    printf("usage: curiepend resume DIR [--set time.t_end_s=T] [--quiet]\n"
           "\n"
           "Continues the run in DIR from the last complete snapshot of DIR/run.h5: after Ctrl-C,\n"
           "SIGTERM, a full disk or kill -9 at any moment. The finished trace.csv, frames and\n"
           "run.h5 are byte-identical to those of an uninterrupted run. With --set time.t_end_s\n"
           "a run (finished or not) is extended to a later end time (its frames are drawn again:\n"
           "the strip chart's time axis changes). The scenario is the archived one: any other key\n"
           "is refused, as is an archive of another program version or a DIR/scenario.ini that is\n"
           "not the archive's scenario.\n");
}

typedef struct resume_ctx {
    const cpd_model *m;
    const char *work; /* the staging folder the run continues in */
    cpdio_archive *out;
    const char *trace; /* rows up to the snapshot */
    const double *ends;
    int frames, redraw_all;
    int draw; /* draw missing frames now (not with ranges = run: the run draws them all at its end) */
    cpd_frame_writer *fw;     /* drawing threads, PNG encoders and the video, in frame order */
    cpdio_video *video;       /* output.video: re-encoded from frame 0, as the run encoded it */
    cpd_run_range *run_range; /* the extremes of the snapshots replayed (ranges = run) */
} resume_ctx;

static cpd_status visit(void *ctx, long k, cpd_state *s, const cpd_scene *scn)
{
    resume_ctx *r = ctx;
    const size_t from = k ? (size_t)r->ends[k - 1] : 0, to = (size_t)r->ends[k];
    cpd_status st = cpdio_archive_append(r->out, r->m, s, r->trace + from, to - from);
    if (!st.code)
        cpd_run_range_add(r->run_range, r->m, s);
    if (st.code || !r->draw)
        return st;
    char path[4200];
    snprintf(path, sizeof path, "%s/frames/frame_%05ld.png", r->work, k);
    /* a PNG the killed run finished is kept; the video (the run's encoder died with it)
     * gets every frame again, in order, so the encoder sees what it saw in the run */
    const int png = r->m->sc.frames && (r->redraw_all || access(path, F_OK) != 0);
    if (png || r->video)
        st = cpd_frame_writer_submit(r->fw, k, scn, png ? path : NULL);
    return st;
}

/* output.video: the encoder for the whole video, into the staging folder (checked first:
 * a missing ffmpeg is refused before any file is written) */
static cpd_status open_video(const cpd_model *m, const char *work, cpdio_video **out)
{
    const cpd_scenario *sc = &m->sc;
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", work, sc->video);
    const cpdio_video_opts vo = { .path = path,
                                  .width_px = sc->width_px,
                                  .height_px = sc->height_px,
                                  .fps = sc->fps,
                                  .crf = sc->video_crf };
    cpd_status st = cpdio_video_check(&vo);
    return st.code ? st : cpdio_video_open(&vo, out);
}

static cpd_status scenario_text_of(const cpd_scenario *sc, char **out)
{
    size_t len = 0;
    FILE *f = open_memstream(out, &len);
    if (!f)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory");
    cpd_scenario_write(sc, f);
    return fclose(f) == 0 ? cpd_ok() : cpd_error(CPD_ERR_RUNTIME, "out of memory");
}

/* DIR/scenario.ini, when present, must be the archive's scenario (up to t_end) */
static cpd_status check_folder_scenario(const char *dir, const cpd_scenario *archived)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/scenario.ini", dir);
    if (access(path, F_OK) != 0)
        return cpd_ok();
    cpd_scenario sf, sa = *archived;
    cpd_scenario_defaults(&sf);
    cpd_status st = cpdio_scenario_load(&sf, path);
    if (st.code)
        return st;
    sf.t_end_s = sa.t_end_s;
    char *ta = NULL, *tf = NULL;
    st = scenario_text_of(&sa, &ta);
    if (!st.code)
        st = scenario_text_of(&sf, &tf);
    if (!st.code && strcmp(ta, tf) != 0)
        st = cpd_error(CPD_ERR_INPUT,
                       "%s is another scenario than %s/run.h5's (another run wrote into %s?): "
                       "refusing to mix them",
                       path, dir, dir);
    free(ta);
    free(tf);
    return st;
}

/* the snapshot to continue from: the last one, or for a changed t_end the last one
 * before both ends (the trace's closing row at the old end is not part of the new run) */
static cpd_status pick_snapshot(cpdio_archive *a, const cpd_model *m0, const cpd_model *m, long *K)
{
    const long n = cpdio_archive_count(a);
    if (n < 1)
        return cpd_error(CPD_ERR_INPUT, "%s has no complete snapshot yet: start the run again",
                         "the archive");
    double *steps = malloc(sizeof(double) * (size_t)n);
    if (!steps)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory");
    cpd_status st = cpdio_archive_column(a, "step", steps);
    long k = n - 1;
    if (!st.code && m->nsteps != m0->nsteps) {
        const double lim = (double)(m->nsteps < m0->nsteps ? m->nsteps : m0->nsteps);
        while (k >= 0 && steps[k] >= lim)
            k--;
        if (k < 0)
            st = cpd_error(CPD_ERR_INPUT, "no snapshot before t_end = %g s", m->sc.t_end_s);
    }
    free(steps);
    *K = k;
    return st;
}

typedef struct resume_job {
    const char *dir;
    int quiet;
    cpdio_archive *in;
    cpd_model m0, m;
    cpd_state s;
    char tmp[4200];
    cpd_run_resume rs;
    double *ends;
    int frames;
} resume_job;

static cpd_status rebuild(resume_job *j, long K)
{
    j->frames = cpdio_archive_frames(j->in);
    const char *work = cpdio_run_folder_work(j->rs.folder);
    cpd_run_range_init(&j->rs.run_range);
    resume_ctx r = { .m = &j->m, .work = work, .frames = j->frames, .run_range = &j->rs.run_range };
    r.redraw_all = j->m.nsteps != j->m0.nsteps;
    r.draw = r.frames && !cpd_frames_after_run(&j->m.sc);
    char *text = NULL;
    size_t len = 0;
    cpd_status st = cpdio_archive_trace(j->in, K, &text, &len);
    /* cpdio_archive_column fills one value per snapshot in the file, which may be more
     * than the K + 1 the replay uses (a longer t_end resumes from an earlier one) */
    const long nsnap = cpdio_archive_count(j->in);
    j->ends = malloc(sizeof(double) * (size_t)(nsnap > K + 1 ? nsnap : K + 1));
    if (!st.code && !j->ends)
        st = cpd_error(CPD_ERR_RUNTIME, "out of memory");
    if (!st.code)
        st = cpdio_archive_column(j->in, "trace/end", j->ends);
    char *stext = NULL;
    if (!st.code)
        st = cpd_run_scenario_text(&j->m, &stext);
    snprintf(j->tmp, sizeof j->tmp, "%s/run.h5.tmp.%ld", work, (long)getpid());
    if (!st.code)
        st = cpdio_archive_create(j->tmp, &j->m, stext, CPD_PROGRAM, r.frames, &j->rs.archive);
    free(stext);
    cpd_frame_writer_opts fo = { 0 };
    if (!st.code && r.draw)
        st = cpd_frame_writer_opts_env(&fo);
    if (!st.code && r.draw)
        st = cpd_frame_writer_open(&j->m, &fo, &r.fw);
    if (!st.code && r.frames && j->m.sc.video[0])
        st = open_video(&j->m, work, &j->rs.video);
    r.video = j->rs.video;
    if (r.fw)
        cpd_frame_writer_set_video(r.fw, r.video);
    r.out = j->rs.archive;
    r.trace = text;
    r.ends = j->ends;
    if (!st.code)
        st = cpd_replay(j->in, K, &j->m, &j->s, &j->rs.scene, visit, &r);
    cpd_status fc = cpd_frame_writer_close(r.fw); /* every frame drawn, written, in the video */
    if (!st.code)
        st = fc;
    j->rs.trace_rows = text;
    j->rs.trace_len = len;
    j->rs.frame_k = K + 1;
    return st;
}

static int resume_run(resume_job *j, const cpd_cli *cli)
{
    static const char *const allowed[] = { "time.t_end_s=" };
    /* the folder lock first: the archive to continue is the newest of DIR's and a dead
     * staging folder's */
    cpd_status st = cpdio_run_folder_adopt(j->dir, &j->rs.folder);
    const char *src = st.code ? "" : cpdio_run_folder_source(j->rs.folder);
    if (!st.code)
        st = cpd_archive_model(src, NULL, 0, allowed, 1, &j->in, &j->m0);
    cpd_scenario sc;
    if (!st.code) {
        st = check_folder_scenario(src, &j->m0.sc);
        sc = j->m0.sc;
    }
    for (int i = 0; !st.code && i < cli->nsets; i++)
        st = strncmp(cli->sets[i], allowed[0], strlen(allowed[0])) == 0
                 ? cpd_scenario_set(&sc, cli->sets[i], "--set")
                 : cpd_error(CPD_ERR_INPUT,
                             "--set %s: resume continues the archived scenario; only "
                             "time.t_end_s may change",
                             cli->sets[i]);
    if (!st.code)
        st = cpd_scenario_validate(&sc);
    if (!st.code)
        st = cpd_model_create(&sc, &j->m);
    if (!st.code) {
        const cpd_preflight_opts pre = { .frames = cpdio_archive_frames(j->in),
                                         .out_dir = j->dir,
                                         .cmd = "resume" };
        st = cpd_preflight(&j->m, &pre);
    }
    int writer_thread = 1; /* checked here too: the rebuild below writes files */
    if (!st.code)
        st = cpd_run_archive_writer_mode(&writer_thread);
    if (!st.code)
        st = cpd_state_create(&j->m, &j->s);
    if (!st.code && cpdio_archive_count(j->in) == 0) { /* killed before its first snapshot */
        const int frames = cpdio_archive_frames(j->in);
        cpdio_archive_close(j->in);
        j->in = NULL;
        if (!j->quiet)
            fprintf(stderr, "curiepend resume: %s/run.h5 has no snapshot yet: running from t = 0\n", j->dir);
        cpdio_run_folder_close(j->rs.folder); /* a new run from t = 0 opens the folder itself */
        j->rs.folder = NULL;
        return cpd_run_execute(&j->m, &j->s, j->dir, j->quiet, frames, NULL, NULL);
    }
    long K = 0;
    if (!st.code)
        st = pick_snapshot(j->in, &j->m0, &j->m, &K);
    if (!st.code)
        st = rebuild(j, K);
    if (!st.code) {
        cpdio_archive_close(j->in);
        j->in = NULL;
        char path[4200];
        snprintf(path, sizeof path, "%s/run.h5", cpdio_run_folder_work(j->rs.folder));
        st = cpdio_archive_rename(j->rs.archive, path);
    }
    if (st.code) {
        cpdio_archive_close(j->rs.archive);
        j->rs.archive = NULL;
        remove(j->tmp);
        /* an interrupted run's staging folder taken over holds its only archive: keep it */
        if (j->rs.folder &&
            strcmp(cpdio_run_folder_source(j->rs.folder), cpdio_run_folder_work(j->rs.folder)) == 0)
            cpdio_run_folder_keep(j->rs.folder);
        return cpd_cli_fail("resume", st);
    }
    if (!j->quiet)
        fprintf(stderr, "curiepend resume: continuing %s from snapshot %ld (t = %.6g s, step %ld)\n", j->dir,
                K, j->s.t_s, j->s.step);
    return cpd_run_execute(&j->m, &j->s, j->dir, j->quiet, j->frames, NULL, &j->rs);
}

int cpd_cmd_resume(int argc, char **argv)
{
    int quiet = 0;
    const cpd_opt opts[] = { { "--quiet", CPD_OPT_FLAG, &quiet, NULL } };
    cpd_cli cli;
    cpd_status st = cpd_cli_parse(argc, argv, opts, 1, &cli);
    if (st.code)
        return cpd_cli_fail("resume", st);
    if (cli.help) {
        resume_usage();
        return 0;
    }
    if (!cli.scenario_path)
        return cpd_cli_fail("resume",
                            cpd_error(CPD_ERR_INPUT, "resume needs the run folder: curiepend resume DIR"));
    resume_job j;
    memset(&j, 0, sizeof j);
    j.dir = cli.scenario_path;
    j.quiet = quiet;
    const int rc = resume_run(&j, &cli);
    cpdio_archive_close(j.in);
    cpdio_archive_close(j.rs.archive);
    cpdio_video_abort(j.rs.video); /* only when the run did not take it over */
    cpdio_run_folder_close(j.rs.folder);
    cpd_scene_destroy(&j.rs.scene);
    free(j.rs.trace_rows);
    free(j.ends);
    cpd_state_destroy(&j.s);
    cpd_model_destroy(&j.m);
    cpd_model_destroy(&j.m0);
    return rc;
}
