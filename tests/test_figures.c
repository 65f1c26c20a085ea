/* The figure set: every figure is written, decodes, has the size asked
 * for, is not blank, and has its data beside it; SVG and PDF have valid
 * headers; the 3-D surfaces render (offscreen, no display). The study runs
 * at a light resolution (241 EHL nodes, 60 mesh periods, 6 values in the
 * compare sweep) to stay quick. */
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

#include "td_figures.h"

static td_study S;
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
    assert_int_equal(td_figures_write_set(&S, NULL, dir, TD_FORMAT_PNG, 100, 2, NULL, done, &err), TD_OK);
    for (int i = 0; i < n; i++) {
        const char *name = td_figures_entry(i)->name;
        assert_true(done[i].written);
        char want[600];
        snprintf(want, sizeof want, "%s/%s.png", dir, name);
        assert_string_equal(done[i].path, want);
        cairo_surface_t *img = cairo_image_surface_create_from_png(done[i].path);
        if (cairo_surface_status(img) != CAIRO_STATUS_SUCCESS)
            fail_msg("%s does not decode", done[i].path);
        /* the page sizes in points at 100 dpi: 480 x 320 by default, larger for
         * stacked or side-by-side panels and the 3-D views (640 x 480) */
        int w = cairo_image_surface_get_width(img), h = cairo_image_surface_get_height(img);
        if (w < 480 * 100 / 72 - 1 || h < 320 * 100 / 72 - 1 || w > 1400 || h > 1000)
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
                           "frequency-response-vs-conventional"};
    const td_format fmts[] = {TD_FORMAT_SVG, TD_FORMAT_PDF};
    for (size_t k = 0; k < sizeof names / sizeof names[0]; k++)
        for (int f = 0; f < 2; f++) {
            int i = td_figures_find(names[k]);
            assert_true(i >= 0);
            char path[4200];
            td_error err;
            assert_int_equal(td_figures_write(&S, i, dir, fmts[f], 100, path, sizeof path, &err), TD_OK);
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
    assert_int_equal(td_figures_write(&S, i, dir, TD_FORMAT_PNG, 100, path, sizeof path, &err), TD_OK);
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
    assert_int_equal(td_figures_write(&bare, i, dir, TD_FORMAT_PNG, 100, path, sizeof path, &err), TD_ERR_INVALID);
    assert_non_null(strstr(err.msg, "compare part"));
}

static void unwritable_directory(void **state)
{
    (void)state;
    char path[4200];
    td_error err;
    td_status st = td_figures_write(&S, 0, "/nonexistent/figures", TD_FORMAT_PNG, 100, path, sizeof path, &err);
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_figure_as_png),
        cmocka_unit_test(svg_and_pdf_headers),
        cmocka_unit_test(compare_figure_data),
        cmocka_unit_test(unwritable_directory),
        cmocka_unit_test(caller_data_figures),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
