/*
 * ocp.h: optimal control of an implicit DAE by direct collocation (Heinrich et al. 2020,
 * section 2.3; DESIGN.md section 5), the problem half. The solver half is ipopt_adapter.h.
 *
 * The dynamics are any implicit DAE f(x, xdot, u) = 0 (nf residuals, nx states, nu controls)
 * given by an lo_dae: an evaluation callback with the exact sparse Jacobians df/dx, df/dxdot,
 * df/du in fixed lo_sparse_pattern form. The skier (core/model.h) is one such DAE
 * (lo_ocp_dae_from_model), the test problems of testproblems.h are others.
 *
 * Transcription. Nodes t_0 < t_1 < ... < t_{N-1}; interval i = [t_{i-1}, t_i], h_i = t_i - t_{i-1},
 * i = 1..N-1. NLP variables z = [x_0, u_0, x_1, u_1, ...], nv = nx + nu per node, so the "variable
 * index" v of a node means a state for v < nx and control v - nx otherwise. Every interval has one
 * collocation point where the dynamics are imposed and every integrand is evaluated:
 *   backward Euler (default): x_c = x_i,              u_c = u_i,              t_c = t_i
 *   midpoint:                 x_c = (x_{i-1}+x_i)/2,  u_c = (u_{i-1}+u_i)/2,  t_c = (t_{i-1}+t_i)/2
 * and in both xdot_c = (x_i - x_{i-1})/h_i. Constraints: f(x_c, xdot_c, u_c) = 0 for i = 1..N-1,
 * row (i-1) nf + r for residual r; then, when declared (lo_ocp_set_initial_rows), two inequality
 * rows per chosen residual at node 0, rows (N-1) nf + k and (N-1) nf + n0 + k (see "Node 0"
 * below). With backward Euler and no initial rows on u, u_0 enters neither constraints nor
 * objective (it is reported but meaningless; lo_ocp_controls_at_node0); the caller may fix it.
 *
 * Node 0. The intervals' constraints reach x_0 only through interval 1's difference quotient,
 * so a state whose value at node 0 neither a bound nor an initial condition fixes is free there:
 * for the skier the muscles' fibre lengths (the default 60-node baseline had 60 kN of iliopsoas
 * force at node 0, data/STUDY.md "Node 0's muscle states"). A free initial value is right for a
 * state of an ODE: lce_0 and a_0 are initial conditions. What is wrong is an initial state no
 * trajectory of the implicit equation can start from: f_r(x_0, xdot, u_0) = 0 solvable by no
 * derivative the model allows. lo_ocp_set_initial_rows(rows, xdot_lo, xdot_hi) asks for each
 * declared row r that such a derivative exists in the box [xdot_lo, xdot_hi]:
 *   f_r(x_0, xdot_lo, u_0) >= 0   and   f_r(x_0, xdot_hi, u_0) <= 0,
 * which for a row non-increasing in xdot over the box is exactly "some xdot in the box solves
 * f_r = 0 at node 0" (intermediate values). Both rows involve node 0 only (no x_1, no 1/h), are
 * inactive for any consistent initial state and, when active, bound node 0's state by the
 * model's own envelope. Contract: each declared row is non-increasing in xdot over the box (only
 * its own derivative components matter; the rest of xdot_lo/hi is what the point carries and
 * should be values the row ignores); bounds are [0, inf) and (-inf, 0] in the row's scaled
 * units (row scaling is positive, so the bounds hold). For the skier the rows are the 16
 * contraction rows g = F_SEE - a F1(lce) F2(lcedot) - d lcedot - F_PEE, dg/dlcedot =
 * -a F1 F2' - d < 0, with lcedot in [-vmax, vmax] (lo_ocp_model_initial_envelope; F2(-vmax) =
 * 0): node 0's F_SEE - F_PEE lies in [-d vmax, a F1(lce) F2(vmax) + d vmax] [Fmax], what the
 * force-velocity curve can make at the fastest shortening and lengthening.
 *
 * An earlier form imposed the rows as equations at (x_0, (x_1 - x_0)/h_1, u_0), node 0 sharing
 * interval 1's difference quotient. That row differs from interval 1's own by O(h_1) (the same
 * xdot, states O(h_1) apart): a near-duplicate that decides lce_0, an initial condition, by an
 * O(h) difference. The envelope has no such row and decides nothing while the state is
 * consistent. (Both make the 120-node fine solve 2.5-4 times slower than a free node 0; the
 * same rows with a box too wide to bind cost nothing, so the cost is node 0's muscle state
 * being bounded where the optimum presses on it, not the rows' form: data/STUDY.md.) The
 * activation rows are not declared: a_0 in [0, 1] is an initial condition, and u_0 stays
 * meaningless with backward Euler.
 *
 * What a user sees, when the job asks for it (the skier's runner declares the rows only with
 * constraints.initial_muscle_envelope, off by default: data/STUDY.md "Node 0's muscle states"
 * measures what it costs): node 0's muscle forces lie within the force-velocity envelope (to the
 * constraint tolerance). The multipliers of node 0's rows are the last 2 n0 of lambda (lower
 * points, then upper ones; near 0 when inactive), so a stored lambda of another layout must not
 * be handed to this problem (api/runner.c checks the layout, result files store it as
 * multipliers.initial_envelope_rows).
 *
 * Quadrature, consistent with the scheme: integral g dt ~ sum_i h_i g(point c of interval i)
 * (rectangle rule on nodes 1..N-1 for backward Euler, midpoint rule for midpoint); a term with a
 * time window [ta, tb] weights interval i by the length of its overlap with the window instead of
 * h_i, so the discrete integral varies continuously with the window. Tracking data given per node
 * is taken at node i (backward Euler) or averaged over nodes i-1, i (midpoint).
 *
 * Objective terms (each with a weight w >= 0, reported separately, exact gradients):
 *   tracking  w/(ns T) sum_s integral ((z_{v_s} - d_s(t))/sigma_s)^2 dt      paper eq. 4
 *   effort    w/(ne T) sum_j integral z_{v_j}^2 dt                          paper eq. 5
 *   node cost w integral_{ta}^{tb} g(t, x, xdot, u) dt, g from a callback    paper eq. 10 (J_acl)
 *   regularisation, kind LO_REG_DU:   w/(nr (N-1)) sum_i sum_j (u_{i,j} - u_{i-1,j})^2
 *                   kind LO_REG_XDOT: w/(nr T) sum_j integral xdot_{v_j}^2 dt
 * with T = t_{N-1} - t_0. The total objective is the sum of the weighted terms.
 *
 * Ownership: lo_ocp_create copies the grid, the data and the index lists; the lo_dae's callback
 * context, patterns and names are borrowed and must outlive the lo_ocp. All work arrays are
 * allocated at create, so evaluation never allocates. One lo_ocp is not for two threads.
 */
#ifndef LO_OCP_H
#define LO_OCP_H

#include <stddef.h>

#include "lo_error.h"
#include "lo_sparse.h"

/* Hard limits (every size from outside is checked against them). */
#define LO_OCP_MAX_NODES     4000 /* grid nodes */
#define LO_OCP_MAX_DIM       1000 /* nx, nu, nf */
#define LO_OCP_MAX_TERMS     8    /* objective terms */
#define LO_OCP_TERM_NAME_MAX 32   /* bytes incl. NUL */
#define LO_OCP_NAME_MAX      96   /* bytes of a state/control/row name incl. NUL */

/* Evaluates f(x, xdot, u) (nf values) and, where the pointers are not NULL, the values of the
 * three Jacobians in the order of the dae's patterns. Must not allocate. Returns 0, LO_EDOMAIN
 * for a recoverable failure (non-finite value, out of domain: the optimiser steps back), or
 * another negative code for a fatal one. */
typedef int (*lo_dae_eval_fn)(void *ctx, const double *x, const double *xdot, const double *u,
                              double *f, double *jx, double *jxdot, double *ju);
/* Writes the name of residual row r (0..nf-1) or of variable v (0..nx+nu-1: states, then
 * controls) into buf (size len, always NUL-terminated), e.g. "multibody/knee_angle_r",
 * "u/vasti_r". */
typedef void (*lo_dae_name_fn)(void *ctx, int index, char *buf, size_t len);
/* Writes the nominal size of every residual row, row[nf] in the row's own units (> 0, finite;
 * e.g. the body weight for a force row), and of every variable, var[nx + nu] in its units (its
 * typical range). See "Scaling" below. */
typedef void (*lo_dae_nominal_fn)(void *ctx, double *row, double *var);

typedef struct lo_dae {
    int nx, nu, nf;                 /* states, controls, residuals */
    lo_dae_eval_fn eval;            /* required */
    void *ctx;                      /* passed to eval and the name functions (borrowed) */
    const lo_sparse_pattern *jx;    /* df/dx: nf x nx (borrowed) */
    const lo_sparse_pattern *jxdot; /* df/dxdot: nf x nx (borrowed) */
    const lo_sparse_pattern *ju;    /* df/du: nf x nu (borrowed) */
    lo_dae_name_fn row_name;        /* may be NULL: "row <r>" */
    lo_dae_name_fn var_name;        /* may be NULL: "x[<k>]", "u[<j>]" */
    lo_dae_nominal_fn nominal;      /* may be NULL: every row and variable has nominal size 1 */
} lo_dae;

struct lo_model;
/* Fills dae with the skier model (core/model.h) as a DAE: nx = LO_NX, nu = LO_NU, nf = LO_NX,
 * ctx = m (borrowed), row names "kinematics/<coord>", "multibody/<coord>",
 * "activation/<muscle>", "contraction/<muscle>", variable names lo_state_name() and
 * "u/<muscle>". Defined in ocp_model.c. */
int lo_ocp_dae_from_model(struct lo_model *m, lo_dae *dae, lo_error *err);
/* The skier's node-0 envelope (lo_ocp_set_initial_rows, "Node 0" above): every row of kind
 * contraction (model_names.h, lo_row_kind), in row order, with xdot_lo/xdot_hi [LO_NX] 0 except
 * lcedot = -vmax / +vmax [Lceopt/s] (the model's muscle_shared.vmax; lce is in Lceopt). Writes at
 * most cap indices into rows; returns how many there are (16), or a negative error when m has
 * no parameters. */
int lo_ocp_model_initial_envelope(const struct lo_model *m, int *rows, double *xdot_lo,
                                  double *xdot_hi, int cap);

enum lo_ocp_scheme { LO_SCHEME_BACKWARD_EULER = 0, LO_SCHEME_MIDPOINT = 1 };

/* Time grids. t receives n node times [s]. Uniform: t_k = t0 + k (t1 - t0)/(n - 1). Refined:
 * the node density is `factor` times higher inside [ta, tb] (e.g. around touchdown) than
 * outside, with nodes placed by inverting the cumulative density (piecewise linear), so t_0 = t0,
 * t_{n-1} = t1, steps change only at the window edges; factor 1 gives the uniform grid. Both
 * return LO_EINVAL for n < 2, n > LO_OCP_MAX_NODES, t1 <= t0, factor < 1 or > 100. */
int lo_ocp_grid_uniform(double t0, double t1, int n, double *t, lo_error *err);
int lo_ocp_grid_refined(double t0, double t1, int n, double ta, double tb, double factor, double *t,
                        lo_error *err);

typedef struct lo_ocp lo_ocp;

/* Builds a problem over dae on node times t[0..n-1] (strictly increasing; copied). All bounds
 * start at -inf..+inf and no terms are present. *out is new (lo_ocp_destroy). */
int lo_ocp_create(const lo_dae *dae, int n, const double *t, enum lo_ocp_scheme scheme,
                  lo_ocp **out, lo_error *err);
void lo_ocp_destroy(lo_ocp *ocp); /* NULL is a no-op */

int lo_ocp_nodes(const lo_ocp *ocp);
const double *lo_ocp_times(const lo_ocp *ocp); /* [n] borrowed */
const lo_dae *lo_ocp_dae(const lo_ocp *ocp);   /* borrowed copy of the dae struct */
enum lo_ocp_scheme lo_ocp_scheme_of(const lo_ocp *ocp);
int lo_ocp_nvar(const lo_ocp *ocp); /* n (nx + nu) */
int lo_ocp_ncon(const lo_ocp *ocp); /* (n - 1) nf + 2 n0 */

/* Imposes node 0's envelope ("Node 0" above) for the DAE rows rows[nrows] (distinct, 0..nf-1;
 * each non-increasing in xdot over [xdot_lo, xdot_hi], [nx] each, finite, lo <= hi): NLP rows
 * (n - 1) nf + k, f at (x_0, xdot_lo, u_0) in [0, inf), and (n - 1) nf + nrows + k, f at
 * (x_0, xdot_hi, u_0) in (-inf, 0], in the order given; nrows = 0 removes them. Copies its
 * arguments; drops the Hessian's pattern (rebuilt at the next lo_ocp_hess_* call). Call before
 * a solve: it changes ncon, the bounds and the Jacobian's pattern. 0 or LO_EINVAL naming the row
 * or the state. */
int lo_ocp_set_initial_rows(lo_ocp *ocp, int nrows, const int *rows, const double *xdot_lo,
                            const double *xdot_hi, lo_error *err);
/* The number n0 of DAE rows with a node-0 envelope (2 n0 NLP rows), and (rows not NULL) the
 * rows (borrowed, NULL when none). */
int lo_ocp_initial_rows(const lo_ocp *ocp, const int **rows);
/* Lower and upper bounds of every constraint row [ncon] (borrowed, scaled row units): 0 and 0
 * on the intervals' rows, [0, inf) and (-inf, 0] on node 0's envelope rows. */
const double *lo_ocp_con_lower(const lo_ocp *ocp);
const double *lo_ocp_con_upper(const lo_ocp *ocp);
/* The DAE residual (0..nf-1) of NLP constraint row `row`, or -1 out of range. */
int lo_ocp_row_dae(const lo_ocp *ocp, int row);
/* 1 when u_0 enters the constraints (midpoint, or a node-0 row that depends on u), else 0. */
int lo_ocp_controls_at_node0(const lo_ocp *ocp);

/* Bounds of variable v (0..nx+nu-1: states then controls) at one node, or at every node when
 * node = -1. lo may be -INFINITY, hi +INFINITY; lo <= hi required. lo_ocp_fix sets lo = hi =
 * value (IPOPT then treats the variable as a parameter), e.g. the paper's eq. 3c: q0, q1 at node
 * 0 equal the data. */
int lo_ocp_set_bounds(lo_ocp *ocp, int node, int v, double lo, double hi, lo_error *err);
int lo_ocp_fix(lo_ocp *ocp, int node, int v, double value, lo_error *err);
/* The bounds of all NLP variables, [nvar] each (borrowed). */
const double *lo_ocp_lower(const lo_ocp *ocp);
const double *lo_ocp_upper(const lo_ocp *ocp);

/* --- Objective terms. Each add returns the term's index (>= 0) or a negative error code. name
 * (copied, < LO_OCP_TERM_NAME_MAX bytes) labels the term in results ("tracking", "effort",
 * "acl", "regularization"). weight >= 0 and finite. --- */

/* Tracking (eq. 4). vars[ns]: variable indices tracked; data[ns * n]: signal s at node k is
 * data[s * n + k] (in the variable's units); sigma[ns] > 0 in the same units. */
int lo_ocp_add_tracking(lo_ocp *ocp, const char *name, double weight, int ns, const int *vars,
                        const double *data, const double *sigma, lo_error *err);
/* Effort (eq. 5): vars[ne] (activations for the skier, or controls). */
int lo_ocp_add_effort(lo_ocp *ocp, const char *name, double weight, int ne, const int *vars,
                      lo_error *err);

/* Integrand g(t, x, xdot, u) of a node-cost term at one collocation point. Writes *g and, when
 * the pointers are not NULL, the dense gradients dg_dx[nx], dg_dxdot[nx], dg_du[nu] (zeroed by
 * the caller before the call, so only nonzeros need writing). Must not allocate. Returns 0,
 * LO_EDOMAIN (recoverable) or another negative code. */
typedef int (*lo_node_cost_fn)(void *ctx, double t, const double *x, const double *xdot,
                               const double *u, double *g, double *dg_dx, double *dg_dxdot,
                               double *dg_du);
/* Node cost: weight * integral over [ta, tb] (clipped to the grid) of g. ctx is borrowed. For
 * J_acl (eq. 10): g = 1/2 ((F_ACL,R/c)^2 + (F_ACL,L/c)^2), [ta, tb] = [tc, tc + 0.05]. */
int lo_ocp_add_node_cost(lo_ocp *ocp, const char *name, double weight, double ta, double tb,
                         lo_node_cost_fn g, void *ctx, lo_error *err);

enum lo_reg_kind {
    LO_REG_DU = 0,  /* squared differences of controls between neighbouring nodes */
    LO_REG_XDOT = 1 /* integral of squared state derivatives */
};
/* Regularisation (see the formulas above). vars: control indices 0..nu-1 for LO_REG_DU, state
 * indices 0..nx-1 for LO_REG_XDOT; vars = NULL (nr ignored) means all controls / all states. */
int lo_ocp_add_regularization(lo_ocp *ocp, const char *name, double weight, enum lo_reg_kind kind,
                              int nr, const int *vars, lo_error *err);

int lo_ocp_nterms(const lo_ocp *ocp);
const char *lo_ocp_term_name(const lo_ocp *ocp, int k); /* borrowed; NULL out of range */
/* Changes a term's weight (e.g. a sweep over the ACL weight without rebuilding). A node cost
 * whose weight turns from zero to nonzero or back drops the Hessian's pattern (built again at
 * the next lo_ocp_hess_prepare or Hessian call): a zero-weight node cost has no entries in it. */
int lo_ocp_set_weight(lo_ocp *ocp, int k, double weight, lo_error *err);

/* --- Scaling in physical units ---
 * The NLP's constraint row of DAE residual r is f_r / row_nominal[r] (from the DAE's `nominal`
 * callback, read at create), so a constraint value of 1 means "one nominal unit of that row kind"
 * and one tolerance (IPOPT's constr_viol_tol) has the same physical meaning in every row kind.
 * For the skier (ocp_model.c): kinematic rows in m/s or rad/s (nominal 1), multibody rows in
 * body weights (translations: BW = body_mass g, N) and body-weight-metres (rotations: BW x 1 m,
 * N m), activation rows in 1/s (nominal 1), contraction rows in Fmax (nominal 1). Constraint
 * values, the Jacobian and the Hessian's multipliers are all of the scaled rows; the residuals
 * of the diagnosis are too. lo_ocp_set_row_scaling(ocp, 0) turns it off (nominal 1 everywhere,
 * the residuals in their own units: for benchmarks). The variables' nominal sizes are not applied
 * here; the solver may use them (IPOPT user-scaling, ipopt_adapter.c). */
int lo_ocp_set_row_scaling(lo_ocp *ocp, int on);
/* 1/row nominal of every DAE residual: [nf] (borrowed; all 1 when off); NLP row k's factor is
 * that of its residual lo_ocp_row_dae(ocp, k). */
const double *lo_ocp_row_inv_nominal(const lo_ocp *ocp);
/* Nominal size of variable v (0..nx+nu-1) [its units], 1 without a nominal callback. */
const double *lo_ocp_var_nominal(const lo_ocp *ocp);

/* --- Evaluation of the NLP at z[nvar] (what the IPOPT adapter calls; public for tests and for
 * evaluating a given trajectory). None allocates. Each returns 0, LO_EDOMAIN (recoverable) or
 * another negative code from a callback. --- */

/* Total objective; terms[nterms] (may be NULL) receives each weighted term. */
int lo_ocp_eval_objective(lo_ocp *ocp, const double *z, double *obj, double *terms);
/* Objective gradient grad[nvar]. */
int lo_ocp_eval_gradient(lo_ocp *ocp, const double *z, double *grad);
/* Constraint values g[ncon]. */
int lo_ocp_eval_constraints(lo_ocp *ocp, const double *z, double *g);
/* Constraint Jacobian: fixed pattern of nnz entries, rows[nnz], cols[nnz] (0-based, each
 * (row, col) once); values[nnz] in the same order. */
int lo_ocp_jac_nnz(const lo_ocp *ocp);
void lo_ocp_jac_structure(const lo_ocp *ocp, int *rows, int *cols);
int lo_ocp_eval_jacobian(lo_ocp *ocp, const double *z, double *values);

/* --- Hessian of the Lagrangian (ocp_hessian.c has the method) ---
 * L(z) = obj_factor J(z) + sum_k lambda_k g_k(z), lower triangle (row >= col) of its Hessian in
 * a fixed pattern. Dynamics and node costs: finite differences of exact gradients (DAE Jacobians
 * contracted with the multipliers, the node cost's own gradient) over a colouring, then the chain
 * rule to the nodes; tracking, effort and regularisation: their constant Hessians. The pattern
 * is built at the first call of lo_ocp_hess_nnz (or another lo_ocp_hess_* function) and kept
 * until a term is added; building allocates, evaluating does not. */

/* Restricts the dependence of node-cost term `term` for the Hessian's pattern: g depends only on
 * the variables of the DAE rows rows[nrows] (their Jacobian patterns), and the second derivatives
 * of g couple only variables of the same listed row (e.g. J_acl: each knee's ACL force depends on
 * the variables of that knee's multibody row). Without it g may couple every variable of the
 * collocation point (a dense block per interval: correct, but a much larger pattern). rows are
 * copied. Returns 0 or LO_EINVAL naming the bad row. */
int lo_ocp_set_node_cost_rows(lo_ocp *ocp, int term, int nrows, const int *rows, lo_error *err);

/* Residual form of a node cost, g = 1/2 sum_k r_k^2 over nres residuals (J_acl: r = F_ACL / c
 * per knee). Writes r[nres] and, when the pointers are not NULL, the dense gradients
 * dr_dx[nres * nx], dr_dxdot[nres * nx], dr_du[nres * nu] (row k: residual k; zeroed by the
 * caller). Must agree with the term's lo_node_cost_fn; must not allocate. */
typedef int (*lo_node_residual_fn)(void *ctx, double t, const double *x, const double *xdot,
                                   const double *u, double *r, double *dr_dx, double *dr_dxdot,
                                   double *dr_du);
#define LO_OCP_MAX_RESIDUALS 4
/* Declares node-cost term `term` as 1/2 sum of nres (1..LO_OCP_MAX_RESIDUALS) squared residuals
 * computed by fn (same ctx as the cost), so that its Hessian can be taken in the Gauss-Newton
 * form (lo_ocp_hess_set_node_cost). Its residuals must depend only on the variables of the
 * declared rows (lo_ocp_set_node_cost_rows) when rows are declared. 0 or LO_EINVAL. */
int lo_ocp_set_node_cost_residuals(lo_ocp *ocp, int term, int nres, lo_node_residual_fn fn,
                                   lo_error *err);

/* The Hessian of the node costs declared with residuals: exact (finite differences of the
 * cost's gradient, the default), or Gauss-Newton, sum_k grad r_k grad r_k^T: positive
 * semidefinite, without the r_k Hess r_k part (J_acl: F_ACL times the curvature of F_ACL,
 * indefinite where the ligament's force bends). Costs without residuals keep the exact form. */
enum lo_hess_node { LO_HESS_NODE_EXACT = 0, LO_HESS_NODE_GAUSS_NEWTON = 1 };
int lo_ocp_hess_set_node_cost(lo_ocp *ocp, enum lo_hess_node mode);

/* How the differences are taken: forward (one gradient per colour, step 1.5e-8 (1 + |p|), the
 * default) or central (two per colour, step 1e-6 (1 + |p|); more accurate, twice the cost). */
enum lo_hess_fd { LO_HESS_FORWARD = 0, LO_HESS_CENTRAL = 1 };
int lo_ocp_hess_set_fd(lo_ocp *ocp, enum lo_hess_fd fd);

/* Builds the pattern and the colouring now (otherwise the first lo_ocp_hess_* call does, from
 * the structural product alone). With z (nvar values, may be NULL) the pattern is the union of
 * the second differences seen at the collocation points of z (ocp_hessian.c explains the
 * probe, and why z should pass through every regime of the model, e.g. flight and snow
 * contact); the declared rows of the node costs with a nonzero weight are added structurally.
 * Kept until a term is added or a node cost's weight turns on or off. */
int lo_ocp_hess_prepare(lo_ocp *ocp, const double *z, lo_error *err);
/* Number of structural nonzeros (lower triangle), or a negative error code (LO_ENOMEM). */
int lo_ocp_hess_nnz(lo_ocp *ocp);
/* rows[nnz], cols[nnz] (0-based, row >= col, each pair once). */
void lo_ocp_hess_structure(lo_ocp *ocp, int *rows, int *cols);
/* values[nnz] at z for obj_factor and the constraint multipliers lambda[ncon]. 0, LO_EDOMAIN
 * (a perturbed point could not be evaluated either way) or another negative code. */
int lo_ocp_eval_hessian(lo_ocp *ocp, const double *z, double obj_factor, const double *lambda,
                        double *values);
/* What the colouring found (for benchmarks and the essay's figures). */
typedef struct lo_ocp_hess_info {
    int np;          /* collocation-point variables 2 nx + nu */
    int point_nnz;   /* lower-triangle entries of the per-interval Hessian over them */
    int colours;     /* gradient evaluations per interval (forward: + 1 at the point itself) */
    int symmetric;   /* entries of those read from the other column, by symmetry */
    int probed;      /* points the pattern was probed at (0: structural product) */
    int node_nnz;    /* lower-triangle entries of one node's diagonal block */
    int coupling_nnz; /* entries of the block between node i and node i-1 */
    int nnz;         /* whole NLP */
} lo_ocp_hess_info;
int lo_ocp_hess_info_get(lo_ocp *ocp, lo_ocp_hess_info *info);

/* Packing: z from per-node x[n * nx] and u[n * nu] (node-major rows), and back. */
void lo_ocp_pack(const lo_ocp *ocp, const double *x, const double *u, double *z);
void lo_ocp_unpack(const lo_ocp *ocp, const double *z, double *x, double *u);
/* Per-node state derivatives xdot[n * nx] of z: (x_i - x_{i-1})/h_i for i >= 1, and node 0
 * gets the value of node 1. */
void lo_ocp_xdot(const lo_ocp *ocp, const double *z, double *xdot);

/* Names (into buf, always NUL-terminated): the DAE equation of NLP constraint row r (0..ncon-1),
 * and the name of variable v (0..nx+nu-1). */
void lo_ocp_row_name(const lo_ocp *ocp, int r, char *buf, size_t len);
void lo_ocp_var_name(const lo_ocp *ocp, int v, char *buf, size_t len);
/* The node a constraint row belongs to (the interval's right end i, 1..n-1; 0 for node 0's
 * rows) and the variable
 * (0..nx+nu-1) and node of an NLP variable index. */
int lo_ocp_row_node(const lo_ocp *ocp, int row);
void lo_ocp_var_of(const lo_ocp *ocp, int zi, int *node, int *v);

/* Counters and time inside evaluations since create (or the last reset): for statistics. */
typedef struct lo_ocp_eval_stats {
    long n_obj, n_grad, n_con, n_jac, n_hess; /* evaluations */
    long n_domain_errors;                     /* evaluations that returned LO_EDOMAIN */
    double seconds;      /* wall time inside the lo_ocp_eval_* functions [s], Hessian included */
    double hess_seconds; /* of which in lo_ocp_eval_hessian [s] */
} lo_ocp_eval_stats;
void lo_ocp_eval_stats_get(const lo_ocp *ocp, lo_ocp_eval_stats *s);
void lo_ocp_eval_stats_reset(lo_ocp *ocp);

#endif
