/*
 * test_ocp_solve.c: solves problems with known optima through the whole chain (ocp.c +
 * ipopt_adapter.c + IPOPT/MUMPS) and compares with the answer.
 *
 * 1. Minimum effort rest-to-rest move of the double integrator (the pendulum with g = 0):
 *    theta from 0 to 1 rad in T = 1 s, I theta'' = tmax u, minimise (1/T) integral u^2 dt.
 *    Continuous optimum: tmax u(t) = 6 - 12 t (I = 1), J = 12/tmax^2.
 *    Backward Euler has its own closed form: with w_j = tmax u_j (j = 1..N-1) the constraints
 *    are sum_j w_j = 0 and h^2 sum_j (N - j) w_j = 1, so the least-norm w_j = alpha + beta (N - j)
 *    from a 2 x 2 normal system; the solve must hit it to solver precision. The midpoint scheme
 *    is second order: its averaged controls must match u(t) at the interval midpoints.
 * 2. The single muscle lifts its hanging mass by 2 cm and holds it (tracking + effort): the
 *    solve must converge, track the target, and its activations stay in [0, 1].
 * 3. guess_perturbation's shapes (issue 12, N against 2N): the start after 0 iterations on 21
 *    and 41 nodes of the double integrator (the 21 nodes are every second of the 41). "modes"
 *    must give the same perturbation at the shared node times (one function of time), so the
 *    largest difference quotient dx/h stays the same; "nodes" (independent noise per node)
 *    differs there and its difference quotients grow with the number of nodes.
 * 4. objective_scaling_nodes: the double integrator with the objective scaled by (41 - 1) /
 *    (2 - 1) = 40 inside IPOPT ends at the same discrete optimum, reported unscaled, by another
 *    path (after two iterations the iterates differ: the factor reached IPOPT); the value 1 is
 *    refused naming the field.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ipopt_adapter.h"
#include "lo_clock.h"
#include "lo_test.h"
#include "ocp.h"
#include "testproblems.h"

#define N 41

static lo_ocp *double_integrator(lo_pendulum *p, lo_dae *d, enum lo_ocp_scheme scheme, double *t)
{
    lo_pendulum_default(p);
    p->gravity = 0.0;
    if (lo_pendulum_dae(p, d, NULL)) return NULL;
    if (lo_ocp_grid_uniform(0.0, 1.0, N, t, NULL)) return NULL;
    lo_ocp *o = NULL;
    if (lo_ocp_create(d, N, t, scheme, &o, NULL)) return NULL;
    int u = 2;
    int rc = lo_ocp_add_effort(o, "effort", 1.0, 1, &u, NULL) < 0;
    rc |= lo_ocp_set_bounds(o, -1, u, -1.0, 1.0, NULL);
    rc |= lo_ocp_fix(o, 0, 0, 0.0, NULL) | lo_ocp_fix(o, 0, 1, 0.0, NULL);
    rc |= lo_ocp_fix(o, N - 1, 0, 1.0, NULL) | lo_ocp_fix(o, N - 1, 1, 0.0, NULL);
    if (scheme == LO_SCHEME_BACKWARD_EULER) rc |= lo_ocp_fix(o, 0, u, 0.0, NULL);
    if (rc) {
        lo_ocp_destroy(o);
        return NULL;
    }
    return o;
}

static int count_progress(void *ctx, const lo_ocp_progress *p)
{
    int *n = ctx;
    (*n)++;
    return 0;
}

static void test_double_integrator_euler(void)
{
    lo_pendulum p;
    lo_dae d;
    double t[N];
    lo_ocp *o = double_integrator(&p, &d, LO_SCHEME_BACKWARD_EULER, t);
    ASSERT_TRUE(o != NULL);
    double x[N * 2] = {0}, u[N] = {0};
    for (int k = 0; k < N; k++)
        x[2 * k] = t[k]; /* a straight line: not the answer */
    lo_solver_options so;
    lo_solver_options_default(&so);
    so.acceptable_iter = 0; /* only "optimal" counts here */
    if (getenv("LO_TEST_PRINT")) so.print_level = atoi(getenv("LO_TEST_PRINT"));
    so.tol = 1e-10;
    so.constr_viol_tol = 1e-10;
    lo_ocp_guess g = {x, u, NULL, NULL, NULL};
    lo_ocp_result r = {0};
    lo_error err;
    int calls = 0;
    double outer0 = lo_mono();
    ASSERT_INT_EQ(lo_ocp_solve(o, &so, &g, count_progress, &calls, NULL, &r, &err), 0);
    double outer = lo_mono() - outer0; /* the wall time seen from outside the library */
    EXPECT_INT_EQ(r.status, LO_OCP_OPTIMAL);
    EXPECT_STR_EQ(lo_ocp_status_name(r.status), "optimal");
    EXPECT_TRUE(calls >= r.iterations && r.iterations > 0);

    /* the discrete closed form */
    double h = 1.0 / (N - 1), s0 = N - 1, s1 = 0, s2 = 0;
    for (int j = 1; j < N; j++)
        s1 += N - j, s2 += (double)(N - j) * (N - j);
    double rhs = 1.0 / (h * h), det = s0 * s2 - s1 * s1;
    double alpha = -s1 * rhs / det, beta = s0 * rhs / det, jstar = 0;
    for (int j = 1; j < N; j++) {
        double uj = (alpha + beta * (N - j)) / p.tmax;
        EXPECT_NEAR(r.u[j], uj, 1e-6);
        jstar += h * uj * uj;
    }
    EXPECT_NEAR(r.objective, jstar, 1e-8);
    EXPECT_NEAR(r.term[0], r.objective, 1e-15);
    EXPECT_STR_EQ(r.term_name[0], "effort");
    /* and close to the continuous optimum 12/tmax^2 (first order in h) */
    EXPECT_NEAR(r.objective, 12.0 / (p.tmax * p.tmax), 0.1 * 12.0 / (p.tmax * p.tmax));
    EXPECT_NEAR(r.x[2 * (N - 1)], 1.0, 1e-12);
    EXPECT_TRUE(r.max_violation < 1e-8);
    /* xdot output: backward differences */
    EXPECT_NEAR(r.xdot[2 * 5], (r.x[2 * 5] - r.x[2 * 4]) / h, 1e-9);
    /* the reported wall time against a clock read outside the call (solver_s = wall_s - eval_s
     * by definition, so only wall_s and eval_s carry information) */
    EXPECT_TRUE(r.wall_s > 0 && r.wall_s <= outer + 1e-6);
    EXPECT_TRUE(r.wall_s >= 0.5 * outer);
    EXPECT_TRUE(r.eval_s > 0 && r.eval_s <= r.wall_s);
    EXPECT_TRUE(r.eval.n_jac > 0);
    lo_ocp_result_cleanup(&r);
    lo_ocp_result_cleanup(&r);
    lo_ocp_destroy(o);
}

static void test_double_integrator_midpoint(void)
{
    lo_pendulum p;
    lo_dae d;
    double t[N];
    lo_ocp *o = double_integrator(&p, &d, LO_SCHEME_MIDPOINT, t);
    ASSERT_TRUE(o != NULL);
    double x[N * 2] = {0}, u[N] = {0};
    for (int k = 0; k < N; k++)
        x[2 * k] = t[k];
    lo_solver_options so;
    lo_solver_options_default(&so);
    so.acceptable_iter = 0; /* only "optimal" counts here */
    if (getenv("LO_TEST_PRINT")) so.print_level = atoi(getenv("LO_TEST_PRINT"));
    so.tol = 1e-7;
    lo_ocp_guess g = {x, u, NULL, NULL, NULL};
    lo_ocp_result r = {0};
    ASSERT_INT_EQ(lo_ocp_solve(o, &so, &g, NULL, NULL, NULL, &r, NULL), 0);
    EXPECT_INT_EQ(r.status, LO_OCP_OPTIMAL);
    double umax = 6.0 / p.tmax, jc = 12.0 / (p.tmax * p.tmax);
    for (int i = 1; i < N; i++) {
        double tm = 0.5 * (t[i - 1] + t[i]);
        EXPECT_NEAR(0.5 * (r.u[i - 1] + r.u[i]), (6.0 - 12.0 * tm) / p.tmax, 1e-3 * umax);
    }
    /* second order: |J - Jc| ~ h^2 */
    EXPECT_NEAR(r.objective, jc, 2e-3 * jc);
    lo_ocp_result_cleanup(&r);
    lo_ocp_destroy(o);
}

static void test_muscle_lift(void)
{
    lo_test_muscle p;
    lo_test_muscle_default(&p);
    lo_dae d;
    ASSERT_INT_EQ(lo_test_muscle_dae(&p, &d, NULL), 0);
    enum { NM = 31 };
    double t[NM];
    ASSERT_INT_EQ(lo_ocp_grid_uniform(0.0, 0.3, NM, t, NULL), 0);
    lo_ocp *o = NULL;
    ASSERT_INT_EQ(lo_ocp_create(&d, NM, t, LO_SCHEME_BACKWARD_EULER, &o, NULL), 0);
    /* hanging at rest with a = 0.1: the tendon carries the weight */
    double a0 = 0.1, s = sqrt(p.mass * p.gravity / p.fmax / p.kse), lce0 = 0, y0 = 0;
    y0 = p.slack + p.lceopt; /* first guess of the depth, refined below */
    for (int it = 0; it < 50; it++) {
        ASSERT_INT_EQ(lo_test_muscle_equilibrium(&p, y0, a0, &lce0), 0);
        y0 = p.slack + p.lceopt * (lce0 + s);
    }
    double x0[4] = {y0, 0, a0, lce0};
    for (int v = 0; v < 4; v++)
        ASSERT_INT_EQ(lo_ocp_fix(o, 0, v, x0[v], NULL), 0);
    ASSERT_INT_EQ(lo_ocp_set_bounds(o, -1, 2, 0.0, 1.0, NULL), 0); /* a */
    ASSERT_INT_EQ(lo_ocp_set_bounds(o, -1, 3, 0.3, 2.0, NULL), 0); /* lce */
    ASSERT_INT_EQ(lo_ocp_set_bounds(o, -1, 4, 0.0, 1.0, NULL), 0); /* u */
    double data[NM], sigma = 0.01;
    int yv = 0, av = 2;
    for (int k = 0; k < NM; k++)
        data[k] = y0 - 0.02 * fmin(1.0, t[k] / 0.15);
    ASSERT_INT_EQ(lo_ocp_add_tracking(o, "tracking", 1.0, 1, &yv, data, &sigma, NULL), 0);
    ASSERT_INT_EQ(lo_ocp_add_effort(o, "effort", 1.0, 1, &av, NULL), 1);
    double x[NM * 4], u[NM];
    for (int k = 0; k < NM; k++) {
        memcpy(x + 4 * k, x0, sizeof x0);
        u[k] = a0;
    }
    lo_solver_options so;
    lo_solver_options_default(&so);
    so.acceptable_iter = 0; /* only "optimal" counts here */
    if (getenv("LO_TEST_PRINT")) so.print_level = atoi(getenv("LO_TEST_PRINT"));
    so.tol = 1e-6;
    lo_ocp_guess g = {x, u, NULL, NULL, NULL};
    lo_ocp_result r = {0};
    ASSERT_INT_EQ(lo_ocp_solve(o, &so, &g, NULL, NULL, NULL, &r, NULL), 0);
    EXPECT_INT_EQ(r.status, LO_OCP_OPTIMAL);
    EXPECT_TRUE(r.max_violation < 1e-6);
    /* the mass is lifted and held: within a few mm of the target in the second half */
    for (int k = NM / 2; k < NM; k++)
        EXPECT_NEAR(r.x[4 * k], data[k], 3e-3);
    for (int k = 0; k < NM; k++)
        EXPECT_RANGE(r.x[4 * k + 2], -1e-8, 1 + 1e-8);
    /* to hold the mass higher the fibre is shorter than at the start */
    EXPECT_TRUE(r.x[4 * (NM - 1) + 3] < lce0);
    EXPECT_TRUE(r.term[0] > 0 && r.term[1] > 0);
    lo_ocp_result_cleanup(&r);
    lo_ocp_destroy(o);
}

/* the start of a 0-iteration solve of the double integrator on n nodes of [0, 1] from the
 * straight line, perturbed by amp in shape `shape`: x[2 n] (theta, omega), 0 or -1 */
static int perturbed_start(int n, const char *shape, double amp, double *x)
{
    lo_pendulum p;
    lo_dae d;
    double t[N];
    lo_pendulum_default(&p);
    p.gravity = 0.0;
    lo_ocp *o = NULL;
    if (lo_pendulum_dae(&p, &d, NULL) || lo_ocp_grid_uniform(0.0, 1.0, n, t, NULL) ||
        lo_ocp_create(&d, n, t, LO_SCHEME_BACKWARD_EULER, &o, NULL))
        return -1;
    int u = 2, rc = lo_ocp_add_effort(o, "effort", 1.0, 1, &u, NULL) < 0;
    rc |= lo_ocp_set_bounds(o, -1, u, -1.0, 1.0, NULL);
    rc |= lo_ocp_fix(o, 0, 0, 0.0, NULL) | lo_ocp_fix(o, 0, 1, 0.0, NULL);
    double x0[N * 2] = {0}, u0[N] = {0};
    for (int k = 0; k < n; k++)
        x0[2 * k] = t[k];
    lo_solver_options so;
    lo_solver_options_default(&so);
    so.max_iter = 0;
    so.guess_perturbation = amp;
    so.guess_seed = 7;
    snprintf(so.guess_perturbation_shape, sizeof so.guess_perturbation_shape, "%s", shape);
    lo_ocp_guess g = {x0, u0, NULL, NULL, NULL};
    lo_ocp_result r = {0};
    if (!rc) rc = lo_ocp_solve(o, &so, &g, NULL, NULL, NULL, &r, NULL);
    if (!rc)
        for (int k = 0; k < 2 * n; k++)
            x[k] = r.x[k] - (k % 2 ? 0.0 : t[k / 2]); /* the perturbation alone */
    lo_ocp_result_cleanup(&r);
    lo_ocp_destroy(o);
    return rc ? -1 : 0;
}

/* largest |perturbation difference quotient| of theta over the n-node grid of [0, 1] */
static double max_quotient(const double *dx, int n)
{
    double m = 0, h = 1.0 / (n - 1);
    for (int k = 1; k < n; k++)
        m = fmax(m, fabs(dx[2 * k] - dx[2 * (k - 1)]) / h);
    return m;
}

static void test_perturbation_shapes(void)
{
    const char *shapes[] = {"modes", "nodes"};
    for (int s = 0; s < 2; s++) {
        double a[2 * N], b[2 * N], worst = 0, size = 0;
        ASSERT_INT_EQ(perturbed_start(21, shapes[s], 0.1, a), 0);
        ASSERT_INT_EQ(perturbed_start(41, shapes[s], 0.1, b), 0);
        for (int k = 1; k < 21; k++) { /* node 0 is fixed */
            worst = fmax(worst, fabs(a[2 * k] - b[4 * k]) + fabs(a[2 * k + 1] - b[4 * k + 1]));
            size = fmax(size, fabs(a[2 * k]));
        }
        double q21 = max_quotient(a, 21), q41 = max_quotient(b, 41);
        printf("   %s: largest perturbation %.4f rad, largest difference at shared times %.3g, "
               "largest dtheta/h 21 nodes %.3f, 41 nodes %.3f rad/s\n",
               shapes[s], size, worst, q21, q41);
        EXPECT_TRUE(size > 0.01 && size <= 0.1); /* 0.1 of the 1 rad nominal at most */
        if (s == 0) {
            EXPECT_TRUE(worst < 1e-12);
            EXPECT_TRUE(q41 < 1.2 * q21 && q41 > 0.8 * q21);
        } else {
            EXPECT_TRUE(worst > 1e-3);
            EXPECT_TRUE(q41 > 1.4 * q21);
        }
    }
}

static void test_objective_scaling(void)
{
    lo_pendulum p;
    lo_dae d;
    double t[N];
    double J[2], u5[2], first[2];
    int its[2];
    for (int s = 0; s < 4; s++) {
        lo_ocp *o = double_integrator(&p, &d, LO_SCHEME_BACKWARD_EULER, t);
        ASSERT_TRUE(o != NULL);
        double x[N * 2] = {0}, u[N] = {0};
        for (int k = 0; k < N; k++)
            x[2 * k] = t[k];
        lo_solver_options so;
        lo_solver_options_default(&so);
        so.acceptable_iter = 0;
        so.tol = 1e-10;
        so.constr_viol_tol = 1e-10;
        so.objective_scaling_nodes = s % 2 ? 2 : 0;
        if (s >= 2) so.max_iter = 2; /* the second iterate, at the barrier's mu_init 0.1: */
        if (getenv("LO_TEST_PRINT")) so.print_level = atoi(getenv("LO_TEST_PRINT"));
        snprintf(so.mu_strategy, sizeof so.mu_strategy, "monotone"); /* its weight shows */
        lo_ocp_guess g = {x, u, NULL, NULL, NULL};
        lo_ocp_result r = {0};
        ASSERT_INT_EQ(lo_ocp_solve(o, &so, &g, NULL, NULL, NULL, &r, NULL), 0);
        if (s < 2) {
            EXPECT_INT_EQ(r.status, LO_OCP_OPTIMAL);
            J[s] = r.objective, u5[s] = r.u[5], its[s] = r.iterations;
        } else {
            first[s - 2] = r.u[5];
        }
        lo_ocp_result_cleanup(&r);
        lo_ocp_destroy(o);
    }
    printf("   objective unscaled %.12f, scaled x40 inside IPOPT %.12f; u_5 %.9f / %.9f; "
           "iterations %d / %d\n",
           J[0], J[1], u5[0], u5[1], its[0], its[1]);
    printf("   after two iterations: u_5 %.9f unscaled, %.9f scaled\n", first[0], first[1]);
    EXPECT_TRUE(fabs(first[1] - first[0]) > 1e-6);
    EXPECT_NEAR(J[1], J[0], 1e-9 * J[0]);
    EXPECT_NEAR(u5[1], u5[0], 1e-6);
    lo_solver_options so;
    lo_solver_options_default(&so);
    so.objective_scaling_nodes = 1;
    lo_error err;
    EXPECT_INT_EQ(lo_solver_options_validate(&so, &err), LO_EINVAL);
    printf("   objective_scaling_nodes 1: %s: %s\n", err.pointer, err.text);
    EXPECT_STR_EQ(err.pointer, "/objective_scaling_nodes");
}

int main(void)
{
    TEST_RUN(test_double_integrator_euler);
    TEST_RUN(test_double_integrator_midpoint);
    TEST_RUN(test_muscle_lift);
    TEST_RUN(test_perturbation_shapes);
    TEST_RUN(test_objective_scaling);
    return TEST_DONE();
}
