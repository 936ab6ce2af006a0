/*
 * simulate.c: forward simulation of the implicit skier model f(x, xdot, u) = 0 by backward
 * Euler (the discretisation gait2d's collocation uses), with Newton iterations on
 *   F(x_k) = f(x_k, (x_k - x_{k-1})/h, u_k) = 0,   dF/dx_k = df/dx + df/dxdot / h,
 * assembled into one CSC matrix whose pattern is the union of the two Jacobian patterns (built
 * once in lo_model_create) and solved with SuiteSparse KLU: klu_analyze once per call,
 * klu_factor on the first Newton step and klu_refactor (same pivot order, new values) after,
 * with a fresh klu_factor whenever the refactorisation looks unreliable.
 *
 * Backward Euler is L-stable, so the stiff snow contact (k ~ 1e6 N/m on 0.3 kg ski segments)
 * and the stiff SEE springs do not limit the step; it is first-order accurate and damps energy
 * by O(h) (the energy test shows the drift shrinking with h). When Newton fails on an output
 * interval it is retried with 2, 4, ... LO_SIM_MAX_SPLIT equal substeps before LO_ENOCONV is
 * returned naming the time. A Newton step has converged when every state change is below
 * 1e-8 (1 + |x_i|) in its own units (m, rad, m/s, rad/s, -, Lceopt).
 */
#include "model_internal.h"

#include <klu.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define LO_SIM_MAX_NEWTON 15
#define LO_SIM_MAX_SPLIT  256
#define LO_SIM_MAX_NODES  10000000

typedef struct sim_work {
    double *jx, *jxd, *A, *F, *xdot, *xp, *x;
    klu_symbolic *sym;
    klu_numeric *num;
    klu_common common;
} sim_work;

/* one backward-Euler step of size h from xp to x (x holds the initial guess on entry) */
static int be_step(lo_model *m, sim_work *w, const double *xp, double h, const double *u, double *x)
{
    const lo_sparse_pattern *un = &m->un;
    int nx = m->pat[LO_JAC_X].nnz, nxd = m->pat[LO_JAC_XDOT].nnz;
    for (int it = 0; it < LO_SIM_MAX_NEWTON; it++) {
        for (int i = 0; i < LO_NX; i++)
            w->xdot[i] = (x[i] - xp[i]) / h;
        int rc = lo_model_eval(m, x, w->xdot, u, w->F, w->jx, w->jxd, NULL);
        if (rc) return rc;
        memset(w->A, 0, (size_t)un->nnz * sizeof(double));
        for (int k = 0; k < nx; k++)
            w->A[m->x_to_un[k]] += w->jx[k];
        for (int k = 0; k < nxd; k++)
            w->A[m->xd_to_un[k]] += w->jxd[k] / h;
        int ok;
        if (!w->num) {
            w->num = klu_factor(un->colptr, un->row, w->A, w->sym, &w->common);
            ok = w->num != NULL;
        } else {
            ok = klu_refactor(un->colptr, un->row, w->A, w->sym, w->num, &w->common);
            /* pivots chosen for old values can go bad: check and refactor from scratch */
            if (ok && klu_rcond(w->sym, w->num, &w->common) && w->common.rcond < 1e-14) ok = 0;
            if (!ok) {
                klu_free_numeric(&w->num, &w->common);
                w->num = klu_factor(un->colptr, un->row, w->A, w->sym, &w->common);
                ok = w->num != NULL;
            }
        }
        if (!ok) return LO_ESOLVER;
        for (int i = 0; i < LO_NX; i++)
            w->F[i] = -w->F[i];
        if (!klu_solve(w->sym, w->num, LO_NX, 1, w->F, &w->common)) return LO_ESOLVER;
        double worst = 0;
        for (int i = 0; i < LO_NX; i++) {
            if (!isfinite(w->F[i])) return LO_EDOMAIN;
            x[i] += w->F[i];
            double e = fabs(w->F[i]) / (1e-8 * (1 + fabs(x[i])));
            if (e > worst) worst = e;
        }
        if (worst <= 1) return 0;
    }
    return LO_ENOCONV;
}

/* integrates from t0 to t1 in `split` equal steps; x holds x(t0) on entry, x(t1) on success */
static int interval(lo_model *m, sim_work *w, double t0, double t1, int split, const double *u,
                    double *x)
{
    double h = (t1 - t0) / split;
    for (int s = 0; s < split; s++) {
        memcpy(w->xp, x, LO_NX * sizeof(double));
        int rc = be_step(m, w, w->xp, h, u, x);
        if (rc) return rc;
    }
    return 0;
}

int lo_model_simulate(lo_model *m, const double *x0, const double *t, int n, const double *u,
                      double *x_out, lo_error *err)
{
    if (!m || !x0 || !t || !u || !x_out)
        return lo_error_set(err, LO_EINVAL, "", "lo_model_simulate: NULL argument");
    if (n < 1 || n > LO_SIM_MAX_NODES)
        return lo_error_set(err, LO_ELIMIT, "", "number of times %d must be 1..%d", n,
                            LO_SIM_MAX_NODES);
    for (int k = 1; k < n; k++)
        if (!(t[k] > t[k - 1]))
            return lo_error_set(err, LO_EINVAL, "", "times must increase (t[%d] = %g)", k, t[k]);
    memcpy(x_out, x0, LO_NX * sizeof(double));
    if (n == 1) return 0;

    sim_work w;
    memset(&w, 0, sizeof(w));
    int rc = 0;
    w.jx = malloc((size_t)m->pat[LO_JAC_X].nnz * sizeof(double));
    w.jxd = malloc((size_t)m->pat[LO_JAC_XDOT].nnz * sizeof(double));
    w.A = malloc((size_t)m->un.nnz * sizeof(double));
    w.F = malloc(4 * LO_NX * sizeof(double));
    if (!w.jx || !w.jxd || !w.A || !w.F) {
        rc = lo_error_set(err, LO_ENOMEM, "", "out of memory for the simulation");
        goto done;
    }
    w.xdot = w.F + LO_NX;
    w.xp = w.F + 2 * LO_NX;
    w.x = w.F + 3 * LO_NX;
    klu_defaults(&w.common);
    w.sym = klu_analyze(LO_NX, m->un.colptr, m->un.row, &w.common);
    if (!w.sym) {
        rc = lo_error_set(err, LO_ESOLVER, "", "KLU could not analyse the Newton matrix");
        goto done;
    }
    for (int k = 1; k < n; k++) {
        const double *uk = u + (size_t)k * LO_NU;
        int split = 1;
        for (;;) {
            memcpy(w.x, x_out + (size_t)(k - 1) * LO_NX, LO_NX * sizeof(double));
            rc = interval(m, &w, t[k - 1], t[k], split, uk, w.x);
            if (rc == 0) break;
            if (w.num) klu_free_numeric(&w.num, &w.common);
            if (split >= LO_SIM_MAX_SPLIT) {
                rc = lo_error_set(err, LO_ENOCONV, "",
                                  "Newton iterations of backward Euler failed (%s) on the step "
                                  "from t = %.6g s to %.6g s even with %d substeps",
                                  lo_error_name(rc), t[k - 1], t[k], split);
                goto done;
            }
            split *= 2;
        }
        memcpy(x_out + (size_t)k * LO_NX, w.x, LO_NX * sizeof(double));
    }
    lo_error_clear(err);
done:
    if (w.num) klu_free_numeric(&w.num, &w.common);
    if (w.sym) klu_free_symbolic(&w.sym, &w.common);
    free(w.jx);
    free(w.jxd);
    free(w.A);
    free(w.F);
    return rc;
}
