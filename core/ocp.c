/*
 * ocp.c: direct collocation of an implicit DAE f(x, xdot, u) = 0 into a sparse NLP (ocp.h has
 * the formulas: schemes, quadrature, objective terms; Heinrich et al. 2020, section 2.3, eqs.
 * 2-5 and 10; van den Bogert et al. 2011 for the implicit form).
 *
 * Jacobian assembly. Constraint block i (rows (i-1) nf .. i nf - 1) depends only on nodes i-1 and
 * i, which are contiguous in z = [x_0, u_0, x_1, u_1, ...]; so block i has the same local pattern
 * for every i, over local columns c in [0, 2 nv) (c < nv: node i-1, else node i), at global column
 * (i-1) nv + c. With c_x = 1 (Euler) or 1/2 (midpoint) the chain rule through the collocation
 * point gives
 *   df/dx_i     = c_x Jx + Jxdot / h_i      df/dx_{i-1} = (1 - c_x) Jx - Jxdot / h_i
 *   df/du_i     = c_x Ju                    df/du_{i-1} = (1 - c_x) Ju
 * The local pattern (union of the contributing DAE patterns, each entry once, column-sorted) and
 * a map from every DAE Jacobian entry to its one or two local positions are built once at create;
 * an evaluation is then one DAE call per interval and a scatter-add, with no allocation.
 * Node 0's envelope rows (lo_ocp_set_initial_rows; ocp.h, "Node 0") are one more block built
 * the same way: the points (x_0, xdot_lo, u_0) and (x_0, xdot_hi, u_0) have a constant xdot, so
 * the builder (build_block) with c_x = 0, no xdot columns and only the declared rows gives
 * df/dx_0 = Jx, df/du_0 = Ju and nothing on node 1 (no 1/h); both points share that pattern,
 * rows (n - 1) nf + k (the lower point) and (n - 1) nf + n0 + k (the upper one), after every
 * interval's. Their bounds, [0, inf) and (-inf, 0], are the only constraint bounds that are
 * not 0 (lo_ocp_con_lower/upper).
 *
 * Objective gradients go the same way: each integrand is differentiated w.r.t. the collocation
 * point (x_c, xdot_c, u_c) and the result is spread to nodes i-1 and i with the same weights.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ocp.h"

#include "lo_clock.h"
#include "ocp_internal.h"


static int check_pattern(const lo_sparse_pattern *p, int nrow, int ncol, const char *what,
                         lo_error *err)
{
    if (!p) return lo_error_set(err, LO_EINVAL, "", "the DAE has no %s pattern", what);
    if (p->nrow != nrow || p->ncol != ncol || p->nnz < 0 || p->nnz > nrow * ncol ||
        (p->nnz > 0 && (!p->row || !p->col)))
        return lo_error_set(err, LO_EINVAL, "",
                            "the DAE's %s pattern is %d x %d with %d entries, expected %d x %d",
                            what, p->nrow, p->ncol, p->nnz, nrow, ncol);
    for (int k = 0; k < p->nnz; k++)
        if (p->row[k] < 0 || p->row[k] >= nrow || p->col[k] < 0 || p->col[k] >= ncol)
            return lo_error_set(err, LO_EINVAL, "", "the DAE's %s pattern has entry %d at (%d, %d)",
                                what, k, p->row[k], p->col[k]);
    return 0;
}

typedef struct pair {
    int row, col;
} pair;

static int pair_cmp(const void *a, const void *b)
{
    const pair *p = a, *q = b;
    if (p->col != q->col) return p->col < q->col ? -1 : 1;
    if (p->row != q->row) return p->row < q->row ? -1 : 1;
    return 0;
}

static int blk_find(const ocp_jblock *b, int row, int col)
{
    int lo = 0, hi = b->nnz - 1;
    while (lo <= hi) {
        int mid = (lo + hi) / 2;
        int c = b->col[mid] != col ? (b->col[mid] < col ? -1 : 1)
                                   : (b->row[mid] < row ? -1 : b->row[mid] > row);
        if (c == 0) return mid;
        if (c < 0)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return -1;
}

static void jblock_free(ocp_jblock *b)
{
    free(b->row), free(b->col), free(b->drow);
    free(b->mx_cur), free(b->mx_prev), free(b->mxd_cur), free(b->mxd_prev);
    free(b->mu_cur), free(b->mu_prev);
    memset(b, 0, sizeof *b);
}

/* The block of the DAE rows r with sel[r] >= 0 (local row sel[r]; sel NULL: every row, local
 * row r) at a point with weight cx on the right node: x_c = cx x_i + (1 - cx) x_{i-1}, u_c the
 * same, xdot_c = (x_i - x_{i-1})/h_i (with_xdot), or a constant xdot (!with_xdot: no xdot
 * columns). A weight of 0 or 1 puts x and u on one node only. */
static int build_block(lo_ocp *o, double cx, int with_xdot, const int *sel, ocp_jblock *b)
{
    const lo_sparse_pattern *jx = o->dae.jx, *jxd = o->dae.jxdot, *ju = o->dae.ju;
    int cur = cx > 0, prev = cx < 1;
    int cap = 2 * (jx->nnz + jxd->nnz + ju->nnz) + 1, np = 0;
    jblock_free(b);
    pair *p = malloc((size_t)cap * sizeof *p);
    if (!p) return LO_ENOMEM;
#define LROW(r) (sel ? sel[r] : (r))
    for (int k = 0; k < jx->nnz; k++) {
        if (LROW(jx->row[k]) < 0) continue;
        if (cur) p[np++] = (pair){LROW(jx->row[k]), o->nv + jx->col[k]};
        if (prev) p[np++] = (pair){LROW(jx->row[k]), jx->col[k]};
    }
    for (int k = 0; k < jxd->nnz; k++) {
        if (!with_xdot || LROW(jxd->row[k]) < 0) continue;
        p[np++] = (pair){LROW(jxd->row[k]), o->nv + jxd->col[k]};
        p[np++] = (pair){LROW(jxd->row[k]), jxd->col[k]};
    }
    for (int k = 0; k < ju->nnz; k++) {
        if (LROW(ju->row[k]) < 0) continue;
        if (cur) p[np++] = (pair){LROW(ju->row[k]), o->nv + o->nx + ju->col[k]};
        if (prev) p[np++] = (pair){LROW(ju->row[k]), o->nx + ju->col[k]};
    }
    qsort(p, (size_t)np, sizeof *p, pair_cmp);
    int nu = 0;
    for (int k = 0; k < np; k++)
        if (nu == 0 || pair_cmp(&p[k], &p[nu - 1]) != 0) p[nu++] = p[k];
    b->nnz = nu;
    b->row = malloc((size_t)(nu + 1) * sizeof(int));
    b->col = malloc((size_t)(nu + 1) * sizeof(int));
    b->drow = malloc((size_t)(nu + 1) * sizeof(int));
    b->mx_cur = malloc((size_t)(jx->nnz + 1) * sizeof(int));
    b->mx_prev = malloc((size_t)(jx->nnz + 1) * sizeof(int));
    b->mxd_cur = malloc((size_t)(jxd->nnz + 1) * sizeof(int));
    b->mxd_prev = malloc((size_t)(jxd->nnz + 1) * sizeof(int));
    b->mu_cur = malloc((size_t)(ju->nnz + 1) * sizeof(int));
    b->mu_prev = malloc((size_t)(ju->nnz + 1) * sizeof(int));
    if (!b->row || !b->col || !b->drow || !b->mx_cur || !b->mx_prev || !b->mxd_cur ||
        !b->mxd_prev || !b->mu_cur || !b->mu_prev) {
        free(p);
        jblock_free(b);
        return LO_ENOMEM;
    }
    for (int k = 0; k < nu; k++) {
        b->row[k] = p[k].row;
        b->col[k] = p[k].col;
        b->drow[k] = sel ? o->rows0[p[k].row] : p[k].row;
    }
    free(p);
    for (int k = 0; k < jx->nnz; k++) {
        int r = LROW(jx->row[k]);
        b->mx_cur[k] = r >= 0 && cur ? blk_find(b, r, o->nv + jx->col[k]) : -1;
        b->mx_prev[k] = r >= 0 && prev ? blk_find(b, r, jx->col[k]) : -1;
    }
    for (int k = 0; k < jxd->nnz; k++) {
        int r = with_xdot ? LROW(jxd->row[k]) : -1;
        b->mxd_cur[k] = r >= 0 ? blk_find(b, r, o->nv + jxd->col[k]) : -1;
        b->mxd_prev[k] = r >= 0 ? blk_find(b, r, jxd->col[k]) : -1;
    }
    for (int k = 0; k < ju->nnz; k++) {
        int r = LROW(ju->row[k]);
        b->mu_cur[k] = r >= 0 && cur ? blk_find(b, r, o->nv + o->nx + ju->col[k]) : -1;
        b->mu_prev[k] = r >= 0 && prev ? blk_find(b, r, o->nx + ju->col[k]) : -1;
    }
#undef LROW
    return 0;
}

int lo_ocp_create(const lo_dae *dae, int n, const double *t, enum lo_ocp_scheme scheme,
                  lo_ocp **out, lo_error *err)
{
    if (!dae || !out || !t) return lo_error_set(err, LO_EINVAL, "", "missing DAE, grid or output");
    if (!dae->eval) return lo_error_set(err, LO_EINVAL, "", "the DAE has no evaluation function");
    if (dae->nx < 1 || dae->nx > LO_OCP_MAX_DIM || dae->nu < 0 || dae->nu > LO_OCP_MAX_DIM ||
        dae->nf < 1 || dae->nf > LO_OCP_MAX_DIM)
        return lo_error_set(err, LO_EINVAL, "", "DAE sizes nx = %d, nu = %d, nf = %d out of range",
                            dae->nx, dae->nu, dae->nf);
    if (n < 2 || n > LO_OCP_MAX_NODES)
        return lo_error_set(err, LO_EINVAL, "/n", "the grid needs 2..%d nodes, not %d",
                            LO_OCP_MAX_NODES, n);
    if (scheme != LO_SCHEME_BACKWARD_EULER && scheme != LO_SCHEME_MIDPOINT)
        return lo_error_set(err, LO_EINVAL, "/scheme", "unknown collocation scheme %d",
                            (int)scheme);
    for (int k = 0; k < n; k++) {
        if (!isfinite(t[k]) || (k > 0 && !(t[k] > t[k - 1])))
            return lo_error_set(err, LO_EINVAL, "/t",
                                "node times must be finite and strictly increasing (node %d)", k);
    }
    int rc;
    if ((rc = check_pattern(dae->jx, dae->nf, dae->nx, "df/dx", err)) ||
        (rc = check_pattern(dae->jxdot, dae->nf, dae->nx, "df/dxdot", err)) ||
        (rc = check_pattern(dae->ju, dae->nf, dae->nu, "df/du", err)))
        return rc;

    lo_ocp *o = calloc(1, sizeof *o);
    if (!o) return lo_error_set(err, LO_ENOMEM, "", "out of memory for the collocation problem");
    o->dae = *dae;
    o->n = n;
    o->nx = dae->nx;
    o->nu = dae->nu;
    o->nf = dae->nf;
    o->nv = dae->nx + dae->nu;
    o->scheme = scheme;
    o->cx = scheme == LO_SCHEME_MIDPOINT ? 0.5 : 1.0;
    size_t nvar = (size_t)n * (size_t)o->nv;
    o->t = malloc((size_t)n * sizeof(double));
    o->h = malloc((size_t)n * sizeof(double));
    o->lo = malloc(nvar * sizeof(double));
    o->hi = malloc(nvar * sizeof(double));
    o->pc = calloc((size_t)o->nv, sizeof(double));
    o->gpc = calloc((size_t)o->nv, sizeof(double));
    o->xdc = calloc((size_t)o->nx, sizeof(double));
    o->gxdc = calloc((size_t)o->nx, sizeof(double));
    o->cgx = calloc((size_t)o->nx, sizeof(double));
    o->cgxd = calloc((size_t)o->nx, sizeof(double));
    o->cgu = calloc((size_t)o->nu + 1, sizeof(double));
    o->fbuf = calloc((size_t)o->nf, sizeof(double));
    o->jxv = calloc((size_t)dae->jx->nnz + 1, sizeof(double));
    o->jxdv = calloc((size_t)dae->jxdot->nnz + 1, sizeof(double));
    o->juv = calloc((size_t)dae->ju->nnz + 1, sizeof(double));
    /* constraint bounds: 0 on every interval row; room for node 0's 2 nf envelope rows */
    o->gl = calloc((size_t)(n + 1) * o->nf, sizeof(double));
    o->gu = calloc((size_t)(n + 1) * o->nf, sizeof(double));
    o->xd0 = calloc(2 * (size_t)o->nx, sizeof(double));
    o->row_nom = malloc((size_t)o->nf * sizeof(double));
    o->row_inv = malloc((size_t)o->nf * sizeof(double));
    o->lam_s = calloc((size_t)o->nf, sizeof(double));
    o->var_nom = malloc((size_t)o->nv * sizeof(double));
    if (!o->row_nom || !o->row_inv || !o->lam_s || !o->var_nom) {
        lo_ocp_destroy(o);
        return lo_error_set(err, LO_ENOMEM, "", "out of memory for the collocation problem");
    }
    for (int r = 0; r < o->nf; r++)
        o->row_nom[r] = 1.0;
    for (int v = 0; v < o->nv; v++)
        o->var_nom[v] = 1.0;
    if (dae->nominal) dae->nominal(dae->ctx, o->row_nom, o->var_nom);
    for (int r = 0; r < o->nf; r++) {
        if (!isfinite(o->row_nom[r]) || !(o->row_nom[r] > 0)) {
            lo_ocp_destroy(o);
            return lo_error_set(err, LO_EINVAL, "", "the DAE's nominal size of row %d is %g, "
                                "it must be positive and finite", r, o->row_nom[r]);
        }
        o->row_inv[r] = 1.0 / o->row_nom[r];
    }
    for (int v = 0; v < o->nv; v++)
        if (!isfinite(o->var_nom[v]) || !(o->var_nom[v] > 0)) {
            lo_ocp_destroy(o);
            return lo_error_set(err, LO_EINVAL, "", "the DAE's nominal size of variable %d is "
                                "%g, it must be positive and finite", v, o->var_nom[v]);
        }
    if (!o->t || !o->h || !o->lo || !o->hi || !o->pc || !o->gpc || !o->xdc || !o->gxdc || !o->cgx ||
        !o->cgxd || !o->cgu || !o->fbuf || !o->jxv || !o->jxdv || !o->juv || !o->gl || !o->gu ||
        !o->xd0 ||
        build_block(o, o->cx, 1, NULL, &o->blk)) {
        lo_ocp_destroy(o);
        return lo_error_set(err, LO_ENOMEM, "", "out of memory for the collocation problem");
    }
    memcpy(o->t, t, (size_t)n * sizeof(double));
    o->h[0] = 0.0;
    for (int i = 1; i < n; i++)
        o->h[i] = t[i] - t[i - 1];
    for (size_t k = 0; k < nvar; k++) {
        o->lo[k] = -INFINITY;
        o->hi[k] = INFINITY;
    }
    *out = o;
    return 0;
}

void lo_ocp_destroy(lo_ocp *o)
{
    if (!o) return;
    for (int k = 0; k < o->nterms; k++) {
        free(o->terms[k].vars);
        free(o->terms[k].data);
        free(o->terms[k].isigma2);
        free(o->terms[k].wq);
        free(o->terms[k].cost_rows);
    }
    lo_ocp_hess_free(o->hess);
    free(o->t);
    free(o->h);
    free(o->lo);
    free(o->hi);
    jblock_free(&o->blk);
    jblock_free(&o->blk0);
    free(o->rows0);
    free(o->xd0);
    free(o->gl);
    free(o->gu);
    free(o->pc);
    free(o->gpc);
    free(o->xdc);
    free(o->gxdc);
    free(o->cgx);
    free(o->cgxd);
    free(o->cgu);
    free(o->fbuf);
    free(o->jxv);
    free(o->jxdv);
    free(o->juv);
    free(o->row_nom);
    free(o->row_inv);
    free(o->lam_s);
    free(o->var_nom);
    free(o);
}

int lo_ocp_nodes(const lo_ocp *o)
{
    return o->n;
}
const double *lo_ocp_times(const lo_ocp *o)
{
    return o->t;
}
const lo_dae *lo_ocp_dae(const lo_ocp *o)
{
    return &o->dae;
}
enum lo_ocp_scheme lo_ocp_scheme_of(const lo_ocp *o)
{
    return o->scheme;
}
int lo_ocp_nvar(const lo_ocp *o)
{
    return o->n * o->nv;
}
int lo_ocp_ncon(const lo_ocp *o)
{
    return (o->n - 1) * o->nf + 2 * o->n0;
}

int lo_ocp_set_initial_rows(lo_ocp *o, int nrows, const int *rows, const double *xdot_lo,
                            const double *xdot_hi, lo_error *err)
{
    if (nrows < 0 || nrows > o->nf || (nrows > 0 && (!rows || !xdot_lo || !xdot_hi)))
        return lo_error_set(err, LO_EINVAL, "",
                            "node 0 takes 0..%d DAE rows with both xdot vectors, not %d", o->nf,
                            nrows);
    for (int v = 0; v < o->nx && nrows > 0; v++)
        if (!isfinite(xdot_lo[v]) || !isfinite(xdot_hi[v]) || xdot_lo[v] > xdot_hi[v]) {
            char name[LO_OCP_NAME_MAX] = "";
            lo_ocp_var_name(o, v, name, sizeof name);
            return lo_error_set(err, LO_EINVAL, "",
                                "node 0's envelope needs finite xdot_lo <= xdot_hi, state %d (%s) "
                                "has [%g, %g]",
                                v, name, xdot_lo[v], xdot_hi[v]);
        }
    int *sel = malloc(((size_t)o->nf + 1) * sizeof(int));
    int *copy = malloc(((size_t)nrows + 1) * sizeof(int));
    if (!sel || !copy) {
        free(sel), free(copy);
        return lo_error_set(err, LO_ENOMEM, "", "out of memory");
    }
    for (int r = 0; r < o->nf; r++)
        sel[r] = -1;
    for (int k = 0; k < nrows; k++) {
        int r = rows[k];
        if (r < 0 || r >= o->nf || sel[r] >= 0) {
            char name[LO_OCP_NAME_MAX] = "";
            if (r >= 0 && r < o->nf) lo_ocp_row_name(o, r, name, sizeof name);
            free(sel), free(copy);
            return r < 0 || r >= o->nf
                       ? lo_error_set(err, LO_EINVAL, "", "initial row %d is not a DAE row (0..%d)",
                                      r, o->nf - 1)
                       : lo_error_set(err, LO_EINVAL, "", "initial row %d (%s) is listed twice",
                                      r, name);
        }
        sel[r] = k;
        copy[k] = r;
    }
    free(o->rows0);
    o->rows0 = copy;
    o->n0 = nrows;
    if (nrows) {
        memcpy(o->xd0, xdot_lo, (size_t)o->nx * sizeof(double));
        memcpy(o->xd0 + o->nx, xdot_hi, (size_t)o->nx * sizeof(double));
    }
    /* bounds: the lower point's rows f >= 0, the upper point's f <= 0 (row scaling is positive) */
    size_t ni = (size_t)(o->n - 1) * o->nf;
    for (int k = 0; k < nrows; k++) {
        o->gl[ni + k] = 0.0, o->gu[ni + k] = INFINITY;
        o->gl[ni + nrows + k] = -INFINITY, o->gu[ni + nrows + k] = 0.0;
    }
    /* node 0's points: x and u on node 0 only (weight 0 on node 1), xdot constant */
    int rc = nrows ? build_block(o, 0.0, 0, sel, &o->blk0) : 0;
    if (!nrows) jblock_free(&o->blk0);
    free(sel);
    if (rc) {
        free(o->rows0);
        o->rows0 = NULL;
        o->n0 = 0;
        return lo_error_set(err, rc, "", "out of memory");
    }
    lo_ocp_hess_free(o->hess); /* the Hessian gets node 0's block */
    o->hess = NULL;
    return 0;
}

const double *lo_ocp_con_lower(const lo_ocp *o)
{
    return o->gl;
}
const double *lo_ocp_con_upper(const lo_ocp *o)
{
    return o->gu;
}

int lo_ocp_initial_rows(const lo_ocp *o, const int **rows)
{
    if (rows) *rows = o->rows0;
    return o->n0;
}

int lo_ocp_row_dae(const lo_ocp *o, int row)
{
    int ni = (o->n - 1) * o->nf;
    if (row < 0 || row >= ni + 2 * o->n0) return -1;
    return row < ni ? row % o->nf : o->rows0[(row - ni) % o->n0];
}

int lo_ocp_controls_at_node0(const lo_ocp *o)
{
    if (o->scheme != LO_SCHEME_BACKWARD_EULER) return 1;
    for (int k = 0; k < o->dae.ju->nnz; k++)
        if (o->blk0.nnz && o->blk0.mu_prev[k] >= 0) return 1;
    return 0;
}
const double *lo_ocp_lower(const lo_ocp *o)
{
    return o->lo;
}
const double *lo_ocp_upper(const lo_ocp *o)
{
    return o->hi;
}

int lo_ocp_set_row_scaling(lo_ocp *o, int on)
{
    for (int r = 0; r < o->nf; r++)
        o->row_inv[r] = on ? 1.0 / o->row_nom[r] : 1.0;
    return 0;
}

const double *lo_ocp_row_inv_nominal(const lo_ocp *o)
{
    return o->row_inv;
}

const double *lo_ocp_var_nominal(const lo_ocp *o)
{
    return o->var_nom;
}

int lo_ocp_set_bounds(lo_ocp *o, int node, int v, double lo, double hi, lo_error *err)
{
    if (node < -1 || node >= o->n)
        return lo_error_set(err, LO_EINVAL, "", "node %d is not on the grid (0..%d)", node,
                            o->n - 1);
    if (v < 0 || v >= o->nv)
        return lo_error_set(err, LO_EINVAL, "", "variable %d out of range (0..%d)", v, o->nv - 1);
    if (isnan(lo) || isnan(hi) || lo > hi || lo == INFINITY || hi == -INFINITY) {
        char name[LO_OCP_NAME_MAX];
        lo_ocp_var_name(o, v, name, sizeof name);
        return lo_error_set(err, LO_EINVAL, "", "bounds [%g, %g] of %s are empty", lo, hi, name);
    }
    int k0 = node < 0 ? 0 : node, k1 = node < 0 ? o->n - 1 : node;
    for (int k = k0; k <= k1; k++) {
        o->lo[(size_t)k * o->nv + v] = lo;
        o->hi[(size_t)k * o->nv + v] = hi;
    }
    return 0;
}

int lo_ocp_fix(lo_ocp *o, int node, int v, double value, lo_error *err)
{
    if (!isfinite(value))
        return lo_error_set(err, LO_EINVAL, "", "a fixed value must be finite, not %g", value);
    return lo_ocp_set_bounds(o, node, v, value, value, err);
}

/* ---- objective terms ---- */

static int term_new(lo_ocp *o, const char *name, double weight, lo_error *err, ocp_term **out)
{
    if (o->nterms >= LO_OCP_MAX_TERMS)
        return lo_error_set(err, LO_ELIMIT, "", "at most %d objective terms", LO_OCP_MAX_TERMS);
    if (!name || !*name || strlen(name) >= LO_OCP_TERM_NAME_MAX)
        return lo_error_set(err, LO_EINVAL, "", "a term name needs 1..%d characters",
                            LO_OCP_TERM_NAME_MAX - 1);
    if (!isfinite(weight) || weight < 0)
        return lo_error_set(err, LO_EINVAL, "/weights", "the weight of %s must be >= 0, not %g",
                            name, weight);
    ocp_term *tm = &o->terms[o->nterms];
    memset(tm, 0, sizeof *tm);
    lo_ocp_hess_free(o->hess); /* the Hessian's pattern is rebuilt with the new term */
    o->hess = NULL;
    snprintf(tm->name, sizeof tm->name, "%s", name);
    tm->weight = weight;
    *out = tm;
    return 0;
}

static int copy_vars(lo_ocp *o, ocp_term *tm, int nv, const int *vars, int lo, int hi,
                     lo_error *err)
{
    if (nv < 1 || nv > o->nv * 4 || !vars)
        return lo_error_set(err, LO_EINVAL, "", "term %s needs 1..%d variables, not %d", tm->name,
                            o->nv, nv);
    tm->vars = malloc((size_t)nv * sizeof(int));
    if (!tm->vars) return lo_error_set(err, LO_ENOMEM, "", "out of memory");
    for (int k = 0; k < nv; k++) {
        if (vars[k] < lo || vars[k] >= hi) {
            free(tm->vars);
            tm->vars = NULL;
            return lo_error_set(err, LO_EINVAL, "", "term %s: variable %d out of range %d..%d",
                                tm->name, vars[k], lo, hi - 1);
        }
        tm->vars[k] = vars[k];
    }
    tm->nv = nv;
    return 0;
}

static double duration(const lo_ocp *o)
{
    return o->t[o->n - 1] - o->t[0];
}

int lo_ocp_add_tracking(lo_ocp *o, const char *name, double weight, int ns, const int *vars,
                        const double *data, const double *sigma, lo_error *err)
{
    ocp_term *tm;
    int rc = term_new(o, name, weight, err, &tm);
    if (rc) return rc;
    if (!data || !sigma)
        return lo_error_set(err, LO_EINVAL, "/tracking", "tracking needs data and sigma");
    if ((rc = copy_vars(o, tm, ns, vars, 0, o->nv, err))) return rc;
    tm->kind = TERM_TRACK;
    tm->data = malloc((size_t)ns * (size_t)o->n * sizeof(double));
    tm->isigma2 = malloc((size_t)ns * sizeof(double));
    if (!tm->data || !tm->isigma2) {
        free(tm->vars), free(tm->data), free(tm->isigma2);
        return lo_error_set(err, LO_ENOMEM, "", "out of memory");
    }
    for (int s = 0; s < ns; s++) {
        if (!isfinite(sigma[s]) || !(sigma[s] > 0)) {
            free(tm->vars), free(tm->data), free(tm->isigma2);
            return lo_error_set(err, LO_EINVAL, "/sigma",
                                "sigma of tracked signal %d is %g, "
                                "it must be positive",
                                s, sigma[s]);
        }
        tm->isigma2[s] = 1.0 / (sigma[s] * sigma[s]);
        for (int k = 0; k < o->n; k++) {
            double d = data[(size_t)s * o->n + k];
            if (!isfinite(d)) {
                free(tm->vars), free(tm->data), free(tm->isigma2);
                return lo_error_set(err, LO_EINVAL, "/tracking",
                                    "tracking data of signal %d at node %d is not finite", s, k);
            }
            tm->data[(size_t)s * o->n + k] = d;
        }
    }
    tm->scale = 1.0 / ((double)ns * duration(o)); /* eq. 4 */
    return o->nterms++;
}

int lo_ocp_add_effort(lo_ocp *o, const char *name, double weight, int ne, const int *vars,
                      lo_error *err)
{
    ocp_term *tm;
    int rc = term_new(o, name, weight, err, &tm);
    if (rc) return rc;
    if ((rc = copy_vars(o, tm, ne, vars, 0, o->nv, err))) return rc;
    tm->kind = TERM_EFFORT;
    tm->scale = 1.0 / ((double)ne * duration(o)); /* eq. 5 */
    return o->nterms++;
}

int lo_ocp_add_node_cost(lo_ocp *o, const char *name, double weight, double ta, double tb,
                         lo_node_cost_fn g, void *ctx, lo_error *err)
{
    ocp_term *tm;
    int rc = term_new(o, name, weight, err, &tm);
    if (rc) return rc;
    if (!g) return lo_error_set(err, LO_EINVAL, "", "node cost %s has no function", name);
    if (isnan(ta) || isnan(tb) || tb < ta)
        return lo_error_set(err, LO_EINVAL, "/acl/window_s", "the window [%g, %g] s of %s is empty",
                            ta, tb, name);
    tm->kind = TERM_NODE;
    tm->g = g;
    tm->gctx = ctx;
    tm->scale = 1.0;
    tm->wq = calloc((size_t)o->n, sizeof(double));
    if (!tm->wq) return lo_error_set(err, LO_ENOMEM, "", "out of memory");
    for (int i = 1; i < o->n; i++) {
        double a = fmax(o->t[i - 1], ta), b = fmin(o->t[i], tb);
        tm->wq[i] = b > a ? b - a : 0.0;
    }
    return o->nterms++;
}

int lo_ocp_add_regularization(lo_ocp *o, const char *name, double weight, enum lo_reg_kind kind,
                              int nr, const int *vars, lo_error *err)
{
    ocp_term *tm;
    int rc = term_new(o, name, weight, err, &tm);
    if (rc) return rc;
    if (kind != LO_REG_DU && kind != LO_REG_XDOT)
        return lo_error_set(err, LO_EINVAL, "", "unknown regularisation kind %d", (int)kind);
    int hi = kind == LO_REG_DU ? o->nu : o->nx;
    if (hi < 1) return lo_error_set(err, LO_EINVAL, "", "the DAE has no controls to regularise");
    if (vars) {
        if ((rc = copy_vars(o, tm, nr, vars, 0, hi, err))) return rc;
    } else {
        tm->vars = malloc((size_t)hi * sizeof(int));
        if (!tm->vars) return lo_error_set(err, LO_ENOMEM, "", "out of memory");
        for (int k = 0; k < hi; k++)
            tm->vars[k] = k;
        tm->nv = hi;
    }
    if (kind == LO_REG_DU) {
        tm->kind = TERM_REG_DU;
        tm->scale = 1.0 / ((double)tm->nv * (double)(o->n - 1));
    } else {
        tm->kind = TERM_REG_XDOT;
        tm->scale = 1.0 / ((double)tm->nv * duration(o));
    }
    return o->nterms++;
}

int lo_ocp_nterms(const lo_ocp *o)
{
    return o->nterms;
}

const char *lo_ocp_term_name(const lo_ocp *o, int k)
{
    return k >= 0 && k < o->nterms ? o->terms[k].name : NULL;
}

int lo_ocp_set_weight(lo_ocp *o, int k, double weight, lo_error *err)
{
    if (k < 0 || k >= o->nterms) return lo_error_set(err, LO_EINVAL, "", "no objective term %d", k);
    if (!isfinite(weight) || weight < 0)
        return lo_error_set(err, LO_EINVAL, "/weights", "the weight of %s must be >= 0, not %g",
                            o->terms[k].name, weight);
    /* a node cost's Hessian entries are in the pattern only while its weight is nonzero
     * (ocp_hessian.c): the pattern is rebuilt at the next lo_ocp_hess_prepare */
    if (o->terms[k].kind == TERM_NODE && (o->terms[k].weight > 0) != (weight > 0)) {
        lo_ocp_hess_free(o->hess);
        o->hess = NULL;
    }
    o->terms[k].weight = weight;
    return 0;
}

/* ---- evaluation ---- */

double lo_ocp_colloc_point(lo_ocp *o, const double *z, int i)
{
    const double *zp = z + (size_t)(i - 1) * o->nv, *zc = zp + o->nv;
    double ih = 1.0 / o->h[i];
    if (o->scheme == LO_SCHEME_MIDPOINT) {
        for (int v = 0; v < o->nv; v++)
            o->pc[v] = 0.5 * (zp[v] + zc[v]);
    } else {
        memcpy(o->pc, zc, (size_t)o->nv * sizeof(double));
    }
    for (int k = 0; k < o->nx; k++)
        o->xdc[k] = (zc[k] - zp[k]) * ih;
    return o->scheme == LO_SCHEME_MIDPOINT ? 0.5 * (o->t[i - 1] + o->t[i]) : o->t[i];
}

double lo_ocp_initial_point(lo_ocp *o, const double *z, int side)
{
    memcpy(o->pc, z, (size_t)o->nv * sizeof(double));
    memcpy(o->xdc, o->xd0 + (side ? o->nx : 0), (size_t)o->nx * sizeof(double));
    return o->t[0];
}

static int note_rc(lo_ocp *o, int rc)
{
    if (rc == LO_EDOMAIN) o->stats.n_domain_errors++;
    return rc;
}

/* Objective and (grad != NULL) its gradient. */
static int eval_obj(lo_ocp *o, const double *z, double *obj, double *terms, double *grad)
{
    int n = o->n, nv = o->nv, nx = o->nx;
    double total = 0.0;
    double val[LO_OCP_MAX_TERMS] = {0};
    if (grad) memset(grad, 0, (size_t)n * nv * sizeof(double));
    int need_point = 0;
    for (int k = 0; k < o->nterms; k++)
        if (o->terms[k].weight > 0 && o->terms[k].kind != TERM_REG_DU) need_point = 1;

    for (int i = 1; i < n && need_point; i++) {
        double tc = lo_ocp_colloc_point(o, z, i), h = o->h[i];
        int touched = 0;
        if (grad) {
            memset(o->gpc, 0, (size_t)nv * sizeof(double));
            memset(o->gxdc, 0, (size_t)nx * sizeof(double));
        }
        for (int k = 0; k < o->nterms; k++) {
            ocp_term *tm = &o->terms[k];
            if (!(tm->weight > 0)) continue;
            double ws = tm->weight * tm->scale;
            switch (tm->kind) {
            case TERM_TRACK:
                for (int s = 0; s < tm->nv; s++) {
                    const double *d = tm->data + (size_t)s * n;
                    double ds = o->scheme == LO_SCHEME_MIDPOINT ? 0.5 * (d[i - 1] + d[i]) : d[i];
                    double e = o->pc[tm->vars[s]] - ds;
                    val[k] += ws * h * e * e * tm->isigma2[s];
                    if (grad) o->gpc[tm->vars[s]] += ws * h * 2.0 * e * tm->isigma2[s];
                }
                touched = 1;
                break;
            case TERM_EFFORT:
                for (int s = 0; s < tm->nv; s++) {
                    double e = o->pc[tm->vars[s]];
                    val[k] += ws * h * e * e;
                    if (grad) o->gpc[tm->vars[s]] += ws * h * 2.0 * e;
                }
                touched = 1;
                break;
            case TERM_REG_XDOT:
                for (int s = 0; s < tm->nv; s++) {
                    double e = o->xdc[tm->vars[s]];
                    val[k] += ws * h * e * e;
                    if (grad) o->gxdc[tm->vars[s]] += ws * h * 2.0 * e;
                }
                touched = 1;
                break;
            case TERM_NODE: {
                double wq = tm->wq[i];
                if (!(wq > 0)) break;
                double g = 0.0;
                if (grad) {
                    memset(o->cgx, 0, (size_t)nx * sizeof(double));
                    memset(o->cgxd, 0, (size_t)nx * sizeof(double));
                    memset(o->cgu, 0, (size_t)o->nu * sizeof(double));
                }
                int rc = tm->g(tm->gctx, tc, o->pc, o->xdc, o->pc + nx, &g, grad ? o->cgx : NULL,
                               grad ? o->cgxd : NULL, grad ? o->cgu : NULL);
                if (rc) return note_rc(o, rc);
                if (!isfinite(g)) return note_rc(o, LO_EDOMAIN);
                val[k] += ws * wq * g;
                if (grad) {
                    for (int v = 0; v < nx; v++) {
                        o->gpc[v] += ws * wq * o->cgx[v];
                        o->gxdc[v] += ws * wq * o->cgxd[v];
                    }
                    for (int j = 0; j < o->nu; j++)
                        o->gpc[nx + j] += ws * wq * o->cgu[j];
                }
                touched = 1;
                break;
            }
            default:
                break;
            }
        }
        if (grad && touched) {
            double *gp = grad + (size_t)(i - 1) * nv, *gc = gp + nv;
            double cx = o->cx, ih = 1.0 / h;
            for (int v = 0; v < nv; v++) {
                gc[v] += cx * o->gpc[v];
                gp[v] += (1.0 - cx) * o->gpc[v];
            }
            for (int v = 0; v < nx; v++) {
                gc[v] += o->gxdc[v] * ih;
                gp[v] -= o->gxdc[v] * ih;
            }
        }
    }
    for (int k = 0; k < o->nterms; k++) {
        ocp_term *tm = &o->terms[k];
        if (tm->kind != TERM_REG_DU || !(tm->weight > 0)) continue;
        double ws = tm->weight * tm->scale;
        for (int i = 1; i < n; i++) {
            const double *up = z + (size_t)(i - 1) * nv + nx, *uc = up + nv;
            for (int s = 0; s < tm->nv; s++) {
                int j = tm->vars[s];
                double e = uc[j] - up[j];
                val[k] += ws * e * e;
                if (grad) {
                    grad[(size_t)i * nv + nx + j] += ws * 2.0 * e;
                    grad[(size_t)(i - 1) * nv + nx + j] -= ws * 2.0 * e;
                }
            }
        }
    }
    for (int k = 0; k < o->nterms; k++) {
        total += val[k];
        if (terms) terms[k] = val[k];
    }
    if (!isfinite(total)) return note_rc(o, LO_EDOMAIN);
    if (obj) *obj = total;
    return 0;
}

int lo_ocp_eval_objective(lo_ocp *o, const double *z, double *obj, double *terms)
{
    double t0 = lo_mono();
    int rc = eval_obj(o, z, obj, terms, NULL);
    o->stats.n_obj++;
    o->stats.seconds += lo_mono() - t0;
    return rc;
}

int lo_ocp_eval_gradient(lo_ocp *o, const double *z, double *grad)
{
    double t0 = lo_mono(), obj;
    int rc = eval_obj(o, z, &obj, NULL, grad);
    o->stats.n_grad++;
    o->stats.seconds += lo_mono() - t0;
    return rc;
}

static int all_finite(const double *a, int n)
{
    for (int k = 0; k < n; k++)
        if (!isfinite(a[k])) return 0;
    return 1;
}

int lo_ocp_eval_constraints(lo_ocp *o, const double *z, double *g)
{
    double t0 = lo_mono();
    int rc = 0;
    for (int i = 1; i < o->n && !rc; i++) {
        lo_ocp_colloc_point(o, z, i);
        double *gi = g + (size_t)(i - 1) * o->nf;
        rc = o->dae.eval(o->dae.ctx, o->pc, o->xdc, o->pc + o->nx, gi, NULL, NULL, NULL);
        if (!rc && !all_finite(gi, o->nf)) rc = LO_EDOMAIN;
        for (int r = 0; r < o->nf && !rc; r++)
            gi[r] *= o->row_inv[r];
    }
    for (int side = 0; side < 2 && !rc && o->n0; side++) {
        /* node 0's envelope rows, after the intervals': the lower point's, then the upper's */
        lo_ocp_initial_point(o, z, side);
        double *g0 = g + (size_t)(o->n - 1) * o->nf + (size_t)side * o->n0;
        rc = o->dae.eval(o->dae.ctx, o->pc, o->xdc, o->pc + o->nx, o->fbuf, NULL, NULL, NULL);
        if (!rc && !all_finite(o->fbuf, o->nf)) rc = LO_EDOMAIN;
        for (int k = 0; k < o->n0 && !rc; k++)
            g0[k] = o->fbuf[o->rows0[k]] * o->row_inv[o->rows0[k]];
    }
    o->stats.n_con++;
    o->stats.seconds += lo_mono() - t0;
    return note_rc(o, rc);
}

int lo_ocp_jac_nnz(const lo_ocp *o)
{
    return (o->n - 1) * o->blk.nnz + 2 * o->blk0.nnz;
}

void lo_ocp_jac_structure(const lo_ocp *o, int *rows, int *cols)
{
    for (int i = 1; i < o->n; i++) {
        int off = (i - 1) * o->blk.nnz, r0 = (i - 1) * o->nf, c0 = (i - 1) * o->nv;
        for (int k = 0; k < o->blk.nnz; k++) {
            rows[off + k] = r0 + o->blk.row[k];
            cols[off + k] = c0 + o->blk.col[k];
        }
    }
    /* node 0's envelope rows over node 0 only: the lower point's block, then the upper's */
    for (int side = 0; side < 2; side++) {
        int off = (o->n - 1) * o->blk.nnz + side * o->blk0.nnz;
        int r0 = (o->n - 1) * o->nf + side * o->n0;
        for (int k = 0; k < o->blk0.nnz; k++) {
            rows[off + k] = r0 + o->blk0.row[k];
            cols[off + k] = o->blk0.col[k];
        }
    }
}

/* The values of block b (its pattern's order) from the DAE Jacobians in o->jxv, o->jxdv,
 * o->juv at a point with weight cx on the right node, 1/h = ih; row-scaled. */
static void block_values(const lo_ocp *o, const ocp_jblock *b, double cx, double ih, double *vb)
{
    const lo_sparse_pattern *jx = o->dae.jx, *jxd = o->dae.jxdot, *ju = o->dae.ju;
    double cp = 1.0 - cx;
    memset(vb, 0, (size_t)b->nnz * sizeof(double));
    for (int k = 0; k < jx->nnz; k++) {
        if (b->mx_cur[k] >= 0) vb[b->mx_cur[k]] += cx * o->jxv[k];
        if (b->mx_prev[k] >= 0) vb[b->mx_prev[k]] += cp * o->jxv[k];
    }
    for (int k = 0; k < jxd->nnz; k++) {
        if (b->mxd_cur[k] >= 0) vb[b->mxd_cur[k]] += ih * o->jxdv[k];
        if (b->mxd_prev[k] >= 0) vb[b->mxd_prev[k]] -= ih * o->jxdv[k];
    }
    for (int k = 0; k < ju->nnz; k++) {
        if (b->mu_cur[k] >= 0) vb[b->mu_cur[k]] += cx * o->juv[k];
        if (b->mu_prev[k] >= 0) vb[b->mu_prev[k]] += cp * o->juv[k];
    }
    for (int k = 0; k < b->nnz; k++)
        vb[k] *= o->row_inv[b->drow[k]];
}

/* The DAE and its Jacobians at o->pc, o->xdc into o->fbuf, o->jxv, o->jxdv, o->juv. */
static int dae_jacobians(lo_ocp *o)
{
    int rc =
        o->dae.eval(o->dae.ctx, o->pc, o->xdc, o->pc + o->nx, o->fbuf, o->jxv, o->jxdv, o->juv);
    if (rc) return rc;
    if (!all_finite(o->jxv, o->dae.jx->nnz) || !all_finite(o->jxdv, o->dae.jxdot->nnz) ||
        !all_finite(o->juv, o->dae.ju->nnz))
        return LO_EDOMAIN;
    return 0;
}

int lo_ocp_eval_jacobian(lo_ocp *o, const double *z, double *values)
{
    double t0 = lo_mono();
    int rc = 0;
    for (int i = 1; i < o->n && !rc; i++) {
        lo_ocp_colloc_point(o, z, i);
        if ((rc = dae_jacobians(o))) break;
        block_values(o, &o->blk, o->cx, 1.0 / o->h[i], values + (size_t)(i - 1) * o->blk.nnz);
    }
    for (int side = 0; side < 2 && !rc && o->n0; side++) {
        lo_ocp_initial_point(o, z, side);
        if (!(rc = dae_jacobians(o)))
            block_values(o, &o->blk0, 0.0, 0.0,
                         values + (size_t)(o->n - 1) * o->blk.nnz + (size_t)side * o->blk0.nnz);
    }
    o->stats.n_jac++;
    o->stats.seconds += lo_mono() - t0;
    return note_rc(o, rc);
}

/* ---- packing, names, statistics ---- */

void lo_ocp_pack(const lo_ocp *o, const double *x, const double *u, double *z)
{
    for (int k = 0; k < o->n; k++) {
        memcpy(z + (size_t)k * o->nv, x + (size_t)k * o->nx, (size_t)o->nx * sizeof(double));
        if (o->nu)
            memcpy(z + (size_t)k * o->nv + o->nx, u + (size_t)k * o->nu,
                   (size_t)o->nu * sizeof(double));
    }
}

void lo_ocp_unpack(const lo_ocp *o, const double *z, double *x, double *u)
{
    for (int k = 0; k < o->n; k++) {
        if (x) memcpy(x + (size_t)k * o->nx, z + (size_t)k * o->nv, (size_t)o->nx * sizeof(double));
        if (u && o->nu)
            memcpy(u + (size_t)k * o->nu, z + (size_t)k * o->nv + o->nx,
                   (size_t)o->nu * sizeof(double));
    }
}

void lo_ocp_xdot(const lo_ocp *o, const double *z, double *xdot)
{
    for (int i = 1; i < o->n; i++) {
        const double *zp = z + (size_t)(i - 1) * o->nv, *zc = zp + o->nv;
        for (int k = 0; k < o->nx; k++)
            xdot[(size_t)i * o->nx + k] = (zc[k] - zp[k]) / o->h[i];
    }
    memcpy(xdot, xdot + o->nx, (size_t)o->nx * sizeof(double));
}

void lo_ocp_row_name(const lo_ocp *o, int r, char *buf, size_t len)
{
    if (!buf || len == 0) return;
    if (r >= 0) r = lo_ocp_row_dae(o, r);
    if (o->dae.row_name && r >= 0) {
        o->dae.row_name(o->dae.ctx, r, buf, len);
        buf[len - 1] = '\0';
    } else {
        snprintf(buf, len, "row %d", r);
    }
}

void lo_ocp_var_name(const lo_ocp *o, int v, char *buf, size_t len)
{
    if (!buf || len == 0) return;
    if (o->dae.var_name && v >= 0 && v < o->nv) {
        o->dae.var_name(o->dae.ctx, v, buf, len);
        buf[len - 1] = '\0';
    } else if (v < o->nx) {
        snprintf(buf, len, "x[%d]", v);
    } else {
        snprintf(buf, len, "u[%d]", v - o->nx);
    }
}

int lo_ocp_row_node(const lo_ocp *o, int row)
{
    return row < (o->n - 1) * o->nf ? row / o->nf + 1 : 0;
}

void lo_ocp_var_of(const lo_ocp *o, int zi, int *node, int *v)
{
    if (node) *node = zi / o->nv;
    if (v) *v = zi % o->nv;
}

void lo_ocp_eval_stats_get(const lo_ocp *o, lo_ocp_eval_stats *s)
{
    *s = o->stats;
}

void lo_ocp_eval_stats_reset(lo_ocp *o)
{
    memset(&o->stats, 0, sizeof o->stats);
}
