/* A build without MPI (map_mpi.h): one process, nothing to share. */
#include "map_mpi.h"

void map_mpi_init(int *argc, char ***argv, int *rank, int *size)
{
    (void)argc, (void)argv;
    *rank = 0;
    *size = 1;
}

cpd_status map_mpi_share_status(cpd_status st, int size)
{
    (void)size;
    return st;
}

cpd_status map_mpi_run(const map_job *j, int rank, int size, map_tally *t)
{
    (void)rank, (void)size;
    return map_exec_serial(j, t);
}

void map_mpi_finalize(int size)
{
    (void)size;
}

int map_mpi_built(void)
{
    return 0;
}
