/* tribodyn tui: the explorer. The terminal, the input loop, the worker
 * hand-over and the scripted input of the tests. */
#include <errno.h>
#include <fcntl.h>
#include <langinfo.h>
#include <limits.h>
#include <locale.h>
#include <math.h>
#include <ncurses.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cairo.h>

#include "cli.h"
#include "td_atomic.h"
#include "commands.h"
#include "td_figures.h"
#include "tui.h"

/* ---- the terminal, restored whatever happens ---- */

static volatile sig_atomic_t screen_active;
/* SIGINT, SIGTERM, SIGHUP: the handler runs on whichever thread the signal
 * lands on (the worker's, a sweep's OpenMP threads, chafa's pool), the input
 * loop reads it: a lock-free atomic, which a handler may store to (C11
 * 7.14.1.1) and another thread may read, where a volatile sig_atomic_t is
 * safe for the handler's own thread only */
_Static_assert(ATOMIC_INT_LOCK_FREE == 2, "atomic_int is lock-free");
static atomic_int stop_requested;
static int saved_stderr = -1;
static SCREEN *screen;

static void restore_terminal(void)
{
    if (screen_active) {
        screen_active = 0;
        endwin();
    }
    if (screen) {
        delscreen(screen);
        screen = NULL;
    }
    if (saved_stderr >= 0) {
        dup2(saved_stderr, STDERR_FILENO);
        close(saved_stderr);
        saved_stderr = -1;
    }
}

static void on_stop(int sig)
{
    atomic_store(&stop_requested, sig);
}

/* A crash must not leave the terminal in raw mode: endwin() is not
 * async-signal-safe, but the process is dying anyway and a usable shell
 * matters more. */
static void on_crash(int sig)
{
    if (screen_active) {
        screen_active = 0;
        endwin();
    }
    signal(sig, SIG_DFL);
    raise(sig);
}

static void install_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
    sa.sa_handler = on_crash;
    sa.sa_flags = SA_RESETHAND;
    sigaction(SIGSEGV, &sa, NULL);
    sigaction(SIGBUS, &sa, NULL);
    sigaction(SIGFPE, &sa, NULL);
    sigaction(SIGABRT, &sa, NULL);
    sigaction(SIGILL, &sa, NULL);
}

/* Library chatter on stderr (Mesa, fontconfig) would scribble over the
 * screen: send it to a log file while the explorer runs. */
static void quiet_stderr(void)
{
    const char *dir = getenv("TMPDIR");
    char path[PATH_MAX];
    /* a name of its own (mkstemp: O_EXCL): a predictable one in /tmp could
     * be a link another user planted, and O_TRUNC would empty its target */
    int n = snprintf(path, sizeof path, "%s/tribodyn-tui-XXXXXX", dir && *dir ? dir : "/tmp");
    int fd = n > 0 && (size_t)n < sizeof path ? mkstemp(path) : -1;
    if (fd < 0)
        fd = open("/dev/null", O_WRONLY);
    if (fd < 0)
        return;
    saved_stderr = dup(STDERR_FILENO);
    dup2(fd, STDERR_FILENO);
    close(fd);
    unlink(path); /* nobody reads it after we are gone */
}

/* A program killed with SIGKILL (or a crash the handler could not catch)
 * leaves the terminal raw. ncurses saves the modes it finds as the "shell
 * modes" that endwin() restores, so without this a clean quit after such a
 * kill would leave the terminal raw again: line mode with echo is what a
 * shell hands to a program it starts. */
static void sane_shell_modes(int fd)
{
    struct termios tio;
    if (tcgetattr(fd, &tio) != 0)
        return;
    tcflag_t want_l = ICANON | ECHO | ECHOE | ECHOK | ISIG | IEXTEN;
    if ((tio.c_lflag & (ICANON | ECHO)) == (ICANON | ECHO))
        return;
    tio.c_lflag |= want_l;
    tio.c_iflag |= ICRNL | IXON;
    tio.c_oflag |= OPOST | ONLCR;
    tcsetattr(fd, TCSANOW, &tio);
}

static bool start_screen(tui *t, td_cli *cli)
{
    sane_shell_modes(STDOUT_FILENO);
    /* an unknown TERM (kitty, foot on a Debian without their terminfo) must
     * not end the program: fall back to a terminal everyone has */
    static const char *const fallbacks[] = {NULL, "xterm-256color", "xterm", "vt100"};
    SCREEN *scr = NULL;
    for (size_t i = 0; i < sizeof fallbacks / sizeof fallbacks[0] && !scr; i++)
        scr = newterm(fallbacks[i], stdout, stdin);
    if (!scr) {
        cli_error(cli, "cannot open the terminal (TERM=%s)", getenv("TERM") ? getenv("TERM") : "");
        return false;
    }
    set_term(scr);
    screen = scr;
    screen_active = 1;
    cbreak();
    noecho();
    keypad(stdscr, TRUE);
    set_escdelay(25);
    curs_set(0);
    t->colors = has_colors() && !getenv("NO_COLOR");
    if (t->colors) {
        start_color();
        use_default_colors();
        static const short fg[] = {0, COLOR_CYAN, COLOR_YELLOW, COLOR_GREEN, COLOR_MAGENTA, COLOR_RED, COLOR_BLUE,
                                   COLOR_WHITE};
        for (short i = 1; i <= 7; i++)
            init_pair(i, fg[i], -1);
        init_pair(8, COLOR_BLACK, COLOR_CYAN);  /* status bar */
        init_pair(9, COLOR_RED, -1);            /* errors */
        init_pair(10, COLOR_WHITE, COLOR_BLUE); /* title */
        init_pair(11, COLOR_WHITE, -1);
    }
    return true;
}

/* ---- the worker hand-over ---- */

static void film_key(const td_params *p, char *key, size_t size)
{
    td_film_key(p, key, size);
}

static void drop_surface(tui *t)
{
    if (t->surface_img)
        cairo_surface_destroy(t->surface_img);
    t->surface_img = NULL;
    t->surface_failed = false;
}

void tui_request_sweep(tui *t, bool asked)
{
    if (t->have_sweep && tui_same_params(&t->sweep_params, &t->params))
        return;
    if (asked)
        t->sweep_stopped = false;
    /* cancelled or failed at these very parameters: B asks again, the
     * view alone does not (a cancel would otherwise start it anew) */
    if (t->sweep_stopped && tui_same_params(&t->sweep_stop_params, &t->params))
        return;
    if (t->worker.running)
        return; /* asked again when the worker is done */
    if (!tui_worker_start(&t->worker, JOB_SWEEP, &t->params, false))
        tui_set_message(t, true, "cannot start the computation (out of threads)");
}

static bool steady_spectrum(const td_run_result *r, td_spectrum *out)
{
    return r->rec.samples > 1 && td_spectrum_of_record(&r->rec, r->steady.steady_periods, out, NULL) == TD_OK;
}

/* the spectra of a new result's steady window and of its conventional
 * run; the one before goes with the previous run (the overlays) */
static void update_spectra(tui *t)
{
    if (t->have_prev_spectrum)
        td_spectrum_free(&t->prev_spectrum);
    t->prev_spectrum = t->spectrum;
    t->have_prev_spectrum = t->have_spectrum;
    memset(&t->spectrum, 0, sizeof t->spectrum);
    t->have_spectrum = steady_spectrum(&t->cur.run, &t->spectrum);
    if (t->have_conv_spectrum)
        td_spectrum_free(&t->conv_spectrum);
    t->have_conv_spectrum = t->cur.have_conv && steady_spectrum(&t->cur.conv_run, &t->conv_spectrum);
}

void tui_request_run(tui *t)
{
    /* a newer request makes a running dynamics job obsolete; a film table
     * in the making is kept (the new run will want it too) */
    if (t->worker.running) {
        if (t->worker.kind == JOB_RUN)
            atomic_store(&t->worker.cancel, 1);
        /* so is a sweep of other parameters or switches (a film sweep takes
         * seconds); the new ones are swept after the run if the view wants */
        if ((t->worker.kind == JOB_SWEEP || t->worker.kind == JOB_MAP) &&
            !tui_same_params(&t->worker.params, &t->params))
            atomic_store(&t->worker.cancel, 1);
        t->pending_run = true;
        return;
    }
    char key[1024];
    film_key(&t->params, key, sizeof key);
    if (t->have_film && strcmp(key, t->film_key) != 0) {
        drop_surface(t);
        td_film_table_free(&t->film);
        t->have_film = false;
        t->film_failed = false;
    }
    t->pending_run = false;
    t->measuring = true;
    t->last_key_ms = td_now_ms();
    if (!tui_worker_start(&t->worker, JOB_RUN, &t->params, t->overlay == OVERLAY_CONVENTIONAL))
        tui_set_message(t, true, "cannot start the computation (out of threads)");
}

void tui_request_film(tui *t)
{
    /* a request made while another job ran may find the table there by now
     * (that job built it): it is done, and a scripted wait must not wait for it */
    /* the oscillator has no oil film (its film views say so): nothing to build */
    if (t->have_film || t->params.osc_enabled) {
        t->pending_film = false;
        return;
    }
    if (t->worker.running) {
        t->pending_film = true;
        return;
    }
    t->pending_film = false;
    if (!tui_worker_start(&t->worker, JOB_FILM, &t->params, false))
        tui_set_message(t, true, "cannot start the computation (out of threads)");
}

void tui_request_surface(tui *t)
{
    if (!t->have_film || t->surface_failed || t->params.osc_enabled)
        return;
    if (t->surface_img && t->surface_img_pressure == t->surface_pressure)
        return;
    if (t->worker.running)
        return; /* asked again when the worker is done */
    t->worker.surface_of = &t->film;
    t->worker.surface_pressure = t->surface_pressure;
    t->worker.image = NULL;
    if (!tui_worker_start(&t->worker, JOB_SURFACE, &t->params, false))
        tui_set_message(t, true, "cannot start the computation (out of threads)");
}

static void take_film(tui *t, td_film_table *f, const td_params *p)
{
    drop_surface(t);
    if (t->have_film)
        td_film_table_free(&t->film);
    t->film = *f;
    memset(f, 0, sizeof *f);
    t->have_film = true;
    t->film_failed = false;
    film_key(p, t->film_key, sizeof t->film_key);
    if (t->profile_at <= 0 || t->profile_at >= t->film.positions) {
        /* start the profile view at the pitch point */
        t->profile_at = 0;
        double sp = t->have_cur ? t->cur.model.gear.s_p_m : 0.0;
        for (int i = 0; i < t->film.positions; i++)
            if (fabs(t->film.s_m[i] - sp) < fabs(t->film.s_m[t->profile_at] - sp))
                t->profile_at = i;
    }
}

bool tui_poll_worker(tui *t)
{
    tui_worker *w = &t->worker;
    if (!w->running || !atomic_load(&w->done))
        return w->running; /* keep the progress bar moving */
    tui_worker_join(w);
    if (w->kind == JOB_PNG) { /* drawn and written: its copy of the view goes */
        tui_png_view_free(w->png_view);
        w->png_view = NULL;
    }
    /* a result clears what an earlier cancel said (it is no longer true
     * that the previous results are what is on screen) */
    if (w->status == TD_OK && w->kind == JOB_RUN && (strncmp(t->message, "cancelled; the previous", 23) == 0 ||
                               strncmp(t->message, "cancelling:", 11) == 0))
        tui_set_message(t, false, "done: the result of the parameters on screen");
    if (w->kind == JOB_RUN && w->status == TD_OK)
        t->last_run_end = RUN_END_OK;
    else if (w->kind == JOB_RUN && w->status == TD_ERR_CANCELLED && !t->pending_run)
        t->last_run_end = RUN_END_CANCELLED;
    else if (w->kind == JOB_RUN && w->status != TD_ERR_CANCELLED)
        t->last_run_end = RUN_END_FAILED;
    if (w->status == TD_OK && w->kind == JOB_RUN) {
        if (t->have_prev)
            tui_result_free(&t->prev);
        t->prev = t->cur;
        t->have_prev = t->have_cur;
        t->cur = w->result;
        t->have_cur = true;
        memset(&w->result, 0, sizeof w->result);
        update_spectra(t);
        if (t->cur.model.has_film) {
            td_film_table copy;
            if (td_film_table_copy(&copy, &t->cur.model.film, NULL) == TD_OK)
                take_film(t, &copy, &t->cur.params);
        }
        if (!t->cur.run.valid) /* a result that is not physical is said, as the batch commands say it */
            tui_set_message(t, true, "WARNING not physical: %s", t->cur.run.validity);
        else if (t->cur.model.film_note[0])
            tui_set_message(t, false, "note: %s", t->cur.model.film_note);
        else if (strncmp(t->message, "computing", 9) == 0 || t->message_sticky)
            tui_set_message(t, false, t->cur.params.osc_enabled
                                          ? "oscillator mode: edit its keys in [oscillator]; 1-5 views; ? shows every key"
                                          : "s, n, t toggle the oil film terms; 1-9 views; ? shows every key");
    } else if (w->status == TD_OK && w->kind == JOB_FILM) {
        take_film(t, &w->film, &w->params);
    } else if (w->kind == JOB_PNG && w->status == TD_OK) {
        tui_set_message(t, false, "wrote %s%s", w->figure_path, w->png_image ? "" : " (and its CSV)");
    } else if (w->kind == JOB_FIGURES && (w->status == TD_OK || w->figures_written > 0)) {
        if (w->status != TD_OK)
            tui_set_message(t, true, "wrote %d figures, then: %s", w->figures_written, w->err.msg);
        else if (w->figure < 0)
            tui_set_message(t, false, "wrote %d figures to ./figures (with CSV data)", w->figures_written);
        else
            tui_set_message(t, false, "wrote %s (and its CSV)", w->figure_path);
    } else if (w->status == TD_OK && w->kind == JOB_SWEEP) {
        if (t->have_sweep)
            td_sweep_free(&t->sweep);
        t->sweep = w->sweep;
        memset(&w->sweep, 0, sizeof w->sweep);
        t->have_sweep = true;
        t->sweep_params = w->params;
        t->sweep_stopped = false;
        int bad = 0, failed = td_sweep_failed(&t->sweep);
        for (int i = 0; i < t->sweep.n; i++)
            bad += (t->sweep.has_up && t->sweep.up.valid[i] == 0) + (t->sweep.has_down && t->sweep.down.valid[i] == 0);
        if (bad || failed)
            tui_set_message(t, true, "WARNING sweep: %d values not physical, %d failed (tribodyn sweep --json: valid, "
                            "validity)", bad, failed);
    } else if (w->status == TD_OK && w->kind == JOB_MAP) {
        tui_map_take(t, w);
    } else if (w->status == TD_ERR_CANCELLED && w->kind == JOB_MAP && !t->pending_run) {
        tui_map_stopped(t, w, false);
    } else if (w->status == TD_OK && w->kind == JOB_SURFACE) {
        drop_surface(t);
        t->surface_img = w->image;
        t->surface_img_pressure = w->surface_pressure;
        w->image = NULL;
    } else if (w->status == TD_ERR_CANCELLED && w->kind == JOB_SWEEP && !t->pending_run) {
        /* Esc (a sweep made obsolete by new parameters leaves pending_run) */
        t->sweep_stopped = true;
        t->sweep_stop_failed = false;
        t->sweep_stop_params = w->params;
        tui_set_message(t, false, "%s", t->have_sweep ? "sweep cancelled; the previous sweep stays, marked (B sweeps again)"
                                                      : "sweep cancelled; B sweeps again");
    } else if (w->status == TD_ERR_CANCELLED) {
        if (!t->pending_run)
            tui_set_message(t, false, "cancelled; the previous results stay");
    } else {
        if (w->kind == JOB_RUN) {
            char model[64];
            tui_model_label(&w->params, model, sizeof model);
            tui_set_message(t, true, "run of the %s model failed: %s", model, w->err.msg);
            t->message_sticky = true;
        } else {
            tui_set_message(t, true, "%s", w->err.msg);
        }
        if (w->kind == JOB_FILM)
            t->film_failed = true;
        if (w->kind == JOB_SURFACE)
            t->surface_failed = true;
        if (w->kind == JOB_SWEEP) {
            t->sweep_stopped = t->sweep_stop_failed = true;
            t->sweep_stop_params = w->params;
        }
        if (w->kind == JOB_MAP)
            tui_map_stopped(t, w, true);
        t->measuring = false;
    }
    if (t->pending_run)
        tui_request_run(t);
    else if (t->pending_film || (tui_view_get(t->view)->needs_film && !t->have_film && !t->film_failed))
        tui_request_film(t);
    else if (t->view == VIEW_SURFACE)
        tui_request_surface(t);
    else if (t->view == VIEW_SWEEP)
        tui_request_sweep(t, false);
    else if (t->view == VIEW_MAP)
        tui_request_map(t, false);
    return true;
}

/* ---- input ---- */

static void prompt_key(tui *t, int key)
{
    if (t->prompt == PROMPT_ASK) {
        tui_ask_key(t, key);
        return;
    }
    if (t->prompt == PROMPT_LOAD && key == '\t') {
        tui_load_complete(t);
        return;
    }
    t->completions[0] = '\0';
    if (t->prompt == PROMPT_QUIT) {
        if (key == 'y' || key == 'Y') {
            t->prompt = PROMPT_SAVE;
            snprintf(t->input, sizeof t->input, "%s", t->preset_path[0] ? t->preset_path : "tribodyn.ini");
            t->input_len = (int)strlen(t->input);
            t->quit_after_save = true;
        } else if (key == 'n' || key == 'N') {
            t->quit = true;
        } else if (key == 'c' || key == 'C' || key == 27) {
            t->prompt = PROMPT_NONE;
            tui_set_message(t, false, "not quitting");
        }
        return;
    }
    if (key == 27) {
        t->prompt = PROMPT_NONE;
        t->quit_after_save = false;
        tui_set_message(t, false, "cancelled; nothing changed");
    } else if (key == '\n' || key == '\r' || key == KEY_ENTER) {
        int which = t->prompt;
        t->prompt = PROMPT_NONE;
        t->input[t->input_len] = '\0';
        if (which == PROMPT_EDIT) {
            tui_param_accept(t);
        } else if (which == PROMPT_SAVE) {
            tui_save_request(t, t->input);
        } else if (which == PROMPT_LOAD) {
            tui_preset_load(t, t->input);
        } else if (which == PROMPT_SEARCH) {
            tui_param_search(t, t->input);
        } else if (which == PROMPT_MAP) {
            tui_map_accept(t);
        }
    } else if (key == KEY_BACKSPACE || key == 127 || key == 8) {
        if (t->input_len > 0)
            t->input[--t->input_len] = '\0';
    } else if (key == 21) { /* Ctrl-U */
        t->input_len = 0;
        t->input[0] = '\0';
    } else if (key >= 32 && key < 127 && t->input_len < (int)sizeof t->input - 1) {
        t->input[t->input_len++] = (char)key;
        t->input[t->input_len] = '\0';
    }
}

void tui_input(tui *t, int key)
{
    if (key == KEY_RESIZE) {
        tui_images_forget(t); /* the terminal may have dropped it; placed anew */
        t->dirty_screen = true;
        return;
    }
    if (t->prompt != PROMPT_NONE) {
        prompt_key(t, key);
        return;
    }
    if (!tui_handle_key(t, key))
        tui_set_note(t, "no action on that key (? shows the keys)");
}

/* ---- the program ---- */

static void usage(void)
{
    puts("usage: tribodyn [tui] [--preset FILE] [--set SECTION.KEY=VALUE] [--no-cache] [--images MODE]\n"
         "\n"
         "The explorer: parameters on the left, the plot on the right. ? shows the keys.\n"
         "s, n and t toggle the oil film stiffness, normal damping and tangential damping;\n"
         "1-9 switch views; o overlays the conventional model or the previous run; p renders\n"
         "the view to PNG. Works over SSH, in 80 x 24 and up, with or without colours.\n"
         "\n"
         "  --images MODE  the 3-D view as text cells (off, the default) or as sixel or\n"
         "                 kitty inline images, for terminals that show them (key I)\n"
         "  --script FILE  read keys from FILE instead of the keyboard (for tests):\n"
         "                 key K | type TEXT | wait | dump FILE | resize COLSxROWS | timing FILE");
}

int cmd_tui(int argc, char **argv)
{
    double t_start = td_now_ms();
    td_cli cli = {.command = "tui"};
    const char *script = NULL, *images_text = NULL;
    const cli_option opts[] = {{"script", &script, NULL, CLI_INPUT}, {"images", &images_text, NULL, CLI_VALUE}, {0}};
    if (cli_parse(&cli, argc, argv, opts) != TD_EXIT_OK)
        return TD_EXIT_USAGE;
    if (cli.help) {
        usage();
        return TD_EXIT_OK;
    }
    int images = images_text ? tui_images_parse(images_text) : IMAGES_OFF;
    if (images < 0) {
        cli_error(&cli, "--images %s: expected off, sixel or kitty", images_text);
        return TD_EXIT_USAGE;
    }
    static tui t; /* large; one per process */
    memset(&t, 0, sizeof t);
    int rc = cli_load_params(&cli, &t.params, t.preset_label, sizeof t.preset_label);
    if (rc != TD_EXIT_OK)
        return rc;
    t.saved = t.params;
    tui_param_cursor_to_mode(&t);
    t.images = (tui_images)images;
    if (cli.preset)
        cli_resolve_preset(cli.preset, t.preset_path, sizeof t.preset_path);
    if (script && !(t.script = fopen(script, "r"))) {
        cli_error(&cli, "cannot read the script %s: %s", script, strerror(errno));
        return TD_EXIT_FAIL;
    }
    struct stat script_st;
    if (t.script && fstat(fileno(t.script), &script_st) == 0 && S_ISDIR(script_st.st_mode)) {
        cli_error(&cli, "cannot read the script %s: it is a directory; give a file of commands", script);
        fclose(t.script);
        return TD_EXIT_FAIL;
    }
    if (!isatty(STDOUT_FILENO) && !script) {
        cli_error(&cli, "the explorer needs a terminal; for scripts use tribodyn run, film, figures");
        return TD_EXIT_USAGE;
    }
    /* keys come from the terminal: from /dev/null or a pipe getch() would
     * return at once forever (a busy loop) */
    if (!isatty(STDIN_FILENO) && !script) {
        cli_error(&cli, "the explorer reads keys from a terminal, and standard input is not one; run it in a "
                        "terminal, or give --script FILE");
        return TD_EXIT_FAIL;
    }
    if (!(t.cache = cli_film_cache(&cli, 2, NULL)))
        return TD_EXIT_FAIL;
    t.worker.cache = t.cache;
    setlocale(LC_ALL, "");
    setlocale(LC_NUMERIC, "C"); /* presets and CSV stay C-locale */
    t.utf8 = strcmp(nl_langinfo(CODESET), "UTF-8") == 0;
    install_signals();
    atexit(restore_terminal);
    quiet_stderr();
    if (!start_screen(&t, &cli)) {
        restore_terminal();
        return TD_EXIT_FAIL;
    }
    t.view = VIEW_DISPLACEMENT;
    t.surface_pressure = true;
    t.t_lo = 0.0;
    t.t_hi = 10.0; /* the transient from rest and the first steady periods */
    t.focus_params = true;
    tui_map_axes_default(&t.map_want);
    tui_set_message(&t, false, "computing the paper's case; ? shows the keys");
    tui_request_run(&t);
    t.dirty_screen = true;
    bool had_result = false;
    int killed_by = 0; /* SIGTERM or SIGHUP: the exit status says so */
    while (!t.quit) {
        int sig = atomic_exchange(&stop_requested, 0);
        if (sig == SIGINT) {
            /* Ctrl-C is q: it asks before unsaved edits are lost, and a
             * second Ctrl-C at that question quits without saving */
            if (t.prompt == PROMPT_QUIT)
                break;
            t.prompt = PROMPT_NONE;
            tui_quit_request(&t);
            t.dirty_screen = true;
            if (t.quit)
                break;
        } else if (sig) {
            killed_by = sig;
            break;
        }
        bool busy = tui_poll_worker(&t);
        if (t.have_cur && !had_result) {
            had_result = true;
            t.first_result_pending = true;
        }
        if (busy || t.dirty_screen || t.first_result_pending) {
            tui_draw(&t);
            t.dirty_screen = false;
            if (t.first_result_pending) {
                t.first_result_pending = false;
                t.first_result_ms = td_now_ms() - t_start;
            }
            if (t.measuring && !t.worker.running && t.have_cur) {
                t.key_to_frame_ms = td_now_ms() - t.last_key_ms;
                t.measuring = false;
            }
        }
        if (t.script) {
            if (t.script_waiting) {
                if (t.worker.running || t.pending_run || t.pending_film) {
                    napms(5);
                    continue;
                }
                t.script_waiting = false;
            }
            if (!tui_script_step(&t))
                break;
            t.dirty_screen = true;
            continue;
        }
        timeout(t.worker.running ? 50 : 500);
        int key = getch();
        if (key == ERR)
            continue;
        tui_input(&t, key);
        t.dirty_screen = true;
    }
    if (t.worker.running) {
        atomic_store(&t.worker.cancel, 1);
        while (!atomic_load(&t.worker.done))
            napms(5);
        tui_worker_join(&t.worker);
        if (t.worker.status == TD_OK && t.worker.kind == JOB_RUN)
            tui_result_free(&t.worker.result);
        if (t.worker.status == TD_OK && t.worker.kind == JOB_FILM)
            td_film_table_free(&t.worker.film);
        if (t.worker.status == TD_OK && t.worker.kind == JOB_SURFACE && t.worker.image)
            cairo_surface_destroy(t.worker.image);
        if (t.worker.status == TD_OK && t.worker.kind == JOB_SWEEP)
            td_sweep_free(&t.worker.sweep);
        if (t.worker.status == TD_OK && t.worker.kind == JOB_MAP)
            td_map_free(&t.worker.map);
    }
    tui_png_view_free(t.worker.png_view);
    restore_terminal();
    if (t.have_cur)
        tui_result_free(&t.cur);
    if (t.have_prev)
        tui_result_free(&t.prev);
    if (t.have_film)
        td_film_table_free(&t.film);
    drop_surface(&t);
    if (t.have_spectrum)
        td_spectrum_free(&t.spectrum);
    if (t.have_conv_spectrum)
        td_spectrum_free(&t.conv_spectrum);
    if (t.have_prev_spectrum)
        td_spectrum_free(&t.prev_spectrum);
    if (t.have_sweep)
        td_sweep_free(&t.sweep);
    if (t.have_map)
        td_map_free(&t.map);
    td_film_cache_free(t.cache);
    if (t.script)
        fclose(t.script);
    return killed_by ? 128 + killed_by : TD_EXIT_OK;
}
