/*
 * bench_hessian.c: what the exact Hessian of the skier's collocation NLP costs (ocp_hessian.c):
 * the colouring (collocation-point variables, colours, hubs, pattern sizes) and the CPU time of
 * lo_ocp_eval_hessian per interval, with forward and with central differences, beside one
 * Jacobian evaluation of the NLP and one DAE evaluation. The problem: 21 nodes over 0.1 s,
 * backward Euler, a landing posture with the skis 1 mm in the snow, tracking + effort + J_acl
 * (declared on the knee rows as api/runner.c does) + du regularisation, random multipliers.
 *
 * Run: build/bench/bench_hessian [seconds per measurement, default 1] [nodes, default 21]
 * (more nodes on the same 0.1 s: the cost per interval should not change with the node count;
 * issue 12's "time per iteration linear in N")
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "knee.h"
#include "model.h"
#include "ocp.h"

#define NN_MAX 481
static int NN = 21; /* nodes (argv[2]) */

static double cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv)
{
    double secs = argc > 1 ? atof(argv[1]) : 1.0;
    if (!(secs > 0) || secs > 60) secs = 1.0;
    if (argc > 2) NN = atoi(argv[2]);
    if (NN < 3 || NN > NN_MAX) {
        fprintf(stderr, "bench_hessian: nodes must be 3..%d, not %s\n", NN_MAX, argv[2]);
        return 2;
    }
    lo_model_params mp;
    lo_model_params_default(&mp);
    lo_model *m = NULL;
    lo_error err;
    if (lo_model_create(&mp, &m, &err)) {
        fprintf(stderr, "lo_model_create: %s\n", err.text);
        return 1;
    }
    lo_dae dae;
    lo_ocp_dae_from_model(m, &dae, NULL);
    /* a crouched landing posture, skis 1 mm in the snow, falling at 1 m/s */
    double q[LO_NQ] = {0}, qd[LO_NQ] = {0}, x0[LO_NX], xd0[LO_NX] = {0};
    q[LO_Q_HIP_R] = q[LO_Q_HIP_L] = 1.0;
    q[LO_Q_KNEE_R] = q[LO_Q_KNEE_L] = -0.8;
    q[LO_Q_ANKLE_R] = q[LO_Q_ANKLE_L] = 0.2;
    q[LO_Q_TRUNK_TILT] = -0.4;
    q[LO_Q_TRUNK_TY] = 1.0;
    lo_model_equilibrium_state(m, q, qd, NULL, 0.3, x0);
    lo_model_outputs out;
    lo_model_outputs_eval(m, x0, xd0, &out);
    double low = 1e9;
    for (int c = 0; c < LO_NCONTACT; c++)
        low = fmin(low, out.contact_point[c][1]);
    q[LO_Q_TRUNK_TY] += -0.001 - low;
    qd[LO_Q_TRUNK_TY] = -1.0;

    static double t[NN_MAX];
    lo_ocp_grid_uniform(0.0, 0.1, NN, t, NULL);
    lo_ocp *o = NULL;
    if (lo_ocp_create(&dae, NN, t, LO_SCHEME_BACKWARD_EULER, &o, &err)) {
        fprintf(stderr, "lo_ocp_create: %s\n", err.text);
        return 1;
    }
    int tv[9] = {0, 1, 2, 3, 4, 5, 6, 7, 8}, av[LO_NMUS];
    static double data[9 * NN_MAX];
    double sig[9];
    for (int s = 0; s < 9; s++) {
        sig[s] = 0.05;
        for (int k = 0; k < NN; k++)
            data[s * NN + k] = q[s];
    }
    for (int j = 0; j < LO_NMUS; j++)
        av[j] = LO_X_A + j;
    lo_ocp_add_tracking(o, "tracking", 1.0, 9, tv, data, sig, NULL);
    lo_ocp_add_effort(o, "effort", 10.0, LO_NMUS, av, NULL);
    lo_knee_acl_ctx acl = {m, 1000.0};
    int ta = lo_ocp_add_node_cost(o, "acl", 1.0, 0.0, 0.05, lo_knee_acl_cost, &acl, NULL);
    int rows[2] = {LO_F_MB + LO_Q_KNEE_R, LO_F_MB + LO_Q_KNEE_L};
    lo_ocp_set_node_cost_rows(o, ta, 2, rows, NULL);
    lo_ocp_add_regularization(o, "regularization", 1e-3, LO_REG_DU, 0, NULL, NULL);

    int nvar = lo_ocp_nvar(o), m_ = lo_ocp_ncon(o);
    double *z = malloc(sizeof(double) * nvar), *lam = malloc(sizeof(double) * m_);
    srand(7);
    for (int k = 0; k < NN; k++) {
        double xk[LO_NX];
        double qk[LO_NQ];
        memcpy(qk, q, sizeof qk);
        qk[LO_Q_TRUNK_TY] += qd[LO_Q_TRUNK_TY] * t[k];
        lo_model_equilibrium_state(m, qk, qd, NULL, 0.3, xk);
        memcpy(z + k * (LO_NX + LO_NU), xk, sizeof xk);
        for (int j = 0; j < LO_NU; j++)
            z[k * (LO_NX + LO_NU) + LO_NX + j] = 0.3;
    }
    for (int r = 0; r < m_; r++)
        lam[r] = (double)rand() / RAND_MAX - 0.5;

    lo_ocp_hess_info hi;
    double tp = cpu();
    if (argc > 2 && !strcmp(argv[2], "structural"))
        lo_ocp_hess_info_get(o, &hi);
    else
        lo_ocp_hess_prepare(o, z, NULL);
    tp = cpu() - tp;
    if (lo_ocp_hess_info_get(o, &hi)) {
        fprintf(stderr, "hessian setup failed\n");
        return 1;
    }
    printf("collocation point: %d variables, %d lower-triangle entries per interval\n", hi.np,
           hi.point_nnz);
    printf("pattern: %s (%d points, %.3f s CPU)\n", hi.probed ? "probed" : "structural product",
           hi.probed, tp);
    printf("colouring: %d colours (%d entries read by symmetry); node block %d, coupling block "
           "%d entries; NLP Hessian %d entries (%d nodes), Jacobian %d\n",
           hi.colours, hi.symmetric, hi.node_nnz, hi.coupling_nnz, hi.nnz, NN, lo_ocp_jac_nnz(o));
    int nnz = lo_ocp_hess_nnz(o);
    double *hv = malloc(sizeof(double) * nnz), *jv = malloc(sizeof(double) * lo_ocp_jac_nnz(o));
    double f[LO_NX], jx[4000], jxd[4000], ju[4000];
    const lo_sparse_pattern *p0 = lo_model_pattern(m, LO_JAC_X);
    if (p0->nnz > 4000) return 1;

    long cnt = 0;
    double t0 = cpu();
    do {
        lo_model_eval(m, x0, xd0, x0, f, jx, jxd, ju);
        cnt++;
    } while (cpu() - t0 < secs);
    double us_dae = 1e6 * (cpu() - t0) / cnt;
    cnt = 0, t0 = cpu();
    do {
        lo_ocp_eval_jacobian(o, z, jv);
        cnt++;
    } while (cpu() - t0 < secs);
    double us_jac = 1e6 * (cpu() - t0) / cnt / (NN - 1);
    double us_h[2];
    for (int c = 0; c < 2; c++) {
        lo_ocp_hess_set_fd(o, c ? LO_HESS_CENTRAL : LO_HESS_FORWARD);
        cnt = 0, t0 = cpu();
        do {
            if (lo_ocp_eval_hessian(o, z, 1.0, lam, hv)) {
                fprintf(stderr, "hessian evaluation failed\n");
                return 1;
            }
            cnt++;
        } while (cpu() - t0 < secs);
        us_h[c] = 1e6 * (cpu() - t0) / cnt / (NN - 1);
    }
    printf("CPU us per interval: DAE eval with Jacobians %.1f, NLP Jacobian %.1f, Hessian "
           "forward %.0f (%.1f DAE evals), central %.0f (%.1f DAE evals)\n",
           us_dae, us_jac, us_h[0], us_h[0] / us_dae, us_h[1], us_h[1] / us_dae);
    free(z), free(lam), free(hv), free(jv);
    lo_ocp_destroy(o);
    lo_model_destroy(m);
    return 0;
}
