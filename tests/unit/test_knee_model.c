/*
 * test_knee_model.c: knee loading from model states (core/knee.c on top of lo_model_joint_reaction
 * and lo_model_muscle_forces): a free-body calculation by hand of the knee load under a known
 * snow force, the derivatives of every intermediate against central differences, and the ACL
 * force in a forward-simulated drop onto the snow.
 */
#include "knee.h"
#include "lo_test.h"
#include "model.h"

#define DEG (M_PI / 180.0)

static unsigned long long rng_state = 987654321;
static double urand(double lo, double hi)
{
    rng_state = rng_state * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * (double)(rng_state >> 11) / 9007199254740992.0;
}

/* Mass of everything below one knee, from the parameters (not from the multibody code): shank +
 * foot + boot + binding + the 9 ski segments. */
static double subtree_mass(const lo_model_params *p)
{
    lo_segment_geom sh, ft;
    lo_model_segment_geom(p, LO_SEG_SHANK, &sh);
    lo_model_segment_geom(p, LO_SEG_FOOT, &ft);
    double msub = sh.mass + ft.mass + p->boot.mass + p->binding.mass;
    for (int i = 0; i < LO_NSKISEG; i++)
        msub += p->ski.seg_mass[i];
    return msub;
}

/* Posture: right shank at absolute angle alpha (tilt + hip + knee), right foot and ski parallel
 * to the snow; the right ski's base pressed depth [m] into the snow. The left leg is tucked up
 * (hip 1.4, knee -1.4), or (both = 1) the mirror of the right one so that both skis press into
 * the snow equally. The skier slides down the slope at vx (pure translation: no accelerations
 * anywhere). */
static void posture(lo_model *m, double tilt, double hip, double knee, double depth, double vx,
                    int both, double *x, double *xdot)
{
    double q[LO_NQ] = {0}, qd[LO_NQ] = {0};
    q[LO_Q_TRUNK_TY] = 1.2;
    q[LO_Q_TRUNK_TILT] = tilt;
    q[LO_Q_HIP_R] = hip;
    q[LO_Q_KNEE_R] = knee;
    q[LO_Q_ANKLE_R] = -(tilt + hip + knee);
    q[LO_Q_HIP_L] = both ? hip : 1.4;
    q[LO_Q_KNEE_L] = both ? knee : -1.4;
    q[LO_Q_ANKLE_L] = -(tilt + q[LO_Q_HIP_L] + q[LO_Q_KNEE_L]);
    qd[LO_Q_TRUNK_TX] = vx;
    double xd0[LO_NX] = {0};
    lo_model_equilibrium_state(m, q, qd, NULL, 0.05, x);
    lo_model_outputs o;
    lo_model_outputs_eval(m, x, xd0, &o);
    double ymin = 1e9;
    for (int c = 0; c < LO_NSKISEG; c++)
        ymin = fmin(ymin, o.contact_point[c][1]);
    q[LO_Q_TRUNK_TY] -= ymin + depth;
    lo_model_equilibrium_state(m, q, qd, NULL, 0.05, x);
    memset(xdot, 0, LO_NX * sizeof(double));
    memcpy(xdot + LO_X_Q, qd, LO_NQ * sizeof(double));
}

/* Free body of shank + foot + ski, static (pure translation, no accelerations):
 *   F_J + M_sub g + sum_i S_i = 0   (F_J: thigh on shank; S_i: snow on the right ski's points)
 * so Fax = -F_J . yhat = (M_sub g + S) . yhat and Fap = -F_J . xhat = (M_sub g + S) . xhat.
 * Case A, level snow (slope 0), vertical shank (alpha = 0: xhat = (1, 0), yhat = (0, 1)),
 * sliding forwards at 10 m/s: friction S_x = -mu N tanh(10/v0) < 0 pushes the ski backwards, so
 * Fap = S_x < 0 (posterior: unloads the ACL) and Fax = N - M_sub g (compression when the snow
 * carries more than the sub-tree's weight). The figures of the default skier are printed. */
static void test_free_body_level(void)
{
    lo_model_params p;
    lo_model_params_default(&p);
    p.slope = 0.0;
    lo_model *m = NULL;
    lo_error e;
    ASSERT_INT_EQ(lo_model_create(&p, &m, &e), 0);
    double x[LO_NX], xdot[LO_NX];
    posture(m, 0.0, 0.4, -0.4, 0.002, 10.0, 0, x, xdot);
    lo_model_outputs o;
    ASSERT_INT_EQ(lo_model_outputs_eval(m, x, xdot, &o), 0);
    double sx = o.snow_force[0][0], sy = o.snow_force[0][1];
    double msub = subtree_mass(&p), g = p.gravity;
    lo_knee_loads l;
    ASSERT_INT_EQ(lo_knee_eval(m, LO_RIGHT, x, xdot, &l, NULL, NULL), 0);
    printf("level, shank vertical: M_sub = %.3f kg, snow N = %.1f N, friction = %.2f N\n", msub, sy,
           sx);
    printf("  by hand: Fax = N - M_sub g = %.2f N, Fap = S_x = %.3f N; knee.c: Fax = %.2f N, "
           "Fap = %.3f N\n",
           sy - msub * g, sx, l.fax, l.fap);
    EXPECT_TRUE(sy > 100.0 && sx < -1.0); /* the test means something */
    EXPECT_NEAR(l.theta_deg, 0.4 / DEG, 1e-9);
    EXPECT_NEAR(l.fax, sy - msub * g, 1e-6 * (1 + fabs(sy)));
    EXPECT_NEAR(l.fap, sx, 1e-6 * (1 + fabs(sy)));
    EXPECT_TRUE(l.fap < 0.0);
    /* eqs. 6-8 on top of these loads */
    lo_knee_loads r;
    ASSERT_INT_EQ(
        lo_knee_loads_eval(&p.knee, l.theta_deg, l.fax, l.fap, l.fq, l.fh, l.fg, &r, NULL), 0);
    EXPECT_NEAR(r.f_acl, l.f_acl, 1e-9 * (1 + r.f_acl));
    lo_model_destroy(m);
}

/* Case B, the default slope and a forward-leaning shank (alpha = -0.3 rad): the same balance
 * resolved on the tilted tibia axes xhat = (cos a, sin a), yhat = (-sin a, cos a), and the
 * anterior push: a pure external force along +xhat on the ski raises Fap by exactly that force
 * (here the friction is reversed by sliding backwards, vx = -10 m/s: S_x > 0). */
static void test_free_body_slope(void)
{
    lo_model_params p;
    lo_model_params_default(&p);
    lo_model *m = NULL;
    lo_error e;
    ASSERT_INT_EQ(lo_model_create(&p, &m, &e), 0);
    double x[LO_NX], xdot[LO_NX];
    double tilt = -0.5, hip = 0.9, knee = -0.7, a = tilt + hip + knee;
    for (int dir = -1; dir <= 1; dir += 2) {
        posture(m, tilt, hip, knee, 0.003, 10.0 * dir, 0, x, xdot);
        lo_model_outputs o;
        ASSERT_INT_EQ(lo_model_outputs_eval(m, x, xdot, &o), 0);
        double gx = p.gravity * sin(p.slope), gy = -p.gravity * cos(p.slope);
        double msub = subtree_mass(&p);
        double tx = msub * gx + o.snow_force[0][0], ty = msub * gy + o.snow_force[0][1];
        double fap = tx * cos(a) + ty * sin(a), fax = -tx * sin(a) + ty * cos(a);
        lo_knee_loads l;
        ASSERT_INT_EQ(lo_knee_eval(m, LO_RIGHT, x, xdot, &l, NULL, NULL), 0);
        printf("slope %.1f deg, shank %.1f deg, vx %+.0f m/s: snow (%.2f, %.1f) N; by hand Fax = "
               "%.2f, Fap = %.3f; knee.c Fax = %.2f, Fap = %.3f, Flig = %.2f, F_ACL = %.2f N\n",
               p.slope / DEG, a / DEG, 10.0 * dir, o.snow_force[0][0], o.snow_force[0][1], fax, fap,
               l.fax, l.fap, l.flig, l.f_acl);
        EXPECT_NEAR(l.fax, fax, 1e-6 * (1 + fabs(ty)));
        EXPECT_NEAR(l.fap, fap, 1e-6 * (1 + fabs(ty)));
        EXPECT_NEAR(l.theta_deg, -knee / DEG, 1e-9);
    }
    lo_model_destroy(m);
}

/* lo_model_shank_angle depends on trunk tilt, hip and knee with unit slope (what the chain rule
 * in knee.c assumes). */
static void test_shank_angle(void)
{
    double q[LO_NQ];
    for (int i = 0; i < LO_NQ; i++)
        q[i] = urand(-0.5, 0.5);
    for (int side = 0; side < 2; side++)
        for (int k = 0; k < LO_NQ; k++) {
            double qp[LO_NQ], qm[LO_NQ];
            memcpy(qp, q, sizeof q);
            memcpy(qm, q, sizeof q);
            qp[k] += 1e-6;
            qm[k] -= 1e-6;
            double d = (lo_model_shank_angle(qp, side) - lo_model_shank_angle(qm, side)) / 2e-6;
            int hip = side ? LO_Q_HIP_L : LO_Q_HIP_R;
            double want = (k == LO_Q_TRUNK_TILT || k == hip || k == hip + 1) ? 1.0 : 0.0;
            EXPECT_NEAR(d, want, 1e-8);
        }
}

/* Every row of lo_knee_eval_jac against central differences, both knees, random states with the
 * skis pressed into the snow (flat, or bent with some points just above the surface), moving,
 * accelerating, muscles off their equilibrium. */
static void test_derivatives(void)
{
    lo_model_params p;
    lo_model_params_default(&p);
    lo_model *m = NULL;
    lo_error e;
    ASSERT_INT_EQ(lo_model_create(&p, &m, &e), 0);
    static double jx[LO_KNEE_NJ * LO_NX], jxd[LO_KNEE_NJ * LO_NX];
    int checked = 0;
    for (int trial = 0; trial < 8; trial++) {
        double x[LO_NX], xdot[LO_NX];
        posture(m, urand(-0.6, 0.0), urand(0.3, 1.2), urand(-1.4, -0.1), 0.004, urand(-5, 20), 1, x,
                xdot);
        /* trials 0-3: every contact point in the snow; 4-7: bent skis and a shifted left leg,
         * some points in the air just above the surface */
        double bend = trial < 4 ? 0.002 : 0.01;
        for (int k = LO_Q_SKI_R_J1; k < LO_NQ; k++)
            x[LO_X_Q + k] = urand(-bend, bend);
        if (trial >= 4) {
            x[LO_X_Q + LO_Q_HIP_L] += urand(-0.05, 0.05);
            x[LO_X_Q + LO_Q_KNEE_L] += urand(-0.05, 0.05);
        }
        for (int k = LO_X_QD; k < LO_X_A; k++)
            x[k] += urand(-1, 1);
        for (int k = LO_X_A; k < LO_X_LCE; k++)
            x[k] = urand(0.05, 1);
        for (int k = LO_X_LCE; k < LO_NX; k++)
            x[k] *= urand(0.97, 1.03);
        for (int k = 0; k < LO_NX; k++)
            xdot[k] = urand(-3, 3);
        for (int side = 0; side < 2; side++) {
            lo_knee_loads l;
            ASSERT_INT_EQ(lo_knee_eval_jac(m, side, x, xdot, &l, jx, jxd), 0);
            printf(
                "state %d side %d: theta %.1f deg, Fax %.0f, Fap %.0f, Fq %.0f, Fh %.0f, Fg %.0f, "
                "Flig %.0f, F_ACL %.1f N\n",
                trial, side, l.theta_deg, l.fax, l.fap, l.fq, l.fh, l.fg, l.flig, l.f_acl);
            double gx[LO_NX], gxd[LO_NX];
            lo_knee_loads l2;
            ASSERT_INT_EQ(lo_knee_eval(m, side, x, xdot, &l2, gx, gxd), 0);
            for (int k = 0; k < LO_NX; k++) {
                EXPECT_NEAR(gx[k], jx[LO_KNEE_J_FACL * LO_NX + k], 0.0);
                EXPECT_NEAR(gxd[k], jxd[LO_KNEE_J_FACL * LO_NX + k], 0.0);
            }
            for (int blk = 0; blk < 2; blk++) {
                for (int k = 0; k < LO_NX; k++) {
                    double *v = blk ? xdot : x;
                    double h = 1e-7;
                    double save = v[k];
                    lo_knee_loads lp, lm;
                    v[k] = save + h;
                    lo_knee_eval_jac(m, side, x, xdot, &lp, NULL, NULL);
                    v[k] = save - h;
                    lo_knee_eval_jac(m, side, x, xdot, &lm, NULL, NULL);
                    v[k] = save;
                    double fp[LO_KNEE_NJ] = {lp.fax,  lp.fap,          lp.ftf,
                                             lp.flig, lp.f_acl_linear, lp.f_acl};
                    double fm[LO_KNEE_NJ] = {lm.fax,  lm.fap,          lm.ftf,
                                             lm.flig, lm.f_acl_linear, lm.f_acl};
                    double scale = 1.0 + fabs(l.ftf) + fabs(l.fax);
                    for (int r = 0; r < LO_KNEE_NJ; r++) {
                        double fd = (fp[r] - fm[r]) / (2 * h);
                        double an = (blk ? jxd : jx)[r * LO_NX + k];
                        double tol = 1e-11 * scale / h + 1e-6 * fabs(fd); /* ~100x roundoff */
                        if (!(fabs(an - fd) <= tol))
                            LO_FAIL_("side %d %s row %d col %s: analytic %.9g vs fd %.9g", side,
                                     blk ? "xdot" : "x", r, lo_state_name(k), an, fd);
                        checked++;
                    }
                }
            }
        }
    }
    printf("checked %d derivative entries\n", checked);
    lo_model_destroy(m);
}

/* The J_acl integrand (paper eq. 10) and its gradients, which it adds to what is there. */
static void test_acl_cost(void)
{
    lo_model_params p;
    lo_model_params_default(&p);
    lo_model *m = NULL;
    lo_error e;
    ASSERT_INT_EQ(lo_model_create(&p, &m, &e), 0);
    double x[LO_NX], xdot[LO_NX], u[LO_NU] = {0};
    posture(m, -0.3, 0.6, -0.25, 0.002, 15.0, 1, x, xdot);
    /* a stretched vasti tendon on both sides: quadriceps pull at 14 deg flexion */
    x[LO_X_LCE + LO_M_VASTI_R] *= 0.9;
    x[LO_X_LCE + LO_M_VASTI_L] *= 0.95;
    lo_knee_loads r, l;
    ASSERT_INT_EQ(lo_knee_eval(m, LO_RIGHT, x, xdot, &r, NULL, NULL), 0);
    ASSERT_INT_EQ(lo_knee_eval(m, LO_LEFT, x, xdot, &l, NULL, NULL), 0);
    printf("acl cost state: F_ACL right %.1f N (Fq %.0f N), left %.1f N (Fq %.0f N)\n", r.f_acl,
           r.fq, l.f_acl, l.fq);
    EXPECT_TRUE(r.f_acl > 50.0 && l.f_acl > 50.0);
    lo_knee_acl_ctx ctx = {m, 1000.0};
    double g, gx[LO_NX], gxd[LO_NX], gu[LO_NU];
    for (int k = 0; k < LO_NX; k++)
        gx[k] = gxd[k] = 1.0;
    for (int k = 0; k < LO_NU; k++)
        gu[k] = 1.0;
    ASSERT_INT_EQ(lo_knee_acl_cost(&ctx, 0.0, x, xdot, u, &g, gx, gxd, gu), 0);
    EXPECT_NEAR(g, 0.5 * (pow(r.f_acl / 1000.0, 2) + pow(l.f_acl / 1000.0, 2)), 1e-15);
    for (int k = 0; k < LO_NU; k++)
        EXPECT_NEAR(gu[k], 1.0, 0.0);
    for (int blk = 0; blk < 2; blk++)
        for (int k = 0; k < LO_NX; k++) {
            double *v = blk ? xdot : x, save = v[k], h = k >= LO_X_LCE ? 1e-7 : 1e-6, gp, gm;
            v[k] = save + h;
            lo_knee_acl_cost(&ctx, 0.0, x, xdot, u, &gp, NULL, NULL, NULL);
            v[k] = save - h;
            lo_knee_acl_cost(&ctx, 0.0, x, xdot, u, &gm, NULL, NULL, NULL);
            v[k] = save;
            double fd = (gp - gm) / (2 * h), an = (blk ? gxd : gx)[k] - 1.0;
            if (!(fabs(an - fd) <= 1e-14 * (1 + g) / h + 1e-5 * fabs(fd))) /* 100x roundoff */
                LO_FAIL_("d g / d %s%s: analytic %.9g vs fd %.9g", blk ? "xdot:" : "",
                         lo_state_name(k), an, fd);
        }
    lo_model_destroy(m);
}

/* A static posture in the air on level ground (slope 0): shank vertical (alpha = 0), knee flexed
 * exactly 10 deg (a knot of every table: phi_q = 19.2, phi_h = 12 deg, F0 = 8 N, F100 = 125 N),
 * ski far above the snow, no motion. The hanging lower leg pulls on the knee with its weight:
 * Fax = -M_sub g, Fap = 0. The quadriceps are made to pull by shortening the vasti's fibres
 * (stretching their tendon); then the hamstrings as well. By hand, with the muscle forces the
 * model reports (printed):
 *   Ftf = (Fax + Fq cos 19.2 + Fh cos 12 + Fg) / cos 9,
 *   Flig = Ftf sin 9 + Fq sin 19.2 - Fh sin 12,  F_ACL_linear = 8 + 1.17 Flig.
 * With the default skier (printed by the test): M_sub = 11.954 kg, Fax = -117.22 N;
 *   quadriceps: Fq = 2240.1, Fh = 23.4, Fg = 29.3 N:
 *     Ftf = (-117.22 + 2240.1 * 0.944376 + 23.4 * 0.978148 + 29.3) / 0.987688 = 2076.1 N,
 *     Flig = 2076.1 * 0.156434 + 2240.1 * 0.328867 - 23.4 * 0.207912 = 1056.6 N,
 *     F_ACL_linear = 8 + 1.17 * 1056.6 = 1244.2 N;
 *   plus hamstrings, Fh = 510.9 N: Ftf = 2558.9 N, Flig = 1030.8 N, F_ACL_linear = 1214.0 N
 *   (at 10 deg the hamstrings' posterior pull, Fh sin 12, barely beats the extra compression
 *   they cause on the sloped plateau, Fh cos 12 tan 9).
 * Checks the muscle mapping (Fq = rectus femoris + vasti, Fh = hamstrings, Fg = gastrocnemius
 * of the same side) and that the quadriceps load and the hamstrings unload the ACL. */
static void test_static_muscles(void)
{
    lo_model_params p;
    lo_model_params_default(&p);
    p.slope = 0.0;
    lo_model *m = NULL;
    lo_error e;
    ASSERT_INT_EQ(lo_model_create(&p, &m, &e), 0);
    double q[LO_NQ] = {0}, qd[LO_NQ] = {0}, x[LO_NX], xdot[LO_NX] = {0};
    q[LO_Q_TRUNK_TY] = 3.0; /* skis about 2 m above the snow */
    for (int s = 0; s < 2; s++) {
        int h = s ? LO_Q_HIP_L : LO_Q_HIP_R;
        q[h] = 10 * DEG;
        q[h + 1] = -10 * DEG;
    }
    double msub = subtree_mass(&p), g = p.gravity;
    double cq = cos(19.2 * DEG), sq = sin(19.2 * DEG), ch = cos(12 * DEG), sh = sin(12 * DEG);
    double c9 = cos(9 * DEG), s9 = sin(9 * DEG);
    for (int s = 0; s < 2; s++) {
        int base = s ? LO_M_ILIOPSOAS_L : LO_M_ILIOPSOAS_R;
        int vas = base + (LO_M_VASTI_R - LO_M_ILIOPSOAS_R);
        int ham = base + (LO_M_HAMSTRINGS_R - LO_M_ILIOPSOAS_R);
        double prev = 0;
        for (int stage = 0; stage < 2; stage++) {
            ASSERT_INT_EQ(lo_model_equilibrium_state(m, q, qd, NULL, 0.01, x), 0);
            x[LO_X_LCE + vas] *= 0.9;
            if (stage) x[LO_X_LCE + ham] *= 0.9;
            lo_model_outputs o;
            ASSERT_INT_EQ(lo_model_outputs_eval(m, x, xdot, &o), 0);
            const double *F = o.muscle_force;
            double fq = F[base + 3] + F[base + 4], fh = F[base + 2], fg = F[base + 5];
            double fax = -msub * g + o.snow_force[s][1], fap = o.snow_force[s][0];
            double ftf = (fax + fq * cq + fh * ch + fg) / c9;
            double flig = fap + ftf * s9 + fq * sq - fh * sh;
            double z = 8.0 + 1.17 * flig;
            lo_knee_loads l;
            ASSERT_INT_EQ(lo_knee_eval(m, s, x, xdot, &l, NULL, NULL), 0);
            printf("%s knee, %s: Fq %.1f N, Fh %.1f N, Fg %.1f N, Fax %.2f N (by hand %.2f); "
                   "Ftf %.1f (%.1f), Flig %.2f (%.2f), F_ACL_linear %.2f (%.2f) N\n",
                   s ? "left" : "right", stage ? "quadriceps + hamstrings" : "quadriceps", l.fq,
                   l.fh, l.fg, l.fax, fax, l.ftf, ftf, l.flig, flig, l.f_acl_linear, z);
            EXPECT_TRUE(fq > 300.0 && (stage || fq > 5 * (fh + fg)));
            if (stage) EXPECT_TRUE(fh > 300.0);
            EXPECT_NEAR(l.fq, fq, 1e-9 * fq);
            EXPECT_NEAR(l.fh, fh, 1e-9 * (1 + fh));
            EXPECT_NEAR(l.fg, fg, 1e-9 * (1 + fg));
            EXPECT_NEAR(l.fax, fax, 1e-6);
            EXPECT_NEAR(l.fap, fap, 1e-6);
            EXPECT_NEAR(l.ftf, ftf, 1e-6 * ftf);
            EXPECT_NEAR(l.flig, flig, 1e-6 * (1 + fabs(flig)));
            EXPECT_NEAR(l.f_acl_linear, z, 1e-6 * (1 + fabs(z)));
            if (stage == 0) EXPECT_TRUE(l.f_acl > 100.0);
            if (stage == 1) EXPECT_TRUE(l.f_acl < prev);
            prev = l.f_acl;
        }
    }
    lo_model_destroy(m);
}

int main(void)
{
    TEST_RUN(test_shank_angle);
    TEST_RUN(test_free_body_level);
    TEST_RUN(test_static_muscles);
    TEST_RUN(test_free_body_slope);
    TEST_RUN(test_derivatives);
    TEST_RUN(test_acl_cost);
    return TEST_DONE();
}
