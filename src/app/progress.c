#include "progress.h"

#include <stdio.h>
#include <time.h>
#include <unistd.h>

double cpd_wall_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void cpd_progress_start(cpd_progress *p, long total_steps, int quiet)
{
    p->enabled = !quiet && isatty(STDERR_FILENO);
    p->total = total_steps > 0 ? total_steps : 1;
    p->t0_wall_s = cpd_wall_s();
    p->last_wall_s = 0.0;
    p->unit = NULL;
}

void cpd_progress_start_count(cpd_progress *p, long total, int quiet, const char *unit)
{
    cpd_progress_start(p, total, quiet);
    p->unit = unit;
}

static void draw(const cpd_progress *p, long step, double t_sim_s, double now)
{
    const int width = 30;
    const double frac = (double)step / (double)p->total;
    const int filled = (int)(frac * width + 0.5);
    const double elapsed = now - p->t0_wall_s;
    const double eta = frac > 0.0 ? elapsed * (1.0 - frac) / frac : 0.0;
    char bar[64];
    for (int i = 0; i < width; i++)
        bar[i] = i < filled ? '#' : '-';
    bar[width] = '\0';
    if (p->unit)
        fprintf(stderr, "\r[%s] %3.0f%%  %s %ld/%ld  ETA %.0f s ", bar, 100.0 * frac, p->unit, step, p->total,
                eta);
    else
        fprintf(stderr, "\r[%s] %3.0f%%  step %ld/%ld  t = %.2f s  ETA %.0f s ", bar, 100.0 * frac, step,
                p->total, t_sim_s, eta);
    fflush(stderr);
}

void cpd_progress_update(cpd_progress *p, long step, double t_sim_s)
{
    if (!p->enabled)
        return;
    const double now = cpd_wall_s();
    if (now - p->last_wall_s < 0.1) /* at most ten redraws a second */
        return;
    p->last_wall_s = now;
    draw(p, step, t_sim_s, now);
}

void cpd_progress_finish(cpd_progress *p, long step, double t_sim_s)
{
    if (!p->enabled)
        return;
    draw(p, step, t_sim_s, cpd_wall_s());
    fputc('\n', stderr);
}
