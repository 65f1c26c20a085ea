/* The explorer's layout parts that live in files of their own: the help
 * screen, and the shared helpers of the screen's text. */
#ifndef TD_TUI_LAYOUT_H
#define TD_TUI_LAYOUT_H

#include "tui.h"

/* The help over the whole terminal, paged and searchable. */
void tui_help_draw(tui *t, int rows, int cols);
/* A key while the help is open; true when the help used it (every key
 * does: the help is modal). */
bool tui_help_key(tui *t, int key);

/* ---- the decimated copies of long records (tui_decimated.c) ---- */

/* Points to draw. */
typedef struct {
    const double *x, *y;
    int n;
} tui_points;

/* What to draw of (t, y)[first, first + count) in a plot of `bins` columns
 * of resolution: the trace itself when short, else its lowest and highest
 * sample per column, kept until the trace, window or width changes. */
tui_points tui_decimated_history(const double *t, const double *y, int first, int count, int bins);
/* The same of the phase path (x, v) on a lattice `grid` cells across, its
 * repeats dropped (period: the samples of a turn, 0 unknown); from `whole`
 * (the whole run's path, or NULL) when it is fine enough. */
tui_points tui_decimated_path(const double *x, const double *y, int first, int count, int grid, int period,
                              const tui_phase_path *whole);
/* Equal samples, NaN as NaN (a run's NaN stays where it is). */
bool tui_same_samples(const double *a, const double *b, int n);

/* A box's frame of h rows and w columns at (y0, x0). */
void tui_box(const tui *t, int y0, int x0, int h, int w);

/* Breaks text into lines of at most cols columns at spaces (a word wider
 * than a line is cut): each line's start and length, at most max lines;
 * returns the lines. */
int tui_wrap(const char *text, int cols, int start[], int len[], int max);

/* The classroom modes of the plot views (tui_views.c): x, v and a in
 * physical units (DTE in um, um/s, um/s^2) instead of dimensionless; the
 * histories as the model on screen minus the conventional model. */
bool tui_units_physical(const tui *t);
/* The factor from the dimensionless x (0), v (1) or a (2) to micrometres,
 * per second, per second squared in physical units (x = DTE / b, t =
 * omega_n t_bar); 1 in dimensionless ones. */
double tui_unit_factor(const tui *t, int which);
void tui_units_toggle(void);
bool tui_difference_on(void);
void tui_difference_toggle(void);
/* The keys of those modes (tui_classroom.c). */
void tui_key_difference(tui *t);
void tui_key_units(tui *t);

/* Snapshots (tui_snapshot.c): c keeps the run on screen, C lists them in
 * a box, where two numbers choose a pair to draw in views 1-5 instead of
 * the run and its overlay (Backspace: back to the run). */
#define TUI_SNAPSHOTS 8
void tui_snapshot_keep(tui *t);
void tui_snapshot_list(tui *t);
bool tui_snapshot_list_open(void);
bool tui_snapshot_key(tui *t, int key);
void tui_snapshot_draw(tui *t, int rows, int cols);
/* The pair to draw: 2 and their records and names, or 0. */
int tui_snapshot_pair(const td_record *rec[2], const char *name[2]);

/* What the last frame drew where (tui_draw.c), for the mouse: the view of
 * the tab at column x (-1: none), the parameter on row y of the pane (-1),
 * and whether (y, x) is in the plot. */
int tui_layout_tab_at(int x);
int tui_layout_param_at(int y, int x);
bool tui_layout_in_plot(int y, int x);

/* The mouse (tui_mouse.c): clicks on a tab or a parameter, the wheel zooms
 * the time axis; off with TRIBODYN_MOUSE=off. Setup is called by every
 * frame and acts once. */
void tui_mouse_setup(const tui *t);
void tui_mouse_event(tui *t);

#endif
