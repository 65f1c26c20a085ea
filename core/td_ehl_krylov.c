/* The linear solves of the EHL Newton steps and load tangents: GMRES on
 * the exact Jacobian product (td_ehl_newton.c), right-preconditioned by the
 * Jacobian with the deformation truncated to a band, factorised by LAPACK
 * and bordered by the H0 column and the load row. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "td_ehl_internal.h"

/* ---- preconditioner: the Jacobian with the deformation truncated to a
 * band, LU-factorised (LAPACK), bordered by the H0 column and load row. */

#define AB(r, c) s->band[(size_t)(s->kl + s->ku + (r) - (c)) + (size_t)(c) * (size_t)s->ldab]

static void band_add(td_ehl *s, int row, int col, double v)
{
    if (col < 0 || col >= s->nu - 1)
        return;
    if (col - row > s->ku || row - col > s->kl)
        return;
    AB(row, col) += v;
}

/* Row `row` gets d(term)/dP_k for a term depending on node j through
 * P_j (coefficient cp), H_j (ch: deformation within the band and H0) and
 * the pressure gradient at j (cg per unit of P_b - P_a). */
static void band_node(td_ehl *s, int row, int j, double cp, double ch, double cg, double *h0col)
{
    band_add(s, row, j - 1, cp);
    int a, b;
    ehl_stencil(s, j, &a, &b);
    if (cg != 0.0) {
        band_add(s, row, b - 1, cg);
        band_add(s, row, a - 1, -cg);
    }
    *h0col += ch;
    if (s->cs.rigid || ch == 0.0)
        return;
    /* columns k - 1 for nodes k = j - band .. j + band, inside the band of row */
    int lo = j - s->couplings, hi = j + s->couplings;
    if (lo < 1)
        lo = 1;
    if (hi > s->n - 2)
        hi = s->n - 2;
    if (lo - 1 < row - s->kl)
        lo = row - s->kl + 1;
    if (hi - 1 > row + s->ku)
        hi = row + s->ku + 1;
    const double scale = -ch * s->kdef / M_PI;
    if (j >= s->u0 && lo > s->u0) /* all on the lattice: the Toeplitz kernel */
        for (int k = lo; k <= hi; k++)
            AB(row, k - 1) += scale * s->K[abs(j - k)];
    else
        for (int k = lo; k <= hi; k++)
            AB(row, k - 1) += scale * ehl_kernel(s, j, k);
}

/* b = A^-1 b with the LU factors of dgbtrf (what dgbtrs does, in two
 * loops over contiguous columns: the BLAS calls of dgbtrs cost more than
 * their arithmetic on bands this narrow). L: the row interchanges and the
 * multipliers below the diagonal (rows kl+ku+1 ...); U: kl+ku superdiagonals. */
static void band_solve(const td_ehl *s, double *restrict b)
{
    const int n = s->nu - 1, kl = s->kl, kd = s->kl + s->ku, ubw = s->u_bandwidth;
    const size_t ld = (size_t)s->ldab;
    const double *restrict band = s->band;
    for (int j = 0; j < n - 1; j++) {
        const int l = s->ipiv[j] - 1;
        const double bj = b[l];
        if (l != j) {
            b[l] = b[j];
            b[j] = bj;
        }
        const int lm = kl < n - 1 - j ? kl : n - 1 - j;
        const double *restrict m = band + (size_t)j * ld + kd + 1;
        double *restrict bt = b + j + 1;
        for (int k = 0; k < lm; k++)
            bt[k] -= bj * m[k];
    }
    for (int j = n - 1; j >= 0; j--) {
        const double *restrict col = band + (size_t)j * ld;
        const double bj = b[j] / col[kd];
        b[j] = bj;
        const int top = j - ubw > 0 ? j - ubw : 0;
        const double *restrict u = col + kd - j; /* u[i] = U(i, j) */
        for (int i = top; i < j; i++)
            b[i] -= bj * u[i];
    }
}

td_status ehl_build_preconditioner(td_ehl *s, td_error *err)
{
    const int n = s->n, ni = s->nu - 1;
    s->kl = s->couplings + 3;
    s->ku = s->couplings + 2;
    s->ldab = 2 * s->kl + s->ku + 1;
    memset(s->band, 0, (size_t)s->ldab * (size_t)ni * sizeof *s->band);
    for (int i = 1; i < n - 1; i++) {
        int row = i - 1;
        double d = -s->diag[i]; /* Phi_i = -L_i / diag_i */
        if (s->active[i]) {
            band_add(s, row, row, 1.0);
            s->hcol[row] = 0.0;
            continue;
        }
        double ew = s->ef[i - 1], ee = s->ef[i];
        /* Poiseuille, direct */
        const double rw = s->rw[i], re = s->re[i], pq = s->pq[i];
        band_add(s, row, row - 1, ew * rw / pq / d);
        band_add(s, row, row, -(ew * rw + ee * re) / pq / d);
        band_add(s, row, row + 1, ee * re / pq / d);
        /* Poiseuille through eps_j (j = i-1, i, i+1): dL/deps_j = coef */
        double coef[3] = {s->efl[i - 1] * (s->P[i - 1] - s->P[i]) * rw / pq,
                          s->efr[i - 1] * (s->P[i - 1] - s->P[i]) * rw / pq +
                              s->efl[i] * (s->P[i + 1] - s->P[i]) * re / pq,
                          s->efr[i] * (s->P[i + 1] - s->P[i]) * re / pq};
        double h0col = 0.0;
        for (int q = 0; q < 3; q++) {
            int j = i - 1 + q;
            double hh = ehl_positive_film(s->H[j]), e = s->eps[j], ef = e / s->epsfac[j];
            double cp = e * (s->drho[j] / s->rho[j] - s->dleta[j]) + ef * s->fe_p[j];
            double ch = e * 3.0 / hh + ef * s->fe_h[j];
            band_node(s, row, j, coef[q] * cp / d, coef[q] * ch / d, coef[q] * ef * s->fe_g[j] / d, &h0col);
        }
        /* wedge -c_q w_j (w = rho f_w H) and squeeze -beta rho_i H_i */
        double c[3];
        ehl_upwind(s, i, c);
        for (int q = 0; q < 3; q++) {
            int j = i - q;
            if (c[q] == 0.0)
                continue;
            double rj = s->rho[j], hj = s->H[j];
            double cp = -c[q] * (s->wfac[j] * s->drho[j] * hj + rj * hj * s->fw_p[j]);
            double ch = -c[q] * (s->wfac[j] * rj + rj * hj * s->fw_h[j]);
            double cg = -c[q] * rj * hj * s->fw_g[j];
            if (q == 0) {
                cp -= s->beta * s->drho[j] * hj;
                ch -= s->beta * rj;
            }
            band_node(s, row, j, cp / d, ch / d, cg / d, &h0col);
        }
        s->hcol[row] = h0col;
    }
    s->prec_beta = s->beta;
    lapack_int info = LAPACKE_dgbtrf_work(LAPACK_COL_MAJOR, ni, ni, s->kl, s->ku, s->band, s->ldab, s->ipiv);
    if (info < 0)
        return td_fail(err, TD_ERR_SOLVER, "EHL: LAPACK dgbtrf argument %d invalid", (int)-info);
    if (info > 0)
        return td_fail(err, TD_ERR_NOCONV, "EHL: the preconditioner is singular at row %d", (int)info);
    /* U has room for kl + ku superdiagonals (the fill-in of the row
     * interchanges); how many hold anything is known now, and the solves
     * need not run over the zeros (here about half the room) */
    const int kd = s->kl + s->ku;
    int ubw = 0;
    for (int j = 0; j < ni; j++) {
        const double *col = s->band + (size_t)j * (size_t)s->ldab;
        for (int m = kd < j ? kd : j; m > ubw; m--)
            if (col[kd - m] != 0.0) {
                ubw = m;
                break;
            }
    }
    s->u_bandwidth = ubw;
    /* bordering: z2 = M^-1 hcol once per factorisation */
    memcpy(s->z2, s->hcol, (size_t)ni * sizeof *s->z2);
    band_solve(s, s->z2);
    return TD_OK;
}

/* x = M^-1 r for the bordered preconditioner:
 * [A b; c' 0][x; y] = [r; g], c = load row. */
static void precondition(td_ehl *s, const double *r, double *x)
{
    const int ni = s->nu - 1;
    memcpy(x, r, (size_t)ni * sizeof *x);
    band_solve(s, x);
    double cw = s->h / (s->X[s->n - 1] - s->X[0]);
    double c1 = 0.0, c2 = 0.0;
    for (int k = 0; k < ni; k++) {
        c1 += cw * s->lw[k + 1] * x[k];
        c2 += cw * s->lw[k + 1] * s->z2[k];
    }
    double y = fabs(c2) > 1e-300 ? (c1 - r[ni]) / c2 : 0.0;
    for (int k = 0; k < ni; k++)
        x[k] -= y * s->z2[k];
    x[ni] = y;
}

/* Right-preconditioned restarted GMRES for J dx = -F; relative tolerance rtol. */
int ehl_gmres(td_ehl *s, const double *F, double *dx, double rtol, bool guess)
{
    const int N = s->nu;
    double *V = s->V, *Z = s->Z, *Hs = s->hess, *cs = s->rot_c, *sn = s->rot_s, *g = s->g;
    double beta0 = 0.0;
    for (int k = 0; k < N; k++) {
        if (!guess)
            dx[k] = 0.0;
        beta0 += F[k] * F[k];
    }
    beta0 = sqrt(beta0);
    if (beta0 == 0.0)
        return 0;
    int total = 0;
    double *w = s->F + N; /* scratch after F */
    if (guess) {
        /* a guess worse than none is dropped */
        ehl_jacobian_times(s, dx, w);
        double r = 0.0;
        for (int k = 0; k < N; k++)
            r += (F[k] + w[k]) * (F[k] + w[k]);
        if (!(sqrt(r) < beta0))
            memset(dx, 0, (size_t)N * sizeof *dx);
    }
    while (total < MAX_KRYLOV) {
        /* r = -F - J dx */
        ehl_jacobian_times(s, dx, w);
        double beta = 0.0;
        for (int k = 0; k < N; k++) {
            V[k] = -F[k] - w[k];
            beta += V[k] * V[k];
        }
        beta = sqrt(beta);
        if (beta <= rtol * beta0)
            return total;
        for (int k = 0; k < N; k++)
            V[k] /= beta;
        memset(g, 0, (KRYLOV + 1) * sizeof *g);
        g[0] = beta;
        int j;
        for (j = 0; j < KRYLOV && total < MAX_KRYLOV; j++, total++) {
            precondition(s, V + (size_t)j * N, Z + (size_t)j * N);
            ehl_jacobian_times(s, Z + (size_t)j * N, V + (size_t)(j + 1) * N);
            double *vn = V + (size_t)(j + 1) * N;
            for (int i = 0; i <= j; i++) { /* modified Gram-Schmidt */
                double dot = 0.0;
                const double *vi = V + (size_t)i * N;
                for (int k = 0; k < N; k++)
                    dot += vn[k] * vi[k];
                Hs[i + j * (KRYLOV + 1)] = dot;
                for (int k = 0; k < N; k++)
                    vn[k] -= dot * vi[k];
            }
            double nrm = 0.0;
            for (int k = 0; k < N; k++)
                nrm += vn[k] * vn[k];
            nrm = sqrt(nrm);
            Hs[j + 1 + j * (KRYLOV + 1)] = nrm;
            if (nrm > 0.0)
                for (int k = 0; k < N; k++)
                    vn[k] /= nrm;
            for (int i = 0; i < j; i++) { /* apply previous rotations */
                double a = Hs[i + j * (KRYLOV + 1)], b = Hs[i + 1 + j * (KRYLOV + 1)];
                Hs[i + j * (KRYLOV + 1)] = cs[i] * a + sn[i] * b;
                Hs[i + 1 + j * (KRYLOV + 1)] = -sn[i] * a + cs[i] * b;
            }
            double a = Hs[j + j * (KRYLOV + 1)], b = Hs[j + 1 + j * (KRYLOV + 1)];
            double r = hypot(a, b);
            cs[j] = r > 0.0 ? a / r : 1.0;
            sn[j] = r > 0.0 ? b / r : 0.0;
            Hs[j + j * (KRYLOV + 1)] = r;
            Hs[j + 1 + j * (KRYLOV + 1)] = 0.0;
            g[j + 1] = -sn[j] * g[j];
            g[j] = cs[j] * g[j];
            if (fabs(g[j + 1]) <= rtol * beta0) {
                j++;
                total++;
                break;
            }
        }
        /* solve the triangular system, update dx += Z y */
        double y[KRYLOV];
        for (int i = j - 1; i >= 0; i--) {
            double sum = g[i];
            for (int k = i + 1; k < j; k++)
                sum -= Hs[i + k * (KRYLOV + 1)] * y[k];
            y[i] = Hs[i + i * (KRYLOV + 1)] != 0.0 ? sum / Hs[i + i * (KRYLOV + 1)] : 0.0;
        }
        for (int i = 0; i < j; i++)
            for (int k = 0; k < N; k++)
                /* cppcheck-suppress uninitvar ; y[0 .. j-1] were set by the back substitution */
                dx[k] += y[i] * Z[(size_t)i * N + k];
        if (fabs(g[j]) <= rtol * beta0)
            return total;
    }
    return total;
}
