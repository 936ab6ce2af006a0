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
    EXPECT_INT_EQ(total, LO_NMUS + 6 + 6 + 6 + 4 + 20 + 7);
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

int main(void)
{
    TEST_RUN(quasistatic_moment_is_the_zero_acceleration_part);
    TEST_RUN(names_are_unique_with_units);
    TEST_RUN(conventions_follow_the_model);
    TEST_RUN(centre_of_pressure_by_hand);
    return TEST_DONE();
}
