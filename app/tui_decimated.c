/* The decimated copies of long records the explorer's plots draw from.
 *
 * A 100 000-period run holds millions of samples per trace; drawing them
 * all took half a second for every key. The views draw from a decimated
 * copy instead (td_decimate_minmax for histories, td_decimate_path for the
 * phase plane), made once per trace, window and width and kept here until
 * one of those changes: then a key that does not change the plot costs no
 * more than after a short run. The whole run's phase path is made by the
 * worker with the run (tui_phase_path_make), off the input loop. */
#include <math.h>
#include <stdlib.h>

#include "td_braille.h"
#include "tui.h"
#include "tui_layout.h"

typedef struct {
    const double *xs, *ys;   /* the trace's arrays, */
    int first, count, res;   /* the window and resolution it was made for */
    int kind;                /* 0 min/max, 1 path */
    double finger[4];        /* and samples of it: a new run in the same memory differs */
    double *ox, *oy;
    int m;                   /* points; -1: no copy (draw the original) */
} decimated;

#define DECIMATED_SLOTS 6
static decimated deci_cache[DECIMATED_SLOTS];
static int deci_next;

/* a record longer than this (samples) is drawn from a copy */
#define DECIMATE_ABOVE 20000
/* the largest path copy; a path that does not repeat (chaos) is drawn whole */
#define PATH_COPY_MAX 400000
/* the samples of a long path that tell whether it repeats (a thousand mesh
 * periods at 64 samples each) */
#define PATH_PROBE 65536

bool tui_same_samples(const double *a, const double *b, int n)
{
    for (int i = 0; i < n; i++)
        if (!(a[i] == b[i] || (isnan(a[i]) && isnan(b[i]))))
            return false;
    return true;
}

static void fingerprint(const double *xs, const double *ys, int first, int count, double out[4])
{
    out[0] = ys[first];
    out[1] = ys[first + count - 1];
    out[2] = ys[first + count / 2];
    out[3] = xs[first + count / 3];
}

/* The copy of (xs, ys)[first, first + count); NULL when none can be made. */
static const decimated *decimate(const double *xs, const double *ys, int first, int count, int res, int kind,
                                 int period)
{
    double fp[4];
    fingerprint(xs, ys, first, count, fp);
    for (int i = 0; i < DECIMATED_SLOTS; i++) {
        decimated *d = &deci_cache[i];
        if (d->xs == xs && d->ys == ys && d->first == first && d->count == count && d->res == res &&
            d->kind == kind && tui_same_samples(d->finger, fp, 4))
            return d->m >= 0 ? d : NULL;
    }
    decimated *d = &deci_cache[deci_next];
    deci_next = (deci_next + 1) % DECIMATED_SLOTS;
    free(d->ox);
    free(d->oy);
    *d = (decimated){xs, ys, first, count, res, kind, {fp[0], fp[1], fp[2], fp[3]}, NULL, NULL, -1};
    int cap = kind == 0 ? 2 * res : PATH_COPY_MAX;
    d->ox = malloc((size_t)cap * sizeof(double));
    d->oy = malloc((size_t)cap * sizeof(double));
    if (!d->ox || !d->oy)
        return NULL;
    /* A path that hardly repeats at the fine lattice (chaos, zoomed in: a
     * copy of a fifth of the samples or more) is decimated at the dots' own
     * lattice (a quarter of the cells) instead: drawing its millions of
     * samples takes four times as long as the copy, and decimating it at
     * the fine lattice first, only to find it too long, twice as long. Its
     * first samples tell: a periodic orbit's repeat within them. */
    int lattice = res;
    if (kind == 1 && count > 4 * PATH_PROBE && res >= 8 &&
        td_decimate_path(xs + first, ys + first, PATH_PROBE, res, period, d->ox, d->oy, PATH_PROBE / 8) < 0)
        lattice = res / 4;
    d->m = kind == 0 ? td_decimate_minmax(xs + first, ys + first, count, res, d->ox, d->oy)
                     : td_decimate_path(xs + first, ys + first, count, lattice, period, d->ox, d->oy, cap);
    if (kind == 1 && d->m < 0 && lattice == res && res >= 8)
        d->m = td_decimate_path(xs + first, ys + first, count, res / 4, period, d->ox, d->oy, cap);
    return d->m >= 0 ? d : NULL;
}

tui_points tui_decimated_history(const double *t, const double *y, int first, int count, int bins)
{
    const decimated *d = count > DECIMATE_ABOVE ? decimate(t, y, first, count, bins, 0, 0) : NULL;
    return d ? (tui_points){d->ox, d->oy, d->m} : (tui_points){t + first, y + first, count};
}

tui_points tui_decimated_path(const double *x, const double *y, int first, int count, int grid, int period,
                              const tui_phase_path *whole)
{
    const decimated *d = NULL;
    if (whole && whole->x && whole->grid >= grid)
        d = decimate(whole->x, whole->y, 0, whole->m, grid, 1, 0);
    else if (count > DECIMATE_ABOVE)
        d = decimate(x, y, first, count, grid, 1, period);
    return d ? (tui_points){d->ox, d->oy, d->m} : (tui_points){x + first, y + first, count};
}

/* The lattices of a run's phase path, finest first: 4096 is finer than the
 * drawing lattice of a 512-column terminal (8 per column), so that drawing
 * the path is drawing the run to a fraction of a dot; a path that does not
 * repeat at that (chaos) is tried at 1024, which a 128-column terminal
 * still draws from. */
static const int phase_path_grids[] = {4096, 1024};

void tui_phase_path_make(tui_phase_path *p, const td_record *rec)
{
    *p = (tui_phase_path){NULL, NULL, 0, 0};
    if (!rec->x || !rec->v || rec->samples <= DECIMATE_ABOVE)
        return;
    double *x = malloc(PATH_COPY_MAX * sizeof *x), *y = malloc(PATH_COPY_MAX * sizeof *y);
    int per = rec->poincare > 1 ? (rec->samples - 1) / (rec->poincare - 1) : 0;
    int m = -1, grid = 0;
    for (size_t g = 0; x && y && m <= 0 && g < sizeof phase_path_grids / sizeof phase_path_grids[0]; g++) {
        grid = phase_path_grids[g];
        m = td_decimate_path(rec->x, rec->v, rec->samples, grid, per, x, y, PATH_COPY_MAX);
    }
    if (m <= 0) {
        free(x);
        free(y);
        return;
    }
    /* only what it holds: a periodic orbit's path is a few thousand points */
    double *sx = realloc(x, (size_t)m * sizeof *x), *sy = realloc(y, (size_t)m * sizeof *y);
    *p = (tui_phase_path){sx ? sx : x, sy ? sy : y, m, grid};
}

void tui_phase_path_free(tui_phase_path *p)
{
    free(p->x);
    free(p->y);
    *p = (tui_phase_path){NULL, NULL, 0, 0};
}
