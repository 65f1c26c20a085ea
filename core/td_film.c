#include "td_film.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/mman.h>
#include <unistd.h>

void td_film_ehl_opts(const td_params *p, td_ehl_opts *o)
{
    td_ehl_opts_default(o);
    o->nodes = p->ehl_nodes;
    o->x_in = p->ehl_inlet;
    o->x_out = p->ehl_outlet;
}

td_status td_film_ehl_case(const td_gear *g, const td_path *path, const td_params *p, double s_m,
                           int zone, td_ehl_case *c, td_error *err)
{
    if (!(s_m >= g->s_a_m && s_m <= g->s_e_m))
        return td_fail(err, TD_ERR_INVALID,
                       "s = %.4f mm is outside the path of contact [%.4f, %.4f] mm (A to E, from N1)",
                       s_m * 1e3, g->s_a_m * 1e3, g->s_e_m * 1e3);
    if (zone < 0)
        zone = td_pwgrid_zone(&path->grid, s_m);
    td_kinematics k;
    td_gear_kinematics(g, s_m, &k);
    c->load_n_per_m = td_path_eval(path, path->load_n, path->dload_n, zone, s_m) / g->face_width_m;
    c->radius_m = k.radius_m;
    c->u_p_m_s = k.u_m_s[0];
    c->u_g_m_s = k.u_m_s[1];
    c->reduced_modulus_pa = p->reduced_modulus_gpa * 1e9;
    c->eta0_pa_s = p->eta0_pa_s;
    c->alpha_per_pa = p->alpha_per_pa;
    c->tau0_pa = p->newtonian ? HUGE_VAL : p->tau0_mpa * 1e6;
    c->rho0_kg_m3 = p->oil_density_kg_m3;
    c->viscosity = TD_VISCOSITY_ROELANDS;
    c->density = TD_DENSITY_DOWSON_HIGGINSON;
    c->rigid = false;
    c->length_scale_m = 0.0;
    return TD_OK;
}

void td_film_key(const td_params *p, char *key, size_t size)
{
    /* %.17g: exact; any change of these inputs is a different table, and
     * so is a change of the code that computes it (TD_FILM_ALGORITHM) */
    snprintf(key, size,
             "film=%d tribodyn=%s z=%d,%d m=%.17g a=%.17g ha=%.17g hf=%.17g rf=%.17g x=%.17g,%.17g b=%.17g "
             "E=%.17g nu=%.17g "
             "bore=%.17g,%.17g stiff=%d T=%.17g n=%.17g eta0=%.17g alpha=%.17g tau0=%.17g newt=%d rho0=%.17g "
             "pos=%d nodes=%d in=%.17g out=%.17g inc=%.17g",
             TD_FILM_ALGORITHM, TD_VERSION, p->teeth_pinion, p->teeth_gear, p->module_mm, p->pressure_angle_deg,
             p->addendum_coefficient,
             p->dedendum_coefficient, p->root_radius_coefficient, p->profile_shift_pinion,
             p->profile_shift_gear, p->face_width_mm, p->reduced_modulus_gpa, p->poisson_ratio,
             p->bore_radius_pinion_mm, p->bore_radius_gear_mm, (int)p->mesh_stiffness, p->torque_pinion_nm,
             p->speed_pinion_rpm, p->eta0_pa_s, p->alpha_per_pa, p->tau0_mpa, (int)p->newtonian,
             p->oil_density_kg_m3, p->path_positions, p->ehl_nodes, p->ehl_inlet, p->ehl_outlet,
             p->film_increment);
}

size_t td_film_table_block(int positions, int nodes)
{
    size_t n = (size_t)positions;
    return n * 14 + (size_t)nodes + 2 * n * (size_t)nodes;
}

td_status td_film_table_alloc(td_film_table *t, int positions, int nodes, td_error *err)
{
    memset(t, 0, sizeof *t);
    t->positions = positions;
    t->nodes = nodes;
    size_t n = (size_t)positions;
    /* megabytes, filled at once: map them prefaulted (one kernel call, not a
     * page fault per 4 KiB, which costs more than the copy in a VM) */
    size_t bytes = td_film_table_block(positions, nodes) * sizeof *t->s_m;
    void *block = mmap(NULL, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_POPULATE, -1, 0);
    t->s_m = block == MAP_FAILED ? NULL : block;
    t->block_bytes = block == MAP_FAILED ? 0 : bytes;
    t->converged = calloc(n, 1);
    if (!t->s_m || !t->converged) {
        td_film_table_free(t);
        return td_fail(err, TD_ERR_NOMEM, "out of memory for the film table (%d positions)", positions);
    }
    double **fields[] = {&t->dt_s, &t->k_o, &t->c_no, &t->c_to, &t->h_c_m, &t->h_min_m, &t->p_max_pa,
                         &t->spike_x_m, &t->traction_n, &t->half_width_m, &t->p_hertz_pa, &t->radius_m};
    for (size_t f = 0; f < sizeof fields / sizeof fields[0]; f++)
        *fields[f] = t->s_m + (f + 1) * n;
    t->X = t->s_m + 14 * n;
    t->P = t->X + nodes;
    t->H = t->P + n * (size_t)nodes;
    return TD_OK;
}

void td_film_table_free(td_film_table *t)
{
    if (t->s_m)
        munmap(t->s_m, t->block_bytes);
    free(t->converged);
    t->s_m = NULL;
    t->converged = NULL;
    t->positions = 0;
}

void td_film_eval(const td_film_table *t, const td_pwgrid *grid, int zone, double s, double *k_o, double *c_no,
                  double *c_to)
{
    const int a = grid->first[zone], b = grid->first[zone + 1] - 1;
    double u = (s - grid->x[a]) * grid->inv_h[zone];
    int i = (int)floor(u);
    if (i < 0)
        i = 0;
    if (i > b - a - 1)
        i = b - a - 1;
    double w = u - i;
    if (w < 0.0)
        w = 0.0;
    if (w > 1.0)
        w = 1.0;
    i += a;
    *k_o = (1.0 - w) * t->k_o[i] + w * t->k_o[i + 1];
    *c_no = (1.0 - w) * t->c_no[i] + w * t->c_no[i + 1];
    *c_to = (1.0 - w) * t->c_to[i] + w * t->c_to[i + 1];
}

int td_film_invalid(const td_film_table *t)
{
    int n = 0;
    for (int i = 0; i < t->positions; i++)
        n += !(t->k_o[i] > 0.0 && isfinite(t->k_o[i]) && t->c_no[i] > 0.0 && isfinite(t->c_no[i]) &&
               t->c_to[i] >= 0.0 && isfinite(t->c_to[i]));
    return n;
}

int td_film_unconverged(const td_film_table *t)
{
    int n = 0;
    for (int i = 0; i < t->positions; i++)
        n += !t->converged[i];
    return n;
}


/* Linear interpolation of v (over ascending x, n points) at xq; 0 outside. */
static double lerp(const double *x, const double *v, int n, double xq, bool *inside)
{
    if (xq < x[0] || xq > x[n - 1]) {
        *inside = false;
        return 0.0;
    }
    *inside = true;
    double h = (x[n - 1] - x[0]) / (n - 1); /* the EHL grid is uniform */
    int i = (int)((xq - x[0]) / h);
    if (i >= n - 1)
        i = n - 2;
    double t = (xq - x[i]) / (x[i + 1] - x[i]);
    return (1.0 - t) * v[i] + t * v[i + 1];
}

/* The base solution's profiles, copied before the increment solve
 * overwrites the solver's buffers. */
typedef struct {
    int n;
    double *x, *h, *tau_mid, *u;
    double c;
} profile;

static td_status profile_alloc(profile *b, int n, td_error *err)
{
    b->n = n;
    b->x = malloc((size_t)n * 4 * sizeof *b->x);
    if (!b->x)
        return td_fail(err, TD_ERR_NOMEM, "out of memory");
    b->h = b->x + n;
    b->tau_mid = b->x + 2 * n;
    b->u = b->x + 3 * n;
    return TD_OK;
}

static void profile_copy(profile *b, const td_ehl_result *r)
{
    memcpy(b->x, r->x_m, (size_t)b->n * sizeof *b->x);
    memcpy(b->h, r->h_m, (size_t)b->n * sizeof *b->h);
    for (int i = 0; i < b->n; i++)
        b->tau_mid[i] = 0.5 * (r->tau_p_pa[i] + r->tau_g_pa[i]);
    memcpy(b->u, r->u_mid_m_s, (size_t)b->n * sizeof *b->u);
    b->c = r->half_width_m;
}

/* Mean over the base solution's Hertz zone |x| <= c of (base - other),
 * the other solution interpolated to the same physical x. */
static double mean_film_drop(const profile *b, const td_ehl_result *o)
{
    double dh = 0.0;
    int count = 0;
    for (int i = 0; i < b->n; i++) {
        if (fabs(b->x[i]) > b->c)
            continue;
        bool inside;
        double h = lerp(o->x_m, o->h_m, o->nodes, b->x[i], &inside);
        if (inside) {
            dh += b->h[i] - h;
            count++;
        }
    }
    return count ? dh / count : 0.0;
}

/* Tangential damping, Eq. (25): the increments of the shear stress and of
 * the fluid speed at the same (x, z), z = h/2 (the mid-film stress is the
 * mean of the two surface stresses), over the Hertz zone:
 * c_to = |B int dtau dx| / |mean du|. */
static double tangential_damping(const profile *b, const td_ehl_result *inc, double face_m)
{
    double dtau = 0.0, du = 0.0, dx = b->x[1] - b->x[0];
    int count = 0;
    for (int i = 0; i < b->n; i++) {
        if (fabs(b->x[i]) > b->c)
            continue;
        bool in_p, in_g, in_u;
        double tp = lerp(inc->x_m, inc->tau_p_pa, inc->nodes, b->x[i], &in_p);
        double tg = lerp(inc->x_m, inc->tau_g_pa, inc->nodes, b->x[i], &in_g);
        double u = lerp(inc->x_m, inc->u_mid_m_s, inc->nodes, b->x[i], &in_u);
        if (!in_p)
            continue;
        dtau += (0.5 * (tp + tg) - b->tau_mid[i]) * dx;
        du += u - b->u[i];
        count++;
    }
    if (!count || du == 0.0)
        return 0.0;
    return fabs(face_m * dtau) / fabs(du / count);
}

/* A solve that gave a result, converged or not (non-convergence is
 * marked per position, not fatal). */
static bool solved(td_status st, const td_ehl_result *r)
{
    return st == TD_OK || (st == TD_ERR_NOCONV && r->nodes > 0);
}

/* The solve at the load raised by dw from the solution the solver holds
 * (warm start, time step dt: 0 for steady), the solver then put back to
 * that solution for the next position. */
static td_status increment_solve(td_ehl *solver, const td_ehl_case *c, double half_width_m, double dw, double dt,
                                 td_ehl_result *ri, td_error *e)
{
    td_ehl_state *saved = td_ehl_state_save(solver);
    if (!saved) {
        ri->nodes = 0;
        return td_fail(e, TD_ERR_NOMEM, "out of memory in the film table");
    }
    td_ehl_case ci = *c;
    ci.length_scale_m = half_width_m;
    ci.load_n_per_m += dw;
    td_status st = td_ehl_solve(solver, &ci, TD_EHL_START_WARM, dt, ri, e);
    td_ehl_state_restore(solver, saved);
    td_ehl_state_free(saved);
    return st;
}

/* One march along the path: the transient one (the film as it runs, with
 * c_no, c_to and the profiles) or the steady one (k_o). The two share
 * nothing but the read-only inputs and the cancel flag, and write disjoint
 * arrays of the table, so they can run side by side. */
typedef struct march {
    td_film_table *t;
    const td_gear *g;
    const td_path *path;
    const td_params *p;
    bool transient;
    td_ehl *solver;
    profile prof;         /* the base solution of the current position */
    unsigned char *ok;    /* per position: every solve of this march converged */
    atomic_int *cancel;
    atomic_int done;      /* positions finished */
    atomic_int finished;
    const td_progress *progress; /* main thread only: NULL in a worker */
    struct march *all;    /* both marches, for the progress fraction */
    int converged;        /* positions whose solves all converged */
    td_status status;
    td_error err;
    td_error last;        /* the last non-convergence */
} march;

/* Progress of both marches, from the main thread; a cancel stops both. */
static bool report_progress(march *m)
{
    if (!m->progress)
        return false;
    const int n = m->path->grid.nodes;
    double f = (atomic_load(&m->all[0].done) + atomic_load(&m->all[1].done)) / (2.0 * n);
    if (td_progress_report(m->progress, f, "oil film table")) {
        atomic_store(m->cancel, 1);
        m->status = TD_ERR_CANCELLED;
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

/* The transient march. Per position: the base step from the previous
 * state, then from the same previous state a step at load w + dw over the
 * same physical domain (the paper's domain scales with the Hertz width: a
 * load increment must not move the inlet, or a starved light-load film
 * thickens with load):
 *   c_no (Eq. 24) = B dw / mean(dh_dot), dh_dot = (h - h~)/dt
 *                 = B dw dt / mean(h_base - h_inc);
 *   c_to (Eq. 25) from the same increment (tangential_damping). */
static void march_transient(march *m)
{
    td_ehl *solver = m->solver;
    profile *base = &m->prof;
    td_film_table *t = m->t;
    const td_gear *g = m->g;
    const int n = m->path->grid.nodes, nodes = t->nodes;
    const double v = g->roll_speed_m_s;
    for (int i = 0; i < n; i++) {
        if (atomic_load(m->cancel)) {
            m->status = TD_ERR_CANCELLED;
            return;
        }
        const double s = m->path->grid.x[i], dt = position_dt(m->path, v, i, false);
        td_ehl_case c;
        td_error e;
        if ((m->status = td_film_ehl_case(g, m->path, m->p, s, td_pwgrid_node_zone(&m->path->grid, i), &c,
                                          &m->err)) != TD_OK)
            return;
        td_ehl_result r;
        td_status sb = td_ehl_solve(solver, &c, i == 0 ? TD_EHL_START_HERTZ : TD_EHL_START_WARM, dt, &r, &e);
        if (!solved(sb, &r)) {
            m->status = td_fail(&m->err, sb, "film table, position %d (s = %.4f mm): %s", i, s * 1e3, e.msg);
            return;
        }
        bool ok = sb == TD_OK;
        if (!ok)
            m->last = e;
        profile_copy(base, &r);
        t->s_m[i] = s;
        t->dt_s[i] = position_dt(m->path, v, i, true);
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

        /* the first position starts steady: the film it had before is that
         * steady film, and the increment is a step of the next spacing */
        if (i == 0)
            td_ehl_commit(solver);
        const double dw = c.load_n_per_m * m->p->film_increment;
        td_ehl_result ri;
        td_status si = increment_solve(solver, &c, r.half_width_m, dw, t->dt_s[i], &ri, &e);
        if (!solved(si, &ri)) {
            m->status = td_fail(&m->err, si, "film table, transient increment at position %d (s = %.4f mm): %s",
                                i, s * 1e3, e.msg);
            return;
        }
        if (si != TD_OK) {
            ok = false;
            m->last = e;
        }
        double dh = mean_film_drop(base, &ri);
        t->c_no[i] = dh != 0.0 ? g->face_width_m * dw * t->dt_s[i] / dh : HUGE_VAL;
        t->c_to[i] = tangential_damping(base, &ri, g->face_width_m);
        m->ok[i] = ok;
        m->converged += ok;
        td_ehl_commit(solver);
        atomic_store(&m->done, i + 1);
        if (report_progress(m))
            return;
    }
}

/* The steady march: k_o (Eq. 23) = B dw / mean(h_w - h_w+dw), both steady
 * over the same physical domain: the quasi-static spring of the film,
 * without the squeeze. Each steady solution starts from the previous
 * position's. */
static void march_steady(march *m)
{
    td_ehl *solver = m->solver;
    profile *steady = &m->prof;
    td_film_table *t = m->t;
    const int n = m->path->grid.nodes;
    for (int i = 0; i < n; i++) {
        if (atomic_load(m->cancel)) {
            m->status = TD_ERR_CANCELLED;
            return;
        }
        const double s = m->path->grid.x[i];
        td_ehl_case c;
        td_error e;
        if ((m->status = td_film_ehl_case(m->g, m->path, m->p, s, td_pwgrid_node_zone(&m->path->grid, i), &c,
                                          &m->err)) != TD_OK)
            return;
        td_ehl_result r, ri;
        td_status sb = td_ehl_solve(solver, &c, i == 0 ? TD_EHL_START_HERTZ : TD_EHL_START_WARM, 0.0, &r, &e);
        if (!solved(sb, &r)) {
            m->status = td_fail(&m->err, sb, "film table, steady solution at position %d (s = %.4f mm): %s", i,
                                s * 1e3, e.msg);
            return;
        }
        bool ok = sb == TD_OK;
        if (!ok)
            m->last = e;
        profile_copy(steady, &r);
        const double dw = c.load_n_per_m * m->p->film_increment;
        td_status si = increment_solve(solver, &c, r.half_width_m, dw, 0.0, &ri, &e);
        if (!solved(si, &ri)) {
            m->status = td_fail(&m->err, si, "film table, steady increment at position %d (s = %.4f mm): %s", i,
                                s * 1e3, e.msg);
            return;
        }
        if (si != TD_OK) {
            ok = false;
            m->last = e;
        }
        double dh = mean_film_drop(steady, &ri);
        t->k_o[i] = dh != 0.0 ? m->g->face_width_m * dw / dh : HUGE_VAL;
        m->ok[i] = ok;
        m->converged += ok;
        atomic_store(&m->done, i + 1);
        if (report_progress(m))
            return;
    }
}

static void *run_march(void *arg)
{
    march *m = arg;
    if (m->transient)
        march_transient(m);
    else
        march_steady(m);
    atomic_store(&m->finished, 1);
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
    td_status st = td_film_table_alloc(t, n, p->ehl_nodes, err);
    if (st != TD_OK)
        return st;
    t->increment = p->film_increment;
    td_film_key(p, t->key, sizeof t->key);
    td_ehl_opts o;
    td_film_ehl_opts(p, &o);
    atomic_int cancel = 0;
    march m[2];
    unsigned char *steady_ok = calloc((size_t)n, 1);
    for (int k = 0; k < 2; k++) {
        m[k] = (march){.t = t, .g = g, .path = path, .p = p, .transient = k == 0, .cancel = &cancel,
                       .progress = progress, .all = m, .status = TD_OK};
        atomic_init(&m[k].done, 0);
        atomic_init(&m[k].finished, 0);
        m[k].ok = k == 0 ? t->converged : steady_ok;
        /* solvers are made here, on one thread: FFTW plans them */
        if (st == TD_OK && !(m[k].solver = td_ehl_create(&o, err)))
            st = err ? err->code : TD_ERR_NOMEM;
        if (st == TD_OK)
            st = profile_alloc(&m[k].prof, o.nodes, err);
    }
    if (st == TD_OK && !steady_ok)
        st = td_fail(err, TD_ERR_NOMEM, "out of memory for the film table");
    if (st == TD_OK) {
        pthread_t worker;
        bool threaded = false;
        if (worker_threads(p) >= 2) {
            m[1].progress = NULL;
            threaded = pthread_create(&worker, NULL, run_march, &m[1]) == 0;
            if (!threaded)
                m[1].progress = progress;
        }
        run_march(&m[0]);
        if (m[0].status != TD_OK)
            atomic_store(&cancel, 1); /* no use finishing the other half */
        if (threaded) {
            /* the worker cannot report: keep the progress line moving */
            while (!atomic_load(&m[1].finished)) {
                struct timespec nap = {0, 20 * 1000 * 1000};
                nanosleep(&nap, NULL);
                if (m[0].status == TD_OK)
                    report_progress(&m[0]);
            }
            pthread_join(worker, NULL);
        } else if (m[0].status == TD_OK) {
            run_march(&m[1]);
        }
        for (int k = 0; k < 2 && st == TD_OK; k++)
            if (m[k].status != TD_OK) {
                st = m[k].status;
                if (err && st != TD_ERR_CANCELLED)
                    *err = m[k].err;
            }
        if (st == TD_ERR_CANCELLED)
            td_fail(err, TD_ERR_CANCELLED, "film table cancelled");
        int converged = 0;
        for (int i = 0; st == TD_OK && i < n; i++) {
            t->converged[i] = t->converged[i] && steady_ok[i];
            converged += t->converged[i];
        }
        if (st == TD_OK && converged == 0)
            st = td_fail(err, TD_ERR_NOCONV, "film table: no position converged (%s)",
                         m[0].last.msg[0] ? m[0].last.msg : m[1].last.msg);
    }
    for (int k = 0; k < 2; k++) {
        td_ehl_free(m[k].solver);
        free(m[k].prof.x);
    }
    free(steady_ok);
    if (st != TD_OK) {
        td_film_table_free(t);
        return st;
    }
    t->table_ms = td_now_ms() - t0;
    return TD_OK;
}
