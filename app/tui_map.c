/* The explorer's map view (M): a coarse regime map of the model on screen
 * over two parameters around the current operating point, computed by the
 * worker (td_map_run), with the current point marked and a cursor whose
 * cell Enter makes the operating point. */
#include <math.h>
#include <ncurses.h>
#include <string.h>

#include "tui.h"

/* The y axes m cycles through. */
static const char *const y_axes[] = {"f_m", "operating.backlash_um", "model.mesh_damping_ratio", "f_e"};
#define N_Y_AXES ((int)(sizeof y_axes / sizeof y_axes[0]))

void tui_map_axes_default(tui_map_axes *a)
{
    snprintf(a->x, sizeof a->x, "omega_e");
    snprintf(a->y, sizeof a->y, "%s", y_axes[0]);
}

bool tui_map_same_axes(const tui_map_axes *a, const tui_map_axes *b)
{
    return strcmp(a->x, b->x) == 0 && strcmp(a->y, b->y) == 0;
}

/* the name without its section, for the narrow labels */
static const char *short_name(const char *name)
{
    const char *dot = strchr(name, '.');
    return dot && dot[1] ? dot + 1 : name;
}

void tui_map_next_y(tui *t)
{
    int k = 0;
    for (int i = 0; i < N_Y_AXES; i++)
        if (strcmp(t->map_want.y, y_axes[i]) == 0)
            k = i + 1;
    for (int i = 0; i < N_Y_AXES; i++, k++)
        if (strcmp(y_axes[k % N_Y_AXES], t->map_want.x) != 0)
            break;
    snprintf(t->map_want.y, sizeof t->map_want.y, "%s", y_axes[k % N_Y_AXES]);
    tui_set_message(t, false, "map: %s x %s", t->map_want.x, t->map_want.y);
    tui_request_map(t, true);
}

void tui_map_prompt(tui *t)
{
    t->prompt = PROMPT_MAP;
    snprintf(t->input, sizeof t->input, "%s %s", t->map_want.x, t->map_want.y);
    t->input_len = (int)strlen(t->input);
}

void tui_map_accept(tui *t)
{
    char x[96], y[96], extra[8];
    /* NOLINTNEXTLINE(cert-err34-c): strings, not numbers */
    int n = sscanf(t->input, "%95s %95s %7s", x, y, extra);
    if (n != 2) {
        tui_set_message(t, true, "map axes: give two names, x then y (e.g. omega_e f_m, omega_e model.mesh_damping_ratio); "
                                 "kept %s %s", t->map_want.x, t->map_want.y);
        return;
    }
    td_sweep_param a, b;
    td_error err;
    td_error_clear(&err);
    if (td_sweep_resolve(&t->params, x, &a, &err) != TD_OK || td_sweep_resolve(&t->params, y, &b, &err) != TD_OK) {
        tui_set_message(t, true, "map axes: %s; kept %s %s", err.msg, t->map_want.x, t->map_want.y);
        return;
    }
    if (a.key == b.key) {
        tui_set_message(t, true, "map axes: %s and %s both set %s; kept %s %s", x, y, a.key->key, t->map_want.x,
                        t->map_want.y);
        return;
    }
    snprintf(t->map_want.x, sizeof t->map_want.x, "%s", x);
    snprintf(t->map_want.y, sizeof t->map_want.y, "%s", y);
    tui_set_message(t, false, "map: %s x %s", x, y);
    tui_request_map(t, true);
}

/* The value of the axis at p, in the axis's own unit (omega_e, f_m, f_e:
 * the key's value over its value per unit, as td_sweep_resolve found it). */
static double axis_now(const td_params *p, const td_sweep_param *a)
{
    double v = td_param_get(p, a->key);
    return a->per_unit != 0.0 ? v / a->per_unit : v;
}

/* 0.5x to 1.5x the current value, inside the key's range (in its own unit). */
static void axis_range(const td_params *p, const td_sweep_param *a, double *from, double *to)
{
    double v = axis_now(p, a);
    double lo = 0.5 * v, hi = 1.5 * v;
    if (!(v > 0.0)) {
        lo = 0.0;
        hi = a->key->max < 1.0 ? a->key->max : 1.0;
    }
    double kmin = a->key->min / (a->per_unit > 0.0 ? a->per_unit : 1.0);
    double kmax = a->key->max / (a->per_unit > 0.0 ? a->per_unit : 1.0);
    /* an open end of the range is not a value; stay a hair inside */
    if (lo < kmin || ((a->key->flags & TD_KEY_MIN_OPEN) && lo <= kmin))
        lo = kmin + 1e-9 * (hi - kmin);
    if (hi > kmax || ((a->key->flags & TD_KEY_MAX_OPEN) && hi >= kmax))
        hi = kmax - 1e-9 * (kmax - lo);
    *from = lo;
    *to = hi;
}

/* The cells that fit the plot pane of a rows x cols screen (as tui_draw
 * lays it out): at most 41 x 21, odd on both axes so that the current
 * point, in the middle, is a cell. */
static void grid_size(int rows, int cols, int *nx, int *ny)
{
    int pane_w = cols / 3 + 6 < 38 ? cols / 3 + 6 : 38;
    int pc = cols - pane_w - 1, pr = rows - 5;
    int x = pc - 9, y = pr - 4;
    if (x > 41)
        x = 41;
    if (y > 21)
        y = 21;
    if (x < 5)
        x = 5;
    if (y < 3)
        y = 3;
    *nx = x % 2 ? x : x - 1;
    *ny = y % 2 ? y : y - 1;
}

td_status tui_map_spec(const td_params *p, const tui_map_axes *a, int rows, int cols, td_map_spec *s, td_error *err)
{
    td_map_spec_default(s);
    snprintf(s->x_name, sizeof s->x_name, "%s", a->x);
    snprintf(s->y_name, sizeof s->y_name, "%s", a->y);
    grid_size(rows, cols, &s->nx, &s->ny);
    /* a film model needs a film table per omega_e: half the columns */
    if (!p->osc_enabled && (p->film_stiffness || p->normal_damping || p->tangential_damping) && s->nx > 21)
        s->nx = 21;
    /* short: the regime, not the last digit of the amplitude */
    s->sweep.transient_periods = TUI_MAP_TRANSIENT;
    s->sweep.sampled_periods = TUI_MAP_SAMPLED;
    s->sweep.direction = TD_SWEEP_UP;
    s->sweep.continuation = true;
    s->sweep.threads = 0;
    td_sweep_param x, y;
    td_status st = td_sweep_resolve(p, s->x_name, &x, err);
    if (st == TD_OK)
        st = td_sweep_resolve(p, s->y_name, &y, err);
    if (st != TD_OK)
        return st;
    axis_range(p, &x, &s->x_from, &s->x_to);
    axis_range(p, &y, &s->y_from, &s->y_to);
    return TD_OK;
}

/* p and the map's parameters differ at most in the two axes' keys. */
static bool map_matches(const tui *t, const td_params *p)
{
    if (!t->have_map)
        return false;
    td_params q = *p;
    const td_map_result *m = &t->map;
    td_param_set(&q, m->x.key, td_param_get(&t->map_params, m->x.key));
    td_param_set(&q, m->y.key, td_param_get(&t->map_params, m->y.key));
    return tui_same_params(&q, &t->map_params);
}

bool tui_map_current(const tui *t)
{
    return t->have_map && map_matches(t, &t->params) && strcmp(t->map.spec.x_name, t->map_want.x) == 0 &&
           strcmp(t->map.spec.y_name, t->map_want.y) == 0;
}

static int nearest(const double *v, int n, double x)
{
    int best = 0;
    for (int i = 1; i < n; i++)
        if (fabs(v[i] - x) < fabs(v[best] - x))
            best = i;
    return best;
}

/* The cell of p on the map; false if p lies outside it (by more than half a step). */
static bool cell_of(const tui *t, const td_params *p, int *ix, int *iy)
{
    const td_map_result *m = &t->map;
    int nx = m->spec.nx, ny = m->spec.ny;
    double yv = axis_now(p, &m->y);
    *iy = nearest(m->ys, ny, yv);
    double xv = axis_now(p, &m->rows[*iy].param);
    *ix = nearest(m->xs, nx, xv);
    double dx = (m->xs[nx - 1] - m->xs[0]) / (nx - 1), dy = (m->ys[ny - 1] - m->ys[0]) / (ny - 1);
    return fabs(xv - m->xs[*ix]) <= 0.5 * dx * (1 + 1e-9) && fabs(yv - m->ys[*iy]) <= 0.5 * dy * (1 + 1e-9);
}

/* The parameters of cell (ix, iy), as the map computed it: the row's y,
 * then x resolved at the row (td_map_row sweeps x from the row's parameters). */
static td_status cell_params(const tui *t, int ix, int iy, td_params *out, td_error *err)
{
    const td_map_result *m = &t->map;
    td_params row;
    td_status st = td_sweep_params_at(&t->map_params, &m->y, m->ys[iy], &row, err);
    if (st == TD_OK)
        st = td_sweep_params_at(&row, &m->rows[iy].param, m->xs[ix], out, err);
    return st;
}

/* A new map was taken: the cursor to the current point. */
static void map_taken(tui *t)
{
    int ix, iy;
    if (cell_of(t, &t->params, &ix, &iy)) {
        t->map_cx = ix;
        t->map_cy = iy;
    } else {
        t->map_cx = t->map.spec.nx / 2;
        t->map_cy = t->map.spec.ny / 2;
    }
}

void tui_map_take(tui *t, tui_worker *w)
{
    if (t->have_map)
        td_map_free(&t->map);
    t->map = w->map;
    memset(&w->map, 0, sizeof w->map);
    t->have_map = true;
    t->map_params = w->params;
    t->map_job_ms = w->result.ms;
    t->map_stopped = false;
    map_taken(t);
    int bad = 0;
    for (int j = 0; j < t->map.spec.ny; j++)
        for (int i = 0; i < t->map.spec.nx; i++)
            bad += !(td_map_cell(&t->map, TD_MAP_VALID, TD_SWEEP_UP, j, i) > 0.0);
    if (bad)
        tui_set_message(t, true, "WARNING map: %d cells not physical or failed (! and ?)", bad);
    else
        tui_set_message(t, false, "map done in %.1f s: arrows move the cursor, Enter runs its cell, m: next y axis",
                        t->map_job_ms / 1e3);
}

/* What stopped, so that the map is not started again at the same
 * parameters and axes until M asks for it. */
static void record_stop(tui *t, const td_params *p, const char *x, const char *y, bool failed)
{
    t->map_stopped = true;
    t->map_stop_failed = failed;
    t->map_stop_params = *p;
    snprintf(t->map_stop_axes.x, sizeof t->map_stop_axes.x, "%s", x);
    snprintf(t->map_stop_axes.y, sizeof t->map_stop_axes.y, "%s", y);
}

void tui_map_stopped(tui *t, const tui_worker *w, bool failed)
{
    record_stop(t, &w->params, w->map_spec.x_name, w->map_spec.y_name, failed);
    if (!failed)
        tui_set_message(t, false, "%s", t->have_map ? "map cancelled; the previous map stays, marked (M maps again)"
                                                    : "map cancelled; M maps again");
}

/* The map view's map of the parameters on screen, as the sweep: asked by
 * M (starts again one that was cancelled or failed), else on the way. The
 * grid is sized to the plot pane of the screen as it is now. */
void tui_request_map(tui *t, bool asked)
{
    if (tui_map_current(t))
        return;
    if (asked)
        t->map_stopped = false;
    if (t->map_stopped && tui_map_same_axes(&t->map_stop_axes, &t->map_want) &&
        tui_same_params(&t->map_stop_params, &t->params))
        return;
    if (t->worker.running)
        return; /* asked again when the worker is done */
    int rows, cols;
    getmaxyx(stdscr, rows, cols);
    td_error err;
    td_error_clear(&err);
    if (tui_map_spec(&t->params, &t->map_want, rows, cols, &t->worker.map_spec, &err) != TD_OK) {
        tui_set_message(t, true, "map: %s", err.msg);
        record_stop(t, &t->params, t->map_want.x, t->map_want.y, true);
        return;
    }
    if (!tui_worker_start(&t->worker, JOB_MAP, &t->params, false))
        tui_set_message(t, true, "cannot start the computation (out of threads)");
}

bool tui_map_key(tui *t, int key)
{
    if (!t->have_map)
        return false;
    int nx = t->map.spec.nx, ny = t->map.spec.ny;
    switch (key) {
    case KEY_LEFT: t->map_cx = t->map_cx > 0 ? t->map_cx - 1 : 0; return true;
    case KEY_RIGHT: t->map_cx = t->map_cx < nx - 1 ? t->map_cx + 1 : nx - 1; return true;
    case KEY_DOWN: t->map_cy = t->map_cy > 0 ? t->map_cy - 1 : 0; return true;
    case KEY_UP: t->map_cy = t->map_cy < ny - 1 ? t->map_cy + 1 : ny - 1; return true;
    case '\n':
    case '\r':
    case KEY_ENTER: break;
    default: return false;
    }
    if (!map_matches(t, &t->params)) {
        tui_set_message(t, true, "the map is of other parameters: M maps the ones on screen first");
        return true;
    }
    td_params cell;
    td_error err;
    td_error_clear(&err);
    if (cell_params(t, t->map_cx, t->map_cy, &cell, &err) != TD_OK) {
        tui_set_message(t, true, "%s", err.msg);
        return true;
    }
    const td_map_result *m = &t->map;
    char xv[32], yv[32];
    td_param_format(&cell, m->x.key, xv, sizeof xv);
    td_param_format(&cell, m->y.key, yv, sizeof yv);
    t->params = cell;
    tui_set_message(t, false, "map cell: %s = %s, %s = %s (%s %.4g, %s %.4g); rerunning", m->x.key->key, xv,
                    m->y.key->key, yv, short_name(m->spec.x_name), m->xs[t->map_cx], short_name(m->spec.y_name),
                    m->ys[t->map_cy]);
    tui_request_run(t);
    return true;
}

/* ---- drawing ---- */

enum { CELL_NONE = 0, CELL_SINGLE, CELL_DOUBLE, CELL_INVALID, CELL_FAILED, CELL_KINDS };

static int cell_kind(const td_map_result *m, int iy, int ix)
{
    double valid = td_map_cell(m, TD_MAP_VALID, TD_SWEEP_UP, iy, ix);
    if (!(valid >= 0.0))
        return CELL_FAILED;
    if (valid == 0.0)
        return CELL_INVALID;
    double r = td_map_cell(m, TD_MAP_REGIME, TD_SWEEP_UP, iy, ix);
    return r == TD_REGIME_DOUBLE_SIDED ? CELL_DOUBLE : r == TD_REGIME_SINGLE_SIDED ? CELL_SINGLE : CELL_NONE;
}

static const char *const glyph_utf8[CELL_KINDS] = {"\xe2\x96\x91", "\xe2\x96\x92", "\xe2\x96\x88", "!", "?"};
static const char *const glyph_ascii[CELL_KINDS] = {".", "+", "#", "!", "?"};
static const short cell_color[CELL_KINDS] = {3, 2, 5, 4, 4}; /* green, yellow, red, magenta */
static const char *const kind_name[CELL_KINDS] = {"no impact", "1-sided", "2-sided", "not physical", "failed"};

static void put_glyph(const tui *t, int kind, bool reverse, bool bold)
{
    attr_t a = (reverse ? A_REVERSE : 0) | (bold ? A_BOLD : 0);
    if (t->colors)
        a |= COLOR_PAIR(cell_color[kind]);
    attron(a);
    addstr(t->utf8 ? glyph_utf8[kind] : glyph_ascii[kind]);
    attroff(a);
}

static void map_state(const tui *t, char *buf, size_t size)
{
    const char *x = t->map_want.x, *y = t->map_want.y;
    char want[64];
    tui_model_label(&t->params, want, sizeof want);
    if (t->worker.running && t->worker.kind == JOB_MAP)
        snprintf(buf, size, "mapping the %s model over %s x %s...", want, x, y);
    else if (t->map_stopped && tui_same_params(&t->map_stop_params, &t->params) &&
             tui_map_same_axes(&t->map_stop_axes, &t->map_want))
        snprintf(buf, size, t->map_stop_failed ? "%s map failed (message line); M retries"
                                               : "%s map cancelled; M maps again",
                 want);
    else if (t->worker.running)
        snprintf(buf, size, "%s map: after the running job", want);
    else
        snprintf(buf, size, "M maps the %s model over %s x %s", want, x, y);
}

void tui_map_draw(tui *t, int y0, int x0, int rows, int cols)
{
    char state[320];
    map_state(t, state, sizeof state);
    if (!t->have_map) {
        int len = (int)strlen(state), x = x0 + (cols - len) / 2;
        mvaddnstr(y0 + rows / 2, x < x0 ? x0 : x, state, cols);
        if (rows > 4)
            mvaddnstr(y0 + rows / 2 + 2, x0 + 1, "m: the next y axis; x: type both axes", cols - 1);
        return;
    }
    const td_map_result *m = &t->map;
    bool current = tui_map_current(t);
    char shown[64], head[256];
    tui_model_label(&t->map_params, shown, sizeof shown);
    if (current)
        snprintf(head, sizeof head, "%s: regime map %d x %d, %.1f s", shown, m->spec.nx, m->spec.ny,
                 t->map_job_ms / 1e3);
    else if (map_matches(t, &t->params))
        snprintf(head, sizeof head, "previous map: %s x %s", m->spec.x_name, m->spec.y_name);
    else
        snprintf(head, sizeof head, "previous map: %s model, other parameters", shown);
    attron(current ? A_BOLD : A_REVERSE | A_BOLD);
    mvaddnstr(y0, x0, head, cols);
    attroff(current ? A_BOLD : A_REVERSE | A_BOLD);
    int line = 1;
    if (!current)
        mvaddnstr(y0 + line++, x0, state, cols);
    int nx = m->spec.nx, ny = m->spec.ny;
    const int lw = 9; /* y labels */
    if (line + ny + 3 > rows || lw + nx > cols) {
        mvaddnstr(y0 + line, x0, "(the window is too small for this map; M maps it anew)", cols);
        return;
    }
    int cx = -1, cy = -1;
    bool inside = current && cell_of(t, &t->params, &cx, &cy);
    for (int r = 0; r < ny; r++) {
        int iy = ny - 1 - r; /* y up */
        char label[32];
        if (r == 0 || r == ny - 1)
            snprintf(label, sizeof label, "%8.4g ", m->ys[iy]);
        else if (r == ny / 2)
            snprintf(label, sizeof label, "%8.8s ", short_name(m->spec.y_name));
        else
            snprintf(label, sizeof label, "%8s ", "");
        mvaddnstr(y0 + line + r, x0, label, lw);
        move(y0 + line + r, x0 + lw);
        for (int ix = 0; ix < nx; ix++) {
            bool here = inside && ix == cx && iy == cy;
            bool cursor = ix == t->map_cx && iy == t->map_cy;
            if (here) {
                attr_t a = A_BOLD | (cursor ? A_REVERSE : 0);
                attron(a);
                addstr("@");
                attroff(a);
            } else {
                put_glyph(t, cell_kind(m, iy, ix), cursor, false);
            }
        }
    }
    line += ny;
    char xl[64], xr[64], axis[256];
    snprintf(xl, sizeof xl, "%.4g", m->xs[0]);
    snprintf(xr, sizeof xr, "%.4g", m->xs[nx - 1]);
    int mid = nx - (int)strlen(xl) - (int)strlen(xr);
    snprintf(axis, sizeof axis, "%*s%s%*s%s", lw, "", xl, mid > 0 ? mid : 1, "", xr);
    mvaddnstr(y0 + line, x0, axis, cols);
    char xname[100];
    snprintf(xname, sizeof xname, " %s ", short_name(m->spec.x_name));
    if (mid > (int)strlen(xname))
        mvaddnstr(y0 + line, x0 + lw + (int)strlen(xl) + (mid - (int)strlen(xname)) / 2, xname, cols);
    line++;
    /* the legend */
    move(y0 + line, x0);
    for (int k = CELL_NONE; k <= CELL_DOUBLE; k++) { /* the regimes; ! and ? are rare */
        put_glyph(t, k, false, false);
        addch(' ');
        addstr(kind_name[k]);
        addstr("  ");
    }
    attron(A_BOLD);
    addstr("@");
    attroff(A_BOLD);
    addstr(inside ? " current" : current ? " current: off the map" : "");
    line++;
    /* the cursor's cell */
    if (line < rows) {
        int ix = t->map_cx, iy = t->map_cy;
        int kind = cell_kind(m, iy, ix);
        double per = td_map_cell(m, TD_MAP_PERIOD, TD_SWEEP_UP, iy, ix);
        char period[32], buf[256];
        if (per > 0)
            snprintf(period, sizeof period, "period-%d", (int)per);
        else
            snprintf(period, sizeof period, "%s", kind == CELL_FAILED ? "failed" : "no period");
        snprintf(buf, sizeof buf, "%s %s at %s %.4g, %s %.4g", period, kind_name[kind], short_name(m->spec.x_name),
                 m->xs[ix], short_name(m->spec.y_name), m->ys[iy]);
        mvaddnstr(y0 + line, x0, buf, cols);
    }
}
