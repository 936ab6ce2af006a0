/*
 * ipopt_adapter.h: solves an lo_ocp (ocp.h) with IPOPT (Waechter & Biegler 2006) and turns the
 * outcome into a result a person can act on. ipopt_adapter.c is the only file of landopt that
 * includes an IPOPT header (Debian's 3.11.9 C interface).
 *
 * What it does: passes the solver options (below, one table drives defaults, limits and docs)
 * to IPOPT with the exact Hessian of the Lagrangian (ocp.h, ocp_hessian.c; the default) or
 * L-BFGS (hessian_approximation limited-memory) and MUMPS; reports every iteration to a
 * progress callback, which can stop the solve (cancel) and which is also where the wall-time
 * limit is enforced (IPOPT 3.11 has only a CPU-time limit); maps IPOPT's return status to
 * optimal | acceptable | not_converged | infeasible | cancelled | failed; and writes a diagnosis:
 * the largest constraint violations (equation name and node time), variables at a bound over a
 * large part of the grid (saturated muscles), evaluation errors, and what to try. A solver failure
 * is a result (lo_ocp_solve returns 0), never a crash; evaluation errors of the DAE (LO_EDOMAIN)
 * make the callbacks return FALSE so IPOPT backtracks.
 *
 * Times: wall time of the solve, time inside our evaluations (lo_ocp_eval_*), and the rest
 * (IPOPT + MUMPS) as their difference.
 */
#ifndef LO_IPOPT_ADAPTER_H
#define LO_IPOPT_ADAPTER_H

#include <stddef.h>

#include "lo_error.h"
#include "lo_option.h"
#include "ocp.h"

#define LO_SOLVER_STR_MAX 32

/* Solver options. Strings are IPOPT's own values. Defaults: lo_solver_options_default. */
typedef struct lo_solver_options {
    double tol;                      /* IPOPT tol: scaled NLP error [-] */
    double acceptable_tol;           /* acceptable_tol [-] */
    int acceptable_iter;             /* iterations at acceptable level before stopping [-] */
    double constr_viol_tol;          /* absolute constraint violation for convergence [-] */
    int max_iter;                    /* iterations */
    double max_cpu_s;                /* IPOPT max_cpu_time [s] */
    double max_wall_s;               /* wall-time limit, enforced by the adapter [s] */
    int print_level;                 /* 0 (silent) .. 12 */
    int lbfgs_memory;                /* limited_memory_max_history [-] */
    int mumps_pivot_order;           /* mumps_pivot_order: 0 AMD, 2 AMF, 3 SCOTCH, 4 PORD, 5 METIS,
                                        6 QAMD, 7 automatic (default) */
    int mumps_mem_percent;           /* mumps_mem_percent [%] */
    double mumps_pivot_tol;          /* mumps_pivtol: MUMPS's relative pivot threshold [-] */
    double perturb_dec_fact;         /* IPOPT perturb_dec_fact: first trial of an inertia
                                        correction, as a fraction of the last one [-] */
    double hessian_shift;            /* the adapter's predicted inertia correction: the Hessian's
                                        diagonal gets hessian_shift (last shift + IPOPT's last
                                        delta_w); 0: none (ipopt_adapter.c) [-] */
    double bound_push;               /* bound_push [-] */
    double bound_frac;               /* bound_frac [-] */
    double mu_init;                  /* mu_init [-] */
    double nlp_scaling_max_gradient; /* nlp_scaling_max_gradient [-] */
    int objective_scaling_nodes;     /* n_ref: obj_scaling_factor (N - 1) / (n_ref - 1); 0 off */
    double guess_perturbation;       /* relative size of a seeded perturbation of the initial
                                        guess (cold-start studies), in nominal variable sizes [-] */
    int guess_seed;                  /* its seed [-] */
    int warm_start;                  /* 1: warm_start_init_point yes (uses the guess's multipliers
                                        when given) with the warm_start_* pushes below */
    double warm_start_push;          /* warm_start_bound_push and warm_start_mult_bound_push [-] */
    double warm_start_mu_init;       /* mu_init of a warm start with multipliers (the smaller of
                                        it and mu_init) [-] */
    double stage_continuation;       /* f in [0, 1): a later stage from w0 = 0 to w > 0 is
                                        solved at f w first (api/runner.c; 0: off) */
    int stage_warm_start;            /* 1: later stages of a study or sweep start from the
                                        previous stage's primal and dual solution (api/runner.c) */
    char hessian_approximation[LO_SOLVER_STR_MAX]; /* "exact" | "limited-memory" */
    char hessian_fd[LO_SOLVER_STR_MAX];            /* "forward" | "central" */
    char node_cost_hessian[LO_SOLVER_STR_MAX];     /* "exact" | "gauss-newton" (J_acl) */
    char guess_perturbation_shape[LO_SOLVER_STR_MAX]; /* "modes" | "nodes" (ipopt_adapter.c) */
    char mu_strategy[LO_SOLVER_STR_MAX];        /* "monotone" | "adaptive" */
    char warm_start_mu_strategy[LO_SOLVER_STR_MAX]; /* mu_strategy of a warm start with
                                                     * multipliers: "monotone" | "adaptive" */
    char print_timing_statistics[LO_SOLVER_STR_MAX]; /* "no" | "yes" */
    char nlp_scaling_method[LO_SOLVER_STR_MAX]; /* "gradient-based" | "user-scaling" | "none" */
    char constraint_scaling[LO_SOLVER_STR_MAX]; /* "physical" (ocp.h, Scaling) | "none" */
    char jacobian[LO_SOLVER_STR_MAX];           /* "exact" | "finite-difference" (IPOPT's own
                                                   jacobian_approximation; benchmarks only) */
    char linear_solver[LO_SOLVER_STR_MAX];      /* "mumps" */
} lo_solver_options;

void lo_solver_options_default(lo_solver_options *o);
/* Checks every field against the table's limits and allowed strings; err->pointer is
 * "/<field name>" (the caller prefixes its own path). */
int lo_solver_options_validate(const lo_solver_options *o, lo_error *err);

/* The options table (core/solver_options.c): one lo_option row per field (lo_option.h), for
 * parsing, validation and documentation; static, *count rows. */
const lo_option *lo_solver_option_table(int *count);

/* Initial guess: per-node x[n * nx], u[n * nu] (required), and for warm starts optionally the
 * multipliers of a previous solve of a problem with the same shape (lambda[ncon], zl[nvar],
 * zu[nvar]; all or none). All borrowed. */
typedef struct lo_ocp_guess {
    const double *x, *u;
    const double *lambda, *zl, *zu;
} lo_ocp_guess;

/* One iteration, as reported to the progress callback. */
typedef struct lo_ocp_progress {
    int iteration;
    double objective, inf_pr, inf_du, mu;
    int restoration;  /* 1 in IPOPT's restoration phase */
    double elapsed_s; /* since the solve started [s] */
} lo_ocp_progress;
/* Called on every iteration; returning nonzero stops the solve with status cancelled. */
typedef int (*lo_ocp_progress_fn)(void *ctx, const lo_ocp_progress *p);

enum lo_ocp_status {
    LO_OCP_OPTIMAL = 0,
    LO_OCP_ACCEPTABLE,
    LO_OCP_NOT_CONVERGED, /* iteration, CPU or wall limit, or stalled */
    LO_OCP_INFEASIBLE,    /* locally infeasible, restoration failed */
    LO_OCP_CANCELLED,
    LO_OCP_FAILED,       /* evaluation errors, invalid numbers, solver errors */
    LO_OCP_OUT_OF_MEMORY /* MUMPS INFO(1) = -13 or IPOPT's allocator failed (address-space limit) */
};
const char *lo_ocp_status_name(int status); /* "optimal", ..., "failed", "out_of_memory" */
/* 1 for a converged solve (optimal or acceptable), else 0: the core's form of
 * lo_result_status_ok (api/result.h), which reads the status name. */
int lo_ocp_status_converged(int status);

#define LO_OCP_DIAG_MAX 16
#define LO_OCP_DIAG_LEN 384

/* The outcome of a solve. lo_ocp_solve allocates the arrays; lo_ocp_result_cleanup frees them
 * (safe on a zeroed struct and twice). */
typedef struct lo_ocp_result {
    int status;           /* enum lo_ocp_status */
    int ipopt_status;     /* IPOPT's ApplicationReturnStatus value */
    char message[96];     /* IPOPT's name of it, e.g. "Solve_Succeeded" */
    int n, nx, nu, nf;    /* grid nodes and DAE sizes */
    double *t;            /* [n] node times [s] */
    double *x, *u, *xdot; /* [n * nx], [n * nu], [n * nx]: final iterate (see lo_ocp_xdot) */
    double *lambda;       /* [ncon] constraint multipliers (lo_ocp_ncon) */
    double *zl, *zu;      /* [n (nx + nu)] bound multipliers (for a warm start) */
    int nterms;
    char term_name[LO_OCP_MAX_TERMS][LO_OCP_TERM_NAME_MAX];
    double term[LO_OCP_MAX_TERMS]; /* weighted objective terms at the final iterate */
    double objective;              /* their sum */
    int iterations;
    double inf_pr, inf_du; /* last reported by IPOPT (inf_pr: max constraint violation) */
    double max_violation;  /* max |g| at the final iterate, unscaled */
    int worst_row;         /* its row, or -1 */
    double worst_time;     /* node time of that row [s] */
    double wall_s;         /* whole solve [s] */
    double eval_s;         /* inside our evaluations [s] */
    double solver_s;       /* the rest: IPOPT + MUMPS [s] */
    double cpu_s;          /* CPU time of this process during the solve [s] (wall_s includes
                              waiting for a core on a loaded machine; cpu_s does not) */
    lo_ocp_eval_stats eval;
    int ndiag;
    char diag[LO_OCP_DIAG_MAX][LO_OCP_DIAG_LEN]; /* sentences, worst first */
} lo_ocp_result;

void lo_ocp_result_cleanup(lo_ocp_result *r);

/* Solves ocp from guess with options o (validated here). progress (may be NULL) is called every
 * iteration; cancel (may be NULL) is polled every iteration and stops the solve when nonzero.
 * Returns 0 whenever *res holds a result, whatever its status; LO_EINVAL for invalid options or
 * guess, LO_ENOMEM, LO_ESOLVER when IPOPT could not even be set up. res must be zeroed or
 * cleaned up before the call. */
int lo_ocp_solve(lo_ocp *ocp, const lo_solver_options *o, const lo_ocp_guess *guess,
                 lo_ocp_progress_fn progress, void *progress_ctx, const volatile int *cancel,
                 lo_ocp_result *res, lo_error *err);

/* The IPOPT version the adapter was built against ("3.11.9" where known). Static string. */
const char *lo_ipopt_version(void);

#endif
