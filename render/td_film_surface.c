/* The 3-D figures: the pressure and the film of the film table as
 * surfaces over the contact and the mesh position. */
#include "td_figures_internal.h"

td_status td_film_surface_make(const td_film_table *t, bool pressure, td_film_surface *f, td_error *err)
{
    memset(f, 0, sizeof *f);
    int first = -1, last = -1;
    for (int j = 0; j < t->nodes; j++)
        if (fabs(t->X[j]) <= 1.5) {
            if (first < 0)
                first = j;
            last = j;
        }
    if (first < 0 || t->positions < 2)
        return td_fail(err, TD_ERR_INVALID, "the film table has no contact zone to draw");
    /* about 240 columns are plenty for the eye */
    int stride = (last - first) / 240 + 1, nx = (last - first) / stride + 1, ny = t->positions;
    f->mem = malloc(((size_t)nx + (size_t)ny + (size_t)nx * (size_t)ny) * sizeof *f->mem);
    if (!f->mem)
        return td_fail(err, TD_ERR_NOMEM, "out of memory for the surface");
    double *x = f->mem, *y = x + nx, *z = y + ny;
    for (int i = 0; i < nx; i++)
        x[i] = t->X[first + i * stride];
    for (int j = 0; j < ny; j++) {
        y[j] = t->s_m[j] * 1e3;
        if (j > 0 && y[j] <= y[j - 1])
            y[j] = y[j - 1] + 1e-6;
        double c = t->half_width_m[j], hscale = c * c / t->radius_m[j];
        for (int i = 0; i < nx; i++) {
            size_t k = (size_t)j * t->nodes + first + i * stride;
            z[(size_t)j * nx + i] = pressure ? t->P[k] * t->p_hertz_pa[j] * 1e-9 : t->H[k] * hscale * 1e6;
        }
    }
    f->s = (td_surface){
        .nx = nx,
        .ny = ny,
        .x = x,
        .y = y,
        .z = z,
        .title = pressure ? "Pressure along the mesh cycle" : "Film thickness along the mesh cycle",
        .xlabel = "x / b_{H}",
        .ylabel = "s (mm)",
        .zlabel = pressure ? "p (GPa)" : "h (\\mu m)",
    };
    return TD_OK;
}

void td_film_surface_free(td_film_surface *f)
{
    free(f->mem);
    f->mem = NULL;
}

/* 3-D: p or h over (x/c, s) */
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
