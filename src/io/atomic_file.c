/* Atomic files (curiepend/atomic_file.h): the one writer every file of a run goes
 * through (trace, scenario, run info, PNG frames, diff images).
 *
 * A file is written under `path.tmp.<pid>` in the same folder, then flushed, fsync'ed
 * and closed (every step checked) and renamed over `path`. rename() within one file
 * system is atomic, so a reader, a crash or a full disk sees the previous good file or
 * the new good file, never a torn one; on any failure the temporary is removed and the
 * destination is untouched. Messages name the file and the step that failed; they name
 * no command-line option (the program adds that context). */
#include "curiepend/atomic_file.h"

#include <errno.h>
#include <fcntl.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* errno as text; strerror_r (XSI form) because the PNG queue writes on its own thread */
static const char *errno_text(int err, char *buf, size_t n)
{
    if (strerror_r(err, buf, n) != 0)
        snprintf(buf, n, "errno %d", err);
    return buf;
}

cpd_status cpdio_afile_open(cpdio_afile *a, const char *path)
{
    char et[128];
    memset(a, 0, sizeof *a);
    if (!path || !*path)
        return cpd_error(CPD_ERR_INPUT, "atomic file: empty path");
    if (strlen(path) + 32 >= sizeof a->tmp)
        return cpd_error(CPD_ERR_INPUT, "'%.200s...': path too long (at most %zu bytes)", path,
                         sizeof a->tmp - 32);
    /* rename() would replace a device node or FIFO (say /dev/null) with a regular file;
     * refuse those. A directory is left to rename, which refuses it. */
    struct stat sb;
    if (stat(path, &sb) == 0 && !S_ISREG(sb.st_mode) && !S_ISDIR(sb.st_mode))
        return cpd_error(CPD_ERR_RUNTIME, "'%s': exists and is not a regular file", path);
    snprintf(a->path, sizeof a->path, "%s", path);
    snprintf(a->tmp, sizeof a->tmp, "%s.tmp.%ld", path, (long)getpid());
    /* "wb" truncates: a stale temporary of an earlier process with our pid is overwritten */
    a->f = fopen(a->tmp, "wb");
    if (!a->f)
        return cpd_error(CPD_ERR_RUNTIME, "'%s': cannot create the temporary '%s': %s", path, a->tmp,
                         errno_text(errno, et, sizeof et));
    return cpd_ok();
}

cpd_status cpdio_afile_commit(cpdio_afile *a)
{
    char et[128];
    if (!a->f)
        return cpd_error(CPD_ERR_RUNTIME, "'%s': not open", a->path);
    const char *step = "write";
    int err = ferror(a->f) ? EIO : 0;
    if (!err && fflush(a->f) != 0)
        err = errno;
    if (!err && fsync(fileno(a->f)) != 0) {
        err = errno;
        step = "fsync";
    }
    if (fclose(a->f) != 0 && !err) {
        err = errno;
        step = "close";
    }
    a->f = NULL;
    if (!err && rename(a->tmp, a->path) != 0) {
        err = errno;
        step = "rename from the temporary";
    }
    if (err) {
        remove(a->tmp);
        return cpd_error(CPD_ERR_RUNTIME, "'%s': %s failed: %s (the previous file, if any, is kept)", a->path,
                         step, errno_text(err, et, sizeof et));
    }
    return cpd_ok();
}

void cpdio_afile_abort(cpdio_afile *a)
{
    if (a->f) {
        fclose(a->f);
        a->f = NULL;
        remove(a->tmp);
    }
}

static int mkdir_p(char *dir)
{
    for (char *p = dir + 1; *p; p++) {
        if (*p != '/')
            continue;
        *p = '\0';
        if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
            *p = '/';
            return -1;
        }
        *p = '/';
    }
    if (mkdir(dir, 0777) != 0 && errno != EEXIST)
        return -1;
    return 0;
}

cpd_status cpdio_prepare_dir(const char *dir)
{
    char buf[4096], et[128];
    if (!dir[0] || strlen(dir) + 40 >= sizeof buf)
        return cpd_error(CPD_ERR_INPUT, "folder '%.200s': empty or too long a path", dir);
    snprintf(buf, sizeof buf, "%s", dir);
    if (mkdir_p(buf) != 0)
        return cpd_error(CPD_ERR_RUNTIME, "folder '%s': cannot create it: %s", dir,
                         errno_text(errno, et, sizeof et));
    struct stat stt;
    if (stat(dir, &stt) != 0 || !S_ISDIR(stt.st_mode))
        return cpd_error(CPD_ERR_RUNTIME, "'%s': not a folder", dir);
    snprintf(buf, sizeof buf, "%s/.curiepend-probe.%ld", dir, (long)getpid());
    const int fd = open(buf, O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd < 0)
        return cpd_error(CPD_ERR_RUNTIME, "folder '%s': not writable: %s", dir,
                         errno_text(errno, et, sizeof et));
    close(fd);
    unlink(buf);
    return cpd_ok();
}
