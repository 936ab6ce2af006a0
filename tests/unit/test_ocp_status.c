/*
 * test_ocp_status.c: how solves end (ipopt_adapter.c). A cancel request stops the solve at the
 * iteration it was made in; iteration and wall-time limits give not_converged; contradictory
 * fixed values give infeasible; evaluation errors give failed; each with a diagnosis that names
 * the worst equation and its time, or the saturated control. Never a crash: every case must
 * return 0 from lo_ocp_solve with a status.
 *
 * The problem is the pendulum swing-up: theta from 0 (hanging) to pi (upright) in 1 s at rest,
 * minimum torque effort.
 */
#include <math.h>
#include <stdlib.h>
#include <time.h>

#include "ipopt_adapter.h"
#include "lo_test.h"
#include "ocp.h"
#include "testproblems.h"

#define N  51
#define PI 3.14159265358979323846

static lo_pendulum pend;
static lo_dae dae;
static double tgrid[N];
static double gx[N * 2], gu[N];

static lo_ocp *swing_up(double tmax, const lo_dae *d)
{
    lo_pendulum_default(&pend);
    pend.tmax = tmax;
    if (lo_pendulum_dae(&pend, &dae, NULL)) return NULL;
    if (!d) d = &dae;
    lo_ocp_grid_uniform(0.0, 1.0, N, tgrid, NULL);
    lo_ocp *o = NULL;
    if (lo_ocp_create(d, N, tgrid, LO_SCHEME_BACKWARD_EULER, &o, NULL)) return NULL;
    int u = 2;
    lo_ocp_add_effort(o, "effort", 1.0, 1, &u, NULL);
    lo_ocp_set_bounds(o, -1, u, -1.0, 1.0, NULL);
    lo_ocp_fix(o, 0, 0, 0.0, NULL);
    lo_ocp_fix(o, 0, 1, 0.0, NULL);
    lo_ocp_fix(o, 0, 2, 0.0, NULL);
    lo_ocp_fix(o, N - 1, 0, PI, NULL);
    lo_ocp_fix(o, N - 1, 1, 0.0, NULL);
    for (int k = 0; k < N; k++) {
        gx[2 * k] = PI * tgrid[k];
        gx[2 * k + 1] = PI;
        gu[k] = 0.0;
    }
    return o;
}

static int any_diag(const lo_ocp_result *r, const char *a, const char *b)
{
    for (int k = 0; k < r->ndiag; k++)
        if (strstr(r->diag[k], a) && (!b || strstr(r->diag[k], b))) return 1;
    return 0;
}

static void print_diag(const lo_ocp_result *r)
{
    fprintf(stderr, "   status %s (%s), %d iterations\n", lo_ocp_status_name(r->status), r->message,
            r->iterations);
    for (int k = 0; k < r->ndiag; k++)
        fprintf(stderr, "   diag: %s\n", r->diag[k]);
}

typedef struct stopper {
    volatile int *flag; /* set it at iteration `at` */
    int at;
    int ret_at; /* or return nonzero at this iteration */
    int last;
    double sleep_s;
} stopper;

static int on_progress(void *ctx, const lo_ocp_progress *p)
{
    stopper *s = ctx;
    s->last = p->iteration;
    if (s->sleep_s > 0) {
        struct timespec ts = {0, (long)(s->sleep_s * 1e9)};
        nanosleep(&ts, NULL);
    }
    if (s->flag && p->iteration == s->at) *s->flag = 1;
    return s->ret_at > 0 && p->iteration >= s->ret_at;
}

static void test_optimal_reference(void)
{
    lo_ocp *o = swing_up(20.0, NULL);
    ASSERT_TRUE(o != NULL);
    lo_solver_options so;
    lo_solver_options_default(&so);
    lo_ocp_guess g = {gx, gu, NULL, NULL, NULL};
    lo_ocp_result r = {0};
    ASSERT_INT_EQ(lo_ocp_solve(o, &so, &g, NULL, NULL, NULL, &r, NULL), 0);
    EXPECT_INT_EQ(r.status, LO_OCP_OPTIMAL);
    EXPECT_TRUE(r.max_violation < 1e-4);
    EXPECT_NEAR(r.x[2 * (N - 1)], PI, 1e-12);
    /* Work-energy (no damping, rest to rest): the torque's work sum tmax u_i (theta_i -
     * theta_{i-1}) lifts the mass by 2 l: W = 2 m g l = 19.62 J, up to the backward-Euler
     * discretisation (its numerical dissipation 1/2 m l^2 sum (omega_i - omega_{i-1})^2 >= 0 and
     * the right-endpoint sum of m g l sin(theta) dtheta), both O(h). */
    double W = 0, diss = 0, rise = 0, I = pend.mass * pend.length * pend.length;
    double mgl = pend.mass * pend.gravity * pend.length;
    for (int k = 1; k < N; k++) {
        double dth = r.x[2 * k] - r.x[2 * (k - 1)], dom = r.x[2 * k + 1] - r.x[2 * (k - 1) + 1];
        W += pend.tmax * r.u[k] * dth;
        diss += 0.5 * I * dom * dom;
        rise += mgl * sin(r.x[2 * k]) * dth;
    }
    fprintf(stderr, "   work %.4f J, 2 m g l = %.4f J, dissipation %.4f J, lift %.4f J\n", W,
            2 * mgl, diss, rise);
    EXPECT_NEAR(W - diss, 2 * mgl, 0.01 * 2 * mgl); /* the lift; its Riemann sum is O(h) */
    EXPECT_TRUE(W > 2 * mgl);                       /* the scheme only dissipates */
    EXPECT_NEAR(W, diss + rise, 1e-3 * W); /* the discrete energy balance, exact at the optimum */
    /* the objective is the quadrature (1/T) sum h u_i^2 of the returned controls (T = 1 s) */
    double J = 0;
    for (int k = 1; k < N; k++)
        J += (tgrid[k] - tgrid[k - 1]) * r.u[k] * r.u[k];
    EXPECT_NEAR(r.objective, J, 1e-9 * (1 + J));
    /* and bounded below by the cheapest lift: by Cauchy-Schwarz W <= tmax sqrt(J T) sqrt(int
     * omega^2 dt) with the solution's own omega */
    double om2 = 0;
    for (int k = 1; k < N; k++)
        om2 += (tgrid[k] - tgrid[k - 1]) * r.x[2 * k + 1] * r.x[2 * k + 1];
    EXPECT_TRUE(W <= pend.tmax * sqrt(J * om2) * (1 + 1e-9));
    lo_ocp_result_cleanup(&r);
    lo_ocp_destroy(o);
}

static void test_cancel_flag(void)
{
    lo_ocp *o = swing_up(20.0, NULL);
    ASSERT_TRUE(o != NULL);
    volatile int cancel = 0;
    stopper s = {&cancel, 3, 0, -1, 0};
    lo_ocp_guess g = {gx, gu, NULL, NULL, NULL};
    lo_ocp_result r = {0};
    ASSERT_INT_EQ(lo_ocp_solve(o, NULL, &g, on_progress, &s, &cancel, &r, NULL), 0);
    print_diag(&r);
    EXPECT_INT_EQ(r.status, LO_OCP_CANCELLED);
    EXPECT_STR_EQ(lo_ocp_status_name(r.status), "cancelled");
    EXPECT_INT_EQ(r.iterations, 3);
    EXPECT_INT_EQ(s.last, 3);
    EXPECT_TRUE(any_diag(&r, "cancelled at iteration 3", NULL));
    lo_ocp_result_cleanup(&r);
    lo_ocp_destroy(o);
}

static void test_cancel_callback(void)
{
    lo_ocp *o = swing_up(20.0, NULL);
    ASSERT_TRUE(o != NULL);
    stopper s = {NULL, 0, 2, -1, 0};
    lo_ocp_guess g = {gx, gu, NULL, NULL, NULL};
    lo_ocp_result r = {0};
    ASSERT_INT_EQ(lo_ocp_solve(o, NULL, &g, on_progress, &s, NULL, &r, NULL), 0);
    EXPECT_INT_EQ(r.status, LO_OCP_CANCELLED);
    EXPECT_INT_EQ(r.iterations, 2);
    lo_ocp_result_cleanup(&r);
    lo_ocp_destroy(o);
}

static void test_max_iter(void)
{
    lo_ocp *o = swing_up(20.0, NULL);
    ASSERT_TRUE(o != NULL);
    lo_solver_options so;
    lo_solver_options_default(&so);
    so.max_iter = 3;
    for (int k = 0; k < 2 * N; k++)
        gx[k] = 0.0; /* at rest hanging: far from the answer */
    lo_ocp_guess g = {gx, gu, NULL, NULL, NULL};
    lo_ocp_result r = {0};
    ASSERT_INT_EQ(lo_ocp_solve(o, &so, &g, NULL, NULL, NULL, &r, NULL), 0);
    print_diag(&r);
    EXPECT_INT_EQ(r.status, LO_OCP_NOT_CONVERGED);
    EXPECT_STR_EQ(r.message, "Maximum_Iterations_Exceeded");
    EXPECT_INT_EQ(r.iterations, 3);
    EXPECT_TRUE(any_diag(&r, "iteration limit", "max_iter 3"));
    /* the worst equation, named, with its time */
    EXPECT_TRUE(r.worst_row >= 0 && r.max_violation > so.constr_viol_tol);
    EXPECT_TRUE(any_diag(&r, "Largest constraint violation: ", "/theta"));
    EXPECT_TRUE(any_diag(&r, "Largest constraint violation: ", " at t = "));
    int node = lo_ocp_row_node(o, r.worst_row);
    char when[32];
    snprintf(when, sizeof when, "t = %.4f s", tgrid[node]);
    EXPECT_TRUE(any_diag(&r, "Largest", when));
    EXPECT_NEAR(r.worst_time, tgrid[node], 0);
    lo_ocp_result_cleanup(&r);
    lo_ocp_destroy(o);
}

static void test_infeasible(void)
{
    lo_ocp *o = swing_up(20.0, NULL);
    ASSERT_TRUE(o != NULL);
    /* theta jumps by 1 rad in the first 20 ms, but |omega| <= 1 rad/s: impossible */
    ASSERT_INT_EQ(lo_ocp_fix(o, 1, 0, 1.0, NULL), 0);
    ASSERT_INT_EQ(lo_ocp_set_bounds(o, -1, 1, -1.0, 1.0, NULL), 0);
    ASSERT_INT_EQ(lo_ocp_fix(o, 0, 1, 0.0, NULL), 0);
    ASSERT_INT_EQ(lo_ocp_fix(o, N - 1, 1, 0.0, NULL), 0);
    for (int k = 0; k < N; k++)
        gx[2 * k + 1] = 0.5;
    lo_solver_options so;
    lo_solver_options_default(&so);
    so.max_iter = 500;
    lo_ocp_guess g = {gx, gu, NULL, NULL, NULL};
    lo_ocp_result r = {0};
    ASSERT_INT_EQ(lo_ocp_solve(o, &so, &g, NULL, NULL, NULL, &r, NULL), 0);
    print_diag(&r);
    EXPECT_INT_EQ(r.status, LO_OCP_INFEASIBLE);
    EXPECT_TRUE(any_diag(&r, "could not satisfy the dynamics", NULL));
    EXPECT_TRUE(any_diag(&r, "Largest constraint violation: kinematics/theta", " at t = "));
    lo_ocp_result_cleanup(&r);
    lo_ocp_destroy(o);
}

static void test_wall_limit(void)
{
    lo_ocp *o = swing_up(20.0, NULL);
    ASSERT_TRUE(o != NULL);
    lo_solver_options so;
    lo_solver_options_default(&so);
    so.max_wall_s = 0.1;
    stopper s = {NULL, 0, 0, -1, 0.03};
    lo_ocp_guess g = {gx, gu, NULL, NULL, NULL};
    lo_ocp_result r = {0};
    ASSERT_INT_EQ(lo_ocp_solve(o, &so, &g, on_progress, &s, NULL, &r, NULL), 0);
    EXPECT_INT_EQ(r.status, LO_OCP_NOT_CONVERGED);
    EXPECT_TRUE(any_diag(&r, "wall-time limit of 0.1 s", NULL));
    EXPECT_TRUE(r.iterations <= 5); /* 30 ms per iteration: stopped after about 3 */
    lo_ocp_result_cleanup(&r);
    lo_ocp_destroy(o);
}

static void test_saturation(void)
{
    /* a weak motor: the swing-up needs full torque for much of the time */
    lo_ocp *o = swing_up(15.0, NULL);
    ASSERT_TRUE(o != NULL);
    lo_ocp_guess g = {gx, gu, NULL, NULL, NULL};
    lo_ocp_result r = {0};
    ASSERT_INT_EQ(lo_ocp_solve(o, NULL, &g, NULL, NULL, NULL, &r, NULL), 0);
    print_diag(&r);
    EXPECT_TRUE(lo_ocp_status_converged(r.status));
    EXPECT_TRUE(any_diag(&r, "u/torque is at its", "saturated"));
    lo_ocp_result_cleanup(&r);
    lo_ocp_destroy(o);
}

/* A DAE that fails where the caller says: out of domain for theta > limit, or fatally after a
 * number of calls. */
static double domain_limit = 1e9;
static long fatal_after = -1, ncalls;
static int bad_eval(void *ctx, const double *x, const double *xd, const double *u, double *f,
                    double *jx, double *jxd, double *ju)
{
    if (fatal_after >= 0 && ++ncalls > fatal_after) return LO_EINTERNAL;
    if (x[0] > domain_limit) return LO_EDOMAIN;
    return dae.eval(ctx, x, xd, u, f, jx, jxd, ju);
}

static void test_domain_errors(void)
{
    lo_pendulum_default(&pend);
    lo_pendulum_dae(&pend, &dae, NULL);
    lo_dae bad = dae;
    bad.eval = bad_eval;
    lo_ocp *o = swing_up(20.0, &bad);
    ASSERT_TRUE(o != NULL);
    bad.ctx = &pend;
    lo_ocp_guess g = {gx, gu, NULL, NULL, NULL};
    lo_ocp_result r = {0};
    /* not evaluable at the start: a result "failed", not a crash */
    domain_limit = 1.0;
    ASSERT_INT_EQ(lo_ocp_solve(o, NULL, &g, NULL, NULL, NULL, &r, NULL), 0);
    print_diag(&r);
    EXPECT_INT_EQ(r.status, LO_OCP_FAILED);
    EXPECT_TRUE(r.eval.n_domain_errors > 0);
    EXPECT_TRUE(any_diag(&r, "non-finite", NULL));
    lo_ocp_result_cleanup(&r);
    /* a domain limit just above the answer's range: IPOPT steps back and still converges */
    domain_limit = PI + 0.3;
    ASSERT_INT_EQ(lo_ocp_solve(o, NULL, &g, NULL, NULL, NULL, &r, NULL), 0);
    print_diag(&r);
    EXPECT_TRUE(lo_ocp_status_converged(r.status));
    lo_ocp_result_cleanup(&r);
    /* a fatal error in the middle of the solve */
    domain_limit = 1e9;
    fatal_after = 50 * 8;
    ncalls = 0;
    ASSERT_INT_EQ(lo_ocp_solve(o, NULL, &g, NULL, NULL, NULL, &r, NULL), 0);
    print_diag(&r);
    EXPECT_INT_EQ(r.status, LO_OCP_FAILED);
    EXPECT_TRUE(any_diag(&r, "LO_EINTERNAL", "internal error"));
    fatal_after = -1;
    lo_ocp_result_cleanup(&r);
    lo_ocp_destroy(o);
}

static void test_warm_start(void)
{
    lo_ocp *o = swing_up(20.0, NULL);
    ASSERT_TRUE(o != NULL);
    lo_ocp_guess g = {gx, gu, NULL, NULL, NULL};
    lo_ocp_result r0 = {0}, r1 = {0};
    ASSERT_INT_EQ(lo_ocp_solve(o, NULL, &g, NULL, NULL, NULL, &r0, NULL), 0);
    EXPECT_INT_EQ(r0.status, LO_OCP_OPTIMAL);
    lo_solver_options so;
    lo_solver_options_default(&so);
    so.warm_start = 1;
    so.mu_init = 1e-6;
    lo_ocp_guess w = {r0.x, r0.u, r0.lambda, r0.zl, r0.zu};
    ASSERT_INT_EQ(lo_ocp_solve(o, &so, &w, NULL, NULL, NULL, &r1, NULL), 0);
    print_diag(&r1);
    EXPECT_INT_EQ(r1.status, LO_OCP_OPTIMAL);
    EXPECT_TRUE(r1.iterations < r0.iterations / 2);
    EXPECT_NEAR(r1.objective, r0.objective, 1e-4 * r0.objective);
    fprintf(stderr, "   cold %d iterations, warm %d\n", r0.iterations, r1.iterations);
    lo_ocp_guess bad = {r0.x, r0.u, r0.lambda, NULL, NULL};
    lo_ocp_result r2 = {0};
    lo_error err;
    EXPECT_INT_EQ(lo_ocp_solve(o, &so, &bad, NULL, NULL, NULL, &r2, &err), LO_EINVAL);
    lo_ocp_result_cleanup(&r0);
    lo_ocp_result_cleanup(&r1);
    lo_ocp_result_cleanup(&r2);
    lo_ocp_destroy(o);
}

int main(void)
{
    TEST_RUN(test_optimal_reference);
    TEST_RUN(test_cancel_flag);
    TEST_RUN(test_cancel_callback);
    TEST_RUN(test_max_iter);
    TEST_RUN(test_infeasible);
    TEST_RUN(test_wall_limit);
    TEST_RUN(test_saturation);
    TEST_RUN(test_domain_errors);
    TEST_RUN(test_warm_start);
    return TEST_DONE();
}
