/* `curiepend render DIR --out DIR2 [--set output.KEY=V ...] [--from T0] [--to T1]
 * [--every N]`: frames from the archive DIR/run.h5 without simulating. With the run's
 * own output keys every PNG is the run's, byte for byte; another size, layout, colour
 * range or cut-away gives new frames. Frame numbers are global (snapshot k of a
 * selection with --every N is frame k / N), so jobs rendering disjoint time ranges
 * write into one folder. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "commands.h"
#include "curiepend/atomic_file.h"
#include "curiepend/video_pipe.h"
#include "frame_writer.h"
#include "preflight.h"

static void render_usage(void)
{
    printf("usage: curiepend render DIR --out DIR2 [--set output.KEY=VALUE ...] [--from T0_s] [--to T1_s]\n"
           "                        [--every N] [--quiet]\n"
           "\n"
           "Draws frames from the archive DIR/run.h5 without simulating, into DIR2/frame_NNNNN.png\n"
           "and, with --set output.video=NAME.mp4 (or .webm), into the video DIR2/NAME.mp4 at\n"
           "output.fps / N frames per second (ffmpeg; output.video_crf); output.frames=false: the\n"
           "video only, no PNGs.\n"
           "  --set output.KEY=V  any output key: width_px, height_px, layout, cutaway, isotherms_C,\n"
           "                      T_range (run, frame, span, fixed with T_min_C, T_max_C), M_range\n"
           "                      (M_min_A_m, M_max_A_m), png_level, frames, video, video_crf (other keys\n"
           "                      are refused: the run is fixed)\n"
           "  --from, --to        the simulated time range [s] (default: the whole run)\n"
           "  --every N           every N-th snapshot (output.fps / N frames per simulated second)\n"
           "Frame k / N shows snapshot k (t = k / output.fps): numbers are global, so jobs rendering\n"
           "disjoint ranges write into one folder. With the run's own output keys the PNGs are the\n"
           "run's frames byte for byte. DIR is only read; DIR2 may not be DIR.\n");
}

typedef struct render_job {
    const char *dir, *out;
    double from_s, to_s;
    long every;
    cpd_frame_writer *fw; /* drawing threads, PNG encoders and the video, in frame order */
    long written;         /* frames submitted */
    cpdio_video *video;   /* output.video: ffmpeg encoding the frames as they are drawn */
    int pngs;             /* output.frames */
    const double *t_s;
} render_job;

static cpd_status visit(void *ctx, long k, cpd_state *s, const cpd_scene *scn)
{
    (void)s;
    render_job *j = ctx;
    if (k % j->every != 0 || j->t_s[k] < j->from_s || j->t_s[k] > j->to_s)
        return cpd_ok();
    char path[4200];
    snprintf(path, sizeof path, "%s/frame_%05ld.png", j->out, k / j->every);
    /* drawn on the writer's threads while the next snapshot is read */
    cpd_status st = cpd_frame_writer_submit(j->fw, k / j->every, scn, j->pngs ? path : NULL);
    if (!st.code)
        j->written++;
    return st;
}

/* output.video: the options for DIR2/NAME at the rate of the frames drawn */
static cpdio_video_opts video_opts(const render_job *j, const cpd_scenario *sc, char *path, size_t n)
{
    snprintf(path, n, "%s/%s", j->out, sc->video);
    const cpdio_video_opts vo = {
        .path = path,
        .width_px = sc->width_px,
        .height_px = sc->height_px,
        .fps = sc->fps / (double)j->every,
        .crf = sc->video_crf,
    };
    return vo;
}

static cpd_status parse_numbers(const char *from, const char *to, const char *every, render_job *j)
{
    j->from_s = -INFINITY, j->to_s = INFINITY, j->every = 1;
    cpd_status st = from ? cpd_cli_double("--from", from, &j->from_s) : cpd_ok();
    if (!st.code && to)
        st = cpd_cli_double("--to", to, &j->to_s);
    double e = 1;
    if (!st.code && every)
        st = cpd_cli_double("--every", every, &e);
    if (!st.code && (e < 1 || e > 1e9 || e != floor(e)))
        st = cpd_error(CPD_ERR_INPUT, "--every %s: need a whole number >= 1", every);
    if (!st.code && j->to_s < j->from_s)
        st = cpd_error(CPD_ERR_INPUT, "--from %s is after --to %s", from, to);
    j->every = (long)e;
    return st;
}

static int render_run(render_job *j, const cpd_cli *cli, int quiet)
{
    static const char *const allowed[] = { "output." };
    cpdio_archive *a = NULL;
    cpd_model m;
    cpd_state s;
    memset(&s, 0, sizeof s);
    cpd_status st = cpd_archive_model(j->dir, cli->sets, cli->nsets, allowed, 1, &a, &m);
    if (st.code)
        return cpd_cli_fail("render", st);
    const long n = cpdio_archive_count(a);
    double *t = malloc(sizeof(double) * (size_t)(n ? n : 1));
    if (!t)
        st = cpd_error(CPD_ERR_RUNTIME, "out of memory");
    if (!st.code)
        st = cpdio_archive_column(a, "t_s", t);
    if (!st.code && n == 0)
        st = cpd_error(CPD_ERR_INPUT, "%s/run.h5 holds no snapshot", j->dir);
    j->t_s = t;
    const cpd_preflight_opts pre = { .frames = 1, .out_dir = j->out, .cmd = "render" };
    if (!st.code)
        st = cpd_preflight(&m, &pre);
    j->pngs = m.sc.frames;
    char video_path[4200];
    const cpdio_video_opts vo = video_opts(j, &m.sc, video_path, sizeof video_path);
    if (!st.code && !m.sc.frames && !m.sc.video[0])
        st = cpd_error(CPD_ERR_INPUT, "output.frames = false and no output.video: render would draw nothing");
    if (!st.code && m.sc.video[0])
        st = cpdio_video_check(&vo); /* ffmpeg and its encoder, before DIR2 exists */
    if (!st.code)
        st = cpd_out_beside_run("render", j->dir, j->out);
    if (!st.code && m.sc.video[0])
        st = cpdio_video_open(&vo, &j->video);
    if (!st.code)
        st = cpd_state_create_static(&m, &s);
    cpd_frame_writer_opts fo = { .video = j->video };
    if (!st.code)
        st = cpd_frame_writer_opts_env(&fo);
    if (!st.code)
        st = cpd_frame_writer_open(&m, &fo, &j->fw);
    long last = n - 1; /* the history needs every snapshot up to the last one drawn */
    while (last > 0 && t[last] > j->to_s)
        last--;
    cpd_scene scn;
    memset(&scn, 0, sizeof scn);
    /* ranges = run: the whole run's extremes, whatever --from/--to select, so split jobs
     * and the run itself draw the same frames */
    if (!st.code && cpd_frames_after_run(&m.sc))
        st = cpd_archive_run_ranges(a, &scn);
    if (!st.code)
        st = cpd_replay(a, last, &m, &s, &scn, visit, j);
    cpd_status fc = cpd_frame_writer_close(j->fw); /* every frame drawn, written, in the video */
    j->fw = NULL;
    if (!st.code)
        st = fc;
    if (j->video && st.code)
        cpdio_video_abort(j->video); /* no partial video under the final name */
    else if (j->video)
        st = cpdio_video_close(j->video);
    j->video = NULL;
    const cpd_range_mode Tr = m.sc.T_range, Mr = m.sc.M_range;
    char m_video[sizeof m.sc.video];
    snprintf(m_video, sizeof m_video, "%s", m.sc.video);
    char used[200];
    snprintf(used, sizeof used, "T %s [%.6g, %.6g] C, |M| %s [%.6g, %.6g] A/m", cpd_range_mode_name(Tr),
             scn.T_range_C[0], scn.T_range_C[1], cpd_range_mode_name(Mr), scn.M_range_A_m[0],
             scn.M_range_A_m[1]);
    cpd_scene_destroy(&scn);
    cpd_state_destroy(&s);
    free(t);
    cpdio_archive_close(a);
    cpd_model_destroy(&m);
    if (st.code)
        return cpd_cli_fail("render", st);
    if (!quiet)
        fprintf(stderr, "curiepend render: %ld frames -> %s/%s%s (colour ranges: %s%s)\n", j->written, j->out,
                m_video[0] ? " and " : "", m_video, used,
                Tr == CPD_RANGE_FRAME || Mr == CPD_RANGE_FRAME ? "; frame ranges: the last frame's" : "");
    return 0;
}

int cpd_cmd_render(int argc, char **argv)
{
    const char *out = NULL, *from = NULL, *to = NULL, *every = NULL;
    int quiet = 0;
    const cpd_opt opts[] = {
        { "--out", CPD_OPT_STRING, NULL, &out },   { "--from", CPD_OPT_STRING, NULL, &from },
        { "--to", CPD_OPT_STRING, NULL, &to },     { "--every", CPD_OPT_STRING, NULL, &every },
        { "--quiet", CPD_OPT_FLAG, &quiet, NULL },
    };
    cpd_cli cli;
    cpd_status st = cpd_cli_parse(argc, argv, opts, 5, &cli);
    if (st.code)
        return cpd_cli_fail("render", st);
    if (cli.help) {
        render_usage();
        return 0;
    }
    if (!cli.scenario_path || !out)
        return cpd_cli_fail("render",
                            cpd_error(CPD_ERR_INPUT, "usage: curiepend render DIR --out DIR2 (see --help)"));
    render_job j;
    memset(&j, 0, sizeof j);
    j.dir = cli.scenario_path;
    j.out = out;
    st = parse_numbers(from, to, every, &j);
    if (st.code)
        return cpd_cli_fail("render", st);
    return render_run(&j, &cli, quiet);
}
