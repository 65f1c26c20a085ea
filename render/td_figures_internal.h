/* What the figure builders share (td_figures.c: the paper's figures, the
 * table and the writers; td_figures_beyond.c: the sweeps, the spectrum,
 * the basins): the builder a figure is filled into and its helpers.
 * Private to render/. */
#ifndef TD_FIGURES_INTERNAL_H
#define TD_FIGURES_INTERNAL_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "td_figures.h"

/* ---- scratch arrays: a figure's converted data lives until it is saved ---- */

#define MAX_SCRATCH 64

typedef struct {
    double *block[MAX_SCRATCH];
    int used;
    bool failed;
} scratch;

static inline double *scratch_alloc(scratch *sc, int n)
{
    if (sc->used == MAX_SCRATCH || n < 1) {
        sc->failed = true;
        return NULL;
    }
    double *b = malloc((size_t)n * sizeof *b);
    if (!b)
        sc->failed = true;
    else
        sc->block[sc->used++] = b;
    return b;
}

static inline void scratch_free(scratch *sc)
{
    for (int i = 0; i < sc->used; i++)
        free(sc->block[i]);
    sc->used = 0;
}

/* What a figure builder fills in: up to BUILDER_PANELS panels of up to
 * BUILDER_SERIES series. */
#define BUILDER_PANELS 12
#define BUILDER_SERIES 8

typedef struct {
    td_figure fig;
    td_panel panel[BUILDER_PANELS];
    td_series series[BUILDER_PANELS][BUILDER_SERIES];
    scratch sc;
    const td_study *s;
    /* a 3-D figure instead */
    bool is_surface;
    td_surface surf;
    td_film_surface fsurf;
    cairo_surface_t *image; /* a map drawn in a panel (destroyed after saving) */
    bool basin_csv;          /* the data beside it is the basin grid, not the plotted series */
    /* a 2-D map (fig_map): the map, its marked point (NaN: none) and
     * label, the cells hatched (nx * ny, from scratch); the data beside it
     * is the map's cells */
    const td_map_result *map;
    double mark_x, mark_y;
    const char *mark_label;
    unsigned char *hatched;
    cairo_surface_t *image2;      /* the map's second panel (destroyed after saving) */
    char hatch_label[96];
    char axis_label[2][200];     /* the map's axes as markup */
    /* the sweep and the spectrum drawn: the study's, or the caller's
     * (td_figures_write_spectrum, td_figures_write_sweep), whose model the
     * titles and the CSV columns then name */
    const td_sweep_result *sweep;
    double operating_omega_e;     /* a caller's sweep's operating point (NaN: none) */
    const td_spectrum *spectrum, *spectrum_cmp;
    const char *model, *tag;     /* NULL: the set's (conventional) titles and columns */
    const char *cmp_label, *cmp_tag;
    char title[BUILDER_PANELS][256];
    char column[BUILDER_PANELS][BUILDER_SERIES][96];
    char x_column[BUILDER_PANELS][BUILDER_SERIES][96];
    td_figure_options opt;        /* the set's options (the explorer's figures: titles on) */
    const char *name, *caption;   /* the figure's file name and caption, for the CSV header */
    char csv_comment[2048];
} builder;

/* "x_up" for the set, "x_up_enhanced" for a caller's data of the enhanced model */
static inline const char *column_of(builder *b, int panel, int series, const char *quantity, const char *tag)
{
    if (!tag)
        return quantity;
    snprintf(b->column[panel][series], sizeof b->column[panel][series], "%s_%s", quantity, tag);
    return b->column[panel][series];
}

/* "x_orbit_enhanced": the name of a series' own x column */
static inline const char *x_column_of(builder *b, int panel, int series, const char *quantity, const char *tag)
{
    snprintf(b->x_column[panel][series], sizeof b->x_column[panel][series], "%s_%s", quantity, tag);
    return b->x_column[panel][series];
}

/* A figure with more panels or series than the builder holds is a bug of
 * its builder: it fails (as out of memory) instead of writing past the arrays. */
static inline td_panel *add_panel(builder *b, const char *title, const char *xlabel, const char *ylabel)
{
    if (b->fig.npanels == BUILDER_PANELS) {
        b->sc.failed = true;
        b->fig.npanels--;
    }
    int k = b->fig.npanels++;
    td_panel *p = &b->panel[k];
    memset(p, 0, sizeof *p);
    p->title = title;
    p->x = (td_axis){NAN, NAN, false, xlabel, NULL};
    p->y = (td_axis){NAN, NAN, false, ylabel, NULL};
    p->y2 = (td_axis){NAN, NAN, false, NULL, NULL};
    p->series = b->series[k];
    p->legend = true;
    b->fig.panels = b->panel;
    return p;
}

static inline td_series *add_series(td_panel *p, const char *label, const char *column, const double *x,
                                    const double *y, int n, td_series_kind kind)
{
    if (p->nseries == BUILDER_SERIES)
        p->nseries--; /* overwritten: the figure is wrong, and the test of every figure's series count says so */
    td_series *s = &p->series[p->nseries++];
    memset(s, 0, sizeof *s);
    s->label = label;
    s->column = column;
    s->x = x;
    s->y = y;
    s->n = n;
    s->kind = kind;
    s->color = -1;
    return s;
}

/* the study's models, in the order of td_study */
enum { CONVENTIONAL = 0, STIFFNESS = 1, NORMAL = 2, TANGENTIAL = 3, ENHANCED = 4 };

static const char *const model_label[] = {"conventional", "film stiffness", "film normal damping",
                                          "film tangential damping", "enhanced (all three)"};

/* the film table the film models share */
static inline const td_model *film_model(const td_study *s)
{
    return &s->model[ENHANCED];
}

/* td_figures_response.c: Fig. 6 and Figs 10-13 */
td_status fig_conventional_x(builder *b);
td_status fig_conventional_v(builder *b);
td_status fig_conventional_a(builder *b);
td_status fig_conventional_phase(builder *b);
td_status fig_conventional_poincare(builder *b);
td_status fig_stiffness_histories(builder *b);
td_status fig_stiffness_phase(builder *b);
td_status fig_stiffness_poincare(builder *b);
td_status fig_normal_histories(builder *b);
td_status fig_normal_phase(builder *b);
td_status fig_normal_poincare(builder *b);
td_status fig_tangential_histories(builder *b);
td_status fig_tangential_phase(builder *b);
td_status fig_tangential_poincare(builder *b);
td_status fig_enhanced_histories(builder *b);
td_status fig_enhanced_phase(builder *b);
td_status fig_enhanced_poincare(builder *b);
td_status fig_conventional_response(builder *b);
td_status fig_stiffness_composite(builder *b);
td_status fig_normal_composite(builder *b);
td_status fig_tangential_composite(builder *b);
td_status fig_enhanced_composite(builder *b);

/* td_figures_contact.c: Figs 7-9 and the stiffness models */
td_status fig_profiles(builder *b);
td_status fig_film_stiffness(builder *b);
td_status fig_film_normal_damping(builder *b);
td_status fig_stiffness_loa(builder *b);
td_status fig_damping_loa(builder *b);
td_status fig_tangential_loa(builder *b);
td_status fig_stiffness_models(builder *b);
td_status fig_mesh_cycle(builder *b);
td_status fig_load_sharing(builder *b);

/* td_film_surface.c: the 3-D surfaces */
td_status fig_pressure_surface(builder *b);
td_status fig_film_surface(builder *b);

/* td_figures_beyond.c: the figures beyond the paper */
td_status fig_bifurcation(builder *b);
td_status fig_frequency_response(builder *b);
td_status fig_compare(builder *b);
td_status fig_spectrum(builder *b);
td_status fig_basin(builder *b);
td_status fig_map(builder *b);
td_status map_write_csv(const builder *b, const char *path, td_error *err);

/* td_figures_response.c, for the tests of the composites: the samples of
 * a model's steady orbit in its phase plane (period x samples per period
 * + 1; the whole steady window when no period was found), and the limits
 * a Poincare panel gets (shared by its models, a minimum span, room for
 * markers of marker_pt) */
int response_orbit_samples(const td_study *s, int model);
void response_poincare_limits(builder *b, td_panel *p, const int *models, int nmodels, double marker_pt);

#endif
