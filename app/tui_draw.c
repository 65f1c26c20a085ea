/* The explorer's screen: title and view tabs, the parameter pane, the
 * plot, the message and status lines and the function-key bar. */
#include <math.h>
#include <ncurses.h>
#include <string.h>

#include "tui.h"

enum { PAIR_STATUS = 8, PAIR_ERROR = 9, PAIR_TITLE = 10, PAIR_DIM = 11 };

static void fill_line(int y, int cols, chtype attr)
{
    attron(attr);
    mvhline(y, 0, ' ', cols);
    attroff(attr);
}

/* a string cut to n columns (bytes here: the texts are ASCII, except the
 * UTF-8 view names, which are short) */
static void put(int y, int x, const char *s, int n)
{
    if (n > 0)
        mvaddnstr(y, x, s, n);
}

static const char *on_off(bool b)
{
    return b ? "on" : "off";
}

static void draw_title(const tui *t, int cols)
{
    chtype attr = t->colors ? COLOR_PAIR(PAIR_TITLE) : A_REVERSE;
    fill_line(0, cols, attr);
    attron(attr | A_BOLD);
    char buf[1100];
    snprintf(buf, sizeof buf, " tribodyn  %.1000s%s", t->preset_label, tui_params_dirty(t) ? "  [modified]" : "");
    put(0, 0, buf, cols);
    attroff(attr | A_BOLD);
    /* the view tabs */
    int x = 0;
    move(1, 0);
    clrtoeol();
    for (int v = 0; v < VIEW_COUNT; v++) {
        const tui_view_info *vi = tui_view_get((tui_view)v);
        char tab[32];
        snprintf(tab, sizeof tab, " %s %s ", vi->key, vi->name);
        int len = (int)strlen(tab) - (strstr(tab, "\xc3\xa9") ? 1 : 0);
        if (x + len > cols)
            break;
        if (v == (int)t->view)
            attron(A_REVERSE | A_BOLD);
        mvaddstr(1, x, tab);
        if (v == (int)t->view)
            attroff(A_REVERSE | A_BOLD);
        x += len;
    }
}

static void draw_params(tui *t, int y0, int rows, int width)
{
    int n = tui_param_count();
    /* keep the cursor in view, with section headers counted as lines */
    int lines = 0, cursor_line = 0;
    const char *section = "";
    for (int i = 0; i < n; i++) {
        const td_param_key *k = tui_param_key(i);
        if (strcmp(k->section, section) != 0) {
            section = k->section;
            lines++;
        }
        if (i == t->cursor)
            cursor_line = lines;
        lines++;
    }
    if (cursor_line < t->scroll)
        t->scroll = cursor_line > 0 ? cursor_line - 1 : 0;
    if (cursor_line >= t->scroll + rows)
        t->scroll = cursor_line - rows + 1;
    int line = 0;
    section = "";
    for (int i = 0; i < n; i++) {
        const td_param_key *k = tui_param_key(i);
        if (strcmp(k->section, section) != 0) {
            section = k->section;
            int y = y0 + line - t->scroll;
            if (y >= y0 && y < y0 + rows) {
                char head[64];
                snprintf(head, sizeof head, "[%s]", section);
                attron(A_BOLD);
                put(y, 0, head, width);
                attroff(A_BOLD);
            }
            line++;
        }
        int y = y0 + line - t->scroll;
        line++;
        if (y < y0 || y >= y0 + rows)
            continue;
        char value[64], row[256];
        td_param_format(&t->params, k, value, sizeof value);
        int vw = (int)strlen(value), kw = width - vw - 3;
        if (kw < 4)
            kw = 4;
        if (kw > 120)
            kw = 120;
        char name[96];
        snprintf(name, sizeof name, "%s", k->key);
        if ((int)strlen(name) > kw)
            snprintf(name + kw - 1, sizeof name - (size_t)(kw - 1), "~");
        snprintf(row, sizeof row, " %-*s %s", kw, name, value);
        bool changed = td_param_get(&t->params, k) != td_param_get(&t->saved, k);
        if (i == t->cursor)
            attron(A_REVERSE);
        if (changed)
            attron(A_BOLD);
        mvhline(y, 0, ' ', width);
        put(y, 0, row, width);
        attroff(A_REVERSE | A_BOLD);
    }
    /* the divider (a UTF-8 line: the alternate character set is not
     * reliable under every terminal and multiplexer) */
    for (int y = y0; y < y0 + rows; y++)
        mvaddstr(y, width, t->utf8 ? "\xe2\x94\x82" : "|");
}

static void draw_status(const tui *t, int y, int cols)
{
    chtype attr = t->colors ? COLOR_PAIR(PAIR_STATUS) : A_REVERSE;
    fill_line(y, cols, attr);
    attron(attr);
    char buf[512];
    if (t->worker.running) {
        double f = atomic_load(&t->worker.fraction);
        int barw = cols / 3;
        char bar[256];
        int filled = (int)lround(f * barw);
        if (filled < 0)
            filled = 0;
        if (filled > barw)
            filled = barw;
        for (int i = 0; i < barw && i < (int)sizeof bar - 1; i++)
            bar[i] = i < filled ? '#' : '.';
        bar[barw < (int)sizeof bar - 1 ? barw : (int)sizeof bar - 1] = '\0';
        char what[sizeof t->worker.what];
        tui_worker_what(&t->worker, what, sizeof what);
        snprintf(buf, sizeof buf, " running: %s [%s] %3.0f%%  %.1f s  (Esc cancels)", what, bar,
                 100.0 * f, (td_now_ms() - t->worker.started_ms) / 1e3);
    } else if (t->have_cur) {
        /* the most useful first: what ran and what it did; the rest as far
         * as the width allows */
        const td_steady *s = &t->cur.run.steady;
        const td_params *p = &t->cur.params;
        char period[32], settled[32];
        if (s->period > 0)
            snprintf(period, sizeof period, "period-%d", s->period);
        else
            snprintf(period, sizeof period, "no period");
        if (isfinite(s->settling_periods))
            snprintf(settled, sizeof settled, "settled %.2f", s->settling_periods);
        else
            snprintf(settled, sizeof settled, "not settled");
        snprintf(buf, sizeof buf, " %s | %s S:%s N:%s T:%s | %s | p-p %.4f | %s | mean %.4f | %s | %.0f ms",
                 tui_stale(t) ? "stale" : "ready", td_model_name(p), on_off(p->film_stiffness),
                 on_off(p->normal_damping), on_off(p->tangential_damping), period, s->pp_x, settled, s->mean_x, td_regime_name(s->regime),
                 t->cur.ms);
    } else {
        snprintf(buf, sizeof buf, " ready | no result (F5 runs)");
    }
    put(y, 0, buf, cols);
    attroff(attr);
}

static void draw_message(const tui *t, int y, int cols)
{
    move(y, 0);
    clrtoeol();
    static const char *const prompts[] = {"", "value: ", "save preset as: ", "load preset: ",
                                          "unsaved edits: save them first? (y)es, (n)o: quit anyway, (c)ancel ",
                                          "find key: ", "map axes (x y): ", ""};
    if (t->prompt != PROMPT_NONE) {
        char buf[1400];
        if (t->prompt == PROMPT_EDIT) {
            const td_param_key *k = tui_param_key(t->cursor);
            snprintf(buf, sizeof buf, "%s%s%s%s = %s", k->key, k->unit[0] ? " (" : "", k->unit,
                     k->unit[0] ? ")" : "", t->input);
        } else if (t->prompt == PROMPT_QUIT) {
            snprintf(buf, sizeof buf, "%s", prompts[t->prompt]);
        } else {
            snprintf(buf, sizeof buf, "%s%s", prompts[t->prompt], t->input);
        }
        attron(A_BOLD);
        put(y, 0, buf, cols);
        attroff(A_BOLD);
        if (t->prompt != PROMPT_QUIT) {
            curs_set(1);
            int x = (int)strlen(buf);
            move(y, x < cols ? x : cols - 1);
        }
        return;
    }
    curs_set(0);
    if (t->message_error)
        attron(t->colors ? COLOR_PAIR(PAIR_ERROR) | A_BOLD : A_BOLD);
    put(y, 0, t->message, cols);
    if (t->message_error)
        attroff(t->colors ? COLOR_PAIR(PAIR_ERROR) | A_BOLD : A_BOLD);
}

static void draw_keybar(const tui *t, int y, int cols)
{
    static const char *const keys[][2] = {{"F1", "Help"}, {"F2", "Save"},    {"F3", "Load"},  {"F5", "Run"},
                                          {"s/n/t", "Film"}, {"1-9", "View"}, {"o", "Overlay"}, {"p", "PNG"},
                                          {"F10", "Quit"}};
    move(y, 0);
    clrtoeol();
    int x = 0;
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
        int need = (int)(strlen(keys[i][0]) + strlen(keys[i][1]) + 2);
        if (x + need > cols)
            break;
        attron(A_BOLD);
        mvaddstr(y, x, keys[i][0]);
        attroff(A_BOLD);
        x += (int)strlen(keys[i][0]);
        attron(t->colors ? COLOR_PAIR(PAIR_STATUS) : A_REVERSE);
        mvaddstr(y, x, keys[i][1]);
        attroff(t->colors ? COLOR_PAIR(PAIR_STATUS) : A_REVERSE);
        x += (int)strlen(keys[i][1]) + 1;
    }
}

static void draw_help(tui *t, int rows, int cols)
{
    int n = tui_help_lines();
    int w = cols - 4 < 76 ? cols - 4 : 76, h = rows - 4 < n + 4 ? rows - 4 : n + 4;
    int y0 = (rows - h) / 2, x0 = (cols - w) / 2;
    if (w < 20 || h < 5)
        return;
    if (t->help_scroll > n - (h - 4))
        t->help_scroll = n - (h - 4) > 0 ? n - (h - 4) : 0;
    for (int y = y0; y < y0 + h; y++)
        mvhline(y, x0, ' ', w);
    attron(A_BOLD);
    if (t->utf8) {
        mvhline(y0, x0, ACS_HLINE, w);
        mvhline(y0 + h - 1, x0, ACS_HLINE, w);
        mvvline(y0, x0, ACS_VLINE, h);
        mvvline(y0, x0 + w - 1, ACS_VLINE, h);
        mvaddch(y0, x0, ACS_ULCORNER);
        mvaddch(y0, x0 + w - 1, ACS_URCORNER);
        mvaddch(y0 + h - 1, x0, ACS_LLCORNER);
        mvaddch(y0 + h - 1, x0 + w - 1, ACS_LRCORNER);
    } else {
        mvhline(y0, x0, '-', w);
        mvhline(y0 + h - 1, x0, '-', w);
        mvvline(y0, x0, '|', h);
        mvvline(y0, x0 + w - 1, '|', h);
    }
    put(y0, x0 + 2, " tribodyn explorer: keys ", w - 4);
    attroff(A_BOLD);
    for (int i = 0; i < h - 4; i++) {
        char line[256];
        tui_help_line(t->help_scroll + i, line, sizeof line);
        put(y0 + 2 + i, x0 + 2, line, w - 4);
    }
    put(y0 + h - 2, x0 + 2, "Up/Down scroll, Esc or ? closes", w - 4);
}

void tui_draw(tui *t)
{
    double t0 = td_now_ms();
    int rows, cols;
    getmaxyx(stdscr, rows, cols);
    erase();
    memset(&t->image_want, 0, sizeof t->image_want);
    if (rows < 10 || cols < 40) {
        put(0, 0, "tribodyn: the terminal is too small (at least 40 x 10); q quits", cols);
        refresh();
        tui_images_flush(t);
        return;
    }
    draw_title(t, cols);
    int pane_w = cols / 3 + 6 < 38 ? cols / 3 + 6 : 38, body_y = 2, body_h = rows - 5;
    draw_params(t, body_y, body_h, pane_w);
    int stale_rows = tui_stale_draw(t, body_y, pane_w + 1, cols - pane_w - 1); /* tui_stale.c */
    tui_view_draw(t, body_y + stale_rows, pane_w + 1, body_h - stale_rows, cols - pane_w - 1);
    draw_message(t, rows - 3, cols);
    draw_status(t, rows - 2, cols);
    tui_complete_draw(t, rows - 2, cols); /* Tab's names in the load prompt (tui_files.c) */
    draw_keybar(t, rows - 1, cols);
    if (t->help) {
        draw_help(t, rows, cols);
        memset(&t->image_want, 0, sizeof t->image_want); /* the help is on top */
    }
    if (t->prompt != PROMPT_NONE && t->prompt != PROMPT_QUIT)
        draw_message(t, rows - 3, cols); /* leaves the cursor at the prompt */
    refresh();
    tui_images_flush(t);
    t->last_frame_ms = td_now_ms() - t0;
}
