/*
 * test_ocp_hessian.c: the exact Hessian of the NLP's Lagrangian (core/ocp_hessian.c) on the
 * skier (core/model.h) against central differences of the NLP's Lagrangian gradient
 * sigma grad J + Jac^T lambda (both assembled by ocp.c from exact derivatives), at random points
 * with the skis in the air and with the skis in the snow, for both schemes, every term alone
 * (the dynamics with random multipliers; tracking, effort, J_acl over a window, du and xdot
 * regularisation with sigma = 1.7) and all together, with forward and with central
 * differences, with the pattern probed at another trajectory and with the structural product.
 * The full symmetric matrix is compared, so an entry outside the pattern (assembled as 0 where
 * the differences are not) fails like a wrong entry. Prints the worst entry of every check and
 * the Hessian's cost per interval. With the muscles' 32 rows at node 0 (ocp.h, "Node 0") in the
 * schemes' checks: their Hessian block alone, and their Jacobian rows against differences.
 */
#include <math.h>
#include <stdlib.h>
#include <time.h>

#include "knee.h"
#include "lo_test.h"
#include "model.h"
#include "ocp.h"

#define NN 5
#define NV (LO_NX + LO_NU)
#define NZ (NN * NV)

static lo_model *g_model;
static lo_dae g_dae;
static lo_knee_acl_ctx g_acl;

static double urand(double a, double b)
{
    return a + (b - a) * (double)rand() / (double)RAND_MAX;
}

/* A random landing-like trajectory: crouched, skis `height` above the snow at every node (negative:
 * in the snow), random angles, velocities, activations, fibre lengths and excitations. */
static void random_z(double height, double *z)
{
    for (int k = 0; k < NN; k++) {
        double q[LO_NQ] = {0}, qd[LO_NQ], x[LO_NX];
        for (int s = 0; s < 2; s++) {
            int hp = s ? LO_Q_HIP_L : LO_Q_HIP_R;
            q[hp] = urand(0.6, 1.2);
            q[hp + 1] = urand(-1.2, -0.5);
            q[hp + 2] = urand(0.0, 0.4);
        }
        q[LO_Q_TRUNK_TILT] = urand(-0.6, -0.2);
        q[LO_Q_TRUNK_TY] = 1.0;
        for (int j = LO_Q_SKI_R_J1; j < LO_NQ; j++)
            q[j] = urand(-0.05, 0.05);
        for (int i = 0; i < LO_NQ; i++)
            qd[i] = urand(-1, 1);
        double xd0[LO_NX] = {0};
        lo_model_equilibrium_state(g_model, q, qd, NULL, 0.3, x);
        lo_model_outputs out;
        lo_model_outputs_eval(g_model, x, xd0, &out);
        double low = 1e9;
        for (int c = 0; c < LO_NCONTACT; c++)
            low = fmin(low, out.contact_point[c][1]);
        q[LO_Q_TRUNK_TY] += height - low;
        ASSERT_INT_EQ(lo_model_equilibrium_state(g_model, q, qd, NULL, 0.3, x), 0);
        for (int j = 0; j < LO_NMUS; j++) {
            x[LO_X_A + j] = urand(0.1, 0.9);
            x[LO_X_LCE + j] += urand(-0.05, 0.05);
        }
        memcpy(z + k * NV, x, sizeof x);
        for (int j = 0; j < LO_NU; j++)
            z[k * NV + LO_NX + j] = urand(0.1, 0.9);
    }
}

/* grad of L = sigma J + lambda^T g at z, into out[NZ] */
static void lag_grad(lo_ocp *o, const double *z, double sigma, const double *lam, const int *jr,
                     const int *jc, double *jv, double *out)
{
    ASSERT_INT_EQ(lo_ocp_eval_gradient(o, z, out), 0);
    for (int k = 0; k < NZ; k++)
        out[k] *= sigma;
    ASSERT_INT_EQ(lo_ocp_eval_jacobian(o, z, jv), 0);
    for (int e = 0; e < lo_ocp_jac_nnz(o); e++)
        out[jc[e]] += lam[jr[e]] * jv[e];
}

/* The largest |FD| entry of the last check (so a caller can tell that it compared something). */
static double g_fd_largest;

/* Compares the assembled Hessian with central differences of lag_grad: the worst ratio
 * |H - FD| / tol over all entries must be < 1; prints it; sets g_fd_largest. */
static void check(lo_ocp *o, const double *z, double sigma, const double *lam, const char *what)
{
    int hn = lo_ocp_hess_nnz(o), jn = lo_ocp_jac_nnz(o);
    ASSERT_TRUE(hn > 0);
    int *hr = malloc(sizeof(int) * hn), *hc = malloc(sizeof(int) * hn);
    int *jr = malloc(sizeof(int) * jn), *jc = malloc(sizeof(int) * jn);
    double *hv = malloc(sizeof(double) * hn), *jv = malloc(sizeof(double) * jn);
    double *H = calloc((size_t)NZ * NZ, sizeof(double)), *F = calloc((size_t)NZ * NZ, sizeof(double));
    double *gp = malloc(sizeof(double) * NZ), *gm = malloc(sizeof(double) * NZ);
    double *zz = malloc(sizeof(double) * NZ), *cmax = calloc(NZ, sizeof(double));
    lo_ocp_hess_structure(o, hr, hc);
    lo_ocp_jac_structure(o, jr, jc);
    ASSERT_INT_EQ(lo_ocp_eval_hessian(o, z, sigma, lam, hv), 0);
    for (int e = 0; e < hn; e++) {
        EXPECT_TRUE(hr[e] >= hc[e] && hr[e] < NZ && hc[e] >= 0);
        H[(size_t)hr[e] * NZ + hc[e]] += hv[e];
        if (hr[e] != hc[e]) H[(size_t)hc[e] * NZ + hr[e]] += hv[e];
    }
    for (int k = 0; k < NZ; k++) {
        /* Richardson-extrapolated central differences (error ~d^4): the snow's 0.2 mm
         * smoothing makes plain central differences of the NLP gradient err by 1e-3 near the
         * surface, a z step being a 1/h times larger step of xdot */
        memcpy(zz, z, sizeof(double) * NZ);
        double d = 2e-6 * (1 + fabs(z[k]));
        zz[k] = z[k] + d;
        lag_grad(o, zz, sigma, lam, jr, jc, jv, gp);
        zz[k] = z[k] - d;
        lag_grad(o, zz, sigma, lam, jr, jc, jv, gm);
        for (int j = 0; j < NZ; j++)
            F[(size_t)j * NZ + k] = -(gp[j] - gm[j]) / (2 * d) / 3.0;
        zz[k] = z[k] + 0.5 * d;
        lag_grad(o, zz, sigma, lam, jr, jc, jv, gp);
        zz[k] = z[k] - 0.5 * d;
        lag_grad(o, zz, sigma, lam, jr, jc, jv, gm);
        for (int j = 0; j < NZ; j++) {
            double f = F[(size_t)j * NZ + k] + 4.0 / 3.0 * (gp[j] - gm[j]) / d;
            F[(size_t)j * NZ + k] = f;
            cmax[k] = fmax(cmax[k], fabs(f));
            cmax[j] = fmax(cmax[j], fabs(f));
        }
    }
    /* entries outside the pattern: their differences relative to the larger column */
    unsigned char *inpat = calloc((size_t)NZ * NZ, 1);
    for (int e = 0; e < hn; e++)
        inpat[(size_t)hr[e] * NZ + hc[e]] = inpat[(size_t)hc[e] * NZ + hr[e]] = 1;
    double outside = 0;
    int oj = -1, ok_ = -1;
    for (int j = 0; j < NZ; j++)
        for (int k = 0; k < NZ; k++) {
            if (inpat[(size_t)j * NZ + k]) continue;
            double b = fabs(F[(size_t)j * NZ + k]) / (fmax(cmax[j], cmax[k]) + 1e-300);
            if (b > outside) outside = b, oj = j, ok_ = k;
        }
    free(inpat);
    if (oj >= 0) {
        char a1[LO_OCP_NAME_MAX], a2[LO_OCP_NAME_MAX];
        lo_ocp_var_name(o, oj % NV, a1, sizeof a1);
        lo_ocp_var_name(o, ok_ % NV, a2, sizeof a2);
        fprintf(stderr, "   outside the pattern: largest |FD| %.3g of its column's largest, at (%s@%d, %s@%d) = %.3g\n",
                outside, a1, oj / NV, a2, ok_ / NV, F[(size_t)oj * NZ + ok_]);
    }
    double worst = 0, wa = 0, wb = 0;
    int wj = -1, wk = -1;
    for (int j = 0; j < NZ; j++)
        for (int k = 0; k < NZ; k++) {
            double a = H[(size_t)j * NZ + k], b = 0.5 * (F[(size_t)j * NZ + k] + F[(size_t)k * NZ + j]);
            /* relative 1e-4, and 1e-5 of the larger column: forward differences of gradients
             * of size |G| carry ~1e-16 |G| / 1.5e-8 of rounding; a sign error in any entry
             * larger than 1e-5 of its column's largest fails */
            double tol = 1e-4 * fabs(b) + 1e-5 * fmax(cmax[j], cmax[k]) + 1e-9;
            double r = fabs(a - b) / tol;
            if (r > worst) worst = r, wa = a, wb = b, wj = j, wk = k;
        }
    char nj[LO_OCP_NAME_MAX] = "-", nk[LO_OCP_NAME_MAX] = "-";
    if (wj >= 0) {
        lo_ocp_var_name(o, wj % NV, nj, sizeof nj);
        lo_ocp_var_name(o, wk % NV, nk, sizeof nk);
    }
    fprintf(stderr, "   %-44s worst |H - FD|/tol %.3g at (%s@%d, %s@%d): H %.6g, FD %.6g\n", what,
            worst, nj, wj / NV, nk, wk / NV, wa, wb);
    EXPECT_TRUE(worst < 1.0);
    g_fd_largest = 0;
    for (int k = 0; k < NZ; k++)
        g_fd_largest = fmax(g_fd_largest, cmax[k]);
    free(hr), free(hc), free(jr), free(jc), free(hv), free(jv), free(H), free(F), free(gp);
    free(gm), free(zz), free(cmax);
}

static const char *const term_names[] = {"tracking", "effort", "acl", "reg_du", "reg_xdot"};

/* initial: node 0's envelope of the contraction rows (ocp.h, "Node 0"), as the study sets it */
static void build(enum lo_ocp_scheme scheme, const double *probe_z, int initial, lo_ocp **out)
{
    double t[NN];
    lo_ocp_grid_uniform(0.0, 0.04, NN, t, NULL);
    lo_ocp *o = NULL;
    lo_error err;
    ASSERT_INT_EQ(lo_ocp_create(&g_dae, NN, t, scheme, &o, &err), 0);
    int rows0[LO_NX];
    double xdl[LO_NX], xdh[LO_NX];
    int n0 = lo_ocp_model_initial_envelope(g_model, rows0, xdl, xdh, LO_NX);
    ASSERT_INT_EQ(n0, LO_NMUS);
    if (initial) ASSERT_INT_EQ(lo_ocp_set_initial_rows(o, n0, rows0, xdl, xdh, &err), 0);
    int tv[4] = {LO_Q_KNEE_R, LO_Q_TRUNK_TY, LO_X_QD + LO_Q_HIP_L, LO_NX + LO_M_VASTI_R};
    double data[4 * NN], sig[4] = {0.05, 0.02, 0.5, 0.2};
    for (int k = 0; k < 4 * NN; k++)
        data[k] = urand(-1, 1);
    int av[LO_NMUS];
    for (int j = 0; j < LO_NMUS; j++)
        av[j] = LO_X_A + j;
    ASSERT_INT_EQ(lo_ocp_add_tracking(o, term_names[0], 1.0, 4, tv, data, sig, &err), 0);
    ASSERT_INT_EQ(lo_ocp_add_effort(o, term_names[1], 10.0, LO_NMUS, av, &err), 1);
    /* a window over intervals 2 and part of 3 */
    ASSERT_INT_EQ(lo_ocp_add_node_cost(o, term_names[2], 3.0, 0.012, 0.025, lo_knee_acl_cost,
                                       &g_acl, &err),
                  2);
    int rows[2] = {LO_F_MB + LO_Q_KNEE_R, LO_F_MB + LO_Q_KNEE_L};
    ASSERT_INT_EQ(lo_ocp_set_node_cost_rows(o, 2, 2, rows, &err), 0);
    ASSERT_INT_EQ(lo_ocp_add_regularization(o, term_names[3], 0.1, LO_REG_DU, 0, NULL, &err), 3);
    ASSERT_INT_EQ(lo_ocp_add_regularization(o, term_names[4], 1e-3, LO_REG_XDOT, 0, NULL, &err),
                  4);
    ASSERT_INT_EQ(lo_ocp_hess_prepare(o, probe_z, &err), 0);
    *out = o;
}

/* Sets the five weights and prepares the pattern again at probe_z (NULL: structural), as
 * ipopt_adapter.c does before every solve: a node cost turned on or off drops the pattern. */
static void set_weights(lo_ocp *o, const double *w, const double *probe_z)
{
    lo_error err;
    for (int k = 0; k < 5; k++)
        ASSERT_INT_EQ(lo_ocp_set_weight(o, k, w[k], &err), 0);
    ASSERT_INT_EQ(lo_ocp_hess_prepare(o, probe_z, &err), 0);
}

static void run_scheme(enum lo_ocp_scheme scheme, int structural)
{
    double *zp = malloc(sizeof(double) * NZ), *z = malloc(sizeof(double) * NZ);
    /* the probe trajectory: the skis from 3 cm above to 2 cm in the snow */
    random_z(0.03, zp);
    double *tmp = malloc(sizeof(double) * NZ);
    random_z(-0.02, tmp);
    memcpy(zp + 3 * NV, tmp + 3 * NV, sizeof(double) * 2 * NV);
    lo_ocp *o = NULL;
    build(scheme, structural ? NULL : zp, 1, &o);
    ASSERT_TRUE(o != NULL);
    lo_ocp_hess_info hi;
    ASSERT_INT_EQ(lo_ocp_hess_info_get(o, &hi), 0);
    fprintf(stderr, "   %s, %s: %d colours, %d point entries, node %d, coupling %d\n",
            scheme ? "midpoint" : "backward Euler", structural ? "structural" : "probed",
            hi.colours, hi.point_nnz, hi.node_nnz, hi.coupling_nnz);
    int m = lo_ocp_ncon(o), n0 = lo_ocp_initial_rows(o, NULL);
    ASSERT_INT_EQ(n0, LO_NMUS);
    ASSERT_INT_EQ(m, (NN - 1) * LO_NX + 2 * LO_NMUS); /* 16 lower points, 16 upper */
    {
        /* node 0's envelope adds no entry to the Hessian's pattern (it lands in D_0) */
        lo_ocp *o2 = NULL;
        build(scheme, structural ? NULL : zp, 0, &o2);
        ASSERT_TRUE(o2 != NULL);
        EXPECT_INT_EQ(lo_ocp_hess_nnz(o), lo_ocp_hess_nnz(o2));
        lo_ocp_destroy(o2);
    }
    double *lam = malloc(sizeof(double) * m), *zero = calloc((size_t)m, sizeof(double));
    double *lam0 = calloc((size_t)m, sizeof(double)); /* node 0's rows only */
    double *laml = calloc((size_t)m, sizeof(double)), *lamu = calloc((size_t)m, sizeof(double));
    for (int r = 0; r < m; r++)
        lam[r] = urand(-1, 1);
    for (int r = m - 2 * n0; r < m; r++) {
        lam0[r] = lam[r];
        (r < m - n0 ? laml : lamu)[r] = lam[r]; /* the lower points' rows, the upper points' */
    }
    const double heights[2] = {0.05, -0.01};
    for (int hcase = 0; hcase < 2; hcase++) {
        random_z(heights[hcase], z);
        char what[96];
        const char *where = hcase ? "skis in the snow" : "skis in the air";
        /* the node cost must be active for its check to mean anything */
        double g = 0, x[LO_NX];
        memcpy(x, z + 2 * NV, sizeof x);
        double xd[LO_NX];
        for (int k = 0; k < LO_NX; k++)
            xd[k] = (z[2 * NV + k] - z[NV + k]) / 0.01;
        lo_knee_acl_cost(&g_acl, 0, x, xd, NULL, &g, NULL, NULL, NULL);
        EXPECT_TRUE(g > 0);
        const double *pz = structural ? NULL : zp;
        const double w[5] = {1.0, 10.0, 3.0, 0.1, 1e-3}, w0[5] = {0};
        /* the dynamics alone; the node cost of weight 0 has no entries in the pattern */
        set_weights(o, w0, pz);
        int nnz_off = lo_ocp_hess_nnz(o);
        snprintf(what, sizeof what, "dynamics, %s", where);
        check(o, z, 0.0, lam, what);
        /* node 0's envelope rows alone, and each point's alone (a side mixed up fails): their
         * block must be there (a nonzero Hessian) and right */
        snprintf(what, sizeof what, "node 0's envelope rows alone, %s", where);
        check(o, z, 0.0, lam0, what);
        EXPECT_TRUE(g_fd_largest > 1e-3);
        snprintf(what, sizeof what, "node 0's lower points alone, %s", where);
        check(o, z, 0.0, laml, what);
        EXPECT_TRUE(g_fd_largest > 1e-3);
        snprintf(what, sizeof what, "node 0's upper points alone, %s", where);
        check(o, z, 0.0, lamu, what);
        EXPECT_TRUE(g_fd_largest > 1e-3);
        /* each objective term alone */
        for (int t = 0; t < 5; t++) {
            double wt[5];
            for (int k = 0; k < 5; k++)
                wt[k] = k == t ? w[k] : 0.0;
            set_weights(o, wt, pz);
            snprintf(what, sizeof what, "%s, %s", term_names[t], where);
            check(o, z, 1.7, zero, what);
        }
        /* everything, forward and central */
        set_weights(o, w, pz);
        int nnz_on = lo_ocp_hess_nnz(o);
        fprintf(stderr, "   Hessian entries: %d with the node cost's weight 0, %d with it on\n",
                nnz_off, nnz_on);
        /* probed: the knees' rows add pairs the dynamics lack; structural: they are among them */
        if (structural)
            EXPECT_INT_EQ(nnz_off, nnz_on);
        else
            EXPECT_TRUE(nnz_off < nnz_on);
        snprintf(what, sizeof what, "all terms, %s", where);
        check(o, z, 1.7, lam, what);
        lo_ocp_hess_set_fd(o, LO_HESS_CENTRAL);
        snprintf(what, sizeof what, "all terms, central, %s", where);
        check(o, z, 1.7, lam, what);
        lo_ocp_hess_set_fd(o, LO_HESS_FORWARD);
    }
    /* cost per interval */
    int hn = lo_ocp_hess_nnz(o);
    double *hv = malloc(sizeof(double) * hn);
    struct timespec a, b;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &a);
    for (int r = 0; r < 20; r++)
        lo_ocp_eval_hessian(o, z, 1.0, lam, hv);
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &b);
    double us = 1e6 * ((b.tv_sec - a.tv_sec) + 1e-9 * (b.tv_nsec - a.tv_nsec)) / 20 / (NN - 1);
    fprintf(stderr, "   Hessian: %.0f us CPU per interval (forward differences)\n", us);
    free(hv), free(lam), free(lam0), free(laml), free(lamu), free(zero), free(z), free(zp);
    free(tmp);
    lo_ocp_destroy(o);
}

static void test_euler_probed(void)
{
    run_scheme(LO_SCHEME_BACKWARD_EULER, 0);
}
static void test_midpoint_probed(void)
{
    run_scheme(LO_SCHEME_MIDPOINT, 0);
}
static void test_euler_structural(void)
{
    run_scheme(LO_SCHEME_BACKWARD_EULER, 1);
}

/* The Gauss-Newton form of J_acl (lo_ocp_hess_set_node_cost): with J_acl alone (weight w,
 * sigma, no multipliers) the assembled Hessian must be sigma w sum_i wq_i sum_k grad_z r_k
 * grad_z r_k^T, with grad_z r_k taken here by central differences of the residuals at each
 * interval's collocation point (backward Euler: x_i, (x_i - x_{i-1}) / h, u_i), independently of
 * the pattern and the scatter; the residuals must also reproduce the cost (1/2 sum r_k^2 = g and
 * sum r_k grad r_k = grad g). Printed: the worst entry, and how far the exact form is from it. */
static void test_gauss_newton(void)
{
    double *zp = malloc(sizeof(double) * NZ), *z = malloc(sizeof(double) * NZ);
    random_z(0.03, zp);
    lo_ocp *o = NULL;
    build(LO_SCHEME_BACKWARD_EULER, zp, 0, &o);
    ASSERT_TRUE(o != NULL);
    lo_error err;
    ASSERT_INT_EQ(lo_ocp_set_node_cost_residuals(o, 2, 2, lo_knee_acl_residuals, &err), 0);
    const double w[5] = {0, 0, 3.0, 0, 0}, sigma = 1.7;
    set_weights(o, w, zp);
    random_z(-0.01, z);
    double t[NN], wq[NN];
    lo_ocp_grid_uniform(0.0, 0.04, NN, t, NULL);
    for (int i = 1; i < NN; i++) {
        double a = fmax(t[i - 1], 0.012), b = fmin(t[i], 0.025);
        wq[i] = b > a ? b - a : 0.0;
    }
    double *G = calloc((size_t)NZ * NZ, sizeof(double)), *dr = malloc(sizeof(double) * 2 * NZ);
    double worst_cost = 0;
    for (int i = 1; i < NN; i++) {
        if (!(wq[i] > 0)) continue;
        double h = t[i] - t[i - 1], x[LO_NX], xd[LO_NX], r[2], rp[2], rm[2];
        double rx[2 * LO_NX] = {0}, rxd[2 * LO_NX] = {0}, gx[LO_NX] = {0}, gxd[LO_NX] = {0}, g;
        memcpy(x, z + i * NV, sizeof x);
        for (int k = 0; k < LO_NX; k++)
            xd[k] = (z[i * NV + k] - z[(i - 1) * NV + k]) / h;
        ASSERT_INT_EQ(lo_knee_acl_residuals(&g_acl, 0, x, xd, NULL, r, rx, rxd, NULL), 0);
        ASSERT_INT_EQ(lo_knee_acl_cost(&g_acl, 0, x, xd, NULL, &g, gx, gxd, NULL), 0);
        worst_cost = fmax(worst_cost, fabs(0.5 * (r[0] * r[0] + r[1] * r[1]) - g) / (g + 1e-300));
        for (int k = 0; k < LO_NX; k++) {
            double sx = r[0] * rx[k] + r[1] * rx[LO_NX + k];
            double sxd = r[0] * rxd[k] + r[1] * rxd[LO_NX + k];
            worst_cost = fmax(worst_cost, fabs(sx - gx[k]) / (fabs(gx[k]) + 1e-12));
            worst_cost = fmax(worst_cost, fabs(sxd - gxd[k]) / (fabs(gxd[k]) + 1e-12));
        }
        /* grad_z r over the two nodes of the interval, by central differences */
        memset(dr, 0, sizeof(double) * 2 * NZ);
        for (int v = (i - 1) * NV; v < (i + 1) * NV; v++) {
            double zz[NZ], d = 1e-6 * (1 + fabs(z[v]));
            double xs[LO_NX], xds[LO_NX];
            for (int sgn = 0; sgn < 2; sgn++) {
                memcpy(zz, z, sizeof zz);
                zz[v] += sgn ? -d : d;
                memcpy(xs, zz + i * NV, sizeof xs);
                for (int k = 0; k < LO_NX; k++)
                    xds[k] = (zz[i * NV + k] - zz[(i - 1) * NV + k]) / h;
                ASSERT_INT_EQ(lo_knee_acl_residuals(&g_acl, 0, xs, xds, NULL, sgn ? rm : rp, NULL,
                                                    NULL, NULL),
                              0);
            }
            for (int k = 0; k < 2; k++)
                dr[k * NZ + v] = (rp[k] - rm[k]) / (2 * d);
        }
        for (int k = 0; k < 2; k++)
            for (int a = 0; a < NZ; a++)
                for (int b = 0; b < NZ; b++)
                    G[(size_t)a * NZ + b] += sigma * w[2] * wq[i] * dr[k * NZ + a] * dr[k * NZ + b];
    }
    fprintf(stderr, "   residuals against the cost: worst relative difference %.3g\n", worst_cost);
    EXPECT_TRUE(worst_cost < 1e-12);
    int hn = lo_ocp_hess_nnz(o), m = lo_ocp_ncon(o);
    int *hr = malloc(sizeof(int) * hn), *hc = malloc(sizeof(int) * hn);
    double *hv = malloc(sizeof(double) * hn), *zero = calloc((size_t)m, sizeof(double));
    double *H = calloc((size_t)NZ * NZ, sizeof(double));
    lo_ocp_hess_structure(o, hr, hc);
    for (int mode = 0; mode < 2; mode++) {
        ASSERT_INT_EQ(lo_ocp_hess_set_node_cost(o, mode ? LO_HESS_NODE_GAUSS_NEWTON
                                                        : LO_HESS_NODE_EXACT),
                      0);
        ASSERT_INT_EQ(lo_ocp_eval_hessian(o, z, sigma, zero, hv), 0);
        memset(H, 0, sizeof(double) * NZ * NZ);
        for (int e = 0; e < hn; e++) {
            H[(size_t)hr[e] * NZ + hc[e]] += hv[e];
            if (hr[e] != hc[e]) H[(size_t)hc[e] * NZ + hr[e]] += hv[e];
        }
        double gmax = 0, worst = 0;
        for (int e = 0; e < NZ * NZ; e++)
            gmax = fmax(gmax, fabs(G[e]));
        for (int e = 0; e < NZ * NZ; e++)
            worst = fmax(worst, fabs(H[e] - G[e]) / (1e-5 * fabs(G[e]) + 1e-6 * gmax));
        fprintf(stderr, "   J_acl %s Hessian against sum grad r grad r^T: worst |H - GN|/tol %.3g "
                        "(largest GN entry %.3g)\n", mode ? "Gauss-Newton" : "exact", worst, gmax);
        if (mode) EXPECT_TRUE(worst < 1.0);
        else EXPECT_TRUE(worst > 1.0); /* the exact form has the r Hess r part */
    }
    EXPECT_INT_EQ(lo_ocp_hess_set_node_cost(o, (enum lo_hess_node)7), LO_EINVAL);
    EXPECT_INT_EQ(lo_ocp_set_node_cost_residuals(o, 0, 2, lo_knee_acl_residuals, &err), LO_EINVAL);
    EXPECT_INT_EQ(lo_ocp_set_node_cost_residuals(o, 2, 0, lo_knee_acl_residuals, &err), LO_EINVAL);
    fprintf(stderr, "   %s\n", err.text);
    free(hr), free(hc), free(hv), free(zero), free(H), free(G), free(dr), free(z), free(zp);
    lo_ocp_destroy(o);
}

/* The constraint Jacobian's node-0 rows on the skier (the 16 contraction rows' envelope, 32 NLP
 * rows at (x_0, -+vmax, u_0)) against central differences of the constraints over the columns
 * of nodes 0 and 1: the pattern has node 0's columns only, and every nonzero difference (node
 * 1's columns included) must be in it; skis in the snow, both schemes. Prints the worst entry. */
static void test_initial_rows_jacobian(void)
{
    for (int scheme = 0; scheme < 2; scheme++) {
        double *z = malloc(sizeof(double) * NZ);
        random_z(-0.01, z);
        lo_ocp *o = NULL;
        build((enum lo_ocp_scheme)scheme, NULL, 1, &o);
        ASSERT_TRUE(o != NULL);
        int m = lo_ocp_ncon(o), n0 = 2 * lo_ocp_initial_rows(o, NULL), r0 = m - n0;
        int jn = lo_ocp_jac_nnz(o);
        int *jr = malloc(sizeof(int) * jn), *jc = malloc(sizeof(int) * jn);
        double *jv = malloc(sizeof(double) * jn), *gp = malloc(sizeof(double) * m);
        double *gm = malloc(sizeof(double) * m);
        double *J = calloc((size_t)n0 * 2 * NV, sizeof(double));
        unsigned char *in = calloc((size_t)n0 * 2 * NV, 1);
        lo_ocp_jac_structure(o, jr, jc);
        ASSERT_INT_EQ(lo_ocp_eval_jacobian(o, z, jv), 0);
        for (int e = 0; e < jn; e++) {
            if (jr[e] < r0) continue;
            ASSERT_TRUE(jc[e] < NV); /* node 0 only: xdot is a constant there */
            J[(size_t)(jr[e] - r0) * 2 * NV + jc[e]] = jv[e];
            in[(size_t)(jr[e] - r0) * 2 * NV + jc[e]] = 1;
        }
        double worst = 0;
        int wr = 0, wc = 0, outside = 0;
        for (int c = 0; c < 2 * NV; c++) {
            double z0 = z[c], d = 1e-6 * (1 + fabs(z0));
            z[c] = z0 + d;
            ASSERT_INT_EQ(lo_ocp_eval_constraints(o, z, gp), 0);
            z[c] = z0 - d;
            ASSERT_INT_EQ(lo_ocp_eval_constraints(o, z, gm), 0);
            z[c] = z0;
            for (int k = 0; k < n0; k++) {
                double fd = (gp[r0 + k] - gm[r0 + k]) / (2 * d), an = J[(size_t)k * 2 * NV + c];
                if (!in[(size_t)k * 2 * NV + c] && fabs(fd) > 1e-9) outside++;
                double r = fabs(an - fd) / (1e-5 * (1 + fabs(fd)));
                if (r > worst) worst = r, wr = k, wc = c;
            }
        }
        char rn[LO_OCP_NAME_MAX], vn[LO_OCP_NAME_MAX];
        lo_ocp_row_name(o, r0 + wr, rn, sizeof rn);
        lo_ocp_var_name(o, wc % NV, vn, sizeof vn);
        fprintf(stderr, "   %s: node 0's %d envelope rows, worst |J - FD|/tol %.3g at (%s@0, %s@%d), %d "
                        "nonzero differences outside the pattern\n",
                scheme ? "midpoint" : "backward Euler", n0, worst, rn, vn, wc / NV, outside);
        EXPECT_TRUE(worst < 1.0);
        EXPECT_INT_EQ(outside, 0);
        free(z), free(jr), free(jc), free(jv), free(gp), free(gm), free(J), free(in);
        lo_ocp_destroy(o);
    }
}

/* Bad input: a node-cost declaration names its problem. */
static void test_errors(void)
{
    double t[NN];
    lo_ocp_grid_uniform(0.0, 0.04, NN, t, NULL);
    lo_ocp *o = NULL;
    lo_error err;
    ASSERT_INT_EQ(lo_ocp_create(&g_dae, NN, t, LO_SCHEME_BACKWARD_EULER, &o, &err), 0);
    int av = LO_X_A;
    ASSERT_INT_EQ(lo_ocp_add_effort(o, "effort", 1.0, 1, &av, &err), 0);
    int rows[1] = {LO_NX};
    EXPECT_INT_EQ(lo_ocp_set_node_cost_rows(o, 0, 1, rows, &err), LO_EINVAL);
    ASSERT_INT_EQ(lo_ocp_add_node_cost(o, "acl", 1.0, 0, 1, lo_knee_acl_cost, &g_acl, &err), 1);
    EXPECT_INT_EQ(lo_ocp_set_node_cost_rows(o, 1, 1, rows, &err), LO_EINVAL);
    fprintf(stderr, "   %s\n", err.text);
    EXPECT_TRUE(strstr(err.text, "row 82") != NULL);
    lo_ocp_destroy(o);
}

int main(void)
{
    srand(12);
    lo_model_params mp;
    lo_model_params_default(&mp);
    if (lo_model_create(&mp, &g_model, NULL) || lo_ocp_dae_from_model(g_model, &g_dae, NULL)) {
        fprintf(stderr, "model setup failed\n");
        return 1;
    }
    g_acl.model = g_model;
    g_acl.c = 1000.0;
    TEST_RUN(test_euler_probed);
    TEST_RUN(test_midpoint_probed);
    TEST_RUN(test_euler_structural);
    TEST_RUN(test_gauss_newton);
    TEST_RUN(test_initial_rows_jacobian);
    TEST_RUN(test_errors);
    lo_model_destroy(g_model);
    return TEST_DONE();
}
