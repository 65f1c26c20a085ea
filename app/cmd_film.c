/* tribodyn film: the oil film stiffness and damping along the path of
 * contact, and the combined stiffness and damping (Eqs. 23-28). */
#include <math.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "json.h"
#include "td_atomic.h"
#include "td_film_cache.h"
#include "td_pipeline.h"

static void usage(void)
{
    puts("usage: tribodyn film [options]\n"
         "\n"
         "Marches a tooth pair from A to E with the transient EHL solver and prints the oil\n"
         "film normal stiffness k_o (Eq. 23), normal damping c_no (Eq. 24) and tangential\n"
         "damping c_to (Eq. 25) per tooth pair, with the combined stiffness k_m (Eq. 26) and\n"
         "damping c_m (Eq. 27) beside the teeth's k_g and c_g. The terms are load derivatives\n"
         "of the converged EHL solutions (the limit of the paper's load increments); k_o is\n"
         "solved at about one position in ten and interpolated. The table takes a few tenths\n"
         "of a second and is cached in ~/.cache/tribodyn ($TRIBODYN_CACHE_DIR).\n"
         "\n"
         "options:\n"
         "  --csv FILE               write the table (one row per position, written atomically)\n"
         "  --json                   print one JSON object (arrays over the positions, SI units)\n"
         "  --no-cache               neither read nor write the disk cache\n"
         "  --preset FILE, --set SECTION.KEY=VALUE, --help\n"
         "\n"
         "Useful keys: solver.path_positions (positions, default 201 plus the two sides of\n"
         "D and B), solver.ehl_nodes (961), solver.ehl_domain (paper; flooded for a fully\n"
         "flooded inlet), model.film_increment (0: derivatives; 0.02: the paper's finite\n"
         "increments of 2 %), model.film_displacement (hertz_mean; load_weighted),\n"
         "solver.threads.");
}

/* Everything per position, from the table and the path. */
typedef struct {
    int n;
    double *s_mm, *pairs, *load_n, *k_g, *k_o, *k_m, *c_g, *c_no, *c_m, *c_to, *mu, *dt_s;
    double *h_c_um, *h_min_um, *p_max_gpa, *converged;
} columns;

static bool columns_fill(columns *c, const td_model *m)
{
    const td_film_table *t = &m->film;
    const td_path *path = &m->path;
    c->n = t->positions;
    double **cols[] = {&c->s_mm, &c->pairs, &c->load_n, &c->k_g, &c->k_o, &c->k_m, &c->c_g, &c->c_no,
                       &c->c_m, &c->c_to, &c->mu, &c->dt_s, &c->h_c_um, &c->h_min_um, &c->p_max_gpa, &c->converged};
    const size_t ncols = sizeof cols / sizeof cols[0];
    double *block = malloc(ncols * (size_t)c->n * sizeof *block);
    if (!block)
        return false;
    for (size_t k = 0; k < ncols; k++)
        *cols[k] = block + k * (size_t)c->n;
    for (int i = 0; i < c->n; i++) {
        td_pair_coefficients pc;
        td_cycle_pair_at(path, t, i, &pc);
        c->s_mm[i] = t->s_m[i] * 1e3;
        c->pairs[i] = path->pairs[i];
        c->load_n[i] = path->load_n[i];
        c->k_g[i] = pc.k_g;
        c->k_o[i] = pc.k_o;
        c->k_m[i] = pc.k;
        c->c_g[i] = pc.c_g;
        c->c_no[i] = pc.c_no;
        c->c_m[i] = pc.c_m;
        c->c_to[i] = pc.c_to;
        c->mu[i] = pc.mu;
        c->dt_s[i] = t->dt_s[i];
        c->h_c_um[i] = t->h_c_m[i] * 1e6;
        c->h_min_um[i] = t->h_min_m[i] * 1e6;
        c->p_max_gpa[i] = t->p_max_pa[i] * 1e-9;
        c->converged[i] = t->converged[i];
    }
    return true;
}

static void columns_free(columns *c)
{
    free(c->s_mm);
}

typedef struct {
    double lo, hi;
    int at_lo, at_hi;
} range;

static range range_of(const double *v, int n)
{
    range r = {HUGE_VAL, -HUGE_VAL, 0, 0};
    for (int i = 0; i < n; i++) {
        if (v[i] < r.lo) {
            r.lo = v[i];
            r.at_lo = i;
        }
        if (v[i] > r.hi) {
            r.hi = v[i];
            r.at_hi = i;
        }
    }
    return r;
}

static range ratio_range(const double *a, const double *b, int n)
{
    double *q = malloc((size_t)n * sizeof *q);
    range r = {NAN, NAN, 0, 0};
    if (!q)
        return r;
    for (int i = 0; i < n; i++)
        q[i] = a[i] / b[i];
    r = range_of(q, n);
    free(q);
    return r;
}

/* "lo..hi" of a ratio, or why there is none: a zero denominator (c_g with
 * model.mesh_damping_ratio = 0) would print inf */
static const char *ratio_text(range r, int decimals, const char *none, char *buf, size_t size)
{
    if (isfinite(r.lo) && isfinite(r.hi))
        snprintf(buf, size, "%.*f..%.*f", decimals, r.lo, decimals, r.hi);
    else
        snprintf(buf, size, "%s", none);
    return buf;
}

static td_status write_csv(const char *path, const columns *c, const td_model *m, const char *label, td_error *err)
{
    td_atomic_file af;
    td_status st = td_atomic_open(&af, path, err);
    if (st != TD_OK)
        return st;
    FILE *f = af.f;
    const td_params *p = &m->params;
    fprintf(f, "# tribodyn %s film\n# preset=%s\n", TD_VERSION, label);
    fprintf(f, "# positions=%d\n# ehl_nodes=%d\n# film_increment=%.6g\n# ehl_inlet=%.6g\n# ehl_outlet=%.6g\n", c->n,
            p->ehl_nodes, p->film_increment, p->ehl_inlet, p->ehl_outlet);
    fprintf(f, "# ehl_domain=%s\n", td_ehl_domain_name(p->ehl_domain));
    if (p->ehl_domain == TD_EHL_DOMAIN_FLOODED) /* the grid the rule made (ehl_inlet, ehl_outlet unused) */
        fprintf(f, "# ehl_grid=%d nodes, X from %.6g to %.6g\n", m->film.nodes, m->film.X[0],
                m->film.X[m->film.nodes - 1]);
    fprintf(f, "# film_displacement=%s\n", td_film_displacement_name(p->film_displacement));
    fprintf(f, "# derivatives=%s\n# k_o_solved=%d (interpolated between; estimated relative effect on k_m %.2g)\n",
            m->film.increment > 0.0 ? "increment" : "tangent", m->film.k_o_solved, m->film.k_o_error);
    fprintf(f, "# newtonian=%s\n# mesh_stiffness=%s\n", p->newtonian ? "on" : "off",
            td_stiffness_model_name(p->mesh_stiffness));
    fprintf(f, "# per tooth pair, SI units: stiffness N/m, damping N s/m; dt_s = the compression time of "
               "Eq. (24); k_m, c_m = the film and the teeth in series (Eqs. 26, 27); mu = the lever factor of "
               "Eq. (4)\n");
    fprintf(f, "s_mm,pairs,load_n,k_g,k_o,k_m,c_g,c_no,c_m,c_to,mu,dt_s,h_central_um,h_min_um,p_max_gpa,"
               "converged\n");
    for (int i = 0; i < c->n; i++)
        fprintf(f, "%.8g,%d,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%d\n", c->s_mm[i],
                (int)c->pairs[i], c->load_n[i], c->k_g[i], c->k_o[i], c->k_m[i], c->c_g[i], c->c_no[i], c->c_m[i],
                c->c_to[i], c->mu[i], c->dt_s[i], c->h_c_um[i], c->h_min_um[i], c->p_max_gpa[i],
                (int)c->converged[i]);
    return td_atomic_commit(&af, err);
}

static void print_json(const columns *c, const td_model *m)
{
    const td_film_table *t = &m->film;
    td_json j;
    json_init(&j, stdout);
    json_begin_object(&j);
    json_kv_int(&j, "positions", c->n);
    json_kv_numbers(&j, "s_mm", c->s_mm, c->n);
    json_kv_numbers(&j, "pairs", c->pairs, c->n);
    json_kv_numbers(&j, "load_n", c->load_n, c->n);
    json_kv_numbers(&j, "k_g", c->k_g, c->n);
    json_kv_numbers(&j, "k_o", c->k_o, c->n);
    json_kv_numbers(&j, "k_m", c->k_m, c->n);
    json_kv_numbers(&j, "c_g", c->c_g, c->n);
    json_kv_numbers(&j, "c_no", c->c_no, c->n);
    json_kv_numbers(&j, "c_m", c->c_m, c->n);
    json_kv_numbers(&j, "c_to", c->c_to, c->n);
    json_kv_numbers(&j, "mu", c->mu, c->n);
    json_kv_numbers(&j, "dt_s", c->dt_s, c->n);
    json_kv_numbers(&j, "h_central_um", c->h_c_um, c->n);
    json_kv_numbers(&j, "h_min_um", c->h_min_um, c->n);
    json_kv_numbers(&j, "p_max_gpa", c->p_max_gpa, c->n);
    json_kv_numbers(&j, "converged", c->converged, c->n);
    json_kv_number(&j, "k_g_mean_n_per_m", m->path.k_mean_n_per_m);
    json_kv_number(&j, "k_m_mean_n_per_m", m->cycle.k_mean * m->scaling.k_ref_n_per_m);
    json_kv_number(&j, "pitch_s_mm", m->gear.s_p_m * 1e3);
    json_kv_number(&j, "increment", t->increment);
    json_kv_string(&j, "derivatives", t->increment > 0.0 ? "increment" : "tangent");
    json_kv_int(&j, "k_o_solved", t->k_o_solved);
    json_kv_number(&j, "k_o_interpolation_error", t->k_o_error);
    json_kv_string(&j, "film_displacement", td_film_displacement_name(m->params.film_displacement));
    json_kv_int(&j, "ehl_nodes", t->nodes);
    json_kv_string(&j, "ehl_domain", td_ehl_domain_name(m->params.ehl_domain));
    json_kv_number(&j, "ehl_x_first", t->X[0]);
    json_kv_number(&j, "ehl_x_last", t->X[t->nodes - 1]);
    json_kv_int(&j, "unconverged", td_film_unconverged(t));
    json_kv_int(&j, "invalid", td_film_invalid(t));
    json_kv_string(&j, "cache", td_film_origin_name(m->film_origin));
    json_kv_number(&j, "table_ms", t->table_ms);
    json_end_object(&j);
    json_finish(&j);
}

static void print_summary(const columns *c, const td_model *m, const char *label)
{
    const td_film_table *t = &m->film;
    const int n = c->n;
    printf("tribodyn film: oil film along the path of contact (%s)\n", label);
    printf("  table      %d positions A..E, %d EHL nodes, ", n, t->nodes);
    if (m->params.ehl_domain == TD_EHL_DOMAIN_FLOODED)
        printf("flooded domain [%.4g, %.4g], ", t->X[0], t->X[t->nodes - 1]);
    if (t->increment > 0.0)
        printf("load increments of %.3g %%, ", 100.0 * t->increment);
    else
        printf("load derivatives, ");
    if (m->film_origin == TD_FILM_BUILT)
        printf("built in %.0f ms\n", t->table_ms);
    else
        printf("from the %s cache (built in %.0f ms)\n", td_film_origin_name(m->film_origin), t->table_ms);
    range hc = range_of(c->h_c_um, n), hm = range_of(c->h_min_um, n), pm = range_of(c->p_max_gpa, n);
    printf("  film       h_c %.4f..%.4f um, h_min %.4f..%.4f um, p_max %.3f..%.3f GPa (highest at s = %.3f mm)\n",
           hc.lo, hc.hi, hm.lo, hm.hi, pm.lo, pm.hi, c->s_mm[pm.at_hi]);
    range ko = range_of(c->k_o, n), kog = ratio_range(c->k_o, c->k_g, n), kmg = ratio_range(c->k_m, c->k_g, n);
    printf("  k_o        %.4g..%.4g N/m; k_o/k_g %.1f..%.1f; solved at %d positions, interpolated between "
           "(its estimated effect on k_m %.2g %%)\n",
           ko.lo, ko.hi, kog.lo, kog.hi, t->k_o_solved, 100.0 * t->k_o_error);
    double kg_mean = m->path.k_mean_n_per_m, km_mean = m->cycle.k_mean * m->scaling.k_ref_n_per_m;
    printf("  k_m/k_g    %.4f..%.4f per pair; mesh cycle mean %.4g N/m vs k_g %.4g N/m (%.2f %%)\n", kmg.lo, kmg.hi,
           km_mean, kg_mean, 100.0 * km_mean / kg_mean);
    const char *no_cg = "none (c_g = 0: model.mesh_damping_ratio is 0)";
    char t1[64], t2[64];
    range cno = range_of(c->c_no, n), cnog = ratio_range(c->c_no, c->c_g, n), dt = range_of(c->dt_s, n);
    printf("  c_no       %.4g..%.4g N s/m with dt %.3f..%.3f us; c_no/c_g %s\n", cno.lo, cno.hi, dt.lo * 1e6,
           dt.hi * 1e6, ratio_text(cnog, 1, no_cg, t1, sizeof t1));
    range cmg = ratio_range(c->c_m, c->c_g, n);
    printf("  c_m/c_g    %s\n", ratio_text(cmg, 4, no_cg, t1, sizeof t1));
    range cto = range_of(c->c_to, n), ctom = ratio_range(c->c_to, c->c_m, n);
    if (isfinite(ctom.hi))
        snprintf(t2, sizeof t2, "<= %.3g", ctom.hi);
    else
        snprintf(t2, sizeof t2, "none (c_m = 0 somewhere)");
    printf("  c_to       %.4g..%.4g N s/m, smallest at s = %.3f mm (pitch point %.3f mm); c_to/c_m %s\n", cto.lo,
           cto.hi, c->s_mm[cto.at_lo], m->gear.s_p_m * 1e3, t2);
    int bad = td_film_unconverged(t), invalid = td_film_invalid(t);
    if (bad)
        printf("  warning    %d positions did not converge (the converged column marks them)\n", bad);
    if (invalid)
        printf("  warning    %d positions have a film term that is not positive; the combined model leaves it "
               "out there\n",
               invalid);
}

int cmd_film(int argc, char **argv)
{
    td_cli cli = {.command = "film"};
    const char *csv = NULL;
    const cli_option opts[] = {{"csv", &csv, NULL, CLI_OUTPUT}, {0}};
    if (cli_parse(&cli, argc, argv, opts) != TD_EXIT_OK)
        return TD_EXIT_USAGE;
    if (cli.help) {
        usage();
        return TD_EXIT_OK;
    }
    td_params p;
    char label[PATH_MAX + 64];
    int rc = cli_load_params(&cli, &p, label, sizeof label);
    if (rc != TD_EXIT_OK)
        return rc;
    /* the model with every film term on: its cycle holds the combined means */
    td_error err;
    td_model_select(&p, "enhanced", NULL);
    cli_progress_state ps = {0};
    td_progress progress = {cli_progress, &ps};
    td_film_cache *cache = cli_film_cache(&cli, 0, &p);
    if (!cache)
        return TD_EXIT_FAIL;
    td_model m;
    td_status st = td_model_build(&m, &p, cache, &progress, &err);
    cli_progress_done(&ps);
    td_film_cache_free(cache);
    if (st != TD_OK) {
        cli_error(&cli, "%s", err.msg);
        return TD_EXIT_FAIL;
    }
    if (m.film_note[0])
        cli_error(&cli, "note: %s", m.film_note);
    columns c;
    if (!columns_fill(&c, &m)) {
        cli_error(&cli, "out of memory");
        td_model_free(&m);
        return TD_EXIT_FAIL;
    }
    rc = TD_EXIT_OK;
    if (csv && write_csv(csv, &c, &m, label, &err) != TD_OK) {
        cli_error(&cli, "%s", err.msg);
        rc = TD_EXIT_FAIL;
    }
    if (rc == TD_EXIT_OK) {
        if (cli.json)
            print_json(&c, &m);
        else
            print_summary(&c, &m, label);
    }
    columns_free(&c);
    td_model_free(&m);
    return rc;
}
