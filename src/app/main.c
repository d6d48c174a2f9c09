/* curiepend: the thermomagnetic (Curie-point) pendulum, simulated and rendered. */
#include <malloc.h>
#include <stdio.h>
#include <string.h>

#include "commands.h"
#include "curiepend/version.h"

static void usage(FILE *f)
{
    fprintf(f, "curiepend " CPD_VERSION " - the thermomagnetic (Curie-point) pendulum\n"
               "\n"
               "A nickel ball on a rigid pendulum swings near a permanent magnet; heated past its\n"
               "Curie point it loses its magnetization, falls away, cools and is pulled back.\n"
               "3-D heat conduction in the ball, the magnet's field and the ball's magnetization,\n"
               "and the pendulum's motion advance together every time step.\n"
               "\n"
               "usage: curiepend COMMAND [SCENARIO.ini] [--set section.key=value ...] [options]\n"
               "\n"
               "commands:\n"
               "  run      simulate; write OUT/trace.csv, OUT/scenario.ini and frames (default; no\n"
               "           arguments runs the paper's 20-second case)\n"
               "  config   print the effective scenario and its [derived] section\n"
               "  field    magnet field B at points read from a file (--points FILE)\n"
               "  sweep    force-temperature | torque-angle sweeps (the paper's Fig. 2 and Fig. 3)\n"
               "  bench    time the coupled step (thermal, field+magnetization, force) on three meshes\n"
               "  plot     draw columns of a run's trace.csv against time as a PNG (the paper's Fig. 4)\n"
               "  map      design-space maps: full runs over a grid of keys, classified (sustained,\n"
               "           captured, released, irregular), in parallel (--jobs, MPI, --shard)\n"
               "  diff     compare two PNG images pixel by pixel\n"
               "  resume   continue an interrupted run (or extend a finished one) from DIR/run.h5\n"
               "  render   frames from DIR/run.h5 without simulating (other size, layout, colours)\n"
               "  export   DIR/run.h5 as a ParaView time series (VTK XML: bob.pvd, .vtu)\n"
               "\n"
               "'curiepend COMMAND --help' describes each command. Scenario keys: README.md.\n");
}

static const struct {
    const char *name;
    int (*fn)(int argc, char **argv);
} commands[] = {
    { "run", cpd_cmd_run },      { "config", cpd_cmd_config }, { "field", cpd_cmd_field },
    { "sweep", cpd_cmd_sweep },  { "bench", cpd_cmd_bench },   { "plot", cpd_cmd_plot },
    { "diff", cpd_cmd_diff },    { "map", cpd_cmd_map },
    { "resume", cpd_cmd_resume }, /* archive: run.h5 */
    { "render", cpd_cmd_render }, /* archive: run.h5 */
    { "export", cpd_cmd_export }, /* archive: run.h5 */
};

int main(int argc, char **argv)
{
    /* HDF5's deflate filter mallocs and frees ~256 KiB of zlib state per chunk: with
     * glibc's default 128 KiB trim threshold the heap top goes back to the kernel and is
     * faulted in again for every chunk of every snapshot; keeping 64 MiB cuts the system
     * time of a 5-s run with its archive from ~0.37 to ~0.13 s (README "Speed") */
    mallopt(M_TRIM_THRESHOLD, 64 << 20);
    /* setting the trim threshold also freezes glibc's mmap threshold at 128 KiB, so every
     * larger buffer (a frame's rows for deflate: 2.7 MB at 720p) was mapped and faulted
     * in afresh at each use: ~9 ms of a 720p PNG's 13 ms. Blocks up to 32 MiB (glibc's
     * limit) come from the heap and are reused (README "Speed", PNG) */
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    if (argc < 2) {
        char *args[] = { "run", NULL };
        fprintf(stderr, "curiepend: running the paper's case (curiepend run); 'curiepend --help' for more\n");
        return cpd_cmd_run(1, args);
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 || strcmp(cmd, "help") == 0) {
        usage(stdout);
        return 0;
    }
    if (strcmp(cmd, "--version") == 0) {
        printf("curiepend " CPD_VERSION "\n");
        return 0;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(cmd, commands[i].name) == 0)
            return commands[i].fn(argc - 1, argv + 1);
    fprintf(stderr, "curiepend: unknown command '%s'\n\n", cmd);
    usage(stderr);
    return 2;
}
