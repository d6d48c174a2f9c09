/* Serial and forked execution of a map's points (map_exec.h). */
/* MAP_ANONYMOUS (not in XSI 7) */
#define _DEFAULT_SOURCE
#include "map_exec.h"

#include <errno.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "progress.h"

cpd_status map_compute_row(const map_job *j, long p, char *row, size_t n, double *wall_s, int *interrupted,
                           int *failed)
{
    const double t0 = cpd_wall_s();
    cpd_scenario sc;
    int inconsistent = 0;
    *interrupted = 0, *failed = 0, *wall_s = 0.0;
    cpd_status st = cpd_map_grid_scenario(j->g, j->base, p, &sc, &inconsistent);
    if (st.code && !inconsistent)
        return st;
    cpd_map_result r = { 0 };
    if (!st.code) {
        st = cpd_map_point_run(&sc, j->ms, j->stop, &r);
        /* the model's geometric checks (a magnet the bob would hit) make a point invalid */
        inconsistent = st.code == CPD_ERR_INPUT;
        if (inconsistent)
            st = cpd_error(st.code, "map point %ld: %s", p, st.msg);
    }
    *wall_s = cpd_wall_s() - t0;
    *interrupted = r.interrupted;
    *failed = st.code == CPD_ERR_RUNTIME;
    if (!r.interrupted)
        map_row_format(j->g, p, &r, inconsistent ? "invalid" : "failed", st.code ? st.msg : NULL, row, n);
    return cpd_ok();
}

/* compute and store one point; *stopped when interrupted */
static cpd_status do_point(const map_job *j, long p, int *stopped, int *failed)
{
    char row[MAP_ROW_MAX];
    double wall;
    cpd_status st = map_compute_row(j, p, row, sizeof row, &wall, stopped, failed);
    if (st.code || *stopped)
        return st;
    return map_store_point(j->dir, p, row, wall);
}

cpd_status map_exec_serial(const map_job *j, map_tally *t)
{
    cpd_progress prog;
    cpd_progress_start_count(&prog, j->ntodo, j->quiet, "point");
    cpd_status st = cpd_ok();
    for (long i = 0; i < j->ntodo && !*j->stop; i++) {
        int stopped = 0, failed = 0;
        st = do_point(j, j->todo[i], &stopped, &failed);
        if (st.code || stopped)
            break;
        t->done++;
        t->failed += failed;
        cpd_progress_update(&prog, t->done, 0.0);
    }
    cpd_progress_finish(&prog, t->done, 0.0);
    return st;
}

/* shared between the parent and its workers (an anonymous shared mapping) */
typedef struct shared {
    atomic_long next, done, failed;
    atomic_int error;
    char msg[512];
} shared;

static void worker(const map_job *j, shared *sh)
{
    for (;;) {
        const long i = atomic_fetch_add(&sh->next, 1);
        if (i >= j->ntodo || *j->stop || atomic_load(&sh->error))
            _exit(0);
        int stopped = 0, failed = 0;
        cpd_status st = do_point(j, j->todo[i], &stopped, &failed);
        if (st.code) {
            if (atomic_exchange(&sh->error, st.code) == 0)
                snprintf(sh->msg, sizeof sh->msg, "%s", st.msg);
            _exit(1);
        }
        if (stopped)
            _exit(0);
        atomic_fetch_add(&sh->failed, failed);
        atomic_fetch_add(&sh->done, 1);
    }
}

static void nap(void)
{
    const struct timespec ts = { 0, 50 * 1000 * 1000 };
    nanosleep(&ts, NULL);
}

/* wait for the workers, drawing progress; forward a stop once */
static int supervise(const map_job *j, shared *sh, pid_t *pid, int n)
{
    cpd_progress prog;
    cpd_progress_start_count(&prog, j->ntodo, j->quiet, "point");
    int alive = n, forwarded = 0, crashed = 0;
    while (alive > 0) {
        int status;
        const pid_t w = waitpid(-1, &status, WNOHANG);
        if (w > 0) {
            alive--;
            crashed += !WIFEXITED(status) || WEXITSTATUS(status) != 0;
            continue;
        }
        if (w < 0 && errno != EINTR)
            break;
        if (*j->stop && !forwarded) {
            for (int k = 0; k < n; k++)
                kill(pid[k], SIGTERM);
            forwarded = 1;
        }
        cpd_progress_update(&prog, atomic_load(&sh->done), 0.0);
        nap();
    }
    cpd_progress_finish(&prog, atomic_load(&sh->done), 0.0);
    return crashed;
}

cpd_status map_exec_fork(const map_job *j, int jobs, map_tally *t)
{
    shared *sh = mmap(NULL, sizeof *sh, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    if (sh == MAP_FAILED)
        return cpd_error(CPD_ERR_RUNTIME, "--jobs: shared memory: %s", strerror(errno));
    memset(sh, 0, sizeof *sh);
    pid_t pid[256];
    int n = 0;
    cpd_status st = cpd_ok();
    fflush(NULL); /* the workers must not repeat buffered output */
    for (; n < jobs && (long)n < j->ntodo; n++) {
        pid[n] = fork();
        if (pid[n] == 0)
            worker(j, sh);
        if (pid[n] < 0) {
            st = cpd_error(CPD_ERR_RUNTIME, "--jobs: fork: %s", strerror(errno));
            break;
        }
    }
    const int crashed = supervise(j, sh, pid, n);
    t->done = atomic_load(&sh->done);
    t->failed = atomic_load(&sh->failed);
    if (!st.code && atomic_load(&sh->error))
        st = cpd_error(atomic_load(&sh->error), "%s", sh->msg);
    else if (!st.code && crashed && !*j->stop)
        st = cpd_error(CPD_ERR_RUNTIME, "--jobs: %d worker process(es) died; rerun to compute the rest",
                       crashed);
    munmap(sh, sizeof *sh);
    return st;
}
