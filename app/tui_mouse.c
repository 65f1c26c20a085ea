/* The mouse, where the terminal reports it: a click on a tab shows that
 * view, a click on a parameter selects it (a second click on it edits it,
 * as Enter does), and the wheel over the plot zooms the time axis. Every
 * action goes through the key table, so the mouse does nothing a key does
 * not. TRIBODYN_MOUSE=off or the preset's [output] mouse = off leave the
 * mouse to the terminal (to select text). */
#include <ncurses.h>
#include <stdlib.h>
#include <string.h>

#include "tui_layout.h"

void tui_mouse_setup(const tui *t)
{
    /* -1: not set yet; the preset's key can change with l, the variable cannot */
    static int taken = -1;
    const char *env = getenv("TRIBODYN_MOUSE");
    bool off = env && (strcmp(env, "off") == 0 || strcmp(env, "0") == 0 || strcmp(env, "no") == 0);
    int want = !off && t->params.output_mouse;
    if (want == taken)
        return;
    taken = want;
    mousemask(want ? BUTTON1_PRESSED | BUTTON4_PRESSED | BUTTON5_PRESSED : 0, NULL);
    mouseinterval(0); /* presses at once, no waiting to tell a click from a drag */
}

void tui_mouse_event(tui *t)
{
    MEVENT ev;
    if (getmouse(&ev) != OK)
        return;
    if (ev.bstate & BUTTON1_PRESSED) {
        if (ev.y == 1) {
            int v = tui_layout_tab_at(ev.x);
            if (v >= 0)
                tui_handle_key(t, (unsigned char)tui_view_get((tui_view)v)->key[0]);
            return;
        }
        int p = tui_layout_param_at(ev.y, ev.x);
        if (p >= 0) {
            if (p == t->cursor) {
                tui_handle_key(t, '\n');
                return;
            }
            /* by the cursor keys, so that the message shows the key's help and range */
            int steps = p - t->cursor;
            int key = steps > 0 ? KEY_DOWN : KEY_UP;
            for (int i = 0; i < abs(steps); i++)
                tui_handle_key(t, key);
        }
        return;
    }
    if (tui_layout_in_plot(ev.y, ev.x)) {
        if (ev.bstate & BUTTON4_PRESSED)
            tui_handle_key(t, '+');
#ifdef BUTTON5_PRESSED
        else if (ev.bstate & BUTTON5_PRESSED)
            tui_handle_key(t, '-');
#endif
    }
}
