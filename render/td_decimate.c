/* Decimated copies of long series for the terminal plots (td_braille.h):
 * the min and max per column of a history, a path with its repeats
 * dropped. */
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "td_braille.h"

/* ---- decimated copies ---- */

/* the column of x in [x0, x0 + w] cut in bins */
static int minmax_bin(double x, double x0, double w, int bins)
{
    int bin = w > 0 ? (int)((x - x0) / w * bins) : 0;
    return bin < 0 ? 0 : (bin >= bins ? bins - 1 : bin);
}

int td_decimate_minmax(const double *x, const double *y, int n, int bins, double *ox, double *oy)
{
    if (!x || !y || n <= 0 || bins < 1)
        return 0;
    int m = 0;
    if (n <= 2 * bins) {
        for (int i = 0; i < n; i++)
            if (isfinite(x[i]) && isfinite(y[i])) {
                ox[m] = x[i];
                oy[m++] = y[i];
            }
        return m;
    }
    int a = 0, b = n - 1;
    while (a < n && !isfinite(x[a]))
        a++;
    while (b > a && !isfinite(x[b]))
        b--;
    if (a >= n)
        return 0;
    double x0 = x[a], w = x[b] - x[a];
    /* x does not decrease, so a column is a run of indices: its end found
     * by bisection, and only y is read in it (a few ms for millions) */
    int i = a;
    while (i <= b) {
        int bin = minmax_bin(x[i], x0, w, bins);
        int lo_i = i, hi_i = b + 1;
        while (hi_i - lo_i > 1) {
            int mid = lo_i + (hi_i - lo_i) / 2;
            if (minmax_bin(x[mid], x0, w, bins) <= bin)
                lo_i = mid;
            else
                hi_i = mid;
        }
        /* the extremes kept in registers (a NaN or an infinity fails both
         * tests: left out) */
        int end = hi_i, lo = -1, hi = -1;
        double lov = INFINITY, hiv = -INFINITY;
        for (int k = i; k < end; k++) {
            double v = y[k];
            if (v < lov && v > -INFINITY) {
                lov = v;
                lo = k;
            }
            if (v > hiv && v < INFINITY) {
                hiv = v;
                hi = k;
            }
        }
        if (lo >= 0) {
            /* the column's extremes in the order they came */
            int first = lo < hi ? lo : hi, second = lo < hi ? hi : lo;
            ox[m] = x[first];
            oy[m++] = y[first];
            if (second != first) {
                ox[m] = x[second];
                oy[m++] = y[second];
            }
        }
        i = end;
    }
    return m;
}

/* a lattice cell index of v, scale cells per unit from lo, 0..grid-1 */
static int lattice(double v, double lo, double scale, int grid)
{
    int k = (int)((v - lo) * scale);
    return k < 0 ? 0 : (k >= grid ? grid - 1 : k);
}

static uint64_t mix64(uint64_t k)
{
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    return k;
}

/* the set of pieces, twice as large (the old one freed); NULL: out of memory */
static uint64_t *grow_set(uint64_t *set, size_t slots)
{
    size_t n = slots * 2;
    uint64_t *b = calloc(n, sizeof *b);
    if (!b)
        return NULL;
    for (size_t i = 0; i < slots; i++)
        if (set[i]) {
            size_t slot = (size_t)mix64(set[i]) & (n - 1);
            while (b[slot])
                slot = (slot + 1) & (n - 1);
            b[slot] = set[i];
        }
    free(set);
    return b;
}

int td_decimate_path(const double *x, const double *y, int n, int grid, int period, double *ox, double *oy, int cap)
{
    if (!x || !y || n <= 0)
        return 0;
    if (grid < 2)
        grid = 2;
    if (grid > 1 << 15)
        grid = 1 << 15;
    double xl = INFINITY, xh = -INFINITY, yl = INFINITY, yh = -INFINITY;
    /* the lattice's extents from every point: a point outside them would be
     * kept as it is, never dropped as a repeat, and extents from every 8th
     * point (a third faster) miss the sharp turn of an impact by more than
     * any margin: a periodic orbit's window then kept its turns in every
     * period and came out over the cap (drawn whole: 200 ms). Comparisons,
     * not fmin/fmax: those are calls here. */
    for (int i = 0; i < n; i++) {
        double a = x[i], b = y[i];
        if (!(isfinite(a) && isfinite(b)))
            continue;
        xl = a < xl ? a : xl;
        xh = a > xh ? a : xh;
        yl = b < yl ? b : yl;
        yh = b > yh ? b : yh;
    }
    if (!(xl <= xh))
        return 0;
    double sx = xh > xl ? grid / (xh - xl) : 0.0, sy = yh > yl ? grid / (yh - yl) : 0.0;
    /* the pieces already drawn, by their two cells: open addressing; when
     * it is full, the rest is kept as it is (drawn, only slower) */
    /* small at first, so that a repeating path's few pieces stay in the
     * cache; doubled when half full, up to 4 Mi slots */
    size_t slots = 4096;
    uint64_t *set = calloc(slots, sizeof *set);
    if (!set)
        return -1;
    /* the piece at each of the last `period` samples that is in the set (0:
     * none): a piece equal to the one a period before is in the set, found
     * without hashing (most of a periodic orbit) */
    uint64_t *ring = period > 0 ? calloc((size_t)period, sizeof *ring) : NULL;
    if (period > 0 && !ring) {
        free(set);
        return -1;
    }
    size_t used = 0;
    int m = 0;
    /* the samples at the extremes of x and y, and whether each was kept: a
     * plot's autoscaled axes must come out as they do from the whole path */
    int ext[4] = {-1, -1, -1, -1};
    double extv[4] = {INFINITY, -INFINITY, INFINITY, -INFINITY};
    bool ext_kept[4] = {false, false, false, false};
    bool have_last = false, broken = false;
    int64_t last_cell = -1;
    double lx = 0, ly = 0;
    for (int i = 0; i < n; i++) {
        if (!(isfinite(x[i]) && isfinite(y[i]))) {
            have_last = false;
            continue;
        }
        int is_ext = 0; /* bits: this sample is the extreme so far of 0 x lo, 1 x hi, 2 y lo, 3 y hi */
        if (x[i] < extv[0] || x[i] > extv[1] || y[i] < extv[2] || y[i] > extv[3]) {
            double v[4] = {x[i], x[i], y[i], y[i]};
            for (int e = 0; e < 4; e++)
                if (e % 2 ? v[e] > extv[e] : v[e] < extv[e]) {
                    extv[e] = v[e];
                    ext[e] = i;
                    ext_kept[e] = false;
                    is_ext |= 1 << e;
                }
        }
        /* -1: outside the lattice */
        bool inside = x[i] >= xl && x[i] <= xh && y[i] >= yl && y[i] <= yh;
        int64_t cell = inside ? (int64_t)lattice(x[i], xl, sx, grid) * grid + lattice(y[i], yl, sy, grid) : -1;
        if (have_last && cell >= 0 && cell == last_cell)
            continue; /* nothing new: the same cell as the point before */
        bool keep = true;
        if (have_last && cell >= 0 && last_cell >= 0) {
            /* +1: key 0 marks an empty slot */
            uint64_t key = ((uint64_t)last_cell << 31 | (uint64_t)cell) + 1;
            uint64_t *same = ring ? &ring[i % period] : NULL;
            if (same && *same == key) {
                keep = false;
                goto decided;
            }
            if (same)
                *same = 0;
            size_t slot = (size_t)mix64(key) & (slots - 1);
            while (set[slot] && set[slot] != key)
                slot = (slot + 1) & (slots - 1);
            if (set[slot] == key) {
                keep = false;
                if (same)
                    *same = key;
            } else if (used < slots / 2) {
                set[slot] = key;
                if (same)
                    *same = key;
                if (++used == slots / 2 && slots < ((size_t)1 << 22)) {
                    uint64_t *bigger = grow_set(set, slots);
                    if (bigger) {
                        set = bigger;
                        slots *= 2;
                    }
                }
            }
        }
    decided:
        if (keep && m + 3 > cap) {
            free(set);
            free(ring);
            return -1;
        }
        if (keep) {
            if (!have_last) {
                if (m > 0 && !isnan(ox[m - 1])) { /* the original breaks here too */
                    ox[m] = oy[m] = NAN;
                    m++;
                }
            } else if (broken) {
                /* the line starts again at the piece's first point */
                ox[m] = oy[m] = NAN;
                m++;
                ox[m] = lx;
                oy[m++] = ly;
            }
            ox[m] = x[i];
            oy[m++] = y[i];
            broken = false;
            for (int e = 0; e < 4; e++)
                if (is_ext >> e & 1)
                    ext_kept[e] = true;
        } else {
            broken = true;
        }
        last_cell = cell;
        lx = x[i];
        ly = y[i];
        have_last = true;
    }
    /* an extreme that was dropped (its cell drawn already) as a point of its
     * own at the end */
    for (int e = 0; e < 4; e++) {
        bool dup = false;
        for (int f = 0; f < e; f++)
            dup |= ext[f] == ext[e];
        if (ext[e] < 0 || ext_kept[e] || dup)
            continue;
        if (m + 2 > cap) {
            free(set);
            free(ring);
            return -1;
        }
        if (m > 0 && !isnan(ox[m - 1])) {
            ox[m] = oy[m] = NAN;
            m++;
        }
        ox[m] = x[ext[e]];
        oy[m++] = y[ext[e]];
    }
    free(set);
    free(ring);
    return m;
}
