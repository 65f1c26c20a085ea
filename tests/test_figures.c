/* The figure set: every figure is written, decodes, has the size asked
 * for, is not blank, and has its data beside it; SVG and PDF have valid
 * headers; the 3-D surfaces render (offscreen, no display). The study runs
 * at a light resolution (241 EHL nodes, 60 mesh periods, 6 values in the
 * compare sweep) to stay quick; its map part as the figure set has it. */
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

#include <cairo.h>
#include <cmocka.h>

#include "spawn.h"
#include "td_figures.h"

static td_study S;
#define CONVENTIONAL_MODEL 0 /* td_study.model[0] */
static char dir[256];

static int setup(void **state)
{
    (void)state;
    td_params p;
    td_params_default(&p);
    p.ehl_nodes = 241;
    p.periods = 60;
    p.steady_periods = 20;
    td_error err;
    /* the compare part at 6 values: each costs a film table */
    td_study_parts parts = {true, true, 6, true};
    if (td_study_run_parts(&S, &p, NULL, &parts, NULL, &err) != TD_OK) {
        fprintf(stderr, "study: %s\n", err.msg);
        return -1;
    }
    snprintf(dir, sizeof dir, "/tmp/tribodyn-test-figures-XXXXXX");
    return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    td_study_free(&S);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd) == 0 ? 0 : -1;
}

/* distinct colours and the share of pixels that are not the background */
static void histogram(cairo_surface_t *img, int *colors, double *ink)
{
    int w = cairo_image_surface_get_width(img), h = cairo_image_surface_get_height(img);
    int stride = cairo_image_surface_get_stride(img);
    const unsigned char *data = cairo_image_surface_get_data(img);
    enum { SLOTS = 4096 };
    static unsigned char seen[SLOTS];
    memset(seen, 0, sizeof seen);
    long not_white = 0;
    *colors = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            uint32_t px;
            memcpy(&px, data + (size_t)y * stride + 4 * (size_t)x, 4);
            px &= 0xffffff;
            /* 4 bits per channel is enough to count hues */
            int key = (int)(((px >> 12) & 0xf00) | ((px >> 8) & 0xf0) | ((px >> 4) & 0xf));
            if (!seen[key]) {
                seen[key] = 1;
                (*colors)++;
            }
            not_white += px != 0xffffff;
        }
    *ink = (double)not_white / ((double)w * h);
}

static long file_lines(const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return -1;
    long n = 0;
    int c;
    while ((c = fgetc(f)) != EOF)
        n += c == '\n';
    fclose(f);
    return n;
}

static void every_figure_as_png(void **state)
{
    (void)state;
    const int n = td_figures_count();
    assert_true(n >= 30);
    td_figure_done *done = calloc((size_t)n, sizeof *done);
    td_error err;
    /* every figure, the single panels of the composites too */
    bool *all = calloc((size_t)n, sizeof *all);
    for (int i = 0; i < n; i++)
        all[i] = true;
    assert_int_equal(td_figures_write_set(&S, all, dir, &(td_figure_options){TD_FORMAT_PNG, 100, false, NULL}, 2, NULL, done, &err), TD_OK);
    free(all);
    for (int i = 0; i < n; i++) {
        const char *name = td_figures_entry(i)->name;
        assert_true(done[i].written);
        char want[600];
        snprintf(want, sizeof want, "%s/%s.png", dir, name);
        assert_string_equal(done[i].path, want);
        cairo_surface_t *img = cairo_image_surface_create_from_png(done[i].path);
        if (cairo_surface_status(img) != CAIRO_STATUS_SUCCESS)
            fail_msg("%s does not decode", done[i].path);
        /* the page sizes in points at 100 dpi: at least a journal column wide
         * (the 3-D views: 84 x 63 mm), at most 1400 x 1000 pixels */
        int w = cairo_image_surface_get_width(img), h = cairo_image_surface_get_height(img);
        if (w < (int)(TD_JOURNAL_SINGLE_PT * 100 / 72) || h < 240 || w > 1400 || h > 1000)
            fail_msg("%s: %d x %d pixels", name, w, h);
        int colors;
        double ink;
        histogram(img, &colors, &ink);
        print_message("# %-46s %4d x %-4d %4d colours, %5.1f %% ink\n", name, w, h, colors, 100 * ink);
        if (colors < 4 || ink < 0.01)
            fail_msg("%s looks blank: %d colours, %.2f %% non-white", name, colors, 100 * ink);
        cairo_surface_destroy(img);
        /* the data beside it: a header and at least a few rows */
        char csv[600];
        snprintf(csv, sizeof csv, "%s/%s.csv", dir, name);
        long lines = file_lines(csv);
        if (lines < 5)
            fail_msg("%s: %ld lines of CSV", csv, lines);
    }
    free(done);
    /* nothing half-written left behind: only .png and .csv files */
    char cmd[400];
    snprintf(cmd, sizeof cmd, "test -z \"$(ls -A '%s' | grep -v -e '\\.png$' -e '\\.csv$')\"", dir);
    assert_int_equal(system(cmd), 0);
}

static void svg_and_pdf_headers(void **state)
{
    (void)state;
    const char *names[] = {"stiffness-along-loa", "pressure-surface", "enhanced-vs-conventional-histories",
                           "frequency-response-vs-conventional", "map-omega-e-f-m"};
    const td_format fmts[] = {TD_FORMAT_SVG, TD_FORMAT_PDF};
    for (size_t k = 0; k < sizeof names / sizeof names[0]; k++)
        for (int f = 0; f < 2; f++) {
            int i = td_figures_find(names[k]);
            assert_true(i >= 0);
            char path[4200];
            td_error err;
            assert_int_equal(td_figures_write(&S, i, dir, &(td_figure_options){fmts[f], 100, false, NULL}, path, sizeof path, &err), TD_OK);
            FILE *fp = fopen(path, "rb");
            assert_non_null(fp);
            char head[16] = {0};
            size_t got = fread(head, 1, sizeof head - 1, fp);
            fclose(fp);
            assert_true(got > 5);
            if (fmts[f] == TD_FORMAT_PDF)
                assert_memory_equal(head, "%PDF-", 5);
            else if (strncmp(head, "<?xml", 5) != 0 && strncmp(head, "<svg", 4) != 0)
                fail_msg("%s does not start like SVG: %.15s", path, head);
        }
}

/* The comparison figure draws the study's compare sweep: its CSV holds the
 * two models' p-p and the difference per value, as the sweep has them. */
static void compare_figure_data(void **state)
{
    (void)state;
    const td_sweep_result *r = &S.compare;
    assert_true(S.has_compare && r->has_compare && r->n == 6);
    assert_string_equal(r->model, "enhanced");
    int i = td_figures_find("frequency-response-vs-conventional");
    assert_true(i >= 0);
    assert_true(td_figures_entry(i)->analysis && td_figures_entry(i)->compare);
    char path[4200], csv[4300];
    td_error err;
    assert_int_equal(td_figures_write(&S, i, dir, &(td_figure_options){TD_FORMAT_PNG, 100, false, NULL}, path, sizeof path, &err), TD_OK);
    snprintf(csv, sizeof csv, "%.*s.csv", (int)(strlen(path) - 4), path);
    FILE *f = fopen(csv, "r");
    assert_non_null(f);
    char line[8192];
    int col_e = -1, col_c = -1, col_d = -1, row = 0;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#')
            continue;
        char *save = NULL;
        int c = 0;
        if (col_e < 0) {
            for (char *t = strtok_r(line, ",\n", &save); t; t = strtok_r(NULL, ",\n", &save), c++) {
                if (strcmp(t, "pp_x_enhanced_up") == 0)
                    col_e = c;
                else if (strcmp(t, "pp_x_conventional_up") == 0)
                    col_c = c;
                else if (strcmp(t, "delta_pp_x_percent_enhanced_down") == 0)
                    col_d = c;
            }
            assert_true(col_e >= 0 && col_c >= 0 && col_d >= 0);
            continue;
        }
        /* fields may be empty (the marker columns): split by hand */
        double v[64] = {0};
        int nv = 0;
        for (char *q = line; nv < 64;) {
            v[nv++] = *q == ',' || *q == '\n' ? NAN : strtod(q, NULL);
            q = strchr(q, ',');
            if (!q)
                break;
            q++;
        }
        if (!(row < r->n && nv > col_d && nv > col_e && nv > col_c))
            fail_msg("row %d: %d fields", row, nv);
        assert_true(fabs(v[col_e] - r->up.pp_x[row]) <= 1e-9 * r->up.pp_x[row]);
        assert_true(fabs(v[col_c] - r->compare_up.pp_x[row]) <= 1e-9 * r->compare_up.pp_x[row]);
        double dd = 100.0 * (r->down.pp_x[row] - r->compare_down.pp_x[row]) / r->compare_down.pp_x[row];
        assert_true(fabs(v[col_d] - dd) < 1e-6 * (1.0 + fabs(dd)));
        row++;
    }
    fclose(f);
    assert_int_equal(row, r->n);
    /* a study without the compare part refuses the figure, saying why */
    td_study bare = S;
    bare.has_compare = false;
    assert_int_equal(td_figures_write(&bare, i, dir, &(td_figure_options){TD_FORMAT_PNG, 100, false, NULL}, path, sizeof path, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "compare part"));
}

static void unwritable_directory(void **state)
{
    (void)state;
    char path[4200];
    td_error err;
    td_status st = td_figures_write(&S, 0, "/nonexistent/figures", &(td_figure_options){TD_FORMAT_PNG, 100, false, NULL}, path, sizeof path, &err);
    assert_int_equal(st, TD_ERR_IO);
    assert_non_null(strstr(err.msg, "/nonexistent/figures"));
    assert_int_equal(td_figures_find("no-such-figure"), -1);
}

static bool file_has(const char *path, const char *text)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return false;
    char line[8192];
    bool found = false;
    while (!found && fgets(line, sizeof line, f))
        found = strstr(line, text) != NULL;
    fclose(f);
    return found;
}

/* The explorer's figures: its run's spectrum and its sweep, named by the
 * model they are of, in the file name and the CSV columns. */
static void caller_data_figures(void **state)
{
    (void)state;
    char path[4200], csv[4300];
    td_error err;
    assert_int_equal(td_figures_write_spectrum(&S.spectrum, "enhanced", "enhanced", NULL, NULL, NULL, dir,
                                               TD_FORMAT_PNG, 72, path, sizeof path, &err),
                     TD_OK);
    char want[600];
    snprintf(want, sizeof want, "%s/spectrum-enhanced.png", dir);
    assert_string_equal(path, want);
    snprintf(csv, sizeof csv, "%s/spectrum-enhanced.csv", dir);
    assert_true(file_has(csv, "amplitude_enhanced"));
    assert_true(file_has(csv, "(enhanced model)"));
    assert_int_equal(td_figures_write_spectrum(&S.spectrum, "custom S+N", "custom-stiffness-normal", &S.spectrum,
                                               "conventional", "conventional", dir, TD_FORMAT_PNG, 72, path,
                                               sizeof path, &err),
                     TD_OK);
    snprintf(csv, sizeof csv, "%s/spectrum-custom-stiffness-normal-vs-conventional.csv", dir);
    assert_true(file_has(csv, "amplitude_custom-stiffness-normal"));
    assert_true(file_has(csv, "amplitude_conventional"));
    cairo_surface_t *img = cairo_image_surface_create_from_png(path);
    assert_int_equal(cairo_surface_status(img), CAIRO_STATUS_SUCCESS);
    cairo_surface_destroy(img);
    assert_int_equal(td_figures_write_sweep(&S.sweep, "stiffness", "stiffness", dir, TD_FORMAT_PNG, 72, path,
                                            sizeof path, &err),
                     TD_OK);
    snprintf(want, sizeof want, "%s/sweep-omega-e-stiffness.png", dir);
    assert_string_equal(path, want);
    snprintf(csv, sizeof csv, "%s/sweep-omega-e-stiffness.csv", dir);
    assert_true(file_has(csv, "x_up_stiffness"));
    assert_true(file_has(csv, "amplitude_down_stiffness"));
    assert_true(file_has(csv, "stiffness model"));
    /* a tag that is not a plain file-name part */
    assert_int_equal(td_figures_write_sweep(&S.sweep, "x", "../x", dir, TD_FORMAT_PNG, 72, path, sizeof path, &err),
                     TD_ERR_INVALID);
}

/* ---- the map figure ---- */

/* The CSV beside a map figure: the marked point from its header, and per
 * cell (ix, iy) its hysteresis and hatched columns. */
typedef struct {
    bool marked;
    double mark_x, mark_y;
    int cells, hysteresis, hatched;
    unsigned char hyst[64][64], hatch[64][64];
} map_csv;

static void read_map_csv(const char *path, map_csv *c)
{
    memset(c, 0, sizeof *c);
    FILE *f = fopen(path, "r");
    if (!f)
        fail_msg("%s: cannot open", path);
    char line[1024];
    bool header = false;
    while (fgets(line, sizeof line, f)) {
        const char *at = strstr(line, " at x=");
        if (line[0] == '#') {
            if (strncmp(line, "# marked: ", 10) == 0 && at) {
                assert_int_equal(sscanf(at, " at x=%lf y=%lf", &c->mark_x, &c->mark_y), 2);
                c->marked = true;
            }
            continue;
        }
        if (!header) {
            assert_string_equal(line, "ix,iy,x,y,period_up,regime_up,amplitude_up,period_down,regime_down,"
                                      "amplitude_down,hysteresis,hatched\n");
            header = true;
            continue;
        }
        /* the last two fields are the hysteresis and the hatch */
        int ix = atoi(line), iy = atoi(strchr(line, ',') + 1);
        char *last = strrchr(line, ','), *before = last;
        while (before > line && *--before != ',')
            ;
        assert_true(ix >= 0 && ix < 64 && iy >= 0 && iy < 64);
        c->hyst[iy][ix] = (unsigned char)atoi(before + 1);
        c->hatch[iy][ix] = (unsigned char)atoi(last + 1);
        c->hysteresis += c->hyst[iy][ix];
        c->hatched += c->hatch[iy][ix];
        c->cells++;
    }
    fclose(f);
}

/* A map made by hand, 6 x 4 cells, both directions: the down branch
 * differs from the up branch at three cells (a period, a regime, an
 * amplitude 20 % apart) and not at two more (3 % apart; a failed cell). */
enum { MX = 6, MY = 4 };

typedef struct {
    td_map_result m;
    td_sweep_result rows[MY];
    int period[MY][2][MX];
    td_regime regime[MY][2][MX];
    double amplitude[MY][2][MX];
    signed char valid[MY][2][MX];
    char validity[MY][2][MX][TD_VALIDITY_MAX];
    double xs[MX], ys[MY];
} hand_map;

static void hand_map_make(hand_map *h)
{
    memset(h, 0, sizeof *h);
    td_map_result *m = &h->m;
    td_map_spec_default(&m->spec);
    snprintf(m->spec.x_name, sizeof m->spec.x_name, "omega_e");
    snprintf(m->spec.y_name, sizeof m->spec.y_name, "f_m");
    m->spec.sweep.direction = TD_SWEEP_BOTH;
    m->spec.sweep.continuation = true;
    m->spec.nx = MX;
    m->spec.ny = MY;
    m->spec.x_from = 0.1;
    m->spec.x_to = 0.6;
    m->spec.y_from = 0.1;
    m->spec.y_to = 0.25;
    m->x.kind = TD_SWEEP_OMEGA_E;
    m->y.kind = TD_SWEEP_F_M;
    snprintf(m->x.label, sizeof m->x.label, "omega_e");
    snprintf(m->y.label, sizeof m->y.label, "f_m");
    snprintf(m->model, sizeof m->model, "conventional");
    for (int i = 0; i < MX; i++)
        h->xs[i] = 0.1 + 0.1 * i;
    for (int j = 0; j < MY; j++)
        h->ys[j] = 0.1 + 0.05 * j;
    m->xs = h->xs;
    m->ys = h->ys;
    m->rows = h->rows;
    m->rows_done = MY;
    for (int j = 0; j < MY; j++) {
        td_sweep_result *r = &h->rows[j];
        r->n = MX;
        r->has_up = r->has_down = true;
        for (int d = 0; d < 2; d++) {
            td_sweep_branch *b = d == 0 ? &r->up : &r->down;
            b->period = h->period[j][d];
            b->regime = h->regime[j][d];
            b->amplitude = h->amplitude[j][d];
            b->valid = h->valid[j][d];
            b->validity = h->validity[j][d];
            for (int i = 0; i < MX; i++) {
                b->period[i] = 1;
                b->regime[i] = i < 2 ? TD_REGIME_NO_IMPACT : i == 2 ? TD_REGIME_SINGLE_SIDED : TD_REGIME_DOUBLE_SIDED;
                b->amplitude[i] = 0.2 + 0.5 * i;
                b->valid[i] = 1;
            }
        }
    }
    h->period[1][1][4] = 2;
    h->regime[2][1][4] = TD_REGIME_SINGLE_SIDED;
    h->amplitude[3][1][5] *= 1.2;
    h->amplitude[0][1][5] *= 1.03;
    h->valid[0][1][0] = -1;
    h->period[0][1][0] = 3;
}

static void map_figure_of_a_map(void **state)
{
    (void)state;
    hand_map *h = calloc(1, sizeof *h);
    assert_non_null(h);
    hand_map_make(h);
    /* the three cells made to differ, none else */
    assert_int_equal(td_map_hysteresis_cells(&h->m), 3);
    char path[4200], csv[4300], want[600];
    td_error err;
    const td_format fmts[] = {TD_FORMAT_PNG, TD_FORMAT_SVG, TD_FORMAT_PDF};
    for (int f = 0; f < 3; f++)
        assert_int_equal(td_figures_write_map(&h->m, "hand", dir, fmts[f], 72, path, sizeof path, &err), TD_OK);
    snprintf(want, sizeof want, "%s/map-hand.pdf", dir);
    assert_string_equal(path, want);
    snprintf(csv, sizeof csv, "%s/map-hand.csv", dir);
    map_csv *c = calloc(1, sizeof *c);
    assert_non_null(c);
    read_map_csv(csv, c);
    assert_int_equal(c->cells, MX * MY);
    assert_int_equal(c->hysteresis, 3);
    assert_int_equal(c->hatched, 3);
    assert_true(c->hatch[1][4] && c->hatch[2][4] && c->hatch[3][5]);
    assert_false(c->hatch[0][5] || c->hatch[0][0]);
    /* the Table 1 point (omega_e, f_m of the conventional model's scaling at
     * the defaults: the study ran at them but for the film resolution and
     * the periods) lies inside this map and is marked there */
    const td_scaling *t1 = &S.model[CONVENTIONAL_MODEL].scaling;
    assert_true(c->marked);
    assert_true(file_has(csv, "# marked: Table 1 operating point at"));
    assert_true(fabs(c->mark_x - t1->omega_e) < 1e-8 * t1->omega_e);
    assert_true(fabs(c->mark_y - t1->f_m) < 1e-8 * t1->f_m);
    /* the hatch is drawn: the PNG differs from that of the same map without hysteresis (one branch) */
    snprintf(want, sizeof want, "%s/map-hand.png", dir);
    cairo_surface_t *hatched = cairo_image_surface_create_from_png(want);
    assert_int_equal(cairo_surface_status(hatched), CAIRO_STATUS_SUCCESS);
    for (int j = 0; j < MY; j++)
        h->rows[j].has_down = false;
    assert_int_equal(td_map_hysteresis_cells(&h->m), 0);
    assert_int_equal(td_figures_write_map(&h->m, "hand-up", dir, TD_FORMAT_PNG, 72, path, sizeof path, &err), TD_OK);
    cairo_surface_t *plain = cairo_image_surface_create_from_png(path);
    assert_int_equal(cairo_surface_status(plain), CAIRO_STATUS_SUCCESS);
    int w = cairo_image_surface_get_width(plain), hh = cairo_image_surface_get_height(plain);
    assert_int_equal(cairo_image_surface_get_width(hatched), w);
    long dark_hatched = 0, dark_plain = 0;
    for (int k = 0; k < 2; k++) {
        cairo_surface_t *img = k ? plain : hatched;
        const unsigned char *d = cairo_image_surface_get_data(img);
        int stride = cairo_image_surface_get_stride(img);
        for (int y = 0; y < hh; y++)
            for (int x = 0; x < w; x++) {
                uint32_t px;
                memcpy(&px, d + (size_t)y * stride + 4 * (size_t)x, 4);
                int lum = (int)((px >> 16) & 0xff) + (int)((px >> 8) & 0xff) + (int)(px & 0xff);
                *(k ? &dark_plain : &dark_hatched) += lum < 150;
            }
    }
    print_message("# dark pixels: %ld hatched, %ld without\n", dark_hatched, dark_plain);
    assert_true(dark_hatched > dark_plain + 100);
    cairo_surface_destroy(hatched);
    cairo_surface_destroy(plain);
    snprintf(csv, sizeof csv, "%s/map-hand-up.csv", dir);
    read_map_csv(csv, c);
    assert_int_equal(c->hatched, 0);
    /* a tag that is not a file-name part; a map not computed */
    assert_int_equal(td_figures_write_map(&h->m, "a/b", dir, TD_FORMAT_PNG, 72, path, sizeof path, &err),
                     TD_ERR_INVALID);
    h->m.rows_done = 1;
    assert_int_equal(td_figures_write_map(&h->m, "hand", dir, TD_FORMAT_PNG, 72, path, sizeof path, &err),
                     TD_ERR_INVALID);
    free(c);
    free(h);
}

/* The set's map: the study's, of the conventional model over omega_e and
 * f_m around the operating point (marked at the model's own omega_e and
 * f_m), with hysteresis: the up and down sweeps of the study at f_m of
 * the operating point differ near omega_e 1.5 already (the study's sweep
 * says so independently of the map), so the map has hysteresis cells, all
 * hatched, and no other. */
static void map_figure_of_the_set(void **state)
{
    (void)state;
    int i = td_figures_find("map-omega-e-f-m");
    assert_true(i >= 0);
    assert_true(td_figures_entry(i)->map && td_figures_entry(i)->analysis && !td_figures_entry(i)->compare);
    assert_true(S.has_map);
    assert_int_equal(S.map.spec.nx, TD_STUDY_MAP_NX);
    assert_int_equal(S.map.spec.ny, TD_STUDY_MAP_NY);
    double lo, hi;
    assert_true(td_sweep_hysteresis(&S.sweep, 0.05, &lo, &hi));
    int n = td_map_hysteresis_cells(&S.map);
    print_message("# the study's map: %d hysteresis cells of %d; the sweep's band %.3f..%.3f\n", n,
                  S.map.spec.nx * S.map.spec.ny, lo, hi);
    assert_true(n > 0);
    char path[4200], csv[4300];
    td_error err;
    assert_int_equal(td_figures_write(&S, i, dir, &(td_figure_options){TD_FORMAT_PNG, 100, false, NULL}, path, sizeof path, &err), TD_OK);
    snprintf(csv, sizeof csv, "%.*s.csv", (int)(strlen(path) - 4), path);
    map_csv *c = calloc(1, sizeof *c);
    assert_non_null(c);
    read_map_csv(csv, c);
    assert_int_equal(c->cells, TD_STUDY_MAP_NX * TD_STUDY_MAP_NY);
    assert_int_equal(c->hysteresis, n);
    assert_int_equal(c->hatched, n);
    for (int y = 0; y < TD_STUDY_MAP_NY; y++)
        for (int x = 0; x < TD_STUDY_MAP_NX; x++)
            assert_int_equal(c->hatch[y][x], td_map_hysteresis(&S.map, y, x));
    const td_scaling *op = &S.model[CONVENTIONAL_MODEL].scaling;
    /* the study ran at Table 1 (but for the film's resolution and the periods) */
    assert_true(c->marked);
    assert_true(file_has(csv, "# marked: Table 1 operating point at"));
    assert_true(fabs(c->mark_x - op->omega_e) < 1e-8 * op->omega_e);
    assert_true(fabs(c->mark_y - op->f_m) < 1e-8 * op->f_m);
    free(c);
    /* a study without the map part refuses the figure, saying why */
    td_study bare = S;
    bare.has_map = false;
    assert_int_equal(td_figures_write(&bare, i, dir, &(td_figure_options){TD_FORMAT_PNG, 100, false, NULL}, path, sizeof path, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "map part"));
}

/* figures --only NAME draws the map alone, and --group beyond has it */
static void map_figure_from_the_command(void **state)
{
    (void)state;
    char out[400], png[500], cache_env[400];
    snprintf(out, sizeof out, "%s/cli", dir);
    snprintf(cache_env, sizeof cache_env, "TRIBODYN_CACHE_DIR=%s/cache", dir);
    const char *env[] = {cache_env, NULL};
    const char *a[] = {"tribodyn", "figures", "--set", "solver.ehl_nodes=121", "--set", "solver.path_positions=40",
                       "--only", "map-omega-e-f-m", "--format", "svg", "--out", out, NULL};
    td_spawn_result r;
    assert_int_equal(td_spawn(a, env, &r), 0);
    if (r.status != 0)
        fail_msg("figures --only map-omega-e-f-m: status %d: %s", r.status, r.err);
    td_spawn_free(&r);
    struct stat st;
    snprintf(png, sizeof png, "%s/map-omega-e-f-m.svg", out);
    assert_int_equal(stat(png, &st), 0);
    snprintf(png, sizeof png, "%s/map-omega-e-f-m.csv", out);
    assert_int_equal(stat(png, &st), 0);
    /* only that figure */
    snprintf(png, sizeof png, "%s/basin-of-attraction.svg", out);
    assert_int_not_equal(stat(png, &st), 0);
    const char *l[] = {"tribodyn", "figures", "--list", NULL};
    assert_int_equal(td_spawn(l, env, &r), 0);
    assert_int_equal(r.status, 0);
    assert_non_null(strstr(r.out, "map-omega-e-f-m"));
    td_spawn_free(&r);
    /* the paper's group does not have it */
    const char *g[] = {"tribodyn", "figures", "--only", "map-omega-e-f-m", "--group", "paper", "--out", out, NULL};
    assert_int_equal(td_spawn(g, env, &r), 0);
    assert_int_equal(r.status, 2);
    td_spawn_free(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_figure_as_png),
        cmocka_unit_test(svg_and_pdf_headers),
        cmocka_unit_test(compare_figure_data),
        cmocka_unit_test(unwritable_directory),
        cmocka_unit_test(caller_data_figures),
        cmocka_unit_test(map_figure_of_a_map),
        cmocka_unit_test(map_figure_of_the_set),
        cmocka_unit_test(map_figure_from_the_command),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
