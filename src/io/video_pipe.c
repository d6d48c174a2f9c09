/* Video through a child ffmpeg (curiepend/video_pipe.h): posix_spawn, no shell; raw RGBA on
 * its stdin, its messages into an unlinked temporary file we quote from on failure. */
#include "curiepend/video_pipe.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

#define VIDEO_MAX_PX 8192 /* the renderer's largest frame side */
#define PATH_MAX_LEN 4096

struct cpdio_video {
    cpdio_video_opts o;
    char path[PATH_MAX_LEN];
    char tmp[PATH_MAX_LEN + 32];
    pid_t pid;   /* 0 once waited for */
    int fd;      /* write end of the pipe to ffmpeg's stdin, -1 when closed */
    FILE *log;   /* ffmpeg's stderr */
    long frames; /* frames written */
    size_t frame_bytes;
    int exit_code; /* ffmpeg's exit status once waited for (-1: killed by a signal) */
};

typedef struct codec {
    const char *ext, *format, *encoder, *package_hint;
} codec;

static const codec codecs[] = {
    { ".mp4", "mp4", "libx264", "H.264 for .mp4" },
    { ".webm", "webm", "libvpx-vp9", "VP9 for .webm" },
};

static const codec *codec_for(const char *path)
{
    const char *dot = path ? strrchr(path, '.') : NULL;
    for (size_t i = 0; dot && i < sizeof codecs / sizeof codecs[0]; i++)
        if (strcmp(dot, codecs[i].ext) == 0)
            return &codecs[i];
    return NULL;
}

void cpdio_video_size(const cpdio_video_opts *o, int *width_px, int *height_px)
{
    *width_px = o->width_px + (o->width_px & 1);
    *height_px = o->height_px + (o->height_px & 1);
}

/* The program's full path: as given when it has a '/', else the first executable on PATH. */
static int find_program(const char *name, char *out, size_t n)
{
    if (strchr(name, '/')) {
        snprintf(out, n, "%s", name);
        return access(out, X_OK) == 0;
    }
    const char *path = getenv("PATH");
    if (!path || !*path)
        path = "/usr/bin:/bin";
    while (*path) {
        const char *colon = strchr(path, ':');
        const size_t len = colon ? (size_t)(colon - path) : strlen(path);
        snprintf(out, n, "%.*s/%s", (int)len, len ? path : ".", name);
        struct stat st;
        if (stat(out, &st) == 0 && S_ISREG(st.st_mode) && access(out, X_OK) == 0)
            return 1;
        path += len + (colon ? 1 : 0);
    }
    return 0;
}

static pid_t wait_child(pid_t pid, int *code)
{
    int status = 0;
    pid_t r;
    do
        r = waitpid(pid, &status, 0);
    while (r < 0 && errno == EINTR);
    *code = r == pid && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

/* Start prog argv with stdin from in_fd (or /dev/null if < 0), stdout to out_fd (or
 * /dev/null), stderr to err_fd; its own process group, default signal dispositions. */
static int spawn(const char *prog, char *const argv[], int in_fd, int out_fd, int err_fd, pid_t *pid)
{
    posix_spawn_file_actions_t fa;
    posix_spawnattr_t at;
    posix_spawn_file_actions_init(&fa);
    posix_spawnattr_init(&at);
    if (in_fd >= 0)
        posix_spawn_file_actions_adddup2(&fa, in_fd, 0);
    else
        posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    if (out_fd >= 0)
        posix_spawn_file_actions_adddup2(&fa, out_fd, 1);
    else
        posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_adddup2(&fa, err_fd, 2);
    sigset_t none, defaults;
    sigemptyset(&none);
    sigemptyset(&defaults);
    sigaddset(&defaults, SIGPIPE);
    sigaddset(&defaults, SIGINT);
    sigaddset(&defaults, SIGTERM);
    sigaddset(&defaults, SIGHUP);
    posix_spawnattr_setsigmask(&at, &none);
    posix_spawnattr_setsigdefault(&at, &defaults);
    posix_spawnattr_setpgroup(&at, 0);
    posix_spawnattr_setflags(&at, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETPGROUP);
    const int rc = posix_spawn(pid, prog, &fa, &at, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&at);
    return rc;
}

/* The last non-empty line of f (at most n-1 bytes, control bytes shown as '?'). */
static void last_line(FILE *f, char *buf, size_t n)
{
    buf[0] = '\0';
    if (!f || n < 2)
        return;
    char tail[1024];
    fflush(f);
    const long end = (fseek(f, 0, SEEK_END) == 0) ? ftell(f) : 0;
    const long from = end > (long)sizeof tail - 1 ? end - (long)sizeof tail + 1 : 0;
    if (end <= 0 || fseek(f, from, SEEK_SET) != 0)
        return;
    size_t len = fread(tail, 1, (size_t)(end - from), f);
    while (len > 0 && (tail[len - 1] == '\n' || tail[len - 1] == '\r' || tail[len - 1] == ' '))
        len--;
    size_t start = len;
    while (start > 0 && tail[start - 1] != '\n')
        start--;
    size_t j = 0;
    for (size_t i = start; i < len && j + 1 < n; i++)
        buf[j++] = (tail[i] >= 32 && tail[i] < 127) ? tail[i] : '?';
    buf[j] = '\0';
}

/* Does `prog -encoders` list this encoder? */
static cpd_status check_encoder(const char *prog, const codec *c)
{
    FILE *out = tmpfile(), *err = tmpfile();
    if (!out || !err) {
        if (out)
            fclose(out);
        if (err)
            fclose(err);
        return cpd_error(CPD_ERR_RUNTIME, "output.video: cannot create a temporary file: %s",
                         strerror(errno));
    }
    char *argv[] = { (char *)prog, "-hide_banner", "-loglevel", "error", "-encoders", NULL };
    pid_t pid;
    int code = -1;
    const int rc = spawn(prog, argv, -1, fileno(out), fileno(err), &pid);
    if (rc == 0)
        wait_child(pid, &code);
    int found = 0;
    if (rc == 0 && code == 0) {
        char line[512];
        rewind(out);
        while (!found && fgets(line, sizeof line, out)) {
            char flags[32], name[128];
            found = sscanf(line, " %31s %127s", flags, name) == 2 && flags[0] == 'V' &&
                    strcmp(name, c->encoder) == 0;
        }
    }
    fclose(out);
    fclose(err);
    if (rc != 0)
        return cpd_error(CPD_ERR_RUNTIME, "output.video: cannot start %s: %s", prog, strerror(rc));
    if (code != 0)
        return cpd_error(CPD_ERR_RUNTIME, "output.video: '%s -encoders' failed (exit %d)", prog, code);
    if (!found)
        return cpd_error(CPD_ERR_RUNTIME,
                         "output.video: %s has no %s encoder (%s); Debian's ffmpeg package has it", prog,
                         c->encoder, c->package_hint);
    return cpd_ok();
}

static cpd_status check_opts(const cpdio_video_opts *o, const codec **c)
{
    *c = codec_for(o->path);
    if (!o->path || !*c)
        return cpd_error(CPD_ERR_INPUT, "video: '%s' must end in .mp4 (H.264) or .webm (VP9)",
                         o->path ? o->path : "(null)");
    if (strlen(o->path) >= PATH_MAX_LEN)
        return cpd_error(CPD_ERR_INPUT, "video: the path is longer than %d bytes", PATH_MAX_LEN - 1);
    if (o->width_px < 1 || o->height_px < 1 || o->width_px > VIDEO_MAX_PX || o->height_px > VIDEO_MAX_PX)
        return cpd_error(CPD_ERR_INPUT, "video: frame size %d x %d is outside 1 .. %d", o->width_px,
                         o->height_px, VIDEO_MAX_PX);
    if (!(o->fps > 0.0) || !isfinite(o->fps) || o->fps > 1000.0)
        return cpd_error(CPD_ERR_INPUT, "video: fps = %g must be in (0, 1000]", o->fps);
    if (o->crf < 0 || o->crf > 51)
        return cpd_error(CPD_ERR_INPUT, "video: crf = %d must be in [0, 51]", o->crf);
    return cpd_ok();
}

cpd_status cpdio_video_check(const cpdio_video_opts *o)
{
    const codec *c;
    cpd_status st = check_opts(o, &c);
    if (st.code)
        return st;
    const char *name = o->program ? o->program : "ffmpeg";
    char prog[PATH_MAX_LEN];
    if (!find_program(name, prog, sizeof prog))
        return cpd_error(
            CPD_ERR_RUNTIME,
            "output.video needs the program '%s', which is not %s (Debian: apt-get install ffmpeg)", name,
            strchr(name, '/') ? "executable" : "on PATH");
    return check_encoder(prog, c);
}

/* ffmpeg's command line for these options (into argv, strings in buf). */
static void build_args(const cpdio_video *v, const codec *c, const char *prog, char *buf, size_t n,
                       char *argv[48])
{
    int w2, h2;
    cpdio_video_size(&v->o, &w2, &h2);
    char *size = buf, *rate = buf + 32, *pad = buf + 64, *crf = buf + 128;
    snprintf(size, 32, "%dx%d", v->o.width_px, v->o.height_px);
    snprintf(rate, 32, "%.17g", v->o.fps);
    snprintf(pad, 64, "pad=%d:%d:0:0:black", w2, h2);
    snprintf(crf, 16, "%d", v->o.crf);
    (void)n;
    int a = 0;
    char **p = argv;
    p[a++] = (char *)prog;
    const char *head[] = { "-hide_banner", "-loglevel", "error",    "-nostats", "-y",
                           "-f",           "rawvideo",  "-pix_fmt", "rgba",     "-s" };
    for (size_t i = 0; i < sizeof head / sizeof head[0]; i++)
        p[a++] = (char *)head[i];
    p[a++] = size;
    p[a++] = "-framerate";
    p[a++] = rate;
    p[a++] = "-i";
    p[a++] = "pipe:0";
    if (w2 != v->o.width_px || h2 != v->o.height_px) {
        p[a++] = "-vf";
        p[a++] = pad;
    }
    p[a++] = "-c:v";
    p[a++] = (char *)c->encoder;
    p[a++] = "-pix_fmt";
    p[a++] = "yuv420p";
    p[a++] = "-crf";
    p[a++] = crf;
    if (strcmp(c->format, "webm") == 0) {
        /* constant quality (no bitrate target); cpu-used 4: 117 ms per 1280x720 frame against
         * 341 ms at the default 0, for a 29 % larger file (README "Video") */
        const char *vp9[] = { "-b:v", "0", "-deadline", "good", "-cpu-used", "4" };
        for (size_t i = 0; i < sizeof vp9 / sizeof vp9[0]; i++)
            p[a++] = (char *)vp9[i];
    } else {
        /* veryfast: 20 ms of CPU per 1280x720 frame against 35 ms for medium, 14 % larger */
        p[a++] = "-preset";
        p[a++] = "veryfast";
    }
    p[a++] = "-threads"; /* a fixed count: the same bytes on every machine (same ffmpeg) */
    p[a++] = "2";
    p[a++] = "-fflags";
    p[a++] = "+bitexact";
    p[a++] = "-f";
    p[a++] = (char *)c->format;
    p[a++] = (char *)v->tmp;
    p[a] = NULL;
}

cpd_status cpdio_video_open(const cpdio_video_opts *o, cpdio_video **out)
{
    *out = NULL;
    cpd_status st = cpdio_video_check(o);
    if (st.code)
        return st;
    const codec *c = codec_for(o->path);
    char prog[PATH_MAX_LEN];
    find_program(o->program ? o->program : "ffmpeg", prog, sizeof prog);
    cpdio_video *v = calloc(1, sizeof *v);
    if (!v)
        return cpd_error(CPD_ERR_RUNTIME, "video: out of memory");
    v->o = *o;
    snprintf(v->path, sizeof v->path, "%s", o->path);
    v->o.path = v->path;
    snprintf(v->tmp, sizeof v->tmp, "%s.tmp.%ld", o->path, (long)getpid());
    v->fd = -1;
    v->frame_bytes = (size_t)o->width_px * (size_t)o->height_px * 4;
    v->log = tmpfile();
    int fds[2];
    if (!v->log || pipe(fds) != 0) {
        st = cpd_error(CPD_ERR_RUNTIME, "video: cannot create a pipe or a temporary file: %s",
                       strerror(errno));
        if (v->log)
            fclose(v->log);
        free(v);
        return st;
    }
    fcntl(fds[1], F_SETFD, FD_CLOEXEC); /* ffmpeg must not hold its own input open */
    fcntl(fds[0], F_SETFD, FD_CLOEXEC); /* dup2 onto its stdin clears the flag there */
    char buf[256], *argv[48];
    build_args(v, c, prog, buf, sizeof buf, argv);
    const int rc = spawn(prog, argv, fds[0], -1, fileno(v->log), &v->pid);
    close(fds[0]);
    if (rc != 0) {
        close(fds[1]);
        fclose(v->log);
        free(v);
        return cpd_error(CPD_ERR_RUNTIME, "video: cannot start %s: %s", prog, strerror(rc));
    }
    v->fd = fds[1];
    *out = v;
    return cpd_ok();
}

/* write all of buf with SIGPIPE blocked in this thread: a closed pipe is EPIPE, not death */
static int write_all(int fd, const uint8_t *buf, size_t n, int *err)
{
    sigset_t pipe_set, old;
    sigemptyset(&pipe_set);
    sigaddset(&pipe_set, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &pipe_set, &old);
    int ok = 1;
    while (n > 0) {
        const ssize_t w = write(fd, buf, n);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0) {
            *err = w < 0 ? errno : EIO;
            ok = 0;
            break;
        }
        buf += w;
        n -= (size_t)w;
    }
    if (!ok && *err == EPIPE) {
        /* consume the SIGPIPE this thread has pending (unless one was pending before) */
        sigset_t pending;
        sigpending(&pending);
        if (sigismember(&pending, SIGPIPE) && !sigismember(&old, SIGPIPE)) {
            const struct timespec zero = { 0, 0 };
            sigtimedwait(&pipe_set, NULL, &zero);
        }
    }
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    return ok;
}

/* the file name without its folder, for messages (the folder may be a staging folder) */
static const char *name_of(const cpdio_video *v)
{
    const char *slash = strrchr(v->path, '/');
    return slash ? slash + 1 : v->path;
}

/* ffmpeg is gone or failing: wait for it and describe how it ended */
static cpd_status encoder_failure(cpdio_video *v, const char *what)
{
    if (v->fd >= 0) {
        close(v->fd);
        v->fd = -1;
    }
    if (v->pid > 0) {
        wait_child(v->pid, &v->exit_code);
        v->pid = 0;
    }
    char line[200];
    last_line(v->log, line, sizeof line);
    return cpd_error(CPD_ERR_RUNTIME, "video %s: ffmpeg %s after %ld frames (exit status %d)%s%s", name_of(v),
                     what, v->frames, v->exit_code, line[0] ? ": " : "", line);
}

cpd_status cpdio_video_frame(cpdio_video *v, const uint8_t *rgba)
{
    if (v->fd < 0)
        return cpd_error(CPD_ERR_RUNTIME, "video %s: the encoder is closed", name_of(v));
    int err = 0;
    if (!write_all(v->fd, rgba, v->frame_bytes, &err)) {
        if (err == EPIPE)
            return encoder_failure(v, "stopped reading its input");
        const cpd_status st = encoder_failure(v, "could not be fed");
        return cpd_error(CPD_ERR_RUNTIME, "%s; write: %s", st.msg, strerror(err));
    }
    v->frames++;
    return cpd_ok();
}

long cpdio_video_frames(const cpdio_video *v)
{
    return v ? v->frames : 0;
}

/* fsync a file and its folder so the rename below is durable */
static int sync_path(const char *path, int dir)
{
    const int fd = open(path, dir ? O_RDONLY | O_DIRECTORY : O_RDONLY);
    if (fd < 0)
        return -1;
    const int rc = fsync(fd);
    close(fd);
    return rc;
}

static void free_video(cpdio_video *v)
{
    if (v->log)
        fclose(v->log);
    free(v);
}

cpd_status cpdio_video_close(cpdio_video *v)
{
    if (!v)
        return cpd_ok();
    cpd_status st = cpd_ok();
    if (v->fd >= 0) {
        close(v->fd);
        v->fd = -1;
    }
    if (v->pid > 0) {
        wait_child(v->pid, &v->exit_code);
        v->pid = 0;
        if (v->exit_code != 0)
            st = encoder_failure(v, "failed");
    } else {
        st = encoder_failure(v, "had already stopped");
    }
    if (!st.code && sync_path(v->tmp, 0) != 0)
        st = cpd_error(CPD_ERR_RUNTIME, "video %s: ffmpeg wrote no file (%s)", name_of(v), strerror(errno));
    if (!st.code && rename(v->tmp, v->path) != 0)
        st = cpd_error(CPD_ERR_RUNTIME, "video %s: cannot rename %s into place: %s", name_of(v), v->tmp,
                       strerror(errno));
    if (!st.code) {
        char dir[PATH_MAX_LEN];
        snprintf(dir, sizeof dir, "%s", v->path);
        char *slash = strrchr(dir, '/');
        if (slash)
            *(slash == dir ? slash + 1 : slash) = '\0';
        sync_path(slash ? dir : ".", 1);
    } else {
        unlink(v->tmp);
    }
    free_video(v);
    return st;
}

void cpdio_video_abort(cpdio_video *v)
{
    if (!v)
        return;
    if (v->fd >= 0)
        close(v->fd);
    if (v->pid > 0) {
        kill(v->pid, SIGTERM);
        wait_child(v->pid, &v->exit_code);
    }
    unlink(v->tmp);
    free_video(v);
}
