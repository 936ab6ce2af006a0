/*
 * solve_diagnosis.c: the diagnosis of a finished solve, written for a person at the final
 * iterate (solve_diagnosis.h). Solver-independent: it reads the stop reason, the lo_ocp and z.
 *
 * What it writes, worst first: the outcome and what to try (iteration or time limit, infeasible,
 * diverging, out of memory naming the grid size and the address-space limit, a fatal evaluation
 * error); the DAE equations with the largest residual (name, value, node time; node 0's
 * envelope rows among them by their distance outside their one-sided bounds; the residuals
 * are in the scaled units of the constraint rows, ocp.h "Scaling"); variables sitting at a
 * bound on a large part of the grid (a saturated muscle: u = 1, or an activation at its bound; a variable at
 * the 0 of a [0, hi] range is "off" and not reported); the number of evaluation errors.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

#include "solve_diagnosis.h"

const char *lo_ocp_status_name(int s)
{
    static const char *names[] = {"optimal",   "acceptable", "not_converged", "infeasible",
                                  "cancelled", "failed",     "out_of_memory"};
    return s >= 0 && s <= LO_OCP_OUT_OF_MEMORY ? names[s] : "failed";
}

int lo_ocp_status_converged(int s)
{
    return s == LO_OCP_OPTIMAL || s == LO_OCP_ACCEPTABLE;
}

void lo_ocp_result_cleanup(lo_ocp_result *r)
{
    if (!r) return;
    free(r->t);
    free(r->x);
    free(r->u);
    free(r->xdot);
    free(r->lambda);
    free(r->zl);
    free(r->zu);
    memset(r, 0, sizeof *r);
}

int lo_solve_status_of(enum lo_solve_stop stop)
{
    switch (stop) {
    case LO_STOP_OPTIMAL:
        return LO_OCP_OPTIMAL;
    case LO_STOP_ACCEPTABLE:
        return LO_OCP_ACCEPTABLE;
    case LO_STOP_INFEASIBLE:
        return LO_OCP_INFEASIBLE;
    case LO_STOP_CANCELLED:
        return LO_OCP_CANCELLED;
    case LO_STOP_WALL_TIME:
    case LO_STOP_SMALL_STEP:
    case LO_STOP_MAX_ITER:
    case LO_STOP_CPU_TIME:
        return LO_OCP_NOT_CONVERGED;
    case LO_STOP_OOM_LINEAR:
    case LO_STOP_OOM_ALLOC:
        return LO_OCP_OUT_OF_MEMORY;
    default:
        return LO_OCP_FAILED;
    }
}

void lo_solve_diag_add(lo_ocp_result *r, const char *fmt, ...)
{
    if (r->ndiag >= LO_OCP_DIAG_MAX) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->diag[r->ndiag++], LO_OCP_DIAG_LEN, fmt, ap);
    va_end(ap);
}

static void diag_outcome(lo_ocp_result *r, enum lo_solve_stop stop, int fatal_rc,
                         const lo_solver_options *o)
{
    if (stop == LO_STOP_OOM_LINEAR || stop == LO_STOP_OOM_ALLOC) {
        struct rlimit rl;
        char lim[96] = "no address-space limit is set";
        if (getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY)
            snprintf(lim, sizeof lim, "the process may map %lu MiB in all",
                     (unsigned long)(rl.rlim_cur >> 20));
        lo_solve_diag_add(r,
                 "Out of memory (%s) on a grid of %d nodes: %s. This is not a property of the "
                 "problem: allow more memory (the daemon's job_memory_mb), use fewer nodes, or "
                 "lower mumps_mem_percent.",
                 stop == LO_STOP_OOM_ALLOC ? "IPOPT could not allocate" : "MUMPS returned INFO(1) = -13", r->n,
                 lim);
        return;
    }
    if (stop == LO_STOP_EVAL_FATAL) {
        lo_solve_diag_add(r,
                 "A model or cost evaluation failed with %s (%s) at iteration %d: this is an "
                 "internal error or an invalid model, not a convergence problem.",
                 lo_error_name(fatal_rc), lo_error_message(fatal_rc), r->iterations);
        return;
    }
    switch (stop) {
    case LO_STOP_OPTIMAL:
        break;
    case LO_STOP_ACCEPTABLE:
        if (r->status == LO_OCP_ACCEPTABLE)
            lo_solve_diag_add(r,
                     "IPOPT stopped at the acceptable level (acceptable_tol %g) after %d "
                     "iterations, not at tol %g: the solution is usable but not fully "
                     "converged; a warm start from it with more iterations may tighten it.",
                     o->acceptable_tol, r->iterations, o->tol);
        break;
    case LO_STOP_CANCELLED:
        lo_solve_diag_add(r,
                     "The solve was cancelled at iteration %d; the trajectories are the last "
                     "iterate and need not satisfy the dynamics.",
                     r->iterations);
        break;
    case LO_STOP_WALL_TIME:
            lo_solve_diag_add(r,
                     "The wall-time limit of %g s was reached at iteration %d. Try a larger "
                     "max_wall_s, fewer nodes, or a warm start from this or an earlier "
                     "solution.",
                     o->max_wall_s, r->iterations);
        break;
    case LO_STOP_MAX_ITER:
        lo_solve_diag_add(r,
                 "IPOPT reached the iteration limit (max_iter %d) before converging (last "
                 "primal infeasibility %.2g, dual infeasibility %.2g). Try a larger max_iter, "
                 "a warm start from this result, a better initial guess, or a small "
                 "regularisation (xdot, weight ~1e-3) if the dual infeasibility stalls.",
                 o->max_iter, r->inf_pr, r->inf_du);
        break;
    case LO_STOP_CPU_TIME:
        lo_solve_diag_add(r,
                 "IPOPT reached the CPU-time limit (max_cpu_s %g s). Try a larger limit or "
                 "fewer nodes.",
                 o->max_cpu_s);
        break;
    case LO_STOP_INFEASIBLE:
        lo_solve_diag_add(r,
                 "IPOPT could not satisfy the dynamics together with the bounds and fixed "
                 "values (%s). Check that the fixed initial values are consistent with the "
                 "tracking data and the bounds, relax or remove the initial-posture "
                 "constraint, or start from a guess that satisfies the dynamics (a "
                 "simulation or a previous solution).",
                 r->message);
        break;
    case LO_STOP_SMALL_STEP:
        lo_solve_diag_add(r, "IPOPT's steps became too small to make progress; the result may be close "
                    "to a solution. Try a warm start, nlp_scaling_method gradient-based, or a "
                    "looser tol.");
        break;
    case LO_STOP_DIVERGING:
        lo_solve_diag_add(r, "The iterates diverged (some variable became very large). Add bounds to "
                    "the free variables or improve the initial guess.");
        break;
    case LO_STOP_DOF:
        lo_solve_diag_add(r, "Too many variables are fixed: there are fewer free variables than "
                    "equations. Fix fewer values (initial posture) or free some bounds.");
        break;
    case LO_STOP_INVALID_NUMBER:
        lo_solve_diag_add(r, "IPOPT received a non-finite value from the model at the starting point or "
                    "could not recover from one. Check the initial guess (e.g. fibre lengths "
                    "positive, skis not deep in the snow).");
        break;
    default:
        lo_solve_diag_add(r,
                 "IPOPT failed (%s). Try a better initial guess, other scaling, or report "
                 "the job.",
                 r->message);
        break;
    }
}

#define WORST_ROWS 3

static void diag_constraints(lo_ocp_result *r, lo_ocp *ocp, const double *z, double *g,
                             const lo_solver_options *o, int report)
{
    int m = lo_ocp_ncon(ocp), nf = r->nf;
    r->max_violation = 0;
    r->worst_row = -1;
    r->worst_time = NAN;
    if (lo_ocp_eval_constraints(ocp, z, g) != 0) {
        r->max_violation = INFINITY;
        lo_solve_diag_add(r, "The dynamics cannot be evaluated at the final iterate (non-finite values).");
        return;
    }
    /* g becomes the signed distance to its bounds: the intervals' rows are equations (0, 0),
     * node 0's envelope rows one-sided (ocp.h, "Node 0"; 0 when satisfied) */
    const double *gl = lo_ocp_con_lower(ocp), *gu = lo_ocp_con_upper(ocp);
    for (int k = 0; k < m; k++)
        g[k] = g[k] < gl[k] ? g[k] - gl[k] : g[k] > gu[k] ? g[k] - gu[k] : 0.0;
    for (int k = 0; k < m; k++) {
        if (fabs(g[k]) > r->max_violation) {
            r->max_violation = fabs(g[k]);
            r->worst_row = k;
        }
    }
    if (r->worst_row >= 0) r->worst_time = r->t[lo_ocp_row_node(ocp, r->worst_row)];
    if (!report || !(r->max_violation > o->constr_viol_tol)) return;
    /* the WORST_ROWS DAE equations with the largest violation over the grid */
    int best[WORST_ROWS];
    double bestv[WORST_ROWS];
    for (int w = 0; w < WORST_ROWS; w++)
        best[w] = -1, bestv[w] = 0;
    const int *rows0 = NULL;
    int n0 = lo_ocp_initial_rows(ocp, &rows0);
    for (int e = 0; e < nf; e++) {
        int kmax = -1;
        double v = 0;
        for (int i = 1; i < r->n; i++) {
            int k = (i - 1) * nf + e;
            if (fabs(g[k]) > v) v = fabs(g[k]), kmax = k;
        }
        for (int q = 0; q < 2 * n0; q++) {
            int k = (r->n - 1) * nf + q; /* node 0's envelope rows (ocp.h, "Node 0") */
            if (rows0[q % n0] == e && fabs(g[k]) > v) v = fabs(g[k]), kmax = k;
        }
        if (kmax < 0 || !(v > o->constr_viol_tol)) continue;
        for (int w = 0; w < WORST_ROWS; w++) {
            if (v > bestv[w]) {
                for (int q = WORST_ROWS - 1; q > w; q--)
                    best[q] = best[q - 1], bestv[q] = bestv[q - 1];
                best[w] = kmax, bestv[w] = v;
                break;
            }
        }
    }
    int nviol = 0;
    for (int k = 0; k < m; k++)
        if (fabs(g[k]) > o->constr_viol_tol) nviol++;
    for (int w = 0; w < WORST_ROWS && best[w] >= 0; w++) {
        char name[LO_OCP_NAME_MAX];
        lo_ocp_row_name(ocp, best[w], name, sizeof name);
        int i = lo_ocp_row_node(ocp, best[w]);
        if (i == 0)
            lo_solve_diag_add(r,
                     "%s constraint violation: %s is %.3g outside node 0's envelope at t = "
                     "%.4f s (%s end of its derivative's range)%s",
                     w == 0 ? "Largest" : "Next", name, g[best[w]], r->t[0],
                     best[w] < (r->n - 1) * nf + n0 ? "the lower" : "the upper",
                     w == 0 ? "; the initial state is not consistent" : ".");
        else
            lo_solve_diag_add(r,
                     "%s constraint violation: %s = %.3g at t = %.4f s (interval %d of %d, "
                     "[%.4f, %.4f] s)%s",
                     w == 0 ? "Largest" : "Next", name, g[best[w]], r->t[i], i, r->n - 1,
                     r->t[i - 1], r->t[i], w == 0 ? "; the dynamics are not satisfied there" : ".");
        if (w == 0 && nviol > 1)
            snprintf(r->diag[r->ndiag - 1] + strlen(r->diag[r->ndiag - 1]),
                     LO_OCP_DIAG_LEN - strlen(r->diag[r->ndiag - 1]),
                     " (%d of %d equations violate constr_viol_tol %g).", nviol, m,
                     o->constr_viol_tol);
    }
}

#define SAT_FRACTION 0.3
#define SAT_MAX      5

static void diag_saturation(lo_ocp_result *r, lo_ocp *ocp, const double *z)
{
    const double *lo = lo_ocp_lower(ocp), *hi = lo_ocp_upper(ocp);
    int nv = r->nx + r->nu, n = r->n;
    int first_u = lo_ocp_controls_at_node0(ocp) ? 0 : 1; /* a meaningless u_0 is not reported */
    int rep = 0;
    for (int v = 0; v < nv && rep < SAT_MAX; v++) {
        for (int side = 0; side < 2; side++) {
            int cnt = 0, free_nodes = 0, k0 = -1, k1 = -1;
            double bound = 0;
            for (int k = (v >= r->nx ? first_u : 0); k < n; k++) {
                size_t zi = (size_t)k * nv + v;
                double l = lo[zi], h = hi[zi];
                if (l == h) continue; /* fixed */
                double b = side ? h : l;
                if (!isfinite(b)) continue;
                /* a [0, hi] range (excitation, activation) at 0 is "off", not saturated */
                if (!side && b == 0.0 && isfinite(h) && h > 0) continue;
                free_nodes++;
                double tol = 1e-4 * fmax(1.0, fabs(b));
                if (isfinite(l) && isfinite(h)) tol = fmax(tol, 1e-3 * (h - l));
                if (fabs(z[zi] - b) <= tol) {
                    if (k0 < 0) k0 = k;
                    k1 = k;
                    bound = b;
                    cnt++;
                }
            }
            if (free_nodes < 2 || cnt < 2 || (double)cnt < SAT_FRACTION * free_nodes) continue;
            char name[LO_OCP_NAME_MAX];
            lo_ocp_var_name(ocp, v, name, sizeof name);
            lo_solve_diag_add(r, "%s is at its %s bound %g at %d%% of the nodes (t = %.3f .. %.3f s)%s",
                     name, side ? "upper" : "lower", bound, (int)(100.0 * cnt / free_nodes + 0.5),
                     r->t[k0], r->t[k1],
                     v >= r->nx && side
                         ? ": the actuator is saturated; the motion may need more strength "
                           "than the model has (check the tracking data, sigma, or the "
                           "muscle's fmax)."
                         : ": check whether this bound is meant to be active.");
            rep++;
        }
    }
}


void lo_solve_diagnose(lo_ocp_result *r, lo_ocp *ocp, const double *z, double *g,
                       const lo_solver_options *o, enum lo_solve_stop stop, int fatal_rc)
{
    diag_outcome(r, stop, fatal_rc, o);
    int converged = lo_ocp_status_converged(r->status);
    diag_constraints(r, ocp, z, g, o, stop != LO_STOP_OPTIMAL);
    diag_saturation(r, ocp, z);
    if (r->eval.n_domain_errors > 0)
        lo_solve_diag_add(r,
                          "The model could not be evaluated at %ld trial points (non-finite or "
                          "out of domain); IPOPT stepped back each time.%s",
                          r->eval.n_domain_errors,
                          converged ? ""
                                    : " Many such errors suggest an initial guess far from a "
                                      "physical motion.");
}
