/* The commands of the tribodyn binary; each takes its own argv (argv[0] is
 * the command name) and returns the exit status. */
#ifndef TD_COMMANDS_H
#define TD_COMMANDS_H

int cmd_run(int argc, char **argv);
int cmd_bench(int argc, char **argv);
int cmd_ehl(int argc, char **argv);
int cmd_film(int argc, char **argv);
int cmd_figures(int argc, char **argv);
int cmd_tui(int argc, char **argv);
int cmd_sweep(int argc, char **argv);
int cmd_map(int argc, char **argv);
int cmd_complete(int argc, char **argv);

#endif
