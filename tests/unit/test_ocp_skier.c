/*
 * test_ocp_skier.c: the full 25-DOF skier (core/model.h) as a DAE through the collocation and
 * IPOPT (ocp.h, ipopt_adapter.h), on a short coarse grid: 50 ms, 8 nodes, level snow, tracking a
 * crouched posture (knees 40 deg flexed) and a hip path; two cases: the 50 ms of flight before a
 * touchdown (skis 0.3 m above the snow, sinking at 2 m/s, projectile hip path) and a touchdown
 * inside the window (skis 3 cm above the snow, sinking at 1 m/s) with the paper's objective
 * (tracking eq. 4 on the 9 tracked signals + effort eq. 5 with w = 10), a small xdot
 * regularisation (weight 1e-3) and its initial-hip constraint (eq. 3c). Initial guess from the data
 * as the paper builds it: q from the data, qdot = 0, low activations (0.05) and fibre lengths from
 * static muscle equilibrium.
 *
 * Checks: the solve converges (optimal or acceptable), the dynamics hold at the solution, the
 * posture is tracked within a few degrees, the snow carries the skier at the end exactly in the
 * touchdown case, the initial hip equals the data, every excitation and
 * activation stays in [0, 1], and the row names of the diagnosis are the model's. Also prints
 * iterations and time per iteration per node (the figure bench/bench_ipopt_fd.c reports).
 */
#include <math.h>
#include <stdlib.h>

#include "ipopt_adapter.h"
#include "lo_test.h"
#include "model.h"
#include "muscle.h"
#include "ocp.h"

#define NN  8
#define DEG (M_PI / 180.0)

static const int tracked[9] = {LO_Q_TRUNK_TX, LO_Q_TRUNK_TY, LO_Q_TRUNK_TILT,
                               LO_Q_HIP_R,    LO_Q_KNEE_R,   LO_Q_ANKLE_R,
                               LO_Q_HIP_L,    LO_Q_KNEE_L,   LO_Q_ANKLE_L};

static void crouch(double *q)
{
    memset(q, 0, LO_NQ * sizeof(double));
    for (int s = 0; s < 2; s++) {
        int h = s ? LO_Q_HIP_L : LO_Q_HIP_R;
        q[h] = 60 * DEG;
        q[h + 1] = -40 * DEG;
        q[h + 2] = 10 * DEG;
    }
    q[LO_Q_TRUNK_TILT] = -(60 - 40 + 10) * DEG;
    q[LO_Q_TRUNK_TY] = 1.0;
}

/* height: lowest ski point above the snow at t = 0 [m]; v0: hip velocity normal to the snow
 * [m/s]; grav: gravity in the hip data (9.81 for a projectile, 0 for a straight line). */
/* Node 0's muscles at the solution r: the largest residual of the activation and contraction
 * rows at node 0's point (x_0, (x_1 - x_0)/h_1, u_0) [1/s, Fmax], evaluated here from the model,
 * and the largest ratio of a muscle's force to what the force-velocity curve allows at node 0,
 * Fmax (gmax a + F_PEE(lce) + damping max(lcedot, 0)) (F1 <= 1, F2 <= gmax). */
static void node0_muscles(lo_model *m, const lo_ocp_result *r, double h1, double *res,
                          double *ratio, int *worst)
{
    const lo_model_params *p = lo_model_params_of(m);
    const lo_muscle_shared *ms = &p->muscle_shared;
    const double *x0 = r->x, *x1 = r->x + LO_NX;
    double xd[LO_NX], f[LO_NX], F[LO_NMUS];
    for (int k = 0; k < LO_NX; k++)
        xd[k] = (x1[k] - x0[k]) / h1;
    ASSERT_INT_EQ(lo_model_eval(m, x0, xd, r->u, f, NULL, NULL, NULL), 0);
    ASSERT_INT_EQ(lo_model_muscle_forces(m, x0, F, NULL), 0);
    *res = 0, *ratio = 0, *worst = 0;
    for (int j = 0; j < LO_NMUS; j++) {
        *res = fmax(*res, fmax(fabs(f[LO_F_ACT + j]), fabs(f[LO_F_CON + j])));
        double lce = x0[LO_X_LCE + j], pee;
        lo_muscle_pee(&p->muscles[j], ms, lce, &pee, NULL);
        double cap = p->muscles[j].fmax * (ms->gmax * x0[LO_X_A + j] + pee +
                                           ms->damping * fmax(xd[LO_X_LCE + j], 0.0));
        double q = F[j] / (cap + 1.0);
        if (q > *ratio) *ratio = q, *worst = j;
    }
}

/* initial_rows: impose the muscles' rows at node 0 too (ocp.h, "Node 0"; u_0 is then free and
 * meaningful); without them u_0 is fixed, as it enters nothing. */
static void skier_case(double height, double v0, double grav, int expect_contact,
                       int initial_rows)
{
    lo_model_params mp;
    lo_model_params_default(&mp);
    mp.slope = 0;
    lo_model *m = NULL;
    ASSERT_INT_EQ(lo_model_create(&mp, &m, NULL), 0);
    lo_dae dae;
    ASSERT_INT_EQ(lo_ocp_dae_from_model(m, &dae, NULL), 0);
    char name[LO_OCP_NAME_MAX];

    /* the posture with the skis `height` above the snow, sinking at v0 */
    double q[LO_NQ], qd[LO_NQ] = {0}, x0[LO_NX], xd0[LO_NX] = {0};
    crouch(q);
    ASSERT_INT_EQ(lo_model_equilibrium_state(m, q, qd, NULL, 0.05, x0), 0);
    lo_model_outputs out;
    ASSERT_INT_EQ(lo_model_outputs_eval(m, x0, xd0, &out), 0);
    double low = 1e9;
    for (int c = 0; c < LO_NCONTACT; c++)
        low = fmin(low, out.contact_point[c][1]);
    q[LO_Q_TRUNK_TY] += height - low;

    double t[NN];
    ASSERT_INT_EQ(lo_ocp_grid_uniform(0.0, 0.05, NN, t, NULL), 0);
    lo_ocp *o = NULL;
    lo_error err;
    ASSERT_INT_EQ(lo_ocp_create(&dae, NN, t, LO_SCHEME_BACKWARD_EULER, &o, &err), 0);
    lo_ocp_row_name(o, LO_F_MB + LO_Q_KNEE_R, name, sizeof name);
    EXPECT_STR_EQ(name, "multibody/knee_angle_r");
    lo_ocp_var_name(o, LO_NX + LO_M_VASTI_R, name, sizeof name);
    EXPECT_STR_EQ(name, "u/vasti_r");
    int rows0[LO_NX], n0 = initial_rows ? lo_ocp_model_initial_rows(rows0, LO_NX) : 0;
    ASSERT_INT_EQ(lo_ocp_set_initial_rows(o, n0, rows0, &err), 0);
    EXPECT_INT_EQ(lo_ocp_ncon(o), (NN - 1) * LO_NX + n0);
    EXPECT_INT_EQ(lo_ocp_controls_at_node0(o), initial_rows);
    if (initial_rows) {
        EXPECT_INT_EQ(n0, 2 * LO_NMUS);
        /* node 0's rows come after the intervals', named as the DAE's, at node 0 */
        int last = (NN - 1) * LO_NX + n0 - 1;
        lo_ocp_row_name(o, last, name, sizeof name);
        EXPECT_STR_EQ(name, "contraction/tibialis_anterior_l");
        EXPECT_INT_EQ(lo_ocp_row_node(o, last), 0);
        EXPECT_INT_EQ(lo_ocp_row_dae(o, last), LO_F_CON + LO_NMUS - 1);
        EXPECT_INT_EQ(lo_ocp_row_node(o, (NN - 1) * LO_NX - 1), NN - 1);
    }

    double data[9 * NN], sigma[9];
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
    ASSERT_INT_EQ(lo_ocp_add_tracking(o, "tracking", 1.0, 9, tracked, data, sigma, &err), 0);
    ASSERT_INT_EQ(lo_ocp_add_effort(o, "effort", 10.0, LO_NMUS, act, &err), 1);
    /* without it L-BFGS crawls (not converged in 1000 iterations: the untracked, lightly damped
     * ski joints); with 1e-3 it converges in about 300, with 1e-4 in about 700 */
    ASSERT_INT_EQ(lo_ocp_add_regularization(o, "regularization", 1e-3, LO_REG_XDOT, 0, NULL, &err),
                  2);
    for (int j = 0; j < LO_NMUS; j++) {
        ASSERT_INT_EQ(lo_ocp_set_bounds(o, -1, LO_NX + j, 0.0, 1.0, &err), 0);
        ASSERT_INT_EQ(lo_ocp_set_bounds(o, -1, LO_X_A + j, 0.0, 1.0, &err), 0);
        ASSERT_INT_EQ(lo_ocp_set_bounds(o, -1, LO_X_LCE + j, 0.2, 2.5, &err), 0);
        if (!initial_rows) ASSERT_INT_EQ(lo_ocp_fix(o, 0, LO_NX + j, 0.05, &err), 0); /* unused */
    }
    /* eq. 3c: the initial hip position equals the data */
    ASSERT_INT_EQ(lo_ocp_fix(o, 0, LO_Q_TRUNK_TX, q[LO_Q_TRUNK_TX], &err), 0);
    ASSERT_INT_EQ(lo_ocp_fix(o, 0, LO_Q_TRUNK_TY, q[LO_Q_TRUNK_TY], &err), 0);

    /* the paper's initial guess: q from the data, qdot by differentiation, low activations,
     * fibre lengths from static equilibrium */
    double *gx = malloc(sizeof(double) * NN * LO_NX), *gu = malloc(sizeof(double) * NN * LO_NU);
    for (int k = 0; k < NN; k++) {
        double qk[LO_NQ], qdk[LO_NQ] = {0};
        memcpy(qk, q, sizeof qk);
        for (int s = 0; s < 9; s++)
            qk[tracked[s]] = data[s * NN + k];
        qdk[LO_Q_TRUNK_TY] = v0 - grav * t[k];
        ASSERT_INT_EQ(lo_model_equilibrium_state(m, qk, qdk, NULL, 0.05, gx + k * LO_NX), 0);
        for (int j = 0; j < LO_NU; j++)
            gu[k * LO_NU + j] = 0.05;
    }
    lo_solver_options so;
    lo_solver_options_default(&so);
    so.max_iter = 1000;
    so.max_wall_s = 600; /* a bound against hangs only: under ASan on a loaded machine 60 s was too little */
    if (getenv("LO_TEST_PRINT")) so.print_level = atoi(getenv("LO_TEST_PRINT"));

    lo_ocp_guess g = {gx, gu, NULL, NULL, NULL};
    lo_ocp_result r = {0};
    ASSERT_INT_EQ(lo_ocp_solve(o, &so, &g, NULL, NULL, NULL, &r, &err), 0);
    fprintf(stderr,
            "skier, %d nodes: %s (%s), %d iterations, %.2f s wall (%.3f s in our "
            "evaluations), %.3f ms per iteration per node, max violation %.2g\n",
            NN, lo_ocp_status_name(r.status), r.message, r.iterations, r.wall_s, r.eval_s,
            1e3 * r.wall_s / (r.iterations > 0 ? r.iterations : 1) / NN, r.max_violation);
    for (int k = 0; k < r.ndiag; k++)
        fprintf(stderr, "   diag: %s\n", r.diag[k]);
    EXPECT_TRUE(lo_ocp_status_converged(r.status));
    EXPECT_TRUE(r.max_violation < 1e-3);
    for (int s = 0; s < 9; s++)
        for (int k = 0; k < NN; k++)
            EXPECT_NEAR(r.x[k * LO_NX + tracked[s]], data[s * NN + k], 3 * sigma[s]);
    EXPECT_NEAR(r.x[LO_Q_TRUNK_TX], q[LO_Q_TRUNK_TX], 0);
    EXPECT_NEAR(r.x[LO_Q_TRUNK_TY], q[LO_Q_TRUNK_TY], 0);
    for (int k = 0; k < NN; k++)
        for (int j = 0; j < LO_NMUS; j++) {
            EXPECT_RANGE(r.u[k * LO_NU + j], -1e-6, 1 + 1e-6);
            EXPECT_RANGE(r.x[k * LO_NX + LO_X_A + j], -1e-6, 1 + 1e-6);
        }
    EXPECT_TRUE(r.term[0] >= 0 && r.term[1] > 0 && r.term[2] > 0);
    /* node 0's muscles: with the rows they hold there and the forces are the curve's */
    double res0 = 0, ratio0 = 0;
    int wj = 0;
    node0_muscles(m, &r, t[1] - t[0], &res0, &ratio0, &wj);
    fprintf(stderr, "   node 0 (%s): largest muscle-row residual %.3g, largest force / "
                    "force-velocity bound %.3g (%s)\n",
            initial_rows ? "muscle rows imposed" : "free", res0, ratio0, lo_muscle_name(wj));
    if (initial_rows) {
        EXPECT_TRUE(res0 < 1e-3);
        EXPECT_TRUE(ratio0 < 1.0);
    }
    /* the snow carries the skier at the end exactly when the skis have reached it */
    ASSERT_INT_EQ(lo_model_outputs_eval(m, r.x + (NN - 1) * LO_NX, r.xdot + (NN - 1) * LO_NX, &out),
                  0);
    double fn = out.snow_force[0][1] + out.snow_force[1][1];
    fprintf(stderr, "   snow normal force at t = %.3f s: %.0f N\n", t[NN - 1], fn);
    if (expect_contact)
        EXPECT_TRUE(fn > 100.0);
    else
        EXPECT_TRUE(fn < 5.0); /* the smoothed snow model pulls a little even above the snow */
    lo_ocp_result_cleanup(&r);
    free(gx), free(gu);
    lo_ocp_destroy(o);
    lo_model_destroy(m);
}

/* the 50 ms of flight before a touchdown: skis 0.3 m above the snow, sinking at 2 m/s, the hip
 * data a projectile path */
static void test_skier_flight(void)
{
    skier_case(0.3, -2.0, 9.81, 0, 0);
}

/* a touchdown inside the window: skis 3 cm above the snow, the hip data sinking 5 cm at 1 m/s,
 * so the skis meet the snow after about 30 ms and the snow contact must carry the skier */
static void test_skier_touchdown(void)
{
    skier_case(0.03, -1.0, 0.0, 1, 0);
}

/* the touchdown with the muscles' rows at node 0 too */
static void test_skier_touchdown_initial_rows(void)
{
    skier_case(0.03, -1.0, 0.0, 1, 1);
}

int main(void)
{
    TEST_RUN(test_skier_flight);
    TEST_RUN(test_skier_touchdown);
    TEST_RUN(test_skier_touchdown_initial_rows);
    return TEST_DONE();
}
