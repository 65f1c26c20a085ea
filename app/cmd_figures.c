/* tribodyn figures: the paper's figure set and more, as PNG, SVG or PDF,
 * each with its data as CSV beside it. */
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "commands.h"
#include "json.h"
#include "td_figures.h"
#include "td_film_cache.h"

static void usage(void)
{
    puts("usage: tribodyn figures [--out DIR] [--format png|svg|pdf] [--dpi N] [--only NAME,...] [options]\n"
         "\n"
         "Runs the five models of the paper at the preset's operating point (the film\n"
         "table from the cache) and draws the figure set: the paper's Figs 6-13, the mesh\n"
         "stiffness models side by side and 3-D surfaces of the pressure and the film.\n"
         "Each figure's data goes beside it as NAME.csv. Files are written atomically.\n"
         "\n"
         "options:\n"
         "  --out DIR                where to write (default: figures; created if missing)\n"
         "  --format png|svg|pdf     file format (default: the preset's [output] format, png)\n"
         "  --dpi N                  PNG resolution, 72 to 600 (default: [output] dpi, 150)\n"
         "  --only NAME,...          just these figures (see --list)\n"
         "  --group paper|beyond|all the paper's figures, those beyond it (sweep, spectrum,\n"
         "                           basin, the enhanced model's frequency response against the\n"
         "                           conventional one: a film table per value, cached; a map over\n"
         "                           omega_e and f_m), or both (default)\n"
         "  --titles                 draw the figure and panel titles (default: none, as a\n"
         "                           journal wants: the caption says it; panel letters stay)\n"
         "  --list                   list the figures and exit\n"
         "  --json                   print one JSON object listing the files\n"
         "  --no-cache               neither read nor write the film table on disk\n"
         "  --preset FILE, --set SECTION.KEY=VALUE, --help");
}


/* mkdir -p, then prove the directory takes a file */
static int prepare_dir(const td_cli *cli, const char *dir)
{
    char buf[4096];
    if (snprintf(buf, sizeof buf, "%s", dir) >= (int)sizeof buf) {
        cli_error(cli, "--out %s: the path is too long", dir);
        return TD_EXIT_USAGE;
    }
    for (char *q = buf + 1; *q; q++) {
        if (*q != '/')
            continue;
        *q = '\0';
        if (mkdir(buf, 0755) != 0 && errno != EEXIST) {
            cli_error(cli, "cannot create %s: %s", buf, strerror(errno));
            return TD_EXIT_FAIL;
        }
        *q = '/';
    }
    if (mkdir(buf, 0755) != 0 && errno != EEXIST) {
        cli_error(cli, "cannot create %s: %s", buf, strerror(errno));
        return TD_EXIT_FAIL;
    }
    struct stat st;
    if (stat(buf, &st) != 0 || !S_ISDIR(st.st_mode)) {
        cli_error(cli, "--out %s is not a directory", dir);
        return TD_EXIT_FAIL;
    }
    char probe[4200];
    snprintf(probe, sizeof probe, "%s/.tribodyn-probe-XXXXXX", buf);
    int fd = mkstemp(probe);
    if (fd < 0) {
        cli_error(cli, "cannot write to %s: %s", dir, strerror(errno));
        return TD_EXIT_FAIL;
    }
    close(fd);
    unlink(probe);
    return TD_EXIT_OK;
}

/* The preset must not be one of the files the figures would replace. */
static int check_outputs(const td_cli *cli, const bool *want, const char *dir, td_format fmt)
{
    if (fmt == TD_FORMAT_AUTO)
        fmt = TD_FORMAT_PNG;
    int rc = TD_EXIT_OK;
    for (int i = 0; i < td_figures_count() && rc == TD_EXIT_OK; i++) {
        if (!want[i])
            continue;
        char fig[4096], csv[4096];
        const char *name = td_figures_entry(i)->name;
        if (snprintf(fig, sizeof fig, "%s/%s.%s", dir, name, td_format_extension(fmt)) >= (int)sizeof fig ||
            snprintf(csv, sizeof csv, "%s/%s.csv", dir, name) >= (int)sizeof csv) {
            cli_error(cli, "--out: the path is too long (at most %zu characters with the figure's name)",
                      sizeof fig - 1);
            return TD_EXIT_USAGE;
        }
        const char *files[] = {fig, csv};
        rc = cli_check_files(cli, NULL, files, 2);
    }
    return rc;
}

/* --only: a comma-separated list of names, each checked */
static int select_figures(const td_cli *cli, const char *only, bool *want)
{
    int n = td_figures_count();
    for (int i = 0; i < n; i++)
        want[i] = only == NULL && !td_figures_entry(i)->single;
    if (!only)
        return TD_EXIT_OK;
    char buf[4096];
    snprintf(buf, sizeof buf, "%s", only);
    for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        int i = td_figures_find(tok);
        if (i < 0) {
            cli_error(cli, "--only: no figure called '%s' (tribodyn figures --list shows them)", tok);
            return TD_EXIT_USAGE;
        }
        want[i] = true;
    }
    return TD_EXIT_OK;
}

int cmd_figures(int argc, char **argv)
{
    td_cli cli = {.command = "figures"};
    const char *out = "figures", *format = NULL, *dpi_text = NULL, *only = NULL, *group = "all";
    bool list = false, titles = false;
    const cli_option opts[] = {{"out", &out, NULL, CLI_VALUE},       {"format", &format, NULL, CLI_VALUE}, {"dpi", &dpi_text, NULL, CLI_VALUE},
                               {"only", &only, NULL, CLI_VALUE},     {"group", &group, NULL, CLI_VALUE},   {"list", NULL, &list, CLI_VALUE},
                               {"titles", NULL, &titles, CLI_VALUE},    {0}};
    if (cli_parse(&cli, argc, argv, opts) != TD_EXIT_OK)
        return TD_EXIT_USAGE;
    if (cli.help) {
        usage();
        return TD_EXIT_OK;
    }
    const int nfig = td_figures_count();
    if (list) {
        for (int i = 0; i < nfig; i++)
            printf("%-46s %s%s\n", td_figures_entry(i)->name, td_figures_entry(i)->caption,
                   td_figures_entry(i)->single ? " [with --only]" : "");
        return TD_EXIT_OK;
    }
    td_error err;
    td_format fmt = TD_FORMAT_PNG;
    if (format && td_format_parse(format, &fmt, &err) != TD_OK) {
        cli_error(&cli, "--format %s", err.msg);
        return TD_EXIT_USAGE;
    }
    int dpi = 150;
    if (dpi_text && !cli_parse_int(&cli, "--dpi", dpi_text, 72, 600, &dpi))
        return TD_EXIT_USAGE;
    bool *want = calloc((size_t)nfig, sizeof *want);
    if (!want)
        return TD_EXIT_FAIL;
    int rc = select_figures(&cli, only, want);
    if (rc == TD_EXIT_OK && strcmp(group, "all") != 0) {
        bool beyond = strcmp(group, "beyond") == 0;
        if (!beyond && strcmp(group, "paper") != 0) {
            cli_error(&cli, "--group %s: expected paper, beyond or all", group);
            rc = TD_EXIT_USAGE;
        }
        for (int i = 0; i < nfig; i++)
            if (td_figures_entry(i)->analysis != beyond)
                want[i] = false;
    }
    int wanted = 0;
    for (int i = 0; i < nfig; i++)
        wanted += want[i];
    if (rc == TD_EXIT_OK && wanted == 0) {
        /* an empty --only, or --only outside --group: nothing to draw is a mistake, not a success */
        cli_error(&cli, "--only %s%s%s: no figure selected (tribodyn figures --list shows them)", only ? only : "",
                  strcmp(group, "all") != 0 ? " --group " : "", strcmp(group, "all") != 0 ? group : "");
        rc = TD_EXIT_USAGE;
    }
    /* each part of the study only when a figure wanted needs it: the
     * compare part costs a film table per value */
    td_study_parts parts = {false, false, 0, false};
    for (int i = 0; i < nfig; i++) {
        const td_figure_entry *e = td_figures_entry(i);
        parts.compare = parts.compare || (want[i] && e->compare);
        parts.map = parts.map || (want[i] && e->map);
        parts.analysis = parts.analysis || (want[i] && e->analysis && !e->compare && !e->map);
    }
    td_params p;
    char label[PATH_MAX + 64];
    if (rc == TD_EXIT_OK)
        rc = cli_load_params(&cli, &p, label, sizeof label);
    if (rc == TD_EXIT_OK && p.osc_enabled) {
        /* every figure of the set is of the gear pair (its five models, the film, the EHL contact) */
        cli_error(&cli, "the preset has [oscillator] enabled = on: the figure set draws the gear pair (the five "
                        "models, the oil film, the EHL contact), which the oscillator does not have; for the "
                        "oscillator use tribodyn run --csv, sweep and map (or the explorer), or set "
                        "oscillator.enabled=off");
        rc = TD_EXIT_FAIL;
    }
    if (rc == TD_EXIT_OK) {
        /* the preset's [output] unless the command line says otherwise */
        if (!format && td_format_parse(td_output_format_name(p.output_format), &fmt, &err) != TD_OK) {
            cli_error(&cli, "[output] format: %s", err.msg);
            rc = TD_EXIT_FAIL;
        }
        if (!dpi_text)
            dpi = p.output_dpi;
    }
    if (rc == TD_EXIT_OK)
        rc = check_outputs(&cli, want, out, fmt);
    if (rc == TD_EXIT_OK)
        rc = prepare_dir(&cli, out);
    if (rc != TD_EXIT_OK) {
        free(want);
        return rc;
    }

    cli_progress_state ps = {0};
    td_progress progress = {cli_progress, &ps};
    td_film_cache *cache = cli_film_cache(&cli, 1, &p);
    td_study study;
    double t0 = td_now_ms();
    if (!cache) {
        free(want);
        return TD_EXIT_FAIL;
    }
    td_status st = td_study_run_parts(&study, &p, cache, &parts, &progress, &err);
    cli_progress_done(&ps);
    td_film_cache_free(cache);
    if (st != TD_OK) {
        cli_error(&cli, "%s", err.msg);
        free(want);
        return TD_EXIT_FAIL;
    }
    for (int i = 0; i < TD_STUDY_MODELS; i++)
        if (study.model[i].film_note[0]) {
            cli_error(&cli, "note: %s", study.model[i].film_note);
            break;
        }
    double t1 = td_now_ms();
    td_figure_done *done = calloc((size_t)nfig, sizeof *done);
    if (!done) {
        td_study_free(&study);
        free(want);
        return TD_EXIT_FAIL;
    }
    /* both cores: the figures are independent */
    /* where the numbers came from, for the CSV headers */
    char provenance[3072];
    int np = snprintf(provenance, sizeof provenance, "preset: %s", label);
    for (int k = 0; k < cli.nsets && np > 0 && (size_t)np < sizeof provenance; k++)
        np += snprintf(provenance + np, sizeof provenance - (size_t)np, "%s%s", k == 0 ? "\noverrides: --set " : " --set ",
                       cli.sets[k]);
    if (cli.nsets == 0 && np > 0 && (size_t)np < sizeof provenance)
        snprintf(provenance + np, sizeof provenance - (size_t)np, "\noverrides: none");
    const td_figure_options opt = {fmt, dpi, titles, provenance};
    st = td_figures_write_set(&study, want, out, &opt, p.threads, cli_interrupt_flag(), done, &err);
    if (st != TD_OK) {
        cli_error(&cli, "%s", st == TD_ERR_CANCELLED ? "interrupted: the figures written so far are complete"
                                                     : err.msg);
        rc = TD_EXIT_FAIL;
    }
    td_json j;
    if (cli.json) {
        json_init(&j, stdout);
        json_begin_object(&j);
        json_key(&j, "figures");
        json_begin_array(&j);
    }
    for (int i = 0; i < nfig; i++) {
        if (!done[i].written)
            continue;
        if (cli.json) {
            json_begin_object(&j);
            json_kv_string(&j, "name", td_figures_entry(i)->name);
            json_kv_string(&j, "path", done[i].path);
            json_kv_string(&j, "caption", td_figures_entry(i)->caption);
            json_kv_number(&j, "ms", done[i].ms);
            json_end_object(&j);
        } else {
            printf("%s  %s\n", done[i].path, td_figures_entry(i)->caption);
        }
    }
    if (cli.json) {
        json_end_array(&j);
        json_kv_number(&j, "study_ms", t1 - t0);
        json_kv_number(&j, "render_ms", td_now_ms() - t1);
        json_kv_bool(&j, "complete", rc == TD_EXIT_OK);
        json_end_object(&j);
        json_finish(&j);
    }
    free(done);
    td_study_free(&study);
    free(want);
    return rc;
}
