/*
 * test_model_outputs.c: what lo_model_outputs_eval reports, checked against the model's own
 * equations and geometry: residual rows 25..49 = net (inverse-dynamics) moment - passive -
 * muscle moments; segments keep their lengths and connect at the joints; the ski is a chain of
 * nine segments of length/9 whose contact points sit at the segment midpoints; per-ski totals are
 * the sums of the point forces; kinetic energy equals qdot' M qdot / 2 with M from df/dxdot;
 * the gravitational energy changes by -m g . dp under a translation; the shank angle.
 */
#include "lo_test.h"
#include "model.h"
#include "model_internal.h"

static double urand(double lo, double hi)
{
    return lo + (hi - lo) * (double)rand() / RAND_MAX;
}

static void random_x(double *x, double *xdot)
{
    for (int k = 0; k < LO_NX; k++) {
        x[k] = urand(-0.4, 0.4);
        xdot[k] = urand(-1, 1);
    }
    x[LO_Q_TRUNK_TY] = 1.05;
    for (int k = LO_Q_SKI_R_J1; k < LO_NQ; k++)
        x[k] *= 0.1;
    for (int i = 0; i < LO_NMUS; i++) {
        x[LO_X_A + i] = urand(0, 1);
        x[LO_X_LCE + i] = urand(0.7, 1.3);
    }
}

static double dist(const double a[2], const double b[2])
{
    return hypot(a[0] - b[0], a[1] - b[1]);
}

static void test_outputs(void)
{
    lo_model_params p;
    lo_model_params_default(&p);
    lo_model *m = NULL;
    ASSERT_INT_EQ(lo_model_create(&p, &m, NULL), 0);
    srand(42);
    lo_segment_geom th, sh;
    lo_model_segment_geom(&p, LO_SEG_THIGH, &th);
    lo_model_segment_geom(&p, LO_SEG_SHANK, &sh);
    double L = p.ski.length / LO_NSKISEG;
    for (int trial = 0; trial < 5; trial++) {
        double x[LO_NX], xdot[LO_NX], u[LO_NU], f[LO_NX];
        random_x(x, xdot);
        for (int i = 0; i < LO_NU; i++)
            u[i] = 0.3;
        lo_model_outputs o;
        ASSERT_INT_EQ(lo_model_outputs_eval(m, x, xdot, &o), 0);
        ASSERT_INT_EQ(lo_model_eval(m, x, xdot, u, f, NULL, NULL, NULL), 0);
        for (int k = 0; k < LO_NQ; k++)
            EXPECT_NEAR(f[LO_F_MB + k], o.net_moment[k] - o.passive_moment[k] - o.muscle_moment[k],
                        1e-9 * (1 + fabs(o.net_moment[k])));
        /* translations carry no moments */
        for (int k = 0; k < 3; k++) {
            EXPECT_NEAR(o.passive_moment[k], 0, 0);
            EXPECT_NEAR(o.muscle_moment[k], 0, 0);
        }
        for (int s = 0; s < 2; s++) {
            int thigh = s ? 4 : 1;
            /* hip at the trunk origin, knee and ankle connect */
            EXPECT_NEAR(dist(o.body_points[thigh][0], o.body_points[0][0]), 0, 1e-12);
            EXPECT_NEAR(dist(o.body_points[thigh][1], o.body_points[thigh + 1][0]), 0, 1e-12);
            EXPECT_NEAR(dist(o.body_points[thigh + 1][1], o.body_points[thigh + 2][0]), 0, 1e-12);
            EXPECT_NEAR(dist(o.body_points[thigh][0], o.body_points[thigh][1]), th.length, 1e-12);
            EXPECT_NEAR(dist(o.body_points[thigh + 1][0], o.body_points[thigh + 1][1]), sh.length,
                        1e-12);
            /* ski: consecutive contact points are one segment length apart when the joint
             * between them is straight, and never more */
            double Fx = 0, Fy = 0;
            for (int seg = 0; seg < LO_NSKISEG; seg++) {
                const double *c = o.contact_point[s * LO_NSKISEG + seg];
                Fx += o.contact_force[s * LO_NSKISEG + seg][0];
                Fy += o.contact_force[s * LO_NSKISEG + seg][1];
                if (seg + 1 < LO_NSKISEG) {
                    double d = dist(c, o.contact_point[s * LO_NSKISEG + seg + 1]);
                    double phi = x[(s ? LO_Q_SKI_L_J1 : LO_Q_SKI_R_J1) + seg];
                    EXPECT_NEAR(d, L * cos(phi / 2), 1e-12); /* two half segments, bent by phi */
                }
            }
            EXPECT_NEAR(Fx, o.snow_force[s][0], 1e-9 * (1 + fabs(Fx)));
            EXPECT_NEAR(Fy, o.snow_force[s][1], 1e-9 * (1 + fabs(Fy)));
            /* free ski segments are L long */
            for (int j = 0; j < LO_NSKIJOINT; j++) {
                int b = (s ? LO_B_SKI_L : LO_B_SKI_R) + j;
                EXPECT_NEAR(dist(o.body_points[b][0], o.body_points[b][1]), L, 1e-12);
            }
            /* shank angle: direction from ankle to knee */
            double ang = lo_model_shank_angle(x, s ? LO_LEFT : LO_RIGHT);
            const double *knee = o.body_points[thigh + 1][0], *ankle = o.body_points[thigh + 1][1];
            EXPECT_NEAR(ang, atan2(-(knee[0] - ankle[0]), knee[1] - ankle[1]), 1e-12);
        }
        /* muscle outputs */
        double F[LO_NMUS];
        lo_model_muscle_forces(m, x, F, NULL);
        for (int i = 0; i < LO_NMUS; i++) {
            EXPECT_NEAR(o.muscle_force[i], F[i], 1e-9 * (1 + fabs(F[i])));
            EXPECT_NEAR(o.fibre_length[i], x[LO_X_LCE + i] * p.muscles[i].lceopt, 1e-15);
        }
    }
    lo_model_destroy(m);
}

/* kinetic energy = qdot' M qdot / 2, M = d(rows 25..49)/d(qddot) */
static void test_kinetic_energy(void)
{
    lo_model_params p;
    lo_model_params_default(&p);
    lo_model *m = NULL;
    ASSERT_INT_EQ(lo_model_create(&p, &m, NULL), 0);
    const lo_sparse_pattern *pd = lo_model_pattern(m, LO_JAC_XDOT);
    double *jd = malloc(pd->nnz * sizeof(double));
    double x[LO_NX], xdot[LO_NX], u[LO_NU] = {0}, f[LO_NX];
    srand(8);
    random_x(x, xdot);
    for (int k = 0; k < LO_NQ; k++)
        x[LO_X_QD + k] = urand(-2, 2);
    lo_model_eval(m, x, xdot, u, f, NULL, jd, NULL);
    double T = 0;
    for (int k = 0; k < pd->nnz; k++) {
        int r = pd->row[k] - LO_F_MB, c = pd->col[k] - LO_X_QD;
        if (r < 0 || r >= LO_NQ || c < 0 || c >= LO_NQ) continue;
        T += 0.5 * x[LO_X_QD + r] * jd[k] * x[LO_X_QD + c];
    }
    lo_model_outputs o;
    lo_model_outputs_eval(m, x, xdot, &o);
    EXPECT_NEAR(o.energy_kinetic, T, 1e-9 * T);
    fprintf(stderr, "kinetic energy %.6f J, from the mass matrix %.6f J\n", o.energy_kinetic, T);
    /* gravity: raising the whole skier by dy (skis far in the air) costs M g cos(slope) dy; the
     * snow's smoothing leaves a far-field energy ~ -k y0^2 ln(y)/4 per point (snow.h), made
     * negligible here with the smallest smoothing */
    lo_model_destroy(m);
    p.snow.y0 = 1e-6;
    ASSERT_INT_EQ(lo_model_create(&p, &m, NULL), 0);
    x[LO_Q_TRUNK_TY] = 3;
    lo_model_outputs_eval(m, x, xdot, &o);
    double V0 = o.energy_potential;
    x[LO_Q_TRUNK_TY] += 0.1;
    lo_model_outputs_eval(m, x, xdot, &o);
    double dV = o.energy_potential - V0,
           expect = lo_model_params_total_mass(&p) * p.gravity * cos(p.slope) * 0.1;
    EXPECT_NEAR(dV, expect, 1e-8 * expect);
    free(jd);
    lo_model_destroy(m);
}

int main(void)
{
    TEST_RUN(test_outputs);
    TEST_RUN(test_kinetic_energy);
    return TEST_DONE();
}
