/*
 * bench_model.c: cost of one evaluation of the skier model at a landing state (skis in the
 * snow, muscles active): the residual alone, the residual with all three exact sparse Jacobians,
 * and the same Jacobians by central differences (2 x (82 + 82 + 16) residual evaluations,
 * scattered into the pattern order). Prints CPU microseconds per call (thread CPU time, so a
 * busy machine does not inflate the figures) and the speed-up.
 *
 * Run: build/bench/bench_model [seconds per measurement, default 1]
 */
#include "model.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* CPU time of this thread: the machine may be shared, and wall time would count the waits */
static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* Jacobians by central differences, scattered into pattern order (the FD baseline) */
static void fd_jacobians(lo_model *m, double *x, double *xdot, double *u, double *jx, double *jd,
                         double *ju)
{
    double fp[LO_NX], fm[LO_NX];
    for (int w = 0; w < 3; w++) {
        const lo_sparse_pattern *pat = lo_model_pattern(m, (enum lo_jac)w);
        double *var = w == 0 ? x : w == 1 ? xdot : u, *val = w == 0 ? jx : w == 1 ? jd : ju;
        for (int c = 0; c < pat->ncol; c++) {
            double save = var[c], h = 1e-6 * (1 + fabs(save));
            var[c] = save + h;
            lo_model_eval(m, x, xdot, u, fp, NULL, NULL, NULL);
            var[c] = save - h;
            lo_model_eval(m, x, xdot, u, fm, NULL, NULL, NULL);
            var[c] = save;
            for (int k = pat->colptr[c]; k < pat->colptr[c + 1]; k++)
                val[k] = (fp[pat->row[k]] - fm[pat->row[k]]) / (2 * h);
        }
    }
}

int main(int argc, char **argv)
{
    double secs = argc > 1 ? atof(argv[1]) : 1.0;
    if (!(secs > 0) || secs > 60) secs = 1.0;
    lo_model_params p;
    lo_model_params_default(&p);
    lo_model *m = NULL;
    lo_error err;
    if (lo_model_create(&p, &m, &err)) {
        fprintf(stderr, "lo_model_create: %s\n", err.text);
        return 1;
    }
    /* touchdown posture, skis 2 mm in the snow, falling, muscles at a = 0.5 */
    double q[LO_NQ] = {0}, qd[LO_NQ] = {0}, x[LO_NX], xdot[LO_NX], u[LO_NU], f[LO_NX];
    const double deg = M_PI / 180;
    for (int s = 0; s < 2; s++) {
        int h = s ? LO_Q_HIP_L : LO_Q_HIP_R;
        q[h] = 60 * deg;
        q[h + 1] = -40 * deg;
        q[h + 2] = 10 * deg;
    }
    q[LO_Q_TRUNK_TILT] = -30 * deg;
    q[LO_Q_TRUNK_TY] = 1.0;
    qd[LO_Q_TRUNK_TX] = 20;
    qd[LO_Q_TRUNK_TY] = -5;
    lo_model_equilibrium_state(m, q, qd, NULL, 0.5, x);
    lo_model_outputs o;
    memset(xdot, 0, sizeof(xdot));
    lo_model_outputs_eval(m, x, xdot, &o);
    double ymin = 1e9;
    for (int c = 0; c < LO_NCONTACT; c++)
        if (o.contact_point[c][1] < ymin) ymin = o.contact_point[c][1];
    x[LO_Q_TRUNK_TY] += -0.002 - ymin;
    srand(1);
    for (int k = 0; k < LO_NX; k++)
        xdot[k] = 0.1 * ((double)rand() / RAND_MAX - 0.5);
    for (int i = 0; i < LO_NU; i++)
        u[i] = 0.5;
    const lo_sparse_pattern *px = lo_model_pattern(m, LO_JAC_X), *pd = lo_model_pattern(m, 1),
                            *pu = lo_model_pattern(m, LO_JAC_U);
    double *jx = malloc(px->nnz * sizeof(double)), *jd = malloc(pd->nnz * sizeof(double)),
           *ju = malloc(pu->nnz * sizeof(double));
    double *fx = malloc(px->nnz * sizeof(double)), *fd = malloc(pd->nnz * sizeof(double)),
           *fu = malloc(pu->nnz * sizeof(double));

    double t_res, t_jac, t_fd, t0, sink = 0;
    long n;
    for (n = 0, t0 = now(); now() - t0 < secs; n++) {
        lo_model_eval(m, x, xdot, u, f, NULL, NULL, NULL);
        sink += f[30];
    }
    t_res = (now() - t0) / n;
    for (n = 0, t0 = now(); now() - t0 < secs; n++) {
        lo_model_eval(m, x, xdot, u, f, jx, jd, ju);
        sink += jx[7];
    }
    t_jac = (now() - t0) / n;
    for (n = 0, t0 = now(); now() - t0 < secs; n++) {
        lo_model_eval(m, x, xdot, u, f, NULL, NULL, NULL);
        fd_jacobians(m, x, xdot, u, fx, fd, fu);
        sink += fx[7];
    }
    t_fd = (now() - t0) / n;
    /* agreement of the two, as a guard that the benchmark measures the real thing */
    double worst = 0;
    lo_model_eval(m, x, xdot, u, f, jx, jd, ju);
    fd_jacobians(m, x, xdot, u, fx, fd, fu);
    for (int k = 0; k < px->nnz; k++) {
        double e = fabs(jx[k] - fx[k]) / (1 + fabs(jx[k]));
        if (e > worst) worst = e;
    }
    printf("skier model, %d states, nnz df/dx %d, df/dxdot %d, df/du %d\n", LO_NX, px->nnz, pd->nnz,
           pu->nnz);
    printf("residual only:                       %8.2f us/call (CPU)\n", 1e6 * t_res);
    printf("residual + exact Jacobians:          %8.2f us/call\n", 1e6 * t_jac);
    printf("residual + central differences:      %8.2f us/call\n", 1e6 * t_fd);
    printf("speed-up of exact over differences:  %8.1f x\n", t_fd / t_jac);
    printf("(max relative difference exact vs FD in df/dx: %.2g; checksum %g)\n", worst, sink * 0);
    free(jx);
    free(jd);
    free(ju);
    free(fx);
    free(fd);
    free(fu);
    lo_model_destroy(m);
    return 0;
}
