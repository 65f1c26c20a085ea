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

/* The CSV beside a figure opens with its comment block: the program, the
 * figure's name, then one "# column: description" line for every column of
 * the header row; short, readable column names; no non-finite values. */
static void check_csv_header(const char *csv, const char *name)
{
    FILE *f = fopen(csv, "r");
    if (!f)
        fail_msg("%s: cannot read", csv);
    static char line[1 << 16];
    char described[8192] = "";
    size_t used = 0;
    bool first = true, named = false;
    while (fgets(line, sizeof line, f) && line[0] == '#') {
        if (first && strncmp(line, "# tribodyn ", 11) != 0)
            fail_msg("%s: the first line is not the program's: %s", csv, line);
        first = false;
        named = named || strstr(line, name) != NULL;
        if (strncmp(line, "# figure\n", 9) == 0)
            fail_msg("%s: the old placeholder line", csv);
        /* "# name: description": remember the names */
        const char *colon = strstr(line, ": ");
        size_t len = colon ? (size_t)(colon - line - 2) : 0;
        if (colon && len > 0 && len < 64 && !memchr(line + 2, ' ', len) && used + len + 2 < sizeof described) {
            described[used++] = ',';
            memcpy(described + used, line + 2, len);
            used += len;
            described[used++] = ',';
            described[used] = '\0';
        }
    }
    if (!named)
        fail_msg("%s: the comment block does not name the figure %s", csv, name);
    /* line holds the header row */
    line[strcspn(line, "\r\n")] = '\0';
    int columns = 0;
    for (char *save = NULL, *c = strtok_r(line, ",", &save); c; c = strtok_r(NULL, ",", &save), columns++) {
        if (strlen(c) > 40)
            fail_msg("%s: the column name '%s' is %zu characters long", csv, c, strlen(c));
        char key[80];
        snprintf(key, sizeof key, ",%s,", c);
        if (!strstr(described, key))
            fail_msg("%s: the column %s has no description line in the comment block", csv, c);
    }
    if (columns < 1)
        fail_msg("%s: no header row", csv);
    while (fgets(line, sizeof line, f))
        if (strstr(line, "nan") || strstr(line, "inf"))
            fail_msg("%s: a non-finite value in: %.200s", csv, line);
    fclose(f);
}

/* Every 2-D figure of the set, with titles and without: a journal page,
 * and all its text on it (Cairo's text extents, td_plot_text_bounds). */
static td_status page_and_text(const td_figure *f, const char *name, void *closure)
{
    (void)closure;
    double w, h, box[4];
    td_plot_page_size(f, &w, &h);
    bool journal_w = fabs(w - TD_JOURNAL_SINGLE_PT) < 0.5 || fabs(w - TD_JOURNAL_DOUBLE_PT) < 0.5;
    if (!journal_w || h > TD_JOURNAL_MAX_HEIGHT_PT + 0.5)
        fail_msg("%s: a %.1f x %.1f pt page", name, w, h);
    td_error err;
    if (td_plot_text_bounds(f, w, h, box, &err) != TD_OK)
        fail_msg("%s: %s", name, err.msg);
    if (box[0] < 0 || box[1] < 0 || box[2] > w || box[3] > h)
        fail_msg("%s: text from (%.1f, %.1f) to (%.1f, %.1f) on a %.1f x %.1f pt page", name, box[0], box[1], box[2],
                 box[3], w, h);
    return TD_OK;
}

static void every_figure_on_its_page(void **state)
{
    (void)state;
    int checked = 0;
    for (int titles = 0; titles < 2; titles++)
        for (int i = 0; i < td_figures_count(); i++) {
            td_error err;
            const td_figure_options opt = {TD_FORMAT_PNG, 100, titles == 1, NULL};
            td_status st = td_figures_inspect(&S, i, &opt, page_and_text, NULL, &err);
            if (st == TD_ERR_INVALID && strstr(err.msg, "3-D"))
                continue;
            if (st != TD_OK)
                fail_msg("%s: %s", td_figures_entry(i)->name, err.msg);
            checked++;
        }
    print_message("# %d figures checked on their pages (with and without titles)\n", checked);
    assert_true(checked >= 2 * (td_figures_count() - 2));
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
        /* the journal's sizes at 100 dpi: 84 or 174 mm wide, at most 234 mm high */
        int w = cairo_image_surface_get_width(img), h = cairo_image_surface_get_height(img);
        long single = lround(TD_JOURNAL_SINGLE_PT * 100 / 72), dbl = lround(TD_JOURNAL_DOUBLE_PT * 100 / 72);
        long max_h = lround(TD_JOURNAL_MAX_HEIGHT_PT * 100 / 72);
        bool journal_w = labs(w - single) <= 1 || labs(w - dbl) <= 1;
        if (!journal_w || h > max_h || h < 100 * 100 / 72)
            fail_msg("%s: %d x %d pixels at 100 dpi; a journal figure is %ld or %ld wide and at most %ld high", name,
                     w, h, single, dbl, max_h);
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
        check_csv_header(csv, name);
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
    assert_int_equal(td_figures_write_sweep(&S.sweep, "stiffness", "stiffness", NAN, dir, TD_FORMAT_PNG, 72,
                                            path, sizeof path, &err),
                     TD_OK);
    snprintf(want, sizeof want, "%s/sweep-omega-e-stiffness.png", dir);
    assert_string_equal(path, want);
    snprintf(csv, sizeof csv, "%s/sweep-omega-e-stiffness.csv", dir);
    assert_true(file_has(csv, "x_up_stiffness"));
    assert_true(file_has(csv, "amplitude_down_stiffness"));
    assert_true(file_has(csv, "stiffness model"));
    /* a tag that is not a plain file-name part */
    assert_int_equal(td_figures_write_sweep(&S.sweep, "x", "../x", NAN, dir, TD_FORMAT_PNG, 72, path, sizeof path, &err),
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

/* ---- issue 15: response figures (Fig 6, Figs 10-13 as composites) ---- */

#include "td_figures_internal.h"

static const char *const resp_case_figure[] = {"stiffness-vs-conventional", "normal-damping-vs-conventional",
                                               "tangential-damping-vs-conventional", "enhanced-vs-conventional"};
static const char *const resp_case_tag[] = {"stiffness", "normal_damping", "tangential_damping", "enhanced"};
static td_status (*const resp_case_build[])(builder *) = {fig_stiffness_composite, fig_normal_composite,
                                                          fig_tangential_composite, fig_enhanced_composite};

/* A CSV beside a figure: its column names and values (NaN for the empty
 * fields that pad the shorter series). */
enum { RESP_COLS = 64 };
typedef struct {
    int ncols, nrows;
    char name[RESP_COLS][128];
    double *v[RESP_COLS];
} resp_csv;

static void resp_csv_read(const char *path, resp_csv *c)
{
    memset(c, 0, sizeof *c);
    FILE *f = fopen(path, "r");
    if (!f)
        fail_msg("%s: cannot open", path);
    char *line = NULL;
    size_t cap = 0;
    int room = 0;
    while (getline(&line, &cap, f) > 0) {
        if (line[0] == '#')
            continue;
        if (c->ncols == 0) {
            char *save = NULL;
            for (char *t = strtok_r(line, ",\r\n", &save); t && c->ncols < RESP_COLS;
                 t = strtok_r(NULL, ",\r\n", &save))
                snprintf(c->name[c->ncols++], sizeof c->name[0], "%s", t);
            continue;
        }
        if (c->nrows == room) {
            room = room ? 2 * room : 1024;
            for (int k = 0; k < c->ncols; k++) {
                c->v[k] = realloc(c->v[k], (size_t)room * sizeof *c->v[k]);
                assert_non_null(c->v[k]);
            }
        }
        const char *q = line;
        for (int k = 0; k < c->ncols; k++) {
            c->v[k][c->nrows] = *q == ',' || *q == '\n' || *q == '\r' || !*q ? NAN : strtod(q, NULL);
            q = strchr(q, ',');
            q = q ? q + 1 : "";
        }
        c->nrows++;
    }
    free(line);
    fclose(f);
}

static void resp_csv_free(resp_csv *c)
{
    for (int k = 0; k < c->ncols; k++)
        free(c->v[k]);
}

static int resp_col(const resp_csv *c, const char *name)
{
    for (int k = 0; k < c->ncols; k++)
        if (strcmp(c->name[k], name) == 0)
            return k;
    fail_msg("no column %s", name);
    return -1;
}

static int resp_filled(const resp_csv *c, int col)
{
    int n = 0;
    for (int i = 0; i < c->nrows; i++)
        n += !isnan(c->v[col][i]);
    return n;
}

/* writes figure `name` as PNG at 100 dpi into dir, reads its CSV and
 * checks the page: the double column width, no higher than a page */
static void resp_write(const char *name, resp_csv *c)
{
    int i = td_figures_find(name);
    assert_true(i >= 0);
    assert_false(td_figures_entry(i)->single);
    char path[4200], csv[4300];
    td_error err;
    assert_int_equal(td_figures_write(&S, i, dir, &(td_figure_options){TD_FORMAT_PNG, 100, false, NULL}, path,
                                      sizeof path, &err),
                     TD_OK);
    cairo_surface_t *img = cairo_image_surface_create_from_png(path);
    assert_int_equal(cairo_surface_status(img), CAIRO_STATUS_SUCCESS);
    /* 174 mm at 100 dpi, 234 mm at most */
    assert_int_equal(cairo_image_surface_get_width(img), (int)lround(TD_JOURNAL_DOUBLE_PT * 100 / 72));
    assert_true(cairo_image_surface_get_height(img) <= (int)lround(TD_JOURNAL_MAX_HEIGHT_PT * 100 / 72));
    cairo_surface_destroy(img);
    snprintf(csv, sizeof csv, "%.*s.csv", (int)(strlen(path) - 4), path);
    resp_csv_read(csv, c);
}

static int resp_per_period(const td_record *r)
{
    return (r->samples - 1) / (r->poincare - 1);
}

/* %.10g: a printed value is within half a unit of its 10th digit */
static double resp_printed(double v)
{
    return 5e-10 * fabs(v) + 1e-300;
}

/* Each composite's Delta columns are the model minus the conventional
 * model at every row; no column is named film, film_2, ... */
static void resp_case_differences(void **state)
{
    (void)state;
    resp_csv *c = calloc(1, sizeof *c);
    assert_non_null(c);
    static const char *const q[] = {"x", "v", "a"};
    const td_record *rc = &S.run[CONVENTIONAL_MODEL].rec;
    for (int f = 0; f < 4; f++) {
        /* the difference is taken sample by sample: the runs share their times */
        const td_record *rm = &S.run[f + 1].rec;
        assert_int_equal(rm->samples, rc->samples);
        for (int i = 0; i < rc->samples; i++)
            assert_true(rm->t[i] == rc->t[i]);
        resp_write(resp_case_figure[f], c);
        for (int k = 0; k < c->ncols; k++)
            if (strstr(c->name[k], "film"))
                fail_msg("%s: column %s", resp_case_figure[f], c->name[k]);
        for (int k = 0; k < 3; k++) {
            char name[96];
            int xc = resp_col(c, (snprintf(name, sizeof name, "%s_conventional", q[k]), name));
            int xm = resp_col(c, (snprintf(name, sizeof name, "%s_%s", q[k], resp_case_tag[f]), name));
            int d = resp_col(c, (snprintf(name, sizeof name, "delta_%s_%s", q[k], resp_case_tag[f]), name));
            int rows = resp_filled(c, d);
            assert_true(rows > 2 * resp_per_period(rc));
            assert_int_equal(resp_filled(c, xc), rows);
            assert_int_equal(resp_filled(c, xm), rows);
            double big = 0;
            for (int i = 0; i < rows; i++) {
                double want = c->v[xm][i] - c->v[xc][i], got = c->v[d][i];
                double tol = resp_printed(c->v[xm][i]) + resp_printed(c->v[xc][i]) + resp_printed(got);
                if (!(fabs(got - want) <= tol))
                    fail_msg("%s: row %d: delta_%s %.12g, the columns' difference %.12g", resp_case_figure[f], i,
                             q[k], got, want);
                big = fmax(big, fabs(got));
            }
            if (k == 0)
                print_message("# %-36s max |delta x| %.3g over %d samples\n", resp_case_figure[f], big, rows);
        }
        resp_csv_free(c);
    }
    free(c);
}

/* Through the builder, where the values are exact: Delta = model minus
 * conventional in double, bit for bit, at every sample. */
static void resp_case_differences_exact(void **state)
{
    (void)state;
    for (int f = 0; f < 4; f++) {
        builder *b = calloc(1, sizeof *b);
        assert_non_null(b);
        b->s = &S;
        b->opt = (td_figure_options){TD_FORMAT_PNG, 100, false, NULL};
        assert_int_equal(resp_case_build[f](b), TD_OK);
        assert_false(b->sc.failed);
        int found = 0;
        for (int k = 0; k < b->fig.npanels; k++) {
            const td_panel *p = &b->panel[k];
            for (int j = 0; j < p->nseries; j++) {
                const char *col = p->series[j].column;
                if (!col || strncmp(col, "delta_", 6) != 0)
                    continue;
                const td_record *rc = &S.run[CONVENTIONAL_MODEL].rec, *rm = &S.run[f + 1].rec;
                const double *yc = col[6] == 'x' ? rc->x : col[6] == 'v' ? rc->v : rc->a;
                const double *ym = col[6] == 'x' ? rm->x : col[6] == 'v' ? rm->v : rm->a;
                for (int i = 0; i < p->series[j].n; i++)
                    assert_true(p->series[j].y[i] == ym[i] - yc[i]);
                found++;
            }
        }
        assert_int_equal(found, 3);
        scratch_free(&b->sc);
        free(b);
    }
}

/* The phase planes draw one steady period per model: period x samples per
 * period + 1 samples from the start of the steady window, an orbit that
 * closes on itself. */
static void resp_steady_orbits(void **state)
{
    (void)state;
    resp_csv *c = calloc(1, sizeof *c);
    assert_non_null(c);
    for (int f = 0; f < 4; f++) {
        resp_write(resp_case_figure[f], c);
        const int models[2] = {CONVENTIONAL_MODEL, f + 1};
        for (int j = 0; j < 2; j++) {
            const td_run_result *run = &S.run[models[j]];
            const td_record *r = &run->rec;
            int per = resp_per_period(r), period = run->steady.period;
            char name[96];
            snprintf(name, sizeof name, "v_orbit_%s", j == 0 ? "conventional" : resp_case_tag[f]);
            int col = resp_col(c, name);
            int first = (r->poincare - 1 - run->steady.steady_periods) * per;
            int want = period > 0 ? period * per + 1 : r->samples - first;
            print_message("# %-36s %-14s period %d: %d samples\n", resp_case_figure[f], name + 8, period,
                          resp_filled(c, col));
            assert_int_equal(resp_filled(c, col), want);
            assert_int_equal(response_orbit_samples(&S, models[j]), want);
            /* the column holds v from the window's start, the x column before it x */
            for (int i = 0; i < want; i++) {
                assert_true(fabs(c->v[col][i] - r->v[first + i]) <= resp_printed(r->v[first + i]) + 1e-300);
                assert_true(fabs(c->v[col - 1][i] - r->x[first + i]) <= resp_printed(r->x[first + i]));
            }
            if (period > 0) {
                /* a period-p orbit ends where it began, to well within its size */
                double lo = INFINITY, hi = -INFINITY;
                for (int i = 0; i < want; i++) {
                    lo = fmin(lo, c->v[col - 1][i]);
                    hi = fmax(hi, c->v[col - 1][i]);
                }
                assert_true(fabs(c->v[col - 1][want - 1] - c->v[col - 1][0]) < 0.01 * (hi - lo));
            }
        }
        resp_csv_free(c);
    }
    free(c);
}

/* span of the steady window of a model in x (axis 0) or v (axis 1) */
static void resp_orbit_span(int model, int axis, double *lo, double *hi)
{
    const td_run_result *run = &S.run[model];
    const td_record *r = &run->rec;
    int first = (r->poincare - 1 - run->steady.steady_periods) * resp_per_period(r);
    for (int i = first; i < r->samples; i++) {
        double q = axis ? r->v[i] : r->x[i];
        *lo = fmin(*lo, q);
        *hi = fmax(*hi, q);
    }
}

/* The Poincare panels: explicit limits the models share, holding every
 * point with room for its marker, at least 2 % of the steady orbits' span
 * wide; the periods stated; the conventional marker larger and filled, a
 * film case's another shape. */
static void resp_poincare_limits(void **state)
{
    (void)state;
    for (int f = 0; f < 4; f++) {
        builder *b = calloc(1, sizeof *b);
        assert_non_null(b);
        b->s = &S;
        b->opt = (td_figure_options){TD_FORMAT_PNG, 100, false, NULL};
        assert_int_equal(resp_case_build[f](b), TD_OK);
        const td_panel *p = NULL;
        for (int k = 0; k < b->fig.npanels; k++)
            if (b->panel[k].nseries > 0 && b->panel[k].series[0].kind == TD_SERIES_SCATTER)
                p = &b->panel[k];
        if (!p) {
            fail_msg("%s: no Poincare panel", resp_case_figure[f]);
            free(b);
            return;
        }
        assert_int_equal(p->nseries, 2);
        const td_series *sc = &p->series[0], *sm = &p->series[1];
        assert_true(sc->width > sm->width);
        assert_int_not_equal(sc->marker, sm->marker);
        double cell[2] = {b->fig.width_pt / b->fig.cols, b->fig.height_pt / b->fig.rows};
        const td_axis *ax[2] = {&p->x, &p->y};
        for (int a = 0; a < 2; a++) {
            assert_true(isfinite(ax[a]->lo) && isfinite(ax[a]->hi) && ax[a]->hi > ax[a]->lo);
            double span = ax[a]->hi - ax[a]->lo;
            double lo = INFINITY, hi = -INFINITY;
            resp_orbit_span(CONVENTIONAL_MODEL, a, &lo, &hi);
            resp_orbit_span(f + 1, a, &lo, &hi);
            assert_true(span >= 0.02 * (hi - lo));
            /* every point inside, its marker's half size (in points of the
             * panel's cell, which is larger than its data area) from the frame */
            for (int j = 0; j < 2; j++) {
                const td_series *se = &p->series[j];
                double room = 0.5 * sc->width / cell[a] * span;
                for (int i = 0; i < se->n; i++) {
                    double v = a ? se->y[i] : se->x[i];
                    if (!(v - ax[a]->lo >= room && ax[a]->hi - v >= room))
                        fail_msg("%s: point %d of %s at %.9g, limits %.9g..%.9g", resp_case_figure[f], i,
                                 se->column, v, ax[a]->lo, ax[a]->hi);
                }
            }
        }
        /* the periods, as detected, in the tag above the frame (a note inside would cover points) */
        assert_non_null(p->tag);
        assert_memory_equal(p->tag, "(e) ", 4);
        int pc = S.run[CONVENTIONAL_MODEL].steady.period, pm = S.run[f + 1].steady.period;
        char want[96];
        if (pc == pm)
            snprintf(want, sizeof want, pc > 0 ? "period %d, both models" : "no period found, both models", pc);
        else if (pc > 0)
            snprintf(want, sizeof want, "period %d (conventional), %d", pc, pm);
        else
            snprintf(want, sizeof want, "no period found (conventional)");
        if (!strstr(p->tag, want))
            fail_msg("%s: tag '%s' lacks '%s'", resp_case_figure[f], p->tag, want);
        print_message("# %-36s %s\n", resp_case_figure[f], p->tag);
        scratch_free(&b->sc);
        free(b);
    }
    /* two models 1e-4 apart: the limits keep 2 % of the orbits' span, so
     * the difference takes the share of the axis it should */
    builder *b = calloc(1, sizeof *b);
    assert_non_null(b);
    b->s = &S;
    b->fig.width_pt = TD_JOURNAL_DOUBLE_PT;
    b->fig.height_pt = TD_JOURNAL_MAX_HEIGHT_PT;
    b->fig.rows = 5;
    b->fig.cols = 2;
    static const double px[2] = {1.1, 1.1001}, pv[2] = {0.02, 0.0201};
    td_panel *p = add_panel(b, NULL, "x", "v");
    add_series(p, "a", "a", px, pv, 1, TD_SERIES_SCATTER);
    add_series(p, "b", "b", px + 1, pv + 1, 1, TD_SERIES_SCATTER);
    const int models[2] = {CONVENTIONAL_MODEL, 4};
    response_poincare_limits(b, p, models, 2, 5.0);
    double lo = INFINITY, hi = -INFINITY;
    resp_orbit_span(CONVENTIONAL_MODEL, 0, &lo, &hi);
    resp_orbit_span(4, 0, &lo, &hi);
    assert_true(p->x.hi - p->x.lo >= 0.02 * (hi - lo));
    assert_true(p->x.lo < 1.1 && p->x.hi > 1.1001);
    /* centred on the points */
    assert_true(fabs(0.5 * (p->x.lo + p->x.hi) - 1.10005) < 1e-12);
    free(b);
}

/* Fig 6 as one figure: panels (a)-(e) once each and an empty cell, the
 * conventional model's histories as recorded, double column. */
static void resp_conventional_response(void **state)
{
    (void)state;
    resp_csv *c = calloc(1, sizeof *c);
    assert_non_null(c);
    resp_write("conventional-response", c);
    const td_record *r = &S.run[CONVENTIONAL_MODEL].rec;
    static const char *const q[] = {"x_conventional", "v_conventional", "a_conventional"};
    for (int k = 0; k < 3; k++) {
        int col = resp_col(c, q[k]);
        const double *y = k == 0 ? r->x : k == 1 ? r->v : r->a;
        int n = resp_filled(c, col);
        /* the history window: 20 mesh periods from rest, or the whole run */
        int periods = r->poincare - 1 < 20 ? r->poincare - 1 : 20;
        assert_int_equal(n, periods * resp_per_period(r) + 1);
        for (int i = 0; i < n; i++)
            assert_true(fabs(c->v[col][i] - y[i]) <= resp_printed(y[i]));
    }
    assert_int_equal(resp_filled(c, resp_col(c, "v_orbit_conventional")),
                     response_orbit_samples(&S, CONVENTIONAL_MODEL));
    resp_csv_free(c);
    free(c);
    builder *b = calloc(1, sizeof *b);
    assert_non_null(b);
    b->s = &S;
    assert_int_equal(fig_conventional_response(b), TD_OK);
    assert_int_equal(b->fig.npanels, b->fig.rows * b->fig.cols);
    int seen[5] = {0}, blank = 0;
    for (int k = 0; k < b->fig.npanels; k++) {
        const td_panel *p = &b->panel[k];
        if (p->blank) {
            blank++;
            assert_int_equal(p->nseries, 0);
            continue;
        }
        assert_non_null(p->tag);
        assert_true(p->tag[0] == '(' && p->tag[1] >= 'a' && p->tag[1] <= 'e' && p->tag[2] == ')');
        seen[p->tag[1] - 'a']++;
    }
    assert_int_equal(blank, 1);
    for (int k = 0; k < 5; k++)
        assert_int_equal(seen[k], 1);
    scratch_free(&b->sc);
    free(b);
}

/* Figs 10-13: every panel lettered, (a)-(j) once each. */
static void resp_case_letters(void **state)
{
    (void)state;
    for (int f = 0; f < 4; f++) {
        builder *b = calloc(1, sizeof *b);
        assert_non_null(b);
        b->s = &S;
        assert_int_equal(resp_case_build[f](b), TD_OK);
        int seen[10] = {0};
        for (int k = 0; k < b->fig.npanels; k++) {
            const char *t = b->panel[k].tag;
            assert_non_null(t);
            assert_true(t[0] == '(' && t[1] >= 'a' && t[1] <= 'j' && t[2] == ')');
            seen[t[1] - 'a']++;
        }
        for (int k = 0; k < 10; k++)
            assert_int_equal(seen[k], 1);
        scratch_free(&b->sc);
        free(b);
    }
}

/* Records sampled at other times than the conventional model's: the
 * model is interpolated onto the conventional times, and the figure says
 * so. A model record made by hand, its times shifted by half a sample and
 * x = v = a = t there (linear: the interpolation is exact), gives
 * Delta = t - (the conventional value) at every inner sample. */
static void resp_case_interpolated(void **state)
{
    (void)state;
    const td_record *rc = &S.run[CONVENTIONAL_MODEL].rec;
    int n = rc->samples;
    double *t = malloc((size_t)n * sizeof *t);
    assert_non_null(t);
    double h = rc->t[1] - rc->t[0];
    for (int i = 0; i < n; i++)
        t[i] = rc->t[i] + 0.5 * h;
    td_study *shifted = malloc(sizeof *shifted);
    assert_non_null(shifted);
    *shifted = S;
    td_record *rm = &shifted->run[4].rec;
    rm->t = rm->x = rm->v = rm->a = t;
    builder *b = calloc(1, sizeof *b);
    assert_non_null(b);
    b->s = shifted;
    assert_int_equal(fig_enhanced_composite(b), TD_OK);
    assert_false(b->sc.failed);
    int found = 0;
    bool said = false;
    for (int k = 0; k < b->fig.npanels; k++) {
        const td_panel *p = &b->panel[k];
        said = said || (p->note && strstr(p->note, "interpolated"));
        for (int j = 0; j < p->nseries; j++) {
            const td_series *se = &p->series[j];
            if (!se->column || strncmp(se->column, "delta_", 6) != 0)
                continue;
            const double *yc = se->column[6] == 'x' ? rc->x : se->column[6] == 'v' ? rc->v : rc->a;
            /* before the model's first time there is nothing to interpolate */
            assert_true(isnan(se->y[0]));
            for (int i = 1; i < se->n; i++)
                assert_true(fabs(se->y[i] - (rc->t[i] - yc[i])) <= 1e-9 * (1.0 + fabs(rc->t[i])));
            found++;
        }
    }
    assert_int_equal(found, 3);
    assert_true(said);
    scratch_free(&b->sc);
    free(b);
    free(shifted);
    free(t);
}

/* issue 15: contact and beyond figures */

/* A figure's CSV as columns by name: the header row after the comment
 * block, every field as a number (empty: NaN). */
enum { CSV_COLS = 48, CSV_ROWS = 4096 };

typedef struct {
    int ncols, nrows;
    char name[CSV_COLS][128];
    double *v[CSV_COLS];
    int comment_lines;
} csv_table;

static void csv_table_read(const char *path, csv_table *t)
{
    memset(t, 0, sizeof *t);
    FILE *f = fopen(path, "r");
    if (!f)
        fail_msg("%s: cannot open", path);
    char line[16384];
    bool header = false;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#') {
            t->comment_lines++;
            continue;
        }
        if (!header) {
            char *save = NULL;
            for (char *c = strtok_r(line, ",\n", &save); c && t->ncols < CSV_COLS; c = strtok_r(NULL, ",\n", &save)) {
                snprintf(t->name[t->ncols], sizeof t->name[0], "%s", c);
                t->v[t->ncols] = calloc(CSV_ROWS, sizeof(double));
                assert_non_null(t->v[t->ncols]);
                t->ncols++;
            }
            header = true;
            continue;
        }
        if (t->nrows == CSV_ROWS)
            fail_msg("%s: more than %d rows", path, CSV_ROWS);
        const char *q = line;
        for (int c = 0; c < t->ncols; c++) {
            t->v[c][t->nrows] = *q == ',' || *q == '\n' || *q == '\0' ? NAN : strtod(q, NULL);
            q = strchr(q, ',');
            if (!q) {
                for (int d = c + 1; d < t->ncols; d++)
                    t->v[d][t->nrows] = NAN;
                break;
            }
            q++;
        }
        t->nrows++;
    }
    fclose(f);
    assert_true(header);
}

static const double *csv_col(const csv_table *t, const char *name)
{
    for (int c = 0; c < t->ncols; c++)
        if (strcmp(t->name[c], name) == 0)
            return t->v[c];
    fail_msg("no column %s", name);
    return NULL;
}

static void csv_table_free(csv_table *t)
{
    for (int c = 0; c < t->ncols; c++)
        free(t->v[c]);
}

/* Writes figure `name` of the study as PNG and reads its CSV. */
static void write_and_read(const char *name, csv_table *t)
{
    int i = td_figures_find(name);
    if (i < 0)
        fail_msg("no figure %s", name);
    char path[4200], csv[4300];
    td_error err;
    assert_int_equal(td_figures_write(&S, i, dir, &(td_figure_options){TD_FORMAT_PNG, 72, false, NULL}, path,
                                      sizeof path, &err),
                     TD_OK);
    snprintf(csv, sizeof csv, "%.*s.csv", (int)(strlen(path) - 4), path);
    csv_table_read(csv, t);
}

/* The ratio columns are 100 num / den of the columns beside them, in the
 * ranges the model says (the film in series with the teeth: k_m below
 * k_g by a few percent; c_m below c_g; c_to far below c_m). */
static void loa_ratio_columns(void **state)
{
    (void)state;
    static const struct {
        const char *figure, *num, *den, *ratio;
        double lo, hi; /* where the ratio must lie, % */
    } cases[] = {
        {"stiffness-along-loa", "k_m_n_per_m", "k_g_n_per_m", "k_m_over_k_g_percent", 80.0, 100.0},
        {"normal-damping-along-loa", "c_m_n_s_per_m", "c_g_n_s_per_m", "c_m_over_c_g_percent", 0.0, 100.0},
        {"tangential-damping-along-loa", "c_to_n_s_per_m", "c_m_n_s_per_m", "c_to_over_c_m_percent", 0.0, 50.0},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        csv_table t;
        write_and_read(cases[k].figure, &t);
        const double *num = csv_col(&t, cases[k].num), *den = csv_col(&t, cases[k].den),
                     *r = csv_col(&t, cases[k].ratio);
        assert_int_equal(t.nrows, film_model(&S)->film.positions);
        double lo = HUGE_VAL, hi = -HUGE_VAL;
        for (int i = 0; i < t.nrows; i++) {
            double want = 100.0 * num[i] / den[i];
            if (!(fabs(r[i] - want) <= 1e-8 * fabs(want)))
                fail_msg("%s row %d: %s = %.10g, 100 %s / %s = %.10g", cases[k].figure, i, cases[k].ratio, r[i],
                         cases[k].num, cases[k].den, want);
            lo = fmin(lo, r[i]);
            hi = fmax(hi, r[i]);
        }
        print_message("# %s: %s from %.2f to %.2f %%\n", cases[k].figure, cases[k].ratio, lo, hi);
        assert_true(lo > cases[k].lo && hi < cases[k].hi);
        csv_table_free(&t);
    }
}

/* Each pair's share and its partners' add up to 100 % at every position
 * (the partners read from their own positions of the path table), 100 %
 * alone in the single-tooth zone, and the load column of Fig. 8a is the
 * pair's share of W. */
static void load_sharing_sums_to_100(void **state)
{
    (void)state;
    csv_table t;
    write_and_read("load-sharing", &t);
    const double *own = csv_col(&t, "share_percent_this_pair"), *other = csv_col(&t, "share_percent_other_pairs");
    const td_model *m = film_model(&S);
    assert_int_equal(t.nrows, m->path.grid.nodes);
    int single = 0;
    for (int i = 0; i < t.nrows; i++) {
        double sum = own[i] + (isnan(other[i]) ? 0.0 : other[i]);
        if (!(fabs(sum - 100.0) < 1e-6))
            fail_msg("row %d (s = %.4f mm): %.8f + %.8f = %.8f %%", i, 1e3 * m->path.grid.x[i], own[i], other[i],
                     sum);
        if (m->path.pairs[i] == 1) {
            single++;
            assert_true(isnan(other[i]));
        } else
            assert_true(own[i] > 0.0 && own[i] < 100.0 && other[i] > 0.0);
    }
    /* the single-tooth zone D..B has nodes of its own */
    assert_true(single >= 5);
    csv_table k;
    write_and_read("oil-film-stiffness-along-loa", &k);
    const double *load = csv_col(&k, "load_n");
    assert_int_equal(k.nrows, t.nrows);
    for (int i = 0; i < t.nrows; i++)
        if (!(fabs(load[i] - own[i] / 100.0 * m->gear.mesh_force_n) <= 1e-6 * m->gear.mesh_force_n))
            fail_msg("row %d: load %.10g N, share %.10g %% of %.10g N", i, load[i], own[i], m->gear.mesh_force_n);
    csv_table_free(&k);
    csv_table_free(&t);
}

typedef td_status (*build_fn)(builder *);

/* A figure along the line of action built into a builder of its own. */
static void build_into(builder *b, build_fn build)
{
    memset(b, 0, sizeof *b);
    b->s = &S;
    assert_int_equal(build(b), TD_OK);
    assert_false(b->sc.failed);
}

/* A < D < P < B < E marked inside the s axis, D..B the band, on every
 * panel along the line of action. */
static void loa_marks_and_band(void **state)
{
    (void)state;
    static const build_fn builds[] = {fig_film_stiffness, fig_film_normal_damping, fig_stiffness_loa,
                                      fig_damping_loa, fig_tangential_loa, fig_load_sharing};
    const td_gear *g = &film_model(&S)->gear;
    const double want[5] = {g->s_a_m, g->s_d_m, g->s_p_m, g->s_b_m, g->s_e_m};
    static const char *const names[5] = {"A", "D", "P", "B", "E"};
    builder *b = malloc(sizeof *b);
    assert_non_null(b);
    for (size_t f = 0; f < sizeof builds / sizeof builds[0]; f++) {
        build_into(b, builds[f]);
        for (int k = 0; k < b->fig.npanels; k++) {
            const td_panel *p = &b->panel[k];
            assert_int_equal(p->nmarks, 5);
            for (int j = 0; j < 5; j++) {
                assert_string_equal(p->mark[j].label, names[j]);
                assert_true(fabs(p->mark[j].x - 1e3 * want[j]) < 1e-9);
                if (j > 0)
                    assert_true(p->mark[j].x > p->mark[j - 1].x);
                assert_true(p->mark[j].x >= p->x.lo && p->mark[j].x <= p->x.hi);
            }
            assert_int_equal(p->nbands, 1);
            assert_true(p->band[0].lo == p->mark[1].x && p->band[0].hi == p->mark[3].x);
            /* every s plotted lies inside the axis */
            for (int j = 0; j < p->nseries; j++)
                for (int i = 0; i < p->series[j].n; i++)
                    assert_true(p->series[j].x[i] >= p->x.lo && p->series[j].x[i] <= p->x.hi);
        }
        scratch_free(&b->sc);
    }
    free(b);
}

/* Fig. 7: the three positions share the x range, the pressure scale and
 * the film scale; every pressure fits; a film cut at the top of its axis
 * is said so in a note, and only then. */
static void profiles_share_limits(void **state)
{
    (void)state;
    builder *b = malloc(sizeof *b);
    assert_non_null(b);
    build_into(b, fig_profiles);
    assert_int_equal(b->fig.npanels, 6);
    assert_true(fabs(b->fig.width_pt - 174.0 / 25.4 * 72.0) < 1e-9);
    for (int k = 0; k < 6; k++) {
        const td_panel *p = &b->panel[k], *first = &b->panel[k < 3 ? 0 : 3];
        assert_true(p->x.lo == b->panel[0].x.lo && p->x.hi == b->panel[0].x.hi);
        assert_true(p->y.lo == first->y.lo && p->y.hi == first->y.hi);
        assert_int_equal(p->nseries, 1);
        const td_series *s = &p->series[0];
        double top = -HUGE_VAL;
        for (int i = 0; i < s->n; i++) {
            assert_true(s->x[i] >= p->x.lo && s->x[i] <= p->x.hi);
            top = fmax(top, s->y[i]);
        }
        if (k < 3)
            assert_true(top <= p->y.hi && p->note == NULL);
        else
            assert_true((top > p->y.hi) == (p->note != NULL));
    }
    /* the pitch point's peak pressure is the highest (Fig. 7) */
    double peak[3] = {0, 0, 0};
    for (int k = 0; k < 3; k++)
        for (int i = 0; i < b->panel[k].series[0].n; i++)
            peak[k] = fmax(peak[k], b->panel[k].series[0].y[i]);
    print_message("# peak pressure at A, P, E: %.3f %.3f %.3f GPa\n", peak[0], peak[1], peak[2]);
    assert_true(peak[1] > peak[0] && peak[1] > peak[2]);
    scratch_free(&b->sc);
    free(b);
}

/* k_m(t) and c(t): the stiffness columns are the cycles' k times k_ref,
 * the film in series makes the enhanced one softer at every phase, and
 * the difference columns are those of the columns beside them. */
static void mesh_cycle_columns(void **state)
{
    (void)state;
    csv_table t;
    write_and_read("mesh-cycle-stiffness-damping", &t);
    const double *ke = csv_col(&t, "k_m_n_per_m_enhanced"), *kc = csv_col(&t, "k_m_n_per_m_conventional");
    const double *ce = csv_col(&t, "c_n_s_per_m_enhanced"), *cc = csv_col(&t, "c_n_s_per_m_conventional");
    const double *dk = csv_col(&t, "delta_k_m_percent_enhanced"), *dc = csv_col(&t, "delta_c_percent_enhanced");
    const td_cycle *cy = &S.model[CONVENTIONAL].cycle;
    const td_scaling *sc = &S.model[CONVENTIONAL].scaling;
    assert_int_equal(t.nrows, cy->grid.nodes);
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (int i = 0; i < t.nrows; i++) {
        assert_true(fabs(kc[i] - cy->k[i] * sc->k_ref_n_per_m) <= 1e-8 * kc[i]);
        assert_true(ke[i] < kc[i]);
        assert_true(fabs(dk[i] - 100.0 * (ke[i] / kc[i] - 1.0)) < 1e-6);
        assert_true(fabs(dc[i] - 100.0 * (ce[i] / cc[i] - 1.0)) < 1e-6);
        lo = fmin(lo, dk[i]);
        hi = fmax(hi, dk[i]);
    }
    print_message("# k_m(t) enhanced vs conventional: %.2f .. %.2f %%\n", lo, hi);
    csv_table_free(&t);
}

/* The sweeps mark the study's operating point (the conventional model's
 * omega_e), on every panel, inside the axis. */
static void sweeps_mark_operating_point(void **state)
{
    (void)state;
    static const build_fn builds[] = {fig_bifurcation, fig_frequency_response, fig_compare};
    const double w = S.model[CONVENTIONAL].scaling.omega_e;
    builder *b = malloc(sizeof *b);
    assert_non_null(b);
    for (size_t f = 0; f < sizeof builds / sizeof builds[0]; f++) {
        memset(b, 0, sizeof *b);
        b->s = &S;
        b->sweep = &S.sweep;
        assert_int_equal(builds[f](b), TD_OK);
        assert_true(b->fig.npanels >= 1);
        for (int k = 0; k < b->fig.npanels; k++) {
            const td_panel *p = &b->panel[k];
            int found = 0;
            for (int j = 0; j < p->nmarks; j++)
                if (strcmp(p->mark[j].label, "operating point") == 0) {
                    assert_true(p->mark[j].x == w);
                    assert_true(w >= p->x.lo && w <= p->x.hi);
                    found++;
                }
            assert_int_equal(found, 1);
        }
        scratch_free(&b->sc);
    }
    /* a caller's sweep (the explorer's) marks the operating point it gives,
     * and none when it gives none or one outside the sweep */
    const double given[3] = {NAN, w, 1e3};
    for (int g = 0; g < 3; g++) {
        memset(b, 0, sizeof *b);
        b->sweep = &S.sweep;
        b->operating_omega_e = given[g];
        b->model = "conventional";
        b->tag = "conventional";
        assert_int_equal(fig_bifurcation(b), TD_OK);
        assert_int_equal(b->panel[0].nmarks, g == 1 ? 1 : 0);
        if (g == 1)
            assert_true(b->panel[0].mark[0].x == w);
        scratch_free(&b->sc);
    }
    free(b);
}

/* The bifurcation diagram: up as filled discs, down as larger rings; the
 * values not physical (valid 0 in the sweep) as crosses and nowhere else;
 * the enhanced model's panel from the compare part on the same y scale. */
static void bifurcation_validity(void **state)
{
    (void)state;
    builder *b = malloc(sizeof *b);
    assert_non_null(b);
    memset(b, 0, sizeof *b);
    b->s = &S;
    b->sweep = &S.sweep;
    assert_int_equal(fig_bifurcation(b), TD_OK);
    assert_int_equal(b->fig.npanels, 2);
    assert_true(b->panel[0].y.lo == b->panel[1].y.lo && b->panel[0].y.hi == b->panel[1].y.hi);
    const td_sweep_result *rs[2] = {&S.sweep, &S.compare};
    int unphysical_total = 0;
    for (int k = 0; k < 2; k++) {
        const td_sweep_result *r = rs[k];
        const td_panel *p = &b->panel[k];
        const td_sweep_branch *br[2] = {&r->up, &r->down};
        assert_true(p->nseries >= 2);
        assert_int_equal(p->series[0].marker, TD_MARKER_CIRCLE);
        assert_int_equal(p->series[1].marker, TD_MARKER_RING);
        assert_true(p->series[1].width > p->series[0].width);
        assert_true(p->series[0].color != p->series[1].color);
        int unphysical = 0;
        for (int d = 0; d < 2; d++)
            for (int i = 0; i < r->n; i++) {
                unphysical += br[d]->valid[i] == 0;
                for (int j = 0; j < r->points; j++) {
                    double y = p->series[d].y[i * r->points + j];
                    assert_true(br[d]->valid[i] == 1 ? y == br[d]->poincare_x[i * r->points + j] : isnan(y));
                }
            }
        if (unphysical > 0) {
            assert_int_equal(p->nseries, 3);
            assert_int_equal(p->series[2].marker, TD_MARKER_CROSS);
            assert_int_equal(p->series[2].n, unphysical * r->points);
        } else
            assert_int_equal(p->nseries, 2);
        unphysical_total += unphysical;
    }
    print_message("# bifurcation: %d values not physical (both models, both directions)\n", unphysical_total);
    scratch_free(&b->sc);
    free(b);
}

/* The map's CSV opens with the figure's comment block, then a unit line
 * for every column of its header. */
static void map_csv_comment_block(void **state)
{
    (void)state;
    int i = td_figures_find("map-omega-e-f-m");
    assert_true(i >= 0);
    char path[4200], csv[4300];
    td_error err;
    assert_int_equal(td_figures_write(&S, i, dir, &(td_figure_options){TD_FORMAT_PNG, 72, false, "preset: test"},
                                      path, sizeof path, &err),
                     TD_OK);
    snprintf(csv, sizeof csv, "%.*s.csv", (int)(strlen(path) - 4), path);
    FILE *f = fopen(csv, "r");
    assert_non_null(f);
    char line[2048], units[64][64];
    int nunits = 0, n = 0;
    bool header = false;
    while (!header && fgets(line, sizeof line, f)) {
        n++;
        if (n == 1)
            assert_true(strncmp(line, "# tribodyn ", 11) == 0 && strstr(line, "figure map-omega-e-f-m"));
        if (n == 2)
            assert_string_equal(line, "# preset: test\n");
        if (line[0] == '#') {
            /* "# name: unit", the name without spaces */
            size_t len = strcspn(line + 2, ": \n");
            if (len > 0 && len < sizeof units[0] && line[2 + len] == ':' && line[3 + len] == ' ' && nunits < 64)
                snprintf(units[nunits++], sizeof units[0], "%.*s", (int)len, line + 2);
            continue;
        }
        header = true;
    }
    fclose(f);
    assert_true(header);
    int cols = 0;
    char *save = NULL;
    for (char *c = strtok_r(line, ",\n", &save); c; c = strtok_r(NULL, ",\n", &save), cols++) {
        bool found = false;
        for (int k = 0; k < nunits && !found; k++)
            found = strcmp(units[k], c) == 0;
        if (!found)
            fail_msg("%s: no unit line for column %s", csv, c);
    }
    assert_int_equal(cols, 12);
}

/* The compare figure's difference columns are those of the p-p columns
 * beside them, in the same CSV, and its comment block names every column. */
static void compare_difference_in_csv(void **state)
{
    (void)state;
    csv_table t;
    write_and_read("frequency-response-vs-conventional", &t);
    static const char *const dirs[2] = {"up", "down"};
    for (int d = 0; d < 2; d++) {
        char e[64], c[64], dl[64];
        snprintf(e, sizeof e, "pp_x_enhanced_%s", dirs[d]);
        snprintf(c, sizeof c, "pp_x_conventional_%s", dirs[d]);
        snprintf(dl, sizeof dl, "delta_pp_x_percent_enhanced_%s", dirs[d]);
        const double *ve = csv_col(&t, e), *vc = csv_col(&t, c), *vd = csv_col(&t, dl);
        int rows = 0;
        for (int i = 0; i < t.nrows; i++) {
            if (isnan(ve[i]))
                continue;
            double want = 100.0 * (ve[i] / vc[i] - 1.0);
            if (!(fabs(vd[i] - want) <= 1e-7 * (1.0 + fabs(want))))
                fail_msg("%s row %d: %.10g, from the p-p columns %.10g", dl, i, vd[i], want);
            rows++;
        }
        assert_int_equal(rows, S.compare.n);
    }
    assert_true(t.comment_lines >= t.ncols);
    csv_table_free(&t);
}

/* Over the mesh cycle the single-pair zone is shaded, from the phase the
 * oldest pair leaves at E (the fraction of the contact ratio) to the next
 * pair's entry at 1; the stiffness models differ by dash pattern. */
static void cycle_band_and_dashes(void **state)
{
    (void)state;
    builder *b = malloc(sizeof *b);
    assert_non_null(b);
    const double eps = film_model(&S)->gear.contact_ratio, f = eps - floor(eps);
    assert_true(eps > 1.0 && eps < 2.0);
    build_into(b, fig_mesh_cycle);
    assert_int_equal(b->fig.npanels, 3);
    for (int k = 0; k < 3; k++) {
        assert_int_equal(b->panel[k].nbands, 1);
        assert_true(fabs(b->panel[k].band[0].lo - f) < 1e-12 && b->panel[k].band[0].hi == 1.0);
    }
    scratch_free(&b->sc);
    build_into(b, fig_stiffness_models);
    const td_panel *p = &b->panel[0];
    assert_int_equal(p->nseries, 3);
    for (int i = 0; i < 3; i++)
        for (int j = i + 1; j < 3; j++)
            assert_true(p->series[i].dash != p->series[j].dash && p->series[i].color != p->series[j].color);
    scratch_free(&b->sc);
    free(b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_figure_as_png),
        cmocka_unit_test(every_figure_on_its_page),
        cmocka_unit_test(svg_and_pdf_headers),
        cmocka_unit_test(compare_figure_data),
        cmocka_unit_test(unwritable_directory),
        cmocka_unit_test(caller_data_figures),
        cmocka_unit_test(map_figure_of_a_map),
        cmocka_unit_test(map_figure_of_the_set),
        cmocka_unit_test(map_figure_from_the_command),
        /* issue 15: response figures */
        cmocka_unit_test(resp_case_differences),
        cmocka_unit_test(resp_case_differences_exact),
        cmocka_unit_test(resp_steady_orbits),
        cmocka_unit_test(resp_poincare_limits),
        cmocka_unit_test(resp_conventional_response),
        cmocka_unit_test(resp_case_letters),
        cmocka_unit_test(resp_case_interpolated),
        /* issue 15: contact and beyond figures */
        cmocka_unit_test(loa_ratio_columns),
        cmocka_unit_test(load_sharing_sums_to_100),
        cmocka_unit_test(loa_marks_and_band),
        cmocka_unit_test(profiles_share_limits),
        cmocka_unit_test(mesh_cycle_columns),
        cmocka_unit_test(sweeps_mark_operating_point),
        cmocka_unit_test(bifurcation_validity),
        cmocka_unit_test(map_csv_comment_block),
        cmocka_unit_test(compare_difference_in_csv),
        cmocka_unit_test(cycle_band_and_dashes),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
