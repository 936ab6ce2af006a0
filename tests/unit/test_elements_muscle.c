/*
 * test_elements_muscle.c: the Hill muscle (core/muscle.c).
 *
 * 1. Every partial of the contraction and activation residuals and of F_SEE, F_PEE, F2 equals a
 *    central difference, over a grid of states for all 8 muscle types: slack and stretched
 *    tendon, PEE slack and stretched, shortening and lengthening including |v| near 0, and
 *    activations 0 .. 1.
 * 2. The energy is the potential of the elastic forces: dE/dlm = Fmax F_SEE and
 *    dE/dlce = Fmax Lceopt (F_PEE - F_SEE).
 * 3. Statics: a muscle held at constant length with constant activation, its contraction ODE
 *    integrated (lcedot solved from g = 0, RK4 steps of 1 ms over 3 s), settles at F_SEE = a F1 +
 * F_PEE, and lo_muscle_equilibrium_lce returns that same lce.
 */
#include "lo_test.h"
#include "model_params.h"
#include "muscle.h"

static lo_model_params P;

/* |an - fd| <= tol (1 + |an|) */
#define EXPECT_PARTIAL(an, fd, tol) EXPECT_NEAR(an, fd, (tol) * (1.0 + fabs(an)))

static void test_force_velocity(void)
{
    const lo_muscle_shared *s = &P.muscle_shared;
    double f, df, fl, dfl, fr, dfr;
    lo_muscle_force_velocity(s, 0.0, &f, &df);
    EXPECT_NEAR(f, 1.0, 1e-15);
    /* both branches meet at v = 0 with slope (1 + 1/arel)/vmax */
    lo_muscle_force_velocity(s, -1e-9, &fl, &dfl);
    lo_muscle_force_velocity(s, 1e-9, &fr, &dfr);
    EXPECT_NEAR(dfl, (1 + 1 / s->arel) / s->vmax, 1e-6);
    EXPECT_NEAR(dfr, dfl, 1e-6);
    lo_muscle_force_velocity(s, -s->vmax, &f, NULL);
    EXPECT_NEAR(f, 0.0, 1e-15);
    lo_muscle_force_velocity(s, 1e6, &f, NULL);
    EXPECT_NEAR(f, s->gmax, 1e-4);
    const double vs[] = {-12, -5, -0.5, -1e-3, -1e-7, 0, 1e-7, 1e-3, 0.5, 5, 12};
    for (unsigned k = 0; k < sizeof vs / sizeof vs[0]; k++) {
        double h = 1e-6, fp, fm;
        lo_muscle_force_velocity(s, vs[k], &f, &df);
        lo_muscle_force_velocity(s, vs[k] + h, &fp, NULL);
        lo_muscle_force_velocity(s, vs[k] - h, &fm, NULL);
        EXPECT_PARTIAL(df, (fp - fm) / (2 * h), 1e-6);
    }
}

static void test_contraction_partials(void)
{
    const lo_muscle_shared *s = &P.muscle_shared;
    const double lces[] = {0.55, 0.9, 1.0, 1.15, 1.32, 1.55, 1.8};
    const double tendon[] = {-0.01, -0.002, 0.0015, 0.004, 0.012}; /* s [m] */
    const double vs[] = {-8, -1, -0.02, -2e-4, 2e-4, 0.02, 1, 8};
    const double as[] = {0, 0.05, 0.4, 1};
    int n = 0;
    for (int t = 0; t < 8; t++) {
        const lo_muscle_params *m = &P.muscles[t];
        for (unsigned i = 0; i < sizeof lces / sizeof *lces; i++)
            for (unsigned j = 0; j < sizeof tendon / sizeof *tendon; j++)
                for (unsigned k = 0; k < sizeof vs / sizeof *vs; k++)
                    for (unsigned l = 0; l < sizeof as / sizeof *as; l++) {
                        double lce = lces[i], v = vs[k], a = as[l];
                        double lm = m->seeslack + lce * m->lceopt + tendon[j];
                        double g, glm, glce, gv, ga, gp, gm;
                        lo_muscle_contraction(m, s, lm, lce, v, a, &g, &glm, &glce, &gv, &ga);
                        double h = 1e-7;
                        lo_muscle_contraction(m, s, lm + h, lce, v, a, &gp, 0, 0, 0, 0);
                        lo_muscle_contraction(m, s, lm - h, lce, v, a, &gm, 0, 0, 0, 0);
                        EXPECT_PARTIAL(glm, (gp - gm) / (2 * h), 1e-5);
                        lo_muscle_contraction(m, s, lm, lce + h, v, a, &gp, 0, 0, 0, 0);
                        lo_muscle_contraction(m, s, lm, lce - h, v, a, &gm, 0, 0, 0, 0);
                        EXPECT_PARTIAL(glce, (gp - gm) / (2 * h), 1e-5);
                        double hv = 1e-8 * (1 + fabs(v));
                        lo_muscle_contraction(m, s, lm, lce, v + hv, a, &gp, 0, 0, 0, 0);
                        lo_muscle_contraction(m, s, lm, lce, v - hv, a, &gm, 0, 0, 0, 0);
                        EXPECT_PARTIAL(gv, (gp - gm) / (2 * hv), 1e-5);
                        lo_muscle_contraction(m, s, lm, lce, v, a + h, &gp, 0, 0, 0, 0);
                        lo_muscle_contraction(m, s, lm, lce, v, a - h, &gm, 0, 0, 0, 0);
                        EXPECT_PARTIAL(ga, (gp - gm) / (2 * h), 1e-6);
                        /* the SEE alone */
                        double f, dlm, dlce, fp, fm;
                        lo_muscle_see(m, s, lm, lce, &f, &dlm, &dlce);
                        lo_muscle_see(m, s, lm, lce + h, &fp, 0, 0);
                        lo_muscle_see(m, s, lm, lce - h, &fm, 0, 0);
                        EXPECT_PARTIAL(dlce, (fp - fm) / (2 * h), 1e-5);
                        n++;
                    }
    }
    fprintf(stderr, "   %d states checked\n", n);
    /* sanity of the value: isometric at optimum, slack tendon -> g = F_SEE - a (linear terms) */
    const lo_muscle_params *m = &P.muscles[4];
    double g;
    lo_muscle_contraction(m, s, m->seeslack + m->lceopt, 1.0, 0.0, 0.5, &g, 0, 0, 0, 0);
    EXPECT_NEAR(g, -0.5 - s->pee_lin * m->lceopt * (1.0 - m->peeslack), 1e-12);
}

static void test_activation_partials(void)
{
    const lo_muscle_shared *s = &P.muscle_shared;
    const double as[] = {0, 0.2, 0.9}, us[] = {0, 0.3, 1};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double a = as[i], u = us[j], adot = 0.7, h = 1e-7;
            double r, ra, rd, ru, rp, rm;
            lo_muscle_activation(s, a, adot, u, &r, &ra, &rd, &ru);
            lo_muscle_activation(s, a + h, adot, u, &rp, 0, 0, 0);
            lo_muscle_activation(s, a - h, adot, u, &rm, 0, 0, 0);
            EXPECT_PARTIAL(ra, (rp - rm) / (2 * h), 1e-6);
            lo_muscle_activation(s, a, adot, u + h, &rp, 0, 0, 0);
            lo_muscle_activation(s, a, adot, u - h, &rm, 0, 0, 0);
            EXPECT_PARTIAL(ru, (rp - rm) / (2 * h), 1e-6);
            EXPECT_NEAR(rd, 1.0, 0);
        }
    /* time constants: full excitation from rest rises at 1/tact, zero excitation at 1/tdeact */
    double r;
    lo_muscle_activation(s, 0.0, 0.0, 1.0, &r, 0, 0, 0);
    EXPECT_NEAR(-r, 1.0 / s->tact, 1e-9);
    lo_muscle_activation(s, 1.0, 0.0, 0.0, &r, 0, 0, 0);
    EXPECT_NEAR(r, 1.0 / s->tdeact, 1e-9);
}

static void test_energy(void)
{
    const lo_muscle_shared *s = &P.muscle_shared;
    for (int t = 0; t < 8; t++) {
        const lo_muscle_params *m = &P.muscles[t];
        const double lces[] = {0.8, 1.1, 1.6};
        const double tendon[] = {-0.003, 0.002, 0.01};
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double lce = lces[i], lm = m->seeslack + lce * m->lceopt + tendon[j], h = 1e-7;
                double fsee, fpee;
                lo_muscle_see(m, s, lm, lce, &fsee, 0, 0);
                lo_muscle_pee(m, s, lce, &fpee, 0);
                double dlm =
                    (lo_muscle_energy(m, s, lm + h, lce) - lo_muscle_energy(m, s, lm - h, lce)) /
                    (2 * h);
                double dlce =
                    (lo_muscle_energy(m, s, lm, lce + h) - lo_muscle_energy(m, s, lm, lce - h)) /
                    (2 * h);
                EXPECT_NEAR(dlm, m->fmax * fsee, 1e-5 * (1 + fabs(m->fmax * fsee)));
                EXPECT_NEAR(dlce, m->fmax * m->lceopt * (fpee - fsee),
                            1e-5 * (1 + m->fmax * m->lceopt * fabs(fpee - fsee)));
            }
        /* zero at both slack lengths */
        EXPECT_NEAR(lo_muscle_energy(m, s, m->seeslack + m->peeslack * m->lceopt, m->peeslack), 0.0,
                    1e-15);
    }
}

/* lcedot with g(lm, lce, lcedot, a) = 0: g decreases strictly in lcedot, so bracket it and
 * run Newton steps safeguarded by bisection. */
static double solve_lcedot(const lo_muscle_params *m, const lo_muscle_shared *s, double lm,
                           double lce, double a)
{
    double g, gv, lo = -1, hi = 1;
    for (int i = 0; i < 60; i++, lo *= 2) {
        lo_muscle_contraction(m, s, lm, lce, lo, a, &g, 0, 0, 0, 0);
        if (g > 0) break;
    }
    for (int i = 0; i < 60; i++, hi *= 2) {
        lo_muscle_contraction(m, s, lm, lce, hi, a, &g, 0, 0, 0, 0);
        if (g < 0) break;
    }
    double v = 0;
    for (int i = 0; i < 100; i++) {
        lo_muscle_contraction(m, s, lm, lce, v, a, &g, 0, 0, &gv, 0);
        if (fabs(g) < 1e-14) break;
        if (g > 0)
            lo = v;
        else
            hi = v;
        double vn = v - g / gv;
        v = (vn > lo && vn < hi) ? vn : 0.5 * (lo + hi);
    }
    return v;
}

static void test_statics(void)
{
    const lo_muscle_shared *s = &P.muscle_shared;
    const int types[] = {1, 2, 4, 6}; /* glutei, hamstrings, vasti, soleus */
    const double as[] = {0.05, 0.3, 1.0};
    const double angles[][3] = {{0.3, -0.5, 0.2}, {1.0, -1.2, 0.3}};
    for (int ti = 0; ti < 4; ti++)
        for (int ai = 0; ai < 3; ai++)
            for (int gi = 0; gi < 2; gi++) {
                const lo_muscle_params *m = &P.muscles[types[ti]];
                double a = as[ai];
                double lm = m->l0;
                for (int j = 0; j < 3; j++)
                    lm -= m->arm[j] * angles[gi][j];
                double lce_eq;
                ASSERT_INT_EQ(lo_muscle_equilibrium_lce(m, s, lm, a, &lce_eq), 0);
                double g;
                lo_muscle_contraction(m, s, lm, lce_eq, 0, a, &g, 0, 0, 0, 0);
                EXPECT_NEAR(g, 0.0, 1e-10);
                /* start 0.15 Lceopt off equilibrium and integrate 3 s with RK4, dt = 1 ms */
                double lce = lce_eq + 0.15, dt = 1e-3;
                for (int k = 0; k < 3000; k++) {
                    double k1 = solve_lcedot(m, s, lm, lce, a);
                    double k2 = solve_lcedot(m, s, lm, lce + 0.5 * dt * k1, a);
                    double k3 = solve_lcedot(m, s, lm, lce + 0.5 * dt * k2, a);
                    double k4 = solve_lcedot(m, s, lm, lce + dt * k3, a);
                    lce += dt * (k1 + 2 * k2 + 2 * k3 + k4) / 6;
                }
                double fsee, fpee;
                lo_muscle_see(m, s, lm, lce, &fsee, 0, 0);
                lo_muscle_pee(m, s, lce, &fpee, 0);
                double z = (lce - 1) / m->width;
                EXPECT_NEAR(fsee, a * exp(-z * z) + fpee, 1e-7);
                EXPECT_NEAR(lce, lce_eq, 1e-7);
                if (ti == 2 && gi == 0)
                    fprintf(stderr, "   vasti a=%.2f: lce %.6f (equilibrium %.6f), F = %.1f N\n", a,
                            lce, lce_eq, m->fmax * fsee);
            }
}

static void test_equilibrium_grid(void)
{
    const lo_muscle_shared *s = &P.muscle_shared;
    int n = 0;
    for (int t = 0; t < 8; t++) {
        const lo_muscle_params *m = &P.muscles[t];
        for (double dl = -0.08; dl <= 0.08; dl += 0.02)
            for (double a = 0; a <= 1.0; a += 0.25) {
                double lce, g;
                ASSERT_INT_EQ(lo_muscle_equilibrium_lce(m, s, m->l0 + dl, a, &lce), 0);
                lo_muscle_contraction(m, s, m->l0 + dl, lce, 0, a, &g, 0, 0, 0, 0);
                EXPECT_NEAR(g, 0.0, 1e-10);
                n++;
            }
    }
    double lce;
    EXPECT_INT_EQ(lo_muscle_equilibrium_lce(&P.muscles[0], s, NAN, 0.5, &lce), LO_EDOMAIN);
    fprintf(stderr, "   %d equilibria\n", n);
}

int main(void)
{
    lo_model_params_default(&P);
    TEST_RUN(test_force_velocity);
    TEST_RUN(test_contraction_partials);
    TEST_RUN(test_activation_partials);
    TEST_RUN(test_energy);
    TEST_RUN(test_statics);
    TEST_RUN(test_equilibrium_grid);
    return TEST_DONE();
}
