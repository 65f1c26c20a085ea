/* The explorer's keys: one table for the bindings, the help screen and the
 * function-key bar. */
#include <ncurses.h>
#include <stdio.h>
#include <string.h>

#include "td_film.h"
#include "tui.h"
#include "tui_layout.h"

typedef void (*action_fn)(tui *t);

typedef struct {
    int key, key2;           /* two keys may do the same */
    const char *keys;        /* as shown in help */
    const char *help;
    action_fn fn;
} binding;

void tui_quit_request(tui *t)
{
    if (tui_params_dirty(t)) {
        t->prompt = PROMPT_QUIT;
        return;
    }
    t->quit = true;
}

static void help(tui *t)
{
    t->help = !t->help;
    t->help_scroll = 0;
}

/* the oscillator has no oil film: a switch would change nothing but the label */
static bool film_applies(tui *t)
{
    if (!t->params.osc_enabled)
        return true;
    tui_set_message(t, true, "the oscillator has no oil film: s, n, t and e switch the gear pair's film terms "
                             "(set oscillator.enabled = off); nothing changed");
    return false;
}

static void toggle(tui *t, bool *field, const char *name)
{
    if (!film_applies(t))
        return;
    *field = !*field;
    tui_set_message(t, false, "%s %s", name, *field ? "on" : "off");
    tui_request_run(t);
}

static void toggle_stiffness(tui *t) { toggle(t, &t->params.film_stiffness, "oil film stiffness"); }
static void toggle_normal(tui *t) { toggle(t, &t->params.normal_damping, "oil film normal damping"); }
static void toggle_tangential(tui *t) { toggle(t, &t->params.tangential_damping, "oil film tangential damping"); }

static void toggle_all(tui *t)
{
    if (!film_applies(t))
        return;
    bool on = !(t->params.film_stiffness && t->params.normal_damping && t->params.tangential_damping);
    t->params.film_stiffness = t->params.normal_damping = t->params.tangential_damping = on;
    tui_set_message(t, false, "%s model", on ? "enhanced" : "conventional");
    tui_request_run(t);
}

static void rerun(tui *t)
{
    t->film_failed = false;
    tui_request_run(t);
    if (tui_view_get(t->view)->needs_film)
        tui_request_film(t);
}

static void cycle_overlay(tui *t)
{
    t->overlay = (tui_overlay)((t->overlay + 1) % 3);
    static const char *const names[] = {"no overlay", "overlay: the conventional model",
                                        "overlay: the previous run"};
    tui_set_message(t, false, "%s", names[t->overlay]);
    if (t->overlay == OVERLAY_CONVENTIONAL && t->have_cur && !t->cur.have_conv &&
        strcmp(td_model_name(&t->cur.params), "conventional") != 0)
        tui_request_run(t);
}

static void set_view(tui *t, tui_view v)
{
    t->view = v;
    if (tui_view_get(v)->needs_film && !t->have_film && !t->film_failed)
        tui_request_film(t);
}

#define VIEW_ACTION(n, v)                                                                                         \
    static void view_##n(tui *t) { set_view(t, v); }
VIEW_ACTION(1, VIEW_DISPLACEMENT)
VIEW_ACTION(2, VIEW_VELOCITY)
VIEW_ACTION(3, VIEW_ACCELERATION)
VIEW_ACTION(4, VIEW_PHASE)
VIEW_ACTION(5, VIEW_POINCARE)
VIEW_ACTION(6, VIEW_PROFILES)
VIEW_ACTION(7, VIEW_STIFFNESS)
VIEW_ACTION(8, VIEW_DAMPING)
VIEW_ACTION(9, VIEW_TANGENTIAL)

static void view_0(tui *t)
{
    set_view(t, VIEW_SURFACE);
    tui_request_surface(t);
}

static void view_spectrum(tui *t) { set_view(t, VIEW_SPECTRUM); }

static void view_sweep(tui *t)
{
    set_view(t, VIEW_SWEEP);
    tui_request_sweep(t, true);
}

static void view_map(tui *t)
{
    set_view(t, VIEW_MAP);
    tui_request_map(t, true);
}

static void map_next_y(tui *t)
{
    set_view(t, VIEW_MAP);
    tui_map_next_y(t);
}

static void map_axes(tui *t)
{
    set_view(t, VIEW_MAP);
    tui_map_prompt(t);
}

static void map_keys(tui *t) { (void)t; } /* the help's line for the map view's arrows and Enter */

static void surface_kind(tui *t)
{
    t->surface_pressure = !t->surface_pressure;
    if (t->view != VIEW_SURFACE)
        set_view(t, VIEW_SURFACE);
    tui_request_surface(t);
}

static void next_view(tui *t) { set_view(t, (tui_view)((t->view + 1) % VIEW_COUNT)); }

static void cycle_images(tui *t)
{
    t->images = (tui_images)((t->images + 1) % IMAGES_COUNT);
    if (t->images == IMAGES_OFF)
        tui_set_message(t, false, "raster views as text cells (works in every terminal)");
    else
        tui_set_message(t, false, "raster views as %s images: the terminal must show %s (I switches)",
                        tui_images_name(t->images), tui_images_name(t->images));
}

/* the time window of the histories, in mesh periods */
static double run_periods(const tui *t)
{
    return t->have_cur ? t->cur.run.rec.poincare - 1 : t->params.periods;
}

static void clamp_window(tui *t, double lo, double hi)
{
    double total = run_periods(t);
    double span = hi - lo;
    if (span < 0.5)
        span = 0.5;
    if (span >= total) {
        t->t_lo = 0.0;
        t->t_hi = 0.0; /* the whole run */
        return;
    }
    if (lo < 0.0)
        lo = 0.0;
    if (lo + span > total)
        lo = total - span;
    t->t_lo = lo;
    t->t_hi = lo + span;
}

static void current_window(const tui *t, double *lo, double *hi)
{
    *lo = t->t_lo;
    *hi = t->t_hi;
    if (*hi <= *lo) {
        *lo = 0.0;
        *hi = run_periods(t);
    }
}

static void zoom_in(tui *t)
{
    double lo, hi;
    current_window(t, &lo, &hi);
    double mid = 0.5 * (lo + hi), half = 0.25 * (hi - lo);
    clamp_window(t, mid - half, mid + half);
}

static void zoom_out(tui *t)
{
    double lo, hi;
    current_window(t, &lo, &hi);
    double mid = 0.5 * (lo + hi), half = hi - lo;
    clamp_window(t, mid - half, mid + half);
}

static void pan(tui *t, double f)
{
    double lo, hi;
    current_window(t, &lo, &hi);
    double d = f * (hi - lo);
    clamp_window(t, lo + d, hi + d);
}

static void pan_left(tui *t) { pan(t, -0.25); }
static void pan_right(tui *t) { pan(t, 0.25); }
static void window_all(tui *t) { t->t_lo = t->t_hi = 0.0; }
static void window_transient(tui *t) { clamp_window(t, 0.0, 10.0); }

static void window_steady(tui *t)
{
    double total = run_periods(t), n = t->params.steady_periods;
    clamp_window(t, total - n, total);
}

static void profile_step(tui *t, int d)
{
    if (!t->have_film)
        return;
    t->profile_at += d;
    if (t->profile_at < 0)
        t->profile_at = 0;
    if (t->profile_at >= t->film.positions)
        t->profile_at = t->film.positions - 1;
}

static void profile_back(tui *t) { profile_step(t, -1); }
static void profile_forward(tui *t) { profile_step(t, 1); }

static void cursor_move(tui *t, int d)
{
    int n = tui_param_count();
    t->cursor += d;
    if (t->cursor < 0)
        t->cursor = 0;
    if (t->cursor >= n)
        t->cursor = n - 1;
    const td_param_key *k = tui_param_key(t->cursor);
    char range[128];
    td_param_describe_range(k, range, sizeof range);
    tui_set_note(t, "[%s] %s%s%s%s: %s; %s", k->section, k->key, k->unit[0] ? " (" : "", k->unit,
                    k->unit[0] ? ")" : "", k->help, range);
}

static void cursor_up(tui *t) { cursor_move(t, -1); }
static void cursor_down(tui *t) { cursor_move(t, 1); }
static void page_up(tui *t) { cursor_move(t, -10); }
static void page_down(tui *t) { cursor_move(t, 10); }
static void edit(tui *t) { tui_param_activate(t); }

static void save(tui *t)
{
    t->prompt = PROMPT_SAVE;
    snprintf(t->input, sizeof t->input, "%s", t->preset_path[0] ? t->preset_path : "tribodyn.ini");
    t->input_len = (int)strlen(t->input);
}

static void load(tui *t) { tui_load_request(t); }

static void search(tui *t)
{
    t->prompt = PROMPT_SEARCH;
    t->input[0] = '\0';
    t->input_len = 0;
}

static void png_view(tui *t) { tui_render_png(t, false); }
static void png_all(tui *t) { tui_render_png(t, true); }

static void cancel(tui *t)
{
    if (t->help) {
        t->help = false;
    } else if (t->worker.running) {
        atomic_store(&t->worker.cancel, 1);
        t->pending_run = t->pending_film = false;
        /* so is a sweep the sweep view waits to start (B during a run):
         * B asks for it again */
        if (t->view == VIEW_MAP && !tui_map_current(t)) {
            t->map_stopped = true;
            t->map_stop_failed = false;
            t->map_stop_params = t->params;
            t->map_stop_axes = t->map_want;
        }
        if (t->view == VIEW_SWEEP && !(t->have_sweep && tui_same_params(&t->sweep_params, &t->params))) {
            t->sweep_stopped = true;
            t->sweep_stop_failed = false;
            t->sweep_stop_params = t->params;
        }
        tui_set_message(t, false, "cancelling: the previous results stay on screen");
    } else if (t->message_sticky) {
        tui_set_message(t, false, "%s", tui_stale(t) ? "the plot stays stale until a run succeeds (r reruns)" : "");
    }
}

static void redraw(tui *t)
{
    tui_images_forget(t);
    clearok(curscr, TRUE);
    t->dirty_screen = true;
}

static const binding bindings[] = {
    {'q', KEY_F(10), "q F10", "quit (asks first if there are unsaved edits)", tui_quit_request},
    {'?', KEY_F(1), "? F1", "this help (Esc closes it)", help},
    {'s', 0, "s", "toggle the oil film stiffness (Eq. 26)", toggle_stiffness},
    {'n', 0, "n", "toggle the oil film normal damping (Eq. 27)", toggle_normal},
    {'t', 0, "t", "toggle the oil film tangential damping (Eq. 28)", toggle_tangential},
    {'e', 0, "e", "all three film terms on (enhanced) or off (conventional)", toggle_all},
    {'r', KEY_F(5), "r F5", "rerun (also retries a failed film table)", rerun},
    {'o', 0, "o", "overlay: none / the conventional model / the previous run", cycle_overlay},
    {'1', 0, "1", "view: displacement history x(t)", view_1},
    {'2', 0, "2", "view: velocity history v(t)", view_2},
    {'3', 0, "3", "view: acceleration history a(t)", view_3},
    {'4', 0, "4", "view: phase plane (x, v)", view_4},
    {'5', 0, "5", "view: Poincare map (one point per mesh period)", view_5},
    {'6', 0, "6", "view: pressure and film profile at one mesh position", view_6},
    {'7', 0, "7", "view: oil film, mesh and combined stiffness along the path", view_7},
    {'8', 0, "8", "view: oil film, mesh and combined normal damping along the path", view_8},
    {'9', 0, "9", "view: oil film tangential damping along the path", view_9},
    {'0', 0, "0", "view: 3-D pressure (or film) over the contact and the path", view_0},
    {'f', 0, "f", "3-D view: switch between pressure and film", surface_kind},
    {'I', 0, "I", "3-D view: text cells, sixel or kitty inline images (for terminals that show them)",
     cycle_images},
    {'S', 0, "S", "view: spectrum of the steady DTE in mesh orders (the model on screen)", view_spectrum},
    {'B', 0, "B", "view: the model on screen swept over omega_e up and down (Esc cancels)", view_sweep},
    {'M', 0, "M", "view: regime map of the model on screen over omega_e and a y axis (Esc cancels)", view_map},
    {'m', 0, "m", "map view: the next y axis (f_m, backlash_um, mesh_damping_ratio, f_e)", map_next_y},
    {'x', 0, "x", "map view: type both axes (x y: omega_e, f_m, f_e or section.key)", map_axes},
    {-2, 0, "Arrows", "map view: move the cursor; Enter sets its cell's two parameters and reruns", map_keys},
    {'\t', 0, "Tab", "next view", next_view},
    {'+', '=', "+", "zoom in on the time axis", zoom_in},
    {'-', '_', "-", "zoom out on the time axis", zoom_out},
    {'[', KEY_LEFT, "[ Left", "pan the time axis back", pan_left},
    {']', KEY_RIGHT, "] Right", "pan the time axis forward", pan_right},
    {'a', 0, "a", "time axis: the whole run", window_all},
    {'T', 0, "T", "time axis: the transient (first 10 periods)", window_transient},
    {'Y', 0, "Y", "time axis: the steady window", window_steady},
    {',', '<', ",", "profile view: previous mesh position", profile_back},
    {'.', '>', ".", "profile view: next mesh position", profile_forward},
    {'k', KEY_UP, "k Up", "parameters: previous key", cursor_up},
    {'j', KEY_DOWN, "j Down", "parameters: next key", cursor_down},
    {KEY_PPAGE, 0, "PgUp", "parameters: ten keys up", page_up},
    {KEY_NPAGE, 0, "PgDn", "parameters: ten keys down", page_down},
    {'\n', KEY_ENTER, "Enter", "edit the selected value (toggles on/off, cycles choices)", edit},
    {'/', 0, "/", "parameters: find a key by name (e.g. /torque)", search},
    {'w', KEY_F(2), "w F2", "save the parameters as a preset (asks before replacing a file)", save},
    {'l', KEY_F(3), "l F3", "load a preset by name or file (Tab completes; asks before unsaved edits are lost)",
     load},
    {'p', 0, "p", "render the view on screen to PNG, as shown (./figures, a name of its own)", png_view},
    {'P', 0, "P", "render the whole figure set to PNG (in ./figures)", png_all},
    {27, 0, "Esc", "close the help; cancel a running computation", cancel},
    {12, 0, "Ctrl-L", "redraw the screen", redraw},
    /* ---- issue 16: the classroom (tui_classroom.c) ---- */
    {'d', 0, "d", "views 1-3: the model on screen minus the conventional model, on its own scale", tui_key_difference},
    {'u', 0, "u", "units: dimensionless x = DTE/b and v, or the DTE in um and um/s", tui_key_units},
    {'c', 0, "c", "keep the run on screen as a snapshot (up to 8, named by model and edits)", tui_snapshot_keep},
    {'C', 0, "C", "list the snapshots; two numbers there overlay them in views 1-5", tui_snapshot_list},
    {KEY_MOUSE, 0, "Mouse", "click a tab or a parameter (again: edit it); the wheel zooms (TRIBODYN_MOUSE=off: none)",
     tui_mouse_event},
};

#define NBIND ((int)(sizeof bindings / sizeof bindings[0]))

int tui_help_lines(void)
{
    return NBIND;
}

void tui_help_line(int i, char *buf, size_t size)
{
    if (i < 0 || i >= NBIND) {
        buf[0] = '\0';
        return;
    }
    snprintf(buf, size, "%-9s %s", bindings[i].keys, bindings[i].help);
}

bool tui_handle_key(tui *t, int key)
{
    if (t->help)
        return tui_help_key(t, key);
    if (tui_snapshot_list_open())
        return tui_snapshot_key(t, key);
    if (t->view == VIEW_MAP && tui_map_key(t, key))
        return true;
    for (int i = 0; i < NBIND; i++)
        if (key == bindings[i].key || (bindings[i].key2 && key == bindings[i].key2)) {
            bindings[i].fn(t);
            return true;
        }
    return false;
}
