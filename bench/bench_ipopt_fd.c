/*
 * bench_ipopt_fd.c: what the exact sparse constraint Jacobian buys over IPOPT's own
 * finite-difference Jacobian (option jacobian_approximation finite-difference-values, present in
 * Debian's IPOPT 3.11.9), on the same problems from the same initial guess, in one run:
 *
 *   1. the pendulum swing-up (testproblems.h): theta 0 -> pi in 1 s at rest, minimum torque
 *      effort, backward Euler on N nodes (default 101);
 *   2. the full skier (core/model.h) in the 50 ms of flight before a touchdown on 8 nodes,
 *      tracking a crouched posture (eq. 4) + effort (eq. 5, w = 10) + xdot regularisation
 *      (weight 1e-3), initial hip fixed (eq. 3c); as in tests/unit/test_ocp_skier.c.
 *
 * For each: status, iterations, wall and CPU time of the solve (on a shared machine wall time
 * includes waiting for a core, so the ratios use CPU time), time inside our evaluations (for
 * finite differences this includes IPOPT's perturbation loop, which calls our constraint
 * evaluation once per variable group), CPU time per iteration and per iteration per node, and
 * the speed-up exact vs finite differences (whole solve and per iteration, since the two can
 * take different iteration counts).
 *
 * Observed with Debian's 3.11.9: its finite-difference Jacobian (one-sided, relative step
 * findiff_perturbation 1e-7, one constraint evaluation per free variable) makes the solves
 * erratic: on the bounded pendulum and on the skier it does not converge within the iteration
 * limit, and even on the 5-node double integrator (linear constraints) it needs 40-2400
 * iterations depending on the control bounds, against 7 with the exact Jacobian. So the
 * per-iteration ratio is the clean cost figure, and the whole-solve ratio a lower bound.
 *
 * Usage: bench_ipopt_fd [pendulum_nodes] [skier_max_iter]     (defaults 101, 1000)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ipopt_adapter.h"
#include "model.h"
#include "ocp.h"
#include "testproblems.h"

#define PI  3.14159265358979323846
#define DEG (PI / 180.0)

static void report(const char *what, int nodes, const lo_ocp_result *r)
{
    int it = r->iterations > 0 ? r->iterations : 1;
    printf("  %-18s %-13s %5d iter  wall %8.3f s  cpu %8.3f s  eval %7.3f s  "
           "cpu %7.3f ms/iter  %6.3f ms/iter/node  max viol %.1e  J %.6g\n",
           what, lo_ocp_status_name(r->status), r->iterations, r->wall_s, r->cpu_s, r->eval_s,
           1e3 * r->cpu_s / it, 1e3 * r->cpu_s / it / nodes, r->max_violation, r->objective);
}

static void compare(const char *name, int nodes, const lo_ocp_result *ex, const lo_ocp_result *fd)
{
    double pe = ex->cpu_s / (ex->iterations > 0 ? ex->iterations : 1);
    double pf = fd->cpu_s / (fd->iterations > 0 ? fd->iterations : 1);
    printf("  => %s: exact Jacobian is %.2fx faster for the whole solve (CPU time; %.2fx in wall "
           "time), %.2fx per iteration%s\n\n",
           name, fd->cpu_s / ex->cpu_s, fd->wall_s / ex->wall_s, pf / pe,
           fd->status > LO_OCP_ACCEPTABLE && ex->status <= LO_OCP_ACCEPTABLE
               ? "; finite differences did not converge, so the whole-solve figure is a lower "
                 "bound"
               : "");
}

static int run_pair(lo_ocp *o, int nodes, const lo_solver_options *base, const lo_ocp_guess *g,
                    const char *name)
{
    lo_solver_options so = *base;
    lo_ocp_result ex = {0}, fd = {0};
    lo_error err;
    snprintf(so.jacobian, sizeof so.jacobian, "exact");
    if (lo_ocp_solve(o, &so, g, NULL, NULL, NULL, &ex, &err)) {
        fprintf(stderr, "%s: %s\n", name, err.text);
        return 1;
    }
    report("exact Jacobian", nodes, &ex);
    snprintf(so.jacobian, sizeof so.jacobian, "finite-difference");
    if (lo_ocp_solve(o, &so, g, NULL, NULL, NULL, &fd, &err)) {
        fprintf(stderr, "%s: %s\n", name, err.text);
        lo_ocp_result_cleanup(&ex);
        return 1;
    }
    report("finite differences", nodes, &fd);
    compare(name, nodes, &ex, &fd);
    lo_ocp_result_cleanup(&ex);
    lo_ocp_result_cleanup(&fd);
    return 0;
}

static int bench_pendulum(int n)
{
    lo_pendulum p;
    lo_pendulum_default(&p);
    lo_dae d;
    lo_pendulum_dae(&p, &d, NULL);
    double *t = malloc(sizeof(double) * n), *x = malloc(sizeof(double) * 2 * n);
    double *u = calloc((size_t)n, sizeof(double));
    lo_ocp_grid_uniform(0, 1, n, t, NULL);
    lo_ocp *o = NULL;
    if (lo_ocp_create(&d, n, t, LO_SCHEME_BACKWARD_EULER, &o, NULL)) return 1;
    int uv = 2;
    lo_ocp_add_effort(o, "effort", 1.0, 1, &uv, NULL);
    lo_ocp_set_bounds(o, -1, uv, -1, 1, NULL);
    lo_ocp_fix(o, 0, 0, 0, NULL);
    lo_ocp_fix(o, 0, 1, 0, NULL);
    lo_ocp_fix(o, 0, 2, 0, NULL);
    lo_ocp_fix(o, n - 1, 0, PI, NULL);
    lo_ocp_fix(o, n - 1, 1, 0, NULL);
    for (int k = 0; k < n; k++)
        x[2 * k] = PI * t[k], x[2 * k + 1] = PI;
    lo_solver_options so;
    lo_solver_options_default(&so);
    so.tol = 1e-8;
    lo_ocp_guess g = {x, u, NULL, NULL, NULL};
    printf("pendulum swing-up, %d nodes, %d variables, %d constraints, %d Jacobian entries\n", n,
           lo_ocp_nvar(o), lo_ocp_ncon(o), lo_ocp_jac_nnz(o));
    int rc = run_pair(o, n, &so, &g, "pendulum");
    lo_ocp_destroy(o);
    free(t), free(x), free(u);
    return rc;
}

static int bench_skier(int max_iter)
{
    enum { NN = 8 };
    static const int tracked[9] = {LO_Q_TRUNK_TX, LO_Q_TRUNK_TY, LO_Q_TRUNK_TILT,
                                   LO_Q_HIP_R,    LO_Q_KNEE_R,   LO_Q_ANKLE_R,
                                   LO_Q_HIP_L,    LO_Q_KNEE_L,   LO_Q_ANKLE_L};
    lo_model_params mp;
    lo_model_params_default(&mp);
    mp.slope = 0;
    lo_model *m = NULL;
    lo_error err;
    if (lo_model_create(&mp, &m, &err)) {
        fprintf(stderr, "model: %s\n", err.text);
        return 1;
    }
    lo_dae dae;
    lo_ocp_dae_from_model(m, &dae, NULL);
    double q[LO_NQ] = {0}, qd[LO_NQ] = {0}, x0[LO_NX], xd0[LO_NX] = {0};
    for (int s = 0; s < 2; s++) {
        int h = s ? LO_Q_HIP_L : LO_Q_HIP_R;
        q[h] = 60 * DEG, q[h + 1] = -40 * DEG, q[h + 2] = 10 * DEG;
    }
    q[LO_Q_TRUNK_TILT] = -(60 - 40 + 10) * DEG;
    q[LO_Q_TRUNK_TY] = 1.0;
    lo_model_equilibrium_state(m, q, qd, NULL, 0.05, x0);
    lo_model_outputs out;
    lo_model_outputs_eval(m, x0, xd0, &out);
    double low = 1e9;
    for (int c = 0; c < LO_NCONTACT; c++)
        low = fmin(low, out.contact_point[c][1]);
    q[LO_Q_TRUNK_TY] += 0.3 - low;
    const double v0 = -2.0, grav = 9.81;
    double t[NN], data[9 * NN], sigma[9];
    lo_ocp_grid_uniform(0.0, 0.05, NN, t, NULL);
    lo_ocp *o = NULL;
    if (lo_ocp_create(&dae, NN, t, LO_SCHEME_BACKWARD_EULER, &o, &err)) return 1;
    for (int s = 0; s < 9; s++) {
        sigma[s] = s < 2 ? 0.02 : 2 * DEG;
        for (int k = 0; k < NN; k++)
            data[s * NN + k] =
                q[tracked[s]] +
                (tracked[s] == LO_Q_TRUNK_TY ? v0 * t[k] - 0.5 * grav * t[k] * t[k] : 0.0);
    }
    int act[LO_NMUS];
    for (int j = 0; j < LO_NMUS; j++)
        act[j] = LO_X_A + j;
    lo_ocp_add_tracking(o, "tracking", 1.0, 9, tracked, data, sigma, NULL);
    lo_ocp_add_effort(o, "effort", 10.0, LO_NMUS, act, NULL);
    lo_ocp_add_regularization(o, "regularization", 1e-3, LO_REG_XDOT, 0, NULL, NULL);
    for (int j = 0; j < LO_NMUS; j++) {
        lo_ocp_set_bounds(o, -1, LO_NX + j, 0.0, 1.0, NULL);
        lo_ocp_set_bounds(o, -1, LO_X_A + j, 0.0, 1.0, NULL);
        lo_ocp_set_bounds(o, -1, LO_X_LCE + j, 0.2, 2.5, NULL);
        lo_ocp_fix(o, 0, LO_NX + j, 0.05, NULL);
    }
    lo_ocp_fix(o, 0, LO_Q_TRUNK_TX, q[LO_Q_TRUNK_TX], NULL);
    lo_ocp_fix(o, 0, LO_Q_TRUNK_TY, q[LO_Q_TRUNK_TY], NULL);
    double *gx = malloc(sizeof(double) * NN * LO_NX), *gu = malloc(sizeof(double) * NN * LO_NU);
    for (int k = 0; k < NN; k++) {
        double qk[LO_NQ], qdk[LO_NQ] = {0};
        memcpy(qk, q, sizeof qk);
        for (int s = 0; s < 9; s++)
            qk[tracked[s]] = data[s * NN + k];
        qdk[LO_Q_TRUNK_TY] = v0 - grav * t[k];
        lo_model_equilibrium_state(m, qk, qdk, NULL, 0.05, gx + k * LO_NX);
        for (int j = 0; j < LO_NU; j++)
            gu[k * LO_NU + j] = 0.05;
    }
    lo_solver_options so;
    lo_solver_options_default(&so);
    so.max_iter = max_iter;
    so.max_wall_s = 600;
    lo_ocp_guess g = {gx, gu, NULL, NULL, NULL};
    printf("skier flight posture, %d nodes, %d variables, %d constraints, %d Jacobian entries\n",
           NN, lo_ocp_nvar(o), lo_ocp_ncon(o), lo_ocp_jac_nnz(o));
    int rc = run_pair(o, NN, &so, &g, "skier");
    lo_ocp_destroy(o);
    lo_model_destroy(m);
    free(gx), free(gu);
    return rc;
}

int main(int argc, char **argv)
{
    int n = argc > 1 ? atoi(argv[1]) : 101;
    int skier_iter = argc > 2 ? atoi(argv[2]) : 1000;
    if (n < 3 || n > LO_OCP_MAX_NODES || skier_iter < 1 || skier_iter > 100000) {
        fprintf(stderr, "usage: bench_ipopt_fd [pendulum_nodes 3..%d] [skier_max_iter]\n",
                LO_OCP_MAX_NODES);
        return 2;
    }
    printf("IPOPT %s, limited-memory Hessian, MUMPS; exact sparse Jacobian vs IPOPT's "
           "finite-difference-values\n\n",
           lo_ipopt_version());
    int rc = bench_pendulum(n);
    rc |= bench_skier(skier_iter);
    return rc;
}
