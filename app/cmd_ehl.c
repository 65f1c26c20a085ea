/* tribodyn ehl: one EHL line-contact solve at a point of the path of contact. */
#include <math.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "json.h"
#include "td_atomic.h"
#include "td_film.h"
#include "td_film_formulas.h"
#include "td_gear.h"

static void usage(void)
{
    puts("usage: tribodyn ehl [--at POINT] [options]\n"
         "\n"
         "Solves the EHL line contact (steady, Ree-Eyring, Roelands, Dowson-Higginson,\n"
         "elastic) of the tooth pair at one point of the path of contact, under the\n"
         "quasi-static load that pair carries there.\n"
         "\n"
         "options:\n"
         "  --at POINT               approach (A, start of contact), pitch (P), recession\n"
         "                           (E, end of contact) or s_mm=VALUE (mm from N1); default pitch\n"
         "  --newtonian              ignore the Eyring stress (lubricant.newtonian=on)\n"
         "  --nodes N                grid nodes (solver.ehl_nodes, default 961)\n"
         "  --csv FILE               write x_um, p_pa, h_um, X, P, H, tau_p_pa, tau_g_pa, u_mid_m_s\n"
         "  --json                   print one JSON object\n"
         "  --preset FILE, --set SECTION.KEY=VALUE, --help");
}

/* s along the LOA for --at, and a name for it */
static int parse_point(const td_cli *cli, const char *at, const td_gear *g, double *s, const char **label)
{
    /* a hair inside the path at A and E, so that the pair's zone is the one it is in */
    const double inside = 1e-9;
    if (strcmp(at, "approach") == 0 || strcmp(at, "A") == 0) {
        *s = g->s_a_m + inside;
        *label = "approach";
    } else if (strcmp(at, "pitch") == 0 || strcmp(at, "P") == 0) {
        *s = g->s_p_m;
        *label = "pitch";
    } else if (strcmp(at, "recession") == 0 || strcmp(at, "E") == 0) {
        *s = g->s_e_m - inside;
        *label = "recession";
    } else if (strncmp(at, "s_mm=", 5) == 0) {
        double v;
        td_error err;
        if (td_parse_decimal(at + 5, &v, &err) != TD_OK) {
            cli_error(cli, "--at %s: %s; expected a number of millimetres", at, err.msg);
            return TD_EXIT_USAGE;
        }
        *s = v * 1e-3;
        *label = "custom";
        if (!(*s >= g->s_a_m && *s <= g->s_e_m)) {
            cli_error(cli, "--at %s: the path of contact runs from A = %.4f mm to E = %.4f mm (from N1)", at,
                      g->s_a_m * 1e3, g->s_e_m * 1e3);
            return TD_EXIT_FAIL;
        }
    } else {
        cli_error(cli, "--at %s: expected approach, pitch, recession or s_mm=VALUE", at);
        return TD_EXIT_USAGE;
    }
    return TD_EXIT_OK;
}

static td_status write_csv(const char *path, const td_ehl_result *r, const char *label, double s,
                           const td_params *p, td_error *err)
{
    td_atomic_file af;
    td_status st = td_atomic_open(&af, path, err);
    if (st != TD_OK)
        return st;
    FILE *f = af.f;
    fprintf(f, "# tribodyn %s ehl\n# point=%s\n# s_mm=%.6f\n", TD_VERSION, label, s * 1e3);
    fprintf(f, "# load_n_per_m=%.10g\n# radius_mm=%.10g\n# u_entrain_m_s=%.10g\n# u_slide_m_s=%.10g\n",
            r->load_n_per_m, r->radius_m * 1e3, r->u_entrain_m_s, r->u_slide_m_s);
    fprintf(f, "# half_width_um=%.10g\n# p_hertz_gpa=%.10g\n# newtonian=%s\n# nodes=%d\n", r->half_width_m * 1e6,
            r->p_hertz_pa * 1e-9, p->newtonian ? "on" : "off", r->nodes);
    fprintf(f, "# columns: x [um], p [Pa], h [um], X = x/c, P = p/p_h, H = h R/c^2, surface shear stresses "
               "[Pa], mid-film speed [m/s]\n");
    fprintf(f, "x_um,p_pa,h_um,X,P,H,tau_p_pa,tau_g_pa,u_mid_m_s\n");
    for (int i = 0; i < r->nodes; i++)
        fprintf(f, "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", r->x_m[i] * 1e6, r->p_pa[i],
                r->h_m[i] * 1e6, r->X[i], r->P[i], r->H[i], r->tau_p_pa[i], r->tau_g_pa[i], r->u_mid_m_s[i]);
    return td_atomic_commit(&af, err);
}

typedef struct {
    double pan_hamrock_central, pan_hamrock_min, moes_central, dowson_higginson_min;
} film_formulas;

static film_formulas formulas(const td_ehl_case *c, const td_ehl_result *r)
{
    film_formulas f;
    double um = r->u_entrain_m_s, e = c->reduced_modulus_pa;
    f.pan_hamrock_central = td_pan_hamrock_central_m(c->load_n_per_m, c->radius_m, um, c->eta0_pa_s, c->alpha_per_pa, e);
    f.pan_hamrock_min = td_pan_hamrock_minimum_m(c->load_n_per_m, c->radius_m, um, c->eta0_pa_s, c->alpha_per_pa, e);
    f.dowson_higginson_min =
        td_dowson_higginson_minimum_m(c->load_n_per_m, c->radius_m, um, c->eta0_pa_s, c->alpha_per_pa, e);
    double u = c->eta0_pa_s * um / (e * c->radius_m);
    f.moes_central = td_moes_central(r->moes_m, r->moes_l) * sqrt(2.0 * u) * c->radius_m;
    return f;
}

static void print_json(const td_ehl_result *r, const td_ehl_case *c, const char *label, double s)
{
    film_formulas f = formulas(c, r);
    td_json j;
    json_init(&j, stdout);
    json_begin_object(&j);
    json_kv_string(&j, "point", label);
    json_kv_number(&j, "s_mm", s * 1e3);
    json_kv_bool(&j, "newtonian", isinf(c->tau0_pa));
    json_kv_number(&j, "h_central_um", r->h_central_m * 1e6);
    json_kv_number(&j, "h_min_um", r->h_min_m * 1e6);
    json_kv_number(&j, "x_h_min_um", r->x_h_min_m * 1e6);
    json_kv_number(&j, "p_max_gpa", r->p_max_pa * 1e-9);
    json_kv_number(&j, "x_p_max_um", r->x_p_max_m * 1e6);
    json_kv_number(&j, "spike_p_gpa", r->spike_p_pa * 1e-9);
    json_kv_number(&j, "spike_x_um", r->spike_x_m * 1e6);
    json_kv_number(&j, "load_n_per_m", r->load_n_per_m);
    json_kv_number(&j, "radius_mm", r->radius_m * 1e3);
    json_kv_number(&j, "u_entrain_m_s", r->u_entrain_m_s);
    json_kv_number(&j, "u_slide_m_s", r->u_slide_m_s);
    json_kv_number(&j, "half_width_um", r->half_width_m * 1e6);
    json_kv_number(&j, "p_hertz_gpa", r->p_hertz_pa * 1e-9);
    json_kv_number(&j, "moes_m", r->moes_m);
    json_kv_number(&j, "moes_l", r->moes_l);
    json_kv_number(&j, "traction_n_per_m", r->traction_n_per_m);
    json_kv_number(&j, "friction_coefficient", r->friction_coefficient);
    json_kv_number(&j, "pan_hamrock_central_um", f.pan_hamrock_central * 1e6);
    json_kv_number(&j, "pan_hamrock_min_um", f.pan_hamrock_min * 1e6);
    json_kv_number(&j, "moes_central_um", f.moes_central * 1e6);
    json_kv_number(&j, "dowson_higginson_min_um", f.dowson_higginson_min * 1e6);
    json_kv_int(&j, "nodes", r->nodes);
    json_kv_int(&j, "iterations", r->cycles);
    json_kv_number(&j, "residual", r->residual);
    json_kv_number(&j, "load_error", r->load_error);
    json_kv_bool(&j, "converged", r->converged);
    json_kv_number(&j, "solve_ms", r->solve_ms);
    json_end_object(&j);
    json_finish(&j);
}

static void print_summary(const td_ehl_result *r, const td_ehl_case *c, const char *label, double s)
{
    film_formulas f = formulas(c, r);
    printf("tribodyn ehl: %s point, s = %.4f mm from N1 (%s)\n", strcmp(label, "custom") == 0 ? "chosen" : label, s * 1e3,
           isinf(c->tau0_pa) ? "Newtonian" : "Ree-Eyring");
    printf("  contact   w = %.4g kN/m, R = %.4g mm, u_e = %.4g m/s, u_s = %.4g m/s\n", r->load_n_per_m * 1e-3,
           r->radius_m * 1e3, r->u_entrain_m_s, r->u_slide_m_s);
    printf("  Hertz     c = %.4g um, p_h = %.4g GPa, Moes M = %.3g, L = %.3g\n", r->half_width_m * 1e6,
           r->p_hertz_pa * 1e-9, r->moes_m, r->moes_l);
    printf("  film      h_c = %.4f um (Pan-Hamrock %.4f, Moes %.4f), h_min = %.4f um (Pan-Hamrock %.4f, "
           "Dowson-Higginson %.4f)\n",
           r->h_central_m * 1e6, f.pan_hamrock_central * 1e6, f.moes_central * 1e6, r->h_min_m * 1e6,
           f.pan_hamrock_min * 1e6, f.dowson_higginson_min * 1e6);
    printf("  pressure  p_max = %.4f GPa at x = %.1f um; most downstream peak %.4f GPa at %.1f um\n",
           r->p_max_pa * 1e-9, r->x_p_max_m * 1e6, r->spike_p_pa * 1e-9, r->spike_x_m * 1e6);
    printf("  traction  %.4g N/m on the pinion surface, coefficient %.4g\n", r->traction_n_per_m,
           r->friction_coefficient);
    printf("  solver    %d nodes, %d Newton iterations, residual %.2g, load error %.2g, %s, %.1f ms\n", r->nodes,
           r->cycles, r->residual, r->load_error, r->converged ? "converged" : "NOT CONVERGED", r->solve_ms);
}

int cmd_ehl(int argc, char **argv)
{
    td_cli cli = {.command = "ehl"};
    const char *at = "pitch", *csv = NULL, *nodes = NULL;
    bool newtonian = false;
    const cli_option opts[] = {
        {"at", &at, NULL, CLI_VALUE}, {"csv", &csv, NULL, CLI_OUTPUT}, {"nodes", &nodes, NULL, CLI_VALUE}, {"newtonian", NULL, &newtonian, CLI_VALUE}, {0}};
    if (cli_parse(&cli, argc, argv, opts) != TD_EXIT_OK)
        return TD_EXIT_USAGE;
    if (cli.help) {
        usage();
        return TD_EXIT_OK;
    }
    td_params p;
    char label_preset[PATH_MAX + 64];
    int rc = cli_load_params(&cli, &p, label_preset, sizeof label_preset);
    if (rc != TD_EXIT_OK)
        return rc;
    if (newtonian)
        p.newtonian = true;
    if (nodes && !cli_parse_int(&cli, "--nodes", nodes, 33, 16385, &p.ehl_nodes))
        return TD_EXIT_USAGE;

    td_error err;
    td_gear g;
    td_path path;
    if (td_gear_init(&g, &p, &err) != TD_OK || td_path_build(&path, &g, &p, &err) != TD_OK) {
        cli_error(&cli, "%s", err.msg);
        return TD_EXIT_FAIL;
    }
    double s;
    const char *label;
    rc = parse_point(&cli, at, &g, &s, &label);
    if (rc != TD_EXIT_OK) {
        td_path_free(&path);
        return rc;
    }
    td_ehl_case c;
    td_ehl_opts o;
    /* a flooded domain is the film table's, set by the lightest contact along the path */
    td_film_ehl_opts(&p, td_film_lightest_moes(&g, &path, &p), &o);
    td_ehl *solver = NULL;
    td_ehl_result r = {0}; /* r.nodes is read below even when no solve ran */
    td_status st = td_film_ehl_case(&g, &path, &p, s, -1, &c, &err);
    if (st == TD_OK && !(solver = td_ehl_create(&o, &err)))
        st = err.code;
    if (st == TD_OK)
        st = td_ehl_solve(solver, &c, TD_EHL_START_HERTZ, 0.0, &r, &err);
    rc = TD_EXIT_OK;
    if (st != TD_OK && !(st == TD_ERR_NOCONV && r.nodes > 0)) {
        cli_error(&cli, "%s", err.msg);
        rc = TD_EXIT_FAIL;
    } else {
        if (st == TD_ERR_NOCONV) {
            cli_error(&cli, "%s", err.msg); /* reported, and the result is marked converged = false */
            rc = TD_EXIT_FAIL;
        }
        bool csv_failed = csv && write_csv(csv, &r, label, s, &p, &err) != TD_OK;
        if (csv_failed) {
            cli_error(&cli, "%s", err.msg);
            rc = TD_EXIT_FAIL;
        } else if (cli.json) {
            print_json(&r, &c, label, s);
        } else {
            print_summary(&r, &c, label, s);
        }
    }
    td_ehl_free(solver);
    td_path_free(&path);
    return rc;
}
