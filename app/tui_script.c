/* The explorer's scripted input, for tests and benchmarks (tribodyn tui
 * --script FILE): keys, typed text, waits for the worker, screen dumps,
 * resizes and frame timings, one line each. */
#include <ncurses.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <wchar.h>

#include "td_atomic.h"
#include "tui.h"

static int key_by_name(const char *name)
{
    static const struct {
        const char *name;
        int key;
    } names[] = {{"Enter", '\n'},       {"Esc", 27},           {"Tab", '\t'},           {"Up", KEY_UP},
                 {"Down", KEY_DOWN},    {"Left", KEY_LEFT},    {"Right", KEY_RIGHT},    {"PgUp", KEY_PPAGE},
                 {"PgDn", KEY_NPAGE},   {"Backspace", 127},    {"Ctrl-L", 12},          {"Ctrl-U", 21},
                 {"Space", ' '}};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
        if (strcmp(name, names[i].name) == 0)
            return names[i].key;
    if (name[0] == 'F' && name[1] >= '1' && name[1] <= '9')
        return KEY_F(atoi(name + 1)); /* NOLINT(cert-err34-c): starts with a digit; F1-F63 */
    if (name[0] && !name[1])
        return (unsigned char)name[0];
    return -1;
}

static void dump_screen(const char *path)
{
    td_atomic_file af;
    if (td_atomic_open(&af, path, NULL) != TD_OK)
        return;
    FILE *f = af.f;
    int rows, cols;
    getmaxyx(stdscr, rows, cols);
    for (int y = 0; y < rows; y++) {
        char line[2048];
        int n = 0;
        for (int x = 0; x < cols && n < (int)sizeof line - 8; x++) {
            cchar_t cc;
            wchar_t wc[CCHARW_MAX + 1];
            attr_t a;
            short pair;
            if (mvin_wch(y, x, &cc) == ERR || getcchar(&cc, wc, &a, &pair, NULL) == ERR || !wc[0]) {
                line[n++] = ' ';
                continue;
            }
            if ((a & A_ALTCHARSET) && wc[0] < 128) {
                /* line drawing as the terminal's ACS letters (lqqk, x): the frame as ASCII */
                char c = (char)wc[0];
                if (strchr("lkmjtunwv", c))
                    c = '+';
                else if (c == 'q')
                    c = '-';
                else if (c == 'x')
                    c = '|';
                line[n++] = c;
                continue;
            }
            char mb[16];
            int len = (int)wcrtomb(mb, wc[0], &(mbstate_t){0});
            if (len <= 0) {
                line[n++] = '?';
                continue;
            }
            memcpy(line + n, mb, (size_t)len);
            n += len;
        }
        while (n > 0 && line[n - 1] == ' ')
            n--;
        /* cppcheck-suppress uninitvar ; the first n characters were written */
        fprintf(f, "%.*s\n", n, line);
    }
    td_atomic_commit(&af, NULL);
}

/* One script command; returns true while the script goes on. The loop
 * calls it only when the worker is idle if the last command was "wait". */
bool tui_script_step(tui *t)
{
    char line[1024];
    while (fgets(line, sizeof line, t->script)) {
        line[strcspn(line, "\r\n")] = '\0';
        if (!line[0] || line[0] == '#')
            continue;
        char *arg = strchr(line, ' ');
        if (arg)
            *arg++ = '\0';
        if (strcmp(line, "key") == 0 && arg) {
            int k = key_by_name(arg);
            if (k >= 0)
                tui_input(t, k);
            return true;
        }
        if (strcmp(line, "type") == 0 && arg) {
            for (const char *c = arg; *c; c++)
                tui_input(t, (unsigned char)*c);
            return true;
        }
        if (strcmp(line, "wait") == 0) {
            t->script_waiting = true;
            return true;
        }
        if (strcmp(line, "dump") == 0 && arg) {
            tui_draw(t);
            dump_screen(arg);
            return true;
        }
        if (strcmp(line, "resize") == 0 && arg) {
            int c, r;
            /* NOLINTNEXTLINE(cert-err34-c): a test script's size; resizeterm refuses nonsense */
            if (sscanf(arg, "%dx%d", &c, &r) == 2)
                resizeterm(r, c);
            t->dirty_screen = true;
            return true;
        }
        if (strcmp(line, "timing") == 0 && arg) {
            FILE *f = fopen(arg, "a");
            if (f) {
                fprintf(f, "first_result_frame_ms=%.3f key_to_frame_ms=%.3f frame_ms=%.3f\n",
                        t->first_result_ms, t->key_to_frame_ms, t->last_frame_ms);
                fclose(f);
            }
            return true;
        }
        return true; /* unknown commands are skipped */
    }
    return false;
}

