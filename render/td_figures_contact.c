/* The contact figures: pressure and film profiles (the paper's Fig. 7),
 * the film's stiffness and damping along the line of action (Figs 8, 9),
 * the combined k_m(t) and c(t) of Eq. 4 over one mesh cycle, the load
 * sharing and the mesh stiffness models. */
#include "td_figures_internal.h"

/* ---- Fig. 7 ---- */

/* Fig. 7: pressure (top row) and film (bottom row) at A, P and E, on one x
 * range, one pressure scale and one film scale, so that the three
 * positions compare at a glance; the inlet film, far thicker than the film
 * in the contact, is cut at the top of the film axis and the note says how
 * high it goes. */
td_status fig_profiles(builder *b)
{
    const td_model *m = film_model(b->s);
    const td_film_table *t = &m->film;
    int at[3] = {0, 0, t->positions - 1};
    for (int i = 0; i < t->positions; i++)
        if (fabs(t->s_m[i] - m->gear.s_p_m) < fabs(t->s_m[at[1]] - m->gear.s_p_m))
            at[1] = i;
    static const char *const titles[3] = {"approach (A)", "pitch point (P)", "recession (E)"};
    static const char *const ptags[3] = {"(a) A, approach", "(b) P, pitch point", "(c) E, recession"};
    static const char *const htags[3] = {"(d) A", "(e) P", "(f) E"};
    static const char *const pcol[3] = {"p_gpa_at_A", "p_gpa_at_P", "p_gpa_at_E"};
    static const char *const hcol[3] = {"h_um_at_A", "h_um_at_P", "h_um_at_E"};
    b->fig.rows = 2;
    b->fig.cols = 3;
    b->fig.share_x = true;
    b->fig.width_pt = TD_JOURNAL_DOUBLE_PT;
    b->fig.height_pt = 300;
    b->fig.title = "Pressure and film thickness along the contact";
    /* a flooded grid's long inlet is left out: the paper's window */
    const int j0 = td_film_profile_first(t), n = t->nodes - j0;
    double *x[3], *p[3], *h[3];
    double xlo = HUGE_VAL, xhi = -HUGE_VAL, pmax = 0.0, hcontact = 0.0, hin[3];
    for (int k = 0; k < 3; k++) {
        int i = at[k];
        x[k] = scratch_alloc(&b->sc, n);
        p[k] = scratch_alloc(&b->sc, n);
        h[k] = scratch_alloc(&b->sc, n);
        if (!x[k] || !p[k] || !h[k])
            return TD_ERR_NOMEM;
        double c = t->half_width_m[i], hscale = c * c / t->radius_m[i];
        hin[k] = 0.0;
        for (int j = 0; j < n; j++) {
            x[k][j] = t->X[j0 + j] * c * 1e6;
            p[k][j] = t->P[(size_t)i * t->nodes + j0 + j] * t->p_hertz_pa[i] * 1e-9;
            h[k][j] = t->H[(size_t)i * t->nodes + j0 + j] * hscale * 1e6;
            xlo = fmin(xlo, x[k][j]);
            xhi = fmax(xhi, x[k][j]);
            pmax = fmax(pmax, p[k][j]);
            /* the film in the contact sets the scale; the inlet gap would flatten it */
            if (fabs(t->X[j0 + j]) <= 1.0)
                hcontact = fmax(hcontact, h[k][j]);
            hin[k] = fmax(hin[k], h[k][j]);
        }
    }
    double plo = 0.0, phi = 1.05 * pmax, hlo = 0.0, hhi = 2.0 * hcontact;
    td_ticks_nice_range(&xlo, &xhi, 5, false);
    td_ticks_nice_range(&plo, &phi, 5, false);
    td_ticks_nice_range(&hlo, &hhi, 5, false);
    for (int row = 0; row < 2; row++)
        for (int k = 0; k < 3; k++) {
            td_panel *pn = add_panel(b, titles[k], "x (\\mu m)",
                                     k > 0 ? NULL : row == 0 ? "p (GPa)" : "h (\\mu m)");
            pn->tag = row == 0 ? ptags[k] : htags[k];
            pn->x.column = "x_um";
            pn->x.lo = xlo;
            pn->x.hi = xhi;
            pn->y.lo = row == 0 ? plo : hlo;
            pn->y.hi = row == 0 ? phi : hhi;
            pn->legend = false;
            td_series *sr = row == 0 ? add_series(pn, "pressure", pcol[k], x[k], p[k], n, TD_SERIES_LINE)
                                     : add_series(pn, "film", hcol[k], x[k], h[k], n, TD_SERIES_LINE);
            sr->width = 1.2;
            sr->color = row;
            sr->dash = TD_DASH_SOLID;
            sr->unit = row == 0 ? "GPa" : "micrometre";
            if (row == 1 && hin[k] > hhi) {
                snprintf(b->title[6 + k], sizeof b->title[6 + k], "inlet: h up to %.0f \\mu m", hin[k]);
                pn->note = b->title[6 + k];
            }
        }
    return TD_OK;
}

/* ---- along the line of action (Figs 8, 9) ---- */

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

static const char *const s_label = "s along the line of action (mm from N_{1})";

/* A, D, P, B and E, the single-tooth zone D..B shaded, and the s axis
 * from A to E with whole millimetres at its ends (s_mm in the CSV). */
static void loa_marks(const builder *b, td_panel *p)
{
    const td_gear *g = &film_model(b->s)->gear;
    const double at[5] = {g->s_a_m, g->s_d_m, g->s_p_m, g->s_b_m, g->s_e_m};
    static const char *const names[5] = {"A", "D", "P", "B", "E"};
    for (int k = 0; k < 5; k++) {
        p->mark[k].x = at[k] * 1e3;
        p->mark[k].label = names[k];
    }
    p->nmarks = 5;
    /* D..B is the single-tooth zone for contact ratios below 2 */
    p->nbands = 0;
    if (g->s_d_m < g->s_b_m) {
        p->band[0].lo = g->s_d_m * 1e3;
        p->band[0].hi = g->s_b_m * 1e3;
        p->band[0].label = "single pair";
        p->nbands = 1;
    }
    p->x.lo = floor(g->s_a_m * 1e3);
    p->x.hi = ceil(g->s_e_m * 1e3);
    p->x.column = "s_mm";
}

/* dash patterns and colours of up to three curves of a panel, apart in greyscale */
static const td_dash loa_dash[3] = {TD_DASH_SOLID, TD_DASH_DASHED, TD_DASH_DASHDOT};

/* One panel of pair quantities along the line of action; their values in v[]. */
static td_panel *loa_panel(builder *b, const td_pair_quantity *q, const char *const *labels,
                           const char *const *columns, const char *unit, int nq, const char *ylabel, bool log,
                           double **s, double **v)
{
    td_panel *p = add_panel(b, NULL, s_label, ylabel);
    p->y.log = log;
    loa_marks(b, p);
    for (int k = 0; k < nq; k++) {
        v[k] = loa_values(b, q[k], s);
        if (!v[k])
            return NULL;
        td_series *sr = add_series(p, labels[k], columns[k], *s, v[k], film_model(b->s)->film.positions,
                                   TD_SERIES_LINE);
        sr->width = k == 0 ? 1.6 : 1.2;
        sr->color = k;
        sr->dash = loa_dash[k % 3];
        sr->unit = unit;
    }
    p->legend = nq > 1;
    /* room above the curves for the band's label and the legend */
    if (!log && nq > 0) {
        double lo = HUGE_VAL, hi = -HUGE_VAL;
        for (int k = 0; k < nq; k++)
            for (int i = 0; i < film_model(b->s)->film.positions; i++)
                if (isfinite(v[k][i])) {
                    lo = fmin(lo, v[k][i]);
                    hi = fmax(hi, v[k][i]);
                }
        if (hi > lo) {
            hi += 0.15 * (hi - lo);
            td_ticks_nice_range(&lo, &hi, 5, false);
            p->y.lo = lo;
            p->y.hi = hi;
        }
    }
    return p;
}

/* 100 num / den on a linear axis below a panel whose curves coincide on
 * its log axis */
static td_status ratio_panel(builder *b, const double *s, const double *num, const double *den, const char *label,
                             const char *column, const char *ylabel)
{
    int n = film_model(b->s)->film.positions;
    double *r = scratch_alloc(&b->sc, n);
    if (!r)
        return TD_ERR_NOMEM;
    for (int i = 0; i < n; i++)
        r[i] = den[i] != 0.0 ? 100.0 * num[i] / den[i] : NAN;
    td_panel *p = add_panel(b, NULL, s_label, ylabel);
    loa_marks(b, p);
    p->legend = false;
    td_series *sr = add_series(p, label, column, s, r, n, TD_SERIES_LINE);
    sr->width = 1.2;
    sr->color = 6;
    sr->dash = TD_DASH_SOLID;
    sr->unit = "percent";
    return TD_OK;
}

/* Fig. 8a: k_o, and the load of the pair on the right axis: k_o follows it */
td_status fig_film_stiffness(builder *b)
{
    const td_model *m = film_model(b->s);
    if (m->film.positions != m->path.grid.nodes)
        return TD_ERR_INVALID;
    b->fig.width_pt = TD_JOURNAL_SINGLE_PT;
    b->fig.height_pt = 190;
    b->fig.title = "Oil film normal stiffness per tooth pair";
    const td_pair_quantity q[] = {TD_PAIR_K_O};
    const char *const l[] = {"film stiffness, k_{o}"}, *const c[] = {"k_o_n_per_m"};
    double *s = NULL, *v[1];
    td_panel *p = loa_panel(b, q, l, c, "N/m", 1, "k_{o} (N/m)", false, &s, v);
    if (!p)
        return TD_ERR_NOMEM;
    p->y2.label = "load per pair, W_{i} (N)";
    p->y2.lo = 0.0;
    p->legend = true;
    td_series *w = add_series(p, "load per pair, W_{i}", "load_n", s, m->path.load_n, m->film.positions,
                              TD_SERIES_LINE);
    w->axis = 1;
    w->width = 1.2;
    w->color = 1;
    w->dash = TD_DASH_DASHED;
    w->unit = "N";
    return TD_OK;
}

td_status fig_film_normal_damping(builder *b)
{
    b->fig.width_pt = TD_JOURNAL_SINGLE_PT;
    b->fig.height_pt = 190;
    b->fig.title = "Oil film normal damping per tooth pair (compression time = the step between positions)";
    const td_pair_quantity q[] = {TD_PAIR_C_NO};
    const char *const l[] = {"c_{no}"}, *const c[] = {"c_no_n_s_per_m"};
    double *s = NULL, *v[1];
    return loa_panel(b, q, l, c, "N s/m", 1, "c_{no} (N s/m)", false, &s, v) ? TD_OK : TD_ERR_NOMEM;
}

/* Fig. 9a-c: the curves (a), and (b) the ratio that shows what the log
 * axis hides (k_m a few percent below k_g, c_m below c_g) */
static td_status loa_with_ratio(builder *b, const char *title, const td_pair_quantity *q, const char *const *l,
                                const char *const *c, const char *unit, int nq, const char *ylabel, bool log,
                                int num, int den, const char *rlabel, const char *rcolumn, const char *rylabel)
{
    b->fig.width_pt = TD_JOURNAL_SINGLE_PT;
    b->fig.height_pt = 300;
    b->fig.rows = 2;
    b->fig.cols = 1;
    b->fig.share_x = true;
    b->fig.title = title;
    double *s = NULL, *v[3];
    if (!loa_panel(b, q, l, c, unit, nq, ylabel, log, &s, v))
        return TD_ERR_NOMEM;
    return ratio_panel(b, s, v[num], v[den], rlabel, rcolumn, rylabel);
}

td_status fig_stiffness_loa(builder *b)
{
    const td_pair_quantity q[] = {TD_PAIR_K_G, TD_PAIR_K_O, TD_PAIR_K};
    const char *const l[] = {"teeth, k_{g}", "oil film, k_{o}", "combined, k_{m}"};
    const char *const c[] = {"k_g_n_per_m", "k_o_n_per_m", "k_m_n_per_m"};
    return loa_with_ratio(b, "Mesh, oil film and combined stiffness per tooth pair", q, l, c, "N/m", 3,
                          "stiffness (N/m)", true, 2, 0, "k_{m} / k_{g}", "k_m_over_k_g_percent",
                          "k_{m} / k_{g} (%)");
}

td_status fig_damping_loa(builder *b)
{
    const td_pair_quantity q[] = {TD_PAIR_C_G, TD_PAIR_C_NO, TD_PAIR_C_M};
    const char *const l[] = {"mesh, c_{g}", "oil film, c_{no}", "combined, c_{m}"};
    const char *const c[] = {"c_g_n_s_per_m", "c_no_n_s_per_m", "c_m_n_s_per_m"};
    return loa_with_ratio(b, "Mesh, oil film and combined normal damping per tooth pair", q, l, c, "N s/m", 3,
                          "damping (N s/m)", true, 2, 0, "c_{m} / c_{g}", "c_m_over_c_g_percent",
                          "c_{m} / c_{g} (%)");
}

td_status fig_tangential_loa(builder *b)
{
    const td_pair_quantity q[] = {TD_PAIR_C_TO, TD_PAIR_C_M};
    const char *const l[] = {"tangential, c_{to}", "combined normal, c_{m}"};
    const char *const c[] = {"c_to_n_s_per_m", "c_m_n_s_per_m"};
    return loa_with_ratio(b, "Oil film tangential damping per tooth pair", q, l, c, "N s/m", 2, "damping (N s/m)",
                          true, 0, 1, "c_{to} / c_{m}", "c_to_over_c_m_percent", "c_{to} / c_{m} (%)");
}

/* ---- over one mesh cycle ---- */

/* The single-pair zones of a cycle shaded (the zones with the fewest
 * pairs), the phase axis from 0 to 1 */
static void cycle_bands(const td_cycle *cy, td_panel *p)
{
    int fewest = cy->pairs[0];
    for (int z = 1; z < cy->grid.zones; z++)
        if (cy->pairs[z] < fewest)
            fewest = cy->pairs[z];
    p->nbands = 0;
    for (int z = 0; z < cy->grid.zones && p->nbands < 4 && cy->grid.zones > 1; z++)
        if (cy->pairs[z] == fewest) {
            p->band[p->nbands].lo = cy->grid.edge[z];
            p->band[p->nbands].hi = cy->grid.edge[z + 1];
            p->band[p->nbands++].label = fewest == 1 ? "1 pair" : NULL;
        }
    p->x.lo = 0.0;
    p->x.hi = 1.0;
    p->x.column = "t_over_t_mesh";
}

static const char *const phase_label = "mesh cycle, t / T_{m}";

/* the summed mesh stiffness over one mesh cycle, for each stiffness model */
td_status fig_stiffness_models(builder *b)
{
    b->fig.width_pt = TD_JOURNAL_SINGLE_PT;
    b->fig.height_pt = 190;
    td_panel *p = add_panel(b, "Mesh stiffness over one mesh cycle", phase_label, "k_{mesh} (N/m)");
    static const char *const labels[] = {"Ishikawa (the paper)", "ISO 6336-1 method B", "potential energy"};
    static const char *const columns[] = {"k_ishikawa_n_per_m", "k_iso6336_n_per_m", "k_potential_n_per_m"};
    static const td_dash dash[] = {TD_DASH_SOLID, TD_DASH_DASHED, TD_DASH_DOTTED};
    for (int m = 0; m < b->s->stiffness_built && m < 3; m++) {
        const td_model *md = &b->s->stiffness[m];
        const td_cycle *cy = &md->cycle;
        int n = cy->grid.nodes;
        double *k = scratch_alloc(&b->sc, n);
        if (!k)
            return TD_ERR_NOMEM;
        for (int i = 0; i < n; i++)
            k[i] = cy->k[i] * md->scaling.k_ref_n_per_m;
        td_series *s = add_series(p, labels[m], columns[m], cy->grid.x, k, n, TD_SERIES_LINE);
        s->width = m == 2 ? 1.6 : 1.2;
        s->color = m;
        s->dash = dash[m];
        s->unit = "N/m";
        if (m == 0)
            cycle_bands(cy, p);
    }
    return TD_OK;
}

/* k_m(t) and c(t) of Eq. 4 over one mesh cycle, the enhanced model's
 * against the conventional one's, and (c) their relative difference: the
 * film's few percent, invisible on the curves themselves */
td_status fig_mesh_cycle(builder *b)
{
    const td_model *md[2] = {&b->s->model[ENHANCED], &b->s->model[CONVENTIONAL]};
    static const char *const who[2] = {"enhanced", "conventional"};
    static const char *const kcol[2] = {"k_m_n_per_m_enhanced", "k_m_n_per_m_conventional"};
    static const char *const ccol[2] = {"c_n_s_per_m_enhanced", "c_n_s_per_m_conventional"};
    b->fig.width_pt = TD_JOURNAL_SINGLE_PT;
    b->fig.height_pt = 360;
    b->fig.rows = 3;
    b->fig.cols = 1;
    b->fig.share_x = true;
    b->fig.title = "Combined mesh stiffness and damping over one mesh cycle (Eq. 4)";
    td_panel *pk = add_panel(b, "stiffness", phase_label, "k_{m}(t) (N/m)");
    td_panel *pc = add_panel(b, "damping", phase_label, "c(t) (N s/m)");
    /* the difference needs both on the same nodes: the same gear, the same
     * zones (then the CSV has one phase column); else panel (c) stays empty */
    const td_pwgrid *ge = &md[0]->cycle.grid, *gc = &md[1]->cycle.grid;
    bool same = ge->nodes == gc->nodes;
    for (int i = 0; same && i < ge->nodes; i++)
        same = ge->x[i] == gc->x[i];
    double *k[2], *c[2];
    for (int m = 0; m < 2; m++) {
        const td_cycle *cy = &md[m]->cycle;
        const td_scaling *sc = &md[m]->scaling;
        int n = cy->grid.nodes;
        k[m] = scratch_alloc(&b->sc, n);
        c[m] = scratch_alloc(&b->sc, n);
        if (!k[m] || !c[m])
            return TD_ERR_NOMEM;
        /* back from Eq. (7)'s units: k k_ref, c m_e omega_n */
        for (int i = 0; i < n; i++) {
            k[m][i] = cy->k[i] * sc->k_ref_n_per_m;
            c[m][i] = cy->c[i] * sc->m_e_kg * sc->omega_n_rad_s;
        }
        const double *x = same ? ge->x : cy->grid.x;
        td_series *sk = add_series(pk, who[m], kcol[m], x, k[m], n, TD_SERIES_LINE);
        td_series *scs = add_series(pc, who[m], ccol[m], x, c[m], n, TD_SERIES_LINE);
        sk->color = scs->color = m == 0 ? 1 : 0;
        sk->dash = scs->dash = m == 0 ? TD_DASH_SOLID : TD_DASH_DASHED;
        sk->width = scs->width = 1.2;
        sk->unit = "N/m";
        scs->unit = "N s/m";
    }
    cycle_bands(&md[0]->cycle, pk);
    cycle_bands(&md[0]->cycle, pc);
    pc->legend = false;
    td_panel *pd = add_panel(b, "the film's effect: enhanced / conventional \\minus 1", phase_label, "\\Delta (%)");
    pk->tag = "(a)";
    pc->tag = "(b)";
    pd->tag = "(c) enhanced / conventional \\minus 1";
    cycle_bands(&md[0]->cycle, pd);
    if (!same)
        return TD_OK;
    double *dk = scratch_alloc(&b->sc, gc->nodes), *dc = scratch_alloc(&b->sc, gc->nodes);
    if (!dk || !dc)
        return TD_ERR_NOMEM;
    /* from the cycles themselves, in the same units as the curves above */
    const td_scaling *se = &md[0]->scaling, *sc = &md[1]->scaling;
    const double kr = se->k_ref_n_per_m / sc->k_ref_n_per_m,
                 cr = se->m_e_kg * se->omega_n_rad_s / (sc->m_e_kg * sc->omega_n_rad_s);
    for (int i = 0; i < gc->nodes; i++) {
        const double kc = md[1]->cycle.k[i], cc = md[1]->cycle.c[i];
        dk[i] = kc != 0.0 ? 100.0 * (md[0]->cycle.k[i] * kr / kc - 1.0) : NAN;
        dc[i] = cc != 0.0 ? 100.0 * (md[0]->cycle.c[i] * cr / cc - 1.0) : NAN;
    }
    td_series *a = add_series(pd, "stiffness k_{m}", "delta_k_m_percent_enhanced", ge->x, dk, ge->nodes,
                              TD_SERIES_LINE);
    td_series *d = add_series(pd, "damping c", "delta_c_percent_enhanced", ge->x, dc, ge->nodes, TD_SERIES_LINE);
    a->color = 2;
    a->dash = TD_DASH_SOLID;
    d->color = 5;
    d->dash = TD_DASH_DASHDOT;
    a->width = d->width = 1.2;
    a->unit = d->unit = "percent";
    return TD_OK;
}

/* ---- the load sharing ---- */

/* One tooth pair's share of the transmitted load from A to E, and that of
 * the other pairs in contact with it (each from its own position on the
 * path table), which add up to 100 %. */
td_status fig_load_sharing(builder *b)
{
    const td_model *m = film_model(b->s);
    const td_path *path = &m->path;
    const td_gear *g = &m->gear;
    const int n = path->grid.nodes;
    const double w = g->mesh_force_n, pb = g->base_pitch_m, tiny = 1e-9 * pb;
    if (!(w > 0.0))
        return TD_ERR_INVALID;
    double *s = scratch_alloc(&b->sc, n), *own = scratch_alloc(&b->sc, n), *other = scratch_alloc(&b->sc, n);
    if (!s || !own || !other)
        return TD_ERR_NOMEM;
    for (int z = 0; z < path->grid.zones; z++) {
        /* the partners judged at the zone's middle, as the path table does,
         * each evaluated in the zone its middle falls in */
        double mid = 0.5 * (path->grid.edge[z] + path->grid.edge[z + 1]);
        int off[2 * TD_MAX_PAIRS] = {0}, zone[2 * TD_MAX_PAIRS] = {0}, no = 0;
        for (int j = -TD_MAX_PAIRS; j <= TD_MAX_PAIRS; j++) {
            double sj = mid + j * pb;
            if (j != 0 && sj >= g->s_a_m - tiny && sj <= g->s_e_m + tiny) {
                off[no] = j;
                zone[no++] = td_pwgrid_zone(&path->grid, sj);
            }
        }
        for (int i = path->grid.first[z]; i < path->grid.first[z + 1]; i++) {
            s[i] = path->grid.x[i] * 1e3;
            own[i] = 100.0 * path->load_n[i] / w;
            double sum = 0.0;
            for (int q = 0; q < no; q++) {
                double sq = fmin(fmax(path->grid.x[i] + off[q] * pb, g->s_a_m), g->s_e_m);
                sum += td_path_eval(path, path->load_n, path->dload_n, zone[q], sq);
            }
            other[i] = no > 0 ? 100.0 * sum / w : NAN;
        }
    }
    b->fig.width_pt = TD_JOURNAL_SINGLE_PT;
    b->fig.height_pt = 190;
    b->fig.title = "Load sharing between the tooth pairs in contact";
    /* the load itself in the axis label: 100 % is W */
    snprintf(b->title[1], sizeof b->title[1], "share of W = %.0f N (%%)", w);
    td_panel *p = add_panel(b, NULL, s_label, b->title[1]);
    loa_marks(b, p);
    p->y.lo = 0.0;
    td_series *a = add_series(p, "this pair", "share_percent_this_pair", s, own, n, TD_SERIES_LINE);
    td_series *o = add_series(p, "the other pair(s)", "share_percent_other_pairs", s, other, n, TD_SERIES_LINE);
    a->color = 0;
    a->dash = TD_DASH_SOLID;
    a->width = 1.6;
    o->color = 1;
    o->dash = TD_DASH_DASHED;
    o->width = 1.2;
    a->unit = o->unit = "percent of the transmitted load";
    return TD_OK;
}
