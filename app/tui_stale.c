/* Whether the result on screen belongs to the parameters on screen: a run
 * that failed or was cancelled keeps the previous result, and an edit is on
 * screen before its run is done. The status bar and the plot say so until
 * a run of the parameters on screen succeeds. */
#include <ncurses.h>
#include <stdio.h>
#include <string.h>

#include "tui.h"

bool tui_stale(const tui *t)
{
    return t->have_cur && !tui_same_params(&t->cur.params, &t->params);
}

const char *tui_stale_reason(const tui *t, char *buf, size_t size)
{
    if (!tui_stale(t))
        return NULL;
    size_t n;
    const td_param_key *k = td_param_keys(&n);
    const td_param_key *first = NULL;
    int differ = 0;
    for (size_t i = 0; i < n; i++)
        if (td_param_get(&t->cur.params, &k[i]) != td_param_get(&t->params, &k[i])) {
            if (!first)
                first = &k[i];
            differ++;
        }
    char was[64] = "", now[64] = "", more[32] = "";
    if (first) {
        td_param_format(&t->cur.params, first, was, sizeof was);
        td_param_format(&t->params, first, now, sizeof now);
    }
    if (differ > 1)
        snprintf(more, sizeof more, "; %d more differ", differ - 1);
    /* what became of the run asked for: the reader must know whether to
     * wait, or to press r */
    const char *why = t->worker.running && t->worker.kind == JOB_RUN ? "computing it"
                      : t->last_run_end == RUN_END_FAILED        ? "its run failed (r retries)"
                      : t->last_run_end == RUN_END_CANCELLED     ? "its run was cancelled (r runs it)"
                                                                 : "not run yet (r runs it)";
    char unit[40] = "";
    if (first && first->unit[0])
        snprintf(unit, sizeof unit, " %s", first->unit);
    snprintf(buf, size, "stale: plot of %s %s%s, on screen %s%s; %s", first ? first->key : "another model", was,
             unit, now, more, why);
    return buf;
}

int tui_stale_draw(tui *t, int y, int x, int width)
{
    char text[600];
    /* a toggle's run takes 15-90 ms: a line that came and went with each
     * would make the plot jump; the status bar says "running" meanwhile */
    if (t->worker.running && t->worker.kind == JOB_RUN && td_now_ms() - t->worker.started_ms < 400.0)
        return 0;
    if (width < 8 || !tui_stale_reason(t, text, sizeof text))
        return 0;
    /* two lines at most, broken at a space: the values must not be cut */
    int len = (int)strlen(text), rows = 1, cut = len;
    if (len > width) {
        cut = width;
        while (cut > 0 && text[cut] != ' ')
            cut--;
        if (cut == 0)
            cut = width;
        rows = 2;
    }
    attr_t a = A_BOLD | (t->colors ? COLOR_PAIR(9) : A_REVERSE);
    attron(a);
    mvaddnstr(y, x, text, cut < width ? cut : width);
    if (rows == 2) {
        const char *rest = text + cut + (text[cut] == ' ');
        mvaddnstr(y + 1, x, rest, width);
    }
    attroff(a);
    return rows;
}
