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
/* Node 0's muscles at the solution r against the envelope (ocp.h, "Node 0"): the contraction
 * rows evaluated here from the model at (x_0, lcedot = -vmax, u_0) (must be >= 0) and at
 * (x_0, +vmax, u_0) (must be <= 0) [Fmax]. *viol: the largest violation; *slack: the smallest
 * distance of a row from its bound (0: the envelope binds), *worst its muscle. */
static void node0_envelope(lo_model *m, const lo_ocp_result *r, double *viol, double *slack,
                           int *worst)
{
    double vmax = lo_model_params_of(m)->muscle_shared.vmax;
    double xd[LO_NX] = {0}, f[LO_NX];
    *viol = 0, *slack = INFINITY, *worst = 0;
    for (int side = 0; side < 2; side++) {
        for (int j = 0; j < LO_NMUS; j++)
            xd[LO_X_LCE + j] = side ? vmax : -vmax;
        ASSERT_INT_EQ(lo_model_eval(m, r->x, xd, r->u, f, NULL, NULL, NULL), 0);
        for (int j = 0; j < LO_NMUS; j++) {
            double g = side ? -f[LO_F_CON + j] : f[LO_F_CON + j]; /* >= 0 when satisfied */
            *viol = fmax(*viol, -g);
            if (g < *slack) *slack = g, *worst = j;
        }
    }
}

/* initial_rows: impose node 0's envelope of the contraction rows (ocp.h, "Node 0"). u_0 enters
 * nothing either way (backward Euler; the contraction rows have no u): it is fixed. */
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
    int rows0[LO_NX];
    double xdl[LO_NX], xdh[LO_NX];
    int n0 = lo_ocp_model_initial_envelope(m, rows0, xdl, xdh, LO_NX);
    ASSERT_INT_EQ(n0, LO_NMUS);
    if (!initial_rows) n0 = 0;
    ASSERT_INT_EQ(lo_ocp_set_initial_rows(o, n0, rows0, xdl, xdh, &err), 0);
    EXPECT_INT_EQ(lo_ocp_ncon(o), (NN - 1) * LO_NX + 2 * n0);
    EXPECT_INT_EQ(lo_ocp_controls_at_node0(o), 0);
    if (initial_rows) {
        /* node 0's rows come after the intervals', lower points then upper ones, named as the
         * DAE's, at node 0 */
        int last = (NN - 1) * LO_NX + 2 * n0 - 1;
        lo_ocp_row_name(o, (NN - 1) * LO_NX + n0 - 1, name, sizeof name);
        EXPECT_STR_EQ(name, "contraction/tibialis_anterior_l");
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
        ASSERT_INT_EQ(lo_ocp_fix(o, 0, LO_NX + j, 0.05, &err), 0); /* unused */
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
    /* node 0's muscles against the envelope: free, the optimum leaves it (the force-velocity
     * curve cannot make node 0's force); imposed, it holds and binds (the bounds reached IPOPT:
     * with gl = gu = 0 the rows would be equations, with no bounds at all it would be left) */
    double viol0 = 0, slack0 = 0;
    int wj = 0;
    node0_envelope(m, &r, &viol0, &slack0, &wj);
    double lmax = 0;
    for (int k = 0; k < 2 * n0; k++)
        lmax = fmax(lmax, fabs(r.lambda[(NN - 1) * LO_NX + k]));
    fprintf(stderr, "   node 0 (%s): largest envelope violation %.3g Fmax, smallest slack %.3g "
                    "(%s), largest multiplier of node 0's rows %.3g\n",
            initial_rows ? "envelope imposed" : "free", viol0, slack0, lo_muscle_name(wj), lmax);
    if (initial_rows) {
        EXPECT_TRUE(viol0 < 1e-5);
        EXPECT_TRUE(fabs(slack0) < 1e-5); /* binds */
        EXPECT_TRUE(lmax > 1e-4);
        /* one-sided: both points' rows hold, and only a binding row has a sizeable multiplier */
        double *g = malloc(sizeof(double) * lo_ocp_ncon(o));
        const double *gl = lo_ocp_con_lower(o), *gu = lo_ocp_con_upper(o);
        double *z = malloc(sizeof(double) * lo_ocp_nvar(o));
        for (int k = 0; k < NN; k++) {
            memcpy(z + k * (LO_NX + LO_NU), r.x + k * LO_NX, sizeof(double) * LO_NX);
            memcpy(z + k * (LO_NX + LO_NU) + LO_NX, r.u + k * LO_NU, sizeof(double) * LO_NU);
        }
        ASSERT_INT_EQ(lo_ocp_eval_constraints(o, z, g), 0);
        free(z);
        int nbind = 0;
        for (int k = (NN - 1) * LO_NX; k < lo_ocp_ncon(o); k++) {
            EXPECT_TRUE(g[k] >= gl[k] - 1e-6 && g[k] <= gu[k] + 1e-6);
            /* complementarity: a row with a sizeable multiplier sits on its bound */
            EXPECT_TRUE(fabs(r.lambda[k] * g[k]) < 1e-7);
            if (fabs(r.lambda[k]) > 1e-4) {
                nbind++;
                char rn[LO_OCP_NAME_MAX];
                lo_ocp_row_name(o, k, rn, sizeof rn);
                fprintf(stderr, "   binds: %s at lcedot = %s, lambda %.3g, row %.3g\n", rn,
                        k < (NN - 1) * LO_NX + n0 ? "-vmax" : "+vmax", r.lambda[k], g[k]);
            }
        }
        fprintf(stderr, "   node 0: %d of %d envelope rows bind\n", nbind, 2 * n0);
        EXPECT_TRUE(nbind > 0);
        free(g);
    } else {
        EXPECT_TRUE(viol0 > 1e-3);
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

/* the touchdown with node 0's envelope of the contraction rows */
static void test_skier_touchdown_initial_rows(void)
{
    skier_case(0.03, -1.0, 0.0, 1, 1);
}

/* The envelope's contract (ocp.h, "Node 0") for the skier's declared rows: each contraction row
 * is non-increasing in its own lcedot over [-vmax, vmax] (41 velocities, at 30 states: a in
 * [0, 1], lce and the posture varied) and does not depend on any other xdot component (changing
 * all the others at random leaves it bit-for-bit the same). Prints the largest increase found
 * and the flattest slope. */
static void test_envelope_rows_monotone(void)
{
    lo_model_params mp;
    lo_model_params_default(&mp);
    lo_model *m = NULL;
    ASSERT_INT_EQ(lo_model_create(&mp, &m, NULL), 0);
    int rows[LO_NX];
    double xdl[LO_NX], xdh[LO_NX];
    ASSERT_INT_EQ(lo_ocp_model_initial_envelope(m, rows, xdl, xdh, LO_NX), LO_NMUS);
    double vmax = mp.muscle_shared.vmax;
    for (int j = 0; j < LO_NMUS; j++) {
        EXPECT_INT_EQ(rows[j], LO_F_CON + j);
        EXPECT_NEAR(xdl[LO_X_LCE + j], -vmax, 0);
        EXPECT_NEAR(xdh[LO_X_LCE + j], vmax, 0);
    }
    srand(7);
    double worst_rise = -INFINITY, flattest = INFINITY;
    for (int c = 0; c < 30; c++) {
        double q[LO_NQ], qd[LO_NQ] = {0}, x[LO_NX], u[LO_NU] = {0};
        crouch(q);
        for (int k = 3; k < LO_NQ; k++)
            q[k] += 0.3 * (2.0 * rand() / RAND_MAX - 1.0);
        ASSERT_INT_EQ(lo_model_equilibrium_state(m, q, qd, NULL, 0.05, x), 0);
        for (int j = 0; j < LO_NMUS; j++) {
            x[LO_X_A + j] = (double)rand() / RAND_MAX;
            x[LO_X_LCE + j] += 0.2 * (2.0 * rand() / RAND_MAX - 1.0);
        }
        double prev[LO_NX], f[LO_NX], fo[LO_NX], xd[LO_NX] = {0}, xo[LO_NX];
        for (int s = 0; s <= 40; s++) {
            double v = -vmax + 2.0 * vmax * s / 40;
            for (int j = 0; j < LO_NMUS; j++)
                xd[LO_X_LCE + j] = v;
            ASSERT_INT_EQ(lo_model_eval(m, x, xd, u, f, NULL, NULL, NULL), 0);
            for (int j = 0; j < LO_NMUS && s > 0; j++) {
                double slope = (f[LO_F_CON + j] - prev[LO_F_CON + j]) / (2.0 * vmax / 40);
                worst_rise = fmax(worst_rise, slope);
                flattest = fmin(flattest, -slope);
            }
            memcpy(prev, f, sizeof f);
            /* the other derivative components do not matter */
            for (int k = 0; k < LO_NX; k++)
                xo[k] = k >= LO_X_LCE ? xd[k] : 5.0 * (2.0 * rand() / RAND_MAX - 1.0);
            ASSERT_INT_EQ(lo_model_eval(m, x, xo, u, fo, NULL, NULL, NULL), 0);
            for (int j = 0; j < LO_NMUS; j++)
                EXPECT_TRUE(fo[LO_F_CON + j] == f[LO_F_CON + j]);
        }
    }
    fprintf(stderr, "   contraction rows over lcedot in [-%g, %g] Lceopt/s: largest slope %.3g "
                    "Fmax s/Lceopt (must be < 0), flattest descent %.3g\n",
            vmax, vmax, worst_rise, flattest);
    EXPECT_TRUE(worst_rise < 0);
    lo_model_destroy(m);
}

int main(void)
{
    TEST_RUN(test_envelope_rows_monotone);
    TEST_RUN(test_skier_flight);
    TEST_RUN(test_skier_touchdown);
    TEST_RUN(test_skier_touchdown_initial_rows);
    return TEST_DONE();
}
