/*
 * knee.c: the knee model's equations (Heinrich et al. 2020, eqs. 6-8; sign conventions and their
 * derivation in knee.h). Its data, their defaults and the interpolation of the tables are in
 * knee_params.c.
 *
 * From a model state (lo_knee_eval_jac): theta = -knee_angle; the tibia axes rotate with the
 * shank angle alpha = trunk_tilt + hip + knee (all gear signs +1 on that path, multibody.h), so
 * dFax/dalpha = -Fap and dFap/dalpha = Fax; F_J and its derivatives come from the multibody
 * engineer's lo_model_joint_reaction, the muscle forces from lo_model_muscle_forces; the chain
 * rule through the partials of eqs. 6-8 gives every intermediate's gradient. The work arrays
 * (2 + 16 rows of LO_NX) live on the stack, about 12 kB.
 */
#include "knee.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define LO_DEG (M_PI / 180.0)

int lo_knee_loads_eval(const lo_knee_params *p, double theta_deg, double fax, double fap, double fq,
                       double fh, double fg, lo_knee_loads *out,
                       double partials[LO_KNEE_NRES][LO_KNEE_NIN])
{
    if (!isfinite(theta_deg) || !isfinite(fax) || !isfinite(fap) || !isfinite(fq) ||
        !isfinite(fh) || !isfinite(fg))
        return LO_EDOMAIN;
    double dphq, dphh, df0, df100;
    double phq = lo_knee_table_eval(&p->phi_q, theta_deg, &dphq);
    double phh = lo_knee_table_eval(&p->phi_h, theta_deg, &dphh);
    double f0 = lo_knee_table_eval(&p->f0, theta_deg, &df0);
    double f100 = lo_knee_table_eval(&p->f100, theta_deg, &df100);
    double cq = cos(phq * LO_DEG), sq = sin(phq * LO_DEG);
    double ch = cos(phh * LO_DEG), sh = sin(phh * LO_DEG);
    double cg = cos(p->phi_g * LO_DEG), sg = sin(p->phi_g * LO_DEG);
    double ctf = cos(p->phi_tf * LO_DEG), stf = sin(p->phi_tf * LO_DEG);

    /* eq. 6 solved for Ftf */
    double ftf = (fax + fq * cq + fh * ch + fg * cg) / ctf;
    /* eq. 7' (knee.h): the drawer load carried by the ligaments */
    double flig = fap + ftf * stf + fq * sq - fh * sh + fg * sg;
    /* eq. 8 */
    double slope = (f100 - f0) / 100.0;
    double z = f0 + slope * flig;
    double eps = p->acl_smooth;
    double r = sqrt(z * z + eps * eps);
    double facl = 0.5 * (z + r);

    if (out) {
        out->theta_deg = theta_deg;
        out->fax = fax;
        out->fap = fap;
        out->fq = fq;
        out->fh = fh;
        out->fg = fg;
        out->phi_q_deg = phq;
        out->phi_h_deg = phh;
        out->ftf = ftf;
        out->flig = flig;
        out->f_acl_linear = z;
        out->f_acl = facl;
    }
    if (partials) {
        double(*P)[LO_KNEE_NIN] = partials;
        /* Ftf */
        P[0][LO_KNEE_IN_FAX] = 1.0 / ctf;
        P[0][LO_KNEE_IN_FAP] = 0.0;
        P[0][LO_KNEE_IN_FQ] = cq / ctf;
        P[0][LO_KNEE_IN_FH] = ch / ctf;
        P[0][LO_KNEE_IN_FG] = cg / ctf;
        P[0][LO_KNEE_IN_THETA] = -(fq * sq * dphq + fh * sh * dphh) * LO_DEG / ctf;
        /* Flig = fap + stf Ftf + fq sq - fh sh + fg sg */
        for (int j = 0; j < LO_KNEE_NIN; j++)
            P[1][j] = stf * P[0][j];
        P[1][LO_KNEE_IN_FAP] += 1.0;
        P[1][LO_KNEE_IN_FQ] += sq;
        P[1][LO_KNEE_IN_FH] -= sh;
        P[1][LO_KNEE_IN_FG] += sg;
        P[1][LO_KNEE_IN_THETA] += (fq * cq * dphq - fh * ch * dphh) * LO_DEG;
        /* F_ACL_linear = f0 + slope Flig, F_ACL = softplus(F_ACL_linear) */
        for (int j = 0; j < LO_KNEE_NIN; j++)
            P[2][j] = slope * P[1][j];
        P[2][LO_KNEE_IN_THETA] += df0 + (df100 - df0) / 100.0 * flig;
        double dsp = 0.5 * (1.0 + z / r);
        for (int j = 0; j < LO_KNEE_NIN; j++)
            P[3][j] = dsp * P[2][j];
    }
    return isfinite(facl) && isfinite(ftf) ? 0 : LO_EDOMAIN;
}

/* ---- from a model state ---- */

int lo_knee_eval_jac(lo_model *m, enum lo_side side, const double *x, const double *xdot,
                     lo_knee_loads *out, double *jx, double *jxdot)
{
    const lo_knee_params *kp = &lo_model_params_of(m)->knee;
    const int ik = side == LO_LEFT ? LO_Q_KNEE_L : LO_Q_KNEE_R;
    const int ih = side == LO_LEFT ? LO_Q_HIP_L : LO_Q_HIP_R;
    const int mb = side == LO_LEFT ? LO_M_ILIOPSOAS_L : LO_M_ILIOPSOAS_R;
    const int want = jx != NULL || jxdot != NULL;
    double F[2], dF_dx[2 * LO_NX], dF_dxdot[2 * LO_NX];
    double fm[LO_NMUS], dfm_dx[LO_NMUS * LO_NX];
    int rc =
        lo_model_joint_reaction(m, ik, x, xdot, F, want ? dF_dx : NULL, want ? dF_dxdot : NULL);
    if (rc) return rc;
    rc = lo_model_muscle_forces(m, x, fm, want ? dfm_dx : NULL);
    if (rc) return rc;
    const double *q = x + LO_X_Q;
    double alpha = lo_model_shank_angle(q, side);
    double c = cos(alpha), s = sin(alpha);
    /* xhat = (c, s), yhat = (-s, c); Fax = -F . yhat, Fap = -F . xhat (knee.h) */
    double fax = s * F[0] - c * F[1];
    double fap = -(c * F[0] + s * F[1]);
    const int iq1 = mb + (LO_M_RECTUS_R - LO_M_ILIOPSOAS_R),
              iq2 = mb + (LO_M_VASTI_R - LO_M_ILIOPSOAS_R),
              ihm = mb + (LO_M_HAMSTRINGS_R - LO_M_ILIOPSOAS_R),
              ig = mb + (LO_M_GASTROC_R - LO_M_ILIOPSOAS_R);
    double fq = fm[iq1] + fm[iq2], fh = fm[ihm], fg = fm[ig];
    double theta = -q[ik] / LO_DEG;
    double P[LO_KNEE_NRES][LO_KNEE_NIN];
    lo_knee_loads l;
    rc = lo_knee_loads_eval(kp, theta, fax, fap, fq, fh, fg, &l, want ? P : NULL);
    if (out) *out = l;
    if (rc) return rc;
    if (!want) return 0;
    /* chain rule, column by column: inputs (fax, fap, fq, fh, fg, theta) per state */
    for (int k = 0; k < LO_NX; k++) {
        /* the shank angle is trunk_tilt + hip + knee (multibody.h: theta_b = theta_parent + q) */
        double dalpha = (k == LO_X_Q + LO_Q_TRUNK_TILT || k == LO_X_Q + ih || k == LO_X_Q + ik);
        double din[LO_KNEE_NIN];
        din[LO_KNEE_IN_FAX] = s * dF_dx[k] - c * dF_dx[LO_NX + k] - fap * dalpha;
        din[LO_KNEE_IN_FAP] = -(c * dF_dx[k] + s * dF_dx[LO_NX + k]) + fax * dalpha;
        din[LO_KNEE_IN_FQ] = dfm_dx[iq1 * LO_NX + k] + dfm_dx[iq2 * LO_NX + k];
        din[LO_KNEE_IN_FH] = dfm_dx[ihm * LO_NX + k];
        din[LO_KNEE_IN_FG] = dfm_dx[ig * LO_NX + k];
        din[LO_KNEE_IN_THETA] = k == LO_X_Q + ik ? -1.0 / LO_DEG : 0.0;
        if (jx) {
            jx[LO_KNEE_J_FAX * LO_NX + k] = din[LO_KNEE_IN_FAX];
            jx[LO_KNEE_J_FAP * LO_NX + k] = din[LO_KNEE_IN_FAP];
            for (int r = 0; r < LO_KNEE_NRES; r++) {
                double v = 0.0;
                for (int j = 0; j < LO_KNEE_NIN; j++)
                    v += P[r][j] * din[j];
                jx[(LO_KNEE_J_FTF + r) * LO_NX + k] = v;
            }
        }
        if (jxdot) {
            double dax = s * dF_dxdot[k] - c * dF_dxdot[LO_NX + k];
            double dap = -(c * dF_dxdot[k] + s * dF_dxdot[LO_NX + k]);
            jxdot[LO_KNEE_J_FAX * LO_NX + k] = dax;
            jxdot[LO_KNEE_J_FAP * LO_NX + k] = dap;
            for (int r = 0; r < LO_KNEE_NRES; r++)
                jxdot[(LO_KNEE_J_FTF + r) * LO_NX + k] =
                    P[r][LO_KNEE_IN_FAX] * dax + P[r][LO_KNEE_IN_FAP] * dap;
        }
    }
    return 0;
}

int lo_knee_eval(lo_model *m, enum lo_side side, const double *x, const double *xdot,
                 lo_knee_loads *out, double *dfacl_dx, double *dfacl_dxdot)
{
    double jx[LO_KNEE_NJ * LO_NX], jxdot[LO_KNEE_NJ * LO_NX];
    int rc =
        lo_knee_eval_jac(m, side, x, xdot, out, dfacl_dx ? jx : NULL, dfacl_dxdot ? jxdot : NULL);
    if (rc) return rc;
    if (dfacl_dx) memcpy(dfacl_dx, jx + LO_KNEE_J_FACL * LO_NX, LO_NX * sizeof(double));
    if (dfacl_dxdot) memcpy(dfacl_dxdot, jxdot + LO_KNEE_J_FACL * LO_NX, LO_NX * sizeof(double));
    return 0;
}

int lo_knee_acl_cost(void *ctx, double t, const double *x, const double *xdot, const double *u,
                     double *g, double *dg_dx, double *dg_dxdot, double *dg_du)
{
    const lo_knee_acl_ctx *c = ctx;
    double gx[LO_NX], gxd[LO_NX];
    *g = 0.0;
    for (int side = 0; side < 2; side++) {
        lo_knee_loads l;
        int rc = lo_knee_eval(c->model, (enum lo_side)side, x, xdot, &l, dg_dx ? gx : NULL,
                              dg_dxdot ? gxd : NULL);
        if (rc) return rc;
        double r = l.f_acl / c->c;
        *g += 0.5 * r * r;
        /* d/dv 1/2 (F/c)^2 = F/c^2 dF/dv */
        for (int k = 0; k < LO_NX; k++) {
            if (dg_dx) dg_dx[k] += r / c->c * gx[k];
            if (dg_dxdot) dg_dxdot[k] += r / c->c * gxd[k];
        }
    }
    return isfinite(*g) ? 0 : LO_EDOMAIN;
}

int lo_knee_acl_residuals(void *ctx, double t, const double *x, const double *xdot,
                          const double *u, double *r, double *dr_dx, double *dr_dxdot,
                          double *dr_du)
{
    const lo_knee_acl_ctx *c = ctx;
    (void)t, (void)u, (void)dr_du;
    for (int side = 0; side < 2; side++) {
        lo_knee_loads l;
        int rc = lo_knee_eval(c->model, (enum lo_side)side, x, xdot, &l,
                              dr_dx ? dr_dx + side * LO_NX : NULL,
                              dr_dxdot ? dr_dxdot + side * LO_NX : NULL);
        if (rc) return rc;
        r[side] = l.f_acl / c->c;
        for (int k = 0; k < LO_NX; k++) {
            if (dr_dx) dr_dx[side * LO_NX + k] /= c->c;
            if (dr_dxdot) dr_dxdot[side * LO_NX + k] /= c->c;
        }
        if (!isfinite(r[side])) return LO_EDOMAIN;
    }
    return 0;
}
