/* The figure set: the paper's figures (6-13) and more, drawn from a
 * td_study. Each figure has a file name that says what it shows, a one-line
 * caption, and its data written beside it as CSV. */
#ifndef TD_FIGURES_H
#define TD_FIGURES_H

#include <stdatomic.h>
#include <stddef.h>

#include "td_plot.h"
#include "td_study.h"
#include "td_surface.h"

typedef struct {
    const char *name;     /* file name without extension */
    const char *caption;  /* what it shows, and the paper's figure it matches */
    bool analysis;        /* beyond the paper: needs the study's analysis part (sweep, spectrum, basin) */
    bool compare;         /* needs the study's compare part instead (the enhanced sweep against the conventional) */
    bool map;             /* needs the study's map part instead (omega_e x f_m, td_study_parts.map) */
    bool single;          /* one panel of a composite: drawn when asked for by name (--only),
                           * not in the default set */
} td_figure_entry;

int td_figures_count(void);
const td_figure_entry *td_figures_entry(int i);

/* Index of the figure called name, -1 if none. */
int td_figures_find(const char *name);

/* How the set is drawn. */
typedef struct {
    td_format fmt;          /* AUTO: PNG */
    double dpi;             /* PNG resolution, also written into the file; 0: 150 */
    bool titles;            /* figure and panel titles drawn (journal style leaves them to the
                             * caption: off); the panel letters and tags are drawn either way */
    const char *provenance; /* lines for the CSV header block: the preset and its overrides; NULL: none */
} td_figure_options;

/* Writes figure i for study s to dir/<name>.<ext> (and .csv), atomically;
 * the path written goes to path. */
td_status td_figures_write(const td_study *s, int i, const char *dir, const td_figure_options *opt, char *path,
                           size_t path_size, td_error *err);

/* For tests: builds figure i as td_figures_write would draw it (style
 * applied, nothing written) and hands it to check, whose status it returns.
 * A 3-D figure is not a td_figure: TD_ERR_INVALID. */
td_status td_figures_inspect(const td_study *s, int i, const td_figure_options *opt,
                             td_status (*check)(const td_figure *f, const char *name, void *closure), void *closure,
                             td_error *err);

/* Writes the figures with want[i] set (when want is NULL: all but the
 * single panels) on up to
 * `threads` threads (0: one per core, at most 2); done[i] receives each
 * one's path, time and outcome (it has td_figures_count() entries). Stops
 * handing out figures after the first failure or when *cancel is set
 * (may be NULL). Returns the first failure, by figure order. */
typedef struct {
    bool written;
    char path[4200];
    double ms;
    td_status status;
    td_error err;
} td_figure_done;

td_status td_figures_write_set(const td_study *s, const bool *want, const char *dir, const td_figure_options *opt,
                               int threads, const atomic_int *cancel, td_figure_done *done, td_error *err);

/* Figures of data the caller holds (the explorer's current run and its
 * sweep), drawn like the set's spectrum and sweep figures, their titles
 * naming `model` and their CSV columns `tag` (amplitude_enhanced):
 * - the spectrum of one model's steady DTE (orders up to 8) to
 *   dir/spectrum-<tag>.<ext>, with another spectrum as markers on its stem
 *   tops when cmp is not NULL (dir/spectrum-<tag>-vs-<cmp_tag>.<ext>);
 * - a sweep over omega_e, its Poincare points and first-harmonic amplitude
 *   up and down, to dir/sweep-omega-e-<tag>.<ext>, operating_omega_e
 *   marked as the operating point where the sweep reaches it (NaN: none).
 * Tags are letters, digits and '-'. Written atomically, the CSV beside. */
td_status td_figures_write_spectrum(const td_spectrum *sp, const char *model, const char *tag, const td_spectrum *cmp,
                                    const char *cmp_label, const char *cmp_tag, const char *dir, td_format fmt,
                                    double dpi, char *path, size_t path_size, td_error *err);
td_status td_figures_write_sweep(const td_sweep_result *r, const char *model, const char *tag,
                                 double operating_omega_e, const char *dir, td_format fmt, double dpi, char *path,
                                 size_t path_size, td_error *err);

/* A 2-D map (td_map_run) as a figure, to dir/map-<tag>.<ext>: (a) the
 * impact regime of each cell in discrete colours with a legend, (b) the
 * first-harmonic amplitude of x in a sequential colour map with a colour
 * bar; the speed-up branch (or the only one), the cells where the up and
 * down branches differ (td_map_hysteresis) hatched, the paper's Table 1
 * operating point marked where it lies inside the map. The CSV beside it
 * holds the cells: ix, iy, x, y, period, regime, amplitude of each
 * branch, hysteresis, hatched (1 where the figure hatched the cell). */
td_status td_figures_write_map(const td_map_result *m, const char *tag, const char *dir, td_format fmt, double dpi,
                               char *path, size_t path_size, td_error *err);

/* The pressure (GPa) or the film (um) of a film table as a surface over
 * (x um, s mm): each position over its own window |x| <= 1.5 b_H (a grid
 * curved in x, td_surface.xg), 361 columns; the two sides of D and B a
 * hair apart so that the jumps show as cliffs. The arrays live in f and go
 * with td_film_surface_free. */
typedef struct {
    td_surface s;
    double *mem;
} td_film_surface;

td_status td_film_surface_make(const td_film_table *t, bool pressure, td_film_surface *f, td_error *err);
void td_film_surface_free(td_film_surface *f);

#endif
