/* The terminal plot canvas (render/td_braille.h): dot encoding, lines and
 * clipping, layout of the frame, ticks and labels, the legend, the ASCII
 * fallback, bad data and speed. Expected cells are worked out from the rules
 * stated in the header: xlo on the centre of the leftmost dot column, xhi on
 * the rightmost; yhi on the top dot row, ylo on the bottom one; nearest dot.
 * Braille bits: 1, 2, 4, 64 down the left column, 8, 16, 32, 128 down the right. */
#include <float.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cmocka.h>

#include "td_braille.h"

/* the bit of dot row r (0..3), dot column k (0, 1) of a cell */
static int dot_bit(int r, int k)
{
    static const int left[4] = {1, 2, 4, 64}, right[4] = {8, 16, 32, 128};
    return k == 0 ? left[r] : right[r];
}

/* U+2800 + bits in UTF-8: E2, A0 + bits / 64, 80 + bits % 64 */
static void braille_utf8(int bits, char out[4])
{
    out[0] = (char)0xE2;
    out[1] = (char)(0xA0 + (bits >> 6));
    out[2] = (char)(0x80 + (bits & 0x3F));
    out[3] = '\0';
}

/* the braille bits of a cell: 0 for a blank, -1 for anything else */
static int cell_bits(const td_canvas *c, int col, int row)
{
    const unsigned char *g = (const unsigned char *)td_canvas_cell(c, col, row, NULL);
    if (strcmp((const char *)g, " ") == 0)
        return 0;
    if (strlen((const char *)g) == 3 && g[0] == 0xE2 && (g[1] & 0xFC) == 0xA0)
        return ((g[1] & 0x03) << 6) | (g[2] & 0x3F);
    return -1;
}

static bool cell_is(const td_canvas *c, int col, int row, const char *want)
{
    return strcmp(td_canvas_cell(c, col, row, NULL), want) == 0;
}

/* s (UTF-8) in consecutive cells from (col, row) */
static bool text_at(const td_canvas *c, int col, int row, const char *s)
{
    while (*s) {
        unsigned char b = (unsigned char)*s;
        size_t n = b < 0x80 ? 1 : (b < 0xE0 ? 2 : (b < 0xF0 ? 3 : 4));
        const char *g = td_canvas_cell(c, col++, row, NULL);
        if (strlen(g) != n || memcmp(g, s, n) != 0)
            return false;
        s += n;
    }
    return true;
}

static int find_text(const td_canvas *c, int row, const char *s)
{
    for (int col = 0; col < td_canvas_cols(c); col++)
        if (text_at(c, col, row, s))
            return col;
    return -1;
}

static void show(const td_canvas *c)
{
    char *t = td_canvas_text(c);
    if (t)
        print_message("%s\n", t);
    free(t);
}

static td_canvas *make(int cols, int rows, bool utf8)
{
    td_error err;
    td_canvas *c = td_canvas_create(cols, rows, utf8, &err);
    if (!c)
        fail_msg("td_canvas_create(%d, %d): %s", cols, rows, err.msg);
    return c;
}

typedef struct {
    int c0, r0, nc, nr;
} area;

static area data_area(const td_canvas *c)
{
    area a;
    td_canvas_data_area(c, &a.c0, &a.r0, &a.nc, &a.nr);
    return a;
}

static bool inside(area a, int col, int row)
{
    return col >= a.c0 && col < a.c0 + a.nc && row >= a.r0 && row < a.r0 + a.nr;
}

/* no braille anywhere outside the data area */
static void assert_nothing_outside(const td_canvas *c)
{
    area a = data_area(c);
    for (int row = 0; row < td_canvas_rows(c); row++)
        for (int col = 0; col < td_canvas_cols(c); col++)
            if (!inside(a, col, row) && cell_bits(c, col, row) > 0)
                fail_msg("a dot outside the data area at (%d, %d)", col, row);
}

static void assert_frame(const td_canvas *c)
{
    area a = data_area(c);
    int l = a.c0 - 1, r = a.c0 + a.nc, t = a.r0 - 1, b = a.r0 + a.nr;
    assert_true(cell_is(c, l, t, "┌"));
    assert_true(cell_is(c, r, t, "┐"));
    assert_true(cell_is(c, l, b, "└"));
    assert_true(cell_is(c, r, b, "┘"));
}

static const td_canvas_axes unit_axes = {NULL, NULL, NULL, 0, 1, 0, 1, false, 0};

/* ---- dots ---- */

static void single_point_encoding(void **state)
{
    (void)state;
    td_canvas *c = make(40, 12, true);
    td_canvas_plot(c, &unit_axes, NULL, 0); /* only for the data area */
    area a = data_area(c);
    int w = 2 * a.nc, h = 4 * a.nr;
    /* dot column 3, dot row 6: cell (1, 1) of the data area, its right column,
     * third dot down: dot 6, bit 32, U+2820 */
    double x = 3.0 / (w - 1), y = 1 - 6.0 / (h - 1);
    td_canvas_series s = {NULL, &x, &y, 1, TD_MARK_POINTS, 2};
    td_canvas_plot(c, &unit_axes, &s, 1);
    char want[4];
    braille_utf8(dot_bit(2, 1), want);
    assert_int_equal(dot_bit(2, 1), 32);
    int color;
    assert_string_equal(td_canvas_cell(c, a.c0 + 1, a.r0 + 1, &color), want);
    assert_string_equal(want, "\xE2\xA0\xA0");
    assert_int_equal(color, 2);
    for (int row = a.r0; row < a.r0 + a.nr; row++)
        for (int col = a.c0; col < a.c0 + a.nc; col++)
            if (col != a.c0 + 1 || row != a.r0 + 1)
                assert_int_equal(cell_bits(c, col, row), 0);
    int lc, lr;
    assert_true(td_canvas_locate(c, x, y, &lc, &lr));
    assert_int_equal(lc, a.c0 + 1);
    assert_int_equal(lr, a.r0 + 1);
    /* the corners of the range: dot (0, h - 1) is bit 64 of the bottom-left cell */
    double cx[2] = {0, 1}, cy[2] = {0, 1};
    td_canvas_series corners = {NULL, cx, cy, 2, TD_MARK_POINTS, 1};
    td_canvas_plot(c, &unit_axes, &corners, 1);
    assert_int_equal(cell_bits(c, a.c0, a.r0 + a.nr - 1), 64);
    assert_int_equal(cell_bits(c, a.c0 + a.nc - 1, a.r0), 8);
    td_canvas_free(c);
}

static void horizontal_and_vertical_lines(void **state)
{
    (void)state;
    td_canvas *c = make(40, 12, true);
    td_canvas_plot(c, &unit_axes, NULL, 0);
    area a = data_area(c);
    int h = 4 * a.nr;
    /* dot row 8 = dot row 0 of cell row 2: dots 1 and 4, U+2809, in every cell */
    double x[2] = {0, 1}, y[2];
    y[0] = y[1] = 1 - 8.0 / (h - 1);
    td_canvas_series s = {NULL, x, y, 2, TD_MARK_LINE, 1};
    td_canvas_plot(c, &unit_axes, &s, 1);
    show(c);
    assert_int_equal(dot_bit(0, 0) | dot_bit(0, 1), 0x09);
    for (int row = a.r0; row < a.r0 + a.nr; row++)
        for (int col = a.c0; col < a.c0 + a.nc; col++) {
            if (row == a.r0 + 2)
                assert_true(cell_is(c, col, row, "\xE2\xA0\x89"));
            else
                assert_int_equal(cell_bits(c, col, row), 0);
        }
    /* x = xlo: the left dot column, dots 1, 2, 3, 7 = 0x47 (U+2847) in every row */
    double vx[2] = {0, 0}, vy[2] = {0, 1};
    td_canvas_series v = {NULL, vx, vy, 2, TD_MARK_LINE, 1};
    td_canvas_plot(c, &unit_axes, &v, 1);
    for (int row = a.r0; row < a.r0 + a.nr; row++) {
        assert_true(cell_is(c, a.c0, row, "\xE2\xA1\x87"));
        assert_int_equal(cell_bits(c, a.c0 + 1, row), 0);
    }
    td_canvas_free(c);
}

/* the dot columns that have at least one dot, from the cells */
static void dot_columns(const td_canvas *c, bool *has)
{
    area a = data_area(c);
    for (int k = 0; k < 2 * a.nc; k++)
        has[k] = false;
    for (int row = a.r0; row < a.r0 + a.nr; row++)
        for (int col = a.c0; col < a.c0 + a.nc; col++) {
            int b = cell_bits(c, col, row);
            if (b < 0)
                fail_msg("not braille in the data area at (%d, %d)", col, row);
            int left = dot_bit(0, 0) | dot_bit(1, 0) | dot_bit(2, 0) | dot_bit(3, 0);
            if (b & left)
                has[2 * (col - a.c0)] = true;
            if (b & ~left & 0xFF)
                has[2 * (col - a.c0) + 1] = true;
        }
}

static void diagonal_without_gaps(void **state)
{
    (void)state;
    td_canvas *c = make(70, 24, true);
    double x[2] = {0, 1}, y[2] = {0, 1};
    td_canvas_series s = {NULL, x, y, 2, TD_MARK_LINE, 1};
    td_canvas_plot(c, &unit_axes, &s, 1);
    area a = data_area(c);
    /* dot 7 (bottom left) of the first cell, dot 4 (top right) of the last */
    assert_true(cell_bits(c, a.c0, a.r0 + a.nr - 1) & 64);
    assert_true(cell_bits(c, a.c0 + a.nc - 1, a.r0) & 8);
    bool has[600] = {false};
    dot_columns(c, has);
    for (int k = 0; k < 2 * a.nc; k++)
        if (!has[k])
            fail_msg("dot column %d of the diagonal is empty", k);
    assert_nothing_outside(c);
    assert_frame(c);
    td_canvas_free(c);
}

static void clipping(void **state)
{
    (void)state;
    td_canvas *c = make(60, 20, true);
    /* from far outside to far outside through the area: the same diagonal */
    double x[2] = {-1e6, 1e6}, y[2] = {-1e6, 1e6};
    td_canvas_series s = {NULL, x, y, 2, TD_MARK_LINE, 1};
    td_canvas_plot(c, &unit_axes, &s, 1);
    area a = data_area(c);
    assert_true(cell_bits(c, a.c0, a.r0 + a.nr - 1) & 64);
    assert_true(cell_bits(c, a.c0 + a.nc - 1, a.r0) & 8);
    bool has[600] = {false};
    dot_columns(c, has);
    for (int k = 0; k < 2 * a.nc; k++)
        assert_true(has[k]);
    assert_nothing_outside(c);
    assert_frame(c);
    /* from +-1e300 a vertical and a horizontal line through the area: whole */
    double vx[2] = {0.5, 0.5}, vy[2] = {-1e300, 1e300};
    td_canvas_series v = {NULL, vx, vy, 2, TD_MARK_LINE, 1};
    td_canvas_plot(c, &unit_axes, &v, 1);
    int vcol = a.c0 + (int)lround(0.5 * (2 * a.nc - 1)) / 2;
    for (int row = a.r0; row < a.r0 + a.nr; row++)
        assert_true(cell_bits(c, vcol, row) > 0);
    assert_nothing_outside(c);
    td_canvas_series hz = {NULL, vy, vx, 2, TD_MARK_LINE, 1};
    td_canvas_plot(c, &unit_axes, &hz, 1);
    dot_columns(c, has);
    for (int k = 0; k < 2 * a.nc; k++)
        assert_true(has[k]);
    assert_nothing_outside(c);
    /* a diagonal from +-1e300: the offset of the area is below the rounding of
     * the ends, so where it crosses is not exact; it must still stay inside */
    x[0] = y[0] = -1e300;
    x[1] = y[1] = 1e300;
    td_canvas_plot(c, &unit_axes, &s, 1);
    assert_nothing_outside(c);
    assert_frame(c);
    /* one end inside, one far off: only the part inside, to the frame */
    double x2[2] = {0.5, 0.5}, y2[2] = {0.5, 1e300};
    td_canvas_series s2 = {NULL, x2, y2, 2, TD_MARK_LINE, 1};
    td_canvas_plot(c, &unit_axes, &s2, 1);
    int col = a.c0 + (int)lround(0.5 * (2 * a.nc - 1)) / 2;
    for (int row = a.r0; row < a.r0 + a.nr / 2; row++)
        assert_true(cell_bits(c, col, row) > 0);
    assert_int_equal(cell_bits(c, col, a.r0 + a.nr - 1), 0);
    assert_nothing_outside(c);
    assert_frame(c);
    /* a line that passes by: nothing at all */
    double x3[2] = {-1e300, 1e300}, y3[2] = {2, 2};
    td_canvas_series s3 = {NULL, x3, y3, 2, TD_MARK_LINE, 1};
    td_canvas_plot(c, &unit_axes, &s3, 1);
    for (int row = 0; row < td_canvas_rows(c); row++)
        for (int k = 0; k < td_canvas_cols(c); k++)
            assert_true(cell_bits(c, k, row) <= 0);
    /* infinities and DBL_MAX: skipped or clipped, never drawn outside */
    double x4[6] = {0.2, INFINITY, 0.4, DBL_MAX, -DBL_MAX, 0.9}, y4[6] = {0.2, 0.5, -INFINITY, DBL_MAX, 0.5, 0.9};
    td_canvas_series s4 = {NULL, x4, y4, 6, TD_MARK_LINE, 1};
    td_canvas_plot(c, &unit_axes, &s4, 1);
    assert_nothing_outside(c);
    assert_frame(c);
    td_canvas_free(c);
}

static void nan_breaks_a_line(void **state)
{
    (void)state;
    td_canvas *c = make(60, 14, true);
    double x[5] = {0, 0.3, NAN, 0.7, 1}, y[5] = {0.5, 0.5, 0.5, 0.5, 0.5};
    td_canvas_series s = {NULL, x, y, 5, TD_MARK_LINE, 1};
    td_canvas_plot(c, &unit_axes, &s, 1);
    area a = data_area(c);
    int w = 2 * a.nc;
    long k1 = lround(0.3 * (w - 1)), k2 = lround(0.7 * (w - 1));
    bool has[600] = {false};
    dot_columns(c, has);
    for (int k = 0; k < w; k++) {
        if (k > k1 && k < k2 && has[k])
            fail_msg("dot column %d between the two pieces (%ld, %ld) has a dot", k, k1, k2);
        if ((k <= k1 || k >= k2) && !has[k])
            fail_msg("dot column %d of a piece is empty", k);
    }
    /* a y of NaN breaks it the same way */
    double y2[5] = {0.5, 0.5, 0.5, 0.5, 0.5}, x2[5] = {0, 0.3, 0.5, 0.7, 1};
    y2[2] = NAN;
    td_canvas_series s2 = {NULL, x2, y2, 5, TD_MARK_LINE, 1};
    td_canvas_plot(c, &unit_axes, &s2, 1);
    dot_columns(c, has);
    for (int k = (int)k1 + 1; k < k2; k++)
        assert_false(has[k]);
    /* a lone finite point between gaps still shows, as one dot */
    double x3[3] = {0.2, 0.5, 0.8}, y3[3] = {NAN, 0.5, NAN};
    td_canvas_series s3 = {NULL, x3, y3, 3, TD_MARK_LINE, 1};
    td_canvas_plot(c, &unit_axes, &s3, 1);
    int col, row, dots = 0;
    assert_true(td_canvas_locate(c, 0.5, 0.5, &col, &row));
    for (int r = a.r0; r < a.r0 + a.nr; r++)
        for (int k = a.c0; k < a.c0 + a.nc; k++)
            dots += __builtin_popcount((unsigned)(cell_bits(c, k, r) > 0 ? cell_bits(c, k, r) : 0));
    assert_int_equal(dots, 1);
    assert_true(cell_bits(c, col, row) > 0);
    td_canvas_free(c);
}

/* ---- layout ---- */

static void axes_layout(void **state)
{
    (void)state;
    /* 60 x 20: title row 0, y label row 1, frame rows 2 and 17, data rows 3..16
     * (14), tick labels row 18, x label row 19. y in [0, 1] over 14 rows: a
     * tick every 4 rows wanted, step 0.25 (0, 0.25, 0.5, 0.75, 1); the widest
     * label "0.25" makes the margin 4, the frame column 4, data from column 5,
     * 54 columns to the right frame at 59. x in [0, 10] over 54 columns: a tick
     * every ~10 columns, step 2. Dot column of x: x / 10 * 107; cell = dot / 2. */
    td_canvas *c = make(60, 20, true);
    td_canvas_axes ax = {"Axes test", "x (s)", "y (m)", 0, 10, 0, 1, false, 0};
    double x[2] = {0, 10}, y[2] = {0.2, 0.8};
    td_canvas_series s = {NULL, x, y, 2, TD_MARK_LINE, 1};
    td_canvas_plot(c, &ax, &s, 1);
    show(c);
    area a = data_area(c);
    assert_int_equal(a.c0, 5);
    assert_int_equal(a.r0, 3);
    assert_int_equal(a.nc, 54);
    assert_int_equal(a.nr, 14);
    double xlo, xhi, ylo, yhi;
    td_canvas_range(c, &xlo, &xhi, &ylo, &yhi);
    assert_true(xlo == 0 && xhi == 10 && ylo == 0 && yhi == 1); /* explicit: no widening */
    assert_true(cell_is(c, 4, 2, "┌"));
    assert_true(cell_is(c, 59, 2, "┐"));
    assert_true(cell_is(c, 4, 17, "└"));
    assert_true(cell_is(c, 59, 17, "┘"));
    assert_true(cell_is(c, 30, 2, "─"));
    assert_true(cell_is(c, 59, 9, "│"));
    /* title centred: (60 - 9) / 2 = 25; y label at the left; x label centred
     * under the data: 5 + (54 - 5) / 2 = 29 */
    assert_int_equal(find_text(c, 0, "Axes test"), 25);
    assert_int_equal(find_text(c, 1, "y (m)"), 0);
    assert_int_equal(find_text(c, 19, "x (s)"), 29);
    /* x ticks: dots 0, 21.4, 42.8, 64.2, 85.6, 107 -> columns 5, 15, 26, 37, 48,
     * 58; labels centred (start = column - width / 2), "┬" on the frame */
    const char *xl[6] = {"0", "2", "4", "6", "8", "10"};
    const int xcol[6] = {5, 15, 26, 37, 48, 58};
    for (int i = 0; i < 6; i++) {
        int w = (int)strlen(xl[i]);
        if (!text_at(c, xcol[i] - w / 2, 18, xl[i]))
            fail_msg("x tick label %s not at column %d", xl[i], xcol[i] - w / 2);
        assert_true(cell_is(c, xcol[i], 17, "┬"));
    }
    /* no other tick marks on the bottom frame */
    int marks = 0;
    for (int k = 5; k < 59; k++)
        marks += cell_is(c, k, 17, "┬");
    assert_int_equal(marks, 6);
    /* y ticks: dot row (1 - y) * 55 -> 0, 13.75, 27.5, 41.25, 55 -> rows 3, 6,
     * 10, 13, 16; labels right-aligned against the frame (last character in
     * column 3), "┤" on the frame */
    const char *yl[5] = {"1", "0.75", "0.5", "0.25", "0"};
    const int yrow[5] = {3, 6, 10, 13, 16};
    for (int i = 0; i < 5; i++) {
        int w = (int)strlen(yl[i]);
        if (!text_at(c, 4 - w, yrow[i], yl[i]))
            fail_msg("y tick label %s not right-aligned on row %d", yl[i], yrow[i]);
        if (4 - w > 0)
            assert_true(cell_is(c, 4 - w - 1, yrow[i], " "));
        assert_true(cell_is(c, 4, yrow[i], "┤"));
    }
    assert_true(cell_is(c, 4, 4, "│"));
    td_canvas_free(c);
}

static void title_truncated(void **state)
{
    (void)state;
    const char *title = "A very long title that cannot fit in twenty columns";
    td_canvas *c = make(20, 10, true);
    td_canvas_axes ax = {title, NULL, NULL, NAN, NAN, NAN, NAN, false, 0};
    td_canvas_plot(c, &ax, NULL, 0);
    assert_true(text_at(c, 0, 0, "A very long title t…"));
    td_canvas_free(c);
    c = make(20, 10, false);
    td_canvas_plot(c, &ax, NULL, 0);
    assert_true(text_at(c, 0, 0, "A very long title..."));
    td_canvas_free(c);
}

static void auto_ranges(void **state)
{
    (void)state;
    td_canvas *c = make(60, 20, true);
    td_canvas_axes ax = {NULL, NULL, NULL, NAN, NAN, NAN, NAN, false, 0};
    double x[3] = {0.13, 0.5, 0.87}, y[3] = {-3.3, 7.1, 2};
    td_canvas_series s = {NULL, x, y, 3, TD_MARK_LINE, 1};
    td_canvas_plot(c, &ax, &s, 1);
    double xlo, xhi, ylo, yhi;
    td_canvas_range(c, &xlo, &xhi, &ylo, &yhi);
    /* widened around the data, to round ends */
    assert_true(xlo <= 0.13 && xhi >= 0.87 && xlo > -1 && xhi < 2);
    assert_true(ylo <= -3.3 && yhi >= 7.1 && ylo >= -10 && yhi <= 10);
    assert_true(fabs(xlo * 10 - nearbyint(xlo * 10)) < 1e-9 && fabs(xhi * 10 - nearbyint(xhi * 10)) < 1e-9);
    assert_true(ylo * 2 == nearbyint(ylo * 2) && yhi * 2 == nearbyint(yhi * 2)); /* on a step of 0.5 or more */
    /* the tick at the top of the range labels the top data row */
    area a = data_area(c);
    char top[32];
    snprintf(top, sizeof top, "%g", yhi);
    assert_int_equal(find_text(c, a.r0, top), a.c0 - 1 - (int)strlen(top));
    /* all-equal values: a range around them */
    double ye[3] = {5, 5, 5};
    td_canvas_series se = {NULL, x, ye, 3, TD_MARK_LINE, 1};
    td_canvas_plot(c, &ax, &se, 1);
    td_canvas_range(c, &xlo, &xhi, &ylo, &yhi);
    assert_true(ylo < 5 && yhi > 5 && yhi - ylo < 10);
    /* a single point */
    double x1 = 0, y1 = 0;
    td_canvas_series s1 = {NULL, &x1, &y1, 1, TD_MARK_POINTS, 1};
    td_canvas_plot(c, &ax, &s1, 1);
    td_canvas_range(c, &xlo, &xhi, &ylo, &yhi);
    assert_true(xlo < 0 && xhi > 0 && ylo < 0 && yhi > 0);
    int col, row;
    assert_true(td_canvas_locate(c, 0, 0, &col, &row));
    assert_true(cell_bits(c, col, row) > 0);
    /* x zoomed in: the auto y range comes from the points in view */
    double xz[4] = {0, 0.5, 1, 10}, yz[4] = {0, 0.5, 1, 100};
    td_canvas_axes zoom = {NULL, NULL, NULL, 0, 1, NAN, NAN, false, 0};
    td_canvas_series sz = {NULL, xz, yz, 4, TD_MARK_LINE, 1};
    td_canvas_plot(c, &zoom, &sz, 1);
    td_canvas_range(c, &xlo, &xhi, &ylo, &yhi);
    assert_true(xlo == 0 && xhi == 1 && ylo <= 0 && yhi >= 1 && yhi <= 2);
    td_canvas_free(c);
}

/* ---- the legend ---- */

/* the (col, row) where text s is, or false */
static bool find_anywhere(const td_canvas *c, const char *s, int *col, int *row)
{
    for (int r = 0; r < td_canvas_rows(c); r++) {
        int k = find_text(c, r, s);
        if (k >= 0) {
            *col = k;
            *row = r;
            return true;
        }
    }
    return false;
}

static void legend_placement(void **state)
{
    (void)state;
    td_canvas *c = make(60, 20, true);
    td_canvas_axes ax = {"Legend", NULL, NULL, 0, 1, 0, 1, true, 0};
    /* a zigzag filling the left half, top to bottom */
    enum { N = 200 };
    double x[N], y[N];
    for (int i = 0; i < N; i++) {
        x[i] = 0.45 * i / (N - 1);
        y[i] = i % 2;
    }
    td_canvas_series s[2] = {{"left half", x, y, N, TD_MARK_LINE, 3}, {NULL, x, y, 0, TD_MARK_LINE, 4}};
    td_canvas_plot(c, &ax, s, 2);
    show(c);
    area a = data_area(c);
    int col, row;
    assert_true(find_anywhere(c, "left half", &col, &row));
    assert_true(inside(a, col, row));
    assert_true(col > a.c0 + a.nc / 2);
    assert_int_equal(row, a.r0); /* the top right corner, first on a tie */
    /* the marker before it in the series colour */
    int color;
    assert_string_equal(td_canvas_cell(c, col - 3, row, &color), "─");
    assert_int_equal(color, 3);
    assert_string_equal(td_canvas_cell(c, col - 2, row, &color), "─");
    assert_int_equal(color, 3);
    /* the box is joined to the frame; none of the data is drawn over it */
    assert_true(cell_is(c, col - 5, a.r0 - 1, "┬"));
    assert_true(cell_is(c, a.c0 + a.nc, a.r0 + 1, "┤"));
    assert_true(cell_is(c, col - 5, a.r0 + 1, "└"));
    assert_frame(c);

    /* data filling the top half: a bottom corner */
    for (int i = 0; i < N; i++) {
        x[i] = (double)i / (N - 1);
        y[i] = 0.55 + 0.45 * (i % 2);
    }
    s[0].label = "top";
    s[0].mark = TD_MARK_POINTS;
    td_canvas_plot(c, &ax, s, 2);
    show(c);
    assert_true(find_anywhere(c, "top", &col, &row));
    assert_int_equal(row, a.r0 + a.nr - 1);
    assert_string_equal(td_canvas_cell(c, col - 3, row, &color), "•");
    assert_int_equal(color, 3);

    /* no legend without the flag, or on a canvas too small for it */
    ax.legend = false;
    td_canvas_plot(c, &ax, s, 2);
    assert_false(find_anywhere(c, "top", &col, &row));
    td_canvas_free(c);
    c = make(20, 6, true);
    ax.legend = true;
    s[0].label = "a long legend label";
    td_canvas_plot(c, &ax, s, 2);
    assert_false(find_anywhere(c, "a long", &col, &row));
    td_canvas_free(c);
}

/* ---- ASCII ---- */

static void ascii_fallback(void **state)
{
    (void)state;
    td_canvas *c = make(50, 16, false);
    td_canvas_axes ax = {"Poincaré map of ω, µm — a title far too long to fit in fifty columns", "t (µs)",
                         "δ (µm)", NAN, NAN, NAN, NAN, true, 0};
    enum { N = 300 };
    double x[N], y[N], px[20], py[20];
    for (int i = 0; i < N; i++) {
        x[i] = i * 1e-7;
        y[i] = 3e-7 * sin(i * 0.05);
    }
    for (int i = 0; i < 20; i++) {
        px[i] = i * 1.5e-6;
        py[i] = -2e-7;
    }
    td_canvas_series s[2] = {{"δ_1 (µm)", x, y, N, TD_MARK_LINE, 1},
                             {"Poincaré", px, py, 20, TD_MARK_POINTS, 2}};
    td_canvas_plot(c, &ax, s, 2);
    show(c);
    char *t = td_canvas_text(c);
    assert_non_null(t);
    for (const char *p = t; *p; p++)
        if ((unsigned char)*p >= 128)
            fail_msg("a byte >= 128 in the ASCII canvas at offset %d", (int)(p - t));
    free(t);
    area a = data_area(c);
    int l = a.c0 - 1, r = a.c0 + a.nc, top = a.r0 - 1, b = a.r0 + a.nr;
    assert_true(cell_is(c, l, top, "+") && cell_is(c, r, top, "+"));
    assert_true(cell_is(c, l, b, "+") && cell_is(c, r, b, "+"));
    assert_true(cell_is(c, a.c0 + 1, top, "-"));
    int bars = 0;
    for (int row = a.r0; row < a.r0 + a.nr; row++) {
        assert_true(cell_is(c, l, row, "|") || cell_is(c, l, row, "+"));
        bars += cell_is(c, l, row, "|");
        assert_true(cell_is(c, r, row, "|") || cell_is(c, r, row, "+"));
    }
    assert_true(bars > 0);
    /* points as 'o'; the labels spelled in ASCII */
    int col, row;
    assert_true(find_anywhere(c, "o", &col, &row));
    assert_true(find_anywhere(c, "delta (um)", &col, &row));
    assert_true(find_anywhere(c, "t (us)", &col, &row));
    assert_true(find_anywhere(c, "...", &col, &row));
    td_canvas_free(c);

    /* density: a line at a dot row sets 2 dots per cell: '.'; the two dot rows of
     * the same cell row: 4 dots, ':' */
    c = make(40, 12, false);
    td_canvas_plot(c, &unit_axes, NULL, 0);
    a = data_area(c);
    int h = 4 * a.nr;
    double lx[5] = {0, 1, NAN, 0, 1}, ly[5];
    ly[0] = ly[1] = 1 - 4.0 / (h - 1);                        /* cell row 1, dot row 0 */
    ly[3] = ly[4] = 1 - 8.0 / (h - 1);                        /* cell row 2, dot row 0 */
    td_canvas_series s1 = {NULL, lx, ly, 2, TD_MARK_LINE, 1}; /* one line */
    td_canvas_plot(c, &unit_axes, &s1, 1);
    for (int k = a.c0; k < a.c0 + a.nc; k++)
        assert_true(cell_is(c, k, a.r0 + 1, "."));
    ly[3] = ly[4] = 1 - 5.0 / (h - 1); /* cell row 1, dot row 1 */
    td_canvas_series s2 = {NULL, lx, ly, 5, TD_MARK_LINE, 1};
    td_canvas_plot(c, &unit_axes, &s2, 1);
    for (int k = a.c0; k < a.c0 + a.nc; k++)
        assert_true(cell_is(c, k, a.r0 + 1, ":"));
    /* four dot rows filled: 8 dots, '#' */
    double fx[8] = {0, 1, NAN, 0, 1, NAN, 0, 1}, fy[8];
    for (int i = 0; i < 3; i++)
        fy[3 * i] = fy[3 * i + 1] = 1 - (4.0 + i) / (h - 1);
    fy[2] = fy[5] = NAN;
    double gx[2] = {0, 1}, gy[2] = {1 - 7.0 / (h - 1), 1 - 7.0 / (h - 1)};
    td_canvas_series s3[2] = {{NULL, fx, fy, 8, TD_MARK_LINE, 1}, {NULL, gx, gy, 2, TD_MARK_LINE, 1}};
    td_canvas_plot(c, &unit_axes, s3, 2);
    for (int k = a.c0; k < a.c0 + a.nc; k++)
        assert_true(cell_is(c, k, a.r0 + 1, "#"));
    td_canvas_free(c);
}

/* ---- bad data ---- */

static void no_data(void **state)
{
    (void)state;
    td_canvas *c = make(50, 16, true);
    td_canvas_axes ax = {"empty", "x", "y", NAN, NAN, NAN, NAN, true, 0};
    double x[4] = {NAN, NAN, INFINITY, 1}, y[4] = {NAN, 2, 1, -INFINITY};
    td_canvas_series s[4] = {{"a", x, y, 4, TD_MARK_LINE, 1},
                             {"b", NULL, y, 4, TD_MARK_LINE, 2},
                             {"c", x, NULL, 4, TD_MARK_POINTS, 3},
                             {"d", x, y, 0, TD_MARK_LINE, 4}};
    for (int k = 0; k < 5; k++) {
        if (k < 4)
            td_canvas_plot(c, &ax, s, k + 1);
        else
            td_canvas_plot(c, &ax, NULL, 3);
        area a = data_area(c);
        /* centred: row r0 + (rows - 1) / 2, column c0 + (cols - 7) / 2 */
        assert_int_equal(find_text(c, a.r0 + (a.nr - 1) / 2, "no data"), a.c0 + (a.nc - 7) / 2);
        assert_frame(c);
        for (int row = a.r0; row < a.r0 + a.nr; row++)
            for (int col = a.c0; col < a.c0 + a.nc; col++)
                assert_true(cell_bits(c, col, row) <= 0);
    }
    show(c);
    /* an empty plot with no axes at all */
    td_canvas_plot(c, NULL, NULL, -5);
    assert_true(find_anywhere(c, "no data", &(int){0}, &(int){0}));
    /* one finite point is data */
    double fx[2] = {NAN, 3}, fy[2] = {1, 4};
    td_canvas_series f = {"f", fx, fy, 2, TD_MARK_POINTS, 1};
    td_canvas_plot(c, &ax, &f, 1);
    assert_false(find_anywhere(c, "no data", &(int){0}, &(int){0}));
    td_canvas_free(c);
}

static void bad_ranges(void **state)
{
    (void)state;
    td_canvas *c = make(40, 12, true);
    double x[3] = {1, 2, 3}, y[3] = {1, 1e300, -1e300};
    td_canvas_series s = {NULL, x, y, 3, TD_MARK_LINE, 1};
    double xlo, xhi, ylo, yhi;
    /* huge values: a finite range around them */
    td_canvas_axes ax = {NULL, NULL, NULL, NAN, NAN, NAN, NAN, false, 0};
    td_canvas_plot(c, &ax, &s, 1);
    td_canvas_range(c, &xlo, &xhi, &ylo, &yhi);
    assert_true(isfinite(ylo) && isfinite(yhi) && ylo <= -1e300 && yhi >= 1e300);
    assert_nothing_outside(c);
    /* reversed explicit ranges are swapped */
    td_canvas_axes rev = {NULL, NULL, NULL, 10, 0, 5, -5, false, 0};
    td_canvas_plot(c, &rev, &s, 1);
    td_canvas_range(c, &xlo, &xhi, &ylo, &yhi);
    assert_true(xlo == 0 && xhi == 10 && ylo == -5 && yhi == 5);
    /* a zero-width explicit range is widened around its value */
    td_canvas_axes zero = {NULL, NULL, NULL, 5, 5, 0, 0, false, 0};
    td_canvas_plot(c, &zero, &s, 1);
    td_canvas_range(c, &xlo, &xhi, &ylo, &yhi);
    assert_true(xlo < 5 && xhi > 5 && ylo < 0 && yhi > 0);
    /* infinite ends count as not given; one end given, the other from the data */
    td_canvas_axes half = {NULL, NULL, NULL, -INFINITY, 2.5, 0, NAN, false, 0};
    double y2[3] = {0.5, 0.7, 0.9};
    td_canvas_series s2 = {NULL, x, y2, 3, TD_MARK_LINE, 1};
    td_canvas_plot(c, &half, &s2, 1);
    td_canvas_range(c, &xlo, &xhi, &ylo, &yhi);
    assert_true(xlo <= 1 && xhi == 2.5 && ylo == 0 && yhi >= 0.9 && yhi <= 1);
    /* extreme and tiny ranges */
    td_canvas_axes ext = {NULL, NULL, NULL, -DBL_MAX, DBL_MAX, 1e-310, 2e-310, false, 0};
    td_canvas_plot(c, &ext, &s, 1);
    td_canvas_range(c, &xlo, &xhi, &ylo, &yhi);
    assert_true(isfinite(xlo) && isfinite(xhi) && xlo < xhi && isfinite(ylo) && isfinite(yhi) && ylo < yhi);
    assert_nothing_outside(c);
    double tx[2] = {1, 1 + 1e-15}, ty[2] = {-DBL_MAX, DBL_MAX};
    td_canvas_series st = {NULL, tx, ty, 2, TD_MARK_LINE, 1};
    td_canvas_plot(c, &ax, &st, 1);
    td_canvas_range(c, &xlo, &xhi, &ylo, &yhi);
    assert_true(xlo < xhi && ylo < yhi && isfinite(ylo) && isfinite(yhi));
    assert_nothing_outside(c);
    td_canvas_free(c);
}

static void too_small_or_bad_canvas(void **state)
{
    (void)state;
    td_error err;
    const int sizes[5][2] = {{19, 24}, {80, 5}, {0, 0}, {-3, 10}, {1 << 30, 1 << 30}};
    for (int i = 0; i < 5; i++) {
        memset(&err, 0, sizeof err);
        assert_null(td_canvas_create(sizes[i][0], sizes[i][1], true, &err));
        assert_int_equal(err.code, TD_ERR_INVALID);
        assert_non_null(strstr(err.msg, "at least 20 x 6"));
    }
    assert_null(td_canvas_create(10, 10, true, NULL));
    td_canvas *c = make(20, 6, true);
    assert_int_equal(td_canvas_cols(c), 20);
    assert_int_equal(td_canvas_rows(c), 6);
    /* outside the canvas: an empty string and colour 0 */
    int color = 7;
    assert_string_equal(td_canvas_cell(c, 20, 0, &color), "");
    assert_int_equal(color, 0);
    assert_string_equal(td_canvas_cell(c, -1, -1, NULL), "");
    assert_false(td_canvas_locate(c, NAN, 0, NULL, NULL));
    /* a blank canvas before any plot */
    assert_string_equal(td_canvas_cell(c, 5, 3, NULL), " ");
    td_canvas_free(c);
    td_canvas_free(NULL);
    td_canvas_plot(NULL, NULL, NULL, 0);
    assert_null(td_canvas_text(NULL));
}

/* ---- colour ---- */

static void last_series_colour_wins(void **state)
{
    (void)state;
    td_canvas *c = make(40, 12, true);
    td_canvas_plot(c, &unit_axes, NULL, 0);
    area a = data_area(c);
    int w = 2 * a.nc, h = 4 * a.nr;
    /* series 1: a line along dot row 4 (cell row 1); series 2: one point at dot
     * (8, 5), in cell (4, 1) */
    double lx[2] = {0, 1}, ly[2] = {1 - 4.0 / (h - 1), 1 - 4.0 / (h - 1)};
    double px = 8.0 / (w - 1), py = 1 - 5.0 / (h - 1);
    td_canvas_series s[2] = {{"line", lx, ly, 2, TD_MARK_LINE, 3}, {"point", &px, &py, 1, TD_MARK_POINTS, 5}};
    td_canvas_plot(c, &unit_axes, s, 2);
    int color;
    char want[4];
    braille_utf8(dot_bit(0, 0) | dot_bit(0, 1) | dot_bit(1, 0), want);
    assert_string_equal(td_canvas_cell(c, a.c0 + 4, a.r0 + 1, &color), want);
    assert_int_equal(color, 5);
    for (int k = a.c0; k < a.c0 + a.nc; k++)
        if (k != a.c0 + 4) {
            braille_utf8(dot_bit(0, 0) | dot_bit(0, 1), want);
            assert_string_equal(td_canvas_cell(c, k, a.r0 + 1, &color), want);
            assert_int_equal(color, 3);
        }
    /* drawn the other way round, the line is on top */
    td_canvas_series r[2] = {s[1], s[0]};
    td_canvas_plot(c, &unit_axes, r, 2);
    td_canvas_cell(c, a.c0 + 4, a.r0 + 1, &color);
    assert_int_equal(color, 3);
    /* the frame and labels are in the default colour */
    td_canvas_cell(c, a.c0 - 1, a.r0 - 1, &color);
    assert_int_equal(color, 0);
    td_canvas_free(c);
}

/* ---- text, speed, robustness ---- */

static void text_dump(void **state)
{
    (void)state;
    td_canvas *c = make(30, 8, true);
    td_canvas_axes ax = {"T", NULL, NULL, 0, 1, 0, 1, false, 0};
    td_canvas_plot(c, &ax, NULL, 0);
    char *t = td_canvas_text(c);
    assert_non_null(t);
    int lines = 1;
    for (const char *p = t; *p; p++) {
        if (*p == '\n') {
            lines++;
            assert_true(p == t || p[-1] != ' '); /* trailing spaces trimmed */
        }
    }
    assert_int_equal(lines, 8);
    assert_true(t[strlen(t) - 1] != '\n');
    /* the first line: the title centred at (30 - 1) / 2 = 14, nothing after it */
    assert_true(strncmp(t, "              T\n", 16) == 0);
    free(t);
    td_canvas_free(c);
}

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static void speed(void **state)
{
    (void)state;
    enum { N = 13000 };
    double *x = malloc(N * sizeof *x), *y = malloc(N * sizeof *y);
    assert_non_null(x);
    assert_non_null(y);
    for (int i = 0; i < N; i++) {
        x[i] = i * 5e-5;
        y[i] = 1e-5 * exp(-x[i] * 3) * sin(2 * M_PI * 40 * x[i]) + 2e-6 * sin(2 * M_PI * 400 * x[i]);
    }
    td_canvas *c = make(200, 60, true);
    td_canvas_axes ax = {"history", "t (s)", "x (m)", NAN, NAN, NAN, NAN, true, 0};
    td_canvas_series s = {"x", x, y, N, TD_MARK_LINE, 1};
    double best = 1e9;
    for (int k = 0; k < 5; k++) {
        double t0 = now_ms();
        td_canvas_plot(c, &ax, &s, 1);
        double t1 = now_ms();
        best = fmin(best, t1 - t0);
    }
    print_message("13000 points into 200 x 60: %.3f ms\n", best);
    /* well under 5 ms in the release build; the bound leaves room for the
     * sanitizers and a loaded machine */
    assert_true(best < 50);
    td_canvas_free(c);
    free(x);
    free(y);
}

/* Random sizes, data and labels: every cell one valid character, the text has one
 * line per row, ASCII stays 7-bit (the sanitizers watch the rest). */
static unsigned long long rng = 88172645463325252ull;
static double uniform(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

static void random_plots(void **state)
{
    (void)state;
    const double specials[8] = {NAN, INFINITY, -INFINITY, 1e300, -1e300, DBL_MAX, 5e-324, 0};
    const char *labels[5] = {NULL, "", "ω_n (rad/s)", "a label much longer than the canvas is wide, surely",
                             "\xff\xfe bad"};
    double x[3][64], y[3][64];
    for (int iter = 0; iter < 300; iter++) {
        int cols = 20 + (int)(uniform() * 120), rows = 6 + (int)(uniform() * 40);
        bool utf8 = uniform() < 0.5;
        td_canvas *c = make(cols, rows, utf8);
        td_canvas_series s[3];
        for (int k = 0; k < 3; k++) {
            int n = (int)(uniform() * 64);
            double scale = pow(10, uniform() * 40 - 20);
            for (int i = 0; i < n; i++) {
                x[k][i] = uniform() < 0.05 ? specials[(int)(uniform() * 8)] : (uniform() - 0.3) * scale;
                y[k][i] = uniform() < 0.05 ? specials[(int)(uniform() * 8)] : (uniform() - 0.6) * scale;
                if (uniform() < 0.1)
                    y[k][i] = 1.0; /* repeated values */
            }
            s[k] = (td_canvas_series){labels[(int)(uniform() * 5)], x[k], y[k], n,
                                      uniform() < 0.5 ? TD_MARK_LINE : TD_MARK_POINTS, (int)(uniform() * 8)};
        }
        double ends[4];
        for (int e = 0; e < 4; e++) {
            double u = uniform();
            ends[e] = u < 0.5 ? NAN : (u < 0.6 ? specials[(int)(uniform() * 8)] : uniform() * 2 - 0.5);
        }
        const char *title = labels[(int)(uniform() * 5)], *xl = labels[(int)(uniform() * 5)];
        td_canvas_axes ax = {title, xl, labels[(int)(uniform() * 5)], ends[0], ends[1], ends[2], ends[3],
                             uniform() < 0.7, 0};
        td_canvas_plot(c, &ax, s, 1 + (int)(uniform() * 3));
        for (int row = 0; row < rows; row++)
            for (int col = 0; col < cols; col++) {
                const unsigned char *g = (const unsigned char *)td_canvas_cell(c, col, row, NULL);
                size_t n = strlen((const char *)g);
                size_t want = g[0] < 0x80 ? 1 : (g[0] >= 0xF0 ? 4 : (g[0] >= 0xE0 ? 3 : 2));
                if (n != want || (!utf8 && g[0] >= 0x80) || g[0] < 0x20)
                    fail_msg("iteration %d: cell (%d, %d) is not one character", iter, col, row);
            }
        char *t = td_canvas_text(c);
        assert_non_null(t);
        int lines = 1;
        for (const char *p = t; *p; p++)
            lines += *p == '\n';
        assert_int_equal(lines, rows);
        free(t);
        double xlo, xhi, ylo, yhi;
        td_canvas_range(c, &xlo, &xhi, &ylo, &yhi);
        assert_true(isfinite(xlo) && isfinite(xhi) && xlo < xhi && isfinite(ylo) && isfinite(yhi) && ylo < yhi);
        area a = data_area(c);
        assert_true(a.c0 >= 1 && a.r0 >= 1 && a.nc >= 8 && a.nr >= 2 && a.c0 + a.nc < cols && a.r0 + a.nr < rows);
        td_canvas_free(c);
    }
}

/* ---- decimated copies ---- */

/* the invariant of min/max decimation: every column keeps its extremes, so
 * the series' own and the plot's automatic range are those of the original */
static void decimation_keeps_extremes(void **state)
{
    (void)state;
    enum { N = 200000, BINS = 137 };
    double *x = malloc(N * sizeof *x), *y = malloc(N * sizeof *y);
    double *ox = malloc(2 * BINS * sizeof *ox), *oy = malloc(2 * BINS * sizeof *oy);
    assert_true(x && y && ox && oy);
    double w = 0;
    for (int i = 0; i < N; i++) {
        x[i] = 3.0 + 0.01 * i;
        w += uniform() - 0.5;
        y[i] = w + (i == 77777 ? 40.0 : 0.0) + (i == 150001 ? -40.0 : 0.0); /* two lone spikes */
    }
    int m = td_decimate_minmax(x, y, N, BINS, ox, oy);
    assert_true(m > BINS && m <= 2 * BINS);
    double span = x[N - 1] - x[0];
    double lo[BINS], hi[BINS], dlo[BINS], dhi[BINS];
    for (int b = 0; b < BINS; b++)
        lo[b] = dlo[b] = INFINITY, hi[b] = dhi[b] = -INFINITY;
    for (int i = 0; i < N; i++) {
        int b = (int)((x[i] - x[0]) / span * BINS);
        b = b >= BINS ? BINS - 1 : b;
        lo[b] = fmin(lo[b], y[i]);
        hi[b] = fmax(hi[b], y[i]);
    }
    for (int i = 0; i < m; i++) {
        if (i > 0)
            assert_true(ox[i] >= ox[i - 1]); /* still in order: drawn as a line */
        int b = (int)((ox[i] - x[0]) / span * BINS);
        b = b >= BINS ? BINS - 1 : b;
        dlo[b] = fmin(dlo[b], oy[i]);
        dhi[b] = fmax(dhi[b], oy[i]);
    }
    for (int b = 0; b < BINS; b++) {
        assert_true(dlo[b] == lo[b]);
        assert_true(dhi[b] == hi[b]);
    }
    /* the same plot range as the whole series */
    td_canvas *c = make(80, 20, true);
    td_canvas_axes ax = {NULL, "t", "y", NAN, NAN, NAN, NAN, false, 0};
    td_canvas_series full = {NULL, x, y, N, TD_MARK_LINE, 1}, dec = {NULL, ox, oy, m, TD_MARK_LINE, 1};
    double r0[4], r1[4];
    td_canvas_plot(c, &ax, &full, 1);
    td_canvas_range(c, &r0[0], &r0[1], &r0[2], &r0[3]);
    td_canvas_plot(c, &ax, &dec, 1);
    td_canvas_range(c, &r1[0], &r1[1], &r1[2], &r1[3]);
    for (int k = 0; k < 4; k++)
        assert_true(r0[k] == r1[k]);
    /* short series are copied; no data gives none */
    assert_int_equal(td_decimate_minmax(x, y, 10, BINS, ox, oy), 10);
    assert_true(ox[9] == x[9] && oy[9] == y[9]);
    assert_int_equal(td_decimate_minmax(x, y, 0, BINS, ox, oy), 0);
    td_canvas_free(c);
    free(x), free(y), free(ox), free(oy);
}

/* stacked plots line up: a wider margin asked for moves the data area */
static void margin_lines_up(void **state)
{
    (void)state;
    td_canvas *c = make(60, 12, true);
    double x[2] = {0, 1}, y[2] = {0, 1};
    td_canvas_series s = {NULL, x, y, 2, TD_MARK_LINE, 1};
    td_canvas_axes ax = {NULL, "x", "y", NAN, NAN, NAN, NAN, false, 0};
    td_canvas_plot(c, &ax, &s, 1);
    int c0, r0, nc, nr;
    td_canvas_data_area(c, &c0, &r0, &nc, &nr);
    assert_true(c0 < 8); /* "0.5" and the like need a few columns */
    ax.min_margin = 9;
    td_canvas_plot(c, &ax, &s, 1);
    int c1;
    td_canvas_data_area(c, &c1, &r0, &nc, &nr);
    assert_int_equal(c1, 10);
    assert_frame(c);
    /* never past what leaves the data its least width */
    ax.min_margin = 1000;
    td_canvas_plot(c, &ax, &s, 1);
    td_canvas_data_area(c, &c1, &r0, &nc, &nr);
    assert_true(nc >= 8);
    td_canvas_free(c);
}

/* An orbit with the sharp turn of an impact, one sample in a period wide,
 * run round long enough (more than 65536 samples) that the lattice's
 * extents were once taken from every 8th sample: the turn fell outside
 * them, was kept in every period, and the copy grew past its cap. Its
 * repeats are dropped as any orbit's are. */
static void path_decimation_keeps_sharp_turns_once(void **state)
{
    (void)state;
    enum { TURN = 64, TURNS = 2000, N = TURN * TURNS + 1, CAP = 4 * TURN };
    double *x = malloc(N * sizeof *x), *y = malloc(N * sizeof *y);
    double *ox = malloc(CAP * sizeof *ox), *oy = malloc(CAP * sizeof *oy);
    assert_true(x && y && ox && oy);
    for (int i = 0; i < N; i++) {
        double a = 2 * M_PI * (i % TURN) / TURN;
        x[i] = cos(a) + (i % TURN == 3 ? 0.6 : 0.0); /* the turn: off every 8th sample */
        y[i] = sin(a);
    }
    int m = td_decimate_path(x, y, N, 640, TURN, ox, oy, CAP);
    assert_true(m > TURN / 2 && m <= CAP);
    double hi = -INFINITY;
    for (int i = 0; i < m; i++)
        if (!isnan(ox[i]))
            hi = fmax(hi, ox[i]);
    assert_true(hi == x[3]); /* and the turn is in it */
    free(x), free(y), free(ox), free(oy);
}

/* The dots two braille drawings of the same size differ in, and the dots
 * the first has (UTF-8 decoded: a cell is one code point in both). */
static int braille_dot_difference(const char *a, const char *b, int *lit)
{
    int diff = 0;
    *lit = 0;
    while (*a && *b) {
        unsigned ca = (unsigned char)*a, cb = (unsigned char)*b;
        int la = ca < 0x80 ? 1 : ca < 0xe0 ? 2 : ca < 0xf0 ? 3 : 4, lb = cb < 0x80 ? 1 : cb < 0xe0 ? 2 : cb < 0xf0 ? 3 : 4;
        /* U+2800..U+28FF is E2 A0..A3 xx: the low 8 bits are the dots */
        unsigned da = la == 3 && ca == 0xe2 && ((unsigned char)a[1] & 0xfc) == 0xa0
                          ? (((unsigned char)a[1] & 3u) << 6 | ((unsigned char)a[2] & 0x3fu))
                          : 0;
        unsigned db = lb == 3 && cb == 0xe2 && ((unsigned char)b[1] & 0xfc) == 0xa0
                          ? (((unsigned char)b[1] & 3u) << 6 | ((unsigned char)b[2] & 0x3fu))
                          : 0;
        diff += __builtin_popcount(da ^ db);
        *lit += __builtin_popcount(da);
        a += la;
        b += lb;
    }
    return diff;
}

/* The explorer keeps a long run's phase path decimated on a lattice finer
 * than any screen (4096 cells), and draws the phase plane of the whole run
 * from that: decimated again at the screen's lattice, it must draw what the
 * whole run draws, as closely as the screen's own decimation does. A
 * transient settling onto a kinked orbit (the turn of an impact), a path
 * that never repeats (two incommensurate frequencies), and an orbit growing
 * too slowly to leave its cells. */
static void path_of_a_path_draws_the_same(void **state)
{
    (void)state;
    enum { TURN = 64, TURNS = 3000, N = TURN * TURNS + 1, CAP = 400000, COLS = 78, ROWS = 22 };
    double *x = malloc(N * sizeof *x), *y = malloc(N * sizeof *y);
    double *fx = malloc(CAP * sizeof *fx), *fy = malloc(CAP * sizeof *fy);
    double *ox = malloc(CAP * sizeof *ox), *oy = malloc(CAP * sizeof *oy);
    double *dx = malloc(CAP * sizeof *dx), *dy = malloc(CAP * sizeof *dy);
    assert_true(x && y && fx && fy && ox && oy && dx && dy);
    td_canvas *c = make(COLS, ROWS, true);
    td_canvas_axes ax = {NULL, "x", "v", NAN, NAN, NAN, NAN, false, 0};
    for (int kind = 0; kind < 3; kind++) {
        for (int i = 0; i < N; i++) {
            double a = 2 * M_PI * i / TURN, settle = 1.0 + 0.5 * exp(-(double)i / (5.0 * TURN));
            if (kind == 2) { /* growing by less than a cell: its extremes are in the last turn, its cells drawn in the first */
                x[i] = (1.0 + 1e-9 * i) * cos(a);
                y[i] = (1.0 + 1e-9 * i) * sin(a);
            } else if (kind == 0) {
                x[i] = settle * (fabs(cos(0.5 * a)) - 0.5);
                y[i] = settle * sin(a) * (sin(a) > 0.8 ? 1.3 : 1.0);
            } else {
                x[i] = cos(a) + 0.3 * cos(a * M_SQRT2);
                y[i] = sin(a) + 0.3 * sin(a * M_SQRT2);
            }
        }
        int grid = 8 * COLS; /* the explorer's lattice for a plot this wide */
        int mf = td_decimate_path(x, y, N, 4096, kind == 1 ? 0 : TURN, fx, fy, CAP);
        assert_true(mf > 0);
        if (kind != 1)
            assert_true(mf < N / 20); /* a periodic orbit's path is short */
        /* the extremes are kept, so that autoscaled axes come out the same */
        double lo[2][2] = {{INFINITY, INFINITY}, {INFINITY, INFINITY}}, hi[2][2] = {{-INFINITY, -INFINITY}, {-INFINITY, -INFINITY}};
        for (int k = 0; k < 2; k++)
            for (int i = 0; i < (k ? mf : N); i++) {
                double u = k ? fx[i] : x[i], w = k ? fy[i] : y[i];
                if (isnan(u))
                    continue;
                lo[k][0] = fmin(lo[k][0], u), hi[k][0] = fmax(hi[k][0], u);
                lo[k][1] = fmin(lo[k][1], w), hi[k][1] = fmax(hi[k][1], w);
            }
        for (int q = 0; q < 2; q++) {
            assert_true(lo[1][q] == lo[0][q]);
            assert_true(hi[1][q] == hi[0][q]);
        }
        int mo = td_decimate_path(fx, fy, mf, grid, 0, ox, oy, CAP);
        int md = td_decimate_path(x, y, N, grid, 0, dx, dy, CAP);
        assert_true(mo > 0 && md > 0);
        td_canvas_series full = {NULL, x, y, N, TD_MARK_LINE, 1}, twice = {NULL, ox, oy, mo, TD_MARK_LINE, 1},
                         direct = {NULL, dx, dy, md, TD_MARK_LINE, 1};
        td_canvas_plot(c, &ax, &full, 1);
        char *a = td_canvas_text(c);
        td_canvas_plot(c, &ax, &twice, 1);
        char *b = td_canvas_text(c);
        td_canvas_plot(c, &ax, &direct, 1);
        char *d = td_canvas_text(c);
        assert_true(a && b && d);
        int lit, lit2;
        int off_twice = braille_dot_difference(a, b, &lit), off_direct = braille_dot_difference(a, d, &lit2);
        /* a few dots, where a line crosses a cell's edge */
        assert_true(lit > 200);
        assert_true(off_twice <= 2 + lit / 200);
        assert_true(off_twice <= off_direct + lit / 500);
        free(a), free(b), free(d);
    }
    td_canvas_free(c);
    free(x), free(y), free(fx), free(fy), free(ox), free(oy), free(dx), free(dy);
}

/* an orbit run round many times: its repeats dropped, it looks the same */
static void path_decimation_drops_repeats(void **state)
{
    (void)state;
    enum { TURN = 64, TURNS = 500, N = TURN * TURNS + 1 };
    double *x = malloc(N * sizeof *x), *y = malloc(N * sizeof *y);
    double *ox = malloc(3 * N * sizeof *ox), *oy = malloc(3 * N * sizeof *oy);
    assert_true(x && y && ox && oy);
    for (int i = 0; i < N; i++) {
        double a = 2 * M_PI * (i % TURN) / TURN;
        x[i] = 1.0 + 0.3 * cos(a) + 0.1 * cos(2 * a);
        y[i] = 0.4 * sin(a);
    }
    int m = td_decimate_path(x, y, N, 1024, 0, ox, oy, 3 * N);
    /* the turn's length as a hint: the same copy */
    double *hx = malloc(3 * N * sizeof *hx), *hy = malloc(3 * N * sizeof *hy);
    assert_true(hx && hy);
    assert_int_equal(td_decimate_path(x, y, N, 1024, TURN, hx, hy, 3 * N), m);
    for (int i = 0; i < m; i++)
        assert_true((hx[i] == ox[i] && hy[i] == oy[i]) || (isnan(hx[i]) && isnan(ox[i])));
    /* a wrong hint only costs time */
    assert_int_equal(td_decimate_path(x, y, N, 1024, TURN - 7, hx, hy, 3 * N), m);
    free(hx), free(hy);
    assert_true(m > TURN / 2 && m <= 3 * TURN);
    td_canvas *c = make(60, 20, true);
    td_canvas_axes ax = {NULL, "x", "v", NAN, NAN, NAN, NAN, false, 0};
    td_canvas_series full = {NULL, x, y, N, TD_MARK_LINE, 1}, dec = {NULL, ox, oy, m, TD_MARK_LINE, 1};
    td_canvas_plot(c, &ax, &full, 1);
    char *a = td_canvas_text(c);
    td_canvas_plot(c, &ax, &dec, 1);
    char *b = td_canvas_text(c);
    assert_non_null(a);
    assert_non_null(b);
    assert_string_equal(a, b);
    free(a), free(b);
    /* a NaN in the path still breaks the line: the two halves stay apart */
    double px[5] = {0, 1, NAN, 2, 3}, py[5] = {0, 1, NAN, 0, 1}, qx[15], qy[15];
    int k = td_decimate_path(px, py, 5, 64, 0, qx, qy, 15);
    assert_int_equal(k, 5);
    assert_true(isnan(qx[2]));
    /* a copy that would not fit is refused, not cut */
    assert_int_equal(td_decimate_path(x, y, N, 1024, 0, ox, oy, TURN / 4), -1);
    td_canvas_free(c);
    free(x), free(y), free(ox), free(oy);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(single_point_encoding), cmocka_unit_test(horizontal_and_vertical_lines),
        cmocka_unit_test(diagonal_without_gaps), cmocka_unit_test(clipping),
        cmocka_unit_test(nan_breaks_a_line),     cmocka_unit_test(axes_layout),
        cmocka_unit_test(title_truncated),       cmocka_unit_test(auto_ranges),
        cmocka_unit_test(legend_placement),      cmocka_unit_test(ascii_fallback),
        cmocka_unit_test(no_data),               cmocka_unit_test(bad_ranges),
        cmocka_unit_test(too_small_or_bad_canvas), cmocka_unit_test(last_series_colour_wins),
        cmocka_unit_test(text_dump),             cmocka_unit_test(speed),
        cmocka_unit_test(random_plots),          cmocka_unit_test(decimation_keeps_extremes),
        cmocka_unit_test(path_decimation_drops_repeats), cmocka_unit_test(path_of_a_path_draws_the_same),
        cmocka_unit_test(path_decimation_keeps_sharp_turns_once), cmocka_unit_test(margin_lines_up),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
