/*
 * test_model_simulate.c: physics of the assembled skier under forward simulation (backward Euler
 * with KLU, core/simulate.c).
 *
 * - Energy: with muscles (Fmax = 0), snow damping and friction, joint and ski damping and the
 *   boot removed, total energy (kinetic + gravity + ski springs + joint limits + snow elastic)
 *   of a skier swinging in the air for 1 s is conserved up to a drift that shrinks with the step
 *   (backward Euler is first order and damps: the drift is negative and ~proportional to h);
 *   a conservative drop onto the snow loses energy only numerically, less with a smaller step.
 *   With damping, friction, boot and passive muscles (a = 0) on, energy never rises.
 * - Statics: an upright skier on level snow settles until the total snow normal force carries
 *   the total weight incl. equipment.
 * - The drop: touchdown posture, normal velocity -5.03 m/s (1.29 m equivalent landing height),
 *   constant moderate activations (a = u = 0.5, or $LO_DROP_A), at h = 1, 0.5 and 0.25 ms:
 *   prints the normal force history, the peak total snow normal force in body weights and its
 *   time after first contact, and the largest force later than 10 ms after contact; checks
 *   2-40 BW between 2 and 50 ms after contact and that the peak has converged in the step.
 */
#include "lo_test.h"
#include "model.h"
#include "model_internal.h"
#include "ocp.h"

#define DEG (M_PI / 180.0)

static double total_energy(lo_model *m, const double *x)
{
    double xdot[LO_NX] = {0};
    lo_model_outputs o;
    lo_model_outputs_eval(m, x, xdot, &o);
    return o.energy_kinetic + o.energy_potential;
}

static double normal_force(lo_model *m, const double *x)
{
    double xdot[LO_NX] = {0};
    lo_model_outputs o;
    lo_model_outputs_eval(m, x, xdot, &o);
    return o.snow_force[0][1] + o.snow_force[1][1];
}

/* lowest contact point height of a state */
static double lowest_contact(lo_model *m, const double *x)
{
    double xdot[LO_NX] = {0};
    lo_model_outputs o;
    lo_model_outputs_eval(m, x, xdot, &o);
    double y = 1e9;
    for (int c = 0; c < LO_NCONTACT; c++)
        if (o.contact_point[c][1] < y) y = o.contact_point[c][1];
    return y;
}

/* removes every dissipative element (and the boot and muscles when asked) */
static void make_conservative(lo_model_params *p)
{
    p->snow.damping = 0;
    p->snow.mu = 0;
    p->hip_limit.b = 0;
    p->knee_limit.b = 0;
    p->ski.damping_time = 0;
    p->boot_moment.k_forward = 0;
    p->boot_moment.k_rear = 0;
    p->boot_moment.damping = 0;
}

static void muscles_off(lo_model *m)
{
    /* Fmax = 0 is below the parameter table's range (1 N), so it is set on the model's own copy:
     * the muscles then exert no force and store no energy */
    for (int i = 0; i < LO_NMUS; i++)
        m->p.muscles[i].fmax = 0;
}

/* the touchdown posture: knee 40 deg flexed, hip 60 deg, ankle 10 deg dorsiflexion, trunk
 * leaning forward so that the skis are parallel to the slope */
static void touchdown_posture(double *q)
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

static int run(lo_model *m, const double *x0, double T, double h, double u_const, double *traj,
               int *nout)
{
    int n = (int)(T / h + 0.5) + 1;
    double *t = malloc(n * sizeof(double)), *u = malloc((size_t)n * LO_NU * sizeof(double));
    for (int k = 0; k < n; k++)
        t[k] = k * h;
    for (int k = 0; k < n * LO_NU; k++)
        u[k] = u_const;
    lo_error err;
    int rc = lo_model_simulate(m, x0, t, n, u, traj, &err);
    if (rc) fprintf(stderr, "simulate: %s: %s\n", lo_error_name(rc), err.text);
    free(t);
    free(u);
    *nout = n;
    return rc;
}

/* swinging in the air: joint velocities, gravity, no contact */
static void swing_state(lo_model *m, double *x)
{
    double q[LO_NQ], qd[LO_NQ] = {0};
    touchdown_posture(q);
    q[LO_Q_TRUNK_TY] = 3.0; /* high above the snow: 1 s of fall stays above it */
    qd[LO_Q_TRUNK_TY] = 4.0;
    qd[LO_Q_TRUNK_TX] = 10;
    qd[LO_Q_TRUNK_TILT] = 0.5;
    qd[LO_Q_HIP_R] = 1.5;
    qd[LO_Q_HIP_L] = -1.0;
    qd[LO_Q_KNEE_R] = -1.0;
    qd[LO_Q_KNEE_L] = 1.2;
    qd[LO_Q_ANKLE_R] = 0.8;
    qd[LO_Q_ANKLE_L] = -0.5;
    memset(x, 0, LO_NX * sizeof(double));
    memcpy(x, q, sizeof(q));
    memcpy(x + LO_X_QD, qd, sizeof(qd));
    for (int i = 0; i < LO_NMUS; i++)
        x[LO_X_LCE + i] = 1;
    (void)m;
}

static void test_energy_swing(void)
{
    lo_model_params p;
    lo_model_params_default(&p);
    make_conservative(&p);
    lo_model *m = NULL;
    ASSERT_INT_EQ(lo_model_create(&p, &m, NULL), 0);
    muscles_off(m);
    double x0[LO_NX];
    swing_state(m, x0);
    double E0 = total_energy(m, x0), drift[2];
    const double hs[2] = {1e-3, 2.5e-4};
    for (int ih = 0; ih < 2; ih++) {
        int n = (int)(1.0 / hs[ih] + 0.5) + 1, nout;
        double *traj = malloc((size_t)n * LO_NX * sizeof(double));
        ASSERT_INT_EQ(run(m, x0, 1.0, hs[ih], 0, traj, &nout), 0);
        double Emax = -1e30, Emin = 1e30;
        for (int k = 0; k < nout; k++) {
            double E = total_energy(m, traj + (size_t)k * LO_NX);
            if (E > Emax) Emax = E;
            if (E < Emin) Emin = E;
        }
        double E1 = total_energy(m, traj + (size_t)(nout - 1) * LO_NX);
        EXPECT_TRUE(lowest_contact(m, traj + (size_t)(nout - 1) * LO_NX) > 0.05);
        drift[ih] = E1 - E0;
        fprintf(stderr, "swing, h = %g s: E0 = %.6f J, E(1 s) - E0 = %.3g J, range [%.6f, %.6f]\n",
                hs[ih], E0, drift[ih], Emin, Emax);
        free(traj);
    }
    /* first order: a 4x smaller step gives a ~4x smaller drift, and the drift is a loss (backward
     * Euler damps), below 1e-3 of the total energy at h = 1 ms */
    EXPECT_TRUE(fabs(drift[1]) < 0.4 * fabs(drift[0]));
    EXPECT_TRUE(drift[0] < 0 && drift[1] < 0);
    EXPECT_TRUE(fabs(drift[0]) < 1e-3 * fabs(E0));
    lo_model_destroy(m);
}

static void test_energy_drop_conservative(void)
{
    lo_model_params p;
    lo_model_params_default(&p);
    make_conservative(&p);
    p.slope = 0;
    lo_model *m = NULL;
    ASSERT_INT_EQ(lo_model_create(&p, &m, NULL), 0);
    muscles_off(m);
    double x0[LO_NX] = {0};
    /* upright, skis 2 cm above level snow, falling at 0.5 m/s */
    x0[LO_Q_TRUNK_TY] = 1.0;
    for (int i = 0; i < LO_NMUS; i++)
        x0[LO_X_LCE + i] = 1;
    x0[LO_Q_TRUNK_TY] += 0.02 - lowest_contact(m, x0);
    x0[LO_X_QD + LO_Q_TRUNK_TY] = -0.5;
    x0[LO_X_QD + LO_Q_HIP_R] = 0.3;
    double E0 = total_energy(m, x0), loss[2];
    const double hs[2] = {4e-4, 1e-4};
    double T = 0.3;
    for (int ih = 0; ih < 2; ih++) {
        int n = (int)(T / hs[ih] + 0.5) + 1, nout;
        double *traj = malloc((size_t)n * LO_NX * sizeof(double));
        ASSERT_INT_EQ(run(m, x0, T, hs[ih], 0, traj, &nout), 0);
        double Eprev = E0, rise = 0, Fmax = 0;
        for (int k = 1; k < nout; k++) {
            double E = total_energy(m, traj + (size_t)k * LO_NX);
            if (E - Eprev > rise) rise = E - Eprev;
            double F = normal_force(m, traj + (size_t)k * LO_NX);
            if (F > Fmax) Fmax = F;
            Eprev = E;
        }
        loss[ih] = E0 - Eprev;
        fprintf(stderr,
                "conservative drop, h = %g s: E0 = %.4f J, numerical loss after %.1f s = %.4g J, "
                "largest rise in one step %.3g J, peak normal force %.0f N\n",
                hs[ih], E0, T, loss[ih], rise, Fmax);
        EXPECT_TRUE(Fmax > 500); /* it did land */
        free(traj);
    }
    /* the stiff contact and ski modes (h omega ~ 0.1..1) are not yet in backward Euler's
     * asymptotic first-order regime, so a 4x smaller step gives somewhat less than 4x less loss */
    EXPECT_TRUE(loss[1] > 0 && loss[1] < 0.6 * loss[0]);
    EXPECT_TRUE(loss[0] < 0.02 * E0);
    lo_model_destroy(m);
}

static void test_energy_dissipative(void)
{
    lo_model_params p;
    lo_model_params_default(&p);
    lo_model *m = NULL;
    ASSERT_INT_EQ(lo_model_create(&p, &m, NULL), 0);
    /* passive muscles: a = u = 0 keeps a = 0, so they are springs (SEE, PEE) and dampers (CE) */
    double q[LO_NQ], qd[LO_NQ] = {0}, x0[LO_NX];
    touchdown_posture(q);
    qd[LO_Q_TRUNK_TX] = 15;
    qd[LO_Q_TRUNK_TY] = -2;
    ASSERT_INT_EQ(lo_model_equilibrium_state(m, q, qd, NULL, 0.0, x0), 0);
    x0[LO_Q_TRUNK_TY] += 0.01 - lowest_contact(m, x0);
    double h = 5e-4, T = 0.3, E0 = total_energy(m, x0);
    int n = (int)(T / h + 0.5) + 1, nout;
    double *traj = malloc((size_t)n * LO_NX * sizeof(double));
    ASSERT_INT_EQ(run(m, x0, T, h, 0, traj, &nout), 0);
    double Eprev = E0, rise = 0, Emin = E0;
    for (int k = 1; k < nout; k++) {
        double E = total_energy(m, traj + (size_t)k * LO_NX);
        if (E - Eprev > rise) rise = E - Eprev;
        if (E < Emin) Emin = E;
        Eprev = E;
    }
    fprintf(stderr,
            "dissipative landing, h = %g s: E0 = %.3f J, E(%.1f s) = %.3f J, largest rise in one "
            "step %.3g J\n",
            h, E0, T, Eprev, rise);
    /* tolerance: 1e-6 of the energy scale per step, far below any physical energy flow (the
     * smallest dissipation per step here is ~1e-2 J) and above the Newton tolerance's effect */
    EXPECT_TRUE(rise < 1e-6 * fabs(E0) + 1e-6);
    EXPECT_TRUE(Eprev < E0);
    free(traj);
    lo_model_destroy(m);
}

static void test_statics(void)
{
    lo_model_params p;
    lo_model_params_default(&p);
    p.slope = 0;
    /* a passive skeleton would collapse, so the joints are held by the parameters: hip and knee
     * ranges narrowed to +-5 mrad around upright with stiff, damped limits, the boot's neutral
     * at 0 with no free play and stiff shells */
    lo_joint_limit hold = {-0.005, 0.005, 1e5, 0.01, 50};
    p.hip_limit = hold;
    p.knee_limit = hold;
    p.boot_moment.neutral = 0;
    p.boot_moment.free_play = 0;
    p.boot_moment.k_forward = 1e5;
    p.boot_moment.k_rear = 1e5;
    p.boot_moment.smooth = 0.01;
    p.boot_moment.damping = 50;
    lo_model *m = NULL;
    lo_error err;
    int rc = lo_model_create(&p, &m, &err);
    if (rc) fprintf(stderr, "%s: %s\n", err.pointer, err.text);
    ASSERT_INT_EQ(rc, 0);
    muscles_off(m);
    double x0[LO_NX] = {0};
    for (int i = 0; i < LO_NMUS; i++)
        x0[LO_X_LCE + i] = 1;
    x0[LO_Q_TRUNK_TY] = 1.0;
    x0[LO_Q_TRUNK_TY] += 0.002 - lowest_contact(m, x0); /* released 2 mm above the snow */
    /* 2.5 s: the lumped contact (the default stiffness, snow.h) rings at ~3 Hz under the
     * 94 kg skier and its Hunt-Crossley damping settles it within about 2 s */
    double h = 1e-3, T = 2.5;
    int n = (int)(T / h + 0.5) + 1, nout;
    double *traj = malloc((size_t)n * LO_NX * sizeof(double));
    ASSERT_INT_EQ(run(m, x0, T, h, 0, traj, &nout), 0);
    const double *xe = traj + (size_t)(nout - 1) * LO_NX;
    double W = lo_model_params_total_mass(&p) * p.gravity, F = normal_force(m, xe);
    const lo_mb *mb = lo_model_multibody(m);
    double Mtot = 0;
    for (int b = 0; b < LO_NBODY; b++)
        Mtot += mb->g.body[b].mass;
    fprintf(stderr,
            "statics: total weight %.3f N (mass %.3f kg incl. equipment), snow normal force after "
            "%.1f s %.3f N, deepest point %.4g mm below the surface, hip velocity %.2g m/s\n",
            W, Mtot, T, F, -1e3 * lowest_contact(m, xe), xe[LO_X_QD + LO_Q_TRUNK_TY]);
    EXPECT_NEAR(Mtot, lo_model_params_total_mass(&p), 1e-9);
    EXPECT_NEAR(F, W, 1e-3 * W);
    EXPECT_TRUE(fabs(xe[LO_X_QD + LO_Q_TRUNK_TY]) < 1e-3);
    /* it settled: the normal force of the last 0.1 s stays within 0.1 % */
    for (int k = nout - 100; k < nout; k++)
        EXPECT_NEAR(normal_force(m, traj + (size_t)k * LO_NX), W, 1e-3 * W);
    free(traj);
    lo_model_destroy(m);
}

/* one drop at step h: first contact, peak total snow normal force and its time [s, N] */
static void drop_run(lo_model *m, const double *x0, double a, double h, int print,
                     double *t_contact, double *Fpeak, double *t_peak)
{
    const lo_model_params *p = &m->p;
    double T = 0.15;
    int n = (int)(T / h + 0.5) + 1, nout;
    double *traj = malloc((size_t)n * LO_NX * sizeof(double));
    ASSERT_INT_EQ(run(m, x0, T, h, a, traj, &nout), 0);
    double BW = lo_model_params_body_weight(p), Flate = 0, t_late = 0;
    *t_contact = -1;
    *Fpeak = 0;
    *t_peak = 0;
    int every = (int)(5e-3 / h + 0.5);
    for (int k = 0; k < nout; k++) {
        const double *xk = traj + (size_t)k * LO_NX;
        if (*t_contact < 0 && lowest_contact(m, xk) < 0) *t_contact = k * h;
        double F = normal_force(m, xk);
        if (F > *Fpeak) {
            *Fpeak = F;
            *t_peak = k * h;
        }
        if (*t_contact >= 0 && k * h > *t_contact + 0.01 && F > Flate) {
            Flate = F;
            t_late = k * h;
        }
        if (print && k % every == 0)
            fprintf(stderr,
                    "  t %5.1f ms: normal force %6.2f BW, deepest point %5.1f mm, knee %6.1f deg, "
                    "hip vy %5.2f m/s\n",
                    1e3 * k * h, F / BW, -1e3 * lowest_contact(m, xk), xk[LO_Q_KNEE_R] / DEG,
                    xk[LO_X_QD + LO_Q_TRUNK_TY]);
    }
    /* Newton's second law for the whole skier, an oracle independent of the contact law: the
     * snow's normal impulse equals the change of the normal linear momentum minus gravity's
     * impulse, int F_y dt = P_y(T) - P_y(0) - M g_y T (P from the bodies' velocities); backward
     * Euler's right-endpoint sum of F_y, to 0.3 % (measured 0.04 % at h = 1 ms) */
    {
        static lo_mb mb;
        mb = *lo_model_multibody(m);
        double P[2], M = 0, impulse = 0;
        for (int b = 0; b < LO_NBODY; b++)
            M += mb.g.body[b].mass;
        for (int e = 0; e < 2; e++) {
            const double *xk = traj + (size_t)(e ? nout - 1 : 0) * LO_NX;
            lo_mb_kinematics(&mb, xk + LO_X_Q, xk + LO_X_QD, NULL);
            P[e] = 0;
            for (int b = 0; b < LO_NBODY; b++)
                P[e] += mb.g.body[b].mass * mb.v[b][1];
        }
        for (int k = 1; k < nout; k++)
            impulse += h * normal_force(m, traj + (size_t)k * LO_NX);
        double dP = P[1] - P[0] - M * mb.g.gravity[1] * (nout - 1) * h;
        fprintf(stderr,
                "drop, h = %4.2f ms: normal impulse %.3f N s, momentum change minus "
                "gravity's impulse %.3f N s\n",
                1e3 * h, impulse, dP);
        EXPECT_NEAR(impulse, dP, 0.003 * fabs(dP));
        /* and the peak is at least the mean force over the contact */
        EXPECT_TRUE(*Fpeak >= impulse / ((nout - 1) * h - *t_contact));
    }
    const double *xe = traj + (size_t)(nout - 1) * LO_NX;
    fprintf(stderr,
            "drop, h = %4.2f ms: first contact at %.2f ms; peak total snow normal force %.2f BW "
            "at %.2f ms after contact; largest later than 10 ms after contact %.2f BW at %.1f ms; "
            "at %.0f ms: knee %.1f deg, hip velocity normal to the slope %.2f m/s\n",
            1e3 * h, 1e3 * *t_contact, *Fpeak / BW, 1e3 * (*t_peak - *t_contact), Flate / BW,
            1e3 * (t_late - *t_contact), 1e3 * T, xe[LO_Q_KNEE_R] / DEG,
            xe[LO_X_QD + LO_Q_TRUNK_TY]);
    free(traj);
}

/* The drop of issue #3, measured again with the calibrated lumped contact (7e3 N/m per segment,
 * snow.h): peak 13.5 BW 29.5 ms after contact at a = 0.5, 10.1 BW at a = 0.05 (LO_DROP_A=0.05;
 * at 1e4 N/m: 14.6 BW at 24 ms, ~99 mm of lumped deformation, and 11.5 BW at a = 0.05).
 * What the measurements show (a scratch variant of this drop at 1e4 N/m, data/README.md
 * "Calibration"):
 * the hip hardly slows while the peak builds (5.03 -> 4.7 m/s in the first 25 ms at a = 0.05),
 * so the peak is not the trunk arriving through a rigid leg column; it is the snow stopping the
 * legs and the equipment (the impulse of the first 25 ms matches ~30 kg brought from 5 m/s to
 * rest). With near-passive muscles (a = 0.05) it was 11.5 BW, with the boots, bindings and ski
 * segments made nearly massless 8.8 BW: the leg segments carry most of it, the equipment the
 * rest. The old stiff contact (1e6 N/m, unsaturated Hunt-Crossley) gave 81 BW at 0.5 ms,
 * growing as the step shrank; the timing and convergence checks below fail for it. The paper's
 * 6.92 BW at 33 ms is an optimised, tracked landing, which this open-loop drop with constant
 * activations and a flat-ski touchdown does not reproduce. */
static void test_drop(void)
{
    lo_model_params p;
    lo_model_params_default(&p);
    lo_model *m = NULL;
    ASSERT_INT_EQ(lo_model_create(&p, &m, NULL), 0);
    double q[LO_NQ], qd[LO_NQ] = {0}, x0[LO_NX],
                     a = getenv("LO_DROP_A") ? atof(getenv("LO_DROP_A")) : 0.5;
    touchdown_posture(q);
    qd[LO_Q_TRUNK_TX] = 20;    /* sliding downhill */
    qd[LO_Q_TRUNK_TY] = -5.03; /* sqrt(2 g 1.29 m) */
    ASSERT_INT_EQ(lo_model_equilibrium_state(m, q, qd, NULL, a, x0), 0);
    x0[LO_Q_TRUNK_TY] += 0.005 - lowest_contact(m, x0);
    double BW = lo_model_params_body_weight(&p);
    const double hs[3] = {1e-3, 5e-4, 2.5e-4};
    double tc[3], Fp[3], tp[3];
    for (int i = 0; i < 3; i++)
        drop_run(m, x0, a, hs[i], i == 2, &tc[i], &Fp[i], &tp[i]);
    fprintf(stderr, "drop: BW = %.1f N; peak %.2f / %.2f / %.2f BW at h = 1 / 0.5 / 0.25 ms\n", BW,
            Fp[0] / BW, Fp[1] / BW, Fp[2] / BW);
    for (int i = 0; i < 3; i++) {
        EXPECT_TRUE(tc[i] >= 0 && tc[i] < 0.01);
        /* REGRESSION BOUND, not an oracle: a band around the observed ~13.5 BW (the snow
         * carries the landing without the old contact's 50-80 BW spike). The physics oracle of
         * this drop is the momentum balance in drop_run (impulse = momentum change). */
        EXPECT_RANGE(Fp[i] / BW, 2.0, 40.0);
        EXPECT_RANGE(tp[i] - tc[i], 0.002, 0.05); /* within the first 50 ms, not in the first 2 */
    }
    /* converged in the step: the peak changes by < 5 % from h = 1 to 0.25 ms and less from
     * 0.5 to 0.25 ms, and its time by < 2 ms (the old contact: 73 -> 81 BW, 11 %) */
    EXPECT_TRUE(fabs(Fp[0] - Fp[2]) < 0.05 * Fp[2]);
    EXPECT_TRUE(fabs(Fp[1] - Fp[2]) < fabs(Fp[0] - Fp[2]) + 1e-9 * Fp[2]);
    EXPECT_TRUE(fabs(tp[0] - tc[0] - (tp[2] - tc[2])) < 0.002);
    lo_model_destroy(m);
}

/* a state Newton cannot handle (a non-finite fibre length) ends with LO_ENOCONV naming the
 * time; bad arguments are refused */
static void test_failure_reported(void)
{
    lo_model_params p;
    lo_model_params_default(&p);
    lo_model *m = NULL;
    ASSERT_INT_EQ(lo_model_create(&p, &m, NULL), 0);
    double x0[LO_NX] = {0}, t[3] = {0, 0.01, 0.02}, u[3 * LO_NU] = {0}, xs[3 * LO_NX];
    x0[LO_Q_TRUNK_TY] = 2;
    for (int i = 0; i < LO_NMUS; i++)
        x0[LO_X_LCE + i] = 1;
    lo_error err;
    ASSERT_INT_EQ(lo_model_simulate(m, x0, t, 3, u, xs, &err), 0);
    x0[LO_X_LCE + 3] = NAN;
    EXPECT_INT_EQ(lo_model_simulate(m, x0, t, 3, u, xs, &err), LO_ENOCONV);
    EXPECT_INT_EQ(err.code, LO_ENOCONV);
    EXPECT_TRUE(strstr(err.text, "t = 0 s") != NULL);
    fprintf(stderr, "failure: %s\n", err.text);
    double tbad[3] = {0, 0.01, 0.01};
    EXPECT_INT_EQ(lo_model_simulate(m, x0, tbad, 3, u, xs, &err), LO_EINVAL);
    EXPECT_INT_EQ(lo_model_simulate(m, x0, t, 0, u, xs, &err), LO_ELIMIT);
    lo_model_destroy(m);
}

/* The midpoint scheme on the skier. The oracle is the order of the schemes' truncation error:
 * a smooth motion (the conservative skier swinging in the air, muscles without force, starting at
 * fibre equilibrium) is simulated with a fine step and Richardson-extrapolated (2 x_{h/2} - x_h,
 * second order) to a reference trajectory; sampled on collocation grids of 2 ms and 1 ms, its
 * collocation residual (ocp.c with the skier's DAE) must shrink ~2x per halving for backward
 * Euler (first order) and ~4x for midpoint (second order), and midpoint's must be the smaller. */
static double colloc_residual(lo_model *m, const double *ref, int stride, int nodes, double H,
                              enum lo_ocp_scheme scheme)
{
    lo_dae dae;
    if (lo_ocp_dae_from_model(m, &dae, NULL)) return NAN;
    double *t = malloc(nodes * sizeof(double)), *x = malloc((size_t)nodes * LO_NX * sizeof(double));
    double *u = calloc((size_t)nodes * LO_NU, sizeof(double));
    double *z = malloc((size_t)nodes * (LO_NX + LO_NU) * sizeof(double));
    double *g = malloc((size_t)(nodes - 1) * LO_NX * sizeof(double)), worst = NAN;
    for (int k = 0; k < nodes; k++) {
        t[k] = k * H;
        memcpy(x + (size_t)k * LO_NX, ref + (size_t)k * stride * LO_NX, LO_NX * sizeof(double));
    }
    lo_ocp *o = NULL;
    if (!lo_ocp_create(&dae, nodes, t, scheme, &o, NULL)) {
        lo_ocp_pack(o, x, u, z);
        if (!lo_ocp_eval_constraints(o, z, g)) {
            worst = 0;
            for (int r = 0; r < (nodes - 1) * LO_NX; r++) /* the multibody rows [N, N m] */
                if (r % LO_NX >= LO_NQ && r % LO_NX < 2 * LO_NQ) worst = fmax(worst, fabs(g[r]));
        }
    }
    lo_ocp_destroy(o);
    free(t);
    free(x);
    free(u);
    free(z);
    free(g);
    return worst;
}

static void test_midpoint_order_on_the_skier(void)
{
    lo_model_params p;
    lo_model_params_default(&p);
    make_conservative(&p);
    lo_model *m = NULL;
    ASSERT_INT_EQ(lo_model_create(&p, &m, NULL), 0);
    muscles_off(m);
    double x0[LO_NX], q[LO_NQ], qd[LO_NQ];
    swing_state(m, x0);
    memcpy(q, x0, sizeof q);
    memcpy(qd, x0 + LO_X_QD, sizeof qd);
    ASSERT_INT_EQ(lo_model_equilibrium_state(m, q, qd, NULL, 0.0, x0), 0);
    const double T = 0.02, hf = 2e-5;
    const int n1 = (int)(T / hf + 0.5) + 1, n2 = 2 * n1 - 1;
    double *a = malloc((size_t)n1 * LO_NX * sizeof(double));
    double *b = malloc((size_t)n2 * LO_NX * sizeof(double));
    int na, nb;
    ASSERT_INT_EQ(run(m, x0, T, hf, 0, a, &na), 0);
    ASSERT_INT_EQ(run(m, x0, T, hf / 2, 0, b, &nb), 0);
    ASSERT_INT_EQ(na, n1);
    ASSERT_INT_EQ(nb, n2);
    for (int k = 0; k < n1; k++) /* Richardson: a <- 2 b(2k) - a(k) */
        for (int i = 0; i < LO_NX; i++)
            a[(size_t)k * LO_NX + i] = 2 * b[(size_t)2 * k * LO_NX + i] - a[(size_t)k * LO_NX + i];
    double r[2][2]; /* [scheme][grid] */
    const double Hs[2] = {2e-3, 1e-3};
    for (int sc = 0; sc < 2; sc++)
        for (int gi = 0; gi < 2; gi++) {
            int stride = (int)(Hs[gi] / hf + 0.5), nodes = (n1 - 1) / stride + 1;
            r[sc][gi] = colloc_residual(m, a, stride, nodes, Hs[gi],
                                        sc ? LO_SCHEME_MIDPOINT : LO_SCHEME_BACKWARD_EULER);
        }
    fprintf(stderr,
            "skier swing, collocation residual of the reference motion (multibody rows): backward "
            "Euler %.4g -> %.4g (ratio %.2f), midpoint %.4g -> %.4g (ratio %.2f) for H = 2 -> 1 "
            "ms\n",
            r[0][0], r[0][1], r[0][0] / r[0][1], r[1][0], r[1][1], r[1][0] / r[1][1]);
    EXPECT_RANGE(r[0][0] / r[0][1], 1.6, 2.5);
    EXPECT_RANGE(r[1][0] / r[1][1], 3.2, 5.0);
    EXPECT_TRUE(r[1][1] < 0.5 * r[0][1]);
    free(a);
    free(b);
    lo_model_destroy(m);
}

int main(void)
{
    TEST_RUN(test_failure_reported);
    TEST_RUN(test_energy_swing);
    TEST_RUN(test_energy_drop_conservative);
    TEST_RUN(test_energy_dissipative);
    TEST_RUN(test_statics);
    TEST_RUN(test_drop);
    TEST_RUN(test_midpoint_order_on_the_skier);
    return TEST_DONE();
}
