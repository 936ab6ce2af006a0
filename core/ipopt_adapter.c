/*
 * ipopt_adapter.c: IPOPT (Waechter & Biegler 2006, Debian's 3.11.9 C interface) on an lo_ocp.
 * The only file of landopt that includes an IPOPT header (DESIGN.md section 2).
 *
 * The NLP is min J(z) s.t. g(z) = 0, zl <= z <= zu (ocp.h). The Hessian of the Lagrangian is
 * exact by default (lo_ocp_eval_hessian, its pattern probed at the initial guess and kept for
 * later solves of the same lo_ocp while the node costs' weights stay zero or nonzero), or IPOPT's L-BFGS approximation (hessian_approximation
 * limited-memory; eval_h is then never called); the linear solver is MUMPS. Fixed variables (lo = hi)
 * are removed by IPOPT (fixed_variable_treatment make_parameter).
 *
 * Control flow back to the caller happens only in the intermediate callback, once per
 * iteration: it reports progress, and returns FALSE (IPOPT then stops with
 * User_Requested_Stop) when the caller cancels or the wall-time limit has passed (IPOPT 3.11
 * has only max_cpu_time). The adapter remembers which of the two it was, so a cancel is
 * "cancelled" and a timeout "not_converged".
 *
 * Evaluation errors: when the DAE or a cost callback reports LO_EDOMAIN the callback returns
 * FALSE and IPOPT cuts the step (backtracks); a fatal error code is remembered, also returns
 * FALSE, and makes the result "failed". Nothing here aborts.
 *
 * The file is the IPOPT half of the solve: the callbacks, the options handed to IPOPT, and the
 * translation of IPOPT's return status (with cancel, wall time, out of memory) into a
 * solver-independent stop reason. The options table is solver_options.c; the diagnosis written
 * for a person (solve_diagnosis.c) sees only that stop reason and the final iterate. Out of
 * memory (MUMPS INFO(1) = -13, read back from IPOPT's error journal, or IPOPT's
 * Insufficient_Memory) is detected here.
 *
 * Inertia corrections: IPOPT factorises each step's KKT matrix first with delta_w = 0, and on
 * the skier's Hessian that has 2-20 negative pivots too many at most steps, so it factorises
 * again with delta_w = perturb_dec_fact x its last delta_w (then x 8 until the inertia is
 * right): 2.3 factorisations per iteration. hessian_shift (off by default) predicts the
 * correction instead: cb_iter sees IPOPT's delta_w of the step just taken before IPOPT asks for
 * the next Hessian, and cb_h adds hessian_shift x (last shift + that delta_w) to the diagonal,
 * fading when no correction was needed. It cut the factorisations to 1.4 per iteration but
 * damps the steps that needed none, and took more iterations (bench/README.md, round 5).
 *
 * The heap during a solve (glibc): MUMPS allocates its factorisation workspace afresh at every
 * factorisation (3 per IPOPT iteration with the inertia corrections). glibc serves a block above
 * its mmap threshold (dynamic, at most 32 MiB) with a new mmap and unmaps it on free, so a
 * workspace above 32 MiB (the skier's KKT system from about 100 nodes on: 53 MB at 120) is
 * faulted in page by page at every factorisation: on 120 nodes that was 55 of 254 CPU seconds
 * in the kernel and half the factorisation rate (bench/README.md, "Where the time goes"). So a
 * solve runs with mmap off and no trimming (M_MMAP_MAX 0, M_TRIM_THRESHOLD INT_MAX): the
 * workspace stays in the heap and is reused; glibc's defaults come back after the solve and
 * malloc_trim returns the memory.
 */
#define _GNU_SOURCE
#include <IpStdCInterface.h>
#include <IpoptConfig.h>

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>
#ifdef __GLIBC__
#include <malloc.h> /* mallopt, malloc_trim (solve_heap) */
#endif

#include "ipopt_adapter.h"
#include "lo_clock.h"

/* hessian_shift: a predicted shift below this is dropped (IPOPT's own delta_w starts at 1e-4,
 * first_hessian_perturbation, and is never below 1e-20) */
#define LO_HESS_SHIFT_MIN 1e-10
#include "solve_diagnosis.h"

const char *lo_ipopt_version(void)
{
    return IPOPT_VERSION;
}

/* ---- the IPOPT callbacks ---- */

typedef struct solve_ctx {
    lo_ocp *ocp;
    int nnz;
    int *jrow, *jcol;
    int hnnz;
    int *hrow, *hcol; /* exact Hessian's pattern, or NULL */
    int ndiag;
    int *hdiag;        /* [ndiag] entries of the Hessian's diagonal (hessian_shift) */
    double *dscale;    /* [ndiag] the shift's factor per entry: 1, or nominal^2 (user-scaling) */
    double shift_fact; /* hessian_shift (0: none) */
    double shift;      /* the shift added to the diagonal at the next Hessian */
    lo_ocp_progress_fn progress;
    void *progress_ctx;
    const volatile int *cancel;
    double t_start, max_wall_s;
    int cancelled, timed_out, fatal_rc;
    int oom; /* MUMPS or the allocator ran out of memory (oom_watch_end) */
    int iter;
    double inf_pr, inf_du, obj;
} solve_ctx;

static Bool ok(solve_ctx *c, int rc)
{
    if (rc == 0) return TRUE;
    if (rc != LO_EDOMAIN && !c->fatal_rc) c->fatal_rc = rc;
    return FALSE;
}

static Bool cb_f(Index n, Number *x, Bool new_x, Number *obj, UserDataPtr ud)
{
    solve_ctx *c = ud;
    return ok(c, lo_ocp_eval_objective(c->ocp, x, obj, NULL));
}

static Bool cb_grad_f(Index n, Number *x, Bool new_x, Number *grad, UserDataPtr ud)
{
    solve_ctx *c = ud;
    return ok(c, lo_ocp_eval_gradient(c->ocp, x, grad));
}

static Bool cb_g(Index n, Number *x, Bool new_x, Index m, Number *g, UserDataPtr ud)
{
    solve_ctx *c = ud;
    return ok(c, lo_ocp_eval_constraints(c->ocp, x, g));
}

static Bool cb_jac_g(Index n, Number *x, Bool new_x, Index m, Index nele, Index *irow, Index *jcol,
                     Number *values, UserDataPtr ud)
{
    solve_ctx *c = ud;
    if (!values) {
        memcpy(irow, c->jrow, (size_t)nele * sizeof(Index));
        memcpy(jcol, c->jcol, (size_t)nele * sizeof(Index));
        return TRUE;
    }
    return ok(c, lo_ocp_eval_jacobian(c->ocp, x, values));
}

static Bool cb_h(Index n, Number *x, Bool new_x, Number obj_factor, Index m, Number *lambda,
                 Bool new_lambda, Index nele, Index *irow, Index *jcol, Number *values,
                 UserDataPtr ud)
{
    solve_ctx *c = ud;
    if (!c->hrow) return FALSE; /* limited-memory: never called */
    if (!values) {
        memcpy(irow, c->hrow, (size_t)nele * sizeof(Index));
        memcpy(jcol, c->hcol, (size_t)nele * sizeof(Index));
        return TRUE;
    }
    int rc = lo_ocp_eval_hessian(c->ocp, x, obj_factor, lambda, values);
    if (rc == 0 && c->shift > 0)
        for (int k = 0; k < c->ndiag; k++)
            values[c->hdiag[k]] += c->shift * c->dscale[k];
    return ok(c, rc);
}

static Bool cb_iter(Index alg_mod, Index iter, Number obj, Number inf_pr, Number inf_du, Number mu,
                    Number d_norm, Number reg, Number alpha_du, Number alpha_pr, Index ls,
                    UserDataPtr ud)
{
    solve_ctx *c = ud;
    c->iter = iter;
    c->inf_pr = inf_pr;
    c->inf_du = inf_du;
    c->obj = obj;
    /* hessian_shift: IPOPT's delta_w of the step just taken (reg) was on top of the shift, so
     * the next Hessian gets a fraction of both (IPOPT's own first trial, perturb_dec_fact times
     * its last delta_w, now before its first factorisation); it fades when no correction is
     * needed */
    if (c->shift_fact > 0) {
        c->shift = c->shift_fact * (c->shift + (reg > 0 ? reg : 0));
        if (c->shift < LO_HESS_SHIFT_MIN) c->shift = 0;
    }
    double el = lo_mono() - c->t_start;
    if (c->progress) {
        lo_ocp_progress p = {iter, obj, inf_pr, inf_du, mu, alg_mod == 1, el};
        if (c->progress(c->progress_ctx, &p)) c->cancelled = 1;
    }
    if (c->cancel && *c->cancel) c->cancelled = 1;
    if (c->cancelled) return FALSE;
    if (el > c->max_wall_s) {
        c->timed_out = 1;
        return FALSE;
    }
    return TRUE;
}

/* ---- outcome ---- */

static const char *ipopt_status_name(int s)
{
    switch (s) {
    case Solve_Succeeded:
        return "Solve_Succeeded";
    case Solved_To_Acceptable_Level:
        return "Solved_To_Acceptable_Level";
    case Infeasible_Problem_Detected:
        return "Infeasible_Problem_Detected";
    case Search_Direction_Becomes_Too_Small:
        return "Search_Direction_Becomes_Too_Small";
    case Diverging_Iterates:
        return "Diverging_Iterates";
    case User_Requested_Stop:
        return "User_Requested_Stop";
    case Feasible_Point_Found:
        return "Feasible_Point_Found";
    case Maximum_Iterations_Exceeded:
        return "Maximum_Iterations_Exceeded";
    case Restoration_Failed:
        return "Restoration_Failed";
    case Error_In_Step_Computation:
        return "Error_In_Step_Computation";
    case Maximum_CpuTime_Exceeded:
        return "Maximum_CpuTime_Exceeded";
    case Not_Enough_Degrees_Of_Freedom:
        return "Not_Enough_Degrees_Of_Freedom";
    case Invalid_Problem_Definition:
        return "Invalid_Problem_Definition";
    case Invalid_Option:
        return "Invalid_Option";
    case Invalid_Number_Detected:
        return "Invalid_Number_Detected";
    case Unrecoverable_Exception:
        return "Unrecoverable_Exception";
    case NonIpopt_Exception_Thrown:
        return "NonIpopt_Exception_Thrown";
    case Insufficient_Memory:
        return "Insufficient_Memory";
    case Internal_Error:
        return "Internal_Error";
    default:
        return "unknown IPOPT status";
    }
}

/* IPOPT's return status, with what the adapter knows besides (cancel, wall time, out of memory,
 * a fatal evaluation error), as a solver-independent stop reason (solve_diagnosis.h). */
static enum lo_solve_stop stop_of(int s, const solve_ctx *c)
{
    if (c->oom) return c->oom == 2 ? LO_STOP_OOM_ALLOC : LO_STOP_OOM_LINEAR;
    if (c->fatal_rc) return LO_STOP_EVAL_FATAL;
    switch (s) {
    case Solve_Succeeded:
        return LO_STOP_OPTIMAL;
    case Solved_To_Acceptable_Level:
    case Feasible_Point_Found:
        return LO_STOP_ACCEPTABLE;
    case Infeasible_Problem_Detected:
    case Restoration_Failed:
        return LO_STOP_INFEASIBLE;
    case User_Requested_Stop:
        return c->cancelled ? LO_STOP_CANCELLED : LO_STOP_WALL_TIME;
    case Search_Direction_Becomes_Too_Small:
        return LO_STOP_SMALL_STEP;
    case Maximum_Iterations_Exceeded:
        return LO_STOP_MAX_ITER;
    case Maximum_CpuTime_Exceeded:
        return LO_STOP_CPU_TIME;
    case Diverging_Iterates:
        return LO_STOP_DIVERGING;
    case Not_Enough_Degrees_Of_Freedom:
        return LO_STOP_DOF;
    case Invalid_Number_Detected:
        return LO_STOP_INVALID_NUMBER;
    default:
        return LO_STOP_OTHER;
    }
}
/* ---- solve ---- */

static int add_num(IpoptProblem p, const char *k, double v)
{
    return AddIpoptNumOption(p, (char *)k, v) ? 0 : -1;
}
static int add_int(IpoptProblem p, const char *k, int v)
{
    return AddIpoptIntOption(p, (char *)k, v) ? 0 : -1;
}
static int add_str(IpoptProblem p, const char *k, const char *v)
{
    return AddIpoptStrOption(p, (char *)k, (char *)v) ? 0 : -1;
}

/* Out-of-memory detection (issue 16): IPOPT reports MUMPS's INFO(1) = -13 only as a journal
 * line and then carries on (restoration, which fails), so the solve's error-level journal goes
 * to an in-memory file and is read back after the solve. Returns the fd (or -1: no detection). */
static int oom_watch_begin(IpoptProblem p)
{
    int fd = (int)syscall(SYS_memfd_create, "lo-ipopt-errors", 0u);
    if (fd < 0) return -1;
    char path[64];
    snprintf(path, sizeof path, "/proc/self/fd/%d", fd);
    if (add_str(p, "output_file", path) || add_int(p, "file_print_level", 1)) {
        close(fd);
        return -1;
    }
    return fd;
}

/* 1: MUMPS out of memory, 2: IPOPT's allocator failed, 0: neither. Closes fd. */
static int oom_watch_end(int fd, int ipopt_status)
{
    int oom = ipopt_status == Insufficient_Memory ? 2 : 0;
    if (fd < 0) return oom;
    char buf[16384];
    ssize_t n = pread(fd, buf, sizeof buf - 1, 0);
    close(fd);
    if (n <= 0) return oom;
    buf[n] = 0;
    for (char *q = strstr(buf, "INFO(1)"); q && !oom; q = strstr(q + 1, "INFO(1)")) {
        const char *v = q + 7;
        while (*v == ' ' || *v == '=')
            v++;
        if (!strncmp(v, "-13", 3)) oom = 1;
    }
    if (!oom && (strstr(buf, "Error=-13 ") || strstr(buf, "out of memory"))) oom = 1;
    return oom;
}

/* The heap of a solve (see the top): 1 before IpoptSolve, 0 after. No-op without glibc. */
static void solve_heap(int during)
{
#ifdef __GLIBC__
    if (during) {
        mallopt(M_MMAP_MAX, 0);
        mallopt(M_TRIM_THRESHOLD, INT_MAX);
    } else {
        mallopt(M_MMAP_MAX, 65536);             /* glibc's default */
        mallopt(M_TRIM_THRESHOLD, 128 * 1024); /* glibc's default */
        malloc_trim(0);
    }
#else
    (void)during;
#endif
}

static int set_options(IpoptProblem p, const lo_solver_options *o, int have_mult, int nodes)
{
    int bad = 0;
    /* the objective per node on the n_ref-node grid's scale (solver_options.c); not passed at
     * N = n_ref, so that grid's solves are IPOPT's own */
    if (o->objective_scaling_nodes >= 2 && o->objective_scaling_nodes != nodes)
        bad |= add_num(p, "obj_scaling_factor",
                       (double)(nodes - 1) / (double)(o->objective_scaling_nodes - 1));
    bad |= add_str(p, "sb", "yes"); /* no banner */
    bad |= add_int(p, "print_level", o->print_level);
    bad |= add_str(p, "hessian_approximation", o->hessian_approximation);
    if (strcmp(o->hessian_approximation, "limited-memory") == 0)
        bad |= add_int(p, "limited_memory_max_history", o->lbfgs_memory);
    bad |= add_str(p, "linear_solver", o->linear_solver);
    bad |= add_int(p, "mumps_pivot_order", o->mumps_pivot_order);
    bad |= add_int(p, "mumps_mem_percent", o->mumps_mem_percent);
    bad |= add_num(p, "mumps_pivtol", o->mumps_pivot_tol);
    bad |= add_num(p, "perturb_dec_fact", o->perturb_dec_fact);
    bad |= add_num(p, "tol", o->tol);
    bad |= add_num(p, "acceptable_tol", o->acceptable_tol);
    bad |= add_int(p, "acceptable_iter", o->acceptable_iter);
    bad |= add_num(p, "constr_viol_tol", o->constr_viol_tol);
    bad |= add_int(p, "max_iter", o->max_iter);
    bad |= add_num(p, "max_cpu_time", o->max_cpu_s);
    bad |= add_str(p, "mu_strategy",
                   o->warm_start && have_mult ? o->warm_start_mu_strategy : o->mu_strategy);
    bad |= add_str(p, "print_timing_statistics", o->print_timing_statistics);
    bad |= add_num(p, "mu_init",
                   o->warm_start && have_mult ? fmin(o->mu_init, o->warm_start_mu_init) : o->mu_init);
    bad |= add_str(p, "nlp_scaling_method", o->nlp_scaling_method);
    bad |= add_num(p, "nlp_scaling_max_gradient", o->nlp_scaling_max_gradient);
    if (strcmp(o->jacobian, "finite-difference") == 0)
        bad |= add_str(p, "jacobian_approximation", "finite-difference-values");
    if (o->warm_start && have_mult) {
        bad |= add_str(p, "warm_start_init_point", "yes");
        bad |= add_num(p, "warm_start_bound_push", o->warm_start_push);
        bad |= add_num(p, "warm_start_bound_frac", o->warm_start_push);
        bad |= add_num(p, "warm_start_slack_bound_push", o->warm_start_push);
        bad |= add_num(p, "warm_start_slack_bound_frac", o->warm_start_push);
        bad |= add_num(p, "warm_start_mult_bound_push", o->warm_start_push);
        bad |= add_num(p, "bound_push", o->bound_push);
        bad |= add_num(p, "bound_frac", o->bound_frac);
    } else if (o->warm_start) {
        bad |= add_num(p, "bound_push", o->warm_start_push);
        bad |= add_num(p, "bound_frac", o->warm_start_push);
    } else {
        bad |= add_num(p, "bound_push", o->bound_push);
        bad |= add_num(p, "bound_frac", o->bound_frac);
    }
    return bad;
}

/* Multipliers of the scaled constraint rows (ocp.h, Scaling) <-> of the DAE residuals in their
 * own units, which is what a result holds, so a warm start does not depend on the scaling:
 * lambda_residual = lambda_row / nominal. to_residual 1: rows -> residuals, 0: back. */
static void lambda_rows(const lo_ocp *ocp, double *lambda, int to_residual)
{
    const double *inv = lo_ocp_row_inv_nominal(ocp);
    int m = lo_ocp_ncon(ocp);
    for (int k = 0; k < m; k++) {
        double f = inv[lo_ocp_row_dae(ocp, k)];
        lambda[k] = to_residual ? lambda[k] * f : lambda[k] / f;
    }
}

/* a 64-bit LCG step: the next uniform number in [-1, 1) */
static double lcg_uniform(unsigned long long *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*s >> 11) / 9007199254740992.0 * 2.0 - 1.0;
}

/* guess_perturbation, seeded by `seed`, so the same seed gives the same start everywhere; every
 * free variable is clipped to its bounds.
 * - shape "nodes" (rounds 3-6): z_k += amp nominal_v U(-1, 1), independently at every node. Not
 *   mesh-independent: at 2N nodes the same noise gives twice the noise in the difference
 *   quotients (x_i - x_(i-1)) / h of the dynamics rows, on twice as many nodes.
 * - shape "modes": variable v moves by amp nominal_v s_v(tau), tau = (t - t_0) / (t_(n-1) - t_0),
 *   s_v(tau) = (1 / 2M) sum_(m = 1..M) a_vm (sin(m pi tau + phi_vm) - sin(phi_vm)), a_vm
 *   U(-1, 1), phi_vm U(-pi, pi), M = LO_GUESS_MODES: the same smooth function of time on every
 *   grid (the coefficients depend on the seed and v only), so N and 2N nodes start from the
 *   same perturbed trajectory sampled at their own nodes; |s_v| <= 1 as with "nodes". s_v(0) =
 *   0: node 0's values are mostly fixed (the initial posture), and a jump between a fixed node 0
 *   and a moved node 1 would again put amp nominal / h into the first interval's quotient. */
#define LO_GUESS_MODES 3
static void perturb_guess(const lo_ocp *ocp, double *z, double amp, int seed, int modes)
{
    const double *lo = lo_ocp_lower(ocp), *hi = lo_ocp_upper(ocp), *nom = lo_ocp_var_nominal(ocp);
    int nvar = lo_ocp_nvar(ocp), nv = lo_ocp_dae(ocp)->nx + lo_ocp_dae(ocp)->nu;
    unsigned long long s = 0x2545F4914F6CDD1Dull ^ (unsigned long long)seed;
    if (!modes) {
        for (int k = 0; k < nvar; k++) {
            double r = lcg_uniform(&s);
            if (lo[k] == hi[k]) continue;
            z[k] = fmin(hi[k], fmax(lo[k], z[k] + amp * nom[k % nv] * r));
        }
        return;
    }
    const double *t = lo_ocp_times(ocp), pi = 3.14159265358979323846;
    int n = lo_ocp_nodes(ocp);
    double span = t[n - 1] - t[0];
    for (int v = 0; v < nv; v++) {
        double a[LO_GUESS_MODES], phi[LO_GUESS_MODES];
        for (int m = 0; m < LO_GUESS_MODES; m++) {
            a[m] = lcg_uniform(&s);
            phi[m] = pi * lcg_uniform(&s);
        }
        for (int i = 0; i < n; i++) {
            int k = i * nv + v;
            if (k >= nvar || lo[k] == hi[k]) continue;
            double tau = (t[i] - t[0]) / span, sv = 0;
            for (int m = 0; m < LO_GUESS_MODES; m++)
                sv += a[m] * (sin((m + 1) * pi * tau + phi[m]) - sin(phi[m]));
            z[k] = fmin(hi[k], fmax(lo[k], z[k] + amp * nom[v] * sv / (2 * LO_GUESS_MODES)));
        }
    }
}

/* nlp_scaling_method user-scaling: x scaled by 1/nominal; each constraint row and the objective
 * by min(1, max_gradient / (largest entry of its gradient in the scaled variables)) at the
 * start, IPOPT's gradient-based rule in the scaled variables. Allocates (setup). 0 or -1. */
static int user_scaling(IpoptProblem p, lo_ocp *ocp, const double *z, double max_gradient)
{
    int nvar = lo_ocp_nvar(ocp), m = lo_ocp_ncon(ocp), nnz = lo_ocp_jac_nnz(ocp);
    int nv = lo_ocp_dae(ocp)->nx + lo_ocp_dae(ocp)->nu;
    const double *nom = lo_ocp_var_nominal(ocp);
    double *xs = malloc((size_t)nvar * sizeof(double)), *gs = calloc((size_t)m + 1, sizeof(double));
    double *jv = malloc((size_t)nnz * sizeof(double)), *gr = malloc((size_t)nvar * sizeof(double));
    int *jr = malloc((size_t)nnz * sizeof(int)), *jc = malloc((size_t)nnz * sizeof(int));
    int rc = -1;
    if (xs && gs && jv && gr && jr && jc && lo_ocp_eval_jacobian(ocp, z, jv) == 0 &&
        lo_ocp_eval_gradient(ocp, z, gr) == 0) {
        lo_ocp_jac_structure(ocp, jr, jc);
        for (int k = 0; k < nvar; k++)
            xs[k] = 1.0 / nom[k % nv];
        for (int k = 0; k < nnz; k++)
            gs[jr[k]] = fmax(gs[jr[k]], fabs(jv[k]) * nom[jc[k] % nv]);
        for (int r = 0; r < m; r++)
            gs[r] = gs[r] > max_gradient ? max_gradient / gs[r] : 1.0;
        double gmax = 0;
        for (int k = 0; k < nvar; k++)
            gmax = fmax(gmax, fabs(gr[k]) * nom[k % nv]);
        double os = gmax > max_gradient ? max_gradient / gmax : 1.0;
        rc = SetIpoptProblemScaling(p, os, xs, gs) ? 0 : -1;
    }
    free(xs), free(gs), free(jv), free(gr), free(jr), free(jc);
    return rc;
}

/* hessian_shift: the diagonal entries of the Hessian's pattern and the shift's factor for each:
 * IPOPT's delta_w acts on the variables it iterates on, which user-scaling divides by their
 * nominal sizes, so there the same shift is nominal^2 in our variables. Allocates. 0 or -1. */
static int hess_diagonal(solve_ctx *c, const lo_ocp *ocp, const lo_solver_options *o)
{
    int nd = 0, nv = lo_ocp_dae(ocp)->nx + lo_ocp_dae(ocp)->nu;
    int user = strcmp(o->nlp_scaling_method, "user-scaling") == 0;
    const double *nom = lo_ocp_var_nominal(ocp);
    for (int k = 0; k < c->hnnz; k++)
        nd += c->hrow[k] == c->hcol[k];
    c->hdiag = malloc(((size_t)nd + 1) * sizeof(int));
    c->dscale = malloc(((size_t)nd + 1) * sizeof(double));
    if (!c->hdiag || !c->dscale) return -1;
    nd = 0;
    for (int k = 0; k < c->hnnz; k++) {
        if (c->hrow[k] != c->hcol[k]) continue;
        double s = user ? nom[c->hrow[k] % nv] : 1.0;
        c->hdiag[nd] = k;
        c->dscale[nd++] = s * s;
    }
    c->ndiag = nd;
    c->shift_fact = o->hessian_shift;
    c->shift = 0;
    return 0;
}

/* the solve's own arrays (z, g and the context's patterns) */
static void solve_free(double *z, double *g, solve_ctx *c)
{
    free(z), free(g), free(c->jrow), free(c->jcol), free(c->hrow), free(c->hcol);
    free(c->hdiag), free(c->dscale);
}

static int alloc_result(lo_ocp_result *r, const lo_ocp *ocp)
{
    const lo_dae *d = lo_ocp_dae(ocp);
    int n = lo_ocp_nodes(ocp);
    memset(r, 0, sizeof *r);
    r->n = n, r->nx = d->nx, r->nu = d->nu, r->nf = d->nf;
    size_t nvar = (size_t)lo_ocp_nvar(ocp), m = (size_t)lo_ocp_ncon(ocp);
    r->t = malloc((size_t)n * sizeof(double));
    r->x = malloc((size_t)n * d->nx * sizeof(double));
    r->u = malloc(((size_t)n * d->nu + 1) * sizeof(double));
    r->xdot = malloc((size_t)n * d->nx * sizeof(double));
    r->lambda = calloc(m, sizeof(double));
    r->zl = calloc(nvar, sizeof(double));
    r->zu = calloc(nvar, sizeof(double));
    if (!r->t || !r->x || !r->u || !r->xdot || !r->lambda || !r->zl || !r->zu) return LO_ENOMEM;
    memcpy(r->t, lo_ocp_times(ocp), (size_t)n * sizeof(double));
    r->worst_row = -1;
    return 0;
}

int lo_ocp_solve(lo_ocp *ocp, const lo_solver_options *o, const lo_ocp_guess *guess,
                 lo_ocp_progress_fn progress, void *progress_ctx, const volatile int *cancel,
                 lo_ocp_result *res, lo_error *err)
{
    if (!ocp || !guess || !res || !guess->x || (!guess->u && lo_ocp_dae(ocp)->nu > 0))
        return lo_error_set(err, LO_EINVAL, "", "missing problem, initial guess or result");
    lo_solver_options def;
    if (!o) {
        lo_solver_options_default(&def);
        o = &def;
    }
    int rc = lo_solver_options_validate(o, err);
    if (rc) return rc;
    int have_mult = guess->lambda && guess->zl && guess->zu;
    if (!have_mult && (guess->lambda || guess->zl || guess->zu))
        return lo_error_set(err, LO_EINVAL, "/guess",
                            "a warm start needs all of lambda, zl and zu, or none");

    int nvar = lo_ocp_nvar(ocp), m = lo_ocp_ncon(ocp), nnz = lo_ocp_jac_nnz(ocp);
    double *z = malloc((size_t)nvar * sizeof(double));
    double *g = malloc(((size_t)m + 1) * sizeof(double));
    solve_ctx c = {0};
    c.jrow = malloc((size_t)nnz * sizeof(int));
    c.jcol = malloc((size_t)nnz * sizeof(int));
    if (!z || !g || !c.jrow || !c.jcol || alloc_result(res, ocp)) {
        solve_free(z, g, &c);
        lo_ocp_result_cleanup(res);
        return lo_error_set(err, LO_ENOMEM, "", "out of memory for the solve");
    }
    lo_ocp_pack(ocp, guess->x, guess->u, z);
    for (int k = 0; k < nvar; k++) {
        if (!isfinite(z[k])) {
            int node, v;
            char name[LO_OCP_NAME_MAX];
            lo_ocp_var_of(ocp, k, &node, &v);
            lo_ocp_var_name(ocp, v, name, sizeof name);
            solve_free(z, g, &c);
            lo_ocp_result_cleanup(res);
            return lo_error_set(err, LO_EINVAL, "/guess",
                                "the initial guess of %s at node %d is not finite", name, node);
        }
    }
    lo_ocp_set_row_scaling(ocp, strcmp(o->constraint_scaling, "physical") == 0);
    if (o->guess_perturbation > 0)
        perturb_guess(ocp, z, o->guess_perturbation, o->guess_seed,
                      strcmp(o->guess_perturbation_shape, "modes") == 0);
    if (have_mult) {
        memcpy(res->lambda, guess->lambda, (size_t)m * sizeof(double));
        memcpy(res->zl, guess->zl, (size_t)nvar * sizeof(double));
        memcpy(res->zu, guess->zu, (size_t)nvar * sizeof(double));
        lambda_rows(ocp, res->lambda, 0);
    }
    lo_ocp_jac_structure(ocp, c.jrow, c.jcol);
    if (strcmp(o->hessian_approximation, "exact") == 0) {
        lo_ocp_hess_set_fd(ocp, strcmp(o->hessian_fd, "central") ? LO_HESS_FORWARD
                                                                   : LO_HESS_CENTRAL);
        lo_ocp_hess_set_node_cost(ocp, strcmp(o->node_cost_hessian, "gauss-newton")
                                           ? LO_HESS_NODE_EXACT
                                           : LO_HESS_NODE_GAUSS_NEWTON);
        /* the pattern is probed at the initial guess (kept for later solves of this ocp until a
         * node cost's weight turns on or off) */
        int hn = lo_ocp_hess_prepare(ocp, z, err) ? -1 : lo_ocp_hess_nnz(ocp);
        c.hrow = hn > 0 ? malloc((size_t)hn * sizeof(int)) : NULL;
        c.hcol = hn > 0 ? malloc((size_t)hn * sizeof(int)) : NULL;
        if (!c.hrow || !c.hcol) {
            solve_free(z, g, &c);
            lo_ocp_result_cleanup(res);
            return lo_error_set(err, LO_ENOMEM, "", "out of memory for the Hessian");
        }
        lo_ocp_hess_structure(ocp, c.hrow, c.hcol);
        c.hnnz = hn;
        if (o->hessian_shift > 0 && hess_diagonal(&c, ocp, o)) {
            solve_free(z, g, &c);
            lo_ocp_result_cleanup(res);
            return lo_error_set(err, LO_ENOMEM, "", "out of memory for the Hessian");
        }
    }
    c.ocp = ocp;
    c.nnz = nnz;
    c.progress = progress;
    c.progress_ctx = progress_ctx;
    c.cancel = cancel;
    c.max_wall_s = o->max_wall_s;

    /* the constraint bounds: 0 on the intervals' rows, node 0's envelope rows one-sided (ocp.h) */
    IpoptProblem p = CreateIpoptProblem(
        nvar, (Number *)lo_ocp_lower(ocp), (Number *)lo_ocp_upper(ocp), m,
        (Number *)lo_ocp_con_lower(ocp), (Number *)lo_ocp_con_upper(ocp), nnz, c.hnnz, 0, cb_f,
        cb_g, cb_grad_f, cb_jac_g, cb_h);
    if (!p) {
        solve_free(z, g, &c);
        lo_ocp_result_cleanup(res);
        return lo_error_set(err, LO_ESOLVER, "", "IPOPT could not create the problem");
    }
    if (set_options(p, o, have_mult, lo_ocp_nodes(ocp))) {
        FreeIpoptProblem(p);
        solve_free(z, g, &c);
        lo_ocp_result_cleanup(res);
        return lo_error_set(err, LO_ESOLVER, "", "IPOPT rejected an option");
    }
    if (strcmp(o->nlp_scaling_method, "user-scaling") == 0 &&
        user_scaling(p, ocp, z, o->nlp_scaling_max_gradient)) {
        FreeIpoptProblem(p);
        solve_free(z, g, &c);
        lo_ocp_result_cleanup(res);
        return lo_error_set(err, LO_EINVAL, "/solver/nlp_scaling_method",
                            "user-scaling: the initial guess cannot be evaluated (or out of "
                            "memory); use gradient-based");
    }
    SetIntermediateCallback(p, cb_iter);
    int oom_fd = oom_watch_begin(p);

    lo_ocp_eval_stats s0, s1;
    lo_ocp_eval_stats_get(ocp, &s0);
    double obj = NAN;
    double cpu0 = lo_cpu();
    c.t_start = lo_mono();
    c.iter = 0;
    c.inf_pr = c.inf_du = NAN;
    solve_heap(1);
    int st = IpoptSolve(p, z, g, &obj, res->lambda, res->zl, res->zu, &c);
    solve_heap(0);
    res->wall_s = lo_mono() - c.t_start;
    res->cpu_s = lo_cpu() - cpu0;
    FreeIpoptProblem(p); /* closes the journal file: its lines are all written */
    c.oom = oom_watch_end(oom_fd, st);
    lo_ocp_eval_stats_get(ocp, &s1);

    res->ipopt_status = st;
    snprintf(res->message, sizeof res->message, "%s", ipopt_status_name(st));
    enum lo_solve_stop stop = stop_of(st, &c);
    res->status = lo_solve_status_of(stop);
    res->iterations = c.iter;
    res->inf_pr = c.inf_pr;
    res->inf_du = c.inf_du;
    res->eval.n_obj = s1.n_obj - s0.n_obj;
    res->eval.n_grad = s1.n_grad - s0.n_grad;
    res->eval.n_con = s1.n_con - s0.n_con;
    res->eval.n_jac = s1.n_jac - s0.n_jac;
    res->eval.n_hess = s1.n_hess - s0.n_hess;
    res->eval.hess_seconds = s1.hess_seconds - s0.hess_seconds;
    res->eval.n_domain_errors = s1.n_domain_errors - s0.n_domain_errors;
    res->eval.seconds = s1.seconds - s0.seconds;
    res->eval_s = res->eval.seconds;
    res->solver_s = fmax(0.0, res->wall_s - res->eval_s);

    lambda_rows(ocp, res->lambda, 1);
    lo_ocp_unpack(ocp, z, res->x, res->u);
    lo_ocp_xdot(ocp, z, res->xdot);
    res->nterms = lo_ocp_nterms(ocp);
    for (int k = 0; k < res->nterms; k++)
        snprintf(res->term_name[k], LO_OCP_TERM_NAME_MAX, "%s", lo_ocp_term_name(ocp, k));
    if (lo_ocp_eval_objective(ocp, z, &res->objective, res->term) != 0) {
        res->objective = NAN;
        for (int k = 0; k < res->nterms; k++)
            res->term[k] = NAN;
    }

    lo_solve_diagnose(res, ocp, z, g, o, stop, c.fatal_rc);
    solve_free(z, g, &c);
    return 0;
}
