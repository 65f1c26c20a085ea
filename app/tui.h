/* The explorer: an ncurses front end over the core pipeline.
 *
 * One thread owns the terminal (ncurses is not thread-safe); computations
 * run on a worker thread that reports progress through atomics and hands
 * its result over when done. Views, keys and help come from tables. */
#ifndef TD_TUI_H
#define TD_TUI_H

#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdio.h>

#include "td_film_cache.h"
#include "td_map.h"
#include "td_pipeline.h"
#include "td_spectrum.h"
#include "td_sweep.h"

/* ---- results the worker hands over ---- */

/* A long run's whole phase path (x, v), decimated on a lattice finer than
 * any screen: the worker makes it with the run, so that the phase plane of
 * the whole run is drawn from it and not from millions of samples (the
 * first frame after the run, or after `a`, in a few ms). x NULL: none (a
 * short run, or a path too long to copy, as chaos is). */
typedef struct {
    double *x, *y;
    int m;
    int grid;                /* the lattice it was made on (cells across) */
} tui_phase_path;

/* The phase path of rec (none when rec is short or the copy too long). */
void tui_phase_path_make(tui_phase_path *p, const td_record *rec);
void tui_phase_path_free(tui_phase_path *p);

typedef struct {
    td_params params;        /* what was computed */
    td_model model;          /* the model the switches select */
    td_run_result run;
    bool have_conv;          /* the conventional model at the same point, for the overlay */
    td_model conv;
    td_run_result conv_run;
    tui_phase_path phase, conv_phase; /* of run and conv_run */
    double ms;               /* wall time of the job */
} tui_result;

void tui_result_free(tui_result *r);

typedef enum { JOB_RUN, JOB_FILM, JOB_SURFACE, JOB_FIGURES, JOB_SWEEP, JOB_PNG, JOB_MAP } tui_job_kind;

typedef struct {
    pthread_t thread;
    bool running;            /* a thread was started and not joined */
    tui_job_kind kind;
    td_params params;
    bool want_conv;
    td_film_cache *cache;
    atomic_int cancel;
    atomic_int done;
    _Atomic double fraction;
    char what[64];           /* progress text: written by the worker, read by tui_worker_what (under a lock) */
    /* the outcome, valid once done */
    td_status status;
    td_error err;
    tui_result result;       /* JOB_RUN */
    td_film_table film;      /* JOB_FILM */
    td_film_origin film_origin;
    const td_film_table *surface_of; /* JOB_SURFACE: the table to draw (the state's; not freed while running) */
    bool surface_pressure;
    /* cairo's own tag for cairo_surface_t, so that this header needs no cairo.h */
    struct _cairo_surface *image;    /* NOLINT(bugprone-reserved-identifier,cert-dcl37-c,cert-dcl51-cpp) */
    td_sweep_result sweep;   /* JOB_SWEEP: the model params select, over omega_e */
    td_map_spec map_spec;    /* JOB_MAP: the map to compute (set before the start) */
    td_map_result map;       /* JOB_MAP: the outcome */
    double map_estimate_s;   /* JOB_MAP: td_map_estimate_s of it */
    int figure;              /* JOB_FIGURES: the figure to write, -1 for the whole set */
    int figures_written;
    char figure_path[4200];  /* JOB_FIGURES, JOB_PNG: the file written */
    /* JOB_PNG: the figure of a view from the explorer's own data (the
     * state's, not freed while running): a sweep, else a spectrum and the
     * one compared with it (NULL: none); labels and file-name tags */
    const td_sweep_result *png_sweep;
    double png_operating_omega_e; /* the sweep's operating point (NaN: not known) */
    const td_spectrum *png_spectrum, *png_cmp;
    char png_model[64], png_tag[64], png_cmp_label[64], png_cmp_tag[64];
    const td_map_result *png_map;    /* JOB_PNG: the map on screen (the state's) */
    struct tui_png_view *png_view;   /* JOB_PNG: a history, phase or Poincare view built by tui_png.c (owned) */
    /* JOB_PNG: the 3-D view's image on screen (the state's) */
    struct _cairo_surface *png_image; /* NOLINT(bugprone-reserved-identifier,cert-dcl37-c,cert-dcl51-cpp) */
    double started_ms;
} tui_worker;

/* Starts a job on its own thread; the worker must be idle (not running).
 * JOB_SURFACE reads surface_of and surface_pressure, JOB_PNG the png_
 * fields, set before. */
bool tui_worker_start(tui_worker *w, tui_job_kind kind, const td_params *p, bool want_conv);
/* A copy of the progress text (the worker may be writing it). */
void tui_worker_what(const tui_worker *w, char *buf, size_t size);
/* Joins a finished (or cancelled) job; true if there was one. */
bool tui_worker_join(tui_worker *w);
/* The values of omega_e the sweep of the model p selects takes. */
int tui_sweep_steps(const td_params *p);


/* ---- the views ---- */

typedef enum {
    VIEW_DISPLACEMENT,
    VIEW_VELOCITY,
    VIEW_ACCELERATION,
    VIEW_PHASE,
    VIEW_POINCARE,
    VIEW_PROFILES,
    VIEW_STIFFNESS,
    VIEW_DAMPING,
    VIEW_TANGENTIAL,
    VIEW_SURFACE,
    VIEW_SPECTRUM,
    VIEW_SWEEP,
    VIEW_MAP,
    VIEW_COUNT
} tui_view;

typedef struct {
    const char *key;         /* the number key */
    const char *name;        /* tab label */
    const char *figure;      /* td_figures name rendered by the PNG key */
    bool needs_film;
} tui_view_info;

const tui_view_info *tui_view_get(tui_view v);

typedef enum { OVERLAY_NONE, OVERLAY_CONVENTIONAL, OVERLAY_PREVIOUS } tui_overlay;

/* Raster views as cells of block symbols (the default: works everywhere),
 * or as inline images for terminals that show them. */
typedef enum { IMAGES_OFF, IMAGES_SIXEL, IMAGES_KITTY, IMAGES_COUNT } tui_images;

typedef struct {
    struct _cairo_surface *img; /* NOLINT(bugprone-reserved-identifier,cert-dcl37-c,cert-dcl51-cpp) */
    tui_images mode;
    int y, x, rows, cols;
} tui_placement;

/* ---- the state ---- */

typedef struct {
    char x[96], y[96];       /* omega_e, f_m, f_e or section.key, as td_map_spec names them */
} tui_map_axes;

typedef struct {
    td_params params;        /* as edited */
    td_params saved;         /* as last loaded or saved */
    char preset_path[1024];  /* file to save to; empty: built-in defaults */
    char preset_label[1024];
    bool no_cache;

    tui_result cur;          /* the latest result */
    bool have_cur;
    tui_result prev;         /* the one before, for the overlay */
    bool have_prev;
    td_film_table film;      /* the film table (from the model, or a film job) */
    bool have_film;
    struct _cairo_surface *surface_img; /* the 3-D view of the film table, rendered off the input loop */
    bool surface_pressure;   /* which: pressure or film */
    bool surface_img_pressure;
    bool surface_failed;
    td_spectrum spectrum;    /* of the current run's steady window */
    bool have_spectrum;
    td_spectrum conv_spectrum; /* of the current result's conventional run (the overlay) */
    bool have_conv_spectrum;
    td_spectrum prev_spectrum; /* of the previous run (the other overlay) */
    bool have_prev_spectrum;
    td_sweep_result sweep;   /* the model of sweep_params swept over omega_e, up and down */
    bool have_sweep;
    td_params sweep_params;  /* the parameters and switches it was swept at */
    /* the sweep of sweep_stop_params was cancelled (Esc) or failed: it is
     * not started again by itself, only by B or other parameters */
    bool sweep_stopped, sweep_stop_failed;
    td_params sweep_stop_params;
    /* the map view (M): the map of map_params (its axes in map.spec); the
     * axes asked for (m cycles y, x prompts for both); the cursor's cell; a
     * map that was cancelled or failed at map_stop_params and map_stop_axes
     * is not started by itself */
    td_map_result map;
    bool have_map;
    td_params map_params;
    tui_map_axes map_want;
    int map_cx, map_cy;
    double map_job_ms;       /* the map job's wall time (film tables included) */
    bool map_stopped, map_stop_failed;
    td_params map_stop_params;
    tui_map_axes map_stop_axes;
    short raster_pair[256 * 256]; /* colour pairs of the raster view, by fg * 256 + bg */
    int raster_next;
    tui_images images;       /* raster views as inline images (off by default) */
    tui_placement image_want;   /* where this frame wants the inline image (img NULL: none) */
    tui_placement image_shown;  /* where the terminal shows one now */
    char film_key[1024];
    bool film_failed;        /* the last film job failed: do not retry until the inputs change */

    tui_worker worker;
    td_film_cache *cache;
    bool pending_run;        /* a rerun was asked for while the worker was busy */
    bool pending_film;

    tui_view view;
    tui_overlay overlay;
    double t_lo, t_hi;       /* time window of the histories, mesh periods; t_hi <= t_lo: whole run */
    int profile_at;          /* position index of the profile view */

    int cursor;              /* selected parameter */
    int scroll;
    bool focus_params;       /* arrows move in the parameter pane (else they pan/zoom the plot) */

    bool help;
    int help_scroll;
    /* the one-line prompt (edit a value, a file name, a question) */
    enum { PROMPT_NONE, PROMPT_EDIT, PROMPT_SAVE, PROMPT_LOAD, PROMPT_QUIT, PROMPT_SEARCH, PROMPT_MAP, PROMPT_ASK } prompt;
    char input[1100];
    int input_len;

    char message[512];
    bool message_error;
    /* a failed run's message: kept by keys that only look around (j/k, /,
     * views) until a key acts on it (an edit, a toggle, r, l, Esc) */
    bool message_sticky;
    /* how the latest run ended: a failed or cancelled one left the previous
     * result on screen (tui_stale) */
    enum { RUN_END_OK, RUN_END_FAILED, RUN_END_CANCELLED } last_run_end;
    /* a question before a file is replaced or edits are lost: the y/n
     * prompt's file and what y does */
    enum { ASK_SAVE, ASK_PNG, ASK_SET, ASK_LOAD } ask_what;
    char ask_path[4200];
    char saved_path[1024];   /* the file this session saved to (w asks before any other) */
    char completions[512];   /* what Tab in the load prompt found, when several */

    bool utf8, colors;
    bool quit;
    bool dirty_screen;
    double last_frame_ms;    /* time to draw the last frame */
    double last_key_ms;      /* when the last key came (for the latency readout) */
    double key_to_frame_ms;  /* from a key that started a run to the frame showing it */
    bool measuring;
    bool quit_after_save;    /* the quit prompt asked to save first */
    bool first_result_pending;
    double first_result_ms;  /* from start to the first frame with a result */
    /* scripted input (tests): keys from a file instead of the terminal */
    FILE *script;
    bool script_waiting;
} tui;

/* ---- parts ---- */

/* The editable keys, in the pane's order. */
int tui_param_count(void);
const td_param_key *tui_param_key(int i);
/* Unsaved edits? */
bool tui_params_dirty(const tui *t);
/* Enter on the selected key: toggle a switch, cycle a choice, or open the
 * edit prompt; accept the prompt's text (refused with the reason, the old
 * value kept, when it is not valid). */
void tui_param_activate(tui *t);
void tui_param_accept(tui *t);
void tui_preset_save(tui *t, const char *path);
/* Moves the cursor to the next key whose name contains text. */
void tui_param_search(tui *t, const char *text);
/* The cursor on the section the parameters use: the first [oscillator] key
 * in oscillator mode (the gear sections are not used there); the top for
 * the gear pair when it was on [oscillator]; else left. */
void tui_param_cursor_to_mode(tui *t);
void tui_preset_load(tui *t, const char *name);

void tui_draw(tui *t);
/* Draws the current view into the rectangle (ncurses, main thread). */
void tui_view_draw(tui *t, int y0, int x0, int rows, int cols);
void tui_set_message(tui *t, bool error, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
/* The same, for keys that only inform (j/k, /): a failed run's message stays. */
void tui_set_note(tui *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* The result on screen was not computed from the parameters on screen (a
 * failed or cancelled run, an edit not yet run); the line saying which
 * value it shows and why (NULL when it is current). tui_stale.c */
bool tui_stale(const tui *t);
const char *tui_stale_reason(const tui *t, char *buf, size_t size);
/* Draws that line (one or two rows of width, from y, x) over the plot;
 * returns the rows it took, 0 when the result is current. */
int tui_stale_draw(tui *t, int y, int x, int width);

/* Handles one key; returns false when the key means nothing here. */
bool tui_handle_key(tui *t, int key);
/* A key from the terminal or a script: a resize, a key of an open prompt,
 * else tui_handle_key (a key that does nothing says so). */
void tui_input(tui *t, int key);
/* The next lines of the --script file (tui_script.c) up to one that waits
 * (a wait, a key whose work runs): false at its end. */
bool tui_script_step(tui *t);

/* Starts the computation the current state needs (or queues it). */
void tui_request_run(tui *t);
/* q, F10 and Ctrl-C: quit, or ask first when there are unsaved edits */
void tui_quit_request(tui *t);
void tui_request_film(tui *t);
void tui_request_surface(tui *t);
/* asked: by the B key (starts again a sweep that was cancelled or failed);
 * else on the way (a new result in the sweep view) */
void tui_request_sweep(tui *t, bool asked);
/* The omega_e of the sweep's parameters (its operating point), known when
 * the run on screen is of them; NaN otherwise. */
double tui_sweep_operating_point(const tui *t);
/* The map view (tui_map.c). A map takes TUI_MAP_TRANSIENT + TUI_MAP_SAMPLED
 * mesh periods per cell; a film model's map is refused when it would take
 * more than TUI_MAP_MAX_S seconds (td_map_estimate_s). */
#define TUI_MAP_TRANSIENT 100
#define TUI_MAP_SAMPLED 50
#define TUI_MAP_MAX_S 20.0
void tui_request_map(tui *t, bool asked);
/* The default axes (omega_e, f_m); m: the next y axis of a few (f_m,
 * backlash_um, mesh_damping_ratio, f_e); x: the prompt for both, and its
 * text accepted (two names; refused with the reason, the axes kept). */
void tui_map_axes_default(tui_map_axes *a);
void tui_map_next_y(tui *t);
void tui_map_prompt(tui *t);
void tui_map_accept(tui *t);
bool tui_map_same_axes(const tui_map_axes *a, const tui_map_axes *b);
/* The map of p over the axes, sized to the plot pane of a rows x cols
 * screen, 0.5 to 1.5 times the current values. */
td_status tui_map_spec(const td_params *p, const tui_map_axes *a, int rows, int cols, td_map_spec *s, td_error *err);
/* The map on screen is of the parameters on screen (but for its two axes) and of the axes asked for. */
bool tui_map_current(const tui *t);
/* The worker's finished map becomes the one on screen (the cursor on the
 * current point, a warning for cells not physical or failed). */
void tui_map_take(tui *t, tui_worker *w);
/* The map job was cancelled (failed: it failed, its message already said):
 * not started again at these parameters and axes until M asks. */
void tui_map_stopped(tui *t, const tui_worker *w, bool failed);
/* Arrows and Enter in the map view; false for other keys. */
bool tui_map_key(tui *t, int key);
void tui_map_draw(tui *t, int y0, int x0, int rows, int cols);
/* Do two parameter sets hold the same values of every key? */
bool tui_same_params(const td_params *a, const td_params *b);
/* The model the switches select, for the screen ("enhanced", "custom S+N")
 * and for file names ("enhanced", "custom-stiffness-normal"). */
void tui_model_label(const td_params *p, char *buf, size_t size);
void tui_model_tag(const td_params *p, char *buf, size_t size);
/* The spectrum the overlay adds to the spectrum view (NULL: none), with
 * its legend label and file-name tag. */
const td_spectrum *tui_overlay_spectrum(const tui *t, const char **label, const char **tag);
/* Draws an image with chafa into the rectangle (colours as the terminal has them). */
void tui_raster_draw(tui *t, struct _cairo_surface *img, int y0, int x0, int rows, int cols);
/* After the frame is on the terminal: shows, moves or removes the inline
 * image the frame asked for (image_want). */
void tui_images_flush(tui *t);
/* The terminal lost or will lose the image (resize, full redraw): removes
 * a kitty placement and places it anew at the next flush. */
void tui_images_forget(tui *t);
/* "off", "sixel", "kitty"; -1 for another name. */
const char *tui_images_name(tui_images m);
int tui_images_parse(const char *name);
/* Collects a finished job and starts a queued one. Returns true if the
 * screen must be redrawn. */
bool tui_poll_worker(tui *t);

/* Help text: one line per binding, from the key table. */
int tui_help_lines(void);
void tui_help_line(int i, char *buf, size_t size);

/* p and P: the view on screen, or the whole figure set, to PNG in
 * ./figures, after a question when the file is there (tui_png.c). */
void tui_render_png(tui *t, bool whole_set);
/* Writes the view on screen to path (built in tui_png.c, or the figure set
 * when path is ""), without a question. */
void tui_render_png_to(tui *t, const char *path);
struct tui_png_view;
void tui_png_view_free(struct tui_png_view *v);
/* Saves the view built for the worker (tui_png.c; on the worker's thread). */
td_status tui_png_view_save(const struct tui_png_view *v, const char *path, double dpi, td_error *err);
/* Writes an image (the 3-D view's) to path as PNG, atomically. */
/* NOLINTNEXTLINE(bugprone-reserved-identifier,cert-dcl37-c,cert-dcl51-cpp) */
td_status tui_png_image_save(struct _cairo_surface *img, const char *path, double dpi, td_error *err);

/* Files (tui_files.c): w's file name accepted (asks before replacing a file
 * this session did not save); l (asks before unsaved edits are lost); p's
 * path: true when it may be written now, else the question is asked (for
 * the whole set when whole_set); y or n at that question; Tab in the load
 * prompt (completes preset names and files, lists several below). */
void tui_save_request(tui *t, const char *path);
void tui_load_request(tui *t);
bool tui_png_request(tui *t, const char *path, bool whole_set);
void tui_ask_key(tui *t, int key);
void tui_load_complete(tui *t);
/* The names Tab found, drawn over the status bar while the load prompt is open. */
void tui_complete_draw(const tui *t, int y, int cols);

#endif
