/*
 * test_ocp_derivs.c: the assembled NLP's objective gradient and constraint Jacobian (ocp.c)
 * against central differences at random points, for both schemes, with every objective term
 * active (tracking, effort, a windowed node-cost callback, both regularisations), on the
 * pendulum and the single-muscle DAE (testproblems.h). Also checks that the Jacobian pattern
 * misses no nonzero (every entry outside it has a zero difference quotient), the DAEs' own
 * Jacobians, and the grid functions.
 */
#include <math.h>
#include <stdlib.h>

#include "ipopt_adapter.h"
#include "lo_test.h"
#include "ocp.h"
#include "testproblems.h"

static double urand(double a, double b)
{
    return a + (b - a) * (double)rand() / (double)RAND_MAX;
}

/* A node cost touching x, xdot and u nonlinearly: g = 1/2 (x0 xd_last + x_last^2)^2 + u0 xd0. */
static int node_cost(void *ctx, double t, const double *x, const double *xd, const double *u,
                     double *g, double *gx, double *gxd, double *gu)
{
    int nx = *(const int *)ctx, l = nx - 1;
    double s = x[0] * xd[l] + x[l] * x[l];
    *g = 0.5 * s * s + u[0] * xd[0] + 0.1 * t;
    if (gx) {
        gx[0] += s * xd[l];
        gx[l] += s * 2.0 * x[l];
    }
    if (gxd) {
        gxd[l] += s * x[0];
        gxd[0] += u[0];
    }
    if (gu) gu[0] += xd[0];
    return 0;
}

/* Central-difference check of the DAE's own Jacobians at (x, xd, u). */
static void check_dae(const lo_dae *d, const double *x, const double *xd, const double *u)
{
    double f[8], fp[8], fm[8], jx[32], jxd[32], ju[32], xx[8], xxd[8], uu[8];
    ASSERT_INT_EQ(d->eval(d->ctx, x, xd, u, f, jx, jxd, ju), 0);
    const lo_sparse_pattern *pats[3] = {d->jx, d->jxdot, d->ju};
    double *vals[3] = {jx, jxd, ju};
    int ncols[3] = {d->nx, d->nx, d->nu};
    for (int w = 0; w < 3; w++) {
        for (int c = 0; c < ncols[w]; c++) {
            memcpy(xx, x, sizeof(double) * d->nx);
            memcpy(xxd, xd, sizeof(double) * d->nx);
            memcpy(uu, u, sizeof(double) * d->nu);
            double *v = w == 0 ? &xx[c] : w == 1 ? &xxd[c] : &uu[c], v0 = *v;
            double hstep = 1e-6 * fmax(1.0, fabs(v0));
            *v = v0 + hstep;
            d->eval(d->ctx, xx, xxd, uu, fp, NULL, NULL, NULL);
            *v = v0 - hstep;
            d->eval(d->ctx, xx, xxd, uu, fm, NULL, NULL, NULL);
            for (int r = 0; r < d->nf; r++) {
                double fd = (fp[r] - fm[r]) / (2 * hstep), an = 0;
                for (int k = pats[w]->colptr[c]; k < pats[w]->colptr[c + 1]; k++)
                    if (pats[w]->row[k] == r) an = vals[w][k];
                EXPECT_NEAR(an, fd, 1e-6 * (1 + fabs(fd)));
            }
        }
    }
}

/* n0, rows0: DAE rows with node 0's envelope (lo_ocp_set_initial_rows) at xdot xdl and xdh;
 * their constraint values are also checked against the DAE evaluated here at (x_0, xdl, u_0)
 * and (x_0, xdh, u_0), their bounds, and that their Jacobian reaches node 0's columns only. */
static void check_nlp(const lo_dae *dae, enum lo_ocp_scheme scheme, const double *xlo,
                      const double *xhi, double ulo, double uhi, int n0, const int *rows0,
                      const double *xdl, const double *xdh)
{
    int n = 7, nx = dae->nx, nv = nx + dae->nu;
    double t[7];
    ASSERT_INT_EQ(lo_ocp_grid_refined(-0.1, 0.2, n, 0.0, 0.05, 3.0, t, NULL), 0);
    lo_ocp *o = NULL;
    lo_error err;
    ASSERT_INT_EQ(lo_ocp_create(dae, n, t, scheme, &o, &err), 0);
    ASSERT_INT_EQ(lo_ocp_set_initial_rows(o, n0, rows0, xdl, xdh, &err), 0);
    int track_vars[2] = {0, nx}; /* a state and the control */
    double data[2 * 7], sigma[2] = {0.3, 0.5};
    for (int k = 0; k < 2 * n; k++)
        data[k] = urand(-0.5, 0.5);
    int eff_vars[2] = {nx - 1, nx};
    int ctx = nx;
    EXPECT_INT_EQ(lo_ocp_add_tracking(o, "tracking", 1.3, 2, track_vars, data, sigma, &err), 0);
    EXPECT_INT_EQ(lo_ocp_add_effort(o, "effort", 10.0, 2, eff_vars, &err), 1);
    /* window edges inside intervals, so partial overlaps are exercised */
    EXPECT_INT_EQ(lo_ocp_add_node_cost(o, "acl", 2.0, 0.013, 0.061, node_cost, &ctx, &err), 2);
    EXPECT_INT_EQ(lo_ocp_add_regularization(o, "reg_du", 0.7, LO_REG_DU, 0, NULL, &err), 3);
    EXPECT_INT_EQ(lo_ocp_add_regularization(o, "reg_xdot", 0.01, LO_REG_XDOT, 0, NULL, &err), 4);
    ASSERT_INT_EQ(lo_ocp_nterms(o), 5);

    int nvar = lo_ocp_nvar(o), m = lo_ocp_ncon(o), nnz = lo_ocp_jac_nnz(o);
    ASSERT_INT_EQ(nvar, n * nv);
    ASSERT_INT_EQ(m, (n - 1) * dae->nf + 2 * n0);
    double *z = malloc(sizeof(double) * nvar), *grad = malloc(sizeof(double) * nvar);
    double *g0 = malloc(sizeof(double) * m), *gp = malloc(sizeof(double) * m);
    double *gm = malloc(sizeof(double) * m), *jv = malloc(sizeof(double) * nnz);
    int *jr = malloc(sizeof(int) * nnz), *jc = malloc(sizeof(int) * nnz);
    double *dense = calloc((size_t)m * nvar, sizeof(double));
    char *in_pat = calloc((size_t)m * nvar, 1);
    for (int k = 0; k < n; k++) {
        for (int v = 0; v < nx; v++)
            z[k * nv + v] = urand(xlo[v], xhi[v]);
        for (int j = 0; j < dae->nu; j++)
            z[k * nv + nx + j] = urand(ulo, uhi);
    }
    double obj, terms[5];
    ASSERT_INT_EQ(lo_ocp_eval_objective(o, z, &obj, terms), 0);
    double sum = 0;
    for (int k = 0; k < 5; k++) {
        EXPECT_TRUE(terms[k] != 0.0);
        sum += terms[k];
    }
    EXPECT_NEAR(obj, sum, 1e-12 * fabs(sum));
    ASSERT_INT_EQ(lo_ocp_eval_gradient(o, z, grad), 0);
    ASSERT_INT_EQ(lo_ocp_eval_constraints(o, z, g0), 0);
    if (n0 > 0) {
        const double *inv = lo_ocp_row_inv_nominal(o);
        const double *gl = lo_ocp_con_lower(o), *gu = lo_ocp_con_upper(o);
        for (int side = 0; side < 2; side++) {
            double f[8];
            ASSERT_INT_EQ(dae->eval(dae->ctx, z, side ? xdh : xdl, z + nx, f, NULL, NULL, NULL), 0);
            for (int k = 0; k < n0; k++) {
                int row = (n - 1) * dae->nf + side * n0 + k;
                EXPECT_NEAR(g0[row], f[rows0[k]] * inv[rows0[k]], 1e-14 * (1 + fabs(f[rows0[k]])));
                EXPECT_INT_EQ(lo_ocp_row_node(o, row), 0);
                EXPECT_INT_EQ(lo_ocp_row_dae(o, row), rows0[k]);
                /* lower point: f >= 0; upper point: f <= 0 */
                EXPECT_NEAR(side ? gu[row] : gl[row], 0.0, 0);
                EXPECT_TRUE(side ? gl[row] == -INFINITY : gu[row] == INFINITY);
            }
        }
        for (int row = 0; row < (n - 1) * dae->nf; row++)
            EXPECT_TRUE(gl[row] == 0.0 && gu[row] == 0.0);
        fprintf(stderr, "   %s, %d node-0 envelope rows: node 0's first rows %.4g (lower), %.4g\n",
                scheme ? "midpoint" : "backward Euler", n0, g0[(n - 1) * dae->nf],
                g0[(n - 1) * dae->nf + n0]);
    }
    ASSERT_INT_EQ(lo_ocp_eval_jacobian(o, z, jv), 0);
    lo_ocp_jac_structure(o, jr, jc);
    int beyond0 = 0;
    for (int k = 0; k < nnz; k++) {
        ASSERT_TRUE(jr[k] >= 0 && jr[k] < m && jc[k] >= 0 && jc[k] < nvar);
        if (jr[k] >= (n - 1) * dae->nf && jc[k] >= nv) beyond0++; /* node 0's rows: node 0 only */
        EXPECT_TRUE(!in_pat[(size_t)jr[k] * nvar + jc[k]]); /* each entry once */
        in_pat[(size_t)jr[k] * nvar + jc[k]] = 1;
        dense[(size_t)jr[k] * nvar + jc[k]] = jv[k];
    }
    int bad = 0;
    for (int c = 0; c < nvar; c++) {
        double z0 = z[c], hstep = 1e-6 * fmax(1.0, fabs(z0)), fp, fm;
        z[c] = z0 + hstep;
        lo_ocp_eval_objective(o, z, &fp, NULL);
        lo_ocp_eval_constraints(o, z, gp);
        z[c] = z0 - hstep;
        lo_ocp_eval_objective(o, z, &fm, NULL);
        lo_ocp_eval_constraints(o, z, gm);
        z[c] = z0;
        double fd = (fp - fm) / (2 * hstep);
        EXPECT_NEAR(grad[c], fd, 1e-6 * (1 + fabs(fd)));
        for (int r = 0; r < m; r++) {
            double fdj = (gp[r] - gm[r]) / (2 * hstep);
            if (!in_pat[(size_t)r * nvar + c] && fabs(fdj) > 1e-9) bad++;
            EXPECT_NEAR(dense[(size_t)r * nvar + c], fdj, 1e-6 * (1 + fabs(fdj)));
        }
    }
    EXPECT_INT_EQ(bad, 0);
    EXPECT_INT_EQ(beyond0, 0);
    lo_ocp_eval_stats st;
    lo_ocp_eval_stats_get(o, &st);
    EXPECT_TRUE(st.n_obj > 0 && st.n_jac == 1 && st.seconds > 0);
    free(z), free(grad), free(g0), free(gp), free(gm), free(jv), free(jr), free(jc);
    free(dense), free(in_pat);
    lo_ocp_destroy(o);
}

static void test_pendulum_derivs(void)
{
    lo_pendulum p;
    lo_pendulum_default(&p);
    p.damping = 0.3;
    lo_dae d;
    ASSERT_INT_EQ(lo_pendulum_dae(&p, &d, NULL), 0);
    double x[2] = {0.7, -1.2}, xd[2] = {0.4, 2.5}, u[1] = {0.3};
    check_dae(&d, x, xd, u);
    double lo[2] = {-2, -3}, hi[2] = {2, 3};
    check_nlp(&d, LO_SCHEME_BACKWARD_EULER, lo, hi, -1, 1, 0, NULL, NULL, NULL);
    check_nlp(&d, LO_SCHEME_MIDPOINT, lo, hi, -1, 1, 0, NULL, NULL, NULL);
    /* a row at node 0 only for the machinery (the pendulum's row 1 grows with domega/dt, so it
     * is no envelope, ocp.h "Node 0"; the derivatives do not care) */
    int r1[1] = {1};
    double pl[2] = {-1.0, -4.0}, ph[2] = {1.0, 4.0};
    check_nlp(&d, LO_SCHEME_BACKWARD_EULER, lo, hi, -1, 1, 1, r1, pl, ph);
}

static void test_muscle_derivs(void)
{
    lo_test_muscle p;
    lo_test_muscle_default(&p);
    lo_dae d;
    ASSERT_INT_EQ(lo_test_muscle_dae(&p, &d, NULL), 0);
    double x[4] = {0.315, 0.02, 0.3, 1.04}, xd[4] = {0.02, -0.3, 1.5, 0.7}, u[1] = {0.6};
    check_dae(&d, x, xd, u);
    /* states where the tendon is stretched and the fibre longer than optimal (no kinks) */
    double lo[4] = {0.318, -0.05, 0.05, 1.03}, hi[4] = {0.322, 0.05, 0.9, 1.06};
    check_nlp(&d, LO_SCHEME_BACKWARD_EULER, lo, hi, 0.05, 0.95, 0, NULL, NULL, NULL);
    check_nlp(&d, LO_SCHEME_MIDPOINT, lo, hi, 0.05, 0.95, 0, NULL, NULL, NULL);
    /* the contraction row's envelope (lcedot in [-vmax, vmax]) and, for the machinery, the
     * activation row's, contraction first (any order) */
    int r0[2] = {3, 2};
    double ml[4] = {0, 0, -2.0, -p.vmax}, mh[4] = {0, 0, 2.0, p.vmax};
    check_nlp(&d, LO_SCHEME_BACKWARD_EULER, lo, hi, 0.05, 0.95, 2, r0, ml, mh);
    check_nlp(&d, LO_SCHEME_MIDPOINT, lo, hi, 0.05, 0.95, 2, r0, ml, mh);
}

static void test_grids(void)
{
    double t[11];
    ASSERT_INT_EQ(lo_ocp_grid_uniform(-0.1, 0.27, 11, t, NULL), 0);
    EXPECT_NEAR(t[0], -0.1, 1e-15);
    EXPECT_NEAR(t[10], 0.27, 1e-15);
    EXPECT_NEAR(t[5] - t[4], 0.037, 1e-12);
    /* factor 4 on [0, 0.1] of [-0.1, 0.27]: cumulative length 0.1 + 0.4 + 0.17 = 0.67 */
    ASSERT_INT_EQ(lo_ocp_grid_refined(-0.1, 0.27, 11, 0.0, 0.1, 4.0, t, NULL), 0);
    double hin = 0.067 / 4.0, hout = 0.067;
    int nin = 0;
    for (int k = 1; k < 11; k++) {
        EXPECT_TRUE(t[k] > t[k - 1]);
        if (t[k - 1] >= 0.0 && t[k] <= 0.1) {
            EXPECT_NEAR(t[k] - t[k - 1], hin, 1e-12);
            nin++;
        } else if (t[k] <= 0.0 || t[k - 1] >= 0.1) {
            EXPECT_NEAR(t[k] - t[k - 1], hout, 1e-12);
        }
    }
    EXPECT_TRUE(nin >= 4);
    EXPECT_NEAR(t[10], 0.27, 1e-15);
    lo_error err;
    EXPECT_INT_EQ(lo_ocp_grid_uniform(0, 1, 1, t, &err), LO_EINVAL);
    EXPECT_INT_EQ(lo_ocp_grid_refined(0, 1, 5, 0.2, 0.1, 2, t, &err), LO_EINVAL);
    EXPECT_INT_EQ(lo_ocp_grid_refined(0, 1, 5, 0.1, 0.2, 0.5, t, &err), LO_EINVAL);
}

static void test_setup_errors(void)
{
    lo_pendulum p;
    lo_pendulum_default(&p);
    lo_dae d;
    ASSERT_INT_EQ(lo_pendulum_dae(&p, &d, NULL), 0);
    double t[3] = {0, 0.1, 0.1};
    lo_ocp *o = NULL;
    lo_error err;
    EXPECT_INT_EQ(lo_ocp_create(&d, 3, t, LO_SCHEME_BACKWARD_EULER, &o, &err), LO_EINVAL);
    EXPECT_TRUE(o == NULL);
    t[2] = 0.2;
    ASSERT_INT_EQ(lo_ocp_create(&d, 3, t, LO_SCHEME_BACKWARD_EULER, &o, &err), 0);
    EXPECT_INT_EQ(lo_ocp_set_bounds(o, 0, 0, 1.0, -1.0, &err), LO_EINVAL);
    EXPECT_TRUE(strstr(err.text, "theta") != NULL);
    EXPECT_INT_EQ(lo_ocp_set_bounds(o, 5, 0, -1.0, 1.0, &err), LO_EINVAL);
    EXPECT_INT_EQ(lo_ocp_fix(o, 0, 1, NAN, &err), LO_EINVAL);
    EXPECT_INT_EQ(lo_ocp_fix(o, -1, 2, 0.5, &err), 0);
    EXPECT_NEAR(lo_ocp_lower(o)[2 * 3 + 2], 0.5, 0);
    EXPECT_NEAR(lo_ocp_upper(o)[2 * 3 + 2], 0.5, 0);
    int vars[1] = {7};
    double sigma[1] = {1}, data[3] = {0, 0, 0};
    EXPECT_INT_EQ(lo_ocp_add_effort(o, "effort", 1, 1, vars, &err), LO_EINVAL);
    vars[0] = 0;
    sigma[0] = 0;
    EXPECT_INT_EQ(lo_ocp_add_tracking(o, "tracking", 1, 1, vars, data, sigma, &err), LO_EINVAL);
    EXPECT_INT_EQ(lo_ocp_add_effort(o, "effort", -1, 1, vars, &err), LO_EINVAL);
    EXPECT_INT_EQ(lo_ocp_nterms(o), 0);
    /* node-0 rows: out of range, listed twice, too many; a good set, then none again */
    int rows[3] = {1, 2, 1};
    double dl[2] = {-1, -1}, dh[2] = {1, 1};
    EXPECT_INT_EQ(lo_ocp_set_initial_rows(o, 2, rows + 1, dl, dh, &err), LO_EINVAL);
    fprintf(stderr, "   %s\n", err.text);
    EXPECT_TRUE(strstr(err.text, "row 2") != NULL);
    rows[0] = 1, rows[1] = 1;
    EXPECT_INT_EQ(lo_ocp_set_initial_rows(o, 2, rows, dl, dh, &err), LO_EINVAL);
    fprintf(stderr, "   %s\n", err.text);
    EXPECT_TRUE(strstr(err.text, "twice") != NULL && strstr(err.text, "omega") == NULL);
    EXPECT_INT_EQ(lo_ocp_set_initial_rows(o, 3, rows, dl, dh, &err), LO_EINVAL);
    fprintf(stderr, "   %s\n", err.text);
    /* no xdot vectors; a box with lo > hi (names the state) */
    EXPECT_INT_EQ(lo_ocp_set_initial_rows(o, 1, rows, NULL, dh, &err), LO_EINVAL);
    fprintf(stderr, "   %s\n", err.text);
    dl[1] = 2;
    EXPECT_INT_EQ(lo_ocp_set_initial_rows(o, 1, rows, dl, dh, &err), LO_EINVAL);
    fprintf(stderr, "   %s\n", err.text);
    EXPECT_TRUE(strstr(err.text, "omega") != NULL);
    dl[1] = -1;
    EXPECT_INT_EQ(lo_ocp_initial_rows(o, NULL), 0);
    EXPECT_INT_EQ(lo_ocp_set_initial_rows(o, 1, rows, dl, dh, &err), 0);
    EXPECT_INT_EQ(lo_ocp_ncon(o), 2 * 2 + 2);
    EXPECT_INT_EQ(lo_ocp_row_dae(o, 5), 1);
    EXPECT_INT_EQ(lo_ocp_jac_nnz(o) > 0, 1);
    EXPECT_INT_EQ(lo_ocp_set_initial_rows(o, 0, NULL, NULL, NULL, &err), 0);
    EXPECT_INT_EQ(lo_ocp_ncon(o), 2 * 2);
    EXPECT_INT_EQ(lo_ocp_row_dae(o, 4), -1);
    lo_ocp_destroy(o);
    lo_ocp_destroy(NULL);

    lo_solver_options so;
    lo_solver_options_default(&so);
    EXPECT_INT_EQ(lo_solver_options_validate(&so, &err), 0);
    so.max_iter = -3;
    EXPECT_INT_EQ(lo_solver_options_validate(&so, &err), LO_EINVAL);
    EXPECT_STR_EQ(err.pointer, "/max_iter");
    lo_solver_options_default(&so);
    snprintf(so.mu_strategy, sizeof so.mu_strategy, "fast");
    EXPECT_INT_EQ(lo_solver_options_validate(&so, &err), LO_EINVAL);
    EXPECT_STR_EQ(err.pointer, "/mu_strategy");
}

int main(void)
{
    srand(12345);
    TEST_RUN(test_grids);
    TEST_RUN(test_setup_errors);
    TEST_RUN(test_pendulum_derivs);
    TEST_RUN(test_muscle_derivs);
    return TEST_DONE();
}
