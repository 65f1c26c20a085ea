/* The explorer's files: nothing the user has is lost without a question.
 * A preset or a PNG onto an existing file asks first; loading over unsaved
 * edits asks first; the load prompt completes preset names and files. */
#include <dirent.h>
#include <ncurses.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "tui.h"

static bool exists(const char *path)
{
    struct stat st;
    return lstat(path, &st) == 0;
}

static void ask(tui *t, int what, const char *path, const char *question)
{
    t->prompt = PROMPT_ASK;
    t->ask_what = what;
    snprintf(t->ask_path, sizeof t->ask_path, "%s", path);
    snprintf(t->input, sizeof t->input, "%.1000s (y)es, (n)o ", question);
    t->input_len = (int)strlen(t->input);
}

void tui_save_request(tui *t, const char *path)
{
    /* the file this session saved to holds nothing but its own earlier save */
    if (path[0] && exists(path) && strcmp(path, t->saved_path) != 0) {
        char q[1200];
        snprintf(q, sizeof q, "%.1000s exists: replace it?", path);
        ask(t, ASK_SAVE, path, q);
        return;
    }
    tui_preset_save(t, path);
    if (t->quit_after_save && !tui_params_dirty(t))
        t->quit = true;
    t->quit_after_save = false;
}

void tui_load_request(tui *t)
{
    if (tui_params_dirty(t)) {
        ask(t, ASK_LOAD, "", "unsaved edits: load another preset and lose them?");
        return;
    }
    t->prompt = PROMPT_LOAD;
    snprintf(t->input, sizeof t->input, "%s", t->preset_path);
    t->input_len = (int)strlen(t->input);
}

bool tui_png_request(tui *t, const char *path, bool whole_set)
{
    if (!exists(path))
        return true;
    char q[4300];
    if (whole_set)
        snprintf(q, sizeof q, "figures/ holds a figure set: replace it?");
    else
        snprintf(q, sizeof q, "%.4000s exists: replace it?", path);
    ask(t, whole_set ? ASK_SET : ASK_PNG, path, q);
    return false;
}

void tui_ask_key(tui *t, int key)
{
    bool yes = key == 'y' || key == 'Y', no = key == 'n' || key == 'N' || key == 27;
    if (!yes && !no)
        return; /* the question stays until it is answered */
    t->prompt = PROMPT_NONE;
    t->input[0] = '\0';
    t->input_len = 0;
    switch (t->ask_what) {
    case ASK_SAVE:
        if (yes) {
            tui_preset_save(t, t->ask_path);
            if (t->quit_after_save && !tui_params_dirty(t))
                t->quit = true;
        } else {
            tui_set_message(t, false, "not saved; %s unchanged", t->ask_path);
        }
        t->quit_after_save = false;
        break;
    case ASK_LOAD:
        if (yes) {
            t->prompt = PROMPT_LOAD;
            snprintf(t->input, sizeof t->input, "%s", t->preset_path);
            t->input_len = (int)strlen(t->input);
        } else {
            tui_set_message(t, false, "not loading; the edits stay");
        }
        break;
    case ASK_PNG:
    case ASK_SET:
        if (yes)
            tui_render_png_to(t, t->ask_what == ASK_SET ? "" : t->ask_path);
        else
            tui_set_message(t, false, "not written; %s unchanged", t->ask_what == ASK_SET ? "figures/" : t->ask_path);
        break;
    }
}

/* ---- Tab in the load prompt ---- */

typedef struct {
    char names[64][256];
    int n, total;
} candidates;

static void add(candidates *c, const char *name)
{
    for (int i = 0; i < c->n; i++)
        if (strcmp(c->names[i], name) == 0)
            return;
    c->total++;
    if (c->n < 64)
        snprintf(c->names[c->n++], sizeof c->names[0], "%.255s", name);
}

/* the entries of dir starting with prefix, as prefix_dir + name (a '/'
 * after directories; presets by name without ".ini") */
static void scan(candidates *c, const char *dir, const char *shown_dir, const char *prefix, bool preset_names)
{
    DIR *d = opendir(dir[0] ? dir : ".");
    if (!d)
        return;
    size_t pl = strlen(prefix);
    const struct dirent *e;
    while ((e = readdir(d))) {
        if (strncmp(e->d_name, prefix, pl) != 0 || strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        if (e->d_name[0] == '.' && prefix[0] != '.')
            continue;
        char full[2048], name[512];
        snprintf(full, sizeof full, "%s/%s", dir[0] ? dir : ".", e->d_name);
        struct stat st;
        bool is_dir = stat(full, &st) == 0 && S_ISDIR(st.st_mode);
        size_t n = strlen(e->d_name);
        if (preset_names) {
            if (is_dir || n <= 4 || strcmp(e->d_name + n - 4, ".ini") != 0)
                continue;
            snprintf(name, sizeof name, "%.*s", (int)(n - 4), e->d_name);
        } else {
            snprintf(name, sizeof name, "%s%s%s", shown_dir, e->d_name, is_dir ? "/" : "");
        }
        add(c, name);
    }
    closedir(d);
}

static int cmp_names(const void *a, const void *b)
{
    return strcmp(a, b);
}

void tui_load_complete(tui *t)
{
    static candidates c;
    memset(&c, 0, sizeof c);
    t->input[t->input_len] = '\0';
    const char *slash = strrchr(t->input, '/');
    char dir[1100] = "", shown[1100] = "";
    const char *prefix = t->input;
    if (slash) {
        snprintf(shown, sizeof shown, "%.*s", (int)(slash - t->input) + 1, t->input);
        snprintf(dir, sizeof dir, "%.*s", slash == t->input ? 1 : (int)(slash - t->input), t->input);
        prefix = slash + 1;
    } else {
        /* names, as --preset takes them, from every directory it searches */
        char dirs[CLI_PRESET_DIRS][CLI_PATH_MAX];
        int nd = cli_preset_dirs(dirs, CLI_PRESET_DIRS);
        for (int d = 0; d < nd; d++)
            if (strcmp(dirs[d], ".") != 0)
                scan(&c, dirs[d], "", prefix, true);
    }
    scan(&c, dir, shown, prefix, false);
    t->completions[0] = '\0';
    if (c.n == 0) {
        snprintf(t->completions, sizeof t->completions, " no preset name or file starts with '%.400s'", t->input);
        return;
    }
    qsort(c.names, (size_t)c.n, sizeof c.names[0], cmp_names);
    /* the longest prefix common to all: the whole name when unique */
    size_t common = strlen(c.names[0]);
    for (int i = 1; i < c.n; i++) {
        size_t k = 0;
        while (k < common && c.names[i][k] == c.names[0][k])
            k++;
        common = k;
    }
    if (common > (size_t)t->input_len && common < sizeof t->input) {
        memcpy(t->input, c.names[0], common);
        t->input[common] = '\0';
        t->input_len = (int)common;
    }
    if (c.n == 1)
        return;
    char *list = t->completions;
    size_t size = sizeof t->completions;
    int len = snprintf(list, size, " %d:", c.total);
    for (int i = 0; i < c.n && len > 0 && (size_t)len < size; i++)
        len += snprintf(list + len, size - (size_t)len, " %s", c.names[i]);
}

void tui_complete_draw(const tui *t, int y, int cols)
{
    if (t->prompt != PROMPT_LOAD || !t->completions[0])
        return;
    move(y, 0);
    clrtoeol();
    attron(A_BOLD);
    mvaddnstr(y, 0, t->completions, cols);
    attroff(A_BOLD);
}
