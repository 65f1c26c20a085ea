/* The EHL grid and the elastic deformation on it (docs/model.md, section
 * 5): the nodes (uniform, or with a stretched inlet for the flooded
 * domain), the finite-volume coefficients of the Reynolds equation on
 * them, and the deformation of piecewise-constant pressure by the exact
 * kernel: FFT convolution over the uniform part, direct sums for the
 * couplings of a stretched inlet. */
#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "td_ehl_internal.h"
/* after fftw3.h: the BLAS's header brings complex.h, which would change fftw_complex */
#include <cblas.h>

/* ---- the grid ----
 * Uniform (the paper's): nodes x_in + i h. With a stretched inlet: the
 * same uniform nodes over [x_in, x_out] (the lattice, where the pressure
 * varies on the scale of the Hertz zone) and before them far_cells cells
 * growing by a constant ratio r, the first r h long, to x_far: the long,
 * slowly varying inlet that floods a light load then costs a few dozen
 * nodes instead of thousands, and the ratio of neighbouring spacings is r
 * everywhere (no jump that would cost the finite volumes an order). */

/* r + r^2 + ... + r^m */
static double geometric_sum(double r, int m)
{
    double sum = 0.0, t = 1.0;
    for (int q = 0; q < m; q++) {
        t *= r;
        sum += t;
    }
    return sum;
}

/* The ratio r > 1 with h (r + r^2 + ... + r^m) = length (> m h). */
static double growth_ratio(double h, int m, double length)
{
    const double target = length / h;
    double lo = 1.0, hi = 2.0;
    while (geometric_sum(hi, m) < target)
        hi *= 2.0;
    for (int k = 0; k < 200 && hi - lo > 1e-15 * hi; k++) {
        double mid = 0.5 * (lo + hi);
        if (geometric_sum(mid, m) < target)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

/* The nodes. A coarse grid (the nested starts) takes every other node of
 * the finer lattice and all of its stretched inlet: halving those few
 * cells too would leave the coarsest grids two or four cells for tens of
 * half-widths, on which Newton finds no useful start. */
void ehl_build_grid(td_ehl *s, const double *finer)
{
    const int n = s->n, u0 = s->u0;
    for (int k = 0; u0 + k < n; k++)
        s->X[u0 + k] = s->o.x_in + k * s->h;
    if (u0 == 0)
        return;
    if (finer) {
        memcpy(s->X, finer, (size_t)u0 * sizeof *s->X);
        return;
    }
    const double r = growth_ratio(s->h, u0, s->o.x_in - s->o.x_far);
    double w = s->h;
    for (int q = 1; q <= u0; q++) {
        w *= r;
        s->X[u0 - q] = s->X[u0 - q + 1] - w;
    }
    s->X[0] = s->o.x_far; /* not a rounding away */
}

/* The flooded grid's lattice starts at -3 half-widths (at Table 1's E,
 * 17 % of the peak pressure and 16 % of the load lie upstream of it) and
 * its stretched cells grow by at most 10 %: h_c, h_min and p_max within
 * 0.02 % of a uniform grid over the same domain at A, P and E (test_ehl).
 * Starting at -4 with 15 % growth is as close for 16 % more nodes; at
 * -2.5 or with 15 % growth the error doubles. */
#define FLOODED_START (-3.0)
#define FLOODED_GROWTH 1.10

void td_ehl_opts_flooded(td_ehl_opts *o, double moes_m)
{
    const double h = (o->x_out - o->x_in) / (o->nodes - 1);
    const double m = moes_m > 0.0 && isfinite(moes_m) ? fmin(moes_m, 1.0) : 1.0;
    const double x_in = FLOODED_START, x_out = fmax(2.0, 1.2 + 0.7 / m);
    int cells = (int)ceil((x_out - x_in) / h - 1e-9);
    cells = (cells + 15) / 16 * 16;
    o->x_in = x_in;
    o->x_out = x_in + cells * h;
    o->nodes = cells + 1;
    o->x_far = -40.0 / m;
    int far = 16;
    while (far < 4096 && growth_ratio(h, far, o->x_in - o->x_far) > FLOODED_GROWTH)
        far += 2;
    o->far_cells = far;
}

/* X_i+1 - X_i: the lattice's h exactly, so that the uniform part's
 * coefficients are the uniform grid's to the last bit */
static double spacing(const td_ehl *s, int i)
{
    return i >= s->u0 ? s->h : s->X[i + 1] - s->X[i];
}

/* The finite-volume coefficients of td_ehl_internal.h. On a uniform
 * spacing every one is the uniform grid's number exactly (h/h = 1,
 * h (h + h)/2 = h^2, (1 + 1/2)/h = 1.5/h ...): the paper's grid gives the
 * same solutions bit for bit as before the stretched inlet existed.
 * The wedge term: the flux rho* H through the face between i and i+1 by
 * linear upwind extrapolation, w_i + (w_i - w_i-1) (he/2)/hw, and the
 * difference of the two face fluxes over V_i (the second-order upwind
 * 1.5, -2, 0.5 of a uniform spacing); first order at the first interior
 * node, as before. */
void ehl_grid_coefficients(td_ehl *s)
{
    const int n = s->n;
    const double h = s->h;
    for (int i = 0; i < n; i++) {
        const double hw = i > 0 ? spacing(s, i - 1) : 0.0, he = i < n - 1 ? spacing(s, i) : 0.0;
        s->gd[i] = hw + he;
        if (i == 0 || i == n - 1) {
            s->rw[i] = s->re[i] = s->pq[i] = s->lw[i] = s->wc0[i] = s->wc1[i] = s->wc2[i] = 0.0;
            continue;
        }
        const double V = 0.5 * (hw + he);
        s->rw[i] = h / hw;
        s->re[i] = h / he;
        s->pq[i] = h * V;
        s->lw[i] = V / h;
        if (i >= 2) {
            const double a = he / (2.0 * hw), b = hw / (2.0 * spacing(s, i - 2));
            s->wc0[i] = (1.0 + a) / V;
            s->wc1[i] = -(a + 1.0 + b) / V;
            s->wc2[i] = b / V;
        } else {
            s->wc0[i] = 1.0 / V;
            s->wc1[i] = -1.0 / V;
            s->wc2[i] = 0.0;
            s->v1 = V;
        }
    }
}


/* ---- deformation ---- */

/* Deformation at X_i of unit pressure on the cell [X_j - h/2, X_j + h/2]:
 * int ln|X_i - X'| dX' = h [(k+1/2)(ln|k+1/2| - 1) - (k-1/2)(ln|k-1/2| - 1) + ln h], k = i - j. */
double ehl_uniform_kernel(int k, double h)
{
    double a = k + 0.5, b = k - 0.5;
    return h * (a * (log(fabs(a)) - 1.0) - b * (log(fabs(b)) - 1.0) + log(h));
}

/* F(u) = u (ln|u| - 1), the antiderivative of ln|u| with F(0) = 0 */
static double antiderivative(double u)
{
    return u == 0.0 ? 0.0 : u * (log(fabs(u)) - 1.0);
}

/* int_a^b ln|x - t| dt = F(x - a) - F(x - b), the same kernel for a cell
 * of any width. Far from the cell (width w, its middle at distance d,
 * w < |d|/10) the two F nearly cancel; there the series
 * w [ln|d| - sum_k 2 (w/2d)^k / (k (k + 1))] over even k (to k = 8; the
 * next term is below 1e-15 w) keeps the digits. */
static double cell_integral(double x, double a, double b)
{
    const double w = b - a, d = x - 0.5 * (a + b);
    if (w < 0.1 * fabs(d)) {
        const double q = (w / d) * (w / d);
        return w * (log(fabs(d)) - q * (1.0 / 24.0 + q * (1.0 / 320.0 + q * (1.0 / 2688.0 + q / 18432.0))));
    }
    return antiderivative(x - a) - antiderivative(x - b);
}

/* The cell of node j (1 <= j <= n-2): from the midpoint with j-1 to that with j+1. */
static void cell_of(const td_ehl *s, int j, double *a, double *b)
{
    *a = s->X[j] - 0.5 * spacing(s, j - 1);
    *b = s->X[j] + 0.5 * spacing(s, j);
}

/* The couplings of a stretched inlet that the lattice's FFT does not
 * cover (dcol by columns, drow by rows: both products then run over long
 * contiguous vectors, which the BLAS does several times faster than over
 * columns of a few dozen): every node with the cells of nodes 1..u0 (node u0's cell reaches
 * half a stretched spacing into the inlet), the stretched nodes with the
 * lattice cells. Node 0 and n-1 hold P = 0 (the boundary condition). */
void ehl_direct_couplings(td_ehl *s)
{
    const int n = s->n, u0 = s->u0;
    for (int j = 1; j <= u0; j++) {
        double a, b;
        cell_of(s, j, &a, &b);
        double *col = s->dcol + (size_t)(j - 1) * (size_t)n;
        for (int i = 0; i < n; i++)
            col[i] = cell_integral(s->X[i], a, b);
    }
    const size_t lattice = (size_t)(n - 2 - u0);
    for (int j = u0 + 1; j <= n - 2; j++) {
        double a, b;
        cell_of(s, j, &a, &b);
        for (int i = 0; i < u0; i++)
            s->drow[(size_t)i * lattice + (size_t)(j - u0 - 1)] = cell_integral(s->X[i], a, b);
    }
}

/* out_i = -(1/pi) sum_j K_ij v_j (the deformation part of H): by FFT over
 * the lattice (K_ij = K_|i-j|), and with a stretched inlet the direct sums
 * of the couplings with its cells (dense products: u0 columns of n and
 * n - u0 columns of u0, a few dozen cells against the whole grid) */
void ehl_deform(td_ehl *s, const double *v, double *out)
{
    const int n = s->n, u0 = s->u0, nl = n - u0;
    memcpy(s->fin, v + u0, (size_t)nl * sizeof *s->fin);
    if (u0 > 0)
        s->fin[0] = 0.0; /* node u0's cell is not a lattice cell: in dcol */
    memset(s->fin + nl, 0, (size_t)(s->m - nl) * sizeof *s->fin);
    fftw_execute_dft_r2c(s->fwd, s->fin, s->fout);
    for (int k = 0; k <= s->m / 2; k++) {
        double re = s->fout[k][0] * s->khat[k][0] - s->fout[k][1] * s->khat[k][1];
        double im = s->fout[k][0] * s->khat[k][1] + s->fout[k][1] * s->khat[k][0];
        s->fout[k][0] = re;
        s->fout[k][1] = im;
    }
    fftw_execute_dft_c2r(s->bwd, s->fout, s->fin);
    const double scale = -s->kdef / (M_PI * s->m);
    for (int i = 0; i < nl; i++)
        out[u0 + i] = s->fin[i] * scale;
    if (u0 == 0)
        return;
    for (int i = 0; i < u0; i++)
        out[i] = 0.0;
    const double direct = -s->kdef / M_PI;
    cblas_dgemv(CblasColMajor, CblasNoTrans, n, u0, direct, s->dcol, n, v + 1, 1, 1.0, out, 1);
    cblas_dgemv(CblasColMajor, CblasTrans, n - 2 - u0, u0, direct, s->drow, n - 2 - u0, v + u0 + 1, 1, 1.0, out, 1);
}

/* H = H0 + X^2/2 - (1/pi) sum_j K_|i-j| P_j */
void ehl_film(td_ehl *s, const double *P, double H0, double *H)
{
    if (s->cs.rigid) {
        for (int i = 0; i < s->n; i++)
            H[i] = H0 + 0.5 * s->X[i] * s->X[i];
        return;
    }
    ehl_deform(s, P, H);
    for (int i = 0; i < s->n; i++)
        H[i] += H0 + 0.5 * s->X[i] * s->X[i];
}
