/* MPI distribution of a map's points (docs/map.md "Parallel"): rank 0 hands out points
 * one at a time as ranks ask (dynamic load balancing: points differ in cost), stores
 * every result as it arrives and writes map.csv; the other ranks compute. Built with
 * -DCPD_WITH_MPI=ON (map_mpi.c); otherwise map_mpi_none.c, where size is always 1. */
#ifndef CPD_MAP_MPI_H
#define CPD_MAP_MPI_H

#include "map_exec.h"

/* MPI_Init when the program was started by an MPI launcher (mpirun, srun); rank 0 and
 * size 1 otherwise. */
void map_mpi_init(int *argc, char ***argv, int *rank, int *size);

/* Rank 0's status, on every rank (the others wait for its check of the folder). */
cpd_status map_mpi_share_status(cpd_status st, int size);

/* Rank 0: dispatch and store; other ranks: compute until told to stop. */
cpd_status map_mpi_run(const map_job *j, int rank, int size, map_tally *t);

void map_mpi_finalize(int size);

/* 1 when this program was built with MPI. */
int map_mpi_built(void);

#endif
