/* The contact figures: pressure and film profiles (the paper's Fig. 7),
 * the film's stiffness and damping along the line of action (Figs 8, 9)
 * and the mesh stiffness models over one mesh cycle. */
#include "td_figures_internal.h"

/* Fig. 7: pressure (left) and film (right) at A, P and E */
td_status fig_profiles(builder *b)
{
    const td_model *m = film_model(b->s);
    const td_film_table *t = &m->film;
    int at[3] = {0, 0, t->positions - 1};
    for (int i = 0; i < t->positions; i++)
        if (fabs(t->s_m[i] - m->gear.s_p_m) < fabs(t->s_m[at[1]] - m->gear.s_p_m))
            at[1] = i;
    static const char *const titles[3] = {"approach (A)", "pitch point (P)", "recession (E)"};
    b->fig.rows = 1;
    b->fig.cols = 3;
    b->fig.width_pt = 960;
    b->fig.height_pt = 330;
    b->fig.title = "Pressure and film thickness along the contact";
    /* a flooded grid's long inlet is left out: the paper's window */
    const int j0 = td_film_profile_first(t);
    for (int k = 0; k < 3; k++) {
        int i = at[k], n = t->nodes - j0;
        double *x = scratch_alloc(&b->sc, n), *p = scratch_alloc(&b->sc, n), *h = scratch_alloc(&b->sc, n);
        if (!x || !p || !h)
            return TD_ERR_NOMEM;
        double c = t->half_width_m[i], hscale = c * c / t->radius_m[i];
        for (int j = 0; j < n; j++) {
            x[j] = t->X[j0 + j] * c * 1e6;
            p[j] = t->P[(size_t)i * t->nodes + j0 + j] * t->p_hertz_pa[i] * 1e-9;
            h[j] = t->H[(size_t)i * t->nodes + j0 + j] * hscale * 1e6;
        }
        td_panel *pn = add_panel(b, titles[k], "x (\\mu m)", "p (GPa)");
        pn->y2.label = "h (\\mu m)";
        /* the film in the contact matters; the inlet gap would flatten it */
        double hmax = 0.0;
        for (int j = 0; j < n; j++)
            if (fabs(t->X[j0 + j]) <= 1.0)
                hmax = fmax(hmax, h[j]);
        pn->y2.lo = 0.0;
        pn->y2.hi = 2.0 * hmax;
        pn->legend = k == 0;
        add_series(pn, "pressure", "p_gpa", x, p, n, TD_SERIES_LINE)->width = 1.2;
        td_series *hs = add_series(pn, "film", "h_um", x, h, n, TD_SERIES_LINE);
        hs->axis = 1;
        hs->width = 1.2;
    }
    return TD_OK;
}

static double *loa_values(builder *b, td_pair_quantity q, double **s_mm)
{
    const td_model *m = film_model(b->s);
    int n = m->film.positions;
    double *v = scratch_alloc(&b->sc, n);
    if (!*s_mm)
        *s_mm = scratch_alloc(&b->sc, n);
    if (!v || !*s_mm)
        return NULL;
    td_cycle_pair_along(&m->path, &m->film, q, v, *s_mm);
    return v;
}

static const char *const s_label = "position along the line of action, s (mm from N_{1})";

static td_status loa_figure(builder *b, const char *title, const td_pair_quantity *q, const char *const *labels,
                            const char *const *columns, int nq, const char *ylabel, bool log)
{
    td_panel *p = add_panel(b, title, s_label, ylabel);
    p->y.log = log;
    double *s = NULL;
    for (int k = 0; k < nq; k++) {
        double *v = loa_values(b, q[k], &s);
        if (!v)
            return TD_ERR_NOMEM;
        td_series *sr = add_series(p, labels[k], columns[k], s, v, film_model(b->s)->film.positions,
                                   TD_SERIES_LINE);
        sr->width = 1.2;
        sr->color = k;
    }
    p->legend = nq > 1;
    return TD_OK;
}

td_status fig_film_stiffness(builder *b)
{
    const td_pair_quantity q[] = {TD_PAIR_K_O};
    const char *const l[] = {"k_{o}"}, *const c[] = {"k_o_n_per_m"};
    return loa_figure(b, "Oil film normal stiffness per tooth pair", q, l, c, 1, "k_{o} (N/m)", false);
}

td_status fig_film_normal_damping(builder *b)
{
    const td_pair_quantity q[] = {TD_PAIR_C_NO};
    const char *const l[] = {"c_{no}"}, *const c[] = {"c_no_n_s_per_m"};
    return loa_figure(b, "Oil film normal damping per tooth pair (compression time = the step between positions)",
                      q, l, c, 1, "c_{no} (N s/m)", false);
}

td_status fig_stiffness_loa(builder *b)
{
    const td_pair_quantity q[] = {TD_PAIR_K_G, TD_PAIR_K_O, TD_PAIR_K};
    const char *const l[] = {"teeth, k_{g}", "oil film, k_{o}", "combined, k_{m}"};
    const char *const c[] = {"k_g_n_per_m", "k_o_n_per_m", "k_m_n_per_m"};
    return loa_figure(b, "Mesh, oil film and combined stiffness per tooth pair", q, l, c, 3, "stiffness (N/m)", true);
}

td_status fig_damping_loa(builder *b)
{
    const td_pair_quantity q[] = {TD_PAIR_C_G, TD_PAIR_C_NO, TD_PAIR_C_M};
    const char *const l[] = {"mesh, c_{g}", "oil film, c_{no}", "combined, c_{m}"};
    const char *const c[] = {"c_g_n_s_per_m", "c_no_n_s_per_m", "c_m_n_s_per_m"};
    return loa_figure(b, "Mesh, oil film and combined normal damping per tooth pair", q, l, c, 3,
                      "damping (N s/m)", true);
}

td_status fig_tangential_loa(builder *b)
{
    const td_pair_quantity q[] = {TD_PAIR_C_TO};
    const char *const l[] = {"c_{to}"}, *const c[] = {"c_to_n_s_per_m"};
    return loa_figure(b, "Oil film tangential damping per tooth pair", q, l, c, 1, "c_{to} (N s/m)", false);
}

/* the summed mesh stiffness over one mesh cycle, for each stiffness model */
td_status fig_stiffness_models(builder *b)
{
    td_panel *p = add_panel(b, "Mesh stiffness over one mesh cycle", "mesh cycle phase", "k_{mesh} (N/m)");
    static const char *const labels[] = {"Ishikawa (the paper)", "ISO 6336-1 method B", "potential energy"};
    static const char *const columns[] = {"k_ishikawa_n_per_m", "k_iso6336_n_per_m", "k_potential_n_per_m"};
    for (int m = 0; m < b->s->stiffness_built; m++) {
        const td_model *md = &b->s->stiffness[m];
        const td_cycle *cy = &md->cycle;
        int n = cy->grid.nodes;
        double *k = scratch_alloc(&b->sc, n);
        if (!k)
            return TD_ERR_NOMEM;
        for (int i = 0; i < n; i++)
            k[i] = cy->k[i] * md->scaling.k_ref_n_per_m;
        td_series *s = add_series(p, labels[m], columns[m], cy->grid.x, k, n, TD_SERIES_LINE);
        s->width = 1.2;
        s->color = m;
    }
    return TD_OK;
}

/* TODO(issue 15): placeholders until they are built */
td_status fig_mesh_cycle(builder *b) { return fig_stiffness_models(b); }
td_status fig_load_sharing(builder *b) { return fig_stiffness_models(b); }
