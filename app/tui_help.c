/* The help screen: the key table's lines wrapped to the terminal, paged
 * (Up/Down, PgUp/PgDn, Space, g/G) and searched (/ then n for the next). */
#include <ctype.h>
#include <ncurses.h>
#include <stdio.h>
#include <string.h>

#include "tui_layout.h"

/* Keys whose lower and upper case do different things: said plainly first,
 * since s and S, t and T look alike in the table. */
static const char *const preface[] = {
    "Upper and lower case are different keys:",
    "  s toggles the oil film stiffness; S shows the spectrum view.",
    "  t toggles the oil film tangential damping; T zooms the time axis on the transient.",
    "",
};
#define NPREFACE ((int)(sizeof preface / sizeof preface[0]))

/* one explorer per process: the help's search needs no room in the state */
static struct {
    bool typing;
    char text[64];
    int len;
    bool not_found;
} search;

int tui_wrap(const char *text, int cols, int start[], int len[], int max)
{
    int n = 0, at = 0, total = (int)strlen(text);
    if (cols < 1)
        return 0;
    while (at < total && n < max) {
        int end = at + cols;
        if (end >= total) {
            end = total;
        } else {
            int sp = end;
            while (sp > at && text[sp] != ' ')
                sp--;
            if (sp > at)
                end = sp;
        }
        start[n] = at;
        len[n++] = end - at;
        at = end;
        while (text[at] == ' ')
            at++;
    }
    return n;
}

/* The help's text line i of the unwrapped list (preface, then bindings). */
static int source_lines(void) { return NPREFACE + tui_help_lines(); }

static void source_line(int i, char *buf, size_t size)
{
    if (i < NPREFACE)
        snprintf(buf, size, "%s", preface[i]);
    else
        tui_help_line(i - NPREFACE, buf, size);
}

/* The wrapped lines at width w: continuation lines indented under the
 * action (10 columns, past the keys). Fills out (may be NULL) with the
 * source line and offset of each; returns the count. */
typedef struct {
    short src, start, len, indent;
} help_row;

static int layout(int w, help_row *out, int max)
{
    int n = 0;
    for (int i = 0; i < source_lines(); i++) {
        char line[256];
        source_line(i, line, sizeof line);
        int indent = i < NPREFACE ? 2 : 10;
        int start[8], len[8];
        int k = tui_wrap(line, w, start, len, 1);
        if (k == 0) { /* an empty line */
            if (n < max)
                out[n] = (help_row){(short)i, 0, 0, 0};
            n++;
            continue;
        }
        if (n < max)
            out[n] = (help_row){(short)i, (short)start[0], (short)len[0], 0};
        n++;
        int at = start[0] + len[0];
        while (line[at] == ' ')
            at++;
        if (w - indent < 8)
            indent = 0;
        while (line[at]) {
            k = tui_wrap(line + at, w - indent, start, len, 1);
            if (k == 0)
                break;
            if (n < max)
                out[n] = (help_row){(short)i, (short)(at + start[0]), (short)len[0], (short)indent};
            n++;
            at += start[0] + len[0];
            while (line[at] == ' ')
                at++;
        }
    }
    return n < max ? n : max;
}

#define MAX_ROWS 1024

/* the box's size: the whole terminal but a margin, the text inside it */
static void geometry(int rows, int cols, int *y0, int *x0, int *h, int *w)
{
    *w = cols >= 84 ? 80 : cols - 2;
    *h = rows - 2;
    *y0 = (rows - *h) / 2;
    *x0 = (cols - *w) / 2;
}

static int page_rows(int h) { return h - 4 > 1 ? h - 4 : 1; }

static void clamp_scroll(tui *t, int n, int page)
{
    if (t->help_scroll > n - page)
        t->help_scroll = n - page;
    if (t->help_scroll < 0)
        t->help_scroll = 0;
}

static bool contains(const char *hay, const char *needle)
{
    size_t n = strlen(needle);
    for (; *hay; hay++) {
        size_t i = 0;
        while (i < n && hay[i] && tolower((unsigned char)hay[i]) == tolower((unsigned char)needle[i]))
            i++;
        if (i == n)
            return true;
    }
    return n == 0;
}

/* the first wrapped row at or after from (wrapping around) of a source
 * line holding the search text; -1 if none */
static int find_from(int from, int w)
{
    static help_row rows[MAX_ROWS];
    int n = layout(w, rows, MAX_ROWS);
    for (int k = 0; k < n; k++) {
        int r = (from + k) % n;
        char line[256];
        source_line(rows[r].src, line, sizeof line);
        if (contains(line, search.text) && (r == 0 || rows[r - 1].src != rows[r].src))
            return r;
    }
    return -1;
}

void tui_box(const tui *t, int y0, int x0, int h, int w)
{
    /* UTF-8 lines, not the alternate character set, which not every
     * terminal and multiplexer draws (tmux showed "lqqk") */
    const char *hz = t->utf8 ? "\xe2\x94\x80" : "-", *vt = t->utf8 ? "\xe2\x94\x82" : "|";
    const char *corner[4] = {"+", "+", "+", "+"};
    if (t->utf8) {
        corner[0] = "\xe2\x94\x8c";
        corner[1] = "\xe2\x94\x90";
        corner[2] = "\xe2\x94\x94";
        corner[3] = "\xe2\x94\x98";
    }
    for (int x = x0 + 1; x < x0 + w - 1; x++) {
        mvaddstr(y0, x, hz);
        mvaddstr(y0 + h - 1, x, hz);
    }
    for (int y = y0 + 1; y < y0 + h - 1; y++) {
        mvaddstr(y, x0, vt);
        mvaddstr(y, x0 + w - 1, vt);
    }
    mvaddstr(y0, x0, corner[0]);
    mvaddstr(y0, x0 + w - 1, corner[1]);
    mvaddstr(y0 + h - 1, x0, corner[2]);
    mvaddstr(y0 + h - 1, x0 + w - 1, corner[3]);
}

static int last_rows = 24, last_cols = 80;

void tui_help_draw(tui *t, int rows, int cols)
{
    last_rows = rows;
    last_cols = cols;
    int y0, x0, h, w;
    geometry(rows, cols, &y0, &x0, &h, &w);
    if (w < 10 || h < 4)
        return;
    static help_row lines[MAX_ROWS];
    int n = layout(w - 4, lines, MAX_ROWS), page = page_rows(h);
    clamp_scroll(t, n, page);
    for (int y = y0; y < y0 + h; y++)
        mvhline(y, x0, ' ', w);
    attron(A_BOLD);
    tui_box(t, y0, x0, h, w);
    mvaddnstr(y0, x0 + 2, " tribodyn explorer: keys ", w - 4);
    attroff(A_BOLD);
    for (int i = 0; i < page && t->help_scroll + i < n; i++) {
        const help_row *r = &lines[t->help_scroll + i];
        char line[256];
        source_line(r->src, line, sizeof line);
        bool hit = search.text[0] && !search.typing && contains(line, search.text);
        if (hit)
            attron(A_BOLD);
        mvaddnstr(y0 + 1 + i, x0 + 2 + r->indent, line + r->start, r->len);
        if (hit)
            attroff(A_BOLD);
    }
    char foot[160];
    if (search.typing)
        snprintf(foot, sizeof foot, "find: %s", search.text);
    else if (search.not_found)
        snprintf(foot, sizeof foot, "'%s' not found; Esc closes", search.text);
    else if (n > page)
        snprintf(foot, sizeof foot, "%d-%d of %d  PgUp PgDn Space g G, / finds, n next, Esc closes",
                 t->help_scroll + 1, t->help_scroll + page < n ? t->help_scroll + page : n, n);
    else
        snprintf(foot, sizeof foot, "/ finds, Esc or ? closes");
    int fs[2], fl[2];
    if (tui_wrap(foot, w - 4, fs, fl, 1) == 1)
        mvaddnstr(y0 + h - 2, x0 + 2, foot + fs[0], fl[0]);
}

bool tui_help_key(tui *t, int key)
{
    int y0, x0, h, w;
    geometry(last_rows, last_cols, &y0, &x0, &h, &w);
    static help_row lines[MAX_ROWS];
    int n = layout(w - 4 > 1 ? w - 4 : 1, lines, MAX_ROWS), page = page_rows(h);
    if (search.typing) {
        if (key == 27) {
            search.typing = false;
            search.text[0] = '\0';
            search.len = 0;
        } else if (key == '\n' || key == KEY_ENTER) {
            search.typing = false;
            int r = find_from(t->help_scroll, w - 4);
            search.not_found = r < 0;
            if (r >= 0)
                t->help_scroll = r;
        } else if (key == KEY_BACKSPACE || key == 127 || key == 8) {
            if (search.len > 0)
                search.text[--search.len] = '\0';
        } else if (key >= 32 && key < 127 && search.len < (int)sizeof search.text - 1) {
            search.text[search.len++] = (char)key;
            search.text[search.len] = '\0';
        }
        return true;
    }
    search.not_found = false;
    switch (key) {
    case 27:
    case '?':
    case 'q':
    case KEY_F(1):
        t->help = false;
        search.text[0] = '\0';
        search.len = 0;
        break;
    case KEY_DOWN:
    case 'j': t->help_scroll++; break;
    case KEY_UP:
    case 'k': t->help_scroll--; break;
    case KEY_NPAGE:
    case ' ': t->help_scroll += page; break;
    case KEY_PPAGE:
    case 'b': t->help_scroll -= page; break;
    case 'g':
    case KEY_HOME: t->help_scroll = 0; break;
    case 'G':
    case KEY_END: t->help_scroll = n; break;
    case '/':
        search.typing = true;
        search.text[0] = '\0';
        search.len = 0;
        break;
    case 'n':
        if (search.text[0]) {
            int r = find_from(t->help_scroll + 1, w - 4);
            search.not_found = r < 0;
            if (r >= 0)
                t->help_scroll = r;
        }
        break;
    default: break;
    }
    clamp_scroll(t, n, page);
    return true;
}
