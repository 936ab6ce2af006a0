/*
 * solver_options.c: the solver options of a job (ipopt_adapter.h, lo_solver_options): one table
 * row per field gives its name, type, default, limits, allowed strings, unit and the sentence
 * that api/FORMATS.md and the job schema show. Defaults, validation and documentation all read
 * the table, so a new option is one row here plus one field in the struct. Nothing here knows
 * IPOPT; ipopt_adapter.c passes the validated values on (set_options there).
 *
 * The defaults were measured, not guessed: bench/README.md has the figure behind each of
 * mumps_pivot_order, mumps_mem_percent, mu_strategy, bound_push, perturb_dec_fact and the scaling
 * (bench/bench_settings.sh prints them side by side in one run).
 */
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "ipopt_adapter.h"

#define OPT_(field, t, sz, d, sd, mn, mx, ch, u, text)                                            \
    {                                                                                              \
        .name = #field, .type = t, .offset = offsetof(lo_solver_options, field), .size = sz,       \
        .def = d, .def_str = sd, .min = mn, .max = mx, .choices = ch, .unit = u, .doc = text       \
    }
#define OPT_D(field, def, mn, mx, unit, doc) OPT_(field, LO_OPT_DOUBLE, 0, def, NULL, mn, mx, NULL, unit, doc)
#define OPT_I(field, def, mn, mx, unit, doc) OPT_(field, LO_OPT_INT, 0, def, NULL, mn, mx, NULL, unit, doc)
#define OPT_S(field, def, choices, doc)                                                            \
    OPT_(field, LO_OPT_STR, LO_SOLVER_STR_MAX, 0, def, 0, 0, choices, "", doc)

static const lo_option option_table[] = {
    OPT_D(tol, 1e-4, 1e-12, 1.0, "", "IPOPT tol: convergence tolerance on the scaled NLP error"),
    OPT_D(acceptable_tol, 1e-6, 1e-12, 1e3, "",
          "IPOPT acceptable_tol: a solve that stays at this level for acceptable_iter iterations "
          "stops as 'acceptable'"),
    OPT_I(acceptable_iter, 15, 0, 1000, "", "IPOPT acceptable_iter"),
    OPT_D(constr_viol_tol, 1e-4, 1e-12, 1e3, "",
          "IPOPT constr_viol_tol: absolute constraint violation for convergence (residual units)"),
    OPT_I(max_iter, 3000, 0, 100000, "", "IPOPT max_iter: iteration limit"),
    OPT_D(max_cpu_s, 1e6, 0.01, 1e7, "s", "IPOPT max_cpu_time: CPU-time limit"),
    OPT_D(max_wall_s, 900, 0.01, 1e6, "s", "wall-time limit, checked every iteration"),
    OPT_I(print_level, 0, 0, 12, "", "IPOPT print_level: console output (0 silent)"),
    OPT_I(lbfgs_memory, 6, 1, 100, "",
          "IPOPT limited_memory_max_history: L-BFGS pairs (hessian_approximation "
          "limited-memory)"),
    OPT_I(mumps_pivot_order, 7, 0, 7, "",
          "IPOPT mumps_pivot_order: 0 AMD, 2 AMF, 3 SCOTCH, 4 PORD, 5 METIS (not in Debian's "
          "MUMPS: SCOTCH is used), 6 QAMD, 7 auto (AMF here); SCOTCH factorises 25-35 % "
          "cheaper but took another, longer path on the round-4 landing (bench/README.md)"),
    OPT_I(mumps_mem_percent, 100, 0, 100000, "%",
          "IPOPT mumps_mem_percent: MUMPS workspace beyond its estimate; IPOPT's 1000 made 40 "
          "iterations of the cold baseline cost 12.2 s CPU (2.7 s of it system time), 100 the "
          "same iterates in 6.9 s (bench/README.md)"),
    OPT_D(mumps_pivot_tol, 1e-6, 0, 1, "",
          "IPOPT mumps_pivtol: MUMPS's relative pivot threshold (larger: more stable pivots, "
          "more fill-in)"),
    OPT_D(perturb_dec_fact, 0.5, 1e-6, 0.999999, "",
          "IPOPT perturb_dec_fact: an inertia correction's first trial delta_w as a fraction of "
          "the last one (IPOPT's 1/3); the study's cold baseline took 144 iterations, 25.9 s CPU "
          "with 0.5 against 218, 41.4 s with 1/3 (0.25-0.9: 147-351 iterations of the track "
          "job, one start each; bench/README.md)"),
    OPT_D(hessian_shift, 0, 0, 0.999999, "",
          "the adapter's predicted inertia correction: the Hessian's diagonal gets this fraction "
          "of (the last shift + IPOPT's last delta_w), so a step's first factorisation is "
          "already regularised; 0: none, IPOPT's own correction only. 0.5 cut the "
          "factorisations per iteration from 2.3 to 1.4 but took more iterations at four of "
          "five cold starts (bench/README.md)"),
    OPT_D(bound_push, 1e-2, 1e-12, 1.0, "", "IPOPT bound_push: push of the start from bounds"),
    OPT_D(bound_frac, 1e-2, 1e-12, 0.5, "", "IPOPT bound_frac"),
    OPT_D(mu_init, 0.1, 1e-12, 1e3, "",
          "IPOPT mu_init: initial barrier parameter (lower it, "
          "e.g. 1e-4, for warm starts)"),
    OPT_D(nlp_scaling_max_gradient, 100, 1e-6, 1e10, "",
          "IPOPT nlp_scaling_max_gradient: gradient-based scaling target"),
    OPT_I(objective_scaling_nodes, 0, 0, 1000000, "",
          "n_ref: IPOPT's objective is multiplied by (N - 1) / (n_ref - 1) on an N-node grid "
          "(obj_scaling_factor, on top of nlp_scaling_method), so that the objective, a mean "
          "over time whose gradient and Hessian per node shrink with the step h, weighs the "
          "same per node against IPOPT's barrier, its Hessian regularisation and its tolerances "
          "on every grid; not applied at N = n_ref; 0: off (the default: on smaller test "
          "grids it changes the paths). With 60 the track job on 120 nodes from five perturbed "
          "starts took a median of 278 iterations against 574 off (60 nodes: 236), unperturbed "
          "216 against 246 (bench/README.md, round 7)"),
    OPT_D(guess_perturbation, 0, 0, 1, "",
          "seeded perturbation of the initial guess: every free variable moves by up to this "
          "fraction of its nominal size (1 m, 1 rad, 10 rad/s, 1 for activations and "
          "excitations), at random in the shape guess_perturbation_shape, clipped to its "
          "bounds; 0: none (cold-start spread, bench/bench_coldstart.sh)"),
    OPT_I(guess_seed, 1, 0, 1000000000, "", "seed of guess_perturbation"),
    OPT_S(guess_perturbation_shape, "modes", "modes|nodes",
          "shape of guess_perturbation: modes, per variable the same smooth function of time "
          "on every grid (three random sine modes over the grid's span, zero at its start, "
          "sampled at the nodes; N and 2N nodes start from the same trajectory); nodes, independent noise at every "
          "node (rounds 3-6: at 2N nodes twice the noise in the difference quotients)"),
    OPT_I(warm_start, 0, 0, 1, "",
          "1: warm start: warm_start_init_point yes when multipliers are given, and the start is "
          "pushed from its bounds by only warm_start_push"),
    OPT_D(warm_start_push, 1e-6, 1e-12, 0.5, "",
          "IPOPT warm_start_bound_push / _frac / _mult_bound_push, or bound_push / bound_frac "
          "of a warm start without multipliers"),
    OPT_D(warm_start_mu_init, 1e-5, 1e-12, 1e3, "",
          "IPOPT mu_init of a warm start with multipliers (the smaller of it and mu_init); it acts "
          "only under warm_start_mu_strategy monotone (IPOPT's adaptive strategy ignores "
          "mu_init). 1e-5 is about where the monotone rule ends at tol 1e-4 (its floor "
          "tol / (barrier_tol_factor + 1) = 9.1e-6), so the stage solves one barrier problem: "
          "the study's ACL stage took 88 iterations in-process against 98 with 1e-4, the sweep's "
          "0 -> 0.3 -> 1 stages 34 and 22 against 55 and 54; 1e-6 and 1e-7 took 159 and 228 "
          "(bench/README.md, round 6)"),
    OPT_I(stage_warm_start, 1, 0, 1, "",
          "1: later stages of a study or sweep start from the previous stage's primal and dual "
          "solution (as warm_start 1 with its multipliers); 0: from its primal solution only, "
          "with a cold start's pushes and barrier"),
    OPT_D(stage_continuation, 0.3, 0, 0.99, "",
          "f: a later stage of a study or sweep that starts from w = 0 (the baseline) with its "
          "multipliers and has an ACL weight w > 0 is solved at f w first, then at w from that "
          "solution (the stage's iterations and times are the sum; solver.continuation_weight "
          "names f w); 0: in one solve. 0.3: the study's ACL stage 83 iterations, 11.3 s CPU "
          "against 88, 15.2 s; the noisy landing's 73, 9.8 s against 97, 16.2 s; 0.1 and 0.5 "
          "took 113 and 100 against 83 from a stored baseline (bench/README.md, round 6)"),
    OPT_S(hessian_approximation, "exact", "exact|limited-memory",
          "IPOPT hessian_approximation: exact, the Hessian of the Lagrangian from "
          "core/ocp_hessian.c (differences of the exact Jacobians over a colouring; the study's "
          "cold baseline optimal in 144 iterations, 26 s CPU at the defaults on the round-4 "
          "landing, bench/README.md); "
          "limited-memory, L-BFGS with lbfgs_memory pairs"),
    OPT_S(hessian_fd, "forward", "forward|central",
          "differences of the exact Jacobians for the exact Hessian: forward (one evaluation "
          "per colour) or central (two, more accurate)"),
    OPT_S(node_cost_hessian, "exact", "exact|gauss-newton",
          "Hessian of J_acl (the node cost): exact (differences of its gradient) or "
          "gauss-newton (grad r grad r^T of its residuals F_ACL / c: positive semidefinite, "
          "no inertia correction from J_acl, but only linear convergence near the end: the ACL "
          "stage from the stored baseline took 131 iterations against 84 exact, "
          "bench/README.md round 6)"),
    OPT_S(mu_strategy, "adaptive", "monotone|adaptive", "IPOPT mu_strategy"),
    OPT_S(warm_start_mu_strategy, "monotone", "monotone|adaptive",
          "IPOPT mu_strategy of a warm start with multipliers (a later stage of a study or "
          "sweep): IPOPT's adaptive strategy ignores mu_init, so warm_start_mu_init acts only "
          "under monotone; the study's ACL stage took 78 iterations, 16 s CPU with monotone "
          "against 173, 30-35 s with adaptive (bench/README.md)"),
    OPT_S(print_timing_statistics, "no", "no|yes",
          "IPOPT print_timing_statistics: with print_level >= 3, where IPOPT's time went "
          "(LinearSystemFactorization and LinearSystemBackSolve are MUMPS; bench/bench_solve.sh)"),
    OPT_S(nlp_scaling_method, "gradient-based", "gradient-based|user-scaling|none",
          "IPOPT nlp_scaling_method on top of constraint_scaling: gradient-based (IPOPT's "
          "row scaling at the start), user-scaling (variables by their nominal sizes, rows and "
          "objective gradient-based in those variables, computed by the adapter), or none"),
    OPT_S(constraint_scaling, "physical", "physical|none",
          "physical: each constraint row in the nominal unit of its kind (multibody rows in "
          "body weights / body-weight-metres, muscle rows in Fmax, kinematic rows in m/s or "
          "rad/s; api/FORMATS.md), so constr_viol_tol is in those units; none: residuals in "
          "their own units (N, N m, ...)"),
    OPT_S(jacobian, "exact", "exact|finite-difference",
          "exact: our sparse Jacobian; finite-difference: IPOPT's jacobian_approximation "
          "finite-difference-values (for benchmarks)"),
    OPT_S(linear_solver, "mumps", "mumps", "IPOPT linear_solver"),
};

const lo_option *lo_solver_option_table(int *count)
{
    if (count) *count = (int)(sizeof option_table / sizeof option_table[0]);
    return option_table;
}

void lo_solver_options_default(lo_solver_options *o)
{
    memset(o, 0, sizeof *o);
    lo_option_defaults(option_table, (int)(sizeof option_table / sizeof option_table[0]), o);
}

int lo_solver_options_validate(const lo_solver_options *o, lo_error *err)
{
    if (!o) return lo_error_set(err, LO_EINVAL, "", "no solver options");
    int n;
    const lo_option *t = lo_solver_option_table(&n);
    for (int k = 0; k < n; k++) {
        char ptr[64];
        snprintf(ptr, sizeof ptr, "/%s", t[k].name);
        int rc = lo_option_check(&t[k], o, t[k].max, ptr, err);
        if (rc) return rc;
    }
    if (o->objective_scaling_nodes == 1)
        return lo_error_set(err, LO_EINVAL, "/objective_scaling_nodes",
                            "objective_scaling_nodes must be 0 (off) or a node count of at "
                            "least 2, not 1");
    return 0;
}
