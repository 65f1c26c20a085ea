/* The 3-D figures: the pressure and the film of the film table as
 * surfaces over the contact and the mesh position.
 *
 * x is physical, in um from the contact centre, and the same for every
 * position: +-1.5 b_H of the narrowest contact. The table stores each
 * position's profile over x / b_H, and b_H jumps at D and B with the load:
 * drawn over x / b_H, the film's outer parabola and the pressure's flanks
 * jump at D and B although nothing happens in the film there, only in the
 * scale. Each position's own window in um (+-1.5 of its own b_H) would
 * leave the jumps of the window's edge, where the inlet film rises, as
 * fins at D and B. Over one physical x every value has a neighbour at the
 * same place in the contact, and a jump at D or B is the film's or the
 * pressure's own (the load's). The wider contacts lose the outer part of
 * their window (down to +-1.24 b_H at Table 1), outside the Hertz zone
 * where the pressure is about 0 already. */
#include "td_figures_internal.h"

/* odd, so that the contact centre is a column; about one column per
 * node of the paper's 961-node grid over the window */
enum { COLUMNS = 361 };

/* t's profile of position j (P or H, dimensionless) at X, linearly; *k is
 * a search start that only moves forward while X rises */
static double profile_at(const td_film_table *t, const double *v, int j, double X, int *k)
{
    const double *xs = t->X;
    while (*k + 2 < t->nodes && xs[*k + 1] < X)
        (*k)++;
    double x0 = xs[*k], x1 = xs[*k + 1], f = x1 > x0 ? (X - x0) / (x1 - x0) : 0;
    f = f < 0 ? 0 : f > 1 ? 1 : f;
    const double *row = v + (size_t)j * t->nodes;
    return row[*k] + f * (row[*k + 1] - row[*k]);
}

td_status td_film_surface_make(const td_film_table *t, bool pressure, td_film_surface *f, td_error *err)
{
    memset(f, 0, sizeof *f);
    if (t->positions < 2 || t->nodes < 2 || !(t->X[0] <= -1.5 && t->X[t->nodes - 1] >= 1.5))
        return td_fail(err, TD_ERR_INVALID, "the film table has no contact zone to draw (the EHL grid must span "
                       "x / b_H = -1.5 to 1.5)");
    for (int j = 0; j < t->positions; j++)
        if (!(t->half_width_m[j] > 0 && isfinite(t->half_width_m[j])))
            return td_fail(err, TD_ERR_INVALID, "the film table's contact half-width at position %d is %g m; it "
                           "must be positive", j, t->half_width_m[j]);
    int nx = COLUMNS, ny = t->positions;
    double b_min = t->half_width_m[0];
    for (int j = 1; j < ny; j++)
        b_min = fmin(b_min, t->half_width_m[j]);
    size_t n = (size_t)nx * (size_t)ny;
    f->mem = malloc(((size_t)nx + (size_t)ny + n) * sizeof *f->mem);
    if (!f->mem)
        return td_fail(err, TD_ERR_NOMEM, "out of memory for the surface");
    double *x = f->mem, *y = x + nx, *z = y + ny;
    for (int i = 0; i < nx; i++)
        x[i] = i == (nx - 1) / 2 ? 0.0 : 1.5 * b_min * 1e6 * (2.0 * i / (nx - 1) - 1.0);
    for (int j = 0; j < ny; j++) {
        /* the two sides of D and B a hair apart, so that the jumps show as cliffs */
        y[j] = t->s_m[j] * 1e3;
        if (j > 0 && y[j] <= y[j - 1])
            y[j] = y[j - 1] + 1e-6;
        double b = t->half_width_m[j], hscale = b * b / t->radius_m[j];
        int k = 0;
        for (int i = 0; i < nx; i++) {
            double X = x[i] * 1e-6 / b; /* within +-1.5: b >= b_min */
            z[(size_t)j * nx + i] = pressure ? profile_at(t, t->P, j, X, &k) * t->p_hertz_pa[j] * 1e-9
                                             : profile_at(t, t->H, j, X, &k) * hscale * 1e6;
        }
    }
    f->s = (td_surface){
        .nx = nx,
        .ny = ny,
        .x = x,
        .y = y,
        .z = z,
        .title = pressure ? "Pressure along the mesh cycle" : "Film thickness along the mesh cycle",
        .xlabel = "x (\\mu m)",
        .ylabel = "s (mm)",
        .zlabel = pressure ? "p (GPa)" : "h (\\mu m)",
        .column = {"x_um", "s_mm", pressure ? "p_gpa" : "h_um"},
        .column_text = {"distance from the contact centre in the rolling direction, \\mu m (+-1.5 b_{H} of the "
                        "narrowest contact, b_{H} the Hertz half-width)",
                        "position of the contact on the line of action, from N_{1}, mm",
                        pressure ? "oil film pressure, GPa" : "oil film thickness, \\mu m"},
    };
    return TD_OK;
}

void td_film_surface_free(td_film_surface *f)
{
    free(f->mem);
    f->mem = NULL;
}

/* 3-D: p or h over (x, s) */
static td_status surface_figure(builder *b, bool pressure)
{
    if (td_film_surface_make(&film_model(b->s)->film, pressure, &b->fsurf, NULL) != TD_OK)
        return TD_ERR_INVALID;
    b->is_surface = true;
    b->surf = b->fsurf.s;
    return TD_OK;
}

td_status fig_pressure_surface(builder *b) { return surface_figure(b, true); }
td_status fig_film_surface(builder *b) { return surface_figure(b, false); }
