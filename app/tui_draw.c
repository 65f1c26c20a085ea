/* The explorer's screen: title and view tabs, the parameter pane, the
 * plot, the message and status lines and the function-key bar. */
#include <math.h>
#include <ncurses.h>
#include <string.h>

#include "tui.h"
#include "tui_layout.h"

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

/* Where the last frame put things, for the mouse: each tab's columns
 * [x0, x1), the parameter on each screen row (-1: none), the plot's rectangle. */
static int tab_x0[VIEW_COUNT], tab_x1[VIEW_COUNT];
#define MAX_SCREEN_ROWS 512
static int row_param[MAX_SCREEN_ROWS];
static int pane_width, plot_y0, plot_y1;

int tui_layout_tab_at(int x)
{
    for (int v = 0; v < VIEW_COUNT; v++)
        if (x >= tab_x0[v] && x < tab_x1[v])
            return v;
    return -1;
}

int tui_layout_param_at(int y, int x)
{
    return y >= 0 && y < MAX_SCREEN_ROWS && x < pane_width ? row_param[y] : -1;
}

bool tui_layout_in_plot(int y, int x)
{
    return x > pane_width && y >= plot_y0 && y < plot_y1;
}

/* Short names for the tab bar when the full ones do not fit (cut further
 * as needed); the current tab always has its full name. */
static const char *const tab_short[VIEW_COUNT] = {
    [VIEW_DISPLACEMENT] = "x", [VIEW_VELOCITY] = "v",    [VIEW_ACCELERATION] = "a", [VIEW_PHASE] = "phase",
    [VIEW_POINCARE] = "Poinc", [VIEW_PROFILES] = "p,h",  [VIEW_STIFFNESS] = "stiff", [VIEW_DAMPING] = "damp",
    [VIEW_TANGENTIAL] = "c_to", [VIEW_SURFACE] = "3-D",  [VIEW_SPECTRUM] = "spec",  [VIEW_SWEEP] = "sweep",
    [VIEW_MAP] = "map",
};

/* A view's name as the terminal can show it: without UTF-8, "Poincare". */
static const char *tui_view_name(const tui *t, tui_view v)
{
    const char *name = tui_view_get(v)->name;
    if (!t->utf8 && strstr(name, "\xc3\xa9"))
        return v == VIEW_POINCARE ? "Poincare" : "?";
    return name;
}

/* screen columns of a string (UTF-8: the bytes that start a character) */
static int text_width(const char *s)
{
    int w = 0;
    for (; *s; s++)
        w += ((unsigned char)*s & 0xC0) != 0x80;
    return w;
}

/* Every view gets a tab: the names shrink (to short names, then cut to
 * fewer letters, at last to the key alone) until the bar fits. */
static void draw_tabs(const tui *t, int cols)
{
    move(1, 0);
    clrtoeol();
    char tabs[VIEW_COUNT][48];
    int cut = 64;
    for (;; cut--) {
        int width = 0;
        for (int v = 0; v < VIEW_COUNT; v++) {
            const char *key = tui_view_get((tui_view)v)->key;
            /* the current one padded on both sides (it is highlighted) */
            if (v == (int)t->view)
                snprintf(tabs[v], sizeof tabs[v], " %s %s ", key, tui_view_name(t, (tui_view)v));
            else if (cut >= 64)
                snprintf(tabs[v], sizeof tabs[v], " %s %s", key, tui_view_name(t, (tui_view)v));
            else if (cut > 0)
                snprintf(tabs[v], sizeof tabs[v], " %s %.*s", key, cut, tab_short[v]);
            else
                snprintf(tabs[v], sizeof tabs[v], " %s", key);
            width += text_width(tabs[v]);
        }
        if (width <= cols || cut == 0)
            break;
        if (cut == 64)
            cut = 6; /* after the full names: the short ones */
    }
    int x = 0;
    for (int v = 0; v < VIEW_COUNT; v++)
        tab_x0[v] = tab_x1[v] = -1;
    for (int v = 0; v < VIEW_COUNT && x < cols; v++) {
        int len = text_width(tabs[v]);
        tab_x0[v] = x;
        tab_x1[v] = x + len;
        if (v == (int)t->view)
            attron(A_REVERSE | A_BOLD);
        put(1, x, tabs[v], cols - x);
        if (v == (int)t->view)
            attroff(A_REVERSE | A_BOLD);
        x += len;
    }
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
    draw_tabs(t, cols);
}

static void draw_params(tui *t, int y0, int rows, int width)
{
    int n = tui_param_count();
    for (int y = 0; y < MAX_SCREEN_ROWS; y++)
        row_param[y] = -1;
    pane_width = width;
    plot_y0 = y0;
    plot_y1 = y0 + rows;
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
    /* never scrolled past the last key: no blank lines below it */
    if (t->scroll > lines - rows)
        t->scroll = lines - rows > 0 ? lines - rows : 0;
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
        if (y < MAX_SCREEN_ROWS)
            row_param[y] = i;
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

/* The status bar's first field: the state of what is on screen. */
static const char *status_state(const tui *t)
{
    return tui_stale(t) ? "stale" : "ready";
}

/* The result's fields by priority (state, model and switches, period, p-p,
 * mean, regime, time, settling): those that fit the width, the least
 * important dropped first, shown in this order. */
static void status_fields(const tui *t, char *buf, size_t size, int cols)
{
    const td_steady *s = &t->cur.run.steady;
    const td_params *p = &t->cur.params;
    char f[8][64];
    snprintf(f[0], sizeof f[0], "%s", status_state(t));
    /* the oscillator has no oil-film switches and no dimensional scale (its b is a nominal 1 m) */
    if (p->osc_enabled)
        snprintf(f[1], sizeof f[1], "oscillator omega %.4g", p->osc_omega);
    else
        snprintf(f[1], sizeof f[1], "%s S:%s N:%s T:%s", td_model_name(p), on_off(p->film_stiffness),
                 on_off(p->normal_damping), on_off(p->tangential_damping));
    if (s->period > 0)
        snprintf(f[2], sizeof f[2], "period-%d", s->period);
    else
        snprintf(f[2], sizeof f[2], "no period");
    /* in the units the plots are in (u) */
    if (tui_units_physical(t)) {
        double um = tui_unit_factor(t, 0);
        snprintf(f[3], sizeof f[3], "p-p %.4g %s", s->pp_x * um, t->utf8 ? "\xce\xbcm" : "um");
        snprintf(f[4], sizeof f[4], "mean %.4g %s", s->mean_x * um, t->utf8 ? "\xce\xbcm" : "um");
    } else {
        snprintf(f[3], sizeof f[3], "p-p %.4g", s->pp_x);
        snprintf(f[4], sizeof f[4], "mean %.4g", s->mean_x);
    }
    snprintf(f[5], sizeof f[5], "%s", td_regime_name(s->regime));
    snprintf(f[6], sizeof f[6], "%.0f ms", t->cur.ms);
    if (isfinite(s->settling_periods))
        snprintf(f[7], sizeof f[7], "settled %.1f", s->settling_periods);
    else
        snprintf(f[7], sizeof f[7], "not settled");
    /* the fields in priority order are the fields in screen order: keep
     * the longest prefix that fits (" a | b | c") */
    int n = 0, width = 0;
    for (int i = 0; i < 8; i++) {
        int w = (int)strlen(f[i]) + (i ? 3 : 1);
        if (width + w > cols && i > 0)
            break;
        width += w;
        n = i + 1;
    }
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < n && used < size; i++)
        used += (size_t)snprintf(buf + used, size - used, "%s%s", i ? " | " : " ", f[i]);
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
        status_fields(t, buf, sizeof buf, cols);
    } else {
        snprintf(buf, sizeof buf, " %s | no result (F5 runs)", status_state(t));
    }
    put(y, 0, buf, cols);
    attroff(attr);
}

#define MESSAGE_MAX_LINES 4

/* The rows the message takes (1 when a prompt is open: it has the line). */
static int message_rows(const tui *t, int cols)
{
    if (t->prompt != PROMPT_NONE || cols < 1)
        return 1;
    int start[MESSAGE_MAX_LINES], len[MESSAGE_MAX_LINES];
    int n = tui_wrap(t->message, cols, start, len, MESSAGE_MAX_LINES);
    return n > 1 ? n : 1;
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
    /* a long message (a refused value and its valid range) wraps onto the
     * rows above, which the body gave up for it */
    int start[MESSAGE_MAX_LINES], len[MESSAGE_MAX_LINES];
    int n = tui_wrap(t->message, cols, start, len, MESSAGE_MAX_LINES);
    for (int i = 0; i < n; i++) {
        int row = y - (n - 1) + i;
        move(row, 0);
        clrtoeol();
        put(row, 0, t->message + start[i], len[i]);
    }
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

/* The "too small" notice in the longest wording whose words all fit. */
static void draw_too_small(int rows, int cols)
{
    static const char *const texts[] = {"tribodyn: the terminal is too small (at least 40 x 10); q quits",
                                        "too small: at least 40 x 10; q quits", "too small (40x10); q quits",
                                        "40x10 needed; q quits", "40x10; q", "small"};
    for (size_t k = 0; k < sizeof texts / sizeof texts[0]; k++) {
        int start[8], len[8], total = (int)strlen(texts[k]);
        int n = tui_wrap(texts[k], cols, start, len, 8);
        bool fits = n > 0 && n <= rows && start[n - 1] + len[n - 1] == total;
        for (int i = 0; i < n && fits; i++) /* no word cut */
            fits = start[i] + len[i] == total || texts[k][start[i] + len[i]] == ' ';
        if (fits || k + 1 == sizeof texts / sizeof texts[0]) {
            for (int i = 0; i < n && i < rows; i++)
                put(i, 0, texts[k] + start[i], len[i]);
            return;
        }
    }
}

void tui_draw(tui *t)
{
    double t0 = td_now_ms();
    int rows, cols;
    getmaxyx(stdscr, rows, cols);
    erase();
    memset(&t->image_want, 0, sizeof t->image_want);
    if (rows < 10 || cols < 40) {
        draw_too_small(rows, cols);
        refresh();
        tui_images_flush(t);
        return;
    }
    tui_mouse_setup(t);
    draw_title(t, cols);
    int pane_w = cols / 3 + 6 < 38 ? cols / 3 + 6 : 38, body_y = 2;
    int body_h = rows - 4 - message_rows(t, cols);
    if (body_h < 6)
        body_h = 6;
    draw_params(t, body_y, body_h, pane_w);
    int stale_rows = tui_stale_draw(t, body_y, pane_w + 1, cols - pane_w - 1); /* tui_stale.c */
    tui_view_draw(t, body_y + stale_rows, pane_w + 1, body_h - stale_rows, cols - pane_w - 1);
    draw_message(t, rows - 3, cols);
    draw_status(t, rows - 2, cols);
    tui_complete_draw(t, rows - 2, cols); /* Tab's names in the load prompt (tui_files.c) */
    draw_keybar(t, rows - 1, cols);
    if (tui_snapshot_list_open() && !t->help) {
        tui_snapshot_draw(t, rows, cols);
        memset(&t->image_want, 0, sizeof t->image_want);
    }
    if (t->help) {
        tui_help_draw(t, rows, cols);
        memset(&t->image_want, 0, sizeof t->image_want); /* the help is on top */
    }
    if (t->prompt != PROMPT_NONE && t->prompt != PROMPT_QUIT)
        draw_message(t, rows - 3, cols); /* leaves the cursor at the prompt */
    refresh();
    tui_images_flush(t);
    t->last_frame_ms = td_now_ms() - t0;
}
