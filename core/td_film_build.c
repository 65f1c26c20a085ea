/* The film table: a tooth pair marched from A to E (td_film_table_build).
 *
 * The transient march gives the film and its profiles at every position.
 * From a copy of each of its states, the derivatives: c_no and c_to at
 * every position and k_o, which is smooth inside each contact zone, at a
 * few positions per zone, interpolated between them. The derivatives of
 * Eqs. (23)-(25) are load derivatives of the converged solutions
 * (film_increment = 0: one linear solve each, td_ehl_load_sensitivity) or
 * the paper's finite load increments (film_increment > 0: a second
 * nonlinear solve each). The march and the derivatives run on two threads
 * (the derivatives of a state while the march solves the next); the
 * arithmetic is the same on one. docs/model.md, section 6, gives the
 * readings and the measurements. */
#include "td_film.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

/* ---- where k_o is solved, and its interpolation ---- */

#define KO_MAX_PER_ZONE 33

/* How many of the m positions of a zone get a steady solve: about one in
 * ten, odd (every other one of them is also a set with both ends, which
 * gives the error estimate), at least 5, at most 33 (a polynomial of
 * degree 32 resolves anything the film does inside a zone). */
static int ko_count(int m)
{
    int k = (int)lround(m / 10.0);
    if (k % 2 == 0)
        k++;
    if (k < 5)
        k = 5;
    if (k > KO_MAX_PER_ZONE)
        k = KO_MAX_PER_ZONE;
    return k < m ? k : m;
}

/* The path nodes of zone z nearest to the Chebyshev-Lobatto points (both
 * ends included): the node set of a polynomial interpolant without the
 * Runge oscillation of equally spaced nodes. */
static int ko_nodes(const td_pwgrid *g, int z, int *idx)
{
    const int a = g->first[z], m = g->first[z + 1] - a, k = ko_count(m);
    for (int j = 0; j < k; j++) {
        int i = k == m ? j : (int)lround(0.5 * (1.0 - cos(M_PI * j / (k - 1))) * (m - 1));
        if (j > 0 && a + i <= idx[j - 1])
            i = idx[j - 1] - a + 1;
        idx[j] = a + i;
    }
    idx[k - 1] = a + m - 1;
    return k;
}

/* Barycentric interpolation through (x[j], v[j]), j = 0, step, 2 step, ...
 * < k, at xq. The weights 1 / prod (x_j - x_l) in units of the span. */
static double barycentric(const double *x, const double *v, int k, int step, double xq)
{
    const double span = x[k - 1] - x[0];
    double num = 0.0, den = 0.0;
    for (int j = 0; j < k; j += step) {
        double d = xq - x[j];
        if (fabs(d) <= 1e-12 * span)
            return v[j];
        double w = 1.0;
        for (int l = 0; l < k; l += step)
            if (l != j)
                w *= (x[j] - x[l]) / span;
        num += v[j] / (w * d);
        den += 1.0 / (w * d);
    }
    return num / den;
}

/* k_o at every node of zone z from its solved nodes: the polynomial
 * interpolant of the compliance 1/k_o, the quantity the solves give (the
 * film displacement per unit load) and the one that is smooth: k_o itself
 * can grow without bound where the film barely responds to the load (light
 * loads, the flooded domain), and the combined stiffness adds compliances
 * (Eq. 26). Returns the error estimate of the zone, as its effect on the
 * pair's combined stiffness k_m: the largest miss, at the left-out solved
 * nodes, of the interpolant through every other solved node (a coarser
 * interpolant than the one used, so an overestimate for a smooth
 * compliance), over the pair's combined compliance 1/k_g + 1/k_o. */
static double ko_interpolate(const td_pwgrid *g, const double *k_g, int z, const int *idx, int k, double *k_o)
{
    const int a = g->first[z], b = g->first[z + 1] - 1;
    if (k == b - a + 1 || k < 2)
        return 0.0;
    double x[KO_MAX_PER_ZONE] = {0}, cv[KO_MAX_PER_ZONE] = {0};
    for (int j = 0; j < k; j++) {
        x[j] = g->x[idx[j]];
        const double ko = k_o[idx[j]];
        cv[j] = isfinite(ko) ? 1.0 / ko : 0.0;
    }
    double miss = 0.0;
    if (k >= 5)
        for (int j = 1; j < k; j += 2)
            miss = fmax(miss, fabs(barycentric(x, cv, k, 2, x[j]) - cv[j]) / (1.0 / k_g[idx[j]] + cv[j]));
    for (int i = a, j = 0; i <= b; i++) {
        while (j + 1 < k && idx[j + 1] < i)
            j++;
        if (i == idx[j] || (j + 1 < k && i == idx[j + 1]))
            continue;
        const double c = barycentric(x, cv, k, 1, g->x[i]);
        k_o[i] = c != 0.0 ? 1.0 / c : HUGE_VAL;
    }
    return miss;
}

/* ---- Eqs. (23)-(25) from one solution ---- */

/* Mean and integral over the Hertz zone |x| <= c of v on the nodes x,
 * uniformly spaced there (a stretched inlet ends well before it). */
static double hertz_mean(const double *x, int n, double c, const double *v)
{
    double sum = 0.0;
    int count = 0;
    for (int i = 0; i < n; i++)
        if (fabs(x[i]) <= c) {
            sum += v[i];
            count++;
        }
    return count ? sum / count : 0.0;
}

/* The Hertz zone lies in the grid's uniform part (from node u on). */
static double hertz_integral(const double *x, int n, int u, double c, const double *v)
{
    const double dx = x[u + 1] - x[u];
    double sum = 0.0;
    for (int i = 0; i < n; i++)
        if (fabs(x[i]) <= c)
            sum += v[i] * dx;
    return sum;
}

/* The film terms of one position, as derivatives (tangent) or finite
 * differences (increment): film change per unit load over the Hertz zone,
 * shear stress and speed changes for c_to. */
typedef struct {
    double dh;     /* -mean_Hertz dh/dw: film closure per unit load, m per N/m */
    double dtau;   /* int_Hertz dtau/dw dx, Pa m per N/m */
    double du;     /* mean_Hertz du/dw, m/s per N/m */
} film_response;

/* A solve that gave a result, converged or not (non-convergence is
 * marked per position, not fatal). */
static bool solved(td_status st, const td_ehl_result *r)
{
    return st == TD_OK || (st == TD_ERR_NOCONV && r->nodes > 0);
}

/* The load each node carries, p over its cell (from the midpoint with the
 * node before to the midpoint with the node after): the weights of the
 * load-weighted film displacement. */
static void node_loads(const double *x, const double *p, int n, double *w)
{
    for (int i = 0; i < n; i++) {
        double lo = i > 0 ? 0.5 * (x[i - 1] + x[i]) : x[i], hi = i < n - 1 ? 0.5 * (x[i] + x[i + 1]) : x[i];
        w[i] = p[i] > 0.0 ? p[i] * (hi - lo) : 0.0;
    }
}

/* The film displacement of Eqs. (23)-(24) from the film change per node:
 * the Hertz-zone mean, or the mean weighted by the load each node carries
 * (the displacement whose product with the load is the work: w delta =
 * int p dh dx). */
static double displacement(td_film_displacement measure, const double *x, int n, double c, const double *loads,
                           const double *dh)
{
    if (measure != TD_FILM_LOAD_WEIGHTED)
        return hertz_mean(x, n, c, dh);
    double num = 0.0, den = 0.0;
    for (int i = 0; i < n; i++) {
        num += loads[i] * dh[i];
        den += loads[i];
    }
    return den > 0.0 ? num / den : 0.0;
}

/* Increment mode: from the solution r the solver holds, the solve at the
 * load raised by dw over r's domain (warm, time step dt from the same
 * previous level: 0 for steady), the solver then put back. The response is
 * r minus the increment, over dw, at the same nodes (the same domain). */
static td_status increment_response(td_ehl *solver, const td_ehl_case *c, const td_ehl_result *r, double dw,
                                    double dt, td_film_displacement measure, film_response *out, bool *ok,
                                    td_error *e)
{
    /* r lives in the solver's buffers, which the increment overwrites */
    const int n = r->nodes;
    double *base = malloc((size_t)n * 5 * sizeof *base);
    td_ehl_state *saved = td_ehl_state_save(solver);
    if (!base || !saved) {
        free(base);
        td_ehl_state_free(saved);
        return td_fail(e, TD_ERR_NOMEM, "out of memory in the film table");
    }
    double *x = base, *h = base + n, *tau = base + 2 * n, *u = base + 3 * n, *wl = base + 4 * n;
    const double c_half = r->half_width_m;
    memcpy(x, r->x_m, (size_t)n * sizeof *x);
    node_loads(r->x_m, r->p_pa, n, wl);
    memcpy(h, r->h_m, (size_t)n * sizeof *h);
    memcpy(u, r->u_mid_m_s, (size_t)n * sizeof *u);
    for (int i = 0; i < n; i++)
        tau[i] = 0.5 * (r->tau_p_pa[i] + r->tau_g_pa[i]);
    td_ehl_case ci = *c;
    ci.length_scale_m = c_half;
    ci.load_n_per_m += dw;
    td_ehl_result ri;
    td_status st = td_ehl_solve(solver, &ci, TD_EHL_START_WARM, dt, &ri, e);
    td_ehl_state_restore(solver, saved);
    td_ehl_state_free(saved);
    if (solved(st, &ri)) {
        *ok = st == TD_OK;
        /* the Hertz zone lies in the uniform part of the grid */
        double dh = 0.0, dtau = 0.0, du = 0.0, dx = x[r->uniform_from + 1] - x[r->uniform_from];
        int count = 0;
        for (int i = 0; i < n; i++)
            if (fabs(x[i]) <= c_half) {
                dh += h[i] - ri.h_m[i];
                dtau += (0.5 * (ri.tau_p_pa[i] + ri.tau_g_pa[i]) - tau[i]) * dx;
                du += ri.u_mid_m_s[i] - u[i];
                count++;
            }
        out->dh = count ? dh / count / dw : 0.0;
        if (measure == TD_FILM_LOAD_WEIGHTED) {
            double num = 0.0, den = 0.0;
            for (int i = 0; i < n; i++) {
                num += wl[i] * (h[i] - ri.h_m[i]);
                den += wl[i];
            }
            out->dh = den > 0.0 ? num / den / dw : 0.0;
        }
        out->dtau = dtau / dw;
        out->du = count ? du / count / dw : 0.0;
        st = TD_OK;
    }
    free(base);
    return st;
}

/* Tangent mode: the load derivative of the solution the solver holds. */
static td_status tangent_response(td_ehl *solver, double dt, td_film_displacement measure, film_response *out,
                                  td_error *e)
{
    td_ehl_sensitivity q;
    td_status st = td_ehl_load_sensitivity(solver, dt, &q, e);
    if (st != TD_OK)
        return st;
    out->dh = -displacement(measure, q.x_m, q.nodes, q.half_width_m, q.load_n_per_m, q.dh_dw);
    out->dtau = hertz_integral(q.x_m, q.nodes, q.uniform_from, q.half_width_m, q.dtau_mid_dw);
    out->du = hertz_mean(q.x_m, q.nodes, q.half_width_m, q.du_mid_dw);
    return TD_OK;
}

/* ---- the march and the derivatives ---- */

/* positions after a jump at D or B where the transient film is still far
 * from the steady one */
#define SQUEEZE_MEMORY 15
/* the order of the prediction of the next step of the march */
#define PREDICTION_ORDER 2
/* the march's EHL tolerance: the table changes by less than 1e-5 relative
 * against 1e-8 (docs/model.md, section 6) */
#define MARCH_TOLERANCE 1e-6

typedef struct {
    td_film_table *t;
    const td_gear *g;
    const td_path *path;
    const td_params *p;
    td_ehl *T;             /* the transient march */
    td_ehl *D, *S;         /* from its states: the damping, the steady solutions for k_o */
    bool S_solved;         /* S holds the steady solution of an earlier k_o node */
    td_ehl_state **state;  /* per position: the march's state, until its derivatives are done */
    pthread_mutex_t lock;
    pthread_cond_t more;
    int ready;             /* states made so far (guarded by lock) */
    bool march_over;       /* the march ended, finished or not (guarded by lock) */
    atomic_int cancel;
    atomic_int marched, derived;
    td_status march_status, derive_status;
    td_error march_err, derive_err;
    td_error last_noconv;  /* of the march */
    td_error last_noconv_d;
    unsigned char *ok_t;   /* per position: the march's solve converged */
    unsigned char *ok_d;   /* its damping solves converged */
    unsigned char *ok_s;   /* its k_o solves converged (1 where none) */
    unsigned char *is_ko;
} build;

static bool report(build *b, const td_progress *progress)
{
    if (!progress)
        return false;
    double f = (atomic_load(&b->marched) + atomic_load(&b->derived)) / (2.0 * b->path->grid.nodes);
    if (td_progress_report(progress, f, "oil film table")) {
        atomic_store(&b->cancel, 1);
        return true;
    }
    return false;
}

/* Time from the previous position; where the table repeats a position
 * (the two sides of D and B) the load jump is spread over the next
 * spacing; the first (steady) position has no compression time and gets
 * the next spacing as its dt for Eq. (24). */
static double position_dt(const td_path *path, double v, int i, bool for_damping)
{
    const int n = path->grid.nodes;
    const double *x = path->grid.x;
    if (i == 0)
        return for_damping && n > 1 ? (x[1] - x[0]) / v : 0.0;
    double ds = x[i] - x[i - 1];
    if (ds <= 0.0 && i + 1 < n)
        ds = x[i + 1] - x[i];
    return ds / v;
}

/* The prediction of the next step of the march from its last ones: of the
 * given order where the last order + 1 steps were all real steps (no
 * repeated position of D or B among them), else none. */
static int prediction(const td_pwgrid *g, int i, int order, double at[4])
{
    const double *x = g->x;
    for (int k = 1; k <= order + 1; k++)
        if (i - k < 0 || !(x[i - k + 1] > x[i - k]))
            return 0;
    for (int k = 0; k <= order + 1; k++)
        at[k] = x[i - k];
    return order;
}

static void publish(build *b, int ready, bool over)
{
    pthread_mutex_lock(&b->lock);
    if (ready >= 0)
        b->ready = ready;
    b->march_over = b->march_over || over;
    pthread_cond_broadcast(&b->more);
    pthread_mutex_unlock(&b->lock);
}

/* The march: each position a transient step from the previous one (the
 * first steady), its state kept for the derivatives. */
static void march(build *b, const td_progress *progress)
{
    td_film_table *t = b->t;
    const td_gear *g = b->g;
    const td_pwgrid *grid = &b->path->grid;
    const int n = grid->nodes, nodes = t->nodes;
    const double v = g->roll_speed_m_s;
    b->march_status = TD_OK;
    for (int i = 0; i < n; i++) {
        if (atomic_load(&b->cancel)) {
            b->march_status = TD_ERR_CANCELLED;
            break;
        }
        const double s = grid->x[i];
        td_ehl_case c;
        td_error e;
        if ((b->march_status = td_film_ehl_case(g, b->path, b->p, s, td_pwgrid_node_zone(grid, i), &c,
                                                &b->march_err)) != TD_OK)
            break;
        td_ehl_result r;
        double at[4];
        td_ehl_predict(b->T, prediction(grid, i, PREDICTION_ORDER, at), at);
        td_status st = td_ehl_solve(b->T, &c, i == 0 ? TD_EHL_START_HERTZ : TD_EHL_START_WARM,
                                    position_dt(b->path, v, i, false), &r, &e);
        if (!solved(st, &r)) {
            b->march_status = td_fail(&b->march_err, st, "film table, position %d (s = %.4f mm): %s", i, s * 1e3,
                                      e.msg);
            break;
        }
        b->ok_t[i] = st == TD_OK;
        if (st != TD_OK)
            b->last_noconv = e;
        t->s_m[i] = s;
        t->dt_s[i] = position_dt(b->path, v, i, true);
        t->h_c_m[i] = r.h_central_m;
        t->h_min_m[i] = r.h_min_m;
        t->p_max_pa[i] = r.p_max_pa;
        t->spike_x_m[i] = r.spike_x_m;
        t->traction_n[i] = r.traction_n_per_m * g->face_width_m;
        t->half_width_m[i] = r.half_width_m;
        t->p_hertz_pa[i] = r.p_hertz_pa;
        t->radius_m[i] = r.radius_m;
        if (i == 0)
            memcpy(t->X, r.X, (size_t)nodes * sizeof *t->X);
        memcpy(t->P + (size_t)i * nodes, r.P, (size_t)nodes * sizeof *t->P);
        memcpy(t->H + (size_t)i * nodes, r.H, (size_t)nodes * sizeof *t->H);
        /* the march starts steady: the film it had before is that steady
         * film, and its damping is that of a step of the next spacing */
        if (i == 0)
            td_ehl_commit(b->T);
        if (!(b->state[i] = td_ehl_state_save(b->T))) {
            b->march_status = td_fail(&b->march_err, TD_ERR_NOMEM, "out of memory for the film table");
            break;
        }
        td_ehl_commit(b->T);
        atomic_store(&b->marched, i + 1);
        publish(b, i + 1, false);
        if (report(b, progress)) {
            b->march_status = TD_ERR_CANCELLED;
            break;
        }
    }
    publish(b, -1, true);
}

/* k_o at position i (Eq. 23 over the same physical domain): the steady
 * solution started from the march's transient one (close to it but for
 * the squeeze), then its load derivative or increment. */
static td_status stiffness_at(build *b, int i, const td_ehl_case *c, bool *ok, td_error *e)
{
    /* shortly after D or B the transient film is far from steady: there
     * the steady solution of the last k_o node (the other side of the
     * jump, or a few positions back) is the better start */
    bool after_jump = false;
    for (int j = i; j > i - SQUEEZE_MEMORY && j > 0; j--)
        after_jump = after_jump || b->path->grid.x[j] <= b->path->grid.x[j - 1];
    if (!(after_jump && b->S_solved))
        td_ehl_state_restore(b->S, b->state[i]);
    b->S_solved = true;
    td_ehl_result r;
    td_status st = td_ehl_solve(b->S, c, TD_EHL_START_WARM, 0.0, &r, e);
    if (!solved(st, &r))
        return st;
    *ok = st == TD_OK;
    film_response f = {0};
    const double increment = b->p->film_increment;
    if (increment > 0.0) {
        bool inc_ok = true;
        st = increment_response(b->S, c, &r, c->load_n_per_m * increment, 0.0, b->p->film_displacement, &f,
                                &inc_ok, e);
        *ok = *ok && inc_ok;
    } else
        st = tangent_response(b->S, 0.0, b->p->film_displacement, &f, e);
    if (st != TD_OK)
        return st;
    b->t->k_o[i] = f.dh != 0.0 ? b->g->face_width_m / f.dh : HUGE_VAL;
    return TD_OK;
}

/* The derivatives at position i from the march's state there: c_no (Eq.
 * 24) = B dw / mean(dh_dot), dh_dot = dh / dt, and c_to (Eq. 25) from the
 * shear stress and speed at mid-film, both of the step at w + dw from the
 * same previous film; k_o where it is solved. */
static td_status derive_at(build *b, int i, td_error *e)
{
    td_film_table *t = b->t;
    const double B = b->g->face_width_m, dt = t->dt_s[i], increment = b->p->film_increment;
    td_ehl_case c;
    td_status st = td_film_ehl_case(b->g, b->path, b->p, b->path->grid.x[i], td_pwgrid_node_zone(&b->path->grid, i),
                                    &c, e);
    if (st != TD_OK)
        return st;
    td_ehl_state_restore(b->D, b->state[i]);
    film_response f = {0};
    bool ok = true;
    if (increment > 0.0) {
        /* the base profiles: the march's step again, from its own solution */
        td_ehl_result r;
        st = td_ehl_solve(b->D, &c, TD_EHL_START_WARM, i == 0 ? 0.0 : dt, &r, e);
        if (!solved(st, &r))
            return td_fail(e, st, "damping at position %d: %s", i, e->msg);
        ok = st == TD_OK;
        bool inc_ok = true;
        st = increment_response(b->D, &c, &r, c.load_n_per_m * increment, dt, b->p->film_displacement, &f,
                                &inc_ok, e);
        ok = ok && inc_ok;
    } else
        st = tangent_response(b->D, dt, b->p->film_displacement, &f, e);
    if (st != TD_OK)
        return td_fail(e, st, "damping at position %d (s = %.4f mm): %s", i, b->path->grid.x[i] * 1e3, e->msg);
    t->c_no[i] = f.dh != 0.0 ? B * dt / f.dh : HUGE_VAL;
    t->c_to[i] = f.du != 0.0 ? fabs(B * f.dtau) / fabs(f.du) : 0.0;
    b->ok_d[i] = ok;
    if (b->is_ko[i]) {
        bool kok = true;
        st = stiffness_at(b, i, &c, &kok, e);
        if (st != TD_OK)
            return td_fail(e, st, "stiffness at position %d (s = %.4f mm): %s", i, b->path->grid.x[i] * 1e3, e->msg);
        b->ok_s[i] = kok;
    }
    if (!ok || !b->ok_s[i])
        b->last_noconv_d = *e;
    return TD_OK;
}

/* The derivatives, position after position as the march makes them. */
static void derive(build *b, const td_progress *progress)
{
    const int n = b->path->grid.nodes;
    b->derive_status = TD_OK;
    for (int i = 0; i < n; i++) {
        pthread_mutex_lock(&b->lock);
        while (b->ready <= i && !b->march_over)
            pthread_cond_wait(&b->more, &b->lock);
        bool have = b->ready > i;
        pthread_mutex_unlock(&b->lock);
        if (!have || atomic_load(&b->cancel)) {
            b->derive_status = TD_ERR_CANCELLED; /* the march's status says why */
            return;
        }
        td_error e = {0};
        if ((b->derive_status = derive_at(b, i, &e)) != TD_OK) {
            b->derive_err = e;
            atomic_store(&b->cancel, 1);
            return;
        }
        td_ehl_state_free(b->state[i]);
        b->state[i] = NULL;
        atomic_store(&b->derived, i + 1);
        if (report(b, progress)) {
            b->derive_status = TD_ERR_CANCELLED;
            return;
        }
    }
}

static void *march_thread(void *arg)
{
    march(arg, NULL);
    return NULL;
}

static int worker_threads(const td_params *p)
{
    if (p->threads > 0)
        return p->threads;
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    return cores > 1 ? 2 : 1;
}

td_status td_film_table_build(td_film_table *t, const td_gear *g, const td_path *path, const td_params *p,
                              const td_progress *progress, td_error *err)
{
    double t0 = td_now_ms();
    const int n = path->grid.nodes;
    /* one grid for the whole march (the squeeze term maps the previous
     * film node by node): a flooded domain is set by the lightest contact */
    td_ehl_opts o;
    td_film_ehl_opts(p, p->ehl_domain == TD_EHL_DOMAIN_FLOODED ? td_film_lightest_moes(g, path, p) : 0.0, &o);
    o.tol = fmax(o.tol, MARCH_TOLERANCE);
    td_status st = td_film_table_alloc(t, n, td_ehl_opts_nodes(&o), err);
    if (st != TD_OK)
        return st;
    t->increment = p->film_increment;
    td_film_key(p, t->key, sizeof t->key);
    build b = {.t = t, .g = g, .path = path, .p = p};
    atomic_init(&b.cancel, 0);
    atomic_init(&b.marched, 0);
    atomic_init(&b.derived, 0);
    pthread_mutex_init(&b.lock, NULL);
    pthread_cond_init(&b.more, NULL);
    b.ok_t = calloc((size_t)n * 4, 1);
    b.state = calloc((size_t)n, sizeof(td_ehl_state *));
    int ko_idx[TD_PW_MAX_ZONES][KO_MAX_PER_ZONE], ko_k[TD_PW_MAX_ZONES];
    /* solvers are made here, on one thread: FFTW plans them */
    if (!b.ok_t || !b.state)
        st = td_fail(err, TD_ERR_NOMEM, "out of memory for the film table");
    else if (!(b.T = td_ehl_create(&o, err)) || !(b.D = td_ehl_create(&o, err)) || !(b.S = td_ehl_create(&o, err)))
        st = err ? err->code : TD_ERR_NOMEM;
    if (st == TD_OK) {
        b.ok_d = b.ok_t + n;
        b.ok_s = b.ok_t + 2 * n;
        b.is_ko = b.ok_t + 3 * n;
        memset(b.ok_s, 1, (size_t)n);
        for (int z = 0; z < path->grid.zones; z++) {
            ko_k[z] = ko_nodes(&path->grid, z, ko_idx[z]);
            for (int j = 0; j < ko_k[z]; j++)
                b.is_ko[ko_idx[z][j]] = 1;
        }
        pthread_t thread;
        bool threaded = worker_threads(p) >= 2 && pthread_create(&thread, NULL, march_thread, &b) == 0;
        if (!threaded)
            march(&b, progress);
        derive(&b, progress);
        if (threaded) {
            if (b.derive_status != TD_OK)
                atomic_store(&b.cancel, 1);
            pthread_join(thread, NULL);
        }
        if (b.march_status != TD_OK) {
            st = b.march_status;
            if (err && st != TD_ERR_CANCELLED)
                *err = b.march_err;
        } else if (b.derive_status != TD_OK) {
            st = b.derive_status;
            if (err && st != TD_ERR_CANCELLED)
                *err = b.derive_err;
        }
        if (st == TD_OK && atomic_load(&b.cancel))
            st = TD_ERR_CANCELLED;
        if (st == TD_ERR_CANCELLED)
            td_fail(err, TD_ERR_CANCELLED, "film table cancelled");
    }
    if (st == TD_OK) {
        t->k_o_error = 0.0;
        t->k_o_solved = 0;
        int converged = 0;
        for (int z = 0; z < path->grid.zones; z++) {
            t->k_o_error = fmax(t->k_o_error, ko_interpolate(&path->grid, path->k_g, z, ko_idx[z], ko_k[z], t->k_o));
            t->k_o_solved += ko_k[z];
            bool zone_ok = true;
            for (int j = 0; j < ko_k[z]; j++)
                zone_ok = zone_ok && b.ok_s[ko_idx[z][j]];
            for (int i = path->grid.first[z]; i < path->grid.first[z + 1]; i++) {
                t->converged[i] = b.ok_t[i] && b.ok_d[i] && zone_ok;
                converged += t->converged[i];
            }
        }
        if (converged == 0)
            st = td_fail(err, TD_ERR_NOCONV, "film table: no position converged (%s)",
                         b.last_noconv.msg[0] ? b.last_noconv.msg : b.last_noconv_d.msg);
    }
    for (int i = 0; b.state && i < n; i++)
        td_ehl_state_free(b.state[i]);
    free(b.state);
    td_ehl_free(b.T);
    td_ehl_free(b.D);
    td_ehl_free(b.S);
    free(b.ok_t);
    pthread_mutex_destroy(&b.lock);
    pthread_cond_destroy(&b.more);
    if (st != TD_OK) {
        td_film_table_free(t);
        return st;
    }
    t->table_ms = td_now_ms() - t0;
    return TD_OK;
}
