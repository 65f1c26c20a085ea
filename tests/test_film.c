/* The oil film along the mesh cycle (Eqs. 23-28) and the enhanced model:
 * the paper's qualitative checklist for Figs 8 and 9, the load derivatives
 * as the limit of the paper's load increments, the table against the
 * previous method, one or two threads, the limits of the
 * enhanced model (film terms off, huge, each alone), the quasi-static
 * effect of the film stiffness on the dynamics, and the disk cache. The
 * tables use 241 EHL nodes (k_o within 2 % of 961 nodes) to stay quick. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "td_film_cache.h"
#include "td_pipeline.h"
#include "td_preset.h"

typedef struct {
    td_params p;
    td_gear g;
    td_path path;
    td_film_table t;
} fixture;

static fixture F;

static void quick_params(td_params *p)
{
    td_params_default(p);
    p->ehl_nodes = 241;
}

static void build_or_fail(fixture *f)
{
    td_error err;
    if (td_gear_init(&f->g, &f->p, &err) != TD_OK || td_path_build(&f->path, &f->g, &f->p, &err) != TD_OK ||
        td_film_table_build(&f->t, &f->g, &f->path, &f->p, NULL, &err) != TD_OK)
        fail_msg("film table: %s", err.msg);
}

static int setup(void **state)
{
    (void)state;
    quick_params(&F.p);
    td_error err;
    if (td_gear_init(&F.g, &F.p, &err) != TD_OK || td_path_build(&F.path, &F.g, &F.p, &err) != TD_OK ||
        td_film_table_build(&F.t, &F.g, &F.path, &F.p, NULL, &err) != TD_OK) {
        fprintf(stderr, "film table: %s\n", err.msg);
        return -1;
    }
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    td_film_table_free(&F.t);
    td_path_free(&F.path);
    return 0;
}

static double correlation(const double *a, const double *b, int n)
{
    double ma = 0, mb = 0, sab = 0, saa = 0, sbb = 0;
    for (int i = 0; i < n; i++) {
        ma += a[i] / n;
        mb += b[i] / n;
    }
    for (int i = 0; i < n; i++) {
        sab += (a[i] - ma) * (b[i] - mb);
        saa += (a[i] - ma) * (a[i] - ma);
        sbb += (b[i] - mb) * (b[i] - mb);
    }
    return sab / sqrt(saa * sbb);
}

/* MODEL-NOTES "What the figures must show", Figs 7-9 */
static void the_papers_checklist(void **state)
{
    (void)state;
    const td_film_table *t = &F.t;
    const td_path *path = &F.path;
    const int n = t->positions;
    assert_int_equal(n, path->grid.nodes);
    assert_int_equal(td_film_unconverged(t), 0);
    assert_int_equal(td_film_invalid(t), 0);
    int single_lo = -1, single_hi = -1, p_max_at = 0, c_to_min_at = 0;
    double worst_ko = HUGE_VAL, km_lo = HUGE_VAL, km_hi = 0, worst_cno = HUGE_VAL, cm_hi = 0, cto_hi = 0;
    for (int i = 0; i < n; i++) {
        int zone = td_pwgrid_node_zone(&path->grid, i);
        td_pair_coefficients pc;
        td_cycle_pair_enhanced(path, t, true, true, true, zone, t->s_m[i], &pc);
        worst_ko = fmin(worst_ko, pc.k_o / pc.k_g);
        km_lo = fmin(km_lo, pc.k / pc.k_g);
        km_hi = fmax(km_hi, pc.k / pc.k_g);
        worst_cno = fmin(worst_cno, pc.c_no / pc.c_g);
        cm_hi = fmax(cm_hi, pc.c_m / pc.c_g);
        cto_hi = fmax(cto_hi, pc.c_to / pc.c_m);
        if (path->pairs[i] == 1) {
            if (single_lo < 0)
                single_lo = i;
            single_hi = i;
        }
        if (t->p_max_pa[i] > t->p_max_pa[p_max_at])
            p_max_at = i;
        if (t->c_to[i] < t->c_to[c_to_min_at])
            c_to_min_at = i;
    }
    print_message("# k_o/k_g >= %.1f, k_m/k_g %.4f..%.4f, c_no/c_g >= %.1f, c_m/c_g <= %.4f, c_to/c_m <= %.3f\n",
                  worst_ko, km_lo, km_hi, worst_cno, cm_hi, cto_hi);
    /* Fig. 8: the film is far stiffer than the teeth */
    assert_true(worst_ko > 5.0);
    /* Fig. 9: in series the mesh is softer, by less than 10 % */
    assert_true(km_hi < 1.0);
    assert_true(km_lo > 0.9);
    /* Fig. 8, 9: c_no above c_g, so c_m below c_g */
    assert_true(worst_cno > 1.0);
    assert_true(cm_hi < 1.0);
    /* Fig. 9: c_to far below c_m, smallest in the single-tooth zone at the
     * pitch point (pure rolling: the sliding reverses there) */
    assert_true(cto_hi < 0.25);
    assert_true(single_lo > 0 && single_hi > single_lo);
    assert_true(c_to_min_at >= single_lo && c_to_min_at <= single_hi);
    assert_true(fabs(t->s_m[c_to_min_at] - F.g.s_p_m) < 0.1e-3);
    /* Fig. 7: the highest pressure in the single-tooth zone, where the pair
     * carries the whole load */
    assert_true(p_max_at >= single_lo && p_max_at <= single_hi);
    /* Fig. 8: k_o follows the load, and jumps with it at D and B */
    assert_true(correlation(t->k_o, path->load_n, n) > 0.8);
    assert_true(t->s_m[single_lo - 1] == t->s_m[single_lo]); /* the two sides of D */
    assert_true(t->k_o[single_lo] > 1.2 * t->k_o[single_lo - 1]);
    assert_true(t->s_m[single_hi + 1] == t->s_m[single_hi]); /* and of B */
    assert_true(t->k_o[single_hi] > 1.2 * t->k_o[single_hi + 1]);
    /* c_no comes with its compression time, the spacing of the march */
    for (int i = 0; i < n; i++)
        assert_true(t->dt_s[i] > 0.0 && t->dt_s[i] < 2.0 * (t->s_m[n - 1] - t->s_m[0]) / (n - 5) /
                                                           F.g.roll_speed_m_s);
}

static double max_relative_change(const double *a, const double *b, int n)
{
    double worst = 0.0;
    for (int i = 0; i < n; i++)
        worst = fmax(worst, fabs(a[i] / b[i] - 1.0));
    return worst;
}

static double median_relative_change(const double *a, const double *b, int n)
{
    double *d = malloc((size_t)n * sizeof *d);
    assert_non_null(d);
    for (int i = 0; i < n; i++)
        d[i] = fabs(a[i] / b[i] - 1.0);
    for (int i = 1; i < n; i++) /* insertion sort: a few hundred values */
        for (int k = i; k > 0 && d[k] < d[k - 1]; k--) {
            double t = d[k];
            d[k] = d[k - 1];
            d[k - 1] = t;
        }
    double m = d[n / 2];
    free(d);
    return m;
}

/* Eqs. (23)-(25) by finite load increments (a second nonlinear solve at
 * w + dw, the paper's definition) converge to the load derivatives of the
 * default table (one linear solve, the implicit function theorem) at
 * first order: halving the increment halves the difference, and the
 * Richardson extrapolation 2 v(dw/2) - v(dw) is the derivative. */
static void the_derivatives_are_the_small_increment_limit(void **state)
{
    (void)state;
    assert_true(F.p.film_increment == 0.0);
    fixture a, b;
    a.p = b.p = F.p;
    a.p.film_increment = 0.02;
    b.p.film_increment = 0.01;
    build_or_fail(&a);
    build_or_fail(&b);
    const int n = F.t.positions;
    double *rich = malloc((size_t)n * sizeof *rich);
    assert_non_null(rich);
    const double *tangent[] = {F.t.k_o, F.t.c_no, F.t.c_to};
    const double *inc2[] = {a.t.k_o, a.t.c_no, a.t.c_to}, *inc1[] = {b.t.k_o, b.t.c_no, b.t.c_to};
    const char *name[] = {"k_o", "c_no", "c_to"};
    for (int q = 0; q < 3; q++) {
        double d2 = median_relative_change(inc2[q], tangent[q], n), d1 = median_relative_change(inc1[q], tangent[q], n);
        for (int i = 0; i < n; i++)
            rich[i] = 2.0 * inc1[q][i] - inc2[q][i];
        double dr = median_relative_change(rich, tangent[q], n);
        print_message("# %-4s median |increment / derivative - 1|: 2 %% %.3f %%, 1 %% %.3f %%, Richardson %.3f %%\n",
                      name[q], 100 * d2, 100 * d1, 100 * dr);
        assert_true(d2 > 1e-4);      /* a finite increment is not the derivative */
        assert_true(d1 < 0.65 * d2); /* half the increment: closer to it */
        if (q < 2) {
            /* first order: half the difference; the extrapolated limit is the
             * derivative, to the noise of the rupture node moving (~0.5 % in
             * c_no on 241 nodes). c_to, a ratio of two increments whose
             * first-order errors partly cancel, converges faster. */
            assert_true(d1 > 0.3 * d2);
            assert_true(dr < 0.5 * d1);
        }
    }
    /* the film itself is the same march */
    assert_true(max_relative_change(a.t.h_c_m, F.t.h_c_m, n) < 1e-12);
    free(rich);
    td_film_table_free(&a.t);
    td_path_free(&a.path);
    td_film_table_free(&b.t);
    td_path_free(&b.path);
}

/* The table against tribodyn's previous method, which solved every position
 * of a steady march and two load increments per position with full
 * nonlinear solves (tests/data/film_reference_241x40.csv: that program's
 * output at 1 % and 0.5 % increments; its Richardson extrapolation is the
 * derivative it approximates). The new table shares neither the
 * derivatives (tangents), nor the k_o positions (interpolated), nor the
 * threads (march and derivatives apart). */
static void the_table_matches_the_previous_method(void **state)
{
    (void)state;
    char path[1024];
    const char *dir = getenv("TD_SOURCE_DIR");
    snprintf(path, sizeof path, "%s/tests/data/film_reference_241x40.csv", dir ? dir : TD_SOURCE_DIR);
    FILE *f = fopen(path, "r");
    if (!f)
        fail_msg("cannot open %s", path);
    fixture c;
    c.p = F.p;
    c.p.path_positions = 40;
    build_or_fail(&c);
    const int n = c.t.positions;
    double *want[3], *got[3] = {c.t.k_o, c.t.c_no, c.t.c_to};
    for (int q = 0; q < 3; q++) {
        want[q] = malloc((size_t)n * sizeof *want[q]);
        assert_non_null(want[q]);
    }
    char line[512];
    int rows = 0;
    while (fgets(line, sizeof line, f)) {
        double s, v[6];
        if (line[0] == '#' || sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &s, &v[0], &v[1], &v[2], &v[3], &v[4],
                                     &v[5]) != 7)
            continue;
        assert_true(rows < n);
        assert_true(fabs(s * 1e-3 - c.t.s_m[rows]) < 1e-8);
        for (int q = 0; q < 3; q++)
            want[q][rows] = 2.0 * v[2 * q + 1] - v[2 * q];
        rows++;
    }
    fclose(f);
    assert_int_equal(rows, n);
    const char *name[] = {"k_o", "c_no", "c_to"};
    const double median_tol[] = {0.005, 0.02, 0.01}, max_tol[] = {0.02, 0.08, 0.03};
    for (int q = 0; q < 3; q++) {
        double med = median_relative_change(got[q], want[q], n), worst = max_relative_change(got[q], want[q], n);
        print_message("# %-4s against the previous method: median %.3f %%, max %.3f %%\n", name[q], 100 * med,
                      100 * worst);
        assert_true(med < median_tol[q]);
        assert_true(worst < max_tol[q]);
        free(want[q]);
    }
    td_film_table_free(&c.t);
    td_path_free(&c.path);
}

static void one_thread_or_two_give_the_same_table(void **state)
{
    (void)state;
    fixture one;
    one.p = F.p;
    one.p.threads = 1;
    build_or_fail(&one);
    size_t bytes = td_film_table_block(F.t.positions, F.t.nodes) * sizeof(double);
    assert_memory_equal(one.t.s_m, F.t.s_m, bytes);
    assert_memory_equal(one.t.converged, F.t.converged, (size_t)F.t.positions);
    td_film_table_free(&one.t);
    td_path_free(&one.path);
}

static void cycles_or_fail(const td_film_table *film, const td_params *p, td_cycle *conv, td_cycle *enh,
                           td_scaling *sc)
{
    td_error err;
    td_scaling_init(sc, &F.g, &F.path, p);
    if (td_cycle_conventional(conv, &F.g, &F.path, sc, 512, &err) != TD_OK ||
        td_cycle_enhanced(enh, &F.g, &F.path, film, sc, p, 512, &err) != TD_OK)
        fail_msg("cycle: %s", err.msg);
    assert_int_equal(conv->grid.nodes, enh->grid.nodes);
}

static void switches_and_limits(void **state)
{
    (void)state;
    td_params p = F.p;
    td_cycle conv, enh;
    td_scaling sc;
    /* all three off: the conventional cycle, bit for bit */
    cycles_or_fail(&F.t, &p, &conv, &enh, &sc);
    assert_memory_equal(conv.k, enh.k, 4 * sizeof(double) * (size_t)conv.grid.nodes);
    td_cycle_free(&enh);

    /* each term alone moves its coefficient the way the physics says */
    p.film_stiffness = true;
    td_cycle_enhanced(&enh, &F.g, &F.path, &F.t, &sc, &p, 512, NULL);
    for (int i = 0; i < conv.grid.nodes; i++) {
        assert_true(enh.k[i] < conv.k[i] && enh.k[i] > 0.9 * conv.k[i]); /* softer in series */
        assert_true(enh.c[i] == conv.c[i]);
    }
    td_cycle_free(&enh);
    p.film_stiffness = false;
    p.normal_damping = true;
    td_cycle_enhanced(&enh, &F.g, &F.path, &F.t, &sc, &p, 512, NULL);
    for (int i = 0; i < conv.grid.nodes; i++) {
        assert_true(enh.c[i] < conv.c[i] && enh.c[i] > 0.9 * conv.c[i]);
        assert_true(enh.k[i] == conv.k[i]);
    }
    td_cycle_free(&enh);
    p.normal_damping = false;
    p.tangential_damping = true;
    td_cycle_enhanced(&enh, &F.g, &F.path, &F.t, &sc, &p, 512, NULL);
    for (int i = 0; i < conv.grid.nodes; i++) {
        /* mu c_to adds to the damping, a little (mu ~ 0.13, c_to << c_g) */
        assert_true(enh.c[i] > conv.c[i] && enh.c[i] < 1.05 * conv.c[i]);
        assert_true(enh.k[i] == conv.k[i]);
    }
    td_cycle_free(&enh);
    td_cycle_free(&conv);

    /* the oil-film terms made huge (rigid film, infinite normal damper, no
     * traction damping): the enhanced model tends to the conventional one */
    td_film_table rigid;
    assert_int_equal(td_film_table_copy(&rigid, &F.t, NULL), TD_OK);
    for (int i = 0; i < rigid.positions; i++) {
        rigid.k_o[i] *= 1e12;
        rigid.c_no[i] *= 1e12;
        rigid.c_to[i] *= 1e-12;
    }
    td_model_select(&p, "enhanced", NULL);
    cycles_or_fail(&rigid, &p, &conv, &enh, &sc);
    for (int i = 0; i < conv.grid.nodes; i++) {
        assert_true(fabs(enh.k[i] / conv.k[i] - 1.0) < 1e-9);
        assert_true(fabs(enh.c[i] / conv.c[i] - 1.0) < 1e-9);
    }
    td_run_opts o;
    td_run_opts_default(&o, &p);
    o.periods = 60;
    td_record rc, re;
    td_steady sc_, se;
    assert_int_equal(td_dynamics_run(&conv, &sc, &o, &rc, NULL, NULL), TD_OK);
    assert_int_equal(td_dynamics_run(&enh, &sc, &o, &re, NULL, NULL), TD_OK);
    assert_int_equal(td_analyse(&rc, 20, &sc_, NULL), TD_OK);
    assert_int_equal(td_analyse(&re, 20, &se, NULL), TD_OK);
    assert_true(fabs(se.mean_x - sc_.mean_x) < 1e-6);
    assert_true(fabs(se.pp_x - sc_.pp_x) < 1e-6);
    td_record_free(&rc);
    td_record_free(&re);
    td_cycle_free(&enh);
    td_cycle_free(&conv);
    td_film_table_free(&rigid);
}

/* Below resonance (omega_e = 0.24) the mean deflection is quasi-static,
 * x - 1 = F_m / k(t) on average: the film stiffness must raise it by the
 * ratio of the cycle means of 1/k. */
static void film_stiffness_softens_the_mesh_quasi_statically(void **state)
{
    (void)state;
    td_params p = F.p;
    p.film_stiffness = true;
    td_cycle conv, enh;
    td_scaling sc;
    cycles_or_fail(&F.t, &p, &conv, &enh, &sc);
    double inv_c = 0.0, inv_e = 0.0;
    for (int i = 0; i < conv.grid.nodes; i++) {
        inv_c += 1.0 / conv.k[i];
        inv_e += 1.0 / enh.k[i];
    }
    td_run_opts o;
    td_run_opts_default(&o, &p);
    o.periods = 100;
    td_record rc, re;
    td_steady s_c, s_e;
    assert_int_equal(td_dynamics_run(&conv, &sc, &o, &rc, NULL, NULL), TD_OK);
    assert_int_equal(td_dynamics_run(&enh, &sc, &o, &re, NULL, NULL), TD_OK);
    assert_int_equal(td_analyse(&rc, 40, &s_c, NULL), TD_OK);
    assert_int_equal(td_analyse(&re, 40, &s_e, NULL), TD_OK);
    double want = inv_e / inv_c, got = (s_e.mean_x - 1.0) / (s_c.mean_x - 1.0);
    print_message("# mean deflection ratio %.5f, quasi-static <1/k> ratio %.5f\n", got, want);
    assert_true(want > 1.01);
    assert_true(fabs(got / want - 1.0) < 0.005);
    td_record_free(&rc);
    td_record_free(&re);
    td_cycle_free(&enh);
    td_cycle_free(&conv);
}

/* presets/film-period-doubling.ini, the teaching case: from rest the
 * conventional model ends on a period-1 orbit and, with the film stiffness
 * on, the same start ends on a period-2 orbit of about twice the
 * peak-to-peak; the two dampings alone change neither. Checked on the
 * Poincare points themselves, not through the period detector. */
static void poincare_last(const td_run_result *r, int back, double *x)
{
    const td_record *rec = &r->rec;
    *x = rec->px[rec->poincare - 1 - back];
}

static void the_teaching_preset_changes_the_motion(void **state)
{
    (void)state;
    char path[1024];
    const char *dir = getenv("TD_SOURCE_DIR");
    snprintf(path, sizeof path, "%s/presets/film-period-doubling.ini", dir ? dir : TD_SOURCE_DIR);
    td_params base;
    td_error err;
    if (td_preset_load(path, &base, NULL, &err) != TD_OK)
        fail_msg("%s", err.msg);
    const char *models[] = {"conventional", "normal", "tangential", "stiffness", "enhanced"};
    double pp[5], step1[5], step2[5];
    for (int k = 0; k < 5; k++) {
        td_params p = base;
        td_model_select(&p, models[k], NULL);
        td_model m;
        td_run_result r;
        if (td_model_build(&m, &p, NULL, NULL, &err) != TD_OK || td_model_run(&m, &r, NULL, &err) != TD_OK)
            fail_msg("%s: %s", models[k], err.msg);
        /* over the last 20 mesh periods: the largest change from one
         * Poincare point to the next, and to the one after */
        step1[k] = step2[k] = 0.0;
        for (int j = 0; j < 20; j++) {
            double a, b, c;
            poincare_last(&r, j, &a);
            poincare_last(&r, j + 1, &b);
            poincare_last(&r, j + 2, &c);
            step1[k] = fmax(step1[k], fabs(a - b));
            step2[k] = fmax(step2[k], fabs(a - c));
        }
        pp[k] = r.steady.pp_x;
        print_message("# %-12s p-p %.4f, max |x_k - x_k-1| %.2e, max |x_k - x_k-2| %.2e\n", models[k], pp[k], step1[k],
                      step2[k]);
        td_run_result_free(&r);
        td_model_free(&m);
    }
    for (int k = 0; k < 3; k++) { /* conventional, normal, tangential: period-1 */
        assert_true(step1[k] < 1e-4);
        assert_true(fabs(pp[k] / pp[0] - 1.0) < 0.01);
    }
    for (int k = 3; k < 5; k++) { /* film stiffness, enhanced: period-2 */
        assert_true(step2[k] < 1e-4);
        assert_true(step1[k] > 0.5);
        assert_true(pp[k] > 1.5 * pp[0]);
    }
}

/* Eq. (23)'s film displacement, averaged over the Hertz zone or weighted
 * by the load each node carries: the same in the Hertzian limit (a heavy
 * load, Moes M about 60 at the pitch point: a parallel film over the zone
 * that carries the load), apart at Table 1's light loads (M = 1-3, the
 * load reaching far outside the Hertz zone). */
static void the_two_film_displacements(void **state)
{
    (void)state;
    double heavy_worst = 0.0, light_ratio = 0.0;
    for (int q = 0; q < 2; q++) {
        fixture hm, lw;
        hm.p = F.p;
        hm.p.path_positions = 40;
        if (q == 1)
            hm.p.torque_pinion_nm = 5000.0;
        lw.p = hm.p;
        lw.p.film_displacement = TD_FILM_LOAD_WEIGHTED;
        build_or_fail(&hm);
        build_or_fail(&lw);
        int count = 0;
        for (int i = 0; i < hm.t.positions; i++) {
            double r = lw.t.k_o[i] / hm.t.k_o[i];
            if (q == 1 && hm.path.pairs[i] == 1)
                heavy_worst = fmax(heavy_worst, fabs(r - 1.0));
            if (q == 0) {
                light_ratio += r;
                count++;
            }
        }
        if (q == 0)
            light_ratio /= count;
        td_film_table_free(&hm.t);
        td_path_free(&hm.path);
        td_film_table_free(&lw.t);
        td_path_free(&lw.path);
    }
    print_message("# load-weighted / Hertz-mean k_o: single zone at 5000 N m within %.2f %%; mean ratio at 250 N m "
                  "%.3f\n",
                  100 * heavy_worst, light_ratio);
    assert_true(heavy_worst < 0.05);
    assert_true(light_ratio < 0.85);
}

/* ---- the cache ---- */

static char tmpdir[256];

static void flip_byte(const char *path, long at)
{
    FILE *f = fopen(path, "r+b");
    assert_non_null(f);
    assert_int_equal(fseek(f, at, SEEK_SET), 0);
    int c = fgetc(f);
    assert_int_equal(fseek(f, at, SEEK_SET), 0);
    fputc(c ^ 0x40, f);
    fclose(f);
}

static long file_size(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (long)st.st_size : -1;
}

static void expect_unreadable(const char *path, const char *key, const char *why)
{
    td_film_table t;
    td_error err;
    assert_int_equal(td_film_table_read(&t, path, key, &err), TD_ERR_PARSE);
    if (!strstr(err.msg, why))
        fail_msg("expected '%s' in: %s", why, err.msg);
}

static void disk_format_round_trip_and_damage(void **state)
{
    (void)state;
    char path[400];
    snprintf(path, sizeof path, "%s/table.bin", tmpdir);
    td_error err;
    assert_int_equal(td_film_table_write(&F.t, path, &err), TD_OK);
    td_film_table back;
    assert_int_equal(td_film_table_read(&back, path, F.t.key, &err), TD_OK);
    assert_int_equal(back.positions, F.t.positions);
    assert_memory_equal(back.s_m, F.t.s_m, td_film_table_block(F.t.positions, F.t.nodes) * sizeof(double));
    assert_string_equal(back.key, F.t.key);
    td_film_table_free(&back);

    expect_unreadable(path, "another key", "other inputs");
    long size = file_size(path);
    flip_byte(path, size / 2); /* a bit of the data */
    expect_unreadable(path, F.t.key, "checksum");
    flip_byte(path, size / 2);
    flip_byte(path, 8); /* the format version */
    expect_unreadable(path, F.t.key, "format version");
    flip_byte(path, 8);
    flip_byte(path, 0); /* the magic */
    expect_unreadable(path, F.t.key, "not a tribodyn film table");
    flip_byte(path, 0);
    assert_int_equal(truncate(path, size - 100), 0);
    expect_unreadable(path, F.t.key, "truncated");
    unlink(path);
}

/* The flooded domain ([solver] ehl_domain = flooded): the same march on the
 * stretched grid of the lightest contact. The film thickens at the light
 * loads near A and E (the paper's domain starves them), a little at the
 * pitch point; in series with the teeth the mesh stiffness barely moves
 * (near A and E, where the flooded k_o is many times the paper's, by a few
 * per cent: k_o/k_g from about 20 to hundreds). */
static void flooded_domain_table(void **state)
{
    (void)state;
    fixture fl;
    fl.p = F.p;
    fl.p.ehl_domain = TD_EHL_DOMAIN_FLOODED;
    build_or_fail(&fl);
    const td_film_table *t = &fl.t, *u = &F.t;
    const int n = t->positions;
    assert_int_equal(n, u->positions);
    assert_int_equal(td_film_unconverged(t), 0);
    assert_int_equal(td_film_invalid(t), 0);
    td_ehl_opts o;
    td_film_ehl_opts(&fl.p, td_film_lightest_moes(&fl.g, &fl.path, &fl.p), &o);
    assert_int_equal(t->nodes, td_ehl_opts_nodes(&o));
    assert_true(t->X[0] == o.x_far && t->X[0] < -40.0);
    const int first = td_film_profile_first(t);
    assert_true(first > 0 && t->X[first] >= -4.5 && t->X[first - 1] < -4.5);
    assert_int_equal(td_film_profile_first(u), 0);
    assert_string_not_equal(t->key, u->key);
    double lo = HUGE_VAL, *km = calloc((size_t)n * 2, sizeof *km);
    if (!km) {
        fail_msg("out of memory");
        return;
    }
    double *one = km + n;
    int pitch = 0;
    for (int i = 0; i < n; i++) {
        lo = fmin(lo, t->h_c_m[i] / u->h_c_m[i]);
        if (fabs(t->s_m[i] - fl.g.s_p_m) < fabs(t->s_m[pitch] - fl.g.s_p_m))
            pitch = i;
        int zone = td_pwgrid_node_zone(&F.path.grid, i);
        td_pair_coefficients a, b;
        td_cycle_pair_enhanced(&fl.path, t, true, true, true, zone, t->s_m[i], &a);
        td_cycle_pair_enhanced(&F.path, u, true, true, true, zone, u->s_m[i], &b);
        km[i] = a.k;
        one[i] = b.k;
    }
    const double km_median = median_relative_change(km, one, n), km_max = max_relative_change(km, one, n);
    free(km);
    const double a_ratio = t->h_c_m[0] / u->h_c_m[0], p_ratio = t->h_c_m[pitch] / u->h_c_m[pitch],
                 e_ratio = t->h_c_m[n - 1] / u->h_c_m[n - 1];
    print_message("# flooded vs paper domain (%d vs %d nodes): h_c x %.4f at A, %.4f at P, %.4f at E (>= %.4f); "
                  "k_m changes by %.2f %% (median), %.2f %% at most\n",
                  t->nodes, u->nodes, a_ratio, p_ratio, e_ratio, lo, 100.0 * km_median, 100.0 * km_max);
    assert_true(lo > 1.0);
    assert_true(a_ratio > 1.05 && e_ratio > 1.05 && p_ratio > 1.02 && p_ratio < 1.07);
    assert_true(km_median < 0.01 && km_max < 0.05);
    td_film_table_free(&fl.t);
    td_path_free(&fl.path);
}

static void the_key_holds_what_the_table_depends_on(void **state)
{
    (void)state;
    char a[1024], b[1024];
    td_params p = F.p, q;
    td_film_key(&p, a, sizeof a);
    /* dynamics-only inputs and the switches: the same table */
    q = p;
    q.backlash_um *= 2;
    q.mesh_damping_ratio = 0.1;
    q.film_stiffness = q.normal_damping = q.tangential_damping = true;
    q.periods = 7;
    q.rtol = 1e-6;
    q.ste_amplitude_um = 3;
    q.threads = 1;
    td_film_key(&q, b, sizeof b);
    assert_string_equal(a, b);
    /* load, speed, lubricant, EHL grid, increment: another table */
    const size_t offsets[] = {offsetof(td_params, torque_pinion_nm), offsetof(td_params, speed_pinion_rpm),
                              offsetof(td_params, eta0_pa_s), offsetof(td_params, tau0_mpa),
                              offsetof(td_params, film_increment), offsetof(td_params, face_width_mm)};
    for (size_t k = 0; k < sizeof offsets / sizeof offsets[0]; k++) {
        q = p;
        *(double *)((char *)&q + offsets[k]) = 1.01 * *(double *)((char *)&q + offsets[k]) + 0.01;
        td_film_key(&q, b, sizeof b);
        assert_string_not_equal(a, b);
    }
    q = p;
    q.ehl_nodes = 481;
    td_film_key(&q, b, sizeof b);
    assert_string_not_equal(a, b);
    q = p;
    q.film_displacement = TD_FILM_LOAD_WEIGHTED;
    td_film_key(&q, b, sizeof b);
    assert_string_not_equal(a, b);
    /* the domain too; the paper's key is the one it was before the flooded
     * domain existed (its tables are the same, bit for bit) */
    q = p;
    q.ehl_domain = TD_EHL_DOMAIN_FLOODED;
    td_film_key(&q, b, sizeof b);
    assert_string_not_equal(a, b);
    assert_null(strstr(a, "domain"));
}

static void cache_memory_disk_and_rebuild(void **state)
{
    (void)state;
    /* a tiny table: this tests the cache, not the film */
    td_params p;
    td_params_default(&p);
    p.ehl_nodes = 121;
    p.path_positions = 40;
    td_gear g;
    td_path path;
    td_error err;
    assert_int_equal(td_gear_init(&g, &p, &err), TD_OK);
    assert_int_equal(td_path_build(&path, &g, &p, &err), TD_OK);
    char dir[400], file[1400], note[512];
    snprintf(dir, sizeof dir, "%s/cache/nested", tmpdir);
    td_film_cache *c = td_film_cache_create(dir, 2);
    assert_non_null(c);
    td_film_cache_path(c, &p, file, sizeof file);
    assert_true(strncmp(file, dir, strlen(dir)) == 0);

    td_film_table t;
    td_film_origin o;
    assert_int_equal(td_film_cache_get(c, &g, &path, &p, NULL, &t, &o, note, sizeof note, &err), TD_OK);
    assert_int_equal(o, TD_FILM_BUILT);
    assert_string_equal(note, "");
    assert_true(file_size(file) > 0);
    td_film_table first;
    assert_int_equal(td_film_table_copy(&first, &t, NULL), TD_OK);
    td_film_table_free(&t);
    /* the same cache: memory; a switch or the backlash does not matter */
    p.film_stiffness = true;
    p.backlash_um = 50;
    assert_int_equal(td_film_cache_get(c, &g, &path, &p, NULL, &t, &o, note, sizeof note, &err), TD_OK);
    assert_int_equal(o, TD_FILM_MEMORY);
    assert_memory_equal(t.s_m, first.s_m, td_film_table_block(first.positions, first.nodes) * sizeof(double));
    td_film_table_free(&t);
    td_film_cache_free(c);

    /* a new process (a new cache object): the disk */
    c = td_film_cache_create(dir, 2);
    assert_int_equal(td_film_cache_get(c, &g, &path, &p, NULL, &t, &o, note, sizeof note, &err), TD_OK);
    assert_int_equal(o, TD_FILM_DISK);
    assert_memory_equal(t.s_m, first.s_m, td_film_table_block(first.positions, first.nodes) * sizeof(double));
    td_film_table_free(&t);
    td_film_cache_free(c);

    /* a damaged file is noticed, rebuilt and replaced, never trusted */
    flip_byte(file, file_size(file) / 3);
    c = td_film_cache_create(dir, 2);
    assert_int_equal(td_film_cache_get(c, &g, &path, &p, NULL, &t, &o, note, sizeof note, &err), TD_OK);
    assert_int_equal(o, TD_FILM_BUILT);
    if (!strstr(note, "checksum"))
        fail_msg("expected the damage in the note: '%s'", note);
    assert_memory_equal(t.s_m, first.s_m, td_film_table_block(first.positions, first.nodes) * sizeof(double));
    td_film_table_free(&t);
    td_film_table check;
    assert_int_equal(td_film_table_read(&check, file, first.key, &err), TD_OK);
    td_film_table_free(&check);
    td_film_cache_free(c);

    /* other inputs: another file, and a build */
    p.torque_pinion_nm *= 0.9;
    char other[1400];
    c = td_film_cache_create(dir, 2);
    td_film_cache_path(c, &p, other, sizeof other);
    assert_string_not_equal(file, other);
    td_film_cache_free(c);
    td_film_table_free(&first);
    td_path_free(&path);
}

static int make_tmpdir(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/tribodyn-test-film-XXXXXX");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int remove_tmpdir(void **state)
{
    (void)state;
    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

/* ---- issue 13: numbers ---- */

/* film_increment is a numerical setting: within its range k_o must not
 * depend on it. At the range's ends and its middle (geometric), k_o stays
 * within 2 % of the load derivatives' (film_increment 0) at every position,
 * on the paper's grid (961 nodes; 40 positions keep it to about 2 s). The
 * first-order error of the increment grows with it: before, 0.5 was
 * accepted and moved k_o by 48 %. */
static void film_increment_range_leaves_k_o_flat(void **state)
{
    (void)state;
    const td_param_key *k = td_param_find("model", "film_increment");
    assert_non_null(k);
    const double lo = TD_FILM_INCREMENT_MIN, hi = k->max, inc[3] = {lo, sqrt(lo * hi), hi};
    fixture ref;
    td_params_default(&ref.p);
    ref.p.path_positions = 40;
    build_or_fail(&ref);
    double worst = 0.0;
    for (int q = 0; q < 3; q++) {
        fixture f;
        f.p = ref.p;
        f.p.film_increment = inc[q];
        td_error err;
        assert_int_equal(td_params_check_relations(&f.p, &err), TD_OK);
        assert_int_equal(td_param_check(k, inc[q], &err), TD_OK);
        build_or_fail(&f);
        assert_int_equal(f.t.positions, ref.t.positions);
        double dev = 0.0;
        for (int i = 0; i < f.t.positions; i++)
            if (ref.t.k_o[i] > 0.0 && f.t.k_o[i] > 0.0)
                dev = fmax(dev, fabs(f.t.k_o[i] / ref.t.k_o[i] - 1.0));
        print_message("# film_increment %.4g: k_o at most %.2f %% from the derivatives'\n", inc[q], 100 * dev);
        assert_true(dev < 0.02);
        worst = fmax(worst, dev);
        td_film_table_free(&f.t);
        td_path_free(&f.path);
    }
    assert_true(worst > 0.0); /* an increment is not the derivative: the comparison compares something */
    td_film_table_free(&ref.t);
    td_path_free(&ref.path);
    /* outside the range: refused, with the range */
    double v;
    td_error err;
    assert_int_equal(td_param_parse(k, "0.03", &v, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "[0, 0.02]"));
    td_params p;
    td_params_default(&p);
    p.film_increment = 1e-12;
    assert_int_equal(td_params_check_relations(&p, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "from 0.001 to 0.02"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(film_increment_range_leaves_k_o_flat),
        cmocka_unit_test(the_papers_checklist),
        cmocka_unit_test(the_derivatives_are_the_small_increment_limit),
        cmocka_unit_test(the_table_matches_the_previous_method),
        cmocka_unit_test(one_thread_or_two_give_the_same_table),
        cmocka_unit_test(switches_and_limits),
        cmocka_unit_test(film_stiffness_softens_the_mesh_quasi_statically),
        cmocka_unit_test(the_teaching_preset_changes_the_motion),
        cmocka_unit_test(the_two_film_displacements),
        cmocka_unit_test(flooded_domain_table),
        cmocka_unit_test(the_key_holds_what_the_table_depends_on),
        cmocka_unit_test_setup_teardown(disk_format_round_trip_and_damage, make_tmpdir, remove_tmpdir),
        cmocka_unit_test_setup_teardown(cache_memory_disk_and_rebuild, make_tmpdir, remove_tmpdir),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
