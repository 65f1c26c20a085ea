/* Snapshots: up to TUI_SNAPSHOTS runs kept under a name (the model and
 * the edits that made it), listed in a box (C), and any two of them drawn
 * together in the history, phase and Poincare views in place of the run
 * on screen and its overlay. */
#include <ncurses.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tui_layout.h"

typedef struct {
    char name[96];
    td_record rec;           /* t, x, v, a and the Poincare points only */
    td_steady steady;
} snapshot;

/* one explorer per process */
static snapshot snaps[TUI_SNAPSHOTS];
static int nsnaps, next_number = 1;
static int shown[2] = {-1, -1}; /* the pair drawn (indices), -1: none */
static bool list_open;

/* a run longer than this (samples) is not kept: a copy of it would take
 * hundreds of megabytes */
#define SNAPSHOT_MAX_SAMPLES 2000000

static void snapshot_free(snapshot *s)
{
    free(s->rec.t);
    free(s->rec.x);
    free(s->rec.v);
    free(s->rec.a);
    free(s->rec.px);
    free(s->rec.pv);
    memset(s, 0, sizeof *s);
}

static double *copy_of(const double *a, int n)
{
    double *b = n > 0 && a ? malloc((size_t)n * sizeof *b) : NULL;
    if (b)
        memcpy(b, a, (size_t)n * sizeof *b);
    return b;
}

/* "#3 enhanced, torque_pinion_nm=300": the edits against the preset */
static void snapshot_name(const tui *t, int number, char *buf, size_t size)
{
    char model[64];
    tui_model_label(&t->cur.params, model, sizeof model);
    int used = snprintf(buf, size, "#%d %s", number, model);
    int edits = 0;
    for (int i = 0; i < tui_param_count() && used < (int)size; i++) {
        const td_param_key *k = tui_param_key(i);
        /* the film switches are in the model's name already */
        if (td_param_get(&t->cur.params, k) == td_param_get(&t->saved, k) || strcmp(k->key, "film_stiffness") == 0 ||
            strcmp(k->key, "normal_damping") == 0 || strcmp(k->key, "tangential_damping") == 0)
            continue;
        if (++edits > 2) {
            snprintf(buf + used, size - (size_t)used, ", ...");
            break;
        }
        char value[64];
        td_param_format(&t->cur.params, k, value, sizeof value);
        used += snprintf(buf + used, size - (size_t)used, ", %s=%s", k->key, value);
    }
}

void tui_snapshot_keep(tui *t)
{
    if (!t->have_cur) {
        tui_set_message(t, true, "snapshot: no run on screen to keep yet (F5 runs)");
        return;
    }
    const td_record *r = &t->cur.run.rec;
    if (r->samples < 2) {
        tui_set_message(t, true, "snapshot: the run has no sampled history to keep (solver.samples_per_period is 0)");
        return;
    }
    if (r->samples > SNAPSHOT_MAX_SAMPLES) {
        tui_set_message(t, true, "snapshot: a run of %d samples is too long to keep; keep runs of up to %d samples "
                                 "(solver.periods x solver.samples_per_period)",
                        r->samples, SNAPSHOT_MAX_SAMPLES);
        return;
    }
    snapshot s = {0};
    s.rec.samples = r->samples;
    s.rec.poincare = r->poincare;
    s.rec.period_T = r->period_T;
    s.rec.t = copy_of(r->t, r->samples);
    s.rec.x = copy_of(r->x, r->samples);
    s.rec.v = copy_of(r->v, r->samples);
    s.rec.a = copy_of(r->a, r->samples);
    s.rec.px = copy_of(r->px, r->poincare);
    s.rec.pv = copy_of(r->pv, r->poincare);
    s.steady = t->cur.run.steady;
    if (!s.rec.t || !s.rec.x || !s.rec.v || !s.rec.a || !s.rec.px || !s.rec.pv) {
        snapshot_free(&s);
        tui_set_message(t, true, "snapshot: out of memory; nothing kept");
        return;
    }
    snapshot_name(t, next_number++, s.name, sizeof s.name);
    char dropped[96] = "";
    if (nsnaps == TUI_SNAPSHOTS) {
        /* full: the oldest goes, and the pair shown follows the shift */
        snprintf(dropped, sizeof dropped, "%s", snaps[0].name);
        snapshot_free(&snaps[0]);
        memmove(&snaps[0], &snaps[1], (TUI_SNAPSHOTS - 1) * sizeof snaps[0]);
        nsnaps--;
        for (int k = 0; k < 2; k++)
            shown[k] = shown[k] > 0 ? shown[k] - 1 : -1;
        if (shown[0] < 0 || shown[1] < 0)
            shown[0] = shown[1] = -1;
    }
    snaps[nsnaps++] = s;
    if (dropped[0])
        tui_set_message(t, false, "kept snapshot %s (%d kept; the oldest, %.40s, dropped); C lists them", s.name,
                        nsnaps, dropped);
    else
        tui_set_message(t, false, "kept snapshot %s (%d of %d); C lists them and overlays two", s.name, nsnaps,
                        TUI_SNAPSHOTS);
}

void tui_snapshot_list(tui *t)
{
    if (nsnaps == 0) {
        tui_set_message(t, false, "no snapshots yet: c keeps the run on screen as one");
        return;
    }
    list_open = true;
}

bool tui_snapshot_list_open(void) { return list_open; }

int tui_snapshot_pair(const td_record *rec[2], const char *name[2])
{
    if (shown[0] < 0 || shown[1] < 0)
        return 0;
    for (int k = 0; k < 2; k++) {
        rec[k] = &snaps[shown[k]].rec;
        name[k] = snaps[shown[k]].name;
    }
    return 2;
}

bool tui_snapshot_key(tui *t, int key)
{
    static int picking = -1; /* the first of a pair being chosen */
    if (key >= '1' && key < '1' + nsnaps) {
        int i = key - '1';
        if (picking < 0) {
            picking = i;
            tui_set_message(t, false, "snapshot %s chosen; another number overlays the two", snaps[i].name);
        } else if (picking != i) {
            shown[0] = picking;
            shown[1] = i;
            picking = -1;
            list_open = false;
            tui_set_message(t, false, "overlay of snapshots %.40s and %.40s (C, Backspace: back to the run)",
                            snaps[shown[0]].name, snaps[shown[1]].name);
        }
        return true;
    }
    if (key == KEY_BACKSPACE || key == 127 || key == 8) {
        shown[0] = shown[1] = -1;
        picking = -1;
        list_open = false;
        tui_set_message(t, false, "snapshots off: the run on screen and its overlay");
        return true;
    }
    if (key == 27 || key == 'q' || key == 'C') {
        picking = -1;
        list_open = false;
    }
    return true;
}

void tui_snapshot_draw(tui *t, int rows, int cols)
{
    int w = cols - 4 < 76 ? cols - 4 : 76, h = nsnaps + 5;
    if (h > rows - 2)
        h = rows - 2;
    if (w < 20 || h < 5)
        return;
    int y0 = (rows - h) / 2, x0 = (cols - w) / 2;
    for (int y = y0; y < y0 + h; y++)
        mvhline(y, x0, ' ', w);
    attron(A_BOLD);
    tui_box(t, y0, x0, h, w);
    mvaddnstr(y0, x0 + 2, " snapshots ", w - 4);
    attroff(A_BOLD);
    for (int i = 0; i < nsnaps && i < h - 4; i++) {
        char line[256];
        const td_steady *s = &snaps[i].steady;
        char period[24];
        if (s->period > 0)
            snprintf(period, sizeof period, "period-%d", s->period);
        else
            snprintf(period, sizeof period, "no period");
        bool on = i == shown[0] || i == shown[1];
        snprintf(line, sizeof line, "%d %s %.90s  %.20s p-p %.4g", i + 1, on ? "*" : " ", snaps[i].name, period, s->pp_x);
        mvaddnstr(y0 + 1 + i, x0 + 2, line, w - 4);
    }
    mvaddnstr(y0 + h - 2, x0 + 2, "two numbers overlay them; Backspace: the run; Esc closes", w - 4);
}
