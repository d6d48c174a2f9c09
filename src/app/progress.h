/* A progress bar on stderr for long runs: steps, simulated time, ETA. Silent when
 * stderr is not a terminal or when quiet. */
#ifndef CPD_PROGRESS_H
#define CPD_PROGRESS_H

typedef struct cpd_progress {
    int enabled;
    long total;
    double t0_wall_s;
    double last_wall_s;
    const char *unit; /* "step" (with the simulated time) unless set by cpd_progress_start_count */
} cpd_progress;

double cpd_wall_s(void);
void cpd_progress_start(cpd_progress *p, long total_steps, int quiet);
/* Counting other things ("point" of a map): "point 3/64", no simulated time. */
void cpd_progress_start_count(cpd_progress *p, long total, int quiet, const char *unit);
void cpd_progress_update(cpd_progress *p, long step, double t_sim_s);
void cpd_progress_finish(cpd_progress *p, long step, double t_sim_s);

#endif
