/* MPI distribution of a map's points (map_mpi.h). Messages are small text buffers:
 * worker -> rank 0 "P WALL\nROW" with P >= 0 a result, P = -1 ready for work, P = -2
 * stopping (interrupted), P = -3 an error (ROW = the message); rank 0 -> worker one
 * int, the next point or -1 = stop. Rank 0 polls (MPI_Iprobe plus a short sleep) so it
 * does not spin a core the workers need. */
#include "map_mpi.h"

#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "progress.h"

#define TAG_TO_MASTER 11
#define TAG_TO_WORKER 12
#define MSG_MAX (MAP_ROW_MAX + 64)

void map_mpi_init(int *argc, char ***argv, int *rank, int *size)
{
    *rank = 0, *size = 1;
    /* only when launched by an MPI launcher: a plain run stays a plain process */
    if (!getenv("OMPI_COMM_WORLD_SIZE") && !getenv("PMI_SIZE") && !getenv("PMIX_RANK") && !getenv("PMI_RANK"))
        return;
    MPI_Init(argc, argv);
    MPI_Comm_rank(MPI_COMM_WORLD, rank);
    MPI_Comm_size(MPI_COMM_WORLD, size);
    if (*size == 1)
        MPI_Finalize();
}

cpd_status map_mpi_share_status(cpd_status st, int size)
{
    if (size <= 1)
        return st;
    MPI_Bcast(&st, (int)sizeof st, MPI_BYTE, 0, MPI_COMM_WORLD);
    return st;
}

void map_mpi_finalize(int size)
{
    if (size > 1)
        MPI_Finalize();
}

static void send_master(long p, double wall, const char *row)
{
    char msg[MSG_MAX];
    const int n = snprintf(msg, sizeof msg, "%ld %.6f\n%s", p, wall, row ? row : "");
    MPI_Send(msg, (n < MSG_MAX ? n : MSG_MAX - 1) + 1, MPI_CHAR, 0, TAG_TO_MASTER, MPI_COMM_WORLD);
}

static cpd_status worker(const map_job *j)
{
    send_master(-1, 0.0, NULL);
    for (;;) {
        long p;
        MPI_Recv(&p, 1, MPI_LONG, 0, TAG_TO_WORKER, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        if (p < 0)
            return cpd_ok();
        char row[MAP_ROW_MAX];
        double wall = 0.0;
        int stopped = 0, failed = 0;
        cpd_status st = map_compute_row(j, p, row, sizeof row, &wall, &stopped, &failed);
        if (st.code) {
            send_master(-3, 0.0, st.msg);
            return st;
        }
        if (stopped) {
            send_master(-2, 0.0, NULL);
            return cpd_ok();
        }
        send_master(p, wall, row);
    }
}

typedef struct master {
    const map_job *j;
    map_tally *t;
    long next;
    int active, stopping;
    cpd_status st;
    cpd_progress prog;
} master;

/* one message from a worker: store its result, then hand it the next point or stop it */
static void handle(master *m, const char *msg, int src)
{
    long p = -1;
    double wall = 0.0;
    const char *nl = strchr(msg, '\n');
    if (sscanf(msg, "%ld %lf", &p, &wall) != 2 || !nl)
        p = -3, nl = "\nmalformed message from a worker";
    const char *row = nl + 1;
    if (p >= 0) {
        cpd_status st = map_store_point(m->j->dir, p, row, wall);
        if (st.code && !m->st.code)
            m->st = st, m->stopping = 1;
        if (!st.code) {
            char out[32];
            m->t->done++;
            m->t->failed += map_row_field(row, m->j->g->naxes, MAP_COL_OUTCOME, out, sizeof out) &&
                            strcmp(out, "failed") == 0;
        }
    } else if (p == -3 && !m->st.code) {
        m->st = cpd_error(CPD_ERR_RUNTIME, "rank %d: %s", src, row);
        m->stopping = 1;
    }
    if (p == -2 || p == -3) {
        m->active--; /* that worker has left */
        return;
    }
    long next = -1;
    if (!m->stopping && !*m->j->stop && m->next < m->j->ntodo)
        next = m->j->todo[m->next++];
    else
        m->active--;
    MPI_Send(&next, 1, MPI_LONG, src, TAG_TO_WORKER, MPI_COMM_WORLD);
}

static cpd_status run_master(const map_job *j, int size, map_tally *t)
{
    master m = { .j = j, .t = t, .active = size - 1, .st = cpd_ok() };
    cpd_progress_start_count(&m.prog, j->ntodo, j->quiet, "point");
    char msg[MSG_MAX];
    const struct timespec nap = { 0, 2 * 1000 * 1000 };
    while (m.active > 0) {
        int flag = 0;
        MPI_Status status;
        MPI_Iprobe(MPI_ANY_SOURCE, TAG_TO_MASTER, MPI_COMM_WORLD, &flag, &status);
        if (!flag) {
            cpd_progress_update(&m.prog, t->done, 0.0);
            nanosleep(&nap, NULL);
            continue;
        }
        MPI_Recv(msg, MSG_MAX, MPI_CHAR, status.MPI_SOURCE, TAG_TO_MASTER, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        msg[MSG_MAX - 1] = '\0';
        handle(&m, msg, status.MPI_SOURCE);
    }
    cpd_progress_finish(&m.prog, t->done, 0.0);
    return m.st;
}

cpd_status map_mpi_run(const map_job *j, int rank, int size, map_tally *t)
{
    if (size <= 1)
        return map_exec_serial(j, t);
    return rank == 0 ? run_master(j, size, t) : worker(j);
}

int map_mpi_built(void)
{
    return 1;
}
