/*
 * testproblems.c: the pendulum and the hanging single muscle of testproblems.h (equations and
 * units there). Both evaluate their residuals and exact Jacobians in closed form; the tests
 * check those Jacobians against central differences like every other one.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "testproblems.h"

#define PI 3.14159265358979323846

/* ---- pendulum ---- */

/* Patterns, column-sorted (lo_sparse.h). df/dx: (1,0) (0,1) (1,1); df/dxdot: (0,0) (1,1);
 * df/du: (1,0). */
static int pen_jx_row[] = {1, 0, 1}, pen_jx_col[] = {0, 1, 1}, pen_jx_ptr[] = {0, 1, 3};
static int pen_jxd_row[] = {0, 1}, pen_jxd_col[] = {0, 1}, pen_jxd_ptr[] = {0, 1, 2};
static int pen_ju_row[] = {1}, pen_ju_col[] = {0}, pen_ju_ptr[] = {0, 1};
static lo_sparse_pattern pen_jx = {2, 2, 3, pen_jx_row, pen_jx_col, pen_jx_ptr};
static lo_sparse_pattern pen_jxd = {2, 2, 2, pen_jxd_row, pen_jxd_col, pen_jxd_ptr};
static lo_sparse_pattern pen_ju = {2, 1, 1, pen_ju_row, pen_ju_col, pen_ju_ptr};

void lo_pendulum_default(lo_pendulum *p)
{
    p->mass = 1.0;
    p->length = 1.0;
    p->gravity = 9.81;
    p->damping = 0.0;
    p->tmax = 20.0;
}

static int pen_eval(void *ctx, const double *x, const double *xd, const double *u, double *f,
                    double *jx, double *jxd, double *ju)
{
    const lo_pendulum *p = ctx;
    double ml2 = p->mass * p->length * p->length, mgl = p->mass * p->gravity * p->length;
    f[0] = x[1] - xd[0];
    f[1] = ml2 * xd[1] + mgl * sin(x[0]) + p->damping * x[1] - p->tmax * u[0];
    if (jx) {
        jx[0] = mgl * cos(x[0]);
        jx[1] = 1.0;
        jx[2] = p->damping;
    }
    if (jxd) {
        jxd[0] = -1.0;
        jxd[1] = ml2;
    }
    if (ju) ju[0] = -p->tmax;
    return isfinite(f[1]) ? 0 : LO_EDOMAIN;
}

static void pen_row_name(void *ctx, int r, char *buf, size_t len)
{
    snprintf(buf, len, "%s", r == 0 ? "kinematics/theta" : "dynamics/theta");
}

static void pen_var_name(void *ctx, int v, char *buf, size_t len)
{
    static const char *names[] = {"theta", "omega", "u/torque"};
    snprintf(buf, len, "%s", v >= 0 && v < 3 ? names[v] : "?");
}

int lo_pendulum_dae(lo_pendulum *p, lo_dae *dae, lo_error *err)
{
    if (!p || !dae) return lo_error_set(err, LO_EINVAL, "", "missing pendulum or DAE");
    if (!(p->mass > 0) || !(p->length > 0) || !isfinite(p->gravity) || !(p->damping >= 0) ||
        !(p->tmax > 0))
        return lo_error_set(err, LO_EINVAL, "", "pendulum parameters must be positive");
    memset(dae, 0, sizeof *dae);
    dae->nx = 2, dae->nu = 1, dae->nf = 2;
    dae->eval = pen_eval;
    dae->ctx = p;
    dae->jx = &pen_jx, dae->jxdot = &pen_jxd, dae->ju = &pen_ju;
    dae->row_name = pen_row_name;
    dae->var_name = pen_var_name;
    return 0;
}

/* ---- single muscle ---- */

/* df/dx: col 0 (y): rows 1, 3; col 1 (v): row 0; col 2 (a): rows 2, 3; col 3 (lce): rows 1, 3.
 * df/dxdot: diagonal. df/du: row 2. */
static int mus_jx_row[] = {1, 3, 0, 2, 3, 1, 3}, mus_jx_col[] = {0, 0, 1, 2, 2, 3, 3};
static int mus_jx_ptr[] = {0, 2, 3, 5, 7};
static int mus_jxd_row[] = {0, 1, 2, 3}, mus_jxd_col[] = {0, 1, 2, 3},
           mus_jxd_ptr[] = {0, 1, 2, 3, 4};
static int mus_ju_row[] = {2}, mus_ju_col[] = {0}, mus_ju_ptr[] = {0, 1};
static lo_sparse_pattern mus_jx = {4, 4, 7, mus_jx_row, mus_jx_col, mus_jx_ptr};
static lo_sparse_pattern mus_jxd = {4, 4, 4, mus_jxd_row, mus_jxd_col, mus_jxd_ptr};
static lo_sparse_pattern mus_ju = {4, 1, 1, mus_ju_row, mus_ju_col, mus_ju_ptr};

void lo_test_muscle_default(lo_test_muscle *p)
{
    p->mass = 10.0;
    p->gravity = 9.81;
    p->fmax = 1000.0;
    p->lceopt = 0.1;
    p->width = 0.56;
    p->slack = 0.2;
    double s1 = 0.04 * p->slack / p->lceopt; /* stretch [Lceopt] at 4 % tendon strain */
    p->kse = 1.0 / (s1 * s1);
    p->kpe = 4.0;
    p->vmax = 10.0;
    p->tact = 0.01;
    p->tdeact = 0.04;
    p->damping = 0.01;
}

typedef struct mus_forces {
    double fsee, dfsee_ds; /* tendon force [Fmax] and d/d(stretch) */
    double fpee, dfpee_dl; /* parallel elastic force and d/dlce */
    double fl, dfl_dl;     /* force-length */
    double fv, dfv_dw;     /* force-velocity and d/dlcedot */
} mus_forces;

static void mus_forces_eval(const lo_test_muscle *p, double y, double lce, double lcedot,
                            mus_forces *m)
{
    double s = (y - p->slack) / p->lceopt - lce;
    m->fsee = s > 0 ? p->kse * s * s : 0.0;
    m->dfsee_ds = s > 0 ? 2.0 * p->kse * s : 0.0;
    double e = lce - 1.0;
    m->fpee = e > 0 ? p->kpe * e * e : 0.0;
    m->dfpee_dl = e > 0 ? 2.0 * p->kpe * e : 0.0;
    double q = e / p->width;
    m->fl = exp(-q * q);
    m->dfl_dl = -2.0 * q / p->width * m->fl;
    double w = 4.0 * lcedot / p->vmax;
    m->fv = 1.0 + 0.8 * (2.0 / PI) * atan(w);
    m->dfv_dw = 0.8 * (2.0 / PI) / (1.0 + w * w) * 4.0 / p->vmax;
}

static int mus_eval(void *ctx, const double *x, const double *xd, const double *u, double *f,
                    double *jx, double *jxd, double *ju)
{
    const lo_test_muscle *p = ctx;
    double y = x[0], v = x[1], a = x[2], lce = x[3], e = u[0];
    mus_forces m;
    mus_forces_eval(p, y, lce, xd[3], &m);
    double c2 = 1.0 / p->tdeact, c1 = 1.0 / p->tact - c2;
    f[0] = v - xd[0];
    f[1] = p->mass * xd[1] - p->mass * p->gravity + p->fmax * m.fsee;
    f[2] = xd[2] - (e - a) * (c1 * e + c2);
    f[3] = m.fsee - a * m.fl * m.fv - m.fpee - p->damping * xd[3] / p->vmax;
    if (jx) {
        double ds_dy = 1.0 / p->lceopt;
        jx[0] = p->fmax * m.dfsee_ds * ds_dy;                   /* (1, y) */
        jx[1] = m.dfsee_ds * ds_dy;                             /* (3, y) */
        jx[2] = 1.0;                                            /* (0, v) */
        jx[3] = c1 * e + c2;                                    /* (2, a) */
        jx[4] = -m.fl * m.fv;                                   /* (3, a) */
        jx[5] = -p->fmax * m.dfsee_ds;                          /* (1, lce) */
        jx[6] = -m.dfsee_ds - a * m.dfl_dl * m.fv - m.dfpee_dl; /* (3, lce) */
    }
    if (jxd) {
        jxd[0] = -1.0;
        jxd[1] = p->mass;
        jxd[2] = 1.0;
        jxd[3] = -a * m.fl * m.dfv_dw - p->damping / p->vmax;
    }
    if (ju) ju[0] = -(c1 * e + c2) - (e - a) * c1;
    for (int k = 0; k < 4; k++)
        if (!isfinite(f[k])) return LO_EDOMAIN;
    return 0;
}

static void mus_row_name(void *ctx, int r, char *buf, size_t len)
{
    static const char *names[] = {"kinematics/y", "dynamics/y", "activation/muscle",
                                  "contraction/muscle"};
    snprintf(buf, len, "%s", r >= 0 && r < 4 ? names[r] : "?");
}

static void mus_var_name(void *ctx, int v, char *buf, size_t len)
{
    static const char *names[] = {"y", "v", "a/muscle", "lce/muscle", "u/muscle"};
    snprintf(buf, len, "%s", v >= 0 && v < 5 ? names[v] : "?");
}

int lo_test_muscle_dae(lo_test_muscle *p, lo_dae *dae, lo_error *err)
{
    if (!p || !dae) return lo_error_set(err, LO_EINVAL, "", "missing muscle or DAE");
    if (!(p->mass > 0) || !(p->fmax > 0) || !(p->lceopt > 0) || !(p->width > 0) ||
        !(p->slack > 0) || !(p->kse > 0) || !(p->kpe >= 0) || !(p->vmax > 0) || !(p->tact > 0) ||
        !(p->tdeact > 0) || !(p->damping > 0) || !isfinite(p->gravity))
        return lo_error_set(err, LO_EINVAL, "", "muscle parameters must be positive");
    memset(dae, 0, sizeof *dae);
    dae->nx = 4, dae->nu = 1, dae->nf = 4;
    dae->eval = mus_eval;
    dae->ctx = p;
    dae->jx = &mus_jx, dae->jxdot = &mus_jxd, dae->ju = &mus_ju;
    dae->row_name = mus_row_name;
    dae->var_name = mus_var_name;
    return 0;
}

int lo_test_muscle_equilibrium(const lo_test_muscle *p, double y, double a, double *lce)
{
    /* r(l) = F_SEE - a F_L - F_PEE decreases in l (the tendon slackens as the fibre lengthens) */
    double lo = 0.2, hi = 2.0;
    mus_forces m;
    mus_forces_eval(p, y, lo, 0.0, &m);
    double rlo = m.fsee - a * m.fl - m.fpee;
    mus_forces_eval(p, y, hi, 0.0, &m);
    double rhi = m.fsee - a * m.fl - m.fpee;
    if (!(rlo > 0 && rhi < 0)) return LO_ENOCONV;
    for (int it = 0; it < 100; it++) {
        double mid = 0.5 * (lo + hi);
        mus_forces_eval(p, y, mid, 0.0, &m);
        double r = m.fsee - a * m.fl - m.fpee;
        if (r > 0)
            lo = mid;
        else
            hi = mid;
    }
    *lce = 0.5 * (lo + hi);
    return 0;
}
