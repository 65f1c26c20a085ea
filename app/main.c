/* tribodyn: spur gear tribo-dynamics. Dispatches to the commands. */
#include <errno.h>
#include <fcntl.h>
#include <stdbool.h>
#include <locale.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "commands.h"
#include "td_ehl.h"

static void usage(FILE *f)
{
    fputs("usage: tribodyn COMMAND [options]\n"
          "\n"
          "The enhanced spur gear dynamic model of 'Effects of oil film stiffness and\n"
          "damping on spur gear dynamics': mesh stiffness, oil film stiffness and damping,\n"
          "backlash dynamics.\n"
          "\n"
          "commands:\n"
          "  run        dynamic response of a model (--model conventional ... enhanced, all)\n"
          "  ehl        one EHL line-contact solve at a point of the path of contact\n"
          "  film       oil film stiffness and damping along the path of contact\n"
          "  figures    the paper's figure set and more (PNG, SVG, PDF with CSV data)\n"
          "  sweep      frequency-response and bifurcation sweeps of any preset key\n"
          "  map        2-D parameter maps: period, impact regime, amplitude over two keys\n"
          "  tui        the explorer: toggles, views, edits (the default on a terminal)\n"
          "  bench      timings of the hot paths\n"
          "  help       this list; help COMMAND (or COMMAND --help): the options of one\n"
          "  --version  print the version\n"
          "\n"
          "Every command takes --preset FILE, --set SECTION.KEY=VALUE and --help.\n"
          "Without a command on a terminal: the explorer (tribodyn tui).\n",
          f);
}

static const struct {
    const char *name;
    int (*fn)(int, char **);
} commands[] = {
    {"run", cmd_run},
    {"bench", cmd_bench},
    {"ehl", cmd_ehl},
    {"film", cmd_film},
    {"sweep", cmd_sweep},
    {"map", cmd_map},
    {"figures", cmd_figures},
    {"tui", cmd_tui},
    {"complete", cmd_complete}, /* for the shell's completion; not in the usage (tribodyn(1)) */
};

int main(int argc, char **argv)
{
    cli_hold_closed_stdio();
    /* a command's result leaves in one write at the end where it fits: its
     * failure (a full disk) then reports its own errno, and a pipe's reader
     * gets whole lines */
    static char out_buffer[1 << 20];
    if (!isatty(STDOUT_FILENO))
        setvbuf(stdout, out_buffer, _IOFBF, sizeof out_buffer);
    /* numbers in presets, CSV and JSON are always C-locale */
    setlocale(LC_ALL, "C");
    td_ehl_runtime_init();
    /* no command: the explorer on a terminal, the usage elsewhere; options
     * without a command (tribodyn --preset x.ini) go to the explorer too */
    if (argc < 2 || (argv[1][0] == '-' && argv[1][1] == '-' && strcmp(argv[1], "--help") != 0 &&
                     strcmp(argv[1], "--version") != 0)) {
        if (isatty(STDIN_FILENO) && isatty(STDOUT_FILENO)) {
            char *tui_argv[TD_CLI_MAX_SETS * 2 + 8];
            int n = 0;
            tui_argv[n++] = "tui";
            for (int i = 1; i < argc && n < (int)(sizeof tui_argv / sizeof tui_argv[0]) - 1; i++)
                tui_argv[n++] = argv[i];
            tui_argv[n] = NULL;
            return cmd_tui(n, tui_argv);
        }
        if (argc < 2) {
            usage(stdout);
            return TD_EXIT_OK;
        }
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "--version") == 0 || strcmp(cmd, "version") == 0) {
        /* a word after it was meant for something: say so, not ignore it */
        if (argc > 2) {
            fprintf(stderr, "tribodyn: %s takes no arguments ('%s' given)\n", cmd, argv[2]);
            return TD_EXIT_USAGE;
        }
        printf("tribodyn %s\n", TD_VERSION);
        return cli_finish_stdout("tribodyn", TD_EXIT_OK);
    }
    bool help = strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 || strcmp(cmd, "help") == 0;
    if (help && (argc == 2 || strcmp(argv[2], "help") == 0)) {
        usage(stdout);
        return cli_finish_stdout("tribodyn", TD_EXIT_OK);
    }
    if (help && argc > 3) {
        fprintf(stderr, "tribodyn: %s takes one command ('%s' after '%s')\n", cmd, argv[3], argv[2]);
        return TD_EXIT_USAGE;
    }
    /* help COMMAND: that command's own help, as COMMAND --help */
    static char help_option[] = "--help";
    char *help_argv[] = {help ? argv[2] : NULL, help_option, NULL};
    if (help)
        cmd = argv[2];
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(cmd, commands[i].name) == 0) {
            /* the explorer restores its terminal on signals of its own */
            if (commands[i].fn == cmd_tui && !help)
                return cmd_tui(argc - 1, argv + 1);
            cli_install_interrupt();
            int rc = help ? commands[i].fn(2, help_argv) : commands[i].fn(argc - 1, argv + 1);
            rc = cli_finish_stdout("tribodyn", rc);
            /* interrupted: 128 + the signal, as a shell reports a process it
             * ended, whatever the command made of the interruption */
            return cli_interrupt_signal() ? 128 + cli_interrupt_signal() : rc;
        }
    fprintf(stderr, "tribodyn: unknown command '%s'\n\n", cmd);
    usage(stderr);
    return TD_EXIT_USAGE;
}
