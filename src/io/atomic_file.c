#include "curiepend/atomic_file.h"

#include <errno.h>
#include <fcntl.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

cpd_status cpdio_afile_open(cpdio_afile *a, const char *path)
{
    memset(a, 0, sizeof *a);
    if (strlen(path) + 32 >= sizeof a->tmp)
        return cpd_error(CPD_ERR_INPUT, "%s: path too long", path);
    snprintf(a->path, sizeof a->path, "%s", path);
    snprintf(a->tmp, sizeof a->tmp, "%s.tmp.%ld", path, (long)getpid());
    a->f = fopen(a->tmp, "wb");
    if (!a->f)
        return cpd_error(CPD_ERR_RUNTIME, "%s: cannot create: %s", a->tmp, strerror(errno));
    return cpd_ok();
}

cpd_status cpdio_afile_commit(cpdio_afile *a)
{
    if (!a->f)
        return cpd_error(CPD_ERR_RUNTIME, "%s: not open", a->path);
    int err = ferror(a->f) ? EIO : 0;
    if (!err && fflush(a->f) != 0)
        err = errno;
    if (!err && fsync(fileno(a->f)) != 0)
        err = errno;
    if (fclose(a->f) != 0 && !err)
        err = errno;
    a->f = NULL;
    if (!err && rename(a->tmp, a->path) != 0)
        err = errno;
    if (err) {
        remove(a->tmp);
        return cpd_error(CPD_ERR_RUNTIME, "%s: write failed: %s", a->path, strerror(err));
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
    char buf[4096];
    if (!dir[0] || strlen(dir) + 40 >= sizeof buf)
        return cpd_error(CPD_ERR_INPUT, "--out '%s': empty or too long a path", dir);
    snprintf(buf, sizeof buf, "%s", dir);
    if (mkdir_p(buf) != 0)
        return cpd_error(CPD_ERR_RUNTIME, "--out %s: cannot create the folder: %s", dir, strerror(errno));
    struct stat stt;
    if (stat(dir, &stt) != 0 || !S_ISDIR(stt.st_mode))
        return cpd_error(CPD_ERR_RUNTIME, "--out %s: not a folder", dir);
    snprintf(buf, sizeof buf, "%s/.curiepend-probe.%ld", dir, (long)getpid());
    const int fd = open(buf, O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd < 0)
        return cpd_error(CPD_ERR_RUNTIME, "--out %s: folder is not writable: %s", dir, strerror(errno));
    close(fd);
    unlink(buf);
    return cpd_ok();
}
