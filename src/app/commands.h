/* The subcommands of the curiepend program; each returns the exit status. */
#ifndef CPD_COMMANDS_H
#define CPD_COMMANDS_H

int cpd_cmd_run(int argc, char **argv);
int cpd_cmd_config(int argc, char **argv);
int cpd_cmd_field(int argc, char **argv);
int cpd_cmd_sweep(int argc, char **argv);
int cpd_cmd_bench(int argc, char **argv);
int cpd_cmd_plot(int argc, char **argv);
int cpd_cmd_map(int argc, char **argv);
int cpd_cmd_diff(int argc, char **argv);

#endif
