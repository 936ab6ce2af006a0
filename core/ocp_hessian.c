/*
 * ocp_hessian.c: the exact Hessian of the NLP's Lagrangian L = sigma J(z) + lambda^T g(z) for
 * an lo_ocp (ocp.h), in the lower-triangle form IPOPT takes (hessian_approximation exact).
 *
 * Dynamics. Interval i imposes f(p) = 0 at its collocation point p = (x_c, xdot_c, u_c), np =
 * 2 nx + nu variables (180 for the skier), and p is a constant linear map of the interval's two
 * nodes: x_c = c_x x_i + (1 - c_x) x_{i-1}, xdot_c = (x_i - x_{i-1})/h_i, u_c = c_x u_i +
 * (1 - c_x) u_{i-1} (c_x = 1 Euler, 1/2 midpoint). So the interval's Hessian is A^T H_p A with
 * H_p = d^2/dp^2 (lambda_i^T f(p)) and no second-derivative term of the map. H_p is computed as
 * the Jacobian of G(p) = J(p)^T lambda_i by finite differences of the exact sparse DAE Jacobians
 * (only the eval callback is used, so any model change keeps it valid): forward differences
 * H[:, k] = (G(p + e_k eps_k) - G(p))/eps_k, eps_k = 1.5e-8 (1 + |p_k|) (relative error
 * up to 1e-3 in a few entries where the snow's 0.2 mm smoothing is steepest, test_ocp_hessian;
 * central differences, eps 1e-6 (1 + |p_k|), are selectable), many columns at once over a
 * colouring. The node cost g (J_acl) is treated the same way and in the same evaluations: G
 * gets + sigma w wq_i grad g(p) from the cost's exact gradient callback, on the intervals of its
 * window; no Gauss-Newton approximation.
 *
 * Pattern, built once (lo_ocp_hess_prepare). Two sources, never mixed up:
 *  - The probe, when a trajectory z is given (the adapter passes the initial guess): at the
 *    collocation points of up to 24 intervals spread over the grid, each as it is and jittered by
 *    2 % (1 + |p|) (a fixed pseudo-random sequence, so exact zeros of a guess such as straight,
 *    resting skis do not hide a coupling), every column p_k is moved by 1e-4 (1 + |p_k|) and the
 *    pair (k, l) is kept when any Jacobian entry of column l changes by more than 1e-12 of its
 *    size (a conservative threshold: rounding noise can only add entries). This finds what the
 *    equations really couple: the left and the right leg meet only through the trunk, terms
 *    linear in a variable (dq/dt in the kinematic rows, qddot times qddot in M(q) qddot) give no
 *    entry. It can miss a coupling that exists only in a regime none of the probed points is in;
 *    for the skier the regimes are flight and snow contact, and the snow force (snow.c) depends on
 *    the contact point's height and velocity, i.e. on the q and qdot of that ski's chain, which
 *    the inertia of the same chain couples at every state, so contact adds no pair that flight
 *    lacks. The landing guesses pass through both anyway, and test_ocp_hessian checks the
 *    probed pattern at other random points, skis in the air and in the snow, entry by entry.
 *  - The structural product, without z: a second derivative d^2 f_r/dp_a dp_b can be nonzero only
 *    if a and b are both in the Jacobian pattern of row r, so the union over rows of vars(r) x
 *    vars(r) is safe for any state; but the trunk's rows contain both legs, so it couples them
 *    (80 colours for the skier instead of 45; bench/bench_hessian.c).
 *  Node costs with a nonzero weight are added structurally: a cost declared with
 *  lo_ocp_set_node_cost_rows gets the product of its rows' variables (J_acl: each knee's
 *  multibody row), an undeclared one the dense np x np block; the probe does not see them (F_ACL
 *  is zero while the ligament is slack). A node cost of weight 0 (the study's baseline) adds
 *  nothing: its entries made the KKT factors of the 60-node baseline 25 % larger for zeros
 *  (bench/README.md); when its weight turns on the pattern is built again (lo_ocp_set_weight). The constant objective Hessians (tracking, effort, xdot and du regularisation) are
 *  diagonal in p or between u_i and u_{i-1}; every diagonal is in the pattern.
 *
 * Colouring (direct symmetric recovery, Powell and Toint 1979; the condition a star colouring
 * guarantees, Gebremedhin, Manne and Pothen 2005). Columns of one colour are moved together;
 * an entry (r, k) is read from column k when k is the only column of its colour nonzero in row
 * r, else from column r by symmetry. The greedy distance-1 colouring (largest degree first)
 * accepts a colour for a column only if every entry among coloured columns stays readable one
 * way or the other. Since the legs do not couple, a right-leg and a left-leg column can share a
 * colour, and a trunk column read by symmetry frees the legs' rows: 45 colours for the skier's
 * 180 variables (244 entries read by symmetry).
 *
 * Assembly. Nodes are contiguous in z, so the NLP pattern is [D_0, O_1, D_1, O_2, ..., D_{n-1}]:
 * D the lower triangle of a node's own block (the same pattern at every node: the union of what
 * an interval puts on its left node and on its right node), O the full block between node i
 * (rows) and node i-1 (columns), the q_i x qdot_{i-1} coupling of the xdot map among it. Every
 * entry of H_p scatters to at most four NLP positions with coefficients c0 (1/h)^k, k = 0..2,
 * precomputed at setup; an evaluation is then per interval (colours + 1) DAE evaluations, the
 * recovery and the scatter, with no allocation.
 *
 * Node 0's envelope rows (ocp.h, "Node 0") are two more points, (x_0, xdot_lo, u_0) and
 * (x_0, xdot_hi, u_0), each with the multipliers of its own rows. Their H_p is the same finite
 * difference (interval_fd) with those multipliers and no objective term; xdot is a constant
 * there, so only its (x, u) x (x, u) block counts (combos_of with fixed_xdot: node 0's x and u,
 * weight 1, no 1/h), restricted to the structural product of the declared rows (the other rows'
 * entries are exactly zero), and it lands in D_0: the intervals reach the same (x, u) pairs of
 * every node, so the pattern is the intervals' own. (The first form of node 0's rows, at
 * (x_0, (x_1 - x_0)/h_1, u_0), also reached D_1, O_1 and 16-54 entries outside the blocks;
 * the envelope needs none of that.)
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lo_clock.h"
#include "ocp_internal.h"

#define HESS_EPS_FORWARD 1.5e-8 /* ~ sqrt(machine epsilon) */
#define HESS_EPS_CENTRAL 1e-6   /* below cbrt(machine epsilon): the snow smooths over 0.2 mm */
#define HESS_PROBE_POINTS 24    /* intervals probed for the pattern */
#define HESS_PROBE_STEP   1e-4  /* relative step of the probe */
#define HESS_PROBE_REL    1e-12 /* a Jacobian entry "changed" beyond this relative amount */
#define HESS_PROBE_JITTER 0.02  /* relative jitter of the probed points */

struct ocp_hess {
    int np;
    int central;
    /* per-interval pattern over p (lower triangle, Pall = FD pattern + full diagonal) */
    int pnnz;
    int *pdiag; /* [np] entry index of (a, a) */
    int *pidx;  /* [np * np] entry index of (a, b), a >= b, or -1 (the Gauss-Newton terms) */
    /* colouring and recovery */
    int ncolour;
    int nsym;   /* entries read from the other column (by symmetry) */
    int probed; /* points the pattern was probed at (0: structural product) */
    int *col_start, *col_var; /* [ncolour + 1], [np]: columns of each colour */
    int *rec_start;           /* [ncolour + 1] into the rec_* arrays */
    int *rec_entry, *rec_row, *rec_var; /* H_p[entry] = dG[row] / eps[var] */
    int nrec;
    /* scatter from H_p entries to the NLP blocks */
    int nsc;
    int *sc_src;             /* [nsc] H_p entry */
    int *sc_pos;             /* [nsc] position inside the block */
    unsigned char *sc_kind;  /* [nsc] 0 D of node i-1, 1 D of node i, 2 O of interval i */
    unsigned char *sc_pow;   /* [nsc] power of 1/h */
    double *sc_c0;           /* [nsc] */
    /* NLP blocks */
    int nD, nO;
    int *d_r, *d_c; /* [nD] node-local variables, r >= c */
    int *o_r, *o_c; /* [nO] o_r of node i, o_c of node i-1 */
    int *ddiag, *odiag; /* [nv] positions of (v, v) in D and in O */
    /* node 0's envelope rows (lo_ocp_set_initial_rows): their H_p at node 0's two points, the
     * (x_0, u_0) block only (xdot constant there), scattered into D_0 */
    int nsc0;
    int *sc0_src;    /* [nsc0] H_p entry */
    int *sc0_pos;    /* [nsc0] position in D_0 */
    double *sc0_c0;  /* [nsc0] */
    /* work */
    double *p, *pp, *g0, *g1, *g2, *hp, *eps;
    double *fb, *jx, *jxd, *ju;
    double *rv, *rg; /* residual costs: [LO_OCP_MAX_RESIDUALS], [LO_OCP_MAX_RESIDUALS * np] */
    int *rnz;        /* [np] nonzero positions of one residual's gradient */
};

void lo_ocp_hess_free(struct ocp_hess *h)
{
    if (!h) return;
    free(h->pdiag);
    free(h->pidx);
    free(h->rv);
    free(h->rg);
    free(h->rnz);
    free(h->col_start);
    free(h->col_var);
    free(h->rec_start);
    free(h->rec_entry);
    free(h->rec_row);
    free(h->rec_var);
    free(h->sc_src);
    free(h->sc_pos);
    free(h->sc_kind);
    free(h->sc_pow);
    free(h->sc_c0);
    free(h->d_r);
    free(h->d_c);
    free(h->o_r);
    free(h->o_c);
    free(h->ddiag);
    free(h->odiag);
    free(h->sc0_src);
    free(h->sc0_pos);
    free(h->sc0_c0);
    free(h->p);
    free(h->pp);
    free(h->g0);
    free(h->g1);
    free(h->g2);
    free(h->hp);
    free(h->eps);
    free(h->fb);
    free(h->jx);
    free(h->jxd);
    free(h->ju);
    free(h);
}

int lo_ocp_set_node_cost_rows(lo_ocp *o, int term, int nrows, const int *rows, lo_error *err)
{
    if (term < 0 || term >= o->nterms || o->terms[term].kind != TERM_NODE)
        return lo_error_set(err, LO_EINVAL, "", "term %d is not a node cost", term);
    if (nrows < 1 || nrows > o->nf || !rows)
        return lo_error_set(err, LO_EINVAL, "", "a node cost needs 1..%d DAE rows, not %d", o->nf,
                            nrows);
    for (int k = 0; k < nrows; k++)
        if (rows[k] < 0 || rows[k] >= o->nf)
            return lo_error_set(err, LO_EINVAL, "", "node cost %s: DAE row %d out of range 0..%d",
                                o->terms[term].name, rows[k], o->nf - 1);
    int *c = malloc((size_t)nrows * sizeof(int));
    if (!c) return lo_error_set(err, LO_ENOMEM, "", "out of memory");
    memcpy(c, rows, (size_t)nrows * sizeof(int));
    free(o->terms[term].cost_rows);
    o->terms[term].cost_rows = c;
    o->terms[term].ncost_rows = nrows;
    lo_ocp_hess_free(o->hess);
    o->hess = NULL;
    return 0;
}

/* ---- colouring ---- */

/* Greedy colouring of the columns for direct symmetric recovery (the condition a star colouring
 * guarantees, checked entry by entry): every entry (r, k) of the pattern S must be readable
 * either from column k (no other column of k's colour is nonzero in row r) or from column r.
 * count[c * np + r] is the number of columns of colour c nonzero in row r; mem[c * np + .] the
 * members of colour c. Columns in order[] (largest degree first); empty columns get -1. Returns
 * the number of colours. */
static int colour_symmetric(const unsigned char *S, int np, const int *order, const int *deg,
                            int *colour, int *count, int *mem, int *nmem)
{
    int ncol = 0;
    for (int a = 0; a < np; a++)
        colour[a] = -1;
    for (int q = 0; q < np; q++) {
        int v = order[q];
        if (deg[v] == 0) continue;
        const unsigned char *sv = S + (size_t)v * np;
        int c = 0;
        for (; c < ncol; c++) {
            const int *cc = count + (size_t)c * np;
            int ok = cc[v] == 0; /* distance 1: no neighbour of v has colour c */
            for (int r = 0; r < np && ok; r++) {
                if (!sv[r] || colour[r] < 0 || cc[r] == 0) continue;
                /* row r already has a column of colour c: entry (r, v) and the entries (r, k),
                 * k of colour c, must then be read from column r */
                const int *cr = count + (size_t)colour[r] * np;
                if (cr[v] != 1) ok = 0;
                const int *mc = mem + (size_t)c * np;
                for (int m = 0; m < nmem[c] && ok; m++)
                    if (S[(size_t)r * np + mc[m]] && cr[mc[m]] != 1) ok = 0;
            }
            if (ok) break;
        }
        if (c == ncol) {
            memset(count + (size_t)ncol * np, 0, (size_t)np * sizeof(int));
            nmem[ncol++] = 0;
        }
        colour[v] = c;
        mem[(size_t)c * np + nmem[c]++] = v;
        for (int r = 0; r < np; r++)
            if (sv[r]) count[(size_t)c * np + r]++;
    }
    return ncol;
}

static const int *g_deg; /* qsort context (setup only, single-threaded by contract) */
static int by_degree(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    if (g_deg[x] != g_deg[y]) return g_deg[x] > g_deg[y] ? -1 : 1;
    return x < y ? -1 : x > y;
}

/* ---- setup ---- */

/* The p index of node-local variable v (state v or control v - nx) at the collocation point. */
static int p_of_var(const lo_ocp *o, int v)
{
    return v < o->nx ? v : o->nx + v;
}

typedef struct combo {
    int v;     /* node-local variable */
    int side;  /* 0 node i-1, 1 node i */
    double c0; /* coefficient without the 1/h factor */
    int pow;   /* power of 1/h */
} combo;

/* How p variable a depends on the two nodes of a point with weight cx on the right node
 * (x_c = cx x_i + (1 - cx) x_{i-1}, u_c alike, xdot_c = (x_i - x_{i-1})/h, or a constant when
 * fixed_xdot): 0, 1 or 2 combos; a zero weight gives none. Intervals: cx = o->cx; node 0's
 * envelope points: cx = 0 and fixed_xdot, so only node 0's x and u. */
static int combos_of(const lo_ocp *o, double cx, int fixed_xdot, int a, combo *c)
{
    int nx = o->nx, n = 0;
    if (a < nx || a >= 2 * nx) {
        int v = a < nx ? a : a - nx;
        if (cx > 0) c[n++] = (combo){v, 1, cx, 0};
        if (cx < 1) c[n++] = (combo){v, 0, 1.0 - cx, 0};
    } else if (!fixed_xdot) {
        int v = a - nx;
        c[n++] = (combo){v, 1, 1.0, 1};
        c[n++] = (combo){v, 0, -1.0, 1};
    }
    return n;
}

/* One contribution of an H_p entry to the two nodes' blocks: kind 0 D of the left node, 1 D of
 * the right node, 2 O between them (r of the right node, c of the left), coefficient c0 h^-pow. */
typedef struct hterm {
    int src, kind, r, c, pow;
    double c0;
} hterm;

/* Every contribution of the H_p entries (pidx >= 0; with keep, only where keep[a np + b]) of a
 * point with weight cx on the right node: the chain rule A^T H_p A of the map, as entries.
 * out[] may be NULL (counting). Returns their number. */
static int point_terms(const lo_ocp *o, const int *pidx, int np, double cx, int fixed_xdot,
                       const unsigned char *keep, hterm *out)
{
    combo ca[2], cb[2];
    int n = 0;
    for (int b = 0; b < np; b++)
        for (int a = b; a < np; a++) {
            int e = pidx[(size_t)a * np + b];
            if (e < 0 || (keep && !keep[(size_t)a * np + b])) continue;
            int na = combos_of(o, cx, fixed_xdot, a, ca), nb = combos_of(o, cx, fixed_xdot, b, cb);
            for (int s = 0; s < na; s++)
                for (int t = 0; t < nb; t++) {
                    if (a == b && t < s) continue; /* unordered pairs of one variable */
                    combo x = ca[s], y = cb[t];
                    double f = 1.0;
                    if (a != b && x.v == y.v && x.side == y.side) f = 2.0;
                    hterm ht = {e, 0, 0, 0, x.pow + y.pow, f * x.c0 * y.c0};
                    if (x.side == y.side) {
                        ht.kind = x.side; /* D of node i-1 or i */
                        ht.r = x.v > y.v ? x.v : y.v;
                        ht.c = x.v > y.v ? y.v : x.v;
                    } else {
                        ht.kind = 2;
                        ht.r = x.side ? x.v : y.v; /* node i */
                        ht.c = x.side ? y.v : x.v; /* node i-1 */
                    }
                    if (out) out[n] = ht;
                    n++;
                }
        }
    return n;
}

/* Marks in S every pair (k, l) for which some Jacobian entry of column l changes when p_k moves,
 * at the point p (np values; perturbed in place and restored). Returns 0, or the DAE's error at
 * p itself. j0, j1: Jacobian value buffers of the three patterns, each of their total length. */
static int probe_point(lo_ocp *o, struct ocp_hess *h, double *p, unsigned char *S, double *j0,
                       double *j1)
{
    int nx = o->nx, np = h->np;
    const lo_sparse_pattern *pat[3] = {o->dae.jx, o->dae.jxdot, o->dae.ju};
    int off[3] = {0, nx, 2 * nx}, n0 = pat[0]->nnz, n1 = pat[1]->nnz;
    int rc = o->dae.eval(o->dae.ctx, p, p + nx, p + 2 * nx, h->fb, j0, j0 + n0, j0 + n0 + n1);
    if (rc) return rc;
    for (int k = 0; k < np; k++) {
        double save = p[k], d = HESS_PROBE_STEP * (1.0 + fabs(save));
        p[k] = save + d;
        rc = o->dae.eval(o->dae.ctx, p, p + nx, p + 2 * nx, h->fb, j1, j1 + n0, j1 + n0 + n1);
        if (rc) {
            p[k] = save - d;
            rc = o->dae.eval(o->dae.ctx, p, p + nx, p + 2 * nx, h->fb, j1, j1 + n0, j1 + n0 + n1);
        }
        p[k] = save;
        if (rc) continue; /* neither side evaluates: nothing learnt about column k here */
        const double *a0 = j0, *a1 = j1;
        for (int w = 0; w < 3; w++) {
            for (int e = 0; e < pat[w]->nnz; e++) {
                double dv = fabs(a1[e] - a0[e]);
                if (dv > HESS_PROBE_REL * (fabs(a0[e]) + fabs(a1[e])) && dv > 0) {
                    int l = off[w] + pat[w]->col[e];
                    S[(size_t)k * np + l] = S[(size_t)l * np + k] = 1;
                }
            }
            a0 += pat[w]->nnz, a1 += pat[w]->nnz;
        }
    }
    return 0;
}

/* The probe (ocp_hessian.c's essay): the collocation points of z on up to HESS_PROBE_POINTS
 * intervals spread over the grid, each jittered by HESS_PROBE_JITTER (1 + |p|) with a fixed
 * pseudo-random sequence. Returns the number of points that could be evaluated. */
static int probe(lo_ocp *o, struct ocp_hess *h, const double *z, unsigned char *S)
{
    int np = h->np, nx = o->nx, ni = o->n - 1, npts = ni < HESS_PROBE_POINTS ? ni : HESS_PROBE_POINTS;
    size_t nj = (size_t)o->dae.jx->nnz + o->dae.jxdot->nnz + o->dae.ju->nnz + 1;
    double *j0 = malloc(nj * sizeof(double)), *j1 = malloc(nj * sizeof(double));
    double *p = malloc((size_t)np * sizeof(double));
    int ok = 0;
    unsigned long long seed = 0x9E3779B97F4A7C15ull;
    if (!j0 || !j1 || !p) {
        free(j0), free(j1), free(p);
        return -1;
    }
    for (int s = 0; s < npts; s++) {
        int i = 1 + (npts > 1 ? (int)((long)s * (ni - 1) / (npts - 1)) : 0);
        lo_ocp_colloc_point(o, z, i);
        for (int jit = 0; jit < 2; jit++) {
            memcpy(p, o->pc, (size_t)nx * sizeof(double));
            memcpy(p + nx, o->xdc, (size_t)nx * sizeof(double));
            memcpy(p + 2 * nx, o->pc + nx, (size_t)o->nu * sizeof(double));
            for (int a = 0; a < np && jit; a++) {
                seed = seed * 6364136223846793005ull + 1442695040888963407ull;
                double r = (double)(seed >> 11) / 9007199254740992.0 * 2.0 - 1.0;
                p[a] += HESS_PROBE_JITTER * (1.0 + fabs(p[a])) * r;
            }
            if (probe_point(o, h, p, S, j0, j1) == 0) ok++;
        }
    }
    free(j0), free(j1), free(p);
    return ok;
}

/* Node 0's block (ocp.h, "Node 0"): the H_p entries that the declared rows can reach (the FD
 * pattern S restricted to their structural product vars(r) x vars(r), so the multibody rows'
 * entries, zero there, are not scattered) among node 0's x and u (xdot is constant at the
 * envelope points), mapped into D_0. Every one is in D's numbering Dm already: the intervals'
 * points reach the same (x, u) pairs of a node (backward Euler on node i, the midpoint on both),
 * so node 0's rows add no entry to the pattern. rowvars, nrv: every DAE row's p variables.
 * 0, LO_ENOMEM, or LO_EINTERNAL if an entry were missing from D. */
static int initial_block(lo_ocp *o, struct ocp_hess *h, const int *pidx, const unsigned char *S,
                         const int *rowvars, const int *nrv, const int *Dm)
{
    int np = h->np, nv = o->nv;
    h->nsc0 = 0;
    if (o->n0 == 0) return 0;
    unsigned char *keep = calloc((size_t)np * np, 1);
    hterm *t0 = NULL;
    int rc = LO_ENOMEM;
    if (!keep) goto out;
    for (int q = 0; q < o->n0; q++) {
        const int *vr = rowvars + (size_t)o->rows0[q] * np;
        for (int a = 0; a < nrv[o->rows0[q]]; a++)
            for (int b = 0; b < nrv[o->rows0[q]]; b++) {
                size_t k = (size_t)vr[a] * np + vr[b];
                keep[k] = S[k];
            }
    }
    int nt = point_terms(o, pidx, np, 0.0, 1, keep, NULL);
    t0 = malloc(((size_t)nt + 1) * sizeof(hterm));
    h->sc0_src = malloc(((size_t)nt + 1) * sizeof(int));
    h->sc0_pos = malloc(((size_t)nt + 1) * sizeof(int));
    h->sc0_c0 = malloc(((size_t)nt + 1) * sizeof(double));
    if (!t0 || !h->sc0_src || !h->sc0_pos || !h->sc0_c0) goto out;
    point_terms(o, pidx, np, 0.0, 1, keep, t0);
    for (int q = 0; q < nt; q++) {
        const hterm *ht = &t0[q];
        int pos = ht->kind == 0 ? Dm[(size_t)ht->r * nv + ht->c] : -1;
        if (pos < 0 || ht->pow != 0) {
            rc = LO_EINTERNAL;
            goto out;
        }
        h->sc0_src[q] = ht->src;
        h->sc0_pos[q] = pos;
        h->sc0_c0[q] = ht->c0;
    }
    h->nsc0 = nt;
    rc = 0;
out:
    free(keep), free(t0);
    return rc;
}

static int hess_build(lo_ocp *o, const double *z)
{
    int nx = o->nx, nu = o->nu, nv = o->nv, np = 2 * nx + nu;
    if (nx < 1 || nu < 0 || np > 3 * LO_OCP_MAX_DIM) return LO_EINVAL;
    const lo_sparse_pattern *pat[3] = {o->dae.jx, o->dae.jxdot, o->dae.ju};
    int off[3] = {0, nx, 2 * nx};
    struct ocp_hess *h = calloc(1, sizeof *h);
    unsigned char *S = calloc((size_t)np * np, 1), *Sw = malloc((size_t)np * np);
    int *count = malloc((size_t)np * np * sizeof(int)), *mem = malloc((size_t)np * np * sizeof(int));
    int *nmem = calloc((size_t)np, sizeof(int));
    int *rowvars = malloc(((size_t)o->nf * np + 1) * sizeof(int)), *nrv = calloc((size_t)o->nf, sizeof(int));
    int *deg = calloc((size_t)np, sizeof(int)), *order = malloc((size_t)np * sizeof(int));
    int *best = malloc((size_t)np * sizeof(int));
    int *pidx = malloc((size_t)np * np * sizeof(int));
    int *Dm = malloc((size_t)nv * nv * sizeof(int)), *Om = malloc((size_t)nv * nv * sizeof(int));
    hterm *terms = NULL;
    int rc = LO_ENOMEM;
    if (!h || !S || !Sw || !count || !mem || !nmem || !rowvars || !nrv || !deg || !order || !best ||
        !pidx || !Dm || !Om)
        goto out;
    h->np = np;
    h->central = o->hess_central;
    h->fb = calloc((size_t)o->nf, sizeof(double));
    if (!h->fb) goto out;

    /* the pattern: probed at z's collocation points, else the structural product vars(r) x
     * vars(r) of every DAE row */
    for (int w = 0; w < 3; w++)
        for (int k = 0; k < pat[w]->nnz; k++) {
            int r = pat[w]->row[k];
            rowvars[(size_t)r * np + nrv[r]++] = off[w] + pat[w]->col[k];
        }
    int probed = z ? probe(o, h, z, S) : 0;
    if (probed < 0) goto out;
    h->probed = probed;
    for (int r = 0; r < o->nf && probed == 0; r++) {
        const int *vr = rowvars + (size_t)r * np;
        for (int a = 0; a < nrv[r]; a++)
            for (int b = 0; b < nrv[r]; b++)
                S[(size_t)vr[a] * np + vr[b]] = 1;
    }
    /* node costs: the structural product of their declared rows, or dense. The colouring is
     * made for all of them (S), the pattern holds those with a nonzero weight (Sw): a colouring
     * of a pattern is one of every part of it, and the differences taken are the same whatever
     * the weights (lo_ocp_set_weight drops the pattern when a node cost turns on or off) */
    memcpy(Sw, S, (size_t)np * np);
    for (int k = 0; k < o->nterms; k++) {
        const ocp_term *tm = &o->terms[k];
        if (tm->kind != TERM_NODE) continue;
        unsigned char *dst[2] = {S, tm->weight > 0 ? Sw : NULL};
        for (int d = 0; d < 2 && dst[d]; d++) {
            if (tm->ncost_rows == 0) memset(dst[d], 1, (size_t)np * np);
            for (int q = 0; q < tm->ncost_rows; q++) {
                const int *vr = rowvars + (size_t)tm->cost_rows[q] * np;
                int nr = nrv[tm->cost_rows[q]];
                for (int a = 0; a < nr; a++)
                    for (int b = 0; b < nr; b++)
                        dst[d][(size_t)vr[a] * np + vr[b]] = 1;
            }
        }
    }

    /* colouring, largest degree first */
    for (int a = 0; a < np; a++) {
        order[a] = a;
        for (int b = 0; b < np; b++)
            deg[a] += S[(size_t)a * np + b];
    }
    g_deg = deg;
    qsort(order, (size_t)np, sizeof(int), by_degree);
    h->ncolour = colour_symmetric(S, np, order, deg, best, count, mem, nmem);
    h->col_start = calloc((size_t)h->ncolour + 2, sizeof(int));
    h->col_var = malloc(((size_t)np + 1) * sizeof(int));
    if (!h->col_start || !h->col_var) goto out;
    for (int a = 0; a < np; a++)
        if (best[a] >= 0) h->col_start[best[a] + 1]++;
    for (int c = 0; c < h->ncolour; c++)
        h->col_start[c + 1] += h->col_start[c];
    {
        int *fill = calloc((size_t)h->ncolour + 1, sizeof(int));
        if (!fill) goto out;
        for (int a = 0; a < np; a++)
            if (best[a] >= 0) h->col_var[h->col_start[best[a]] + fill[best[a]]++] = a;
        free(fill);
    }
    memcpy(S, Sw, (size_t)np * np); /* from here on: the pattern */

    /* H_p entries: the FD pattern's lower triangle plus the full diagonal */
    h->pnnz = 0;
    for (int b = 0; b < np; b++)
        for (int a = b; a < np; a++)
            pidx[(size_t)a * np + b] = (S[(size_t)a * np + b] || a == b) ? h->pnnz++ : -1;
    h->pdiag = malloc((size_t)np * sizeof(int));
    if (!h->pdiag) goto out;
    for (int a = 0; a < np; a++)
        h->pdiag[a] = pidx[(size_t)a * np + a];

    /* recovery of every FD entry (a >= b) */
    int nfd = 0;
    for (int b = 0; b < np; b++)
        for (int a = b; a < np; a++)
            nfd += S[(size_t)a * np + b];
    h->nrec = nfd;
    h->rec_start = calloc((size_t)h->ncolour + 2, sizeof(int));
    h->rec_entry = malloc(((size_t)nfd + 1) * sizeof(int));
    h->rec_row = malloc(((size_t)nfd + 1) * sizeof(int));
    h->rec_var = malloc(((size_t)nfd + 1) * sizeof(int));
    int *rc_col = malloc(((size_t)nfd + 1) * sizeof(int));
    if (!h->rec_start || !h->rec_entry || !h->rec_row || !h->rec_var || !rc_col) {
        free(rc_col);
        goto out;
    }
    {
        int q = 0;
        for (int b = 0; b < np; b++)
            for (int a = b; a < np; a++) {
                if (!S[(size_t)a * np + b]) continue;
                /* from column b at row a when b is the only column of its colour there, else
                 * from column a at row b (the colouring guarantees one of them) */
                int cv = b, rw = a;
                if (count[(size_t)best[b] * np + a] != 1) {
                    cv = a, rw = b;
                    h->nsym++;
                    if (count[(size_t)best[a] * np + b] != 1) {
                        free(rc_col);
                        rc = LO_EINTERNAL;
                        goto out;
                    }
                }
                h->rec_entry[q] = pidx[(size_t)a * np + b];
                h->rec_row[q] = rw;
                h->rec_var[q] = cv;
                rc_col[q] = best[cv];
                h->rec_start[best[cv] + 1]++;
                q++;
            }
        for (int c = 0; c < h->ncolour; c++)
            h->rec_start[c + 1] += h->rec_start[c];
        /* sort by colour (counting sort into fresh arrays) */
        int *e2 = malloc(((size_t)nfd + 1) * sizeof(int)), *r2 = malloc(((size_t)nfd + 1) * sizeof(int));
        int *v2 = malloc(((size_t)nfd + 1) * sizeof(int));
        int *fill = calloc((size_t)h->ncolour + 1, sizeof(int));
        if (!e2 || !r2 || !v2 || !fill) {
            free(e2), free(r2), free(v2), free(fill), free(rc_col);
            goto out;
        }
        for (int k = 0; k < nfd; k++) {
            int d = h->rec_start[rc_col[k]] + fill[rc_col[k]]++;
            e2[d] = h->rec_entry[k], r2[d] = h->rec_row[k], v2[d] = h->rec_var[k];
        }
        free(h->rec_entry), free(h->rec_row), free(h->rec_var), free(fill), free(rc_col);
        h->rec_entry = e2, h->rec_row = r2, h->rec_var = v2;
    }

    /* NLP blocks: what the intervals' H_p entries reach, plus every diagonal */
    for (size_t k = 0; k < (size_t)nv * nv; k++)
        Dm[k] = Om[k] = 0;
    for (int v = 0; v < nv; v++)
        Dm[(size_t)v * nv + v] = Om[(size_t)v * nv + v] = 1;
    h->nsc = point_terms(o, pidx, np, o->cx, 0, NULL, NULL);
    terms = malloc(((size_t)h->nsc + 1) * sizeof(hterm));
    h->sc_src = malloc(((size_t)h->nsc + 1) * sizeof(int));
    h->sc_pos = malloc(((size_t)h->nsc + 1) * sizeof(int));
    h->sc_kind = malloc((size_t)h->nsc + 1);
    h->sc_pow = malloc((size_t)h->nsc + 1);
    h->sc_c0 = malloc(((size_t)h->nsc + 1) * sizeof(double));
    if (!terms || !h->sc_src || !h->sc_pos || !h->sc_kind || !h->sc_pow || !h->sc_c0) goto out;
    point_terms(o, pidx, np, o->cx, 0, NULL, terms);
    for (int q = 0; q < h->nsc; q++)
        (terms[q].kind == 2 ? Om : Dm)[(size_t)terms[q].r * nv + terms[q].c] = 1;
    /* number the blocks' entries (column-major, lower triangle for D) */
    h->nD = h->nO = 0;
    for (int c = 0; c < nv; c++)
        for (int r = 0; r < nv; r++) {
            size_t k = (size_t)r * nv + c;
            Dm[k] = (r >= c && Dm[k]) ? h->nD++ : -1;
            Om[k] = Om[k] ? h->nO++ : -1;
        }
    h->d_r = malloc(((size_t)h->nD + 1) * sizeof(int));
    h->d_c = malloc(((size_t)h->nD + 1) * sizeof(int));
    h->o_r = malloc(((size_t)h->nO + 1) * sizeof(int));
    h->o_c = malloc(((size_t)h->nO + 1) * sizeof(int));
    h->ddiag = malloc((size_t)nv * sizeof(int));
    h->odiag = malloc((size_t)nv * sizeof(int));
    if (!h->d_r || !h->d_c || !h->o_r || !h->o_c || !h->ddiag || !h->odiag) goto out;
    for (int c = 0; c < nv; c++)
        for (int r = 0; r < nv; r++) {
            size_t k = (size_t)r * nv + c;
            if (Dm[k] >= 0) h->d_r[Dm[k]] = r, h->d_c[Dm[k]] = c;
            if (Om[k] >= 0) h->o_r[Om[k]] = r, h->o_c[Om[k]] = c;
        }
    for (int v = 0; v < nv; v++) {
        h->ddiag[v] = Dm[(size_t)v * nv + v];
        h->odiag[v] = Om[(size_t)v * nv + v];
    }
    for (int q = 0; q < h->nsc; q++) {
        h->sc_src[q] = terms[q].src;
        h->sc_pos[q] = (terms[q].kind == 2 ? Om : Dm)[(size_t)terms[q].r * nv + terms[q].c];
        h->sc_kind[q] = (unsigned char)terms[q].kind;
        h->sc_pow[q] = (unsigned char)terms[q].pow;
        h->sc_c0[q] = terms[q].c0;
    }
    if ((rc = initial_block(o, h, pidx, S, rowvars, nrv, Dm)) != 0) goto out;
    rc = LO_ENOMEM;

    /* work arrays */
    h->p = calloc((size_t)np, sizeof(double));
    h->pp = calloc((size_t)np, sizeof(double));
    h->g0 = calloc((size_t)np, sizeof(double));
    h->g1 = calloc((size_t)np, sizeof(double));
    h->g2 = calloc((size_t)np, sizeof(double));
    h->eps = calloc((size_t)np, sizeof(double));
    h->hp = calloc((size_t)h->pnnz + 1, sizeof(double));
    h->rv = calloc(LO_OCP_MAX_RESIDUALS, sizeof(double));
    h->rg = calloc((size_t)LO_OCP_MAX_RESIDUALS * np, sizeof(double));
    h->rnz = malloc((size_t)np * sizeof(int));
    if (!h->rv || !h->rg || !h->rnz) goto out;
    h->jx = calloc((size_t)pat[0]->nnz + 1, sizeof(double));
    h->jxd = calloc((size_t)pat[1]->nnz + 1, sizeof(double));
    h->ju = calloc((size_t)pat[2]->nnz + 1, sizeof(double));
    if (!h->p || !h->pp || !h->g0 || !h->g1 || !h->g2 || !h->eps || !h->hp || !h->jx ||
        !h->jxd || !h->ju)
        goto out;
    h->pidx = pidx; /* kept */
    pidx = NULL;
    o->hess = h;
    h = NULL;
    rc = 0;
out:
    lo_ocp_hess_free(h);
    free(S), free(Sw), free(count), free(mem), free(nmem), free(rowvars), free(nrv), free(deg);
    free(order), free(best), free(pidx), free(Dm), free(Om), free(terms);
    return rc;
}

static int hess_ready(lo_ocp *o)
{
    return o->hess ? 0 : hess_build(o, NULL);
}

int lo_ocp_hess_prepare(lo_ocp *o, const double *z, lo_error *err)
{
    if (o->hess) return 0;
    int rc = hess_build(o, z);
    if (rc == LO_ENOMEM) return lo_error_set(err, rc, "", "out of memory for the Hessian");
    if (rc) return lo_error_set(err, rc, "", "the Hessian's colouring failed (internal error)");
    return 0;
}

int lo_ocp_hess_set_fd(lo_ocp *o, enum lo_hess_fd fd)
{
    if (fd != LO_HESS_FORWARD && fd != LO_HESS_CENTRAL) return LO_EINVAL;
    o->hess_central = fd == LO_HESS_CENTRAL;
    if (o->hess) o->hess->central = o->hess_central;
    return 0;
}

int lo_ocp_hess_set_node_cost(lo_ocp *o, enum lo_hess_node mode)
{
    if (mode != LO_HESS_NODE_EXACT && mode != LO_HESS_NODE_GAUSS_NEWTON) return LO_EINVAL;
    o->hess_gn = mode == LO_HESS_NODE_GAUSS_NEWTON;
    return 0;
}

int lo_ocp_set_node_cost_residuals(lo_ocp *o, int term, int nres, lo_node_residual_fn fn,
                                   lo_error *err)
{
    if (term < 0 || term >= o->nterms || o->terms[term].kind != TERM_NODE)
        return lo_error_set(err, LO_EINVAL, "", "term %d is not a node cost", term);
    if (!fn || nres < 1 || nres > LO_OCP_MAX_RESIDUALS)
        return lo_error_set(err, LO_EINVAL, "", "node cost %s: a residual function and 1..%d "
                            "residuals are needed, not %d", o->terms[term].name,
                            LO_OCP_MAX_RESIDUALS, nres);
    o->terms[term].res = fn;
    o->terms[term].nres = nres;
    return 0;
}

int lo_ocp_hess_nnz(lo_ocp *o)
{
    int rc = hess_ready(o);
    if (rc) return rc;
    return o->n * o->hess->nD + (o->n - 1) * o->hess->nO;
}

static size_t d_base(const struct ocp_hess *h, int k)
{
    return (size_t)k * (size_t)(h->nD + h->nO);
}
static size_t o_base(const struct ocp_hess *h, int i)
{
    return d_base(h, i) - (size_t)h->nO;
}

void lo_ocp_hess_structure(lo_ocp *o, int *rows, int *cols)
{
    if (hess_ready(o)) return;
    const struct ocp_hess *h = o->hess;
    for (int k = 0; k < o->n; k++) {
        size_t b = d_base(h, k);
        int z0 = k * o->nv;
        for (int e = 0; e < h->nD; e++)
            rows[b + e] = z0 + h->d_r[e], cols[b + e] = z0 + h->d_c[e];
        if (k == 0) continue;
        b = o_base(h, k);
        for (int e = 0; e < h->nO; e++)
            rows[b + e] = z0 + h->o_r[e], cols[b + e] = z0 - o->nv + h->o_c[e];
    }
}

int lo_ocp_hess_info_get(lo_ocp *o, lo_ocp_hess_info *info)
{
    int rc = hess_ready(o);
    if (rc) return rc;
    const struct ocp_hess *h = o->hess;
    info->np = h->np;
    info->point_nnz = h->pnnz;
    info->colours = h->ncolour;
    info->symmetric = h->nsym;
    info->probed = h->probed;
    info->node_nnz = h->nD;
    info->coupling_nnz = h->nO;
    info->nnz = o->n * h->nD + (o->n - 1) * h->nO;
    return 0;
}

/* ---- evaluation ---- */

/* G(p) = J(p)^T lam + cs grad g(p) over the node-cost terms (cs[k] their factors). */
static int grad_lag(lo_ocp *o, struct ocp_hess *h, const double *p, double tc, const double *lam,
                    const double *cs, double *G)
{
    int nx = o->nx, np = h->np;
    const lo_sparse_pattern *jx = o->dae.jx, *jxd = o->dae.jxdot, *ju = o->dae.ju;
    int rc = o->dae.eval(o->dae.ctx, p, p + nx, p + 2 * nx, h->fb, h->jx, h->jxd, h->ju);
    if (rc) return rc;
    memset(G, 0, (size_t)np * sizeof(double));
    for (int k = 0; k < jx->nnz; k++)
        G[jx->col[k]] += lam[jx->row[k]] * h->jx[k];
    for (int k = 0; k < jxd->nnz; k++)
        G[nx + jxd->col[k]] += lam[jxd->row[k]] * h->jxd[k];
    for (int k = 0; k < ju->nnz; k++)
        G[2 * nx + ju->col[k]] += lam[ju->row[k]] * h->ju[k];
    for (int k = 0; k < o->nterms; k++) {
        if (!(cs[k] != 0)) continue;
        ocp_term *tm = &o->terms[k];
        double g;
        memset(o->cgx, 0, (size_t)nx * sizeof(double));
        memset(o->cgxd, 0, (size_t)nx * sizeof(double));
        memset(o->cgu, 0, (size_t)o->nu * sizeof(double));
        rc = tm->g(tm->gctx, tc, p, p + nx, p + 2 * nx, &g, o->cgx, o->cgxd, o->cgu);
        if (rc) return rc;
        for (int v = 0; v < nx; v++) {
            G[v] += cs[k] * o->cgx[v];
            G[nx + v] += cs[k] * o->cgxd[v];
        }
        for (int j = 0; j < o->nu; j++)
            G[2 * nx + j] += cs[k] * o->cgu[j];
    }
    for (int a = 0; a < np; a++)
        if (!isfinite(G[a])) return LO_EDOMAIN;
    return 0;
}

/* H_p of interval i into h->hp (FD entries only; the diagonal entries the FD does not cover are
 * zeroed). */
static int interval_fd(lo_ocp *o, struct ocp_hess *h, double tc, const double *lam,
                       const double *cs)
{
    int np = h->np, rc;
    double step = h->central ? HESS_EPS_CENTRAL : HESS_EPS_FORWARD;
    for (int a = 0; a < np; a++)
        h->eps[a] = step * (1.0 + fabs(h->p[a]));
    if (!h->central && (rc = grad_lag(o, h, h->p, tc, lam, cs, h->g0))) return rc;
    for (int c = 0; c < h->ncolour; c++) {
        const int *cv = h->col_var + h->col_start[c];
        int ncv = h->col_start[c + 1] - h->col_start[c];
        double sgn = 1.0;
        memcpy(h->pp, h->p, (size_t)np * sizeof(double));
        for (int q = 0; q < ncv; q++)
            h->pp[cv[q]] += h->eps[cv[q]];
        rc = grad_lag(o, h, h->pp, tc, lam, cs, h->g1);
        double *lo = h->central ? h->g2 : h->g0, div = h->central ? 2.0 : 1.0;
        if (h->central && rc == 0) {
            for (int q = 0; q < ncv; q++)
                h->pp[cv[q]] = h->p[cv[q]] - h->eps[cv[q]];
            rc = grad_lag(o, h, h->pp, tc, lam, cs, h->g2);
        }
        if (rc == LO_EDOMAIN && !h->central) {
            /* the forward point is out of the model's domain: step backwards instead */
            for (int q = 0; q < ncv; q++)
                h->pp[cv[q]] = h->p[cv[q]] - h->eps[cv[q]];
            rc = grad_lag(o, h, h->pp, tc, lam, cs, h->g1);
            sgn = -1.0;
        }
        if (rc) return rc;
        for (int k = h->rec_start[c]; k < h->rec_start[c + 1]; k++) {
            int r = h->rec_row[k];
            h->hp[h->rec_entry[k]] = sgn * (h->g1[r] - lo[r]) / (div * h->eps[h->rec_var[k]]);
        }
    }
    return 0;
}

/* Residual k's derivative along entry a of p = (x, xdot, u), from the residual function's three
 * row blocks gx[nr * nx], gxd[nr * nx], gu[nr * nu]. */
static double residual_grad(const double *gx, const double *gxd, const double *gu, int nx, int nu,
                            int k, int a)
{
    return a < nx ? gx[k * nx + a] : a < 2 * nx ? gxd[k * nx + a - nx] : gu[k * nu + a - 2 * nx];
}

/* H_p += cs sum_k grad r_k grad r_k^T for a node cost in residual form, at h->p (the
 * Gauss-Newton Hessian of cs 1/2 sum r_k^2). Every product entry lies in the declared rows'
 * structural product, hence in the pattern; one outside it is an internal error. */
static int gauss_newton(lo_ocp *o, struct ocp_hess *h, double tc, const ocp_term *tm, double cs)
{
    int nx = o->nx, nu = o->nu, np = h->np, nr = tm->nres;
    double *gx = h->rg, *gxd = h->rg + (size_t)nr * nx, *gu = h->rg + (size_t)2 * nr * nx;
    memset(h->rg, 0, (size_t)nr * np * sizeof(double));
    int rc = tm->res(tm->gctx, tc, h->p, h->p + nx, h->p + 2 * nx, h->rv, gx, gxd, gu);
    if (rc) return rc;
    for (int k = 0; k < nr; k++) {
        /* residual k's gradient over p = (x, xdot, u), its nonzeros */
        int nz = 0;
        for (int a = 0; a < np; a++) {
            double v = residual_grad(gx, gxd, gu, nx, nu, k, a);
            if (!isfinite(v)) return LO_EDOMAIN;
            if (v != 0) h->rnz[nz++] = a;
        }
        for (int q = 0; q < nz; q++) {
            int a = h->rnz[q];
            double va = residual_grad(gx, gxd, gu, nx, nu, k, a);
            for (int s = 0; s <= q; s++) {
                int b = h->rnz[s];
                double vb = residual_grad(gx, gxd, gu, nx, nu, k, b);
                int e = h->pidx[(size_t)a * np + b]; /* a >= b: rnz is increasing */
                if (e < 0) return LO_EINTERNAL;
                h->hp[e] += cs * va * vb;
            }
        }
    }
    return 0;
}

int lo_ocp_eval_hessian(lo_ocp *o, const double *z, double sigma, const double *lambda,
                        double *values)
{
    double t0 = lo_mono();
    int rc = hess_ready(o);
    if (rc) return rc;
    struct ocp_hess *h = o->hess;
    int n = o->n, nx = o->nx;
    size_t nnz = (size_t)n * h->nD + (size_t)(n - 1) * h->nO;
    memset(values, 0, nnz * sizeof(double));
    double cs[LO_OCP_MAX_TERMS], gs[LO_OCP_MAX_TERMS];
    for (int i = 1; i < n && !rc; i++) {
        double tc = lo_ocp_colloc_point(o, z, i), hi = o->h[i], ih = 1.0 / hi;
        memcpy(h->p, o->pc, (size_t)nx * sizeof(double));
        memcpy(h->p + nx, o->xdc, (size_t)nx * sizeof(double));
        memcpy(h->p + 2 * nx, o->pc + nx, (size_t)o->nu * sizeof(double));
        /* multipliers of the scaled rows -> of the DAE residuals (ocp.h, Scaling) */
        const double *lam_row = lambda + (size_t)(i - 1) * o->nf;
        double *lam = o->lam_s;
        int any = 0;
        for (int r = 0; r < o->nf; r++) {
            lam[r] = lam_row[r] * o->row_inv[r];
            any |= lam[r] != 0.0;
        }
        for (int k = 0; k < o->nterms; k++) {
            ocp_term *tm = &o->terms[k];
            cs[k] = 0.0;
            gs[k] = 0.0;
            if (tm->kind == TERM_NODE && tm->weight > 0 && tm->wq[i] > 0 && sigma != 0) {
                cs[k] = sigma * tm->weight * tm->scale * tm->wq[i];
                if (o->hess_gn && tm->res) {
                    gs[k] = cs[k]; /* not differenced: its Gauss-Newton product below */
                    cs[k] = 0.0;
                } else {
                    any = 1;
                }
            }
        }
        memset(h->hp, 0, (size_t)h->pnnz * sizeof(double));
        if (any && (rc = interval_fd(o, h, tc, lam, cs))) break;
        for (int k = 0; k < o->nterms && !rc; k++)
            if (gs[k] != 0) rc = gauss_newton(o, h, tc, &o->terms[k], gs[k]);
        if (rc) break;
        /* the constant Hessians of the quadratic terms, diagonal in p */
        for (int k = 0; k < o->nterms && sigma != 0; k++) {
            ocp_term *tm = &o->terms[k];
            if (!(tm->weight > 0)) continue;
            double ws = sigma * tm->weight * tm->scale;
            if (tm->kind == TERM_TRACK)
                for (int s = 0; s < tm->nv; s++)
                    h->hp[h->pdiag[p_of_var(o, tm->vars[s])]] += 2.0 * ws * hi * tm->isigma2[s];
            else if (tm->kind == TERM_EFFORT)
                for (int s = 0; s < tm->nv; s++)
                    h->hp[h->pdiag[p_of_var(o, tm->vars[s])]] += 2.0 * ws * hi;
            else if (tm->kind == TERM_REG_XDOT)
                for (int s = 0; s < tm->nv; s++)
                    h->hp[h->pdiag[nx + tm->vars[s]]] += 2.0 * ws * hi;
        }
        /* chain rule to the nodes */
        double ihp[3] = {1.0, ih, ih * ih};
        double *blk[3] = {values + d_base(h, i - 1), values + d_base(h, i), values + o_base(h, i)};
        for (int s = 0; s < h->nsc; s++)
            blk[h->sc_kind[s]][h->sc_pos[s]] += h->sc_c0[s] * ihp[h->sc_pow[s]] * h->hp[h->sc_src[s]];
    }
    /* node 0's envelope rows: their multipliers only (no objective term lives there), the
     * same differences at each of node 0's two points (lower: rows (n-1) nf + k, upper:
     * + n0), the (x_0, u_0) block scattered into D_0 */
    for (int side = 0; side < 2 && !rc && h->nsc0 > 0; side++) {
        double t0p = lo_ocp_initial_point(o, z, side);
        memcpy(h->p, o->pc, (size_t)nx * sizeof(double));
        memcpy(h->p + nx, o->xdc, (size_t)nx * sizeof(double));
        memcpy(h->p + 2 * nx, o->pc + nx, (size_t)o->nu * sizeof(double));
        const double *lam_row = lambda + (size_t)(n - 1) * o->nf + (size_t)side * o->n0;
        double *lam = o->lam_s;
        int any = 0;
        memset(lam, 0, (size_t)o->nf * sizeof(double));
        for (int k = 0; k < o->n0; k++) {
            int r = o->rows0[k];
            lam[r] = lam_row[k] * o->row_inv[r];
            any |= lam[r] != 0.0;
        }
        if (!any) continue;
        for (int k = 0; k < o->nterms; k++)
            cs[k] = 0.0;
        memset(h->hp, 0, (size_t)h->pnnz * sizeof(double));
        rc = interval_fd(o, h, t0p, lam, cs);
        double *d0 = values + d_base(h, 0);
        for (int s = 0; s < h->nsc0 && !rc; s++)
            d0[h->sc0_pos[s]] += h->sc0_c0[s] * h->hp[h->sc0_src[s]];
    }
    /* du regularisation: w s sum (u_i - u_{i-1})^2, between the nodes directly */
    for (int k = 0; k < o->nterms && !rc && sigma != 0; k++) {
        ocp_term *tm = &o->terms[k];
        if (tm->kind != TERM_REG_DU || !(tm->weight > 0)) continue;
        double c2 = 2.0 * sigma * tm->weight * tm->scale;
        for (int i = 1; i < n; i++)
            for (int s = 0; s < tm->nv; s++) {
                int v = nx + tm->vars[s];
                values[d_base(h, i) + h->ddiag[v]] += c2;
                values[d_base(h, i - 1) + h->ddiag[v]] += c2;
                values[o_base(h, i) + h->odiag[v]] -= c2;
            }
    }
    o->stats.n_hess++;
    double dt = lo_mono() - t0;
    o->stats.seconds += dt;
    o->stats.hess_seconds += dt;
    if (rc == LO_EDOMAIN) o->stats.n_domain_errors++;
    return rc;
}
