/* The output folder of a run as one unit: lock, staging folder, one-rename commit
 * (curiepend/run_folder.h states the invariant; README "The output folder"). */
#define _GNU_SOURCE /* renameat2, RENAME_EXCHANGE (glibc >= 2.28) */
#include "curiepend/run_folder.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "curiepend/atomic_file.h"

#define LOCK_NAME ".curiepend.lock"
#define PATH_CAP 4096

struct cpdio_run_folder {
    char dir[PATH_CAP];      /* as given, for messages */
    char abs[PATH_CAP];      /* canonical path of DIR */
    char parent[PATH_CAP];   /* its parent folder */
    char prefix[PATH_CAP];   /* ".<name>.run.tmp." : staging folders of DIR start with it */
    char work[3 * PATH_CAP]; /* this run's staging folder */
    char run_id[64];
    int dir_lock_fd;  /* DIR/.curiepend.lock */
    int work_lock_fd; /* work/.curiepend.lock (DIR's lock after the swap) */
    int committed;
    int keep;                  /* leave the staging folder at close (resumable) */
    char source[3 * PATH_CAP]; /* adopt: the folder whose run.h5 is continued */
};

static int remove_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw)
{
    (void)st;
    (void)flag;
    (void)ftw;
    return remove(path) == 0 || errno == ENOENT ? 0 : -1;
}

int cpdio_remove_tree(const char *path)
{
    struct stat st;
    if (lstat(path, &st) != 0)
        return errno == ENOENT ? 0 : -1;
    return nftw(path, remove_entry, 16, FTW_DEPTH | FTW_PHYS);
}

static void read_holder_pid(int fd, char *buf, size_t n)
{
    char text[32] = { 0 };
    const ssize_t got = pread(fd, text, sizeof text - 1, 0);
    const long pid = got > 0 ? strtol(text, NULL, 10) : 0;
    if (pid > 0)
        snprintf(buf, n, "pid %ld", pid);
    else
        snprintf(buf, n, "pid unknown");
}

/* flock the lock file at path; the file must still be the one at path once locked */
static cpd_status lock_path(const char *path, const char *dir, int *fd_out)
{
    for (int attempt = 0; attempt < 10; attempt++) {
        const int fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
        if (fd < 0)
            return cpd_error(CPD_ERR_RUNTIME, "%s: cannot create the lock file: %s", path, strerror(errno));
        if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
            const int err = errno;
            char holder[48];
            read_holder_pid(fd, holder, sizeof holder);
            close(fd);
            if (err == EWOULDBLOCK)
                return cpd_error(CPD_ERR_RUNTIME,
                                 "--out %s is in use by another curiepend run (%s); wait for it to end or "
                                 "choose another --out",
                                 dir, holder);
            return cpd_error(CPD_ERR_RUNTIME, "%s: cannot lock: %s", path, strerror(err));
        }
        struct stat a, b;
        if (fstat(fd, &a) == 0 && stat(path, &b) == 0 && a.st_ino == b.st_ino && a.st_dev == b.st_dev) {
            char text[32];
            const int len = snprintf(text, sizeof text, "%ld\n", (long)getpid());
            if (ftruncate(fd, 0) != 0 || pwrite(fd, text, (size_t)len, 0) != len) {
                close(fd);
                return cpd_error(CPD_ERR_RUNTIME, "%s: cannot write: %s", path, strerror(errno));
            }
            *fd_out = fd;
            return cpd_ok();
        }
        close(fd); /* the folder was swapped under us: lock the new one */
    }
    return cpd_error(CPD_ERR_RUNTIME, "--out %s: the folder keeps changing; another program is using it",
                     dir);
}

/* "name.tmp.PID" of a process that no longer exists (an atomic file it never renamed) */
static int is_dead_temporary(const char *name)
{
    const char *t = strstr(name, ".tmp.");
    if (!t)
        return 0;
    char *end = NULL;
    const long pid = strtol(t + 5, &end, 10);
    if (end == t + 5 || *end != '\0' || pid <= 0)
        return 0;
    return pid == (long)getpid() || (kill((pid_t)pid, 0) != 0 && errno == ESRCH);
}

static void remove_dead_temporaries(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return;
    char path[4 * PATH_CAP];
    struct dirent *e;
    while ((e = readdir(d)))
        if (is_dead_temporary(e->d_name)) {
            snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
            cpdio_remove_tree(path);
        }
    closedir(d);
}

/* staging folders of DIR in its parent, but keep (NULL: none): only the lock holder
 * makes one, and we hold the lock, so every other one there is a dead run's (or a
 * committed run's old content) */
static void remove_dead_staging(const cpdio_run_folder *rf, const char *keep)
{
    DIR *d = opendir(rf->parent);
    if (!d)
        return;
    const size_t np = strlen(rf->prefix);
    char path[4 * PATH_CAP];
    struct dirent *e;
    while ((e = readdir(d)))
        if (strncmp(e->d_name, rf->prefix, np) == 0) {
            snprintf(path, sizeof path, "%s/%s", rf->parent, e->d_name);
            if (!keep || strcmp(path, keep) != 0)
                cpdio_remove_tree(path);
        }
    closedir(d);
}

/* empty, or a run folder (run_info.ini present): anything else is not ours to replace */
static cpd_status check_replaceable(const cpdio_run_folder *rf)
{
    DIR *d = opendir(rf->abs);
    if (!d)
        return cpd_error(CPD_ERR_RUNTIME, "--out %s: cannot list: %s", rf->dir, strerror(errno));
    char first[256] = "";
    int has_info = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..") || !strcmp(e->d_name, LOCK_NAME))
            continue;
        if (!strcmp(e->d_name, "run_info.ini"))
            has_info = 1;
        else if (!first[0])
            snprintf(first, sizeof first, "%s", e->d_name);
    }
    closedir(d);
    if (first[0] && !has_info)
        return cpd_error(CPD_ERR_INPUT,
                         "--out %s holds '%s' but no run_info.ini: not a curiepend run folder, so it is "
                         "not replaced; choose an empty or new folder",
                         rf->dir, first);
    return cpd_ok();
}

static void make_run_id(cpdio_run_folder *rf)
{
    unsigned int rnd = 0;
    const int fd = open("/dev/urandom", O_RDONLY | O_CLOEXEC);
    if (fd < 0 || read(fd, &rnd, sizeof rnd) != (ssize_t)sizeof rnd) {
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        rnd = (unsigned int)ts.tv_nsec ^ ((unsigned int)getpid() << 16);
    }
    if (fd >= 0)
        close(fd);
    const time_t now = time(NULL);
    struct tm tm;
    gmtime_r(&now, &tm);
    char stamp[32];
    strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
    snprintf(rf->run_id, sizeof rf->run_id, "%s-%ld-%08x", stamp, (long)getpid(), rnd);
}

static cpd_status resolve_paths(cpdio_run_folder *rf, const char *dir)
{
    if (!dir[0] || strlen(dir) + 64 >= PATH_CAP)
        return cpd_error(CPD_ERR_INPUT, "--out '%s': empty or too long a path", dir);
    snprintf(rf->dir, sizeof rf->dir, "%s", dir);
    cpd_status st = cpdio_prepare_dir(dir);
    if (st.code)
        return st;
    char real[PATH_MAX];
    if (!realpath(dir, real))
        return cpd_error(CPD_ERR_RUNTIME, "--out %s: %s", dir, strerror(errno));
    char *slash = strrchr(real, '/');
    if (!slash || slash[1] == '\0' || strlen(real) + 64 >= PATH_CAP)
        return cpd_error(CPD_ERR_INPUT, "--out %s: name a folder below the root", dir);
    snprintf(rf->abs, sizeof rf->abs, "%s", real);
    snprintf(rf->prefix, sizeof rf->prefix, ".%s.run.tmp.", slash + 1);
    *slash = '\0';
    snprintf(rf->parent, sizeof rf->parent, "%s", real[0] ? real : "/");
    return cpd_ok();
}

/* the lock file of folder (DIR or its staging folder), held in *fd */
static cpd_status lock_in(const cpdio_run_folder *rf, const char *folder, int *fd)
{
    char lock[4 * PATH_CAP];
    snprintf(lock, sizeof lock, "%s/%s", folder, LOCK_NAME);
    return lock_path(lock, rf->dir, fd);
}

/* a run folder object for dir with dir's lock held; on failure *out is NULL (the
 * object, if made, is closed) */
static cpd_status new_locked(const char *dir, cpdio_run_folder **out)
{
    cpdio_run_folder *rf = calloc(1, sizeof *rf);
    *out = NULL;
    if (!rf)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory");
    rf->dir_lock_fd = rf->work_lock_fd = -1;
    cpd_status st = resolve_paths(rf, dir);
    if (!st.code)
        st = lock_in(rf, rf->abs, &rf->dir_lock_fd);
    if (st.code)
        cpdio_run_folder_close(rf);
    else
        *out = rf;
    return st;
}

/* dead temporaries in a run folder and in its frames/ */
static void remove_dead_temporaries_of_run(const char *folder)
{
    char frames[4 * PATH_CAP];
    remove_dead_temporaries(folder);
    snprintf(frames, sizeof frames, "%s/frames", folder);
    remove_dead_temporaries(frames);
}

static cpd_status make_staging(cpdio_run_folder *rf)
{
    snprintf(rf->work, sizeof rf->work, "%s/%s%ld", rf->parent, rf->prefix, (long)getpid());
    if (mkdir(rf->work, 0777) != 0)
        return cpd_error(CPD_ERR_RUNTIME, "%s: cannot create the staging folder beside --out %s: %s",
                         rf->work, rf->dir, strerror(errno));
    return lock_in(rf, rf->work, &rf->work_lock_fd);
}

cpd_status cpdio_run_folder_open(const char *dir, cpdio_run_folder **out)
{
    *out = NULL;
    cpdio_run_folder *rf = NULL;
    cpd_status st = new_locked(dir, &rf);
    if (!rf)
        return st;
    remove_dead_staging(rf, NULL);
    remove_dead_temporaries_of_run(rf->abs);
    st = check_replaceable(rf);
    if (!st.code)
        st = make_staging(rf);
    if (st.code) {
        cpdio_run_folder_close(rf);
        return st;
    }
    make_run_id(rf);
    *out = rf;
    return cpd_ok();
}

const char *cpdio_run_folder_work(const cpdio_run_folder *rf)
{
    return rf->work;
}

const char *cpdio_run_folder_id(const cpdio_run_folder *rf)
{
    return rf->run_id;
}

const char *cpdio_run_folder_dir(const cpdio_run_folder *rf)
{
    return rf->dir;
}

static int fsync_dir(const char *path)
{
    const int fd = open(path, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0)
        return errno == ENOENT ? 0 : -1;
    const int rc = fsync(fd);
    close(fd);
    return rc;
}

/* DIR <-> staging in one step; where the file system cannot exchange, two renames
 * (DIR is briefly absent, never mixed) */
static int swap_into_place(const cpdio_run_folder *rf, char *old, size_t n)
{
    snprintf(old, n, "%s", rf->work);
    if (renameat2(AT_FDCWD, rf->work, AT_FDCWD, rf->abs, RENAME_EXCHANGE) == 0)
        return 0;
    if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP)
        return -1;
    snprintf(old, n, "%s-old", rf->work);
    if (rename(rf->abs, old) != 0)
        return -1;
    if (rename(rf->work, rf->abs) != 0) {
        const int err = errno;
        rename(old, rf->abs);
        errno = err;
        return -1;
    }
    return 0;
}

cpd_status cpdio_run_folder_commit(cpdio_run_folder *rf)
{
    char frames[4 * PATH_CAP], old[4 * PATH_CAP];
    snprintf(frames, sizeof frames, "%s/frames", rf->work);
    if (fsync_dir(frames) != 0 || fsync_dir(rf->work) != 0)
        return cpd_error(CPD_ERR_RUNTIME, "%s: cannot sync: %s", rf->work, strerror(errno));
    if (swap_into_place(rf, old, sizeof old) != 0)
        return cpd_error(CPD_ERR_RUNTIME, "--out %s: cannot move the finished run into place: %s", rf->dir,
                         strerror(errno));
    rf->committed = 1;
    fsync_dir(rf->parent);
    cpdio_remove_tree(old); /* the previous run; if killed here, the next open removes it */
    return cpd_ok();
}

void cpdio_run_folder_close(cpdio_run_folder *rf)
{
    if (!rf)
        return;
    if (!rf->committed && !rf->keep && rf->work[0])
        cpdio_remove_tree(rf->work);
    if (rf->work_lock_fd >= 0)
        close(rf->work_lock_fd);
    if (rf->dir_lock_fd >= 0)
        close(rf->dir_lock_fd);
    free(rf);
}

/* ---- resume: adopting a dead run's staging folder ---- */

void cpdio_run_folder_keep(cpdio_run_folder *rf)
{
    rf->keep = 1;
}

const char *cpdio_run_folder_source(const cpdio_run_folder *rf)
{
    return rf->source;
}

/* modification time of folder/run.h5, or -1 if there is none */
static double archive_mtime(const char *folder)
{
    char path[4 * PATH_CAP];
    snprintf(path, sizeof path, "%s/run.h5", folder);
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode))
        return -1.0;
    return (double)st.st_mtim.tv_sec + 1e-9 * (double)st.st_mtim.tv_nsec;
}

/* the dead staging folder of DIR with the newest run.h5 (name into best), its mtime */
static double newest_staging(const cpdio_run_folder *rf, char *best, size_t n)
{
    DIR *d = opendir(rf->parent);
    double t_best = -1.0;
    best[0] = '\0';
    if (!d)
        return t_best;
    const size_t np = strlen(rf->prefix);
    char path[4 * PATH_CAP];
    struct dirent *e;
    while ((e = readdir(d)))
        if (strncmp(e->d_name, rf->prefix, np) == 0) {
            snprintf(path, sizeof path, "%s/%s", rf->parent, e->d_name);
            const double t = archive_mtime(path);
            if (t > t_best) {
                t_best = t;
                snprintf(best, n, "%s", path);
            }
        }
    closedir(d);
    return t_best;
}

/* the PNGs of DIR/frames hard-linked into work/frames (a frame not linked is drawn again) */
static cpd_status link_frames(const cpdio_run_folder *rf)
{
    char from[4 * PATH_CAP], to[4 * PATH_CAP];
    snprintf(from, sizeof from, "%s/frames", rf->abs);
    snprintf(to, sizeof to, "%s/frames", rf->work);
    DIR *d = opendir(from);
    if (!d)
        return cpd_ok();
    if (mkdir(to, 0777) != 0 && errno != EEXIST) {
        closedir(d);
        return cpd_error(CPD_ERR_RUNTIME, "%s: cannot create: %s", to, strerror(errno));
    }
    struct dirent *e;
    cpd_status st = cpd_ok();
    while (!st.code && (e = readdir(d))) {
        const size_t len = strlen(e->d_name);
        if (len < 5 || strcmp(e->d_name + len - 4, ".png") != 0 || strstr(e->d_name, ".tmp."))
            continue;
        char a[5 * PATH_CAP], b[5 * PATH_CAP];
        snprintf(a, sizeof a, "%s/%s", from, e->d_name);
        snprintf(b, sizeof b, "%s/%s", to, e->d_name);
        if (link(a, b) != 0) /* a frame not linked is drawn again from the archive */
            continue;
    }
    closedir(d);
    return st;
}

static cpd_status adopt_staging(cpdio_run_folder *rf, const char *best)
{
    snprintf(rf->work, sizeof rf->work, "%s/%s%ld", rf->parent, rf->prefix, (long)getpid());
    if (strcmp(best, rf->work) != 0) {
        cpdio_remove_tree(rf->work); /* a dead run that had our pid */
        if (rename(best, rf->work) != 0)
            return cpd_error(CPD_ERR_RUNTIME, "%s: cannot take over the interrupted run's folder: %s", best,
                             strerror(errno));
    }
    snprintf(rf->source, sizeof rf->source, "%s", rf->work);
    remove_dead_staging(rf, rf->work);
    remove_dead_temporaries_of_run(rf->work);
    return lock_in(rf, rf->work, &rf->work_lock_fd);
}

cpd_status cpdio_run_folder_adopt(const char *dir, cpdio_run_folder **out)
{
    *out = NULL;
    cpdio_run_folder *rf = NULL;
    cpd_status st = new_locked(dir, &rf);
    if (!rf)
        return st;
    st = check_replaceable(rf);
    char best[4 * PATH_CAP];
    const double t_stage = st.code ? -1.0 : newest_staging(rf, best, sizeof best);
    if (!st.code && t_stage > archive_mtime(rf->abs)) {
        st = adopt_staging(rf, best);
    } else if (!st.code) {
        remove_dead_staging(rf, NULL);
        remove_dead_temporaries(rf->abs);
        snprintf(rf->source, sizeof rf->source, "%s", rf->abs);
        st = make_staging(rf);
        if (!st.code)
            st = link_frames(rf);
    }
    if (st.code) {
        cpdio_run_folder_close(rf);
        return st;
    }
    make_run_id(rf);
    *out = rf;
    return cpd_ok();
}
