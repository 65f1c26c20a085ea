/* The explorer's plot views: each builds terminal canvases (render/
 * td_braille) from the latest results and puts them on the screen. */
#include <math.h>
#include <ncurses.h>
#include <stdlib.h>
#include <string.h>

#include "td_braille.h"
#include "tui.h"
#include "tui_layout.h"

static const tui_view_info views[VIEW_COUNT] = {
    [VIEW_DISPLACEMENT] = {"1", "x(t)", "conventional-displacement", false},
    [VIEW_VELOCITY] = {"2", "v(t)", "conventional-velocity", false},
    [VIEW_ACCELERATION] = {"3", "a(t)", "conventional-acceleration", false},
    [VIEW_PHASE] = {"4", "phase", "conventional-phase-plane", false},
    [VIEW_POINCARE] = {"5", "Poincar\xc3\xa9", "conventional-poincare", false},
    [VIEW_PROFILES] = {"6", "p,h(x)", "pressure-film-profiles", true},
    [VIEW_STIFFNESS] = {"7", "stiffness", "stiffness-along-loa", true},
    [VIEW_DAMPING] = {"8", "damping", "normal-damping-along-loa", true},
    [VIEW_TANGENTIAL] = {"9", "c_to", "tangential-damping-along-loa", true},
    [VIEW_SURFACE] = {"0", "3-D", "pressure-surface", true},
    /* these two are drawn from the explorer's own run and sweep, of the
     * model on screen, not from a figure of the set (tui_render_png) */
    [VIEW_SPECTRUM] = {"S", "spectrum", NULL, false},
    [VIEW_SWEEP] = {"B", "sweep", NULL, false},
    [VIEW_MAP] = {"M", "map", NULL, false},
};

const tui_view_info *tui_view_get(tui_view v)
{
    return v >= 0 && v < VIEW_COUNT ? &views[v] : &views[0];
}

/* Puts a canvas on the screen at (y0, x0). */
static void blit(const tui *t, const td_canvas *c, int y0, int x0)
{
    for (int r = 0; r < td_canvas_rows(c); r++) {
        move(y0 + r, x0);
        for (int col = 0; col < td_canvas_cols(c); col++) {
            int color;
            const char *s = td_canvas_cell(c, col, r, &color);
            if (t->colors && color > 0)
                attron(COLOR_PAIR(color));
            else if (!t->colors && color > 1)
                attron(A_BOLD);
            addstr(s);
            if (t->colors && color > 0)
                attroff(COLOR_PAIR(color));
            else if (!t->colors && color > 1)
                attroff(A_BOLD);
        }
    }
}

static void plot_into(const tui *t, int y0, int x0, int rows, int cols, const td_canvas_axes *axes,
                      const td_canvas_series *s, int n)
{
    td_error err;
    td_canvas *c = td_canvas_create(cols, rows, t->utf8, &err);
    if (!c) {
        mvaddnstr(y0, x0, "(the window is too small for a plot)", cols);
        return;
    }
    td_canvas_plot(c, axes, s, n);
    blit(t, c, y0, x0);
    td_canvas_free(c);
}

/* Two plots one above the other (rows_a and rows_b high) with their data
 * areas lined up: the narrower y margin widened to the other's, so that one
 * x is one column in both. */
static void plot_pair(const tui *t, int y0, int x0, int cols, int rows_a, td_canvas_axes *aa,
                      const td_canvas_series *sa, int na, int rows_b, td_canvas_axes *ab, const td_canvas_series *sb,
                      int nb)
{
    td_error err;
    td_canvas *a = td_canvas_create(cols, rows_a, t->utf8, &err), *b = td_canvas_create(cols, rows_b, t->utf8, &err);
    if (!a || !b) {
        td_canvas_free(a);
        td_canvas_free(b);
        mvaddnstr(y0, x0, "(the window is too small for a plot)", cols);
        return;
    }
    td_canvas_plot(a, aa, sa, na);
    td_canvas_plot(b, ab, sb, nb);
    int ca, cb, r, w, h;
    td_canvas_data_area(a, &ca, &r, &w, &h);
    td_canvas_data_area(b, &cb, &r, &w, &h);
    if (ca != cb) {
        aa->min_margin = ab->min_margin = (ca > cb ? ca : cb) - 1;
        td_canvas_plot(a, aa, sa, na);
        td_canvas_plot(b, ab, sb, nb);
    }
    blit(t, a, y0, x0);
    blit(t, b, y0 + rows_a, x0);
    td_canvas_free(a);
    td_canvas_free(b);
}

/* text in the middle of the area, wrapped at spaces (never cut at a narrow
 * pane's edge) */
static void centre_text(int y0, int x0, int rows, int cols, const char *text)
{
    int start[6], len[6];
    int n = tui_wrap(text, cols, start, len, rows < 6 ? (rows > 0 ? rows : 1) : 6);
    for (int i = 0; i < n; i++) {
        int x = x0 + (cols - len[i]) / 2;
        mvaddnstr(y0 + rows / 2 - n / 2 + i, x < x0 ? x0 : x, text + start[i], len[i]);
    }
}

/* ---- time histories and the phase plane ---- */

typedef struct {
    double *buf[8];
    int used;
} temp;

static double *temp_alloc(temp *tp, int n)
{
    if (tp->used == 8 || n < 1)
        return NULL;
    return tp->buf[tp->used++] = malloc((size_t)n * sizeof(double));
}

static void temp_free(temp *tp)
{
    for (int i = 0; i < tp->used; i++)
        free(tp->buf[i]);
    tp->used = 0;
}

/* samples of rec inside the time window [t_lo, t_hi] mesh periods */
static void window(const tui *t, const td_record *rec, int *first, int *count)
{
    double lo = t->t_lo, hi = t->t_hi;
    int periods = rec->poincare - 1;
    if (hi <= lo) {
        lo = 0.0;
        hi = periods;
    }
    int per = periods > 0 ? (rec->samples - 1) / periods : 1;
    int a = (int)floor(lo * per), b = (int)ceil(hi * per);
    if (a < 0)
        a = 0;
    if (b > rec->samples - 1)
        b = rec->samples - 1;
    *first = a;
    *count = b >= a ? b - a + 1 : 0;
}

typedef struct {
    const td_record *rec;
    const char *label;
    int color;
    const tui_phase_path *phase; /* the record's whole phase path, or NULL */
} run_trace;

/* the records to draw: the current model, and the overlay if any */
static int run_traces(const tui *t, run_trace out[2])
{
    int n = 0;
    if (!t->have_cur)
        return 0;
    const td_record *rec[2];
    const char *name[2];
    if (tui_snapshot_pair(rec, name) == 2) {
        out[0] = (run_trace){rec[0], name[0], 1, NULL};
        out[1] = (run_trace){rec[1], name[1], 2, NULL};
        return 2;
    }
    out[n++] = (run_trace){&t->cur.run.rec, td_model_name(&t->cur.params), 1, &t->cur.phase};
    if (t->overlay == OVERLAY_CONVENTIONAL && t->cur.have_conv)
        out[n++] = (run_trace){&t->cur.conv_run.rec, "conventional", 2, &t->cur.conv_phase};
    else if (t->overlay == OVERLAY_PREVIOUS && t->have_prev)
        out[n++] = (run_trace){&t->prev.run.rec, "previous run", 2, &t->prev.phase};
    return n;
}

/* ---- the classroom modes: physical units, the difference ---- */

/* one explorer per process: its modes need no room in the shared state */
static bool physical_units, difference;

/* the oscillator is dimensionless: it has no b and no omega_n (its scaling's
 * are a nominal 1), so u leaves its plots as they are */
bool tui_units_physical(const tui *t) { return physical_units && !(t->have_cur && t->cur.params.osc_enabled); }
void tui_units_toggle(void) { physical_units = !physical_units; }
bool tui_difference_on(void) { return difference; }
void tui_difference_toggle(void) { difference = !difference; }

double tui_unit_factor(const tui *t, int which)
{
    if (!tui_units_physical(t))
        return 1.0;
    const td_scaling *sc = &t->cur.model.scaling;
    double f = sc->backlash_m * 1e6;
    for (int i = 0; i < which; i++)
        f *= sc->omega_n_rad_s;
    return f;
}

static const char *quantity_label(const tui *t, int which)
{
    static const char *const dimless[] = {"x = DTE/b", "v = dx/dt", "a = d\xc2\xb2x/dt\xc2\xb2"};
    static const char *const dimless_ascii[] = {"x = DTE/b", "v = dx/dt", "a = d2x/dt2"};
    static const char *const phys[] = {"DTE (\xce\xbcm)", "DTE rate (\xce\xbcm/s)", "DTE accel. (\xce\xbcm/s\xc2\xb2)"};
    static const char *const phys_ascii[] = {"DTE (um)", "DTE rate (um/s)", "DTE accel. (um/s2)"};
    if (tui_units_physical(t))
        return t->utf8 ? phys[which] : phys_ascii[which];
    return t->utf8 ? dimless[which] : dimless_ascii[which];
}

static const double *record_field(const td_record *r, int which)
{
    return which == 0 ? r->x : which == 1 ? r->v : r->a;
}

/* The difference of the model on screen from the conventional one at every
 * sample, kept like the decimated copies (it is as long as the run). */
static struct {
    const double *a, *b;
    int samples;
    double finger[2];
    double *d;
} diff_cache;

static const double *difference_of(const td_record *ra, const td_record *rb, int which)
{
    const double *a = record_field(ra, which), *b = record_field(rb, which);
    int n = ra->samples;
    double fp[2] = {a[n / 2] - b[n / 3], a[n - 1] + b[n / 5]};
    if (diff_cache.d && diff_cache.a == a && diff_cache.b == b && diff_cache.samples == n &&
        tui_same_samples(diff_cache.finger, fp, 2))
        return diff_cache.d;
    free(diff_cache.d);
    diff_cache.d = malloc((size_t)n * sizeof(double));
    if (!diff_cache.d)
        return NULL;
    for (int i = 0; i < n; i++)
        diff_cache.d[i] = a[i] - b[i];
    diff_cache.a = a;
    diff_cache.b = b;
    diff_cache.samples = n;
    memcpy(diff_cache.finger, fp, sizeof fp);
    return diff_cache.d;
}

/* One trace of a history in the window: time in mesh periods and the field
 * (scaled to the units on screen), from a decimated copy when long. */
static bool history_series(const tui *t, temp *tp, const td_record *r, const double *field, double scale,
                           int cols, td_canvas_series *out)
{
    int first, count;
    window(t, r, &first, &count);
    tui_points d = tui_decimated_history(r->t, field, first, count, 4 * cols);
    int m = d.n;
    double *x = temp_alloc(tp, m > 0 ? m : 1), *y = temp_alloc(tp, m > 0 ? m : 1);
    if (!x || !y)
        return false;
    for (int i = 0; i < m; i++) {
        x[i] = d.x[i] / r->period_T;
        y[i] = d.y[i] * scale;
    }
    out->x = x;
    out->y = y;
    out->n = m;
    return true;
}

/* The model on screen minus the conventional model, on its own scale, and
 * how large that is against the signal. */
static void draw_difference(tui *t, int y0, int x0, int rows, int cols, int which)
{
    const td_record *ra = &t->cur.run.rec, *rb = &t->cur.conv_run.rec;
    if (strcmp(td_model_name(&t->cur.params), "conventional") == 0) {
        centre_text(y0, x0, rows, cols, "difference: this is the conventional model; s, n, t or e switch film terms on");
        return;
    }
    if (!t->cur.have_conv) {
        centre_text(y0, x0, rows, cols,
                    t->worker.running ? "difference: computing the conventional model..."
                                      : "difference: the conventional run is missing; r reruns");
        return;
    }
    if (ra->samples != rb->samples || ra->samples < 2 || ra->t[ra->samples - 1] != rb->t[rb->samples - 1]) {
        centre_text(y0, x0, rows, cols, "difference: the two runs are not sampled alike");
        return;
    }
    const double *d = difference_of(ra, rb, which);
    if (!d) {
        centre_text(y0, x0, rows, cols, "difference: out of memory");
        return;
    }
    temp tp = {0};
    double scale = tui_unit_factor(t, which);
    char model[64], title[192], ylabel[96];
    tui_model_label(&t->cur.params, model, sizeof model);
    td_canvas_series s = {NULL, NULL, NULL, 0, TD_MARK_LINE, 1};
    if (!history_series(t, &tp, ra, d, scale, cols, &s)) {
        temp_free(&tp);
        return;
    }
    /* the scale of the lesson: the largest difference against the swing of
     * the model's own curve in the same window */
    double dmax = 0.0;
    for (int i = 0; i < s.n; i++)
        dmax = fmax(dmax, fabs(s.y[i]));
    int first, count;
    window(t, ra, &first, &count);
    const double *fa = record_field(ra, which);
    double lo = INFINITY, hi = -INFINITY;
    tui_points dd = tui_decimated_history(ra->t, fa, first, count, 4 * cols);
    for (int i = 0; i < dd.n; i++) {
        double v = dd.y[i];
        lo = fmin(lo, v);
        hi = fmax(hi, v);
    }
    double swing = (hi - lo) * scale;
    snprintf(title, sizeof title, "%s - conventional: max %.3g, %.2g%% of p-p", model, dmax,
             swing > 0 ? 100.0 * dmax / swing : 0.0);
    snprintf(ylabel, sizeof ylabel, "difference in %s", quantity_label(t, which));
    td_canvas_axes ax = {title, "time (mesh periods)", ylabel, NAN, NAN, NAN, NAN, false, 0};
    plot_into(t, y0, x0, rows, cols, &ax, &s, 1);
    temp_free(&tp);
}

static void draw_history(tui *t, int y0, int x0, int rows, int cols)
{
    int which = (int)t->view - VIEW_DISPLACEMENT;
    if (difference) {
        draw_difference(t, y0, x0, rows, cols, which);
        return;
    }
    run_trace tr[2];
    int n = run_traces(t, tr);
    double scale = tui_unit_factor(t, which);
    temp tp = {0};
    td_canvas_series s[2];
    int ns = 0;
    for (int k = 0; k < n; k++) {
        s[ns] = (td_canvas_series){tr[k].label, NULL, NULL, 0, TD_MARK_LINE, tr[k].color};
        if (!history_series(t, &tp, tr[k].rec, record_field(tr[k].rec, which), scale, cols, &s[ns]))
            break;
        ns++;
    }
    td_canvas_axes ax = {NULL, "time (mesh periods)", quantity_label(t, which), NAN, NAN, NAN, NAN, ns > 1, 0};
    plot_into(t, y0, x0, rows, cols, &ax, s, ns);
    temp_free(&tp);
}

/* An axis never narrower than the integration can resolve: the error of a
 * step is about rtol |value| + atol and the global one grows past it, so a
 * spread of a thousand times that is noise, not structure (three Poincare
 * points 1e-9 apart spread over the axis looked like period-3). When the
 * series' spread on the axis is below it, sets the axis to that span about
 * the middle and returns true; else leaves it automatic. */
static bool tolerance_pad(const td_params *p, double scale, const td_canvas_series *s, int n, bool x_axis, double *lo,
                          double *hi)
{
    double a = INFINITY, b = -INFINITY;
    for (int k = 0; k < n; k++) {
        const double *v = x_axis ? s[k].x : s[k].y;
        for (int i = 0; v && i < s[k].n; i++)
            if (isfinite(v[i])) {
                a = fmin(a, v[i]);
                b = fmax(b, v[i]);
            }
    }
    if (!(a <= b))
        return false;
    double mid = 0.5 * (a + b), span = 1e3 * (p->rtol * fmax(fabs(a), fabs(b)) + p->atol * scale);
    if (b - a >= span)
        return false;
    *lo = mid - 0.5 * span;
    *hi = mid + 0.5 * span;
    return true;
}

static void draw_phase(tui *t, int y0, int x0, int rows, int cols, bool poincare)
{
    run_trace tr[2];
    int n = run_traces(t, tr);
    td_canvas_series s[2];
    for (int k = 0; k < n; k++) {
        const td_record *r = tr[k].rec;
        if (poincare) {
            /* the Poincare points inside the time window */
            double lo = t->t_lo, hi = t->t_hi;
            if (hi <= lo) {
                lo = 0.0;
                hi = r->poincare - 1;
            }
            int a = (int)ceil(lo), b = (int)floor(hi);
            if (a < 0)
                a = 0;
            if (b > r->poincare - 1)
                b = r->poincare - 1;
            s[k] = (td_canvas_series){tr[k].label, r->px + a, r->pv + a, b >= a ? b - a + 1 : 0, TD_MARK_POINTS,
                                      tr[k].color};
        } else {
            int first, count;
            window(t, r, &first, &count);
            /* the lattice finer than the dots, 2 across and 4 down a cell */
            int grid = 8 * (cols > rows * 2 ? cols : rows * 2);
            /* a mesh period's samples: the turn of a periodic orbit */
            int per = r->poincare > 1 ? (r->samples - 1) / (r->poincare - 1) : 0;
            /* the whole run's path, made with the run, when the window is the whole run */
            const tui_phase_path *whole = first == 0 && count == r->samples ? tr[k].phase : NULL;
            tui_points d = tui_decimated_path(r->x, r->v, first, count, grid, per, whole);
            s[k] = (td_canvas_series){tr[k].label, d.x, d.y, d.n, TD_MARK_LINE, tr[k].color};
        }
    }
    /* in physical units: scaled copies (short: the window's Poincare points
     * or the decimated path) */
    double fx = tui_unit_factor(t, 0), fv = tui_unit_factor(t, 1);
    temp tp = {0};
    if (tui_units_physical(t))
        for (int k = 0; k < n; k++) {
            double *sx = temp_alloc(&tp, s[k].n > 0 ? s[k].n : 1), *sv = temp_alloc(&tp, s[k].n > 0 ? s[k].n : 1);
            if (!sx || !sv)
                break;
            for (int i = 0; i < s[k].n; i++) {
                sx[i] = s[k].x[i] * fx;
                sv[i] = s[k].y[i] * fv;
            }
            s[k].x = sx;
            s[k].y = sv;
        }
    td_canvas_axes ax = {NULL, quantity_label(t, 0), quantity_label(t, 1), NAN, NAN, NAN, NAN, n > 1, 0};
    bool px = n > 0 && tolerance_pad(&t->cur.params, fx, s, n, true, &ax.xlo, &ax.xhi);
    bool pv = n > 0 && tolerance_pad(&t->cur.params, fv, s, n, false, &ax.ylo, &ax.yhi);
    if (px || pv)
        ax.title = "within the tolerance: axes held wider";
    plot_into(t, y0, x0, rows, cols, &ax, s, n);
    temp_free(&tp);
}

/* ---- the film views ---- */

static void draw_profiles(tui *t, int y0, int x0, int rows, int cols)
{
    const td_film_table *f = &t->film;
    if (t->profile_at < 0 || t->profile_at >= f->positions)
        t->profile_at = f->positions / 2;
    /* a flooded grid's long inlet is left out: the paper's window */
    const int j0 = td_film_profile_first(f);
    int i = t->profile_at, n = f->nodes - j0;
    temp tp = {0};
    double *x = temp_alloc(&tp, n), *p = temp_alloc(&tp, n), *h = temp_alloc(&tp, n);
    if (!x || !p || !h) {
        temp_free(&tp);
        return;
    }
    double c = f->half_width_m[i], hscale = c * c / f->radius_m[i], hmax = 0.0;
    for (int j = 0; j < n; j++) {
        x[j] = f->X[j0 + j] * c * 1e6;
        p[j] = f->P[(size_t)i * f->nodes + j0 + j] * f->p_hertz_pa[i] * 1e-9;
        h[j] = f->H[(size_t)i * f->nodes + j0 + j] * hscale * 1e6;
        if (fabs(f->X[j0 + j]) <= 1.0)
            hmax = fmax(hmax, h[j]);
    }
    char title[160];
    snprintf(title, sizeof title, "s = %.3f mm (%d of %d; , and . move)  p_max %.3f GPa, h_c %.3f um",
             f->s_m[i] * 1e3, i + 1, f->positions, f->p_max_pa[i] * 1e-9, f->h_c_m[i] * 1e6);
    int top = rows / 2;
    /* one x range for both, so that a pressure spike and the film's
     * constriction line up */
    double xl = x[0], xh = x[0];
    for (int j = 1; j < n; j++) {
        xl = fmin(xl, x[j]);
        xh = fmax(xh, x[j]);
    }
    td_canvas_series sp = {"pressure", x, p, n, TD_MARK_LINE, 1};
    td_canvas_axes ap = {title, NULL, "p (GPa)", xl, xh, NAN, NAN, false, 0};
    td_canvas_series sh = {"film", x, h, n, TD_MARK_LINE, 3};
    td_canvas_axes ah = {NULL, t->utf8 ? "x (\xce\xbcm)" : "x (um)", t->utf8 ? "h (\xce\xbcm)" : "h (um)", xl, xh,
                         0.0, 2.0 * hmax, false, 0};
    plot_pair(t, y0, x0, cols, top, &ap, &sp, 1, rows - top, &ah, &sh, 1);
    temp_free(&tp);
}

/* the film quantities along the path, per tooth pair */
static double *along(const tui *t, temp *tp, td_pair_quantity q, double **s_mm)
{
    const td_model *m = &t->cur.model;
    int n = t->film.positions;
    double *v = temp_alloc(tp, n);
    if (!*s_mm)
        *s_mm = temp_alloc(tp, n);
    if (!v || !*s_mm || m->path.grid.nodes != n)
        return NULL;
    td_cycle_pair_along(&m->path, &t->film, q, v, *s_mm);
    return v;
}

static void draw_along(tui *t, int y0, int x0, int rows, int cols, td_pair_quantity top_q,
                       const char *top_label, const char *top_unit, const td_pair_quantity *bottom_q,
                       const char *const *bottom_labels, int nb, const char *bottom_unit)
{
    temp tp = {0};
    double *s = NULL;
    double *top = along(t, &tp, top_q, &s);
    if (!top) {
        centre_text(y0, x0, rows, cols, "the film table does not belong to this path; rerun (F5)");
        temp_free(&tp);
        return;
    }
    int n = t->film.positions, split = nb ? rows / 2 : rows;
    const char *sl = "s (mm from N1)";
    td_canvas_series st = {top_label, s, top, n, TD_MARK_LINE, 3};
    td_canvas_axes at = {NULL, nb ? NULL : sl, top_unit, NAN, NAN, NAN, NAN, true, 0};
    if (nb) {
        td_canvas_series sb[3];
        for (int k = 0; k < nb; k++)
            sb[k] = (td_canvas_series){bottom_labels[k], s, along(t, &tp, bottom_q[k], &s), n, TD_MARK_LINE, 1 + k};
        td_canvas_axes ab = {NULL, sl, bottom_unit, NAN, NAN, NAN, NAN, true, 0};
        plot_pair(t, y0, x0, cols, split, &at, &st, 1, rows - split, &ab, sb, nb);
    } else {
        plot_into(t, y0, x0, split, cols, &at, &st, 1);
    }
    temp_free(&tp);
}

const td_spectrum *tui_overlay_spectrum(const tui *t, const char **label, const char **tag)
{
    if (t->overlay == OVERLAY_CONVENTIONAL && t->have_conv_spectrum) {
        *label = *tag = "conventional";
        return &t->conv_spectrum;
    }
    if (t->overlay == OVERLAY_PREVIOUS && t->have_prev_spectrum) {
        *label = "previous run";
        *tag = "previous";
        return &t->prev_spectrum;
    }
    return NULL;
}

/* The spectrum of the run on screen as stems (line pieces (o, 0)-(o, a)
 * split by NaN); the overlay's as points on its stem tops, where its stems
 * would hide the others. */
static void draw_spectrum(tui *t, int y0, int x0, int rows, int cols)
{
    if (!t->have_spectrum) {
        centre_text(y0, x0, rows, cols, "no spectrum for this run (no samples)");
        return;
    }
    const td_spectrum *sp = &t->spectrum;
    int n = td_spectrum_shown(sp);
    temp tp = {0};
    double *x = temp_alloc(&tp, 3 * n + 1), *y = temp_alloc(&tp, 3 * n + 1);
    if (!x || !y) {
        temp_free(&tp);
        return;
    }
    for (int i = 0; i < n; i++) {
        x[3 * i] = x[3 * i + 1] = sp->order[i + 1];
        y[3 * i] = 0.0;
        y[3 * i + 1] = sp->amplitude[i + 1];
        x[3 * i + 2] = y[3 * i + 2] = NAN;
    }
    char model[64], title[128];
    tui_model_label(&t->cur.params, model, sizeof model);
    snprintf(title, sizeof title, "%s: spectrum of the steady DTE", model);
    td_canvas_series s[2] = {{model, x, y, 3 * n, TD_MARK_LINE, 1}};
    int ns = 1;
    const char *cmp_label, *cmp_tag;
    const td_spectrum *cmp = tui_overlay_spectrum(t, &cmp_label, &cmp_tag);
    int m = cmp ? td_spectrum_shown(cmp) : 0;
    double *cx = m ? temp_alloc(&tp, m) : NULL, *cy = m ? temp_alloc(&tp, m) : NULL;
    if (cx && cy) {
        int k = td_spectrum_overlay_points(sp, cmp, cx, cy);
        s[ns++] = (td_canvas_series){cmp_label, cx, cy, k, TD_MARK_POINTS, 2};
    }
    td_canvas_axes ax = {title, "mesh order", "amplitude of x", 0.0, TD_SPECTRUM_MAX_ORDER, NAN, NAN, ns > 1, 0};
    plot_into(t, y0, x0, rows, cols, &ax, s, ns);
    temp_free(&tp);
}

double tui_sweep_operating_point(const tui *t)
{
    if (!t->have_sweep || !t->have_cur || !tui_same_params(&t->cur.params, &t->sweep_params))
        return NAN;
    return t->cur.model.scaling.omega_e;
}

/* The sweep on screen is of the model and parameters on screen, or it is
 * the previous one, marked so, with what happens to the one asked for. */
static void draw_sweep(tui *t, int y0, int x0, int rows, int cols)
{
    char want[64], state[192];
    tui_model_label(&t->params, want, sizeof want);
    /* short enough for the plot pane of an 80-column terminal */
    if (t->worker.running && t->worker.kind == JOB_SWEEP)
        snprintf(state, sizeof state, "sweeping the %s model (%d values)...", want, tui_sweep_steps(&t->params));
    else if (t->sweep_stopped && tui_same_params(&t->sweep_stop_params, &t->params))
        snprintf(state, sizeof state,
                 t->sweep_stop_failed ? "%s sweep failed; B retries" : "%s sweep cancelled; B sweeps again", want);
    else if (t->worker.running)
        snprintf(state, sizeof state, "%s sweep: after the running job", want);
    else
        snprintf(state, sizeof state, "B sweeps the %s model", want);
    if (!t->have_sweep) {
        centre_text(y0, x0, rows, cols, state);
        return;
    }
    const td_sweep_result *r = &t->sweep;
    char shown[64], head[192];
    tui_model_label(&t->sweep_params, shown, sizeof shown);
    bool current = tui_same_params(&t->sweep_params, &t->params);
    double op_w = tui_sweep_operating_point(t);
    if (current)
        snprintf(head, sizeof head, "%s model: omega_e sweep, %d values", shown, r->n);
    else if (strcmp(shown, want) == 0)
        snprintf(head, sizeof head, "previous sweep: %s, other parameters", shown);
    else
        snprintf(head, sizeof head, "previous sweep: %s model", shown);
    attron(current ? A_BOLD : A_REVERSE | A_BOLD);
    mvaddnstr(y0, x0, head, cols);
    attroff(current ? A_BOLD : A_REVERSE | A_BOLD);
    int lines = 1;
    if (!current)
        mvaddnstr(y0 + lines++, x0, state, cols);
    else if (isfinite(op_w)) {
        char op_line[96];
        snprintf(op_line, sizeof op_line, "operating point omega_e %.3g (vertical line)", op_w);
        mvaddnstr(y0 + lines++, x0, op_line, cols);
    }
    y0 += lines;
    rows -= lines;
    temp tp = {0};
    td_canvas_series pts[2], amp[3];
    int np = 0, na = 0;
    const td_sweep_branch *br[2] = {r->has_up ? &r->up : NULL, r->has_down ? &r->down : NULL};
    static const char *const names[2] = {"up", "down"};
    for (int k = 0; k < 2; k++) {
        if (!br[k])
            continue;
        int n = r->n * r->points;
        double *x = temp_alloc(&tp, n);
        if (!x)
            break;
        for (int i = 0; i < r->n; i++)
            for (int j = 0; j < r->points; j++)
                x[i * r->points + j] = r->omega_e[i];
        pts[np++] = (td_canvas_series){names[k], x, br[k]->poincare_x, n, TD_MARK_POINTS, 1 + k};
        amp[na++] = (td_canvas_series){names[k], r->omega_e, br[k]->amplitude, r->n, TD_MARK_LINE, 1 + k};
    }
    /* the operating point, a vertical line over the amplitudes where the
     * sweep reaches it */
    double op = tui_sweep_operating_point(t), lo = INFINITY, hi = -INFINITY;
    for (int k = 0; k < na; k++)
        for (int i = 0; i < amp[k].n; i++)
            if (isfinite(amp[k].y[i])) {
                lo = fmin(lo, amp[k].y[i]);
                hi = fmax(hi, amp[k].y[i]);
            }
    static double op_x[2], op_y[2];
    if (isfinite(op) && r->n > 0 && op >= fmin(r->omega_e[0], r->omega_e[r->n - 1]) &&
        op <= fmax(r->omega_e[0], r->omega_e[r->n - 1]) && lo <= hi) {
        op_x[0] = op_x[1] = op;
        op_y[0] = lo;
        op_y[1] = hi;
        amp[na++] = (td_canvas_series){"operating point", op_x, op_y, 2, TD_MARK_LINE, 3};
    }
    int top = rows / 2;
    td_canvas_axes at = {NULL, NULL, t->utf8 ? "Poincar\xc3\xa9 x" : "Poincare x", NAN, NAN, NAN, NAN, true, 0};
    td_canvas_axes ab = {NULL, "omega_e = mesh / natural frequency", "first-harmonic amplitude", NAN, NAN, NAN, NAN,
                         true, 0};
    plot_pair(t, y0, x0, cols, top, &at, pts, np, rows - top, &ab, amp, na);
    temp_free(&tp);
}

void tui_view_draw(tui *t, int y0, int x0, int rows, int cols)
{
    if (rows < 6 || cols < 20) {
        mvaddnstr(y0, x0, "(too small)", cols);
        return;
    }
    if (!t->have_cur) {
        centre_text(y0, x0, rows, cols, t->worker.running ? "computing..." : "no result yet (F5 runs)");
        return;
    }
    if (views[t->view].needs_film && t->params.osc_enabled) {
        centre_text(y0, x0, rows, cols,
                    "the oscillator has no oil film: views 6-9 and 0 are of the gear pair (oscillator.enabled = off)");
        return;
    }
    if (views[t->view].needs_film && !t->have_film) {
        centre_text(y0, x0, rows, cols,
                    t->worker.running ? "computing the oil film table..."
                    : t->film_failed  ? "the oil film table failed (see the message line); F5 retries"
                                      : "the oil film table is needed: F5 computes it");
        return;
    }
    switch (t->view) {
    case VIEW_DISPLACEMENT:
    case VIEW_VELOCITY:
    case VIEW_ACCELERATION: draw_history(t, y0, x0, rows, cols); break;
    case VIEW_PHASE: draw_phase(t, y0, x0, rows, cols, false); break;
    case VIEW_POINCARE: draw_phase(t, y0, x0, rows, cols, true); break;
    case VIEW_PROFILES: draw_profiles(t, y0, x0, rows, cols); break;
    case VIEW_STIFFNESS: {
        const td_pair_quantity b[] = {TD_PAIR_K_G, TD_PAIR_K};
        const char *const l[] = {"teeth k_g", "combined k_m"};
        draw_along(t, y0, x0, rows, cols, TD_PAIR_K_O, "oil film k_o", "k_o (N/m)", b, l, 2, "k (N/m)");
        break;
    }
    case VIEW_DAMPING: {
        const td_pair_quantity b[] = {TD_PAIR_C_G, TD_PAIR_C_M};
        const char *const l[] = {"mesh c_g", "combined c_m"};
        draw_along(t, y0, x0, rows, cols, TD_PAIR_C_NO, "oil film c_no", "c_no (N s/m)", b, l, 2, "c (N s/m)");
        break;
    }
    case VIEW_TANGENTIAL:
        draw_along(t, y0, x0, rows, cols, TD_PAIR_C_TO, "oil film c_to", "c_to (N s/m)", NULL, NULL, 0, NULL);
        break;
    case VIEW_SURFACE:
        if (t->surface_img && t->surface_img_pressure == t->surface_pressure) {
            if (t->images == IMAGES_OFF)
                tui_raster_draw(t, t->surface_img, y0, x0, rows - 1, cols);
            else /* the cells stay blank; the image goes in after the frame */
                t->image_want = (tui_placement){t->surface_img, t->images, y0, x0, rows - 1, cols};
            mvaddnstr(y0 + rows - 1, x0, t->surface_pressure ? " pressure over the contact and the path (f: film)"
                                                             : " film over the contact and the path (f: pressure)",
                      cols);
        } else {
            centre_text(y0, x0, rows, cols,
                        t->surface_failed ? "the 3-D view failed (see the message line)" : "rendering the 3-D view...");
        }
        break;
    case VIEW_SPECTRUM: draw_spectrum(t, y0, x0, rows, cols); break;
    case VIEW_SWEEP: draw_sweep(t, y0, x0, rows, cols); break;
    case VIEW_MAP: tui_map_draw(t, y0, x0, rows, cols); break;
    case VIEW_COUNT: break;
    }
}
