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

/* Breaks text into lines of at most cols columns at spaces (a word wider
 * than a line is cut): each line's start and length, at most max lines;
 * returns the lines. */
int tui_wrap(const char *text, int cols, int start[], int len[], int max);

/* The classroom modes of the plot views (tui_views.c): x, v and a in
 * physical units (DTE in um, um/s, um/s^2) instead of dimensionless; the
 * histories as the model on screen minus the conventional model. */
bool tui_units_physical(void);
void tui_units_toggle(void);
bool tui_difference_on(void);
void tui_difference_toggle(void);
/* The keys of those modes (tui_classroom.c). */
void tui_key_difference(tui *t);
void tui_key_units(tui *t);

#endif
