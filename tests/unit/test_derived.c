/*
 * test_derived.c: the per-node quantity table of core/derived.h against the model it reads:
 * every series name is unique and has a unit; the paper's conventions (knee flexion = -knee
 * angle, trunk lean = slope - tilt, moments in the paper's signs per kg, snow totals the sum of
 * the skis, knee loads in N and BW agree); node 0 reports no equation-of-motion forces; J_acl's
 * step is the window overlap times 1/2 ((F_R/c)^2 + (F_L/c)^2) and 0 outside the window; the
 * centre of pressure of a flat, evenly sunk ski is its midpoint (ski.center_x ahead of the ankle).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "derived.h"
#include "lo_test.h"
#include "model.h"

/* The value of the series named name at the node, or NAN when the table has no such series. */
static double value_of(const lo_derived_node *nd, const char *name)
{
    int nrows;
    const lo_derived_info *t = lo_derived_table(&nrows);
    char nm[96];
    for (int d = 0; d < nrows; d++)
        for (int i = 0; i < t[d].count; i++)
            if (!lo_derived_name(&t[d], i, nm, sizeof nm) && !strcmp(nm, name))
                return t[d].evaluate(nd, i);
    fprintf(stderr, "no series %s\n", name);
    return NAN;
}

static void names_are_unique_with_units(void)
{
    int nrows, total = 0;
    const lo_derived_info *t = lo_derived_table(&nrows);
    char seen[128][96];
    for (int d = 0; d < nrows; d++) {
        EXPECT_TRUE(t[d].unit && *t[d].unit && t[d].doc && strstr(t[d].name, "%s"));
        for (int i = 0; i < t[d].count; i++) {
            ASSERT_TRUE(total < 128);
            ASSERT_INT_EQ(lo_derived_name(&t[d], i, seen[total], sizeof seen[total]), 0);
            for (int j = 0; j < total; j++)
                if (!strcmp(seen[j], seen[total])) {
                    fprintf(stderr, "duplicate series %s\n", seen[j]);
                    EXPECT_TRUE(0);
                }
            total++;
        }
    }
    fprintf(stderr, "%d rows, %d series; first %s, last %s\n", nrows, total, seen[0],
            seen[total - 1]);
    EXPECT_INT_EQ(total, LO_NMUS + 6 + 6 + 6 + 6 + 4 + 20 + 7);
    char small[8];
    EXPECT_INT_EQ(lo_derived_name(&t[0], 0, small, sizeof small), LO_ELIMIT);
}

static void conventions_follow_the_model(void)
{
    lo_model_params p;
    lo_model_params_default(&p);
    lo_model *m = NULL;
    ASSERT_INT_EQ(lo_model_create(&p, &m, NULL), 0);
    double x[LO_NX], xdot[LO_NX];
    for (int k = 0; k < LO_NX; k++)
        x[k] = 0.1 * sin(1.0 + k), xdot[k] = 0.3 * cos(2.0 + k);
    x[LO_Q_TRUNK_TY] = 0.95; /* skis on the snow: contact forces */
    for (int i = 0; i < LO_NMUS; i++)
        x[LO_X_A + i] = 0.3, x[LO_X_LCE + i] = 1.0;
    lo_derived_node nd;
    ASSERT_INT_EQ(lo_derived_node_eval(m, 3, x, xdot, &nd), 0);
    ASSERT_TRUE(nd.have_outputs && nd.have_knee[0] && nd.have_knee[1]);
    double bw = lo_model_params_body_weight(&p);
    EXPECT_NEAR(value_of(&nd, "angle/knee_flexion_r_deg"), -x[LO_Q_KNEE_R] * 180 / M_PI, 1e-12);
    EXPECT_NEAR(value_of(&nd, "angle/trunk_lean_deg"),
                (p.slope - x[LO_Q_TRUNK_TILT]) * 180 / M_PI, 1e-12);
    EXPECT_NEAR(value_of(&nd, "angle/ankle_dorsiflexion_l_deg"), x[LO_Q_ANKLE_L] * 180 / M_PI,
                1e-12);
    EXPECT_NEAR(value_of(&nd, "moment/knee_r_nm_per_kg"),
                nd.out.net_moment[LO_Q_KNEE_R] * lo_model_paper_moment_sign(LO_Q_KNEE_R) /
                    p.body_mass,
                1e-12);
    EXPECT_NEAR(value_of(&nd, "muscle_force/vasti_l"), nd.out.muscle_force[LO_M_VASTI_L], 0);
    double tot = value_of(&nd, "snow/total_normal_bw");
    fprintf(stderr, "snow normal: right %.4g, left %.4g, total %.4g BW\n",
            value_of(&nd, "snow/r_normal_bw"), value_of(&nd, "snow/l_normal_bw"), tot);
    EXPECT_NEAR(tot, value_of(&nd, "snow/r_normal_bw") + value_of(&nd, "snow/l_normal_bw"),
                1e-12 * (1 + fabs(tot)));
    EXPECT_NEAR(value_of(&nd, "snow/l_tangential_bw"), nd.out.snow_force[1][0] / bw, 1e-12);
    EXPECT_NEAR(value_of(&nd, "knee_l/F_acl_bw") * bw, value_of(&nd, "knee_l/F_acl_n"),
                1e-9 * (1 + value_of(&nd, "knee_l/F_acl_n")));
    EXPECT_NEAR(value_of(&nd, "knee_r/Ftf_n"), nd.knee[0].ftf, 0);

    /* node 0: the forces of the equations of motion are not defined; state functions are */
    ASSERT_INT_EQ(lo_derived_node_eval(m, 0, x, xdot, &nd), 0);
    EXPECT_TRUE(isnan(value_of(&nd, "moment/hip_l_nm_per_kg")));
    EXPECT_TRUE(isnan(value_of(&nd, "snow/total_normal_bw")));
    EXPECT_TRUE(isnan(value_of(&nd, "knee_r/F_acl_n")));
    EXPECT_TRUE(isfinite(value_of(&nd, "muscle_force/soleus_r")));
    EXPECT_TRUE(isfinite(value_of(&nd, "angle/hip_flexion_r_deg")));
    EXPECT_NEAR(lo_derived_acl_step(&nd, -0.01, 0.01, 0, 0.05, 1000), 0, 0);

    /* J_acl: overlap of (t_prev, t] with [ta, tb] times 1/2 sum (F/c)^2 */
    ASSERT_INT_EQ(lo_derived_node_eval(m, 1, x, xdot, &nd), 0);
    double fr = nd.knee[0].f_acl / 1000, fl = nd.knee[1].f_acl / 1000;
    EXPECT_NEAR(lo_derived_acl_step(&nd, -0.01, 0.01, 0, 0.05, 1000),
                0.01 * 0.5 * (fr * fr + fl * fl), 1e-15);
    EXPECT_NEAR(lo_derived_acl_step(&nd, 0.04, 0.06, 0, 0.05, 1000),
                0.01 * 0.5 * (fr * fr + fl * fl), 1e-15);
    EXPECT_NEAR(lo_derived_acl_step(&nd, 0.06, 0.08, 0, 0.05, 1000), 0, 0);
    lo_model_destroy(m);
}

/* The centre of pressure, by hand: standing upright on flat skis (every coordinate 0, at rest)
 * sunk 10 mm, the nine contact points of a ski are equally deep and carry equal forces, so the
 * centre of pressure is their mean, the ski's midpoint: ski.center_x ahead of the ankle; with
 * straight legs the knee is above the ankle, so the knee is center_x behind it. Lifted clear of
 * the snow, the centre of pressure is undefined. */
static void centre_of_pressure_by_hand(void)
{
    lo_model_params p;
    lo_model_params_default(&p);
    lo_model *m = NULL;
    ASSERT_INT_EQ(lo_model_create(&p, &m, NULL), 0);
    double x[LO_NX] = {0}, xdot[LO_NX] = {0};
    for (int i = 0; i < LO_NMUS; i++)
        x[LO_X_A + i] = 0.05, x[LO_X_LCE + i] = 1.0;
    lo_model_outputs out;
    x[LO_Q_TRUNK_TY] = 1.0;
    ASSERT_INT_EQ(lo_model_outputs_eval(m, x, xdot, &out), 0);
    x[LO_Q_TRUNK_TY] -= out.contact_point[0][1] + 0.010; /* every point 10 mm deep */
    lo_derived_node nd;
    ASSERT_INT_EQ(lo_derived_node_eval(m, 2, x, xdot, &nd), 0);
    ASSERT_TRUE(nd.have_outputs);
    for (int c = 1; c < LO_NCONTACT; c++)
        EXPECT_NEAR(nd.out.contact_point[c][1], nd.out.contact_point[0][1], 1e-12);
    const char *ahead[2] = {"snow/r_cop_ahead_of_ankle_m", "snow/l_cop_ahead_of_ankle_m"};
    const char *lever[2] = {"snow/r_knee_ahead_of_cop_m", "snow/l_knee_ahead_of_cop_m"};
    for (int sd = 0; sd < 2; sd++) {
        double a = value_of(&nd, ahead[sd]), k = value_of(&nd, lever[sd]);
        fprintf(stderr, "standing, side %d: cop %.6f m ahead of the ankle (ski.center_x %.3f), "
                "knee %.6f m ahead of it\n", sd, a, p.ski.center_x, k);
        EXPECT_NEAR(a, p.ski.center_x, 1e-9);
        EXPECT_NEAR(k, -p.ski.center_x, 1e-9);
    }
    x[LO_Q_TRUNK_TY] += 0.2; /* in the air */
    ASSERT_INT_EQ(lo_derived_node_eval(m, 2, x, xdot, &nd), 0);
    EXPECT_TRUE(isnan(value_of(&nd, "snow/r_cop_ahead_of_ankle_m")));
    EXPECT_TRUE(isnan(value_of(&nd, "snow/l_knee_ahead_of_cop_m")));
    lo_model_destroy(m);
}

/* The quasi-static moment: with zero accelerations in xdot it is the net moment itself; the
 * inertial rest, net minus quasi-static, is M(q) qddot's row, so linear in the accelerations:
 * doubling them doubles it (the snow and velocity terms do not depend on qddot). */
static void quasistatic_moment_is_the_zero_acceleration_part(void)
{
    lo_model_params p;
    lo_model_params_default(&p);
    lo_model *m = NULL;
    ASSERT_INT_EQ(lo_model_create(&p, &m, NULL), 0);
    double x[LO_NX], xdot[LO_NX], xdot2[LO_NX];
    for (int k = 0; k < LO_NX; k++)
        x[k] = 0.1 * sin(1.0 + k), xdot[k] = 0.3 * cos(2.0 + k);
    x[LO_Q_TRUNK_TY] = 0.95; /* skis on the snow */
    for (int i = 0; i < LO_NMUS; i++)
        x[LO_X_A + i] = 0.3, x[LO_X_LCE + i] = 1.0;
    const char *names[3] = {"hip_r", "knee_r", "ankle_l"};
    lo_derived_node nd;
    double inertial[3];
    for (int pass = 0; pass < 3; pass++) {
        for (int k = 0; k < LO_NX; k++) /* pass 0: accelerations zero; 1: xdot; 2: doubled */
            xdot2[k] = (k >= LO_X_QD && k < LO_X_QD + LO_NQ) ? (pass == 0 ? 0 : pass * xdot[k])
                                                             : xdot[k];
        ASSERT_INT_EQ(lo_derived_node_eval(m, 2, x, xdot2, &nd), 0);
        ASSERT_TRUE(nd.have_static);
        for (int j = 0; j < 3; j++) {
            char a[96], b[96];
            snprintf(a, sizeof a, "moment/%s_nm_per_kg", names[j]);
            snprintf(b, sizeof b, "moment/%s_quasistatic_nm_per_kg", names[j]);
            double net = value_of(&nd, a), qs = value_of(&nd, b);
            if (pass == 0) EXPECT_NEAR(net, qs, 1e-9 * (1 + fabs(net)));
            if (pass == 1) inertial[j] = net - qs;
            if (pass == 2) {
                fprintf(stderr, "%s: inertial part %.6g, with the accelerations doubled %.6g\n",
                        names[j], inertial[j], net - qs);
                EXPECT_NEAR(net - qs, 2 * inertial[j], 1e-8 * (1 + fabs(inertial[j])));
                EXPECT_TRUE(fabs(inertial[j]) > 1e-3);
            }
        }
    }
    ASSERT_INT_EQ(lo_derived_node_eval(m, 0, x, xdot, &nd), 0);
    EXPECT_TRUE(isnan(value_of(&nd, "moment/knee_r_quasistatic_nm_per_kg")));
    lo_model_destroy(m);
}

/* The ski's share of the knee moment, by hand: without gravity and at rest (no velocities, no
 * accelerations) the ski's free segments pass on to the binding exactly the snow's forces on their
 * contact points, so the share about a joint P is -sum cross(C - P, F_C) over those points (the
 * joint must balance the moment the snow puts on the chain), and what is left of the net knee
 * moment is the middle contact's (the one on the foot body) alone. In motion the share differs
 * from that (inertia), and it changes with the ski's segment masses while the rest does not. */
static void ski_share_by_hand(void)
{
    lo_model_params p;
    lo_model_params_default(&p);
    p.gravity = 0.0;
    lo_model *m = NULL;
    ASSERT_INT_EQ(lo_model_create(&p, &m, NULL), 0);
    double x[LO_NX], xdot[LO_NX] = {0};
    for (int k = 0; k < LO_NX; k++)
        x[k] = 0.1 * sin(1.0 + k);
    for (int k = LO_X_QD; k < LO_X_QD + LO_NQ; k++)
        x[k] = 0.0;
    x[LO_Q_TRUNK_TY] = 0.95; /* skis unevenly in the snow */
    for (int i = 0; i < LO_NMUS; i++)
        x[LO_X_A + i] = 0.3, x[LO_X_LCE + i] = 1.0;
    lo_derived_node nd;
    ASSERT_INT_EQ(lo_derived_node_eval(m, 2, x, xdot, &nd), 0);
    ASSERT_TRUE(nd.have_ski);
    const char *names[6] = {"hip_r", "knee_r", "ankle_r", "hip_l", "knee_l", "ankle_l"};
    const int coord[6] = {LO_Q_HIP_R, LO_Q_KNEE_R, LO_Q_ANKLE_R,
                          LO_Q_HIP_L, LO_Q_KNEE_L, LO_Q_ANKLE_L};
    for (int j = 0; j < 6; j++) {
        int side = j / 3, body = 1 + 3 * side + j % 3; /* thigh, shank, foot: hip, knee, ankle */
        const double *P = nd.out.body_points[body][0];
        double by_hand = 0.0, middle = 0.0;
        for (int c = 0; c < LO_NSKISEG; c++) {
            const double *C = nd.out.contact_point[side * LO_NSKISEG + c];
            const double *F = nd.out.contact_force[side * LO_NSKISEG + c];
            double mo = -((C[0] - P[0]) * F[1] - (C[1] - P[1]) * F[0]);
            if (c == LO_NSKISEG / 2)
                middle = mo;
            else
                by_hand += mo;
        }
        char nm[96];
        snprintf(nm, sizeof nm, "moment/%s_ski_nm_per_kg", names[j]);
        double sign = lo_model_paper_moment_sign(coord[j]);
        double share = value_of(&nd, nm) * p.body_mass * sign;
        fprintf(stderr,
                "%s at rest, no gravity: ski share %.6f N m, by hand %.6f N m; net %.6f, "
                "middle contact %.6f N m\n",
                names[j], share, by_hand, nd.out.net_moment[coord[j]], middle);
        EXPECT_NEAR(share, by_hand, 1e-9 * (1 + fabs(by_hand)));
        EXPECT_TRUE(fabs(by_hand) > 1.0);
        if (j % 3 == 2) /* below the ankle only the foot body and the ski: net = ski + middle */
            EXPECT_NEAR(nd.out.net_moment[coord[j]], share + middle, 1e-9 * (1 + fabs(share)));
    }
    /* in motion: heavier ski segments change the ski's share, not the rest of the knee moment */
    for (int k = 0; k < LO_NX; k++)
        xdot[k] = 0.3 * cos(2.0 + k);
    for (int k = LO_X_QD; k < LO_X_QD + LO_NQ; k++)
        x[k] = 0.2 * cos(0.5 + k);
    double share[2], rest[2];
    for (int pass = 0; pass < 2; pass++) {
        lo_model_params q = p;
        for (int i = 0; i < LO_NSKISEG; i++)
            if (i != LO_NSKISEG / 2) q.ski.seg_mass[i] *= pass ? 2.0 : 1.0;
        lo_model *mq = NULL;
        ASSERT_INT_EQ(lo_model_create(&q, &mq, NULL), 0);
        ASSERT_INT_EQ(lo_derived_node_eval(mq, 2, x, xdot, &nd), 0);
        share[pass] = value_of(&nd, "moment/knee_r_ski_nm_per_kg");
        rest[pass] = value_of(&nd, "moment/knee_r_nm_per_kg") - share[pass];
        lo_model_destroy(mq);
    }
    fprintf(stderr,
            "in motion, knee_r: ski share %.6g -> %.6g N m/kg with the free segments 2x "
            "heavier, the rest %.6g -> %.6g\n",
            share[0], share[1], rest[0], rest[1]);
    EXPECT_TRUE(fabs(share[1] - share[0]) > 1e-4);
    EXPECT_NEAR(rest[1], rest[0], 1e-9 * (1 + fabs(rest[0])));
    ASSERT_INT_EQ(lo_derived_node_eval(m, 0, x, xdot, &nd), 0);
    EXPECT_TRUE(isnan(value_of(&nd, "moment/knee_r_ski_nm_per_kg")));
    lo_model_destroy(m);
}

int main(void)
{
    TEST_RUN(ski_share_by_hand);
    TEST_RUN(quasistatic_moment_is_the_zero_acceleration_part);
    TEST_RUN(names_are_unique_with_units);
    TEST_RUN(conventions_follow_the_model);
    TEST_RUN(centre_of_pressure_by_hand);
    return TEST_DONE();
}
